"""Stability from geometry (lhvts.geometry_aero, [stage.geometry]) against Barrowman's printed
worked examples, RocketPy's published Calisto values, closed forms and brute-force integrals;
and the Calisto example mission (examples/calisto.toml) flown still and in wind."""

from __future__ import annotations

import copy
import math
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

import lhvts
from lhvts import geometry_aero as ga
from lhvts.errors import InputError
from lhvts.input import apply_overrides, load_mission, mission_from_dict



def _ref(d):
    return math.pi * d * d / 4.0, d


def _rel(a, b):
    return abs(a - b) / abs(b)


# ---------------------------------------------------------------------------------------------
# Barrowman's worked examples. Printed values (3 figures, slide-rule) from J. S. Barrowman,
# "Calculating the Center of Pressure of a Model Rocket", Centuri TIR-33, 1970, pp. 21-22
# (Javelin) and pp. 27-29 (Arcon-Hi), and J. S. and J. A. Barrowman, "The Theoretical
# Prediction of the Center of Pressure", NARAM-8, 1966, pp. 47-50 (Aerobee 350), as transcribed
# with page numbers in the hpr-sim project's validation/fixtures/aero/barrowman-worked-examples.json.

def test_barrowman_javelin_tir33():
    """Oracle: Barrowman's hand calculation of the Javelin (TIR-33 pp. 21-22): nose 2.0 at
    1.68 in, fins 33.9 at 11.86 in, total CN_alpha 35.9, CP 11.3 in from the nose tip; within
    1 % (the print's three figures; his mid-chord length 1.7 in against the geometry's 1.692)."""
    a, d = _ref(0.75)
    g = ga.Geometry(nose=ga.Nose("ogive", 3.6, 0.75),
                    bodies=(ga.Body(0.75, 9.2, 3.6),),
                    fins=(ga.FinSet(4, 1.6, 0.85, 1.65, 11.2, 0.75, 0.75),))
    parts = {p[0]: p[1:] for p in ga.components(g, 0.0, a, d)}
    assert parts["nose"][0] == pytest.approx(2.0)
    assert _rel(parts["nose"][1], 1.68) < 0.01
    assert _rel(parts["fins[0]"][0], 33.9) < 0.01
    assert _rel(parts["fins[0]"][1], 11.86) < 0.01
    cn, x = ga.stability(g, 0.0, a, d)
    assert _rel(cn, 35.9) < 0.01 and _rel(x, 11.3) < 0.01


def test_barrowman_arcon_hi_two_stages_tir33():
    """Oracle: Barrowman's two-stage Arcon-Hi (TIR-33 pp. 27-29), the per-stack rule: the
    sustainer alone CN_alpha 32.2, CP 17.9 in; with the booster 96.2 and 20.8 in (booster
    fins 64.0 at 22.3 in); within 1 %."""
    a, d = _ref(1.04)
    nose = ga.Nose("ogive", 5.25, 1.04)
    sus = ga.FinSet(4, 1.9, 1.05, 2.2, 18.1, 0.85, 1.04)
    boo = ga.FinSet(4, 2.45, 1.25, 3.45, 21.55, 0.6, 1.04)
    body = (ga.Body(1.04, 14.75, 5.25), ga.Body(1.04, 4.0, 20.0))
    alone = ga.stability(ga.Geometry(nose, body[:1], (), (sus,)), 0.0, a, d)
    both = ga.Geometry(nose, body, (), (sus, boo))
    stack = ga.stability(both, 0.0, a, d)
    assert _rel(alone[0], 32.2) < 0.01 and _rel(alone[1], 17.9) < 0.01
    assert _rel(stack[0], 96.2) < 0.01 and _rel(stack[1], 20.8) < 0.01
    booster = ga.fin_coefficients(boo, 0.0, a)
    assert _rel(booster[0], 64.0) < 0.01 and _rel(booster[1], 22.3) < 0.01


