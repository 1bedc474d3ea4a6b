"""Benchmark section "airbreathing": the cost of an air-breathing motor when a mission has one
(benchmarks/run.py prints the rows).

vsb30-scramjet (RK4, summary only) against the same mission without its [stage.airbreathing]
(the fuel's mass added to the payload's inert mass, the ignition event removed): the engine's
branch of the motor model, its quadratures and its implied events, per right-hand-side call.
Interleaved, so that both see the same machine load. The engine's model runs three times per
call (the thrust, the fuel flow, the quadratures), each a 2-D table lookup and a 1-D one: 1.6x
measured on a loaded machine (the limit 2x; one evaluation per call is the known way down).
What the engine's code costs a mission
without an air-breathing motor is a comparison of two builds (the notes of the change that
added it), not of two missions of one build.
"""

from __future__ import annotations

import dataclasses
import statistics

MISSION = "vsb30-scramjet"


def without_engine(m):
    """The Mission m with its air-breathing motors removed (their fuel carried as inert mass)
    and the events that ignite them removed."""
    names = {s.name for s in m.stages if s.airbreathing is not None}
    stages = tuple(dataclasses.replace(s, airbreathing=None,
                                       inert_mass_kg=s.inert_mass_kg + s.airbreathing.fuel_mass_kg)
                   if s.airbreathing is not None else s for s in m.stages)
    events = tuple(e for e in m.events
                   if not any(a.kind == "ignite" and a.stage in names for a in e.actions))
    return dataclasses.replace(m, stages=stages, events=events)


def bench(R) -> dict:
    from lhvts.core.compile import compile_mission
    from lhvts.flight import resolve, run_compiled
    m = resolve(MISSION)
    cases = {"engine": compile_mission(m), "no_engine": compile_mission(without_engine(m))}
    times = {k: [] for k in cases}
    last = {}
    for c in cases.values():
        run_compiled(c, record=False)
    for _ in range(R["flights"]):
        for k, c in cases.items():
            s = run_compiled(c, record=False).summary()
            last[k] = s
            times[k].append(s["cost"]["engine_s"])
    out = {k: {"engine_s": statistics.median(v), "rhs_calls": last[k]["cost"]["rhs_calls"],
               "ns_per_call": statistics.median(v) / last[k]["cost"]["rhs_calls"] * 1e9}
           for k, v in times.items()}
    out["ratio_per_call"] = out["engine"]["ns_per_call"] / out["no_engine"]["ns_per_call"]
    out["window_s"] = last["engine"]["airbreathing"]["payload"]["window_duration_s"]
    return out


def rows(r, add) -> None:
    """The target rows of this section, through run.py's ``add``."""
    e, n = r["engine"], r["no_engine"]
    add("vsb30-scramjet (RK4) with its engine: ns per RHS call", e["ns_per_call"], "ns",
        "<= 2x", r["ratio_per_call"] <= 2.0, "same mission without the engine [ns/call]",
        n["ns_per_call"], r["ratio_per_call"],
        f"{e['rhs_calls']} RHS calls ({n['rhs_calls']} without); the flight itself (its "
        "engine-off twin, flown by run_compiled too, not counted)")
