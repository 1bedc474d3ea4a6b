"""Trust, third pass (engine): a start below the ground, a zero-length launcher, the heading of
a northward initial velocity, a jettison of a middle stage, Mach maxima cut by the q threshold,
the speed guard of an idealised entry, the Isp warning and the banked normal load factor.

Oracles, per test: closed forms (a parabola in constant gravity, the ballistic-entry velocity
law of an exponential atmosphere without gravity, the ideal rocket equation's bound), an
independent geodesic library (pyproj's WGS84 meridian arc), the mission file's own masses, two
independent integrators agreeing, the definition of a threshold crossing read off a fine
history, and the force balance in body axes recomputed from the history's force columns.
"""

from __future__ import annotations

import copy
import math
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

import lhvts
from lhvts.errors import InputError
from lhvts.input import BUILTIN_DIR, mission_from_dict
import clirun

V07 = BUILTIN_DIR / "vsb30-v07.toml"
HYPERSONIC = BUILTIN_DIR / "vsb30-hypersonic.toml"
ANDOYA = Path(__file__).parent / "missions" / "andoya_vs30_orion.toml"
G0 = 9.80665


def _raw(path):
    return tomllib.loads(Path(path).read_text(encoding="utf-8"))


def _fly(raw, source=V07, record=True):
    return lhvts.simulate(mission_from_dict(raw, source=str(source)), record=record)


def _flat(start_alt, ground, speed=100.0, fpa=30.0, g=9.80665):
    """A point mass over a huge sphere in constant gravity, no air: a parabola."""
    return {"mission": {"name": "flat"},
            "environment": {"earth": "sphere", "radius_m": 1e11, "gravity": "constant",
                            "g0_mps2": g, "rotation": False, "atmosphere": "none",
                            "ground_altitude_m": ground},
            "initial_state": {"altitude_m": start_alt, "speed_mps": speed,
                              "flight_path_angle_deg": fpa},
            "integrator": {"method": "adaptive", "max_time_s": 100.0},
            "stage": [{"name": "ball", "inert_mass_kg": 1.0}]}


# ---- item 2: no impact in mid-air

def test_a_start_below_the_ground_is_an_input_error_naming_both_keys(tmp_path):
    """Oracle: the rule itself: a flight that starts below the ground cannot happen (before: the
    start at 100 m under a 500 m ground reported apogee = impact = 228 m at 5.12 s); the CLI
    exits 2 with one message naming ground_altitude_m and the start's altitude key."""
    raw = _flat(100.0, 500.0)
    with pytest.raises(InputError) as e:
        mission_from_dict(raw)
    assert "ground_altitude_m" in str(e.value) and "initial_state.altitude_m" in str(e.value)
    f = tmp_path / "below.toml"
    f.write_text('[mission]\nname = "below"\n[environment]\nground_altitude_m = 500.0\n'
                 'atmosphere = "none"\n[initial_state]\naltitude_m = 100.0\nspeed_mps = 100.0\n'
                 'flight_path_angle_deg = 30.0\n[[stage]]\nname = "b"\ninert_mass_kg = 1.0\n')
    r = clirun.run([sys.executable, "-m", "lhvts", "run", str(f), "--no-plots",
                    "--out", str(tmp_path / "o")], capture_output=True, text=True)
    assert r.returncode == 2
    assert "ground_altitude_m" in r.stderr and "initial_state.altitude_m" in r.stderr
    assert "Traceback" not in r.stderr


def test_a_rail_launch_below_the_ground_is_an_input_error():
    """Oracle: the rule (before: a rail launch at 0 m with the ground at 5000 m "impacted" at
    4240 m in mid-air)."""
    raw = _raw(V07)
    raw["environment"]["ground_altitude_m"] = 5000.0
    with pytest.raises(InputError) as e:
        mission_from_dict(raw, source=str(V07))
    assert "ground_altitude_m" in str(e.value) and "launch.altitude_m" in str(e.value)


