#include "mesh/structured.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <tuple>

namespace gh::mesh {

namespace {


// Corner c (0..7) of a grid cube sits at offset ((c>>0)&1, (c>>1)&1, (c>>2)&1). Face f = 2a + σ is the
// face whose corners have bit a equal to σ. A cube is split into 6 tetrahedra by coning from one
// corner (the apex, 0 or 7) over the two triangles of each of the three faces away from it.
struct CubeSplit {
  std::array<std::array<int, 4>, 6> tet{};  // corners, positively oriented
  std::array<std::uint8_t, 6> mask{};       // bit c set if corner c is in the tet
};

constexpr std::uint8_t kBitSet[3] = {0xAA, 0xCC, 0xF0};  // corners with bit a = 1

std::array<int, 4> face_corners(int f) {
  const int a = f / 2, s = f % 2;
  std::array<int, 4> c{};
  int n = 0;
  for (int k = 0; k < 8; ++k)
    if (((k >> a) & 1) == s) c[static_cast<std::size_t>(n++)] = k;
  return c;
}

// Kind 0: Kuhn (apex 7, every face split by the diagonal through corner 0 or 7). Kind 1 + f: face f
// split by the other diagonal; the apex is the main-diagonal end not on face f.
CubeSplit make_split(int kind) {
  const int flipped = kind - 1;
  const int apex = flipped >= 0 && flipped % 2 == 1 ? 0 : 7;
  const int away = apex == 7 ? 0 : 1;
  CubeSplit s;
  int q = 0;
  for (int a = 0; a < 3; ++a) {
    const int f = 2 * a + away;
    const auto c = face_corners(f);
    // The Kuhn diagonal of face f runs through corner 0 (σ = 0) or 7 (σ = 1); the opposite pair of
    // that face is the other diagonal.
    const int kuhn_end = away == 0 ? 0 : 7;
    int d0 = kuhn_end, d1 = kuhn_end ^ (7 ^ (1 << a));
    if (f == flipped) {
      // the two face corners not on the Kuhn diagonal
      int others[2], m = 0;
      for (int k : c)
        if (k != kuhn_end && k != (kuhn_end ^ (7 ^ (1 << a)))) others[m++] = k;
      d0 = others[0];
      d1 = others[1];
    }
    for (int k : c) {
      if (k == d0 || k == d1) continue;
      std::array<int, 4> t = {apex, d0, d1, k};
      auto pos = [](int corner) { return Eigen::Vector3d((corner >> 0) & 1, (corner >> 1) & 1, (corner >> 2) & 1); };
      Eigen::Matrix3d e;
      for (int j = 0; j < 3; ++j) e.col(j) = pos(t[static_cast<std::size_t>(j + 1)]) - pos(t[0]);
      if (e.determinant() < 0) std::swap(t[1], t[2]);
      s.tet[static_cast<std::size_t>(q)] = t;
      std::uint8_t m = 0;
      for (int v : t) m = static_cast<std::uint8_t>(m | (1u << v));
      s.mask[static_cast<std::size_t>(q)] = m;
      ++q;
    }
  }
  return s;
}

const std::array<CubeSplit, 7>& splits() {
  static const std::array<CubeSplit, 7> table = [] {
    std::array<CubeSplit, 7> t{};
    for (int k = 0; k < 7; ++k) t[static_cast<std::size_t>(k)] = make_split(k);
    return t;
  }();
  return table;
}

int find_tet(const CubeSplit& s, std::uint8_t facet) {
  for (int q = 0; q < 6; ++q)
    if ((s.mask[static_cast<std::size_t>(q)] & facet) == facet) return q;
  return -1;
}

// The layout triangulate_padded needs, checked: the grid, the hole (left-out grid nodes, a box of
// indices) and R, the box of cubes [r0, r1] touching it, which must hold every true node.
struct HoleLayout {
  Eigen::Index n_true = 0, n_all = 0;
  Eigen::Vector3i size, r0, r1, nc;        // grid nodes per axis; R's cubes; cubes per axis
  std::vector<std::array<int, 3>> ijk_of;  // grid indices of each virtual node (node − n_true)

