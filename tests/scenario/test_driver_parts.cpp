// The compression driver's parts, each alone (issue 18): the snapshot schedule, the watchdog, the
// time series and the checkpoint codec. The whole driver is tested in test_compression.cpp and
// test_checkpoint.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "dem/engine.hpp"
#include "scenario/lateral_boundary.hpp"
#include "scenario/run_checkpoint.hpp"
#include "scenario/snapshot_schedule.hpp"
#include "scenario/timeseries.hpp"
#include "scenario/watchdog.hpp"

namespace fs = std::filesystem;
using namespace gh;
using namespace gh::scenario;

namespace {

// Positions that say at which step they were taken: every coordinate = the step.
Vec3Array positions_at(std::int64_t step) { return Vec3Array::Constant(3, 2, static_cast<double>(step)); }

// Two spheres of radius 1 mm whose centres are `gap` apart, at rest, no walls.
dem::Engine two_spheres(double distance) {
  Vec3Array x(3, 2);
  x.col(0) = Vec3(0, 0, 0);
  x.col(1) = Vec3(distance, 0, 0);
  Eigen::VectorXd r = Eigen::VectorXd::Constant(2, 1e-3);
  dem::EngineParams p;
  p.threads = 1;
  return dem::Engine(dem::make_spheres(x, r, 2650.0), dem::Material{}, {}, p);
}

template <class F>
std::string failure_of(F&& f) {
  try {
    f();
  } catch (const RuntimeFailure& e) {
    return e.what();
  }
  return {};
}

}  // namespace

// The targets: requested and regular strains merged by their label, clipped to the final strain;
// each window starts at its strain (or its step count) before the target, and the positions the
// target is written with are the ones of those steps.
TEST(SnapshotSchedule, TargetsWindowsAndCapturedPositions) {
  OutputSpec o;
  o.snapshot_strains = {0.0, 0.01, 0.01000001, 0.5};  // 0.01000001 has 0.01's label; 0.5 > final
  o.snapshot_interval = 0.01;
  o.increment_window = 0.005;
  o.increment_steps = {1, 10};
  const double per_step = 1e-4;  // ε1 after n steps: n·1e-4
  SnapshotSchedule s(o, 0.02, per_step);
  ASSERT_EQ(s.targets().size(), 3u);
  EXPECT_EQ(s.targets()[0].label, "0.0000");
  EXPECT_EQ(s.targets()[1].label, "0.0100");
  EXPECT_EQ(s.targets()[2].label, "0.0200");
  EXPECT_DOUBLE_EQ(s.targets()[2].eps, 0.02);  // 0.5 clipped, then merged with the regular 0.02
  ASSERT_EQ(s.targets()[1].step_windows.size(), 2u);
  EXPECT_EQ(s.targets()[1].step_windows[0].capture_at, 99);  // 100 steps reach 1 %
  EXPECT_EQ(s.targets()[1].step_windows[1].capture_at, 90);
  struct Written {
    std::string label;
    double window_start;
    std::vector<double> steps_start;
  };
  std::vector<Written> written;
  const auto write = [&](const SnapshotTarget& t) {
    Written w{t.label, t.start_position(0, 0), {}};
    for (const auto& sw : t.step_windows) w.steps_start.push_back(sw.captured_at >= 0 ? sw.position(0, 0) : -1.0);
    written.push_back(w);
  };
  for (std::int64_t step = 0; step <= 200; ++step) s.advance(static_cast<double>(step) * per_step, step, positions_at(step), write);
  ASSERT_EQ(written.size(), 3u);
  EXPECT_EQ(written[0].label, "0.0000");
  EXPECT_EQ(written[1].label, "0.0100");
  EXPECT_EQ(written[1].window_start, 50);  // 1 % − 0.5 %
  EXPECT_EQ(written[1].steps_start, (std::vector<double>{99, 90}));
  EXPECT_EQ(written[2].window_start, 150);
  for (const auto& t : s.targets()) {
    EXPECT_TRUE(t.written);
    EXPECT_EQ(t.start_position.cols(), 0);  // released once written
  }
  s.finish(write);  // nothing left
  EXPECT_EQ(written.size(), 3u);
}

