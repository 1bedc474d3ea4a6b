"""The rigid body's roll (damping, fin-cant forcing, the spin_rps: action) and thrust line
(misalignment, jet damping; core/rigidbody.py, core/thrustline.py) against closed forms and
conservation laws."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import lhvts
from lhvts.errors import InputError
from lhvts.spec import (Action, Condition, Environment, Event, InitialState, Integrator,
                        MassProperties, Mission, Motor, Stage)

from test_rigid_body import RHO_1000M, _body, _rocket, _stream

VACUUM = Environment(earth="sphere", gravity="constant", g0_mps2=0.0, rotation=False,
                     atmosphere="none")


def _roll_body(clp=-5.0, cld=None, cant=0.0):
    body = _body()
    aero = dataclasses.replace(body.aero, roll_damping_per_rad=clp, roll_forcing_per_rad=cld,
                               fin_cant_deg=cant)
    return dataclasses.replace(body, aero=aero)


def _roll_rate_constant(clp, speed=200.0, area=0.01, d=0.1, i_a=0.02):
    """k of dp/dt = k p: C_lp q S d^2 / (2 V I_a), q at 1000 m (US 1976)."""
    q = 0.5 * RHO_1000M * speed * speed
    return clp * q * area * d * d / (2.0 * speed * i_a)


def test_roll_damping_decay():
    """Oracle: in a uniform stream with the axis along the flow (no normal force) the roll
    moment is q S d C_lp p d / (2 V), so p(t) = p0 exp(C_lp q S d^2 t / (2 V I_a)) (closed
    form), to 2e-4 (the density of the straight level path changes by 1e-5)."""
    p0 = 720.0
    traj = lhvts.simulate(_stream(_roll_body(), alpha0=0.0, t_end=2.0, roll_rate_dps=p0))
    t, p = np.asarray(traj["time_s"]), np.asarray(traj["roll_rate_dps"])
    want = p0 * np.exp(_roll_rate_constant(-5.0) * t)
    assert p[-1] < 0.1 * p0                          # it did decay
    assert np.abs(p / want - 1).max() < 2e-4
    assert np.abs(traj["pitch_rate_dps"]).max() < 1e-9   # roll does not leak into pitch


def test_fin_cant_equilibrium_spin():
    """Oracle: a canted fin set drives the roll rate to the equilibrium where forcing and
    damping cancel, p_eq = -2 V C_l_delta cant / (C_lp d), along p_eq (1 - exp(k t)) with
    k = C_lp q S d^2 / (2 V I_a) (closed form), to 2e-4 of p_eq."""
    cld, clp, cant = 2.0, -5.0, 1.0
    traj = lhvts.simulate(_stream(_roll_body(clp, cld, cant), alpha0=0.0, t_end=4.0))
    t, p = np.asarray(traj["time_s"]), np.radians(traj["roll_rate_dps"])
    p_eq = -2.0 * 200.0 * cld * math.radians(cant) / (clp * 0.1)
    want = p_eq * (1.0 - np.exp(_roll_rate_constant(clp) * t))
    assert p_eq > 0 and p[-1] > 0.99 * p_eq          # a positive cant rolls positively
    assert np.abs(p - want).max() < 2e-4 * p_eq


def _spinning(events, dynamics="rigid", q=20.0, t_end=2.0):
    """A torque-free body (vacuum, no gravity, at rest) pitching at q deg/s."""
    stage = Stage("body", 10.0, mass_properties=MassProperties(1.0, 2.0, 0.5))
    m = _stream(stage, speed=0.0, t_end=t_end, step=5e-4, out=1e-3, env=VACUUM)
    return dataclasses.replace(m, events=tuple(events),
                               initial_state=InitialState(altitude_m=1000.0, elevation_deg=80.0,
                                                          dynamics=dynamics, pitch_rate_dps=q))


def test_spin_action_sets_the_roll_rate_and_momentum_is_then_conserved():
    """Oracle: spin_rps:3 sets the roll rate to 3 rev/s = 1080 deg/s exactly and keeps the
    transverse rate; then, torque-free, the roll rate, the transverse rate and so
    |H| = sqrt((I_a p)^2 + (I_t w_t)^2) stay constant (Euler's equations), to 1e-9."""
    ev = Event(Condition("time", 0.5), (Action("spin_rps", value=3.0),))
    traj = lhvts.simulate(_spinning([ev]))
    t = np.asarray(traj["time_s"])
    r = np.asarray(traj["roll_rate_dps"])
    w_t = np.hypot(traj["pitch_rate_dps"], traj["yaw_rate_dps"])
    before, after = t < 0.5 - 1e-9, t > 0.5 + 1e-9
    assert np.abs(r[before]).max() < 1e-12
    assert np.abs(r[after] / 1080.0 - 1).max() < 1e-9
    assert np.abs(w_t / 20.0 - 1).max() < 1e-9
    h = np.hypot(0.5 * r[after], 2.0 * w_t[after])
    assert np.abs(h / h[0] - 1).max() < 1e-9


def test_spin_given_before_the_rigid_model_starts_is_its_roll_rate():
    """Oracle (the action's definition): a spin_rps: action in a point-mass phase is kept and
    becomes the roll rate when the rigid model starts (2 rev/s = 720 deg/s), with the free
    flight's pitch rate as its transverse rate."""
    evs = [Event(Condition("time", 0.2), (Action("spin_rps", value=2.0),)),
           Event(Condition("time", 0.5), (Action("dynamics", dynamics="rigid"),))]
    traj = lhvts.simulate(_spinning(evs, dynamics="free", t_end=1.0))
    t = np.asarray(traj["time_s"])
    r = np.asarray(traj["roll_rate_dps"])
    after = t > 0.5 + 1e-9
    assert np.abs(r[after] / 720.0 - 1).max() < 1e-9
    assert np.isnan(r[t < 0.5 - 1e-9]).all()            # no body rates in free flight


def test_spin_without_a_rigid_phase_is_refused():
    """Oracle: the input rule: spin_rps: sets the rigid body's roll rate; a flight without a
    rigid phase is refused naming the event's actions."""
    ev = Event(Condition("time", 0.2), (Action("spin_rps", value=2.0),))
    with pytest.raises(InputError) as e:
        lhvts.simulate(_spinning([ev], dynamics="free"))
    assert e.value.key == "event[0].do" and "rigid" in str(e.value)


def _motor_body(misalign=0.0, roll=0.0, i_prop=0.0, nozzle=2.0):
    """10 kg inert at 1.0 m (I_t 2.0), 5 kg of propellant at the same place (so x_cg stays
    1.0 m and the arm l = nozzle - 1.0), constant vacuum thrust 1000 N at Isp 200 s."""
    motor = Motor(5.0, constant_thrust_N=1000.0, isp_s=200.0, thrust_is_vacuum=True,
                  propellant_cg_m=1.0, propellant_inertia_transverse_kgm2=i_prop,
                  propellant_inertia_axial_kgm2=0.01, thrust_misalignment_deg=misalign,
                  thrust_misalignment_roll_deg=roll, nozzle_m=nozzle)
    return Stage("body", 10.0, motor, None, mass_properties=MassProperties(1.0, 2.0, 0.02))


def _vacuum_flight(stage, dynamics="rigid", q=0.0, t_end=3.0):
    m = Mission(name="thrust", stages=(stage,), environment=VACUUM, launch=None,
                initial_state=InitialState(altitude_m=100e3, elevation_deg=30.0,
                                           pitch_rate_dps=q, dynamics=dynamics),
                integrator=Integrator(method="rk4", step_s=1e-3, output_step_s=0.01,
                                      max_time_s=t_end))
    return lhvts.simulate(m)


MDOT = 1000.0 / (200.0 * 9.80665)


@pytest.mark.parametrize("roll, column", [(0.0, "pitch_rate_dps"), (90.0, "yaw_rate_dps")])
def test_misaligned_thrust_turns_the_body(roll, column):
    """Oracle: the tilted thrust's moment -l F sin(delta) b x e with the jet damping
    -m_dot l^2 w (constant I_t = 2, l = 1 m, constant m_dot): I w' = -F l sin(delta) -
    m_dot l^2 w, so w(t) = -(F sin(delta) / (m_dot l)) (1 - exp(-m_dot l^2 t / I_t)) (closed
    form), about n for a tilt toward the top (pitch, nose down) and about b x n for a tilt
    toward n (yaw, nose away from n), to 1e-6; the other rate stays 0."""
    traj = _vacuum_flight(_motor_body(misalign=0.5, roll=roll))
    t = np.asarray(traj["time_s"])
    w = np.radians(traj[column])
    f_sin = 1000.0 * math.sin(math.radians(0.5))
    want = -(f_sin / MDOT) * (1.0 - np.exp(-MDOT * t / 2.0))
    assert np.abs(w[1:] / want[1:] - 1).max() < 1e-6
    other = "yaw_rate_dps" if column == "pitch_rate_dps" else "pitch_rate_dps"
    assert np.abs(traj[other]).max() < 1e-9 * np.abs(traj[column]).max()


def test_misaligned_thrust_tilts_the_point_mass_force():
    """Oracle: a point mass in free flight at zero pitch rate, from rest in vacuum without
    gravity: the velocity lies along the thrust line, delta above the axis for a tilt toward
    the top (flight-path angle = elevation + delta, both from the local horizontal, whose
    plane holds the axis and the path), and its size is the rocket equation's
    Isp g0 ln(m0 / m) (the tilt turns the thrust, not its size), to 1e-9."""
    traj = _vacuum_flight(_motor_body(misalign=2.0), dynamics="free")
    t = np.asarray(traj["time_s"])
    sel = t > 0.5
    fpa = np.asarray(traj["flight_path_angle_inertial_deg"])[sel]
    assert np.abs(fpa - np.asarray(traj["elevation_deg"])[sel] - 2.0).max() < 1e-9
    m = 15.0 - MDOT * t[sel]
    want = 200.0 * 9.80665 * np.log(15.0 / m)
    assert np.abs(np.asarray(traj["speed_inertial_mps"])[sel] / want - 1).max() < 1e-9


def test_jet_damping_decay():
    """Oracle: jet damping alone (no misalignment), I_t(t) w' = -m_dot l^2 w with the
    propellant at the inert part's centre of mass (x_cg fixed, l = 1 m) and its inertia I_p
    falling linearly with the mass left: I_t(t) = 2 + I_p (1 - m_dot t / m_p), so
    w(t) = w0 (I_t(t) / I_t(0))^(m_p l^2 / I_p) (closed form), to 1e-6."""
    i_p = 0.5
    traj = _vacuum_flight(_motor_body(i_prop=i_p), q=10.0, t_end=5.0)
    t = np.asarray(traj["time_s"])
    i_t = 2.0 + i_p * (1.0 - MDOT * t / 5.0)
    want = 10.0 * (i_t / i_t[0]) ** (5.0 * 1.0 / i_p)
    assert want[-1] < 0.5 * want[0]                  # a real decay
    assert np.abs(np.asarray(traj["pitch_rate_dps"]) / want - 1).max() < 1e-6


def test_no_roll_or_thrust_line_keys_is_the_flight_without_them():
    """Oracle (parity): roll coefficients without a cant or roll rate, and zero misalignment
    without a nozzle, add exact zeros: the rigid rocket's history is bit-identical to the one
    without the keys."""
    base = _rocket()
    st = base.stages[0]
    aero = dataclasses.replace(st.aero, roll_damping_per_rad=-10.0, roll_forcing_per_rad=1.5)
    same = dataclasses.replace(base, stages=(dataclasses.replace(st, aero=aero),))
    a, b = lhvts.simulate(base), lhvts.simulate(same)
    for col in ("x_m", "y_m", "z_m", "vx_mps", "alpha_total_deg", "pitch_rate_dps"):
        assert np.array_equal(np.asarray(a[col]), np.asarray(b[col]), equal_nan=True)


@pytest.mark.parametrize("override, key", [
    ({"stage.S31.aero.fin_cant_deg": 0.5}, "stage.S31.aero.roll_forcing_per_rad"),
    ({"stage.S31.aero.fin_cant_deg": 0.5, "stage.S31.aero.roll_forcing_per_rad": 2.0},
     "stage.S31.aero.roll_damping_per_rad"),
    ({"stage.S31.motor.thrust_misalignment_deg": 0.1}, "stage.S31.motor.nozzle_m"),
])
def test_incomplete_roll_or_thrust_line_input_is_refused(override, key):
    """Oracle: the input rules, on the built-in rigid vsb30-esrange: a cant without its
    forcing coefficient or without roll damping, a misalignment without the nozzle's
    position, each refused naming the file and the key."""
    m = lhvts.load_mission("vsb30-esrange", override)
    with pytest.raises(InputError) as e:
        lhvts.simulate(m)
    assert e.value.key == key and "vsb30-esrange" in str(e.value.file)


def test_roll_damping_of_the_wrong_sign_is_refused():
    """Oracle: the input rule: C_lp > 0 would drive the roll instead of damping it; the file's
    value is refused naming the key."""
    with pytest.raises(InputError) as e:
        lhvts.load_mission("vsb30-esrange", {"stage.S31.aero.roll_damping_per_rad": 3.0})
    assert e.value.key == "stage.S31.aero.roll_damping_per_rad"


def test_spin_action_in_a_mission_file(tmp_path):
    """Oracle (the action's definition and the roll equation): ``spin_rps:2.5`` at rail exit of
    the rigid vsb30-esrange (no roll keys: no axial moment, so dp/dt = 0) gives 2.5 rev/s =
    900 deg/s from rail exit on while the rigid model flies (NaN after it, in the free flight
    of the later phases), to 1e-9; its number is the parameter path event.<i>.do.0 (set to 3:
    1080 deg/s)."""
    from lhvts.input import builtin_path
    text = builtin_path("vsb30-esrange").read_text()
    path = tmp_path / "spin.toml"
    path.write_text(text + '\n[[event]]\nwhen = "rail_exit"\ndo = ["spin_rps:2.5"]\n')
    m = lhvts.load_mission(path)
    i = len(m.events) - 1
    for ov, want in (({}, 900.0), ({f"event.{i}.do.0": 3.0}, 1080.0)):
        traj = lhvts.simulate(lhvts.load_mission(path, ov))
        t_rail = next(e["time_s"] for e in traj.events if e["event"] == f"event[{i}]")
        t = np.asarray(traj["time_s"])
        r = np.asarray(traj["roll_rate_dps"])[t > t_rail + 1e-6]
        r = r[np.isfinite(r)]
        assert r.size > 100 and np.abs(r / want - 1).max() < 1e-9


def test_dispersed_misalignment_needs_the_nozzle():
    """Oracle: the input rule: a Monte Carlo dispersion of a motor's thrust_misalignment_deg in
    a rigid flight without the motor's nozzle_m would fly a moment without an arm; refused
    naming the dispersion entry. With nozzle_m the same mission compiles."""
    from lhvts.core.compile import compile_mission
    from lhvts.spec import Distribution
    path = "stage.S31.motor.thrust_misalignment_deg"
    m = dataclasses.replace(lhvts.load_mission("vsb30-esrange"),
                            dispersion=((path, Distribution("normal", sigma=0.1)),))
    with pytest.raises(InputError) as e:
        compile_mission(m)
    assert e.value.key == f'dispersion."{path}"'
    s31 = m.stages[0]
    ok = dataclasses.replace(m, stages=(dataclasses.replace(
        s31, motor=dataclasses.replace(s31.motor, nozzle_m=11.5)),) + m.stages[1:])
    assert compile_mission(ok).paths[path] >= 0
