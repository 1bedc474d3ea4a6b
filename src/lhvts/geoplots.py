"""Geographic figures: a ground track on a latitude/longitude grid with the events marked, and the
impact scatter in east/north km about the nominal impact with the dispersion ellipses and the
range-safety polygon.

Like ``plots``, matplotlib is imported only inside the functions (Agg canvas, no pyplot); each
function saves one PNG and returns its path; ``inspect(name, figure)`` (optional) sees the
Figure before it is saved. The 3-D engine will feed these from its histories and Monte Carlo
results; the functions take plain arrays and an ``impact_dispersion`` block
(``studies.impact``), so they do not depend on it.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Callable, Iterable, Mapping, Sequence

import numpy as np

from lhvts import geography as GEO
from lhvts.geography import check_polygon, near_longitude
from lhvts.plots import _Fig

GROUND_TRACK = "ground_track.png"
IMPACT_DISPERSION = "impact_dispersion.png"


def _continuous_lon(lon: np.ndarray) -> np.ndarray:
    """Longitudes made continuous along a line (no jump at +-180 deg)."""
    lon = np.asarray(lon, dtype=float)
    ok = np.isfinite(lon)
    out = lon.copy()
    if ok.any():
        out[ok] = np.degrees(np.unwrap(np.radians(lon[ok])))
    return out


def _polygon_lonlat(polygon, ref_lon: float | None = None, per_edge: int = 16):
    """A closed polygon's (lon, lat) densified along its edges (edges straight in lon/lat between
    the vertices as written, as the probability is computed). ``ref_lon``: the whole polygon
    moved by the whole turns that bring its middle longitude nearest it (the same polygon, drawn
    beside a track), never vertex by vertex."""
    plat, plon = check_polygon(polygon)
    if ref_lon is not None:
        mid = 0.5 * (plon.min() + plon.max())
        plon = plon + (float(near_longitude(mid, ref_lon)) - mid)
    la = np.append(plat, plat[0])
    lo = np.append(plon, plon[0])
    t = np.linspace(0.0, 1.0, per_edge, endpoint=False)
    dla = np.concatenate([la[i] + t * (la[i + 1] - la[i]) for i in range(len(plat))] + [la[:1]])
    dlo = np.concatenate([lo[i] + t * (lo[i + 1] - lo[i]) for i in range(len(plat))] + [lo[:1]])
    return dlo, dla


# where a label may sit about its point: (offset in points, alignment, level), right, left or
# centred, above or below, stacked farther out level by level (with a leader line); the first
# spot inside the axes and clear of the legend, the event markers and the labels already placed
# wins, else the one with the fewest overlaps
_LABEL_LEVELS = 5
_LEVEL_PT = 13.0
_LABEL_SPOTS = tuple((dx, sign * ((3.0 if dx else 8.0) + _LEVEL_PT * level), ha,
                      "bottom" if sign > 0 else "top", level)
                     for level in range(_LABEL_LEVELS)
                     for dx, ha in ((7.0, "left"), (-7.0, "right"), (0.0, "center"))
                     for sign in (1, -1))
_FRAME_PAD_PX = 3.0
_MARKER_PX = 4.0


def _label(ax, xy, text, dx, dy, ha, va, leader: bool):
    return ax.annotate(text, xy, textcoords="offset points", xytext=(dx, dy), ha=ha, va=va,
                       fontsize=8, zorder=6,
                       bbox=dict(boxstyle="square,pad=0.1", fc="white", ec="none", alpha=0.75),
                       arrowprops=dict(arrowstyle="-", lw=0.6, color="0.35") if leader else None)


def _text_extent(a, renderer):
    """The label's text box in display pixels (an Annotation's own extent includes its leader
    line, which ends on the point)."""
    from matplotlib.text import Text
    a.update_positions(renderer)
    return Text.get_window_extent(a, renderer)


def place_labels(fig, ax, points: Sequence[tuple[float, float, str]]) -> list:
    """Label each (x, y, text) point inside the axes' frame (so never over the title or out of
    the figure), clear of the legend and of each other where a spot allows; a label that fits
    no spot is moved inside the frame with a leader line. Call once the layout and limits are
    final (after ``_Fig.finish``): the spots are measured with the figure's renderer."""
    renderer = fig.canvas.get_renderer()
    ax.apply_aspect()
    frame = ax.get_window_extent(renderer).padded(-_FRAME_PAD_PX)
    leg = ax.get_legend()
    taken = [leg.get_window_extent(renderer)] if leg is not None else []
    from matplotlib.transforms import Bbox
    px_per_pt = fig.dpi / 72.0
    for x, y, _ in points:
        px, py = ax.transData.transform((x, y))
        taken.append(Bbox.from_extents(px - _MARKER_PX, py - _MARKER_PX, px + _MARKER_PX,
                                       py + _MARKER_PX))
    out = []
    for x, y, text in points:
        best = None
        for dx, dy, ha, va, level in _LABEL_SPOTS:
            a = _label(ax, (x, y), text, dx, dy, ha, va, level > 0)
            bb = _text_extent(a, renderer)
            inside = (bb.x0 >= frame.x0 and bb.x1 <= frame.x1 and bb.y0 >= frame.y0
                      and bb.y1 <= frame.y1)
            score = (not inside, sum(bb.overlaps(t) for t in taken))
            if best is None or score < best[0]:
                if best is not None:
                    best[1].remove()
                best = (score, a, bb)
            else:
                a.remove()
            if score == (False, 0):
                break
        score, a, bb = best
        if score[0]:                                   # no spot inside: move it in
            sx = max(frame.x0 - bb.x0, 0.0) + min(frame.x1 - bb.x1, 0.0)
            sy = max(frame.y0 - bb.y0, 0.0) + min(frame.y1 - bb.y1, 0.0)
            ox, oy = a.xyann
            a.remove()
            a = _label(ax, (x, y), text, ox + sx / px_per_pt, oy + sy / px_per_pt,
                       a.get_ha(), a.get_va(), True)
            bb = _text_extent(a, renderer)
        taken.append(bb)
        out.append(a)
    return out


