// `grainhodge report RUN_DIR`: figures (PNG and PDF) of a run, drawn by scripts/report.py with
// matplotlib. The script is located as documented in analysis/report_script.hpp.
#include <cstdio>
#include <filesystem>
#include <memory>

#include "analysis/report_script.hpp"
#include "command.hpp"
#include "core/output_dir.hpp"
#include "core/error.hpp"

namespace {

struct ReportArgs {
  std::string run_dir;
  std::string analysis_dir;  // empty: RUN_DIR/analysis
  std::string vortices_dir;  // empty: RUN_DIR/vortices
  std::string out_dir;       // empty: RUN_DIR/figures
  std::string python = "/usr/bin/python3";
  bool paraview = false;
};

void add_report(CLI::App& app, gh::cli::Global& global) {
  auto args = std::make_shared<ReportArgs>();
  CLI::App* cmd = app.add_subcommand("report", "figures of a run (python3 + numpy + matplotlib; docs/analysis.md)");
  cmd->add_option("RUN_DIR", args->run_dir, "run directory")->required();
  cmd->add_option("--analysis", args->analysis_dir, "output of `grainhodge analyze` (default RUN_DIR/analysis)");
  cmd->add_option("--out", args->out_dir, "folder for the figures (default RUN_DIR/figures)");
  cmd->add_option("--vortices", args->vortices_dir, "folder of the vortex outputs (default RUN_DIR/vortices)");
  cmd->add_option("--python", args->python, "Python interpreter with numpy and matplotlib (default /usr/bin/python3)");
  cmd->add_flag("--paraview", args->paraview,
                "also render the particles by rotation and a v_z section with its vortices through ParaView (pvbatch; "
                "xvfb-run without a display)");
  cmd->callback([args, &global] {
    std::error_code ec;
    if (!std::filesystem::is_directory(args->run_dir, ec))
      throw gh::InputError(args->run_dir + ": no such run directory");
    const auto script = gh::analysis::find_report_script();
    if (!script) {
      // Appended piece by piece: GCC 12 gives a false -Wrestrict on chained operator+ here.
      std::string message = "report.py not found (set GH_REPORT_SCRIPT); looked at:";
      for (const auto& c : gh::analysis::report_script_candidates()) message.append(" ").append(c.string());
      throw gh::RuntimeFailure(message);
    }
    // The figures' folder is checked like every command's output (exit code 3), before Python starts.
    const std::filesystem::path out =
        args->out_dir.empty() ? std::filesystem::path(args->run_dir) / "figures" : std::filesystem::path(args->out_dir);
    gh::OutputDir out_dir = gh::OutputDir::claim(out, gh::OutputDir::Existing::reuse);
    std::vector<std::string> argv = {script->string(), args->run_dir};
    if (!args->analysis_dir.empty()) argv.insert(argv.end(), {"--analysis", args->analysis_dir});
    if (!args->out_dir.empty()) argv.insert(argv.end(), {"--out", args->out_dir});
    if (!args->vortices_dir.empty()) argv.insert(argv.end(), {"--vortices", args->vortices_dir});
    if (args->paraview) argv.push_back("--paraview");
    if (global.quiet) argv.push_back("--quiet");
    const int status = gh::analysis::run_program(args->python, argv);
    if (status == 127) throw gh::RuntimeFailure("cannot run " + args->python + " " + script->string());
    if (status == 2) throw gh::InputError("report.py rejected the input of " + args->run_dir + " (see its message)");
    if (status != 0) throw gh::RuntimeFailure("report.py exited with status " + std::to_string(status));
    out_dir.keep();
  });
}

gh::cli::Register reg(70, add_report);

}  // namespace
