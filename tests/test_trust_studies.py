"""Study samples obey the mission file's rules, and calibrate says whether it met its targets.

Oracles: the mission file validator itself (``mission_from_dict`` on the mission with a
flight's sampled values written in: if it refuses them, the flight must be a counted failure
whose reason names the path; if it accepts them, the flight must have been flown), the
schema's ranges (thrust_scale > 0, elevation in (0, 90]), and targets known to be reachable
or not (the highest apogee of vsb30-v07 is about 259 km)."""

import json
import math
import sys
import tomllib

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from lhvts.errors import InputError
from lhvts.input import BUILTIN_DIR, mission_from_dict, set_path
from lhvts.studies.batch import ST_INVALID, run_batch
import clirun

V07 = BUILTIN_DIR / "vsb30-v07.toml"
THRUST = "stage.S31.motor.thrust_scale"
PAYLOAD = "stage.payload.inert_mass_kg"


def _raw():
    return tomllib.loads(V07.read_text(encoding="utf-8"))


def _mission(dispersion):
    raw = _raw()
    raw["dispersion"] = dispersion
    return mission_from_dict(raw, source=str(V07))


def _file_accepts(raw, values: dict) -> str | None:
    """None if the file validator accepts the mission with these values, else its message."""
    for p, v in values.items():
        raw = set_path(raw, p, float(v))
    try:
        mission_from_dict(raw, source=str(V07))
    except InputError as exc:
        return str(exc)
    return None


def _lhvts(*args, cwd=None, timeout=120):
    return clirun.run([sys.executable, "-m", "lhvts", *args], capture_output=True, text=True,
                      timeout=timeout, cwd=cwd)


def test_cli_montecarlo_counts_invalid_samples_as_failures(tmp_path):
    """uniform [-0.5, 1.5] on a thrust scale: every flight with a sampled scale <= 0 (the
    schema's rule > 0) is failed with a reason naming the path, in the JSON and in
    flights.parquet; every other flight is flown."""
    import pandas as pd
    import tomlw
    raw = _raw()
    raw["dispersion"] = {THRUST: {"uniform": [-0.5, 1.5]}}
    path = tmp_path / "m.toml"
    path.write_text(tomlw.dumps(raw), encoding="utf-8")
    out = tmp_path / "out"
    p = _lhvts("montecarlo", str(path), "-n", "24", "--seed", "3", "--json", "--no-plots",
               "--out", str(out), "--workers", "2")
    assert p.returncode == 0, p.stderr
    stats = json.loads(p.stdout)
    t = pd.read_parquet(out / "flights.parquet")
    bad = t[THRUST].to_numpy() <= 0
    assert 0 < bad.sum() < len(t)                       # the seed draws both kinds
    assert stats["failed_runs"] == int(bad.sum()) + int((t["status"][~bad] != 0).sum())
    assert stats["successful_runs"] == int((t["status"] == 0).sum())
    assert all(t["status"][bad] == ST_INVALID)
    assert all(f"{THRUST}: must be > 0" in r for r in t["failure_reason"][bad])
    listed = {f["index"]: f["reason"] for f in stats["failures"]}
    assert {int(i) for i in np.nonzero(bad)[0]} <= set(listed)
    assert all(math.isnan(x) for x in t["apogee.altitude_m"][bad])       # no numbers from them


DISPERSED = [("launch.elevation_deg", 80.0, 100.0), (THRUST, -0.3, 1.5),
             (PAYLOAD, -50.0, 500.0), ("event.1.delay_s", -2.0, 2.0),
             ("stage.payload.aero.cd_scale", -0.2, 1.5), ("integrator.rtol", 1e-9, 2.0)]


@settings(max_examples=6, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow])
@given(picks=st.lists(st.sampled_from(range(len(DISPERSED))), min_size=1, max_size=3, unique=True),
       seed=st.integers(0, 1000))
def test_fuzz_every_sample_flies_validly_or_is_a_counted_failure(picks, seed):
    """Random uniform dispersions reaching into invalid values: per flight, the file validator
    on its sampled values decides (oracle); refused -> failed with a reason naming the path,
    accepted -> flown (ok, or an engine failure, never ST_INVALID)."""
    from lhvts.studies.montecarlo import run_montecarlo
    disp = {DISPERSED[i][0]: {"uniform": [DISPERSED[i][1], DISPERSED[i][2]]} for i in picks}
    m = _mission(disp)
    r = run_montecarlo(m, 6, seed, progress=False, method="adaptive", workers=2)
    reasons = dict(r.failures())
    raw = _raw()
    for i in range(r.n):
        values = {p: r.X[i, j] for j, p in enumerate(r.parameters)}
        refused = _file_accepts(raw, values)
        if refused is None:
            assert r.status[i] != ST_INVALID, (values, reasons.get(i))
        else:
            assert not r.ok[i] and r.status[i] == ST_INVALID
            assert any(p in reasons[i] for p in values), (reasons[i], refused)
    assert r.statistics()["failed_runs"] == int((~r.ok).sum())


