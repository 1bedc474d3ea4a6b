"""Planar parity (issue 13, first oracle): flights in the equatorial plane (latitude 0, azimuth 90
or 270) give the summaries of the 2-D engine of commit 7727d73.

Oracle: the recorded results of the previous engine (tests/fixtures/planar/*.json, written by
tests/fixtures/make_planar.py on 7727d73): every built-in mission and every flyable mission of
tests/missions/ with RK4 and adaptive, and variants (west, US 1976, sphere, turning frames and
schemes, recovery, pitch program, flight-path and alpha commands, wind, routines). Every numeric
summary value agrees to |a - b| <= 1e-9 |b| or |a - b| <= 1e-6 (absolute, for values near
zero); every quantity that did not occur (null) still does not; texts (event labels, warnings,
notes) and list lengths are unchanged. Keys the new engine adds (latitude, crossrange...) are
not compared: only the fixture's keys are.

Two groups are compared at their own tolerance, with the reason (measured on the corpus):

- adaptive flights: every value to 3e-5 relative (or 1e-3 absolute). The 3-D error norm
  measures the axis' error as |delta b| (the 2-D engine: |delta theta|, the same to first order)
  and adds the out-of-plane terms (zero on the equator), so the step-size controller sees other
  numbers at rounding level; an accepted or rejected step near the threshold then flips and
  the flight moves within the integrator's own tolerance (measured: at most 2e-5 relative, in
  window extremes; apogee and range at most 5e-6), angles of the events to 1e-2 deg (alpha,
  the small difference of two directions, moved by 2e-3 deg at an impact).
- thrust at a located instant (lift-off) to 1e-7: the steepest function of time there.
- located maxima (``LOCATED``): the maxima of q, Mach and heat flux are located to 1e-7 s, so
  their instant and altitude agree to that (``LOCATED_ABS`` in s and m), their value to 1e-9;
  the design maxima (max_speed, max_load_factor_*) are located with at most four trials to
  1e-3 s, and where one sits on a jump of the axis or between two nearly equal peaks the trials
  may settle on either: they are not compared here (tests/test_summary_design.py checks them
  against dense histories).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from lhvts.flight import simulate
from lhvts.input import load_mission

ROOT = Path(__file__).resolve().parents[1]
FIXTURES = sorted((ROOT / "tests" / "fixtures" / "planar").glob("*.json"))
BUILTIN = ("vsb30-v07", "vsb30-hypersonic", "vsb30-hypersonic-pitch-rate")
REL, ABS = 1e-9, 1e-6
ADAPTIVE_REL, ADAPTIVE_ABS = 3e-5, 1e-3
LOCATED = ("max_dynamic_pressure_ascent.", "max_dynamic_pressure_descent.", "max_mach_ascent.",
           "max_mach_descent.", "max_heat_flux.", "max_wall_temperature.")
LOCATED_ABS = 1e-2               # s and m: 1e-7 s location at up to 2 km/s, with margin
DESIGN = ("max_speed.", "max_load_factor_axial.", "max_load_factor_normal.")
THRUST_REL = 1e-7                # thrust at a located instant (lift-off): the steepest function of
                                 # time there, 1e-12 s of location moves it by 1e-8
ANGLES = ("alpha_deg", "elevation_deg", "flight_path_angle_deg")
ADAPTIVE_ANGLE_ABS = 1e-2        # deg: alpha is the difference of two nearly equal directions

# The 2-D engine flew the paper's turning manoeuvre (the "air" frame). The default frame is now
# "weathercock": the same flight, bit for bit, wherever a turning phase starts with the axis on
# the air-relative velocity (still air after a rail), another one in wind (tables_csv.toml) or
# from an initial state off that velocity. Parity is with the paper's scheme, so every case
# flies it (a case that sets its own frame keeps it), and the warning that the paper's frame
# drifts downwind in wind, which the 2-D engine did not give, is not compared.
PAPER_FRAME = "dynamics.turning_frame=air"
NEW_WARNINGS = ("wind with a point mass",)

# Keys not compared, and why: none is a result of the flight's physics.
IGNORED = {
    "cost.steps": "integrator cost: the adaptive step count depends on the error norm over the "
                  "state vector, which grows with the 3-D state (same accuracy, other steps)",
    "cost.rhs_calls": "integrator cost, as cost.steps",
    "cost.engine_s": "wall-clock timing",
    "routines[].sha256": "hash of a routine file's bytes (changes with a comment in the file)",
}


def _ignored(path: str) -> bool:
    return path in IGNORED or _strip_index(path) in IGNORED


def _strip_index(path: str) -> str:
    """'routines[3].sha256' -> 'routines[].sha256'."""
    out, skip = [], False
    for ch in path:
        if ch == "[":
            out.append("[]")
            skip = True
        elif ch == "]":
            skip = False
        elif not skip:
            out.append(ch)
    return "".join(out)


def compare(ref, new, path: str = "", adaptive: bool = False) -> list[str]:
    """The differences between a fixture value and the new engine's (a list of messages)."""
    if _ignored(path):
        return []
    if isinstance(ref, dict):
        if not isinstance(new, dict):
            return [f"{path}: expected a mapping, got {new!r}"]
        out = []
        for k, v in ref.items():
            p = f"{path}.{k}" if path else k
            if _ignored(p):
                continue
            if k not in new:
                out.append(f"{p}: missing")
            else:
                out += compare(v, new[k], p, adaptive)
        return out
    if isinstance(ref, list):
        if not isinstance(new, list) or len(new) != len(ref):
            return [f"{path}: expected a list of {len(ref)}, got {new!r}"]
        out = []
        for i, (a, b) in enumerate(zip(ref, new)):
            out += compare(a, b, f"{path}[{i}]", adaptive)
        return out
    if ref is None or isinstance(ref, (bool, str)):
        return [] if new == ref and type(new) is type(ref) else [f"{path}: {new!r} != {ref!r}"]
    if isinstance(ref, (int, float)):
        if isinstance(new, bool) or not isinstance(new, (int, float)) or not math.isfinite(new):
            return [f"{path}: {new!r} is not a number like {ref!r}"]
        if path.startswith(DESIGN) and not path.endswith(".reason"):
            return []
        d = abs(new - ref)
        rel, abs_ = (ADAPTIVE_REL, ADAPTIVE_ABS) if adaptive else (REL, ABS)
        if path.startswith(LOCATED) and path.endswith((".time_s", ".altitude_m")):
            abs_ = max(abs_, LOCATED_ABS)
        if path.endswith(".thrust_N"):
            rel = max(rel, THRUST_REL)
        if adaptive and path.endswith(ANGLES):
            abs_ = max(abs_, ADAPTIVE_ANGLE_ABS)
        if d <= rel * abs(ref) or d <= abs_:
            return []
        rel = d / abs(ref) if ref != 0 else math.inf
        return [f"{path}: {new!r} != {ref!r} (difference {d:.3g}, relative {rel:.3g})"]
    raise TypeError(f"{path}: unexpected fixture value {ref!r}")


