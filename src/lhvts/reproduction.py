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
    from lhvts.io.mission import load_mission

    v = simulate("vsb30-v07", record=False).summary()
    h = simulate("vsb30-hypersonic", record=False).summary()
    s = size_payload(load_mission("vsb30-v07"), 6.8, 30000.0)["max_payload_kg"]
    out = []
    for case, qty, paper, unit, tol, fn in ROWS:
        val = fn(v, h, s)
        out.append((case, qty, paper, unit, tol, val, within(val, paper, tol)))
    return out


def markdown(rows) -> str:
    lines = ["| case | quantity | paper | lhvts | difference | tolerance |",
             "|---|---|---:|---:|---:|---|"]
    for case, qty, paper, unit, tol, val, ok in rows:
        diff = val - paper
        rel = f" ({100 * diff / paper:+.2f} %)" if paper else ""
        tol_s = "above" if tol is None else (f"±{tol}" if isinstance(tol, str) else f"±{tol:g} {unit}")
        u = f" {unit}" if unit else ""
        lines.append(f"| {case} | {qty} | {paper:g}{u} | {val:.4g}{u} | {diff:+.3g}{rel} | {tol_s} {'✓' if ok else '✗'} |")
    return "\n".join(lines)


if __name__ == "__main__":
    print(markdown(compute()))
