"""Geographic outputs of the commands (issue 13): ``[range_safety]`` validation, the Monte Carlo's
``impact_dispersion`` block, ``impacts.geojson``/``impacts.kml`` of ``lhvts montecarlo`` and
``track.geojson``/``track.kml`` of ``lhvts run``.

Oracles: the files are parsed back with ``json`` (strict: no NaN) and ``xml.etree`` and compared
with what the flight itself holds (the history's latitude/longitude/altitude columns, the event
log, the summary's impact, the mission's polygon); the probability of landing outside the
polygon against a brute-force point-in-polygon count of the same impacts by an independent
implementation (matplotlib.path.Path, the polygon's own edges) and its interval against the
Clopper-Pearson definition through beta quantiles (scipy.stats.beta); the nominal impact
against the nominal mission flown on its own (``lhvts.simulate``); the schema's own rules for the
bad inputs (exit code 2, one message naming the file, the key and the problem).
"""

from __future__ import annotations

import json
import math
import os
import sys
import tomllib
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from lhvts.errors import InputError
from lhvts.input import builtin_path, check_mission, mission_from_dict
from tomlw import dumps as toml_dumps
import clirun

KML = "{http://www.opengis.net/kml/2.2}"
# a box around part of vsb30-v07's impact spread (the flight lands near 1.38 deg east on the
# equator): some dispersed impacts fall short of it, most inside
BOX = {"name": "test range", "latitude_deg": [-0.2, 0.2, 0.2, -0.2],
       "longitude_deg": [1.2, 1.2, 1.5, 1.5]}


def _raw(range_safety=BOX):
    raw = tomllib.loads(builtin_path("vsb30-v07").read_text(encoding="utf-8"))
    if range_safety is not None:
        raw["range_safety"] = range_safety
    return raw


def _write(tmp_path, raw, name="m.toml"):
    p = tmp_path / name
    p.write_text(toml_dumps(raw), encoding="utf-8")
    return p


def lhvts(*argv, cwd, timeout=600):
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    return clirun.run([sys.executable, "-m", "lhvts", *map(str, argv)], cwd=cwd,
                      capture_output=True, text=True, timeout=timeout, env=env)


def _strict(text):
    def bad(c):
        raise ValueError(f"non-standard JSON constant {c}")
    return json.loads(text, parse_constant=bad)


def _kml_placemarks(path):
    root = ET.parse(path).getroot()
    assert root.tag == f"{KML}kml"
    return {pm.findtext(f"{KML}name"): pm for pm in root.iter(f"{KML}Placemark")}


def _coords(el):
    text = el.findtext(f".//{KML}coordinates").split()
    return np.array([[float(v) for v in c.split(",")] for c in text])


# ---------------------------------------------------------------------------------------------
# [range_safety]

BAD = [
    ({"latitude_deg": [0, 1], "longitude_deg": [0, 1]}, "range_safety.latitude_deg",
     "at least 3 distinct vertices"),
    ({"latitude_deg": [0, 1, 2, 0], "longitude_deg": [0, 1, 2, 0]}, "range_safety.latitude_deg",
     "no area"),
    ({"latitude_deg": [0, 1, 1], "longitude_deg": [0, 0]}, "range_safety.longitude_deg",
     "give one longitude per latitude"),
    ({"latitude_deg": [0, 1, 91], "longitude_deg": [0, 0, 1]}, "range_safety.latitude_deg",
     "element 2 must be <= 90"),
    ({"latitude_deg": [0, 1, 1], "longitude_deg": [0, 0, math.inf]}, "range_safety.longitude_deg",
     "finite"),
    ({"latitude_deg": [0, 1, "x"], "longitude_deg": [0, 0, 1]}, "range_safety.latitude_deg",
     "element 2 is a string"),
    ({"latitude_deg": 0.5, "longitude_deg": [0, 0, 1]}, "range_safety.latitude_deg",
     "expected a list of numbers"),
    ({"longitude_deg": [0, 0, 1]}, "range_safety.latitude_deg", "missing required key"),
    ({"latitude_deg": [0, 1, 1], "longitude_deg": [0, 0, 1], "vertices": 3},
     "range_safety.vertices", "unknown key"),
    ({"latitude_deg": [0, 1, 0, 1], "longitude_deg": [0, 1, 1, 0]}, "range_safety.latitude_deg",
     "intersects itself (a bow-tie)"),
    ({"latitude_deg": [65, 65, 65, 65, 90], "longitude_deg": [0, 90, 180, 270, 0]},
     "range_safety.latitude_deg", "north pole alone"),
    ({"latitude_deg": [0, 0, 1], "longitude_deg": [-200, 180, 0]}, "range_safety.longitude_deg",
     "a polygon spans at most 360 deg"),
]


