"""The rigid-body dynamic model (``DYN_RIGID``, docs/model.md "Rigid body"): a finned, possibly
spinning, axisymmetric rocket whose axis is turned by the aerodynamic moments instead of by a
prescribed manoeuvre.

State: the point mass's position, velocity and attitude (b, n), plus the body's angular velocity
w (``W_X..W_Z``, inertial components, rad/s). In every other model w is carried with a zero
derivative (it is set when the rigid model starts: ``rigid_start``).

Forces: the point mass's thrust along b and gravity, the axial force CA q S along -b (the drag
table is the axial coefficient: ``aerodynamics.forces``) and the normal force N = CN_alpha
alpha_t q S (alpha_t the total angle of attack, the angle from v_A to b) along the body normal
in the plane of v_A and b, on the side the nose points to relative to the flow, applied at the
centre of pressure x_cp (aft of the nose tip).

Moments about the centre of mass x_cg (the stack's, from the stages' mass properties and the
propellant left: ``stack_inertia``): the normal force's, -(x_cp - x_cg) b x F_N (restoring for a
positive static margin x_cp > x_cg), and the pitch/yaw damping Cm_q q S d^2 / (2 |v_A|) w_t (w_t
the transverse part of w, Cm_q < 0 damps). Euler's equations of an axisymmetric body with the
inertia of the instant (the rate of change of the inertia, jet damping included, is neglected):

    dp/dt = M . b / I_a,   p = w . b (roll),
    d(w_t)/dt|transverse = (M_t - p (I_t - I_a) b x w_t) / I_t

with inertial components throughout (the body-frame derivative of w turned to inertial axes is
the inertial one, since w x w = 0); the attitude turns with w: db/dt = w x b, dn/dt = w x n.
"""

from __future__ import annotations

import math

from lhvts.core import jit
from lhvts.core.attitude import axis, cross, dot, turn
from lhvts.core.environment import (
    AIR_MACH, AIR_PRES, AIR_Q, AIR_VA, AIR_VA_X, AIR_VA_Y, AIR_VA_Z,
)
from lhvts.core.layout import (
    DYN_FREE, DYN_RIGID, IS_CLD_TAB, IS_CLP_TAB, IS_CMQ_TAB, IS_CNA_TAB, IS_HAS_AERO,
    IS_HAS_MOTOR, IS_XCP_TAB, M_DYN, M_SPIN_RPS, PS_FIN_CANT_DEG,
    I_N_STAGES, M_BOTTOM, M_PITCH_RATE, N_X, N_Y, N_Z, PS_CASE_KG, PS_CG_M, PS_IA_KGM2,
    PS_INERT_KG, PS_IT_KGM2, PS_PROP_CG_M, PS_PROP_IA_KGM2, PS_PROP_IT_KGM2, PS_PROP_KG,
    PS_REF_LEN_M, PS_SREF_M2, P_EARTH_OMEGA, P_START_PITCH_DPS, P_START_ROLL_DPS,
    P_START_YAW_DPS, V_X, V_Y, V_Z, W_X, W_Y, W_Z, X_IT_KGM2,
    X_MARGIN_CAL, X_PITCH_RATE, X_XCG_M, stage_i, stage_p,
)
from lhvts.core.propulsion import propellant_left, propellant_of
from lhvts.core.tables import interp1
from lhvts.core.thrustline import thrust_moments

RAD = math.pi / 180.0
V_MIN_MPS = 1e-9          # below this air speed there is no flow direction (no normal force)


@jit.inline
def reference_length(P, bottom):
    """The reference length d of the stack from stage ``bottom`` up: the given one, or (NaN in
    P: not given) the diameter of its reference area, formed here from P so that a study that
    varies the area varies d with it."""
    d = P[stage_p(bottom) + PS_REF_LEN_M]
    if d == d:
        return d
    return math.sqrt(4.0 * P[stage_p(bottom) + PS_SREF_M2] / math.pi)


@jit.kernel
def stack_inertia(t, P, I, T, M, s=None):
    """(x_cg, I_t, I_a) of the attached stack at t with the propellant of the state s (without
    s: the closed form at t, ``propulsion.propellant_left``): each stage's inert part (inert mass plus a
    RASP case) at its cg_m with its own inertia, its propellant left at propellant_cg_m with the
    full-propellant inertia scaled by the fraction left; the transverse inertia about the
    stack's centre of mass by the parallel-axis theorem (about the nose tip, then moved)."""
    m_sum = 0.0
    m_x = 0.0
    i_nose = 0.0          # transverse inertia about the nose tip
    i_a = 0.0
    for k in range(int(M[M_BOTTOM]), I[I_N_STAGES]):
        pb = stage_p(k)
        m = P[pb + PS_INERT_KG] + P[pb + PS_CASE_KG]
        x = P[pb + PS_CG_M]
        m_sum += m
        m_x += m * x
        i_nose += P[pb + PS_IT_KGM2] + m * x * x
        i_a += P[pb + PS_IA_KGM2]
        if I[stage_i(k) + IS_HAS_MOTOR] != 0 and P[pb + PS_PROP_KG] > 0.0:
            mp = propellant_left(k, t, P, I, T, M) if s is None else propellant_of(k, s, I)
            f = mp / P[pb + PS_PROP_KG]
            xp = P[pb + PS_PROP_CG_M]
            m_sum += mp
            m_x += mp * xp
            i_nose += f * P[pb + PS_PROP_IT_KGM2] + mp * xp * xp
            i_a += f * P[pb + PS_PROP_IA_KGM2]
    x_cg = m_x / m_sum
    return x_cg, i_nose - m_sum * x_cg * x_cg, i_a


