"""Oracles of the 3-D engine (issue 13): symmetry over a non-rotating sphere (a coast from four
sites, one arc over the pole; a rail launch with motor, drag and staging from five sites, one
over the pole), vacuum Kepler from an off-equator site, Coriolis deflections on a rotating
sphere, the bank angle's mirror symmetry, azimuth 270 = direction west, and the history's
downrange / crossrange on WGS84 against GeographicLib.

The missions are written in the mission-file keys of the 3-D interface (docs of issue 13:
[launch] latitude_deg / longitude_deg / azimuth_deg, [initial_state] latitude_deg /
longitude_deg / heading_deg / velocity_north_mps, the bank_deg: action; outputs: the summary's
apogee / impact / event latitude_deg, longitude_deg, crossrange_m, heading_deg, launch_site, the
history's latitude_deg, longitude_deg, crossrange_m). A mission at latitude 0, longitude 0 and
heading 90 is written without those keys, so it is also today's equatorial flight: those cases
(and every closed-form helper's own test) pass on the 2-D engine; the others wait for the 3-D
engine. The downrange axis of an [initial_state] flight is taken as the geodesic leaving its
initial sub-point at heading_deg (as the launch azimuth of a [launch]).

Every closed form is a helper with its own test: the great-circle direct problem, azimuth and
distance against pyproj.Geod on a sphere, the Kepler arc against today's equatorial engine, the
first-order Coriolis formulas against an independent scipy integration of the rotating-frame
equations (which also bounds their neglected second-order terms), the foot-of-perpendicular
solver on points constructed with pyproj, the spherical along/cross-track split and the event
check on constructed entries, the heading equation's no-lift term on the great circle.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from test_engine_physics import kepler_ballistic

from lhvts.core.earth import WGS84_OMEGA_RADPS as OMEGA
from lhvts.flight import simulate
from lhvts.input import mission_from_dict

R = 6371000.0                   # the test sphere's radius, m
G0 = 9.80665                    # constant gravity of the Coriolis cases, m/s^2

VACUUM_SPHERE = {"earth": "sphere", "radius_m": R, "gravity": "point_mass", "rotation": False,
                 "atmosphere": "none"}
ROTATING_CONSTANT_G = {"earth": "sphere", "radius_m": R, "gravity": "constant", "g0_mps2": G0,
                       "rotation": True, "atmosphere": "none"}


# ---------------------------------------------------------------------------------------------
# missions

def mission(state: dict, env: dict, *, lat=0.0, lon=0.0, heading=90.0, method="rk4", step=0.01,
            tmax=3000.0, rtol=1e-8, atol=1e-6, events=(), stage=None, name="oracle",
            output_step=1.0):
    """A mission from an [initial_state] at (lat, lon) flying at ``heading``; the 3-D keys are
    written only off the 2-D defaults (latitude 0, longitude 0, heading 90 = east)."""
    st = dict(state)
    if lat != 0.0:
        st["latitude_deg"] = lat
    if lon != 0.0:
        st["longitude_deg"] = lon
    if heading != 90.0:
        st["heading_deg"] = heading
    raw = {"mission": {"name": name}, "environment": dict(env), "initial_state": st,
           "integrator": {"method": method, "step_s": step, "output_step_s": output_step,
                          "max_time_s": tmax, "rtol": rtol, "atol": atol},
           "stage": [stage or {"name": "body", "inert_mass_kg": 100.0}]}
    if events:
        raw["event"] = [dict(e) for e in events]
    return mission_from_dict(raw, source=f"{name}.toml")


def fly(m) -> dict:
    return simulate(m).summary()


# ---------------------------------------------------------------------------------------------
# closed forms (each tested by itself below)

def _enu(lat_deg, lon_deg):
    """Unit vectors up, east, north at (lat, lon) on the sphere (Earth-centred axes)."""
    p, q = math.radians(lat_deg), math.radians(lon_deg)
    up = np.array([math.cos(p) * math.cos(q), math.cos(p) * math.sin(q), math.sin(p)])
    east = np.array([-math.sin(q), math.cos(q), 0.0])
    north = np.array([-math.sin(p) * math.cos(q), -math.sin(p) * math.sin(q), math.cos(p)])
    return up, east, north


def _great_circle(lat_deg, lon_deg, azimuth_deg, distance_m, radius_m):
    """Position and direction of travel (unit vectors) at ``distance_m`` along the great circle
    leaving (lat, lon) at ``azimuth_deg``: the circle of the plane spanned by the site's up
    vector u and its direction t = cos(A) north + sin(A) east, u cos(d) + t sin(d)."""
    up, east, north = _enu(lat_deg, lon_deg)
    a, d = math.radians(azimuth_deg), distance_m / radius_m
    t = math.cos(a) * north + math.sin(a) * east
    return up * math.cos(d) + t * math.sin(d), t * math.cos(d) - up * math.sin(d)


def great_circle_direct(lat_deg, lon_deg, azimuth_deg, distance_m, radius_m=R):
    """The point at ``distance_m`` along the great circle leaving (lat, lon) at ``azimuth_deg``
    (from north, clockwise) on a sphere (_great_circle; latitude by atan2, well conditioned up
    to the poles). Returns (lat, lon) in degrees, lon in [-180, 180]."""
    x, _ = _great_circle(lat_deg, lon_deg, azimuth_deg, distance_m, radius_m)
    return math.degrees(math.atan2(x[2], math.hypot(x[0], x[1]))), math.degrees(math.atan2(x[1], x[0]))


def great_circle_azimuth(lat_deg, lon_deg, azimuth_deg, distance_m, radius_m=R):
    """The azimuth (deg, 0..360) of travel along the same great circle at ``distance_m`` from
    the site: the direction of travel in the point's east/north axes (undefined at a pole)."""
    _, w = _great_circle(lat_deg, lon_deg, azimuth_deg, distance_m, radius_m)
    la, lo = great_circle_direct(lat_deg, lon_deg, azimuth_deg, distance_m, radius_m)
    _, east, north = _enu(la, lo)
    return math.degrees(math.atan2(w @ east, w @ north)) % 360.0


