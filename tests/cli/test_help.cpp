// `--help` tells every default: each option that takes a value shows it (CLI11's `=value`, or
// "default" in its text when it depends on the input), and the values shown are the library's own
// defaults, read here from the option structs, so that neither can drift from the other.
#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "analysis/precursor.hpp"
#include "hhd/decompose.hpp"
#include "vortices/pipeline.hpp"

namespace {

std::string capture(const std::string& args) {
  const std::string cmd = std::string(GH_CLI_PATH) + " " + args + " 2>&1";
  std::string out;
  if (FILE* p = ::popen(cmd.c_str(), "r")) {
    char buf[4096];
    std::size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
    ::pclose(p);
  }
  return out;
}

struct HelpEntry {
  std::string name, signature, text;
};

// The option entries of a --help page: "  --name TYPE[=default] ...  description", the description
// possibly on the following, deeper indented lines.
std::vector<HelpEntry> entries(const std::string& help) {
  std::vector<HelpEntry> out;
  std::istringstream in(help);
  std::string line;
  const std::regex entry(R"(^  (-\w,)?(--[\w-]+)(.*)$)");
  bool in_options = false;
  while (std::getline(in, line)) {
    std::smatch m;
    if (line == "Options:") {
      in_options = true;
    } else if (!in_options) {
      continue;
    } else if (std::regex_match(line, m, entry)) {
      const std::string rest = m[3];
      const std::size_t gap = rest.find("  ");
      out.push_back({m[2], rest.substr(0, gap), gap == std::string::npos ? "" : rest.substr(gap)});
    } else if (!out.empty() && line.rfind("        ", 0) == 0) {
      out.back().text += " " + line;
    } else if (!line.empty() && line[0] != ' ') {
      break;  // the end of the Options section (Subcommands:, ...)
    }
  }
  return out;
}

std::map<std::string, std::string> shown_defaults(const std::string& command) {
  std::map<std::string, std::string> d;
  const std::regex value(R"(=(\S+))");
  for (const auto& e : entries(capture(command + " --help"))) {
    std::smatch m;
    if (std::regex_search(e.signature, m, value)) d[e.name] = m[1];
  }
  return d;
}

}  // namespace

TEST(Help, EveryOptionWithAValueShowsItsDefault) {
  const std::vector<std::string> commands = {"", "specimen", "run", "hhd", "vortices", "analyze", "report", "bench"};
  const std::regex takes_value(R"(^ (TEXT|FLOAT|INT|UINT))");
  std::size_t checked = 0;
  for (const auto& c : commands) {
    const auto list = entries(capture(c + " --help"));
    EXPECT_GT(list.size(), 1u) << c;
    for (const auto& e : list) {
      if (!std::regex_search(e.signature, takes_value) || e.signature.find("REQUIRED") != std::string::npos) continue;
      ++checked;
      // "required unless": one of two alternatives (run --out / --resume) has no default to show.
      const bool shown = e.signature.find('=') != std::string::npos || e.text.find("default") != std::string::npos ||
                         e.text.find("required unless") != std::string::npos;
      EXPECT_TRUE(shown) << "grainhodge " << c << " " << e.name << ": no default in --help (" << e.signature << ")";
    }
  }
  EXPECT_GT(checked, 40u);
}

TEST(Help, DefaultsShownAreTheLibrarysDefaults) {
  auto number = [](const std::string& s) { return std::stod(s); };
  const auto hhd = shown_defaults("hhd");
  const gh::hhd::Options o;
  EXPECT_DOUBLE_EQ(number(hhd.at("--virtual-distance")), o.virtual_nodes.distance);
  EXPECT_DOUBLE_EQ(number(hhd.at("--virtual-spacing")), o.virtual_nodes.spacing);
  EXPECT_DOUBLE_EQ(number(hhd.at("--virtual-radius")), o.virtual_nodes.radius);
  EXPECT_DOUBLE_EQ(number(hhd.at("--virtual-jitter")), o.virtual_nodes.jitter);
  EXPECT_DOUBLE_EQ(number(hhd.at("--tolerance")), o.solver.tolerance);
  EXPECT_DOUBLE_EQ(number(hhd.at("--null-tolerance")), o.solver.null_tolerance);
  EXPECT_DOUBLE_EQ(number(hhd.at("--null-seed")), static_cast<double>(o.null_seed));
  EXPECT_DOUBLE_EQ(number(hhd.at("--hull-sliver-quality")), o.mesh.hull_sliver_quality);
  EXPECT_EQ(hhd.at("--field"), gh::hhd::field_name(o.field.kind));
  EXPECT_EQ(hhd.at("--padding-mesh"), o.padding_mesh == gh::hhd::PaddingMesh::structured ? "structured" : "delaunay");
  EXPECT_EQ(hhd.at("--mesh"), o.mesh.kind == gh::mesh::Kind::delaunay ? "delaunay" : "regular");
  const auto vortices = shown_defaults("vortices");
  const gh::vortices::VortexOptions v;
  EXPECT_DOUBLE_EQ(number(vortices.at("--persistence")), v.persistence);
  EXPECT_DOUBLE_EQ(number(vortices.at("--null-false")), v.null_false);
  const auto analyze = shown_defaults("analyze");
  const gh::analysis::MatchCriteria m;
  EXPECT_NEAR(number(analyze.at("--max-angle")), m.max_angle_difference * 180 / 3.141592653589793, 1e-9);
  EXPECT_DOUBLE_EQ(number(analyze.at("--min-contrast")), m.min_contrast);
}
