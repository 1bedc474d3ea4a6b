"""Parameter paths (``launch.elevation_deg``, ``event.2.delay_s`` ...): get, set, the slots
of a mission, their rules and bounds, and ``--set PATH=VALUE`` overrides."""

from __future__ import annotations

import copy
import difflib
import math
import numbers
import numpy as np
import re
import tomllib
from dataclasses import dataclass
from typing import Any, Callable, Iterable, Iterator, Mapping

from lhvts import spec
from lhvts.errors import InputError
from lhvts.input.checks import ground_violation
from lhvts.input.context import _OPS, _applies, _fmt, _is_number, _needs_message, _spec_value, _what
from lhvts.input.grammar import _split
from lhvts.input.schema import (
    _ACTION_NUMBER, _ACTION_RANGES, _COND_NUMBER, _COND_QUANTITY, _Key, _PLAIN_SECTIONS, _REQ,
    _SCALAR, _SCHEMA, _TEXT_NUMBER)


# ---------------------------------------------------------------------------------------------
# Parameter paths and overrides

@dataclass
class _Slot:
    path: str
    key: str
    spec: _Key
    container: Callable[[bool], dict | None]   # the dict holding the key (create=True makes it)
    implicit: bool                             # the default applies when the key is absent


STAGE_SECTIONS = ("motor", "aero", "mass_properties", "airbreathing")   # a stage's keyed sections


def _sub(parent: dict, name: str, missing: str | None = None) -> Callable[[bool], dict | None]:
    """Getter of the section ``parent[name]``; with create=True it is made if absent, unless
    ``missing`` says why it cannot be (a stage's motor or aero section)."""
    def get(create: bool):
        d = parent.get(name)
        if d is None and create:
            if missing:
                raise InputError(missing, key=name)
            d = parent[name] = {}
        if not isinstance(d, dict):
            if create:
                raise InputError(f"[{name}] is not a table", key=name)
            return None
        return d
    return get


class _InText:
    """The number written inside an event string (``"time:15"``, ``"pitch_rate_dps:-0.3"``),
    seen as a one-key mapping {"value": number} so that get_path, set_path and numeric_paths
    treat it like any other key: reading parses the number after the colon, writing rewrites
    the string (``"time:15"`` with 14.5 -> ``"time:14.5"``)."""

    def __init__(self, holder, index):
        self.holder, self.index = holder, index     # holder[index] is the string

    def _parts(self) -> tuple[str, str]:
        kind, _, arg = str(self.holder[self.index]).rpartition(":")   # the number comes last
        return kind.strip(), arg.strip()

    def __contains__(self, key) -> bool:
        try:
            float(self._parts()[1])
        except ValueError:
            return False
        return key == "value"

    def __getitem__(self, key) -> float:
        return float(self._parts()[1])

    def __setitem__(self, key, value) -> None:
        if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
            raise InputError(f"expected a number, got {_what(value)}")
        text = str(int(value)) if isinstance(value, numbers.Integral) else repr(float(value))
        self.holder[self.index] = f"{self._parts()[0]}:{text}"


def _has_number(text) -> bool:
    return isinstance(text, str) and (_split(text)[0] in _COND_NUMBER
                                      or _split(text)[0] in _COND_QUANTITY)


def _event_number_slots(i: int, ev: dict) -> Iterator[_Slot]:
    """``event.<i>.value`` (the number of a time:/altitude_below:/... condition; of a list of
    conditions: ``event.<i>.when.<k>.value``), ``event.<i>.after.value`` (of the arming
    condition) and ``event.<i>.do.<j>`` (the value of a pitch_rate_dps:/elevation_deg:
    action), where the event's strings take one."""
    when = ev.get("when")
    if _has_number(when):
        c = _InText(ev, "when")
        yield _Slot(f"event.{i}.value", "value", _TEXT_NUMBER, lambda create, c=c: c, False)
    for k, part in enumerate(when if isinstance(when, list) else ()):
        if _has_number(part):
            c = _InText(when, k)
            yield _Slot(f"event.{i}.when.{k}.value", "value", _TEXT_NUMBER,
                        lambda create, c=c: c, False)
    if _has_number(ev.get("after")):
        c = _InText(ev, "after")
        yield _Slot(f"event.{i}.after.value", "value", _TEXT_NUMBER, lambda create, c=c: c, False)
    do = ev.get("do")
    if isinstance(do, str):             # a single action may be written without the list
        places = [(ev, "do")]
    else:
        places = [(do, j) for j in range(len(do))] if isinstance(do, list) else []
    for j, (holder, index) in enumerate(places):
        action = holder[index]
        if isinstance(action, str) and _split(action)[0] in _ACTION_NUMBER:
            c = _InText(holder, index)
            yield _Slot(f"event.{i}.do.{j}", "value", _TEXT_NUMBER, lambda create, c=c: c, False)


