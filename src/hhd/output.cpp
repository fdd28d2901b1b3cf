#include "hhd/output.hpp"

#include <algorithm>
#include <limits>
#include <string>
#include <vector>

#include "io/hhd_tables.hpp"
#include "io/xdmf.hpp"

namespace gh::hhd {

namespace {

std::vector<Eigen::Index> written_cells(const Result& r, CellSelection selection) {
  std::vector<Eigen::Index> cells;
  const int d = r.mesh.dim;
  for (Eigen::Index t = 0; t < r.mesh.cell_count(); ++t) {
    bool keep = selection == CellSelection::all || r.hhd.true_cell(t);
    for (int k = 0; !keep && selection == CellSelection::specimen && k <= d; ++k) keep = !r.mesh.is_virtual(r.mesh.cells(k, t));
    if (keep) cells.push_back(t);
  }
  return cells;
}

// Cell field as 3-component vectors (2D padded with z = 0, as ParaView expects).
Eigen::MatrixXd cell_vectors(const Eigen::MatrixXd& f, const std::vector<Eigen::Index>& cells) {
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(3, static_cast<Eigen::Index>(cells.size()));
  for (std::size_t k = 0; k < cells.size(); ++k)
    out.col(static_cast<Eigen::Index>(k)).head(f.rows()) = f.col(cells[k]);
  return out;
}

}  // namespace

void write_nodes_csv(const std::filesystem::path& path, const Result& r) {
  io::write_nodes_csv(path, r.mesh.points, r.hhd.u, r.hhd.v, r.mesh.is_virtual);
}

void write_cells_csv(const std::filesystem::path& path, const Result& r, CellSelection all_cells) {
  const auto& h = r.hhd;
  io::write_cells_csv(path, r.mesh.cells, written_cells(r, all_cells), h.volume, {&h.xi, &h.grad_u, &h.curl_v, &h.harmonic});
}

void write_null_csv(const std::filesystem::path& path, const Result& r, CellSelection selection) {
  const auto& m = r.mesh;
  std::vector<char> used(static_cast<std::size_t>(m.node_count()), 0);
  for (const Eigen::Index t : written_cells(r, selection))
    for (int k = 0; k <= m.dim; ++k) used[static_cast<std::size_t>(m.cells(k, t))] = 1;
  std::vector<Eigen::Index> nodes;
  for (Eigen::Index i = 0; i < m.node_count(); ++i)
    if (used[static_cast<std::size_t>(i)]) nodes.push_back(i);
  io::write_null_csv(path, nodes, r.hhd.extra_potential);
}

io::HhdPotential potential_field(const Result& r, CellSelection selection) {
  const auto& m = r.mesh;
  const auto& h = r.hhd;
  const auto cells = written_cells(r, selection);
  const auto n = static_cast<Eigen::Index>(cells.size());
  io::HhdPotential f;
  f.dim = m.dim;
  f.points = m.points;
  f.potential = h.v.row(m.dim == 3 ? 2 : 0).transpose();
  f.is_virtual = m.is_virtual;
  f.cells.resize(m.dim + 1, n);
  f.cell_curl.resize(2, n);
  f.cell_volume.resize(n);
  std::vector<char> used(static_cast<std::size_t>(m.node_count()), 0);
  for (Eigen::Index k = 0; k < n; ++k) {
    const Eigen::Index t = cells[static_cast<std::size_t>(k)];
    f.cells.col(k) = m.cells.col(t);
    f.cell_curl.col(k) = h.curl_v.col(t).head<2>();
    f.cell_volume(k) = h.volume(t);
    for (int i = 0; i <= m.dim; ++i) used[static_cast<std::size_t>(m.cells(i, t))] = 1;
  }
  if (h.extra_potential.rows() > 0) {  // as null.csv holds them: at the nodes of the selected cells
    f.null_potential = Eigen::MatrixXd::Constant(h.extra_potential.rows(), m.node_count(), std::numeric_limits<double>::quiet_NaN());
    for (Eigen::Index i = 0; i < m.node_count(); ++i)
      if (used[static_cast<std::size_t>(i)]) f.null_potential.col(i) = h.extra_potential.col(i);
  }
  return f;
}

void write_paraview(const std::filesystem::path& xdmf, const Result& r, CellSelection all_cells) {
  const auto& m = r.mesh;
  const auto& h = r.hhd;
  const auto cells = written_cells(r, all_cells);
  const auto n_cells = static_cast<Eigen::Index>(cells.size());
  Eigen::MatrixXi conn(m.dim + 1, n_cells), true_cell(1, n_cells);
  Eigen::RowVectorXd volume(n_cells);
  for (Eigen::Index k = 0; k < n_cells; ++k) {
    const Eigen::Index t = cells[static_cast<std::size_t>(k)];
    conn.col(k) = m.cells.col(t);
    volume[k] = h.volume(t);
    true_cell(0, k) = h.true_cell(t);
  }
  xdmf::Grid g = xdmf::Grid::cells(m.dim == 3 ? xdmf::CellType::tetrahedron : xdmf::CellType::triangle, m.points, conn);
  g.point_field("u", h.u.transpose())
      .point_field(m.dim == 3 ? "v" : "psi", h.v)
      .point_field("virtual", m.is_virtual.transpose())
      .cell_field("xi", cell_vectors(h.xi, cells))
      .cell_field("grad_u", cell_vectors(h.grad_u, cells))
      .cell_field("curl_v", cell_vectors(h.curl_v, cells))
      .cell_field("h", cell_vectors(h.harmonic, cells))
      .cell_field(io::cell_measure_name(m.dim), volume)
      .cell_field("true_cell", true_cell);
  xdmf::write(xdmf, g, io::kMeshGrid);
}

Json summary_json(const Result& r) {
  const auto& m = r.mesh;
  const auto& h = r.hhd;
  const auto& dg = h.diagnostics;
  Eigen::Index true_cells = 0;
  for (Eigen::Index t = 0; t < h.true_cell.size(); ++t) true_cells += h.true_cell(t);
  Json j;
  j["dim"] = m.dim;
  j["counts"] = {{"true_nodes", m.node_count() - r.padding_info.virtual_count},
                 {"virtual_nodes", r.padding_info.virtual_count},
                 {"virtual_nodes_without_weight", r.padding_info.virtual_without_weight},
                 {"cells", m.cell_count()},
                 {"true_cells", true_cells},
                 {"hidden_nodes", r.mesh_report.hidden_nodes},
                 {"peeled_hull_slivers", r.mesh_report.peeled_cells},
                 {"nodes_in_no_cell", r.mesh_report.orphan_nodes}};
  j["padding_mesh"] = r.padding_mesh;
  if (r.padding_mesh == "structured")
    j["padded_mesh"] = {{"delaunay_nodes", r.padded_mesh_report.delaunay_nodes},
                        {"delaunay_cells", r.padded_mesh_report.delaunay_cells},
                        {"structured_cells", r.padded_mesh_report.structured_cells},
                        {"flipped_interface_cubes", r.padded_mesh_report.flipped_cubes}};
  auto norms = [](const PartNorms& n) {
    return Json{{"xi", n.xi}, {"grad_u", n.gradu}, {"curl_v", n.curlv}, {"h", n.h}};
  };
  auto cosines = [](const Orthogonality& c) {
    return Json{{"grad_u.curl_v", c.gradu_curlv}, {"grad_u.h", c.gradu_h}, {"curl_v.h", c.curlv_h}};
  };
  j["l2_norms"] = {{"true_cells", norms(dg.norms_true)}, {"all_cells", norms(dg.norms_all)}};
  j["orthogonality"] = {{"true_cells", cosines(dg.cos_true)}, {"all_cells", cosines(dg.cos_all)}};
  j["energy_gap"] = {{"true_cells", dg.energy_gap_true}, {"all_cells", dg.energy_gap_all}};
  j["mesh_quality"] = {{"min_quality", dg.quality.min_quality},
                       {"median_quality", dg.quality.median_quality},
                       {"fraction_quality_below_0.1", dg.quality.fraction_below_0_1},
                       {"fraction_quality_below_0.01", dg.quality.fraction_below_0_01},
                       {"boundary_nodes", dg.quality.boundary_nodes},
                       {"stiffness_positive_offdiag_fraction", dg.stiffness.positive_offdiag_fraction},
                       {"stiffness_max_positive_over_mean_diag", dg.stiffness.max_positive_over_mean_diag}};
  if (m.dim == 3) j["mesh_quality"]["box_rms_normal_angle_deg"] = dg.box_rms_normal_angle_deg;
  Json solves = Json::array();
  for (const auto& s : h.solves)
    solves.push_back({{"name", s.name}, {"method", s.method}, {"unknowns", s.unknowns}, {"iterations", s.iterations},
                      {"relative_residual", s.relative_residual}, {"setup_s", s.setup_seconds}, {"solve_s", s.solve_seconds}});
  j["solves"] = solves;
  Json times;
  for (const auto& [k, v] : h.seconds) times[k] = v;
  j["seconds"] = times;
  Json rss;
  for (const auto& [k, v] : h.peak_rss_gb) rss[k] = v;
  j["peak_rss_gb_after"] = rss;
  j["field"] = std::string(field_name(r.field));
  if (r.field == FieldKind::local) j["local_sigma_m"] = r.local_sigma;
  j["null_surrogates"] = h.extra_potential.rows();
  if (r.affine_subtracted) {
    Json g = Json::array();
    for (Eigen::Index a = 0; a < r.affine.gradient.rows(); ++a) {
      Json row = Json::array();
      for (Eigen::Index b = 0; b < r.affine.gradient.cols(); ++b) row.push_back(r.affine.gradient(a, b));
      g.push_back(row);
    }
    Json c = Json::array();
    for (Eigen::Index a = 0; a < r.affine.translation.size(); ++a) c.push_back(r.affine.translation(a));
    j["affine_subtracted"] = {{"gradient", g}, {"translation", c}};
  }
  return j;
}

}  // namespace gh::hhd
