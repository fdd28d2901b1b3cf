// The C++ side of tests/python/test_engine.py's bitwise comparison: the same two-sphere collision
// (oblique, spinning, against a frictional floor) built with the library directly, its state after
// every 100 steps printed as hexadecimal floats (exact), one line per sphere and quantity.
#include <cstdio>

#include "dem/engine.hpp"
#include "dem/material.hpp"

int main() {
  using namespace gh;
  dem::Material m;
  m.friction_angle = 30.0 * M_PI / 180.0;
  Vec3Array x(3, 2), v(3, 2), w(3, 2);
  x.col(0) << 0.0, 0.001, 0.0;
  x.col(1) << 0.0017, 0.0022, 0.0004;
  v.col(0) << 0.05, 0.0, 0.01;
  v.col(1) << -0.05, -0.02, 0.0;
  w.col(0) << 0.0, 0.0, 30.0;
  w.col(1) << 10.0, 0.0, -5.0;
  Eigen::VectorXd r(2);
  r << 0.001, 0.0008;
  dem::Spheres s = dem::make_spheres(x, r, m.density);
  s.velocity = v;
  s.angular_velocity = w;
  s = dem::sort_spatially(s);
  dem::WallMaterial floor_material;
  floor_material.friction_angle = 20.0 * M_PI / 180.0;
  dem::Wall floor;
  floor.axis = 1, floor.side = +1, floor.position = 0.0, floor.material = floor_material;
  dem::EngineParams p;
  p.dt = 0.5 * dem::p_wave_time_step(s, m);
  p.damping = 0.08;
  p.gravity = Vec3(0.0, -9.81, 0.0);
  p.threads = 1;
  dem::Engine e(std::move(s), m, {floor}, p);
  for (int k = 0; k < 5; ++k) {
    e.run(100);
    const auto& q = e.spheres();
    for (std::size_t i = 0; i < q.size(); ++i) {
      const auto c = static_cast<Eigen::Index>(i);
      std::printf("%lld x %a %a %a\n", static_cast<long long>(q.id[i]), q.position(0, c), q.position(1, c), q.position(2, c));
      std::printf("%lld v %a %a %a\n", static_cast<long long>(q.id[i]), q.velocity(0, c), q.velocity(1, c), q.velocity(2, c));
      std::printf("%lld w %a %a %a\n", static_cast<long long>(q.id[i]), q.angular_velocity(0, c), q.angular_velocity(1, c),
                  q.angular_velocity(2, c));
      std::printf("%lld f %a %a %a\n", static_cast<long long>(q.id[i]), q.force(0, c), q.force(1, c), q.force(2, c));
    }
  }
  return 0;
}
