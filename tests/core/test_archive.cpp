// The binary archive of checkpoints: exact round trips, and every kind of damage (truncation at
// any byte, a flipped byte, another kind or version, absurd stored sizes) an InputError, not a
// crash or a huge allocation.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <unistd.h>

#include "core/archive.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"

using namespace gh;

namespace {

struct Pod {
  std::int32_t a;
  float b;
};

// One value of every type, with the awkward cases: −0, NaN with a payload, denormals, empty
// containers, a string holding a NUL byte.
ArchiveWriter sample() {
  ArchiveWriter w;
  w.put_tag("scalars");
  w.put(-0.0);
  w.put(std::numeric_limits<double>::denorm_min());
  double nan;
  const std::uint64_t nan_bits = 0x7ff8dead0000beefull;
  std::memcpy(&nan, &nan_bits, 8);
  w.put(nan);
  w.put(std::int64_t{-42});
  w.put(std::numeric_limits<std::uint64_t>::max());
  w.put(true);
  w.put(false);
  w.put(std::string("a\0b", 3));
  w.put("");
  w.put_tag("arrays");
  Eigen::Matrix3Xd m(3, 2);
  m << 1, 2, 3, 4, 5, 6;
  w.put(m);
  w.put(Eigen::VectorXd::LinSpaced(4, 0.0, 1.0));
  w.put(Eigen::MatrixXd(0, 5));
  w.put(Eigen::Vector3d(7, 8, 9));
  w.put(m.row(1));  // an expression: stored as the 1×2 matrix it evaluates to
  w.put(std::vector<std::int64_t>{1, -2, 3});
  w.put(std::vector<std::uint8_t>{});
  w.put(std::vector<Pod>{{1, 2.5f}, {-3, 0.25f}});
  return w;
}

// Reads back what sample() wrote, checking each value exactly.
void read_sample(ArchiveReader& r) {
  r.expect_tag("scalars");
  const double z = r.get_double();
  EXPECT_EQ(z, 0.0);
  EXPECT_TRUE(std::signbit(z));
  EXPECT_EQ(r.get<double>(), std::numeric_limits<double>::denorm_min());
  const double nan = r.get_double();
  std::uint64_t bits;
  std::memcpy(&bits, &nan, 8);
  EXPECT_EQ(bits, 0x7ff8dead0000beefull);
  EXPECT_EQ(r.get_int64(), -42);
  EXPECT_EQ(r.get<std::uint64_t>(), std::numeric_limits<std::uint64_t>::max());
  EXPECT_TRUE(r.get_bool());
  EXPECT_FALSE(r.get<bool>());
  EXPECT_EQ(r.get_string(), std::string("a\0b", 3));
  EXPECT_EQ(r.get<std::string>(), "");
  r.expect_tag("arrays");
  const auto m = r.get<Eigen::Matrix3Xd>();
  ASSERT_EQ(m.cols(), 2);
  EXPECT_EQ(m(2, 1), 6.0);
  EXPECT_EQ(m(1, 0), 3.0);  // the comma initialiser fills row by row
  const auto v = r.get<Eigen::VectorXd>();
  ASSERT_EQ(v.size(), 4);
  EXPECT_EQ(v[3], 1.0);
  const auto e = r.get_matrix<Eigen::MatrixXd>();
  EXPECT_EQ(e.rows(), 0);
  EXPECT_EQ(e.cols(), 5);
  EXPECT_EQ(r.get<Eigen::Vector3d>(), Eigen::Vector3d(7, 8, 9));
  const auto row = r.get<Eigen::MatrixXd>();
  ASSERT_EQ(row.rows(), 1);
  ASSERT_EQ(row.cols(), 2);
  EXPECT_EQ(row(0, 1), 4.0);
  EXPECT_EQ(r.get<std::vector<std::int64_t>>(), (std::vector<std::int64_t>{1, -2, 3}));
  EXPECT_TRUE(r.get_vector<std::uint8_t>().empty());
  const auto pods = r.get<std::vector<Pod>>();
  ASSERT_EQ(pods.size(), 2u);
  EXPECT_EQ(pods[1].a, -3);
  EXPECT_EQ(pods[1].b, 0.25f);
  r.expect_end();
}

// Runs f, expecting an InputError whose message contains every fragment.
template <class F>
void expect_input_error(F&& f, std::initializer_list<std::string> fragments) {
  try {
    f();
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    for (const std::string& frag : fragments) EXPECT_NE(std::string(e.what()).find(frag), std::string::npos) << e.what();
  }
}

std::filesystem::path temp_dir(const char* name) {
  auto d = std::filesystem::temp_directory_path() / (std::string("gh_test_archive_") + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

}  // namespace

TEST(Archive, RoundTripsEveryTypeExactly) {
  ArchiveReader r(sample().bytes(), "memory");
  read_sample(r);
}

TEST(Archive, FileRoundTripThroughAtomicWrite) {
  const auto dir = temp_dir("file");
  const auto path = dir / "a.ckpt";
  write_archive_file(path, "test-kind", 7, sample());
  ArchiveReader r = read_archive_file(path, "test-kind", 7);
  EXPECT_EQ(r.source(), path.string());
  read_sample(r);
  // Overwriting leaves no temporary file behind.
  write_archive_file(path, "test-kind", 7, sample());
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), std::filesystem::directory_iterator()), 1);
  std::filesystem::remove_all(dir);
}