def _slots(raw: Mapping) -> Iterator[_Slot]:
    """Every addressable key of the mission (scalars and tables), in file order."""
    for sec in _PLAIN_SECTIONS:
        schema = _SCHEMA[sec]
        d = raw.get(sec)
        present = isinstance(d, dict)
        implicit = present or sec in ("environment", "integrator", "dynamics") or (
            sec == "launch" and "initial_state" not in raw)
        for key, ks in schema.items():
            if ks.kind in _SCALAR or ks.kind == "table":
                yield _Slot(f"{sec}.{key}", key, ks, _sub(raw, sec),
                            implicit and _applies(ks, d if present else {}, schema))
    stages = raw.get("stage")
    if isinstance(stages, list):
        for st in stages:
            if not isinstance(st, dict) or not isinstance(st.get("name"), str):
                continue
            name = st["name"]
            for key, ks in _SCHEMA["stage"].items():
                if ks.kind in _SCALAR and key != "name":
                    yield _Slot(f"stage.{name}.{key}", key, ks, lambda create, st=st: st, True)
            for sub in STAGE_SECTIONS:
                subd = st.get(sub)
                present = isinstance(subd, dict)
                for key, ks in _SCHEMA[sub].items():
                    yield _Slot(f"stage.{name}.{sub}.{key}", key, ks,
                                _sub(st, sub, f"stage '{name}' has no [stage.{sub}] section"),
                                present and _applies(ks, subd, _SCHEMA[sub]))
            devices = st.get("recovery")
            for dev in devices if isinstance(devices, list) else []:
                if not isinstance(dev, dict) or not isinstance(dev.get("name"), str):
                    continue
                for key, ks in _SCHEMA["recovery"].items():
                    if key != "name":               # the scalars, and reefing (for --set)
                        yield _Slot(f"stage.{name}.recovery.{dev['name']}.{key}", key, ks,
                                    lambda create, dev=dev: dev, True)
            from lhvts.input.geometry import geometry_slots # [stage.geometry]'s keys
            yield from geometry_slots(name, st)
    events = raw.get("event")
    if isinstance(events, list):
        for i, ev in enumerate(events):
            if isinstance(ev, dict):
                for key in ("when", "after", "delay_s"):
                    yield _Slot(f"event.{i}.{key}", key, _SCHEMA["event"][key],
                                lambda create, ev=ev: ev, True)
                yield from _event_number_slots(i, ev)
    routines = raw.get("routine")
    if isinstance(routines, list):      # routine.<i>.parameters.<name>
        for i, r in enumerate(routines):
            params = r.get("parameters") if isinstance(r, dict) else None
            if isinstance(params, dict):
                for name, v in params.items():
                    kind = ("boolean" if isinstance(v, bool) else "string" if isinstance(v, str)
                            else "number")
                    yield _Slot(f"routine.{i}.parameters.{name}", name, _Key(kind),
                                lambda create, p=params: p, True)
            states = r.get("states") if isinstance(r, dict) else None
            if isinstance(states, list):    # routine.<i>.initial.<state> (default 0)
                for name in states:
                    if isinstance(name, str):
                        yield _Slot(f"routine.{i}.initial.{name}", name, _Key("number", 0.0),
                                    _sub(r, "initial"), True)


