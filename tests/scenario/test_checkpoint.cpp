// Checkpoints of a compression test (issue 8): a run of 2N steps and a run stopped after N steps
// and resumed give the same time series and snapshots to the last bit; so does a run killed with
// SIGKILL at an arbitrary point after a checkpoint, or stopped by SIGTERM, and resumed with
// `grainhodge run --resume DIR`. The numerical watchdog stops a run that is no longer quasi-static.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "scenario/compression_test.hpp"

extern char** environ;

namespace fs = std::filesystem;
using namespace gh::scenario;

namespace {

const fs::path kPacking = fs::path(GH_SOURCE_DIR) / "tests" / "data" / "packing_10k.csv";

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("gh_ckpt_" + std::to_string(::getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// A small membrane test (the default boundary, the one with the most controller state), with a
// snapshot whose increment window starts before and ends after the middle of the run.
std::string scenario_text(long checkpoint_steps, double final_strain = 0.008, const std::string& extra = "") {
  return "[specimen]\npacking = \"" + kPacking.string() +
         "\"\nsub_box = [0.0, 0.0, 0.0, 0.0135, 0.027, 0.009]\n"
         "[test]\nstrain_rate = 20.0\nfinal_strain = " + std::to_string(final_strain) + "\n"
         "[consolidation]\nfrictionless = false\nstress_tolerance = 0.05\nunbalanced = 0.05\n"
         "[output]\ninterval_strain = 0.0005\nsnapshot_strains = [0.0, 0.006, 0.008]\nsnapshot_interval = 0.0\n"
         "increment_window = 0.004\nincrement_steps = [1, 50, 400]\ncheckpoint_steps = " +
         std::to_string(checkpoint_steps) + "\n" + extra;
}

Scenario scenario(const fs::path& dir, long checkpoint_steps, const std::string& extra = "") {
  std::ofstream(dir / "s.toml") << scenario_text(checkpoint_steps, 0.008, extra);
  return load_scenario(dir / "s.toml");
}

std::string file(const fs::path& p) { return fs::exists(p) ? gh::read_file(p) : std::string("<missing " + p.string() + ">"); }

void expect_same_outputs(const fs::path& a, const fs::path& b) {
  EXPECT_EQ(file(a / "timeseries.csv"), file(b / "timeseries.csv"));
  for (const char* snap : {"eps_0.0060.csv", "eps_0.0080.csv"})
    EXPECT_EQ(file(a / "snapshots" / snap), file(b / "snapshots" / snap)) << snap;
}

pid_t spawn_cli(const std::vector<std::string>& args) {
  std::vector<std::string> full = {GH_CLI_PATH, "--quiet", "--threads", "1"};
  full.insert(full.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& s : full) argv.push_back(s.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  EXPECT_EQ(posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&actions);
  return pid;
}

int wait_exit(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// Waits until the run `pid` has written a checkpoint after the one at ε1 = 0 (the file changes):
// the signal then lands somewhere between that checkpoint and the next. Fails (and kills the run)
// instead of waiting on if the run ends first or nothing changes within two minutes.
::testing::AssertionResult wait_for_second_checkpoint(pid_t pid, const fs::path& ckpt) {
  using namespace std::chrono_literals;
  const auto deadline = std::chrono::steady_clock::now() + 120s;
  std::optional<fs::file_time_type> first;
  while (std::chrono::steady_clock::now() < deadline) {
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid)
      return ::testing::AssertionFailure() << "the run ended (status " << status << ") before its second checkpoint";
    std::error_code ec;
    const auto t = fs::last_write_time(ckpt, ec);
    if (!ec && !first) first = t;
    if (!ec && first && t != *first) return ::testing::AssertionSuccess();
    std::this_thread::sleep_for(5ms);
  }
  kill(pid, SIGKILL);
  wait_exit(pid);
  return ::testing::AssertionFailure() << ckpt << (first ? " did not change" : " did not appear") << " within 120 s";
}

}  // namespace

// Also with the membrane's guided loose grains, whose loads depend on the last step's contact
// forces and velocities (both in the checkpoint).
class CheckpointMembrane : public ::testing::TestWithParam<const char*> {};
INSTANTIATE_TEST_SUITE_P(LooseGrains, CheckpointMembrane, ::testing::Values("pushed", "guided", "guided_pores_spanned"));

TEST_P(CheckpointMembrane, RunStoppedAfterNStepsAndResumedEqualsRunOf2NSteps) {
  const std::string variant = GetParam();
  const fs::path dir = scratch("lib_" + variant);
  const long n = 150;
  const bool spanned = variant == "guided_pores_spanned";
  const Scenario s = scenario(dir, n, std::string("[membrane]\nloose_grains = \"") + (spanned ? "guided" : variant) + "\"\n" +
                                          (spanned ? "pores = \"spanned\"\n" : ""));
  RunOptions whole{.quiet = true, .threads = 1, .max_steps = 2 * n};
  run_compression(s, dir / "whole", whole);
  RunOptions first{.quiet = true, .threads = 1, .max_steps = n};
  run_compression(s, dir / "split", first);
  RunOptions second{.quiet = true, .threads = 1, .max_steps = 2 * n, .resume = true};
  const RunSummary r = run_compression(s, dir / "split", second);
  EXPECT_EQ(r.shear_steps, 2 * n);
  EXPECT_EQ(file(dir / "whole" / "timeseries.csv"), file(dir / "split" / "timeseries.csv"));
  // 2N steps reach ε1 ≈ 0.0057 only: compare the latest checkpoint's engine instead of a late
  // snapshot — resuming both and running to the end must then agree as well.
  RunOptions finish{.quiet = true, .threads = 1, .resume = true};
  run_compression(s, dir / "whole", finish);
  run_compression(s, dir / "split", finish);
  expect_same_outputs(dir / "whole", dir / "split");
  fs::remove_all(dir);
}

// Consolidation is checkpointed too: stopped during its frictionless stage and resumed, a run gives
// the same consolidation (step count, material switch) and the same time series to the last bit.
TEST(Checkpoint, RunStoppedDuringConsolidationResumesToTheSameResult) {
  const fs::path dir = scratch("consolidation");
  Scenario s = scenario(dir, 0);
  s.consolidation.frictionless = true;
  const RunOptions whole{.quiet = true, .threads = 1, .max_steps = 100};
  const RunSummary ref = run_compression(s, dir / "whole", whole);
  // Stop in the frictionless stage, and once more 20 steps before the end, inside the second stage
  // (a stage is checked for convergence every 50 steps, so the second one lasts at least 50).
  const std::int64_t first = 70, second = ref.consolidation_steps - 20;
  ASSERT_GT(second, first + 50);
  for (std::int64_t at : {first, second}) {
    RunOptions part{.quiet = true, .threads = 1, .max_consolidation_steps = at, .resume = at != first};
    try {
      run_compression(s, dir / "split", part);
      ADD_FAILURE() << "did not stop during consolidation";
    } catch (const gh::RuntimeFailure& e) {
      EXPECT_NE(std::string(e.what()).find("during consolidation"), std::string::npos) << e.what();
    }
    ASSERT_TRUE(fs::exists(dir / "split" / "checkpoint.bin"));
    EXPECT_FALSE(fs::exists(dir / "split" / "timeseries.csv"));
  }
  const RunSummary resumed = run_compression(s, dir / "split", {.quiet = true, .threads = 1, .max_steps = 100, .resume = true});
  EXPECT_EQ(resumed.consolidation_steps, ref.consolidation_steps);
  EXPECT_EQ(file(dir / "whole" / "timeseries.csv"), file(dir / "split" / "timeseries.csv"));
  EXPECT_EQ(file(dir / "whole" / "snapshots" / "eps_0.0000.csv"), file(dir / "split" / "snapshots" / "eps_0.0000.csv"));
  fs::remove_all(dir);
}

TEST(Checkpoint, KilledOrTerminatedRunResumesToTheSameResult) {
  const fs::path dir = scratch("cli");
  // To ε1 = 3 % (≈ 1 600 steps, checkpoints every 40): long enough that the signal arrives mid-run.
  std::ofstream(dir / "s.toml") << scenario_text(40, 0.03);
  ASSERT_EQ(wait_exit(spawn_cli({"run", (dir / "s.toml").string(), "--out", (dir / "ref").string()})), 0);

  // SIGKILL: nothing is flushed; the last checkpoint on disk is complete.
  pid_t pid = spawn_cli({"run", (dir / "s.toml").string(), "--out", (dir / "killed").string()});
  ASSERT_TRUE(wait_for_second_checkpoint(pid, dir / "killed" / "checkpoint.bin"));
  kill(pid, SIGKILL);
  EXPECT_EQ(wait_exit(pid), 128 + SIGKILL);
  EXPECT_FALSE(fs::exists(dir / "killed" / "summary.json"));
  ASSERT_EQ(wait_exit(spawn_cli({"run", "--resume", (dir / "killed").string()})), 0);
  expect_same_outputs(dir / "ref", dir / "killed");

  // SIGTERM: the run writes a checkpoint, flushes and exits with the code of a stopped run (4).
  pid = spawn_cli({"run", (dir / "s.toml").string(), "--out", (dir / "term").string()});
  ASSERT_TRUE(wait_for_second_checkpoint(pid, dir / "term" / "checkpoint.bin"));
  kill(pid, SIGTERM);
  EXPECT_EQ(wait_exit(pid), 4);
  ASSERT_EQ(wait_exit(spawn_cli({"run", "--resume", (dir / "term").string()})), 0);
  expect_same_outputs(dir / "ref", dir / "term");
  fs::remove_all(dir);
}

// The message of the InputError that resuming `dir` with scenario `s` throws ("" if none).
std::string resume_refusal(const Scenario& s, const fs::path& dir) {
  try {
    run_compression(s, dir, {.quiet = true, .threads = 1, .resume = true});
  } catch (const gh::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Checkpoint, ResumeWithoutACheckpointOrOfAnotherScenarioIsRefused) {
  const fs::path dir = scratch("refuse");
  const Scenario s = scenario(dir, 0);
  fs::create_directories(dir / "empty");
  EXPECT_NE(resume_refusal(s, dir / "empty"), "");
  run_compression(s, dir / "a", {.quiet = true, .threads = 1, .max_steps = 10});
  Scenario other = s;
  other.loading.strain_rate = 10.0;
  std::string why = resume_refusal(other, dir / "a");
  EXPECT_NE(why.find("another scenario"), std::string::npos) << why;
  // An edited setting (here η) is refused, naming the key, instead of being ignored.
  Scenario edited = s;
  edited.material.rolling_limit = 0.5;
  why = resume_refusal(edited, dir / "a");
  EXPECT_NE(why.find("material.rolling_limit = 0.4; the scenario now gives 0.5"), std::string::npos) << why;
  // A corrupt checkpoint is named as such.
  std::string bytes = gh::read_file(dir / "a" / "checkpoint.bin");
  bytes[bytes.size() / 2] ^= 0x40;
  std::ofstream(dir / "a" / "checkpoint.bin", std::ios::binary) << bytes;
  why = resume_refusal(s, dir / "a");
  EXPECT_NE(why.find("checksum"), std::string::npos) << why;
  fs::remove_all(dir);
}

namespace {
// Runs `s` into dir/run, expecting the watchdog to stop it with a message holding every one of `parts`.
void expect_watchdog_stop(const Scenario& s, const fs::path& dir, const std::vector<std::string>& parts) {
  try {
    run_compression(s, dir / "run", {.quiet = true, .threads = 1});
    ADD_FAILURE() << "the watchdog did not fire";
  } catch (const gh::RuntimeFailure& e) {
    const std::string m = e.what();
    for (const auto& part : parts) EXPECT_NE(m.find(part), std::string::npos) << m;
  }
}
}  // namespace

TEST(Watchdog, OverlapBeyondTheLimitStopsTheRunNamingTheSpheres) {
  const fs::path dir = scratch("watchdog");
  Scenario s = scenario(dir, 0);
  // The consolidated specimen's largest overlaps are ~1-2 % of a radius (docs/specimen.md):
  // a limit of 0.1 % must fire at once, naming the pair and the step.
  s.watchdog.max_overlap = 0.001;
  expect_watchdog_stop(s, dir, {"watchdog: spheres ", "overlap by", "at shear step 0"});
  // Nothing unhealthy is ever checkpointed: the check runs before every checkpoint.
  EXPECT_FALSE(fs::exists(dir / "run" / "checkpoint.bin"));
  fs::remove_all(dir);
}

TEST(Watchdog, KineticEnergyBeyondTheLimitStopsTheShearNamingTheCause) {
  const fs::path dir = scratch("watchdog_kinetic");
  Scenario s = scenario(dir, 0);
  // Any moving grain has kinetic energy above 1e-12 × the elastic energy: fires at the first row
  // while shearing (consolidation, where grains settle, is exempt).
  s.watchdog.max_kinetic_ratio = 1e-12;
  expect_watchdog_stop(s, dir, {"watchdog: kinetic energy", "at shear step", "no longer quasi-static"});
  fs::remove_all(dir);
}
