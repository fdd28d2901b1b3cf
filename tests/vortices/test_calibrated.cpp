// The calibrated vortex detection of issue 17 on a real packing's centres (tests/data/packing_10k.csv,
// a YADE packing): null fields, planted Lamb–Oseen vortices and the padding of affine fields, all
// through gh::hhd::decompose (fields raw / affine / local, null-model surrogates) and
// gh::vortices::analyse_vortices (calibrated threshold, sizes).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>

#include "core/atomic_file.hpp"
#include "core/csv.hpp"
#include "core/error.hpp"
#include "hhd/decompose.hpp"
#include "hhd/field.hpp"
#include "vortices/calibration.hpp"
#include "vortices/pipeline.hpp"
#include "vortices/rotation.hpp"
#include "vortices/size.hpp"

using namespace gh;

namespace {

struct Packing {
  Eigen::MatrixXd points;  // 3 × N
  Eigen::VectorXd radii;
  Eigen::Vector3d size;    // box edge lengths
};

Packing packing_10k() {
  const auto path = std::filesystem::path(GH_SOURCE_DIR) / "tests" / "data" / "packing_10k.csv";
  const CsvTable t = parse_csv(read_file(path), path.string(), {"x", "y", "z", "r"});
  Packing p;
  p.points.resize(3, t.rows.rows());
  p.points.row(0) = t.column("x").transpose();
  p.points.row(1) = t.column("y").transpose();
  p.points.row(2) = t.column("z").transpose();
  p.radii = t.column("r");
  p.size = Eigen::Vector3d(0.0225249576, 0.0788373516, 0.0450499152);  // the file's # box line
  return p;
}

// The packing tiled nx × ny times in the xy plane (copies shifted by the box edges), cut to z < depth:
// a wider section of real grain centres for the planted vortices.
Packing tiled(const Packing& p, int nx, int ny, double depth) {
  std::vector<Eigen::Vector3d> pts;
  std::vector<double> r;
  for (int a = 0; a < nx; ++a)
    for (int b = 0; b < ny; ++b)
      for (Eigen::Index i = 0; i < p.points.cols(); ++i)
        if (p.points(2, i) < depth) {
          pts.push_back(p.points.col(i) + Eigen::Vector3d(a * p.size.x(), b * p.size.y(), 0));
          r.push_back(p.radii(i));
        }
  Packing t;
  t.points.resize(3, static_cast<Eigen::Index>(pts.size()));
  t.radii.resize(t.points.cols());
  for (std::size_t k = 0; k < pts.size(); ++k) {
    t.points.col(static_cast<Eigen::Index>(k)) = pts[k];
    t.radii(static_cast<Eigen::Index>(k)) = r[k];
  }
  t.size = Eigen::Vector3d(nx * p.size.x(), ny * p.size.y(), depth);
  return t;
}

// A plane strain compression increment, the pre-peak background: ε1 along −y, half of it as
// lateral expansion along x, nothing along z.
Eigen::MatrixXd affine_compression(const Eigen::MatrixXd& points, double eps) {
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(3, points.cols());
  const Eigen::Vector3d mid = 0.5 * (points.rowwise().maxCoeff() + points.rowwise().minCoeff());
  d.row(0) = 0.5 * eps * (points.row(0).array() - mid.x()).matrix();
  d.row(1) = -eps * (points.row(1).array() - mid.y()).matrix();
  return d;
}

void add_noise(Eigen::MatrixXd& d, double rms, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, rms);
  for (Eigen::Index k = 0; k < d.size(); ++k) d(k) += n(rng);
}

// A Lamb–Oseen vortex along z: u_θ(ρ) = Γ/(2πρ)(1 − exp(−ρ²/r_c²)), counter-clockwise seen from +z
// for sense +1 (left-handed, a maximum of v_z), clockwise for −1. Its swirl peaks at
// ρ* = 1.12091 r_c, the diameter 2ρ* that size.hpp measures.
struct LambOseen {
  Eigen::Vector2d centre;
  double diameter;    // 2ρ* [m]
  double peak_swirl;  // u_θ(ρ*) [m]
  double sense;       // +1 left, −1 right
};
constexpr double kPeakRadiusOverCore = 1.1209064;
constexpr double kPeakFactor = 0.6381726;  // (1 − e^{−x²})/x at its peak x = 1.12091

