// The HHD, the vortices and the analysis maps on arrays (docs/python.md, "HHD and vortices"). The
// keyword options are the CLI's option names with '_' for '-' (grainhodge hhd --virtual-spacing →
// virtual_spacing=), checked as the CLI checks them.
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cmath>
#include <filesystem>
#include <optional>
#include <set>

#include "analysis/cell_maps.hpp"
#include "analysis/run_analysis.hpp"
#include "bind.hpp"
#include "core/atomic_file.hpp"
#include "core/config.hpp"
#include "core/error.hpp"
#include "core/guards.hpp"
#include "core/output_dir.hpp"
#include "hhd/decompose.hpp"
#include "hhd/output.hpp"
#include "io/hhd_tables.hpp"
#include "io/vortex_tables.hpp"
#include "vortices/io.hpp"
#include "vortices/pipeline.hpp"

namespace gh::python {

namespace {

namespace fs = std::filesystem;

py::object json_to_python(const Json& j) { return py::module_::import("json").attr("loads")(j.dump()); }

// Keyword options read once each; what is left over is refused with the nearest known name.
class Options {
 public:
  Options(const py::dict& kwargs, std::string what) : kw_(kwargs), what_(std::move(what)) {}
  template <class T>
  T get(const char* name, T fallback) {
    known_.push_back(name);
    if (!kw_.contains(name) || kw_[name].is_none()) return fallback;
    try {
      return kw_[name].cast<T>();
    } catch (const py::cast_error&) {
      throw InputError(what_ + ": " + name + " has the wrong type (" + std::string(py::str(py::type::of(kw_[name]).attr("__name__"))) + ")");
    }
  }
  long whole(const char* name, long fallback, long lo, long hi) {
    const double v = get<double>(name, static_cast<double>(fallback));
    if (!(v == std::floor(v)) || v < static_cast<double>(lo) || v > static_cast<double>(hi))
      throw InputError(what_ + ": " + name + " must be a whole number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], not " +
                       std::to_string(v));
    return static_cast<long>(v);
  }
  double number(const char* name, double fallback, Range range) {
    const double v = get<double>(name, fallback);
    if (!std::isfinite(v) || !range.contains(v))
      throw InputError(what_ + ": " + name + " = " + std::to_string(v) + " is outside " + range.describe());
    return v;
  }
  std::string choice(const char* name, const std::string& fallback, const std::vector<std::string>& allowed) {
    const std::string v = get<std::string>(name, fallback);
    if (std::find(allowed.begin(), allowed.end(), v) == allowed.end()) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      throw InputError(what_ + ": " + name + " = '" + v + "' is not one of " + list);
    }
    return v;
  }
  bool has(const char* name) const { return kw_.contains(name) && !kw_[name].is_none(); }
  py::object raw(const char* name) {
    known_.push_back(name);
    return has(name) ? py::object(kw_[name]) : py::none();
  }
  // InputError for every keyword that was not read, with the nearest known one.
  void finish() const {
    std::string problems;
    for (const auto& item : kw_) {
      const std::string key = py::str(item.first);
      if (std::find(known_.begin(), known_.end(), key) != known_.end()) continue;
      std::string best;
      std::size_t best_d = 4;
      for (const auto& k : known_)
        if (const std::size_t d = edit_distance(key, k); d < best_d) best_d = d, best = k;
      problems += (problems.empty() ? "" : "; ") + ("unknown option '" + key + "'") + (best.empty() ? "" : " (did you mean '" + best + "'?)");
    }
    if (!problems.empty()) throw InputError(what_ + ": " + problems);
  }

