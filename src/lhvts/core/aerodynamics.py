"""Stage 3 of the right-hand side: aerodynamic forces of the configuration flying (the stack
from the lowest attached stage up).

Drag along -v_A, lift normal to v_A in the plane of v_A and the axis, on the side of the axis
(CL odd in alpha), turned about v_A by the bank angle. In the rigid model, whose normal force is a
body-axis component, the drag table is the axial coefficient CA and acts along -b (recovery
devices keep theirs along -v_A). The angle of attack alpha is the angle
from v_A to the axis, positive with the nose above the flow (``flow_angles``). Power-on CD applies while a motor of
the stack burns. Alpha tables given only for alpha >= 0 are mirrored (CD even, CL odd).

The CD/CL tables are those of the configuration in force (``aero_tables``: the bottom stage's
own, or the alternative configuration an ``aero_config:`` action switched to). Deployed
recovery devices of the attached stages add q CdS(t) to the drag (``recovery_drag``), CdS
opening linearly from 0 through the reefed stages to the full value (``drag_area``); the ends
of each opening are breakpoints the integrator lands on (``recovery_breakpoint``).
"""

from __future__ import annotations

import math

from lhvts.core import jit
from lhvts.core.layout import (
    IC_CDP_KIND, IC_CDP_TAB, IC_CD_KIND, IC_CD_TAB, IC_CL_KIND, IC_CL_TAB, IR_ENABLED, IR_REEF_TAB,
    IR_STAGE, IS_CDP_KIND, IS_CDP_TAB, IS_CD_KIND, IS_CD_TAB, IS_CL_KIND, IS_CL_TAB, IS_HAS_AERO,
    DYN_RIGID, I_BANK_TAB, I_NEEDS_ALPHA, I_N_DEVICES, MR_DEPLOY_T, MR_RELEASE_T, MS_AERO_CFG,
    M_BANK, M_BANK_T0, M_BOTTOM, M_DYN,
    M_T_MID, PR_CDS_M2, PR_INFLATION_S, PS_CD_SCALE, PS_CL_ALPHA, PS_CL_SCALE, PS_SREF_M2,
    TAB_ALPHA, TAB_MACH, TAB_MACH_ALPHA, config_i, device_i, device_m, device_p,
    stage_i, stage_m, stage_p,
)
from lhvts.core.attitude import cross, rotate, unit
from lhvts.core.environment import (
    AIR_MACH, AIR_PRES, AIR_Q, AIR_RHO, AIR_VA, AIR_VA_X, AIR_VA_Y, AIR_VA_Z,
)
from lhvts.core.propulsion import stack_mass_thrust
from lhvts.core.rigidbody import normal_force
from lhvts.core.thrustline import thrust_tilt
from lhvts.core.tables import first_x1, first_x2, interp1, interp2, record_count, record_field

RAD = math.pi / 180.0
V_MIN_MPS = 1e-9         # below this air speed there is no direction of v_A (no alpha, no lift)


@jit.inline
def coefficient(T, off, kind, mach, alpha_deg, odd):
    """A CD or CL table lookup. Alpha tables that start at alpha >= 0 are mirrored to negative
    alpha: even (CD) or odd (CL, ``odd`` true)."""
    if kind == TAB_MACH:
        return interp1(T, off, mach)
    a = alpha_deg
    sign = 1.0
    if kind == TAB_ALPHA:
        if a < 0.0 and first_x1(T, off) >= 0.0:
            a = -a
            if odd:
                sign = -1.0
        return sign * interp1(T, off, a)
    if kind == TAB_MACH_ALPHA:
        if a < 0.0 and first_x2(T, off, 1) >= 0.0:
            a = -a
            if odd:
                sign = -1.0
        return sign * interp2(T, off, mach, a)
    return 0.0


