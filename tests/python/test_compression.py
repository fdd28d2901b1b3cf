"""Compression tests and specimens from Python: a dict gives the same test as the CLI's file, to
the last bit, also when run in pieces, stopped by Ctrl-C and resumed; dicts are checked as files."""
import os
import signal

import numpy as np
import pytest

import grainhodge as gh
from conftest import PACKING_10K, cli


def scenario(final_strain=0.004):
    """A small membrane test (about 250 spheres cut from the 10k packing), fast loading."""
    return {
        "specimen": {"packing": str(PACKING_10K), "sub_box": [0.0, 0.0, 0.0, 0.0135, 0.027, 0.009]},
        "test": {"strain_rate": 20.0, "final_strain": final_strain},
        "consolidation": {"frictionless": False, "stress_tolerance": 0.05, "unbalanced": 0.05},
        "output": {"interval_strain": 0.0005, "snapshot_strains": [0.0, 0.002, final_strain], "snapshot_interval": 0.0,
                   "increment_window": 0.001, "increment_steps": [1, 10], "checkpoint_seconds": 0.0},
    }


def cli_run(tmp, sc):
    (tmp / "s.toml").write_text(gh.to_toml(sc))
    cli("run", tmp / "s.toml", "--out", tmp / "cli")
    return tmp / "cli"


def same_outputs(a, b):
    names = ["timeseries.csv"] + sorted(p.name for p in (a / "snapshots").glob("eps_*.csv"))
    assert len(names) == 4
    for name in names:
        pa = a / name if name == "timeseries.csv" else a / "snapshots" / name
        pb = b / name if name == "timeseries.csv" else b / "snapshots" / name
        assert pa.read_bytes() == pb.read_bytes(), name


def test_a_dict_runs_the_clis_test_bitwise_also_in_pieces(tmp):
    sc = scenario()
    ref = cli_run(tmp, sc)
    whole = gh.CompressionTest(sc, tmp / "whole", threads=1)
    s = whole.run()
    assert whole.finished and s["final_strain"] >= 0.004 and s["spheres"] > 100
    same_outputs(ref, tmp / "whole")
    pieces = gh.CompressionTest(sc, tmp / "pieces", threads=1)
    seen = []
    pieces.run(until_strain=0.0013, every=0.001, callback=lambda t: seen.append((t.strain, t.engine.positions.copy())))
    assert not pieces.finished and 0.0013 <= pieces.strain < 0.002
    pieces.run(until_strain=0.003)
    pieces.run()
    same_outputs(ref, tmp / "pieces")
    # the callback ran at ε1 = 0 and then once per 0.001 of strain, with the live state
    assert [round(e, 4) for e, _ in seen][:2] == [0.0, 0.001]
    assert all(x.shape == (s["spheres"], 3) for _, x in seen)
    ts = pieces.time_series()
    header = (ref / "timeseries.csv").read_text().splitlines()
    header = next(l for l in header if not l.startswith("#")).split(",")
    assert [k for k in ts if not k.startswith("#")] == header
    csv = gh.read_table(ref / "timeseries.csv")
    for k in header:
        assert np.array_equal(ts[k], csv[k]), k
    snap = pieces.snapshot("eps_0.0020")
    assert snap["#eps1"] >= 0.002 and len(snap["x"]) == s["spheres"] and "dx_1" in snap


def test_ctrl_c_stops_at_a_step_with_a_checkpoint_and_resume_continues_bitwise(tmp):
    sc = scenario()
    ref = cli_run(tmp, sc)
    t = gh.CompressionTest(sc, tmp / "stopped", threads=1)

    def interrupt(test):
        if test.strain >= 0.0015:
            os.kill(os.getpid(), signal.SIGINT)  # what Ctrl-C sends

    with pytest.raises(gh.Stopped, match="SIGINT"):
        t.run(every=0.0005, callback=interrupt)
    assert issubclass(gh.Stopped, KeyboardInterrupt)
    assert (tmp / "stopped" / "checkpoint.bin").exists() and not t.finished
    t.close()
    resumed = gh.CompressionTest(sc, tmp / "stopped", threads=1, resume=True)
    resumed.run()
    same_outputs(ref, tmp / "stopped")
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # Python's handler is back


def test_a_callback_error_stops_the_run_and_passes_through(tmp):
    t = gh.CompressionTest(scenario(), tmp / "t", threads=1)

    def fail(test):
        raise ZeroDivisionError("from the callback")

    with pytest.raises(ZeroDivisionError, match="from the callback"):
        t.run(callback=fail)
    t.run(until_strain=0.001)  # the test is still usable


def test_dicts_are_checked_as_files(tmp):
    sc = scenario()
    sc["test"]["final_strian"] = 0.1
    with pytest.raises(gh.InputError, match="did you mean 'test.final_strain'"):
        gh.CompressionTest(sc, tmp / "a")
    assert not (tmp / "a").exists()  # refused before anything is written
    sc = scenario()
    sc["loading"] = {"confining_stress": 200}
    with pytest.raises(gh.InputError):
        gh.CompressionTest(sc, tmp / "b")
    sc = scenario()
    sc["test"]["confining_stress"] = 200.0  # kPa for Pa: the unit-slip guard
    with pytest.raises(gh.InputError, match="confining_stress"):
        gh.CompressionTest(sc, tmp / "c")
    (tmp / "full").mkdir()
    (tmp / "full" / "x").write_text("x")
    with pytest.raises(gh.OutputError, match="force=True"):
        gh.CompressionTest(scenario(), tmp / "full")
    with pytest.raises(gh.InputError):
        gh.CompressionTest(42, tmp / "d")


def specimen_config():
    return {"seed": 3, "e0": 0.8, "box": {"width_x": 0.012, "height_y": 0.012, "depth_z": 0.012}}


def test_a_specimen_from_a_dict_equals_the_clis(tmp):
    (tmp / "s.toml").write_text(gh.to_toml(specimen_config()))
    cli("specimen", tmp / "s.toml", "--out", tmp / "cli")
    r = gh.specimen(specimen_config(), out=tmp / "py", threads=1)
    assert (tmp / "py" / "specimen.csv").read_bytes() == (tmp / "cli" / "specimen.csv").read_bytes()
    p = gh.read_packing(tmp / "cli" / "specimen.csv")
    assert np.array_equal(r["positions"], p["positions"]) and np.array_equal(r["radii"], p["radii"])
    assert abs(r["e0"] - 0.8) <= 0.005 and r["e0_met"]
    with pytest.raises(gh.InputError, match="seed"):
        gh.specimen({"seed": -1})


def test_views_outlive_a_closed_test(tmp):
    t = gh.CompressionTest(scenario(), tmp / "t", threads=1)
    t.run(until_strain=0.001)
    x = t.engine.positions
    first = x.copy()
    t.close()
    assert np.array_equal(x, first)  # still the engine's memory, kept alive by the view
    with pytest.raises(gh.InputError, match="closed"):
        t.run()
    gh.CompressionTest(scenario(), tmp / "t", threads=1, force=True)  # the folder's lock is released
