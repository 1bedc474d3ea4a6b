"""The event grammar: condition and action strings (``time:15``, ``jettison:S31`` ...) into
:class:`lhvts.spec.Condition` and :class:`lhvts.spec.Action`."""

from __future__ import annotations

import math

from lhvts import spec
from lhvts.input.context import _check_range, _did_you_mean, _fmt, _section, _suggest, _what
from lhvts.input.schema import (
    BASE_AERO_CONFIG, _ACTION_FORMS, _ACTION_NAMES, _ACTION_NUMBER, _ALPHA_RANGE, _COND_FORMS, _COND_LEVEL, _COND_NUMBER, _COND_PLAIN, _COND_QUANTITY, _COND_STAGE, _DYNAMICS_MODELS, _SCHEMA, _TURNING_FRAMES)


# ---------------------------------------------------------------------------------------------
# Events

def _arg_number(text: str, what: str, ranges, key, ctx) -> float:
    try:
        x = float(text)
    except ValueError:
        raise ctx.err(f"{what}: '{text}' is not a number", key) from None
    if not math.isfinite(x):
        raise ctx.err(f"{what}: the number must be finite (got '{text}')", key)
    _check_range(x, ranges, key, ctx, f"{what}: ")
    return x


def _stage_ref(name: str, text: str, stages: dict[str, spec.Stage], key, ctx, *, motor=False) -> str:
    if not name:
        raise ctx.err(f"'{text}' needs a stage name after the colon", key)
    if name not in stages:
        raise ctx.err(f"unknown stage '{name}' in '{text}'{_did_you_mean(name, stages)} "
                      f"(stages: {', '.join(stages)})", key)
    if motor and stages[name].motor is None:
        raise ctx.err(f"stage '{name}' in '{text}' has no motor", key)
    return name


def _split(text: str) -> tuple[str, str | None]:
    kind, sep, arg = text.strip().partition(":")
    return kind.strip(), (arg.strip() if sep else None)


def _condition(text, stages, has_rail, key, ctx) -> spec.Condition:
    if not isinstance(text, str):
        raise ctx.err(f"expected a string such as \"time:15.0\" or \"burnout:S31\", got {_what(text)}", key)
    kind, arg = _split(text)
    if kind in _COND_PLAIN:
        if arg is not None:
            raise ctx.err(f"'{kind}' takes no value (got '{text}')", key)
        if kind == "rail_exit" and not has_rail:
            raise ctx.err("'rail_exit' never happens: the mission starts from [initial_state], "
                          "not on a rail", key)
        return spec.Condition(kind)
    if kind in _COND_STAGE:
        return spec.Condition(kind, stage=_stage_ref(arg or "", text, stages, key, ctx, motor=True))
    if kind in _COND_NUMBER:
        if arg is None or arg == "":
            raise ctx.err(f"'{kind}' needs a value: '{kind}:<value>'", key)
        return spec.Condition(kind, value=_arg_number(arg, f"'{text}'", _COND_NUMBER[kind], key, ctx))
    if kind in _COND_QUANTITY:
        quantity, _, number = (arg or "").rpartition(":")
        if not quantity.strip() or not number.strip():
            raise ctx.err(f"'{kind}' needs a quantity and a value: '{kind}:<quantity>:<value>' "
                          f"(got '{text}')", key)
        return spec.Condition(kind, value=_arg_number(number, f"'{text}'", (), key, ctx),
                              quantity=_quantity(quantity.strip(), key, ctx))
    names = list(_COND_PLAIN) + list(_COND_STAGE) + list(_COND_NUMBER) + list(_COND_QUANTITY)
    s, _ = _suggest(kind, names)
    hint = f"; did you mean '{next(f for f in _COND_FORMS if f.split(':')[0] == s)}'?" if s else ""
    raise ctx.err(f"unknown condition '{text}'{hint} (conditions: {', '.join(_COND_FORMS)})", key)


def quantity_names() -> list[str]:
    """The quantities an above:/below: condition can name (the engine's aux values)."""
    from lhvts.core.compile import quantity_names as names
    return list(names())


def _quantity(name: str, key, ctx) -> str:
    if name in ctx.state_names:        # an extra state of the states routine (docs/routines.md)
        return name
    names = quantity_names() + list(ctx.state_names)
    if name.lower() not in names:
        raise ctx.err(f"unknown quantity '{name}'{_did_you_mean(name.lower(), names)} (quantities: "
                      f"{', '.join(names)})", key)
    return name.lower()