def along_cross_track(lat0_deg, lon0_deg, azimuth_deg, lat_deg, lon_deg, radius_m=R):
    """Downrange and crossrange of (lat, lon) relative to the great circle leaving (lat0, lon0)
    at ``azimuth_deg`` on a sphere: the point's angle along the circle's plane (atan2 of its
    components along the site's up vector and direction of travel) and its angle out of the
    plane (positive to the right of travel), times the radius. m."""
    up, east, north = _enu(lat0_deg, lon0_deg)
    a = math.radians(azimuth_deg)
    t = math.cos(a) * north + math.sin(a) * east
    left = np.cross(up, t)
    p, _, _ = _enu(lat_deg, lon_deg)
    return (radius_m * math.atan2(p @ t, p @ up),
            -radius_m * math.asin(max(-1.0, min(1.0, p @ left))))


def angle_diff_deg(a, b):
    """a - b wrapped into [-180, 180)."""
    return (a - b + 180.0) % 360.0 - 180.0


def great_circle_distance(lat1_deg, lon1_deg, lat2_deg, lon2_deg, radius_m=R):
    """Distance on a sphere (haversine form: accurate for small distances)."""
    p1, p2 = math.radians(lat1_deg), math.radians(lat2_deg)
    dp, dl = p2 - p1, math.radians(lon2_deg - lon1_deg)
    h = math.sin(dp / 2) ** 2 + math.cos(p1) * math.cos(p2) * math.sin(dl / 2) ** 2
    return 2 * radius_m * math.asin(min(1.0, math.sqrt(h)))


def kepler_from_state(alt_m, speed_mps, fpa_deg, radius_m=R):
    """The vacuum two-body arc from altitude ``alt_m`` over a non-rotating sphere (speed and
    flight-path angle inertial = Earth-relative): (apogee altitude, time to apogee, range along
    the ground = R x central angle, time of flight to altitude 0), from kepler_ballistic of
    test_engine_physics (energy, angular momentum, the conic, Kepler's equation). The arc lies
    in the plane of the site's great circle at the launch azimuth, whatever the azimuth."""
    g = math.radians(fpa_deg)
    ra, t_apo, sweep, t_imp = kepler_ballistic(radius_m + alt_m, speed_mps * math.sin(g),
                                               speed_mps * math.cos(g), radius_m)
    return ra - radius_m, t_apo, radius_m * sweep, t_imp


def drop_east_m(lat_deg, h_m, g=G0, omega=OMEGA):
    """First-order Coriolis deflection (east) of a body dropped from rest (Earth-relative) at
    height h: x = (1/3) omega g t^3 cos(lat), t = sqrt(2 h / g) (integrating the Coriolis
    acceleration 2 omega cos(lat) g t of the free fall twice)."""
    t = math.sqrt(2 * h_m / g)
    return omega * g * t ** 3 * math.cos(math.radians(lat_deg)) / 3.0


def vertical_launch_west_m(lat_deg, apogee_m, g=G0, omega=OMEGA):
    """First-order Coriolis deflection (west) of a body launched straight up to height h and
    falling back: (4/3) omega cos(lat) sqrt(8 h^3 / g) (the classical result: -omega cos(lat)
    g t^3 / 3 with t = 2 v0 / g, v0 = sqrt(2 g h), counted positive to the west)."""
    return 4.0 / 3.0 * omega * math.cos(math.radians(lat_deg)) * math.sqrt(8 * apogee_m ** 3 / g)


def coriolis_tolerance(h_m, g=G0, omega=OMEGA, radius_m=R):
    """Relative size of the terms the first-order formulas neglect, summed: the centrifugal
    acceleration omega^2 R changes the effective gravity (the fall time: omega^2 R cos^2(lat) /
    (2 g)) and drives an equatorward drift whose own Coriolis deflection is omega^2 R sin^2(lat)
    / g of the first-order one: at most omega^2 R / g = 3.5e-3 together; the curvature of the
    sphere and the change of the lever arm over the fall (conservation of angular momentum about
    the axis instead of a flat Earth) are of order h / R, counted twice (2 h / R = 3.1e-3 at
    10 km); terms of order (omega t)^2 (1e-5) are covered by these."""
    return omega ** 2 * radius_m / g + 2 * h_m / radius_m


def rotating_sphere_fall(lat_deg, h_m, v_up_mps=0.0, g=G0, omega=OMEGA, radius_m=R):
    """Independent reference: scipy DOP853 (rtol 1e-12) of the Earth-relative equations of
    motion on a rotating sphere with constant radial gravity, a = -g r/|r| - 2 w x v - w x (w x r),
    from (lat, lon 0, height h) with Earth-relative velocity v_up straight up, to |r| = R.
    Returns (time of flight, east displacement R cos(lat) dlon, north displacement R dlat,
    impact latitude, impact longitude (deg))."""
    from scipy.integrate import solve_ivp

    la = math.radians(lat_deg)
    up = np.array([math.cos(la), 0.0, math.sin(la)])
    w = np.array([0.0, 0.0, omega])

    def f(t, s):
        r, v = s[:3], s[3:]
        a = -g * r / np.linalg.norm(r) - 2 * np.cross(w, v) - np.cross(w, np.cross(w, r))
        return np.concatenate([v, a])

    def ground(t, s):
        return np.linalg.norm(s[:3]) - radius_m
    ground.terminal, ground.direction = True, -1

    s0 = np.concatenate([(radius_m + h_m) * up, v_up_mps * up])
    if v_up_mps > 0 and h_m == 0:           # leave the ground before looking for the impact
        s0 = solve_ivp(f, (0, 1.0), s0, method="DOP853", rtol=1e-12, atol=1e-9).y[:, -1]
        t0 = 1.0
    else:
        t0 = 0.0
    sol = solve_ivp(f, (t0, 1e4), s0, method="DOP853", rtol=1e-12, atol=1e-9, events=ground)
    r = sol.y_events[0][0][:3]
    lon = math.atan2(r[1], r[0])
    lat = math.asin(r[2] / np.linalg.norm(r))
    return (sol.t_events[0][0], radius_m * math.cos(la) * lon, radius_m * (lat - la),
            math.degrees(lat), math.degrees(lon))


