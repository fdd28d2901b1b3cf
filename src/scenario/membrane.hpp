#pragma once
// A flexible membrane as the lateral boundary of a compression test (docs/scenario.md,
// "Lateral boundary: membrane").
//
// Method: pressure on the envelope of the outermost grains. Each membrane face (normal ±x in
// plane strain; ±x and ±z in triaxial) carries a fine grid over its current projected area
// (the plates' height × the other lateral extent; in 2D one column as deep as the layer). A ray from outside along the face's inward
// normal through each grid point hits one grain first: that grain owns the grid cell, and the hit
// point's outward coordinate is the membrane's height H at that point. The membrane surface is
// the height field H smoothed over `smoothing` (a membrane spans between grains; below a grain
// size its normal is undefined). Each cell pushes its owner with
//     F = −σc · c₁·c₂ · (s·e_a − ∂S/∂t₁·e_t₁ − ∂S/∂t₂·e_t₂),
// the exact pressure load on the cell's piece of a height-field surface S (outward normal times
// area, dA·n = dt₁·dt₂·(s·e_a − ∇S)). So σc acts normal to the deforming surface, the total
// normal force on a face is exactly σc × its projected area whatever the bulge, and the surface
// can bulge and let an inclined shear zone slide out. The force acts through the grain's centre
// (a frictionless membrane exerts no moment).
//
// Cells whose ray meets no grain (along the plates' edges, where round grains leave a gap), and
// cells whose first hit lies deeper than the face's threshold (and, with `span_pores`, more than a
// largest diameter below its rim: a ray through a pore between the surface grains), take the
// height and owner of the nearest hit cell: the membrane spans the gap.
//
// Any grain that comes out beyond its neighbours becomes the owner of the cells it covers and is
// pushed back, so no grain can pass through; `containment_problem()` still checks that no grain
// sticks out of the smoothed surface by more than one largest diameter.
//
// A first hit that its contacts do not hold against the load (a surface grain that has come loose,
// or one whose one or two contacts do not face the membrane) is pushed with its cells' full load,
// about σc·πR², and shot across the gap at metres per second (measured: up to 13 m/s against the
// bulk's 0.3 m/s), putting dynamic noise into the increments the HHD decomposes. With
// `guide_loose_grains` each first hit gets the share of its load that, with its contact forces,
// brings its inward speed at most to `loose_grain_speed` by the next update (a grain held by its
// contacts keeps the full load; guide() says how), and the rest of each of its cells' load goes to
// the cell's second hit, the grain it would press on: every cell still carries σc·c₁·c₂, so the
// faces' resultants are unchanged.
//
// Loads are refreshed every `update_interval` steps (a grain moves < 1 µm per step in a
// quasi-static test, so the owner map barely changes between updates) and held constant in
// between as the spheres' external forces.
#include <cstdint>
#include <string>
#include <vector>

#include "scenario/lateral_boundary.hpp"

namespace gh::scenario {

struct MembraneParams {
  double confining_stress = 200e3;  // σc [Pa]
  double grid_spacing = 0.0;        // target grid cell size [m] (must be > 0)
  double smoothing = 0.0;           // width of the moving average that gives the surface normal [m] (≥ 0)
  int update_interval = 10;          // steps between load updates (≥ 1)
  bool guide_loose_grains = false;   // first hits guided in (above) instead of pushed
  double loose_grain_speed = 0.0;    // the most inward speed the load gives them [m/s] (> 0 when guided)
  // Cells whose first hit lies more than a largest diameter below its rim (finish_face) are
  // spanned; otherwise (the default, and the code before this choice) only those below the
  // threshold taken from the last update's lowest hit.
  bool span_pores = false;
  // After the first update each face casts the last update's hits first and skips the spheres
  // that then cannot be hits (Membrane::rasterize); false casts every sphere, the same raster (for
  // the test that says so).
  bool skip_hidden = true;
  // 2D (a layer in plane motion): each face's grid is one column of cells along y, as deep as the
  // layer, its rays in the layer's plane: the first disc hit along each ray carries σc·c₁·t.
  bool planar = false;
};

class Membrane : public LateralBoundary {
 public:
  Membrane(std::vector<int> axes, MembraneParams params);
  std::string name() const override { return "membrane"; }
  void add_walls(const Box& box, std::vector<dem::Wall>& walls) override;
  void before_step(dem::Engine& engine, const Box& current) override;
  bool updates_loads(std::int64_t step) const override;
  void read_through(const dem::MpiDomain* domain) override { ranks_ = domain; }
  void extents(const dem::Engine& engine, Box& box) const override;
  double stress(const dem::Engine& engine, int axis, const Box& current) const override;
  const std::vector<int>& axes() const override { return axes_; }
  std::string containment_problem(const dem::Engine& engine) const override;
  void save(ArchiveWriter& out) const override;
  void load(ArchiveReader& in) override;
  // The smoothed surface S of every face as quadrilaterals through every 4th cell centre.
  bool surface(SurfaceMesh& mesh) const override;

