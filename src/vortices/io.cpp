#include "vortices/io.hpp"

#include <cmath>

#include "core/csv.hpp"
#include "io/xdmf.hpp"

namespace gh::vortices {

std::vector<io::ExtremumRow> extremum_rows(const std::vector<SectionExtrema>& sections) {
  std::vector<io::ExtremumRow> rows;
  for (const auto& section : sections)
    for (const auto& e : section.extrema)
      rows.push_back({section.z, e.x, e.y, e.value, e.kind, e.persistence, e.diameter, e.circulation});
  return rows;
}

std::string map_csv(const GridMap& map, std::string_view value_name) {
  CsvWriter w({"x", "y", std::string(value_name)});
  for (Eigen::Index j = 0; j < map.grid.ny; ++j)
    for (Eigen::Index i = 0; i < map.grid.nx; ++i)
      if (std::isfinite(map.values(i, j))) w.row({map.x(i), map.y(j), map.values(i, j)});
  return w.text();
}

xdmf::Grid map_grid(const GridMap& map, std::string_view value_name) {
  const GridSpec& g = map.grid;
  xdmf::Grid grid = xdmf::Grid::image(Eigen::Vector3d(g.x0, g.y0, map.z), Eigen::Vector3d::Constant(g.spacing), {g.nx, g.ny, 1});
  // Point order of the image: x fastest, then y — the column-major order of map.values.
  const Eigen::Map<const Eigen::RowVectorXd> values(map.values.data(), map.values.size());
  grid.point_field(std::string(value_name), values).point_field("valid", values.array().isFinite().cast<int>().matrix());
  return grid;
}

xdmf::Grid lines_grid(const std::vector<VortexLine>& lines) {
  std::vector<Eigen::Matrix3Xd> points;
  Eigen::MatrixXi id(1, static_cast<Eigen::Index>(lines.size())), hand(1, id.cols());
  for (std::size_t k = 0; k < lines.size(); ++k) {
    Eigen::Matrix3Xd p(3, static_cast<Eigen::Index>(lines[k].points.size()));
    for (std::size_t j = 0; j < lines[k].points.size(); ++j) p.col(static_cast<Eigen::Index>(j)) = lines[k].points[j];
    points.push_back(std::move(p));
    id(0, static_cast<Eigen::Index>(k)) = static_cast<int>(k);
    hand(0, static_cast<Eigen::Index>(k)) = handedness_sign(lines[k].kind);
  }
  xdmf::Grid g = xdmf::Grid::polylines(points);
  g.cell_field("line_id", id).cell_field("handedness", hand);
  return g;
}

xdmf::Grid extrema_grid(const std::vector<SectionExtrema>& sections) {
  Eigen::Index n = 0;
  for (const auto& sec : sections) n += static_cast<Eigen::Index>(sec.extrema.size());
  Eigen::Matrix3Xd p(3, n);
  Eigen::RowVectorXd value(n), persistence(n), diameter(n), circulation(n);
  Eigen::MatrixXi hand(1, n);
  Eigen::Index k = 0;
  for (const auto& sec : sections)
    for (const auto& e : sec.extrema) {
      p.col(k) = Eigen::Vector3d(e.x, e.y, sec.z);
      value[k] = e.value;
      persistence[k] = e.persistence;
      diameter[k] = e.diameter;
      circulation[k] = e.circulation;
      hand(0, k++) = handedness_sign(e.kind);
    }
  xdmf::Grid g = xdmf::Grid::point_cloud(p);
  g.point_field("value", value).point_field("persistence", persistence).point_field("handedness", hand);
  g.point_field("diameter", diameter).point_field("circulation", circulation);
  return g;
}

std::string section_file_stem(double z) { return "section_" + format_number(z); }

}  // namespace gh::vortices
