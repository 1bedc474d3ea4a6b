"""The numba options of the compiled engine, written once: every kernel function is decorated
with one of the decorators below (the seam where another target, a GPU back end for example,
would be plugged in).

- ``kernel``: a compiled function that allocates nothing (no numba runtime), with numpy's error
  model (a division by zero gives inf or NaN, never an exception: the engine checks finiteness
  itself) and numba's on-disk cache;
- ``inline``: the same, inlined into its callers (the small accessors and physics formulas of
  the right-hand side);
- ``allocating``: a compiled function that allocates arrays (the work arrays, the flight's
  outputs), so it needs numba's runtime;
- ``parallel``: an allocating function whose ``prange`` loops run on numba's threads (the batch
  of flights of a study).
"""

from __future__ import annotations

from numba import njit

_BASE = {"cache": True, "error_model": "numpy"}

kernel = njit(**_BASE, _nrt=False)
inline = njit(**_BASE, inline="always", _nrt=False)
allocating = njit(**_BASE)
parallel = njit(**_BASE, parallel=True)
