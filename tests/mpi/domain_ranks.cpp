// The distributed step on MPI (issue 21; dem/mpi_domain.hpp), launched by ctest through mpiexec
// with 1, 2, 3, 4 and 8 ranks (tests/CMakeLists.txt): on every rank, the run gathered from all
// ranks equals, to the last bit, the one-engine run this rank also computes alone — every wall
// value at every step and every sphere's state — while spheres migrate between ranks with their
// contacts' histories. (Not named test_*.cpp: tests/CMakeLists.txt builds it apart, for mpiexec.)
#include <gtest/gtest.h>
#include <mpi.h>


#include "core/archive.hpp"
#include "dem/checkpoint.hpp"
#include "dem/mpi_domain.hpp"
#include "../dem/rattling_box.hpp"

using namespace gh;
using namespace gh::dem;
using gh::dem::testing::energy_record;
using gh::dem::testing::wall_record;

namespace {


bool same_spheres(const Spheres& a, const Spheres& b) {
  return a.position == b.position && a.velocity == b.velocity && a.angular_velocity == b.angular_velocity &&
         a.orientation == b.orientation && a.rotation == b.rotation && a.force == b.force && a.torque == b.torque;
}

// Runs `whole` and the distributed run side by side; returns the spheres that changed rank.
long run_side_by_side(Engine& whole, long steps, long* redistributions, bool expect_ghosts = true, double margin = 0.0) {
  MpiDomain split(whole, MPI_COMM_WORLD, margin);
  std::vector<int> first_owner(whole.spheres().size());
  for (std::size_t i = 0; i < first_owner.size(); ++i)
    first_owner[i] = split.decomposition().owner_of(whole.spheres().position.col(static_cast<Eigen::Index>(i)));
  for (long k = 0; k < steps; ++k) {
    whole.step();
    split.step();
    if (whole.time() != split.time() || wall_record(whole.walls()) != wall_record(split.walls())) {
      ADD_FAILURE() << "walls differ at step " << k + 1 << " on " << split.ranks() << " ranks";
      break;
    }
    if (energy_record(whole.energy()) != energy_record(split.energy())) {
      ADD_FAILURE() << "energy bookkeeping differs at step " << k + 1 << " on " << split.ranks() << " ranks";
      break;
    }
    if (((k + 1) % 50 == 0 || k + 1 == steps) && !same_spheres(whole.spheres(), split.spheres())) {
      ADD_FAILURE() << "spheres differ at step " << k + 1 << " on " << split.ranks() << " ranks";
      break;
    }
  }
  *redistributions = split.redistributions();
  const Spheres s = split.spheres();
  long moved = 0;
  for (std::size_t i = 0; i < first_owner.size(); ++i)
    moved += first_owner[i] != split.decomposition().owner_of(s.position.col(static_cast<Eigen::Index>(i)));
  if (split.ranks() > 1 && expect_ghosts) {
    EXPECT_GT(split.ghosts(), 0u);
  }
  return moved;
}

int ranks() {
  int n = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &n);
  return n;
}

}  // namespace

// The rattling box: friction, rolling resistance, rough and servo walls, a driven and a loaded
// sphere, gravity; the top plate comes down, the lists go stale every few dozen steps. Each rank
// keeps its own lists valid and the domains are never built anew (migration: below).
TEST(MpiDomain, RattlingBoxEqualsTheOneEngineRun) {
  Engine whole = gh::dem::testing::make_engine(1, Material{}, false);
  long redistributions = 0;
  run_side_by_side(whole, 600, &redistributions);
  EXPECT_EQ(redistributions, 0);
  EXPECT_GT(whole.neighbour_rebuilds() + whole.neighbour_refreshes(), 5);
}

// A gas of fast spheres in a box of rough walls: spheres cross the bricks every few steps.
TEST(MpiDomain, FastGasMigratingEveryFewStepsEqualsTheOneEngineRun) {
  Engine whole = gh::dem::testing::fast_gas();
  long redistributions = 0;
  const long moved = run_side_by_side(whole, 1500, &redistributions, true, whole.params().skin);  // a margin as thin as the skin
  if (ranks() > 1) {
    EXPECT_GT(redistributions, 10);
  }
  if (ranks() > 1) {
    EXPECT_GT(moved, 10);
  }
}

