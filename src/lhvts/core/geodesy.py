"""Geodesy on the rotating WGS84 ellipsoid (or a sphere): the building blocks of the 3-D engine.

Not used by the flight engine yet (it flies in the equatorial plane, ``earth``); everything here
is compiled numba code without I/O, taking the ellipsoid as arguments ``a`` (equatorial radius,
m) and ``f`` (flattening; ``f = 0`` is a sphere of radius ``a``), so the same functions serve
WGS84 and the spherical test cases. Angles are in radians; see docs/geodesy.md.

Frames: ECEF (Earth-centred, Earth-fixed): z along the rotation axis (north), x through the
equator at longitude 0, y at longitude 90 deg east. Geodetic latitude is the angle of the
ellipsoid's normal with the equatorial plane, the altitude h is measured along that normal.
Local ENU (east, north, up) unit vectors are given in ECEF components.

Sources:
- WGS84 constants: NIMA TR8350.2, 3rd ed. (2000), Tables 3.1-3.2 (taken from ``earth``).
- geodetic from ECEF: B. R. Bowring, Survey Review 23 (181), 1976, 323-327, iterated twice
  (nanometres over the altitudes a flight reaches; about twice as fast as the closed form of
  H. Vermeille, J. Geodesy 76 (2002) 451-454, with its cube root: 30 vs 65 ns per call measured
  side by side while choosing).
- geodesics: T. Vincenty, "Direct and inverse solutions of geodesics on the ellipsoid with
  application of nested equations", Survey Review 23 (176), 1975, 88-93 (series to order f^3;
  sub-millimetre on the Earth). Vincenty's inverse iteration does not converge for some nearly
  antipodal points; then ``geodesic_inverse`` solves the inverse problem by Newton's method on
  the direct problem (azimuth and length) from 36 starting azimuths and keeps the shortest line
  found (``status`` 1; it matched GeographicLib to 0.1 mm on every near-antipodal pair tested),
  or fails (``status`` 2, NaN).
- J2 gravitation: the gradient of U = GM/r [1 - J2 (a/r)^2 P2(z/r)].
"""

from __future__ import annotations

import math

import numpy as np

from lhvts.core import jit
from lhvts.core.earth import (
    GRAVITY_J2, WGS84_A_M, WGS84_GM_M3PS2, WGS84_INV_F, WGS84_J2, WGS84_OMEGA_RADPS,
    gravity_vector, wrap_angle,
)

WGS84_F = 1.0 / WGS84_INV_F
WGS84_E2 = WGS84_F * (2.0 - WGS84_F)            # first eccentricity squared, 0.00669437999014

GEODESIC_OK = 0              # Vincenty's iteration converged
GEODESIC_NEWTON = 1          # near-antipodal: solved by Newton's method on the direct problem
GEODESIC_FAILED = 2          # no solution found (NaN results)



# ---------------------------------------------------------------------------------------------
# geodetic <-> ECEF, local frame

@jit.kernel
def geodetic_to_ecef(lat, lon, h, a, f):
    """ECEF (x, y, z) in m of geodetic latitude ``lat``, longitude ``lon`` (rad) and altitude
    ``h`` (m) above the ellipsoid (a, f)."""
    e2 = f * (2.0 - f)
    sl = math.sin(lat)
    cl = math.cos(lat)
    n = a / math.sqrt(1.0 - e2 * sl * sl)          # prime-vertical radius of curvature
    rho = (n + h) * cl
    return rho * math.cos(lon), rho * math.sin(lon), (n * (1.0 - e2) + h) * sl


@jit.kernel
def ecef_to_geodetic(x, y, z, a, f):
    """Geodetic (latitude rad, longitude rad, altitude m) of the ECEF point (x, y, z) m on the
    ellipsoid (a, f) (``geodetic_frame``, then the two angles). Longitude is in (-pi, pi]; on
    the axis (x = y = 0) it is 0."""
    h, sin_lat, cos_lat, sin_lon, cos_lon = geodetic_frame(x, y, z, a, f)
    return math.atan2(sin_lat, cos_lat), math.atan2(sin_lon, cos_lon), h


