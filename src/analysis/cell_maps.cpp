#include "analysis/cell_maps.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "analysis/sphere_box.hpp"
#include "core/error.hpp"

namespace gh::analysis {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Number of cells of size a moved by s that fit in a length L, and the offset that centres them.
int cells_along(double length, double a, double s, double& first_lo) {
  if (length < a) return 0;
  const int n = static_cast<int>(std::floor((length - a) / s + 1e-9)) + 1;
  first_lo = 0.5 * (length - a - (n - 1) * s);
  return n;
}

void check_options(const CellMapOptions& o) {
  if (!(o.cell_size > 0) || !(o.cell_step > 0) || !(o.slice_thickness > 0))
    throw InputError("cell maps: cell size, cell step and slice thickness must be positive");
}

// Index range of cells [lo_k, lo_k + a] (lo_k = first + k·s) that overlap [c - r, c + r].
void overlapping(double c, double r, double first, double a, double s, int n, int& k0, int& k1) {
  k0 = std::max(0, static_cast<int>(std::ceil((c - r - a - first) / s)));
  k1 = std::min(n - 1, static_cast<int>(std::floor((c + r - first) / s)));
}

// The grains' extent in x, strip by strip in y: for strip k ([y0 + k·h, y0 + (k+1)·h]) the lowest and
// highest x reached by a sphere of the slice inside it (its chord's half-width at the strip's point
// nearest the centre). Strips no sphere reaches have lo = +inf, hi = -inf.
struct Envelope {
  double y0 = 0, h = 0;
  std::vector<double> lo, hi;
};

Envelope material_envelope(const Snapshot& snap, double z0, double z1, double y0, double y1, double h) {
  Envelope env{y0, h, {}, {}};
  const int n = std::max(1, static_cast<int>(std::ceil((y1 - y0) / h)));
  env.lo.assign(static_cast<std::size_t>(n), std::numeric_limits<double>::infinity());
  env.hi.assign(static_cast<std::size_t>(n), -std::numeric_limits<double>::infinity());
  for (Eigen::Index p = 0; p < snap.size(); ++p) {
    const Vec3 c = snap.centre.col(p);
    const double r = snap.radius(p);
    if (c.z() + r <= z0 || c.z() - r >= z1) continue;
    const int k0 = std::max(0, static_cast<int>(std::floor((c.y() - r - y0) / h)));
    const int k1 = std::min(n - 1, static_cast<int>(std::floor((c.y() + r - y0) / h)));
    for (int k = k0; k <= k1; ++k) {
      const double lo = y0 + k * h, hi = lo + h;
      if (c.y() + r <= lo || c.y() - r >= hi) continue;
      const double dy = c.y() < lo ? lo - c.y() : c.y() > hi ? c.y() - hi : 0.0;
      const double half = std::sqrt(std::max(0.0, r * r - dy * dy));
      env.lo[static_cast<std::size_t>(k)] = std::min(env.lo[static_cast<std::size_t>(k)], c.x() - half);
      env.hi[static_cast<std::size_t>(k)] = std::max(env.hi[static_cast<std::size_t>(k)], c.x() + half);
    }
  }
  return env;
}

// Whether [x0, x1] × [y0, y1] lies inside the envelope, within `tol` (strips meeting the cell only
// within `tol` of its lower or upper edge do not count).
bool inside(const Envelope& env, double x0, double x1, double y0, double y1, double tol) {
  const int n = static_cast<int>(env.lo.size());
  const int k0 = std::max(0, static_cast<int>(std::floor((y0 + tol - env.y0) / env.h)));
  const int k1 = std::min(n - 1, static_cast<int>(std::floor((y1 - tol - env.y0) / env.h)));
  for (int k = k0; k <= k1; ++k)
    if (env.lo[static_cast<std::size_t>(k)] > x0 + tol || env.hi[static_cast<std::size_t>(k)] < x1 - tol) return false;
  return true;
}

}  // namespace

