"""The test window as a requirement: the window_enter / window_exit conditions, the windows of
the ascent and of the whole flight, the in-window extremes of q and Mach, the requirements of
[window] (met, violated or not evaluated) and the Monte Carlo's P(all met).

Oracles, per test: the summary's located window edges (the conditions' crossing is the same
zero, located independently by the event locator); a brute-force scan of the recorded history
at a fine output step (the window's definition Mach >= mach_min, altitude in the band, the
phase from the sign of the vertical speed, applied to the sampled columns; the sampled extremes
of q and Mach inside it; the thrust column for a burn inside it); the input rules as written;
the count of the per-flight verdicts (and scipy's binomial test for the interval).
"""

from __future__ import annotations

import json
import tomllib

import numpy as np
import pytest

import lhvts
from clirun import lhvts as cli
from lhvts.input import builtin_path, mission_from_dict

DT = 0.01                    # the history's output step for the brute-force scans (s)
EDGE_TOL_S = 1e-7


def _v07(window: dict | None = None, events=(), method: str | None = None, **integrator) -> dict:
    """vsb30-v07 with its [window] updated, more events and integrator settings."""
    raw = tomllib.loads(builtin_path("vsb30-v07").read_text())
    raw["window"].update(window or {})
    raw["event"] = list(raw["event"]) + list(events)
    if method is not None:
        raw["integrator"]["method"] = method
    raw["integrator"].update(integrator)
    return raw


def _fly(raw, record=False):
    return lhvts.simulate(mission_from_dict(raw), record=record)


def _times(traj, label):
    return [e["time_s"] for e in traj.events if e["event"] == label]


def _in_window(traj, w: dict, phase: str = "descent"):
    """Brute force: the window's definition on the history samples (the phase from the sign of
    the sampled vertical velocity)."""
    c = traj.columns
    alt, mach, vu = (np.asarray(c[k]) for k in ("altitude_m", "mach", "velocity_up_mps"))
    inside = ((mach >= w["mach_min"]) & (alt <= w["altitude_max_m"])
              & (alt >= w.get("altitude_min_m", 0.0)))
    if phase == "descent":
        inside &= vu < 0.0
    elif phase == "ascent":
        inside &= vu > 0.0
    return inside


def _longest_run(mask):
    """(first, last) index of the longest run of True."""
    best, start, out = -1, None, None
    for i, v in enumerate(list(mask) + [False]):
        if v and start is None:
            start = i
        elif not v and start is not None:
            if i - start > best:
                best, out = i - start, (start, i - 1)
            start = None
    return out


V07_WINDOW = {"mach_min": 6.8, "altitude_max_m": 30000.0}


@pytest.mark.parametrize("method", ["rk4", "adaptive"])
def test_window_enter_and_exit_fire_at_the_summary_window_edges(method):
    """Oracle: the summary's located window edges (the zero of the window margin found by the
    monitors' locator); the conditions' own crossing, found by the event locator, must agree
    to 1e-7 s. An `after`-armed copy fires at the same instant, a delayed one delay_s later."""
    events = [{"when": "window_enter", "do": ["pitch_rate_dps:0"]},
              {"when": "window_exit", "do": ["pitch_rate_dps:0"]},
              {"when": "window_enter", "after": "apogee", "do": ["pitch_rate_dps:0"]},
              {"when": "window_enter", "delay_s": 1.5, "do": ["pitch_rate_dps:0"]}]
    traj = _fly(_v07(events=events, method=method))
    w = traj.summary()["window"]["descent"]
    n = len(tomllib.loads(builtin_path("vsb30-v07").read_text())["event"])
    (enter,), (leave,) = _times(traj, f"event[{n}]"), _times(traj, f"event[{n + 1}]")
    (armed,), (late,) = _times(traj, f"event[{n + 2}]"), _times(traj, f"event[{n + 3}]")
    assert abs(enter - w["time_start_s"]) <= EDGE_TOL_S, (enter, w)
    assert abs(leave - w["time_end_s"]) <= EDGE_TOL_S, (leave, w)
    assert abs(armed - w["time_start_s"]) <= EDGE_TOL_S
    assert abs(late - (w["time_start_s"] + 1.5)) <= EDGE_TOL_S
    assert w["time_start_s"] > traj.summary()["apogee"]["time_s"]