def test_a_study_sample_below_the_ground_is_refused():
    """Oracle: the rule, per sample of a study (the same check as the file's)."""
    from lhvts.input import sample_violations
    m = mission_from_dict(_raw(V07), source=str(V07))
    why = sample_violations(m, {"environment.ground_altitude_m": np.array([-10.0, 300.0])})
    assert why[0] is None and "launch.altitude_m" in why[1]


def test_impact_is_the_crossing_of_the_ground_from_above():
    """Oracle: the parabola in constant gravity: from 100 m at 100 m/s and 30 deg onto a ground
    at 50 m, impact at t = (v_up + sqrt(v_up^2 + 2 g (h0 - hg))) / g with speed
    sqrt(v0^2 + 2 g (h0 - hg)) (energy)."""
    s = _fly(_flat(100.0, 50.0), record=False).summary()
    vu, g = 100.0 * math.sin(math.radians(30.0)), G0
    t = (vu + math.sqrt(vu * vu + 2 * g * 50.0)) / g
    assert s["impact"]["time_s"] == pytest.approx(t, rel=1e-6)
    assert s["impact"]["speed_mps"] == pytest.approx(math.sqrt(100.0 ** 2 + 2 * g * 50.0), rel=1e-6)
    assert s["apogee"]["altitude_m"] == pytest.approx(100.0 + vu * vu / (2 * g), rel=1e-6)


# ---- item 3: a zero-length launcher holds the launch attitude until 15 m/s

def _v07(**launch):
    raw = _raw(V07)
    raw["launch"].update(launch)
    return raw


def test_zero_length_launcher_flies_to_about_the_normal_apogee():
    """Oracle: the flight with its 10 m rail (252.9 km, the paper's): with the attitude held to
    15 m/s a zero-length launcher changes the apogee by a few km, not to 0 (before: a 0.06 s
    crash) or 197 km (0.01 m rail); rail exit is at the hold speed (its definition)."""
    ref = _fly(_v07(), record=False).summary()
    s = _fly(_v07(rail_length_m=0.0), record=False).summary()
    assert ref["apogee"]["altitude_m"] == pytest.approx(252.9e3, rel=2e-3)
    assert s["apogee"]["altitude_m"] == pytest.approx(ref["apogee"]["altitude_m"], rel=0.03)
    s1 = _fly(_v07(rail_length_m=0.01), record=False).summary()
    assert s1["apogee"]["altitude_m"] == pytest.approx(ref["apogee"]["altitude_m"], rel=0.03)
    tr = _fly(_v07(rail_length_m=0.0))
    t_exit = s["rail_exit"]["time_s"]
    k = np.searchsorted(tr["time_s"], t_exit)
    ue = np.sqrt(tr["velocity_east_mps"] ** 2 + tr["velocity_north_mps"] ** 2
                 + tr["velocity_up_mps"] ** 2)
    assert ue[k - 1] < 15.0 <= ue[k] + 1e-9
    # held: the axis stays at the rail's elevation until the rail exit
    assert np.allclose(tr["elevation_deg"][:k], _raw(V07)["launch"]["elevation_deg"], atol=1e-4)


def test_the_hold_does_not_change_a_flight_that_leaves_its_rail_faster():
    """Oracle: the hold is inactive above its speed: the VSB-30 leaves its 10 m rail at 31.5 m/s,
    so the summary with the default hold is the one with the hold off (0), to 1e-12."""
    a = _fly(_v07(), record=False).summary()
    b = _fly(_v07(hold_attitude_until_speed_mps=0.0), record=False).summary()
    for key in ("apogee", "impact", "rail_exit", "max_mach_ascent", "max_dynamic_pressure_descent"):
        for k, v in a[key].items():
            if isinstance(v, float):
                assert v == pytest.approx(b[key][k], rel=1e-12, abs=1e-12), (key, k)


