"""The propellant mass as a state of the integration (one slot per stage after the built-in and
extra states, d/dt = -m_dot of the motor model), burnout where it is exhausted or where the
thrust curve ends, and the n-D tables the motor models read (docs/engine-layout.md)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from helpers import table
from lhvts.core import layout as L
from lhvts.core.compile import compile_mission
from lhvts.core.tables import interpn, pack_nd
from lhvts.flight import run_compiled, simulate
from lhvts.spec import (Action, Condition, Environment, Event, InitialState, Integrator, Mission,
                        Motor, Stage)

G0 = 9.80665
R = 6371000.0
INERT = 100.0


ROOT_TOL_S = 1e-10    # the event search's location tolerance (core/integrate/events.py)


def _burn(motor, method="rk4", tmax=60.0, step=0.01, inert=INERT, events=()):
    """A burn from rest at 100 km, no gravity (constant gravity 0), no atmosphere."""
    env = Environment(earth="sphere", radius_m=R, gravity="constant", g0_mps2=0.0, rotation=False,
                      atmosphere="none")
    return Mission(name="burn", stages=(Stage("stage", inert, motor),), environment=env,
                   events=tuple(events),
                   launch=None, initial_state=InitialState(altitude_m=1e5, elevation_deg=90.0),
                   integrator=Integrator(step_s=step, output_step_s=0.5, max_time_s=tmax,
                                         method=method))


def _trapezoid(t, f):
    t, f = np.asarray(t, float), np.asarray(f, float)
    return float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(t)))


def _speed_rel(method):
    """The speed's tolerance: RK4 at 0.01 s integrates F / m(t) to 1e-9; Dormand-Prince to its
    own rtol (1e-8, the default)."""
    return 1e-9 if method == "rk4" else 1e-8


def _burnout(tr):
    return tr.summary()["burnouts"]["stage"]


@pytest.mark.parametrize("method", ["rk4", "adaptive"])
def test_constant_thrust_burns_out_at_exhaustion_with_tsiolkovsky_delta_v(method):
    """Oracle (closed form): a constant thrust F with Isp burns m_p in t_b = m_p Isp g0 / F (the
    located exhaustion of the propellant state, to the event search's tolerance); the speed
    gained in vacuum without gravity is Isp g0 ln(m0 / (m0 - m_p)) (Tsiolkovsky) and the mass at
    burnout the inert mass. A burnout: event fires there."""
    f, isp, prop = 5000.0, 250.0, 60.0
    on_burnout = Event(Condition("burnout", stage="stage"), ())
    tr = simulate(_burn(Motor(prop, constant_thrust_N=f, isp_s=isp), method=method,
                        events=[on_burnout]))
    t_b = prop * isp * G0 / f
    b = _burnout(tr)
    assert b["time_s"] == pytest.approx(t_b, abs=2 * ROOT_TOL_S)
    assert b["mass_kg"] == pytest.approx(INERT, abs=1e-6)
    fired = [e["time_s"] for e in tr.events if e["event"] == "event[0]"]
    assert fired == [b["time_s"]]
    assert tr["speed_inertial_mps"][-1] == pytest.approx(isp * G0 * math.log((INERT + prop) / INERT),
                                                         rel=_speed_rel(method))


@pytest.mark.parametrize("method", ["rk4", "adaptive"])
def test_table_motor_burns_out_at_its_curve_end_with_the_remainder_left(method):
    """Oracle (closed form): a thrust table with Isp that needs less propellant than loaded
    ends at its last point; the propellant left then is m_p - I / (Isp g0) (I the trapezoid
    impulse), the delivered impulse over the burned mass is Isp g0 (conservation), and the
    speed gained is Isp g0 ln(m0 / m1)."""
    t, f = [0.0, 1.0, 5.0, 7.0], [3000.0, 6000.0, 5000.0, 2000.0]
    isp, prop = 230.0, 40.0
    impulse = _trapezoid(t, f)
    left = prop - impulse / (isp * G0)
    assert left > 1.0
    tr = simulate(_burn(Motor(prop, thrust=table("time_s", t, f), isp_s=isp), method=method,
                        tmax=20.0))
    b = _burnout(tr)
    assert b["time_s"] == pytest.approx(7.0, abs=1e-12)
    assert b["mass_kg"] == pytest.approx(INERT + left, rel=1e-12)
    assert tr["mass_kg"][-1] == pytest.approx(INERT + left, rel=1e-12)     # nothing burns after
    st = tr.summary()["stages"]["stage"]
    burned = prop - left
    assert st["delivered_impulse_Ns"] / (G0 * burned) == pytest.approx(isp, rel=1e-6)
    m0, m1 = INERT + prop, INERT + left
    assert tr["speed_inertial_mps"][-1] == pytest.approx(isp * G0 * math.log(m0 / m1),
                                                         rel=_speed_rel(method))


def test_table_motor_scaled_past_its_propellant_burns_out_at_exhaustion():
    """Oracle (closed form): a thrust rising linearly 2 -> 6 kN over 0-20 s with Isp 200 s and
    41 kg of propellant, its thrust scaled by 1.5 (as a study sets it), is exhausted where
    1.5 (2000 t + 100 t^2) = m_p Isp g0 (the root of that quadratic), before the curve's end:
    burnout there (located on the propellant state), the mass then the inert mass, no thrust
    after."""
    prop, isp, scale = 41.0, 200.0, 1.5
    c = compile_mission(_burn(Motor(prop, thrust=table("time_s", [0.0, 20.0], [2000.0, 6000.0]),
                                    isp_s=isp), tmax=30.0))
    P = c.P.copy()
    P[c.paths["stage.stage.motor.thrust_scale"]] = scale
    tr = run_compiled(c, P=P)
    need = prop * isp * G0 / scale
    t_b = (-2000.0 + math.sqrt(2000.0 ** 2 + 4 * 100.0 * need)) / (2 * 100.0)
    assert t_b < 20.0
    b = _burnout(tr)
    assert b["time_s"] == pytest.approx(t_b, abs=2 * ROOT_TOL_S)
    assert b["mass_kg"] == pytest.approx(INERT, abs=1e-6)
    assert np.all(tr["thrust_N"][tr["time_s"] > b["time_s"] + 1e-9] == 0.0)


def test_propellant_left_table_starting_below_the_load_is_followed():
    """Oracle: the given propellant-left table itself (np.interp at the samples, after the
    ignition at 0), the mass its value plus the inert mass; the loaded 50 kg drop to the table's
    first 45 kg at ignition."""
    tt, mm = [0.0, 2.0, 6.0], [45.0, 30.0, 0.0]
    tr = simulate(_burn(Motor(50.0, thrust=table("time_s", [0.0, 6.0], [3000.0, 3000.0]),
                              propellant_remaining=table("time_s", tt, mm)), tmax=10.0))
    after = tr["time_s"] > 0.0
    assert after.sum() >= 10
    expect = INERT + np.interp(tr["time_s"][after], tt, mm)
    assert np.allclose(tr["mass_kg"][after], expect, rtol=0, atol=1e-9)


def test_state_has_one_propellant_slot_per_stage_after_the_extra_states():
    """Oracle: the layout documented in the registry: I_PROP_Y = NSTATE + I_N_XSTATE."""
    c = compile_mission(_burn(Motor(20.0, constant_thrust_N=1000.0, isp_s=200.0)))
    assert c.I[L.I_PROP_Y] == L.NSTATE + c.I[L.I_N_XSTATE]


@pytest.mark.parametrize("dims", [1, 2, 3])
def test_nd_table_matches_scipy_multilinear_interpolation(dims):
    """Oracle (independent library): scipy's RegularGridInterpolator (linear) at random points,
    inside and, clipped to the grid (the engine clamps), outside."""
    scipy_interp = pytest.importorskip("scipy.interpolate")
    rng = np.random.default_rng(7)
    names = ("mach", "equivalence_ratio", "alpha_deg")[:dims]
    grids = [np.sort(rng.uniform(-2.0, 8.0, size=n)) for n in (5, 3, 4)[:dims]]
    values = rng.normal(size=[g.size for g in grids])
    T, order = pack_nd(dict(zip(names, grids)), values)
    assert order == names
    ref = scipy_interp.RegularGridInterpolator(tuple(grids), values)
    for _ in range(50):
        x = rng.uniform(-4.0, 10.0, size=dims)
        clipped = [min(max(v, g[0]), g[-1]) for v, g in zip(x, grids)]
        args = list(x) + [0.0] * (3 - dims)
        assert interpn(T, 0, *args) == pytest.approx(float(ref(clipped)[0]), rel=1e-12, abs=1e-12)
