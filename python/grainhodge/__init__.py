"""grainhodge from Python: the DEM engine, compression tests, specimens, the Helmholtz-Hodge
decomposition and vortex-structures, with numpy arrays in and out (docs/python.md).

    import grainhodge as gh
    test = gh.CompressionTest("examples/plane_strain_small.toml", out="runs/small")
    test.run(until_strain=0.02, every=0.005, callback=lambda t: print(t.strain))
    ts = test.time_series()            # dict of numpy arrays, the columns of timeseries.csv

Units are SI (m, kg, s, Pa, rad) as in the library; keys of the TOML files keep their names (and
their `_deg` angles). Errors are InputError (ValueError), OutputError (OSError), RuntimeFailure
(RuntimeError) and Stopped (KeyboardInterrupt), with the command line's messages.
"""
import json
import math
import os
from pathlib import Path

# OpenMP's threads wait passively unless told otherwise, as with the command line (docs/performance.md,
# "Threads beside a busy process"); libgomp reads this when it is loaded, so only an OpenMP runtime
# that no module imported before grainhodge has loaded yet takes it.
if "OMP_WAIT_POLICY" not in os.environ and "GOMP_SPINCOUNT" not in os.environ:
    os.environ["OMP_WAIT_POLICY"] = "passive"

from . import _core
from ._core import (Engine, EngineState, HhdResult, InputError, Material, OutputError, RuntimeFailure, Stopped, Wall,
                    WallMaterial, box_walls, read_extrema, read_packing, read_snapshot, read_table, set_threads, threads)

__version__ = _core.__version__
__all__ = ["Engine", "EngineState", "HhdResult", "InputError", "Material", "OutputError", "RuntimeFailure", "Stopped",
           "Wall", "WallMaterial", "box_walls", "read_extrema", "read_packing", "read_snapshot", "read_table", "set_threads", "threads",
           "material", "wall_material", "to_toml", "CompressionTest", "specimen", "hhd", "vortices", "cell_maps", "analyze"]


# ---- TOML from dicts: the files' readers then check a dict exactly as they check a file ----------

def _toml_key(k):
    k = str(k)
    if k and all(c.isalnum() or c in "_-" for c in k) and k.isascii():
        return k
    return json.dumps(k)


def _toml_value(v, where):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float) or type(v).__name__.startswith(("float", "int")):  # numpy scalars too
        if type(v).__name__.startswith("int"):
            return str(int(v))
        x = float(v)
        if math.isnan(x):
            return "nan"
        if math.isinf(x):
            return "inf" if x > 0 else "-inf"
        return repr(x)  # the shortest text that reads back as exactly x
    if isinstance(v, (str, os.PathLike)):
        return json.dumps(os.fspath(v))  # a JSON string is a TOML basic string
    if isinstance(v, (list, tuple)) or type(v).__name__ == "ndarray":
        return "[" + ", ".join(_toml_value(x, where) for x in list(v)) + "]"
    raise InputError(f"{where}: a value of type {type(v).__name__} cannot go into a TOML file")


def to_toml(d):
    """The TOML text of a dict of sections ({"test": {"final_strain": 0.1}, ...}; root keys allowed)."""
    if not isinstance(d, dict):
        raise InputError(f"expected a dict of TOML sections, got {type(d).__name__}")
    lines = []

    def table(t, path):
        scalars = [(k, v) for k, v in t.items() if not isinstance(v, dict)]
        tables = [(k, v) for k, v in t.items() if isinstance(v, dict)]
        if path and (scalars or not tables):
            lines.append("[" + ".".join(_toml_key(p) for p in path) + "]")
        for k, v in scalars:
            lines.append(f"{_toml_key(k)} = {_toml_value(v, '.'.join(map(str, path + [k])))}")
        for k, v in tables:
            table(v, path + [k])

    table(d, [])
    return "\n".join(lines) + "\n"


