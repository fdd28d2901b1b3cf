#include "io/hhd_tables.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>

#include "core/atomic_file.hpp"
#include "core/csv.hpp"
#include "core/error.hpp"
#include "io/xdmf.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace gh::io {

namespace {

// Same text as gh::CsvWriter (header line, shortest round-trip decimals), formatted in parallel
// chunks and written in order straight to the file, a round of chunks at a time: at 10⁵–10⁷ rows
// the number formatting and the memory for the text dominated the command's output time (the whole
// text in one string, plus a copy to join the chunks, was ≈2× the file size of fresh pages).
template <class Fill>
void write_csv_parallel(const std::filesystem::path& path, const std::vector<std::string>& columns, Eigen::Index rows,
                        Fill fill) {
  std::string header;
  for (std::size_t c = 0; c < columns.size(); ++c) {
    if (c) header += ',';
    header += columns[c];
  }
  header += '\n';
  AtomicFileWriter file(path);
  file.append(header);
  const std::size_t ncols = columns.size();
  // A shortest round-trip double is at most 24 characters ("-2.2250738585072014e-308"), plus a
  // separator; each chunk's buffer is sized for its worst case and cut to what was written.
  const std::size_t max_row = ncols * 25 + 1;
  const Eigen::Index chunk = 4096;
  int threads = 1;
#ifdef _OPENMP
  threads = omp_get_max_threads();
#endif
  const Eigen::Index per_round = 4 * threads;
  const Eigen::Index chunks = (rows + chunk - 1) / chunk;
  std::vector<std::string> parts(static_cast<std::size_t>(std::min(per_round, std::max<Eigen::Index>(chunks, 1))));
  for (Eigen::Index first = 0; first < chunks; first += per_round) {
    const Eigen::Index last = std::min(chunks, first + per_round);
#pragma omp parallel for schedule(dynamic, 1)
    for (Eigen::Index c = first; c < last; ++c) {
      std::string& part = parts[static_cast<std::size_t>(c - first)];
      const Eigen::Index lo = c * chunk, hi = std::min(rows, (c + 1) * chunk);
      part.resize(static_cast<std::size_t>(hi - lo) * max_row);
      char* out = part.data();
      std::vector<double> values(ncols);
      for (Eigen::Index r = lo; r < hi; ++r) {
        fill(r, values.data());
        for (std::size_t j = 0; j < ncols; ++j) {
          if (j) *out++ = ',';
          out = std::to_chars(out, out + 24, values[j]).ptr;
        }
        *out++ = '\n';
      }
      part.resize(static_cast<std::size_t>(out - part.data()));
    }
    for (Eigen::Index c = first; c < last; ++c) file.append(parts[static_cast<std::size_t>(c - first)]);
  }
  file.commit();
}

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

}  // namespace

std::vector<std::string> node_columns(int dim) {
  return dim == 3 ? std::vector<std::string>{"x", "y", "z", "u", "vx", "vy", "vz", "virtual"}
                  : std::vector<std::string>{"x", "y", "u", "v", "virtual"};
}

std::vector<std::string> cell_columns(int dim) {
  std::vector<std::string> cols;
  const char* axes = "xyz";
  for (int k = 0; k <= dim; ++k) cols.push_back(std::string(1, 'n').append(std::to_string(k)));
  cols.push_back(cell_measure_name(dim));
  for (const char* part : {"xi", "gradu", "curlv", "h"})
    for (int a = 0; a < dim; ++a) {
      std::string name = part;
      name += '_';
      name += axes[a];
      cols.push_back(std::move(name));
    }
  return cols;
}

std::vector<std::string> null_columns(long surrogates) {
  std::vector<std::string> cols = {"node"};
  for (long k = 0; k < surrogates; ++k) cols.push_back(std::string(1, 's').append(std::to_string(k)));
  return cols;
}

void write_nodes_csv(const std::filesystem::path& path, const Eigen::MatrixXd& points, const Eigen::VectorXd& u,
                     const Eigen::MatrixXd& v, const Mask& is_virtual) {
  const auto dim = static_cast<int>(points.rows());
  write_csv_parallel(path, node_columns(dim), points.cols(), [&](Eigen::Index i, double* row) {
    int c = 0;
    for (int a = 0; a < dim; ++a) row[c++] = points(a, i);
    row[c++] = u(i);
    for (Eigen::Index a = 0; a < v.rows(); ++a) row[c++] = v(a, i);
    row[c++] = is_virtual(i);
  });
}

void write_cells_csv(const std::filesystem::path& path, const Eigen::MatrixXi& cells, const std::vector<Eigen::Index>& which,
                     const Eigen::VectorXd& measure, const std::array<const Eigen::MatrixXd*, 4>& fields) {
  const auto dim = static_cast<int>(cells.rows()) - 1;
  write_csv_parallel(path, cell_columns(dim), static_cast<Eigen::Index>(which.size()), [&](Eigen::Index i, double* row) {
    const Eigen::Index t = which[static_cast<std::size_t>(i)];
    std::size_t c = 0;
    for (int k = 0; k <= dim; ++k) row[c++] = cells(k, t);
    row[c++] = measure(t);
    for (const Eigen::MatrixXd* f : fields)
      for (int a = 0; a < dim; ++a) row[c++] = (*f)(a, t);
  });
}

