// The slips a new user makes in the first hour, each refused at once with the likely mistake
// named (exit code 2: bad input; 3: the output folder cannot be used), before anything big is
// allocated and without leaving a folder behind; `--resume` of a finished run says so.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "core/atomic_file.hpp"

namespace fs = std::filesystem;

namespace {

struct Result {
  int code = -1;
  std::string output;  // stdout and stderr
  long max_rss_kib = 0;
};

// Runs the program with `args`, collecting its output, exit code and peak resident memory.
Result run(const std::vector<std::string>& args) {
  static int counter = 0;
  const fs::path log = fs::temp_directory_path() / ("gh_first_hour_" + std::to_string(::getpid()) + "_" + std::to_string(counter++) + ".log");
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1), ::dup2(fd, 2);
    std::vector<char*> argv = {const_cast<char*>(GH_CLI_PATH), const_cast<char*>("--threads"), const_cast<char*>("1")};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(GH_CLI_PATH, argv.data());
    ::_exit(127);
  }
  int status = 0;
  struct rusage usage {};
  ::wait4(pid, &status, 0, &usage);
  Result r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.output = gh::read_file(log);
  r.max_rss_kib = usage.ru_maxrss;
  fs::remove(log);
  return r;
}

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("gh_first_hour_" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

const std::string packing = (fs::path(GH_SOURCE_DIR) / "tests" / "data" / "packing_10k.csv").string();

// A small cut of the 10k packing (box 22.5 × 78.8 × 45.0 mm), to ε1 = 0.3 %.
std::string scenario(const std::string& sub_box = "[0.0, 0.0, 0.0, 0.0135, 0.027, 0.009]", const std::string& test_extra = "",
                     const std::string& material = "") {
  return "[specimen]\npacking = \"" + packing + "\"\nsub_box = " + sub_box + "\n[material]\n" + material +
         "\n[test]\nstrain_rate = 20.0\nfinal_strain = 0.003\n" + test_extra +
         "\n[output]\ninterval_strain = 0.001\nsnapshot_strains = [0.0, 0.003]\nsnapshot_interval = 0.0\nincrement_window = 0.002\n";
}

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

}  // namespace

// The case: the small example's sub_box in mm took 24 GB in 25 s before the kernel killed
// it. Now: exit 2 naming the slip, within a few MB, and no output folder.
TEST(FirstHour, SubBoxInMillimetresIsRefusedAtOnce) {
  const fs::path d = scratch("sub_box_mm");
  write(d / "s.toml", scenario("[0.0, 0.0, 0.0, 22.5, 56.0, 13.5]"));
  const Result r = run({"run", (d / "s.toml").string(), "--out", (d / "out").string()});
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(has(r.output, "specimen.sub_box")) << r.output;
  EXPECT_TRUE(has(r.output, "beyond the packing's box")) << r.output;
  EXPECT_LT(r.max_rss_kib, 200 * 1024) << "peak RSS " << r.max_rss_kib << " KiB";
  EXPECT_FALSE(fs::exists(d / "out"));
}

// The membrane grid's memory is estimated from the cut and refused above --memory-limit, with the
// estimate in the message; a spacing in mm is caught the same way.
TEST(FirstHour, MembraneGridAboveTheMemoryLimitIsRefused) {
  const fs::path d = scratch("membrane_memory");
  write(d / "s.toml", scenario() + "[membrane]\ngrid_spacing = 1e-7\n");
  const Result r = run({"run", (d / "s.toml").string(), "--out", (d / "out").string()});
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(has(r.output, "membrane cells")) << r.output;
  EXPECT_TRUE(has(r.output, "--memory-limit")) << r.output;
  EXPECT_LT(r.max_rss_kib, 200 * 1024);
  EXPECT_FALSE(fs::exists(d / "out"));
  // A tiny limit refuses even the small run, naming its estimate.
  write(d / "ok.toml", scenario());
  const Result small = run({"--memory-limit", "0.01", "run", (d / "ok.toml").string(), "--out", (d / "out").string()});
  EXPECT_EQ(small.code, 2) << small.output;
  EXPECT_TRUE(has(small.output, "would need about")) << small.output;
  EXPECT_FALSE(fs::exists(d / "out"));
}

