// Compression tests and specimens from Python, and the readers of their files as arrays
// (docs/python.md, "Tests as objects"). The scenario and specimen files are read by the library's
// own readers, so a dict (turned into TOML by grainhodge/__init__.py) is checked exactly as a file.
#include <pybind11/functional.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <optional>

#include "analysis/snapshot.hpp"
#include "bind.hpp"
#include "core/config.hpp"
#include "core/csv.hpp"
#include "core/error.hpp"
#include "core/json.hpp"
#include "core/output_dir.hpp"
#include "scenario/compression_test.hpp"
#include "scenario/preflight.hpp"
#include "specimen/config.hpp"
#include "specimen/generator.hpp"
#include "specimen/packing.hpp"

namespace gh::python {

namespace {

namespace fs = std::filesystem;

// A CSV table (the library's reader) as a dict of columns; the comment lines under "#comments".
py::dict table_dict(const CsvTable& t) {
  py::dict d;
  for (std::size_t c = 0; c < t.columns.size(); ++c) d[py::str(t.columns[c])] = vector_copy(t.rows.col(static_cast<Eigen::Index>(c)));
  py::list comments;
  for (const auto& line : t.comments) comments.append(line);
  d["#comments"] = comments;
  return d;
}

py::dict box_dict(const Box& b) {
  py::dict d;
  d["lo"] = vector_copy(b.lo);
  d["hi"] = vector_copy(b.hi);
  return d;
}

py::dict summary_dict(const scenario::RunSummary& s) {
  py::dict d;
  d["spheres"] = s.spheres;
  d["d50"] = s.d50;
  d["initial_void_ratio"] = s.initial_void_ratio;
  d["time_step"] = s.time_step;
  d["strain_rate"] = s.strain_rate;
  d["inertial_number"] = s.inertial_number;
  d["plate_speed"] = s.plate_speed;
  d["consolidation_steps"] = s.consolidation_steps;
  d["shear_steps"] = s.shear_steps;
  d["final_strain"] = s.final_strain;
  d["peak_phi_deg"] = s.peak_phi_deg;
  d["peak_eps1"] = s.peak_eps1;
  d["sigma1_at_start"] = s.sigma1_at_start;
  d["max_lateral_error"] = s.max_lateral_error;
  d["wall_seconds"] = s.wall_seconds;
  d["snapshots"] = s.snapshots;
  return d;
}

// A test and the output folder it holds (locked against a second grainhodge writing there). The
// test is shared with the EngineState objects (and so the numpy views) handed out from it.
struct PyCompressionTest {
  std::optional<OutputDir> dir;
  std::shared_ptr<scenario::CompressionTest> test;
  scenario::RunSummary last;
  scenario::CompressionTest& get() const {
    if (!test) throw InputError("the CompressionTest was closed");
    return *test;
  }
};

std::unique_ptr<PyCompressionTest> make_test(const std::optional<fs::path>& file, const std::string& text, const std::string& source,
                                             const fs::path& base_dir, const fs::path& out, int threads, bool quiet,
                                             bool resume, bool force, bool allow_implausible) {
  if (threads < 0) throw InputError("threads must be >= 0 (0: the default), not " + std::to_string(threads));
  scenario::RunOptions ro;
  ro.quiet = quiet;
  ro.threads = threads;
  ro.resume = resume;
  ro.limits.allow_implausible = allow_implausible;
  // As `grainhodge run`: every check that needs no folder first, so a refused input leaves nothing.
  scenario::Scenario sc = file ? scenario::load_scenario(*file) : scenario::parse_scenario(text, source, base_dir);
  scenario::validate(sc);
  scenario::preflight(sc, ro.limits);
  if (resume && !fs::is_regular_file(out / "checkpoint.bin"))
    throw InputError("resume: '" + (out / "checkpoint.bin").string() + "' is missing");
  auto t = std::make_unique<PyCompressionTest>();
  t->dir.emplace(scenario::claim_run_folder(out, resume, force, file ? *file : fs::path(), "out",
                                            "pass force=True to write into it anyway, resume=True to continue it"));
  t->test = std::make_shared<scenario::CompressionTest>(std::move(sc), out, ro);
  t->dir->keep();
  return t;
}

py::dict specimen_result(const specimen::SpecimenParams& p, const specimen::SpecimenResult& r) {
  py::dict d;
  d["positions"] = rows_copy(r.packing.centres);
  d["radii"] = vector_copy(r.packing.radii);
  d["box"] = box_dict(*r.packing.box);
  d["e0"] = r.e0;
  d["e0_target"] = p.e0;
  d["e0_met"] = r.e0_met;
  d["coordination"] = r.coordination;
  d["wall_stress"] = py::make_tuple(r.wall_stress[0], r.wall_stress[1], r.wall_stress[2], r.wall_stress[3], r.wall_stress[4], r.wall_stress[5]);
  d["grading_deviation"] = r.grading_deviation;
  d["unbalanced"] = r.unbalanced;
  d["compaction_friction_deg"] = r.compaction_friction * 180.0 / M_PI;
  d["stages"] = r.stages;
  d["steps"] = r.steps;
  d["dt"] = r.dt;
  d["seconds"] = r.seconds;
  return d;
}

}  // namespace

void register_compression(py::module_& m) {
  py::class_<PyCompressionTest>(m, "_CompressionTest")
      .def(py::init([](const std::optional<fs::path>& file, const std::string& text, const std::string& source, const fs::path& base_dir,
                       const fs::path& out, int threads, bool quiet, bool resume, bool force, bool allow_implausible) {
             return make_test(file, text, source, base_dir, out, threads, quiet, resume, force, allow_implausible);
           }),
           py::arg("file"), py::arg("text"), py::arg("source"), py::arg("base_dir"), py::arg("out"), py::arg("threads"),
           py::arg("quiet"), py::arg("resume"), py::arg("force"), py::arg("allow_implausible"))
      // The GIL is released while the test runs and taken again for the callback at each row.
      // The run holds its own reference: a callback that closes the test does not pull it away.
      .def("run", [](PyCompressionTest& t, double until_strain, double every, const std::function<void()>& callback) {
        const std::shared_ptr<scenario::CompressionTest> test = t.test;
        if (!test) throw InputError("the CompressionTest was closed");
        double next = test->strain();
        std::function<void()> on_row;
        if (callback)
          on_row = [&] {
            const double e = test->strain();
            if (e + 1e-12 < next) return;
            next = every > 0 ? (std::floor(e / every + 1e-9) + 1) * every : e;
            py::gil_scoped_acquire acquire;
            callback();
          };
        py::gil_scoped_release release;
        t.last = test->run(until_strain, on_row);
      }, py::arg("until_strain"), py::arg("every"), py::arg("callback"))
      .def_property_readonly("finished", [](const PyCompressionTest& t) { return t.get().finished(); })
      .def_property_readonly("strain", [](const PyCompressionTest& t) { return t.get().strain(); })
      .def_property_readonly("out", [](const PyCompressionTest& t) { return t.get().out(); })
      .def_property_readonly("engine", [](const PyCompressionTest& t) { return EngineState{t.test, &t.get().engine()}; })
      .def("summary", [](const PyCompressionTest& t) { return summary_dict(t.last); })
      .def("time_series", [](const PyCompressionTest& t) {
        const std::string& text = t.get().time_series_csv();
        return table_dict(parse_csv(text, (t.get().out() / "timeseries.csv").string()));
      })
      .def("write_checkpoint", [](PyCompressionTest& t) { t.get().write_checkpoint(); })
      .def("close", [](PyCompressionTest& t) {
        t.test.reset();
        t.dir.reset();
      });

  m.def("_specimen", [](const std::optional<fs::path>& file, const std::string& text, const std::string& source,
                        const std::optional<fs::path>& out, int threads, bool quiet, bool force, bool allow_implausible) {
    Config cfg = file ? Config::load(*file) : Config::parse(text, source);
    specimen::SpecimenParams p = specimen::read_specimen_config(cfg);
    p.quiet = quiet;
    p.threads = threads;
    specimen::validate(p);
    GuardLimits limits;
    limits.allow_implausible = allow_implausible;
    specimen::preflight(p, limits);
    std::optional<OutputDir> dir;
    if (out)
      dir.emplace(OutputDir::claim(*out, force ? OutputDir::Existing::reuse : OutputDir::Existing::refuse_nonempty, "out",
                                   "pass force=True to write into it anyway"));
    specimen::SpecimenResult r;
    {
      py::gil_scoped_release release;
      r = specimen::generate(p);
    }
    if (dir) {
      dir->keep();
      specimen::write_specimen_outputs(*out, p, r, file ? file->string() : source);
    }
    return specimen_result(p, r);
  }, py::arg("file"), py::arg("text"), py::arg("source"), py::arg("out"), py::arg("threads"), py::arg("quiet"), py::arg("force"),
     py::arg("allow_implausible"));

  m.def("read_packing", [](const fs::path& path) {
    const specimen::Packing p = specimen::read_packing(path);
    py::dict d;
    d["positions"] = rows_copy(p.centres);
    d["radii"] = vector_copy(p.radii);
    d["box"] = box_dict(p.walls());
    return d;
  }, py::arg("path"), "a packing CSV (x,y,z,r [m], optional '# box'): positions, radii, box (the spheres' bounds without one)");
  m.def("read_snapshot", [](const fs::path& path) {
    const analysis::Snapshot s = analysis::read_snapshot(path);
    py::dict d = table_dict(read_csv(path));
    d["#eps1"] = s.eps1;
    d["#step"] = s.step;
    d["#time"] = s.time;
    d["#box"] = box_dict(s.box);
    return d;
  }, py::arg("path"), "a snapshot CSV: every column (id, x, y, z, r, ..., dx_1, ...) as an array, and #eps1, #step, #time, #box");
  m.def("read_table", [](const fs::path& path) { return table_dict(read_csv(path)); }, py::arg("path"),
        "any of grainhodge's numeric CSV files (timeseries.csv, nodes.csv, maps, ...) as a dict of columns");
}

}  // namespace gh::python