def _find(raw: Mapping, path: str, file: str | None = None) -> _Slot:
    path = str(path).strip()
    slots = {}
    for s in _slots(raw):
        slots.setdefault(s.path, s)
    if path in slots:
        return slots[path]
    m = re.fullmatch(r"event\.(\d+)\.(value|do\.(\d+))", path)
    events = raw.get("event")
    if m and isinstance(events, list) and int(m.group(1)) < len(events) \
            and isinstance(events[int(m.group(1))], dict):
        ev = events[int(m.group(1))]
        if m.group(3) is None:
            raise InputError(f"event {m.group(1)}'s condition {ev.get('when')!r} has no number "
                             "(event.<i>.value is the number of a time:, altitude_below:/above:, "
                             "mach_below:/above: or dynamic_pressure_below:/above: condition)",
                             file=file, key=path)
        do = ev.get("do")
        do = [do] if isinstance(do, str) else do if isinstance(do, list) else []
        j = int(m.group(3))
        what = f"its action {do[j]!r} has no number" if j < len(do) else \
            f"it has {len(do)} action{'s' if len(do) != 1 else ''} (do.<j> counts from 0)"
        raise InputError(f"event {m.group(1)}: {what} (event.<i>.do.<j> is the value of a "
                         "pitch_rate_dps:, elevation_deg: or alpha_deg: action)", file=file,
                         key=path)
    raise InputError(f"unknown parameter path '{path}'{_path_hint(path, slots)}", file=file,
                     key=path)


def _close_path(path: str, candidates: Iterable[str]) -> str | None:
    """The candidate that ``path`` is most likely a typo of, or None. Only a path of the same
    shape counts (same section, same number of components, the same event or routine index)
    and only when the spelling is close: a suggestion that points elsewhere misleads."""
    parts = path.split(".")
    indexed = parts[0] in ("event", "routine") and len(parts) > 1

    def same_shape(c: str) -> bool:
        q = c.split(".")
        return (len(q) == len(parts) and q[0] == parts[0]
                and (not indexed or q[1] == parts[1]))

    pool = [c for c in candidates if c != path and same_shape(c)]
    s = difflib.get_close_matches(path, pool, n=1, cutoff=0.8)
    return s[0] if s else None


def _path_hint(path: str, slots: Mapping[str, _Slot]) -> str:
    """What to add to "unknown parameter path": a key below a table (``environment.wind.east_mps``)
    says the table has no paths inside; else a close path of the same shape, if any."""
    parts = path.split(".")
    for k in range(len(parts) - 1, 0, -1):
        head = ".".join(parts[:k])
        if head in slots and slots[head].spec.kind == "table":
            return (f": '{head}' is a table (given whole); the values inside a table have no "
                    "parameter path")
    s = _close_path(path, slots)
    return f"; did you mean '{s}'?" if s else ""


def get_path(raw: Mapping, path: str, *, file: str | None = None) -> Any:
    """Value at a parameter path: as written in the file, else the default where it applies."""
    slot = _find(raw, path, file)
    c = slot.container(False)
    if c is not None and slot.key in c:
        return c[slot.key]
    if slot.implicit and slot.spec.default not in (None, _REQ):
        return slot.spec.default
    raise InputError(f"parameter '{path}' is not set in this mission", file=file, key=path)


def set_path(raw: Mapping, path: str, value: Any, *, file: str | None = None) -> dict:
    """A deep copy of ``raw`` with ``value`` at the parameter path (InputError if no such path)."""
    new = copy.deepcopy(dict(raw))
    path = str(path).strip()
    head = path.split(".", 1)[0]
    if head == "launch" and "initial_state" in new:
        raise InputError(f"the mission starts from [initial_state]; it has no [launch] "
                         f"(try 'initial_state.{path.split('.', 1)[-1]}')", file=file, key=path)
    if head == "initial_state" and "initial_state" not in new and "launch" in new:
        raise InputError("the mission starts on a rail ([launch]); it has no [initial_state]",
                         file=file, key=path)
    slot = _find(new, path, file)
    try:
        slot.container(True)[slot.key] = value
    except InputError as exc:
        raise InputError(exc.reason, file=file, key=path) from None
    return new