def test_barrowman_aerobee_350_naram8():
    """Oracle: the Barrowmans' Aerobee 350 (NARAM-8 pp. 47-50): fins 19.5 at 425.37 in, total
    21.5 at 391 in (their mid-chord length 39.7 in measured on a drawing against the
    geometry's 40.5: 1.5 % on the fins' slope, so 2 %); the wind tunnel's 394 in at Mach 0.6
    within 1.5 %."""
    a, d = _ref(22.0)
    g = ga.Geometry(nose=ga.Nose("ogive", 110.0, 22.0), bodies=(ga.Body(22.0, 340.45, 110.0),),
                    fins=(ga.FinSet(4, 50.0, 25.0, 34.2, 400.45, 34.2, 22.0),))
    fins = ga.fin_coefficients(g.fins[0], 0.0, a)
    assert _rel(fins[0], 19.5) < 0.02 and _rel(fins[1], 425.37) < 0.01
    cn, x = ga.stability(g, 0.0, a, d)
    assert _rel(cn, 21.5) < 0.02 and _rel(x, 391.0) < 0.01
    assert _rel(ga.stability(g, 0.6, a, d)[1], 394.0) < 0.015


def test_barrowman_nose_fractions_closed_form():
    """Oracle: the nose's x_cp / L = 1 - V / (A L) from the volume integrated numerically
    (brute force over the profile), against the closed forms used: cone 2/3, von Karman 1/2,
    LV-Haack 0.4375, power 1/2 series 0.5, tangent ogive of fineness 5 near Barrowman's 0.466."""
    L, R = 1.0, 0.1
    x = np.linspace(0.0, L, 200001)
    th = np.arccos(1.0 - 2.0 * x / L)
    rho = (R * R + L * L) / (2 * R)
    profiles = {
        "conical": R * x / L,
        "von_karman": R * np.sqrt((th - np.sin(2 * th) / 2) / np.pi),
        "lv_haack": R * np.sqrt((th - np.sin(2 * th) / 2 + np.sin(th) ** 3 / 3) / np.pi),
        "power": R * np.sqrt(x / L),
        "ogive": np.sqrt(np.maximum(rho ** 2 - (L - x) ** 2, 0.0)) + R - rho,
    }
    for shape, r in profiles.items():
        v = np.trapezoid(math.pi * r * r, x) if hasattr(np, "trapezoid") else np.trapz(math.pi * r * r, x)
        brute = 1.0 - v / (math.pi * R * R * L)
        nose = ga.Nose(shape, L, 2 * R, 0.5 if shape == "power" else None)
        assert ga.nose_cp_fraction(nose) == pytest.approx(brute, abs=2e-5), shape
    assert ga.nose_cp_fraction(ga.Nose("ogive", 1.0, 0.2)) == pytest.approx(0.466, abs=0.005)


# ---------------------------------------------------------------------------------------------
# RocketPy's Calisto. Published values: RocketPy's docs/notebooks/getting_started.ipynb (the
# "First Simulation" of docs.rocketpy.org), output of calisto.all_info(): nose cone lift
# coefficient derivative 2.000/rad, fins 6.280/rad, tail -1.061/rad; centres of pressure
# 0.999 m (nose), -1.100 m (fins), -1.223 m (tail), -0.500 m (rocket, Mach 0) in its
# tail_to_nose coordinates with the nose tip at +1.278 m; initial static margin 2.199 c, final
# 3.112 c. (RocketPy's fins use a NACA 0012 lift slope read from a file; lhvts the thin-airfoil
# 2 pi: 0.1 % on the fins' slope.)

CALISTO_TIP = 1.278            # RocketPy's nose-tip position (tail_to_nose, m)


def calisto_geometry(fin_shift_m=0.0) -> ga.Geometry:
    """Calisto from RocketPy's first-simulation docs, positions turned to 'aft of the nose
    tip': nose 0.55829 m von Karman; fins' root leading edge 1.278 + 1.04956 m; tail (a
    boattail 0.127 -> 0.087 m over 0.060 m) at 1.278 + 1.194656 m."""
    tail = CALISTO_TIP + 1.194656
    return ga.Geometry(
        nose=ga.Nose("von_karman", 0.55829, 0.127),
        bodies=(ga.Body(0.127, tail - 0.55829, 0.55829),),
        transitions=(ga.Transition(0.127, 0.087, 0.060, tail),),
        fins=(ga.FinSet(4, 0.120, 0.060, 0.110, CALISTO_TIP + 1.04956 + fin_shift_m, 0.060,
                        0.127, 0.5),))