@jit.inline
def normal_force(air, b_x, b_y, b_z, P, I, T, M):
    """(F_N (3) in N, alpha_t, CN_alpha q S) of the stack at the axis b: CN_alpha alpha_t q S
    along -(e - (e . b) b) / |...| with e the flow direction v_A / |v_A| (the body normal on the
    side the nose points to relative to the flow); zero without air or aerodynamics."""
    v_A = air[AIR_VA]
    bottom = int(M[M_BOTTOM])
    ib = stage_i(bottom)
    if v_A <= V_MIN_MPS or air[AIR_Q] <= 0.0 or I[ib + IS_HAS_AERO] == 0:
        return 0.0, 0.0, 0.0, 0.0, 0.0
    e_x = air[AIR_VA_X] / v_A
    e_y = air[AIR_VA_Y] / v_A
    e_z = air[AIR_VA_Z] / v_A
    c = dot(e_x, e_y, e_z, b_x, b_y, b_z)
    p_x = e_x - c * b_x
    p_y = e_y - c * b_y
    p_z = e_z - c * b_z
    pn = math.sqrt(p_x * p_x + p_y * p_y + p_z * p_z)
    alpha_t = math.atan2(pn, c)
    cnqs = interp1(T, I[ib + IS_CNA_TAB], air[AIR_MACH]) * air[AIR_Q] * P[stage_p(bottom)
                                                                         + PS_SREF_M2]
    if pn <= 0.0:
        return 0.0, 0.0, 0.0, alpha_t, cnqs
    k = -cnqs * alpha_t / pn
    return k * p_x, k * p_y, k * p_z, alpha_t, cnqs


@jit.inline
def body_moment(s, air, b_x, b_y, b_z, fn_x, fn_y, fn_z, x_cg, P, I, T, M):
    """(moment about the centre of mass (3), N m; the static margin in calibres): the normal
    force's at x_cp, the pitch/yaw damping, and about b the roll forcing and damping
    q S d (C_l_delta cant + C_lp p d / (2 V))."""
    bottom = int(M[M_BOTTOM])
    ib = stage_i(bottom)
    if I[ib + IS_HAS_AERO] == 0:
        return 0.0, 0.0, 0.0, math.nan
    mach = air[AIR_MACH]
    d = reference_length(P, bottom)
    arm = interp1(T, I[ib + IS_XCP_TAB], mach) - x_cg
    c_x, c_y, c_z = cross(b_x, b_y, b_z, fn_x, fn_y, fn_z)
    m_x = -arm * c_x
    m_y = -arm * c_y
    m_z = -arm * c_z
    v_A = air[AIR_VA]
    if v_A > V_MIN_MPS and air[AIR_Q] > 0.0:
        k = (interp1(T, I[ib + IS_CMQ_TAB], mach) * air[AIR_Q] * P[stage_p(bottom) + PS_SREF_M2]
             * d * d / (2.0 * v_A))
        w_x, w_y, w_z = s[W_X], s[W_Y], s[W_Z]
        p = dot(w_x, w_y, w_z, b_x, b_y, b_z)
        m_x += k * (w_x - p * b_x)
        m_y += k * (w_y - p * b_y)
        m_z += k * (w_z - p * b_z)
        pb = stage_p(bottom)
        roll = air[AIR_Q] * P[pb + PS_SREF_M2] * d * (
            interp1(T, I[ib + IS_CLD_TAB], mach) * P[pb + PS_FIN_CANT_DEG] * RAD
            + interp1(T, I[ib + IS_CLP_TAB], mach) * p * d / (2.0 * v_A))
        m_x += roll * b_x
        m_y += roll * b_y
        m_z += roll * b_z
    return m_x, m_y, m_z, arm / d


