#include "scenario/membrane.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <stdexcept>

#include "core/error.hpp"
#include "dem/mpi_domain.hpp"

namespace gh::scenario {

namespace {

constexpr double kNone = -std::numeric_limits<double>::infinity();

// Moving average of `v` (n1 × n2, row-major in the second index) over a window of half-widths
// w1, w2 cells, truncated at the edges; separable, by prefix sums, O(n1·n2).
std::vector<double> moving_average(const std::vector<double>& v, int n1, int n2, int w1, int w2) {
  std::vector<double> tmp(v.size()), out(v.size()), prefix(static_cast<std::size_t>(std::max(n1, n2)) + 1);
  auto at = [n2](int i, int j) { return static_cast<std::size_t>(i) * static_cast<std::size_t>(n2) + static_cast<std::size_t>(j); };
  for (int i = 0; i < n1; ++i) {  // along t2
    prefix[0] = 0;
    for (int j = 0; j < n2; ++j) prefix[static_cast<std::size_t>(j) + 1] = prefix[static_cast<std::size_t>(j)] + v[at(i, j)];
    for (int j = 0; j < n2; ++j) {
      const int a = std::max(0, j - w2), b = std::min(n2 - 1, j + w2);
      tmp[at(i, j)] = (prefix[static_cast<std::size_t>(b) + 1] - prefix[static_cast<std::size_t>(a)]) / (b - a + 1);
    }
  }
  for (int j = 0; j < n2; ++j) {  // along t1
    prefix[0] = 0;
    for (int i = 0; i < n1; ++i) prefix[static_cast<std::size_t>(i) + 1] = prefix[static_cast<std::size_t>(i)] + tmp[at(i, j)];
    for (int i = 0; i < n1; ++i) {
      const int a = std::max(0, i - w1), b = std::min(n1 - 1, i + w1);
      out[at(i, j)] = (prefix[static_cast<std::size_t>(b) + 1] - prefix[static_cast<std::size_t>(a)]) / (b - a + 1);
    }
  }
  return out;
}

// out[j] = the largest of v[first + t·stride] over t in [j − back, j + ahead] ∩ [0, n), for the n
// elements of one line of a grid; van Herk–Gil-Werman (blocks of the window's length, running
// maxima forwards and backwards in each): three comparisons per element whatever the window.
void line_max(const double* v, double* out, int n, std::size_t stride, int back, int ahead, std::vector<double>& g,
              std::vector<double>& h) {
  const int k = back + ahead + 1, padded = (n + k - 1 + k - 1) / k * k;
  g.assign(static_cast<std::size_t>(padded), kNone);
  for (int t = 0; t < n; ++t) g[static_cast<std::size_t>(t + back)] = v[static_cast<std::size_t>(t) * stride];
  h = g;
  for (int t = 0; t < padded; ++t)
    if (t % k) g[static_cast<std::size_t>(t)] = std::max(g[static_cast<std::size_t>(t)], g[static_cast<std::size_t>(t) - 1]);
  for (int t = padded - 2; t >= 0; --t)
    if ((t + 1) % k) h[static_cast<std::size_t>(t)] = std::max(h[static_cast<std::size_t>(t)], h[static_cast<std::size_t>(t) + 1]);
  for (int j = 0; j < n; ++j)
    out[static_cast<std::size_t>(j) * stride] = std::max(h[static_cast<std::size_t>(j)], g[static_cast<std::size_t>(j + k - 1)]);
}

// The rim of every cell of `v` (n1 × n2, row-major in the second index): the lowest of the highest
// values in the four quadrants of the rectangle of half-widths w1, w2 around the cell (each quadrant
// holding the cell's own row and column). A cell whose value lies far below its rim is walled in on
// every side, a pit; one beside a single high cell is not. A quadrant cut by the grid's edge is
// open (a ray along a plate or a wall, not a pore): the cells within w1 rows or w2 columns of an
// edge have no rim (kNone).
std::vector<double> quadrant_rim(const std::vector<double>& v, int n1, int n2, int w1, int w2) {
  const auto N2 = static_cast<std::size_t>(n2);
  std::vector<double> g, h, side(v.size()), quadrant(v.size()), rim(v.size(), std::numeric_limits<double>::infinity());
  for (const auto& [back2, ahead2] : {std::pair{w2, 0}, std::pair{0, w2}}) {
    for (int i = 0; i < n1; ++i) line_max(v.data() + static_cast<std::size_t>(i) * N2, side.data() + static_cast<std::size_t>(i) * N2, n2, 1, back2, ahead2, g, h);
    for (const auto& [back1, ahead1] : {std::pair{w1, 0}, std::pair{0, w1}}) {
      for (int j = 0; j < n2; ++j) line_max(side.data() + j, quadrant.data() + j, n1, N2, back1, ahead1, g, h);
      for (std::size_t c = 0; c < v.size(); ++c) rim[c] = std::min(rim[c], quadrant[c]);
    }
  }
  for (int i = 0; i < n1; ++i)
    for (int j = 0; j < n2; ++j)
      if (i < w1 || i > n1 - 1 - w1 || j < w2 || j > n2 - 1 - w2) rim[static_cast<std::size_t>(i) * N2 + static_cast<std::size_t>(j)] = kNone;
  return rim;
}

}  // namespace

Membrane::Membrane(std::vector<int> axes, MembraneParams params) : axes_(std::move(axes)), p_(params) {
  for (int a : axes_)
    if (a != 0 && a != 2) throw std::invalid_argument("Membrane: lateral axes are x (0) and z (2)");
  if (!(p_.confining_stress > 0) || !(p_.grid_spacing > 0) || !(p_.smoothing >= 0) || p_.update_interval < 1)
    throw std::invalid_argument("Membrane: needs σc > 0, grid_spacing > 0, smoothing ≥ 0, update_interval ≥ 1");
  if (p_.guide_loose_grains && !(p_.loose_grain_speed > 0))
    throw std::invalid_argument("Membrane: guided loose grains need loose_grain_speed > 0");
  for (int a : axes_)
    for (int side : {-1, +1}) {
      Face f;
      f.axis = a;
      f.side = side;
      f.t1 = 1;            // the loading axis
      f.t2 = a == 0 ? 2 : 0;  // the other lateral axis
      faces_.push_back(f);
    }
}

void Membrane::add_walls(const Box& box, std::vector<dem::Wall>&) {
  // No walls: until the first update the faces sit where the packing's walls were.
  for (Face& f : faces_) f.mean_height = f.side > 0 ? box.hi[f.axis] : -box.lo[f.axis];
}

// On the engine's step count, so that a run resumed from a checkpoint updates on the same steps.
bool Membrane::updates_loads(std::int64_t step) const { return updates_ == 0 || step % p_.update_interval == 0; }

void Membrane::before_step(dem::Engine& engine, const Box& current) {
  if (updates_loads(engine.step_count())) update(engine, current);
}

void Membrane::rasterize(const dem::Spheres& s, const std::uint8_t* own, const std::vector<std::int32_t>* only, const Earlier* earlier,
                         Face& f, bool all, int j_begin, int j_end) const {
  const bool second = p_.guide_loose_grains;
  const double c1 = f.grid.size()[f.t1] / f.n1, c2 = f.grid.size()[f.t2] / f.n2;
  const double lo1 = f.grid.lo[f.t1], lo2 = f.grid.lo[f.t2];
  const auto row = [&](int j) { return static_cast<std::ptrdiff_t>(static_cast<std::size_t>(j) * static_cast<std::size_t>(f.n2)); };
  std::fill(f.height.begin() + row(j_begin), f.height.begin() + row(j_end), kNone);
  std::fill(f.owner.begin() + row(j_begin), f.owner.begin() + row(j_end), -1);
  if (second) {
    std::fill(f.second_owner.begin() + row(j_begin), f.second_owner.begin() + row(j_end), -1);
    std::fill(f.second_height.begin() + row(j_begin), f.second_height.begin() + row(j_end), kNone);
  }
  // The last hit a cell keeps: its first (or, guided, its second) hit's height.
  const std::vector<double>& kept = second ? f.second_height : f.height;
  // The cells of sphere i in this band (j0 > j1: none), and the outward coordinate of its centre.
  struct Footprint {
    int j0, j1, k0, k1;
    double centre;
  };
  const auto footprint = [&](Eigen::Index i) {
    const double r = s.radius[i];
    const double y = s.position(f.t1, i), z = s.position(f.t2, i);
    // Cell (j, k) has its centre at lo + (j + ½)·c.
    return Footprint{std::max(j_begin, static_cast<int>(std::ceil((y - r - lo1) / c1 - 0.5))),
                     std::min(j_end - 1, static_cast<int>(std::floor((y + r - lo1) / c1 - 0.5))),
                     std::max(0, static_cast<int>(std::ceil((z - r - lo2) / c2 - 0.5))),
                     std::min(f.n2 - 1, static_cast<int>(std::floor((z + r - lo2) / c2 - 0.5))), f.side * s.position(f.axis, i)};
  };
  // A hit replaces a cell's first (second) hit if it lies higher, or as high with a lower index:
  // a total order, so the raster does not depend on the order the spheres come in.
  const auto higher = [](double h, int i, double h_cell, int owner) { return h > h_cell || (h == h_cell && i < owner); };
  // How far below a cell's kept hit a height must lie to be certainly lower despite rounding: far
  // above the heights' rounding (1e-15 m, and 4 ulps of the coordinate for a specimen metres from
  // the origin).
  const auto margin = [](double h_centre) { return 1e-15 + 4 * std::numeric_limits<double>::epsilon() * std::abs(h_centre); };
  const auto cast = [&](Eigen::Index i, const Footprint& fp) {
    const double r = s.radius[i];
    const double h_centre = fp.centre;
    const double below_by = margin(h_centre);
    const double y = s.position(f.t1, i), z = s.position(f.t2, i);
    const int id = static_cast<int>(i);
    for (int j = fp.j0; j <= fp.j1; ++j) {
      const double dy = lo1 + (j + 0.5) * c1 - y;
      for (int k = fp.k0; k <= fp.k1; ++k) {
        const double dz = lo2 + (k + 0.5) * c2 - z;
        const double q = r * r - dy * dy - dz * dz;
        if (q < 0) continue;
        const std::size_t cell = static_cast<std::size_t>(j) * static_cast<std::size_t>(f.n2) + static_cast<std::size_t>(k);
        // Most cells are already hit higher: skip the square root where q shows it (by the
        // margin, so the result is unchanged).
        const double below = kept[cell] - h_centre - below_by;
        if (below > 0 && q < below * below) continue;
        const double h = h_centre + std::sqrt(q);
        if (higher(h, id, f.height[cell], f.owner[cell])) {
          if (second) f.second_height[cell] = f.height[cell], f.second_owner[cell] = f.owner[cell];
          f.height[cell] = h, f.owner[cell] = id;
        } else if (second && higher(h, id, f.second_height[cell], f.second_owner[cell])) {
          f.second_height[cell] = h, f.second_owner[cell] = id;
        }
      }
    }
  };
  const auto wanted = [&](Eigen::Index i) { return (!own || own[i]) && (all || f.side * s.position(f.axis, i) + s.radius[i] >= f.threshold); };
  if (!earlier || earlier->list.empty()) {
    const auto count = static_cast<Eigen::Index>(only ? only->size() : static_cast<std::size_t>(s.position.cols()));
    for (Eigen::Index n = 0; n < count; ++n) {
      const Eigen::Index i = only ? (*only)[static_cast<std::size_t>(n)] : n;
      if (!wanted(i)) continue;  // a ghost (its owner rank rasterizes it), or below the threshold
      const Footprint fp = footprint(i);
      if (fp.j0 <= fp.j1) cast(i, fp);  // else not in this band of rows
    }
    return;
  }
  // With the last update's hits first, the cells are nearly all hit at their final height; the
  // other spheres, most of them deep inside, are then skipped where their top lies below what
  // every cell of theirs keeps, read from the lowest kept height of tiles of cells taken after
  // the first pass (the kept heights only rise, so the tiles' minima stay bounds from below).
  for (const std::int32_t i : earlier->list) {
    if (!wanted(i)) continue;
    const Footprint fp = footprint(i);
    if (fp.j0 <= fp.j1) cast(i, fp);
  }
  constexpr int kTile = 8;
  const int tiles1 = (j_end - j_begin + kTile - 1) / kTile, tiles2 = (f.n2 + kTile - 1) / kTile;
  std::vector<double> lowest(static_cast<std::size_t>(tiles1) * static_cast<std::size_t>(tiles2), std::numeric_limits<double>::infinity());
  for (int j = j_begin; j < j_end; ++j)
    for (int k = 0; k < f.n2; ++k) {
      double& m = lowest[static_cast<std::size_t>((j - j_begin) / kTile) * static_cast<std::size_t>(tiles2) + static_cast<std::size_t>(k / kTile)];
      m = std::min(m, kept[static_cast<std::size_t>(j) * static_cast<std::size_t>(f.n2) + static_cast<std::size_t>(k)]);
    }
  for (Eigen::Index i = 0; i < s.position.cols(); ++i) {
    if (earlier->is[static_cast<std::size_t>(i)] || !wanted(i)) continue;
    const Footprint fp = footprint(i);
    if (fp.j0 > fp.j1) continue;
    double bound = std::numeric_limits<double>::infinity();
    for (int t1 = (fp.j0 - j_begin) / kTile; t1 <= (fp.j1 - j_begin) / kTile; ++t1)
      for (int t2 = fp.k0 / kTile; t2 <= fp.k1 / kTile; ++t2)
        bound = std::min(bound, lowest[static_cast<std::size_t>(t1) * static_cast<std::size_t>(tiles2) + static_cast<std::size_t>(t2)]);
    // Its top below every cell's kept hit, by the margin cast() uses: it cannot be a hit.
    if (fp.centre + s.radius[i] + margin(fp.centre) < bound) continue;
    cast(i, fp);
  }
}

// Cells whose ray meets no grain — along the plates' and walls' edges, where round grains leave a
// gap a ray grazes through — are spanned by the membrane from the nearest hit cells: each takes
// the height and the owner of its nearest hit cell (breadth first over the 4-neighbour grid, in
// a fixed order so the result is reproducible). False if no cell is hit at all.
bool Membrane::fill_gaps(Face& f) const {
  std::vector<std::size_t> queue;
  for (std::size_t c = 0; c < f.owner.size(); ++c)
    if (f.owner[c] >= 0) queue.push_back(c);
  if (queue.empty()) return false;
  if (queue.size() == f.owner.size()) return true;
  const auto n2 = static_cast<std::size_t>(f.n2), cells = f.owner.size();
  const bool second = p_.guide_loose_grains;
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const std::size_t c = queue[head];
    const std::size_t j = c / n2, k = c % n2;
    const std::size_t next[4] = {j > 0 ? c - n2 : cells, j + 1 < static_cast<std::size_t>(f.n1) ? c + n2 : cells,
                                 k > 0 ? c - 1 : cells, k + 1 < n2 ? c + 1 : cells};
    for (std::size_t m : next)
      if (m < cells && f.owner[m] < 0) {
        f.owner[m] = f.owner[c];
        f.height[m] = f.height[c];
        if (second) f.second_owner[m] = f.second_owner[c], f.second_height[m] = f.second_height[c];
        queue.push_back(m);
      }
  }
  return true;
}

