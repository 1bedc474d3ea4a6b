"""The figures: which files are written (alpha only where a stage has lift, no empty ascent plot
for a glide from an initial state), the events marked on the time plots, the axes of the
Mach-altitude figure, the compare zoom beside (not over) the main curves, labels instead of
raw keys, and size-payload's figure and CSV. Oracle: the matplotlib objects of each figure,
taken before it is saved (``plots.figures(inspect=...)``, or Figure.savefig wrapped), the
mission's event list and summary, and the files on disk."""

import csv
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from lhvts import plots
from lhvts.flight import simulate
from lhvts.input import load_mission
from lhvts.studies.batch import FLAT
import clirun

GLIDE = """
[mission]
name = "glider"

[environment]
atmosphere = "us1962"

[initial_state]
altitude_m = 40000.0
velocity_east_mps = 2000.0
velocity_up_mps = -50.0
dynamics = "free"

[integrator]
method = "adaptive"
max_time_s = 400.0

[[stage]]
name = "glider"
inert_mass_kg = 300.0

[stage.aero]
reference_area_m2 = 0.15
cl_alpha_per_rad = 5.0

[stage.aero.cd]
mach = [0.0, 10.0]
value = [0.3, 0.3]
"""


def lhvts(*args, cwd=None):
    return clirun.run([sys.executable, "-m", "lhvts", *map(str, args)], capture_output=True,
                      text=True, timeout=600, cwd=cwd)


def _draw(trajs, missions, tmp_path, **kw):
    """Write the figures; return ({file name: Figure}, paths, notes)."""
    figs, notes = {}, []
    paths = plots.figures(trajs, tmp_path, window=missions[0].window, missions=missions,
                          notes=notes, inspect=lambda name, fig: figs.setdefault(name, fig), **kw)
    return figs, paths, notes


def _texts(fig) -> list[str]:
    """Every title, axis label, legend entry, annotation and note of a figure."""
    out = [t.get_text() for t in fig.texts]
    if fig._suptitle is not None:
        out.append(fig._suptitle.get_text())
    for ax in fig.axes:
        out += [ax.get_title(), ax.get_xlabel(), ax.get_ylabel()]
        out += [t.get_text() for t in ax.texts]
        leg = ax.get_legend()
        if leg is not None:
            out += [t.get_text() for t in leg.get_texts()]
        out += [t.get_text() for t in ax.get_yticklabels()]
    return [t for t in out if t]


def _raw_keys(traj) -> set[str]:
    keys = {k for k in traj.columns if "_" in k}
    for k in FLAT:
        keys.add(k)
        keys |= {p for p in k.split(".") if "_" in p}
    keys |= {k for k in traj.summary() if "_" in k}
    return keys


@pytest.fixture(scope="module")
def pair():
    m_h, m_v = load_mission("vsb30-hypersonic"), load_mission("vsb30-v07")
    return (m_h, simulate(m_h)), (m_v, simulate(m_v))


def test_lift_free_run_writes_no_alpha_figure_and_says_so(tmp_path):
    """vsb30-v07: no stage has a CL table or a CL slope, so alpha has no effect: no alpha
    figure, one line saying why, the other five figures (and the heating figure: the payload
    has a nose radius; and the ground track)."""
    r = lhvts("run", "vsb30-v07", "--out", tmp_path)
    assert r.returncode == 0, r.stderr
    names = {p.name for p in tmp_path.glob("*.png")}
    assert names == {"altitude_downrange.png", "velocity_time.png", "dynamic_pressure_time.png",
                     "mach_time.png", "mach_altitude.png", "heating_time.png",
                     "ground_track.png"}                                    # issue 13
    notes = [line for line in r.stdout.splitlines() if "angle-of-attack" in line]
    assert len(notes) == 1 and "has lift" in notes[0] and "vsb30-v07" in notes[0]


def test_lifting_mission_gets_both_alpha_figures(pair, tmp_path):
    (m_h, t_h), _ = pair
    figs, paths, notes = _draw([t_h], [m_h], tmp_path)
    assert {"alpha_ascent.png", "alpha_reentry.png"} <= {p.name for p in paths}
    assert (tmp_path / "alpha_reentry.png").read_bytes()[:4] == b"\x89PNG" and not notes


