#pragma once
// An output folder claimed by one command before it does any work: a folder that cannot be written,
// is in use or would be overwritten by mistake is refused at once (OutputError, exit code 3), and a
// command refused after the claim (bad input found later) leaves no folder behind.
#include <filesystem>
#include <string>

namespace gh {

class OutputDir {
 public:
  enum class Existing {
    refuse_nonempty,  // a new result: the folder must be absent or empty (without --force)
    reuse,            // --force, --resume, or a folder the command adds to (analysis into a run)
  };

  // Creates `dir` if needed, proves it writable (a probe file written and removed) and locks it
  // (flock on DIR/.grainhodge.lock) against a second grainhodge command writing there. `what`
  // names the option in messages ("--out"). `hint` is appended to the not-empty message.
  static OutputDir claim(const std::filesystem::path& dir, Existing existing, const std::string& what = "--out",
                         const std::string& hint = "use --force to write into it anyway");

  // The same checks without holding the lock, for a command that hands the folder to a child
  // process (the built-in example); nothing is created.
  static void check(const std::filesystem::path& dir, Existing existing, const std::string& what = "--out",
                    const std::string& hint = "use --force to write into it anyway");

  OutputDir(OutputDir&& other) noexcept;
  OutputDir& operator=(OutputDir&&) = delete;
  OutputDir(const OutputDir&) = delete;
  ~OutputDir();

  // Marks the work as begun: from now on the folder stays, whatever happens. Until then the
  // destructor removes a folder that claim() created (and only such a folder).
  void keep() { created_root_.clear(); }
  const std::filesystem::path& path() const { return dir_; }

 private:
  OutputDir(std::filesystem::path dir, std::filesystem::path created_root, int lock_fd)
      : dir_(std::move(dir)), created_root_(std::move(created_root)), lock_fd_(lock_fd) {}
  std::filesystem::path dir_;
  std::filesystem::path created_root_;  // outermost folder claim() created (removed unless kept); empty: none
  int lock_fd_ = -1;
};

}  // namespace gh