def test_calisto_components_rocketpy():
    """Oracle: RocketPy's published Calisto values (above): each part's CN_alpha within 0.2 %
    and its CP within 1 mm; the rocket's CP at Mach 0 within 1 mm of RocketPy's -0.500 m."""
    a, d = _ref(0.127)
    parts = {p[0]: p[1:] for p in ga.components(calisto_geometry(), 0.0, a, d)}
    for name, cn, x in (("nose", 2.000, 0.999), ("fins[0]", 6.280, -1.100),
                        ("transition[0]", -1.061, -1.223)):
        assert _rel(parts[name][0], cn) < 0.002, name
        assert parts[name][1] == pytest.approx(CALISTO_TIP - x, abs=1e-3), name
    assert ga.stability(calisto_geometry(), 0.0, a, d)[1] == pytest.approx(CALISTO_TIP + 0.500,
                                                                           abs=1e-3)


def test_calisto_static_margins_rocketpy():
    """Oracle: RocketPy's printed static margins of Calisto, 2.199 calibres loaded and 3.112
    burned out (Mach 0), with its centres of mass from the same docs' masses (rocket 14.426 kg
    at 1.278 m, motor dry 1.815 kg at 2.216 m, propellant 2.956 kg at 2.136 m aft of the tip):
    within 0.01 calibre."""
    a, d = _ref(0.127)
    x_cp = ga.stability(calisto_geometry(), 0.0, a, d)[1]
    dry = (14.426 * 1.278 + 1.815 * 2.216) / (14.426 + 1.815)
    full = (14.426 * 1.278 + 1.815 * 2.216 + 2.956 * 2.136) / (14.426 + 1.815 + 2.956)
    assert (x_cp - full) / d == pytest.approx(2.199, abs=0.01)
    assert (x_cp - dry) / d == pytest.approx(3.112, abs=0.01)


# ---------------------------------------------------------------------------------------------
# Compressibility, damping and roll

def test_fin_slope_compressibility_limits():
    """Oracle: closed forms. Subsonic: as AR -> infinity Diederich's slope tends to the 2-D
    Prandtl-Glauert 2 pi / beta; at M = 0 it equals Barrowman's 4 (s/d)^2 / (1 + sqrt(1 +
    (2 l_m / (c_r + c_t))^2)) per pair of fins (Javelin-like fin, l_m from the geometry).
    Supersonic: as AR -> infinity the slope tends to Ackeret's 4 / beta."""
    wide = ga.FinSet(4, 1.0, 1.0, 1e4, 0.0, 0.0, 1.0)       # AR = 2e4
    for m in (0.0, 0.5, 0.8):
        assert ga.fin_slope(wide, m) == pytest.approx(2 * math.pi / math.sqrt(1 - m * m),
                                                      rel=2e-4)
    for m in (1.5, 2.0, 4.0):
        assert ga.fin_slope(wide, m) == pytest.approx(4 / math.sqrt(m * m - 1), rel=1e-3)
    f = ga.FinSet(4, 1.6, 0.85, 1.65, 0.0, 0.75, 0.75)
    a, d = _ref(0.75)
    l_m = math.hypot(1.65, 0.75 + 0.425 - 0.8)
    barrowman = 4 * 4 * (1.65 / d) ** 2 / (1 + math.sqrt(1 + (2 * l_m / 2.45) ** 2))
    assert ga.fin_count_factor(4) * ga.single_fin_cn_alpha(f, 0.0, a) == pytest.approx(barrowman,
                                                                                       rel=1e-12)


def test_pitch_damping_brute_force():
    """Oracle: the damping moment of a pitching stack summed over its lifting parts, each seeing
    the angle w (x_i - x_cg) / V (finite difference of the parts' normal forces at a small
    rate): Cm_q = M / (q S d (w d / 2V))."""
    a, d = _ref(0.127)
    g = calisto_geometry()
    x_cg, w, v = 1.45, 1e-3, 100.0
    moment = sum(-cn * (w * (x - x_cg) / v) * (x - x_cg)
                 for _, cn, x in ga.components(g, 0.3, a, d))          # per q S
    assert ga.pitch_damping(g, 0.3, a, d, x_cg) == pytest.approx(moment / (d * w * d / (2 * v)),
                                                                 rel=1e-12)


