// `grainhodge vortices` end to end on HHD-format directories written here: files, formats, options,
// and bad input (exit code 2 with a message naming the file).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/csv.hpp"
#include "core/error.hpp"
#include "core/json.hpp"
#include "../io/xdmf_check.hpp"
#include "planted.hpp"
#include "vortices/io.hpp"

namespace fs = std::filesystem;
using namespace gh::vortices;

namespace {

// Specimen 40 × 60 × 20 mm inside a padded box; nodes outside the specimen are virtual.
const Eigen::Vector3d kLo(0, 0, 0), kHi(0.04, 0.06, 0.02), kPad(0.004, 0.004, 0.004);
const Eigen::Vector2d kRightCentre(0.0153, 0.0231), kLeftCentre(0.0262, 0.0418);

double planted_vz(const Eigen::Vector3d& x) {
  const double s = 0.005;
  return -1e-6 * std::exp(-(x.head<2>() - kRightCentre).squaredNorm() / (2 * s * s)) +
         0.8e-6 * std::exp(-(x.head<2>() - kLeftCentre).squaredNorm() / (2 * s * s));
}

struct CliResult {
  int code = -1;
  std::string output;
};

CliResult run_cli(const std::string& args) {
  const fs::path log = fs::temp_directory_path() / ("gh_vortices_cli_" + std::to_string(::getpid()) + ".log");
  const std::string cmd = std::string(GH_CLI_PATH) + " --quiet vortices " + args + " > " + log.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  CliResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.output = gh::read_file(log);
  fs::remove(log);
  return r;
}

class VorticesCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("gh_vortices_cli_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_ / "hhd3");
    const Eigen::Matrix3Xd p = planted::random_cloud(3, 12000, 5, kLo - kPad, kHi + kPad);
    const Tets tets = planted::delaunay_3d(p);
    gh::CsvWriter nodes({"x", "y", "z", "u", "vx", "vy", "vz", "virtual"});
    for (Eigen::Index i = 0; i < p.cols(); ++i) {
      const bool outside = (p.col(i).array() < kLo.array()).any() || (p.col(i).array() > kHi.array()).any();
      nodes.row({p(0, i), p(1, i), p(2, i), 0.0, 0.0, 0.0, planted_vz(p.col(i)), outside ? 1.0 : 0.0});
    }
    nodes.write(root_ / "hhd3" / "nodes.csv");
    gh::CsvWriter cells({"n0", "n1", "n2", "n3", "volume", "xi_x"});
    for (Eigen::Index t = 0; t < tets.cols(); ++t)
      cells.row({double(tets(0, t)), double(tets(1, t)), double(tets(2, t)), double(tets(3, t)), 1.0, 0.0});
    cells.write(root_ / "hhd3" / "cells.csv");
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }

  static fs::path root_;
};
fs::path VorticesCli::root_;

std::vector<std::string> lines_of(const fs::path& p) {
  std::istringstream in(gh::read_file(p));
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

}  // namespace