def test_compare_flags_what_it_should():
    """Oracle: the comparison itself (a test that cannot fail is a defect): it passes equal and
    within-tolerance values and extra keys, and flags a relative error of 1e-8 above 1e-6
    absolute, a missing key, a null that became a number, a changed text, a list of another
    length and a boolean for a number; the ignored keys are ignored."""
    ref = {"a": 1000.0, "b": None, "c": "x", "d": [1.0, 2.0], "e": 0.0,
           "cost": {"steps": 10, "method": "rk4"}, "routines": [{"sha256": "ab"}]}
    same = {"a": 1000.0 * (1 + 5e-10), "b": None, "c": "x", "d": [1.0, 2.0], "e": 9e-7,
            "cost": {"steps": 11, "method": "rk4"}, "routines": [{"sha256": "cd"}], "extra": 1}
    assert compare(ref, same) == []
    assert compare({"a": 1000.0}, {"a": 1000.0 * (1 + 1e-8)})
    assert compare({"a": 1000.0}, {})
    assert compare({"b": None}, {"b": 0.0})
    assert compare({"c": "x"}, {"c": "y"})
    assert compare({"d": [1.0]}, {"d": [1.0, 2.0]})
    assert compare({"a": 1.0}, {"a": True})
    assert compare({"cost": {"method": "rk4"}}, {"cost": {"method": "adaptive"}})
    # the tiers: adaptive 3e-5, located instants 1e-2 s, design maxima not compared
    assert compare({"a": 1000.0}, {"a": 1000.0 * (1 + 2e-5)}, adaptive=True) == []
    assert compare({"a": 1000.0}, {"a": 1000.0 * (1 + 5e-5)}, adaptive=True)
    q = {"max_mach_descent": {"time_s": 400.0, "value": 6900.0}}
    assert compare(q, {"max_mach_descent": {"time_s": 400.005, "value": 6900.0}}) == []
    assert compare(q, {"max_mach_descent": {"time_s": 400.0, "value": 6900.0 * (1 + 1e-8)}})
    assert compare({"max_speed": {"value_mps": 1.0}}, {"max_speed": {"value_mps": 2.0}}) == []


