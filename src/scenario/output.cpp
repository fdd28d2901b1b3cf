#include "scenario/output.hpp"

#include <cstdio>

#include "core/atomic_file.hpp"
#include "core/csv.hpp"

namespace gh::scenario {

namespace {

std::string box_comment(const Box& b) {
  std::string s = "box";
  for (int k = 0; k < 3; ++k) s += ' ', append_number(s, b.lo[k]);
  for (int k = 0; k < 3; ++k) s += ' ', append_number(s, b.hi[k]);
  return s;
}

std::vector<std::string> split_header() {
  std::vector<std::string> cols;
  std::string h = kSnapshotHeader, cur;
  for (char c : h) {
    if (c == ',') cols.push_back(cur), cur.clear();
    else cur += c;
  }
  cols.push_back(cur);
  return cols;
}

}  // namespace

void write_snapshot_csv(const std::filesystem::path& path, const SnapshotView& v) {
  std::string eps_line = "eps1 ";
  append_number(eps_line, v.eps1);
  eps_line += " step " + std::to_string(v.step) + " time ";
  append_number(eps_line, v.time);
  CsvWriter w(split_header(), {box_comment(v.box), eps_line});
  const dem::Spheres& s = *v.spheres;
  const Vec3Array& start = *v.window_start;
  double row[21];
  for (std::size_t i : *v.id_order) {
    const auto c = static_cast<Eigen::Index>(i);
    row[0] = static_cast<double>(s.id[i]);
    for (int k = 0; k < 3; ++k) {
      row[1 + k] = s.position(k, c);
      row[5 + k] = s.velocity(k, c);
      row[8 + k] = s.angular_velocity(k, c);
      row[11 + k] = s.rotation(k, c);
      row[14 + k] = s.position(k, c) - s.reference_position(k, c);
      row[17 + k] = s.position(k, c) - start(k, c);
    }
    row[4] = s.radius[c];
    row[20] = static_cast<double>((*v.contacts)[i]);
    w.row(row, 21);
  }
  w.write(path);
}

void write_snapshot_vtk(const std::filesystem::path& path, const SnapshotView& v) {
  const dem::Spheres& s = *v.spheres;
  const Vec3Array& start = *v.window_start;
  const auto& order = *v.id_order;
  std::string t;
  t.reserve(order.size() * 400);
  char buf[128];
  t += "# vtk DataFile Version 3.0\ngrainhodge snapshot eps1=" + std::to_string(v.eps1) + "\nASCII\nDATASET POLYDATA\n";
  std::snprintf(buf, sizeof buf, "POINTS %zu double\n", order.size());
  t += buf;
  auto vec = [&](const Eigen::Vector3d& x) {
    std::snprintf(buf, sizeof buf, "%.9g %.9g %.9g\n", x[0], x[1], x[2]);
    t += buf;
  };
  for (std::size_t i : order) vec(s.position.col(static_cast<Eigen::Index>(i)));
  std::snprintf(buf, sizeof buf, "VERTICES %zu %zu\n", order.size(), 2 * order.size());
  t += buf;
  for (std::size_t k = 0; k < order.size(); ++k) t += "1 " + std::to_string(k) + "\n";
  std::snprintf(buf, sizeof buf, "POINT_DATA %zu\n", order.size());
  t += buf;
  auto scalar = [&](const char* name, auto&& value) {
    t += std::string("SCALARS ") + name + " double 1\nLOOKUP_TABLE default\n";
    for (std::size_t i : order) {
      std::snprintf(buf, sizeof buf, "%.9g\n", static_cast<double>(value(i)));
      t += buf;
    }
  };
  auto vector = [&](const char* name, auto&& value) {
    t += std::string("VECTORS ") + name + " double\n";
    for (std::size_t i : order) vec(value(static_cast<Eigen::Index>(i)));
  };
  scalar("id", [&](std::size_t i) { return s.id[i]; });
  scalar("radius", [&](std::size_t i) { return s.radius[static_cast<Eigen::Index>(i)]; });
  scalar("contacts", [&](std::size_t i) { return (*v.contacts)[i]; });
  vector("velocity", [&](Eigen::Index i) { return Eigen::Vector3d(s.velocity.col(i)); });
  vector("angular_velocity", [&](Eigen::Index i) { return Eigen::Vector3d(s.angular_velocity.col(i)); });
  vector("rotation", [&](Eigen::Index i) { return Eigen::Vector3d(s.rotation.col(i)); });
  vector("displacement", [&](Eigen::Index i) { return Eigen::Vector3d(s.position.col(i) - s.reference_position.col(i)); });
  vector("increment", [&](Eigen::Index i) { return Eigen::Vector3d(s.position.col(i) - start.col(i)); });
  write_file_atomic(path, t);
}

void write_pvd(const std::filesystem::path& path, const std::vector<PvdEntry>& entries) {
  std::string t = "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n  <Collection>\n";
  for (const auto& e : entries) {
    std::string eps;
    append_number(eps, e.eps1);
    t += "    <DataSet timestep=\"" + eps + "\" group=\"\" part=\"0\" file=\"" + e.file + "\"/>\n";
  }
  t += "  </Collection>\n</VTKFile>\n";
  write_file_atomic(path, t);
}

}  // namespace gh::scenario