TEST_F(VorticesCli, DefaultSectionsFilesAndFormats) {
  const fs::path out = root_ / "out_default";
  const CliResult r = run_cli("--hhd " + (root_ / "hhd3").string() + " --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;

  // extrema.csv: three sections (front, mid, rear of the TRUE nodes, inset by one spacing), each with
  // the right- and the left-handed vortex near its planted axis.
  const auto records = gh::io::parse_extrema_csv(gh::read_file(out / "extrema.csv"), "extrema.csv");
  EXPECT_EQ(lines_of(out / "extrema.csv").front(), "section_z,x,y,value,kind,persistence,diameter,circulation");
  ASSERT_EQ(records.size(), 6u);
  std::set<double> depths;
  for (const auto& rec : records) {
    depths.insert(rec.section_z);
    const Eigen::Vector2d c = rec.kind == Handedness::right ? kRightCentre : kLeftCentre;
    EXPECT_LE((Eigen::Vector2d(rec.x, rec.y) - c).norm(), 0.0025);  // ≈ the mesh spacing
    EXPECT_EQ(rec.value < 0, rec.kind == Handedness::right);
    EXPECT_GT(rec.persistence, 0.5e-6);
  }
  ASSERT_EQ(depths.size(), 3u);
  EXPECT_GT(*depths.begin(), 0.0);
  EXPECT_LT(*depths.begin(), 0.002);
  EXPECT_NEAR(*std::next(depths.begin()), 0.01, 0.001);
  EXPECT_GT(*depths.rbegin(), 0.018);

  // One map per section, only valid points, all inside the specimen's xy box (the grid's).
  for (const double z : depths) {
    const gh::CsvTable m = gh::read_csv(out / "maps" / (section_file_stem(z) + ".csv"), {"x", "y", "vz"});
    EXPECT_EQ(m.columns, (std::vector<std::string>{"x", "y", "vz"}));
    EXPECT_GT(m.rows.rows(), 1000);
    EXPECT_GE(m.column("x").minCoeff(), 0.0);
    EXPECT_LE(m.column("x").maxCoeff(), 0.04 + 0.002);
    // The map reproduces the planted field up to P1 interpolation error (1 % of its amplitude).
    for (Eigen::Index k = 0; k < m.rows.rows(); k += 97)
      EXPECT_NEAR(m.rows(k, 2), planted_vz(Eigen::Vector3d(m.rows(k, 0), m.rows(k, 1), z)), 0.05e-6);
  }
  // ParaView: the maps as one block per section (the CSV's valid points valid, the rest NaN).
  const auto maps = gh::testing::check_xdmf(out / "maps.xdmf");
  ASSERT_EQ(maps.size(), 3u);
  for (const auto& m : maps) {
    EXPECT_EQ(m.topology, "3DCoRectMesh");
    EXPECT_EQ(m.node_arrays.count("vz"), 1u);
    const double z = std::stod(m.name.substr(std::string("section_").size()));
    EXPECT_EQ(m.name, section_file_stem(z));
    const auto valid = gh::testing::read_h5(out / "maps.h5", "/" + m.name + "/valid");
    const auto vz = gh::testing::read_h5(out / "maps.h5", "/" + m.name + "/vz");
    double n_valid = 0;
    for (std::size_t k = 0; k < vz.values.size(); ++k) {
      n_valid += valid.values[k];
      EXPECT_EQ(valid.values[k] == 1, std::isfinite(vz.values[k]));
    }
    EXPECT_EQ(n_valid, static_cast<double>(gh::read_csv(out / "maps" / (m.name + ".csv")).rows.rows()));
  }

  // lines.csv: exactly two lines, one of each kind, running through the whole depth.
  const auto lines = lines_of(out / "lines.csv");
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines.front(), "line_id,kind,x,y,z");
  std::map<std::string, std::string> kind_of_line;
  for (std::size_t k = 1; k < lines.size(); ++k) {
    const auto a = lines[k].find(','), b = lines[k].find(',', a + 1);
    kind_of_line[lines[k].substr(0, a)] = lines[k].substr(a + 1, b - a - 1);
  }
  ASSERT_EQ(kind_of_line.size(), 2u);
  EXPECT_NE(kind_of_line["0"], kind_of_line["1"]);

  const auto lines_grid = gh::testing::check_xdmf(out / "lines.xdmf");
  ASSERT_EQ(lines_grid.size(), 1u);
  EXPECT_EQ(lines_grid[0].cells, 2u);
  EXPECT_EQ(lines_grid[0].points, lines.size() - 1);  // one point per row of lines.csv
  EXPECT_EQ(lines_grid[0].cell_arrays.count("handedness"), 1u);
  EXPECT_EQ(gh::testing::read_h5(out / "lines.h5", "/lines/line_id").values, (std::vector<double>{0, 1}));
  const auto extrema = gh::testing::check_xdmf(out / "extrema.xdmf");
  EXPECT_EQ(extrema[0].points, records.size());
  for (const char* f : {"value", "persistence", "handedness"}) EXPECT_EQ(extrema[0].node_arrays.count(f), 1u) << f;

  const gh::Json s = gh::read_json(out / "summary.json");
  EXPECT_EQ(s["dim"], 3);
  EXPECT_EQ(s["parameters"]["spacing_source"], "median nearest neighbour / 2");
  EXPECT_DOUBLE_EQ(s["parameters"]["persistence_fraction"].get<double>(), 0.05);
  ASSERT_EQ(s["sections"].size(), 3u);
  for (const auto& sec : s["sections"]) {
    EXPECT_EQ(sec["right"], 1);
    EXPECT_EQ(sec["left"], 1);
  }
  EXPECT_EQ(s["lines"]["right"], 1);
  EXPECT_EQ(s["lines"]["left"], 1);
}

