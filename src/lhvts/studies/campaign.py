"""Multi-flight calibration: shared parameter values fitted to several flights at once, each flight
with its own mission, overrides, targets and target uncertainties, and the errors of held-out
flights that were not fitted.

The campaign file (TOML)::

    [parameters]                      # shared parameters: path (or comma-joined paths) = bounds
    "stage.S31.motor.thrust_scale" = [0.9, 1.1]
    "stage.S31.aero.cd_scale,stage.S30.aero.cd_scale" = { bounds = [0.8, 1.4], start = 1.0 }

    [[flight]]
    name = "V01"
    mission = "vsb30-alcantara"       # built-in name, or a file relative to the campaign file
    overrides = { "launch.elevation_deg" = 84.0, "stage.payload.inert_mass_kg" = 392.0 }
    targets = { "apogee.altitude_m" = 236000.0, "impact.downrange_m" = 189000.0 }
    uncertainty = { "apogee.altitude_m" = 5000.0, "impact.downrange_m" = 15000.0 }
    held_out = false                  # true: flown with the fitted values, not fitted

The fit is weighted least squares on normalised residuals r = (value - target) / sigma over
the targets of the fitted flights (``scipy.optimize.least_squares``, trust-region reflective
within the bounds); one batch of 2 n + 1 flights per fitted flight and evaluation point (the
point and its central finite differences, as :mod:`lhvts.studies.calibrate`). The parameters'
one-sigma uncertainties and correlations are those of the linearised problem at the optimum,
cov = (J^T J)^-1 with J = d r / d x: they follow from the targets' uncertainties, not from the
scatter of the residuals (``chi2`` and ``dof`` say whether those uncertainties are consistent
with the fit: chi2 / dof near 1). ``leave_one_out`` refits once per fitted flight without it
and reports that flight's prediction errors.
"""

from __future__ import annotations

import math
import time
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from lhvts.errors import InputError
from lhvts.studies.calibrate import (FAILED_RESIDUAL, REL_STEP, fd_jacobian, fd_points,
                                     parse_targets)

_FLIGHT_KEYS = {"name", "mission", "overrides", "targets", "uncertainty", "held_out"}


@dataclass
class CampaignFlight:
    name: str
    mission: str
    overrides: dict
    targets: dict                 # summary key -> value
    uncertainty: dict             # summary key -> one sigma
    held_out: bool = False
    compiled: object = field(default=None, repr=False)


@dataclass
class Campaign:
    parameters: dict              # group text -> {"paths": tuple, "bounds": (lo, hi), "start": v | None}
    flights: list
    source: str | None = None


# ---------------------------------------------------------------------------------------------
# The file

def _bounds_entry(v, key, src) -> tuple[tuple[float, float], float | None]:
    start = None
    if isinstance(v, dict):
        unknown = set(v) - {"bounds", "start"}
        if unknown:
            raise InputError(f"unknown key {sorted(unknown)[0]!r} (expected bounds, start)",
                             file=src, key=key)
        if "start" in v:
            start = _finite(v["start"], f"{key}.start", src)
        v = v.get("bounds")
    if not (isinstance(v, list) and len(v) == 2):
        raise InputError("expected the bounds [LO, HI] (or { bounds = [LO, HI], start = V })",
                         file=src, key=key)
    lo, hi = (_finite(x, key, src) for x in v)
    if not lo < hi:
        raise InputError(f"LO must be < HI (got [{lo:g}, {hi:g}])", file=src, key=key)
    if start is not None and not lo <= start <= hi:
        raise InputError(f"the start {start:g} is outside the bounds [{lo:g}, {hi:g}]",
                         file=src, key=key)
    return (lo, hi), start


def _finite(v, key, src) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise InputError(f"expected a finite number, got {v!r}", file=src, key=key)
    return float(v)


def _table(d, key, src) -> dict:
    if d is None:
        return {}
    if not isinstance(d, dict):
        raise InputError("expected a table of path = value", file=src, key=key)
    return d


