"""``lhvts calibrate [MISSION] --param PATH ... --target KEY=VALUE ... [--json]``: fit parameter
values so that the flight's summary matches the targets (``lhvts.studies.calibrate``).

``--param`` takes a parameter path, or comma-joined paths that share one fitted value
(``--param stage.S31.aero.cd_scale,stage.S30.aero.cd_scale``). ``--target`` takes a flat summary
key and its value, optionally with a weight: ``apogee.altitude_m=252900@2``. Prints the fitted
values, each target with the value reached and its relative residual, and the ``lhvts run``
command that reproduces the result. ``--json`` prints ``{"parameters": {path: value},
"targets": {key: {"target", "value", "residual", "weight"}}, "evaluations", "success",
"message", "start", "batches", "engine_s", "command", "converged", "tolerance", "bounds"}``.

``--bounds PATH=LO:HI`` (repeatable; ``PATH=:HI`` or ``PATH=LO:`` bound one side) keeps a fitted
parameter in [LO, HI], inside the values the mission file allows (masses > 0, elevation in
(0, 90] ...), which always bound the fit. ``--tolerance`` (default 1e-4) is the largest
|relative residual| (absolute for a zero target) a target may keep: exit code 3, "targets not
met", and ``"success": false`` when any target misses it (the best point found and every
residual are still printed); 0 when every target is met.

``--campaign FILE`` fits shared parameters to several flights at once
(``lhvts.commands.campaign``, ``lhvts.studies.campaign``).
"""

from __future__ import annotations

import json
import sys


def main(args) -> int:
    if getattr(args, "campaign", None):
        from lhvts.commands.campaign import main as campaign_main
        from lhvts.errors import InputError
        if getattr(args, "tolerance", None) is not None:
            raise InputError("a campaign has no per-target tolerance: it fits the flights' "
                             "uncertainties (give them in the file)", key="--tolerance")
        return campaign_main(args)
    from lhvts.errors import InputError
    if getattr(args, "leave_one_out", False):
        raise InputError("--leave-one-out needs --campaign", key="--leave-one-out")
    for opt, items, form in (("--param", args.param, "PATH"), ("--target", args.target, "KEY=VALUE")):
        if not items:
            raise InputError(f"give at least one {opt} {form} (or a --campaign file)", key=opt)
    if args.mission is None:
        args.mission = "vsb30-v07"
    from lhvts.input import load_mission
    from lhvts.studies.calibrate import calibrate, reproduce_command

    from lhvts.studies.calibrate import DEFAULT_TOLERANCE, parse_bounds, parse_targets

    tolerance = getattr(args, "tolerance", None)
    tolerance = DEFAULT_TOLERANCE if tolerance is None else tolerance
    bounds = parse_bounds(getattr(args, "bounds", None) or [])     # bad input before any flight
    parse_targets(args.target)
    mission = load_mission(args.mission, args.overrides,
                           allow_code=getattr(args, "allow_code", False))
    r = calibrate(mission, args.param, args.target, bounds=bounds, tolerance=tolerance)
    command = reproduce_command(args.mission, args.overrides, r["parameters"])
    if args.json:
        out = {k: r[k] for k in ("parameters", "targets", "evaluations", "success", "message",
                                 "start", "batches", "engine_s", "converged", "tolerance", "bounds")}
        out["command"] = command
        print(json.dumps(out, indent=2))
    else:
        print(f"{mission.name}: calibration {'met the targets' if r['success'] else 'TARGETS NOT MET'} "
              f"within {r['tolerance']:g} "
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
            print(f"  {k:<{width}}  target {t['target']:.10g}  reached {value}  residual {res}"
                  f"{'' if t['met'] else '  (not met)'}")
        print("reproduce with:")
        print(f"  {command}")
    if not r["success"]:
        worst = ", ".join(f"{k} residual {'-' if t['residual'] is None else format(t['residual'], '+.3e')}"
                          for k, t in r["targets"].items() if not t["met"])
        sys.stderr.write(f"lhvts: error: targets not met within tolerance {r['tolerance']:g}: "
                         f"{worst} ({r['message']})\n")
        return 3
    return 0
