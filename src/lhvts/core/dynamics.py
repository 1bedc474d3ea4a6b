"""The right-hand side: one function for every dynamic model and every integrator.

``evaluate(t, y, P, I, T, M, split, dy, aux)`` fills dy = d(y)/dt and the aux values (layout
``X_*``) for the mode M, in this order (each stage a small function of its own module):

1. environment (``environment.air_state``): position, altitude, atmosphere, wind, v_A, Mach, q;
   gravity (``earth.gravity_vector``: J2 as a vector);
2. propulsion and mass (``propulsion.stack_mass_thrust``: the mass from the propellant states,
   thrust from the motor model; d(propellant)/dt = -m_dot into dy after the dynamic model,
   ``propulsion.propellant_rates``, so that no store into dy sits amid the force computation);
3. aerodynamics (``aerodynamics.aero_forces``): drag and lift of the configuration in force,
   plus the drag of deployed recovery devices (``aerodynamics.recovery_drag``);
4. the specific non-gravitational force (``specific_force``), plus a during-routine's extra
   force when one is bound (``userfn.extra_force``; docs/routines.md), then the dynamic model
   of the phase (``phases``), which turns it into d(v_I)/dt and the attitude's rates d(b)/dt,
   d(n)/dt (in free flight a bound pitch-rate routine gives the pitch rate, ``userfn.pitch_rate``;
   in the program model a bound elevation routine replaces the pitch program,
   ``userfn.elevation_rate``); under an attitude command (``guidance``) the axis the forces see
   is the command's and the phase is ``phases.guided``; in the program model it is the
   program's (``program_axis``);
5. the quadratures (``heating``): d(heat load)/dt = the stagnation-point heat flux;
6. the extra states of a during-routine with hook "states" (``userfn.extra_state_rates``,
   docs/routines.md): their derivatives into dy[NSTATE:], from the whole state and aux.

Frames and sign conventions (docs/frames.md): inertial, Earth-centred, z along the rotation
axis; the attitude is the axis b and the pitch axis n (``attitude``); body axes: axial along b,
normal along n x b (the top, nose-up side), side along n. A new force model adds its
acceleration in ``aerodynamics.forces`` (or a stage of its own before it), with its parameters
in the registry.
"""

from __future__ import annotations

import math

from lhvts.core import jit
from lhvts.core.aerodynamics import V_MIN_MPS, bank_angle, forces
from lhvts.core.attitude import (
    axis, cross, dot, elevation_axis, pitch_about, sincos_deg, unit,
)
from lhvts.core.earth import gravity_vector
from lhvts.core.environment import (
    AIR_MACH, AIR_PRES, AIR_R, AIR_RHO, AIR_UE_X, AIR_UE_Y, AIR_UE_Z, AIR_UP_X, AIR_UP_Y,
    AIR_UP_Z, AIR_VA,
    AIR_VA_X, AIR_VA_Y, AIR_VA_Z, air_state, store_air, wind_rate,
)
from lhvts.core.heating import stagnation_heat_flux
from lhvts.core import airbreathing
from lhvts.core.layout import I_N_ABQ
from lhvts.core.propulsion import propellant_rates
from lhvts.core.layout import RT_FORCE, RT_PITCH_RATE, X_USER_F_A, X_USER_F_N, X_USER_RATE
from lhvts.core.layout import (
    B_X, DYN_PROGRAM, DYN_RAMP, DYN_RIGID, DYN_TURNING, GUIDE_NONE, GUIDE_ROUTINE, HEAT_LOAD, I_GRAVITY,
    I_N_XSTATE, I_PROGRAM_AZ_TAB, I_PROGRAM_TAB, I_RT_ELEV_ADDR, I_RT_FORCE_ADDR, I_RT_RATE_ADDR,
    M_DYN, M_GUIDE, M_SITE_RHO, M_SITE_Z, M_T_MID, N_Z, P_EARTH_A_M, P_EARTH_GM,
    P_EARTH_J2, P_EARTH_OMEGA, P_G0_MPS2, P_START_AZ_DEG, R_X, R_Y, R_Z, V_X, V_Y, V_Z, X_ALPHA,
    X_BANK, X_DRAG_N, X_F_AXIAL, X_F_NORMAL, X_F_SIDE, X_GUIDE_CMD_RATE, X_GUIDE_FPA_G, X_GUIDE_G,
    X_GUIDE_SAT, X_HEAT_FLUX, X_LIFT_N, X_MASS_KG, X_PITCH_RATE, X_RAIL_S_M, X_SPEED_E_MPS,
    X_THRUST_N, X_TIME_S, W_X, W_Y, W_Z,
)
from lhvts.core.guidance import G_IDLE, active, command_axis, following
from lhvts.core.phases import free, guided, ramp, translate, turning
from lhvts.core.rigidbody import rigid
from lhvts.core.tables import interp1, slope1
from lhvts.core.userfn import alpha_refresh, elevation_rate, extra_force, pitch_rate
from lhvts.core.userfn import check_outputs, extra_state_rates

