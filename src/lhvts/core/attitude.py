"""3-D vectors and the vehicle's attitude (docs/frames.md).

The attitude is two unit vectors of the state, inertial components: the axis b (nose direction)
and the pitch axis n (normal to b, toward the right wing). The body's top, the side a positive
pitch raises the nose toward, is n x b. Both turn with the body's angular velocity w:
db/dt = w x b, dn/dt = w x n. There are no elevation or azimuth angles in the state, so nothing
is singular at the vertical; the integrated vectors are renormalised wherever they are used
(``axis``).

Angles "about n" are right-handed about n: positive raises the nose. In the equatorial plane of
the 2-D engine n = -z for a flight to the east and +z to the west.
"""

from __future__ import annotations

import math

from lhvts.core import jit
from lhvts.core.environment import local_frame
from lhvts.core.layout import B_X, B_Y, B_Z, N_X, N_Y, N_Z, P_START_AZ_DEG, X_PITCH_RATE

U2_MIN = 1e-6            # below this |u|^2 (m^2/s^2) a velocity's direction does not turn



@jit.inline
def dot(ax, ay, az, bx, by, bz):
    return ax * bx + ay * by + az * bz


@jit.inline
def cross(ax, ay, az, bx, by, bz):
    return ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx


@jit.inline
def unit(x, y, z):
    """(x, y, z) / |(x, y, z)| (the zero vector stays zero)."""
    r = math.sqrt(x * x + y * y + z * z)
    if r > 0.0:
        return x / r, y / r, z / r
    return 0.0, 0.0, 0.0


@jit.inline
def axis(s):
    """The unit axis b and pitch axis n of state s (renormalised; n made normal to b)."""
    b_x, b_y, b_z = unit(s[B_X], s[B_Y], s[B_Z])
    k = dot(s[N_X], s[N_Y], s[N_Z], b_x, b_y, b_z)
    n_x, n_y, n_z = unit(s[N_X] - k * b_x, s[N_Y] - k * b_y, s[N_Z] - k * b_z)
    return b_x, b_y, b_z, n_x, n_y, n_z


@jit.inline
def set_axis(y, b_x, b_y, b_z, n_x, n_y, n_z):
    """Write the attitude (b, n) into state y."""
    y[B_X] = b_x
    y[B_Y] = b_y
    y[B_Z] = b_z
    y[N_X] = n_x
    y[N_Y] = n_y
    y[N_Z] = n_z


@jit.inline
def turn(s, w_x, w_y, w_z, dy):
    """d(b)/dt and d(n)/dt of a body turning at the angular velocity w (inertial components)."""
    dy[B_X], dy[B_Y], dy[B_Z] = cross(w_x, w_y, w_z, s[B_X], s[B_Y], s[B_Z])
    dy[N_X], dy[N_Y], dy[N_Z] = cross(w_x, w_y, w_z, s[N_X], s[N_Y], s[N_Z])


@jit.inline
def angle_about(ax, ay, az, bx, by, bz, nx, ny, nz):
    """The angle from a to b about the unit vector n (right-handed), of their projections on the
    plane normal to n: atan2((a x b) . n, a . b)."""
    cx, cy, cz = cross(ax, ay, az, bx, by, bz)
    return math.atan2(dot(cx, cy, cz, nx, ny, nz), dot(ax, ay, az, bx, by, bz))


@jit.inline
def rotate(vx, vy, vz, kx, ky, kz, ang):
    """v turned by ``ang`` about the unit vector k, right-handed (Rodrigues)."""
    c = math.cos(ang)
    s = math.sin(ang)
    wx, wy, wz = cross(kx, ky, kz, vx, vy, vz)
    d = dot(kx, ky, kz, vx, vy, vz) * (1.0 - c)
    return vx * c + wx * s + kx * d, vy * c + wy * s + ky * d, vz * c + wz * s + kz * d


@jit.inline
def elevation_axis(el, sa, ca, e_x, e_y, e_z, nn_x, nn_y, nn_z, u_x, u_y, u_z):
    """(b, n) of an axis at elevation ``el`` (rad) above the horizon and at the azimuth whose
    sine and cosine are (sa, ca) (from north clockwise) in the local frame east e, north nn, up
    u: b = cos el h + sin el u with h the horizontal direction of the azimuth, n = h x u (the
    right wing, horizontal)."""
    h_x = sa * e_x + ca * nn_x
    h_y = sa * e_y + ca * nn_y
    h_z = sa * e_z + ca * nn_z
    ce = math.cos(el)
    se = math.sin(el)
    n_x, n_y, n_z = cross(h_x, h_y, h_z, u_x, u_y, u_z)
    return (ce * h_x + se * u_x, ce * h_y + se * u_y, ce * h_z + se * u_z, n_x, n_y, n_z)


@jit.inline
def pitch_about(s, q, dy, aux):
    """The attitude's rates of a body pitching at q (rad/s, nose up) about its pitch axis n."""
    turn(s, q * s[N_X], q * s[N_Y], q * s[N_Z], dy)
    aux[X_PITCH_RATE] = q


@jit.inline
def path_rate(t_x, t_y, t_z, du_x, du_y, du_z):
    """The angular velocity of the direction of a velocity t with rate du: (t x du) / |t|^2
    (0 below U2_MIN). The axis of the trim frame and of an attitude command turns with it."""
    u2 = t_x * t_x + t_y * t_y + t_z * t_z
    if u2 > U2_MIN:
        w_x, w_y, w_z = cross(t_x, t_y, t_z, du_x, du_y, du_z)
        return w_x / u2, w_y / u2, w_z / u2
    return 0.0, 0.0, 0.0


@jit.kernel
def set_elevation(y, el_deg, P):
    """Set the axis of state y to the elevation el_deg above the local (geodetic) horizon, in
    the vertical plane of the launch azimuth (the 2-D engine's launch direction)."""
    _, _, sp, cp, so, co = local_frame(y, P)
    u_x, u_y, u_z = cp * co, cp * so, sp
    e_x, e_y, e_z = -so, co, 0.0
    nn_x, nn_y, nn_z = cross(u_x, u_y, u_z, e_x, e_y, e_z)
    sa, ca = sincos_deg(P[P_START_AZ_DEG])
    b = elevation_axis(el_deg * math.pi / 180.0, sa, ca, e_x, e_y, e_z, nn_x, nn_y, nn_z, u_x,
                       u_y, u_z)
    set_axis(y, b[0], b[1], b[2], b[3], b[4], b[5])


@jit.inline
def sincos_deg(deg):
    """(sin, cos) of an angle in degrees, exact at the multiples of 90 (an east or west azimuth
    has no north component at all)."""
    q = math.floor(deg / 90.0)
    if deg - 90.0 * q == 0.0:
        k = int(q) % 4
        if k == 0:
            return 0.0, 1.0
        if k == 1:
            return 1.0, 0.0
        if k == 2:
            return 0.0, -1.0
        return -1.0, 0.0
    a = deg * math.pi / 180.0
    return math.sin(a), math.cos(a)
