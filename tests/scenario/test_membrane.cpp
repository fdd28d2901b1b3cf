// The membrane's loads on packings whose exposed surface is known: a flat face of a simple cubic
// lattice (every surface grain carries σc over its own square, nothing acts inside), an inclined
// face (the loads follow the surface normal: the tangential resultant is σc·A·tanθ), and a grain
// pushed far out of the face (reported as having left the specimen).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <random>

#include "dem/engine.hpp"
#include "scenario/membrane.hpp"
#include "specimen/packing.hpp"

using namespace gh;
using namespace gh::scenario;
namespace fs = std::filesystem;

namespace {

constexpr double kSigma = 200e3, kR = 1e-3;

// n × n × n simple cubic lattice of spheres of radius kR touching their neighbours; layer j
// (along y) of the outermost x+ column shifted outwards by `tilt`·y (for the inclined face).
dem::Engine lattice(int n, double tilt = 0.0, int threads = 1) {
  Vec3Array c(3, n * n * n);
  Eigen::VectorXd r = Eigen::VectorXd::Constant(n * n * n, kR);
  int k = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int l = 0; l < n; ++l) {
        const double y = (2 * j + 1) * kR;
        c.col(k++) = Vec3((2 * i + 1) * kR + tilt * y, y, (2 * l + 1) * kR);
      }
  return dem::Engine(dem::make_spheres(c, r, 2650.0), dem::Material{}, {}, {.dt = 1e-7, .threads = threads});
}

Box lattice_box(int n) { return Box{Vec3::Zero(), Vec3::Constant(2 * n * kR)}; }

MembraneParams params() {
  MembraneParams p;
  p.confining_stress = kSigma;
  p.grid_spacing = kR / 8;
  p.smoothing = 2 * kR;
  return p;
}

}  // namespace

TEST(Membrane, FlatFaceLoadsEachSurfaceGrainWithSigmaTimesItsSquare) {
  const int n = 6;
  dem::Engine e = lattice(n);
  Membrane m({0}, params());
  const Box box = lattice_box(n);
  m.update(e, box);
  const auto& s = e.spheres();
  const double area = box.size()[1] * box.size()[2];
  double fx_high = 0, fx_low = 0, fy = 0, fz = 0;
  for (Eigen::Index i = 0; i < s.position.cols(); ++i) {
    const Vec3 f = s.external_force.col(i);
    const double x = s.position(0, i);
    if (x > (2 * n - 2) * kR) {
      fx_high += f[0];
      // Its own square (2R)², the grid's corner gaps shared with the neighbours.
      EXPECT_NEAR(-f[0] / (kSigma * 4 * kR * kR), 1.0, 0.05) << "sphere " << i;
    } else if (x < 2 * kR) {
      fx_low += f[0];
      EXPECT_NEAR(f[0] / (kSigma * 4 * kR * kR), 1.0, 0.05) << "sphere " << i;
    } else {
      EXPECT_EQ(f.norm(), 0.0) << "interior sphere " << i << " loaded";
    }
    fy += f[1], fz += f[2];
  }
  // The normal resultants are σc × the projected area exactly; the bumps' tangential loads cancel.
  EXPECT_NEAR(-fx_high / (kSigma * area), 1.0, 1e-12);
  EXPECT_NEAR(fx_low / (kSigma * area), 1.0, 1e-12);
  EXPECT_LT(std::abs(fy), 1e-3 * kSigma * area);
  EXPECT_LT(std::abs(fz), 1e-3 * kSigma * area);
  EXPECT_NEAR(m.stress(e, 0, box), kSigma, 1e-9 * kSigma);
  // The faces' mean positions lie between the outer grains' centres and their crowns.
  Box ext = box;
  m.extents(e, ext);
  EXPECT_GT(ext.hi[0], box.hi[0] - kR);
  EXPECT_LE(ext.hi[0], box.hi[0]);
  EXPECT_LT(ext.lo[0], box.lo[0] + kR);
  EXPECT_GE(ext.lo[0], box.lo[0]);
  EXPECT_TRUE(m.containment_problem(e).empty());
}