def _flight(d, i, src, default_mission) -> CampaignFlight:
    key = f"flight.{i}"
    if not isinstance(d, dict):
        raise InputError("expected a [[flight]] table", file=src, key=key)
    unknown = set(d) - _FLIGHT_KEYS
    if unknown:
        raise InputError(f"unknown key {sorted(unknown)[0]!r} (expected: {', '.join(sorted(_FLIGHT_KEYS))})",
                         file=src, key=key)
    name = d.get("name", f"flight {i}")
    if not isinstance(name, str) or not name:
        raise InputError("expected a non-empty name", file=src, key=f"{key}.name")
    mission = d.get("mission", default_mission)
    if not isinstance(mission, str) or not mission:
        raise InputError("expected a mission (a built-in name or a file)", file=src, key=f"{key}.mission")
    if src and mission.endswith(".toml") and not Path(mission).is_absolute():
        mission = str(Path(src).parent / mission)
    targets = {k: _finite(v, f"{key}.targets.{k}", src)
               for k, v in _table(d.get("targets"), f"{key}.targets", src).items()}
    sigma = {k: _finite(v, f"{key}.uncertainty.{k}", src)
             for k, v in _table(d.get("uncertainty"), f"{key}.uncertainty", src).items()}
    for k, v in sigma.items():
        if k not in targets:
            raise InputError(f"an uncertainty of {k!r}, which is not one of the flight's targets",
                             file=src, key=f"{key}.uncertainty.{k}")
        if v <= 0.0:
            raise InputError("must be > 0", file=src, key=f"{key}.uncertainty.{k}")
    held = d.get("held_out", False)
    if not isinstance(held, bool):
        raise InputError("expected true or false", file=src, key=f"{key}.held_out")
    return CampaignFlight(name, mission, dict(_table(d.get("overrides"), f"{key}.overrides", src)),
                          targets, sigma, held)


def campaign_from_dict(raw: dict, source: str | None = None, default_mission: str | None = None) -> Campaign:
    unknown = set(raw) - {"parameters", "flight"}
    if unknown:
        raise InputError(f"unknown section {sorted(unknown)[0]!r} (expected [parameters], [[flight]])",
                         file=source, key=sorted(unknown)[0])
    params = {}
    for k, v in _table(raw.get("parameters"), "parameters", source).items():
        paths = tuple(p.strip() for p in k.split(",") if p.strip())
        if not paths:
            raise InputError("empty parameter path", file=source, key=f"parameters.{k}")
        bounds, start = _bounds_entry(v, f"parameters.{k}", source)
        params[k] = {"paths": paths, "bounds": bounds, "start": start}
    flights = raw.get("flight", [])
    if not isinstance(flights, list):
        raise InputError("expected [[flight]] tables", file=source, key="flight")
    out = [_flight(d, i, source, default_mission) for i, d in enumerate(flights)]
    names = [f.name for f in out]
    for n in names:
        if names.count(n) > 1:
            raise InputError(f"two flights are named {n!r}", file=source, key="flight.name")
    return Campaign(params, out, source)


def load_campaign(path, default_mission: str | None = None) -> Campaign:
    p = Path(path)
    try:
        raw = tomllib.loads(p.read_text())
    except FileNotFoundError:
        raise InputError("no such campaign file", file=str(p)) from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"not valid TOML: {exc}", file=str(p)) from None
    return campaign_from_dict(raw, str(p), default_mission)


def add_cli_items(camp: Campaign, params=(), targets=(), bounds=None) -> None:
    """``--param PATH`` adds a shared parameter (bounded by ``--bounds`` or the missions' rules);
    ``--target FLIGHT:KEY=VALUE`` adds a target to the flight named FLIGHT."""
    bounds = bounds or {}
    for item in params:
        paths = tuple(p.strip() for p in str(item).split(",") if p.strip())
        if not paths:
            raise InputError(f"empty parameter path {item!r}", key="--param")
        lo, hi = bounds.get(paths[0], (-math.inf, math.inf))
        camp.parameters[str(item)] = {"paths": paths, "bounds": (lo, hi), "start": None}
    by_name = {f.name: f for f in camp.flights}
    for item in targets:
        name, colon, rest = str(item).partition(":")
        if not colon or name not in by_name:
            raise InputError(f"with --campaign a target is FLIGHT:KEY=VALUE with FLIGHT one of "
                             f"{', '.join(by_name) or '(no flights)'}, got {item!r}", key="--target")
        t = parse_targets([rest])[0]
        by_name[name].targets[t.key] = t.value


# ---------------------------------------------------------------------------------------------
# The fit

