"""Range-safety polygons on latitude/longitude: what a polygon is, which are refused, and which
points lie inside. Pure numpy; the input layer (``lhvts.input``), the studies
(``studies.impact``), the exports (``io.geo``) and the figures (``geoplots``) all take their
polygon rules from here, so a polygon means one thing everywhere.

A polygon is its vertices as written (docs/geodesy.md, "Range-safety polygons"):

- **Edges are straight in longitude/latitude** (RFC 7946 section 3.1.1), between the vertices
  exactly as given: no vertex is moved by a whole turn. The ring closes itself; a last vertex
  repeating the first (as GeoJSON writes it) and vertices repeating their predecessor are
  dropped (the same polygon).
- **Either ring orientation** is accepted: in the longitude/latitude plane a simple ring bounds
  one region whichever way it turns (RFC 7946 section 3.1.6 asks parsers not to refuse a
  clockwise ring). The exports write it counter-clockwise (the same vertices, reversed).
- **Across the antimeridian** a polygon is written with longitudes beyond +-180 (for example
  170 .. 190, longitudes may be anywhere in [-360, 360]); it may span at most 360 deg of
  longitude. A point's longitude is compared in the polygon's own range: it is shifted by whole
  turns into [w, w + 360) where w is the polygon's westernmost longitude (an impact at -175 is
  tested as 185 against a polygon written 170 .. 190).
- **Around a pole** a polygon is written as GeoJSON writes one (Antarctica in Natural Earth): the
  ring runs through 360 deg of longitude and is closed along the pole's own latitude, for the
  cap north of 65 N latitudes [65, 65, 65, 90, 90] and longitudes [-180, 0, 180, 180, -180].
  A pole is a line (latitude 90 at every longitude) in these coordinates, so a single vertex at
  a pole, with both its neighbours off it, is refused: the polygon's shape would depend on the
  longitude written for the pole, which has none.
- **Self-intersecting** rings (a bow-tie, an edge touching another) are refused: they have no
  single inside.

The inside is the even-odd (ray-casting) test in that plane; points on an edge may go either
way.
"""

from __future__ import annotations

import math

import numpy as np

MIN_VERTICES = 3
MAX_SPAN_DEG = 360.0
LAT_KEY, LON_KEY = "latitude_deg", "longitude_deg"


def near_longitude(lon_deg, ref_deg: float):
    """Longitudes (deg) shifted by whole turns to within 180 deg of ``ref_deg`` (unchanged,
    bit for bit, when they already are). For points and lines, never for a polygon's vertices."""
    lon = np.asarray(lon_deg, dtype=float)
    return lon - 360.0 * np.round((lon - ref_deg) / 360.0)


def ring_vertices(lat_deg, lon_deg) -> tuple[np.ndarray, np.ndarray]:
    """The ring's distinct consecutive vertices: a closing repeat of the first and any vertex
    equal to its predecessor dropped (the polygon is unchanged)."""
    lat = np.asarray(lat_deg, dtype=float).ravel()
    lon = np.asarray(lon_deg, dtype=float).ravel()
    if lat.size == 0:
        return lat, lon
    keep = np.ones(lat.size, dtype=bool)
    keep[1:] = (lat[1:] != lat[:-1]) | (lon[1:] != lon[:-1])
    lat, lon = lat[keep], lon[keep]
    if lat.size > 1 and lat[0] == lat[-1] and lon[0] == lon[-1]:
        lat, lon = lat[:-1], lon[:-1]
    return lat, lon


def signed_area(lat_deg, lon_deg) -> float:
    """Shoelace area (deg^2) of the ring in the longitude/latitude plane: > 0 counter-clockwise
    (longitude east to the right, latitude up)."""
    x, y = np.asarray(lon_deg, dtype=float), np.asarray(lat_deg, dtype=float)
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def _orient(ax, ay, bx, by, cx, cy):
    return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)


