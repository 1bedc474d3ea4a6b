"""A sounding's temperature and pressure in place of the standard atmosphere (core.soundatm).

Oracles: the Oakland sounding's own values (tests/fixtures/soundings/oak_2001092600.txt: its
temperatures at its levels exactly; its measured pressures from the hydrostatic integration of
its temperatures within 1 %, the error of a linear temperature between four sparse levels); the
hydrostatic equation d ln p / dz = -g / (R T) and the ideal gas law rho = p / (R T) on the flown
history (finite differences between samples); the standard model itself 5 km above the
sounding's top (temperature) and its shape (pressure scaled by one constant); a sounding equal
to the standard atmosphere flies the standard flight.
"""

import math
from pathlib import Path

import numpy as np
import pytest

import lhvts
from lhvts.core import soundatm as S
from lhvts.core.atmosphere import MODEL_CODES, atmosphere_state
from lhvts.input import builtin_path, mission_from_dict
from lhvts.input.sounding import read_sounding

OAK = Path(__file__).parent / "fixtures" / "soundings" / "oak_2001092600.txt"
US76 = MODEL_CODES["us1976"]
R_AIR = 8314.32 / 28.9644
G0, R0 = 9.80665, 6356766.0


def _mission(sounding: Path, atmosphere="us1976"):
    import tomllib
    raw = tomllib.loads(builtin_path("vsb30-v07").read_text())
    raw.setdefault("integrator", {})["method"] = "adaptive"
    raw["environment"]["atmosphere"] = atmosphere
    raw["environment"]["sounding"] = str(sounding)
    return mission_from_dict(raw, source="sounding-atmosphere")


@pytest.fixture(scope="module")
def oak_tables():
    s = read_sounding(OAK)
    return s, S.tables(US76, s.altitude_m, s.temperature_K, s.pressure_Pa)


def test_oak_levels_keep_their_temperature_and_pressure(oak_tables):
    """Oracle: the fixture's temperatures at its levels (exact) and its pressures (1 %)."""
    s, (z, dT, ln_r) = oak_tables
    for zi, Ti, pi in zip(s.altitude_m, s.temperature_K, s.pressure_Pa):
        T, p, rho, a = S.evaluate(US76, z, dT, ln_r, zi)
        assert T == pytest.approx(Ti, abs=1e-9)
        assert p == pytest.approx(pi, rel=0.01)
        assert rho == pytest.approx(p / (R_AIR * T), rel=1e-12)
        assert a == pytest.approx(math.sqrt(1.4 * R_AIR * T), rel=1e-9)


def test_above_the_band_the_standard_returns(oak_tables):
    """Oracle: the standard's temperature from top + 5 km up, its pressure profile scaled by one
    constant ratio (continuous, hydrostatic)."""
    s, (z, dT, ln_r) = oak_tables
    top = s.altitude_m[-1] + S.BLEND_M
    ratios = []
    for h in (top, top + 3000.0, 40000.0, 70000.0):
        T, p, _, _ = S.evaluate(US76, z, dT, ln_r, h)
        Ts, ps, _, _ = atmosphere_state(US76, h, 0.0, 0.0)
        assert T == pytest.approx(Ts, abs=1e-9)
        ratios.append(p / ps)
    assert np.ptp(ratios) < 1e-12 and abs(ratios[0] - 1.0) < 0.05