def test_window_enter_at_the_apogee_when_inside_there():
    """Oracle: the summary's descent window starts at the located apogee when the vehicle is
    inside the window there (the kernel restarts the descent there); window_enter fires at that
    instant too, and an ascent window ends there with window_exit."""
    win = {"mach_min": 0.2, "altitude_max_m": 400e3, "altitude_min_m": 100e3}   # apogee: M 0.39
    events = [{"when": "window_enter", "do": ["pitch_rate_dps:0"]}]
    traj = _fly(_v07(win, events))
    s = traj.summary()
    n = len(tomllib.loads(builtin_path("vsb30-v07").read_text())["event"])
    (enter,) = _times(traj, f"event[{n}]")
    assert abs(s["window"]["descent"]["time_start_s"] - s["apogee"]["time_s"]) <= 1e-9
    assert abs(enter - s["apogee"]["time_s"]) <= EDGE_TOL_S
    up = _fly(_v07({**win, "phase": "ascent"},
                   [{"when": "window_exit", "do": ["pitch_rate_dps:0"]}]))
    (leave,) = _times(up, f"event[{n}]")
    assert abs(up.summary()["window"]["ascent"]["time_end_s"] - s["apogee"]["time_s"]) <= 1e-9
    assert abs(leave - s["apogee"]["time_s"]) <= EDGE_TOL_S


def _scan(traj, w, phase):
    """Brute force over the history: the window's sampled start, end, q range and max Mach."""
    c = traj.columns
    first, last = _longest_run(_in_window(traj, w, phase))
    sl = slice(first, last + 1)
    t = np.asarray(c["time_s"])
    q, mach = np.asarray(c["dynamic_pressure_Pa"])[sl], np.asarray(c["mach"])[sl]
    return {"t0": t[first], "t1": t[last], "q_min": q.min(), "q_max": q.max(),
            "mach_max": mach.max(), "rate_q": np.abs(np.diff(c["dynamic_pressure_Pa"])).max() / DT,
            "rate_m": np.abs(np.diff(c["mach"])).max() / DT}


def _check_against_scan(win, scan):
    """The located window edges within one output step of the sampled ones; the located
    extremes bracket the sampled ones, and exceed them by no more than one step's change."""
    assert scan["t0"] - DT <= win["time_start_s"] <= scan["t0"] + 1e-9
    assert scan["t1"] - 1e-9 <= win["time_end_s"] <= scan["t1"] + DT
    assert win["dynamic_pressure_max_Pa"] >= scan["q_max"] * (1 - 1e-9)
    assert win["dynamic_pressure_max_Pa"] <= scan["q_max"] + scan["rate_q"] * DT
    assert win["dynamic_pressure_min_Pa"] <= scan["q_min"] * (1 + 1e-9)
    assert win["dynamic_pressure_min_Pa"] >= scan["q_min"] - scan["rate_q"] * DT
    assert win["mach_max"] >= scan["mach_max"] * (1 - 1e-9)
    assert win["mach_max"] <= scan["mach_max"] + scan["rate_m"] * DT


def test_q_and_mach_requirements_against_the_sampled_history():
    """Oracle: the history sampled every 0.01 s, scanned for the window by its definition; its
    sampled q and Mach extremes inside it are bracketed by the located ones (within one step's
    change). A limit 2 % beyond the sampled extreme is met, 2 % inside it violated, with the
    margin the located value's distance to the limit."""
    scout = _fly(_v07(output_step_s=DT), record=True)
    scan = _scan(scout, V07_WINDOW, "descent")
    _check_against_scan(scout.summary()["window"]["descent"], scan)
    ok = {"q_min_Pa": 0.98 * scan["q_min"], "q_max_Pa": 1.02 * scan["q_max"],
          "mach_max": 1.02 * scan["mach_max"]}
    s = _fly(_v07(ok)).summary()["window"]
    assert s["requirements_met"] is True
    w = s["descent"]
    for key, q, sign in (("q_min_Pa", "dynamic_pressure_min_Pa", 1), ("q_max_Pa",
                         "dynamic_pressure_max_Pa", -1), ("mach_max", "mach_max", -1)):
        r = s["requirements"][key]
        assert r["status"] == "met" and r["value"] == w[q] and r["limit"] == ok[key]
        assert r["margin"] == pytest.approx(sign * (w[q] - ok[key]), rel=1e-12)
        assert r["margin"] > 0
    bad = {"q_min_Pa": 1.02 * scan["q_min"], "q_max_Pa": 0.98 * scan["q_max"],
           "mach_max": 0.5 * (V07_WINDOW["mach_min"] + scan["mach_max"])}
    s = _fly(_v07(bad)).summary()["window"]
    assert s["requirements_met"] is False
    assert all(s["requirements"][k]["status"] == "violated" and s["requirements"][k]["margin"] < 0
               for k in bad)


