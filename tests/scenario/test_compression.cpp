// Plane strain compression on a small dense specimen cut from the 10k packing (the spheres wholly
// inside 22.5 × 45 × 13.5 mm, about 1200 of them), once with the flexible membrane and once with
// servo walls, each run to ε1 = 10 % and checked against what the set-up and the physics of a
// dense sand demand. A triaxial run (18 × 40 × 18 mm cut) checks σ2 = σ3 = σc and the dense response.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <cmath>
#include <filesystem>
#include <numeric>
#include <unordered_map>

#include "core/atomic_file.hpp"
#include "core/csv.hpp"
#include "core/json.hpp"
#include "dem/micromechanics.hpp"
#include "io/contacts_csv.hpp"
#include "scenario/compression_test.hpp"
#include "scenario/output.hpp"
#include "../io/xdmf_check.hpp"

namespace fs = std::filesystem;
using namespace gh::scenario;

namespace {

const fs::path kPacking = fs::path(GH_SOURCE_DIR) / "tests" / "data" / "packing_10k.csv";
constexpr double kSigmaC = 200e3;

Scenario small_plane_strain(LateralBoundaryType boundary = LateralBoundaryType::Membrane) {
  Scenario s;
  s.lateral_boundary = boundary;
  // With the membrane: the cut of examples/plane_strain_small.toml (56 mm high), whose two-stage
  // consolidation behind a membrane was measured to converge (138 000 steps); the 45 mm cut's
  // consolidation did not reach an unbalanced ratio of 0.01 within 400 000 steps behind a membrane.
  s.source = "test_compression";
  s.specimen.packing = kPacking;
  s.specimen.sub_box = gh::Box{gh::Vec3(0, 0, 0), gh::Vec3(0.0225, 0.045, 0.0135)};
  if (boundary == LateralBoundaryType::Membrane) {
    s.specimen.sub_box->hi[1] = 0.056;
  }
  s.loading.confining_stress = kSigmaC;
  s.loading.strain_rate = 10.0;  // I ≈ 2.5e-3: quasi-static enough for the trends, fast enough for CI
  s.loading.final_strain = 0.10;
  s.output.interval_strain = 0.001;
  s.output.snapshot_strains = {0.0, 0.010, 0.015, 0.03, 0.05, 0.10};
  s.output.snapshot_interval = 0.0;
  s.output.increment_window = 0.005;
  s.output.increment_steps = {1, 10};  // checked by IncrementStepsAreTheLastSteps
  s.output.energy_balance = true;  // checked by EnergyBalanceCloses
  s.output.contacts = true;        // checked by LoveWeberStressIsTheBoundaryLoads
  return s;
}

fs::path temp_dir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("gh_scen_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p;
}

class PlaneStrainRun : public ::testing::TestWithParam<LateralBoundaryType> {
 protected:
  void SetUp() override {
    dir_ = temp_dir("ps_" + to_string(GetParam()));
    summary_ = run_compression(small_plane_strain(GetParam()), dir_, {.quiet = !std::getenv("GH_SCENARIO_VERBOSE"), .threads = 1});
    series_ = gh::read_csv(dir_ / "timeseries.csv");
  }
  // GH_SCENARIO_KEEP=1 keeps the run folder for inspection.
  void TearDown() override {
    if (!std::getenv("GH_SCENARIO_KEEP")) fs::remove_all(dir_);
  }
  static Eigen::VectorXd col(const char* name) { return series_.column(name); }

  static void ReachesTheFinalStrain();
  static void Sigma3HeldAtTheConfiningStress();
  static void Sigma1EqualsSigmaCAtTheStart();
  static void FrontAndRearWallsStayFixed();
  static void DenseSandHardensToAPeakThenSoftens();
  static void DenseSandContractsThenDilates();
  static void EnergyBalanceCloses();
  static void CoordinationAndVoidRatioAreSensible();
  static void SnapshotFilesHaveTheExactFormat();
  static void LoveWeberStressIsTheBoundaryLoads();
  static void IncrementIsTheDisplacementDifferenceOverTheWindow();
  static void IncrementStepsAreTheLastSteps();
  static inline fs::path dir_;
  static inline RunSummary summary_;
  static inline gh::CsvTable series_;
};

}  // namespace

