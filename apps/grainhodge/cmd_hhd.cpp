// `grainhodge hhd`: Helmholtz–Hodge decomposition of a nodal displacement field (issue 5).
#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <map>
#include <string>
#include <thread>

#include "command.hpp"
#include "core/csv.hpp"
#include "core/error.hpp"
#include "core/json.hpp"
#include "core/output_dir.hpp"
#include "hhd/decompose.hpp"
#include "hhd/input.hpp"
#include "hhd/output.hpp"

namespace {

struct HhdArgs {
  std::string input, out;
  int dim = 3;
  bool no_virtual = false;
  gh::hhd::Options options;
  std::string mesh = "delaunay", solver = "auto", padding_mesh = "structured", vector_boundary = "box";
  std::string field = "raw", cells = "true";
  bool all_cells = false, no_paraview = false, subtract_affine = false, cells_csv = false;
  std::string increment;  // "K" or "K:J"; empty: the strain window
};

void run_hhd(const HhdArgs& args, const gh::cli::Global& global) {
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  auto progress = [&](const std::string& what) {
    if (!global.quiet) std::fprintf(stderr, "hhd: %7.2f s  %s\n", elapsed(), what.c_str());
  };
  gh::hhd::Options options = args.options;
  options.virtual_nodes.enabled = !args.no_virtual;
  options.mesh.kind = args.mesh == "regular" ? gh::mesh::Kind::regular : gh::mesh::Kind::delaunay;
  options.padding_mesh = args.padding_mesh == "delaunay" ? gh::hhd::PaddingMesh::delaunay : gh::hhd::PaddingMesh::structured;
  options.boundary.vector = args.vector_boundary == "hull" ? gh::hhd::VectorBoundary::hull : gh::hhd::VectorBoundary::box;
  options.solver.kind = args.solver == "direct" ? gh::hhd::SolverKind::direct
                        : args.solver == "amg"  ? gh::hhd::SolverKind::amg
                                                : gh::hhd::SolverKind::automatic;
  options.field.kind = args.subtract_affine ? gh::hhd::FieldKind::affine : gh::hhd::parse_field(args.field);
  const auto cells = args.all_cells || args.cells == "all" ? gh::hhd::CellSelection::all
                     : args.cells == "specimen"            ? gh::hhd::CellSelection::specimen
                                                           : gh::hhd::CellSelection::true_cells;
  if (options.null_count > 0 && (options.solver.curl_curl_refinement || args.vector_boundary == "hull"))
    throw gh::InputError("--null cannot be combined with --curl-curl or --vector-boundary hull");
  // Radii are read when present: the regular mesh needs them, and --field local takes 5·d50 from them.
  const bool want_radii = options.mesh.kind == gh::mesh::Kind::regular;
  gh::hhd::IncrementChoice increment;
  if (!args.increment.empty()) {
    const auto colon = args.increment.find(':');
    auto whole = [&](const std::string& w) {
      if (w.empty() || w.size() > 9 || w.find_first_not_of("0123456789") != std::string::npos)
        throw gh::InputError("--increment must be K or K:J with whole step counts K > J > 0, not '" + args.increment + "'");
      return std::stol(w);
    };
    increment.steps = whole(args.increment.substr(0, colon));
    if (colon != std::string::npos) increment.until = whole(args.increment.substr(colon + 1));
    if (increment.steps < 1 || (colon != std::string::npos && !(increment.until >= 1 && increment.until < increment.steps)))
      throw gh::InputError("--increment must be K or K:J with whole step counts K > J > 0, not '" + args.increment + "'");
  }
  std::int64_t increment_steps = 0;
  gh::hhd::Input input = gh::hhd::read_input(args.input, args.dim, want_radii, increment, &increment_steps);
  if (options.field.kind == gh::hhd::FieldKind::local && options.field.local_sigma == 0 && input.radii.size() == 0)
    throw gh::InputError("--field local: " + args.input + " has no radius column r; give --local-sigma [m]");
  progress("read " + std::to_string(input.points.cols()) + " nodes from " + args.input);
  const auto estimate = gh::hhd::preflight(input, options, global.limits());
  gh::OutputDir out_dir = gh::OutputDir::claim(args.out, gh::OutputDir::Existing::reuse);
  char line[128];
  std::snprintf(line, sizeof line, "expect about %.3g nodes, memory estimate %s", estimate.nodes,
                gh::format_bytes(estimate.memory_bytes).c_str());
  progress(line);
  const gh::hhd::Result result = gh::hhd::decompose(input, options);
  out_dir.keep();
  progress("decomposed: " + std::to_string(result.mesh.node_count()) + " nodes, " +
           std::to_string(result.mesh.cell_count()) + " cells");
  const double compute_seconds = elapsed();

  const std::filesystem::path out(args.out);
  // The ParaView pair is written on a thread of its own while the CSV files are formatted: its HDF5
  // write is mostly copying into the page cache and syncing, the CSV formatting keeps the OpenMP
  // threads busy (each file still goes to a temporary and is renamed when complete).
  std::exception_ptr paraview_error;
  std::jthread paraview;
  if (!args.no_paraview)
    paraview = std::jthread([&] {
      try {
        gh::hhd::write_paraview(out / "mesh.xdmf", result, cells);
      } catch (...) {
        paraview_error = std::current_exception();
      }
    });
  gh::hhd::write_nodes_csv(out / "nodes.csv", result);
  progress("wrote nodes.csv");
  // The cells are in mesh.h5 (what `vortices` reads); cells.csv, 20 times larger, on request or
  // when there is no mesh.h5.
  if (args.cells_csv || args.no_paraview) {
    gh::hhd::write_cells_csv(out / "cells.csv", result, cells);
    progress("wrote cells.csv");
  } else {
    std::error_code ec;
    std::filesystem::remove(out / "cells.csv", ec);  // an earlier run's would be read instead of mesh.h5
  }
  if (options.null_count > 0) {
    gh::hhd::write_null_csv(out / "null.csv", result, cells);
    progress("wrote null.csv (" + std::to_string(options.null_count) + " surrogates)");
  }
  if (paraview.joinable()) {
    paraview.join();
    if (paraview_error) std::rethrow_exception(paraview_error);
    progress("wrote mesh.xdmf + mesh.h5");
  }
  gh::Json summary = gh::hhd::summary_json(result);
  summary["input"] = args.input;
  summary["increment"] = args.increment.empty() ? std::string("dx (strain window)") : "dx_" + args.increment;
  // DEM steps of the decomposed increment (0: not given by the input): divide v_z by it for the
  // paper's unit, mm² per iteration.
  summary["increment_steps"] = increment_steps;
  summary["options"] = {{"virtual_nodes", options.virtual_nodes.enabled},
                        {"virtual_distance_m", options.virtual_nodes.distance},
                        {"virtual_spacing_m", options.virtual_nodes.spacing},
                        {"virtual_radius_m", options.virtual_nodes.radius},
                        {"virtual_jitter", options.virtual_nodes.jitter},
                        {"padding_mesh", args.padding_mesh},
                        {"mesh", args.mesh},
                        {"hull_sliver_quality", options.mesh.hull_sliver_quality},
                        {"field", std::string(gh::hhd::field_name(options.field.kind))},
                        {"local_sigma_m", result.local_sigma},
                        {"null", options.null_count},
                        {"null_seed", options.null_seed},
                        {"null_tolerance", options.solver.null_tolerance},
                        {"cells", args.all_cells ? std::string("all") : args.cells},
                        {"solver", args.solver},
                        {"tolerance", options.solver.tolerance},
                        {"curl_curl_refinement", options.solver.curl_curl_refinement || args.vector_boundary == "hull"},
                        {"vector_boundary", args.vector_boundary},
                        {"boundary_conditions", args.dim == 2                  ? "u=0, psi=0"
                                                : args.vector_boundary == "hull" ? "u=0; n x v = 0 with vertex normals of the hull"
                                                                                 : "u=0; v per component on box faces (n x v = 0)"}};
  summary["seconds"]["compute_total"] = compute_seconds;
  summary["seconds"]["command_total"] = elapsed();  // all but writing summary.json itself
  gh::write_json(out / "summary.json", summary);
  const auto& d = result.hhd.diagnostics;
  progress("wrote " + args.out + "; energy gap " + std::to_string(d.energy_gap_all) + ", cos(grad u, curl v) " +
           std::to_string(d.cos_all.gradu_curlv));
}

void add_hhd(CLI::App& app, gh::cli::Global& global) {
  auto args = std::make_shared<HhdArgs>();
  CLI::App* cmd = app.add_subcommand("hhd", "Helmholtz-Hodge decomposition of a displacement field on the Delaunay mesh");
  cmd->add_option("--input", args->input, "CSV with x,y,z,dx,dy,dz (2D: x,y,dx,dy), or a DEM snapshot")->required();
  cmd->add_option("--out", args->out, "output directory (nodes.csv, summary.json, mesh.xdmf + mesh.h5 with the cells; cells.csv with --cells-csv)")->required();
  cmd->add_option("--dim", args->dim, "2 or 3")->check(CLI::IsMember({2, 3}))->capture_default_str();
  auto* nv = cmd->add_flag("--no-virtual", args->no_virtual, "no virtual nodes around the specimen");
  auto& vo = args->options.virtual_nodes;
  auto* vd = cmd->add_option("--virtual-distance", vo.distance, "padding distance D [m]")->check(CLI::PositiveNumber)->capture_default_str();
  auto* vs = cmd->add_option("--virtual-spacing", vo.spacing, "padding grid spacing s [m]")->check(CLI::PositiveNumber)->capture_default_str();
  auto* vr = cmd->add_option("--virtual-radius", vo.radius, "Gaussian averaging radius R [m]")->check(CLI::PositiveNumber)->capture_default_str();
  auto* pm = cmd->add_option("--padding-mesh", args->padding_mesh,
                             "3D padding: structured (Kuhn tets of the exact grid, Delaunay only around the grains) or "
                             "delaunay (one Delaunay of all nodes, jittered grid)")
                 ->check(CLI::IsMember({"structured", "delaunay"}))->capture_default_str();
  auto* vj = cmd->add_option("--virtual-jitter", vo.jitter,
                             "random offset of virtual nodes, in grid spacings (0: exact grid; --padding-mesh delaunay only)")
                 ->check(CLI::Range(0.0, 0.45))->capture_default_str();
  nv->excludes(vd)->excludes(vs)->excludes(vr)->excludes(vj)->excludes(pm);
  cmd->add_option("--mesh", args->mesh, "delaunay (the paper's) or regular (weighted by r^2)")
      ->check(CLI::IsMember({"delaunay", "regular"}))->capture_default_str();
  cmd->add_option("--hull-sliver-quality", args->options.mesh.hull_sliver_quality,
                  "peel boundary cells with volume-length quality below this (0: keep the full hull)")
      ->check(CLI::Range(0.0, 1.0))->capture_default_str();
  cmd->add_option("--increment", args->increment,
                  "K: decompose the K-step increment dx_K,dy_K,dz_K of a snapshot (output.increment_steps) instead of "
                  "dx,dy,dz; K:J: dx_K - dx_J, the K-J steps that end J steps before the snapshot (default: dx,dy,dz, the strain window)");
  cmd->add_option("--field", args->field,
                  "what is decomposed: raw (the increments, the paper's), affine (minus the best-fit affine field) or "
                  "local (minus a Gaussian mean over the grains); padded after the subtraction")
      ->check(CLI::IsMember({"raw", "affine", "local"}))->capture_default_str();
  cmd->add_option("--local-sigma", args->options.field.local_sigma,
                  "--field local: sigma of the Gaussian mean [m] (default 5*d50 of the radii)")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--subtract-affine", args->subtract_affine, "the same as --field affine");
  cmd->add_option("--null", args->options.null_count,
                  "decompose this many surrogates (the field's fluctuations permuted among the grains) with the same "
                  "mesh and solvers; their potentials go to null.csv, for the calibrated threshold of `vortices`")
      ->check(CLI::Range(0, 1000))->capture_default_str();
  cmd->add_option("--null-seed", args->options.null_seed, "seed of the first surrogate (surrogate k: seed + k)")->capture_default_str();
  cmd->add_option("--null-tolerance", args->options.solver.null_tolerance,
                  "AMG-PCG relative residual of the surrogates' solves (they only set a threshold)")
      ->check(CLI::PositiveNumber)->capture_default_str();
  cmd->add_option("--solver", args->solver, "auto, direct (CHOLMOD) or amg (hypre BoomerAMG-PCG)")
      ->check(CLI::IsMember({"auto", "direct", "amg"}))->capture_default_str();
  cmd->add_option("--tolerance", args->options.solver.tolerance, "AMG-PCG relative residual")
      ->check(CLI::PositiveNumber)->capture_default_str();
  cmd->add_option("--vector-boundary", args->vector_boundary,
                  "3D n x v = 0: box (per component on axis-aligned faces) or hull (vertex normals, any shape)")
      ->check(CLI::IsMember({"box", "hull"}))->capture_default_str();
  cmd->add_flag("--curl-curl", args->options.solver.curl_curl_refinement,
                "3D: refine v by PCG on the exact curl-curl system: curl v orthogonal to h to solver tolerance "
                "(else only to O(h^2)); several times slower on specimen meshes, always on with --vector-boundary hull");
  cmd->add_option("--cells", args->cells,
                  "cells written: true (no virtual node), specimen (at least one true node: what `vortices` samples) or all")
      ->check(CLI::IsMember({"true", "specimen", "all"}))->capture_default_str();
  cmd->add_flag("--all-cells", args->all_cells, "the same as --cells all");
  cmd->add_flag("--no-paraview", args->no_paraview, "do not write the ParaView files mesh.xdmf + mesh.h5 (cells.csv is written instead)");
  cmd->add_flag("--cells-csv", args->cells_csv,
                "also write the cells as cells.csv (the same cells and arrays as mesh.h5, as text; about 20 times larger)");
  cmd->callback([args, &global] { run_hhd(*args, global); });
}

const gh::cli::Register reg(40, add_hhd);

}  // namespace
