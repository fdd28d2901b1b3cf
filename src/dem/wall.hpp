#pragma once
// Rigid planar walls normal to a coordinate axis (plates, front/rear walls, servo walls).
#include "core/geometry.hpp"
#include "dem/material.hpp"

namespace gh::dem {

struct Wall {
  enum class Control {
    Velocity,  // moves at `velocity` (0: fixed)
    Force,     // servo: moves so that the force it receives approaches `target_force`
  };
  int axis = 0;            // 0: x, 1: y, 2: z
  int side = +1;           // +1: spheres lie on the positive side (outward normal of the wall is −e_axis)
  double position = 0.0;   // plane coordinate along `axis` [m]
  double velocity = 0.0;   // along +e_axis [m/s]
  Control control = Control::Velocity;
  WallMaterial material;

  // Servo (Control::Force). Each step the wall moves by gain·(F − F_target)/K, where F is the
  // normal force the spheres push it with (positive in compression), K the summed normal
  // stiffness of its contacts, and the speed is capped at `max_speed` so the wall cannot inject
  // kinetic energy faster than a quasi-static test allows.
  double target_force = 0.0;  // [N], compressive positive
  double servo_gain = 0.5;    // fraction of the stiffness-predicted correction applied per step
  double max_speed = 0.0;     // [m/s]

  // Recorded by the engine at each step.
  Vec3 force = Vec3::Zero();  // force the spheres exert on the wall [N]
  Vec3 moment = Vec3::Zero(); // their moment about the origin, Σ x_contact × f [N m]
  double normal_force = 0.0;  // its compressive normal component (≥ 0 unless spheres pull) [N]
  double stiffness = 0.0;     // Σ K_n of the touching spheres [N/m]
  double work = 0.0;          // work done by the wall on the spheres since the start [J]

  Vec3 normal() const {  // unit normal pointing into the specimen
    Vec3 n = Vec3::Zero();
    n[axis] = side;
    return n;
  }
};

}  // namespace gh::dem

#include <vector>

namespace gh::dem {

// The six walls of a box, in the order x−, x+, y−, y+, z−, z+ (index 2·axis + (0 low, 1 high)),
// all fixed, facing inwards.
std::vector<Wall> box_walls(const Box& box, const WallMaterial& material);

}  // namespace gh::dem
