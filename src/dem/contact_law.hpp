#pragma once
// The paper's contact law for one sphere pair, in three steps named as YADE names them:
//   geometry (where and how deep the spheres touch) → physics (stiffnesses and limits of the
//   pair, eqs. 3, 6, 7) → law (the force and moment increments, eqs. 1, 2, 4, 5).
// Conventions (docs/physics.md): the normal n points from sphere A to sphere B; the stored
// shear force F_s and moment M are those acting ON B (A receives −F_s, −M); the contact point
// lies at x_A + (R_A − U/2)·n, so the branch vectors are c_A = (R_A − U/2)·n, c_B = −(R_B − U/2)·n.
// Everything is inline: this runs once per contact per time step. The pair law is written for a
// scalar type S: double (one contact) or Lanes (a group of contacts in SIMD lanes, the engine's
// pair loop; core/lanes.hpp), so its branches are selects: both sides are computed and each lane
// keeps its own, which gives the bits of the branching code.
#include <algorithm>
#include <cmath>

#include "core/geometry.hpp"
#include "core/lanes.hpp"
#include "dem/material.hpp"
#include "dem/wall.hpp"

namespace gh::dem {

template <class S>
struct ContactGeometryT {
  Vec3Of<S> normal;  // unit, A → B
  S overlap;         // U = R_A + R_B − |x_B − x_A| > 0
  S branch_a;        // |c_A| = R_A − U/2
  S branch_b;        // |c_B| = R_B − U/2
};
using ContactGeometry = ContactGeometryT<double>;

// The geometry of two overlapping spheres, d = x_B − x_A with dist2 = |d|² < (R_A + R_B)².
template <class S>
[[gnu::always_inline]] inline ContactGeometryT<S> overlapping_geometry(const Vec3Of<S>& d, const S& dist2, const S& ra, const S& rb) {
  ContactGeometryT<S> g;
  const S dist = lane_sqrt(dist2);
  g.normal = d / dist;
  g.overlap = (ra + rb) - dist;
  g.branch_a = ra - 0.5 * g.overlap;
  g.branch_b = rb - 0.5 * g.overlap;
  return g;
}

// Whether two spheres overlap: |x_B − x_A|² < (R_A + R_B)², the test of sphere_sphere_geometry.
[[gnu::always_inline]] inline bool spheres_overlap(double dist2, double ra, double rb) {
  const double rsum = ra + rb;
  return dist2 < rsum * rsum;
}

// Returns false if the spheres do not overlap.
[[gnu::always_inline]] inline bool sphere_sphere_geometry(const Vec3& xa, const Vec3& xb, double ra, double rb, ContactGeometry& g) {
  const Vec3 d = xb - xa;
  const double dist2 = d.squaredNorm();
  if (!spheres_overlap(dist2, ra, rb)) return false;
  g = overlapping_geometry<double>(d, dist2, ra, rb);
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

template <class S>
struct ContactPhysicsT {
  S kn;            // eq. 3
  S ks;            // eq. 3: ν_c·K_n
  S kr;            // eq. 6: β·K_s·R_A·R_B
  S tan_friction;  // eq. 4
  S moment_arm;    // eq. 7: η·(R_A + R_B)/2, so |M| ≤ moment_arm·|F_n|
  S ktw = S(0.0);        // a separate twisting spring: α_tw·K_s·R_A·R_B (Twist::spring only;
  S twist_arm = S(0.0);  // add_twisting_spring) and its limit η_tw·r: |M·n| ≤ twist_arm·|F_n|
};
using ContactPhysics = ContactPhysicsT<double>;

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
template <class S>
[[gnu::always_inline]] inline ContactPhysicsT<S> sphere_sphere_physics(const PairMaterial& m, const S& ra, const S& rb) {
  ContactPhysicsT<S> p;
  p.kn = normal_stiffness(m.young, ra, rb);
  p.ks = m.stiffness_ratio * p.kn;
  p.kr = m.rolling_stiffness * p.ks * ra * rb;
  p.tan_friction = S(m.tan_friction);
  p.moment_arm = m.min_rolling_radius ? m.rolling_limit * lane_min(ra, rb) : m.rolling_limit * 0.5 * (ra + rb);
  return p;
}

// The separate twisting spring's constants (Material::twisting_stiffness > 0), set apart from
// sphere_sphere_physics so that the other laws' contacts do not compute them.
template <class S>
[[gnu::always_inline]] inline void add_twisting_spring(const PairMaterial& m, const S& ra, const S& rb, ContactPhysicsT<S>& p) {
  p.ktw = m.twisting_stiffness * p.ks * ra * rb;
  p.twist_arm = m.twisting_limit * (m.min_rolling_radius ? lane_min(ra, rb) : 0.5 * (ra + rb));
}

// Energy held by the moment springs of a contact with normal n: |M|²/(2·K_r), or with a separate
// twisting spring the bending part's over K_r and the twist's (M·n)²/(2·K_tw).
template <class S>
[[gnu::always_inline]] inline S moment_spring_energy(const ContactPhysicsT<S>& p, const Vec3Of<S>& n, const Vec3Of<S>& moment) {
  const S t = moment.dot(n);
  return select(p.ktw > 0.0, (moment.squaredNorm() - t * t) / (2.0 * p.kr) + t * t / (2.0 * p.ktw),
                moment.squaredNorm() / (2.0 * p.kr));
}

// Rotates a vector by the unnormalised quaternion (w, u) whose squared norm is q2:
// v' = v + 2·(w·(u×v) + u×(u×v))/q2 — an exact rotation, no trigonometry.
template <class S>
[[gnu::always_inline]] inline Vec3Of<S> rotate_by(const S& w, const Vec3Of<S>& u, const S& q2, const Vec3Of<S>& v) {
  const Vec3Of<S> uv = u.cross(v);
  return v + (2.0 / q2) * (w * uv + u.cross(uv));
}

// Carries the stored shear force and moment with the contact frame (objectivity): the exact
// rotation taking the old normal onto the new one, followed by the pair's mean spin about the
// normal over the step, twist = ½·dt·(ω_A + ω_B)·n. A rotation keeps |F_s| and |M| exactly and
// keeps F_s in the new tangent plane.
template <class S>
[[gnu::always_inline]] inline void rotate_with_contact(const Vec3Of<S>& n_old, const Vec3Of<S>& n, const S& twist, Vec3Of<S>& shear,
                                                       Vec3Of<S>& moment) {
  // Tilt quaternion (1 + n_old·n, n_old × n) rotates n_old onto n by their angle; |q|² = 2(1 + c).
  const S wt = 1.0 + n_old.dot(n);
  const Vec3Of<S> ut = n_old.cross(n);
  // Twist quaternion (1, ½·twist·n); composed as twist ∘ tilt.
  const S h = 0.5 * twist;
  const S w = wt - h * n.dot(ut);
  const Vec3Of<S> u = ut + h * (wt * n + n.cross(ut));
  const S q2 = 2.0 * wt * (1.0 + h * h);
  shear = rotate_by<S>(w, u, q2, shear);
  moment = rotate_by<S>(w, u, q2, moment);
}

// Dissipation of one law evaluation, for the energy balance; booked only when the law is called
// with Book = true (the engine's energy bookkeeping), so a step without it does no such arithmetic.
template <class S>
struct LawDissipationT {
  S friction = S(0.0);  // Coulomb slip (plastic_work below) [J]
  S rolling = S(0.0);   // moment limit [J]
  S twisting = S(0.0);  // the separate twisting spring's limit (Twist::spring) [J], booked as rolling
};
using LawDissipation = LawDissipationT<double>;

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
template <class S>
[[gnu::always_inline]] inline S plastic_work(const S& k, const Vec3Of<S>& increment, const Vec3Of<S>& trial, const S& trial_norm,
                                             const S& limit) {
  const S along_before = trial_norm + k * trial.dot(increment) / trial_norm;
  return (trial_norm - limit) * (limit + along_before) / (2.0 * k);
}

// Eq. 1: F_n = K_n·U; no tension: F_n > 0 whenever the bodies overlap.
template <class S>
[[gnu::always_inline]] inline S normal_force(const ContactPhysicsT<S>& p, const ContactGeometryT<S>& g) { return p.kn * g.overlap; }

// Eqs. 2 and 4: the tangential spring. ΔF_s = K_s·ΔX_s, ΔX_s the tangential relative displacement
// of B over the step (`rel_velocity`·dt without its normal part), opposed by the force on B; then
// the Coulomb limit |F_s| ≤ tan μ·F_n, the trial force scaled back onto the cone.
template <bool Book = true, class S>
[[gnu::always_inline]] inline void shear_spring(const ContactPhysicsT<S>& p, const Vec3Of<S>& n, const S& fn, const Vec3Of<S>& rel_velocity,
                                                double dt, Vec3Of<S>& shear, LawDissipationT<S>& diss) {
  const Vec3Of<S> dxs = (rel_velocity - rel_velocity.dot(n) * n) * dt;
  shear -= p.ks * dxs;
  const S fs_max = fn * p.tan_friction;
  const S fs2 = shear.squaredNorm();
  const MaskOf<S> slides = fs2 > fs_max * fs_max;
  if constexpr (std::is_same_v<S, double>) {
    if (!slides) return;  // one contact: skip the square root (a select computes both sides)
  }
  const S fs = lane_sqrt(fs2);
  if constexpr (Book) diss.friction += select(slides, plastic_work<S>(p.ks, dxs, shear, fs, fs_max), S(0.0));
  shear *= select(slides, fs_max / fs, S(1.0));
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
template <class S, class VA, class VB, class WA, class WB>
[[gnu::always_inline]] inline Vec3Of<S> contact_velocity(const PairMaterial& m, const ContactGeometryT<S>& g, const S& ra, const S& rb,
                                                         const VA& va, const VB& vb, const WA& wa, const WB& wb) {
  if (m.yade_kinematics) [[unlikely]] {
    const S alpha = (ra + rb) / (ra + rb - g.overlap);
    return alpha * (vb - va) - (rb * wb + ra * wa).cross(g.normal);
  }
  return vb - va - (g.branch_b * wb + g.branch_a * wa).cross(g.normal);
}

// Eqs. 1, 2, 4, 5, 7 for a sphere pair. `rel_velocity` is the velocity of B's contact point
// relative to A's, `rel_spin` = ω_B − ω_A (both at t − dt/2, so ·dt they are exactly the last
// step's increments). Updates shear and moment (on B) and returns the normal force magnitude K_n·U.
template <class Law, bool Book = true, class S>
[[gnu::always_inline]] inline S apply_contact_law(const ContactPhysicsT<S>& p, const ContactGeometryT<S>& g, const Vec3Of<S>& rel_velocity,
                                                  const Vec3Of<S>& rel_spin, double dt, Vec3Of<S>& shear, Vec3Of<S>& moment,
                                                  LawDissipationT<S>& diss) {
  const Vec3Of<S>& n = g.normal;
  const S fn = normal_force(p, g);
  shear_spring<Book>(p, n, fn, rel_velocity, dt, shear, diss);
  // Eq. 5: ΔM = K_r·Δω, resisting B's rotation relative to A.
  Vec3Of<S> dtheta = rel_spin * dt;
  S twist(0.0);  // Twist::spring: the twisting moment M·n, kept apart from eq. 7's limit
  if constexpr (Law::twist != Twist::shared) {
    const S dtw = dtheta.dot(n);
    dtheta -= dtw * n;
    if constexpr (Law::twist == Twist::spring) {
      twist = moment.dot(n);
      moment -= twist * n;
      const S twist_before = twist;
      twist -= p.ktw * dtw;
      const S tw_max = p.twist_arm * fn;
      const MaskOf<S> over = lane_abs(twist) > tw_max;
      if constexpr (Book) {
        diss.twisting += select(over, (lane_abs(twist) - tw_max) * (tw_max + select(twist > 0.0, twist_before, -twist_before)) / (2.0 * p.ktw),
                                S(0.0));
      }
      twist = select(over, lane_copysign(tw_max, twist), twist);
    }
  }
  moment -= p.kr * dtheta;
  // Eq. 7: moment limit.
  const S m_max = p.moment_arm * fn;
  const S m2 = moment.squaredNorm();
  const MaskOf<S> over = m2 > m_max * m_max;
  const S mm = lane_sqrt(m2);
  if constexpr (Book) diss.rolling += select(over, plastic_work<S>(p.kr, dtheta, moment, mm, m_max), S(0.0));
  moment *= select(over, m_max / mm, S(1.0));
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
