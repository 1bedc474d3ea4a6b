"""``lhvts calibrate [MISSION] --param PATH ... --target KEY=VALUE ... [--json]``: fit parameter
values so that the flight's summary matches the targets (``lhvts.studies.calibrate``).

``--param`` takes a parameter path, or comma-joined paths that share one fitted value
(``--param stage.S31.aero.cd_scale,stage.S30.aero.cd_scale``). ``--target`` takes a flat summary
key and its value, optionally with a weight: ``apogee.altitude_m=252900@2``. Prints the fitted
values, each target with the value reached and its relative residual, and the ``lhvts run``
command that reproduces the result. ``--json`` prints ``{"parameters": {path: value},
"targets": {key: {"target", "value", "residual", "weight"}}, "evaluations", "success",
"message", "start", "batches", "engine_s", "command"}``. Exit code 1 when the solver stops
without converging (the best point found is still printed).
"""

from __future__ import annotations

import json
import sys


def main(args) -> int:
    from lhvts.io.mission import load_mission
    from lhvts.studies.calibrate import calibrate, reproduce_command

    mission = load_mission(args.mission, args.overrides)
    r = calibrate(mission, args.param, args.target)
    command = reproduce_command(args.mission, args.overrides, r["parameters"])
    if args.json:
        out = {k: r[k] for k in ("parameters", "targets", "evaluations", "success", "message",
                                 "start", "batches", "engine_s")}
        out["command"] = command
        print(json.dumps(out, indent=2))
    else:
        print(f"{mission.name}: calibration {'converged' if r['success'] else 'DID NOT CONVERGE'} "
              f"({r['message']}; {r['evaluations']} flights in {r['batches']} batches, "
              f"engine {r['engine_s']:.3f} s)")
        width = max(len(p) for p in r["parameters"])
        print("parameters:")
        for p, v in r["parameters"].items():
            print(f"  {p:<{width}}  {v:.10g}  (from {r['start'][p]:.10g})")
        width = max(len(k) for k in r["targets"])
        print("targets:")
        for k, t in r["targets"].items():
            value = "-" if t["value"] is None else f"{t['value']:.10g}"
            res = "-" if t["residual"] is None else f"{t['residual']:+.3e}"
            print(f"  {k:<{width}}  target {t['target']:.10g}  reached {value}  residual {res}")
        print("reproduce with:")
        print(f"  {command}")
    if not r["success"]:
        sys.stderr.write(f"lhvts: error: the calibration did not converge: {r['message']}\n")
        return 1
    return 0
