"""Mission files (lhvts.input): the contract of docs/mission-reference.md.

Truth source: docs/mission-reference.md (key names, sections, event grammar, parameter paths) and the
brief's validation rules; the corpus in tests/missions/ holds one file per kind of bad input.
"""

from __future__ import annotations

import copy
import dataclasses
import math
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from lhvts import spec
from lhvts.errors import InputError
from lhvts.input import (BUILTIN_DIR, apply_overrides, builtin_missions, get_path, input_hash,
                         load_mission, mission_from_dict, numeric_paths, parse_value, set_path)
import clirun

MISSIONS = Path(__file__).parent / "missions"
MINIMAL = MISSIONS / "minimal.toml"


def minimal_raw() -> dict:
    return tomllib.loads(MINIMAL.read_text())


def error_of(fn, *args, **kw) -> InputError:
    with pytest.raises(InputError) as info:
        fn(*args, **kw)
    return info.value


# ---------------------------------------------------------------------------------------------
# Valid missions

def test_minimal_mission_defaults():
    m = load_mission(MINIMAL)
    assert m.name == "minimal"                      # default: the file stem
    assert m.source == str(MINIMAL)
    assert m.launch == spec.Launch()
    assert m.initial_state is None
    assert m.environment == spec.Environment()
    assert m.integrator == spec.Integrator()
    assert [s.name for s in m.stages] == ["booster", "payload"]
    booster = m.stages[0]
    assert booster.motor.propellant_mass_kg == 40.0
    assert booster.motor.thrust.axes == ("time_s",)
    np.testing.assert_array_equal(booster.motor.thrust.values, [0, 20000, 20000, 0])
    assert m.stages[1].motor is None
    assert m.stages[1].aero.cd.grid[0].tolist() == [0.0]   # 1-point CD: a constant
    assert m.events == (spec.Event(spec.Condition("burnout", stage="booster"),
                                   (spec.Action("jettison", stage="booster"),)),)
    assert m.raw == minimal_raw()


@pytest.mark.parametrize("name", ["vsb30-v07", "vsb30-hypersonic", "vsb30-hypersonic-pitch-rate"])
def test_builtin_missions_load(name):
    m = load_mission(name)
    assert m.name == name
    assert Path(m.source) == BUILTIN_DIR / f"{name}.toml"
    assert [s.name for s in m.stages] == ["S31", "S30", "payload"]
    assert [s.inert_mass_kg for s in m.stages] == [380.0, 290.0, 400.0]
    s31, s30, payload = m.stages
    assert s31.motor.propellant_mass_kg == 650.0 and s30.motor.propellant_mass_kg == 880.0
    assert s31.motor.thrust_is_vacuum and s31.motor.nozzle_exit_area_m2 == 0.10
    assert s31.motor.thrust.values.max() == 166300.0
    assert s30.motor.thrust.grid[0][-1] == 29.0
    assert payload.motor is None and payload.aero.reference_area_m2 == 0.1507
    # power-on CD = power-off CD - 0.08 * max(0, 1 - M/4) (docs/vsb30.md)
    for stage in (s31, s30):
        mach = stage.aero.cd.grid[0]
        expected = stage.aero.cd.values - 0.08 * np.maximum(0.0, 1.0 - mach / 4.0)
        np.testing.assert_allclose(stage.aero.cd_power_on.values, expected, atol=1e-12)
    assert m.environment.atmosphere == "us1962" and m.environment.gravity == "j2"
    assert m.launch.elevation_deg == 85.7347 and m.launch.rail_length_m == 10.0   # calibrated
    assert m.window == spec.Window(mach_min=6.8, altitude_max_m=30000.0)
    assert [p for p, _ in m.dispersion] == [
        "launch.elevation_deg", "stage.S31.motor.thrust_scale", "stage.S30.motor.thrust_scale",
        "stage.payload.inert_mass_kg", "stage.payload.aero.cd_scale"]
    late = m.events[2]
    assert late.when == spec.Condition("time", 59.0)
    assert spec.Action("jettison", stage="S30") in late.actions
    if name == "vsb30-hypersonic":           # alpha guidance (docs/vsb30.md)
        assert spec.Action("alpha_deg", value=7.6) in late.actions
        assert m.events[3] == spec.Event(spec.Condition("time", 460.0),
                                         (spec.Action("alpha_schedule"),))
        assert m.guidance.max_pitch_rate_dps == 10.0 and m.guidance.max_alpha_deg == 8.0
        sched = m.guidance.alpha_schedule
        assert sched.axes == ("time_s",) and list(sched.values) == [7.6, 7.6, 0.0]
        assert payload.aero.cl_alpha_per_rad == 8.044
    elif name == "vsb30-hypersonic-pitch-rate":   # the previous manoeuvre
        assert spec.Action("pitch_rate_dps", value=-0.3825) in late.actions
        assert m.events[3] == spec.Event(spec.Condition("time", 460.0),
                                         (spec.Action("dynamics", dynamics="turning"),
                                          spec.Action("turning_frame", dynamics="inertial")))
        assert payload.aero.cl_alpha_per_rad == 7.698
        assert m.dynamics.turning_frame == "air"
    else:
        assert spec.Action("pitch_rate_dps", value=0.0) in late.actions
    # the payload's recovery (docs/vsb30.md): carried disabled, deployed by the last event
    assert [r.name for r in payload.recovery] == ["main"] and not payload.recovery[0].enabled
    assert m.events[-1] == spec.Event(spec.Condition("altitude_below", 5000.0),
                                      (spec.Action("deploy", stage="payload", target="main"),))
    assert len(m.events) == (5 if name.startswith("vsb30-hypersonic") else 4)