@jit.kernel
def geodetic_frame(x, y, z, a, f):
    """``geodetic_frame_n`` with two iterations (the reported latitudes and longitudes)."""
    return geodetic_frame_n(x, y, z, a, f, 2)


@jit.kernel
def geodetic_frame_n(x, y, z, a, f, iterations):
    """The altitude and the sines and cosines of the geodetic latitude and the longitude of the
    ECEF point (x, y, z): (h, sin lat, cos lat, sin lon, cos lon), without an arc tangent (what a
    right-hand side needs: the altitude for the atmosphere, the sines and cosines for the local
    frame). On the axis the longitude is 0 (sin 0, cos 1).

    Bowring's iteration (B. R. Bowring, "Transformation from spatial to geographical
    coordinates", Survey Review 23 (181), 1976, 323-327), twice from the reduced latitude of the
    point, on (sin, cos) pairs so the poles need no special case: against the exact forward
    formula within 5 nm from -1000 km to 5000 km of altitude at every latitude (0.02 um at
    36 000 km; tests). With f = 0 it is the geocentric latitude and |r| - a. One iteration
    (the right-hand side's: its altitude and local up) leaves the altitude within 5 nm too and
    the latitude within 0.7 mm at 300 km of altitude, 6 mm at 1000 km (1e-9 rad of the up
    direction).
    """
    rho = math.sqrt(x * x + y * y)
    if z == 0.0 and rho > 0.0:                      # in the equatorial plane: exact at once
        return rho - a, 0.0, 1.0, y / rho, x / rho
    e2 = f * (2.0 - f)
    b = a * (1.0 - f)
    ep2 = e2 / (1.0 - e2)                           # second eccentricity squared
    sb = a * z                                      # reduced latitude beta: tan = a z / (b rho)
    cb = b * rho
    sp = cp = 0.0
    for _ in range(iterations):
        k = 1.0 / math.sqrt(sb * sb + cb * cb)
        sb *= k
        cb *= k
        sp = z + ep2 * b * sb * sb * sb             # tan(lat) = (z + e'^2 b sin^3 beta) /
        cp = rho - e2 * a * cb * cb * cb            #            (rho - e^2 a cos^3 beta)
        k = 1.0 / math.sqrt(sp * sp + cp * cp)
        sp *= k
        cp *= k
        sb = (1.0 - f) * sp                         # tan(beta) = (1 - f) tan(lat)
        cb = cp
    h = rho * cp + z * sp - a * math.sqrt(1.0 - e2 * sp * sp)
    if rho > 0.0:
        return h, sp, cp, y / rho, x / rho
    return h, sp, cp, 0.0, 1.0


@jit.kernel
def enu_basis(lat, lon):
    """Local east, north and up unit vectors (ECEF components) at geodetic latitude ``lat`` and
    longitude ``lon`` (rad): three 3-tuples. Up is the ellipsoid's normal; at a pole, north is
    the direction of longitude ``lon + 180 deg`` (toward the meridian ``lon``, seen from there)."""
    sl, cl = math.sin(lat), math.cos(lat)
    so, co = math.sin(lon), math.cos(lon)
    east = (-so, co, 0.0)
    north = (-sl * co, -sl * so, cl)
    up = (cl * co, cl * so, sl)
    return east, north, up


@jit.kernel
def ecef_to_enu(dx, dy, dz, lat, lon):
    """Components (east, north, up) of the ECEF vector (dx, dy, dz) at (lat, lon)."""
    sl, cl = math.sin(lat), math.cos(lat)
    so, co = math.sin(lon), math.cos(lon)
    e = -so * dx + co * dy
    n = -sl * co * dx - sl * so * dy + cl * dz
    u = cl * co * dx + cl * so * dy + sl * dz
    return e, n, u


@jit.kernel
def enu_to_ecef(e, n, u, lat, lon):
    """ECEF components of the local vector (east, north, up) at (lat, lon)."""
    sl, cl = math.sin(lat), math.cos(lat)
    so, co = math.sin(lon), math.cos(lon)
    return (-so * e - sl * co * n + cl * co * u,
            co * e - sl * so * n + cl * so * u,
            cl * n + sl * u)