# ---------------------------------------------------------------------------------------------
# the helpers' own tests (pass on today's engine)

def test_great_circle_direct_matches_pyproj_on_a_sphere():
    """Oracle: pyproj.Geod (GeographicLib) on a sphere of radius R, 500 random sites, azimuths
    and distances up to 19000 km: the end point to 1e-6 m, the azimuth of travel there
    (great_circle_azimuth) to 1e-9 deg; sites within 0.01 deg of a pole, across it (1e-6 m);
    and the equator, where the direct problem is a longitude step d/R."""
    pyproj = pytest.importorskip("pyproj")
    geod = pyproj.Geod(a=R, b=R)
    rng = np.random.default_rng(13)
    lat = np.degrees(np.arcsin(rng.uniform(-1, 1, 500)))
    lon = rng.uniform(-180, 180, 500)
    az = rng.uniform(0, 360, 500)
    dist = rng.uniform(0, 1.9e7, 500)
    lon2, lat2, _ = geod.fwd(lon, lat, az, dist)
    for i in range(500):
        mine = great_circle_direct(lat[i], lon[i], az[i], dist[i])
        assert great_circle_distance(*mine, lat2[i], lon2[i]) < 1e-6
    _, _, back = geod.fwd(lon, lat, az, dist)
    for i in range(500):
        assert abs(angle_diff_deg(great_circle_azimuth(lat[i], lon[i], az[i], dist[i]), back[i] + 180.0)) < 1e-9
    for lat0 in (89.99, -89.9999, 89.999999):      # near the poles, across them
        for d in (1.0, 1112.0, 4663.0, 50e3):
            lo2, la2, _ = geod.fwd(45.0, lat0, 0.0, d)
            assert great_circle_distance(*great_circle_direct(lat0, 45.0, 0.0, d), la2, lo2) < 1e-6
    la, lo = great_circle_direct(0.0, 10.0, 90.0, 1000e3)
    assert la == pytest.approx(0.0, abs=1e-12) and lo == pytest.approx(10.0 + math.degrees(1000e3 / R), abs=1e-12)


def test_great_circle_distance_matches_pyproj_on_a_sphere():
    """Oracle: pyproj.Geod.inv on the same sphere, random pairs (1e-6 m) and pairs a millimetre
    apart (1e-8 m: the haversine form keeps small distances)."""
    pyproj = pytest.importorskip("pyproj")
    geod = pyproj.Geod(a=R, b=R)
    rng = np.random.default_rng(7)
    lat1, lat2 = (np.degrees(np.arcsin(rng.uniform(-1, 1, 300))) for _ in range(2))
    lon1, lon2 = (rng.uniform(-180, 180, 300) for _ in range(2))
    _, _, d = geod.inv(lon1, lat1, lon2, lat2)
    for i in range(300):
        assert great_circle_distance(lat1[i], lon1[i], lat2[i], lon2[i]) == pytest.approx(d[i], abs=1e-6)
        la, lo = great_circle_direct(lat1[i], lon1[i], 33.0, 1e-3)
        assert great_circle_distance(lat1[i], lon1[i], la, lo) == pytest.approx(1e-3, abs=1e-8)


def test_along_cross_track_recovers_constructed_points():
    """Oracle: construction with the great-circle direct problem (itself checked against
    pyproj): a point s along the circle from the site, then x at right angles to it (to the
    right for x > 0), has downrange s and crossrange x (1e-6 m), for offsets of centimetres to
    50 km, at sites up to 85 deg."""
    rng = np.random.default_rng(11)
    for _ in range(200):
        lat0, lon0, az = rng.uniform(-85, 85), rng.uniform(-180, 180), rng.uniform(0, 360)
        d, x = rng.uniform(0, 5e6), rng.choice([1e-2, 20.0, 5e4]) * rng.choice([-1, 1])
        la, lo = great_circle_direct(lat0, lon0, az, d)
        la2, lo2 = great_circle_direct(la, lo, great_circle_azimuth(lat0, lon0, az, d) + 90.0, x)
        got = along_cross_track(lat0, lon0, az, la2, lo2)
        assert got == pytest.approx((d, x), abs=1e-6)


@pytest.mark.parametrize("method", ["rk4", "adaptive"])
def test_kepler_helper_matches_the_equatorial_engine(method):
    """Oracle: the Kepler closed form (kepler_from_state) against today's equatorial flight
    (the 2-D case of the 3-D oracle below: latitude 0, heading 90, same tolerances as
    test_engine_physics), written in the speed / flight-path-angle form."""
    alt, v, fpa = 100e3, math.hypot(3000.0, 2000.0), math.degrees(math.atan2(2000.0, 3000.0))
    s = fly(mission({"altitude_m": alt, "speed_mps": v, "flight_path_angle_deg": fpa}, VACUUM_SPHERE,
                    method=method, rtol=1e-12, atol=1e-9))
    apo, t_apo, rng, t_imp = kepler_from_state(alt, v, fpa)
    assert s["apogee"]["altitude_m"] == pytest.approx(apo, rel=1e-6)
    assert s["apogee"]["time_s"] == pytest.approx(t_apo, abs=1e-6)
    assert s["impact"]["time_s"] == pytest.approx(t_imp, rel=1e-6)
    assert s["impact"]["downrange_m"] == pytest.approx(rng, rel=1e-6)


