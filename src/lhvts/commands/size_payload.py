"""``lhvts size-payload [MISSION] --mach 6.8 --altitude-m 30000 [--json]``: the heaviest payload
(the last stage's inert mass) for which the vehicle still reaches the Mach number when it
descends through the altitude on re-entry (``lhvts.studies.sizing``).

``--json`` prints ``{"max_payload_kg", "mach_at_altitude", "altitude_m", "mach", "evaluations",
"engine_s"}``: the payload (to 0.01 kg, on the reaching side), the Mach number at the altitude
with that payload, the targets, the flights flown and the engine's wall time.
"""

from __future__ import annotations

import json


def main(args) -> int:
    from lhvts.io.mission import load_mission
    from lhvts.studies.sizing import size_payload

    mission = load_mission(args.mission, args.overrides)
    r = size_payload(mission, args.mach, args.altitude_m)
    if args.json:
        print(json.dumps({k: r[k] for k in ("max_payload_kg", "mach_at_altitude", "altitude_m",
                                              "mach", "evaluations", "engine_s")}, indent=2))
    else:
        print(f"{mission.name}: max payload {r['max_payload_kg']:.2f} kg ({r['payload_path']}) "
              f"reaches Mach {r['mach_at_altitude']:.4f} >= {r['mach']:g} at {r['altitude_m']:g} m "
              f"on re-entry ({r['evaluations']} flights, engine {r['engine_s']:.3f} s)")
    return 0