  Eigen::Index node_index(Eigen::Index i, Eigen::Index j, Eigen::Index k) const {
    return i + size.x() * j + static_cast<Eigen::Index>(size.x()) * size.y() * k;
  }
  Eigen::Index cube_index(Eigen::Index i, Eigen::Index j, Eigen::Index k) const {
    return i + nc.x() * j + static_cast<Eigen::Index>(nc.x()) * nc.y() * k;
  }
  bool in_r(Eigen::Index i, Eigen::Index j, Eigen::Index k) const {
    return i >= r0.x() && i <= r1.x() && j >= r0.y() && j <= r1.y() && k >= r0.z() && k <= r1.z();
  }
};

std::optional<HoleLayout> find_hole(const Eigen::MatrixXd& points, const Mask& is_virtual, const PaddingGrid& grid, std::string& why) {
  auto refuse = [&](const char* reason) -> std::optional<HoleLayout> {
    why = reason;
    return std::nullopt;
  };
  if (points.rows() != 3) return refuse("structured padding is 3D only");
  HoleLayout h;
  h.n_all = points.cols();
  h.size = grid.size;
  if ((h.size.array() < 2).any() || static_cast<double>(grid.node.size()) != static_cast<double>(h.size.prod()) || !(grid.spacing > 0))
    return refuse("no padding grid");
  while (h.n_true < h.n_all && !is_virtual(h.n_true)) ++h.n_true;
  for (Eigen::Index i = h.n_true; i < h.n_all; ++i)
    if (!is_virtual(i)) return refuse("true nodes must come first");
  const double s = grid.spacing;

  Eigen::Vector3i hmin = h.size, hmax = Eigen::Vector3i::Constant(-1);
  Eigen::Index removed = 0;
  h.ijk_of.assign(static_cast<std::size_t>(h.n_all - h.n_true), {-1, -1, -1});
  for (Eigen::Index k = 0; k < h.size.z(); ++k)
    for (Eigen::Index j = 0; j < h.size.y(); ++j)
      for (Eigen::Index i = 0; i < h.size.x(); ++i) {
        const int v = grid.node[static_cast<std::size_t>(h.node_index(i, j, k))];
        if (v < 0) {
          ++removed;
          const int ijk[3] = {static_cast<int>(i), static_cast<int>(j), static_cast<int>(k)};
          for (int a = 0; a < 3; ++a) {
            hmin(a) = std::min(hmin(a), ijk[a]);
            hmax(a) = std::max(hmax(a), ijk[a]);
          }
        } else {
          if (v < h.n_true || v >= h.n_all) return refuse("grid node index out of range");
          h.ijk_of[static_cast<std::size_t>(v - h.n_true)] = {static_cast<int>(i), static_cast<int>(j), static_cast<int>(k)};
        }
      }
  if (removed == 0) return refuse("the padding grid has no hole");
  if (static_cast<double>(removed) != static_cast<double>((hmax - hmin + Eigen::Vector3i::Ones()).prod()))
    return refuse("the hole is not a box of grid nodes");
  if ((hmin.array() < 1).any() || (hmax.array() > h.size.array() - 2).any()) return refuse("the hole reaches the grid's boundary");
  // R: the cubes [r0, r1] touching the hole; its closure's grid nodes are [r0, r1 + 1] and the ones on
  // its boundary are all present.
  h.r0 = hmin - Eigen::Vector3i::Ones();
  h.r1 = hmax;
  h.nc = h.size - Eigen::Vector3i::Ones();
  for (Eigen::Index v = h.n_true; v < h.n_all; ++v) {
    const auto& g = h.ijk_of[static_cast<std::size_t>(v - h.n_true)];
    if (g[0] < 0) return refuse("a virtual node is not on the grid map");
    for (int a = 0; a < 3; ++a)
      if (std::abs(points(a, v) - (grid.origin(a) + s * g[static_cast<std::size_t>(a)])) > 1e-9 * s)
        return refuse("virtual nodes are not exactly on the grid (jitter)");
  }
  for (Eigen::Index i = 0; i < h.n_true; ++i)
    for (int a = 0; a < 3; ++a) {
      const double lo = grid.origin(a) + s * h.r0(a), hi = grid.origin(a) + s * (h.r1(a) + 1);
      if (!(points(a, i) > lo && points(a, i) < hi)) return refuse("a true node lies outside the hole's cubes");
    }
  return h;
}

// R meshed: the Delaunay (regular) triangulation of the true nodes and the grid nodes on ∂R.
struct CoreMesh {
  std::vector<int> sub_to_node;  // its node → the padded mesh's node
  SimplexMesh sub;
  TriangulateReport report;
};

std::optional<CoreMesh> triangulate_core(const Eigen::MatrixXd& points, const Eigen::VectorXd& radii, const PaddingGrid& grid,
                                         const HoleLayout& h, const TriangulateOptions& options, std::string& why) {
  CoreMesh core;
  std::vector<int>& sub_to_node = core.sub_to_node;
  sub_to_node.reserve(static_cast<std::size_t>(h.n_true) + 1024);
  for (Eigen::Index i = 0; i < h.n_true; ++i) sub_to_node.push_back(static_cast<int>(i));
  for (Eigen::Index k = h.r0.z(); k <= h.r1.z() + 1; ++k)
    for (Eigen::Index j = h.r0.y(); j <= h.r1.y() + 1; ++j)
      for (Eigen::Index i = h.r0.x(); i <= h.r1.x() + 1; ++i) {
        const bool on_boundary = i == h.r0.x() || i == h.r1.x() + 1 || j == h.r0.y() || j == h.r1.y() + 1 || k == h.r0.z() ||
                                 k == h.r1.z() + 1;
        if (!on_boundary) continue;
        sub_to_node.push_back(grid.node[static_cast<std::size_t>(h.node_index(i, j, k))]);
      }
  const Eigen::Index n_sub = static_cast<Eigen::Index>(sub_to_node.size());
  Eigen::MatrixXd sub_points(3, n_sub);
  Eigen::VectorXd sub_radii;
  if (options.kind == Kind::regular) sub_radii.resize(n_sub);
  for (Eigen::Index i = 0; i < n_sub; ++i) {
    sub_points.col(i) = points.col(sub_to_node[static_cast<std::size_t>(i)]);
    if (options.kind == Kind::regular) sub_radii(i) = radii(sub_to_node[static_cast<std::size_t>(i)]);
  }
  Mask sub_virtual = Mask::Zero(n_sub);
  sub_virtual.tail(n_sub - h.n_true).setOnes();
  TriangulateOptions sub_options = options;
  sub_options.hull_sliver_quality = 0;  // the hull is the box R, glued to the grid: nothing to peel
  core.sub = triangulate(sub_points, sub_radii, sub_virtual, sub_options, &core.report);
  for (Eigen::Index i = h.n_true; i < n_sub; ++i)
    if (core.sub.host_cell(i) >= 0) {
      why = "a grid node on the hole's boundary is hidden by the regular triangulation";
      return std::nullopt;
    }
  return core;
}

// A hull facet of R: the R cell, its slot opposite the facet, the cube across (−1: outside the
// grid) and the facet's corners in that cube.
struct HullFacet {
  int cell, slot;
  Eigen::Index cube;
  std::uint8_t corners;
};

// Each hull facet of R must be half of a ∂R grid square; the cube across learns which diagonal the
// Delaunay side chose: kind[cube] = 1 + its face when that is not the Kuhn diagonal. "" or why not.
std::string match_hull(const CoreMesh& core, const HoleLayout& h, std::vector<std::uint8_t>& kind, std::vector<HullFacet>& hull) {
  const SimplexMesh& sub = core.sub;
  for (Eigen::Index t = 0; t < sub.cell_count(); ++t)
    for (int k = 0; k < 4; ++k) {
      if (sub.neighbours(k, t) >= 0) continue;
      std::array<std::array<int, 3>, 3> g{};
      int m = 0;
      for (int j = 0; j < 4; ++j) {
        if (j == k) continue;
        const int local = sub.cells(j, t);
        if (local < h.n_true) return "a true node lies on the hull of the hole";
        g[static_cast<std::size_t>(m++)] = h.ijk_of[static_cast<std::size_t>(core.sub_to_node[static_cast<std::size_t>(local)] - h.n_true)];
      }
      int axis = -1, side = 0;
      for (int a = 0; a < 3 && axis < 0; ++a) {
        const int v = g[0][static_cast<std::size_t>(a)];
        if (g[1][static_cast<std::size_t>(a)] != v || g[2][static_cast<std::size_t>(a)] != v) continue;
        if (v == h.r0(a)) {
          axis = a;
          side = 1;  // the cube across is below R on this axis; the facet is its high face
        } else if (v == h.r1(a) + 1) {
          axis = a;
          side = 0;
        }
      }
      if (axis < 0) return "a hull facet of the hole is not on its box";
      Eigen::Vector3i cube;
      cube(axis) = side == 1 ? h.r0(axis) - 1 : h.r1(axis) + 1;
      for (int b = 0; b < 3; ++b) {
        if (b == axis) continue;
        cube(b) = std::min({g[0][static_cast<std::size_t>(b)], g[1][static_cast<std::size_t>(b)], g[2][static_cast<std::size_t>(b)]});
      }
      std::uint8_t corners = 0;
      int corner_list[3];
      for (int p = 0; p < 3; ++p) {
        int c = side << axis;
        for (int b = 0; b < 3; ++b) {
          if (b == axis) continue;
          const int off = g[static_cast<std::size_t>(p)][static_cast<std::size_t>(b)] - cube(b);
          if (off != 0 && off != 1) return "a hull facet of the hole is not half a grid square";
          c |= off << b;
        }
        corner_list[p] = c;
        corners = static_cast<std::uint8_t>(corners | (1u << c));
      }
      if (__builtin_popcount(corners) != 3) return "a degenerate hull facet on the hole's box";
      const bool inside_grid = cube(axis) >= 0 && cube(axis) < h.nc(axis);
      const Eigen::Index cube_index = inside_grid ? h.cube_index(cube.x(), cube.y(), cube.z()) : -1;
      if (inside_grid) {
        // The facet's diagonal: its two corners that differ on both in-plane axes.
        const int across = 7 ^ (1 << axis);
        bool kuhn = false;
        for (int p = 0; p < 3; ++p)
          for (int q = p + 1; q < 3; ++q)
            if ((corner_list[p] ^ corner_list[q]) == across)
              kuhn = corner_list[p] == 0 || corner_list[p] == 7 || corner_list[q] == 0 || corner_list[q] == 7;
        if (!kuhn) kind[static_cast<std::size_t>(cube_index)] = static_cast<std::uint8_t>(1 + 2 * axis + side);
      }
      hull.push_back({static_cast<int>(t), k, cube_index, corners});
    }
  return "";
}

// Cell numbering: R's cells, then 6 per remaining cube in lexicographic order.
struct CubeNumbering {
  const HoleLayout* h;
  Eigen::Index r_width = 0;
  std::vector<Eigen::Index> row_start;  // first ordinal of each (j, k) row of cubes

