"""Impact dispersion statistics: where a dispersed flight lands, about the nominal impact point.

``impact_dispersion(lat, lon, nominal_lat, nominal_lon, polygon)`` returns the JSON-ready block
that the Monte Carlo JSON carries as ``impact_dispersion`` (from the flights' impact latitudes
and longitudes; see docs/geodesy.md):

- ``east_km``/``north_km`` of every impact about the nominal, in the **azimuthal equidistant**
  projection centred on the nominal: the geodesic from the nominal to the point (Vincenty's
  inverse, ``core.geodesy``) of length s and azimuth az gives east = s sin az, north = s cos az.
  Distances and azimuths from the nominal are then exact at any scale and do not depend on the
  points' altitudes, whereas the ENU tangent plane shortens a distance d on the ground by about
  d^3 / (6 R^2) (3 m at 50 km) and mixes in the drop of the surface.
- ``covariance_km2`` (sample covariance, ddof = 1, about the sample mean ``mean_km``);
- ``ellipses``: the 1, 2, 3 sigma ellipses (Mahalanobis radius k; a 2-D Gaussian puts
  1 - exp(-k^2/2) = 39.3, 86.5, 98.9 % inside) and the 50, 90, 99 % containment ellipses (the same
  shape scaled to contain that fraction of the sample: the empirical quantile of the Mahalanobis
  radii; the Gaussian value sqrt(-2 ln(1 - p)) beside it), each with semi-axes in km, the major
  axis' orientation (deg clockwise from north, 0..180) and the fraction of the sample inside;
- ``probability_outside_polygon``: the fraction of impacts outside a range-safety polygon
  (latitude/longitude vertices taken as written, edges straight in longitude/latitude as in
  GeoJSON, RFC 7946 section 3.1.1; the rules, antimeridian and poles included, are those of
  ``lhvts.geography``) with its Clopper-Pearson ("exact") binomial confidence interval
  (scipy.stats.binomtest), which never leaves [0, 1] and stays meaningful with no impact outside.

A block that cannot be computed is ``None`` with its reason in ``reasons`` (fewer than 3 impacts,
a singular covariance, no polygon). Bad arguments (shapes, a polygon of fewer than 3 vertices)
raise ValueError (a polygon: with the reason ``lhvts.geography`` gives).
"""

from __future__ import annotations

import math

import numpy as np

from lhvts.core.geodesy import WGS84_A_M, WGS84_F, geodesic_direct_array, geodesic_inverse_array
from lhvts.geography import check_polygon, inside_polygon

SIGMAS = (1.0, 2.0, 3.0)
CONTAINMENT = (0.50, 0.90, 0.99)
CONFIDENCE = 0.95
MIN_IMPACTS = 3
SINGULAR_RATIO = 1e-12          # smallest / largest eigenvalue below this: singular covariance


def _num(x) -> float | None:
    x = float(x)
    return x if math.isfinite(x) else None


def gaussian_fraction(k: float) -> float:
    """Probability that a 2-D Gaussian falls within Mahalanobis radius k: 1 - exp(-k^2 / 2)."""
    return 1.0 - math.exp(-0.5 * k * k)


def gaussian_radius(p: float) -> float:
    """Mahalanobis radius of the 2-D Gaussian ellipse containing probability p: sqrt(-2 ln(1-p))."""
    return math.sqrt(-2.0 * math.log1p(-p))


def east_north_km(lat_deg, lon_deg, lat0_deg: float, lon0_deg: float, a: float = WGS84_A_M,
                  f: float = WGS84_F) -> tuple[np.ndarray, np.ndarray]:
    """East and north (km) of the points in the azimuthal equidistant projection about
    (lat0, lon0): the geodesic distance s and azimuth az from it give (s sin az, s cos az)."""
    lat = np.radians(np.atleast_1d(np.asarray(lat_deg, dtype=float)))
    lon = np.radians(np.atleast_1d(np.asarray(lon_deg, dtype=float)))
    if lat.shape != lon.shape or lat.ndim != 1:
        raise ValueError("latitudes and longitudes must be 1-D arrays of the same length")
    s, az, _, _ = geodesic_inverse_array(math.radians(lat0_deg), math.radians(lon0_deg),
                                         np.ascontiguousarray(lat), np.ascontiguousarray(lon), a, f)
    return s * np.sin(az) / 1e3, s * np.cos(az) / 1e3


def latlon_of_east_north_km(east_km, north_km, lat0_deg: float, lon0_deg: float,
                            a: float = WGS84_A_M, f: float = WGS84_F) -> tuple[np.ndarray, np.ndarray]:
    """The inverse of ``east_north_km``: latitude and longitude (deg) of points given in the
    azimuthal equidistant projection about (lat0, lon0) (the geodesic direct problem)."""
    e = np.atleast_1d(np.asarray(east_km, dtype=float)) * 1e3
    n = np.atleast_1d(np.asarray(north_km, dtype=float)) * 1e3
    s = np.ascontiguousarray(np.hypot(e, n))
    az = np.ascontiguousarray(np.arctan2(e, n))
    la, lo, _ = geodesic_direct_array(math.radians(lat0_deg), math.radians(lon0_deg), az, s, a, f)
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


def _ellipse(center, cov, k, d2, expected, kind, label, gaussian_k=None):
    major, minor, orient = ellipse_axes(cov)
    out = {"label": label, "kind": kind, "mahalanobis_radius": k,
           "semi_major_km": k * major, "semi_minor_km": k * minor,
           "orientation_deg_from_north": orient,
           "center_east_km": float(center[0]), "center_north_km": float(center[1]),
           "expected_fraction_gaussian": expected,
           "fraction_inside": float(np.mean(d2 <= k * k * (1.0 + 1e-12)))}
    if gaussian_k is not None:
        out["mahalanobis_radius_gaussian"] = gaussian_k
        out["semi_major_km_gaussian"] = gaussian_k * major
        out["semi_minor_km_gaussian"] = gaussian_k * minor
    return out


