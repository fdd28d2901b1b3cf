// Void ratio on lattices with known e, random placement, validation, one small compaction.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <numbers>

#include "core/config.hpp"
#include "core/error.hpp"
#include "specimen/config.hpp"
#include "specimen/generator.hpp"
#include "specimen/packing.hpp"

namespace sp = gh::specimen;

namespace {

// n³ cells of side `cell`, each holding the sphere centres `basis` (in cell units), radius r.
sp::Packing lattice(int n, double cell, double r, const std::vector<gh::Vec3>& basis) {
  sp::Packing p;
  const auto count = static_cast<Eigen::Index>(n * n * n * static_cast<int>(basis.size()));
  p.centres.resize(3, count);
  p.radii = Eigen::VectorXd::Constant(count, r);
  Eigen::Index k = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int l = 0; l < n; ++l)
        for (const auto& q : basis) p.centres.col(k++) = cell * (gh::Vec3(i, j, l) + q);
  gh::Box box;
  box.hi = gh::Vec3::Constant(n * cell);
  p.box = box;
  return p;
}

}  // namespace

TEST(VoidRatio, SimpleCubic) {
  // Spheres of radius r touching their neighbours and the walls: φ = π/6, e = 6/π − 1.
  const double r = 1e-3;
  const auto p = lattice(5, 2 * r, r, {{0.5, 0.5, 0.5}});
  EXPECT_NEAR(sp::void_ratio(p), 6.0 / std::numbers::pi - 1.0, 1e-12);
}

TEST(VoidRatio, BodyCentredAndFaceCentredCubic) {
  // One lattice period per cell (spheres cut by the box counted once): BCC φ = π√3/8,
  // FCC φ = π/(3√2).
  const double a = 1e-3;
  const auto bcc = lattice(4, a, std::sqrt(3.0) * a / 4, {{0.25, 0.25, 0.25}, {0.75, 0.75, 0.75}});
  EXPECT_NEAR(sp::void_ratio(bcc), 8.0 / (std::numbers::pi * std::sqrt(3.0)) - 1.0, 1e-12);
  const auto fcc = lattice(4, a, a / (2 * std::sqrt(2.0)), {{0.25, 0.25, 0.25}, {0.75, 0.75, 0.25}, {0.75, 0.25, 0.75}, {0.25, 0.75, 0.75}});
  EXPECT_NEAR(sp::void_ratio(fcc), 3.0 * std::sqrt(2.0) / std::numbers::pi - 1.0, 1e-12);
  EXPECT_NEAR(sp::void_ratio(fcc), 0.3505, 1e-4);
}

TEST(Placement, NoOverlapInsideBoxReproducible) {
  const auto g = sp::GradingCurve::linear(1e-3, 2e-3);
  gh::Box box;
  box.hi = gh::Vec3(0.02, 0.02, 0.02);
  const auto s = sp::draw_grading(g, 0.3 * box.volume(), 11);
  const Eigen::VectorXd r = s.diameters / 2;
  const auto x = sp::place_randomly(r, box, 11);
  const auto x2 = sp::place_randomly(r, box, 11);
  EXPECT_TRUE(x == x2);
  EXPECT_FALSE(x == sp::place_randomly(r, box, 12));
  for (Eigen::Index i = 0; i < r.size(); ++i) {
    for (int ax = 0; ax < 3; ++ax) {
      EXPECT_GE(x(ax, i) - r[i], box.lo[ax]);
      EXPECT_LE(x(ax, i) + r[i], box.hi[ax]);
    }
    for (Eigen::Index j = 0; j < i; ++j) ASSERT_GE((x.col(i) - x.col(j)).norm(), r[i] + r[j]) << i << " " << j;
  }
}

// Every example specimen file reads and passes validation (its keys, units and ranges).
TEST(Validation, ExampleFilesAreValid) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(std::filesystem::path(GH_SOURCE_DIR) / "examples")) {
    const std::string name = e.path().filename().string();
    if (!name.starts_with("specimen_") || e.path().extension() != ".toml") continue;
    auto cfg = gh::Config::load(e.path());
    EXPECT_NO_THROW(sp::validate(sp::read_specimen_config(cfg))) << name;
    ++n;
  }
  EXPECT_GE(n, 4);
}

