"""The right-hand side: one function for every dynamic model and every integrator.

Frame and sign conventions (model.md 1): inertial, Earth-centred; theta is the angle of the
vehicle axis x' from the inertial x axis, counter-clockwise (the paper's theta runs the other
way, hence its d(theta)/dt = -Omega on the ramp). Body axes: e_x = (cos th, sin th),
e_y = (-sin th, cos th). Angle of attack alpha: from v_rel to the axis, counter-clockwise
positive; lift is normal to v_rel on the side of the axis (CL odd in alpha).

Dynamic models (paper Eqs. 1-10):
- ramp: the Earth-relative velocity stays along the rail, which turns with the Earth
  (d theta/dt = Omega, paper Eq. 7); no backward sliding while thrust < axial weight.
- turning: the axis turns with the normal acceleration so the normal body component of the
  (air-relative or inertial) velocity stays constant (paper Eqs. 2, 3). With the "paper" scheme
  the RK4 step applies only the axial acceleration (Eqs. 1, 4) and the integrator rotates the
  tangential velocity by the step's delta-theta afterwards (Eq. 10); the "continuous" form,
  used by the adaptive integrator, is its limit: dv/dt = full acceleration.
- free: full point-mass dynamics (Eqs. 1, 8), axis turning at a constant pitch rate (Eq. 9).
- program: as free, axis elevation above the local horizon from a table vs time.
"""

from __future__ import annotations

import math

from numba import njit

from lhvts.core.atmosphere import atmosphere_state
from lhvts.core.earth import gravity_radial
from lhvts.core.layout import (
    A_VALUE, D_FREE, D_PROGRAM, D_RAMP, D_TURNING, I_ATM, I_GRAV, I_NG, I_NS, I_PROG,
    I_SCHEME, I_WIND, IS, M_BOTTOM, M_FRAME, M_HELD, M_TMID, M_BURN, M_DYN, M_IGN, M_NG, M_PITCH, MS, P_A, P_ALT0, P_DIR,
    P_G0, P_GM, P_HS, P_J2, P_NG, P_OMEGA, P_RHO0, PS, S_AEXIT, S_CDSCALE, S_CLALPHA, S_CLSCALE,
    S_CTHRUST, S_INERT, S_ISP, S_ISPG0, S_ITABLE, S_PROP, S_SREF, S_TSCALE, SI_AERO, SI_CD,
    SI_CDKIND, SI_CDP, SI_CDPKIND, SI_CL, SI_CLKIND, SI_MASSMODE, SI_MOTOR, SI_PROPTAB,
    SI_THRUST, SI_VAC, X_ALPHA, X_ALT, X_DRAG, X_FAX, X_FNO, X_LIFT, X_MACH, X_MASS, X_PRES,
    X_Q, X_RAILS, X_RELX, X_RELY, X_RHO, X_SDD, X_SOUND, X_TEMP, X_THRUST, X_VR, X_VREL,
)
from lhvts.core.tables import integral1c, interp1, interp2, slope1

RAD = math.pi / 180.0


@njit(cache=True, inline="always", error_model="numpy", _nrt=False)
def propellant_left(k, t, P, I, T, M):
    """Propellant mass of stage k at time t (kg)."""
    pb = P_NG + k * PS
    ib = I_NG + k * IS
    prop = P[pb + S_PROP]
    if I[ib + SI_MOTOR] == 0:
        return 0.0
    t_ign = M[M_NG + k * MS + M_IGN]
    if not (t_ign == t_ign) or t < t_ign:          # NaN: not ignited
        return prop
    tau = t - t_ign
    mode = I[ib + SI_MASSMODE]
    scale = P[pb + S_TSCALE]
    if mode == 2:                                  # explicit table of propellant left
        return max(interp1(T, I[ib + SI_PROPTAB], tau), 0.0)
    off = I[ib + SI_THRUST]
    if off < 0:                                    # constant thrust: m_dot = F/(Isp g0)
        mdot = P[pb + S_CTHRUST] * scale / (P[pb + S_ISP] * P[pb + S_ISPG0])
        return max(prop - mdot * tau, 0.0)
    impulse = integral1c(T, off, tau)
    if mode == 1:                                  # m_dot = F/(Isp g0), F scaled
        burned = scale * impulse / (P[pb + S_ISP] * P[pb + S_ISPG0])
    else:                                          # in proportion to impulse: the table burns prop
        burned = prop * impulse / P[pb + S_ITABLE]
    return max(prop - burned, 0.0)


