"""The batch path shared by every study: one compiled mission, many parameter sets, one call of
the parallel kernel (numba ``prange`` over whole flights).

A study names parameters by the paths of mission-format.md. Paths that live in the engine's
parameter vector (``Compiled.paths``: masses, scales, elevation, delays, pitch rates ...) are
varied in place; any other numeric path (a table value, say) is varied by re-validating and
re-compiling the mission for that flight (slower, same result).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lhvts.core import layout as L
from lhvts.core.compile import Compiled, compile_mission
from lhvts.errors import InputError
from lhvts.trajectory import summary_dict

# Flat summary quantities (dotted paths into the JSON summary) and their index in the engine's
# summary vector.
FLAT = dict(L.SUMMARY_KEYS)


@dataclass(frozen=True)
class BatchResult:
    status: np.ndarray          # per flight: 0 ok, else layout.ST_* (the flight failed)
    S: np.ndarray               # per flight: the engine's summary vector
    compiled: Compiled

    @property
    def ok(self) -> np.ndarray:
        return self.status == L.ST_OK

    def column(self, key: str) -> np.ndarray:
        """A flat summary quantity for every flight (NaN where it does not occur or the flight
        failed)."""
        idx = FLAT.get(key)
        if idx is None:
            import difflib
            near = difflib.get_close_matches(key, FLAT, n=1)
            raise InputError(f"unknown summary quantity{'; did you mean ' + repr(near[0]) + '?' if near else ''}",
                             key=key)
        out = np.array(self.S[:, idx], dtype=float)
        out[~self.ok] = np.nan
        return out

    def columns(self) -> dict[str, np.ndarray]:
        return {k: self.column(k) for k in FLAT}

    def failure_reasons(self) -> list[tuple[int, str]]:
        return [(int(i), L.STATUS_TEXT.get(int(self.status[i]), str(int(self.status[i]))))
                for i in np.nonzero(~self.ok)[0]]

    def summary(self, i: int) -> dict:
        m = self.compiled.mission
        return summary_dict(m.name, self.S[i], self.compiled.stage_names, m.window is not None,
                            None, m.integrator.method)


def parameter_matrix(c: Compiled, values: dict[str, np.ndarray], n: int | None = None) -> np.ndarray:
    """An (n, len(P)) matrix: the mission's P with the given paths set per flight. Every path
    must be one the engine varies in place (``Compiled.paths``)."""
    if n is None:
        n = len(next(iter(values.values()))) if values else 1
    Pm = np.tile(c.P, (n, 1))
    for path, v in values.items():
        idx = c.paths.get(path)
        if idx is None:
            raise InputError("not a parameter the batch kernel can vary", key=path)
        Pm[:, idx] = np.asarray(v, dtype=float)
    return Pm


def ensure_batch_compiled() -> None:
    from numba import types

    from lhvts.core.integrate import fly_batch
    if not fly_batch.signatures:
        fly_batch.compile((types.float64[:, ::1], types.int64[::1], types.float64[::1]))


def run_matrix(c: Compiled, Pm: np.ndarray, threads: int | None = None) -> BatchResult:
    """Fly every row of Pm with the parallel kernel (numba threads; default: all cores)."""
    import numba

    from lhvts.core.integrate import fly_batch
    ensure_batch_compiled()
    if threads is not None:
        numba.set_num_threads(max(1, min(int(threads), numba.config.NUMBA_NUM_THREADS)))
    status, S = fly_batch(np.ascontiguousarray(Pm), c.I, c.T)
    return BatchResult(status, S, c)


def run_batch(mission, values: dict[str, np.ndarray], threads: int | None = None) -> BatchResult:
    """Fly one flight per entry of ``values`` (path -> array, all the same length). Paths the
    kernel cannot vary in place fall back to one compile per flight."""
    c = mission if isinstance(mission, Compiled) else compile_mission(mission)
    fast = {k: v for k, v in values.items() if k in c.paths}
    slow = {k: v for k, v in values.items() if k not in c.paths}
    n = len(next(iter(values.values()))) if values else 1
    if not slow:
        return run_matrix(c, parameter_matrix(c, fast, n), threads)
    from lhvts.core.integrate import fly
    from lhvts.io.mission import mission_from_dict, set_path
    from pathlib import Path
    m = c.mission
    status = np.empty(n, dtype=np.int64)
    S = np.empty((n, L.NY_G + len(c.stage_names) * L.B_N))
    for i in range(n):
        raw = m.raw
        for k, v in slow.items():
            raw = set_path(raw, k, float(v[i]), file=m.source)
        ci = compile_mission(mission_from_dict(raw, source=m.source,
                                               base_dir=Path(m.source).parent if m.source else None))
        P = ci.P.copy()
        for k, v in fast.items():
            P[ci.paths[k]] = float(v[i])
        st, Si, _, _, _ = fly(P, ci.I, ci.T, False)
        status[i] = st
        S[i] = Si
    return BatchResult(status, S, c)


def nominal_value(c: Compiled, path: str) -> float:
    """The mission's value of a parameter path."""
    if path in c.paths:
        return float(c.P[c.paths[path]])
    from lhvts.io.mission import get_path
    v = get_path(c.mission.raw, path, file=c.mission.source)
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise InputError("not a numeric parameter", file=c.mission.source, key=path)
    return float(v)