def test_builtin_missions_listing():
    missions = builtin_missions()
    assert {"vsb30-v07", "vsb30-hypersonic"} <= set(missions)
    for name, (path, line) in missions.items():
        assert path.is_file() and path.stem == name
        assert line and "\n" not in line


def test_csv_tables_and_2d_tables():
    m = load_mission(MISSIONS / "tables_csv.toml")
    booster, payload = m.stages
    np.testing.assert_array_equal(booster.motor.thrust.grid[0], [0, 0.1, 5.0, 5.1])
    np.testing.assert_array_equal(booster.motor.thrust.values, [0, 20000, 20000, 0])
    assert booster.aero.cd.axes == ("mach",)
    cl = booster.aero.cl
    assert cl.axes == ("mach", "alpha_deg")
    np.testing.assert_array_equal(cl.grid[0], [0, 2, 5])
    np.testing.assert_array_equal(cl.grid[1], [0, 10])
    np.testing.assert_array_equal(cl.values, [[0, 0.5], [0, 0.4], [0, 0.3]])
    assert payload.aero.cd.values.shape == (2, 2)
    assert m.environment.wind.axes == ("altitude_m",)
    np.testing.assert_array_equal(m.environment.wind.values, [2.0, 15.0])
    assert booster.motor.propellant_remaining.values.tolist() == [40.0, 0.0]


def test_rasp_eng_thrust():
    m = load_mission(MISSIONS / "tables_eng.toml")
    motor = m.stages[0].motor
    assert motor.propellant_mass_kg == 0.45        # from the .eng header
    assert motor.isp_s == 200.0
    np.testing.assert_array_equal(motor.thrust.grid[0], [0.0, 0.02, 0.5, 1.5, 2.0])  # (0, 0) added
    np.testing.assert_array_equal(motor.thrust.values, [0.0, 150.0, 120.0, 100.0, 0.0])


def test_initial_state_program_and_events():
    m = load_mission(MISSIONS / "initial_state.toml")
    assert m.launch is None
    assert m.initial_state.velocity_east_mps == 100.0 and m.initial_state.dynamics == "program"
    assert m.initial_state.elevation_deg is None
    assert m.pitch_program.axes == ("time_s",)
    assert m.stages[0].aero is None                # allowed: atmosphere "none"
    assert m.integrator.method == "adaptive" and m.integrator.rtol == 1e-9
    assert m.events[0].delay_s == 1.5
    assert m.events[0].actions[1:] == (spec.Action("pitch_rate_dps", value=-0.5),
                                       spec.Action("elevation_deg", value=10.0))
    assert m.events[1].when == spec.Condition("altitude_below", 500.0)


def test_mission_is_immutable():
    m = load_mission(MINIMAL)
    with pytest.raises(Exception):
        m.name = "x"
    with pytest.raises(ValueError):
        m.stages[0].motor.thrust.values[0] = 1.0


