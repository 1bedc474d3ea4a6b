"""Range-safety polygons (lhvts.geography): a polygon is its vertices as written.

Oracles: a brute-force point-in-polygon test by an independent implementation
(matplotlib.path.Path on the as-written longitude/latitude vertices, each point tried at its
longitude and one turn either side: a polygon spanning at most 360 deg holds at most one of
them), the closed-form insides of boxes and polar caps (latitude and longitude bounds), and
hand-made self-intersecting rings whose crossing is known.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from matplotlib.path import Path

from lhvts import geography as G


def _brute(lat, lon, plat, plon):
    """Inside by matplotlib.path at lon - 360, lon or lon + 360 on the vertices as written."""
    path = Path(np.column_stack([plon, plat]))
    hits = [path.contains_points(np.column_stack([lon + k * 360.0, lat])) for k in (-1, 0, 1)]
    return hits[0] | hits[1] | hits[2]


def _star(rng, n, lat0, lon0, r_lat, r_lon):
    """A random star-shaped (hence simple) ring about (lat0, lon0), counter-clockwise."""
    t = np.sort(rng.uniform(0.0, 2.0 * math.pi, n))
    r = rng.uniform(0.4, 1.0, n)
    return lat0 + r_lat * r * np.sin(t), lon0 + r_lon * r * np.cos(t)


def test_random_polygons_against_brute_force_with_longitudes_beyond_180():
    """Oracle: matplotlib.path on the vertices as written (``_brute``), for random simple
    polygons centred anywhere in [-300, 300] deg of longitude (some across the antimeridian,
    written beyond +-180) and points anywhere in [-180, 180]; either orientation gives the same
    inside."""
    rng = np.random.default_rng(7)
    for _ in range(40):
        plat, plon = _star(rng, int(rng.integers(3, 12)), rng.uniform(-60, 60),
                           rng.uniform(-300, 300), rng.uniform(1, 25), rng.uniform(1, 150))
        assert G.polygon_problem(plat, plon) is None
        lat, lon = rng.uniform(-90, 90, 3000), rng.uniform(-180, 180, 3000)
        want = _brute(lat, lon, plat, plon)
        assert np.array_equal(G.inside_polygon(lat, lon, plat, plon), want)
        assert np.array_equal(G.inside_polygon(lat, lon, plat[::-1], plon[::-1]), want)


def test_the_wide_box_is_the_box_as_written():
    """Oracle: the box's closed form (longitude in [-100, 100] and latitude in [60, 75]): the box
    with longitudes -100, 100, 100, -100 spans 200 deg through Greenwich, so 150 E is outside
    and Esrange's longitude inside; before, its vertices were shifted to within 180 deg of the
    first and the box became the 160 deg one through the antimeridian."""
    plat, plon = [60.0, 60.0, 75.0, 75.0], [-100.0, 100.0, 100.0, -100.0]
    lat = np.array([68.5, 68.5, 68.5, 68.5, 59.0, 76.0])
    lon = np.array([150.0, 21.0, -99.0, 179.0, 21.0, 21.0])
    want = (np.abs(lon) <= 100) & (lat >= 60) & (lat <= 75)
    assert np.array_equal(G.inside_polygon(lat, lon, plat, plon), want)
    assert want.tolist() == [False, True, True, False, False, False]


def test_antimeridian_polygon_written_beyond_180():
    """Oracle: the closed form of a box written 170 .. 190 deg: a point is inside when its
    longitude, taken in [170, 530), is at most 190 (an impact at -175 is tested as 185)."""
    plat, plon = [-10.0, -10.0, 10.0, 10.0], [170.0, 190.0, 190.0, 170.0]
    lon = np.array([-175.0, 175.0, -165.0, 165.0, 185.0, -180.0, 180.0])
    lat = np.zeros_like(lon)
    got = G.inside_polygon(lat, lon, plat, plon)
    assert got.tolist() == [True, True, False, False, True, True, True]
    assert G.in_polygon_range(-175.0, plon) == 185.0


def test_polar_cap_written_as_geojson_does():
    """Oracle: the cap north of 65 N contains exactly the points of latitude above 65 deg, at
    every longitude (written through 360 deg of longitude and closed along latitude 90)."""
    plat = [65.0, 65.0, 65.0, 65.0, 65.0, 90.0, 90.0]
    plon = [-180.0, -90.0, 0.0, 90.0, 180.0, 180.0, -180.0]
    assert G.polygon_problem(plat, plon) is None
    rng = np.random.default_rng(3)
    lat, lon = rng.uniform(40, 89.9, 5000), rng.uniform(-180, 180, 5000)
    lat[:20] = 68.5
    assert np.array_equal(G.inside_polygon(lat, lon, plat, plon), lat > 65.0)


def test_a_lone_vertex_at_the_pole_is_refused():
    """Oracle: the rule (a pole is a line in longitude/latitude): the ring at 65 N with one vertex
    at the pole is refused, naming the pole and how a cap is written; a sector reaching the
    pole along latitude 90 (two vertices there) is a polygon."""
    ring = [(65.0, 0.0), (65.0, 90.0), (65.0, 180.0), (65.0, 270.0), (90.0, 0.0)]
    with pytest.raises(ValueError, match="north pole alone.*360 deg of longitude"):
        G.check_polygon(ring)
    key, _ = G.polygon_problem([r[0] for r in ring], [r[1] for r in ring])
    assert key == "latitude_deg"
    with pytest.raises(ValueError, match="south pole alone"):
        G.check_polygon([(-60.0, 0.0), (-60.0, 30.0), (-90.0, 15.0)])
    sector = [(60.0, 0.0), (60.0, 30.0), (90.0, 30.0), (90.0, 0.0)]
    G.check_polygon(sector)
    assert G.inside_polygon([89.0, 89.0], [15.0, 45.0], *zip(*sector)).tolist() == [True, False]


@pytest.mark.parametrize("ring,pair", [
    ([(0, 0), (1, 1), (1, 0), (0, 1)], (0, 2)),                       # bow-tie, zero net area
    ([(0, 0), (0, 2), (2, 2), (2, 1), (-1, 1), (-1, 0)], (0, 3)),     # an edge crossing another
    ([(0, 0), (2, 0), (2, 2), (1, 0), (0, 2)], (0, 2)),               # a vertex on an edge
])
def test_a_self_intersecting_polygon_is_refused(ring, pair):
    """Oracle: hand-made rings whose first crossing (edge i from vertex i, edge j) is known."""
    lat, lon = zip(*ring)
    assert G.crossing_edges(lat, lon) == pair
    with pytest.raises(ValueError, match="intersects itself"):
        G.check_polygon(ring)


def test_more_than_a_turn_of_longitude_and_degenerate_rings_are_refused():
    """Oracle: the rules: at most 360 deg of longitude (named on the longitude key); 3 distinct
    vertices; some area. A closing vertex and repeated vertices are the same polygon."""
    key, why = G.polygon_problem([0, 0, 1], [-190, 180, 0])
    assert key == "longitude_deg" and "span 370 deg" in why
    assert "at least 3 distinct" in G.polygon_problem([0, 1, 0], [0, 1, 0])[1]
    assert "no area" in G.polygon_problem([0, 1, 2], [0, 1, 2])[1]
    lat, lon = G.check_polygon([(0, 0), (0, 1), (0, 1), (1, 1), (0, 0)])
    assert lat.tolist() == [0, 0, 1] and lon.tolist() == [0, 1, 1]