class _CampaignProblem:
    """Normalised residuals of the fitted flights and their Jacobian, one batch per flight."""

    def __init__(self, flights, groups, x0, s, lb, ub, threads, rel_step):
        self.flights, self.groups = flights, groups
        self.x0, self.s, self.lb, self.ub = x0, s, lb, ub
        self.threads, self.rel_step = threads, rel_step
        self.evaluations = 0
        self.batches = 0
        self.engine_s = 0.0
        self.cache: dict = {}

    def values(self, f: CampaignFlight, X: np.ndarray) -> np.ndarray:
        """The flight's target quantities for parameter rows X (NaN: absent or failed)."""
        from lhvts.studies.batch import run_batch
        vals = {p: X[:, j] for j, g in enumerate(self.groups) for p in g}
        t0 = time.perf_counter()
        r = run_batch(f.compiled, vals, threads=self.threads)
        if r.invalid:
            i, why = min(r.invalid.items())
            raise InputError(f"the fit reached an invalid parameter value in flight {f.name!r} ({why})",
                             key="parameters")
        self.engine_s += time.perf_counter() - t0
        self.evaluations += X.shape[0]
        self.batches += 1
        return np.column_stack([r.column(k) for k in f.targets])

    def evaluate(self, z: np.ndarray):
        key = z.tobytes()
        if key in self.cache:
            return self.cache[key]
        x = self.x0 + (z - 1.0) * self.s
        X, hp, hm = fd_points(x, self.s, self.lb, self.ub, self.rel_step)
        rs, Js, ys = [], [], []
        for f in self.flights:
            Y = self.values(f, X)
            sig = np.array([f.uncertainty[k] for k in f.targets])
            goal = np.array([f.targets[k] for k in f.targets])
            r = (Y[0] - goal) / sig
            rs.append(np.where(np.isfinite(r), r, FAILED_RESIDUAL))
            Js.append(fd_jacobian(Y, hp, hm) / sig[:, None])
            ys.append(Y[0])
        r = np.concatenate(rs)
        Jx = np.vstack(Js)                       # d r / d x
        self.cache = {key: (r, Jx * self.s[None, :], Jx, ys)}
        return self.cache[key]

    def fun(self, z):
        return self.evaluate(z)[0]

    def jac(self, z):
        return self.evaluate(z)[1]


def _compile(f: CampaignFlight, src) -> None:
    from lhvts.core.compile import compile_mission
    from lhvts.flight import resolve
    from lhvts.input import load_mission
    try:
        m = load_mission(f.mission, f.overrides)
    except InputError as exc:
        raise InputError(f"flight {f.name!r}: {exc}", file=src) from None
    f.compiled = compile_mission(resolve(m))


def _shared_bounds(camp: Campaign, flights) -> tuple[list, np.ndarray, np.ndarray, np.ndarray]:
    """The parameter groups, their start values and bounds: the campaign's bounds within every
    flight mission's own rules (``path_bounds``)."""
    from lhvts.input import path_bounds
    from lhvts.studies.batch import nominal_value
    groups, x0, lb, ub = [], [], [], []
    for text, p in camp.parameters.items():
        lo, hi = p["bounds"]
        for f in flights:
            for path in p["paths"]:
                try:
                    nominal_value(f.compiled, path)
                except InputError as exc:
                    raise InputError(f"flight {f.name!r}: {exc}", file=camp.source,
                                     key=f"parameters.{text}") from None
                a, b, ao, bo = path_bounds(f.compiled.mission, path)
                eps = 1e-9 * max(1.0, abs(a), abs(b) if math.isfinite(b) else 1.0)
                lo = max(lo, a + (eps if ao else 0.0))
                hi = min(hi, b - (eps if bo else 0.0))
        if not lo < hi:
            raise InputError(f"the bounds leave no room inside the missions' own ranges "
                             f"([{lo:g}, {hi:g}])", file=camp.source, key=f"parameters.{text}")
        start = p["start"] if p["start"] is not None else nominal_value(flights[0].compiled, p["paths"][0])
        groups.append(p["paths"])
        x0.append(min(max(start, lo), hi))
        lb.append(lo)
        ub.append(hi)
    return groups, np.array(x0), np.array(lb), np.array(ub)