def _action(text, stages, last_stage, has_program, key, ctx, has_schedule=False) -> spec.Action:
    if not isinstance(text, str):
        raise ctx.err(f"each action must be a string such as \"jettison:S31\", got {_what(text)}", key)
    kind, arg = _split(text)
    if kind == "stop":
        if arg is not None:
            raise ctx.err(f"'stop' takes no value (got '{text}')", key)
        return spec.Action("stop")
    if kind in ("ignite", "jettison"):
        name = _stage_ref(arg or "", text, stages, key, ctx, motor=(kind == "ignite"))
        if kind == "jettison" and name == last_stage:
            raise ctx.err(f"cannot jettison '{name}': it is the last stage (the payload)", key)
        return spec.Action(kind, stage=name)
    if kind == "dynamics":
        if arg not in _DYNAMICS_MODELS:
            raise ctx.err(f"'{text}': the dynamic model must be one of {', '.join(_DYNAMICS_MODELS)}"
                          f"{_did_you_mean(arg or '', _DYNAMICS_MODELS)}", key)
        if arg == "program" and not has_program:
            raise ctx.err("'dynamics:program' needs a [pitch_program] table", key)
        return spec.Action("dynamics", dynamics=arg)
    if kind == "turning_frame":
        if arg not in _TURNING_FRAMES:
            raise ctx.err(f"'{text}': the turning frame must be one of {', '.join(_TURNING_FRAMES)}"
                          f"{_did_you_mean(arg or '', _TURNING_FRAMES)}", key)
        return spec.Action("turning_frame", dynamics=arg)
    if kind == "alpha_schedule":
        if arg is not None:
            raise ctx.err(f"'alpha_schedule' takes no value (got '{text}'); the schedule is the "
                          "[guidance.alpha_schedule] table", key)
        if not has_schedule:
            raise ctx.err("'alpha_schedule' needs a [guidance.alpha_schedule] table", key)
        return spec.Action("alpha_schedule")
    if kind == "bank_schedule":                                             # issue 13
        if arg is not None:
            raise ctx.err(f"'bank_schedule' takes no value (got '{text}'); the schedule is the "
                          "[guidance.bank_schedule] table", key)
        return spec.Action("bank_schedule")
    if kind == "alpha_routine":                                             # issue 14
        if arg is not None:
            raise ctx.err(f"'alpha_routine' takes no value (got '{text}'); the command is the "
                          "during-routine with hook = \"alpha\"", key)
        return spec.Action("alpha_routine")
    if kind in _ACTION_NUMBER:
        if arg is None or arg == "":
            raise ctx.err(f"'{kind}' needs a value: '{kind}:<value>'", key)
        ranges = _action_ranges(kind)
        return spec.Action(kind, value=_arg_number(arg, f"'{text}'", ranges, key, ctx))
    if kind in ("deploy", "release"):        # a recovery device opens / is cut away
        st, dev = _device_ref(arg or "", text, stages, key, ctx, kind)
        return spec.Action(kind, stage=st, target=dev)
    if kind == "aero_config":
        st, cfg = _config_ref(arg or "", text, stages, key, ctx)
        return spec.Action("aero_config", stage=st, target=cfg)
    names = _ACTION_NAMES
    s, _ = _suggest(kind, names)
    hint = f"; did you mean '{next(f for f in _ACTION_FORMS if f.split(':')[0] == s)}'?" if s else ""
    raise ctx.err(f"unknown action '{text}'{hint} (actions: {', '.join(_ACTION_FORMS)})", key)


def _action_ranges(kind: str) -> tuple[str, ...]:
    """The range rules of an action's number."""
    return {"elevation_deg": (">-180", "<=180"), "alpha_deg": _ALPHA_RANGE,
            "flight_path_deg": _ALPHA_RANGE, "bank_deg": (">=-180", "<=180")}.get(kind, ())


def _device_ref(arg: str, text: str, stages: dict[str, spec.Stage], key, ctx,
                verb: str = "deploy") -> tuple[str, str]:
    """(stage, device) of ``deploy:<device>`` (a name one stage has) or
    ``deploy:<stage>.<device>`` (``verb``: deploy or release)."""
    every = [f"{s.name}.{r.name}" for s in stages.values() for r in s.recovery]
    listed = f" (devices: {', '.join(every)})" if every else " (the mission has no [[stage.recovery]])"
    if not arg:
        raise ctx.err(f"'{text}' needs a device: '{verb}:<device>' or '{verb}:<stage>.<device>'",
                      key)
    if "." in arg:
        st, _, dev = arg.partition(".")
        _stage_ref(st, text, stages, key, ctx)
        names = [r.name for r in stages[st].recovery]
        if dev not in names:
            raise ctx.err(f"stage '{st}' has no recovery device '{dev}' in '{text}'"
                          f"{_did_you_mean(dev, names)}{listed}", key)
        return st, dev
    owners = [s.name for s in stages.values() if any(r.name == arg for r in s.recovery)]
    if not owners:
        names = [r.name for s in stages.values() for r in s.recovery]
        raise ctx.err(f"unknown recovery device '{arg}' in '{text}'{_did_you_mean(arg, names)}"
                      f"{listed}", key)
    if len(owners) > 1:
        raise ctx.err(f"'{text}': stages {', '.join(owners)} each have a device '{arg}'; write "
                      f"'{verb}:<stage>.{arg}' (e.g. '{verb}:{owners[0]}.{arg}')", key)
    return owners[0], arg