TEST_F(VorticesCli, SectionCountsDepthsAndSpacing) {
  const std::string hhd = "--hhd " + (root_ / "hhd3").string();
  const fs::path out = root_ / "out_opts";
  CliResult r = run_cli(hhd + " --out " + out.string() + " --sections 5 --spacing 0.001 --line-sections 4");
  ASSERT_EQ(r.code, 0) << r.output;
  gh::Json s = gh::read_json(out / "summary.json");
  EXPECT_EQ(s["sections"].size(), 5u);
  EXPECT_DOUBLE_EQ(s["parameters"]["spacing_m"].get<double>(), 0.001);
  EXPECT_EQ(s["parameters"]["line_sections"], 4);

  r = run_cli(hhd + " --out " + out.string() + " --depths 0.005,0.0125 --persistence 0.9");
  ASSERT_EQ(r.code, 0) << r.output;
  s = gh::read_json(out / "summary.json");
  ASSERT_EQ(s["sections"].size(), 2u);
  EXPECT_DOUBLE_EQ(s["sections"][0]["z"].get<double>(), 0.005);
  EXPECT_DOUBLE_EQ(s["sections"][1]["z"].get<double>(), 0.0125);
  // 90 % of the range exceeds both vortices' persistence (each about half the range).
  EXPECT_EQ(s["sections"][0]["right"], 0);
  EXPECT_TRUE(fs::exists(out / "maps" / "section_0.0125.csv"));

  r = run_cli(hhd + " --out " + out.string() + " --sections rear,front,mid");
  EXPECT_EQ(r.code, 0) << r.output;
}

