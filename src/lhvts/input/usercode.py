"""[[routine]]: user code run by the engine (docs/routines.md): files, parameters, states."""

from __future__ import annotations

import hashlib
import math
import re
from pathlib import Path
from typing import Any

from lhvts import spec
from lhvts.errors import InputError
from lhvts.input.context import _is_number, _number, _section, _what
from lhvts.input.grammar import quantity_names
from lhvts.input.schema import _SCHEMA


# ---------------------------------------------------------------------------------------------
# Routines (user code; docs/routines.md)

ALLOW_CODE_FLAG = "--allow-code"     # the command-line flag; the API's is allow_code=True
_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_ROUTINE_KINDS = ("before", "during", "after")
_DURING_HOOKS = ("force", "pitch_rate", "elevation", "alpha", "states")   # what a during-routine computes


def routine_file(name, base_dir: Path, key: str, ctx) -> Path:
    """The routine's Python file, resolved inside the mission's own folder: a relative path
    without '..', to an existing .py file that (after symbolic links) stays in that folder."""
    if not isinstance(name, str) or not name.strip():
        raise ctx.err(f"expected the name of a Python file next to the mission, got {_what(name)}", key)
    p = Path(name)
    if p.is_absolute() or name.startswith(("/", "\\", "~")) or re.match(r"^[A-Za-z]:", name):
        raise ctx.err(f"'{name}' is an absolute path; a routine file must lie in the mission's own "
                      "folder (give its name relative to the mission file)", key)
    if ".." in re.split(r"[/\\]", name):
        raise ctx.err(f"'{name}' leaves the mission's folder ('..'); a routine file must lie in "
                      "the mission's own folder", key)
    if p.suffix != ".py":
        raise ctx.err(f"'{name}' is not a Python file (.py)", key)
    base = Path(base_dir).resolve()
    full = (base / p).resolve()
    if not full.is_relative_to(base):
        raise ctx.err(f"'{name}' resolves outside the mission's folder ({full}); a routine file "
                      "must lie in the mission's own folder", key)
    if not full.is_file():
        raise ctx.err(f"no such routine file '{name}' in {base}", key)
    return full


def _routine_parameters(d, key, ctx) -> tuple[tuple[str, Any], ...]:
    if d is None:
        return ()
    if not isinstance(d, dict):
        raise ctx.err(f"expected a table of scalars, got {_what(d)}", key)
    out = []
    for name, v in d.items():
        k = f"{key}.{name}"
        if not _IDENT.fullmatch(str(name)):
            raise ctx.err("a routine parameter's name must be a Python identifier (letters, "
                          "digits, '_')", k)
        if isinstance(v, bool) or isinstance(v, str):
            out.append((str(name), v))
        elif _is_number(v):
            out.append((str(name), _number(v, k, ctx) if isinstance(v, float) else int(v)))
        else:
            raise ctx.err(f"expected a scalar (number, string or true/false), got {_what(v)}", k)
    return tuple(out)


def _routine(d, i: int, ctx) -> spec.Routine:
    prefix = f"routine[{i}]"
    if not isinstance(d, dict):
        raise ctx.err(f"expected a table, got {_what(d)}; write [[routine]] sections", prefix)
    v = _section(d, _SCHEMA["routine"], prefix, ctx)
    if not _IDENT.fullmatch(v["function"]):
        raise ctx.err(f"expected the name of a Python function, got {v['function']!r}",
                      f"{prefix}.function")
    path = routine_file(v["file"], ctx.base_dir, f"{prefix}.file", ctx)
    data = path.read_bytes()
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        raise ctx.err(f"'{v['file']}' is not UTF-8 text", f"{prefix}.file") from None
    summary = v["summary"]
    if summary is None:
        summary = ()
    elif v["kind"] != "after":
        raise ctx.err("only after-routines return summary quantities", f"{prefix}.summary")
    elif not isinstance(summary, list) or not all(isinstance(x, str) and _IDENT.fullmatch(x)
                                                  for x in summary):
        raise ctx.err("expected a list of summary quantity names (Python identifiers), got "
                      f"{_what(summary)}", f"{prefix}.summary")
    parameters = _routine_parameters(v["parameters"], f"{prefix}.parameters", ctx)
    if v["kind"] == "during":
        bad = [n for n, x in parameters if isinstance(x, (bool, str))]
        if bad:
            raise ctx.err("a during-routine runs inside the compiled flight: its parameters must "
                          "be numbers", f"{prefix}.parameters.{bad[0]}")
    states, initial, err = _routine_states(v, prefix, ctx)
    return spec.Routine(kind=v["kind"], file=v["file"], function=v["function"],
                        parameters=parameters, summary=tuple(summary), source=text,
                        sha256=hashlib.sha256(data).hexdigest(),
                        hook=v["hook"] if v["kind"] == "during" else "",
                        frame=v["frame"] if v["kind"] == "during" else "",
                        states=states, initial=initial, error_control=err)