def _on_segment(ax, ay, bx, by, cx, cy):
    """c (collinear with a-b) within the bounding box of a-b."""
    return ((np.minimum(ax, bx) <= cx) & (cx <= np.maximum(ax, bx))
            & (np.minimum(ay, by) <= cy) & (cy <= np.maximum(ay, by)))


def crossing_edges(lat_deg, lon_deg) -> tuple[int, int] | None:
    """The first pair (i, j) of non-adjacent edges that cross or touch (edge i runs from vertex i
    to vertex i + 1, the last back to vertex 0), or None for a simple ring."""
    x, y = np.asarray(lon_deg, dtype=float), np.asarray(lat_deg, dtype=float)
    n = x.size
    x2, y2 = np.roll(x, -1), np.roll(y, -1)
    for i in range(n - 2):
        j = np.arange(i + 2, n if i > 0 else n - 1)      # edge 0 and edge n-1 share vertex 0
        if j.size == 0:
            continue
        ax, ay, bx, by = x[i], y[i], x2[i], y2[i]
        cx, cy, dx, dy = x[j], y[j], x2[j], y2[j]
        o1, o2 = _orient(ax, ay, bx, by, cx, cy), _orient(ax, ay, bx, by, dx, dy)
        o3, o4 = _orient(cx, cy, dx, dy, ax, ay), _orient(cx, cy, dx, dy, bx, by)
        proper = (o1 * o2 < 0) & (o3 * o4 < 0)
        touch = (((o1 == 0) & _on_segment(ax, ay, bx, by, cx, cy))
                 | ((o2 == 0) & _on_segment(ax, ay, bx, by, dx, dy))
                 | ((o3 == 0) & _on_segment(cx, cy, dx, dy, ax, ay))
                 | ((o4 == 0) & _on_segment(cx, cy, dx, dy, bx, by)))
        hit = np.flatnonzero(proper | touch)
        if hit.size:
            return i, int(j[hit[0]])
    return None


def polygon_problem(lat_deg, lon_deg) -> tuple[str, str] | None:
    """Why the ring of finite, in-range vertices is not a polygon, as (the coordinate key to
    name, ``LAT_KEY`` or ``LON_KEY``; the reason), or None when it is one."""
    lat, lon = ring_vertices(lat_deg, lon_deg)
    if len(np.unique(np.column_stack([lat, lon]), axis=0)) < MIN_VERTICES:
        return LAT_KEY, (f"a polygon needs at least {MIN_VERTICES} distinct vertices "
                         f"(got {len(np.unique(np.column_stack([lat, lon]), axis=0))})")
    span = float(np.ptp(lon))
    if span > MAX_SPAN_DEG:
        return LON_KEY, (f"the vertices span {span:g} deg of longitude ({lon.min():g} to "
                         f"{lon.max():g}): a polygon spans at most 360 deg (edges are straight in "
                         "longitude as written; across the antimeridian write e.g. 170 .. 190)")
    n = lat.size
    for k in range(n):
        if abs(lat[k]) == 90.0 and lat[k - 1] != lat[k] and lat[(k + 1) % n] != lat[k]:
            pole = "north" if lat[k] > 0 else "south"
            return LAT_KEY, (f"vertex {k} is at the {pole} pole alone: in longitude/latitude a "
                             "pole is a line, not a point, so the shape would depend on the "
                             "longitude written for it; a polygon around the pole runs through "
                             "360 deg of longitude and closes along the pole's latitude, e.g. "
                             "latitude_deg = [65, 65, 65, 90, 90], longitude_deg = "
                             "[-180, 0, 180, 180, -180] for the cap north of 65 N")
    pair = crossing_edges(lat, lon)
    if pair is not None:
        i, j = pair
        return LAT_KEY, (f"the polygon intersects itself (a bow-tie): the edge from vertex {i} "
                         f"to vertex {(i + 1) % n} meets the edge from vertex {j} to vertex "
                         f"{(j + 1) % n}; a polygon's edges may meet only at their shared vertices")
    area = abs(signed_area(lat, lon))
    size = max(span, float(np.ptp(lat)))
    if not area > 1e-12 * size * size:
        return LAT_KEY, "the vertices lie on one line: the polygon has no area"
    return None


