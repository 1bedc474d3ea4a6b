"""The flight-path hold ``flight_path_deg:<g>`` (issue 14 item 3; docs/model.md, Guidance): the
angle of attack solved from the force balance for d(gamma)/dt = 0 within max_alpha_deg, the
capture at the alpha limit, the saturation warning, the input rules."""

from __future__ import annotations

import dataclasses
import sys

import numpy as np
import pytest

from test_guidance import alpha_cmd, at, glider, guidance_times, since
from lhvts.errors import InputError
from lhvts.flight import simulate
from lhvts.input import mission_from_dict
from lhvts.spec import Action, Environment, Guidance
import clirun

AMAX = 10.0
HOLD_TOL_DEG = {"rk4": 1e-9, "adaptive": 1e-6}   # gamma held: truncation error of the method
GM_WGS84 = 3.986004418e14       # m^3/s^2, the WGS84 defining constant (NIMA TR8350.2, 3rd ed.)
WARN_TEXT = "flight_path_deg: hold needed more than guidance.max_alpha_deg"
OFF_TEXT = "flight_path_deg: hold keeps a flight-path angle more than 0.01 deg from its command"


def fpa(value):
    return Action("flight_path_deg", value=value)


def glide(events, method="rk4", gamma=0.0, cl=8.0, guidance=Guidance(max_alpha_deg=AMAX),
          tmax=60.0, gravity="j2"):
    """The lifting glider of test_guidance at 30 km, Mach 7 in still air."""
    m = glider(events, guidance=guidance, method=method, gamma=gamma, alt=30e3, cl=cl, tmax=tmax)
    st = dataclasses.replace(m.initial_state, speed_mps=None, mach=7.0)
    env = Environment(atmosphere="us1976", gravity=gravity)
    return dataclasses.replace(m, initial_state=st, environment=env)


@pytest.mark.parametrize("method", ["rk4", "adaptive"])
def test_level_glide_holds_gamma(method):
    """Oracle: the command itself. flight_path_deg:0 from the start of a lifting glide at 30 km,
    Mach 7: every sample's Earth-relative flight-path angle is 0 to the method's truncation error
    (RK4 1e-9 deg, adaptive at rtol 1e-10 1e-6 deg), alpha inside +-max_alpha_deg, no warning."""
    tr = simulate(glide([at(0.0, fpa(0.0))], method=method))
    c = tr.columns
    assert np.max(np.abs(c["flight_path_angle_air_deg"])) < HOLD_TOL_DEG[method]
    a = c["alpha_deg"]
    assert 0.0 < a.min() and a.max() < AMAX                   # lifting, inside the limit
    assert a[-1] > a[0] + 0.5       # the glider slows: alpha* grows (not a constant command)
    assert not any("max_alpha_deg" in w for w in tr.summary()["warnings"])


def test_level_glide_lift_is_the_equilibrium_glide_lift():
    """Oracle: closed form. In a level glide (gamma = 0 held, no thrust, no wind, point-mass
    gravity GM/r^2 of WGS84) the radial balance at r'' = 0 is the equilibrium glide condition
    L = m (g - v^2 / r), v the inertial speed, r the distance from the centre: the history's lift
    at the solved alpha meets it to the solve's tolerance (1e-13 rad of alpha: ~1e-9 relative)."""
    tr = simulate(glide([at(0.0, fpa(0.0))], gravity="point_mass"))
    c = tr.columns
    r = np.hypot(c["x_m"], c["y_m"])
    v = c["speed_inertial_mps"]
    lift = c["mass_kg"] * (GM_WGS84 / r**2 - v**2 / r)
    assert np.max(np.abs(c["lift_N"] / lift - 1.0)) < 1e-8


def test_no_lift_flies_at_the_limit_and_warns():
    """Oracle: the force balance has no alpha in it. Without lift (cl 0, drag independent of
    alpha) nothing can hold gamma: the engine flies at +max_alpha_deg (the nose-up limit, gamma
    falling everywhere) and warns; gamma falls as in free flight."""
    tr = simulate(glide([at(0.0, fpa(0.0))], cl=0.0, tmax=20.0))
    c = tr.columns
    assert np.max(np.abs(c["alpha_deg"] - AMAX)) < 1e-9
    assert c["flight_path_angle_air_deg"][-1] < -1.0
    assert any(WARN_TEXT in w for w in tr.summary()["warnings"])


