"""The input layer: mission files and Missions built in Python -> a validated
:class:`lhvts.spec.Mission`.

The file format is the contract in ``docs/mission-reference.md``. Every problem is reported as
one :class:`~lhvts.errors.InputError` naming the file, the dotted key and what is wrong
(``stage.S31.motor.propellant_mass_kg: must be > 0 (got -5)``); nothing a user can write makes
this package raise anything else.

How a mission comes in: ``load`` finds the file (a path or a built-in name), reads the TOML and
applies the ``--set`` overrides (``paths``); ``build`` turns the raw dict into a Mission (the
shape of every section: ``schema``, ``context``, ``tables``, ``stages``, ``grammar``,
``dispersion``, ``usercode``); ``validate`` then applies the semantic rules once, on the
Mission, whether it came from a file or was built in Python.

Modules (each owns one responsibility):

- ``schema``: every key of every section (type, default, range, choices, selector), the table
  kinds and the forms of the event grammar. A new key starts there (its description goes in
  ``lhvts.io.reference_text``).
- ``context``: messages (did-you-mean), the check context, scalar and section rules.
- ``tables``: inline tables, CSV files, RASP .eng thrust curves.
- ``stages``: [[stage]] with motor, aero, recovery and alternative configurations;
  ``geometry``: [stage.geometry] -> stability tables (Barrowman).
- ``grammar``: condition and action strings -> spec.Condition / spec.Action.
- ``dispersion``, ``winddisp``: [dispersion] and [dispersion.wind].
- ``usercode``: [[routine]] (docs/routines.md).
- ``sounding``: wind and temperature soundings (CSV, University of Wyoming listings).
- ``checks``: rules between keys of the start, ground, integrator, window and range safety.
- ``validate``: the semantic rules on a spec.Mission (:func:`check_mission`).
- ``build``: raw dict -> Mission (:func:`mission_from_dict`).
- ``paths``: parameter paths (get/set/slots/rules/bounds) and ``--set`` overrides.
- ``load``: built-in missions, TOML files, :func:`load_mission`, :func:`input_hash`.

Parameter paths address the value written in the file or, where the key is absent from a
section that applies, its default (``stage.S31.motor.thrust_scale`` is 1.0 when not written).
"""

from lhvts.input.build import mission_from_dict, raw_is_current
from lhvts.input.load import (
    BUILTIN_DIR, DEFAULT_MISSION, builtin_missions, builtin_path, input_hash, load_mission)
from lhvts.input.paths import (
    apply_overrides, check_path_used, get_path, numeric_paths, parse_override, parse_value,
    path_bounds, path_rule, sample_violations, set_path)
from lhvts.input.usercode import ALLOW_CODE_FLAG, check_code_allowed
from lhvts.input.validate import check_mission

__all__ = [
    "BUILTIN_DIR", "DEFAULT_MISSION", "load_mission", "mission_from_dict", "builtin_missions",
    "builtin_path", "get_path", "set_path", "numeric_paths", "apply_overrides", "parse_override",
    "parse_value", "input_hash", "check_mission", "check_path_used", "path_rule", "path_bounds",
    "sample_violations", "raw_is_current", "check_code_allowed", "ALLOW_CODE_FLAG",
]
