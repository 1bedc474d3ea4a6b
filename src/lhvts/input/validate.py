"""The rules on a :class:`lhvts.spec.Mission` (built in Python or read from a file)."""

from __future__ import annotations

import hashlib
import math
import numpy as np
from pathlib import Path

from lhvts import spec
from lhvts.core.tablepack import check_breakpoints, check_values
from lhvts.errors import InputError
from lhvts.input.checks import (
    _check_ground, _check_initial_velocity, _check_integrator, _check_range_safety, _check_window)
from lhvts.input.context import (
    _Ctx, _applies, _fmt, _is_number, _join, _needs_message, _scalar, _spec_value, _unknown, _what)
from lhvts.input.grammar import (
    _action_ranges, _check_event_form, _config_ref, _device_ref, _quantity, _stage_ref)
from lhvts.input.schema import (
    BASE_AERO_CONFIG, _ACTION_NAMES, _ACTION_NUMBER, _COND_NUMBER, _COND_PLAIN, _COND_QUANTITY, _COND_STAGE, _DYNAMICS_MODELS, _Key, _SCALAR, _SCHEMA, _TABLES, _TURNING_FRAMES, _dflt)
from lhvts.input.stages import _check_item_name, _check_nose, _check_recovery, _spec_stage_name
from lhvts.input.usercode import _DURING_HOOKS, _IDENT, _ROUTINE_KINDS, check_states


# ---------------------------------------------------------------------------------------------
# Missions built or edited in Python: the same rules (the schema above), on the dataclasses

def _spec_section(obj, cls, schema: dict[str, _Key], prefix: str, ctx, skip=()) -> None:
    """The schema's type, range, choice and selector rules on the fields of a spec dataclass
    (``None`` is allowed where the key is optional)."""
    if not isinstance(obj, cls):
        raise ctx.err(f"expected a lhvts.spec.{cls.__name__}, got {type(obj).__name__}", prefix)
    values = {}
    for key, ks in schema.items():
        if key in skip or key not in cls.__dataclass_fields__:
            continue
        full = _join(prefix, key)
        v = _spec_value(getattr(obj, key))
        values[key] = v
        if ks.kind == "table":
            if v is not None:
                _spec_table(v, key, full, ctx)
            continue
        if ks.kind not in _SCALAR:
            continue
        if v is None:
            if ks.default is not None:      # required, or a key with a default value
                raise ctx.err("must be given (got None)", full)
            continue
        _scalar(v, ks, full, ctx)
    for key, ks in schema.items():
        if ks.needs is None or key not in values or values[key] is None:
            continue
        default = _dflt(cls, key)
        if values[key] == default:       # a dataclass cannot tell "not written" from the default
            continue
        sel = ks.needs[0]
        if not _applies(ks, values, schema):
            raise ctx.err(_needs_message(ks, {sel: values.get(sel)}, schema, prefix),
                          _join(prefix, key))


def _spec_table(tab, kind: str, key: str, ctx) -> None:
    tk = _TABLES[kind]
    if not isinstance(tab, spec.Table):
        raise ctx.err(f"expected a lhvts.spec.Table, got {type(tab).__name__}", key)
    if tuple(tab.axes) not in tk.axes or len(tab.grid) != len(tab.axes):
        forms = " or ".join("(" + ", ".join(ax) + ")" for ax in tk.axes)
        raise ctx.err(f"needs axes {forms} (got {tuple(tab.axes)})", key)
    grid = [check_breakpoints(g, key=f"{key}.{a}", file=ctx.label, min_points=tk.min_points)
            for a, g in zip(tab.axes, tab.grid)]
    arr = check_values(tab.values, tuple(g.size for g in grid), key=f"{key}.{tk.value_key}",
                       file=ctx.label)
    if tk.nonneg and np.any(arr < 0):
        raise ctx.err(f"values must be >= 0 (found {_fmt(float(arr.min()))})", f"{key}.{tk.value_key}")


