"""Payload sizing: the heaviest payload (the last stage's inert mass) for which the vehicle still
reaches a Mach number when it descends through an altitude on re-entry.

The function whose root is sought is f(m) = M(m) - mach, where M(m) is the Mach number when the
flight of payload m descends through ``altitude_m`` (the summary's
``window.mach_at_altitude_max`` with ``window.altitude_max_m`` set to ``altitude_m``; the
engine interpolates it linearly between the samples of the mission's own integrator, so the
answer is the physics of ``lhvts run``). A flight that does not descend through that altitude
(apogee below it, still up at ``max_time_s``, or failed) does not reach it.

The search flies batches of payloads through the parallel kernel (``studies.batch``):

1. one batch on a grid from 10 kg to 3x the nominal payload (extended upward while every payload
   reaches the target); the heaviest change from reaching to not reaching brackets the answer;
2. batched inverse interpolation: each batch flies a few payloads placed around the root that a
   quadratic (else linear) interpolation of the known points predicts, spread over twice the
   difference of the two predictions, and keeps the tightest bracket; where the heavy end of the
   bracket has no Mach value (never descends through the altitude), the bracket is split evenly.

It stops when the bracket is narrower than ``tol_kg``; the answer is the bracket's reaching end,
so the Mach number reported at it is never below the target.

Fixed-step RK4 at 0.01 s costs ~0.04 s a flight; the adaptive integrator flies the same physics
20-40x cheaper to ~0.005 kg of the RK4 answer (vsb30-v07). So for an RK4 mission, steps 1-2 are
first flown adaptively (the *scout*); its root only places the RK4 flights: a batch of RK4
payloads around it (widened x4 until it brackets), then step 2 with RK4, using the scout's
curvature to bound the linear interpolation's error. The final bracket is always made of flights
of the mission's own integrator; without a scout bracket the whole search is flown with it.
On vsb30-v07 (2 threads): 20 adaptive + 4 RK4 flights, about 0.15 s of engine time, against
20 RK4 flights and 0.5 s without the scout.
"""

from __future__ import annotations

import math
import time

import numpy as np

from lhvts.errors import InputError
from lhvts.flight import resolve_compiled
from lhvts.studies.batch import compile_mission, ensure_batch_compiled, nominal_value, run_batch

MACH_AT = "window.mach_at_altitude_max"
MAX_BATCHES = 80        # refinement batches; bisection alone needs ~log2(width / tol) of them
MAX_EXTENSIONS = 4      # upward extensions of the initial grid (x3 each)


def _threads(threads: int | None) -> int:
    import numba
    if threads is not None:
        return max(1, min(int(threads), numba.config.NUMBA_NUM_THREADS))
    return int(numba.get_num_threads())


class _Evaluator:
    """Flies payload masses in batches and remembers every (mass, Mach at altitude)."""

    def __init__(self, c, path: str, altitude_m: float, threads: int | None, record=None,
                 label: str = ""):
        self.c, self.path, self.altitude_m, self.threads = c, path, altitude_m, threads
        self.record, self.label = record, label
        self.masses: list[float] = []
        self.mach: list[float] = []
        self.engine_s = 0.0
        self.batches = 0

    def __call__(self, masses) -> np.ndarray:
        m = np.asarray(masses, dtype=float)
        t0 = time.perf_counter()
        r = run_batch(self.c, {self.path: m, "window.altitude_max_m": np.full(m.size, self.altitude_m)},
                      threads=self.threads)
        self.engine_s += time.perf_counter() - t0
        self.batches += 1
        if r.invalid:       # the search must not fly (or count) a payload the rules refuse
            i, why = min(r.invalid.items())
            raise InputError(f"payload sizing reached an invalid flight ({why})", key=self.path)
        if self.record is not None:
            self.record.append((self.label, m.copy(), r))
        mach = r.column(MACH_AT)
        self.masses.extend(m.tolist())
        self.mach.extend(mach.tolist())
        return mach

    def points(self) -> tuple[np.ndarray, np.ndarray]:
        m = np.array(self.masses)
        order = np.argsort(m, kind="stable")
        return m[order], np.array(self.mach)[order]


