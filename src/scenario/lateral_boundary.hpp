#pragma once
// The lateral boundary of a compression test: whatever keeps the confining stress σc on the faces
// that are not loaded (plane strain: the two x faces; triaxial: the x and z faces). The driver owns
// the plates (y) and, in plane strain, the fixed z walls; a boundary owns its faces. Rigid servo
// walls (below) and the flexible membrane (membrane.hpp: pressure on the outermost grains)
// implement it.
#include <memory>
#include <string>
#include <vector>

#include "core/archive.hpp"
#include "core/geometry.hpp"
#include "dem/engine.hpp"
#include "scenario/output.hpp"

namespace gh::dem {
class MpiDomain;
}

namespace gh::scenario {

class LateralBoundary {
 public:
  virtual ~LateralBoundary() = default;
  virtual std::string name() const = 0;
  // Adds the boundary's walls (if it has any) for the initial box, before the engine is built.
  virtual void add_walls(const Box& box, std::vector<dem::Wall>& walls) = 0;
  // Called before every time step with the specimen's current extents: refreshes the loads
  // (targets, pressures) so that σc acts on the current face areas.
  virtual void before_step(dem::Engine& engine, const Box& current) = 0;
  // Whether before_step at this engine step reads the spheres and sets their external loads
  // (a distributed run hands the loads on to the ranks after).
  virtual bool updates_loads(std::int64_t) const { return false; }
  // A distributed run (mpiexec): from now on the spheres are spread over the ranks and the
  // engine's spheres are current only where the driver gathered them. A boundary that reads
  // spheres reads its own through `domain` (this rank's) and gathers into the engine those it
  // needs, in the same collectives on every rank.
  virtual void read_through(const dem::MpiDomain*) {}
  // The boundary's current extents along its axes, written into `box` (other axes untouched).
  virtual void extents(const dem::Engine& engine, Box& box) const = 0;
  // Measured normal stress on the faces normal to `axis` (mean of both faces, compressive
  // positive) [Pa], from the forces the boundary exerts, over the current face area.
  virtual double stress(const dem::Engine& engine, int axis, const Box& current) const = 0;
  // The lateral axes it controls.
  virtual const std::vector<int>& axes() const = 0;
  // A grain that got out through the boundary, described for the error message; empty if none.
  virtual std::string containment_problem(const dem::Engine& engine) const = 0;
  // The controller's state, for checkpoints: a boundary built from the same scenario and loaded
  // continues exactly as the saved one would have.
  virtual void save(ArchiveWriter& out) const = 0;
  virtual void load(ArchiveReader& in) = 0;
  // A deformable surface to draw next to the walls (the membrane); false if it has none.
  virtual bool surface(SurfaceMesh&) const { return false; }
};

// Face area normal to `axis` of a box [m²].
inline double face_area(const Box& b, int axis) {
  const Vec3 s = b.size();
  return s[(axis + 1) % 3] * s[(axis + 2) % 3];
}

// Rigid frictionless walls that push with σc × their current face area. The controller is a PI
// controller on the stiffness-predicted correction e = (F − F_target)/K (K: summed normal
// stiffness of the wall's contacts, so K·e is the force change if the grains stood still):
//   outward speed = (gain·e + drift)/dt,  drift += gain·e/integral_steps,
// clamped to ±max_speed[axis] (drift too, against wind-up). The proportional part alone (the
// engine's Control::Force servo) lags a wall that must keep moving — a dilating specimen — by
// F − F_target = K·v·dt/gain, several % of σc at ε̇ = 10 1/s on a small specimen; the drift term
// learns that speed and removes the lag. The walls are driven as Control::Velocity walls.
class ServoWalls : public LateralBoundary {
 public:
  ServoWalls(std::vector<int> axes, double confining_stress, double gain, double integral_steps, Vec3 max_speed,
             dem::WallMaterial material = {});
  std::string name() const override { return "servo_walls"; }
  void add_walls(const Box& box, std::vector<dem::Wall>& walls) override;
  void before_step(dem::Engine& engine, const Box& current) override;
  void extents(const dem::Engine& engine, Box& box) const override;
  double stress(const dem::Engine& engine, int axis, const Box& current) const override;
  const std::vector<int>& axes() const override { return axes_; }
  std::string containment_problem(const dem::Engine& engine) const override;
  void save(ArchiveWriter& out) const override;
  void load(ArchiveReader& in) override;

 private:
  std::vector<int> axes_;
  double sigma_c_, gain_, integral_steps_;
  Vec3 max_speed_;
  dem::WallMaterial material_;
  double drift_[6] = {0, 0, 0, 0, 0, 0};  // per wall (2·axis + high), outward displacement per step [m]
  // Index in the engine's wall list of the low and high wall of each axis (−1: not ours).
  int low_[3] = {-1, -1, -1}, high_[3] = {-1, -1, -1};
};

}  // namespace gh::scenario
