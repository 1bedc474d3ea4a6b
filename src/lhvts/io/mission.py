"""Mission files: TOML -> validated :class:`lhvts.spec.Mission`.

The file format is the contract in ``docs/mission-reference.md``. Every problem in a mission file is
reported as one :class:`~lhvts.errors.InputError` naming the file, the dotted key and what is
wrong (``stage.S31.motor.propellant_mass_kg: must be > 0 (got -5)``); nothing a user can write
makes this module raise anything else.

Public functions
----------------
- :func:`load_mission` -- a path or a built-in name (plus ``--set`` overrides) -> Mission
- :func:`mission_from_dict` -- the validation proper, on a raw TOML dict
- :func:`builtin_missions` -- name -> (path, one-line description)
- :func:`get_path`, :func:`set_path`, :func:`numeric_paths` -- parameter paths
  (``launch.elevation_deg``, ``stage.S31.motor.thrust_scale``, ``event.2.delay_s``,
  ``event.1.value``: the number in ``when = "time:15"``, ``event.2.do.2``: the value of the
  event's third action ``"pitch_rate_dps:-0.3"`` ...)
- :func:`apply_overrides`, :func:`parse_override`, :func:`parse_value` -- ``--set PATH=VALUE``
- :func:`input_hash` -- sha256 of the raw dict and every table file it references

Parameter paths address the value written in the file or, where the key is absent from a
section that applies, its default (``stage.S31.motor.thrust_scale`` is 1.0 when not written).
"""

from __future__ import annotations

import copy
import csv
import difflib
import hashlib
import json
import math
import numbers
import operator
import re
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterable, Iterator, Mapping

import numpy as np

from lhvts import spec
from lhvts.errors import InputError
from lhvts.geography import polygon_problem
from lhvts.core.tablepack import check_breakpoints, check_values

RK4_STEP_MAX_S = 1.0      # the longest fixed step accepted (the adaptive first step may be longer)
BUILTIN_DIR = Path(__file__).resolve().parent.parent / "builtin"
DEFAULT_MISSION = "vsb30-v07"

__all__ = [
    "BUILTIN_DIR", "DEFAULT_MISSION", "load_mission", "mission_from_dict", "builtin_missions",
    "builtin_path", "get_path", "set_path", "numeric_paths", "apply_overrides", "parse_override",
    "parse_value", "input_hash", "check_mission", "check_path_used", "path_rule", "path_bounds",
    "sample_violations",
]


# ---------------------------------------------------------------------------------------------
# The schema: every key of every section, with its type, default and range

_REQ = object()       # required key
_PRESENT = object()   # "needs" marker: the selector key must be present


@dataclass(frozen=True)
class _Key:
    kind: str                          # number | integer | string | boolean | table | section | list
    default: Any = None                # _REQ: required; None: optional, no default
    ranges: tuple[str, ...] = ()       # e.g. (">0", "<=90")
    choices: tuple[str, ...] = ()      # allowed strings
    needs: tuple[str, Any] | None = None  # (selector, value): only used when selector == value


_SCALAR = ("number", "integer", "string", "boolean")


def _dflt(cls, name):
    return cls.__dataclass_fields__[name].default


def _num(cls, name, *ranges, needs=None, required=False):
    return _Key("number", _REQ if required else _dflt(cls, name), ranges, needs=needs)


def _choice(cls, name, *choices):
    return _Key("string", _dflt(cls, name), choices=choices)


_E, _L, _I, _N = spec.Environment, spec.Launch, spec.InitialState, spec.Integrator
_M, _A = spec.Motor, spec.Aero

_SCHEMA: dict[str, dict[str, _Key]] = {
    "mission": {
        "name": _Key("string"),
        "description": _Key("string", ""),
    },
    "environment": {
        "earth": _choice(_E, "earth", "wgs84", "sphere"),
        "radius_m": _num(_E, "radius_m", ">0", needs=("earth", "sphere")),
        "gravity": _choice(_E, "gravity", "j2", "point_mass", "constant"),
        "g0_mps2": _num(_E, "g0_mps2", ">=0", needs=("gravity", "constant")),   # 0: no gravity
        "rotation": _Key("boolean", _dflt(_E, "rotation")),
        "atmosphere": _choice(_E, "atmosphere", "us1962", "us1976", "nrlmsise00", "exponential",
                              "none"),
        "rho0_kgpm3": _num(_E, "rho0_kgpm3", ">0", needs=("atmosphere", "exponential")),
        "scale_height_m": _num(_E, "scale_height_m", ">0", needs=("atmosphere", "exponential")),
        "wind": _Key("table"),
        "wind_north": _Key("table"),
        "sounding": _Key("string"),
        "wind_scale": _num(_E, "wind_scale", ">=0"),
        "wind_bias_east_mps": _num(_E, "wind_bias_east_mps", ">=-200", "<=200"),
        "wind_bias_north_mps": _num(_E, "wind_bias_north_mps", ">=-200", "<=200"),
        "ground_altitude_m": _num(_E, "ground_altitude_m", ">=-500", "<=9000"),
        "date_utc": _Key("string", needs=("atmosphere", "nrlmsise00")),
        "f107_sfu": _num(_E, "f107_sfu", ">=50", "<=400", needs=("atmosphere", "nrlmsise00")),
        "f107a_sfu": _num(_E, "f107a_sfu", ">=50", "<=400", needs=("atmosphere", "nrlmsise00")),
        "ap_index": _num(_E, "ap_index", ">=0", "<=400", needs=("atmosphere", "nrlmsise00")),
        "density_scale": _num(_E, "density_scale", ">0", "<=10"),
        "temperature_offset_K": _num(_E, "temperature_offset_K", ">=-100", "<=100"),
    },
    "launch": {
        "altitude_m": _num(_L, "altitude_m", ">=0"),
        "elevation_deg": _num(_L, "elevation_deg", ">0", "<=90"),
        "rail_length_m": _num(_L, "rail_length_m", ">=0"),
        "direction": _choice(_L, "direction", "east", "west"),
        "latitude_deg": _num(_L, "latitude_deg", ">=-90", "<=90"),
        "longitude_deg": _num(_L, "longitude_deg", ">=-180", "<=360"),
        "azimuth_deg": _num(_L, "azimuth_deg", ">=-360", "<=720"),
        "hold_attitude_until_speed_mps": _num(_L, "hold_attitude_until_speed_mps", ">=0",
                                              "<=1000"),
        # the launcher's limits (wind weighting's Go/No-Go); they do not change a flight
        "elevation_min_deg": _num(_L, "elevation_min_deg", ">0", "<=90"),
        "elevation_max_deg": _num(_L, "elevation_max_deg", ">0", "<=90"),
        "azimuth_min_deg": _num(_L, "azimuth_min_deg", ">=-360", "<=720"),
        "azimuth_max_deg": _num(_L, "azimuth_max_deg", ">=-360", "<=720"),
    },
    "initial_state": {
        "altitude_m": _num(_I, "altitude_m", ">=0"),
        "velocity_east_mps": _num(_I, "velocity_east_mps"),
        "velocity_up_mps": _num(_I, "velocity_up_mps"),
        "speed_mps": _num(_I, "speed_mps", ">=0"),
        "mach": _num(_I, "mach", ">=0"),
        "flight_path_angle_deg": _num(_I, "flight_path_angle_deg", ">=-90", "<=90"),
        "elevation_deg": _num(_I, "elevation_deg", ">-180", "<=180"),
        "alpha_deg": _num(_I, "alpha_deg", ">-90", "<90"),
        "dynamics": _choice(_I, "dynamics", "turning", "free", "program", "rigid"),
        "pitch_rate_dps": _num(_I, "pitch_rate_dps"),
        "yaw_rate_dps": _num(_I, "yaw_rate_dps", needs=("dynamics", "rigid")),
        "roll_rate_dps": _num(_I, "roll_rate_dps", needs=("dynamics", "rigid")),
        "direction": _choice(_I, "direction", "east", "west"),
        "velocity_north_mps": _num(_I, "velocity_north_mps"),
        "latitude_deg": _num(_I, "latitude_deg", ">=-90", "<=90"),
        "longitude_deg": _num(_I, "longitude_deg", ">=-180", "<=360"),
        "heading_deg": _num(_I, "heading_deg", ">=-360", "<=720"),
    },
    "integrator": {
        "method": _choice(_N, "method", "rk4", "adaptive"),
        "step_s": _num(_N, "step_s", ">0", "<=10"),
        "output_step_s": _num(_N, "output_step_s", ">0", "<=100"),
        "max_time_s": _num(_N, "max_time_s", ">0", "<=1e6"),
        "rtol": _num(_N, "rtol", ">0", "<=0.001"),
        "atol": _num(_N, "atol", ">0"),
        "max_steps": _Key("integer", _dflt(_N, "max_steps"), (">0",)),
    },
    "dynamics": {
        "turning_frame": _choice(spec.Dynamics, "turning_frame", "weathercock", "air", "inertial",
                                 "trim"),
        "turning_scheme": _choice(spec.Dynamics, "turning_scheme", "paper", "continuous"),
        "after_rail": _choice(spec.Dynamics, "after_rail", "turning", "rigid"),
    },
    "stage": {
        "name": _Key("string", _REQ),
        "inert_mass_kg": _Key("number", _REQ, (">0",)),
        "motor": _Key("section"),
        "aero": _Key("section"),
        # issue 12 item 4: recovery
        "recovery": _Key("tables"),
        "aero_config": _Key("tables"),
        "mass_properties": _Key("section"),          # the rigid model
        "geometry": _Key("section"),                 # stability from geometry (io/geometry.py)
    },
    "mass_properties": {
        "cg_m": _Key("number", _REQ, (">=0",)),
        "inertia_transverse_kgm2": _Key("number", _REQ, (">=0",)),
        "inertia_axial_kgm2": _Key("number", _REQ, (">0",)),
    },
    "motor": {
        "thrust": _Key("table"),
        "constant_thrust_N": _Key("number", None, (">0",)),
        "thrust_is_vacuum": _Key("boolean", _dflt(_M, "thrust_is_vacuum")),
        "nozzle_exit_area_m2": _num(_M, "nozzle_exit_area_m2", ">=0"),
        "reference_pressure_Pa": _num(_M, "reference_pressure_Pa", ">=0",
                                      needs=("thrust_is_vacuum", False)),
        "motor_case_in_inert": _Key("boolean", _dflt(_M, "motor_case_in_inert")),
        "propellant_mass_kg": _Key("number", None, (">0",)),
        "isp_s": _num(_M, "isp_s", ">0"),
        "isp_g0_mps2": _num(_M, "isp_g0_mps2", ">0", needs=("isp_s", _PRESENT)),
        "thrust_scale": _num(_M, "thrust_scale", ">0"),
        "propellant_remaining": _Key("table"),
        # the rigid model: the propellant's centre of mass and full inertia
        "propellant_cg_m": _num(_M, "propellant_cg_m", ">=0"),
        "propellant_inertia_transverse_kgm2": _num(_M, "propellant_inertia_transverse_kgm2",
                                                   ">=0"),
        "propellant_inertia_axial_kgm2": _num(_M, "propellant_inertia_axial_kgm2", ">=0"),
        # thrust misalignment (its plane fixed in the body) and the nozzle exit's position
        "thrust_misalignment_deg": _num(_M, "thrust_misalignment_deg", ">=0", "<90"),
        "thrust_misalignment_roll_deg": _num(_M, "thrust_misalignment_roll_deg", ">=-360",
                                             "<=360"),
        "nozzle_m": _num(_M, "nozzle_m", ">=0"),
    },
    "aero": {
        "reference_area_m2": _Key("number", _REQ, (">0",)),
        "cd": _Key("table"),
        "cl": _Key("table"),
        "cd_power_on": _Key("table"),
        "cd_scale": _num(_A, "cd_scale", ">=0"),
        "cl_scale": _num(_A, "cl_scale", ">=0"),
        "cl_alpha_per_rad": _num(_A, "cl_alpha_per_rad"),
        # issue 14 item 4: heating (the topmost stage only)
        "nose_radius_m": _num(_A, "nose_radius_m", ">0"),
        "emissivity": _num(_A, "emissivity", ">0", "<=1", needs=("nose_radius_m", _PRESENT)),
        "sutton_graves_k": _num(_A, "sutton_graves_k", ">0", needs=("nose_radius_m", _PRESENT)),
        # the rigid model's stability: a number or a table vs Mach
        "cn_alpha_per_rad": _Key("coefficient"),
        "x_cp_m": _Key("coefficient"),
        "cm_q_per_rad": _Key("coefficient"),
        "reference_length_m": _num(_A, "reference_length_m", ">0"),
        # the rigid model's roll damping and forcing (a number or a table vs Mach), fin cant
        "roll_damping_per_rad": _Key("coefficient"),
        "roll_forcing_per_rad": _Key("coefficient"),
        "fin_cant_deg": _num(_A, "fin_cant_deg", ">-90", "<90"),
    },
    # issue 12 item 4: recovery
    "recovery": {
        "name": _Key("string", _REQ),
        "cds_m2": _Key("number", _REQ, (">0",)),
        "inflation_s": _Key("number", _dflt(spec.Recovery, "inflation_s"), (">=0",)),
        "reefing": _Key("tables"),
        "enabled": _Key("boolean", _dflt(spec.Recovery, "enabled")),
    },
    "reefing": {
        "cds_m2": _Key("number", _REQ, (">0",)),
        "duration_s": _Key("number", _REQ, (">0",)),
    },
    "aero_config": {
        "name": _Key("string", _REQ),
        "cd": _Key("table"),
        "cl": _Key("table"),
        "cd_power_on": _Key("table"),
    },
    "event": {
        "when": _Key("list", _REQ),          # a condition string, or a list of level conditions
        "after": _Key("string"),             # the arming condition
        "delay_s": _Key("number", 0.0, (">=0",)),
        "do": _Key("list", _REQ),
    },
    # issue 14 item 3: guidance (the vehicle's limits on attitude commands, the alpha schedule)
    "guidance": {
        "max_pitch_rate_dps": _num(spec.Guidance, "max_pitch_rate_dps", ">0"),
        "max_alpha_deg": _num(spec.Guidance, "max_alpha_deg", ">0", "<90"),
        "alpha_schedule": _Key("table"),
        "bank_schedule": _Key("table"),
    },
    "routine": {            # issue 14: routines (docs/routines.md)
        "kind": _Key("string", _REQ, choices=("before", "during", "after")),
        "file": _Key("string", _REQ),
        "function": _Key("string", _REQ),
        "parameters": _Key("section"),
        "summary": _Key("list"),
        "hook": _Key("string", "force", choices=("force", "pitch_rate", "elevation", "alpha",
                                                  "states"),
                     needs=("kind", "during")),
        "frame": _Key("string", "body", choices=("body", "air"), needs=("kind", "during")),
        "states": _Key("list", needs=("hook", "states")),
        "initial": _Key("section", needs=("hook", "states")),
        "error_control": _Key("boolean", True, needs=("hook", "states")),
    },
    "window": {
        "mach_min": _Key("number", _REQ, (">0",)),
        "altitude_max_m": _Key("number", _REQ),
        "altitude_min_m": _Key("number", _dflt(spec.Window, "altitude_min_m")),
    },
    # issue 13: the range-safety area (no effect on the flight; Monte Carlo and exports)
    "range_safety": {
        "name": _Key("string"),
        "latitude_deg": _Key("numbers", _REQ, (">=-90", "<=90")),
        "longitude_deg": _Key("numbers", _REQ, (">=-360", "<=360")),
    },
    # [stage.geometry]: the stage's parts, turned into its stack's stability tables at load time
    # (lhvts.io.geometry, lhvts.geometry_aero); positions aft of the vehicle's nose tip
    "geometry": {
        "nose": _Key("section"),
        "body": _Key("tables"),
        "transition": _Key("tables"),
        "fins": _Key("tables"),
    },
    "nose": {
        "shape": _Key("string", _REQ, choices=("conical", "ogive", "von_karman", "lv_haack",
                                               "power")),
        "length_m": _Key("number", _REQ, (">0",)),
        "diameter_m": _Key("number", _REQ, (">0",)),
        "power": _Key("number", None, (">0", "<=1"), needs=("shape", "power")),
    },
    "body": {
        "diameter_m": _Key("number", _REQ, (">0",)),
        "length_m": _Key("number", _REQ, (">0",)),
        "position_m": _Key("number", _REQ, (">=0",)),
    },
    "transition": {
        "fore_diameter_m": _Key("number", _REQ, (">0",)),
        "aft_diameter_m": _Key("number", _REQ, (">0",)),
        "length_m": _Key("number", _REQ, (">0",)),
        "position_m": _Key("number", _REQ, (">=0",)),
    },
    "fins": {
        "count": _Key("integer", _REQ, (">0", "<=8")),
        "root_chord_m": _Key("number", _REQ, (">0",)),
        "tip_chord_m": _Key("number", _REQ, (">=0",)),
        "span_m": _Key("number", _REQ, (">0",)),
        "position_m": _Key("number", _REQ, (">=0",)),
        "sweep_m": _Key("number"),
        "sweep_deg": _Key("number", None, (">-90", "<90")),
        "cant_deg": _Key("number", 0.0, (">=-45", "<=45")),
    },
}

_TOP_KEYS = ("mission", "environment", "launch", "initial_state", "integrator", "dynamics",
             "stage", "event", "window", "pitch_program", "dispersion", "guidance",
             "routine", "range_safety")
_PLAIN_SECTIONS = ("mission", "environment", "launch", "initial_state", "integrator", "dynamics",
                   "window", "guidance", "range_safety")


@dataclass(frozen=True)
class _TableKind:
    axes: tuple[tuple[str, ...], ...]   # the allowed axis sets
    value_key: str
    min_points: int = 1
    nonneg: bool = False
    example: str = ""


