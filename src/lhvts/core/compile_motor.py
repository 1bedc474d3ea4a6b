"""The motors of a mission's stages -> their slots of P, I and T (``compile``): a rocket
motor's thrust and propellant."""

from __future__ import annotations

import numpy as np

from lhvts.core import layout as L
from lhvts.core import registry as R
from lhvts.core.tables import pack_1d_cum
from lhvts.errors import InputError
from lhvts.spec import Mission


def pack_motor(m: Mission, k, s, P, I, tables, paths):
    """A rocket motor's slots: its thrust table or constant thrust, how its propellant burns."""
    pb = L.stage_p.py_func(k)
    ib = L.stage_i.py_func(k)
    mo = s.motor
    mk = f"stage.{s.name}.motor"
    I[ib + L.IS_HAS_MOTOR] = 1
    I[ib + L.IS_VACUUM] = 1 if mo.thrust_is_vacuum else 0
    # F = F_table scale + (p_ref - p) A_exit: p_ref = 0 for a vacuum table
    if not mo.thrust_is_vacuum:
        P[pb + L.PS_REF_PRESSURE_PA] = mo.reference_pressure_Pa
        paths[R.P_STAGE.path("PS_REF_PRESSURE_PA", stage=s.name)] = pb + L.PS_REF_PRESSURE_PA
    P[pb + L.PS_CASE_KG] = 0.0 if mo.motor_case_in_inert else mo.case_mass_kg
    if mo.thrust is not None:
        I[ib + L.IS_THRUST_TAB] = tables.add_packed(pack_1d_cum(mo.thrust.grid[0], mo.thrust.values))
        tt = np.asarray(mo.thrust.grid[0], float)
        vv = np.asarray(mo.thrust.values, float)
        P[pb + L.PS_TABLE_IMPULSE_NS] = float(np.sum(0.5 * (vv[1:] + vv[:-1]) * np.diff(tt)))
        if P[pb + L.PS_TABLE_IMPULSE_NS] <= 0:
            raise InputError("the thrust table delivers no impulse", file=m.source, key=f"{mk}.thrust")
    else:
        if mo.constant_thrust_N is None or mo.isp_s is None:
            raise InputError("a motor needs a thrust table, or constant_thrust_N with isp_s",
                             file=m.source, key=f"{mk}.thrust")
        I[ib + L.IS_THRUST_TAB] = -1
    if mo.propellant_remaining is not None:
        I[ib + L.IS_MASS_MODE] = L.MASS_TABLE
        I[ib + L.IS_PROP_TAB] = tables.add(mo.propellant_remaining)
    elif mo.isp_s is not None:
        I[ib + L.IS_MASS_MODE] = L.MASS_ISP
        if mo.thrust is not None:
            need = mo.thrust_scale * P[pb + L.PS_TABLE_IMPULSE_NS] / (mo.isp_s * mo.isp_g0_mps2)
            if need > mo.propellant_mass_kg * (1 + 1e-9):
                raise InputError(
                    f"the thrust table at isp_s = {mo.isp_s:g} s burns {need:.6g} kg, more "
                    f"than propellant_mass_kg = {mo.propellant_mass_kg:g}", file=m.source,
                    key=f"{mk}.isp_s")


def exhausts(mo) -> bool:
    """The motor's burn ends at the located exhaustion of its propellant state (the engine's
    ``propulsion.exhaustion_located``): an Isp or a constant thrust, no propellant-left table."""
    return (mo is not None and mo.propellant_remaining is None
            and (mo.isp_s is not None or mo.thrust is None))
