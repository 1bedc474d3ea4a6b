"""The day's atmosphere (NRLMSISE-00, core.msisatm) and the atmosphere's dispersion
(environment.density_scale, environment.temperature_offset_K).

Oracles: pymsis (the NRL Fortran model) evaluated directly at altitudes off the table grid, for
the flown temperature and density of a flight's history; the hydrostatic equation
d p / dz = -rho g on the flown profile below 80 km; the closed forms of the dispersion at one
state (density x scale; temperature + offset at constant pressure: density rho T / (T + dT), the
speed of sound sqrt(gamma R (T + dT)), so the Mach number and dynamic pressure of a given
velocity follow); the input rules (exit 2 naming the key).
"""

import math

import numpy as np
import pytest

import lhvts
from lhvts.errors import InputError
from lhvts.io.mission import mission_from_dict

pymsis = pytest.importorskip("pymsis")

WOOMERA = {"latitude_deg": -30.95, "longitude_deg": 136.5}     # HyShot II's range
DATE = "2002-07-30T00:00"                                      # HyShot II's day (UTC)
R_AIR = 8314.32 / 28.9644
G0, R0 = 9.80665, 6356766.0


def _raw(env=None, alt=80e3, fpa=-60.0, speed=2000.0):
    """A ballistic body falling from alt through the atmosphere (no rotation, still air)."""
    return {"environment": {"atmosphere": "nrlmsise00", "date_utc": DATE, "rotation": False,
                            **(env or {})},
            "initial_state": {"altitude_m": alt, "speed_mps": speed,
                              "flight_path_angle_deg": fpa, **WOOMERA},
            "integrator": {"max_time_s": 60.0, "output_step_s": 0.5},
            "stage": [{"name": "b", "inert_mass_kg": 400.0,
                       "aero": {"reference_area_m2": 0.1, "cd": {"mach": [0], "value": [0.3]}}}]}


def _msis(z_m, f107=150.0, f107a=150.0, ap=4.0):
    out = pymsis.msis.calculate(np.datetime64(DATE), WOOMERA["longitude_deg"],
                                WOOMERA["latitude_deg"], np.asarray(z_m) / 1e3, [f107], [f107a],
                                [[ap] * 7], version=0)
    out = np.asarray(out, float).reshape(-1, out.shape[-1])
    return out[:, pymsis.Variable.TEMPERATURE], out[:, pymsis.Variable.MASS_DENSITY]


@pytest.fixture(scope="module")
def fall():
    return lhvts.simulate(mission_from_dict(_raw()))


def test_flown_temperature_and_density_are_nrlmsise00(fall):
    """Oracle: pymsis at the history's own altitudes (off the table grid): temperature within
    0.2 K (the offset to US 1976 interpolated linearly over 250 m), density within 0.3 %
    (ln rho linear between the grid points)."""
    z = np.asarray(fall["altitude_m"])
    keep = (z > 1000.0) & (z < 80e3)
    assert keep.sum() > 20
    t_m, rho_m = _msis(z[keep])
    assert np.max(np.abs(np.asarray(fall["temperature_K"])[keep] - t_m)) < 0.2
    rho = np.asarray(fall["density_kgpm3"])[keep]
    assert np.max(np.abs(rho / rho_m - 1.0)) < 3e-3


def test_flown_profile_is_hydrostatic(fall):
    """Oracle: dp/dz = -rho g(z) (g of the standards' geopotential) on the flown pressure and
    density below 80 km, by finite differences between history samples, within 1 %."""
    z = np.asarray(fall["altitude_m"])
    p = np.asarray(fall["pressure_Pa"])
    rho = np.asarray(fall["density_kgpm3"])
    keep = (z > 2000.0) & (z < 75e3)
    z, p, rho = z[keep], p[keep], rho[keep]
    mid = 0.5 * (z[1:] + z[:-1])
    g = G0 * (R0 / (R0 + mid)) ** 2
    dlnp = np.diff(np.log(p)) / np.diff(z)
    rho_mid = np.sqrt(rho[1:] * rho[:-1])
    p_mid = np.sqrt(p[1:] * p[:-1])
    assert np.max(np.abs(-dlnp * p_mid / (rho_mid * g) - 1.0)) < 0.01


def test_indices_change_the_thermosphere_only():
    """Oracle: NRLMSISE-00's solar-flux dependence: at 300 km the density at F10.7 = 250 is
    several times the one at 70 (pymsis directly), and the flown atmosphere follows it; below
    30 km the indices change the density by under 1 %."""
    from lhvts.core import msisatm
    from lhvts.core.atmosphere import MODEL_CODES
    from lhvts.core import soundatm
    us76 = MODEL_CODES["us1976"]
    lo = msisatm.tables(us76, DATE, -30.95, 136.5, 70.0, 70.0, 4.0)
    hi = msisatm.tables(us76, DATE, -30.95, 136.5, 250.0, 250.0, 4.0)
    ratio = soundatm.evaluate(us76, *hi, 300e3)[2] / soundatm.evaluate(us76, *lo, 300e3)[2]
    want = _msis([300e3], 250, 250)[1][0] / _msis([300e3], 70, 70)[1][0]
    assert ratio == pytest.approx(want, rel=1e-5)
    assert ratio > 3.0
    for z in np.arange(0.0, 30e3, 1000.0):
        low = soundatm.evaluate(us76, *hi, z)[2] / soundatm.evaluate(us76, *lo, z)[2]
        assert abs(low - 1.0) < 0.01