TEST(Membrane, InclinedFaceIsPushedAlongItsNormal) {
  const int n = 8;
  const double tilt = 0.2;  // x of the surface grows by 0.2 per unit height
  dem::Engine e = lattice(n, tilt);
  Membrane m({0}, params());
  const Box box = lattice_box(n);
  m.update(e, box);
  const auto& s = e.spheres();
  Vec3 high = Vec3::Zero();
  const double area = box.size()[1] * box.size()[2];
  for (const auto& f : m.faces()) {
    if (f.side < 0) continue;
    for (std::size_t c = 0; c < f.owner.size(); ++c) ASSERT_GE(f.owner[c], 0);
  }
  // Sum over the grains of the high face (the lattice is sheared, so pick them by the owner map).
  std::vector<char> on_high(s.size(), 0);
  for (const auto& f : m.faces())
    if (f.side > 0)
      for (int o : f.owner) on_high[static_cast<std::size_t>(o)] = 1;
  for (Eigen::Index i = 0; i < s.position.cols(); ++i)
    if (on_high[static_cast<std::size_t>(i)]) high += s.external_force.col(i);
  // Pressure on a surface x = S(y): inward normal force σc·A, upward tangential σc·l·(S(top) −
  // S(bottom)). The staircase of n layers rises tilt·2R per layer over n − 1 steps, its first and
  // last layers flat: σc·l·tilt·2R·(n − 1).
  EXPECT_NEAR(-high[0] / (kSigma * area), 1.0, 1e-12);
  const double rise = tilt * 2 * kR * (n - 1);
  EXPECT_NEAR(high[1] / (kSigma * box.size()[2] * rise), 1.0, 0.02);
  EXPECT_LT(std::abs(high[2]), 1e-3 * kSigma * area);
}

// Holes in the x+ face of an n³ lattice (touching spheres of radius R = r_max, crowns at x = 2nR):
// a dent one grain deep and three wide (the surface grains of cells (y, z) = (1..3, 1..3) removed),
// and a well three grains deep and one wide at cell (5, 5). The dent is wider than a grain: from
// each of its cells the grains around reach above its floor in some quadrants only, and the
// membrane follows it down onto the nine grains beneath. The well is narrow: from each of its
// cells the rim's grains, within a largest diameter in every quadrant, stand 6R above its bottom
// grain (more than a largest diameter: a pore the membrane spans). Returns the lattice, the
// indices of the nine grains beneath the dent and of the well's bottom grain.
struct HoledLattice {
  dem::Engine engine;
  std::vector<Eigen::Index> beneath_dent;
  Eigen::Index well_bottom = -1;
};
HoledLattice holed_lattice(int n) {
  std::vector<Vec3> centres;
  std::vector<Eigen::Index> beneath;
  Eigen::Index bottom = -1;
  const auto in_dent = [](int j, int l) { return j >= 1 && j <= 3 && l >= 1 && l <= 3; };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int l = 0; l < n; ++l) {
        if (in_dent(j, l) && i == n - 1) continue;
        if (j == 5 && l == 5 && i >= n - 3) continue;
        if (in_dent(j, l) && i == n - 2) beneath.push_back(static_cast<Eigen::Index>(centres.size()));
        if (j == 5 && l == 5 && i == n - 4) bottom = static_cast<Eigen::Index>(centres.size());
        centres.emplace_back((2 * i + 1) * kR, (2 * j + 1) * kR, (2 * l + 1) * kR);
      }
  Vec3Array c(3, static_cast<Eigen::Index>(centres.size()));
  for (std::size_t k = 0; k < centres.size(); ++k) c.col(static_cast<Eigen::Index>(k)) = centres[k];
  const Eigen::VectorXd r = Eigen::VectorXd::Constant(c.cols(), kR);
  // make_spheres keeps the order: the indices above are the engine's.
  return {dem::Engine(dem::make_spheres(c, r, 2650.0), dem::Material{}, {}, {.dt = 1e-7, .threads = 1}), beneath, bottom};
}

