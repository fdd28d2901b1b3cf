// Analytic two-sphere checks of the contact law (paper eqs. 1–7).
#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Geometry>

#include "dem/engine.hpp"

using namespace gh;
using namespace gh::dem;

namespace {

Material frictionless() {
  Material m;
  m.friction_angle = 0.0;
  m.rolling_limit = 0.0;
  return m;
}

Spheres two_spheres(double ra, double rb, double gap, const Material& m) {
  Vec3Array x(3, 2);
  x.col(0) = Vec3(0, 0, 0);
  x.col(1) = Vec3(ra + rb + gap, 0, 0);
  Eigen::VectorXd r(2);
  r << ra, rb;
  return make_spheres(x, r, m.density);
}

EngineParams no_damping(double dt) {
  EngineParams p;
  p.dt = dt;
  p.damping = 0.0;
  p.threads = 1;
  return p;
}

}  // namespace

// Head-on collision of two unequal spheres: the linear spring gives a half period
// π·sqrt(m*/K_n) of contact and, undamped, restitution exactly 1.
TEST(TwoSpheres, HeadOnCollisionDurationAndRestitution) {
  const Material mat = frictionless();
  const double ra = 1e-3, rb = 1.6e-3, v0 = 0.05;
  Spheres s = two_spheres(ra, rb, 1e-6, mat);
  s.velocity.col(0) = Vec3(v0, 0, 0);
  s.velocity.col(1) = Vec3(-v0, 0, 0);
  const double ma = s.mass[0], mb = s.mass[1];
  const double mstar = ma * mb / (ma + mb);
  const double kn = normal_stiffness(mat.young, ra, rb);
  const double duration = M_PI * std::sqrt(mstar / kn);
  const double dt = duration / 2000.0;
  Engine e(s, mat, {}, no_damping(dt));
  double t_start = -1, t_end = -1;
  for (int i = 0; i < 20000 && t_end < 0; ++i) {
    e.step();
    const bool touching = e.touching_pairs() > 0;
    if (touching && t_start < 0) t_start = e.time() - dt;  // forces first acted at the step's start
    if (!touching && t_start >= 0) t_end = e.time() - dt;
  }
  ASSERT_GT(t_end, 0) << "spheres never separated";
  EXPECT_NEAR(t_end - t_start, duration, 2.0 * dt);
  // Momentum is conserved; each sphere's normal velocity is reversed.
  const double va = e.spheres().velocity(0, 0), vb = e.spheres().velocity(0, 1);
  EXPECT_NEAR(ma * va + mb * vb, ma * v0 - mb * v0, 1e-12 * ma * v0);
  const double restitution = (va - vb) / (2 * v0) * -1.0;
  EXPECT_NEAR(restitution, 1.0, 1e-4);
  EXPECT_NEAR(e.energy().balance_error(), 0.0, 1e-6 * e.energy().initial);
}

// Normal force K_n·U on a static overlap, acting along the centre line, no tension.
TEST(TwoSpheres, NormalForceIsKnTimesOverlapAndNeverTensile) {
  const Material mat = frictionless();
  const double ra = 1e-3, rb = 2e-3, overlap = 1e-6;
  Spheres s = two_spheres(ra, rb, -overlap, mat);
  s.driven.assign(2, 1);
  Engine e(s, mat, {}, no_damping(1e-7));
  e.step();
  const double kn = mat.young * 2 * ra * rb / (ra + rb);
  EXPECT_NEAR(e.spheres().force(0, 1), kn * overlap, 1e-9 * kn * overlap);
  EXPECT_NEAR(e.spheres().force(0, 0), -kn * overlap, 1e-9 * kn * overlap);
  // The overlap present before the first step counts in the initial energy: K_n·U²/2.
  EXPECT_NEAR(e.energy().initial, 0.5 * kn * overlap * overlap, 1e-12 * kn * overlap * overlap);
  // Pull apart: nothing is transmitted once separated.
  e.spheres_mutable().velocity.col(1) = Vec3(1.0, 0, 0);
  e.run(100);
  EXPECT_EQ(e.touching_pairs(), 0u);
  EXPECT_EQ(e.spheres().force.norm(), 0.0);
}