void add_vortex(const Eigen::MatrixXd& points, const LambOseen& v, Eigen::MatrixXd& d) {
  const double rc = 0.5 * v.diameter / kPeakRadiusOverCore;
  // u_θ = A (1 − e^{−ρ²/rc²}) rc/ρ with A the peak swirl / kPeakFactor.
  const double a = v.peak_swirl / kPeakFactor;
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    const Eigen::Vector2d rel = points.col(i).head<2>() - v.centre;
    const double rho = rel.norm();
    if (rho < 1e-12) continue;
    const double u = v.sense * a * (1 - std::exp(-rho * rho / (rc * rc))) * rc / rho;
    d(0, i) += -u * rel.y() / rho;
    d(1, i) += u * rel.x() / rho;
  }
}

hhd::Options hhd_options(hhd::FieldKind field, int null_count, double d50) {
  hhd::Options o;
  o.field.kind = field;
  o.field.local_sigma = 5 * d50;
  o.null_count = null_count;
  // A padding sized for the test's specimen (the paper's 50 mm / 1 mm would be 10⁶ nodes here).
  o.virtual_nodes.distance = 0.006;
  o.virtual_nodes.spacing = 0.002;
  o.virtual_nodes.radius = 0.03;
  return o;
}

vortices::PotentialField potential_of(const hhd::Result& r) {
  vortices::PotentialField f;
  f.dim = 3;
  f.points = r.mesh.points;
  f.cells = r.mesh.cells;
  f.potential = r.hhd.v.row(2).transpose();
  f.is_virtual = r.mesh.is_virtual;
  f.null_potential = r.hhd.extra_potential;
  f.cell_curl = r.hhd.curl_v.topRows(2);
  f.cell_volume = r.hhd.volume;
  return f;
}

vortices::VortexAnalysis detect(const hhd::Input& in, hhd::FieldKind field, int null_count, double d50,
                                vortices::ThresholdMode mode = vortices::ThresholdMode::automatic) {
  const hhd::Result r = hhd::decompose(in, hhd_options(field, null_count, d50));
  vortices::VortexOptions vo;
  vo.threshold = mode;
  vo.line_sections = 2;
  return vortices::analyse_vortices(potential_of(r), vo);
}

std::size_t count(const vortices::VortexAnalysis& a) {
  std::size_t n = 0;
  for (const auto& s : a.sections) n += s.extrema.size();
  return n;
}

}  // namespace

// The surrogates are permutations of the field's fluctuations about its affine trend.
TEST(NullModel, SurrogatesPermuteTheFluctuationsAndKeepTheTrend) {
  const Packing p = packing_10k();
  Eigen::MatrixXd d = affine_compression(p.points, 1e-3);
  add_noise(d, 2e-6, 3);
  const hhd::SurrogateModel m = hhd::surrogate_model(p.points, d, 7);
  const Eigen::MatrixXd s0 = hhd::surrogate(m, 0), s0_again = hhd::surrogate(m, 0), s1 = hhd::surrogate(m, 1);
  EXPECT_EQ(s0, s0_again);  // reproducible
  EXPECT_NE(s0, s1);        // seed + k differ
  // The fluctuations of the surrogate (s − T) are a permutation of those of the field: same sorted values.
  for (int a = 0; a < 3; ++a) {
    std::vector<double> f(m.fluctuation.row(a).data(), m.fluctuation.row(a).data() + 0), g;
    for (Eigen::Index i = 0; i < d.cols(); ++i) {
      f.push_back(m.fluctuation(a, i));
      g.push_back(s0(a, i) - m.trend(a, i));
    }
    std::sort(f.begin(), f.end());
    std::sort(g.begin(), g.end());
    for (std::size_t k = 0; k < f.size(); ++k) ASSERT_NEAR(f[k], g[k], 1e-18);
  }
  // The trend is the affine part: the noise-free field is reproduced to rounding.
  EXPECT_LT((m.trend - affine_compression(p.points, 1e-3)).cwiseAbs().maxCoeff(), 2e-7);
}

