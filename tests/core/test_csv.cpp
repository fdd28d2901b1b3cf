#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "core/atomic_file.hpp"
#include "core/csv.hpp"
#include "core/error.hpp"

using gh::InputError;
using gh::parse_csv;

TEST(Csv, ParsesHeaderCommentsAndRows) {
  auto t = parse_csv("# box 0 0 0 1 2 3\nx,y,z,r\n1,2,3,0.5\n-1e-3, 4 ,5,6\n", "mem", {"x", "r"});
  ASSERT_EQ(t.columns.size(), 4u);
  ASSERT_EQ(t.rows.rows(), 2);
  EXPECT_EQ(t.comments.at(0), "box 0 0 0 1 2 3");
  EXPECT_DOUBLE_EQ(t.column("x")(1), -1e-3);
  EXPECT_DOUBLE_EQ(t.column("y")(1), 4.0);
  EXPECT_EQ(t.line_of_row[1], 4);
}

TEST(Csv, RejectsBadInputNamingTheLine) {
  auto expect_error = [](const char* text, const char* fragment) {
    try {
      parse_csv(text, "f.csv", {"x"});
      ADD_FAILURE() << "no error for: " << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  expect_error("", "empty file");
  expect_error("x,y\n1,2\n3\n", "f.csv:3");
  expect_error("x,y\n1,2,3\n", "more fields");
  expect_error("x,y\n1,abc\n", "not a number");
  expect_error("x,y\n1,nan\n", "not finite");
  expect_error("x,y\n1,inf\n", "not finite");
  expect_error("y\n1\n", "missing column 'x'");
  expect_error("x,x\n1,1\n", "duplicate column");
  expect_error("x,\n1,2\n", "empty column name");
  expect_error("x,y\n1,2e\n", "not a number");
}

TEST(Csv, NumbersRoundTripExactly) {
  const double values[] = {0.1, 1.0 / 3.0, -2.5e-300, 6.02214076e23, 0.0};
  gh::CsvWriter w({"v"});
  for (double v : values) w.row({v});
  auto t = parse_csv(w.text(), "mem");
  for (int i = 0; i < 5; ++i) EXPECT_EQ(t.rows(i, 0), values[i]);
}

TEST(AtomicFile, ReplacesWholeFileAndLeavesNoTemporary) {
  const auto dir = std::filesystem::temp_directory_path() / "gh_atomic_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const auto f = dir / "a.txt";
  gh::write_file_atomic(f, "old");
  gh::write_file_atomic(f, "new contents");
  EXPECT_EQ(gh::read_file(f), "new contents");
  int n = 0;
  for ([[maybe_unused]] auto& e : std::filesystem::directory_iterator(dir)) ++n;
  EXPECT_EQ(n, 1);
  EXPECT_THROW(gh::write_file_atomic(dir / "missing_dir" / "x.txt", "x"), gh::RuntimeFailure);
  std::filesystem::remove_all(dir);
}
