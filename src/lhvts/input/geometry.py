"""``[stage.geometry]``: a stage's nose cone, body tubes, transitions and fin sets, turned at
load time into the stability tables of ``[stage.aero]`` by Barrowman's method
(``lhvts.geometry_aero``; docs/model.md, "Stability from geometry").

Per stack, as ``[stage.aero]``: a stage with a ``[stage.geometry]`` takes its stack's (the stage
and every stage above it) ``cn_alpha_per_rad`` and ``x_cp_m`` from the parts of all those
stages, and its ``cm_q_per_rad`` too unless the file gives one (a given Cm_q wins: the
geometry's is an estimate). Giving both a geometry and ``cn_alpha_per_rad`` or ``x_cp_m`` for
the same stack is refused.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from lhvts import geometry_aero as ga
from lhvts import spec
from lhvts.input.context import _applies, _fmt, _section
from lhvts.input.paths import _Slot
from lhvts.input.schema import _SCHEMA
from lhvts.input.stages import _table_list


def _items(raw, key: str, kind: str, ctx) -> list[dict]:
    """The checked entries of an array of tables ([[stage.geometry.<kind>]])."""
    if raw is None:
        return []
    out = []
    for j, d in enumerate(_table_list(raw, key, f"[[stage.geometry.{kind}]]", ctx)):
        out.append(_section(d, _SCHEMA[kind], f"{key}[{j}]", ctx))
    return out


def _nose(raw, key: str, ctx) -> ga.Nose | None:
    if raw is None:
        return None
    v = _section(raw, _SCHEMA["nose"], key, ctx)
    if v["shape"] == "power" and v["power"] is None:
        raise ctx.err("shape = \"power\" needs power (r = R (x / L)^power, 0 < power <= 1)",
                      f"{key}.power")
    return ga.Nose(v["shape"], v["length_m"], v["diameter_m"], v["power"])


def _parts(raw, prefix: str, ctx) -> dict:
    """A stage's parts as written (fins without their body diameter yet)."""
    v = _section(raw, _SCHEMA["geometry"], prefix, ctx)
    bodies = [ga.Body(b["diameter_m"], b["length_m"], b["position_m"])
              for b in _items(v["body"], f"{prefix}.body", "body", ctx)]
    trans = [ga.Transition(t["fore_diameter_m"], t["aft_diameter_m"], t["length_m"],
                           t["position_m"])
             for t in _items(v["transition"], f"{prefix}.transition", "transition", ctx)]
    fins = []
    for j, f in enumerate(_items(v["fins"], f"{prefix}.fins", "fins", ctx)):
        key = f"{prefix}.fins[{j}]"
        if f["sweep_m"] is not None and f["sweep_deg"] is not None:
            raise ctx.err("give sweep_m or sweep_deg, not both", f"{key}.sweep_deg")
        sweep = f["sweep_m"]
        if f["sweep_deg"] is not None:
            sweep = f["span_m"] * math.tan(math.radians(f["sweep_deg"]))
        if sweep is None:           # the trailing edge square to the body (RocketPy's default)
            sweep = f["root_chord_m"] - f["tip_chord_m"]
        fins.append((key, f, sweep))
    return {"nose": _nose(v["nose"], f"{prefix}.nose", ctx), "bodies": bodies,
            "transitions": trans, "fins": fins}


def _body_diameter(x: float, bodies, key: str, ctx) -> float:
    """The diameter of the body tube under a fin's root chord mid-point."""
    for b in bodies:
        if b.position_m - 1e-9 <= x <= b.position_m + b.length_m + 1e-9:
            return b.diameter_m
    raise ctx.err(f"no [[stage.geometry.body]] of the stack lies under this fin set's root "
                  f"chord (its mid-point is {_fmt(x)} m aft of the nose tip): the fins' body "
                  "diameter is needed for the fin-body interference", f"{key}.position_m")


def _stack_geometry(parts: list[dict], ctx) -> ga.Geometry:
    bodies = [b for p in parts for b in p["bodies"]]
    fins = []
    for p in parts:
        for key, f, sweep in p["fins"]:
            mid = f["position_m"] + 0.5 * f["root_chord_m"]
            fins.append(ga.FinSet(f["count"], f["root_chord_m"], f["tip_chord_m"], f["span_m"],
                                  f["position_m"], sweep, _body_diameter(mid, bodies, key, ctx),
                                  f["cant_deg"]))
    noses = [p["nose"] for p in parts if p["nose"] is not None]
    return ga.Geometry(noses[0] if noses else None, tuple(bodies),
                       tuple(t for p in parts for t in p["transitions"]), tuple(fins))


def _stack_cg(stages) -> float | None:
    """The stack's centre of mass with the bottom stage's motor half burned and the others full
    (the pitch-damping estimate's pivot); None without every stage's mass properties."""
    m_sum = m_x = 0.0
    for k, st in enumerate(stages):
        mp = st.mass_properties
        if mp is None:
            return None
        m = st.inert_mass_kg
        if st.motor is not None and not st.motor.motor_case_in_inert:
            m += st.motor.case_mass_kg
        m_sum += m
        m_x += m * mp.cg_m
        if st.motor is not None:
            if st.motor.propellant_cg_m is None:
                return None
            mp_kg = st.motor.propellant_mass_kg * (0.5 if k == 0 else 1.0)
            m_sum += mp_kg
            m_x += mp_kg * st.motor.propellant_cg_m
    return m_x / m_sum


def _table(mach, values) -> spec.Table:
    return spec.Table(("mach",), (np.asarray(mach, float),), np.asarray(values, float))


