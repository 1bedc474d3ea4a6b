"""Validation against real flights: the first ten VSB-30 flights, flown at their published
launcher settings and payload masses, compared with the measured apogee and range and with the
operators' nominal predictions.

Source of every number in :data:`FLIGHTS`: A. Garcia et al., "VSB-30 sounding rocket: history
of flight performance", Journal of Aerospace Technology and Management 3(3), 325-330, 2011,
doi:10.5028/jatm.2011.03032211, Tables 2 and 3 (CLA = Alcantara). "Range" there is the distance
of the impact from the launcher; lhvts's is the geodesic distance on the WGS84 ellipsoid from the
launch site to the located impact point.

A flight of the table is the built-in mission of its site (``vsb30-alcantara`` or
``vsb30-esrange``) with three overrides: ``launch.elevation_deg``, ``launch.azimuth_deg`` and
``stage.payload.inert_mass_kg``. ``python -m lhvts.validation`` prints the table as Markdown
(``--json`` for the numbers, ``--update README.md docs/vsb30.md`` writes it into those pages
between their markers, ``--figure PATH`` draws predicted against measured, ``--scatter N`` adds
the Monte Carlo check of :func:`scatter`).

Flights used to fit the built-in data set are listed in :data:`FITTED`; the statistics are given
separately for them and for the held-out flights, since only the held-out ones measure how well
lhvts predicts a flight it has not seen.
"""

from __future__ import annotations

import json
import math
import sys
from dataclasses import dataclass

SOURCE = ("Garcia et al., VSB-30 sounding rocket: history of flight performance, J. Aerosp. "
          "Technol. Manag. 3(3) 325-330, 2011, doi:10.5028/jatm.2011.03032211, Tables 2-3")


@dataclass(frozen=True)
class Flight:
    name: str
    site: str                    # the built-in mission of the launch site
    payload_kg: float
    elevation_deg: float
    azimuth_deg: float
    apogee_nominal_km: float
    apogee_measured_km: float
    range_nominal_km: float
    range_measured_km: float

    def overrides(self) -> dict[str, float]:
        return {"launch.elevation_deg": self.elevation_deg,
                "launch.azimuth_deg": self.azimuth_deg,
                "stage.payload.inert_mass_kg": self.payload_kg}


_CLA, _ESR = "vsb30-alcantara", "vsb30-esrange"
FLIGHTS: tuple[Flight, ...] = (
    Flight("V01", _CLA, 392.0, 84.0, 45.0, 254.0, 236.0, 188.0, 189.0),
    Flight("V02", _ESR, 372.2, 87.7, 350.0, 257.0, 264.4, 75.0, 106.0),
    Flight("V03", _ESR, 407.4, 87.7, 350.0, 248.5, 237.0, 72.3, 74.0),
    Flight("V04", _CLA, 350.9, 83.5, 65.0, 272.0, 250.0, 208.5, 224.7),
    Flight("V05", _ESR, 372.0, 87.9, 350.0, 270.0, 264.4, 74.0, 107.0),
    Flight("V06", _ESR, 367.0, 87.9, 350.0, 270.0, 273.0, 74.0, 78.6),
    Flight("V07", _CLA, 391.25, 85.0, 60.0, 252.7, 242.0, 155.6, 141.0),
    Flight("V08", _ESR, 383.0, 87.9, 352.5, 258.0, 251.8, 72.0, 56.0),
    Flight("V09", _ESR, 393.7, 87.8, 352.3, 256.1, 253.3, 75.9, 104.0),
    Flight("V10", _ESR, 362.1, 87.8, 352.3, 264.0, 264.2, 75.0, 58.3),
)

# The flights whose measured apogee and range were used to fit the built-in VSB-30 data set:
# both motors' thrust scale of vsb30-alcantara and vsb30-esrange (0.97463), fitted on one flight
# per site (examples/campaigns/vsb30-garcia2011.toml; docs/vsb30.md).
FITTED: frozenset[str] = frozenset({"V01", "V08"})


def flight(name: str) -> Flight:
    for f in FLIGHTS:
        if f.name == name:
            return f
    raise KeyError(name)


def impact_range_km(summary: dict) -> float | None:
    """The geodesic distance (WGS84) from the launch site to the impact, km (None: no impact)."""
    from lhvts.core.geodesy import WGS84_F, geodesic_inverse
    from lhvts.core.earth import WGS84_A_M
    site, imp = summary.get("launch_site") or {}, summary.get("impact") or {}
    if imp.get("latitude_deg") is None or site.get("latitude_deg") is None:
        return None
    s, _, _, _ = geodesic_inverse(math.radians(site["latitude_deg"]), math.radians(site["longitude_deg"]),
                                  math.radians(imp["latitude_deg"]), math.radians(imp["longitude_deg"]),
                                  WGS84_A_M, WGS84_F)
    return s / 1e3


