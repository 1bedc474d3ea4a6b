"""Wind (and temperature, pressure) soundings: a CSV file or the University of Wyoming text
listing of a radiosonde ascent.

CSV: a header row, then one row per level, with ``altitude_m`` and either ``east_mps,
north_mps`` (the air's velocity, toward, as ``[environment.wind]``) or ``speed_mps,
direction_deg`` (meteorological: the direction the wind blows *from*, degrees clockwise from
north), optional ``temperature_K`` and ``pressure_Pa`` (or ``pressure_hPa``). The Wyoming listing
("TEXT:LIST" of weather.uwyo.edu): the header line ``PRES HGHT TEMP DWPT ... DRCT SKNT ...``,
its units line, dashed lines, then fixed-width rows of 7 characters per column (blank where the
sonde did not report); HGHT is geopotential metres, converted to geometric altitude with the
Earth radius 6356766 m of the U.S. Standard Atmosphere (z = r H / (r - H)), SKNT knots, TEMP
degrees Celsius, PRES hPa. Levels without a wind are dropped.

The result, :class:`Sounding`, holds east/north components at strictly increasing geometric
altitudes (a level repeated at the same altitude is an error), interpolated linearly in between
and held constant above the top and below the bottom level (as every lhvts table).
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lhvts.errors import InputError

KNOT_MPS = 1852.0 / 3600.0                      # the international knot
R_GEOPOTENTIAL_M = 6356766.0                    # U.S. Standard Atmosphere 1976, r0


@dataclass(frozen=True)
class Sounding:
    altitude_m: np.ndarray
    east_mps: np.ndarray
    north_mps: np.ndarray
    temperature_K: np.ndarray | None = None
    pressure_Pa: np.ndarray | None = None
    source: str = ""

    def wind_at(self, altitude_m) -> tuple[np.ndarray, np.ndarray]:
        """East and north wind (toward) at altitudes, linear between levels, held at the ends."""
        from lhvts.core.tablepack import interp_1d      # the tables' own rule
        return (interp_1d(self.altitude_m, self.east_mps, altitude_m),
                interp_1d(self.altitude_m, self.north_mps, altitude_m))


def from_speed_direction(speed, direction_deg) -> tuple[np.ndarray, np.ndarray]:
    """Meteorological wind (speed, the direction it blows FROM) -> east, north components of the
    air's velocity (toward): a wind from the west (270 deg) blows toward the east."""
    d = np.radians(np.asarray(direction_deg, dtype=float))
    s = np.asarray(speed, dtype=float)
    return -s * np.sin(d), -s * np.cos(d)


def geometric_altitude(geopotential_m):
    h = np.asarray(geopotential_m, dtype=float)
    return R_GEOPOTENTIAL_M * h / (R_GEOPOTENTIAL_M - h)


def _finish(src, alt, east, north, temp=None, pres=None) -> Sounding:
    alt = np.asarray(alt, dtype=float)
    if alt.size < 1:
        raise InputError("the sounding has no level with a wind", file=src)
    for name, v in (("altitude_m", alt), ("east_mps", east), ("north_mps", north)):
        if not np.all(np.isfinite(v)):
            raise InputError(f"column {name}: not every value is a finite number", file=src)
    d = np.diff(alt)
    if np.any(d <= 0.0):
        i = int(np.argmax(d <= 0.0))
        raise InputError(f"the altitudes must increase strictly: {alt[i]:g} m is followed by "
                         f"{alt[i + 1]:g} m (row {i + 2})", file=src, key="altitude_m")
    return Sounding(alt, np.asarray(east, float), np.asarray(north, float),
                    None if temp is None else np.asarray(temp, float),
                    None if pres is None else np.asarray(pres, float), src)


def _number(text, src, column, row) -> float:
    try:
        v = float(text)
    except (TypeError, ValueError):
        raise InputError(f"row {row}: {text!r} is not a number", file=src, key=column) from None
    if not math.isfinite(v):
        raise InputError(f"row {row}: {text!r} is not finite", file=src, key=column)
    return v


