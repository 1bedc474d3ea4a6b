"""Impact dispersion statistics (lhvts.studies.impact). Oracles: the closed-form
eigen-decomposition of a 2x2 covariance, binomial bounds on the fraction of a synthetic 2-D
Gaussian sample inside its ellipses (scipy.stats.binom), a brute-force point-in-polygon count
(matplotlib.path.Path), the Clopper-Pearson interval from its beta-quantile definition, and
pyproj.Geod for the azimuthal equidistant east/north coordinates."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy import stats

from lhvts.geography import inside_polygon
from lhvts.studies import impact as IM

NOM = (-2.9, -44.0)     # a nominal impact point off the Brazilian coast (deg)


def _sample(n, cov, mean=(3.0, -2.0), seed=0):
    rng = np.random.default_rng(seed)
    xy = rng.multivariate_normal(mean, cov, n)
    lat, lon = IM.latlon_of_east_north_km(xy[:, 0], xy[:, 1], *NOM)
    return xy, lat, lon


def test_ellipse_axes_closed_form():
    """Oracle: the eigenvalues of [[a, b], [b, c]], (a + c)/2 +- sqrt(((a - c)/2)^2 + b^2), and the
    major axis at 0.5 atan2(2b, a - c) from east, i.e. 90 deg minus that clockwise from north."""
    for a, b, c in ((25.0, 12.0, 16.0), (4.0, 0.0, 9.0), (9.0, 0.0, 4.0), (10.0, -7.0, 6.0),
                    (1.0, 0.999, 1.0)):
        major, minor, orient = IM.ellipse_axes(np.array([[a, b], [b, c]]))
        m, r = (a + c) / 2, math.hypot((a - c) / 2, b)
        assert major == pytest.approx(math.sqrt(m + r), rel=1e-12)
        assert minor == pytest.approx(math.sqrt(m - r), rel=1e-10)
        want = (90.0 - math.degrees(0.5 * math.atan2(2 * b, a - c))) % 180.0
        assert min(abs(orient - want), 180 - abs(orient - want)) < 1e-9


def test_ellipse_outline_is_the_ellipse():
    """Oracle: every outline point has Mahalanobis radius k; the ring is closed and
    counter-clockwise (shoelace area +), its area pi k^2 sqrt(det C) to the polygon's 1e-3."""
    cov = np.array([[25.0, 12.0], [12.0, 16.0]])
    ci = np.linalg.inv(cov)
    for k in (1.0, 2.5):
        e, n = IM.ellipse_outline_km((1.0, -2.0), cov, k, n=721)
        d = np.vstack([e - 1.0, n + 2.0])
        assert np.allclose(np.sqrt(np.einsum("in,ij,jn->n", d, ci, d)), k, rtol=1e-12)
        assert e[0] == e[-1] and n[0] == n[-1]
        area = 0.5 * np.sum(e[:-1] * n[1:] - e[1:] * n[:-1])
        assert area > 0
        assert area == pytest.approx(math.pi * k * k * math.sqrt(np.linalg.det(cov)), rel=1e-3)


def test_east_north_is_azimuthal_equidistant():
    """Oracle: pyproj.Geod: a point built at distance s and azimuth az from the nominal has
    east = s sin az, north = s cos az (1 mm), also 2000 km away; and latlon_of_east_north_km
    inverts east_north_km (1 mm)."""
    pyproj = pytest.importorskip("pyproj")
    g = pyproj.Geod(ellps="WGS84")
    rng = np.random.default_rng(1)
    az = rng.uniform(-180, 180, 300)
    s = rng.uniform(0, 2000e3, 300)
    lon, lat, _ = g.fwd(np.full(300, NOM[1]), np.full(300, NOM[0]), az, s)
    e, n = IM.east_north_km(lat, lon, *NOM)
    assert np.max(np.abs(e * 1e3 - s * np.sin(np.radians(az)))) < 1e-3
    assert np.max(np.abs(n * 1e3 - s * np.cos(np.radians(az)))) < 1e-3
    la2, lo2 = IM.latlon_of_east_north_km(e, n, *NOM)
    assert np.max(g.inv(lon, lat, lo2, la2)[2]) < 1e-3


