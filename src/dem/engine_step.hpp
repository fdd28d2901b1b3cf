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
#include <type_traits>
#include <vector>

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

// The energy and displacement sums of one block of contacts or spheres. The blocks are fixed
// (kSumBlock items each, whatever the thread count) and summed in block order, so the tallies do
// not depend on the thread count either.
inline constexpr std::size_t kSumBlock = 256;
// The pair loop asks for sphere b's state this many pairs ahead (a's comes in order, the pairs
// being sorted by a; b's does not, and past L3 its misses stalled the loop: docs/performance.md,
// "Roofline"). Measured one thread: +8 % at 80 000 spheres, +17–19 % at 640 000, −1.5 to −2.4 % at
// 10 000 (in L3); 16, 32 and 64 pairs ahead gave the same within the noise.
inline constexpr std::size_t kPrefetchAhead = 32;
inline std::size_t sum_blocks(std::size_t items) { return (items + kSumBlock - 1) / kSumBlock; }

// Without the bookkeeping a block carries no tallies (an empty member): the per-step vector of
// blocks stays 8 bytes a block instead of 360.
template <bool TrackEnergy>
struct Engine::BlockSums {
  struct None {};
  [[no_unique_address]] std::conditional_t<TrackEnergy, EnergyTally, None> energy;
  double move2 = 0;
};