# ---------------------------------------------------------------------------------------------
# Bad input: one clear InputError naming the key

BAD_FILES = [
    ("bad_unknown_key.toml", "launch.elevaton_deg", "did you mean 'elevation_deg'"),
    ("bad_unitless_key.toml", "launch.elevation", "did you mean 'elevation_deg'? (keys carry their unit)"),
    ("bad_wrong_type.toml", "stage.booster.inert_mass_kg", "expected a number"),
    ("bad_bool_for_number.toml", "launch.rail_length_m", "boolean"),
    ("bad_number_for_string.toml", "integrator.method", "expected a string"),
    ("bad_choice.toml", "environment.atmosphere", "did you mean 'us1976'"),
    ("bad_negative_mass.toml", "stage.booster.motor.propellant_mass_kg", "> 0"),
    ("bad_zero_mass.toml", "stage.payload.inert_mass_kg", "> 0"),
    ("bad_missing_inert_mass.toml", "stage.payload.inert_mass_kg", "missing"),
    ("bad_nonmonotonic.toml", "stage.booster.aero.cd.mach", "strictly increasing"),
    ("bad_nan.toml", "stage.booster.motor.thrust.thrust_N", "finite"),
    ("bad_inf.toml", "launch.elevation_deg", "finite"),
    ("bad_mismatched_lengths.toml", "stage.booster.motor.thrust.thrust_N", "lengths must match"),
    ("bad_event_unknown_stage.toml", "event[0].do", "did you mean 'booster'"),
    ("bad_event_bad_condition.toml", "event[0].when", "burnout:<stage>"),
    ("bad_dispersion_path.toml", 'dispersion."launch.elevaton_deg"', "launch.elevation_deg"),
    ("bad_syntax.toml", "TOML syntax error", "line 20"),
    ("bad_csv_missing.toml", "stage.booster.motor.thrust", "no_such_file.csv"),
    ("bad_csv_malformed.toml", "stage.booster.motor.thrust", "line 3"),
    ("bad_launch_and_initial_state.toml", "initial_state", "not both"),
    ("bad_no_aero.toml", "stage.payload.aero", "aerodynamics"),
]


@pytest.mark.parametrize("name, key, text", BAD_FILES, ids=[b[0] for b in BAD_FILES])
def test_bad_files(name, key, text):
    err = error_of(load_mission, MISSIONS / name)
    msg = str(err)
    assert key in msg and text in msg
    assert name in msg                              # names the file
    assert "\n" not in msg


def _mutate(path: list, value, raw=None) -> dict:
    raw = copy.deepcopy(raw or minimal_raw())
    d = raw
    for p in path[:-1]:
        d = d.setdefault(p, {}) if isinstance(p, str) else d[p]
    if value is _DELETE:
        del d[path[-1]]
    else:
        d[path[-1]] = value
    return raw


_DELETE = object()

