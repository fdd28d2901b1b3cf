// Planted vortices: a sum of Gaussian stream functions of known signs and centres, sampled as a P1
// field on the Delaunay mesh of a random point cloud, with and without nodal noise.
//
// Noise model: i.i.d. uniform nodal noise in [−η·A, η·A], A the largest amplitude, added to the
// potential itself. This is harsher than noise on the displacements (which the HHD's Poisson solves
// smooth), so the bounds below are derived for it:
//   * stability of persistence: noise of amplitude ε = ηA changes every persistence by at most 2ε
//     and creates only pairs of persistence ≤ 2ε; a threshold above 2ε/range keeps the planted
//     vortices only, as long as each planted persistence (≈ its amplitude A_k, the background being
//     0) exceeds the threshold by 2ε;
//   * location: the noisy extremum's node has a noise-free value within 2ε of the peak, i.e. lies
//     within σ·√(−2 ln(1 − 2ε/A_k)) of the centre, plus one mesh spacing (P1) and one grid spacing.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "planted.hpp"
#include "vortices/extrema.hpp"
#include "vortices/sampling.hpp"

using namespace gh::vortices;
using gh::Mask;
using planted::GaussianVortex;

namespace {

const std::vector<GaussianVortex> kVortices = {
    // Centres off the grid nodes (spacing 0.01), so that "within one spacing" is not trivial.
    {Eigen::Vector2d(0.2537, 0.3012), +1, 1.0, 0.07},
    {Eigen::Vector2d(0.7041, 0.2466), -1, 0.8, 0.06},
    {Eigen::Vector2d(0.2983, 0.7429), -1, 1.2, 0.07},
    {Eigen::Vector2d(0.7178, 0.7055), +1, 0.9, 0.08},
};
constexpr double kMaxAmplitude = 1.2;
constexpr double kSpacing = 0.01;

struct Fixture {
  Eigen::Matrix2Xd points;
  Triangles tris;
  double mesh_spacing = 0;
};

const Fixture& fixture() {
  static const Fixture f = [] {
    Fixture x;
    x.points = planted::random_cloud(2, 20000, 1234, Eigen::Vector2d::Zero(), Eigen::Vector2d::Ones());
    x.tris = planted::delaunay_2d(x.points);
    x.mesh_spacing = 1.0 / std::sqrt(20000.0);
    return x;
  }();
  return f;
}

GridMap sample_planted(double eta, unsigned seed) {
  const Fixture& f = fixture();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> noise(-eta * kMaxAmplitude, eta * kMaxAmplitude);
  Eigen::VectorXd psi(f.points.cols());
  for (Eigen::Index i = 0; i < psi.size(); ++i) psi(i) = planted::stream_function(kVortices, f.points.col(i)) + noise(rng);
  return sample_plane(f.points, f.tris, psi, Mask(), grid_covering_true_nodes(f.points, Mask(), kSpacing));
}

// Every planted vortex matched by exactly one extremum of its handedness within `tolerance(k)`, and
// nothing else reported.
template <class Tolerance>
void expect_exactly_the_planted(const std::vector<Extremum>& found, Tolerance tolerance) {
  ASSERT_EQ(found.size(), kVortices.size());
  std::vector<bool> used(found.size(), false);
  for (std::size_t k = 0; k < kVortices.size(); ++k) {
    const Handedness kind = kVortices[k].sign < 0 ? Handedness::right : Handedness::left;  // minimum → right
    int matches = 0;
    for (std::size_t e = 0; e < found.size(); ++e) {
      const double d = (Eigen::Vector2d(found[e].x, found[e].y) - kVortices[k].centre).norm();
      if (found[e].kind == kind && d <= tolerance(k) && !used[e]) {
        used[e] = true;
        ++matches;
      }
    }
    EXPECT_EQ(matches, 1) << "planted vortex " << k;
  }
}

double noisy_location_bound(std::size_t k, double eta) {
  const GaussianVortex& v = kVortices[k];
  const double eps = eta * kMaxAmplitude;
  return v.sigma * std::sqrt(-2 * std::log(1 - 2 * eps / v.amplitude)) + fixture().mesh_spacing + kSpacing;
}

}  // namespace

TEST(PlantedVortices, NoiseFreeAllFoundWithinOneGridSpacingWithTheRightHandedness) {
  const GridMap map = sample_planted(0.0, 1);
  expect_exactly_the_planted(persistent_extrema(map), [](std::size_t) { return kSpacing; });
}

TEST(PlantedVortices, FivePercentNoiseDefaultThresholdKeepsExactlyThePlanted) {
  for (const unsigned seed : {2u, 12u, 22u}) {
    const GridMap map = sample_planted(0.05, seed);
    // Plain neighbourhood extrema explode ...
    EXPECT_GT(persistent_extrema(map, 0.0).size(), 20 * kVortices.size());
    // ... the default 5 % threshold (above 2ε / range ≈ 0.12 / 2.2) keeps exactly the planted ones.
    expect_exactly_the_planted(persistent_extrema(map, kDefaultPersistenceFraction),
                               [](std::size_t k) { return noisy_location_bound(k, 0.05); });
  }
}

TEST(PlantedVortices, TwentyPercentNoiseWithAThresholdAboveTheNoise) {
  // Here 2ε = 0.48 is about 20 % of the range (≈ 2.5), so the threshold must be raised to 20 %. The
  // worst-case bound is then not met for the weakest vortex (0.8 − 0.48 < 0.5), so this checks the
  // typical case, over three noise draws; noise pairs reach about 10 % of the range, the planted
  // vortices 35 % or more.
  for (const unsigned seed : {3u, 13u, 23u}) {
    const GridMap map = sample_planted(0.20, seed);
    EXPECT_GT(persistent_extrema(map, 0.0).size(), 50 * kVortices.size());
    EXPECT_GT(persistent_extrema(map, kDefaultPersistenceFraction).size(), kVortices.size());  // 5 % is too low here
    expect_exactly_the_planted(persistent_extrema(map, 0.20), [](std::size_t k) { return noisy_location_bound(k, 0.20); });
  }
}
