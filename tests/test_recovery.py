"""Recovery devices (``[[stage.recovery]]``, ``deploy:``) and aerodynamic configurations
(``[[stage.aero_config]]``, ``aero_config:``): issue 12 item 4, docs/model.md (recovery).

Oracles, per test: the closed form of a drag-only deceleration with a piecewise-linear drag
area (1/v(t) = 1/v0 + rho/(2m) * integral of CdS, exact only if the integrator lands on the
kinks of the opening); the terminal speed sqrt(2 m g / (rho CdS)) under a parachute at low
altitude; re-derivation of the drag q CdS(t) and q CD S at sampled times from the history's
own q; the located apogee plus the event's delay; bit-identity with the mission without the
device (a disabled device changes nothing); exit code 2 naming the key for bad input.
"""

from __future__ import annotations

import copy
import math
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

import lhvts
from lhvts.core.compile import compile_mission
from lhvts.errors import InputError
from lhvts.flight import ensure_compiled, resolve
from lhvts.input import builtin_path, load_mission, mission_from_dict

sys.path.insert(0, str(Path(__file__).resolve().parent))
import tomlw  # noqa: E402
import clirun  # noqa: E402

G0 = 9.80665
RHO0 = 1.225          # US 1976 sea-level density (kg/m^3)


def _drop(**recovery):
    """A 100 kg body without drag of its own, falling from 3 km (constant gravity, no rotation,
    US 1976), with one device ``main`` deployed at 2900 m on the way down."""
    dev = {"name": "main", "cds_m2": 20.0, **recovery}
    return {
        "mission": {"name": "drop"},
        "environment": {"gravity": "constant", "rotation": False, "atmosphere": "us1976"},
        "initial_state": {"altitude_m": 3000.0, "velocity_up_mps": -1.0},
        "integrator": {"method": "rk4", "step_s": 0.01, "max_time_s": 2000.0},
        "stage": [{"name": "payload", "inert_mass_kg": 100.0,
                   "aero": {"reference_area_m2": 0.01,
                            "cd": {"mach": [0.0, 5.0], "value": [0.0, 0.0]}},
                   "recovery": [dev]}],
        "event": [{"when": "altitude_below:2900", "do": ["deploy:main"]}],
    }


def _coast(method="rk4", **recovery):
    """Drag-only deceleration: no gravity, no rotation, a near-constant density (exponential
    atmosphere with a 1e12 m scale height), flying level at 100 m/s; the device opens at 2 s and
    the flight stops at 20 s."""
    dev = {"name": "chute", "cds_m2": 2.0, **recovery}
    return {
        "mission": {"name": "coast"},
        "environment": {"gravity": "constant", "g0_mps2": 0.0, "rotation": False,
                        "atmosphere": "exponential", "rho0_kgpm3": 1.2,
                        "scale_height_m": 1e12, "earth": "sphere"},
        "initial_state": {"altitude_m": 1000.0, "velocity_east_mps": 100.0,
                          "elevation_deg": 0.0},
        "integrator": {"method": method, "step_s": 0.01, "max_time_s": 20.0,
                       "rtol": 1e-12, "atol": 1e-9},
        "stage": [{"name": "body", "inert_mass_kg": 50.0,
                   "aero": {"reference_area_m2": 0.01,
                            "cd": {"mach": [0.0, 5.0], "value": [0.0, 0.0]}},
                   "recovery": [dev]}],
        "event": [{"when": "time:2.0", "do": ["deploy:chute"]}],
    }


def _area_integral(t, t_d, full, inflation, reefing):
    """Closed form of the integral of CdS from t_d to t (the documented opening: each level
    opens linearly from the previous one over ``inflation``, at the start of its own stage)."""
    levels = [(c, d) for c, d in reefing] + [(full, math.inf)]
    total, start, prev = 0.0, t_d, 0.0
    for level, duration in levels:
        end = min(t, start + duration)
        if end <= start:
            break
        ramp = min(inflation, end - start)
        if inflation > 0:     # the ramp part, then the held part
            frac = ramp / inflation
            total += ramp * (prev + 0.5 * (level - prev) * frac)
        total += level * (end - start - ramp)
        prev, start = level, start + duration
    return total