def test_min_duration_against_the_window_duration():
    """Oracle: the window's duration from the sampled history (within two output steps);
    min_duration_s 10 % below it is met with margin duration - limit, 10 % above violated."""
    scout = _fly(_v07(output_step_s=DT), record=True)
    scan = _scan(scout, V07_WINDOW, "descent")
    dur = scout.summary()["window"]["descent"]["duration_s"]
    assert abs(dur - (scan["t1"] - scan["t0"])) <= 2 * DT
    for f, status in ((0.9, "met"), (1.1, "violated")):
        s = _fly(_v07({"min_duration_s": f * dur})).summary()["window"]
        r = s["requirements"]["min_duration_s"]
        assert r["status"] == status and r["value"] == pytest.approx(dur, rel=1e-12)
        assert r["margin"] == pytest.approx(dur - f * dur, rel=1e-9)
        assert s["requirements_met"] is (status == "met")


def test_powered_allowed_false_with_a_window_during_a_burn():
    """Oracle: the thrust column of the sampled history: a window placed on the ascent while S30
    burns (ignited at 15 s, burnout near 44 s) has thrust > 0 at its samples, so
    powered_allowed = false is violated, by the sampled burning time inside the window (within
    two output steps), naming S30; the descent window (no motor burns there) meets it."""
    win = {"mach_min": 2.0, "altitude_max_m": 40000.0, "altitude_min_m": 10000.0,
           "phase": "ascent", "powered_allowed": False}
    traj = _fly(_v07(win, output_step_s=DT), record=True)
    s = traj.summary()["window"]
    r = s["requirements"]["powered_allowed"]
    first, last = _longest_run(_in_window(traj, win, "ascent"))
    thrust = np.asarray(traj.columns["thrust_N"])[first:last + 1]
    assert (thrust > 0).any()
    assert r["status"] == "violated" and r["motors"] == ["S30"] and s["requirements_met"] is False
    assert abs(r["value"] - DT * (thrust > 0).sum()) <= 2 * DT
    assert r["margin"] == -r["value"]
    down = _fly(_v07({"powered_allowed": False})).summary()["window"]
    assert down["requirements"]["powered_allowed"]["status"] == "met"
    assert down["requirements"]["powered_allowed"]["value"] == 0.0


@pytest.mark.parametrize("phase", ["ascent", "any"])
def test_ascent_and_any_windows_against_the_sampled_history(phase):
    """Oracle: the history scanned for the window's definition (ascent: while climbing; any:
    the whole flight, the longest contiguous part): its sampled edges and extremes against the
    located ones of window.<phase>; window.descent is the same as without the phase."""
    win = {"mach_min": 2.0, "altitude_max_m": 60000.0, "altitude_min_m": 20000.0, "phase": phase}
    traj = _fly(_v07(win, output_step_s=DT), record=True)
    s = traj.summary()["window"]
    _check_against_scan(s[phase], _scan(traj, win, phase))
    plain = _fly(_v07({k: v for k, v in win.items() if k != "phase"}, output_step_s=DT),
                 record=True).summary()["window"]
    assert s["descent"] == plain["descent"]
    assert s["phase"] == phase and "phase_window" not in s


def test_builtin_descent_window_keys_unchanged_without_new_keys():
    """Oracle: the window section as it was (the keys of window.descent before the
    requirements: start, end, duration, top and bottom altitude, heat flux, q alpha and Reynolds
    extremes) all still there; no requirement given gives a null verdict with its reason."""
    s = _fly(_v07()).summary()["window"]
    for k in ("time_start_s", "time_end_s", "duration_s", "altitude_top_m", "altitude_bottom_m",
              "heat_flux_min_Wpm2", "heat_flux_max_Wpm2", "q_alpha_min_Pa_deg",
              "q_alpha_max_Pa_deg", "unit_reynolds_min_per_m", "unit_reynolds_max_per_m"):
        assert s["descent"][k] is not None, k
    assert s["requirements"] == {} and s["requirements_met"] is None
    assert "no requirement" in s["requirements_note"]