@jit.inline
def flow_angles(v_A_x, v_A_y, v_A_z, v_A, b_x, b_y, b_z, n_x, n_y, n_z, bank):
    """(alpha, lift direction e_L (3)) of the axis b with pitch axis n in the air-relative
    velocity v_A (|v_A| > 0).

    alpha is the angle from v_A to b (the total angle of attack), signed positive where b is
    on the side of n x v_A (the nose above the flow: a nose-up pitch raises it). e_L is the unit
    normal of v_A in the plane of v_A and b on the side alpha counts positive, so a lift
    CL(alpha) q S along e_L points toward the axis for a CL odd in alpha; at alpha = 0 it is
    n x v_A. ``bank`` (rad) turns e_L about v_A, positive to the right (toward n)."""
    e_x = v_A_x / v_A
    e_y = v_A_y / v_A
    e_z = v_A_z / v_A
    c = b_x * e_x + b_y * e_y + b_z * e_z
    p_x = b_x - c * e_x                    # the axis' part normal to the flow
    p_y = b_y - c * e_y
    p_z = b_z - c * e_z
    w_x, w_y, w_z = cross(n_x, n_y, n_z, e_x, e_y, e_z)      # the flow's top side
    pn = math.sqrt(p_x * p_x + p_y * p_y + p_z * p_z)
    if pn > 0.0:
        sign = 1.0 if p_x * w_x + p_y * w_y + p_z * w_z >= 0.0 else -1.0
        alpha = sign * math.atan2(pn, c)
        l_x = sign * p_x / pn
        l_y = sign * p_y / pn
        l_z = sign * p_z / pn
    else:
        alpha = 0.0 if c >= 0.0 else math.pi
        l_x, l_y, l_z = unit(w_x, w_y, w_z)
    if bank != 0.0:
        l_x, l_y, l_z = rotate(l_x, l_y, l_z, e_x, e_y, e_z, bank)
    return alpha, l_x, l_y, l_z


@jit.inline
def aero_tables(k, I, M):
    """(CD offset, kind, CL offset, kind, power-on CD offset, kind) of stage k's configuration in
    force: its own [stage.aero], or the alternative configuration of an aero_config: action."""
    cfg = int(M[stage_m(k) + MS_AERO_CFG])
    if cfg == 0:
        ib = stage_i(k)
        return (I[ib + IS_CD_TAB], I[ib + IS_CD_KIND], I[ib + IS_CL_TAB], I[ib + IS_CL_KIND],
                I[ib + IS_CDP_TAB], I[ib + IS_CDP_KIND])
    ic = config_i(I, cfg - 1)
    return (I[ic + IC_CD_TAB], I[ic + IC_CD_KIND], I[ic + IC_CL_TAB], I[ic + IC_CL_KIND],
            I[ic + IC_CDP_TAB], I[ic + IC_CDP_KIND])


@jit.inline
def aero_forces(q_Pa, mach, alpha, burning, P, I, T, M):
    """(drag_N, lift_N) of the configuration flying at angle of attack alpha (``flow_angles``);
    zero without air or aerodynamics."""
    drag = 0.0
    lift = 0.0
    bottom = int(M[M_BOTTOM])
    ib = stage_i(bottom)
    pb = stage_p(bottom)
    if q_Pa > 0.0 and I[ib + IS_HAS_AERO] != 0:
        qs = q_Pa * P[pb + PS_SREF_M2]
        cd_tab, cd_kind, cl_tab, cl_kind, cdp_tab, cdp_kind = aero_tables(bottom, I, M)
        alpha_deg = alpha / RAD
        if burning and cdp_kind != 0:
            cd = coefficient(T, cdp_tab, cdp_kind, mach, alpha_deg, False)
        else:
            cd = coefficient(T, cd_tab, cd_kind, mach, alpha_deg, False)
        cd *= P[pb + PS_CD_SCALE]
        cl = P[pb + PS_CL_ALPHA] * alpha
        if cl_kind != 0:
            cl += coefficient(T, cl_tab, cl_kind, mach, alpha_deg, True)
        cl *= P[pb + PS_CL_SCALE]
        drag = qs * cd
        lift = qs * cl
    return drag, lift


