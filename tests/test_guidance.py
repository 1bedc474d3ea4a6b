"""Built-in guidance (issue 14 item 3): the attitude commands alpha_deg: and alpha_schedule under
the vehicle's limits [guidance] max_pitch_rate_dps and max_alpha_deg (docs/model.md, Guidance)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from helpers import table
from lhvts.errors import InputError
from lhvts.flight import simulate
from lhvts.input import BUILTIN_DIR, load_mission, mission_from_dict
from lhvts.spec import (Action, Aero, Condition, Dynamics, Environment, Event, Guidance,
                        InitialState, Integrator, Mission, Stage)
import clirun

EXACT_DEG = 1e-9            # the exactness of a held alpha
BUILTIN_TEXT = (BUILTIN_DIR / "vsb30-hypersonic.toml").read_text()


def glider(events, guidance=Guidance(), method="rk4", alpha0=0.0, tmax=60.0, frame="air",
           dynamics="free", cl=8.0, gamma=-20.0, speed=2000.0, alt=40e3):
    """A lifting body entering the atmosphere at 2 km/s, 20 deg down, from 40 km."""
    body = Stage("glider", 400.0, aero=Aero(0.15, cd=table("mach", [0.0, 10.0], [0.30, 0.25]),
                                            cl_alpha_per_rad=cl))
    return Mission(
        name="glider", stages=(body,), environment=Environment(atmosphere="us1976"), launch=None,
        initial_state=InitialState(altitude_m=alt, speed_mps=speed, flight_path_angle_deg=gamma,
                                   alpha_deg=alpha0, dynamics=dynamics),
        integrator=Integrator(method=method, step_s=0.01, output_step_s=0.1, max_time_s=tmax,
                              rtol=1e-10, atol=1e-6),
        dynamics=Dynamics(turning_frame=frame), events=tuple(events), guidance=guidance)


def at(t, *actions):
    return Event(Condition("time", t), tuple(actions))


def alpha_cmd(value):
    return Action("alpha_deg", value=value)


def cols(traj):
    c = traj.columns
    return c["time_s"], c["alpha_deg"], c["pitch_rate_dps"], c


def since(t, t0):
    """Samples from the instant t0 on, after its events (the first sample at an event instant
    is the one before them)."""
    m = t > t0
    same = np.flatnonzero(t == t0)
    if same.size:
        m[same[-1]] = True
    return m


def guidance_times(traj):
    return [e["time_s"] for e in traj.events if e["event"] == "guidance"]


@pytest.mark.parametrize("method", ["rk4", "adaptive"])
def test_alpha_hold_is_exact(method):
    """Oracle: the command itself. From the action on, every sample's alpha is the commanded
    5 deg to 1e-9 deg (no limits: the axis goes to the command at once and is the command)."""
    traj = simulate(glider([at(1.0, alpha_cmd(5.0))], method=method))
    t, a, _, _ = cols(traj)
    held = since(t, 1.0)
    assert held.sum() > 400
    assert np.max(np.abs(a[held] - 5.0)) < EXACT_DEG
    assert np.all(np.abs(a[t < 1.0] - 5.0) > 4.0)    # before it: free flight from alpha 0


def test_alpha_hold_matches_the_trim_frame():
    """Oracle: an independent path of the engine. The turning manoeuvre's trim frame integrates
    the axis at d(theta)/dt = d(psi_A)/dt (alpha constant to integration accuracy); an
    alpha_deg: hold sets the axis algebraically. Same start at alpha 5 deg: same flight."""
    trim = simulate(glider([], method="adaptive", alpha0=5.0, dynamics="turning", frame="trim"))
    hold = simulate(glider([at(0.0, alpha_cmd(5.0))], method="adaptive", alpha0=5.0))
    for key in ("time_s", "altitude_m", "downrange_m"):
        assert hold.summary()["final"][key] == pytest.approx(trim.summary()["final"][key], rel=1e-7)
    assert hold.summary()["max_dynamic_pressure_descent"]["value_Pa"] == pytest.approx(
        trim.summary()["max_dynamic_pressure_descent"]["value_Pa"], rel=1e-7)


@pytest.mark.parametrize("method", ["rk4", "adaptive"])
def test_pitch_rate_limit_turns_at_the_limit_until_the_located_catch_up(method):
    """Oracles: a constant-rate turn (theta linear in t, at the limit) and the located event.
    Command 6 deg at 1 s from alpha 0 with max_pitch_rate_dps = 1: the axis turns nose-up at
    exactly 1 deg/s until the guidance event, where alpha is 6 deg (located, no overshoot), and
    holds 6 deg exactly afterwards; the pitch rate is never above the limit."""
    lim = 1.0
    traj = simulate(glider([at(1.0, alpha_cmd(6.0))], method=method,
                           guidance=Guidance(max_pitch_rate_dps=lim)))
    t, a, pr, c = cols(traj)
    tc = guidance_times(traj)
    assert len(tc) >= 1
    tc = tc[0]
    assert 2.0 < tc < 10.0
    turning = (t > 1.0) & (t < tc)
    assert turning.sum() > 10
    assert np.all(np.abs(pr[turning] - lim) < 1e-9)              # at the limit
    theta = c["theta_rad"]
    th1 = theta[np.argmin(np.abs(t - 1.0))]
    assert np.allclose(theta[turning], th1 - math.radians(lim) * (t[turning] - 1.0), atol=1e-9,
                       rtol=0)                                   # east: nose-up is clockwise
    assert np.all(a[turning] < 6.0)                              # no overshoot while turning
    row = np.argmin(np.abs(t - tc))
    assert t[row] == pytest.approx(tc, abs=1e-12)                # a sample at the event
    later = guidance_times(traj)[1:] + [np.inf]   # (in denser air the limit binds again)
    after = since(t, tc) & (t < later[0])
    assert after.sum() > 100
    assert np.max(np.abs(a[after] - 6.0)) < EXACT_DEG
    assert np.nanmax(np.abs(pr)) <= lim + 1e-9


@pytest.mark.parametrize("method", ["rk4", "adaptive"])
def test_pitch_rate_limit_binds_during_a_hold(method):
    """Oracle: the limit. A hold at 10 deg into denser air needs an ever faster pitch rate (the
    lift turns the flight path): the first guidance event is where the command reaches
    max_pitch_rate_dps = 1 (located: the pitch rate there is the limit; the unlimited hold peaks
    at 1.48 deg/s); from then on the axis turns at the limit, alpha leaves the command, and no
    sample's pitch rate exceeds 1 deg/s."""
    lim = 1.0
    traj = simulate(glider([at(0.0, alpha_cmd(10.0))], method=method, alpha0=10.0, tmax=40.0,
                           guidance=Guidance(max_pitch_rate_dps=lim)))
    t, a, pr, _ = cols(traj)
    tl = guidance_times(traj)[0]
    before = t < tl
    assert np.max(np.abs(a[before] - 10.0)) < EXACT_DEG
    assert np.all(np.abs(pr[before]) < lim)
    row = np.argmin(np.abs(t - tl))
    assert abs(pr[row]) == pytest.approx(lim, abs=1e-9)         # located on the limit
    assert np.nanmax(np.abs(pr)) <= lim + 1e-9
    assert np.nanmax(np.abs(a[t > tl + 1.0] - 10.0)) > 0.01     # the limit changed the flight