@pytest.mark.parametrize("rs,key,text", BAD)
def test_bad_range_safety_is_an_input_error(rs, key, text):
    """Oracle: the schema's rules; every bad polygon is an InputError naming the key."""
    with pytest.raises(InputError) as e:
        mission_from_dict(_raw(rs), source="m.toml")
    assert e.value.key == key and text in str(e.value) and "m.toml" in str(e.value)


def test_bad_range_safety_exits_2_on_the_command_line(tmp_path):
    """Oracle: the CLI contract: exit code 2, one line naming the file, the key and the problem,
    no traceback, before any flight (``lhvts run`` and ``lhvts montecarlo``)."""
    p = _write(tmp_path, _raw({"latitude_deg": [0, 1, 1], "longitude_deg": [0, 0]}), "bad.toml")
    for argv in (["run", p], ["montecarlo", p, "-n", "10", "--seed", "1"]):
        r = lhvts(*argv, cwd=tmp_path)
        assert r.returncode == 2, r.stderr
        assert "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) == 1
        assert "bad.toml" in r.stderr and "range_safety.longitude_deg" in r.stderr
        assert "one longitude per latitude" in r.stderr


def test_range_safety_of_a_python_mission_is_checked():
    """Oracle: the same rules for a Mission built in Python (``check_mission``); a valid one
    closes itself and keeps its name; a repeated closing vertex is accepted."""
    import dataclasses

    from lhvts import spec
    m = mission_from_dict(_raw(), source="m.toml")
    assert m.range_safety.label == "test range"
    assert m.range_safety.polygon == list(zip(BOX["latitude_deg"], BOX["longitude_deg"]))
    closed = spec.RangeSafety((0.0, 1.0, 1.0, 0.0), (0.0, 0.0, 1.0, 0.0))
    assert check_mission(dataclasses.replace(m, range_safety=closed)).range_safety.label == \
        "range-safety area"
    bad = spec.RangeSafety((0.0, 1.0, 1.0), (0.0, 0.0, float("nan")))
    with pytest.raises(InputError, match="range_safety.longitude_deg.*finite"):
        check_mission(dataclasses.replace(m, range_safety=bad))
    with pytest.raises(InputError, match="range_safety"):
        check_mission(dataclasses.replace(m, range_safety=[(0, 0), (1, 0), (1, 1)]))


# ---------------------------------------------------------------------------------------------
# Monte Carlo: impact_dispersion

IMPACT_KEYS = {"frame", "nominal", "impacts", "excluded", "mean_km", "covariance_km2", "ellipses",
               "probability_outside_polygon", "reasons", "nominal_flight"}


@pytest.fixture(scope="module")
def study():
    from lhvts.studies.montecarlo import prepare, run_montecarlo
    m = prepare(mission_from_dict(_raw(), source=str(builtin_path("vsb30-v07"))), (), "adaptive")
    r = run_montecarlo(m, 400, seed=11, progress=False)
    return m, r, r.statistics()


def test_impact_dispersion_block(study):
    """Oracles: the block's definition (keys; impacts = successful flights with an impact; the
    nominal is the undispersed mission flown on its own, ``lhvts.simulate`` with the same
    integrator, to 1e-9 deg) and, for these equatorial flights, a singular covariance: every
    impact lies on the equator, so no ellipse, with the reason."""
    from lhvts.flight import simulate
    m, r, st = study
    d = st["impact_dispersion"]
    assert set(d) == IMPACT_KEYS
    assert d["impacts"] == int(r.ok.sum()) == 400 and d["excluded"] == 0
    imp = simulate(m).summary()["impact"]
    assert d["nominal"]["latitude_deg"] == pytest.approx(imp["latitude_deg"], abs=1e-9)
    assert d["nominal"]["longitude_deg"] == pytest.approx(imp["longitude_deg"], abs=1e-9)
    assert "undispersed" in d["nominal_flight"] or "as written" in d["nominal_flight"]
    assert d["covariance_km2"]["east_east"] > 1.0
    assert d["ellipses"] is None and "singular" in d["reasons"]["ellipses"]
    json.dumps(st, allow_nan=False)


