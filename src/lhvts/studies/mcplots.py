"""Figures of a Monte Carlo study (matplotlib, Agg; imported only by ``lhvts montecarlo``).

- ``impact_downrange.png``, ``apogee.png``, ``max_q_descent.png``: histograms over the
  successful flights, with the nominal flight, the mean and the 5-95 % band;
- ``window.png``: the activation window's top and bottom altitudes, probability in the title;
- ``window_duration.png``: the window's duration over the flights where it occurs;
- ``sensitivity_scatter.png``: the 2-4 most influential parameters against impact downrange;
- ``sensitivity.png``: standardized regression coefficients of every parameter on the
  outputs (impact downrange and cross-range, apogee, max q descent);
- ``sensitivity_shares.png`` (with ``[dispersion.wind]``): each parameter's and the wind profile
  error's (east, north) share of every output's variance (SRC^2).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np


COLORS = ("#4c78a8", "#f58518", "#e45756", "#54a24b")     # one per sensitivity output


def _plt():
    import matplotlib
    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt
    return plt


def _save(fig, path: Path) -> Path:
    tmp = path.with_name(f".{path.stem}.{os.getpid()}.tmp{path.suffix}")
    try:
        fig.savefig(tmp, dpi=120)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return path


def _bins(v: np.ndarray) -> np.ndarray | int:
    if v.size < 2 or np.ptp(v) == 0:
        return 1
    edges = np.histogram_bin_edges(v, "auto")
    return edges if len(edges) <= 81 else 80


def _histogram(plt, v, nominal, label, scale, title, path):
    fig, ax = plt.subplots(figsize=(7.5, 4.6), layout="constrained")
    v = v[np.isfinite(v)] / scale
    if v.size:
        ax.hist(v, bins=_bins(v), color="#4c78a8", alpha=0.9, edgecolor="white", linewidth=0.4,
                zorder=2)
        p05, p95 = np.percentile(v, [5, 95])
        ax.axvspan(p05, p95, color="#f58518", alpha=0.15, zorder=0,
                   label=f"5-95 %: {p05:.4g} - {p95:.4g}")
        ax.axvline(v.mean(), color="#e45756", lw=1.6,
                   label=f"mean {v.mean():.4g}, std {v.std(ddof=1) if v.size > 1 else 0:.3g}")
    else:
        ax.text(0.5, 0.5, "no flight has this quantity", ha="center", va="center",
                transform=ax.transAxes)
    if nominal is not None and np.isfinite(nominal):
        ax.axvline(nominal / scale, color="black", ls="--", lw=1.2, label=f"nominal {nominal / scale:.4g}")
    ax.set_xlabel(label)
    ax.set_ylabel("flights")
    ax.set_title(title)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="upper right", fontsize=8, framealpha=0.9)
    ax.grid(alpha=0.3)
    ax.ticklabel_format(axis="x", useOffset=False)
    _save(fig, path)
    plt.close(fig)
    return path


def write_figures(result, stats: dict, folder: Path) -> list[Path]:
    """Write the study's figures into ``folder``; returns their paths."""
    plt = _plt()
    folder = Path(folder)
    ok = result.ok
    n_ok, n = int(ok.sum()), result.n
    tail = f"{result.mission}: {n_ok} of {n} flights" + (f" ({n - n_ok} failed)" if n_ok < n else "")
    out = []
    for key, fname, label, scale in (
            ("impact.downrange_m", "impact_downrange.png", "impact downrange [km]", 1e3),
            ("apogee.altitude_m", "apogee.png", "apogee altitude [km]", 1e3),
            ("max_dynamic_pressure_descent.value_Pa", "max_q_descent.png",
             "maximum dynamic pressure on re-entry [kPa]", 1e3)):
        out.append(_histogram(plt, result.column(key)[ok], result.nominal(key), label, scale,
                              f"{label.split(' [')[0].capitalize()} - {tail}", folder / fname))

    # activation window
    if result.has_window:
        mach_min, alt_lo, alt_hi = result.window or (np.nan, np.nan, np.nan)
        p = result.window_probability()
        occurs = result.window_occurs()
        crit = f"Mach >= {mach_min:g}, {alt_lo / 1e3:g}-{alt_hi / 1e3:g} km"
        fig, axes = plt.subplots(1, 2, figsize=(10, 4.4), layout="constrained")
        for ax, key, label in ((axes[0], "window.descent.altitude_top_m", "window top altitude [km]"),
                               (axes[1], "window.descent.altitude_bottom_m", "window bottom altitude [km]")):
            v = result.column(key)[ok]
            v = v[np.isfinite(v)] / 1e3
            if v.size:
                ax.hist(v, bins=_bins(v), color="#54a24b", alpha=0.85, edgecolor="white", linewidth=0.4)
                ax.axvline(v.mean(), color="#e45756", lw=1.5, label=f"mean {v.mean():.4g} km")
                nom = result.nominal(key)
                if np.isfinite(nom):
                    ax.axvline(nom / 1e3, color="black", ls="--", lw=1.2, label=f"nominal {nom / 1e3:.4g} km")
                for lim, name in ((alt_hi, "window top limit"), (alt_lo, "window bottom limit")):
                    if np.isfinite(lim) and v.min() - 0.5 <= lim / 1e3 <= v.max() + 0.5:
                        ax.axvline(lim / 1e3, color="grey", ls=":", lw=1.2, label=f"{name} {lim / 1e3:g} km")
                ax.legend(fontsize=8, loc="upper left")
            else:
                ax.text(0.5, 0.5, "the window never occurs", ha="center", va="center",
                        transform=ax.transAxes)
            ax.set_xlabel(label)
            ax.set_ylabel("flights")
            ax.grid(alpha=0.3)
            ax.ticklabel_format(axis="x", useOffset=False)
        ptxt = "-" if p is None else f"{100 * p:.2f} %"
        fig.suptitle(f"Activation window ({crit}) on descent: occurs in {ptxt} of the successful "
                     f"flights ({int(occurs.sum())} of {n_ok})", fontsize=11)
        out.append(_save(fig, folder / "window.png"))
        plt.close(fig)
        # the window's duration (its longest contiguous part on descent)
        dur = (result.column("window.descent.time_end_s")
               - result.column("window.descent.time_start_s"))[ok]
        nom = result.nominal("window.descent.time_end_s") - result.nominal("window.descent.time_start_s")
        out.append(_histogram(plt, dur, nom, f"activation window duration ({crit}) [s]", 1.0,
                              f"Window duration - {result.mission}: {int(occurs.sum())} of "
                              f"{n_ok} flights have a window", folder / "window_duration.png"))

    # scatter of the most influential parameters against range
    scatter = _scatter_figure(plt, result, stats, ok, folder / "sensitivity_scatter.png", tail)
    if scatter is not None:
        out.append(scatter)

    # the impacts about the nominal with the ellipses and the range-safety polygon
    block = stats.get("impact_dispersion")
    if block and block.get("nominal"):
        from lhvts import geoplots
        lat, lon = result.impact_points()
        rs = result.range_safety
        out.append(geoplots.impact_dispersion(
            folder / geoplots.IMPACT_DISPERSION, lat, lon, block,
            polygon=rs.polygon if rs is not None else None,
            polygon_name=rs.label if rs is not None else None, title=f"Impact dispersion - {tail}"))

    # standardized regression coefficients (no figure when only the wind is dispersed)
    if result.parameters:
        out.append(_src_figure(plt, result, stats, folder / "sensitivity.png", tail))
    if stats.get("wind_dispersion"):
        out.append(_shares(plt, stats, folder / "sensitivity_shares.png", tail))
    return out


