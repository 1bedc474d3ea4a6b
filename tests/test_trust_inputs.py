"""Trust in the inputs: a Mission built or edited in Python gets the mission file's rules, keys
ignored by their selector are refused, and the small conveniences of reading files and
overrides. Oracle: the rules of the schema (``lhvts.input._SCHEMA``) and the messages the
same mistake gets in a TOML file (docs/mission-reference.md: one message naming file, key and reason)."""

import dataclasses
import sys
import tomllib

import pytest

import lhvts
from lhvts.errors import InputError
from lhvts.input import BUILTIN_DIR, load_mission, mission_from_dict
import clirun

V07 = BUILTIN_DIR / "vsb30-v07.toml"


@pytest.fixture(scope="module")
def v07():
    return load_mission("vsb30-v07")


def _raw():
    return tomllib.loads(V07.read_text(encoding="utf-8"))


def _file_message(raw) -> str:
    with pytest.raises(InputError) as e:
        mission_from_dict(raw, source=str(V07))
    return str(e.value)


# ---- A: validation of Missions built or edited in Python


def _replace_stage(m, i, **kw):
    st = list(m.stages)
    st[i] = dataclasses.replace(st[i], **kw)
    return dataclasses.replace(m, stages=tuple(st))


EDITS = [
    # (edit of the Mission, the same edit in the raw TOML, key, words of the message)
    (lambda m: _replace_stage(m, 0, inert_mass_kg=-5),
     lambda r: r["stage"][0].__setitem__("inert_mass_kg", -5), "stage.S31.inert_mass_kg", "must be > 0 (got -5)"),
    (lambda m: dataclasses.replace(m, launch=dataclasses.replace(m.launch, elevation_deg=95)),
     lambda r: r["launch"].__setitem__("elevation_deg", 95), "launch.elevation_deg", "must be <= 90 (got 95)"),
    (lambda m: dataclasses.replace(m, integrator=dataclasses.replace(m.integrator, method="euler")),
     lambda r: r.setdefault("integrator", {}).__setitem__("method", "euler"), "integrator.method", "'rk4'"),
    (lambda m: _replace_stage(m, 1, motor=dataclasses.replace(m.stages[1].motor, thrust_scale=0.0)),
     lambda r: r["stage"][1]["motor"].__setitem__("thrust_scale", 0.0), "stage.S30.motor.thrust_scale", "> 0"),
    (lambda m: dataclasses.replace(m, integrator=dataclasses.replace(m.integrator, step_s=float("nan"))),
     lambda r: r.setdefault("integrator", {}).__setitem__("step_s", float("nan")), "integrator.step_s", "finite"),
]


@pytest.mark.parametrize("edit_mission, edit_raw, key, words", EDITS)
def test_edited_mission_gets_the_files_message(v07, edit_mission, edit_raw, key, words):
    """Oracle: the message the same value gets in the TOML file. simulate() must raise it (no
    flight, no traceback from the engine)."""
    raw = _raw()
    edit_raw(raw)
    expected = _file_message(raw)
    with pytest.raises(InputError) as e:
        lhvts.simulate(edit_mission(v07), record=False)
    assert e.value.key == key and words in str(e.value)
    assert e.value.reason == expected.split(f"{key}: ", 1)[1]


def test_mission_built_in_python_names_the_key_without_a_file():
    """A Mission from lhvts.spec (no file) gets the example message of issue 10 verbatim."""
    from helpers import vsb30
    m = vsb30()
    bad = dataclasses.replace(m, stages=(dataclasses.replace(m.stages[0], inert_mass_kg=-5),) + m.stages[1:])
    with pytest.raises(InputError) as e:
        lhvts.flight.resolve(bad)
    assert str(e.value) == "stage.S31.inert_mass_kg: must be > 0 (got -5)"
    assert lhvts.flight.resolve(m) is m          # a valid Mission passes unchanged


def test_python_mission_selector_and_event_rules():
    """Selectors (radius_m only with earth = "sphere") and event references are checked too."""
    from lhvts.spec import Action, Condition, Event
    from helpers import vsb30
    m = vsb30()
    with pytest.raises(InputError) as e:
        lhvts.flight.resolve(dataclasses.replace(m, environment=dataclasses.replace(m.environment, radius_m=6.0e6)))
    assert e.value.key == "environment.radius_m" and 'environment.earth = "sphere"' in e.value.reason
    ev = Event(Condition("burnout", stage="S99"), (Action("jettison", stage="S31"),))
    with pytest.raises(InputError) as e:
        lhvts.flight.resolve(dataclasses.replace(m, events=m.events + (ev,)))
    assert e.value.key == "event[3].when" and "unknown stage 'S99'" in e.value.reason


# ---- C: keys that their selector ignores