TEST(Membrane, SpansANarrowPoreDeeperThanAGrainAndFollowsAWiderDent) {
  const int n = 8;
  {  // By default (pores loaded) the well's bottom grain carries the cells its rays reach.
    HoledLattice h = holed_lattice(n);
    Membrane m({0}, params());
    m.update(h.engine, lattice_box(n));
    EXPECT_LT(h.engine.spheres().external_force(0, h.well_bottom), 0.0);
  }
  HoledLattice h = holed_lattice(n);
  dem::Engine& e = h.engine;
  MembraneParams spanned = params();
  spanned.span_pores = true;
  Membrane m({0}, spanned);
  const Box box = lattice_box(n);
  m.update(e, box);
  const auto& s = e.spheres();
  ASSERT_EQ(h.beneath_dent.size(), 9u);
  ASSERT_DOUBLE_EQ(s.position(0, h.well_bottom), (2 * n - 7) * kR);
  const double square = kSigma * 4 * kR * kR;
  // The well's bottom grain carries nothing: the membrane spans the well from the grains around it.
  EXPECT_EQ(s.external_force.col(h.well_bottom).norm(), 0.0);
  // Each grain beneath the dent carries its own square, as a surface grain does.
  for (const Eigen::Index i : h.beneath_dent) {
    ASSERT_DOUBLE_EQ(s.position(0, i), (2 * n - 3) * kR);
    EXPECT_NEAR(-s.external_force(0, i) / square, 1.0, 0.05) << "sphere " << i;
  }
  // Every load stays on the surface grains and those nine; the face's resultant is σc·A exactly.
  double fx_high = 0;
  for (Eigen::Index i = 0; i < s.position.cols(); ++i) {
    const double x = s.position(0, i), fx = s.external_force(0, i);
    if (x < 2 * kR) continue;  // the x− face
    if (x < (2 * n - 3) * kR) {
      EXPECT_EQ(fx, 0.0) << "sphere " << i << " inside the lattice loaded";
    }
    fx_high += fx;
  }
  EXPECT_NEAR(-fx_high / (kSigma * box.size()[1] * box.size()[2]), 1.0, 1e-12);
  // The raster's threshold follows the rims: the dent's floor less 3R (its rims are the floor's
  // crowns), so the well's bottom grain lies below it and is not even rasterized; it does not sink
  // from one update to the next, and the next updates (which skip the spheres below it) give the
  // first's loads bit for bit.
  const Membrane::Face& high = m.faces()[1];
  ASSERT_EQ(high.side, +1);
  const double threshold = high.threshold;
  EXPECT_NEAR(threshold, (2 * n - 2) * kR - 3 * kR, 0.01 * kR);
  EXPECT_GT(threshold, (2 * n - 6) * kR);
  const Vec3Array first = s.external_force;
  for (int k = 0; k < 3; ++k) {
    m.update(e, box);
    EXPECT_EQ(high.threshold, threshold) << "update " << k + 2;
    EXPECT_TRUE(s.external_force.cwiseEqual(first).all()) << "update " << k + 2;
  }
}

// Triaxial: a grain at a vertical edge, pushed out diagonally beyond both faces' planes (x+ and z+),
// lies outside the box between the faces' mean positions. Each face's grid reaches one largest
// diameter beyond the box along the other lateral axis, so both faces still hit it first and press
// it inwards with σc over its cross-section; margin cells no grain reaches stay unloaded, so each
// face's normal resultant is σc × the area it loads, and its mean position is that of the box part.
TEST(Membrane, GrainAtAnEdgeBeyondBothFacesIsPressedByBoth) {
  const int n = 6;
  dem::Engine e = lattice(n);
  Membrane flat({0, 2}, params());
  const Box box = lattice_box(n);
  flat.update(e, box);
  auto& s = e.spheres_mutable();
  Eigen::Index corner = -1;
  for (Eigen::Index i = 0; i < s.position.cols(); ++i)
    if (s.position(0, i) > (2 * n - 2) * kR && s.position(2, i) > (2 * n - 2) * kR && std::abs(s.position(1, i) - (2 * (n / 2) + 1) * kR) < 0.5 * kR)
      corner = i;
  ASSERT_GE(corner, 0);
  s.position(0, corner) += 2 * kR;  // wholly beyond both planes x = 2nR and z = 2nR
  s.position(2, corner) += 2 * kR;
  Membrane m({0, 2}, params());
  m.update(e, box);
  const Vec3 f = e.spheres().external_force.col(corner);
  // Inwards along x and z by at least σc × its cross-section (more: the faces' surfaces slope up to
  // it, and the pressure on a slope has a tangential part).
  const double disk = kSigma * M_PI * kR * kR;
  EXPECT_LT(f[0], -0.95 * disk);
  EXPECT_LT(f[2], -0.95 * disk);
  for (std::size_t k = 0; k < m.faces().size(); ++k) {
    const auto& face = m.faces()[k];
    EXPECT_NEAR(face.grid.hi[face.t2], box.hi[face.t2] + 2 * kR, 1e-12);
    EXPECT_NEAR(face.normal_force / (kSigma * face.area), 1.0, 1e-12);
    // The box part, (2nR)², and on x+ and z+ the corner grain's cross-section πR² in the margin
    // (to the grid's resolution): no other margin cell is loaded.
    const double expected = 4 * n * n * kR * kR + (face.side > 0 ? M_PI * kR * kR : 0.0);
    EXPECT_NEAR(face.area / expected, 1.0, 0.002) << k;
  }
  EXPECT_NEAR(m.stress(e, 0, box), kSigma, 1e-9 * kSigma);
  EXPECT_NEAR(m.stress(e, 2, box), kSigma, 1e-9 * kSigma);
  // The mean positions count the box part only: the low faces, which the corner grain does not
  // reach, stay where they were without it.
  Box ext = box, ext_flat = box;
  m.extents(e, ext);
  flat.extents(e, ext_flat);
  EXPECT_NEAR(ext.lo[0], ext_flat.lo[0], 1e-12);
  EXPECT_NEAR(ext.lo[2], ext_flat.lo[2], 1e-12);
}