def test_sigma_ellipses_contain_the_gaussian_fractions():
    """Oracle: on 20 000 draws of a 2-D Gaussian, the fraction inside the k-sigma ellipse
    (k = 1, 2, 3; estimated mean and covariance) lies within the 99.9 % binomial interval of
    1 - exp(-k^2/2) = 39.3, 86.5, 98.9 %; the covariance matches the sample's (np.cov)."""
    cov = np.array([[25.0, 12.0], [12.0, 16.0]])
    n = 20000
    xy, lat, lon = _sample(n, cov)
    d = IM.impact_dispersion(lat, lon, *NOM)
    c = d["covariance_km2"]
    want = np.cov(xy.T, ddof=1)
    assert [c["east_east"], c["east_north"], c["north_north"]] == pytest.approx(
        [want[0, 0], want[0, 1], want[1, 1]], rel=1e-9)
    expected = {1.0: 0.393, 2.0: 0.865, 3.0: 0.989}
    for e in d["ellipses"]["sigma"]:
        p = e["expected_fraction_gaussian"]
        assert p == pytest.approx(expected[e["mahalanobis_radius"]], abs=5e-4)
        lo, hi = stats.binom.interval(0.999, n, p)
        assert lo / n <= e["fraction_inside"] <= hi / n
        major, minor, orient = IM.ellipse_axes(want)
        assert e["semi_major_km"] == pytest.approx(e["mahalanobis_radius"] * major, rel=1e-9)
        assert e["orientation_deg_from_north"] == pytest.approx(orient, abs=1e-9)


def test_containment_ellipses():
    """Oracle: the empirical p-containment ellipse (p = 50, 90, 99 %) holds at least p of the
    sample and less than p + 1/n; its radius is the sample's own quantile, within the 99.9 %
    binomial bounds of the Gaussian radius sqrt(-2 ln(1 - p)) (a Gaussian sample)."""
    cov = np.array([[4.0, -1.0], [-1.0, 9.0]])
    n = 20000
    xy, lat, lon = _sample(n, cov, seed=2)
    d = IM.impact_dispersion(lat, lon, *NOM)
    cont = d["ellipses"]["containment"]
    assert [e["expected_fraction_gaussian"] for e in cont] == [0.5, 0.9, 0.99]
    for e in cont:
        p = e["expected_fraction_gaussian"]
        assert p <= e["fraction_inside"] < p + 1.0 / n + 1e-12
        assert e["mahalanobis_radius_gaussian"] == pytest.approx(math.sqrt(-2 * math.log(1 - p)))
        # the Gaussian radius's probability, 1 - exp(-k_emp^2/2), within binomial bounds of p
        lo, hi = stats.binom.interval(0.999, n, p)
        assert lo / n <= IM.gaussian_fraction(e["mahalanobis_radius"]) <= hi / n


def _poly_path(poly):
    from matplotlib.path import Path
    v = np.array([[lon, lat] for lat, lon in poly])
    return Path(np.vstack([v, v[:1]]), closed=True)


@pytest.mark.parametrize("poly", [
    # a concave (L-shaped) range-safety area around the nominal
    [(-3.4, -44.6), (-2.4, -44.6), (-2.4, -44.2), (-2.85, -44.2), (-2.85, -43.5), (-3.4, -43.5)],
    # a triangle, vertices clockwise
    [(-3.3, -44.5), (-2.5, -44.0), (-3.3, -43.4)],
])
def test_probability_outside_polygon_matches_brute_force(poly):
    """Oracles: matplotlib.path.Path.contains_points in (longitude, latitude) counts the impacts
    outside the polygon (edges straight in lon/lat, like GeoJSON); the interval is Clopper-Pearson:
    beta(a/2; k, n - k + 1) .. beta(1 - a/2; k + 1, n - k) quantiles."""
    cov = np.array([[400.0, 100.0], [100.0, 300.0]])
    n = 4000
    _, lat, lon = _sample(n, cov, mean=(0.0, 0.0), seed=3)
    d = IM.impact_dispersion(lat, lon, *NOM, polygon=poly)
    pr = d["probability_outside_polygon"]
    inside = _poly_path(poly).contains_points(np.column_stack([lon, lat]))
    k = int((~inside).sum())
    assert 0 < k < n
    assert pr["outside"] == k and pr["impacts"] == n and pr["value"] == k / n
    a = 1 - pr["confidence_level"]
    assert pr["interval"][0] == pytest.approx(stats.beta.ppf(a / 2, k, n - k + 1), rel=1e-9)
    assert pr["interval"][1] == pytest.approx(stats.beta.ppf(1 - a / 2, k + 1, n - k), rel=1e-9)
    json.dumps(d, allow_nan=False)