def _reserved_names() -> set[str]:
    """Names an extra state cannot take: the history's columns and the aux quantities."""
    from lhvts.core.registry import COLUMN_BLOCK, column_name   # as core.layout.COLUMNS, no numba
    return {column_name(s) for s in COLUMN_BLOCK.slots} | set(quantity_names())


def check_states(states, initial, prefix, ctx) -> None:
    """A states routine's names (identifiers, distinct, no built-in column
    or quantity) and initial values (finite numbers, one per state)."""
    if not isinstance(states, (list, tuple)) or not states or not all(
            isinstance(x, str) and _IDENT.fullmatch(x) for x in states):
        raise ctx.err("a during-routine with hook = \"states\" needs states = [names] (Python "
                      f"identifiers), got {_what(states)}", f"{prefix}.states")
    reserved = _reserved_names()
    for name in states:
        if name in reserved or name.lower() in reserved:
            raise ctx.err(f"extra state '{name}' clashes with a built-in history column or "
                          "quantity of that name; choose another", f"{prefix}.states")
    if len(set(states)) != len(states):
        raise ctx.err("the extra states' names must differ", f"{prefix}.states")
    if not isinstance(initial, (list, tuple)) or len(initial) != len(states) or not all(
            _is_number(x) and not isinstance(x, bool) and math.isfinite(float(x)) for x in initial):
        raise ctx.err(f"one finite initial value per state ({len(states)}), got "
                      f"{_what(initial)}", f"{prefix}.initial")


def _routine_states(v, prefix, ctx):
    if v["kind"] != "during" or v["hook"] != "states":
        return (), (), True
    states = v["states"] or []
    table = v["initial"] if v["initial"] is not None else {}
    if not isinstance(table, dict):
        raise ctx.err(f"expected a table {{state = number}}, got {_what(table)}", f"{prefix}.initial")
    if isinstance(states, list):
        for name in table:
            if name not in states:
                raise ctx.err(f"'{name}' is not one of the states ({', '.join(map(str, states))})",
                              f"{prefix}.initial.{name}")
    initial = [table.get(n, 0.0) for n in states] if isinstance(states, list) else []
    check_states(states, initial, prefix, ctx)
    return tuple(states), tuple(float(x) for x in initial), bool(v["error_control"])


def _routines(raw_routines, ctx) -> tuple[spec.Routine, ...]:
    if raw_routines is None:
        return ()
    if isinstance(raw_routines, dict):
        raise ctx.err("write [[routine]] (an array of tables, one per routine), not [routine]",
                      "routine")
    if not isinstance(raw_routines, list):
        raise ctx.err(f"expected [[routine]] tables, got {_what(raw_routines)}", "routine")
    out = tuple(_routine(d, i, ctx) for i, d in enumerate(raw_routines))
    ctx.state_names = tuple(n for r in out for n in r.states)
    for hook in _DURING_HOOKS:
        hooks = [i for i, r in enumerate(out) if r.kind == "during" and r.hook == hook]
        if len(hooks) > 1:
            raise ctx.err(f"at most one during-routine with hook = \"{hook}\" (routine "
                          f"{hooks[0]} already is one)", f"routine[{hooks[1]}].hook")
    seen: dict[str, int] = {n: i for i, r in enumerate(out) for n in r.states}   # user.<name>
    for i, r in enumerate(out):
        for name in r.summary:
            if name in seen:
                raise ctx.err(f"summary quantity '{name}' is also returned by routine {seen[name]}",
                              f"routine[{i}].summary")
            seen[name] = i
    return out


def code_refusal(m_or_routines, label: str | None) -> InputError:
    """The error of a mission that names routine files when code is not allowed."""
    routines = getattr(m_or_routines, "routines", m_or_routines)
    files = ", ".join(dict.fromkeys(f"'{r.file}'" for r in routines))
    return InputError(f"this mission runs Python code from routine file {files}; a mission file is "
                      f"data, so its code runs only when you allow it: pass {ALLOW_CODE_FLAG} "
                      "(Python API: allow_code=True) if you trust that file", file=label,
                      key="routine[0].file")


def check_code_allowed(m: spec.Mission) -> None:
    """InputError (exit 2) naming the routine files and the flag unless the mission's routines
    may run."""
    if m.routines and not m.allow_code:
        raise code_refusal(m, m.source)