def test_hold_zero_is_the_plain_model():
    """Oracle: without the hold a zero-length launcher releases the vehicle at lift-off into the
    point-mass gravity turn, which tips over at once (the plain model's documented behaviour)."""
    s = _fly(_v07(rail_length_m=0.0, hold_attitude_until_speed_mps=0.0), record=False).summary()
    assert s["rail_exit"]["speed_mps"] < 1.0
    assert (s["apogee"]["altitude_m"] or 0.0) < 1e3


# ---- item 5: the heading of an initial velocity

def _north(ve=0.0, vn=1000.0):
    return {"mission": {"name": "north"},
            "environment": {"atmosphere": "none", "rotation": False},
            "initial_state": {"altitude_m": 1000.0, "velocity_north_mps": vn,
                              "velocity_east_mps": ve, "velocity_up_mps": 500.0},
            "integrator": {"method": "adaptive", "max_time_s": 1000.0},
            "stage": [{"name": "ball", "inert_mass_kg": 1.0}]}


def test_a_northward_velocity_measures_downrange_to_the_north():
    """Oracle: pyproj's WGS84 geodesic: a vacuum flight from the equator going north (J2 gravity
    is axisymmetric: it stays in the meridian plane) lands on the meridian; its downrange is the
    meridian arc to its impact latitude and its crossrange 0 (before: downrange -127 m,
    crossrange -105.9 km, azimuth 90)."""
    pyproj = pytest.importorskip("pyproj")
    s = _fly(_north(), record=False).summary()
    assert s["launch_site"]["azimuth_deg"] == 0.0
    lat, lon = s["impact"]["latitude_deg"], s["impact"]["longitude_deg"]
    assert abs(lon) < 1e-9
    arc = pyproj.Geod(ellps="WGS84").inv(0.0, 0.0, 0.0, lat)[2]
    assert s["impact"]["downrange_m"] == pytest.approx(arc, rel=1e-7)
    assert abs(s["impact"]["crossrange_m"]) < 1e-3


def test_a_vertical_start_keeps_heading_90_and_says_so():
    """Oracle: the documented default: no horizontal velocity, no heading: 90 (east), with a
    note in the summary's launch_site."""
    s = _fly(_north(vn=0.0), record=False).summary()
    assert s["launch_site"]["azimuth_deg"] == 90.0
    assert "heading_deg" in s["launch_site"]["azimuth_note"]


def test_direction_keeps_its_2d_sense():
    """Oracle: the documented shorthand (the 2-D engine's, tests/test_planar_parity.py): a given
    direction is the heading along which downrange is measured, whatever the velocity: east
    with a northward velocity measures downrange east, so it is the great circle's crossrange
    that carries the flight (negative: to the left of east)."""
    raw = _north()
    raw["initial_state"]["direction"] = "east"
    s = _fly(raw, record=False).summary()
    assert s["launch_site"]["azimuth_deg"] == 90.0
    assert s["impact"]["crossrange_m"] < -1e5


# ---- item 6: a jettison says what left; actions on stages gone are noted

def test_jettison_of_a_middle_stage_logs_what_left_and_notes_later_actions():
    """Oracle: the mission file's masses: at t = 5 s jettison:S30 separates the stack above S30,
    so S31 (burning) and S30 leave and the 400 kg payload remains; the mass that left is the
    history's mass just before the instant minus 400 kg; the later jettison:S31 (at S31's
    burnout) and ignite:S30 act on stages gone and each has a note (the payload, alone from
    5 s, lands at 52 s, before the 59 s event)."""
    raw = _raw(V07)
    raw["event"].append({"when": "time:5.0", "do": ["jettison:S30"]})
    tr = _fly(raw)
    ev = [e for e in tr.events if e.get("jettisoned")]
    assert ev[0]["time_s"] == 5.0 and ev[0]["jettisoned"]["stages"] == ["S31", "S30"]
    payload = raw["stage"][-1]["inert_mass_kg"]
    t = tr["time_s"]
    before = tr["mass_kg"][np.nonzero(t == 5.0)[0][0]]
    assert ev[0]["mass_kg"] == pytest.approx(payload, abs=1e-9)
    assert ev[0]["jettisoned"]["mass_kg"] == pytest.approx(before - payload, rel=1e-12)
    notes = [e["note"] for e in tr.events if e["event"] == "note"]
    assert any("jettison:S31 did nothing" in n for n in notes)
    assert any("ignite:S30 did nothing" in n for n in notes)
    assert len(notes) == 2