def test_glide_from_an_initial_state_has_no_ascent_plot_and_no_ascent_legend(tmp_path):
    """A lifting glider starting at 40 km, descending (no rail, rail_exit null): re-entry alpha
    yes, ascent alpha no (with a note), and Mach-altitude names no ascent."""
    path = tmp_path / "glider.toml"
    path.write_text(GLIDE)
    m = load_mission(str(path))
    t = simulate(m)
    assert t.summary()["rail_exit"]["time_s"] is None
    figs, paths, notes = _draw([t], [m], tmp_path / "out")
    names = {p.name for p in paths}
    assert "alpha_reentry.png" in names and "alpha_ascent.png" not in names
    assert any("alpha_ascent" in n for n in notes)
    legend = [x.get_text() for x in figs["mach_altitude.png"].axes[0].get_legend().get_texts()]
    assert legend and not any("ascent" in x for x in legend)
    for line in figs["mach_altitude.png"].axes[0].get_lines():   # every legend entry has a line
        if not line.get_label().startswith("_"):
            assert np.isfinite(np.asarray(line.get_xdata(), float)).sum() >= 2


def test_time_plots_mark_ignition_burnout_jettison_and_deployment(pair, tmp_path):
    """vsb30-hypersonic: S31 ignition at 0, S31 burnout + jettison at 13.5 s, S30 ignition at
    15 s, S30 burnout at 44 s, S30 separated (the payload flies alone; alpha hold) at 59 s, the
    alpha schedule at 460 s: a vertical line and a label at each, on every time plot; a stage
    separation is never called a deployment (the word of the recovery devices)."""
    (m_h, t_h), _ = pair
    figs, _, _ = _draw([t_h], [m_h], tmp_path)
    expected = {0.0: "S31 ignition", 13.5: "S31 burnout", 15.0: "S30 ignition",
                44.0: "S30 burnout", 59.0: "S30 separated", 460.0: "alpha schedule"}
    for name in ("velocity_time.png", "dynamic_pressure_time.png", "mach_time.png"):
        ax = figs[name].axes[0]
        vlines = sorted({round(float(l.get_xdata()[0]), 3) for l in ax.get_lines()
                         if len(l.get_xdata()) == 2 and l.get_xdata()[0] == l.get_xdata()[1]})
        labels = [t.get_text() for t in ax.texts]
        for t_ev, word in expected.items():
            assert any(abs(v - t_ev) < 1e-3 for v in vlines), (name, t_ev, vlines)
            assert any(word in lab for lab in labels), (name, word, labels)
        assert any("S31 burnout + separated" == lab for lab in labels), labels
        assert not any("deployed" in lab for lab in labels), labels


def test_velocity_figure_shows_inertial_earth_relative_and_air_speeds(pair, tmp_path):
    """vsb30-v07 (no wind): the Earth-relative speed is drawn with the air-relative one, said so;
    with a wind (vsb30-v07 with a 30 m/s east wind) both curves are drawn. Oracles: without
    wind the air velocity is the Earth-relative velocity, so the curve equals the engine's
    air-relative speed column; on the pad at t = 0 the vehicle rests on the Earth
    (Earth-relative speed 0) while its inertial speed is the equator's rotation speed,
    omega a = 465.1 m/s (WGS84, closed form); with the wind the air-relative speed on the pad
    is the wind's 30 m/s and the Earth-relative speed is still 0."""
    _, (m_v, t_v) = pair
    import tomllib

    from lhvts.input import builtin_path, mission_from_dict
    raw = tomllib.loads(builtin_path("vsb30-v07").read_text(encoding="utf-8"))
    raw["environment"]["wind"] = {"altitude_m": [0.0, 300e3], "east_mps": [30.0, 30.0]}
    m_w = mission_from_dict(raw, source="windy.toml")
    t_w = simulate(m_w)
    figs, _, _ = _draw([t_v], [m_v], tmp_path / "calm")
    ax = figs["velocity_time.png"].axes[0]
    lines = {l.get_label(): l for l in ax.get_lines()}
    assert [t.get_text() for t in ax.get_legend().get_texts()] == [
        "vsb30-v07: inertial", "vsb30-v07: Earth- and air-relative (no wind)"]
    assert "vsb30-v07: Earth- and air-relative (no wind)" in lines
    assert np.allclose(plots.earth_relative_speed(t_v.columns),
                       np.asarray(t_v["speed_air_mps"], float), rtol=1e-9, atol=1e-6)
    inertial = np.asarray(lines["vsb30-v07: inertial"].get_ydata(), float)
    assert plots.earth_relative_speed(t_v.columns)[0] == pytest.approx(0.0, abs=1e-6)
    assert inertial[0] == pytest.approx(7.292115e-5 * 6378137.0, rel=1e-6)
    figs, _, _ = _draw([t_w], [m_w], tmp_path / "wind")
    lines = {l.get_label(): l for l in figs["velocity_time.png"].axes[0].get_lines()}
    earth = np.asarray(lines["vsb30-v07: Earth-relative"].get_ydata(), float)
    air = np.asarray(lines["vsb30-v07: air-relative"].get_ydata(), float)
    assert earth[0] == pytest.approx(0.0, abs=1e-6) and air[0] == pytest.approx(30.0, rel=1e-9)


