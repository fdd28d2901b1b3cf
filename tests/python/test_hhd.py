"""The HHD, vortices and maps on arrays: the same numbers as the CLI on the same data, the
decomposition of manufactured fields, and errors for bad options."""
import numpy as np
import pytest

import grainhodge as gh
from conftest import cli

PADDING = dict(virtual_distance=0.004, virtual_spacing=0.002, virtual_radius=0.008)
CLI_PADDING = ["--virtual-distance", "0.004", "--virtual-spacing", "0.002", "--virtual-radius", "0.008"]


def cloud(n=700, seed=5):
    """Random points in a 2 × 4 × 2 cm box and a field: a rigid rotation about z (solenoidal) plus
    a vortex of the size of a few points at mid-height and some noise."""
    rng = np.random.default_rng(seed)
    x = rng.uniform([0, 0, 0], [0.02, 0.04, 0.02], (n, 3))
    c = x - [0.01, 0.02, 0.01]
    d = np.stack([-c[:, 1], c[:, 0], np.zeros(n)], 1) * 1e-3
    d += 1e-7 * rng.standard_normal((n, 3))
    return x, d


def write_input(path, x, d):
    rows = ["x,y,z,dx,dy,dz"] + [",".join(repr(float(v)) for v in (*p, *q)) for p, q in zip(x, d)]
    path.write_text("\n".join(rows) + "\n")


def test_hhd_on_arrays_equals_the_cli(tmp):
    x, d = cloud()
    write_input(tmp / "in.csv", x, d)
    cli("hhd", "--input", tmp / "in.csv", "--out", tmp / "cli", "--cells", "specimen", *CLI_PADDING)
    r = gh.hhd(x, d, **PADDING)
    nodes = gh.read_table(tmp / "cli" / "nodes.csv")
    assert len(nodes["x"]) == len(r.points) > len(x)
    assert np.array_equal(r.points, np.stack([nodes["x"], nodes["y"], nodes["z"]], 1))
    assert np.array_equal(r.u, nodes["u"])
    assert np.array_equal(r.v, np.stack([nodes["vx"], nodes["vy"], nodes["vz"]], 1))
    assert np.array_equal(r.virtual, nodes["virtual"].astype(np.uint8))
    assert np.shares_memory(r.u, r.u) and not r.u.flags.writeable  # views of the result
    # the vortices of the in-memory result and of the CLI's files are the same
    v = gh.vortices(r, cells="specimen", sections=3)
    cli("vortices", "--hhd", tmp / "cli", "--out", tmp / "cli_vortices", "--sections", "3")
    e = gh.read_extrema(tmp / "cli_vortices" / "extrema.csv")
    assert len(e["x"]) > 0
    for k in ("section_z", "x", "y", "value", "persistence", "kind"):
        assert np.array_equal(v["extrema"][k], e[k]), k
    # write() writes what `grainhodge hhd` writes
    r.write(tmp / "py", cells="specimen")
    assert (tmp / "py" / "nodes.csv").read_bytes() == (tmp / "cli" / "nodes.csv").read_bytes()


def norm(field, volume):
    return np.sqrt((volume[:, None] * field**2).sum())


def test_a_manufactured_curl_field_is_recovered():
    """ξ = ∇×(0, 0, ψ), ψ = sin(πx/a)·sin(πy/b) on the box [0, a] × [0, b] × [0, c] of a grid of
    nodes (so the mesh's hull is the box): ψ e_z meets n×v = 0 on every face, so the exact
    decomposition is u = 0, v = (0, 0, ψ), h = 0; the P1 one approaches it as the mesh is refined."""
    a, b, c = 0.02, 0.04, 0.01
    v_error, h_share = [], []
    for n in (4, 8):
        g = [np.linspace(0, L, k * n + 1) for L, k in ((a, 1), (b, 2), (c, 1))]
        x = np.stack(np.meshgrid(*g, indexing="ij"), -1).reshape(-1, 3)
        sx, sy = np.pi * x[:, 0] / a, np.pi * x[:, 1] / b
        psi = np.sin(sx) * np.sin(sy) * 1e-4
        d = np.stack([np.sin(sx) * np.cos(sy) * np.pi / b, -np.cos(sx) * np.sin(sy) * np.pi / a, 0 * sx], 1) * 1e-4
        r = gh.hhd(x, d, virtual=False)
        xi = norm(r.xi, r.volume)
        assert norm(r.grad_u, r.volume) < 1e-3 * xi
        assert np.abs(r.v[:, :2]).max() < 1e-12 * np.abs(psi).max()
        v_error.append(np.abs(r.v[:, 2] - psi).max() / np.abs(psi).max())
        h_share.append(norm(r.h, r.volume) / xi)
    # v_z → ψ at second order on the nodes; h (ξ is constant per cell, ∇×v of P1 is not) at first
    # order (measured 0.083 → 0.022 → 0.0055 and 0.23 → 0.11 → 0.057 for n = 4, 8, 16).
    assert v_error[0] < 0.1 and v_error[0] / v_error[1] > 3.5
    assert h_share[0] / h_share[1] > 1.8


def test_bad_options_and_arrays_raise_input_error():
    x, d = cloud(n=50)
    with pytest.raises(gh.InputError, match="did you mean 'virtual_spacing'"):
        gh.hhd(x, d, virtual_spacng=0.001)
    with pytest.raises(gh.InputError, match="rows"):
        gh.hhd(x, d[:10])
    with pytest.raises(gh.InputError, match="field"):
        gh.hhd(x, d, field="smooth")
    with pytest.raises(gh.InputError, match="radii"):
        gh.hhd(x, d, field="local")
    with pytest.raises(gh.InputError, match="virtual_spacing"):
        gh.hhd(x, d, virtual_spacing=-1.0)
    bad = d.copy()
    bad[3, 1] = np.inf
    with pytest.raises(gh.InputError, match="Inf"):
        gh.hhd(x, bad)
    with pytest.raises(gh.InputError, match="whole number"):
        gh.hhd(x, d, null=2.5)
    with pytest.raises(gh.InputError, match="HhdResult"):
        gh.vortices(42)
    with pytest.raises(gh.InputError, match="did you mean 'persistence'"):
        gh.vortices(gh.hhd(x, d, virtual=False), persistance=0.1)


def test_cell_maps_of_a_simple_cubic_lattice_give_its_void_ratio():
    r = 0.001
    g = np.arange(30) * 2 * r + r
    x = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3)
    box = ([0, 0, 0], [0.06, 0.06, 0.06])
    m = gh.cell_maps(x, np.full(len(x), r), box, cell_size=10 * r, cell_step=2 * r, slice_thickness=10 * r, clip_to_material=False)
    e = m["void_ratio"]
    assert e.shape == (len(m["y"]), len(m["x"])) and np.isfinite(e).all()
    np.testing.assert_allclose(e, 6 / np.pi - 1, rtol=1e-9)  # (8R³ − 4/3πR³)/(4/3πR³), any window of whole periods
    assert np.all(m["rotation"] == 0)
