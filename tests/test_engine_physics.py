"""Physics of the flight engine against oracles that are not the engine: Kepler's closed form,
conservation laws, Tsiolkovsky, convergence order, and an independent scipy integration."""

from __future__ import annotations

import math

import numpy as np
import pytest

from helpers import coast_mission, table, vacuum_env
from lhvts.core.earth import WGS84_GM_M3PS2 as MU, WGS84_OMEGA_RADPS
from lhvts.flight import simulate
from lhvts.spec import (Aero, Dynamics, Environment, InitialState, Integrator, Mission, Motor,
                        Stage)

R = 6371000.0


def kepler_ballistic(r0, v_r, v_t, R_surface):
    """Closed-form two-body ballistic arc from radius r0 with inertial radial/tangential velocity.

    Derivation: energy eps = v^2/2 - mu/r0, angular momentum h = r0 v_t, semi-major axis
    a = -mu/(2 eps), parameter p = h^2/mu, eccentricity e = sqrt(1 - p/a). Apogee r_a = a (1+e).
    True anomaly from the conic r = p/(1 + e cos nu), with sin nu > 0 when v_r > 0. Time from
    perigee by Kepler's equation: tan(E/2) = sqrt((1-e)/(1+e)) tan(nu/2), M = E - e sin E,
    t = M / n with n = sqrt(mu/a^3). Impact where r = R_surface on the descending branch.
    Returns (apogee radius, time to apogee, impact true-anomaly sweep, time of flight).
    """
    v2 = v_r ** 2 + v_t ** 2
    eps = v2 / 2 - MU / r0
    a = -MU / (2 * eps)
    h = r0 * v_t
    p = h * h / MU
    e = math.sqrt(1 - p / a)
    n = math.sqrt(MU / a ** 3)

    def nu_at(r, ascending):
        nu = math.acos((p / r - 1) / e)
        return nu if ascending else 2 * math.pi - nu

    def t_from_perigee(nu):
        E = 2 * math.atan(math.sqrt((1 - e) / (1 + e)) * math.tan(nu / 2))
        if E < 0:
            E += 2 * math.pi
        return (E - e * math.sin(E)) / n

    nu0 = nu_at(r0, v_r > 0)
    nu_imp = nu_at(R_surface, False)
    t0 = t_from_perigee(nu0)
    t_apo = math.pi / n - t0                      # apogee at nu = pi, E = pi, M = pi
    t_imp = t_from_perigee(nu_imp) - t0
    return a * (1 + e), t_apo, nu_imp - nu0, t_imp


@pytest.mark.parametrize("method", ["rk4", "adaptive"])
def test_ballistic_arc_matches_kepler(method):
    """Oracle: Kepler closed form (vacuum, non-rotating sphere, point-mass gravity)."""
    alt0, ve, vu = 100e3, 3000.0, 2000.0
    tr = simulate(coast_mission(alt=alt0, ve=ve, vu=vu, method=method, step=0.01, rtol=1e-12, atol=1e-9))
    s = tr.summary()
    ra, t_apo, sweep, t_imp = kepler_ballistic(R + alt0, vu, ve, R)
    assert s["apogee"]["altitude_m"] == pytest.approx(ra - R, rel=1e-6)
    assert s["apogee"]["time_s"] == pytest.approx(t_apo, abs=1e-6)        # located to < 1e-6 s
    assert s["impact"]["time_s"] == pytest.approx(t_imp, rel=1e-6)
    assert s["impact"]["downrange_m"] == pytest.approx(R * sweep, rel=1e-6)
    assert abs(s["final"]["altitude_m"]) < 1e-3                           # impact at 0 to < 1 mm


def test_launch_from_rotating_earth_matches_inertial_kepler():
    """Oracle: the same closed form in the inertial frame: the Earth-relative launch velocity plus
    the surface velocity omega*r0; downrange on the rotating Earth is R*(sweep - omega*t)."""
    alt0, ve, vu = 50e3, 1500.0, 2500.0
    env = vacuum_env(rotation=True)
    tr = simulate(coast_mission(alt=alt0, ve=ve, vu=vu, env=env, step=0.01))
    s = tr.summary()
    r0 = R + alt0
    ra, t_apo, sweep, t_imp = kepler_ballistic(r0, vu, ve + WGS84_OMEGA_RADPS * r0, R)
    assert s["apogee"]["altitude_m"] == pytest.approx(ra - R, rel=1e-6)
    assert s["impact"]["time_s"] == pytest.approx(t_imp, rel=1e-6)
    assert s["impact"]["downrange_m"] == pytest.approx(R * (sweep - WGS84_OMEGA_RADPS * t_imp), rel=1e-6)


