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


WARNINGS = (
    (1, "rail exit speed below 15 m/s: the vehicle may not be stable off the rail"),
    (2, "angle of attack beyond the alpha range of the aerodynamic tables (values clamped)"),
    (4, "Mach number beyond the CD/CL table (values clamped at the last Mach)"),
    (8, "the flight leaves the atmosphere model's top (density 0 above it)"),
)


def warnings_of(S) -> list[str]:
    w = int(S[L.Y_WARN]) if math.isfinite(S[L.Y_WARN]) else 0
    return [text for bit, text in WARNINGS if w & bit]


def summary_dict(name: str, S: np.ndarray, stage_names, has_window: bool, engine_s: float | None,
                 method: str) -> dict:
    """The JSON summary (mission-format.md) from the engine's summary vector. Absent: None."""

    def extreme(i):
        return {"value_Pa" if i in (L.Y_QA_V, L.Y_QD_V) else "value": _num(S[i]),
                "time_s": _num(S[i + 1]), "altitude_m": _num(S[i + 2])}

    out = {
        "mission": name,
        "apogee": {"altitude_m": _num(S[L.Y_APO_ALT]), "time_s": _num(S[L.Y_APO_T]),
                   "downrange_m": _num(S[L.Y_APO_DR])},
        "impact": {"time_s": _num(S[L.Y_IMP_T]), "downrange_m": _num(S[L.Y_IMP_DR])},
        "max_dynamic_pressure_ascent": extreme(L.Y_QA_V),
        "max_dynamic_pressure_descent": extreme(L.Y_QD_V),
        "max_mach_ascent": extreme(L.Y_MA_V),
        "max_mach_descent": extreme(L.Y_MD_V),
        "final": {"time_s": _num(S[L.Y_F_T]), "altitude_m": _num(S[L.Y_F_ALT]),
                  "downrange_m": _num(S[L.Y_F_DR]), "velocity_east_mps": _num(S[L.Y_F_VE]),
                  "velocity_up_mps": _num(S[L.Y_F_VU]), "mass_kg": _num(S[L.Y_F_MASS])},
        "rail_exit": {"time_s": _num(S[L.Y_RAIL_T]), "speed_mps": _num(S[L.Y_RAIL_V])},
        "burnouts": {},
    }
    for k, nm in enumerate(stage_names):
        b = L.NY_G + k * L.B_N
        if math.isfinite(S[b + L.B_T]):
            out["burnouts"][nm] = {"time_s": _num(S[b + L.B_T]), "altitude_m": _num(S[b + L.B_ALT]),
                                   "speed_air_mps": _num(S[b + L.B_V]), "mach": _num(S[b + L.B_MACH]),
                                   "downrange_m": _num(S[b + L.B_DR]), "mass_kg": _num(S[b + L.B_MASS])}
    if has_window:
        if math.isfinite(S[L.Y_W_T0]):
            out["window"] = {"descent": {"altitude_top_m": _num(S[L.Y_W_TOP]),
                                         "altitude_bottom_m": _num(S[L.Y_W_BOT]),
                                         "time_start_s": _num(S[L.Y_W_T0]),
                                         "time_end_s": _num(S[L.Y_W_T1])}}
        else:
            out["window"] = {"descent": None}
        out["window"]["mach_at_altitude_max"] = _num(S[L.Y_W_MACH_AT])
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
