"""``lhvts calibrate --campaign FILE [MISSION] [--param PATH ...] [--target FLIGHT:KEY=VALUE ...]
[--bounds PATH=LO:HI ...] [--set PATH=VALUE ...] [--leave-one-out] [--json]``: shared parameters
fitted to several flights (``lhvts.studies.campaign``).

Prints the fitted parameters with their one-sigma uncertainties, every flight's targets with the
value reached and the error (fitted and held-out flights apart), the error statistics of each
group, and with ``--leave-one-out`` each fitted flight's error when it is left out of the fit.
``--json`` prints the study's dict. Exit code 3 when the solver did not converge (the best point
is still printed); ``--set`` applies to every flight, after the flight's own overrides.
"""

from __future__ import annotations

import json
import sys


def _fmt(v, spec=".6g") -> str:
    return "-" if v is None else format(v, spec)


def _print_flights(rows, titles=("fitted flights:", "held-out flights (not fitted):")) -> None:
    for held in (False, True):
        sel = [r for r in rows if r["held_out"] == held]
        if not sel:
            continue
        print(titles[held])
        for r in sel:
            for k, t in r["targets"].items():
                rel = "" if t["relative_error"] is None else f" ({100 * t['relative_error']:+.2f} %)"
                print(f"  {r['name']:<10} {k:<28} target {t['target']:.6g}  lhvts {_fmt(t['value'])}"
                      f"  error {_fmt(t['error'], '+.4g')}{rel}  ({_fmt(t['normalised'], '+.2f')} sigma)")


def _print_stats(title, stats) -> None:
    if not stats:
        return
    print(title)
    for k, s in stats.items():
        e, r = s["error"], s["relative_error"]
        if e is None:
            continue
        rel = "" if r is None else f"; relative mean {100 * r['mean']:+.2f} %, RMS {100 * r['rms']:.2f} %"
        print(f"  {k:<28} n {s['n']}: mean {e['mean']:+.4g}, RMS {e['rms']:.4g}, worst {e['worst']:+.4g}{rel}")


def main(args) -> int:
    from lhvts.studies.calibrate import parse_bounds
    from lhvts.studies.campaign import add_cli_items, calibrate_campaign, load_campaign

    bounds = parse_bounds(getattr(args, "bounds", None) or [])
    camp = load_campaign(args.campaign, default_mission=args.mission)
    add_cli_items(camp, args.param, args.target, bounds)
    from lhvts.input import parse_override
    for item in args.overrides:
        path, value = parse_override(item)
        for f in camp.flights:
            f.overrides[path] = value
    r = calibrate_campaign(camp, leave_one_out=args.leave_one_out)
    if args.json:
        print(json.dumps(r, indent=2))
    else:
        print(f"campaign {args.campaign}: {'converged' if r['converged'] else 'DID NOT CONVERGE'} "
              f"({r['message']}; {r['evaluations']} flights in {r['batches']} batches, engine "
              f"{r['engine_s']:.3f} s); chi2 {r['chi2']:.4g} for {r['dof']} degrees of freedom")
        print("parameters (one sigma from the targets' uncertainties):")
        for name, p in r["parameters"].items():
            print(f"  {name}  {p['value']:.8g} +- {_fmt(p['sigma'], '.3g')}  (from {p['start']:.8g})")
        if r["uncertainty_note"]:
            print(f"  note: {r['uncertainty_note']}")
        for name, keys in r["assumed_uncertainty"].items():
            print(f"  note: flight {name}: no uncertainty given for {', '.join(keys)}: 1 % of the target assumed")
        _print_flights(r["flights"])
        _print_stats("errors of the fitted flights:", r["statistics"]["fitted"])
        _print_stats("errors of the held-out flights:", r["statistics"]["held_out"])
        loo = r["leave_one_out"]
        if loo is not None:
            if loo.get("reason"):
                print(f"leave-one-out: not done ({loo['reason']})")
            else:
                _print_flights([{**w, "held_out": True} for w in loo["rows"] if w.get("targets")],
                               ("", "leave-one-out: each fitted flight flown with a fit without it"))
                _print_stats("leave-one-out errors (each flight predicted by a fit without it):",
                             loo["statistics"])
    if not r["converged"]:
        sys.stderr.write(f"lhvts: error: the campaign fit did not converge ({r['message']})\n")
        return 3
    return 0