_AERO_AXES = (("mach",), ("alpha_deg",), ("mach", "alpha_deg"))
_TABLES = {
    "thrust": _TableKind((("time_s",),), "thrust_N", 2, True,
                         "{ time_s = [...], thrust_N = [...] }"),
    "propellant_remaining": _TableKind((("time_s",),), "mass_kg", 2, True,
                                       "{ time_s = [...], mass_kg = [...] }"),
    "cd": _TableKind(_AERO_AXES, "value", 1, True, "{ mach = [...], value = [...] }"),
    "cd_power_on": _TableKind(_AERO_AXES, "value", 1, True, "{ mach = [...], value = [...] }"),
    "cl": _TableKind(_AERO_AXES, "value", 1, False, "{ mach = [...], value = [...] }"),
    "cn_alpha_per_rad": _TableKind((("mach",),), "value", 1, False, "{ mach = [...], value = [...] }"),
    "x_cp_m": _TableKind((("mach",),), "value", 1, False, "{ mach = [...], value = [...] }"),
    "cm_q_per_rad": _TableKind((("mach",),), "value", 1, False, "{ mach = [...], value = [...] }"),
    "roll_damping_per_rad": _TableKind((("mach",),), "value", 1, False,
                                       "{ mach = [...], value = [...] }"),
    "roll_forcing_per_rad": _TableKind((("mach",),), "value", 1, False,
                                       "{ mach = [...], value = [...] }"),
    "wind": _TableKind((("altitude_m",),), "east_mps", 1, False,
                       "{ altitude_m = [...], east_mps = [...] }"),
    "wind_north": _TableKind((("altitude_m",),), "north_mps", 1, False,
                             "{ altitude_m = [...], north_mps = [...] }"),
    "pitch_program": _TableKind((("time_s",),), "elevation_deg", 1, False,
                                "[pitch_program] time_s = [...], elevation_deg = [...]"),
    "pitch_program_azimuth": _TableKind((("time_s",),), "azimuth_deg", 1, False,
                                        "[pitch_program] time_s = [...], elevation_deg = [...], "
                                        "azimuth_deg = [...]"),
    "bank_schedule": _TableKind((("time_s",),), "bank_deg", 1, False,
                                "[guidance.bank_schedule] time_s = [...] (since the action), "
                                "bank_deg = [...]"),
    "alpha_schedule": _TableKind((("time_s",), ("mach",)), "alpha_deg", 1, False,
                                 "[guidance.alpha_schedule] time_s = [...] (since the action) or "
                                 "mach = [...], alpha_deg = [...]"),
}

_COND_PLAIN = ("rail_exit", "apogee", "impact")
_COND_STAGE = ("burnout", "ignition")
_COND_NUMBER = {"time": (">=0",), "altitude_below": (), "altitude_above": (),
                "height_below": (), "height_above": (),        # above environment.ground_altitude_m
                "mach_below": (">=0",), "mach_above": (">=0",),
                "dynamic_pressure_below": (">=0",), "dynamic_pressure_above": (">=0",)}
_COND_QUANTITY = ("above", "below")    # issue 14: above:/below:<quantity>:<value>
# the conditions that are states (a level above or below a value): the elements of a compound
# condition; the others are instants (time:, burnout:, apogee ...) and go into `after`
_COND_LEVEL = tuple(k for k in _COND_NUMBER if k != "time") + _COND_QUANTITY
_COND_FORMS = (["time:<s>", "rail_exit", "burnout:<stage>", "ignition:<stage>", "apogee", "impact"]
               + [f"{k}:<value>" for k in _COND_NUMBER if k != "time"]
               + [f"{k}:<quantity>:<value>" for k in _COND_QUANTITY])
_ACTION_FORMS = ["ignite:<stage>", "jettison:<stage>", "dynamics:<ramp|turning|free|program|rigid>",
                 "pitch_rate_dps:<value>", "elevation_deg:<value>",
                 "turning_frame:<weathercock|air|inertial|trim>", "stop", "alpha_deg:<value>",
                 "alpha_schedule", "alpha_routine", "flight_path_deg:<value>",
                 "deploy:<device>", "aero_config:<stage>.<config>",   # issue 12 item 4
                 "bank_deg:<value>", "bank_schedule", "release:<device>",
                 "spin_rps:<value>"]
_ACTION_NAMES = ["ignite", "jettison", "dynamics", "pitch_rate_dps", "elevation_deg",
                 "turning_frame", "stop", "alpha_deg", "alpha_schedule", "deploy", "aero_config",
                 "alpha_routine", "flight_path_deg", "bank_deg", "bank_schedule", "release",
                 "spin_rps"]
_ALPHA_RANGE = (">-90", "<90")
BASE_AERO_CONFIG = "default"     # aero_config:<stage>.default: back to the stage's own [stage.aero]
_TURNING_FRAMES = ("weathercock", "air", "inertial", "trim")
_DYNAMICS_MODELS = ("ramp", "turning", "free", "program", "rigid")


# ---------------------------------------------------------------------------------------------
# Messages

_UNIT_SUFFIXES = sorted(["_m", "_s", "_kg", "_deg", "_rad", "_dps", "_mps", "_mps2", "_m2", "_N",
                         "_kN", "_Pa", "_kPa", "_kgpm3", "_per_rad", "_per_deg", "_km", "_ft",
                         "_lb", "_lbf", "_g"], key=len, reverse=True)


def _stem(name: str) -> str:
    for suf in _UNIT_SUFFIXES:
        if name.endswith(suf) and len(name) > len(suf):
            return name[: -len(suf)]
    return name


def _suggest(word: str, candidates: Iterable[str]) -> tuple[str | None, bool]:
    """Closest candidate and whether the difference is only the unit suffix."""
    cands = [c for c in candidates if c != word]
    unit = sorted((c for c in cands if c.startswith(word + "_")), key=len)
    if not unit:
        unit = [c for c in cands if _stem(c) == _stem(word) and _stem(c) != c]
    if unit:
        return unit[0], True
    close = difflib.get_close_matches(word, cands, n=1, cutoff=0.6)
    return (close[0], False) if close else (None, False)


def _did_you_mean(word: str, candidates: Iterable[str]) -> str:
    s, _ = _suggest(word, candidates)
    return f"; did you mean '{s}'?" if s else ""


def _unknown(word, candidates, noun="key") -> str:
    candidates = list(candidates)
    s, unit = _suggest(str(word), candidates)
    if s:
        return f"unknown {noun} '{word}'; did you mean '{s}'?" + (" (keys carry their unit)" if unit else "")
    return f"unknown {noun} '{word}' (expected one of: {', '.join(candidates)})"


def _what(v) -> str:
    if isinstance(v, bool):
        return f"a boolean ({'true' if v else 'false'})"
    if isinstance(v, (int, float)):
        return f"a number ({v!r})"
    if isinstance(v, str):
        return f"a string ({v!r})"
    if isinstance(v, dict):
        return "a table"
    if isinstance(v, list):
        return "a list"
    return f"a {type(v).__name__} ({v!s})"


def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _fmt(x: float) -> str:
    return f"{x:g}"


class _Ctx:
    """Where we are: the file label for messages and the folder table files are relative to."""

    def __init__(self, label: str | None, base_dir: Path):
        self.label = label
        self.base_dir = base_dir
        self.warnings: list[str] = []      # the mission's warnings (Mission.warnings)
        self.state_names: tuple[str, ...] = ()   # a states routine's extra states (above:/below:)

    def warn(self, message: str, key: str | None = None) -> None:
        where = f"{self.label}: " if self.label else ""
        self.warnings.append(f"{where}{key + ': ' if key else ''}{message}")

    def err(self, message: str, key: str | None = None) -> InputError:
        return InputError(message, file=self.label, key=key)


# ---------------------------------------------------------------------------------------------
# Scalars and sections

_OPS = {">": operator.gt, ">=": operator.ge, "<": operator.lt, "<=": operator.le}


def _check_range(x: float, ranges, key, ctx, what: str = ""):
    """x against range rules such as ">0", "<=90"; the message is prefixed by ``what``."""
    for r in ranges:
        m = re.fullmatch(r"(>=|<=|>|<)(.+)", r)
        op, bound = m.group(1), float(m.group(2))
        if not _OPS[op](x, bound):
            raise ctx.err(f"{what}must be {op} {_fmt(bound)} (got {_fmt(x)})", key)


def _number(v, key, ctx, ranges=()) -> float:
    if not _is_number(v):
        hint = "; write numbers without quotes" if isinstance(v, str) else ""
        raise ctx.err(f"expected a number, got {_what(v)}{hint}", key)
    try:
        x = float(v)
    except OverflowError:
        raise ctx.err(f"number too large ({v})", key) from None
    if not math.isfinite(x):
        raise ctx.err(f"must be a finite number (got {x})", key)
    _check_range(x, ranges, key, ctx)
    return x


def _scalar(v, ks: _Key, key, ctx):
    if ks.kind == "number":
        return _number(v, key, ctx, ks.ranges)
    if ks.kind == "integer":
        x = _number(v, key, ctx, ks.ranges)
        if not float(x).is_integer():
            raise ctx.err(f"expected a whole number, got {_fmt(x)}", key)
        return int(x)
    if ks.kind == "boolean":
        if not isinstance(v, bool):
            raise ctx.err(f"expected true or false, got {_what(v)}", key)
        return v
    if ks.kind == "string":
        if not isinstance(v, str):
            hint = " (write it in quotes)" if _is_number(v) or isinstance(v, bool) else ""
            raise ctx.err(f"expected a string, got {_what(v)}{hint}", key)
        if ks.choices and v not in ks.choices:
            opts = ", ".join(f"'{c}'" for c in ks.choices)
            raise ctx.err(f"must be one of {opts} (got '{v}'){_did_you_mean(v, ks.choices)}", key)
        return v
    if ks.kind == "section":
        if not isinstance(v, dict):
            raise ctx.err(f"expected a table (section), got {_what(v)}", key)
        return v
    return v  # table / list: parsed by the caller


def _join(prefix: str, key: str) -> str:
    return f"{prefix}.{key}" if prefix else key


def _check_unknown(d: Mapping, allowed: Iterable[str], prefix: str, ctx, noun="key"):
    allowed = list(allowed)
    for k in d:
        if k not in allowed:
            raise ctx.err(_unknown(k, allowed, noun), _join(prefix, str(k)))


def _section(d, schema: dict[str, _Key], prefix: str, ctx) -> dict[str, Any]:
    """Check a section's keys and scalar values; fill defaults. Tables and subsections are
    returned as written (None when absent)."""
    if not isinstance(d, dict):
        raise ctx.err(f"expected a table (section), got {_what(d)}", prefix)
    _check_unknown(d, schema, prefix, ctx)
    out: dict[str, Any] = {}
    for key, ks in schema.items():
        full = _join(prefix, key)
        if key not in d:
            if ks.default is _REQ:
                raise ctx.err(f"missing required key '{key}'", full)
            out[key] = ks.default
            continue
        out[key] = _scalar(d[key], ks, full, ctx)
        if ks.needs is not None and not _applies(ks, d, schema):
            raise ctx.err(_needs_message(ks, d, schema, prefix), full)
    return out


def _needs_message(ks: _Key, d: Mapping, schema: dict[str, _Key], prefix: str) -> str:
    """Why a key is not used: its selector (``ks.needs``) does not select it."""
    sel, want = ks.needs
    full_sel = _join(prefix, sel)
    if want is _PRESENT:
        return f"is used only together with '{full_sel}'; give '{sel}' or remove this key"
    w = json.dumps(want)
    got = d.get(sel) if sel in d else schema[sel].default
    how = "" if sel in d else " (the default)"
    return (f"is used only with {full_sel} = {w}, but {full_sel} is {json.dumps(got)}{how}, "
            f"which ignores this key; set {sel} = {w} or remove this key")


def _applies(ks: _Key, d: Mapping, schema: dict[str, _Key]) -> bool:
    """Whether a defaulted key is in use given its section (for parameter paths)."""
    if ks.needs is None:
        return True
    sel, want = ks.needs
    if want is _PRESENT:
        return d.get(sel) is not None
    return d.get(sel, schema[sel].default) == want


# ---------------------------------------------------------------------------------------------
# Tables

def _num_list(v, key, ctx) -> list[float]:
    if not isinstance(v, list):
        raise ctx.err(f"expected a list of numbers, got {_what(v)}", key)
    out = []
    for i, x in enumerate(v):
        if not _is_number(x):
            raise ctx.err(f"element {i} is {_what(x)}, expected a number", key)
        try:
            out.append(float(x))
        except OverflowError:
            raise ctx.err(f"element {i} is too large", key) from None
    return out


def _table_from_columns(cols: Mapping, tk: _TableKind, key: str, ctx) -> spec.Table:
    allowed = [a for a in spec.TABLE_AXES if any(a in ax for ax in tk.axes)] + [tk.value_key]
    _check_unknown(cols, allowed, key, ctx)
    axes = tuple(a for a in spec.TABLE_AXES if a in cols and a != tk.value_key)
    if axes not in tk.axes:
        forms = " or ".join("(" + ", ".join(ax) + ")" for ax in tk.axes)
        got = ", ".join(axes) if axes else "none"
        raise ctx.err(f"needs breakpoints {forms} (got {got}); e.g. {tk.example}", key)
    if tk.value_key not in cols:
        raise ctx.err(f"missing '{tk.value_key}' (the table values); e.g. {tk.example}",
                      f"{key}.{tk.value_key}")
    grid = tuple(check_breakpoints(_num_list(cols[a], f"{key}.{a}", ctx), key=f"{key}.{a}",
                                   file=ctx.label, min_points=tk.min_points) for a in axes)
    shape = tuple(g.size for g in grid)
    vkey = f"{key}.{tk.value_key}"
    raw_values = cols[tk.value_key]
    if len(axes) == 1:
        vals = _num_list(raw_values, vkey, ctx)
        if len(vals) != shape[0]:
            raise ctx.err(f"has {len(vals)} values but {axes[0]} has {shape[0]} breakpoints "
                          "(the lengths must match)", vkey)
    else:
        if not isinstance(raw_values, list) or not all(isinstance(r, list) for r in raw_values):
            raise ctx.err(f"a 2-D table needs a list of rows, one per {axes[0]} breakpoint, each "
                          f"with one value per {axes[1]} breakpoint", vkey)
        if len(raw_values) != shape[0]:
            raise ctx.err(f"has {len(raw_values)} rows but {axes[0]} has {shape[0]} breakpoints", vkey)
        vals = []
        for i, row in enumerate(raw_values):
            r = _num_list(row, f"{vkey}[{i}]", ctx)
            if len(r) != shape[1]:
                raise ctx.err(f"row {i} has {len(r)} values but {axes[1]} has {shape[1]} breakpoints",
                              vkey)
            vals.append(r)
    arr = check_values(vals, shape, key=vkey, file=ctx.label)
    if tk.nonneg and np.any(arr < 0):
        raise ctx.err(f"values must be >= 0 (found {_fmt(float(arr.min()))})", vkey)
    for a in grid:
        a.setflags(write=False)
    arr.setflags(write=False)
    return spec.Table(axes=axes, grid=grid, values=arr)


def _table_file(name: str, key: str, ctx) -> tuple[Path, str]:
    path = Path(name).expanduser()
    if not path.is_absolute():
        path = ctx.base_dir / path
    try:
        text = path.read_bytes().decode("utf-8-sig")
    except FileNotFoundError:
        raise ctx.err(f"table file '{name}' not found (looked for {path})", key) from None
    except IsADirectoryError:
        raise ctx.err(f"table file '{name}' is a folder ({path})", key) from None
    except OSError as exc:
        raise ctx.err(f"cannot read table file '{name}': {exc.strerror or exc}", key) from None
    except UnicodeDecodeError:
        raise ctx.err(f"table file '{name}' is not UTF-8 text", key) from None
    return path, text


def _all_numbers(cells: list[str]) -> bool:
    try:
        [float(c) for c in cells]
    except ValueError:
        return False
    return True


def _read_csv(name: str, tk: _TableKind, key: str, ctx) -> dict[str, list]:
    """CSV with a header row naming the columns (the same keys as an inline table); '#' starts a
    comment line. A 2-D table is given in long form: columns mach, alpha_deg, value, one row per
    grid point. A file of two numeric columns without a header row (RocketPy's drag curves) is
    read as (first axis, value) of a 1-D table, with a warning that says so."""
    _, text = _table_file(name, key, ctx)
    header: list[str] | None = None
    columns: dict[str, list[float]] = {}
    for lineno, line in enumerate(text.splitlines(), 1):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        cells = [c.strip() for c in next(csv.reader([line]))]
        if header is None and len(cells) == 2 and _all_numbers(cells):
            axis = next(ax[0] for ax in tk.axes if len(ax) == 1)
            header = [axis, tk.value_key]
            columns = {c: [] for c in header}
            ctx.warn(f"table file '{name}' has no header row: its two columns are read as "
                     f"({axis}, {tk.value_key})", key)
        if header is None:
            header = cells
            if any(not c for c in header):
                raise ctx.err(f"table file '{name}' line {lineno}: empty column name in the header", key)
            dup = [c for c in header if header.count(c) > 1]
            if dup:
                raise ctx.err(f"table file '{name}' line {lineno}: column '{dup[0]}' appears twice", key)
            columns = {c: [] for c in header}
            continue
        if len(cells) != len(header):
            raise ctx.err(f"table file '{name}' line {lineno}: {len(cells)} cells, the header has "
                          f"{len(header)} columns", key)
        for c, cell in zip(header, cells):
            try:
                columns[c].append(float(cell))
            except ValueError:
                raise ctx.err(f"table file '{name}' line {lineno}: column '{c}': '{cell}' is not a "
                              "number", key) from None
    if header is None:
        raise ctx.err(f"table file '{name}' is empty (expected a header row and data rows)", key)
    if not next(iter(columns.values()), []):
        raise ctx.err(f"table file '{name}' has a header but no data rows", key)
    if "mach" in columns and "alpha_deg" in columns:
        return _long_to_grid(columns, tk, name, key, ctx)
    return columns


def _long_to_grid(columns, tk, name, key, ctx) -> dict[str, list]:
    if tk.value_key not in columns:
        return columns  # reported by _table_from_columns
    ms, als, vs = columns["mach"], columns["alpha_deg"], columns[tk.value_key]
    if not all(math.isfinite(x) for x in ms + als):
        raise ctx.err(f"table file '{name}': breakpoints must be finite", key)
    mg, ag = sorted(set(ms)), sorted(set(als))
    cell: dict[tuple[float, float], float] = {}
    for m, a, v in zip(ms, als, vs):
        if (m, a) in cell:
            raise ctx.err(f"table file '{name}': the point mach = {_fmt(m)}, alpha_deg = {_fmt(a)} "
                          "appears twice", key)
        cell[(m, a)] = v
    if len(cell) != len(mg) * len(ag):
        missing = next((m, a) for m in mg for a in ag if (m, a) not in cell)
        raise ctx.err(f"table file '{name}': a 2-D table must list every (mach, alpha_deg) pair; "
                      f"missing mach = {_fmt(missing[0])}, alpha_deg = {_fmt(missing[1])}", key)
    out = {k: v for k, v in columns.items() if k not in ("mach", "alpha_deg", tk.value_key)}
    out.update(mach=mg, alpha_deg=ag)
    out[tk.value_key] = [[cell[(m, a)] for a in ag] for m in mg]
    return out


