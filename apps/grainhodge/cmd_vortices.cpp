// grainhodge vortices: vortex-structures (extrema of the HHD's potential on cross-sections, and 3D
// vortex lines) from an HHD output directory. See docs/vortices.md.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "command.hpp"
#include "core/output_dir.hpp"
#include "core/error.hpp"
#include "core/atomic_file.hpp"
#include "io/vortex_tables.hpp"
#include "vortices/coherence.hpp"
#include "vortices/pipeline.hpp"

namespace {

struct VorticesArgs {
  std::string hhd_dir;
  std::string out_dir;
  std::vector<std::string> sections;  // "front,mid,rear" or one count N
  std::vector<double> depths;
  double spacing = 0;
  double persistence = gh::vortices::kDefaultPersistenceFraction;
  std::string threshold = "auto";
  double null_false = gh::vortices::kDefaultFalseVortices;
  double size_radius = 0;
  std::string compare;       // another window's vortex folder (its extrema.csv)
  double match_radius = 0;   // 0: two grid spacings (≈ d50)
  int shuffles = 1000;
  double face_inset = -1;
  int line_sections = 0;
  double link_distance = 0;
};

// --sections accepts the paper's names (all three, in any order) or a single positive count.
void apply_sections(const std::vector<std::string>& words, gh::vortices::VortexOptions& options) {
  if (words.empty()) return;
  if (words.size() == 1 && !words[0].empty() && words[0].size() < 7 &&
      words[0].find_first_not_of("0123456789") == std::string::npos) {
    options.section_count = std::stoi(words[0]);
    if (options.section_count < 1) throw gh::InputError("--sections N needs N ≥ 1");
    return;
  }
  std::vector<std::string> sorted = words;
  std::sort(sorted.begin(), sorted.end());
  if (sorted != std::vector<std::string>{"front", "mid", "rear"})
    throw gh::InputError("--sections must be 'front,mid,rear' or a number of sections, not '" + words[0] + (words.size() > 1 ? ",…'" : "'"));
}

// Sections that lie mostly outside the mesh lose vortices on the ragged hull of the grain centres.
// The usual cause: `grainhodge hhd` writes only the cells without virtual nodes unless --all-cells.
void warn_about_coverage(const gh::vortices::PotentialField& field, const gh::vortices::VortexAnalysis& analysis) {
  bool any_virtual_cell = false;
  for (Eigen::Index t = 0; t < field.cells.cols() && !any_virtual_cell; ++t)
    for (Eigen::Index k = 0; k < field.cells.rows(); ++k) any_virtual_cell |= field.is_virtual(field.cells(k, t));
  const bool true_cells_only = field.is_virtual.any() && !any_virtual_cell;
  for (const auto& m : analysis.maps) {
    const double covered = static_cast<double>(m.valid_count()) / static_cast<double>(m.grid.nx * m.grid.ny);
    if (covered >= 0.75) continue;
    std::fprintf(stderr, "vortices: warning: section z = %.6g m: only %.0f %% of its grid lies in the mesh%s\n", m.z,
                 100 * covered,
                 true_cells_only ? " (cells.csv has no cell touching a virtual node: run `grainhodge hhd --all-cells`)"
                                 : " (raise --face-inset to move the front/rear sections inwards)");
  }
}

void run_vortices(const VorticesArgs& args, const gh::cli::Global& global) {
  gh::vortices::VortexOptions options;
  apply_sections(args.sections, options);
  options.depths = args.depths;
  options.spacing = args.spacing;
  options.persistence = args.persistence;
  options.threshold = args.threshold == "null"    ? gh::vortices::ThresholdMode::null
                      : args.threshold == "range" ? gh::vortices::ThresholdMode::range
                                                  : gh::vortices::ThresholdMode::automatic;
  options.null_false = args.null_false;
  options.size_radius = args.size_radius;
  options.face_inset = args.face_inset;
  options.line_sections = args.line_sections;
  options.link_distance = args.link_distance;
  const gh::vortices::PotentialField field = gh::io::read_hhd_potential(args.hhd_dir);
  gh::OutputDir out_dir = gh::OutputDir::claim(args.out_dir, gh::OutputDir::Existing::reuse);
  const gh::vortices::VortexAnalysis analysis = gh::vortices::analyse_vortices(field, options);
  gh::Json extra = {{"hhd_dir", args.hhd_dir}};
  if (!args.compare.empty()) {
    const std::filesystem::path other = std::filesystem::path(args.compare) / "extrema.csv";
    const auto records = gh::io::parse_extrema_csv(gh::read_file(other), other.string());
    const double radius = args.match_radius > 0 ? args.match_radius : 2 * analysis.spacing;
    const auto c = gh::vortices::coherence(analysis.maps, analysis.sections, records, radius, args.shuffles, 1);
    extra["coherence"] = {{"other", args.compare}, {"radius_m", radius}, {"vortices", c.vortices}, {"matched", c.matched},
                          {"null_mean", c.null_mean}, {"p_value", c.p_value}, {"shuffles", c.shuffles}};
    if (!global.quiet)
      std::printf("vortices: %d of %d found again in %s (position-shuffled null: %.2f; p = %.3g)\n", c.matched, c.vortices,
                  args.compare.c_str(), c.null_mean, c.p_value);
  }
  out_dir.keep();
  gh::vortices::write_vortex_outputs(args.out_dir, analysis, extra);
  warn_about_coverage(field, analysis);
  if (!global.quiet) {
    for (std::size_t k = 0; k < analysis.sections.size(); ++k) {
      const auto& s = analysis.sections[k];
      int right = 0, left = 0;
      for (const auto& e : s.extrema) (e.kind == gh::vortices::Handedness::right ? right : left) += 1;
      std::printf("vortices: section z = %.4g mm: %d right-handed, %d left-handed", 1e3 * s.z, right, left);
      if (analysis.calibrated)
        std::printf(" (threshold %.3g from %d surrogates; expected false: %.2f)", analysis.thresholds[k],
                    analysis.null[k].surrogates, analysis.null[k].expected_false);
      if (k < analysis.core_checks.size()) {
        int confirmed = 0;
        for (const auto& c : analysis.core_checks[k]) confirmed += c.confirmed;
        std::printf("; %d rotation-dominated cores (Okubo-Weiss; %.0f %% of the section is)", confirmed,
                    100 * analysis.rotation_dominated[k]);
      }
      std::printf("\n");
    }
    if (analysis.dim == 3)
      std::printf("vortices: %zu vortex lines from %zu sections\n", analysis.lines.size(), analysis.line_depths.size());
    std::printf("vortices: wrote %s\n", args.out_dir.c_str());
  }
}

void add_vortices(CLI::App& app, gh::cli::Global& global) {
  auto args = std::make_shared<VorticesArgs>();
  CLI::App* cmd = app.add_subcommand("vortices", "vortex-structures: extrema of the HHD potential on sections, 3D vortex lines");
  cmd->add_option("--hhd", args->hhd_dir, "HHD output directory (nodes.csv, cells.csv)")->required();
  cmd->add_option("--out", args->out_dir, "output directory")->required();
  auto* sections = cmd->add_option("--sections", args->sections,
                                   "front,mid,rear (default) or N evenly spaced sections through the depth")
                       ->delimiter(',');
  cmd->add_option("--depths", args->depths, "explicit section depths z1,z2,... in m (default: the --sections)")
      ->delimiter(',')
      ->excludes(sections);
  cmd->add_option("--spacing", args->spacing, "grid spacing in m (default: median nearest-neighbour distance / 2 ≈ d50/2)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--persistence", args->persistence,
                  "persistence threshold as a fraction of each section's value range")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  cmd->add_option("--threshold", args->threshold,
                  "persistence threshold: null (set by the surrogates of `hhd --null N`), range (--persistence "
                  "times the section's range) or auto (null when null.csv exists, else range)")
      ->check(CLI::IsMember({"auto", "null", "range"}))->capture_default_str();
  cmd->add_option("--null-false", args->null_false,
                  "null threshold: expected number of false vortices per section that it lets through (from the surrogates)")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  cmd->add_option("--size-radius", args->size_radius,
                  "largest radius of the swirl profile that measures vortex size, m (default 16 spacings)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--compare", args->compare,
                  "vortex folder of another increment window of the same snapshot (e.g. the step before): how many "
                  "vortices are found again, against a position-shuffled null (summary.json coherence; default: no comparison)");
  cmd->add_option("--match-radius", args->match_radius, "--compare: largest distance of a match in m (default 2 spacings)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--shuffles", args->shuffles, "--compare: position shuffles of the null")->check(CLI::Range(0, 1000000))
      ->capture_default_str();
  cmd->add_option("--face-inset", args->face_inset,
                  "distance of the front/rear sections from the outermost grain centres in m (default: one spacing)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--line-sections", args->line_sections,
                  "sections through the depth for 3D vortex lines (default: one per 2 spacings)")
      ->check(CLI::Range(2, 1000000));
  cmd->add_option("--link-distance", args->link_distance,
                  "largest in-plane distance in m between linked extrema (default: line-section spacing + 4 grid spacings)")
      ->check(CLI::PositiveNumber);
  cmd->callback([args, &global] { run_vortices(*args, global); });
}

gh::cli::Register reg(50, add_vortices);

}  // namespace
