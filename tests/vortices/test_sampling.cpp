// Sampling a P1 field on section grids: exact linear interpolation, no holes, masking, sections.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "core/error.hpp"
#include "planted.hpp"
#include "vortices/sampling.hpp"

using namespace gh::vortices;
using gh::Mask;

namespace {

Eigen::Matrix3Xd unit_cube_cloud(int n, unsigned seed) {
  return planted::random_cloud(3, n, seed, Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones());
}

// Value of the P1 field at q by brute force: the first tetrahedron whose four sub-volumes (q replacing
// one corner) all have the sign of its own volume; the weights are those sub-volume ratios (Cramer's
// rule), a different computation from the library's inverse edge matrix.
double brute_force_p1(const Eigen::Matrix3Xd& p, const Tets& tets, const Eigen::VectorXd& f, const Eigen::Vector3d& q,
                      bool& found) {
  auto vol = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c, const Eigen::Vector3d& d) {
    return (b - a).cross(c - a).dot(d - a);
  };
  for (Eigen::Index t = 0; t < tets.cols(); ++t) {
    Eigen::Vector3d c[4];
    for (int k = 0; k < 4; ++k) c[k] = p.col(tets(k, t));
    const double v = vol(c[0], c[1], c[2], c[3]);
    if (std::abs(v) < 1e-14) continue;
    double w[4];
    bool inside = true;
    for (int k = 0; k < 4; ++k) {
      Eigen::Vector3d d[4] = {c[0], c[1], c[2], c[3]};
      d[k] = q;
      w[k] = vol(d[0], d[1], d[2], d[3]) / v;
      if (w[k] < -1e-9) inside = false;
    }
    if (!inside) continue;
    found = true;
    return w[0] * f(tets(0, t)) + w[1] * f(tets(1, t)) + w[2] * f(tets(2, t)) + w[3] * f(tets(3, t));
  }
  found = false;
  return 0;
}

}  // namespace

TEST(Sampling, LinearFieldIsReproducedExactlyAndTheBoxHasNoHoles) {
  const Eigen::Matrix3Xd p = unit_cube_cloud(3000, 7);
  const Tets tets = planted::delaunay_3d(p);
  auto linear = [](const Eigen::Vector3d& x) { return 1.0 + 2.0 * x.x() - 3.0 * x.y() + 0.5 * x.z(); };
  Eigen::VectorXd f(p.cols());
  for (Eigen::Index i = 0; i < p.cols(); ++i) f(i) = linear(p.col(i));
  const GridSpec grid = grid_covering_true_nodes(p, Mask(), 0.05);
  ASSERT_EQ(grid.nx, 21);
  ASSERT_EQ(grid.ny, 21);
  // Depths include a face of the box (z = 0) and a plane through many nodes' neighbourhoods.
  const std::vector<double> depths = {0.0, 0.3, 0.71, 1.0};
  const std::vector<GridMap> maps = sample_sections(p, tets, f, Mask(), depths, grid);
  ASSERT_EQ(maps.size(), depths.size());
  for (std::size_t k = 0; k < maps.size(); ++k) {
    EXPECT_EQ(maps[k].z, depths[k]);
    // The hull is the unit cube, so every grid point of every section (faces included) is inside.
    EXPECT_EQ(maps[k].valid_count(), 21 * 21) << "z = " << depths[k];
    for (Eigen::Index j = 0; j < grid.ny; ++j)
      for (Eigen::Index i = 0; i < grid.nx; ++i)
        EXPECT_NEAR(maps[k].values(i, j), linear(Eigen::Vector3d(maps[k].x(i), maps[k].y(j), depths[k])), 1e-12);
  }
}

TEST(Sampling, RandomNodalFieldMatchesBruteForceBarycentricInterpolation) {
  const Eigen::Matrix3Xd p = unit_cube_cloud(400, 11);
  const Tets tets = planted::delaunay_3d(p);
  std::mt19937 rng(5);
  std::normal_distribution<double> n01;
  Eigen::VectorXd f(p.cols());
  for (Eigen::Index i = 0; i < f.size(); ++i) f(i) = n01(rng);
  const GridSpec grid = grid_covering_true_nodes(p, Mask(), 1.0 / 17);
  const std::vector<GridMap> maps = sample_sections(p, tets, f, Mask(), {0.123, 0.5}, grid);
  for (const GridMap& m : maps)
    for (Eigen::Index j = 0; j < grid.ny; ++j)
      for (Eigen::Index i = 0; i < grid.nx; ++i) {
        bool found = false;
        const double expected = brute_force_p1(p, tets, f, Eigen::Vector3d(m.x(i), m.y(j), m.z), found);
        ASSERT_TRUE(found);
        EXPECT_NEAR(m.values(i, j), expected, 1e-9);
      }
}

