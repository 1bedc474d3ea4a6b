"""The input layer (src/lhvts/input): one validator for missions read from TOML, changed by
``--set`` and built in Python, and a layout of short files and functions.

Oracle of the first tests: the same mistake written both ways must give the same InputError
(same key, same reason): the mission file's words through ``mission_from_dict`` (the TOML
path) and the same Event / Stage / Guidance built as lhvts.spec objects through
``check_mission`` (the Python path). A rule written once can only give one message; a test
that found two different messages would show that a rule is written twice. Oracle of the
layout test: the line numbers of the source files, read with ast."""

from __future__ import annotations

import ast
import copy
import dataclasses
from pathlib import Path

import pytest

from lhvts import spec
from lhvts.errors import InputError
from lhvts.input import apply_overrides, check_mission, load_mission, mission_from_dict

SRC = Path(__file__).resolve().parents[1] / "src" / "lhvts"
NAME = "vsb30-v07"      # stages S31, S30, payload; four events; device "main" on the payload


def _base():
    m = load_mission(NAME)
    return m, copy.deepcopy(m.raw)


def _toml_error(raw) -> InputError:
    with pytest.raises(InputError) as e:
        mission_from_dict(raw)
    return e.value


def _python_error(m) -> InputError:
    with pytest.raises(InputError) as e:
        check_mission(dataclasses.replace(m, source=None, raw=None))
    return e.value


def _event(when: str | list[str], do: list[str], after: str | None = None) -> dict:
    ev = {"when": when, "do": do}
    if after is not None:
        ev["after"] = after
    return ev


C, A = spec.Condition, spec.Action
# (the [[event]] as written in a file, the same event as lhvts.spec objects, the key named)
BAD_EVENTS = {
    "unknown stage": (_event("time:10", ["jettison:S99"]),
                      spec.Event(when=C("time", value=10.0), actions=(A("jettison", stage="S99"),)),
                      "event[4].do"),
    "jettison the payload": (_event("time:10", ["jettison:payload"]),
                             spec.Event(when=C("time", value=10.0),
                                        actions=(A("jettison", stage="payload"),)),
                             "event[4].do"),
    "ignite a stage without a motor": (_event("time:10", ["ignite:payload"]),
                                       spec.Event(when=C("time", value=10.0),
                                                  actions=(A("ignite", stage="payload"),)),
                                       "event[4].do"),
    "burnout of an unknown stage": (_event("burnout:S3", ["stop"]),
                                    spec.Event(when=C("burnout", stage="S3"), actions=(A("stop"),)),
                                    "event[4].when"),
    "negative time": (_event("time:-5", ["stop"]),
                      spec.Event(when=C("time", value=-5.0), actions=(A("stop"),)),
                      "event[4].when"),
    "elevation out of range": (_event("time:10", ["elevation_deg:200"]),
                               spec.Event(when=C("time", value=10.0),
                                          actions=(A("elevation_deg", value=200.0),)),
                               "event[4].do"),
    "unknown dynamic model": (_event("time:10", ["dynamics:frea"]),
                              spec.Event(when=C("time", value=10.0),
                                         actions=(A("dynamics", dynamics="frea"),)),
                              "event[4].do"),
    "program without a table": (_event("time:10", ["dynamics:program"]),
                                spec.Event(when=C("time", value=10.0),
                                           actions=(A("dynamics", dynamics="program"),)),
                                "event[4].do"),
    "unknown turning frame": (_event("time:10", ["turning_frame:wind"]),
                              spec.Event(when=C("time", value=10.0),
                                         actions=(A("turning_frame", dynamics="wind"),)),
                              "event[4].do"),
    "unknown recovery device": (_event("time:10", ["deploy:payload.drogue"]),
                                spec.Event(when=C("time", value=10.0),
                                           actions=(A("deploy", stage="payload", target="drogue"),)),
                                "event[4].do"),
    "unknown quantity": (_event("above:machh:2", ["stop"]),
                         spec.Event(when=C("above", value=2.0, quantity="machh"),
                                    actions=(A("stop"),)),
                         "event[4].when"),
    "an instant in a compound condition": (
        _event(["altitude_below:5000", "time:30"], ["stop"]),
        spec.Event(when=(C("altitude_below", value=5000.0), C("time", value=30.0)),
                   actions=(A("stop"),)),
        "event[4].when[1]"),
    "a schedule without its table": (_event("time:10", ["bank_schedule"]),
                                     spec.Event(when=C("time", value=10.0),
                                                actions=(A("bank_schedule"),)),
                                     "event[4].do"),
    "an attitude command replaced at once": (
        _event("time:10", ["alpha_deg:5", "dynamics:free"]),
        spec.Event(when=C("time", value=10.0),
                   actions=(A("alpha_deg", value=5.0), A("dynamics", dynamics="free"))),
        "event[4].do"),
}