# ---------------------------------------------------------------------------------------------
# gravity

@jit.kernel
def gravitation_j2(x, y, z, gm, a, j2):
    """J2 gravitational acceleration (m/s^2, components along x, y, z of an Earth-centred frame
    with z the rotation axis: ECEF or the inertial frame alike) at (x, y, z) m: the gradient of
    U = GM/r [1 - J2 (a/r)^2 (3 z^2/r^2 - 1)/2] (``earth.gravity_vector``, the engine's). With
    j2 = 0 it is point-mass gravitation."""
    return gravity_vector(x, y, z, 0.0, 0.0, 0.0, GRAVITY_J2, gm, a, j2, 0.0)


@jit.kernel
def centrifugal(x, y, omega):
    """Centrifugal acceleration omega^2 (x, y, 0) (m/s^2) in the frame turning at ``omega`` about z."""
    w2 = omega * omega
    return w2 * x, w2 * y, 0.0


@jit.kernel
def gravity_ecef(x, y, z, gm, a, j2, omega):
    """Gravity in the Earth-fixed frame: J2 gravitation plus the centrifugal term (m/s^2)."""
    gx, gy, gz = gravitation_j2(x, y, z, gm, a, j2)
    cx, cy, cz = centrifugal(x, y, omega)
    return gx + cx, gy + cy, gz + cz


# ---------------------------------------------------------------------------------------------
# geodesics (Vincenty 1975)

@jit.kernel
def _series_ab(cos2_alpha, a, b):
    u2 = cos2_alpha * (a * a - b * b) / (b * b)
    big_a = 1.0 + u2 / 16384.0 * (4096.0 + u2 * (-768.0 + u2 * (320.0 - 175.0 * u2)))
    big_b = u2 / 1024.0 * (256.0 + u2 * (-128.0 + u2 * (74.0 - 47.0 * u2)))
    return big_a, big_b


@jit.kernel
def _delta_sigma(big_b, sin_s, cos_s, cos_2sm):
    c2 = cos_2sm * cos_2sm
    return big_b * sin_s * (cos_2sm + big_b / 4.0 * (
        cos_s * (-1.0 + 2.0 * c2) - big_b / 6.0 * cos_2sm * (-3.0 + 4.0 * sin_s * sin_s)
        * (-3.0 + 4.0 * c2)))


@jit.kernel
def geodesic_direct(lat1, lon1, azi1, s, a, f):
    """The point at distance ``s`` (m, any sign or length: a negative s goes backwards, a long
    one keeps circling) along the geodesic leaving (lat1, lon1) at azimuth ``azi1`` (rad,
    clockwise from north): (lat2, lon2, azi2), lon2 in [-pi, pi), azi2 the forward azimuth there."""
    b = a * (1.0 - f)
    u1 = math.atan2((1.0 - f) * math.sin(lat1), math.cos(lat1))
    su1, cu1 = math.sin(u1), math.cos(u1)
    sa1, ca1 = math.sin(azi1), math.cos(azi1)
    sigma1 = math.atan2(su1, cu1 * ca1)             # tan(sigma1) = tan(U1) / cos(azi1)
    sin_alpha = cu1 * sa1
    cos2_alpha = 1.0 - sin_alpha * sin_alpha
    big_a, big_b = _series_ab(cos2_alpha, a, b)
    sigma0 = s / (b * big_a)
    sigma = sigma0
    cos_2sm = math.cos(2.0 * sigma1 + sigma)
    sin_s, cos_s = math.sin(sigma), math.cos(sigma)
    for _ in range(100):
        cos_2sm = math.cos(2.0 * sigma1 + sigma)
        sin_s, cos_s = math.sin(sigma), math.cos(sigma)
        new = sigma0 + _delta_sigma(big_b, sin_s, cos_s, cos_2sm)
        if abs(new - sigma) < 1e-14:
            sigma = new
            break
        sigma = new
    cos_2sm = math.cos(2.0 * sigma1 + sigma)
    sin_s, cos_s = math.sin(sigma), math.cos(sigma)
    tmp = su1 * sin_s - cu1 * cos_s * ca1
    lat2 = math.atan2(su1 * cos_s + cu1 * sin_s * ca1,
                      (1.0 - f) * math.sqrt(sin_alpha * sin_alpha + tmp * tmp))
    lam = math.atan2(sin_s * sa1, cu1 * cos_s - su1 * sin_s * ca1)
    # lam is the auxiliary-sphere longitude modulo 2 pi; the correction uses sigma whole, and
    # lon2 is taken modulo 2 pi, so the whole turns of lam do not matter
    c = f / 16.0 * cos2_alpha * (4.0 + f * (4.0 - 3.0 * cos2_alpha))
    big_l = lam - (1.0 - c) * f * sin_alpha * (
        sigma + c * sin_s * (cos_2sm + c * cos_s * (-1.0 + 2.0 * cos_2sm * cos_2sm)))
    lon2 = wrap_angle(lon1 + big_l)
    azi2 = math.atan2(sin_alpha, -tmp)
    return lat2, lon2, azi2