BAD_DICTS = [
    # (path into the raw dict, value, key in the message, text in the message)
    (["lanch"], {}, "lanch", "did you mean 'launch'"),
    (["stage", 0, "inert_mass"], 1.0, "stage.booster.inert_mass", "inert_mass_kg"),
    (["stage", 0, "motor", "isp"], 250.0, "stage.booster.motor.isp", "isp_s"),
    (["stage", 0, "inert_mass_kg"], -1.0, "stage.booster.inert_mass_kg", "> 0"),
    (["stage", 0, "inert_mass_kg"], math.nan, "stage.booster.inert_mass_kg", "finite"),
    (["stage", 0, "inert_mass_kg"], True, "stage.booster.inert_mass_kg", "boolean"),
    (["stage", 0, "inert_mass_kg"], [1.0], "stage.booster.inert_mass_kg", "expected a number"),
    (["stage", 0, "name"], "", "stage[0].name", "non-empty"),
    (["stage", 1, "name"], "booster", "stage[1].name", "duplicate"),
    (["stage", 0, "motor", "thrust"], 5.0, "stage.booster.motor.thrust", "expected a table"),
    (["stage", 0, "motor", "thrust"], {"time_s": [0, 1]}, "stage.booster.motor.thrust.thrust_N", "missing"),
    (["stage", 0, "motor", "thrust"], {"time_s": [0], "thrust_N": [5.0]}, "stage.booster.motor.thrust.time_s", "at least 2"),
    (["stage", 0, "motor", "thrust"], {"time_s": [0, 1], "thrust_N": [5.0, -1.0]}, "stage.booster.motor.thrust.thrust_N", ">= 0"),
    (["stage", 0, "motor", "thrust"], {"time_s": [0, "1"], "thrust_N": [5.0, 1.0]}, "stage.booster.motor.thrust.time_s", "string"),
    (["stage", 0, "motor", "thrust"], {"mach": [0, 1], "thrust_N": [5.0, 1.0]}, "stage.booster.motor.thrust.mach", "unknown key"),
    (["stage", 0, "motor", "constant_thrust_N"], 100.0, "stage.booster.motor.constant_thrust_N", "not both"),
    (["stage", 0, "motor", "propellant_mass_kg"], _DELETE, "stage.booster.motor.propellant_mass_kg", "missing"),
    (["stage", 0, "motor", "motor_case_in_inert"], True, "stage.booster.motor.motor_case_in_inert", ".eng"),
    (["stage", 0, "motor", "reference_pressure_Pa"], -1.0, "stage.booster.motor.reference_pressure_Pa", ">= 0"),
    (["initial_state"], {"speed_mps": 100.0}, "initial_state.flight_path_angle_deg", "needs flight_path_angle_deg"),
    (["initial_state"], {"speed_mps": 100.0, "flight_path_angle_deg": 30.0, "velocity_up_mps": 5.0}, "initial_state.velocity_up_mps", "not both"),
    (["initial_state"], {"speed_mps": 100.0, "mach": 0.3, "flight_path_angle_deg": 30.0}, "initial_state.mach", "not both"),
    (["initial_state"], {"velocity_up_mps": 5.0, "flight_path_angle_deg": 30.0}, "initial_state.flight_path_angle_deg", "only together"),
    (["initial_state"], {"velocity_up_mps": 5.0, "alpha_deg": 2.0, "elevation_deg": 80.0}, "initial_state.alpha_deg", "not both"),
    (["stage", 0, "motor", "isp_g0_mps2"], 9.81, "stage.booster.motor.isp_g0_mps2", "isp_s"),
    (["stage", 0, "motor", "propellant_remaining"], {"time_s": [0, 5], "mass_kg": [10.0, 20.0]}, "stage.booster.motor.propellant_remaining", "increase"),
    (["stage", 0, "motor", "propellant_remaining"], {"time_s": [0, 5], "mass_kg": [50.0, 0.0]}, "stage.booster.motor.propellant_remaining", "more than"),
    (["stage", 0, "aero", "cd"], {"mach": [0, 1], "alpha_deg": [0, 5], "value": [[0.1, 0.2]]}, "stage.booster.aero.cd.value", "rows"),
    (["stage", 0, "aero", "cd"], {"mach": [0, 1], "alpha_deg": [0, 5], "value": [[0.1, 0.2], [0.3]]}, "stage.booster.aero.cd.value", "row 1"),
    (["stage", 0, "aero", "cd"], {"mach": [0, 1], "value": 0.3}, "stage.booster.aero.cd.value", "list"),
    (["stage", 0, "aero", "cd"], _DELETE, "stage.booster.aero.cd", "missing"),
    (["stage", 0, "aero", "cd_scale"], -0.1, "stage.booster.aero.cd_scale", ">= 0"),
    (["stage", 0, "aero", "reference_area_m2"], 0.0, "stage.booster.aero.reference_area_m2", "> 0"),
    (["stage", 0, "motor"], "big", "stage.booster.motor", "expected a table"),
    (["stage"], {"name": "x"}, "stage", "[[stage]]"),
    (["stage"], [], "stage", "at least one"),
    (["launch", "elevation_deg"], 0.0, "launch.elevation_deg", "> 0"),
    (["launch", "elevation_deg"], 91.0, "launch.elevation_deg", "<= 90"),
    (["launch", "elevation_deg"], "86", "launch.elevation_deg", "without quotes"),
    (["launch", "direction"], "north", "launch.direction", "'east'"),
    (["environment", "radius_m"], 6.4e6, "environment.radius_m", "sphere"),
    (["environment", "wind"], {"altitude_m": [0, 1], "east_mps": [1, math.inf]}, "environment.wind.east_mps", "finite"),
    (["integrator", "step_s"], 0.0, "integrator.step_s", "> 0"),
    (["integrator", "step_s"], 11.0, "integrator.step_s", "<= 10"),
    (["integrator", "rtol"], 1.0, "integrator.rtol", "<= 0.001"),
    (["integrator", "max_steps"], 10.5, "integrator.max_steps", "whole number"),
    (["integrator", "max_time_s"], 2e6, "integrator.max_time_s", "<= 1e+06"),
    (["dynamics", "turning_frame"], "body", "dynamics.turning_frame", "'air'"),
    (["window"], {"mach_min": 6.8}, "window.altitude_max_m", "missing"),
    (["window"], {"mach_min": 6.8, "altitude_max_m": 1000.0, "altitude_min_m": 2000.0}, "window.altitude_min_m", "<"),
    (["event", 0, "when"], "time:-1", "event[0].when", ">= 0"),
    (["event", 0, "when"], "time:soon", "event[0].when", "not a number"),
    (["event", 0, "when"], "time:nan", "event[0].when", "finite"),
    (["event", 0, "when"], "burnout:payload", "event[0].when", "no motor"),
    (["event", 0, "when"], "rail_exit:3", "event[0].when", "no value"),
    (["event", 0, "when"], 15.0, "event[0].when", "expected a string"),
    (["event", 0, "when"], "mach_below:inf", "event[0].when", "finite"),
    (["event", 0, "do"], ["dynamics:glide"], "event[0].do", "ramp"),
    (["event", 0, "do"], ["dynamics:program"], "event[0].do", "pitch_program"),
    (["event", 0, "do"], ["jettison:payload"], "event[0].do", "last stage"),
    (["event", 0, "do"], ["ignite:payload"], "event[0].do", "no motor"),
    (["event", 0, "do"], ["pitch_rate_dps:fast"], "event[0].do", "not a number"),
    (["event", 0, "do"], ["explode"], "event[0].do", "unknown action"),
    (["event", 0, "do"], [], "event[0].do", "at least one"),
    (["event", 0, "do"], {"a": 1}, "event[0].do", "list of actions"),
    (["event", 0, "delay_s"], -1.0, "event[0].delay_s", ">= 0"),
    (["event", 0, "do_it"], ["stop"], "event[0].do_it", "unknown key"),
    (["event"], {"when": "apogee"}, "event", "[[event]]"),
    (["dispersion"], {"environment.atmosphere": {"sigma": 1.0}}, 'dispersion."environment.atmosphere"', "not a numeric"),
    (["dispersion"], {"launch.elevation_deg": {"sigma": -1.0}}, 'dispersion."launch.elevation_deg".sigma', ">= 0"),
    (["dispersion"], {"launch.elevation_deg": {"uniform": [86.0, 85.0]}}, 'dispersion."launch.elevation_deg".uniform', "low must be < high"),
    (["dispersion"], {"launch.elevation_deg": {"uniform": [85.0]}}, 'dispersion."launch.elevation_deg".uniform', "[low, high]"),
    (["dispersion"], {"launch.elevation_deg": {"sigma": 1.0, "low": 87.0, "high": 88.0}}, 'dispersion."launch.elevation_deg"', "outside"),
    (["dispersion"], {"launch.elevation_deg": {"sgma": 1.0}}, 'dispersion."launch.elevation_deg".sgma', "did you mean 'sigma'"),
    (["dispersion"], {"launch.elevation_deg": 0.3}, 'dispersion."launch.elevation_deg"', "inline table"),
    (["dispersion"], {"stage.boster.inert_mass_kg": {"sigma": 1.0}}, 'dispersion."stage.boster.inert_mass_kg"', "stage.booster.inert_mass_kg"),
    (["mission", "name"], 3, "mission.name", "expected a string"),
    (["mission", "author"], "me", "mission.author", "unknown key"),
    (["pitch_program"], {"time_s": [0, 1], "elevation_deg": [80]}, "pitch_program.elevation_deg", "lengths must match"),
]


