"""``lhvts atmosphere MODEL ALTITUDE_M... [--json]``: standard-atmosphere properties at geometric
altitudes.

``--json`` prints a list of objects, one per altitude, with ``altitude_m``, ``temperature_K``,
``pressure_Pa``, ``density_kgpm3``, ``speed_of_sound_mps`` (null where the standard does not
define the quantity: speed of sound above 90 km for us1962 and 86 km for us1976, temperature above
the model top, everything below -5 km), ``temperature_kind`` ("kinetic", or "molecular-scale"
for us1962 above 90 km where the temperature given is TM) and ``kinetic_temperature_K``.
Without ``--json``: an aligned text table.
"""

from __future__ import annotations

import json
import math

from lhvts.errors import InputError

_COLUMNS = (
    # key, header, format
    ("altitude_m", "altitude_m", "{:.1f}"),
    ("temperature_K", "temperature_K", "{:.3f}"),
    ("temperature_kind", "kind", "{}"),
    ("pressure_Pa", "pressure_Pa", "{:.5e}"),
    ("density_kgpm3", "density_kgpm3", "{:.5e}"),
    ("speed_of_sound_mps", "speed_of_sound_mps", "{:.2f}"),
)


def _parse_altitude(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise InputError("not a number (geometric altitude in metres expected)",
                         key=f"ALTITUDE_M {text!r}") from None
    if not math.isfinite(value):
        raise InputError("must be a finite number of metres", key=f"ALTITUDE_M {text!r}")
    return value


def _json_value(value):
    if isinstance(value, str):
        return value
    value = float(value)
    return value if math.isfinite(value) else None


def rows(model_name: str, altitude_texts: list[str]) -> list[dict]:
    """One dict per altitude, JSON-ready (None where not defined)."""
    from lhvts.core import atmosphere

    atmosphere.model_code(model_name, key=f"MODEL {model_name!r}")
    altitudes = [_parse_altitude(text) for text in altitude_texts]
    props = atmosphere.properties(model_name, altitudes)
    keys = ("altitude_m", "temperature_K", "pressure_Pa", "density_kgpm3", "speed_of_sound_mps",
            "temperature_kind", "kinetic_temperature_K")
    return [{key: _json_value(props[key][i]) for key in keys} for i in range(len(altitudes))]


def _table(result: list[dict]) -> str:
    cells = [[header for _, header, _ in _COLUMNS]]
    for row in result:
        cells.append(["-" if row[key] is None else fmt.format(row[key]) for key, _, fmt in _COLUMNS])
    widths = [max(len(line[j]) for line in cells) for j in range(len(_COLUMNS))]
    lines = ["  ".join(cell.rjust(width) for cell, width in zip(line, widths)) for line in cells]
    notes = []
    if any(row["temperature_kind"] == "molecular-scale" for row in result):
        notes.append("molecular-scale: temperature is TM (the 1962 standard above 90 km); "
                     "kinetic T = TM M/M0 is in --json as kinetic_temperature_K")
    if any(row["speed_of_sound_mps"] is None for row in result):
        notes.append("-: not defined by the standard at that altitude")
    return "\n".join(lines + notes)


def main(args) -> int:
    result = rows(args.model, list(args.altitudes))
    if args.json:
        print(json.dumps(result, indent=2))
    else:
        print(_table(result))
    return 0