def check_path_used(raw: Mapping | None, path: str, *, file: str | None = None) -> None:
    """InputError when the key at ``path`` is ignored by the mission as it stands (its selector,
    ``_Key.needs``, does not select it: ``environment.g0_mps2`` without gravity = "constant"):
    sweeping, dispersing or fitting it would fly identical flights."""
    if raw is None:
        return
    path = str(path).strip()
    parts = path.split(".")
    for s in _slots(raw):
        if s.path != path:
            continue
        if s.spec.needs is None:
            return
        schema = _SCHEMA[parts[0]] if parts[0] in _PLAIN_SECTIONS else _SCHEMA.get(parts[-2], {})
        if s.spec.needs[0] not in schema:
            return
        c = s.container(False) or {}
        if not _applies(s.spec, c, schema):
            raise InputError(_needs_message(s.spec, c, schema, path.rsplit(".", 1)[0]),
                             file=file, key=path)
        return


def path_rule(mission: spec.Mission, path: str) -> _Key | None:
    """The schema's rule (``_Key``: kind and ranges) of the value at a parameter path, also for
    the engine-only paths ``event.<i>.value`` (the condition's number) and ``event.<i>.do.<j>``
    (an action's number); None for a path the schema does not know."""
    parts = str(path).strip().split(".")
    head = parts[0]
    if head in _PLAIN_SECTIONS and len(parts) == 2:
        return _SCHEMA[head].get(parts[1])
    if head == "stage" and len(parts) == 3:
        return _SCHEMA["stage"].get(parts[2])
    if head == "stage" and len(parts) == 4 and parts[2] in STAGE_SECTIONS:
        return _SCHEMA[parts[2]].get(parts[3])
    if head == "stage" and len(parts) == 5 and parts[2] == "recovery":
        return _SCHEMA["recovery"].get(parts[4])
    if head == "stage" and len(parts) >= 5 and parts[2] == "geometry":
        from lhvts.input.geometry import geometry_rule
        return geometry_rule(parts)
    if head == "event" and len(parts) >= 3 and parts[1].isdigit():
        i = int(parts[1])
        if parts[2] == "delay_s" and len(parts) == 3:
            return _SCHEMA["event"]["delay_s"]
        if i >= len(mission.events):
            return None
        ev = mission.events[i]
        c = _path_condition(ev, parts[2:])
        if c is not None:
            return _Key("number", ranges=_COND_NUMBER.get(c.kind, ()))
        if parts[2] == "do" and len(parts) == 4 and parts[3].isdigit() and int(parts[3]) < len(ev.actions):
            a = ev.actions[int(parts[3])]
            return _Key("number", ranges=_ACTION_RANGES.get(a.kind, ()))
    return None


def _path_condition(ev: spec.Event, rest: list[str]) -> spec.Condition | None:
    """The condition whose number the path's tail names: ``value`` (a single ``when``),
    ``when.<k>.value`` (an element of a compound one), ``after.value``."""
    if rest == ["value"] and not ev.compound:
        return ev.when
    if len(rest) == 3 and rest[0] == "when" and rest[1].isdigit() and rest[2] == "value" \
            and ev.compound and int(rest[1]) < len(ev.when):
        return ev.when[int(rest[1])]
    if rest == ["after", "value"]:
        return ev.after
    return None


def path_bounds(mission: spec.Mission, path: str) -> tuple[float, float, bool, bool]:
    """(low, high, low excluded, high excluded) of a parameter path from the schema's ranges."""
    lo, hi, lo_open, hi_open = -math.inf, math.inf, False, False
    ks = path_rule(mission, path)
    for r in (ks.ranges if ks is not None else ()):
        op, bound = re.fullmatch(r"(>=|<=|>|<)(.+)", r).groups()
        bound = float(bound)
        if op in (">", ">=") and bound >= lo:
            lo, lo_open = bound, op == ">"
        elif op in ("<", "<=") and bound <= hi:
            hi, hi_open = bound, op == "<"
    return lo, hi, lo_open, hi_open