def test_alpha_limit_binds():
    """Oracle: the limit. A command of 12 deg with max_alpha_deg = 4 holds 4 deg exactly; a
    schedule through +-12 deg is clipped at +-4."""
    traj = simulate(glider([at(1.0, alpha_cmd(12.0))], guidance=Guidance(max_alpha_deg=4.0)))
    t, a, _, _ = cols(traj)
    assert np.max(np.abs(a[since(t, 1.0)] - 4.0)) < EXACT_DEG
    sched = table("time_s", [0.0, 10.0, 20.0], [12.0, 0.0, -12.0])
    traj = simulate(glider([at(1.0, Action("alpha_schedule"))],
                           guidance=Guidance(max_alpha_deg=4.0, alpha_schedule=sched)))
    t, a, _, _ = cols(traj)
    want = np.clip(np.interp(t - 1.0, [0.0, 10.0, 20.0], [12.0, 0.0, -12.0]), -4.0, 4.0)
    s = since(t, 1.0)
    assert np.max(np.abs(a[s] - want[s])) < EXACT_DEG
    assert np.nanmax(np.abs(a)) <= 4.0 + EXACT_DEG


@pytest.mark.parametrize("method", ["rk4", "adaptive"])
def test_alpha_schedule_in_time_and_in_mach(method):
    """Oracle: the table, interpolated independently (numpy.interp) at each sample's time since
    the action or at its Mach number."""
    x, y = [0.0, 5.0, 12.0, 30.0], [6.0, 4.0, 1.0, 0.5]
    traj = simulate(glider([at(2.0, Action("alpha_schedule"))], method=method,
                           guidance=Guidance(alpha_schedule=table("time_s", x, y))))
    t, a, _, _ = cols(traj)
    s = since(t, 2.0)
    assert np.max(np.abs(a[s] - np.interp(t[s] - 2.0, x, y))) < EXACT_DEG
    xm, ym = [2.0, 4.0, 6.0], [1.0, 3.0, 8.0]
    traj = simulate(glider([at(2.0, Action("alpha_schedule"))], method=method,
                           guidance=Guidance(alpha_schedule=table("mach", xm, ym))))
    t, a, _, c = cols(traj)
    s = since(t, 2.0)
    assert np.max(np.abs(a[s] - np.interp(c["mach"][s], xm, ym))) < EXACT_DEG


