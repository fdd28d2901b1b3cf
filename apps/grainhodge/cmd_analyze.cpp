// `grainhodge analyze RUN_DIR`: microstructure maps, shear zone and precursor table of a whole run.
#include <cstdio>
#include <memory>
#include <optional>
#include <numbers>

#include "analysis/run_analysis.hpp"
#include "command.hpp"
#include "core/error.hpp"
#include "core/output_dir.hpp"

namespace {

struct AnalyzeArgs {
  std::string run_dir;
  std::string out_dir;  // empty: RUN_DIR/analysis
  std::string vortices_dir;  // empty: RUN_DIR/vortices
  double cell_size = 0, cell_step = 0, slice_thickness = 0, d50 = 0;  // 0: default
  std::optional<double> slice_centre;                                 // absent: mid-depth
  std::string vortex_kinds = "both";
  double max_angle_deg = gh::analysis::MatchCriteria{}.max_angle_difference * 180.0 / std::numbers::pi;
  double min_contrast = gh::analysis::MatchCriteria{}.min_contrast;
  bool no_clip = false;
  bool strain_mesh = false;
};

void add_analyze(CLI::App& app, gh::cli::Global& global) {
  auto args = std::make_shared<AnalyzeArgs>();
  CLI::App* cmd = app.add_subcommand(
      "analyze", "rotation, void-ratio and coordination maps, shear zone and precursor table of a run (docs/analysis.md)");
  cmd->add_option("RUN_DIR", args->run_dir, "run directory (snapshots/eps_*.csv, or u_*.csv of a passive wall run; optional vortices/)")->required();
  cmd->add_option("--out", args->out_dir, "output folder (default RUN_DIR/analysis)");
  cmd->add_option("--cell-size", args->cell_size, "edge of the averaging cell in m (default 5*d50)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--cell-step", args->cell_step, "step between cells in x and y in m (default d50)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--slice-thickness", args->slice_thickness, "thickness of the mid-depth slice in m (default 5*d50)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--slice-centre", args->slice_centre, "depth z of the slice's mid-plane in m (default: mid-depth)");
  cmd->add_flag("--no-clip", args->no_clip,
               "give values to every averaging cell of the box, also those outside the grains' envelope");
  cmd->add_option("--d50", args->d50, "mean grain diameter in m (default: mass median of the first snapshot)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--vortices", args->vortices_dir,
                  "folder of the vortex outputs, one <label>/extrema.csv per snapshot (default RUN_DIR/vortices)");
  cmd->add_option("--vortex-kind", args->vortex_kinds, "vortex centres used by the precursor: both, right or left")
      ->check(CLI::IsMember({"both", "right", "left"}))->capture_default_str();
  cmd->add_option("--max-angle", args->max_angle_deg,
                  "largest angle in degrees between a detected band and the final one that still matches")
      ->check(CLI::Range(0.0, 90.0))->capture_default_str();
  cmd->add_option("--min-contrast", args->min_contrast,
                  "smallest (peak - background)/noise of a detected band that counts as identified")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  cmd->add_flag("--strain-mesh", args->strain_mesh,
                "also write each snapshot's Delaunay-cell strain for ParaView (strain/<label>.xdmf, about 0.7 kB per sphere)");
  cmd->callback([args, &global] {
    gh::analysis::AnalysisOptions o;
    if (args->d50 > 0) o.d50 = args->d50;
    if (args->cell_size > 0) o.cell_size = args->cell_size;
    if (args->cell_step > 0) o.cell_step = args->cell_step;
    if (args->slice_thickness > 0) o.slice_thickness = args->slice_thickness;
    o.slice_centre = args->slice_centre;
    o.clip_to_material = !args->no_clip;
    o.strain_mesh = args->strain_mesh;
    o.vortices_dir = args->vortices_dir;
    o.right_vortices = args->vortex_kinds != "left";
    o.left_vortices = args->vortex_kinds != "right";
    o.match.max_angle_difference = args->max_angle_deg * std::numbers::pi / 180.0;
    o.match.min_contrast = args->min_contrast;
    if (!global.quiet) o.progress = [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
    const std::filesystem::path run_dir(args->run_dir);
    const std::filesystem::path out = args->out_dir.empty() ? run_dir / "analysis" : std::filesystem::path(args->out_dir);
    if (std::error_code ec; !std::filesystem::is_directory(run_dir, ec)) throw gh::InputError(args->run_dir + ": no such run folder (it should hold snapshots/eps_*.csv)");
    gh::OutputDir out_dir = gh::OutputDir::claim(out, gh::OutputDir::Existing::reuse);
    gh::analysis::analyze_run(run_dir, out, o);
    out_dir.keep();
    if (!global.quiet) std::fprintf(stderr, "analyze: wrote %s\n", out.c_str());
  });
}

gh::cli::Register reg(60, add_analyze);

}  // namespace