@jit.inline
def euler_rates(s, b_x, b_y, b_z, m_x, m_y, m_z, i_t, i_a, dy):
    """d(w)/dt of an axisymmetric body (Euler's equations, inertial components)."""
    w_x, w_y, w_z = s[W_X], s[W_Y], s[W_Z]
    p = dot(w_x, w_y, w_z, b_x, b_y, b_z)
    t_x = w_x - p * b_x
    t_y = w_y - p * b_y
    t_z = w_z - p * b_z
    g_x, g_y, g_z = cross(b_x, b_y, b_z, t_x, t_y, t_z)
    ma = dot(m_x, m_y, m_z, b_x, b_y, b_z)
    gyro = p * (i_t - i_a)
    dy[W_X] = ma / i_a * b_x + (m_x - ma * b_x - gyro * g_x) / i_t
    dy[W_Y] = ma / i_a * b_y + (m_y - ma * b_y - gyro * g_y) / i_t
    dy[W_Z] = ma / i_a * b_z + (m_z - ma * b_z - gyro * g_z) / i_t


@jit.kernel
def rigid(t, s, air, a_x, a_y, a_z, mass, P, I, T, M, dy, aux):
    """The rigid model's d(v_I)/dt, d(w)/dt and the attitude's rates; ``a`` is gravity plus
    the specific force, the normal force included (``aerodynamics.forces``)."""
    b_x, b_y, b_z, n_x, n_y, n_z = axis(s)
    fn_x, fn_y, fn_z, _, _ = normal_force(air, b_x, b_y, b_z, P, I, T, M)
    dy[V_X] = a_x
    dy[V_Y] = a_y
    dy[V_Z] = a_z
    x_cg, i_t, i_a = stack_inertia(t, P, I, T, M, s)
    m_x, m_y, m_z, margin = body_moment(s, air, b_x, b_y, b_z, fn_x, fn_y, fn_z, x_cg, P, I,
                                        T, M)
    j_x, j_y, j_z = thrust_moments(t, air[AIR_PRES], s, b_x, b_y, b_z, n_x, n_y, n_z, x_cg, P,
                                   I, T, M)
    m_x += j_x
    m_y += j_y
    m_z += j_z
    euler_rates(s, b_x, b_y, b_z, m_x, m_y, m_z, i_t, i_a, dy)
    turn(s, s[W_X], s[W_Y], s[W_Z], dy)
    aux[X_PITCH_RATE] = dot(s[W_X], s[W_Y], s[W_Z], s[N_X], s[N_Y], s[N_Z])
    aux[X_XCG_M] = x_cg
    aux[X_IT_KGM2] = i_t
    aux[X_MARGIN_CAL] = margin


@jit.kernel
def rigid_start(y, dyn_before, P, M):
    """The body's angular velocity when the rigid model starts: the rail's (the Earth's
    rotation) at rail exit, the pitch rate about n after free flight or from an initial state,
    the Earth's rotation after the other models (their axis rate is not kept); a spin_rps:
    action given before sets the roll rate."""
    if int(dyn_before) == DYN_FREE:
        q = M[M_PITCH_RATE]
        y[W_X] = q * y[N_X]
        y[W_Y] = q * y[N_Y]
        y[W_Z] = q * y[N_Z]
    else:
        y[W_X] = 0.0
        y[W_Y] = 0.0
        y[W_Z] = P[P_EARTH_OMEGA]
    if M[M_SPIN_RPS] == M[M_SPIN_RPS]:
        set_roll_rate(y, 2.0 * math.pi * M[M_SPIN_RPS])
        M[M_SPIN_RPS] = math.nan


@jit.kernel
def set_roll_rate(y, p):
    """The body's roll rate w . b set to p (rad/s), its transverse rate kept."""
    b_x, b_y, b_z, _, _, _ = axis(y)
    dp = p - dot(y[W_X], y[W_Y], y[W_Z], b_x, b_y, b_z)
    y[W_X] += dp * b_x
    y[W_Y] += dp * b_y
    y[W_Z] += dp * b_z


@jit.kernel
def spin(y, rps, M):
    """The spin_rps: action: the roll rate set to rps rev/s (spin motors); before the rigid
    model starts it is kept, and set when it starts (``rigid_start``)."""
    if int(M[M_DYN]) == DYN_RIGID:
        set_roll_rate(y, 2.0 * math.pi * rps)
    else:
        M[M_SPIN_RPS] = rps


@jit.kernel
def rigid_initial(y, P):
    """The body's angular velocity of an initial state in the rigid model: its pitch rate about
    n, yaw rate about b x n and roll rate about b (inertial)."""
    b_x, b_y, b_z, n_x, n_y, n_z = axis(y)
    d_x, d_y, d_z = cross(b_x, b_y, b_z, n_x, n_y, n_z)
    q = P[P_START_PITCH_DPS] * RAD
    r = P[P_START_YAW_DPS] * RAD
    p = P[P_START_ROLL_DPS] * RAD
    y[W_X] = q * n_x + r * d_x + p * b_x
    y[W_Y] = q * n_y + r * d_y + p * b_y
    y[W_Z] = q * n_z + r * d_z + p * b_z
