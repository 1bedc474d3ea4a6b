"""The rigid-body dynamic model (dynamics "rigid", core/rigidbody.py) against closed forms and
conservation laws."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import lhvts
from lhvts.errors import InputError
from lhvts.spec import (Action, Aero, Condition, Dynamics, Environment, Event, InitialState,
                        Integrator, Launch, MassProperties, Mission, Motor, Stage)

from helpers import table

RHO_1000M = 1.111642   # US 1976 density at 1000 m (kg/m^3)


def _body(cn=10.0, x_cp=1.2, cm_q=0.0, mass=10.0, i_t=2.0, i_a=0.02, cg=1.0, area=0.01,
          d=0.1, motor=None, cd=0.0):
    aero = Aero(area, cd=table("mach", [0, 10], [cd, cd]), cn_alpha_per_rad=cn, x_cp_m=x_cp,
                cm_q_per_rad=cm_q, reference_length_m=d)
    return Stage("body", mass, motor, aero, mass_properties=MassProperties(cg, i_t, i_a))


def _stream(stage, speed=200.0, alpha0=2.0, t_end=4.0, step=5e-4, out=2e-3, env=None, **init):
    """A uniform stream: no gravity, no rotation, level flight at 1000 m (the straight path
    rises 0.05 m in 800 m: the density stays put to 1e-5), the axis alpha0 above v_A."""
    env = env or Environment(earth="sphere", gravity="constant", g0_mps2=0.0, rotation=False,
                             atmosphere="us1976")
    return Mission(name="stream", stages=(stage,), environment=env, launch=None,
                   initial_state=InitialState(altitude_m=1000.0, velocity_east_mps=speed,
                                              elevation_deg=alpha0, dynamics="rigid", **init),
                   integrator=Integrator(method="rk4", step_s=step, output_step_s=out,
                                         max_time_s=t_end))


def _crossings(t, x):
    """Times of the upward zero crossings of x(t) (linear interpolation)."""
    i = np.nonzero((x[:-1] < 0) & (x[1:] >= 0))[0]
    return t[i] - x[i] * (t[i + 1] - t[i]) / (x[i + 1] - x[i])


def _peaks(x):
    i = np.nonzero((x[1:-1] > x[:-2]) & (x[1:-1] >= x[2:]))[0] + 1
    return x[i]


def _closed_form(cn, x_cp, cm_q, mass=10.0, i_t=2.0, cg=1.0, area=0.01, d=0.1, speed=200.0):
    """(omega_n, zeta) of the short-period mode: alpha'' + (Z_a - M_q) alpha' + (M_a - M_q
    Z_a) alpha = 0 with Z_a = CN_a q S / (m V), M_a = CN_a q S (x_cp - x_cg) / I,
    M_q = Cm_q q S d^2 / (2 V I)."""
    q = 0.5 * RHO_1000M * speed * speed
    z_a = cn * q * area / (mass * speed)
    m_a = cn * q * area * (x_cp - cg) / i_t
    m_q = cm_q * q * area * d * d / (2.0 * speed * i_t)
    w = math.sqrt(m_a - m_q * z_a)
    return w, (z_a - m_q) / (2.0 * w)


@pytest.mark.parametrize("cm_q", [0.0, -400.0])
def test_pitch_oscillation_frequency_and_damping(cm_q):
    """Oracle: the closed-form short-period mode of a body in a uniform stream (constant
    density and speed, no gravity): damped frequency omega_n sqrt(1 - zeta^2) with omega_n^2 =
    CN_a q S (x_cp - x_cg) / I - M_q Z_a, and damping ratio zeta = (Z_a - M_q) / (2 omega_n)
    (plunge and pitch damping), both to 0.5 %, measured from the zero crossings and the
    logarithmic decrement of alpha."""
    traj = lhvts.simulate(_stream(_body(cm_q=cm_q)))
    t, a = np.asarray(traj["time_s"]), np.asarray(traj["alpha_deg"])
    w, zeta = _closed_form(10.0, 1.2, cm_q)
    period = np.diff(_crossings(t, a)).mean()
    assert 2 * math.pi / period == pytest.approx(w * math.sqrt(1 - zeta * zeta), rel=5e-3)
    pk = _peaks(a)[:6]
    delta = np.log(pk[:-1] / pk[1:]).mean()
    assert delta / math.sqrt(4 * math.pi ** 2 + delta ** 2) == pytest.approx(zeta, rel=5e-3)
    m = np.asarray(traj["static_margin_cal"])
    assert m[0] == pytest.approx(2.0, rel=1e-12)        # (1.2 - 1.0) / 0.1


def test_normal_force_is_in_the_load_factor():
    """Oracle: the normal force by hand at t = 0: CN_alpha alpha q S / (m g0) along the body's
    top (alpha = 2 deg, no drag), with q the recorded dynamic pressure."""
    traj = lhvts.simulate(_stream(_body(), t_end=0.01))
    q = traj["dynamic_pressure_Pa"][0]
    want = 10.0 * math.radians(2.0) * q * 0.01 / (10.0 * 9.80665)
    assert traj["load_factor_normal"][0] == pytest.approx(want, rel=1e-9)


def test_neutral_body_does_not_oscillate():
    """Oracle: with x_cp = x_cg there is no restoring moment: alpha never changes sign (the
    flight path only turns toward the axis, by the normal force, so alpha decays)."""
    traj = lhvts.simulate(_stream(_body(x_cp=1.0), t_end=2.0))
    a = np.asarray(traj["alpha_deg"])
    assert a.min() > 0.0 and a[-1] < a[0]


def test_torque_free_spinning_body():
    """Oracle: Euler's equations without moments (vacuum, no gravity, at rest): the roll rate,
    the transverse rate's magnitude (so |H| and the rotational energy) are conserved to 1e-9,
    and the axis cones about H at the rate |H| / I_t: it is back on its start after
    2 pi I_t / |H| (closed form), to 0.5 %."""
    env = Environment(earth="sphere", gravity="constant", g0_mps2=0.0, rotation=False,
                      atmosphere="none")
    i_t, i_a, p, q = 2.0, 0.5, 720.0, 20.0            # deg/s
    m = _stream(Stage("body", 10.0, mass_properties=MassProperties(1.0, i_t, i_a)), speed=0.0,
                alpha0=80.0, t_end=3.0, step=1e-3, out=1e-3, env=env, pitch_rate_dps=q,
                roll_rate_dps=p)
    traj = lhvts.simulate(m)
    t = np.asarray(traj["time_s"])
    r = np.asarray(traj["roll_rate_dps"])
    w_t = np.hypot(traj["pitch_rate_dps"], traj["yaw_rate_dps"])
    assert np.abs(r / p - 1).max() < 1e-9
    assert np.abs(w_t / q - 1).max() < 1e-9
    h = math.hypot(i_a * p, i_t * q) * math.pi / 180.0
    el, az = np.radians(traj["elevation_deg"]), np.radians(traj["axis_azimuth_deg"])
    b = np.stack([np.cos(el) * np.sin(az), np.cos(el) * np.cos(az), np.sin(el)], axis=1)
    dist = np.linalg.norm(b - b[0], axis=1)
    t_back = 2 * math.pi * i_t / h
    sel = (t > 0.5 * t_back) & (t < 1.5 * t_back)
    assert t[sel][np.argmin(dist[sel])] == pytest.approx(t_back, rel=5e-3)


def test_vacuum_rigid_body_is_the_point_mass():
    """Oracle: without air there is no moment, so the body keeps the angular velocity it
    starts with, q n: the point mass's free flight at the pitch rate q (its w = q n) with the
    same thrust along the axis, to 1e-9."""
    motor = Motor(5.0, constant_thrust_N=800.0, isp_s=200.0, thrust_is_vacuum=True,
                  propellant_cg_m=1.5, propellant_inertia_transverse_kgm2=0.1,
                  propellant_inertia_axial_kgm2=0.01)
    stage = Stage("body", 10.0, motor, None, mass_properties=MassProperties(1.0, 2.0, 0.02))
    env = Environment(earth="sphere", gravity="point_mass", rotation=False, atmosphere="none")

    def fly(dyn):
        m = Mission(name="vac", stages=(stage,), environment=env, launch=None,
                    initial_state=InitialState(altitude_m=100e3, velocity_east_mps=1000.0,
                                               velocity_up_mps=500.0, elevation_deg=40.0,
                                               pitch_rate_dps=-1.5, dynamics=dyn),
                    integrator=Integrator(method="rk4", step_s=0.01, output_step_s=1.0,
                                          max_time_s=30.0))
        return lhvts.simulate(m)
    a, b = fly("rigid"), fly("free")
    for col in ("x_m", "y_m", "vx_mps", "vy_mps", "elevation_deg"):
        assert np.asarray(a[col]) == pytest.approx(np.asarray(b[col]), rel=1e-9, abs=1e-9)
    # the stack's mass properties by the parallel-axis theorem, by hand: full at t = 0 (10 kg
    # at 1.0 m, 5 kg of propellant at 1.5 m), empty after the burn (12.3 s)
    x_cg = (10 * 1.0 + 5 * 1.5) / 15
    i_t = 2.0 + 0.1 + 10 * (1.0 - x_cg) ** 2 + 5 * (1.5 - x_cg) ** 2
    assert a["x_cg_m"][0] == pytest.approx(x_cg, rel=1e-12)
    assert a["inertia_transverse_kgm2"][0] == pytest.approx(i_t, rel=1e-12)
    assert a["x_cg_m"][-1] == pytest.approx(1.0, rel=1e-12)
    assert a["inertia_transverse_kgm2"][-1] == pytest.approx(2.0, rel=1e-12)
    assert np.isnan(b["x_cg_m"]).all()                  # not a quantity of the point mass


def test_rigid_needs_its_data():
    """Oracle: the input rules: a rigid flight without a stage's mass properties, or with a CL
    table beside cn_alpha_per_rad, is refused naming the key."""
    m = _stream(dataclasses.replace(_body(), mass_properties=None))
    with pytest.raises(InputError) as e:
        lhvts.simulate(m)
    assert "mass_properties" in str(e.value.key)
    body = _body()
    m = _stream(dataclasses.replace(body, aero=dataclasses.replace(body.aero,
                                                                   cl_alpha_per_rad=2.0)))
    with pytest.raises(InputError) as e:
        lhvts.simulate(m)
    assert "cl_alpha_per_rad" in str(e.value.key)


def _rocket(after="rigid", frame="weathercock", wind_north=0.0, cn=20.0, x_cp=1.6, cm_q=-300.0):
    """A small finned rocket (a constant-thrust motor, 5 s burn) launched at 85 deg to the east
    from a 5 m rail; an optional crosswind toward the north below 3 km."""
    motor = Motor(8.0, constant_thrust_N=3000.0, isp_s=190.0, propellant_cg_m=1.4,
                  propellant_inertia_transverse_kgm2=0.4, propellant_inertia_axial_kgm2=0.01)
    aero = Aero(0.0079, cd=table("mach", [0, 0.8, 1.2, 3], [0.45, 0.5, 0.7, 0.5]),
                cn_alpha_per_rad=cn, x_cp_m=x_cp, cm_q_per_rad=cm_q)
    stage = Stage("rocket", 12.0, motor, aero, mass_properties=MassProperties(1.1, 3.0, 0.02))
    env = Environment()
    if wind_north:
        env = dataclasses.replace(env, wind_north=table("altitude_m", [0, 3000, 3100, 1e5],
                                                        [wind_north, wind_north, 0, 0]))
    return Mission(name="rocket", stages=(stage,), environment=env,
                   launch=Launch(0.0, 85.0, 5.0, "east"),
                   integrator=Integrator(method="rk4", step_s=0.002, output_step_s=0.05,
                                         max_time_s=400.0),
                   dynamics=Dynamics(turning_frame=frame, after_rail=after))


def test_very_stable_body_tends_to_the_weathercock_point_mass():
    """Oracle: the weathercock point mass is the limit of infinite stability: with a large
    margin (5 cal) and strong damping the rigid body's alpha after rail exit dies out at once,
    and its apogee is the point mass's within 0.1 %."""
    rigid = lhvts.simulate(_rocket(cn=40.0, x_cp=1.6, cm_q=-2000.0)).summary()
    pm = lhvts.simulate(_rocket(after="turning")).summary()
    assert rigid["apogee"]["altitude_m"] == pytest.approx(pm["apogee"]["altitude_m"], rel=1e-3)


def test_crosswind_stable_rocket_lands_upwind_by_less_than_the_bound():
    """Oracle (signs and ordering, from the physics): in a crosswind toward the north a stable
    rocket turns into the relative wind and its thrust carries it upwind: its impact moves
    south of the still-air one, by less than the instantly weathercocking point mass's (the
    bound), while the paper's manoeuvre drifts north; a larger margin moves it toward the
    bound."""
    def lat(**kw):
        return lhvts.simulate(_rocket(**kw)).summary()["impact"]["latitude_deg"]
    still = lat()
    weak, strong = lat(wind_north=5.0, x_cp=1.3), lat(wind_north=5.0, x_cp=1.8)
    bound = lat(after="turning", wind_north=5.0)
    paper = lat(after="turning", frame="air", wind_north=5.0)
    assert bound < strong < weak < still < paper
