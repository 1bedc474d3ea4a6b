"""``lhvts sweep [MISSION] --param PATH --values START:STOP:STEP [--json] [--out DIR] [--no-plots]``:
one flight per value of a parameter path (one batch call of the parallel kernel).

Prints a table of the main summary quantities per value (apogee, range, max q and max Mach on
re-entry, the activation window's top and bottom); writes ``sweep.csv`` (every flat summary
quantity per value) and, unless ``--no-plots``, ``sweep.png`` (apogee, range and re-entry max q
against the parameter) into ``--out`` (default ``./lhvts-out/<mission>-sweep/``). ``--json``
prints ``{"param", "values", "results": [{"value", "ok", "failure", <summary key>: ...}, ...],
"mission", "method", "evaluations", "engine_s"}`` and nothing else on stdout. The flights use
the mission's own integrator (``method``; ``--set integrator.method=adaptive`` for the fast one),
unlike ``lhvts montecarlo``, which flies the adaptive one unless told otherwise. A negative START needs ``--values=-1:1:0.5`` (argparse would read
``-1:...`` as an option).
"""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path


def _safe(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9._-]+", "_", name).strip("_") or "mission"


def main(args) -> int:
    from lhvts.input import load_mission
    from lhvts.studies.sweep import parse_values, plot_sweep, sweep, table_rows, write_csv

    from lhvts.commands.common import usable_out_dir

    values = parse_values(args.values)
    mission = load_mission(args.mission, args.overrides,
                           allow_code=getattr(args, "allow_code", False))
    out = Path(args.out) if args.out else Path("lhvts-out") / f"{_safe(mission.name)}-sweep"
    usable_out_dir(out)                          # before any compilation or flight
    result = sweep(mission, args.param, values)

    try:
        write_csv(result, out / "sweep.csv")
        written = [out / "sweep.csv"]
        if not args.no_plots:
            plot_sweep(result, out / "sweep.png")
            written.append(out / "sweep.png")
    except OSError as exc:
        from lhvts.errors import InputError
        raise InputError(f"cannot write the sweep's files: {exc.strerror or exc}", key="--out",
                         file=str(out)) from None

    failed = sum(not r["ok"] for r in result["results"])
    if args.json:
        print(json.dumps({"param": result["param"], "values": result["values"],
                          "results": result["results"], "mission": result["mission"],
                          "method": result["method"], "evaluations": result["evaluations"],
                          "engine_s": result["engine_s"]}, indent=2))
    else:
        header, rows = table_rows(result)
        widths = [max(len(r[j]) for r in [header] + [r[:len(header)] for r in rows])
                  for j in range(len(header))]
        print(f"{result['mission']}: sweep of {result['param']}, {len(rows)} flights, "
              f"integrator {result['method']} (the mission's; engine {result['engine_s']:.3f} s)")
        print("  ".join(h.rjust(w) for h, w in zip(header, widths)))
        for r in rows:
            line = "  ".join(c.rjust(w) for c, w in zip(r, widths))
            print(line + ("  " + r[len(header)] if len(r) > len(header) else ""))
        print("wrote " + ", ".join(str(p) for p in written))
    if failed:
        sys.stderr.write(f"lhvts: warning: {failed} of {len(result['results'])} flights failed\n")
    return 0
