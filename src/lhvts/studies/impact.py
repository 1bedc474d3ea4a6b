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

from lhvts.core.geodesy import WGS84_A_M, WGS84_F
from lhvts.geography import (check_polygon, covariance_matrix, east_north_km, ellipse_axes,
                             ellipse_outline_km, inside_polygon, latlon_of_east_north_km,
                             sample_km)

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
        outside = int((~inside_polygon(lat, lon, poly[0], poly[1])).sum())
        out["probability_outside_polygon"] = {
            "value": outside / n, "outside": outside, "impacts": n,
            **clopper_pearson(outside, n, confidence),
            "polygon": {"latitude_deg": poly[0].tolist(), "longitude_deg": poly[1].tolist()}}
    return out


def clopper_pearson(k: int, n: int, confidence: float = CONFIDENCE) -> dict:
    """The Clopper-Pearson ("exact") binomial confidence interval of a proportion k / n (n > 0):
    {"confidence_level", "interval": [low, high], "method"}."""
    from scipy.stats import binomtest
    ci = binomtest(int(k), int(n)).proportion_ci(confidence_level=confidence, method="exact")
    return {"confidence_level": confidence, "interval": [float(ci.low), float(ci.high)],
            "method": "Clopper-Pearson (exact binomial)"}


# the geometry lives in lhvts.geography; its names stay importable here for the studies' users
__all__ = ["impact_dispersion", "east_north_km", "latlon_of_east_north_km", "ellipse_axes",
           "ellipse_outline_km", "gaussian_fraction", "gaussian_radius", "sample_km",
           "covariance_matrix", "SIGMAS", "CONTAINMENT"]