# ---- recovery devices: their drag, deployment and breakpoints

@jit.inline
def _opening(T, off, j, cds_full):
    """(level, duration) of opening j of a device: its reefed stages (packed at ``off``:
    [n, CdS_1, duration_1, ...]), then the full drag area, held for ever."""
    if j < record_count(T, off):
        return record_field(T, off, j, 2, 0), record_field(T, off, j, 2, 1)
    return cds_full, math.inf


@jit.inline
def drag_area(tau, tau_mid, cds_full, inflation, T, off):
    """CdS of a device tau seconds after its deployment (m^2): opening j starts at the sum of
    the earlier durations and grows linearly from the previous level to its own over
    ``inflation`` s (at once if 0). The opening in force is the one of ``tau_mid`` (the
    interval's mid time: a step that ends at the start of an opening sees the level before it)."""
    if not tau_mid >= 0.0:
        return 0.0
    start = 0.0
    prev = 0.0
    j = 0
    while True:
        level, duration = _opening(T, off, j, cds_full)
        if tau_mid < start + duration:
            break
        prev = level
        start += duration
        j += 1
    if inflation > 0.0:
        frac = min(max((tau - start) / inflation, 0.0), 1.0)
        return prev + (level - prev) * frac
    return level


@jit.inline
def recovery_drag(t, q_Pa, P, I, T, M):
    """Drag of the deployed recovery devices of the attached stages (N): q CdS(t)."""
    drag = 0.0
    bottom = int(M[M_BOTTOM])
    for d in range(I[I_N_DEVICES]):
        ib = device_i(I, d)
        t_d = M[device_m(I, d) + MR_DEPLOY_T]
        if I[ib + IR_STAGE] < bottom or not (t_d == t_d):
            continue
        if M[device_m(I, d) + MR_RELEASE_T] == M[device_m(I, d) + MR_RELEASE_T]:
            continue                                # released (cut away): no drag
        pb = device_p(I, d)
        drag += q_Pa * drag_area(t - t_d, M[M_T_MID] - t_d, P[pb + PR_CDS_M2],
                                 P[pb + PR_INFLATION_S], T, I[ib + IR_REEF_TAB])
    return drag


@jit.kernel
def recovery_breakpoint(t, tb, P, I, T, M, tol):
    """The earliest start or end of an opening of a deployed device after t (+ tol), or tb."""
    for d in range(I[I_N_DEVICES]):
        t_d = M[device_m(I, d) + MR_DEPLOY_T]
        if not (t_d == t_d) or I[device_i(I, d) + IR_ENABLED] == 0:
            continue
        if M[device_m(I, d) + MR_RELEASE_T] == M[device_m(I, d) + MR_RELEASE_T]:
            continue
        pb = device_p(I, d)
        inflation = P[pb + PR_INFLATION_S]
        start = t_d
        j = 0
        while start < tb:
            for edge in (start, start + inflation):
                if edge > t + tol and edge < tb:
                    tb = edge
            duration = _opening(T, I[device_i(I, d) + IR_REEF_TAB], j, P[pb + PR_CDS_M2])[1]
            start += duration
            j += 1
    return tb


@jit.inline
def specific_force(thrust, drag, lift, mass, b_x, b_y, b_z, v_A_x, v_A_y, v_A_z, v_A, l_x, l_y,
                   l_z):
    """Specific non-gravitational force (m/s^2, inertial axes): thrust along the axis b, drag
    along -v_A, lift along e_L (``flow_angles``)."""
    f_x = thrust * b_x
    f_y = thrust * b_y
    f_z = thrust * b_z
    if v_A > V_MIN_MPS:
        d = drag / v_A
        f_x += -d * v_A_x + lift * l_x
        f_y += -d * v_A_y + lift * l_y
        f_z += -d * v_A_z + lift * l_z
    return f_x / mass, f_y / mass, f_z / mass