// Closed by the plates (and in plane strain the z walls), a uniform pressure exerts no net force
// along y; in triaxial also none in x or z and no moment about y — nothing else would stop the
// specimen spinning about y. On a jittered lattice (no symmetry left) the loads meet that to
// rounding, and the faces still carry σc on their areas.
TEST(Membrane, LoadsHaveNoResultantAlongTheLoadingAxisAndTriaxialNoneLaterallyNorAMomentAboutIt) {
  for (const std::vector<int>& axes : {std::vector<int>{0}, std::vector<int>{0, 2}}) {
    const int n = 7;
    dem::Engine e = lattice(n);
    auto& s = e.spheres_mutable();
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> jitter(-0.3 * kR, 0.3 * kR);
    for (Eigen::Index i = 0; i < s.position.cols(); ++i)
      for (int a = 0; a < 3; ++a) s.position(a, i) += jitter(rng);
    Membrane m(axes, params());
    const Box box = lattice_box(n);
    m.update(e, box);
    Vec3 sum = Vec3::Zero();
    double my = 0, scale = 0;
    for (Eigen::Index i = 0; i < s.position.cols(); ++i) {
      const Vec3 f = e.spheres().external_force.col(i), p = s.position.col(i);
      sum += f, my += p[2] * f[0] - p[0] * f[2];
      scale += f.norm();
    }
    EXPECT_LT(std::abs(sum[1]), 1e-12 * scale) << axes.size() << " faces pairs";
    if (axes.size() == 2) {
      EXPECT_LT(std::abs(sum[0]), 1e-12 * scale);
      EXPECT_LT(std::abs(sum[2]), 1e-12 * scale);
      EXPECT_LT(std::abs(my), 1e-12 * scale * box.size()[0]);
    }
    for (const auto& face : m.faces()) EXPECT_NEAR(face.normal_force / (kSigma * face.area), 1.0, 1e-12);
  }
}

// The faces are surveyed on the engine's threads, one face per thread: the loads must not depend on
// the thread count (triaxial: four faces).
// Each face's raster runs in bands of rows, one band per thread, and the faces' rest face by face:
// the loads must not depend on how the rows are cut, ties between equal hits included.
TEST(Membrane, LoadsAreTheSameForAnyThreadCount) {
  for (const bool guided : {false, true}) {
    for (const bool pores : {false, true}) {
      std::vector<Vec3Array> loads;
      for (int threads : {1, 2, 3, 8}) {
        dem::Engine e = lattice(7, 0.0, threads);
        auto& s = e.spheres_mutable();
        std::mt19937 rng(5);
        std::uniform_real_distribution<double> jitter(-0.3 * kR, 0.3 * kR);
        for (Eigen::Index i = 0; i < s.position.cols(); ++i)
          for (int a = 0; a < 3; ++a) s.position(a, i) += jitter(rng);
        MembraneParams p = params();
        p.guide_loose_grains = guided;
        p.loose_grain_speed = 0.01;
        p.span_pores = pores;
        Membrane m({0, 2}, p);
        m.update(e, lattice_box(7));
        m.update(e, lattice_box(7));  // the second with the first's threshold
        loads.push_back(e.spheres().external_force);
      }
      ASSERT_GT(loads[0].cwiseAbs().maxCoeff(), 0.0);
      for (std::size_t k = 1; k < loads.size(); ++k)
        EXPECT_TRUE(loads[k] == loads[0]) << (guided ? "guided, " : "pushed, ") << (pores ? "pores spanned, " : "") << "case " << k;
    }
  }
}

