// The LAMMPS dump reader on a real dump (tests/data/lammps/settle.lammpstrj, made by LAMMPS with
// tests/data/lammps/make_dump.sh) and on broken ones.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "specimen/lammps_dump.hpp"
#include "specimen/yade_text.hpp"

namespace {

using gh::specimen::parse_lammps_dump;
const std::filesystem::path kDump = std::filesystem::path(GH_SOURCE_DIR) / "tests" / "data" / "lammps" / "settle.lammpstrj";

std::string refusal(const std::string& text) {
  try {
    parse_lammps_dump(text, "t.dump");
  } catch (const gh::InputError& e) {
    return e.what();
  }
  return "";
}

const std::string kHeader = "ITEM: TIMESTEP\n5\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS ff ff ff\n0 1\n0 2\n0 3\n";

}  // namespace

TEST(LammpsDump, RealDumpFramesIdsBoxAndValues) {
  const auto frames = gh::specimen::read_lammps_dump(kDump);
  ASSERT_EQ(frames.size(), 4u);  // timesteps 0, 200, 400, 600 (make_dump.sh)
  EXPECT_EQ(frames[0].timestep, 0);
  EXPECT_EQ(frames[3].timestep, 600);
  for (const auto& f : frames) {
    EXPECT_EQ(f.size(), 221u);
    EXPECT_TRUE(f.has_velocity && f.has_angular_velocity);
    EXPECT_EQ(f.box.lo, gh::Vec3(0, 0, 0));
    EXPECT_NEAR(f.box.hi[0], 0.0135, 1e-15);
    EXPECT_NEAR(f.box.hi[1], 0.027, 1e-15);
    EXPECT_EQ(f.boundary, "ff ff ff");
  }
  // The last frame's first atom line, read here with sscanf: id type x y z radius vx vy vz wx wy wz.
  const std::string text = gh::read_file(kDump);
  const std::size_t last = text.rfind("ITEM: ATOMS");
  const std::size_t line = text.find('\n', last) + 1;
  long id = 0;
  int type = 0;
  double v[10];
  ASSERT_EQ(std::sscanf(text.c_str() + line, "%ld %d %lf %lf %lf %lf %lf %lf %lf %lf %lf %lf", &id, &type, &v[0], &v[1], &v[2], &v[3],
                        &v[4], &v[5], &v[6], &v[7], &v[8], &v[9]),
            12);
  const auto& f = frames[3];
  EXPECT_EQ(f.id[0], id);
  for (int a = 0; a < 3; ++a) {
    EXPECT_EQ(f.position(a, 0), v[a]);
    EXPECT_EQ(f.velocity(a, 0), v[4 + a]);
    EXPECT_EQ(f.angular_velocity(a, 0), v[7 + a]);
  }
  EXPECT_EQ(f.radius[0], v[3]);
  // The grains settled under gravity: they moved down between the first and the last frame.
  EXPECT_LT((f.position.row(1) - frames[0].position.row(1)).mean(), 0.0);
}

TEST(LammpsDump, DiameterUnwrappedCoordinatesAndTriclinicWithoutTilt) {
  const auto f = parse_lammps_dump(
      "ITEM: TIMESTEP\n7\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS xy xz yz pp pp ff\n0 1 0\n0 2 0\n0 3 0\n"
      "ITEM: ATOMS id diameter xu yu zu\n9 0.5 0.1 0.2 0.3\n",
      "t.dump");
  ASSERT_EQ(f.size(), 1u);
  EXPECT_EQ(f[0].radius[0], 0.25);
  EXPECT_EQ(f[0].position(2, 0), 0.3);
  EXPECT_FALSE(f[0].has_velocity);
  EXPECT_EQ(f[0].boundary, "xy xz yz pp pp ff");
}

