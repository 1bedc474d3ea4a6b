"""Parameter sweeps: one flight per value of one parameter path, all in one batch call.

``parse_values("84:86:1")`` gives the grid (STOP included when it lands on the grid within
rounding), ``sweep(mission, path, values)`` flies it and returns one row of summary quantities
per value, ``plot_sweep`` draws apogee, range and re-entry max q against the parameter.
"""

from __future__ import annotations

import math
import time

import numpy as np

from lhvts.errors import InputError
from lhvts.flight import resolve_compiled
from lhvts.studies.batch import (compile_mission, ensure_batch_compiled, flat_keys,
                                 nominal_value, run_batch)

MAX_VALUES = 10000

# The main quantities: (summary key, table header, factor from SI to the table's unit, format)
TABLE = (
    ("apogee.altitude_m", "apogee_km", 1e-3, "{:.3f}"),
    ("impact.downrange_m", "range_km", 1e-3, "{:.3f}"),
    ("max_dynamic_pressure_descent.value_Pa", "max_q_descent_kPa", 1e-3, "{:.2f}"),
    ("max_mach_descent.value", "max_mach_descent", 1.0, "{:.4f}"),
    ("window.descent.altitude_top_m", "window_top_km", 1e-3, "{:.3f}"),
    ("window.descent.altitude_bottom_m", "window_bottom_km", 1e-3, "{:.3f}"),
)


def parse_values(text: str) -> np.ndarray:
    """``START:STOP:STEP`` -> the values START, START+STEP, ... up to STOP (inclusive when STOP
    is on the grid within rounding). STEP > 0, or < 0 with START > STOP; START == STOP gives one
    value. At most MAX_VALUES values. Values are rounded to 12 significant digits (unless that
    would merge two of them) so that 0.1-steps print, and reproduce with ``--set``, as written."""
    key = "--values"
    parts = str(text).split(":")
    if len(parts) != 3:
        raise InputError(f"expected START:STOP:STEP (three numbers separated by ':'), got {text!r}",
                         key=key)
    nums = []
    for name, p in zip(("START", "STOP", "STEP"), parts):
        try:
            v = float(p)
        except ValueError:
            raise InputError(f"{name} is not a number: {p.strip()!r} (in {text!r})", key=key) from None
        if not math.isfinite(v):
            raise InputError(f"{name} must be a finite number, got {p.strip()!r}", key=key)
        nums.append(v)
    start, stop, step = nums
    if step == 0.0:
        raise InputError(f"STEP must not be zero (in {text!r})", key=key)
    span = stop - start
    if span != 0.0 and (span > 0) != (step > 0):
        raise InputError(f"STEP {step:g} goes away from STOP: use STEP > 0 when START < STOP and "
                         f"STEP < 0 when START > STOP (in {text!r})", key=key)
    ratio = span / step
    if not math.isfinite(ratio) or ratio > MAX_VALUES:
        raise InputError(f"too many values (at most {MAX_VALUES}) in {text!r}", key=key)
    on_grid = abs(ratio - round(ratio)) <= 1e-9 * max(1.0, abs(ratio))
    n = (int(round(ratio)) if on_grid else int(math.floor(ratio))) + 1
    if n > MAX_VALUES:
        raise InputError(f"{n} values; at most {MAX_VALUES} (in {text!r})", key=key)
    vals = start + step * np.arange(n)
    if on_grid:
        vals[-1] = stop
    rounded = np.array([float(f"{v:.12g}") for v in vals])
    return rounded if np.unique(rounded).size == n else vals


def _check_path(c, path: str) -> None:
    """A path the mission ignores (its selector does not select it: ``environment.g0_mps2``
    without gravity = "constant") is bad input: the sweep would fly identical rows. Values the
    mission file's rules refuse (a negative mass) are not: their rows are failed flights with
    the reason (``studies.batch.invalid_reasons``)."""
    from lhvts.input import check_path_used
    check_path_used(c.mission.raw, path, file=c.mission.source)


