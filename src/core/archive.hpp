#pragma once
// A tiny binary archive, for checkpoints: values are appended in order by ArchiveWriter and read
// back in the same order by ArchiveReader. Every value carries a one-byte type code, and sections
// are marked with named tags, so a reader that gets out of step with the writer stops at once,
// saying where, instead of reading garbage. Doubles are stored as their raw bits, so a round trip
// is exact (bitwise, NaN payloads included).
//
//   gh::ArchiveWriter w;
//   w.put_tag("spheres");
//   w.put(std::int64_t{n});
//   w.put(positions);                      // Eigen matrix: rows, cols, column-major doubles
//   gh::write_archive_file("run.ckpt", "grainhodge-checkpoint", 1, w);
//
//   gh::ArchiveReader r = gh::read_archive_file("run.ckpt", "grainhodge-checkpoint", 1);
//   r.expect_tag("spheres");
//   auto n = r.get<std::int64_t>();
//   auto x = r.get<Eigen::Matrix3Xd>();
//   r.expect_end();
//
// Reading is defensive: a truncated or corrupt payload throws gh::InputError naming the source,
// the byte offset and the last section tag; no read goes out of range, and a stored count is
// checked against the bytes left before anything is allocated for it.
//
// Byte order is the host's; only little-endian hosts are supported (x86-64, aarch64), which a
// static_assert in archive.cpp enforces, so a file is never misread on another machine.
#include <Eigen/Core>
#include <bit>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace gh {

namespace archive_detail {
// The type code stored before each value.
enum Code : char {
  kDouble = 'd',
  kInt64 = 'i',
  kUint64 = 'u',
  kBool = 'b',
  kString = 's',
  kMatrix = 'm',
  kVector = 'v',
  kTag = 't',
};
template <class T>
inline constexpr bool is_eigen_dense = std::is_base_of_v<Eigen::DenseBase<T>, T>;
template <class T>
struct is_std_vector : std::false_type {};
template <class T, class A>
struct is_std_vector<std::vector<T, A>> : std::true_type {};
}  // namespace archive_detail

class ArchiveWriter {
 public:
  void put(double v);
  void put(std::int64_t v);
  void put(std::uint64_t v);
  void put(bool v);
  void put(const std::string& s);
  void put(const char* s) { put(std::string(s)); }  // else a literal would convert to bool
  void put(int) = delete;  // say the width: std::int64_t or std::uint64_t

  // A dense double matrix or vector: rows, cols, then rows·cols doubles in column-major order.
  template <class Derived>
  void put(const Eigen::DenseBase<Derived>& m) {
    static_assert(std::is_same_v<typename Derived::Scalar, double>, "archive matrices hold doubles");
    code(archive_detail::kMatrix);
    raw_u64(static_cast<std::uint64_t>(m.rows()));
    raw_u64(static_cast<std::uint64_t>(m.cols()));
    // Copy through a plain column-major matrix: `m` may be an expression or a block.
    const Eigen::MatrixXd dense = m;
    raw(dense.data(), static_cast<std::size_t>(dense.size()) * sizeof(double));
  }

  // A vector of trivially copyable elements (numbers, small PODs): count, element size, raw bytes.
  template <class T>
  void put(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T> && !std::is_same_v<T, bool>,
                  "archive vectors hold trivially copyable elements");
    code(archive_detail::kVector);
    raw_u64(v.size());
    raw_u64(sizeof(T));
    raw(v.data(), v.size() * sizeof(T));
  }

  // Marks the start of a section; the reader's expect_tag() names it in any later error.
  void put_tag(std::string_view tag);

  const std::string& bytes() const { return buf_; }

 private:
  void code(char c) { buf_.push_back(c); }
  void raw_u64(std::uint64_t v) { raw(&v, sizeof v); }
  void raw(const void* p, std::size_t n) { buf_.append(static_cast<const char*>(p), n); }
  std::string buf_;
};

class ArchiveReader {
 public:
  // `source` names the bytes in error messages (a file name, "memory", ...).
  ArchiveReader(std::string bytes, std::string source);

  double get_double();
  std::int64_t get_int64();
  std::uint64_t get_uint64();
  bool get_bool();
  std::string get_string();