@pytest.mark.parametrize("path, value, key, text", BAD_DICTS, ids=[f"{i}-{b[2]}" for i, b in enumerate(BAD_DICTS)])
def test_bad_dicts(path, value, key, text):
    err = error_of(mission_from_dict, _mutate(path, value), source="m.toml")
    assert key in str(err) and text in str(err), str(err)
    assert err.file == "m.toml"


def test_unknown_stage_in_condition_with_did_you_mean():
    err = error_of(mission_from_dict, _mutate(["event", 0, "when"], "burnout:boostr"))
    assert err.key == "event[0].when" and "did you mean 'booster'" in err.reason


def test_rail_exit_without_rail():
    raw = tomllib.loads((MISSIONS / "initial_state.toml").read_text())
    raw["event"][0]["when"] = "rail_exit"
    assert error_of(mission_from_dict, raw).key == "event[0].when"


def test_program_needs_pitch_program():
    raw = tomllib.loads((MISSIONS / "initial_state.toml").read_text())
    del raw["pitch_program"]
    assert error_of(mission_from_dict, raw).key == "initial_state.dynamics"


def test_constant_thrust_needs_isp():
    raw = _mutate(["stage", 0, "motor", "thrust"], _DELETE)
    raw["stage"][0]["motor"]["constant_thrust_N"] = 1000.0
    assert error_of(mission_from_dict, raw).key == "stage.booster.motor.isp_s"
    raw["stage"][0]["motor"]["isp_s"] = 250.0
    m = mission_from_dict(raw)
    assert m.stages[0].motor.constant_thrust_N == 1000.0 and m.stages[0].motor.thrust is None