def test_requirements_not_evaluated_when_the_window_does_not_occur():
    """Oracle: a window the flight never reaches (Mach 30): every requirement not evaluated,
    value and margin null with the reason, the verdict null."""
    s = _fly(_v07({"mach_min": 30.0, "mach_max": 31.0, "min_duration_s": 1.0})).summary()
    w = s["window"]
    assert w["descent"] is None and "does not occur" in w["descent_note"]
    for r in w["requirements"].values():
        assert r["status"] == "not_evaluated" and r["value"] is None and r["margin"] is None
        assert "does not occur" in r["reason"]
    assert w["requirements_met"] is None and "does not occur" in w["requirements_note"]


@pytest.mark.parametrize("sets, key", [
    (("window.q_min_Pa=50000", "window.q_max_Pa=10000"), "window.q_max_Pa"),
    (("window.mach_max=6.0",), "window.mach_max"),
    (("window.min_duration_s=0",), "window.min_duration_s"),
    (("window.phase=\"up\"",), "window.phase"),
    (("window.powered_allowed=3",), "window.powered_allowed"),
])
def test_bad_window_keys_exit_2_naming_the_key(sets, key):
    """Oracle: the input rules as written (q_min_Pa < q_max_Pa, mach_max > mach_min,
    min_duration_s > 0, phase one of three words, powered_allowed a boolean): exit code 2 and
    one message naming the key, no traceback."""
    args = [a for s in sets for a in ("--set", s)]
    r = cli("run", "vsb30-v07", *args, "--no-plots", "--json")
    assert r.returncode == 2, (r.stdout[-500:], r.stderr[-2000:])
    assert key in r.stderr and "Traceback" not in r.stderr


def test_window_condition_without_a_window_exits_2(tmp_path):
    """Oracle: window_enter needs a [window]: a file without one is refused with exit 2, the
    message naming the file and the event's key."""
    text = builtin_path("vsb30-v07").read_text()
    head, _, tail = text.partition("[window]")
    tail = tail.split("\n\n", 1)[1]            # the section ends at the first blank line
    path = tmp_path / "nowin.toml"
    path.write_text(head + tail + '\n[[event]]\nwhen = "window_enter"\ndo = ["pitch_rate_dps:0"]\n')
    r = cli("run", str(path), "--no-plots", "--json")
    assert r.returncode == 2, r.stderr[-2000:]
    assert "nowin.toml" in r.stderr and "event[" in r.stderr and "window_enter" in r.stderr


def test_montecarlo_probability_is_the_count_of_the_flights_verdicts():
    """Oracle: the per-flight verdicts of the flights table counted by hand, and scipy's exact
    binomial interval; the interval contains the estimate. A q_max_Pa at the nominal's located
    max q in the window makes the dispersed flights split between met and violated."""
    from scipy.stats import binomtest

    from lhvts.studies.montecarlo import run_montecarlo
    nominal = _fly(_v07()).summary()["window"]["descent"]["dynamic_pressure_max_Pa"]
    m = mission_from_dict(_v07({"q_max_Pa": nominal}))
    r = run_montecarlo(m, 40, seed=3, progress=False)
    req = r.statistics()["window"]["requirements"]
    col = r.table()["window.requirements_met"].to_numpy()
    met = int(np.nansum(col == 1.0))
    assert req["met"] == met and req["flights"] == int(r.ok.sum())
    assert req["value"] == met / req["flights"]
    assert 0 < met < req["flights"]
    lo, hi = req["interval"]
    ci = binomtest(met, req["flights"]).proportion_ci(0.95, method="exact")
    assert lo == pytest.approx(ci.low) and hi == pytest.approx(ci.high)
    assert lo <= req["value"] <= hi
    per = r.table()["window.requirements.q_max_Pa.met"].to_numpy()
    assert np.array_equal(per == 1.0, col == 1.0)
    margin = r.table()["window.requirements.q_max_Pa.margin"].to_numpy()
    assert np.array_equal(margin[r.ok] >= 0.0, per[r.ok] == 1.0)