  // A matrix of type M (MatrixXd, VectorXd, Matrix3Xd, Vector3d, ...); the stored shape must fit
  // M's fixed dimensions.
  template <class M>
  M get_matrix() {
    static_assert(std::is_same_v<typename M::Scalar, double>, "archive matrices hold doubles");
    const std::size_t at = pos_;
    expect_code(archive_detail::kMatrix, "matrix");
    const std::uint64_t rows = raw_u64(), cols = raw_u64();
    const bool rows_ok = M::RowsAtCompileTime == Eigen::Dynamic || rows == std::uint64_t(M::RowsAtCompileTime);
    const bool cols_ok = M::ColsAtCompileTime == Eigen::Dynamic || cols == std::uint64_t(M::ColsAtCompileTime);
    if (!rows_ok || !cols_ok)
      fail(at, "matrix of " + std::to_string(rows) + "×" + std::to_string(cols) + " does not fit the expected shape");
    check_count(at, rows, cols, sizeof(double));
    M m;  // then resize: M(rows, cols) would mean coefficients for a fixed-size 2-vector
    m.resize(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(cols));
    raw(m.data(), static_cast<std::size_t>(rows * cols) * sizeof(double));
    return m;
  }

  template <class T>
  std::vector<T> get_vector() {
    static_assert(std::is_trivially_copyable_v<T> && !std::is_same_v<T, bool>,
                  "archive vectors hold trivially copyable elements");
    const std::size_t at = pos_;
    expect_code(archive_detail::kVector, "vector");
    const std::uint64_t n = raw_u64(), elem = raw_u64();
    if (elem != sizeof(T))
      fail(at, "vector of " + std::to_string(elem) + "-byte elements, expected " + std::to_string(sizeof(T)) + "-byte");
    check_count(at, n, 1, sizeof(T));
    std::vector<T> v(static_cast<std::size_t>(n));
    raw(v.data(), v.size() * sizeof(T));
    return v;
  }

  // Any of the above by type: get<double>(), get<Eigen::Matrix3Xd>(), get<std::vector<int>>(), ...
  template <class T>
  T get() {
    if constexpr (std::is_same_v<T, double>)
      return get_double();
    else if constexpr (std::is_same_v<T, std::int64_t>)
      return get_int64();
    else if constexpr (std::is_same_v<T, std::uint64_t>)
      return get_uint64();
    else if constexpr (std::is_same_v<T, bool>)
      return get_bool();
    else if constexpr (std::is_same_v<T, std::string>)
      return get_string();
    else if constexpr (archive_detail::is_eigen_dense<T>)
      return get_matrix<T>();
    else if constexpr (archive_detail::is_std_vector<T>::value)
      return get_vector<typename T::value_type>();
    else
      static_assert(sizeof(T) == 0, "no archive reader for this type");
  }
  // The same into an existing variable: r.get(x) reads a value of x's type.
  template <class T>
  void get(T& out) {
    out = get<T>();
  }

  // Reads a section tag; InputError naming both tags if it is not `tag`.
  void expect_tag(std::string_view tag);
  // InputError if bytes are left over (the writer wrote more than the reader expects).
  void expect_end() const;

  // Throws InputError "<source>: byte <at> (section '<tag>'): <what>"; for the caller's own checks
  // on the values it read (an index out of range, sizes that do not match).
  [[noreturn]] void fail(std::size_t at, const std::string& what) const;
  std::size_t offset() const { return pos_; }
  std::size_t remaining() const { return buf_.size() - pos_; }
  const std::string& source() const { return source_; }

 private:
  void expect_code(char code, const char* what);
  void check_count(std::size_t at, std::uint64_t a, std::uint64_t b, std::size_t elem) const;
  std::uint64_t raw_u64();
  void raw(void* dst, std::size_t n);

  std::string buf_;
  std::string source_;
  std::string section_;  // the last tag read, for messages
  std::size_t pos_ = 0;
};

// Archive files: "GHARCHIV", kind (e.g. "grainhodge-checkpoint"), format version, payload length,
// payload, 64-bit checksum of everything before it. encode/decode work on the file's bytes in
// memory; write/read add the file (written atomically: temp file then rename, so an earlier file
// survives a crash). decode/read check, in this order: signature, length (truncated or trailing
// bytes), checksum, kind, version (must equal `version`), each with its own InputError.
std::string encode_archive(std::string_view kind, std::uint64_t version, const ArchiveWriter& w);
ArchiveReader decode_archive(std::string file_bytes, const std::string& source, std::string_view kind,
                             std::uint64_t version);
void write_archive_file(const std::filesystem::path& path, std::string_view kind, std::uint64_t version,
                        const ArchiveWriter& w);
ArchiveReader read_archive_file(const std::filesystem::path& path, std::string_view kind, std::uint64_t version);

// 64-bit FNV-1a of the bytes (the checksum of archive files).
std::uint64_t fnv1a64(std::string_view bytes);

}  // namespace gh
