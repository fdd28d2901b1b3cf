#include "dem/mpi_domain.hpp"

#include <algorithm>
#include <array>
#include <cstdlib>
#include <numeric>
#include <stdexcept>

namespace gh::dem {

namespace {

// A sphere's motion (domain::copy_motion's fields) as 22 doubles.
constexpr int kMotion = 22;

void pack_motion(const Spheres& s, Eigen::Index i, std::vector<double>& out) {
  for (int k = 0; k < 3; ++k) out.push_back(s.position(k, i));
  for (int k = 0; k < 3; ++k) out.push_back(s.velocity(k, i));
  for (int k = 0; k < 3; ++k) out.push_back(s.angular_velocity(k, i));
  for (int k = 0; k < 4; ++k) out.push_back(s.orientation(k, i));
  for (int k = 0; k < 3; ++k) out.push_back(s.rotation(k, i));
  for (int k = 0; k < 3; ++k) out.push_back(s.force(k, i));
  for (int k = 0; k < 3; ++k) out.push_back(s.torque(k, i));
}

const double* unpack_motion(const double* p, Spheres& s, Eigen::Index i) {
  for (int k = 0; k < 3; ++k) s.position(k, i) = *p++;
  for (int k = 0; k < 3; ++k) s.velocity(k, i) = *p++;
  for (int k = 0; k < 3; ++k) s.angular_velocity(k, i) = *p++;
  for (int k = 0; k < 4; ++k) s.orientation(k, i) = *p++;
  for (int k = 0; k < 3; ++k) s.rotation(k, i) = *p++;
  for (int k = 0; k < 3; ++k) s.force(k, i) = *p++;
  for (int k = 0; k < 3; ++k) s.torque(k, i) = *p++;
  return p;
}

void put(std::vector<double>& out, const Vec3& v) { out.insert(out.end(), {v[0], v[1], v[2]}); }
Vec3 take(const double*& p) {
  const Vec3 v(p[0], p[1], p[2]);
  p += 3;
  return v;
}

void check(int code, const char* what) {
  if (code != MPI_SUCCESS) throw std::runtime_error(std::string("MpiDomain: ") + what + " failed");
}

// Every rank's `mine` concatenated in rank order into `all`, on every rank (doubles carry the
// indices too: they are exact up to 2^53). `all` keeps its memory from call to call: the state's
// gathers (every few steps behind a membrane) would otherwise fault in fresh pages each time
// (measured: 14 % of a 10^6-sphere run's time in the kernel zeroing them).
// Every rank's `mine` into `all`, in rank order: on every rank, or (`root_only`) on rank 0 alone
// (`all` empty on the others).
void collect_doubles(const std::vector<double>& mine, MPI_Comm comm, int size, std::vector<double>& all, bool root_only) {
  const int n = static_cast<int>(mine.size());
  std::vector<int> counts(static_cast<std::size_t>(size)), offsets(static_cast<std::size_t>(size));
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  if (root_only)
    check(MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, comm), "MPI_Gather");
  else
    check(MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, comm), "MPI_Allgather");
  std::exclusive_scan(counts.begin(), counts.end(), offsets.begin(), 0);
  all.resize(root_only && rank != 0 ? 0 : static_cast<std::size_t>(offsets.back() + counts.back()));
  if (root_only)
    check(MPI_Gatherv(mine.data(), n, MPI_DOUBLE, all.data(), counts.data(), offsets.data(), MPI_DOUBLE, 0, comm), "MPI_Gatherv");
  else
    check(MPI_Allgatherv(mine.data(), n, MPI_DOUBLE, all.data(), counts.data(), offsets.data(), MPI_DOUBLE, comm),
          "MPI_Allgatherv");
}

void allgather_doubles(const std::vector<double>& mine, MPI_Comm comm, int size, std::vector<double>& all) {
  collect_doubles(mine, comm, size, all, false);
}
void gather_doubles(const std::vector<double>& mine, MPI_Comm comm, int size, std::vector<double>& all) {
  collect_doubles(mine, comm, size, all, true);
}

