"""Calibration: the values of named parameters that make a flight's summary match targets.

Weighted least squares on relative residuals, r_i = w_i (value_i - target_i) / |target_i|
(absolute, r_i = w_i (value_i - target_i), for a zero target), solved by
``scipy.optimize.least_squares`` (trust-region reflective, within physical bounds). Every
evaluation is one batch call of the parallel kernel: the point itself plus, for the Jacobian,
central finite differences with a relative step of 1e-4 (2 n + 1 flights for n parameters).
Central differences because the summary's extremes (max q, max Mach) are taken over the output
samples and are only piecewise smooth: forward differences at 1e-4 were off by up to 25 %
(measured on vsb30-v07, d max q / d elevation), central ones agree with 1e-5 and 1e-6 steps.

A parameter is one path, or several paths joined by commas that share one value
(``stage.S31.aero.cd_scale,stage.S30.aero.cd_scale``: one CD scale for both ascent stacks);
it starts from the mission's value of its first path. Targets are ``KEY=VALUE`` with KEY a flat
summary quantity (``studies.batch.FLAT``), optionally ``KEY=VALUE@WEIGHT``.
"""

from __future__ import annotations

import difflib
import math
import time
from dataclasses import dataclass

import numpy as np

from lhvts.errors import InputError
from lhvts.flight import resolve_compiled
from lhvts.input import check_path_used, path_bounds
from lhvts.airbreathing import is_flat_key as engine_key
from lhvts.studies.batch import FLAT, compile_mission, ensure_batch_compiled, nominal_value, run_batch

REL_STEP = 1e-4
FAILED_RESIDUAL = 1e3      # residual of a target whose flight failed or whose quantity is absent

_WHOLE = ("max_steps",)     # integer keys: the finite differences would leave the integers
DEFAULT_TOLERANCE = 1e-4   # |relative residual| each target must reach (absolute for a zero target)


@dataclass(frozen=True)
class Target:
    key: str
    value: float
    weight: float = 1.0

    @property
    def scale(self) -> float:
        return abs(self.value) if self.value != 0.0 else 1.0


