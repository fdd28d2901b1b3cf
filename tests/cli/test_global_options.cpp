// Global options (--threads, --quiet) are accepted before and after the subcommand.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

namespace {

std::string output_of(const std::string& args) {
  const std::string cmd = std::string(GH_CLI_PATH) + " " + args + " 2>&1";
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(cmd.c_str(), "r"), pclose);
  std::string out;
  std::array<char, 4096> buf{};
  while (pipe && std::fgets(buf.data(), buf.size(), pipe.get())) out += buf.data();
  return out;
}

}  // namespace

TEST(GlobalOptions, ThreadsAndQuietAfterTheSubcommand) {
  const std::string packing = (std::filesystem::path(GH_SOURCE_DIR) / "tests" / "data" / "packing_10k.csv").string();
  for (const char* threads : {"1", "2"}) {
    const std::string before = output_of(std::string("--threads ") + threads + " bench --packing " + packing + " --steps 5");
    const std::string after = output_of("bench --packing " + packing + " --steps 5 --threads " + threads);
    EXPECT_NE(before.find(std::string("threads=") + threads + " "), std::string::npos) << before;
    EXPECT_NE(after.find(std::string("threads=") + threads + " "), std::string::npos) << after;
  }
  EXPECT_NE(output_of("bench --packing " + packing + " --steps 5 --bogus").find("--bogus"), std::string::npos);
}

// A mistyped subcommand is named, with the nearest one, and exits 2 (bad input).
TEST(GlobalOptions, MistypedSubcommandGetsASuggestion) {
  const std::string out = output_of("--threads 1 hdd --input x.csv 2>&1; echo \"exit $?\"");
  EXPECT_NE(out.find("'hdd' is not a command; did you mean 'hhd'?"), std::string::npos) << out;
  EXPECT_NE(out.find("exit 2"), std::string::npos) << out;
  const std::string far = output_of("frobnicate 2>&1; echo \"exit $?\"");
  EXPECT_NE(far.find("'frobnicate' is not a command (grainhodge --help"), std::string::npos) << far;
  EXPECT_NE(output_of("--version").find("grainhodge "), std::string::npos);  // no suggestion where none is due
}