@jit.kernel
def _vincenty_inverse(lat1, lon1, lat2, lon2, a, f):
    """(s, azi1, azi2, converged) by Vincenty's iteration on the auxiliary-sphere longitude."""
    b = a * (1.0 - f)
    big_l = wrap_angle(lon2 - lon1)
    u1 = math.atan2((1.0 - f) * math.sin(lat1), math.cos(lat1))
    u2 = math.atan2((1.0 - f) * math.sin(lat2), math.cos(lat2))
    su1, cu1 = math.sin(u1), math.cos(u1)
    su2, cu2 = math.sin(u2), math.cos(u2)
    lam = big_l
    sin_s = cos_s = sigma = cos2_alpha = cos_2sm = 0.0
    sl = cl = 0.0
    ok = False
    for _ in range(200):
        sl, cl = math.sin(lam), math.cos(lam)
        t1 = cu2 * sl
        t2 = cu1 * su2 - su1 * cu2 * cl
        sin_s = math.sqrt(t1 * t1 + t2 * t2)
        if sin_s == 0.0:
            if su1 * su2 + cu1 * cu2 * cl > 0.0:    # the same point
                return 0.0, 0.0, 0.0, True
            break                                   # exactly antipodal: not by this iteration
        cos_s = su1 * su2 + cu1 * cu2 * cl
        sigma = math.atan2(sin_s, cos_s)
        sin_alpha = cu1 * cu2 * sl / sin_s
        cos2_alpha = 1.0 - sin_alpha * sin_alpha
        cos_2sm = cos_s - 2.0 * su1 * su2 / cos2_alpha if cos2_alpha != 0.0 else 0.0
        c = f / 16.0 * cos2_alpha * (4.0 + f * (4.0 - 3.0 * cos2_alpha))
        new = big_l + (1.0 - c) * f * sin_alpha * (
            sigma + c * sin_s * (cos_2sm + c * cos_s * (-1.0 + 2.0 * cos_2sm * cos_2sm)))
        if abs(new) > math.pi:
            break
        if abs(new - lam) < 1e-13:
            lam = new
            ok = True
            break
        lam = new
    if not ok:
        return math.nan, math.nan, math.nan, False
    sl, cl = math.sin(lam), math.cos(lam)
    t1 = cu2 * sl
    t2 = cu1 * su2 - su1 * cu2 * cl
    sin_s = math.sqrt(t1 * t1 + t2 * t2)
    cos_s = su1 * su2 + cu1 * cu2 * cl
    sigma = math.atan2(sin_s, cos_s)
    sin_alpha = cu1 * cu2 * sl / sin_s
    cos2_alpha = 1.0 - sin_alpha * sin_alpha
    cos_2sm = cos_s - 2.0 * su1 * su2 / cos2_alpha if cos2_alpha != 0.0 else 0.0
    big_a, big_b = _series_ab(cos2_alpha, a, b)
    s = b * big_a * (sigma - _delta_sigma(big_b, sin_s, cos_s, cos_2sm))
    azi1 = math.atan2(t1, t2)
    azi2 = math.atan2(cu1 * sl, -su1 * cu2 + cu1 * su2 * cl)
    return s, azi1, azi2, True


