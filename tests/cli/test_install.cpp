// `cmake --install`: the installed program runs, finds the installed report script (not the
// source tree's), and the installed examples find the packing they refer to.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "core/atomic_file.hpp"

namespace fs = std::filesystem;

namespace {

int sh(const std::string& cmd, const fs::path& log) {
  const int status = std::system((cmd + " > " + log.string() + " 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

TEST(Install, InstalledProgramFindsItsScriptAndExamples) {
  const fs::path prefix = fs::temp_directory_path() / ("gh_install_" + std::to_string(::getpid()));
  const fs::path log = prefix.string() + ".log";
  fs::remove_all(prefix);
  ASSERT_EQ(sh("cmake --install " + std::string(GH_BUILD_DIR) + " --prefix " + prefix.string(), log), 0) << gh::read_file(log);
  const fs::path exe = prefix / "bin" / "grainhodge", share = prefix / "share" / "grainhodge";
  for (const fs::path& f : {exe, share / "report.py", share / "paraview_render.py", share / "examples" / "plane_strain_paper.toml",
                            share / "tests" / "data" / "packing_10k.csv", prefix / "share" / "doc" / "grainhodge" / "LICENSE"})
    EXPECT_TRUE(fs::is_regular_file(f)) << f;
  ASSERT_EQ(sh(exe.string() + " --version", log), 0) << gh::read_file(log);
  EXPECT_NE(gh::read_file(log).find("grainhodge"), std::string::npos);
  // The report script found is the installed one, not the source tree's: a stand-in put there runs.
  const std::string real = gh::read_file(share / "report.py");
  gh::write_file_atomic(share / "report.py", "import sys\nprint('installed report script', sys.argv[1])\n");
  fs::create_directories(prefix / "run");
  EXPECT_EQ(sh("env -u GH_REPORT_SCRIPT " + exe.string() + " report " + (prefix / "run").string(), log), 0) << gh::read_file(log);
  EXPECT_NE(gh::read_file(log).find("installed report script"), std::string::npos) << gh::read_file(log);
  gh::write_file_atomic(share / "report.py", real);
  // An installed example resolves its packing (refused only by the tiny memory limit, after the
  // scenario and the packing were read).
  EXPECT_EQ(sh(exe.string() + " --memory-limit 1e-6 run " + (share / "examples" / "plane_strain_servo_10k.toml").string() +
                   " --out " + (prefix / "out").string(),
               log),
            2);
  EXPECT_NE(gh::read_file(log).find("would need about"), std::string::npos) << gh::read_file(log);
  fs::remove_all(prefix);
  fs::remove(log);
}
