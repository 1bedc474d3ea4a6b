"""The rules of events, on the Mission: each condition and action against the stages, the
tables and the routines it refers to, the form of compound and arming conditions, and the
attitude commands against [guidance]. One set of rules, whether the events were read from a
file (``input.grammar`` made them) or built in Python."""

from __future__ import annotations

import numpy as np

from lhvts import spec
from lhvts.input.context import (
    _check_range, _did_you_mean, _fmt, _number, _scalar, _spec_value, _unknown)
from lhvts.input.grammar import action_text, condition_text, quantity_names
from lhvts.input.schema import (
    BASE_AERO_CONFIG, _ACTION_NAMES, _ACTION_NUMBER, _ACTION_RANGES, _COND_LEVEL, _COND_NUMBER,
    _COND_PLAIN, _COND_QUANTITY, _COND_STAGE, _DYNAMICS_MODELS, _SCHEMA, _TURNING_FRAMES)


def _stage_ref(name, text: str, stages: dict[str, spec.Stage], key, ctx, *, motor=False) -> str:
    if not name:
        raise ctx.err(f"'{text}' needs a stage name after the colon", key)
    if name not in stages:
        raise ctx.err(f"unknown stage '{name}' in '{text}'{_did_you_mean(str(name), stages)} "
                      f"(stages: {', '.join(stages)})", key)
    if motor and stages[name].motor is None and stages[name].airbreathing is None:
        raise ctx.err(f"stage '{name}' in '{text}' has no motor", key)
    return name


def device_owners(name: str, stages) -> list[str]:
    """The stages that have a recovery device called ``name``."""
    return [s.name for s in stages if any(r.name == name for r in s.recovery)]


def _device_ref(a: spec.Action, stages: dict[str, spec.Stage], key, ctx) -> None:
    """``deploy:<device>`` (a name one stage has) or ``deploy:<stage>.<device>`` (and release)."""
    text, verb = action_text(a), a.kind
    every = [f"{s.name}.{r.name}" for s in stages.values() for r in s.recovery]
    listed = f" (devices: {', '.join(every)})" if every else " (the mission has no [[stage.recovery]])"
    if not a.target:
        raise ctx.err(f"'{text}' needs a device: '{verb}:<device>' or '{verb}:<stage>.<device>'",
                      key)
    if a.stage is not None:
        _stage_ref(a.stage, text, stages, key, ctx)
        names = [r.name for r in stages[a.stage].recovery]
        if a.target not in names:
            raise ctx.err(f"stage '{a.stage}' has no recovery device '{a.target}' in '{text}'"
                          f"{_did_you_mean(a.target, names)}{listed}", key)
        return
    owners = device_owners(a.target, stages.values())
    if not owners:
        names = [r.name for s in stages.values() for r in s.recovery]
        raise ctx.err(f"unknown recovery device '{a.target}' in '{text}'"
                      f"{_did_you_mean(a.target, names)}{listed}", key)
    if len(owners) > 1:
        raise ctx.err(f"'{text}': stages {', '.join(owners)} each have a device '{a.target}'; "
                      f"write '{verb}:<stage>.{a.target}' (e.g. '{verb}:{owners[0]}.{a.target}')",
                      key)
    raise ctx.err(f"'{text}': the action needs its stage (lhvts.spec.Action(kind='{verb}', "
                  f"stage='{owners[0]}', target='{a.target}'))", key)


def _config_ref(a: spec.Action, stages: dict[str, spec.Stage], key, ctx) -> None:
    """``aero_config:<stage>.<config>`` (``<stage>.default``: the stage's own [stage.aero])."""
    text = action_text(a)
    _stage_ref(a.stage, text, stages, key, ctx)
    names = [BASE_AERO_CONFIG] + [c.name for c in stages[a.stage].aero_configs]
    if a.target not in names:
        raise ctx.err(f"stage '{a.stage}' has no aerodynamic configuration '{a.target}' in "
                      f"'{text}'{_did_you_mean(str(a.target), names)} (configurations: "
                      f"{', '.join(names)}; write them as [[stage.aero_config]])", key)


def _check_quantity(name, key, ctx) -> None:
    names = quantity_names() + list(ctx.state_names)
    if name in ctx.state_names:        # an extra state of the states routine (docs/routines.md)
        return
    if str(name).lower() not in names:
        raise ctx.err(f"unknown quantity '{name}'{_did_you_mean(str(name).lower(), names)} "
                      f"(quantities: {', '.join(names)})", key)


