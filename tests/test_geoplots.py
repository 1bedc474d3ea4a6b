"""Geographic figures (lhvts.geoplots): they render to PNG and show what they were given.
Oracle: the matplotlib objects of each figure (taken before saving with ``inspect``) against
the input arrays, the events, and the ``impact_dispersion`` block (ellipse outlines at their
Mahalanobis radius, the polygon's vertices in east/north km, the probability in the note)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from test_figures import _texts   # every title, label, legend entry and note of a figure

from lhvts import geoplots
from lhvts.core import geodesy as G
from lhvts.studies import impact as IM

SITE = (-2.373, -44.396)      # Alcantara launch centre, approximately (deg)


def _track(n=200, az_deg=40.0):
    t = np.linspace(0.0, 1.0, n)
    la, lo, _ = G.geodesic_direct_array(math.radians(SITE[0]), math.radians(SITE[1]),
                                        np.full(n, math.radians(az_deg)), 150e3 * t,
                                        G.WGS84_A_M, G.WGS84_F)
    return np.degrees(la), np.degrees(lo), 1e6 * t * (1 - t)


def test_ground_track_renders_with_events(tmp_path):
    lat, lon, alt = _track()
    events = [{"name": "apogee", "latitude_deg": lat[100], "longitude_deg": lon[100]},
              {"name": "impact", "latitude_deg": lat[-1], "longitude_deg": lon[-1]},
              {"name": "never", "latitude_deg": None, "longitude_deg": None}]
    figs = {}
    p = geoplots.ground_track(tmp_path / geoplots.GROUND_TRACK, lat, lon, alt, events,
                              polygon=[(-1.8, -43.9), (-0.8, -43.9), (-0.8, -42.9)],
                              inspect=lambda name, fig: figs.setdefault(name, fig))
    assert p.read_bytes()[:4] == b"\x89PNG"
    fig = figs[geoplots.GROUND_TRACK]
    ax = fig.axes[0]
    segs = ax.collections[0].get_segments()
    assert len(segs) == len(lat) - 1
    assert np.allclose(segs[0][0], [lon[0], lat[0]]) and np.allclose(segs[-1][1], [lon[-1], lat[-1]])
    texts = _texts(fig)
    assert "apogee" in texts and "impact" in texts and "never" not in texts
    assert "longitude [deg]" in texts and "latitude [deg]" in texts
    marks = [ln for ln in ax.get_lines() if ln.get_marker() == "o"]
    assert sorted((float(m.get_xdata()[0]), float(m.get_ydata()[0])) for m in marks) == sorted(
        [(lon[100], lat[100]), (lon[-1], lat[-1])])


def test_ground_track_across_the_antimeridian_is_continuous(tmp_path):
    """Longitudes are unwrapped for the plot: no jump of 360 deg between samples."""
    lon = np.array([178.0, 179.5, -179.0, -177.5])
    lat = np.array([0.0, 0.5, 1.0, 1.5])
    figs = {}
    geoplots.ground_track(tmp_path / "t.png", lat, lon, inspect=lambda n, f: figs.setdefault(n, f))
    x = figs["t.png"].axes[0].get_lines()[0].get_xdata()
    assert np.max(np.abs(np.diff(x))) < 2.0


def test_impact_figure_shows_the_ellipses_and_the_polygon(tmp_path):
    rng = np.random.default_rng(0)
    nom = (-1.33, -43.53)
    xy = rng.multivariate_normal([2.0, -1.0], [[120.0, 40.0], [40.0, 60.0]], 2000)
    lat, lon = IM.latlon_of_east_north_km(xy[:, 0], xy[:, 1], *nom)
    poly = [(nom[0] - 0.25, nom[1] - 0.3), (nom[0] + 0.25, nom[1] - 0.3),
            (nom[0] + 0.25, nom[1] + 0.3), (nom[0] - 0.25, nom[1] + 0.3)]
    d = IM.impact_dispersion(lat, lon, *nom, polygon=poly)
    figs = {}
    p = geoplots.impact_dispersion(tmp_path / geoplots.IMPACT_DISPERSION, lat, lon, d, poly,
                                   inspect=lambda name, fig: figs.setdefault(name, fig))
    assert p.read_bytes()[:4] == b"\x89PNG"
    fig = figs[geoplots.IMPACT_DISPERSION]
    ax = fig.axes[0]
    texts = _texts(fig)
    for label in ("1 sigma", "2 sigma", "3 sigma", "50 % containment", "90 % containment",
                  "99 % containment", "range-safety area"):
        assert any(t.startswith(label) for t in texts), label
    pr = d["probability_outside_polygon"]
    assert any(f"= {pr['value']:.4f}" in t and "Clopper-Pearson" in t for t in texts)
    cov = IM.covariance_matrix(d)
    ci = np.linalg.inv(cov)
    c = np.array([d["mean_km"]["east"], d["mean_km"]["north"]])
    lines = {ln.get_label().split(" (")[0]: ln for ln in ax.get_lines()}
    for e in d["ellipses"]["sigma"] + d["ellipses"]["containment"]:
        key = e["label"] if e["kind"] == "sigma" else f"{e['label']} containment"
        ln = lines[key]
        dx = np.vstack([ln.get_xdata() - c[0], ln.get_ydata() - c[1]])
        assert np.allclose(np.sqrt(np.einsum("in,ij,jn->n", dx, ci, dx)), e["mahalanobis_radius"])
    pe, pn = IM.east_north_km([q[0] for q in poly], [q[1] for q in poly], *nom)
    ln = lines["range-safety area"]
    for x, y in zip(pe, pn):
        assert np.min(np.hypot(ln.get_xdata() - x, ln.get_ydata() - y)) < 1e-9
    pts = lines["impacts"]
    assert np.allclose(pts.get_xdata(), xy[:, 0], atol=1e-9)


def test_impact_figure_without_ellipses_says_why(tmp_path):
    d = IM.impact_dispersion([-1.3, -1.4], [-43.5, -43.6], -1.33, -43.53)
    figs = {}
    geoplots.impact_dispersion(tmp_path / "i.png", [-1.3, -1.4], [-43.5, -43.6], d,
                               inspect=lambda n, f: figs.setdefault(n, f))
    assert any(t.startswith("no ellipse") and "at least 3" in t for t in _texts(figs["i.png"]))


ANDOYA = (69.294, 16.021)


def _andoya_track(n=200, az_deg=335.0, range_km=250.0):
    from pyproj import Geod
    s = np.linspace(0.0, range_km * 1e3, n)
    lon, lat, _ = Geod(ellps="WGS84").fwd(np.full(n, ANDOYA[1]), np.full(n, ANDOYA[0]),
                                          np.full(n, az_deg), s)
    return lat, lon, 1.2e6 * (s / s[-1]) * (1 - s / s[-1])


def test_ground_track_at_high_latitude_shows_true_headings(tmp_path):
    """Oracle: pyproj.Geod: a track flown on azimuth 335 deg from Andoya (69.3 N) is drawn at the
    geodesic's own heading (within 1.5 deg, the heading turns by about 2 deg along 250 km): the
    axes' aspect is 1 / cos(mid-latitude), so a degree of longitude is cos(latitude) as long
    on the page as a degree of latitude (unscaled, 335 deg would be drawn as about 300 deg)."""
    from pyproj import Geod
    lat, lon, alt = _andoya_track()
    figs = {}
    geoplots.ground_track(tmp_path / "t.png", lat, lon, alt,
                          inspect=lambda n, f: figs.setdefault(n, f))
    ax = figs["t.png"].axes[0]
    mid = 0.5 * (lat.min() + lat.max())
    assert ax.get_aspect() == pytest.approx(1.0 / math.cos(math.radians(mid)), rel=1e-12)
    ax.apply_aspect()
    xy = ax.transData.transform(np.column_stack([lon, lat]))
    for i in (20, 100, 180):
        d = xy[i + 1] - xy[i - 1]
        drawn = math.degrees(math.atan2(d[0], d[1])) % 360.0
        az = Geod(ellps="WGS84").inv(lon[i - 1], lat[i - 1], lon[i + 1], lat[i + 1])[0] % 360.0
        assert abs(drawn - az) < 1.5, (i, drawn, az)


def test_ground_track_labels_stay_inside_the_frame(tmp_path):
    """Oracle: matplotlib's renderer: every event label's extent lies inside the axes' box
    (hence inside the figure and clear of the title, whose box it does not overlap), for
    crowded long labels at the ends of the track, where the old fixed offsets ran out of the
    frame."""
    lat, lon, alt = _andoya_track()
    names = ["VS30 ignition + VS30 burnout + VS30 separated", "Orion ignition",
             "Orion burnout + Orion separated + free flight", "apogee",
             "main deployed (a long label at the far end)", "impact"]
    idx = [0, 2, 6, 100, 197, 199]
    events = [{"name": nm, "latitude_deg": lat[i], "longitude_deg": lon[i]}
              for nm, i in zip(names, idx)]
    figs = {}
    geoplots.ground_track(tmp_path / "t.png", lat, lon, alt, events,
                          title="andoya-vs30-orion: ground track",
                          polygon=[(69.0, 12.0), (69.0, 17.0), (72.5, 17.0), (72.5, 12.0)],
                          inspect=lambda n, f: figs.setdefault(n, f))
    fig = figs["t.png"]
    ax = fig.axes[0]
    r = fig.canvas.get_renderer()
    frame, page, title = ax.get_window_extent(r), fig.bbox, ax.title.get_window_extent(r)
    labels = {t.get_text(): t.get_window_extent(r) for t in ax.texts}
    assert set(labels) == set(names)
    for text, bb in labels.items():
        assert frame.x0 <= bb.x0 and bb.x1 <= frame.x1, text
        assert frame.y0 <= bb.y0 and bb.y1 <= frame.y1, text
        assert not bb.overlaps(title), text
        assert page.x0 <= bb.x0 and bb.x1 <= page.x1 and page.y0 <= bb.y0 and bb.y1 <= page.y1
    legend = ax.get_legend().get_texts()
    assert [t.get_text() for t in legend] == ["track (colour: altitude)", "launch", "events",
                                              "range-safety area"]