def test_roll_steady_spin_strip_theory():
    """Oracle: strip theory integrated by brute force. A canted fin set without body interference
    (body radius -> 0: K_f, K_d -> 1) spins up until every strip's angle delta - p xi / V
    balances on the span's chord-weighted mean: p = delta V int(c xi) / int(c xi^2). The
    coefficients' steady spin p = -2 V C_l,delta delta / (C_l,p d) must give it (C_l,p's
    cos(cant) factor divided out)."""
    f = ga.FinSet(4, 0.12, 0.06, 0.11, 0.0, 0.06, 1e-7, 1.0)
    a, d = _ref(0.127)
    assert ga.roll_forcing_interference(f) == pytest.approx(1.0, abs=1e-4)
    assert ga.roll_damping_interference(f) == pytest.approx(1.0, abs=1e-4)
    xi = np.linspace(0.0, 0.11, 100001)
    c = 0.12 - 0.06 * xi / 0.11
    trap = np.trapezoid if hasattr(np, "trapezoid") else np.trapz
    delta, v = math.radians(1.0), 100.0
    p_strip = delta * v * trap(c * xi, xi) / trap(c * xi * xi, xi)
    clf = ga.roll_forcing_per_rad(f, 0.3, a, d)
    cld = ga.roll_damping_per_rad(f, 0.3, a, d)
    p = -2 * v * clf * delta * math.cos(math.radians(1.0)) / (cld * d)   # C_l,p has cos(cant)
    assert p == pytest.approx(p_strip, rel=1e-6)
    g = ga.FinSet(4, 0.12, 0.06, 0.11, 0.0, 0.06, 0.127)          # xi from the axis: r_t + ...
    xg = 0.0635 + xi
    for k in (1, 2):
        assert ga.span_moment(g, k) == pytest.approx(trap(c * xg ** k, xg), rel=1e-8)


def test_roll_interference_factors_barrowman_limits():
    """Oracle: Barrowman's interference factors at their limits: for a fin far larger than the
    body (tau -> infinity) both tend to 1; for a body as large as the fin (tau = 2) the body
    raises the damping (K_d > 1) and the carry-over lowers the forcing (K_f < 1), as his
    figures show; Calisto's (tau = 2.73): K_f 0.93, K_d 1.23."""
    big = ga.FinSet(4, 0.12, 0.06, 0.11, 0.0, 0.06, 0.11 * 2)
    assert ga.roll_forcing_interference(big) < 1.0 < ga.roll_damping_interference(big)
    cal = calisto_geometry().fins[0]
    assert ga.roll_forcing_interference(cal) == pytest.approx(0.935, abs=0.005)
    assert ga.roll_damping_interference(cal) == pytest.approx(1.229, abs=0.005)


# ---------------------------------------------------------------------------------------------
# [stage.geometry] in a mission file

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
CALISTO = EXAMPLES / "calisto.toml"


def _calisto_raw() -> dict:
    return tomllib.loads(CALISTO.read_text())


def _load(raw):
    return mission_from_dict(raw, source=str(CALISTO))


def test_calisto_file_tables_rocketpy():
    """Oracle: RocketPy's published Calisto (above) through the mission file: the stack's
    CN_alpha at Mach 0 within 0.2 % of RocketPy's parts' sum 2.000 + 6.280 - 1.061 = 7.219, its
    CP within 1 mm of 1.778 m (RocketPy's -0.500 m), the loaded margin within 0.01 calibre of
    2.199; Cm_q from the same parts at the half-burned centre of mass (brute-force sum)."""
    m = load_mission(CALISTO)
    aero = m.stages[0].aero
    assert aero.cn_alpha_per_rad.grid[0][0] == 0.0
    assert _rel(aero.cn_alpha_per_rad.values[0], 7.219) < 0.002
    assert aero.x_cp_m.values[0] == pytest.approx(CALISTO_TIP + 0.500, abs=1e-3)
    full = (16.241 * 1.38283 + 2.956 * 2.136) / (16.241 + 2.956)
    assert (aero.x_cp_m.values[0] - full) / 0.127 == pytest.approx(2.199, abs=0.01)
    half = (16.241 * 1.38283 + 1.478 * 2.136) / (16.241 + 1.478)
    a, d = _ref(0.127)
    brute = sum(-2 * cn * ((x - half) / d) ** 2
                for _, cn, x in ga.components(calisto_geometry(), 0.0, a, d))
    assert aero.cm_q_per_rad.values[0] == pytest.approx(brute, rel=1e-4)