# ---- item 7: Mach maxima at the q >= 100 Pa cut-off

def _andoya(method):
    raw = _raw(ANDOYA)
    raw["integrator"]["method"] = method
    return raw


def test_max_mach_cut_by_the_q_threshold_does_not_depend_on_the_integrator():
    """Oracle: two independent integrators (RK4 at 0.01 s, adaptive Dormand-Prince) agree, and
    the ascent maximum sits where q crosses 100 Pa (read off the 0.1 s history by linear
    interpolation of q); the summary says it is the cut-off (before: 6.631 vs 6.319)."""
    tr = _fly(_andoya("rk4"), ANDOYA)
    rk4 = tr.summary()
    ad = _fly(_andoya("adaptive"), ANDOYA, record=False).summary()
    for key in ("max_mach_ascent", "max_mach_descent"):
        assert rk4[key]["value"] == pytest.approx(ad[key]["value"], rel=2e-4), key
        assert rk4[key]["at_cutoff"] == ad[key]["at_cutoff"], key
    a = rk4["max_mach_ascent"]
    assert a["at_cutoff"] is True and "cut-off" in a["note"]
    t, q = tr["time_s"], tr["dynamic_pressure_Pa"]
    up = (t < rk4["apogee"]["time_s"]) & (q >= 100.0)
    j = np.nonzero(up)[0][-1]
    tc = t[j] + (100.0 - q[j]) * (t[j + 1] - t[j]) / (q[j + 1] - q[j])
    assert a["time_s"] == pytest.approx(tc, abs=2e-3)


# ---- item 9: the speed guard bounds what the flight can reach

def test_flat_earth_ballistic_entry_flies_and_follows_the_closed_form():
    """Oracle: the ballistic entry without gravity (Allen-Eggers): along a straight path at
    -45 deg in an exponential atmosphere, V = V0 exp(-CdA rho0 H (e^(-h/H) - e^(-h0/H)) /
    (2 m sin 45 deg)); before, the escape-speed guard refused it at t = 0."""
    h0, v0, cd, area, m, rho0, sh = 100e3, 7000.0, 1.0, 0.1, 1000.0, 1.225, 7200.0
    raw = {"mission": {"name": "flat-entry"},
           "environment": {"earth": "sphere", "radius_m": 1e11, "gravity": "constant",
                           "g0_mps2": 1e-9, "rotation": False, "atmosphere": "exponential",
                           "rho0_kgpm3": rho0, "scale_height_m": sh, "ground_altitude_m": 0.0},
           "initial_state": {"altitude_m": h0, "speed_mps": v0, "flight_path_angle_deg": -45.0,
                             "dynamics": "turning"},
           "integrator": {"method": "adaptive", "max_time_s": 200.0},
           "stage": [{"name": "body", "inert_mass_kg": m,
                      "aero": {"reference_area_m2": area,
                               "cd": {"mach": [0.0, 50.0], "value": [cd, cd]}}}]}
    s = _fly(raw, record=False).summary()
    k = cd * area * rho0 * sh / (2 * m * math.sin(math.radians(45.0)))
    v_end = v0 * math.exp(-k * (1.0 - math.exp(-h0 / sh)))
    assert s["impact"]["speed_mps"] == pytest.approx(v_end, rel=1e-4)


