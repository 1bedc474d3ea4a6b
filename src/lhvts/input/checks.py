"""Checks between keys (the start, the ground, the integrator, range safety, the window)."""

from __future__ import annotations

import math
import numpy as np

from lhvts import spec
from lhvts.geography import polygon_problem
from lhvts.input.context import _check_range, _fmt, _is_number, _section, _what
from lhvts.input.schema import RK4_STEP_MAX_S, _SCHEMA
from lhvts.input.tables import _num_list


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
    """[range_safety] of a file: the section's keys (the polygon's rules, ``_check_range_safety``,
    apply to the Mission: ``input.validate.check_rules``)."""
    v = _section(d, _SCHEMA["range_safety"], "range_safety", ctx)
    lat = _num_list(v["latitude_deg"], "range_safety.latitude_deg", ctx)
    lon = _num_list(v["longitude_deg"], "range_safety.longitude_deg", ctx)
    return spec.RangeSafety(latitude_deg=tuple(lat), longitude_deg=tuple(lon), name=v["name"])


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
    if w.q_min_Pa is not None and w.q_max_Pa is not None and not w.q_min_Pa < w.q_max_Pa:
        raise ctx.err(f"must be > q_min_Pa = {_fmt(w.q_min_Pa)} (got {_fmt(w.q_max_Pa)}): no "
                      "dynamic pressure would meet both", "window.q_max_Pa")
    if w.mach_max is not None and not w.mach_max > w.mach_min:
        raise ctx.err(f"must be > mach_min = {_fmt(w.mach_min)} (got {_fmt(w.mach_max)}): the "
                      "window is Mach >= mach_min, no Mach inside it would meet mach_max",
                      "window.mach_max")
    if w.phase not in ("descent", "ascent", "any"):
        raise ctx.err(f"must be \"descent\", \"ascent\" or \"any\" (got {w.phase!r})",
                      "window.phase")
    if w.powered_allowed is not None and not isinstance(w.powered_allowed, bool):
        raise ctx.err(f"must be true or false (got {w.powered_allowed!r})",
                      "window.powered_allowed")


def _check_atmosphere(env: spec.Environment, ctx) -> None:
    """atmosphere = "nrlmsise00" needs its package and the flight's date (the model's indices
    have defaults)."""
    if env.atmosphere != "nrlmsise00":
        return
    from lhvts.core.msisatm import check_date
    from lhvts.extras import require
    require("msis", key="environment.atmosphere", file=ctx.label)
    if env.date_utc is None:
        raise ctx.err("is required with atmosphere = \"nrlmsise00\" (the flight's date and time, "
                      "UTC, ISO 8601: for example \"2002-07-30T00:00\")", "environment.date_utc")
    why = check_date(env.date_utc)
    if why is not None:
        raise ctx.err(f"'{env.date_utc}' {why}", "environment.date_utc")