def test_geometry_with_explicit_tables_is_refused():
    """Oracle: the documented rule: a stack's stability from the geometry or from
    cn_alpha_per_rad / x_cp_m, not both: exit 2 naming the aero key and [stage.geometry]; a
    given cm_q_per_rad wins over the geometry's estimate."""
    for key, value in (("cn_alpha_per_rad", 7.0), ("x_cp_m", 1.8)):
        raw = _calisto_raw()
        raw["stage"][0]["aero"][key] = value
        with pytest.raises(InputError) as e:
            _load(raw)
        assert e.value.key == f"stage.calisto.aero.{key}"
        assert "[stage.geometry]" in e.value.reason
    raw = _calisto_raw()
    raw["stage"][0]["aero"]["cm_q_per_rad"] = -123.0
    assert _load(raw).stages[0].aero.cm_q_per_rad == -123.0


def test_geometry_conflict_exit_code_2(tmp_path):
    """Oracle: the project's bad-input rule: the CLI exits 2 with one message naming the file
    and the key, no traceback."""
    text = CALISTO.read_text().replace("[stage.aero]\n", "[stage.aero]\n  x_cp_m = 1.8\n", 1)
    text = text.replace('"calisto/', f'"{EXAMPLES.as_posix()}/calisto/')
    (tmp_path / "m.toml").write_text(text)
    p = subprocess.run([sys.executable, "-m", "lhvts", "run", str(tmp_path / "m.toml"),
                        "--no-plots", "--out", str(tmp_path / "out")], capture_output=True,
                       text=True)
    assert p.returncode == 2, p.stderr
    assert "stage.calisto.aero.x_cp_m" in p.stderr and "m.toml" in p.stderr
    assert "[stage.geometry]" in p.stderr and "Traceback" not in p.stderr


def test_geometry_bad_input_messages():
    """Oracle: the input rules: fins need a body tube under their root chord; the nose only on
    the topmost stage; every stage of a geometry stack has a geometry; shape "power" needs its
    power; sweep given once; each refusal names its key."""
    raw = _calisto_raw()
    raw["stage"][0]["geometry"]["body"][0]["length_m"] = 1.0        # ends before the fins
    with pytest.raises(InputError) as e:
        _load(raw)
    assert e.value.key == "stage.calisto.geometry.fins[0].position_m"
    raw = _calisto_raw()
    raw["stage"][0]["geometry"]["nose"] = {"shape": "power", "length_m": 0.5, "diameter_m": 0.127}
    with pytest.raises(InputError) as e:
        _load(raw)
    assert e.value.key == "stage.calisto.geometry.nose.power"
    raw = _calisto_raw()
    raw["stage"][0]["geometry"]["fins"][0]["sweep_deg"] = 20.0
    with pytest.raises(InputError) as e:
        _load(raw)
    assert e.value.key == "stage.calisto.geometry.fins[0].sweep_deg"
    raw = _calisto_raw()
    top = copy.deepcopy(raw["stage"][0])
    top.update(name="top", inert_mass_kg=1.0)
    for k in ("motor", "recovery", "geometry"):
        top.pop(k)
    raw["stage"].append(top)
    nose = raw["stage"][0]["geometry"].pop("nose")
    with pytest.raises(InputError) as e:
        _load(raw)
    assert e.value.key == "stage.top.geometry"
    raw["stage"][0]["geometry"]["nose"] = nose
    top["geometry"] = {}
    with pytest.raises(InputError) as e:                            # the nose sits below the top
        _load(raw)
    assert e.value.key == "stage.calisto.geometry.nose"