void Membrane::smooth(Face& f) const {
  const double c1 = f.grid.size()[f.t1] / f.n1, c2 = f.grid.size()[f.t2] / f.n2;
  const int w1 = static_cast<int>(std::lround(0.5 * p_.smoothing / c1));
  const int w2 = static_cast<int>(std::lround(0.5 * p_.smoothing / c2));
  f.surface = (w1 > 0 || w2 > 0) ? moving_average(f.height, f.n1, f.n2, w1, w2) : f.height;
}

void Membrane::update(dem::Engine& engine, const Box& current) {
  dem::Spheres& s = engine.spheres_mutable();
  if (updates_ == 0) r_max_ = s.radius.maxCoeff();
  for (std::size_t i : loaded_) s.external_force.col(static_cast<Eigen::Index>(i)).setZero();
  loaded_.clear();
  is_loaded_.assign(s.size(), 0);
  if (p_.guide_loose_grains && reducible_.size() != s.size()) reducible_.assign(s.size(), 0), fixed_ = share_ = reducible_;
  // The faces' surveys on the engine's threads, each face's raster in bands of rows and the rest
  // face by face (the same result for any thread count: rasterize()), the loads then in face
  // order. Under MPI (read_through) each rank first rasterizes its own spheres and the hits of all
  // ranks are gathered (below; the gather runs on one thread, between the parallel parts).
  const int nf = static_cast<int>(faces_.size());
  const bool first = updates_ == 0;
  const auto raster = [&](const dem::Spheres& spheres, const std::uint8_t* own, const std::vector<std::int32_t>* only,
                          const std::vector<Earlier>* earlier) {
    if (only && earlier) throw std::logic_error("Membrane::update: a raster of only some spheres casts no earlier hits first");
    for (Face& f : faces_) prepare_grid(f, current);
    const int bands = std::max(1, engine.threads()), tasks = nf * bands;
#pragma omp parallel for num_threads(std::max(1, std::min(engine.threads(), tasks))) schedule(static, 1)
    for (int t = 0; t < tasks; ++t) {
      Face& f = faces_[static_cast<std::size_t>(t / bands)];
      const int b = t % bands;
      rasterize(spheres, own, only, earlier ? &(*earlier)[static_cast<std::size_t>(t / bands)] : nullptr, f, first, f.n1 * b / bands,
                f.n1 * (b + 1) / bands);
    }
  };
  const auto each_face = [&](const auto& what) {
    std::vector<std::exception_ptr> failed(faces_.size());
#pragma omp parallel for num_threads(std::max(1, std::min(engine.threads(), nf))) schedule(static, 1)
    for (int k = 0; k < nf; ++k) {
      try {
        what(faces_[static_cast<std::size_t>(k)]);
      } catch (...) {
        failed[static_cast<std::size_t>(k)] = std::current_exception();
      }
    }
    for (const auto& e : failed)
      if (e) std::rethrow_exception(e);
  };
  // Each face's hits of the last update (whole-run indices), as spheres of a raster of `count`
  // spheres whose whole-run indices are `global` (null: the same): rasterize casts them first and
  // then skips the spheres that cannot be hits.
  const auto earlier_hits = [&](std::size_t count, const std::vector<std::int32_t>* global) {
    std::vector<Earlier> earlier(faces_.size());
    if (first || !p_.skip_hidden) return earlier;
    for (std::size_t k = 0; k < faces_.size(); ++k) {
      Earlier& e = earlier[k];
      e.is.assign(count, 0);
      for (const std::vector<int>* owners : {&faces_[k].owner, &faces_[k].second_owner})
        for (const int o : *owners) {
          if (o < 0) continue;
          std::size_t i = static_cast<std::size_t>(o);
          if (global) {
            const auto at = std::lower_bound(global->begin(), global->end(), o);
            if (at == global->end() || *at != o) continue;  // not held by this rank
            i = static_cast<std::size_t>(at - global->begin());
          }
          if (i < count && !e.is[i]) e.is[i] = 1, e.list.push_back(static_cast<std::int32_t>(i));
        }
      std::sort(e.list.begin(), e.list.end());
    }
    return earlier;
  };
  if (ranks_) {
    // Each rank's raster of its own spheres; its first and second hits are the only spheres of
    // its own that can be first or second hits of all the spheres' raster (a cell's two highest
    // over all ranks are among each rank's two highest). Their motion is gathered (the loads read
    // it) and the engine's raster of just those spheres, in index order, is the whole raster.
    const dem::Spheres& local = ranks_->local_spheres();
    const std::vector<Earlier> earlier = earlier_hits(local.size(), &ranks_->local_indices());
    raster(local, ranks_->own_mask().data(), nullptr, &earlier);
    std::vector<std::int32_t> mine;
    for (const Face& f : faces_) {
      for (const int o : f.owner)
        if (o >= 0) mine.push_back(o);
      for (const int o : f.second_owner)
        if (o >= 0) mine.push_back(o);
    }
    std::sort(mine.begin(), mine.end());
    mine.erase(std::unique(mine.begin(), mine.end()), mine.end());
    const std::vector<std::int32_t> hits = ranks_->gather_motion_of(s, mine);  // whole-run indices, ascending
    raster(s, nullptr, &hits, nullptr);
  } else {
    const std::vector<Earlier> earlier = earlier_hits(s.size(), nullptr);
    raster(s, nullptr, nullptr, &earlier);
  }
  each_face([&](Face& f) { finish_face(f, current); });
  for (Face& f : faces_) apply_loads(s, f, engine.params().dt);
  equilibrate(s);
  ++updates_;
}