def _read_csv(path: Path, src: str) -> Sounding:
    with path.open(newline="") as fh:
        rows = [r for r in csv.reader(fh) if r and not r[0].lstrip().startswith("#")]
    if not rows:
        raise InputError("the sounding file is empty", file=src)
    head = [h.strip() for h in rows[0]]
    if "altitude_m" not in head:
        raise InputError(f"no altitude_m column (columns: {', '.join(head)})", file=src, key="altitude_m")
    col = {h: [_number(r[i] if i < len(r) else "", src, h, k + 2) for k, r in enumerate(rows[1:])]
           for i, h in enumerate(head) if h}
    if "east_mps" in col and "north_mps" in col:
        if "speed_mps" in col or "direction_deg" in col:
            raise InputError("give east_mps/north_mps or speed_mps/direction_deg, not both", file=src,
                             key="speed_mps")
        east, north = col["east_mps"], col["north_mps"]
    elif "speed_mps" in col and "direction_deg" in col:
        if any(s < 0 for s in col["speed_mps"]):
            raise InputError("a wind speed is negative", file=src, key="speed_mps")
        east, north = from_speed_direction(col["speed_mps"], col["direction_deg"])
    else:
        raise InputError("expected the columns east_mps and north_mps, or speed_mps and "
                         f"direction_deg (columns: {', '.join(head)})", file=src, key="east_mps")
    pres = col.get("pressure_Pa")
    if "pressure_hPa" in col:
        if pres is not None:
            raise InputError("give pressure_Pa or pressure_hPa, not both", file=src, key="pressure_hPa")
        pres = [100.0 * p for p in col["pressure_hPa"]]
    for name, v in (("temperature_K", col.get("temperature_K")), ("pressure", pres)):
        if v is not None and any(x <= 0 for x in v):
            raise InputError(f"{name}: values must be > 0 (kelvin, pascal)", file=src, key=name)
    return _finish(src, col["altitude_m"], east, north, col.get("temperature_K"), pres)


def _read_wyoming(lines: list[str], src: str) -> Sounding:
    i = next(k for k, ln in enumerate(lines) if ln.split()[:2] == ["PRES", "HGHT"])
    names = lines[i].split()
    for need in ("HGHT", "DRCT", "SKNT"):
        if need not in names:
            raise InputError(f"the Wyoming listing has no {need} column", file=src, key=need)
    alt, east, north, temp, pres = [], [], [], [], []
    for k, ln in enumerate(lines[i + 1:], start=i + 2):
        if not ln.strip() or set(ln.strip()) <= {"-"} or ln.split()[0] == "hPa":
            continue
        if not ln[:7].strip().replace(".", "", 1).isdigit():
            break                                # the station information after the table
        cells = {n: ln[7 * j:7 * (j + 1)].strip() for j, n in enumerate(names)}
        if not (cells["HGHT"] and cells["DRCT"] and cells["SKNT"]):
            continue                             # a level without a wind
        z = float(geometric_altitude(_number(cells["HGHT"], src, "HGHT", k)))
        e, n = from_speed_direction(_number(cells["SKNT"], src, "SKNT", k) * KNOT_MPS,
                                    _number(cells["DRCT"], src, "DRCT", k))
        if alt and z <= alt[-1]:
            continue                             # the surface level repeated by the listing
        alt.append(z)
        east.append(float(e))
        north.append(float(n))
        temp.append(_number(cells["TEMP"], src, "TEMP", k) + 273.15 if cells.get("TEMP") else math.nan)
        pres.append(_number(cells["PRES"], src, "PRES", k) * 100.0 if cells.get("PRES") else math.nan)
    t = np.array(temp) if temp and np.all(np.isfinite(temp)) else None
    p = np.array(pres) if pres and np.all(np.isfinite(pres)) else None
    return _finish(src, alt, east, north, t, p)


def read_sounding(path) -> Sounding:
    p = Path(path)
    src = str(p)
    try:
        text = p.read_text(errors="replace")
    except FileNotFoundError:
        raise InputError("no such sounding file", file=src) from None
    except OSError as exc:
        raise InputError(f"cannot read the sounding: {exc.strerror or exc}", file=src) from None
    lines = text.splitlines()
    if any(ln.split()[:2] == ["PRES", "HGHT"] for ln in lines):
        return _read_wyoming(lines, src)
    return _read_csv(p, src)
