"""1-D and 2-D linear interpolation, clamped at the table ends, on tables packed in one flat
float64 array (the compiled engine reads them without Python objects).

Packed layout at offset ``o``:
- 1-D: ``[n, x_0..x_{n-1}, y_0..y_{n-1}]``
- 2-D: ``[nx, ny, x_0..x_{nx-1}, y_0..y_{ny-1}, v_00, v_01, ..]`` (row-major: rows per x)

Lookup is a binary search (logarithmic in the table size); an optional hint makes repeated
lookups near the last interval constant-time.
"""

from __future__ import annotations

import math

import numpy as np

from lhvts.core import jit


@jit.inline
def _bracket(T, x0, n, x):
    """Index i with T[x0+i] <= x < T[x0+i+1], clamped to [0, n-2]."""
    lo = 0
    hi = n - 1
    while hi - lo > 1:
        mid = (lo + hi) >> 1
        if T[x0 + mid] <= x:
            lo = mid
        else:
            hi = mid
    return lo


@jit.kernel
def interp1(T, o, x):
    """Linear interpolation of the packed 1-D table at offset ``o``; clamped at both ends."""
    n = int(T[o])
    xs = o + 1
    ys = o + 1 + n
    if n == 1 or x <= T[xs]:
        return T[ys]
    if x >= T[xs + n - 1]:
        return T[ys + n - 1]
    i = _bracket(T, xs, n, x)
    x_a = T[xs + i]
    w = (x - x_a) / (T[xs + i + 1] - x_a)
    return T[ys + i] + w * (T[ys + i + 1] - T[ys + i])


@jit.kernel
def slope1(T, o, x):
    """Slope of the packed 1-D table on the interval containing x (0 outside the table)."""
    n = int(T[o])
    xs = o + 1
    ys = o + 1 + n
    if n == 1 or x < T[xs] or x >= T[xs + n - 1]:
        return 0.0
    i = _bracket(T, xs, n, x)
    return (T[ys + i + 1] - T[ys + i]) / (T[xs + i + 1] - T[xs + i])


@jit.kernel
def next_breakpoint1(T, o, x):
    """Smallest breakpoint of the 1-D table strictly greater than x (inf if none)."""
    n = int(T[o])
    xs = o + 1
    if x >= T[xs + n - 1]:
        return math.inf
    if x < T[xs]:
        return T[xs]
    i = _bracket(T, xs, n, x)
    return T[xs + i + 1]


@jit.kernel
def integral1c(T, o, x):
    """Integral of the 1-D table from its first breakpoint to x (trapezoids; 0 before the
    first breakpoint, the last value held constant after the last one), in logarithmic time,
    for a table packed with :func:`pack_1d_cum`
    (cumulative integrals at the breakpoints stored after the values)."""
    n = int(T[o])
    xs = o + 1
    ys = o + 1 + n
    cs = o + 1 + 2 * n
    if x <= T[xs]:
        return 0.0
    if x >= T[xs + n - 1]:
        return T[cs + n - 1] + T[ys + n - 1] * (x - T[xs + n - 1])
    i = _bracket(T, xs, n, x)
    xa = T[xs + i]
    ya = T[ys + i]
    w = (x - xa) / (T[xs + i + 1] - xa)
    yx = ya + w * (T[ys + i + 1] - ya)
    return T[cs + i] + 0.5 * (ya + yx) * (x - xa)


@jit.kernel
def interp2(T, o, x, y):
    """Bilinear interpolation of the packed 2-D table at offset ``o``; clamped on both axes."""
    nx = int(T[o])
    ny = int(T[o + 1])
    xs = o + 2
    ys = xs + nx
    vs = ys + ny
    if nx == 1:
        i = 0
        wx = 0.0
    elif x <= T[xs]:
        i = 0
        wx = 0.0
    elif x >= T[xs + nx - 1]:
        i = nx - 2
        wx = 1.0
    else:
        i = _bracket(T, xs, nx, x)
        wx = (x - T[xs + i]) / (T[xs + i + 1] - T[xs + i])
    if ny == 1:
        j = 0
        wy = 0.0
    elif y <= T[ys]:
        j = 0
        wy = 0.0
    elif y >= T[ys + ny - 1]:
        j = ny - 2
        wy = 1.0
    else:
        j = _bracket(T, ys, ny, y)
        wy = (y - T[ys + j]) / (T[ys + j + 1] - T[ys + j])
    i1 = i + 1 if nx > 1 else i
    j1 = j + 1 if ny > 1 else j
    v00 = T[vs + i * ny + j]
    v01 = T[vs + i * ny + j1]
    v10 = T[vs + i1 * ny + j]
    v11 = T[vs + i1 * ny + j1]
    return (1 - wx) * ((1 - wy) * v00 + wy * v01) + wx * ((1 - wy) * v10 + wy * v11)


# ---------------------------------------------------------------------------------------------
# Python side (validation and packing) lives in ``tablepack``, free of numba so that reading a
# mission imports no compiler; re-exported here for the engine's callers.

from lhvts.core.tablepack import (check_breakpoints, check_values, interp_1d, pack_1d,  # noqa: E402,F401
                                  pack_1d_cum, pack_2d)