@jit.kernel
def _miss(lat, lon, lat2, lon2, a):
    """Local (north, east) offset in m of (lat, lon) from (lat2, lon2), to first order."""
    return (lat - lat2) * a, wrap_angle(lon - lon2) * a * math.cos(lat2)


@jit.kernel
def _newton_from(lat1, lon1, lat2, lon2, a, f, azi, s):
    """Newton's method on (azimuth, length) of the direct problem to reach (lat2, lon2) from
    (lat1, lon1), from the start (azi, s): (s, azi1, azi2, converged)."""
    for _ in range(40):
        la, lo, az2 = geodesic_direct(lat1, lon1, azi, s, a, f)
        rn, re = _miss(la, lo, lat2, lon2, a)
        if math.sqrt(rn * rn + re * re) < 1e-7:
            return s, wrap_angle(azi), az2, True
        h_az, h_s = 1e-7, 1.0
        la1, lo1, _ = geodesic_direct(lat1, lon1, azi + h_az, s, a, f)
        la2, lo2, _ = geodesic_direct(lat1, lon1, azi, s + h_s, a, f)
        n1, e1 = _miss(la1, lo1, lat2, lon2, a)
        n2, e2 = _miss(la2, lo2, lat2, lon2, a)
        j11, j21 = (n1 - rn) / h_az, (e1 - re) / h_az
        j12, j22 = (n2 - rn) / h_s, (e2 - re) / h_s
        det = j11 * j22 - j12 * j21
        if det == 0.0 or det != det:
            break
        d_az = (j22 * rn - j12 * re) / det
        d_s = (-j21 * rn + j11 * re) / det
        azi -= max(-0.1, min(0.1, d_az))
        s -= max(-1e5, min(1e5, d_s))
    return math.nan, math.nan, math.nan, False


@jit.kernel
def _newton_inverse(lat1, lon1, lat2, lon2, a, f):
    """The inverse problem for nearly antipodal points (where Vincenty's iteration fails): the
    shortest of the geodesics found by Newton's method from 36 starting azimuths (10 deg apart)
    with the length of half the meridian."""
    best = math.nan
    b1 = b2 = math.nan
    s0 = math.pi * a * (1.0 - f / 2.0)
    for k in range(36):
        s, a1, a2, ok = _newton_from(lat1, lon1, lat2, lon2, a, f, math.radians(10.0 * k), s0)
        if ok and s > 0.0 and not (s >= best):
            best, b1, b2 = s, a1, a2
    return best, b1, b2, best == best


@jit.kernel
def geodesic_inverse(lat1, lon1, lat2, lon2, a, f):
    """The geodesic from (lat1, lon1) to (lat2, lon2) (rad): (s m, azi1, azi2 rad, status).

    status GEODESIC_OK (0): Vincenty's iteration; GEODESIC_NEWTON (1): a nearly antipodal pair,
    solved by Newton's method on the direct problem from 36 starting azimuths, the shortest line
    found (not proven the shortest, but it matched GeographicLib on every tested pair);
    GEODESIC_FAILED (2): NaN. Coincident points give s = 0, azimuths 0.
    """
    s, a1, a2, ok = _vincenty_inverse(lat1, lon1, lat2, lon2, a, f)
    if ok:
        return s, a1, a2, GEODESIC_OK
    s, a1, a2, ok = _newton_inverse(lat1, lon1, lat2, lon2, a, f)
    if ok:
        return s, a1, a2, GEODESIC_NEWTON
    return math.nan, math.nan, math.nan, GEODESIC_FAILED


