"""The weathercocking point mass (dynamics.turning_frame = "weathercock", the default): the axis
along the air-relative velocity, alpha 0, beside the paper's manoeuvre (turning_frame = "air")."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import lhvts
from lhvts.spec import Action, Condition, Dynamics, Environment, Event, InitialState, Integrator
from lhvts.spec import Aero, Mission, Stage

from helpers import table, vsb30

CROSSWIND_MPS = 10.0   # air moving north below 10 km: "upwind" is south


def _flight(frame, wind_north=0.0, method="adaptive"):
    m = vsb30(method=method, frame=frame)
    if wind_north:
        env = dataclasses.replace(
            m.environment, wind_north=table("altitude_m", [0.0, 10e3, 10.1e3, 400e3],
                                            [wind_north, wind_north, 0.0, 0.0]))
        m = dataclasses.replace(m, environment=env)
    return lhvts.simulate(m)


def test_still_air_weathercock_is_the_paper_manoeuvre_bit_for_bit():
    """Oracle: at alpha 0 the paper's turning rate b x a_perp / u_axial is the rate of v_A's
    direction, and in still air the rail exit is at alpha 0 (the Earth-relative velocity is
    along the rail), so the weathercock frame flies the paper's RK4 + Eq. 10 scheme itself:
    the same trajectory to the last bit."""
    a = _flight("weathercock", method="rk4").summary()
    b = _flight("air", method="rk4").summary()
    for key in ("apogee", "impact"):
        for q in ("altitude_m", "downrange_m", "time_s"):
            if q in a[key]:
                assert a[key][q] == b[key][q], (key, q)


def test_default_frame_is_weathercock():
    """Oracle: the documented default of [dynamics] turning_frame."""
    assert Dynamics().turning_frame == "weathercock"
    from lhvts.input import load_mission
    assert load_mission("vsb30-v07").dynamics.turning_frame == "weathercock"


def test_crosswind_weathercock_lands_upwind_air_frame_downwind():
    """Oracle (sign, from the kinematics): a crosswind toward the north gives the rail-exit
    air-relative velocity a southward part; the weathercocking axis turns onto it, so the thrust
    pushes south and the impact moves upwind (south, latitude < still air's 0). The paper's
    manoeuvre keeps the rail-exit normal components, does not turn into the wind and drifts
    downwind (north). The weathercock shift is the larger (the thrust, not only the drag)."""
    still = _flight("weathercock").summary()["impact"]["latitude_deg"]
    assert abs(still) < 1e-9                                 # an equatorial flight to the east
    wc = _flight("weathercock", CROSSWIND_MPS)
    air = _flight("air", CROSSWIND_MPS)
    lat_wc = wc.summary()["impact"]["latitude_deg"]
    lat_air = air.summary()["impact"]["latitude_deg"]
    assert lat_wc < still - 1e-4                             # upwind by more than 11 m
    assert lat_air > still                                   # downwind
    assert abs(lat_wc - still) > abs(lat_air - still)
    # the warning names the bound once
    w = [x for x in wc.summary()["warnings"] if "weathercocks instantly" in x]
    assert len(w) == 1
    assert any("does not turn the axis into the wind" in x for x in air.summary()["warnings"])
    assert not [x for x in _flight("weathercock").summary()["warnings"] if "wind" in x]


def test_weathercock_axis_follows_the_air_velocity_in_wind():
    """Oracle: the definition, alpha 0: after rail exit the recorded total angle of attack
    stays at 0 (to the integrator's tolerance) in the wind, while the paper's frame keeps the
    rail-exit angle (a few degrees in a 10 m/s crosswind at a ~60 m/s rail exit: a sideslip,
    out of the pitch plane)."""
    wc = _flight("weathercock", CROSSWIND_MPS)
    air = _flight("air", CROSSWIND_MPS)
    t_exit = wc.summary()["rail_exit"]["time_s"]
    for traj, small in ((wc, True), (air, False)):
        t, alt = np.asarray(traj["time_s"]), np.asarray(traj["altitude_m"])
        sel = (t > t_exit + 0.01) & (t < 59.0) & (alt < 9e3)
        a_tot = np.asarray(traj["alpha_total_deg"])[sel]     # a crosswind: a sideslip
        if small:
            assert a_tot.max() < 1e-3
        else:
            assert a_tot.max() > 1.0


def test_initial_state_turning_starts_at_alpha_zero():
    """Oracle: the definition: an initial state in the turning phase with its axis 10 deg off
    the air-relative velocity starts the weathercock phase at alpha 0 (the axis on v_A), the
    air frame at the given 10 deg."""
    def fly(frame):
        m = Mission(name="wc", stages=(Stage("body", 100.0, None,
                                             Aero(0.05, cd=table("mach", [0, 10], [0.3, 0.3]))),),
                    environment=Environment(),
                    launch=None,
                    initial_state=InitialState(altitude_m=1000.0, velocity_east_mps=300.0,
                                               velocity_up_mps=0.0, elevation_deg=10.0,
                                               dynamics="turning"),
                    integrator=Integrator(method="adaptive", output_step_s=0.5, max_time_s=5.0),
                    dynamics=Dynamics(turning_frame=frame))
        return lhvts.simulate(m)
    assert abs(fly("weathercock")["alpha_deg"][0]) < 1e-9
    assert fly("air")["alpha_deg"][0] == pytest.approx(10.0, abs=1e-6)


def test_turning_frame_action_weathercock_aligns():
    """Oracle: the definition: a turning_frame:weathercock action in a turning phase flown in
    the trim frame at 5 deg takes the axis onto v_A at once (alpha 0 from then on)."""
    m = Mission(name="wc", stages=(Stage("body", 100.0, None,
                                         Aero(0.05, cd=table("mach", [0, 10], [0.3, 0.3]))),),
                environment=Environment(), launch=None,
                initial_state=InitialState(altitude_m=1000.0, velocity_east_mps=300.0,
                                           velocity_up_mps=0.0, elevation_deg=5.0,
                                           dynamics="turning"),
                integrator=Integrator(method="adaptive", output_step_s=0.5, max_time_s=4.0),
                dynamics=Dynamics(turning_frame="trim"),
                events=(Event(Condition("time", 2.0),
                              (Action("turning_frame", dynamics="weathercock"),)),))
    h = lhvts.simulate(m)
    t, a = np.asarray(h["time_s"]), np.asarray(h["alpha_deg"])
    assert a[t < 1.9] == pytest.approx(5.0, abs=1e-4)
    assert np.abs(a[t > 2.1]).max() < 1e-4                 # the integrator's drift only