def impact_dispersion(lat_deg, lon_deg, nominal_lat_deg: float, nominal_lon_deg: float,
                      polygon=None, confidence: float = CONFIDENCE, a: float = WGS84_A_M,
                      f: float = WGS84_F) -> dict:
    """The ``impact_dispersion`` block for impact points (deg) about the nominal impact.

    ``polygon``: [(lat, lon), ...] of a range-safety area, or None. Non-finite impacts (failed
    flights) are left out and counted in ``excluded``. A nominal impact given as None (or NaN:
    the nominal flight has no impact point) leaves the east/north frame undefined: ``nominal``,
    ``mean_km``, ``covariance_km2`` and ``ellipses`` are None with that reason, the polygon's
    probability (which needs no frame) is still computed."""
    lat = np.atleast_1d(np.asarray(lat_deg, dtype=float))
    lon = np.atleast_1d(np.asarray(lon_deg, dtype=float))
    if lat.shape != lon.shape or lat.ndim != 1:
        raise ValueError("latitudes and longitudes must be 1-D arrays of the same length")
    has_nominal = (nominal_lat_deg is not None and nominal_lon_deg is not None
                   and math.isfinite(nominal_lat_deg) and math.isfinite(nominal_lon_deg))
    if not 0.0 < confidence < 1.0:
        raise ValueError("confidence must be in (0, 1)")
    poly = check_polygon(polygon) if polygon is not None else None
    ok = np.isfinite(lat) & np.isfinite(lon)
    lat, lon = lat[ok], lon[ok]
    n = int(lat.size)
    reasons: dict[str, str] = {}
    out: dict = {"frame": "azimuthal equidistant about the nominal impact (WGS84 geodesic): "
                          "east_km = s sin(azimuth), north_km = s cos(azimuth)",
                 "nominal": ({"latitude_deg": float(nominal_lat_deg),
                              "longitude_deg": float(nominal_lon_deg)} if has_nominal else None),
                 "impacts": n, "excluded": int((~ok).sum()),
                 "mean_km": None, "covariance_km2": None, "ellipses": None,
                 "probability_outside_polygon": None, "reasons": reasons}
    east, north = east_north_km(lat, lon, nominal_lat_deg, nominal_lon_deg, a, f) if (
        n and has_nominal) else (np.empty(0), np.empty(0))
    if n >= 1 and has_nominal:
        out["mean_km"] = {"east": float(east.mean()), "north": float(north.mean())}
    if not has_nominal:
        why = ("the nominal flight has no impact point (it failed, or ended before the ground): "
               "no east/north frame about it")
        for key in ("nominal", "mean_km", "covariance_km2", "ellipses"):
            reasons[key] = why
    elif n < MIN_IMPACTS:
        reasons["covariance_km2"] = f"{n} impact point(s): a covariance needs at least {MIN_IMPACTS}"
        reasons["ellipses"] = reasons["covariance_km2"]
    else:
        xy = np.vstack([east, north])
        cov = np.cov(xy, ddof=1)
        out["covariance_km2"] = {"east_east": float(cov[0, 0]), "east_north": float(cov[0, 1]),
                                 "north_north": float(cov[1, 1])}
        w = np.linalg.eigvalsh(cov)
        if not w[1] > 0.0 or w[0] <= SINGULAR_RATIO * w[1]:
            reasons["ellipses"] = ("the covariance is singular (the impacts lie on a line or a "
                                   "point): no ellipse")
        else:
            center = xy.mean(axis=1)
            cov_inv = np.linalg.inv(cov)
            dxy = xy - center[:, None]
            d2 = np.einsum("in,ij,jn->n", dxy, cov_inv, dxy)
            sig = [_ellipse(center, cov, k, d2, gaussian_fraction(k), "sigma",
                            f"{k:g} sigma") for k in SIGMAS]
            radii = np.sqrt(d2)
            cont = []
            for p in CONTAINMENT:
                k_emp = float(np.quantile(radii, p, method="inverted_cdf"))
                cont.append(_ellipse(center, cov, k_emp, d2, p, "containment",
                                     f"{100 * p:g} %", gaussian_radius(p)))
            out["ellipses"] = {"sigma": sig, "containment": cont}
    if poly is None:
        reasons["probability_outside_polygon"] = "no range-safety polygon given"
    elif n == 0:
        reasons["probability_outside_polygon"] = "no impact point"
    else:
        from scipy.stats import binomtest
        outside = int((~inside_polygon(lat, lon, poly[0], poly[1])).sum())
        ci = binomtest(outside, n).proportion_ci(confidence_level=confidence, method="exact")
        out["probability_outside_polygon"] = {
            "value": outside / n, "outside": outside, "impacts": n,
            "confidence_level": confidence, "interval": [float(ci.low), float(ci.high)],
            "method": "Clopper-Pearson (exact binomial)",
            "polygon": {"latitude_deg": poly[0].tolist(), "longitude_deg": poly[1].tolist()}}
    return out


def sample_km(lat_deg, lon_deg, nominal_lat_deg, nominal_lon_deg, a=WGS84_A_M, f=WGS84_F):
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


__all__ = ["impact_dispersion", "east_north_km", "latlon_of_east_north_km", "ellipse_axes",
           "ellipse_outline_km", "gaussian_fraction", "gaussian_radius", "sample_km",
           "covariance_matrix", "SIGMAS", "CONTAINMENT"]