def test_the_reachable_speed_is_the_start_speed_the_fall_and_the_ideal_delta_v():
    """Oracle: energy and the ideal rocket equation, by hand: a ball at 100 m/s, 100 m above
    the ground in constant gravity reaches at most 100 + sqrt(2 g 100) m/s; the VSB-30's motors
    add at most sum c ln(m0 / (m0 - m_p)) per stage, c = the vacuum table's impulse / m_p and m0
    the stage with everything above it."""
    from lhvts.core.compile import compile_mission
    from lhvts.core.integrate.launch import reachable_speed
    from lhvts.core.propulsion import ideal_delta_v
    c = compile_mission(mission_from_dict(_flat(100.0, 0.0)))
    y = np.zeros(16)
    y[0] = 1e11 + 100.0
    y[3] = 100.0
    assert reachable_speed(y, c.P, c.I, c.T) == pytest.approx(100.0 + math.sqrt(2 * G0 * 100.0))
    raw = _raw(V07)
    c = compile_mission(mission_from_dict(raw, source=str(V07)))
    dv, above = 0.0, 0.0
    for st in reversed(raw["stage"]):
        mo = st.get("motor")
        m0 = above + st["inert_mass_kg"] + (mo["propellant_mass_kg"] if mo else 0.0)
        above = m0
        if mo:
            tt, ff = np.array(mo["thrust"]["time_s"]), np.array(mo["thrust"]["thrust_N"])
            imp = float(np.sum(0.5 * (ff[1:] + ff[:-1]) * np.diff(tt)))
            mp = mo["propellant_mass_kg"]
            dv += imp / mp * math.log(m0 / (m0 - mp))
    assert ideal_delta_v(c.P, c.I, c.T) == pytest.approx(dv, rel=1e-12)


# ---- item 10: the Isp warning, the banked normal load factor

def test_isp_warning_for_a_thrust_table_with_almost_no_propellant():
    """Oracle: Isp = impulse / (propellant g0) = 1.64e6 / (1e-6 g0) = 1.7e11 s, far outside
    100-500 s."""
    raw = _raw(V07)
    raw["stage"][0]["motor"]["propellant_mass_kg"] = 1e-6
    s = _fly(raw, record=False).summary()
    assert any("S31" in w and "Isp" in w for w in s["warnings"])


def test_isp_warning_for_a_propellant_remaining_table_that_burns_almost_nothing():
    """Oracle: Isp = the table's impulse / (the propellant the propellant_remaining table burns
    g0): 1.64e6 N s over 0.001 kg is 1.7e11 s; the same table burning the 650 kg is 258 s (in
    range: no warning)."""
    for burned, warned in ((0.001, True), (650.0, False)):
        raw = _raw(V07)
        raw["stage"][0]["motor"]["propellant_remaining"] = {"time_s": [0.0, 13.5],
                                                            "mass_kg": [650.0, 650.0 - burned]}
        s = _fly(raw, record=False).summary()
        assert any("S31" in w and "Isp" in w for w in s["warnings"]) == warned, burned


def test_normal_load_factor_is_the_whole_normal_force_at_any_bank():
    """Oracle: the body-axes force balance recomputed from the history's force columns: drag D
    along -v_A, lift L normal to v_A turned by the bank phi about it, alpha the angle from v_A to
    the axis: |F_normal|^2 = D^2 + L^2 - (L cos(phi) sin(alpha) - D cos(alpha))^2; the summary's
    maximum is at least the 0.1 s samples' and within 1 % of it (before: 0.79 g at bank 90 deg
    against 16.7 g at bank 0)."""
    for bank in (0.0, 90.0):
        raw = _raw(HYPERSONIC)
        raw["event"].append({"when": "time:460.0", "do": [f"bank_deg:{bank}"]})
        tr = _fly(raw, HYPERSONIC)
        s = tr.summary()
        d, l, m = tr["drag_N"], tr["lift_N"], tr["mass_kg"]
        a, phi = np.radians(tr["alpha_deg"]), np.radians(tr["bank_deg"])
        fn2 = d * d + l * l - (l * np.cos(phi) * np.sin(a) - d * np.cos(a)) ** 2
        after = tr["time_s"] > s["apogee"]["time_s"]
        sampled = np.max(np.sqrt(fn2[after]) / m[after]) / G0
        got = abs(s["max_load_factor_normal"]["descent"]["value"])
        assert sampled * (1 - 1e-9) <= got <= sampled * 1.01, bank
        comp = s["max_load_factor_normal"]["descent"]
        assert math.hypot(comp["pitch"], comp["side"]) == pytest.approx(got, rel=1e-12)
        if bank == 90.0:
            assert abs(comp["side"]) > 10 * abs(comp["pitch"])


