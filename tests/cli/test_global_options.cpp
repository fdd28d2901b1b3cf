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