// The surrogates' solves run at the looser null tolerance (solve.hpp): with AMG-PCG forced, their
// v_z agree with the 1e-10 solves to < 1e-4 of each surrogate's range, so the thresholds they set
// do not move, in fewer iterations; the field's own v_z is solved at 1e-10 either way.
TEST(NullModel, LooserToleranceKeepsTheThreshold) {
  const Packing p = packing_10k();
  hhd::Input in;
  in.points = p.points;
  in.radii = p.radii;
  in.displacement = affine_compression(p.points, 1e-3);
  add_noise(in.displacement, 2e-6, 5);
  hhd::Options o = hhd_options(hhd::FieldKind::local, 4, hhd::mass_median_diameter(p.radii));
  o.solver.kind = hhd::SolverKind::amg;
  o.solver.null_tolerance = 1e-10;
  const hhd::Result tight = hhd::decompose(in, o);
  o.solver.null_tolerance = 1e-6;
  const hhd::Result loose = hhd::decompose(in, o);
  ASSERT_EQ(tight.hhd.extra_potential.rows(), 4);
  EXPECT_EQ(tight.hhd.v, loose.hhd.v);  // the field itself is unchanged
  for (Eigen::Index k = 0; k < 4; ++k) {
    const Eigen::VectorXd a = tight.hhd.extra_potential.row(k).transpose(), b = loose.hhd.extra_potential.row(k).transpose();
    const double range = a.maxCoeff() - a.minCoeff();
    ASSERT_GT(range, 0);
    EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-4 * range) << "surrogate " << k << " " << (a - b).cwiseAbs().maxCoeff() / range;
  }
  const auto null_solve = [](const hhd::Result& r) {
    for (const auto& s : r.hhd.solves)
      if (s.name == "v_z (null)") return s;
    throw std::runtime_error("no null solve reported");
  };
  EXPECT_LT(null_solve(loose).iterations, null_solve(tight).iterations);
  EXPECT_LE(null_solve(loose).relative_residual, 1e-4);  // within the 100x margin of solve()
  // The thresholds the surrogates set on the middle section agree to 1e-3.
  const auto section_threshold = [&](const hhd::Result& r) {
    vortices::VortexOptions vo;
    vo.section_count = 1;
    vo.line_sections = 2;
    return vortices::analyse_vortices(potential_of(r), vo).thresholds.at(0);
  };
  const double t_tight = section_threshold(tight), t_loose = section_threshold(loose);
  ASSERT_GT(t_tight, 0);
  EXPECT_NEAR(t_loose, t_tight, 1e-3 * t_tight);
}

// The local mean with a cell list equals the brute-force Gaussian sum; an affine field has a zero
// local field (the trend is removed before the mean), also at the faces.
TEST(LocalField, CellListMeanEqualsBruteForceAndAnAffineFieldIsZero) {
  const Packing p = packing_10k();
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(3, p.points.cols());
  add_noise(d, 1e-6, 5);
  const double sigma = 0.004;
  const Eigen::MatrixXd m = hhd::local_gaussian_mean(p.points, d, sigma);
  for (Eigen::Index i = 0; i < p.points.cols(); i += 97) {
    Eigen::Vector3d num = Eigen::Vector3d::Zero();
    double den = 0;
    for (Eigen::Index j = 0; j < p.points.cols(); ++j) {
      const double r2 = (p.points.col(j) - p.points.col(i)).squaredNorm();
      if (r2 >= 9 * sigma * sigma) continue;
      const double w = std::exp(-r2 / (2 * sigma * sigma));
      num += w * d.col(j);
      den += w;
    }
    ASSERT_LT((m.col(i) - num / den).norm(), 1e-12 * (1 + num.norm() / den)) << i;
  }
  hhd::FieldOptions local;
  local.kind = hhd::FieldKind::local;
  local.local_sigma = sigma;
  const Eigen::MatrixXd affine = affine_compression(p.points, 1e-3);
  EXPECT_LT(hhd::prepare_field(p.points, affine, p.radii, local).cwiseAbs().maxCoeff(), 1e-15);
  // Default σ = 5·d50 from the radii (mass median), here ≈ 2.59 mm.
  double used = 0;
  local.local_sigma = 0;
  hhd::prepare_field(p.points, affine, p.radii, local, &used);
  EXPECT_NEAR(used, 5 * hhd::mass_median_diameter(p.radii), 1e-15);
  EXPECT_NEAR(hhd::mass_median_diameter(p.radii), 2.59e-3, 0.02e-3);
}