 private:
  py::dict kw_;
  std::string what_;
  std::vector<std::string> known_;
};

hhd::CellSelection cell_selection(const std::string& s) {
  return s == "all" ? hhd::CellSelection::all : s == "specimen" ? hhd::CellSelection::specimen : hhd::CellSelection::true_cells;
}

// A decomposition and the views of its arrays.
struct HhdResult {
  hhd::Result r;
};

HhdResult run_hhd(const py::handle& points, const py::handle& increments, const py::dict& kwargs) {
  Options o(kwargs, "hhd");
  const py::array p = py::array::ensure(points);
  if (!p || p.ndim() != 2 || (p.shape(1) != 2 && p.shape(1) != 3)) throw InputError("hhd: points must be an (N, 2) or (N, 3) array");
  const int dim = static_cast<int>(p.shape(1));
  hhd::Input in;
  in.points = matrix_from_rows(points, dim, "hhd: points");
  in.displacement = matrix_from_rows(increments, dim, "hhd: increments", in.points.cols());
  if (o.has("radii")) in.radii = vector_from(o.raw("radii"), "hhd: radii", in.points.cols());
  else o.raw("radii");
  hhd::Options opt;
  auto& v = opt.virtual_nodes;
  v.enabled = o.get<bool>("virtual", true);
  v.distance = o.number("virtual_distance", v.distance, Range::positive());
  v.spacing = o.number("virtual_spacing", v.spacing, Range::positive());
  v.radius = o.number("virtual_radius", v.radius, Range::positive());
  v.jitter = o.number("virtual_jitter", v.jitter, Range::closed(0.0, 0.45));
  opt.padding_mesh = o.choice("padding_mesh", "structured", {"structured", "delaunay"}) == "delaunay" ? hhd::PaddingMesh::delaunay
                                                                                                      : hhd::PaddingMesh::structured;
  opt.mesh.kind = o.choice("mesh", "delaunay", {"delaunay", "regular"}) == "regular" ? mesh::Kind::regular : mesh::Kind::delaunay;
  opt.mesh.hull_sliver_quality = o.number("hull_sliver_quality", opt.mesh.hull_sliver_quality, Range::closed(0.0, 1.0));
  opt.field.kind = hhd::parse_field(o.choice("field", "raw", {"raw", "affine", "local"}));
  if (o.has("local_sigma")) opt.field.local_sigma = o.number("local_sigma", 0.0, Range::positive());
  else o.raw("local_sigma");
  opt.null_count = static_cast<int>(o.whole("null", 0, 0, 1000));
  opt.null_seed = o.get<std::uint64_t>("null_seed", opt.null_seed);
  opt.solver.null_tolerance = o.number("null_tolerance", opt.solver.null_tolerance, Range::positive());
  const std::string solver = o.choice("solver", "auto", {"auto", "direct", "amg"});
  opt.solver.kind = solver == "direct" ? hhd::SolverKind::direct : solver == "amg" ? hhd::SolverKind::amg : hhd::SolverKind::automatic;
  opt.solver.tolerance = o.number("tolerance", opt.solver.tolerance, Range::positive());
  const std::string boundary = o.choice("vector_boundary", "box", {"box", "hull"});
  opt.boundary.vector = boundary == "hull" ? hhd::VectorBoundary::hull : hhd::VectorBoundary::box;
  opt.solver.curl_curl_refinement = o.get<bool>("curl_curl", false);
  o.finish();
  if (opt.mesh.kind == mesh::Kind::regular && in.radii.size() == 0) throw InputError("hhd: mesh='regular' needs radii=");
  if (opt.field.kind == hhd::FieldKind::local && opt.field.local_sigma == 0 && in.radii.size() == 0)
    throw InputError("hhd: field='local' needs radii= (sigma = 5·d50) or local_sigma= [m]");
  if (opt.null_count > 0 && (opt.solver.curl_curl_refinement || boundary == "hull"))
    throw InputError("hhd: null cannot be combined with curl_curl or vector_boundary='hull'");
  hhd::preflight(in, opt, GuardLimits{});
  HhdResult out;
  py::gil_scoped_release release;
  out.r = hhd::decompose(in, opt);
  return out;
}

py::dict extrema_dict(const std::vector<io::ExtremumRow>& rows) {
  const auto n = static_cast<Eigen::Index>(rows.size());
  Eigen::VectorXd z(n), x(n), y(n), value(n), persistence(n), diameter(n), circulation(n);
  py::list kind;
  for (Eigen::Index k = 0; k < n; ++k) {
    const auto& r = rows[static_cast<std::size_t>(k)];
    z(k) = r.section_z, x(k) = r.x, y(k) = r.y, value(k) = r.value, persistence(k) = r.persistence;
    diameter(k) = r.diameter, circulation(k) = r.circulation;
    kind.append(std::string(io::handedness_name(r.kind)));
  }
  py::dict d;
  d["section_z"] = vector_copy(z);
  d["x"] = vector_copy(x);
  d["y"] = vector_copy(y);
  d["value"] = vector_copy(value);
  d["kind"] = py::module_::import("numpy").attr("array")(kind);
  d["persistence"] = vector_copy(persistence);
  d["diameter"] = vector_copy(diameter);
  d["circulation"] = vector_copy(circulation);
  return d;
}

py::dict run_vortices(const py::object& source, const py::dict& kwargs) {
  Options o(kwargs, "vortices");
  io::HhdPotential field;
  const std::string cells = o.choice("cells", "specimen", {"true", "specimen", "all"});
  if (py::isinstance<HhdResult>(source)) {
    field = hhd::potential_field(source.cast<const HhdResult&>().r, cell_selection(cells));
  } else if (py::isinstance<py::str>(source) || py::hasattr(source, "__fspath__")) {
    field = io::read_hhd_potential(source.cast<fs::path>());  // an HHD folder of `grainhodge hhd`
  } else {
    throw InputError("vortices: expected an HhdResult or an HHD folder's path, got " +
                     std::string(py::str(py::type::of(source).attr("__name__"))));
  }
  vortices::VortexOptions v;
  const py::object sections = o.raw("sections");
  if (!sections.is_none()) {
    if (py::isinstance<py::int_>(sections)) {
      v.section_count = sections.cast<int>();
      if (v.section_count < 1) throw InputError("vortices: sections must be >= 1");
    } else if (!py::isinstance<py::str>(sections) || sections.cast<std::string>() != "paper") {
      throw InputError("vortices: sections must be 'paper' (front, mid, rear) or a number of sections");
    }
  }
  v.depths = o.get<std::vector<double>>("depths", {});
  if (!v.depths.empty() && !sections.is_none()) throw InputError("vortices: give depths or sections, not both");
  v.spacing = o.has("spacing") ? o.number("spacing", 0, Range::positive()) : (o.raw("spacing"), 0.0);
  v.persistence = o.number("persistence", v.persistence, Range::non_negative());
  const std::string threshold = o.choice("threshold", "auto", {"auto", "null", "range"});
  v.threshold = threshold == "null" ? vortices::ThresholdMode::null : threshold == "range" ? vortices::ThresholdMode::range
                                                                                        : vortices::ThresholdMode::automatic;
  v.null_false = o.number("null_false", v.null_false, Range::non_negative());
  v.size_radius = o.has("size_radius") ? o.number("size_radius", 0, Range::positive()) : (o.raw("size_radius"), 0.0);
  v.face_inset = o.has("face_inset") ? o.number("face_inset", 0, Range::non_negative()) : (o.raw("face_inset"), -1.0);
  v.line_sections = o.has("line_sections") ? static_cast<int>(o.whole("line_sections", 0, 2, 1000000)) : (o.raw("line_sections"), 0);
  v.link_distance = o.has("link_distance") ? o.number("link_distance", 0, Range::positive()) : (o.raw("link_distance"), 0.0);
  const py::object out = o.raw("out");
  o.finish();
  std::optional<OutputDir> dir;
  if (!out.is_none()) dir.emplace(OutputDir::claim(out.cast<fs::path>(), OutputDir::Existing::reuse, "out"));
  vortices::VortexAnalysis a;
  {
    py::gil_scoped_release release;
    a = vortices::analyse_vortices(field, v);
  }
  if (dir) {
    dir->keep();
    vortices::write_vortex_outputs(dir->path(), a);
  }
  py::dict d;
  d["extrema"] = extrema_dict(vortices::extremum_rows(a.sections));
  py::list lines;
  for (const auto& l : a.lines) {
    Vec3Array pts(3, static_cast<Eigen::Index>(l.points.size()));
    for (std::size_t k = 0; k < l.points.size(); ++k) pts.col(static_cast<Eigen::Index>(k)) = l.points[k];
    py::dict line;
    line["kind"] = std::string(io::handedness_name(l.kind));
    line["points"] = rows_copy(pts);
    lines.append(line);
  }
  d["lines"] = lines;
  py::list maps;
  for (const auto& m : a.maps) {
    py::dict map;
    map["z"] = m.z;
    map["x0"] = m.grid.x0, map["y0"] = m.grid.y0, map["spacing"] = m.grid.spacing;
    map["values"] = rows_copy(m.values);  // values(i, j) at (x0 + i·spacing, y0 + j·spacing): rows_copy gives [j, i]
    maps.append(map);
  }
  d["maps"] = maps;
  d["summary"] = json_to_python(vortices::vortex_summary(a));
  return d;
}

}  // namespace