def _overrides(overrides) -> dict:
    """``PATH=VALUE`` strings (values read as TOML, as ``--set``) or a mapping -> a dict;
    InputError (exit 2) for a string without ``=``."""
    if hasattr(overrides, "items"):
        return dict(overrides)
    from lhvts.input import parse_override
    return dict(parse_override(o) for o in overrides)


def fly(f: Flight, overrides=()) -> dict:
    """One flight of the table: {apogee_km, range_km} as lhvts flies it (``overrides``: more
    ``PATH=VALUE`` strings or a mapping, applied after the flight's own)."""
    import lhvts
    over = {**f.overrides(), **_overrides(overrides)}
    s = lhvts.simulate(f.site, overrides=over, record=False).summary()
    apogee = (s.get("apogee") or {}).get("altitude_m")
    return {"apogee_km": None if apogee is None else apogee / 1e3, "range_km": impact_range_km(s)}


def _stats(errors: list[float]) -> dict:
    if not errors:
        return {"n": 0, "mean": None, "rms": None, "worst": None}
    return {"n": len(errors), "mean": sum(errors) / len(errors),
            "rms": math.sqrt(sum(e * e for e in errors) / len(errors)),
            "worst": max(errors, key=abs)}


def statistics(rows: list[dict], names) -> dict:
    """Apogee errors in % and range errors in km of lhvts against the measured flights and
    against the operators' nominal, and of the nominal against the measured, over ``names``."""
    sel = [r for r in rows if r["flight"] in names and r["lhvts_apogee_km"] is not None
           and r["lhvts_range_km"] is not None]

    def pct(a, b):
        return 100.0 * (a - b) / b
    return {
        "flights": [r["flight"] for r in sel],
        "apogee_vs_measured_pct": _stats([pct(r["lhvts_apogee_km"], r["measured_apogee_km"]) for r in sel]),
        "apogee_vs_nominal_pct": _stats([pct(r["lhvts_apogee_km"], r["nominal_apogee_km"]) for r in sel]),
        "range_vs_measured_km": _stats([r["lhvts_range_km"] - r["measured_range_km"] for r in sel]),
        "range_vs_nominal_km": _stats([r["lhvts_range_km"] - r["nominal_range_km"] for r in sel]),
        "nominal_apogee_vs_measured_pct": _stats([pct(r["nominal_apogee_km"], r["measured_apogee_km"])
                                                  for r in sel]),
        "nominal_range_vs_measured_km": _stats([r["nominal_range_km"] - r["measured_range_km"]
                                                for r in sel]),
    }


def table(overrides=(), fitted=None) -> dict:
    """Fly the ten flights; rows (per flight: nominal, measured and lhvts apogee and range) and
    statistics over all flights, the fitted ones and the held-out ones."""
    fitted = FITTED if fitted is None else frozenset(fitted)
    rows = []
    for f in FLIGHTS:
        r = fly(f, overrides)
        rows.append({"flight": f.name, "site": f.site, "payload_kg": f.payload_kg,
                     "elevation_deg": f.elevation_deg, "azimuth_deg": f.azimuth_deg,
                     "fitted": f.name in fitted,
                     "nominal_apogee_km": f.apogee_nominal_km, "measured_apogee_km": f.apogee_measured_km,
                     "lhvts_apogee_km": r["apogee_km"],
                     "nominal_range_km": f.range_nominal_km, "measured_range_km": f.range_measured_km,
                     "lhvts_range_km": r["range_km"]})
    names = [f.name for f in FLIGHTS]
    return {"source": SOURCE, "rows": rows,
            "statistics": {"all": statistics(rows, names),
                           "fitted": statistics(rows, [n for n in names if n in fitted]),
                           "held_out": statistics(rows, [n for n in names if n not in fitted])}}