// After the forces and the integration: the largest displacement over the blocks, the walls'
// loads from their contacts in list order, the energy bookkeeping (step_tally_), the walls'
// motion, the clock and the neighbour lists.
template <bool TrackEnergy>
void Engine::finish_step(const std::vector<BlockSums<TrackEnergy>>& sums) {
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
// finish_step. The three loops stay in this one function: written as phases in functions of their
// own (whole loops, or the body of one contact), all inlined, the step took 3–5 % more
// instructions on the 10k bench (callgrind; docs/performance.md), the compiler keeping less in
// registers across the calls.
template <bool TrackEnergy, class Law>
void Engine::step_impl(bool finish) {
  const double dt = p_.dt;
  const double alpha = p_.damping;
  const Vec3 gravity = p_.gravity;
  const Eigen::Index n = static_cast<Eigen::Index>(s_.size());
  const std::size_t np = pairs_.size();
  const std::size_t nwp = wall_pairs_.size();
  const int nthreads = threads_;
  const bool planar = p_.planar;
  // Energy terms count for this engine's counted spheres (set_counted: a domain's own), a contact
  // with its sphere a: each term of a distributed run is then counted once, by one domain.
  [[maybe_unused]] const std::uint8_t* const counted = counted_.empty() ? nullptr : counted_.data();
  [[maybe_unused]] const auto counts = [counted](Eigen::Index i) { return !counted || counted[i]; };

  const std::size_t pair_blocks = sum_blocks(np), wall_blocks = sum_blocks(nwp);
  const std::size_t sphere_blocks = sum_blocks(static_cast<std::size_t>(n));
  using Sums = BlockSums<TrackEnergy>;
  std::vector<Sums> sums(pair_blocks + wall_blocks + sphere_blocks);
  Sums* const pair_sums = sums.data();
  Sums* const wall_sums = pair_sums + pair_blocks;
  Sums* const sphere_sums = wall_sums + wall_blocks;

  const Vec3Array& x = s_.position;
  const Vec3Array& v = s_.velocity;
  const Vec3Array& w = s_.angular_velocity;
  const Eigen::VectorXd& r = s_.radius;
  const PairMaterial mat(mat_);

  // One thread adds each contact's loads into the spheres as it goes: that is the canonical order
  // already (pairs in list order, then the walls), and it saves the loads' round trip through
  // memory (10–15 % of a one-thread step on the 10k bench, docs/performance.md). More threads
  // write the loads beside the contacts and each sphere gathers its own. Same bits either way
  // (dem.Threads/ThreadCount.*).
  const bool direct = nthreads == 1;
  if (direct) {
    s_.force.setZero();
    s_.torque.setZero();
  }
  Vec3Array& F = s_.force;
  Vec3Array& T = s_.torque;

#pragma omp parallel num_threads(nthreads)
  {
    // --- sphere–sphere contacts: each pair's loads into the spheres (direct) or pair_load_ ---
    // Per block, first which pairs touch (and the openings), then the touching ones kLanes at a
    // time in SIMD lanes (contact_law.hpp runs the same law on Lanes), each lane's results then
    // stored and added in pair order: the bits of a one-contact-at-a-time loop.
#pragma omp for schedule(static) nowait
    for (std::size_t blk = 0; blk < pair_blocks; ++blk) {
      Sums acc;
      std::int32_t touch[kSumBlock];
      int nt = 0;
      for (std::size_t k = blk * kSumBlock, end = std::min(np, k + kSumBlock); k < end; ++k) {
        const std::int32_t a = pairs_.pair[k].a, b = pairs_.pair[k].b;
        if (k + kPrefetchAhead < np) {
          const std::int32_t bf = pairs_.pair[k + kPrefetchAhead].b;
          __builtin_prefetch(x.col(bf).data());
          __builtin_prefetch(v.col(bf).data());
          __builtin_prefetch(w.col(bf).data());
          __builtin_prefetch(&r[bf]);
          if (direct) {  // else the loads go beside the contacts (pair_load_)
            __builtin_prefetch(F.col(bf).data(), 1);
            __builtin_prefetch(T.col(bf).data(), 1);
          }
        }
        if (spheres_overlap((x.col(b) - x.col(a)).squaredNorm(), r[a], r[b])) {
          touch[nt++] = static_cast<std::int32_t>(k);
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
          if (!direct) pair_load_.col(ck).setZero();  // apart: adds nothing (index_pairs zeroes new pairs')
          pairs_.touching[k] = 0;
        }
      }
      for (int t0 = 0; t0 < nt; t0 += kLanes) {
        // Lanes past the last touching pair repeat it; their results are not stored.
        const int count = std::min(kLanes, nt - t0);
        std::int32_t kk[kLanes], ia[kLanes], ib[kLanes];
        for (int l = 0; l < kLanes; ++l) {
          kk[l] = touch[t0 + std::min(l, count - 1)];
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
        for (int l = 0; l < count; ++l) {
          const auto ck = static_cast<Eigen::Index>(kk[l]);
          const std::int32_t a = ia[l], b = ib[l];
          pairs_.shear_force.col(ck) = lane(fs, l);
          pairs_.moment.col(ck) = lane(mom, l);
          pairs_.normal.col(ck) = lane(nrm, l);
          pairs_.touching[static_cast<std::size_t>(kk[l])] = 1;
          if (direct) {
            const Vec3 f = lane(f_on_b, l);
            F.col(b) += f;
            F.col(a) -= f;
            T.col(b) += lane(torque_b, l);
            T.col(a) -= lane(torque_a, l);
          } else {
            auto load = pair_load_.col(ck);
            load.segment<3>(0) = lane(torque_b, l);  // torque on b
            load.segment<3>(3) = lane(f_on_b, l);    // force on b (on a: minus it)
            load.segment<3>(6) = lane(torque_a, l);  // torque on a: minus this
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
      pair_sums[blk] = acc;
    }

    // --- sphere–wall contacts: the same law in the wall limit (contact_law.hpp: no moment) ---
#pragma omp for schedule(static) nowait
    for (std::size_t blk = 0; blk < wall_blocks; ++blk) {
      Sums acc;
      for (std::size_t k = blk * kSumBlock, end = std::min(nwp, k + kSumBlock); k < end; ++k) {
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
        if (direct) {
          F.col(i) += f;
          T.col(i) += load.segment<3>(3);
        }
        if constexpr (TrackEnergy) {
          if (counts(i)) acc.energy.elastic_normal.add(0.5 * fn * g.overlap);
        }
      }
      wall_sums[blk] = acc;
    }
#pragma omp barrier

    // --- each sphere's loads in partner-id order, damping and leapfrog integration ---
#pragma omp for schedule(static)
    for (std::size_t blk = 0; blk < sphere_blocks; ++blk) {
      Sums acc;
      for (Eigen::Index i = static_cast<Eigen::Index>(blk * kSumBlock),
                        end = std::min(n, i + static_cast<Eigen::Index>(kSumBlock));
           i < end; ++i) {
        const auto si = static_cast<std::size_t>(i);
        // Direct: the pair and wall loops added everything already. Else the gather below.
        Vec3 f = direct ? Vec3(F.col(i)) : Vec3::Zero(), tq = direct ? Vec3(T.col(i)) : Vec3::Zero();
        if (!direct) {
          for (auto j = index_.as_b_start[si]; j < index_.as_b_start[si + 1]; ++j) {  // partners a < i
            const auto load = pair_load_.col(static_cast<Eigen::Index>(index_.as_b[static_cast<std::size_t>(j)]));
            tq += load.template segment<3>(0);
            f += load.template segment<3>(3);
          }
          for (auto k = index_.as_a_start[si]; k < index_.as_a_start[si + 1]; ++k) {  // partners b > i
            const auto load = pair_load_.col(static_cast<Eigen::Index>(k));
            f -= load.template segment<3>(3);
            tq -= load.template segment<3>(6);
          }
          for (auto j = index_.wall_start[si]; j < index_.wall_start[si + 1]; ++j) {  // walls in wall order
            const auto load = wall_load_.col(static_cast<Eigen::Index>(index_.wall[static_cast<std::size_t>(j)]));
            f += load.template segment<3>(0);
            tq += load.template segment<3>(3);
          }
        }
        s_.force.col(i) = f;
        s_.torque.col(i) = tq;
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
      sphere_sums[blk] = acc;
    }
  }

  if constexpr (TrackEnergy) {
    step_tally_ = EnergyTally();
    for (const auto& a : sums) step_tally_ += a.energy;
  }
  if (finish) finish_step<TrackEnergy>(sums);
}

}  // namespace gh::dem