@jit.inline
def bank_angle(t, I, T, M):
    """The bank angle in force at t (rad): the bank_deg: action's, or the bank schedule's since
    its action (its points are breakpoints the integrator lands on)."""
    t0 = M[M_BANK_T0]
    if t0 == t0:
        return interp1(T, I[I_BANK_TAB], t - t0) * RAD
    return M[M_BANK]


@jit.inline
def needs_flow_angles(P, I, M):
    """The forces depend on alpha or have a lift direction (an alpha table, a CL table or a lift
    slope of the configuration flying), or a during-routine may read alpha: else alpha is not
    formed (the observer forms it for the output samples)."""
    bottom = int(M[M_BOTTOM])
    if I[stage_i(bottom) + IS_HAS_AERO] == 0:
        return False
    cd_tab, cd_kind, cl_tab, cl_kind, cdp_tab, cdp_kind = aero_tables(bottom, I, M)
    return (cl_kind != 0 or P[stage_p(bottom) + PS_CL_ALPHA] != 0.0 or cd_kind >= TAB_ALPHA
            or cdp_kind >= TAB_ALPHA or I[I_NEEDS_ALPHA] != 0)


@jit.inline
def forces(t, s, air, b_x, b_y, b_z, n_x, n_y, n_z, P, I, T, M, dy, rates):
    """Stages 2-4 of the right-hand side without the dynamic model: (mass, thrust, drag, lift,
    alpha, specific force (3)) of the axis (b, n) at the state s in the environment ``air``
    (``environment.air_state``); with ``rates``, the propellant's derivatives into dy
    (``propulsion.stack_mass_thrust``: the motors see the air state and alpha)."""
    v_A_x = air[AIR_VA_X]
    v_A_y = air[AIR_VA_Y]
    v_A_z = air[AIR_VA_Z]
    v_A = air[AIR_VA]
    alpha = math.nan                      # not formed where nothing depends on it
    l_x = l_y = l_z = 0.0
    if v_A > V_MIN_MPS and needs_flow_angles(P, I, M):
        alpha, l_x, l_y, l_z = flow_angles(v_A_x, v_A_y, v_A_z, v_A, b_x, b_y, b_z, n_x, n_y,
                                           n_z, bank_angle(t, I, T, M))
    mass, thrust, burning = stack_mass_thrust(t, s, air[AIR_PRES], air[AIR_RHO], air[AIR_MACH],
                                              v_A, alpha, P, I, T, M, dy, rates)
    drag, lift = aero_forces(air[AIR_Q], air[AIR_MACH], alpha if alpha == alpha else 0.0,
                             burning, P, I, T, M)
    rigid = int(M[M_DYN]) == DYN_RIGID
    axial = 0.0                # the rigid body's: its CD table is the axial coefficient, along -b
    if rigid:
        axial = drag
        drag = 0.0
    if I[I_N_DEVICES] > 0:                       # the recovery devices' drag
        drag += recovery_drag(t, air[AIR_Q], P, I, T, M)
    f_x, f_y, f_z = specific_force(thrust - axial, drag, lift, mass, b_x, b_y, b_z, v_A_x,
                                   v_A_y, v_A_z, v_A, l_x, l_y, l_z)
    if burning:                                  # a misaligned thrust (core/thrustline.py)
        tilted, t_x, t_y, t_z = thrust_tilt(t, air[AIR_PRES], b_x, b_y, b_z, n_x, n_y, n_z, P,
                                            I, T, M)
        if tilted > 0:
            f_x += t_x / mass
            f_y += t_y / mass
            f_z += t_z / mass
    if rigid:                                    # the rigid body's normal force
        n_x, n_y, n_z, _, _ = normal_force(air, b_x, b_y, b_z, P, I, T, M)
        f_x += n_x / mass
        f_y += n_y / mass
        f_z += n_z / mass
    return mass, thrust, drag + axial, lift, alpha, f_x, f_y, f_z