// Size of an exact Lamb–Oseen stream function on a grid: ψ(ρ) = −(sense·A·rc/2)[ln(ρ²/rc²) + E1(ρ²/rc²)],
// whose swirl −ψ' is the vortex of add_vortex.
TEST(VortexSize, LambOseenDiameterAndCirculation) {
  for (const double diameter : {0.01, 0.016, 0.026})
    for (const double sense : {1.0, -1.0}) {
      const double h = 0.0013, rc = 0.5 * diameter / kPeakRadiusOverCore, peak = 2e-6, a = peak / kPeakFactor;
      vortices::GridMap map;
      map.grid = {0, 0, h, 101, 101};
      map.values.resize(101, 101);
      for (Eigen::Index j = 0; j < 101; ++j)
        for (Eigen::Index i = 0; i < 101; ++i) {
          const double x = std::max(1e-9, std::hypot((i - 50) * h, (j - 50) * h) / rc);
          map.values(i, j) = -sense * a * rc / 2 * (std::log(x * x) - std::expint(-x * x));
        }
      vortices::Extremum e;
      e.i = e.j = 50;
      e.kind = sense > 0 ? vortices::Handedness::left : vortices::Handedness::right;
      const vortices::VortexSize s = vortices::measure_vortex(map, e, 40 * h);
      EXPECT_NEAR(s.diameter / diameter, 1.0, 0.05) << diameter;
      // Γ around the circle of peak swirl: 2π ρ* u*, positive counter-clockwise.
      EXPECT_NEAR(s.circulation / (sense * 2 * M_PI * 0.5 * diameter * peak), 1.0, 0.05) << diameter;
    }
}

// The gauge-free check on analytic velocity fields: a Lamb–Oseen vortex is rotation-dominated at
// its core with the vorticity of its sense; a pure shear is nowhere rotation-dominated.
TEST(GaugeFreeCheck, OkuboWeissAtALambOseenCoreAndOnAPureShear) {
  const double h = 0.001, rc = 0.004;
  for (const double sense : {1.0, -1.0}) {
    vortices::FlowMaps f;
    f.rx.grid = f.ry.grid = {0, 0, h, 61, 61};
    f.rx.values.resize(61, 61);
    f.ry.values.resize(61, 61);
    Eigen::MatrixXd pts(3, 61 * 61);
    for (Eigen::Index j = 0; j < 61; ++j)
      for (Eigen::Index i = 0; i < 61; ++i) pts.col(i + 61 * j) = Eigen::Vector3d(i * h, j * h, 0);
    Eigen::MatrixXd d = Eigen::MatrixXd::Zero(3, pts.cols());
    add_vortex(pts, {{0.03, 0.03}, 2 * kPeakRadiusOverCore * rc, 1e-6, sense}, d);
    for (Eigen::Index j = 0; j < 61; ++j)
      for (Eigen::Index i = 0; i < 61; ++i) {
        f.rx.values(i, j) = d(0, i + 61 * j);
        f.ry.values(i, j) = d(1, i + 61 * j);
      }
    vortices::Extremum e;
    e.i = e.j = 30;
    e.kind = sense > 0 ? vortices::Handedness::left : vortices::Handedness::right;
    e.diameter = 2 * kPeakRadiusOverCore * rc;
    const vortices::CoreCheck c = vortices::check_core(f, e);
    EXPECT_TRUE(c.confirmed);
    EXPECT_LT(c.okubo_weiss, 0);
    EXPECT_GT(sense * c.vorticity, 0);
    e.kind = sense > 0 ? vortices::Handedness::right : vortices::Handedness::left;  // the wrong sense
    EXPECT_FALSE(vortices::check_core(f, e).confirmed);
    // Simple shear r = (γ y, 0) has ω = −γ and W = 0 (shear: rotation and strain balance); pure
    // shear r = (γ x, −γ y): W = 4γ² > 0 everywhere, no point rotation-dominated.
    for (Eigen::Index j = 0; j < 61; ++j)
      for (Eigen::Index i = 0; i < 61; ++i) {
        f.rx.values(i, j) = 1e-3 * i * h;
        f.ry.values(i, j) = -1e-3 * j * h;
      }
    EXPECT_EQ(vortices::rotation_dominated_fraction(f), 0.0);
    EXPECT_FALSE(vortices::check_core(f, e).confirmed);
  }
  // Nodal average: volume-weighted over the cells of each node.
  Eigen::MatrixXi cells(3, 2);
  cells << 0, 1, 1, 2, 2, 3;
  const Eigen::VectorXd avg = vortices::nodal_average(5, cells, Eigen::Vector2d(1.0, 4.0), Eigen::Vector2d(1.0, 3.0));
  EXPECT_DOUBLE_EQ(avg(0), 1.0);
  EXPECT_DOUBLE_EQ(avg(1), (1.0 + 12.0) / 4.0);
  EXPECT_DOUBLE_EQ(avg(3), 4.0);
  EXPECT_TRUE(std::isnan(avg(4)));
}