def _config_ref(arg: str, text: str, stages: dict[str, spec.Stage], key, ctx) -> tuple[str, str]:
    """(stage, configuration) of ``aero_config:<stage>.<config>`` (``<stage>.default``: the
    stage's own [stage.aero])."""
    st, sep, cfg = arg.partition(".")
    if not sep or not st or not cfg:
        raise ctx.err(f"'{text}' needs a stage and a configuration: "
                      "'aero_config:<stage>.<config>'", key)
    _stage_ref(st, text, stages, key, ctx)
    names = [BASE_AERO_CONFIG] + [c.name for c in stages[st].aero_configs]
    if cfg not in names:
        raise ctx.err(f"stage '{st}' has no aerodynamic configuration '{cfg}' in '{text}'"
                      f"{_did_you_mean(cfg, names)} (configurations: {', '.join(names)}; "
                      "write them as [[stage.aero_config]])", key)
    return st, cfg


def _events(raw_events, stages: tuple[spec.Stage, ...], has_rail, has_program, ctx,
            has_schedule=False):
    if raw_events is None:
        return ()
    if isinstance(raw_events, dict):
        raise ctx.err("write [[event]] (an array of tables, one per event), not [event]", "event")
    if not isinstance(raw_events, list):
        raise ctx.err(f"expected [[event]] tables, got {_what(raw_events)}", "event")
    by_name = {s.name: s for s in stages}
    out = []
    for i, d in enumerate(raw_events):
        prefix = f"event[{i}]"
        if not isinstance(d, dict):
            raise ctx.err(f"expected a table, got {_what(d)}; write [[event]] sections", prefix)
        v = _section(d, _SCHEMA["event"], prefix, ctx)
        when = _when(v["when"], by_name, has_rail, f"{prefix}.when", ctx)
        after = (None if v["after"] is None
                 else _condition(v["after"], by_name, has_rail, f"{prefix}.after", ctx))
        do = v["do"]
        if isinstance(do, str):
            do = [do]
        if not isinstance(do, list):
            raise ctx.err(f"expected a list of actions such as [\"jettison:S31\"], got {_what(do)}",
                          f"{prefix}.do")
        if not do:
            raise ctx.err("an event needs at least one action", f"{prefix}.do")
        actions = tuple(_action(a, by_name, stages[-1].name, has_program, f"{prefix}.do", ctx,
                                has_schedule) for a in do)
        ev = spec.Event(when=when, actions=actions, delay_s=v["delay_s"], after=after)
        _check_event_form(ev, prefix, ctx)
        out.append(ev)
    return tuple(out)


def _when(v, stages, has_rail, key, ctx) -> spec.Condition | tuple[spec.Condition, ...]:
    """``when``: one condition string, or a list of them (a compound condition)."""
    if not isinstance(v, list):
        return _condition(v, stages, has_rail, key, ctx)
    return tuple(_condition(c, stages, has_rail, f"{key}[{k}]", ctx) for k, c in enumerate(v))


def _check_event_form(ev: spec.Event, prefix: str, ctx) -> None:
    """The rules of a compound condition and of an arming condition, the same for a mission
    file and a Mission built in Python: a compound condition lists at least one level condition
    (altitude, height, Mach, dynamic pressure, above:/below:), each a state; an instant
    (time:, burnout:, apogee ...) cannot be a state and belongs in ``after``; ``after`` is one
    condition."""
    if ev.compound:
        if not ev.when:
            raise ctx.err("a list of conditions needs at least one, such as "
                          "[\"altitude_below:5000\", \"mach_below:0.9\"]", f"{prefix}.when")
        for k, c in enumerate(ev.when):
            if not isinstance(c, spec.Condition):
                raise ctx.err(f"expected a lhvts.spec.Condition, got {type(c).__name__}",
                              f"{prefix}.when[{k}]")
            if c.kind not in _COND_LEVEL:
                raise ctx.err(f"'{_condition_text(c)}' is an instant, not a state: the elements "
                              f"of a list of conditions are levels ({', '.join(_COND_LEVEL)}), "
                              "all holding when the event fires; write an instant as "
                              f"after = \"{_condition_text(c)}\"", f"{prefix}.when[{k}]")
    if ev.after is not None and not isinstance(ev.after, spec.Condition):
        raise ctx.err(f"expected one condition (a lhvts.spec.Condition), got "
                      f"{type(ev.after).__name__}", f"{prefix}.after")


def _condition_text(c: spec.Condition) -> str:
    """The mission file's words for a condition (messages)."""
    if c.kind in _COND_STAGE:
        return f"{c.kind}:{c.stage}"
    if c.kind in _COND_NUMBER:
        return f"{c.kind}:{_fmt(c.value)}"
    if c.kind in _COND_QUANTITY:
        return f"{c.kind}:{c.quantity}:{_fmt(c.value)}"
    return c.kind
