"""Bounded, constrained optimisation of a mission over named parameter paths.

``optimize(mission, params, objective, constraints)``: ``params`` are ``PATH=LO:HI`` (or
``A,B=LO:HI``: several paths, one value), ``objective`` is ``max:KEY`` or ``min:KEY`` and each
constraint ``KEY<=VALUE`` or ``KEY>=VALUE``, KEY any flat summary quantity
(``studies.batch.FLAT``) or ``window.descent.duration_s`` (the window's end minus its start).

Two methods, both flying batches of the parallel kernel:

- ``gradient``: SLSQP (``scipy.optimize.minimize``) on the parameters scaled to [0, 1] by their
  bounds, objective and constraint gradients by central differences flown in one batch of
  2 n + 1 flights per point (one-sided at a bound). For smooth problems.
- ``evolution``: differential evolution (``scipy.optimize.differential_evolution``), one batch
  per generation (``vectorized``), constraints as a penalty on the violation, then the gradient
  method from the best feasible point found (a polish). For rough problems (a window that opens
  and closes, several optima).

``auto`` (the default) runs the gradient method from the mission's values and falls back to
differential evolution when it ends infeasible or fails. A flight in which a quantity does not
occur (no window, no impact) counts as infeasible for a constraint on it and as the worst
objective. When no flight satisfies the constraints, ``feasible`` is false and ``best`` is the
closest miss (the smallest sum of relative violations); the command's exit code is then 3.
"""

from __future__ import annotations

import math
import re
import time
from dataclasses import dataclass

import numpy as np

from lhvts.errors import InputError
from lhvts.studies.calibrate import fd_points, parse_bounds

DURATION = "window.descent.duration_s"
_PENALTY = 1e3
_WORST = 1e6
_CONSTRAINT = re.compile(r"^\s*([A-Za-z0-9_.]+)\s*(<=|>=|<|>)\s*(\S+)\s*$")


@dataclass(frozen=True)
class Constraint:
    text: str
    key: str
    op: str        # "<=" or ">="
    limit: float

    @property
    def scale(self) -> float:
        return abs(self.limit) if self.limit != 0.0 else 1.0

    def margin(self, v: np.ndarray) -> np.ndarray:
        """> = 0 where the constraint holds, relative to |limit|; NaN where v does not occur."""
        d = (self.limit - v) if self.op == "<=" else (v - self.limit)
        return d / self.scale


def _check_key(key: str, what: str) -> str:
    from lhvts.airbreathing import is_flat_key
    from lhvts.studies.batch import FLAT
    if is_flat_key(key):
        return key          # an air-breathing motor's quantity (its stage: checked when flown)
    if key != DURATION and key not in FLAT:
        import difflib
        near = difflib.get_close_matches(key, [*FLAT, DURATION], n=1, cutoff=0.6)
        hint = f"; did you mean {near[0]!r}?" if near else ""
        raise InputError(f"unknown summary quantity {key!r}{hint} (a flat summary key such as "
                         "apogee.altitude_m or window.descent.duration_s)", key=what)
    return key


def parse_objective(text: str) -> tuple[str, float]:
    """``max:KEY`` / ``min:KEY`` -> (key, sign of the minimised value)."""
    sense, colon, key = str(text).partition(":")
    if not colon or sense not in ("max", "min"):
        raise InputError(f"expected max:KEY or min:KEY, got {text!r}", key="--objective")
    return _check_key(key.strip(), "--objective"), (-1.0 if sense == "max" else 1.0)


def parse_constraints(items) -> list[Constraint]:
    out = []
    for item in items or ():
        m = _CONSTRAINT.match(str(item))
        if not m:
            raise InputError(f"expected KEY<=VALUE or KEY>=VALUE, got {item!r}", key="--constraint")
        key, op, text = m.groups()
        try:
            limit = float(text)
        except ValueError:
            raise InputError(f"the limit is not a number: {text!r} (in {item!r})", key="--constraint") from None
        if not math.isfinite(limit):
            raise InputError(f"the limit must be finite (in {item!r})", key="--constraint")
        out.append(Constraint(str(item).strip(), _check_key(key, "--constraint"),
                              "<=" if op in ("<", "<=") else ">=", limit))
    return out


def quantity(batch, key: str) -> np.ndarray:
    """A flat summary quantity per flight (NaN where it does not occur or the flight failed)."""
    if key == DURATION:
        from lhvts.studies.batch import FLAT
        if DURATION in FLAT:
            return batch.column(DURATION)
        return batch.column("window.descent.time_end_s") - batch.column("window.descent.time_start_s")
    return batch.column(key)