def test_unreachable_capture_flies_at_the_limit_and_warns():
    """Oracle: the force balance has no alpha in it. Without lift, from gamma = -3 deg, the
    capture of flight_path_deg:0 flies at +max_alpha_deg for good (gamma keeps falling, no
    guidance switch) and warns."""
    tr = simulate(glide([at(1.0, fpa(0.0))], cl=0.0, gamma=-3.0, tmax=20.0))
    c = tr.columns
    t = c["time_s"]
    assert np.max(np.abs(c["alpha_deg"][since(t, 1.0)] - AMAX)) < 1e-9
    assert c["flight_path_angle_air_deg"][-1] < -4.0
    assert guidance_times(tr) == []
    assert any(WARN_TEXT in w for w in tr.summary()["warnings"])


def test_reachable_capture_does_not_warn():
    """Oracle: the warning's rule. A capture that reaches the command (lifting glider, from -3
    deg) is not saturated: no warning."""
    tr = simulate(glide([at(1.0, fpa(0.0))], gamma=-3.0))
    assert not any(WARN_TEXT in w for w in tr.summary()["warnings"])


@pytest.mark.parametrize("method", ["rk4", "adaptive"])
def test_capture_at_the_limit_then_hold(method):
    """Oracle: the located switch. From gamma = -3 deg, flight_path_deg:0 at 1 s flies at
    alpha = +max_alpha_deg (exactly) until gamma reaches 0 at the located guidance switch, then
    holds 0 (each later sample within the method's tolerance)."""
    tr = simulate(glide([at(1.0, fpa(0.0))], method=method, gamma=-3.0))
    c = tr.columns
    t = c["time_s"]
    sw = guidance_times(tr)
    assert len(sw) == 1 and 1.0 < sw[0] < 60.0
    capturing = since(t, 1.0) & (t < sw[0])
    assert capturing.sum() > 5
    assert np.max(np.abs(c["alpha_deg"][capturing] - AMAX)) < 1e-9
    g = c["flight_path_angle_air_deg"]
    assert np.all(np.diff(g[capturing]) > 0.0)
    held = t > sw[0]
    assert np.max(np.abs(g[held])) < 10 * HOLD_TOL_DEG[method]
    assert np.max(c["alpha_deg"][held]) < AMAX


def test_capture_under_the_pitch_rate_limit():
    """Oracle: the limits. With max_pitch_rate_dps the axis never turns faster than the limit
    (capture, then the turn toward alpha*), and once it follows alpha* gamma stays constant (the
    value reached after the turn: the hold does not go back, docs/model.md)."""
    lim = 2.0
    gd = Guidance(max_alpha_deg=AMAX, max_pitch_rate_dps=lim)
    tr = simulate(glide([at(1.0, fpa(0.0))], gamma=-3.0, guidance=gd))
    c = tr.columns
    t = c["time_s"]
    assert np.nanmax(np.abs(c["pitch_rate_dps"])) <= lim * (1 + 1e-12)
    sw = guidance_times(tr)
    assert len(sw) >= 2                       # capture's end; the axis catching up on alpha*
    after = t > sw[-1]
    g = c["flight_path_angle_air_deg"][after]
    assert np.max(np.abs(g - g[0])) < 1e-8
    # the angle held is not the command (0 deg): the summary says so, never silently
    assert abs(g[0]) > 0.01
    assert any(OFF_TEXT in w for w in tr.summary()["warnings"])


def test_hold_on_its_command_does_not_warn_off():
    """Oracle: the warning's rule. A hold that keeps the commanded angle (no rate limit) does
    not carry the off-command warning."""
    tr = simulate(glide([at(1.0, fpa(0.0))], gamma=-3.0))
    assert not any(OFF_TEXT in w for w in tr.summary()["warnings"])