def check_polygon(polygon) -> tuple[np.ndarray, np.ndarray]:
    """Latitude and longitude arrays (deg) of the ring of a polygon given as [(lat, lon), ...],
    as written (closing and repeated vertices dropped); ValueError with the reason for anything
    that is not a polygon (``polygon_problem``) or is out of range."""
    p = np.asarray(polygon, dtype=float)
    if p.ndim != 2 or p.shape[1] != 2:
        raise ValueError("the polygon must be a list of [latitude_deg, longitude_deg] vertices")
    if not np.all(np.isfinite(p)):
        raise ValueError("the polygon's vertices must be finite numbers")
    if np.any(np.abs(p[:, 0]) > 90.0) or np.any(np.abs(p[:, 1]) > 360.0):
        raise ValueError("the polygon's latitudes must be within [-90, 90] deg and longitudes "
                         "within [-360, 360] deg")
    problem = polygon_problem(p[:, 0], p[:, 1])
    if problem is not None:
        raise ValueError(problem[1])
    return ring_vertices(p[:, 0], p[:, 1])


def in_polygon_range(lon_deg, poly_lon_deg):
    """Longitudes shifted by whole turns into [w, w + 360), w the polygon's westernmost
    longitude: where a point is compared with that polygon."""
    w = float(np.min(poly_lon_deg))
    lon = np.asarray(lon_deg, dtype=float)
    return lon - 360.0 * np.floor((lon - w) / 360.0)


def inside_polygon(lat_deg, lon_deg, poly_lat_deg, poly_lon_deg) -> np.ndarray:
    """Which points are inside the polygon (as written, see the module's rules): even-odd ray
    casting in the longitude/latitude plane, each point's longitude taken in the polygon's
    range (``in_polygon_range``)."""
    plat, plon = ring_vertices(poly_lat_deg, poly_lon_deg)
    y = np.atleast_1d(np.asarray(lat_deg, dtype=float))
    x = in_polygon_range(np.atleast_1d(lon_deg), plon)
    inside = np.zeros(x.shape, dtype=bool)
    j = len(plat) - 1
    for i in range(len(plat)):
        yi, yj, xi, xj = plat[i], plat[j], plon[i], plon[j]
        crosses = (yi > y) != (yj > y)
        with np.errstate(divide="ignore", invalid="ignore"):
            x_at = xi + (y - yi) * (xj - xi) / (yj - yi)
        inside ^= crosses & (x < x_at)
        j = i
    return inside


# ---------------------------------------------------------------------------------------------
# Azimuthal equidistant coordinates about a point and dispersion ellipses (the geodesics of
# core.geodesy, imported on first use so that reading a polygon imports no numba)

def _geodesy(a, f):
    """core.geodesy and the ellipsoid (default WGS84)."""
    from lhvts.core import geodesy
    return (geodesy, geodesy.WGS84_A_M if a is None else a, geodesy.WGS84_F if f is None else f)


