#include "analysis/run_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "analysis/cell_maps.hpp"
#include "analysis/micromechanics.hpp"
#include "analysis/snapshot.hpp"
#include "analysis/strain_field.hpp"
#include "core/atomic_file.hpp"
#include "core/csv.hpp"
#include "core/error.hpp"
#include "core/units.hpp"
#include "io/vortex_tables.hpp"
#include "io/xdmf.hpp"

namespace gh::analysis {

namespace {

namespace fs = std::filesystem;
using Eigen::Vector2d;

// radians → degrees: gh::kDegreesPerRadian (core/units.hpp)

// What later steps need of one snapshot once its spheres are gone.
struct SnapshotResult {
  std::string label;
  double eps1 = 0;
  Rect2d section;
  CellMaps maps;
  Coordination coordination;
  ShearZone rotation_zone, void_zone;
  std::string rotation_caveat;  // why the rotation zone is not supported ("" when it is; zone_caveat)
  std::optional<std::vector<Vector2d>> vortices;  // absent: no extrema.csv for this snapshot
};

// x,y,value rows of the defined cells; `scale` converts SI to the file's unit.
void write_map(const fs::path& path, const Grid2D& g, const Eigen::ArrayXXd& v, double scale,
               const std::vector<std::string>& comments) {
  CsvWriter w({"x", "y", "value"}, comments);
  for (int j = 0; j < g.ny; ++j)
    for (int i = 0; i < g.nx; ++i)
      if (std::isfinite(v(i, j))) w.row({g.x(i), g.y(j), v(i, j) * scale});
  w.write(path);
}

// A folder of the outputs; RuntimeFailure naming it when it cannot be made.
void make_folder(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw RuntimeFailure("cannot create " + dir.string() + ": " + ec.message());
}

// The strain of the Delaunay cells (analysis/strain_field.hpp) of a snapshot with displacements:
// maps/<label>_{volumetric,shear}_strain.csv and, with `mesh`, strain/<label>.xdmf for ParaView.
void write_strain(const fs::path& out_dir, const Snapshot& snap, const SnapshotResult& r, bool mesh);

// The comment lines of a snapshot's map files: what the value is, the strain, the cells.
auto map_comments(const SnapshotResult& r) {
  return [&r](const std::string& what) {
    const CellMaps& m = r.maps;
    return std::vector<std::string>{
        what, "eps1 " + std::to_string(r.eps1),
        "cell " + std::to_string(m.cell_size) + " m, step " + std::to_string(m.grid.dx) + " m, slice z " +
            std::to_string(m.slice_z0) + " .. " + std::to_string(m.slice_z1) + " m"};
  };
}

void write_maps(const fs::path& dir, const SnapshotResult& r) {
  const CellMaps& m = r.maps;
  const auto comments = map_comments(r);
  write_map(dir / (r.label + "_rotation.csv"), m.grid, m.rotation, kDegreesPerRadian,
            comments("mean resultant cumulative rotation omega [deg], volume-weighted"));
  write_map(dir / (r.label + "_void_ratio.csv"), m.grid, m.void_ratio, 1.0,
            comments("void ratio e [-], exact solid volume in each cell"));
  write_map(dir / (r.label + "_coordination.csv"), m.grid, m.coordination, 1.0,
            comments("mean contacts per sphere (centre in cell) [-]"));
  write_map(dir / (r.label + "_coordination_no_rattlers.csv"), m.grid, m.coordination_no_rattlers, 1.0,
            comments("mean contacts per sphere with >= 2 contacts (centre in cell) [-]"));
}

void write_strain(const fs::path& out_dir, const Snapshot& snap, const SnapshotResult& r, bool mesh) {
  if (snap.displacement.cols() != snap.size()) return;
  const StrainField f = delaunay_strain(snap);
  const StrainMaps m = strain_maps(f, r.maps);
  const auto comments = map_comments(r);
  write_map(out_dir / "maps" / (r.label + "_volumetric_strain.csv"), r.maps.grid, m.volumetric, 1.0,
            comments("volumetric strain tr(eps) [-], dilation positive: Delaunay cells of the centres, volume-weighted"));
  write_map(out_dir / "maps" / (r.label + "_shear_strain.csv"), r.maps.grid, m.shear, 1.0,
            comments("in-plane shear strain sqrt((eps_xx - eps_yy)^2 + (2 eps_xy)^2) [-]: Delaunay cells, volume-weighted"));
  if (!mesh) return;
  Eigen::RowVectorXd volumetric(f.volume.size()), shear(f.volume.size());
  for (Eigen::Index t = 0; t < f.volume.size(); ++t) {
    const Eigen::Matrix3d e = Eigen::Map<const Eigen::Matrix3d>(f.strain.col(t).data()).transpose();
    volumetric(t) = volumetric_strain(e);
    shear(t) = in_plane_shear_strain(e);
  }
  make_folder(out_dir / "strain");
  const bool planar = f.mesh.points.rows() == 2;
  Eigen::MatrixXd points = Eigen::MatrixXd::Zero(3, f.mesh.points.cols());  // ParaView's points are 3D: a 2D mesh at z = 0
  points.topRows(f.mesh.points.rows()) = f.mesh.points;
  if (planar) points.row(2).setConstant(0.5 * (snap.box.lo.z() + snap.box.hi.z()));
  xdmf::Grid g = xdmf::Grid::cells(planar ? xdmf::CellType::triangle : xdmf::CellType::tetrahedron, points, f.mesh.cells);
  g.cell_field("strain", f.strain).cell_field("volumetric_strain", volumetric).cell_field("shear_strain", shear);
  g.point_field("displacement", snap.displacement);
  xdmf::write(out_dir / "strain" / (r.label + ".xdmf"), g, "strain");
}

std::optional<std::vector<Vector2d>> read_vortex_centres(const fs::path& run_dir, const std::string& label,
                                                         const AnalysisOptions& o) {
  const fs::path path = (o.vortices_dir.empty() ? run_dir / "vortices" : o.vortices_dir) / label / "extrema.csv";
  std::error_code ec;
  if (!fs::exists(path, ec)) return std::nullopt;
  std::vector<Vector2d> points;
  for (const io::ExtremumRow& e : io::parse_extrema_csv(read_file(path), path.string()))
    if ((e.kind == io::Handedness::right && o.right_vortices) || (e.kind == io::Handedness::left && o.left_vortices))
      points.emplace_back(e.x, e.y);
  return points;
}

CellMapOptions cell_options(const AnalysisOptions& o, double d50) {
  CellMapOptions c = CellMapOptions::paper(d50);
  if (o.cell_size) c.cell_size = *o.cell_size;
  if (o.cell_step) c.cell_step = *o.cell_step;
  if (o.slice_thickness) c.slice_thickness = *o.slice_thickness;
  c.slice_centre = o.slice_centre;
  c.clip_to_material = o.clip_to_material;
  return c;
}

// Why a detected band cannot be taken as a shear zone ("" when it can): a map too few cells
// across to hold a band and its surroundings, or a band that does not stand out of the map's noise.
std::string zone_caveat(const ShearZone& z, const Grid2D& g, const AnalysisOptions& o) {
  if (!z.found) return "";
  char text[200];
  if (std::min(g.nx, g.ny) < o.min_cells_across) {
    std::snprintf(text, sizeof text, "the map is only %d x %d cells (fewer than %d across): too small a specimen to show a band",
                  g.nx, g.ny, o.min_cells_across);
    return text;
  }
  if (z.contrast < o.match.min_contrast) {
    std::snprintf(text, sizeof text, "low contrast %.2g (below %.2g): the band does not stand out of the noise", z.contrast,
                  o.match.min_contrast);
    return text;
  }
  return "";
}

SnapshotResult analyse_snapshot(const Snapshot& snap, const fs::path& run_dir, const CellMapOptions& cells,
                                const AnalysisOptions& o) {
  SnapshotResult r;
  r.label = snap.label;
  r.eps1 = snap.eps1;
  r.section = xy_section(snap.box);
  r.maps = compute_cell_maps(snap, cells);
  r.coordination = coordination(snap.contacts);
  r.rotation_zone = detect_shear_zone(r.maps.grid, r.maps.rotation, o.zone);
  r.rotation_caveat = zone_caveat(r.rotation_zone, r.maps.grid, o);
  r.void_zone = detect_shear_zone(r.maps.grid, r.maps.void_ratio, o.zone);
  r.vortices = read_vortex_centres(run_dir, snap.label, o);
  return r;
}

void write_shear_zones(const fs::path& path, const std::vector<SnapshotResult>& results) {
  CsvWriter w({"eps1", "found", "centre_x", "centre_y", "angle_deg", "inclination_deg", "thickness",
               "thickness_truncated", "peak_rotation_deg", "background_rotation_deg", "contrast", "x_start",
               "y_start", "x_end", "y_end", "rotation_inside_deg", "rotation_outside_deg", "void_ratio_inside",
               "void_ratio_outside", "supported"},
              {"shear zone from the rotation map of each snapshot; lengths in m; geometry columns are 0 where found = 0; "
               "supported = 0: found, but the map is too small or the band too faint to count (summary.json says why)"});
  for (const auto& r : results) {
    const ShearZone& z = r.rotation_zone;
    const auto rot = zone_means(z, r.maps.grid, r.maps.rotation);
    const auto e = zone_means(z, r.maps.grid, r.maps.void_ratio);
    auto finite = [](double v) { return std::isfinite(v) ? v : 0.0; };
    if (!z.found) {
      w.row({r.eps1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, finite(rot.outside) * kDegreesPerRadian, 0, finite(e.outside), 0});
      continue;
    }
    w.row({r.eps1, 1, z.centre.x(), z.centre.y(), z.angle * kDegreesPerRadian, std::abs(z.angle) * kDegreesPerRadian, z.thickness,
           z.thickness_truncated ? 1.0 : 0.0, z.peak * kDegreesPerRadian, z.background * kDegreesPerRadian, z.contrast, z.start.x(),
           z.start.y(), z.end.x(), z.end.y(), finite(rot.inside) * kDegreesPerRadian, finite(rot.outside) * kDegreesPerRadian,
           finite(e.inside), finite(e.outside), r.rotation_caveat.empty() ? 1.0 : 0.0});
  }
  w.write(path);
}

void write_coordination(const fs::path& path, const std::vector<SnapshotResult>& results) {
  CsvWriter w({"eps1", "spheres", "rattlers", "coordination", "coordination_no_rattlers"},
              {"whole specimen; rattler = sphere with fewer than 2 contacts"});
  for (const auto& r : results) {
    const auto& c = r.coordination;
    w.row({r.eps1, static_cast<double>(c.spheres), static_cast<double>(c.rattlers), c.mean,
           std::isfinite(c.mean_no_rattlers) ? c.mean_no_rattlers : 0.0});
  }
  w.write(path);
}

Json zone_json(const ShearZone& z, double eps1, const std::string& caveat) {
  if (!z.found) return Json{{"eps1", eps1}, {"found", false}};
  Json j{{"eps1", eps1},
         {"found", true},
         {"supported", caveat.empty()},
         {"centre_m", {z.centre.x(), z.centre.y()}},
         {"angle_deg", z.angle * kDegreesPerRadian},
         {"thickness_m", z.thickness},
         {"thickness_truncated", z.thickness_truncated},
         {"contrast", z.contrast}};
  if (!caveat.empty()) j["caveat"] = caveat;
  return j;
}

Json eps_or_null(const std::vector<SnapshotResult>& results, std::optional<std::size_t> k) {
  return k ? Json(results[*k].eps1) : Json(nullptr);
}

// How each indicator at one snapshot relates to the final zone.
struct PrecursorRow {
  BandComparison rotation, void_ratio, vortex;
  VortexShare share;
  bool has_vortices = false;
};

PrecursorRow precursor_row(const SnapshotResult& r, const SnapshotResult& last, const AnalysisOptions& o) {
  const ShearZone& final_zone = last.rotation_zone;
  PrecursorRow row;
  row.rotation = compare_to_final(r.rotation_zone, r.section, final_zone, last.section, o.match);
  row.void_ratio = compare_to_final(r.void_zone, r.section, final_zone, last.section, o.match);
  row.share.area_share = zone_area_in(final_zone, last.section) / last.section.area();
  row.has_vortices = r.vortices.has_value();
  if (row.has_vortices) {
    row.share = vortex_share(*r.vortices, r.section, final_zone, last.section);
    // Vortices are located like the other indicators: the zone detector on their density map.
    const auto density = point_density(r.maps.grid, *r.vortices, o.vortex_kernel_cells * r.maps.cell_size);
    row.vortex = compare_to_final(detect_shear_zone(r.maps.grid, density, o.zone), r.section, final_zone,
                                  last.section, o.match);
  }
  return row;
}

void write_precursor_table(const fs::path& path, const std::vector<SnapshotResult>& results,
                           const std::vector<PrecursorRow>& rows) {
  CsvWriter w({"eps1", "rotation_match", "rotation_angle_diff_deg", "rotation_offset", "void_ratio_match",
               "void_ratio_angle_diff_deg", "void_ratio_offset", "has_vortices", "vortices", "vortices_inside",
               "fraction_inside", "area_share", "enrichment", "p_value", "vortex_match", "vortex_angle_diff_deg",
               "vortex_offset", "reference"},
              {"final shear zone: rotation map at eps1 " + std::to_string(results.back().eps1) +
               "; *_match = band detected from that indicator matches the final zone (docs/analysis.md); "
               "reference = 1: the snapshot that defines the final zone (matches itself; not counted)"});
  auto flag = [](bool b) { return b ? 1.0 : 0.0; };
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const PrecursorRow& p = rows[k];
    w.row({results[k].eps1, flag(p.rotation.matches), p.rotation.angle_difference * kDegreesPerRadian, p.rotation.offset,
           flag(p.void_ratio.matches), p.void_ratio.angle_difference * kDegreesPerRadian, p.void_ratio.offset,
           flag(p.has_vortices), static_cast<double>(p.share.total), static_cast<double>(p.share.inside),
           p.share.fraction, p.share.area_share, p.share.enrichment, p.share.p_value, flag(p.vortex.matches),
           p.vortex.angle_difference * kDegreesPerRadian, p.vortex.offset, flag(k + 1 == rows.size())});
  }
  w.write(path);
}

// Writes precursor.csv and returns the summary's "precursor" part.
Json precursor(const fs::path& path, const std::vector<SnapshotResult>& results, const AnalysisOptions& o) {
  std::vector<PrecursorRow> rows;
  for (const auto& r : results) rows.push_back(precursor_row(r, results.back(), o));
  write_precursor_table(path, results, rows);
  // The last snapshot defines the final zone and matches it trivially: the earliest
  // identification is sought among the snapshots before it.
  std::vector<std::optional<bool>> by_rotation, by_void, by_vortex;
  for (std::size_t k = 0; k + 1 < rows.size(); ++k) {
    const PrecursorRow& p = rows[k];
    by_rotation.push_back(p.rotation.matches);
    by_void.push_back(p.void_ratio.matches);
    by_vortex.push_back(p.has_vortices ? std::optional<bool>(p.vortex.matches) : std::nullopt);
  }
  const bool any_vortices = std::any_of(rows.begin(), rows.end(), [](const auto& p) { return p.has_vortices; });
  const SnapshotResult& last = results.back();
  const std::string& caveat = last.rotation_caveat;
  return Json{{"final_zone", zone_json(last.rotation_zone, last.eps1, caveat)},
              {"final_zone_supported", caveat.empty()},
              {"reference_snapshot_eps1", last.eps1},
              {"zone_area_share", rows.back().share.area_share},
              {"earliest_identification_eps1",
               {{"vortices", any_vortices ? eps_or_null(results, earliest_persistent(by_vortex)) : Json(nullptr)},
                {"rotation", eps_or_null(results, earliest_persistent(by_rotation))},
                {"void_ratio", eps_or_null(results, earliest_persistent(by_void))}}},
              {"vortex_data", any_vortices},
              {"criteria",
               {{"max_angle_difference_deg", o.match.max_angle_difference * kDegreesPerRadian},
                {"min_contrast", o.match.min_contrast},
                {"max_offset", "half the final thickness"},
                {"persistence", "matches at that snapshot and at every later one with data, the reference snapshot "
                                "(the last, which defines the final zone) not counted"}}}};
}

}  // namespace

