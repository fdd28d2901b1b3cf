// extrema.csv and lines.csv: the writer's text read back exactly, the earlier six-column extrema
// header, and a strict reader naming the file and line of every kind of damage.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "core/error.hpp"
#include "io/vortex_tables.hpp"

namespace {

using gh::io::ExtremumRow;
using gh::io::Handedness;
using gh::io::VortexLine;

// The reader's message for `text`, or "accepted".
template <class Parse>
std::string message(Parse parse, const std::string& text) {
  try {
    parse(text, "t.csv");
  } catch (const gh::InputError& e) {
    return e.what();
  }
  return "accepted";
}

std::string extrema_message(const std::string& text) {
  return message([](const std::string& t, const std::string& s) { gh::io::parse_extrema_csv(t, s); }, text);
}
std::string lines_message(const std::string& text) {
  return message([](const std::string& t, const std::string& s) { gh::io::parse_lines_csv(t, s); }, text);
}

TEST(VortexTables, ExtremaRoundTripExactlyWithUnresolvedSizesAsNan) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // Values that need 17 digits, the smallest denormal, and an unresolved size.
  const std::vector<ExtremumRow> rows = {
      {0.0125, 0.1, -2e-3, -1.5e-7, Handedness::right, 3.25e-8, 5.25e-3, -1.5e-9},
      {0.0125, 1.0 / 3.0, 2.0 / 3.0, 4.9e-324, Handedness::left, 0.1 + 0.2, nan, nan}};
  const std::string text = gh::io::extrema_csv(rows);
  EXPECT_EQ(text.substr(0, text.find('\n')), "section_z,x,y,value,kind,persistence,diameter,circulation");
  EXPECT_NE(text.find(",left,0.30000000000000004,nan,nan\n"), std::string::npos) << text;
  const auto back = gh::io::parse_extrema_csv(text, "mem");
  ASSERT_EQ(back.size(), rows.size());
  for (std::size_t k = 0; k < rows.size(); ++k) {
    EXPECT_EQ(back[k].section_z, rows[k].section_z);
    EXPECT_EQ(back[k].x, rows[k].x);
    EXPECT_EQ(back[k].y, rows[k].y);
    EXPECT_EQ(back[k].value, rows[k].value);
    EXPECT_EQ(back[k].kind, rows[k].kind);
    EXPECT_EQ(back[k].persistence, rows[k].persistence);
  }
  EXPECT_EQ(back[0].diameter, 5.25e-3);
  EXPECT_EQ(back[0].circulation, -1.5e-9);
  EXPECT_TRUE(std::isnan(back[1].diameter) && std::isnan(back[1].circulation));
  EXPECT_TRUE(gh::io::parse_extrema_csv(gh::io::extrema_csv({}), "mem").empty());
}

// Files of earlier versions (no sizes), comment lines, blanks around fields.
TEST(VortexTables, ExtremaReaderTakesTheOldHeaderCommentsAndSpaces) {
  const std::string h = "section_z,x,y,value,kind,persistence\n";
  const auto e = gh::io::parse_extrema_csv(
      "# from the vortex stage\n" + h + "0.04,0.01,0.07,-2.5e-9,right,1e-9\n\n0.04, 0.03 ,0.05,3e-9, left ,2e-9\n", "e.csv");
  ASSERT_EQ(e.size(), 2u);
  EXPECT_EQ(e[0].kind, Handedness::right);
  EXPECT_EQ(e[1].kind, Handedness::left);
  EXPECT_EQ(e[1].x, 0.03);
  EXPECT_EQ(e[1].persistence, 2e-9);
  EXPECT_TRUE(std::isnan(e[0].diameter) && std::isnan(e[0].circulation));
  EXPECT_TRUE(gh::io::parse_extrema_csv(h, "f").empty());
}

