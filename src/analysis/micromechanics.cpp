#include "analysis/micromechanics.hpp"

#include <unordered_map>

#include "core/error.hpp"
#include "dem/micromechanics.hpp"

namespace gh::analysis {

Micromechanics micromechanics(const Snapshot& snap, const io::ContactTable& t, const std::string& source) {
  std::unordered_map<std::int64_t, std::int32_t> row;
  for (Eigen::Index i = 0; i < snap.size(); ++i) row.emplace(snap.id(i), static_cast<std::int32_t>(i));
  auto index = [&](std::int64_t id) {
    const auto it = row.find(id);
    if (it == row.end()) throw InputError(source + ": sphere id " + std::to_string(id) + " is not in " + snap.source);
    return it->second;
  };
  Micromechanics m;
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
    (t.kind[k] == io::ContactKind::sphere ? m.sphere_contacts : t.kind[k] == io::ContactKind::wall ? m.wall_contacts : m.external_loads)++;
  }
  m.stress = dem::love_weber_stress(snap.centre, contacts, snap.box.volume());
  m.fabric = dem::fabric_tensor(contacts);
  m.anisotropy = dem::fabric_anisotropy(m.fabric);
  return m;
}

}  // namespace gh::analysis
