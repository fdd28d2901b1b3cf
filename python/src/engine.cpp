// The DEM engine from Python: materials, walls, an Engine built from arrays, numpy views of its
// state, its contacts and energies, checkpoints (docs/python.md, "Engine").
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <chrono>
#include <set>
#include <utility>

#include "bind.hpp"
#include "core/archive.hpp"
#include "core/config.hpp"
#include "core/error.hpp"
#include "core/schema.hpp"
#include "dem/checkpoint.hpp"
#include "dem/engine.hpp"
#include "dem/material_config.hpp"

namespace gh::python {

namespace {

// The [material] table of a specimen or scenario file, read by the same schema (keys, ranges,
// unknown-key suggestions, unit-slip guards); `text` is that table as TOML.
std::pair<dem::Material, dem::WallMaterial> material_from_toml(const std::string& text) {
  Config cfg = Config::parse(text, "material");
  dem::Material m;
  dem::WallMaterial w;
  schema::Reader r(cfg, "material");
  r.section("material", [&] { dem::material_fields(r, m, w); });
  cfg.finish();
  Guards g(GuardLimits{});
  dem::check_material_plausible(g, m, w);
  g.finish("material");
  return {m, w};
}

py::dict energy_dict(const dem::Energy& e) {
  py::dict d;
  d["kinetic_translational"] = e.kinetic_translational;
  d["kinetic_rotational"] = e.kinetic_rotational;
  d["elastic_normal"] = e.elastic_normal;
  d["elastic_shear"] = e.elastic_shear;
  d["elastic_rolling"] = e.elastic_rolling;
  d["friction_dissipation"] = e.friction_dissipation;
  d["rolling_dissipation"] = e.rolling_dissipation;
  d["damping_dissipation"] = e.damping_dissipation;
  d["opening_loss"] = e.opening_loss;
  d["boundary_work"] = e.boundary_work;
  d["gravity_work"] = e.gravity_work;
  d["initial"] = e.initial;
  d["kinetic"] = e.kinetic();
  d["elastic"] = e.elastic();
  d["dissipated"] = e.dissipated();
  d["balance_error"] = e.balance_error();
  return d;
}

// Every touching contact as arrays (copies: computed now from the current overlaps).
py::dict contacts_dict(const dem::Engine& e) {
  const dem::Spheres& s = e.spheres();
  const std::vector<dem::ContactForce> c = e.contact_forces();
  const auto n = static_cast<Eigen::Index>(c.size());
  Eigen::Matrix<std::int64_t, Eigen::Dynamic, 1> a(n), b(n), wall(n);
  Eigen::Matrix<bool, Eigen::Dynamic, 1> sliding(n);
  Eigen::VectorXd fn(n);
  Vec3Array normal(3, n), shear(3, n), force(3, n), moment(3, n), point(3, n), branch(3, n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const dem::ContactForce& x = c[static_cast<std::size_t>(k)];
    a(k) = s.id[static_cast<std::size_t>(x.a)];
    b(k) = x.wall() ? -1 : s.id[static_cast<std::size_t>(x.b)];
    wall(k) = x.wall() ? -1 - x.b : -1;
    fn(k) = x.force.dot(x.normal);
    normal.col(k) = x.normal;
    force.col(k) = x.force;
    shear.col(k) = x.force - fn(k) * x.normal;
    moment.col(k) = x.moment;
    point.col(k) = x.point;
    branch.col(k) = x.wall() ? Vec3(x.point - s.position.col(x.a)) : Vec3(s.position.col(x.b) - s.position.col(x.a));
    sliding(k) = x.sliding;
  }
  py::dict d;
  d["a"] = vector_copy(a);
  d["b"] = vector_copy(b);
  d["wall"] = vector_copy(wall);
  d["normal_force"] = vector_copy(fn);
  d["normal"] = rows_copy(normal);
  d["shear_force"] = rows_copy(shear);
  d["force"] = rows_copy(force);
  d["moment"] = rows_copy(moment);
  d["point"] = rows_copy(point);
  d["branch"] = rows_copy(branch);
  d["sliding"] = vector_copy(sliding);
  return d;
}

// The read-only views and on-demand values of an engine, for gh.Engine and for the engine of a
// running compression test (gh.EngineState). `get(self)` gives the engine of a Python object.
template <class Class, class Get>
void add_state(Class& cls, Get get) {
  auto view3 = [get](Vec3Array dem::Spheres::*member) {
    return [get, member](py::object self) { return rows_view(get(self).spheres().*member, self); };
  };
  cls.def_property_readonly("positions", view3(&dem::Spheres::position), "x [m], N × 3 (view)")
      .def_property_readonly("velocities", view3(&dem::Spheres::velocity), "v [m/s] at t − dt/2 (leapfrog), N × 3 (view)")
      .def_property_readonly("angular_velocities", view3(&dem::Spheres::angular_velocity), "ω [rad/s] at t − dt/2, N × 3 (view)")
      .def_property_readonly("forces", view3(&dem::Spheres::force), "net contact + wall force of the last step, before damping [N] (view)")
      .def_property_readonly("torques", view3(&dem::Spheres::torque), "net moment of the last step [N m] (view)")
      .def_property_readonly("rotations", view3(&dem::Spheres::rotation), "cumulative rotation vector Σ ω·dt since the reference state [rad] (view)")
      .def_property_readonly("reference_positions", view3(&dem::Spheres::reference_position), "positions at the reference state [m] (view)")
      .def_property_readonly("radii", [get](py::object self) {
        const auto& r = get(self).spheres().radius;
        return vector_view(r.data(), r.size(), self);
      }, "R [m] (view)")
      .def_property_readonly("masses", [get](py::object self) {
        const auto& r = get(self).spheres().mass;
        return vector_view(r.data(), r.size(), self);
      }, "m [kg] (view)")
      .def_property_readonly("ids", [get](py::object self) {
        const auto& id = get(self).spheres().id;
        return vector_view(id.data(), static_cast<Eigen::Index>(id.size()), self);
      }, "each sphere's identity (its input row unless given); the arrays are in the engine's order (view)")
      .def_property_readonly("size", [get](py::object self) { return get(self).spheres().size(); })
      .def_property_readonly("time", [get](py::object self) { return get(self).time(); }, "[s]")
      .def_property_readonly("step_count", [get](py::object self) { return get(self).step_count(); })
      .def_property_readonly("dt", [get](py::object self) { return get(self).params().dt; }, "time step [s]")
      .def_property_readonly("threads", [get](py::object self) { return get(self).threads(); })
      .def("contacts", [get](py::object self) { return contacts_dict(get(self)); },
           "every touching contact: ids a, b (b = -1 and wall = its index for a wall contact), normal_force [N], "
           "normal (a → b), shear_force, force (on b), moment (on b), point, branch (x_b − x_a; wall: point − x_a) "
           "[N, N m, m], sliding (|F_s| within 0.1 % of the Coulomb limit)")
      .def("stored_energy", [get](py::object self) { return energy_dict(get(self).stored_energy()); },
           "kinetic and elastic energy of the current state [J]")
      .def("energy", [get](py::object self) { return energy_dict(get(self).energy()); },
           "the energy bookkeeping since the start or reset_energy() [J] (track_energy=True)")
      .def("contacts_per_sphere", [get](py::object self) {
        const std::vector<int> c = get(self).contacts_per_sphere();
        return py::array_t<int>(static_cast<py::ssize_t>(c.size()), c.data());
      })
      .def("unbalanced_force_ratio", [get](py::object self) { return get(self).unbalanced_force_ratio(); },
           "mean |net force| over mean |contact force| (YADE's unbalancedForce)");
}

// Checks the arrays and builds the spheres; ids default to the row numbers.
dem::Spheres spheres_from(const py::handle& positions, const py::handle& radii, const py::handle& ids, const py::handle& velocities,
                          const py::handle& angular_velocities, double density, bool sort) {
  const Eigen::MatrixXd x = matrix_from_rows(positions, 3, "positions");
  const Eigen::VectorXd r = vector_from(radii, "radii", x.cols());
  if (x.cols() == 0) throw InputError("positions: no spheres");
  for (Eigen::Index i = 0; i < r.size(); ++i)
    if (!(r(i) > 0)) throw InputError("radii: sphere " + std::to_string(i) + " has radius " + std::to_string(r(i)) + " (must be > 0)");
  dem::Spheres s = dem::make_spheres(x, r, density);
  if (!velocities.is_none()) s.velocity = matrix_from_rows(velocities, 3, "velocities", x.cols());
  if (!angular_velocities.is_none()) s.angular_velocity = matrix_from_rows(angular_velocities, 3, "angular_velocities", x.cols());
  if (!ids.is_none()) {
    const py::array_t<std::int64_t, py::array::c_style | py::array::forcecast> id(py::array::ensure(ids));
    if (!id || id.ndim() != 1 || id.shape(0) != x.cols())
      throw InputError("ids: expected " + std::to_string(x.cols()) + " integers, one per sphere");
    std::set<std::int64_t> seen;
    for (py::ssize_t i = 0; i < id.shape(0); ++i) {
      if (!seen.insert(id.at(i)).second) throw InputError("ids: " + std::to_string(id.at(i)) + " is given twice");
      s.id[static_cast<std::size_t>(i)] = id.at(i);
    }
  }
  return sort ? dem::sort_spatially(s) : s;
}

// step(n) releases the GIL and looks for Ctrl-C (and other Python signals) every 50 ms between
// steps: KeyboardInterrupt leaves the engine at a step boundary, as consistent as after step(k).
void step_engine(dem::Engine& e, long n) {
  if (n < 0) throw InputError("step: n must be >= 0, not " + std::to_string(n));
  using Clock = std::chrono::steady_clock;
  py::gil_scoped_release release;
  auto last = Clock::now();
  for (long i = 0; i < n; ++i) {
    e.step();
    if (i + 1 < n && Clock::now() - last > std::chrono::milliseconds(50)) {
      last = Clock::now();
      py::gil_scoped_acquire acquire;
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    }
  }
}

}  // namespace

void register_engine(py::module_& m) {
  py::class_<dem::Material>(m, "Material", "the grains' contact law constants (SI units, angles in rad); build with gh.material()")
      .def(py::init<>())
      .def_readwrite("young", &dem::Material::young, "E_c [Pa]")
      .def_readwrite("stiffness_ratio", &dem::Material::stiffness_ratio, "ν_c = K_s/K_n")
      .def_readwrite("friction_angle", &dem::Material::friction_angle, "μ [rad]")
      .def_readwrite("rolling_stiffness", &dem::Material::rolling_stiffness, "β")
      .def_readwrite("rolling_limit", &dem::Material::rolling_limit, "η")
      .def_readwrite("density", &dem::Material::density, "ρ [kg/m³]")
      .def_readwrite("twisting", &dem::Material::twisting)
      .def_readwrite("twisting_stiffness", &dem::Material::twisting_stiffness, "α_tw of a separate twisting spring (0: the paper's one spring)")
      .def_readwrite("twisting_limit", &dem::Material::twisting_limit, "η_tw of a separate twisting spring")
      .def("__repr__", [](const dem::Material& x) {
        return "Material(young=" + std::to_string(x.young) + ", friction_angle=" + std::to_string(x.friction_angle) + " rad, ...)";
      });
  py::class_<dem::WallMaterial>(m, "WallMaterial", "a rigid wall's constants (K_n = 2·E_c·R)")
      .def(py::init<>())
      .def_readwrite("young", &dem::WallMaterial::young, "E_c [Pa]")
      .def_readwrite("stiffness_ratio", &dem::WallMaterial::stiffness_ratio)
      .def_readwrite("friction_angle", &dem::WallMaterial::friction_angle, "[rad]")
      .def_property_readonly("stiffness", [](const dem::WallMaterial& w) {
        return std::string(w.stiffness == dem::WallStiffness::yade ? "yade" : "sphere_limit");
      }, "K_n rule: sphere_limit (2·E_c·R) or yade (E_c·R)");
  m.def("_material_from_toml", &material_from_toml, py::arg("text"));

  py::class_<dem::Wall> wall(m, "Wall", "a rigid plane normal to axis 0 (x), 1 (y) or 2 (z)");
  py::enum_<dem::Wall::Control>(wall, "Control")
      .value("velocity", dem::Wall::Control::Velocity)
      .value("force", dem::Wall::Control::Force);
  wall.def(py::init([](int axis, int side, double position, double velocity, const dem::WallMaterial& material) {
             if (axis < 0 || axis > 2) throw InputError("Wall: axis must be 0, 1 or 2, not " + std::to_string(axis));
             if (side != 1 && side != -1) throw InputError("Wall: side must be +1 (spheres above) or -1, not " + std::to_string(side));
             dem::Wall w;
             w.axis = axis, w.side = side, w.position = position, w.velocity = velocity, w.material = material;
             return w;
           }),
           py::arg("axis"), py::arg("side"), py::arg("position"), py::arg("velocity") = 0.0,
           py::arg("material") = dem::WallMaterial{})
      .def_readonly("axis", &dem::Wall::axis)
      .def_readonly("side", &dem::Wall::side)
      .def_readwrite("position", &dem::Wall::position, "[m]")
      .def_readwrite("velocity", &dem::Wall::velocity, "along +e_axis [m/s]")
      .def_readwrite("control", &dem::Wall::control)
      .def_readwrite("target_force", &dem::Wall::target_force, "servo target [N], compressive positive")
      .def_readwrite("servo_gain", &dem::Wall::servo_gain)
      .def_readwrite("max_speed", &dem::Wall::max_speed, "[m/s]")
      .def_readwrite("material", &dem::Wall::material)
      .def_property_readonly("force", [](const dem::Wall& w) { return std::array<double, 3>{w.force[0], w.force[1], w.force[2]}; },
                             "force of the spheres on the wall in the last step [N]")
      .def_readonly("normal_force", &dem::Wall::normal_force, "its compressive normal component [N]")
      .def_readonly("stiffness", &dem::Wall::stiffness, "Σ K_n of its contacts [N/m]")
      .def_readonly("work", &dem::Wall::work, "work done on the spheres [J]");
  m.def("box_walls", [](std::array<double, 3> lo, std::array<double, 3> hi, const dem::WallMaterial& material) {
    Box b;
    for (int a = 0; a < 3; ++a) b.lo[a] = lo[static_cast<std::size_t>(a)], b.hi[a] = hi[static_cast<std::size_t>(a)];
    for (int a = 0; a < 3; ++a)
      if (!(b.hi[a] > b.lo[a])) throw InputError("box_walls: hi must exceed lo along every axis");
    return dem::box_walls(b, material);
  }, py::arg("lo"), py::arg("hi"), py::arg("material") = dem::WallMaterial{},
     "the six fixed walls of a box, x−, x+, y−, y+, z−, z+, facing inwards");

  py::class_<dem::Engine> engine(m, "Engine", "the DEM engine (docs/python.md)");
  engine
      .def(py::init([](const py::handle& positions, const py::handle& radii, const dem::Material& material,
                       std::vector<dem::Wall> walls, const py::handle& ids, const py::handle& velocities,
                       const py::handle& angular_velocities, double dt, double damping,
                       std::array<double, 3> gravity, double skin, bool track_energy, int threads, bool sort, bool planar) {
             if (!(damping >= 0 && damping < 1)) throw InputError("damping must lie in [0, 1), not " + std::to_string(damping));
             if (!(dt >= 0)) throw InputError("dt must be >= 0 (0: half the P-wave time step), not " + std::to_string(dt));
             if (!(skin >= 0)) throw InputError("skin must be >= 0, not " + std::to_string(skin));
             if (threads < 0) throw InputError("threads must be >= 0 (0: the default), not " + std::to_string(threads));
             dem::Spheres s = spheres_from(positions, radii, ids, velocities, angular_velocities, material.density, sort);
             dem::EngineParams p;
             p.dt = dt > 0 ? dt : 0.5 * dem::p_wave_time_step(s, material);
             p.damping = damping;
             p.gravity = Vec3(gravity[0], gravity[1], gravity[2]);
             p.skin = skin;
             p.track_energy = track_energy;
             p.threads = threads;
             p.planar = planar;
             return std::make_unique<dem::Engine>(std::move(s), material, std::move(walls), p);
           }),
           py::arg("positions"), py::arg("radii"), py::arg("material") = dem::Material{}, py::arg("walls") = std::vector<dem::Wall>{},
           py::kw_only(), py::arg("ids") = py::none(), py::arg("velocities") = py::none(),
           py::arg("angular_velocities") = py::none(), py::arg("dt") = 0.0, py::arg("damping") = 0.08,
           py::arg("gravity") = std::array<double, 3>{0, 0, 0}, py::arg("skin") = 0.0, py::arg("track_energy") = true,
           py::arg("threads") = 0, py::arg("sort") = true, py::arg("planar") = false)
      .def("step", &step_engine, py::arg("n") = 1, "n time steps (the GIL is released; Ctrl-C stops at a step boundary)")
      .def_property_readonly("external_forces", [](py::object self) {
        return rows_view(self.cast<dem::Engine&>().spheres_mutable().external_force, self, true);
      }, "loads applied every step until changed [N], N × 3 (writable view)")
      .def_property_readonly("external_torques", [](py::object self) {
        return rows_view(self.cast<dem::Engine&>().spheres_mutable().external_torque, self, true);
      }, "[N m], N × 3 (writable view)")
      .def_property_readonly("driven", [](py::object self) {
        auto& d = self.cast<dem::Engine&>().spheres_mutable().driven;
        return vector_view(d.data(), static_cast<Eigen::Index>(d.size()), self, true);
      }, "1 for a kinematically driven sphere: forces do not change its velocity and spin, which you set "
         "(set_velocities); writable view (uint8)")
      .def("set_velocities", [](dem::Engine& e, const py::handle& v) {
        e.spheres_mutable().velocity = matrix_from_rows(v, 3, "velocities", static_cast<Eigen::Index>(e.spheres().size()));
      }, py::arg("velocities"), "v [m/s] of every sphere, in the engine's order (N × 3, copied in)")
      .def("set_angular_velocities", [](dem::Engine& e, const py::handle& w) {
        e.spheres_mutable().angular_velocity = matrix_from_rows(w, 3, "angular_velocities", static_cast<Eigen::Index>(e.spheres().size()));
      }, py::arg("angular_velocities"), "ω [rad/s] of every sphere, in the engine's order (N × 3, copied in)")
      .def_property_readonly("walls", [](py::object self) {
        auto& w = self.cast<dem::Engine&>().walls();
        py::list out;
        for (auto& x : w) out.append(py::cast(&x, py::return_value_policy::reference_internal, self));
        return out;
      }, "the walls (live: changing one changes the engine's)")
      .def_property("material", &dem::Engine::material, &dem::Engine::set_material)
      .def("reset_reference", [](dem::Engine& e) { e.spheres_mutable().reset_reference(); },
           "the current positions become the reference of displacements; cumulative rotations restart at 0")
      .def("reset_energy", &dem::Engine::reset_energy)
      .def("save", [](const dem::Engine& e, const std::filesystem::path& path) {
        ArchiveWriter w;
        dem::save_engine(e, w);
        write_archive_file(path, "grainhodge-engine", 1, w);
      }, py::arg("path"), "the complete state (written to a temporary, then renamed)")
      .def_static("load", [](const std::filesystem::path& path, int threads) {
        ArchiveReader r = read_archive_file(path, "grainhodge-engine", 1);
        auto e = std::make_unique<dem::Engine>(dem::load_engine(r, threads));
        r.expect_end();
        return e;
      }, py::arg("path"), py::arg("threads") = 0,
         "an engine saved by save(); with the saved thread count (threads=0) it continues bit for bit");
  add_state(engine, [](py::handle self) -> const dem::Engine& { return self.cast<const dem::Engine&>(); });

  // The engine of a running compression test: the same views, nothing that changes it.
  py::class_<EngineState> state(m, "EngineState", "read-only state of the engine inside a CompressionTest");
  auto engine_of = [](py::handle self) -> const dem::Engine& { return *self.cast<const EngineState&>().engine; };
  add_state(state, engine_of);
  // The test's own loads (the membrane's pressure, held between its updates): seen, not changed.
  state.def_property_readonly("external_forces", [engine_of](py::object self) { return rows_view(engine_of(self).spheres().external_force, self); },
                              "the scenario's loads on the spheres (the membrane's pressure) [N], N × 3 (read-only view)");
}

}  // namespace gh::python
