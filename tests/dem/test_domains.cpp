// The distributed step in one process (issue 21; dem/domains.hpp): the spheres split into 1–8
// domains by bricks, each an engine over its own spheres and ghosts, give the one-engine run to
// the last bit — every sphere's state and every wall's load and motion at every step — while
// spheres migrate between domains with their contacts' histories.
#include <gtest/gtest.h>


#include "core/archive.hpp"
#include "dem/checkpoint.hpp"
#include "dem/domains.hpp"
#include "rattling_box.hpp"

using namespace gh;
using namespace gh::dem;
using namespace gh::dem::testing;

namespace {


void expect_same_spheres(const Spheres& a, const Spheres& b) {
  EXPECT_TRUE(a.position == b.position);
  EXPECT_TRUE(a.velocity == b.velocity);
  EXPECT_TRUE(a.angular_velocity == b.angular_velocity);
  EXPECT_TRUE(a.orientation == b.orientation);
  EXPECT_TRUE(a.rotation == b.rotation);
  EXPECT_TRUE(a.force == b.force);
  EXPECT_TRUE(a.torque == b.torque);
}

// Runs `whole` and its split into `domains` side by side for `steps`, comparing the walls at
// every step and the spheres every 50; returns the number of spheres that changed domain.
long run_side_by_side(Engine& whole, int domains, long steps, LocalDomains** out = nullptr, double margin = 0.0) {
  static std::unique_ptr<LocalDomains> keep;
  keep = std::make_unique<LocalDomains>(whole, domains, margin);
  LocalDomains& split = *keep;
  if (out) *out = &split;
  std::vector<int> first_owner(whole.spheres().size());
  for (std::size_t i = 0; i < first_owner.size(); ++i)
    first_owner[i] = split.decomposition().owner_of(whole.spheres().position.col(static_cast<Eigen::Index>(i)));
  for (long k = 0; k < steps; ++k) {
    whole.step();
    split.step();
    EXPECT_EQ(whole.time(), split.time());
    if (wall_record(whole.walls()) != wall_record(split.walls())) {
      ADD_FAILURE() << "walls differ at step " << k + 1 << " with " << domains << " domains";
      break;
    }
    if (energy_record(whole.energy()) != energy_record(split.energy())) {
      ADD_FAILURE() << "energy bookkeeping differs at step " << k + 1 << " with " << domains << " domains";
      break;
    }
    if ((k + 1) % 50 == 0 || k + 1 == steps) {
      expect_same_spheres(whole.spheres(), split.spheres());
      if (::testing::Test::HasFailure()) {
        ADD_FAILURE() << "spheres differ by step " << k + 1 << " with " << domains << " domains";
        break;
      }
    }
  }
  long moved = 0;
  for (std::size_t i = 0; i < first_owner.size(); ++i)
    moved += first_owner[i] != split.decomposition().owner_of(split.spheres().position.col(static_cast<Eigen::Index>(i)));
  return moved;
}

}  // namespace

class Domains : public ::testing::TestWithParam<int> {};

// The rattling box: friction, rolling resistance, rough and servo walls, a driven and a loaded
// sphere, gravity; the top plate comes down, the lists go stale every few dozen steps. Each domain
// keeps its own lists valid; no sphere comes near a cut that does not hold it already, so the
// domains are never built anew (RebuildingEveryThreeStepsChangesNothing migrates them).
TEST_P(Domains, RattlingBoxEqualsTheOneEngineRun) {
  Engine whole = make_engine(1, Material{}, false);
  LocalDomains* split = nullptr;
  run_side_by_side(whole, GetParam(), 600, &split);
  EXPECT_EQ(split->redistributions(), 0);
  EXPECT_GT(whole.neighbour_rebuilds() + whole.neighbour_refreshes(), 5);  // the lists did go stale
  if (GetParam() > 1) {
    EXPECT_GT(split->ghosts(), 0u);
  }
  EXPECT_GT(whole.energy().friction_dissipation + whole.pair_contacts().moment.cwiseAbs().maxCoeff(), 0.0);
}

// A gas of fast spheres in a box of frictional walls: spheres cross the bricks every few steps.
TEST_P(Domains, FastGasMigratingEveryFewStepsEqualsTheOneEngineRun) {
  Engine whole = gh::dem::testing::fast_gas();
  LocalDomains* split = nullptr;
  // A margin as thin as the skin: the spheres cross into bricks that do not hold them yet.
  const long migrated = run_side_by_side(whole, GetParam(), 1500, &split, whole.params().skin);
  if (GetParam() > 1) {
    EXPECT_GT(split->redistributions(), 10);
  }
  if (GetParam() > 1) {
    EXPECT_GT(migrated, 10);
  }
}