// Cut anywhere, the payload reads as an InputError naming source and offset, never a crash.
TEST(Archive, PayloadTruncatedAtEveryByteIsAnInputError) {
  const std::string bytes = sample().bytes();
  for (std::size_t cut = 0; cut < bytes.size(); ++cut) {
    ArchiveReader r(bytes.substr(0, cut), "cut");
    try {
      read_sample(r);
      ADD_FAILURE() << "no error at cut " << cut;
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("cut: byte ", 0), 0u) << e.what();
    }
  }
}

TEST(Archive, FileTruncatedAtEveryByteIsAnInputError) {
  const std::string file = encode_archive("test-kind", 1, sample());
  for (std::size_t cut = 0; cut < file.size(); ++cut)
    expect_input_error([&] { decode_archive(file.substr(0, cut), "f.ckpt", "test-kind", 1); }, {"f.ckpt: "});
  // Cut inside the payload, the message says how much is missing.
  expect_input_error([&] { decode_archive(file.substr(0, file.size() - 20), "f.ckpt", "test-kind", 1); },
                     {"truncated (expected " + std::to_string(file.size()) + " bytes, found " +
                      std::to_string(file.size() - 20) + ")"});
  expect_input_error([&] { decode_archive(file + "x", "f.ckpt", "test-kind", 1); }, {"unexpected bytes after the end"});
}

// Any single flipped byte is caught (FNV-1a never misses a one-byte change).
TEST(Archive, FlippedByteIsAChecksumMismatch) {
  const std::string file = encode_archive("test-kind", 1, sample());
  const std::size_t header = 8 + 8 + 9 + 8 + 8;  // magic, kind length, "test-kind", version, length
  for (std::size_t k = header; k < file.size(); ++k) {
    std::string bad = file;
    bad[k] = static_cast<char>(bad[k] ^ 0x10);
    expect_input_error([&] { decode_archive(bad, "f.ckpt", "test-kind", 1); }, {"f.ckpt: checksum mismatch (file corrupt)"});
  }
  // Damage to the header gives its own message, but an error all the same.
  for (std::size_t k = 0; k < header; ++k) {
    std::string bad = file;
    bad[k] = static_cast<char>(bad[k] ^ 0x01);
    expect_input_error([&] { decode_archive(bad, "f.ckpt", "test-kind", 1); }, {"f.ckpt: "});
  }
}

TEST(Archive, WrongSignatureKindOrVersionSaySo) {
  const std::string file = encode_archive("grainhodge-checkpoint", 3, sample());
  expect_input_error([&] { decode_archive("x,y,z,r\n1,2,3,4\n", "p.csv", "grainhodge-checkpoint", 1); },
                     {"p.csv: not a grainhodge-checkpoint file"});
  expect_input_error([&] { decode_archive(file, "c", "grainhodge-snapshot", 3); },
                     {"c: a 'grainhodge-checkpoint' file, not a 'grainhodge-snapshot' file"});
  expect_input_error([&] { decode_archive(file, "c", "grainhodge-checkpoint", 1); },
                     {"c: written by version 3, this build reads version 1"});
  expect_input_error([&] { read_archive_file("/nonexistent/x.ckpt", "grainhodge-checkpoint", 1); },
                     {"/nonexistent/x.ckpt: no such file"});
}