// A touching contact's history as numbers: a tag (0: two spheres, 1: a sphere and a wall), the two
// indices, then its springs; take_contacts appends what put_contact wrote to `h`.
void put_contact(std::vector<double>& o, const domain::Histories::Pair& c) {
  o.insert(o.end(), {0.0, static_cast<double>(c.a), static_cast<double>(c.b)});
  put(o, c.shear);
  put(o, c.moment);
  put(o, c.normal);
}
void put_contact(std::vector<double>& o, const domain::Histories::WallPair& c) {
  o.insert(o.end(), {1.0, static_cast<double>(c.sphere), static_cast<double>(c.wall)});
  put(o, c.shear);
}
void take_contacts(const std::vector<double>& in, domain::Histories& h) {
  for (const double* c = in.data(); c < in.data() + in.size();) {
    if (*c++ == 0.0) {
      domain::Histories::Pair pr;
      pr.a = static_cast<std::int32_t>(*c++);
      pr.b = static_cast<std::int32_t>(*c++);
      pr.shear = take(c);
      pr.moment = take(c);
      pr.normal = take(c);
      h.pairs.push_back(pr);
    } else {
      domain::Histories::WallPair wp;
      wp.sphere = static_cast<std::int32_t>(*c++);
      wp.wall = static_cast<std::int32_t>(*c++);
      wp.shear = take(c);
      h.walls.push_back(wp);
    }
  }
}

// out[q] to rank q, for every q; returns what every rank sent to this one, in rank order (two
// all-to-alls: the counts, then the numbers).
std::vector<double> exchange_doubles(const std::vector<std::vector<double>>& out, MPI_Comm comm) {
  const std::size_t n = out.size();
  std::vector<int> send_counts(n), send_offsets(n), recv_counts(n), recv_offsets(n);
  std::vector<double> packed;
  for (std::size_t q = 0; q < n; ++q) {
    send_offsets[q] = static_cast<int>(packed.size());
    packed.insert(packed.end(), out[q].begin(), out[q].end());
    send_counts[q] = static_cast<int>(out[q].size());
  }
  check(MPI_Alltoall(send_counts.data(), 1, MPI_INT, recv_counts.data(), 1, MPI_INT, comm), "MPI_Alltoall");
  std::exclusive_scan(recv_counts.begin(), recv_counts.end(), recv_offsets.begin(), 0);
  std::vector<double> in(static_cast<std::size_t>(recv_offsets.back() + recv_counts.back()));
  check(MPI_Alltoallv(packed.data(), send_counts.data(), send_offsets.data(), MPI_DOUBLE, in.data(), recv_counts.data(),
                      recv_offsets.data(), MPI_DOUBLE, comm),
        "MPI_Alltoallv");
  return in;
}

}  // namespace

MpiDomain::MpiDomain(const Engine& whole, MPI_Comm comm, double margin)
    : comm_(comm), material_(whole.material()), params_(whole.params()), layout_(whole.spheres()),
      margin_(margin > 0 ? margin : domain::ghost_margin(whole.spheres(), whole.params().skin)) {
  check(MPI_Comm_rank(comm_, &rank_), "MPI_Comm_rank");
  check(MPI_Comm_size(comm_, &size_), "MPI_Comm_size");
  build(layout_, domain::histories_of(whole), whole.walls(), whole.time(), whole.step_count(), whole.energy());
}

MpiDomain::~MpiDomain() {
  int finalised = 0;
  MPI_Finalized(&finalised);
  if (finalised) return;
  if (neighbours_ != MPI_COMM_NULL) MPI_Comm_free(&neighbours_);
  if (exact_sum_op_ != MPI_OP_NULL) MPI_Op_free(&exact_sum_op_);
  if (exact_sum_type_ != MPI_DATATYPE_NULL) MPI_Type_free(&exact_sum_type_);
}