def ground_track(path, lat_deg, lon_deg, alt_m=None, events: Iterable[Mapping] = (),
                 title: str = "ground track", polygon: Sequence | None = None,
                 inspect: Callable | None = None, polygon_name: str | None = None) -> Path:
    """The sub-vehicle track on a longitude/latitude grid, coloured by altitude when given; the
    launch point, the events (``latitude_deg``, ``longitude_deg``, ``name``) marked and
    labelled inside the frame (``place_labels``); an optional range-safety polygon. The axes'
    aspect is 1 / cos(mid-latitude of what is drawn): a degree of longitude is drawn
    cos(latitude) as long as a degree of latitude, so distances and headings look true there."""
    lat = np.asarray(lat_deg, dtype=float)
    lon = _continuous_lon(lon_deg)
    ok = np.isfinite(lat) & np.isfinite(lon)
    f = _Fig(title, "longitude [deg]", "latitude [deg]")
    ax = f.ax
    if alt_m is not None and ok.sum() >= 2:
        from matplotlib.collections import LineCollection
        alt = np.asarray(alt_m, dtype=float)[ok] / 1e3
        pts = np.column_stack([lon[ok], lat[ok]])
        lc = LineCollection(np.stack([pts[:-1], pts[1:]], axis=1), cmap="viridis", linewidths=2.0)
        lc.set_array(0.5 * (alt[:-1] + alt[1:]))
        ax.add_collection(lc)
        f.fig.colorbar(lc, ax=ax, label="altitude [km]", pad=0.02)
        ax.plot([], [], color=lc.cmap(0.6), lw=2.0, label="track (colour: altitude)")
    else:
        ax.plot(lon[ok], lat[ok], color="tab:blue", lw=2.0, label="track")
    if ok.any():
        i0 = np.argmax(ok)
        ax.plot(lon[i0], lat[i0], marker="^", color="k", ms=8, ls="none", label="launch")
    ref = float(lon[ok][0]) if ok.any() else 0.0
    labels, lats = [], list(lat[ok])
    for k, ev in enumerate(events):
        la, lo = ev.get("latitude_deg"), ev.get("longitude_deg")
        if la is None or lo is None or not (math.isfinite(la) and math.isfinite(lo)):
            continue
        lo = float(near_longitude(lo, ref))
        ax.plot(lo, la, marker="o", color="tab:red", ms=5, ls="none",
                label="events" if not labels else None)
        labels.append((lo, float(la), str(ev.get("name", f"event {k + 1}"))))
        lats.append(float(la))
    if polygon is not None:
        plo, pla = _polygon_lonlat(polygon, ref)
        ax.plot(plo, pla, color="tab:red", lw=1.5, ls="--", label=polygon_name or "range-safety area")
        lats += list(pla)
    ax.margins(0.08)
    ax.autoscale_view()
    mid_lat = 0.5 * (min(lats) + max(lats)) if lats else 0.0
    ax.set_aspect(1.0 / max(math.cos(math.radians(mid_lat)), 0.05), adjustable="datalim")
    f.finish()
    place_labels(f.fig, ax, labels)
    if inspect:
        inspect(Path(path).name, f.fig)
    return f.save(Path(path))


