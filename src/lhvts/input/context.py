"""Messages (did-you-mean, unit hints), the context of a check (file label, table folder,
warnings) and the scalar and section rules of the schema."""

from __future__ import annotations

import difflib
import json
import math
import numpy as np
import operator
import re
from pathlib import Path
from typing import Any, Iterable, Mapping

from lhvts.errors import InputError
from lhvts.input.schema import _Key, _PRESENT, _REQ


# ---------------------------------------------------------------------------------------------
# Messages

_UNIT_SUFFIXES = sorted(["_m", "_s", "_kg", "_deg", "_rad", "_dps", "_mps", "_mps2", "_m2", "_N",
                         "_kN", "_Pa", "_kPa", "_kgpm3", "_per_rad", "_per_deg", "_km", "_ft",
                         "_lb", "_lbf", "_g"], key=len, reverse=True)


def _stem(name: str) -> str:
    for suf in _UNIT_SUFFIXES:
        if name.endswith(suf) and len(name) > len(suf):
            return name[: -len(suf)]
    return name


def _suggest(word: str, candidates: Iterable[str]) -> tuple[str | None, bool]:
    """Closest candidate and whether the difference is only the unit suffix."""
    cands = [c for c in candidates if c != word]
    unit = sorted((c for c in cands if c.startswith(word + "_")), key=len)
    if not unit:
        unit = [c for c in cands if _stem(c) == _stem(word) and _stem(c) != c]
    if unit:
        return unit[0], True
    close = difflib.get_close_matches(word, cands, n=1, cutoff=0.6)
    return (close[0], False) if close else (None, False)


def _did_you_mean(word: str, candidates: Iterable[str]) -> str:
    s, _ = _suggest(word, candidates)
    return f"; did you mean '{s}'?" if s else ""


def _unknown(word, candidates, noun="key") -> str:
    candidates = list(candidates)
    s, unit = _suggest(str(word), candidates)
    if s:
        return f"unknown {noun} '{word}'; did you mean '{s}'?" + (" (keys carry their unit)" if unit else "")
    return f"unknown {noun} '{word}' (expected one of: {', '.join(candidates)})"


def _what(v) -> str:
    if isinstance(v, bool):
        return f"a boolean ({'true' if v else 'false'})"
    if isinstance(v, (int, float)):
        return f"a number ({v!r})"
    if isinstance(v, str):
        return f"a string ({v!r})"
    if isinstance(v, dict):
        return "a table"
    if isinstance(v, list):
        return "a list"
    return f"a {type(v).__name__} ({v!s})"


def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _fmt(x: float) -> str:
    return f"{x:g}"


class _Ctx:
    """Where we are: the file label for messages and the folder table files are relative to."""

    def __init__(self, label: str | None, base_dir: Path):
        self.label = label
        self.base_dir = base_dir
        self.warnings: list[str] = []      # the mission's warnings (Mission.warnings)
        self.state_names: tuple[str, ...] = ()   # a states routine's extra states (above:/below:)

    def warn(self, message: str, key: str | None = None) -> None:
        where = f"{self.label}: " if self.label else ""
        self.warnings.append(f"{where}{key + ': ' if key else ''}{message}")

    def err(self, message: str, key: str | None = None) -> InputError:
        return InputError(message, file=self.label, key=key)


# ---------------------------------------------------------------------------------------------
# Scalars and sections

_OPS = {">": operator.gt, ">=": operator.ge, "<": operator.lt, "<=": operator.le}


def _check_range(x: float, ranges, key, ctx, what: str = ""):
    """x against range rules such as ">0", "<=90"; the message is prefixed by ``what``."""
    for r in ranges:
        m = re.fullmatch(r"(>=|<=|>|<)(.+)", r)
        op, bound = m.group(1), float(m.group(2))
        if not _OPS[op](x, bound):
            raise ctx.err(f"{what}must be {op} {_fmt(bound)} (got {_fmt(x)})", key)