void MpiDomain::build(const Spheres& all, domain::Histories h, const std::vector<Wall>& walls, double time,
                      std::int64_t steps, const Energy& energy, const Decomposition* bricks) {
  h.sort_unique();
  const double range = domain::interaction_range(all, params_.skin);
  range_ = range;
  decomposition_ = bricks ? *bricks : domain::decompose(all, size_, range, h);  // the same bricks on every rank
  part_ = std::make_unique<domain::Part>(
      domain::make_part(all, decomposition_, rank_, range + margin_, h, walls, time, steps, energy, material_, params_));
  const domain::Part& p = *part_;
  // What each rank needs of ours, and what we need of each: both in whole-run order.
  send_.assign(static_cast<std::size_t>(size_), {});
  recv_.assign(static_cast<std::size_t>(size_), {});
  auto local_of = [&](std::int32_t g) {
    return static_cast<std::int32_t>(std::lower_bound(p.global.begin(), p.global.end(), g) - p.global.begin());
  };
  for (std::size_t l = 0; l < p.global.size(); ++l)
    if (!p.own[l]) recv_[static_cast<std::size_t>(decomposition_.owner_of(all.position.col(p.global[l])))].push_back(static_cast<std::int32_t>(l));
  ghost_doubles_sent_ = 0;
  for (int q = 0; q < size_; ++q) {
    if (q == rank_) continue;
    for (const std::int32_t g : ghosts_of(decomposition_, q, all.position, range + margin_))
      if (decomposition_.owner_of(all.position.col(g)) == rank_) send_[static_cast<std::size_t>(q)].push_back(local_of(g));
    ghost_doubles_sent_ += send_[static_cast<std::size_t>(q)].size() * kMotion;
  }
  // Both sides derive the lists from the same state and bricks, so q is among our destinations
  // exactly when we are among q's sources.
  send_to_.clear();
  recv_from_.clear();
  for (int q = 0; q < size_; ++q) {
    if (!send_[static_cast<std::size_t>(q)].empty()) send_to_.push_back(q);
    if (!recv_[static_cast<std::size_t>(q)].empty()) recv_from_.push_back(q);
  }
  if (neighbours_ != MPI_COMM_NULL) MPI_Comm_free(&neighbours_);
  check(MPI_Dist_graph_create_adjacent(comm_, static_cast<int>(recv_from_.size()), recv_from_.data(), MPI_UNWEIGHTED,
                                       static_cast<int>(send_to_.size()), send_to_.data(), MPI_UNWEIGHTED, MPI_INFO_NULL, 0,
                                       &neighbours_),
        "MPI_Dist_graph_create_adjacent");
  built_at_ = all.position;
  steps_since_build_ = 0;
}

