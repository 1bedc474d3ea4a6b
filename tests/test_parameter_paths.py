"""Every parameter path that ``numeric_paths`` lists for the built-in missions works through every
entry point: ``--set`` (``lhvts.simulate(overrides=...)`` and the CLI), ``sweep``, ``calibrate``
and a ``[dispersion]`` entry of a mission file (docs/mission-reference.md: "The same paths are used by
``--set``, ``calibrate`` and ``sweep``"; README: ``event.<i>.value``, ``event.<i>.do.<j>``).

Oracles: the compiled parameter vector P (the entry of the path's index must hold the value set),
and one independent single flight of ``simulate`` with the value given as an override; a study
of the path must reproduce that flight's summary, and that summary must differ from the nominal
one except for the paths listed in INERT (each with the reason it does not move the summary).
The walk flies the adaptive integrator (about 1 ms a flight) except where noted.
"""

from __future__ import annotations

import math
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

import lhvts
from lhvts.core import layout as L
from lhvts.core.compile import compile_mission
from lhvts.input import builtin_path, get_path, load_mission, numeric_paths, set_path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import tomlw  # noqa: E402
import clirun  # noqa: E402

BUILTINS = ("vsb30-v07", "vsb30-hypersonic")
BASE = {"integrator.method": "adaptive"}
KEYS = ("apogee.altitude_m", "apogee.time_s", "impact.downrange_m", "impact.time_s",
        "max_dynamic_pressure_ascent.value_Pa", "max_dynamic_pressure_descent.value_Pa",
        "max_mach_descent.value", "final.mass_kg", "window.descent.altitude_top_m",
        "window.descent.altitude_bottom_m", "window.descent.time_start_s",
        "window.mach_at_altitude_max",
        "max_heat_flux.value_Wpm2", "max_wall_temperature.value_K",   # heating
        # the stack's stability (the built-ins carry the rigid model's data; a point mass
        # reports the margin and the rail-exit pitch frequency too)
        "stability.static_margin_rail_exit_cal", "stability.pitch_frequency_rail_exit_hz",
        "stability.min_static_margin_powered_cal", "stability.max_alpha_total_after_rail_exit_deg")

# Paths whose moved value (VALUE below) leaves the summary unchanged, and why.
# the wind's dispersion parameters change the flown wind table (core.compile.effective_wind),
# not a P slot: studies that vary them compile each flight
WIND_TABLE_PATHS = ("environment.wind_scale", "environment.wind_bias_east_mps",
                    "environment.wind_bias_north_mps")

INERT = {
    "environment.wind_scale": "the VSB-30 missions fly without a wind profile: nothing to scale",
    "integrator.max_time_s": "the flight impacts near 500 s, long before 3000 s",
    "integrator.max_steps": "a bound the flight never reaches",
    "launch.hold_attitude_until_speed_mps": "15.15 m/s instead of 15: the VSB-30 leaves its rail "
                                            "at 31.5 m/s, above the hold speed, so the hold never "
                                            "acts (docs/model.md, Ramp)",
    "integrator.output_step_s": "the summary is located on the integrator's own steps, never read "
                                "from output samples (tests/test_trust_numbers.py)",
    "window.altitude_min_m": "0.01 m instead of 0: the window ends near 16.7 km (Mach < 6.8)",
    "stage.S31.aero.cl_scale": "no CL table and no lift slope on the ascent stacks",
    "stage.S30.aero.cl_scale": "no CL table and no lift slope on the ascent stacks",
    "vsb30-v07:stage.payload.aero.cl_scale": "the V07 payload has no lift",
    "vsb30-hypersonic:guidance.max_alpha_deg": "a limit above the commanded 7.6 deg does not "
                                               "bind (tests/test_guidance.py: where it binds)",
    "vsb30-v07:event.2.do.2": "drag only, no lift: the axis attitude does not enter the forces "
                              "(it enters the adaptive step control only: the summary moves "
                              "within the adaptive tolerance, 3e-5 relative as in "
                              "tests/test_planar_parity.py, CONTROL_ONLY)",
    # issue 12 item 4: the built-ins carry their parachute disabled (docs/vsb30.md, recovery)
    "stage.payload.recovery.main.cds_m2": "the parachute is disabled (enabled = false)",
    "stage.payload.recovery.main.inflation_s": "the parachute is disabled (enabled = false)",
    "vsb30-v07:event.3.value": "the event only deploys the disabled parachute: it is not flown",
    "vsb30-v07:event.3.delay_s": "the event only deploys the disabled parachute: it is not flown",
    "vsb30-hypersonic:event.4.value": "the event only deploys the disabled parachute",
    "vsb30-hypersonic:event.4.delay_s": "the event only deploys the disabled parachute",
    # the rigid model's roll and the plane of a thrust misalignment (the built-ins fly the
    # point mass without a misalignment)
    "stage.S31.aero.fin_cant_deg": "the point mass has no roll",
    "stage.S30.aero.fin_cant_deg": "the point mass has no roll",
    "stage.payload.aero.fin_cant_deg": "the point mass has no roll",
    "stage.S31.motor.thrust_misalignment_roll_deg": "the plane of a zero misalignment",
    "stage.S30.motor.thrust_misalignment_roll_deg": "the plane of a zero misalignment",
}
# the rigid model's data that a point mass does not fly: the axial inertias (roll), the pitch
# damping (the point mass's axis follows its frame, no rates); the payload's stability
# (it flies free after 59 s: the stability block counts the powered flight and rail exit)
for _st in ("S31", "S30", "payload"):
    INERT[f"stage.{_st}.mass_properties.inertia_axial_kgm2"] = "the point mass has no roll"
    INERT[f"stage.{_st}.aero.cm_q_per_rad"] = "pitch damping acts in the rigid model only"