def test_flown_history_is_hydrostatic_and_follows_the_sounding(tmp_path):
    """Oracles: d ln p / dz = -g / (R T) between consecutive history samples (trapezoid in 1/T,
    exact to O(dz^2)); rho = p / (R T); the history's temperature is the sounding's linear
    profile below its top; the kernel's values are core.soundatm.evaluate's."""
    s = read_sounding(OAK)
    c = lhvts.simulate(_mission(OAK)).columns
    h, T, p, rho = (c[k] for k in ("altitude_m", "temperature_K", "pressure_Pa", "density_kgpm3"))
    up = np.nonzero((h > 50.0) & (h < 60000.0))[0]
    up = up[np.diff(up, append=up[-1] + 2) == 1]           # consecutive pairs
    up = up[np.abs(h[up + 1] - h[up]) > 20.0]
    assert up.size > 30
    dz = h[up + 1] - h[up]
    g = lambda x: G0 * (R0 / (R0 + x)) ** 2                # noqa: E731
    lhs = np.log(p[up + 1] / p[up]) / dz
    rhs = -0.5 * (g(h[up + 1]) / (R_AIR * T[up + 1]) + g(h[up]) / (R_AIR * T[up]))
    assert np.max(np.abs(lhs / rhs - 1.0)) < 2e-3
    low = h < 80000.0
    assert np.allclose(rho[low], p[low] / (R_AIR * T[low]), rtol=1e-12)
    inside = (h > s.altitude_m[0]) & (h < s.altitude_m[-1])
    assert np.max(np.abs(T[inside] - np.interp(h[inside], s.altitude_m, s.temperature_K))) < 1e-5
    z, dT, ln_r = S.tables(US76, s.altitude_m, s.temperature_K, s.pressure_Pa)
    for k in np.linspace(0, len(h) - 1, 25).astype(int):
        ev = S.evaluate(US76, z, dT, ln_r, h[k])
        assert (T[k], p[k]) == pytest.approx(ev[:2], rel=1e-12)


def test_a_standard_sounding_flies_the_standard_flight(tmp_path):
    """Oracle: the same wind without temperature and pressure (the standard atmosphere): a
    sounding of the standard's own values every 500 m flies the same apogee and impact within
    2 m (measured: 0.3 m and 4 mm; the standard's temperature is linear in geopotential, the
    sounding's in geometric altitude between the levels)."""
    zs = np.arange(0.0, 30001.0, 500.0)
    rows = ["altitude_m,east_mps,north_mps,temperature_K,pressure_Pa"]
    plain = ["altitude_m,east_mps,north_mps"]
    for zi in zs:
        T, p, _, _ = atmosphere_state(US76, float(zi), 0.0, 0.0)
        rows.append(f"{zi},2.0,1.0,{T!r},{p!r}")
        plain.append(f"{zi},2.0,1.0")
    a, b = tmp_path / "std.csv", tmp_path / "plain.csv"
    a.write_text("\n".join(rows) + "\n")
    b.write_text("\n".join(plain) + "\n")
    ma, mb = _mission(a), _mission(b)
    assert ma.sounding_atmosphere is not None and mb.sounding_atmosphere is None
    sa = lhvts.simulate(ma, record=False).summary()
    sb = lhvts.simulate(mb, record=False).summary()
    assert sa["apogee"]["altitude_m"] == pytest.approx(sb["apogee"]["altitude_m"], abs=2.0)
    assert sa["impact"]["downrange_m"] == pytest.approx(sb["impact"]["downrange_m"], abs=2.0)


def test_a_non_standard_model_warns_and_flies_its_own(tmp_path):
    """Oracle: the rule: the blend needs a standard model; an exponential atmosphere keeps its
    own and the summary says the sounding's temperature is not used."""
    m = _mission(OAK, atmosphere="exponential")
    assert m.sounding_atmosphere is None
    assert any("not used" in w for w in m.warnings)


def test_an_initial_mach_uses_the_sounding_speed_of_sound(tmp_path):
    """Oracle: Mach 2 at 10 km in a 250 K isothermal sounding is 2 sqrt(1.4 R 250) m/s (to
    1e-7: the 50 m table of the offset to a standard linear in geopotential, not geometric,
    altitude leaves about 1e-6 K)."""
    f = tmp_path / "iso.csv"
    f.write_text("altitude_m,east_mps,north_mps,temperature_K\n0,0,0,250\n20000,0,0,250\n")
    raw = {"environment": {"atmosphere": "us1976", "rotation": False, "sounding": str(f)},
           "initial_state": {"altitude_m": 10000.0, "mach": 2.0, "flight_path_angle_deg": -10.0},
           "integrator": {"max_time_s": 1.0, "output_step_s": 0.5},
           "stage": [{"name": "b", "inert_mass_kg": 10.0,
                      "aero": {"reference_area_m2": 0.01, "cd": {"mach": [0], "value": [0.3]}}}]}
    tr = lhvts.simulate(mission_from_dict(raw))
    speed = math.hypot(tr["velocity_east_mps"][0], tr["velocity_up_mps"][0])
    assert speed == pytest.approx(2.0 * math.sqrt(1.4 * R_AIR * 250.0), rel=1e-7)
    assert tr["temperature_K"][0] == pytest.approx(250.0, abs=1e-5)
