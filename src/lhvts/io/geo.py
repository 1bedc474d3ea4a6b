"""Geographic exports: GeoJSON (RFC 7946, written by hand) and KML (simplekml) of a ground
track, event points, impact points, dispersion ellipses and a range-safety polygon.

Build the features with ``track_features`` / ``impact_features`` and write them with
``write_geojson`` / ``write_kml`` (atomic writes, like every file lhvts writes). Positions are
(longitude, latitude, altitude) in degrees and metres above the WGS84 ellipsoid (RFC 7946
section 3.1.1: longitude first; altitude third and optional). Polygons are closed rings with
the exterior counter-clockwise (RFC 7946 section 3.1.6, the right-hand rule). A ground track that
crosses the antimeridian is cut there into a MultiLineString (RFC 7946 section 3.1.9); polygons
are not cut: an ellipse's longitudes are made continuous and may leave [-180, 180] near the
antimeridian, and the range-safety polygon is written with exactly the vertices it was given and
tested with (``lhvts.geography``: one across the antimeridian is written with longitudes beyond
180, a polar cap closes along the pole's latitude). KML writes the same features (altitudes absolute); simplekml
is imported only when a KML file is written.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable, Mapping, Sequence

import numpy as np

from lhvts import geography as GEO
from lhvts.geography import check_polygon, near_longitude, ring_vertices, signed_area
from lhvts.io.output import atomic_open, dumps, jsonable, when_text

STYLES = {   # KML colours (aabbggrr) and widths per feature style
    "track": ("ff0000ff", 2.5), "event": ("ff00ffff", 1.0), "impact": ("ff00aaff", 0.6),
    "nominal": ("ffffffff", 1.2), "ellipse": ("ffff7f00", 2.0), "polygon": ("ff0000ff", 2.5),
}


@dataclass(frozen=True)
class GeoFeature:
    """One feature: ``geometry`` Point, MultiPoint, LineString, MultiLineString or Polygon;
    ``coords`` a list of (lon, lat[, alt]) positions (for MultiLineString a list of such lists;
    for Polygon the closed exterior ring); ``style`` one of STYLES."""

    geometry: str
    coords: list
    name: str
    style: str
    properties: dict = field(default_factory=dict)


def _pos(lon, lat, alt=None) -> tuple:
    if alt is None or not math.isfinite(float(alt)):
        return (float(lon), float(lat))
    return (float(lon), float(lat), float(alt))


def _finite(*arrays) -> np.ndarray:
    ok = np.ones(len(arrays[0]), dtype=bool)
    for a in arrays:
        ok &= np.isfinite(a)
    return ok


def _cut_antimeridian(pts: list[tuple]) -> list[list[tuple]]:
    """Split a line of (lon, lat[, alt]) positions where it crosses longitude +-180 deg (a step of
    more than 180 deg in longitude), interpolating the crossing on both sides."""
    parts, cur = [], [pts[0]]
    for p, q in zip(pts[:-1], pts[1:]):
        d = q[0] - p[0]
        if abs(d) > 180.0:
            edge = 180.0 if d < 0 else -180.0            # p's side of the antimeridian
            q_unwrapped = q[0] + (360.0 if d < 0 else -360.0)
            t = (edge - p[0]) / (q_unwrapped - p[0])
            mid = [p[i] + t * (q[i] - p[i]) for i in range(1, len(p))]
            cur.append((edge, *mid))
            parts.append(cur)
            cur = [(-edge, *mid)]
        cur.append(q)
    parts.append(cur)
    return [c for c in parts if len(c) >= 2]


def _ring(lon, lat, continuous: bool = True) -> list[tuple]:
    """A closed, counter-clockwise ring of positions from vertex arrays (closing optional; a
    clockwise ring reversed). ``continuous``: longitudes made continuous across the
    antimeridian (a ring lhvts drew itself, such as an ellipse); otherwise the vertices exactly
    as given (a range-safety polygon: the polygon that was tested)."""
    lat, lon = ring_vertices(lat, lon)
    if continuous:
        lon = near_longitude(lon, lon[0])
    if signed_area(lat, lon) < 0:
        lon, lat = lon[::-1], lat[::-1]
    pts = [_pos(x, y) for x, y in zip(lon, lat)]
    return pts + [pts[0]]


def track_features(lat_deg, lon_deg, alt_m=None, events: Iterable[Mapping] = (),
                   name: str = "ground track", properties: Mapping | None = None) -> list[GeoFeature]:
    """The ground track (LineString with altitudes; non-finite samples dropped; cut at the
    antimeridian) and one Point per event. ``events``: mappings with ``latitude_deg``,
    ``longitude_deg``, optional ``altitude_m`` and ``name``; every other key becomes a property."""
    lat = np.asarray(lat_deg, dtype=float)
    lon = np.asarray(lon_deg, dtype=float)
    alt = np.full(lat.shape, np.nan) if alt_m is None else np.asarray(alt_m, dtype=float)
    if not (lat.shape == lon.shape == alt.shape) or lat.ndim != 1:
        raise ValueError("track latitude, longitude and altitude must be 1-D arrays of one length")
    ok = _finite(lat, lon)
    pts = [_pos(x, y, z) for x, y, z in zip(lon[ok], lat[ok], alt[ok])]
    out = []
    props = {"samples": len(pts), **(dict(properties) if properties else {})}
    if len(pts) >= 2:
        parts = _cut_antimeridian(pts)
        if len(parts) == 1:
            out.append(GeoFeature("LineString", parts[0], name, "track", props))
        else:
            out.append(GeoFeature("MultiLineString", parts, name, "track", props))
    for i, ev in enumerate(events):
        ev = dict(ev)
        la, lo = ev.pop("latitude_deg"), ev.pop("longitude_deg")
        if la is None or lo is None or not (math.isfinite(la) and math.isfinite(lo)):
            continue
        al = ev.pop("altitude_m", None)
        nm = str(ev.pop("name", f"event {i + 1}"))
        out.append(GeoFeature("Point", [_pos(lo, la, al)], nm, "event", {"altitude_m": al, **ev}))
    return out


def polygon_feature(polygon: Sequence, name: str | None = None,
                    properties: Mapping | None = None) -> GeoFeature:
    """The range-safety polygon ([(lat, lon), ...]) as a closed counter-clockwise Polygon of its
    vertices as given (``lhvts.geography``: what the probability of landing outside tests)."""
    plat, plon = check_polygon(polygon)
    return GeoFeature("Polygon", _ring(plon, plat, continuous=False), name or "range-safety area", "polygon",
                      dict(properties or {}))


def launch_feature(site: Mapping) -> GeoFeature:
    """The launch site (``latitude_deg``, ``longitude_deg``, optional ``altitude_m`` and other
    keys as properties) as a Point."""
    return GeoFeature("Point", [_pos(site["longitude_deg"], site["latitude_deg"],
                                     site.get("altitude_m"))], "launch site", "nominal",
                      {k: v for k, v in site.items() if k not in ("latitude_deg", "longitude_deg")})


NO_HISTORY_NOTE = ("no history recorded (a summary-only flight): the ground track line is left "
                   "out; the events, the impact and the range-safety area are written")


NOTE = "note"       # the event log's entries that note something (no state of their own)


def trajectory_features(traj, events: Iterable[Mapping] | None = None, range_safety=None,
                        notes: list | None = None) -> list[GeoFeature]:
    """A flight's features: the ground track from the history's ``latitude_deg``,
    ``longitude_deg`` and ``altitude_m`` (left out, with a sentence in ``notes``, for a
    summary-only flight, which has no history), the launch site (the summary's
    ``launch_site``, when it has one), one Point per event log entry (``events``: default
    ``traj.events``; named by its ``event``; its other keys as properties), the impact (the
    summary's ``impact``, in place of the log's ``impact`` entry) and the range-safety polygon
    (a ``spec.RangeSafety``, or None)."""
    summary = traj.summary()
    lat = np.asarray(traj["latitude_deg"], dtype=float)
    lon = np.asarray(traj["longitude_deg"], dtype=float)
    alt = np.asarray(traj["altitude_m"], dtype=float)
    if lat.size == 0 and notes is not None:
        notes.append(NO_HISTORY_NOTE)
    impact = summary.get("impact") or {}
    has_impact = impact.get("latitude_deg") is not None and impact.get("longitude_deg") is not None
    points = []
    for e in (traj.events if events is None else events):
        e = dict(e)
        name = str(e.pop("event", "event"))
        if (name == "impact" and has_impact) or name == NOTE:   # a note is no place
            continue
        if "when" in e:                  # a mission file's own event: what it fired on and did
            do = e.get("do", [])
            name += (f": {when_text(e['when'], e.get('after'))} -> "
                     + ", ".join([do] if isinstance(do, str) else map(str, do)))
        points.append({"name": name, "latitude_deg": e.pop("latitude_deg", None),
                       "longitude_deg": e.pop("longitude_deg", None), **e})
    out = track_features(lat, lon, alt, points, name=f"{traj.mission_name} ground track")
    site = summary.get("launch_site")
    if isinstance(site, Mapping) and site.get("latitude_deg") is not None:
        out.append(launch_feature(site))
    if has_impact:
        props = {k: v for k, v in impact.items() if k not in ("latitude_deg", "longitude_deg")}
        out.append(GeoFeature("Point", [_pos(impact["longitude_deg"], impact["latitude_deg"])],
                              "impact", "impact", props))
    if range_safety is not None:
        out.append(polygon_feature(range_safety.polygon, range_safety.label))
    return out


def impact_features(lat_deg, lon_deg, nominal: tuple[float, float] | None = None,
                    dispersion: Mapping | None = None, polygon: Sequence | None = None,
                    outline_points: int = 73, polygon_name: str | None = None) -> list[GeoFeature]:
    """Impact points (one MultiPoint), the nominal impact (Point), the dispersion ellipses of an
    ``impact_dispersion`` block (Polygons sampled at ``outline_points``, converted back from
    east/north km about the nominal by the geodesic direct problem) and the range-safety polygon
    ([(lat, lon), ...], named ``polygon_name``, with the probability of landing outside as
    properties when known)."""
    lat = np.asarray(lat_deg, dtype=float)
    lon = np.asarray(lon_deg, dtype=float)
    if lat.shape != lon.shape or lat.ndim != 1:
        raise ValueError("impact latitudes and longitudes must be 1-D arrays of one length")
    ok = _finite(lat, lon)
    out = [GeoFeature("MultiPoint", [_pos(x, y) for x, y in zip(lon[ok], lat[ok])],
                      "impact points", "impact", {"count": int(ok.sum())})]
    if nominal is not None:
        out.append(GeoFeature("Point", [_pos(nominal[1], nominal[0])], "nominal impact", "nominal",
                              {}))
    cov = GEO.covariance_matrix(dispersion) if dispersion else None
    ell = (dispersion or {}).get("ellipses")
    if cov is not None and ell and nominal is not None:
        for e in [*ell["sigma"], *ell["containment"]]:
            ex, ny = GEO.ellipse_outline_km((e["center_east_km"], e["center_north_km"]), cov,
                                           e["mahalanobis_radius"], outline_points)
            la, lo = GEO.latlon_of_east_north_km(ex, ny, nominal[0], nominal[1])
            props = {k: e[k] for k in ("kind", "mahalanobis_radius", "semi_major_km",
                                       "semi_minor_km", "orientation_deg_from_north",
                                       "expected_fraction_gaussian", "fraction_inside")}
            out.append(GeoFeature("Polygon", _ring(lo, la), f"ellipse {e['label']}", "ellipse", props))
    if polygon is not None:
        props = {}
        pr = (dispersion or {}).get("probability_outside_polygon")
        if pr:
            props = {"probability_outside": pr["value"], "interval": pr["interval"],
                     "confidence_level": pr["confidence_level"], "impacts": pr["impacts"]}
        out.append(polygon_feature(polygon, polygon_name, props))
    return out


# ---------------------------------------------------------------------------------------------
# GeoJSON

def to_geojson(features: Iterable[GeoFeature]) -> dict:
    """An RFC 7946 FeatureCollection (a plain dict)."""
    feats = []
    for f in features:
        if f.geometry == "Point":
            coords: Any = list(f.coords[0])
        elif f.geometry == "Polygon":
            coords = [[list(p) for p in f.coords]]
        elif f.geometry == "MultiLineString":
            coords = [[list(p) for p in part] for part in f.coords]
        else:
            coords = [list(p) for p in f.coords]
        feats.append({"type": "Feature", "geometry": {"type": f.geometry, "coordinates": coords},
                      "properties": jsonable({"name": f.name, "style": f.style, **f.properties})})
    return {"type": "FeatureCollection", "features": feats}


def write_geojson(path: str | os.PathLike, features: Iterable[GeoFeature]) -> Path:
    path = Path(path)
    with atomic_open(path) as fh:
        fh.write(dumps(to_geojson(features), indent=None) + "\n")
    return path


# ---------------------------------------------------------------------------------------------
# KML

def _kml_coords(pts) -> list[tuple]:
    return [p if len(p) == 3 else (p[0], p[1], 0.0) for p in pts]


def to_kml(features: Iterable[GeoFeature], name: str = "lhvts") -> str:
    """The features as a KML document (simplekml): the track and events with absolute
    altitudes, points and polygons on the ground."""
    import simplekml

    kml = simplekml.Kml(name=name)

    def describe(obj, f):
        if f.properties:
            obj.description = "\n".join(f"{k}: {v}" for k, v in jsonable(f.properties).items())

    for f in features:
        colour, width = STYLES.get(f.style, ("ffffffff", 1.0))
        if f.geometry in ("LineString", "MultiLineString"):
            parts = f.coords if f.geometry == "MultiLineString" else [f.coords]
            target = kml if len(parts) == 1 else kml.newmultigeometry(name=f.name)
            for part in parts:
                ls = target.newlinestring(name=f.name, coords=_kml_coords(part))
                ls.altitudemode = simplekml.AltitudeMode.absolute
                ls.style.linestyle.color = colour
                ls.style.linestyle.width = width
            describe(target if len(parts) > 1 else ls, f)
        elif f.geometry == "Point":
            p = kml.newpoint(name=f.name, coords=_kml_coords(f.coords))
            if len(f.coords[0]) == 3:
                p.altitudemode = simplekml.AltitudeMode.absolute
            p.style.iconstyle.color = colour
            p.style.iconstyle.scale = width
            describe(p, f)
        elif f.geometry == "MultiPoint":
            mg = kml.newmultigeometry(name=f.name)
            for c in f.coords:
                mg.newpoint(coords=_kml_coords([c]))
            mg.style.iconstyle.color = colour
            mg.style.iconstyle.scale = width
            describe(mg, f)
        elif f.geometry == "Polygon":
            pol = kml.newpolygon(name=f.name, outerboundaryis=_kml_coords(f.coords))
            pol.style.linestyle.color = colour
            pol.style.linestyle.width = width
            pol.style.polystyle.fill = 0
            describe(pol, f)
        else:
            raise ValueError(f"unknown geometry {f.geometry!r}")
    return kml.kml()


def write_kml(path: str | os.PathLike, features: Iterable[GeoFeature], name: str = "lhvts") -> Path:
    path = Path(path)
    text = to_kml(list(features), name)
    with atomic_open(path) as fh:
        fh.write(text)
    return path


__all__ = ["GeoFeature", "track_features", "trajectory_features", "impact_features",
           "polygon_feature", "launch_feature", "NO_HISTORY_NOTE", "to_geojson", "write_geojson",
           "to_kml", "write_kml", "STYLES"]
