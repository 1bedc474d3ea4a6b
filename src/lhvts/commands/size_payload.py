"""``lhvts size-payload [MISSION] --mach 6.8 --altitude-m 30000 [--json] [--out DIR]
[--no-plots]``: the heaviest payload (the last stage's inert mass) for which the vehicle still
reaches the Mach number when it descends through the altitude on re-entry
(``lhvts.studies.sizing``).

``--json`` prints ``{"max_payload_kg", "mach_at_altitude", "altitude_m", "mach", "evaluations",
"engine_s"}``: the payload (to 0.01 kg, on the reaching side), the Mach number at the altitude
with that payload, the targets, the flights flown and the engine's wall time.

Writes into ``--out`` (default ``./lhvts-out/<mission name>/``): ``size_payload.csv``, every
flight the search flew (the bracketing flights: integrator, batch, payload, Mach at the
altitude, whether it reaches the target, whether it is one of the final bracket, apogee and
range) and, unless ``--no-plots``, ``size_payload.png``: the Mach number at the altitude against
the payload mass with the target and the answer marked.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

CSV_COLUMNS = ("integrator", "batch", "payload_kg", "mach_at_altitude", "reaches_target",
               "final_bracket", "ok", "failure", "apogee_altitude_m", "impact_downrange_m",
               "max_mach_descent")


def flights_table(result: dict, record: list) -> list[dict]:
    """One row per flight of the search (``record`` from ``size_payload(record=...)``), in the
    order flown."""
    from lhvts.studies.sizing import MACH_AT
    a, b = result["bracket_kg"]
    final = result.get("integrator")
    rows = []
    for batch, (label, masses, r) in enumerate(record):
        mach = r.column(MACH_AT)
        apo, rng, mmax = (r.column(k) for k in ("apogee.altitude_m", "impact.downrange_m",
                                                  "max_mach_descent.value"))
        reasons = dict(r.failure_reasons())
        for i, m in enumerate(masses):
            x = float(mach[i])
            rows.append({
                "integrator": label, "batch": batch, "payload_kg": float(m),
                "mach_at_altitude": x if math.isfinite(x) else None,
                "reaches_target": bool(math.isfinite(x) and x >= result["mach"]),
                "final_bracket": bool(label == final and float(m) in (a, b)),
                "ok": bool(r.ok[i]), "failure": reasons.get(i),
                "apogee_altitude_m": _num(apo[i]), "impact_downrange_m": _num(rng[i]),
                "max_mach_descent": _num(mmax[i])})
    return rows


def _num(x):
    x = float(x)
    return x if math.isfinite(x) else None


def write_csv(rows: list[dict], path: Path) -> Path:
    from lhvts.io.output import atomic_open
    with atomic_open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=CSV_COLUMNS)
        w.writeheader()
        for row in rows:
            w.writerow({k: ("" if row[k] is None else row[k]) for k in CSV_COLUMNS})
    return path


def main(args) -> int:
    from lhvts.commands.common import usable_out_dir
    from lhvts.commands.run import folder_name
    from lhvts.errors import InputError
    from lhvts.input import load_mission
    from lhvts.studies.sizing import size_payload

    mission = load_mission(args.mission, args.overrides,
                           allow_code=getattr(args, "allow_code", False))
    out = Path(args.out) if getattr(args, "out", None) else Path("lhvts-out") / folder_name(mission.name)
    usable_out_dir(out)                          # before any compilation or flight
    record: list = []
    r = size_payload(mission, args.mach, args.altitude_m, record=record)
    r["integrator"] = mission.integrator.method
    rows = flights_table(r, record)
    try:
        written = [write_csv(rows, out / "size_payload.csv")]
        if not getattr(args, "no_plots", False):
            from lhvts.plots import sizing_figure
            written.append(sizing_figure(r, rows, out / "size_payload.png", mission.name))
    except OSError as exc:
        raise InputError(f"cannot write the sizing's files: {exc.strerror or exc}", key="--out",
                         file=str(out)) from None
    if args.json:
        print(json.dumps({k: r[k] for k in ("max_payload_kg", "mach_at_altitude", "altitude_m",
                                              "mach", "evaluations", "engine_s")}, indent=2))
    else:
        print(f"{mission.name}: max payload {r['max_payload_kg']:.2f} kg ({r['payload_path']}) "
              f"reaches Mach {r['mach_at_altitude']:.4f} >= {r['mach']:g} at {r['altitude_m']:g} m "
              f"on re-entry ({r['evaluations']} flights, engine {r['engine_s']:.3f} s)")
        print(f"wrote {len(written)} files to {out}/: " + ", ".join(p.name for p in written))
    return 0