def test_mach_schedule_rate_is_the_derivative_of_the_command():
    """Oracle: a finite difference of the history. Under a Mach schedule the axis rate (pitch
    rate column) is d(psi_A + alpha(Mach))/dt; a central difference of theta over 0.1 s agrees
    to the difference's own error."""
    xm, ym = [2.0, 6.0], [1.0, 9.0]
    traj = simulate(glider([at(0.0, Action("alpha_schedule"))], method="adaptive",
                           guidance=Guidance(alpha_schedule=table("mach", xm, ym)), tmax=20.0))
    t, _, pr, c = cols(traj)
    th = np.unwrap(c["theta_rad"])
    i = np.arange(5, len(t) - 5)
    i = i[(np.abs(t[i] - np.round(t[i], 1)) < 1e-9) & (np.diff(t)[i] > 0.05) & (np.diff(t)[i - 1] > 0.05)]
    fd = -np.degrees((th[i + 1] - th[i - 1]) / (t[i + 1] - t[i - 1]))
    assert np.max(np.abs(fd - pr[i])) < 2e-3 * max(1.0, np.max(np.abs(pr[i])))


def test_pitch_rate_action_replaces_a_hold():
    """Oracle: the constant-rate closed form. A hold from 1 s, then pitch_rate_dps:0.5 at 5 s:
    after 5 s the axis turns at 0.5 deg/s exactly (theta linear), alpha no longer held; a
    dynamics: action replaces a hold too (free flight at the pitch rate in force)."""
    ev = [at(1.0, alpha_cmd(5.0)), at(5.0, Action("pitch_rate_dps", value=0.5))]
    traj = simulate(glider(ev))
    t, a, pr, c = cols(traj)
    s = since(t, 1.0) & (t < 5.0)
    assert np.max(np.abs(a[s] - 5.0)) < EXACT_DEG
    s = since(t, 5.0)
    assert np.all(np.abs(pr[s] - 0.5) < 1e-12)
    th5 = c["theta_rad"][np.argmin(np.abs(t - 5.0))]
    assert np.allclose(c["theta_rad"][s], th5 - math.radians(0.5) * (t[s] - 5.0), atol=1e-9,
                       rtol=0)
    assert np.nanmax(np.abs(a[s] - 5.0)) > 0.1
    traj = simulate(glider([at(1.0, alpha_cmd(5.0)), at(5.0, Action("dynamics", dynamics="free"))]))
    t, a, pr, _ = cols(traj)
    assert np.all(np.abs(pr[t > 5.0]) < 1e-12)                    # initial pitch rate 0


def test_limits_without_commands_change_nothing():
    """Oracle: bit-identity. [guidance] limits that no command reaches leave vsb30-v07 as it is
    (the same summary and history, bit for bit)."""
    base = simulate("vsb30-v07")
    limited = simulate("vsb30-v07", ["guidance.max_alpha_deg=30", "guidance.max_pitch_rate_dps=50"])
    assert limited.summary()["final"] == base.summary()["final"]
    for k, v in base.columns.items():
        assert np.array_equal(v, limited.columns[k], equal_nan=v.dtype.kind == "f"), k


def _raw(**guidance):
    raw = {"mission": {"name": "g"},
           "initial_state": {"altitude_m": 40e3, "speed_mps": 2000.0, "flight_path_angle_deg": -20.0},
           "environment": {"atmosphere": "us1976"},
           "stage": [{"name": "b", "inert_mass_kg": 400.0,
                      "aero": {"reference_area_m2": 0.15, "cd": {"mach": [0, 10], "value": [0.3, 0.3]}}}],
           "event": [{"when": "time:1", "do": ["alpha_deg:5"]}]}
    if guidance:
        raw["guidance"] = guidance
    return raw


