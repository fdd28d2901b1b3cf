#pragma once
// A small synthetic run directory in the DEM and vortex stages' formats, with a planted shear band:
// a simple cubic packing (void ratio 6/π - 1 everywhere) 40 × 140 × 20 mm, d50 = 2.5 mm, whose grain
// rotations are large inside a band of known inclination, position and thickness.
#include <array>
#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>
#include <random>
#include <string>

#include "io/contacts_csv.hpp"
#include "synthetic.hpp"

namespace gh::analysis::testing {

struct PlantedBand {
  double angle_deg = 60.0;
  Eigen::Vector2d centre{0.02, 0.07};
  double thickness = 0.025;
  bool contains(double x, double y) const {
    const double a = angle_deg * std::numbers::pi / 180.0;
    return std::abs(-std::sin(a) * (x - centre.x()) + std::cos(a) * (y - centre.y())) <= 0.5 * thickness;
  }
};

inline void write_text(const std::filesystem::path& path, const std::string& text) {
  std::filesystem::create_directories(path.parent_path());
  write_file_atomic(path, text);
}

// The contact list of a simple cubic snapshot: every touching pair along the axes, the force on the
// upper sphere F_k·e_k (compression) at the pair's middle; the count of contacts per axis.
inline std::array<long, 3> write_lattice_contacts(const std::filesystem::path& path, const Snapshot& s, double a,
                                                  const Vec3& force) {
  io::ContactTable t;
  std::array<long, 3> along{0, 0, 0};
  std::vector<Vec3> point, normal, f;
  // The lattice's spheres by their integer coordinates (centres at lo + a·(i + 1/2), lo = 0), to
  // find each one's upper neighbours.
  std::map<std::array<long, 3>, Eigen::Index> at;
  auto key = [&](const Vec3& x) {
    return std::array<long, 3>{std::lround(x.x() / a - 0.5), std::lround(x.y() / a - 0.5), std::lround(x.z() / a - 0.5)};
  };
  for (Eigen::Index p = 0; p < s.size(); ++p) at[key(s.centre.col(p))] = p;
  for (Eigen::Index p = 0; p < s.size(); ++p)
    for (int k = 0; k < 3; ++k) {
      const auto q = at.find(key(s.centre.col(p) + a * Vec3::Unit(k)));
      if (q == at.end()) continue;
      t.a.push_back(s.id(p));
      t.b.push_back(s.id(q->second));
      t.kind.push_back(io::ContactKind::sphere);
      point.push_back(0.5 * (s.centre.col(p) + s.centre.col(q->second)));
      normal.push_back(Vec3::Unit(k));
      f.push_back(force(k) * Vec3::Unit(k));
      ++along[static_cast<std::size_t>(k)];
    }
  const auto n = static_cast<Eigen::Index>(point.size());
  t.force.resize(3, n), t.point.resize(3, n), t.normal.resize(3, n);
  for (Eigen::Index c = 0; c < n; ++c) {
    t.force.col(c) = f[static_cast<std::size_t>(c)];
    t.point.col(c) = point[static_cast<std::size_t>(c)];
    t.normal.col(c) = normal[static_cast<std::size_t>(c)];
  }
  io::write_contacts_csv(path, t, {s.eps1, s.step, s.time});
  return along;
}

// Snapshots at ε1 = 1.5 % (band in a wrong place: mirrored), 5 % and 20 % (planted band, growing
// rotation); vortex extrema at 1.5 % and 5 % (six along the planted band, one far from it); a
// timeseries; at 5 % also a v_z section map, vortex lines for the report and the contact list
// (forces 1, 3, 2 N along x, y, z; the contacts per axis are returned); displacements zero but
// at 20 %: a simple shear u_x = 0.1·y.
inline std::array<long, 3> make_synthetic_run(const std::filesystem::path& dir, const PlantedBand& band) {
  namespace fs = std::filesystem;
  fs::remove_all(dir);
  const double d50 = 2.5e-3;
  const Box box = make_box(Vec3(0, 0, 0), Vec3(0.04, 0.14, 0.02));
  struct Stage {
    double eps1;
    double inside_deg, outside_deg;
    bool mirrored;
  };
  const Stage stages[] = {{0.015, 4.0, 0.5, true}, {0.05, 10.0, 1.0, false}, {0.20, 40.0, 2.0, false}};
  std::array<long, 3> contacts_along{0, 0, 0};
  PlantedBand mirror = band;
  mirror.angle_deg = -band.angle_deg;
  std::mt19937 rng(42);
  std::normal_distribution<double> gauss;
  for (const auto& st : stages) {
    Snapshot s = lattice_snapshot(Lattice::simple_cubic, d50, box);
    s.eps1 = st.eps1;
    s.step = static_cast<long>(st.eps1 * 1e5);
    s.time = st.eps1 * 10;
    const PlantedBand& b = st.mirrored ? mirror : band;
    for (Eigen::Index p = 0; p < s.size(); ++p) {
      const double deg = (b.contains(s.centre(0, p), s.centre(1, p)) ? st.inside_deg : st.outside_deg) *
                         (1.0 + 0.1 * gauss(rng));
      s.rotation.col(p) = deg * std::numbers::pi / 180.0 * Vec3(gauss(rng), gauss(rng), gauss(rng)).normalized();
      s.contacts(p) = p % 10 == 0 ? 1 : 5;  // every tenth sphere a rattler
    }
    // At 20 % a simple shear u_x = 0.1·y (the strain maps: γ = 0.1, no volume change).
    s.displacement = Vec3Array::Zero(3, s.size());
    if (st.eps1 > 0.1) s.displacement.row(0) = 0.1 * s.centre.row(1);
    char name[32];
    std::snprintf(name, sizeof name, "eps_%.4f", st.eps1);
    write_text(dir / "snapshots" / (std::string(name) + ".csv"), snapshot_text(s));
    if (st.eps1 == 0.05)
      contacts_along = write_lattice_contacts(dir / "snapshots" / ("contacts_" + std::string(name) + ".csv"), s, d50, Vec3(1, 3, 2));
    if (st.eps1 > 0.1) continue;
    std::string extrema = "section_z,x,y,value,kind,persistence\n";
    const double a = band.angle_deg * std::numbers::pi / 180.0;
    for (int k = -3; k <= 3; ++k) {
      if (k == 0) continue;
      const double t = 0.012 * k;  // along the band's centre line
      const double x = band.centre.x() + t * std::cos(a), y = band.centre.y() + t * std::sin(a);
      extrema += "0.01," + std::to_string(x) + "," + std::to_string(y) + ",-1e-9," + (k % 2 ? "right" : "left") + ",1e-9\n";
    }
    extrema += "0.01,0.035,0.01,-1e-9,right,1e-9\n";  // far from the band
    write_text(dir / "vortices" / name / "extrema.csv", extrema);
    if (st.eps1 < 0.02) continue;
    std::string section = "x,y,vz\n";
    for (int i = 0; i <= 16; ++i)
      for (int j = 0; j <= 56; ++j) {
        const double x = i * d50, y = j * d50;
        section += std::to_string(x) + "," + std::to_string(y) + ",";
        append_number(section, 1e-9 * std::sin(x / 0.01) * std::cos(y / 0.02));
        section += "\n";
      }
    write_text(dir / "vortices" / name / "maps" / "section_0.0100.csv", section);
    write_text(dir / "vortices" / name / "lines.csv",
               "line_id,kind,x,y,z\n0,right,0.015,0.06,0.0\n0,right,0.016,0.061,0.01\n0,right,0.017,0.062,0.02\n"
               "1,left,0.025,0.08,0.0\n1,left,0.024,0.081,0.02\n");
  }
  std::string ts = "step,time,eps1,sigma1,sigma2,sigma3,phi_deg,epsv,void_ratio,coordination\n";
  for (int k = 0; k <= 30; ++k) {
    const double eps = 0.01 * k;
    const double phi = 30 + 16 * std::exp(-std::pow((eps - 0.05) / 0.04, 2));
    ts += std::to_string(k * 1000) + "," + std::to_string(k * 0.1) + "," + std::to_string(eps) + ",-400000,-200000,-200000," +
          std::to_string(phi) + "," + std::to_string(-0.2 * eps + 0.01 * std::min(eps, 0.02)) + ",0.53,5\n";
  }
  write_text(dir / "timeseries.csv", ts);
  return contacts_along;
}

// Runs a command line through the shell, capturing stdout and stderr together; returns the exit status.
inline int run_command(const std::string& command, std::string& output) {
  output.clear();
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return -1;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, pipe)) output += buf;
  const int status = pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace gh::analysis::testing