def _fly(raw, record=True):
    return lhvts.simulate(mission_from_dict(raw), record=record)


@pytest.mark.parametrize("method, rel", [("rk4", 1e-9), ("adaptive", 1e-8)])
def test_deceleration_matches_the_closed_form_with_its_kinks(method, rel):
    """Oracle: dv/dt = -rho v^2 CdS(t) / (2 m) gives 1/v = 1/v0 + rho/(2m) * int CdS dt, with
    CdS piecewise linear (0 -> 0.5 m^2 over 1.234 s, held to 5 s after deployment, -> 2 m^2 over
    1.234 s). A step across a kink (1.234 s is not a multiple of the 0.01 s step) would leave an
    error near 1e-6; the integrators land on them."""
    inflation, reef = 1.234, [(0.5, 3.0)]
    raw = _coast(method, inflation_s=inflation,
                 reefing=[{"cds_m2": c, "duration_s": d} for c, d in reef])
    tr = _fly(raw)
    speed = tr["speed_air_mps"]
    t = tr["time_s"]
    k = 0.5 * 1.2 / 50.0
    expected = 1.0 / (1.0 / 100.0 + k * np.array([_area_integral(x, 2.0, 2.0, inflation, reef)
                                                    for x in t]))
    # the final row is the integrator's own state at 20 s; every sample within the Hermite
    # interpolant's accuracy
    assert t[-1] == 20.0
    assert speed[-1] == pytest.approx(expected[-1], rel=rel)
    np.testing.assert_allclose(speed, expected, rtol=1e-7)
    dep = tr.summary()["recovery"]["devices"]["body.chute"]["deployment"]
    assert dep["time_s"] == 2.0 and dep["speed_air_mps"] == pytest.approx(100.0, rel=1e-12)


def test_drag_ramps_linearly_during_inflation():
    """Oracle: re-derivation of the drag from the history's own dynamic pressure: drag = q CdS(t)
    with CdS = 20 m^2 (t - t_d) / 4 s during the inflation, 20 m^2 after (the body has no drag of
    its own)."""
    tr = _fly(_drop(inflation_s=4.0))
    t_d = tr.summary()["recovery"]["deploy_time_s"]
    t, q, drag = tr["time_s"], tr["dynamic_pressure_Pa"], tr["drag_N"]
    cds = np.where(t < t_d, 0.0, 20.0 * np.clip((t - t_d) / 4.0, 0.0, 1.0))
    during = (t > t_d) & (t < t_d + 4.0)
    assert during.sum() >= 30
    np.testing.assert_allclose(drag[during], q[during] * cds[during], rtol=1e-12)
    after = t > t_d + 4.0
    np.testing.assert_allclose(drag[after], q[after] * 20.0, rtol=1e-12)
    assert np.all(drag[t < t_d] == 0.0)


def test_terminal_speed_under_the_parachute():
    """Oracle: at low altitude the descent speed is the terminal speed sqrt(2 m g / (rho CdS)),
    CdS the parachute's plus the body's own CD S (0.5 * 0.01 m^2 here), rho the US 1976 density
    at the impact (sea level). The residual is the lag behind the density gradient (< 0.1 %)."""
    raw = _drop(inflation_s=2.0)
    raw["stage"][0]["aero"]["cd"] = {"mach": [0.0, 5.0], "value": [0.5, 0.5]}
    s = _fly(raw, record=False).summary()
    v_term = math.sqrt(2 * 100.0 * G0 / (RHO0 * (20.0 + 0.5 * 0.01)))
    assert s["impact"]["speed_mps"] == pytest.approx(v_term, rel=1e-3)
    assert s["final"]["velocity_up_mps"] == pytest.approx(-s["impact"]["speed_mps"], rel=1e-12)
    rec = s["recovery"]
    assert rec["descent_time_s"] == pytest.approx(s["impact"]["time_s"] - rec["deploy_time_s"],
                                                  rel=1e-12)
    # about 2.9 km at about 9-10 m/s
    assert 250.0 < rec["descent_time_s"] < 340.0