@njit(cache=True, inline="always", error_model="numpy", _nrt=False)
def thrust_of(k, t, p_atm, P, I, T, M):
    """Thrust of stage k's motor at time t (N): E = E_vac - p A_exit for a vacuum table."""
    ib = I_NG + k * IS
    mb = M_NG + k * MS
    if I[ib + SI_MOTOR] == 0 or M[mb + M_BURN] == 0.0:
        return 0.0
    pb = P_NG + k * PS
    tau = t - M[mb + M_IGN]
    off = I[ib + SI_THRUST]
    if off < 0:
        e = P[pb + S_CTHRUST]
    else:
        e = interp1(T, off, tau)
    e *= P[pb + S_TSCALE]
    if I[ib + SI_VAC] != 0:
        e -= p_atm * P[pb + S_AEXIT]
    return max(e, 0.0)


@njit(cache=True, inline="always", error_model="numpy", _nrt=False)
def coefficient(T, off, kind, mach, alpha_deg, odd):
    """A CD or CL table lookup. Alpha tables that start at alpha >= 0 are mirrored to negative
    alpha: even (CD) or odd (CL, ``odd`` true)."""
    if kind == 1:
        return interp1(T, off, mach)
    a = alpha_deg
    sign = 1.0
    if kind == 2:
        if a < 0.0 and T[off + 1] >= 0.0:
            a = -a
            if odd:
                sign = -1.0
        return sign * interp1(T, off, a)
    if kind == 3:
        nx = int(T[off])
        if a < 0.0 and T[off + 2 + nx] >= 0.0:
            a = -a
            if odd:
                sign = -1.0
        return sign * interp2(T, off, mach, a)
    return 0.0


@njit(cache=True, inline="always", error_model="numpy", _nrt=False)
def rail_distance(t, x, y, P):
    """Distance from the rail's base, which turns with the Earth (launch site at angle omega t)."""
    r0 = P[P_A] + P[P_ALT0]
    ang = P[P_OMEGA] * t
    return math.sqrt((x - r0 * math.cos(ang)) ** 2 + (y - r0 * math.sin(ang)) ** 2)


@njit(cache=True, inline="always", error_model="numpy", _nrt=False)
def air_state(s, P, I, T):
    """Position, atmosphere (model.md 2) and air-relative velocity at state s: (r, unit radial
    x, y, altitude, T, p, rho, a, Earth-relative u_x, u_y, v_rel x, y, |v_rel|, Mach, q)."""
    x = s[0]
    y = s[1]
    omega = P[P_OMEGA]
    r = math.sqrt(x * x + y * y)
    ux_r = x / r
    uy_r = y / r
    alt = r - P[P_A]
    temp, pres, rho, sound = atmosphere_state(I[I_ATM], alt, P[P_RHO0], P[P_HS])
    # Earth-relative velocity u = v - omega x r, and air-relative v_rel = u - wind
    ux = s[2] + omega * y
    uy = s[3] - omega * x
    relx = ux
    rely = uy
    if I[I_WIND] >= 0:
        w_e = interp1(T, I[I_WIND], alt)
        relx -= -uy_r * w_e
        rely -= ux_r * w_e
    vrel = math.sqrt(relx * relx + rely * rely)
    mach = vrel / sound if sound > 0.0 else 0.0
    q = 0.5 * rho * vrel * vrel
    return r, ux_r, uy_r, alt, temp, pres, rho, sound, ux, uy, relx, rely, vrel, mach, q