void Membrane::prepare_grid(Face& f, const Box& current) const {
  // Along another membrane axis (triaxial: z for the x faces, x for the z faces) the grid reaches
  // one largest diameter beyond the box between the other faces' mean positions. A grain at a
  // vertical edge can lie beyond both mean planes; in this margin it is still the first hit of
  // both faces' rays and each presses it with σc over its projection, as a membrane wrapped round
  // a rounded edge does. Margin cells no grain reaches are outside the specimen: not spanned, not
  // loaded, and not part of the face's mean position.
  const bool wraps = std::find(axes_.begin(), axes_.end(), f.t2) != axes_.end();
  const double margin = wraps ? 2 * r_max_ : 0.0;
  f.grid = current;
  f.grid.lo[f.t2] -= margin;
  f.grid.hi[f.t2] += margin;
  const Vec3 size = f.grid.size();
  f.n1 = std::max(1, static_cast<int>(std::ceil(size[f.t1] / p_.grid_spacing)));
  f.n2 = p_.planar ? 1 : std::max(1, static_cast<int>(std::ceil(size[f.t2] / p_.grid_spacing)));
  const std::size_t cells = static_cast<std::size_t>(f.n1) * static_cast<std::size_t>(f.n2);
  f.height.resize(cells);
  f.owner.resize(cells);
  if (p_.guide_loose_grains) {
    f.second_owner.resize(cells);
    f.second_height.resize(cells);
  } else {
    f.second_owner.clear(), f.second_height.clear();
  }
}