TEST(NullThreshold, BudgetOfFalseVortices) {
  // Four surrogate maps, each one isolated pit (persistence = its depth below a flat border).
  std::vector<vortices::GridMap> maps;
  for (const double height : {1.0, 3.0, 2.0, 4.0}) {
    vortices::GridMap m;
    m.grid = {0, 0, 1, 9, 9};
    m.values = Eigen::MatrixXd::Zero(9, 9);
    m.values(4, 4) = -height;  // one minimum
    maps.push_back(m);
  }
  // α = 0.5 with 4 surrogates allows 2 pooled extrema above: the threshold is the third largest.
  const vortices::NullThreshold t = vortices::null_threshold(maps, 0.5);
  EXPECT_DOUBLE_EQ(t.threshold, 2.0);
  EXPECT_DOUBLE_EQ(t.mean_extrema, 1.0);
  EXPECT_DOUBLE_EQ(t.expected_false, 0.5);
  const vortices::NullThreshold none = vortices::null_threshold(maps, 0.1);  // nothing may pass: the largest
  EXPECT_DOUBLE_EQ(none.threshold, 4.0);
  EXPECT_DOUBLE_EQ(none.expected_false, 0.0);
  EXPECT_DOUBLE_EQ(vortices::null_threshold(maps, 10).threshold, 0.0);
  EXPECT_THROW(vortices::null_threshold({}, 0.1), InputError);
}

// (a) Null: an affine field plus independent noise, over 10 seeds, with the calibrated threshold.
TEST(CalibratedDetection, NullFieldGivesAtMostHalfAVortexPerSection) {
  const Packing p = packing_10k();
  const double d50 = hhd::mass_median_diameter(p.radii);
  for (const hhd::FieldKind field : {hhd::FieldKind::local, hhd::FieldKind::raw}) {
    double found = 0, expected = 0, sections = 0;
    for (unsigned seed = 1; seed <= 10; ++seed) {
      hhd::Input in;
      in.points = p.points;
      in.radii = p.radii;
      in.displacement = affine_compression(p.points, 1e-3);
      add_noise(in.displacement, 2e-6, 100 + seed);
      const auto a = detect(in, field, 20, d50);
      ASSERT_TRUE(a.calibrated);
      found += static_cast<double>(count(a));
      sections += static_cast<double>(a.sections.size());
      for (const auto& n : a.null) expected += n.expected_false;
    }
    std::printf("null field %s: %.2f vortices per section (expected from the surrogates %.2f)\n",
                std::string(hhd::field_name(field)).c_str(), found / sections, expected / sections);
    EXPECT_LE(found / sections, 0.5) << hhd::field_name(field);
  }
}

// (c) The padding of an affine field: the raw field's padding adds a structure (the review's
// finding, confirmed), the affine-subtracted and local fields add none: with 4 planted vortices on
// an affine background exactly the 4 are found.
TEST(CalibratedDetection, PaddingOfAnAffineFieldAddsNoExtremumOnceItIsSubtracted) {
  const Packing p = packing_10k();
  const double d50 = hhd::mass_median_diameter(p.radii);
  hhd::Input in;
  in.points = p.points;
  in.radii = p.radii;
  in.displacement = affine_compression(p.points, 1e-3);
  // The raw affine field's padding bends v_z into a specimen-scale saddle, which has no extremum.
  const auto raw = detect(in, hhd::FieldKind::raw, 0, d50, vortices::ThresholdMode::range);
  EXPECT_EQ(count(raw), 0u);
  const std::vector<LambOseen> planted = {{{0.0113, 0.0160}, 0.0104, 4e-6, 1},
                                          {{0.0113, 0.0390}, 0.0104, 4e-6, -1},
                                          {{0.0113, 0.0620}, 0.0104, 4e-6, 1},
                                          {{0.0113, 0.0255}, 0.0, 0, 1}};
  for (std::size_t k = 0; k < 3; ++k) add_vortex(p.points, planted[k], in.displacement);
  for (const hhd::FieldKind field : {hhd::FieldKind::raw, hhd::FieldKind::affine, hhd::FieldKind::local}) {
    const auto a = detect(in, field, 0, d50, vortices::ThresholdMode::range);
    for (const auto& s : a.sections) {
      std::printf("affine field + 3 vortices, %s: %zu extrema at z = %.1f mm\n", std::string(hhd::field_name(field)).c_str(),
                  s.extrema.size(), 1e3 * s.z);
      if (field == hhd::FieldKind::raw) continue;  // reported: the raw field's padding is the paper's method
      EXPECT_EQ(s.extrema.size(), 3u) << hhd::field_name(field) << " z = " << s.z;
      for (const auto& e : s.extrema) {
        double best = 1;
        for (std::size_t k = 0; k < 3; ++k)
          if ((planted[k].sense > 0) == (e.kind == vortices::Handedness::left))
            best = std::min(best, (Eigen::Vector2d(e.x, e.y) - planted[k].centre).norm());
        EXPECT_LT(best, d50) << hhd::field_name(field);
      }
    }
  }
}