def test_reefed_stages_hold_their_drag_area():
    """Oracle: re-derivation: with reefing [2 m^2 for 10 s] and no inflation time, drag = q * 2
    m^2 for 10 s after deployment, then q * 20 m^2; the summary's deployment is the event's
    located crossing (2900 m)."""
    tr = _fly(_drop(reefing=[{"cds_m2": 2.0, "duration_s": 10.0}]))
    s = tr.summary()
    dep = s["recovery"]["devices"]["payload.main"]["deployment"]
    assert dep["altitude_m"] == pytest.approx(2900.0, abs=1e-6)
    t, q, drag = tr["time_s"], tr["dynamic_pressure_Pa"], tr["drag_N"]
    t_d = dep["time_s"]
    reefed = (t > t_d) & (t < t_d + 10.0)
    full = t > t_d + 10.0
    np.testing.assert_allclose(drag[reefed], 2.0 * q[reefed], rtol=1e-12)
    np.testing.assert_allclose(drag[full], 20.0 * q[full], rtol=1e-12)


def test_deploy_at_apogee_plus_delay():
    """Oracle: the summary's located apogee time plus the event's delay_s is the deployment."""
    raw = _drop()
    raw["initial_state"] = {"altitude_m": 1000.0, "velocity_up_mps": 50.0}
    raw["event"] = [{"when": "apogee", "delay_s": 3.5, "do": ["deploy:main"]}]
    s = _fly(raw, record=False).summary()
    # apogee of a drag-free climb at 50 m/s under constant g: t = v0/g (the device opens later)
    assert s["apogee"]["time_s"] == pytest.approx(50.0 / G0, rel=1e-9)
    assert s["recovery"]["deploy_time_s"] == pytest.approx(s["apogee"]["time_s"] + 3.5, abs=1e-9)


def _raw(name):
    return tomllib.loads(builtin_path(name).read_text(encoding="utf-8"))


def _without_recovery(name):
    raw = _raw(name)
    raw["stage"][-1].pop("recovery")
    raw["event"] = [e for e in raw["event"] if "deploy:main" not in e["do"]]
    return raw


@pytest.mark.parametrize("name", ["vsb30-v07", "vsb30-hypersonic"])
@pytest.mark.parametrize("method", ["rk4", "adaptive"])
def test_a_disabled_device_changes_nothing(name, method):
    """Oracle: bit-identity with the same mission without the device and its deploy event: the
    time history, the event times and every summary number but the recovery section."""
    fly = ensure_compiled()
    with_dev = compile_mission(load_mission(name, [f"integrator.method={method}"]))
    raw = _without_recovery(name)
    raw["integrator"]["method"] = method
    without = compile_mission(mission_from_dict(raw))
    a = fly(with_dev.P, with_dev.I, with_dev.T, True)
    b = fly(without.P, without.I, without.T, True)
    assert a[0] == b[0] == 0
    assert np.array_equal(a[2], b[2], equal_nan=True)       # the history, bit for bit
    assert np.array_equal(a[3], b[3])                       # the event times
    n = b[1].size                                           # the summary without devices
    assert np.array_equal(a[1][:n], b[1], equal_nan=True)
    s = lhvts.simulate(name, [f"integrator.method={method}"], record=False).summary()
    dev = s["recovery"]["devices"]["payload.main"]
    assert dev == {"enabled": False, "deployment": None,
                   "note": "disabled (enabled = false): its deploy action does nothing"}
    assert s["recovery"]["descent_time_s"] is None