def test_eng_header_gives_no_propellant(tmp_path):
    (tmp_path / "m.eng").write_text("X 10 10 P 0 0.1 me\n0.1 5\n0.5 0\n")
    raw = _mutate(["stage", 0, "motor", "thrust"], "m.eng")
    del raw["stage"][0]["motor"]["propellant_mass_kg"]
    err = error_of(mission_from_dict, raw, source=str(tmp_path / "m.toml"))
    assert err.key == "stage.booster.motor.propellant_mass_kg"


def test_missing_and_unreadable_files(tmp_path):
    assert "no such file" in str(error_of(load_mission, tmp_path / "nope.toml"))
    assert "folder" in str(error_of(load_mission, tmp_path))
    err = error_of(load_mission, "vsb30-v7")
    assert "did you mean 'vsb30-v07'" in str(err)
    (tmp_path / "latin1.toml").write_bytes(b'[mission]\nname = "\xe9"\n')
    assert "UTF-8" in str(error_of(load_mission, tmp_path / "latin1.toml"))


def test_csv_problems(tmp_path):
    src = str(tmp_path / "m.toml")
    cases = {
        "time_s,thrust_N\n": "no data rows",
        "": "empty",
        "time_s,thrst_N\n0,0\n1,1\n": "did you mean 'thrust_N'",
        "time_s,thrust_N\n0,0\n1\n": "line 3",
        "time_s,time_s\n0,0\n": "twice",
        "time_s,thrust_N\n0,0\n1,-1\n": ">= 0",
    }
    for text, expected in cases.items():
        (tmp_path / "t.csv").write_text(text)
        err = error_of(mission_from_dict, _mutate(["stage", 0, "motor", "thrust"], "t.csv"), source=src)
        assert "stage.booster.motor.thrust" in str(err) and expected in str(err), (text, str(err))
    (tmp_path / "cl.csv").write_text("mach,alpha_deg,value\n0,0,0\n0,5,0.1\n1,0,0\n")
    err = error_of(mission_from_dict, _mutate(["stage", 0, "aero", "cl"], "cl.csv"), source=src)
    assert "every (mach, alpha_deg) pair" in str(err)


# ---------------------------------------------------------------------------------------------
# Parameter paths and overrides

def test_override_strings_and_dict():
    m = load_mission("vsb30-v07", overrides=["launch.elevation_deg=85.5"])
    assert m.launch.elevation_deg == 85.5
    assert m.raw["launch"]["elevation_deg"] == 85.5
    m = load_mission("vsb30-v07", overrides=["integrator.method=adaptive",
                                             "stage.payload.aero.cd_scale = 1.2",
                                             "environment.rotation=false",
                                             'mission.description="x"',
                                             "event.2.delay_s=0.5"])
    assert m.integrator.method == "adaptive"
    assert m.stages[2].aero.cd_scale == 1.2
    assert m.environment.rotation is False
    assert m.description == "x"
    assert m.events[2].delay_s == 0.5
    m = load_mission(MINIMAL, overrides={"stage.booster.motor.thrust_scale": 1.1,  # absent key
                                         "window.mach_min": 5, "window.altitude_max_m": 1e4})
    assert m.stages[0].motor.thrust_scale == 1.1 and m.window.mach_min == 5.0