def _spec_stages(m: spec.Mission, ctx) -> dict[str, spec.Stage]:
    stages = m.stages
    if not isinstance(stages, (tuple, list)) or not stages:
        raise ctx.err("a mission needs at least one stage", "stage")
    by_name: dict[str, spec.Stage] = {}
    for i, st in enumerate(stages):
        if not isinstance(st, spec.Stage):
            raise ctx.err(f"expected a lhvts.spec.Stage, got {type(st).__name__}", f"stage[{i}]")
        _spec_stage_name(st.name, i, by_name, ctx)
        prefix = f"stage.{st.name}"
        _spec_section(st, spec.Stage, _SCHEMA["stage"], prefix, ctx, skip=("name",))
        if st.mass_properties is not None:               # the rigid model
            _spec_section(st.mass_properties, spec.MassProperties, _SCHEMA["mass_properties"],
                          f"{prefix}.mass_properties", ctx)
        mo = st.motor
        if mo is not None:
            mp = f"{prefix}.motor"
            _spec_section(mo, spec.Motor, _SCHEMA["motor"], mp, ctx, skip=("thrust",))
            if mo.propellant_mass_kg is None:
                raise ctx.err("missing required key 'propellant_mass_kg'", f"{mp}.propellant_mass_kg")
            if (mo.thrust is None) == (mo.constant_thrust_N is None):
                raise ctx.err("give either thrust (a table) or constant_thrust_N, and not both",
                              f"{mp}.thrust")
            if mo.thrust is not None:
                _spec_table(mo.thrust, "thrust", f"{mp}.thrust", ctx)
                if mo.thrust.grid[0][0] < 0:
                    raise ctx.err("thrust times are since ignition and must start at >= 0",
                                  f"{mp}.thrust.time_s")
                if not np.any(np.asarray(mo.thrust.values) > 0):
                    raise ctx.err("thrust is zero everywhere", f"{mp}.thrust.thrust_N")
            elif mo.isp_s is None:
                raise ctx.err("constant_thrust_N needs isp_s (the propellant burns at thrust / "
                              "(isp_s * isp_g0_mps2) until it is gone)", f"{mp}.isp_s")
            if mo.propellant_remaining is not None and mo.isp_s is not None:
                raise ctx.err("give either isp_s or a propellant_remaining table, not both",
                              f"{mp}.propellant_remaining")
            _scalar(_spec_value(mo.case_mass_kg), _Key("number", ranges=(">=0",)),
                    f"{mp}.case_mass_kg", ctx)
        ae = st.aero
        if ae is not None:
            _spec_section(ae, spec.Aero, _SCHEMA["aero"], f"{prefix}.aero", ctx)
            if ae.cd is None:
                raise ctx.err("missing required key 'cd' (a drag-coefficient table)", f"{prefix}.aero.cd")
        elif m.environment.atmosphere != "none":
            raise ctx.err("missing aero: the aerodynamics of the stack from this stage up are "
                          f"required (the atmosphere is '{m.environment.atmosphere}')", f"{prefix}.aero")
        _spec_recovery(st, prefix, ctx)                                     # issue 12 item 4
        by_name[st.name] = st
    _check_nose(list(stages), ctx)
    return by_name


def _spec_recovery(st: spec.Stage, prefix: str, ctx) -> None:
    """The schema's rules on a Python-built stage's recovery devices and aerodynamic
    configurations (issue 12 item 4)."""
    for field, cls in (("recovery", spec.Recovery), ("aero_configs", spec.AeroConfig)):
        items = getattr(st, field)
        if not isinstance(items, (tuple, list)):
            raise ctx.err(f"expected a tuple of lhvts.spec.{cls.__name__}, got "
                          f"{type(items).__name__}", f"{prefix}.{field}")
    for i, r in enumerate(st.recovery):
        _spec_section(r, spec.Recovery, _SCHEMA["recovery"], f"{prefix}.recovery[{i}]", ctx,
                      skip=("reefing",))
        if not isinstance(r.reefing, (tuple, list)):
            raise ctx.err("expected a tuple of lhvts.spec.Reefing", f"{prefix}.recovery[{i}].reefing")
        for j, rf in enumerate(r.reefing):
            _spec_section(rf, spec.Reefing, _SCHEMA["reefing"],
                          f"{prefix}.recovery[{i}].reefing[{j}]", ctx)
    _check_recovery(st.recovery, prefix, ctx)
    if st.aero_configs and st.aero is None:
        raise ctx.err("an alternative aerodynamic configuration needs the stage's aero",
                      f"{prefix}.aero_configs")
    seen: set[str] = {BASE_AERO_CONFIG}
    for i, c in enumerate(st.aero_configs):
        key = f"{prefix}.aero_configs[{i}]"
        _spec_section(c, spec.AeroConfig, _SCHEMA["aero_config"], key, ctx)
        _check_item_name(c.name, f"{key}.name", "aerodynamic configuration", seen, ctx)
        seen.add(c.name)
        if c.cd is None:
            raise ctx.err("missing required key 'cd' (a drag-coefficient table)", f"{key}.cd")