def test_probability_outside_the_polygon_against_brute_force(study):
    """Oracle: an independent point-in-polygon count of the same impacts (matplotlib.path.Path
    on the polygon's vertices, longitude/latitude plane) and the Clopper-Pearson interval from
    its definition, beta quantiles: [B(a/2; k, n-k+1), B(1-a/2; k+1, n-k)]."""
    from matplotlib.path import Path
    from scipy.stats import beta
    _, r, st = study
    p = st["impact_dispersion"]["probability_outside_polygon"]
    lat, lon = r.impact_points()
    inside = Path(np.column_stack([BOX["longitude_deg"], BOX["latitude_deg"]])).contains_points(
        np.column_stack([lon, lat]))
    k, n = int((~inside).sum()), len(lat)
    assert 0 < k < n                                   # the box cuts the spread: a real test
    assert p["outside"] == k and p["impacts"] == n and p["value"] == k / n
    lo, hi = beta.ppf(0.025, k, n - k + 1), beta.ppf(0.975, k + 1, n - k)
    assert p["interval"] == pytest.approx([lo, hi], rel=1e-9)
    assert p["polygon"]["name"] == "test range"
    assert p["polygon"]["latitude_deg"] == BOX["latitude_deg"]


def test_no_polygon_no_probability_with_the_reason():
    """Oracle: the definition: without [range_safety] the probability is null with a reason."""
    from lhvts.studies.montecarlo import run_montecarlo
    r = run_montecarlo(mission_from_dict(_raw(None), source="m.toml"), 20, seed=3,
                       method="adaptive", progress=False)
    d = r.statistics()["impact_dispersion"]
    assert d["probability_outside_polygon"] is None
    assert "[range_safety]" in d["reasons"]["probability_outside_polygon"]


