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

}  // namespace

std::optional<SimplexMesh> triangulate_padded(const Eigen::MatrixXd& points, const Eigen::VectorXd& radii,
                                              const Mask& is_virtual, const PaddingGrid& grid,
                                              const TriangulateOptions& options, TriangulateReport* report,
                                              PaddedMeshReport* padded_report, std::string* why) {
  const auto start = std::chrono::steady_clock::now();
  auto refuse = [&](const std::string& reason) -> std::optional<SimplexMesh> {
    if (why) *why = reason;
    return std::nullopt;
  };
  if (points.rows() != 3) return refuse("structured padding is 3D only");
  const Eigen::Index n_all = points.cols();
  const Eigen::Vector3i size = grid.size;
  if ((size.array() < 2).any() || static_cast<double>(grid.node.size()) != static_cast<double>(size.prod()) ||
      !(grid.spacing > 0))
    return refuse("no padding grid");
  Eigen::Index n_true = 0;
  while (n_true < n_all && !is_virtual(n_true)) ++n_true;
  for (Eigen::Index i = n_true; i < n_all; ++i)
    if (!is_virtual(i)) return refuse("true nodes must come first");
  const double s = grid.spacing;
  const Eigen::Index sx = size.x(), sxy = static_cast<Eigen::Index>(size.x()) * size.y();
  auto gidx = [&](Eigen::Index i, Eigen::Index j, Eigen::Index k) { return i + sx * j + sxy * k; };

  // The hole: the left-out grid nodes, which must be a box of indices [hmin, hmax].
  Eigen::Vector3i hmin = size, hmax = Eigen::Vector3i::Constant(-1);
  Eigen::Index removed = 0;
  std::vector<std::array<int, 3>> ijk_of(static_cast<std::size_t>(n_all - n_true), {-1, -1, -1});
  for (Eigen::Index k = 0; k < size.z(); ++k)
    for (Eigen::Index j = 0; j < size.y(); ++j)
      for (Eigen::Index i = 0; i < size.x(); ++i) {
        const int v = grid.node[static_cast<std::size_t>(gidx(i, j, k))];
        if (v < 0) {
          ++removed;
          const int ijk[3] = {static_cast<int>(i), static_cast<int>(j), static_cast<int>(k)};
          for (int a = 0; a < 3; ++a) {
            hmin(a) = std::min(hmin(a), ijk[a]);
            hmax(a) = std::max(hmax(a), ijk[a]);
          }
        } else {
          if (v < n_true || v >= n_all) return refuse("grid node index out of range");
          ijk_of[static_cast<std::size_t>(v - n_true)] = {static_cast<int>(i), static_cast<int>(j), static_cast<int>(k)};
        }
      }
  if (removed == 0) return refuse("the padding grid has no hole");
  if (static_cast<double>(removed) != static_cast<double>((hmax - hmin + Eigen::Vector3i::Ones()).prod()))
    return refuse("the hole is not a box of grid nodes");
  if ((hmin.array() < 1).any() || (hmax.array() > size.array() - 2).any()) return refuse("the hole reaches the grid's boundary");
  // R: the cubes [r0, r1] touching the hole; its closure's grid nodes are [r0, r1 + 1] and the ones on
  // its boundary are all present.
  const Eigen::Vector3i r0 = hmin - Eigen::Vector3i::Ones(), r1 = hmax;
  const Eigen::Vector3i nc = size - Eigen::Vector3i::Ones();  // cubes per axis
  for (Eigen::Index v = n_true; v < n_all; ++v) {
    const auto& g = ijk_of[static_cast<std::size_t>(v - n_true)];
    if (g[0] < 0) return refuse("a virtual node is not on the grid map");
    for (int a = 0; a < 3; ++a)
      if (std::abs(points(a, v) - (grid.origin(a) + s * g[static_cast<std::size_t>(a)])) > 1e-9 * s)
        return refuse("virtual nodes are not exactly on the grid (jitter)");
  }
  for (Eigen::Index i = 0; i < n_true; ++i)
    for (int a = 0; a < 3; ++a) {
      const double lo = grid.origin(a) + s * r0(a), hi = grid.origin(a) + s * (r1(a) + 1);
      if (!(points(a, i) > lo && points(a, i) < hi)) return refuse("a true node lies outside the hole's cubes");
    }

  // Delaunay (regular) triangulation of the true nodes and the grid nodes on ∂R.
  std::vector<int> sub_to_node;
  sub_to_node.reserve(static_cast<std::size_t>(n_true) + 1024);
  for (Eigen::Index i = 0; i < n_true; ++i) sub_to_node.push_back(static_cast<int>(i));
  for (Eigen::Index k = r0.z(); k <= r1.z() + 1; ++k)
    for (Eigen::Index j = r0.y(); j <= r1.y() + 1; ++j)
      for (Eigen::Index i = r0.x(); i <= r1.x() + 1; ++i) {
        const bool on_boundary = i == r0.x() || i == r1.x() + 1 || j == r0.y() || j == r1.y() + 1 || k == r0.z() ||
                                 k == r1.z() + 1;
        if (!on_boundary) continue;
        sub_to_node.push_back(grid.node[static_cast<std::size_t>(gidx(i, j, k))]);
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
  sub_virtual.tail(n_sub - n_true).setOnes();
  TriangulateOptions sub_options = options;
  sub_options.hull_sliver_quality = 0;  // the hull is the box R, glued to the grid: nothing to peel
  TriangulateReport sub_report;
  const SimplexMesh sub = triangulate(sub_points, sub_radii, sub_virtual, sub_options, &sub_report);
  for (Eigen::Index i = n_true; i < n_sub; ++i)
    if (sub.host_cell(i) >= 0) return refuse("a grid node on the hole's boundary is hidden by the regular triangulation");

  // Hull facets of R: each must be half of a ∂R grid square. The cube across it learns which
  // diagonal the Delaunay side chose.
  const Eigen::Index ncubes = static_cast<Eigen::Index>(nc.x()) * nc.y() * nc.z();
  std::vector<std::uint8_t> kind(static_cast<std::size_t>(ncubes), 0);
  struct HullFacet {
    int cell, slot;       // R cell and the slot opposite the facet
    Eigen::Index cube;    // the cube across (−1: outside the grid)
    std::uint8_t corners; // the facet's corners in that cube
  };
  std::vector<HullFacet> hull;
  const Eigen::Index csx = nc.x(), csxy = static_cast<Eigen::Index>(nc.x()) * nc.y();
  for (Eigen::Index t = 0; t < sub.cell_count(); ++t)
    for (int k = 0; k < 4; ++k) {
      if (sub.neighbours(k, t) >= 0) continue;
      std::array<std::array<int, 3>, 3> g{};
      int m = 0;
      for (int j = 0; j < 4; ++j) {
        if (j == k) continue;
        const int local = sub.cells(j, t);
        if (local < n_true) return refuse("a true node lies on the hull of the hole");
        g[static_cast<std::size_t>(m++)] = ijk_of[static_cast<std::size_t>(sub_to_node[static_cast<std::size_t>(local)] - n_true)];
      }
      int axis = -1, side = 0;
      for (int a = 0; a < 3 && axis < 0; ++a) {
        const int v = g[0][static_cast<std::size_t>(a)];
        if (g[1][static_cast<std::size_t>(a)] != v || g[2][static_cast<std::size_t>(a)] != v) continue;
        if (v == r0(a)) {
          axis = a;
          side = 1;  // the cube across is below R on this axis; the facet is its high face
        } else if (v == r1(a) + 1) {
          axis = a;
          side = 0;
        }
      }
      if (axis < 0) return refuse("a hull facet of the hole is not on its box");
      Eigen::Vector3i cube;
      cube(axis) = side == 1 ? r0(axis) - 1 : r1(axis) + 1;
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
          if (off != 0 && off != 1) return refuse("a hull facet of the hole is not half a grid square");
          c |= off << b;
        }
        corner_list[p] = c;
        corners = static_cast<std::uint8_t>(corners | (1u << c));
      }
      if (__builtin_popcount(corners) != 3) return refuse("a degenerate hull facet on the hole's box");
      const bool inside_grid = cube(axis) >= 0 && cube(axis) < nc(axis);
      const Eigen::Index cube_index = inside_grid ? cube.x() + csx * cube.y() + csxy * cube.z() : -1;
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

  // Cell numbering: R's cells, then 6 per remaining cube in lexicographic order.
  auto in_r = [&](Eigen::Index i, Eigen::Index j, Eigen::Index k) {
    return i >= r0.x() && i <= r1.x() && j >= r0.y() && j <= r1.y() && k >= r0.z() && k <= r1.z();
  };
  const Eigen::Index r_cells = sub.cell_count();
  const Eigen::Index r_width = r1.x() - r0.x() + 1;
  std::vector<Eigen::Index> row_start(static_cast<std::size_t>(nc.y()) * nc.z() + 1, 0);
  for (Eigen::Index k = 0; k < nc.z(); ++k)
    for (Eigen::Index j = 0; j < nc.y(); ++j) {
      const bool hole_row = j >= r0.y() && j <= r1.y() && k >= r0.z() && k <= r1.z();
      const std::size_t row = static_cast<std::size_t>(j + nc.y() * k);
      row_start[row + 1] = row_start[row] + nc.x() - (hole_row ? r_width : 0);
    }
  const Eigen::Index structured_cubes = row_start.back();
  auto cube_ordinal = [&](Eigen::Index i, Eigen::Index j, Eigen::Index k) {
    const bool hole_row = j >= r0.y() && j <= r1.y() && k >= r0.z() && k <= r1.z();
    return row_start[static_cast<std::size_t>(j + nc.y() * k)] + i - (hole_row && i > r1.x() ? r_width : 0);
  };

  SimplexMesh mesh;
  mesh.dim = 3;
  mesh.points = points;
  mesh.is_virtual = is_virtual;
  mesh.host_cell = Eigen::VectorXi::Constant(n_all, -1);
  for (Eigen::Index i = 0; i < n_true; ++i) mesh.host_cell(i) = sub.host_cell(i);
  const Eigen::Index total = r_cells + 6 * structured_cubes;
  if (total > std::numeric_limits<int>::max()) return refuse("too many cells for 32-bit indices");
  mesh.cells.resize(4, total);
  mesh.neighbours.resize(4, total);
  // Tet q of a cube of split kind k is the same reference tet translated: pattern 6k + q.
  static_assert(6 * 7 <= 256, "cell patterns fit a byte");
  mesh.first_patterned_cell = r_cells;
  mesh.cell_pattern.resize(6 * structured_cubes);
  for (Eigen::Index t = 0; t < r_cells; ++t)
    for (int k = 0; k < 4; ++k) {
      mesh.cells(k, t) = sub_to_node[static_cast<std::size_t>(sub.cells(k, t))];
      mesh.neighbours(k, t) = sub.neighbours(k, t);
    }

  const auto& table = splits();
  const Eigen::Index rows = static_cast<Eigen::Index>(nc.y()) * nc.z();
#pragma omp parallel for schedule(dynamic, 16)
  for (Eigen::Index row = 0; row < rows; ++row) {
    const Eigen::Index j = row % nc.y(), k = row / nc.y();
    for (Eigen::Index i = 0; i < nc.x(); ++i) {
      if (in_r(i, j, k)) continue;
      const Eigen::Index cube = i + csx * j + csxy * k;
      const CubeSplit& split = table[kind[static_cast<std::size_t>(cube)]];
      const Eigen::Index base = r_cells + 6 * cube_ordinal(i, j, k);
      int corner_node[8];
      for (int c = 0; c < 8; ++c)
        corner_node[c] = grid.node[static_cast<std::size_t>(gidx(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1)))];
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
            } else if (in_r(other[0], other[1], other[2])) {
              nb = -2;  // glued below, from R's side
            } else {
              const auto mapped = static_cast<std::uint8_t>(side ? facet >> (1 << axis) : facet << (1 << axis));
              const Eigen::Index ocube = other[0] + csx * other[1] + csxy * other[2];
              const int p = find_tet(table[kind[static_cast<std::size_t>(ocube)]], mapped);
              nb = p < 0 ? -3 : static_cast<int>(r_cells + 6 * cube_ordinal(other[0], other[1], other[2]) + p);
            }
          }
          mesh.neighbours(v, base + q) = nb;
        }
      }
    }
  }
  // Glue R's hull facets to the cubes across.
  for (const HullFacet& h : hull) {
    if (h.cube < 0) continue;
    const Eigen::Index i = h.cube % csx, j = (h.cube / csx) % nc.y(), k = h.cube / csxy;
    const CubeSplit& split = table[kind[static_cast<std::size_t>(h.cube)]];
    const int q = find_tet(split, h.corners);
    if (q < 0) throw std::logic_error("triangulate_padded: no cube tet holds an R hull facet");
    const auto& tet = split.tet[static_cast<std::size_t>(q)];
    int slot = -1;
    for (int v = 0; v < 4; ++v)
      if (!((h.corners >> tet[static_cast<std::size_t>(v)]) & 1)) slot = v;
    const Eigen::Index cell = r_cells + 6 * cube_ordinal(i, j, k) + q;
    mesh.neighbours(slot, cell) = h.cell;
    mesh.neighbours(h.slot, h.cell) = static_cast<int>(cell);
  }
  bool broken = false;
#pragma omp parallel for schedule(static) reduction(|| : broken)
  for (Eigen::Index t = 0; t < total; ++t)
    for (int k = 0; k < 4; ++k) broken = broken || mesh.neighbours(k, t) < -1;
  if (broken) throw std::logic_error("triangulate_padded: unmatched facet between the Delaunay and the structured cells");
  mark_boundary_nodes(mesh);

  if (padded_report) {
    padded_report->delaunay_nodes = n_sub;
    padded_report->delaunay_cells = r_cells;
    padded_report->structured_cells = 6 * structured_cubes;
    padded_report->flipped_cubes = 0;
    for (auto c : kind) padded_report->flipped_cubes += c != 0;
  }
  if (report) {
    report->input_nodes = n_all;
    report->hidden_nodes = sub_report.hidden_nodes;
    report->peeled_cells = 0;
    report->orphan_nodes = sub_report.orphan_nodes;
    report->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return mesh;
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
