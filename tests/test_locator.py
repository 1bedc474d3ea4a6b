"""The one locator (core/integrate/locator.py) and the right-hand-side count.

Oracles, per test: an independent count of the right-hand-side calls (a during force routine
that adds 1 to one of its parameters at every call of dynamics.evaluate and returns no force);
the steps x stages identity of RK4 for a flight without any located quantity; the closed form of
a ballistic dive into an exponential atmosphere without gravity (Allen & Eggers: the maximum of
q and of the deceleration at rho = beta / H, the maximum of the Sutton-Graves heat flux at
rho = beta / (3 H)), its time from scipy's quadrature of dt = dh / V(h); the registry's LOCATED
table against the monitors it declares.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from helpers import table
from lhvts.core.compile import compile_mission
from lhvts.flight import resolve, run_compiled, simulate
from lhvts.routines import routine
from lhvts.spec import Aero, Environment, InitialState, Integrator, Mission, Stage

COUNTER = "def count(t, y, aux, p, out):\n    p[0] += 1.0\n    out[0] = 0.0\n    out[1] = 0.0\n"


def counted_flight(m: Mission, tmp_path, record: bool):
    """(summary, right-hand-side calls counted by the routine) of mission m flown with the
    counting routine bound (its parameter n starts at 0; the kernel writes P in place)."""
    (tmp_path / "count.py").write_text(COUNTER)
    r = routine("during", "count.py", "count", {"n": 0.0}, base_dir=tmp_path)
    m = dataclasses.replace(m, routines=tuple(m.routines) + (r,), allow_code=True)
    c = compile_mission(m)
    P = np.array(c.P, dtype=float)
    slot = c.paths[f"routine.{len(m.routines) - 1}.parameters.n"]
    summary = run_compiled(c, record=record, P=P, routines=False).summary()   # P flown as is
    return summary, int(P[slot])


@pytest.mark.parametrize("name, method, record", [
    ("vsb30-v07", "rk4", False), ("vsb30-v07", "adaptive", False), ("vsb30-v07", "rk4", True),
    ("vsb30-hypersonic", "adaptive", True), ("vsb30-hypersonic", "rk4", False)])
def test_rhs_calls_equal_the_calls_a_counting_routine_sees(tmp_path, name, method, record):
    """Oracle: an independent count. A during force routine runs once in every call of the
    right-hand side (dynamics.evaluate) and adds 1 to its parameter; the summary's
    cost.rhs_calls equals that count exactly, with the window edges, the located maxima, the
    design maxima, the events, the re-taken steps, the output samples (recording) and the
    guidance's re-evaluations of f(t, y) (vsb30-hypersonic) in it."""
    m = resolve(name, [f"integrator.method={method}"])
    summary, counted = counted_flight(m, tmp_path, record)
    assert summary["cost"]["rhs_calls"] == counted
    assert counted > 4 * summary["cost"]["steps"]


def coast_up(method="rk4", step=0.01, tmax=10.0):
    """A vacuum coast upward (no atmosphere: no monitor is formed; no apogee within tmax)."""
    env = Environment(earth="sphere", radius_m=6371000.0, gravity="point_mass", rotation=False,
                      atmosphere="none")
    return Mission(name="coast", stages=(Stage("body", 100.0),), environment=env, launch=None,
                   initial_state=InitialState(altitude_m=100e3, velocity_east_mps=100.0,
                                              velocity_up_mps=2000.0, dynamics="free"),
                   integrator=Integrator(method=method, step_s=step, output_step_s=1.0,
                                         max_time_s=tmax))


def test_rk4_rhs_calls_are_four_per_step_without_located_quantities(tmp_path):
    """Oracle: the steps x stages identity. RK4 evaluates f three times inside a step (k1 is
    the previous step's end) and once at its end; without atmosphere and events nothing is
    located, so a 10 s coast at 0.01 s costs 1000 steps x 4 plus f(t, y) at the start and at the
    end (the loop's two intervals), and the counting routine sees the same."""
    summary, counted = counted_flight(coast_up(), tmp_path, record=False)
    c = summary["cost"]
    assert c["steps"] == 1000
    assert c["rhs_calls"] == 4 * 1000 + 2 == counted


# ---- located maxima of a ballistic dive (Allen & Eggers, no gravity)

RHO0, H = 1.225, 7200.0                 # exponential atmosphere
MASS, AREA, CD = 100.0, 0.1, 1.0        # ballistic coefficient beta = m / (CD A) = 1000 kg/m^2
H0, V0 = 60e3, 2000.0                   # the dive's start: straight down
NOSE_M, K_SG = 0.1, 1.0e-4              # Sutton-Graves: q_dot = k sqrt(rho / r_n) V^3