for _st in ("S31", "S30"):
    INERT[f"stage.{_st}.motor.propellant_inertia_axial_kgm2"] = "the point mass has no roll"


def _raw(name):
    return tomllib.loads(builtin_path(name).read_text(encoding="utf-8"))


def _value(path, x):
    """A valid value different from the nominal x."""
    if path == "integrator.max_steps":
        return int(x) + 1
    return x * 1.01 if x != 0.0 else 0.01


def _walk(name):
    return [(p, x, _value(p, x)) for p, x in numeric_paths(_raw(name)).items()]


def _flat(summary, key):
    v = summary
    for part in key.split("."):
        if v is None:
            return None
        v = v.get(part)
    return v


def _same(a, b, rel=1e-9):
    if a is None or b is None:
        return a is None and b is None
    return math.isclose(a, b, rel_tol=rel, abs_tol=1e-6)


def _inert(name, path):
    return path in INERT or f"{name}:{path}" in INERT


_ORACLE: dict = {}


def _oracle(name, path=None, value=None):
    """Oracle: a single ``simulate`` flight with the override (cached for the module)."""
    key = (name, path, value)
    if key not in _ORACLE:
        ov = dict(BASE) if path is None else {**BASE, path: value}
        s = lhvts.simulate(name, overrides=ov, record=False).summary()
        _ORACLE[key] = {k: _flat(s, k) for k in KEYS}
    return _ORACLE[key]


CONTROL_ONLY = {"vsb30-v07:event.2.do.2"}   # inert paths that steer the adaptive steps only


def _differs(a, b, rel=1e-12):
    return any(not _same(a[k], b[k], rel=rel) for k in KEYS)


def test_event_paths_are_listed():
    """Oracle: the built-in files' own events (vsb30-hypersonic: S30 ignition "time:15.0", the
    S30 jettison at "time:59.0" with "alpha_deg:7.6" as its third action, the schedule at
    "time:460.0"; vsb30-hypersonic-pitch-rate: "pitch_rate_dps:-0.3825"); burnout conditions
    and stage actions have no number."""
    paths = numeric_paths(_raw("vsb30-hypersonic"))
    assert paths["event.1.value"] == 15.0
    assert paths["event.2.value"] == 59.0
    assert paths["event.2.do.2"] == 7.6
    assert paths["event.3.value"] == 460.0
    assert "event.3.do.0" not in paths
    assert numeric_paths(_raw("vsb30-hypersonic-pitch-rate"))["event.2.do.2"] == -0.3825
    assert "event.0.value" not in paths and "event.2.do.0" not in paths
    assert numeric_paths(_raw("vsb30-v07"))["event.2.do.2"] == 0.0


def test_set_path_rewrites_the_number_in_the_string():
    """Oracle: the event strings as a user would edit them by hand."""
    raw = _raw("vsb30-v07")
    new = set_path(raw, "event.1.value", 14.5)
    assert new["event"][1]["when"] == "time:14.5"
    assert raw["event"][1]["when"] == "time:15.0"            # the input is left alone
    new = set_path(new, "event.2.do.2", -0.3)
    assert new["event"][2]["do"] == ["jettison:S30", "dynamics:free", "pitch_rate_dps:-0.3"]
    assert get_path(new, "event.2.do.2") == -0.3
    assert set_path(raw, "event.1.value", 14)["event"][1]["when"] == "time:14"
    single = {**raw, "event": [{"when": "altitude_below:30000", "do": "elevation_deg:10"}]}
    assert set_path(single, "event.0.do.0", 12.5)["event"][0]["do"] == "elevation_deg:12.5"
    assert set_path(single, "event.0.value", 25e3)["event"][0]["when"] == "altitude_below:25000.0"


