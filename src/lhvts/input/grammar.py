"""The event grammar: condition and action strings (``time:15``, ``jettison:S31`` ...) into
:class:`lhvts.spec.Condition` and :class:`lhvts.spec.Action`, and back into words for messages.

Only the form of a string is checked here (a known word, a value where one is needed, a
number that parses); what the words refer to (a stage that exists and has a motor, a value in
range, a table the action needs ...) is checked once on the Mission by ``input.events``, for
a file and for a Mission built in Python alike."""

from __future__ import annotations

import math

from lhvts import spec
from lhvts.input.context import _fmt, _section, _suggest, _what
from lhvts.input.schema import (
    _ACTION_FORMS, _ACTION_NAMES, _ACTION_NUMBER, _COND_FORMS, _COND_NUMBER, _COND_PLAIN,
    _COND_QUANTITY, _COND_STAGE, _SCHEMA)


def quantity_names() -> list[str]:
    """The quantities an above:/below: condition can name: the registry's aux values without
    ``X_``, lower case (``alt_m``, ``mach``, ``q_pa``, ``mass_kg`` ...), the names
    ``core.compile.condition_code`` maps to aux slots."""
    from lhvts.core.registry import AUX          # the registry is plain Python (no numba)
    return [slot.name[2:].lower() for slot in AUX.slots]


def _arg_number(text: str, what: str, key, ctx) -> float:
    try:
        x = float(text)
    except ValueError:
        raise ctx.err(f"{what}: '{text}' is not a number", key) from None
    if not math.isfinite(x):
        raise ctx.err(f"{what}: the number must be finite (got '{text}')", key)
    return x


def _split(text: str) -> tuple[str, str | None]:
    kind, sep, arg = text.strip().partition(":")
    return kind.strip(), (arg.strip() if sep else None)


def _unknown_word(kind: str, text: str, names, forms, noun: str, key, ctx):
    s, _ = _suggest(kind, names)
    hint = f"; did you mean '{next(f for f in forms if f.split(':')[0] == s)}'?" if s else ""
    return ctx.err(f"unknown {noun} '{text}'{hint} ({noun}s: {', '.join(forms)})", key)


def _condition(text, key, ctx) -> spec.Condition:
    if not isinstance(text, str):
        raise ctx.err(f"expected a string such as \"time:15.0\" or \"burnout:S31\", got {_what(text)}", key)
    kind, arg = _split(text)
    if kind in _COND_PLAIN:
        if arg is not None:
            raise ctx.err(f"'{kind}' takes no value (got '{text}')", key)
        return spec.Condition(kind)
    if kind in _COND_STAGE:
        return spec.Condition(kind, stage=arg or "")
    if kind in _COND_NUMBER:
        if arg is None or arg == "":
            raise ctx.err(f"'{kind}' needs a value: '{kind}:<value>'", key)
        return spec.Condition(kind, value=_arg_number(arg, f"'{text}'", key, ctx))
    if kind in _COND_QUANTITY:
        quantity, _, number = (arg or "").rpartition(":")
        if not quantity.strip() or not number.strip():
            raise ctx.err(f"'{kind}' needs a quantity and a value: '{kind}:<quantity>:<value>' "
                          f"(got '{text}')", key)
        quantity = quantity.strip()
        if quantity not in ctx.state_names:   # an extra state keeps its case (docs/routines.md)
            quantity = quantity.lower()
        return spec.Condition(kind, value=_arg_number(number, f"'{text}'", key, ctx),
                              quantity=quantity)
    names = list(_COND_PLAIN) + list(_COND_STAGE) + list(_COND_NUMBER) + list(_COND_QUANTITY)
    raise _unknown_word(kind, text, names, _COND_FORMS, "condition", key, ctx)


_NO_VALUE = {   # actions that take no value, and where their data comes from (messages)
    "stop": "",
    "alpha_schedule": "; the schedule is the [guidance.alpha_schedule] table",
    "bank_schedule": "; the schedule is the [guidance.bank_schedule] table",
    "alpha_routine": "; the command is the during-routine with hook = \"alpha\"",
}