// After the first update each face casts the last update's hits first and skips the grains that
// then cannot be hits (a tile's lowest kept hit above their top): the same raster as casting
// every grain, over updates between which the grains of a dense packing (tests/data/packing_10k.csv,
// its x and z faces) move by up to a third of a mean radius (new hits appear, old ones sink), for
// one and three bands of rows, pushed and guided (second hits). Shown to fail when the skipping
// is 0.1 mm too eager.
TEST(Membrane, SkippingHiddenGrainsGivesTheRasterOfEveryGrain) {
  const specimen::Packing packing = specimen::read_packing(fs::path(GH_SOURCE_DIR) / "tests" / "data" / "packing_10k.csv");
  ASSERT_TRUE(packing.box.has_value());
  const double r_mean = packing.radii.mean();
  for (const bool guided : {false, true})
    for (const int threads : {1, 3}) {
      std::vector<std::unique_ptr<dem::Engine>> engines;
      std::vector<std::unique_ptr<Membrane>> membranes;
      for (const bool skip : {true, false}) {
        engines.push_back(std::make_unique<dem::Engine>(dem::make_spheres(packing.centres, packing.radii, 2650.0), dem::Material{},
                                                        std::vector<dem::Wall>{}, dem::EngineParams{.dt = 1e-7, .threads = threads}));
        MembraneParams p = params();
        p.grid_spacing = 0.25 * packing.radii.minCoeff();
        p.smoothing = 2 * r_mean;
        p.guide_loose_grains = guided;
        p.loose_grain_speed = 0.01;
        p.skip_hidden = skip;
        membranes.push_back(std::make_unique<Membrane>(std::vector<int>{0, 2}, p));
      }
      std::mt19937 rng(11);
      std::uniform_real_distribution<double> jitter(-r_mean / 3, r_mean / 3);
      std::size_t changed = 0;  // cells whose first hit is another grain than at the update before
      std::vector<std::vector<int>> before(4);  // per face: x−, x+, z−, z+
      for (int update = 0; update < 4; ++update) {
        if (update > 0) {
          Vec3Array moved = engines[0]->spheres().position;
          for (Eigen::Index i = 0; i < moved.cols(); ++i)
            for (int a = 0; a < 3; ++a) moved(a, i) += jitter(rng);
          for (auto& e : engines) e->spheres_mutable().position = moved;
        }
        for (std::size_t k = 0; k < 2; ++k) membranes[k]->update(*engines[k], *packing.box);
        ASSERT_EQ(membranes[0]->faces().size(), before.size());
        for (std::size_t f = 0; f < before.size(); ++f) {
          const Membrane::Face &a = membranes[0]->faces()[f], &b = membranes[1]->faces()[f];
          EXPECT_TRUE(a.owner == b.owner && a.height == b.height) << "update " << update << ", face " << f;
          EXPECT_TRUE(a.second_owner == b.second_owner && a.second_height == b.second_height) << "update " << update << ", face " << f;
          if (update > 0)
            for (std::size_t c = 0; c < a.owner.size() && c < before[f].size(); ++c) changed += a.owner[c] != before[f][c];
          before[f] = a.owner;
        }
        EXPECT_TRUE(engines[0]->spheres().external_force == engines[1]->spheres().external_force) << "update " << update;
      }
      EXPECT_GT(changed, 10000u);  // the new hits the skipping must not miss
    }
}

