"""Studies (sizing, sweep, calibration) against oracles that are not the study itself: single
flights of ``simulate`` (an independent path through mission loading, ``--set`` overrides and
the single-flight kernel), a known parameter value, and the CLI's exit-code contract."""

from __future__ import annotations

import json
import math
import sys

import pytest

from lhvts.errors import InputError
from lhvts.input import load_mission
from lhvts.flight import simulate
from lhvts.studies.calibrate import calibrate, parse_targets
from lhvts.studies.sizing import size_payload
from lhvts.studies.sweep import parse_values, sweep
import clirun

MISSION = "vsb30-v07"
PAYLOAD = "stage.payload.inert_mass_kg"


def _lhvts(*args, timeout=120):
    return clirun.run([sys.executable, "-m", "lhvts", *args], capture_output=True, text=True,
                      timeout=timeout)


def _mach_at(mission, altitude_m, overrides):
    """Oracle: one independent flight; Mach when it descends through ``altitude_m``."""
    s = simulate(mission, {**overrides, "window.altitude_max_m": altitude_m}, record=False).summary()
    return s["window"]["mach_at_altitude_max"]


# ---- sizing

def test_size_payload_root_checked_by_single_flights():
    """Oracle: single ``simulate`` flights at the mass found (Mach at 30 km equals the target
    within 1e-3) and 1 kg heavier (below the target)."""
    r = size_payload(MISSION, 6.8, 30000.0)
    m = r["max_payload_kg"]
    assert 10.0 < m < 1200.0
    mach = _mach_at(MISSION, 30000.0, {PAYLOAD: m})
    assert mach == pytest.approx(6.8, abs=1e-3)
    assert mach >= 6.8                                  # the reaching side of the bracket
    assert r["mach_at_altitude"] == pytest.approx(mach, abs=1e-9)   # batch == single flight
    heavier = _mach_at(MISSION, 30000.0, {PAYLOAD: m + 1.0})
    assert heavier is None or heavier < 6.8
    assert r["bracket_kg"][1] - r["bracket_kg"][0] <= 0.01
    assert r["evaluations"] <= 40


def test_size_payload_no_answer_is_bad_input():
    """Oracle: the vehicle's peak Mach on re-entry is below 10, so Mach 30 is never reached."""
    with pytest.raises(InputError, match="no payload between"):
        size_payload(MISSION, 30.0, 30000.0)


# ---- sweep

def test_parse_values_grid():
    """Oracle: the grids written out by hand (STOP inclusive on the grid, within rounding)."""
    assert parse_values("84:86:1").tolist() == [84.0, 85.0, 86.0]
    assert parse_values("0:0.3:0.1").tolist() == [0.0, 0.1, 0.2, 0.3]
    assert parse_values("1:0:-0.25").tolist() == [1.0, 0.75, 0.5, 0.25, 0.0]
    assert parse_values("0:1:0.3").tolist() == [0.0, 0.3, 0.6, 0.9]
    assert parse_values("5:5:1").tolist() == [5.0]
    assert len(parse_values("0:9999:1")) == 10000
    for bad in ("1:2:0", "1:2:-1", "2:1:1", "1:2", "a:2:1", "1:nan:1", "0:1e6:1", "1:2:3:4"):
        with pytest.raises(InputError) as info:
            parse_values(bad)
        assert info.value.key == "--values"


def test_sweep_equals_independent_runs():
    """Oracle: three independent ``simulate`` runs with the value set as an override."""
    r = sweep(MISSION, "launch.elevation_deg", parse_values("84:86:1"))
    assert r["values"] == [84.0, 85.0, 86.0]
    keys = ("apogee.altitude_m", "impact.downrange_m", "max_dynamic_pressure_descent.value_Pa",
            "max_mach_descent.value", "window.descent.altitude_top_m",
            "window.descent.altitude_bottom_m", "final.mass_kg")
    for row in r["results"]:
        s = simulate(MISSION, [f"launch.elevation_deg={row['value']!r}"], record=False).summary()
        assert row["ok"]
        for k in keys:
            a, b = k.rsplit(".", 1)
            expected = s
            for part in a.split("."):
                expected = expected[part]
            assert row[k] == expected[b], k


# ---- calibration

def test_calibrate_recovers_known_elevation():
    """Oracle: a known parameter. Targets are the summary of a run at elevation 85.3 deg; the
    fit starts from 86 deg and must come back to 85.3 within 1e-3 deg."""
    s = simulate(MISSION, {"launch.elevation_deg": 85.3}, record=False).summary()
    targets = {"apogee.altitude_m": s["apogee"]["altitude_m"],
               "impact.downrange_m": s["impact"]["downrange_m"],
               "max_dynamic_pressure_descent.value_Pa": s["max_dynamic_pressure_descent"]["value_Pa"]}
    start = load_mission(MISSION, {"launch.elevation_deg": 86.0})
    r = calibrate(start, ["launch.elevation_deg"], targets)
    assert r["start"]["launch.elevation_deg"] == 86.0
    assert r["success"], r["message"]
    assert r["parameters"]["launch.elevation_deg"] == pytest.approx(85.3, abs=1e-3)
    for k, t in r["targets"].items():
        assert abs(t["residual"]) < 1e-6, k