@pytest.mark.parametrize("case", sorted(BAD_EVENTS))
def test_a_bad_event_gives_the_same_error_from_toml_and_from_python(case):
    """Oracle: the same event, written in the file's words and built as spec objects, must be
    refused with the same key and the same reason (one rule, one message)."""
    written, built, key = BAD_EVENTS[case]
    m, raw = _base()
    raw["event"].append(written)
    a = _toml_error(raw)
    b = _python_error(dataclasses.replace(m, events=m.events + (built,)))
    assert (a.key, a.reason) == (b.key, b.reason)
    assert a.key == key


def test_a_bad_event_gives_the_same_error_through_set():
    """Oracle: an override that breaks an event (``--set event.1.do.0=...`` is not a path, so
    the event's time is set below zero) is refused like the file that says the same."""
    m, raw = _base()
    by_set = apply_overrides(copy.deepcopy(raw), ["event.1.value=-3"])
    written = copy.deepcopy(raw)
    written["event"][1]["when"] = "time:-3"
    a, b = _toml_error(by_set), _toml_error(written)
    assert (a.key, a.reason) == (b.key, b.reason) == ("event[1].when", b.reason)
    c = _python_error(dataclasses.replace(
        m, events=(m.events[0], dataclasses.replace(m.events[1], when=C("time", value=-3.0)))
        + m.events[2:]))
    assert (c.key, c.reason) == (a.key, a.reason)


def _other_cases(m, raw):
    """(raw dict changed, Mission changed) pairs for mistakes outside the events."""
    r1 = copy.deepcopy(raw)
    r1["guidance"] = {"bank_schedule": {"time_s": [0, 10], "bank_deg": [0, 270]}}
    g = spec.Guidance(bank_schedule=spec.Table(("time_s",), ((0.0, 10.0),), (0.0, 270.0)))
    yield "bank angle", r1, dataclasses.replace(m, guidance=g)
    r2 = copy.deepcopy(raw)
    r2["integrator"] = {"method": "rk4", "step_s": 2.0}
    yield "rk4 step", r2, dataclasses.replace(
        m, integrator=dataclasses.replace(m.integrator, method="rk4", step_s=2.0))
    r3 = copy.deepcopy(raw)
    r3["environment"]["ground_altitude_m"] = 5000.0
    yield "start below the ground", r3, dataclasses.replace(
        m, environment=dataclasses.replace(m.environment, ground_altitude_m=5000.0))
    r4 = copy.deepcopy(raw)
    r4["range_safety"] = {"latitude_deg": [0, 1, 2], "longitude_deg": [0, 1]}
    yield "range-safety polygon", r4, dataclasses.replace(
        m, range_safety=spec.RangeSafety(latitude_deg=(0.0, 1.0, 2.0), longitude_deg=(0.0, 1.0)))
    r5 = copy.deepcopy(raw)
    r5["launch"]["direction"] = "west"
    r5["launch"]["azimuth_deg"] = 90.0
    yield "azimuth against direction", r5, dataclasses.replace(
        m, launch=dataclasses.replace(m.launch, direction="west", azimuth_deg=90.0))


