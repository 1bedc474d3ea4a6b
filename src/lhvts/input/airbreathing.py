"""A stage's air-breathing motor: ``[stage.airbreathing]`` (a scramjet; docs/model.md).

The fuel's stoichiometric fuel-air ratio is given, or named by ``fuel`` (spec.STOICHIOMETRIC_
FUEL_AIR); the equivalence ratio and the capture efficiency are each a number or a table (vs
time since ignition, vs Mach); the performance is one of a specific-impulse table and a
thrust-coefficient table. A stage carries either a rocket motor or an air-breathing one."""

from __future__ import annotations

import numpy as np

from lhvts import spec
from lhvts.input.context import _check_range, _fmt, _is_number, _number, _section
from lhvts.input.schema import _SCHEMA
from lhvts.input.tables import _table


def _number_or_table(value, name: str, key: str, rule: str, ctx):
    """(number, None) or (None, table): a number, or a table of the kind ``name``; every value
    of the sign ``rule``."""
    if _is_number(value):
        return float(_number(value, key, ctx, (rule,))), None
    tab = _table(value, name, key, ctx)
    for x in np.asarray(tab.values, float).ravel():
        _check_range(float(x), (rule,), f"{key}.value", ctx)
    return None, tab


def _fuel_ratio(v, prefix: str, ctx) -> float:
    """f_st: given, or the named fuel's (not both)."""
    f_st, fuel = v["stoichiometric_fuel_air_ratio"], v["fuel"]
    if f_st is not None and fuel is not None:
        raise ctx.err(f"give either fuel (which sets the ratio: {fuel} = "
                      f"{_fmt(spec.STOICHIOMETRIC_FUEL_AIR[fuel])}) or "
                      "stoichiometric_fuel_air_ratio, not both",
                      f"{prefix}.stoichiometric_fuel_air_ratio")
    if f_st is None and fuel is None:
        names = ", ".join(f"'{k}'" for k in spec.STOICHIOMETRIC_FUEL_AIR)
        raise ctx.err(f"missing the fuel: give fuel ({names}) or stoichiometric_fuel_air_ratio",
                      f"{prefix}.fuel")
    return f_st if f_st is not None else spec.STOICHIOMETRIC_FUEL_AIR[fuel]


def _limits(v, prefix: str, ctx) -> None:
    q_lo, q_hi = v["q_min_Pa"], v["q_max_Pa"]
    if q_lo is not None and q_hi is not None and not q_lo < q_hi:
        raise ctx.err(f"must be above q_min_Pa = {_fmt(q_lo)} (got {_fmt(q_hi)})",
                      f"{prefix}.q_max_Pa")


def airbreathing(d, prefix: str, ctx) -> spec.AirBreathing:
    """The validated ``[stage.airbreathing]`` section at ``prefix``."""
    v = _section(d, _SCHEMA["airbreathing"], prefix, ctx)
    has_isp, has_ct = v["isp_s"] is not None, v["thrust_coefficient"] is not None
    if has_isp == has_ct:
        raise ctx.err("give the engine's performance as one of isp_s (a table vs mach, "
                      "equivalence_ratio) and thrust_coefficient (a table vs mach, "
                      "equivalence_ratio and optionally alpha_deg)"
                      + (", not both" if has_isp else ""), f"{prefix}.isp_s")
    isp = _table(v["isp_s"], "isp_s", f"{prefix}.isp_s", ctx) if has_isp else None
    c_t = (_table(v["thrust_coefficient"], "thrust_coefficient", f"{prefix}.thrust_coefficient",
                  ctx) if has_ct else None)
    if isp is not None and np.any(np.asarray(isp.values) <= 0):
        raise ctx.err("values must be > 0 (a specific impulse)", f"{prefix}.isp_s.value")
    phi, phi_tab = _number_or_table(v["equivalence_ratio"], "equivalence_ratio",
                                    f"{prefix}.equivalence_ratio", ">=0", ctx)
    eta, eta_tab = _number_or_table(v["capture_efficiency"], "capture_efficiency",
                                    f"{prefix}.capture_efficiency", ">=0", ctx)
    if eta is not None and eta > 1:
        raise ctx.err(f"must be <= 1 (got {_fmt(eta)})", f"{prefix}.capture_efficiency")
    if eta_tab is not None and np.any(np.asarray(eta_tab.values) > 1):
        raise ctx.err("values must be <= 1", f"{prefix}.capture_efficiency.value")
    _limits(v, prefix, ctx)
    return spec.AirBreathing(
        fuel_mass_kg=v["fuel_mass_kg"], capture_area_m2=v["capture_area_m2"],
        stoichiometric_fuel_air_ratio=_fuel_ratio(v, prefix, ctx), fuel=v["fuel"],
        isp_s=isp, thrust_coefficient=c_t, equivalence_ratio=phi,
        equivalence_ratio_schedule=phi_tab, capture_efficiency=eta,
        capture_efficiency_table=eta_tab, capture_efficiency_scale=v["capture_efficiency_scale"],
        performance_scale=v["performance_scale"], isp_g0_mps2=v["isp_g0_mps2"],
        q_min_Pa=v["q_min_Pa"], q_max_Pa=v["q_max_Pa"], mach_min=v["mach_min"],
        alpha_max_deg=v["alpha_max_deg"], restart=v["restart"], fuel_cg_m=v["fuel_cg_m"])
