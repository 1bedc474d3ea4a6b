"""Propulsion: the thrust table's time window, burnout at propellant exhaustion, the ambient
pressure correction of sea-level and vacuum tables (docs/model.md)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from helpers import table
from lhvts.core.compile import compile_mission
from lhvts.flight import run_compiled, simulate
from lhvts.spec import (Aero, Environment, InitialState, Integrator, Mission, Motor, Stage)

G0 = 9.80665
R = 6371000.0


def _burn(motor, inert=100.0, atmosphere="none", altitude=1e5, tmax=40.0, step=0.01, aero=None):
    """A vertical burn from rest with no gravity (constant gravity 0)."""
    env = Environment(earth="sphere", radius_m=R, gravity="constant", g0_mps2=0.0, rotation=False,
                      atmosphere=atmosphere)
    return Mission(name="burn", stages=(Stage("stage", inert, motor, aero),), environment=env,
                   launch=None, initial_state=InitialState(altitude_m=altitude, elevation_deg=90.0),
                   integrator=Integrator(step_s=step, output_step_s=0.5, max_time_s=tmax))


def _trapezoid(t, f):
    t, f = np.asarray(t, float), np.asarray(f, float)
    return float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(t)))


# ---- task: thrust is zero outside its table

def test_table_starting_late_delivers_only_its_impulse():
    """Oracle: a table starting at 0.5 s delivers its trapezoid integral I and burns exactly the
    propellant m_p (m_dot proportional to thrust), so delta-v = (I/m_p) ln(m0/m1) (Tsiolkovsky
    with c = I/m_p, no gravity); nothing moves before 0.5 s. Clamped interpolation gave 5 kN
    for 0.5 s with no mass burned: 2.5 kN s more."""
    t = [0.5, 1.0, 3.0, 4.0]
    f = [5e3, 8e3, 8e3, 0.0]
    tr = simulate(_burn(Motor(100.0, thrust=table("time_s", t, f))))
    impulse = _trapezoid(t, f)
    assert tr["speed_inertial_mps"][-1] == pytest.approx(impulse / 100.0 * math.log(200 / 100), rel=1e-9)
    assert tr["mass_kg"][-1] == pytest.approx(100.0, abs=1e-9)          # burned = propellant
    early = tr["time_s"] < 0.5
    assert early.sum() >= 1 and np.all(tr["thrust_N"][early] == 0.0)
    assert np.all(tr["speed_inertial_mps"][early] == 0.0)


def test_table_ending_with_thrust_stops_thrust_and_mass_flow_at_its_end():
    """Oracle: a table ending at 4000 N (Isp mass model, m_dot = F/(Isp g0)) stops at its last
    point: the mass burned is I/(Isp g0) and stays so (mass constant after the table), and
    delta-v = Isp g0 ln(m0/m1) (Tsiolkovsky, no gravity)."""
    t = [0.0, 2.0, 6.0]
    f = [4e3, 6e3, 4e3]
    isp = 220.0
    tr = simulate(_burn(Motor(150.0, thrust=table("time_s", t, f), isp_s=isp), tmax=12.0))
    burned = _trapezoid(t, f) / (isp * G0)
    m0, m1 = 250.0, 250.0 - burned
    assert tr["mass_kg"][-1] == pytest.approx(m1, rel=1e-12)
    assert tr["speed_inertial_mps"][-1] == pytest.approx(isp * G0 * math.log(m0 / m1), rel=1e-9)
    late = tr["time_s"] > 6.0
    assert late.sum() >= 2 and np.all(tr["thrust_N"][late] == 0.0)


# ---- task: propellant exhaustion ends thrust

def _exhaustion_time(t, f, impulse):
    """The time the table has delivered ``impulse``, by bisection on a fine trapezoid sum
    (independent of the engine's quadratic root)."""
    lo, hi = t[0], t[-1]
    fine = np.linspace(t[0], t[-1], 200001)
    cum = np.concatenate(([0.0], np.cumsum(0.5 * np.diff(fine) * (np.interp(fine[1:], t, f)
                                                               + np.interp(fine[:-1], t, f)))))
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if np.interp(mid, fine, cum) < impulse:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


@pytest.mark.parametrize("scale", [1.0, 2.0, 3.5])
def test_isp_motor_exhausted_by_thrust_scale_burns_out(scale):
    """Oracle: with m_dot = scale F/(Isp g0), the propellant is gone when scale * impulse =
    m_p Isp g0; from then on no thrust: the impulse delivered is m_p Isp g0 and delta-v =
    Isp g0 ln(m0/(m0 - m_p)) (Tsiolkovsky in vacuum, gravity 0); burnout at the exhaustion
    instant found by bisection. (Before the fix a scale of 2 kept thrusting on an empty tank.)
    Scale 1 exhausts at the table's end: the table's own end stays the burnout."""
    t = [0.0, 1.0, 6.0, 10.0]
    f = [0.0, 2000.0, 1000.0, 1000.0]
    isp, prop, inert = 200.0, 12500.0 / (200.0 * G0), 20.0    # scale 1: gone at exactly 10 s
    c = compile_mission(_burn(Motor(prop, thrust=table("time_s", t, f), isp_s=isp), inert=inert,
                              tmax=15.0, step=0.01))
    P = c.P.copy()
    P[c.paths["stage.stage.motor.thrust_scale"]] = scale          # as a study sets it
    tr = run_compiled(c, P=P)
    dv = isp * G0 * math.log((inert + prop) / inert)
    assert tr["speed_inertial_mps"][-1] == pytest.approx(dv, rel=1e-9)
    t_b = 10.0 if scale == 1.0 else _exhaustion_time(t, f, prop * isp * G0 / scale)
    assert tr.summary()["burnouts"]["stage"]["time_s"] == pytest.approx(t_b, abs=1e-6)
    assert tr.summary()["burnouts"]["stage"]["mass_kg"] == pytest.approx(inert, rel=1e-12)
    after = tr["time_s"] > t_b + 1e-6
    assert after.sum() >= 2 and np.all(tr["thrust_N"][after] == 0.0)


def test_propellant_table_reaching_zero_ends_thrust():
    """Oracle: 1 kN while an explicit table empties m_p = 10 kg linearly over 5 s (the thrust
    table runs to 10 s): thrust ends at 5 s, and delta-v = int_0^5 F/(m0 - 2t) dt =
    (F/2) ln(m0/(m0 - 10)) in closed form (no gravity)."""
    motor = Motor(10.0, thrust=table("time_s", [0.0, 10.0], [1000.0, 1000.0]),
                  propellant_remaining=table("time_s", [0.0, 5.0], [10.0, 0.0]))
    tr = simulate(_burn(motor, inert=40.0, tmax=12.0))
    assert tr.summary()["burnouts"]["stage"]["time_s"] == pytest.approx(5.0, abs=1e-12)
    assert tr["speed_inertial_mps"][-1] == pytest.approx(500.0 * math.log(50.0 / 40.0), rel=1e-9)


# ---- task: sea-level thrust curves corrected with altitude

US1976_PRESSURE_PA = {0.0: 101325.0, 11000.0: 22699.9, 20000.0: 5529.3, 30000.0: 1197.0}
"""U.S. Standard Atmosphere 1976, Table I (geometric altitude), five significant digits."""


def _thrust_at(altitude, **motor):
    aero = Aero(1.0, cd=table("mach", [0.0], [0.0]))
    m = _burn(Motor(1000.0, thrust=table("time_s", [0.0, 10.0], [2e4, 2e4]), **motor),
              inert=1e7, atmosphere="us1976", altitude=altitude, tmax=1.0, aero=aero)
    return simulate(m)["thrust_N"][0]          # at ignition, at the initial altitude


@pytest.mark.parametrize("h", sorted(US1976_PRESSURE_PA))
def test_sea_level_table_gains_thrust_with_altitude(h):
    """Oracle: hand computation F = F_table + (101325 Pa - p(h)) A_exit with p(h) from the
    published 1976 standard atmosphere; at sea level F_table exactly."""
    f = _thrust_at(h, nozzle_exit_area_m2=0.1)
    assert f == pytest.approx(2e4 + (101325.0 - US1976_PRESSURE_PA[h]) * 0.1, abs=0.01)
    if h == 0.0:
        assert f == 2e4


def test_sea_level_table_with_its_own_reference_pressure():
    """Oracle: hand computation F = F_table + (p_ref - p(h)) A_exit, p_ref given (a test stand
    at 11 km), p(h) published: at 11 km F_table, at 20 km 0.1 (22699.9 - 5529.3) more."""
    assert _thrust_at(11000.0, nozzle_exit_area_m2=0.1, reference_pressure_Pa=22699.9) == \
        pytest.approx(2e4, abs=0.01)
    assert _thrust_at(20000.0, nozzle_exit_area_m2=0.1, reference_pressure_Pa=22699.9) == \
        pytest.approx(2e4 + 0.1 * (22699.9 - 5529.3), abs=0.01)


@pytest.mark.parametrize("h", [0.0, 20000.0])
def test_vacuum_table_loses_p_a_exit(h):
    """Oracle: hand computation F = F_vac - p(h) A_exit with p(h) published (1976)."""
    f = _thrust_at(h, thrust_is_vacuum=True, nozzle_exit_area_m2=0.1)
    assert f == pytest.approx(2e4 - US1976_PRESSURE_PA[h] * 0.1, abs=0.01)
