"""Arming conditions (``after``), compound conditions (a list of levels), above-ground height
conditions, the drogue cut-away (``release:``) and the notes of the event log.

Oracles, per test: the condition's own definition at the logged instant (Mach 0.8 reached
from above after the apogee, which the flight locates independently; every level of a list
holding there and the last one exactly at its value); the ground altitude subtracted by hand
(height_below:800 over a 1400 m ground is altitude 2200 m); the terminal speed of a drag-only
descent sqrt(2 m g / (rho CdS)) with the device that is still attached; the same flight
written in the other form (a TOML file and a Mission built in Python give the same InputError;
an alpha_deg: at rail exit flies as the explicit `dynamics:turning, alpha_deg:` it replaces).
"""

from __future__ import annotations

import copy
import dataclasses
import math
import tomllib

import numpy as np
import pytest

import lhvts
from lhvts.errors import InputError
from lhvts.input import builtin_path, check_mission, mission_from_dict
from lhvts.spec import Condition, Event

G0 = 9.80665


def _v07_with_drogue(event: dict, main: bool = False) -> dict:
    """vsb30-v07 with a drogue on the payload and one more event (event[4]); ``main``: its main
    parachute enabled (deployed at 5 km on the way down: the payload, still at Mach 3 there,
    only then becomes subsonic)."""
    raw = tomllib.loads(builtin_path("vsb30-v07").read_text())
    raw["stage"][-1]["recovery"][0]["enabled"] = main
    raw["stage"][-1]["recovery"].append({"name": "drogue", "cds_m2": 1.5, "inflation_s": 1.0})
    raw["event"].append(event)
    return raw


def _fly(raw, record=True):
    return lhvts.simulate(mission_from_dict(raw), record=record)


def _entry(traj, label):
    return [e for e in traj.events if e["event"] == label]


def test_mach_below_drogue_fires_on_the_way_up_unless_armed_after_apogee():
    """Oracle: the condition's definition. Without `after`, mach_below:0.8 fires on the way up
    near the apogee (above 200 km, before the located apogee time) where q is below 10 Pa: the
    summary warns. With after = "apogee" it fires after the apogee, on the way down, where the
    Mach number falls through 0.8 (from above: Mach 0.8 in the history there, and higher just
    before; below the main's 5 km), and the warning is gone."""
    up = _fly(_v07_with_drogue({"when": "mach_below:0.8", "do": ["deploy:drogue"]}, True))
    s = up.summary()
    (e,) = _entry(up, "event[4]")
    assert e["altitude_m"] > 200e3 and e["time_s"] < s["apogee"]["time_s"]
    assert any("drogue" in w and "10 Pa" in w for w in s["warnings"]), s["warnings"]
    down = _fly(_v07_with_drogue({"when": "mach_below:0.8", "after": "apogee",
                                  "do": ["deploy:drogue"]}, True))
    s = down.summary()
    (armed,) = _entry(down, "event[4] armed (after)")
    (e,) = _entry(down, "event[4]")
    assert armed["time_s"] == pytest.approx(s["apogee"]["time_s"], abs=1e-9)
    assert e["time_s"] > s["apogee"]["time_s"] and e["altitude_m"] < 5000.0
    assert e["mach"] == pytest.approx(0.8, abs=1e-6)
    t, mach = down["time_s"], down["mach"]
    before = mach[(t < e["time_s"]) & (t > e["time_s"] - 2.0)]
    assert before.size and np.all(before > 0.8)
    assert not any("10 Pa" in w for w in s["warnings"]), s["warnings"]


def test_after_crossing_condition_waits_for_its_next_crossing():
    """Oracle: altitude_below:100000 already holds on the pad; armed after the apogee it fires
    where the descent crosses 100 km (the altitude in its log entry), not at the apogee."""
    tr = _fly(_v07_with_drogue({"when": "altitude_below:100000", "after": "apogee",
                                "do": ["deploy:drogue"]}), record=False)
    (e,) = _entry(tr, "event[4]")
    s = tr.summary()
    assert e["time_s"] > s["apogee"]["time_s"] + 60.0
    assert e["altitude_m"] == pytest.approx(100e3, abs=1e-3)


def test_compound_condition_fires_where_the_last_level_becomes_true():
    """Oracle: every level holds at the logged instant and the later one is exactly at its
    value: altitude below 100 km and Mach above 6 on the descent (armed after the apogee). Each
    alone fires at its own crossing, and the compound fires at the later of the two."""
    both = _fly(_v07_with_drogue({"when": ["altitude_below:100000", "mach_above:6"],
                                  "after": "apogee", "do": ["deploy:drogue"]}), record=False)
    alt = _fly(_v07_with_drogue({"when": "altitude_below:100000", "after": "apogee",
                                 "do": ["deploy:drogue"]}), record=False)
    mach = _fly(_v07_with_drogue({"when": "mach_above:6", "after": "apogee",
                                  "do": ["deploy:drogue"]}), record=False)
    (e,) = _entry(both, "event[4]")
    (ea,) = _entry(alt, "event[4]")
    (em,) = _entry(mach, "event[4]")
    assert ea["time_s"] != pytest.approx(em["time_s"], abs=1.0)     # the levels differ
    assert e["altitude_m"] < 100000.0 + 1e-3 and e["mach"] > 6.0 - 1e-6
    last = max(ea, em, key=lambda d: d["time_s"])
    assert e["time_s"] == pytest.approx(last["time_s"], abs=1e-6)
    if last is ea:
        assert e["altitude_m"] == pytest.approx(100000.0, abs=1e-3)
    else:
        assert e["mach"] == pytest.approx(6.0, abs=1e-6)


