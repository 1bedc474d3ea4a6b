"""A raw mission dict (as read from TOML) -> a validated :class:`lhvts.spec.Mission`."""

from __future__ import annotations

import copy
import numpy as np
from pathlib import Path
from typing import Mapping

from lhvts import spec
from lhvts.errors import InputError
from lhvts.input.checks import (
    _check_ground, _check_initial_velocity, _check_integrator, _check_launch, _check_window, _range_safety)
from lhvts.input.context import _Ctx, _check_unknown, _section, _what
from lhvts.input.dispersion import _dispersion, _wind_dispersion
from lhvts.input.grammar import _events
from lhvts.input.schema import _SCHEMA, _TOP_KEYS
from lhvts.input.stages import _stages
from lhvts.input.tables import _table
from lhvts.input.usercode import _routines, code_refusal
from lhvts.input.validate import _check_guidance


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


def _sounding_wind(name, ctx, atmosphere: str):
    """The east and north wind tables of a sounding file (``lhvts.input.sounding``: CSV or a
    University of Wyoming listing), relative to the mission's folder, and its temperature and
    pressure levels (``spec.SoundingAtmosphere``, None without temperatures or when the
    atmosphere is not a standard model)."""
    from lhvts.input.sounding import read_sounding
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
    if atmosphere not in ("us1962", "us1976"):
        ctx.warn(f"the sounding's temperature and pressure are not used: they blend into a "
                 f"standard atmosphere (us1962 or us1976), not '{atmosphere}'",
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