// Gross sliding throughout an oblique impact on a fixed sphere: the tangential impulse is
// tan μ times the normal impulse 2·m·v_n (e = 1), and the spin it gives is impulse·R/I.
TEST(TwoSpheres, ObliqueImpactSlidingFollowsCoulomb) {
  Material mat;
  mat.friction_angle = std::atan(0.05);
  mat.rolling_limit = 0.0;
  const double r = 1e-3, vn = 0.05, vt = 0.05;  // vt ≫ 7·tan μ·vn: sliding all through
  Spheres s = two_spheres(r, r, 1e-7, mat);
  s.driven[0] = 1;  // A fixed
  s.velocity.col(1) = Vec3(-vn, vt, 0);
  const double m = s.mass[1], inertia = s.inertia[1];
  const double duration = M_PI * std::sqrt(m / normal_stiffness(mat.young, r, r));
  Engine e(s, mat, {}, no_damping(duration / 4000.0));
  bool touched = false;
  int sliding_steps = 0, contact_steps = 0;
  for (int i = 0; i < 20000; ++i) {
    e.step();
    const auto& c = e.pair_contacts();
    if (c.size() == 1 && c.touching[0]) {
      touched = true;
      ++contact_steps;
      // Sliding: the stored shear force sits on the Coulomb cone, |F_s| = tan μ·F_n, where F_n is
      // the normal force of this step (recovered from the net force along the normal).
      const double fn = e.spheres().force.col(1).dot(c.normal.col(0));
      if (std::abs(c.shear_force.col(0).norm() - 0.05 * fn) <= 1e-9 * 0.05 * fn) ++sliding_steps;
    }
    if (touched && e.touching_pairs() == 0) break;
  }
  ASSERT_TRUE(touched);
  EXPECT_GE(sliding_steps, contact_steps - 2);
  const Vec3 v = e.spheres().velocity.col(1);
  EXPECT_NEAR(v.x(), vn, 1e-3 * vn);
  // Tangential impulse 2·tanμ·m·vn opposing the slip; the normal tilts by ~v_t·T_c/(2R) during
  // the contact, which shifts the tangential velocity change by a few 0.1 %.
  EXPECT_NEAR(v.y(), vt - 2 * 0.05 * vn, 1e-2 * 2 * 0.05 * vn);
  // Spin about +z: the friction force −y acts at the contact point −R·x̂ of B.
  EXPECT_NEAR(e.spheres().angular_velocity(2, 1), 2 * 0.05 * m * vn * r / inertia, 2e-3 * 2 * 0.05 * m * vn * r / inertia);
  EXPECT_GT(e.energy().friction_dissipation, 0);
}

// Sticking: at small tangential velocity the contact-point slip of a sphere on a fixed sphere is
// a spring–mass oscillation with effective mass m_t = m/(1 + m·R_b²/I); while it sticks,
// F_s(t) = −K_s·v_c0·sin(ω_t·t)/ω_t with ω_t = sqrt(K_s/m_t).
TEST(TwoSpheres, ObliqueImpactStickingFollowsTangentialSpring) {
  Material mat;
  mat.friction_angle = std::atan(0.5);
  mat.rolling_limit = 0.0;
  const double r = 1e-3, vn = 0.05, vc0 = 0.002;
  Spheres s = two_spheres(r, r, -1e-12, mat);
  s.driven[0] = 1;
  s.velocity.col(1) = Vec3(-vn, vc0, 0);
  const double m = s.mass[1], inertia = s.inertia[1];
  const double kn = normal_stiffness(mat.young, r, r), ks = 0.3 * kn;
  const double wn = std::sqrt(kn / m), mt = m / (1 + m * r * r / inertia), wt = std::sqrt(ks / mt);
  const double dt = (M_PI / wn) / 4000.0;
  Engine e(s, mat, {}, no_damping(dt));
  e.step();  // first step brings the spheres into contact
  ASSERT_EQ(e.touching_pairs(), 1u);
  const double t0 = e.time() - dt;
  const int quarter = static_cast<int>(0.25 * M_PI / wn / dt);
  e.run(quarter);
  const double t = e.time() - dt - t0;
  const double expected = ks * vc0 * std::sin(wt * t) / wt;
  EXPECT_NEAR(-e.pair_contacts().shear_force(1, 0), expected, 1e-2 * expected);
  // Only the first steps slide, while F_n (and so the Coulomb limit) is still ~0.
  EXPECT_LT(e.energy().friction_dissipation, 1e-6 * 0.5 * m * vc0 * vc0);
}