def test_max_mach_on_descent_at_the_cut_off_does_not_depend_on_the_integrator():
    """Oracle: two independent integrators agree, and q at the reported instant is the 100 Pa
    threshold (read off the 0.05 s RK4 history): a body entering at 3 km/s meets q = 100 Pa near
    78 km, where the speed of sound grows downward (U.S. 1976: the temperature rises below the
    mesopause), so its Mach number falls from there: the maximum is the cut-off."""
    def entry(method):
        return {"mission": {"name": "entry"},
                "environment": {"atmosphere": "us1976", "rotation": False},
                "initial_state": {"altitude_m": 120e3, "speed_mps": 3000.0,
                                  "flight_path_angle_deg": -30.0, "dynamics": "turning"},
                "integrator": {"method": method, "max_time_s": 300.0, "output_step_s": 0.05},
                "stage": [{"name": "body", "inert_mass_kg": 100.0,
                           "aero": {"reference_area_m2": 0.1,
                                    "cd": {"mach": [0.0, 30.0], "value": [1.0, 1.0]}}}]}
    tr = lhvts.simulate(mission_from_dict(entry("rk4")))
    rk4 = tr.summary()["max_mach_descent"]
    ad = lhvts.simulate(mission_from_dict(entry("adaptive")), record=False).summary()
    ad = ad["max_mach_descent"]
    assert rk4["at_cutoff"] is True and ad["at_cutoff"] is True
    assert rk4["value"] == pytest.approx(ad["value"], rel=1e-6)
    t, q = tr["time_s"], tr["dynamic_pressure_Pa"]
    assert np.interp(rk4["time_s"], t, q) == pytest.approx(100.0, rel=1e-3)


def test_a_vehicle_that_stops_accelerating_before_the_hold_speed_is_released_there():
    """Oracle: the hold's definition and its physics: a thrust barely above the weight never
    reaches 15 m/s; past the end of its 1 m rail (left at 1.4 s, still accelerating) the vehicle
    is released where it stops accelerating along the axis, i.e. at the largest speed of its
    ramp phase (read off a 0.01 s history),
    below 15 m/s, with the rail-exit warning (not held in the air, not 'never leaves the
    rail')."""
    raw = {"mission": {"name": "slow"},
           "launch": {"elevation_deg": 88.0, "rail_length_m": 1.0},
           "integrator": {"max_time_s": 30.0, "output_step_s": 0.01},
           "stage": [{"name": "slow", "inert_mass_kg": 300.0,
                      "motor": {"propellant_mass_kg": 100.0,
                                "thrust": {"time_s": [0, 0.1, 20], "thrust_N": [4400, 4400, 0]}},
                      "aero": {"reference_area_m2": 0.05,
                               "cd": {"mach": [0, 5], "value": [0.4, 0.4]}}}]}
    tr = lhvts.simulate(mission_from_dict(raw))
    s = tr.summary()
    ramp = np.asarray(tr["phase"]) == "ramp"
    ue = np.sqrt(tr["velocity_east_mps"] ** 2 + tr["velocity_north_mps"] ** 2
                 + tr["velocity_up_mps"] ** 2)
    k = np.searchsorted(tr["time_s"], s["rail_exit"]["time_s"])
    assert ue[k] == pytest.approx(ue[ramp].max(), rel=1e-6)
    assert ue[k] < 15.0
    assert any("rail exit speed" in w for w in s["warnings"])