void MpiDomain::step() {
  domain::Part& p = *part_;
  if (size_ == 1 && rebuild_every_ == 0) {
    // One rank holds every sphere and no ghost: its engine's own step is the same sums (the
    // canonical orders) without the domain's round trips (measured: 0.93 of one process with them).
    p.engine.step();
    return;
  }
  p.engine.step_motion();
  if (params_.track_energy) book_step_energy();
  // The walls' loads: every rank's own contacts, (wall, sphere, force, moment, stiffness) each.
  std::vector<double> mine;
  for (const domain::WallLoad& l : domain::own_wall_loads(p)) {
    mine.insert(mine.end(), {static_cast<double>(l.wall), static_cast<double>(l.sphere)});
    put(mine, l.force);
    put(mine, l.moment);
    mine.push_back(l.stiffness);
  }
  // Rank 0 sums them in the one engine's order and sends every rank the walls' sums: O(contacts)
  // to one rank and O(walls) to each, instead of every contact to every rank.
  std::vector<Wall>& sum_walls = p.engine.walls();
  std::vector<double> sums;
  std::vector<double>& all = gathered_;
  gather_doubles(mine, comm_, size_, all);
  if (rank_ == 0) {
    std::vector<domain::WallLoad> loads;
    for (const double* q = all.data(); q < all.data() + all.size();) {
      domain::WallLoad l;
      l.wall = static_cast<std::int32_t>(*q++);
      l.sphere = static_cast<std::int32_t>(*q++);
      l.force = take(q);
      l.moment = take(q);
      l.stiffness = *q++;
      loads.push_back(l);
    }
    domain::apply_wall_loads(std::move(loads), p.engine);
    for (const Wall& w : sum_walls) {
      put(sums, w.force);
      put(sums, w.moment);
      sums.push_back(w.stiffness);
    }
  } else {
    sums.resize(7 * sum_walls.size());
  }
  check(MPI_Bcast(sums.data(), static_cast<int>(sums.size()), MPI_DOUBLE, 0, comm_), "MPI_Bcast");
  if (rank_ != 0) {
    const double* q = sums.data();
    for (Wall& w : sum_walls) {
      w.force = take(q);
      w.moment = take(q);
      w.stiffness = *q++;
      w.normal_force = -w.side * w.force[w.axis];  // as apply_wall_loads
    }
  }
  p.engine.finish_domain_step();

  // The ghosts: our own spheres' new state to the ranks that hold them, from the ranks whose
  // spheres we hold (neighbours only).
  const std::size_t to = send_to_.size(), from = recv_from_.size();
  std::vector<int> send_counts(to), send_offsets(to), recv_counts(from), recv_offsets(from);
  std::vector<double> out;
  for (std::size_t k = 0; k < to; ++k) {
    send_offsets[k] = static_cast<int>(out.size());
    for (const std::int32_t l : send_[static_cast<std::size_t>(send_to_[k])]) pack_motion(p.engine.spheres(), l, out);
    send_counts[k] = static_cast<int>(out.size()) - send_offsets[k];
  }
  int received = 0;
  for (std::size_t k = 0; k < from; ++k) {
    recv_offsets[k] = received;
    recv_counts[k] = static_cast<int>(recv_[static_cast<std::size_t>(recv_from_[k])].size()) * kMotion;
    received += recv_counts[k];
  }
  std::vector<double> in(static_cast<std::size_t>(received));
  check(MPI_Neighbor_alltoallv(out.data(), send_counts.data(), send_offsets.data(), MPI_DOUBLE, in.data(), recv_counts.data(),
                               recv_offsets.data(), MPI_DOUBLE, neighbours_),
        "MPI_Neighbor_alltoallv");
  Spheres& s = p.engine.spheres_mutable();
  const double* q = in.data();
  for (const int r : recv_from_)
    for (const std::int32_t l : recv_[static_cast<std::size_t>(r)]) q = unpack_motion(q, s, l);

  p.engine.keep_neighbours_valid();
  // Ghosts that may miss a partner anywhere: rebuild everywhere.
  const auto held_by = [&](int q, std::size_t l, std::int32_t) {
    const auto& sent = send_[static_cast<std::size_t>(q)];
    return std::binary_search(sent.begin(), sent.end(), static_cast<std::int32_t>(l));
  };
  int stale = domain::ghosts_may_miss_partners(p, rank_, decomposition_, built_at_, range_, margin_, held_by) ? 1 : 0;
  check(MPI_Allreduce(MPI_IN_PLACE, &stale, 1, MPI_INT, MPI_MAX, comm_), "MPI_Allreduce");
  if (rebuild_every_ > 0 && ++steps_since_build_ >= rebuild_every_) stale = 1;
  if (!stale) return;
  const Eigen::VectorXd weight = gather_positions_and_weights();
  const Decomposition next = domain::decompose(layout_, size_, range_, weight);
  domain::Histories h = histories_for(next);
  send_states_for(next);
  const std::vector<Wall> walls_now = walls();
  const double t = time();
  const std::int64_t steps = step_count();
  const Energy e = energy();
  ++redistributions_;
  build(layout_, std::move(h), walls_now, t, steps, e, &next);
}

namespace {

// An ExactSum as three 64-bit words: its 128-bit value's high and low halves, its flag.
void to_words(const ExactSum& e, std::int64_t* w) {
  w[0] = static_cast<std::int64_t>(e.fixed() >> 64);
  w[1] = static_cast<std::int64_t>(static_cast<std::uint64_t>(e.fixed()));
  w[2] = e.bad() ? 1 : 0;
}
ExactSum from_words(const std::int64_t* w) {
  return ExactSum::from(static_cast<ExactSum::Fixed>(w[0]) * (static_cast<ExactSum::Fixed>(1) << 64) + static_cast<std::uint64_t>(w[1]),
                        w[2] != 0);
}

// Their sum as an MPI reduction: integer addition, so any order and grouping of the ranks gives
// the same bits.
void add_exact_sums(void* in, void* inout, int* count, MPI_Datatype*) {
  const auto* a = static_cast<const std::int64_t*>(in);
  auto* b = static_cast<std::int64_t*>(inout);
  for (int k = 0; k < *count; ++k, a += 3, b += 3) {
    ExactSum sum = from_words(b);
    sum += from_words(a);
    to_words(sum, b);
  }
}

}  // namespace

