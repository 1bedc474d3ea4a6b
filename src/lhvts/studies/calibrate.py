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
from lhvts.studies.batch import FLAT, compile_mission, ensure_batch_compiled, nominal_value, run_batch

REL_STEP = 1e-4
FAILED_RESIDUAL = 1e3      # residual of a target whose flight failed or whose quantity is absent

# Physical bounds by the last part of a path: masses, scales, areas ... stay positive, delays
# non-negative, the launch elevation in (0, 90] deg; the fitted values are validated as a mission.
_POSITIVE = ("_kg", "_scale", "_m2", "isp_s", "isp_g0_mps2", "step_s", "thrust_N",
             "rail_length_m", "max_time_s", "rtol", "atol")
_WHOLE = ("max_steps",)     # integer keys: the finite differences would leave the integers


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
        if key not in FLAT:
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


def _bounds(path: str, x0: float) -> tuple[float, float, bool]:
    """(lower, upper, lower bound excluded) of a parameter."""
    leaf = path.rsplit(".", 1)[-1]
    if leaf == "elevation_deg" and path.startswith("launch."):
        return 0.0, 90.0, True
    if leaf.endswith(_POSITIVE) and x0 > 0.0:
        return 0.0, math.inf, True
    if leaf == "delay_s" and x0 >= 0.0:
        return 0.0, math.inf, False
    return -math.inf, math.inf, False


def _resolve(mission):
    from lhvts.core.compile import Compiled
    if isinstance(mission, Compiled):
        return mission
    from lhvts.flight import resolve
    return compile_mission(resolve(mission))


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
        n = x.size
        # relative to the value, or to the start's scale (|x0|, or 1 for a zero start) when
        # the value is near zero
        h = self.rel_step * np.maximum(np.abs(x), self.s * 1e-2)
        # keep x +- h inside the bounds (one-sided there)
        hp = np.minimum(h, np.maximum(self.ub - x, 0.0))
        hm = np.minimum(h, np.maximum(x - self.lb, 0.0))
        X = np.tile(x, (2 * n + 1, 1))
        for j in range(n):
            X[1 + 2 * j, j] += hp[j]
            X[2 + 2 * j, j] -= hm[j]
        Y = self.fly(X)
        r0 = self.residuals_of(Y[:1])[0]
        J = np.zeros((len(self.targets), n))
        for j in range(n):
            d = hp[j] + hm[j]
            yp, ym = Y[1 + 2 * j], Y[2 + 2 * j]
            if d > 0.0 and np.all(np.isfinite(yp)) and np.all(np.isfinite(ym)):
                # d r / d z_j = d r / d x_j * s_j
                J[:, j] = (yp - ym) / d / self.scale * self.s[j]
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
              max_evaluations: int = 100, tol: float = 1e-12, record: list | None = None) -> dict:
    """Fit ``params`` (paths, or comma-joined groups of paths sharing one value) so that the
    summary matches ``targets`` (``"KEY=VALUE[@WEIGHT]"`` strings or a dict key -> value).

    Returns ``parameters`` {path: value}, ``targets`` {key: {target, value, residual, weight}},
    ``start`` {path: value}, ``evaluations`` (flights), ``batches``, ``engine_s``, ``success``,
    ``message``, ``cost`` (half the sum of squared residuals). ``record``: a list that gets
    one ``(X, BatchResult)`` per batch flown (X: the parameter rows, one column per group;
    row 0 the evaluation point, then the +/- finite-difference neighbours of each group)."""
    from scipy.optimize import least_squares

    c = _resolve(mission)
    tg = parse_targets(targets)
    groups = parse_params(params, c)
    x0 = np.array([nominal_value(c, g[0]) for g in groups])
    b = [_bounds(g[0], x) for g, x in zip(groups, x0)]
    lb = np.array([lo for lo, _, _ in b])
    ub = np.array([hi for _, hi, _ in b])
    lb_open = np.array([op for _, _, op in b])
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
    # bounds in the solver's variables; an excluded lower bound moves in by 1e-9 s
    lb_z = np.where(np.isfinite(lb), prob.z_of(lb + np.where(lb_open, 1e-9 * s, 0.0)), -np.inf)
    ub_z = np.where(np.isfinite(ub), prob.z_of(ub), np.inf)
    sol = least_squares(prob.fun, z0, jac=prob.jac, bounds=(lb_z, ub_z), method="trf",
                        x_scale=1.0, ftol=tol, xtol=tol, gtol=tol, max_nfev=max_evaluations)
    x = prob.x_of(sol.x)
    r, _, y = prob.evaluate(sol.x)
    parameters = {p: float(x[j]) for j, g in enumerate(groups) for p in g}
    _check_valid(c, parameters)
    return {
        "parameters": parameters,
        "targets": {t.key: {"target": t.value, "value": (float(v) if math.isfinite(v) else None),
                            "residual": (float(v) - t.value) / t.scale if math.isfinite(v) else None,
                            "weight": t.weight}
                    for t, v in zip(tg, y)},
        "start": {p: float(x0[j]) for j, g in enumerate(groups) for p in g},
        "evaluations": prob.flights,
        "batches": prob.batches,
        "engine_s": prob.engine_s,
        "success": bool(sol.success) and bool(np.all(np.isfinite(y))),
        "message": str(sol.message),
        "cost": float(0.5 * np.sum(r * r)),
    }


def _check_valid(c, parameters: dict[str, float]) -> None:
    """The fitted values must make a valid mission (the kernel does not re-validate inputs)."""
    from pathlib import Path

    from lhvts.io.mission import apply_overrides, mission_from_dict
    m = c.mission
    raw = apply_overrides(m.raw, parameters, file=m.source)
    mission_from_dict(raw, source=m.source, base_dir=Path(m.source).parent if m.source else None)