RAD = math.pi / 180.0


@jit.inline
def rail_distance(t, s, P, M):
    """Distance from the rail's base, which turns with the Earth (the site at longitude omega t
    in the inertial frame)."""
    ang = P[P_EARTH_OMEGA] * t
    rho = M[M_SITE_RHO]
    d_x = s[R_X] - rho * math.cos(ang)
    d_y = s[R_Y] - rho * math.sin(ang)
    d_z = s[R_Z] - M[M_SITE_Z]
    return math.sqrt(d_x * d_x + d_y * d_y + d_z * d_z)


@jit.inline
def body_components(f_x, f_y, f_z, b_x, b_y, b_z, n_x, n_y, n_z):
    """(axial, normal, side) components in body axes of an inertial-axes vector: along b,
    n x b (the top) and n."""
    t_x, t_y, t_z = cross(n_x, n_y, n_z, b_x, b_y, b_z)
    return (dot(f_x, f_y, f_z, b_x, b_y, b_z), dot(f_x, f_y, f_z, t_x, t_y, t_z),
            dot(f_x, f_y, f_z, n_x, n_y, n_z))


@jit.kernel
def program_axis(t, s, air, P, I, T):
    """The pitch program's attitude (b, n) at (t, s): the axis at the table's elevation above
    the local (geodetic) horizon, in the vertical plane of the table's azimuth or, without an
    azimuth table, of the launch azimuth (the 2-D engine's launch direction)."""
    up_x, up_y, up_z = air[AIR_UP_X], air[AIR_UP_Y], air[AIR_UP_Z]
    el = interp1(T, I[I_PROGRAM_TAB], t) * RAD
    e_x, e_y, e_z = unit(-up_y, up_x, 0.0)
    nn_x, nn_y, nn_z = cross(up_x, up_y, up_z, e_x, e_y, e_z)
    if I[I_PROGRAM_AZ_TAB] >= 0:
        sa, ca = sincos_deg(interp1(T, I[I_PROGRAM_AZ_TAB], t))
    else:
        sa, ca = sincos_deg(P[P_START_AZ_DEG])
    return elevation_axis(el, sa, ca, e_x, e_y, e_z, nn_x, nn_y, nn_z, up_x, up_y, up_z)


@jit.inline
def frame_rate_about(s, n_x, n_y, n_z, r_m):
    """The local vertical's turn about n (rad/s): ((r x v) / r^2) . n, the rate at which an axis
    at constant elevation pitches in inertial space."""
    w_x, w_y, w_z = cross(s[R_X], s[R_Y], s[R_Z], s[V_X], s[V_Y], s[V_Z])
    return dot(w_x, w_y, w_z, n_x, n_y, n_z) / (r_m * r_m)


@jit.inline
def seen_axis(t, s, air, P, I, T, M):
    """The attitude (b, n) the forces see at (t, s): the command while following it (where v_A
    is defined), the pitch program's in the program model, else the integrated one."""
    if following(M) and air[AIR_VA] > V_MIN_MPS:
        return command_axis(t, s, air, P, I, T, M)
    if int(M[M_DYN]) == DYN_PROGRAM and I[I_RT_ELEV_ADDR] == 0 and M[M_GUIDE] == GUIDE_NONE:
        return program_axis(t, s, air, P, I, T)
    return axis(s)