def test_polygon_across_the_antimeridian_and_none_outside():
    """Oracle: matplotlib.path on longitudes unwrapped to [0, 360) (a polygon across 180 deg,
    written with longitudes beyond 180 as lhvts.geography reads it), and with no impact outside
    the Clopper-Pearson interval is [0, 1 - (a/2)^(1/n)] (closed form)."""
    nom = (10.0, 179.9)
    rng = np.random.default_rng(4)
    e, n_ = rng.normal(0, 20, 500), rng.normal(0, 20, 500)
    lat, lon = IM.latlon_of_east_north_km(e, n_, *nom)
    assert lon.min() < -179 and lon.max() > 179
    poly = [(9.5, 179.7), (10.5, 179.7), (10.5, 180.5), (9.5, 180.5)]
    got = inside_polygon(lat, lon, [p[0] for p in poly], [p[1] for p in poly])
    want = _poly_path(poly).contains_points(np.column_stack([lon % 360.0, lat]))
    assert np.array_equal(got, want) and 0 < got.sum() < len(got)
    big = [(0.0, 170.0), (20.0, 170.0), (20.0, 190.0), (0.0, 190.0)]
    pr = IM.impact_dispersion(lat, lon, *nom, polygon=big)["probability_outside_polygon"]
    assert pr["outside"] == 0
    assert pr["interval"][0] == 0.0
    assert pr["interval"][1] == pytest.approx(1 - 0.025 ** (1 / 500), rel=1e-9)


def test_degenerate_cases_are_null_with_a_reason():
    """Oracle: the definitions: fewer than 3 impacts has no covariance; impacts on one meridian
    (east = 0) have a singular covariance and no ellipse; no polygon, no probability; failed
    flights (NaN) are left out and counted; a bad polygon is a ValueError."""
    d = IM.impact_dispersion([-2.9, -3.0], [-44.0, -44.1], *NOM)
    assert d["covariance_km2"] is None and d["ellipses"] is None
    assert "at least 3" in d["reasons"]["covariance_km2"]
    assert d["probability_outside_polygon"] is None
    assert "no range-safety polygon" in d["reasons"]["probability_outside_polygon"]
    lat = np.linspace(-3.0, -2.8, 10)
    d = IM.impact_dispersion(lat, np.full(10, NOM[1]), *NOM)
    assert d["covariance_km2"] is not None and d["ellipses"] is None
    assert "singular" in d["reasons"]["ellipses"]
    d = IM.impact_dispersion([np.nan, -2.9, -3.0, -2.8, -2.95], [0, -44.0, -44.1, -43.9, -44.2], *NOM,
                             polygon=[(-4, -45), (-2, -45), (-2, -43)])
    assert d["impacts"] == 4 and d["excluded"] == 1
    assert d["ellipses"] is not None and d["probability_outside_polygon"]["impacts"] == 4
    d = IM.impact_dispersion([], [], *NOM, polygon=[(-4, -45), (-2, -45), (-2, -43)])
    assert d["mean_km"] is None and "no impact" in d["reasons"]["probability_outside_polygon"]
    for bad in ([(-3, -44), (-2, -44)], [(-3, -44), (-3, -44), (-2, -44), (-3, -44)],
                [(95, 0), (0, 1), (1, 1)], [(0, 0, 0), (1, 1, 1), (2, 2, 2)]):
        with pytest.raises(ValueError):
            IM.impact_dispersion([-2.9], [-44.0], *NOM, polygon=bad)
    json.dumps(d, allow_nan=False)


def test_without_a_nominal_impact_only_the_polygon_probability():
    """Oracle: the definitions: without a nominal impact (the nominal flight failed or did not
    reach the ground) there is no east/north frame, so no mean, covariance or ellipse (null,
    with the reason), while the probability of landing outside the polygon, which needs no
    frame, equals the brute-force count."""
    from matplotlib.path import Path
    rng = np.random.default_rng(4)
    lat, lon = IM.latlon_of_east_north_km(rng.normal(0, 9, 300), rng.normal(0, 6, 300), *NOM)
    poly = [(-3.0, -44.1), (-2.8, -44.1), (-2.8, -43.9), (-3.0, -43.9)]
    for nominal in ((None, None), (math.nan, math.nan)):
        d = IM.impact_dispersion(lat, lon, *nominal, polygon=poly)
        assert d["nominal"] is d["mean_km"] is d["covariance_km2"] is d["ellipses"] is None
        assert all("no impact point" in d["reasons"][k]
                   for k in ("nominal", "mean_km", "covariance_km2", "ellipses"))
        inside = Path(np.array(poly)[:, ::-1]).contains_points(np.column_stack([lon, lat]))
        assert d["probability_outside_polygon"]["outside"] == int((~inside).sum())
        json.dumps(d, allow_nan=False)