  explicit CubeNumbering(const HoleLayout& layout) : h(&layout), r_width(layout.r1.x() - layout.r0.x() + 1) {
    const Eigen::Vector3i& nc = layout.nc;
    row_start.assign(static_cast<std::size_t>(nc.y()) * nc.z() + 1, 0);
    for (Eigen::Index k = 0; k < nc.z(); ++k)
      for (Eigen::Index j = 0; j < nc.y(); ++j) {
        const std::size_t row = static_cast<std::size_t>(j + nc.y() * k);
        row_start[row + 1] = row_start[row] + nc.x() - (hole_row(j, k) ? r_width : 0);
      }
  }
  bool hole_row(Eigen::Index j, Eigen::Index k) const { return j >= h->r0.y() && j <= h->r1.y() && k >= h->r0.z() && k <= h->r1.z(); }
  Eigen::Index structured_cubes() const { return row_start.back(); }
  Eigen::Index ordinal(Eigen::Index i, Eigen::Index j, Eigen::Index k) const {
    return row_start[static_cast<std::size_t>(j + h->nc.y() * k)] + i - (hole_row(j, k) && i > h->r1.x() ? r_width : 0);
  }
};

// The 6 tetrahedra of every cube outside R, with their neighbours among themselves (−2 where the
// neighbour is an R cell: glued by glue_hull).
void fill_structured_cells(SimplexMesh& mesh, const HoleLayout& h, const PaddingGrid& grid, const std::vector<std::uint8_t>& kind,
                           const CubeNumbering& number, Eigen::Index r_cells) {
  const auto& table = splits();
  const Eigen::Vector3i& nc = h.nc;
  const Eigen::Index rows = static_cast<Eigen::Index>(nc.y()) * nc.z();
#pragma omp parallel for schedule(dynamic, 16)
  for (Eigen::Index row = 0; row < rows; ++row) {
    const Eigen::Index j = row % nc.y(), k = row / nc.y();
    for (Eigen::Index i = 0; i < nc.x(); ++i) {
      if (h.in_r(i, j, k)) continue;
      const Eigen::Index cube = h.cube_index(i, j, k);
      const CubeSplit& split = table[kind[static_cast<std::size_t>(cube)]];
      const Eigen::Index base = r_cells + 6 * number.ordinal(i, j, k);
      int corner_node[8];
      for (int c = 0; c < 8; ++c)
        corner_node[c] = grid.node[static_cast<std::size_t>(h.node_index(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1)))];
      const Eigen::Index ijk[3] = {i, j, k};
      for (int q = 0; q < 6; ++q) {
        const auto& tet = split.tet[static_cast<std::size_t>(q)];
        for (int v = 0; v < 4; ++v) mesh.cells(v, base + q) = corner_node[tet[static_cast<std::size_t>(v)]];
        mesh.cell_pattern(base + q - r_cells) = static_cast<std::uint8_t>(6 * kind[static_cast<std::size_t>(cube)] + q);
        for (int v = 0; v < 4; ++v) {
          const auto facet = static_cast<std::uint8_t>(split.mask[static_cast<std::size_t>(q)] & ~(1u << tet[static_cast<std::size_t>(v)]));
          int axis = -1, side = 0;
          for (int a = 0; a < 3; ++a) {
            if ((facet & kBitSet[a]) == 0) { axis = a; side = 0; break; }
            if ((facet & ~kBitSet[a] & 0xFF) == 0) { axis = a; side = 1; break; }
          }
          int nb = -1;
          if (axis < 0) {  // inside the cube
            for (int p = 0; p < 6; ++p)
              if (p != q && (split.mask[static_cast<std::size_t>(p)] & facet) == facet) nb = static_cast<int>(base + p);
          } else {
            Eigen::Index other[3] = {ijk[0], ijk[1], ijk[2]};
            other[axis] += side ? 1 : -1;
            if (other[axis] < 0 || other[axis] >= nc(axis)) {
              nb = -1;  // the padded box's outer boundary
            } else if (h.in_r(other[0], other[1], other[2])) {
              nb = -2;  // glued below, from R's side
            } else {
              const auto mapped = static_cast<std::uint8_t>(side ? facet >> (1 << axis) : facet << (1 << axis));
              const Eigen::Index ocube = h.cube_index(other[0], other[1], other[2]);
              const int p = find_tet(table[kind[static_cast<std::size_t>(ocube)]], mapped);
              nb = p < 0 ? -3 : static_cast<int>(r_cells + 6 * number.ordinal(other[0], other[1], other[2]) + p);
            }
          }
          mesh.neighbours(v, base + q) = nb;
        }
      }
    }
  }
}

// R's hull facets glued to the cubes across; then every facet must be matched.
void glue_hull(SimplexMesh& mesh, const std::vector<HullFacet>& hull, const HoleLayout& h, const std::vector<std::uint8_t>& kind,
               const CubeNumbering& number, Eigen::Index r_cells) {
  const auto& table = splits();
  const Eigen::Index csx = h.nc.x(), csxy = static_cast<Eigen::Index>(h.nc.x()) * h.nc.y();
  for (const HullFacet& f : hull) {
    if (f.cube < 0) continue;
    const Eigen::Index i = f.cube % csx, j = (f.cube / csx) % h.nc.y(), k = f.cube / csxy;
    const CubeSplit& split = table[kind[static_cast<std::size_t>(f.cube)]];
    const int q = find_tet(split, f.corners);
    if (q < 0) throw std::logic_error("triangulate_padded: no cube tet holds an R hull facet");
    const auto& tet = split.tet[static_cast<std::size_t>(q)];
    int slot = -1;
    for (int v = 0; v < 4; ++v)
      if (!((f.corners >> tet[static_cast<std::size_t>(v)]) & 1)) slot = v;
    const Eigen::Index cell = r_cells + 6 * number.ordinal(i, j, k) + q;
    mesh.neighbours(slot, cell) = f.cell;
    mesh.neighbours(f.slot, f.cell) = static_cast<int>(cell);
  }
  bool broken = false;
  const Eigen::Index total = mesh.cell_count();
#pragma omp parallel for schedule(static) reduction(|| : broken)
  for (Eigen::Index t = 0; t < total; ++t)
    for (int k = 0; k < 4; ++k) broken = broken || mesh.neighbours(k, t) < -1;
  if (broken) throw std::logic_error("triangulate_padded: unmatched facet between the Delaunay and the structured cells");
}

}  // namespace