def test_energy_and_angular_momentum_conserved_in_vacuum_coast():
    """Oracle: conservation of specific energy and angular momentum (central force, vacuum),
    1000 s at 0.01 s: relative drift below 1e-9."""
    tr = simulate(coast_mission(alt=500e3, ve=7600.0, vu=50.0, step=0.01, tmax=1000.0))
    x, y, vx, vy = (np.asarray(tr[c]) for c in ("x_m", "y_m", "vx_mps", "vy_mps"))
    energy = 0.5 * (vx ** 2 + vy ** 2) - MU / np.hypot(x, y)
    hmom = x * vy - y * vx
    assert tr["time_s"][-1] == pytest.approx(1000.0)
    assert np.max(np.abs(energy / energy[0] - 1)) < 1e-9
    assert np.max(np.abs(hmom / hmom[0] - 1)) < 1e-9


def _burn_mission(motor, method="rk4"):
    env = Environment(earth="sphere", radius_m=R, gravity="constant", g0_mps2=0.0, rotation=False,
                      atmosphere="none")
    return Mission(name="burn", stages=(Stage("stage", 100.0, motor),), environment=env, launch=None,
                   initial_state=InitialState(altitude_m=1e5, elevation_deg=30.0, dynamics="free"),
                   integrator=Integrator(method=method, step_s=0.01, output_step_s=0.5, max_time_s=40.0,
                                         rtol=1e-11, atol=1e-9))


@pytest.mark.parametrize("method", ["rk4", "adaptive"])
def test_tsiolkovsky_constant_thrust(method):
    """Oracle: Tsiolkovsky, delta-v = Isp g0 ln(m0/m1), vacuum and no gravity, to 1e-9."""
    motor = Motor(300.0, constant_thrust_N=20e3, isp_s=250.0, isp_g0_mps2=9.80665)
    tr = simulate(_burn_mission(motor, method))
    dv = tr["speed_inertial_mps"][-1]
    assert dv == pytest.approx(250.0 * 9.80665 * math.log(400.0 / 100.0), rel=1e-9)
    # burnout at the located exhaustion of the propellant state (to the event search's
    # tolerance, 1e-10 s): m_dot = F/(Isp g0), t_b = m_p / m_dot
    t_b = 300.0 / (20e3 / (250.0 * 9.80665))
    assert tr.summary()["burnouts"]["stage"]["time_s"] == pytest.approx(t_b, abs=2e-10)


def test_tsiolkovsky_table_thrust_burned_in_proportion_to_impulse():
    """Oracle: with m_dot proportional to thrust and the table burning exactly m_p, the rocket
    equation holds with c = I_total / m_p: delta-v = c ln(m0/m1) (breakpoints landed exactly)."""
    t = [0, 0.3, 2.0, 7.5, 9.0, 10.0]
    f = [0, 8e3, 9e3, 6e3, 2e3, 0]
    motor = Motor(200.0, thrust=table("time_s", t, f))
    tr = simulate(_burn_mission(motor))
    impulse = float(np.sum(0.5 * (np.array(f[1:]) + f[:-1]) * np.diff(t)))
    assert tr["speed_inertial_mps"][-1] == pytest.approx(impulse / 200.0 * math.log(300 / 100), rel=1e-9)


def _drag_coast(step, scheme="paper", dynamics="free", frame="air"):
    env = Environment(earth="sphere", radius_m=R, gravity="point_mass", rotation=False,
                      atmosphere="exponential", rho0_kgpm3=1.225, scale_height_m=7200.0)
    body = Stage("body", 300.0, Motor(200.0, constant_thrust_N=15e3, isp_s=240.0),
                 Aero(0.2, cd=table("mach", [0.0, 2.0, 8.0], [0.3, 0.5, 0.25]), cl_alpha_per_rad=0.0))
    return Mission(name="drag", stages=(body,), environment=env, launch=None,
                   initial_state=InitialState(altitude_m=20e3, velocity_east_mps=400.0,
                                              velocity_up_mps=600.0, dynamics=dynamics),
                   integrator=Integrator(step_s=step, output_step_s=0.4, max_time_s=60.0),
                   dynamics=Dynamics(turning_frame=frame, turning_scheme=scheme))