TEST(VortexTables, ExtremaReaderNamesTheLineOfEachDamage) {
  const std::string h = "section_z,x,y,value,kind,persistence,diameter,circulation\n";
  EXPECT_NE(extrema_message(h + "0,0,0,0,clockwise,0,nan,nan\n").find("t.csv:2: vortex kind must be 'right' or 'left'"),
            std::string::npos);
  EXPECT_NE(extrema_message(h + "0,0,0,nan,right,0,nan,nan\n").find("t.csv:2: column 'value'"), std::string::npos);
  EXPECT_NE(extrema_message(h + "0,0,0,inf,right,0,nan,nan\n").find("t.csv:2: column 'value'"), std::string::npos);
  EXPECT_NE(extrema_message(h + "0,0,0,0,right,nan,1,1\n").find("t.csv:2: column 'persistence'"), std::string::npos);
  EXPECT_NE(extrema_message(h + "\n# c\n0,0,0,0,right,0\n").find("t.csv:4: row has 6 fields, header has 8"), std::string::npos);
  EXPECT_NE(extrema_message("section_z,x,y,value,persistence\n").find("t.csv:1: header must be"), std::string::npos);
  EXPECT_NE(extrema_message("section_z,x,y,value,kind,persistence,diameter\n").find("t.csv:1: header must be"),
            std::string::npos);
  EXPECT_NE(extrema_message("x,section_z,y,value,kind,persistence\n").find("t.csv:1: header must be"), std::string::npos);
  EXPECT_EQ(extrema_message("\n\n# only comments\n"), "t.csv: empty file (no header line)");
}

TEST(VortexTables, LinesRoundTripExactly) {
  const std::vector<VortexLine> lines = {
      {Handedness::left, {Eigen::Vector3d(0.01, 0.07, 0.002), Eigen::Vector3d(1.0 / 3.0, 0.0701, 0.01)}},
      {Handedness::right, {Eigen::Vector3d(0.03, 0.05, 0.002), Eigen::Vector3d(0.03, 0.05, 0.01), Eigen::Vector3d(0.03, 0.05, 0.018)}}};
  const std::string text = gh::io::lines_csv(lines);
  EXPECT_EQ(text.substr(0, text.find('\n')), "line_id,kind,x,y,z");
  EXPECT_NE(text.find("\n0,left,0.3333333333333333,0.0701,0.01\n1,right,"), std::string::npos) << text;
  const auto back = gh::io::parse_lines_csv(text, "mem");
  ASSERT_EQ(back.size(), 2u);
  for (std::size_t k = 0; k < lines.size(); ++k) {
    EXPECT_EQ(back[k].kind, lines[k].kind);
    EXPECT_EQ(back[k].points, lines[k].points);
  }
  EXPECT_TRUE(gh::io::parse_lines_csv(gh::io::lines_csv({}), "mem").empty());
}

TEST(VortexTables, LinesReaderNamesTheLineOfEachDamage) {
  const std::string h = "line_id,kind,x,y,z\n", first = "0,left,0,0,0.001\n";
  EXPECT_NE(lines_message(h + "1,left,0,0,0\n").find("t.csv:2: line_id 1: expected 0"), std::string::npos);
  EXPECT_NE(lines_message(h + first + "2,left,0,0,0\n").find("t.csv:3: line_id 2: expected 0 or 1"), std::string::npos);
  EXPECT_NE(lines_message(h + first + "1,left,0,0,0\n0,left,0,0,0.002\n").find("t.csv:4: line_id 0: expected 1 or 2"),
            std::string::npos);  // a line's points in one run of rows
  EXPECT_NE(lines_message(h + first + "0,right,0,0,0.002\n").find("t.csv:3: line 0 changes its kind"), std::string::npos);
  EXPECT_NE(lines_message(h + first + "0,left,0,0,0.001\n").find("t.csv:3: line 0: z does not increase"), std::string::npos);
  EXPECT_NE(lines_message(h + "0,up,0,0,0\n").find("t.csv:2: vortex kind must be"), std::string::npos);
  EXPECT_NE(lines_message(h + "0,left,0,nan,0\n").find("t.csv:2: column 'y'"), std::string::npos);
  EXPECT_NE(lines_message(h + "zero,left,0,0,0\n").find("t.csv:2: column 'line_id'"), std::string::npos);
  EXPECT_NE(lines_message(h + "0,left,0,0\n").find("t.csv:2: row has 4 fields, header has 5"), std::string::npos);
  EXPECT_NE(lines_message("line_id,x,y,z,kind\n").find("t.csv:1: header must be 'line_id,kind,x,y,z'"), std::string::npos);
  EXPECT_EQ(lines_message(""), "t.csv: empty file (no header line)");
}

}  // namespace