@njit(cache=True, error_model="numpy", _nrt=False)
def sample_air(s, P, I, T, aux):
    """The aux values a summary sample needs (altitude, Mach, q, air data, v_rel), without the
    forces: for summary-only runs' dense samples."""
    (r, ux_r, uy_r, alt, temp, pres, rho, sound, ux, uy, relx, rely, vrel, mach,
     q) = air_state(s, P, I, T)
    aux[X_ALT] = alt
    aux[X_MACH] = mach
    aux[X_Q] = q
    aux[X_RHO] = rho
    aux[X_PRES] = pres
    aux[X_TEMP] = temp
    aux[X_SOUND] = sound
    aux[X_VR] = s[2] * ux_r + s[3] * uy_r
    aux[X_VREL] = vrel
    aux[X_RELX] = relx
    aux[X_RELY] = rely


@njit(cache=True, error_model="numpy", _nrt=False)
def evaluate(t, s, P, I, T, M, split, dy, aux):
    """Right-hand side d(state)/dt at (t, s) for the current mode M; fills aux (see layout X_*).

    state s = (x, y, vx, vy, theta). ``split`` selects the paper's turning scheme (only the axial
    acceleration enters dv/dt; the integrator applies Eq. 10 between steps).
    """
    x = s[0]
    y = s[1]
    vx = s[2]
    vy = s[3]
    th = s[4]
    omega = P[P_OMEGA]
    (r, ux_r, uy_r, alt, temp, pres, rho, sound, ux, uy, relx, rely, vrel, mach,
     q) = air_state(s, P, I, T)
    g = gravity_radial(r, I[I_GRAV], P[P_GM], P[P_A], P[P_J2], P[P_G0])
    cth = math.cos(th)
    sth = math.sin(th)
    # propulsion and mass of the attached stack
    ns = I[I_NS]
    bottom = int(M[M_BOTTOM])
    mass = 0.0
    thrust = 0.0
    burning = False
    for k in range(bottom, ns):
        mass += P[P_NG + k * PS + S_INERT] + propellant_left(k, t, P, I, T, M)
        if M[M_NG + k * MS + M_BURN] != 0.0:
            burning = True
            thrust += thrust_of(k, t, pres, P, I, T, M)
    # aerodynamics of the configuration flying (the stack from the bottom stage up)
    drag = 0.0
    lift = 0.0
    ib = I_NG + bottom * IS
    pb = P_NG + bottom * PS
    alpha = 0.0
    if q > 0.0 and I[ib + SI_AERO] != 0:
        qs = q * P[pb + S_SREF]
        # angle of attack: from v_rel to the axis, counter-clockwise positive (only if needed)
        if (vrel > 1e-9 and (P[pb + S_CLALPHA] != 0.0 or I[ib + SI_CDKIND] >= 2
                             or I[ib + SI_CLKIND] >= 2 or I[ib + SI_CDPKIND] >= 2)):
            alpha = math.atan2(relx * sth - rely * cth, relx * cth + rely * sth)
        alpha_deg = alpha / RAD
        if burning and I[ib + SI_CDPKIND] != 0:
            cd = coefficient(T, I[ib + SI_CDP], I[ib + SI_CDPKIND], mach, alpha_deg, False)
        else:
            cd = coefficient(T, I[ib + SI_CD], I[ib + SI_CDKIND], mach, alpha_deg, False)
        cd *= P[pb + S_CDSCALE]
        cl = P[pb + S_CLALPHA] * alpha
        if I[ib + SI_CLKIND] != 0:
            cl += coefficient(T, I[ib + SI_CL], I[ib + SI_CLKIND], mach, alpha_deg, True)
        cl *= P[pb + S_CLSCALE]
        drag = qs * cd
        lift = qs * cl
    # specific non-gravitational force: thrust along e_x, drag along -v_rel, lift along n
    fx = thrust * cth
    fy = thrust * sth
    if vrel > 1e-9:
        ex = relx / vrel
        ey = rely / vrel
        fx += -drag * ex - lift * ey
        fy += -drag * ey + lift * ex
    fx /= mass
    fy /= mass
    ax = fx - g * ux_r
    ay = fy - g * uy_r
    dyn = int(M[M_DYN])
    dy[0] = vx
    dy[1] = vy
    if dyn == D_RAMP:
        # the Earth-relative velocity u = sdot e_x stays on the rail (which turns at omega):
        # du/dt = sddot e_x + sdot omega e_y, dv/dt = du/dt + omega x v
        wx = -omega * vy
        wy = omega * vx
        sdot = ux * cth + uy * sth
        sdd = (ax - wx) * cth + (ay - wy) * sth
        aux[X_SDD] = sdd
        if M[M_HELD] != 0.0 or (sdot <= 0.0 and sdd < 0.0):   # resting: no backward slide
            sdd = 0.0
        dy[2] = sdd * cth - sdot * omega * sth + wx
        dy[3] = sdd * sth + sdot * omega * cth + wy
        dy[4] = omega
    elif dyn == D_TURNING:
        frame = int(M[M_FRAME])
        if frame == 1:                             # inertial components frozen
            wx = 0.0
            wy = 0.0
            tx = vx
            ty = vy
        else:                                      # air-relative (Earth-relative) components
            wx = -omega * vy
            wy = omega * vx
            tx = ux
            ty = uy
        aex = ax - wx                              # d(u)/dt of a free point mass
        aey = ay - wy
        if frame == 2:                             # trim: axis turns with u, alpha constant
            u2 = tx * tx + ty * ty
            dy[4] = (tx * aey - ty * aex) / u2 if u2 > 1e-6 else 0.0
            dy[2] = ax
            dy[3] = ay
        else:
            vxb = tx * cth + ty * sth              # tangential (axial) component
            a_ax = aex * cth + aey * sth           # paper Eq. 1
            a_no = -aex * sth + aey * cth
            dy[4] = a_no / vxb if abs(vxb) > 1e-3 else 0.0   # paper Eq. 3
            if split:                              # paper Eq. 4 with dv_y'/dt = 0 (Eq. 2)
                dy[2] = a_ax * cth + wx
                dy[3] = a_ax * sth + wy
            else:                                  # continuous limit of Eq. 10
                dy[2] = ax
                dy[3] = ay
    else:
        dy[2] = ax
        dy[3] = ay
        if dyn == D_PROGRAM:
            # theta = phi + dir (pi/2 - elevation(t)): d theta/dt = phi' - dir * elevation'(t)
            dphi = (x * vy - y * vx) / (r * r)
            dy[4] = dphi - P[P_DIR] * slope1(T, I[I_PROG], M[M_TMID]) * RAD   # slope of this step's interval
        else:
            dy[4] = M[M_PITCH]
    aux[X_ALT] = alt
    aux[X_MACH] = mach
    aux[X_Q] = q
    aux[X_MASS] = mass
    aux[X_THRUST] = thrust
    aux[X_DRAG] = drag
    aux[X_LIFT] = lift
    aux[X_RHO] = rho
    aux[X_PRES] = pres
    aux[X_TEMP] = temp
    aux[X_SOUND] = sound
    aux[X_VR] = vx * ux_r + vy * uy_r
    aux[X_VREL] = vrel
    aux[X_RELX] = relx
    aux[X_RELY] = rely
    aux[X_RAILS] = rail_distance(t, x, y, P) if dyn == D_RAMP else 0.0
    aux[X_FAX] = fx * cth + fy * sth
    aux[X_FNO] = -fx * sth + fy * cth