def _check(camp: Campaign, fitted) -> None:
    if not camp.parameters:
        raise InputError("no shared parameters ([parameters] or --param)", file=camp.source,
                         key="parameters")
    if not fitted:
        raise InputError("no flight to fit (every flight is held_out)", file=camp.source, key="flight")
    from lhvts.studies.batch import FLAT
    for i, f in enumerate(camp.flights):
        if not f.targets:
            raise InputError(f"flight {f.name!r} has no targets", file=camp.source,
                             key=f"flight.{i}.targets")
        for k in f.targets:
            if k not in FLAT:
                raise InputError("unknown summary quantity (a flat summary key such as "
                                 "apogee.altitude_m)", file=camp.source, key=f"flight.{i}.targets.{k}")
    n_res = sum(len(f.targets) for f in fitted)
    if n_res < len(camp.parameters):
        raise InputError(f"{len(camp.parameters)} parameters but only {n_res} targets on the fitted "
                         "flights: the fit is underdetermined", file=camp.source, key="parameters")


def _default_sigma(f: CampaignFlight) -> list[str]:
    """Targets without an uncertainty get 1 % of the target (absolute 1 for a zero target)."""
    assumed = []
    for k, v in f.targets.items():
        if k not in f.uncertainty:
            f.uncertainty[k] = abs(v) * 0.01 if v != 0.0 else 1.0
            assumed.append(k)
    return assumed


def _fit(flights, groups, x0, lb, ub, threads, rel_step, max_evaluations):
    from scipy.optimize import least_squares
    s = np.where(x0 != 0.0, np.abs(x0), 1.0)
    prob = _CampaignProblem(flights, groups, x0, s, lb, ub, threads, rel_step)
    z_lb = np.where(np.isfinite(lb), 1.0 + (lb - x0) / s, -np.inf)
    z_ub = np.where(np.isfinite(ub), 1.0 + (ub - x0) / s, np.inf)
    sol = least_squares(prob.fun, np.ones_like(x0), jac=prob.jac, bounds=(z_lb, z_ub),
                        method="trf", x_scale=1.0, ftol=1e-10, xtol=1e-10, gtol=1e-10,
                        max_nfev=max_evaluations)
    x = np.clip(x0 + (sol.x - 1.0) * s, lb, ub)
    r, _, Jx, _ = prob.evaluate(1.0 + (x - x0) / s)
    return x, r, Jx, sol, prob


def _covariance(Jx: np.ndarray):
    """(sigma per parameter, correlation matrix) of the linearised fit, or None with a reason."""
    JtJ = Jx.T @ Jx
    if not np.all(np.isfinite(JtJ)) or np.linalg.matrix_rank(JtJ) < JtJ.shape[0]:
        return None, None, "the Jacobian is rank deficient: some parameters are not determined by the targets"
    cov = np.linalg.inv(JtJ)
    sig = np.sqrt(np.diag(cov))
    return sig, cov / np.outer(sig, sig), None


def _predict(flights, groups, x, threads) -> list[dict]:
    """Each flight flown with the parameter values x: its targets, values and errors."""
    from lhvts.studies.batch import run_batch
    out = []
    vals = {p: np.array([x[j]]) for j, g in enumerate(groups) for p in g}
    for f in flights:
        r = run_batch(f.compiled, vals, threads=threads)
        tg = {}
        for k, goal in f.targets.items():
            v = float(r.column(k)[0])
            ok = math.isfinite(v)
            tg[k] = {"target": goal, "value": v if ok else None,
                     "error": (v - goal) if ok else None,
                     "relative_error": ((v - goal) / abs(goal) if goal != 0.0 else None) if ok else None,
                     "sigma": f.uncertainty[k],
                     "normalised": (v - goal) / f.uncertainty[k] if ok else None}
        out.append({"name": f.name, "mission": f.mission, "held_out": f.held_out, "targets": tg})
    return out


def _error_stats(rows: list[dict]) -> dict:
    """Per target key: n, mean, RMS and worst of the errors (absolute, and relative where the
    target is not zero) over the flights in ``rows``."""
    keys = sorted({k for r in rows for k in r["targets"]})
    out = {}
    for k in keys:
        e = [r["targets"][k]["error"] for r in rows if k in r["targets"] and r["targets"][k]["error"] is not None]
        rel = [r["targets"][k]["relative_error"] for r in rows
               if k in r["targets"] and r["targets"][k]["relative_error"] is not None]
        out[k] = {"n": len(e)}
        for name, xs in (("error", e), ("relative_error", rel)):
            out[k][name] = ({"mean": float(np.mean(xs)), "rms": float(np.sqrt(np.mean(np.square(xs)))),
                             "worst": float(max(xs, key=abs))} if xs else None)
    return out