def _check_condition(c, stages: dict[str, spec.Stage], has_rail: bool, key: str, ctx) -> None:
    """One condition: ``when``, an element of a compound ``when``, or ``after``."""
    if isinstance(c, list):
        raise ctx.err("a list of conditions is a tuple of lhvts.spec.Condition in Python "
                      "(Event(when=(Condition(...), Condition(...)), ...))", key)
    if not isinstance(c, spec.Condition):
        raise ctx.err(f"expected a lhvts.spec.Condition, got {type(c).__name__}", key)
    text = condition_text(c)
    if c.kind in _COND_STAGE:
        _stage_ref(c.stage, text, stages, key, ctx, motor=True)
    elif c.kind in _COND_NUMBER or c.kind in _COND_QUANTITY:
        if c.kind in _COND_QUANTITY:
            _check_quantity(c.quantity, key, ctx)
        x = _number(_spec_value(c.value), f"{key} ({c.kind})", ctx)
        _check_range(x, _COND_NUMBER.get(c.kind, ()), key, ctx, f"'{text}': ")
    elif c.kind == "rail_exit" and not has_rail:
        raise ctx.err("'rail_exit' never happens: the mission starts from [initial_state], "
                      "not on a rail", key)
    elif c.kind not in _COND_PLAIN:
        raise ctx.err(_unknown(c.kind, list(_COND_PLAIN) + list(_COND_STAGE) + list(_COND_NUMBER)
                               + list(_COND_QUANTITY), "condition"), key)


def _check_action(a, m: spec.Mission, stages: dict[str, spec.Stage], key: str, ctx) -> None:
    """One action against the stages, tables and routines it needs."""
    if not isinstance(a, spec.Action):
        raise ctx.err(f"expected a lhvts.spec.Action, got {type(a).__name__}", key)
    text, kind = action_text(a), a.kind
    if kind in ("ignite", "jettison", "shutdown"):
        _stage_ref(a.stage, text, stages, key, ctx, motor=(kind != "jettison"))
        if kind == "jettison" and a.stage == m.stages[-1].name:
            raise ctx.err(f"cannot jettison '{a.stage}': it is the last stage (the payload)", key)
    elif kind in ("dynamics", "turning_frame"):
        what, allowed = (("dynamic model", _DYNAMICS_MODELS) if kind == "dynamics"
                         else ("turning frame", _TURNING_FRAMES))
        if a.dynamics not in allowed:
            raise ctx.err(f"'{text}': the {what} must be one of {', '.join(allowed)}"
                          f"{_did_you_mean(str(a.dynamics or ''), allowed)}", key)
        if a.dynamics == "program" and m.pitch_program is None:
            raise ctx.err("'dynamics:program' needs a [pitch_program] table", key)
    elif kind in _ACTION_NUMBER:
        x = _number(_spec_value(a.value), f"{key} ({kind})", ctx)
        _check_range(x, _ACTION_RANGES.get(kind, ()), key, ctx, f"'{text}': ")
    elif kind in ("alpha_schedule", "bank_schedule"):
        if getattr(m.guidance, kind) is None:
            raise ctx.err(f"'{kind}' needs a [guidance.{kind}] table", key)
    elif kind == "alpha_routine":
        if not any(r.kind == "during" and r.hook == "alpha" for r in m.routines):
            raise ctx.err("'alpha_routine' needs a [[routine]] with kind = \"during\" "
                          "and hook = \"alpha\"", key)
    elif kind in ("deploy", "release"):
        _device_ref(a, stages, key, ctx)
    elif kind == "aero_config":
        _config_ref(a, stages, key, ctx)
    elif kind != "stop":
        raise ctx.err(_unknown(kind, _ACTION_NAMES, "action"), key)