def _read_eng(name: str, key: str, ctx) -> tuple[dict[str, list], float, float]:
    """RASP .eng file: ';' comments, a header ``name diameter_mm length_mm delays propellant_kg
    total_kg maker``, then ``time thrust`` pairs. Only the first motor of the file is read; a
    curve that does not start at t = 0 gets a (0, 0) point (the RASP convention)."""
    _, text = _table_file(name, key, ctx)
    header = None
    ts: list[float] = []
    fs: list[float] = []
    for lineno, line in enumerate(text.splitlines(), 1):
        body = line.split(";", 1)[0].strip()
        if not body:
            continue
        parts = body.split()
        if header is None:
            if len(parts) < 7:
                raise ctx.err(f"RASP file '{name}' line {lineno}: the header must read 'name "
                              "diameter_mm length_mm delays propellant_kg total_kg maker'", key)
            try:
                propellant_kg = float(parts[4])
                total_kg = float(parts[5])
            except ValueError:
                raise ctx.err(f"RASP file '{name}' line {lineno}: propellant and total mass in the "
                              "header must be numbers (kg)", key) from None
            header = parts
            continue
        try:
            nums = [float(p) for p in parts]
        except ValueError:
            if ts:
                break  # the header of a second motor: keep the first one
            raise ctx.err(f"RASP file '{name}' line {lineno}: expected 'time thrust', got '{body}'",
                          key) from None
        if len(nums) != 2:
            raise ctx.err(f"RASP file '{name}' line {lineno}: expected two numbers 'time thrust', "
                          f"got '{body}'", key)
        ts.append(nums[0])
        fs.append(nums[1])
    if header is None or not ts:
        raise ctx.err(f"RASP file '{name}' has no thrust curve", key)
    if ts[0] > 0:
        ts.insert(0, 0.0)
        fs.insert(0, 0.0)
    return {"time_s": ts, "thrust_N": fs}, propellant_kg, total_kg


def _table(value, kind: str, key: str, ctx) -> spec.Table:
    tk = _TABLES[kind]
    if isinstance(value, str):
        cols = _read_csv(value, tk, key, ctx)
        return _in_file(lambda: _table_from_columns(cols, tk, key, ctx), value)
    if isinstance(value, dict):
        return _table_from_columns(value, tk, key, ctx)
    raise ctx.err(f"expected a table {tk.example} or the name of a CSV file, got {_what(value)}", key)


def _in_file(build: Callable[[], spec.Table], name: str) -> spec.Table:
    try:
        return build()
    except InputError as exc:
        raise InputError(f"{exc.reason} (in table file '{name}')", file=exc.file, key=exc.key) from None


def _thrust_table(value, key, ctx) -> tuple[spec.Table, tuple[float, float] | None]:
    """The thrust table, and (propellant_kg, total_kg) of a RASP .eng header."""
    tk = _TABLES["thrust"]
    eng = None
    if isinstance(value, str) and value.lower().endswith(".eng"):
        cols, *eng = _read_eng(value, key, ctx)
        table = _in_file(lambda: _table_from_columns(cols, tk, key, ctx), value)
    else:
        table = _table(value, "thrust", key, ctx)
    if table.grid[0][0] < 0:
        raise ctx.err("thrust times are since ignition and must start at >= 0", f"{key}.time_s")
    if not np.any(table.values > 0):
        raise ctx.err("thrust is zero everywhere", f"{key}.thrust_N")
    return table, (tuple(eng) if eng is not None else None)


# ---------------------------------------------------------------------------------------------
# Stages

_BAD_NAME = re.compile(r"[.=\s\"']")


def _motor(d, prefix, ctx) -> spec.Motor:
    v = _section(d, _SCHEMA["motor"], prefix, ctx)
    has_table, has_const = v["thrust"] is not None, v["constant_thrust_N"] is not None
    if has_table and has_const:
        raise ctx.err("give either thrust (a table or file) or constant_thrust_N, not both",
                      f"{prefix}.constant_thrust_N")
    if not has_table and not has_const:
        raise ctx.err("missing thrust: give a thrust table, a CSV or .eng file, or constant_thrust_N",
                      f"{prefix}.thrust")
    thrust, eng = (None, None)
    if has_table:
        thrust, eng = _thrust_table(v["thrust"], f"{prefix}.thrust", ctx)
    eng_propellant = eng[0] if eng is not None else None
    case_kg = 0.0
    if eng is not None:
        case_kg = eng[1] - eng[0]
        if not (math.isfinite(case_kg) and case_kg >= 0):
            raise ctx.err(f"the RASP header of '{v['thrust']}' gives total mass {_fmt(eng[1])} kg, "
                          f"less than its propellant {_fmt(eng[0])} kg", f"{prefix}.thrust")
    elif "motor_case_in_inert" in d:
        raise ctx.err("is used only with a RASP .eng thrust file (its header gives the case mass)",
                      f"{prefix}.motor_case_in_inert")
    if has_const and v["isp_s"] is None:
        raise ctx.err("constant_thrust_N needs isp_s (the propellant burns at thrust / "
                      "(isp_s * isp_g0_mps2) until it is gone)", f"{prefix}.isp_s")
    remaining = None
    if v["propellant_remaining"] is not None:
        rkey = f"{prefix}.propellant_remaining"
        if v["isp_s"] is not None:
            raise ctx.err("give either isp_s or a propellant_remaining table, not both", rkey)
        remaining = _table(v["propellant_remaining"], "propellant_remaining", rkey, ctx)
        if np.any(np.diff(remaining.values) > 0):
            raise ctx.err("remaining propellant must not increase with time", f"{rkey}.mass_kg")
    propellant = v["propellant_mass_kg"]     # given: it wins over a .eng header's, silently
    if propellant is None:
        if eng_propellant is not None:
            propellant = eng_propellant
            if not (math.isfinite(propellant) and propellant > 0):
                raise ctx.err(f"the RASP header gives propellant {_fmt(propellant)} kg; give "
                              "propellant_mass_kg (> 0)", f"{prefix}.propellant_mass_kg")
        elif remaining is not None:
            propellant = float(remaining.values[0])
            if propellant <= 0:
                raise ctx.err("the first remaining-propellant value must be > 0",
                              f"{prefix}.propellant_remaining.mass_kg")
        else:
            raise ctx.err("missing required key 'propellant_mass_kg'", f"{prefix}.propellant_mass_kg")
    if remaining is not None and remaining.values[0] > propellant * (1 + 1e-9):
        raise ctx.err(f"starts at {_fmt(float(remaining.values[0]))} kg, more than "
                      f"propellant_mass_kg = {_fmt(propellant)}", f"{prefix}.propellant_remaining.mass_kg")
    return spec.Motor(
        propellant_mass_kg=propellant, thrust=thrust, constant_thrust_N=v["constant_thrust_N"],
        thrust_is_vacuum=v["thrust_is_vacuum"], nozzle_exit_area_m2=v["nozzle_exit_area_m2"],
        reference_pressure_Pa=v["reference_pressure_Pa"],
        isp_s=v["isp_s"], isp_g0_mps2=v["isp_g0_mps2"], thrust_scale=v["thrust_scale"],
        propellant_remaining=remaining, case_mass_kg=case_kg,
        motor_case_in_inert=v["motor_case_in_inert"], propellant_cg_m=v["propellant_cg_m"],
        propellant_inertia_transverse_kgm2=v["propellant_inertia_transverse_kgm2"],
        propellant_inertia_axial_kgm2=v["propellant_inertia_axial_kgm2"],
        thrust_misalignment_deg=v["thrust_misalignment_deg"],
        thrust_misalignment_roll_deg=v["thrust_misalignment_roll_deg"], nozzle_m=v["nozzle_m"])


def _aero(d, prefix, ctx) -> spec.Aero:
    v = _section(d, _SCHEMA["aero"], prefix, ctx)
    if v["cd"] is None:
        raise ctx.err("missing required key 'cd' (a drag-coefficient table)", f"{prefix}.cd")
    tables = {k: _table(v[k], k, f"{prefix}.{k}", ctx) if v[k] is not None else None
              for k in ("cd", "cl", "cd_power_on")}
    for k, sign in _STABILITY.items():
        tables[k] = _coefficient(v[k], k, f"{prefix}.{k}", sign, ctx)
    return spec.Aero(reference_area_m2=v["reference_area_m2"], cd_scale=v["cd_scale"],
                     cl_scale=v["cl_scale"], cl_alpha_per_rad=v["cl_alpha_per_rad"],
                     nose_radius_m=v["nose_radius_m"], emissivity=v["emissivity"],
                     sutton_graves_k=v["sutton_graves_k"],
                     reference_length_m=v["reference_length_m"], fin_cant_deg=v["fin_cant_deg"],
                     **tables)


# the rigid model's stability coefficients: the sign each must have (None: any)
_STABILITY = {"cn_alpha_per_rad": ">=0", "x_cp_m": ">=0", "cm_q_per_rad": "<=0",
              "roll_damping_per_rad": "<=0", "roll_forcing_per_rad": None}


def _coefficient(value, name: str, key: str, rule: str, ctx):
    """A stability coefficient: a number, or a table vs Mach ``{ mach = [...], value = [...] }``
    (or a CSV file of those columns); every value finite and of the sign ``rule``."""
    if value is None:
        return None
    if _is_number(value):
        x = _number(value, key, ctx, (rule,) if rule else ())
        return float(x)
    tab = _table(value, name, key, ctx)
    for x in np.asarray(tab.values, float).ravel():
        _check_range(float(x), (rule,) if rule else (), f"{key}.value", ctx)
    return tab


def _check_nose(stages, ctx) -> None:
    """issue 14 item 4: only the topmost stage (the last) carries the nose radius: stages leave
    the stack from the bottom, so the stack's nose is the last stage for the whole flight."""
    for st in stages[:-1]:
        if st.aero is not None and st.aero.nose_radius_m is not None:
            raise ctx.err(f"only the topmost stage ('{stages[-1].name}', the last) carries the "
                          "nose: stages are jettisoned from the bottom, so the stack's nose is "
                          "always the last stage; move nose_radius_m there",
                          f"stage.{st.name}.aero.nose_radius_m")


# issue 12 item 4: recovery devices and alternative aerodynamic configurations

def _check_item_name(name, key: str, noun: str, seen, ctx) -> None:
    """A device or configuration name: a string usable in parameter paths and actions, unique
    within its stage."""
    if not isinstance(name, str):
        raise ctx.err(f"expected a string, got {_what(name)}", key)
    if not name or _BAD_NAME.search(name):
        raise ctx.err(f"{noun} name {name!r} must be non-empty, without spaces, dots, quotes or '='"
                      " (it is used in parameter paths and actions)", key)
    if name in seen:
        raise ctx.err(f"duplicate {noun} name '{name}' in this stage (names must be unique "
                      "within a stage)", key)


def _table_list(raw, key: str, form: str, ctx) -> list:
    """An array of tables (``[[stage.recovery]]``), as written."""
    if isinstance(raw, dict):
        raise ctx.err(f"write {form} (an array of tables, one per entry), not a single table", key)
    if not isinstance(raw, list):
        raise ctx.err(f"expected {form} tables, got {_what(raw)}", key)
    for i, d in enumerate(raw):
        if not isinstance(d, dict):
            raise ctx.err(f"expected a table, got {_what(d)}", f"{key}[{i}]")
    return raw


def _check_recovery(devices, prefix: str, ctx) -> None:
    """Rules across the keys of a stage's devices (files and Python-built missions): unique
    names; reefed drag areas increasing and below cds_m2; each reefed stage open (duration_s)
    at least as long as its inflation."""
    seen: set[str] = set()
    for i, r in enumerate(devices):
        _check_item_name(r.name, f"{prefix}.recovery[{i}].name", "recovery device", seen, ctx)
        seen.add(r.name)
        p = f"{prefix}.recovery.{r.name}"
        prev = 0.0
        for j, st in enumerate(r.reefing):
            key = f"{p}.reefing[{j}]"
            if not st.cds_m2 > prev:
                raise ctx.err(f"cds_m2 = {_fmt(st.cds_m2)} must be larger than the previous reefed "
                              f"stage's ({_fmt(prev)}): a device opens by increasing drag area",
                              f"{key}.cds_m2")
            if not st.cds_m2 < r.cds_m2:
                raise ctx.err(f"cds_m2 = {_fmt(st.cds_m2)} must be below the device's full "
                              f"cds_m2 = {_fmt(r.cds_m2)}", f"{key}.cds_m2")
            if not st.duration_s >= r.inflation_s:
                raise ctx.err(f"duration_s = {_fmt(st.duration_s)} is shorter than inflation_s = "
                              f"{_fmt(r.inflation_s)}: a reefed stage must open before the next",
                              f"{key}.duration_s")
            prev = st.cds_m2


def _recoveries(raw, prefix: str, ctx) -> tuple[spec.Recovery, ...]:
    if raw is None:
        return ()
    key = f"{prefix}.recovery"
    out = []
    seen: set[str] = set()
    for i, d in enumerate(_table_list(raw, key, "[[stage.recovery]]", ctx)):
        if "name" not in d:
            _check_unknown(d, _SCHEMA["recovery"], f"{key}[{i}]", ctx)
            raise ctx.err("missing required key 'name'", f"{key}[{i}].name")
        _check_item_name(d["name"], f"{key}[{i}].name", "recovery device", seen, ctx)
        seen.add(d["name"])
        p = f"{key}.{d['name']}"
        v = _section(d, _SCHEMA["recovery"], p, ctx)
        reef = []
        if v["reefing"] is not None:
            for j, rd in enumerate(_table_list(v["reefing"], f"{p}.reefing",
                                               "reefing = [{ cds_m2 = ..., duration_s = ... }, ...]",
                                               ctx)):
                rv = _section(rd, _SCHEMA["reefing"], f"{p}.reefing[{j}]", ctx)
                reef.append(spec.Reefing(cds_m2=rv["cds_m2"], duration_s=rv["duration_s"]))
        out.append(spec.Recovery(name=v["name"], cds_m2=v["cds_m2"], inflation_s=v["inflation_s"],
                                 reefing=tuple(reef), enabled=v["enabled"]))
    _check_recovery(out, prefix, ctx)
    return tuple(out)


def _aero_configs(raw, prefix: str, has_aero: bool, ctx) -> tuple[spec.AeroConfig, ...]:
    if raw is None:
        return ()
    key = f"{prefix}.aero_config"
    if not has_aero:
        raise ctx.err("an alternative aerodynamic configuration needs the stage's [stage.aero] "
                      "(its reference area and scales apply)", key)
    out = []
    seen: set[str] = {BASE_AERO_CONFIG}
    for i, d in enumerate(_table_list(raw, key, "[[stage.aero_config]]", ctx)):
        if "name" not in d:
            _check_unknown(d, _SCHEMA["aero_config"], f"{key}[{i}]", ctx)
            raise ctx.err("missing required key 'name'", f"{key}[{i}].name")
        if d["name"] == BASE_AERO_CONFIG:
            raise ctx.err(f"'{BASE_AERO_CONFIG}' is reserved: aero_config:<stage>."
                          f"{BASE_AERO_CONFIG} switches back to the stage's own [stage.aero]",
                          f"{key}[{i}].name")
        _check_item_name(d["name"], f"{key}[{i}].name", "aerodynamic configuration", seen, ctx)
        seen.add(d["name"])
        p = f"{key}.{d['name']}"
        v = _section(d, _SCHEMA["aero_config"], p, ctx)
        if v["cd"] is None:
            raise ctx.err("missing required key 'cd' (a drag-coefficient table)", f"{p}.cd")
        tables = {k: _table(v[k], k, f"{p}.{k}", ctx) if v[k] is not None else None
                  for k in ("cd", "cl", "cd_power_on")}
        out.append(spec.AeroConfig(name=v["name"], **tables))
    return tuple(out)


def _stages(raw_stages, atmosphere: str, ctx) -> tuple[spec.Stage, ...]:
    if raw_stages is None:
        raise ctx.err("a mission needs at least one [[stage]]", "stage")
    if isinstance(raw_stages, dict):
        raise ctx.err("write [[stage]] (an array of tables, one per stage), not [stage]", "stage")
    if not isinstance(raw_stages, list) or not raw_stages:
        raise ctx.err("a mission needs at least one [[stage]]", "stage")
    out: list[spec.Stage] = []
    seen: set[str] = set()
    for i, d in enumerate(raw_stages):
        if not isinstance(d, dict):
            raise ctx.err(f"expected a table, got {_what(d)}; write [[stage]] sections", f"stage[{i}]")
        if "name" not in d:
            _check_unknown(d, _SCHEMA["stage"], f"stage[{i}]", ctx)
            raise ctx.err("missing required key 'name'", f"stage[{i}].name")
        name = d["name"]
        _spec_stage_name(name, i, seen, ctx)
        seen.add(name)
        prefix = f"stage.{name}"
        v = _section(d, _SCHEMA["stage"], prefix, ctx)
        motor = _motor(v["motor"], f"{prefix}.motor", ctx) if v["motor"] is not None else None
        aero = _aero(v["aero"], f"{prefix}.aero", ctx) if v["aero"] is not None else None
        if aero is None and atmosphere != "none":
            raise ctx.err("missing [stage.aero]: the aerodynamics of the stack from this stage up "
                          f"are required (the atmosphere is '{atmosphere}')", f"{prefix}.aero")
        recovery = _recoveries(v["recovery"], prefix, ctx)                   # issue 12 item 4
        configs = _aero_configs(v["aero_config"], prefix, aero is not None, ctx)
        mass_props = None
        if v["mass_properties"] is not None:             # the rigid model
            mp = _section(v["mass_properties"], _SCHEMA["mass_properties"],
                          f"{prefix}.mass_properties", ctx)
            mass_props = spec.MassProperties(**mp)
        out.append(spec.Stage(name=name, inert_mass_kg=v["inert_mass_kg"], motor=motor, aero=aero,
                              recovery=recovery, aero_configs=configs,
                              mass_properties=mass_props))
    _check_nose(out, ctx)
    from lhvts.io.geometry import apply_geometry          # [stage.geometry] -> the aero tables
    return apply_geometry(raw_stages, tuple(out), ctx)