// A checkpoint of the schedule mid-window continues exactly as the schedule itself.
TEST(SnapshotSchedule, SavedAndLoadedMidWindowWritesTheSame) {
  OutputSpec o;
  o.snapshot_strains = {0.01};
  o.snapshot_interval = 0;
  o.increment_window = 0.005;
  o.increment_steps = {20};
  SnapshotSchedule a(o, 0.01, 1e-4);
  const auto ignore = [](const SnapshotTarget&) {};
  for (std::int64_t step = 0; step <= 85; ++step) a.advance(static_cast<double>(step) * 1e-4, step, positions_at(step), ignore);
  ArchiveWriter w;
  a.save(w);
  SnapshotSchedule b;
  ArchiveReader r(w.bytes(), "memory");
  b.load(r);
  r.expect_end();
  std::vector<double> got_a, got_b;
  for (std::int64_t step = 86; step <= 100; ++step) {
    a.advance(static_cast<double>(step) * 1e-4, step, positions_at(step),
              [&](const SnapshotTarget& t) { got_a = {t.start_position(0, 0), t.step_windows[0].position(0, 0)}; });
    b.advance(static_cast<double>(step) * 1e-4, step, positions_at(step),
              [&](const SnapshotTarget& t) { got_b = {t.start_position(0, 0), t.step_windows[0].position(0, 0)}; });
  }
  EXPECT_EQ(got_a, (std::vector<double>{50, 80}));
  EXPECT_EQ(got_b, got_a);
}

TEST(Watchdog, NaNOverlapAndKineticEnergy) {
  WatchdogSpec limits;  // 50 % overlap, kinetic ≤ elastic
  {
    dem::Engine e = two_spheres(1.9e-3);  // 10 % overlap: healthy
    e.step();
    EXPECT_EQ(failure_of([&] { check_health(e, limits, true, " here"); }), "");
    e.spheres_mutable().velocity(1, 0) = std::numeric_limits<double>::quiet_NaN();
    const std::string why = failure_of([&] { check_health(e, limits, true, " here"); });
    EXPECT_NE(why.find("NaN or Inf"), std::string::npos) << why;
    EXPECT_NE(why.find(" here"), std::string::npos) << why;
  }
  {
    dem::Engine e = two_spheres(0.8e-3);  // 120 % of the radius
    e.step();
    const std::string why = failure_of([&] { check_health(e, limits, false, ""); });
    EXPECT_NE(why.find("watchdog.max_overlap"), std::string::npos) << why;
  }
  {
    dem::Engine e = two_spheres(1.999e-3);  // a slight overlap, spheres flying apart fast
    e.spheres_mutable().velocity(1, 0) = 10.0;
    e.step();
    const std::string why = failure_of([&] { check_health(e, limits, true, ""); });
    EXPECT_NE(why.find("no longer quasi-static"), std::string::npos) << why;
    EXPECT_EQ(failure_of([&] { check_health(e, limits, false, ""); }), "");  // consolidation is exempt
  }
}

TEST(Watchdog, SphereOutsideTheDriversWalls) {
  dem::Engine e = two_spheres(1.9e-3);
  Box b;
  b.lo = Vec3(-1e-3, -1e-3, -1e-3);
  b.hi = Vec3(2.9e-3, 1e-3, 1e-3);
  EXPECT_EQ(sphere_outside(e.spheres(), b, {0, 1, 2}), "");
  e.spheres_mutable().position(1, 1) = 2.5e-3;  // beyond y = 1 mm by more than its radius
  const std::string why = sphere_outside(e.spheres(), b, {0, 1});
  EXPECT_NE(why.find("axis 1"), std::string::npos) << why;
  EXPECT_EQ(sphere_outside(e.spheres(), b, {0, 2}), "");  // y is not ours to check
}

