#include "scenario/preflight.hpp"

#include <algorithm>
#include <cmath>

#include "core/csv.hpp"
#include "core/error.hpp"
#include "dem/engine.hpp"
#include "dem/material_config.hpp"
#include "scenario/compression_test.hpp"

namespace gh::scenario {

namespace {

// Bytes per sphere of a run: the engine's state (≈ 630 B, docs/performance.md), its contacts and
// neighbour lists, the snapshot buffers; measured peak RSS of the 10k servo-wall run and the
// 64k paper run over their sphere counts, rounded up (docs/scenario.md).
constexpr double kBytesPerSphere = 4096;
// Bytes per membrane grid cell: height, smoothed surface, owner, flags and the smoothing's
// temporaries (src/scenario/membrane.cpp).
constexpr double kBytesPerMembraneCell = 48;
constexpr double kBaseBytes = 64.0 * 1024 * 1024;

std::string box_text(const Box& b) {
  std::string t = "[";
  for (int k = 0; k < 6; ++k) t += (k ? ", " : "") + format_number(k < 3 ? b.lo[k] : b.hi[k - 3]);
  return t + "] m";
}

}  // namespace

double run_memory_bytes(std::size_t spheres, std::size_t increment_steps) {
  const double windows = 1.0 + static_cast<double>(increment_steps);  // the strain window and each step window
  return kBaseBytes + static_cast<double>(spheres) * (kBytesPerSphere + 24.0 * windows);
}

specimen::Packing load_specimen(const Scenario& s) {
  specimen::Packing p = specimen::read_packing(s.specimen.packing);
  const bool planar = p.dimension == 2;
  if (planar && s.type != TestType::PlaneStrain)
    throw InputError(s.source + ": " + s.specimen.packing.string() + " is a 2D packing: only test.type = \"plane_strain\" runs in 2D");
  if (s.specimen.sub_box) {
    Box box = *s.specimen.sub_box;
    if (planar) box.lo[2] = p.box->lo[2], box.hi[2] = p.box->hi[2];  // 2D: cut in the plane, the layer kept
    std::vector<Eigen::Index> keep;
    for (Eigen::Index i = 0; i < static_cast<Eigen::Index>(p.size()); ++i) {
      const double r = p.radii[i];
      const Vec3 c = p.centres.col(i);
      const int axes = planar ? 2 : 3;
      if (((c.array() - r) >= box.lo.array()).head(axes).all() && ((c.array() + r) <= box.hi.array()).head(axes).all()) keep.push_back(i);
    }
    specimen::Packing out;
    out.dimension = p.dimension;
    out.centres.resize(3, static_cast<Eigen::Index>(keep.size()));
    out.radii.resize(static_cast<Eigen::Index>(keep.size()));
    for (std::size_t k = 0; k < keep.size(); ++k) {
      out.centres.col(static_cast<Eigen::Index>(k)) = p.centres.col(keep[k]);
      out.radii[static_cast<Eigen::Index>(k)] = p.radii[keep[k]];
    }
    out.box = box;
    // A cut reaching beyond the packing has walls standing away from the grains; a sub_box in mm
    // reaches a thousand times beyond it (and its membrane grid would not fit in memory).
    const Box src = p.walls();
    double beyond = 0;
    for (int a = 0; a < 3; ++a) beyond = std::max({beyond, src.lo[a] - box.lo[a], box.hi[a] - src.hi[a]});
    if (beyond > 2 * p.radii.maxCoeff())
      throw InputError(s.source + ": specimen.sub_box " + box_text(box) + " reaches " + format_number(beyond) +
                       " m beyond the packing's box " + box_text(src) +
                       ": its walls would stand away from the grains (lengths are in m; 22.5 mm is 0.0225)");
    p = std::move(out);
  }
  if (p.size() < 10)
    throw InputError(s.source + ": the specimen has " + std::to_string(p.size()) + " spheres (at least 10 needed; check specimen.sub_box)");
  if (!p.walls().valid()) throw InputError(s.specimen.packing.string() + ": the box is empty");
  return p;
}

RunEstimate preflight(const Scenario& s, const GuardLimits& limits) { return preflight(s, load_specimen(s), limits); }

RunEstimate preflight(const Scenario& s, const specimen::Packing& sp, const GuardLimits& limits) {
  Guards g(limits);
  RunEstimate e;
  const dem::Material& m = s.material;
  const double r_min = sp.radii.minCoeff(), r_max = sp.radii.maxCoeff();
  const Box box = sp.walls();

  // Material and loading.
  dem::check_material_plausible(g, m, s.wall_material);
  g.confining_stress("test.confining_stress", s.loading.confining_stress);
  e.spheres = sp.size();
  e.d50 = mass_median_diameter(sp.radii);
  e.time_step = s.engine.time_step_factor * dem::p_wave_time_step(r_min, m);
  e.strain_rate = loading_strain_rate(s.loading, e.d50, m.density);
  e.inertial_number = e.strain_rate * e.d50 * std::sqrt(m.density / s.loading.confining_stress);
  g.plausible("the time step", e.time_step, 1e-10, 1e-4, "s", {},
              "time_step_factor · R_min·sqrt(density/young): check material.young, material.density and the radii");
  g.plausible("the inertial number I", e.inertial_number, 1e-6, 0.05, "",
              {}, "from test.strain_rate, d50 and test.confining_stress; quasi-static tests keep I ≤ 1e-3, the paper's");
  if (e.inertial_number > 1e-2 && e.inertial_number <= 0.05)
    g.warn("the inertial number I = " + format_number(e.inertial_number) + " is above 1e-2: the test is not quasi-static");
  const double strain_per_step = e.strain_rate * e.time_step;
  e.shear_steps = strain_per_step > 0 ? static_cast<std::int64_t>(std::ceil(s.loading.final_strain / strain_per_step)) : 0;

  // Memory: spheres, snapshot windows, and the membrane's grids (one per lateral face).
  double bytes = run_memory_bytes(e.spheres, s.output.increment_steps.size());
  std::string detail = std::to_string(e.spheres) + " spheres";
  if (s.lateral_boundary == LateralBoundaryType::Membrane) {
    const double spacing = s.membrane.grid_spacing > 0 ? s.membrane.grid_spacing : 0.5 * r_min;
    const Vec3 size = box.size();
    auto cells = [&](double a, double b) { return std::ceil(a / spacing) * std::ceil(b / spacing); };
    // 2D: one column of cells through the plane per face.
    double c = sp.dimension == 2 ? 2 * std::ceil(size[1] / spacing) : 2 * cells(size[1], size[2] + (s.type == TestType::Triaxial ? 4 * r_max : 0.0));
    if (s.type == TestType::Triaxial) c += 2 * cells(size[1], size[0] + 4 * r_max);
    e.membrane_cells = c < 1e18 ? static_cast<std::size_t>(c) : std::size_t(-1);
    bytes += c * kBytesPerMembraneCell;
    detail += ", " + format_number(c) + " membrane cells of " + format_number(spacing) + " m";
  }
  e.memory_bytes = bytes;
  g.memory("the run", bytes, detail);
  g.finish(s.source);
  e.warnings = g.warnings();
  return e;
}

}  // namespace gh::scenario