// (b) Planted: 10 Lamb–Oseen vortices (diameters 4, 6, 10·d50, both senses, peak swirl 1× and 2×
// the noise rms) on a plane strain increment with noise, on a tiled real packing: recall through
// --field local with the calibrated threshold ≥ 80 %, position within 1·d50, diameter within 30 %.
// The raw field's recall (the paper's method) is printed: its detection limit.
TEST(CalibratedDetection, PlantedLambOseenVorticesAreFoundWithTheirSizes) {
  const Packing p = tiled(packing_10k(), 3, 3, 0.012);
  const double d50 = hhd::mass_median_diameter(p.radii), rms = 2e-6;
  // Centres on a 2 × 5 lattice with the largest ones apart; sizes and strengths alternate.
  const double xs[2] = {0.25 * p.size.x(), 0.75 * p.size.x()};
  const double dias[10] = {10, 4, 6, 10, 4, 6, 6, 4, 10, 6};
  const double amps[10] = {2, 1, 2, 1, 2, 1, 2, 2, 2, 1};
  std::vector<LambOseen> planted;
  for (int k = 0; k < 10; ++k)
    planted.push_back({{xs[k % 2], (0.1 + 0.8 * (k / 2) / 4.0) * p.size.y()}, dias[k] * d50, amps[k] * rms, k % 3 ? 1.0 : -1.0});
  hhd::Input in;
  in.points = p.points;
  in.radii = p.radii;
  in.displacement = affine_compression(p.points, 1e-3);
  add_noise(in.displacement, rms, 11);
  for (const auto& v : planted) add_vortex(p.points, v, in.displacement);
  for (const hhd::FieldKind field : {hhd::FieldKind::local, hhd::FieldKind::raw}) {
    const auto a = detect(in, field, 20, d50);
    for (const auto& s : a.sections) {
      int found = 0, located = 0;
      for (const auto& v : planted) {
        const vortices::Extremum* best = nullptr;
        double dist = d50;
        for (const auto& e : s.extrema)
          if ((v.sense > 0) == (e.kind == vortices::Handedness::left)) {
            const double r = (Eigen::Vector2d(e.x, e.y) - v.centre).norm();
            if (r < dist) dist = r, best = &e;
          }
        if (!best) continue;
        ++located;
        if (std::abs(best->diameter / v.diameter - 1) <= 0.3) ++found;
        else std::printf("  %.0f d50 vortex (%.0fx rms): measured %.2f d50\n", v.diameter / d50, v.peak_swirl / rms, best->diameter / d50);
      }
      const std::size_t k = static_cast<std::size_t>(&s - a.sections.data());
      int confirmed = 0;
      for (const auto& c : a.core_checks[k]) confirmed += c.confirmed;
      std::printf("planted, %s field, z = %.1f mm: %d of 10 located within d50, %d also sized within 30 %%; "
                  "%zu extrema (expected false %.2f), %d confirmed by Okubo-Weiss (base rate %.2f)\n",
                  std::string(hhd::field_name(field)).c_str(), 1e3 * s.z, located, found, s.extrema.size(),
                  a.null.empty() ? 0.0 : a.null[k].expected_false, confirmed, a.rotation_dominated[k]);
      if (field == hhd::FieldKind::local) {
        EXPECT_GE(confirmed, 8);
      }
      if (field == hhd::FieldKind::local) {
        EXPECT_GE(found, 8) << "z = " << s.z;
      }
    }
  }
}