def sweep(mission, path: str, values, threads: int | None = None) -> dict:
    """Fly one flight per value of the parameter ``path`` (one batch call).

    Returns ``{"param", "mission", "values", "results", "evaluations", "engine_s", "method"}``
    (``method``: the integrator flown, the mission's own); each
    result has ``value``, ``ok``, ``failure`` (the reason, or None) and every flat summary
    quantity (``studies.batch.FLAT``, None where it does not occur; the window's quantities only
    when the mission has a [window]; with requirements in it, each row's verdict and margins,
    ``studies.mcwindow.requirement_entries``)."""
    from lhvts.studies.mcwindow import requirement_entries
    c = resolve_compiled(mission)
    path = str(path).strip()
    _check_path(c, path)        # a path its selector ignores (names the selector)
    nominal_value(c, path)      # InputError (did-you-mean) for an unknown or non-numeric path
    vals = np.asarray(values, dtype=float).ravel()
    if vals.size == 0:
        raise InputError("no values to sweep", key="--values")
    ensure_batch_compiled()
    t0 = time.perf_counter()
    r = run_batch(c, {path: vals}, threads=threads)
    engine_s = time.perf_counter() - t0
    has_window = c.mission.window is not None
    keys = [k for k in flat_keys(c) if has_window or not k.startswith("window.")]
    cols = {k: r.column(k) for k in keys}
    reasons = dict(r.failure_reasons())
    results = []
    for i, v in enumerate(vals):
        row = {"value": float(v), "ok": bool(r.ok[i]), "failure": reasons.get(i)}
        for k in keys:
            x = float(cols[k][i])
            row[k] = x if math.isfinite(x) else None
        row.update(requirement_entries(c, r.S[i], bool(r.ok[i]), path, float(v)))
        results.append(row)
    return {"param": path, "mission": c.mission.name, "values": [float(v) for v in vals],
            "results": results, "evaluations": int(vals.size), "engine_s": engine_s,
            "method": c.mission.integrator.method}


def table_rows(result: dict) -> tuple[list[str], list[list[str]]]:
    """Header and text cells of the main quantities, one row per value."""
    has_window = any(k.startswith("window.") for k in (result["results"][0] if result["results"] else {}))
    cols = [t for t in TABLE if has_window or not t[0].startswith("window.")]
    header = [result["param"]] + [h for _, h, _, _ in cols]
    rows = []
    for row in result["results"]:
        cells = [f"{row['value']:.12g}"]
        for k, _, scale, fmt in cols:
            x = row.get(k)
            cells.append("-" if x is None else fmt.format(x * scale))
        if not row["ok"]:
            cells.append(f"failed: {row['failure']}")
        rows.append(cells)
    return header, rows


def write_csv(result: dict, path) -> None:
    import csv
    keys = list(result["results"][0]) if result["results"] else ["value"]
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow([result["param"] if k == "value" else k for k in keys])
        for row in result["results"]:
            w.writerow(["" if row[k] is None else row[k] for k in keys])


def plot_sweep(result: dict, path) -> None:
    """Apogee, range and re-entry max q against the parameter (PNG)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    x = np.array(result["values"])

    def col(key, scale):
        return np.array([np.nan if r.get(key) is None else r[key] * scale for r in result["results"]])

    panels = (("apogee.altitude_m", 1e-3, "apogee [km]"),
              ("impact.downrange_m", 1e-3, "range [km]"),
              ("max_dynamic_pressure_descent.value_Pa", 1e-3, "max q on re-entry [kPa]"))
    fig, axes = plt.subplots(len(panels), 1, sharex=True, figsize=(7.0, 7.5))
    marker = "o" if x.size <= 40 else None
    for ax, (key, scale, label) in zip(axes, panels):
        ax.plot(x, col(key, scale), marker=marker, markersize=4)
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    ok = np.array([r["ok"] for r in result["results"]])
    if (~ok).any():
        for ax in axes:
            for xv in x[~ok]:
                ax.axvline(xv, color="red", alpha=0.3, linewidth=0.8)
        axes[0].text(0.01, 0.95, "red: failed flights", transform=axes[0].transAxes,
                     va="top", color="red", fontsize=8)
    from lhvts.plots import path_label
    axes[-1].set_xlabel(path_label(result["param"]))
    axes[0].set_title(f"{result['mission']}: sweep of {path_label(result['param'])}")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