def _scatter_figure(plt, result, stats, ok, path: Path, tail: str) -> Path | None:
    """The 2-4 most influential parameters against impact downrange (None: no parameter)."""
    from lhvts.plots import path_label
    sens = stats["sensitivity"]["impact_downrange_m"]
    by_name = {r["parameter"]: r for r in sens["ranking"]}
    top = result.influential(4)
    if len(top) > 2:   # keep the ones that matter: |SRC| >= 5 % of the largest, at least two
        big = abs(by_name[top[0]]["src"] or by_name[top[0]]["pearson"] or 0.0)
        top = [p for i, p in enumerate(top)
               if i < 2 or abs(by_name[p]["src"] or by_name[p]["pearson"] or 0.0) >= 0.05 * big]
    if not top:
        return None
    y = result.column("impact.downrange_m")[ok] / 1e3
    X = result.X[ok]
    ncol = 2 if len(top) > 1 else 1
    nrow = int(np.ceil(len(top) / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(5.2 * ncol, 3.9 * nrow), layout="constrained",
                             squeeze=False)
    size = 6 if len(y) <= 5000 else 2
    alpha = 0.6 if len(y) <= 5000 else 0.25
    for ax, p in zip(axes.flat, top):
        j = result.parameters.index(p)
        fin = np.isfinite(y)
        ax.scatter(X[fin, j], y[fin], s=size, alpha=alpha, color="#4c78a8", linewidths=0,
                   rasterized=True)
        r = by_name[p]
        name = path_label(p)
        ax.set_title(f"{name}\nPearson r = {r['pearson']:.3f}, SRC = {r['src']:.3f}"
                     if r["pearson"] is not None and r["src"] is not None else name, fontsize=9)
        ax.set_xlabel(name)
        ax.set_ylabel("impact downrange [km]")
        ax.grid(alpha=0.3)
        ax.ticklabel_format(useOffset=False)
    for ax in list(axes.flat)[len(top):]:
        ax.set_visible(False)
    r2 = sens["r_squared"]
    fig.suptitle(f"Most influential parameters on impact downrange - {tail}"
                 + (f" (linear R\u00b2 = {r2:.3f})" if r2 is not None else ""), fontsize=10)
    saved = _save(fig, path)
    plt.close(fig)
    return saved


def _src_figure(plt, result, stats, path: Path, tail: str) -> Path:
    """Standardized regression coefficients of every parameter on every output."""
    from lhvts.plots import path_label
    params = list(result.parameters)
    outs = list(stats["sensitivity"])
    fig, ax = plt.subplots(figsize=(8, 1.2 + 0.55 * len(params) * 1.2), layout="constrained")
    h = 0.8 / len(outs)
    ypos = np.arange(len(params))
    for k, o in enumerate(outs):
        rk = {r["parameter"]: r for r in stats["sensitivity"][o]["ranking"]}
        vals = [rk[p]["src"] if rk[p]["src"] is not None else 0.0 for p in params]
        ax.barh(ypos + (k - (len(outs) - 1) / 2) * h, vals, height=h,
                color=COLORS[k % len(COLORS)], label=path_label(o))
    ax.set_yticks(ypos, [path_label(p) for p in params])
    ax.invert_yaxis()
    ax.axvline(0, color="black", lw=0.8)
    ax.set_xlabel("standardized regression coefficient")
    ax.set_title(f"Sensitivity - {tail}", fontsize=10)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))   # beside the bars
    ax.grid(axis="x", alpha=0.3)
    saved = _save(fig, path)
    plt.close(fig)
    return saved


