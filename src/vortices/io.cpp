#include "vortices/io.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <iterator>

#include "core/csv.hpp"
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
  const std::filesystem::path nodes_path = hhd_dir / "nodes.csv", cells_path = hhd_dir / "cells.csv";
  const CsvTable nodes = read_csv(nodes_path);
  PotentialField f;
  if (nodes.find("vz") >= 0) {
    f.dim = 3;
  } else if (nodes.find("v") >= 0) {
    f.dim = 2;
  } else {
    throw InputError(nodes_path.string() + ": neither a 'vz' column (3D HHD) nor a 'v' column (2D HHD)");
  }
  const std::vector<std::string> coords =
      f.dim == 3 ? std::vector<std::string>{"x", "y", "z"} : std::vector<std::string>{"x", "y"};
  const Eigen::Index n = nodes.rows.rows();
  if (n == 0) throw InputError(nodes_path.string() + ": no nodes");
  f.points.resize(f.dim, n);
  for (int a = 0; a < f.dim; ++a) f.points.row(a) = nodes.column(coords[static_cast<std::size_t>(a)]).transpose();
  f.potential = nodes.column(f.dim == 3 ? "vz" : "v");
  const Eigen::VectorXd flags = nodes.column("virtual");
  f.is_virtual.resize(n);
  for (Eigen::Index r = 0; r < n; ++r) {
    if (flags(r) != 0 && flags(r) != 1) fail_at(nodes, r, "column 'virtual' must be 0 or 1");
    f.is_virtual(r) = flags(r) == 1;
  }
  if (f.is_virtual.all()) throw InputError(nodes_path.string() + ": every node is virtual (no specimen nodes)");

  const CsvTable cells = read_csv(cells_path, {"n0", "n1", "n2"});
  if (f.dim == 3 && cells.find("n3") < 0)
    throw InputError(cells_path.string() + ": missing column 'n3' (nodes.csv is 3D, cells must be tetrahedra)");
  if (f.dim == 2 && cells.find("n3") >= 0)
    throw InputError(cells_path.string() + ": has a column 'n3' but nodes.csv is 2D (cells must be triangles)");
  if (cells.rows.rows() == 0) throw InputError(cells_path.string() + ": no cells");
  f.cells.resize(f.dim + 1, cells.rows.rows());
  for (int k = 0; k <= f.dim; ++k) f.cells.row(k) = index_column(cells, fmt::format("n{}", k), n).transpose();
  return f;
}

std::string extrema_csv(const std::vector<SectionExtrema>& sections) {
  std::string s = "section_z,x,y,value,kind,persistence\n";
  for (const auto& section : sections)
    for (const auto& e : section.extrema) {
      for (const double v : {section.z, e.x, e.y, e.value}) {
        append_number(s, v);
        s += ',';
      }
      s += handedness_name(e.kind);
      s += ',';
      append_number(s, e.persistence);
      s += '\n';
    }
  return s;
}