void PlaneStrainRun::ReachesTheFinalStrain() {
  EXPECT_GE(summary_.final_strain, 0.10);
  EXPECT_GT(summary_.spheres, 500u);
  const Eigen::VectorXd eps = col("eps1");
  EXPECT_EQ(eps[0], 0.0);
  for (Eigen::Index i = 1; i < eps.size(); ++i) EXPECT_GT(eps[i], eps[i - 1]);
  // One row per 0.1 % of strain (plus the first).
  EXPECT_NEAR(static_cast<double>(eps.size()), 101.0, 1.0);
  const gh::Json j = gh::read_json(dir_ / "summary.json");
  EXPECT_NEAR(j["inertial_number"].get<double>(), summary_.inertial_number, 1e-15);
}

void PlaneStrainRun::Sigma3HeldAtTheConfiningStress() {
  const Eigen::VectorXd eps = col("eps1"), s3 = col("sigma3");
  double worst = 0;
  for (Eigen::Index i = 0; i < eps.size(); ++i)
    if (eps[i] >= 0.001) worst = std::max(worst, std::abs(s3[i] / kSigmaC - 1));
  EXPECT_LT(worst, 0.01);
  EXPECT_NEAR(summary_.max_lateral_error, worst, 1e-12);
}

void PlaneStrainRun::Sigma1EqualsSigmaCAtTheStart() {
  EXPECT_NEAR(col("sigma1")[0] / kSigmaC, 1.0, 0.02);
  EXPECT_NEAR(col("sigma2")[0] / kSigmaC, 1.0, 0.02);
  EXPECT_NEAR(col("phi_deg")[0], 0.0, 1.0);
}

void PlaneStrainRun::FrontAndRearWallsStayFixed() {
  const Eigen::VectorXd depth = col("depth");
  for (Eigen::Index i = 1; i < depth.size(); ++i) EXPECT_EQ(depth[i], depth[0]);
  // The loaded height follows the plate: h = h0·(1 − ε1).
  const Eigen::VectorXd h = col("height"), eps = col("eps1");
  for (Eigen::Index i = 0; i < h.size(); ++i) EXPECT_NEAR(h[i], h[0] * (1 - eps[i]), 1e-12);
}

void PlaneStrainRun::DenseSandHardensToAPeakThenSoftens() {
  const Eigen::VectorXd eps = col("eps1"), phi = col("phi_deg");
  Eigen::Index peak = 0;
  phi.maxCoeff(&peak);
  // A peak inside the run, well above the residual friction of the model, then a clear drop.
  EXPECT_GT(eps[peak], 0.005);
  EXPECT_LT(eps[peak], 0.085);
  EXPECT_GT(phi[peak], 25.0);
  EXPECT_LT(phi[phi.size() - 1], phi[peak] - 1.5);
}

void PlaneStrainRun::DenseSandContractsThenDilates() {
  // epsv = ΔV/V0, > 0 for dilation: first negative (contraction), then rising well above its minimum.
  const Eigen::VectorXd eps = col("eps1"), ev = col("epsv");
  Eigen::Index low = 0;
  ev.minCoeff(&low);
  EXPECT_LT(ev[low], 0.0);
  EXPECT_LT(eps[low], 0.03);
  EXPECT_GT(ev[ev.size() - 1], ev[low] + 0.01);
  EXPECT_GT(ev[ev.size() - 1], 0.0);
}

void PlaneStrainRun::EnergyBalanceCloses() {
  const Eigen::VectorXd work = col("boundary_work"), err = col("energy_balance_error");
  const double w = work[work.size() - 1];
  EXPECT_GT(w, 0.0);
  EXPECT_LT(std::abs(err[err.size() - 1]), 0.01 * w);
}