def _arcon_stage(name, fins, bodies, nose=None):
    geo = {"fins": [fins], "body": bodies}
    if nose:
        geo["nose"] = nose
    return {"name": name, "inert_mass_kg": 1.0, "geometry": geo,
            "aero": {"reference_area_m2": math.pi * 1.04 ** 2 / 4,
                     "cd": {"mach": [0.0], "value": [0.5]}}}


def test_two_stage_stacks_barrowman_arcon_hi():
    """Oracle: Barrowman's two-stage Arcon-Hi (TIR-33 pp. 27-29; lengths in inches read as
    metres, the method is scale-free) as a mission: the booster's [stage.aero] (the stack from
    the booster up) gets 96.2 at 20.8, the sustainer's (alone) 32.2 at 17.9, within 1 %."""
    booster = _arcon_stage("booster", {"count": 4, "root_chord_m": 2.45, "tip_chord_m": 1.25,
                                       "span_m": 3.45, "sweep_m": 0.6, "position_m": 21.55},
                           [{"diameter_m": 1.04, "length_m": 4.0, "position_m": 20.0}])
    sustainer = _arcon_stage("sustainer", {"count": 4, "root_chord_m": 1.9, "tip_chord_m": 1.05,
                                           "span_m": 2.2, "sweep_m": 0.85, "position_m": 18.1},
                             [{"diameter_m": 1.04, "length_m": 14.75, "position_m": 5.25}],
                             nose={"shape": "ogive", "length_m": 5.25, "diameter_m": 1.04})
    m = mission_from_dict({"mission": {"name": "arcon"}, "stage": [booster, sustainer]})
    b, s = (st.aero for st in m.stages)
    assert _rel(b.cn_alpha_per_rad.values[0], 96.2) < 0.01
    assert _rel(b.x_cp_m.values[0], 20.8) < 0.01
    assert _rel(s.cn_alpha_per_rad.values[0], 32.2) < 0.01
    assert _rel(s.x_cp_m.values[0], 17.9) < 0.01
    assert b.cm_q_per_rad is None                   # no mass properties: no damping estimate


# ---------------------------------------------------------------------------------------------
# The Calisto example flown: apogee, and the wind oracle


BALLISTIC = ["stage.calisto.recovery.drogue.enabled=false",
             "stage.calisto.recovery.main.enabled=false"]
WEST_WIND = "environment.wind={ altitude_m = [0, 20000], east_mps = [5, 5] }"   # from the west
POINT_MASS = "dynamics.after_rail=turning"             # the default frame: "weathercock"
# RocketPy 6-DoF (1.13.0), Calisto ballistic in the 5 m/s west wind (benchmarks/
# rocketpy_calisto_wind.py): 770.7 m as released, 633.6 m with the position-vector convention of
# its Flight.u_dot_generalized corrected (RocketPy issue #1186: r_CM from the centre of dry mass to
# the centre of mass; as released the burning rocket's centre of mass sits on the nose side of
# the dry one, lengthening the restoring arm by 0.2 m at rail exit). The corrected flight is the
# oracle; with the fins' span 0.15 m: 947.7 m released, 847.3 m corrected.
ROCKETPY_6DOF_UPWIND_M = 633.6
ROCKETPY_6DOF_LARGE_FINS_UPWIND_M = 847.3
ROCKETPY_POINT_MASS_UPWIND_M = 2096.0


LARGE_FINS = "stage.calisto.geometry.fins.0.span_m=0.15"      # a parameter path, as --set


def _summary(overrides=()):
    return lhvts.simulate(mission_from_dict(apply_overrides(_calisto_raw(), list(overrides)),
                                            source=str(CALISTO))).summary()