def test_montecarlo_writes_impacts_geojson_and_kml(tmp_path):
    """Oracles: the study's own JSON and per-flight table: impacts.geojson holds one MultiPoint
    with every impact of the flights table, the nominal impact and the polygon (closed ring,
    its vertices); impacts.kml (xml.etree) the same placemarks; the figure is written. The
    impacts are those of the same study through the Python API (the seed fixes every flight)."""
    import pandas as pd
    p = _write(tmp_path, _raw())
    r = lhvts("montecarlo", p, "-n", "60", "--seed", "5", "--json", "--out", "mc", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    st = _strict(r.stdout)
    d = st["impact_dispersion"]
    out = tmp_path / "mc"
    assert _strict((out / "statistics.json").read_text())["impact_dispersion"] == d
    table = pd.read_parquet(out / "flights.parquet")
    doc = _strict((out / "impacts.geojson").read_text())
    feats = {f["properties"]["name"]: f for f in doc["features"]}
    pts = np.array(feats["impact points"]["geometry"]["coordinates"])
    assert feats["impact points"]["geometry"]["type"] == "MultiPoint" and len(pts) == 60
    from lhvts.studies.montecarlo import run_montecarlo
    same = run_montecarlo(mission_from_dict(_raw(), source=str(p)), 60, seed=5,
                          method="adaptive", progress=False)      # the seed fixes every flight
    lat, lon = same.impact_points()
    np.testing.assert_array_equal(pts[:, 0], lon)
    np.testing.assert_array_equal(pts[:, 1], lat)
    assert len(table) == 60 and (table["status"] == 0).all()
    assert feats["nominal impact"]["geometry"]["coordinates"] == \
        [d["nominal"]["longitude_deg"], d["nominal"]["latitude_deg"]]
    ring = np.array(feats["test range"]["geometry"]["coordinates"][0])
    assert (ring[0] == ring[-1]).all() and len(ring) == 5
    assert {tuple(v) for v in ring[:-1]} == set(zip(BOX["longitude_deg"], BOX["latitude_deg"]))
    assert feats["test range"]["properties"]["probability_outside"] == \
        d["probability_outside_polygon"]["value"]
    pm = _kml_placemarks(out / "impacts.kml")
    assert {"impact points", "nominal impact", "test range"} <= set(pm)
    assert len(pm["impact points"].findall(f".//{KML}Point")) == 60
    np.testing.assert_allclose(np.sort(_coords(pm["test range"])[:-1, :2], axis=0),
                               np.sort(ring[:-1], axis=0))
    assert (out / "impact_dispersion.png").stat().st_size > 1000


# ---------------------------------------------------------------------------------------------
# lhvts run: track.geojson, track.kml, ground_track.png

def test_run_writes_the_track_files(tmp_path):
    """Oracles: the flight itself (``lhvts.simulate`` of the same mission): the track is the
    history's (longitude, latitude, altitude) in order, every event of the log is a Point at its
    position (the log's impact replaced by the summary's impact), the polygon its vertices;
    the KML (xml.etree) holds the same track and placemarks."""
    from lhvts.flight import simulate
    p = _write(tmp_path, _raw())
    r = lhvts("run", p, "--out", "run", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    out = tmp_path / "run"
    t = simulate(mission_from_dict(_raw(), source=str(p)))
    doc = _strict((out / "track.geojson").read_text())
    feats = doc["features"]
    line = [f for f in feats if f["geometry"]["type"] == "LineString"]
    assert len(line) == 1
    xyz = np.array(line[0]["geometry"]["coordinates"])
    np.testing.assert_array_equal(xyz[:, 0], t["longitude_deg"])
    np.testing.assert_array_equal(xyz[:, 1], t["latitude_deg"])
    np.testing.assert_array_equal(xyz[:, 2], t["altitude_m"])
    site = [f for f in feats if f["properties"].get("name") == "launch site"]
    ls = t.summary()["launch_site"]          # the summary's launch site, one point
    assert len(site) == 1 and site[0]["geometry"]["coordinates"][:2] == [ls["longitude_deg"],
                                                                          ls["latitude_deg"]]
    points = [f for f in feats if f["geometry"]["type"] == "Point" and f not in site]
    events = [e for e in t.events if e["event"] != "impact"]
    assert len(points) == len(events) + 1
    for f, e in zip(points, events):
        assert f["properties"]["name"].startswith(e["event"])
        assert f["geometry"]["coordinates"][:2] == [e["longitude_deg"], e["latitude_deg"]]
        assert f["properties"]["time_s"] == e["time_s"]
    imp = t.summary()["impact"]
    assert points[-1]["properties"]["name"] == "impact"
    assert points[-1]["geometry"]["coordinates"] == [imp["longitude_deg"], imp["latitude_deg"]]
    assert points[-1]["properties"]["time_s"] == imp["time_s"]
    poly = [f for f in feats if f["geometry"]["type"] == "Polygon"]
    assert [f["properties"]["name"] for f in poly] == ["test range"]
    pm = _kml_placemarks(out / "track.kml")
    track = pm[f"{t.mission_name} ground track"]
    np.testing.assert_allclose(_coords(track), xyz, rtol=1e-12, atol=1e-9)
    assert "impact" in pm and "test range" in pm
    assert (out / "ground_track.png").stat().st_size > 1000


def test_run_without_plots_or_polygon(tmp_path):
    """Oracle: the contract: --no-plots writes the track files, not the figure; a mission
    without [range_safety] has no polygon."""
    r = lhvts("run", "vsb30-v07", "--no-plots", "--out", "run", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    out = tmp_path / "run"
    assert (out / "track.geojson").is_file() and (out / "track.kml").is_file()
    assert not (out / "ground_track.png").exists()
    doc = _strict((out / "track.geojson").read_text())
    assert not [f for f in doc["features"] if f["geometry"]["type"] == "Polygon"]


def test_summary_only_flight_has_events_and_impact_but_no_track_line():
    """Oracle: the documented choice: a flight without a history (record=False) has no track
    line (a note says why), its events at their positions and the impact."""
    from lhvts.flight import simulate
    from lhvts.io import geo
    t = simulate("vsb30-v07", record=False)
    notes = []
    feats = geo.trajectory_features(t, notes=notes)
    assert notes == [geo.NO_HISTORY_NOTE]
    assert not [f for f in feats if f.geometry in ("LineString", "MultiLineString")]
    pts = [f for f in feats if f.geometry == "Point" and f.name != "launch site"]
    assert [f.name for f in pts] == [e["event"] for e in t.events if e["event"] != "impact"] + \
        ["impact"]
    assert [f.name for f in feats if f.name == "launch site"] == ["launch site"]
    assert pts[-1].coords[0][:2] == (t.summary()["impact"]["longitude_deg"],
                                     t.summary()["impact"]["latitude_deg"])
    text = json.dumps(geo.to_geojson(feats), allow_nan=False)
    assert json.loads(text)["type"] == "FeatureCollection"


def test_ellipses_reach_the_study_files(study, tmp_path):
    """The write path with ellipses (equatorial flights have none): the same study with its
    impacts replaced by a Gaussian spread about the nominal. Oracles: the ellipses' definition
    (every vertex of each ellipse polygon in impacts.geojson, taken back to east/north km about
    the nominal, lies at its Mahalanobis radius k from the centre under the block's covariance)
    and the JSON written being the block computed."""
    import dataclasses

    from lhvts.commands.montecarlo import write_outputs
    from lhvts.studies import impact as IM
    _, r, _ = study
    rng = np.random.default_rng(2)
    nom = (0.0, 1.38)
    lat, lon = IM.latlon_of_east_north_km(rng.normal(0.5, 6.0, r.n), rng.normal(0.0, 3.0, r.n),
                                          *nom)

    class Spread(type(r)):
        def impact_points(self):
            return lat, lon

        def nominal_impact(self):
            return nom

    s = Spread(**{f.name: getattr(r, f.name) for f in dataclasses.fields(r)})
    st = s.statistics()
    d = st["impact_dispersion"]
    assert d["ellipses"] is not None and d["nominal"] == {"latitude_deg": 0.0,
                                                          "longitude_deg": 1.38}
    written = write_outputs(s, st, tmp_path, "csv", plots=True)
    assert {"impacts.geojson", "impacts.kml", "impact_dispersion.png"} <= {p.name for p in written}
    assert _strict((tmp_path / "statistics.json").read_text())["impact_dispersion"] == d
    doc = _strict((tmp_path / "impacts.geojson").read_text())
    ell = [f for f in doc["features"] if f["properties"]["style"] == "ellipse"]
    assert len(ell) == 6
    cov_inv = np.linalg.inv(IM.covariance_matrix(d))
    centre = np.array([d["mean_km"]["east"], d["mean_km"]["north"]])
    for f in ell:
        ring = np.array(f["geometry"]["coordinates"][0])
        e, n = IM.east_north_km(ring[:, 1], ring[:, 0], *nom)
        dxy = np.vstack([e, n]) - centre[:, None]
        k = np.sqrt(np.einsum("in,ij,jn->n", dxy, cov_inv, dxy))
        np.testing.assert_allclose(k, f["properties"]["mahalanobis_radius"], rtol=1e-6)
    names = set(_kml_placemarks(tmp_path / "impacts.kml"))
    assert {"ellipse 1 sigma", "ellipse 2 sigma", "ellipse 3 sigma", "ellipse 50 %",
            "ellipse 90 %", "ellipse 99 %", "launch site"} <= names


# ---------------------------------------------------------------------------------------------
# polygons as written: the wide box of the range-safety issue, from Esrange

WIDE_BOX = {"name": "wide box", "latitude_deg": [60.0, 60.0, 75.0, 75.0],
            "longitude_deg": [-100.0, 100.0, 100.0, -100.0]}


@pytest.mark.parametrize("longitude,outside", [(None, False), (150.0, True)])
def test_wide_box_from_esrange_counts_what_it_says(tmp_path, longitude, outside):
    """Oracle: matplotlib.path.Path on the box's vertices as written (longitudes -100 .. 100,
    latitudes 60 .. 75: 200 deg wide through Greenwich) for the same impacts: from Esrange
    (21.1 E) every impact is inside, from Esrange moved to 150 E every one is outside; before,
    the box was turned into the 160 deg box through the antimeridian and both counts were
    wrong. impacts.geojson writes the polygon tested: the same vertices."""
    from matplotlib.path import Path

    from lhvts.commands.montecarlo import write_outputs
    from lhvts.studies.montecarlo import run_montecarlo
    raw = tomllib.loads(builtin_path("vsb30-esrange").read_text(encoding="utf-8"))
    raw["range_safety"] = WIDE_BOX
    if longitude is not None:
        raw["launch"]["longitude_deg"] = longitude
    r = run_montecarlo(mission_from_dict(raw, source="esrange.toml"), 6, seed=2,
                       method="adaptive", progress=False)
    st = r.statistics()
    p = st["impact_dispersion"]["probability_outside_polygon"]
    lat, lon = r.impact_points()
    inside = Path(np.column_stack([WIDE_BOX["longitude_deg"], WIDE_BOX["latitude_deg"]])
                  ).contains_points(np.column_stack([lon, lat]))
    assert len(lat) == p["impacts"] == 6
    assert p["outside"] == int((~inside).sum()) == (6 if outside else 0)
    write_outputs(r, st, tmp_path, "csv", plots=False)
    doc = _strict((tmp_path / "impacts.geojson").read_text())
    ring = [f for f in doc["features"] if f["properties"]["name"] == "wide box"][0]
    ring = ring["geometry"]["coordinates"][0]
    assert ring == [[x, y] for x, y in zip(WIDE_BOX["longitude_deg"] + [-100.0],
                                           WIDE_BOX["latitude_deg"] + [60.0])]