void PlaneStrainRun::CoordinationAndVoidRatioAreSensible() {
  const Eigen::VectorXd z = col("coordination"), z2 = col("coordination_no_rattlers"), e = col("void_ratio");
  EXPECT_GT(z[0], 3.0);
  EXPECT_GE(z2[0], z[0]);
  EXPECT_GT(e[0], 0.4);
  EXPECT_LT(e[0], 0.9);
  EXPECT_LT(z[z.size() - 1], z[0]);  // dilatancy opens contacts
}

void PlaneStrainRun::SnapshotFilesHaveTheExactFormat() {
  for (const char* label : {"0.0000", "0.0100", "0.0150", "0.0300", "0.0500", "0.1000"}) {
    const fs::path p = dir_ / "snapshots" / ("eps_" + std::string(label) + ".csv");
    ASSERT_TRUE(fs::exists(p)) << p;
    const std::string text = gh::read_file(p);
    const auto l1 = text.find('\n'), l2 = text.find('\n', l1 + 1), l3 = text.find('\n', l2 + 1), l4 = text.find('\n', l3 + 1);
    EXPECT_EQ(text.substr(0, 6), "# box ");
    EXPECT_EQ(text.substr(l1 + 1, 7), "# eps1 ");
    EXPECT_NE(text.substr(l1 + 1, l2 - l1 - 1).find(" step "), std::string::npos);
    EXPECT_NE(text.substr(l1 + 1, l2 - l1 - 1).find(" time "), std::string::npos);
    EXPECT_EQ(text.substr(l2 + 1, 20), "# increments window ");
    EXPECT_EQ(text.substr(l3 + 1, l4 - l3 - 1), std::string(kSnapshotHeader) + ",dx_1,dy_1,dz_1,dx_10,dy_10,dz_10");
    const gh::CsvTable t = gh::read_csv(p);
    EXPECT_EQ(t.rows.rows(), static_cast<Eigen::Index>(summary_.spheres));
    const Eigen::VectorXd id = t.column("id");
    for (Eigen::Index i = 1; i < id.size(); ++i) ASSERT_GT(id[i], id[i - 1]);
    // The box line: 6 numbers, z extents those of the fixed walls.
    double b[6];
    ASSERT_EQ(std::sscanf(text.c_str(), "# box %lf %lf %lf %lf %lf %lf", b, b + 1, b + 2, b + 3, b + 4, b + 5), 6);
    EXPECT_NEAR(b[5] - b[2], col("depth")[0], 1e-15);
    double e = -1;
    ASSERT_EQ(std::sscanf(text.c_str() + l1 + 1, "# eps1 %lf", &e), 1);
    EXPECT_NEAR(e, std::stod(label), 5e-5);
  }
  // ParaView series: one readable step per snapshot, the CSV's values in the same (id) order.
  const auto steps = gh::testing::check_xdmf(dir_ / "snapshots" / "particles.xdmf");
  EXPECT_EQ(steps.size(), 6u);
  EXPECT_EQ(gh::testing::check_xdmf(dir_ / "snapshots" / "walls.xdmf").size(), steps.size());
  for (const auto& st : steps)
    for (const char* f : {"id", "radius", "contacts", "velocity", "angular_velocity", "rotation", "displacement", "increment"})
      EXPECT_EQ(st.node_arrays.count(f), 1u) << f;
  const auto at = std::find_if(steps.begin(), steps.end(),
                               [](const auto& st) { return st.h5_files == std::vector<std::string>{"eps_0.0150.h5"}; });
  ASSERT_NE(at, steps.end());
  EXPECT_NEAR(*at->time, 0.015, 5e-5);
  const gh::CsvTable t = gh::read_csv(dir_ / "snapshots" / "eps_0.0150.csv");
  const auto inc = gh::testing::read_h5(dir_ / "snapshots" / "eps_0.0150.h5", "/particles/increment");
  const auto id = gh::testing::read_h5(dir_ / "snapshots" / "eps_0.0150.h5", "/particles/id");
  ASSERT_EQ(id.values.size(), static_cast<std::size_t>(t.rows.rows()));
  for (Eigen::Index k = 0; k < t.rows.rows(); ++k) {
    const auto i = static_cast<std::size_t>(k);
    ASSERT_EQ(id.values[i], t.column("id")[k]);
    ASSERT_EQ(inc.values[3 * i + 1], t.column("dy")[k]);
  }
}

