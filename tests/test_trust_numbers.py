"""Trustworthy numbers: every headline figure located on the integrator's own step, independent
of the output settings; no flight through the Earth; the edge cases of the hostile test (the
numbers in the test names are those of the issue's list).

Oracles, per test: the invariance of a located quantity under the output grid (it is never read
from samples); closed forms (vacuum Kepler apogee, circular-orbit ground speed, free fall); the
window's definition (its top is the band's top where the vehicle is above the Mach minimum
there); the convergence order of RK4; a brute-force maximum over a 0.001 s history.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import lhvts
from helpers import coast_mission, table, vacuum_env
from lhvts.errors import FlightError, InputError
from lhvts.spec import (Action, Condition, Event, InitialState, Integrator, Mission, Motor, Stage,
                        Aero)

FAST = {"integrator.method": "adaptive"}
HEADLINE = ("apogee.altitude_m", "impact.downrange_m", "max_dynamic_pressure_descent.value_Pa",
            "max_dynamic_pressure_ascent.value_Pa", "max_mach_descent.value",
            "max_mach_ascent.value", "window.descent.altitude_top_m",
            "window.descent.altitude_bottom_m", "window.descent.time_start_s",
            "window.descent.time_end_s", "window.mach_at_altitude_max")


def _get(d, key):
    for part in key.split("."):
        d = d[part]
    return d


def _summary(mission, overrides=None, record=False):
    return lhvts.simulate(mission, overrides=overrides or {}, record=record).summary()


def _strip(s):
    s = dict(s)
    s.pop("cost")
    return s


# ---- 1, 2: located extrema and window edges, independent of the output grid

@pytest.mark.parametrize("method", ["adaptive", "rk4"])
def test_1_summary_does_not_depend_on_the_output_step(method):
    """Oracle: invariance. The summary (every figure) is the same whether the history is
    recorded every 0.01 s or every 100 s, or not at all: it is never read from samples (before:
    max q 689.6 kPa instead of 862.8 at output_step_s = 10, and no window)."""
    base = {"integrator.method": method}
    ref = _strip(_summary("vsb30-v07", base, record=False))
    for out in (0.01, 10.0, 100.0):
        got = _strip(_summary("vsb30-v07", {**base, "integrator.output_step_s": out}, record=True))
        assert got == ref, out
    assert ref["max_dynamic_pressure_descent"]["value_Pa"] == pytest.approx(862.8e3, rel=1e-3)
    assert ref["window"]["descent"] is not None


def test_1_located_max_q_bounds_a_fine_history():
    """Oracle: brute force. The located maximum is at least the largest value of a 0.001 s
    history and within 1e-5 of it (RK4 at 0.01 s)."""
    tr = lhvts.simulate("vsb30-v07", overrides={"integrator.output_step_s": 0.001,
                                                "integrator.max_time_s": 600.0})
    s = tr.summary()
    t, q, mach = tr["time_s"], tr["dynamic_pressure_Pa"], tr["mach"]
    late = t > s["apogee"]["time_s"]
    qmax = q[late].max()
    assert s["max_dynamic_pressure_descent"]["value_Pa"] >= qmax * (1 - 1e-12)
    assert s["max_dynamic_pressure_descent"]["value_Pa"] == pytest.approx(qmax, rel=1e-5)
    ok = late & (q >= 100.0) & np.isfinite(mach)
    assert s["max_mach_descent"]["value"] == pytest.approx(mach[ok].max(), rel=1e-5)


def test_2_window_top_is_the_band_top_when_the_vehicle_is_faster_there():
    """Oracle: the window's definition. With mach_min = 6.5 the vehicle is above Mach 6.5 at
    30 km on the way down, so the window starts exactly at the band's top, 30 000 m (before:
    29 852 m, an interpolation between samples mixing Mach and metres); the time is the
    located crossing of 30 km, to 1 ms, for any output step."""
    s = _summary("vsb30-v07", {**FAST, "window.mach_min": 6.5})
    w = s["window"]["descent"]
    assert w["altitude_top_m"] == pytest.approx(30000.0, abs=1.0)
    s2 = _summary("vsb30-v07", {**FAST, "window.mach_min": 6.5, "integrator.output_step_s": 7.0},
                  record=True)
    assert s2["window"]["descent"]["time_start_s"] == pytest.approx(w["time_start_s"], abs=1e-3)


@settings(max_examples=12, deadline=None, derandomize=True)
@given(out=st.floats(0.001, 100.0), alt=st.floats(20e3, 120e3), ve=st.floats(500.0, 3000.0),
       vu=st.floats(-500.0, 2000.0))
def test_property_summary_invariant_under_the_output_step(out, alt, ve, vu):
    """Oracle: invariance, on generated coasting flights (vacuum, the adaptive integrator): the
    summary of a recorded flight at any output step equals the unrecorded one."""
    m = coast_mission(alt=alt, ve=ve, vu=vu, method="adaptive", tmax=2000.0, output_step_s=1.0)
    ref = _strip(_summary(m))
    import dataclasses
    m2 = dataclasses.replace(m, integrator=dataclasses.replace(m.integrator, output_step_s=out))
    assert _strip(_summary(m2, record=True)) == ref


# ---- 3, 16: the ground and the rail

def test_3_a_vehicle_that_never_leaves_the_rail_is_an_error_whatever_the_events_do():
    """Oracle: the rail. With 1 % thrust the vehicle never lifts off; the timed dynamics:free of
    the file does not release it (before: it fell to -807 km with exit 0)."""
    with pytest.raises(FlightError) as info:
        _summary("vsb30-v07", {"stage.S31.motor.thrust_scale": 0.01,
                               "stage.S30.motor.thrust_scale": 0.01})
    assert "rail" in str(info.value)
    with pytest.raises(FlightError):
        _summary("vsb30-v07", {"stage.payload.inert_mass_kg": 1e6})


def test_3_a_start_on_the_ground_at_rest_ends_there():
    """Oracle: the ground. An initial state at altitude 0 at rest impacts at t = 0; nothing is
    reported below the ground."""
    m = coast_mission(alt=0.0, ve=0.0, vu=0.0, method="adaptive", env=vacuum_env())
    s = _summary(m)
    assert s["impact"]["time_s"] == 0.0
    assert s["final"]["altitude_m"] >= 0.0


def test_3_no_flight_passes_through_the_earth():
    """Oracle: the ground. Without atmosphere the vehicle lands (before: it passed the Earth's
    centre and left at 11 500 km/s); the impact is the located crossing of altitude 0."""
    tr = lhvts.simulate("vsb30-v07", overrides={**FAST, "environment.atmosphere": "none"})
    s = tr.summary()
    assert s["impact"]["time_s"] is not None
    assert min(tr["altitude_m"]) >= -1e-6
    assert abs(s["final"]["altitude_m"]) < 1e-3


def test_16_max_time_on_the_rail_says_what_happened():
    """Oracle: the event log: lift-off happened at 0.04 s; a flight cut at 0.5 s on the rail is
    an error that names max_time_s, not 'never leaves the rail'."""
    with pytest.raises(FlightError) as info:
        _summary("vsb30-v07", {"integrator.max_time_s": 0.5})
    assert "max_time_s" in str(info.value) and "never" not in str(info.value)


# ---- 4: every apogee

def test_4_every_apogee_is_an_event_and_the_highest_is_the_summarys():
    """Oracle: vacuum Kepler arcs. A body coasting up from 100 km at 1 km/s has a first apogee
    at 100 + v^2/(2 g) km (constant g = 9.80665); a motor lit after it lifts it higher: both
    apogees are logged; the summary's is the highest; the descent starts after it."""
    g = 9.80665
    env = vacuum_env(gravity="constant", g0=g)
    motor = Motor(500.0, constant_thrust_N=3.0e5, isp_s=300.0)
    body = Stage("body", 500.0, motor, Aero(0.1, cd=table("mach", [0.0, 10.0], [0.3, 0.3])))
    m = Mission(name="relight", stages=(body,), environment=env, launch=None,
                initial_state=InitialState(altitude_m=100e3, velocity_up_mps=1000.0,
                                           dynamics="free"),
                integrator=Integrator(method="adaptive", max_time_s=2000.0),
                events=(Event(Condition("time", 150.0), (Action("ignite", stage="body"),)),))
    tr = lhvts.simulate(m)
    apogees = [e["time_s"] for e in tr.events if e["event"] == "apogee"]
    assert len(apogees) == 2
    first = 100e3 + 1000.0 ** 2 / (2 * g)
    alt_at = np.interp(apogees, tr["time_s"], tr["altitude_m"])
    assert alt_at[0] == pytest.approx(first, abs=1.0)
    s = tr.summary()
    assert s["apogee"]["time_s"] == pytest.approx(apogees[1], abs=1e-9)
    assert s["apogee"]["altitude_m"] > first + 100e3


