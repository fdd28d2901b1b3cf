#include "vortices/io.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <iterator>
#include <limits>

#include "core/atomic_file.hpp"
#include "core/csv.hpp"
#include "io/hhd_tables.hpp"
#include "io/xdmf.hpp"
#include "core/error.hpp"

namespace gh::vortices {

namespace {


[[noreturn]] void fail_at(const CsvTable& t, Eigen::Index row, const std::string& what) {
  throw InputError(t.source + ":" + std::to_string(t.line_of_row[static_cast<std::size_t>(row)]) + ": " + what);
}

// Column `name` of `t` as node indices in [0, n_nodes).
Eigen::VectorXi index_column(const CsvTable& t, const std::string& name, Eigen::Index n_nodes) {
  const Eigen::VectorXd c = t.column(name);
  Eigen::VectorXi out(c.size());
  for (Eigen::Index r = 0; r < c.size(); ++r) {
    if (c(r) != std::floor(c(r))) fail_at(t, r, "column '" + name + "': node index is not an integer");
    if (c(r) < 0 || c(r) >= static_cast<double>(n_nodes))
      fail_at(t, r, "column '" + name + "': node index " + format_number(c(r)) + " is not in [0, " +
                        std::to_string(n_nodes) + ") (nodes.csv has " + std::to_string(n_nodes) + " rows)");
    out(r) = static_cast<int>(c(r));
  }
  return out;
}

int handedness_sign(Handedness h) { return h == Handedness::right ? 1 : -1; }

}  // namespace

PotentialField read_hhd_potential(const std::filesystem::path& hhd_dir) {
  const std::filesystem::path nodes_path = hhd_dir / "nodes.csv", cells_path = hhd_dir / "cells.csv",
                              mesh_path = hhd_dir / "mesh.h5";
  // The cells from cells.csv when `hhd --cells-csv` wrote it, else from the ParaView file mesh.h5
  // (the same cells and arrays). Read, then parse from memory: the parser is what the tests and
  // the fuzzer drive.
  std::error_code ec;
  PotentialField f;
  if (std::filesystem::exists(cells_path, ec) || !std::filesystem::exists(mesh_path, ec)) {
    const std::string nodes_text = read_file(nodes_path), cells_text = read_file(cells_path);
    f = parse_hhd_potential(nodes_text, nodes_path.string(), cells_text, cells_path.string());
  } else {
    f = parse_hhd_nodes(read_file(nodes_path), nodes_path.string());
    read_mesh_cells(f, mesh_path);
  }
  const std::filesystem::path null_path = hhd_dir / "null.csv";
  if (std::filesystem::exists(null_path))
    f.null_potential = parse_null_potential(read_file(null_path), null_path.string(), f.points.cols());
  return f;
}

Eigen::MatrixXd parse_null_potential(std::string_view text, const std::string& source, Eigen::Index node_count) {
  const CsvTable t = parse_csv(text, source, io::null_columns(1));
  const auto surrogates = static_cast<Eigen::Index>(t.columns.size()) - 1;
  if (t.columns != io::null_columns(static_cast<long>(surrogates)))
    throw InputError(source + ": columns must be node,s0,s1,... (consecutive surrogates)");
  const Eigen::VectorXi node = index_column(t, "node", node_count);
  Eigen::MatrixXd out = Eigen::MatrixXd::Constant(surrogates, node_count, std::numeric_limits<double>::quiet_NaN());
  std::vector<char> seen(static_cast<std::size_t>(node_count), 0);
  for (Eigen::Index r = 0; r < node.size(); ++r) {
    if (seen[static_cast<std::size_t>(node(r))]++) fail_at(t, r, "node " + std::to_string(node(r)) + " listed twice");
    for (Eigen::Index k = 0; k < surrogates; ++k) out(k, node(r)) = t.rows(r, t.find(std::string(1, 's').append(std::to_string(k))));
  }
  return out;
}

PotentialField parse_hhd_potential(std::string_view nodes_text, const std::string& nodes_source,
                                   std::string_view cells_text, const std::string& cells_source) {
  PotentialField f = parse_hhd_nodes(nodes_text, nodes_source);
  const Eigen::Index n = f.points.cols();
  const CsvTable cells = parse_csv(cells_text, cells_source, {"n0", "n1", "n2"});  // io::cell_columns: n0..n<d> first
  if (f.dim == 3 && cells.find("n3") < 0)
    throw InputError(cells_source + ": missing column 'n3' (nodes.csv is 3D, cells must be tetrahedra)");
  if (f.dim == 2 && cells.find("n3") >= 0)
    throw InputError(cells_source + ": has a column 'n3' but nodes.csv is 2D (cells must be triangles)");
  if (cells.rows.rows() == 0) throw InputError(cells_source + ": no cells");
  f.cells.resize(f.dim + 1, cells.rows.rows());
  for (int k = 0; k <= f.dim; ++k) f.cells.row(k) = index_column(cells, fmt::format("n{}", k), n).transpose();
  const char* measure = io::cell_measure_name(f.dim);
  if (cells.find("curlv_x") >= 0 && cells.find("curlv_y") >= 0 && cells.find(measure) >= 0) {
    f.cell_curl.resize(2, cells.rows.rows());
    f.cell_curl.row(0) = cells.column("curlv_x").transpose();
    f.cell_curl.row(1) = cells.column("curlv_y").transpose();
    f.cell_volume = cells.column(measure);
  }
  return f;
}

void read_mesh_cells(PotentialField& f, const std::filesystem::path& h5) {
  const Eigen::Index n = f.points.cols();
  const auto points = xdmf::read_h5_dataset(h5, io::mesh_dataset("points"));
  if (points.dims.size() != 2 || static_cast<Eigen::Index>(points.dims[0]) != n)
    throw InputError(h5.string() + ":/mesh/points: " + std::to_string(points.dims.empty() ? 0 : points.dims[0]) +
                     " points, nodes.csv has " + std::to_string(n) + " (files of different runs?)");
  const auto conn = xdmf::read_h5_dataset(h5, io::mesh_dataset("cells"));
  const auto per_cell = static_cast<std::size_t>(f.dim + 1);
  if (conn.dims.size() != 2 || conn.dims[1] != per_cell || conn.dims[0] == 0)
    throw InputError(h5.string() + ":/mesh/cells: expected cells of " + std::to_string(per_cell) + " nodes");
  const auto cells = static_cast<Eigen::Index>(conn.dims[0]);
  f.cells.resize(f.dim + 1, cells);
  for (Eigen::Index c = 0; c < cells; ++c)
    for (int k = 0; k <= f.dim; ++k) {
      const double v = conn.values[static_cast<std::size_t>(c) * per_cell + static_cast<std::size_t>(k)];
      if (!(v >= 0 && v < static_cast<double>(n) && v == std::floor(v)))
        throw InputError(h5.string() + ":/mesh/cells: cell " + std::to_string(c) + " names node " + format_number(v) +
                         ", outside 0.." + std::to_string(n - 1));
      f.cells(k, c) = static_cast<int>(v);
    }
  const auto curl = xdmf::read_h5_dataset(h5, io::mesh_dataset("curl_v"));
  const auto measure = xdmf::read_h5_dataset(h5, io::mesh_dataset(io::cell_measure_name(f.dim)));
  const std::size_t comps = curl.dims.size() == 2 ? curl.dims[1] : 1;
  if (curl.dims.empty() || static_cast<Eigen::Index>(curl.dims[0]) != cells || comps < 2 ||
      measure.values.size() != static_cast<std::size_t>(cells))
    throw InputError(h5.string() + ": curl_v or the cell measure does not match the cells");
  f.cell_curl.resize(2, cells);
  f.cell_volume.resize(cells);
  for (Eigen::Index c = 0; c < cells; ++c) {
    f.cell_curl(0, c) = curl.values[static_cast<std::size_t>(c) * comps];
    f.cell_curl(1, c) = curl.values[static_cast<std::size_t>(c) * comps + 1];
    f.cell_volume(c) = measure.values[static_cast<std::size_t>(c)];
  }
}

PotentialField parse_hhd_nodes(std::string_view nodes_text, const std::string& nodes_source) {
  const CsvTable nodes = parse_csv(nodes_text, nodes_source);
  PotentialField f;
  if (nodes.find(io::node_potential_column(3)) >= 0) {
    f.dim = 3;
  } else if (nodes.find(io::node_potential_column(2)) >= 0) {
    f.dim = 2;
  } else {
    throw InputError(nodes_source + ": neither a 'vz' column (3D HHD) nor a 'v' column (2D HHD)");
  }
  const std::vector<std::string> columns = io::node_columns(f.dim);  // the coordinates first, `virtual` last
  const Eigen::Index n = nodes.rows.rows();
  if (n == 0) throw InputError(nodes_source + ": no nodes");
  f.points.resize(f.dim, n);
  for (int a = 0; a < f.dim; ++a) f.points.row(a) = nodes.column(columns[static_cast<std::size_t>(a)]).transpose();
  f.potential = nodes.column(io::node_potential_column(f.dim));
  const Eigen::VectorXd flags = nodes.column(columns.back());
  f.is_virtual.resize(n);
  for (Eigen::Index r = 0; r < n; ++r) {
    if (flags(r) != 0 && flags(r) != 1) fail_at(nodes, r, "column 'virtual' must be 0 or 1");
    f.is_virtual(r) = flags(r) == 1;
  }
  if (f.is_virtual.all()) throw InputError(nodes_source + ": every node is virtual (no specimen nodes)");
  return f;
}

std::string extrema_csv(const std::vector<SectionExtrema>& sections) {
  std::string s = "section_z,x,y,value,kind,persistence,diameter,circulation\n";
  for (const auto& section : sections)
    for (const auto& e : section.extrema) {
      for (const double v : {section.z, e.x, e.y, e.value}) {
        append_number(s, v);
        s += ',';
      }
      s += handedness_name(e.kind);
      s += ',';
      append_number(s, e.persistence);
      for (const double v : {e.diameter, e.circulation}) {
        s += ',';
        if (std::isfinite(v)) append_number(s, v);
        else s += "nan";
      }
      s += '\n';
    }
  return s;
}

std::vector<ExtremumRecord> parse_extrema_csv(std::string_view text, const std::string& source) {
  static const std::vector<std::string_view> header = {"section_z", "x",           "y",        "value",
                                                       "kind",      "persistence", "diameter", "circulation"};
  static const std::string expected = "header must be 'section_z,x,y,value,kind,persistence,diameter,circulation'";
  std::vector<ExtremumRecord> records;
  std::size_t columns = 0;  // 6 (earlier files) or 8, once the header is read
  long line_no = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = trim_line(text.substr(pos, end - pos));  // as parse_csv
    pos = end + 1;
    ++line_no;
    if (line.empty() || line.front() == '#') continue;
    const auto where = source + ":" + std::to_string(line_no) + ": ";
    // Counted before splitting: a corrupt line can hold millions of fields.
    const auto fields_in_line = static_cast<std::size_t>(std::count(line.begin(), line.end(), ',')) + 1;
    if (columns == 0) {
      if (fields_in_line != 6 && fields_in_line != 8) throw InputError(where + expected);
      const std::vector<std::string_view> fields = split_fields(line);
      if (!std::equal(fields.begin(), fields.end(), header.begin())) throw InputError(where + expected);
      columns = fields.size();
      continue;
    }
    if (fields_in_line != columns)
      throw InputError(where + "row has " + std::to_string(fields_in_line) + " fields, header has " + std::to_string(columns));
    const std::vector<std::string_view> fields = split_fields(line);
    double v[8] = {0, 0, 0, 0, 0, 0, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};
    for (std::size_t c = 0; c < columns; ++c) {
      if (c == 4) continue;
      if (c >= 6 && fields[c] == "nan") continue;  // size not resolved
      if (const NumberParse why = parse_number(fields[c], v[c]); why != NumberParse::ok)
        throw InputError(where + "column '" + std::string(header[c]) + "': " + number_problem(fields[c], why));
    }
    ExtremumRecord r;
    r.section_z = v[0];
    r.extremum.x = v[1];
    r.extremum.y = v[2];
    r.extremum.value = v[3];
    try {
      r.extremum.kind = parse_handedness(fields[4]);
    } catch (const InputError& e) {
      throw InputError(where + e.what());
    }
    r.extremum.persistence = v[5];
    r.extremum.diameter = v[6];
    r.extremum.circulation = v[7];
    records.push_back(r);
  }
  if (columns == 0) throw InputError(source + ": empty file (no header line)");
  return records;
}

std::string lines_csv(const std::vector<VortexLine>& lines) {
  std::string s = "line_id,kind,x,y,z\n";
  for (std::size_t id = 0; id < lines.size(); ++id)
    for (const auto& p : lines[id].points) {
      s += std::to_string(id);
      s += ',';
      s += handedness_name(lines[id].kind);
      for (int a = 0; a < 3; ++a) {
        s += ',';
        append_number(s, p(a));
      }
      s += '\n';
    }
  return s;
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
