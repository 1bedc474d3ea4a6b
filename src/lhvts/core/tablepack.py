"""Tables on the Python side: validation of breakpoints and values, and packing into the flat
``T`` array that the kernels' ``tables`` functions read (layout: ``[n, x..., y...]`` for a 1-D
table, ``[nx, ny, x..., y..., v...]`` for a 2-D one). No numba here: the input layer imports it
to validate a mission without loading the compiler."""

from __future__ import annotations

import numpy as np

from lhvts.errors import InputError



def check_breakpoints(values, *, key: str, file: str | None = None, min_points: int = 1) -> np.ndarray:
    """Breakpoints must be finite and strictly increasing; raises InputError naming the key."""
    try:
        arr = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise InputError("breakpoints must be a list of numbers", file=file, key=key) from None
    if arr.ndim != 1:
        raise InputError("breakpoints must be a flat list of numbers", file=file, key=key)
    if arr.size < min_points:
        raise InputError(f"needs at least {min_points} breakpoint(s), got {arr.size}", file=file, key=key)
    if not np.all(np.isfinite(arr)):
        raise InputError("breakpoints must be finite (no NaN or inf)", file=file, key=key)
    if arr.size > 1:
        bad = np.nonzero(np.diff(arr) <= 0)[0]
        if bad.size:
            i = int(bad[0])
            raise InputError(
                f"breakpoints must be strictly increasing: element {i + 1} ({arr[i + 1]:g}) "
                f"does not exceed element {i} ({arr[i]:g})", file=file, key=key)
    return arr


def check_values(values, shape, *, key: str, file: str | None = None) -> np.ndarray:
    """Table values must be finite numbers of the given shape."""
    try:
        arr = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise InputError("values must be numbers (a list, or a list of rows for a 2-D table)",
                         file=file, key=key) from None
    if arr.shape != tuple(shape):
        raise InputError(f"values have shape {arr.shape}, expected {tuple(shape)} to match the breakpoints",
                         file=file, key=key)
    if not np.all(np.isfinite(arr)):
        raise InputError("values must be finite (no NaN or inf)", file=file, key=key)
    return arr


def pack_1d(x, y) -> np.ndarray:
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    return np.concatenate(([float(x.size)], x, y))


def pack_1d_cum(x, y) -> np.ndarray:
    """A 1-D table followed by its cumulative trapezoid integral at each breakpoint."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    cum = np.concatenate(([0.0], np.cumsum(0.5 * (y[1:] + y[:-1]) * np.diff(x))))
    return np.concatenate(([float(x.size)], x, y, cum))


def pack_2d(x, y, v) -> np.ndarray:
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    v = np.asarray(v, dtype=float).reshape(x.size, y.size)
    return np.concatenate(([float(x.size), float(y.size)], x, y, v.ravel()))


def interp_1d(x_table, y_table, x):
    """Vectorised clamped linear interpolation (Python side; same rule as :func:`interp1`)."""
    return np.interp(x, np.asarray(x_table, float), np.asarray(y_table, float))


def pack_nd(axes, values) -> tuple[np.ndarray, tuple[str, ...]]:
    """An n-D table (1 to 3 axes) with named axes: ``axes`` maps each axis' name to its
    breakpoints, in order; ``values`` has one dimension per axis (the last axis fastest in the
    packing). Returns (the packed array, the axes' names in packing order: ``interpn``'s
    argument order)."""
    names = tuple(axes)
    if not 1 <= len(names) <= 3:
        raise ValueError(f"an n-D table has 1 to 3 axes, got {len(names)}")
    grids = [np.asarray(axes[n], dtype=float) for n in names]
    v = np.asarray(values, dtype=float).reshape([g.size for g in grids])
    head = [float(len(names))] + [float(g.size) for g in grids]
    return np.concatenate([np.array(head)] + grids + [v.ravel()]), names