void write_null_csv(const std::filesystem::path& path, const std::vector<Eigen::Index>& which,
                    const Eigen::MatrixXd& potentials) {
  write_csv_parallel(path, null_columns(static_cast<long>(potentials.rows())), static_cast<Eigen::Index>(which.size()),
                     [&](Eigen::Index i, double* row) {
                       const Eigen::Index node = which[static_cast<std::size_t>(i)];
                       row[0] = static_cast<double>(node);
                       for (Eigen::Index k = 0; k < potentials.rows(); ++k) row[k + 1] = potentials(k, node);
                     });
}

HhdPotential read_hhd_potential(const std::filesystem::path& hhd_dir) {
  const std::filesystem::path nodes_path = hhd_dir / "nodes.csv", cells_path = hhd_dir / "cells.csv",
                              mesh_path = hhd_dir / "mesh.h5";
  // The cells from cells.csv when `hhd --cells-csv` wrote it, else from the ParaView file mesh.h5
  // (the same cells and arrays). Read, then parse from memory: the parser is what the tests and
  // the fuzzer drive.
  std::error_code ec;
  HhdPotential f;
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
  const CsvTable t = parse_csv(text, source, null_columns(1));
  const auto surrogates = static_cast<Eigen::Index>(t.columns.size()) - 1;
  if (t.columns != null_columns(static_cast<long>(surrogates)))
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

HhdPotential parse_hhd_potential(std::string_view nodes_text, const std::string& nodes_source,
                                   std::string_view cells_text, const std::string& cells_source) {
  HhdPotential f = parse_hhd_nodes(nodes_text, nodes_source);
  const Eigen::Index n = f.points.cols();
  const CsvTable cells = parse_csv(cells_text, cells_source, {"n0", "n1", "n2"});  // cell_columns: n0..n<d> first
  if (f.dim == 3 && cells.find("n3") < 0)
    throw InputError(cells_source + ": missing column 'n3' (nodes.csv is 3D, cells must be tetrahedra)");
  if (f.dim == 2 && cells.find("n3") >= 0)
    throw InputError(cells_source + ": has a column 'n3' but nodes.csv is 2D (cells must be triangles)");
  if (cells.rows.rows() == 0) throw InputError(cells_source + ": no cells");
  f.cells.resize(f.dim + 1, cells.rows.rows());
  for (int k = 0; k <= f.dim; ++k) f.cells.row(k) = index_column(cells, fmt::format("n{}", k), n).transpose();
  const char* measure = cell_measure_name(f.dim);
  if (cells.find("curlv_x") >= 0 && cells.find("curlv_y") >= 0 && cells.find(measure) >= 0) {
    f.cell_curl.resize(2, cells.rows.rows());
    f.cell_curl.row(0) = cells.column("curlv_x").transpose();
    f.cell_curl.row(1) = cells.column("curlv_y").transpose();
    f.cell_volume = cells.column(measure);
  }
  return f;
}

void read_mesh_cells(HhdPotential& f, const std::filesystem::path& h5) {
  const Eigen::Index n = f.points.cols();
  const auto points = xdmf::read_h5_dataset(h5, mesh_dataset("points"));
  if (points.dims.size() != 2 || static_cast<Eigen::Index>(points.dims[0]) != n)
    throw InputError(h5.string() + ":/mesh/points: " + std::to_string(points.dims.empty() ? 0 : points.dims[0]) +
                     " points, nodes.csv has " + std::to_string(n) + " (files of different runs?)");
  const auto conn = xdmf::read_h5_dataset(h5, mesh_dataset("cells"));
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
  const auto curl = xdmf::read_h5_dataset(h5, mesh_dataset("curl_v"));
  const auto measure = xdmf::read_h5_dataset(h5, mesh_dataset(cell_measure_name(f.dim)));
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

HhdPotential parse_hhd_nodes(std::string_view nodes_text, const std::string& nodes_source) {
  const CsvTable nodes = parse_csv(nodes_text, nodes_source);
  HhdPotential f;
  if (nodes.find(node_potential_column(3)) >= 0) {
    f.dim = 3;
  } else if (nodes.find(node_potential_column(2)) >= 0) {
    f.dim = 2;
  } else {
    throw InputError(nodes_source + ": neither a 'vz' column (3D HHD) nor a 'v' column (2D HHD)");
  }
  const std::vector<std::string> columns = node_columns(f.dim);  // the coordinates first, `virtual` last
  const Eigen::Index n = nodes.rows.rows();
  if (n == 0) throw InputError(nodes_source + ": no nodes");
  f.points.resize(f.dim, n);
  for (int a = 0; a < f.dim; ++a) f.points.row(a) = nodes.column(columns[static_cast<std::size_t>(a)]).transpose();
  f.potential = nodes.column(node_potential_column(f.dim));
  const Eigen::VectorXd flags = nodes.column(columns.back());
  f.is_virtual.resize(n);
  for (Eigen::Index r = 0; r < n; ++r) {
    if (flags(r) != 0 && flags(r) != 1) fail_at(nodes, r, "column 'virtual' must be 0 or 1");
    f.is_virtual(r) = flags(r) == 1;
  }
  if (f.is_virtual.all()) throw InputError(nodes_source + ": every node is virtual (no specimen nodes)");
  return f;
}

}  // namespace gh::io
