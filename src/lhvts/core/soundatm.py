"""A sounding's temperature and pressure in place of the standard atmosphere below its top,
blended into the standard model above (compile time: two tables the engine interpolates).

The flown atmosphere is the standard model's (T_s, p_s) corrected by two functions of the
geometric altitude z:

    T(z) = T_s(z) + dT(z),   p(z) = p_s(z) r(z),   rho = rho_s r T_s / T,   a = a_s sqrt(T / T_s)

(rho = p / (R T) below 80 km, where the standards' mean molecular weight is M0; the ratio form
keeps the standard's molecular weight above).

- dT: the sounding's temperature (linear in z between its levels, as its wind) minus the
  standard's, tabulated on a grid of at most STEP_M (50 m) that includes the standard's layer
  boundaries (so that the engine's linear interpolation of dT keeps T linear between the
  levels); above the top level z_top the top level's offset falls linearly to 0 over the band
  [z_top, z_top + BLEND_M] (5 km), and is 0 above: the standard model's temperature there.
- r: from the hydrostatic equation dp/dz = -rho g(z) for both atmospheres,
  d ln r / dz = -(g(z) / R) (1 / T - 1 / T_s), g = g0 (r0 / (r0 + z))^2 (the standards'
  geopotential), integrated upward by the trapezoidal rule on a grid of at most STEP_M (50 m)
  from r(z_0) = p_sounding(z_0) / p_s(z_0) at the lowest level (1 without a sounding pressure:
  the standard's surface pressure). Above the band r is constant: the standard's profile scaled
  to stay continuous and hydrostatic. Below the lowest level both hold their values.

Where the sounding gives pressures above its lowest level, they are not imposed: the profile
follows from the temperatures (a radiosonde's own heights are computed the same way), and the
difference to the measured pressures is what a test compares.
"""

from __future__ import annotations

import math

import numpy as np

from lhvts.core.atmosphere import G0_MPS2, R0_M, R_AIR_J_PER_KG_K, atmosphere_state

BLEND_M = 5000.0     # the band above the sounding's top where dT falls to 0
STEP_M = 50.0        # the integration (and table) step


def _standard(model: int, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    out = np.array([atmosphere_state(model, float(h), 0.0, 0.0)[:2] for h in z])
    return out[:, 0], out[:, 1]


# the 1976 standard's layer boundaries (geopotential km') as geometric altitudes
_BREAKS_M = tuple(R0_M * h / (R0_M - h) for h in (11e3, 20e3, 32e3, 47e3, 51e3, 71e3))


def grid(altitude_m) -> np.ndarray:
    """The table grid: the levels and the standard's layer boundaries up to the blend band's
    top, refined to steps <= STEP_M."""
    z = np.asarray(altitude_m, dtype=float)
    top = np.append(z, z[-1] + BLEND_M)
    top = np.union1d(top, [b for b in _BREAKS_M if top[0] < b < top[-1]])
    pieces = [np.linspace(a, b, max(1, int(math.ceil((b - a) / STEP_M))) + 1)[:-1]
              for a, b in zip(top[:-1], top[1:])]
    return np.append(np.concatenate(pieces) if pieces else np.empty(0), top[-1])


def tables(model: int, altitude_m, temperature_K,
           pressure_Pa=None, base=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(z, dT, ln r) on ``grid(altitude_m)`` for a standard model (atmosphere MODEL_CODES).

    ``base``: the (z, dT, ln r) tables of the atmosphere the sounding blends into above its top
    instead of the standard (NRLMSISE-00, ``core.msisatm``): the same rule with the base's T and
    p in place of the standard's, added to the base's corrections on the union of the grids, so
    the result covers both (the sounding below, the base above the blend band)."""
    z_lv = np.asarray(altitude_m, dtype=float)
    z = grid(z_lv)

    def base_tp(h):
        T_s, p_s = _standard(model, h)
        if base is None:
            return T_s, p_s
        z_b, dT_b, lnr_b = base
        return T_s + np.interp(h, z_b, dT_b), p_s * np.exp(np.interp(h, z_b, lnr_b))

    T_b, _ = base_tp(z)
    T_lv_b, p_lv_b = base_tp(z_lv)
    T_lv = np.asarray(temperature_K, dtype=float)
    dT = np.interp(z, z_lv, T_lv) - T_b
    band = z > z_lv[-1]
    dT[band] = (T_lv[-1] - T_lv_b[-1]) * (1.0 - (z[band] - z_lv[-1]) / BLEND_M)
    dT[-1] = 0.0
    g = G0_MPS2 * (R0_M / (R0_M + z)) ** 2
    f = -(g / R_AIR_J_PER_KG_K) * (1.0 / (T_b + dT) - 1.0 / T_b)
    r0 = 1.0 if pressure_Pa is None else float(pressure_Pa[0]) / p_lv_b[0]
    ln_r = math.log(r0) + np.concatenate(([0.0], np.cumsum(0.5 * (f[1:] + f[:-1]) * np.diff(z))))
    if base is None:
        return z, dT, ln_r
    z_b, dT_b, lnr_b = (np.asarray(x, dtype=float) for x in base)
    zu = np.union1d(z, z_b)
    above = zu > z[-1]
    d_rel = np.where(above, 0.0, np.interp(zu, z, dT))
    r_rel = np.where(above, ln_r[-1], np.interp(zu, z, ln_r))
    return zu, np.interp(zu, z_b, dT_b) + d_rel, np.interp(zu, z_b, lnr_b) + r_rel


def evaluate(model: int, z_tab, dT_tab, ln_r_tab, z_m: float) -> tuple[float, float, float, float]:
    """(T, p, rho, a) at z_m: the engine's rule (``environment.local_atmosphere``), in Python."""
    t, p, rho, a = atmosphere_state(model, float(z_m), 0.0, 0.0)
    dT = float(np.interp(z_m, z_tab, dT_tab))
    r = math.exp(float(np.interp(z_m, z_tab, ln_r_tab)))
    if t <= 0.0:
        return t, p, rho, a
    t2 = t + dT
    return t2, p * r, rho * r * t / t2, a * math.sqrt(t2 / t)