def test_bad_overrides():
    err = error_of(load_mission, "vsb30-v07", overrides=["launch.elevaton_deg=85"])
    assert "launch.elevaton_deg" in str(err) and "launch.elevation_deg" in str(err)
    err = error_of(load_mission, "vsb30-v07", overrides=["stage.S3.inert_mass_kg=1"])
    assert "stage.S3.inert_mass_kg" in str(err) and "did you mean 'stage.S3" in str(err)
    err = error_of(load_mission, "vsb30-v07", overrides=["event.7.delay_s=1"])
    assert "event.7.delay_s" in str(err)
    err = error_of(load_mission, "vsb30-v07", overrides=["launch.elevation_deg"])
    assert "PATH=VALUE" in str(err)
    err = error_of(load_mission, "vsb30-v07", overrides=["launch.elevation_deg=high"])
    assert "launch.elevation_deg" in str(err) and "expected a number" in str(err)
    err = error_of(load_mission, "vsb30-v07", overrides=["initial_state.altitude_m=1"])
    assert "initial_state.altitude_m" in str(err)
    assert error_of(load_mission, "vsb30-v07", overrides=["launch.elevation_deg=95"]).key == "launch.elevation_deg"
    err = error_of(load_mission, "vsb30-v07", overrides=["stage.payload.motor.thrust_scale=1.1"])
    assert err.key == "stage.payload.motor.thrust_scale" and "no [stage.motor]" in err.reason


def test_apply_overrides_leaves_raw_alone():
    raw = minimal_raw()
    new = apply_overrides(raw, ["launch.elevation_deg=80", "stage.booster.inert_mass_kg=90"])
    assert new["launch"]["elevation_deg"] == 80 and new["stage"][0]["inert_mass_kg"] == 90
    assert raw == minimal_raw()


def test_parse_value():
    assert parse_value("85.5") == 85.5 and parse_value("3") == 3
    assert parse_value("true") is True and parse_value('"x y"') == "x y"
    assert parse_value("adaptive") == "adaptive" and parse_value("1e3") == 1000.0
    assert parse_value("[1, 2]") == [1, 2]


def test_get_set_numeric_paths():
    raw = tomllib.loads((BUILTIN_DIR / "vsb30-v07.toml").read_text())
    assert get_path(raw, "launch.elevation_deg") == 85.7347
    assert get_path(raw, "stage.S31.motor.propellant_mass_kg") == 650.0
    assert get_path(raw, "stage.S31.aero.cl_scale") == 1.0        # default
    assert get_path(raw, "integrator.rtol") == spec.Integrator().rtol
    new = set_path(raw, "stage.S30.inert_mass_kg", 300.0)
    assert get_path(new, "stage.S30.inert_mass_kg") == 300.0
    assert get_path(raw, "stage.S30.inert_mass_kg") == 290.0        # the original is untouched
    paths = numeric_paths(raw)
    for p in ("launch.elevation_deg", "stage.payload.inert_mass_kg", "stage.S31.motor.thrust_scale",
              "stage.payload.aero.cd_scale", "event.0.delay_s", "window.mach_min", "integrator.step_s"):
        assert p in paths
    assert "environment.radius_m" not in paths                      # wgs84: radius unused
    assert "stage.payload.motor.thrust_scale" not in paths          # no motor
    assert all(isinstance(v, float) for v in paths.values())
    for p, v in paths.items():
        assert get_path(raw, p) == v
    with pytest.raises(InputError):
        get_path(raw, "launch.nope")
    with pytest.raises(InputError):
        set_path(raw, "dispersion.x", 1)