# ---------------------------------------------------------------------------------------------
# Events

def _arg_number(text: str, what: str, ranges, key, ctx) -> float:
    try:
        x = float(text)
    except ValueError:
        raise ctx.err(f"{what}: '{text}' is not a number", key) from None
    if not math.isfinite(x):
        raise ctx.err(f"{what}: the number must be finite (got '{text}')", key)
    _check_range(x, ranges, key, ctx, f"{what}: ")
    return x


def _stage_ref(name: str, text: str, stages: dict[str, spec.Stage], key, ctx, *, motor=False) -> str:
    if not name:
        raise ctx.err(f"'{text}' needs a stage name after the colon", key)
    if name not in stages:
        raise ctx.err(f"unknown stage '{name}' in '{text}'{_did_you_mean(name, stages)} "
                      f"(stages: {', '.join(stages)})", key)
    if motor and stages[name].motor is None:
        raise ctx.err(f"stage '{name}' in '{text}' has no motor", key)
    return name


def _split(text: str) -> tuple[str, str | None]:
    kind, sep, arg = text.strip().partition(":")
    return kind.strip(), (arg.strip() if sep else None)


def _condition(text, stages, has_rail, key, ctx) -> spec.Condition:
    if not isinstance(text, str):
        raise ctx.err(f"expected a string such as \"time:15.0\" or \"burnout:S31\", got {_what(text)}", key)
    kind, arg = _split(text)
    if kind in _COND_PLAIN:
        if arg is not None:
            raise ctx.err(f"'{kind}' takes no value (got '{text}')", key)
        if kind == "rail_exit" and not has_rail:
            raise ctx.err("'rail_exit' never happens: the mission starts from [initial_state], "
                          "not on a rail", key)
        return spec.Condition(kind)
    if kind in _COND_STAGE:
        return spec.Condition(kind, stage=_stage_ref(arg or "", text, stages, key, ctx, motor=True))
    if kind in _COND_NUMBER:
        if arg is None or arg == "":
            raise ctx.err(f"'{kind}' needs a value: '{kind}:<value>'", key)
        return spec.Condition(kind, value=_arg_number(arg, f"'{text}'", _COND_NUMBER[kind], key, ctx))
    if kind in _COND_QUANTITY:
        quantity, _, number = (arg or "").rpartition(":")
        if not quantity.strip() or not number.strip():
            raise ctx.err(f"'{kind}' needs a quantity and a value: '{kind}:<quantity>:<value>' "
                          f"(got '{text}')", key)
        return spec.Condition(kind, value=_arg_number(number, f"'{text}'", (), key, ctx),
                              quantity=_quantity(quantity.strip(), key, ctx))
    names = list(_COND_PLAIN) + list(_COND_STAGE) + list(_COND_NUMBER) + list(_COND_QUANTITY)
    s, _ = _suggest(kind, names)
    hint = f"; did you mean '{next(f for f in _COND_FORMS if f.split(':')[0] == s)}'?" if s else ""
    raise ctx.err(f"unknown condition '{text}'{hint} (conditions: {', '.join(_COND_FORMS)})", key)


def quantity_names() -> list[str]:
    """The quantities an above:/below: condition can name (the engine's aux values)."""
    from lhvts.core.compile import quantity_names as names
    return list(names())


def _quantity(name: str, key, ctx) -> str:
    if name in ctx.state_names:        # an extra state of the states routine (docs/routines.md)
        return name
    names = quantity_names() + list(ctx.state_names)
    if name.lower() not in names:
        raise ctx.err(f"unknown quantity '{name}'{_did_you_mean(name.lower(), names)} (quantities: "
                      f"{', '.join(names)})", key)
    return name.lower()


def _action(text, stages, last_stage, has_program, key, ctx, has_schedule=False) -> spec.Action:
    if not isinstance(text, str):
        raise ctx.err(f"each action must be a string such as \"jettison:S31\", got {_what(text)}", key)
    kind, arg = _split(text)
    if kind == "stop":
        if arg is not None:
            raise ctx.err(f"'stop' takes no value (got '{text}')", key)
        return spec.Action("stop")
    if kind in ("ignite", "jettison"):
        name = _stage_ref(arg or "", text, stages, key, ctx, motor=(kind == "ignite"))
        if kind == "jettison" and name == last_stage:
            raise ctx.err(f"cannot jettison '{name}': it is the last stage (the payload)", key)
        return spec.Action(kind, stage=name)
    if kind == "dynamics":
        if arg not in _DYNAMICS_MODELS:
            raise ctx.err(f"'{text}': the dynamic model must be one of {', '.join(_DYNAMICS_MODELS)}"
                          f"{_did_you_mean(arg or '', _DYNAMICS_MODELS)}", key)
        if arg == "program" and not has_program:
            raise ctx.err("'dynamics:program' needs a [pitch_program] table", key)
        return spec.Action("dynamics", dynamics=arg)
    if kind == "turning_frame":
        if arg not in _TURNING_FRAMES:
            raise ctx.err(f"'{text}': the turning frame must be one of {', '.join(_TURNING_FRAMES)}"
                          f"{_did_you_mean(arg or '', _TURNING_FRAMES)}", key)
        return spec.Action("turning_frame", dynamics=arg)
    if kind == "alpha_schedule":
        if arg is not None:
            raise ctx.err(f"'alpha_schedule' takes no value (got '{text}'); the schedule is the "
                          "[guidance.alpha_schedule] table", key)
        if not has_schedule:
            raise ctx.err("'alpha_schedule' needs a [guidance.alpha_schedule] table", key)
        return spec.Action("alpha_schedule")
    if kind == "bank_schedule":                                             # issue 13
        if arg is not None:
            raise ctx.err(f"'bank_schedule' takes no value (got '{text}'); the schedule is the "
                          "[guidance.bank_schedule] table", key)
        return spec.Action("bank_schedule")
    if kind == "alpha_routine":                                             # issue 14
        if arg is not None:
            raise ctx.err(f"'alpha_routine' takes no value (got '{text}'); the command is the "
                          "during-routine with hook = \"alpha\"", key)
        return spec.Action("alpha_routine")
    if kind in _ACTION_NUMBER:
        if arg is None or arg == "":
            raise ctx.err(f"'{kind}' needs a value: '{kind}:<value>'", key)
        ranges = _action_ranges(kind)
        return spec.Action(kind, value=_arg_number(arg, f"'{text}'", ranges, key, ctx))
    if kind in ("deploy", "release"):        # a recovery device opens / is cut away
        st, dev = _device_ref(arg or "", text, stages, key, ctx, kind)
        return spec.Action(kind, stage=st, target=dev)
    if kind == "aero_config":
        st, cfg = _config_ref(arg or "", text, stages, key, ctx)
        return spec.Action("aero_config", stage=st, target=cfg)
    names = _ACTION_NAMES
    s, _ = _suggest(kind, names)
    hint = f"; did you mean '{next(f for f in _ACTION_FORMS if f.split(':')[0] == s)}'?" if s else ""
    raise ctx.err(f"unknown action '{text}'{hint} (actions: {', '.join(_ACTION_FORMS)})", key)


def _action_ranges(kind: str) -> tuple[str, ...]:
    """The range rules of an action's number."""
    return {"elevation_deg": (">-180", "<=180"), "alpha_deg": _ALPHA_RANGE,
            "flight_path_deg": _ALPHA_RANGE, "bank_deg": (">=-180", "<=180")}.get(kind, ())


def _device_ref(arg: str, text: str, stages: dict[str, spec.Stage], key, ctx,
                verb: str = "deploy") -> tuple[str, str]:
    """(stage, device) of ``deploy:<device>`` (a name one stage has) or
    ``deploy:<stage>.<device>`` (``verb``: deploy or release)."""
    every = [f"{s.name}.{r.name}" for s in stages.values() for r in s.recovery]
    listed = f" (devices: {', '.join(every)})" if every else " (the mission has no [[stage.recovery]])"
    if not arg:
        raise ctx.err(f"'{text}' needs a device: '{verb}:<device>' or '{verb}:<stage>.<device>'",
                      key)
    if "." in arg:
        st, _, dev = arg.partition(".")
        _stage_ref(st, text, stages, key, ctx)
        names = [r.name for r in stages[st].recovery]
        if dev not in names:
            raise ctx.err(f"stage '{st}' has no recovery device '{dev}' in '{text}'"
                          f"{_did_you_mean(dev, names)}{listed}", key)
        return st, dev
    owners = [s.name for s in stages.values() if any(r.name == arg for r in s.recovery)]
    if not owners:
        names = [r.name for s in stages.values() for r in s.recovery]
        raise ctx.err(f"unknown recovery device '{arg}' in '{text}'{_did_you_mean(arg, names)}"
                      f"{listed}", key)
    if len(owners) > 1:
        raise ctx.err(f"'{text}': stages {', '.join(owners)} each have a device '{arg}'; write "
                      f"'{verb}:<stage>.{arg}' (e.g. '{verb}:{owners[0]}.{arg}')", key)
    return owners[0], arg


def _config_ref(arg: str, text: str, stages: dict[str, spec.Stage], key, ctx) -> tuple[str, str]:
    """(stage, configuration) of ``aero_config:<stage>.<config>`` (``<stage>.default``: the
    stage's own [stage.aero])."""
    st, sep, cfg = arg.partition(".")
    if not sep or not st or not cfg:
        raise ctx.err(f"'{text}' needs a stage and a configuration: "
                      "'aero_config:<stage>.<config>'", key)
    _stage_ref(st, text, stages, key, ctx)
    names = [BASE_AERO_CONFIG] + [c.name for c in stages[st].aero_configs]
    if cfg not in names:
        raise ctx.err(f"stage '{st}' has no aerodynamic configuration '{cfg}' in '{text}'"
                      f"{_did_you_mean(cfg, names)} (configurations: {', '.join(names)}; "
                      "write them as [[stage.aero_config]])", key)
    return st, cfg


def _events(raw_events, stages: tuple[spec.Stage, ...], has_rail, has_program, ctx,
            has_schedule=False):
    if raw_events is None:
        return ()
    if isinstance(raw_events, dict):
        raise ctx.err("write [[event]] (an array of tables, one per event), not [event]", "event")
    if not isinstance(raw_events, list):
        raise ctx.err(f"expected [[event]] tables, got {_what(raw_events)}", "event")
    by_name = {s.name: s for s in stages}
    out = []
    for i, d in enumerate(raw_events):
        prefix = f"event[{i}]"
        if not isinstance(d, dict):
            raise ctx.err(f"expected a table, got {_what(d)}; write [[event]] sections", prefix)
        v = _section(d, _SCHEMA["event"], prefix, ctx)
        when = _when(v["when"], by_name, has_rail, f"{prefix}.when", ctx)
        after = (None if v["after"] is None
                 else _condition(v["after"], by_name, has_rail, f"{prefix}.after", ctx))
        do = v["do"]
        if isinstance(do, str):
            do = [do]
        if not isinstance(do, list):
            raise ctx.err(f"expected a list of actions such as [\"jettison:S31\"], got {_what(do)}",
                          f"{prefix}.do")
        if not do:
            raise ctx.err("an event needs at least one action", f"{prefix}.do")
        actions = tuple(_action(a, by_name, stages[-1].name, has_program, f"{prefix}.do", ctx,
                                has_schedule) for a in do)
        ev = spec.Event(when=when, actions=actions, delay_s=v["delay_s"], after=after)
        _check_event_form(ev, prefix, ctx)
        out.append(ev)
    return tuple(out)


def _when(v, stages, has_rail, key, ctx) -> spec.Condition | tuple[spec.Condition, ...]:
    """``when``: one condition string, or a list of them (a compound condition)."""
    if not isinstance(v, list):
        return _condition(v, stages, has_rail, key, ctx)
    return tuple(_condition(c, stages, has_rail, f"{key}[{k}]", ctx) for k, c in enumerate(v))


def _check_event_form(ev: spec.Event, prefix: str, ctx) -> None:
    """The rules of a compound condition and of an arming condition, the same for a mission
    file and a Mission built in Python: a compound condition lists at least one level condition
    (altitude, height, Mach, dynamic pressure, above:/below:), each a state; an instant
    (time:, burnout:, apogee ...) cannot be a state and belongs in ``after``; ``after`` is one
    condition."""
    if ev.compound:
        if not ev.when:
            raise ctx.err("a list of conditions needs at least one, such as "
                          "[\"altitude_below:5000\", \"mach_below:0.9\"]", f"{prefix}.when")
        for k, c in enumerate(ev.when):
            if not isinstance(c, spec.Condition):
                raise ctx.err(f"expected a lhvts.spec.Condition, got {type(c).__name__}",
                              f"{prefix}.when[{k}]")
            if c.kind not in _COND_LEVEL:
                raise ctx.err(f"'{_condition_text(c)}' is an instant, not a state: the elements "
                              f"of a list of conditions are levels ({', '.join(_COND_LEVEL)}), "
                              "all holding when the event fires; write an instant as "
                              f"after = \"{_condition_text(c)}\"", f"{prefix}.when[{k}]")
    if ev.after is not None and not isinstance(ev.after, spec.Condition):
        raise ctx.err(f"expected one condition (a lhvts.spec.Condition), got "
                      f"{type(ev.after).__name__}", f"{prefix}.after")


def _condition_text(c: spec.Condition) -> str:
    """The mission file's words for a condition (messages)."""
    if c.kind in _COND_STAGE:
        return f"{c.kind}:{c.stage}"
    if c.kind in _COND_NUMBER:
        return f"{c.kind}:{_fmt(c.value)}"
    if c.kind in _COND_QUANTITY:
        return f"{c.kind}:{c.quantity}:{_fmt(c.value)}"
    return c.kind


# ---------------------------------------------------------------------------------------------
# Dispersion

def _distribution(v, nominal: float, key: str, ctx) -> spec.Distribution:
    if not isinstance(v, dict):
        raise ctx.err("expected an inline table: { sigma = s }, { uniform = [low, high] } or "
                      f"{{ sigma = s, low = a, high = b }}, got {_what(v)}", key)
    _check_unknown(v, ("sigma", "uniform", "low", "high", "mean"), key, ctx)
    if "uniform" in v:
        extra = [k for k in v if k != "uniform"]
        if extra:
            raise ctx.err(f"uniform = [low, high] takes no '{extra[0]}'", f"{key}.{extra[0]}")
        bounds = _num_list(v["uniform"], f"{key}.uniform", ctx)
        if len(bounds) != 2:
            raise ctx.err(f"expected [low, high], got {len(bounds)} numbers", f"{key}.uniform")
        lo, hi = (_number(b, f"{key}.uniform", ctx) for b in bounds)
        if not lo < hi:
            raise ctx.err(f"low must be < high (got [{_fmt(lo)}, {_fmt(hi)}])", f"{key}.uniform")
        return spec.Distribution("uniform", low=lo, high=hi)
    if "sigma" not in v:
        raise ctx.err("missing 'sigma' (or give uniform = [low, high])", f"{key}.sigma")
    sigma = _number(v["sigma"], f"{key}.sigma", ctx, (">=0",))
    mean = _number(v["mean"], f"{key}.mean", ctx) if "mean" in v else None
    if "low" not in v and "high" not in v:
        return spec.Distribution("normal", sigma=sigma, mean=mean)
    lo = _number(v["low"], f"{key}.low", ctx) if "low" in v else -math.inf
    hi = _number(v["high"], f"{key}.high", ctx) if "high" in v else math.inf
    if not lo < hi:
        raise ctx.err(f"low must be < high (got {_fmt(lo)}, {_fmt(hi)})", key)
    centre = nominal if mean is None else mean
    if not lo <= centre <= hi:
        raise ctx.err(f"the {'mean' if mean is not None else 'nominal value'} {_fmt(centre)} lies "
                      f"outside [low, high] = [{_fmt(lo)}, {_fmt(hi)}]", key)
    return spec.Distribution("truncnormal", sigma=sigma, low=lo, high=hi, mean=mean)


def dispersible(nominal: Mapping[str, float]) -> str:
    """What a ``[dispersion]`` table can name in this mission: its numeric parameter paths
    (``numeric_paths``), grouped by their section, for an error message."""
    if not nominal:
        return "this mission has no numeric parameter to disperse"
    groups: dict[str, list[str]] = {}
    for p in nominal:
        head, _, last = p.rpartition(".")
        groups.setdefault(head, []).append(last)
    listed = "; ".join(f"{h}.{{{', '.join(v)}}}" if len(v) > 1 else f"{h}.{v[0]}"
                       for h, v in groups.items())
    return (f"what can be dispersed here: the numeric parameters ({listed}); tables (wind, "
            "thrust, CD...) and text are not dispersible")


def _dispersion(raw_disp, raw, ctx) -> tuple[tuple[str, spec.Distribution], ...]:
    if raw_disp is None:
        return ()
    if not isinstance(raw_disp, dict):
        raise ctx.err(f"expected a table of parameter paths, got {_what(raw_disp)}", "dispersion")
    nominal = numeric_paths(raw)
    out = []
    for path, v in raw_disp.items():
        if path == "wind":           # [dispersion.wind]: the profile error (io.winddisp)
            continue
        key = f'dispersion."{path}"'
        try:
            check_path_used(raw, path, file=ctx.label)
        except InputError as exc:
            raise ctx.err(exc.reason, key) from None
        if path not in nominal:
            try:
                _find(raw, path)
                known = True
            except InputError:
                known = False
            if known:
                raise ctx.err(f"'{path}' is not a numeric parameter of this mission; "
                              + dispersible(nominal), key)
            s = _close_path(path, nominal)
            if s:
                raise ctx.err(f"unknown parameter path '{path}'; did you mean '{s}'?", key)
            slots = {}
            for slot in _slots(raw):
                slots.setdefault(slot.path, slot)
            raise ctx.err(f"unknown parameter path '{path}'{_path_hint(path, slots)}; "
                          + dispersible(nominal), key)
        out.append((path, _distribution(v, nominal[path], key, ctx)))
    return tuple(out)


def _wind_dispersion(raw_disp, ctx):
    """``[dispersion.wind]`` (``io.winddisp``), or None."""
    if not isinstance(raw_disp, dict) or "wind" not in raw_disp:
        return None
    from lhvts.io.winddisp import parse_wind_dispersion
    return parse_wind_dispersion(raw_disp["wind"], ctx)


# ---------------------------------------------------------------------------------------------
# Routines (issue 14: user code; docs/routines.md)