@pytest.mark.parametrize("atmosphere", ["us1976", "nrlmsise00"])
def test_density_scale_and_temperature_offset_closed_forms(atmosphere):
    """Oracle: at the first history sample (the same state in both flights): density x 1.07 and
    the dynamic pressure with it; +12 K at the model's pressure: density rho T / (T + 12), speed
    of sound x sqrt((T + 12) / T), so Mach / sqrt(...)."""
    env = {"atmosphere": atmosphere} if atmosphere != "nrlmsise00" else {}
    base = _raw(env)
    if atmosphere != "nrlmsise00":
        base["environment"].pop("date_utc")
    ref = lhvts.simulate(mission_from_dict(base))
    scaled = _raw({**env, "density_scale": 1.07})
    hot = _raw({**env, "temperature_offset_K": 12.0})
    for raw in (scaled, hot):
        if atmosphere != "nrlmsise00":
            raw["environment"].pop("date_utc")
    a = lhvts.simulate(mission_from_dict(scaled))
    b = lhvts.simulate(mission_from_dict(hot))
    t0 = ref["temperature_K"][0]
    assert a["density_kgpm3"][0] == pytest.approx(1.07 * ref["density_kgpm3"][0], rel=1e-12)
    assert a["dynamic_pressure_Pa"][0] == pytest.approx(1.07 * ref["dynamic_pressure_Pa"][0],
                                                        rel=1e-12)
    assert a["temperature_K"][0] == pytest.approx(t0, rel=1e-14)
    assert b["temperature_K"][0] == pytest.approx(t0 + 12.0, rel=1e-14)
    assert b["pressure_Pa"][0] == pytest.approx(ref["pressure_Pa"][0], rel=1e-14)
    assert b["density_kgpm3"][0] == pytest.approx(ref["density_kgpm3"][0] * t0 / (t0 + 12.0),
                                                  rel=1e-12)
    assert b["mach"][0] == pytest.approx(ref["mach"][0] / math.sqrt((t0 + 12.0) / t0), rel=1e-12)


def test_dispersion_defaults_fly_the_model_bit_for_bit():
    """Oracle: density_scale = 1 and temperature_offset_K = 0 written out change nothing, to the
    last bit (the formulas are exact at 1 and 0)."""
    raw = _raw()
    ref = lhvts.simulate(mission_from_dict(raw)).summary()
    raw["environment"].update(density_scale=1.0, temperature_offset_K=0.0)
    same = lhvts.simulate(mission_from_dict(raw)).summary()
    assert same["impact"] == ref["impact"]
    assert same["final"] == ref["final"]


@pytest.mark.parametrize("env, key, words", [
    ({"date_utc": None}, "environment.date_utc", "required"),
    ({"date_utc": "30 July 2002"}, "environment.date_utc", "ISO 8601"),
    ({"date_utc": "3002-07-30"}, "environment.date_utc", "outside"),
    ({"f107_sfu": 20.0}, "environment.f107_sfu", ">= 50"),
    ({"atmosphere": "us1976", "date_utc": None, "ap_index": 10.0}, "environment.ap_index",
     "nrlmsise00"),
    ({"density_scale": 0.0}, "environment.density_scale", "> 0"),
])
def test_bad_atmosphere_input_names_the_key(env, key, words):
    """Oracle: the input rules: one InputError naming the key and what is wrong."""
    raw = _raw()
    for k, v in env.items():
        if v is None:
            raw["environment"].pop(k, None)
        else:
            raw["environment"][k] = v
    with pytest.raises(InputError) as e:
        mission_from_dict(raw, source="m.toml")
    assert e.value.key == key
    assert words in str(e.value)


def test_sounding_blends_into_nrlmsise00():
    """Oracle: the blend rule (model page): the sounding's temperatures at its levels exactly,
    NRLMSISE-00's temperature from 5 km above its top (pymsis directly), and in between the
    offset to MSIS falling linearly; the pressure continuous and hydrostatic across the band
    (dp/dz = -rho g within 1 %)."""
    from lhvts.core import msisatm, soundatm
    from lhvts.core.atmosphere import MODEL_CODES
    us76 = MODEL_CODES["us1976"]
    base = msisatm.tables(us76, DATE, -30.95, 136.5, 150.0, 150.0, 4.0)
    levels = np.array([0.0, 5000.0, 12000.0, 20000.0])
    temps = np.array([285.0, 250.0, 215.0, 205.0])
    tabs = soundatm.tables(us76, levels, temps, None, base=base)
    for z, t in zip(levels, temps):
        assert soundatm.evaluate(us76, *tabs, z)[0] == pytest.approx(t, abs=1e-9)
    for z in (25e3, 40e3, 90e3, 300e3):
        assert soundatm.evaluate(us76, *tabs, z)[0] == pytest.approx(_msis([z])[0][0], abs=0.2)
    t_mid = soundatm.evaluate(us76, *tabs, 22.5e3)[0]
    assert t_mid == pytest.approx(_msis([22.5e3])[0][0] + 0.5 * (205.0 - _msis([20e3])[0][0]),
                                  abs=0.3)
    zs = np.arange(15e3, 30e3, 250.0)
    st = np.array([soundatm.evaluate(us76, *tabs, z) for z in zs])
    g = G0 * (R0 / (R0 + 0.5 * (zs[1:] + zs[:-1]))) ** 2
    dp = np.diff(st[:, 1]) / np.diff(zs)
    rho_mid = 0.5 * (st[1:, 2] + st[:-1, 2])
    assert np.max(np.abs(-dp / (rho_mid * g) - 1.0)) < 0.01