namespace {

// The micromechanics of the snapshots that have a contacts file (output.contacts):
// micromechanics.csv (the Love–Weber stress and the fabric over the box, a row per snapshot), the
// per-cell maps maps/<label>_{mean_stress,deviator_stress,stress_direction,fabric_anisotropy,
// fabric_direction}.csv and the strong force network network/<label>.xdmf for ParaView.
class MicromechanicsOutput {
 public:
  // `planar`: a 2D run's snapshots (the in-plane p, q and the anisotropy of the normals' circle).
  MicromechanicsOutput(fs::path out_dir, bool planar)
      : out_dir_(std::move(out_dir)),
        planar_(planar),
        table_({"eps1", "sigma_xx", "sigma_yy", "sigma_zz", "sigma_xy", "sigma_xz", "sigma_yz", "fabric_xx", "fabric_yy",
                "fabric_zz", "anisotropy", "sphere_contacts", "wall_contacts", "external_loads"},
               {"Love-Weber stress over the snapshot's box [Pa], compression positive; fabric of the sphere-sphere contact normals",
                planar ? "2D: anisotropy a1 - a2 = 4 (F1 - F2) of the x-y block" : "anisotropy a1 - a3 = (15/2) (F1 - F3)"}) {}

  // Nothing when the snapshot has no contacts file.
  void add(const fs::path& run_dir, const Snapshot& snap, const SnapshotResult& r) {
    const fs::path file = run_dir / "snapshots" / ("contacts_" + snap.label + ".csv");
    if (!fs::exists(file)) return;
    const io::ContactTable table = io::read_contacts_csv(file);
    const std::vector<dem::ContactForce> contacts = contact_forces(snap, table, file.string());
    const Micromechanics m = micromechanics(snap, table, contacts);
    table_.row({snap.eps1, m.stress(0, 0), m.stress(1, 1), m.stress(2, 2), m.stress(0, 1), m.stress(0, 2), m.stress(1, 2),
                m.fabric(0, 0), m.fabric(1, 1), m.fabric(2, 2), m.anisotropy, static_cast<double>(m.sphere_contacts),
                static_cast<double>(m.wall_contacts), static_cast<double>(m.external_loads)});
    ++rows_;
    write_cell_maps(r, micromechanics_maps(snap, contacts, r.maps));
    write_network(snap.label, strong_force_network(snap, contacts));
  }

