"""``[dispersion.wind]``: the wind-profile error of a Monte Carlo study, read and checked.

The sub-table is reserved inside ``[dispersion]`` (it is not a parameter path)::

    [dispersion.wind]
    altitude_m = [0, 1000, 3000, 6000, 10000]
    sigma_mps = [1.5, 2.0, 3.0, 4.0, 5.0]
    correlation_length_m = 2000

Rules: the two arrays have the same length (at least one level), the altitudes are finite and
strictly increasing, every sigma is finite and >= 0, the correlation length is finite and > 0.
A mission without a wind profile disperses still air: the error profile alone is the wind.
"""

from __future__ import annotations

import math

from lhvts.spec import WindDispersion

KEYS = ("altitude_m", "sigma_mps", "correlation_length_m")
SECTION = "dispersion.wind"


def _numbers(v, key, ctx) -> tuple[float, ...]:
    if not isinstance(v, list) or not v:
        raise ctx.err(f"expected a non-empty array of numbers, got {v!r}", key)
    out = []
    for x in v:
        if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x):
            raise ctx.err(f"expected finite numbers, got {x!r}", key)
        out.append(float(x))
    return tuple(out)


def parse_wind_dispersion(d, ctx) -> WindDispersion:
    """The checked ``[dispersion.wind]`` table (``ctx.err`` gives the InputError)."""
    if not isinstance(d, dict):
        raise ctx.err(f"expected a table with {', '.join(KEYS)}, got {d!r}", SECTION)
    unknown = [k for k in d if k not in KEYS]
    if unknown:
        raise ctx.err(f"unknown key '{unknown[0]}' (expected {', '.join(KEYS)})",
                      f"{SECTION}.{unknown[0]}")
    missing = [k for k in KEYS if k not in d]
    if missing:
        raise ctx.err(f"missing key '{missing[0]}' (the wind error needs {', '.join(KEYS)})",
                      f"{SECTION}.{missing[0]}")
    alt = _numbers(d["altitude_m"], f"{SECTION}.altitude_m", ctx)
    sigma = _numbers(d["sigma_mps"], f"{SECTION}.sigma_mps", ctx)
    if len(alt) != len(sigma):
        raise ctx.err(f"has {len(sigma)} values but altitude_m has {len(alt)}: one sigma per "
                      "altitude", f"{SECTION}.sigma_mps")
    for i in range(1, len(alt)):
        if not alt[i] > alt[i - 1]:
            raise ctx.err(f"the altitudes must increase strictly (level {i}: {alt[i]:g} m after "
                          f"{alt[i - 1]:g} m)", f"{SECTION}.altitude_m")
    for i, s in enumerate(sigma):
        if s < 0.0:
            raise ctx.err(f"must be >= 0 (level {i}: {s:g} m/s)", f"{SECTION}.sigma_mps")
    L = d["correlation_length_m"]
    if isinstance(L, bool) or not isinstance(L, (int, float)) or not math.isfinite(L) or L <= 0:
        raise ctx.err(f"must be a finite number > 0 (got {L!r})", f"{SECTION}.correlation_length_m")
    return WindDispersion(alt, sigma, float(L))
