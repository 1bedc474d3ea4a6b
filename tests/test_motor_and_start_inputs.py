"""Inputs as engineers give them: RASP .eng header masses, headerless two-column CSV tables,
and the initial state as speed or Mach, flight path angle and angle of attack."""

from __future__ import annotations

import copy
import math
from pathlib import Path

import numpy as np
import pytest

from lhvts import cli
from lhvts.core import layout as L
from lhvts.core.compile import compile_mission
from lhvts.errors import InputError
from lhvts.flight import simulate
from lhvts.input import load_mission, mission_from_dict
from lhvts.studies.batch import run_batch

MISSIONS = Path(__file__).parent / "missions"
ENG = MISSIONS / "eng_case.toml"      # case.eng: propellant 2.0 kg, total 3.5 kg, 150 N s


# ---- RASP .eng header: the case mass and the propellant mass

def test_eng_case_mass_is_added_to_the_inert_mass():
    """Oracle: the hand-written header (propellant 2.0 kg, total 3.5 kg): lift-off mass =
    10 + 1.5 + 2.0 kg, burnout mass 11.5 kg, and delta-v = (I/m_p) ln(m0/m1) with I = 150 N s
    read off the curve by hand (Tsiolkovsky, no gravity, m_dot proportional to thrust)."""
    tr = simulate(load_mission(ENG))
    assert tr["mass_kg"][0] == pytest.approx(13.5, abs=1e-12)
    assert tr["mass_kg"][-1] == pytest.approx(11.5, abs=1e-12)
    assert tr["speed_inertial_mps"][-1] == pytest.approx(150.0 / 2.0 * math.log(13.5 / 11.5), rel=1e-9)
    assert not [w for w in tr.summary()["warnings"] if "RASP header" in w]


def test_eng_case_already_in_the_inert_mass():
    """Oracle: the header again: with motor_case_in_inert the mass is 10 + 2.0 kg."""
    tr = simulate(load_mission(ENG, ["stage.rocket.motor.motor_case_in_inert=true"]))
    assert tr["mass_kg"][0] == pytest.approx(12.0, abs=1e-12)


def test_propellant_mass_given_on_purpose_wins_over_the_header_without_a_warning(capsys, tmp_path):
    """Oracle: the header (propellant 2.0 kg, total 3.5 kg, so a 1.5 kg case): a mission that
    gives propellant_mass_kg = 2.1 (RocketPy's M1670 case: header and curve disagree) flies
    10 + 1.5 + 2.1 = 13.6 kg at lift-off and 11.5 kg after burnout, with no warning about the
    header, neither in the summary nor on stderr of `lhvts run`."""
    tr = simulate(load_mission(ENG, ["stage.rocket.motor.propellant_mass_kg=2.1"]))
    assert tr["mass_kg"][0] == pytest.approx(13.6, abs=1e-12)
    assert tr["mass_kg"][-1] == pytest.approx(11.5, abs=1e-12)
    assert not [w for w in tr.summary()["warnings"] if "RASP header" in w]
    rc = cli.main(["run", str(ENG), "--set", "stage.rocket.motor.propellant_mass_kg=2.1", "--json",
                   "--out", str(tmp_path / "out")])
    assert rc == 0
    assert "RASP header" not in capsys.readouterr().err


def test_eng_header_total_below_propellant_is_an_error(tmp_path):
    """Oracle: a total mass below the propellant mass is no motor: an error naming the key."""
    (tmp_path / "bad.eng").write_text("X 54 400 0 2.0 1.0 Test\n0 10\n1 0\n")
    raw = {"initial_state": {"altitude_m": 0.0}, "environment": {"atmosphere": "none"},
           "stage": [{"name": "r", "inert_mass_kg": 1.0, "motor": {"thrust": "bad.eng"}}]}
    with pytest.raises(InputError) as info:
        mission_from_dict(raw, source=str(tmp_path / "m.toml"))
    assert info.value.key == "stage.r.motor.thrust" and "less than its propellant" in info.value.reason


# ---- two-column numeric CSV without a header row (RocketPy's drag curves)

def test_headerless_two_column_csv_is_read_as_axis_and_value():
    """Oracle: the file's own numbers: (mach, value) = (0, 0.40), (1, 0.70), (3, 0.40); a warning
    says how the file was read."""
    raw = {"stage": [{"name": "b", "inert_mass_kg": 10.0, "motor": {
               "thrust": {"time_s": [0, 1], "thrust_N": [100.0, 0.0]}, "propellant_mass_kg": 1.0},
           "aero": {"reference_area_m2": 0.01, "cd": "cd_headerless.csv"}}]}
    m = mission_from_dict(raw, source=str(MISSIONS / "m.toml"))
    cd = m.stages[0].aero.cd
    assert cd.axes == ("mach",)
    np.testing.assert_array_equal(cd.grid[0], [0.0, 1.0, 3.0])
    np.testing.assert_array_equal(cd.values, [0.40, 0.70, 0.40])
    assert any("no header row" in w and "(mach, value)" in w for w in m.warnings)


