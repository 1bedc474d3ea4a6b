"""The Python API of the studies (``lhvts.sweep``, ``lhvts.montecarlo``, ``lhvts.calibrate``,
``lhvts.size_payload``). Oracles: the command line's ``--json`` output of the same study (the
API wraps the same code and must print the same numbers), single flights of ``lhvts.simulate``
with the value as an override, and a parameter value known because it produced the target.
The docstring examples run too. Flights use the adaptive integrator (about 1 ms each)."""

from __future__ import annotations

import doctest
import json
import subprocess
import sys

import numpy as np
import pytest

import lhvts
from lhvts.errors import InputError
from lhvts.input import builtin_path, load_mission
import clirun

FAST = {"integrator.method": "adaptive"}


def _cli(*args):
    p = clirun.run([sys.executable, "-m", "lhvts", *args], capture_output=True, text=True,
                   timeout=180)
    assert p.returncode == 0, p.stderr
    return json.loads(p.stdout)


def test_docstring_examples_run():
    """The examples in lhvts.studies.api's docstrings give the outputs written there."""
    from lhvts.studies import api
    r = doctest.testmod(api, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert r.attempted >= 20 and r.failed == 0


def test_sweep_summary_is_the_cli_json(tmp_path):
    """Oracle: ``lhvts sweep ... --json`` of the same study; the mission given as a name, a file
    path or a Mission and the overrides as a dict or strings give the same study; each row is
    the single flight of ``simulate`` with that value."""
    args = ("vsb30-v07", "--param", "stage.payload.inert_mass_kg", "--values", "380:420:20")
    cli = _cli("sweep", *args, "--set", "integrator.method=adaptive", "--json", "--no-plots",
               "--out", str(tmp_path))
    by_name = lhvts.sweep("vsb30-v07", "stage.payload.inert_mass_kg", "380:420:20", overrides=FAST)
    s = by_name.summary()
    assert s.pop("engine_s") >= 0 and cli.pop("engine_s") >= 0
    assert s == cli
    by_path = lhvts.sweep(builtin_path("vsb30-v07"), "stage.payload.inert_mass_kg",
                          [380.0, 400.0, 420.0], overrides=["integrator.method=adaptive"])
    by_obj = lhvts.sweep(load_mission("vsb30-v07", FAST), "stage.payload.inert_mass_kg",
                         np.array([380, 400, 420]))
    for r in (by_path, by_obj):
        assert r.summary()["results"] == cli["results"]
    df = by_name.to_pandas()
    assert list(df["stage.payload.inert_mass_kg"]) == [380.0, 400.0, 420.0]
    assert df["ok"].all() and len(df) == 3
    one = lhvts.simulate("vsb30-v07", {**FAST, "stage.payload.inert_mass_kg": 420.0},
                         record=False).summary()
    assert df["impact.downrange_m"].iloc[2] == pytest.approx(one["impact"]["downrange_m"], rel=1e-9)
    assert by_name["apogee.altitude_m"][0] > by_name["apogee.altitude_m"][2]  # heavier: lower


def test_montecarlo_summary_is_the_cli_json(tmp_path):
    """Oracle: ``lhvts montecarlo ... --json`` with the same seed (the command's default
    integrator, adaptive, is the API's default too): identical statistics except ``execution``;
    one row per flight, whose summary equals the single flight with its sampled parameters."""
    cli = _cli("montecarlo", "vsb30-v07", "-n", "16", "--seed", "4", "--json", "--no-plots",
               "--out", str(tmp_path))
    mc = lhvts.montecarlo("vsb30-v07", n=16, seed=4, workers=1)
    s = mc.summary()
    s.pop("execution"), cli.pop("execution")
    assert s == cli
    df = mc.to_pandas()
    assert len(df) == 16 and list(df["flight"]) == list(range(16))
    params = {p: float(df[p].iloc[5]) for p in mc.parameters}
    one = lhvts.simulate("vsb30-v07", {**FAST, **params}, record=False).summary()
    assert df["impact.downrange_m"].iloc[5] == pytest.approx(one["impact"]["downrange_m"], rel=1e-9)


def test_calibrate_recovers_the_value_that_made_the_target():
    """Oracle: the single flight at elevation 85.2 deg gives the target apogee; the fit from
    85.7347 deg finds 85.2 deg again; the summary's reproduce command flies the target; one
    table row per flight of the fit."""
    want = lhvts.simulate("vsb30-v07", {**FAST, "launch.elevation_deg": 85.2},
                          record=False).summary()["apogee"]["altitude_m"]
    r = lhvts.calibrate("vsb30-v07", ["launch.elevation_deg"],
                        [f"apogee.altitude_m={want!r}"], overrides=FAST)
    assert r.success
    # (the fit stops once the apogee residual is below its tolerance: 4e-4 deg of elevation here)
    assert r.parameters["launch.elevation_deg"] == pytest.approx(85.2, abs=1e-3)
    s = r.summary()
    assert set(s) == {"parameters", "targets", "evaluations", "success", "message", "start",
                      "batches", "engine_s", "command"}
    assert s["start"] == {"launch.elevation_deg": 85.7347}
    sets = s["command"].split("--set ")[1:]
    assert s["command"].startswith("lhvts run vsb30-v07 ")
    again = lhvts.simulate("vsb30-v07", [t.strip() for t in sets], record=False).summary()
    # (within the fit's own tolerance on the target, DEFAULT_TOLERANCE = 1e-4 relative)
    assert again["apogee"]["altitude_m"] == pytest.approx(want, rel=1e-4)
    df = r.to_pandas()
    assert len(df) == s["evaluations"] and df["batch"].nunique() == s["batches"]
    assert df["point"].sum() == s["batches"]          # one evaluation point per batch


def test_size_payload_rows_are_single_flights(tmp_path):
    """Oracle: ``lhvts size-payload ... --json``, and single flights of ``simulate``: the Mach
    number when descending through 30 km at a payload of the table equals the row's, and the
    answer is the heaviest reaching payload of the table."""
    r = lhvts.size_payload("vsb30-v07", 6.8, 30000.0, overrides={"integrator.method": "adaptive"})
    cli = _cli("size-payload", "vsb30-v07", "--set", "integrator.method=adaptive", "--json")
    s = r.summary()
    s.pop("engine_s"), cli.pop("engine_s")
    assert s == cli
    df = r.to_pandas()
    assert len(df) == r.data["evaluations"]
    payload = "stage.payload.inert_mass_kg"
    row = df.iloc[len(df) // 2]
    one = lhvts.simulate("vsb30-v07", {**FAST, "window.altitude_max_m": 30000.0,
                                       payload: row[payload]}, record=False).summary()
    mach = one["window"]["mach_at_altitude_max"]
    assert row["window.mach_at_altitude_max"] == pytest.approx(mach, rel=1e-12)
    reaching = df[df["reaches"]][payload]
    assert reaching.max() == r.max_payload_kg


def test_bad_input_is_an_input_error():
    """The contract: bad input is an InputError naming what is wrong (exit 2 on the CLI)."""
    with pytest.raises(InputError, match="unknown parameter path 'launch.elevation'"):
        lhvts.sweep("vsb30-v07", "launch.elevation", [85.0])
    with pytest.raises(InputError, match="expected a built-in mission name"):
        lhvts.sweep(42, "launch.elevation_deg", [85.0])
    with pytest.raises(InputError, match="no built-in mission named 'vsb30'"):
        lhvts.montecarlo("vsb30", n=2)
    with pytest.raises(InputError, match="unknown summary quantity 'apogee'"):
        lhvts.calibrate("vsb30-v07", "launch.elevation_deg", {"apogee": 1.0})
    with pytest.raises(InputError, match="expected a number or"):
        lhvts.calibrate("vsb30-v07", "launch.elevation_deg", {"apogee.altitude_m": "high"})


def test_import_stays_light():
    """``import lhvts`` and reaching the study functions load no matplotlib, scipy.optimize,
    dask or pandas (the lazy ``__getattr__``; benchmarks/run.py measures the same for run)."""
    code = ("import sys, lhvts; [lhvts.sweep, lhvts.montecarlo, lhvts.calibrate, "
            "lhvts.size_payload]; print([m for m in ('matplotlib', 'scipy.optimize', 'dask', "
            "'pandas') if m in sys.modules])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.stdout.strip() == "[]", out.stderr