@pytest.mark.parametrize("lat", [0.0, 45.0, 70.0])
def test_coriolis_formulas_within_their_second_order_tolerance(lat):
    """Oracle: an independent scipy integration of the rotating-frame equations (centrifugal and
    Coriolis terms, constant radial gravity on the sphere) bounds the first-order formulas: the
    drop from 10 km and the vertical launch at 500 m/s (apogee v0^2 / 2g = 12.7 km) land east /
    west by the formula to within coriolis_tolerance(h)."""
    t, east, *_ = rotating_sphere_fall(lat, 10e3)
    want = drop_east_m(lat, 10e3)
    assert t == pytest.approx(math.sqrt(2 * 10e3 / G0), rel=coriolis_tolerance(10e3))
    assert abs(east / want - 1) < coriolis_tolerance(10e3)
    h = 500.0 ** 2 / (2 * G0)
    _, east, *_ = rotating_sphere_fall(lat, 0.0, 500.0)
    assert abs(-east / vertical_launch_west_m(lat, h) - 1) < coriolis_tolerance(h)


# ---------------------------------------------------------------------------------------------
# symmetry: a non-rotating sphere with point-mass gravity has no preferred site or azimuth

SYM_STATE = {"altitude_m": 100e3, "speed_mps": 4000.0, "flight_path_angle_deg": 40.0}
SITES = [(0.0, 0.0, 90.0), (37.0, -20.0, 10.0), (-60.0, 150.0, 233.0), (80.0, 0.0, 0.0)]
SYM_REL = 1e-9        # RK4 commutes with a rotation of the state: round-off only
CROSS_ABS_M = 1e-6    # out-of-plane round-off: ~sqrt(steps) eps |r| ~ 1e-7 m over the flight


def _sym(lat, lon, heading):
    return fly(mission(SYM_STATE, VACUUM_SPHERE, lat=lat, lon=lon, heading=heading, step=0.02))


@pytest.mark.parametrize("site", SITES[1:], ids=lambda s: f"{s[0]:g},{s[1]:g},{s[2]:g}")
def test_same_flight_from_any_site_and_azimuth(site):
    """Oracle: symmetry. Over a non-rotating sphere with point-mass gravity and no air, the same
    initial speed and flight-path angle from (lat, lon, heading) = (37,-20,10), (-60,150,233) and
    (80,0,0) (this one over the pole: 2020 km of range from 80 N northward) fly the equatorial
    eastward flight (0,0,90): apogee altitude and time, impact downrange and time to 1e-9
    relative (RK4 with a fixed step is equivariant under rotations; the adaptive error norm,
    component by component, is not, so only RK4 is held to round-off)."""
    ref, s = _sym(*SITES[0]), _sym(*site)
    for sec, key in (("apogee", "altitude_m"), ("apogee", "time_s"), ("apogee", "downrange_m"),
                     ("impact", "time_s"), ("impact", "downrange_m")):
        assert s[sec][key] == pytest.approx(ref[sec][key], rel=SYM_REL), (sec, key)


def assert_events_on_the_great_circle(s, site):
    """Every summary event entry on the site's great circle at its azimuth: crossrange 0
    (CROSS_ABS_M), latitude/longitude the great-circle point at its downrange (1e-6 m apart), and
    (moving horizontally faster than 1 m/s) heading the azimuth of travel along the great circle
    there (1e-6 deg)."""
    lat, lon, az = site
    assert s["events"]
    for e in s["events"]:
        label = e["event"]
        assert abs(e["crossrange_m"]) < CROSS_ABS_M, label
        want = great_circle_direct(lat, lon, az, e["downrange_m"])
        assert great_circle_distance(e["latitude_deg"], e["longitude_deg"], *want) < 1e-6, label
        v, gam = e["speed_mps"], e["flight_path_angle_deg"]
        if gam is not None and v * math.cos(math.radians(gam)) > 1.0:
            assert abs(angle_diff_deg(e["heading_deg"],
                                      great_circle_azimuth(lat, lon, az, e["downrange_m"]))) < 1e-6, label


def test_event_check_accepts_the_great_circle_and_nothing_else():
    """Oracle: construction. Event entries built on the great circle from (80 N, 0, heading 0)
    (one of them past the pole) pass assert_events_on_the_great_circle; moving one 1 mm across
    the track (its crossrange still 0), reporting a crossrange of 1e-5 m for a point on the
    track, or turning its heading by 1e-5 deg, fails it."""
    site = (80.0, 0.0, 0.0)

    def entry(d, dx=0.0, dh=0.0):
        la, lo = great_circle_direct(*site, d)
        if dx:
            la, lo = great_circle_direct(la, lo, great_circle_azimuth(80.0, 0.0, 0.0, d) + 90.0, dx)
        return {"event": f"d={d}", "downrange_m": d, "crossrange_m": dx, "latitude_deg": la,
                "longitude_deg": lo, "speed_mps": 100.0, "flight_path_angle_deg": 10.0,
                "heading_deg": great_circle_azimuth(80.0, 0.0, 0.0, d) + dh}

    good = [entry(d) for d in (0.0, 5e5, 1.5e6, 3e6)]
    assert_events_on_the_great_circle({"events": good}, site)
    moved, claims = entry(1.5e6, dx=1e-3), entry(1.5e6)
    moved["crossrange_m"], claims["crossrange_m"] = 0.0, 1e-5
    for bad in (moved, claims, entry(1.5e6, dh=1e-5)):
        with pytest.raises(AssertionError):
            assert_events_on_the_great_circle({"events": good + [bad]}, site)


@pytest.mark.parametrize("site", SITES, ids=lambda s: f"{s[0]:g},{s[1]:g},{s[2]:g}")
def test_impact_on_the_great_circle_of_the_launch_azimuth(site):
    """Oracle: spherical trigonometry. The flight stays in the plane of the site's great circle
    at its azimuth: impact crossrange 0 (1e-6 m of round-off) and the impact latitude and
    longitude are the great-circle direct point (great_circle_direct) at the impact downrange
    from the site (1e-6 m apart); the apogee too, at the apogee downrange; and every event entry
    (assert_events_on_the_great_circle: position, crossrange, heading along the great circle)."""
    lat, lon, heading = site
    s = _sym(*site)
    assert abs(s["impact"]["crossrange_m"]) < CROSS_ABS_M
    for sec in ("impact", "apogee"):
        want = great_circle_direct(lat, lon, heading, s[sec]["downrange_m"])
        got = (s[sec]["latitude_deg"], s[sec]["longitude_deg"])
        assert great_circle_distance(*got, *want) < 1e-6, (sec, got, want)
    assert_events_on_the_great_circle(s, site)
    if site == SITES[3]:                           # over the pole: the far side, longitude 180
        assert s["impact"]["downrange_m"] > R * math.radians(10.0)
        assert abs(abs(s["impact"]["longitude_deg"]) - 180.0) < 1e-9