TEST(FirstHour, ModulusInGigapascalAndStressInKilopascalAreNamed) {
  const fs::path d = scratch("units");
  write(d / "young.toml", scenario("[0.0, 0.0, 0.0, 0.0135, 0.027, 0.009]", "", "young = 0.3\n"));
  Result r = run({"run", (d / "young.toml").string(), "--out", (d / "out").string()});
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(has(r.output, "material.young = 0.3 Pa")) << r.output;
  EXPECT_TRUE(has(r.output, "given in GPa? 0.3 GPa is 3e+08 Pa")) << r.output;
  EXPECT_TRUE(has(r.output, "the time step")) << r.output;  // dt = 0.03 s follows from it
  write(d / "sigma.toml", scenario("[0.0, 0.0, 0.0, 0.0135, 0.027, 0.009]", "confining_stress = 200\n"));
  r = run({"run", (d / "sigma.toml").string(), "--out", (d / "out").string()});
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(has(r.output, "test.confining_stress = 200 Pa")) << r.output;
  EXPECT_TRUE(has(r.output, "given in kPa? 200 kPa is 200000 Pa")) << r.output;
  EXPECT_TRUE(has(r.output, "the inertial number I")) << r.output;  // I = 0.0045 · sqrt(1000) ≈ 0.16
  EXPECT_FALSE(fs::exists(d / "out"));
  // The specimen generator's keys are guarded the same way.
  write(d / "spec.toml", "e0 = 0.62\nconfining_stress = 200\n[box]\nwidth_x = 0.02\nheight_y = 0.05\ndepth_z = 0.02\n"
                         "[grading]\nd_min = 1.25e-3\nd_max = 3.75e-3\n");
  r = run({"specimen", (d / "spec.toml").string(), "--out", (d / "spec").string()});
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(has(r.output, "given in kPa?")) << r.output;
  EXPECT_FALSE(fs::exists(d / "spec"));
}

// The case: a specimen box in mm ended in std::bad_alloc. Now: the expected sphere count
// and its memory are refused before anything is allocated.
TEST(FirstHour, SpecimenBoxInMillimetresIsRefusedWithTheSphereCount) {
  const fs::path d = scratch("specimen_mm");
  write(d / "spec.toml", "e0 = 0.62\n[box]\nwidth_x = 20\nheight_y = 50\ndepth_z = 20\n[grading]\nd_min = 1.25e-3\nd_max = 3.75e-3\n");
  const Result r = run({"specimen", (d / "spec.toml").string(), "--out", (d / "spec").string()});
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(has(r.output, "spheres in a 2e+04 m³ box")) << r.output;
  EXPECT_TRUE(has(r.output, "--memory-limit")) << r.output;
  EXPECT_LT(r.max_rss_kib, 200 * 1024);
  EXPECT_FALSE(fs::exists(d / "spec"));
}

// A padding spacing in the wrong unit would make trillions of virtual nodes.
TEST(FirstHour, HhdPaddingAboveTheMemoryLimitIsRefusedBeforeMeshing) {
  const fs::path d = scratch("hhd_padding");
  std::string csv = "x,y,z,dx,dy,dz\n";
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j)
      for (int k = 0; k < 5; ++k)
        csv += std::to_string(0.01 * i + 0.001 * j) + "," + std::to_string(0.01 * j) + "," + std::to_string(0.01 * k + 0.0003 * i) + ",0,0,0\n";
  write(d / "in.csv", csv);
  const Result r = run({"hhd", "--input", (d / "in.csv").string(), "--out", (d / "out").string(), "--virtual-spacing", "1e-6"});
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(has(r.output, "virtual at spacing 1e-06 m")) << r.output;
  EXPECT_FALSE(fs::exists(d / "out"));
}