@jit.kernel
def downrange_crossrange(lat0, lon0, azi0, lat, lon, a, f, s_prev):
    """Along-track and cross-track position of the point (lat, lon) relative to the geodesic
    leaving the site (lat0, lon0) at azimuth ``azi0`` (all rad): (downrange m, crossrange m,
    iterations).

    downrange: the distance along that geodesic from the site to the foot of the perpendicular
    geodesic from the point; crossrange: the length of that perpendicular, positive when the
    point is to the right of the direction of travel (looking along ``azi0``).

    ``s_prev`` (m) is the continuation: the foot is searched from there and the one within half
    a circumference of it is taken, so that successive calls along a flight unwrap past half a
    circumference; NaN (no previous value) starts from the spherical estimate of the inverse
    problem from the site, which gives the foot nearest to the site. The foot is iterated with
    the spherical right triangle: tan(ds/R) = tan(d/R) cos(beta), beta the angle at the current
    foot between the track and the point, d their distance. The iteration converges
    quadratically (a step of ds leaves about 1e-9 ds^2 / m), so once a step is below 0.1 m it is
    the last: the downrange is then right to ~1e-11 m, and the cross-range is taken from the same
    triangle, sin(x/R) = sin(d/R) sin(beta), which removes the first-order effect of the
    remaining offset of the foot.
    """
    r_mean = a * (1.0 - f / 3.0)
    s = s_prev
    if s != s:
        d, az, _, st = geodesic_inverse(lat0, lon0, lat, lon, a, f)
        if st == GEODESIC_FAILED or d == 0.0:
            s = 0.0
        else:
            sig = d / r_mean
            s = r_mean * math.atan2(math.sin(sig) * math.cos(az - azi0), math.cos(sig))
    x = 0.0
    it = 0
    for it in range(1, 51):
        la, lo, az_track = geodesic_direct(lat0, lon0, azi0, s, a, f)
        d, az_pt, _, st = geodesic_inverse(la, lo, lat, lon, a, f)
        if d == 0.0:
            return s, 0.0, it
        beta = az_pt - az_track
        sig = d / r_mean
        ds = r_mean * math.atan2(math.sin(sig) * math.cos(beta), math.cos(sig))
        s += ds
        if abs(ds) < 0.1:
            x = r_mean * math.asin(max(-1.0, min(1.0, math.sin(sig) * math.sin(beta))))
            break
    return s, x, it


# ---------------------------------------------------------------------------------------------
# arrays (for the studies and the tests; the engine calls the scalar functions)

@jit.allocating
def geodesic_inverse_array(lat1, lon1, lat2, lon2, a, f):
    """geodesic_inverse from the point (lat1, lon1) to each of the points (lat2[i], lon2[i]):
    arrays s, azi1, azi2, status."""
    n = lat2.shape[0]
    s = np.empty(n)
    a1 = np.empty(n)
    a2 = np.empty(n)
    st = np.empty(n, dtype=np.int64)
    for i in range(n):
        s[i], a1[i], a2[i], st[i] = geodesic_inverse(lat1, lon1, lat2[i], lon2[i], a, f)
    return s, a1, a2, st


@jit.allocating
def geodesic_direct_array(lat1, lon1, azi1, s, a, f):
    """geodesic_direct from (lat1, lon1) for each azimuth azi1[i] and length s[i]: lat2, lon2, azi2."""
    n = azi1.shape[0]
    la = np.empty(n)
    lo = np.empty(n)
    az = np.empty(n)
    for i in range(n):
        la[i], lo[i], az[i] = geodesic_direct(lat1, lon1, azi1[i], s[i], a, f)
    return la, lo, az


__all__ = ["WGS84_A_M", "WGS84_F", "WGS84_E2", "WGS84_GM_M3PS2", "WGS84_J2", "WGS84_OMEGA_RADPS",
           "GEODESIC_OK", "GEODESIC_NEWTON", "GEODESIC_FAILED", "wrap_angle", "geodetic_to_ecef",
           "ecef_to_geodetic", "geodetic_frame", "enu_basis", "ecef_to_enu", "enu_to_ecef", "gravitation_j2",
           "centrifugal", "gravity_ecef", "geodesic_direct", "geodesic_inverse",
           "downrange_crossrange", "geodesic_inverse_array", "geodesic_direct_array"]