def _load(f: Path) -> dict:
    return json.loads(f.read_text())


def test_fixture_set_is_complete():
    """Oracle: the corpus of tests/fixtures/make_planar.py (every built-in mission and every
    flyable tests/missions/ file of 7727d73, RK4 and adaptive, and the variants): each case has
    its fixture, with the same inputs (a fixture lost or edited by hand is reported). Missions
    added after 7727d73 are 3-D or get a fixture by the rule in make_planar.py."""
    import importlib.util
    spec = importlib.util.spec_from_file_location("make_planar", ROOT / "tests" / "fixtures" / "make_planar.py")
    mp = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mp)
    have = {f.stem: _load(f) for f in FIXTURES}
    cases = mp.cases()
    assert set(mp.BUILTIN) == set(BUILTIN)
    assert {c["case"] for c in cases} == set(have)
    for c in cases:
        rec = have[c["case"]]
        assert {k: rec[k] for k in c} == c and rec["generated_on"] == "7727d73", c["case"]
    for m in mp.BUILTIN + mp.CORPUS:
        for method in ("rk4", "adaptive"):
            assert any(c["mission"] == m and c["overrides"] == [f"integrator.method={method}"]
                       for c in cases), (m, method)


@pytest.mark.parametrize("fixture", FIXTURES, ids=[f.stem for f in FIXTURES])
def test_planar_summary_matches_the_2d_engine(fixture):
    """Oracle: the 2-D engine's recorded summary (commit 7727d73) of the same inputs, to 1e-9
    relative or 1e-6 absolute in every numeric value of an RK4 flight (the IGNORED keys
    excepted; located maxima and adaptive flights at their own tolerance: module docstring)."""
    rec = _load(fixture)
    m = rec["mission"]
    src = m if m in BUILTIN else str(ROOT / m)
    overrides = list(rec["overrides"])
    own = load_mission(src, overrides, allow_code=rec["allow_code"]).dynamics.turning_frame
    if own == "weathercock":                     # the default, not a frame of its own
        overrides.insert(0, PAPER_FRAME)
    new = simulate(src, overrides, allow_code=rec["allow_code"]).summary()
    new = json.loads(json.dumps(new))            # the JSON view the fixture was stored in
    new["warnings"] = [w for w in new["warnings"] if not w.startswith(NEW_WARNINGS)]
    diffs = compare(rec["summary"], new, adaptive=rec["summary"]["cost"]["method"] == "adaptive")
    assert not diffs, f"{len(diffs)} differences:\n" + "\n".join(diffs[:40])