TEST_F(VorticesCli, TwoDimensionalHhd) {
  fs::create_directories(root_ / "hhd2");
  const Eigen::Matrix2Xd p = planted::random_cloud(2, 5000, 8, Eigen::Vector2d::Zero(), Eigen::Vector2d(0.04, 0.06));
  const Triangles tris = planted::delaunay_2d(p);
  gh::CsvWriter nodes({"x", "y", "u", "v", "virtual"});
  for (Eigen::Index i = 0; i < p.cols(); ++i)
    nodes.row({p(0, i), p(1, i), 0.0, planted_vz(Eigen::Vector3d(p(0, i), p(1, i), 0)), 0.0});
  nodes.write(root_ / "hhd2" / "nodes.csv");
  gh::CsvWriter cells({"n0", "n1", "n2", "area"});
  for (Eigen::Index t = 0; t < tris.cols(); ++t) cells.row({double(tris(0, t)), double(tris(1, t)), double(tris(2, t)), 1.0});
  cells.write(root_ / "hhd2" / "cells.csv");
  const fs::path out = root_ / "out2";
  const CliResult r = run_cli("--hhd " + (root_ / "hhd2").string() + " --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const auto records = gh::io::parse_extrema_csv(gh::read_file(out / "extrema.csv"), "extrema.csv");
  ASSERT_EQ(records.size(), 2u);
  for (const auto& rec : records) {
    EXPECT_EQ(rec.section_z, 0.0);
    const Eigen::Vector2d c = rec.kind == Handedness::right ? kRightCentre : kLeftCentre;
    EXPECT_LE((Eigen::Vector2d(rec.x, rec.y) - c).norm(), 0.0015);
  }
  EXPECT_EQ(gh::read_csv(out / "maps" / "section_0.csv").columns, (std::vector<std::string>{"x", "y", "v"}));
  EXPECT_EQ(lines_of(out / "lines.csv").size(), 1u);  // header only: no lines in 2D
}

TEST_F(VorticesCli, BadInputExitsWithCode2NamingTheFile) {
  const fs::path bad = root_ / "bad";
  fs::create_directories(bad);
  const std::string args = "--hhd " + bad.string() + " --out " + (root_ / "out_bad").string();
  auto expect_input_error = [&](const std::string& extra, const std::string& fragment) {
    const CliResult r = run_cli(args + extra);
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find(fragment), std::string::npos) << r.output;
  };
  expect_input_error("", "nodes.csv");  // missing file
  gh::write_file_atomic(bad / "nodes.csv", "x,y,z,u,vx,vy,vz,virtual\n0,0,0,0,0,0,1,0\n1,0,0,0,0,0,1,0\n0,1,0,0,0,0,1,0\n0,0,1,0,0,0,1,0\n");
  expect_input_error("", "cells.csv");  // missing file
  gh::write_file_atomic(bad / "cells.csv", "n0,n1,n2,n3,volume\n0,1,2,4,1\n");
  expect_input_error("", "cells.csv:2");  // node 4 does not exist
  gh::write_file_atomic(bad / "cells.csv", "n0,n1,n2,n3,volume\n0,1,2,2.5,1\n");
  expect_input_error("", "not an integer");
  gh::write_file_atomic(bad / "cells.csv", "n0,n1,n2,volume\n0,1,2,1\n");
  expect_input_error("", "n3");
  gh::write_file_atomic(bad / "cells.csv", "n0,n1,n2,n3,volume\n0,1,2,3,1\n");
  gh::write_file_atomic(bad / "nodes.csv", "x,y,z,u,vx,vy,vz,virtual\n0,0,0,0,0,0,1,2\n1,0,0,0,0,0,1,0\n0,1,0,0,0,0,1,0\n0,0,1,0,0,0,1,0\n");
  expect_input_error("", "nodes.csv:2");  // virtual = 2
  gh::write_file_atomic(bad / "nodes.csv", "x,y,z,u,vx,vy,virtual\n0,0,0,0,0,0,0\n");
  expect_input_error("", "'vz'");
  gh::write_file_atomic(bad / "nodes.csv", "x,y,z,u,vx,vy,vz,virtual\n0,0,0,0,0,0,1,0\n1,0,0,0,0,0,1,0\n0,1,0,0,0,0,1,0\n0,0,1,0,0,0,1,0\n");
  expect_input_error(" --depths 2", "outside the specimen");
  expect_input_error(" --sections sideways", "--sections");
  EXPECT_EQ(run_cli(args + " --sections 3").code, 0);  // the valid one-tetrahedron field runs
}

// null.csv is read strictly.
TEST(VortexFiles, TheNullFile) {
  const Eigen::MatrixXd n = gh::io::parse_null_potential("node,s0,s1\n2,1.5,-1\n0,0.25,2\n", "null.csv", 3);
  ASSERT_EQ(n.rows(), 2);
  ASSERT_EQ(n.cols(), 3);
  EXPECT_EQ(n(0, 2), 1.5);
  EXPECT_EQ(n(1, 0), 2.0);
  EXPECT_TRUE(std::isnan(n(0, 1)));  // node 1 not listed
  for (const char* bad : {"node,s1\n0,1\n",            // no s0
                          "node,s0,s2\n0,1,1\n",       // a gap
                          "node,s0\n3,1\n",            // node out of range
                          "node,s0\n0.5,1\n",          // not an integer
                          "node,s0\n0,1\n0,2\n",       // listed twice
                          "node,s0\n0,nan\n"})         // not finite
    EXPECT_THROW(gh::io::parse_null_potential(bad, "null.csv", 3), gh::InputError) << bad;
}

