"""Events, staging, failures and absent quantities of the flight engine. Oracles: the event
times and masses the mission defines, the event conditions themselves (altitude, Mach, radial
velocity at the located instant), and an independent integrator (adaptive vs RK4)."""

from __future__ import annotations

import numpy as np
import pytest

from helpers import coast_mission, table, vsb30
from lhvts.errors import FlightError
from lhvts.flight import simulate
from lhvts.spec import (Action, Condition, Environment, Event, Integrator, Launch, Mission, Motor,
                        Stage, Aero)


@pytest.fixture(scope="module")
def flight():
    return simulate(vsb30())


def _at(tr, t):
    """Rows of the time history at instant t (before and after the events that fire then)."""
    idx = np.nonzero(np.abs(np.asarray(tr["time_s"]) - t) < 1e-9)[0]
    return idx


def test_burnout_and_staging_land_exactly_on_their_times(flight):
    """Oracle: the mission's own times: S31 burns out at the end of its table (13.5 s), S30 ignites
    at 15 s and burns out 29 s later, S30 is dropped at 59 s."""
    ev = {e["event"]: e["time_s"] for e in flight.events}
    assert ev["event[0]"] == 13.5          # burnout:S31 -> jettison:S31
    assert ev["event[1]"] == 15.0
    assert ev["event[2]"] == 59.0
    s = flight.summary()
    assert s["burnouts"]["S31"]["time_s"] == 13.5
    assert s["burnouts"]["S30"]["time_s"] == 44.0


def test_jettison_mass_jumps_by_exactly_the_inert_mass(flight):
    """Oracle: mass bookkeeping: the burned-out stage leaves with exactly its inert mass
    (S31 380 kg at 13.5 s, S30 290 kg at 59 s); the propellant is all burned."""
    m = np.asarray(flight["mass_kg"])
    for t, inert, after in ((13.5, 380.0, 290 + 880 + 400), (59.0, 290.0, 400.0)):
        i = _at(flight, t)
        assert len(i) >= 2
        assert m[i[0]] - m[i[-1]] == pytest.approx(inert, abs=1e-9)
        assert m[i[-1]] == pytest.approx(after, abs=1e-9)


def test_apogee_located_where_radial_velocity_changes_sign(flight):
    """Oracle: the definition of apogee, radial velocity = 0: the velocity-up component at the
    located instant is zero to 1e-6 s worth of vertical acceleration (~1e-5 m/s)."""
    s = flight.summary()
    i = _at(flight, s["apogee"]["time_s"])
    assert len(i) >= 1
    x, y = flight["x_m"][i[0]], flight["y_m"][i[0]]
    vx, vy = flight["vx_mps"][i[0]], flight["vy_mps"][i[0]]
    v_r = (x * vx + y * vy) / np.hypot(x, y)
    assert abs(v_r) < 1e-5                 # g * 1e-6 s
    assert s["apogee"]["altitude_m"] == pytest.approx(np.max(flight["altitude_m"]), abs=1e-6)


def test_impact_at_altitude_zero(flight):
    """Oracle: impact is altitude 0 on the way down: located to < 1 mm."""
    s = flight.summary()
    assert abs(s["final"]["altitude_m"]) < 1e-3
    assert s["impact"]["time_s"] == s["final"]["time_s"]


def test_altitude_and_mach_events_fire_at_their_condition():
    """Oracle: the condition itself: at the located instant the altitude is the threshold (to
    1 mm) and the Mach number is the threshold (to 1e-6); delays add exactly."""
    extra = (Event(Condition("altitude_below", 30000.0), (), delay_s=0.0),
             Event(Condition("mach_above", 3.0), (), delay_s=0.0),
             Event(Condition("apogee"), (Action("pitch_rate_dps", value=0.0),), delay_s=12.5))
    tr = simulate(vsb30(extra_events=extra))
    ev = {e["event"]: e["time_s"] for e in tr.events}
    t_alt = ev["event[3]"]
    t_mach = ev["event[4]"]
    i = _at(tr, t_alt)[0]
    assert tr["altitude_m"][i] == pytest.approx(30000.0, abs=1e-3)
    assert tr["velocity_up_mps"][i] < 0
    j = _at(tr, t_mach)[0]
    assert tr["mach"][j] == pytest.approx(3.0, abs=1e-6)
    assert ev["event[5]"] == pytest.approx(tr.summary()["apogee"]["time_s"] + 12.5, abs=1e-9)