std::vector<ExtremumRecord> parse_extrema_csv(std::string_view text, const std::string& source) {
  static const std::vector<std::string_view> header = {"section_z", "x", "y", "value", "kind", "persistence"};
  std::vector<ExtremumRecord> records;
  bool have_header = false;
  long line_no = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = trim(text.substr(pos, end - pos));
    pos = end + 1;
    ++line_no;
    if (line.empty() || line.front() == '#') continue;
    const auto where = source + ":" + std::to_string(line_no) + ": ";
    const std::vector<std::string_view> fields = split_fields(line);
    if (!have_header) {
      if (fields != header) throw InputError(where + "header must be 'section_z,x,y,value,kind,persistence'");
      have_header = true;
      continue;
    }
    if (fields.size() != header.size())
      throw InputError(where + "row has " + std::to_string(fields.size()) + " fields, header has 6");
    double v[6] = {};
    for (std::size_t c = 0; c < 6; ++c) {
      if (c == 4) continue;
      const char* b = fields[c].data();
      const char* e = b + fields[c].size();
      auto [ptr, ec] = std::from_chars(b, e, v[c]);
      if (fields[c].empty() || ec != std::errc() || ptr != e || !std::isfinite(v[c]))
        throw InputError(where + "column '" + std::string(header[c]) + "': '" + std::string(fields[c]) +
                         "' is not a finite number");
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
    records.push_back(r);
  }
  if (!have_header) throw InputError(source + ": empty file (no header line)");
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

std::string map_vti(const GridMap& map, std::string_view value_name) {
  const GridSpec& g = map.grid;
  std::string s;
  auto out = std::back_inserter(s);
  const std::string extent = fmt::format("0 {} 0 {} 0 0", g.nx - 1, g.ny - 1);
  fmt::format_to(out,
                 "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\">\n"
                 "  <ImageData WholeExtent=\"{0}\" Origin=\"{1} {2} {3}\" Spacing=\"{4} {4} {4}\">\n"
                 "    <Piece Extent=\"{0}\">\n      <PointData Scalars=\"{5}\">\n"
                 "        <DataArray type=\"Float64\" Name=\"{5}\" format=\"ascii\">\n",
                 extent, g.x0, g.y0, map.z, g.spacing, value_name);
  // Point order of VTK image data: x fastest, then y — the column-major order of map.values.
  for (Eigen::Index p = 0; p < map.values.size(); ++p)
    fmt::format_to(out, "{}{}", std::isfinite(map.values(p)) ? map.values(p) : 0.0, (p + 1) % 8 == 0 ? '\n' : ' ');
  s += "\n        </DataArray>\n        <DataArray type=\"UInt8\" Name=\"valid\" format=\"ascii\">\n";
  for (Eigen::Index p = 0; p < map.values.size(); ++p) s += std::isfinite(map.values(p)) ? "1 " : "0 ";
  // vtkGhostType bit 2 (HIDDENPOINT) blanks masked points in ParaView.
  s += "\n        </DataArray>\n        <DataArray type=\"UInt8\" Name=\"vtkGhostType\" format=\"ascii\">\n";
  for (Eigen::Index p = 0; p < map.values.size(); ++p) s += std::isfinite(map.values(p)) ? "0 " : "2 ";
  s += "\n        </DataArray>\n      </PointData>\n    </Piece>\n  </ImageData>\n</VTKFile>\n";
  return s;
}

std::string lines_vtk(const std::vector<VortexLine>& lines) {
  std::size_t n_points = 0;
  for (const auto& l : lines) n_points += l.points.size();
  std::string s;
  auto out = std::back_inserter(s);
  fmt::format_to(out, "# vtk DataFile Version 3.0\ngrainhodge vortex lines\nASCII\nDATASET POLYDATA\nPOINTS {} double\n",
                 n_points);
  for (const auto& l : lines)
    for (const auto& p : l.points) fmt::format_to(out, "{} {} {}\n", p.x(), p.y(), p.z());
  fmt::format_to(out, "LINES {} {}\n", lines.size(), n_points + lines.size());
  std::size_t next = 0;
  for (const auto& l : lines) {
    fmt::format_to(out, "{}", l.points.size());
    for (std::size_t k = 0; k < l.points.size(); ++k) fmt::format_to(out, " {}", next++);
    s += '\n';
  }
  fmt::format_to(out, "CELL_DATA {}\nSCALARS line_id int 1\nLOOKUP_TABLE default\n", lines.size());
  for (std::size_t id = 0; id < lines.size(); ++id) fmt::format_to(out, "{}\n", id);
  s += "SCALARS handedness int 1\nLOOKUP_TABLE default\n";
  for (const auto& l : lines) fmt::format_to(out, "{}\n", handedness_sign(l.kind));
  return s;
}

std::string extrema_vtk(const std::vector<SectionExtrema>& sections) {
  std::size_t n = 0;
  for (const auto& sec : sections) n += sec.extrema.size();
  std::string s;
  auto out = std::back_inserter(s);
  fmt::format_to(out, "# vtk DataFile Version 3.0\ngrainhodge vortex centres\nASCII\nDATASET POLYDATA\nPOINTS {} double\n", n);
  for (const auto& sec : sections)
    for (const auto& e : sec.extrema) fmt::format_to(out, "{} {} {}\n", e.x, e.y, sec.z);
  fmt::format_to(out, "VERTICES {} {}\n", n, 2 * n);
  for (std::size_t k = 0; k < n; ++k) fmt::format_to(out, "1 {}\n", k);
  fmt::format_to(out, "POINT_DATA {}\n", n);
  const auto scalar = [&](const char* name, auto get) {
    fmt::format_to(out, "SCALARS {} double 1\nLOOKUP_TABLE default\n", name);
    for (const auto& sec : sections)
      for (const auto& e : sec.extrema) fmt::format_to(out, "{}\n", get(e));
  };
  scalar("value", [](const Extremum& e) { return e.value; });
  scalar("persistence", [](const Extremum& e) { return e.persistence; });
  scalar("handedness", [](const Extremum& e) { return handedness_sign(e.kind); });
  return s;
}

std::string section_file_stem(double z) { return "section_" + format_number(z); }

}  // namespace gh::vortices