def test_mach_altitude_has_altitude_on_the_vertical_axis(pair, tmp_path):
    (m_h, t_h), _ = pair
    figs, _, _ = _draw([t_h], [m_h], tmp_path)
    ax = figs["mach_altitude.png"].axes[0]
    assert "altitude" in ax.get_ylabel() and "Mach" in ax.get_xlabel()
    descent = next(l for l in ax.get_lines() if "descent" in l.get_label())
    y = np.asarray(descent.get_ydata(), float)
    assert np.nanmax(y) == pytest.approx(np.nanmax(t_h.columns["altitude_m"]) / 1e3)
    assert ax.get_ylim() == (0.0, plots.MACH_ALT_TOP_KM)


def test_compare_zoom_sits_beside_the_main_curves(pair, tmp_path):
    """The overlay's re-entry zoom is its own panel: its box does not overlap the main axes."""
    (m_h, t_h), (m_v, t_v) = pair
    figs, _, _ = _draw([t_h, t_v], [m_h, m_v], tmp_path)
    fig = figs["altitude_downrange.png"]
    assert len(fig.axes) == 2
    a, b = (ax.get_position() for ax in fig.axes)
    assert a.x1 < b.x0


def test_no_raw_keys_in_titles_axes_or_legends(pair, tmp_path):
    """Every text of the overlay figures names quantities in words: no history column key
    (dynamic_pressure_Pa) or summary key (max_mach_descent) appears."""
    (m_h, t_h), (m_v, t_v) = pair
    figs, _, _ = _draw([t_h, t_v], [m_h, m_v], tmp_path)
    keys = _raw_keys(t_h)
    assert "dynamic_pressure_Pa" in keys and "max_mach_descent" in keys
    assert len(figs) == 8          # the 7 paper figures and heating_time.png (nose radius)
    for name, fig in figs.items():
        for text in _texts(fig):
            bad = [k for k in keys if k in text]
            assert not bad, (name, text, bad)


def test_study_figures_use_labels_not_parameter_paths(tmp_path, monkeypatch):
    """Sweep and Monte Carlo figures (wrapped Figure.savefig): axis labels and legends say
    'launch elevation [deg]', not 'launch.elevation_deg' or 'impact_downrange_m'."""
    from matplotlib.figure import Figure

    from lhvts.studies.mcplots import write_figures
    from lhvts.studies.montecarlo import run_montecarlo
    from lhvts.studies.sweep import plot_sweep, sweep

    seen = []
    real = Figure.savefig
    monkeypatch.setattr(Figure, "savefig", lambda self, *a, **k: (seen.append(self), real(self, *a, **k))[1])
    m = load_mission("vsb30-v07", ["integrator.method=adaptive"])
    plot_sweep(sweep(m, "launch.elevation_deg", [85.0, 85.5, 86.0]), tmp_path / "sweep.png")
    mc = run_montecarlo("vsb30-v07", 60, 1)
    (tmp_path / "mc").mkdir()
    write_figures(mc, mc.statistics(), tmp_path / "mc")
    assert len(seen) >= 4
    keys = {"launch.elevation_deg", "impact_downrange_m", "apogee_altitude_m", "thrust_scale",
            "inert_mass_kg", "stage."} | _raw_keys(simulate(m, record=True))
    for fig in seen:
        for text in _texts(fig):
            bad = [k for k in keys if k in text]
            assert not bad, (text, bad)


