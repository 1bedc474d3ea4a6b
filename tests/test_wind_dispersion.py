"""The wind's dispersion parameters: environment.wind_scale, wind_bias_east_mps,
wind_bias_north_mps (the flown wind = scale * profile + bias).

Oracles: the same mission with the transformed wind table written out (bit for bit); the
defaults change nothing (bit for bit); a Monte Carlo dispersing the east bias spreads the impact
east-west and ranks the bias as the influential parameter.
"""

import pytest

import lhvts

BASE = {"integrator.method": "adaptive"}
WIND = {"altitude_m": [0.0, 5000.0, 15000.0], "east_mps": [3.0, 8.0, 2.0], "north_mps": [-1.0, 2.0, 0.0]}


def _impact(over):
    s = lhvts.simulate("vsb30-v07", overrides={**BASE, **over}, record=False).summary()
    return s["impact"]["latitude_deg"], s["impact"]["longitude_deg"], s["apogee"]["altitude_m"]


def test_defaults_fly_the_profile_unchanged():
    a = _impact({"environment.wind": WIND})
    b = _impact({"environment.wind": WIND, "environment.wind_scale": 1.0,
                 "environment.wind_bias_east_mps": 0.0, "environment.wind_bias_north_mps": 0.0})
    assert a == b


def test_scale_and_bias_fly_as_the_transformed_table():
    a = _impact({"environment.wind": WIND, "environment.wind_scale": 1.5,
                 "environment.wind_bias_east_mps": 2.0, "environment.wind_bias_north_mps": -1.0})
    written = {"altitude_m": WIND["altitude_m"],
               "east_mps": [1.5 * v + 2.0 for v in WIND["east_mps"]],
               "north_mps": [1.5 * v - 1.0 for v in WIND["north_mps"]]}
    assert a == _impact({"environment.wind": written})


def test_a_bias_alone_is_a_constant_wind():
    a = _impact({"environment.wind_bias_east_mps": 4.0})
    assert a == _impact({"environment.wind": {"altitude_m": [0.0], "east_mps": [4.0]}})
    assert a != _impact({})


def test_monte_carlo_disperses_the_east_bias():
    """Oracle: the same study without the bias dispersed; an east wind moves an eastward
    flight's impact along its track, so the downrange spread grows and the bias is ranked."""
    import tomllib

    from lhvts.input import builtin_path, mission_from_dict
    raw = tomllib.loads(builtin_path("vsb30-v07").read_text())
    raw.setdefault("integrator", {})["method"] = "adaptive"
    plain = mission_from_dict(raw, source="v07-plain")
    raw["dispersion"]["environment.wind_bias_east_mps"] = {"sigma": 20.0}
    windy = mission_from_dict(raw, source="v07-windy")
    a = lhvts.montecarlo(plain, n=60, seed=3)
    b = lhvts.montecarlo(windy, n=60, seed=3)
    assert b.column("impact.downrange_m")[b.ok].std() > a.column("impact.downrange_m")[a.ok].std()
    ranked = [r["parameter"] for r in b.sensitivity()["impact_downrange_m"]["ranking"]]
    assert "environment.wind_bias_east_mps" in ranked
