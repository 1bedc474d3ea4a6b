"""Stage 3 of the right-hand side: aerodynamic forces of the configuration flying (the stack
from the lowest attached stage up).

Drag along -v_A, lift normal to v_A on the side of the axis (CL odd in alpha). The angle of
attack alpha runs from v_A to the axis, counter-clockwise positive; it is computed only where
the aerodynamics need it (an alpha table or a lift slope). Power-on CD applies while a motor of
the stack burns. Alpha tables given only for alpha >= 0 are mirrored (CD even, CL odd).
"""

from __future__ import annotations

import math

from numba import njit

from lhvts.core.layout import (
    IS_CDP_KIND, IS_CDP_TAB, IS_CD_KIND, IS_CD_TAB, IS_CL_KIND, IS_CL_TAB, IS_HAS_AERO, M_BOTTOM,
    PS_CD_SCALE, PS_CL_ALPHA, PS_CL_SCALE, PS_SREF_M2, TAB_ALPHA, TAB_MACH, TAB_MACH_ALPHA,
    stage_i, stage_p,
)
from lhvts.core.tables import interp1, interp2

RAD = math.pi / 180.0
V_MIN_MPS = 1e-9         # below this air speed there is no direction of v_A (no alpha, no lift)


@njit(cache=True, inline="always", error_model="numpy", _nrt=False)
def coefficient(T, off, kind, mach, alpha_deg, odd):
    """A CD or CL table lookup. Alpha tables that start at alpha >= 0 are mirrored to negative
    alpha: even (CD) or odd (CL, ``odd`` true)."""
    if kind == TAB_MACH:
        return interp1(T, off, mach)
    a = alpha_deg
    sign = 1.0
    if kind == TAB_ALPHA:
        if a < 0.0 and T[off + 1] >= 0.0:
            a = -a
            if odd:
                sign = -1.0
        return sign * interp1(T, off, a)
    if kind == TAB_MACH_ALPHA:
        nx = int(T[off])
        if a < 0.0 and T[off + 2 + nx] >= 0.0:
            a = -a
            if odd:
                sign = -1.0
        return sign * interp2(T, off, mach, a)
    return 0.0


@njit(cache=True, inline="always", error_model="numpy", _nrt=False)
def alpha_of(v_A_x, v_A_y, cth, sth):
    """Angle of attack (rad) from v_A to the axis (cos theta, sin theta), counter-clockwise."""
    return math.atan2(v_A_x * sth - v_A_y * cth, v_A_x * cth + v_A_y * sth)


@njit(cache=True, inline="always", error_model="numpy", _nrt=False)
def aero_forces(q_Pa, v_A_x, v_A_y, v_A, mach, cth, sth, burning, P, I, T, M):
    """(drag_N, lift_N) of the configuration flying; zero without air or aerodynamics."""
    drag = 0.0
    lift = 0.0
    bottom = int(M[M_BOTTOM])
    ib = stage_i(bottom)
    pb = stage_p(bottom)
    alpha = 0.0
    if q_Pa > 0.0 and I[ib + IS_HAS_AERO] != 0:
        qs = q_Pa * P[pb + PS_SREF_M2]
        if (v_A > V_MIN_MPS and (P[pb + PS_CL_ALPHA] != 0.0 or I[ib + IS_CD_KIND] >= TAB_ALPHA
                                 or I[ib + IS_CL_KIND] >= TAB_ALPHA
                                 or I[ib + IS_CDP_KIND] >= TAB_ALPHA)):
            alpha = alpha_of(v_A_x, v_A_y, cth, sth)
        alpha_deg = alpha / RAD
        if burning and I[ib + IS_CDP_KIND] != 0:
            cd = coefficient(T, I[ib + IS_CDP_TAB], I[ib + IS_CDP_KIND], mach, alpha_deg, False)
        else:
            cd = coefficient(T, I[ib + IS_CD_TAB], I[ib + IS_CD_KIND], mach, alpha_deg, False)
        cd *= P[pb + PS_CD_SCALE]
        cl = P[pb + PS_CL_ALPHA] * alpha
        if I[ib + IS_CL_KIND] != 0:
            cl += coefficient(T, I[ib + IS_CL_TAB], I[ib + IS_CL_KIND], mach, alpha_deg, True)
        cl *= P[pb + PS_CL_SCALE]
        drag = qs * cd
        lift = qs * cl
    return drag, lift