// Rebuilt every three steps: the bricks move with the spheres, spheres change domain and their
// contacts' histories go with them all the time.
TEST_P(Domains, RebuildingEveryThreeStepsChangesNothing) {
  Engine whole = make_engine(1, Material{}, false);
  LocalDomains split(whole, GetParam());
  split.rebuild_every(3);
  whole.run(300);
  split.run(300);
  EXPECT_GE(split.redistributions(), 99);
  expect_same_spheres(whole.spheres(), split.spheres());
  EXPECT_TRUE(wall_record(whole.walls()) == wall_record(split.walls()));
}

// A stuck pair crossing the bricks: its contact changes domain with its shear and moment history,
// stays touching and stuck, and the run is the one-engine run to the last bit.
TEST_P(Domains, StuckPairSlidingAcrossBoundariesKeepsItsHistory) {
  Engine whole = gh::dem::testing::stuck_pair();
  LocalDomains* split = nullptr;
  const long moved = run_side_by_side(whole, GetParam(), 1500, &split);
  const auto contacts = whole.contact_forces();
  ASSERT_EQ(contacts.size(), 1u);
  EXPECT_FALSE(contacts[0].sliding);
  EXPECT_GT(whole.pair_contacts().shear_force.colwise().norm().maxCoeff(), 1e-3);  // the 2.1 mN tangential load, about
  EXPECT_GT(whole.spheres().position(0, gh::dem::testing::kStuckA), 20e-3);  // across the middle
  if (GetParam() > 1) {
    EXPECT_GE(moved, 2) << "the pair did not change domain";
    EXPECT_GT(split->redistributions(), 1);
  }
}

INSTANTIATE_TEST_SUITE_P(Count, Domains, ::testing::Values(1, 2, 3, 4, 8),
                         [](const auto& info) { return std::to_string(info.param) + "_domains"; });

// The energy bookkeeping of a distributed run: each domain counts its own spheres' terms and its
// contacts' whose sphere a is its own, and every domain books the exact sum, so the bookkeeping is
// the one-engine run's to the last bit at every step (run_side_by_side compares it), while the
// spheres migrate and the domains are built anew.
class DomainEnergy : public ::testing::TestWithParam<int> {};

TEST_P(DomainEnergy, RattlingBoxEqualsTheOneEngineRun) {
  Engine whole = make_engine(1, Material{}, true);
  run_side_by_side(whole, GetParam(), 600);
  const Energy& e = whole.energy();
  EXPECT_GT(e.friction_dissipation, 0.0);
  EXPECT_GT(e.rolling_dissipation, 0.0);
  EXPECT_GT(e.boundary_work, 0.0);
  EXPECT_GT(e.damping_dissipation, 0.0);
  EXPECT_NE(e.gravity_work, 0.0);  // (the balance's closure: test_energy.cpp)
}

TEST_P(DomainEnergy, FastGasMigratingEveryFewStepsEqualsTheOneEngineRun) {
  Engine whole = gh::dem::testing::fast_gas(true);
  LocalDomains* split = nullptr;
  const long migrated = run_side_by_side(whole, GetParam(), 1500, &split, whole.params().skin);
  if (GetParam() > 1) {
    EXPECT_GT(split->redistributions(), 10);
    EXPECT_GT(migrated, 10);
  }
  EXPECT_GT(whole.energy().friction_dissipation, 0.0);
  EXPECT_GT(whole.energy().opening_loss, 0.0);
}

TEST_P(DomainEnergy, StuckPairAcrossBoundariesEqualsTheOneEngineRun) {
  Engine whole = gh::dem::testing::stuck_pair(true);
  run_side_by_side(whole, GetParam(), 1500);
  EXPECT_GT(whole.energy().elastic_shear, 0.0);
}

INSTANTIATE_TEST_SUITE_P(Count, DomainEnergy, ::testing::Values(1, 2, 3, 4, 8),
                         [](const auto& info) { return std::to_string(info.param) + "_domains"; });

// A checkpoint of a run on four domains (the run gathered into one engine, saved as every engine
// is: dem/checkpoint.hpp), resumed on three, continues the one-engine run bit for bit, with and
// without the energy bookkeeping.
TEST(Domains, CheckpointOfFourDomainsResumedOnThree) {
  for (bool track_energy : {false, true}) {
    Engine whole = make_engine(1, Material{}, track_energy);
    LocalDomains four(whole, 4);
    four.run(300);
    ArchiveWriter w;
    save_engine(four.whole(), w);
    ArchiveReader r(w.bytes(), "memory");
    LocalDomains three(load_engine(r, 1), 3);
    three.run(300);
    whole.run(600);
    EXPECT_EQ(three.step_count(), 600);
    EXPECT_EQ(whole.time(), three.time());
    expect_same_spheres(whole.spheres(), three.spheres());
    EXPECT_TRUE(wall_record(whole.walls()) == wall_record(three.walls()));
    EXPECT_TRUE(energy_record(whole.energy()) == energy_record(three.energy())) << "energy tracking " << track_energy;
  }
}