def test_builtin_parachute_switched_on_by_set():
    """Oracle: with --set stage.payload.recovery.main.enabled=true the built-in payload splashes
    down at the terminal speed sqrt(2 m g / (rho CdS)) of its 80 m^2 main parachute plus its own
    CD S (0.30 * 1.2268 * 0.1507 m^2 at low Mach), rho at sea level (US 1962 = US 1976 there),
    g within 0.3 % of g0 at the equator with J2 and rotation; the deployment is at 5 km; the
    impact stays a sea-level splash-down, and a too-fast opening is a warning."""
    on = lhvts.simulate("vsb30-v07", ["stage.payload.recovery.main.enabled=true"], record=False)
    s = on.summary()
    cds = 80.0 + 0.30 * 1.2268 * 0.1507
    v_term = math.sqrt(2 * 400.0 * G0 / (RHO0 * cds))
    assert s["impact"]["speed_mps"] == pytest.approx(v_term, rel=5e-3)
    dep = s["recovery"]["devices"]["payload.main"]["deployment"]
    assert dep["altitude_m"] == pytest.approx(5000.0, abs=1e-6)
    assert s["recovery"]["descent_time_s"] == pytest.approx(s["impact"]["time_s"] - dep["time_s"])
    assert s["recovery"]["descent_time_s"] > 60.0
    assert s["final"]["altitude_m"] == pytest.approx(0.0, abs=1e-6)
    off = lhvts.simulate("vsb30-v07", record=False).summary()
    assert abs(s["impact"]["downrange_m"] - off["impact"]["downrange_m"]) < 5e3
    assert any("deployed at a dynamic pressure" in w for w in s["warnings"])
    assert not any("deployed at a dynamic pressure" in w for w in off["warnings"])


def test_sweep_of_the_drag_area_matches_single_flights():
    """Oracle: one single ``simulate`` flight per value; the batch (P varied in place) must give
    the same impact speed and descent time."""
    ov = ["stage.payload.recovery.main.enabled=true", "integrator.method=adaptive"]
    r = lhvts.sweep("vsb30-v07", "stage.payload.recovery.main.cds_m2", [60.0, 100.0],
                    overrides=ov)
    df = r.to_pandas()
    for value, speed in zip(df["stage.payload.recovery.main.cds_m2"], df["impact.speed_mps"]):
        one = lhvts.simulate("vsb30-v07", ov + [f"stage.payload.recovery.main.cds_m2={value}"],
                             record=False).summary()
        assert speed == pytest.approx(one["impact"]["speed_mps"], rel=1e-12)
    assert df["impact.speed_mps"].iloc[0] > df["impact.speed_mps"].iloc[1]


def test_aero_config_switches_the_drag_table():
    """Oracle: re-derivation of the drag from the history's q: CD S with the stage's own CD (0.1)
    before 5 s, the alternative configuration's (0.8) from 5 s to 10 s, the own again after
    ``aero_config:payload.default`` at 10 s."""
    raw = _drop()
    raw["stage"][0].pop("recovery")
    raw["stage"][0]["aero"]["cd"] = {"mach": [0.0, 5.0], "value": [0.1, 0.1]}
    raw["stage"][0]["aero_config"] = [{"name": "flaps", "cd": {"mach": [0.0, 5.0],
                                                                "value": [0.8, 0.8]}}]
    raw["event"] = [{"when": "time:5", "do": ["aero_config:payload.flaps"]},
                    {"when": "time:10", "do": ["aero_config:payload.default"]}]
    tr = _fly(raw)
    t, q, drag = tr["time_s"], tr["dynamic_pressure_Pa"], tr["drag_N"]
    for lo, hi, cd in ((0.0, 5.0, 0.1), (5.0, 10.0, 0.8), (10.0, 30.0, 0.1)):
        inside = (t > lo + 1e-9) & (t < hi - 1e-9)
        assert inside.sum() > 10
        np.testing.assert_allclose(drag[inside], q[inside] * cd * 0.01, rtol=1e-12)


def test_python_built_mission_gets_the_same_rules():
    """Oracle: docs/mission-reference.md's rules on a Mission built in Python."""
    from dataclasses import replace

    from lhvts import spec
    m = mission_from_dict(_drop())
    st = m.stages[0]
    bad = replace(st, recovery=(spec.Recovery("main", -1.0),))
    with pytest.raises(InputError, match="cds_m2"):
        resolve(replace(m, stages=(bad,)))
    reef = replace(st, recovery=(spec.Recovery("main", 5.0, 2.0, (spec.Reefing(1.0, 1.0),)),))
    with pytest.raises(InputError, match="shorter than inflation_s"):
        resolve(replace(m, stages=(reef,)))
    ev = replace(m.events[0], actions=(spec.Action("deploy", stage="payload", target="drogue"),))
    with pytest.raises(InputError, match="no recovery device 'drogue'"):
        resolve(replace(m, events=(ev,)))