TEST(Validation, ProblemsRefusedBeforeWork) {
  auto ok = [] {
    sp::SpecimenParams p;
    p.box_size = gh::Vec3(0.01, 0.01, 0.01);
    p.grading = sp::GradingCurve::linear(1e-3, 2e-3);
    p.e0 = 0.7;
    return p;
  };
  EXPECT_NO_THROW(sp::validate(ok()));
  auto p = ok();
  p.confining_stress = 0;
  EXPECT_THROW(sp::validate(p), gh::InputError);
  p = ok();
  p.confining_stress = -1e5;
  EXPECT_THROW(sp::validate(p), gh::InputError);
  p = ok();
  p.material.density = 0;
  EXPECT_THROW(sp::validate(p), gh::InputError);
  p = ok();
  p.box_size[1] = 1.5e-3;  // below d_max
  EXPECT_THROW(sp::validate(p), gh::InputError);
  p = ok();
  p.e0 = 0.45;  // below the 0.50 bound for d_max/d_min ≤ 3
  EXPECT_THROW(sp::validate(p), gh::InputError);
  p = ok();
  p.e0 = 3.0;  // looser than the loose cloud (e = 1/0.3 − 1 = 2.33)
  EXPECT_THROW(sp::validate(p), gh::InputError);
  // generate() validates first: nothing runs.
  p = ok();
  p.e0 = 0.3;
  EXPECT_THROW(sp::generate(p), gh::InputError);
  EXPECT_DOUBLE_EQ(sp::lowest_reachable_e0(sp::GradingCurve::linear(1.25e-3, 3.75e-3)), 0.50);
}

namespace {
// A small compaction with 0.8–1.6 mm grains, one thread (bitwise reproducible for a fixed count).
sp::SpecimenParams small_compaction(const gh::Vec3& box, double e0, double e0_tolerance, std::uint64_t seed) {
  sp::SpecimenParams p;
  p.box_size = box;
  p.grading = sp::GradingCurve::linear(0.8e-3, 1.6e-3);
  p.e0 = e0;
  p.seed = seed;
  p.quiet = true;
  p.threads = 1;
  p.compaction.e0_tolerance = e0_tolerance;
  return p;
}
}  // namespace

TEST(Compaction, SmallSpecimenReachesTargetAtConfiningStress) {
  // ≈ 450 spheres in an 8 mm cube: the walls make this box loose (frictionless compaction stops
  // near e = 0.72, friction 10° near 0.87), so the target is 0.79, reached by lowering the friction.
  const sp::SpecimenParams p = small_compaction(gh::Vec3(0.008, 0.008, 0.008), 0.79, 0.01, 3);
  const auto r = sp::generate(p);
  EXPECT_GT(r.packing.size(), 350u);
  EXPECT_LT(r.packing.size(), 550u);
  EXPECT_TRUE(r.e0_met);
  EXPECT_NEAR(sp::void_ratio(r.packing), p.e0, 0.01);  // independent of the generator's own figure
  for (double s : r.wall_stress) EXPECT_NEAR(s, 200e3, 0.02 * 200e3);
  EXPECT_LT(r.unbalanced, 1e-3);
  EXPECT_GT(r.coordination, 3.0);
  EXPECT_LT(r.max_overlap, 0.05);
  EXPECT_LT(r.mean_overlap, 0.005);
  EXPECT_LT(r.compaction_friction, p.material.friction_angle);
  // Density scaling: the time step of the largest sphere, 0.5·R_max·sqrt(ρ/E_c).
  EXPECT_NEAR(r.dt, 0.5 * r.packing.radii.maxCoeff() * std::sqrt(p.material.density / p.material.young), 1e-9 * r.dt);
  // Reproducible by seed: same seed, same packing bit for bit.
  const auto r2 = sp::generate(p);
  EXPECT_TRUE(r.packing.centres == r2.packing.centres);
  EXPECT_TRUE(r.packing.radii == r2.packing.radii);
}