# ---------------------------------------------------------------------------------------------
# Kepler from an off-equator site at an azimuth

KEPLER_SITE = (35.0, 25.0, 40.0)


@pytest.mark.parametrize("method", ["rk4", "adaptive"])
def test_vacuum_kepler_from_an_off_equator_site(method):
    """Oracle: Kepler's closed form (kepler_from_state: apogee, time to apogee, range = central
    angle x R, time of flight by Kepler's equation) and the great-circle direct formula for the
    impact point, over a non-rotating sphere from (35 N, 25 E) at azimuth 40 deg, the velocity
    given by its north/east/up components; tolerances of the 2-D Kepler test (1e-6 relative,
    apogee time 1e-6 s), impact point within 1e-6 of the range, crossrange 1e-6 m (every
    Runge-Kutta stage lies in the orbit's plane)."""
    lat, lon, hd = KEPLER_SITE
    alt, vh, vu = 100e3, 3000.0, 2000.0
    state = {"altitude_m": alt, "velocity_east_mps": vh * math.sin(math.radians(hd)),
             "velocity_north_mps": vh * math.cos(math.radians(hd)), "velocity_up_mps": vu}
    s = fly(mission(state, VACUUM_SPHERE, lat=lat, lon=lon, heading=hd, method=method,
                    rtol=1e-12, atol=1e-9))
    apo, t_apo, rng, t_imp = kepler_from_state(alt, math.hypot(vh, vu), math.degrees(math.atan2(vu, vh)))
    assert s["apogee"]["altitude_m"] == pytest.approx(apo, rel=1e-6)
    assert s["apogee"]["time_s"] == pytest.approx(t_apo, abs=1e-6)
    assert s["impact"]["time_s"] == pytest.approx(t_imp, rel=1e-6)
    assert s["impact"]["downrange_m"] == pytest.approx(rng, rel=1e-6)
    assert abs(s["impact"]["crossrange_m"]) < 1e-6
    want = great_circle_direct(lat, lon, hd, rng)
    got = (s["impact"]["latitude_deg"], s["impact"]["longitude_deg"])
    assert great_circle_distance(*got, *want) < 1e-6 * rng


# ---------------------------------------------------------------------------------------------
# Coriolis on a rotating sphere (constant radial gravity, vacuum)

DROP_H = 10e3
UP_V = 500.0
UP_H = UP_V ** 2 / (2 * G0)
CORIOLIS_LATS = [0.0, 45.0, 70.0]


def _drop(lat):
    return fly(mission({"altitude_m": DROP_H}, ROTATING_CONSTANT_G, lat=lat, lon=0.0, tmax=200.0))


def _up(lat):
    return fly(mission({"altitude_m": 0.0, "velocity_up_mps": UP_V}, ROTATING_CONSTANT_G, lat=lat,
                       tmax=400.0))


def _east_from_longitude(s, lat):
    return R * math.cos(math.radians(lat)) * math.radians(s["impact"]["longitude_deg"])


@pytest.mark.parametrize("lat", CORIOLIS_LATS)
def test_drop_from_rest_lands_east(lat):
    """Oracle: the first-order Coriolis deflection (1/3) omega g t^3 cos(lat), t = sqrt(2h/g),
    of a body dropped from rest (Earth-relative) at 10 km in vacuum, within the neglected
    second-order terms (coriolis_tolerance: omega^2 R / g + 2 h / R = 6.6e-3 relative), measured
    as the impact downrange along heading 90 from the drop point; and, tighter, the independent
    scipy integration of the rotating-frame equations (rotating_sphere_fall; its impact point's
    downrange by along_cross_track) to 1e-6 relative."""
    s = _drop(lat)
    east = s["impact"]["downrange_m"]
    assert east > 0
    assert abs(east / drop_east_m(lat, DROP_H) - 1) < coriolis_tolerance(DROP_H)
    t, _, _, la, lo = rotating_sphere_fall(lat, DROP_H)
    assert east == pytest.approx(along_cross_track(lat, 0.0, 90.0, la, lo)[0], rel=1e-6)
    assert s["impact"]["time_s"] == pytest.approx(t, rel=1e-9)


@pytest.mark.parametrize("lat", CORIOLIS_LATS)
def test_drop_impact_longitude_is_east_of_the_sub_point(lat):
    """Oracle: the same first-order deflection and scipy reference, seen in the impact longitude
    (R cos(lat) dlon east of the drop point, which is at longitude 0), and the equatorward drift
    the centrifugal term drives (scipy reference, its crossrange by along_cross_track, 1e-6
    relative or 1e-6 m) in the crossrange (positive to the right of heading 90: south)."""
    s = _drop(lat)
    east = _east_from_longitude(s, lat)
    assert abs(east / drop_east_m(lat, DROP_H) - 1) < coriolis_tolerance(DROP_H)
    _, east_ref, _, la, lo = rotating_sphere_fall(lat, DROP_H)
    assert east == pytest.approx(east_ref, rel=1e-6)
    cross_ref = along_cross_track(lat, 0.0, 90.0, la, lo)[1]
    assert s["impact"]["crossrange_m"] == pytest.approx(cross_ref, rel=1e-6, abs=1e-6)
    assert (cross_ref > 10.0) if lat > 0 else (abs(cross_ref) < 1e-9)