def _action(text, key, ctx) -> spec.Action:
    if not isinstance(text, str):
        raise ctx.err(f"each action must be a string such as \"jettison:S31\", got {_what(text)}", key)
    kind, arg = _split(text)
    if kind in _NO_VALUE:
        if arg is not None:
            raise ctx.err(f"'{kind}' takes no value (got '{text}'){_NO_VALUE[kind]}", key)
        return spec.Action(kind)
    if kind in ("ignite", "jettison", "shutdown"):
        return spec.Action(kind, stage=arg or "")
    if kind in ("dynamics", "turning_frame"):     # the model or frame: checked on the Mission
        return spec.Action(kind, dynamics=arg)
    if kind in _ACTION_NUMBER:
        if arg is None or arg == "":
            raise ctx.err(f"'{kind}' needs a value: '{kind}:<value>'", key)
        return spec.Action(kind, value=_arg_number(arg, f"'{text}'", key, ctx))
    if kind in ("deploy", "release"):        # a recovery device opens / is cut away
        st, sep, dev = (arg or "").partition(".")
        # deploy:<device> names a device of one stage: build.py finds the stage
        return spec.Action(kind, stage=st if sep else None, target=dev if sep else (arg or ""))
    if kind == "aero_config":
        st, sep, cfg = (arg or "").partition(".")
        if not sep or not st or not cfg:
            raise ctx.err(f"'{text}' needs a stage and a configuration: "
                          "'aero_config:<stage>.<config>'", key)
        return spec.Action("aero_config", stage=st, target=cfg)
    raise _unknown_word(kind, text, _ACTION_NAMES, _ACTION_FORMS, "action", key, ctx)


def _events(raw_events, ctx) -> tuple[spec.Event, ...]:
    """[[event]] tables -> spec.Event (the form only; ``input.events`` checks the rest)."""
    if raw_events is None:
        return ()
    if isinstance(raw_events, dict):
        raise ctx.err("write [[event]] (an array of tables, one per event), not [event]", "event")
    if not isinstance(raw_events, list):
        raise ctx.err(f"expected [[event]] tables, got {_what(raw_events)}", "event")
    out = []
    for i, d in enumerate(raw_events):
        prefix = f"event[{i}]"
        if not isinstance(d, dict):
            raise ctx.err(f"expected a table, got {_what(d)}; write [[event]] sections", prefix)
        v = _section(d, _SCHEMA["event"], prefix, ctx)
        when = _when(v["when"], f"{prefix}.when", ctx)
        after = None if v["after"] is None else _condition(v["after"], f"{prefix}.after", ctx)
        do = v["do"]
        if isinstance(do, str):
            do = [do]
        if not isinstance(do, list):
            raise ctx.err(f"expected a list of actions such as [\"jettison:S31\"], got {_what(do)}",
                          f"{prefix}.do")
        if not do:
            raise ctx.err("an event needs at least one action", f"{prefix}.do")
        actions = tuple(_action(a, f"{prefix}.do", ctx) for a in do)
        out.append(spec.Event(when=when, actions=actions, delay_s=v["delay_s"], after=after))
    return tuple(out)


def _when(v, key, ctx) -> spec.Condition | tuple[spec.Condition, ...]:
    """``when``: one condition string, or a list of them (a compound condition)."""
    if not isinstance(v, list):
        return _condition(v, key, ctx)
    return tuple(_condition(c, f"{key}[{k}]", ctx) for k, c in enumerate(v))


def _num_text(v) -> str:
    return _fmt(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else str(v)


def condition_text(c: spec.Condition) -> str:
    """The mission file's words for a condition (messages)."""
    if c.kind in _COND_STAGE:
        return f"{c.kind}:{c.stage}" if c.stage else c.kind
    if c.kind in _COND_NUMBER:
        return f"{c.kind}:{_num_text(c.value)}"
    if c.kind in _COND_QUANTITY:
        return f"{c.kind}:{c.quantity}:{_num_text(c.value)}"
    return str(c.kind)


def action_text(a: spec.Action) -> str:
    """The mission file's words for an action (messages)."""
    if a.kind in ("ignite", "jettison", "shutdown"):
        return f"{a.kind}:{a.stage}" if a.stage else a.kind
    if a.kind in ("dynamics", "turning_frame"):
        return f"{a.kind}:{a.dynamics}" if a.dynamics is not None else a.kind
    if a.kind in _ACTION_NUMBER:
        return f"{a.kind}:{_num_text(a.value)}"
    if a.kind in ("deploy", "release", "aero_config"):
        return f"{a.kind}:{a.stage + '.' if a.stage else ''}{a.target or ''}"
    return str(a.kind)