def east_north_km(lat_deg, lon_deg, lat0_deg: float, lon0_deg: float, a: float | None = None,
                  f: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """East and north (km) of the points in the azimuthal equidistant projection about
    (lat0, lon0): the geodesic distance s and azimuth az from it give (s sin az, s cos az)."""
    lat = np.radians(np.atleast_1d(np.asarray(lat_deg, dtype=float)))
    lon = np.radians(np.atleast_1d(np.asarray(lon_deg, dtype=float)))
    if lat.shape != lon.shape or lat.ndim != 1:
        raise ValueError("latitudes and longitudes must be 1-D arrays of the same length")
    geo, a, f = _geodesy(a, f)
    s, az, _, _ = geo.geodesic_inverse_array(math.radians(lat0_deg), math.radians(lon0_deg),
                                         np.ascontiguousarray(lat), np.ascontiguousarray(lon), a, f)
    return s * np.sin(az) / 1e3, s * np.cos(az) / 1e3


def latlon_of_east_north_km(east_km, north_km, lat0_deg: float, lon0_deg: float,
                            a: float | None = None, f: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The inverse of ``east_north_km``: latitude and longitude (deg) of points given in the
    azimuthal equidistant projection about (lat0, lon0) (the geodesic direct problem)."""
    e = np.atleast_1d(np.asarray(east_km, dtype=float)) * 1e3
    n = np.atleast_1d(np.asarray(north_km, dtype=float)) * 1e3
    s = np.ascontiguousarray(np.hypot(e, n))
    az = np.ascontiguousarray(np.arctan2(e, n))
    geo, a, f = _geodesy(a, f)
    la, lo, _ = geo.geodesic_direct_array(math.radians(lat0_deg), math.radians(lon0_deg), az, s, a, f)
    return np.degrees(la), np.degrees(lo)


def ellipse_axes(cov: np.ndarray) -> tuple[float, float, float]:
    """(major, minor) standard deviations (sqrt of the eigenvalues, km) of a 2x2 east/north
    covariance and the major axis' orientation (deg clockwise from north, in [0, 180))."""
    w, v = np.linalg.eigh(np.asarray(cov, dtype=float))
    major = v[:, 1]                                   # eigh: ascending eigenvalues
    orient = math.degrees(math.atan2(major[0], major[1])) % 180.0
    return math.sqrt(max(w[1], 0.0)), math.sqrt(max(w[0], 0.0)), orient


def ellipse_outline_km(center_km, cov, k: float, n: int = 73) -> tuple[np.ndarray, np.ndarray]:
    """East and north (km) of ``n`` points around the ellipse of Mahalanobis radius k (closed:
    the last point is the first), counter-clockwise seen from above (east right, north up)."""
    w, v = np.linalg.eigh(np.asarray(cov, dtype=float))
    t = np.linspace(0.0, 2.0 * math.pi, n)
    t[-1] = 0.0
    circle = np.vstack([np.cos(t), np.sin(t)]) * (k * np.sqrt(np.maximum(w, 0.0)))[:, None]
    pts = v @ circle
    if np.linalg.det(v) < 0:                        # keep the turning sense counter-clockwise
        pts = pts[:, ::-1]
    return center_km[0] + pts[0], center_km[1] + pts[1]


def sample_km(lat_deg, lon_deg, nominal_lat_deg, nominal_lon_deg, a=None, f=None):
    """East/north (km) of the finite impact points about the nominal (for figures)."""
    lat = np.atleast_1d(np.asarray(lat_deg, dtype=float))
    lon = np.atleast_1d(np.asarray(lon_deg, dtype=float))
    ok = np.isfinite(lat) & np.isfinite(lon)
    return east_north_km(lat[ok], lon[ok], nominal_lat_deg, nominal_lon_deg, a, f)


def covariance_matrix(block: dict) -> np.ndarray | None:
    """The 2x2 covariance (km^2) of an ``impact_dispersion`` block, or None."""
    c = block.get("covariance_km2")
    if not c:
        return None
    return np.array([[c["east_east"], c["east_north"]], [c["east_north"], c["north_north"]]])


__all__ = ["near_longitude", "ring_vertices", "signed_area", "crossing_edges", "polygon_problem",
           "check_polygon", "in_polygon_range", "inside_polygon", "east_north_km",
           "latlon_of_east_north_km", "ellipse_axes", "ellipse_outline_km", "sample_km",
           "covariance_matrix", "MIN_VERTICES", "MAX_SPAN_DEG"]