def scatter(names=("V07", "V08"), n: int = 1000, seed: int = 1, overrides=()) -> dict:
    """Where the measured flights fall in the built-in dispersions: a Monte Carlo of ``n``
    flights of each named flight (its site's ``[dispersion]``, at its published settings); per
    flight the percentile of the measured apogee and of the measured range in the predicted
    distributions, and the Mahalanobis distance of the measured (apogee, range) pair from the
    predicted mean with the predicted covariance (the measured impact point is not published,
    only its distance, so the distance is taken in the (apogee, range) plane; inside the 2-sigma
    ellipse of a 2-D Gaussian means a distance below 2, which 86.5 % of the flights should meet)."""
    import numpy as np

    import lhvts
    from lhvts.core.geodesy import WGS84_F, geodesic_inverse_array
    from lhvts.core.earth import WGS84_A_M
    extra = _overrides(overrides)
    out = {}
    for name in names:
        f = flight(name)
        mc = lhvts.montecarlo(f.site, n=n, seed=seed, overrides={**f.overrides(), **extra})
        ok = mc.ok
        apogee = mc.column("apogee.altitude_m")[ok] / 1e3
        lat, lon = mc.impact_points()
        site = lhvts.load_mission(f.site).launch
        s, _, _, _ = geodesic_inverse_array(math.radians(site.latitude_deg),
                                            math.radians(site.longitude_deg),
                                            np.radians(lat), np.radians(lon), WGS84_A_M, WGS84_F)
        rng = s / 1e3
        good = np.isfinite(rng)
        apogee, rng = apogee[good], rng[good]
        X = np.column_stack([apogee, rng])
        d = np.array([f.apogee_measured_km, f.range_measured_km]) - X.mean(axis=0)
        maha = float(math.sqrt(d @ np.linalg.solve(np.cov(X.T), d)))
        out[name] = {"flights": int(X.shape[0]), "seed": seed,
                     "apogee_km": {"p05": float(np.percentile(apogee, 5)), "p50": float(np.median(apogee)),
                                   "p95": float(np.percentile(apogee, 95)), "sigma": float(apogee.std(ddof=1)),
                                   "measured": f.apogee_measured_km,
                                   "measured_percentile": float(100 * np.mean(apogee < f.apogee_measured_km))},
                     "range_km": {"p05": float(np.percentile(rng, 5)), "p50": float(np.median(rng)),
                                  "p95": float(np.percentile(rng, 95)), "sigma": float(rng.std(ddof=1)),
                                  "measured": f.range_measured_km,
                                  "measured_percentile": float(100 * np.mean(rng < f.range_measured_km))},
                     "mahalanobis_apogee_range": maha, "inside_2_sigma": maha < 2.0}
    return out


def _f(x, fmt="{:.1f}"):
    return "-" if x is None else fmt.format(x)


def markdown(t: dict) -> str:
    """The table and its statistics as Markdown (docs/vsb30.md, README)."""
    lines = ["| flight | site | payload kg | elev. deg | az. deg | apogee nominal / measured / lhvts km "
             "| lhvts - measured | range nominal / measured / lhvts km | lhvts - measured | fitted |",
             "|---|---|---:|---:|---:|---|---:|---|---:|---|"]
    for r in t["rows"]:
        da = (None if r["lhvts_apogee_km"] is None else
              100 * (r["lhvts_apogee_km"] - r["measured_apogee_km"]) / r["measured_apogee_km"])
        dr = None if r["lhvts_range_km"] is None else r["lhvts_range_km"] - r["measured_range_km"]
        site = "CLA" if r["site"] == _CLA else "Esrange"
        lines.append(f"| {r['flight']} | {site} | {r['payload_kg']:g} | {r['elevation_deg']:g} | "
                     f"{r['azimuth_deg']:g} | {r['nominal_apogee_km']:g} / {r['measured_apogee_km']:g} / "
                     f"{_f(r['lhvts_apogee_km'])} | {_f(da, '{:+.1f} %')} | {r['nominal_range_km']:g} / "
                     f"{r['measured_range_km']:g} / {_f(r['lhvts_range_km'])} | {_f(dr, '{:+.1f} km')} | "
                     f"{'yes' if r['fitted'] else 'held out'} |")
    lines += ["", "| flights | n | apogee vs measured: mean / RMS / worst | range vs measured: mean / "
              "RMS / worst | apogee vs nominal RMS | range vs nominal RMS |",
              "|---|---:|---|---|---:|---:|"]
    for label, key in (("all", "all"), ("fitted", "fitted"), ("held out", "held_out")):
        s = t["statistics"][key]
        a, r = s["apogee_vs_measured_pct"], s["range_vs_measured_km"]
        if not a["n"]:
            lines.append(f"| {label} | 0 | - | - | - | - |")
            continue
        lines.append(f"| {label} | {a['n']} | {a['mean']:+.1f} / {a['rms']:.1f} / {a['worst']:+.1f} % | "
                     f"{r['mean']:+.1f} / {r['rms']:.1f} / {r['worst']:+.1f} km | "
                     f"{s['apogee_vs_nominal_pct']['rms']:.1f} % | {s['range_vs_nominal_km']['rms']:.1f} km |")
    s = t["statistics"]["all"]
    lines += ["", f"For scale, the operators' nominal predictions against the measured flights: apogee "
              f"RMS {s['nominal_apogee_vs_measured_pct']['rms']:.1f} %, range RMS "
              f"{s['nominal_range_vs_measured_km']['rms']:.1f} km. Source: {t['source']}."]
    return "\n".join(lines) + "\n"