def _spec_events(m: spec.Mission, by_name: dict[str, spec.Stage], ctx) -> None:
    last = m.stages[-1].name
    for i, ev in enumerate(m.events or ()):
        prefix = f"event[{i}]"
        if not isinstance(ev, spec.Event):
            raise ctx.err(f"expected a lhvts.spec.Event, got {type(ev).__name__}", prefix)
        _scalar(_spec_value(ev.delay_s), _SCHEMA["event"]["delay_s"], f"{prefix}.delay_s", ctx)
        _check_event_form(ev, prefix, ctx)
        if ev.compound:
            for k, c in enumerate(ev.when):
                _spec_condition(c, by_name, m.launch is not None, f"{prefix}.when[{k}]", ctx)
        else:
            _spec_condition(ev.when, by_name, m.launch is not None, f"{prefix}.when", ctx)
        if ev.after is not None:
            _spec_condition(ev.after, by_name, m.launch is not None, f"{prefix}.after", ctx)
        key = f"{prefix}.do"
        for a in ev.actions:      # no actions: a marker event (logged), allowed in Python
            if not isinstance(a, spec.Action):
                raise ctx.err(f"expected a lhvts.spec.Action, got {type(a).__name__}", key)
            if a.kind in ("ignite", "jettison"):
                _stage_ref(a.stage or "", f"{a.kind}:{a.stage}", by_name, key, ctx,
                           motor=(a.kind == "ignite"))
                if a.kind == "jettison" and a.stage == last:
                    raise ctx.err(f"cannot jettison '{a.stage}': it is the last stage (the payload)", key)
            elif a.kind == "dynamics":
                if a.dynamics not in _DYNAMICS_MODELS:
                    raise ctx.err(f"the dynamic model must be one of {', '.join(_DYNAMICS_MODELS)} "
                                  f"(got {a.dynamics!r})", key)
                if a.dynamics == "program" and m.pitch_program is None:
                    raise ctx.err("'dynamics:program' needs a pitch program", key)
            elif a.kind == "turning_frame":
                if a.dynamics not in _TURNING_FRAMES:
                    raise ctx.err(f"the turning frame must be one of {', '.join(_TURNING_FRAMES)} "
                                  f"(got {a.dynamics!r})", key)
            elif a.kind in _ACTION_NUMBER:
                _scalar(_spec_value(a.value), _Key("number", ranges=_action_ranges(a.kind)),
                        f"{key} ({a.kind})", ctx)
            elif a.kind == "alpha_schedule":
                if m.guidance.alpha_schedule is None:
                    raise ctx.err("'alpha_schedule' needs a guidance alpha_schedule table", key)
            elif a.kind == "bank_schedule":
                if m.guidance.bank_schedule is None:
                    raise ctx.err("'bank_schedule' needs a guidance bank_schedule table", key)
            elif a.kind == "alpha_routine":                                 # issue 14
                if not any(r.kind == "during" and r.hook == "alpha" for r in m.routines):
                    raise ctx.err("'alpha_routine' needs a [[routine]] with kind = \"during\" "
                                  "and hook = \"alpha\"", key)
            elif a.kind in ("deploy", "release"):
                _device_ref(f"{a.stage}.{a.target}", f"{a.kind}:{a.stage}.{a.target}", by_name,
                            key, ctx, a.kind)
            elif a.kind == "aero_config":
                _config_ref(f"{a.stage}.{a.target}", f"aero_config:{a.stage}.{a.target}",
                            by_name, key, ctx)
            elif a.kind != "stop":
                raise ctx.err(_unknown(a.kind, _ACTION_NAMES, "action"), key)
    _check_guidance(m.events, m.guidance, ctx)