ALLOW_CODE_FLAG = "--allow-code"     # the command-line flag; the API's is allow_code=True
_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_ROUTINE_KINDS = ("before", "during", "after")
_DURING_HOOKS = ("force", "pitch_rate", "elevation", "alpha", "states")   # what a during-routine computes


def routine_file(name, base_dir: Path, key: str, ctx) -> Path:
    """The routine's Python file, resolved inside the mission's own folder: a relative path
    without '..', to an existing .py file that (after symbolic links) stays in that folder."""
    if not isinstance(name, str) or not name.strip():
        raise ctx.err(f"expected the name of a Python file next to the mission, got {_what(name)}", key)
    p = Path(name)
    if p.is_absolute() or name.startswith(("/", "\\", "~")) or re.match(r"^[A-Za-z]:", name):
        raise ctx.err(f"'{name}' is an absolute path; a routine file must lie in the mission's own "
                      "folder (give its name relative to the mission file)", key)
    if ".." in re.split(r"[/\\]", name):
        raise ctx.err(f"'{name}' leaves the mission's folder ('..'); a routine file must lie in "
                      "the mission's own folder", key)
    if p.suffix != ".py":
        raise ctx.err(f"'{name}' is not a Python file (.py)", key)
    base = Path(base_dir).resolve()
    full = (base / p).resolve()
    if not full.is_relative_to(base):
        raise ctx.err(f"'{name}' resolves outside the mission's folder ({full}); a routine file "
                      "must lie in the mission's own folder", key)
    if not full.is_file():
        raise ctx.err(f"no such routine file '{name}' in {base}", key)
    return full


def _routine_parameters(d, key, ctx) -> tuple[tuple[str, Any], ...]:
    if d is None:
        return ()
    if not isinstance(d, dict):
        raise ctx.err(f"expected a table of scalars, got {_what(d)}", key)
    out = []
    for name, v in d.items():
        k = f"{key}.{name}"
        if not _IDENT.fullmatch(str(name)):
            raise ctx.err("a routine parameter's name must be a Python identifier (letters, "
                          "digits, '_')", k)
        if isinstance(v, bool) or isinstance(v, str):
            out.append((str(name), v))
        elif _is_number(v):
            out.append((str(name), _number(v, k, ctx) if isinstance(v, float) else int(v)))
        else:
            raise ctx.err(f"expected a scalar (number, string or true/false), got {_what(v)}", k)
    return tuple(out)


def _routine(d, i: int, ctx) -> spec.Routine:
    prefix = f"routine[{i}]"
    if not isinstance(d, dict):
        raise ctx.err(f"expected a table, got {_what(d)}; write [[routine]] sections", prefix)
    v = _section(d, _SCHEMA["routine"], prefix, ctx)
    if not _IDENT.fullmatch(v["function"]):
        raise ctx.err(f"expected the name of a Python function, got {v['function']!r}",
                      f"{prefix}.function")
    path = routine_file(v["file"], ctx.base_dir, f"{prefix}.file", ctx)
    data = path.read_bytes()
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        raise ctx.err(f"'{v['file']}' is not UTF-8 text", f"{prefix}.file") from None
    summary = v["summary"]
    if summary is None:
        summary = ()
    elif v["kind"] != "after":
        raise ctx.err("only after-routines return summary quantities", f"{prefix}.summary")
    elif not isinstance(summary, list) or not all(isinstance(x, str) and _IDENT.fullmatch(x)
                                                  for x in summary):
        raise ctx.err("expected a list of summary quantity names (Python identifiers), got "
                      f"{_what(summary)}", f"{prefix}.summary")
    parameters = _routine_parameters(v["parameters"], f"{prefix}.parameters", ctx)
    if v["kind"] == "during":
        bad = [n for n, x in parameters if isinstance(x, (bool, str))]
        if bad:
            raise ctx.err("a during-routine runs inside the compiled flight: its parameters must "
                          "be numbers", f"{prefix}.parameters.{bad[0]}")
    states, initial, err = _routine_states(v, prefix, ctx)
    return spec.Routine(kind=v["kind"], file=v["file"], function=v["function"],
                        parameters=parameters, summary=tuple(summary), source=text,
                        sha256=hashlib.sha256(data).hexdigest(),
                        hook=v["hook"] if v["kind"] == "during" else "",
                        frame=v["frame"] if v["kind"] == "during" else "",
                        states=states, initial=initial, error_control=err)


def _reserved_names() -> set[str]:
    """Names an extra state cannot take: the history's columns and the aux quantities."""
    from lhvts.core.layout import COLUMNS
    return set(COLUMNS) | set(quantity_names())


def check_states(states, initial, prefix, ctx) -> None:
    """issue 14 items 2, 5: a states routine's names (identifiers, distinct, no built-in column
    or quantity) and initial values (finite numbers, one per state)."""
    if not isinstance(states, (list, tuple)) or not states or not all(
            isinstance(x, str) and _IDENT.fullmatch(x) for x in states):
        raise ctx.err("a during-routine with hook = \"states\" needs states = [names] (Python "
                      f"identifiers), got {_what(states)}", f"{prefix}.states")
    reserved = _reserved_names()
    for name in states:
        if name in reserved or name.lower() in reserved:
            raise ctx.err(f"extra state '{name}' clashes with a built-in history column or "
                          "quantity of that name; choose another", f"{prefix}.states")
    if len(set(states)) != len(states):
        raise ctx.err("the extra states' names must differ", f"{prefix}.states")
    if not isinstance(initial, (list, tuple)) or len(initial) != len(states) or not all(
            _is_number(x) and not isinstance(x, bool) and math.isfinite(float(x)) for x in initial):
        raise ctx.err(f"one finite initial value per state ({len(states)}), got "
                      f"{_what(initial)}", f"{prefix}.initial")


def _routine_states(v, prefix, ctx):
    if v["kind"] != "during" or v["hook"] != "states":
        return (), (), True
    states = v["states"] or []
    table = v["initial"] if v["initial"] is not None else {}
    if not isinstance(table, dict):
        raise ctx.err(f"expected a table {{state = number}}, got {_what(table)}", f"{prefix}.initial")
    if isinstance(states, list):
        for name in table:
            if name not in states:
                raise ctx.err(f"'{name}' is not one of the states ({', '.join(map(str, states))})",
                              f"{prefix}.initial.{name}")
    initial = [table.get(n, 0.0) for n in states] if isinstance(states, list) else []
    check_states(states, initial, prefix, ctx)
    return tuple(states), tuple(float(x) for x in initial), bool(v["error_control"])


def _routines(raw_routines, ctx) -> tuple[spec.Routine, ...]:
    if raw_routines is None:
        return ()
    if isinstance(raw_routines, dict):
        raise ctx.err("write [[routine]] (an array of tables, one per routine), not [routine]",
                      "routine")
    if not isinstance(raw_routines, list):
        raise ctx.err(f"expected [[routine]] tables, got {_what(raw_routines)}", "routine")
    out = tuple(_routine(d, i, ctx) for i, d in enumerate(raw_routines))
    ctx.state_names = tuple(n for r in out for n in r.states)
    for hook in _DURING_HOOKS:
        hooks = [i for i, r in enumerate(out) if r.kind == "during" and r.hook == hook]
        if len(hooks) > 1:
            raise ctx.err(f"at most one during-routine with hook = \"{hook}\" (routine "
                          f"{hooks[0]} already is one)", f"routine[{hooks[1]}].hook")
    seen: dict[str, int] = {n: i for i, r in enumerate(out) for n in r.states}   # user.<name>
    for i, r in enumerate(out):
        for name in r.summary:
            if name in seen:
                raise ctx.err(f"summary quantity '{name}' is also returned by routine {seen[name]}",
                              f"routine[{i}].summary")
            seen[name] = i
    return out


def code_refusal(m_or_routines, label: str | None) -> InputError:
    """The error of a mission that names routine files when code is not allowed."""
    routines = getattr(m_or_routines, "routines", m_or_routines)
    files = ", ".join(dict.fromkeys(f"'{r.file}'" for r in routines))
    return InputError(f"this mission runs Python code from routine file {files}; a mission file is "
                      f"data, so its code runs only when you allow it: pass {ALLOW_CODE_FLAG} "
                      "(Python API: allow_code=True) if you trust that file", file=label,
                      key="routine[0].file")


def check_code_allowed(m: spec.Mission) -> None:
    """InputError (exit 2) naming the routine files and the flag unless the mission's routines
    may run."""
    if m.routines and not m.allow_code:
        raise code_refusal(m, m.source)


# ---------------------------------------------------------------------------------------------
# Checks between keys (shared by files and by Missions built in Python)

def _check_initial_velocity(st: spec.InitialState, given: set, env: spec.Environment, ctx) -> None:
    """The velocity of [initial_state] in one form: velocity_east_mps / velocity_up_mps, or
    speed_mps or mach with flight_path_angle_deg; the axis by elevation_deg or alpha_deg."""
    p = "initial_state"
    polar = [k for k in ("speed_mps", "mach") if k in given]
    if len(polar) == 2:
        raise ctx.err("give either speed_mps or mach, not both", f"{p}.mach")
    comps = [k for k in ("velocity_east_mps", "velocity_north_mps", "velocity_up_mps") if k in given]
    if polar and comps:
        raise ctx.err(f"give the velocity either as {polar[0]} with flight_path_angle_deg or as "
                      "velocity_east_mps / velocity_up_mps, not both", f"{p}.{comps[0]}")
    if polar and "flight_path_angle_deg" not in given:
        raise ctx.err(f"{polar[0]} needs flight_path_angle_deg (the Earth-relative flight path "
                      "angle above the horizontal, in the flight direction)", f"{p}.flight_path_angle_deg")
    if "flight_path_angle_deg" in given and not polar:
        raise ctx.err("is used only together with speed_mps or mach", f"{p}.flight_path_angle_deg")
    if "heading_deg" in given and "direction" in given:
        raise ctx.err("give either heading_deg or direction (east = heading 90, west = 270), not "
                      "both", f"{p}.direction")
    if "heading_deg" in given and comps:          # the components' horizontal direction
        e, n = st.velocity_east_mps, st.velocity_north_mps
        if e != 0.0 or n != 0.0:
            h = math.degrees(math.atan2(e, n)) % 360.0
            d = abs((h - st.heading_deg + 180.0) % 360.0 - 180.0)
            if d > 1e-6:
                raise ctx.err(f"is {_fmt(st.heading_deg)} deg but velocity_east_mps / "
                              f"velocity_north_mps point to {_fmt(h)} deg (a heading must agree "
                              "with the horizontal velocity)", f"{p}.heading_deg")
    if "alpha_deg" in given and "elevation_deg" in given:
        raise ctx.err("give either elevation_deg or alpha_deg (the axis above the air-relative "
                      "velocity), not both", f"{p}.alpha_deg")
    if "mach" in polar:
        from lhvts.core.compile import initial_speed_of_sound
        if not initial_speed_of_sound(env, st.altitude_m) > 0:
            raise ctx.err(f"needs a speed of sound at altitude_m = {_fmt(st.altitude_m)} m, but the "
                          f"atmosphere '{env.atmosphere}' has none there; give speed_mps", f"{p}.mach")


def _check_launch(launch: spec.Launch, given: set, ctx) -> None:
    """azimuth_deg and the direction shorthand agree when both are given."""
    if "azimuth_deg" in given and "direction" in given:
        want = 90.0 if launch.direction == "east" else 270.0
        if abs((launch.azimuth_deg - want + 180.0) % 360.0 - 180.0) > 1e-9:
            raise ctx.err(f"is {_fmt(launch.azimuth_deg)} deg but direction = "
                          f"'{launch.direction}' means azimuth {want:g} deg: give one of them, or "
                          "make them agree", "launch.azimuth_deg")


def _check_ground(env: spec.Environment, launch, initial_state, ctx) -> None:
    """A flight starts at or above the ground (environment.ground_altitude_m): below it, its
    first instant would already be an impact."""
    if env.ground_altitude_m is None:
        return
    key = "launch.altitude_m" if initial_state is None else "initial_state.altitude_m"
    start = ((launch or spec.Launch()).altitude_m if initial_state is None
             else initial_state.altitude_m)
    why = ground_violation(start, env.ground_altitude_m, key)
    if why is not None:
        raise ctx.err(why, "environment.ground_altitude_m")


def ground_violation(start_m: float, ground_m: float, start_key: str) -> str | None:
    """The message when the start altitude lies below the ground, else None."""
    if not start_m < ground_m:
        return None
    return (f"is {_fmt(ground_m)} m, above the start ({start_key} = {_fmt(start_m)} m): a flight "
            f"cannot start below the ground (lower environment.ground_altitude_m or raise "
            f"{start_key})")


MAX_STEPS_LIMIT = 2 ** 62      # integrator.max_steps must fit the engine's int64


def _check_integrator(integrator: spec.Integrator, ctx) -> None:
    if integrator.max_steps > MAX_STEPS_LIMIT:
        raise ctx.err(f"must be <= {MAX_STEPS_LIMIT:.4g} (got {integrator.max_steps:.4g})",
                      "integrator.max_steps")
    if integrator.method == "rk4" and integrator.step_s > RK4_STEP_MAX_S:
        raise ctx.err(f"must be <= {RK4_STEP_MAX_S:g} s for the rk4 method (got {integrator.step_s:g}; "
                      "a fixed step that long steps over the flight's events)", "integrator.step_s")
    if integrator.method == "rk4" and integrator.max_time_s / integrator.step_s > integrator.max_steps:
        raise ctx.err(f"{integrator.step_s:g} s steps over max_time_s = {integrator.max_time_s:g} s "
                      f"would take {integrator.max_time_s / integrator.step_s:.3g} steps, more than "
                      f"max_steps = {integrator.max_steps}", "integrator.step_s")
    if integrator.max_time_s / integrator.output_step_s > 2_000_000:
        raise ctx.err(f"output every {integrator.output_step_s:g} s over max_time_s = "
                      f"{integrator.max_time_s:g} s would write more than 2 million samples",
                      "integrator.output_step_s")


def _range_safety(d, ctx) -> spec.RangeSafety:
    """[range_safety] of a file: the section's keys, then the polygon (``_check_range_safety``)."""
    v = _section(d, _SCHEMA["range_safety"], "range_safety", ctx)
    lat = _num_list(v["latitude_deg"], "range_safety.latitude_deg", ctx)
    lon = _num_list(v["longitude_deg"], "range_safety.longitude_deg", ctx)
    rs = spec.RangeSafety(latitude_deg=tuple(lat), longitude_deg=tuple(lon), name=v["name"])
    _check_range_safety(rs, ctx)
    return rs


def _check_range_safety(rs: spec.RangeSafety, ctx) -> None:
    """The polygon: latitudes and longitudes of the same length, finite, in range, then the
    rules of ``lhvts.geography.polygon_problem`` on the vertices as written (at least 3
    distinct; a repeated first vertex at the end closes the ring, as GeoJSON writes it; at most
    360 deg of longitude; no lone vertex at a pole; not self-intersecting; some area)."""
    sch = _SCHEMA["range_safety"]
    if rs.name is not None and not isinstance(rs.name, str):
        raise ctx.err(f"expected a string, got {_what(rs.name)}", "range_safety.name")
    cols = {}
    for key in ("latitude_deg", "longitude_deg"):
        full = f"range_safety.{key}"
        vals = getattr(rs, key)
        if not isinstance(vals, (tuple, list)):
            raise ctx.err(f"expected a list of numbers, got {_what(vals)}", full)
        for i, x in enumerate(vals):
            if not _is_number(x):
                raise ctx.err(f"element {i} is {_what(x)}, expected a number", full)
            if not math.isfinite(float(x)):
                raise ctx.err(f"element {i} must be a finite number (got {x})", full)
            _check_range(float(x), sch[key].ranges, full, ctx, f"element {i} ")
        cols[key] = np.asarray(vals, dtype=float)
    lat, lon = cols["latitude_deg"], cols["longitude_deg"]
    if len(lat) != len(lon):
        raise ctx.err(f"has {len(lon)} vertices but range_safety.latitude_deg has {len(lat)}: "
                      "give one longitude per latitude", "range_safety.longitude_deg")
    problem = polygon_problem(lat, lon)
    if problem is not None:
        raise ctx.err(problem[1], f"range_safety.{problem[0]}")


def _check_window(w: spec.Window, ctx) -> None:
    if not w.altitude_min_m < w.altitude_max_m:
        raise ctx.err(f"must be < altitude_max_m = {_fmt(w.altitude_max_m)} "
                      f"(got {_fmt(w.altitude_min_m)})", "window.altitude_min_m")


# ---------------------------------------------------------------------------------------------
# Missions built or edited in Python: the same rules (the schema above), on the dataclasses

def _spec_value(v):
    """numpy scalars as Python numbers, so that the file's rules apply to them unchanged."""
    if isinstance(v, np.generic) and not isinstance(v, np.bool_):
        return v.item()
    return v


def _spec_section(obj, cls, schema: dict[str, _Key], prefix: str, ctx, skip=()) -> None:
    """The schema's type, range, choice and selector rules on the fields of a spec dataclass
    (``None`` is allowed where the key is optional)."""
    if not isinstance(obj, cls):
        raise ctx.err(f"expected a lhvts.spec.{cls.__name__}, got {type(obj).__name__}", prefix)
    values = {}
    for key, ks in schema.items():
        if key in skip or key not in cls.__dataclass_fields__:
            continue
        full = _join(prefix, key)
        v = _spec_value(getattr(obj, key))
        values[key] = v
        if ks.kind == "table":
            if v is not None:
                _spec_table(v, key, full, ctx)
            continue
        if ks.kind not in _SCALAR:
            continue
        if v is None:
            if ks.default is not None:      # required, or a key with a default value
                raise ctx.err("must be given (got None)", full)
            continue
        _scalar(v, ks, full, ctx)
    for key, ks in schema.items():
        if ks.needs is None or key not in values or values[key] is None:
            continue
        default = _dflt(cls, key)
        if values[key] == default:       # a dataclass cannot tell "not written" from the default
            continue
        sel = ks.needs[0]
        if not _applies(ks, values, schema):
            raise ctx.err(_needs_message(ks, {sel: values.get(sel)}, schema, prefix),
                          _join(prefix, key))