@pytest.mark.parametrize("path, message", [
    ("event.0.value", "event 0's condition 'burnout:S31' has no number"),
    ("event.2.do.0", "its action 'jettison:S30' has no number"),
    ("event.2.do.3", "it has 3 actions"),
    ("event.1.do.0", "its action 'ignite:S30' has no number"),
])
def test_event_paths_without_a_number_say_why(path, message):
    """Oracle: vsb30-v07's events (burnout:S31; time:59 with jettison, dynamics, pitch rate)."""
    from lhvts.errors import InputError
    with pytest.raises(InputError, match=message) as e:
        load_mission("vsb30-v07", [f"{path}=1"])
    assert e.value.key == path and e.value.file == "<vsb30-v07>"


@pytest.mark.parametrize("name", BUILTINS)
def test_every_path_set_reaches_the_flight(name):
    """--set, as a dict and as "PATH=VALUE" strings: the compiled P entry of the path holds the
    value (integrator.max_steps: the integer vector), and ``lhvts.simulate`` with the override
    flies a different summary unless the path is INERT."""
    bad = []
    nominal = _oracle(name)
    for path, x, new in _walk(name):
        c_dict = compile_mission(load_mission(name, {path: new}))
        c_text = compile_mission(load_mission(name, [f"{path}={new!r}"]))
        if path == "integrator.max_steps":
            got = (c_dict.I[L.I_MAX_STEPS], c_text.I[L.I_MAX_STEPS])
        elif path in WIND_TABLE_PATHS:        # they set the flown wind table, not a P slot
            got = (c_dict.mission.environment, c_text.mission.environment)
            got = tuple(getattr(e, path.split(".")[1]) for e in got)
        else:
            got = (c_dict.P[c_dict.paths[path]], c_text.P[c_text.paths[path]])
        if not (got[0] == new and got[1] == new):
            bad.append(f"{path}: compiled {got}, set {new}")
        moved = _differs(_oracle(name, path, new), nominal,
                         rel=3e-5 if f"{name}:{path}" in CONTROL_ONLY else 1e-12)
        if moved == _inert(name, path):
            bad.append(f"{path}: the summary {'moved' if moved else 'did not move'}")
    assert not bad, bad