@pytest.mark.parametrize("change, key, words", [
    (dict(guidance=dict(max_alpha_deg=95.0)), "guidance.max_alpha_deg", "< 90"),
    (dict(guidance=dict(max_pitch_rate_dps=0.0)), "guidance.max_pitch_rate_dps", "> 0"),
    (dict(guidance=dict(max_pitch_rate_dps=1.0), do=["pitch_rate_dps:-2"]), "event[0].do", "faster"),
    (dict(do=["alpha_schedule"]), "event[0].do", "[guidance.alpha_schedule]"),
    (dict(do=["alpha_deg:95"]), "event[0].do", "< 90"),
    (dict(guidance=dict(alpha_schedule={"altitude_m": [0, 1], "alpha_deg": [1, 2]})),
     "guidance.alpha_schedule", "time_s"),
    (dict(guidance=dict(max_roll=1.0)), "guidance.max_roll", "unknown"),
    (dict(do=["alpha_deg:5", "dynamics:free"]), "event[0].do", "write the dynamics: action first"),
    (dict(guidance=dict(alpha_schedule={"time_s": [0, 1], "alpha_deg": [1, 95]})),
     "guidance.alpha_schedule.alpha_deg", "(-90, 90)"),
])
def test_bad_guidance_input_names_the_key(change, key, words):
    """Oracle: the input rules (exit code 2 on the CLI: one InputError naming the key)."""
    raw = _raw(**change.get("guidance", {}))
    if "do" in change:
        raw["event"][0]["do"] = change["do"]
    with pytest.raises(InputError) as exc:
        mission_from_dict(raw, source="g.toml")
    assert exc.value.key.startswith(key) and words in str(exc.value)


def test_guidance_paths_reach_studies():
    """Oracle: the parameter paths. --set reaches the limits and an alpha_deg: action's value."""
    m = mission_from_dict(_raw(max_alpha_deg=8.0), source="g.toml")
    assert m.guidance.max_alpha_deg == 8.0
    from lhvts.core.compile import compile_mission
    c = compile_mission(m)
    assert "guidance.max_alpha_deg" in c.paths and "event.0.do.0" in c.paths
    assert c.P[c.paths["event.0.do.0"]] == 5.0
    m2 = dataclasses.replace(m, guidance=Guidance(max_alpha_deg=100.0))
    from lhvts.input import check_mission
    with pytest.raises(InputError):
        check_mission(m2)
    assert load_mission  # the file path is covered by the built-in missions


def test_bad_guidance_on_the_command_line_exits_2(tmp_path):
    """Oracle: the CLI contract (exit code 2, one message naming the file and the key, no
    traceback)."""
    import sys
    text = (BUILTIN_TEXT.replace('max_alpha_deg = 8.0', 'max_alpha_deg = 120.0'))
    f = tmp_path / "bad.toml"
    f.write_text(text)
    p = clirun.run([sys.executable, "-m", "lhvts", "run", str(f), "--no-plots", "--out",
                    str(tmp_path / "out")], capture_output=True, text=True, timeout=120)
    assert p.returncode == 2
    assert "guidance.max_alpha_deg" in p.stderr and "bad.toml" in p.stderr
    assert "Traceback" not in p.stderr


def test_builtin_hypersonic_holds_its_commands():
    """Oracles: the mission's own commands (docs/vsb30.md). vsb30-hypersonic: alpha 7.6 deg from
    the catch-up after the S30 jettison to 460 s, then the schedule (7.6 deg for 25 s, to 0 at
    45 s) to 1e-9 deg, pitch rate never above its 10 deg/s limit, alpha never above 8 deg."""
    traj = simulate("vsb30-hypersonic")
    t, a, pr, _ = cols(traj)
    tc = guidance_times(traj)
    assert len(tc) == 1 and 59.0 < tc[0] < 60.0      # the turn to 7.6 deg at the limit
    s = since(t, tc[0]) & (t < 460.0)
    assert np.max(np.abs(a[s] - 7.6)) < EXACT_DEG
    s = since(t, 460.0)
    want = np.interp(t[s] - 460.0, [0.0, 25.0, 45.0], [7.6, 7.6, 0.0])
    assert np.nanmax(np.abs(a[s] - want)) < EXACT_DEG
    assert np.nanmax(np.abs(pr)) <= 10.0 + 1e-9
    assert np.nanmax(np.abs(a[t > 59.0])) <= 8.0


def test_alpha_beyond_the_limit_while_turning_at_the_rate_limit_is_warned():
    """Oracle: the warning's definition. From alpha 20 deg a command of 5 deg with
    max_alpha_deg = 8 and max_pitch_rate_dps = 1: the axis needs 15 s at the limit, with alpha
    above 8 deg in dense air meanwhile: warned; from alpha 0 it never exceeds 8 deg: no warning."""
    g = Guidance(max_pitch_rate_dps=1.0, max_alpha_deg=8.0)
    warned = simulate(glider([at(1.0, alpha_cmd(5.0))], alpha0=20.0, guidance=g, tmax=30.0))
    assert any("max_alpha_deg" in w for w in warned.summary()["warnings"])
    quiet = simulate(glider([at(1.0, alpha_cmd(5.0))], alpha0=0.0, guidance=g, tmax=30.0))
    assert not any("max_alpha_deg" in w for w in quiet.summary()["warnings"])