  // One face's state after the last update.
  struct Face {
    int axis = 0, side = +1;  // outward normal = side·e_axis
    int t1 = 1, t2 = 2;       // the face's in-plane axes
    Box grid;                 // the grid's extent along t1, t2 (lo/hi of the other axis unused)
    int n1 = 0, n2 = 0;       // cells along t1, t2
    std::vector<double> height;   // outward coordinate s·x_a of the first hit, n1·n2 (row-major in t2)
    std::vector<double> surface;  // the smoothed surface S
    std::vector<int> owner;       // sphere index of each cell
    std::vector<int> second_owner;       // guided grains only: each cell's second hit (-1: none within 2 largest diameters)
    std::vector<double> second_height;   // its outward coordinate
    double mean_height = 0.0;     // outward coordinate of the face's mean position
    double normal_force = 0.0;    // Σ of the applied forces' inward normal components [N]
    double area = 0.0;            // projected area of the loaded cells [m²]
    double threshold = -1e300;    // spheres with s·x + r below it cannot own a cell (the next raster skips them)
    std::vector<char> in_box;     // per column along t2: inside the box, not in a margin
    std::vector<char> outside;    // per cell (faces with margins only): outside the specimen
  };
  const std::vector<Face>& faces() const { return faces_; }
  std::int64_t updates() const { return updates_; }

  // Recomputes the owner map and the loads now (before_step() calls it on its schedule).
  void update(dem::Engine& engine, const Box& current);

 private:
  // The face's surface from the spheres (everything but the loads), in three parts: its grid over
  // the current box, its raster (rasterize), then the rest from the raster. Faces are
  // independent, and so are a raster's bands of rows.
  void prepare_grid(Face& f, const Box& current) const;
  void finish_face(Face& f, const Box& current) const;
  // σc over the loaded cells onto their owners (guided: shared with the second hits); dt is the
  // engine's time step.
  void apply_loads(dem::Spheres& s, Face& f, double dt);
  void guide(dem::Spheres& s, const Face& f, double dt);
  void add_load(dem::Spheres& s, int sphere, const Vec3& load);
  // The first hit of every cell of rows [j_begin, j_end) (and, guided, the second: another grain),
  // owners as indices of `s`. It reads the spheres of `s` for which `own` holds (null: all), only
  // those listed in `only` (ascending; null: all), and (unless `all`) only those reaching above the
  // face's threshold. A cell's hits are its highest spheres, ties to the lowest index, whatever
  // order the spheres come in, so a face rasterized in any bands of rows is the same raster.
  // `earlier` (null or empty: none; not with `only`): spheres cast first (the last update's hits),
  // after which the others are skipped where they cannot be hits; the raster is the same either way.
  struct Earlier {
    std::vector<std::int32_t> list;  // ascending
    std::vector<char> is;            // per sphere of `s`: in the list
  };
  void rasterize(const dem::Spheres& s, const std::uint8_t* own, const std::vector<std::int32_t>* only, const Earlier* earlier, Face& f,
                 bool all, int j_begin, int j_end) const;
  bool fill_gaps(Face& f) const;
  void smooth(Face& f) const;
  void equilibrate(dem::Spheres& s) const;

  std::vector<int> axes_;
  MembraneParams p_;
  std::vector<Face> faces_;
  std::vector<std::size_t> loaded_;  // spheres carrying a membrane load
  std::vector<char> is_loaded_;      // per sphere: in loaded_
  // Guided grains' scratch of one face's loads: (cell, load) and per sphere Σ inward load over
  // its cells with / without a second hit, its share, and the spheres with entries.
  std::vector<std::pair<std::size_t, Vec3>> cell_loads_;
  std::vector<double> reducible_, fixed_, share_;
  std::vector<std::size_t> guided_;
  std::int64_t updates_ = 0;
  double r_max_ = 0.0;
  const dem::MpiDomain* ranks_ = nullptr;  // read_through(): this rank's domain under MPI
};

}  // namespace gh::scenario