def test_adaptive_and_rk4_agree_on_vsb30_to_one_metre():
    """Oracle: two different integrators of the same equations (RK4 at 0.01 s with the continuous
    turning form, Dormand-Prince 5(4) at rtol 1e-10): apogee and range within 1 m. (The paper's
    between-step Eq. 10 rotation is first order: it differs by ~3 m at 0.01 s, halving with the
    step: see test_engine_physics.)"""
    a = simulate(vsb30(scheme="continuous"), record=False).summary()
    b = simulate(vsb30(method="adaptive", rtol=1e-10), record=False).summary()
    assert abs(a["apogee"]["altitude_m"] - b["apogee"]["altitude_m"]) < 1.0
    assert abs(a["impact"]["downrange_m"] - b["impact"]["downrange_m"]) < 1.0
    assert b["cost"]["rhs_calls"] < a["cost"]["rhs_calls"] / 10


def test_cost_is_reported(flight):
    """Oracle: RK4 needs 4 right-hand sides a step (plus event location): the counts agree."""
    c = flight.summary()["cost"]
    assert c["steps"] > 40000
    assert 4 * c["steps"] <= c["rhs_calls"] < 4.2 * c["steps"]
    assert c["engine_s"] > 0


def test_vehicle_that_never_leaves_the_rail_raises():
    """Oracle: thrust (5 kN) below the weight of 1000 kg: the vehicle cannot move: a clear error,
    not a flight."""
    weak = Stage("weak", 800.0, Motor(200.0, thrust=table("time_s", [0, 1, 10], [0, 5e3, 0])),
                 Aero(0.1, cd=table("mach", [0, 5], [0.4, 0.4])))
    m = Mission(name="weak", stages=(weak,), launch=Launch(0.0, 85.0, 10.0),
                integrator=Integrator(max_time_s=100.0))
    with pytest.raises(FlightError, match="never leaves the rail"):
        simulate(m)


def test_absent_quantities_are_none_not_zero():
    """Oracle: a flight stopped at 20 s never reaches apogee, impact or a descent: those are
    None; a flight ending at max time has no impact."""
    s = simulate(vsb30(extra_events=(Event(Condition("time", 20.0), (Action("stop"),)),)),
                 record=False).summary()
    assert s["apogee"]["altitude_m"] is None and s["apogee"]["time_s"] is None
    assert s["impact"]["time_s"] is None and s["impact"]["downrange_m"] is None
    assert s["max_dynamic_pressure_descent"]["value_Pa"] is None
    assert s["max_mach_descent"]["value"] is None
    assert s["final"]["time_s"] == 20.0
    s2 = simulate(coast_mission(tmax=100.0), record=False).summary()
    assert s2["impact"]["time_s"] is None
    assert s2["final"]["time_s"] == pytest.approx(100.0)


def test_time_history_is_immutable(flight):
    """The result is immutable (the project's standard: simulate(mission) -> Trajectory)."""
    with pytest.raises(ValueError):
        flight["altitude_m"][0] = 1.0


def test_crossing_at_a_step_end_is_not_lost():
    """Oracle: the event's own definition (closed form). `above:time_s:50` crosses zero exactly
    at 50 s, where the RK4 steps of 0.01 s end: the event function ends a step within round-off
    of zero on the armed side, and the crossing must still fire (located at 50 s), with both
    integrators (it was lost before: the next step no longer saw a definite sign)."""
    import copy

    from lhvts.flight import resolve, simulate
    from lhvts.input import mission_from_dict
    base = resolve("vsb30-v07", [])
    for method in ("rk4", "adaptive"):
        raw = copy.deepcopy(dict(base.raw))
        raw["event"] = list(raw["event"]) + [{"when": "above:time_s:50", "do": ["stop"]}]
        raw["integrator"] = {**raw.get("integrator", {}), "method": method}
        tr = simulate(mission_from_dict(raw, source=base.source), record=False)
        times = [e["time_s"] for e in tr.events if e["event"] == f"event[{len(raw['event']) - 1}]"]
        assert len(times) == 1 and abs(times[0] - 50.0) < 1e-9, (method, times)
        assert abs(tr.summary()["final"]["time_s"] - 50.0) < 1e-9