def _spec_table(tab, kind: str, key: str, ctx) -> None:
    tk = _TABLES[kind]
    if not isinstance(tab, spec.Table):
        raise ctx.err(f"expected a lhvts.spec.Table, got {type(tab).__name__}", key)
    if tuple(tab.axes) not in tk.axes or len(tab.grid) != len(tab.axes):
        forms = " or ".join("(" + ", ".join(ax) + ")" for ax in tk.axes)
        raise ctx.err(f"needs axes {forms} (got {tuple(tab.axes)})", key)
    grid = [check_breakpoints(g, key=f"{key}.{a}", file=ctx.label, min_points=tk.min_points)
            for a, g in zip(tab.axes, tab.grid)]
    arr = check_values(tab.values, tuple(g.size for g in grid), key=f"{key}.{tk.value_key}",
                       file=ctx.label)
    if tk.nonneg and np.any(arr < 0):
        raise ctx.err(f"values must be >= 0 (found {_fmt(float(arr.min()))})", f"{key}.{tk.value_key}")


def _spec_stage_name(name, i, seen, ctx) -> None:
    if not isinstance(name, str):
        raise ctx.err(f"expected a string, got {_what(name)}", f"stage[{i}].name")
    if not name or _BAD_NAME.search(name):
        raise ctx.err(f"stage name {name!r} must be non-empty, without spaces, dots, quotes or "
                      "'=' (it is used in parameter paths such as stage.<name>.inert_mass_kg)",
                      f"stage[{i}].name")
    if name in seen:
        raise ctx.err(f"duplicate stage name '{name}' (names must be unique)", f"stage[{i}].name")


def _spec_stages(m: spec.Mission, ctx) -> dict[str, spec.Stage]:
    stages = m.stages
    if not isinstance(stages, (tuple, list)) or not stages:
        raise ctx.err("a mission needs at least one stage", "stage")
    by_name: dict[str, spec.Stage] = {}
    for i, st in enumerate(stages):
        if not isinstance(st, spec.Stage):
            raise ctx.err(f"expected a lhvts.spec.Stage, got {type(st).__name__}", f"stage[{i}]")
        _spec_stage_name(st.name, i, by_name, ctx)
        prefix = f"stage.{st.name}"
        _spec_section(st, spec.Stage, _SCHEMA["stage"], prefix, ctx, skip=("name",))
        if st.mass_properties is not None:               # the rigid model
            _spec_section(st.mass_properties, spec.MassProperties, _SCHEMA["mass_properties"],
                          f"{prefix}.mass_properties", ctx)
        mo = st.motor
        if mo is not None:
            mp = f"{prefix}.motor"
            _spec_section(mo, spec.Motor, _SCHEMA["motor"], mp, ctx, skip=("thrust",))
            if mo.propellant_mass_kg is None:
                raise ctx.err("missing required key 'propellant_mass_kg'", f"{mp}.propellant_mass_kg")
            if (mo.thrust is None) == (mo.constant_thrust_N is None):
                raise ctx.err("give either thrust (a table) or constant_thrust_N, and not both",
                              f"{mp}.thrust")
            if mo.thrust is not None:
                _spec_table(mo.thrust, "thrust", f"{mp}.thrust", ctx)
                if mo.thrust.grid[0][0] < 0:
                    raise ctx.err("thrust times are since ignition and must start at >= 0",
                                  f"{mp}.thrust.time_s")
                if not np.any(np.asarray(mo.thrust.values) > 0):
                    raise ctx.err("thrust is zero everywhere", f"{mp}.thrust.thrust_N")
            elif mo.isp_s is None:
                raise ctx.err("constant_thrust_N needs isp_s (the propellant burns at thrust / "
                              "(isp_s * isp_g0_mps2) until it is gone)", f"{mp}.isp_s")
            if mo.propellant_remaining is not None and mo.isp_s is not None:
                raise ctx.err("give either isp_s or a propellant_remaining table, not both",
                              f"{mp}.propellant_remaining")
            _scalar(_spec_value(mo.case_mass_kg), _Key("number", ranges=(">=0",)),
                    f"{mp}.case_mass_kg", ctx)
        ae = st.aero
        if ae is not None:
            _spec_section(ae, spec.Aero, _SCHEMA["aero"], f"{prefix}.aero", ctx)
            if ae.cd is None:
                raise ctx.err("missing required key 'cd' (a drag-coefficient table)", f"{prefix}.aero.cd")
        elif m.environment.atmosphere != "none":
            raise ctx.err("missing aero: the aerodynamics of the stack from this stage up are "
                          f"required (the atmosphere is '{m.environment.atmosphere}')", f"{prefix}.aero")
        _spec_recovery(st, prefix, ctx)                                     # issue 12 item 4
        by_name[st.name] = st
    _check_nose(list(stages), ctx)
    return by_name


def _spec_recovery(st: spec.Stage, prefix: str, ctx) -> None:
    """The schema's rules on a Python-built stage's recovery devices and aerodynamic
    configurations (issue 12 item 4)."""
    for field, cls in (("recovery", spec.Recovery), ("aero_configs", spec.AeroConfig)):
        items = getattr(st, field)
        if not isinstance(items, (tuple, list)):
            raise ctx.err(f"expected a tuple of lhvts.spec.{cls.__name__}, got "
                          f"{type(items).__name__}", f"{prefix}.{field}")
    for i, r in enumerate(st.recovery):
        _spec_section(r, spec.Recovery, _SCHEMA["recovery"], f"{prefix}.recovery[{i}]", ctx,
                      skip=("reefing",))
        if not isinstance(r.reefing, (tuple, list)):
            raise ctx.err("expected a tuple of lhvts.spec.Reefing", f"{prefix}.recovery[{i}].reefing")
        for j, rf in enumerate(r.reefing):
            _spec_section(rf, spec.Reefing, _SCHEMA["reefing"],
                          f"{prefix}.recovery[{i}].reefing[{j}]", ctx)
    _check_recovery(st.recovery, prefix, ctx)
    if st.aero_configs and st.aero is None:
        raise ctx.err("an alternative aerodynamic configuration needs the stage's aero",
                      f"{prefix}.aero_configs")
    seen: set[str] = {BASE_AERO_CONFIG}
    for i, c in enumerate(st.aero_configs):
        key = f"{prefix}.aero_configs[{i}]"
        _spec_section(c, spec.AeroConfig, _SCHEMA["aero_config"], key, ctx)
        _check_item_name(c.name, f"{key}.name", "aerodynamic configuration", seen, ctx)
        seen.add(c.name)
        if c.cd is None:
            raise ctx.err("missing required key 'cd' (a drag-coefficient table)", f"{key}.cd")


def _spec_events(m: spec.Mission, by_name: dict[str, spec.Stage], ctx) -> None:
    last = m.stages[-1].name
    for i, ev in enumerate(m.events or ()):
        prefix = f"event[{i}]"
        if not isinstance(ev, spec.Event):
            raise ctx.err(f"expected a lhvts.spec.Event, got {type(ev).__name__}", prefix)
        _scalar(_spec_value(ev.delay_s), _SCHEMA["event"]["delay_s"], f"{prefix}.delay_s", ctx)
        _check_event_form(ev, prefix, ctx)
        if ev.compound:
            for k, c in enumerate(ev.when):
                _spec_condition(c, by_name, m.launch is not None, f"{prefix}.when[{k}]", ctx)
        else:
            _spec_condition(ev.when, by_name, m.launch is not None, f"{prefix}.when", ctx)
        if ev.after is not None:
            _spec_condition(ev.after, by_name, m.launch is not None, f"{prefix}.after", ctx)
        key = f"{prefix}.do"
        for a in ev.actions:      # no actions: a marker event (logged), allowed in Python
            if not isinstance(a, spec.Action):
                raise ctx.err(f"expected a lhvts.spec.Action, got {type(a).__name__}", key)
            if a.kind in ("ignite", "jettison"):
                _stage_ref(a.stage or "", f"{a.kind}:{a.stage}", by_name, key, ctx,
                           motor=(a.kind == "ignite"))
                if a.kind == "jettison" and a.stage == last:
                    raise ctx.err(f"cannot jettison '{a.stage}': it is the last stage (the payload)", key)
            elif a.kind == "dynamics":
                if a.dynamics not in _DYNAMICS_MODELS:
                    raise ctx.err(f"the dynamic model must be one of {', '.join(_DYNAMICS_MODELS)} "
                                  f"(got {a.dynamics!r})", key)
                if a.dynamics == "program" and m.pitch_program is None:
                    raise ctx.err("'dynamics:program' needs a pitch program", key)
            elif a.kind == "turning_frame":
                if a.dynamics not in _TURNING_FRAMES:
                    raise ctx.err(f"the turning frame must be one of {', '.join(_TURNING_FRAMES)} "
                                  f"(got {a.dynamics!r})", key)
            elif a.kind in _ACTION_NUMBER:
                _scalar(_spec_value(a.value), _Key("number", ranges=_action_ranges(a.kind)),
                        f"{key} ({a.kind})", ctx)
            elif a.kind == "alpha_schedule":
                if m.guidance.alpha_schedule is None:
                    raise ctx.err("'alpha_schedule' needs a guidance alpha_schedule table", key)
            elif a.kind == "bank_schedule":
                if m.guidance.bank_schedule is None:
                    raise ctx.err("'bank_schedule' needs a guidance bank_schedule table", key)
            elif a.kind == "alpha_routine":                                 # issue 14
                if not any(r.kind == "during" and r.hook == "alpha" for r in m.routines):
                    raise ctx.err("'alpha_routine' needs a [[routine]] with kind = \"during\" "
                                  "and hook = \"alpha\"", key)
            elif a.kind in ("deploy", "release"):
                _device_ref(f"{a.stage}.{a.target}", f"{a.kind}:{a.stage}.{a.target}", by_name,
                            key, ctx, a.kind)
            elif a.kind == "aero_config":
                _config_ref(f"{a.stage}.{a.target}", f"aero_config:{a.stage}.{a.target}",
                            by_name, key, ctx)
            elif a.kind != "stop":
                raise ctx.err(_unknown(a.kind, _ACTION_NAMES, "action"), key)
    _check_guidance(m.events, m.guidance, ctx)


def _spec_condition(c, by_name: dict[str, spec.Stage], has_rail: bool, key: str, ctx) -> None:
    """One condition of a Mission built in Python (``when``, an element of a compound ``when``,
    or ``after``)."""
    if isinstance(c, list):
        raise ctx.err("a list of conditions is a tuple of lhvts.spec.Condition in Python "
                      "(Event(when=(Condition(...), Condition(...)), ...))", key)
    if not isinstance(c, spec.Condition):
        raise ctx.err(f"expected a lhvts.spec.Condition, got {type(c).__name__}", key)
    if c.kind in _COND_STAGE:
        _stage_ref(c.stage or "", f"{c.kind}:{c.stage}", by_name, key, ctx, motor=True)
    elif c.kind in _COND_NUMBER:
        _scalar(_spec_value(c.value), _Key("number", ranges=_COND_NUMBER[c.kind]),
                f"{key} ({c.kind})", ctx)
    elif c.kind in _COND_QUANTITY:
        _quantity(str(c.quantity), key, ctx)
        _scalar(_spec_value(c.value), _Key("number"), f"{key} ({c.kind})", ctx)
    elif c.kind == "rail_exit" and not has_rail:
        raise ctx.err("'rail_exit' never happens: the mission starts from an initial state, "
                      "not on a rail", key)
    elif c.kind not in _COND_PLAIN:
        raise ctx.err(_unknown(c.kind, list(_COND_PLAIN) + list(_COND_STAGE) + list(_COND_NUMBER)
                               + list(_COND_QUANTITY), "condition"), key)


def _check_guidance(events, guidance: spec.Guidance, ctx) -> None:
    """The attitude commands against [guidance]: a pitch_rate_dps: action faster than
    max_pitch_rate_dps is refused (the engine would clamp it); an attitude command followed by
    a dynamics: action in the same event would be replaced at once; the schedule's alpha is in
    (-90, 90)."""
    sched = guidance.alpha_schedule
    if sched is not None and np.any(np.abs(np.asarray(sched.values, float)) >= 90.0):
        raise ctx.err("alpha must be in (-90, 90) deg", "guidance.alpha_schedule.alpha_deg")
    lim = guidance.max_pitch_rate_dps
    for i, ev in enumerate(events):
        command = None
        for a in ev.actions:
            if a.kind == "pitch_rate_dps" and lim is not None and abs(a.value) > lim:
                raise ctx.err(f"'pitch_rate_dps:{_fmt(a.value)}' is faster than guidance."
                              f"max_pitch_rate_dps = {_fmt(lim)}", f"event[{i}].do")
            if a.kind == "flight_path_deg" and guidance.max_alpha_deg is None:
                raise ctx.err("'flight_path_deg:' needs guidance.max_alpha_deg: the hold's angle "
                              "of attack is solved within +-max_alpha_deg", f"event[{i}].do")
            if a.kind in ("alpha_deg", "alpha_schedule", "alpha_routine",
                          "flight_path_deg"):
                command = a.kind
            elif a.kind == "dynamics" and command is not None:
                raise ctx.err(f"the '{command}' command is replaced at once by the "
                              f"'dynamics:{a.dynamics}' after it (actions run in order): write "
                              "the dynamics: action first", f"event[{i}].do")


def raw_is_current(m: spec.Mission) -> bool:
    """Whether ``m.raw`` (the TOML dict it was read from) still describes ``m``: False after a
    ``dataclasses.replace`` that changed what flies (then the raw dict must not be used to
    re-build the mission: overrides, Dask payloads). Compared on the compiled arrays."""
    if m.raw is None:
        return False
    from lhvts.core.compile import compile_mission
    try:
        again = mission_from_dict(m.raw, source=m.source,
                                  base_dir=Path(m.source).parent if m.source else None,
                                  allow_code=m.allow_code)
        a, b = compile_mission(m), compile_mission(again)
    except InputError:
        return False
    return (a.P.shape == b.P.shape and np.array_equal(a.P, b.P, equal_nan=True)
            and np.array_equal(a.I, b.I) and a.T.shape == b.T.shape
            and np.array_equal(a.T, b.T, equal_nan=True) and a.paths == b.paths
            and m.dispersion == again.dispersion and m.routines == again.routines
            and m.wind_dispersion == again.wind_dispersion)


def check_mission(m: spec.Mission) -> spec.Mission:
    """Apply the mission file's rules (``_SCHEMA``: types, ranges, choices, selectors, and the
    checks between keys) to a Mission built or edited in Python; returns it unchanged, or raises
    InputError naming the key (``stage.S31.inert_mass_kg: must be > 0 (got -5)``) and, when the
    Mission came from a file, that file."""
    if not isinstance(m, spec.Mission):
        raise InputError(f"expected a lhvts.spec.Mission, got {type(m).__name__}")
    ctx = _Ctx(m.source, Path(m.source).parent if m.source else Path.cwd())
    try:
        _check_spec(m, ctx)
    except InputError:
        raise
    except Exception as exc:  # a safety net, as for files
        raise ctx.err(f"invalid mission ({type(exc).__name__}: {exc})") from None
    return m


def _check_spec(m: spec.Mission, ctx) -> None:
    if not isinstance(m.name, str) or not m.name.strip():
        raise ctx.err(f"must be a non-empty string (got {m.name!r})", "mission.name")
    _spec_section(m.environment, spec.Environment, _SCHEMA["environment"], "environment", ctx)
    if m.launch is not None and m.initial_state is not None:
        raise ctx.err("give either launch (start on a rail) or initial_state, not both", "initial_state")
    if m.launch is None and m.initial_state is None:
        raise ctx.err("give launch (start on a rail) or initial_state", "launch")
    if m.launch is not None:
        _spec_section(m.launch, spec.Launch, _SCHEMA["launch"], "launch", ctx)
    else:
        _spec_section(m.initial_state, spec.InitialState, _SCHEMA["initial_state"], "initial_state", ctx)
        st = m.initial_state
        given = {k for k in ("speed_mps", "mach", "flight_path_angle_deg", "elevation_deg", "alpha_deg")
                 if getattr(st, k) is not None}
        given |= {k for k in ("velocity_east_mps", "velocity_north_mps", "velocity_up_mps")
                  if getattr(st, k) != 0.0}
        if st.direction is not None:
            given.add("direction")
        _check_initial_velocity(st, given, m.environment, ctx)
        if m.initial_state.dynamics == "program" and m.pitch_program is None:
            raise ctx.err("dynamics 'program' needs a pitch_program table", "initial_state.dynamics")
    _check_ground(m.environment, m.launch, m.initial_state, ctx)
    _spec_section(m.integrator, spec.Integrator, _SCHEMA["integrator"], "integrator", ctx)
    _check_integrator(m.integrator, ctx)
    _spec_section(m.dynamics, spec.Dynamics, _SCHEMA["dynamics"], "dynamics", ctx)
    _spec_section(m.guidance, spec.Guidance, _SCHEMA["guidance"], "guidance", ctx)
    if m.pitch_program is not None:
        _spec_table(m.pitch_program, "pitch_program", "pitch_program", ctx)
    by_name = _spec_stages(m, ctx)
    if isinstance(m.routines, tuple):
        ctx.state_names = tuple(n for r in m.routines if isinstance(r, spec.Routine)
                                for n in r.states)
    _spec_events(m, by_name, ctx)
    if m.window is not None:
        _spec_section(m.window, spec.Window, _SCHEMA["window"], "window", ctx)
        _check_window(m.window, ctx)
    _spec_routines(m, ctx)
    if m.range_safety is not None:
        if not isinstance(m.range_safety, spec.RangeSafety):
            raise ctx.err(f"expected a lhvts.spec.RangeSafety, got {type(m.range_safety).__name__}",
                          "range_safety")
        _check_range_safety(m.range_safety, ctx)