@pytest.fixture(scope="module")
def calisto_flights():
    """The example with its parachutes, and ballistic in still air and in the west wind: the
    rigid body, the weathercocking point mass and the rigid body with larger fins (span 0.15 m
    instead of 0.11: the centre of pressure aft, a larger margin)."""
    nominal = lhvts.simulate(load_mission(CALISTO))
    out = {"nominal": nominal.summary(), "nominal_history": nominal}
    for name, extra in (("rigid", []), ("point_mass", [POINT_MASS]),
                        ("large_fins", [LARGE_FINS])):
        still = _summary(BALLISTIC + extra)
        windy = _summary(BALLISTIC + extra + [WEST_WIND])
        out[name] = (still, windy)
    return out


def _upwind_m(pair):
    """The impact's shift toward the west (upwind) from the still-air impact: heading north,
    west is the negative cross-range (left of the flight)."""
    still, windy = pair
    return -(windy["impact"]["crossrange_m"] - still["impact"]["crossrange_m"])


def test_calisto_flies_rocketpy_apogee_and_rail_exit(calisto_flights):
    """Oracle: RocketPy's published flight of the same inputs (getting_started.ipynb,
    Flight.all_info()): rail departure 0.368 s at 26.207 m/s with a 2.276-calibre margin
    (within 0.02 calibre: Barrowman's CP here, RocketPy's there); burnout at 3.9 s, 659.3 m above
    the ground, freestream 280.6 m/s; apogee 3349.1 m above the ground. The rail exit and burnout within 1 %; the apogee within
    3 %: RocketPy flew a GFS forecast day (surface 845 hPa, 283 K at 1471.5 m, with its wind),
    lhvts the US 1976 standard atmosphere from 1400 m (855 hPa, 279 K: 2.8 % denser air)."""
    s = calisto_flights["nominal"]
    h = calisto_flights["nominal_history"]
    assert s["rail_exit"]["time_s"] == pytest.approx(0.368, rel=0.01)
    after = np.nonzero(np.isfinite(h["static_margin_cal"]))[0][0]      # the rigid body's start
    assert h["time_s"][after] == pytest.approx(s["rail_exit"]["time_s"], abs=1e-9)
    assert h["static_margin_cal"][after] == pytest.approx(2.276, abs=0.02)
    assert s["rail_exit"]["speed_mps"] == pytest.approx(26.207, rel=0.01)
    burnout = s["burnouts"]["calisto"]
    assert burnout["time_s"] == pytest.approx(3.9, abs=1e-6)
    assert burnout["speed_air_mps"] == pytest.approx(280.618, rel=0.01)      # freestream
    assert burnout["altitude_m"] - 1400.0 == pytest.approx(659.348, rel=0.01)
    assert s["apogee"]["altitude_m"] - 1400.0 == pytest.approx(3349.1, rel=0.03)


def test_wind_point_mass_matches_rocketpy_weathercock(calisto_flights):
    """Oracle: RocketPy's weathercocking point mass (issue 21: Calisto, ballistic, steady 5 m/s
    from the west, 2096 m upwind), the same model as lhvts's weathercock frame (the axis on the
    air-relative velocity): within 3 % (same thrust, drag, rail travel; the atmospheres may
    differ)."""
    assert _upwind_m(calisto_flights["point_mass"]) == pytest.approx(
        ROCKETPY_POINT_MASS_UPWIND_M, rel=0.03)


def test_wind_rigid_body_moves_upwind_less_than_the_point_mass(calisto_flights):
    """Oracle: RocketPy's 6-DoF Calisto in the same wind (benchmarks/rocketpy_calisto_wind.py)
    lands 633.6 m upwind with its centre-of-mass lever arm corrected (RocketPy issue #1186; as
    released, 770.7 m: issue 21's 771 m), and its instantly weathercocking point mass 2096 m: a
    stable rocket turns into the wind at a finite rate. The rigid body's shift is upwind, below
    the point mass's, and within 3 % of the corrected 6-DoF's (measured: 629.9 m, -0.6 %; the
    rigid body's drag is its axial force, as RocketPy's: 628.0 m along the flow). What is left
    differs by less than the tolerance: the pitch damping about the instantaneous centre of mass
    instead of the half-burned one's (+0.5 m), RocketPy's variable-mass terms (within 6 m) and
    the burning grain's inertia."""
    rigid = _upwind_m(calisto_flights["rigid"])
    assert 0.0 < rigid < _upwind_m(calisto_flights["point_mass"])
    assert rigid == pytest.approx(ROCKETPY_6DOF_UPWIND_M, rel=0.03)