def dive(method: str) -> Mission:
    """Straight down over a non-rotating sphere without gravity: the path stays radial."""
    env = Environment(earth="sphere", radius_m=6371000.0, gravity="constant", g0_mps2=0.0,
                      rotation=False, atmosphere="exponential", rho0_kgpm3=RHO0,
                      scale_height_m=H)
    aero = Aero(AREA, cd=table("mach", [0.0, 50.0], [CD, CD]), nose_radius_m=NOSE_M,
                sutton_graves_k=K_SG)
    return Mission(name="dive", stages=(Stage("body", MASS, None, aero),), environment=env,
                   launch=None,
                   initial_state=InitialState(altitude_m=H0, velocity_east_mps=0.0,
                                              velocity_up_mps=-V0, elevation_deg=-90.0,
                                              dynamics="free"),
                   integrator=Integrator(method=method, step_s=0.01, output_step_s=1.0,
                                         max_time_s=200.0, rtol=1e-10, atol=1e-8))


def dive_speed(h: float) -> float:
    """V(h) = V0 exp(-(H / (2 beta)) (rho(h) - rho(h0))): dV/dh = rho V / (2 beta)."""
    beta = MASS / (CD * AREA)
    rho = lambda z: RHO0 * math.exp(-z / H)          # noqa: E731
    return V0 * math.exp(-(H / (2.0 * beta)) * (rho(h) - rho(H0)))


def dive_maximum(rho_star: float):
    """(altitude, time) of the dive where the density is rho_star: h = H ln(rho0 / rho), the
    time the quadrature of dh / V(h) from h0."""
    from scipy.integrate import quad
    h = H * math.log(RHO0 / rho_star)
    t, _ = quad(lambda z: 1.0 / dive_speed(z), h, H0, epsabs=1e-12, epsrel=1e-13)
    return h, t


@pytest.mark.parametrize("method", ["rk4", "adaptive"])
def test_located_maxima_of_a_ballistic_dive_are_the_closed_form(method):
    """Oracle: Allen & Eggers' ballistic entry without gravity, exact on a radial path: q =
    rho V^2 / 2 with V(h) above is largest at rho = beta / H, and so is the deceleration q / beta
    (the axial load factor, a design maximum located by trials); the heat flux
    k sqrt(rho / r_n) V^3 is largest at rho = beta / (3 H). The located values to 1e-8
    relative; their times (scipy quad of dh / V) to FLOW_EPS_S / 2 = 5 microseconds, their
    altitudes to V times that (a rate is a forward difference over FLOW_EPS_S along the flow:
    its zero lies up to half of it before the maximum); the load factor's time to its trials'
    tolerance (1e-3 s) and its value to 1e-7 relative."""
    from lhvts.core.integrate.extrema import FLOW_EPS_S
    dt = 0.5 * FLOW_EPS_S
    beta = MASS / (CD * AREA)
    s = simulate(dive(method), record=False).summary()
    q = s["max_dynamic_pressure_descent"]
    h_q, t_q = dive_maximum(beta / H)
    q_star = 0.5 * (beta / H) * dive_speed(h_q) ** 2
    assert q["value_Pa"] == pytest.approx(q_star, rel=1e-8)
    assert q["time_s"] == pytest.approx(t_q, abs=dt)
    assert q["altitude_m"] == pytest.approx(h_q, abs=dive_speed(h_q) * dt)
    heat = s["max_heat_flux"]
    h_h, t_h = dive_maximum(beta / (3.0 * H))
    rho_h = beta / (3.0 * H)
    assert heat["value_Wpm2"] == pytest.approx(K_SG * math.sqrt(rho_h / NOSE_M)
                                               * dive_speed(h_h) ** 3, rel=1e-8)
    assert heat["time_s"] == pytest.approx(t_h, abs=dt)
    assert heat["altitude_m"] == pytest.approx(h_h, abs=dive_speed(h_h) * dt)
    n = s["max_load_factor_axial"]["descent"]
    assert n["value"] == pytest.approx(-q_star / beta / 9.80665, rel=1e-7)
    assert n["time_s"] == pytest.approx(t_q, abs=1e-3)


def test_the_registry_declares_every_monitor_once_with_its_search():
    """Oracle: the registry's own tables. LOCATED names every monitor exactly once; the locator
    constants follow the MONITOR order; the peaks of the generic loop are the "peak"/"watch"
    rows; a plain maximum's summary slots are its value, time and altitude."""
    from lhvts.core import layout as L
    from lhvts.core import registry as R
    from lhvts.core.registry_outputs import LOCATED
    names = [s.name for s in R.MONITOR.slots]
    assert sorted(r[0] for r in LOCATED) == sorted(names)
    for r in LOCATED:
        k = names.index(r[0])
        assert L.LOCATE_MODE[k] == R.CODES["LOC_"][r[1]]
        assert L.LOCATE_TOL_S[k] == r[2] and L.LOCATE_MAX_ITER[k] == r[3]
    assert L.WATCHED_PEAKS == (L.MON_Q_RATE, L.MON_MACH_RATE, L.MON_HEAT_RATE)
    ys = [s.name for s in R.SUMMARY.slots]
    for x, yv in L.PLAIN_MAXIMA:
        assert ys[yv].endswith("_V") and ys[yv + 1].endswith("_T") and ys[yv + 2].endswith("_ALT")
