"""``lhvts optimize MISSION --param PATH=LO:HI ... --objective max:KEY|min:KEY
[--constraint 'KEY<=V' ...] [--method auto|gradient|evolution] [--seed N] [--json] [--no-plots]
[--out DIR] [--set PATH=VALUE ...]``: the parameter values that maximise or minimise a summary
quantity under constraints (``lhvts.studies.optimize``); the optimum is re-flown and written like
``lhvts run`` (history, summary, events, track files and figures in ``--out``).

``--json`` prints ``{"best": {"parameters", "objective", "constraints", "feasible"}, "feasible",
"method", "message", "evaluations", "batches", "engine_s", "out"}``. Exit code 3 when no flight
met the constraints (``best`` is then the closest miss).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path


def _print(r: dict, name: str) -> None:
    b = r["best"]
    print(f"{name}: {'optimum' if r['feasible'] else 'NO FEASIBLE POINT; closest miss'} by "
          f"{r['method']} ({r['message']}; {r['evaluations']} flights in {r['batches']} batches, "
          f"engine {r['engine_s']:.3f} s)")
    o = b["objective"]
    print(f"  {o['sense']} {o['key']} = {'-' if o['value'] is None else format(o['value'], '.8g')}")
    width = max(len(p) for p in b["parameters"])
    for p, v in b["parameters"].items():
        print(f"  {p:<{width}}  {v:.8g}")
    for c in b["constraints"]:
        v = "-" if c["value"] is None else format(c["value"], ".8g")
        print(f"  {c['constraint']:<30} value {v}  {'holds' if c['holds'] else 'VIOLATED'}")


def main(args) -> int:
    from lhvts.commands.common import usable_out_dir
    from lhvts.commands.run import _ground_track, _write_run, folder_name
    from lhvts.flight import simulate
    from lhvts.input import load_mission
    from lhvts.studies.optimize import optimize, parse_constraints, parse_objective

    parse_objective(args.objective)                 # bad input before any flight
    parse_constraints(args.constraint)
    mission = load_mission(args.mission, args.overrides, allow_code=getattr(args, "allow_code", False))
    out_dir = Path(args.out) if args.out else Path("lhvts-out") / f"{folder_name(mission.name)}-optimum"
    usable_out_dir(out_dir)
    r = optimize(mission, args.param, args.objective, args.constraint, method=args.method,
                 seed=args.seed)
    best = load_mission(args.mission, [*args.overrides, *(f"{p}={v!r}" for p, v in
                                                        r["best"]["parameters"].items())],
                        allow_code=getattr(args, "allow_code", False))
    traj = simulate(best)
    notes: list[str] = []
    written = _write_run(traj, best, out_dir, "csv", notes=notes)
    if not args.no_plots:
        from lhvts import plots as P
        written += P.figures([traj], out_dir, window=best.window, missions=[best], notes=notes)
        written += _ground_track(traj, best, out_dir, notes)
    r["out"] = str(out_dir)
    if args.json:
        print(json.dumps(r, indent=2))
    else:
        _print(r, mission.name)
        print(f"wrote {len(written)} files of the optimum's flight to {out_dir}/")
    if not r["feasible"]:
        sys.stderr.write("lhvts: error: no flight met the constraints; the closest miss is reported\n")
        return 3
    return 0