def test_compound_parameter_paths_move_the_levels():
    """Oracle: the same flight written in the file: the parameter path event.<i>.when.<k>.value
    sets the k-th level's number; with the altitude level moved to 50 km the event fires where
    the file with 50000 written fires (later than with 100 km), both levels holding there and
    one of them at its value."""
    raw = _v07_with_drogue({"when": ["altitude_below:100000", "mach_above:6"],
                            "after": "apogee", "do": ["deploy:drogue"]})
    from lhvts.input import numeric_paths
    assert numeric_paths(raw)["event.4.when.1.value"] == 6.0
    (e0,) = _entry(_fly(raw, record=False), "event[4]")
    tr = lhvts.simulate(mission_from_dict(raw), overrides=["event.4.when.0.value=50000"],
                        record=False)
    (e,) = _entry(tr, "event[4]")
    assert e["time_s"] > e0["time_s"] + 1.0
    assert e["altitude_m"] <= 50000.0 + 1e-3 and e["mach"] >= 6.0 - 1e-6
    assert (e["altitude_m"] == pytest.approx(50000.0, abs=1e-3)
            or e["mach"] == pytest.approx(6.0, abs=1e-6))
    written = copy.deepcopy(raw)
    written["event"][4]["when"][0] = "altitude_below:50000"
    (w,) = _entry(_fly(written, record=False), "event[4]")
    assert w["time_s"] == e["time_s"]


def test_instant_in_a_compound_condition_is_the_same_error_from_toml_and_python():
    """Oracle: one rule, two inputs: "apogee" in a list of levels is refused with the same
    message for the mission file and for a Mission built in Python."""
    raw = _v07_with_drogue({"when": ["altitude_below:5000", "apogee"], "do": ["deploy:drogue"]})
    with pytest.raises(InputError) as a:
        mission_from_dict(raw)
    good = mission_from_dict(_v07_with_drogue({"when": "altitude_below:5000",
                                               "do": ["deploy:drogue"]}))
    ev = dataclasses.replace(good.events[4], when=(Condition("altitude_below", 5000.0),
                                                   Condition("apogee")))
    bad = dataclasses.replace(good, events=good.events[:4] + (ev,), raw=None)
    with pytest.raises(InputError) as b:
        check_mission(bad)
    assert a.value.args[0].split(": ", 1)[-1] == b.value.args[0].split(": ", 1)[-1]
    assert "event[4].when[1]" in str(a.value) and "instant" in str(a.value)


def _ground_mission(event):
    return {
        "mission": {"name": "site"},
        "environment": {"gravity": "constant", "rotation": False, "atmosphere": "none",
                        "ground_altitude_m": 1400.0},
        "initial_state": {"altitude_m": 3000.0, "velocity_up_mps": 0.0},
        "integrator": {"method": "rk4", "step_s": 0.01, "max_time_s": 100.0},
        "stage": [{"name": "payload", "inert_mass_kg": 10.0,
                   "recovery": [{"name": "main", "cds_m2": 1.0}]}],
        "event": [event],
    }


def test_height_below_is_above_the_ground_altitude():
    """Oracle: free fall from 3000 m (no air) over a ground at 1400 m: height_below:800 fires at
    altitude 2200 m, at t = sqrt(2 * 800 / g0) from the start; the same instant as
    altitude_below:2200."""
    tr = _fly(_ground_mission({"when": "height_below:800", "do": ["deploy:main"]}), record=False)
    (e,) = _entry(tr, "event[0]")
    assert e["altitude_m"] == pytest.approx(2200.0, abs=1e-6)
    assert e["time_s"] == pytest.approx(math.sqrt(2 * 800.0 / G0), abs=1e-6)
    same = _fly(_ground_mission({"when": "altitude_below:2200", "do": ["deploy:main"]}),
                record=False)
    assert _entry(same, "event[0]")[0]["time_s"] == pytest.approx(e["time_s"], abs=1e-9)


