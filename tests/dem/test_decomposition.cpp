// The domain decomposition for MPI (issue 21): recursive coordinate bisection into one brick per
// rank. The bricks tile the box, each sphere has one owner, the work is balanced, no brick is
// narrower than the interaction range, and every candidate pair can be computed by the owners of
// both its spheres from their own spheres and their ghosts.
#include <gtest/gtest.h>

#include <random>
#include <set>

#include "core/error.hpp"
#include "dem/decomposition.hpp"
#include "dem/neighbours.hpp"

using namespace gh;
using namespace gh::dem;

namespace {

// n spheres of radii 0.4–1.2 mm at random in a 4 × 14 × 8 cm box (the paper's), centres uniform;
// overlaps do not matter here.
struct Cloud {
  Vec3Array x;
  Eigen::VectorXd r;
  Box box;
};

Cloud cloud(int n, unsigned seed, const Vec3& size = Vec3(0.04, 0.14, 0.08)) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Cloud c;
  c.box.hi = size;
  c.x.resize(3, n);
  c.r.resize(n);
  for (int i = 0; i < n; ++i) {
    c.x.col(i) = Vec3(u(rng), u(rng), u(rng)).cwiseProduct(size);
    c.r[i] = 0.4e-3 + 0.8e-3 * u(rng);
  }
  return c;
}

}  // namespace

TEST(Decomposition, BricksTileTheBoxAndEachSphereHasOneOwnerInsideItsBrick) {
  const Cloud c = cloud(20000, 1);
  const Eigen::VectorXd w = Eigen::VectorXd::Ones(c.x.cols());
  for (int ranks : {1, 2, 3, 4, 5, 7, 8, 12, 16}) {
    const Decomposition d = bisect(c.x, w, c.box, ranks, 0.005);
    ASSERT_EQ(d.ranks(), ranks);
    double volume = 0.0;
    for (const Box& b : d.bricks) {
      EXPECT_TRUE(b.valid());
      volume += b.volume();
      for (int k = 0; k < 3; ++k) {
        EXPECT_GE(b.lo[k], c.box.lo[k]);
        EXPECT_LE(b.hi[k], c.box.hi[k]);
      }
    }
    EXPECT_NEAR(volume, c.box.volume(), 1e-12 * c.box.volume()) << ranks << " ranks";
    // Pairwise disjoint interiors: the overlap volume of any two bricks is zero.
    for (int a = 0; a < ranks; ++a)
      for (int b = a + 1; b < ranks; ++b) {
        const Vec3 lo = d.bricks[a].lo.cwiseMax(d.bricks[b].lo), hi = d.bricks[a].hi.cwiseMin(d.bricks[b].hi);
        EXPECT_TRUE(((hi - lo).array() <= 0.0).any()) << "bricks " << a << " and " << b << " overlap";
      }
    for (Eigen::Index i = 0; i < c.x.cols(); ++i) {
      const int o = d.owner_of(c.x.col(i));
      ASSERT_GE(o, 0);
      ASSERT_LT(o, ranks);
      EXPECT_EQ(distance_to(d.bricks[o], c.x.col(i)), 0.0);
    }
  }
}

// The cuts follow the weights, not the volume: half the spheres packed into one tenth of the box
// still share out evenly, to within a few spheres' weight per brick.
TEST(Decomposition, WorkIsBalancedOnAnUnevenCloud) {
  Cloud c = cloud(20000, 2);
  for (Eigen::Index i = 0; i < c.x.cols(); i += 2) c.x(1, i) *= 0.1;  // every other one into the bottom tenth
  Eigen::VectorXd w(c.x.cols());
  std::mt19937_64 rng(3);
  std::uniform_int_distribution<int> pairs(0, 12);
  for (Eigen::Index i = 0; i < w.size(); ++i) w[i] = 1.0 + pairs(rng);  // 1 + candidate pairs
  for (int ranks : {2, 3, 4, 6, 8}) {
    const Decomposition d = bisect(c.x, w, c.box, ranks, 0.004);
    std::vector<double> load(static_cast<std::size_t>(ranks), 0.0);
    for (Eigen::Index i = 0; i < c.x.cols(); ++i) load[static_cast<std::size_t>(d.owner_of(c.x.col(i)))] += w[i];
    const double mean = w.sum() / ranks;
    for (double l : load) EXPECT_NEAR(l, mean, 0.01 * mean) << ranks << " ranks";
  }
}

