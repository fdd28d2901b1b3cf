#include "analysis/micromechanics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "core/error.hpp"
#include "core/ordered_sum.hpp"
#include "dem/micromechanics.hpp"

namespace gh::analysis {

std::vector<dem::ContactForce> contact_forces(const Snapshot& snap, const io::ContactTable& t, const std::string& source) {
  std::unordered_map<std::int64_t, std::int32_t> row;
  for (Eigen::Index i = 0; i < snap.size(); ++i) row.emplace(snap.id(i), static_cast<std::int32_t>(i));
  auto index = [&](std::int64_t id) {
    const auto it = row.find(id);
    if (it == row.end()) throw InputError(source + ": sphere id " + std::to_string(id) + " is not in " + snap.source);
    return it->second;
  };
  std::vector<dem::ContactForce> contacts(t.size());
  for (std::size_t k = 0; k < t.size(); ++k) {
    dem::ContactForce& c = contacts[k];
    const auto col = static_cast<Eigen::Index>(k);
    c.a = index(t.a[k]);
    // Walls and external loads act on sphere a alone (b < 0); a pair's force is the one on b.
    c.b = t.kind[k] == io::ContactKind::sphere ? index(t.b[k]) : -1;
    c.force = t.force.col(col);
    c.point = t.point.col(col);
    c.normal = t.normal.col(col);
  }
  return contacts;
}

Micromechanics micromechanics(const Snapshot& snap, const io::ContactTable& table,
                              const std::vector<dem::ContactForce>& contacts) {
  Micromechanics m;
  for (const io::ContactKind kind : table.kind)
    (kind == io::ContactKind::sphere ? m.sphere_contacts : kind == io::ContactKind::wall ? m.wall_contacts : m.external_loads)++;
  m.stress = dem::love_weber_stress(snap.centre, contacts, snap.box.volume());
  m.fabric = dem::fabric_tensor(contacts);
  m.anisotropy = dem::fabric_anisotropy(m.fabric, snap.dimension);
  return m;
}

double in_plane_direction(const Eigen::Matrix3d& t) {
  double angle = 0.5 * std::atan2(2.0 * t(0, 1), t(0, 0) - t(1, 1));
  if (angle <= -0.5 * M_PI) angle += M_PI;
  return angle;
}

MicromechanicsMaps micromechanics_maps(const Snapshot& snap, const std::vector<dem::ContactForce>& contacts,
                                       const CellMaps& maps) {
  const Eigen::Index n = snap.size();
  // Per sphere: σ_p·V_p (Love–Weber over its own contacts) and Σ n⊗n over its sphere contacts.
  const Eigen::Matrix<double, 9, Eigen::Dynamic> sigma = dem::sphere_stresses(snap.centre, snap.radius, contacts);
  Eigen::Matrix<double, 9, Eigen::Dynamic> nn = Eigen::Matrix<double, 9, Eigen::Dynamic>::Zero(9, n);
  Eigen::VectorXd ends = Eigen::VectorXd::Zero(n);
  for (const dem::ContactForce& c : contacts) {
    if (c.wall()) continue;
    const Eigen::Matrix3d t = c.normal * c.normal.transpose();
    for (const std::int32_t p : {c.a, c.b}) {
      nn.col(p) += Eigen::Map<const Eigen::Matrix<double, 9, 1>>(t.data());
      ends(p) += 1;
    }
  }
  const bool planar = snap.dimension == 2;
  const Grid2D& g = maps.grid;
  const double a = maps.cell_size;
  std::vector<Eigen::Matrix3d> stress(static_cast<std::size_t>(g.nx * g.ny), Eigen::Matrix3d::Zero()),
      fabric(stress.size(), Eigen::Matrix3d::Zero());
  std::vector<double> count(stress.size(), 0.0);
  for (Eigen::Index p = 0; p < n; ++p) {
    const Vec3 c = snap.centre.col(p);
    if (!(c.z() >= maps.slice_z0 && c.z() < maps.slice_z1)) continue;
    const double volume = 4.0 / 3.0 * M_PI * std::pow(snap.radius(p), 3);
    const Eigen::Matrix3d sp = Eigen::Map<const Eigen::Matrix3d>(sigma.col(p).data()) * volume;  // symmetric
    const Eigen::Matrix3d np = Eigen::Map<const Eigen::Matrix3d>(nn.col(p).data());
    for_each_cell_containing(g, a, c.x(), c.y(), [&](int i, int j) {
      const auto k = static_cast<std::size_t>(i + g.nx * j);
      stress[k] += sp;
      fabric[k] += np;
      count[k] += ends(p);
    });
  }
  const double cell_volume = a * a * (maps.slice_z1 - maps.slice_z0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  MicromechanicsMaps m;
  for (Eigen::ArrayXXd* field : {&m.mean_stress, &m.deviator_stress, &m.stress_direction, &m.fabric_anisotropy, &m.fabric_direction})
    *field = Eigen::ArrayXXd::Constant(g.nx, g.ny, nan);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i) {
      if (!std::isfinite(maps.coordination(i, j))) continue;
      const auto k = static_cast<std::size_t>(i + g.nx * j);
      const Eigen::Matrix3d s = stress[k] / cell_volume;
      if (planar) {
        // The layer's in-plane stress (σ_zz = 0): p = (σ_1 + σ_3)/2, q = σ_1 − σ_3 (docs/analysis.md).
        m.mean_stress(i, j) = 0.5 * (s(0, 0) + s(1, 1));
        m.deviator_stress(i, j) = std::hypot(s(0, 0) - s(1, 1), 2.0 * s(0, 1));
      } else {
        const double p = s.trace() / 3.0;
        const Eigen::Matrix3d dev = s - p * Eigen::Matrix3d::Identity();
        m.mean_stress(i, j) = p;
        // dev : dev in a fixed order (Eigen's .sum() of the 9 products follows the SIMD width).
        m.deviator_stress(i, j) = std::sqrt(1.5 * ordered_sum(9, [&](Eigen::Index q) { return dev(q) * dev(q); }));
      }
      m.stress_direction(i, j) = in_plane_direction(s);
      if (count[k] > 0) {
        const Eigen::Matrix3d f = fabric[k] / count[k];
        m.fabric_anisotropy(i, j) = dem::fabric_anisotropy(f, snap.dimension);
        m.fabric_direction(i, j) = in_plane_direction(f);
      }
    }
  return m;
}

ForceNetwork strong_force_network(const Snapshot& snap, const std::vector<dem::ContactForce>& contacts) {
  ForceNetwork net;
  double sum = 0;
  for (const dem::ContactForce& c : contacts)
    if (!c.wall()) {
      sum += c.force.dot(c.normal);
      ++net.sphere_contacts;
    }
  if (net.sphere_contacts == 0) return net;
  net.mean_normal_force = sum / static_cast<double>(net.sphere_contacts);
  std::vector<const dem::ContactForce*> strong;
  for (const dem::ContactForce& c : contacts)
    if (!c.wall() && c.force.dot(c.normal) > net.mean_normal_force) strong.push_back(&c);
  const auto m = static_cast<Eigen::Index>(strong.size());
  net.from.resize(3, m);
  net.to.resize(3, m);
  net.normal_force.resize(m);
  for (Eigen::Index k = 0; k < m; ++k) {
    const dem::ContactForce& c = *strong[static_cast<std::size_t>(k)];
    net.from.col(k) = snap.centre.col(c.a);
    net.to.col(k) = snap.centre.col(c.b);
    net.normal_force(k) = c.force.dot(c.normal);
  }
  return net;
}

}  // namespace gh::analysis
