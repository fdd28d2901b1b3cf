// The plain CSV reader (spheres with ids): columns by name in any order, r or diameter, optional
// velocities, box and timestep lines, and every refusal naming the line.
#include <gtest/gtest.h>

#include <string>

#include "core/error.hpp"
#include "specimen/id_csv.hpp"

using gh::specimen::parse_id_csv;

namespace {

std::string refusal(const std::string& text) {
  try {
    parse_id_csv(text, "g.csv");
  } catch (const gh::InputError& e) {
    return e.what();
  }
  return "";
}

bool has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace

TEST(IdCsv, ColumnsByNameBoxTimestepAndVelocities) {
  const auto f = parse_id_csv(
      "# timestep 1200\n# box 0 0 0 0.04 0.14 0.08\nz,label,id,y,x,diameter,vz,vx,vy\n"
      "0.03,7,12,0.02,0.01,0.004,3,1,2\n0.05,7,5,0.06,0.02,0.002,0,0,-1\n",
      "g.csv");
  ASSERT_EQ(f.size(), 2u);
  EXPECT_EQ(f.id[0], 12);
  EXPECT_EQ(f.id[1], 5);
  EXPECT_EQ(f.position(0, 0), 0.01);
  EXPECT_EQ(f.position(1, 0), 0.02);
  EXPECT_EQ(f.position(2, 1), 0.05);
  EXPECT_EQ(f.radius[0], 0.002);  // half the diameter
  EXPECT_EQ(f.radius[1], 0.001);
  EXPECT_TRUE(f.has_velocity);
  EXPECT_FALSE(f.has_angular_velocity);
  EXPECT_EQ(f.velocity(0, 0), 1.0);
  EXPECT_EQ(f.velocity(2, 0), 3.0);
  EXPECT_EQ(f.timestep, 1200);
  EXPECT_EQ(f.box.hi.y(), 0.14);
}

TEST(IdCsv, WithoutABoxTheSpheresBoundingBox) {
  const auto f = parse_id_csv("id,x,y,z,r\n1,0.01,0.02,0.03,0.001\n2,0.02,0.03,0.05,0.002\n", "g.csv");
  EXPECT_DOUBLE_EQ(f.box.lo.x(), 0.009);
  EXPECT_DOUBLE_EQ(f.box.hi.z(), 0.052);
  EXPECT_EQ(f.timestep, 0);
}

TEST(IdCsv, RefusalsNameTheProblem) {
  EXPECT_TRUE(has(refusal("x,y,z,r\n1,2,3,1\n"), "missing column 'id'")) << refusal("x,y,z,r\n1,2,3,1\n");
  EXPECT_TRUE(has(refusal("id,x,y,z\n1,1,2,3\n"), "'r' (radius) or 'diameter'"));
  EXPECT_TRUE(has(refusal("id,x,y,z,r,diameter\n1,1,2,3,1,2\n"), "both columns"));
  EXPECT_TRUE(has(refusal("id,x,y,z,r\n1.5,1,2,3,1\n"), "g.csv:2: id 1.5 is not an integer"));
  EXPECT_TRUE(has(refusal("id,x,y,z,r\n4,1,2,3,1\n4,2,2,3,1\n"), "g.csv:3: id 4 appears twice (also line 2)"));
  EXPECT_TRUE(has(refusal("id,x,y,z,r\n4,1,2,3,0\n"), "g.csv:2: radius must be positive"));
  EXPECT_TRUE(has(refusal("id,x,y,z,r\n4,1,nan,3,1\n"), "g.csv:2"));
  EXPECT_TRUE(has(refusal("id,x,y,z,r,vx,vy\n4,1,2,3,1,0,0\n"), "columns vx, vy, vz come together"));
  EXPECT_TRUE(has(refusal("# box 0 0 0 1 1\nid,x,y,z,r\n4,1,2,3,1\n"), "g.csv:1: malformed '# box"));
  EXPECT_TRUE(has(refusal("# timestep x\nid,x,y,z,r\n4,1,2,3,1\n"), "g.csv:1: malformed '# timestep N'"));
  EXPECT_TRUE(has(refusal("id,x,y,z,r\n"), "no sphere"));
}