void MpiDomain::book_step_energy() {
  // Every rank's tallies summed by one reduction (exact: any order gives the same bits).
  constexpr auto fields = EnergyTally::fields();
  if (exact_sum_op_ == MPI_OP_NULL) {
    check(MPI_Type_contiguous(3, MPI_INT64_T, &exact_sum_type_), "MPI_Type_contiguous");
    check(MPI_Type_commit(&exact_sum_type_), "MPI_Type_commit");
    check(MPI_Op_create(&add_exact_sums, 1, &exact_sum_op_), "MPI_Op_create");
  }
  std::array<std::int64_t, 3 * fields.size()> words{};
  const EnergyTally& t = part_->engine.step_tally();
  for (std::size_t k = 0; k < fields.size(); ++k) to_words(t.*fields[k], words.data() + 3 * k);
  check(MPI_Allreduce(MPI_IN_PLACE, words.data(), static_cast<int>(fields.size()), exact_sum_type_, exact_sum_op_, comm_),
        "MPI_Allreduce");
  EnergyTally total;
  for (std::size_t k = 0; k < fields.size(); ++k) total.*fields[k] = from_words(words.data() + 3 * k);
  part_->engine.book_step_energy(total);
}

void MpiDomain::reset_energy(const Energy& e) {
  part_->engine.set_energy(e);
  for (Wall& w : part_->engine.walls()) w.work = 0.0;  // as Engine::reset_energy
}

domain::Histories MpiDomain::gathered_histories() const {
  // A pair across two ranks comes twice, the same bits: kept once by sort_unique (in build).
  const domain::Histories local = domain::histories_of(*part_);
  std::vector<double> mine;
  for (const auto& c : local.pairs) put_contact(mine, c);
  for (const auto& c : local.walls) put_contact(mine, c);
  std::vector<double>& all = gathered_;
  allgather_doubles(mine, comm_, size_, all);
  domain::Histories h;
  take_contacts(all, h);
  return h;
}

Eigen::VectorXd MpiDomain::gather_positions_and_weights() {
  const domain::Part& p = *part_;
  const auto own_local = [&](std::int32_t g) -> std::ptrdiff_t {  // the local index of an own sphere, or -1
    const auto at = std::lower_bound(p.global.begin(), p.global.end(), g);
    if (at == p.global.end() || *at != g || !p.own[static_cast<std::size_t>(at - p.global.begin())]) return -1;
    return at - p.global.begin();
  };
  std::vector<double> count(p.global.size(), 1.0);
  const domain::Histories local = domain::histories_of(p);
  for (const auto& c : local.pairs)
    for (const std::int32_t g : {c.a, c.b})
      if (const std::ptrdiff_t l = own_local(g); l >= 0) count[static_cast<std::size_t>(l)] += 1.0;
  for (const auto& c : local.walls)
    if (const std::ptrdiff_t l = own_local(c.sphere); l >= 0) count[static_cast<std::size_t>(l)] += 1.0;
  std::vector<double> mine;
  const Spheres& s = p.engine.spheres();
  for (std::size_t l = 0; l < p.global.size(); ++l)
    if (p.own[l]) {
      const auto i = static_cast<Eigen::Index>(l);
      mine.insert(mine.end(), {static_cast<double>(p.global[l]), s.position(0, i), s.position(1, i), s.position(2, i), count[l]});
    }
  std::vector<double> all;
  allgather_doubles(mine, comm_, size_, all);
  Eigen::VectorXd weight = Eigen::VectorXd::Ones(static_cast<Eigen::Index>(layout_.size()));
  for (std::size_t k = 0; k + 4 < all.size(); k += 5) {
    const auto g = static_cast<Eigen::Index>(all[k]);
    layout_.position.col(g) = Vec3(all[k + 1], all[k + 2], all[k + 3]);
    weight[g] = all[k + 4];
  }
  return weight;
}