TEST(Sampling, PlaneSamplingIsExactIn2D) {
  const Eigen::Matrix2Xd p = planted::random_cloud(2, 2000, 3, Eigen::Vector2d(-1, 0), Eigen::Vector2d(2, 0.5));
  const Triangles tris = planted::delaunay_2d(p);
  Eigen::VectorXd f(p.cols());
  for (Eigen::Index i = 0; i < p.cols(); ++i) f(i) = 4.0 - p(0, i) + 7.0 * p(1, i);
  const GridSpec grid = grid_covering_true_nodes(p, Mask(), 0.01);
  EXPECT_EQ(grid.nx, 301);
  EXPECT_EQ(grid.ny, 51);
  const GridMap m = sample_plane(p, tris, f, Mask(), grid);
  EXPECT_EQ(m.valid_count(), 301 * 51);
  for (Eigen::Index j = 0; j < grid.ny; ++j)
    for (Eigen::Index i = 0; i < grid.nx; ++i) EXPECT_NEAR(m.values(i, j), 4.0 - m.x(i) + 7.0 * m.y(j), 1e-12);
}

TEST(Sampling, PointsOutsideTheMeshOrAmongVirtualNodesOnlyAreMasked) {
  // True nodes inside the disk of radius 0.3 around (0.5, 0.5), virtual nodes outside it; the grid
  // covers the true nodes' bounding box, whose corners lie in the virtual-only region.
  const Eigen::Matrix2Xd p = planted::random_cloud(2, 4000, 9, Eigen::Vector2d::Zero(), Eigen::Vector2d::Ones());
  const Triangles tris = planted::delaunay_2d(p);
  const Eigen::Vector2d centre(0.5, 0.5);
  Mask is_virtual(p.cols());
  for (Eigen::Index i = 0; i < p.cols(); ++i) is_virtual(i) = (p.col(i) - centre).norm() > 0.3;
  // Longest edge of a triangle with a true node: only such triangles carry values.
  double longest_edge = 0;
  for (Eigen::Index t = 0; t < tris.cols(); ++t)
    for (int a = 0; a < 3 && !(is_virtual(tris(0, t)) && is_virtual(tris(1, t)) && is_virtual(tris(2, t))); ++a)
      longest_edge = std::max(longest_edge, (p.col(tris(a, t)) - p.col(tris((a + 1) % 3, t))).norm());
  ASSERT_LT(longest_edge, 0.1);
  const GridSpec grid = grid_covering_true_nodes(p, is_virtual, 0.01);
  EXPECT_GT(grid.x0, 0.19);
  EXPECT_LT(grid.x0 + (grid.nx - 1) * grid.spacing, 0.82);
  const GridMap m = sample_plane(p, tris, Eigen::VectorXd::Ones(p.cols()), is_virtual, grid);
  int checked_inside = 0, checked_outside = 0;
  for (Eigen::Index j = 0; j < grid.ny; ++j)
    for (Eigen::Index i = 0; i < grid.nx; ++i) {
      const double r = (Eigen::Vector2d(m.x(i), m.y(j)) - centre).norm();
      // A point farther than one edge from the disk lies in cells of virtual nodes only.
      if (r > 0.3 + longest_edge) {
        EXPECT_TRUE(std::isnan(m.values(i, j)));
        ++checked_outside;
      }
      if (r < 0.3 - longest_edge) {
        EXPECT_EQ(m.values(i, j), 1.0);
        ++checked_inside;
      }
    }
  EXPECT_GT(checked_inside, 1000);
  EXPECT_GT(checked_outside, 20);

  // Outside the mesh: a triangle-shaped cloud leaves the upper-left half of its bounding box empty.
  Eigen::Matrix2Xd q(2, 3);
  q << 0, 1, 1, 0, 0, 1;
  Triangles one(3, 1);
  one << 0, 1, 2;
  const GridMap tri_map = sample_plane(q, one, Eigen::Vector3d(1, 2, 3), Mask(), grid_covering_true_nodes(q, Mask(), 0.25));
  for (Eigen::Index j = 0; j < 5; ++j)
    for (Eigen::Index i = 0; i < 5; ++i) {
      if (j > i) {
        EXPECT_TRUE(std::isnan(tri_map.values(i, j))) << i << "," << j;
      } else {
        // Linear interpolation of 1, 2, 3 at (0,0), (1,0), (1,1): f = 1 + x + y.
        EXPECT_NEAR(tri_map.values(i, j), 1 + 0.25 * i + 0.25 * j, 1e-14) << i << "," << j;
      }
    }
}

