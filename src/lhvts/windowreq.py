"""The test window as a requirement: the window of the mission's phase (``window.phase``) in the
summary, and each requirement of ``[window]`` (``q_min_Pa``, ``q_max_Pa``, ``mach_max``,
``min_duration_s``, ``powered_allowed = false``) met, violated or not evaluated, by how much.

The flown quantities are the engine's located ones (``core.integrate.extrema``: the window's
edges, its dynamic-pressure and Mach extremes, each located on the integrator's own step); the
powered time inside the window is the overlap of each motor's burn (ignition to the end of its
burn, from the summary vector) with the window. The limits are the flown parameters (P), so a
study that varies ``window.q_max_Pa`` judges each flight by its own limit.

Each requirement reads ``{"status", "value", "limit", "margin", "quantity"}``: ``margin`` is
signed, >= 0 where the requirement is met (limit - value for an upper bound, value - limit for a
lower one; for powered_allowed minus the powered seconds inside the window); a requirement that
cannot be judged (the window does not occur, or the quantity is not defined) is
``"not_evaluated"`` with null value and margin and a ``reason``.
"""

from __future__ import annotations

import math

from lhvts.core import layout as L

PHASES = ("descent", "ascent", "any")
PHASE_TEXT = {"descent": "on descent (after the highest apogee)",
              "ascent": "on ascent (before the first apogee)",
              "any": "in the flight"}
NUMERIC = {   # requirement key: (P slot, the window's summary quantity, upper bound)
    "q_min_Pa": ("P_WINDOW_Q_MIN_PA", "dynamic_pressure_min_Pa", False),
    "q_max_Pa": ("P_WINDOW_Q_MAX_PA", "dynamic_pressure_max_Pa", True),
    "mach_max": ("P_WINDOW_MACH_MAX", "mach_max", True),
    "min_duration_s": ("P_WINDOW_MIN_DURATION_S", "duration_s", False),
}
# the phase window's summary slots (``window.<phase>.<key>``), in the descent window's order
PHASE_SLOTS = (("altitude_top_m", "Y_WP_TOP"), ("altitude_bottom_m", "Y_WP_BOT"),
               ("time_start_s", "Y_WP_T0"), ("time_end_s", "Y_WP_T1"),
               ("heat_flux_min_Wpm2", "Y_WPQH_MIN"), ("heat_flux_max_Wpm2", "Y_WPQH_MAX"),
               ("q_alpha_min_Pa_deg", "Y_WPQA_MIN"), ("q_alpha_max_Pa_deg", "Y_WPQA_MAX"),
               ("unit_reynolds_min_per_m", "Y_WPRE_MIN"),
               ("unit_reynolds_max_per_m", "Y_WPRE_MAX"),
               ("dynamic_pressure_min_Pa", "Y_WPQ_MIN"),
               ("dynamic_pressure_max_Pa", "Y_WPQ_MAX"), ("mach_max", "Y_WPM_MAX"))
NO_REQUIREMENT = "no requirement given in [window]"


def _num(x):
    x = float(x)
    return x if math.isfinite(x) else None


def limits(window, P=None) -> dict:
    """The requirements of a spec.Window as flown: {key: limit} for the numeric ones given (the
    flown P value where P is given) and ``powered_allowed`` when it is false."""
    out = {}
    for key, (slot, _, _) in NUMERIC.items():
        v = getattr(window, key)
        if v is None:
            continue
        if P is not None and math.isfinite(P[getattr(L, slot)]):
            v = float(P[getattr(L, slot)])
        out[key] = float(v)
    if window.powered_allowed is False:
        out["powered_allowed"] = False
    return out


def phase_window(S, phase: str, block: dict | None) -> dict | None:
    """The window of ``phase`` from its nested summary values (``block``), with its duration;
    None where it does not occur."""
    t0, t1 = ((L.Y_W_T0, L.Y_W_T1) if phase == "descent" else (L.Y_WP_T0, L.Y_WP_T1))
    if block is None or not math.isfinite(S[t0]):
        return None
    out = dict(block)
    out["duration_s"] = _num(S[t1] - S[t0])
    return out


def powered_in_window(S, stage_names, t0: float, t1: float) -> tuple[float, list[str]]:
    """Seconds of motor burn inside [t0, t1] (summed over the motors; a burn still going at the
    end of the flight ends there) and the stages whose motor burned in it."""
    total, who = 0.0, []
    t_end = float(S[L.Y_F_T])
    for k, nm in enumerate(stage_names):
        b = L.NY_G + k * L.B_N
        ti, te = float(S[b + L.B_IGN_T]), float(S[b + L.B_BURN_END_T])
        if not math.isfinite(ti):
            continue
        te = min(te, t_end) if math.isfinite(te) else t_end
        overlap = min(te, t1) - max(ti, t0)
        if overlap > 0.0:
            total += overlap
            who.append(nm)
    return total, who