@pytest.mark.parametrize("section, key, value, selector", [
    ("environment", "radius_m", 6.4e6, "environment.earth"),
    ("environment", "g0_mps2", 9.81, "environment.gravity"),
    ("environment", "rho0_kgpm3", 1.2, "environment.atmosphere"),
    ("environment", "scale_height_m", 7000.0, "environment.atmosphere"),
])
def test_dependent_key_is_refused_even_when_the_selector_is_written(section, key, value, selector):
    """vsb30-v07 writes earth = "wgs84", gravity = "j2", atmosphere = "us1962" explicitly; a
    key they ignore is an error naming the file, the key and the selector."""
    raw = _raw()
    raw[section][key] = value
    msg = _file_message(raw)
    assert str(V07) in msg and f"{section}.{key}" in msg and selector in msg


def test_dependent_key_is_accepted_with_its_selector():
    raw = _raw()
    raw["environment"].update(atmosphere="exponential", rho0_kgpm3=1.2, scale_height_m=7000.0)
    m = mission_from_dict(raw, source=str(V07))
    assert m.environment.rho0_kgpm3 == 1.2


def _cli(*args, timeout=60):
    return clirun.run([sys.executable, "-m", "lhvts", *args], capture_output=True, text=True,
                      timeout=timeout)


@pytest.mark.parametrize("args", [
    ["run", "--set", "environment.g0_mps2=9.7", "--json"],
    ["sweep", "--param", "environment.g0_mps2", "--values", "9.7:9.9:0.1", "--json"],
    ["calibrate", "--param", "environment.rho0_kgpm3", "--target", "apogee.altitude_m=250000", "--json"],
])
def test_cli_refuses_an_ignored_path(args, tmp_path):
    """--set, sweep and calibrate on a path the mission ignores: exit 2, one message naming the
    key and its selector (no sweep of identical rows)."""
    p = _cli(*args, "--no-plots", "--out", str(tmp_path)) if args[0] == "sweep" else _cli(*args)
    assert p.returncode == 2, p.stderr
    assert "Traceback" not in p.stderr and len(p.stderr.strip().splitlines()) == 1
    assert "environment.gravity" in p.stderr or "environment.atmosphere" in p.stderr


def test_dispersion_on_an_ignored_path_is_refused():
    raw = _raw()
    raw["dispersion"] = {"environment.scale_height_m": {"sigma": 100.0}}
    msg = _file_message(raw)
    assert 'dispersion."environment.scale_height_m"' in msg and "environment.atmosphere" in msg


# ---- F: BOM, overrides given as one string or a mapping


def test_mission_file_with_a_utf8_bom_is_read(tmp_path):
    """Windows editors write a BOM; the file must read as the same mission."""
    p = tmp_path / "bom.toml"
    p.write_bytes(b"\xef\xbb\xbf" + V07.read_bytes())     # inline tables only: no file to copy
    m = load_mission(p)
    assert m.raw == load_mission("vsb30-v07").raw and m.raw["mission"]


def test_overrides_as_one_string_and_as_a_mapping_match_the_list_form():
    """A single "PATH=VALUE" string is one override (as a user of subprocess-like APIs
    expects), not a sequence of one-character overrides; a mapping works too."""
    ref = lhvts.simulate("vsb30-v07", overrides=["launch.elevation_deg=85.5"], record=False).summary()
    one = lhvts.simulate("vsb30-v07", overrides="launch.elevation_deg=85.5", record=False).summary()
    mapping = lhvts.simulate("vsb30-v07", overrides={"launch.elevation_deg": 85.5}, record=False).summary()
    nominal = lhvts.simulate("vsb30-v07", record=False).summary()
    assert one["apogee"] == ref["apogee"] == mapping["apogee"] != nominal["apogee"]
    with pytest.raises(InputError) as e:
        lhvts.simulate("vsb30-v07", overrides="launch.elevation_deg")
    assert "PATH=VALUE" in str(e.value)


def test_edits_in_python_are_not_lost_to_the_file_dict(v07):
    """A Mission edited with dataclasses.replace keeps its old raw TOML dict; code that
    re-builds the mission from that dict (overrides, the Dask payload) would silently fly the
    file's values. Oracle: the compiled arrays of the Mission and of its dict."""
    from lhvts.input import raw_is_current
    edited = dataclasses.replace(v07, launch=dataclasses.replace(v07.launch, elevation_deg=80.0))
    assert raw_is_current(v07) and not raw_is_current(edited)
    with pytest.raises(InputError, match="edited in Python"):
        lhvts.simulate(edited, overrides=["integrator.method=adaptive"])
    # without overrides the edit is what flies
    a = lhvts.simulate(edited, record=False).summary()["apogee"]["altitude_m"]
    b = lhvts.simulate(v07, overrides={"launch.elevation_deg": 80.0}, record=False).summary()["apogee"]["altitude_m"]
    assert a == b