void Membrane::finish_face(Face& f, const Box& current) const {
  const bool wraps = std::find(axes_.begin(), axes_.end(), f.t2) != axes_.end();
  const Vec3 size = f.grid.size();
  const std::size_t cells = f.owner.size();
  const bool second = p_.guide_loose_grains;
  const double c1 = size[f.t1] / f.n1, c2 = size[f.t2] / f.n2;
  // Whether column k (along t2) lies in the box part of the grid rather than in a margin.
  f.in_box.assign(static_cast<std::size_t>(f.n2), 0);
  for (int k = 0; k < f.n2; ++k) {
    const double t = f.grid.lo[f.t2] + (k + 0.5) * c2;
    f.in_box[static_cast<std::size_t>(k)] = t >= current.lo[f.t2] && t <= current.hi[f.t2];
  }
  // A first hit below the threshold (the raster's: only spheres reaching above it are rasterized)
  // is a gap the membrane spans, like a cell no ray hits at all. By default the threshold is the
  // last update's lowest hit less a largest radius (for the motion since and for grains coming up),
  // meant to span holes deeper than a grain below the face; it sinks with the pores' hits
  // (docs/status.md, "Known debts").
  // With span_pores, also a first hit more than a largest diameter below its rim — the highest
  // first hits in each of the four quadrants within a largest diameter of its cell (quadrant_rim;
  // a quadrant cut by the grid's edge is open) — is a ray through a pore walled in by surface
  // grains on every side, and spanned (a membrane does not dip into a narrow hole deeper than a
  // grain). Beside a grain sticking out, walled on one side only, in a dent wider than a grain and
  // along the grid's edges, the membrane keeps touching the face.
  std::vector<double> rim;
  if (p_.span_pores) {
    const int w1 = static_cast<int>(std::ceil(2 * r_max_ / c1)), w2 = f.n2 > 1 ? static_cast<int>(std::ceil(2 * r_max_ / c2)) : 0;
    rim = quadrant_rim(f.height, f.n1, f.n2, w1, w2);
  }
  double lowest_rim = std::numeric_limits<double>::infinity(), lowest_open = lowest_rim;  // span_pores: the box part's kept hits
  for (std::size_t c = 0; c < cells; ++c) {
    const bool pore = p_.span_pores && f.owner[c] >= 0 && f.height[c] < rim[c] - 2 * r_max_;
    if (f.owner[c] >= 0 && (pore || f.height[c] < f.threshold)) f.owner[c] = -1, f.height[c] = kNone;
    if (p_.span_pores && f.owner[c] >= 0 && f.in_box[c % static_cast<std::size_t>(f.n2)]) {
      if (rim[c] > kNone)
        lowest_rim = std::min(lowest_rim, rim[c]);
      else
        lowest_open = std::min(lowest_open, f.height[c]);
    }
    // A guided grain's load goes to the grain it would press on, one it nearly touches: a second
    // hit more than a largest diameter below the first grain (two below the first hit) is a hole
    // behind it, and the load stays with the first.
    if (second && (f.owner[c] < 0 || f.second_height[c] < std::max(f.threshold, f.height[c] - 4 * r_max_)))
      f.second_owner[c] = -1, f.second_height[c] = kNone;
  }
  const auto n2 = static_cast<std::size_t>(f.n2);
  f.outside.assign(wraps ? cells : 0, 0);
  if (wraps) {
    // A margin ray runs along the other face's surface and may hit grains of that face far from
    // this one (or a grain at the far side's edge from behind): margin hits count only within a
    // largest radius of the mean height of the box part's hits, i.e. grains of this face's edge.
    double sum = 0;
    std::size_t hits = 0;
    for (std::size_t c = 0; c < cells; ++c)
      if (f.owner[c] >= 0 && f.in_box[c % n2]) sum += f.height[c], ++hits;
    const double near = hits > 0 ? sum / static_cast<double>(hits) - r_max_ : std::numeric_limits<double>::infinity();
    for (std::size_t c = 0; c < cells; ++c) {
      if (f.in_box[c % n2]) continue;
      if (f.owner[c] >= 0 && f.height[c] < near) f.owner[c] = -1, f.height[c] = kNone;
      if (second && (f.owner[c] < 0 || f.second_height[c] < near)) f.second_owner[c] = -1, f.second_height[c] = kNone;
      f.outside[c] = f.owner[c] < 0;
    }
  }
  double lowest_hit = std::numeric_limits<double>::infinity();  // the default's threshold
  if (!p_.span_pores)
    for (std::size_t c = 0; c < cells; ++c)
      if (f.owner[c] >= 0) lowest_hit = std::min(lowest_hit, second && f.second_owner[c] >= 0 ? f.second_height[c] : f.height[c]);
  if (!fill_gaps(f))
    throw RuntimeFailure("membrane: no grain under the " + std::string(f.side > 0 ? "high" : "low") + " face normal to axis " +
                         std::to_string(f.axis));
  // span_pores: the next update rasterizes only the spheres whose top reaches above the lowest rim
  // less a largest diameter (the pore rule) and a largest radius (the rims' motion until then, far
  // less in update_interval steps), and above the lowest kept hit where no rim holds less a largest
  // radius: any other sphere would lie more than a largest diameter below its cell's rim, made of
  // spheres above it, or below a hit that still covers it, so it can be no kept first hit, and no
  // kept second hit (those below the threshold are dropped above). This threshold follows the
  // rims, not the pores.
  f.threshold = p_.span_pores ? std::min(lowest_rim - 3 * r_max_, lowest_open - r_max_) : lowest_hit - r_max_;
  smooth(f);
}