// A stuck, loaded pair rotated rigidly: the stored shear force and moment turn with it, keep
// their magnitudes and F_s stays in the tangent plane.
TEST(TwoSpheres, StoredSpringsRotateWithARigidlyRotatingPair) {
  Material mat;
  mat.friction_angle = std::atan(10.0);
  mat.rolling_limit = 100.0;
  const double r = 1e-3, overlap = 2e-6;
  Spheres s = two_spheres(r, r, -overlap, mat);
  s.driven.assign(2, 1);
  // Load the springs: slide B along y and spin it about z, then stop.
  s.velocity.col(1) = Vec3(0, 1e-3, 0);
  s.angular_velocity.col(1) = Vec3(0.3, 0, 1.0);
  const double dt = 1e-7;
  Engine e(s, mat, {}, no_damping(dt));
  e.run(20);
  const Vec3 centre = 0.5 * (e.spheres().position.col(0) + e.spheres().position.col(1));
  const Vec3 fs0 = e.pair_contacts().shear_force.col(0);
  const Vec3 m0 = e.pair_contacts().moment.col(0);
  ASSERT_GT(fs0.norm(), 0);
  ASSERT_GT(m0.norm(), 0);
  // Rigid rotation Ω about an axis with components along and across the normal.
  const Vec3 omega = Vec3(0.4, 0.7, -0.5).normalized() * 200.0;
  const int steps = static_cast<int>(0.5 * M_PI / omega.norm() / dt);
  for (int i = 0; i < steps; ++i) {
    Spheres& sm = e.spheres_mutable();
    for (int k = 0; k < 2; ++k) {
      // Rigid motion: v = Ω × (x − centre), ω = Ω.
      sm.velocity.col(k) = omega.cross(Vec3(sm.position.col(k) - centre));
      sm.angular_velocity.col(k) = omega;
    }
    e.step();
  }
  const double angle = steps * dt * omega.norm();
  const Eigen::Matrix3d R = Eigen::AngleAxisd(angle, omega.normalized()).toRotationMatrix();
  const Vec3 fs = e.pair_contacts().shear_force.col(0), mom = e.pair_contacts().moment.col(0);
  const Vec3 n = e.pair_contacts().normal.col(0);
  EXPECT_NEAR(fs.norm(), fs0.norm(), 1e-9 * fs0.norm());
  EXPECT_NEAR(mom.norm(), m0.norm(), 1e-9 * m0.norm());
  EXPECT_NEAR(fs.dot(n), 0.0, 1e-9 * fs0.norm());
  EXPECT_LT((fs - R * fs0).norm(), 1e-4 * fs0.norm());
  EXPECT_LT((mom - R * m0).norm(), 1e-4 * m0.norm());
  // The spheres' orientations turned by the same rotation, and stayed unit quaternions.
  const Eigen::Vector4d q = e.spheres().orientation.col(1);
  EXPECT_NEAR(q.norm(), 1.0, 1e-12);
  const Eigen::Quaterniond expected(Eigen::AngleAxisd(angle, omega.normalized()) *
                                    Eigen::AngleAxisd(20 * dt * Vec3(0.3, 0, 1.0).norm(), Vec3(0.3, 0, 1.0).normalized()));
  EXPECT_NEAR(std::abs(Eigen::Quaterniond(q[0], q[1], q[2], q[3]).dot(expected)), 1.0, 1e-9);
}

// Rolling resistance (eqs. 5–7): a sphere pressed onto a fixed sphere by a force P under a slowly
// growing torque τ stays put, its rotation growing as τ/K_r, until τ reaches η·(R_A+R_B)/2·P;
// beyond, it rolls away.
TEST(TwoSpheres, RollingResistanceSlopeAndLimit) {
  Material mat;
  mat.friction_angle = std::atan(10.0);  // no sliding: only the moment spring can yield
  const double r = 1e-3, load = 1.0;
  const double kn = normal_stiffness(mat.young, r, r);
  Spheres s = two_spheres(r, r, -load / kn, mat);
  s.driven[0] = 1;
  s.external_force.col(1) = Vec3(-load, 0, 0);
  const double kr = mat.rolling_stiffness * mat.stiffness_ratio * kn * r * r;
  const double limit = mat.rolling_limit * r * load;  // η·(R_A+R_B)/2·P
  EngineParams p = no_damping(0.2 * p_wave_time_step(s, mat));
  p.damping = 0.7;  // quasi-static loading
  Engine e(s, mat, {}, p);
  e.run(2000);  // settle under P
  const long ramp = 200000;
  double max_moment = 0, rotation_past_limit = 0;
  for (long i = 0; i <= ramp && e.touching_pairs() == 1; ++i) {
    const double tau = 1.2 * limit * static_cast<double>(i) / ramp;
    e.spheres_mutable().external_torque.col(1) = Vec3(0, 0, tau);
    e.step();
    max_moment = std::max(max_moment, e.pair_contacts().moment.col(0).norm());
    if (i == ramp / 2) {  // τ = 0.6·limit: elastic; in equilibrium M = −τ and θ ≈ τ/K_r
      EXPECT_NEAR(-e.pair_contacts().moment(2, 0), tau, 2e-2 * tau);
      EXPECT_NEAR(e.spheres().rotation(2, 1), tau / kr, 3e-2 * tau / kr);
    }
    if (tau > 0.1 * limit && tau < 0.9 * limit) {  // past the start-up transient of the ramp
      // Stays put: no more than elastic rotation (plus ~1 % geometric softening: P tilts with the
      // rolling sphere, an inverted pendulum of stiffness −R·P/2 against K_r).
      EXPECT_LT(e.spheres().rotation(2, 1), 1.05 * tau / kr + 1e-12);
    }
    rotation_past_limit = e.spheres().rotation(2, 1);
  }
  EXPECT_NEAR(max_moment, limit, 1e-2 * limit);
  EXPECT_GT(rotation_past_limit, 20 * limit / kr);  // rolled away past the limit
  EXPECT_GT(e.energy().rolling_dissipation, 0);
}

