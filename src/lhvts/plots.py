"""The paper's figure set (Figs. 4-7 of the LHVTS paper) for one or more trajectories.

Figures only: nothing in the core imports this module, and matplotlib is imported inside the
functions (object-oriented API on the Agg canvas: no pyplot, no global backend switch), so
``lhvts`` starts without it. Several trajectories are overlaid on the same axes, one colour
each, with the mission names in the legend.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from lhvts.io.output import atomic_open

FIGSIZE = (7.0, 4.5)
DPI = 120
Q_MIN_ALPHA_PA = 100.0      # alpha is plotted only where q exceeds this: it is meaningless at q ~ 0
ALPHA_ASCENT_TOP_M = 80e3   # ascent alpha: from rail exit up to this altitude
ALPHA_REENTRY_TOP_M = 100e3  # re-entry alpha: descent below this altitude
MACH_ALT_TOP_KM = 100.0     # Mach vs altitude: shown up to this altitude

# file name -> what it shows (the order figures() writes them)
FIGURES = {
    "altitude_downrange.png": "altitude vs downrange (paper Figs. 4a, 5a)",
    "velocity_time.png": "inertial and air-relative speed vs time (Figs. 4b, 5b)",
    "dynamic_pressure_time.png": "dynamic pressure vs time (Figs. 4c, 5d)",
    "mach_time.png": "Mach vs time (Figs. 4d, 5c)",
    "alpha_ascent.png": "angle of attack vs time on ascent (Fig. 6a)",
    "alpha_reentry.png": "angle of attack vs time on re-entry (Fig. 6b)",
    "mach_altitude.png": "Mach vs altitude with the activation window (Fig. 7)",
}


# ---------------------------------------------------------------------------------------------
# Helpers

def _window_dict(window) -> dict | None:
    """The activation window as {mach_min, altitude_min_m, altitude_max_m} (a spec.Window, a
    mapping or None)."""
    if window is None:
        return None
    get = (lambda k, d=None: window.get(k, d)) if isinstance(window, Mapping) else \
        (lambda k, d=None: getattr(window, k, d))
    mach_min = get("mach_min")
    if mach_min is None:
        return None
    return {"mach_min": float(mach_min), "altitude_min_m": float(get("altitude_min_m", 0.0) or 0.0),
            "altitude_max_m": float(get("altitude_max_m", math.inf))}


def _apogee_index(c) -> int:
    alt = np.asarray(c["altitude_m"], float)
    return int(np.nanargmax(alt)) if alt.size and np.isfinite(alt).any() else 0


def _masked(y: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """y where mask holds, NaN elsewhere (lines break at the gaps instead of joining them)."""
    out = np.asarray(y, float).copy()
    out[~mask] = np.nan
    return out


def _label(traj, labels, k) -> str:
    if labels is not None and k < len(labels) and labels[k]:
        return str(labels[k])
    return str(traj.mission_name)


def _title(what: str, names: Sequence[str]) -> str:
    return f"{what} \u2014 " + " vs ".join(names)


class _Fig:
    """One figure on an Agg canvas: make it, draw on ``ax``, then :meth:`save`."""

    def __init__(self, title: str, xlabel: str, ylabel: str):
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        self.fig = Figure(figsize=FIGSIZE, dpi=DPI)
        FigureCanvasAgg(self.fig)
        self.ax = self.fig.add_subplot(1, 1, 1)
        self.ax.set_title(title, fontsize=10.5)
        self.ax.set_xlabel(xlabel)
        self.ax.set_ylabel(ylabel)
        self.ax.grid(True, alpha=0.35)

    def note(self, text: str) -> None:
        self.fig.text(0.01, 0.005, text, fontsize=7.5, color="0.35", ha="left", va="bottom")

    def save(self, path: Path, legend: bool = True, legend_loc: str = "best") -> Path:
        if legend:
            handles, _ = self.ax.get_legend_handles_labels()
            if handles:
                self.ax.legend(loc=legend_loc, fontsize=8, framealpha=0.85)
        self.fig.tight_layout(rect=(0, 0.03, 1, 1))
        with atomic_open(path, "wb") as f:
            self.fig.savefig(f, format="png", dpi=DPI)
        return path


# ---------------------------------------------------------------------------------------------
# The figures

def figures(trajs: Sequence, out_dir, window=None, labels: Sequence[str] | None = None) -> list[Path]:
    """Write the figure set (:data:`FIGURES`) for ``trajs`` (one or more Trajectory objects,
    overlaid) into ``out_dir``; ``window`` (the mission's [window]: spec.Window or a mapping)
    shades the activation window; ``labels`` name the curves (default: the mission names).
    Returns the paths written."""
    trajs = list(trajs)
    if not trajs:
        return []
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    names = [_label(t, labels, k) for k, t in enumerate(trajs)]
    win = _window_dict(window)
    paths = [
        _altitude_downrange(trajs, names, out / "altitude_downrange.png"),
        _velocity_time(trajs, names, out / "velocity_time.png"),
        _dynamic_pressure_time(trajs, names, out / "dynamic_pressure_time.png"),
        _mach_time(trajs, names, win, out / "mach_time.png"),
        _alpha(trajs, names, out / "alpha_ascent.png", ascent=True),
        _alpha(trajs, names, out / "alpha_reentry.png", ascent=False),
        _mach_altitude(trajs, names, win, out / "mach_altitude.png"),
    ]
    return paths


def _lw(k: int, n: int, base: float = 1.5) -> float:
    """Line width of curve k of n: overlaid curves get thinner, so where they coincide the one
    below still shows around the one on top."""
    if n <= 1:
        return base
    return base * (1.7 - 0.8 * min(k, 2) / 2)


def _v(d, key):
    x = (d or {}).get(key)
    return None if x is None or not math.isfinite(float(x)) else float(x)


def _altitude_downrange(trajs, names, path) -> Path:
    n = len(trajs)
    f = _Fig(_title("Altitude vs downrange", names), "downrange [km]", "altitude [km]")
    for k, (t, name) in enumerate(zip(trajs, names)):
        c = t.columns
        x = np.asarray(c["downrange_m"]) / 1e3
        y = np.asarray(c["altitude_m"]) / 1e3
        s = t.summary()
        apo_alt, apo_dr = _v(s.get("apogee"), "altitude_m"), _v(s.get("apogee"), "downrange_m")
        imp_dr = _v(s.get("impact"), "downrange_m")
        bits = []
        if apo_alt is not None:
            bits.append(f"apogee {apo_alt / 1e3:.1f} km")
        if imp_dr is not None:
            bits.append(f"range {imp_dr / 1e3:.1f} km")
        f.ax.plot(x, y, color=f"C{k}", lw=_lw(k, n, 1.6),
                  label=name + (": " + ", ".join(bits) if bits else ""))
        if apo_alt is not None and apo_dr is not None:
            f.ax.plot([apo_dr / 1e3], [apo_alt / 1e3], marker="^", color=f"C{k}", ms=6, ls="none")
        if imp_dr is not None:
            f.ax.plot([imp_dr / 1e3], [0.0], marker="v", color=f"C{k}", ms=6, ls="none",
                      clip_on=False)
    f.ax.set_xlim(left=0.0)
    lo, hi = f.ax.get_ylim()
    f.ax.set_ylim(0.0, hi * (1.1 + 0.05 * n))    # room for the legend above the arc
    if n > 1:
        _reentry_inset(f, trajs, n)
    return f.save(path, legend_loc="upper left")


def _reentry_inset(f, trajs, n, top_km: float = 40.0) -> None:
    """Overlays: a zoom on the end of the flights below ``top_km``, where lifting re-entries
    and ballistic ones part (inside the arc, where no curve passes)."""
    x0, x1 = math.inf, -math.inf
    for t in trajs:
        c = t.columns
        alt = np.asarray(c["altitude_m"], float)
        ia = _apogee_index(c)
        sel = np.nonzero((np.arange(alt.size) > ia) & (alt <= top_km * 1e3))[0]
        if sel.size:
            dr = np.asarray(c["downrange_m"], float)[sel] / 1e3
            x0, x1 = min(x0, float(np.nanmin(dr))), max(x1, float(np.nanmax(dr)))
    if not (math.isfinite(x0) and math.isfinite(x1)) or x1 - x0 < 1e-6:
        return
    ins = f.ax.inset_axes([0.33, 0.07, 0.36, 0.42])
    for k, t in enumerate(trajs):
        c = t.columns
        ins.plot(np.asarray(c["downrange_m"]) / 1e3, np.asarray(c["altitude_m"]) / 1e3,
                 color=f"C{k}", lw=_lw(k, n, 1.4))
    pad = 0.05 * (x1 - x0)
    ins.set_xlim(x0 - pad, x1 + pad)
    ins.set_ylim(0.0, top_km)
    ins.grid(True, alpha=0.35)
    ins.tick_params(labelsize=7)
    ins.set_title(f"re-entry below {top_km:g} km", fontsize=7.5)


def _velocity_time(trajs, names, path) -> Path:
    n = len(trajs)
    f = _Fig(_title("Total velocity vs time", names), "time [s]", "speed [m/s]")
    for k, (t, name) in enumerate(zip(trajs, names)):
        c = t.columns
        f.ax.plot(c["time_s"], c["speed_inertial_mps"], color=f"C{k}", lw=_lw(k, n),
                  label=f"{name}: inertial")
        f.ax.plot(c["time_s"], c["speed_air_mps"], color=f"C{k}", lw=_lw(k, n, 1.3), ls="--",
                  label=f"{name}: air-relative")
    f.ax.set_xlim(left=0.0)
    f.ax.set_ylim(bottom=0.0)
    f.ax.margins(y=0.15)
    return f.save(path, legend_loc="upper center")


def _dynamic_pressure_time(trajs, names, path) -> Path:
    n = len(trajs)
    f = _Fig(_title("Dynamic pressure vs time", names), "time [s]", "dynamic pressure [kPa]")
    for k, (t, name) in enumerate(zip(trajs, names)):
        c = t.columns
        s = t.summary()
        bits = []
        for key, what in (("max_dynamic_pressure_ascent", "ascent"),
                          ("max_dynamic_pressure_descent", "re-entry")):
            m = s.get(key) or {}
            vq, tq = _v(m, "value_Pa"), _v(m, "time_s")
            if vq is None or tq is None:
                continue
            f.ax.plot([tq], [vq / 1e3], marker="o", ms=4, color=f"C{k}", ls="none")
            bits.append(f"{what} {vq / 1e3:.1f} kPa at {tq:.1f} s")
        f.ax.plot(c["time_s"], np.asarray(c["dynamic_pressure_Pa"]) / 1e3, color=f"C{k}",
                  lw=_lw(k, n), label=name + ("\nmax q: " + "; ".join(bits) if bits else ""))
    f.ax.set_xlim(left=0.0)
    f.ax.set_ylim(bottom=0.0)
    f.ax.margins(y=0.1)
    return f.save(path, legend_loc="upper left")


def _mach_time(trajs, names, win, path) -> Path:
    n = len(trajs)
    f = _Fig(_title("Mach number vs time", names), "time [s]", "Mach number [-]")
    for k, (t, name) in enumerate(zip(trajs, names)):
        c = t.columns
        q = np.nan_to_num(np.asarray(c["dynamic_pressure_Pa"], float))
        dense = q >= Q_MIN_ALPHA_PA
        # the thin part (q < 100 Pa) dotted, overlapping by one sample so the line is whole
        edge = np.r_[dense[1:] != dense[:-1], False] | np.r_[False, dense[1:] != dense[:-1]]
        f.ax.plot(c["time_s"], _masked(c["mach"], dense), color=f"C{k}", lw=_lw(k, n), label=name)
        f.ax.plot(c["time_s"], _masked(c["mach"], ~dense | edge), color=f"C{k}",
                  lw=_lw(k, n, 0.9), ls=":")
        w = (t.summary().get("window") or {}).get("descent")
        if w and _v(w, "time_start_s") is not None and _v(w, "time_end_s") is not None:
            f.ax.axvspan(w["time_start_s"], w["time_end_s"], color=f"C{k}", alpha=0.18, lw=0,
                         label=f"{name}: activation window {w['time_start_s']:.1f}-"
                               f"{w['time_end_s']:.1f} s")
    if win is not None:
        f.ax.axhline(win["mach_min"], color="0.3", lw=0.9, ls="--",
                     label=f"Mach {win['mach_min']:g} (window minimum)")
    f.ax.set_xlim(left=0.0)
    f.ax.set_ylim(bottom=0.0)
    f.ax.margins(y=0.12)
    f.note(f"dotted: q < {Q_MIN_ALPHA_PA:g} Pa (above the sensible atmosphere; "
           "Mach from the standard's molecular-scale temperature)")
    return f.save(path, legend_loc="center")


def _alpha(trajs, names, path, ascent: bool) -> Path:
    n = len(trajs)
    what = "ascent" if ascent else "re-entry"
    where = (f"from rail exit up to {ALPHA_ASCENT_TOP_M / 1e3:g} km" if ascent
             else f"descent below {ALPHA_REENTRY_TOP_M / 1e3:g} km")
    f = _Fig(_title(f"Angle of attack on {what} (where q > {Q_MIN_ALPHA_PA:g} Pa)", names),
             "time [s]", "angle of attack [deg]")
    curves = []   # (k, label, time, alpha masked, lifting)
    for k, (t, name) in enumerate(zip(trajs, names)):
        c = t.columns
        time = np.asarray(c["time_s"], float)
        alt = np.asarray(c["altitude_m"], float)
        q = np.nan_to_num(np.asarray(c["dynamic_pressure_Pa"], float))
        ph = np.asarray(c["phase"])
        ia = _apogee_index(c)
        idx = np.arange(time.size)
        s = t.summary()
        if ascent:
            mask = (idx <= ia) & (alt <= ALPHA_ASCENT_TOP_M)
            t_rail = _v(s.get("rail_exit"), "time_s")
            mask &= (time >= t_rail) if t_rail is not None else (ph != "ramp")
        else:
            mask = (idx > ia) & (alt <= ALPHA_REENTRY_TOP_M)
        mask &= q > Q_MIN_ALPHA_PA
        if not mask.any():
            continue
        a = _masked(c["alpha_deg"], mask)
        lift = np.nan_to_num(np.asarray(c["lift_N"], float))
        lifting = bool(np.any(lift[mask] != 0.0))
        label = name if lifting else f"{name} (no lift: alpha has no effect)"
        if not ascent:
            # the lifting turn of the re-entry (paper Fig. 6b): alpha where it starts
            turn = np.nonzero((idx > ia) & (ph == "turning"))[0]
            if turn.size and (turn[0] == 0 or ph[turn[0] - 1] != "turning"):
                i0 = int(turn[0])
                label += f"\nturn starts at {time[i0]:.0f} s with alpha {c['alpha_deg'][i0]:.1f}\u00b0"
                f.ax.plot([time[i0]], [c["alpha_deg"][i0]], marker="o", ms=4, color=f"C{k}",
                          ls="none")
        curves.append((k, label, time, a, lifting))
    # the y range follows the lifting curves; a drag-only one far off it (an axis held
    # inertially re-enters tail-first, ~160 deg) would flatten them, so it says so instead
    lifting_vals = np.concatenate([a[np.isfinite(a)] for _, _, _, a, li in curves if li] or [np.empty(0)])
    ylim = None
    if lifting_vals.size:
        lo, hi = float(lifting_vals.min()), float(lifting_vals.max())
        span = max(hi - lo, 2.0)
        ylim = (min(lo, 0.0) - 0.15 * span, max(hi, 0.0) + 0.15 * span)
    for k, label, time, a, lifting in curves:
        fin = a[np.isfinite(a)]
        if ylim is not None and not lifting and fin.size and (
                fin.min() > ylim[1] + 0.5 * (ylim[1] - ylim[0])
                or fin.max() < ylim[0] - 0.5 * (ylim[1] - ylim[0])):
            label += f"\noff scale: {fin.min():.0f} to {fin.max():.0f}\u00b0"
        f.ax.plot(time, a, color=f"C{k}", lw=_lw(k, n), label=label)
    if not curves:
        f.ax.text(0.5, 0.5, f"no flight with q > {Q_MIN_ALPHA_PA:g} Pa in this phase",
                  transform=f.ax.transAxes, ha="center", va="center", color="0.4")
    f.ax.axhline(0.0, color="0.5", lw=0.8)
    f.ax.margins(y=0.12)
    if ylim is not None and any(not li for *_, li in curves):
        f.ax.set_ylim(*ylim)
    lo, hi = f.ax.get_ylim()
    if hi - lo < 2.0:  # at least 2 deg tall: numerical hundredths must not look like a manoeuvre
        mid = 0.5 * (lo + hi)
        f.ax.set_ylim(mid - 1.0, mid + 1.0)
    f.note(f"air-relative alpha (> 0: nose above the air-relative velocity); {where}")
    return f.save(path)


def _mach_altitude(trajs, names, win, path) -> Path:
    n = len(trajs)
    f = _Fig(_title("Mach number vs altitude", names), "altitude [km]", "Mach number [-]")
    for k, (t, name) in enumerate(zip(trajs, names)):
        c = t.columns
        alt = np.asarray(c["altitude_m"], float) / 1e3
        ia = _apogee_index(c)
        idx = np.arange(alt.size)
        low = alt <= MACH_ALT_TOP_KM
        s = t.summary()
        lab_d, lab_a = f"{name}: descent", f"{name}: ascent"
        for key, which in (("max_mach_descent", "d"), ("max_mach_ascent", "a")):
            m = s.get(key) or {}
            vm, am = _v(m, "value"), _v(m, "altitude_m")
            if vm is None or am is None:
                continue
            if which == "d":
                lab_d += f" (max Mach {vm:.2f} at {am / 1e3:.1f} km)"
                f.ax.plot([am / 1e3], [vm], marker="o", ms=4, color=f"C{k}", ls="none", zorder=4)
            else:
                lab_a += f" (max Mach {vm:.2f} at {am / 1e3:.1f} km)"
        f.ax.plot(alt, _masked(c["mach"], low & (idx >= ia)), color=f"C{k}", lw=_lw(k, n, 1.8),
                  label=lab_d)
        f.ax.plot(alt, _masked(c["mach"], low & (idx <= ia)), color=f"C{k}", lw=_lw(k, n, 1.1),
                  ls="--", label=lab_a, zorder=3, alpha=0.9)
    f.ax.set_xlim(0.0, MACH_ALT_TOP_KM)
    f.ax.set_ylim(bottom=0.0)
    f.ax.margins(y=0.12)
    if win is not None:
        lo = win["altitude_min_m"] / 1e3
        hi = min(win["altitude_max_m"] / 1e3, MACH_ALT_TOP_KM)
        top = max(f.ax.get_ylim()[1], 1.1 * win["mach_min"])   # the band shows above mach_min
        if win["mach_min"] < top:
            f.ax.fill_between([lo, hi], [win["mach_min"]] * 2, [top] * 2, color="tab:green",
                              alpha=0.15, lw=0,
                              label=f"activation window: Mach \u2265 {win['mach_min']:g}, "
                                    f"{lo:g}-{hi:g} km")
            f.ax.set_ylim(top=top)
        f.ax.axhline(win["mach_min"], color="tab:green", lw=0.8, ls=":")
    return f.save(path, legend_loc="lower center")