def test_sweep_rows_show_invalid_values_as_failures():
    """A payload sweep through 0 kg: the rows at -10 and 0 kg fail with the schema's reason;
    the valid rows are flown."""
    from lhvts.studies.sweep import sweep
    res = sweep("vsb30-v07", PAYLOAD, np.array([-10.0, 0.0, 300.0]))
    rows = res["results"]
    assert [r["ok"] for r in rows] == [False, False, True]
    assert all(f"{PAYLOAD}: must be > 0" in rows[i]["failure"] for i in (0, 1))
    assert rows[0]["apogee.altitude_m"] is None and rows[2]["apogee.altitude_m"] > 1e5


def test_batch_never_flies_an_invalid_sample():
    """run_batch, the path of every study: an elevation of 95 deg is ST_INVALID with the reason
    of the file rule (<= 90), the valid flight beside it is flown."""
    r = run_batch("vsb30-v07", {"launch.elevation_deg": np.array([95.0, 85.0])})
    assert list(r.ok) == [False, True] and r.status[0] == ST_INVALID
    assert r.failure_reasons() == [(0, "invalid input: launch.elevation_deg: must be <= 90 (got 95)")]


def test_calibration_and_sizing_refuse_an_invalid_flight():
    """Should a search ever reach an invalid value, it stops with an InputError naming the path
    and the value instead of fitting on it."""
    from lhvts.core.compile import compile_mission
    from lhvts.flight import resolve
    from lhvts.studies.calibrate import _Problem, parse_targets
    from lhvts.studies.sizing import _Evaluator
    c = compile_mission(resolve("vsb30-v07"))
    prob = _Problem(c, [("launch.elevation_deg",)], parse_targets(["apogee.altitude_m=1"]),
                    np.array([86.0]), np.array([86.0]), np.array([0.0]), np.array([90.0]), 1, 1e-4)
    with pytest.raises(InputError) as e:
        prob.fly(np.array([[95.0]]))
    assert "launch.elevation_deg: must be <= 90 (got 95)" in str(e.value)
    with pytest.raises(InputError) as e:
        _Evaluator(c, PAYLOAD, 30000.0, 1)(np.array([-5.0]))
    assert f"{PAYLOAD}: must be > 0 (got -5)" in str(e.value)


# ---- D: calibrate's verdict and bounds

FAST = ("--set", "integrator.method=adaptive")     # the same physics, ~30x fewer steps


def test_cli_calibrate_unreachable_target_exits_3_with_residuals():
    """1000 km of apogee is out of reach at any elevation: exit 3, success false, the residual
    printed; the elevation stays within (0, 90] (the mission's rule bounds the fit)."""
    p = _lhvts("calibrate", "--param", "launch.elevation_deg", "--target", "apogee.altitude_m=1e6",
               "--json", *FAST)
    assert p.returncode == 3, p.stderr
    d = json.loads(p.stdout)
    assert d["success"] is False and d["targets"]["apogee.altitude_m"]["met"] is False
    assert 0.0 < d["parameters"]["launch.elevation_deg"] <= 90.0
    assert "targets not met" in p.stderr and "apogee.altitude_m residual" in p.stderr


def test_cli_calibrate_reachable_target_exits_0_and_bounds_hold():
    """250 km is reached near 85 deg (exit 0, residual within the tolerance); with
    --bounds 85.2:89 the optimum is out of bounds: the fit stops at 85.2 and exits 3."""
    p = _lhvts("calibrate", "--param", "launch.elevation_deg", "--target",
               "apogee.altitude_m=250000", "--json", *FAST)
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    assert d["success"] and abs(d["targets"]["apogee.altitude_m"]["residual"]) <= 1e-4
    free = d["parameters"]["launch.elevation_deg"]
    assert free < 85.2
    p = _lhvts("calibrate", "--param", "launch.elevation_deg", "--target",
               "apogee.altitude_m=250000", "--bounds", "launch.elevation_deg=85.2:89", "--json", *FAST)
    assert p.returncode == 3, p.stderr
    d = json.loads(p.stdout)
    assert 85.2 <= d["parameters"]["launch.elevation_deg"] < 85.2 + 1e-5   # at the bound
    assert d["bounds"]["launch.elevation_deg"] == [85.2, 89.0]


@pytest.mark.parametrize("bounds, needle", [
    ("launch.elevation_deg=80:95", "outside the values the mission allows"),
    ("launch.elevation_deg=89:80", "LO must be < HI"),
    ("launch.elevation_deg", "PATH=LO:HI"),
    ("stage.S31.inert_mass_kg=1:2", "not one of the fitted parameters"),
])
def test_cli_calibrate_bad_bounds_exit_2(bounds, needle):
    p = _lhvts("calibrate", "--param", "launch.elevation_deg", "--target",
               "apogee.altitude_m=250000", "--bounds", bounds)
    assert p.returncode == 2 and needle in p.stderr and "Traceback" not in p.stderr, p.stderr