def _drop(events):
    """A 100 kg drag-less body falling from 4 km under a drogue (opened at 3900 m) and a main;
    constant gravity, no rotation, US 1976."""
    return {
        "mission": {"name": "drop"},
        "environment": {"gravity": "constant", "rotation": False, "atmosphere": "us1976"},
        "initial_state": {"altitude_m": 4000.0, "velocity_up_mps": -1.0},
        "integrator": {"method": "rk4", "step_s": 0.01, "max_time_s": 3000.0},
        "stage": [{"name": "payload", "inert_mass_kg": 100.0,
                   "aero": {"reference_area_m2": 0.01,
                            "cd": {"mach": [0.0, 5.0], "value": [0.0, 0.0]}},
                   "recovery": [{"name": "drogue", "cds_m2": 2.0},
                                {"name": "main", "cds_m2": 40.0}]}],
        "event": events,
    }


def test_release_cuts_the_drogue_away_when_the_main_opens():
    """Oracle: the terminal speed sqrt(2 m g / (rho CdS)) near the ground: with the drogue
    released when the main opens the impact speed is the main's alone (CdS 40 m^2), without
    the release the two add (CdS 42 m^2); rho at the impact altitude from US 1976."""
    base = [{"when": "altitude_below:3900", "do": ["deploy:drogue"]},
            {"when": "altitude_below:1500", "do": ["deploy:main"]}]
    cut = copy.deepcopy(base)
    cut[1]["do"].append("release:drogue")
    rho = 1.225                       # US 1976 sea-level density (published), kg/m^3
    for events, cds in ((cut, 40.0), (base, 42.0)):
        s = _fly(_drop(events), record=False).summary()
        v_t = math.sqrt(2 * 100.0 * G0 / (rho * cds))
        assert s["impact"]["speed_mps"] == pytest.approx(v_t, rel=2e-3), (cds, s["impact"])


def test_alpha_at_rail_exit_wins_over_the_implied_turning_switch():
    """Oracle: the same flight written explicitly: `rail_exit -> alpha_deg:2` flies exactly as
    `rail_exit -> dynamics:turning, alpha_deg:2` (the form that worked), and not as the flight
    without the action (the gravity turn, alpha near 0)."""
    raw = tomllib.loads(builtin_path("vsb30-v07").read_text())
    imp = copy.deepcopy(raw)
    imp["event"].append({"when": "rail_exit", "do": ["alpha_deg:2"]})
    exp = copy.deepcopy(raw)
    exp["event"].append({"when": "rail_exit", "do": ["dynamics:turning", "alpha_deg:2"]})
    a = _fly(imp, record=False).summary()
    b = _fly(exp, record=False).summary()
    c = _fly(raw, record=False).summary()
    assert a["apogee"]["altitude_m"] == b["apogee"]["altitude_m"]
    assert a["impact"]["downrange_m"] == b["impact"]["downrange_m"]
    assert abs(a["apogee"]["altitude_m"] - c["apogee"]["altitude_m"]) > 1.0


def test_alpha_given_on_the_rail_is_dropped_at_rail_exit_with_a_note():
    """Oracle: the rule stated by the reference: a command given on the rail (time:0.1, before
    rail exit at ~0.9 s) is replaced by the implied switch; the event log has a note entry at
    the rail exit naming the event, in events.json order after the rail exit."""
    raw = tomllib.loads(builtin_path("vsb30-v07").read_text())
    raw["event"].append({"when": "time:0.1", "do": ["alpha_deg:2"]})
    tr = _fly(raw, record=False)
    notes = [e for e in tr.events if e["event"] == "note"]
    (rail,) = _entry(tr, "default: rail exit -> turning")
    assert len(notes) == 1 and notes[0]["time_s"] == rail["time_s"]
    assert "event[4]" in notes[0]["note"] and "alpha_deg:2" in notes[0]["note"]
    labels = [e["event"] for e in tr.summary()["events"]]
    assert labels.index("note") == labels.index("default: rail exit -> turning") + 1


def test_python_built_compound_and_after_fly_as_the_mission_file():
    """Oracle: the same event written in the other form: a Mission built in Python with
    Event(when=(Condition, Condition), after=Condition) and release: fires where the mission
    file's [[event]] fires, bit for bit."""
    from lhvts.spec import Action
    raw = _v07_with_drogue({"when": ["altitude_below:100000", "mach_above:6"],
                            "after": "apogee", "do": ["deploy:drogue", "release:drogue"]})
    filed = _fly(raw, record=False)
    base = mission_from_dict(_v07_with_drogue({"when": "apogee", "do": ["deploy:drogue"]}))
    ev = Event(when=(Condition("altitude_below", 100000.0), Condition("mach_above", 6.0)),
               actions=(Action("deploy", stage="payload", target="drogue"),
                        Action("release", stage="payload", target="drogue")),
               after=Condition("apogee"))
    built = dataclasses.replace(base, events=base.events[:4] + (ev,), raw=None)
    flown = lhvts.simulate(built, record=False)
    assert _entry(flown, "event[4]")[0]["time_s"] == _entry(filed, "event[4]")[0]["time_s"]
    assert flown.summary()["impact"] == filed.summary()["impact"]
