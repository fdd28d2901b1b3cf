#include "vortices/pipeline.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "core/atomic_file.hpp"
#include "core/csv.hpp"
#include "core/error.hpp"
#include "io/xdmf.hpp"
#include "vortices/size.hpp"

namespace gh::vortices {

namespace {

// The threshold of each section: from the surrogates' maps of that section (calibration.hpp), or the
// range fraction. `surrogate_maps[k][s]` is surrogate k's map of section s.
std::vector<double> section_thresholds(const std::vector<GridMap>& maps, const std::vector<std::vector<GridMap>>& surrogate_maps,
                                       const VortexAnalysis& a, std::vector<NullThreshold>* null) {
  std::vector<double> t;
  for (std::size_t s = 0; s < maps.size(); ++s) {
    if (!a.calibrated) {
      t.push_back(a.persistence * value_range(maps[s]));
      continue;
    }
    std::vector<GridMap> of_section;
    for (const auto& k : surrogate_maps) of_section.push_back(k[s]);
    const NullThreshold n = null_threshold(of_section, a.null_false);
    t.push_back(n.threshold);
    if (null) null->push_back(n);
  }
  return t;
}

// The gauge-free check of every reported section's extrema, from r sampled like the potential.
void check_cores(const PotentialField& field, const std::vector<double>& depths, const GridSpec& grid, VortexAnalysis& a) {
  if (field.cell_curl.cols() == 0) return;
  const Eigen::Index n = field.points.cols();
  std::array<Eigen::VectorXd, 2> nodal;
  for (int c = 0; c < 2; ++c) nodal[c] = nodal_average(n, field.cells, field.cell_curl.row(c).transpose(), field.cell_volume);
  // Nodes in no cell of the file get 0: they lie only in cells that are not sampled either.
  for (auto& v : nodal) v = v.unaryExpr([](double x) { return std::isfinite(x) ? x : 0.0; });
  std::array<std::vector<GridMap>, 2> maps;
  for (int c = 0; c < 2; ++c)
    maps[c] = field.dim == 2 ? std::vector<GridMap>{sample_plane(field.points, field.cells, nodal[c], field.is_virtual, grid)}
                             : sample_sections(field.points, field.cells, nodal[c], field.is_virtual, depths, grid);
  for (std::size_t s = 0; s < a.sections.size(); ++s) {
    const FlowMaps flow{maps[0][s], maps[1][s]};
    a.rotation_dominated.push_back(rotation_dominated_fraction(flow));
    std::vector<CoreCheck> checks;
    for (const Extremum& e : a.sections[s].extrema) checks.push_back(check_core(flow, e));
    a.core_checks.push_back(std::move(checks));
  }
}

}  // namespace

VortexAnalysis analyse_vortices(const PotentialField& field, const VortexOptions& options) {
  if (field.dim != 2 && field.dim != 3) throw InputError("vortices: the field must be 2D or 3D");
  if (field.points.rows() != field.dim || field.cells.rows() != field.dim + 1)
    throw InputError("vortices: points or cells do not match the dimension");
  if (!(options.persistence >= 0)) throw InputError("vortices: --persistence must be ≥ 0");
  if (!(options.null_false >= 0)) throw InputError("vortices: --null-false must be ≥ 0");
  if (!(options.size_radius >= 0)) throw InputError("vortices: --size-radius must be > 0 (0: the default)");
  const bool have_null = field.null_potential.rows() > 0;
  if (options.threshold == ThresholdMode::null && !have_null)
    throw InputError("vortices: --threshold null needs the surrogates of `grainhodge hhd --null N` (null.csv)");
  if (have_null && field.null_potential.cols() != field.points.cols())
    throw InputError("vortices: the surrogate potentials do not match the nodes");
  if (options.spacing < 0 || !std::isfinite(options.spacing)) throw InputError("vortices: --spacing must be > 0 (0: the default)");
  if (options.link_distance < 0) throw InputError("vortices: --link-distance must be > 0 (0: the default)");
  if (options.section_count < 0) throw InputError("vortices: the number of sections must be ≥ 1");
  if (options.line_sections < 0 || options.line_sections == 1)
    throw InputError("vortices: --line-sections must be at least 2");

  VortexAnalysis a;
  a.dim = field.dim;
  a.persistence = options.persistence;
  a.calibrated = options.threshold == ThresholdMode::null || (options.threshold == ThresholdMode::automatic && have_null);
  a.null_false = options.null_false;
  if (options.spacing > 0) {
    a.spacing = options.spacing;
    a.spacing_source = "given";
  } else {
    a.spacing = 0.5 * median_nearest_true_neighbour(field.points, field.cells, field.is_virtual);
    a.spacing_source = "median nearest neighbour / 2";
  }
  a.size_radius = options.size_radius > 0 ? options.size_radius : 16 * a.spacing;
  const GridSpec grid = grid_covering_true_nodes(field.points, field.is_virtual, a.spacing);
  const int surrogates = a.calibrated ? static_cast<int>(field.null_potential.rows()) : 0;

  if (field.dim == 2) {
    a.maps.push_back(sample_plane(field.points, field.cells, field.potential, field.is_virtual, grid));
    std::vector<std::vector<GridMap>> null_maps;
    for (int k = 0; k < surrogates; ++k)
      null_maps.push_back({sample_plane(field.points, field.cells, field.null_potential.row(k).transpose(), field.is_virtual, grid)});
    a.thresholds = section_thresholds(a.maps, null_maps, a, &a.null);
    a.sections.push_back({a.maps.back().z, persistent_extrema_above(a.maps.back(), a.thresholds[0])});
    measure_vortices(a.maps.back(), a.sections.back().extrema, a.size_radius);
    a.plain_counts.push_back(static_cast<Eigen::Index>(persistent_extrema(a.maps.back(), 0).size()));
    check_cores(field, {}, grid, a);
    return a;
  }

  const Eigen::Matrix3Xd points = field.points;
  const Tets tets = field.cells;
  const auto [z_min, z_max] = true_depth_range(points, field.is_virtual);
  a.face_inset = options.face_inset >= 0 ? options.face_inset : a.spacing;
  if (2 * a.face_inset >= z_max - z_min) a.face_inset = 0;  // a specimen thinner than two grid spacings
  std::vector<double> depths = options.depths;
  for (const double z : depths)
    if (!(z >= z_min && z <= z_max))
      throw InputError("vortices: section depth " + format_number(z) + " m is outside the specimen's z-range [" +
                       format_number(z_min) + ", " + format_number(z_max) + "] m");
  if (depths.empty())
    depths = options.section_count > 0 ? even_sections(z_min, z_max, options.section_count, a.face_inset)
                                       : paper_sections(z_min, z_max, a.face_inset);

  // Line sections need a depth to spread over; a specimen one node thick has no vortex lines.
  const double line_depth = z_max - z_min - 2 * a.face_inset;
  if (line_depth > 0) {
    const int n_lines = options.line_sections > 0
                            ? options.line_sections
                            : std::max(2, static_cast<int>(std::floor(line_depth / (2 * a.spacing))) + 1);
    a.line_depths = even_sections(z_min, z_max, n_lines, a.face_inset);
    const double dz = line_depth / (n_lines - 1);
    a.link_distance = options.link_distance > 0 ? options.link_distance : dz + 4 * a.spacing;
  }

  // One pass over the tetrahedra for the reported and the line sections together.
  std::vector<double> all = depths;
  all.insert(all.end(), a.line_depths.begin(), a.line_depths.end());
  std::vector<GridMap> maps = sample_sections(points, tets, field.potential, field.is_virtual, all, grid);
  // Each surrogate on the same sections (one pass over the tetrahedra each); every section, line
  // sections too, gets its own threshold.
  std::vector<std::vector<GridMap>> null_maps;
  for (int k = 0; k < surrogates; ++k)
    null_maps.push_back(sample_sections(points, tets, field.null_potential.row(k).transpose(), field.is_virtual, all, grid));
  std::vector<NullThreshold> null;
  const std::vector<double> thresholds = section_thresholds(maps, null_maps, a, &null);
  std::vector<SectionExtrema> line_sections;
  for (std::size_t k = 0; k < maps.size(); ++k) {
    SectionExtrema found{maps[k].z, persistent_extrema_above(maps[k], thresholds[k])};
    if (k < depths.size()) {
      measure_vortices(maps[k], found.extrema, a.size_radius);
      a.sections.push_back(std::move(found));
      a.thresholds.push_back(thresholds[k]);
      if (a.calibrated) a.null.push_back(null[k]);
      a.plain_counts.push_back(static_cast<Eigen::Index>(persistent_extrema(maps[k], 0).size()));
      a.maps.push_back(std::move(maps[k]));
    } else {
      line_sections.push_back(std::move(found));
    }
  }
  a.lines = link_vortex_lines(line_sections, a.link_distance);
  check_cores(field, depths, grid, a);
  return a;
}

Json vortex_summary(const VortexAnalysis& a) {
  Json j;
  j["dim"] = a.dim;
  j["parameters"] = {{"spacing_m", a.spacing},
                     {"spacing_source", a.spacing_source},
                     {"threshold", a.calibrated ? "null" : "range"},
                     {"persistence_fraction", a.persistence},
                     {"null_false", a.null_false},
                     {"null_surrogates", a.null.empty() ? 0 : a.null.front().surrogates},
                     {"size_radius_m", a.size_radius},
                     {"face_inset_m", a.face_inset},
                     {"link_distance_m", a.link_distance},
                     {"line_sections", a.line_depths.size()}};
  if (!a.maps.empty()) {
    const GridSpec& g = a.maps.front().grid;
    j["grid"] = {{"x0", g.x0}, {"y0", g.y0}, {"nx", g.nx}, {"ny", g.ny}};
  }
  Json sections = Json::array();
  for (std::size_t k = 0; k < a.sections.size(); ++k) {
    int right = 0, left = 0;
    for (const auto& e : a.sections[k].extrema) (e.kind == Handedness::right ? right : left) += 1;
    const GridMap& m = a.maps[k];
    Json s = {{"z", a.sections[k].z},
              {"map", section_file_stem(m.z) + ".csv"},
              {"valid_points", m.valid_count()},
              {"right", right},
              {"left", left},
              {"plain_extrema", a.plain_counts[k]},
              {"threshold", a.thresholds[k]}};
    if (a.calibrated) {
      s["expected_false"] = a.null[k].expected_false;
      s["null_mean_extrema"] = a.null[k].mean_extrema;
    }
    if (k < a.core_checks.size()) {
      int confirmed = 0;
      for (const CoreCheck& c : a.core_checks[k]) confirmed += c.confirmed;
      s["okubo_weiss_confirmed"] = confirmed;
      s["rotation_dominated_fraction"] = a.rotation_dominated[k];
    }
    if (m.valid_count() > 0) {
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      for (Eigen::Index p = 0; p < m.values.size(); ++p)
        if (std::isfinite(m.values(p))) lo = std::min(lo, m.values(p)), hi = std::max(hi, m.values(p));
      s["min"] = lo;
      s["max"] = hi;
    }
    sections.push_back(s);
  }
  j["sections"] = sections;
  int right = 0, left = 0;
  for (const auto& l : a.lines) (l.kind == Handedness::right ? right : left) += 1;
  j["lines"] = {{"right", right}, {"left", left}};
  return j;
}

void write_vortex_outputs(const std::filesystem::path& out_dir, const VortexAnalysis& a, const Json& extra) {
  std::error_code ec;
  std::filesystem::create_directories(out_dir / "maps", ec);
  if (ec) throw RuntimeFailure("cannot create " + (out_dir / "maps").string() + ": " + ec.message());
  const std::string value_name = a.dim == 3 ? "vz" : "v";
  for (const GridMap& m : a.maps) {
    const std::string stem = section_file_stem(m.z);
    write_file_atomic(out_dir / "maps" / (stem + ".csv"), map_csv(m, value_name));
  }
  // ParaView: all sections in one spatial collection (each map at its depth), lines, extrema.
  std::vector<xdmf::Grid> maps;
  maps.reserve(a.maps.size());
  std::vector<std::pair<std::string, const xdmf::Grid*>> blocks;
  for (const GridMap& m : a.maps) {
    maps.push_back(map_grid(m, value_name));
    blocks.push_back({section_file_stem(m.z), &maps.back()});
  }
  if (!blocks.empty()) xdmf::write(out_dir / "maps.xdmf", blocks);
  write_file_atomic(out_dir / "extrema.csv", io::extrema_csv(extremum_rows(a.sections)));
  xdmf::write(out_dir / "extrema.xdmf", extrema_grid(a.sections), "extrema");
  write_file_atomic(out_dir / "lines.csv", io::lines_csv(a.lines));
  xdmf::write(out_dir / "lines.xdmf", lines_grid(a.lines), "lines");
  Json summary = vortex_summary(a);
  if (extra.is_object())
    for (const auto& [key, value] : extra.items()) summary[key] = value;
  write_json(out_dir / "summary.json", summary);
}

}  // namespace gh::vortices