def sample_violations(mission: spec.Mission, values: Mapping[str, Any]) -> np.ndarray:
    """The mission file's rules on study samples, vectorised: ``values`` maps parameter paths to
    arrays (one value per flight); returns an object array with, per flight, None (every value
    is valid) or the message of its first invalid value
    (``"stage.S31.motor.thrust_scale: must be > 0 (got -0.31)"``)."""
    arrays = {p: np.atleast_1d(np.asarray(v, dtype=float)) for p, v in values.items()}
    n = max((a.size for a in arrays.values()), default=0)
    reasons = np.full(n, None, dtype=object)

    def mark(bad, text):
        for i in np.nonzero(bad & np.equal(reasons, None))[0]:
            reasons[i] = text(i)

    for path, x in arrays.items():
        x = np.broadcast_to(x, (n,))
        mark(~np.isfinite(x), lambda i: f"{path}: must be a finite number (got {x[i]})")
        ks = path_rule(mission, path)
        if ks is None:
            continue
        with np.errstate(invalid="ignore"):
            for r in ks.ranges:
                op, bound = re.fullmatch(r"(>=|<=|>|<)(.+)", r).groups()
                bad = np.isfinite(x) & ~_OPS[op](x, float(bound))
                mark(bad, lambda i: f"{path}: must be {op} {_fmt(float(bound))} (got {x[i]:.6g})")
            if ks.kind == "integer":
                mark(np.isfinite(x) & (x != np.floor(x)),
                     lambda i: f"{path}: expected a whole number, got {x[i]:.6g}")
    _ground_samples(mission, arrays, n, mark)
    return reasons


def _ground_samples(mission: spec.Mission, arrays, n: int, mark) -> None:
    """Study samples whose start altitude lies below the ground (``_check_ground``)."""
    g_key = "environment.ground_altitude_m"
    s_key = "launch.altitude_m" if mission.initial_state is None else "initial_state.altitude_m"
    if g_key not in arrays and s_key not in arrays:
        return
    ground = mission.environment.ground_altitude_m
    if g_key not in arrays and ground is None:
        return
    start = (mission.launch.altitude_m if mission.initial_state is None
             else mission.initial_state.altitude_m)
    g = np.broadcast_to(arrays.get(g_key, np.asarray([ground], float)), (n,))
    h = np.broadcast_to(arrays.get(s_key, np.asarray([start], float)), (n,))
    mark(h < g, lambda i: f"{g_key}: {ground_violation(h[i], g[i], s_key)}")


def numeric_paths(raw: Mapping) -> dict[str, float]:
    """Every numeric scalar addressable by a parameter path -> its value (written or default)."""
    out: dict[str, float] = {}
    for s in _slots(raw):
        if s.spec.kind not in ("number", "integer") or s.path in out:
            continue
        c = s.container(False)
        if c is not None and s.key in c:
            v = c[s.key]
        elif s.implicit and s.spec.default not in (None, _REQ):
            v = s.spec.default
        else:
            continue
        if _is_number(v):
            try:
                out[s.path] = float(v)
            except OverflowError:
                pass
    return out


def parse_value(text: str) -> Any:
    """A ``--set`` value: a TOML value when it parses as one (numbers, true/false, quoted
    strings, arrays, inline tables), else the bare string."""
    text = text.strip()
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def parse_override(item: str) -> tuple[str, Any]:
    """``"PATH=VALUE"`` -> (path, value)."""
    if not isinstance(item, str) or "=" not in item:
        raise InputError(f"expected PATH=VALUE, got {item!r}", key="--set")
    path, _, text = item.partition("=")
    path = path.strip()
    if not path:
        raise InputError(f"expected PATH=VALUE, got {item!r} (empty path)", key="--set")
    return path, parse_value(text)


def apply_overrides(raw: Mapping, overrides: Iterable[str] | Mapping[str, Any] = (), *,
                    file: str | None = None) -> dict:
    """``raw`` with overrides applied (a new dict; ``raw`` is left alone). ``overrides``:
    ``"PATH=VALUE"`` strings, a single such string (one override, not its characters), or a
    mapping path -> value (numpy scalars are taken as Python numbers)."""
    if isinstance(overrides, str):
        overrides = [overrides]
    items = (list(overrides.items()) if isinstance(overrides, Mapping)
             else [parse_override(o) for o in (overrides or ())])
    items = [(p, _spec_value(v)) for p, v in items]
    out = copy.deepcopy(dict(raw))
    for path, value in items:
        out = set_path(out, path, value, file=file)
    return out