def test_other_bad_inputs_give_the_same_error_from_toml_and_from_python():
    """Oracle: as for events, one rule gives one message: the bank schedule's range, the rk4
    step limit, the ground above the start, the polygon's columns, azimuth against direction."""
    m, raw = _base()
    seen = []
    for what, bad_raw, bad_m in _other_cases(m, raw):
        a, b = _toml_error(bad_raw), _python_error(bad_m)
        assert (a.key, a.reason) == (b.key, b.reason), what
        seen.append(a.key)
    assert len(set(seen)) == 5


def test_choice_lists_are_the_registrys_codes():
    """Oracle: core/registry.py CODES, the engine's own names: every dynamic model, turning
    frame and file action the engine has a code for is accepted, and no other."""
    from lhvts.core.registry import CODES
    from lhvts.input import schema as S
    assert set(S._DYNAMICS_MODELS) == set(CODES["DYN_"])
    assert set(S._TURNING_FRAMES) == set(CODES["FRAME_"])
    assert set(S._SCHEMA["dynamics"]["turning_frame"].choices) == set(CODES["FRAME_"])
    assert set(S._SCHEMA["integrator"]["method"].choices) == set(CODES["METHOD_"])
    assert set(S._ACTION_NAMES) | set(S._INTERNAL_ACTIONS) == set(CODES["ACT_"])
    assert [f.split(":")[0] for f in S._ACTION_FORMS] == list(S._ACTION_NAMES)


def _long_functions(path: Path, limit: int) -> list[str]:
    out = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            n = node.end_lineno - node.lineno + 1
            if n > limit:
                out.append(f"{path.relative_to(SRC)}:{node.name} ({n} lines)")
    return out


def test_input_layer_files_and_functions_are_short():
    """Oracle: line counts of every module of src/lhvts (the project's limits: files <= 800
    lines, functions <= 80), and lhvts/io/mission.py is only a re-export (no function of its
    own)."""
    files = sorted(p for p in SRC.rglob("*.py") if "__pycache__" not in p.parts)
    long_files = [f"{p.relative_to(SRC)} ({n})" for p in files
                  if (n := len(p.read_text(encoding="utf-8").splitlines())) > 800]
    assert long_files == []
    assert [f for p in files for f in _long_functions(p, 80)] == []
    shim = ast.parse((SRC / "io" / "mission.py").read_text(encoding="utf-8"))
    assert not [n for n in shim.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))]


_NO_NUMBA = """
import copy, dataclasses, json, sys
import lhvts
from lhvts.input import builtin_missions, check_mission, load_mission, mission_from_dict
lhvts.load_mission("vsb30-v07")
for name in builtin_missions():
    m = load_mission(name)
raw = copy.deepcopy(load_mission("vsb30-v07").raw)
raw["event"].append({"when": "above:mach:2", "do": ["stop"]})       # a named aux quantity
try:
    mission_from_dict({**raw, "event": raw["event"] + [{"when": "above:machh:2", "do": ["stop"]}]})
except lhvts.errors.InputError as e:
    bad = str(e)
m = mission_from_dict(raw)
check_mission(dataclasses.replace(m, raw=None))
print(json.dumps({"numba": "numba" in sys.modules, "bad": bad}))
"""


def test_loading_and_checking_missions_imports_no_numba():
    """Oracle: sys.modules of a fresh interpreter after ``import lhvts``,
    ``lhvts.load_mission("vsb30-v07")``, every built-in mission, a condition on a named
    quantity (refused and accepted) and the Python path's check: the input layer reads the
    registry's names, never the compiled engine, so numba is not imported."""
    import json
    import subprocess
    import sys
    p = subprocess.run([sys.executable, "-c", _NO_NUMBA], capture_output=True, text=True,
                       timeout=120)
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout.strip().splitlines()[-1])
    assert out["numba"] is False
    assert "unknown quantity 'machh'; did you mean 'mach'?" in out["bad"]
