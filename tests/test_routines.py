"""User routines before and after the flight (docs/routines.md), and their security rules.

Oracles, per test: the same flight written by hand (a before-routine's values given with
--set instead must fly bit-identical flights: single runs, sweeps, Monte Carlo samples); the
routine's formula re-derived here (thin-shell mass, q * |alpha| from the history's own
columns); hashlib on the routine file (sha256); the mission file's rules (exit 2 naming the
file, the key and the flag).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import re
import shutil
from pathlib import Path

import numpy as np
import pytest

from lhvts.cli import main
from lhvts.errors import InputError
from lhvts.flight import simulate
from lhvts.input import load_mission

EXAMPLES = Path(__file__).resolve().parent.parent / "examples" / "routines"
BEFORE = EXAMPLES / "payload-geometry.toml"
AFTER = EXAMPLES / "structural-loads.toml"


def run_json(capsys, *argv) -> dict:
    capsys.readouterr()
    assert main(list(argv)) == 0
    return json.loads(capsys.readouterr().out)


def shell_mass(p, rho=2700.0):
    """The example's geometry re-derived: a thin cylinder with two flat end bulkheads."""
    d, length, t = p["diameter_m"], p["length_m"], p["wall_thickness_m"]
    return rho * t * (math.pi * d * length + math.pi * d * d / 2.0) + p["equipment_mass_kg"]


PARAMS = {"diameter_m": 0.438, "length_m": 3.0, "wall_thickness_m": 0.004,
          "equipment_mass_kg": 250.0}


# --- security ------------------------------------------------------------------------------

def test_mission_with_routine_needs_allow_code(capsys, tmp_path):
    """Oracle: the security rule -- exit 2, naming the routine file and the flag, for every
    command that flies; the API raises InputError the same way."""
    for argv in (["run", str(BEFORE), "--no-plots", "--out", str(tmp_path)],
                 ["sweep", str(BEFORE), "--param", "launch.elevation_deg", "--values", "84:85:1"],
                 ["montecarlo", str(BEFORE), "-n", "2"],
                 ["calibrate", str(BEFORE), "--param", "launch.elevation_deg",
                  "--target", "apogee.altitude_m=80000"],
                 ["size-payload", str(BEFORE)]):
        capsys.readouterr()
        assert main(argv) == 2, argv
        err = capsys.readouterr().err
        assert "payload_geometry.py" in err and "--allow-code" in err, (argv, err)
        assert "Traceback" not in err
    with pytest.raises(InputError, match="payload_geometry.py.*allow_code=True"):
        simulate(BEFORE)
    m = load_mission(BEFORE, allow_code=True)
    with pytest.raises(InputError, match="allow_code"):          # a Mission losing its flag
        simulate(dataclasses.replace(m, allow_code=False))


@pytest.mark.parametrize("name, why", [("../payload_geometry.py", "leaves the mission's folder"),
                                       ("/tmp/payload_geometry.py", "absolute path"),
                                       ("sub/../../payload_geometry.py", "leaves"),
                                       ("missing.py", "no such routine file"),
                                       ("payload-geometry.toml", "not a Python file")])