// Guided grains: each first hit's share α of its reducible load (the cells with a second hit) is
// what lets its net inward force — contacts (the last step's), the fixed part and α·reducible —
// bring its inward speed v_in at most to the guide speed by the next update (the loads are held for
// N = update_interval steps): α = (m·(v_guide − v_in)/(N·dt) − F_contacts − F_fixed)/F_reducible in
// [0, 1]. A grain held by its contacts gets α = 1, a loose one what brings it in at v_guide; the
// rest of each cell's load goes to its second hit.
void Membrane::guide(dem::Spheres& s, const Face& f, double dt) {
  for (std::size_t i : guided_) {
    const auto c = static_cast<Eigen::Index>(i);
    const double v_in = -f.side * s.velocity(f.axis, c), contact_in = -f.side * s.force(f.axis, c);
    const double allowed = s.mass[c] * (p_.loose_grain_speed - v_in) / (p_.update_interval * dt);
    share_[i] = reducible_[i] > 0 ? std::clamp((allowed - contact_in - fixed_[i]) / reducible_[i], 0.0, 1.0) : 1.0;
  }
  for (const auto& [cell, load] : cell_loads_) {
    const int o = f.owner[cell], below = f.second_owner[cell];
    if (below < 0) {
      add_load(s, o, load);
      continue;
    }
    const double a = share_[static_cast<std::size_t>(o)];
    add_load(s, o, a * load);
    add_load(s, below, (1.0 - a) * load);
  }
  for (std::size_t i : guided_) reducible_[i] = fixed_[i] = 0;
  guided_.clear();
}

