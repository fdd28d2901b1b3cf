#pragma once
// The time step's templates, Engine::step_impl and finish_step (with what they use), for the
// translation units that instantiate them: engine.cpp (Twist::shared, the paper's law, and
// Twist::none) and engine_twist_spring.cpp (Twist::spring). Include it in those only.
//
// Why two units: GCC's inlining budget is one per translation unit (--param inline-unit-growth,
// 40 % by default), shared by all the step's instantiations in it. With Twist::spring's two beside
// the other four, it ran out in the paper law's step too: Eigen's assignments of rotate_by were
// called instead of inlined and the rest compiled worse, +4.6 % instructions on the 10k bench and
// +21 % with energy tracking (docs/performance.md, "The twisting spring's instantiations"). A new
// law option's instantiations get a unit of their own the same way.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <type_traits>
#include <vector>

#include <omp.h>

#include "dem/engine.hpp"

namespace gh::dem {

namespace step_detail {

inline double sign(double v) { return (v > 0.0) - (v < 0.0); }

// Eq. 8 on one 3-vector: f_k − α·sgn(v_k)·|f_k| with v the velocity predicted at time t.
// Returns the damped force; adds α·|f_k|·sgn(v_k)·v̄_k·dt to `dissipated` via the caller.
inline Vec3 cundall_damp(const Vec3& f, const Vec3& v_predicted, double alpha) {
  Vec3 out;
  for (int k = 0; k < 3; ++k) out[k] = f[k] - alpha * sign(v_predicted[k]) * std::abs(f[k]);
  return out;
}

}  // namespace step_detail

// The pair loop works in blocks of kPairBlock candidates: which touch first, then the touching
// ones in lanes.
inline constexpr std::size_t kPairBlock = 256;
// The pair loop asks for sphere b's state this many pairs ahead (a's comes in order, the pairs
// being sorted by a; b's does not, and past L3 its misses stalled the loop: docs/performance.md,
// "Roofline"). Measured one thread: +8 % at 80 000 spheres, +17–19 % at 640 000, −1.5 to −2.4 % at
// 10 000 (in L3); 16, 32 and 64 pairs ahead gave the same within the noise.
inline constexpr std::size_t kPrefetchAhead = 32;

// The energy and displacement sums of one share of a step's work (a range's, or a share of the
// cross pairs): exact sums and a maximum, so how the work is shared does not change them. Without
// the bookkeeping a share carries no tallies (an empty member).
template <bool TrackEnergy>
struct Engine::ShareSums {
  struct None {};
  [[no_unique_address]] std::conditional_t<TrackEnergy, EnergyTally, None> energy;
  double move2 = 0;
};

// After the forces and the integration: the largest displacement over the shares, the walls'
// loads from their contacts in list order, the energy bookkeeping (step_tally_), the walls'
// motion, the clock and the neighbour lists.
template <bool TrackEnergy>
void Engine::finish_step(const std::vector<ShareSums<TrackEnergy>>& sums) {
  double move2 = 0.0;
  for (const auto& a : sums) move2 = std::max(move2, a.move2);
  for (Wall& wall : walls_) {
    wall.force.setZero();
    wall.moment.setZero();
    wall.stiffness = 0.0;
  }
  // The list is sorted by wall: each wall's contacts are one run, added in sphere order.
  std::size_t k = 0;
  const std::size_t nwp = wall_pairs_.size();
  while (k < nwp) {
    const std::int32_t wi = wall_pairs_.pair[k].wall;
    Vec3 force = Vec3::Zero(), moment = Vec3::Zero();
    double stiffness = 0.0;
    for (; k < nwp && wall_pairs_.pair[k].wall == wi; ++k) {
      if (!wall_pairs_.touching[k]) continue;
      const auto load = wall_load_.col(static_cast<Eigen::Index>(k));
      force -= load.segment<3>(0);
      moment -= load.segment<3>(6);
      stiffness += load[9];
    }
    Wall& wall = walls_[static_cast<std::size_t>(wi)];
    wall.force += force;
    wall.moment += moment;
    wall.stiffness += stiffness;
  }
  for (Wall& wall : walls_) wall.normal_force = -wall.side * wall.force[wall.axis];
  if constexpr (TrackEnergy) book_step_energy(step_tally_);
  update_walls();
  time_ += p_.dt;
  ++steps_;

  max_move2_ = move2;
  update_neighbours();
}

// One step: the contacts' forces and the integration in one OpenMP region (below), then
// finish_step. Thread t owns the spheres of ranges_ t (engine.hpp says how the loads then add up
// in the one-thread order): first every thread computes a share of the cross pairs, whose loads
// wait in cross_load_; then, after the one barrier of the step, each range zeroes its spheres'
// loads, adds its incoming cross loads, runs its own pairs adding their loads directly, adds its
// outgoing cross loads, runs its spheres' walls and integrates its spheres. The range reads and
// writes only its own spheres from the barrier on, so its integration needs no other wait. With
// one thread there are no cross pairs, and this is the direct one-pass loop. (The loops stay in
// this one function: written as functions of their own, the step took 3–5 % more instructions on
// the 10k bench, callgrind, docs/performance.md. `flatten` inlines every call in it whatever
// GCC's per-unit budget says: without it the cross pass's extra code left Eigen's small
// assignments and the lanes' gathers called, 3.4 % more instructions and 6 % slower on one thread.)
template <bool TrackEnergy, class Law>
__attribute__((flatten)) void Engine::step_impl(bool finish) {
  const double dt = p_.dt;
  const double alpha = p_.damping;
  const Vec3 gravity = p_.gravity;
  const int nthreads = threads_;
  const bool planar = p_.planar;
  // Energy terms count for this engine's counted spheres (set_counted: a domain's own), a contact
  // with its sphere a: each term of a distributed run is then counted once, by one domain.
  [[maybe_unused]] const std::uint8_t* const counted = counted_.empty() ? nullptr : counted_.data();
  [[maybe_unused]] const auto counts = [counted](Eigen::Index i) { return !counted || counted[i]; };

  const ThreadRanges& rg = ranges_;
  const std::size_t ranges = rg.sphere.size() - 1, ncross = rg.cross.size();
  using Sums = ShareSums<TrackEnergy>;
  // Share c of the cross pairs: sums[c]; range t: sums[ranges + t] (exact sums and a maximum:
  // the grouping does not change them).
  std::vector<Sums> sums(2 * ranges);

  const Vec3Array& x = s_.position;
  const Vec3Array& v = s_.velocity;
  const Vec3Array& w = s_.angular_velocity;
  const Eigen::VectorXd& r = s_.radius;
  const PairMaterial mat(mat_);
  Vec3Array& F = s_.force;
  Vec3Array& T = s_.torque;

#pragma omp parallel num_threads(nthreads)
  {
    const auto tid = static_cast<std::size_t>(omp_get_thread_num());
    const auto nthr = static_cast<std::size_t>(omp_get_num_threads());  // may be fewer than asked
    // Two passes over this thread's shares: the cross pairs in `ranges` shares (their loads into
    // cross_load_), then, after the step's one barrier, its ranges. One pair loop serves both:
    // written twice, GCC inlined less of both (the step 3–10 % slower).
    for (int pass = 0; pass < 2; ++pass) {
      const bool cross_pass = pass == 0;
      if (!cross_pass && ncross > 0) {
#pragma omp barrier
      }
      for (std::size_t t = tid; t < ranges; t += nthr) {
        // The pass's candidates: list indices index[0 .. count) (the cross share), or first + i.
        const std::int32_t lo = rg.sphere[t], hi = rg.sphere[t + 1];
        const std::size_t c0 = ncross * t / ranges;
        const std::uint32_t* const index = cross_pass ? rg.cross.data() + c0 : nullptr;
        const std::size_t first = cross_pass ? 0 : rg.pair[t];
        const std::size_t count = cross_pass ? ncross * (t + 1) / ranges - c0 : rg.pair[t + 1] - first;
        const std::int32_t skip_from = cross_pass ? std::numeric_limits<std::int32_t>::max() : hi;
        if (!cross_pass) {
          F.middleCols(lo, hi - lo).setZero();
          T.middleCols(lo, hi - lo).setZero();
          // --- its spheres as b of cross pairs: partners in lower ranges, before any other load ---
          for (std::size_t j = rg.in_start[t]; j < rg.in_start[t + 1]; ++j) {
            const std::size_t c = rg.in[j], k = rg.cross[c];
            if (!pairs_.touching[k]) continue;
            const auto load = cross_load_.col(static_cast<Eigen::Index>(c));
            const std::int32_t b = pairs_.pair[k].b;
            F.col(b) += load.template segment<3>(3);
            T.col(b) += load.template segment<3>(0);
          }
        }
        // --- sphere–sphere contacts: per block, first which pairs touch (and the openings), then
        // the touching ones kLanes at a time in SIMD lanes (contact_law.hpp runs the same law on
        // Lanes), each lane's history and loads then stored or added in pair order: the bits of a
        // one-contact-at-a-time loop. Its own pairs' loads are added as they come. ---
        // (Each share's sums are kept in a local and stored once: sums' elements share cache lines.)
        Sums acc;
        for (std::size_t i0 = 0; i0 < count; i0 += kPairBlock) {
          std::int32_t touch[kPairBlock];
          std::uint32_t item[kPairBlock];
          int nt = 0;
          for (std::size_t i = i0, end = std::min(count, i0 + kPairBlock); i < end; ++i) {
            const std::size_t k = index ? index[i] : first + i;
            const std::int32_t a = pairs_.pair[k].a, b = pairs_.pair[k].b;
            if (i + kPrefetchAhead < count) {
              const std::size_t kf = index ? index[i + kPrefetchAhead] : first + i + kPrefetchAhead;
              const std::int32_t bf = pairs_.pair[kf].b;
              __builtin_prefetch(x.col(bf).data());
              __builtin_prefetch(v.col(bf).data());
              __builtin_prefetch(w.col(bf).data());
              __builtin_prefetch(&r[bf]);
              if (!cross_pass) {
                __builtin_prefetch(F.col(bf).data(), 1);
                __builtin_prefetch(T.col(bf).data(), 1);
              }
            }
            if (b >= skip_from) continue;  // a cross pair, in the first pass
            if (spheres_overlap((x.col(b) - x.col(a)).squaredNorm(), r[a], r[b])) {
              touch[nt] = static_cast<std::int32_t>(k);
              item[nt++] = static_cast<std::uint32_t>(i);
              continue;
            }
            if (pairs_.touching[k]) {
              // Opening: whatever the springs still hold is released (it is tiny, since the limits
              // shrink with F_n to zero before the spheres separate).
              const auto ck = static_cast<Eigen::Index>(k);
              if constexpr (TrackEnergy) {
                if (counts(a)) {
                  ContactPhysics ph = sphere_sphere_physics(mat, r[a], r[b]);
                  if constexpr (Law::twist == Twist::spring) add_twisting_spring(mat, r[a], r[b], ph);
                  acc.energy.opening.add(pairs_.shear_force.col(ck).squaredNorm() / (2.0 * ph.ks) +
                                         moment_spring_energy(ph, Vec3(pairs_.normal.col(ck)), Vec3(pairs_.moment.col(ck))));
                }
              }
              pairs_.shear_force.col(ck).setZero();
              pairs_.moment.col(ck).setZero();
              pairs_.touching[k] = 0;  // apart: adds nothing
            }
          }
          for (int t0 = 0; t0 < nt; t0 += kLanes) {
            // Lanes past the last touching pair repeat it; their results are not stored.
            const int count_l = std::min(kLanes, nt - t0);
            std::int32_t kk[kLanes], ia[kLanes], ib[kLanes];
            for (int l = 0; l < kLanes; ++l) {
              kk[l] = touch[t0 + std::min(l, count_l - 1)];
              ia[l] = pairs_.pair[static_cast<std::size_t>(kk[l])].a;
              ib[l] = pairs_.pair[static_cast<std::size_t>(kk[l])].b;
            }
            const Lanes ra = gather_scalar(r, ia), rb = gather_scalar(r, ib);
            const Vec3L d = gather(x, ib) - gather(x, ia);
            const ContactGeometryT<Lanes> g = overlapping_geometry<Lanes>(d, d.squaredNorm(), ra, rb);
            ContactPhysicsT<Lanes> ph = sphere_sphere_physics(mat, ra, rb);
            if constexpr (Law::twist == Twist::spring) add_twisting_spring(mat, ra, rb, ph);
            const Vec3L& nrm = g.normal;
            const Vec3L wa = gather(w, ia), wb = gather(w, ib);
            // A contact touching since the last step carries its springs with the contact frame; a
            // new one starts from zero (select: its stored normal is not used).
            const LaneMask held = Lanes([&](auto l) { return pairs_.touching[static_cast<std::size_t>(kk[l])] ? 1.0 : 0.0; }) != 0.0;
            Vec3L fs = gather(pairs_.shear_force, kk), mom = gather(pairs_.moment, kk);
            rotate_with_contact<Lanes>(gather(pairs_.normal, kk), nrm, 0.5 * dt * (wa + wb).dot(nrm), fs, mom);
            fs = select(held, fs, Vec3L::Zero());
            mom = select(held, mom, Vec3L::Zero());
            // Velocity of B's contact point relative to A's (v_B + ω_B×c_B − v_A − ω_A×c_A by default).
            const Vec3L rel_v = contact_velocity(mat, g, ra, rb, gather(v, ia), gather(v, ib), wa, wb);
            LawDissipationT<Lanes> diss;
            const Lanes fn = apply_contact_law<Law, TrackEnergy>(ph, g, rel_v, wb - wa, dt, fs, mom, diss);
            const Vec3L n_x_fs = nrm.cross(fs);
            const Vec3L f_on_b = fn * nrm + fs;
            const Vec3L torque_b = mom - g.branch_b * n_x_fs;  // c_B × F_s + M, c_B = −(R_B − U/2)·n
            const Vec3L torque_a = mom + g.branch_a * n_x_fs;  // minus c_A × (−F_s) − M
            Lanes e_normal(0.0), e_shear(0.0), e_rolling(0.0);
            if constexpr (TrackEnergy) {
              e_normal = 0.5 * fn * g.overlap;
              e_shear = fs.squaredNorm() / (2.0 * ph.ks);
              e_rolling = moment_spring_energy(ph, nrm, mom);
            }
            for (int l = 0; l < count_l; ++l) {
              const auto ck = static_cast<Eigen::Index>(kk[l]);
              const std::int32_t a = ia[l], b = ib[l];
              pairs_.shear_force.col(ck) = lane(fs, l);
              pairs_.moment.col(ck) = lane(mom, l);
              pairs_.normal.col(ck) = lane(nrm, l);
              pairs_.touching[static_cast<std::size_t>(kk[l])] = 1;
              if (cross_pass) {
                auto load = cross_load_.col(static_cast<Eigen::Index>(c0 + item[t0 + l]));
                load.template segment<3>(0) = lane(torque_b, l);
                load.template segment<3>(3) = lane(f_on_b, l);
                load.template segment<3>(6) = lane(torque_a, l);
              } else {
                const Vec3 f = lane(f_on_b, l);
                F.col(b) += f;
                F.col(a) -= f;
                T.col(b) += lane(torque_b, l);
                T.col(a) -= lane(torque_a, l);
              }
              if constexpr (TrackEnergy) {
                if (counts(a)) {
                  EnergyTally& e = acc.energy;
                  e.elastic_normal.add(e_normal[l]);
                  e.elastic_shear.add(e_shear[l]);
                  e.elastic_rolling.add(e_rolling[l]);
                  e.friction.add(diss.friction[l]);
                  e.rolling.add(diss.twisting[l]);
                  e.rolling.add(diss.rolling[l]);
                }
              }
            }
          }
        }
        if (cross_pass) {
          sums[t] = acc;
          continue;
        }

        // --- its spheres as a of cross pairs: partners in higher ranges, the last of its pairs ---
        for (std::size_t c = rg.cross_out[t]; c < rg.cross_out[t + 1]; ++c) {
          const std::size_t k = rg.cross[c];
          if (!pairs_.touching[k]) continue;
          const auto load = cross_load_.col(static_cast<Eigen::Index>(c));
          const std::int32_t a = pairs_.pair[k].a;
          F.col(a) -= load.template segment<3>(3);
          T.col(a) -= load.template segment<3>(6);
        }

        // --- its sphere–wall contacts: the same law in the wall limit (contact_law.hpp: no moment) ---
        for (std::size_t j = rg.wall_start[t]; j < rg.wall_start[t + 1]; ++j) {
          const std::size_t k = rg.wall[j];
          const std::int32_t i = wall_pairs_.pair[k].sphere, wi = wall_pairs_.pair[k].wall;
          const auto ck = static_cast<Eigen::Index>(k);
          const Wall& wall = walls_[static_cast<std::size_t>(wi)];
          ContactGeometry g;
          if (!sphere_wall_geometry(wall, x.col(i), r[i], g)) {
            if (wall_pairs_.touching[k]) {
              if constexpr (TrackEnergy) {
                const ContactPhysics ph = sphere_wall_physics(wall.material, r[i]);
                if (ph.ks > 0 && counts(i)) acc.energy.opening.add(wall_pairs_.shear_force.col(ck).squaredNorm() / (2.0 * ph.ks));
              }
              wall_pairs_.shear_force.col(ck).setZero();
              wall_load_.col(ck).setZero();
              wall_pairs_.touching[k] = 0;
            }
            continue;
          }
          const ContactPhysics ph = sphere_wall_physics(wall.material, r[i]);
          const Vec3& nrm = g.normal;  // wall → sphere
          const double fn = normal_force(ph, g);
          Vec3 f = fn * nrm;
          const bool was_touching = wall_pairs_.touching[k];
          wall_pairs_.touching[k] = 1;
          auto load = wall_load_.col(ck);
          if (ph.tan_friction > 0.0) {
            // The shear spring as for pairs: the wall is body A (fixed orientation, moving with its
            // velocity), the sphere body B with branch c = −(R − U/2)·n; it turns with the sphere's
            // spin about n.
            Vec3 fs = was_touching ? Vec3(wall_pairs_.shear_force.col(ck)) : Vec3::Zero();
            Vec3 no_moment = Vec3::Zero();
            if (was_touching) rotate_with_contact(nrm, nrm, 0.5 * dt * w.col(i).dot(nrm), fs, no_moment);
            Vec3 wall_v = Vec3::Zero();
            wall_v[wall.axis] = wall.velocity;
            const Vec3 rel_v = v.col(i) - g.branch_b * w.col(i).cross(nrm) - wall_v;
            LawDissipation diss;
            shear_spring<TrackEnergy>(ph, nrm, fn, rel_v, dt, fs, diss);
            wall_pairs_.shear_force.col(ck) = fs;
            f += fs;
            load.segment<3>(3) = -(g.branch_b * nrm.cross(fs));  // torque on the sphere
            if constexpr (TrackEnergy) {
              if (counts(i)) {
                acc.energy.elastic_shear.add(fs.squaredNorm() / (2.0 * ph.ks));
                acc.energy.friction.add(diss.friction);
              }
            }
          } else {
            load.segment<3>(3).setZero();
          }
          load.segment<3>(0) = f;
          load.segment<3>(6) = (x.col(i) - g.branch_b * nrm).cross(f);  // at the contact point
          load[9] = ph.kn;
          F.col(i) += f;
          T.col(i) += load.segment<3>(3);
          if constexpr (TrackEnergy) {
            if (counts(i)) acc.energy.elastic_normal.add(0.5 * fn * g.overlap);
          }
        }

        // --- its spheres: damping and leapfrog integration ---
        for (Eigen::Index i = lo; i < hi; ++i) {
          const Vec3 f = F.col(i), tq = T.col(i);
          const double m = s_.mass[i], inertia = s_.inertia[i];
          const Vec3 v_old = s_.velocity.col(i), w_old = s_.angular_velocity.col(i);
          Vec3 v_new = v_old, w_new = w_old;
          if (s_.driven[static_cast<std::size_t>(i)]) {
            if constexpr (TrackEnergy) {
              if (counts(i)) acc.energy.driven.add(-(f.dot(v_old) + tq.dot(w_old)) * dt);  // work of the driver
            }
          } else {
            const Vec3 f_total = f + m * gravity + s_.external_force.col(i);
            const Vec3 t_total = tq + s_.external_torque.col(i);
            Vec3 f_damped = step_detail::cundall_damp(f_total, v_old + (0.5 * dt / m) * f_total, alpha);
            Vec3 t_damped = step_detail::cundall_damp(t_total, w_old + (0.5 * dt / inertia) * t_total, alpha);
            if (planar) {
              // The plane's reaction cancels what would move the sphere out of it (it does no work:
              // v_z = ω_x = ω_y = 0, so the damping and work sums below are unchanged by it).
              f_damped[2] = 0.0;
              t_damped[0] = t_damped[1] = 0.0;
            }
            v_new += (dt / m) * f_damped;
            w_new += (dt / inertia) * t_damped;
            if constexpr (TrackEnergy) {
              if (counts(i)) {
                // Leapfrog's exact kinetic energy change over the step is F·v̄·dt with v̄ the mean
                // of the two half-step velocities, so every force's work is taken with v̄.
                const Vec3 vbar = 0.5 * (v_old + v_new), wbar = 0.5 * (w_old + w_new);
                EnergyTally& e = acc.energy;
                e.kinetic_t.add(0.5 * m * vbar.squaredNorm());
                e.kinetic_r.add(0.5 * inertia * wbar.squaredNorm());
                e.damping.add(((f_total - f_damped).dot(vbar) + (t_total - t_damped).dot(wbar)) * dt);
                e.gravity.add(m * gravity.dot(vbar) * dt);
                e.driven.add((s_.external_force.col(i).dot(vbar) + s_.external_torque.col(i).dot(wbar)) * dt);
              }
            }
          }
          s_.velocity.col(i) = v_new;
          s_.angular_velocity.col(i) = w_new;
          s_.position.col(i) += dt * v_new;
          const Vec3 dphi = dt * w_new;
          s_.rotation.col(i) += dphi;
          // Orientation: q ← (1, ½·dφ) ⊗ q (ω is in the world frame), renormalised by one Newton step
          // for 1/|q| about 1: |q|² − 1 = |½·dφ|² ≈ 1e-12, so the error left is of order 1e-24.
          const Eigen::Vector4d q = s_.orientation.col(i);
          const Vec3 h = 0.5 * dphi;
          Eigen::Vector4d qn;
          qn[0] = q[0] - h.dot(q.tail<3>());
          qn.tail<3>() = q[0] * h + q.tail<3>() + h.cross(Vec3(q.tail<3>()));
          s_.orientation.col(i) = qn * (1.5 - 0.5 * qn.squaredNorm());
          acc.move2 = std::max(acc.move2, (s_.position.col(i) - built_at_.col(i)).squaredNorm());
        }
        sums[ranges + t] = acc;
      }
    }
  }

  if constexpr (TrackEnergy) {
    step_tally_ = EnergyTally();
    for (const auto& a : sums) step_tally_ += a.energy;
  }
  if (finish) finish_step<TrackEnergy>(sums);
}

}  // namespace gh::dem