# ---- [initial_state] as speed or Mach, flight path angle, angle of attack

def _state_raw(**state):
    return {"environment": {"atmosphere": "us1976", "rotation": False,
                            "wind": {"altitude_m": [0, 20000], "east_mps": [20.0, 20.0]}},
            "initial_state": {"altitude_m": 10000.0, **state},
            "integrator": {"max_time_s": 1.0, "output_step_s": 0.5},
            "stage": [{"name": "b", "inert_mass_kg": 10.0,
                       "aero": {"reference_area_m2": 0.01, "cd": {"mach": [0], "value": [0.3]}}}]}


A_10KM = 299.53   # speed of sound at 10 km, U.S. Standard Atmosphere 1976 (published)


@pytest.mark.parametrize("direction", ["east", "west"])
def test_speed_and_angles_recovered_from_the_flown_state(direction):
    """Oracle: the flight's first sample, computed by the observer from the state vector:
    |v_E| = speed, the Earth-relative flight path angle, the sign of the east component by the
    direction, and alpha (of the axis above v_A, with the wind) as given."""
    tr = simulate(mission_from_dict(_state_raw(speed_mps=600.0, flight_path_angle_deg=30.0,
                                               alpha_deg=4.0, direction=direction)))
    ve, vu = tr["velocity_east_mps"][0], tr["velocity_up_mps"][0]
    assert math.hypot(ve, vu) == pytest.approx(600.0, rel=1e-12)
    assert math.copysign(1.0, ve) == (1.0 if direction == "east" else -1.0)
    assert tr["flight_path_angle_air_deg"][0] == pytest.approx(30.0, abs=1e-9)
    assert tr["alpha_deg"][0] == pytest.approx(4.0, abs=1e-9)
    # the wind: the axis is not 34 deg above the horizon but alpha above the air-relative velocity
    assert abs(tr["elevation_deg"][0] - 34.0) > 0.3


def test_mach_times_the_speed_of_sound_is_the_speed():
    """Oracle: Mach 2 at 10 km is 2 x 299.53 m/s (published speed of sound, 1976), Earth-relative."""
    m = mission_from_dict(_state_raw(mach=2.0, flight_path_angle_deg=-10.0))
    tr = simulate(m)
    speed = math.hypot(tr["velocity_east_mps"][0], tr["velocity_up_mps"][0])
    assert speed == pytest.approx(2.0 * A_10KM, rel=2e-5)
    assert tr["flight_path_angle_air_deg"][0] == pytest.approx(-10.0, abs=1e-9)


def test_components_keep_their_meaning_and_paths():
    """Oracle: the components as written, and their paths still in the engine's parameters."""
    c = compile_mission(mission_from_dict(_state_raw(velocity_east_mps=300.0, velocity_up_mps=40.0,
                                                     elevation_deg=10.0)))
    assert (c.P[L.P_START_VE_MPS], c.P[L.P_START_VU_MPS], c.P[L.P_START_ELEV_DEG]) == (300.0, 40.0, 10.0)
    assert "initial_state.velocity_east_mps" in c.paths and "initial_state.elevation_deg" in c.paths


def test_mach_without_a_speed_of_sound_is_an_error():
    """Oracle: a vacuum has no speed of sound: Mach cannot give a speed."""
    raw = _state_raw(mach=2.0, flight_path_angle_deg=0.0)
    raw["environment"] = {"atmosphere": "none"}
    with pytest.raises(InputError) as info:
        mission_from_dict(raw)
    assert info.value.key == "initial_state.mach" and "speed of sound" in info.value.reason


def test_new_keys_are_parameters_of_set_and_studies():
    """Oracle: the same conversion per flight: a study over mach and alpha_deg (re-validated per
    flight) flies what a mission written with those values flies; --set likewise."""
    m = mission_from_dict(_state_raw(mach=2.0, flight_path_angle_deg=30.0, alpha_deg=4.0))
    c = compile_mission(m)
    assert "initial_state.velocity_east_mps" not in c.paths     # not the file's numbers here
    assert "initial_state.elevation_deg" not in c.paths
    r = run_batch(m, {"initial_state.mach": [1.5, 3.0], "initial_state.alpha_deg": [0.0, -2.0]})
    for i, (mach, alpha) in enumerate([(1.5, 0.0), (3.0, -2.0)]):
        one = simulate(mission_from_dict(_state_raw(mach=mach, flight_path_angle_deg=30.0,
                                                    alpha_deg=alpha)), record=False).summary()
        assert r.summary(i)["final"] == pytest.approx(one["final"], rel=1e-12)
    raw = copy.deepcopy(m.raw)
    from lhvts.input import apply_overrides
    tr = simulate(mission_from_dict(apply_overrides(raw, ["initial_state.flight_path_angle_deg=45"])))
    assert tr["flight_path_angle_air_deg"][0] == pytest.approx(45.0, abs=1e-9)