void PlaneStrainRun::IncrementIsTheDisplacementDifferenceOverTheWindow() {
  // d(1.5 %) over Δε1 = 0.5 % must equal u(1.5 %) − u(1.0 %) read from the two snapshots.
  const gh::CsvTable a = gh::read_csv(dir_ / "snapshots" / "eps_0.0100.csv");
  const gh::CsvTable b = gh::read_csv(dir_ / "snapshots" / "eps_0.0150.csv");
  double biggest = 0;
  for (const char* k : {"x", "y", "z"}) {
    const std::string c(k);
    const Eigen::VectorXd d = b.column("d" + c), du = b.column("u" + c) - a.column("u" + c);
    const Eigen::VectorXd dx = b.column(c) - a.column(c);
    EXPECT_LT((d - du).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_LT((d - dx).cwiseAbs().maxCoeff(), 1e-15);
    biggest = std::max(biggest, d.cwiseAbs().maxCoeff());
  }
  EXPECT_GT(biggest, 1e-6);  // the grains did move
  // At ε1 = 0 the window is empty and every displacement zero.
  const gh::CsvTable z = gh::read_csv(dir_ / "snapshots" / "eps_0.0000.csv");
  EXPECT_EQ(z.column("dy").cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(z.column("uy").cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(z.column("roty").cwiseAbs().maxCoeff(), 0.0);
}

// dx_k over the last k steps: dx_1 is the leapfrog step x(n) − x(n−1) = v(n−½)·dt with the velocity
// the snapshot holds; the comment line names each window's steps, the strain window's too.
// The contacts file of every snapshot: the Love–Weber stress of the grains (dem/micromechanics.hpp)
// is the stress of the loads on them from outside, −(1/V) Σ x_c ⊗ f_c over the walls' contacts and
// the membrane's loads at their points, plus (1/V) Σ_p x_p ⊗ F_p of the grains' net forces (exact:
// checks the list's points and forces). At ε1 = 0, after consolidation, the grains are at rest and
// the net-force term vanishes (< 1 %); while shearing at this test's I ≈ 2.5e-3 it was measured at
// 1–4 % of σ1. With servo walls the stress at rest is the walls' σc.
void PlaneStrainRun::LoveWeberStressIsTheBoundaryLoads() {
  for (const char* label : {"0.0000", "0.0150", "0.0500"}) {
    SCOPED_TRACE(label);
    const gh::CsvTable snap = gh::read_csv(dir_ / "snapshots" / ("eps_" + std::string(label) + ".csv"), {"id", "x", "y", "z"});
    const gh::Box box = *gh::io::find_box(snap);
    const gh::io::ContactTable t = gh::io::read_contacts_csv(dir_ / "snapshots" / ("contacts_eps_" + std::string(label) + ".csv"));
    std::unordered_map<std::int64_t, std::int32_t> row;
    for (Eigen::Index i = 0; i < snap.rows.rows(); ++i) row.emplace(static_cast<std::int64_t>(snap.column("id")(i)), static_cast<std::int32_t>(i));
    gh::Vec3Array x(3, snap.rows.rows());
    x.row(0) = snap.column("x").transpose(), x.row(1) = snap.column("y").transpose(), x.row(2) = snap.column("z").transpose();
    std::vector<gh::dem::ContactForce> contacts;
    Eigen::Matrix3d outside = Eigen::Matrix3d::Zero();
    gh::Vec3Array net = gh::Vec3Array::Zero(3, x.cols());
    for (std::size_t k = 0; k < t.size(); ++k) {
      gh::dem::ContactForce c;
      c.a = row.at(t.a[k]);
      c.b = t.kind[k] == gh::io::ContactKind::sphere ? row.at(t.b[k]) : -1;
      c.force = t.force.col(static_cast<Eigen::Index>(k));
      c.point = t.point.col(static_cast<Eigen::Index>(k));
      c.normal = t.normal.col(static_cast<Eigen::Index>(k));
      contacts.push_back(c);
      net.col(c.a) += c.b < 0 ? c.force : gh::Vec3(-c.force);
      if (c.b >= 0) net.col(c.b) += c.force;
      if (c.b < 0) outside -= c.point * c.force.transpose();
    }
    const double volume = box.volume();
    const Eigen::Matrix3d lw = gh::dem::love_weber_stress(x, contacts, volume);
    const Eigen::Matrix3d dynamic = x * net.transpose() / volume;
    outside = 0.5 * (outside + outside.transpose()) / volume;
    const Eigen::Matrix3d sum = outside + 0.5 * (dynamic + dynamic.transpose());
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR(lw(a, a), sum(a, a), 1e-6 * outside(a, a)) << "axis " << a;
      if (std::string(label) == "0.0000") {
        EXPECT_NEAR(lw(a, a), outside(a, a), 0.01 * outside(a, a)) << "axis " << a << " at rest";
        if (GetParam() == LateralBoundaryType::ServoWalls) {
          EXPECT_NEAR(lw(a, a), kSigmaC, 0.02 * kSigmaC) << "axis " << a;
        }
      }
    }
  }
}

void PlaneStrainRun::IncrementStepsAreTheLastSteps() {
  for (const char* label : {"0.0150", "0.0500"}) {
    const fs::path p = dir_ / "snapshots" / ("eps_" + std::string(label) + ".csv");
    const gh::CsvTable t = gh::read_csv(p);
    long window = 0, n1 = 0, n10 = 0;
    const std::string text = gh::read_file(p);
    const auto at = text.find("# increments window ");
    ASSERT_NE(at, std::string::npos);
    ASSERT_EQ(std::sscanf(text.c_str() + at, "# increments window %ld steps 1:%ld 10:%ld", &window, &n1, &n10), 3);
    EXPECT_EQ(n1, 1);
    EXPECT_EQ(n10, 10);
    // The strain window: Δε1 = 0.5 % at ε̇ = 10 /s is 0.005 / (10 dt) steps.
    EXPECT_NEAR(static_cast<double>(window), 0.005 / (10.0 * summary_.time_step), 1.0);
    double biggest = 0;
    for (const char* a : {"x", "y", "z"}) {
      const Eigen::VectorXd d1 = t.column("d" + std::string(a) + "_1"), v = t.column("v" + std::string(a));
      EXPECT_LT((d1 - v * summary_.time_step).cwiseAbs().maxCoeff(), 1e-15) << a;
      biggest = std::max(biggest, d1.cwiseAbs().maxCoeff());
      // Ten steps move the grains more than one, less than the whole window.
      const double d10 = t.column("d" + std::string(a) + "_10").cwiseAbs().maxCoeff();
      EXPECT_GT(d10, d1.cwiseAbs().maxCoeff());
      EXPECT_LT(d10, t.column("d" + std::string(a)).cwiseAbs().maxCoeff() + 1e-12);
    }
    EXPECT_GT(biggest, 1e-10);
  }
}

// One test case for all plane strain checks: ctest runs every test case in its own process, so
// separate cases would repeat the simulation once each.
TEST_P(PlaneStrainRun, AllChecks) {
  {
    SCOPED_TRACE("ReachesTheFinalStrain");
    ReachesTheFinalStrain();
  }
  {
    SCOPED_TRACE("Sigma3HeldAtTheConfiningStress");
    Sigma3HeldAtTheConfiningStress();
  }
  {
    SCOPED_TRACE("Sigma1EqualsSigmaCAtTheStart");
    Sigma1EqualsSigmaCAtTheStart();
  }
  {
    SCOPED_TRACE("FrontAndRearWallsStayFixed");
    FrontAndRearWallsStayFixed();
  }
  {
    SCOPED_TRACE("DenseSandHardensToAPeakThenSoftens");
    DenseSandHardensToAPeakThenSoftens();
  }
  {
    SCOPED_TRACE("DenseSandContractsThenDilates");
    DenseSandContractsThenDilates();
  }
  {
    SCOPED_TRACE("EnergyBalanceCloses");
    EnergyBalanceCloses();
  }
  {
    SCOPED_TRACE("CoordinationAndVoidRatioAreSensible");
    CoordinationAndVoidRatioAreSensible();
  }
  {
    SCOPED_TRACE("SnapshotFilesHaveTheExactFormat");
    SnapshotFilesHaveTheExactFormat();
  }
  {
    SCOPED_TRACE("IncrementIsTheDisplacementDifferenceOverTheWindow");
    IncrementIsTheDisplacementDifferenceOverTheWindow();
  }
  {
    SCOPED_TRACE("IncrementStepsAreTheLastSteps");
    IncrementStepsAreTheLastSteps();
  }
  {
    SCOPED_TRACE("LoveWeberStressIsTheBoundaryLoads");
    LoveWeberStressIsTheBoundaryLoads();
  }
}

INSTANTIATE_TEST_SUITE_P(Boundary, PlaneStrainRun,
                         ::testing::Values(LateralBoundaryType::Membrane, LateralBoundaryType::ServoWalls),
                         [](const auto& info) { return to_string(info.param); });

TEST(TriaxialRun, Sigma2AndSigma3HeldAtTheConfiningStressAndDenseResponse) {
  Scenario s = small_plane_strain(LateralBoundaryType::ServoWalls);
  s.type = TestType::Triaxial;
  s.specimen.sub_box = gh::Box{gh::Vec3(0, 0, 0), gh::Vec3(0.0180, 0.040, 0.0180)};
  s.loading.final_strain = 0.10;
  s.output.snapshot_strains = {0.0, 0.10};
  s.output.paraview = false;
  s.output.energy_balance = false;
  const fs::path dir = temp_dir("tx");
  const RunSummary r = run_compression(s, dir, {.quiet = !std::getenv("GH_SCENARIO_VERBOSE"), .threads = 1});
  const gh::CsvTable t = gh::read_csv(dir / "timeseries.csv");
  const Eigen::VectorXd eps = t.column("eps1"), s2 = t.column("sigma2"), s3 = t.column("sigma3"), s1 = t.column("sigma1");
  for (Eigen::Index i = 0; i < eps.size(); ++i) {
    if (eps[i] < 0.001) continue;
    EXPECT_NEAR(s2[i] / kSigmaC, 1.0, 0.01) << "eps1 = " << eps[i];
    EXPECT_NEAR(s3[i] / kSigmaC, 1.0, 0.01) << "eps1 = " << eps[i];
  }
  EXPECT_NEAR(s1[0] / kSigmaC, 1.0, 0.02);
  EXPECT_LT(r.max_lateral_error, 0.01);
  // Without the energy bookkeeping: no work and dissipation columns, the stored energies still.
  EXPECT_LT(t.find("boundary_work"), 0);
  EXPECT_LT(t.find("energy_balance_error"), 0);
  EXPECT_TRUE((t.column("kinetic_energy").array() > 0).all());
  EXPECT_TRUE((t.column("elastic_energy").array() > 0).all());
  // Both lateral sizes move (no fixed wall in triaxial).
  const Eigen::VectorXd depth = t.column("depth");
  EXPECT_NE(depth[depth.size() - 1], depth[0]);
  // Dense sand: a peak inside the run, then softening; contraction, then dilation.
  const Eigen::VectorXd phi = t.column("phi_deg"), ev = t.column("epsv");
  Eigen::Index peak = 0, low = 0;
  phi.maxCoeff(&peak);
  ev.minCoeff(&low);
  EXPECT_GT(eps[peak], 0.005);
  EXPECT_LT(eps[peak], 0.085);
  // Rigid walls on all four sides leave a small triaxial specimen little room to soften (measured:
  // 41.2° at 4.2 %, 40.3° at 6.6 %); ask for a clear minimum after the peak.
  EXPECT_LT(phi.tail(phi.size() - peak).minCoeff(), phi[peak] - 0.5);
  EXPECT_LT(ev[low], 0.0);
  EXPECT_GT(ev[ev.size() - 1], 0.0);
  if (!std::getenv("GH_SCENARIO_KEEP")) fs::remove_all(dir);
}