def _config(config, what):
    """(file, text, source) for the library: a TOML file's path, or a dict turned into TOML."""
    if isinstance(config, dict):
        return None, to_toml(config), f"<{what} dict>"
    if isinstance(config, (str, os.PathLike)):
        return Path(config), "", ""
    raise InputError(f"{what}: expected a TOML file's path or a dict, got {type(config).__name__}")


# ---- materials ------------------------------------------------------------------------------------

def material(**keys):
    """The grains' Material from the keys of a [material] table (young, stiffness_ratio,
    friction_angle_deg, rolling_stiffness, rolling_limit, density, twisting): the same names,
    ranges, unit-slip checks and unknown-key suggestions as the files."""
    return _core._material_from_toml(to_toml({"material": keys}))[0]


def wall_material(young=0.3e9, stiffness_ratio=0.3, friction_angle_deg=0.0, stiffness="sphere_limit"):
    """A rigid wall's material, as the files' wall keys: K_n = 2·young·R (stiffness="sphere_limit",
    eq. 3 with R_B → ∞) or young·R ("yade"), K_s = stiffness_ratio·K_n, friction in degrees."""
    keys = {"wall_young": young, "wall_stiffness": stiffness}
    w = _core._material_from_toml(to_toml({"material": keys}))[1]
    if not (stiffness_ratio > 0 and 0 <= friction_angle_deg < 90):
        raise InputError("wall_material: stiffness_ratio must be > 0 and friction_angle_deg in [0, 90)")
    w.stiffness_ratio, w.friction_angle = float(stiffness_ratio), math.radians(friction_angle_deg)
    return w


# ---- tests as objects -----------------------------------------------------------------------------

class CompressionTest:
    """A plane strain or triaxial compression test (docs/scenario.md) that runs in pieces.

    scenario: a scenario TOML file or a dict with its sections and keys (checked as the file is:
    unknown keys are refused with the nearest known one). Relative paths in a dict are taken from
    the current folder. out: the output folder, written as by `grainhodge run` (timeseries.csv,
    snapshots/, run.log, checkpoint.bin, summary.json at the end); it must be empty unless
    force=True, or resume=True to continue from its checkpoint.
    """

    def __init__(self, scenario, out, *, threads=0, quiet=True, resume=False, force=False, allow_implausible=False):
        file, text, source = _config(scenario, "scenario")
        self._t = _core._CompressionTest(file, text, source, Path.cwd(), Path(out), int(threads), bool(quiet), bool(resume),
                                         bool(force), bool(allow_implausible))

    def run(self, until_strain=None, every=None, callback=None):
        """Runs until ε1 ≥ until_strain (default: the scenario's final strain), consolidating first
        if that is not done. callback(test) is called at the time series rows, at most once every
        `every` of ε1 (default: every row). Ctrl-C stops at the next step with a checkpoint written
        (Stopped); an exception raised by the callback stops the run and passes through.
        Returns the summary so far (peak phi, steps, ...)."""
        until = math.inf if until_strain is None else float(until_strain)
        if math.isnan(until):
            raise InputError("run: until_strain is NaN")
        if every is not None and not (float(every) > 0):
            raise InputError(f"run: every must be > 0, not {every}")
        cb = None if callback is None else (lambda: callback(self))
        self._t.run(until, 0.0 if every is None else float(every), cb)
        return self.summary()

    @property
    def finished(self):
        return self._t.finished

    @property
    def strain(self):
        """ε1 now (0 before shearing)."""
        return self._t.strain

    @property
    def engine(self):
        """The engine's state (read-only views: positions, forces, contacts(), ...)."""
        return self._t.engine

    @property
    def out(self):
        return Path(self._t.out)

    def summary(self):
        return self._t.summary()

    def time_series(self):
        """The rows of timeseries.csv so far, as a dict of numpy arrays (docs/scenario.md)."""
        return self._t.time_series()

    def snapshots(self):
        """{label: path} of the snapshots written so far ("eps_0.0150": .../snapshots/eps_0.0150.csv)."""
        folder = self.out / "snapshots"
        return {p.stem: p for p in sorted(folder.glob("eps_*.csv"), key=lambda p: float(p.stem[4:]))}

    def snapshot(self, label):
        """One snapshot's columns as arrays (read_snapshot); label as in snapshots()."""
        return read_snapshot(self.out / "snapshots" / f"{label}.csv")

    def write_checkpoint(self):
        """checkpoint.bin now; CompressionTest(..., resume=True) or `grainhodge run --resume` continue from it."""
        self._t.write_checkpoint()

    def close(self):
        """Releases the engine and the output folder's lock."""
        self._t.close()