def _spec_routines(m: spec.Mission, ctx) -> None:
    """Routines of a Mission built in Python (``lhvts.routines.routine`` makes them)."""
    if not isinstance(m.routines, tuple):
        raise ctx.err(f"expected a tuple of lhvts.spec.Routine, got {_what(m.routines)}", "routine")
    for i, r in enumerate(m.routines):
        key = f"routine[{i}]"
        if not isinstance(r, spec.Routine):
            raise ctx.err(f"expected a lhvts.spec.Routine, got {type(r).__name__}", key)
        if r.kind not in _ROUTINE_KINDS:
            raise ctx.err(f"kind must be one of {', '.join(_ROUTINE_KINDS)} (got {r.kind!r})",
                          f"{key}.kind")
        if not isinstance(r.function, str) or not _IDENT.fullmatch(r.function):
            raise ctx.err(f"expected the name of a Python function, got {r.function!r}",
                          f"{key}.function")
        if not isinstance(r.source, str) or \
                hashlib.sha256(r.source.encode("utf-8")).hexdigest() != r.sha256:
            raise ctx.err("the routine's source and sha256 disagree; make routines with "
                          "lhvts.routines.routine(kind, file, function, ...), which reads the file",
                          f"{key}.file")
        for name, v in r.parameters:
            if not _IDENT.fullmatch(str(name)):
                raise ctx.err("a routine parameter's name must be a Python identifier",
                              f"{key}.parameters.{name}")
            if not (isinstance(v, (bool, str)) or (_is_number(v) and math.isfinite(float(v)))):
                raise ctx.err(f"expected a finite number, a string or true/false, got {_what(v)}",
                              f"{key}.parameters.{name}")
        if r.kind == "during" and (r.hook not in _DURING_HOOKS or r.frame not in ("body", "air")):
            raise ctx.err(f"a during-routine needs hook = 'force', 'pitch_rate', 'elevation', "
                          f"'alpha' or 'states' and frame = 'body' or 'air' "
                          f"(got {r.hook!r}, {r.frame!r})", f"{key}.hook")
        if r.kind == "during" and r.hook == "states":
            check_states(r.states, r.initial, key, ctx)
        elif r.states or r.initial:
            raise ctx.err("only a during-routine with hook = 'states' has states", f"{key}.states")
        if r.summary and (r.kind != "after" or not all(isinstance(x, str) and _IDENT.fullmatch(x)
                                                       for x in r.summary)):
            raise ctx.err("summary lists an after-routine's quantity names (identifiers)",
                          f"{key}.summary")


# ---------------------------------------------------------------------------------------------
# The mission

def mission_from_dict(raw: Mapping, *, source: str | None = None, base_dir: Path | None = None,
                      label: str | None = None, allow_code: bool = False) -> spec.Mission:
    """Validate a raw mission dict (as read from TOML) into a :class:`~lhvts.spec.Mission`.

    ``source`` is the file path (kept in ``Mission.source``; its stem is the default mission
    name); ``base_dir`` the folder table files are relative to (default: the source's folder,
    else the working directory); ``label`` names the file in messages (default ``source``).
    Raises InputError, and only InputError, on any problem.
    """
    if base_dir is None:
        base_dir = Path(source).parent if source else Path.cwd()
    ctx = _Ctx(label or (str(source) if source else None), Path(base_dir))
    try:
        return _build(raw, ctx, source, allow_code)
    except InputError:
        raise
    except Exception as exc:  # a safety net: weird input must never show a traceback
        raise ctx.err(f"invalid mission ({type(exc).__name__}: {exc})") from None


def _check_msis(e, ctx) -> None:
    """atmosphere = "nrlmsise00" needs the flight's date (the model's indices have defaults)."""
    if e["atmosphere"] != "nrlmsise00":
        return
    from lhvts.core.msisatm import check_date
    from lhvts.extras import require
    require("msis", key="environment.atmosphere", file=ctx.label)
    if e["date_utc"] is None:
        raise ctx.err("is required with atmosphere = \"nrlmsise00\" (the flight's date and time, "
                      "UTC, ISO 8601: for example \"2002-07-30T00:00\")", "environment.date_utc")
    why = check_date(e["date_utc"])
    if why is not None:
        raise ctx.err(f"'{e['date_utc']}' {why}", "environment.date_utc")


def _sounding_wind(name, ctx, atmosphere: str):
    """The east and north wind tables of a sounding file (``lhvts.io.sounding``: CSV or a
    University of Wyoming listing), relative to the mission's folder, and its temperature and
    pressure levels (``spec.SoundingAtmosphere``, None without temperatures or when the
    atmosphere is not a standard model)."""
    from lhvts.io.sounding import read_sounding
    path = Path(name).expanduser()
    path = path if path.is_absolute() else ctx.base_dir / path
    if not path.is_file():
        raise ctx.err(f"sounding file '{name}' not found (looked for {path})", "environment.sounding")
    s = read_sounding(path)
    grid = (np.asarray(s.altitude_m, float),)
    return (spec.Table(("altitude_m",), grid, np.asarray(s.east_mps, float)),
            spec.Table(("altitude_m",), grid, np.asarray(s.north_mps, float)),
            _sounding_air(s, atmosphere, ctx))


def _sounding_air(s, atmosphere: str, ctx):
    """The sounding's temperature levels (with the pressures where given) for the blend into
    the standard model (``core.soundatm``)."""
    if s.temperature_K is None:
        if s.pressure_Pa is not None:
            ctx.warn("the sounding's pressures are not used without temperatures: the "
                     "atmosphere is environment.atmosphere", "environment.sounding")
        return None
    if atmosphere not in ("us1962", "us1976", "nrlmsise00"):
        ctx.warn(f"the sounding's temperature and pressure are not used: they blend into a "
                 f"standard atmosphere (us1962, us1976) or nrlmsise00, not '{atmosphere}'",
                 "environment.sounding")
        return None
    ok = np.isfinite(s.temperature_K)
    if s.pressure_Pa is not None:
        ok &= np.isfinite(s.pressure_Pa)
    if not ok.any():
        return None
    pres = None if s.pressure_Pa is None else tuple(float(v) for v in s.pressure_Pa[ok])
    return spec.SoundingAtmosphere(tuple(float(v) for v in s.altitude_m[ok]),
                                   tuple(float(v) for v in s.temperature_K[ok]), pres)


def _build(raw, ctx, source, allow_code=False) -> spec.Mission:
    if not isinstance(raw, dict):
        raise ctx.err(f"a mission is a table of sections, got {_what(raw)}")
    _check_unknown(raw, _TOP_KEYS, "", ctx, noun="section")
    m = _section(raw.get("mission", {}), _SCHEMA["mission"], "mission", ctx)
    name = m["name"] if m["name"] is not None else (Path(source).stem if source else "mission")
    if not name.strip():
        raise ctx.err("must not be empty", "mission.name")

    e = _section(raw.get("environment", {}), _SCHEMA["environment"], "environment", ctx)
    w_raw, wind_north = e["wind"], None
    if isinstance(w_raw, dict) and "north_mps" in w_raw:     # issue 13: the north column
        if e["wind_north"] is not None:
            raise ctx.err("give the north wind either as a north_mps column of [environment.wind] "
                          "or as environment.wind_north, not both", "environment.wind.north_mps")
        w_raw = dict(w_raw)
        north = {"altitude_m": w_raw.get("altitude_m"), "north_mps": w_raw.pop("north_mps")}
        wind_north = _table(north, "wind_north", "environment.wind", ctx)
    elif e["wind_north"] is not None:
        wind_north = _table(e["wind_north"], "wind_north", "environment.wind_north", ctx)
    wind = _table(w_raw, "wind", "environment.wind", ctx) if w_raw is not None else None
    sounding_air = None
    if e["sounding"] is not None:
        if wind is not None or wind_north is not None:
            raise ctx.err("give the wind either as a sounding or as environment.wind, not both",
                          "environment.sounding")
        wind, wind_north, sounding_air = _sounding_wind(e["sounding"], ctx, e["atmosphere"])
    _check_msis(e, ctx)
    environment = spec.Environment(**{**e, "wind": wind, "wind_north": wind_north})

    if "launch" in raw and "initial_state" in raw:
        raise ctx.err("give either [launch] (start on a rail) or [initial_state], not both",
                      "initial_state")
    launch = initial_state = None
    if "initial_state" in raw:
        initial_state = spec.InitialState(**_section(raw["initial_state"], _SCHEMA["initial_state"],
                                                     "initial_state", ctx))
        _check_initial_velocity(initial_state, set(raw["initial_state"]), environment, ctx)
    else:
        launch = spec.Launch(**_section(raw.get("launch", {}), _SCHEMA["launch"], "launch", ctx))
        _check_launch(launch, set(raw.get("launch", {})), ctx)

    _check_ground(environment, launch, initial_state, ctx)
    integrator = spec.Integrator(**_section(raw.get("integrator", {}), _SCHEMA["integrator"],
                                            "integrator", ctx))
    _check_integrator(integrator, ctx)
    dynamics = spec.Dynamics(**_section(raw.get("dynamics", {}), _SCHEMA["dynamics"], "dynamics", ctx))

    pitch_program = program_azimuth = None
    if "pitch_program" in raw:
        pp = raw["pitch_program"]
        if isinstance(pp, dict) and "azimuth_deg" in pp:     # issue 13: the axis azimuth too
            pp = dict(pp)
            program_azimuth = _table({"time_s": pp.get("time_s"), "azimuth_deg": pp.pop("azimuth_deg")},
                                     "pitch_program_azimuth", "pitch_program", ctx)
            if not (np.all(program_azimuth.values >= -360.0)
                    and np.all(program_azimuth.values <= 720.0)):
                raise ctx.err("azimuths must be in [-360, 720] deg", "pitch_program.azimuth_deg")
        pitch_program = _table(pp, "pitch_program", "pitch_program", ctx)
    if initial_state is not None and initial_state.dynamics == "program" and pitch_program is None:
        raise ctx.err("dynamics 'program' needs a [pitch_program] table", "initial_state.dynamics")

    g = _section(raw.get("guidance", {}), _SCHEMA["guidance"], "guidance", ctx)
    if g["alpha_schedule"] is not None:
        g["alpha_schedule"] = _table(g["alpha_schedule"], "alpha_schedule",
                                     "guidance.alpha_schedule", ctx)
    if g["bank_schedule"] is not None:                                      # issue 13
        g["bank_schedule"] = _table(g["bank_schedule"], "bank_schedule",
                                    "guidance.bank_schedule", ctx)
        b = g["bank_schedule"].values
        if not (np.all(b >= -180.0) and np.all(b <= 180.0)):
            raise ctx.err("bank angles must be in [-180, 180] deg",
                          "guidance.bank_schedule.bank_deg")
    guidance = spec.Guidance(**g)

    stages = _stages(raw.get("stage"), environment.atmosphere, ctx)
    routines = _routines(raw.get("routine"), ctx)     # first: events may name extra states
    events = _events(raw.get("event"), stages, launch is not None, pitch_program is not None, ctx,
                     guidance.alpha_schedule is not None)
    _check_guidance(events, guidance, ctx)
    for i, e in enumerate(events):
        if any(a.kind == "bank_schedule" for a in e.actions) and guidance.bank_schedule is None:
            raise ctx.err("'bank_schedule' needs a [guidance.bank_schedule] table", f"event.{i}.do")

    window = None
    if "window" in raw:
        window = spec.Window(**_section(raw["window"], _SCHEMA["window"], "window", ctx))
        _check_window(window, ctx)

    dispersion = _dispersion(raw.get("dispersion"), raw, ctx)
    range_safety = _range_safety(raw["range_safety"], ctx) if "range_safety" in raw else None
    if routines and not allow_code:
        raise code_refusal(routines, ctx.label)
    return spec.Mission(
        name=name, description=m["description"], stages=stages, environment=environment,
        launch=launch, initial_state=initial_state, integrator=integrator, dynamics=dynamics,
        events=events, window=window, pitch_program=pitch_program, guidance=guidance,
        pitch_program_azimuth=program_azimuth,
        dispersion=dispersion, routines=routines, allow_code=bool(allow_code and routines),
        range_safety=range_safety, wind_dispersion=_wind_dispersion(raw.get("dispersion"), ctx),
        sounding_atmosphere=sounding_air,
        source=str(source) if source is not None else None, raw=copy.deepcopy(dict(raw)),
        warnings=tuple(ctx.warnings))


# ---------------------------------------------------------------------------------------------
# Files and built-in missions

def builtin_path(name: str) -> Path:
    """Path of the built-in mission file ``name``; InputError (with did-you-mean) if unknown."""
    p = BUILTIN_DIR / f"{name}.toml"
    if isinstance(name, str) and "/" not in name and "\\" not in name and p.is_file():
        return p
    names = sorted(q.stem for q in BUILTIN_DIR.glob("*.toml"))
    raise InputError(f"no built-in mission named '{name}'{_did_you_mean(str(name), names)} "
                     f"(built-in missions: {', '.join(names)})")


def builtin_missions() -> dict[str, tuple[Path, str]]:
    """Built-in missions: name -> (file path, one-line description)."""
    out = {}
    for p in sorted(BUILTIN_DIR.glob("*.toml")):
        try:
            m = tomllib.loads(p.read_text(encoding="utf-8")).get("mission", {})
        except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError):
            m = {}
        text = ""
        if isinstance(m, dict):
            text = m.get("description") or m.get("name") or ""
        line = next((ln.strip() for ln in str(text).splitlines() if ln.strip()), "")
        out[p.stem] = (p, line)
    return out


def _locate(source) -> tuple[Path, str]:
    """(path, label for messages) of a mission file path or built-in name."""
    s = str(source)
    as_path = isinstance(source, Path) or "/" in s or "\\" in s or s.lower().endswith(".toml")
    p = Path(s).expanduser()
    if p.is_file():
        return p, s
    if not as_path and (BUILTIN_DIR / f"{s}.toml").is_file():
        return BUILTIN_DIR / f"{s}.toml", f"<{s}>"
    if p.is_dir():
        raise InputError("cannot read mission file: it is a folder", file=s)
    if as_path:
        raise InputError("cannot read mission file: no such file", file=s)
    names = sorted(q.stem for q in BUILTIN_DIR.glob("*.toml"))
    raise InputError(f"no such mission file, and no built-in mission named '{s}'"
                     f"{_did_you_mean(s, names)} (built-in missions: {', '.join(names)})", file=s)


def _read_toml(path: Path, label: str) -> dict:
    try:
        text = path.read_bytes().decode("utf-8-sig")   # a leading BOM (Windows editors) is dropped
    except OSError as exc:
        raise InputError(f"cannot read mission file: {exc.strerror or exc}", file=label) from None
    except UnicodeDecodeError as exc:
        raise InputError(f"the mission file is not UTF-8 text ({exc.reason} at byte {exc.start})",
                         file=label) from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"TOML syntax error: {exc}", file=label) from None


def load_mission(source: str | Path, overrides: Iterable[str] | Mapping[str, Any] = (), *,
                 allow_code: bool = False) -> spec.Mission:
    """Read and validate a mission: ``source`` is a TOML file path or a built-in mission name.

    ``overrides`` are ``"PATH=VALUE"`` strings (``--set``) or a dict {path: value}, applied to
    the raw TOML before validation. ``allow_code``: the mission's ``[[routine]]`` files may run
    (``--allow-code``); without it a mission naming routine files is refused (InputError).
    """
    path, label = _locate(source)
    raw = apply_overrides(_read_toml(path, label), overrides, file=label)
    return mission_from_dict(raw, source=str(path), base_dir=path.parent, label=label,
                             allow_code=allow_code)


# ---------------------------------------------------------------------------------------------
# Parameter paths and overrides

@dataclass
class _Slot:
    path: str
    key: str
    spec: _Key
    container: Callable[[bool], dict | None]   # the dict holding the key (create=True makes it)
    implicit: bool                             # the default applies when the key is absent


def _sub(parent: dict, name: str, missing: str | None = None) -> Callable[[bool], dict | None]:
    """Getter of the section ``parent[name]``; with create=True it is made if absent, unless
    ``missing`` says why it cannot be (a stage's motor or aero section)."""
    def get(create: bool):
        d = parent.get(name)
        if d is None and create:
            if missing:
                raise InputError(missing, key=name)
            d = parent[name] = {}
        if not isinstance(d, dict):
            if create:
                raise InputError(f"[{name}] is not a table", key=name)
            return None
        return d
    return get


_TEXT_NUMBER = _Key("number")
_ACTION_NUMBER = ("pitch_rate_dps", "elevation_deg", "alpha_deg", "flight_path_deg", "bank_deg",
                  "spin_rps")


class _InText:
    """The number written inside an event string (``"time:15"``, ``"pitch_rate_dps:-0.3"``),
    seen as a one-key mapping {"value": number} so that get_path, set_path and numeric_paths
    treat it like any other key: reading parses the number after the colon, writing rewrites
    the string (``"time:15"`` with 14.5 -> ``"time:14.5"``)."""

    def __init__(self, holder, index):
        self.holder, self.index = holder, index     # holder[index] is the string

    def _parts(self) -> tuple[str, str]:
        kind, _, arg = str(self.holder[self.index]).rpartition(":")   # the number comes last
        return kind.strip(), arg.strip()

    def __contains__(self, key) -> bool:
        try:
            float(self._parts()[1])
        except ValueError:
            return False
        return key == "value"

    def __getitem__(self, key) -> float:
        return float(self._parts()[1])

    def __setitem__(self, key, value) -> None:
        if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
            raise InputError(f"expected a number, got {_what(value)}")
        text = str(int(value)) if isinstance(value, numbers.Integral) else repr(float(value))
        self.holder[self.index] = f"{self._parts()[0]}:{text}"


def _has_number(text) -> bool:
    return isinstance(text, str) and (_split(text)[0] in _COND_NUMBER
                                      or _split(text)[0] in _COND_QUANTITY)


def _event_number_slots(i: int, ev: dict) -> Iterator[_Slot]:
    """``event.<i>.value`` (the number of a time:/altitude_below:/... condition; of a list of
    conditions: ``event.<i>.when.<k>.value``), ``event.<i>.after.value`` (of the arming
    condition) and ``event.<i>.do.<j>`` (the value of a pitch_rate_dps:/elevation_deg:
    action), where the event's strings take one."""
    when = ev.get("when")
    if _has_number(when):
        c = _InText(ev, "when")
        yield _Slot(f"event.{i}.value", "value", _TEXT_NUMBER, lambda create, c=c: c, False)
    for k, part in enumerate(when if isinstance(when, list) else ()):
        if _has_number(part):
            c = _InText(when, k)
            yield _Slot(f"event.{i}.when.{k}.value", "value", _TEXT_NUMBER,
                        lambda create, c=c: c, False)
    if _has_number(ev.get("after")):
        c = _InText(ev, "after")
        yield _Slot(f"event.{i}.after.value", "value", _TEXT_NUMBER, lambda create, c=c: c, False)
    do = ev.get("do")
    if isinstance(do, str):             # a single action may be written without the list
        places = [(ev, "do")]
    else:
        places = [(do, j) for j in range(len(do))] if isinstance(do, list) else []
    for j, (holder, index) in enumerate(places):
        action = holder[index]
        if isinstance(action, str) and _split(action)[0] in _ACTION_NUMBER:
            c = _InText(holder, index)
            yield _Slot(f"event.{i}.do.{j}", "value", _TEXT_NUMBER, lambda create, c=c: c, False)


