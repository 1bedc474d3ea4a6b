"""The result of a flight: the time history (layout.COLUMNS), the event log and the summary."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from lhvts.core import layout as L


def _num(x):
    x = float(x)
    return None if not math.isfinite(x) else x


WARNINGS = L.WARNING_TEXT


def warnings_of(S) -> list[str]:
    w = int(S[L.Y_WARN]) if math.isfinite(S[L.Y_WARN]) else 0
    return [text for bit, text in WARNINGS if w & bit]


def _nested(S, keys: dict[str, int], base: int = 0) -> dict:
    """A nested dict of summary values from dotted keys (``apogee.altitude_m`` -> S index)."""
    out: dict = {}
    for key, i in keys.items():
        *parents, leaf = key.split(".")
        d = out
        for p in parents:
            d = d.setdefault(p, {})
        d[leaf] = _num(S[base + i])
    return out


def summary_dict(name: str, S: np.ndarray, stage_names, has_window: bool, engine_s: float | None,
                 method: str) -> dict:
    """The JSON summary from the engine's summary vector, laid out by the registry's summary
    keys (``lhvts.core.registry.SUMMARY``). Absent: None."""
    body = _nested(S, L.SUMMARY_KEYS)
    window = body.pop("window")
    body.pop("cost")                  # rebuilt below with the run's own fields
    out = {"mission": name, **body, "burnouts": {}}
    for k, nm in enumerate(stage_names):
        b = L.NY_G + k * L.B_N
        if math.isfinite(S[b + L.B_T]):
            out["burnouts"][nm] = _nested(S, L.BURNOUT_KEYS, b)
    if has_window:
        out["window"] = {"descent": window["descent"] if math.isfinite(S[L.Y_W_T0]) else None,
                         "mach_at_altitude_max": window["mach_at_altitude_max"]}
    out["warnings"] = warnings_of(S)
    out["cost"] = {"steps": int(S[L.Y_STEPS]), "rhs_calls": int(S[L.Y_RHS]),
                   "engine_s": engine_s, "method": method}
    return out


@dataclass(frozen=True)
class Trajectory:
    """An immutable flight result. ``columns`` maps names of layout.COLUMNS to read-only arrays
    (``phase`` holds dynamics names); ``events`` lists what fired, in order."""

    mission_name: str
    columns: MappingProxyType
    events: tuple
    summary_data: dict = field(repr=False)

    def __getitem__(self, name: str) -> np.ndarray:
        return self.columns[name]

    def summary(self) -> dict:
        import copy
        return copy.deepcopy(self.summary_data)

    def to_pandas(self):
        import pandas as pd
        return pd.DataFrame({k: np.asarray(v) for k, v in self.columns.items()})


def make_trajectory(name: str, rows: np.ndarray, log_t, log_e, event_labels, summary: dict) -> Trajectory:
    cols = {}
    for j, c in enumerate(L.COLUMNS):
        a = np.array(rows[:, j], copy=True)
        if c in ("phase",):
            a = np.array([L.DYNAMICS_NAMES[int(v)] for v in a], dtype=object)
        elif c == "stage":
            a = a.astype(np.int64)
        a.setflags(write=False)
        cols[c] = a
    events = tuple({"time_s": float(t), "event": event_labels[int(e)]} for t, e in zip(log_t, log_e))
    return Trajectory(name, MappingProxyType(cols), events, summary)