def _final_state(tr):
    return np.array([tr["x_m"][-1], tr["y_m"][-1], tr["vx_mps"][-1], tr["vy_mps"][-1]])


def test_rk4_converges_at_fourth_order():
    """Oracle: convergence order by step halving (Richardson): e(h)/e(h/2) ~ 2^4 on a smooth
    powered flight with drag (exponential atmosphere, free flight)."""
    finals = [_final_state(simulate(_drag_coast(h))) for h in (0.4, 0.2, 0.1)]
    e1 = np.linalg.norm(finals[0] - finals[1])
    e2 = np.linalg.norm(finals[1] - finals[2])
    order = math.log2(e1 / e2)
    assert 3.5 < order < 4.6


def _polar_reference(t_end=60.0):
    """Independent integration (scipy DOP853, rtol 1e-12) of the point-mass equations in speed /
    flight-path-angle form (docs/model.md), for a body flying with alpha = 0:
    dV/dt = (F - D)/m - g sin(gamma); V dgamma/dt = -(g - V^2/r) cos(gamma);
    dr/dt = V sin(gamma); dphi/dt = V cos(gamma)/r; constant thrust along V, m_dot = F/(Isp g0)."""
    from scipy.integrate import solve_ivp

    F, isp, g0 = 15e3, 240.0, 9.80665
    mdot = F / (isp * g0)
    tb = 200.0 / mdot

    def rho(h):
        return 1.225 * math.exp(-h / 7200.0)

    def sound(h):
        T0 = 9.80665 * 7200.0 / (8314.32 / 28.9644)
        return math.sqrt(1.4 * 8314.32 / 28.9644 * T0)

    def cd(mach):
        return float(np.interp(mach, [0.0, 2.0, 8.0], [0.3, 0.5, 0.25]))

    def f(t, s):
        V, gam, r, phi = s
        m = 500.0 - mdot * min(t, tb)
        thrust = F if t < tb else 0.0
        h = r - R
        D = 0.5 * rho(h) * V * V * 0.2 * cd(V / sound(h))
        g = MU / r ** 2
        return [(thrust - D) / m - g * math.sin(gam), -(g - V * V / r) * math.cos(gam) / V,
                V * math.sin(gam), V * math.cos(gam) / r]

    V0 = math.hypot(400.0, 600.0)
    s0 = [V0, math.atan2(600.0, 400.0), R + 20e3, 0.0]
    a = solve_ivp(f, (0, tb), s0, method="DOP853", rtol=1e-12, atol=1e-9)
    b = solve_ivp(f, (tb, t_end), a.y[:, -1], method="DOP853", rtol=1e-12, atol=1e-9)
    V, gam, r, phi = b.y[:, -1]
    return r - R, R * phi, V


def test_turning_manoeuvre_converges_to_point_mass_equations():
    """Oracle: an independent scipy integration of the continuous speed/flight-path-angle
    equations. With vy' = 0 the turning manoeuvre (paper Eqs. 1-3 and the Eq. 10 rotation) must
    converge to them as the step shrinks: first order for the paper's between-step rotation
    (error halves with the step), and its continuous form matches them to round-off."""
    alt_ref, dr_ref, v_ref = _polar_reference()

    def err(h, scheme):
        tr = simulate(_drag_coast(h, scheme=scheme, dynamics="turning"))
        return (abs(tr["altitude_m"][-1] - alt_ref) + abs(tr["downrange_m"][-1] - dr_ref)
                + abs(tr["speed_inertial_mps"][-1] - v_ref))

    paper = [err(h, "paper") for h in (0.04, 0.02, 0.01)]
    assert 1.8 < paper[0] / paper[1] < 2.2 and 1.8 < paper[1] / paper[2] < 2.2
    assert paper[2] < 2.0
    assert err(0.04, "continuous") < 1e-5
    # and the turning manoeuvre is not a free flight: that one is kilometres away
    tr = simulate(_drag_coast(0.01, dynamics="free"))
    assert abs(tr["downrange_m"][-1] - dr_ref) > 1000.0