def _heaviest_transition(m: np.ndarray, f: np.ndarray) -> int | None:
    """Index i of the heaviest reaching point followed by a non-reaching one, or None."""
    reach = np.isfinite(f) & (f >= 0.0)
    idx = np.nonzero(reach[:-1] & ~reach[1:])[0]
    return int(idx[-1]) if idx.size else None


def _interpolated_root(m: np.ndarray, f: np.ndarray, i: int,
                       curvature: float | None = None) -> tuple[float, float]:
    """Root in (m[i], m[i+1]) (f[i] >= 0 > f[i+1], both finite): the quadratic interpolation
    through the bracket and its nearest finite neighbour when it gives one inside the bracket,
    else the linear one; and an error estimate: their difference, else the linear
    interpolation's error bound |f''/f'| (b - a)^2 / 8 from a known ``curvature`` |f''/f'|,
    else a quarter bracket."""
    a, b, fa, fb = m[i], m[i + 1], f[i], f[i + 1]
    x_lin = a - fa * (b - a) / (fb - fa)
    cand = [j for j in (i - 1, i + 2) if 0 <= j < m.size and math.isfinite(f[j])]
    best = None
    for j in cand:
        xs, fs = np.array([a, b, m[j]]), np.array([fa, fb, f[j]])
        # f as a quadratic in x, in shifted coordinates for conditioning
        x0, sc = a, (b - a)
        with np.errstate(all="ignore"):
            coef = np.polyfit((xs - x0) / sc, fs, 2)
            roots = np.roots(coef)
        for r in roots:
            if abs(r.imag) < 1e-12 and 0.0 < r.real < 1.0:
                x = x0 + sc * r.real
                if best is None or abs(x - x_lin) < abs(best - x_lin):
                    best = x
        if best is not None:
            break
    if best is None:
        if curvature is not None:
            return x_lin, min(0.25 * (b - a), 4.0 * curvature * (b - a) ** 2 / 8.0)
        return x_lin, 0.25 * (b - a)
    return best, abs(best - x_lin)


def _curvature(ev: "_Evaluator", mach: float, a: float, b: float) -> float | None:
    """|f''/f'| near the bracket [a, b] from a quadratic through the nearest finite points."""
    m, f = ev.points()
    ok = np.isfinite(f)
    m, f = m[ok], f[ok] - mach
    if m.size < 3:
        return None
    x = 0.5 * (a + b)
    near = np.argsort(np.abs(m - x))[:3]
    xs, fs = m[near], f[near]
    sc = max(np.ptp(xs), 1e-12)
    with np.errstate(all="ignore"):
        c2, c1, _ = np.polyfit((xs - x) / sc, fs, 2)
    if not (np.isfinite(c2) and np.isfinite(c1)) or c1 == 0.0:
        return None
    return abs(2.0 * c2 / sc ** 2) / abs(c1 / sc)


def _candidates(a: float, b: float, x: float, d: float, k: int) -> np.ndarray:
    """k masses spread over [x - d, x + d], kept strictly inside (a, b)."""
    lo, hi = max(x - d, a), min(x + d, b)
    if k == 1 or hi - lo <= 0.0:
        pts = np.array([x])
    else:
        pts = np.linspace(lo, hi, k)
    margin = 1e-9 * max(abs(a), abs(b), 1.0)
    pts = pts[(pts > a + margin) & (pts < b - margin)]
    if pts.size == 0:
        pts = np.array([0.5 * (a + b)])
    return np.unique(pts)