// `hhd` writes the cells into mesh.h5 and cells.csv only on request: the reader takes the cells,
// their curl_v and volumes from either, and both give the same field.
TEST(VortexFiles, CellsFromMeshH5AreThoseOfCellsCsv) {
  const fs::path root = fs::temp_directory_path() / ("gh_vortices_h5_" + std::to_string(::getpid()));
  fs::remove_all(root);
  fs::create_directories(root / "csv");
  fs::create_directories(root / "h5");
  const Eigen::Matrix3Xd p = planted::random_cloud(3, 400, 7, gh::Vec3(0, 0, 0), gh::Vec3(1, 1, 1));
  const Eigen::MatrixXi tets = planted::delaunay_3d(p).cast<int>();
  gh::CsvWriter nodes({"x", "y", "z", "u", "vx", "vy", "vz", "virtual"});
  for (Eigen::Index i = 0; i < p.cols(); ++i) nodes.row({p(0, i), p(1, i), p(2, i), 0.0, 0.0, 0.0, std::sin(3 * p(0, i)), 0.0});
  nodes.write(root / "csv" / "nodes.csv");
  nodes.write(root / "h5" / "nodes.csv");
  Eigen::Matrix3Xd curl(3, tets.cols());
  Eigen::RowVectorXd volume(tets.cols());
  gh::CsvWriter cells({"n0", "n1", "n2", "n3", "volume", "curlv_x", "curlv_y", "curlv_z"});
  for (Eigen::Index t = 0; t < tets.cols(); ++t) {
    curl.col(t) = gh::Vec3(std::cos(0.1 * t), std::sin(0.2 * t), 0.5);
    volume(t) = 1e-3 * (1 + t % 7);
    cells.row({double(tets(0, t)), double(tets(1, t)), double(tets(2, t)), double(tets(3, t)), volume(t), curl(0, t), curl(1, t),
               curl(2, t)});
  }
  cells.write(root / "csv" / "cells.csv");
  gh::xdmf::Grid g = gh::xdmf::Grid::cells(gh::xdmf::CellType::tetrahedron, p, tets);
  g.cell_field("curl_v", curl).cell_field("volume", volume);
  gh::xdmf::write(root / "h5" / "mesh.xdmf", g, "mesh");
  const auto a = gh::io::read_hhd_potential(root / "csv");
  const auto b = gh::io::read_hhd_potential(root / "h5");
  EXPECT_EQ(a.cells, b.cells);
  EXPECT_EQ(a.cell_curl, b.cell_curl);
  EXPECT_EQ(a.cell_volume, b.cell_volume);
  EXPECT_EQ(a.potential, b.potential);
  // A mesh.h5 of another node set is refused, naming it.
  gh::CsvWriter fewer({"x", "y", "z", "u", "vx", "vy", "vz", "virtual"});
  for (Eigen::Index i = 0; i + 1 < p.cols(); ++i) fewer.row({p(0, i), p(1, i), p(2, i), 0.0, 0.0, 0.0, 0.0, 0.0});
  fewer.write(root / "h5" / "nodes.csv");
  try {
    gh::io::read_hhd_potential(root / "h5");
    ADD_FAILURE() << "a mesh.h5 of more nodes was accepted";
  } catch (const gh::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("mesh.h5:/mesh/points"), std::string::npos) << e.what();
  }
  fs::remove_all(root);
}