def figure(t: dict, path) -> None:
    """Predicted against measured apogee and range, one point per flight, the 1:1 line."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.6), layout="constrained")
    for ax, q, unit in ((axes[0], "apogee", "km"), (axes[1], "range", "km")):
        for fitted, marker, label in ((False, "o", "held out"), (True, "s", "fitted")):
            rows = [r for r in t["rows"] if r["fitted"] == fitted and r[f"lhvts_{q}_km"] is not None]
            if not rows:
                continue
            x = [r[f"measured_{q}_km"] for r in rows]
            ax.scatter(x, [r[f"lhvts_{q}_km"] for r in rows], marker=marker, label=f"lhvts, {label}")
            for r, xi in zip(rows, x):
                ax.annotate(r["flight"], (xi, r[f"lhvts_{q}_km"]), textcoords="offset points",
                            xytext=(4, 3), fontsize=8)
        ax.scatter([r[f"measured_{q}_km"] for r in t["rows"]], [r[f"nominal_{q}_km"] for r in t["rows"]],
                   marker="x", color="grey", label="operators' nominal")
        vals = [v for r in t["rows"] for v in (r[f"measured_{q}_km"], r[f"nominal_{q}_km"],
                                               r[f"lhvts_{q}_km"]) if v is not None]
        lo, hi = min(vals) * 0.95, max(vals) * 1.05
        ax.plot([lo, hi], [lo, hi], "k--", lw=0.8, label="1:1")
        ax.set_xlim(lo, hi)
        ax.set_ylim(lo, hi)
        ax.set_aspect("equal")
        ax.set_xlabel(f"measured {q} ({unit})")
        ax.set_ylabel(f"predicted {q} ({unit})")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="upper left")
    fig.suptitle("VSB-30 flights V01-V10: predicted against measured (Garcia et al. 2011)")
    fig.savefig(path, dpi=110)
    plt.close(fig)


_MARKERS = ("<!-- validation table -->\n", "<!-- end validation table -->")


def update_page(path, text: str) -> None:
    """Put ``text`` between the page's validation-table markers."""
    import re
    from pathlib import Path
    p = Path(path)
    s = p.read_text(encoding="utf-8")
    pattern = re.escape(_MARKERS[0]) + ".*?" + re.escape(_MARKERS[1])
    if not re.search(pattern, s, flags=re.S):
        raise SystemExit(f"{p}: no validation-table markers")
    p.write_text(re.sub(pattern, lambda m: _MARKERS[0] + text + _MARKERS[1], s, flags=re.S),
                 encoding="utf-8")


def main(argv=None) -> int:
    import argparse
    p = argparse.ArgumentParser(prog="python -m lhvts.validation",
                                description="fly the ten published VSB-30 flights and compare")
    p.add_argument("--json", action="store_true")
    p.add_argument("--figure", metavar="PATH")
    p.add_argument("--set", action="append", default=[], dest="overrides", metavar="PATH=VALUE")
    p.add_argument("--update", nargs="+", metavar="PAGE",
                   help="write the Markdown table between the pages' validation-table markers "
                        "(README.md, docs/vsb30.md)")
    p.add_argument("--scatter", type=int, metavar="N",
                   help="also a Monte Carlo of N flights of V07 and V08: where the measured "
                        "flights fall in the predicted distributions")
    a = p.parse_args(argv)
    from lhvts.errors import LhvtsError
    try:
        t = table(a.overrides)
    except LhvtsError as exc:
        sys.stderr.write(f"lhvts: error: {exc}\n")
        return 2
    if a.scatter:
        t["scatter"] = scatter(n=a.scatter, overrides=a.overrides)
    if a.figure:
        figure(t, a.figure)
    for page in a.update or ():
        update_page(page, markdown(t))
    print(json.dumps(t, indent=2) if a.json else markdown(t), end="" if not a.json else "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