def _slots(raw: Mapping) -> Iterator[_Slot]:
    """Every addressable key of the mission (scalars and tables), in file order."""
    for sec in _PLAIN_SECTIONS:
        schema = _SCHEMA[sec]
        d = raw.get(sec)
        present = isinstance(d, dict)
        implicit = present or sec in ("environment", "integrator", "dynamics") or (
            sec == "launch" and "initial_state" not in raw)
        for key, ks in schema.items():
            if ks.kind in _SCALAR or ks.kind == "table":
                yield _Slot(f"{sec}.{key}", key, ks, _sub(raw, sec),
                            implicit and _applies(ks, d if present else {}, schema))
    stages = raw.get("stage")
    if isinstance(stages, list):
        for st in stages:
            if not isinstance(st, dict) or not isinstance(st.get("name"), str):
                continue
            name = st["name"]
            for key, ks in _SCHEMA["stage"].items():
                if ks.kind in _SCALAR and key != "name":
                    yield _Slot(f"stage.{name}.{key}", key, ks, lambda create, st=st: st, True)
            for sub in ("motor", "aero", "mass_properties"):
                subd = st.get(sub)
                present = isinstance(subd, dict)
                for key, ks in _SCHEMA[sub].items():
                    yield _Slot(f"stage.{name}.{sub}.{key}", key, ks,
                                _sub(st, sub, f"stage '{name}' has no [stage.{sub}] section"),
                                present and _applies(ks, subd, _SCHEMA[sub]))
            devices = st.get("recovery")                                    # issue 12 item 4
            for dev in devices if isinstance(devices, list) else []:
                if not isinstance(dev, dict) or not isinstance(dev.get("name"), str):
                    continue
                for key, ks in _SCHEMA["recovery"].items():
                    if key != "name":               # the scalars, and reefing (for --set)
                        yield _Slot(f"stage.{name}.recovery.{dev['name']}.{key}", key, ks,
                                    lambda create, dev=dev: dev, True)
            from lhvts.io.geometry import geometry_slots        # [stage.geometry]'s keys
            yield from geometry_slots(name, st)
    events = raw.get("event")
    if isinstance(events, list):
        for i, ev in enumerate(events):
            if isinstance(ev, dict):
                for key in ("when", "after", "delay_s"):
                    yield _Slot(f"event.{i}.{key}", key, _SCHEMA["event"][key],
                                lambda create, ev=ev: ev, True)
                yield from _event_number_slots(i, ev)
    routines = raw.get("routine")
    if isinstance(routines, list):      # issue 14: routine.<i>.parameters.<name>
        for i, r in enumerate(routines):
            params = r.get("parameters") if isinstance(r, dict) else None
            if isinstance(params, dict):
                for name, v in params.items():
                    kind = ("boolean" if isinstance(v, bool) else "string" if isinstance(v, str)
                            else "number")
                    yield _Slot(f"routine.{i}.parameters.{name}", name, _Key(kind),
                                lambda create, p=params: p, True)
            states = r.get("states") if isinstance(r, dict) else None
            if isinstance(states, list):    # issue 14: routine.<i>.initial.<state> (default 0)
                for name in states:
                    if isinstance(name, str):
                        yield _Slot(f"routine.{i}.initial.{name}", name, _Key("number", 0.0),
                                    _sub(r, "initial"), True)


def _find(raw: Mapping, path: str, file: str | None = None) -> _Slot:
    path = str(path).strip()
    slots = {}
    for s in _slots(raw):
        slots.setdefault(s.path, s)
    if path in slots:
        return slots[path]
    m = re.fullmatch(r"event\.(\d+)\.(value|do\.(\d+))", path)
    events = raw.get("event")
    if m and isinstance(events, list) and int(m.group(1)) < len(events) \
            and isinstance(events[int(m.group(1))], dict):
        ev = events[int(m.group(1))]
        if m.group(3) is None:
            raise InputError(f"event {m.group(1)}'s condition {ev.get('when')!r} has no number "
                             "(event.<i>.value is the number of a time:, altitude_below:/above:, "
                             "mach_below:/above: or dynamic_pressure_below:/above: condition)",
                             file=file, key=path)
        do = ev.get("do")
        do = [do] if isinstance(do, str) else do if isinstance(do, list) else []
        j = int(m.group(3))
        what = f"its action {do[j]!r} has no number" if j < len(do) else \
            f"it has {len(do)} action{'s' if len(do) != 1 else ''} (do.<j> counts from 0)"
        raise InputError(f"event {m.group(1)}: {what} (event.<i>.do.<j> is the value of a "
                         "pitch_rate_dps:, elevation_deg: or alpha_deg: action)", file=file,
                         key=path)
    raise InputError(f"unknown parameter path '{path}'{_path_hint(path, slots)}", file=file,
                     key=path)


def _close_path(path: str, candidates: Iterable[str]) -> str | None:
    """The candidate that ``path`` is most likely a typo of, or None. Only a path of the same
    shape counts (same section, same number of components, the same event or routine index)
    and only when the spelling is close: a suggestion that points elsewhere misleads."""
    parts = path.split(".")
    indexed = parts[0] in ("event", "routine") and len(parts) > 1

    def same_shape(c: str) -> bool:
        q = c.split(".")
        return (len(q) == len(parts) and q[0] == parts[0]
                and (not indexed or q[1] == parts[1]))

    pool = [c for c in candidates if c != path and same_shape(c)]
    s = difflib.get_close_matches(path, pool, n=1, cutoff=0.8)
    return s[0] if s else None


def _path_hint(path: str, slots: Mapping[str, _Slot]) -> str:
    """What to add to "unknown parameter path": a key below a table (``environment.wind.east_mps``)
    says the table has no paths inside; else a close path of the same shape, if any."""
    parts = path.split(".")
    for k in range(len(parts) - 1, 0, -1):
        head = ".".join(parts[:k])
        if head in slots and slots[head].spec.kind == "table":
            return (f": '{head}' is a table (given whole); the values inside a table have no "
                    "parameter path")
    s = _close_path(path, slots)
    return f"; did you mean '{s}'?" if s else ""


def get_path(raw: Mapping, path: str, *, file: str | None = None) -> Any:
    """Value at a parameter path: as written in the file, else the default where it applies."""
    slot = _find(raw, path, file)
    c = slot.container(False)
    if c is not None and slot.key in c:
        return c[slot.key]
    if slot.implicit and slot.spec.default not in (None, _REQ):
        return slot.spec.default
    raise InputError(f"parameter '{path}' is not set in this mission", file=file, key=path)


def set_path(raw: Mapping, path: str, value: Any, *, file: str | None = None) -> dict:
    """A deep copy of ``raw`` with ``value`` at the parameter path (InputError if no such path)."""
    new = copy.deepcopy(dict(raw))
    path = str(path).strip()
    head = path.split(".", 1)[0]
    if head == "launch" and "initial_state" in new:
        raise InputError(f"the mission starts from [initial_state]; it has no [launch] "
                         f"(try 'initial_state.{path.split('.', 1)[-1]}')", file=file, key=path)
    if head == "initial_state" and "initial_state" not in new and "launch" in new:
        raise InputError("the mission starts on a rail ([launch]); it has no [initial_state]",
                         file=file, key=path)
    slot = _find(new, path, file)
    try:
        slot.container(True)[slot.key] = value
    except InputError as exc:
        raise InputError(exc.reason, file=file, key=path) from None
    return new


def check_path_used(raw: Mapping | None, path: str, *, file: str | None = None) -> None:
    """InputError when the key at ``path`` is ignored by the mission as it stands (its selector,
    ``_Key.needs``, does not select it: ``environment.g0_mps2`` without gravity = "constant"):
    sweeping, dispersing or fitting it would fly identical flights."""
    if raw is None:
        return
    path = str(path).strip()
    parts = path.split(".")
    for s in _slots(raw):
        if s.path != path:
            continue
        if s.spec.needs is None:
            return
        schema = _SCHEMA[parts[0]] if parts[0] in _PLAIN_SECTIONS else _SCHEMA.get(parts[-2], {})
        if s.spec.needs[0] not in schema:
            return
        c = s.container(False) or {}
        if not _applies(s.spec, c, schema):
            raise InputError(_needs_message(s.spec, c, schema, path.rsplit(".", 1)[0]),
                             file=file, key=path)
        return


def path_rule(mission: spec.Mission, path: str) -> _Key | None:
    """The schema's rule (``_Key``: kind and ranges) of the value at a parameter path, also for
    the engine-only paths ``event.<i>.value`` (the condition's number) and ``event.<i>.do.<j>``
    (an action's number); None for a path the schema does not know."""
    parts = str(path).strip().split(".")
    head = parts[0]
    if head in _PLAIN_SECTIONS and len(parts) == 2:
        return _SCHEMA[head].get(parts[1])
    if head == "stage" and len(parts) == 3:
        return _SCHEMA["stage"].get(parts[2])
    if head == "stage" and len(parts) == 4 and parts[2] in ("motor", "aero", "mass_properties"):
        return _SCHEMA[parts[2]].get(parts[3])
    if head == "stage" and len(parts) == 5 and parts[2] == "recovery":       # issue 12 item 4
        return _SCHEMA["recovery"].get(parts[4])
    if head == "stage" and len(parts) >= 5 and parts[2] == "geometry":
        from lhvts.io.geometry import geometry_rule
        return geometry_rule(parts)
    if head == "event" and len(parts) >= 3 and parts[1].isdigit():
        i = int(parts[1])
        if parts[2] == "delay_s" and len(parts) == 3:
            return _SCHEMA["event"]["delay_s"]
        if i >= len(mission.events):
            return None
        ev = mission.events[i]
        c = _path_condition(ev, parts[2:])
        if c is not None:
            return _Key("number", ranges=_COND_NUMBER.get(c.kind, ()))
        if parts[2] == "do" and len(parts) == 4 and parts[3].isdigit() and int(parts[3]) < len(ev.actions):
            a = ev.actions[int(parts[3])]
            return _Key("number", ranges=_action_ranges(a.kind))
    return None


def _path_condition(ev: spec.Event, rest: list[str]) -> spec.Condition | None:
    """The condition whose number the path's tail names: ``value`` (a single ``when``),
    ``when.<k>.value`` (an element of a compound one), ``after.value``."""
    if rest == ["value"] and not ev.compound:
        return ev.when
    if len(rest) == 3 and rest[0] == "when" and rest[1].isdigit() and rest[2] == "value" \
            and ev.compound and int(rest[1]) < len(ev.when):
        return ev.when[int(rest[1])]
    if rest == ["after", "value"]:
        return ev.after
    return None


def path_bounds(mission: spec.Mission, path: str) -> tuple[float, float, bool, bool]:
    """(low, high, low excluded, high excluded) of a parameter path from the schema's ranges."""
    lo, hi, lo_open, hi_open = -math.inf, math.inf, False, False
    ks = path_rule(mission, path)
    for r in (ks.ranges if ks is not None else ()):
        op, bound = re.fullmatch(r"(>=|<=|>|<)(.+)", r).groups()
        bound = float(bound)
        if op in (">", ">=") and bound >= lo:
            lo, lo_open = bound, op == ">"
        elif op in ("<", "<=") and bound <= hi:
            hi, hi_open = bound, op == "<"
    return lo, hi, lo_open, hi_open


def sample_violations(mission: spec.Mission, values: Mapping[str, Any]) -> np.ndarray:
    """The mission file's rules on study samples, vectorised: ``values`` maps parameter paths to
    arrays (one value per flight); returns an object array with, per flight, None (every value
    is valid) or the message of its first invalid value
    (``"stage.S31.motor.thrust_scale: must be > 0 (got -0.31)"``)."""
    arrays = {p: np.atleast_1d(np.asarray(v, dtype=float)) for p, v in values.items()}
    n = max((a.size for a in arrays.values()), default=0)
    reasons = np.full(n, None, dtype=object)

    def mark(bad, text):
        for i in np.nonzero(bad & np.equal(reasons, None))[0]:
            reasons[i] = text(i)

    for path, x in arrays.items():
        x = np.broadcast_to(x, (n,))
        mark(~np.isfinite(x), lambda i: f"{path}: must be a finite number (got {x[i]})")
        ks = path_rule(mission, path)
        if ks is None:
            continue
        with np.errstate(invalid="ignore"):
            for r in ks.ranges:
                op, bound = re.fullmatch(r"(>=|<=|>|<)(.+)", r).groups()
                bad = np.isfinite(x) & ~_OPS[op](x, float(bound))
                mark(bad, lambda i: f"{path}: must be {op} {_fmt(float(bound))} (got {x[i]:.6g})")
            if ks.kind == "integer":
                mark(np.isfinite(x) & (x != np.floor(x)),
                     lambda i: f"{path}: expected a whole number, got {x[i]:.6g}")
    _ground_samples(mission, arrays, n, mark)
    return reasons


def _ground_samples(mission: spec.Mission, arrays, n: int, mark) -> None:
    """Study samples whose start altitude lies below the ground (``_check_ground``)."""
    g_key = "environment.ground_altitude_m"
    s_key = "launch.altitude_m" if mission.initial_state is None else "initial_state.altitude_m"
    if g_key not in arrays and s_key not in arrays:
        return
    ground = mission.environment.ground_altitude_m
    if g_key not in arrays and ground is None:
        return
    start = (mission.launch.altitude_m if mission.initial_state is None
             else mission.initial_state.altitude_m)
    g = np.broadcast_to(arrays.get(g_key, np.asarray([ground], float)), (n,))
    h = np.broadcast_to(arrays.get(s_key, np.asarray([start], float)), (n,))
    mark(h < g, lambda i: f"{g_key}: {ground_violation(h[i], g[i], s_key)}")


def numeric_paths(raw: Mapping) -> dict[str, float]:
    """Every numeric scalar addressable by a parameter path -> its value (written or default)."""
    out: dict[str, float] = {}
    for s in _slots(raw):
        if s.spec.kind not in ("number", "integer") or s.path in out:
            continue
        c = s.container(False)
        if c is not None and s.key in c:
            v = c[s.key]
        elif s.implicit and s.spec.default not in (None, _REQ):
            v = s.spec.default
        else:
            continue
        if _is_number(v):
            try:
                out[s.path] = float(v)
            except OverflowError:
                pass
    return out


def parse_value(text: str) -> Any:
    """A ``--set`` value: a TOML value when it parses as one (numbers, true/false, quoted
    strings, arrays, inline tables), else the bare string."""
    text = text.strip()
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def parse_override(item: str) -> tuple[str, Any]:
    """``"PATH=VALUE"`` -> (path, value)."""
    if not isinstance(item, str) or "=" not in item:
        raise InputError(f"expected PATH=VALUE, got {item!r}", key="--set")
    path, _, text = item.partition("=")
    path = path.strip()
    if not path:
        raise InputError(f"expected PATH=VALUE, got {item!r} (empty path)", key="--set")
    return path, parse_value(text)


def apply_overrides(raw: Mapping, overrides: Iterable[str] | Mapping[str, Any] = (), *,
                    file: str | None = None) -> dict:
    """``raw`` with overrides applied (a new dict; ``raw`` is left alone). ``overrides``:
    ``"PATH=VALUE"`` strings, a single such string (one override, not its characters), or a
    mapping path -> value (numpy scalars are taken as Python numbers)."""
    if isinstance(overrides, str):
        overrides = [overrides]
    items = (list(overrides.items()) if isinstance(overrides, Mapping)
             else [parse_override(o) for o in (overrides or ())])
    items = [(p, _spec_value(v)) for p, v in items]
    out = copy.deepcopy(dict(raw))
    for path, value in items:
        out = set_path(out, path, value, file=file)
    return out


# ---------------------------------------------------------------------------------------------
# Hash of the inputs

def _file_refs(raw: Mapping) -> list[tuple[str, str]]:
    """(key, file name) of every table given as a file."""
    refs = []
    env = raw.get("environment")
    if isinstance(env, dict) and isinstance(env.get("wind"), str):
        refs.append(("environment.wind", env["wind"]))
    if isinstance(env, dict) and isinstance(env.get("sounding"), str):
        refs.append(("environment.sounding", env["sounding"]))
    if isinstance(raw.get("pitch_program"), str):
        refs.append(("pitch_program", raw["pitch_program"]))
    stages = raw.get("stage")
    for i, st in enumerate(stages if isinstance(stages, list) else []):
        if not isinstance(st, dict):
            continue
        for sub, keys in (("motor", ("thrust", "propellant_remaining")), ("aero", ("cd", "cl", "cd_power_on"))):
            d = st.get(sub)
            if isinstance(d, dict):
                refs.extend((f"stage[{i}].{sub}.{k}", d[k]) for k in keys if isinstance(d.get(k), str))
        configs = st.get("aero_config")                                     # issue 12 item 4
        for j, d in enumerate(configs if isinstance(configs, list) else []):
            if isinstance(d, dict):
                refs.extend((f"stage[{i}].aero_config[{j}].{k}", d[k])
                            for k in ("cd", "cl", "cd_power_on") if isinstance(d.get(k), str))
    routines = raw.get("routine")
    for i, r in enumerate(routines if isinstance(routines, list) else []):
        if isinstance(r, dict) and isinstance(r.get("file"), str):
            refs.append((f"routine[{i}].file", r["file"]))
    return refs


def input_hash(raw: Mapping | spec.Mission, *, base_dir: Path | None = None) -> str:
    """sha256 (hex) of a canonical JSON of the raw mission dict plus the bytes of every table
    file it references (relative to ``base_dir``: default the Mission's folder or the working
    directory). Accepts the raw dict or a Mission."""
    if isinstance(raw, spec.Mission):
        if base_dir is None and raw.source:
            base_dir = Path(raw.source).parent
        raw = raw.raw or {}
    base = Path(base_dir) if base_dir is not None else Path.cwd()
    h = hashlib.sha256()
    h.update(json.dumps(raw, sort_keys=True, separators=(",", ":"), default=str).encode())
    for key, name in sorted(_file_refs(raw)):
        p = Path(name).expanduser()
        p = p if p.is_absolute() else base / p
        try:
            data = p.read_bytes()
        except OSError:
            data = b"<missing>"
        h.update(f"\0{key}\0{name}\0".encode())
        h.update(hashlib.sha256(data).digest())
    return h.hexdigest()