// A row's stresses are the mean over the steps since the row before; the first row takes the
// instantaneous values; φ = asin((σ1 − σ3)/(σ1 + σ3)) and the peak follow from them.
TEST(TimeSeries, RowsAverageTheStepsBetweenThem) {
  dem::Engine e = two_spheres(1.9e-3);
  ShearReference ref;
  ref.volume = 1e-6;
  ref.solid_volume = 0.5e-6;
  ref.plate_speed = 0.01;
  ref.d50 = 2e-3;
  ref.density = 2650;
  ref.confining_stress = 1e5;
  TimeSeries ts(false, 0.001);
  RowState now;
  now.box.lo = Vec3::Zero();
  now.box.hi = Vec3(0.01, 0.01, 0.01);
  now.stress = Vec3(1e5, 3e5, 1e5);
  ts.add_row(e, ref, now);
  EXPECT_TRUE(ts.due(0.001, 1.0));
  EXPECT_FALSE(ts.due(0.0005, 1.0));
  ts.add_step(Vec3(1e5, 2e5, 1e5));
  ts.add_step(Vec3(1e5, 4e5, 1e5));  // mean σ1 = 3e5, σ3 = 1e5: φ = asin(1/2) = 30°
  now.step = 2;
  now.eps1 = 0.001;
  now.stress = Vec3(1e5, 9e5, 1e5);  // not used: there were steps
  ts.add_row(e, ref, now);
  EXPECT_DOUBLE_EQ(ts.sigma1_at_start(), 3e5);
  EXPECT_NEAR(ts.peak_phi_deg(), 30.0, 1e-12);
  ArchiveWriter w;
  ts.save(w);
  TimeSeries back(false, 0.001);
  ArchiveReader r(w.bytes(), "memory");
  back.load(r);
  EXPECT_EQ(back.peak_phi_deg(), ts.peak_phi_deg());
  TimeSeries other_columns(true, 0.001);  // output.energy_balance changed
  ArchiveReader r2(w.bytes(), "memory");
  EXPECT_THROW(other_columns.load(r2), InputError);
}

// The codec writes the driver's state and reads it back; a checkpoint of another scenario, or a
// damaged one, is refused with a message.
TEST(RunCheckpoint, RoundTripAndRefusals) {
  const fs::path dir = fs::temp_directory_path() / ("gh_run_ckpt_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path path = dir / "checkpoint.bin";
  dem::Engine e = two_spheres(1.9e-3);
  e.run(3);
  ServoWalls boundary({0}, 1e5, 0.1, 1000, Vec3::Constant(1.0));
  ShearOutputs out{TimeSeries(false, 0.001), {}, {}};
  RunState s;
  s.spheres = 2;
  s.strain_rate = 0.5;
  s.stage = Stage::shearing;
  s.stage_steps = 0;
  s.consolidation_steps = 1234;
  s.earlier_seconds = 5.5;
  s.h0 = 0.14;
  s.t0 = 0.25;
  s.step0 = 1234;
  s.snapshots = 3;
  s.reference.volume = 4.5e-4;
  s.reference.plate_speed = 0.07;
  write_run_checkpoint(path, s, e, boundary, out);

  RunState t;
  t.spheres = 2;
  t.strain_rate = 0.5;
  ShearOutputs out2{TimeSeries(false, 0.001), {}, {}};
  const dem::Engine loaded = read_run_checkpoint(path, t, boundary, out2, dir, 1);
  EXPECT_EQ(t.stage, Stage::shearing);
  EXPECT_EQ(t.consolidation_steps, 1234);
  EXPECT_EQ(t.earlier_seconds, 5.5);
  EXPECT_EQ(t.h0, 0.14);
  EXPECT_EQ(t.t0, 0.25);
  EXPECT_EQ(t.step0, 1234);
  EXPECT_EQ(t.snapshots, 3u);
  EXPECT_EQ(t.reference.volume, 4.5e-4);
  EXPECT_EQ(t.reference.plate_speed, 0.07);
  EXPECT_EQ(loaded.step_count(), 3);
  EXPECT_EQ(loaded.spheres().position, e.spheres().position);

  RunState other;
  other.spheres = 3;
  other.strain_rate = 0.5;
  try {
    read_run_checkpoint(path, other, boundary, out2, dir, 1);
    ADD_FAILURE() << "a checkpoint of another scenario was accepted";
  } catch (const InputError& err) {
    EXPECT_NE(std::string(err.what()).find("another scenario"), std::string::npos) << err.what();
  }
  // Cut short: refused, naming the file.
  const auto size = fs::file_size(path);
  fs::resize_file(path, size / 2);
  RunState again = t;
  EXPECT_THROW(read_run_checkpoint(path, again, boundary, out2, dir, 1), InputError);
  EXPECT_THROW(read_run_checkpoint(dir / "none.bin", again, boundary, out2, dir, 1), InputError);
  fs::remove_all(dir);
}
