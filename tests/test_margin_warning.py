"""The static-margin warnings: from the flown margin (the summary's
stability.min_static_margin_powered_cal, the minimum over the powered flight after rail exit),
below 1 calibre (WARN_MARGIN_LOW) or negative (WARN_MARGIN_NEGATIVE), in every dynamic model
(the margin is the stack's data, not the model's)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import lhvts
from lhvts.io.mission import load_mission
from lhvts.spec import (Aero, Dynamics, Environment, Integrator, Launch, MassProperties,
                        Mission, Motor, Stage)

from helpers import table

CALISTO = Path(__file__).resolve().parent.parent / "examples" / "calisto.toml"
LOW = "below 1 calibre"
NEGATIVE = "statically unstable"
G0 = 9.80665
F_N, ISP_S, PROP_KG, INERT_KG = 3000.0, 190.0, 8.0, 12.0
X_INERT_M, X_PROP_M, S_M2 = 1.1, 1.4, 0.0079


def _rocket(x_cp, after="rigid"):
    """A small finned rocket: a constant-thrust motor (3000 N, Isp 190 s, 8 kg: 5 s), inert
    12 kg at 1.1 m, propellant at 1.4 m, launched at 85 deg from a 5 m rail."""
    motor = Motor(PROP_KG, constant_thrust_N=F_N, isp_s=ISP_S, propellant_cg_m=X_PROP_M,
                  propellant_inertia_transverse_kgm2=0.4, propellant_inertia_axial_kgm2=0.01)
    aero = Aero(S_M2, cd=table("mach", [0, 0.8, 1.2, 3], [0.45, 0.5, 0.7, 0.5]),
                cn_alpha_per_rad=20.0, x_cp_m=x_cp, cm_q_per_rad=-300.0)
    stage = Stage("rocket", INERT_KG, motor, aero,
                  mass_properties=MassProperties(X_INERT_M, 3.0, 0.02))
    return Mission(name="rocket", stages=(stage,), environment=Environment(),
                   launch=Launch(0.0, 85.0, 5.0, "east"),
                   integrator=Integrator(method="adaptive", output_step_s=0.1,
                                         max_time_s=400.0),
                   dynamics=Dynamics(after_rail=after))


def _margin_by_hand(t, x_cp):
    """(x_cp - x_cg(t)) / d: the propellant burned at F / (Isp g0) since ignition, x_cg the
    mass-weighted mean of the inert part and the propellant left, d = sqrt(4 S / pi)."""
    left = PROP_KG - F_N / (ISP_S * G0) * t
    x_cg = (INERT_KG * X_INERT_M + left * X_PROP_M) / (INERT_KG + left)
    return (x_cp - x_cg) / math.sqrt(4.0 * S_M2 / math.pi)


def _margin_warnings(s):
    return [w for w in s["warnings"] if "static margin" in w]


@pytest.mark.parametrize("after", ["rigid", "turning"])
def test_low_flown_margin_warns(after):
    """Oracle: the margin by hand. x_cp = 1.3 m is constant and the centre of mass moves forward
    as the propellant (aft of the inert part) burns, so the powered flight's smallest margin is
    at rail exit: (1.3 - x_cg(t_exit)) / 0.1003 m = 0.83 cal, below 1 calibre: warned once,
    in the rigid body and in the point mass alike."""
    s = lhvts.simulate(_rocket(1.3, after)).summary()
    t_exit = s["rail_exit"]["time_s"]
    st = s["stability"]
    assert st["min_static_margin_powered_time_s"] == pytest.approx(t_exit, abs=1e-9)
    assert st["min_static_margin_powered_cal"] == pytest.approx(_margin_by_hand(t_exit, 1.3),
                                                                rel=1e-9)
    assert 0.0 < st["min_static_margin_powered_cal"] < 1.0
    w = _margin_warnings(s)
    assert len(w) == 1 and LOW in w[0]


def test_negative_flown_margin_warns_unstable_only():
    """Oracle: by hand, x_cp = 1.0 m lies ahead of the centre of mass (1.1-1.22 m) all the
    powered flight: a negative margin, the 'unstable' warning alone (the point mass flies it)."""
    s = lhvts.simulate(_rocket(1.0, "turning")).summary()
    t_exit = s["rail_exit"]["time_s"]
    assert s["stability"]["min_static_margin_powered_cal"] == pytest.approx(
        _margin_by_hand(t_exit, 1.0), rel=1e-9)
    w = _margin_warnings(s)
    assert len(w) == 1 and NEGATIVE in w[0]


def test_stable_rocket_does_not_warn():
    """Oracle: by hand, x_cp = 1.8 m gives 5.8 cal at ignition, more later: no margin warning."""
    s = lhvts.simulate(_rocket(1.8)).summary()
    assert s["stability"]["min_static_margin_powered_cal"] > 5.0
    assert _margin_warnings(s) == []


def test_unflown_part_of_the_table_does_not_warn():
    """Oracle: the margin is the flown one. An x_cp table that moves forward to 1.0 m (negative
    margin) only beyond Mach 3, where this rocket never flies (its summary's max Mach is below
    3), gives no warning; the same table reaching 1.0 m at Mach 1 does warn."""
    far = table("mach", [0.0, 3.0, 10.0], [1.8, 1.8, 1.0])
    s = lhvts.simulate(_rocket(far)).summary()
    assert s["max_mach_ascent"]["value"] < 3.0
    assert _margin_warnings(s) == []
    near = table("mach", [0.0, 0.3, 1.0, 10.0], [1.8, 1.8, 1.0, 1.0])
    s = lhvts.simulate(_rocket(near, "turning")).summary()
    assert s["max_mach_ascent"]["value"] > 1.0
    assert len(_margin_warnings(s)) == 1


def test_calisto_does_not_warn():
    """Oracle: RocketPy's Calisto leaves the rail with a 2.28-calibre margin that grows as its
    motor burns (its published flight): no margin warning."""
    s = lhvts.simulate(load_mission(CALISTO)).summary()
    assert s["stability"]["min_static_margin_powered_cal"] > 2.0
    assert _margin_warnings(s) == []


def test_point_mass_margin_minimum_inside_a_step():
    """Oracle: the margin by hand at the time the flight passes Mach 0.9 (its recorded history,
    interpolated). x_cp falls with Mach to 1.6 m at Mach 0.9 and rises again while the centre of
    mass moves forward slowly, so the powered flight's smallest margin is at that kink, inside
    an integrator step: the point mass, which searches it without locating it, finds it within
    1e-3 s of the history's Mach-0.9 time and its value, the margin at x_cp = 1.6 m, within
    1e-6 calibre."""
    dip = table("mach", [0.0, 0.9, 3.0], [1.8, 1.6, 1.8])
    f = lhvts.simulate(_rocket(dip, "turning"))
    st = f.summary()["stability"]
    t_kink = float(np.interp(0.9, f["mach"][:40], f["time_s"][:40]))
    assert f["mach"][:40].max() > 0.9 and t_kink < PROP_KG / (F_N / (ISP_S * G0))
    t = st["min_static_margin_powered_time_s"]
    assert t == pytest.approx(t_kink, abs=1e-3)
    assert st["min_static_margin_powered_cal"] == pytest.approx(_margin_by_hand(t, 1.6),
                                                                abs=1e-6)