  // The number of snapshots with a contacts file (0: micromechanics.csv is not written).
  std::size_t finish() {
    if (rows_) table_.write(out_dir_ / "micromechanics.csv");
    return rows_;
  }

 private:
  void write_cell_maps(const SnapshotResult& r, const MicromechanicsMaps& mm) const {
    const fs::path dir = out_dir_ / "maps";
    const auto comments = map_comments(r);
    auto map = [&](const char* name, const Eigen::ArrayXXd& v, double scale, const std::string& what) {
      write_map(dir / (r.label + "_" + name + ".csv"), r.maps.grid, v, scale, comments(what));
    };
    map("mean_stress", mm.mean_stress, 1.0,
        std::string("Love-Weber mean stress ") + (planar_ ? "p = (sigma_xx + sigma_yy)/2" : "p = tr(sigma)/3") +
            " [Pa] of the spheres with centre in cell, over the cell's volume");
    map("deviator_stress", mm.deviator_stress, 1.0,
        planar_ ? "Love-Weber deviator q = sigma_1 - sigma_3 in the plane [Pa]" : "Love-Weber deviator q = sqrt(3/2 s:s) [Pa]");
    map("stress_direction", mm.stress_direction, kDegreesPerRadian,
        "major principal stress in the x-y plane, angle from +x [deg], (-90, 90]");
    map("fabric_anisotropy", mm.fabric_anisotropy, 1.0,
        planar_ ? "contact-normal fabric anisotropy 4 (F1 - F2) in the plane [-]" : "contact-normal fabric anisotropy (15/2)(F'1 - F'3) [-]");
    map("fabric_direction", mm.fabric_direction, kDegreesPerRadian,
        "major principal direction of the fabric in the x-y plane, angle from +x [deg], (-90, 90]");
  }

