// `grainhodge report` on a synthetic run: every figure whose input exists is drawn as PNG and PDF,
// missing inputs are skipped with a notice, a missing run directory is an input error.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>

#include "synthetic_run.hpp"

using namespace gh::analysis::testing;
namespace fs = std::filesystem;

namespace {

bool have_matplotlib() {
  std::string out;
  return run_command("/usr/bin/python3 -c 'import numpy, matplotlib'", out) == 0;
}

std::uintmax_t size_of(const fs::path& p) {
  std::error_code ec;
  const auto n = fs::file_size(p, ec);
  return ec ? 0 : n;
}

}  // namespace

TEST(ReportCli, DrawsEveryFigureOfASyntheticRun) {
  if (!have_matplotlib()) GTEST_SKIP() << "/usr/bin/python3 lacks numpy or matplotlib";
  const fs::path run = fs::temp_directory_path() / ("gh_analysis_report_run_" + std::to_string(getpid()));
  make_synthetic_run(run, PlantedBand{});
  std::string out;
  ASSERT_EQ(run_command(std::string(GH_CLI_PATH) + " --quiet analyze " + run.string(), out), 0) << out;
  ASSERT_EQ(run_command(std::string(GH_CLI_PATH) + " report " + run.string(), out), 0) << out;
  for (const char* name : {"fig2_friction_volumetric", "fig3_maps_eps_0.0150", "fig3_maps_eps_0.2000",
                           "fig4_lines_eps_0.0500", "fig5_vz_eps_0.0500_z10.0mm", "fig5_vz_overview", "precursor",
                           "shear_zone"})
    for (const char* ext : {".png", ".pdf"}) EXPECT_GT(size_of(run / "figures" / (std::string(name) + ext)), 1000u) << name << ext;
  // The 1.5 % snapshot has extrema but no v_z section map: nothing drawn for it, and no failure.
  EXPECT_FALSE(fs::exists(run / "figures" / "fig5_vz_eps_0.0150_z10.0mm.png"));
  fs::remove_all(run);
}

TEST(ReportCli, SkipsMissingInputsWithANotice) {
  if (!have_matplotlib()) GTEST_SKIP() << "/usr/bin/python3 lacks numpy or matplotlib";
  const fs::path run = fs::temp_directory_path() / ("gh_analysis_report_empty_" + std::to_string(getpid()));
  fs::remove_all(run);
  fs::create_directories(run);
  std::string out;
  ASSERT_EQ(run_command(std::string(GH_CLI_PATH) + " report " + run.string(), out), 0) << out;
  EXPECT_NE(out.find("timeseries.csv: missing"), std::string::npos) << out;
  EXPECT_NE(out.find("skipping Fig. 3"), std::string::npos) << out;
  EXPECT_NE(out.find("skipping Fig. 5"), std::string::npos) << out;
  fs::remove_all(run);
}

TEST(ReportCli, ScriptFromTheEnvironmentComesFirst) {
  // A stand-in script records its arguments: GH_REPORT_SCRIPT wins over the source tree's report.py.
  const fs::path dir = fs::temp_directory_path() / ("gh_analysis_report_env_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  write_text(dir / "fake.py", "import sys\nopen(sys.argv[0] + '.args', 'w').write(' '.join(sys.argv[1:]))\n");
  std::string out;
  ASSERT_EQ(run_command("GH_REPORT_SCRIPT=" + (dir / "fake.py").string() + " " + GH_CLI_PATH + " report " + dir.string() +
                            " --out " + (dir / "figs").string(),
                        out),
            0)
      << out;
  EXPECT_EQ(gh::read_file(dir / "fake.py.args"), dir.string() + " --out " + (dir / "figs").string());
  fs::remove_all(dir);
}

TEST(ReportCli, MissingRunDirectoryIsAnInputError) {
  std::string out;
  EXPECT_EQ(run_command(std::string(GH_CLI_PATH) + " report /nonexistent/run", out), 2);
  EXPECT_NE(out.find("/nonexistent/run"), std::string::npos) << out;
}
