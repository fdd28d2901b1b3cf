#include "analysis/cell_maps.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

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

}  // namespace

CellMaps compute_cell_maps(const Snapshot& snap, const CellMapOptions& o) {
  check_options(o);
  const Box& box = snap.box;
  const double a = o.cell_size, s = o.cell_step, t = o.slice_thickness;
  const double zc = o.slice_centre.value_or(0.5 * (box.lo.z() + box.hi.z()));
  CellMaps m;
  m.cell_size = a;
  m.slice_z0 = zc - 0.5 * t;
  m.slice_z1 = zc + 0.5 * t;
  if (m.slice_z0 < box.lo.z() - 1e-12 || m.slice_z1 > box.hi.z() + 1e-12)
    throw InputError(snap.source + ": the averaging slice [" + std::to_string(m.slice_z0) + ", " +
                     std::to_string(m.slice_z1) + "] m leaves the specimen box in z");
  double fx = 0, fy = 0;
  const int nx = cells_along(box.size().x(), a, s, fx);
  const int ny = cells_along(box.size().y(), a, s, fy);
  if (nx < 1 || ny < 1) throw InputError(snap.source + ": the averaging cell is larger than the specimen");
  const double first_x = box.lo.x() + fx, first_y = box.lo.y() + fy;  // lower corner of cell (0, 0)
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
        const double v = sphere_box_volume(c, r, cell);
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