  void write_network(const std::string& label, const ForceNetwork& net) const {
    std::vector<Eigen::Matrix3Xd> segments(static_cast<std::size_t>(net.from.cols()), Eigen::Matrix3Xd(3, 2));
    for (Eigen::Index k = 0; k < net.from.cols(); ++k) {
      segments[static_cast<std::size_t>(k)].col(0) = net.from.col(k);
      segments[static_cast<std::size_t>(k)].col(1) = net.to.col(k);
    }
    make_folder(out_dir_ / "network");
    xdmf::Grid g = xdmf::Grid::polylines(segments);
    g.cell_field("normal_force", net.normal_force)
        .cell_field("relative_force", net.mean_normal_force > 0 ? Eigen::RowVectorXd(net.normal_force / net.mean_normal_force)
                                                                : net.normal_force);
    xdmf::write(out_dir_ / "network" / (label + ".xdmf"), g, "strong_network");
  }

  fs::path out_dir_;
  bool planar_;
  CsvWriter table_;
  std::size_t rows_ = 0;
};

}  // namespace

Json analyze_run(const fs::path& run_dir, const fs::path& out_dir, const AnalysisOptions& o) {
  const auto paths = list_snapshots(run_dir);
  std::optional<Snapshot> first = read_snapshot(paths.front());  // kept: it also gives the default d50
  // 2D (a layer of discs): the cell maps and the shear zone have their 2D form (areas of discs in
  // squares), the strain of the Delaunay triangles, the micromechanics' in-plane measures.
  const bool planar = first->dimension == 2;
  if (o.d50 && !(*o.d50 > 0)) throw InputError("--d50 must be positive");
  const double d50 = o.d50 ? *o.d50 : mass_median_diameter(first->radius);
  const CellMapOptions cells = cell_options(o, d50);
  make_folder(out_dir / "maps");

  std::vector<SnapshotResult> results;
  MicromechanicsOutput micro(out_dir, planar);
  for (const auto& path : paths) {
    const Snapshot snap = first ? std::move(*first) : read_snapshot(path);
    first.reset();
    results.push_back(analyse_snapshot(snap, run_dir, cells, o));
    SnapshotResult& r = results.back();
    write_maps(out_dir / "maps", r);
    micro.add(run_dir, snap, r);
    write_strain(out_dir, snap, r, o.strain_mesh);
    if (o.progress) {
      char band[96] = "not found";
      if (r.rotation_zone.found)
        std::snprintf(band, sizeof band, "%.1f deg, %.1f mm", r.rotation_zone.angle * kDegreesPerRadian, r.rotation_zone.thickness * 1e3);
      const std::string& caveat = r.rotation_caveat;
      o.progress("analyze: " + r.label + ": band " + band + (caveat.empty() ? "" : " (not supported: " + caveat + ")") +
                 (r.vortices ? ", " + std::to_string(r.vortices->size()) + " vortex centres" : ""));
    }
  }
  write_shear_zones(out_dir / "shear_zone.csv", results);
  write_coordination(out_dir / "coordination.csv", results);
  const std::size_t micro_rows = micro.finish();

  Json summary{{"run_dir", run_dir.string()},
               {"dimension", planar ? 2 : 3},
               {"snapshots", results.size()},
               {"d50_m", d50},
               {"cells",
                {{"size_m", cells.cell_size},
                 {"step_m", cells.cell_step},
                 {"slice_thickness_m", planar ? results.back().maps.slice_z1 - results.back().maps.slice_z0 : cells.slice_thickness},
                 {"slice_centre_m", cells.slice_centre ? Json(*cells.slice_centre) : Json("mid-depth")},
                 {"rotation_average", "volume-weighted"},
                 {"clip_to_material", cells.clip_to_material},
                 {"cells_outside_material_last", results.back().maps.cells_outside},
                 {"rattler", "fewer than 2 contacts"}}},
               {"vortex_kinds", {{"right", o.right_vortices}, {"left", o.left_vortices}}}};
  Json zones = Json::array();
  for (const auto& r : results) zones.push_back(zone_json(r.rotation_zone, r.eps1, r.rotation_caveat));
  summary["shear_zones"] = zones;
  summary["coordination"] = {{"first", results.front().coordination.mean},
                             {"last", results.back().coordination.mean}};
  summary["micromechanics_snapshots"] = micro_rows;  // those with a contacts file
  if (results.back().rotation_zone.found) {
    summary["precursor"] = precursor(out_dir / "precursor.csv", results, o);
  } else {
    summary["precursor"] = nullptr;
    summary["precursor_note"] = "no shear zone found in the last snapshot's rotation map";
  }
  write_json(out_dir / "summary.json", summary);
  return summary;
}

}  // namespace gh::analysis