def test_other_commands_replace_the_hold():
    """Oracle: the commands themselves. flight_path_deg:0 from 0 s, then alpha_deg:3 at 5 s:
    alpha is 3 deg to 1e-9 after it (gamma no longer held); pitch_rate_dps:0.5 instead turns
    the axis at 0.5 deg/s exactly."""
    tr = simulate(glide([at(0.0, fpa(0.0)), at(5.0, alpha_cmd(3.0))], tmax=20.0))
    c = tr.columns
    t = c["time_s"]
    assert np.max(np.abs(c["flight_path_angle_air_deg"][t < 5.0])) < 1e-9
    assert np.max(np.abs(c["alpha_deg"][since(t, 5.0)] - 3.0)) < 1e-9
    assert np.min(c["flight_path_angle_air_deg"][t > 10.0]) < -0.01
    tr = simulate(glide([at(0.0, fpa(0.0)), at(5.0, Action("pitch_rate_dps", value=0.5))],
                        tmax=20.0))
    c = tr.columns
    assert np.all(np.abs(c["pitch_rate_dps"][since(c["time_s"], 5.0)] - 0.5) < 1e-12)


def _raw(do, **guidance):
    raw = {"mission": {"name": "g"},
           "initial_state": {"altitude_m": 30e3, "mach": 7.0, "flight_path_angle_deg": 0.0},
           "environment": {"atmosphere": "us1976"},
           "stage": [{"name": "b", "inert_mass_kg": 400.0,
                      "aero": {"reference_area_m2": 0.15, "cl_alpha_per_rad": 8.0,
                               "cd": {"mach": [0, 10], "value": [0.3, 0.3]}}}],
           "event": [{"when": "time:1", "do": do}]}
    if guidance:
        raw["guidance"] = guidance
    return raw


@pytest.mark.parametrize("do, guidance, words", [
    (["flight_path_deg:0"], {}, "needs guidance.max_alpha_deg"),
    (["flight_path_deg:95"], {"max_alpha_deg": 10.0}, "< 90"),
    (["flight_path_deg"], {"max_alpha_deg": 10.0}, "needs a value"),
    (["flight_path_deg:0", "dynamics:free"], {"max_alpha_deg": 10.0}, "dynamics: action first"),
])
def test_bad_flight_path_input_names_the_key(do, guidance, words):
    """Oracle: the input rules (one InputError naming the key)."""
    with pytest.raises(InputError) as exc:
        mission_from_dict(_raw(do, **guidance), source="g.toml")
    assert exc.value.key.startswith("event[0].do") and words in str(exc.value)


def test_flight_path_value_is_a_parameter_path():
    """Oracle: the parameter paths. --set reaches a flight_path_deg: action's value."""
    from lhvts.core.compile import compile_mission
    m = mission_from_dict(_raw(["flight_path_deg:0"], max_alpha_deg=10.0), source="g.toml")
    assert "event.0.do.0" in compile_mission(m).paths


def test_missing_alpha_limit_on_the_command_line_exits_2(tmp_path):
    """Oracle: the CLI contract (exit code 2, one message naming the file and the key, no
    traceback)."""
    f = tmp_path / "bad.toml"
    f.write_text('[mission]\nname = "g"\n[initial_state]\naltitude_m = 30000.0\nmach = 7.0\n'
                 'flight_path_angle_deg = 0.0\n[environment]\natmosphere = "us1976"\n'
                 '[[stage]]\nname = "b"\ninert_mass_kg = 400.0\n[stage.aero]\n'
                 'reference_area_m2 = 0.15\ncl_alpha_per_rad = 8.0\n'
                 'cd = { mach = [0, 10], value = [0.3, 0.3] }\n'
                 '[[event]]\nwhen = "time:1"\ndo = ["flight_path_deg:0"]\n')
    p = clirun.run([sys.executable, "-m", "lhvts", "run", str(f), "--no-plots", "--out",
                    str(tmp_path / "out")], capture_output=True, text=True, timeout=120)
    assert p.returncode == 2, p.stderr
    assert "max_alpha_deg" in p.stderr and "bad.toml" in p.stderr and "event[0].do" in p.stderr
    assert "Traceback" not in p.stderr
