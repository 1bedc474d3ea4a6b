"""The day's atmosphere from the NRLMSISE-00 empirical model (Picone et al., J. Geophys. Res.
107(A12), 1468, 2002), at the launch site and date, with the solar and geomagnetic indices of the
mission (compile time: the two correction tables of ``core.soundatm``).

The model is evaluated by ``pymsis`` (the maintained Python wrapper of the NRL Fortran code,
``version=0``: NRLMSISE-00) on a fixed altitude grid above the launch site: mass density rho_m
and temperature T_m. The engine flies the standard model it corrects (US 1976) through the
same two tables a sounding uses (``environment.local_atmosphere``):

    dT = T_m - T_s,    ln r = ln(rho_m T_m / (rho_s T_s))

so that the flown temperature is MSIS's (and with it the speed of sound, a = a_s sqrt(T / T_s))
and the flown density is MSIS's exactly at the grid points, interpolated linearly in ln rho
between them (the density is close to exponential in altitude). The flown pressure is then
rho_m R T_m with the standards' gas constant: MSIS's own pressure n k T_m below ~90 km, where its
mean molecular weight is the standards' 28.96 kg/kmol, and below it by the molecular-weight
ratio above (by 1 % at 100 km, where the pressure is below 0.04 Pa and acts on nothing the
engine models). The model is evaluated at the launch site only: its horizontal variation over a
sounding rocket's few hundred km of range is left out.

No data are read at run time: the indices are the mission's keys (defaults: F10.7 = F10.7a =
150 sfu, a moderate solar activity, and Ap = 4, a quiet day), not looked up from the date.
"""

from __future__ import annotations

import functools

import numpy as np

TOP_M = 1000e3        # the model's (and the grid's) top; above, the last offsets hold
_GRID = ((0.0, 120e3, 250.0), (120e3, TOP_M, 2000.0))    # (from, to, step) of the table grid
# the US 1976 layer boundaries (geometric altitude): the standard's temperature has a kink there,
# so the grid includes them and the interpolated offset keeps the flown temperature exact there
_BREAKS_M = (11019.1, 20063.1, 32161.9, 47350.1, 51412.5, 71802.0, 86000.0, 91000.0, 110000.0,
             120000.0)


def grid() -> np.ndarray:
    """The altitude grid of the tables (m): 250 m to 120 km, 2 km above, and the standard's
    layer boundaries."""
    parts = [np.arange(a, b, step) for a, b, step in _GRID]
    return np.union1d(np.concatenate(parts + [np.array([TOP_M])]), _BREAKS_M)


def profile(date_utc: str, latitude_deg: float, longitude_deg: float, f107_sfu: float,
            f107a_sfu: float, ap: float, z_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(temperature_K, density_kgpm3) of NRLMSISE-00 at the altitudes z_m (geodetic, m) above
    one site at one instant."""
    from pymsis import msis

    out = msis.calculate(np.datetime64(date_utc), float(longitude_deg), float(latitude_deg),
                         np.asarray(z_m, float) / 1e3, [float(f107_sfu)], [float(f107a_sfu)],
                         [[float(ap)] * 7], version=0)
    out = np.asarray(out, dtype=float).reshape(-1, out.shape[-1])
    from pymsis import Variable
    return out[:, Variable.TEMPERATURE], out[:, Variable.MASS_DENSITY]


def tables(model: int, date_utc: str, latitude_deg: float, longitude_deg: float,
           f107_sfu: float, f107a_sfu: float, ap: float):
    """(z, dT, ln r) correcting the standard ``model`` (atmosphere.MODEL_CODES) to NRLMSISE-00
    at the site, date and indices (the module's docstring)."""
    from lhvts.core.atmosphere import atmosphere_state
    z = grid()
    t_m, rho_m = profile(date_utc, latitude_deg, longitude_deg, f107_sfu, f107a_sfu, ap, z)
    std = np.array([atmosphere_state(model, float(h), 0.0, 0.0) for h in z])
    t_s, rho_s = std[:, 0], std[:, 2]
    ln_r = np.log(rho_m * t_m / (rho_s * t_s))
    return z, t_m - t_s, ln_r


@functools.lru_cache(maxsize=32)
def cached_tables(model: int, date_utc: str, latitude_deg: float, longitude_deg: float,
                  f107_sfu: float, f107a_sfu: float, ap: float):
    """``tables``, computed once per argument set in a process (a study's flights share them);
    the arrays are read-only."""
    out = tables(model, date_utc, latitude_deg, longitude_deg, f107_sfu, f107a_sfu, ap)
    for a in out:
        a.setflags(write=False)
    return out


def check_date(text: str) -> str | None:
    """Why ``text`` is not a UTC date and time numpy reads (ISO 8601, e.g. "2002-07-30T00:00"),
    or None."""
    try:
        d = np.datetime64(text)
    except (ValueError, TypeError):
        return "is not an ISO 8601 date and time (for example \"2002-07-30T00:00\")"
    year = d.astype("datetime64[Y]").astype(int) + 1970
    if not 1900 <= year <= 2200:
        return f"is in the year {year}, outside 1900-2200"
    return None
