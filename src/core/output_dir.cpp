#include "core/output_dir.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

#include "core/error.hpp"

namespace gh {

namespace {

namespace fs = std::filesystem;

constexpr const char* kLockName = ".grainhodge.lock";

std::string os_reason() { return std::strerror(errno); }

// The checks that need no lock: a folder (or nothing) at `dir`, empty unless reused, with a parent
// that exists or can be created. Returns whether `dir` exists.
bool check_place(const fs::path& dir, OutputDir::Existing existing, const std::string& what, const std::string& hint) {
  std::error_code ec;
  const auto st = fs::status(dir, ec);
  if (ec == std::errc::not_a_directory)
    throw OutputError(what + " '" + dir.string() + "': a part of the path is a file, not a folder");
  if (ec && ec != std::errc::no_such_file_or_directory)
    throw OutputError(what + " '" + dir.string() + "': " + ec.message());
  if (!fs::exists(st)) return false;
  if (!fs::is_directory(st)) throw OutputError(what + " '" + dir.string() + "' exists and is not a folder");
  if (existing == OutputDir::Existing::refuse_nonempty) {
    for (const auto& e : fs::directory_iterator(dir, ec))
      if (e.path().filename() != kLockName) throw OutputError(what + " '" + dir.string() + "' is not empty (" + hint + ")");
    if (ec) throw OutputError(what + " '" + dir.string() + "' cannot be read: " + ec.message());
  }
  return true;
}

// Writes and removes a probe file: permissions, read-only mounts and a full disk show up here,
// before the work, rather than when the first result is written.
void probe_writable(const fs::path& dir, const std::string& what) {
  const fs::path probe = dir / (".grainhodge.probe." + std::to_string(::getpid()));
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw OutputError(what + " '" + dir.string() + "' is not writable: " + os_reason());
  const bool wrote = ::write(fd, "x", 1) == 1;
  const std::string reason = wrote ? "" : os_reason();
  ::close(fd);
  ::unlink(probe.c_str());
  if (!wrote) throw OutputError(what + " '" + dir.string() + "' is not writable: " + reason);
}

}  // namespace

void OutputDir::check(const fs::path& dir, Existing existing, const std::string& what, const std::string& hint) {
  if (check_place(dir, existing, what, hint)) {
    probe_writable(dir, what);
    return;
  }
  // Absent: the nearest existing ancestor must be a writable folder.
  fs::path parent = fs::absolute(dir).parent_path();
  while (!parent.empty() && !fs::exists(parent) && parent != parent.root_path()) parent = parent.parent_path();
  if (!fs::is_directory(parent)) throw OutputError(what + " '" + dir.string() + "': '" + parent.string() + "' is not a folder");
  if (::access(parent.c_str(), W_OK | X_OK) != 0)
    throw OutputError(what + " '" + dir.string() + "' cannot be created: '" + parent.string() + "': " + os_reason());
}

OutputDir OutputDir::claim(const fs::path& dir, Existing existing, const std::string& what, const std::string& hint) {
  const bool existed = check_place(dir, existing, what, hint);
  fs::path created_root;  // the outermost folder this claim creates, removed again if refused
  if (!existed) {
    for (fs::path p = fs::absolute(dir).lexically_normal(); !p.empty() && !fs::exists(p); p = p.parent_path()) {
      created_root = p;
      if (p == p.parent_path()) break;
    }
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) throw OutputError(what + " '" + dir.string() + "' cannot be created: " + ec.message());
  }
  try {
    probe_writable(dir, what);
  } catch (...) {
    if (!existed) fs::remove_all(created_root);
    throw;
  }
  const fs::path lock = dir / kLockName;
  const int fd = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) throw OutputError(what + " '" + dir.string() + "': cannot create " + lock.string() + ": " + os_reason());
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    char pid[32] = {};
    const ssize_t n = ::pread(fd, pid, sizeof pid - 1, 0);
    ::close(fd);
    throw OutputError(what + " '" + dir.string() + "' is in use by another grainhodge command" +
                      (n > 0 ? " (process " + std::string(pid, static_cast<std::size_t>(n)) + ")" : std::string()));
  }
  const std::string me = std::to_string(::getpid());
  if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, me.data(), me.size(), 0) != static_cast<ssize_t>(me.size())) {
    // The pid is only for the message of a second command; the lock holds without it.
  }
  return OutputDir(dir, created_root, fd);
}

OutputDir::OutputDir(OutputDir&& other) noexcept
    : dir_(std::move(other.dir_)), created_root_(std::move(other.created_root_)), lock_fd_(other.lock_fd_) {
  other.created_root_.clear();
  other.lock_fd_ = -1;
}

OutputDir::~OutputDir() {
  if (lock_fd_ >= 0) {
    // Unlinked while still held: a second command that opened the old file finds it locked until
    // we close, then takes a lock on a file nobody else will see; both are harmless.
    ::unlink((dir_ / kLockName).c_str());
    ::close(lock_fd_);
  }
  if (!created_root_.empty()) {
    std::error_code ec;
    fs::remove_all(created_root_, ec);
  }
}

}  // namespace gh
