"""Extra states of a during-routine (hook "states", docs/routines.md): appended after the
built-in state, integrated by every stepper, sampled, located by events, in the summary.

Oracles, per test: closed forms (dx/dt = 1 gives x = t; dx/dt = -k x gives x0 exp(-k t); a
first-order actuator lag driving a force gives the lag's closed-form velocity in vacuum), the
convergence order of RK4 (the error falls as h^4), the event's closed-form time, and the
single flight for studies (a sweep and a Monte Carlo sample equal single runs)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from lhvts.errors import InputError
from lhvts.flight import simulate
from lhvts.routines import routine
from lhvts.spec import Condition, Environment, Event, InitialState, Integrator, Mission, Stage

VACUUM = Environment(earth="sphere", radius_m=6371000.0, gravity="constant", g0_mps2=0.0,
                     rotation=False, atmosphere="none")
MASS = 100.0


def _file(tmp_path, name, text):
    (tmp_path / name).write_text(text)
    return tmp_path


def _mission(tmp_path, routines, method="rk4", step_s=0.01, max_time_s=10.0, events=(),
             rtol=1e-10, atol=1e-9):
    """A body coasting in vacuum without gravity (the extra states are all that happens)."""
    return Mission(name="xs", stages=(Stage("body", MASS),), environment=VACUUM, launch=None,
                   initial_state=InitialState(altitude_m=1e5, velocity_east_mps=100.0,
                                              velocity_up_mps=50.0, elevation_deg=30.0,
                                              dynamics="free"),
                   integrator=Integrator(method=method, step_s=step_s, output_step_s=0.5,
                                         max_time_s=max_time_s, rtol=rtol, atol=atol),
                   events=tuple(events), routines=tuple(routines))


CLOCK = "def clock(t, y, aux, p, out):\n    out[0] = 1.0\n"
DECAY = "def decay(t, y, aux, p, out):\n    out[0] = -p[0] * y[NSTATE]\n"
DECAY_HEAD = "from lhvts.core.layout import NSTATE\n\n"


@pytest.mark.parametrize("method", ["rk4", "adaptive"])
def test_clock_state_equals_time(tmp_path, method):
    """Oracle: closed form -- dx/dt = 1 from x(0) = 0 gives x = t at every sample, every event
    instant and at the end (the issue's oracle), to 1e-9."""
    folder = _file(tmp_path, "clock.py", CLOCK)
    r = routine("during", "clock.py", "clock", hook="states", states=["clock_s"],
                initial=[0.0], base_dir=folder)
    tr = simulate(_mission(tmp_path, [r], method), allow_code=True)
    np.testing.assert_allclose(tr["clock_s"], tr["time_s"], rtol=1e-9, atol=1e-9)
    s = tr.summary()
    assert s["user"]["clock_s"] == pytest.approx(10.0, rel=1e-9, abs=1e-9)
    assert tr["time_s"][-1] == pytest.approx(10.0)


def _decay(tmp_path, k, **kw):
    folder = _file(tmp_path, "decay.py", DECAY_HEAD + DECAY)
    r = routine("during", "decay.py", "decay", {"k_per_s": k}, hook="states", states=["x"],
                initial=[2.0], base_dir=folder)
    return simulate(_mission(tmp_path, [r], **kw), allow_code=True)


def test_decay_rk4_converges_at_fourth_order(tmp_path):
    """Oracle: convergence order -- dx/dt = -k x, x(0) = 2 has x = 2 exp(-k t); RK4's global
    error at t = 10 s falls by 2^4 = 16 when the step halves (15-17 accepted)."""
    k = 1.0
    exact = 2.0 * math.exp(-k * 10.0)
    errs = [abs(_decay(tmp_path, k, step_s=h).summary()["user"]["x"] - exact) for h in (0.1, 0.05, 0.025)]
    for a, b in zip(errs, errs[1:]):
        assert 15.0 < a / b < 17.0, errs
    tr = _decay(tmp_path, k, step_s=0.01)
    np.testing.assert_allclose(tr["x"], 2.0 * np.exp(-k * tr["time_s"]), rtol=1e-8)


def test_decay_adaptive_controls_the_extra_state(tmp_path):
    """Oracle: closed form 2 exp(-k t) -- the adaptive steps follow the extra state (in the error
    norm by default): the final value to 1e-8 relative, the samples (cubic Hermite between
    steps) to 1e-9; without error control the kinematic state alone (a coast: trivial) sets
    the steps and the extra state's final value is far less accurate."""
    k = 3.0
    exact = 2.0 * math.exp(-k * 10.0)
    tr = _decay(tmp_path, k, method="adaptive", rtol=1e-10, atol=1e-12)
    assert tr.summary()["user"]["x"] == pytest.approx(exact, rel=1e-8)
    np.testing.assert_allclose(tr["x"], 2.0 * np.exp(-k * tr["time_s"]), rtol=0, atol=1e-9)
    folder = _file(tmp_path, "decay.py", DECAY_HEAD + DECAY)
    r = routine("during", "decay.py", "decay", {"k_per_s": k}, hook="states", states=["x"],
                initial=[2.0], base_dir=folder, error_control=False)
    off = simulate(_mission(tmp_path, [r], "adaptive", rtol=1e-10, atol=1e-12), allow_code=True)
    assert abs(off.summary()["user"]["x"] - exact) > 1e3 * abs(tr.summary()["user"]["x"] - exact)


def test_error_control_off_leaves_the_steps_to_the_kinematic_state(tmp_path):
    """Oracle: the error norm's definition -- with error_control = false the extra state does
    not enter it: the steps (and the kinematic history) are those of the flight without the
    routine, bit for bit."""
    folder = _file(tmp_path, "decay.py", DECAY_HEAD + DECAY)
    r = routine("during", "decay.py", "decay", {"k_per_s": 3.0}, hook="states", states=["x"],
                initial=[2.0], base_dir=folder, error_control=False)
    got = simulate(_mission(tmp_path, [r], "adaptive"), allow_code=True)
    ref = simulate(_mission(tmp_path, [], "adaptive"))
    for col in ("time_s", "x_m", "y_m", "vx_mps", "vy_mps"):
        np.testing.assert_array_equal(got[col], ref[col])
    assert got.summary()["cost"]["steps"] == ref.summary()["cost"]["steps"]


def test_actuator_lag_feeding_a_force_matches_the_closed_form(tmp_path):
    """Oracle: closed form -- an actuator dF/dt = (F_cmd - F) / tau from F(0) = 0 driving an
    axial force on a constant mass in vacuum: F = F_cmd (1 - exp(-t/tau)) and the speed along
    the fixed axis v = v0 + F_cmd/m (t - tau (1 - exp(-t/tau))), to 1e-9 relative."""
    text = ("from lhvts.core.layout import NSTATE\n\n"
            "def lag(t, y, aux, p, out):\n    out[0] = (p[0] - y[NSTATE]) / p[1]\n\n"
            "def push(t, y, aux, p, out):\n    out[0] = y[NSTATE]\n    out[1] = 0.0\n")
    folder = _file(tmp_path, "act.py", text)
    f_cmd, tau = 3000.0, 0.7
    rs = [routine("during", "act.py", "lag", {"f_cmd_N": f_cmd, "tau_s": tau}, hook="states",
                  states=["actuator_N"], base_dir=folder),
          routine("during", "act.py", "push", base_dir=folder)]
    tr = simulate(_mission(tmp_path, rs, step_s=0.005), allow_code=True)
    t = tr["time_s"]
    np.testing.assert_allclose(tr["actuator_N"], f_cmd * (1 - np.exp(-t / tau)), rtol=1e-9, atol=1e-6)
    th = math.radians(60.0)
    v0 = np.hypot(tr["vx_mps"][0], tr["vy_mps"][0])
    along = tr["vx_mps"] * math.cos(th) + tr["vy_mps"] * math.sin(th)
    v_ax0 = tr["vx_mps"][0] * math.cos(th) + tr["vy_mps"][0] * math.sin(th)
    assert v0 > 0
    np.testing.assert_allclose(along, v_ax0 + f_cmd / MASS * (t - tau * (1 - np.exp(-t / tau))),
                               rtol=1e-9)


@pytest.mark.parametrize("method", ["rk4", "adaptive"])
def test_event_above_an_extra_state_fires_at_the_closed_form_time(tmp_path, method):
    """Oracle: closed form -- x = t (dx/dt = 1) crosses 3.705 at t = 3.705 s, inside an RK4
    step of 0.01 s; above:clock_s:3.705 fires there (located on the integrator's step, not on
    the output grid). (A value the state reaches exactly at a step's end, within the
    locator's arming band of 1e-9, is not seen: a property of the engine's event arming, the
    same for built-in conditions such as above:time_s on the step grid.)"""
    folder = _file(tmp_path, "clock.py", CLOCK)
    r = routine("during", "clock.py", "clock", hook="states", states=["clock_s"],
                base_dir=folder)
    ev = Event(Condition("above", value=3.705, quantity="clock_s"), ())
    tr = simulate(_mission(tmp_path, [r], method, events=[ev]), allow_code=True)
    times = [e["time_s"] for e in tr.events if e["event"] == "event[0]"]
    assert times == [pytest.approx(3.705, abs=1e-9)]


def test_state_names_may_not_clash_with_builtin_columns(tmp_path):
    """Oracle: the mission file's rule -- an extra state named like a built-in column or
    quantity is an InputError naming the key."""
    folder = _file(tmp_path, "clock.py", CLOCK)
    for bad in ("mach", "altitude_m", "time_s"):
        with pytest.raises(InputError, match="clashes"):
            routine("during", "clock.py", "clock", hook="states", states=[bad], base_dir=folder)
    with pytest.raises(InputError, match="initial"):
        routine("during", "clock.py", "clock", hook="states", states=["a"], initial=[1.0, 2.0],
                base_dir=folder)


PITCH = Path(__file__).resolve().parent.parent / "examples" / "routines" / "pitch-dynamics.toml"


def test_pitch_dynamics_example_flies_its_state_as_the_axis_rate():
    """Oracle: the hook's definition -- the pitch-rate routine returns the extra state q, so in
    free flight the history's pitch rate (d theta/dt, deg/s nose up) equals the q_dps column
    to rounding; and weathercock stability: with Cm_alpha < 0 the axis follows v_A (|alpha|
    below 0.1 deg in the free ascent while the dynamic pressure is above 1 kPa; after apogee
    the axis, left pointing up, turns through large angles before it weathercocks again)."""
    t = simulate(PITCH, allow_code=True)
    free = t["phase"] == "free"
    assert free.sum() > 50
    np.testing.assert_allclose(t["pitch_rate_dps"][free], t["q_dps"][free], rtol=1e-12, atol=1e-15)
    s = t.summary()
    dense = free & (t["dynamic_pressure_Pa"] > 1e3) & (t["time_s"] < s["apogee"]["time_s"])
    assert dense.sum() > 10 and np.abs(t["alpha_deg"][dense]).max() < 0.1
    assert s["user"]["q_dps"] == t["q_dps"][-1]
    assert s["routines"][0]["states"] == ["q_dps"]


def test_extra_states_in_studies_equal_single_runs():
    """Oracles: each sweep row equals the single run with --set (the initial value is a
    parameter path); a local Monte Carlo sample equals the single flight with its values, and
    the statistics of user.q_dps are those of its per-flight column."""
    from lhvts.studies.api import montecarlo, sweep
    path = "routine.0.initial.q_dps"
    r = sweep(PITCH, path, [-1.0, 2.0], allow_code=True).to_pandas()
    for i, v in enumerate((-1.0, 2.0)):
        one = simulate(PITCH, [f"{path}={v!r}"], record=False, allow_code=True).summary()
        assert r["user.q_dps"][i] == one["user"]["q_dps"]
        assert r["apogee.altitude_m"][i] == one["apogee"]["altitude_m"]
    mc = montecarlo(PITCH, 4, seed=3, allow_code=True)
    t = mc.to_pandas()
    assert (t["status"] == 0).all()
    cm = "routine.0.parameters.cm_alpha_per_rad"
    for i in (0, 3):
        one = simulate(PITCH, [f"{path}={float(t[path][i])!r}", f"{cm}={float(t[cm][i])!r}"],
                       record=False, allow_code=True).summary()
        assert t["user.q_dps"][i] == one["user"]["q_dps"]
        assert t["impact.time_s"][i] == one["impact"]["time_s"]
    st = mc.summary()["user"]["q_dps"]
    assert st["mean"] == pytest.approx(t["user.q_dps"].to_numpy().mean(), rel=1e-14)
    assert st["count"] == 4


def test_state_and_after_quantity_names_must_differ(tmp_path):
    """Oracle: the mission file's rule -- the summary's user block holds both the extra states'
    final values and after-routines' quantities, so one name cannot be both (exit 2)."""
    import shutil
    from lhvts.input import load_mission
    folder = tmp_path
    shutil.copy(PITCH.parent / "pitch_dynamics.py", folder / "pitch_dynamics.py")
    (folder / "after.py").write_text("def f(t, p):\n    return {'q_dps': 1.0}\n")
    text = PITCH.read_text()
    text = text[:text.index("\n[dispersion]") + 1] + ('[[routine]]\nkind = "after"\nfile = "after.py"\n'
                                                 'function = "f"\nsummary = ["q_dps"]\n')
    (folder / "m.toml").write_text(text)
    with pytest.raises(InputError, match="q_dps"):
        load_mission(folder / "m.toml", allow_code=True)


def test_clashing_state_name_in_a_mission_file_is_exit_2(capsys, tmp_path):
    """Oracle: the mission file's rule -- exit code 2, one message naming the file and the key
    (routine[0].states), no traceback."""
    import shutil

    from lhvts.cli import main
    shutil.copy(PITCH.parent / "pitch_dynamics.py", tmp_path / "pitch_dynamics.py")
    text = PITCH.read_text().replace('states = ["q_dps"]', 'states = ["mach"]')
    (tmp_path / "m.toml").write_text(text.replace("  q_dps = 0.0", "  mach = 0.0"))
    capsys.readouterr()
    assert main(["run", str(tmp_path / "m.toml"), "--allow-code", "--no-plots",
                 "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "m.toml" in err and "routine[0].states" in err and "clashes" in err
    assert "Traceback" not in err
