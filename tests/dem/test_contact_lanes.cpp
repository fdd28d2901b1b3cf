// The contact law on SIMD lanes (the engine's pair loop) against the same law on one contact at a
// time (contact_law.hpp is one source for both): for random contacts, some sliding, some at the
// moment limit, some new, mixed within each group of lanes, every lane's shear force, moment,
// normal force and dissipation must be bit for bit the one-contact result, for each of the law's
// options. The physics of the law itself is tested through the engine (test_two_spheres.cpp and
// others), whose pair loop runs the lanes.
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <vector>

#include "dem/contact_law.hpp"

namespace gh::dem {
namespace {

struct Contact {
  Vec3 xa, xb, va, vb, wa, wb, shear, moment, normal_old;
  double ra, rb;
  bool held;  // touching since the last step
};

struct Result {
  Vec3 shear, moment;
  double fn, friction, rolling, twisting;
};

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
bool same_bits(const Vec3& a, const Vec3& b) { return same_bits(a[0], b[0]) && same_bits(a[1], b[1]) && same_bits(a[2], b[2]); }

// A contact of the paper's grading with a random overlap, motion and history; the histories are
// scaled so that about half slide (shear) and half reach eq. 7's limit (moment).
Contact random_contact(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), radius(0.625e-3, 1.875e-3), frac(0.0, 1.0);
  Contact c;
  c.ra = radius(rng);
  c.rb = radius(rng);
  const Vec3 n = Vec3(u(rng), u(rng), u(rng)).normalized();
  const double overlap = 1e-3 * (c.ra + c.rb) * frac(rng);
  c.xa = Vec3(u(rng), u(rng), u(rng)) * 1e-2;
  c.xb = c.xa + (c.ra + c.rb - overlap) * n;
  c.va = Vec3(u(rng), u(rng), u(rng)) * 1e-3;
  c.vb = Vec3(u(rng), u(rng), u(rng)) * 1e-3;
  c.wa = Vec3(u(rng), u(rng), u(rng));
  c.wb = Vec3(u(rng), u(rng), u(rng));
  c.normal_old = (n + Vec3(u(rng), u(rng), u(rng)) * 1e-3).normalized();
  const double fn = normal_stiffness(0.3e9, c.ra, c.rb) * overlap;
  Vec3 t = Vec3(u(rng), u(rng), u(rng));
  t -= t.dot(c.normal_old) * c.normal_old;
  c.shear = t.normalized() * (std::tan(18.0 * M_PI / 180.0) * fn * 2.0 * frac(rng));
  c.moment = Vec3(u(rng), u(rng), u(rng)).normalized() * (0.4 * 0.5 * (c.ra + c.rb) * fn * 2.0 * frac(rng));
  c.held = frac(rng) < 0.8;
  return c;
}

template <class Law>
Result one_contact(const PairMaterial& m, const Contact& c, double dt) {
  ContactGeometry g;
  if (!sphere_sphere_geometry(c.xa, c.xb, c.ra, c.rb, g)) {
    ADD_FAILURE() << "the contact does not overlap";
    return {};
  }
  ContactPhysics ph = sphere_sphere_physics(m, c.ra, c.rb);
  if constexpr (Law::twist == Twist::spring) add_twisting_spring(m, c.ra, c.rb, ph);
  Vec3 fs = Vec3::Zero(), mom = Vec3::Zero();
  if (c.held) {
    fs = c.shear;
    mom = c.moment;
    rotate_with_contact<double>(c.normal_old, g.normal, 0.5 * dt * (c.wa + c.wb).dot(g.normal), fs, mom);
  }
  const Vec3 rel_v = contact_velocity(m, g, c.ra, c.rb, c.va, c.vb, c.wa, c.wb);
  LawDissipation diss;
  const double fn = apply_contact_law<Law, true>(ph, g, rel_v, Vec3(c.wb - c.wa), dt, fs, mom, diss);
  return {fs, mom, fn, diss.friction, diss.rolling, diss.twisting};
}

Vec3L lanes_of(const std::vector<Contact>& cs, Vec3 Contact::*field) {
  Vec3L v;
  for (int l = 0; l < kLanes; ++l) {
    v.x[l] = (cs[l].*field)[0];
    v.y[l] = (cs[l].*field)[1];
    v.z[l] = (cs[l].*field)[2];
  }
  return v;
}

template <class Law>
std::vector<Result> in_lanes(const PairMaterial& m, const std::vector<Contact>& cs, double dt) {
  const Lanes ra([&](auto l) { return cs[l].ra; }), rb([&](auto l) { return cs[l].rb; });
  const Vec3L d = lanes_of(cs, &Contact::xb) - lanes_of(cs, &Contact::xa);
  const ContactGeometryT<Lanes> g = overlapping_geometry<Lanes>(d, d.squaredNorm(), ra, rb);
  ContactPhysicsT<Lanes> ph = sphere_sphere_physics(m, ra, rb);
  if constexpr (Law::twist == Twist::spring) add_twisting_spring(m, ra, rb, ph);
  const Vec3L wa = lanes_of(cs, &Contact::wa), wb = lanes_of(cs, &Contact::wb);
  Vec3L fs = lanes_of(cs, &Contact::shear), mom = lanes_of(cs, &Contact::moment);
  rotate_with_contact<Lanes>(lanes_of(cs, &Contact::normal_old), g.normal, 0.5 * dt * (wa + wb).dot(g.normal), fs, mom);
  const LaneMask held = Lanes([&](auto l) { return cs[l].held ? 1.0 : 0.0; }) != 0.0;
  fs = select(held, fs, Vec3L::Zero());
  mom = select(held, mom, Vec3L::Zero());
  const Vec3L rel_v = contact_velocity(m, g, ra, rb, lanes_of(cs, &Contact::va), lanes_of(cs, &Contact::vb), wa, wb);
  LawDissipationT<Lanes> diss;
  const Lanes fn = apply_contact_law<Law, true>(ph, g, rel_v, wb - wa, dt, fs, mom, diss);
  std::vector<Result> out;
  for (int l = 0; l < kLanes; ++l) out.push_back({lane(fs, l), lane(mom, l), fn[l], diss.friction[l], diss.rolling[l], diss.twisting[l]});
  return out;
}

template <class Law>
void expect_lanes_match(Material mat) {
  const PairMaterial m(mat);
  const double dt = 1e-4;  // large, so that the increments matter against the histories
  std::mt19937_64 rng(7);
  int sliding = 0, held_still = 0, rolling_limit = 0, rolling_elastic = 0, groups = 0;
  for (int group = 0; group < 400; ++group) {
    std::vector<Contact> cs;
    for (int l = 0; l < kLanes; ++l) cs.push_back(random_contact(rng));
    const std::vector<Result> lanes = in_lanes<Law>(m, cs, dt);
    for (int l = 0; l < kLanes; ++l) {
      const Result one = one_contact<Law>(m, cs[static_cast<std::size_t>(l)], dt);
      const Result& got = lanes[static_cast<std::size_t>(l)];
      ASSERT_TRUE(same_bits(got.shear, one.shear)) << "group " << group << " lane " << l;
      ASSERT_TRUE(same_bits(got.moment, one.moment)) << "group " << group << " lane " << l;
      ASSERT_TRUE(same_bits(got.fn, one.fn));
      ASSERT_TRUE(same_bits(got.friction, one.friction));
      ASSERT_TRUE(same_bits(got.rolling, one.rolling));
      ASSERT_TRUE(same_bits(got.twisting, one.twisting));
      (one.friction > 0.0 ? sliding : held_still)++;
      (one.rolling > 0.0 ? rolling_limit : rolling_elastic)++;
    }
    ++groups;
  }
  // Both sides of each limit were exercised, so the selects were tested both ways.
  EXPECT_GT(sliding, groups / 10);
  EXPECT_GT(held_still, groups / 10);
  EXPECT_GT(rolling_limit, groups / 10);
  EXPECT_GT(rolling_elastic, groups / 10);
}

TEST(ContactLanes, PaperLawMatchesOneContactBitForBit) { expect_lanes_match<LawOptions<Twist::shared>>(Material{}); }

TEST(ContactLanes, NoTwistingMatchesOneContactBitForBit) {
  Material m;
  m.twisting = false;
  expect_lanes_match<LawOptions<Twist::none>>(m);
}

TEST(ContactLanes, TwistingSpringAndYadeOptionsMatchOneContactBitForBit) {
  Material m;
  m.twisting_stiffness = 0.5;
  m.twisting_limit = 0.2;
  m.rolling_limit_radius = RollingLimitRadius::min;
  m.kinematics = ContactKinematics::yade;
  expect_lanes_match<LawOptions<Twist::spring>>(m);
}

}  // namespace
}  // namespace gh::dem