def test_wind_larger_margin_moves_toward_the_point_mass(calisto_flights):
    """Oracle: a stiffer rocket weathercocks faster: larger fins (the centre of pressure aft,
    the loaded margin up from 2.2 to 3.7 calibres) move the rigid body's impact further upwind,
    toward the instantly weathercocking point mass, without reaching it; RocketPy's corrected
    6-DoF (as above) moves 847.3 m with these fins: within 3 % (measured 842.7 m, -0.5 %)."""
    a, d = _ref(0.127)
    big = calisto_geometry()
    big = ga.Geometry(big.nose, big.bodies, big.transitions,
                      (ga.FinSet(4, 0.120, 0.060, 0.15, 2.32756, 0.060, 0.127, 0.5),))
    assert (ga.stability(big, 0.0, a, d)[1] - ga.stability(calisto_geometry(), 0.0, a, d)[1]
            > 1.4 * d)                                          # the margin up 1.4 calibres or more
    rigid = _upwind_m(calisto_flights["rigid"])
    stiff = _upwind_m(calisto_flights["large_fins"])
    assert rigid + 50.0 < stiff < _upwind_m(calisto_flights["point_mass"])
    assert stiff == pytest.approx(ROCKETPY_6DOF_LARGE_FINS_UPWIND_M, rel=0.03)


def test_geometry_parameter_paths():
    """Oracle: the parameter-path rules: a geometry key is addressable (--set, sweeps,
    dispersions) as stage.<name>.geometry.nose.<key> or .<part>.<i>.<key>, carries its schema
    range, and a set value reaches the tables (span 0.15 m: x_cp at Mach 0 as the module
    computes it for that fin); a misspelt key is refused with a suggestion."""
    from lhvts.input import get_path, path_rule
    raw = _calisto_raw()
    assert get_path(raw, "stage.calisto.geometry.fins.0.span_m") == 0.11
    assert get_path(raw, "stage.calisto.geometry.nose.length_m") == 0.55829
    m = load_mission(CALISTO, [LARGE_FINS])
    assert path_rule(m, "stage.calisto.geometry.fins.0.span_m").ranges == (">0",)
    a, d = _ref(0.127)
    g = calisto_geometry()
    g = ga.Geometry(g.nose, g.bodies, g.transitions,
                    (ga.FinSet(4, 0.120, 0.060, 0.15, 2.32756, 0.060, 0.127, 0.5),))
    assert m.stages[0].aero.x_cp_m.values[0] == pytest.approx(ga.stability(g, 0.0, a, d)[1],
                                                              rel=1e-6)
    with pytest.raises(InputError) as e:
        load_mission(CALISTO, ["stage.calisto.geometry.fins.0.spam=0.15"])
    assert "span_m" in e.value.reason


def test_roll_coefficients_of_a_stack_add_up():
    """Oracle: superposition: two fin sets' roll moment is the sum of each set's (cant moment
    C_l,delta delta each, damping summed), and uncanted fins force nothing."""
    a, d = _ref(0.127)
    f1 = calisto_geometry().fins[0]
    f2 = ga.FinSet(3, 0.08, 0.04, 0.05, 1.0, 0.03, 0.127, -1.0)
    g = ga.Geometry(fins=(f1, f2))
    c0, clp = ga.roll_coefficients(g, 0.5, a, d)
    assert c0 == pytest.approx(ga.roll_forcing_per_rad(f1, 0.5, a, d) * math.radians(0.5)
                               - ga.roll_forcing_per_rad(f2, 0.5, a, d) * math.radians(1.0))
    assert clp == pytest.approx(ga.roll_damping_per_rad(f1, 0.5, a, d)
                                + ga.roll_damping_per_rad(f2, 0.5, a, d))
    flat = ga.Geometry(fins=(ga.FinSet(4, 0.12, 0.06, 0.11, 2.3, 0.06, 0.127, 0.0),))
    assert ga.roll_coefficients(flat, 0.5, a, d)[0] == 0.0