def _canon(obj):
    """Nested plain data of a dataclass tree (spec.Table holds arrays, so == does not work)."""
    if dataclasses.is_dataclass(obj):
        return tuple((f.name, _canon(getattr(obj, f.name))) for f in dataclasses.fields(obj)
                     if f.name != "raw")
    if isinstance(obj, np.ndarray):
        return ("array", obj.shape, obj.tolist())
    if isinstance(obj, (tuple, list)):
        return tuple(_canon(x) for x in obj)
    return obj


def test_every_numeric_path_round_trips():
    """Setting any numeric path to its own value leaves a valid, equal mission; changing it
    changes the mission."""
    m = load_mission("vsb30-hypersonic")
    ref = _canon(m)
    for path, value in numeric_paths(m.raw).items():
        again = mission_from_dict(set_path(m.raw, path, value), source=m.source)
        assert _canon(again) == ref, path
        if path.endswith(("_scale", "_kg", "_deg")):
            other = mission_from_dict(set_path(m.raw, path, value * 1.01 + 0.01), source=m.source)
            assert _canon(other) != ref, path


def test_input_hash():
    raw = minimal_raw()
    h = input_hash(raw)
    assert len(h) == 64 and h == input_hash(copy.deepcopy(raw))
    assert input_hash(set_path(raw, "launch.elevation_deg", 85.0)) != h
    m = load_mission(MISSIONS / "tables_csv.toml")
    assert input_hash(m) == input_hash(m.raw, base_dir=MISSIONS)


def test_input_hash_follows_table_files(tmp_path):
    (tmp_path / "t.csv").write_text("time_s,thrust_N\n0,0\n1,10\n")
    raw = _mutate(["stage", 0, "motor", "thrust"], "t.csv")
    h1 = input_hash(raw, base_dir=tmp_path)
    (tmp_path / "t.csv").write_text("time_s,thrust_N\n0,0\n1,11\n")
    assert input_hash(raw, base_dir=tmp_path) != h1


# ---------------------------------------------------------------------------------------------
# No traceback, whatever the input

_values = st.one_of(
    st.none(), st.booleans(), st.integers(-10**20, 10**20), st.floats(allow_nan=True),
    st.text(max_size=8), st.sampled_from(["burnout:booster", "t.csv", "x.eng", "time:1", "stop"]),
    st.lists(st.floats(-5, 5), max_size=4), st.dictionaries(st.text(max_size=4), st.integers(), max_size=2),
    st.lists(st.lists(st.integers(0, 3), max_size=3), max_size=3),
)


def _leaf_paths(d, prefix=()):
    items = d.items() if isinstance(d, dict) else enumerate(d)
    for k, v in items:
        yield prefix + (k,)
        if isinstance(v, (dict, list)):
            yield from _leaf_paths(v, prefix + (k,))


_RAW = minimal_raw()
_RAW["dispersion"] = {"launch.elevation_deg": {"sigma": 0.3}}
_RAW["window"] = {"mach_min": 5.0, "altitude_max_m": 1e4}
_PATHS = list(_leaf_paths(_RAW))


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.tuples(st.sampled_from(_PATHS), _values), min_size=1, max_size=3))
def test_fuzz_only_input_errors(changes):
    raw = copy.deepcopy(_RAW)
    for path, value in changes:
        d = raw
        try:
            for p in path[:-1]:
                d = d[p]
            d[path[-1]] = value
        except (KeyError, IndexError, TypeError):
            continue
    try:
        mission_from_dict(raw, source="fuzz.toml")
    except InputError as exc:
        assert not exc.reason.startswith("invalid mission ("), exc.reason  # the safety net: a bug


# ---------------------------------------------------------------------------------------------
# lhvts missions

def _lhvts(*args):
    return clirun.run([sys.executable, "-m", "lhvts", *args], capture_output=True, text=True,
                      timeout=60)


def test_cli_missions():
    out = _lhvts("missions")
    assert out.returncode == 0, out.stderr
    names = [line.split()[0] for line in out.stdout.splitlines()]
    assert "vsb30-v07" in names and "vsb30-hypersonic" in names
    out = _lhvts("missions", "--path", "vsb30-v07")
    assert out.returncode == 0
    assert Path(out.stdout.strip()) == BUILTIN_DIR / "vsb30-v07.toml"
    out = _lhvts("missions", "--path", "nope")
    assert out.returncode == 2
    assert "Traceback" not in out.stderr and "nope" in out.stderr