def _shares(plt, stats, path: Path, tail: str) -> Path:
    """Variance shares (SRC^2) of the parameters and the wind error's groups, per output."""
    from lhvts.plots import path_label
    from lhvts.studies.winddisp import COMPONENTS
    outs = list(stats["sensitivity"])
    names = list(stats["parameters"]) + [f"wind.{c}" for c in COMPONENTS]
    labels = [path_label(p) for p in stats["parameters"]] + [
        f"wind profile error ({c})" for c in COMPONENTS]
    fig, ax = plt.subplots(figsize=(8, 1.2 + 0.66 * len(names)), layout="constrained")
    h = 0.8 / len(outs)
    ypos = np.arange(len(names))
    top = 1.0
    for k, o in enumerate(outs):
        sh = stats["sensitivity"][o]["shares"]
        vals = [sh.get(p) or 0.0 for p in names]
        top = max(top, *vals)
        ax.barh(ypos + (k - (len(outs) - 1) / 2) * h, vals, height=h,
                color=COLORS[k % len(COLORS)], label=path_label(o))
    ax.set_yticks(ypos, labels)
    ax.invert_yaxis()
    ax.set_xlim(0.0, 1.02 * top)     # a sampled share can exceed 1 a little
    ax.set_xlabel("share of the output's variance (SRC\u00b2, linear model)")
    ax.set_title(f"Variance shares - {tail}", fontsize=10)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.grid(axis="x", alpha=0.3)
    saved = _save(fig, path)
    plt.close(fig)
    return saved