def _stack_aero(i: int, stages, geo: ga.Geometry, prefix: str, ctx) -> spec.Aero:
    aero = stages[i].aero
    d_ref = aero.reference_length_m or math.sqrt(4.0 * aero.reference_area_m2 / math.pi)
    x_cg = _stack_cg(stages[i:]) if aero.cm_q_per_rad is None else None
    try:
        mach, cn, xcp, cmq = ga.tables(geo, aero.reference_area_m2, d_ref, x_cg)
    except ValueError as e:
        raise ctx.err(f"{e} for the stack from this stage up", prefix) from None
    cm_q = aero.cm_q_per_rad
    if cmq is not None:
        if np.any(cmq > 0):
            raise ctx.err("the geometry's pitch-damping estimate is positive (more boattail "
                          "than fins): give cm_q_per_rad in [stage.aero]", prefix)
        cm_q = _table(mach, cmq)
    return dataclasses.replace(aero, cn_alpha_per_rad=_table(mach, cn), x_cp_m=_table(mach, xcp),
                               cm_q_per_rad=cm_q, **_roll(aero, geo, mach, d_ref))


def _roll(aero: spec.Aero, geo: ga.Geometry, mach, d_ref: float) -> dict:
    """The stack's roll keys from its fin sets (Barrowman's roll damping and cant forcing,
    geometry_aero.roll_coefficients), unless [stage.aero] gives them (the file's values win, as
    for cm_q_per_rad). The cant of several fin sets enters as one reference cant, the first
    canted set's, with the forcing coefficient that gives the sets' summed moment at it."""
    if not geo.fins:
        return {}
    c0, clp = zip(*(ga.roll_coefficients(geo, float(m), aero.reference_area_m2, d_ref)
                    for m in mach))
    out = {}
    if aero.roll_damping_per_rad is None:
        out["roll_damping_per_rad"] = _table(mach, clp)
    canted = [f.cant_deg for f in geo.fins if f.cant_deg != 0.0]
    if canted and aero.roll_forcing_per_rad is None and aero.fin_cant_deg == 0.0:
        out["fin_cant_deg"] = canted[0]
        out["roll_forcing_per_rad"] = _table(mach, np.asarray(c0) / math.radians(canted[0]))
    return out


def apply_geometry(raw_stages: list, stages: tuple[spec.Stage, ...], ctx) -> tuple[spec.Stage, ...]:
    """The stages with the stability tables of every stack whose bottom stage has a
    [stage.geometry] computed from the geometry of that stage and all above it."""
    raws = [d.get("geometry") for d in raw_stages]
    if all(r is None for r in raws):
        return stages
    parts = []
    for st, r in zip(stages, raws):
        parts.append(None if r is None else _parts(r, f"stage.{st.name}.geometry", ctx))
    for k, p in enumerate(parts[:-1]):
        if p is not None and p["nose"] is not None:
            raise ctx.err(f"only the topmost stage ('{stages[-1].name}', the last) carries the "
                          "nose cone: stages leave the stack from the bottom",
                          f"stage.{stages[k].name}.geometry.nose")
    out = list(stages)
    for i, st in enumerate(stages):
        if parts[i] is None:
            continue
        prefix = f"stage.{st.name}.geometry"
        if st.aero is None:
            raise ctx.err("a geometry needs the stage's [stage.aero] (its reference area, CD "
                          "table and the tables the geometry fills)", prefix)
        for key in ("cn_alpha_per_rad", "x_cp_m"):
            if getattr(st.aero, key) is not None:
                raise ctx.err(f"give either [stage.geometry] or stage.{st.name}.aero.{key} for "
                              "the stack from this stage up, not both (the geometry computes it)",
                              f"stage.{st.name}.aero.{key}")
        missing = [s.name for s, p in zip(stages[i + 1:], parts[i + 1:]) if p is None]
        if missing:
            raise ctx.err(f"the stack from stage '{st.name}' up takes its stability from the "
                          f"geometry, but stage '{missing[0]}' above it has none: give it a "
                          "[stage.geometry] (empty if it has no nose, transition or fins)",
                          f"stage.{missing[0]}.geometry")
        geo = _stack_geometry(parts[i:], ctx)
        out[i] = dataclasses.replace(st, aero=_stack_aero(i, stages, geo, prefix, ctx))
    return tuple(out)


# ---------------------------------------------------------------------------------------------
# Parameter paths: stage.<name>.geometry.nose.<key>, stage.<name>.geometry.<part>.<i>.<key>

_ARRAYS = ("body", "transition", "fins")


def geometry_slots(name: str, st: dict):
    """The addressable keys of a stage's [stage.geometry] as written (``--set``, sweeps,
    dispersions): the nose's and each body tube's, transition's and fin set's (by index)."""
    geo = st.get("geometry")
    if not isinstance(geo, dict):
        return
    prefix = f"stage.{name}.geometry"
    nose = geo.get("nose")
    if isinstance(nose, dict):
        for key, ks in _SCHEMA["nose"].items():
            yield _Slot(f"{prefix}.nose.{key}", key, ks, lambda create, d=nose: d,
                          _applies(ks, nose, _SCHEMA["nose"]))
    for kind in _ARRAYS:
        items = geo.get(kind)
        for j, d in enumerate(items if isinstance(items, list) else []):
            if isinstance(d, dict):
                for key, ks in _SCHEMA[kind].items():
                    yield _Slot(f"{prefix}.{kind}.{j}.{key}", key, ks,
                                  lambda create, d=d: d, True)


def geometry_rule(parts: list[str]):
    """The schema rule of a geometry parameter path (split at its dots), or None."""
    if len(parts) == 5 and parts[3] == "nose":
        return _SCHEMA["nose"].get(parts[4])
    if len(parts) == 6 and parts[3] in _ARRAYS and parts[4].isdigit():
        return _SCHEMA[parts[3]].get(parts[5])
    return None
