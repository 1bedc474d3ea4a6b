"""Linear interpolation, clamped at the table ends, on tables packed in one flat float64 array
(the compiled engine reads them without Python objects). The engine reads a packed table only
through this module: the lookups and the accessors below (a table's size, breakpoints, values),
so that the packing is written down once.

Packed layout at offset ``o``:
- 1-D: ``[n, x_0..x_{n-1}, y_0..y_{n-1}]`` (``pack_1d``); with ``pack_1d_cum`` followed by the
  cumulative trapezoid integral at each breakpoint ``c_0..c_{n-1}``
- 2-D: ``[nx, ny, x_0..x_{nx-1}, y_0..y_{ny-1}, v_00, v_01, ..]`` (row-major: rows per x)
- n-D (``pack_nd``, named axes): ``[d, n_0..n_{d-1}, axis 0's breakpoints, .., axis d-1's,
  values row-major (the last axis fastest)]``; the axes' names stay on the Python side
  (``pack_nd`` returns them in packing order, the order ``interpn``'s arguments follow)

Lookup is a binary search (logarithmic in the table size).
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


# ---- accessors of a packed 1-D table (inline: an index computation each)

@jit.inline
def size1(T, o):
    """Number of points of the packed 1-D table at ``o``."""
    return int(T[o])


@jit.inline
def x1(T, o, i):
    """Breakpoint i of the packed 1-D table at ``o``."""
    return T[o + 1 + i]


@jit.inline
def y1(T, o, i):
    """Value i of the packed 1-D table at ``o``."""
    return T[o + 1 + int(T[o]) + i]


@jit.inline
def cum1(T, o, i):
    """Cumulative integral at breakpoint i of a table packed by ``pack_1d_cum``."""
    return T[o + 1 + 2 * int(T[o]) + i]


@jit.inline
def first_x1(T, o):
    """First breakpoint of the packed 1-D table at ``o``."""
    return T[o + 1]


@jit.inline
def last_x1(T, o):
    """Last breakpoint of the packed 1-D table at ``o``."""
    return T[o + int(T[o])]


@jit.inline
def total1c(T, o):
    """Integral over the whole table packed by ``pack_1d_cum`` (its last cumulative value)."""
    return T[o + 3 * int(T[o])]


@jit.inline
def first_x2(T, o, axis):
    """First breakpoint of axis 0 (x) or 1 (y) of the packed 2-D table at ``o``."""
    return T[o + 2] if axis == 0 else T[o + 2 + int(T[o])]


@jit.inline
def last_x2(T, o, axis):
    """Last breakpoint of axis 0 (x) or 1 (y) of the packed 2-D table at ``o``."""
    nx = int(T[o])
    return T[o + 1 + nx] if axis == 0 else T[o + 1 + nx + int(T[o + 1])]


@jit.inline
def record_count(T, o):
    """Number of records of a packed record list ``[n, r_0 fields.., r_1 fields..]`` (-1 offset:
    none)."""
    return int(T[o]) if o >= 0 else 0


@jit.inline
def record_field(T, o, j, width, f):
    """Field f of record j of a packed record list of ``width`` fields per record."""
    return T[o + 1 + width * j + f]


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


MAX_DIMS = 3        # interpn's axes at most


@jit.inline
def _cell(T, ax, n, x):
    """(i, w) of x on the breakpoints T[ax .. ax + n - 1]: the interval and the weight of its
    upper end, clamped at both ends."""
    if n == 1 or x <= T[ax]:
        return 0, 0.0
    if x >= T[ax + n - 1]:
        return n - 2, 1.0
    j = _bracket(T, ax, n, x)
    return j, (x - T[ax + j]) / (T[ax + j + 1] - T[ax + j])


@jit.inline
def ndims(T, o):
    """Number of axes of the packed n-D table at ``o``."""
    return int(T[o])


@jit.kernel
def axis_x(T, o, axis, i):
    """Breakpoint i of axis ``axis`` of the packed n-D table at ``o``."""
    base = o + 1 + int(T[o])
    for a in range(axis):
        base += int(T[o + 1 + a])
    return T[base + i]


@jit.kernel
def interpn(T, o, x0, x1_, x2):
    """Multilinear interpolation of the packed n-D table at ``o`` (1 to MAX_DIMS axes, clamped
    on each) at (x0, .., x_{d-1}) in the order of its axes; arguments past its d are ignored."""
    d = int(T[o])
    n0 = int(T[o + 1])
    n1 = int(T[o + 2]) if d > 1 else 1
    n2 = int(T[o + 3]) if d > 2 else 1
    a0 = o + 1 + d
    a1 = a0 + n0
    a2 = a1 + (n1 if d > 1 else 0)
    vals = a2 + (n2 if d > 2 else 0)
    i0, w0 = _cell(T, a0, n0, x0)
    i1, w1 = _cell(T, a1, n1, x1_) if d > 1 else (0, 0.0)
    i2, w2 = _cell(T, a2, n2, x2) if d > 2 else (0, 0.0)
    base = vals + (i0 * n1 + i1) * n2 + i2
    acc = 0.0
    for c in range(8):                        # the corners of the cell (weight 0: skipped)
        wc = (w0 if c & 1 else 1.0 - w0) * (w1 if c & 2 else 1.0 - w1) * (w2 if c & 4 else 1.0 - w2)
        if wc != 0.0:
            acc += wc * T[base + (n1 * n2 if c & 1 else 0) + (n2 if c & 2 else 0) + (c >> 2)]
    return acc


# ---------------------------------------------------------------------------------------------
# Python side (validation and packing) lives in ``tablepack``, free of numba so that reading a
# mission imports no compiler; re-exported here for the engine's callers.

from lhvts.core.tablepack import (check_breakpoints, check_values, interp_1d, pack_1d,  # noqa: E402,F401
                                  pack_1d_cum, pack_2d, pack_nd)