def _spec_condition(c, by_name: dict[str, spec.Stage], has_rail: bool, key: str, ctx) -> None:
    """One condition of a Mission built in Python (``when``, an element of a compound ``when``,
    or ``after``)."""
    if isinstance(c, list):
        raise ctx.err("a list of conditions is a tuple of lhvts.spec.Condition in Python "
                      "(Event(when=(Condition(...), Condition(...)), ...))", key)
    if not isinstance(c, spec.Condition):
        raise ctx.err(f"expected a lhvts.spec.Condition, got {type(c).__name__}", key)
    if c.kind in _COND_STAGE:
        _stage_ref(c.stage or "", f"{c.kind}:{c.stage}", by_name, key, ctx, motor=True)
    elif c.kind in _COND_NUMBER:
        _scalar(_spec_value(c.value), _Key("number", ranges=_COND_NUMBER[c.kind]),
                f"{key} ({c.kind})", ctx)
    elif c.kind in _COND_QUANTITY:
        _quantity(str(c.quantity), key, ctx)
        _scalar(_spec_value(c.value), _Key("number"), f"{key} ({c.kind})", ctx)
    elif c.kind == "rail_exit" and not has_rail:
        raise ctx.err("'rail_exit' never happens: the mission starts from an initial state, "
                      "not on a rail", key)
    elif c.kind not in _COND_PLAIN:
        raise ctx.err(_unknown(c.kind, list(_COND_PLAIN) + list(_COND_STAGE) + list(_COND_NUMBER)
                               + list(_COND_QUANTITY), "condition"), key)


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




def check_mission(m: spec.Mission) -> spec.Mission:
    """Apply the mission file's rules (``_SCHEMA``: types, ranges, choices, selectors, and the
    checks between keys) to a Mission built or edited in Python; returns it unchanged, or raises
    InputError naming the key (``stage.S31.inert_mass_kg: must be > 0 (got -5)``) and, when the
    Mission came from a file, that file."""
    if not isinstance(m, spec.Mission):
        raise InputError(f"expected a lhvts.spec.Mission, got {type(m).__name__}")
    ctx = _Ctx(m.source, Path(m.source).parent if m.source else Path.cwd())
    try:
        _check_spec(m, ctx)
    except InputError:
        raise
    except Exception as exc:  # a safety net, as for files
        raise ctx.err(f"invalid mission ({type(exc).__name__}: {exc})") from None
    return m