def _number(v, key, ctx, ranges=()) -> float:
    if not _is_number(v):
        hint = "; write numbers without quotes" if isinstance(v, str) else ""
        raise ctx.err(f"expected a number, got {_what(v)}{hint}", key)
    try:
        x = float(v)
    except OverflowError:
        raise ctx.err(f"number too large ({v})", key) from None
    if not math.isfinite(x):
        raise ctx.err(f"must be a finite number (got {x})", key)
    _check_range(x, ranges, key, ctx)
    return x


def _scalar(v, ks: _Key, key, ctx):
    if ks.kind == "number":
        return _number(v, key, ctx, ks.ranges)
    if ks.kind == "integer":
        x = _number(v, key, ctx, ks.ranges)
        if not float(x).is_integer():
            raise ctx.err(f"expected a whole number, got {_fmt(x)}", key)
        return int(x)
    if ks.kind == "boolean":
        if not isinstance(v, bool):
            raise ctx.err(f"expected true or false, got {_what(v)}", key)
        return v
    if ks.kind == "string":
        if not isinstance(v, str):
            hint = " (write it in quotes)" if _is_number(v) or isinstance(v, bool) else ""
            raise ctx.err(f"expected a string, got {_what(v)}{hint}", key)
        if ks.choices and v not in ks.choices:
            opts = ", ".join(f"'{c}'" for c in ks.choices)
            raise ctx.err(f"must be one of {opts} (got '{v}'){_did_you_mean(v, ks.choices)}", key)
        return v
    if ks.kind == "section":
        if not isinstance(v, dict):
            raise ctx.err(f"expected a table (section), got {_what(v)}", key)
        return v
    return v  # table / list: parsed by the caller


def _join(prefix: str, key: str) -> str:
    return f"{prefix}.{key}" if prefix else key


def _check_unknown(d: Mapping, allowed: Iterable[str], prefix: str, ctx, noun="key"):
    allowed = list(allowed)
    for k in d:
        if k not in allowed:
            raise ctx.err(_unknown(k, allowed, noun), _join(prefix, str(k)))


def _section(d, schema: dict[str, _Key], prefix: str, ctx) -> dict[str, Any]:
    """Check a section's keys and scalar values; fill defaults. Tables and subsections are
    returned as written (None when absent)."""
    if not isinstance(d, dict):
        raise ctx.err(f"expected a table (section), got {_what(d)}", prefix)
    _check_unknown(d, schema, prefix, ctx)
    out: dict[str, Any] = {}
    for key, ks in schema.items():
        full = _join(prefix, key)
        if key not in d:
            if ks.default is _REQ:
                raise ctx.err(f"missing required key '{key}'", full)
            out[key] = ks.default
            continue
        out[key] = _scalar(d[key], ks, full, ctx)
        if ks.needs is not None and not _applies(ks, d, schema):
            raise ctx.err(_needs_message(ks, d, schema, prefix), full)
    return out


def _needs_message(ks: _Key, d: Mapping, schema: dict[str, _Key], prefix: str) -> str:
    """Why a key is not used: its selector (``ks.needs``) does not select it."""
    sel, want = ks.needs
    full_sel = _join(prefix, sel)
    if want is _PRESENT:
        return f"is used only together with '{full_sel}'; give '{sel}' or remove this key"
    w = json.dumps(want)
    got = d.get(sel) if sel in d else schema[sel].default
    how = "" if sel in d else " (the default)"
    return (f"is used only with {full_sel} = {w}, but {full_sel} is {json.dumps(got)}{how}, "
            f"which ignores this key; set {sel} = {w} or remove this key")


def _applies(ks: _Key, d: Mapping, schema: dict[str, _Key]) -> bool:
    """Whether a defaulted key is in use given its section (for parameter paths)."""
    if ks.needs is None:
        return True
    sel, want = ks.needs
    if want is _PRESENT:
        return d.get(sel) is not None
    return d.get(sel, schema[sel].default) == want

def _spec_value(v):
    """numpy scalars as Python numbers, so that the file's rules apply to them unchanged."""
    if isinstance(v, np.generic) and not isinstance(v, np.bool_):
        return v.item()
    return v