void MpiDomain::send_states_for(const Decomposition& next) {
  // Each own sphere's state to the ranks whose domain holds it in `next`: its new owner, and the
  // ranks within the ghosts' range of it (ghosts_of, as build() finds them).
  const domain::Part& p = *part_;
  std::vector<std::int32_t> local(layout_.size(), -1);  // the local index of each own sphere
  for (std::size_t l = 0; l < p.global.size(); ++l)
    if (p.own[l]) local[static_cast<std::size_t>(p.global[l])] = static_cast<std::int32_t>(l);
  const auto n = static_cast<std::size_t>(size_);
  std::vector<std::vector<double>> out(n);
  const auto pack = [&](std::size_t q, std::int32_t g) {
    out[q].push_back(static_cast<double>(g));
    pack_motion(p.engine.spheres(), local[static_cast<std::size_t>(g)], out[q]);
  };
  for (std::size_t g = 0; g < local.size(); ++g)
    if (local[g] >= 0) pack(static_cast<std::size_t>(next.owner_of(layout_.position.col(static_cast<Eigen::Index>(g)))), static_cast<std::int32_t>(g));
  for (int q = 0; q < size_; ++q)
    for (const std::int32_t g : ghosts_of(next, q, layout_.position, range_ + margin_))
      if (local[static_cast<std::size_t>(g)] >= 0) pack(static_cast<std::size_t>(q), g);
  const std::vector<double> in = exchange_doubles(out, comm_);
  for (const double* q = in.data(); q < in.data() + in.size();) {
    const auto g = static_cast<Eigen::Index>(*q++);
    q = unpack_motion(q, layout_, g);
  }
}

domain::Histories MpiDomain::histories_for(const Decomposition& next) const {
  // A contact goes to the new owner of each of its spheres (once if both have one owner): a
  // domain needs the histories of the contacts of its own spheres only.
  const domain::Histories local = domain::histories_of(*part_);
  const auto n = static_cast<std::size_t>(size_);
  std::vector<std::vector<double>> out(n);
  const auto owner = [&](std::int32_t g) { return static_cast<std::size_t>(next.owner_of(layout_.position.col(g))); };
  for (const auto& c : local.pairs) {
    const std::size_t qa = owner(c.a), qb = owner(c.b);
    put_contact(out[qa], c);
    if (qb != qa) put_contact(out[qb], c);
  }
  for (const auto& c : local.walls) put_contact(out[owner(c.sphere)], c);
  domain::Histories h;
  take_contacts(exchange_doubles(out, comm_), h);
  return h;
}

Engine MpiDomain::whole() const {
  domain::Histories h = gathered_histories();
  h.sort_unique();
  return domain::whole_engine(gathered_state(), h, walls(), time(), step_count(), energy(), material_, params_);
}

Spheres MpiDomain::gathered_state() const {
  Spheres s = layout_;
  gather_into(s);
  return s;
}

std::vector<std::int32_t> MpiDomain::gather_into(Spheres& s, const std::vector<std::int32_t>* mine) const {
  const domain::Part& p = *part_;
  std::vector<double>& packed = packed_;
  packed.clear();
  const auto pack = [&](std::size_t l) {
    packed.push_back(static_cast<double>(p.global[l]));
    pack_motion(p.engine.spheres(), static_cast<Eigen::Index>(l), packed);
  };
  if (mine) {
    for (const std::int32_t l : *mine) pack(static_cast<std::size_t>(l));
  } else {
    for (std::size_t l = 0; l < p.global.size(); ++l)
      if (p.own[l]) pack(l);
  }
  std::vector<double>& all = gathered_;
  allgather_doubles(packed, comm_, size_, all);
  std::vector<std::int32_t> written;
  for (const double* q = all.data(); q < all.data() + all.size();) {
    const auto g = static_cast<Eigen::Index>(*q++);
    if (mine) written.push_back(static_cast<std::int32_t>(g));
    q = unpack_motion(q, s, g);
  }
  return written;
}

Spheres MpiDomain::spheres() const { return gathered_state(); }