# ---- 6: no rail

def test_6_a_zero_length_rail_is_no_rail():
    """Oracle: the launcher. Without a rail the vehicle rests until its thrust would lift it
    (the vertical acceleration crosses zero, not only the axial one), leaves the launcher there
    (rail exit = lift-off), never slides backwards or below the ground (before: it slid back,
    the axis swung to 90 deg, range -18.8 km); at zero speed the point-mass gravity turn tips it
    over at once, which the rail-exit speed warning says (with the attitude hold off: the hold,
    on by default, keeps the axis to 15 m/s, tests/test_trust_third_pass_engine.py)."""
    tr = lhvts.simulate("vsb30-v07", overrides={**FAST, "launch.rail_length_m": 0.0,
                                               "launch.hold_attitude_until_speed_mps": 0.0})
    s = tr.summary()
    assert min(tr["downrange_m"]) >= -1e-6 and min(tr["altitude_m"]) >= -1e-9
    lift = next(e["time_s"] for e in tr.events if e["event"] == "lift-off")
    assert s["rail_exit"]["time_s"] == pytest.approx(lift, abs=1e-9)
    m = tr["mass_kg"][0]
    weight_at = np.interp(lift, tr["time_s"], tr["thrust_N"]) * math.sin(math.radians(85.7347))
    assert weight_at == pytest.approx(m * 9.79, rel=5e-3)
    assert any("rail exit speed" in w for w in s["warnings"])