def _check_spec(m: spec.Mission, ctx) -> None:
    if not isinstance(m.name, str) or not m.name.strip():
        raise ctx.err(f"must be a non-empty string (got {m.name!r})", "mission.name")
    _spec_section(m.environment, spec.Environment, _SCHEMA["environment"], "environment", ctx)
    if m.launch is not None and m.initial_state is not None:
        raise ctx.err("give either launch (start on a rail) or initial_state, not both", "initial_state")
    if m.launch is None and m.initial_state is None:
        raise ctx.err("give launch (start on a rail) or initial_state", "launch")
    if m.launch is not None:
        _spec_section(m.launch, spec.Launch, _SCHEMA["launch"], "launch", ctx)
    else:
        _spec_section(m.initial_state, spec.InitialState, _SCHEMA["initial_state"], "initial_state", ctx)
        st = m.initial_state
        given = {k for k in ("speed_mps", "mach", "flight_path_angle_deg", "elevation_deg", "alpha_deg")
                 if getattr(st, k) is not None}
        given |= {k for k in ("velocity_east_mps", "velocity_north_mps", "velocity_up_mps")
                  if getattr(st, k) != 0.0}
        if st.direction is not None:
            given.add("direction")
        _check_initial_velocity(st, given, m.environment, ctx)
        if m.initial_state.dynamics == "program" and m.pitch_program is None:
            raise ctx.err("dynamics 'program' needs a pitch_program table", "initial_state.dynamics")
    _check_ground(m.environment, m.launch, m.initial_state, ctx)
    _spec_section(m.integrator, spec.Integrator, _SCHEMA["integrator"], "integrator", ctx)
    _check_integrator(m.integrator, ctx)
    _spec_section(m.dynamics, spec.Dynamics, _SCHEMA["dynamics"], "dynamics", ctx)
    _spec_section(m.guidance, spec.Guidance, _SCHEMA["guidance"], "guidance", ctx)
    if m.pitch_program is not None:
        _spec_table(m.pitch_program, "pitch_program", "pitch_program", ctx)
    by_name = _spec_stages(m, ctx)
    if isinstance(m.routines, tuple):
        ctx.state_names = tuple(n for r in m.routines if isinstance(r, spec.Routine)
                                for n in r.states)
    _spec_events(m, by_name, ctx)
    if m.window is not None:
        _spec_section(m.window, spec.Window, _SCHEMA["window"], "window", ctx)
        _check_window(m.window, ctx)
    _spec_routines(m, ctx)
    if m.range_safety is not None:
        if not isinstance(m.range_safety, spec.RangeSafety):
            raise ctx.err(f"expected a lhvts.spec.RangeSafety, got {type(m.range_safety).__name__}",
                          "range_safety")
        _check_range_safety(m.range_safety, ctx)


def _spec_routines(m: spec.Mission, ctx) -> None:
    """Routines of a Mission built in Python (``lhvts.routines.routine`` makes them)."""
    if not isinstance(m.routines, tuple):
        raise ctx.err(f"expected a tuple of lhvts.spec.Routine, got {_what(m.routines)}", "routine")
    for i, r in enumerate(m.routines):
        key = f"routine[{i}]"
        if not isinstance(r, spec.Routine):
            raise ctx.err(f"expected a lhvts.spec.Routine, got {type(r).__name__}", key)
        if r.kind not in _ROUTINE_KINDS:
            raise ctx.err(f"kind must be one of {', '.join(_ROUTINE_KINDS)} (got {r.kind!r})",
                          f"{key}.kind")
        if not isinstance(r.function, str) or not _IDENT.fullmatch(r.function):
            raise ctx.err(f"expected the name of a Python function, got {r.function!r}",
                          f"{key}.function")
        if not isinstance(r.source, str) or \
                hashlib.sha256(r.source.encode("utf-8")).hexdigest() != r.sha256:
            raise ctx.err("the routine's source and sha256 disagree; make routines with "
                          "lhvts.routines.routine(kind, file, function, ...), which reads the file",
                          f"{key}.file")
        for name, v in r.parameters:
            if not _IDENT.fullmatch(str(name)):
                raise ctx.err("a routine parameter's name must be a Python identifier",
                              f"{key}.parameters.{name}")
            if not (isinstance(v, (bool, str)) or (_is_number(v) and math.isfinite(float(v)))):
                raise ctx.err(f"expected a finite number, a string or true/false, got {_what(v)}",
                              f"{key}.parameters.{name}")
        if r.kind == "during" and (r.hook not in _DURING_HOOKS or r.frame not in ("body", "air")):
            raise ctx.err(f"a during-routine needs hook = 'force', 'pitch_rate', 'elevation', "
                          f"'alpha' or 'states' and frame = 'body' or 'air' "
                          f"(got {r.hook!r}, {r.frame!r})", f"{key}.hook")
        if r.kind == "during" and r.hook == "states":
            check_states(r.states, r.initial, key, ctx)
        elif r.states or r.initial:
            raise ctx.err("only a during-routine with hook = 'states' has states", f"{key}.states")
        if r.summary and (r.kind != "after" or not all(isinstance(x, str) and _IDENT.fullmatch(x)
                                                       for x in r.summary)):
            raise ctx.err("summary lists an after-routine's quantity names (identifiers)",
                          f"{key}.summary")