@pytest.mark.parametrize("lat", CORIOLIS_LATS)
def test_vertical_launch_lands_west(lat):
    """Oracle: the classical first-order deflection (4/3) omega cos(lat) sqrt(8 h^3 / g) to the
    west of a vertical launch (Earth-relative velocity straight up, 500 m/s, apogee h = v0^2/2g
    = 12.7 km) in vacuum, within coriolis_tolerance(h) (omega^2 R / g + 2 h / R = 7.5e-3
    relative), measured as the impact downrange along heading 90 (negative: west); and the
    scipy integration (rotating_sphere_fall) to 1e-6 relative."""
    s = _up(lat)
    west = -s["impact"]["downrange_m"]
    assert west > 0
    assert abs(west / vertical_launch_west_m(lat, UP_H) - 1) < coriolis_tolerance(UP_H)
    _, _, _, la, lo = rotating_sphere_fall(lat, 0.0, UP_V)
    assert -west == pytest.approx(along_cross_track(lat, 0.0, 90.0, la, lo)[0], rel=1e-6)


@pytest.mark.parametrize("lat", CORIOLIS_LATS)
def test_vertical_launch_impact_longitude_is_west_of_the_site(lat):
    """Oracle: the same first-order deflection and scipy reference in the impact longitude."""
    s = _up(lat)
    west = -_east_from_longitude(s, lat)
    assert abs(west / vertical_launch_west_m(lat, UP_H) - 1) < coriolis_tolerance(UP_H)
    _, east_ref, *_ = rotating_sphere_fall(lat, 0.0, UP_V)
    assert -west == pytest.approx(east_ref, rel=1e-6)


# ---------------------------------------------------------------------------------------------
# bank angle: a lifting glide banked at +b and -b is mirrored about the launch azimuth's plane

GLIDE_ENV = {"earth": "sphere", "radius_m": R, "gravity": "point_mass", "rotation": False,
             "atmosphere": "exponential", "rho0_kgpm3": 1.225, "scale_height_m": 7200.0}
GLIDER = {"name": "glider", "inert_mass_kg": 400.0,
          "aero": {"reference_area_m2": 0.15, "cl_alpha_per_rad": 8.0,
                   "cd": {"mach": [0.0, 2.0, 5.0, 10.0], "value": [0.30, 0.35, 0.28, 0.25]}}}
GLIDE_STATE = {"altitude_m": 30e3, "speed_mps": 2000.0, "flight_path_angle_deg": 0.0}
GLIDE_SITES = [(0.0, 0.0, 90.0), (30.0, 10.0, 45.0)]


def _glide_mission(do, site, method="rk4", output_step=1.0):
    lat, lon, hd = site
    events = [{"when": "time:0", "do": ["alpha_deg:2"] + list(do)}]
    return mission(GLIDE_STATE, GLIDE_ENV, lat=lat, lon=lon, heading=hd, method=method,
                   tmax=600.0, events=events, stage=GLIDER, name="glide", output_step=output_step)


def _glide(do, site, method="rk4"):
    return fly(_glide_mission(do, site, method))


def _numbers(d, path=""):
    """Every number of a summary by its path (for bit-identity), the timing and event labels
    excepted."""
    out = {}
    if isinstance(d, dict):
        for k, v in d.items():
            if k in ("engine_s", "event"):
                continue
            out.update(_numbers(v, f"{path}.{k}"))
    elif isinstance(d, list):
        for i, v in enumerate(d):
            out.update(_numbers(v, f"{path}[{i}]"))
    elif d is None or isinstance(d, (int, float)):
        out[path] = d
    return out


@pytest.mark.parametrize("site, method", [(GLIDE_SITES[0], "rk4"), (GLIDE_SITES[0], "adaptive"),
                                          (GLIDE_SITES[1], "rk4")],
                         ids=["0,0,90-rk4", "0,0,90-adaptive", "30,10,45-rk4"])
def test_bank_mirrors_the_crossrange(site, method):
    """Oracle: mirror symmetry. Over a non-rotating sphere without wind the plane of the launch
    azimuth's great circle is a plane of symmetry: a lifting glide (30 km, 2000 m/s, alpha 2 deg
    from t = 0 to the ground) banked at +20 deg and at -20 deg has crossranges a and b with
    a + b ~ 0 (1e-6 of |a|) and equal downranges and times (1e-9 relative); the bank turns the
    glide by kilometres, to the right (positive crossrange) for a positive bank. Adaptive only
    from the equator eastward, where the mirror is z -> -z: its error norm, component by
    component, is invariant under that and not under the mirror about a tilted plane (there the
    two flights agree to the integration tolerance only)."""
    p, m = _glide(["bank_deg:20"], site, method), _glide(["bank_deg:-20"], site, method)
    a, b = p["impact"]["crossrange_m"], m["impact"]["crossrange_m"]
    assert a > 1000.0
    assert abs(a + b) < 1e-6 * abs(a)
    assert p["impact"]["downrange_m"] == pytest.approx(m["impact"]["downrange_m"], rel=1e-9)
    assert p["impact"]["time_s"] == pytest.approx(m["impact"]["time_s"], rel=1e-9)


@pytest.mark.parametrize("site", GLIDE_SITES, ids=lambda s: f"{s[0]:g},{s[1]:g},{s[2]:g}")
def test_bank_zero_is_the_unbanked_flight(site):
    """Oracle: identity. bank_deg:0 leaves the lift where it is: the summary is the unbanked
    flight's, bit for bit (every number; the timing and the event labels, which list the
    actions, excepted), and it has no crossrange."""
    s0, s = _glide(["bank_deg:0"], site), _glide([], site)
    assert _numbers(s0) == _numbers(s)
    assert abs(s["impact"]["crossrange_m"]) < 1e-6


# ---------------------------------------------------------------------------------------------
# a rail launch with motor, drag and the paper's ramp and turning models: the same symmetry

MINIMAL = Path(__file__).resolve().parent / "missions" / "minimal.toml"
LAUNCH_SITES = [(0.0, 0.0, 90.0), (37.0, -20.0, 10.0), (-60.0, 150.0, 233.0), (89.0, 45.0, 180.0),
                (89.99, 45.0, 0.0)]