def _number(text: str, what: str, item: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise InputError(f"{what} is not a number: {text.strip()!r} (in {item!r})", key="--target") from None
    if not math.isfinite(v):
        raise InputError(f"{what} must be a finite number (in {item!r})", key="--target")
    return v


def parse_targets(items) -> list[Target]:
    """``["KEY=VALUE", "KEY=VALUE@WEIGHT", ...]`` (or a dict key -> value) -> targets."""
    if isinstance(items, dict):
        items = [f"{k}={v!r}" for k, v in items.items()]
    out: list[Target] = []
    for item in items:
        if not isinstance(item, str) or "=" not in item:
            raise InputError(f"expected KEY=VALUE, got {item!r}", key="--target")
        key, _, text = item.partition("=")
        key = key.strip()
        if key not in FLAT and not engine_key(key):
            near = difflib.get_close_matches(key, list(FLAT), n=1, cutoff=0.5)
            hint = f"; did you mean '{near[0]}'?" if near else ""
            raise InputError(f"unknown summary quantity '{key}'{hint} (the flat summary keys: "
                             f"apogee.altitude_m, impact.downrange_m, "
                             f"max_dynamic_pressure_descent.value_Pa, ...)", key="--target")
        value_text, at, weight_text = text.partition("@")
        value = _number(value_text, f"the target of {key}", item)
        weight = _number(weight_text, f"the weight of {key}", item) if at else 1.0
        if weight <= 0.0:
            raise InputError(f"the weight of {key} must be > 0 (in {item!r})", key="--target")
        if any(t.key == key for t in out):
            raise InputError(f"{key} is targeted twice", key="--target")
        out.append(Target(key, value, weight))
    if not out:
        raise InputError("no targets", key="--target")
    return out


def parse_params(items, c) -> list[tuple[str, ...]]:
    """``["PATH", "PATH,PATH", ...]`` -> groups of paths (one fitted value per group)."""
    groups: list[tuple[str, ...]] = []
    seen: set[str] = set()
    for item in items:
        paths = tuple(p.strip() for p in str(item).split(",") if p.strip())
        if not paths:
            raise InputError(f"empty parameter path {item!r}", key="--param")
        for p in paths:
            check_path_used(c.mission.raw, p, file=c.mission.source)   # ignored by its selector
            nominal_value(c, p)     # InputError with did-you-mean for an unknown path
            if p.rsplit(".", 1)[-1] in _WHOLE:
                raise InputError(f"'{p}' takes a whole number: least squares cannot fit it "
                                 "(use sweep for it)", key="--param")
            if p in seen:
                raise InputError(f"parameter '{p}' is named twice", key="--param")
            seen.add(p)
        groups.append(paths)
    if not groups:
        raise InputError("no parameters", key="--param")
    return groups


def parse_bounds(items) -> dict[str, tuple[float, float]]:
    """``["PATH=LO:HI", ...]`` (or a dict path -> (lo, hi)) -> {path: (lo, hi)}; an empty LO or
    HI leaves that side to the mission's rules (``PATH=:100``)."""
    if isinstance(items, dict):
        items = [f"{k}={lo!r}:{hi!r}" for k, (lo, hi) in items.items()]
    out: dict[str, tuple[float, float]] = {}
    for item in items or ():
        path, eq, text = str(item).partition("=")
        path = path.strip()
        lo_text, colon, hi_text = text.partition(":")
        if not eq or not colon or not path:
            raise InputError(f"expected PATH=LO:HI, got {item!r}", key="--bounds")
        lo = _number(lo_text, f"LO of {path}", item) if lo_text.strip() else -math.inf
        hi = _number(hi_text, f"HI of {path}", item) if hi_text.strip() else math.inf
        if not lo < hi:
            raise InputError(f"LO must be < HI (got {lo:g}:{hi:g} in {item!r})", key="--bounds")
        if path in out:
            raise InputError(f"{path} is bounded twice", key="--bounds")
        out[path] = (lo, hi)
    return out


def _bounds(c, group: tuple[str, ...], user: dict) -> tuple[float, float, bool, bool]:
    """(lower, upper, lower excluded, upper excluded) of a parameter: the mission file's ranges
    (``input.path_bounds``) of every path of the group, within the user's ``--bounds``."""
    lo, hi, lo_open, hi_open = -math.inf, math.inf, False, False
    for p in group:
        a, b, ao, bo = path_bounds(c.mission, p)
        if a > lo or (a == lo and ao):
            lo, lo_open = a, ao
        if b < hi or (b == hi and bo):
            hi, hi_open = b, bo
    for p in group:
        if p not in user:
            continue
        ulo, uhi = user[p]
        for v, side in ((ulo, "LO"), (uhi, "HI")):
            if math.isfinite(v) and not ((lo < v if lo_open else lo <= v) and (v < hi if hi_open else v <= hi)):
                rng = f"{'(' if lo_open else '['}{lo:g}, {hi:g}{')' if hi_open else ']'}"
                raise InputError(f"{side} = {v:g} of {p} is outside the values the mission allows "
                                 f"{rng}", key="--bounds")
        if ulo > lo or (ulo == lo and not lo_open):
            lo, lo_open = ulo, False
        if uhi < hi or (uhi == hi and not hi_open):
            hi, hi_open = uhi, False
    return lo, hi, lo_open, hi_open


def fd_points(x: np.ndarray, s: np.ndarray, lb: np.ndarray, ub: np.ndarray,
              rel_step: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The 2 n + 1 parameter rows of one evaluation: x itself, then x +- h along each axis
    (``h`` relative to the value, or to the start's scale ``s`` near zero), one-sided at a
    bound. Returns (rows, h+, h-)."""
    n = x.size
    h = rel_step * np.maximum(np.abs(x), s * 1e-2)
    hp = np.minimum(h, np.maximum(ub - x, 0.0))
    hm = np.minimum(h, np.maximum(x - lb, 0.0))
    X = np.tile(x, (2 * n + 1, 1))
    for j in range(n):
        X[1 + 2 * j, j] += hp[j]
        X[2 + 2 * j, j] -= hm[j]
    return X, hp, hm


def fd_jacobian(Y: np.ndarray, hp: np.ndarray, hm: np.ndarray) -> np.ndarray:
    """d y / d x by central differences from the rows of :func:`fd_points` flown (Y: one row
    per point, one column per quantity); a column whose neighbours failed stays 0."""
    n = hp.size
    J = np.zeros((Y.shape[1], n))
    for j in range(n):
        d = hp[j] + hm[j]
        yp, ym = Y[1 + 2 * j], Y[2 + 2 * j]
        if d > 0.0 and np.all(np.isfinite(yp)) and np.all(np.isfinite(ym)):
            J[:, j] = (yp - ym) / d
    return J


class _Problem:
    """Residuals and their Jacobian from one batch call per point (cached for the solver)."""

    def __init__(self, c, groups, targets, x0, x_scale, lb, ub, threads, rel_step, record=None):
        self.c, self.groups, self.targets = c, groups, targets
        self.record = record
        self.x0, self.s, self.lb, self.ub = x0, x_scale, lb, ub
        self.threads, self.rel_step = threads, rel_step
        self.scale = np.array([t.scale / t.weight for t in targets])
        self.goal = np.array([t.value for t in targets])
        self.flights = 0
        self.batches = 0
        self.engine_s = 0.0
        self.cache: dict[bytes, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}

    def fly(self, X: np.ndarray) -> np.ndarray:
        """Target quantities (rows: flights) for parameter rows X (NaN: absent or failed)."""
        values = {p: X[:, j] for j, g in enumerate(self.groups) for p in g}
        t0 = time.perf_counter()
        r = run_batch(self.c, values, threads=self.threads)
        if r.invalid:          # never fit on a flight the mission's rules refuse
            i, why = min(r.invalid.items())
            raise InputError(f"the fit reached an invalid parameter value ({why})", key="--param")
        self.engine_s += time.perf_counter() - t0
        self.flights += X.shape[0]
        self.batches += 1
        if self.record is not None:
            self.record.append((X.copy(), r))
        return np.column_stack([r.column(t.key) for t in self.targets])

    def residuals_of(self, Y: np.ndarray) -> np.ndarray:
        r = (Y - self.goal) / self.scale
        return np.where(np.isfinite(r), r, FAILED_RESIDUAL)

    def evaluate(self, z: np.ndarray):
        key = z.tobytes()
        if key in self.cache:
            return self.cache[key]
        x = self.x_of(z)
        X, hp, hm = fd_points(x, self.s, self.lb, self.ub, self.rel_step)
        Y = self.fly(X)
        r0 = self.residuals_of(Y[:1])[0]
        J = fd_jacobian(Y, hp, hm) / self.scale[:, None] * self.s[None, :]
        self.cache = {key: (r0, J, Y[0])}
        return self.cache[key]

    def x_of(self, z: np.ndarray) -> np.ndarray:
        """The solver's variables are z = 1 + (x - x0) / s: every one starts at 1 on the scale
        of its start value, so the first trust region is sized right even for a zero start."""
        return self.x0 + (z - 1.0) * self.s

    def z_of(self, x: np.ndarray) -> np.ndarray:
        return 1.0 + (x - self.x0) / self.s

    def fun(self, z):
        return self.evaluate(z)[0]

    def jac(self, z):
        return self.evaluate(z)[1]


def reproduce_command(mission_arg: str, overrides, parameters: dict[str, float]) -> str:
    """The ``lhvts run`` command line that flies the calibrated mission."""
    import shlex
    parts = ["lhvts", "run", shlex.quote(str(mission_arg))]
    for o in overrides or ():      # the user's --set, except those the fit replaces
        if str(o).partition("=")[0].strip() not in parameters:
            parts += ["--set", shlex.quote(str(o))]
    for p, v in parameters.items():
        parts += ["--set", shlex.quote(f"{p}={v!r}")]
    return " ".join(parts)


def calibrate(mission, params, targets, threads: int | None = None, rel_step: float = REL_STEP,
              max_evaluations: int = 100, tol: float = 1e-12, bounds=None,
              tolerance: float = DEFAULT_TOLERANCE, record: list | None = None) -> dict:
    """Fit ``params`` (paths, or comma-joined groups of paths sharing one value) so that the
    summary matches ``targets`` (``"KEY=VALUE[@WEIGHT]"`` strings or a dict key -> value).

    ``bounds``: ``["PATH=LO:HI", ...]`` or {path: (lo, hi)}, within the mission file's ranges
    (which always apply: masses > 0, elevation in (0, 90] ...). ``tolerance``: the largest
    |relative residual| (absolute for a zero target) a target may keep.

    Returns ``parameters`` {path: value}, ``targets`` {key: {target, value, residual, weight,
    met}}, ``start`` {path: value}, ``evaluations`` (flights), ``batches``, ``engine_s``,
    ``success`` (every target within ``tolerance``), ``converged`` (the solver's own verdict),
    ``tolerance``, ``bounds`` {path: [lo, hi]}, ``message``, ``cost`` (half the sum of squared
    weighted residuals). ``record``: a list that gets one ``(X, BatchResult)`` per batch flown
    (X: the parameter rows, one column per group; row 0 the evaluation point, then the +/-
    finite-difference neighbours of each group)."""
    from scipy.optimize import least_squares

    c = resolve_compiled(mission)
    tg = parse_targets(targets)
    groups = parse_params(params, c)
    tolerance = float(tolerance)
    if not (math.isfinite(tolerance) and tolerance > 0.0):
        raise InputError(f"must be a number > 0 (got {tolerance})", key="--tolerance")
    user = parse_bounds(bounds)
    named = {p for g in groups for p in g}
    for p in user:
        if p not in named:
            raise InputError(f"{p} is not one of the fitted parameters (--param)", key="--bounds")
    x0 = np.array([nominal_value(c, g[0]) for g in groups])
    b = [_bounds(c, g, user) for g in groups]
    s = np.where(x0 != 0.0, np.abs(x0), 1.0)
    # an excluded bound moves in by 1e-9 of the scale: neither the fit nor its finite
    # differences fly a value the mission's rules refuse
    lb = np.array([lo + (1e-9 * sj * max(1.0, abs(lo)) if op else 0.0)
                   for (lo, _, op, _), sj in zip(b, s)])
    ub = np.array([hi - (1e-9 * sj * max(1.0, abs(hi)) if op else 0.0)
                   for (_, hi, _, op), sj in zip(b, s)])
    x0 = np.clip(x0, lb, ub)
    s = np.where(x0 != 0.0, np.abs(x0), 1.0)
    ensure_batch_compiled()
    prob = _Problem(c, groups, tg, x0, s, lb, ub, threads, rel_step, record)

    z0 = np.ones_like(x0)
    r0, _, y0 = prob.evaluate(z0)
    absent = [t.key for t, y in zip(tg, y0) if not math.isfinite(y)]
    if absent:
        raise InputError(f"the starting flight has no value for {', '.join(absent)} (the quantity "
                         f"does not occur, or the flight failed)", key="--target")
    lb_z = np.where(np.isfinite(lb), prob.z_of(lb), -np.inf)
    ub_z = np.where(np.isfinite(ub), prob.z_of(ub), np.inf)
    sol = least_squares(prob.fun, z0, jac=prob.jac, bounds=(lb_z, ub_z), method="trf",
                        x_scale=1.0, ftol=tol, xtol=tol, gtol=tol, max_nfev=max_evaluations)
    x = np.clip(prob.x_of(sol.x), lb, ub)
    r, _, y = prob.evaluate(prob.z_of(x))
    parameters = {p: float(x[j]) for j, g in enumerate(groups) for p in g}
    _check_valid(c, parameters)
    out_targets = {}
    for t, v in zip(tg, y):
        res = (float(v) - t.value) / t.scale if math.isfinite(v) else None
        out_targets[t.key] = {"target": t.value, "value": (float(v) if math.isfinite(v) else None),
                              "residual": res, "weight": t.weight,
                              "met": res is not None and abs(res) <= tolerance}
    met = all(t["met"] for t in out_targets.values())
    return {
        "parameters": parameters,
        "targets": out_targets,
        "start": {p: float(x0[j]) for j, g in enumerate(groups) for p in g},
        "evaluations": prob.flights,
        "batches": prob.batches,
        "engine_s": prob.engine_s,
        "success": met,
        "converged": bool(sol.success) and bool(np.all(np.isfinite(y))),
        "tolerance": tolerance,
        "bounds": {p: [_num_or_none(lb[j]), _num_or_none(ub[j])] for j, g in enumerate(groups) for p in g},
        "message": str(sol.message),
        "cost": float(0.5 * np.sum(r * r)),
    }


def _num_or_none(x: float):
    return float(x) if math.isfinite(x) else None


def _check_valid(c, parameters: dict[str, float]) -> None:
    """The fitted values must make a valid mission (the kernel does not re-validate inputs)."""
    from pathlib import Path

    from lhvts.input import apply_overrides, mission_from_dict
    m = c.mission
    raw = apply_overrides(m.raw, parameters, file=m.source)
    mission_from_dict(raw, source=m.source, base_dir=Path(m.source).parent if m.source else None,
                      allow_code=m.allow_code)
