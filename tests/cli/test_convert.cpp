// `grainhodge convert` on a real LAMMPS dump: the snapshot holds the dump's spheres and the
// increment between two frames matched by id, and the HHD and vortex stages run on it.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "analysis/snapshot.hpp"
#include "core/atomic_file.hpp"
#include "core/csv.hpp"
#include "specimen/lammps_dump.hpp"
#include "specimen/yade_text.hpp"

namespace fs = std::filesystem;

namespace {

const fs::path kDump = fs::path(GH_SOURCE_DIR) / "tests" / "data" / "lammps" / "settle.lammpstrj";

int run(const std::string& args, const fs::path& log) {
  const int status = std::system((std::string(GH_CLI_PATH) + " --quiet --threads 1 " + args + " > " + log.string() + " 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// An empty scratch folder of this process.
fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// `convert ARGS --out OUT`, expected to succeed (the log in the failure message otherwise).
void convert_ok(const std::string& args, const fs::path& out, const fs::path& log) {
  ASSERT_EQ(run("convert " + args + " --out " + out.string(), log), 0) << gh::read_file(log);
}

// The HHD (a padding fitted to these few-centimetre specimens) and the vortices of a converted snapshot.
void hhd_and_vortices(const fs::path& snapshot, const fs::path& d, const fs::path& log) {
  ASSERT_EQ(run("hhd --input " + snapshot.string() + " --out " + (d / "hhd").string() +
                    " --virtual-distance 0.005 --virtual-spacing 0.001 --virtual-radius 0.02 --cells specimen",
                log),
            0)
      << gh::read_file(log);
  ASSERT_EQ(run("vortices --hhd " + (d / "hhd").string() + " --out " + (d / "vortices").string(), log), 0) << gh::read_file(log);
  EXPECT_TRUE(fs::exists(d / "vortices" / "extrema.csv"));
}

}  // namespace

TEST(Convert, LammpsDumpToSnapshotAndThroughTheHhdAndVortices) {
  const fs::path d = fresh_dir("gh_convert");
  const fs::path log = d / "log";
  convert_ok(kDump.string() + " --frame 3 --reference-frame 1", d / "snap.csv", log);
  const auto frames = gh::specimen::read_lammps_dump(kDump);
  const gh::CsvTable t = gh::read_csv(d / "snap.csv", {"id", "x", "y", "z", "r", "vx", "dx", "dy", "dz"});
  ASSERT_EQ(t.rows.rows(), 221);
  // Rows in id order; the dump is sorted by id too (dump_modify sort id).
  for (Eigen::Index i = 0; i < t.rows.rows(); i += 37) {
    EXPECT_EQ(t.column("id")(i), static_cast<double>(frames[3].id[static_cast<std::size_t>(i)]));
    EXPECT_EQ(t.column("x")(i), frames[3].position(0, i));
    EXPECT_EQ(t.column("r")(i), frames[3].radius[i]);
    EXPECT_EQ(t.column("vx")(i), frames[3].velocity(0, i));
    EXPECT_EQ(t.column("dy")(i), frames[3].position(1, i) - frames[1].position(1, i));
  }
  const auto snap = gh::analysis::read_snapshot(d / "snap.csv");  // a valid snapshot for `analyze`
  EXPECT_EQ(snap.step, 600);
  EXPECT_NEAR(snap.box.hi[1], 0.027, 1e-15);
  hhd_and_vortices(d / "snap.csv", d, log);

  // A reference frame without one of the spheres is refused, naming it.
  std::string text = gh::read_file(kDump);
  const std::size_t first_atoms = text.find("ITEM: ATOMS");
  const std::size_t line = text.find('\n', first_atoms) + 1;
  text.erase(line, text.find('\n', line) - line + 1);                      // drop the first sphere of frame 0
  text.replace(text.find("221"), 3, "220");                                // and fix its atom count
  gh::write_file_atomic(d / "ref.dump", text.substr(0, text.find("ITEM: TIMESTEP", 10)));
  EXPECT_EQ(run("convert " + kDump.string() + " --reference " + (d / "ref.dump").string() + " --out " + (d / "bad.csv").string(), log), 2);
  EXPECT_NE(gh::read_file(log).find("both must hold the same spheres"), std::string::npos) << gh::read_file(log);
  EXPECT_FALSE(fs::exists(d / "bad.csv"));
  EXPECT_EQ(run("convert " + kDump.string() + " --frame 9 --out " + (d / "bad.csv").string(), log), 2);
  fs::remove_all(d);
}

// Two YADE text exports of the same spheres (matched by line order): the increment is their
// difference; one export alone is refused (no reference state).
TEST(Convert, YadeTextExportsByLineOrder) {
  const fs::path d = fresh_dir("gh_convert_yade");
  gh::write_file_atomic(d / "a.txt", "#format x_y_z_r\n0.01 0.01 0.01 0.002\n0.02 0.01 0.01 0.003\n");
  gh::write_file_atomic(d / "b.txt", "#format x_y_z_r\n0.011 0.01 0.01 0.002\n0.02 0.0095 0.01 0.003\n");
  const fs::path log = d / "log";
  convert_ok((d / "b.txt").string() + " --format yade-text --reference " + (d / "a.txt").string(), d / "snap.csv", log);
  const gh::CsvTable t = gh::read_csv(d / "snap.csv", {"id", "x", "dx", "dy"});
  ASSERT_EQ(t.rows.rows(), 2);
  EXPECT_NEAR(t.column("dx")(0), 0.001, 1e-15);
  EXPECT_NEAR(t.column("dy")(1), -0.0005, 1e-15);
  EXPECT_EQ(run("convert " + (d / "b.txt").string() + " --format yade-text --out " + (d / "x.csv").string(), log), 2);
  EXPECT_NE(gh::read_file(log).find("give the earlier one as --reference"), std::string::npos);
  fs::remove_all(d);
}

TEST(Convert, CsvWithIdsByIdOrFromVelocities) {
  const fs::path d = fresh_dir("gh_convert_csv");
  // Two states of three grains, listed in different orders: matched by id.
  gh::write_file_atomic(d / "t0.csv", "# timestep 100\nid,x,y,z,r\n3,0.03,0.01,0.01,0.002\n1,0.01,0.01,0.01,0.002\n2,0.02,0.01,0.01,0.003\n");
  gh::write_file_atomic(d / "t1.csv",
                        "# timestep 150\nid,x,y,z,r,vx,vy,vz\n1,0.0105,0.01,0.01,0.002,0.25,0,0\n2,0.02,0.0098,0.01,0.003,0,-2,0\n"
                        "3,0.03,0.01,0.0101,0.002,0,0,4\n");
  const fs::path log = d / "log";
  convert_ok((d / "t1.csv").string() + " --format csv --reference " + (d / "t0.csv").string(), d / "by_id.csv", log);
  const gh::CsvTable a = gh::read_csv(d / "by_id.csv", {"id", "dx", "dy", "dz"});
  ASSERT_EQ(a.rows.rows(), 3);
  EXPECT_EQ(a.column("id")(0), 1.0);  // rows in id order
  EXPECT_NEAR(a.column("dx")(0), 0.0005, 1e-15);
  EXPECT_NEAR(a.column("dy")(1), -0.0002, 1e-15);
  EXPECT_NEAR(a.column("dz")(2), 0.0001, 1e-15);
  EXPECT_EQ(gh::analysis::read_snapshot(d / "by_id.csv").step, 150);
  // From the velocities alone: the increment is v·dt.
  convert_ok((d / "t1.csv").string() + " --format csv --velocity-dt 1e-4", d / "by_v.csv", log);
  const gh::CsvTable v = gh::read_csv(d / "by_v.csv", {"id", "dx", "dy", "dz"});
  EXPECT_NEAR(v.column("dx")(0), 0.25 * 1e-4, 1e-18);
  EXPECT_NEAR(v.column("dy")(1), -2 * 1e-4, 1e-18);
  EXPECT_NEAR(v.column("dz")(2), 4 * 1e-4, 1e-18);
  EXPECT_EQ(v.column("dx")(1), 0.0);
  // Refused: velocities the file lacks, a lone state, a grain missing from the reference.
  EXPECT_EQ(run("convert " + (d / "t0.csv").string() + " --format csv --velocity-dt 1e-4 --out " + (d / "x.csv").string(), log), 2);
  EXPECT_NE(gh::read_file(log).find("has no velocities"), std::string::npos) << gh::read_file(log);
  EXPECT_EQ(run("convert " + (d / "t1.csv").string() + " --format csv --out " + (d / "x.csv").string(), log), 2);
  EXPECT_NE(gh::read_file(log).find("--velocity-dt"), std::string::npos);
  gh::write_file_atomic(d / "t0b.csv", "id,x,y,z,r\n1,0.01,0.01,0.01,0.002\n2,0.02,0.01,0.01,0.003\n4,0.03,0.01,0.01,0.002\n");
  EXPECT_EQ(run("convert " + (d / "t1.csv").string() + " --format csv --reference " + (d / "t0b.csv").string() + " --out " +
                    (d / "x.csv").string(),
                log),
            2);
  EXPECT_NE(gh::read_file(log).find("sphere id 3"), std::string::npos) << gh::read_file(log);
  fs::remove_all(d);
}

// Two exports written by YADE itself (tests/data/yade/settle.py, Debian's yade 2023.02a): the reader
// against the file's text, and the whole pipeline on the converted increment.
TEST(Convert, YadeWrittenExportsThroughTheHhdAndVortices) {
  const fs::path data = fs::path(GH_SOURCE_DIR) / "tests" / "data" / "yade";
  const auto a = gh::specimen::read_yade_text(data / "settle_a.txt");
  const auto b = gh::specimen::read_yade_text(data / "settle_b.txt");
  ASSERT_EQ(a.size(), 200u);
  ASSERT_EQ(b.size(), 200u);
  // The first sphere line of settle_a.txt, as YADE wrote it.
  EXPECT_EQ(a.position(0, 0), 0.0183943);
  EXPECT_EQ(a.position(1, 0), 0.0254216);
  EXPECT_EQ(a.position(2, 0), 0.00372141);
  EXPECT_EQ(a.radius[0], 0.00155821);
  const fs::path d = fresh_dir("gh_convert_yade_real");
  const fs::path log = d / "log";
  convert_ok((data / "settle_b.txt").string() + " --format yade-text --reference " + (data / "settle_a.txt").string(), d / "snap.csv", log);
  const gh::CsvTable t = gh::read_csv(d / "snap.csv", {"id", "y", "dy"});
  ASSERT_EQ(t.rows.rows(), 200);
  for (Eigen::Index i = 0; i < 200; i += 23) EXPECT_EQ(t.column("dy")(i), b.position(1, i) - a.position(1, i));
  EXPECT_LT(t.column("dy").mean(), 0.0);  // settling under gravity along −y
  hhd_and_vortices(d / "snap.csv", d, log);
  fs::remove_all(d);
}
