// The sign convention, proved on synthetic rotating fields.
//
// The HHD's divergence-free part is r = ∇×(ψ e_z) = (∂_yψ, −∂_xψ). Here the potential is not taken
// from the library: for a prescribed rotating displacement field d, the test integrates ∇ψ =
// (−d_y, d_x) along rays from the vortex centre itself, samples ψ with the library and checks the
// label the library gives the centre, and the sign of the circulation of d around it.
#include <gtest/gtest.h>

#include <cmath>

#include "planted.hpp"
#include "vortices/extrema.hpp"
#include "vortices/sampling.hpp"

using namespace gh::vortices;
using gh::Mask;

namespace {

const Eigen::Vector2d kCentre(0.45, 0.55);
constexpr double kCore = 0.12;

// Displacement of a vortex turning with angular amplitude omega about kCentre (rotation vector
// omega·e_z): d = omega · exp(−r²/(2 core²)) · e_z × (x − c). omega < 0 turns clockwise when the xy
// plane is seen from +z (x to the right, y up).
Eigen::Vector2d rotating_displacement(const Eigen::Vector2d& x, double omega) {
  const Eigen::Vector2d rel = x - kCentre;
  const double g = omega * std::exp(-rel.squaredNorm() / (2 * kCore * kCore));
  return g * Eigen::Vector2d(-rel.y(), rel.x());
}

// ψ(x) − ψ(c) = ∫₀¹ ∇ψ(c + t(x − c))·(x − c) dt with ∇ψ = (−d_y, d_x), by the composite Simpson rule.
double stream_function_by_integration(const Eigen::Vector2d& x, double omega) {
  const int n = 64;
  const Eigen::Vector2d rel = x - kCentre;
  double sum = 0;
  for (int k = 0; k <= n; ++k) {
    const double t = static_cast<double>(k) / n;
    const Eigen::Vector2d d = rotating_displacement(kCentre + t * rel, omega);
    const double integrand = Eigen::Vector2d(-d.y(), d.x()).dot(rel);
    sum += integrand * (k == 0 || k == n ? 1 : (k % 2 ? 4 : 2));
  }
  return sum / (3.0 * n);
}

// Circulation ∮ d·dl counter-clockwise (seen from +z) around a circle of the given radius.
double circulation(const Eigen::Vector2d& centre, double radius, double omega) {
  const int n = 360;
  double sum = 0;
  for (int k = 0; k < n; ++k) {
    const double a = 2 * M_PI * (k + 0.5) / n;
    const Eigen::Vector2d tangent(-std::sin(a), std::cos(a));
    sum += rotating_displacement(centre + radius * Eigen::Vector2d(std::cos(a), std::sin(a)), omega).dot(tangent);
  }
  return sum * 2 * M_PI * radius / n;
}

void expect_single_vortex(const std::vector<Extremum>& found, Handedness kind, double spacing, double omega) {
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].kind, kind);
  EXPECT_LE((Eigen::Vector2d(found[0].x, found[0].y) - kCentre).norm(), spacing);
  // The physical meaning of the label: a right-handed centre has negative counter-clockwise
  // circulation (the grains turn clockwise seen from +z), a left-handed one positive.
  const double gamma = circulation(Eigen::Vector2d(found[0].x, found[0].y), 0.5 * kCore, omega);
  if (kind == Handedness::right) {
    EXPECT_LT(gamma, 0);
  } else {
    EXPECT_GT(gamma, 0);
  }
}

}  // namespace

TEST(Handedness, ClockwiseSeenFromPlusZIsAMinimumAndRightHanded2D) {
  const Eigen::Matrix2Xd p = planted::random_cloud(2, 6000, 21, Eigen::Vector2d::Zero(), Eigen::Vector2d::Ones());
  const Triangles tris = planted::delaunay_2d(p);
  const GridSpec grid = grid_covering_true_nodes(p, Mask(), 0.02);
  for (const double omega : {-1.0, 1.0}) {
    // Sanity of the fixture: at c + (a, 0) a clockwise vortex (omega < 0) moves the grains towards −y.
    EXPECT_EQ(rotating_displacement(kCentre + Eigen::Vector2d(0.05, 0), omega).y() < 0, omega < 0);
    Eigen::VectorXd psi(p.cols());
    for (Eigen::Index i = 0; i < p.cols(); ++i) psi(i) = stream_function_by_integration(p.col(i), omega);
    const GridMap map = sample_plane(p, tris, psi, Mask(), grid);
    expect_single_vortex(persistent_extrema(map), omega < 0 ? Handedness::right : Handedness::left, grid.spacing, omega);
  }
}

TEST(Handedness, SameConventionOnSectionsOfA3DVectorPotential) {
  // v_z(x, y, z) = ψ(x, y): a straight vortex tube along z, sampled on three sections.
  const Eigen::Matrix3Xd p = planted::random_cloud(3, 8000, 22, Eigen::Vector3d::Zero(), Eigen::Vector3d(1, 1, 0.3));
  const Tets tets = planted::delaunay_3d(p);
  const GridSpec grid = grid_covering_true_nodes(p, Mask(), 0.04);
  for (const double omega : {-1.0, 1.0}) {
    Eigen::VectorXd vz(p.cols());
    for (Eigen::Index i = 0; i < p.cols(); ++i) vz(i) = stream_function_by_integration(p.col(i).head<2>(), omega);
    for (const GridMap& map : sample_sections(p, tets, vz, Mask(), {0.05, 0.15, 0.25}, grid))
      expect_single_vortex(persistent_extrema(map), omega < 0 ? Handedness::right : Handedness::left, grid.spacing, omega);
  }
}