def specimen(config, out=None, *, threads=0, quiet=True, force=False, allow_implausible=False):
    """A compacted specimen (docs/specimen.md) from a specimen TOML file or a dict of its keys.
    Returns positions, radii, box, e0 (measured), coordination, ...; with out, writes the files of
    `grainhodge specimen` there (specimen.csv, specimen.json, specimen.xdmf + .h5)."""
    file, text, source = _config(config, "specimen")
    return _core._specimen(file, text, source, None if out is None else Path(out), int(threads), bool(quiet), bool(force),
                           bool(allow_implausible))


# ---- HHD, vortices, analysis on arrays ------------------------------------------------------------

def hhd(points, increments, **options):
    """The Helmholtz-Hodge decomposition of nodal increments (N × 3, or N × 2 in 2D) at points
    (N × 3 / N × 2, metres) on their Delaunay mesh with virtual padding nodes (docs/hhd.md).
    Options are the names of `grainhodge hhd`'s options with '_' for '-': virtual (False:
    --no-virtual), virtual_distance, virtual_spacing, virtual_radius, virtual_jitter, padding_mesh,
    mesh, hull_sliver_quality, field, local_sigma, null, null_seed, null_tolerance, solver,
    tolerance, vector_boundary, curl_curl, and radii (N, for mesh='regular' and field='local').
    Returns an HhdResult: points, virtual, cells, u, v, xi, grad_u, curl_v, h, volume, true_cell,
    null_potential (views), summary(), write(out)."""
    return _core._hhd(points, increments, options)


def vortices(source, **options):
    """Vortex-structures (docs/vortices.md) of an HhdResult or of an HHD folder written by
    `grainhodge hhd`. Options as `grainhodge vortices`: sections ('paper' or a count), depths,
    spacing, persistence, threshold, null_false, size_radius, face_inset, line_sections,
    link_distance; cells ('specimen' (default), 'true' or 'all': the cells of an HhdResult that are
    sampled, as `hhd --cells`); out (a folder: also write extrema.csv, lines.csv, maps, summary).
    Returns extrema (arrays of extrema.csv's columns), lines (kind, points), maps, summary."""
    return _core._vortices(source, options)


def cell_maps(centres, radii, box, *, rotations=None, contacts=None, cell_size, cell_step, slice_thickness,
              slice_centre=None, clip_to_material=True):
    """The paper's averaging-cell maps (docs/analysis.md) of any sphere data: void ratio, mean
    |rotation| [rad] and coordination on a grid of cells (x, y; arrays indexed [j, i] = [y, x])
    of the slice of thickness slice_thickness [m] normal to z. box: (lo, hi) or {"lo":, "hi":}."""
    lo, hi = (box["lo"], box["hi"]) if isinstance(box, dict) else box
    return _core._cell_maps(centres, radii, [float(x) for x in lo], [float(x) for x in hi], rotations, contacts,
                            float(cell_size), float(cell_step), float(slice_thickness),
                            None if slice_centre is None else float(slice_centre), bool(clip_to_material))


def analyze(run_dir, out=None, **options):
    """`grainhodge analyze` on a run folder: maps, shear zone, coordination, precursor into out
    (default RUN_DIR/analysis). Options: d50, cell_size, cell_step, slice_thickness, slice_centre,
    clip_to_material, strain_mesh, vortices (the folder of <label>/extrema.csv). Returns the summary."""
    run_dir = Path(run_dir)
    return _core._analyze(run_dir, run_dir / "analysis" if out is None else Path(out), options)
