#include "core/archive.hpp"

#include "core/atomic_file.hpp"
#include "core/error.hpp"

namespace gh {

static_assert(std::endian::native == std::endian::little,
              "archives store the host's byte order, and only little-endian hosts are supported");

namespace {

constexpr char kMagic[8] = {'G', 'H', 'A', 'R', 'C', 'H', 'I', 'V'};
// No dimension of a stored matrix exceeds this (it keeps rows·cols far from overflow and every
// size a valid Eigen::Index); a checkpoint's largest array has a few million columns.
constexpr std::uint64_t kMaxDim = std::uint64_t{1} << 48;
constexpr std::uint64_t kMaxKindLength = 256;

const char* code_name(char c) {
  using namespace archive_detail;
  switch (c) {
    case kDouble: return "double";
    case kInt64: return "int64";
    case kUint64: return "uint64";
    case kBool: return "bool";
    case kString: return "string";
    case kMatrix: return "matrix";
    case kVector: return "vector";
    case kTag: return "section tag";
    default: return nullptr;
  }
}

void put_u64(std::string& out, std::uint64_t v) { out.append(reinterpret_cast<const char*>(&v), sizeof v); }

}  // namespace

// FNV-1a (Fowler–Noll–Vo), 64 bits. Why not zlib's crc32: none of gh_core's own dependencies
// exposes a checksum (zlib is present only as a dependency of other libraries, e.g. HDF5's, and a
// symbol reached through someone else's link line can vanish with it), and ten lines are cheaper
// than a new dependency. It is not cryptographic, but it catches accidental
// corruption, and any single changed byte for certain: each step h ← (h ⊕ byte)·p is a bijection
// of h (p is odd), so two inputs differing in one byte never meet again.
std::uint64_t fnv1a64(std::string_view bytes) {
  std::uint64_t h = 14695981039346656037ull;
  for (const char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ull;
  }
  return h;
}

// --- writer ---

void ArchiveWriter::put(double v) {
  code(archive_detail::kDouble);
  raw(&v, sizeof v);
}
void ArchiveWriter::put(std::int64_t v) {
  code(archive_detail::kInt64);
  raw(&v, sizeof v);
}
void ArchiveWriter::put(std::uint64_t v) {
  code(archive_detail::kUint64);
  raw(&v, sizeof v);
}
void ArchiveWriter::put(bool v) {
  code(archive_detail::kBool);
  buf_.push_back(v ? 1 : 0);
}
void ArchiveWriter::put(const std::string& s) {
  code(archive_detail::kString);
  raw_u64(s.size());
  raw(s.data(), s.size());
}
void ArchiveWriter::put_tag(std::string_view tag) {
  code(archive_detail::kTag);
  raw_u64(tag.size());
  raw(tag.data(), tag.size());
}

// --- reader ---

ArchiveReader::ArchiveReader(std::string bytes, std::string source) : buf_(std::move(bytes)), source_(std::move(source)) {}

void ArchiveReader::fail(std::size_t at, const std::string& what) const {
  std::string msg = source_ + ": byte " + std::to_string(at);
  if (!section_.empty()) msg += " (section '" + section_ + "')";
  throw InputError(msg + ": " + what);
}

void ArchiveReader::raw(void* dst, std::size_t n) {
  if (n > remaining())
    fail(pos_, "truncated: " + std::to_string(n) + " bytes needed, " + std::to_string(remaining()) + " left");
  if (n > 0) std::memcpy(dst, buf_.data() + pos_, n);
  pos_ += n;
}

std::uint64_t ArchiveReader::raw_u64() {
  std::uint64_t v;
  raw(&v, sizeof v);
  return v;
}

void ArchiveReader::expect_code(char code, const char* what) {
  const std::size_t at = pos_;
  char c;
  raw(&c, 1);
  if (c == code) return;
  const char* found = code_name(c);
  fail(at, std::string("expected a ") + what + ", found " +
               (found ? std::string("a ") + found : "an unknown type code " + std::to_string(static_cast<unsigned char>(c))));
}

void ArchiveReader::check_count(std::size_t at, std::uint64_t a, std::uint64_t b, std::size_t elem) const {
  // a·b elements of `elem` bytes must fit in what is left, tested without overflowing.
  if (a > kMaxDim || b > kMaxDim || (b != 0 && a > remaining() / elem / b))
    fail(at, "corrupt: stored size " + std::to_string(a) + (b == 1 ? "" : "×" + std::to_string(b)) +
                 " exceeds the " + std::to_string(remaining()) + " bytes left");
}

double ArchiveReader::get_double() {
  expect_code(archive_detail::kDouble, "double");
  double v;
  raw(&v, sizeof v);
  return v;
}
std::int64_t ArchiveReader::get_int64() {
  expect_code(archive_detail::kInt64, "int64");
  std::int64_t v;
  raw(&v, sizeof v);
  return v;
}
std::uint64_t ArchiveReader::get_uint64() {
  expect_code(archive_detail::kUint64, "uint64");
  return raw_u64();
}
bool ArchiveReader::get_bool() {
  const std::size_t at = pos_;
  expect_code(archive_detail::kBool, "bool");
  char c;
  raw(&c, 1);
  if (c != 0 && c != 1) fail(at, "corrupt: bool of value " + std::to_string(static_cast<unsigned char>(c)));
  return c == 1;
}
std::string ArchiveReader::get_string() {
  const std::size_t at = pos_;
  expect_code(archive_detail::kString, "string");
  const std::uint64_t n = raw_u64();
  check_count(at, n, 1, 1);
  std::string s(static_cast<std::size_t>(n), '\0');
  raw(s.data(), s.size());
  return s;
}

void ArchiveReader::expect_tag(std::string_view tag) {
  const std::size_t at = pos_;
  expect_code(archive_detail::kTag, ("section tag '" + std::string(tag) + "'").c_str());
  const std::uint64_t n = raw_u64();
  check_count(at, n, 1, 1);
  std::string found(static_cast<std::size_t>(n), '\0');
  raw(found.data(), found.size());
  if (found != tag) fail(at, "expected section '" + std::string(tag) + "', found section '" + found + "'");
  section_ = found;
}

void ArchiveReader::expect_end() const {
  if (remaining() != 0) fail(pos_, std::to_string(remaining()) + " unexpected bytes after the last value");
}

// --- files ---

std::string encode_archive(std::string_view kind, std::uint64_t version, const ArchiveWriter& w) {
  std::string out(kMagic, sizeof kMagic);
  put_u64(out, kind.size());
  out.append(kind);
  put_u64(out, version);
  put_u64(out, w.bytes().size());
  out.append(w.bytes());
  put_u64(out, fnv1a64(out));
  return out;
}

ArchiveReader decode_archive(std::string file, const std::string& source, std::string_view kind, std::uint64_t version) {
  const std::string expected_kind(kind);
  if (file.size() < sizeof kMagic || file.compare(0, sizeof kMagic, kMagic, sizeof kMagic) != 0)
    throw InputError(source + ": not a " + expected_kind + " file (no GHARCHIV signature)");
  std::size_t pos = sizeof kMagic;
  auto u64 = [&]() {
    if (file.size() - pos < 8)
      throw InputError(source + ": truncated (header incomplete, found " + std::to_string(file.size()) + " bytes)");
    std::uint64_t v;
    std::memcpy(&v, file.data() + pos, 8);
    pos += 8;
    return v;
  };
  const std::uint64_t kind_len = u64();
  if (kind_len > kMaxKindLength || file.size() - pos < kind_len)
    throw InputError(source + ": corrupt header (kind of " + std::to_string(kind_len) + " bytes)");
  const std::string found_kind = file.substr(pos, static_cast<std::size_t>(kind_len));
  pos += static_cast<std::size_t>(kind_len);
  const std::uint64_t found_version = u64();
  const std::uint64_t length = u64();
  // Bounded first, so that the sum below cannot overflow when the field is garbage.
  if (length > (std::uint64_t{1} << 62))
    throw InputError(source + ": corrupt header (payload of " + std::to_string(length) + " bytes)");
  const std::uint64_t expected_size = pos + length + 8;  // header, payload, checksum
  if (file.size() < expected_size)
    throw InputError(source + ": truncated (expected " + std::to_string(expected_size) + " bytes, found " +
                     std::to_string(file.size()) + ")");
  if (file.size() > expected_size)
    throw InputError(source + ": " + std::to_string(file.size() - expected_size) +
                     " unexpected bytes after the end (file corrupt)");
  std::uint64_t stored_sum;
  std::memcpy(&stored_sum, file.data() + pos + length, 8);
  if (fnv1a64(std::string_view(file.data(), pos + length)) != stored_sum)
    throw InputError(source + ": checksum mismatch (file corrupt)");
  if (found_kind != expected_kind)
    throw InputError(source + ": a '" + found_kind + "' file, not a '" + expected_kind + "' file");
  if (found_version != version)
    throw InputError(source + ": written by version " + std::to_string(found_version) + ", this build reads version " +
                     std::to_string(version));
  file.erase(pos + length);
  file.erase(0, pos);
  return ArchiveReader(std::move(file), source);
}

void write_archive_file(const std::filesystem::path& path, std::string_view kind, std::uint64_t version,
                        const ArchiveWriter& w) {
  write_file_atomic(path, encode_archive(kind, version, w));
}

ArchiveReader read_archive_file(const std::filesystem::path& path, std::string_view kind, std::uint64_t version) {
  return decode_archive(read_file(path), path.string(), kind, version);
}

}  // namespace gh