TEST(Sampling, SectionDepths) {
  const std::vector<double> paper = paper_sections(0.0, 0.08, 0.001);
  ASSERT_EQ(paper.size(), 3u);
  EXPECT_DOUBLE_EQ(paper[0], 0.001);
  EXPECT_DOUBLE_EQ(paper[1], 0.04);
  EXPECT_DOUBLE_EQ(paper[2], 0.079);
  const std::vector<double> five = even_sections(-0.02, 0.02, 5, 0.0);
  ASSERT_EQ(five.size(), 5u);
  for (int k = 0; k < 5; ++k) EXPECT_NEAR(five[static_cast<std::size_t>(k)], -0.02 + 0.01 * k, 1e-15);
  EXPECT_EQ(even_sections(0.0, 1.0, 1, 0.0), std::vector<double>{0.5});
  EXPECT_THROW(even_sections(0.0, 1.0, 0, 0.0), gh::InputError);
  EXPECT_THROW(even_sections(0.0, 1.0, 3, 0.6), gh::InputError);

  Eigen::Matrix3Xd p(3, 3);
  p << 0, 1, 5, 0, 1, 5, -1, 2, 9;
  Mask v(3);
  v << false, false, true;
  EXPECT_EQ(true_depth_range(p, v), std::make_pair(-1.0, 2.0));
  v.setConstant(true);
  EXPECT_THROW(true_depth_range(p, v), gh::InputError);
}

TEST(Sampling, GridCoversTheTrueNodesBoundingBox) {
  Eigen::Matrix2Xd p(2, 3);
  p << 0.1, 1.1, 0.6, 0.2, 0.7, 0.25;
  const GridSpec g = grid_covering_true_nodes(p, Mask(), 0.1);
  EXPECT_DOUBLE_EQ(g.x0, 0.1);
  EXPECT_DOUBLE_EQ(g.y0, 0.2);
  EXPECT_EQ(g.nx, 11);  // 0.1 … 1.1
  EXPECT_EQ(g.ny, 6);   // 0.2 … 0.7
  const GridSpec g3 = grid_covering_true_nodes(p, Mask(), 0.3);
  EXPECT_EQ(g3.nx, 5);  // 4 cells of 0.3 are needed to reach 1.1 from 0.1
  EXPECT_THROW(grid_covering_true_nodes(p, Mask(), 0.0), gh::InputError);
  EXPECT_THROW(grid_covering_true_nodes(p, Mask(), -1.0), gh::InputError);
}

TEST(Sampling, DefaultSpacingFromNearestNeighbours) {
  // A square lattice of pitch a, each square split into two triangles: every node's nearest
  // neighbour along an edge is at distance a (diagonals are longer).
  const double a = 0.0025;
  const int n = 6;
  Eigen::MatrixXd p(2, n * n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) p.col(i + n * j) = Eigen::Vector2d(a * i, a * j);
  Eigen::MatrixXi tris(3, 2 * (n - 1) * (n - 1));
  int t = 0;
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const int v0 = i + n * j, v1 = v0 + 1, v2 = v0 + n, v3 = v2 + 1;
      tris(0, t) = v0, tris(1, t) = v1, tris(2, t) = v3;
      ++t;
      tris(0, t) = v0, tris(1, t) = v3, tris(2, t) = v2;
      ++t;
    }
  EXPECT_NEAR(median_nearest_true_neighbour(p, tris, Mask()), a, 1e-15);
  // With every other column virtual, true nodes have no true neighbour along x, only along y.
  Mask v(n * n);
  for (int k = 0; k < n * n; ++k) v(k) = (k % n) % 2 == 1;
  EXPECT_NEAR(median_nearest_true_neighbour(p, tris, v), a, 1e-15);
  v.setConstant(true);
  EXPECT_THROW(median_nearest_true_neighbour(p, tris, v), gh::InputError);
}

TEST(Sampling, RejectsInconsistentInput) {
  Eigen::Matrix2Xd q(2, 3);
  q << 0, 1, 1, 0, 0, 1;
  Triangles one(3, 1);
  one << 0, 1, 3;
  const GridSpec g = grid_covering_true_nodes(q, Mask(), 0.5);
  EXPECT_THROW(sample_plane(q, one, Eigen::Vector3d(1, 2, 3), Mask(), g), gh::InputError);
  one << 0, 1, 2;
  EXPECT_THROW(sample_plane(q, one, Eigen::Vector2d(1, 2), Mask(), g), gh::InputError);
}