def _run_file(tmp_path, raw):
    path = tmp_path / "m.toml"
    path.write_text(tomlw.dumps(raw), encoding="utf-8")
    return clirun.run([sys.executable, "-m", "lhvts", "run", str(path), "--json", "--no-plots"],
                      capture_output=True, text=True, timeout=120, cwd=tmp_path)


def _bad(edit):
    raw = copy.deepcopy(_drop(inflation_s=1.0))
    edit(raw)
    return raw


def _dev(raw):
    return raw["stage"][0]["recovery"][0]


BAD = {
    "unknown key": (lambda r: _dev(r).update(cds=2.0),
                    "stage.payload.recovery.main.cds", "did you mean 'cds_m2'"),
    "negative drag area": (lambda r: _dev(r).update(cds_m2=-3.0),
                           "stage.payload.recovery.main.cds_m2", "must be > 0"),
    "negative inflation": (lambda r: _dev(r).update(inflation_s=-1.0),
                           "stage.payload.recovery.main.inflation_s", "must be >= 0"),
    "enabled not a boolean": (lambda r: _dev(r).update(enabled="yes"),
                              "stage.payload.recovery.main.enabled", "expected true or false"),
    "duplicate name": (lambda r: r["stage"][0]["recovery"].append({"name": "main", "cds_m2": 1.0}),
                       "stage.payload.recovery[1].name", "duplicate recovery device name"),
    "missing name": (lambda r: r["stage"][0]["recovery"].append({"cds_m2": 1.0}),
                     "stage.payload.recovery[1].name", "missing required key 'name'"),
    "missing cds": (lambda r: _dev(r).pop("cds_m2"),
                    "stage.payload.recovery.main.cds_m2", "missing required key"),
    "reefing above full": (lambda r: _dev(r).update(reefing=[{"cds_m2": 30.0, "duration_s": 5.0}]),
                           "stage.payload.recovery.main.reefing[0].cds_m2", "below the device's"),
    "reefing unknown key": (lambda r: _dev(r).update(reefing=[{"cds_m2": 3.0, "time_s": 5.0}]),
                            "stage.payload.recovery.main.reefing[0].time_s", "unknown key"),
    "reefing shorter than inflation": (
        lambda r: _dev(r).update(reefing=[{"cds_m2": 3.0, "duration_s": 0.5}]),
        "stage.payload.recovery.main.reefing[0].duration_s", "shorter than inflation_s"),
    "unknown device": (lambda r: r["event"][0].update(do=["deploy:mian"]),
                       "event[0].do", "did you mean 'main'"),
    "unknown stage of a device": (lambda r: r["event"][0].update(do=["deploy:booster.main"]),
                                  "event[0].do", "unknown stage 'booster'"),
    "single table": (lambda r: r["stage"][0].update(recovery={"name": "x", "cds_m2": 1.0}),
                     "stage.payload.recovery", "array of tables"),
    "unknown configuration": (lambda r: r["event"][0].update(do=["aero_config:payload.flaps"]),
                              "event[0].do", "no aerodynamic configuration 'flaps'"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_recovery_input_is_exit_2_naming_the_key(tmp_path, case):
    """Oracle: docs/mission-reference.md: bad input is exit code 2 with one message naming the
    file, the dotted key and what is wrong, never a traceback."""
    edit, key, words = BAD[case]
    p = _run_file(tmp_path, _bad(edit))
    assert p.returncode == 2, p.stdout + p.stderr
    assert "Traceback" not in p.stderr
    lines = [ln for ln in p.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, p.stderr
    assert "m.toml" in lines[0] and key in lines[0] and words in lines[0], lines[0]


def test_ambiguous_device_name_needs_the_stage():
    """Oracle: two stages with a device 'chute': deploy:chute is ambiguous (exit 2 naming the
    qualified forms); deploy:<stage>.chute flies."""
    raw = _drop()
    lower = copy.deepcopy(raw["stage"][0])
    lower["name"] = "lower"
    lower["recovery"] = [{"name": "main", "cds_m2": 1.0}]
    raw["stage"].insert(0, lower)
    with pytest.raises(InputError, match="deploy:<stage>.main"):
        mission_from_dict(raw)
    raw["event"][0]["do"] = ["deploy:payload.main"]
    assert mission_from_dict(raw).events[0].actions[0].stage == "payload"


def test_deployment_is_marked_on_the_time_plots():
    """Oracle: the event marks of the figures (plots.event_marks) include the deployment at the
    summary's deployment time; a disabled device has no mark."""
    from lhvts.plots import event_marks
    tr = _fly(_drop())
    t_d = tr.summary()["recovery"]["deploy_time_s"]
    marks = event_marks(tr, mission_from_dict(_drop()))
    assert any(abs(t - t_d) < 1e-9 and "main deployed" in lab for t, lab in marks), marks
    off = lhvts.simulate("vsb30-v07", record=True)
    assert not any("deployed" in lab and "jettison" not in lab for _, lab in
                   event_marks(off, load_mission("vsb30-v07")))


def test_a_disabled_device_in_a_mixed_event_is_noted():
    """Oracle: docs/model.md (recovery): an event with other actions fires them; its deploy of a
    disabled device does nothing, and the event log says so."""
    raw = _drop(enabled=False)
    raw["event"][0]["do"] = ["deploy:main", "stop"]
    tr = _fly(raw)
    s = tr.summary()
    assert s["final"]["altitude_m"] == pytest.approx(2900.0, abs=1e-6)      # the stop fired
    assert s["recovery"]["devices"]["payload.main"]["deployment"] is None
    fired = [e for e in tr.events if e["event"] == "event[0]"]
    assert fired and "deploy:payload.main does nothing" in fired[0]["note"]


def test_a_device_leaves_with_its_stage():
    """Oracle: docs/model.md (recovery): a device whose stage was jettisoned does not deploy; one
    deployed before its stage is jettisoned stops dragging with it (re-derivation: drag = 0 for
    the body without drag of its own)."""
    raw = _drop()
    upper = copy.deepcopy(raw["stage"][0])
    upper["name"] = "top"
    upper.pop("recovery")
    raw["stage"].append(upper)
    raw["event"] = [{"when": "time:1", "do": ["jettison:payload"]},
                    {"when": "time:2", "do": ["deploy:main"]}]
    s = _fly(raw, record=False).summary()
    assert s["recovery"]["devices"]["payload.main"]["deployment"] is None
    assert "not deployed" in s["recovery"]["devices"]["payload.main"]["note"]
    raw["event"] = [{"when": "time:1", "do": ["deploy:main"]},
                    {"when": "time:3", "do": ["jettison:payload"]}]
    tr = _fly(raw)
    t, drag = tr["time_s"], tr["drag_N"]
    assert np.all(drag[(t > 1.0) & (t < 3.0)] > 0.0) and np.all(drag[t > 3.0] == 0.0)


def test_vsb30_page_shows_the_current_recovery_numbers():
    """Oracle: the flights themselves: the numbers docs/vsb30.md (recovery) quotes for the
    built-in parachute, at the precision it prints them."""
    text = (Path(__file__).resolve().parents[1] / "docs/vsb30.md").read_text(encoding="utf-8")
    ov = ["stage.payload.recovery.main.enabled=true"]
    v07 = lhvts.simulate("vsb30-v07", ov, record=False).summary()
    hyp = lhvts.simulate("vsb30-hypersonic", ov, record=False).summary()
    off = lhvts.simulate("vsb30-v07", record=False).summary()
    dep = v07["recovery"]["devices"]["payload.main"]["deployment"]
    quoted = [f"{v07['impact']['speed_mps']:.2f} m/s", f"{v07['recovery']['descent_time_s']:.0f} s",
              f"{v07['impact']['downrange_m'] / 1e3:.2f} km",
              f"{off['impact']['downrange_m'] / 1e3:.2f} km at {off['impact']['speed_mps']:.0f} m/s",
              f"{hyp['impact']['downrange_m'] / 1e3:.1f} km", f"{hyp['recovery']['descent_time_s']:.0f} s",
              f"{dep['speed_air_mps']:.0f} m/s, q = {dep['dynamic_pressure_Pa'] / 1e3:.0f} kPa"]
    for q in quoted:
        assert q in text, q
