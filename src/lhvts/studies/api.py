"""The Python API of the studies: :func:`sweep`, :func:`montecarlo`, :func:`calibrate` and
:func:`size_payload`, each returning a result object with ``.to_pandas()`` (one row per flight
flown) and ``.summary()`` (the dict that the command's ``--json`` prints).

They wrap the study code the commands use (``lhvts.studies.sweep``, ``.montecarlo``,
``.calibrate``, ``.sizing``), so a study gives the same numbers from Python and from the
command line. ``mission`` is a built-in name, a mission file path or a :class:`lhvts.spec.Mission`;
``overrides`` are ``--set`` overrides, as ``"PATH=VALUE"`` strings or a dict {path: value}.
Bad input raises :class:`lhvts.errors.InputError` (the command line's exit code 2).

>>> import lhvts
>>> fast = {"integrator.method": "adaptive"}          # ~1 ms a flight instead of ~25 ms (RK4)
>>> r = lhvts.sweep("vsb30-v07", "event.1.value", "14:16:1", overrides=fast)
>>> [round(km) for km in r["impact.downrange_m"] / 1e3]    # S30 ignition at 14, 15, 16 s
[150, 154, 157]
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from lhvts.errors import InputError
from lhvts.spec import Mission
from lhvts.studies.montecarlo import MonteCarloResult

__all__ = ["sweep", "montecarlo", "calibrate", "size_payload", "SweepResult", "MonteCarlo",
           "CalibrationResult", "SizingResult"]


# ---------------------------------------------------------------------------------------------
# Inputs

def _mission(mission, overrides, allow_code: bool = False) -> Mission:
    """A validated Mission from a name, a path or a Mission, with the overrides applied;
    ``allow_code``: its routines may run (docs/routines.md)."""
    if isinstance(mission, Mission) and overrides and mission.raw is None:
        raise InputError("overrides need a mission read from a file (this Mission has no raw "
                         "TOML to apply them to)", key="overrides")
    _check_type(mission)
    from lhvts.flight import resolve
    m = resolve(mission, _overrides(overrides), allow_code=allow_code)
    from lhvts.input import check_code_allowed
    check_code_allowed(m)
    return m


def _check_type(mission) -> None:
    if not isinstance(mission, (Mission, str, Path)):
        raise InputError(f"expected a built-in mission name, a mission file path or a "
                         f"lhvts.spec.Mission, got {type(mission).__name__}", key="mission")


def _overrides(overrides):
    if overrides is None:
        return ()
    if isinstance(overrides, str):          # one "PATH=VALUE"
        return [overrides]
    return overrides if isinstance(overrides, Mapping) else list(overrides)


def _override_text(path, value) -> str:
    """One dict override as the ``--set PATH=VALUE`` text that parses back to the same value."""
    if isinstance(value, (bool, np.bool_)):
        text = "true" if value else "false"
    elif isinstance(value, (int, np.integer)):
        text = str(int(value))
    elif isinstance(value, (float, np.floating)):
        text = repr(float(value))
    elif isinstance(value, str):
        text = value
    else:
        import json
        text = json.dumps(value)
    return f"{path}={text}"


def _override_texts(overrides) -> list[str]:
    ov = _overrides(overrides)
    if isinstance(ov, Mapping):
        return [_override_text(k, v) for k, v in ov.items()]
    return [str(o) for o in ov]


def _mission_arg(mission) -> str:
    """How the command line names the mission (for the reproduce command)."""
    if isinstance(mission, Mission):
        return mission.source or mission.name
    return str(mission)


def _flat_rows(batch) -> dict[str, np.ndarray]:
    """Every flat summary quantity (``studies.batch.FLAT``) of a batch, per flight; the window's
    quantities only when the mission has a [window] (as in the sweep's rows)."""
    from lhvts.studies.batch import flat_keys
    has_window = batch.compiled.mission.window is not None
    return {k: batch.column(k) for k in flat_keys(batch.compiled)
            if has_window or not k.startswith("window.")}


def _failures(batch) -> np.ndarray:
    out = np.full(len(batch.status), None, dtype=object)
    for i, text in batch.failure_reasons():
        out[i] = text
    return out


# ---------------------------------------------------------------------------------------------
# Sweep

@dataclass(frozen=True, eq=False)
class SweepResult:
    """One flight per value of one parameter path. ``r[key]`` is a flat summary quantity
    (``"apogee.altitude_m"``, ...) as an array over the values (NaN where it does not occur or
    the flight failed)."""

    param: str
    mission: str
    values: np.ndarray
    data: dict = None         # the study's dict (lhvts.studies.sweep.sweep)

    def __getitem__(self, key: str) -> np.ndarray:
        rows = self.data["results"]
        if rows and key not in rows[0]:
            import difflib
            near = difflib.get_close_matches(key, list(rows[0]), n=1)
            raise InputError("unknown summary quantity" + (f"; did you mean {near[0]!r}?" if near
                                                           else ""), key=key)
        return np.array([np.nan if r[key] is None else r[key] for r in rows], dtype=float)

    def to_pandas(self):
        """One row per value: the value (column named by the path), ``ok``, ``failure`` and
        every flat summary quantity (NaN where absent)."""
        import pandas as pd
        rows = self.data["results"]
        cols: dict[str, Any] = {self.param: self.values.copy(),
                                "ok": np.array([r["ok"] for r in rows], dtype=bool),
                                "failure": np.array([r["failure"] for r in rows], dtype=object)}
        for key in (rows[0] if rows else {}):
            if key not in ("value", "ok", "failure"):
                cols[key] = self[key]
        return pd.DataFrame(cols)

    def summary(self) -> dict:
        """The ``lhvts sweep --json`` object: ``param``, ``values``, ``results``, ``mission``,
        ``method`` (the integrator flown: the mission's own), ``evaluations``, ``engine_s``."""
        import copy
        keys = ("param", "values", "results", "mission", "method", "evaluations", "engine_s")
        return {k: copy.deepcopy(self.data[k]) for k in keys}


def sweep(mission, param: str, values, *, overrides=(), threads: int | None = None,
          allow_code: bool = False) -> SweepResult:
    """Fly one flight per value of the parameter path ``param`` (one batch call), as
    ``lhvts sweep MISSION --param PARAM --values ...``.

    ``values``: numbers (any sequence or array) or the command's ``"START:STOP:STEP"`` text
    (STOP included when it lands on the grid). ``threads``: numba threads (default: all cores).
    The flights use the mission's own integrator (``overrides={"integrator.method":
    "adaptive"}`` for the fast one); :func:`montecarlo` flies the adaptive one by default.

    >>> import lhvts
    >>> r = lhvts.sweep("vsb30-v07", "launch.elevation_deg", [85.0, 86.0],
    ...                 overrides=["integrator.method=adaptive"])
    >>> df = r.to_pandas()
    >>> list(df["launch.elevation_deg"]), bool(df["ok"].all())
    ([85.0, 86.0], True)
    >>> bool(r["impact.downrange_m"][0] > r["impact.downrange_m"][1])  # steeper: shorter range
    True
    >>> r.summary()["param"]
    'launch.elevation_deg'
    """
    from lhvts.core.compile import compile_mission
    from lhvts.studies.sweep import parse_values, sweep as _sweep
    if isinstance(values, str):
        values = parse_values(values)
    try:
        vals = np.asarray(values, dtype=float).ravel()
    except (TypeError, ValueError):
        raise InputError(f"expected numbers or 'START:STOP:STEP', got {values!r}",
                         key="values") from None
    m = _mission(mission, overrides, allow_code)
    data = _sweep(compile_mission(m), param, vals, threads=threads)
    return SweepResult(data["param"], data["mission"], np.array(data["values"]), data)


# ---------------------------------------------------------------------------------------------
# Monte Carlo

@dataclass(frozen=True, eq=False)
class MonteCarlo(MonteCarloResult):
    """N dispersed flights (a :class:`lhvts.studies.montecarlo.MonteCarloResult`: ``column``,
    ``samples``, ``failures``, ``sensitivity`` ...) with the API's ``to_pandas`` and
    ``summary``."""

    def to_pandas(self):
        """One row per flight, in flight order: ``flight``, the sampled parameters, every flat
        summary quantity, burnout times, ``status`` and ``failure_reason`` (the command's
        ``flights.parquet``)."""
        return self.table()

    def summary(self) -> dict:
        """The ``lhvts montecarlo --json`` object (``statistics.json``): ``runs``, ``seed``,
        ``failed_runs``, statistics of the summary quantities, ``window_probability``,
        ``sensitivity``...; only ``execution`` differs between identical studies."""
        return self.statistics()


def montecarlo(mission, n: int, seed: int = 0, *, overrides=(), method: str | None = None,
               workers: int | None = None, scheduler: str | None = None,
               chunk: int | None = None, progress: bool = False,
               allow_code: bool = False) -> MonteCarlo:
    """Fly ``n`` dispersed flights of the mission's ``[dispersion]``, as ``lhvts montecarlo
    MISSION -n N --seed SEED``: flight i depends only on (seed, i), whatever ``workers`` (numba
    threads) or ``scheduler`` (a Dask scheduler address) fly it.

    ``method``: the integrator of the flights; by default the command's choice, "adaptive"
    (~35x faster than RK4 at 0.01 s), unless ``overrides`` set ``integrator.method``.

    >>> import lhvts
    >>> mc = lhvts.montecarlo("vsb30-v07", n=20, seed=1)
    >>> len(mc.to_pandas()), mc.summary()["runs"], mc.summary()["failed_runs"]
    (20, 20, 0)
    >>> s = mc.summary()["impact_downrange_m"]
    >>> bool(130e3 < s["p05"] < s["p50"] < s["p95"] < 180e3)     # range [m], nominal 153.6 km
    True
    """
    from lhvts.studies.montecarlo import DEFAULT_METHOD, prepare, run_montecarlo
    ov = _overrides(overrides)
    names = ov.keys() if isinstance(ov, Mapping) else [str(o).partition("=")[0] for o in ov]
    if method is None and "integrator.method" not in (str(k).strip() for k in names):
        method = DEFAULT_METHOD
    _check_type(mission)
    m = prepare(mission if isinstance(mission, Mission) else str(mission), ov, method,
                allow_code=allow_code)
    r = run_montecarlo(m, n, seed, workers=workers, scheduler=scheduler, chunk=chunk,
                       progress=progress)
    return MonteCarlo(**{f.name: getattr(r, f.name) for f in fields(MonteCarloResult)})


# ---------------------------------------------------------------------------------------------
# Calibration

@dataclass(frozen=True, eq=False)
class CalibrationResult:
    """The fitted parameters (``parameters``: path -> value) and how well the targets are met
    (``summary()["targets"]``); ``success`` is False when the solver stopped without converging
    (the command's exit code 1), the best point found is still reported."""

    mission: str
    parameters: dict
    success: bool
    data: dict = None            # the study's dict (lhvts.studies.calibrate.calibrate)
    command: str = ""            # the `lhvts run ... --set` line that flies the fitted values
    flights: tuple = ()          # (X, BatchResult) per batch, in order
    groups: tuple = ()           # the parameter groups (paths sharing one value)

    def to_pandas(self):
        """One row per flight of the fit, in the order flown: ``batch``, ``point`` (True: the
        evaluation point, False: a finite-difference neighbour), the value of every parameter
        path, every flat summary quantity, ``ok`` and ``failure``."""
        import pandas as pd
        frames = []
        for b, (X, batch) in enumerate(self.flights):
            cols: dict[str, Any] = {"batch": np.full(len(X), b, dtype=np.int64),
                                    "point": np.arange(len(X)) == 0}
            for j, group in enumerate(self.groups):
                for p in group:
                    cols[p] = X[:, j]
            cols.update(_flat_rows(batch))
            cols["ok"] = np.asarray(batch.ok)
            cols["failure"] = _failures(batch)
            frames.append(pd.DataFrame(cols))
        return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()

    def summary(self) -> dict:
        """The ``lhvts calibrate --json`` object: ``parameters``, ``targets`` (per key:
        ``target``, ``value``, ``residual``, ``weight``), ``evaluations``, ``success``,
        ``message``, ``start``, ``batches``, ``engine_s``, ``command``."""
        import copy
        keys = ("parameters", "targets", "evaluations", "success", "message", "start", "batches",
                "engine_s")
        return {**{k: copy.deepcopy(self.data[k]) for k in keys}, "command": self.command}


def _targets(targets):
    """Targets as the command's ``KEY=VALUE[@WEIGHT]`` strings: a dict {key: value} or
    {key: (value, weight)}, one string, or a list of strings."""
    if isinstance(targets, str):
        return [targets]
    if isinstance(targets, Mapping):
        out = []
        for k, v in targets.items():
            if isinstance(v, (tuple, list)) and len(v) == 2:
                out.append(f"{k}={float(v[0])!r}@{float(v[1])!r}")
            else:
                try:
                    out.append(f"{k}={float(v)!r}")
                except (TypeError, ValueError):
                    raise InputError(f"expected a number or (value, weight), got {v!r}",
                                     key=f"targets[{k!r}]") from None
        return out
    return list(targets)


def calibrate(mission=None, params=(), targets=(), *, overrides=(), threads: int | None = None,
              max_evaluations: int = 100, allow_code: bool = False, campaign=None,
              leave_one_out: bool = False):
    """Fit parameter paths so that the flight's summary matches targets, as ``lhvts calibrate
    MISSION --param ... --target ...`` (weighted least squares on relative residuals, the
    Jacobian by central differences flown in one batch).

    ``params``: a path, or a list of paths; ``"A,B"`` gives two paths one fitted value.
    ``targets``: {summary key: value} (or {key: (value, weight)}), or ``"KEY=VALUE[@WEIGHT]"``
    strings; keys are flat summary quantities such as ``"apogee.altitude_m"``.

    >>> import lhvts
    >>> r = lhvts.calibrate("vsb30-v07", "launch.elevation_deg", {"apogee.altitude_m": 250e3},
    ...                     overrides={"integrator.method": "adaptive"})
    >>> r.success, round(r.parameters["launch.elevation_deg"], 2)    # from 85.7347
    (True, 84.96)
    >>> abs(r.summary()["targets"]["apogee.altitude_m"]["residual"]) < 1e-6
    True
    >>> df = r.to_pandas()
    >>> len(df) == r.summary()["evaluations"], list(df.columns[:3])
    (True, ['batch', 'point', 'launch.elevation_deg'])

    ``campaign``: a campaign file (or its content as a dict) instead of mission, params and
    targets: shared parameters fitted to several flights, held-out flights' errors, and with
    ``leave_one_out`` each fitted flight predicted by a fit without it; returns a
    ``lhvts.studies.campaign.CampaignResult`` (docs/api.md, "Campaigns").
    """
    if campaign is not None:      # several flights: lhvts.studies.campaign
        from lhvts.studies.campaign import run_campaign
        if params or targets or overrides:
            raise InputError("with campaign=, the parameters, targets and overrides are the "
                             "campaign's (give them in it)", key="campaign")
        return run_campaign(campaign, mission=mission, threads=threads,
                            leave_one_out=leave_one_out, max_evaluations=max_evaluations)
    if mission is None:
        raise InputError("give a mission (or campaign=)", key="mission")
    from lhvts.core.compile import compile_mission
    from lhvts.studies.calibrate import calibrate as _calibrate, parse_params, reproduce_command
    m = _mission(mission, overrides, allow_code)
    c = compile_mission(m)
    params = [params] if isinstance(params, str) else list(params)
    record: list = []
    data = _calibrate(c, params, _targets(targets), threads=threads,
                      max_evaluations=max_evaluations, record=record)
    command = reproduce_command(_mission_arg(mission), _override_texts(overrides),
                                data["parameters"])
    return CalibrationResult(m.name, dict(data["parameters"]), bool(data["success"]), data,
                             command, tuple(record), tuple(parse_params(params, c)))


# ---------------------------------------------------------------------------------------------
# Payload sizing

@dataclass(frozen=True, eq=False)
class SizingResult:
    """The heaviest payload (``max_payload_kg``, the last stage's inert mass) for which the
    vehicle still reaches ``mach`` when it descends through ``altitude_m`` on re-entry."""

    mission: str
    max_payload_kg: float
    mach_at_altitude: float
    data: dict = None            # the study's dict (lhvts.studies.sizing.size_payload)
    flights: tuple = ()          # (integrator, masses, BatchResult) per batch, in order

    def to_pandas(self):
        """One row per flight of the search, in the order flown: ``batch``, ``integrator``
        ("adaptive scout" flights only place the mission's own), the payload mass (column named
        by its path), ``reaches`` (Mach at the altitude >= the target), every flat summary
        quantity (the window's with ``window.altitude_max_m`` = the altitude: so
        ``window.mach_at_altitude_max`` is the Mach number there), ``ok`` and ``failure``."""
        import pandas as pd
        frames = []
        path = self.data["payload_path"]
        for b, (label, masses, batch) in enumerate(self.flights):
            cols: dict[str, Any] = {"batch": np.full(len(masses), b, dtype=np.int64),
                                    "integrator": [label] * len(masses), path: masses}
            flat = _flat_rows(batch)
            mach = flat["window.mach_at_altitude_max"]
            with np.errstate(invalid="ignore"):
                cols["reaches"] = np.isfinite(mach) & (mach >= self.data["mach"])
            cols.update(flat)
            cols["ok"] = np.asarray(batch.ok)
            cols["failure"] = _failures(batch)
            frames.append(pd.DataFrame(cols))
        return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()

    def summary(self) -> dict:
        """The ``lhvts size-payload --json`` object: ``max_payload_kg``, ``mach_at_altitude``,
        ``altitude_m``, ``mach``, ``evaluations``, ``engine_s``."""
        return {k: self.data[k] for k in ("max_payload_kg", "mach_at_altitude", "altitude_m",
                                          "mach", "evaluations", "engine_s")}


def size_payload(mission, mach: float = 6.8, altitude_m: float = 30000.0, *, overrides=(),
                 threads: int | None = None, tol_kg: float = 0.01,
                 allow_code: bool = False) -> SizingResult:
    """The heaviest payload that still reaches ``mach`` when descending through ``altitude_m``
    on re-entry, to ``tol_kg`` on the reaching side, as ``lhvts size-payload MISSION --mach M
    --altitude-m H``.

    >>> import lhvts
    >>> r = lhvts.size_payload("vsb30-v07", mach=6.8, altitude_m=30000.0,
    ...                        overrides={"integrator.method": "adaptive"})
    >>> round(r.max_payload_kg), bool(r.mach_at_altitude >= 6.8)
    (400, True)
    >>> df = r.to_pandas()
    >>> len(df) == r.summary()["evaluations"], bool(df["reaches"].any() and not df["reaches"].all())
    (True, True)
    """
    from lhvts.core.compile import compile_mission
    from lhvts.studies.sizing import size_payload as _size
    m = _mission(mission, overrides, allow_code)
    record: list = []
    data = _size(compile_mission(m), mach, altitude_m, threads=threads, tol_kg=tol_kg,
                 record=record)
    return SizingResult(m.name, float(data["max_payload_kg"]), float(data["mach_at_altitude"]),
                        data, tuple(record))