TEST(LammpsDump, BrokenDumpsAreRefusedNamingTheLine) {
  const std::string atoms = "ITEM: ATOMS id x y z radius\n";
  EXPECT_NE(refusal(kHeader + atoms + "1 0.1 0.1 0.1 0.05\n").find("truncated"), std::string::npos)
      << refusal(kHeader + atoms + "1 0.1 0.1 0.1 0.05\n");
  EXPECT_NE(refusal(kHeader + atoms + "1 0.1 0.1 0.1 0.05\n" + kHeader).find("has 1 atom lines, not 2 (truncated)"), std::string::npos);
  EXPECT_NE(refusal(kHeader + "ITEM: ATOMS id x y z\n1 0 0 0\n2 0 0 0\n").find("radius (or diameter)"), std::string::npos);
  EXPECT_NE(refusal(kHeader + atoms + "1 0.1 0.1 0.1 0.05\n1 0.2 0.2 0.2 0.05\n").find("t.dump:11: id 1 appears twice"), std::string::npos)
      << refusal(kHeader + atoms + "1 0.1 0.1 0.1 0.05\n1 0.2 0.2 0.2 0.05\n");
  EXPECT_NE(refusal(kHeader + atoms + "1 0.1 0.1 0.1 0.05\n2 0.2 nan 0.2 0.05\n").find("t.dump:11: position 'nan' is not finite"), std::string::npos);
  EXPECT_NE(refusal(kHeader + atoms + "1 0.1 0.1 0.1 0.05\n2 0.2 0.2 0.2\n").find("4 values"), std::string::npos);
  EXPECT_NE(refusal(kHeader + atoms + "1 0.1 0.1 0.1 0.05\n2 0.2 0.2 0.2 -1\n").find("radius must be positive"), std::string::npos);
  EXPECT_NE(refusal("ITEM: TIMESTEP\n1\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS xy xz yz ff ff ff\n0 1 0.1\n0 1 0\n0 1 0\n" + atoms +
                    "1 0 0 0 1\n")
                .find("tilt"),
            std::string::npos);
  EXPECT_NE(refusal(kHeader + "ITEM: ATOMS id xs ys zs radius\n1 0 0 0 1\n2 0 0 0 1\n").find("scaled coordinates"), std::string::npos);
  EXPECT_NE(refusal("").find("no frame"), std::string::npos);
  EXPECT_NE(refusal("x,y,z,r\n1,2,3,4\n").find("expected 'ITEM: TIMESTEP'"), std::string::npos);
}

TEST(LammpsDump, ACountTheFileCannotHoldIsRefusedBeforeAllocating) {
  const std::string m = refusal("ITEM: TIMESTEP\n5\nITEM: NUMBER OF ATOMS\n900000000\nITEM: BOX BOUNDS ff ff ff\n0 1\n0 2\n0 3\n"
                                "ITEM: ATOMS id x y z radius\n1 0.1 0.1 0.1 0.05\n");
  EXPECT_NE(m.find("more than the rest of the file holds"), std::string::npos) << m;
}

// YADE's text export (the layout yade.export.text writes: a #format line, comments, x y z r).
TEST(YadeText, FormatsCommentsAndRefusals) {
  using gh::specimen::parse_yade_text;
  const auto f = parse_yade_text("#format x_y_z_r\n# exported by hand in YADE's layout\n0.1 0.2 0.3 0.05\n0.4 0.5 0.6 0.1\n", "y.txt");
  ASSERT_EQ(f.size(), 2u);
  EXPECT_EQ(f.id[1], 1);  // line order
  EXPECT_EQ(f.position(2, 1), 0.6);
  EXPECT_EQ(f.radius[0], 0.05);
  EXPECT_NEAR(f.box.lo[0], 0.05, 1e-15);
  EXPECT_NEAR(f.box.hi[2], 0.7, 1e-15);
  const auto g = parse_yade_text("#format id_x_y_z_r_matId\n7 0 0 0 1 0\n3 5 0 0 1 0\n", "y.txt");
  EXPECT_EQ(g.id[0], 7);
  EXPECT_EQ(g.id[1], 3);
  auto refusal = [](const std::string& text) {
    try {
      parse_yade_text(text, "y.txt");
    } catch (const gh::InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(refusal("#format x_y_z\n0 0 0\n").find("y.txt:1: unknown YADE text format"), std::string::npos);
  EXPECT_NE(refusal("0 0 0 1\n").find("y.txt:1: expected YADE's '#format x_y_z_r' line first"), std::string::npos);
  EXPECT_NE(refusal("#format x_y_z_r\n0 0 0\n").find("y.txt:2: 3 values"), std::string::npos);
  EXPECT_NE(refusal("#format x_y_z_r\n0 0 0 1 7\n").find("y.txt:2: 5 values; format x_y_z_r has 4"), std::string::npos);
  EXPECT_NE(refusal("#format x_y_z_r\n0 0 0 1\n0 0 x 1\n").find("y.txt:3:"), std::string::npos);
  EXPECT_NE(refusal("#format x_y_z_r\n0 0 0 -1\n").find("radius must be positive"), std::string::npos);
  EXPECT_NE(refusal("#format id_x_y_z_r_matId\n1 0 0 0 1 0\n1 2 0 0 1 0\n").find("appears twice"), std::string::npos);
  EXPECT_NE(refusal("#format x_y_z_r\n# nothing\n").find("no sphere"), std::string::npos);
}
