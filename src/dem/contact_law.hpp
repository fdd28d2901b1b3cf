#pragma once
// The paper's contact law for one sphere pair, in three steps named as YADE names them:
//   geometry (where and how deep the spheres touch) → physics (stiffnesses and limits of the
//   pair, eqs. 3, 6, 7) → law (the force and moment increments, eqs. 1, 2, 4, 5).
// Conventions (docs/physics.md): the normal n points from sphere A to sphere B; the stored
// shear force F_s and moment M are those acting ON B (A receives −F_s, −M); the contact point
// lies at x_A + (R_A − U/2)·n, so the branch vectors are c_A = (R_A − U/2)·n, c_B = −(R_B − U/2)·n.
// Everything is inline: this runs once per contact per time step.
#include <algorithm>
#include <cmath>

#include "core/geometry.hpp"
#include "dem/material.hpp"
#include "dem/wall.hpp"

namespace gh::dem {

struct ContactGeometry {
  Vec3 normal;      // unit, A → B
  double overlap;   // U = R_A + R_B − |x_B − x_A| > 0
  double branch_a;  // |c_A| = R_A − U/2
  double branch_b;  // |c_B| = R_B − U/2
};

// Returns false if the spheres do not overlap.
[[gnu::always_inline]] inline bool sphere_sphere_geometry(const Vec3& xa, const Vec3& xb, double ra, double rb, ContactGeometry& g) {
  const Vec3 d = xb - xa;
  const double dist2 = d.squaredNorm();
  const double rsum = ra + rb;
  if (dist2 >= rsum * rsum) return false;
  const double dist = std::sqrt(dist2);
  g.normal = d / dist;
  g.overlap = rsum - dist;
  g.branch_a = ra - 0.5 * g.overlap;
  g.branch_b = rb - 0.5 * g.overlap;
  return true;
}

// A sphere (B) on a wall (A): n = the wall's normal (wall → sphere), U = R − distance to the plane,
// c_B = −(R − U/2)·n (branch_a is unused: the wall has no centre). Returns false if not touching.
[[gnu::always_inline]] inline bool sphere_wall_geometry(const Wall& wall, const Vec3& x, double r, ContactGeometry& g) {
  g.overlap = r - wall.side * (x[wall.axis] - wall.position);
  if (g.overlap <= 0.0) return false;
  g.normal = wall.normal();
  g.branch_a = 0.0;
  g.branch_b = r - 0.5 * g.overlap;
  return true;
}

struct ContactPhysics {
  double kn;            // eq. 3
  double ks;            // eq. 3: ν_c·K_n
  double kr;            // eq. 6: β·K_s·R_A·R_B
  double tan_friction;  // eq. 4
  double moment_arm;    // eq. 7: η·(R_A + R_B)/2, so |M| ≤ moment_arm·|F_n|
  double ktw = 0.0;        // a separate twisting spring: α_tw·K_s·R_A·R_B (Twist::spring only;
  double twist_arm = 0.0;  // add_twisting_spring) and its limit η_tw·r: |M·n| ≤ twist_arm·|F_n|
};

// The material constants the per-contact rules need, with tan μ evaluated once.
struct PairMaterial {
  double young, stiffness_ratio, rolling_stiffness, rolling_limit, tan_friction, twisting_stiffness, twisting_limit;
  bool min_rolling_radius;  // Material::rolling_limit_radius == min
  bool yade_kinematics;     // Material::kinematics == yade
  explicit PairMaterial(const Material& m)
      : young(m.young),
        stiffness_ratio(m.stiffness_ratio),
        rolling_stiffness(m.rolling_stiffness),
        rolling_limit(m.rolling_limit),
        tan_friction(std::tan(m.friction_angle)),
        twisting_stiffness(m.twisting_stiffness),
        twisting_limit(m.twisting_limit),
        min_rolling_radius(m.rolling_limit_radius == RollingLimitRadius::min),
        yade_kinematics(m.kinematics == ContactKinematics::yade) {}
};

// Eq. 7's radius: the paper's mean radius, or min(R_A, R_B) (Material::rolling_limit_radius). A
// run-time choice, the same for every contact of a step (about 2 % more instructions per step);
// as compile-time options the step's instantiations multiplied and lost inlining cost 13 %
// (docs/performance.md, "The law's open choices").
[[gnu::always_inline]] inline ContactPhysics sphere_sphere_physics(const PairMaterial& m, double ra, double rb) {
  ContactPhysics p;
  p.kn = normal_stiffness(m.young, ra, rb);
  p.ks = m.stiffness_ratio * p.kn;
  p.kr = m.rolling_stiffness * p.ks * ra * rb;
  p.tan_friction = m.tan_friction;
  p.moment_arm = m.min_rolling_radius ? m.rolling_limit * std::min(ra, rb) : m.rolling_limit * 0.5 * (ra + rb);
  return p;
}

// The separate twisting spring's constants (Material::twisting_stiffness > 0), set apart from
// sphere_sphere_physics so that the other laws' contacts do not compute them.
[[gnu::always_inline]] inline void add_twisting_spring(const PairMaterial& m, double ra, double rb, ContactPhysics& p) {
  p.ktw = m.twisting_stiffness * p.ks * ra * rb;
  p.twist_arm = m.twisting_limit * (m.min_rolling_radius ? std::min(ra, rb) : 0.5 * (ra + rb));
}

// Energy held by the moment springs of a contact with normal n: |M|²/(2·K_r), or with a separate
// twisting spring the bending part's over K_r and the twist's (M·n)²/(2·K_tw).
[[gnu::always_inline]] inline double moment_spring_energy(const ContactPhysics& p, const Vec3& n, const Vec3& moment) {
  if (p.ktw > 0.0) {
    const double t = moment.dot(n);
    return (moment.squaredNorm() - t * t) / (2.0 * p.kr) + t * t / (2.0 * p.ktw);
  }
  return moment.squaredNorm() / (2.0 * p.kr);
}

// Rotates a vector by the unnormalised quaternion (w, u) whose squared norm is q2:
// v' = v + 2·(w·(u×v) + u×(u×v))/q2 — an exact rotation, no trigonometry.
[[gnu::always_inline]] inline Vec3 rotate_by(double w, const Vec3& u, double q2, const Vec3& v) {
  const Vec3 uv = u.cross(v);
  return v + (2.0 / q2) * (w * uv + u.cross(uv));
}

// Carries the stored shear force and moment with the contact frame (objectivity): the exact
// rotation taking the old normal onto the new one, followed by the pair's mean spin about the
// normal over the step, twist = ½·dt·(ω_A + ω_B)·n. A rotation keeps |F_s| and |M| exactly and
// keeps F_s in the new tangent plane.
[[gnu::always_inline]] inline void rotate_with_contact(const Vec3& n_old, const Vec3& n, double twist, Vec3& shear, Vec3& moment) {
  // Tilt quaternion (1 + n_old·n, n_old × n) rotates n_old onto n by their angle; |q|² = 2(1 + c).
  const double wt = 1.0 + n_old.dot(n);
  const Vec3 ut = n_old.cross(n);
  // Twist quaternion (1, ½·twist·n); composed as twist ∘ tilt.
  const double h = 0.5 * twist;
  const double w = wt - h * n.dot(ut);
  const Vec3 u = ut + h * (wt * n + n.cross(ut));
  const double q2 = 2.0 * wt * (1.0 + h * h);
  shear = rotate_by(w, u, q2, shear);
  moment = rotate_by(w, u, q2, moment);
}

// Dissipation of one law evaluation, for the energy balance; booked only when the law is called
// with Book = true (the engine's energy bookkeeping), so a step without it does no such arithmetic.
struct LawDissipation {
  double friction = 0.0;  // Coulomb slip (plastic_work below) [J]
  double rolling = 0.0;   // moment limit [J]
};

// Work lost when a spring of stiffness k, holding `before` at the step's start (carried with the
// contact) and trial = before − k·increment after the elastic increment, is returned onto a limit
// of magnitude `limit` along trial's direction t̂: (|trial| − limit)·(limit + t̂·before)/(2k), the
// plastic slip times the mean of the spring's force before and after. This is what closes the
// leapfrog balance: the bodies' kinetic energy changes by the returned force times the mean of the
// half-step velocities, the spring's by the trial increment, and the difference of the two over a
// step is exactly this (less terms that telescope over steps). While the limit holds steady
// (before on the limit) it is limit·(|trial| − limit)/k; when the limit drops with the normal
// force it is more. t̂·before is formed from the increment (before = trial + k·increment), so
// that `before` need not be kept through every contact's update: that copy cost 3 % of the step.
[[gnu::always_inline]] inline double plastic_work(double k, const Vec3& increment, const Vec3& trial, double trial_norm, double limit) {
  const double along_before = trial_norm + k * trial.dot(increment) / trial_norm;
  return (trial_norm - limit) * (limit + along_before) / (2.0 * k);
}

// Eq. 1: F_n = K_n·U; no tension: F_n > 0 whenever the bodies overlap.
[[gnu::always_inline]] inline double normal_force(const ContactPhysics& p, const ContactGeometry& g) { return p.kn * g.overlap; }

// Eqs. 2 and 4: the tangential spring. ΔF_s = K_s·ΔX_s, ΔX_s the tangential relative displacement
// of B over the step (`rel_velocity`·dt without its normal part), opposed by the force on B; then
// the Coulomb limit |F_s| ≤ tan μ·F_n, the trial force scaled back onto the cone.
template <bool Book = true>
[[gnu::always_inline]] inline void shear_spring(const ContactPhysics& p, const Vec3& n, double fn, const Vec3& rel_velocity,
                                                double dt, Vec3& shear, LawDissipation& diss) {
  const Vec3 dxs = (rel_velocity - rel_velocity.dot(n) * n) * dt;
  shear -= p.ks * dxs;
  const double fs_max = fn * p.tan_friction;
  const double fs2 = shear.squaredNorm();
  if (fs2 > fs_max * fs_max) {
    const double fs = std::sqrt(fs2);
    if constexpr (Book) diss.friction += plastic_work(p.ks, dxs, shear, fs, fs_max);
    shear *= fs_max / fs;
  }
}

// The law's options that change the per-contact arithmetic, as compile-time parameters: the engine
// instantiates its step once per combination (Engine::step picks it once per step), so a variant
// of the law costs no branch in the contact loop. A new option (a rolling-limit radius, another
// contact kinematics) is a new parameter here and a case in Engine::step, its instantiations in a
// translation unit of their own (dem/engine_step.hpp says why).
// How eq. 5 treats the twist part of Δω (along n): none (Material::twisting off), in the one
// moment spring with eq. 7's one limit (the paper), or a separate spring and limit
// (Material::twisting_stiffness > 0).
enum class Twist { none, shared, spring };

template <Twist T>
struct LawOptions {
  static constexpr Twist twist = T;
};

// The law's twist option of a material.
inline Twist twist_of(const Material& m) { return !m.twisting ? Twist::none : m.twisting_stiffness > 0 ? Twist::spring : Twist::shared; }

// Velocity of B's contact point relative to A's (eq. 2's ΔX_s = its tangential part · dt), for the
// pair at geometry g with radii ra, rb, velocities va, vb and spins wa, wb: v_B + ω_B×c_B − v_A −
// ω_A×c_A, or YADE's (Material::kinematics; a run-time choice as the rolling radius above).
template <class VA, class VB, class WA, class WB>
[[gnu::always_inline]] inline Vec3 contact_velocity(const PairMaterial& m, const ContactGeometry& g, double ra, double rb,
                                                    const VA& va, const VB& vb, const WA& wa, const WB& wb) {
  if (m.yade_kinematics) [[unlikely]] {
    const double alpha = (ra + rb) / (ra + rb - g.overlap);
    return alpha * (vb - va) - (rb * wb + ra * wa).cross(g.normal);
  }
  return vb - va - (g.branch_b * wb + g.branch_a * wa).cross(g.normal);
}

// Eqs. 1, 2, 4, 5, 7 for a sphere pair. `rel_velocity` is the velocity of B's contact point
// relative to A's, `rel_spin` = ω_B − ω_A (both at t − dt/2, so ·dt they are exactly the last
// step's increments). Updates shear and moment (on B) and returns the normal force magnitude K_n·U.
template <class Law, bool Book = true>
[[gnu::always_inline]] inline double apply_contact_law(const ContactPhysics& p, const ContactGeometry& g, const Vec3& rel_velocity,
                                                       const Vec3& rel_spin, double dt, Vec3& shear, Vec3& moment,
                                                       LawDissipation& diss) {
  const Vec3& n = g.normal;
  const double fn = normal_force(p, g);
  shear_spring<Book>(p, n, fn, rel_velocity, dt, shear, diss);
  // Eq. 5: ΔM = K_r·Δω, resisting B's rotation relative to A.
  Vec3 dtheta = rel_spin * dt;
  double twist = 0.0;  // Twist::spring: the twisting moment M·n, kept apart from eq. 7's limit
  if constexpr (Law::twist != Twist::shared) {
    const double dtw = dtheta.dot(n);
    dtheta -= dtw * n;
    if constexpr (Law::twist == Twist::spring) {
      twist = moment.dot(n);
      moment -= twist * n;
      const double twist_before = twist;
      twist -= p.ktw * dtw;
      const double tw_max = p.twist_arm * fn;
      if (std::abs(twist) > tw_max) {
        if constexpr (Book) diss.rolling += (std::abs(twist) - tw_max) * (tw_max + (twist > 0.0 ? twist_before : -twist_before)) / (2.0 * p.ktw);
        twist = std::copysign(tw_max, twist);
      }
    }
  }
  moment -= p.kr * dtheta;
  // Eq. 7: moment limit.
  const double m_max = p.moment_arm * fn;
  const double m2 = moment.squaredNorm();
  if (m2 > m_max * m_max) {
    const double mm = std::sqrt(m2);
    if constexpr (Book) diss.rolling += plastic_work(p.kr, dtheta, moment, mm, m_max);
    moment *= m_max / mm;
  }
  if constexpr (Law::twist == Twist::spring) moment += twist * n;
  return fn;
}

// The same law for a sphere (B) on a rigid wall (A), the R_A → ∞ limit (normal_force and
// shear_spring as for pairs; the engine's wall loop applies them): K_n = 2·E_c·R (eq. 3),
// K_s = ν_c·K_n, the wall's own friction angle, and no moment (K_r of eq. 6 diverges with R_A: a
// wall takes no rolling resistance). The overlap is along the wall's normal n (wall → sphere);
// the sphere's branch is c = −(R − U/2)·n.
inline ContactPhysics sphere_wall_physics(const WallMaterial& m, double r) {
  ContactPhysics p;
  p.kn = wall_normal_stiffness(m.young, r, m.stiffness);
  p.ks = m.stiffness_ratio * p.kn;
  p.kr = 0.0;
  p.tan_friction = m.friction_angle > 0.0 ? std::tan(m.friction_angle) : 0.0;  // no tan() for the paper's walls
  p.moment_arm = 0.0;
  return p;
}

}  // namespace gh::dem