class _Problem:
    """Objective and constraint margins of parameter rows, with a record of every flight."""

    def __init__(self, c, groups, lo, hi, key, sign, constraints, threads):
        self.c, self.groups, self.lo, self.hi = c, groups, lo, hi
        self.key, self.sign, self.constraints, self.threads = key, sign, constraints, threads
        self.evaluations = self.batches = 0
        self.engine_s = 0.0
        self.best = None            # (objective to minimise, x, values) of the best feasible
        self.miss = None            # (violation, x, values) of the closest infeasible
        self.cache: dict = {}

    def x_of(self, u):
        return self.lo + np.asarray(u) * (self.hi - self.lo)

    def fly(self, U: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Rows U (scaled parameters) -> (objective values, margins (rows x constraints))."""
        from lhvts.studies.batch import run_batch
        X = self.x_of(U)
        vals = {p: X[:, j] for j, g in enumerate(self.groups) for p in g}
        t0 = time.perf_counter()
        r = run_batch(self.c, vals, threads=self.threads)
        self.engine_s += time.perf_counter() - t0
        self.evaluations += X.shape[0]
        self.batches += 1
        obj = quantity(r, self.key)
        G = np.column_stack([k.margin(quantity(r, k.key)) for k in self.constraints]) \
            if self.constraints else np.zeros((X.shape[0], 0))
        obj = np.where(np.asarray(r.ok), obj, np.nan)
        self._record(X, obj, G)
        return obj, G

    def _record(self, X, obj, G):
        for i in range(X.shape[0]):
            viol = float(np.sum(np.where(np.isfinite(G[i]), np.maximum(-G[i], 0.0), 1.0)))
            f = self.sign * obj[i]
            if viol == 0.0 and math.isfinite(f):
                if self.best is None or f < self.best[0]:
                    self.best = (f, X[i].copy())
            elif math.isfinite(viol) and (self.miss is None or viol < self.miss[0]):
                self.miss = (viol, X[i].copy())

    def point(self, u: np.ndarray):
        """Value, gradient, margins and margin gradients at u (one batch, cached)."""
        key = np.asarray(u).tobytes()
        if key not in self.cache:
            n = u.size
            U, hp, hm = fd_points(np.asarray(u, float), np.full(n, 100.0), np.zeros(n), np.ones(n), 1e-4)
            obj, G = self.fly(U)      # s = 100 makes every step 1e-4 of the bounds' width
            f = self.sign * obj
            grad = np.zeros(n)
            dG = np.zeros((G.shape[1], n))
            for j in range(n):
                d = hp[j] + hm[j]
                if d > 0.0:
                    grad[j] = (f[1 + 2 * j] - f[2 + 2 * j]) / d
                    dG[:, j] = (G[1 + 2 * j] - G[2 + 2 * j]) / d
            f0 = f[0] if math.isfinite(f[0]) else _WORST
            self.cache = {key: (f0, np.nan_to_num(grad), np.nan_to_num(G[0], nan=-1.0),
                                np.nan_to_num(dG))}
        return self.cache[key]

    def penalised(self, U: np.ndarray) -> np.ndarray:
        """Differential evolution's batch objective: U is (parameters x population)."""
        obj, G = self.fly(U.T)
        f = np.where(np.isfinite(obj), self.sign * obj / self._scale(), _WORST)
        viol = np.sum(np.where(np.isfinite(G), np.maximum(-G, 0.0), 1.0), axis=1)
        return f + _PENALTY * viol

    def _scale(self) -> float:
        return getattr(self, "f_scale", 1.0)


def _gradient(prob: _Problem, u0: np.ndarray, max_iterations: int):
    from scipy.optimize import minimize
    cons = [{"type": "ineq", "fun": (lambda u, k=k: prob.point(u)[2][k]),
             "jac": (lambda u, k=k: prob.point(u)[3][k])} for k in range(len(prob.constraints))]
    fs = prob.f_scale
    return minimize(lambda u: prob.point(u)[0] / fs, u0, jac=lambda u: prob.point(u)[1] / fs,
                    method="SLSQP", bounds=[(0.0, 1.0)] * u0.size, constraints=cons,
                    options={"maxiter": max_iterations, "ftol": 1e-10})


def _evolution(prob: _Problem, n: int, seed: int, generations: int):
    from scipy.optimize import differential_evolution
    return differential_evolution(prob.penalised, [(0.0, 1.0)] * n, vectorized=True,
                                  updating="deferred", seed=seed, maxiter=generations,
                                  popsize=max(8, 4 * n), tol=1e-8, polish=False)


def _parse_params(c, params) -> tuple[list, np.ndarray, np.ndarray]:
    from lhvts.input import check_path_used, path_bounds
    from lhvts.studies.batch import nominal_value
    items = [params] if isinstance(params, str) else list(params)
    bounds = parse_bounds(params if isinstance(params, dict) else items)
    groups, lo, hi = [], [], []
    for text, (a, b) in bounds.items():
        if not (math.isfinite(a) and math.isfinite(b)):
            raise InputError(f"{text}: both bounds are needed (PATH=LO:HI)", key="--param")
        paths = tuple(p.strip() for p in text.split(",") if p.strip())
        for p in paths:
            check_path_used(c.mission.raw, p, file=c.mission.source)
            nominal_value(c, p)
            ma, mb, _, _ = path_bounds(c.mission, p)
            if a < ma or b > mb:
                raise InputError(f"[{a:g}, {b:g}] leaves the values the mission allows "
                                 f"[{ma:g}, {mb:g}]", key=f"--param {p}")
        groups.append(paths)
        lo.append(a)
        hi.append(b)
    if not groups:
        raise InputError("no parameters (--param PATH=LO:HI)", key="--param")
    return groups, np.array(lo), np.array(hi)


def _report(prob: _Problem, x: np.ndarray) -> dict:
    """The point x re-flown: parameters, objective and every constraint with its value."""
    from lhvts.studies.batch import run_batch
    vals = {p: np.array([x[j]]) for j, g in enumerate(prob.groups) for p in g}
    r = run_batch(prob.c, vals, threads=prob.threads)
    value = float(quantity(r, prob.key)[0])
    cons = []
    for k in prob.constraints:
        v = float(quantity(r, k.key)[0])
        ok = math.isfinite(v)
        cons.append({"constraint": k.text, "key": k.key, "op": k.op, "limit": k.limit,
                     "value": v if ok else None,
                     "holds": bool(ok and k.margin(np.array(v)) >= -1e-9)})
    ok_obj = math.isfinite(value) and bool(np.asarray(r.ok)[0])
    return {"parameters": {p: float(x[j]) for j, g in enumerate(prob.groups) for p in g},
            "objective": {"key": prob.key, "sense": "max" if prob.sign < 0 else "min",
                          "value": value if ok_obj else None},
            "constraints": cons,
            "feasible": ok_obj and all(c["holds"] for c in cons)}


def optimize(mission, params, objective: str, constraints=(), *, method: str = "auto",
             threads: int | None = None, seed: int = 0, max_iterations: int = 100,
             generations: int = 60) -> dict:
    """Optimise; returns ``best`` (``parameters``, ``objective``, ``constraints``,
    ``feasible``), ``method`` (what ran), ``message``, ``evaluations``, ``batches``,
    ``engine_s``. See the module docstring."""
    from lhvts.studies.batch import ensure_batch_compiled, nominal_value
    from lhvts.flight import resolve_compiled
    if method not in ("auto", "gradient", "evolution"):
        raise InputError(f"unknown method {method!r} (auto, gradient, evolution)", key="--method")
    key, sign = parse_objective(objective)
    cons = parse_constraints(constraints)
    c = resolve_compiled(mission)
    groups, lo, hi = _parse_params(c, params)
    ensure_batch_compiled()
    prob = _Problem(c, groups, lo, hi, key, sign, cons, threads)
    x0 = np.clip([nominal_value(c, g[0]) for g in groups], lo, hi)
    u0 = (x0 - lo) / (hi - lo)
    f0 = prob.point(u0)[0]
    prob.f_scale = abs(f0) if math.isfinite(f0) and f0 not in (0.0, _WORST) else 1.0
    ran, message = [], ""
    if method in ("auto", "gradient"):
        sol = _gradient(prob, u0, max_iterations)
        ran.append("gradient (SLSQP)")
        message = str(sol.message)
        u = np.clip(sol.x, 0.0, 1.0)
        best = _report(prob, prob.x_of(u))
        if method == "gradient" or (sol.success and best["feasible"]):
            return _result(prob, best, ran, message)
    de = _evolution(prob, len(groups), seed, generations)
    ran.append("differential evolution")
    message = str(de.message)
    if prob.best is not None:
        start = (prob.best[1] - lo) / (hi - lo)
        sol = _gradient(prob, start, max_iterations)
        ran.append("gradient polish (SLSQP)")
        cand = _report(prob, prob.x_of(np.clip(sol.x, 0.0, 1.0)))
        best = _report(prob, prob.best[1])
        if cand["feasible"] and sign * cand["objective"]["value"] <= sign * best["objective"]["value"]:
            best = cand
        return _result(prob, best, ran, message)
    x = prob.miss[1] if prob.miss is not None else prob.x_of(np.clip(de.x, 0.0, 1.0))
    return _result(prob, _report(prob, x), ran, message)


def _result(prob, best, ran, message) -> dict:
    return {"best": best, "feasible": best["feasible"], "method": " + ".join(ran),
            "message": message, "evaluations": prob.evaluations, "batches": prob.batches,
            "engine_s": prob.engine_s}