# the site-independent quantities of the summary (the engine's own order of things)
INVARIANT = [("apogee", "altitude_m"), ("apogee", "time_s"), ("apogee", "downrange_m"),
             ("impact", "time_s"), ("impact", "downrange_m"), ("impact", "speed_mps"),
             ("rail_exit", "time_s"), ("rail_exit", "speed_mps"),
             ("max_dynamic_pressure_ascent", "value_Pa"), ("max_dynamic_pressure_ascent", "time_s"),
             ("max_mach_ascent", "value"), ("max_mach_descent", "value"),
             ("final", "altitude_m"), ("final", "mass_kg")]


LAUNCH_SPHERE = {"earth": "sphere", "radius_m": R, "gravity": "point_mass", "rotation": False,
                 "atmosphere": "us1976"}
LAUNCH_WGS84 = {"earth": "wgs84", "gravity": "j2", "rotation": True, "atmosphere": "us1976"}


def _launch(site=None, env=LAUNCH_SPHERE, launch_extra=None):
    import tomllib
    raw = tomllib.loads(MINIMAL.read_text())
    raw["environment"] = dict(env)
    raw["launch"] = {"elevation_deg": 80.0, "rail_length_m": 5.0, **(launch_extra or {})}
    if site is not None and site != (0.0, 0.0, 90.0):
        lat, lon, az = site
        raw["launch"].update(latitude_deg=lat, longitude_deg=lon, azimuth_deg=az)
    return fly(mission_from_dict(raw, source=str(MINIMAL)))


@pytest.mark.parametrize("site", LAUNCH_SITES[1:], ids=lambda s: f"{s[0]:g},{s[1]:g},{s[2]:g}")
def test_rail_launch_from_any_site_is_the_equatorial_launch(site):
    """Oracle: symmetry, for a powered flight through the air. Over a non-rotating sphere with
    point-mass gravity and an atmosphere that depends on the altitude only (US 1976, no wind), a
    rail launch (motor, drag, ramp then turning manoeuvre, staging) at azimuth A from any site,
    one a degree from the pole, one 1.1 km from it heading north (the flight passes over the
    pole, where east and north turn round), is the equatorial eastward launch: every
    site-independent summary quantity to 1e-9 relative (or 1e-6 absolute: the final altitude is
    0 to the impact root-finder's 1e-8 m), and the flight stays in the vertical plane of the
    launch azimuth (impact crossrange within 1e-6 m, impact point and every event entry on the
    site's great circle at A, headings along it); the summary's launch_site echoes the inputs."""
    ref, s = _launch(LAUNCH_SITES[0]), _launch(site)
    for sec, key in INVARIANT:
        assert s[sec][key] == pytest.approx(ref[sec][key], rel=SYM_REL, abs=1e-6), (sec, key)
    assert abs(s["impact"]["crossrange_m"]) < CROSS_ABS_M
    want = great_circle_direct(site[0], site[1], site[2], s["impact"]["downrange_m"])
    assert great_circle_distance(s["impact"]["latitude_deg"], s["impact"]["longitude_deg"], *want) < 1e-6
    assert_events_on_the_great_circle(s, site)
    want_site = {"latitude_deg": site[0], "longitude_deg": site[1], "altitude_m": 0.0,
                 "azimuth_deg": site[2]}
    assert {k: s["launch_site"][k] for k in want_site} == pytest.approx(want_site, abs=1e-12)


def test_azimuth_270_is_direction_west():
    """Oracle: the shorthand of the interface (issue 13): direction = "west" is azimuth 270 at the
    equator, on today's rotating WGS84 Earth with J2: the two flights agree in every number of
    the summary (1e-9 relative or 1e-6 absolute; the comparison of test_planar_parity); and
    direction = "east" with azimuth_deg = 270 is refused naming the key."""
    from test_planar_parity import compare

    from lhvts.errors import InputError
    west = json.loads(json.dumps(_launch(env=LAUNCH_WGS84, launch_extra={"direction": "west"})))
    az = json.loads(json.dumps(_launch(env=LAUNCH_WGS84, launch_extra={"azimuth_deg": 270.0})))
    assert west["impact"]["downrange_m"] > 1000.0
    assert compare(west, az) == []
    with pytest.raises(InputError) as exc:
        _launch(env=LAUNCH_WGS84, launch_extra={"direction": "east", "azimuth_deg": 270.0})
    assert "launch." in (exc.value.key or "") and ("azimuth" in str(exc.value) or "direction" in str(exc.value))


# ---------------------------------------------------------------------------------------------
# the history's downrange and crossrange on the WGS84 ellipsoid, against GeographicLib

def _foot(geod, lat0, lon0, az0, lat, lon, s_guess):
    """Independent downrange/crossrange: the foot of the perpendicular from (lat, lon) to the
    geodesic leaving (lat0, lon0) at az0, as the root in s of cos(azimuth from the foot to the
    point - azimuth of the geodesic at the foot) (pyproj.Geod.fwd / inv, scipy brentq);
    crossrange the distance at the foot, positive to the right."""
    from scipy.optimize import brentq

    def angle(s):
        lo, la, back = geod.fwd(lon0, lat0, az0, s)
        az_to, _, d = geod.inv(lo, la, lon, lat)
        return math.radians(az_to - (back + 180.0)), d

    def f(s):
        return math.cos(angle(s)[0])

    a, b = s_guess - 2000.0, s_guess + 2000.0
    s = brentq(f, a, b, xtol=1e-7, rtol=1e-15)
    beta, d = angle(s)
    return s, math.copysign(d, math.sin(beta))