# ---- 7: tolerances and hidden crossings

def test_7_a_loose_adaptive_tolerance_is_refused():
    """Oracle: the accepted range. rtol = 0.05 tunnelled through the Earth; above 1e-3 it is
    refused with a message naming the key."""
    with pytest.raises(InputError) as info:
        _summary("vsb30-v07", {"integrator.rtol": 0.05})
    assert info.value.key == "integrator.rtol"


def test_7_an_event_under_a_peak_fires():
    """Oracle: the located max q. dynamic_pressure_above at 862 000 Pa fires on the adaptive
    flight although no step ends above it (the peak is 862.8 kPa inside a step), and at a time
    before the peak's."""
    from lhvts.input import load_mission, mission_from_dict
    from lhvts.input import builtin_path
    import tomllib
    raw = tomllib.loads(builtin_path("vsb30-v07").read_text())
    raw["integrator"]["method"] = "adaptive"
    raw["event"].append({"when": "dynamic_pressure_above:862000", "do": ["turning_frame:air"]})
    m = mission_from_dict(raw, source="q.toml")
    tr = lhvts.simulate(m)
    s = tr.summary()
    n = len(raw["event"]) - 1
    fired = [e["time_s"] for e in tr.events if e["event"] == f"event[{n}]"]
    assert len(fired) == 1
    assert fired[0] < s["max_dynamic_pressure_descent"]["time_s"]
    del load_mission


# ---- 8: unbounded lift

def test_8_unbounded_lift_is_an_error_not_a_flight():
    """Oracle: energy. A lift slope of -50 per rad drove the vehicle to 5.6e14 m/s with exit 0;
    a speed above three escape speeds ends the flight as an error."""
    with pytest.raises(FlightError) as info:
        _summary("vsb30-hypersonic", {"stage.payload.aero.cl_alpha_per_rad": -50.0})
    assert "speed" in str(info.value) or "non-finite" in str(info.value)


def test_8_alpha_beyond_90_deg_is_warned():
    """Oracle: the warning's definition: a pitch rate that turns the lifting vehicle past 90 deg
    of angle of attack is flagged (before: alpha 40-160 deg with a linear CL and no warning)."""
    s = _summary("vsb30-hypersonic-pitch-rate", {"event.2.do.2": -0.3})
    assert any("beyond 90 deg" in w for w in s["warnings"])
    assert any("lift slope" in w for w in s["warnings"])


# ---- 11: the RK4 step is the step asked for

def test_11_the_rk4_step_is_not_capped_by_the_output_step():
    """Oracle: convergence order. RK4 at 0.2, 0.1 and 0.05 s give different apogees (before:
    identical, the step capped at the output step), converging: the differences shrink."""
    ap = [_summary("vsb30-v07", {"integrator.step_s": h, "integrator.output_step_s": 0.1,
                                 "dynamics.turning_scheme": "continuous"})["apogee"]["altitude_m"]
          for h in (0.2, 0.1, 0.05)]
    assert ap[0] != ap[1] != ap[2]
    assert abs(ap[2] - ap[1]) < abs(ap[1] - ap[0])


def test_11_an_output_step_shorter_than_the_step_is_interpolated():
    """Oracle: the grid. RK4 at 0.1 s with output every 0.02 s records the 0.02 s grid."""
    tr = lhvts.simulate("vsb30-v07", overrides={"integrator.step_s": 0.1,
                                                "integrator.output_step_s": 0.02,
                                                "integrator.max_time_s": 2.0})
    t = tr["time_s"]
    grid = t[np.isclose(t / 0.02, np.round(t / 0.02), atol=1e-6)]
    assert len(grid) >= 95


# ---- 13: downrange keeps growing

