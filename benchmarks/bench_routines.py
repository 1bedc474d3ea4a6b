"""Benchmark section "routines": studies and flights with user routines against the same
flights without them (benchmarks/run.py prints the rows)."""

from __future__ import annotations

import dataclasses
import statistics
import time
from pathlib import Path

import numpy as np


def med(xs):
    return statistics.median(xs)


HERE = Path(__file__).resolve().parent

# (h) user routines (docs/routines.md): the examples of examples/routines/, with and without
# their routine (the routine's values written into the mission instead), in one batch each
ROUTINE_EXAMPLES = HERE.parent / "examples" / "routines"


def _with_and_without(name: str):
    import copy

    from lhvts.core.compile import compile_mission
    from lhvts.input import load_mission, mission_from_dict
    path = ROUTINE_EXAMPLES / name
    m = load_mission(path, ["integrator.method=adaptive"], allow_code=True)
    raw = copy.deepcopy(m.raw)
    raw.pop("routine")
    raw.pop("dispersion", None)
    for ev in raw.get("event", []):           # an alpha routine's flight without it: the
        ev["do"] = [f"alpha_deg:{m.routines[0].parameters[2][1]}" if a == "alpha_routine" else a
                    for a in ev["do"]]          # built-in alpha_deg: at its first value
    return compile_mission(m), compile_mission(mission_from_dict(raw, source=str(path)))


def bench_routines(R) -> dict:
    from lhvts.studies.batch import ensure_batch_compiled, run_batch
    ensure_batch_compiled()
    out = {}
    for key, name, n in (("before", "payload-geometry.toml", R["routine_flights"]),
                         ("after", "structural-loads.toml", max(20, R["routine_flights"] // 10))):
        cw, cp = _with_and_without(name)
        vals = {"launch.elevation_deg": 84.0 + 0.3 * np.random.default_rng(1).standard_normal(n)}
        run_batch(cw, {k: v[:4] for k, v in vals.items()})
        run_batch(cp, {k: v[:4] for k, v in vals.items()})
        tw, tp = [], []
        for _ in range(3):                  # alternated: both see the same machine load
            t0 = time.perf_counter()
            run_batch(cp, vals)
            tp.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            run_batch(cw, vals)
            tw.append(time.perf_counter() - t0)
        out[key] = {"mission": name, "flights": n, "plain_ms_per_flight": med(tp) / n * 1e3,
                    "routine_ms_per_flight": med(tw) / n * 1e3, "ratio": med(tw) / med(tp)}
    # during-routines in single flights, per RHS call: the attitude routines (an alpha command,
    # alpha-command.toml, against the same flight holding the built-in alpha_deg:; a pitch-rate
    # law, alpha-hold.toml; an axis elevation, elevation-program.toml, against the same
    # mission's built-in pitch program) and an extra force (drag-skirt.toml)
    from lhvts import routines as U
    from lhvts.core import layout as L
    from lhvts.core.compile import compile_mission
    from lhvts.flight import ensure_compiled
    fly = ensure_compiled()
    for name in ("alpha-command.toml", "alpha-hold.toml", "elevation-program.toml",
                 "drag-skirt.toml"):
        for method in ("rk4", "adaptive"):
            cw, cp = _with_and_without(name)
            if method == "rk4":
                cw, cp = (compile_mission(dataclasses.replace(c.mission, integrator=dataclasses.replace(
                    c.mission.integrator, method="rk4"))) for c in (cw, cp))
            t0 = time.perf_counter()
            Iw = U.bind(cw)                     # compiles the routine (once per process)
            bind_s = time.perf_counter() - t0
            tw, tp = [], []
            n = R["routine_during"] if method == "adaptive" else max(3, R["routine_during"] // 40)
            for _ in range(n):
                t0 = time.perf_counter()
                _, Sp, *_ = fly(cp.P, cp.I, cp.T, False)
                tp.append(time.perf_counter() - t0)
                t0 = time.perf_counter()
                _, Sw, *_ = fly(cw.P, Iw, cw.T, False)
                tw.append(time.perf_counter() - t0)
            ns_p = med(tp) / Sp[L.Y_RHS] * 1e9
            ns_w = med(tw) / Sw[L.Y_RHS] * 1e9
            out[f"during_{name}_{method}"] = {"mission": name, "flights": n,
                                              "plain_ns_per_rhs": ns_p, "routine_ns_per_rhs": ns_w,
                                              "ratio": ns_w / ns_p, "compile_s": bind_s}
    return out
