// Checkpoints (issue 8): a run of 2N steps and a run of N steps saved, loaded into a fresh engine
// and continued for N steps give the same time series and the same final state, to the last bit.
// And the thread count (issue 21): any number of threads gives the one-thread run bit for bit,
// also when a checkpoint is resumed on another count.
#include <gtest/gtest.h>
#include <omp.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <random>

#include "core/archive.hpp"
#include "core/error.hpp"
#include "dem/checkpoint.hpp"
#include "rattling_box.hpp"

using namespace gh;
using namespace gh::dem;

using namespace gh::dem::testing;

namespace {

std::string state_bytes(const Engine& e) {
  ArchiveWriter w;
  save_engine(e, w);
  return w.bytes();
}

ArchiveReader reader_of(const Engine& e) { return ArchiveReader(state_bytes(e), "memory"); }

// What a scenario writes to its time series each step, and more: energies, walls, counters.
std::vector<double> run_recording(Engine& e, long steps) {
  std::vector<double> series;
  for (long i = 0; i < steps; ++i) {
    e.step();
    const Energy& en = e.energy();
    series.insert(series.end(), {e.time(), static_cast<double>(e.step_count()), static_cast<double>(e.neighbour_rebuilds()),
                                 en.kinetic(), en.elastic(), en.dissipated(), en.boundary_work, en.balance_error(),
                                 static_cast<double>(e.touching_pairs()), e.spheres().position.sum()});
    for (const Wall& w : e.walls()) series.insert(series.end(), {w.position, w.velocity, w.normal_force, w.work});
  }
  return series;
}

// Bitwise equality of everything observable, field by field (for readable failures), then of the
// whole saved state (which also covers what the engine does not expose; it holds the thread count,
// so engines on different counts compare without it).
void expect_identical(const Engine& a, const Engine& b, bool same_threads = true) {
  const Spheres &s = a.spheres(), &t = b.spheres();
  EXPECT_TRUE(s.position == t.position);
  EXPECT_TRUE(s.velocity == t.velocity);
  EXPECT_TRUE(s.angular_velocity == t.angular_velocity);
  EXPECT_TRUE(s.orientation == t.orientation);
  EXPECT_TRUE(s.rotation == t.rotation);
  EXPECT_TRUE(s.force == t.force);
  EXPECT_TRUE(s.torque == t.torque);
  const PairContacts &p = a.pair_contacts(), &q = b.pair_contacts();
  EXPECT_TRUE(p.pair == q.pair);
  ASSERT_EQ(p.size(), q.size());
  EXPECT_TRUE(p.shear_force == q.shear_force);
  EXPECT_TRUE(p.moment == q.moment);
  EXPECT_TRUE(p.normal == q.normal);
  EXPECT_TRUE(p.touching == q.touching);
  EXPECT_TRUE(a.wall_contacts().pair == b.wall_contacts().pair);
  ASSERT_EQ(a.wall_contacts().size(), b.wall_contacts().size());
  EXPECT_TRUE(a.wall_contacts().shear_force == b.wall_contacts().shear_force);
  EXPECT_TRUE(a.wall_contacts().touching == b.wall_contacts().touching);
  ASSERT_EQ(a.walls().size(), b.walls().size());
  for (std::size_t w = 0; w < a.walls().size(); ++w) {
    const Wall &v = a.walls()[w], &x = b.walls()[w];
    EXPECT_EQ(v.position, x.position) << "wall " << w;
    EXPECT_EQ(v.velocity, x.velocity) << "wall " << w;
    EXPECT_TRUE(v.force == x.force) << "wall " << w;
    EXPECT_TRUE(v.moment == x.moment) << "wall " << w;
    EXPECT_EQ(v.stiffness, x.stiffness) << "wall " << w;
    EXPECT_EQ(v.work, x.work) << "wall " << w;
  }
  EXPECT_EQ(std::memcmp(&a.energy(), &b.energy(), sizeof(Energy)), 0);
  EXPECT_EQ(a.time(), b.time());
  EXPECT_EQ(a.step_count(), b.step_count());
  EXPECT_EQ(a.neighbour_rebuilds(), b.neighbour_rebuilds());
  if (same_threads) {
    EXPECT_TRUE(state_bytes(a) == state_bytes(b)) << "saved states differ";
  }
}

// Continues `a` (saved in `saved`) and a fresh engine loaded from `saved` for n steps each.
void expect_resume_identical(Engine& a, ArchiveReader saved, long n) {
  Engine b = load_engine(saved);
  saved.expect_end();
  expect_identical(a, b);  // the copy starts identical...
  const auto rebuilds = a.neighbour_rebuilds();
  const auto sa = run_recording(a, n);
  const auto sb = run_recording(b, n);
  EXPECT_GT(a.neighbour_rebuilds(), rebuilds + 2) << "the continuation should cross neighbour rebuilds";
  EXPECT_TRUE(sa == sb) << "time series differ";
  expect_identical(a, b);  // ...and ends identical
}

}  // namespace