@jit.inline
def body_specific_force(t, s, air, P, I, T, M):
    """(axial, normal, side) specific non-gravitational force (m/s^2) at (t, s) whose
    environment (``environment.air_state``) is ``air``: stages 2 to 4 of ``evaluate`` without the
    dynamic model (the monitors of the load factors use it along the flow)."""
    b_x, b_y, b_z, n_x, n_y, n_z = seen_axis(t, s, air, P, I, T, M)
    f = forces(t, s, air, b_x, b_y, b_z, n_x, n_y, n_z, P, I, T, M, s, False)
    return body_components(f[5], f[6], f[7], b_x, b_y, b_z, n_x, n_y, n_z)


@jit.inline
def phase_rates(t, s, air, a_x, a_y, a_z, b_x, b_y, b_z, n_x, n_y, n_z, split, P, I, T, M, dy,
                aux):
    """d(v_I)/dt and the attitude's rates by the dynamic model in force."""
    dyn = int(M[M_DYN])
    if dyn == DYN_RAMP:
        ramp(s, a_x, a_y, a_z, air[AIR_UE_X], air[AIR_UE_Y], air[AIR_UE_Z], air[AIR_UP_X],
             air[AIR_UP_Y], air[AIR_UP_Z], b_x, b_y, b_z, P, M, dy, aux)
    elif dyn == DYN_TURNING:
        dW_x, dW_y, dW_z = wind_rate(s, P, I, T)
        turning(s, a_x, a_y, a_z, air[AIR_VA_X], air[AIR_VA_Y], air[AIR_VA_Z], dW_x, dW_y, dW_z,
                b_x, b_y, b_z, split, P, M, dy, aux)
    elif dyn == DYN_PROGRAM:
        translate(a_x, a_y, a_z, dy)
        frame = frame_rate_about(s, n_x, n_y, n_z, air[AIR_R])
        if I[I_RT_ELEV_ADDR] != 0:  # a during-routine commands the axis elevation
            pitch_about(s, elevation_rate(t, s, P, I, M, aux) + frame, dy, aux)
        else:                       # the program's axis is algebraic: set after every step
            for k in range(B_X, N_Z + 1):
                dy[k] = 0.0
            aux[X_PITCH_RATE] = slope1(T, I[I_PROGRAM_TAB], M[M_T_MID]) * RAD + frame
    else:
        if I[I_RT_RATE_ADDR] != 0:  # a during-routine commands the pitch rate
            translate(a_x, a_y, a_z, dy)
            pitch_about(s, pitch_rate(t, s, P, I, aux), dy, aux)
            check_outputs(RT_PITCH_RATE, t, aux[X_USER_RATE], 0.0, M)
        else:
            free(s, a_x, a_y, a_z, M, dy, aux)


