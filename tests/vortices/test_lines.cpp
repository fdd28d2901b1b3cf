// 3D vortex lines: the linking rule on hand-made extrema, and tilted vortex tubes through a
// tetrahedral mesh recovered as one line each by the whole stage (analyse_vortices).
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.hpp"
#include "planted.hpp"
#include "vortices/lines.hpp"
#include "vortices/pipeline.hpp"

using namespace gh::vortices;

namespace {

Extremum at(double x, double y, Handedness kind, double persistence = 1) {
  Extremum e;
  e.x = x;
  e.y = y;
  e.kind = kind;
  e.persistence = persistence;
  return e;
}

constexpr Handedness R = Handedness::right, L = Handedness::left;

}  // namespace

TEST(VortexLines, GreedyNearestLinkingOfTheSameKind) {
  // Sections given out of order; visited by increasing z.
  std::vector<SectionExtrema> s = {
      {0.2, {at(0.00, 0.00, R), at(0.52, 0.00, R), at(1.0, 1.0, L)}},
      {0.0, {at(0.00, 0.00, R), at(0.50, 0.00, R), at(1.0, 1.0, L)}},
      {0.1, {at(0.05, 0.00, R), at(0.45, 0.00, R), at(1.0, 1.0, R), at(3.0, 3.0, L)}},
  };
  // z = 0 → 0.1: line A (0,0) takes (0.05,0) at 0.05, line B (0.5,0) takes (0.45,0) at 0.05;
  // the left extremum at (1,1) has no left partner (the one at (1,1) on z = 0.1 is right-handed);
  // z = 0.1 → 0.2: A (0.05,0) → (0,0), B (0.45,0) → (0.52,0).
  const std::vector<VortexLine> lines = link_vortex_lines(s, 0.1);
  ASSERT_EQ(lines.size(), 2u);
  for (const auto& l : lines) {
    EXPECT_EQ(l.kind, R);
    ASSERT_EQ(l.points.size(), 3u);
    EXPECT_DOUBLE_EQ(l.points[0].z(), 0.0);
    EXPECT_DOUBLE_EQ(l.points[2].z(), 0.2);
  }
  EXPECT_DOUBLE_EQ(lines[0].points[1].x(), 0.05);
  EXPECT_DOUBLE_EQ(lines[0].points[2].x(), 0.00);
  EXPECT_DOUBLE_EQ(lines[1].points[1].x(), 0.45);
  EXPECT_DOUBLE_EQ(lines[1].points[2].x(), 0.52);

  // Single-point lines are kept on request: the two left extrema at (1,1) are two sections apart
  // (no gap bridging), the right one at (1,1) and the left one at (3,3) stand alone.
  EXPECT_EQ(link_vortex_lines(s, 0.1, 1).size(), 2u + 4u);
  // A distance below every step links nothing.
  EXPECT_TRUE(link_vortex_lines(s, 0.01).empty());
}

TEST(VortexLines, EachExtremumExtendsOneLineOnly) {
  // Two lines end near one extremum: the nearer takes it, the other is closed.
  std::vector<SectionExtrema> s = {
      {0.0, {at(0.0, 0.0, R), at(0.3, 0.0, R)}},
      {1.0, {at(0.1, 0.0, R)}},
      {2.0, {at(0.1, 0.0, R)}},
  };
  const std::vector<VortexLine> lines = link_vortex_lines(s, 0.5);
  ASSERT_EQ(lines.size(), 1u);
  ASSERT_EQ(lines[0].points.size(), 3u);
  EXPECT_DOUBLE_EQ(lines[0].points[0].x(), 0.0);
  EXPECT_THROW(link_vortex_lines(s, -1), gh::InputError);
  s[1].z = 0.0;
  EXPECT_THROW(link_vortex_lines(s, 0.5), gh::InputError);
}

TEST(VortexLines, TiltedTubesAreRecoveredAsOneLineEach) {
  // Box 1 × 1 × 0.5; a right-handed tube (minimum of v_z) whose axis drifts by 0.3 in x over the depth
  // (31° from the z axis) and a left-handed one drifting in y.
  const Eigen::Vector3d hi(1, 1, 0.5);
  PotentialField f;
  f.dim = 3;
  f.points = planted::random_cloud(3, 40000, 77, Eigen::Vector3d::Zero(), hi);
  const Eigen::Matrix3Xd p = f.points;
  f.cells = planted::delaunay_3d(p);
  auto right_axis = [](double z) { return Eigen::Vector2d(0.3 + 0.6 * z, 0.35); };
  auto left_axis = [](double z) { return Eigen::Vector2d(0.72, 0.6 + 0.5 * z); };
  f.potential.resize(p.cols());
  for (Eigen::Index i = 0; i < p.cols(); ++i) {
    const double z = p(2, i);
    const Eigen::Vector2d xy = p.col(i).head<2>();
    f.potential(i) = -std::exp(-(xy - right_axis(z)).squaredNorm() / (2 * 0.1 * 0.1)) +
                     0.7 * std::exp(-(xy - left_axis(z)).squaredNorm() / (2 * 0.08 * 0.08));
  }
  VortexOptions o;
  o.spacing = 0.03;
  o.line_sections = 11;
  const VortexAnalysis a = analyse_vortices(f, o);
  ASSERT_EQ(a.line_depths.size(), 11u);
  EXPECT_DOUBLE_EQ(a.face_inset, 0.03);  // default: one grid spacing
  EXPECT_NEAR(a.line_depths.front(), 0.03, 0.01);
  EXPECT_NEAR(a.link_distance, (a.line_depths.back() - a.line_depths.front()) / 10 + 4 * 0.03, 1e-12);
  ASSERT_EQ(a.lines.size(), 2u);
  for (const VortexLine& l : a.lines) {
    EXPECT_EQ(l.points.size(), 11u);
    for (const Eigen::Vector3d& q : l.points) {
      const Eigen::Vector2d axis = l.kind == Handedness::right ? right_axis(q.z()) : left_axis(q.z());
      EXPECT_LE((q.head<2>() - axis).norm(), o.spacing) << "z = " << q.z();
    }
  }
  EXPECT_NE(a.lines[0].kind, a.lines[1].kind);
  // The paper's three sections by default, each with one vortex of each kind.
  ASSERT_EQ(a.sections.size(), 3u);
  for (const auto& s : a.sections) EXPECT_EQ(s.extrema.size(), 2u);
}