namespace {
// Lengths of the final box divided by the target's, and their spread (max/min − 1).
double aspect_drift(const sp::SpecimenResult& r, const gh::Vec3& target) {
  const gh::Vec3 ratio = r.packing.box->size().array() / target.array();
  return ratio.maxCoeff() / ratio.minCoeff() - 1.0;
}
}  // namespace

// An elongated box (the paper's 1 : 3.5 : 2 proportions, small) keeps its shape: the walls close
// in with one isotropic strain while densifying, and the final per-wall stress servo only evens
// out a few per cent of stress anisotropy. With and without density scaling.
TEST(Compaction, ElongatedBoxKeepsItsShape) {
  for (bool scaled : {true, false}) {
    sp::SpecimenParams p = small_compaction(gh::Vec3(0.006, 0.021, 0.012), 0.75, 0.02, 5);
    p.compaction.density_scaling = scaled;
    const auto r = sp::generate(p);
    const double drift = aspect_drift(r, p.box_size);
    std::printf("density scaling %d: %zu spheres, e0 %.4f, %ld steps, box %.3f x %.3f x %.3f mm, aspect drift %.2f %%\n", scaled,
                r.packing.size(), r.e0, r.steps, r.packing.box->size()[0] * 1e3, r.packing.box->size()[1] * 1e3,
                r.packing.box->size()[2] * 1e3, 100 * drift);
    EXPECT_TRUE(r.e0_met);
    for (double s : r.wall_stress) EXPECT_NEAR(s, 200e3, 0.02 * 200e3);
    EXPECT_LT(drift, 0.003);  // servoing each wall on its own drifts by 0.5–1.3 % here
  }
}

namespace {
// Touching pairs counted from the packing itself (all pairs: |x_i − x_j| < r_i + r_j), 2·pairs/N.
double coordination_of(const sp::Packing& p) {
  const auto n = p.centres.cols();
  long pairs = 0;
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = i + 1; j < n; ++j) pairs += (p.centres.col(i) - p.centres.col(j)).norm() < p.radii[i] + p.radii[j];
  return 2.0 * static_cast<double>(pairs) / static_cast<double>(n);
}
}  // namespace

// The opening (compaction.opening_strain): a dense assembly dilated until its contacts open and
// compressed again with the full friction jams with fewer contacts at almost the same void ratio
// (frictional grains stop where the first few contacts can hold them, instead of sliding on into
// the low-friction stage's many contacts; the idea of Agnolin & Roux's dense, poorly coordinated
// states, Phys. Rev. E 76, 061302, 2007). Checked from the packing itself: its e and its touching
// pairs, not the generator's figures.
TEST(Compaction, OpeningLowersTheCoordinationAtAlmostTheSameVoidRatio) {
  // (the 450 spheres' last stage stops at e ≈ 0.78, the band's edge: tolerance 0.02)
  sp::SpecimenParams p = small_compaction(gh::Vec3(0.008, 0.008, 0.008), 0.79, 0.02, 3);
  const auto dense = sp::generate(p);
  p.compaction.opening_strain = 0.005;  // gaps of 0.5 % of a centre distance: more than any overlap (< 0.5 % of a radius here)
  const auto opened = sp::generate(p);
  ASSERT_EQ(dense.packing.size(), opened.packing.size());
  std::printf("dense: e %.4f, Z %.3f; opened by 0.5 %%: settled at e %.4f, Z %.3f, then e %.4f, Z %.3f\n", dense.e0,
              coordination_of(dense.packing), opened.dense_e, opened.dense_coordination, opened.e0, coordination_of(opened.packing));
  EXPECT_TRUE(opened.e0_met);
  EXPECT_NEAR(sp::void_ratio(opened.packing), opened.dense_e, 0.005);  // the density barely moves
  EXPECT_NEAR(sp::void_ratio(opened.packing), dense.e0, 0.005);
  EXPECT_LT(coordination_of(opened.packing), coordination_of(dense.packing) - 0.15);
  EXPECT_LT(coordination_of(opened.packing), opened.dense_coordination - 0.15);
  EXPECT_NEAR(coordination_of(opened.packing), opened.coordination, 1e-12);
  for (double s : opened.wall_stress) EXPECT_NEAR(s, 200e3, 0.02 * 200e3);
  EXPECT_LT(opened.unbalanced, 1e-3);
}