def _bracket(ev: _Evaluator, mach: float, lo: float, hi: float, n0: int) -> tuple[float, float]:
    """Grid phase: one batch on [lo, hi], extended upward (x3) while every payload reaches."""
    ev(np.linspace(lo, hi, n0))
    for _ in range(MAX_EXTENSIONS):
        m, f = ev.points()
        f = f - mach
        if _heaviest_transition(m, f) is not None or not (np.isfinite(f[-1]) and f[-1] >= 0.0):
            break
        new_hi = 3.0 * hi
        ev(np.linspace(hi, new_hi, n0 + 1)[1:])
        hi = new_hi
    m, f = ev.points()
    f = f - mach
    i = _heaviest_transition(m, f)
    where = f"Mach {mach:g} at {ev.altitude_m:g} m on re-entry"
    if i is None:
        if np.isfinite(f[-1]) and f[-1] >= 0.0:
            raise InputError(f"every payload between {lo:g} and {hi:g} kg reaches {where}; "
                             f"no upper limit found", key=ev.path)
        best = np.nanmax(f + mach) if np.isfinite(f).any() else float("nan")
        seen = (f"; the highest Mach there is {best:.4g}" if math.isfinite(best)
                else "; none of them descends through that altitude")
        raise InputError(f"no payload between {lo:g} and {hi:g} kg reaches {where}{seen}",
                         key=ev.path)
    return float(m[i]), float(m[i + 1])


def _transition_in(ev: _Evaluator, mach: float, a: float, b: float):
    """(points, f, index of the heaviest transition) among the points in [a, b]."""
    m, f = ev.points()
    f = f - mach
    inside = (m >= a) & (m <= b)
    mi = np.nonzero(inside)[0]
    j = _heaviest_transition(m[inside], f[inside])
    return m, f, int(mi[j])


def _refine(ev: _Evaluator, mach: float, a: float, b: float, k: int, tol_kg: float,
            curvature: float | None = None):
    """Shrink the bracket [a, b] (a reaches, b does not) below tol_kg; k masses per batch."""
    for _ in range(MAX_BATCHES):
        if b - a <= tol_kg:
            return a, b
        m, f, ia = _transition_in(ev, mach, a, b)
        if np.isfinite(f[ia + 1]):
            x, err = _interpolated_root(m, f, ia, curvature)
            pts = _candidates(a, b, x, max(2.0 * err, 0.45 * tol_kg), k)
        else:   # the heavy end never descends through the altitude: split the bracket evenly
            pts = a + (b - a) * np.arange(1, k + 1) / (k + 1)
        ev(pts)
        m, f, ia = _transition_in(ev, mach, a, b)
        a, b = float(m[ia]), float(m[ia + 1])
    if b - a <= tol_kg:
        return a, b
    raise InputError(f"payload sizing did not converge to {tol_kg:g} kg within {MAX_BATCHES} "
                     f"batches (bracket {a:.6g} .. {b:.6g} kg)", key=ev.path)


def _probe(ev: _Evaluator, mach: float, x: float, d: float, k: int):
    """A bracket near x: k masses over x +- d, then further out (x4 each batch) on the side the
    transition must be; None if none is found."""
    pts = x + d * np.linspace(-1.0, 1.0, max(k, 2))
    ev(pts[pts > 0.0])
    for _ in range(6):
        m, f = ev.points()
        f = f - mach
        i = _heaviest_transition(m, f)
        if i is not None:
            return float(m[i]), float(m[i + 1])
        reach = np.isfinite(f) & (f >= 0.0)
        if reach.all():
            pts = m[-1] + d * 4.0 ** np.arange(1, k + 1)
        elif not reach.any():
            pts = m[0] - d * 4.0 ** np.arange(1, k + 1)
            pts = pts[pts > 0.0]
        else:
            return None
        if pts.size == 0:
            return None
        ev(pts)
        d *= 4.0 ** k
    return None


def _scout_mission(c):
    """The mission flown with the adaptive integrator (it only places the RK4 flights), or
    None when the mission does not fly RK4."""
    import dataclasses
    m = c.mission
    if m.integrator.method != "rk4":
        return None
    return compile_mission(dataclasses.replace(
        m, integrator=dataclasses.replace(m.integrator, method="adaptive")))