// A cell whose ray meets two grains at exactly the same height goes to the lower index, also when
// the other was a hit of the last update (cast first) and the lower one was hidden behind it.
TEST(Membrane, ATieGoesToTheLowerIndexWhateverWasHitBefore) {
  // Grain 0 hidden behind grain 1 on the x+ face (and behind grain 2 on the x− face); then 0 and
  // 1 side by side, mirror images about a cell centre, which sees both at one height.
  Vec3Array c(3, 3);
  c.col(0) = Vec3(3 * kR, 4 * kR, 4 * kR);
  c.col(1) = Vec3(6 * kR, 4 * kR, 4 * kR);
  c.col(2) = Vec3(1 * kR, 4 * kR, 4 * kR);
  const Box box{Vec3::Zero(), Vec3::Constant(8 * kR)};
  std::vector<std::unique_ptr<dem::Engine>> engines;
  std::vector<std::unique_ptr<Membrane>> membranes;
  for (const bool skip : {true, false}) {
    engines.push_back(std::make_unique<dem::Engine>(dem::make_spheres(c, Eigen::VectorXd::Constant(3, kR), 2650.0), dem::Material{},
                                                    std::vector<dem::Wall>{}, dem::EngineParams{.dt = 1e-7}));
    MembraneParams p = params();
    p.skip_hidden = skip;
    membranes.push_back(std::make_unique<Membrane>(std::vector<int>{0}, p));
    membranes.back()->update(*engines.back(), box);
  }
  const Membrane::Face& f = membranes[0]->faces()[1];  // x+
  ASSERT_EQ(f.side, 1);
  const double c1 = f.grid.size()[f.t1] / f.n1, c2 = f.grid.size()[f.t2] / f.n2;
  const int j = f.n1 / 2, k = f.n2 / 2;
  const double y = f.grid.lo[f.t1] + (j + 0.5) * c1, z = f.grid.lo[f.t2] + (k + 0.5) * c2, d = 0x1p-12;  // 0.24 mm
  ASSERT_EQ(y - (y - d), (y + d) - y);  // the two offsets exactly equal: the same height
  for (auto& e : engines) {
    auto& s = e->spheres_mutable();
    s.position.col(0) = Vec3(6 * kR, y - d, z);
    s.position.col(1) = Vec3(6 * kR, y + d, z);
  }
  for (std::size_t n = 0; n < 2; ++n) membranes[n]->update(*engines[n], box);
  const Membrane::Face &a = membranes[0]->faces()[1], &b = membranes[1]->faces()[1];
  const std::size_t cell = static_cast<std::size_t>(j) * static_cast<std::size_t>(f.n2) + static_cast<std::size_t>(k);
  EXPECT_EQ(b.owner[cell], 0);
  EXPECT_EQ(a.owner[cell], 0);
  EXPECT_TRUE(a.owner == b.owner && a.height == b.height);
}

TEST(Membrane, GrainPushedOutOfTheFaceIsReportedAsEscaped) {
  const int n = 5;
  dem::Engine e = lattice(n);
  // The middle grain of the x+ face, 5 radii out.
  auto& s = e.spheres_mutable();
  Eigen::Index mid = -1;
  for (Eigen::Index i = 0; i < s.position.cols(); ++i)
    if (s.position(0, i) > (2 * n - 2) * kR && std::abs(s.position(1, i) - n * kR) < 0.5 * kR &&
        std::abs(s.position(2, i) - n * kR) < 0.5 * kR)
      mid = i;
  ASSERT_GE(mid, 0);
  s.position(0, mid) += 5 * kR;
  Membrane m({0}, params());
  m.update(e, lattice_box(n));
  // It is the face there and gets pushed back with σc over at least its own cross-section.
  EXPECT_LT(e.spheres().external_force(0, mid), -kSigma * M_PI * kR * kR);
  const std::string why = m.containment_problem(e);
  EXPECT_NE(why.find("left the specimen through the membrane"), std::string::npos) << why;
}

TEST(Membrane, RefusesImpossibleParameters) {
  MembraneParams p = params();
  p.grid_spacing = 0;
  EXPECT_THROW(Membrane({0}, p), std::invalid_argument);
  EXPECT_THROW(Membrane({1}, params()), std::invalid_argument);
}

// A loose surface grain (no contacts) outside the flat face of an overlapping lattice: pushed, it
// carries its cells' full load (at least σc × its cross-section); guided, it gets exactly the load
// that brings its inward speed to the guide speed over one update interval (checked by running
// that interval without damping), the grain beneath it carries the rest, the lattice's face grains,
// held by their contacts, keep their full loads, and the face's resultant stays σc × its area; a
// loose grain already moving in faster gets no load at all.
namespace {

struct LooseCase {
  dem::Engine engine;
  Box box;
  Eigen::Index loose = 0;
};

LooseCase lattice_with_loose_grain(int n) {
  const int m = n * n * n;
  Vec3Array c(3, m + 1);
  Eigen::VectorXd r = Eigen::VectorXd::Constant(m + 1, kR);
  // Overlapping neighbours (δ = 0.004·R): after the first step the face grains are pushed out by
  // E·R·δ = 1.2 N, more than the membrane's σc·(2R)² = 0.8 N, so their contacts hold them.
  r.head(m).array() *= 1.002;
  int k = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int l = 0; l < n; ++l) c.col(k++) = Vec3((2 * i + 1) * kR, (2 * j + 1) * kR, (2 * l + 1) * kR);
  // Out of the x+ face by 0.3 R, over the centre of a face grain (not over a corner: the simple
  // cubic lattice's straight channels there would let the low face's rays reach it), touching
  // nothing.
  c.col(m) = Vec3((2 * n + 1.3) * kR, (n - 1) * kR, (n - 1) * kR);
  dem::Engine e(dem::make_spheres(c, r, 2650.0), dem::Material{}, {}, {.dt = 1e-7, .damping = 0.0, .threads = 1});
  e.step();  // the contact flags
  return {std::move(e), lattice_box(n), m};
}

