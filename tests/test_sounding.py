"""Soundings (``lhvts.input.sounding``).

Oracles: the University of Wyoming listing of station 72493 (Oakland) at 00Z 26 Sep 2001 (four of
its published levels, tests/fixtures/soundings/oak_2001092600.txt) parses to the published
numbers, with the wind's components by hand (a wind FROM 285 deg at 6 kt blows toward 105 deg)
and the geometric altitude from the geopotential one by z = r H / (r - H); the speed/direction
and east/north forms of the same wind are the same sounding; bad files exit 2 naming the file
and the column.
"""

import math
from pathlib import Path

import numpy as np
import pytest

from lhvts.errors import InputError
from lhvts.input.sounding import KNOT_MPS, read_sounding

FIX = Path(__file__).parent / "fixtures" / "soundings"


def test_wyoming_listing_parses_to_the_published_values():
    s = read_sounding(FIX / "oak_2001092600.txt")
    assert s.altitude_m.size == 4
    r = 6356766.0
    assert s.altitude_m[1] == pytest.approx(r * 126.0 / (r - 126.0), abs=1e-9)
    assert s.altitude_m[3] == pytest.approx(16510.0 * r / (r - 16510.0), abs=1e-9)
    v = 6 * 1852.0 / 3600.0
    assert s.east_mps[1] == pytest.approx(v * math.sin(math.radians(105.0)), abs=1e-12)
    assert s.north_mps[1] == pytest.approx(v * math.cos(math.radians(105.0)), abs=1e-12)
    assert s.temperature_K[2] == pytest.approx(-62.7 + 273.15)
    assert s.pressure_Pa[0] == pytest.approx(101400.0)
    assert KNOT_MPS == pytest.approx(0.514444, abs=1e-6)


def test_speed_direction_and_east_north_forms_agree(tmp_path):
    a = tmp_path / "a.csv"
    a.write_text("altitude_m,speed_mps,direction_deg\n0,10,270\n1000,10,0\n2000,5,135\n")
    b = tmp_path / "b.csv"
    h = 5 / math.sqrt(2)
    b.write_text(f"altitude_m,east_mps,north_mps\n0,10,0\n1000,0,-10\n2000,{-h!r},{h!r}\n")
    sa, sb = read_sounding(a), read_sounding(b)
    np.testing.assert_allclose(sa.east_mps, sb.east_mps, atol=1e-12)
    np.testing.assert_allclose(sa.north_mps, sb.north_mps, atol=1e-12)
    e, n = sa.wind_at([500.0, 5000.0])
    assert e[0] == pytest.approx(5.0) and n[1] == pytest.approx(h)   # linear; held above the top


@pytest.mark.parametrize("text, key, what", [
    ("altitude_m,east_mps,north_mps\n0,1,1\n0,2,2\n", "altitude_m", "increase strictly"),
    ("altitude_m,east_mps\n0,1\n", "east_mps", "expected the columns"),
    ("height,east_mps,north_mps\n0,1,1\n", "altitude_m", "no altitude_m column"),
    ("altitude_m,east_mps,north_mps\n0,x,1\n", "east_mps", "not a number"),
    ("altitude_m,speed_mps,direction_deg\n0,-1,10\n", "speed_mps", "negative"),
])
def test_bad_sounding_names_the_file_and_column(tmp_path, text, key, what):
    p = tmp_path / "s.csv"
    p.write_text(text)
    with pytest.raises(InputError) as e:
        read_sounding(p)
    assert e.value.key == key and what in e.value.reason and str(p) == e.value.file


def _mission_with(tmp_path, env_lines: str):
    from lhvts.input import builtin_path
    text = builtin_path("vsb30-v07").read_text()
    text = text.replace("[environment]\n", "[environment]\n" + env_lines + "\n", 1)
    p = tmp_path / "m.toml"
    p.write_text(text)
    return p


def test_a_sounding_flies_as_the_same_wind_table(tmp_path):
    """Oracle: the mission with the wind as an [environment] wind table (the same levels and
    values): the same flight, bit for bit."""
    import lhvts
    (tmp_path / "s.csv").write_text("altitude_m,speed_mps,direction_deg\n0,5,270\n3000,12,225\n12000,20,180\n")
    e, n = read_sounding(tmp_path / "s.csv").wind_at([0.0, 3000.0, 12000.0])
    a = lhvts.simulate(_mission_with(tmp_path, 'sounding = "s.csv"'), overrides={"integrator.method": "adaptive"},
                       record=False).summary()
    table = (f"wind = {{ altitude_m = [0.0, 3000.0, 12000.0], east_mps = {[float(x) for x in e]}, "
             f"north_mps = {[float(x) for x in n]} }}")
    b = lhvts.simulate(_mission_with(tmp_path, table), overrides={"integrator.method": "adaptive"},
                       record=False).summary()
    assert a["impact"]["latitude_deg"] == b["impact"]["latitude_deg"]
    assert a["impact"]["longitude_deg"] == b["impact"]["longitude_deg"]
    assert a["impact"]["crossrange_m"] != 0.0


def test_sounding_with_wind_or_missing_file_is_refused(tmp_path):
    import lhvts
    (tmp_path / "s.csv").write_text("altitude_m,east_mps,north_mps\n0,1,1\n")
    with pytest.raises(InputError, match="not both"):
        lhvts.load_mission(_mission_with(tmp_path, 'sounding = "s.csv"\nwind = { altitude_m = [0.0], east_mps = [1.0] }'))
    with pytest.raises(InputError) as e:
        lhvts.load_mission(_mission_with(tmp_path, 'sounding = "nope.csv"'))
    assert e.value.key == "environment.sounding" and "not found" in e.value.reason