def calibrate_campaign(camp: Campaign, *, threads: int | None = None, rel_step: float = REL_STEP,
                       max_evaluations: int = 100, leave_one_out: bool = False) -> dict:
    """Fit the campaign's shared parameters on its fitted flights; report every flight's errors,
    the parameters with their uncertainties, and (``leave_one_out``) each fitted flight's error
    when it is left out of the fit."""
    from lhvts.studies.batch import ensure_batch_compiled
    fitted = [f for f in camp.flights if not f.held_out]
    _check(camp, fitted)
    assumed = {f.name: _default_sigma(f) for f in camp.flights}
    for f in camp.flights:
        _compile(f, camp.source)
    ensure_batch_compiled()
    groups, x0, lb, ub = _shared_bounds(camp, camp.flights)
    x, r, Jx, sol, prob = _fit(fitted, groups, x0, lb, ub, threads, rel_step, max_evaluations)
    sig, corr, why = _covariance(Jx)
    names = list(camp.parameters)
    rows = _predict(camp.flights, groups, x, threads)
    out = {
        "parameters": {n: {"paths": list(g), "value": float(x[j]), "start": float(x0[j]),
                           "sigma": None if sig is None else float(sig[j]),
                           "bounds": [float(lb[j]) if math.isfinite(lb[j]) else None,
                                      float(ub[j]) if math.isfinite(ub[j]) else None]}
                       for j, (n, g) in enumerate(zip(names, groups))},
        "correlation": None if corr is None else corr.tolist(),
        "uncertainty_note": why,
        "flights": rows,
        "assumed_uncertainty": {k: v for k, v in assumed.items() if v},
        "chi2": float(r @ r), "dof": int(r.size - x.size),
        "statistics": {"fitted": _error_stats([w for w in rows if not w["held_out"]]),
                       "held_out": _error_stats([w for w in rows if w["held_out"]])},
        "converged": bool(sol.success) and bool(np.all(np.abs(r) < FAILED_RESIDUAL)),
        "message": str(sol.message),
        "evaluations": prob.evaluations, "batches": prob.batches, "engine_s": prob.engine_s,
        "leave_one_out": None,
    }
    if leave_one_out:
        out["leave_one_out"] = _leave_one_out(fitted, groups, x0, lb, ub, threads, rel_step,
                                              max_evaluations, len(names))
    return out


def _leave_one_out(fitted, groups, x0, lb, ub, threads, rel_step, max_evaluations, n_par):
    if len(fitted) < 2:
        return {"rows": [], "statistics": None, "reason": "fewer than two fitted flights"}
    rows = []
    for f in fitted:
        rest = [g for g in fitted if g is not f]
        if sum(len(g.targets) for g in rest) < n_par:
            rows.append({"name": f.name, "targets": None,
                         "reason": "the other flights have fewer targets than parameters"})
            continue
        x, _, _, _, _ = _fit(rest, groups, x0, lb, ub, threads, rel_step, max_evaluations)
        pred = _predict([f], groups, x, threads)[0]
        pred["parameters"] = {",".join(g): float(x[j]) for j, g in enumerate(groups)}
        rows.append(pred)
    return {"rows": rows, "statistics": _error_stats([w for w in rows if w.get("targets")])}


@dataclass(frozen=True, eq=False)
class CampaignResult:
    """A campaign fit: ``parameters`` (group -> fitted value), ``converged``, and ``summary()``
    (the ``lhvts calibrate --campaign --json`` dict)."""

    parameters: dict
    converged: bool
    data: dict = None

    def summary(self) -> dict:
        import copy
        return copy.deepcopy(self.data)

    def errors(self, held_out: bool = True) -> dict:
        """Error statistics per target key of the held-out (or the fitted) flights."""
        return self.summary()["statistics"]["held_out" if held_out else "fitted"]


def run_campaign(campaign, *, mission: str | None = None, threads: int | None = None,
                 leave_one_out: bool = False, max_evaluations: int = 100) -> CampaignResult:
    """``campaign``: a campaign file's path, or the same content as a dict ({"parameters": ...,
    "flight": [...]}); ``mission``: the mission of flights that name none."""
    if isinstance(campaign, Campaign):
        camp = campaign
    elif isinstance(campaign, dict):
        camp = campaign_from_dict(campaign, None, mission)
    else:
        camp = load_campaign(campaign, mission)
    d = calibrate_campaign(camp, threads=threads, leave_one_out=leave_one_out,
                           max_evaluations=max_evaluations)
    return CampaignResult({k: p["value"] for k, p in d["parameters"].items()}, d["converged"], d)