// 2D: a layer of discs compacted by four walls to a 2D void ratio, checked from the packing with
// the discs' areas (A − Σ π·R²)/Σ π·R², every centre on the layer's mid-plane, the four walls at
// σc over length × thickness; written and read back as a 2D packing.
TEST(Compaction, PlanarLayerReachesTargetVoidRatioOfTheDiscs) {
  sp::SpecimenParams p = small_compaction(gh::Vec3(0.02, 0.04, 0.0012), 0.22, 0.01, 4);
  p.dimension = 2;
  const auto r = sp::generate(p);
  EXPECT_EQ(r.packing.dimension, 2);
  const gh::Box box = *r.packing.box;
  EXPECT_EQ(box.lo[2], 0.0);
  EXPECT_EQ(box.hi[2], 0.0012);
  double discs = 0;
  for (Eigen::Index i = 0; i < r.packing.radii.size(); ++i) {
    ASSERT_EQ(r.packing.centres(2, i), 0.0006);
    discs += std::numbers::pi * r.packing.radii[i] * r.packing.radii[i];
  }
  const double area = box.size()[0] * box.size()[1];
  EXPECT_NEAR((area - discs) / discs, p.e0, 0.01);
  EXPECT_NEAR(sp::void_ratio(r.packing), (area - discs) / discs, 1e-12);
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(r.wall_stress[k], 200e3, 0.02 * 200e3) << k;
  EXPECT_EQ(r.wall_stress[4], 0.0);
  EXPECT_GT(r.coordination, 3.0);  // frictional discs: about 3–4
  EXPECT_LT(r.coordination, 4.5);
  const auto dir = std::filesystem::temp_directory_path() / "gh_planar_packing";
  std::filesystem::create_directories(dir);
  sp::write_packing(dir / "p.csv", r.packing);
  const sp::Packing back = sp::read_packing(dir / "p.csv");
  EXPECT_EQ(back.dimension, 2);
  EXPECT_EQ(back.centres, r.packing.centres);
  EXPECT_NEAR(sp::void_ratio(back), sp::void_ratio(r.packing), 1e-12);
  std::filesystem::remove_all(dir);
  EXPECT_DOUBLE_EQ(sp::lowest_reachable_e0(sp::GradingCurve::linear(1.25e-3, 3.75e-3), 2), 0.18);
  p.e0 = 0.15;
  EXPECT_THROW(sp::validate(p), gh::InputError);
}

// A 2D packing file must name its box and keep every centre on one plane inside it.
TEST(Packing, PlanarFilesRefusedOffThePlane) {
  const std::string head = "# box 0 0 0 0.01 0.01 0.002\n# dimension 2\nx,y,z,r\n";
  EXPECT_EQ(sp::parse_packing(head + "0.002,0.002,0.001,0.001\n0.005,0.002,0.001,0.001\n", "ok").dimension, 2);
  EXPECT_THROW(sp::parse_packing(head + "0.002,0.002,0.001,0.001\n0.005,0.002,0.0011,0.001\n", "off"), gh::InputError);
  EXPECT_THROW(sp::parse_packing(head + "0.002,0.002,0.003,0.001\n", "outside"), gh::InputError);
  EXPECT_THROW(sp::parse_packing("# dimension 2\nx,y,z,r\n0.002,0.002,0.001,0.001\n", "no box"), gh::InputError);
  EXPECT_THROW(sp::parse_packing("# dimension 4\nx,y,z,r\n0.002,0.002,0.001,0.001\n", "bad"), gh::InputError);
  EXPECT_EQ(sp::parse_packing("x,y,z,r\n0.002,0.002,0.001,0.001\n", "3d").dimension, 3);
}