void MpiDomain::gather_motion(Spheres& whole) const {
  if (whole.size() != layout_.size()) throw std::invalid_argument("MpiDomain::gather_motion: not the run's spheres");
  gather_into(whole);
}

std::vector<std::int32_t> MpiDomain::gather_motion_of(Spheres& whole, const std::vector<std::int32_t>& mine) const {
  if (whole.size() != layout_.size()) throw std::invalid_argument("MpiDomain::gather_motion_of: not the run's spheres");
  const domain::Part& p = *part_;
  for (std::size_t k = 0; k < mine.size(); ++k)
    if (mine[k] < 0 || static_cast<std::size_t>(mine[k]) >= p.global.size() || !p.own[static_cast<std::size_t>(mine[k])] ||
        (k > 0 && mine[k] <= mine[k - 1]))
      throw std::invalid_argument("MpiDomain::gather_motion_of: not this rank's own spheres in ascending order");
  std::vector<std::int32_t> written = gather_into(whole, &mine);
  std::sort(written.begin(), written.end());
  return written;
}

void MpiDomain::set_material(const Material& m) {
  material_ = m;
  part_->engine.set_material(m);
}

void MpiDomain::set_external_loads(const Spheres& whole) {
  if (whole.size() != layout_.size()) throw std::invalid_argument("MpiDomain::set_external_loads: not the run's spheres");
  layout_.external_force = whole.external_force;  // the next build's spheres take theirs from here
  layout_.external_torque = whole.external_torque;
  Spheres& s = part_->engine.spheres_mutable();
  for (std::size_t l = 0; l < part_->global.size(); ++l) {
    const auto i = static_cast<Eigen::Index>(l), g = static_cast<Eigen::Index>(part_->global[l]);
    s.external_force.col(i) = whole.external_force.col(g);
    s.external_torque.col(i) = whole.external_torque.col(g);
  }
}

void MpiDomain::set_velocities(const std::vector<std::int32_t>& which, const Vec3& velocity, const Vec3& spin) {
  if (!std::is_sorted(which.begin(), which.end())) throw std::invalid_argument("MpiDomain::set_velocities: indices not ascending");
  Spheres& s = part_->engine.spheres_mutable();
  for (std::size_t l = 0; l < part_->global.size(); ++l)
    if (std::binary_search(which.begin(), which.end(), part_->global[l])) {
      s.velocity.col(static_cast<Eigen::Index>(l)) = velocity;
      s.angular_velocity.col(static_cast<Eigen::Index>(l)) = spin;
    }
  // A rebuild takes every sphere's motion from its owner, which has it now.
}

void MpiDomain::reset_reference() {
  part_->engine.spheres_mutable().reset_reference();  // own spheres and ghosts: the same bits as their owners'
  gather_into(layout_);
  layout_.reset_reference();
}

bool launched_by_mpiexec() { return std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMI_SIZE"); }

namespace {
int env_int(const char* a, const char* b, int fallback) {
  const char* v = std::getenv(a);
  if (!v) v = std::getenv(b);
  return v ? std::atoi(v) : fallback;
}
}  // namespace

int mpiexec_ranks() { return env_int("OMPI_COMM_WORLD_SIZE", "PMI_SIZE", 1); }
int mpiexec_rank() { return env_int("OMPI_COMM_WORLD_RANK", "PMI_RANK", 0); }

MpiSession::MpiSession() {
  check(MPI_Init(nullptr, nullptr), "MPI_Init");
  check(MPI_Comm_rank(MPI_COMM_WORLD, &rank), "MPI_Comm_rank");
  check(MPI_Comm_size(MPI_COMM_WORLD, &size), "MPI_Comm_size");
}

MpiSession::~MpiSession() { MPI_Finalize(); }

std::size_t MpiDomain::own_spheres() const {
  return static_cast<std::size_t>(std::count(part_->own.begin(), part_->own.end(), std::uint8_t{1}));
}

std::size_t MpiDomain::ghosts() const { return part_->own.size() - own_spheres(); }

double MpiDomain::ghost_bytes_sent_per_step() const { return static_cast<double>(ghost_doubles_sent_) * sizeof(double); }

}  // namespace gh::dem
