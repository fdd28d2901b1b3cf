// The README's main job, `grainhodge run --out DIR`, end to end: every promised file exists and is
// well formed (CSV headers, JSON parses, every ParaView .xdmf matches the HDF5 arrays it references,
// PNGs are PNGs).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/atomic_file.hpp"
#include "core/csv.hpp"
#include "core/json.hpp"
#include "../io/xdmf_check.hpp"

namespace fs = std::filesystem;

namespace {

std::string head(const fs::path& p, std::size_t n) {
  std::ifstream in(p, std::ios::binary);
  std::string s(n, '\0');
  in.read(s.data(), static_cast<std::streamsize>(n));
  s.resize(static_cast<std::size_t>(in.gcount()));
  return s;
}

std::string first_line(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  return line;
}

std::size_t count_with_extension(const fs::path& dir, const std::string& ext) {
  std::size_t n = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().extension() == ext) ++n;
  return n;
}

}  // namespace

TEST(Quickstart, BuiltInExampleProducesEveryPromisedFile) {
  const fs::path dir = fs::temp_directory_path() / ("gh_quickstart_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const std::string cmd = std::string(GH_CLI_PATH) + " --threads 1 --quiet run --out " + dir.string() + " > " +
                          (dir.string() + ".log") + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << gh::read_file(dir.string() + ".log");
  // Refuses to overwrite the finished run.
  EXPECT_NE(std::system((std::string(GH_CLI_PATH) + " --quiet run --out " + dir.string() + " 2>/dev/null").c_str()), 0);

  // Small enough for a demo (it was 141 MB, 127 MB of it the cells as CSV).
  std::uintmax_t bytes = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) bytes += e.file_size();
  EXPECT_LT(bytes, 60u << 20) << bytes << " bytes";
  EXPECT_TRUE(fs::exists(dir / "run.log"));

  // Specimen and test.
  gh::read_csv(dir / "specimen" / "specimen.csv", {"x", "y", "z", "r"});
  gh::read_json(dir / "specimen" / "specimen.json");
  EXPECT_NO_THROW(gh::testing::check_xdmf(dir / "specimen" / "specimen.xdmf"));
  const auto ts = gh::read_csv(dir / "timeseries.csv", {"step", "time", "eps1", "sigma1", "sigma2", "sigma3", "phi_deg",
                                                        "epsv", "void_ratio", "coordination", "unbalanced", "inertial_number"});
  EXPECT_GT(ts.rows.rows(), 50);
  gh::read_json(dir / "summary.json");
  const std::vector<std::string> strains = {"0.0150", "0.0300", "0.0500", "0.1000"};
  for (const auto& eps : strains) {
    const std::string label = "eps_" + eps;
    const auto snap = gh::read_csv(dir / "snapshots" / (label + ".csv"), {"id", "x", "y", "z", "r", "dx", "dy", "dz", "contacts"});
    EXPECT_GT(snap.rows.rows(), 1000) << label;
    // HHD and vortices at every snapshot.
    gh::read_csv(dir / "hhd" / label / "nodes.csv", {"x", "y", "z", "u", "vx", "vy", "vz", "virtual"});
    // The cells are in mesh.h5 only (cells.csv is written on request: `hhd --cells-csv`).
    EXPECT_FALSE(fs::exists(dir / "hhd" / label / "cells.csv")) << label;
    EXPECT_EQ(gh::xdmf::read_h5_dataset(dir / "hhd" / label / "mesh.h5", "/mesh/cells").dims.at(1), 4u) << label;
    const auto hhd = gh::read_json(dir / "hhd" / label / "summary.json");
    EXPECT_FALSE(hhd.empty());
    EXPECT_NO_THROW(gh::testing::check_xdmf(dir / "hhd" / label / "mesh.xdmf"));
    EXPECT_EQ(first_line(dir / "vortices" / label / "extrema.csv"), "section_z,x,y,value,kind,persistence,diameter,circulation");
    EXPECT_EQ(first_line(dir / "vortices" / label / "lines.csv"), "line_id,kind,x,y,z");
    gh::read_json(dir / "vortices" / label / "summary.json");
    for (const char* f : {"maps.xdmf", "lines.xdmf", "extrema.xdmf"})
      EXPECT_NO_THROW(gh::testing::check_xdmf(dir / "vortices" / label / f)) << label << " " << f;
  }
  // The particle and wall series: a step per snapshot.
  for (const char* f : {"particles.xdmf", "walls.xdmf"}) {
    std::size_t steps = 0;
    EXPECT_NO_THROW(steps = gh::testing::check_xdmf(dir / "snapshots" / f).size()) << f;
    EXPECT_GE(steps, strains.size()) << f;
  }
  // Every ParaView file of the run is readable (the ones above and any other), and no other kind is written.
  std::size_t n_xdmf = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().extension() == ".xdmf") {
      ++n_xdmf;
      EXPECT_NO_THROW(gh::testing::check_xdmf(e.path())) << e.path();
    }
  EXPECT_GE(n_xdmf, 1 + 2 + strains.size() * 4);
  EXPECT_EQ(count_with_extension(dir, ".vtk") + count_with_extension(dir, ".vtu") + count_with_extension(dir, ".vti") +
                count_with_extension(dir, ".pvd"),
            0u);
  std::size_t temporaries = 0;  // every file is written under a temporary name and renamed
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().filename().string().find(".tmp.") != std::string::npos) ++temporaries;
  EXPECT_EQ(temporaries, 0u);
  // Analysis tables and figures.
  gh::read_json(dir / "analysis" / "summary.json");
  EXPECT_TRUE(fs::exists(dir / "analysis" / "shear_zone.csv"));
  EXPECT_TRUE(fs::exists(dir / "analysis" / "precursor.csv"));
  for (const char* fig : {"fig2_friction_volumetric.png", "precursor.png", "fig3_maps_eps_0.1000.png"})
    EXPECT_EQ(head(dir / "figures" / fig, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << fig;
  EXPECT_GE(count_with_extension(dir / "figures", ".pdf"), 5u);
  fs::remove_all(dir);
  fs::remove(dir.string() + ".log");
}