// The reader names the section and what it expected when it gets out of step with the writer.
TEST(Archive, MismatchNamesTheSection) {
  ArchiveWriter w;
  w.put_tag("spheres");
  w.put(1.5);
  w.put_tag("walls");
  {
    ArchiveReader r(w.bytes(), "m");
    r.expect_tag("spheres");
    expect_input_error([&] { r.get_int64(); }, {"m: byte 16 (section 'spheres'): expected a int64, found a double"});
  }
  {
    ArchiveReader r(w.bytes(), "m");
    r.expect_tag("spheres");
    r.get_double();
    expect_input_error([&] { r.expect_tag("contacts"); }, {"expected section 'contacts', found section 'walls'"});
  }
  {
    ArchiveReader r(w.bytes(), "m");
    expect_input_error([&] { r.expect_end(); }, {"unexpected bytes"});
    r.expect_tag("spheres");
    expect_input_error([&] { r.get<Eigen::Vector3d>(); }, {"expected a matrix, found a double"});
  }
  {  // a stored shape that does not fit the fixed dimensions of the type asked for
    ArchiveWriter w2;
    w2.put(Eigen::Matrix4Xd::Zero(4, 2));
    ArchiveReader r(w2.bytes(), "m");
    expect_input_error([&] { r.get<Eigen::Matrix3Xd>(); }, {"matrix of 4×2 does not fit"});
  }
  {
    ArchiveWriter w2;
    w2.put(std::vector<std::int32_t>{1, 2});
    ArchiveReader r(w2.bytes(), "m");
    expect_input_error([&] { r.get<std::vector<std::int64_t>>(); }, {"4-byte elements, expected 8-byte"});
  }
}

// A corrupt count is refused before anything is allocated for it (else: bad_alloc, or worse).
TEST(Archive, HugeStoredCountsAreRejectedWithoutAllocating) {
  auto with_sizes = [](char code, std::uint64_t a, std::uint64_t b) {
    std::string s(1, code);
    s.append(reinterpret_cast<const char*>(&a), 8);
    s.append(reinterpret_cast<const char*>(&b), 8);
    s.append(64, '\0');  // a few bytes of "data"
    return s;
  };
  const std::uint64_t huge = std::uint64_t{1} << 61;
  {
    ArchiveReader r(with_sizes('v', huge, 8), "v");
    expect_input_error([&] { r.get_vector<double>(); }, {"v: byte 0: corrupt: stored size"});
  }
  {
    ArchiveReader r(with_sizes('v', std::numeric_limits<std::uint64_t>::max(), 1), "v");
    expect_input_error([&] { r.get_vector<std::uint8_t>(); }, {"corrupt: stored size"});
  }
  {  // rows·cols overflows 64 bits to a small number: must not pass
    ArchiveReader r(with_sizes('m', std::uint64_t{1} << 32, (std::uint64_t{1} << 32) + 1), "m");
    expect_input_error([&] { r.get_matrix<Eigen::MatrixXd>(); }, {"corrupt: stored size"});
  }
  {  // no elements, but a dimension no Eigen::Index can hold
    ArchiveReader r(with_sizes('m', std::numeric_limits<std::uint64_t>::max(), 0), "m");
    expect_input_error([&] { r.get_matrix<Eigen::MatrixXd>(); }, {"corrupt: stored size"});
  }
  {
    std::string s(1, 's');
    const std::uint64_t n = huge;
    s.append(reinterpret_cast<const char*>(&n), 8);
    ArchiveReader r(s, "s");
    expect_input_error([&] { r.get_string(); }, {"corrupt: stored size"});
  }
  {  // and in the file header: payload lengths of 2^61 and 2^64 − 1 (where a sum would overflow)
    std::string file = encode_archive("k", 1, ArchiveWriter{});
    std::memcpy(file.data() + 8 + 8 + 1 + 8, &huge, 8);
    expect_input_error([&] { decode_archive(file, "f", "k", 1); }, {"f: truncated (expected 2305843009213693993 bytes, found 41)"});
    const std::uint64_t max = std::numeric_limits<std::uint64_t>::max();
    std::memcpy(file.data() + 8 + 8 + 1 + 8, &max, 8);
    expect_input_error([&] { decode_archive(file, "f", "k", 1); }, {"f: corrupt header"});
  }
}