// Σ over the spheres of the loads' x components on the high face's side (x > the box's middle).
double high_face_load_x(const dem::Spheres& s, const Box& box) {
  double fx = 0;
  for (Eigen::Index i = 0; i < s.position.cols(); ++i)
    if (s.position(0, i) > 0.5 * box.hi[0]) fx += s.external_force(0, i);
  return fx;
}

}  // namespace

TEST(Membrane, LooseGrainPushedCarriesItsCellsFullLoad) {
  LooseCase lc = lattice_with_loose_grain(6);
  ASSERT_EQ(lc.engine.contacts_per_sphere()[static_cast<std::size_t>(lc.loose)], 0);
  Membrane m({0}, params());
  m.update(lc.engine, lc.box);
  const auto& s = lc.engine.spheres();
  const double area = lc.box.size()[1] * lc.box.size()[2];
  // At least its cross-section; the gaps the membrane spans next to it (the lattice's channels at
  // the square's corners) add to it, up to the square σc·(2R)² of the grain beneath.
  EXPECT_GT(-s.external_force(0, lc.loose) / (kSigma * M_PI * kR * kR), 0.95);
  EXPECT_LT(-s.external_force(0, lc.loose) / (kSigma * 4 * kR * kR), 1.0 + 1e-12);
  EXPECT_NEAR(-high_face_load_x(s, lc.box) / (kSigma * area), 1.0, 1e-12);
}

TEST(Membrane, LooseGrainGuidedGetsTheLoadThatBringsItToTheGuideSpeed) {
  LooseCase lc = lattice_with_loose_grain(6);
  MembraneParams p = params();
  p.guide_loose_grains = true;
  p.loose_grain_speed = 0.01;  // m/s; the full load would bring it to ≈ 0.06 m/s in one interval
  Membrane m({0}, p);
  m.update(lc.engine, lc.box);
  const auto& s = lc.engine.spheres();
  const double area = lc.box.size()[1] * lc.box.size()[2];
  const double dt = lc.engine.params().dt, mass = s.mass[lc.loose];
  const double expected = mass * p.loose_grain_speed / (p.update_interval * dt);  // it is at rest
  ASSERT_LT(expected, 0.9 * kSigma * M_PI * kR * kR);                              // a partial share
  EXPECT_NEAR(-s.external_force(0, lc.loose) / expected, 1.0, 1e-9);
  EXPECT_NEAR(-high_face_load_x(s, lc.box) / (kSigma * area), 1.0, 1e-12);
  // The rest sits on the face grain beneath it: the two carry that grain's square σc·(2R)²
  // (its footprint lies inside the square; the square is a whole number of cells).
  double beneath = 0;
  for (Eigen::Index i = 0; i < lc.loose; ++i)
    if (s.position(0, i) > (2 * 6 - 2) * kR && std::abs(s.position(1, i) - 5 * kR) < kR && std::abs(s.position(2, i) - 5 * kR) < kR)
      beneath -= s.external_force(0, i);
  EXPECT_GT(beneath, 0.0);
  EXPECT_NEAR((beneath - s.external_force(0, lc.loose)) / (kSigma * 4 * kR * kR), 1.0, 1e-12);
  // The low face's grains are held: each its square, as pushed.
  for (Eigen::Index i = 0; i < lc.loose; ++i)
    if (s.position(0, i) < 2 * kR) {
      EXPECT_NEAR(s.external_force(0, i) / (kSigma * 4 * kR * kR), 1.0, 0.05) << "sphere " << i;
    }
  // One update interval later, without damping, it moves in at the guide speed.
  for (int k = 0; k < p.update_interval; ++k) lc.engine.step();
  EXPECT_NEAR(-s.velocity(0, lc.loose) / p.loose_grain_speed, 1.0, 1e-9);
}