PaddedMesh triangulate_padded(const Eigen::MatrixXd& points, const Eigen::VectorXd& radii, const Mask& is_virtual,
                              const PaddingGrid& grid, const TriangulateOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  PaddedMesh out;
  const std::optional<HoleLayout> layout = find_hole(points, is_virtual, grid, out.why);
  if (!layout) return out;
  const HoleLayout& h = *layout;
  const std::optional<CoreMesh> core = triangulate_core(points, radii, grid, h, options, out.why);
  if (!core) return out;
  std::vector<std::uint8_t> kind(static_cast<std::size_t>(h.nc.x()) * h.nc.y() * h.nc.z(), 0);  // split of each cube
  std::vector<HullFacet> hull;
  if (out.why = match_hull(*core, h, kind, hull); !out.why.empty()) return out;

  const CubeNumbering number(h);
  const Eigen::Index r_cells = core->sub.cell_count();
  const Eigen::Index total = r_cells + 6 * number.structured_cubes();
  if (total > std::numeric_limits<int>::max()) {
    out.why = "too many cells for 32-bit indices";
    return out;
  }
  SimplexMesh mesh;
  mesh.dim = 3;
  mesh.points = points;
  mesh.is_virtual = is_virtual;
  mesh.host_cell = Eigen::VectorXi::Constant(h.n_all, -1);
  for (Eigen::Index i = 0; i < h.n_true; ++i) mesh.host_cell(i) = core->sub.host_cell(i);
  mesh.cells.resize(4, total);
  mesh.neighbours.resize(4, total);
  // Tet q of a cube of split kind k is the same reference tet translated: pattern 6k + q.
  static_assert(6 * 7 <= 256, "cell patterns fit a byte");
  mesh.first_patterned_cell = r_cells;
  mesh.cell_pattern.resize(6 * number.structured_cubes());
  for (Eigen::Index t = 0; t < r_cells; ++t)
    for (int k = 0; k < 4; ++k) {
      mesh.cells(k, t) = core->sub_to_node[static_cast<std::size_t>(core->sub.cells(k, t))];
      mesh.neighbours(k, t) = core->sub.neighbours(k, t);
    }
  fill_structured_cells(mesh, h, grid, kind, number, r_cells);
  glue_hull(mesh, hull, h, kind, number, r_cells);
  mark_boundary_nodes(mesh);

  out.padded.delaunay_nodes = static_cast<Eigen::Index>(core->sub_to_node.size());
  out.padded.delaunay_cells = r_cells;
  out.padded.structured_cells = 6 * number.structured_cubes();
  for (auto c : kind) out.padded.flipped_cubes += c != 0;
  out.report.input_nodes = h.n_all;
  out.report.hidden_nodes = core->report.hidden_nodes;
  out.report.peeled_cells = 0;
  out.report.orphan_nodes = core->report.orphan_nodes;
  out.report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  out.mesh = std::move(mesh);
  return out;
}