def impact_dispersion(path, lat_deg, lon_deg, dispersion: Mapping, polygon: Sequence | None = None,
                      title: str = "impact dispersion", inspect: Callable | None = None,
                      polygon_name: str | None = None) -> Path:
    """Impact points in east/north km about the nominal impact (the azimuthal equidistant
    coordinates of ``lhvts.geography``), the nominal, the mean, the 1-2-3 sigma ellipses (dashed)
    and the 50/90/99 % containment ellipses (solid) of ``dispersion``, the range-safety polygon,
    and the probability of landing outside it with its interval in a note."""
    nom = dispersion["nominal"]
    lat0, lon0 = nom["latitude_deg"], nom["longitude_deg"]
    east, north = GEO.sample_km(lat_deg, lon_deg, lat0, lon0)
    f = _Fig(title, "east of the nominal impact [km]", "north of the nominal impact [km]")
    ax = f.ax
    ax.plot(east, north, ".", ms=2.5, color="0.45", alpha=0.6, label=f"impacts ({len(east)})")
    ax.plot(0.0, 0.0, marker="x", color="k", ms=9, mew=2, ls="none", label="nominal impact")
    if dispersion.get("mean_km"):
        m = dispersion["mean_km"]
        ax.plot(m["east"], m["north"], marker="+", color="tab:blue", ms=10, mew=2, ls="none",
                label="mean")
    cov = GEO.covariance_matrix(dispersion)
    ell = dispersion.get("ellipses")
    if cov is not None and ell:
        colours = ("tab:blue", "tab:orange", "tab:purple")
        for e, c in zip(ell["sigma"], colours):
            x, y = GEO.ellipse_outline_km((e["center_east_km"], e["center_north_km"]), cov,
                                         e["mahalanobis_radius"], 181)
            ax.plot(x, y, ls="--", lw=1.3, color=c,
                    label=f"{e['label']} ({100 * e['fraction_inside']:.1f} % inside, "
                          f"Gaussian {100 * e['expected_fraction_gaussian']:.1f} %)")
        for e, c in zip(ell["containment"], colours):
            x, y = GEO.ellipse_outline_km((e["center_east_km"], e["center_north_km"]), cov,
                                         e["mahalanobis_radius"], 181)
            ax.plot(x, y, ls="-", lw=1.6, color=c, label=f"{e['label']} containment")
    notes = []
    if not (cov is not None and ell):
        notes.append("no ellipse: " + dispersion.get("reasons", {}).get("ellipses", "not computed"))
    if polygon is not None:
        plo, pla = _polygon_lonlat(polygon)
        pe, pn = GEO.east_north_km(pla, plo, lat0, lon0)
        ax.plot(pe, pn, color="tab:red", lw=1.8, label=polygon_name or "range-safety area")
        pr = dispersion.get("probability_outside_polygon")
        if pr:
            lo, hi = pr["interval"]
            notes.append(f"P(outside {polygon_name or 'the range-safety area'}) = "
                         f"{pr['value']:.4f} ({pr['outside']} of {pr['impacts']}); "
                         f"{100 * pr['confidence_level']:.0f} % Clopper-Pearson interval "
                         f"[{lo:.4f}, {hi:.4f}]")
    if notes:                                   # one text block: notes drawn apart overlap
        f.note("\n".join(notes))
    ax.set_aspect("equal", adjustable="datalim")
    f.finish()
    leg = ax.get_legend()
    if leg is not None:
        leg.set_loc("upper left")
        leg.set_bbox_to_anchor((1.01, 1.0))
        for t in leg.get_texts():
            t.set_fontsize(7)
        f.fig.set_size_inches(10.5, 5.5)
        f.fig.tight_layout(rect=(0, 0.01 + 0.03 * len(notes), 1, 1))
    if inspect:
        inspect(Path(path).name, f.fig)
    return f.save(Path(path))


__all__ = ["ground_track", "impact_dispersion", "GROUND_TRACK", "IMPACT_DISPERSION"]
