#include "specimen/packing.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/atomic_file.hpp"
#include "core/csv.hpp"
#include "core/error.hpp"
#include "core/ordered_sum.hpp"
#include "io/snapshot_format.hpp"

namespace gh::specimen {

Box bounding_box(const Vec3Array& centres, const Eigen::VectorXd& radii) {
  Box b;
  b.lo = (centres - radii.transpose().replicate(3, 1)).rowwise().minCoeff();
  b.hi = (centres + radii.transpose().replicate(3, 1)).rowwise().maxCoeff();
  return b;
}

Box Packing::walls() const { return box ? *box : bounding_box(centres, radii); }

double Packing::solid_volume() const {
  const Eigen::Index n = radii.size();
  if (dimension == 2) return M_PI * ordered_sum(n, [&](Eigen::Index i) { return radii[i] * radii[i]; }) * walls().size()[2];
  return 4.0 / 3.0 * M_PI * ordered_sum(n, [&](Eigen::Index i) { return radii[i] * radii[i] * radii[i]; });
}

Packing parse_packing(const std::string& text, const std::string& source) {
  const CsvTable t = parse_csv(text, source, {"x", "y", "z", "r"});
  Packing p;
  const Eigen::Index n = t.rows.rows();
  if (n == 0) throw InputError(source + ": no spheres");
  p.centres.resize(3, n);
  p.centres.row(0) = t.column("x").transpose();
  p.centres.row(1) = t.column("y").transpose();
  p.centres.row(2) = t.column("z").transpose();
  p.radii = t.column("r");
  for (Eigen::Index i = 0; i < n; ++i)
    if (!(p.radii[i] > 0))
      throw InputError(source + ":" + std::to_string(t.line_of_row[static_cast<std::size_t>(i)]) + ": radius must be positive");
  p.box = io::find_box(t);
  p.dimension = io::find_dimension(t);
  if (p.dimension == 2) {
    if (!p.box) throw InputError(source + ": a 2D packing needs a '# box' line (its z range is the layer's thickness)");
    const double z = p.centres(2, 0);
    for (Eigen::Index i = 0; i < n; ++i)
      if (p.centres(2, i) != z)
        throw InputError(source + ":" + std::to_string(t.line_of_row[static_cast<std::size_t>(i)]) +
                         ": a 2D packing has every centre at one z (the first has " + std::to_string(z) + ")");
    if (!(z >= p.box->lo[2] && z <= p.box->hi[2])) throw InputError(source + ": the 2D layer's plane z = " + std::to_string(z) + " lies outside the box");
  }
  // Duplicate centres make contacts undefined (zero normal): refuse them.
  std::vector<Eigen::Index> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  auto key = [&](Eigen::Index i) { return std::tuple(p.centres(0, i), p.centres(1, i), p.centres(2, i)); };
  std::sort(order.begin(), order.end(), [&](auto a, auto b) { return key(a) < key(b); });
  for (std::size_t k = 1; k < order.size(); ++k)
    if (key(order[k]) == key(order[k - 1]))
      throw InputError(source + ":" + std::to_string(t.line_of_row[static_cast<std::size_t>(order[k])]) +
                       ": duplicate sphere centre (same as line " +
                       std::to_string(t.line_of_row[static_cast<std::size_t>(order[k - 1])]) + ")");
  return p;
}

Packing read_packing(const std::filesystem::path& path) { return parse_packing(read_file(path), path.string()); }

void write_packing(const std::filesystem::path& path, const Packing& p, const std::vector<std::string>& comments) {
  std::vector<std::string> head;
  if (p.box) head.push_back(io::box_comment(*p.box));
  if (p.dimension == 2) head.push_back(io::dimension_comment(2));
  head.insert(head.end(), comments.begin(), comments.end());
  CsvWriter w({"x", "y", "z", "r"}, head);
  for (Eigen::Index i = 0; i < p.radii.size(); ++i)
    w.row({p.centres(0, i), p.centres(1, i), p.centres(2, i), p.radii[i]});
  w.write(path);
}

}  // namespace gh::specimen