// The case: a packing with a header typo left run.json, and the fixed rerun was refused
// as "not empty".
TEST(FirstHour, RefusedInputLeavesNoFolder) {
  const fs::path d = scratch("no_trace");
  std::string text = gh::read_file(packing);
  text.replace(text.find("x,y,z,r"), 7, "x,y,z,radius");
  write(d / "typo.csv", text);
  std::string s = scenario();
  s.replace(s.find(packing), packing.size(), (d / "typo.csv").string());
  write(d / "s.toml", s);
  const Result r = run({"run", (d / "s.toml").string(), "--out", (d / "out" / "deeper").string()});
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_FALSE(fs::exists(d / "out"));
}

// One exit code for an unusable output folder, whichever command: 3.
TEST(FirstHour, UnusableOutputFolderIsExitCodeThreeEverywhere) {
  const fs::path d = scratch("unusable");
  write(d / "s.toml", scenario());
  write(d / "file", "a file where a folder should be\n");
  const std::string blocked = (d / "file" / "out").string();
  Result r = run({"run", (d / "s.toml").string(), "--out", blocked});
  EXPECT_EQ(r.code, 3) << r.output;
  write(d / "spec.toml", "e0 = 0.79\n[box]\nwidth_x = 0.008\nheight_y = 0.008\ndepth_z = 0.008\n[grading]\nd_min = 0.8e-3\nd_max = 1.6e-3\n");
  r = run({"specimen", (d / "spec.toml").string(), "--out", blocked});
  EXPECT_EQ(r.code, 3) << r.output;
  write(d / "in.csv", "x,y,z,dx,dy,dz\n0,0,0,0,0,0\n1,0,0,0,0,0\n0,1,0,0,0,0\n0,0,1,0,0,0\n1,1,1,0,0,0\n");
  r = run({"hhd", "--input", (d / "in.csv").string(), "--out", blocked, "--no-virtual"});
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_FALSE(has(r.output, "decomposed")) << "refused only after the work:\n" << r.output;
  fs::create_directories(d / "some_run");
  r = run({"analyze", (d / "some_run").string(), "--out", blocked});
  EXPECT_EQ(r.code, 3) << r.output;
  r = run({"report", (d / "some_run").string(), "--out", blocked});
  EXPECT_EQ(r.code, 3) << r.output;
  r = run({"run", "--out", blocked});  // the built-in example
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_TRUE(has(r.output, "not a folder")) << r.output;
}

// A folder another grainhodge command is writing (its lock held) is refused, naming the process.
TEST(FirstHour, FolderInUseIsRefused) {
  const fs::path d = scratch("in_use");
  write(d / "s.toml", scenario());
  fs::create_directories(d / "out");
  const int fd = ::open((d / "out" / ".grainhodge.lock").c_str(), O_RDWR | O_CREAT, 0644);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
  ASSERT_EQ(::write(fd, "12345", 5), 5);
  const Result r = run({"run", (d / "s.toml").string(), "--out", (d / "out").string()});
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_TRUE(has(r.output, "in use by another grainhodge command (process 12345)")) << r.output;
  ::close(fd);
}

// --resume of a finished run says so and recomputes nothing; a finished run's folder is refused
// for a new run (3), and a run writes its log and lists its files.
TEST(FirstHour, ResumingAFinishedRunSaysSo) {
  const fs::path d = scratch("finished");
  write(d / "s.toml", scenario());
  Result r = run({"run", (d / "s.toml").string(), "--out", (d / "out").string()});
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(has(r.output, "wrote into")) << r.output;
  EXPECT_TRUE(has(r.output, "snapshots/         2 CSV snapshots")) << r.output;
  const std::string log = gh::read_file(d / "out" / "run.log");
  EXPECT_TRUE(has(log, "consolidation (frictionless): target every wall stress within")) << log;
  EXPECT_TRUE(has(log, "memory estimate")) << log;
  EXPECT_FALSE(fs::exists(d / "out" / ".grainhodge.lock"));
  const auto before = fs::last_write_time(d / "out" / "timeseries.csv");
  r = run({"run", "--resume", (d / "out").string()});
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(has(r.output, "finished already")) << r.output;
  EXPECT_EQ(fs::last_write_time(d / "out" / "timeseries.csv"), before);
  r = run({"run", (d / "s.toml").string(), "--out", (d / "out").string()});
  EXPECT_EQ(r.code, 3) << r.output;
  fs::remove_all(d.parent_path());
}