void Membrane::add_load(dem::Spheres& s, int sphere, const Vec3& load) {
  if (load.isZero()) return;
  const auto i = static_cast<std::size_t>(sphere);
  if (!is_loaded_[i]) is_loaded_[i] = 1, loaded_.push_back(i);
  s.external_force.col(static_cast<Eigen::Index>(i)) += load;
}

void Membrane::apply_loads(dem::Spheres& s, Face& f, double dt) {
  const Vec3 size = f.grid.size();
  const double c1 = size[f.t1] / f.n1, c2 = size[f.t2] / f.n2;
  const double load = p_.confining_stress * c1 * c2;
  double sum_h = 0;
  std::size_t box_cells = 0, loaded_cells = 0;
  f.normal_force = 0;
  const bool guided = p_.guide_loose_grains;
  cell_loads_.clear();
  for (int j = 0; j < f.n1; ++j)
    for (int k = 0; k < f.n2; ++k) {
      const std::size_t cell = static_cast<std::size_t>(j) * static_cast<std::size_t>(f.n2) + static_cast<std::size_t>(k);
      if (!f.outside.empty() && f.outside[cell]) continue;
      if (f.in_box[static_cast<std::size_t>(k)]) sum_h += f.height[cell], ++box_cells;
      ++loaded_cells;
      // ∂S by central differences (one-sided at the grid's edges).
      auto S = [&](int jj, int kk) {
        return f.surface[static_cast<std::size_t>(jj) * static_cast<std::size_t>(f.n2) + static_cast<std::size_t>(kk)];
      };
      const int ja = std::max(0, j - 1), jb = std::min(f.n1 - 1, j + 1);
      const int ka = std::max(0, k - 1), kb = std::min(f.n2 - 1, k + 1);
      const double d1 = jb > ja ? (S(jb, k) - S(ja, k)) / ((jb - ja) * c1) : 0.0;
      const double d2 = kb > ka ? (S(j, kb) - S(j, ka)) / ((kb - ka) * c2) : 0.0;
      Vec3 n = Vec3::Zero();  // outward normal × projected area / (c1·c2)
      n[f.axis] = f.side;
      n[f.t1] = -d1;
      n[f.t2] = -d2;
      f.normal_force += load;
      const int o = f.owner[cell];
      if (!guided) {
        add_load(s, o, -load * n);
        continue;
      }
      cell_loads_.emplace_back(cell, -load * n);
      const auto i = static_cast<std::size_t>(o);
      if (reducible_[i] == 0 && fixed_[i] == 0) guided_.push_back(i);
      (f.second_owner[cell] >= 0 ? reducible_ : fixed_)[i] += load;
    }
  if (guided) guide(s, f, dt);
  f.mean_height = sum_h / static_cast<double>(std::max<std::size_t>(box_cells, 1));
  f.area = static_cast<double>(loaded_cells) * c1 * c2;
}

