// Local damping (eq. 8), energy conservation and the energy balance on small packings.
#include <gtest/gtest.h>

#include <random>

#include "dem/engine.hpp"

using namespace gh;
using namespace gh::dem;

namespace {

// A loose random packing of n spheres in a box, with random velocities and spins.
struct GasBox {
  Spheres spheres;
  Box box;
};

GasBox random_gas(int n, unsigned seed, double speed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  GasBox st;
  st.box.lo = Vec3(0, 0, 0);
  st.box.hi = Vec3(0.012, 0.012, 0.012);
  Vec3Array x(3, n);
  Eigen::VectorXd r(n);
  int placed = 0;
  while (placed < n) {
    const double rad = 0.0004 + 0.0004 * u(rng);
    const Vec3 c(rad + u(rng) * (0.012 - 2 * rad), rad + u(rng) * (0.012 - 2 * rad), rad + u(rng) * (0.012 - 2 * rad));
    bool free = true;
    for (int j = 0; j < placed && free; ++j) free = (x.col(j) - c).norm() > r[j] + rad;
    if (!free) continue;
    x.col(placed) = c;
    r[placed] = rad;
    ++placed;
  }
  st.spheres = make_spheres(x, r, 2550.0);
  for (int i = 0; i < n; ++i) {
    st.spheres.velocity.col(i) = speed * Vec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
    st.spheres.angular_velocity.col(i) = (speed / r[i]) * Vec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
  }
  return st;
}

}  // namespace

// One step on a lone sphere with an external force: each velocity component changes by
// dt/m·(F_k − α·sgn(v_k)·|F_k|), v_k the velocity predicted at time t.
TEST(Damping, ActsOnEachComponentAsEquation8) {
  Vec3Array x = Vec3Array::Zero(3, 1);
  Eigen::VectorXd r = Eigen::VectorXd::Constant(1, 1e-3);
  Spheres s = make_spheres(x, r, 2550.0);
  s.velocity.col(0) = Vec3(1.0, -1.0, 1e-9);
  s.angular_velocity.col(0) = Vec3(-2.0, 0.0, 3.0);
  const Vec3 f(0.5, 0.5, -0.2), t(1e-9, -2e-9, 1e-9);  // small enough not to flip ω's sign in dt/2
  s.external_force.col(0) = f;
  s.external_torque.col(0) = t;
  const double m = s.mass[0], inertia = s.inertia[0];
  EngineParams p;
  p.dt = 1e-6;
  p.damping = 0.3;
  p.threads = 1;
  Engine e(s, Material{}, {}, p);
  e.step();
  // Component by component by hand: x: v>0, F>0 → F(1−α); y: v<0, F>0 → F(1+α);
  // z: v_pred = 1e-9 − 0.5·dt·0.2/m < 0, F<0 → F(1−α).
  ASSERT_LT(1e-9 - 0.5 * p.dt * 0.2 / m, 0.0);
  const Vec3 f_damped(0.5 * 0.7, 0.5 * 1.3, -0.2 * 0.7);
  const Vec3 dv = e.spheres().velocity.col(0) - Vec3(1.0, -1.0, 1e-9);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(dv[k], p.dt / m * f_damped[k], 1e-12 * std::abs(p.dt / m * f_damped[k]));
  // Rotation: x: ω<0, T>0 → T(1+α); y: ω=0 and predicted ω<0 with T<0 → T(1−α); z: ω>0,T>0 → T(1−α).
  const Vec3 t_damped(1e-9 * 1.3, -2e-9 * 0.7, 1e-9 * 0.7);
  const Vec3 dw = e.spheres().angular_velocity.col(0) - Vec3(-2.0, 0.0, 3.0);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(dw[k], p.dt / inertia * t_damped[k], 1e-12 * std::abs(p.dt / inertia * t_damped[k]));
}

// Without damping and friction (μ = 0, η = 0) the contacts are conservative springs: total
// energy is conserved within 0.1 % over 10⁵ steps.
TEST(Energy, ConservedWithoutDampingAndFriction) {
  GasBox st = random_gas(300, 11, 0.3);
  Material mat;
  mat.friction_angle = 0.0;
  mat.rolling_limit = 0.0;
  EngineParams p;
  p.damping = 0.0;
  p.threads = 1;
  p.dt = 0.1 * p_wave_time_step(st.spheres, mat);
  Engine e(st.spheres, mat, box_walls(st.box, WallMaterial{}), p);
  const double e0 = e.energy().initial;
  long collisions_seen = 0;
  for (int i = 0; i < 100000; ++i) {
    e.step();
    if (i % 100 == 0) collisions_seen += static_cast<long>(e.touching_pairs());
  }
  EXPECT_GT(collisions_seen, 20);  // the test exercised contacts
  const Energy& en = e.energy();
  EXPECT_NEAR(en.kinetic() + en.elastic(), e0, 1e-3 * e0);
  EXPECT_NEAR(en.balance_error(), 0.0, 1e-3 * e0);
}