def test_calibrate_tied_parameters_share_one_value():
    """Oracle: comma-joined paths are one fitted value (the same number on every path)."""
    r = calibrate(MISSION, ["stage.S31.aero.cd_scale,stage.S30.aero.cd_scale"],
                  ["apogee.altitude_m=250000"])
    p = r["parameters"]
    assert p["stage.S31.aero.cd_scale"] == p["stage.S30.aero.cd_scale"]
    assert r["targets"]["apogee.altitude_m"]["value"] == pytest.approx(250000.0, rel=1e-6)


def test_parse_targets_weights_and_errors():
    """Oracle: the target grammar KEY=VALUE[@WEIGHT] of the command's help."""
    t = parse_targets(["apogee.altitude_m=252900@2", "impact.downrange_m=153600"])
    assert [(x.key, x.value, x.weight) for x in t] == [("apogee.altitude_m", 252900.0, 2.0),
                                                       ("impact.downrange_m", 153600.0, 1.0)]
    with pytest.raises(InputError, match="did you mean 'apogee.altitude_m'"):
        parse_targets(["apogee.altitud_m=1"])
    with pytest.raises(InputError, match="not a number"):
        parse_targets(["apogee.altitude_m=high"])


# ---- the command line: JSON contracts and bad input

def test_cli_size_payload_json():
    """Oracle: docs/mission-reference.md's contract of ``size-payload --json``."""
    out = _lhvts("size-payload", MISSION, "--mach", "6.8", "--altitude-m", "30000", "--json")
    assert out.returncode == 0, out.stderr
    d = json.loads(out.stdout)
    assert {"max_payload_kg", "mach_at_altitude", "altitude_m", "mach", "evaluations",
            "engine_s"} <= set(d)
    assert d["mach_at_altitude"] >= 6.8 and math.isfinite(d["max_payload_kg"])


def test_cli_sweep_json_and_plot(tmp_path):
    """Oracle: the JSON shape of the brief; the plot file exists."""
    out = _lhvts("sweep", MISSION, "--param", "launch.elevation_deg", "--values", "85:86:0.5",
                 "--json", "--out", str(tmp_path))
    assert out.returncode == 0, out.stderr
    d = json.loads(out.stdout)
    assert d["param"] == "launch.elevation_deg" and d["values"] == [85.0, 85.5, 86.0]
    assert [r["value"] for r in d["results"]] == d["values"]
    assert all(r["apogee.altitude_m"] > 2e5 for r in d["results"])
    assert (tmp_path / "sweep.png").stat().st_size > 0
    assert (tmp_path / "sweep.csv").read_text().count("\n") == 4


@pytest.mark.parametrize("args, needle", [
    (["sweep", "--param", "launch.elevation_deg", "--values", "1:2:0"], "--values"),
    (["sweep", "--param", "launch.elevation_deg", "--values", "1:2:-1"], "--values"),
    (["sweep", "--param", "launch.elevation_deg", "--values", "1:x:1"], "--values"),
    (["sweep", "--param", "launch.elevation_deg", "--values", "0:100000:1"], "--values"),
    (["sweep", "--param", "launch.elevaton_deg", "--values", "84:86:1"], "did you mean"),
    (["calibrate", "--param", "launch.elevaton_deg", "--target", "apogee.altitude_m=1"], "did you mean"),
    (["calibrate", "--param", "launch.elevation_deg", "--target", "apogee.altitud_m=1"], "did you mean"),
    (["calibrate", "--param", "launch.elevation_deg", "--target", "apogee.altitude_m=x"], "not a number"),
    (["calibrate", "--param", "launch.elevation_deg", "--target", "apogee.altitude_m"], "KEY=VALUE"),
    (["size-payload", "--mach", "nan"], "--mach"),
    (["size-payload", "--mach", "30"], "no payload between"),
])
def test_cli_bad_input_exits_2(args, needle):
    """Oracle: docs/mission-reference.md's exit codes (2, one message on stderr, no traceback)."""
    out = _lhvts(*args)
    assert out.returncode == 2, out.stdout + out.stderr
    assert "Traceback" not in out.stderr
    assert needle in out.stderr


def test_size_payload_scout_does_not_change_the_answer():
    """Oracle: the search flown with RK4 alone. Both final brackets are narrower than 0.01 kg
    and contain the same RK4 root, so their reaching ends agree within 0.01 kg."""
    with_scout = size_payload(MISSION, 6.8, 30000.0)
    rk4_only = size_payload(MISSION, 6.8, 30000.0, scout=False)
    assert rk4_only["scout_evaluations"] == 0 and with_scout["scout_evaluations"] > 0
    assert abs(with_scout["max_payload_kg"] - rk4_only["max_payload_kg"]) <= 0.01