Eigen::Index count_nonconforming_facets(const SimplexMesh& mesh) {
  const int d = mesh.dim;
  using Key = std::array<int, 3>;
  std::vector<std::tuple<Key, int, int>> facets;
  facets.reserve(static_cast<std::size_t>(mesh.cell_count()) * static_cast<std::size_t>(d + 1));
  for (Eigen::Index t = 0; t < mesh.cell_count(); ++t)
    for (int k = 0; k <= d; ++k) {
      Key key = {-1, -1, -1};  // 2D: the third entry stays −1
      int m = 0;
      for (int j = 0; j <= d; ++j)
        if (j != k) key[static_cast<std::size_t>(m++)] = mesh.cells(j, t);
      if (key[0] > key[1]) std::swap(key[0], key[1]);
      if (key[1] > key[2]) std::swap(key[1], key[2]);
      if (key[0] > key[1]) std::swap(key[0], key[1]);
      facets.emplace_back(key, static_cast<int>(t), k);
    }
  std::sort(facets.begin(), facets.end());
  Eigen::Index bad = 0;
  for (std::size_t p = 0; p < facets.size();) {
    std::size_t q = p;
    while (q < facets.size() && std::get<0>(facets[q]) == std::get<0>(facets[p])) ++q;
    const auto [key, t, k] = facets[p];
    if (q - p == 1) {
      bad += mesh.neighbours(k, t) != -1;
    } else if (q - p == 2) {
      const auto [key2, t2, k2] = facets[p + 1];
      bad += mesh.neighbours(k, t) != t2 || mesh.neighbours(k2, t2) != t;
    } else {
      bad += static_cast<Eigen::Index>(q - p);
    }
    p = q;
  }
  return bad;
}

}  // namespace gh::mesh