// With friction, rolling resistance, damping and moving walls the balance
// (kinetic + elastic + dissipated = initial + work of boundaries) still closes: the slip at the
// Coulomb and moment limits is booked with the spring's mean force over the step (contact_law.hpp,
// plastic_work), which is exact for leapfrog up to terms that telescope; booked with the limit's
// force alone it left 1–2 % of this gas's energy unaccounted (contacts whose limit drops as they
// open). For each of the law's twist options (none, the paper's shared spring, a separate spring).
TEST(Energy, BalanceClosesWithFrictionRollingDampingAndMovingWalls) {
  for (int option = 0; option < 3; ++option) {
    GasBox st = random_gas(300, 5, 0.2);
    Material mat;  // the paper's μ = 18°, β = 0.7, η = 0.4
    mat.twisting = option > 0;
    if (option == 2) mat.twisting_stiffness = 0.5, mat.twisting_limit = 0.3;
    EngineParams p;
    p.damping = 0.08;
    p.threads = 1;
    p.dt = 0.2 * p_wave_time_step(st.spheres, mat);
    p.gravity = Vec3(0, -9.81, 0);
    auto walls = box_walls(st.box, WallMaterial{0.3e9, 0.3, 0.2});  // rough walls
    walls[3].velocity = -0.05;  // top plate (y+) moves down, compressing the gas
    Engine e(st.spheres, mat, walls, p);
    e.run(60000);
    const Energy& en = e.energy();
    EXPECT_GT(en.friction_dissipation, 0.0);
    EXPECT_GT(en.rolling_dissipation, 0.0);
    EXPECT_GT(en.damping_dissipation, 0.0);
    EXPECT_GT(en.boundary_work, 0.0);
    const double scale = en.initial + std::abs(en.boundary_work) + std::abs(en.gravity_work);
    EXPECT_NEAR(en.balance_error(), 0.0, 1e-3 * scale) << "twist option " << option << ": " << en.balance_error() / scale;
  }
}

// Same input and thread count → bitwise identical state.
TEST(Engine, BitwiseReproducibleForAGivenThreadCount) {
  for (int threads : {1, 2}) {
    Vec3Array result[2];
    for (int run = 0; run < 2; ++run) {
      GasBox st = random_gas(200, 3, 0.2);
      EngineParams p;
      p.threads = threads;
      Engine e(st.spheres, Material{}, box_walls(st.box, WallMaterial{}), p);
      e.run(1000);
      result[run] = e.spheres().position;
    }
    EXPECT_EQ((result[0] - result[1]).cwiseAbs().maxCoeff(), 0.0) << threads << " threads";
  }
}

// The stored energy computed from the state (what the compression test reports when the
// bookkeeping is off): two overlapping spheres, one moving and spinning, no step taken yet.
TEST(Energy, StoredEnergyOfAStateIsKineticPlusSpringEnergy) {
  const double r = 1e-3, overlap = 2e-6;
  Vec3Array x(3, 2);
  x.col(0) = Vec3(0, 0, 0);
  x.col(1) = Vec3(2 * r - overlap, 0, 0);
  Spheres s = make_spheres(x, Eigen::VectorXd::Constant(2, r), 2550.0);
  s.velocity.col(1) = Vec3(0, 0.3, -0.4);         // |v| = 0.5 m/s
  s.angular_velocity.col(0) = Vec3(0, 0, 20.0);   // rad/s
  EngineParams p;
  p.threads = 1;
  p.track_energy = false;
  const Engine e(s, Material{}, {}, p);
  const Energy en = e.stored_energy();
  const double kn = Material{}.young * 2 * r * r / (r + r);  // paper eq. 3: K_n = E_c·2R_A·R_B/(R_A + R_B)
  EXPECT_NEAR(en.elastic_normal, 0.5 * kn * overlap * overlap, 1e-12 * kn * overlap * overlap);
  EXPECT_EQ(en.elastic_shear, 0.0);  // no spring history yet
  EXPECT_NEAR(en.kinetic_translational, 0.5 * s.mass[1] * 0.25, 1e-12 * s.mass[1]);
  EXPECT_NEAR(en.kinetic_rotational, 0.5 * s.inertia[0] * 400.0, 1e-12 * s.inertia[0] * 400.0);
  EXPECT_EQ(en.dissipated(), 0.0);
}