def test_routine_file_must_lie_in_the_mission_folder(capsys, tmp_path, name, why):
    """Oracle: the mission file's rule -- routine files resolve inside the mission's own
    folder (no absolute path, no '..'): exit 2 naming the file and the key, even with
    --allow-code."""
    folder = tmp_path / "m"
    folder.mkdir()
    shutil.copy(EXAMPLES / "payload_geometry.py", tmp_path / "payload_geometry.py")
    text = BEFORE.read_text().replace('file = "payload_geometry.py"', f'file = "{name}"')
    (folder / "payload-geometry.toml").write_text(text)
    capsys.readouterr()
    assert main(["run", str(folder / "payload-geometry.toml"), "--allow-code", "--no-plots",
                 "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "routine[0].file" in err and why in err and "payload-geometry.toml" in err, err


def test_symlink_out_of_the_folder_is_refused(tmp_path):
    """Oracle: the same rule after symbolic links are resolved."""
    folder = tmp_path / "m"
    folder.mkdir()
    shutil.copy(EXAMPLES / "payload_geometry.py", tmp_path / "outside.py")
    (folder / "payload_geometry.py").symlink_to(tmp_path / "outside.py")
    shutil.copy(BEFORE, folder / "payload-geometry.toml")
    with pytest.raises(InputError, match="outside the mission's folder"):
        load_mission(folder / "payload-geometry.toml", allow_code=True)


def test_sha256_in_the_metadata_is_the_file_hash(capsys, tmp_path):
    """Oracle: hashlib.sha256 of the routine file's bytes, in the summary and the history."""
    want = hashlib.sha256((EXAMPLES / "payload_geometry.py").read_bytes()).hexdigest()
    out = tmp_path / "out"
    s = run_json(capsys, "run", str(BEFORE), "--allow-code", "--json", "--no-plots", "--out", str(out))
    assert [r["sha256"] for r in s["routines"]] == [want]
    assert want in (out / "history.csv").read_text().split("\ntime_s")[0]


# --- before-routines -----------------------------------------------------------------------

def test_before_routine_outputs_equal_the_hand_written_flight(capsys, tmp_path):
    """Oracles: the thin-shell formula re-derived; the same mission with the routine's values
    written by --set (and no routine) flies the bit-identical flight."""
    s = run_json(capsys, "run", str(BEFORE), "--allow-code", "--json", "--no-plots",
                 "--out", str(tmp_path / "a"))
    out = s["routines"][0]["outputs"]
    assert out["stage.payload.inert_mass_kg"] == pytest.approx(shell_mass(PARAMS), rel=1e-14)
    assert out["stage.payload.aero.reference_area_m2"] == pytest.approx(math.pi * 0.438 ** 2 / 4,
                                                                        rel=1e-14)
    plain = tmp_path / "plain.toml"
    text = BEFORE.read_text()
    plain.write_text(text[:text.index("[[routine]]")])          # no routine, no dispersion
    ref = simulate(plain, [f"{k}={v!r}" for k, v in out.items()])
    got = simulate(BEFORE, allow_code=True)
    for col in ("time_s", "altitude_m", "mass_kg", "drag_N"):
        np.testing.assert_array_equal(got[col], ref[col])
    assert s["apogee"] == ref.summary()["apogee"]


def test_set_on_a_routine_parameter_reaches_the_routine(capsys, tmp_path):
    """Oracle: the thin-shell formula at the --set value."""
    s = run_json(capsys, "run", str(BEFORE), "--allow-code", "--json", "--no-plots",
                 "--out", str(tmp_path), "--set", "routine.0.parameters.wall_thickness_m=0.006")
    r = s["routines"][0]
    assert r["parameters"]["wall_thickness_m"] == 0.006
    assert r["outputs"]["stage.payload.inert_mass_kg"] == pytest.approx(
        shell_mass(PARAMS | {"wall_thickness_m": 0.006}), rel=1e-14)
    s2 = run_json(capsys, "run", str(BEFORE), "--allow-code", "--json", "--no-plots",
                  "--out", str(tmp_path), "--set", "routine.0.parameters.material=\"steel\"")
    assert s2["routines"][0]["outputs"]["stage.payload.inert_mass_kg"] == pytest.approx(
        shell_mass(PARAMS, rho=8000.0), rel=1e-14)


def test_sweep_over_a_routine_parameter_flies_each_value_through_the_routine(capsys):
    """Oracle: each sweep row equals the single run with that value given by --set."""
    d = run_json(capsys, "sweep", str(BEFORE), "--allow-code", "--json", "--param",
                 "routine.0.parameters.wall_thickness_m", "--values", "0.002:0.006:0.004")
    apogees = [r["apogee.altitude_m"] for r in d["results"]]
    for v, a in zip((0.002, 0.006), apogees):
        one = simulate(BEFORE, [f"routine.0.parameters.wall_thickness_m={v}"], record=False,
                       allow_code=True)
        assert one.summary()["apogee"]["altitude_m"] == a
    assert apogees[0] > apogees[1]          # a thicker wall: a heavier payload, a lower apogee


def test_montecarlo_samples_flow_through_the_before_routine():
    """Oracle: Monte Carlo flight i equals the single flight with flight i's sampled values
    set by hand (the routine runs per sample)."""
    from lhvts.studies.api import montecarlo
    r = montecarlo(BEFORE, 6, seed=3, allow_code=True)
    t = r.to_pandas()
    assert (t["status"] == 0).all()
    assert t["routine.0.parameters.wall_thickness_m"].std() > 0
    for i in (0, 4):
        sets = [f"{p}={float(t[p][i])!r}" for p in ("routine.0.parameters.wall_thickness_m",
                                             "launch.elevation_deg")]
        one = simulate(BEFORE, sets + ["integrator.method=\"adaptive\""], record=False,
                       allow_code=True)
        assert one.summary()["apogee"]["altitude_m"] == t["apogee.altitude_m"][i]


def test_before_routine_invalid_output_is_reported(tmp_path):
    """Oracle: the mission file's rules on a routine's values (a mass must be > 0)."""
    folder = tmp_path
    shutil.copy(BEFORE, folder / "m.toml")
    (folder / "payload_geometry.py").write_text(
        "def payload_mass_and_area(mission, p):\n"
        "    return {'stage.payload.inert_mass_kg': -p['equipment_mass_kg']}\n")
    from lhvts.routines import RoutineError
    with pytest.raises(RoutineError, match="inert_mass_kg: must be > 0"):
        simulate(folder / "m.toml", allow_code=True)
    (folder / "payload_geometry.py").write_text(
        "def payload_mass_and_area(mission, p):\n"
        "    return {'stage.payload.no_such_key': 1.0}\n")
    with pytest.raises(RoutineError, match="no_such_key.*not a parameter"):
        simulate(folder / "m.toml", allow_code=True)


def test_routine_exception_is_exit_2_with_its_line(capsys, tmp_path):
    """Oracle: a routine that raises is reported as one message naming the routine, the
    exception and its line in the routine file -- never a traceback."""
    shutil.copy(BEFORE, tmp_path / "m.toml")
    (tmp_path / "payload_geometry.py").write_text(
        "def payload_mass_and_area(mission, p):\n"
        "    return {}['missing']\n")
    capsys.readouterr()
    assert main(["run", str(tmp_path / "m.toml"), "--allow-code", "--no-plots",
                 "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "routine[0]" in err and "KeyError" in err and "line 2" in err and "Traceback" not in err


def test_python_api_routine():
    """Oracle: a Mission built in Python with lhvts.routines.routine flies as the file does."""
    from lhvts.routines import routine
    m = load_mission(BEFORE, allow_code=True)
    r = routine("before", "payload_geometry.py", "payload_mass_and_area",
                dict(m.routines[0].parameters), base_dir=EXAMPLES)
    assert r == m.routines[0]
    built = dataclasses.replace(m, raw=None, source=None, routines=(r,), allow_code=False)
    with pytest.raises(InputError, match="allow_code"):
        simulate(built)
    a = simulate(built, allow_code=True, record=False).summary()
    b = simulate(BEFORE, allow_code=True, record=False).summary()
    assert a["apogee"] == b["apogee"]
    with pytest.raises(InputError, match="sha256"):
        simulate(dataclasses.replace(built, routines=(dataclasses.replace(r, source="x = 1"),)),
                 allow_code=True)


# --- after-routines ------------------------------------------------------------------------

def test_after_routine_adds_columns_and_summary_quantities(capsys, tmp_path):
    """Oracle: q * |alpha| from the history's own dynamic_pressure_Pa and alpha_deg columns;
    its peak and the margin re-derived from that column."""
    t = simulate(AFTER, allow_code=True)
    qa = t["dynamic_pressure_Pa"] * np.abs(t["alpha_deg"])
    np.testing.assert_array_equal(t["q_abs_alpha_Pa_deg"], qa)
    u = t.summary()["user"]
    assert u["max_q_alpha_Pa_deg"] == qa.max() > 0
    assert u["max_q_alpha_time_s"] == t["time_s"][np.argmax(qa)]
    assert u["q_alpha_margin"] == pytest.approx(2.0e5 / qa.max() - 1.0, rel=1e-15)
    out = tmp_path / "o"
    s = run_json(capsys, "run", str(AFTER), "--allow-code", "--json", "--no-plots", "--out", str(out))
    assert s["user"] == u
    header = (out / "history.csv").read_text().split("\n")
    cols = next(line for line in header if line.startswith("time_s")).split(",")
    assert "q_abs_alpha_Pa_deg" in cols


def test_after_routine_quantities_in_studies(capsys):
    """Oracles: each sweep row's user quantity equals the single run's; the Monte Carlo
    statistics of a user quantity are those of its per-flight column."""
    d = run_json(capsys, "sweep", str(AFTER), "--allow-code", "--json", "--param",
                 "launch.elevation_deg", "--values", "83:84:1")
    for row in d["results"]:
        one = simulate(AFTER, [f"launch.elevation_deg={row['value']}"], allow_code=True)
        assert row["user.max_q_alpha_Pa_deg"] == one.summary()["user"]["max_q_alpha_Pa_deg"]
    from lhvts.studies.api import montecarlo
    r = montecarlo(AFTER, 5, seed=1, allow_code=True)
    st = r.summary()
    col = r.to_pandas()["user.max_q_alpha_Pa_deg"].to_numpy()
    assert st["user"]["max_q_alpha_Pa_deg"]["mean"] == pytest.approx(col.mean(), rel=1e-15)
    assert st["user"]["max_q_alpha_Pa_deg"]["count"] == 5
    assert st["user"]["max_q_alpha_Pa_deg"]["nominal"] == \
        simulate(AFTER, ["integrator.method=\"adaptive\""], allow_code=True).summary()["user"]["max_q_alpha_Pa_deg"]


def test_after_routine_contract_errors(tmp_path):
    """Oracle: the documented contract -- an undeclared summary quantity, a column of the
    wrong length and a missing declared quantity are each one clear error."""
    from lhvts.routines import RoutineError
    shutil.copy(AFTER, tmp_path / "m.toml")
    bodies = {"'undeclared': 1.0, 'max_q_alpha_Pa_deg': 1, 'max_q_alpha_time_s': 1, "
              "'q_alpha_margin': 1": "must be listed",
              "'col': [1.0, 2.0]": "one value per history row",
              "'max_q_alpha_Pa_deg': 1.0": "did not return"}
    for body, why in bodies.items():
        (tmp_path / "structural_loads.py").write_text(f"def q_alpha(t, p):\n    return {{{body}}}\n")
        with pytest.raises(RoutineError, match=why):
            simulate(tmp_path / "m.toml", allow_code=True)


# --- Dask ----------------------------------------------------------------------------------

def test_dask_montecarlo_with_routines_sends_the_code_by_value(tmp_path, processes):
    """Oracles: the same study run locally (bit-identical per-flight table); the routine files
    are deleted before the study, so the workers can only have the code by value (the text
    and sha256 read at validation). The scheduler and worker end with the test (the
    ``processes`` fixture, tests/procs.py)."""
    import subprocess
    import sys

    import pandas as pd

    from lhvts.studies.api import montecarlo

    for f in ("payload-geometry.toml", "payload_geometry.py", "structural-loads.toml",
              "structural_loads.py", "drag-skirt.toml", "drag_skirt.py"):
        shutil.copy(EXAMPLES / f, tmp_path / f)
    ms = [load_mission(tmp_path / f, allow_code=True)
          for f in ("payload-geometry.toml", "structural-loads.toml", "drag-skirt.toml")]
    local = [montecarlo(m, 8, seed=2).to_pandas() for m in ms]
    for f in ("payload_geometry.py", "structural_loads.py", "drag_skirt.py"):
        (tmp_path / f).unlink()
    with open(tmp_path / "dask.log", "w") as logs:
        _, address = processes.dask_scheduler(tmp_path, logs)
        # started in "/", so that the worker cannot find the routine files by a relative path
        processes.spawn([sys.executable, "-m", "dask", "worker", address, "--nthreads", "1",
                         "--no-nanny", "--no-dashboard"], stdout=logs,
                        stderr=subprocess.STDOUT, cwd="/")
        for m, ref in zip(ms, local):
            got = montecarlo(m, 8, seed=2, scheduler=address).to_pandas()
            pd.testing.assert_frame_equal(got, ref, check_exact=True)
        assert "user.max_q_alpha_Pa_deg" in local[1]


def test_routines_page_python_examples_run(monkeypatch):
    """Oracle: docs/routines.md's text; its Python blocks run in order as one script, from the
    repository's root (where the page's paths point)."""
    import re
    page = (EXAMPLES.parent.parent / "docs" / "routines.md").read_text(encoding="utf-8")
    code = "\n".join(re.findall(r"^```python\n(.*?)^```", page, re.S | re.M))
    monkeypatch.chdir(EXAMPLES.parent.parent)
    ns: dict = {}
    exec(compile(code, "routines.md", "exec"), ns)
    assert ns["traj"].summary()["user"]["max_q_alpha_Pa_deg"] > 0
    assert ns["r"].kind == "before" and ns["r"].sha256


# --- event conditions on named quantities (no code) -----------------------------------------

def test_above_quantity_equals_the_builtin_altitude_condition():
    """Oracle: the built-in altitude_above condition -- above:alt_m:<v> reads the same aux
    value, so the event fires at the same located instant and the flight is bit-identical."""
    a = simulate("vsb30-v07", ['event.2.when="altitude_above:50000"'])
    b = simulate("vsb30-v07", ['event.2.when="above:alt_m:50000"'])
    assert a.events == b.events
    np.testing.assert_array_equal(a["altitude_m"], b["altitude_m"])
    assert a.summary()["impact"] == b.summary()["impact"]


@pytest.mark.parametrize("method", ["rk4", "adaptive"])
def test_below_mass_fires_at_the_closed_form_time(method):
    """Oracle: constant thrust with m_dot = F / (Isp g0): the mass falls through M at
    t = (m0 - M) / m_dot (closed form), located on the integrator's step to 1e-9 s."""
    from lhvts.spec import (Action, Condition, Environment, Event, InitialState, Integrator,
                            Mission, Motor, Stage)
    env = Environment(earth="sphere", radius_m=6371000.0, gravity="constant", g0_mps2=0.0,
                      rotation=False, atmosphere="none")
    motor = Motor(300.0, constant_thrust_N=20e3, isp_s=250.0, isp_g0_mps2=9.80665)
    m = Mission(name="burn", stages=(Stage("stage", 100.0, motor),), environment=env, launch=None,
                initial_state=InitialState(altitude_m=1e5, elevation_deg=30.0, dynamics="free"),
                integrator=Integrator(method=method, step_s=0.01, output_step_s=0.5,
                                      max_time_s=40.0, rtol=1e-11, atol=1e-9),
                events=(Event(Condition("below", 250.0, quantity="mass_kg"), (Action("stop"),)),))
    tr = simulate(m, record=False)
    mdot = 20e3 / (250.0 * 9.80665)
    fired = [e["time_s"] for e in tr.events if e["event"] == "event[0]"]
    assert fired == [pytest.approx((400.0 - 250.0) / mdot, abs=1e-9)]


def test_quantity_condition_value_is_a_parameter_path_and_names_are_checked(capsys, tmp_path):
    """Oracles: --set event.<i>.value rewrites the number of a three-part condition (as for
    the two-part ones); an unknown quantity is exit 2 naming the key and the known names."""
    from lhvts.input import get_path
    m = load_mission("vsb30-v07", ['event.2.when="below:mass_kg:1500"', "event.2.value=1400"])
    assert m.raw["event"][2]["when"] == "below:mass_kg:1400"
    assert get_path(m.raw, "event.2.value") == 1400.0
    capsys.readouterr()
    assert main(["run", "vsb30-v07", "--set", 'event.2.when="above:heat_load:1e6"', "--no-plots",
                 "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "event[2].when" in err and "unknown quantity 'heat_load'" in err and "mass_kg" in err


def test_routines_page_lists_the_quantities():
    """Oracle: the engine's aux names (lhvts.core.compile.quantity_names), on the docs page."""
    from lhvts.core.compile import quantity_names
    page = (EXAMPLES.parent.parent / "docs" / "routines.md").read_text(encoding="utf-8")
    section = page.split("## Event conditions on named quantities", 1)[1].split("\n## ", 1)[0]
    listed = re.findall(r"^\| `([a-z0-9_]+)` \|", section, re.M)
    assert listed == list(quantity_names())


# --- during-routines: an extra force compiled into the flight ------------------------------

SKIRT = EXAMPLES / "drag-skirt.toml"


def _without_routine(path: Path, tmp_path: Path) -> Path:
    text = path.read_text()
    out = tmp_path / "plain.toml"
    out.write_text(text[:text.index("[[routine]]")])
    return out


@pytest.mark.parametrize("method", ["rk4", "adaptive"])
def test_zero_user_force_changes_nothing(tmp_path, method):
    """Oracle: the same mission without the routine -- a during-routine returning a zero
    force flies the bit-identical flight (history, events, summary)."""
    sets = [f'integrator.method="{method}"']
    ref = simulate(_without_routine(SKIRT, tmp_path), sets)
    got = simulate(SKIRT, sets + ["routine.0.parameters.cd=0"], allow_code=True)
    for col in ("time_s", "x_m", "y_m", "vx_mps", "vy_mps", "elevation_deg", "mach"):
        np.testing.assert_array_equal(got[col], ref[col])
    assert got.events == ref.events
    a, b = got.summary(), ref.summary()
    for key in ("apogee", "impact", "max_dynamic_pressure_ascent", "max_mach_descent"):
        assert a[key] == b[key]


def _force_file(tmp_path: Path, body: str) -> Path:
    (tmp_path / "force.py").write_text("def force(t, y, aux, p, out):\n" + body)
    return tmp_path


@pytest.mark.parametrize("method", ["rk4", "adaptive"])
def test_constant_user_force_matches_the_closed_form(tmp_path, method):
    """Oracle: closed form of a constant force F along a fixed body axis on a constant mass in
    vacuum with constant (zero) gravity and a non-rotating Earth: x(t) = x0 + v0 t + F/(2m) t^2
    along the axis, to 1e-9 relative."""
    from lhvts.routines import routine
    from lhvts.spec import Environment, InitialState, Integrator, Mission, Stage
    folder = _force_file(tmp_path, "    out[0] = p[0]\n    out[1] = p[1]\n")
    env = Environment(earth="sphere", radius_m=6371000.0, gravity="constant", g0_mps2=0.0,
                      rotation=False, atmosphere="none")
    F_a, F_n, mass = 2000.0, -500.0, 100.0
    m = Mission(name="push", stages=(Stage("body", mass),), environment=env, launch=None,
                initial_state=InitialState(altitude_m=1e5, velocity_east_mps=100.0,
                                           velocity_up_mps=50.0, elevation_deg=30.0,
                                           dynamics="free"),
                integrator=Integrator(method=method, step_s=0.01, output_step_s=1.0,
                                      max_time_s=20.0, rtol=1e-12, atol=1e-9),
                routines=(routine("during", "force.py", "force", {"axial_N": F_a, "normal_N": F_n},
                                  base_dir=folder),))
    tr = simulate(m, allow_code=True)
    t = tr["time_s"]
    th = math.radians(90.0 - 30.0)          # the axis from the inertial x axis (up at t = 0)
    # the normal force toward the body's top n x b: for a flight to the east the clockwise
    # normal (sin th, -cos th) of the axis (cos th, sin th)
    ax = (F_a * math.cos(th) + F_n * math.sin(th)) / mass
    ay = (F_a * math.sin(th) - F_n * math.cos(th)) / mass
    x0, y0 = tr["x_m"][0], tr["y_m"][0]
    vx0, vy0 = tr["vx_mps"][0], tr["vy_mps"][0]
    np.testing.assert_allclose(tr["x_m"], x0 + vx0 * t + 0.5 * ax * t ** 2, rtol=1e-12, atol=1e-6)
    np.testing.assert_allclose(tr["y_m"], y0 + vy0 * t + 0.5 * ay * t ** 2, rtol=1e-12, atol=1e-6)
    np.testing.assert_allclose(tr["vx_mps"], vx0 + ax * t, rtol=1e-12, atol=1e-8)
    assert tr["time_s"][-1] == pytest.approx(20.0)


def test_user_force_in_air_axes_is_the_skirt_drag(tmp_path):
    """Oracle: a drag skirt is drag -- the skirt routine (q CD S along -v_A) flies the flight of
    the same mission whose payload CD table carries the skirt's CD S / S_ref added (to 1e-7:
    the same force by another path through the arithmetic, which the adaptive step control
    answers with slightly other steps)."""
    cd, area = 0.15, 0.05
    text = _without_routine(SKIRT, tmp_path).read_text()
    payload_cd = "value = [0.30, 0.33, 0.58, 0.64, 0.50, 0.34, 0.25]"
    assert text.count(payload_cd) == 1
    extra = cd * area / 0.15
    text = text.replace(payload_cd, "value = [" + ", ".join(
        repr(v + extra) for v in (0.30, 0.33, 0.58, 0.64, 0.50, 0.34, 0.25)) + "]")
    (tmp_path / "skirt-in-table.toml").write_text(text)
    # the skirt drags the payload only after the booster is jettisoned (mass below 400 kg)
    ref = simulate(tmp_path / "skirt-in-table.toml", record=False).summary()
    m = load_mission(SKIRT, allow_code=True)
    folder = _force_file(tmp_path, "    if aux[3] < 400.0:\n"    # X_MASS_KG: payload alone
                                   "        out[0] = -aux[2] * p[0] * p[1]\n"
                                   "    else:\n        out[0] = 0.0\n    out[1] = 0.0\n")
    from lhvts.routines import routine
    r = routine("during", "force.py", "force", {"cd": cd, "area_m2": area}, base_dir=folder,
                frame="air")
    from lhvts.core.layout import X_MASS_KG, X_Q_PA
    assert (X_MASS_KG, X_Q_PA) == (3, 2)
    got = simulate(dataclasses.replace(m, routines=(r,), raw=None, dispersion=()), record=False,
                   allow_code=True).summary()
    for key in ("apogee", "impact"):
        for k, v in ref[key].items():
            # the impact speed (a velocity, not a position) carries the step control's
            # difference at a few 1e-7: 1e-6 for it
            rel = 1e-6 if k == "speed_mps" else 1e-7
            assert got[key][k] == pytest.approx(v, rel=rel), (key, k)
    assert got["apogee"]["altitude_m"] < simulate(_without_routine(SKIRT, tmp_path), record=False
                                                  ).summary()["apogee"]["altitude_m"] - 1000.0


def test_during_routine_in_studies(capsys):
    """Oracles: each sweep row equals the single run with --set; a local Monte Carlo over the
    routine's parameter flies each sample's value (flight i equals the single flight)."""
    d = run_json(capsys, "sweep", str(SKIRT), "--allow-code", "--json", "--param",
                 "routine.0.parameters.cd", "--values", "0:0.3:0.3")
    for row in d["results"]:
        one = simulate(SKIRT, [f"routine.0.parameters.cd={row['value']}"], record=False,
                       allow_code=True)
        assert row["apogee.altitude_m"] == one.summary()["apogee"]["altitude_m"]
    from lhvts.studies.api import montecarlo
    t = montecarlo(SKIRT, 4, seed=5, allow_code=True).to_pandas()
    assert (t["status"] == 0).all()
    for i in (0, 3):
        one = simulate(SKIRT, [f"routine.0.parameters.cd={float(t['routine.0.parameters.cd'][i])!r}",
                               f"launch.elevation_deg={float(t['launch.elevation_deg'][i])!r}"],
                       record=False, allow_code=True)
        assert one.summary()["apogee"]["altitude_m"] == t["apogee.altitude_m"][i]


def test_during_routine_numba_error_is_exit_2(capsys, tmp_path):
    """Oracle: the contract -- code numba cannot compile is one message naming the routine,
    exit 2, no traceback."""
    shutil.copy(SKIRT, tmp_path / "m.toml")
    (tmp_path / "drag_skirt.py").write_text("def skirt_drag(t, y, aux, p, out):\n"
                                           "    out[0] = {'a': object()}\n")
    capsys.readouterr()
    assert main(["run", str(tmp_path / "m.toml"), "--allow-code", "--no-plots",
                 "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "routine[0]" in err and "numba cannot compile" in err and "Traceback" not in err


# --- during-routines: a pitch-rate command in free flight ---------------------------------

ALPHA = EXAMPLES / "alpha-hold.toml"


@pytest.mark.parametrize("method", ["rk4", "adaptive"])
def test_constant_rate_routine_equals_the_builtin_pitch_rate(tmp_path, method):
    """Oracle: the built-in free flight at a pitch rate (the pitch_rate_dps action) -- a routine
    commanding that constant rate flies it bit for bit (the same d(theta)/dt arithmetic)."""
    text = ALPHA.read_text()
    plain = text[:text.index("[[routine]]")].replace(
        'do = ["jettison:booster", "dynamics:free"]',
        'do = ["jettison:booster", "dynamics:free", "pitch_rate_dps:-0.4"]')
    (tmp_path / "plain.toml").write_text(plain)
    (tmp_path / "rate.py").write_text("def rate(t, y, aux, p, out):\n    out[0] = p[0]\n")
    (tmp_path / "m.toml").write_text(
        text[:text.index("[[routine]]")] + '[[routine]]\nkind = "during"\nhook = "pitch_rate"\n'
        'file = "rate.py"\nfunction = "rate"\n  [routine.parameters]\n  rate_dps = -0.4\n')
    sets = [f'integrator.method="{method}"']
    ref = simulate(tmp_path / "plain.toml", sets)
    got = simulate(tmp_path / "m.toml", sets, allow_code=True)
    for col in ("time_s", "x_m", "vx_mps", "elevation_deg", "alpha_deg"):
        np.testing.assert_array_equal(got[col], ref[col])
    assert got.events == ref.events
    assert got.summary()["impact"] == ref.summary()["impact"]


def test_alpha_hold_example_holds_its_command():
    """Oracle: the command -- a proportional law leaves alpha - alpha_cmd = -(flight-path
    rate) / gain in steady state (at most ~0.6 deg/s here): with gain 50/s the history's alpha
    stays within 0.05 deg of alpha_cmd_deg once settled in free flight."""
    t = simulate(ALPHA, ["routine.0.parameters.gain_per_s=50", "routine.0.parameters.max_rate_dps=100"],
                 allow_code=True)
    free = (t["phase"] == "free") & (t["dynamic_pressure_Pa"] > 1.0)
    tb = t["time_s"][free][0]
    settled = free & (t["time_s"] > tb + 10.0) & (t["altitude_m"] > 1000.0)
    assert settled.sum() > 20
    np.testing.assert_allclose(t["alpha_deg"][settled], 5.0, atol=0.05)
    s = t.summary()
    assert s["routines"][0]["hook"] == "pitch_rate" and s["impact"]["time_s"] > tb


# --- attitude as an angle: the elevation hook (program model) ------------------------------

ELEV_ROUTINE = '''
from lhvts.core.layout import X_T_MID


def elevation(t, y, aux, p, out):
    """p = [n, t_0 .. t_{n-1}, e_0 .. e_{n-1}, offset_deg]: the pitch program's points,
    interpolated with the engine's arithmetic (tables.interp1 / slope1; the slope on the
    integrator's interval, at aux[X_T_MID]), plus an offset on the elevation."""
    n = int(p[0])
    ts = 1
    es = 1 + n
    if t <= p[ts]:
        out[0] = p[es]
    elif t >= p[ts + n - 1]:
        out[0] = p[es + n - 1]
    else:
        i = 0
        while i < n - 2 and p[ts + i + 1] <= t:
            i += 1
        w = (t - p[ts + i]) / (p[ts + i + 1] - p[ts + i])
        out[0] = p[es + i] + w * (p[es + i + 1] - p[es + i])
    out[0] += p[es + n]
    tm = aux[X_T_MID]
    out[1] = 0.0
    if p[ts] <= tm < p[ts + n - 1]:
        i = 0
        while i < n - 2 and p[ts + i + 1] <= tm:
            i += 1
        out[1] = (p[es + i + 1] - p[es + i]) / (p[ts + i + 1] - p[ts + i])
'''

PROGRAM_T = [20.0, 30.0, 60.0, 200.0]
PROGRAM_E = [70.0, 60.0, 40.0, 20.0]


def _program_missions(tmp_path: Path, extra: str = "", offset_deg: float = 0.0):
    """The alpha-hold example's vehicle flying a pitch program after burnout: the built-in
    table, and the same mission whose elevation routine interpolates the same points."""
    text = ALPHA.read_text()
    base = text[:text.index("[[routine]]")].replace(
        'do = ["jettison:booster", "dynamics:free"]', 'do = ["jettison:booster", "dynamics:program"]')
    base += ("\n[pitch_program]\ntime_s = " + str(PROGRAM_T) + "\nelevation_deg = "
             + str(PROGRAM_E) + "\n" + extra)
    (tmp_path / "plain.toml").write_text(base)
    (tmp_path / "elev.py").write_text(ELEV_ROUTINE)
    names = (["n"] + [f"t{k}" for k in range(len(PROGRAM_T))]
             + [f"e{k}" for k in range(len(PROGRAM_E))] + ["offset_deg"])
    values = [float(len(PROGRAM_T))] + PROGRAM_T + PROGRAM_E + [offset_deg]
    par = "".join(f"  {k} = {v!r}\n" for k, v in zip(names, values))
    (tmp_path / "m.toml").write_text(
        base + '\n[[routine]]\nkind = "during"\nhook = "elevation"\nfile = "elev.py"\n'
        'function = "elevation"\n  [routine.parameters]\n' + par)
    return tmp_path / "plain.toml", tmp_path / "m.toml"


def _same_events(got, ref, tol=1e-9):
    """The same events in the same order at the same instants (to tol s)."""
    assert [e["event"] for e in got.events] == [e["event"] for e in ref.events]
    for e, f in zip(got.events, ref.events):
        assert e["time_s"] == pytest.approx(f["time_s"], abs=tol)


@pytest.mark.parametrize("method", ["rk4", "adaptive"])
def test_elevation_routine_returning_the_pitch_program_is_the_builtin_flight(tmp_path, method):
    """Oracle (issue 14): the built-in `dynamics:program` flight -- a routine returning the
    pitch program's value and slope flies it: history, events and summary to 1e-9 (the built-in
    program sets the axis from the table at every step, the routine's rate is integrated: two
    paths through the arithmetic to the same attitude)."""
    plain, routed = _program_missions(tmp_path)
    sets = [f'integrator.method="{method}"']
    ref = simulate(plain, sets)
    got = simulate(routed, sets, allow_code=True)
    assert (ref["phase"] == "program").sum() > 50
    for col in ("time_s", "x_m", "y_m", "vx_mps", "vy_mps", "elevation_deg", "alpha_deg",
                "mach"):
        # adaptive: the two attitudes steer the step control a little differently (1e-5)
        np.testing.assert_allclose(got[col], ref[col], rtol=1e-9 if method == "rk4" else 1e-5,
                                   atol=1e-6 if method == "rk4" else 1e-2)
    _same_events(got, ref, 1e-9 if method == "rk4" else 1e-3)
    a, b = got.summary(), ref.summary()
    rel = 1e-9 if method == "rk4" else 1e-5
    for key in ("apogee", "impact", "max_dynamic_pressure_ascent"):
        for k in a[key]:
            assert a[key][k] == pytest.approx(b[key][k], rel=rel, abs=1e-6), (key, k)
    assert a["warnings"] == b["warnings"]
    assert a["routines"][0]["hook"] == "elevation"


def test_elevation_routine_is_flown_not_the_table(tmp_path):
    """Oracle: the routine's own command -- 2 deg added to its elevation: the axis goes to the
    routine's value when the program starts and keeps the 2 deg offset (same slope) while the
    table's flight is different."""
    plain, routed = _program_missions(tmp_path, offset_deg=2.0)
    ref = simulate(plain)
    got = simulate(routed, allow_code=True)
    prog = (got["phase"] == "program") & (got["time_s"] < PROGRAM_T[-1])
    assert prog.sum() > 50
    table = np.interp(got["time_s"][prog], PROGRAM_T, PROGRAM_E)
    np.testing.assert_allclose(got["elevation_deg"][prog], table + 2.0, atol=1e-6)
    assert got.summary()["impact"] != ref.summary()["impact"]


def test_elevation_routine_rate_is_limited_and_warned(tmp_path):
    """Oracle: the pitch-rate limit -- the program's 1 and 0.667 deg/s intervals under
    max_pitch_rate_dps = 0.5: the axis elevation changes at exactly 0.5 deg/s there (the
    elevation is the integral of the clipped rate), lags the command (65 instead of 60 deg at
    30 s), and the flight warns."""
    plain, routed = _program_missions(tmp_path, extra="\n[guidance]\nmax_pitch_rate_dps = 0.5\n")
    got = simulate(routed, allow_code=True)
    prog = (got["phase"] == "program") & (got["time_s"] > PROGRAM_T[0])
    e = got["elevation_deg"][prog]
    t = got["time_s"][prog]
    ok = np.diff(t) > 0.0
    de = np.diff(e)[ok] / np.diff(t)[ok]
    assert np.all(np.abs(de) <= 0.5 + 1e-6)
    fast = (t[:-1][ok] > PROGRAM_T[0]) & (t[1:][ok] < 60.0)
    np.testing.assert_allclose(de[fast], -0.5, atol=1e-6)
    assert abs(np.interp(30.0, got["time_s"], got["elevation_deg"]) - 65.0) < 1e-3
    assert any("max_pitch_rate_dps" in w for w in got.summary()["warnings"])


def test_elevation_program_example_follows_its_law():
    """Oracle: the closed form of the example's law -- the half-cosine pitch-over of
    elevation_program.py, e(t) = e1 + (e0 - e1) (1 + cos(pi s)) / 2: the history's axis
    elevation equals it to 1e-4 deg in the program phase (the axis is the integral of the law's
    exact rate, flown here at rtol 1e-11; the output samples are the integrator's cubic Hermite
    interpolant between its steps, ~2e-5 deg here), within the pitch-rate limit, without a
    warning."""
    t = simulate(EXAMPLES / "elevation-program.toml", ["integrator.rtol=1e-11"], allow_code=True)
    prog = t["phase"] == "program"
    assert prog.sum() > 50
    tt = t["time_s"][prog]
    s = np.clip((tt - 25.0) / 40.0, 0.0, 1.0)
    law = 62.0 + 0.5 * 15.0 * (1.0 + np.cos(np.pi * s))
    np.testing.assert_allclose(t["elevation_deg"][prog], law, atol=1e-4)
    summ = simulate(EXAMPLES / "elevation-program.toml", allow_code=True).summary()
    assert summ["warnings"] == [] and summ["routines"][0]["hook"] == "elevation"


# --- attitude as an angle: the alpha hook (guidance) ---------------------------------------

ALPHA_CMD = EXAMPLES / "alpha-command.toml"


def _command(t, t0=40.0, t1=60.0, a0=5.0, a1=2.0):
    """alpha_command.py's law, re-derived."""
    s = np.clip((t - t0) / (t1 - t0), 0.0, 1.0)
    return a1 + 0.5 * (a0 - a1) * (1.0 + np.cos(np.pi * s))


@pytest.mark.parametrize("method", ["rk4", "adaptive"])
def test_alpha_routine_history_alpha_is_the_command(tmp_path, method):
    """Oracle: the routine's command (its law re-derived) -- where the limits allow (here: no
    pitch-rate limit, so the axis goes onto the command at once), the history's alpha equals it
    to 1e-9 deg at every sample of the free flight; clipped at max_alpha_deg where beyond."""
    (tmp_path / "m.toml").write_text(ALPHA_CMD.read_text().replace("max_pitch_rate_dps = 5.0\n", ""))
    shutil.copy(EXAMPLES / "alpha_command.py", tmp_path / "alpha_command.py")
    sets = [f'integrator.method="{method}"', "guidance.max_alpha_deg=4"]
    t = simulate(tmp_path / "m.toml", sets, allow_code=True)
    free = t["phase"] == "free"
    assert free.sum() > 100
    want = np.minimum(_command(t["time_s"][free]), 4.0)
    np.testing.assert_allclose(t["alpha_deg"][free], want, rtol=0, atol=1e-9)
    s = t.summary()
    assert s["routines"][0]["hook"] == "alpha"


def test_alpha_routine_pitch_rate_never_above_the_limit():
    """Oracle: the pitch-rate limit -- a fast command (5 to -5 deg in 2 s: up to 7.9 deg/s of
    alpha) under max_pitch_rate_dps = 2: the pitch rate never exceeds 2 deg/s (located switches),
    alpha lags the command while the axis turns at the limit, and equals it (1e-9 deg) wherever
    the axis is not at the limit (caught up)."""
    sets = ["routine.0.parameters.t1_s=42", "routine.0.parameters.a1_deg=-5",
            "guidance.max_pitch_rate_dps=2"]
    t = simulate(ALPHA_CMD, sets, allow_code=True)
    free = t["phase"] == "free"
    assert np.max(np.abs(t["pitch_rate_dps"][free])) <= 2.0 + 1e-9
    cmd = _command(t["time_s"], t1=42.0, a1=-5.0)
    lag = np.abs(t["alpha_deg"] - cmd)
    during = free & (t["time_s"] > 40.5) & (t["time_s"] < 42.0)
    assert lag[during].max() > 1.0                       # the limit binds
    following = free & (np.abs(t["pitch_rate_dps"]) < 2.0 - 1e-6)   # not at the limit
    assert following.sum() > 100 and (following & (t["time_s"] > 42.0)).sum() > 50
    np.testing.assert_allclose(t["alpha_deg"][following], cmd[following], atol=1e-9)


def test_alpha_routine_action_needs_the_routine(capsys, tmp_path):
    """Oracle: the mission file's rules -- 'alpha_routine' without a during-routine of hook
    "alpha" is exit code 2 naming the event."""
    text = ALPHA_CMD.read_text()
    (tmp_path / "m.toml").write_text(text[:text.index("[[routine]]")])
    assert main(["run", str(tmp_path / "m.toml")]) == 2
    err = capsys.readouterr().err
    assert "alpha_routine" in err and "hook" in err


@pytest.mark.parametrize("method", ["rk4", "adaptive"])
def test_elevation_routine_from_the_initial_state_is_the_builtin_flight(tmp_path, method):
    """Oracle: the built-in program flight of tests/missions/initial_state.toml (a start in
    flight with initial_state.dynamics = "program") -- the same points in a routine fly it bit
    to 1e-9: the axis set onto the routine's elevation at t = 0, then its rate."""
    src = Path(__file__).resolve().parent / "missions" / "initial_state.toml"
    (tmp_path / "elev.py").write_text(ELEV_ROUTINE)
    par = "".join(f"  {k} = {v!r}\n" for k, v in
                  (("n", 2.0), ("t0", 0.0), ("t1", 10.0), ("e0", 45.0), ("e1", 30.0),
                   ("offset_deg", 0.0)))
    (tmp_path / "m.toml").write_text(
        src.read_text() + '\n[[routine]]\nkind = "during"\nhook = "elevation"\nfile = "elev.py"\n'
        'function = "elevation"\n  [routine.parameters]\n' + par)
    sets = [f'integrator.method="{method}"']
    ref = simulate(src, sets)
    got = simulate(tmp_path / "m.toml", sets, allow_code=True)
    assert (ref["phase"] == "program").sum() > 5
    for col in ("time_s", "x_m", "y_m", "vx_mps", "vy_mps", "elevation_deg"):
        np.testing.assert_allclose(got[col], ref[col], rtol=1e-9, atol=1e-6)
    _same_events(got, ref)