// Uniform pressure on a closed surface has no resultant and no moment. The specimen's surface is
// the membrane, the two plates (equal areas, loads along y) and in plane strain the z walls (loads
// along z). So the membrane exerts no net force along y; in triaxial also none in x or z and no
// moment about y. Its discrete loads miss that: the surface is spanned over the gaps along the
// plates' edges, so its slope there, and with it the vertical part of the load, is an artefact; a
// net vertical load then differs between the two plates and a plate servoed to σc never settles
// (a cut specimen's consolidation did not converge). In triaxial nothing but the membrane resists a
// rotation about y (frictionless plates), and a small moment spun the specimen up. So the loads are
// corrected by the least change that removes these: a uniform force, and in triaxial a rotational
// field about the loaded grains' centroid.
void Membrane::equilibrate(dem::Spheres& s) const {
  if (loaded_.empty()) return;
  double fx = 0, fy = 0, fz = 0, cx = 0, cz = 0;
  for (std::size_t i : loaded_) {
    const auto c = static_cast<Eigen::Index>(i);
    fx += s.external_force(0, c), fy += s.external_force(1, c), fz += s.external_force(2, c);
    cx += s.position(0, c), cz += s.position(2, c);
  }
  const double n = static_cast<double>(loaded_.size());
  fx /= n, fy /= n, fz /= n, cx /= n, cz /= n;
  for (std::size_t i : loaded_) s.external_force(1, static_cast<Eigen::Index>(i)) -= fy;
  if (axes_.size() < 2) return;
  double moment = 0, rho2 = 0;  // about the y axis through (cx, cz), after the force correction
  for (std::size_t i : loaded_) {
    const auto c = static_cast<Eigen::Index>(i);
    const double dx = s.position(0, c) - cx, dz = s.position(2, c) - cz;
    moment += dz * (s.external_force(0, c) - fx) - dx * (s.external_force(2, c) - fz);
    rho2 += dx * dx + dz * dz;
  }
  const double lambda = rho2 > 0 ? moment / rho2 : 0.0;
  for (std::size_t i : loaded_) {
    const auto c = static_cast<Eigen::Index>(i);
    const double dx = s.position(0, c) - cx, dz = s.position(2, c) - cz;
    s.external_force(0, c) -= fx + lambda * dz;
    s.external_force(2, c) -= fz - lambda * dx;
  }
}

void Membrane::extents(const dem::Engine&, Box& box) const {
  for (const Face& f : faces_) (f.side > 0 ? box.hi[f.axis] : box.lo[f.axis]) = f.side * f.mean_height;
}

// The normal force over the projected area the faces loaded (with the margins of update()): σc by
// construction, unlike a servo wall's measured stress.
double Membrane::stress(const dem::Engine&, int axis, const Box&) const {
  double force = 0, area = 0;
  for (const Face& f : faces_)
    if (f.axis == axis) force += f.normal_force, area += f.area;
  if (!(area > 0)) throw std::invalid_argument("Membrane::stress: axis not covered by the membrane");
  return force / area;
}

// A grain that has left the specimen sticks out of the membrane beyond all its neighbours: its
// outermost point lies more than one largest diameter above every cell of the ring (one largest
// diameter wide) around its footprint that other grains own. A bulge or a sliding wedge moves
// many neighbouring grains together and passes.
std::string Membrane::containment_problem(const dem::Engine& engine) const {
  if (updates_ == 0) return {};
  const dem::Spheres& s = engine.spheres();
  for (const Face& f : faces_) {
    const double c1 = f.grid.size()[f.t1] / f.n1, c2 = f.grid.size()[f.t2] / f.n2;
    const double lo1 = f.grid.lo[f.t1], lo2 = f.grid.lo[f.t2];
    for (std::size_t i : loaded_) {
      const auto col = static_cast<Eigen::Index>(i);
      const double r = s.radius[col], out = f.side * s.position(f.axis, col) + r;
      if (out < f.mean_height + 2 * r_max_) continue;  // cheap rejection
      const double y = s.position(f.t1, col), z = s.position(f.t2, col), reach = r + 2 * r_max_;
      const int j0 = std::max(0, static_cast<int>((y - reach - lo1) / c1)), j1 = std::min(f.n1 - 1, static_cast<int>((y + reach - lo1) / c1));
      const int k0 = std::max(0, static_cast<int>((z - reach - lo2) / c2)), k1 = std::min(f.n2 - 1, static_cast<int>((z + reach - lo2) / c2));
      double ring = -std::numeric_limits<double>::infinity();
      for (int j = j0; j <= j1; ++j)
        for (int k = k0; k <= k1; ++k) {
          const std::size_t cell = static_cast<std::size_t>(j) * static_cast<std::size_t>(f.n2) + static_cast<std::size_t>(k);
          if (f.owner[cell] != static_cast<int>(i)) ring = std::max(ring, f.height[cell]);
        }
      if (ring > -std::numeric_limits<double>::infinity() && out > ring + 2 * r_max_)
        return "sphere " + std::to_string(s.id[i]) + " left the specimen through the membrane (" + std::to_string((out - ring) * 1e3) +
               " mm beyond its neighbours)";
    }
  }
  return {};
}