def test_size_payload_writes_its_figure_and_the_flights_csv(tmp_path):
    """Default folder ./lhvts-out/<mission>/: size_payload.csv (one row per flight flown, the
    final bracket marked: the answer reaches the target, its partner does not) and
    size_payload.png with the answer marked."""
    r = lhvts("size-payload", "vsb30-v07", "--set", "integrator.method=adaptive", "--json",
              cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    res = json.loads(r.stdout)
    folder = tmp_path / "lhvts-out" / "vsb30-v07"
    rows = list(csv.DictReader((folder / "size_payload.csv").open()))
    assert len(rows) == res["evaluations"]
    final = sorted((float(x["payload_kg"]), x["reaches_target"]) for x in rows
                   if x["final_bracket"] == "True")
    assert len(final) == 2 and final[0] == (res["max_payload_kg"], "True")
    assert final[1][1] == "False" and final[1][0] - final[0][0] <= 0.01 + 1e-9
    assert (folder / "size_payload.png").read_bytes()[:4] == b"\x89PNG"


def test_size_payload_figure_marks_the_answer_and_no_plots_writes_none(tmp_path):
    from lhvts.commands.size_payload import flights_table
    from lhvts.studies.sizing import size_payload
    record = []
    m = load_mission("vsb30-v07", ["integrator.method=adaptive"])
    res = size_payload(m, 6.8, 30000.0, record=record)
    res["integrator"] = "adaptive"
    figs = {}
    plots.sizing_figure(res, flights_table(res, record), tmp_path / "s.png", m.name,
                        inspect=lambda n, f: figs.setdefault(n, f))
    ax = figs["s.png"].axes[0]
    vx = [l.get_xdata()[0] for l in ax.get_lines() if len(l.get_xdata()) == 2
          and l.get_xdata()[0] == l.get_xdata()[1]]
    assert any(v == pytest.approx(res["max_payload_kg"]) for v in vx)
    assert any("max payload" in t for t in _texts(figs["s.png"]))
    assert "payload mass [kg]" == ax.get_xlabel() and "Mach" in ax.get_ylabel()

    r = lhvts("size-payload", "vsb30-v07", "--set", "integrator.method=adaptive", "--no-plots",
              "--out", tmp_path / "np")
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "np" / "size_payload.csv").exists()
    assert not (tmp_path / "np" / "size_payload.png").exists()


def test_size_payload_out_on_a_file_exits_2_before_flying(tmp_path):
    f = tmp_path / "afile"
    f.write_text("x")
    r = lhvts("size-payload", "vsb30-v07", "--out", f)
    assert r.returncode == 2
    assert "--out" in r.stderr and "Traceback" not in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


_IMPORTS = r"""
import contextlib, io, sys
import lhvts.cli
with contextlib.redirect_stdout(io.StringIO()):
    rc = lhvts.cli.main(sys.argv[2:] + ["--out", sys.argv[1]])
print(rc, "matplotlib" in sys.modules)
"""


@pytest.mark.parametrize("argv, loaded", [
    (["run", "vsb30-v07", "--no-plots", "--json"], False),
    (["size-payload", "vsb30-v07", "--set", "integrator.method=adaptive", "--no-plots"], False),
    (["run", "vsb30-v07", "--json"], True),          # the control: figures do load it
])
def test_matplotlib_is_imported_only_for_figures(tmp_path, argv, loaded):
    p = subprocess.run([sys.executable, "-c", _IMPORTS, str(tmp_path / "o"), *argv],
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    assert p.stdout.split()[-2:] == ["0", str(loaded)]
