#include "analysis/report_script.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>

extern char** environ;

namespace gh::analysis {

std::vector<std::filesystem::path> report_script_candidates() {
  std::vector<std::filesystem::path> candidates;
  if (const char* env = std::getenv("GH_REPORT_SCRIPT"); env && *env) candidates.emplace_back(env);
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const auto dir = exe.parent_path();
    candidates.push_back(dir.parent_path() / "share" / "grainhodge" / "report.py");
    candidates.push_back(dir.parent_path().parent_path().parent_path() / "scripts" / "report.py");
  }
  candidates.emplace_back(GH_REPORT_SCRIPT_SOURCE);
  return candidates;
}

std::optional<std::filesystem::path> find_report_script() {
  for (const auto& c : report_script_candidates()) {
    std::error_code ec;
    if (std::filesystem::is_regular_file(c, ec)) return c;
  }
  return std::nullopt;
}

int run_program(const std::string& program, const std::vector<std::string>& args) {
  std::vector<std::string> argv_storage;
  argv_storage.push_back(program);
  argv_storage.insert(argv_storage.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_storage) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawnp(&pid, program.c_str(), nullptr, nullptr, argv.data(), environ) != 0) return 127;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return 127;
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

}  // namespace gh::analysis
