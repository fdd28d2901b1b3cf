// Readers of the stage's inputs: snapshots (with their box/strain comments) and vortex extrema.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <functional>

#include "analysis/snapshot.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"

using namespace gh::analysis;

namespace {

const char* kHeader = "id,x,y,z,r,vx,vy,vz,wx,wy,wz,rotx,roty,rotz,ux,uy,uz,dx,dy,dz,contacts\n";

std::string snapshot(const std::string& comments, const std::string& rows) { return comments + kHeader + rows; }

const std::string kComments = "# box 0 0 0 0.04 0.14 0.08\n# eps1 0.015 step 1200 time 0.36\n";
const std::string kRow = "7,0.01,0.02,0.03,0.00125,0,0,0,0,0,0,0.1,0,-0.2,0,0,0,0,0,0,4\n";

void expect_input_error(const std::function<void()>& f, const std::string& fragment) {
  try {
    f();
    ADD_FAILURE() << "no InputError; expected one mentioning '" << fragment << "'";
  } catch (const gh::InputError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

}  // namespace

TEST(SnapshotReader, ReadsBoxStrainAndSpheres) {
  const Snapshot s = parse_snapshot(snapshot(kComments, kRow), "run/snapshots/eps_0.0150.csv");
  EXPECT_EQ(s.label, "eps_0.0150");
  EXPECT_DOUBLE_EQ(s.eps1, 0.015);
  EXPECT_EQ(s.step, 1200);
  EXPECT_DOUBLE_EQ(s.time, 0.36);
  EXPECT_DOUBLE_EQ(s.box.hi.y(), 0.14);
  ASSERT_EQ(s.size(), 1);
  EXPECT_EQ(s.id(0), 7);
  EXPECT_DOUBLE_EQ(s.centre(2, 0), 0.03);
  EXPECT_DOUBLE_EQ(s.rotation(2, 0), -0.2);
  EXPECT_EQ(s.contacts(0), 4);
}

TEST(SnapshotReader, RejectsMalformedFilesNamingThem) {
  const std::string f = "eps_0.0150.csv";
  expect_input_error([&] { parse_snapshot(snapshot("# eps1 0.015 step 1 time 0\n", kRow), f); }, "missing comment line '# box");
  expect_input_error([&] { parse_snapshot(snapshot("# box 0 0 0 1 1\n# eps1 0 step 1 time 0\n", kRow), f); }, "6 numbers");
  expect_input_error([&] { parse_snapshot(snapshot("# box 0 0 0 1 -1 1\n# eps1 0 step 1 time 0\n", kRow), f); }, "empty");
  expect_input_error([&] { parse_snapshot(snapshot("# box 0 0 0 1 1 1\n# eps1 x step 1 time 0\n", kRow), f); }, "malformed '# eps1");
  expect_input_error([&] { parse_snapshot(snapshot(kComments, "7,0.01,0.02,0.03,-1,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,4\n"), f); },
                     "eps_0.0150.csv:4: radius");
  expect_input_error([&] { parse_snapshot(snapshot(kComments, "7,0.01,0.02,0.03,1,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,2.5\n"), f); },
                     "must be an integer");
  expect_input_error([&] { parse_snapshot(kComments + "id,x,y,z,r\n1,0,0,0,1\n", f); }, "missing column 'rotx'");
  expect_input_error([&] { parse_snapshot(snapshot(kComments, ""), f); }, "no spheres");
}

TEST(SnapshotReader, ListsSnapshotsByStrain) {
  const auto dir = std::filesystem::temp_directory_path() / ("gh_analysis_list_test_" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir / "snapshots");
  for (const char* name : {"eps_0.1000.csv", "eps_0.0150.csv", "eps_0.0300.csv", "notes.txt"})
    gh::write_file_atomic(dir / "snapshots" / name, "x\n");
  const auto paths = list_snapshots(dir);
  ASSERT_EQ(paths.size(), 3u);
  EXPECT_EQ(paths[0].filename(), "eps_0.0150.csv");
  EXPECT_EQ(paths[2].filename(), "eps_0.1000.csv");
  gh::write_file_atomic(dir / "snapshots" / "eps_final.csv", "x\n");
  expect_input_error([&] { list_snapshots(dir); }, "eps_final.csv");
  expect_input_error([&] { list_snapshots(dir / "nowhere"); }, "no such folder");
  std::filesystem::remove_all(dir);
}

TEST(SnapshotReader, MassMedianDiameter) {
  // Volumes 1, 1 and 8 (r = 1, 1, 2): half the solid lies in spheres of diameter <= 4.
  EXPECT_DOUBLE_EQ(mass_median_diameter(Eigen::Vector3d(1, 2, 1)), 4.0);
  // Ten equal spheres.
  EXPECT_DOUBLE_EQ(mass_median_diameter(Eigen::VectorXd::Constant(10, 1.25e-3)), 2.5e-3);
}

// A 2D run's snapshot says so (`# dimension 2`); one without the line is 3D.
TEST(SnapshotReader, TwoDimensionalSnapshotIsMarked) {
  const std::string text = snapshot("# box 0 0 0 0.04 0.14 0.0025\n# dimension 2\n# eps1 0.015 step 1200 time 0.36\n",
                                    "7,0.01,0.02,0.00125,0.00125,0,0,0,0,0,0,0,0,-0.2,0,0,0,0,0,0,4\n");
  EXPECT_EQ(parse_snapshot(text, "2d.csv").dimension, 2);
  EXPECT_EQ(parse_snapshot(snapshot(kComments, kRow), "3d.csv").dimension, 3);
  expect_input_error([&] { parse_snapshot(snapshot("# box 0 0 0 1 1 1\n# dimension 5\n# eps1 0 step 1 time 0\n", kRow), "x.csv"); },
                     "dimension");
}
