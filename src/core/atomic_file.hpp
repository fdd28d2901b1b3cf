#pragma once
// Write-then-rename: readers see either the old complete file or the new complete file.
#include <filesystem>
#include <string_view>

namespace gh {

// Writes `contents` to `path` through a temporary file in the same directory, flushed and renamed
// over the target. Throws RuntimeFailure (with the OS reason) on any error; the old file, if any,
// is left untouched and the temporary file removed.
void write_file_atomic(const std::filesystem::path& path, std::string_view contents);

// The same in pieces, for files too big to hold in one string: append() writes through to the
// temporary file, commit() flushes it and renames it over the target. Destroyed uncommitted (an
// exception on the way), it removes the temporary file and leaves the target untouched.
class AtomicFileWriter {
 public:
  explicit AtomicFileWriter(std::filesystem::path path);
  ~AtomicFileWriter();
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;
  void append(std::string_view data);
  void commit();

 private:
  [[noreturn]] void fail(const char* what);
  std::filesystem::path path_, tmp_;
  int fd_ = -1;
};

// Reads a whole file; InputError naming it if it cannot be read.
std::string read_file(const std::filesystem::path& path);

}  // namespace gh