// No brick is narrower than the interaction range; a rank count the box cannot hold is refused
// with the sizes named, before anything is built.
TEST(Decomposition, NoBrickNarrowerThanTheRangeAndTooManyRanksRefused) {
  const Cloud c = cloud(5000, 4, Vec3(0.02, 0.06, 0.01));
  const Eigen::VectorXd w = Eigen::VectorXd::Ones(c.x.cols());
  const double range = 0.0049;  // fits 4 x 12 x 2 = 96 bricks at most
  for (int ranks : {2, 8, 24, 48, 96}) {
    const Decomposition d = bisect(c.x, w, c.box, ranks, range);
    for (const Box& b : d.bricks)
      for (int k = 0; k < 3; ++k) EXPECT_GE(b.size()[k], range * (1 - 1e-9)) << ranks << " ranks, axis " << k;
  }
  try {
    bisect(c.x, w, c.box, 97, range);
    ADD_FAILURE() << "97 bricks of 4.9 mm do not fit";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("at least 0.0049 m wide"), std::string::npos) << e.what();
  }
  EXPECT_THROW(bisect(c.x, w, c.box, 0, range), InputError);
  EXPECT_THROW(bisect(c.x, w, c.box, 2, 0.0), InputError);
  EXPECT_THROW(bisect(c.x, Eigen::VectorXd::Ones(3), c.box, 2, range), InputError);
  Eigen::VectorXd nan = w;
  nan[7] = std::nan("");
  EXPECT_THROW(bisect(c.x, nan, c.box, 2, range), InputError);
}

// Every candidate pair (surfaces within the skin) is visible to the owners of both spheres: each
// owns one and sees the other as its own or as a ghost within the range 2·R_max + skin. And the
// ghosts are not the whole cloud: at 8 ranks on the paper's box well under half the spheres.
TEST(Decomposition, GhostsHoldEveryCandidateOfTheBricksSpheres) {
  const Cloud c = cloud(30000, 5);
  const double skin = 0.1e-3, range = 2 * c.r.maxCoeff() + skin;
  const auto pairs = find_sphere_pairs(c.x, c.r, skin);
  ASSERT_GT(pairs.size(), 1000u);
  const Eigen::VectorXd w = Eigen::VectorXd::Ones(c.x.cols());
  for (int ranks : {2, 3, 8}) {
    const Decomposition d = bisect(c.x, w, c.box, ranks, range);
    std::vector<std::set<std::int32_t>> seen(static_cast<std::size_t>(ranks));
    std::size_t ghosts = 0;
    for (int q = 0; q < ranks; ++q) {
      const auto g = ghosts_of(d, q, c.x, range);
      ghosts += g.size();
      seen[static_cast<std::size_t>(q)].insert(g.begin(), g.end());
    }
    for (Eigen::Index i = 0; i < c.x.cols(); ++i)
      seen[static_cast<std::size_t>(d.owner_of(c.x.col(i)))].insert(static_cast<std::int32_t>(i));
    for (const SpherePair& p : pairs) {
      EXPECT_TRUE(seen[static_cast<std::size_t>(d.owner_of(c.x.col(p.a)))].count(p.b)) << p.a << "-" << p.b;
      EXPECT_TRUE(seen[static_cast<std::size_t>(d.owner_of(c.x.col(p.b)))].count(p.a)) << p.a << "-" << p.b;
    }
    EXPECT_LT(static_cast<double>(ghosts), 0.5 * static_cast<double>(c.x.cols())) << ranks << " ranks";
  }
}

TEST(Decomposition, SameInputSameBricks) {
  const Cloud c = cloud(5000, 6);
  const Eigen::VectorXd w = Eigen::VectorXd::Ones(c.x.cols());
  const Decomposition a = bisect(c.x, w, c.box, 6, 0.005), b = bisect(c.x, w, c.box, 6, 0.005);
  for (int q = 0; q < 6; ++q) {
    EXPECT_TRUE(a.bricks[q].lo == b.bricks[q].lo);
    EXPECT_TRUE(a.bricks[q].hi == b.bricks[q].hi);
  }
}