CellMaps compute_cell_maps(const Snapshot& snap, const CellMapOptions& o) {
  check_options(o);
  const Box& box = snap.box;
  // 2D: the slice is the whole layer, and a disc holds its area in a cell times the layer's thickness.
  const bool planar = snap.dimension == 2;
  const double a = o.cell_size, s = o.cell_step, t = planar ? box.size().z() : o.slice_thickness;
  const double zc = planar ? 0.5 * (box.lo.z() + box.hi.z()) : o.slice_centre.value_or(0.5 * (box.lo.z() + box.hi.z()));
  CellMaps m;
  m.cell_size = a;
  m.slice_z0 = zc - 0.5 * t;
  m.slice_z1 = zc + 0.5 * t;
  if (m.slice_z0 < box.lo.z() - 1e-12 || m.slice_z1 > box.hi.z() + 1e-12)
    throw InputError(snap.source + ": the averaging slice [" + std::to_string(m.slice_z0) + ", " +
                     std::to_string(m.slice_z1) + "] m leaves the specimen box in z");
  // In x the grid spans the box, or the grains of the slice where they bulge out of it by more than
  // a largest diameter (behind a membrane the box holds its mean positions; a sliding block leaves
  // it far). Grains sticking out of a wall by a fraction of a radius do not widen it.
  double x_lo = box.lo.x(), x_hi = box.hi.x();
  if (o.clip_to_material) {
    const double d_max = 2 * snap.radius.maxCoeff();
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (Eigen::Index p = 0; p < snap.size(); ++p) {
      const double z = snap.centre(2, p), r = snap.radius(p);
      if (z + r <= m.slice_z0 || z - r >= m.slice_z1) continue;
      lo = std::min(lo, snap.centre(0, p) - r);
      hi = std::max(hi, snap.centre(0, p) + r);
    }
    if (lo < x_lo - d_max) x_lo = lo;
    if (hi > x_hi + d_max) x_hi = hi;
  }
  double fx = 0, fy = 0;
  const int nx = cells_along(x_hi - x_lo, a, s, fx);
  const int ny = cells_along(box.size().y(), a, s, fy);
  if (nx < 1 || ny < 1) throw InputError(snap.source + ": the averaging cell is larger than the specimen");
  const double first_x = x_lo + fx, first_y = box.lo.y() + fy;  // lower corner of cell (0, 0)
  m.grid = {first_x + 0.5 * a, first_y + 0.5 * a, s, s, nx, ny};

  Eigen::ArrayXXd solid = Eigen::ArrayXXd::Zero(nx, ny);
  Eigen::ArrayXXd rot_weighted = Eigen::ArrayXXd::Zero(nx, ny);
  Eigen::ArrayXXd centres = Eigen::ArrayXXd::Zero(nx, ny), contacts = Eigen::ArrayXXd::Zero(nx, ny);
  Eigen::ArrayXXd loaded = Eigen::ArrayXXd::Zero(nx, ny), loaded_contacts = Eigen::ArrayXXd::Zero(nx, ny);
  for (Eigen::Index p = 0; p < snap.size(); ++p) {
    const Vec3 c = snap.centre.col(p);
    const double r = snap.radius(p);
    if (c.z() + r <= m.slice_z0 || c.z() - r >= m.slice_z1) continue;
    const double omega = snap.rotation.col(p).norm();
    const bool centre_in_slice = c.z() >= m.slice_z0 && c.z() < m.slice_z1;
    int i0, i1, j0, j1;
    overlapping(c.x(), r, first_x, a, s, nx, i0, i1);
    overlapping(c.y(), r, first_y, a, s, ny, j0, j1);
    for (int i = i0; i <= i1; ++i) {
      for (int j = j0; j <= j1; ++j) {
        Box cell;
        cell.lo = Vec3(first_x + i * s, first_y + j * s, m.slice_z0);
        cell.hi = Vec3(cell.lo.x() + a, cell.lo.y() + a, m.slice_z1);
        const double v = planar ? t * disc_rectangle_area(c.x(), c.y(), r, cell.lo.x(), cell.hi.x(), cell.lo.y(), cell.hi.y())
                                : sphere_box_volume(c, r, cell);
        solid(i, j) += v;
        rot_weighted(i, j) += v * omega;
        // Coordination is a property of the whole sphere: count it once, in the cells holding its centre.
        if (centre_in_slice && c.x() >= cell.lo.x() && c.x() < cell.hi.x() && c.y() >= cell.lo.y() &&
            c.y() < cell.hi.y()) {
          centres(i, j) += 1;
          contacts(i, j) += snap.contacts(p);
          if (snap.contacts(p) >= kMinContactsNonRattler) {
            loaded(i, j) += 1;
            loaded_contacts(i, j) += snap.contacts(p);
          }
        }
      }
    }
  }
  const double cell_volume = a * a * t;
  m.void_ratio = (solid > 0).select((cell_volume - solid) / solid, kNaN);
  m.rotation = (solid > 0).select(rot_weighted / solid, kNaN);
  m.coordination = (centres > 0).select(contacts / centres, kNaN);
  m.coordination_no_rattlers = (loaded > 0).select(loaded_contacts / loaded, kNaN);
  if (o.clip_to_material) {
    // Strips a quarter of the smallest radius high follow the outer grains' shape; the envelope is
    // as rough as they are, so a cell may stick out of it by up to the smallest radius (as a cell at
    // a rigid wall holds the wall's gaps between grains).
    const double r_min = snap.radius.minCoeff();
    const Envelope env = material_envelope(snap, m.slice_z0, m.slice_z1, first_y, first_y + (ny - 1) * s + a, 0.25 * r_min);
    const double tol = r_min;
    for (int i = 0; i < nx; ++i)
      for (int j = 0; j < ny; ++j) {
        const double x0 = first_x + i * s, y0 = first_y + j * s;
        if (inside(env, x0, x0 + a, y0, y0 + a, tol)) continue;
        m.void_ratio(i, j) = m.rotation(i, j) = m.coordination(i, j) = m.coordination_no_rattlers(i, j) = kNaN;
        ++m.cells_outside;
      }
  }
  return m;
}

Coordination coordination(const Eigen::VectorXi& contacts) {
  Coordination z;
  z.spheres = contacts.size();
  long sum = 0, sum_loaded = 0;
  for (Eigen::Index i = 0; i < contacts.size(); ++i) {
    sum += contacts(i);
    if (contacts(i) < kMinContactsNonRattler) ++z.rattlers;
    else sum_loaded += contacts(i);
  }
  z.mean = z.spheres > 0 ? static_cast<double>(sum) / z.spheres : kNaN;
  const long loaded = z.spheres - z.rattlers;
  z.mean_no_rattlers = loaded > 0 ? static_cast<double>(sum_loaded) / loaded : kNaN;
  return z;
}

}  // namespace gh::analysis