def size_payload(mission, mach: float, altitude_m: float, threads: int | None = None,
                 tol_kg: float = 0.01, scout: bool = True, record: list | None = None) -> dict:
    """The heaviest payload reaching ``mach`` when descending through ``altitude_m``.

    ``mission``: a Mission, a compiled mission, a mission file or a built-in name. Returns
    ``max_payload_kg``, ``mach_at_altitude`` (at that payload), ``altitude_m``, ``mach``,
    ``evaluations`` (flights flown), ``engine_s`` (summed wall time of the batch calls),
    ``batches``, ``bracket_kg`` (the final bracket: reaching, not reaching),
    ``payload_path`` and ``scout_evaluations``. InputError when no payload in the searched
    range reaches the target or every payload does.

    With ``scout`` (default) and a fixed-step RK4 mission, the grid and the refinement are
    first flown with the adaptive integrator (20-40x cheaper here), which only places the RK4
    flights: the answer is still a bracket of RK4 flights (the mission's integrator) narrower
    than ``tol_kg`` around the root. Whenever the scout gives no bracket, the whole search is
    flown with RK4.

    ``record``: a list that gets one ``(integrator, masses, BatchResult)`` per batch flown, in
    order (integrator: "adaptive scout" or the mission's method).
    """
    mach = float(mach)
    altitude_m = float(altitude_m)
    if not math.isfinite(mach) or mach <= 0.0:
        raise InputError(f"must be a finite Mach number > 0, got {mach}", key="--mach")
    if not math.isfinite(altitude_m):
        raise InputError(f"must be a finite altitude in metres, got {altitude_m}", key="--altitude-m")
    if not (math.isfinite(tol_kg) and tol_kg > 0.0):
        raise InputError(f"must be > 0, got {tol_kg}", key="tol_kg")
    c = resolve_compiled(mission)
    path = f"stage.{c.stage_names[-1]}.inert_mass_kg"
    nominal = nominal_value(c, path)
    nth = _threads(threads)
    k = max(2, min(nth, 8))                                 # masses per refinement batch
    n0 = min(32, max(16, nth * math.ceil(16 / nth)))        # grid: a multiple of the threads
    lo = min(10.0, 0.5 * nominal)
    hi = max(3.0 * nominal, 10.0 * lo)
    ensure_batch_compiled()     # compilation (or loading numba's cache) is not engine time

    ev = _Evaluator(c, path, altitude_m, threads, record, c.mission.integrator.method)
    scout_ev = None
    bracket = None
    curvature = None
    cs = _scout_mission(c) if scout else None
    if cs is not None:
        scout_ev = _Evaluator(cs, path, altitude_m, threads, record, "adaptive scout")
        try:
            a, b = _refine(scout_ev, mach, *_bracket(scout_ev, mach, lo, hi, n0), k, tol_kg)
        except InputError:
            a = b = None        # let the RK4 search decide (and word the error)
        if a is not None:
            curvature = _curvature(scout_ev, mach, a, b)
            bracket = _probe(ev, mach, 0.5 * (a + b), max(2.0 * tol_kg, 0.02), k)
    if bracket is None:
        bracket = _bracket(ev, mach, lo, hi, n0)
    a, b = _refine(ev, mach, *bracket, k, tol_kg, curvature)
    m, f = ev.points()
    ia = int(np.nonzero(m == a)[0][-1])
    scout_n = len(scout_ev.masses) if scout_ev else 0
    return {
        "max_payload_kg": float(a),
        "mach_at_altitude": float(f[ia]),
        "altitude_m": altitude_m,
        "mach": mach,
        "evaluations": len(ev.masses) + scout_n,
        "engine_s": ev.engine_s + (scout_ev.engine_s if scout_ev else 0.0),
        "batches": ev.batches + (scout_ev.batches if scout_ev else 0),
        "bracket_kg": [float(a), float(b)],
        "payload_path": path,
        "scout_evaluations": scout_n,
    }
