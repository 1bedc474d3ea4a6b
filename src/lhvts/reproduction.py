"""The paper's headline results (docs/model.md) against lhvts' built-in missions.

``python -m lhvts.reproduction`` prints the table kept in the README; the test suite asserts the
tolerances of the issue that set them.
"""

from __future__ import annotations

# (case, quantity, paper value, unit, tolerance (abs, or rel if str "x%"), function of summaries)
ROWS = [
    ("validation", "apogee", 252.9, "km", "1%", lambda v, h, s: v["apogee"]["altitude_m"] / 1e3),
    ("validation", "range", 153.6, "km", "2%", lambda v, h, s: v["impact"]["downrange_m"] / 1e3),
    ("validation", "max q on re-entry", 862.8, "kPa", "5%",
     lambda v, h, s: v["max_dynamic_pressure_descent"]["value_Pa"] / 1e3),
    ("validation", "max Mach on ascent (above 6)", 6.0, "", None,
     lambda v, h, s: v["max_mach_ascent"]["value"]),
    ("hypersonic", "apogee (unchanged)", 252.9, "km", "1%", lambda v, h, s: h["apogee"]["altitude_m"] / 1e3),
    ("hypersonic", "range", 170.4, "km", "2%", lambda v, h, s: h["impact"]["downrange_m"] / 1e3),
    ("hypersonic", "max q on re-entry", 745.59, "kPa", "5%",
     lambda v, h, s: h["max_dynamic_pressure_descent"]["value_Pa"] / 1e3),
    ("both", "max Mach on re-entry", 6.9, "", 0.1, lambda v, h, s: v["max_mach_descent"]["value"]),
    ("both", "altitude of max Mach on re-entry", 21.7, "km", 1.5,
     lambda v, h, s: v["max_mach_descent"]["altitude_m"] / 1e3),
    ("both", "Mach > 6.8 window top", 29.9, "km", 1.5,
     lambda v, h, s: v["window"]["descent"]["altitude_top_m"] / 1e3),
    ("both", "Mach > 6.8 window bottom", 17.0, "km", 1.5,
     lambda v, h, s: v["window"]["descent"]["altitude_bottom_m"] / 1e3),
    ("hypersonic", "max Mach on re-entry", 6.9, "", 0.1, lambda v, h, s: h["max_mach_descent"]["value"]),
    ("hypersonic", "Mach > 6.8 window top", 29.9, "km", 1.5,
     lambda v, h, s: h["window"]["descent"]["altitude_top_m"] / 1e3),
    ("hypersonic", "Mach > 6.8 window bottom", 17.0, "km", 1.5,
     lambda v, h, s: h["window"]["descent"]["altitude_bottom_m"] / 1e3),
    ("sizing", "heaviest payload reaching Mach 6.8 at 30 km", 400.0, "kg", 20.0,
     lambda v, h, s: s),
]


def within(value: float, paper: float, tol) -> bool:
    if tol is None:                       # "above": a lower bound
        return value > paper
    if isinstance(tol, str):
        return abs(value - paper) <= float(tol.rstrip("%")) / 100 * abs(paper)
    return abs(value - paper) <= tol


def compute():
    from lhvts.flight import simulate
    from lhvts.studies.sizing import size_payload
    from lhvts.input import load_mission

    v = simulate("vsb30-v07", record=False).summary()
    h = simulate(HYPERSONIC, record=False).summary()
    s = size_payload(load_mission("vsb30-v07"), 6.8, 30000.0)["max_payload_kg"]
    out = []
    for case, qty, paper, unit, tol, fn in ROWS:
        val = fn(v, h, s)
        out.append((case, qty, paper, unit, tol, val, within(val, paper, tol)))
    return out


HYPERSONIC = "vsb30-hypersonic"


def _action_text(a) -> str:
    if a.kind in ("ignite", "jettison"):
        return f"{a.kind}:{a.stage}"
    if a.kind in ("dynamics", "turning_frame"):
        return f"{a.kind}:{a.dynamics}"
    if a.kind in ("pitch_rate_dps", "elevation_deg", "alpha_deg", "flight_path_deg"):
        return f"{a.kind}:{a.value:g}"
    return a.kind


def manoeuvre(name: str = HYPERSONIC) -> str:
    """Which manoeuvre produced the hypersonic rows: the mission's attitude events after the
    S30 jettison, read from the mission itself (and its alpha schedule)."""
    from lhvts.input import load_mission

    m = load_mission(name)
    attitude = ("dynamics", "turning_frame", "pitch_rate_dps", "elevation_deg", "alpha_deg",
                "alpha_schedule")
    parts = []
    for e in m.events:
        acts = [a for a in e.actions if a.kind in attitude]
        if not acts:
            continue
        when = e.when.kind + (f":{e.when.value:g}" if e.when.kind == "time" else "")
        parts.append(f"`{when}` {', '.join(f'`{_action_text(a)}`' for a in acts)}")
    text = f"Hypersonic rows: `{name}`, " + "; ".join(parts)
    sched = m.guidance.alpha_schedule
    if sched is not None and any(a.kind == "alpha_schedule" for e in m.events for a in e.actions):
        axis = "s after the action" if sched.axes[0] == "time_s" else "Mach"
        pts = ", ".join(f"{v:g} deg at {x:g}" for x, v in zip(sched.grid[0], sched.values))
        text += f" (alpha schedule: {pts} {axis})"
    lim = [f"{k} = {v:g}" for k, v in (("max_pitch_rate_dps", m.guidance.max_pitch_rate_dps),
                                      ("max_alpha_deg", m.guidance.max_alpha_deg)) if v is not None]
    if lim:
        text += "; limits " + ", ".join(lim)
    return text + "."


def markdown(rows) -> str:
    lines = ["| case | quantity | paper | lhvts | difference | tolerance |",
             "|---|---|---:|---:|---:|---|"]
    for case, qty, paper, unit, tol, val, ok in rows:
        diff = val - paper
        rel = f" ({100 * diff / paper:+.2f} %)" if paper else ""
        tol_s = "above" if tol is None else (f"±{tol}" if isinstance(tol, str) else f"±{tol:g} {unit}")
        u = f" {unit}" if unit else ""
        lines.append(f"| {case} | {qty} | {paper:g}{u} | {val:.4g}{u} | {diff:+.3g}{rel} | {tol_s} {'✓' if ok else '✗'} |")
    lines += ["", manoeuvre()]
    return "\n".join(lines)


if __name__ == "__main__":
    print(markdown(compute()))
