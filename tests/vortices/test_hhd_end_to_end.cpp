// End to end through the HHD module (gh::hhd::decompose): a displacement field built from planted
// Gaussian stream functions, ξ = ∇×(ψ e_z) = (∂_yψ, −∂_xψ) evaluated analytically at random grain
// centres, decomposed on their Delaunay mesh; the vortices are then found in the potential that the
// HHD returns (2D: ψ; 3D: v_z on sections). Noise model of the issue: i.i.d. uniform noise on every
// displacement component, a fraction η of the largest |ξ|.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "hhd/decompose.hpp"
#include "vortices/extrema.hpp"
#include "vortices/pipeline.hpp"
#include "vortices/sampling.hpp"

using namespace gh::vortices;

namespace {

struct Vortex {
  Eigen::Vector2d centre;
  double sign;  // −1: minimum of ψ (right-handed), +1: maximum (left-handed)
  double amplitude;
  double sigma;
};

// ψ and its gradient for a sum of Gaussians.
double psi_and_gradient(const std::vector<Vortex>& vortices, const Eigen::Vector2d& x, Eigen::Vector2d& grad) {
  double psi = 0;
  grad.setZero();
  for (const Vortex& v : vortices) {
    const Eigen::Vector2d rel = x - v.centre;
    const double p = v.sign * v.amplitude * std::exp(-rel.squaredNorm() / (2 * v.sigma * v.sigma));
    psi += p;
    grad -= p * rel / (v.sigma * v.sigma);
  }
  return psi;
}

Eigen::MatrixXd random_points(int dim, int n, unsigned seed, const Eigen::VectorXd& hi) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  Eigen::MatrixXd p(dim, n);
  for (int k = 0; k < n; ++k)
    for (int a = 0; a < dim; ++a) p(a, k) = hi(a) * u(rng);
  return p;
}

void add_noise(Eigen::MatrixXd& d, double eta, unsigned seed) {
  if (eta == 0) return;
  std::mt19937 rng(seed);
  const double amplitude = eta * d.colwise().norm().maxCoeff();
  std::uniform_real_distribution<double> u(-amplitude, amplitude);
  for (Eigen::Index k = 0; k < d.size(); ++k) d(k) += u(rng);
}

gh::hhd::Options hhd_options() {
  gh::hhd::Options o;
  o.virtual_nodes.enabled = false;  // the planted potentials vanish near the walls already
  return o;
}

PotentialField potential_of(const gh::hhd::Result& r, int component) {
  PotentialField f;
  f.dim = r.mesh.dim;
  f.points = r.mesh.points;
  f.cells = r.mesh.cells;
  f.potential = r.hhd.v.row(component).transpose();
  f.is_virtual = r.mesh.is_virtual;
  return f;
}

const std::vector<Vortex> kPlanted2D = {
    {Eigen::Vector2d(0.2537, 0.3012), +1, 1.0e-3, 0.07},
    {Eigen::Vector2d(0.7041, 0.2466), -1, 0.8e-3, 0.06},
    {Eigen::Vector2d(0.2983, 0.7429), -1, 1.2e-3, 0.07},
    {Eigen::Vector2d(0.7178, 0.7055), +1, 0.9e-3, 0.08},
};

}  // namespace

class HhdEndToEnd2D : public ::testing::TestWithParam<double> {};