def test_interior_q_minimum_inside_the_window_is_located():
    """Oracle: the sampled history. An ascent window from 2 to 7 km spans the coast between the
    S31 burnout (13.5 s) and the S30 ignition (15 s), where q has a local minimum well inside
    the window (30 kPa below q at either edge); the located minimum is at or below every
    sample there and above the sampled minimum minus one step's change of q."""
    win = {"mach_min": 1.0, "altitude_max_m": 7000.0, "altitude_min_m": 2000.0,
           "phase": "ascent"}
    traj = _fly(_v07(win, output_step_s=DT), record=True)
    w = traj.summary()["window"]["ascent"]
    scan = _scan(traj, win, "ascent")
    _check_against_scan(w, scan)
    t = np.asarray(traj.columns["time_s"])
    q = np.asarray(traj.columns["dynamic_pressure_Pa"])
    inside = (t >= w["time_start_s"]) & (t <= w["time_end_s"])
    assert 13.5 < t[inside][np.argmin(q[inside])] < 17.0
    assert w["dynamic_pressure_min_Pa"] < min(q[inside][0], q[inside][-1]) - 10e3
    assert w["dynamic_pressure_min_Pa"] <= q[inside].min()


def test_montecarlo_judges_each_flight_by_its_own_dispersed_limit():
    """Oracle: the definition of the requirement, applied by hand to each flight's columns: a
    dispersed window.q_max_Pa is that flight's limit, so a flight meets it exactly when its
    located max q in the window is at most its own sampled limit (and the margin is their
    difference)."""
    from lhvts.studies.montecarlo import run_montecarlo
    raw = _v07({"q_max_Pa": 302000.0})
    raw["dispersion"] = {"window.q_max_Pa": {"sigma": 20000.0},
                         "launch.elevation_deg": {"sigma": 0.3}}
    r = run_montecarlo(mission_from_dict(raw), 30, seed=5, progress=False)
    tab = r.table()
    limit = tab["window.q_max_Pa"].to_numpy()
    qmax = tab["window.descent.dynamic_pressure_max_Pa"].to_numpy()
    margin = tab["window.requirements.q_max_Pa.margin"].to_numpy()
    met = tab["window.requirements.q_max_Pa.met"].to_numpy()
    has = np.isfinite(qmax)
    assert np.ptp(limit) > 0 and has.sum() > 20
    assert np.allclose(margin[has], limit[has] - qmax[has], rtol=0, atol=1e-6)
    assert np.array_equal(met[has] == 1.0, qmax[has] <= limit[has])
    assert np.isnan(met[~has]).all()


def test_run_prints_each_requirement_with_its_status(tmp_path):
    """Oracle: the JSON summary of the same run: the printed table names each requirement with
    the status the summary gives it, and the verdict."""
    sets = ("--set", "window.q_max_Pa=3e5", "--set", "window.min_duration_s=6")
    js = cli("run", "vsb30-v07", *sets, "--json", "--no-plots", "--out", tmp_path / "a")
    req = json.loads(js.stdout)["window"]["requirements"]
    r = cli("run", "vsb30-v07", *sets, "--no-plots", "--out", tmp_path / "b")
    assert r.returncode == 0, r.stderr[-2000:]
    for key, v in req.items():
        line = next(ln for ln in r.stdout.splitlines() if f"requirement {key}" in ln)
        assert v["status"] in line
    verdict = next(ln for ln in r.stdout.splitlines() if "requirements met" in ln)
    assert verdict.split()[-1] == ("yes" if json.loads(js.stdout)["window"]["requirements_met"]
                                   else "no")


def test_sweep_of_a_limit_judges_each_row_by_its_value():
    """Oracle: the requirement's definition: sweeping window.q_max_Pa over the same flight, a
    row meets it exactly when the located max q in the window is at most the row's value, with
    margin value - max q."""
    from lhvts.studies.sweep import sweep
    m = mission_from_dict(_v07({"q_max_Pa": 3e5}))
    d = sweep(m, "window.q_max_Pa", [2.9e5, 3.0e5, 3.1e5, 3.2e5])
    for row in d["results"]:
        qmax = row["window.descent.dynamic_pressure_max_Pa"]
        assert row["window.requirements_met"] is (qmax <= row["value"])
        assert row["window.requirements.q_max_Pa.margin"] == pytest.approx(row["value"] - qmax,
                                                                          abs=1e-6)
    assert {r["window.requirements_met"] for r in d["results"]} == {True, False}
