"""Bank schedule (issue 13): `[guidance.bank_schedule]` and the `bank_schedule` action, beside the
`bank_deg:` action the mirror and heading-equation oracles of tests/test_3d_oracles.py check."""

from __future__ import annotations

import numpy as np
import pytest

from lhvts.errors import InputError
from lhvts.flight import simulate
from lhvts.input import mission_from_dict
from test_3d_oracles import GLIDE_ENV, GLIDE_SITES, GLIDE_STATE, GLIDER, _glide_mission, _numbers


def _raw(do, site, guidance=None, output_step=1.0):
    """The glide mission of tests/test_3d_oracles.py as a raw mission table, with ``guidance``."""
    lat, lon, hd = site
    st = dict(GLIDE_STATE, latitude_deg=lat, longitude_deg=lon, heading_deg=hd)
    raw = {"mission": {"name": "glide"}, "environment": dict(GLIDE_ENV), "initial_state": st,
           "integrator": {"method": "rk4", "step_s": 0.01, "output_step_s": output_step,
                          "max_time_s": 600.0},
           "stage": [GLIDER], "event": [{"when": "time:0", "do": ["alpha_deg:2"] + list(do)}]}
    if guidance:
        raw["guidance"] = guidance
    return raw


def _schedule_mission(times, banks, site=GLIDE_SITES[1], output_step=1.0):
    return mission_from_dict(_raw(["bank_schedule"], site, {"bank_schedule": {
        "time_s": times, "bank_deg": banks}}, output_step), source="glide.toml")


def test_constant_schedule_is_the_bank_action():
    """Oracle: the definition. A schedule holding 20 deg flies the bank_deg:20 flight (the
    schedule's only other point, at 1000 s, lies after the flight's end): every summary number
    equal to 1e-12 relative."""
    a = simulate(_schedule_mission([0.0, 1000.0], [20.0, 20.0])).summary()
    b = simulate(_glide_mission(["bank_deg:20"], GLIDE_SITES[1])).summary()
    na, nb = _numbers(a), _numbers(b)
    assert na.keys() == nb.keys()
    for k in na:
        x, y = na[k], nb[k]
        if x is None or y is None:
            assert x is None and y is None, k
        else:
            assert x == pytest.approx(y, rel=1e-12, abs=1e-9), k


def test_schedule_is_flown_between_its_points():
    """Oracle: linear interpolation (numpy.interp) of the schedule: the history's bank_deg at
    every sample, the schedule's points landed on (a sample there), and a ramp to the right
    turns the glider right (crossrange > 0) while its mirror image turns it left as much."""
    times, banks = [0.0, 30.0, 90.0], [0.0, 25.0, -10.0]
    tr = simulate(_schedule_mission(times, banks, output_step=0.5))
    t = np.asarray(tr["time_s"])
    np.testing.assert_allclose(tr["bank_deg"], np.interp(t, times, banks), rtol=0, atol=1e-12)
    right = simulate(_schedule_mission([0.0, 60.0], [0.0, 30.0])).summary()
    left = simulate(_schedule_mission([0.0, 60.0], [0.0, -30.0])).summary()
    assert right["impact"]["crossrange_m"] > 1e3
    assert left["impact"]["crossrange_m"] == pytest.approx(-right["impact"]["crossrange_m"],
                                                           rel=1e-6)


def test_bank_schedule_inputs_are_checked():
    """Bad input: the action without its table, a bank beyond 180 deg (InputError naming the
    key)."""
    with pytest.raises(InputError, match="bank_schedule"):
        mission_from_dict(_raw(["bank_schedule"], GLIDE_SITES[0]), source="glide.toml")
    with pytest.raises(InputError, match="guidance.bank_schedule.bank_deg"):
        mission_from_dict(_raw(["bank_schedule"], GLIDE_SITES[0], {"bank_schedule": {
            "time_s": [0.0, 10.0], "bank_deg": [0.0, 200.0]}}), source="glide.toml")