TEST(Membrane, LooseGrainGuidedMovingInFasterGetsNoLoad) {
  LooseCase lc = lattice_with_loose_grain(6);
  lc.engine.spheres_mutable().velocity(0, lc.loose) = -0.05;  // inward, faster than the guide
  MembraneParams p = params();
  p.guide_loose_grains = true;
  p.loose_grain_speed = 0.01;
  Membrane m({0}, p);
  m.update(lc.engine, lc.box);
  const auto& s = lc.engine.spheres();
  EXPECT_EQ(s.external_force.col(lc.loose).norm(), 0.0);
  EXPECT_NEAR(-high_face_load_x(s, lc.box) / (kSigma * lc.box.size()[1] * lc.box.size()[2]), 1.0, 1e-12);
  MembraneParams bad = params();
  bad.guide_loose_grains = true;  // no speed
  EXPECT_THROW(Membrane({0}, bad), std::invalid_argument);
}

// 2D: a square lattice of discs in one layer of thickness t = 2R. Each face is one column of
// cells in the layer's plane: every disc of an outer column carries σc over its own segment of the
// edge times t, nothing acts inside or out of the plane, and the resultant is σc × the edge length
// × t exactly; with the outer column tilted, the loads follow the edge's normal.
TEST(Membrane, PlanarEdgeLoadsEachEdgeDiscWithSigmaTimesItsSegmentTimesThickness) {
  for (double tilt : {0.0, 0.2}) {
    const int n = 6;
    Vec3Array c(3, n * n);
    Eigen::VectorXd r = Eigen::VectorXd::Constant(n * n, kR);
    int k = 0;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        const double y = (2 * j + 1) * kR;
        c.col(k++) = Vec3((2 * i + 1) * kR + (i == n - 1 ? tilt * y : 0.0), y, kR);
      }
    dem::Engine e(dem::make_spheres(c, r, 2650.0), dem::Material{}, {}, {.dt = 1e-7, .planar = true, .threads = 1});
    MembraneParams p = params();
    p.planar = true;
    Membrane m({0}, p);
    const Box box{Vec3::Zero(), Vec3(2 * n * kR, 2 * n * kR, 2 * kR)};
    m.update(e, box);
    ASSERT_EQ(m.faces()[0].n2, 1);
    const auto& s = e.spheres();
    const double edge = box.size()[1] * box.size()[2];  // length × thickness
    double fx_high = 0, fx_low = 0, fy_high = 0;
    for (Eigen::Index i = 0; i < s.position.cols(); ++i) {
      const Vec3 f = s.external_force.col(i);
      EXPECT_EQ(f[2], 0.0) << "disc " << i;
      const int column = static_cast<int>(i) / n;
      if (column == n - 1) {
        fx_high += f[0], fy_high += f[1];
        if (tilt == 0.0) {
          EXPECT_NEAR(-f[0] / (kSigma * 2 * kR * 2 * kR), 1.0, 0.05) << "disc " << i;
        }
      } else if (column == 0) {
        fx_low += f[0];
        EXPECT_NEAR(f[0] / (kSigma * 2 * kR * 2 * kR), 1.0, 0.05) << "disc " << i;
      } else {
        EXPECT_EQ(f.norm(), 0.0) << "interior disc " << i << " loaded";
      }
    }
    EXPECT_NEAR(-fx_high / (kSigma * edge), 1.0, 1e-12);
    EXPECT_NEAR(fx_low / (kSigma * edge), 1.0, 1e-12);
    // The tilted edge: the outward normal leans down by the slope, so its discs are pushed up by
    // σc·(edge × t)·tilt, less the correction that removes the membrane's vertical resultant (split
    // evenly over both faces' discs: half of it here), and less where the smoothing flattens the
    // slope at the edge's ends (measured 5/12 instead of 1/2); the whole membrane pushes nothing
    // along y.
    if (tilt > 0) {
      EXPECT_GT(fy_high / (kSigma * edge * tilt), 0.35);
      EXPECT_LE(fy_high / (kSigma * edge * tilt), 0.5);
    }
    EXPECT_NEAR(s.external_force.row(1).sum(), 0.0, 1e-12 * kSigma * edge);
    EXPECT_NEAR(m.stress(e, 0, box), kSigma, 1e-9 * kSigma);
  }
}