// Everything an update leaves behind: the faces (extents, loads, owner maps for the escape
// check, candidate thresholds), the loaded spheres and the update count. The loads themselves are
// the spheres' external forces, saved with the engine.
void Membrane::save(ArchiveWriter& out) const {
  out.put_tag("membrane");
  out.put(updates_);
  out.put(r_max_);
  out.put(std::vector<std::uint64_t>(loaded_.begin(), loaded_.end()));
  out.put(static_cast<std::uint64_t>(faces_.size()));
  for (const Face& f : faces_) {
    out.put(f.grid.lo);
    out.put(f.grid.hi);
    out.put(static_cast<std::int64_t>(f.n1));
    out.put(static_cast<std::int64_t>(f.n2));
    out.put(f.height);
    out.put(f.surface);
    out.put(f.owner);
    out.put(f.mean_height);
    out.put(f.normal_force);
    out.put(f.area);
    out.put(f.threshold);
  }
}

void Membrane::load(ArchiveReader& in) {
  in.expect_tag("membrane");
  updates_ = in.get_int64();
  r_max_ = in.get_double();
  const auto loaded = in.get<std::vector<std::uint64_t>>();
  loaded_.assign(loaded.begin(), loaded.end());
  if (in.get_uint64() != faces_.size()) in.fail(in.offset(), "membrane: the checkpoint has another number of faces");
  for (Face& f : faces_) {
    f.grid.lo = in.get<Vec3>();
    f.grid.hi = in.get<Vec3>();
    f.n1 = static_cast<int>(in.get_int64());
    f.n2 = static_cast<int>(in.get_int64());
    in.get(f.height);
    in.get(f.surface);
    in.get(f.owner);
    const auto cells = static_cast<std::size_t>(f.n1) * static_cast<std::size_t>(f.n2);
    if (f.height.size() != cells || f.surface.size() != cells || f.owner.size() != cells)
      in.fail(in.offset(), "membrane: grid arrays do not match the grid size");
    f.mean_height = in.get_double();
    f.normal_force = in.get_double();
    f.area = in.get_double();
    f.threshold = in.get_double();
  }
}

bool Membrane::surface(SurfaceMesh& mesh) const {
  if (updates_ == 0) return false;
  constexpr int kStride = 4;
  std::vector<Vec3> nodes;
  std::vector<Eigen::Vector4i> quads;
  for (const Face& f : faces_) {
    const double c1 = f.grid.size()[f.t1] / f.n1, c2 = f.grid.size()[f.t2] / f.n2;
    // One column of cells (2D): a strip through the column's two edges, so that it has faces.
    const bool strip = f.n2 == 1;
    const int m1 = (f.n1 - 1) / kStride + 1, m2 = strip ? 2 : (f.n2 - 1) / kStride + 1;
    const int base = static_cast<int>(nodes.size());
    for (int a = 0; a < m1; ++a)
      for (int b = 0; b < m2; ++b) {
        const int j = std::min(f.n1 - 1, a * kStride), k = strip ? 0 : std::min(f.n2 - 1, b * kStride);
        Vec3 p;
        p[f.t1] = f.grid.lo[f.t1] + (j + 0.5) * c1;
        p[f.t2] = f.grid.lo[f.t2] + (strip ? b : k + 0.5) * c2;
        p[f.axis] = f.side * f.surface[static_cast<std::size_t>(j) * static_cast<std::size_t>(f.n2) + static_cast<std::size_t>(k)];
        nodes.push_back(p);
      }
    for (int a = 0; a + 1 < m1; ++a)
      for (int b = 0; b + 1 < m2; ++b) {
        const int n00 = base + a * m2 + b;
        quads.emplace_back(n00, n00 + m2, n00 + m2 + 1, n00 + 1);
      }
  }
  mesh.nodes.resize(3, static_cast<Eigen::Index>(nodes.size()));
  for (std::size_t i = 0; i < nodes.size(); ++i) mesh.nodes.col(static_cast<Eigen::Index>(i)) = nodes[i];
  mesh.faces.resize(4, static_cast<Eigen::Index>(quads.size()));
  for (std::size_t i = 0; i < quads.size(); ++i) mesh.faces.col(static_cast<Eigen::Index>(i)) = quads[i];
  return true;
}

}  // namespace gh::scenario