def test_13_downrange_is_continuous_past_half_a_circumference():
    """Oracle: a circular orbit over a non-rotating sphere: the sub-point moves at
    v R/(R + h); downrange grows past 20 037 km without wrapping (before: -17 104 km)."""
    r_e, h = 6371e3, 300e3
    v = math.sqrt(3.986004418e14 / (r_e + h))
    m = coast_mission(alt=h, ve=v, vu=0.0, method="adaptive", tmax=4000.0, output_step_s=10.0,
                      env=vacuum_env(radius_m=r_e))
    tr = lhvts.simulate(m)
    dr = tr["downrange_m"]
    assert np.all(np.diff(dr) > 0)
    assert dr[-1] == pytest.approx(v * r_e / (r_e + h) * tr["time_s"][-1], rel=1e-6)
    assert dr[-1] > 20037e3
    assert any("max_time_s" in w for w in tr.summary()["warnings"])


# ---- 12: the air-relative turning frames see the wind

@pytest.mark.parametrize("wind", [0.0, 10.0, -25.0])
def test_12_trim_frame_holds_alpha_to_the_air_relative_velocity(wind):
    """Oracle: the trim frame's definition: the axis follows v_A at constant alpha, so a glide
    started along v_A keeps alpha = 0 to 1e-3 deg (the integration tolerance) in a steady wind
    that varies with altitude
    (before: 0 to 10 deg of drift in 10 m/s)."""
    from lhvts.spec import Dynamics, Environment
    env = Environment(atmosphere="us1976",
                      wind=table("altitude_m", [0.0, 20e3, 40e3], [0.0, wind, 0.5 * wind]))
    body = Stage("glider", 400.0, None, Aero(0.1, cd=table("mach", [0.0, 10.0], [0.3, 0.3]),
                                             cl_alpha_per_rad=2.0))
    m = Mission(name="trim", stages=(body,), environment=env, launch=None,
                initial_state=InitialState(altitude_m=30e3, velocity_east_mps=1500.0,
                                           velocity_up_mps=-100.0, dynamics="turning"),
                dynamics=Dynamics(turning_frame="trim"),
                integrator=Integrator(method="adaptive", max_time_s=60.0, output_step_s=1.0))
    tr = lhvts.simulate(m)
    alpha = tr["alpha_deg"][np.isfinite(tr["alpha_deg"])]
    assert np.max(np.abs(alpha)) < 1e-3


def test_implied_isp_outside_100_500_s_is_warned():
    """Oracle: Isp = impulse / (propellant g0): the V07's S31 table (about 1.59 MN s) over its
    propellant is a plausible ~250 s; ten times the propellant implies ~25 s: a warning naming
    the stage and the number."""
    ok = _summary("vsb30-v07", FAST)
    assert not [w for w in ok["warnings"] if "implies Isp" in w]
    from lhvts.input import load_mission
    m = load_mission("vsb30-v07", {**FAST})
    prop = m.stages[0].motor.propellant_mass_kg
    s = _summary("vsb30-v07", {**FAST, "stage.S31.motor.propellant_mass_kg": prop * 10})
    texts = [w for w in s["warnings"] if "implies Isp" in w]
    assert len(texts) == 1 and "S31" in texts[0]


# ---- the ground at the launch site (issue 12, item 5)

def test_a_launch_from_a_high_site_lands_at_the_site_altitude():
    """Oracle: the definition of the ground: a launch from a 1400 m site impacts where the
    altitude is 1400 m (the default ground is the launch altitude); an explicit ground altitude
    of 0 m flies on to sea level, later and farther."""
    s = _summary("vsb30-v07", {**FAST, "launch.altitude_m": 1400.0})
    assert s["final"]["altitude_m"] == pytest.approx(1400.0, abs=1e-3)
    s0 = _summary("vsb30-v07", {**FAST, "launch.altitude_m": 1400.0,
                                "environment.ground_altitude_m": 0.0})
    assert s0["final"]["altitude_m"] == pytest.approx(0.0, abs=1e-3)
    assert s0["impact"]["time_s"] > s["impact"]["time_s"]
    assert s0["impact"]["downrange_m"] > s["impact"]["downrange_m"]


def test_7_an_altitude_just_below_the_apogee_is_crossed():
    """Oracle: the located apogee. altitude_above at 1 m below the apogee fires, before the
    apogee: the step truncated at the apogee reveals the crossing the full step hid."""
    import tomllib
    from lhvts.input import builtin_path, mission_from_dict
    apo = _summary("vsb30-v07", FAST)["apogee"]
    raw = tomllib.loads(builtin_path("vsb30-v07").read_text())
    raw["integrator"]["method"] = "adaptive"
    raw["event"].append({"when": f"altitude_above:{apo['altitude_m'] - 1.0}",
                         "do": ["turning_frame:air"]})
    tr = lhvts.simulate(mission_from_dict(raw, source="a.toml"))
    n = len(raw["event"]) - 1
    fired = [e["time_s"] for e in tr.events if e["event"] == f"event[{n}]"]
    assert len(fired) == 1 and fired[0] < apo["time_s"]
