// `grainhodge hhd` end to end: the files it writes, and its exit code 2 on bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <string>

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "../io/xdmf_check.hpp"
#include "../mesh/clouds.hpp"
#include "core/atomic_file.hpp"
#include "core/csv.hpp"
#include "core/json.hpp"

namespace gh::test {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("gh_hhd_cli_" + std::to_string(::getpid())) / name;
  fs::create_directories(dir);
  return dir;
}

int run(const std::string& args) {
  const std::string cmd = std::string(GH_CLI_PATH) + " --quiet " + args + " 2>/dev/null";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

void write(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

// A DEM snapshot (full header, dx,dy,dz the increment) of a jittered 0.02 m cube whose increment is
// a rigid rotation about z plus a uniform translation.
std::string snapshot_csv(int n) {
  const Eigen::MatrixXd p = jittered_box(3, n, 0.25, 4) * 0.02;
  std::string s = "id,x,y,z,r,vx,vy,vz,wx,wy,wz,rotx,roty,rotz,ux,uy,uz,dx,dy,dz,contacts\n";
  for (Eigen::Index i = 0; i < p.cols(); ++i) {
    const double x = p(0, i) - 0.01, y = p(1, i) - 0.01;
    const double d[3] = {-1e-3 * y + 2e-6, 1e-3 * x, 1e-6};
    s += std::to_string(i);
    for (double v : {p(0, i), p(1, i), p(2, i), 5e-4, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, d[0], d[1], d[2], 4.0}) {
      s += ',';
      append_number(s, v);
    }
    s += '\n';
  }
  return s;
}

TEST(HhdCli, SnapshotWithoutPaddingWritesAllFiles) {
  const fs::path dir = scratch("snapshot");
  write(dir / "snap.csv", snapshot_csv(9));
  ASSERT_EQ(run("hhd --input " + (dir / "snap.csv").string() + " --out " + (dir / "out").string() + " --no-virtual --curl-curl --cells-csv"), 0);
  const CsvTable nodes = read_csv(dir / "out" / "nodes.csv", {"x", "y", "z", "u", "vx", "vy", "vz", "virtual"});
  EXPECT_EQ(nodes.columns.size(), 8u);
  EXPECT_EQ(nodes.rows.rows(), 9 * 9 * 9);
  EXPECT_EQ(nodes.column("virtual").sum(), 0.0);
  const CsvTable cells = read_csv(dir / "out" / "cells.csv");
  const std::vector<std::string> expected = {"n0", "n1", "n2", "n3", "volume", "xi_x", "xi_y", "xi_z", "gradu_x",
                                             "gradu_y", "gradu_z", "curlv_x", "curlv_y", "curlv_z", "h_x", "h_y", "h_z"};
  EXPECT_EQ(cells.columns, expected);
  // The cells tile the 0.02 m cube (all boundary nodes lie on its faces).
  EXPECT_NEAR(cells.column("volume").sum(), 8e-6, 1e-15);
  // Rows add up: ξ = ∇u + ∇×v + h in every cell.
  for (int a = 0; a < 3; ++a) {
    const std::string ax(1, "xyz"[a]);
    const Eigen::VectorXd r = cells.column("xi_" + ax) - cells.column("gradu_" + ax) - cells.column("curlv_" + ax) - cells.column("h_" + ax);
    EXPECT_LT(r.cwiseAbs().maxCoeff(), 1e-15);
  }
  const Json summary = read_json(dir / "out" / "summary.json");
  EXPECT_EQ(summary["counts"]["true_nodes"], 729);
  for (const char* pair : {"grad_u.curl_v", "grad_u.h", "curl_v.h"})
    EXPECT_LT(std::abs(summary["orthogonality"]["all_cells"][pair].get<double>()), 1e-9) << pair;
  EXPECT_EQ(summary["solves"].size(), 5u);  // u, v_x, v_y, v_z and the curl–curl refinement
  EXPECT_EQ(summary["solves"][4]["method"], "pcg-curlcurl");
  // A rigid rotation about z is divergence-free, so its curl part must dominate its gradient part
  // (it is not tangential on the cube's walls, so part of it is harmonic).
  EXPECT_GT(summary["l2_norms"]["true_cells"]["curl_v"].get<double>(), 3 * summary["l2_norms"]["true_cells"]["grad_u"].get<double>());
  // ParaView: the same cells as cells.csv, the HHD's fields, values equal to the CSV's.
  const auto grids = gh::testing::check_xdmf(dir / "out" / "mesh.xdmf");
  ASSERT_EQ(grids.size(), 1u);
  EXPECT_EQ(grids[0].topology, "Tetrahedron");
  EXPECT_EQ(grids[0].points, 729u);
  EXPECT_EQ(grids[0].cells, static_cast<hsize_t>(cells.rows.rows()));
  for (const char* f : {"u", "v", "virtual"}) EXPECT_EQ(grids[0].node_arrays.count(f), 1u) << f;
  for (const char* f : {"xi", "grad_u", "curl_v", "h", "volume", "true_cell"}) EXPECT_EQ(grids[0].cell_arrays.count(f), 1u) << f;
  const auto curl = gh::testing::read_h5(dir / "out" / "mesh.h5", "/mesh/curl_v");
  for (Eigen::Index t = 0; t < cells.rows.rows(); t += 37)
    EXPECT_EQ(curl.values[3 * static_cast<std::size_t>(t) + 2], cells.column("curlv_z")[t]);
}

TEST(HhdCli, TwoDimensionalWithPaddingAndRegularMesh) {
  const fs::path dir = scratch("twod");
  const Eigen::MatrixXd p = jittered_box(2, 15, 0.25, 8) * 0.02;
  std::string s = "x,y,r,dx,dy\n";
  for (Eigen::Index i = 0; i < p.cols(); ++i) {
    for (double v : {p(0, i), p(1, i), 4e-4, std::sin(300 * p(1, i)) * 1e-5, 0.0}) {
      append_number(s, v);
      s += ',';
    }
    s.back() = '\n';
  }
  write(dir / "in.csv", s);
  ASSERT_EQ(run("hhd --dim 2 --input " + (dir / "in.csv").string() + " --out " + (dir / "out").string() +
                " --virtual-distance 0.005 --virtual-spacing 0.001 --virtual-radius 0.01 --mesh regular --subtract-affine --cells-csv"),
            0);
  const CsvTable nodes = read_csv(dir / "out" / "nodes.csv", {"x", "y", "u", "v", "virtual"});
  const Eigen::VectorXd virt = nodes.column("virtual");
  EXPECT_EQ(virt.head(p.cols()).sum(), 0.0);  // true nodes first, in input order
  EXPECT_TRUE(nodes.rows.topLeftCorner(p.cols(), 2).isApprox(p.transpose()));
  EXPECT_GT(virt.sum(), 0.0);
  EXPECT_EQ(virt.tail(nodes.rows.rows() - p.cols()).minCoeff(), 1.0);
  const CsvTable cells = read_csv(dir / "out" / "cells.csv", {"n0", "n1", "n2", "area", "xi_x", "xi_y", "h_x", "h_y"});
  EXPECT_LT(cells.column("n0").maxCoeff(), p.cols());  // only true cells by default
  const Json summary = read_json(dir / "out" / "summary.json");
  EXPECT_TRUE(summary.contains("affine_subtracted"));
  EXPECT_EQ(summary["options"]["mesh"], "regular");
  const auto grids = gh::testing::check_xdmf(dir / "out" / "mesh.xdmf");
  EXPECT_EQ(grids[0].topology, "Triangle");
  EXPECT_EQ(grids[0].node_arrays.count("psi"), 1u);
  EXPECT_EQ(grids[0].cell_arrays.count("area"), 1u);
  // --no-paraview writes the tables only.
  ASSERT_EQ(run("hhd --dim 2 --no-paraview --input " + (dir / "in.csv").string() + " --out " + (dir / "out2").string() +
                " --virtual-distance 0.005 --virtual-spacing 0.001 --virtual-radius 0.01 --mesh regular"),
            0);
  EXPECT_TRUE(fs::exists(dir / "out2" / "cells.csv"));
  EXPECT_FALSE(fs::exists(dir / "out2" / "mesh.xdmf"));
  EXPECT_FALSE(fs::exists(dir / "out2" / "mesh.h5"));
}

TEST(HhdCli, BadInputExitsWithCode2) {
  const fs::path dir = scratch("bad");
  const std::string out = " --out " + (dir / "out").string();
  auto input = [&](const std::string& name, const std::string& text) {
    write(dir / name, text);
    return " --input " + (dir / name).string();
  };
  EXPECT_EQ(run("hhd" + input("empty.csv", "") + out), 2);
  EXPECT_EQ(run("hhd" + input("header_only.csv", "x,y,z,dx,dy,dz\n") + out), 2);
  EXPECT_EQ(run("hhd" + input("columns.csv", "x,y,z,ux,uy,uz\n0,0,0,0,0,0\n") + out), 2);
  EXPECT_EQ(run("hhd" + input("nan.csv", "x,y,z,dx,dy,dz\n0,0,0,nan,0,0\n1,0,0,0,0,0\n0,1,0,0,0,0\n0,0,1,0,0,0\n") + out), 2);
  EXPECT_EQ(run("hhd --no-virtual" + input("three.csv", "x,y,z,dx,dy,dz\n0,0,0,0,0,0\n1,0,0,0,0,0\n0,1,0,0,0,0\n") + out), 2);
  EXPECT_EQ(run("hhd --no-virtual" + input("coplanar.csv", "x,y,z,dx,dy,dz\n0,0,0,0,0,0\n1,0,0,0,0,0\n0,1,0,0,0,0\n1,1,0,0,0,0\n2,3,0,0,0,0\n") + out), 2);
  EXPECT_EQ(run("hhd --no-virtual" + input("dup.csv", "x,y,z,dx,dy,dz\n0,0,0,0,0,0\n1,0,0,0,0,0\n0,1,0,0,0,0\n0,0,1,0,0,0\n1,0,0,1,0,0\n") + out), 2);
  EXPECT_EQ(run("hhd --mesh regular --no-virtual" + input("nor.csv", "x,y,z,dx,dy,dz\n0,0,0,0,0,0\n1,0,0,0,0,0\n0,1,0,0,0,0\n0,0,1,0,0,0\n") + out), 2);
  EXPECT_EQ(run("hhd --no-virtual --virtual-spacing 0.1" + input("ok.csv", "x,y,z,dx,dy,dz\n0,0,0,0,0,0\n1,0,0,0,0,0\n0,1,0,0,0,0\n0,0,1,0,0,0\n") + out), 2);
  EXPECT_EQ(run("hhd --input " + (dir / "missing.csv").string() + out), 2);
}

// A full disk mid-way through the outputs, simulated by a file-size limit (RLIMIT_FSIZE: write()
// fails with EFBIG, as it fails with ENOSPC on a full disk; the program ignores SIGXFSZ). The limit
// lets the new nodes.csv through and stops cells.csv: exit code 1 naming cells.csv, and every file
// of the folder is either the earlier run's or the new run's complete version, no temporary left.
// The ParaView pair, written on its own thread meanwhile, hits the limit too (mesh.h5 is larger):
// HDF5's failed flush and close must not crash the process either.
TEST(HhdCli, DiskFullMidwayLeavesEveryFileOldOrNewAndNamesTheFile) {
  const fs::path dir = scratch("diskfull");
  write(dir / "a.csv", snapshot_csv(9));
  write(dir / "b.csv", snapshot_csv(12));
  ASSERT_EQ(run("hhd --no-virtual --cells-csv --input " + (dir / "a.csv").string() + " --out " + (dir / "out").string()), 0);
  ASSERT_EQ(run("hhd --no-virtual --cells-csv --input " + (dir / "b.csv").string() + " --out " + (dir / "ref").string()), 0);
  const auto size = [&](const char* name) { return fs::file_size(dir / "ref" / name); };
  ASSERT_LT(size("nodes.csv"), size("cells.csv"));
  std::map<std::string, std::string> old_files;
  for (const auto& e : fs::directory_iterator(dir / "out")) old_files[e.path().filename().string()] = read_file(e.path());
  ASSERT_EQ(old_files.size(), 5u);  // nodes.csv cells.csv mesh.xdmf mesh.h5 summary.json

  const rlim_t limit = static_cast<rlim_t>(size("nodes.csv") + 1);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const rlimit rl{limit, limit};
    const int err = ::open((dir / "stderr.txt").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (::setrlimit(RLIMIT_FSIZE, &rl) != 0 || err < 0 || ::dup2(err, 2) < 0) ::_exit(99);
    ::execl(GH_CLI_PATH, GH_CLI_PATH, "--quiet", "hhd", "--no-virtual", "--cells-csv", "--input", (dir / "b.csv").c_str(), "--out",
            (dir / "out").c_str(), static_cast<char*>(nullptr));
    ::_exit(98);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  EXPECT_EQ(WEXITSTATUS(status), 1);
  const std::string message = read_file(dir / "stderr.txt");
  EXPECT_NE(message.find("cannot write " + (dir / "out" / "cells.csv").string()), std::string::npos) << message;
  EXPECT_NE(message.find("File too large"), std::string::npos) << message;

  std::size_t replaced = 0;
  for (const auto& e : fs::directory_iterator(dir / "out")) {
    const std::string name = e.path().filename().string();
    ASSERT_EQ(old_files.count(name), 1u) << "left behind: " << name;
    const std::string now = read_file(e.path());
    if (now != old_files[name]) {
      EXPECT_EQ(now, read_file(dir / "ref" / name)) << name << " is neither the old nor the new file";
      ++replaced;
    }
  }
  EXPECT_EQ(replaced, 1u);  // nodes.csv; cells.csv and everything after it are the earlier run's
  EXPECT_EQ(read_file(dir / "out" / "cells.csv"), old_files["cells.csv"]);
}


// --field local, --null N and --cells specimen: null.csv holds N surrogate potentials at exactly the
// nodes of the written cells; `grainhodge vortices` then thresholds by them (summary "threshold":
// "null", an expected false count per section). Bad combinations exit with code 2 before any work.
TEST(HhdCli, NullSurrogatesForTheCalibratedThreshold) {
  const fs::path dir = scratch("null");
  write(dir / "snap.csv", snapshot_csv(12));
  const std::string in = " --input " + (dir / "snap.csv").string();
  ASSERT_EQ(run("hhd" + in + " --out " + (dir / "out").string() +
                " --field local --null 3 --cells specimen --no-paraview --virtual-distance 0.004 --virtual-spacing 0.002 --virtual-radius 0.01"),
            0);
  const CsvTable nodes = read_csv(dir / "out" / "nodes.csv", {"virtual"});
  const CsvTable cells = read_csv(dir / "out" / "cells.csv", {"n0", "n1", "n2", "n3"});
  const CsvTable null = read_csv(dir / "out" / "null.csv", {"node", "s0", "s1", "s2"});
  EXPECT_EQ(null.columns.size(), 4u);
  std::vector<char> used(static_cast<std::size_t>(nodes.rows.rows()), 0);
  bool some_virtual = false;
  for (Eigen::Index t = 0; t < cells.rows.rows(); ++t) {
    int true_nodes = 0;
    for (const char* c : {"n0", "n1", "n2", "n3"}) {
      const auto i = static_cast<std::size_t>(cells.rows(t, cells.find(c)));
      used[i] = 1;
      true_nodes += nodes.column("virtual")(static_cast<Eigen::Index>(i)) == 0;
      some_virtual |= nodes.column("virtual")(static_cast<Eigen::Index>(i)) == 1;
    }
    ASSERT_GE(true_nodes, 1);  // specimen cells: at least one true node
  }
  EXPECT_TRUE(some_virtual);  // ... and the fringe that touches the padding
  EXPECT_EQ(static_cast<double>(null.rows.rows()), std::count(used.begin(), used.end(), 1));
  const Json summary = read_json(dir / "out" / "summary.json");
  EXPECT_EQ(summary["field"], "local");
  EXPECT_EQ(summary["null_surrogates"], 3);
  EXPECT_GT(summary["local_sigma_m"].get<double>(), 0);  // 5·d50 of the radius column
  ASSERT_EQ(run("vortices --hhd " + (dir / "out").string() + " --out " + (dir / "vort").string()), 0);
  const Json v = read_json(dir / "vort" / "summary.json");
  EXPECT_EQ(v["parameters"]["threshold"], "null");
  EXPECT_EQ(v["parameters"]["null_surrogates"], 3);
  for (const auto& s : v["sections"]) EXPECT_LE(s["expected_false"].get<double>(), 0.1);
  ASSERT_EQ(run("vortices --threshold range --hhd " + (dir / "out").string() + " --out " + (dir / "vort_range").string()), 0);
  EXPECT_EQ(read_json(dir / "vort_range" / "summary.json")["parameters"]["threshold"], "range");
  // Bad combinations and values.
  const std::string out = " --out " + (dir / "bad").string();
  EXPECT_EQ(run("hhd" + in + out + " --null 2 --curl-curl"), 2);
  EXPECT_EQ(run("hhd" + in + out + " --field vortex"), 2);
  EXPECT_EQ(run("hhd" + in + out + " --field local --local-sigma -1"), 2);
  EXPECT_EQ(run("hhd" + in + out + " --null -1"), 2);
  write(dir / "nor.csv", "x,y,z,dx,dy,dz\n0,0,0,0,0,0\n1,0,0,0,0,0\n0,1,0,0,0,0\n0,0,1,0,0,0\n");
  EXPECT_EQ(run("hhd --no-virtual --field local --input " + (dir / "nor.csv").string() + out), 2);  // no r, no σ
  EXPECT_FALSE(fs::exists(dir / "bad"));
  EXPECT_EQ(run("vortices --threshold null --hhd " + (dir / "out").string() + " --out " + (dir / "vort_bad").string() +
                " --null-false -1"),
            2);
}


// --increment K and K:J read the k-step columns of a snapshot (scenario output.increment_steps):
// K:J decomposes dx_K − dx_J, and summary.json gives the window's DEM steps from the
// `# increments` line. Here dx_2 = 3·dx_1, so 2:1 gives twice the 1-step field: v doubles.
TEST(HhdCli, IncrementWindowsOfASnapshot) {
  const fs::path dir = scratch("windows");
  const Eigen::MatrixXd p = jittered_box(3, 10, 0.25, 6) * 0.02;
  std::string s = "# box 0 0 0 0.02 0.02 0.02\n# eps1 0.01 step 300 time 1e-4\n# increments window 300 steps 1:1 2:2\n"
                  "x,y,z,r,dx,dy,dz,dx_1,dy_1,dz_1,dx_2,dy_2,dz_2\n";
  for (Eigen::Index i = 0; i < p.cols(); ++i) {
    const double y = p(1, i) - 0.01, x = p(0, i) - 0.01;
    const double d1[3] = {-1e-6 * y, 1e-6 * x, 0.0};
    for (double v : {p(0, i), p(1, i), p(2, i), 5e-4, 0.0, 0.0, 0.0, d1[0], d1[1], d1[2], 3 * d1[0], 3 * d1[1], 3 * d1[2]}) {
      append_number(s, v);
      s += ',';
    }
    s.back() = '\n';
  }
  write(dir / "snap.csv", s);
  const std::string in = " --no-virtual --no-paraview --input " + (dir / "snap.csv").string();
  ASSERT_EQ(run("hhd" + in + " --increment 1 --out " + (dir / "w1").string()), 0);
  ASSERT_EQ(run("hhd" + in + " --increment 2:1 --out " + (dir / "w21").string()), 0);
  EXPECT_EQ(read_json(dir / "w1" / "summary.json")["increment_steps"], 1);
  EXPECT_EQ(read_json(dir / "w21" / "summary.json")["increment_steps"], 1);
  EXPECT_EQ(read_json(dir / "w21" / "summary.json")["increment"], "dx_2:1");
  const Eigen::VectorXd v1 = read_csv(dir / "w1" / "nodes.csv", {"vz"}).column("vz");
  const Eigen::VectorXd v21 = read_csv(dir / "w21" / "nodes.csv", {"vz"}).column("vz");
  EXPECT_GT(v1.cwiseAbs().maxCoeff(), 0.0);
  EXPECT_LT((v21 - 2 * v1).cwiseAbs().maxCoeff(), 1e-12 * v1.cwiseAbs().maxCoeff());
  ASSERT_EQ(run("hhd" + in + " --out " + (dir / "w0").string()), 0);
  EXPECT_EQ(read_json(dir / "w0" / "summary.json")["increment_steps"], 300);
  for (const char* bad : {"1:2", "1:1", "0", "3", "2:", "x"})
    EXPECT_EQ(run("hhd" + in + " --increment " + bad + " --out " + (dir / "bad").string()), 2) << bad;
}

}  // namespace
}  // namespace gh::test