def _check_event_form(ev: spec.Event, prefix: str, ctx) -> None:
    """A compound condition lists at least one level condition (altitude, height, Mach,
    dynamic pressure, above:/below:), each a state; an instant (time:, burnout:, apogee ...)
    cannot be a state and belongs in ``after``; ``after`` is one condition."""
    if ev.compound:
        if not ev.when:
            raise ctx.err("a list of conditions needs at least one, such as "
                          "[\"altitude_below:5000\", \"mach_below:0.9\"]", f"{prefix}.when")
        for k, c in enumerate(ev.when):
            if not isinstance(c, spec.Condition):
                raise ctx.err(f"expected a lhvts.spec.Condition, got {type(c).__name__}",
                              f"{prefix}.when[{k}]")
            if c.kind not in _COND_LEVEL:
                raise ctx.err(f"'{condition_text(c)}' is an instant, not a state: the elements "
                              f"of a list of conditions are levels ({', '.join(_COND_LEVEL)}), "
                              "all holding when the event fires; write an instant as "
                              f"after = \"{condition_text(c)}\"", f"{prefix}.when[{k}]")
    if ev.after is not None and not isinstance(ev.after, spec.Condition):
        raise ctx.err(f"expected one condition (a lhvts.spec.Condition), got "
                      f"{type(ev.after).__name__}", f"{prefix}.after")


def check_events(m: spec.Mission, stages: dict[str, spec.Stage], ctx) -> None:
    """Every event of the Mission (no actions: a marker event, logged; allowed in Python)."""
    has_rail = m.launch is not None
    for i, ev in enumerate(m.events or ()):
        prefix = f"event[{i}]"
        if not isinstance(ev, spec.Event):
            raise ctx.err(f"expected a lhvts.spec.Event, got {type(ev).__name__}", prefix)
        _scalar(_spec_value(ev.delay_s), _SCHEMA["event"]["delay_s"], f"{prefix}.delay_s", ctx)
        _check_event_form(ev, prefix, ctx)
        if ev.compound:
            for k, c in enumerate(ev.when):
                _check_condition(c, stages, has_rail, f"{prefix}.when[{k}]", ctx)
        else:
            _check_condition(ev.when, stages, has_rail, f"{prefix}.when", ctx)
        if ev.after is not None:
            _check_condition(ev.after, stages, has_rail, f"{prefix}.after", ctx)
        for a in ev.actions:
            _check_action(a, m, stages, f"{prefix}.do", ctx)
        _check_window_conditions(ev, m.window, prefix, ctx)
    _check_guidance(m.events, m.guidance, ctx)


def _check_window_conditions(ev: spec.Event, window, prefix: str, ctx) -> None:
    """window_enter / window_exit need the mission's [window] (the window they enter or
    leave)."""
    if window is not None:
        return
    given = [("when", c) for c in ev.conditions] + ([("after", ev.after)] if ev.after else [])
    for where, c in given:
        if c.kind in ("window_enter", "window_exit"):
            raise ctx.err(f"'{c.kind}' needs a [window] section (the test window it "
                          f"{'enters' if c.kind == 'window_enter' else 'leaves'}): add one "
                          "with mach_min and altitude_max_m", f"{prefix}.{where}")


def _check_guidance(events, guidance: spec.Guidance, ctx) -> None:
    """The attitude commands against [guidance]: a pitch_rate_dps: action faster than
    max_pitch_rate_dps is refused (the engine would clamp it); an attitude command followed by
    a dynamics: action in the same event would be replaced at once; the schedule's alpha is in
    (-90, 90)."""
    sched = guidance.alpha_schedule
    if sched is not None and np.any(np.abs(np.asarray(sched.values, float)) >= 90.0):
        raise ctx.err("alpha must be in (-90, 90) deg", "guidance.alpha_schedule.alpha_deg")
    lim = guidance.max_pitch_rate_dps
    for i, ev in enumerate(events):
        command = None
        for a in ev.actions:
            if a.kind == "pitch_rate_dps" and lim is not None and abs(a.value) > lim:
                raise ctx.err(f"'pitch_rate_dps:{_fmt(a.value)}' is faster than guidance."
                              f"max_pitch_rate_dps = {_fmt(lim)}", f"event[{i}].do")
            if a.kind == "flight_path_deg" and guidance.max_alpha_deg is None:
                raise ctx.err("'flight_path_deg:' needs guidance.max_alpha_deg: the hold's angle "
                              "of attack is solved within +-max_alpha_deg", f"event[{i}].do")
            if a.kind in ("alpha_deg", "alpha_schedule", "alpha_routine",
                          "flight_path_deg"):
                command = a.kind
            elif a.kind == "dynamics" and command is not None:
                raise ctx.err(f"the '{command}' command is replaced at once by the "
                              f"'dynamics:{a.dynamics}' after it (actions run in order): write "
                              "the dynamics: action first", f"event[{i}].do")