void register_hhd(py::module_& m) {
  py::class_<HhdResult>(m, "HhdResult", "a decomposition: the mesh (true nodes first, then virtual ones) and the fields (views)")
      .def_property_readonly("dim", [](const HhdResult& h) { return h.r.mesh.dim; })
      .def_property_readonly("points", [](py::object self) { return rows_view(self.cast<const HhdResult&>().r.mesh.points, self); },
                             "every node [m], N_all × dim")
      .def_property_readonly("virtual", [](py::object self) {
        const auto& v = self.cast<const HhdResult&>().r.mesh.is_virtual;
        return vector_view(v.data(), v.size(), self);
      }, "1 for a virtual (padding) node")
      .def_property_readonly("cells", [](py::object self) {
        const auto& c = self.cast<const HhdResult&>().r.mesh.cells;
        return rows_copy(c);
      }, "node indices of each cell, T × (dim + 1)")
      .def_property_readonly("u", [](py::object self) {
        const auto& u = self.cast<const HhdResult&>().r.hhd.u;
        return vector_view(u.data(), u.size(), self);
      }, "scalar potential per node")
      .def_property_readonly("v", [](py::object self) { return rows_view(self.cast<const HhdResult&>().r.hhd.v, self); },
                             "vector potential per node (3D: N × 3; 2D: N × 1, the stream function ψ)")
      .def_property_readonly("nodal_displacement", [](py::object self) {
        return rows_view(self.cast<const HhdResult&>().r.nodal_displacement, self);
      }, "the decomposed nodal field (after an affine or local subtraction), N_all × dim")
      .def_property_readonly("xi", [](py::object self) { return rows_view(self.cast<const HhdResult&>().r.hhd.xi, self); },
                             "the field per cell, T × dim")
      .def_property_readonly("grad_u", [](py::object self) { return rows_view(self.cast<const HhdResult&>().r.hhd.grad_u, self); })
      .def_property_readonly("curl_v", [](py::object self) { return rows_view(self.cast<const HhdResult&>().r.hhd.curl_v, self); })
      .def_property_readonly("h", [](py::object self) { return rows_view(self.cast<const HhdResult&>().r.hhd.harmonic, self); },
                             "harmonic remainder ξ − ∇u − ∇×v per cell")
      .def_property_readonly("volume", [](py::object self) {
        const auto& v = self.cast<const HhdResult&>().r.hhd.volume;
        return vector_view(v.data(), v.size(), self);
      }, "cell volume (2D: area)")
      .def_property_readonly("true_cell", [](py::object self) {
        const auto& v = self.cast<const HhdResult&>().r.hhd.true_cell;
        return vector_view(v.data(), v.size(), self);
      }, "1 for a cell without virtual nodes")
      .def_property_readonly("null_potential", [](py::object self) {
        return rows_view(self.cast<const HhdResult&>().r.hhd.extra_potential, self);
      }, "the surrogates' out-of-plane potentials, N_all × S (null=S)")
      .def("summary", [](const HhdResult& h) { return json_to_python(hhd::summary_json(h.r)); },
           "counts, norms, orthogonality, energy gap, mesh quality, solver reports (summary.json of grainhodge hhd)")
      .def("write", [](const HhdResult& h, const fs::path& out, const std::string& cells, bool paraview) {
        OutputDir dir = OutputDir::claim(out, OutputDir::Existing::reuse, "out");
        dir.keep();
        const auto sel = cell_selection(cells);
        hhd::write_nodes_csv(out / "nodes.csv", h.r);
        if (paraview) hhd::write_paraview(out / "mesh.xdmf", h.r, sel);
        else hhd::write_cells_csv(out / "cells.csv", h.r, sel);
        if (h.r.hhd.extra_potential.rows() > 0) hhd::write_null_csv(out / "null.csv", h.r, sel);
        write_json(out / "summary.json", hhd::summary_json(h.r));
      }, py::arg("out"), py::arg("cells") = "true", py::arg("paraview") = true,
         "the files of `grainhodge hhd` (nodes.csv, mesh.xdmf + mesh.h5 or cells.csv, null.csv, summary.json)");
  m.def("_hhd", &run_hhd, py::arg("points"), py::arg("increments"), py::arg("options"));
  m.def("_vortices", &run_vortices, py::arg("source"), py::arg("options"));
  m.def("read_extrema", [](const fs::path& path) { return extrema_dict(io::parse_extrema_csv(read_file(path), path.string())); },
        py::arg("path"), "extrema.csv of `grainhodge vortices` as arrays (kind: 'right' / 'left'), as vortices()['extrema']");

  m.def("_cell_maps", [](const py::handle& centres, const py::handle& radii, std::array<double, 3> lo, std::array<double, 3> hi,
                         const py::handle& rotations, const py::handle& contacts, double cell_size, double cell_step,
                         double slice_thickness, std::optional<double> slice_centre, bool clip_to_material) {
    analysis::Snapshot s;
    s.source = "cell_maps";
    s.centre = matrix_from_rows(centres, 3, "cell_maps: centres");
    const Eigen::Index n = s.centre.cols();
    s.radius = vector_from(radii, "cell_maps: radii", n);
    for (int a = 0; a < 3; ++a) s.box.lo[a] = lo[static_cast<std::size_t>(a)], s.box.hi[a] = hi[static_cast<std::size_t>(a)];
    if (!s.box.valid()) throw InputError("cell_maps: box hi must exceed lo along every axis");
    s.rotation = rotations.is_none() ? Vec3Array(Vec3Array::Zero(3, n)) : Vec3Array(matrix_from_rows(rotations, 3, "cell_maps: rotations", n));
    s.contacts = contacts.is_none() ? Eigen::VectorXi(Eigen::VectorXi::Zero(n))
                                    : Eigen::VectorXi(vector_from(contacts, "cell_maps: contacts", n).cast<int>());
    s.id = Eigen::VectorXi::LinSpaced(n, 0, static_cast<int>(n) - 1);
    analysis::CellMapOptions o{cell_size, cell_step, slice_thickness, slice_centre, clip_to_material};
    const analysis::CellMaps c = analysis::compute_cell_maps(s, o);
    py::dict d;
    Eigen::VectorXd x(c.grid.nx), y(c.grid.ny);
    for (int i = 0; i < c.grid.nx; ++i) x(i) = c.grid.x(i);
    for (int j = 0; j < c.grid.ny; ++j) y(j) = c.grid.y(j);
    d["x"] = vector_copy(x);
    d["y"] = vector_copy(y);
    // nx × ny in the library; [j, i] (rows along y) here, as an image.
    d["void_ratio"] = rows_copy(c.void_ratio.matrix());
    d["rotation"] = rows_copy(c.rotation.matrix());
    d["coordination"] = rows_copy(c.coordination.matrix());
    d["coordination_no_rattlers"] = rows_copy(c.coordination_no_rattlers.matrix());
    d["slice"] = py::make_tuple(c.slice_z0, c.slice_z1);
    d["cells_outside"] = c.cells_outside;
    return d;
  });

  m.def("_analyze", [](const fs::path& run_dir, const fs::path& out, const py::dict& kwargs) {
    Options o(kwargs, "analyze");
    analysis::AnalysisOptions a;
    if (o.has("d50")) a.d50 = o.number("d50", 0, Range::positive()); else o.raw("d50");
    if (o.has("cell_size")) a.cell_size = o.number("cell_size", 0, Range::positive()); else o.raw("cell_size");
    if (o.has("cell_step")) a.cell_step = o.number("cell_step", 0, Range::positive()); else o.raw("cell_step");
    if (o.has("slice_thickness")) a.slice_thickness = o.number("slice_thickness", 0, Range::positive()); else o.raw("slice_thickness");
    if (o.has("slice_centre")) a.slice_centre = o.number("slice_centre", 0, Range{}); else o.raw("slice_centre");
    a.clip_to_material = o.get<bool>("clip_to_material", true);
    a.strain_mesh = o.get<bool>("strain_mesh", false);
    if (o.has("vortices")) a.vortices_dir = o.raw("vortices").cast<fs::path>(); else o.raw("vortices");
    o.finish();
    OutputDir dir = OutputDir::claim(out, OutputDir::Existing::reuse, "out");
    dir.keep();
    Json summary;
    {
      py::gil_scoped_release release;
      summary = analysis::analyze_run(run_dir, out, a);
    }
    return json_to_python(summary);
  });
}

}  // namespace gh::python
