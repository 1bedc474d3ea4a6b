"""The air-breathing motor ([stage.airbreathing], core/airbreathing.py): fuel flow from the
captured air, thrust from a thrust coefficient or a specific impulse, the operability limits
(unstart, restart), exhaustion and shutdown, and the engine-off twin."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from lhvts.flight import simulate
from lhvts.spec import (Action, AirBreathing, Aero, Condition, Environment, Event, InitialState,
                        Integrator, Mission, Stage, Table)

R = 6371000.0
RHO = 0.02             # kg/m^3, the uniform atmosphere
V0 = 2000.0            # m/s
A_C = 0.25             # capture area, m^2
F_ST = 0.0292          # hydrogen
G0 = 9.80665


def table(axes: dict, values) -> Table:
    """A table with named axes (dict order: the first axis outermost)."""
    return Table(tuple(axes), tuple(np.asarray(v, float) for v in axes.values()),
                 np.asarray(values, float))


def _uniform_env(**kw):
    """A uniform atmosphere (exponential, scale height 1e15 m: rho constant to 1e-11 over the
    flight), no gravity, no rotation, a spherical Earth."""
    return Environment(earth="sphere", radius_m=R, gravity="constant", g0_mps2=kw.pop("g0", 0.0),
                       rotation=False, atmosphere="exponential", rho0_kgpm3=RHO,
                       scale_height_m=kw.pop("scale_height_m", 1e15), **kw)


def _cruise(engine: AirBreathing, *, cd=None, sref=0.125, method="rk4", tmax=30.0, events=None,
            inert=400.0, env=None, state=None, step=0.01, out=0.05):
    """A vehicle flying horizontally at V0 from 20 km; its engine ignites at t = 0. With
    cd = C_T A_c / S_ref the thrust cancels the drag: speed, q and the flow stay constant."""
    cd_val = 0.0 if cd is None else cd
    aero = Aero(reference_area_m2=sref, cd=table({"mach": [0.0]}, [cd_val]))
    st = Stage("vehicle", inert, aero=aero, airbreathing=engine)
    if events is None:
        events = (Event(Condition("time", 0.0), (Action("ignite", stage="vehicle"),)),)
    if state is None:
        state = InitialState(altitude_m=20000.0, speed_mps=V0, flight_path_angle_deg=0.0,
                             dynamics="free", pitch_rate_dps=0.0)
    return Mission(name="cruise", stages=(st,), environment=env or _uniform_env(), launch=None,
                   initial_state=state, events=tuple(events),
                   integrator=Integrator(step_s=step, output_step_s=out, max_time_s=tmax,
                                         method=method))


def _engine(**kw):
    base = dict(fuel_mass_kg=2.0, capture_area_m2=A_C, stoichiometric_fuel_air_ratio=F_ST,
                thrust_coefficient=table({"mach": [0.0, 10.0], "equivalence_ratio": [0.0, 2.0]},
                                         [[0.5, 0.5], [0.5, 0.5]]),
                equivalence_ratio=0.8, capture_efficiency=0.9)
    base.update(kw)
    return AirBreathing(**base)


def _block(tr):
    return tr.summary()["airbreathing"]["vehicle"]


@pytest.mark.parametrize("method", ["rk4", "adaptive"])
def test_constant_thrust_coefficient_in_level_flight_closed_form(method):
    """Oracle (closed form): thrust = drag (C_T A_c = CD S_ref) holds the speed, so q, the air
    flow and the fuel flow are constant: F = C_T q A_c at every sample; m_dot = phi f_st rho V A_c
    eta; the fuel is gone at t_ign + m_f / m_dot (the located exhaustion, to 1e-7 s); fuel used
    = m_f; burn time and the delta-v of the thrust integral(F / m) = (F / m_dot) ln(m0 / m1)."""
    ab = _engine()
    tr = simulate(_cruise(ab, cd=0.5 * A_C / 0.125, method=method))
    q = 0.5 * RHO * V0 ** 2
    flow = 0.8 * F_ST * RHO * V0 * A_C * 0.9
    t_exh = ab.fuel_mass_kg / flow
    b = _block(tr)
    assert b["ignition_time_s"] == 0.0
    assert b["burn_end_time_s"] == pytest.approx(t_exh, abs=1e-7)
    assert b["burn_time_s"] == pytest.approx(t_exh, abs=1e-7)
    assert b["fuel_used_kg"] == pytest.approx(ab.fuel_mass_kg, rel=1e-9)
    assert b["fuel_left_kg"] == pytest.approx(0.0, abs=1e-9)
    f = 0.5 * q * A_C
    m0 = 400.0 + ab.fuel_mass_kg
    assert b["delta_v_mps"] == pytest.approx(f / flow * math.log(m0 / 400.0), rel=1e-8)
    assert b["mean_net_acceleration_mps2"] == pytest.approx(0.0, abs=1e-9)
    assert b["min_net_acceleration_mps2"] == pytest.approx(0.0, abs=1e-9)
    assert b["unstarts"] == 0
    on = tr["time_s"] < t_exh - 1e-6
    assert on.sum() > 50
    np.testing.assert_allclose(tr["thrust_N"][on], 0.5 * tr["dynamic_pressure_Pa"][on] * A_C, rtol=1e-12)
    np.testing.assert_allclose(tr["thrust_N"][on], f, rtol=1e-9)
    np.testing.assert_allclose(tr["fuel_flow_kgps"][on], flow, rtol=1e-9)
    np.testing.assert_allclose(tr["captured_air_flow_kgps"][on], RHO * V0 * A_C * 0.9, rtol=1e-9)
    assert np.all(tr["engine_state"][on] == 1.0)
    np.testing.assert_allclose(tr["equivalence_ratio"][on], 0.8)
    after = tr["time_s"] > t_exh + 1e-6
    assert np.all(tr["thrust_N"][after] == 0.0) and np.all(tr["engine_state"][after] == 0.0)
    np.testing.assert_allclose(tr["speed_air_mps"][on], V0, rtol=1e-9)     # held
    ev = [e for e in tr.summary()["events"] if e["event"] == "event[0]"]
    assert len(ev) == 1


@pytest.mark.parametrize("method", ["rk4", "adaptive"])
def test_isp_form_thrust_over_flow_is_the_table_and_fuel_is_conserved(method):
    """Oracles: thrust / (fuel flow g0) equals the Isp table at every sample, interpolated
    independently (scipy's RegularGridInterpolator, bilinear at the sample's Mach and phi; the
    exponential atmosphere's isothermal speed of sound gives the Mach); fuel used +
    fuel left = the load; the fuel left equals the load minus the trapezoid integral of the
    history's fuel-flow column (fine output step)."""
    isp = table({"mach": [0.0, 4.0, 8.0], "equivalence_ratio": [0.0, 1.0]},
                [[3500.0, 3000.0], [3300.0, 2900.0], [3000.0, 2500.0]])
    ab = _engine(thrust_coefficient=None, isp_s=isp, fuel_mass_kg=50.0,
                 equivalence_ratio=None,
                 equivalence_ratio_schedule=table({"time_s": [0.0, 4.0, 8.0]}, [0.3, 1.0, 0.6]))
    env = _uniform_env(g0=9.8, scale_height_m=7000.0)       # climbing through a real gradient
    state = InitialState(altitude_m=20000.0, speed_mps=V0, flight_path_angle_deg=20.0,
                         dynamics="free", pitch_rate_dps=0.0)
    tr = simulate(_cruise(ab, cd=0.2, method=method, env=env, state=state, tmax=12.0, out=0.01))
    b = _block(tr)
    on = tr["engine_state"] == 1.0
    assert on.sum() > 500
    from scipy.interpolate import RegularGridInterpolator
    phi = tr["equivalence_ratio"][on]
    grid = RegularGridInterpolator((isp.grid[0], isp.grid[1]), isp.values)
    expect = grid(np.column_stack([tr["mach"][on], phi]))
    got = tr["thrust_N"][on] / (tr["fuel_flow_kgps"][on] * G0)
    np.testing.assert_allclose(got, expect, rtol=1e-12)
    np.testing.assert_allclose(phi, np.interp(tr["time_s"][on], [0, 4, 8], [0.3, 1.0, 0.6]),
                               rtol=1e-12)
    assert b["fuel_used_kg"] + b["fuel_left_kg"] == pytest.approx(50.0, rel=1e-14)
    # the smallest net acceleration while started: taken at the step ends, which the 0.01 s
    # samples of this RK4 flight are; the mean (integral over the started time) lies above it
    a = tr["net_acceleration_mps2"][on]
    if method == "rk4":
        assert b["min_net_acceleration_mps2"] == pytest.approx(float(a.min()), rel=1e-9)
    assert b["min_net_acceleration_mps2"] <= b["mean_net_acceleration_mps2"]
    t, w = tr["time_s"], np.nan_to_num(tr["fuel_flow_kgps"])
    used = float(np.sum(0.5 * (w[1:] + w[:-1]) * np.diff(t)))
    assert b["fuel_used_kg"] == pytest.approx(used, rel=2e-5)


Q_MIN = 500.0         # Pa; q is 1292 Pa at the ignition of the climb below


def _unstart_flight(restart: bool, method="rk4"):
    """Up at 60 deg through an exponential atmosphere (H = 7 km) under gravity: q falls below
    q_min on the way up and rises above it again on the way down."""
    env = _uniform_env(g0=9.8, scale_height_m=7000.0)
    state = InitialState(altitude_m=20000.0, speed_mps=1500.0, flight_path_angle_deg=60.0,
                         dynamics="turning")
    ab = _engine(fuel_mass_kg=500.0, q_min_Pa=Q_MIN, restart=restart)
    events = (Event(Condition("time", 0.5), (Action("ignite", stage="vehicle"),)),)
    return simulate(_cruise(ab, cd=0.1, method=method, env=env, state=state, tmax=400.0,
                            events=events, out=0.5))


@pytest.mark.parametrize("restart", [False, True])
def test_below_q_min_the_engine_unstarts_and_restarts_when_allowed(restart):
    """Oracles: the unstart is logged where q crosses q_min (the history's row at the event
    instant: q = q_min to 1e-6); no thrust and no flow while q < q_min; with restart = true the
    engine starts again where q returns above q_min (logged there), without it stays off."""
    tr = _unstart_flight(restart)
    s = tr.summary()
    ev = [e for e in s["events"] if e["event"].startswith(("unstart:", "restart:"))]
    assert ev[0]["event"] == "unstart: vehicle's engine below q_min_Pa"
    rows = {round(float(t), 9): i for i, t in enumerate(tr["time_s"])}
    for e in ev:
        i = rows[round(e["time_s"], 9)]
        assert tr["dynamic_pressure_Pa"][i] == pytest.approx(Q_MIN, rel=1e-6)
    low = tr["dynamic_pressure_Pa"] < Q_MIN * (1 - 1e-6)
    assert np.all(tr["thrust_N"][low] == 0.0) and np.all(tr["fuel_flow_kgps"][low] == 0.0)
    assert np.all(tr["engine_state"][low & (tr["time_s"] > 1.0)] == 2.0)
    late = (tr["time_s"] > ev[0]["time_s"] + 1.0) & ~low
    assert late.any()
    b = s["airbreathing"]["vehicle"]
    if restart:
        assert [e["event"] for e in ev] == ["unstart: vehicle's engine below q_min_Pa",
                                            "restart: vehicle's engine back inside its limits"]
        assert np.all(tr["engine_state"][late] == 1.0) and np.all(tr["thrust_N"][late] > 0)
    else:
        assert len(ev) == 1
        assert np.all(tr["engine_state"][late] == 2.0) and np.all(tr["thrust_N"][late] == 0.0)
    assert b["unstarts"] == 1
    assert b["unstart_events"] == [{"time_s": ev[0]["time_s"], "reason": "below q_min_Pa"}]


def test_ignition_outside_the_limits_is_an_unstart_at_ignition():
    """Oracle: q at ignition (0.5 rho V^2 = 40 kPa) is above q_max = 30 kPa, so the engine never
    starts: no thrust, one unstart at the ignition time with that reason."""
    ab = _engine(q_max_Pa=30000.0)
    tr = simulate(_cruise(ab, cd=0.0, tmax=5.0))
    b = _block(tr)
    assert b["unstarts"] == 1 and b["burn_time_s"] == 0.0
    assert b["unstart_events"] == [{"time_s": 0.0, "reason": "above q_max_Pa at ignition"}]
    assert np.all(tr["thrust_N"] == 0.0)
    assert b["reason"] == "the engine never ran inside its limits (no thrust)"


@pytest.mark.parametrize("method", ["rk4", "adaptive"])
def test_engine_off_equals_the_mission_without_the_engine_bit_for_bit(method):
    """Oracle: phi = 0 (no flow, no thrust) flies the same trajectory as the mission without
    [stage.airbreathing] whose inert mass carries the fuel (399.5 + 0.5 = 400 exactly), the
    ignition replaced by a no-op action at the same instant (aero_config back to the stage's
    own aerodynamics): every history column of the trajectory identical, bit for bit."""
    isp = table({"mach": [0.0, 8.0], "equivalence_ratio": [0.0, 1.0]}, [[3000.0, 3000.0],
                                                                         [3000.0, 3000.0]])
    ab = _engine(thrust_coefficient=None, isp_s=isp, fuel_mass_kg=0.5, equivalence_ratio=0.0)
    env = _uniform_env(g0=9.8, scale_height_m=7000.0)
    state = InitialState(altitude_m=20000.0, speed_mps=V0, flight_path_angle_deg=30.0,
                         dynamics="turning")
    on = simulate(_cruise(ab, cd=0.3, method=method, env=env, state=state, inert=399.5,
                          tmax=60.0))
    plain = _cruise(ab, cd=0.3, method=method, env=env, state=state, inert=400.0, tmax=60.0,
                    events=(Event(Condition("time", 0.0),
                                  (Action("aero_config", stage="vehicle", target="default"),)),))
    plain = replace(plain, stages=(replace(plain.stages[0], airbreathing=None),))
    off = simulate(plain)
    for col in ("time_s", "x_m", "y_m", "z_m", "vx_mps", "vy_mps", "vz_mps", "mass_kg", "drag_N",
                "altitude_m"):
        np.testing.assert_array_equal(on[col], off[col])
    assert on.summary()["apogee"] == off.summary()["apogee"]


def test_shutdown_ends_the_burn_at_its_event():
    """Oracle: shutdown:vehicle at t = 2 s ends the burn there (burn end, burnout: event, no
    thrust after it); fuel used = m_dot * 2 s (constant flow, closed form)."""
    ab = _engine()
    events = (Event(Condition("time", 0.0), (Action("ignite", stage="vehicle"),)),
              Event(Condition("time", 2.0), (Action("shutdown", stage="vehicle"),)),
              Event(Condition("burnout", stage="vehicle"), (Action("stop"),)))
    tr = simulate(_cruise(ab, cd=0.5 * A_C / 0.125, events=events))
    b = _block(tr)
    flow = 0.8 * F_ST * RHO * V0 * A_C * 0.9
    assert b["burn_end_time_s"] == 2.0
    assert b["fuel_used_kg"] == pytest.approx(2.0 * flow, rel=1e-9)
    assert tr["time_s"][-1] == pytest.approx(2.0)


def test_engine_off_twin_gives_the_window_without_the_engine():
    """Oracle: the engine-off twin is the mission flown with the engine disabled, so its window
    equals that of the same mission with phi = 0 (an Isp engine: no flow, no thrust) flown on
    its own."""
    from lhvts.spec import Window
    isp = table({"mach": [0.0, 8.0], "equivalence_ratio": [0.0, 1.0]}, [[3000.0, 3000.0],
                                                                         [3000.0, 3000.0]])
    ab = _engine(fuel_mass_kg=3.0, thrust_coefficient=None, isp_s=isp, capture_area_m2=0.05)
    env = Environment(earth="sphere", radius_m=R, gravity="constant", g0_mps2=9.8,
                      rotation=False, atmosphere="us1976")
    state = InitialState(altitude_m=30000.0, speed_mps=V0, flight_path_angle_deg=-20.0,
                         dynamics="turning")
    m = replace(_cruise(ab, cd=0.4, env=env, state=state, tmax=40.0, out=0.002),
                window=Window(mach_min=2.0, altitude_max_m=29000.0, altitude_min_m=22000.0))
    tr = simulate(m)
    b = _block(tr)
    m0 = replace(m, stages=(replace(m.stages[0], airbreathing=replace(ab, equivalence_ratio=0.0)),))
    d0 = simulate(m0).summary()["window"]["descent"]["duration_s"]
    assert b["window_duration_engine_off_s"] == pytest.approx(d0, abs=1e-9)
    # the thrust (1.2 kN at the window's top) is below the drag (2 kN): the vehicle loses less
    # speed and crosses the altitude band sooner, so the engine shortens this window
    assert b["window_duration_s"] < b["window_duration_engine_off_s"]
    # inside the window (the engine burns throughout it): its started time is the window's,
    # its mean net acceleration the history's (trapezoid over the window's samples, 2 ms apart,
    # the edges interpolated)
    w = tr.summary()["window"]["descent"]
    assert b["window_burn_time_s"] == pytest.approx(w["duration_s"], abs=1e-9)
    t, a = tr["time_s"], tr["net_acceleration_mps2"]
    t0, t1 = w["time_start_s"], w["time_end_s"]
    inside = (t > t0) & (t < t1)
    ti = np.concatenate(([t0], t[inside], [t1]))
    ai = np.concatenate(([np.interp(t0, t, a)], a[inside], [np.interp(t1, t, a)]))
    mean = float(np.sum(0.5 * (ai[1:] + ai[:-1]) * np.diff(ti))) / (t1 - t0)
    assert b["window_net_acceleration_mps2"] == pytest.approx(mean, rel=1e-5)
