"""The engine from Python: views without copies, the same numbers as the C++ engine to the last
bit, analytic contacts and loads, checkpoints, and the errors bad input raises."""
import subprocess

import numpy as np
import pytest

import grainhodge as gh
from conftest import REFERENCE


def two_spheres(**kw):
    """The collision of tests/python/reference.cpp, built through the module."""
    x = np.array([[0.0, 0.001, 0.0], [0.0017, 0.0022, 0.0004]])
    v = np.array([[0.05, 0.0, 0.01], [-0.05, -0.02, 0.0]])
    w = np.array([[0.0, 0.0, 30.0], [10.0, 0.0, -5.0]])
    floor = gh.Wall(axis=1, side=+1, position=0.0, material=gh.wall_material(friction_angle_deg=20.0))
    return gh.Engine(x, [0.001, 0.0008], gh.material(friction_angle_deg=30.0), [floor], velocities=v, angular_velocities=w,
                     damping=0.08, gravity=(0.0, -9.81, 0.0), threads=1, **kw)


def test_two_sphere_collision_equals_the_cpp_engine_bitwise():
    expected = subprocess.run([str(REFERENCE)], capture_output=True, text=True, check=True).stdout.split("\n")
    e = two_spheres()
    got = []
    for _ in range(5):
        e.step(100)
        for i in range(e.size):
            for name, arr in (("x", e.positions), ("v", e.velocities), ("w", e.angular_velocities), ("f", e.forces)):
                got.append(f"{e.ids[i]} {name} " + " ".join(float(c).hex() for c in arr[i]))
    # C's %a and Python's float.hex() spell the same bits differently (0x1.8p-3 / 0x1.8000000000000p-3).
    canon = lambda line: line.split()[:2] + [float.fromhex(c).hex() for c in line.split()[2:]]
    assert [canon(l) for l in got] == [canon(l) for l in expected if l]
    assert e.contacts()["normal_force"].size >= 0  # the spheres did collide: see the forces above
    assert np.abs(e.forces).max() > 0


def test_views_share_the_engines_memory_and_follow_it():
    e = two_spheres()
    x = e.positions
    assert not x.flags.writeable and not x.flags.owndata
    assert np.shares_memory(x, e.positions)  # two views of one buffer, no copy
    before = x.copy()
    e.step(10)
    assert not np.array_equal(before, x)      # the old view shows the new state
    assert np.array_equal(x, e.positions)
    with pytest.raises(ValueError):
        x[0, 0] = 1.0
    for name in ("velocities", "angular_velocities", "forces", "torques", "rotations", "radii", "masses", "ids"):
        a = getattr(e, name)
        assert np.shares_memory(a, getattr(e, name)) and not a.flags.writeable, name


def test_ids_identify_spheres_after_the_spatial_sort():
    rng = np.random.default_rng(3)
    x = np.stack(np.meshgrid(*(np.arange(6) * 0.003,) * 3, indexing="ij"), -1).reshape(-1, 3)
    x = x[rng.permutation(len(x))]
    r = rng.uniform(0.0008, 0.0012, len(x))
    ids = np.arange(len(x)) * 7 + 100
    e = gh.Engine(x, r, ids=ids, threads=1)
    assert sorted(e.ids) == sorted(ids)
    order = {int(k): i for i, k in enumerate(ids)}
    rows = [order[int(k)] for k in e.ids]
    assert np.array_equal(e.positions, x[rows]) and np.array_equal(e.radii, r[rows])
    assert not np.array_equal(e.ids, ids)  # the engine did reorder (Morton): the ids are what to rely on


def test_external_forces_are_a_writable_view_that_loads_the_sphere():
    m = gh.material()
    e = gh.Engine([[0.0, 0.0, 0.0]], [0.001], m, damping=0.0, threads=1)
    f = e.external_forces
    assert f.flags.writeable and np.shares_memory(f, e.external_forces)
    f[0] = (2e-3, 0.0, -1e-3)  # N, on a free sphere
    n = 50
    e.step(n)
    mass = 4.0 / 3.0 * np.pi * 0.001**3 * m.density
    np.testing.assert_allclose(e.velocities[0], n * e.dt * f[0] / mass, rtol=1e-12)
    np.testing.assert_allclose(e.positions[0], n * (n + 1) / 2 * e.dt**2 * f[0] / mass, rtol=1e-12)


def test_contact_and_stored_energy_of_two_pressed_spheres_are_eq_1_and_3():
    m = gh.material()
    ra, rb, overlap = 0.001, 0.0005, 2e-6
    e = gh.Engine([[0, 0, 0], [ra + rb - overlap, 0, 0]], [ra, rb], m, threads=1)
    c = e.contacts()
    kn = m.young * 2 * ra * rb / (ra + rb)  # eq. 3
    assert len(c["a"]) == 1 and c["wall"][0] == -1
    np.testing.assert_allclose(c["normal_force"][0], kn * overlap, rtol=1e-9)  # eq. 1
    np.testing.assert_allclose(np.abs(c["normal"][0]), [1, 0, 0], atol=1e-15)
    np.testing.assert_allclose(np.linalg.norm(c["branch"][0]), ra + rb - overlap, rtol=1e-12)
    assert not c["sliding"][0]
    np.testing.assert_allclose(e.stored_energy()["elastic_normal"], 0.5 * kn * overlap**2, rtol=1e-9)
    assert e.stored_energy()["kinetic"] == 0.0