class CheckpointThreads : public ::testing::TestWithParam<int> {};

TEST_P(CheckpointThreads, RunOfNStepsResumedEqualsRunOf2NSteps) {
  constexpr long kN = 300;
  Engine a = make_engine(GetParam());
  a.run(kN);
  // The test exercises histories: contacts slip, roll, touch the rough walls, servos move.
  EXPECT_GT(a.touching_pairs(), 300u);
  EXPECT_GT(a.pair_contacts().moment.cwiseAbs().maxCoeff(), 0.0);
  EXPECT_GT(a.wall_contacts().shear_force.cwiseAbs().maxCoeff(), 0.0);
  EXPECT_GT(a.energy().friction_dissipation, 0.0);
  EXPECT_NE(a.walls()[0].velocity, 0.0);
  expect_resume_identical(a, reader_of(a), kN);
}

TEST_P(CheckpointThreads, ThroughAFile) {
  Engine a = make_engine(GetParam());
  a.run(200);
  const auto dir = std::filesystem::temp_directory_path() / ("gh_test_checkpoint_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  ArchiveWriter w;
  save_engine(a, w);
  w.put_tag("caller");  // a caller's own state after the engine's
  w.put(std::int64_t{12345});
  write_archive_file(dir / "run.ckpt", "grainhodge-checkpoint", 1, w);
  ArchiveReader r = read_archive_file(dir / "run.ckpt", "grainhodge-checkpoint", 1);
  Engine b = load_engine(r);
  r.expect_tag("caller");
  EXPECT_EQ(r.get_int64(), 12345);
  r.expect_end();
  std::filesystem::remove_all(dir);
  const auto sa = run_recording(a, 300);
  const auto sb = run_recording(b, 300);
  EXPECT_TRUE(sa == sb) << "time series differ";
  expect_identical(a, b);
}

// The two phases of the Verlet scheme: a checkpoint at the step that rebuilt the lists (the
// positions at the build are the current ones) and one in between (they are not, and decide when
// the next rebuild comes).
TEST_P(CheckpointThreads, RightAfterARebuildAndMidSkin) {
  // Both searches are bounded: a test fails, it does not hang, if the engine rebuilds never or
  // at every step (the test case rebuilds about every 30 steps).
  constexpr int kMaxSteps = 20000;
  Engine a = make_engine(GetParam());
  const auto r0 = a.neighbour_rebuilds();
  for (int k = 0; k < kMaxSteps && a.neighbour_rebuilds() == r0; ++k) a.step();
  ASSERT_GT(a.neighbour_rebuilds(), r0) << "no neighbour rebuild in " << kMaxSteps << " steps";
  expect_resume_identical(a, reader_of(a), 300);

  // Mid-skin: five steps since the last rebuild (a rebuild in between starts the count again).
  long since = 0;
  auto last = a.neighbour_rebuilds();
  for (int k = 0; k < kMaxSteps && since < 5; ++k) {
    a.step();
    since = a.neighbour_rebuilds() == last ? since + 1 : 0;
    last = a.neighbour_rebuilds();
  }
  ASSERT_EQ(since, 5) << "the lists were rebuilt within every 5 steps for " << kMaxSteps << " steps";
  expect_resume_identical(a, reader_of(a), 300);
}

INSTANTIATE_TEST_SUITE_P(Threads, CheckpointThreads, ::testing::Values(1, 2),
                         [](const auto& info) { return std::to_string(info.param) + "_threads"; });

// Saving what was loaded gives the same bytes: nothing is lost or altered on the way.
TEST(Checkpoint, SaveLoadSaveIsTheSameBytes) {
  Engine a = make_engine(1);
  a.run(50);
  const std::string once = state_bytes(a);
  ArchiveReader r(once, "memory");
  EXPECT_TRUE(state_bytes(load_engine(r)) == once);
}

// The thread count is stored; another one may be asked for.
TEST(Checkpoint, ThreadCountIsStoredAndMayBeOverridden) {
  Engine a = make_engine(2);
  a.run(20);
  ArchiveReader r1 = reader_of(a);
  EXPECT_EQ(load_engine(r1).params().threads, 2);
  ArchiveReader r2 = reader_of(a);
  Engine b = load_engine(r2, 1);
  EXPECT_EQ(b.params().threads, 1);
  b.run(20);
  EXPECT_EQ(b.step_count(), 40);
}

// Every sphere's contact forces and torques are added in the order of its partners' ids, then its
// walls' in wall order, and the energy tallies are exact sums (docs/physics.md, "Threads, ranks
// and reproducibility"): so the thread count changes no bit, for the paper's law and for the
// separate twisting spring (compiled apart, engine_twist_spring.cpp).
class ThreadCount : public ::testing::TestWithParam<int> {};

TEST_P(ThreadCount, GivesTheOneThreadRunBitForBit) {
  Material spring;
  spring.twisting_stiffness = 0.5;
  spring.twisting_limit = 0.5;
  for (const Material& m : {Material{}, spring}) {
    Engine one = make_engine(1, m), many = make_engine(GetParam(), m);
    EXPECT_EQ(many.threads(), GetParam());
    const auto rebuilds = one.neighbour_rebuilds();
    EXPECT_TRUE(run_recording(one, 600) == run_recording(many, 600)) << "time series differ";
    EXPECT_GT(one.neighbour_rebuilds(), rebuilds + 5) << "the runs should cross neighbour rebuilds";
    EXPECT_GT(one.energy().friction_dissipation, 0.0);
    expect_identical(one, many, false);
  }
}

// A checkpoint written on one thread count and resumed on another continues the uninterrupted run.
TEST_P(ThreadCount, CheckpointResumedOnAnotherCountContinuesTheRun) {
  Engine whole = make_engine(1);
  Engine first = make_engine(GetParam());
  whole.run(300);
  first.run(300);
  ArchiveReader saved = reader_of(first);
  Engine resumed = load_engine(saved, GetParam() == 2 ? 3 : 2);
  EXPECT_TRUE(run_recording(whole, 300) == run_recording(resumed, 300)) << "time series differ";
  expect_identical(whole, resumed, false);
}

// OpenMP may give the step fewer threads than the engine's ranges (here: a nested region, which
// runs on one thread); each thread then takes several ranges in turn, the same bits.
TEST_P(ThreadCount, FewerThreadsThanRangesGiveTheSameBits) {
  Engine one = make_engine(1), many = make_engine(GetParam());
  std::vector<double> inside;
  const int levels = omp_get_max_active_levels();
  omp_set_max_active_levels(1);
#pragma omp parallel num_threads(2)
  {
#pragma omp single
    {
      EXPECT_EQ(omp_get_level(), 1);
      inside = run_recording(many, 300);
    }
  }
  omp_set_max_active_levels(levels);
  EXPECT_TRUE(run_recording(one, 300) == inside) << "time series differ";
  expect_identical(one, many, false);
}

INSTANTIATE_TEST_SUITE_P(Threads, ThreadCount, ::testing::Values(2, 3, 4, 7),
                         [](const auto& info) { return std::to_string(info.param) + "_threads"; });

TEST(Checkpoint, DamagedStateIsAnInputError) {
  Engine a = make_engine(1);
  a.run(20);
  const std::string bytes = state_bytes(a);
  auto expect_error = [](const std::string& b, const char* fragment) {
    ArchiveReader r(b, "ck");
    try {
      load_engine(r);
      ADD_FAILURE() << "no error";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  // Cut short anywhere (a sample of offsets: every one would be slow on ~100 kB).
  for (std::size_t cut = 0; cut < bytes.size(); cut += cut < 400 ? 1 : 997) expect_error(bytes.substr(0, cut), "ck: ");
  // Something else than an engine's state.
  ArchiveWriter other;
  other.put_tag("membrane");
  expect_error(other.bytes(), "expected section 'dem-engine', found section 'membrane'");
  // Another layout version.
  ArchiveWriter future;
  future.put_tag("dem-engine");
  future.put(kEngineStateVersion + 1);
  expect_error(future.bytes(), ("layout version " + std::to_string(kEngineStateVersion + 1) + ", this build reads version " + std::to_string(kEngineStateVersion)).c_str());
  // A contact naming a sphere that does not exist: the first pair's b (after the vector's type
  // code, count and element size, and a) set to n + 5.
  const std::string tag = "dem-pair-contacts";
  const std::size_t at = bytes.find(tag);
  ASSERT_NE(at, std::string::npos);
  std::string bad = bytes;
  const std::int32_t b = static_cast<std::int32_t>(a.spheres().size()) + 5;
  std::memcpy(bad.data() + at + tag.size() + 1 + 8 + 8 + 4, &b, 4);
  expect_error(bad, "out of range");
}
