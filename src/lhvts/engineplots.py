"""The air-breathing motors' figures (only for flights with one): thrust and drag against time
around the burn, with the activation window shaded (airbreathing_time.png), and Mach against
altitude with the burn marked (airbreathing_mach_altitude.png)."""

from __future__ import annotations

from typing import Sequence

import numpy as np

from lhvts.plots import _Fig, _lw, _title

ENGINE_FIGURES = ("airbreathing_time.png", "airbreathing_mach_altitude.png")
MARGIN_S = 3.0          # time shown before and after the burn


def _burn(traj) -> np.ndarray | None:
    """The samples where the engine is started (engine_state 1), None without an engine."""
    c = traj.columns
    if "engine_state" not in c:
        return None
    state = np.asarray(c["engine_state"], float)
    if not np.isfinite(state).any():
        return None
    return state == 1.0


def _window_span(traj) -> tuple[float, float] | None:
    w = (traj.summary().get("window") or {}).get("descent") or {}
    t0, t1 = w.get("time_start_s"), w.get("time_end_s")
    return (t0, t1) if t0 is not None and t1 is not None else None


def _thrust_drag(sel, names, n):
    f = _Fig(_title("Thrust and drag around the air-breathing burn", names), "time [s]",
             "force [kN]")
    lo, hi = np.inf, -np.inf
    for k, traj, on in sel:
        c = traj.columns
        t = np.asarray(c["time_s"], float)
        if on.any():
            lo, hi = min(lo, t[on][0] - MARGIN_S), max(hi, t[on][-1] + MARGIN_S)
        tag = f"{names[k]}: " if n > 1 else ""
        f.ax.plot(t, np.asarray(c["thrust_N"], float) / 1e3, color=f"C{k}", lw=_lw(k, n),
                  label=f"{tag}thrust")
        f.ax.plot(t, np.asarray(c["drag_N"], float) / 1e3, color=f"C{k}", ls="--", lw=_lw(k, n),
                  label=f"{tag}drag")
        span = _window_span(traj)
        if span is not None:
            f.ax.axvspan(span[0], span[1], color=f"C{k}", alpha=0.12,
                         label=f"{tag}activation window")
            lo, hi = min(lo, span[0] - MARGIN_S), max(hi, span[1] + MARGIN_S)
    if np.isfinite(lo):
        f.ax.set_xlim(lo, hi)
        top = 0.0
        for _, traj, _ in sel:            # the force scale of the interval shown
            c = traj.columns
            t = np.asarray(c["time_s"], float)
            shown = (t >= lo) & (t <= hi)
            for col in ("thrust_N", "drag_N"):
                v = np.asarray(c[col], float)[shown]
                if np.isfinite(v).any():
                    top = max(top, float(np.nanmax(v)) / 1e3)
        if top > 0:
            f.ax.set_ylim(-0.03 * top, 1.08 * top)
    f.note("thrust along the body axis; drag along -v_A (the rigid model: the axial force)")
    return f


def _mach_altitude_burn(sel, names, n):
    f = _Fig(_title("Mach number vs altitude, the air-breathing burn marked", names), "Mach",
             "altitude [km]")
    for k, traj, on in sel:
        c = traj.columns
        mach = np.asarray(c["mach"], float)
        alt = np.asarray(c["altitude_m"], float) / 1e3
        low = alt < 60.0
        tag = f"{names[k]}: " if n > 1 else ""
        f.ax.plot(mach[low], alt[low], color=f"C{k}", lw=0.9 * _lw(k, n), label=f"{tag}flight")
        burn = np.where(on, alt, np.nan)
        f.ax.plot(mach, burn, color=f"C{k}", lw=4.0, alpha=0.6, label=f"{tag}engine started")
    return f


def engine_figures(trajs: Sequence, names: Sequence[str]) -> list:
    """(file name, figure) of the air-breathing figures, none when no flight has such a motor."""
    sel = [(k, t, on) for k, t in enumerate(trajs) if (on := _burn(t)) is not None]
    if not sel:
        return []
    n = len(trajs)
    return [(ENGINE_FIGURES[0], _thrust_drag(sel, names, n)),
            (ENGINE_FIGURES[1], _mach_altitude_burn(sel, names, n))]