@jit.kernel
def evaluate(t, s, P, I, T, M, split, dy, aux):
    """Right-hand side d(y)/dt at (t, s) for the current mode M; fills aux (layout X_*).

    ``split`` selects the paper's turning scheme (only the axial acceleration enters dv/dt; the
    integrator applies Eq. 10 between steps)."""
    air = air_state(s, P, I, T)
    g_x, g_y, g_z = gravity_vector(s[R_X], s[R_Y], s[R_Z], air[AIR_UP_X], air[AIR_UP_Y],
                                   air[AIR_UP_Z], I[I_GRAVITY], P[P_EARTH_GM], P[P_EARTH_A_M],
                                   P[P_EARTH_J2], P[P_G0_MPS2])
    if M[M_GUIDE] == GUIDE_ROUTINE:  # an alpha routine's command at this (t, s); it
        store_air(s, air, aux)       # sees this call's air state
        aux[X_TIME_S] = t
        alpha_refresh(t, s, P, I, M, aux)
    b_x, b_y, b_z, n_x, n_y, n_z = seen_axis(t, s, air, P, I, T, M)
    mass, thrust, drag, lift, alpha, f_x, f_y, f_z = forces(t, s, air, b_x, b_y, b_z, n_x, n_y,
                                                            n_z, P, I, T, M, dy, False)
    store_air(s, air, aux)
    aux[X_MASS_KG] = mass
    aux[X_THRUST_N] = thrust
    aux[X_DRAG_N] = drag
    aux[X_LIFT_N] = lift
    aux[X_ALPHA] = alpha
    aux[X_BANK] = bank_angle(t, I, T, M)
    if I[I_RT_FORCE_ADDR] != 0:     # a during-routine's extra force (it sees the aux
        u_x, u_y, u_z = extra_force(t, s, P, I, aux, mass, b_x, b_y, b_z, n_x, n_y, n_z,
                                    air[AIR_VA_X], air[AIR_VA_Y], air[AIR_VA_Z], air[AIR_VA],
                                    V_MIN_MPS)
        f_x += u_x                  # values stored above)
        f_y += u_y
        f_z += u_z
        check_outputs(RT_FORCE, t, aux[X_USER_F_A], aux[X_USER_F_N], M)
    a_x = f_x + g_x
    a_y = f_y + g_y
    a_z = f_z + g_z
    dy[R_X] = s[V_X]
    dy[R_Y] = s[V_Y]
    dy[R_Z] = s[V_Z]
    dy[W_X] = 0.0                 # the body rates: carried outside the rigid model
    dy[W_Y] = 0.0
    dy[W_Z] = 0.0
    if active(M):
        dW_x, dW_y, dW_z = wind_rate(s, P, I, T)
        vr = (s[R_X] * s[V_X] + s[R_Y] * s[V_Y] + s[R_Z] * s[V_Z]) / air[AIR_R]
        guided(t, s, a_x, a_y, a_z, air, vr, dW_x, dW_y, dW_z, P, I, T, M, dy, aux)
    elif int(M[M_DYN]) == DYN_RIGID:
        rigid(t, s, air, a_x, a_y, a_z, mass, P, I, T, M, dy, aux)
    else:
        phase_rates(t, s, air, a_x, a_y, a_z, b_x, b_y, b_z, n_x, n_y, n_z, split, P, I, T, M,
                    dy, aux)
    if not active(M):
        aux[X_GUIDE_G] = G_IDLE
        aux[X_GUIDE_CMD_RATE] = math.nan
        aux[X_GUIDE_FPA_G] = G_IDLE           # flight_path_deg: (guidance.hold_rates)
        aux[X_GUIDE_SAT] = 0.0
    aux[X_RAIL_S_M] = rail_distance(t, s, P, M) if int(M[M_DYN]) == DYN_RAMP else 0.0
    aux[X_F_AXIAL], aux[X_F_NORMAL], aux[X_F_SIDE] = body_components(f_x, f_y, f_z, b_x, b_y,
                                                                     b_z, n_x, n_y, n_z)
    aux[X_TIME_S] = t                                     # the monitors' flow step
    u_x, u_y, u_z = air[AIR_UE_X], air[AIR_UE_Y], air[AIR_UE_Z]
    aux[X_SPEED_E_MPS] = math.sqrt(u_x * u_x + u_y * u_y + u_z * u_z)
    propellant_rates(t, air[AIR_PRES], air[AIR_RHO], air[AIR_MACH], air[AIR_VA], alpha, P, I, T,
                     M, dy)                                # d(propellant)/dt = -m_dot
    if I[I_N_ABQ] > 0:                   # the air-breathing motors' quadratures and outputs
        airbreathing.rates(t, air[AIR_RHO], air[AIR_MACH], air[AIR_VA], alpha, mass, f_x, f_y, f_z,
                           air[AIR_VA_X], air[AIR_VA_Y], air[AIR_VA_Z], P, I, T, M, dy, aux)
    # 5. quadratures (the heat load): integrals along the flight, no feedback on it
    heat_flux = stagnation_heat_flux(air[AIR_RHO], air[AIR_VA], P, I)
    dy[HEAT_LOAD] = heat_flux
    aux[X_HEAT_FLUX] = heat_flux
    # 6. a states routine's extra states (after every aux value is set)
    if I[I_N_XSTATE] > 0:
        extra_state_rates(t, s, P, I, M, aux, dy)
