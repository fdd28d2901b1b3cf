// ParaView itself opens what grainhodge writes for it: every .xdmf of a short run (specimen,
// particles, walls, membrane), of the HHD (mesh) and of the vortices (extrema, lines, maps) goes
// through ParaView's own readers (pvpython scripts/paraview_check.py, Debian's paraview), and the
// counts, array names and ranges ParaView reports are compared with the CSV files the same
// commands wrote.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <string>

#include "core/atomic_file.hpp"
#include "core/csv.hpp"
#include "core/json.hpp"
#include "io/vortex_tables.hpp"

namespace fs = std::filesystem;

namespace {

const fs::path kSource(GH_SOURCE_DIR);

int shell(const std::string& command, const fs::path& log) {
  const int status = std::system((command + " > " + log.string() + " 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

int gh_run(const std::string& args, const fs::path& log) { return shell(std::string(GH_CLI_PATH) + " --quiet --threads 1 " + args, log); }

// ParaView's [min, max] of component c of an array, as paraview_check.py reports it.
std::pair<double, double> range(const gh::Json& file, const char* where, const char* name, int c = 0) {
  const auto& r = file.at(where).at(name).at("range").at(c);
  return {r.at(0).get<double>(), r.at(1).get<double>()};
}

void expect_range(const gh::Json& file, const char* where, const char* name, const Eigen::VectorXd& values, int c = 0) {
  const auto [lo, hi] = range(file, where, name, c);
  const double scale = std::max(values.cwiseAbs().maxCoeff(), 1e-300);
  EXPECT_NEAR(lo, values.minCoeff(), 1e-9 * scale) << name;
  EXPECT_NEAR(hi, values.maxCoeff(), 1e-9 * scale) << name;
}

}  // namespace

TEST(ParaView, OpensEveryFileWithWhatTheCsvFilesHold) {
  ASSERT_EQ(std::system("command -v pvpython > /dev/null"), 0) << "pvpython not found: scripts/setup.sh installs Debian's paraview";
  const fs::path d = fs::temp_directory_path() / ("gh_paraview_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  const fs::path log = d / "log";
  // A short plane strain run with its ParaView series.
  ASSERT_EQ(gh_run("specimen " + (kSource / "examples" / "specimen_small.toml").string() + " --out " + (d / "specimen").string(), log), 0)
      << gh::read_file(log);
  std::string scenario = gh::read_file(kSource / "examples" / "plane_strain_small.toml");
  const auto replace_line = [&](const std::string& key, const std::string& line) {
    const std::size_t at = scenario.find("\n" + key + " ");
    ASSERT_NE(at, std::string::npos) << key;
    scenario.replace(at + 1, scenario.find('\n', at + 1) - at - 1, line);
  };
  replace_line("packing", "packing = \"" + (d / "specimen" / "specimen.csv").string() + "\"");
  replace_line("final_strain", "final_strain = 0.015");
  replace_line("snapshot_strains", "snapshot_strains = [0.0, 0.01, 0.015]\ncontacts = true");
  gh::write_file_atomic(d / "run.toml", scenario);
  ASSERT_EQ(gh_run("run " + (d / "run.toml").string() + " --out " + (d / "run").string(), log), 0) << gh::read_file(log);
  // The HHD and the vortices of the committed LAMMPS dump (small and quick).
  ASSERT_EQ(gh_run("convert " + (kSource / "tests" / "data" / "lammps" / "settle.lammpstrj").string() + " --out " + (d / "snap.csv").string(),
                   log),
            0)
      << gh::read_file(log);
  ASSERT_EQ(gh_run("hhd --input " + (d / "snap.csv").string() + " --out " + (d / "hhd").string() +
                       " --virtual-distance 0.005 --virtual-spacing 0.001 --virtual-radius 0.02 --cells specimen",
                   log),
            0)
      << gh::read_file(log);
  ASSERT_EQ(gh_run("vortices --hhd " + (d / "hhd").string() + " --out " + (d / "vortices").string(), log), 0) << gh::read_file(log);
  // The analysis' strong force network and Delaunay strain of the last snapshot.
  ASSERT_EQ(gh_run("analyze " + (d / "run").string() + " --strain-mesh", log), 0) << gh::read_file(log);

  const std::vector<fs::path> files = {d / "specimen" / "specimen.xdmf", d / "run" / "snapshots" / "particles.xdmf",
                                       d / "run" / "snapshots" / "walls.xdmf", d / "run" / "snapshots" / "membrane.xdmf",
                                       d / "hhd" / "mesh.xdmf", d / "vortices" / "extrema.xdmf", d / "vortices" / "lines.xdmf",
                                       d / "vortices" / "maps.xdmf", d / "run" / "analysis" / "network" / "eps_0.0150.xdmf",
                                       d / "run" / "analysis" / "strain" / "eps_0.0150.xdmf"};
  std::string command = "pvpython " + (kSource / "scripts" / "paraview_check.py").string();
  for (const auto& f : files) command += " " + f.string();
  ASSERT_EQ(shell(command + " 2> " + (d / "pv.err").string(), d / "pv.json"), 0) << gh::read_file(d / "pv.err");
  const gh::Json pv = gh::read_json(d / "pv.json");
  for (const auto& f : files) {
    ASSERT_TRUE(pv.contains(f.string())) << f;
    EXPECT_FALSE(pv.at(f.string()).contains("error")) << f;
    EXPECT_GT(pv.at(f.string()).at("points").get<long>(), 0) << f;
  }
  const auto& specimen = pv.at(files[0].string());
  const gh::CsvTable packing = gh::read_csv(d / "specimen" / "specimen.csv", {"r"});
  EXPECT_EQ(specimen.at("points").get<long>(), packing.rows.rows());
  expect_range(specimen, "point_arrays", "radius", packing.column("r"));

  // The particles' series: one time step per snapshot (ε1), the last snapshot's values.
  const auto& particles = pv.at(files[1].string());
  EXPECT_EQ(particles.at("timesteps").size(), 3u);
  EXPECT_NEAR(particles.at("timesteps").back().get<double>(), 0.015, 1e-3);
  const gh::CsvTable last = gh::read_csv(d / "run" / "snapshots" / "eps_0.0150.csv", {"id", "r", "vx", "vy", "vz", "contacts"});
  EXPECT_EQ(particles.at("points").get<long>(), last.rows.rows());
  for (const char* name : {"id", "radius", "contacts", "velocity", "angular_velocity", "rotation", "displacement", "increment"})
    EXPECT_TRUE(particles.at("point_arrays").contains(name)) << name;
  expect_range(particles, "point_arrays", "id", last.column("id"));
  expect_range(particles, "point_arrays", "radius", last.column("r"));
  expect_range(particles, "point_arrays", "contacts", last.column("contacts"));
  for (int c = 0; c < 3; ++c) expect_range(particles, "point_arrays", "velocity", last.column(std::string("v") + "xyz"[c]), c);
  EXPECT_EQ(particles.at("point_arrays").at("velocity").at("components").get<int>(), 3);

  // Plane strain behind the membrane: the plates and the z walls are walls (faces 2..5).
  const auto& walls = pv.at(files[2].string());
  EXPECT_EQ(walls.at("cells").get<long>(), 4);
  EXPECT_EQ(range(walls, "cell_arrays", "face").first, 2.0);
  EXPECT_EQ(range(walls, "cell_arrays", "face").second, 5.0);
  EXPECT_GT(pv.at(files[3].string()).at("cells").get<long>(), 100);

  // The HHD mesh: every node of nodes.csv, its potentials' ranges.
  const auto& mesh = pv.at(files[4].string());
  const gh::CsvTable nodes = gh::read_csv(d / "hhd" / "nodes.csv", {"u", "vz", "virtual"});
  EXPECT_EQ(mesh.at("points").get<long>(), nodes.rows.rows());
  expect_range(mesh, "point_arrays", "u", nodes.column("u"));
  expect_range(mesh, "point_arrays", "virtual", nodes.column("virtual"));
  for (const char* name : {"xi", "grad_u", "curl_v", "h", "volume"}) EXPECT_TRUE(mesh.at("cell_arrays").contains(name)) << name;

  // The vortices: one point per extremum, its persistence; one polyline per line.
  const auto& extrema = pv.at(files[5].string());
  const auto ex = gh::io::parse_extrema_csv(gh::read_file(d / "vortices" / "extrema.csv"), "extrema.csv");
  EXPECT_EQ(extrema.at("points").get<long>(), static_cast<long>(ex.size()));
  Eigen::VectorXd persistence(static_cast<Eigen::Index>(ex.size()));
  for (std::size_t k = 0; k < ex.size(); ++k) persistence(static_cast<Eigen::Index>(k)) = ex[k].persistence;
  if (!ex.empty()) expect_range(extrema, "point_arrays", "persistence", persistence);
  // lines.csv: one polyline per line, as many points as the file's rows.
  const auto lines = gh::io::parse_lines_csv(gh::read_file(d / "vortices" / "lines.csv"), "lines.csv");
  long line_points = 0;
  for (const auto& line : lines) line_points += static_cast<long>(line.points.size());
  EXPECT_EQ(pv.at(files[6].string()).at("cells").get<long>(), static_cast<long>(lines.size()));
  EXPECT_EQ(pv.at(files[6].string()).at("points").get<long>(), line_points);
  EXPECT_TRUE(pv.at(files[7].string()).at("point_arrays").contains("vz"));
  // The strong network: one segment per strong contact; the strain mesh: one point per sphere.
  const auto& network = pv.at(files[8].string());
  const auto strong = gh::read_csv(d / "run" / "analysis" / "micromechanics.csv", {"sphere_contacts"});
  EXPECT_GT(network.at("cells").get<long>(), 0);
  EXPECT_LT(network.at("cells").get<long>(), static_cast<long>(strong.column("sphere_contacts")(2)));  // the last snapshot's row
  EXPECT_GT(range(network, "cell_arrays", "relative_force").first, 1.0);  // all above the mean
  const auto& strain = pv.at(files[9].string());
  EXPECT_EQ(strain.at("points").get<long>(), last.rows.rows());
  for (const char* name : {"strain", "volumetric_strain", "shear_strain"}) EXPECT_TRUE(strain.at("cell_arrays").contains(name)) << name;

  // `report --paraview` renders the run's particles and a v_z section with its centres through
  // ParaView: two pictures of the requested size that are not blank.
  fs::create_directories(d / "vort");
  fs::copy(d / "vortices", d / "vort" / "eps_0.0150", fs::copy_options::recursive);
  ASSERT_EQ(gh_run("report " + (d / "run").string() + " --vortices " + (d / "vort").string() + " --out " + (d / "fig").string() +
                       " --paraview",
                   log),
            0)
      << gh::read_file(log);
  const std::string look = "/usr/bin/python3 -c \"import sys, matplotlib.image as m; a = m.imread(sys.argv[1]); "
                           "print(a.shape[1], a.shape[0], float(a[..., :3].std()))\" ";
  for (const char* picture : {"paraview_particles.png", "paraview_vz.png"}) {
    ASSERT_TRUE(fs::exists(d / "fig" / picture)) << picture << "\n" << gh::read_file(log);
    ASSERT_EQ(shell(look + (d / "fig" / picture).string(), d / "look.txt"), 0) << gh::read_file(d / "look.txt");
    int width = 0, height = 0;
    double spread = 0;
    ASSERT_EQ(std::sscanf(gh::read_file(d / "look.txt").c_str(), "%d %d %lf", &width, &height, &spread), 3);
    EXPECT_EQ(width, 1000) << picture;
    EXPECT_EQ(height, 1400) << picture;
    EXPECT_GT(spread, 0.05) << picture;  // colours, not an empty (white) view
  }
  fs::remove_all(d);
}
