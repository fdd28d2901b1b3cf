#pragma once
// Averaging-cell maps of a snapshot (paper, section 3): cells a × a × t (default a = t = 5·d50) moved by
// a step s (default d50) in x and y inside a slice of thickness t normal to z, giving 2D grids.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <optional>

#include "analysis/snapshot.hpp"
#include "core/geometry.hpp"

namespace gh::analysis {

// A sphere with fewer than this many contacts is a rattler (carries no load). The usual definition for
// frictional spheres; with per-sphere counts only, removal is not iterated.
inline constexpr int kMinContactsNonRattler = 2;

// Regular grid of cell centres: value (i, j) belongs to the point (x0 + i·dx, y0 + j·dy).
struct Grid2D {
  double x0 = 0.0, y0 = 0.0;  // m
  double dx = 0.0, dy = 0.0;  // m
  int nx = 0, ny = 0;
  double x(int i) const { return x0 + i * dx; }
  double y(int j) const { return y0 + j * dy; }
};

struct CellMapOptions {
  double cell_size = 0.0;              // a, m (> 0)
  double cell_step = 0.0;              // s, m (> 0)
  double slice_thickness = 0.0;        // t, m (> 0)
  std::optional<double> slice_centre;  // z of the slice's mid-plane, m; default: the box's mid-depth
  // Only cells inside the grains' envelope get values (see compute_cell_maps); off, every cell of the
  // grid does, wherever the grains are.
  bool clip_to_material = true;
  static CellMapOptions paper(double d50) { return {5.0 * d50, d50, 5.0 * d50, std::nullopt, true}; }
};

// Arrays are nx × ny; NaN marks a cell where the quantity is undefined (no solid, no centre, ...).
struct CellMaps {
  Grid2D grid;
  double slice_z0 = 0.0, slice_z1 = 0.0;  // m
  double cell_size = 0.0;                 // m
  Eigen::ArrayXXd void_ratio;             // e = (V_cell - V_solid) / V_solid, exact solid volume
  Eigen::ArrayXXd rotation;               // mean |rot| in rad, weighted by each sphere's volume in the cell
  Eigen::ArrayXXd coordination;           // mean contacts of spheres whose centre lies in the cell
  Eigen::ArrayXXd coordination_no_rattlers;  // the same over spheres with >= kMinContactsNonRattler contacts
  int cells_outside = 0;                  // cells left undefined (NaN) as outside the grains' envelope
};

// The cells lie wholly inside the box (the cell grid is centred in it); with `clip_to_material` the
// grid reaches in x beyond the box to grains that bulge out of it by more than a largest diameter,
// and a cell has to lie inside the grains' envelope: for every thin strip of heights it spans, the
// grains of the slice reach beyond the cell on both sides in x. Behind a membrane the specimen
// bulges and its blocks slide sideways, so the box (the membrane's mean positions) holds cells with
// little or no solid whose void ratio means nothing; they are NaN like cells without solid.
// InputError if the options are not positive, the slice leaves the box, or not even one cell fits.
CellMaps compute_cell_maps(const Snapshot& snapshot, const CellMapOptions& options);

struct Coordination {
  long spheres = 0;
  long rattlers = 0;                // spheres with fewer than kMinContactsNonRattler contacts
  double mean = 0.0;                // sum of contacts / spheres
  double mean_no_rattlers = 0.0;    // sum of contacts of non-rattlers / non-rattlers (NaN if none)
};

// Calls f(i, j) for every averaging cell of `grid` (cells of size a centred on its points:
// [x(i) − a/2, x(i) + a/2) × [y(j) − a/2, y(j) + a/2)) that contains the point (x, y).
template <class F>
void for_each_cell_containing(const Grid2D& grid, double a, double x, double y, F&& f) {
  const double h = 0.5 * a;
  const int i0 = std::max(0, static_cast<int>(std::floor((x - h - grid.x0) / grid.dx)));
  const int i1 = std::min(grid.nx - 1, static_cast<int>(std::ceil((x + h - grid.x0) / grid.dx)));
  const int j0 = std::max(0, static_cast<int>(std::floor((y - h - grid.y0) / grid.dy)));
  const int j1 = std::min(grid.ny - 1, static_cast<int>(std::ceil((y + h - grid.y0) / grid.dy)));
  for (int i = i0; i <= i1; ++i)
    for (int j = j0; j <= j1; ++j)
      if (x >= grid.x(i) - h && x < grid.x(i) + h && y >= grid.y(j) - h && y < grid.y(j) + h) f(i, j);
}

// Whole-specimen coordination number from per-sphere contact counts.
Coordination coordination(const Eigen::VectorXi& contacts);

}  // namespace gh::analysis