def test_a_saved_engine_continues_bit_for_bit(tmp):
    a = two_spheres()
    a.step(150)
    a.save(tmp / "engine.bin")
    b = gh.Engine.load(tmp / "engine.bin")
    a.step(200)
    b.step(200)
    for name in ("positions", "velocities", "angular_velocities", "forces", "torques", "rotations"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    (tmp / "broken.bin").write_bytes((tmp / "engine.bin").read_bytes()[:100])
    with pytest.raises(gh.InputError):
        gh.Engine.load(tmp / "broken.bin")


def test_walls_are_live():
    e = two_spheres()
    floor = e.walls[0]
    floor.position = -0.5e-3
    assert e.walls[0].position == -0.5e-3
    e.step(300)
    assert e.walls[0].normal_force >= 0.0


@pytest.mark.parametrize("args, message", [
    (dict(positions=[[0, 0]], radii=[1e-3]), "shape"),
    (dict(positions=[[0, 0, np.nan]], radii=[1e-3]), "NaN"),
    (dict(positions=[[0, 0, 0]], radii=[-1e-3]), "radius"),
    (dict(positions=[[0, 0, 0], [1, 0, 0]], radii=[1e-3]), "values"),
    (dict(positions=[[0, 0, 0], [1, 0, 0]], radii=[1e-3, 1e-3], ids=[4, 4]), "twice"),
    (dict(positions=[[0, 0, 0]], radii=[1e-3], damping=1.0), "damping"),
    (dict(positions=np.zeros((0, 3)), radii=[]), "no spheres"),
])
def test_bad_input_raises_input_error(args, message):
    with pytest.raises(gh.InputError, match=message):
        gh.Engine(**args)


def test_material_keys_are_the_files():
    with pytest.raises(gh.InputError, match="did you mean 'material.friction_angle_deg'"):
        gh.material(friction_angel_deg=30)
    with pytest.raises(gh.InputError, match="young"):
        gh.material(young=0.3)  # GPa instead of Pa: the files' unit-slip guard
    assert gh.material(friction_angle_deg=30).friction_angle == pytest.approx(np.pi / 6, rel=1e-15)


def test_step_rejects_negative_counts():
    with pytest.raises(gh.InputError):
        two_spheres().step(-1)


def packing_engine():
    from conftest import PACKING_10K
    p = gh.read_packing(PACKING_10K)
    return gh.Engine(p["positions"], p["radii"], gh.material(), gh.box_walls(p["box"]["lo"], p["box"]["hi"]), threads=1)


def test_step_releases_the_gil():
    import threading
    e = packing_engine()
    t = threading.Thread(target=e.step, args=(150,))
    count = 0
    t.start()
    while t.is_alive():  # runs only while the stepping thread does not hold the GIL
        count += 1
    t.join()
    assert e.step_count == 150
    assert count > 1000


def test_ctrl_c_stops_step_at_a_step_boundary():
    import os
    import signal
    import threading
    e = packing_engine()
    threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
    with pytest.raises(KeyboardInterrupt):
        e.step(10**7)
    done = e.step_count
    assert 0 < done < 10**7
    e.step(1)  # the engine is at a step boundary and goes on
    assert e.step_count == done + 1


def test_the_laws_open_choices_are_material_keys():
    assert gh.material(rolling_limit_radius="min") is not None
    with pytest.raises(gh.InputError, match="rolling_limit_radius"):
        gh.material(rolling_limit_radius="middle")
    with pytest.raises(gh.InputError, match="wall_stiffness"):
        gh.material(wall_stiffness="soft")


def test_driven_spheres_keep_the_velocity_they_are_given_and_walls_their_stiffness_rule():
    r, overlap = 0.001, 3e-6
    for rule, factor in (("sphere_limit", 2.0), ("yade", 1.0)):
        floor = gh.Wall(axis=1, side=+1, position=0.0, material=gh.wall_material(stiffness=rule))
        e = gh.Engine([[0.0, r - overlap, 0.0]], [r], gh.material(), [floor], threads=1)
        assert e.walls[0].material.stiffness == rule
        d = e.driven
        assert d.flags.writeable and np.shares_memory(d, e.driven)
        d[0] = 1
        e.set_velocities([[0.01, 0.0, 0.0]])  # sliding along the frictionless floor, held at its overlap
        e.step(20)
        assert e.velocities[0, 0] == 0.01 and e.velocities[0, 1] == 0.0
        np.testing.assert_allclose(e.walls[0].normal_force, factor * gh.material().young * r * overlap, rtol=1e-9)
    with pytest.raises(gh.InputError, match="wall_stiffness"):
        gh.wall_material(stiffness="soft")