def test_foot_helper_recovers_constructed_points():
    """Oracle: construction with pyproj.Geod on WGS84: a point built by going s along the
    geodesic from the site at its azimuth, then x at right angles to it (to the right for x > 0),
    has downrange s and crossrange x: _foot returns them to 1e-6 m, from a guess 1.5 km off."""
    pyproj = pytest.importorskip("pyproj")
    geod = pyproj.Geod(ellps="WGS84")
    rng = np.random.default_rng(5)
    for _ in range(40):
        lat0, lon0 = rng.uniform(-80, 80), rng.uniform(-180, 180)
        az0, s, x = rng.uniform(0, 360), rng.uniform(1e3, 5e6), rng.uniform(-50e3, 50e3)
        lo, la, back = geod.fwd(lon0, lat0, az0, s)
        lo2, la2, _ = geod.fwd(lo, la, back + 180.0 + 90.0, x)
        got = _foot(geod, lat0, lon0, az0, la2, lo2, s + 1500.0)
        assert got == pytest.approx((s, x), abs=1e-6)


def test_history_downrange_and_crossrange_match_geographiclib():
    """Oracle: pyproj.Geod (GeographicLib) on WGS84 and a root-finder: along a flight over the
    rotating WGS84 Earth with J2 from (50 N, 10 E) at heading 30 (the Coriolis effect gives it
    kilometres of crossrange), every 50th history row's downrange_m and crossrange_m are the
    foot of the perpendicular from its latitude_deg / longitude_deg to the launch azimuth's
    geodesic and the distance to it, to 1 mm (issue 13)."""
    pyproj = pytest.importorskip("pyproj")
    geod = pyproj.Geod(ellps="WGS84")
    state = {"altitude_m": 0.0, "speed_mps": 3000.0, "flight_path_angle_deg": 45.0}
    env = {"earth": "wgs84", "gravity": "j2", "rotation": True, "atmosphere": "none"}
    tr = simulate(mission(state, env, lat=50.0, lon=10.0, heading=30.0, tmax=1000.0))
    lat, lon = tr["latitude_deg"], tr["longitude_deg"]
    dr, xr = tr["downrange_m"], tr["crossrange_m"]
    assert abs(xr[-1]) > 1000.0 and dr[-1] > 500e3
    for i in range(1, len(lat), 50):
        s, x = _foot(geod, 50.0, 10.0, 30.0, lat[i], lon[i], dr[i])
        assert dr[i] == pytest.approx(s, abs=1e-3), i
        assert xr[i] == pytest.approx(x, abs=1e-3), i


def heading_rate_dps(lift_n, bank_deg, mass_kg, v_mps, gamma_deg, heading_deg, lat_deg, r_m):
    """The point-mass heading equation over a non-rotating sphere (no wind: Earth-relative =
    air-relative = inertial velocity): V cos(gamma) dpsi/dt = L sin(bank) / m
    + (V^2 / r) cos^2(gamma) sin(psi) tan(lat), psi from north clockwise (the second term: the
    meridians converge, so a great circle's heading changes). deg/s."""
    g, p, la = (math.radians(x) for x in (gamma_deg, heading_deg, lat_deg))
    rate = (lift_n * math.sin(math.radians(bank_deg)) / (mass_kg * v_mps * math.cos(g))
            + v_mps / r_m * math.cos(g) * math.sin(p) * math.tan(la))
    return math.degrees(rate)


def test_heading_equation_without_lift_follows_the_great_circle():
    """Oracle: spherical trigonometry. Without lift (or bank 0) heading_rate_dps is the rate of
    turn of the azimuth along a great circle flown level at speed V (great_circle_azimuth
    differentiated by central differences), at sites and headings of both hemispheres, to
    1e-6 relative."""
    v = 2000.0
    for lat, lon, az in [(30.0, 10.0, 45.0), (-50.0, 20.0, 300.0), (70.0, -5.0, 100.0)]:
        for d in (0.0, 2e5, 1e6):
            h = 1.0
            rate = angle_diff_deg(great_circle_azimuth(lat, lon, az, d + v * h),
                                  great_circle_azimuth(lat, lon, az, d - v * h)) / (2 * h)
            la, _ = great_circle_direct(lat, lon, az, d)
            want = heading_rate_dps(0.0, 0.0, 1.0, v, 0.0, great_circle_azimuth(lat, lon, az, d), la, R)
            assert rate == pytest.approx(want, rel=1e-6), (lat, az, d)


@pytest.mark.parametrize("bank", [20.0, -35.0])
@pytest.mark.parametrize("site", GLIDE_SITES, ids=lambda s: f"{s[0]:g},{s[1]:g},{s[2]:g}")
def test_bank_turns_at_the_rate_of_the_heading_equation(site, bank):
    """Oracle: the heading equation of a banked point mass (heading_rate_dps, e.g. N. X. Vinh,
    Optimal trajectories in atmospheric flight, 1981, ch. 2): the history's heading_deg,
    differentiated by central differences over +-0.1 s at 5, 20 and 60 s (truncation ~1e-6 of
    the rate), turns at L sin(bank) / (m V cos gamma) plus the meridians' convergence, with
    L, m, V, gamma, latitude and radius from the same history rows, to 1e-4 relative: the
    bank's sign (positive turns right) and its size (degrees, the lift rotated about v_A by
    exactly the bank) both."""
    tr = simulate(_glide_mission([f"bank_deg:{bank:g}"], site, output_step=0.1))
    t = np.asarray(tr["time_s"])
    for tc in (5.0, 20.0, 60.0):
        i = int(np.argmin(np.abs(t - tc)))
        assert abs(t[i] - tc) < 1e-9 and abs(t[i - 1] - (tc - 0.1)) < 1e-9 and abs(t[i + 1] - (tc + 0.1)) < 1e-9
        dpsi = angle_diff_deg(tr["heading_deg"][i + 1], tr["heading_deg"][i - 1]) / (t[i + 1] - t[i - 1])
        want = heading_rate_dps(tr["lift_N"][i], bank, tr["mass_kg"][i], tr["speed_air_mps"][i],
                                tr["flight_path_angle_air_deg"][i], tr["heading_deg"][i],
                                tr["latitude_deg"][i], R + tr["altitude_m"][i])
        assert math.copysign(1.0, dpsi) == math.copysign(1.0, bank)
        assert dpsi == pytest.approx(want, rel=1e-4), tc
