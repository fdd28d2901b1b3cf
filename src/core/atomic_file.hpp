#pragma once
// Write-then-rename: readers see either the old complete file or the new complete file.
#include <filesystem>
#include <string_view>

namespace gh {

// Writes `contents` to `path` through a temporary file in the same directory, flushed and renamed
// over the target. Throws RuntimeFailure (with the OS reason) on any error; the old file, if any,
// is left untouched and the temporary file removed.
void write_file_atomic(const std::filesystem::path& path, std::string_view contents);

// Reads a whole file; InputError naming it if it cannot be read.
std::string read_file(const std::filesystem::path& path);

}  // namespace gh
