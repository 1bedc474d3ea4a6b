"""The thrust's line of action (docs/model.md "Rigid body"): a misaligned thrust and the moments
of the burning motors about the centre of mass.

A stage's motor may be misaligned: its thrust line is tilted from the axis b by the angle
``PS_MISALIGN_DEG`` (delta) toward the body direction e = cos(phi) (n x b) + sin(phi) n, phi =
``PS_MISALIGN_ROLL_DEG`` (0: toward the body's top n x b, 90: toward the pitch axis n; fixed in
the body, which rolls with it in the rigid model). Its thrust F is F (cos(delta) b +
sin(delta) e): every dynamic model flies the tilted force (``thrust_tilt``); the point-mass
models have no moments. In the rigid model the tilted thrust acts at the nozzle exit
``PS_NOZZLE_M`` (aft of the nose tip), an arm l = x_nozzle - x_cg behind the centre of mass:
its moment is -l F sin(delta) b x e (a thrust tilted toward the top pushes the tail up and
pitches the nose down). The burning motor's jet damping is -m_dot l^2 w_t (``thrust_moments``).
"""

from __future__ import annotations

import math

from lhvts.core import jit
from lhvts.core.attitude import cross
from lhvts.core.layout import (
    IS_HAS_MOTOR, I_N_STAGES, MS_BURNING, M_BOTTOM, PS_MISALIGN_DEG, PS_MISALIGN_ROLL_DEG,
    PS_NOZZLE_M, W_X, W_Y, W_Z, stage_i, stage_m, stage_p,
)
from lhvts.core.propulsion import mass_flow, thrust_of

RAD = math.pi / 180.0


@jit.inline
def tilt_direction(pb, b_x, b_y, b_z, n_x, n_y, n_z, P):
    """(sin(delta), cos(delta), e (3)) of the stage whose P block starts at pb: the tilt and
    the body direction e = cos(phi) (n x b) + sin(phi) n it tilts toward."""
    sd = math.sin(P[pb + PS_MISALIGN_DEG] * RAD)
    cd = math.cos(P[pb + PS_MISALIGN_DEG] * RAD)
    sp = math.sin(P[pb + PS_MISALIGN_ROLL_DEG] * RAD)
    cp = math.cos(P[pb + PS_MISALIGN_ROLL_DEG] * RAD)
    u_x, u_y, u_z = cross(n_x, n_y, n_z, b_x, b_y, b_z)
    return sd, cd, cp * u_x + sp * n_x, cp * u_y + sp * n_y, cp * u_z + sp * n_z


@jit.inline
def thrust_tilt(t, p_atm, b_x, b_y, b_z, n_x, n_y, n_z, P, I, T, M):
    """(number of misaligned burning motors, force (3) in N): what the misalignments add to the
    thrust along b, sum of F ((cos(delta) - 1) b + sin(delta) e)."""
    count = 0
    f_x = f_y = f_z = 0.0
    for k in range(int(M[M_BOTTOM]), I[I_N_STAGES]):
        pb = stage_p(k)
        if M[stage_m(k) + MS_BURNING] == 0.0 or P[pb + PS_MISALIGN_DEG] == 0.0:
            continue
        f = thrust_of(k, t, p_atm, P, I, T, M)
        sd, cd, e_x, e_y, e_z = tilt_direction(pb, b_x, b_y, b_z, n_x, n_y, n_z, P)
        count += 1
        f_x += f * ((cd - 1.0) * b_x + sd * e_x)
        f_y += f * ((cd - 1.0) * b_y + sd * e_y)
        f_z += f * ((cd - 1.0) * b_z + sd * e_z)
    return count, f_x, f_y, f_z


@jit.kernel
def thrust_moments(t, p_atm, s, b_x, b_y, b_z, n_x, n_y, n_z, x_cg, P, I, T, M):
    """The burning motors' moment about the centre of mass x_cg (3, N m): a misaligned
    thrust's -l F sin(delta) b x e and the jet damping -m_dot l^2 w_t, l = x_nozzle - x_cg (a
    motor without nozzle_m has no jet damping; its misalignment is refused at compile time)."""
    w_x, w_y, w_z = s[W_X], s[W_Y], s[W_Z]
    p = w_x * b_x + w_y * b_y + w_z * b_z
    t_x = w_x - p * b_x
    t_y = w_y - p * b_y
    t_z = w_z - p * b_z
    m_x = m_y = m_z = 0.0
    for k in range(int(M[M_BOTTOM]), I[I_N_STAGES]):
        pb = stage_p(k)
        if I[stage_i(k) + IS_HAS_MOTOR] == 0 or M[stage_m(k) + MS_BURNING] == 0.0:
            continue
        arm = P[pb + PS_NOZZLE_M] - x_cg
        if P[pb + PS_MISALIGN_DEG] != 0.0:
            f = thrust_of(k, t, p_atm, P, I, T, M)
            sd, _, e_x, e_y, e_z = tilt_direction(pb, b_x, b_y, b_z, n_x, n_y, n_z, P)
            c_x, c_y, c_z = cross(b_x, b_y, b_z, e_x, e_y, e_z)
            k_f = -arm * f * sd
            m_x += k_f * c_x
            m_y += k_f * c_y
            m_z += k_f * c_z
        if arm == arm:                     # jet damping (the nozzle's position is given)
            k_j = -mass_flow(k, t, P, I, T, M) * arm * arm
            m_x += k_j * t_x
            m_y += k_j * t_y
            m_z += k_j * t_z
    return m_x, m_y, m_z