// The rolling limit's radius (eq. 7, Material::rolling_limit_radius): two unequal spheres held at a
// fixed overlap (F_n = K_n·U exactly), B spun about a tangent axis at a constant rate: the moment
// grows by K_r·ω·dt per step and stops at η·r·F_n, r = (R_A+R_B)/2 (the paper) or min(R_A, R_B)
// (YADE).
TEST(TwoSpheres, RollingLimitRadiusIsTheMeanOrTheSmallerRadius) {
  for (const RollingLimitRadius rule : {RollingLimitRadius::mean, RollingLimitRadius::min}) {
    Material mat;
    mat.friction_angle = std::atan(10.0);
    mat.rolling_limit_radius = rule;
    const double ra = 1e-3, rb = 0.5e-3, overlap = 2e-6;
    Spheres s = two_spheres(ra, rb, -overlap, mat);
    s.driven[0] = s.driven[1] = 1;
    s.angular_velocity.col(1) = Vec3(0, 0, 0.5);
    Engine e(s, mat, {}, no_damping(0.2 * p_wave_time_step(s, mat)));
    const double fn = normal_stiffness(mat.young, ra, rb) * overlap;
    const double r = rule == RollingLimitRadius::min ? rb : 0.5 * (ra + rb);
    const double limit = mat.rolling_limit * r * fn;
    const double kr = mat.rolling_stiffness * mat.stiffness_ratio * normal_stiffness(mat.young, ra, rb) * ra * rb;
    const long to_limit = static_cast<long>(std::ceil(limit / (kr * 0.5 * e.params().dt)));
    e.run(to_limit / 2);
    EXPECT_NEAR(e.pair_contacts().moment.col(0).norm(), kr * 0.5 * e.params().dt * static_cast<double>(to_limit / 2), 1e-9 * limit);
    e.run(to_limit);
    EXPECT_NEAR(e.pair_contacts().moment.col(0).norm(), limit, 1e-12 * limit) << (rule == RollingLimitRadius::min ? "min" : "mean");
  }
}

// The wall's stiffness (WallMaterial::stiffness): a sphere held at a fixed overlap U on a plate
// loads it with K_n·U, K_n = 2·E_c·R (eq. 3 with R_B → ∞) or E_c·R (YADE).
TEST(TwoSpheres, WallStiffnessIsTheSphereLimitOrYades) {
  for (const WallStiffness rule : {WallStiffness::sphere_limit, WallStiffness::yade}) {
    Material mat;
    const double r = 1e-3, overlap = 3e-6;
    Vec3Array x(3, 1);
    x.col(0) = Vec3(0, r - overlap, 0);
    Spheres s = make_spheres(x, Eigen::VectorXd::Constant(1, r), mat.density);
    s.driven[0] = 1;
    Wall floor;
    floor.axis = 1, floor.side = +1, floor.position = 0.0;
    floor.material.stiffness = rule;
    Engine e(s, mat, {floor}, no_damping(0.2 * p_wave_time_step(s, mat)));
    e.step();
    const double kn = (rule == WallStiffness::yade ? 1.0 : 2.0) * mat.young * r;
    EXPECT_NEAR(e.walls()[0].normal_force, kn * overlap, 1e-9 * kn * overlap);
  }
}