// A stuck pair crossing rank boundaries (tests/dem/rattling_box.hpp): its contact's history goes
// from rank to rank, and the run is the one-engine run to the last bit.
TEST(MpiDomain, StuckPairSlidingAcrossRanksKeepsItsHistory) {
  Engine whole = gh::dem::testing::stuck_pair();
  long redistributions = 0;
  const long moved = run_side_by_side(whole, 1500, &redistributions, false);  // a brick of the row may hold none
  const auto contacts = whole.contact_forces();
  ASSERT_EQ(contacts.size(), 1u);
  EXPECT_FALSE(contacts[0].sliding);
  if (ranks() > 1) {
    EXPECT_GE(moved, 2) << "the pair did not change rank";
    EXPECT_GT(redistributions, 1);
  }
}

// The energy bookkeeping: every rank counts its own spheres' terms and its contacts' whose sphere a
// is its own, and books the exact sum of all ranks' (dem/domains.hpp): the one-engine run's bits at
// every step (run_side_by_side compares them), also while spheres migrate.
TEST(MpiDomain, EnergyOfTheRattlingBoxEqualsTheOneEngineRun) {
  Engine whole = gh::dem::testing::make_engine(1, Material{}, true);
  long redistributions = 0;
  run_side_by_side(whole, 600, &redistributions);
  EXPECT_GT(whole.energy().friction_dissipation, 0.0);
  EXPECT_GT(whole.energy().boundary_work, 0.0);
}

TEST(MpiDomain, EnergyOfTheMigratingGasEqualsTheOneEngineRun) {
  Engine whole = gh::dem::testing::fast_gas(true);
  long redistributions = 0;
  run_side_by_side(whole, 800, &redistributions, true, whole.params().skin);
  if (ranks() > 1) {
    EXPECT_GT(redistributions, 5);
  }
  EXPECT_GT(whole.energy().opening_loss, 0.0);
}

// Rebuilt every three steps: spheres change rank and their histories go with them all the time.
TEST(MpiDomain, RebuildingEveryThreeStepsChangesNothing) {
  Engine whole = gh::dem::testing::make_engine(1, Material{}, false);
  MpiDomain split(whole, MPI_COMM_WORLD);
  split.rebuild_every(3);
  whole.run(300);
  split.run(300);
  EXPECT_GE(split.redistributions(), 99);
  EXPECT_TRUE(same_spheres(whole.spheres(), split.spheres()));
  EXPECT_TRUE(wall_record(whole.walls()) == wall_record(split.walls()));
}

// A checkpoint written on all the ranks (the run gathered into one engine and saved as every
// engine is) and resumed on one rank fewer (4 → 3 in the 4-rank launch) continues the one-engine
// run bit for bit, its energy bookkeeping too.
TEST(MpiDomain, CheckpointResumedOnOneRankFewer) {
  if (ranks() < 2) GTEST_SKIP() << "needs two ranks or more";
  Engine whole = gh::dem::testing::make_engine(1, Material{}, true);
  MpiDomain all(whole, MPI_COMM_WORLD);
  all.run(300);
  ArchiveWriter w;
  save_engine(all.whole(), w);
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm fewer = MPI_COMM_NULL;
  MPI_Comm_split(MPI_COMM_WORLD, rank < ranks() - 1 ? 0 : MPI_UNDEFINED, rank, &fewer);
  whole.run(600);
  if (fewer == MPI_COMM_NULL) return;
  ArchiveReader r(w.bytes(), "memory");
  MpiDomain resumed(load_engine(r, 1), fewer);
  EXPECT_EQ(resumed.ranks(), ranks() - 1);
  resumed.run(300);
  EXPECT_EQ(resumed.step_count(), 600);
  EXPECT_TRUE(same_spheres(whole.spheres(), resumed.spheres()));
  EXPECT_TRUE(wall_record(whole.walls()) == wall_record(resumed.walls()));
  EXPECT_TRUE(energy_record(whole.energy()) == energy_record(resumed.energy()));
  MPI_Comm_free(&fewer);
}

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  ::testing::InitGoogleTest(&argc, argv);
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  if (rank != 0) delete ::testing::UnitTest::GetInstance()->listeners().Release(
      ::testing::UnitTest::GetInstance()->listeners().default_result_printer());
  const int failed = RUN_ALL_TESTS();
  int any = failed;
  MPI_Allreduce(&failed, &any, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  MPI_Finalize();
  return any;
}