TEST_P(HhdEndToEnd2D, PlantedVorticesFoundInTheStreamFunction) {
  const double eta = GetParam();
  gh::hhd::Input in;
  in.points = random_points(2, 20000, 99, Eigen::Vector2d(1, 1));
  in.displacement.resize(2, in.points.cols());
  for (Eigen::Index i = 0; i < in.points.cols(); ++i) {
    Eigen::Vector2d g;
    psi_and_gradient(kPlanted2D, in.points.col(i), g);
    in.displacement.col(i) = Eigen::Vector2d(g.y(), -g.x());  // ∇×(ψ e_z)
  }
  add_noise(in.displacement, eta, 7);
  const gh::hhd::Result r = gh::hhd::decompose(in, hhd_options());
  ASSERT_EQ(r.hhd.v.rows(), 1);

  VortexOptions o;
  o.spacing = 0.01;
  const VortexAnalysis a = analyse_vortices(potential_of(r, 0), o);
  ASSERT_EQ(a.sections.size(), 1u);
  const std::vector<Extremum>& found = a.sections[0].extrema;
  if (eta > 0) {
    // Plain neighbourhood extrema explode (about 200 at 5 %, 300 at 20 % noise on this cloud).
    EXPECT_GT(a.plain_counts[0], static_cast<Eigen::Index>(25 * kPlanted2D.size()));
  }
  ASSERT_EQ(found.size(), kPlanted2D.size()) << "noise " << eta;
  for (const Vortex& v : kPlanted2D) {
    const Handedness kind = v.sign < 0 ? Handedness::right : Handedness::left;
    int matches = 0;
    for (const Extremum& e : found)
      if (e.kind == kind && (Eigen::Vector2d(e.x, e.y) - v.centre).norm() <= o.spacing) ++matches;
    EXPECT_EQ(matches, 1) << "vortex at " << v.centre.transpose() << ", noise " << eta;
  }
}

INSTANTIATE_TEST_SUITE_P(Noise, HhdEndToEnd2D, ::testing::Values(0.0, 0.05, 0.20));

TEST(HhdEndToEnd3D, TiltedTubesBecomeOneVortexLineEach) {
  // Box 1 × 1 × 0.4. v = v_z e_z with v_z a right-handed tube (minimum) drifting in x and a
  // left-handed one drifting in y; ξ = ∇×v = (∂_y v_z, −∂_x v_z, 0).
  const Eigen::Vector3d hi(1, 1, 0.4);
  auto right_axis = [](double z) { return Eigen::Vector2d(0.30 + 0.25 * z, 0.35); };
  auto left_axis = [](double z) { return Eigen::Vector2d(0.70, 0.60 + 0.25 * z); };
  auto tubes = [&](const Eigen::Vector3d& x) {
    return std::vector<Vortex>{{right_axis(x.z()), -1, 1e-3, 0.09}, {left_axis(x.z()), +1, 0.8e-3, 0.08}};
  };
  gh::hhd::Input in;
  in.points = random_points(3, 16000, 5, hi);
  in.displacement.resize(3, in.points.cols());
  for (Eigen::Index i = 0; i < in.points.cols(); ++i) {
    Eigen::Vector2d g;
    psi_and_gradient(tubes(in.points.col(i)), in.points.col(i).head<2>(), g);
    in.displacement.col(i) = Eigen::Vector3d(g.y(), -g.x(), 0);
  }
  const gh::hhd::Result r = gh::hhd::decompose(in, hhd_options());
  ASSERT_EQ(r.hhd.v.rows(), 3);

  VortexOptions o;
  o.spacing = 0.03;
  o.line_sections = 9;
  const VortexAnalysis a = analyse_vortices(potential_of(r, 2), o);
  ASSERT_EQ(a.lines.size(), 2u);
  EXPECT_NE(a.lines[0].kind, a.lines[1].kind);
  for (const VortexLine& l : a.lines) {
    EXPECT_EQ(l.points.size(), 9u);
    for (const Eigen::Vector3d& q : l.points) {
      const Eigen::Vector2d axis = l.kind == Handedness::right ? right_axis(q.z()) : left_axis(q.z());
      // The HHD's v is the Coulomb-gauge potential, which differs from the planted v_z e_z by a
      // gradient where the tube is tilted; its extremum still lies within about a mesh spacing.
      EXPECT_LE((q.head<2>() - axis).norm(), 2 * o.spacing) << "z = " << q.z();
    }
  }
  for (const auto& s : a.sections) EXPECT_EQ(s.extrema.size(), 2u) << "section z = " << s.z;
}