// The contact kinematics of eq. 2 (Material::kinematics): a new contact at overlap U, B sliding
// tangentially at v and spinning at ω about a tangent axis, A fixed; after one step the shear force
// is −K_s·(tangential relative velocity)·dt, with the branches R − U/2 and no factor (contact
// point) or the full radii and the factor α = (R_A+R_B)/(R_A+R_B−U) on the translation (YADE).
TEST(TwoSpheres, ContactKinematicsIsTheContactPointsOrYades) {
  for (const ContactKinematics rule : {ContactKinematics::contact_point, ContactKinematics::yade}) {
    Material mat;
    mat.friction_angle = std::atan(100.0);
    mat.kinematics = rule;
    const double ra = 1e-3, rb = 0.6e-3, overlap = 4e-6, vt = 0.01, w = 20.0;
    Spheres s = two_spheres(ra, rb, -overlap, mat);
    s.driven[0] = s.driven[1] = 1;
    s.velocity.col(1) = Vec3(0, vt, 0);
    s.angular_velocity.col(1) = Vec3(0, 0, w);  // ω_B × (−c_B) with c_B along −x: along −y
    Engine e(s, mat, {}, no_damping(0.1 * p_wave_time_step(s, mat)));
    e.step();
    const double ks = mat.stiffness_ratio * normal_stiffness(mat.young, ra, rb);
    const double dt = e.params().dt;
    // B's contact point moves at v_t + ω·(branch) along y: ω e_z × (−b e_x) = −ω·b e_y.
    const double branch = rule == ContactKinematics::yade ? rb : rb - 0.5 * overlap;
    const double alpha = rule == ContactKinematics::yade ? (ra + rb) / (ra + rb - overlap) : 1.0;
    const double rel = alpha * vt - w * branch;
    EXPECT_NEAR(e.pair_contacts().shear_force(1, 0), -ks * rel * dt, 1e-12 * ks * std::abs(rel) * dt)
        << (rule == ContactKinematics::yade ? "yade" : "contact point");
  }
}

// A separate twisting spring (Material::twisting_stiffness, twisting_limit; YADE's alphaKtw,
// etaTwist): two spheres held at a fixed overlap, B spun about the contact normal: the twisting
// moment M·n grows by K_tw·ω·dt per step, K_tw = α_tw·K_s·R_A·R_B, and stops at η_tw·r·F_n,
// whatever eq. 7's limit; spun about a tangent instead, the bending moment grows with K_r and
// stops at eq. 7's η·r·F_n and no twisting moment appears. With the paper's one spring the twist
// grows with K_r and stops at eq. 7's limit.
TEST(TwoSpheres, TwistingSpringSlopeAndLimit) {
  const double ra = 1e-3, rb = 0.5e-3, overlap = 2e-6, spin = 0.5;
  for (const bool separate : {true, false}) {
    for (const bool about_normal : {true, false}) {
      Material mat;
      mat.friction_angle = std::atan(10.0);
      if (separate) mat.twisting_stiffness = 0.2, mat.twisting_limit = 0.1;  // η_tw < η: the twist stops first
      Spheres s = two_spheres(ra, rb, -overlap, mat);
      s.driven[0] = s.driven[1] = 1;
      s.angular_velocity.col(1) = about_normal ? Vec3(spin, 0, 0) : Vec3(0, 0, spin);  // the normal is x
      Engine e(s, mat, {}, no_damping(0.2 * p_wave_time_step(s, mat)));
      const double kn = normal_stiffness(mat.young, ra, rb), ks = mat.stiffness_ratio * kn, fn = kn * overlap;
      const double r = 0.5 * (ra + rb);
      const bool twist_spring = separate && about_normal;
      const double k = twist_spring ? mat.twisting_stiffness * ks * ra * rb : mat.rolling_stiffness * ks * ra * rb;
      const double limit = (twist_spring ? mat.twisting_limit : mat.rolling_limit) * r * fn;
      const double per_step = k * spin * e.params().dt;
      const long to_limit = static_cast<long>(std::ceil(limit / per_step));
      const std::string what = std::string(separate ? "separate" : "one spring") + (about_normal ? ", twist" : ", bending");
      e.run(to_limit / 2);
      const Vec3 m_half = e.pair_contacts().moment.col(0);
      EXPECT_NEAR(m_half.norm(), per_step * static_cast<double>(to_limit / 2), 1e-9 * limit) << what;
      e.run(to_limit);
      const Vec3 m = e.pair_contacts().moment.col(0);
      EXPECT_NEAR(m.norm(), limit, 1e-12 * limit) << what;
      // The moment lies along the spin axis: twist along n, bending without a part along n.
      EXPECT_NEAR(std::abs(m[0]), about_normal ? limit : 0.0, 1e-12 * limit) << what;
      EXPECT_GT(e.energy().rolling_dissipation, 0) << what;
    }
  }
  Material bad;
  bad.twisting_stiffness = 0.2;  // no limit
  EXPECT_THROW(Engine(two_spheres(ra, rb, -overlap, bad), bad, {}, no_damping(1e-8)), std::invalid_argument);
}