def test_set_on_the_command_line(tmp_path):
    """The issue's example: ``lhvts run vsb30-hypersonic --set event.2.do.2=-0.3`` (the pitch
    rate of the manoeuvre now in vsb30-hypersonic-pitch-rate) is accepted
    and flies the same summary as ``lhvts.simulate`` with that override (RK4, the file's own
    integrator)."""
    import json
    p = clirun.run([sys.executable, "-m", "lhvts", "run", "vsb30-hypersonic-pitch-rate", "--set",
                    "event.2.do.2=-0.3", "--json", "--no-plots", "--out", str(tmp_path)],
                   capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    cli = json.loads(p.stdout)
    api = lhvts.simulate("vsb30-hypersonic-pitch-rate", overrides={"event.2.do.2": -0.3},
                         record=False).summary()
    base = lhvts.simulate("vsb30-hypersonic-pitch-rate", record=False).summary()
    # -0.3 deg/s pitches the lifting vehicle past 90 deg of alpha: a long, warned glide
    assert cli["final"]["downrange_m"] == pytest.approx(api["final"]["downrange_m"], rel=1e-12)
    assert abs(api["final"]["downrange_m"] - base["final"]["downrange_m"]) > 100.0
    assert any("beyond 90 deg" in w for w in api["warnings"])


@pytest.mark.parametrize("name", BUILTINS)
def test_every_path_sweeps(name):
    """sweep over the nominal and the moved value: each row reproduces the single flight of
    ``simulate`` with that value (so a value that moves the summary reached the batch flight)."""
    from lhvts.studies.sweep import sweep
    m = load_mission(name, BASE)
    bad = []
    for path, x, new in _walk(name):
        r = sweep(m, path, [x, new])
        for row, v in zip(r["results"], (x, new)):
            want = _oracle(name, path, v) if v != x else _oracle(name)
            diff = [k for k in KEYS if not _same(row.get(k), want[k])]
            if not row["ok"] or diff:
                bad.append(f"{path}={v}: {row['failure'] or diff}")
    assert not bad, bad


@pytest.mark.parametrize("name", BUILTINS)
def test_every_path_calibrates(name):
    """calibrate each path, starting from the moved value, to targets that the single flight of
    ``simulate`` at that value reaches (trivially satisfied): accepted, the start is the moved
    value, and the calibration's own batch flight at it reaches the oracle's values. The one
    integer path, integrator.max_steps, is refused as bad input naming the key (a fit moves it
    off the whole numbers)."""
    from lhvts.errors import InputError
    from lhvts.studies.calibrate import calibrate
    bad = []
    for path, x, new in _walk(name):
        if path == "integrator.max_steps":      # a whole number: no least-squares fit of it
            with pytest.raises(InputError, match="integrator.max_steps' takes a whole number") as e:
                calibrate(load_mission(name, BASE), [path], {"apogee.altitude_m": 1e5})
            assert e.value.key == "--param"
            continue
        want = _oracle(name, path, new)
        targets = {"apogee.altitude_m": want["apogee.altitude_m"],
                   "impact.downrange_m": want["impact.downrange_m"]}
        r = calibrate(load_mission(name, {**BASE, path: new}), [path], targets,
                      max_evaluations=3)
        reached = [t["residual"] for t in r["targets"].values()]
        if r["start"][path] != new or not all(abs(e) < 1e-9 for e in reached):
            bad.append(f"{path}: start {r['start'][path]}, residuals {reached}")
    assert not bad, bad


def test_calibrate_fits_an_event_value():
    """Oracle: the S30 ignition time that produced the target. Starting from 15 s, the fit of
    event.1.value to the range flown with ignition at 14.2 s recovers 14.2 s."""
    from lhvts.studies.calibrate import calibrate
    target = _oracle("vsb30-v07", "event.1.value", 14.2)["impact.downrange_m"]
    r = calibrate(load_mission("vsb30-v07", BASE), ["event.1.value"],
                  {"impact.downrange_m": target})
    assert r["success"]
    assert r["parameters"]["event.1.value"] == pytest.approx(14.2, abs=1e-3)


@pytest.mark.parametrize("name", BUILTINS)
def test_every_path_disperses(name, tmp_path):
    """A temp mission file (the built-in one with its [dispersion] replaced by the path, as
    ``{ sigma = 0, mean = VALUE }``: every sample is exactly VALUE) loads, and its Monte Carlo
    flight 0 has the path at VALUE and the summary of the single flight with that override."""
    from lhvts.studies.batch import FLAT
    from lhvts.studies.montecarlo import run_montecarlo
    raw = _raw(name)
    bad = []
    for i, (path, x, new) in enumerate(_walk(name)):
        raw["dispersion"] = {path: {"sigma": 0.0, "mean": float(new)}}
        f = tmp_path / f"m{i}.toml"
        f.write_text(tomlw.dumps(raw), encoding="utf-8")
        r = run_montecarlo(str(f), 1, seed=0, progress=False, method="adaptive")
        want = _oracle(name, path, new)
        got = {k: float(r.S[0, FLAT[k]]) for k in KEYS}
        got = {k: (v if math.isfinite(v) else None) for k, v in got.items()}
        diff = [k for k in KEYS if not _same(got[k], want[k])]
        if r.X[0, 0] != new or not r.ok[0] or diff:
            bad.append(f"{path}: sample {r.X[0, 0]}, ok {bool(r.ok[0])}, differs in {diff}")
    assert not bad, bad


def test_sweep_of_s30_ignition_moves_the_ignition(tmp_path):
    """``lhvts sweep vsb30-v07 --param event.1.value --values 14:16:1``: the batch flights fly
    the S30 burnout exactly 29 s (its thrust table) after each swept ignition time, each sweep
    row is the single flight whose event log has event[1] (ignite:S30) at that time, and the
    command line accepts it (RK4, the file's own integrator)."""
    import json

    from lhvts.studies.batch import run_batch
    from lhvts.studies.sweep import parse_values, sweep
    values = parse_values("14:16:1")
    c = compile_mission(load_mission("vsb30-v07"))
    b = run_batch(c, {"event.1.value": values})
    k = c.stage_names.index("S30")
    burnout = b.S[:, L.NY_G + k * L.B_N + L.B_T]
    np.testing.assert_allclose(burnout, values + 29.0, rtol=0, atol=1e-9)

    r = sweep(c, "event.1.value", values)
    for row, v in zip(r["results"], values):
        t = lhvts.simulate("vsb30-v07", overrides={"event.1.value": float(v)}, record=True)
        assert [e["time_s"] for e in t.events if e["event"] == "event[1]"] == [pytest.approx(v)]
        assert row["impact.downrange_m"] == pytest.approx(t.summary()["impact"]["downrange_m"],
                                                          rel=1e-9)
    ranges = [row["impact.downrange_m"] for row in r["results"]]
    assert ranges[0] < ranges[1] < ranges[2]          # a later ignition flies further (~4 km/s)

    p = clirun.run([sys.executable, "-m", "lhvts", "sweep", "vsb30-v07", "--param",
                    "event.1.value", "--values", "14:16:1", "--json", "--no-plots",
                    "--out", str(tmp_path)],
                   capture_output=True, text=True, timeout=180)
    assert p.returncode == 0, p.stderr
    cli = json.loads(p.stdout)
    assert cli["values"] == [14.0, 15.0, 16.0]
    assert [row["impact.downrange_m"] for row in cli["results"]] == pytest.approx(ranges, rel=1e-12)
