"""Wind weighting (``lhvts wind-weighting``, ``lhvts.studies.windweight``).

Oracles, all flown by ``lhvts.simulate`` apart from the study: superposition (a small uniform
wind displaces the impact by the sum of the layers' unit displacements, within 2 %); a wind in
one layer only is predicted by that layer's factor (2 %); the corrected launcher settings, flown
again with the day's wind, land within the tolerance of the no-wind impact (GeographicLib
distance); the tilt vector crossing the vertical turns the azimuth by 180 deg.
"""

import dataclasses
import json
import math
import subprocess
import sys

import numpy as np
import pytest

import lhvts
from lhvts.studies import windweight as W

LAYERS = (0.0, 500.0, 2000.0, 5000.0, 15000.0, 80000.0)
MISSION = "vsb30-esrange"       # a rigid body: the wind response of a stable rocket


def _fly(mission, east=None, north=None, el=None, az=None):
    env = dataclasses.replace(mission.environment, wind=east, wind_north=north)
    la = mission.launch
    la = dataclasses.replace(la, elevation_deg=la.elevation_deg if el is None else el,
                             azimuth_deg=la.azimuth_deg if az is None else az)
    return lhvts.simulate(dataclasses.replace(mission, environment=env, launch=la),
                          record=False).summary()["impact"]


@pytest.fixture(scope="module")
def study():
    m = lhvts.load_mission(MISSION)
    east, north = W._table([0, 3000, 10000, 20000], [3, 6, 10, 4]), W._table([0, 3000, 10000, 20000], [-2, 1, 3, 0])
    sounding = type("S", (), {})()
    sounding.altitude_m = np.array([0, 3000, 10000, 20000.0])
    sounding.east_mps = np.array([3, 6, 10, 4.0])
    sounding.north_mps = np.array([-2, 1, 3, 0.0])
    return m, (east, north), W.wind_weighting(m, sounding, layers=LAYERS)


def _local(origin, p):
    pyproj = pytest.importorskip("pyproj")
    az, _, s = pyproj.Geod(ellps="WGS84").inv(origin["longitude_deg"], origin["latitude_deg"],
                                              p["longitude_deg"], p["latitude_deg"])
    return np.array([s * math.sin(math.radians(az)), s * math.cos(math.radians(az))])


def test_factors_sum_to_one_and_superpose_for_a_small_uniform_wind(study):
    m, _, r = study
    assert sum(L["weight_east"] for L in r["layers"]) == pytest.approx(1.0, abs=1e-12)
    assert sum(L["weight_north"] for L in r["layers"]) == pytest.approx(1.0, abs=1e-12)
    flown = _local(r["nominal_impact"], _fly(m, W._table([0, 1e6], [1.0, 1.0])))
    predicted = 1.0 * np.sum([L["displacement_per_mps_east_wind_m"] for L in r["layers"]], axis=0)
    assert np.hypot(*(predicted - flown)) < 0.02 * np.hypot(*flown)


def test_a_one_layer_wind_is_predicted_by_that_layers_factor(study):
    m, _, r = study
    L = r["layers"][1]                                   # 500 - 2000 m
    flown = _local(r["nominal_impact"], _fly(m, *W._layer_wind(500.0, 2000.0, 0.0, 3.0)))
    predicted = 3.0 * np.array(L["displacement_per_mps_north_wind_m"])
    assert np.hypot(*(predicted - flown)) < 0.02 * np.hypot(*flown)


def test_corrected_settings_land_within_the_tolerance(study):
    m, (east, north), r = study
    assert r["converged"] and r["go"], r["reasons"]
    c = r["corrected"]
    flown = _fly(m, east, north, c["elevation_deg"], c["azimuth_deg"])
    assert np.hypot(*_local(r["nominal_impact"], flown)) <= r["tolerance_m"]
    u = r["uncorrected_impact"]
    assert math.hypot(u["east_m"], u["north_m"]) > 10 * r["tolerance_m"]   # the wind mattered


def test_tilt_across_the_vertical_turns_the_azimuth():
    el, az = W._settings_of(W._tilt_of(89.0, 10.0) + W._tilt_of(88.0, 190.0), 10.0)
    assert el == pytest.approx(89.0) and az == pytest.approx(190.0)


def test_cli_json_keys_and_no_go_outside_the_launcher_limits(tmp_path):
    snd = tmp_path / "s.csv"
    snd.write_text("altitude_m,speed_mps,direction_deg\n0,8,90\n5000,15,80\n20000,5,90\n")
    p = subprocess.run([sys.executable, "-m", "lhvts", "wind-weighting", MISSION, "--sounding", str(snd),
                        "--layers", ",".join(str(x) for x in LAYERS), "--json", "--no-plots"],
                       capture_output=True, text=True, timeout=900)
    assert p.returncode == 0, p.stderr
    d = json.loads(p.stdout)
    for k in ("layers", "ballistic_wind", "nominal_impact", "uncorrected_impact", "corrected_impact",
              "corrected", "go", "reasons"):
        assert k in d
    assert set(d["layers"][0]) >= {"altitude_bottom_m", "altitude_top_m", "weight_east", "weight_north"}
    lim = W._limits(None, {"elevation_max_deg": d["corrected"]["elevation_deg"] - 0.5})
    go, reasons = W.go_no_go(lhvts.load_mission(MISSION), d["corrected"], d["corrected_impact"], lim, True)
    assert not go and "above the launcher's maximum" in reasons[0]