def _judged(value, limit, upper: bool, quantity: str) -> dict:
    margin = limit - value if upper else value - limit
    return {"status": "met" if margin >= 0.0 else "violated", "value": value, "limit": limit,
            "margin": margin, "quantity": quantity}


def _not_evaluated(limit, quantity: str, reason: str) -> dict:
    return {"status": "not_evaluated", "value": None, "limit": limit, "margin": None,
            "quantity": quantity, "reason": reason}


def evaluate(S, stage_names, phase: str, win: dict | None, lims: dict) -> dict:
    """Each requirement of ``lims`` judged on the phase's window ``win`` (``phase_window``)."""
    out = {}
    gone = f"the window does not occur {PHASE_TEXT[phase]}"
    for key, (_, q, upper) in NUMERIC.items():
        if key not in lims:
            continue
        quantity = f"window.{phase}.{q}"
        value = None if win is None else win.get(q)
        if win is None:
            out[key] = _not_evaluated(lims[key], quantity, gone)
        elif value is None:
            out[key] = _not_evaluated(lims[key], quantity, "not defined inside the window (no "
                                      "speed of sound there: the atmosphere model's top)")
        else:
            out[key] = _judged(value, lims[key], upper, quantity)
    if "powered_allowed" in lims:
        quantity = f"window.{phase}.powered_time_s"
        if win is None:
            out["powered_allowed"] = _not_evaluated(False, quantity, gone)
        else:
            secs, who = powered_in_window(S, stage_names, win["time_start_s"], win["time_end_s"])
            out["powered_allowed"] = {
                "status": "met" if secs <= 0.0 else "violated", "value": secs, "limit": False,
                "margin": -secs, "quantity": quantity, "motors": who}
    return out


def verdict(reqs: dict, occurs: bool, phase: str) -> tuple[bool | None, str | None]:
    """All requirements met: True, False (one violated), or None with the reason (none given,
    the window does not occur, one not evaluated)."""
    if not reqs:
        return None, NO_REQUIREMENT
    if not occurs:
        return None, f"the window does not occur {PHASE_TEXT[phase]}"
    status = [r["status"] for r in reqs.values()]
    if "violated" in status:
        return False, None
    if "not_evaluated" in status:
        return None, "not every requirement could be evaluated (see their reasons)"
    return True, None


def window_summary(S, stage_names, nested: dict, window=None, P=None) -> dict:
    """The summary's ``window`` section: ``descent`` (as always), the window of the mission's
    phase (``ascent`` / ``any``) beside it, ``mach_at_altitude_max``, the phase, each
    requirement and ``requirements_met``. ``nested``: the registry's ``window.*`` values;
    ``window``: the mission's spec.Window (None: no requirements, phase descent)."""
    phase = window.phase if window is not None else "descent"
    out = {"descent": phase_window(S, "descent", nested["descent"]),
           "mach_at_altitude_max": nested["mach_at_altitude_max"]}
    if out["descent"] is None:
        out["descent_note"] = f"the window does not occur {PHASE_TEXT['descent']}"
    if phase != "descent":
        block = {k: _num(S[getattr(L, slot)]) for k, slot in PHASE_SLOTS}
        out[phase] = phase_window(S, phase, block)
        if out[phase] is None:
            out[f"{phase}_note"] = f"the window does not occur {PHASE_TEXT[phase]}"
    out["phase"] = phase
    win = out[phase]
    if win is not None and window is not None and window.powered_allowed is not None:
        win["powered_time_s"] = powered_in_window(S, stage_names, win["time_start_s"],
                                                  win["time_end_s"])[0]
    reqs = evaluate(S, stage_names, phase, win, limits(window, P) if window is not None else {})
    out["requirements"] = reqs
    out["requirements_met"], note = verdict(reqs, win is not None, phase)
    if note is not None:
        out["requirements_note"] = note
    return out


def window_nested(S) -> dict:
    """The registry's ``window.*`` values of one summary vector, nested (as ``trajectory``)."""
    out: dict = {}
    for key, i in L.SUMMARY_KEYS.items():
        if not key.startswith("window."):
            continue
        parts = key.split(".")[1:]
        d = out
        for p in parts[:-1]:
            d = d.setdefault(p, {})
        d[parts[-1]] = _num(S[i])
    return out


def phase_keys(phase: str) -> dict:
    """The phase window's flat summary keys ``window.<phase>.<key>`` -> summary slot (none for
    phase "descent": the descent's window is the one)."""
    if phase == "descent":
        return {}
    return {f"window.{phase}.{k}": getattr(L, slot) for k, slot in PHASE_SLOTS}
