"""Monte Carlo studies (lhvts.studies.dispersion, .montecarlo; `lhvts montecarlo`).

Truth sources: reproducibility is checked against the same study run another way (threads,
chunks, resume), bit for bit; the statistics against a single dispersed parameter whose effect is
linear, with the slope from two nominal flights by finite differences and the chi-square
distribution of the sample variance; sigma = 0 against the nominal single flight of
``lhvts.simulate`` (lhvts.flight) with the same integrator.
"""

from __future__ import annotations

import json
import math
import os
import sys
import tomllib

import numpy as np
import pytest

from lhvts.core import layout as L
from lhvts.errors import InputError
from lhvts.input import builtin_path, mission_from_dict
from lhvts.studies.batch import FLAT, run_batch
from lhvts.studies.dispersion import sample
from lhvts.studies.montecarlo import prepare, run_montecarlo
import clirun

BUILTIN = builtin_path("vsb30-v07")


def vsb30(dispersion=None, **sets):
    """The built-in vsb30-v07 with another [dispersion] table, flown adaptive."""
    raw = tomllib.loads(BUILTIN.read_text(encoding="utf-8"))
    if dispersion is not None:
        raw["dispersion"] = dispersion
    m = mission_from_dict(raw, source=str(BUILTIN))
    return prepare(m, sets, "adaptive")


def cli(*argv, cwd, timeout=300):
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    return clirun.run([sys.executable, "-m", "lhvts", *argv], cwd=cwd, capture_output=True,
                      text=True, timeout=timeout, env=env)


def same(a: np.ndarray, b: np.ndarray) -> bool:
    return a.shape == b.shape and np.array_equal(a, b, equal_nan=True)


def deterministic(stats: dict) -> dict:
    return {k: v for k, v in stats.items() if k != "execution"}


# ---------------------------------------------------------------------------------------------
# Sampling

def test_sample_depends_only_on_seed_and_flight_index():
    m = vsb30()
    whole = sample(m, 40, seed=7)
    part = sample(m, 15, seed=7, start=20)
    assert list(whole) == [p for p, _ in m.dispersion]          # the [dispersion] order
    for p in whole:
        assert same(whole[p][20:35], part[p])
        assert len(np.unique(whole[p])) == 40
    other = sample(m, 40, seed=8)
    assert not any(same(whole[p], other[p]) for p in whole)
    # flight i draws from SeedSequence(seed).spawn(i + 1)[i], one uniform per parameter
    child = np.random.SeedSequence(7).spawn(4)[3]
    u = np.random.default_rng(child).random(len(m.dispersion))
    j, (path, dist) = next((j, pd) for j, pd in enumerate(m.dispersion) if pd[1].kind == "uniform")
    assert whole[path][3] == pytest.approx(dist.low + (dist.high - dist.low) * u[j], rel=1e-15)


def test_distributions_moments_and_bounds():
    from scipy.stats import truncnorm
    from lhvts.studies.dispersion import nominal_values
    nom = nominal_values(vsb30({"launch.elevation_deg": {"sigma": 0.1},
                                "stage.payload.inert_mass_kg": {"sigma": 0.1},
                                "stage.S30.inert_mass_kg": {"sigma": 0.1}}))
    pay = nom["stage.payload.inert_mass_kg"]
    m = vsb30({"launch.elevation_deg": {"sigma": 0.3},
               "stage.payload.inert_mass_kg": {"sigma": 5.0, "low": pay - 5.0, "high": pay + 20.0},
               "stage.payload.aero.cd_scale": {"uniform": [0.9, 1.1]},
               "stage.S31.inert_mass_kg": {"sigma": 2.0, "mean": 385.0},
               "stage.S30.inert_mass_kg": {"sigma": 0.0}})
    n = 20000
    s = sample(m, n, seed=3)
    e = s["launch.elevation_deg"]
    assert abs(e.mean() - nom["launch.elevation_deg"]) < 4 * 0.3 / math.sqrt(n)
    assert abs(e.std(ddof=1) / 0.3 - 1) < 4 / math.sqrt(2 * n)
    u = s["stage.payload.aero.cd_scale"]
    assert 0.9 <= u.min() and u.max() <= 1.1
    assert abs(u.mean() - 1.0) < 4 * 0.2 / math.sqrt(12 * n)
    t = s["stage.payload.inert_mass_kg"]
    assert pay - 5.0 <= t.min() and t.max() <= pay + 20.0
    ref = truncnorm(-1.0, 4.0, loc=pay, scale=5.0)        # N(pay, 5) on [-1, +4] sigma
    assert abs(t.mean() - ref.mean()) < 4 * ref.std() / math.sqrt(n)
    assert abs(t.std(ddof=1) / ref.std() - 1) < 4 / math.sqrt(2 * n)
    assert abs(s["stage.S31.inert_mass_kg"].mean() - 385.0) < 4 * 2.0 / math.sqrt(n)
    # sigma 0: exactly the nominal value
    assert np.all(s["stage.S30.inert_mass_kg"] == nom["stage.S30.inert_mass_kg"])


def test_bad_inputs_are_input_errors():
    m = vsb30()
    with pytest.raises(InputError, match="seed"):
        sample(m, 3, seed=-1)
    with pytest.raises(InputError, match="-n"):
        run_montecarlo(m, 0, seed=1)
    raw = tomllib.loads(BUILTIN.read_text(encoding="utf-8"))
    del raw["dispersion"]
    with pytest.raises(InputError, match="dispersion"):
        prepare(mission_from_dict(raw, source=str(BUILTIN)))


# ---------------------------------------------------------------------------------------------
# Reproducibility

def test_per_flight_results_identical_whatever_threads_and_chunks():
    m = vsb30()
    a = run_montecarlo(m, 400, seed=11, workers=1, chunk=400, progress=False)
    b = run_montecarlo(m, 400, seed=11, workers=2, chunk=37, progress=False)
    assert same(a.status, b.status) and same(a.X, b.X) and same(a.S, b.S)
    assert deterministic(a.statistics()) == deterministic(b.statistics())
    # a longer study starts with the same flights
    c = run_montecarlo(m, 450, seed=11, chunk=150, progress=False)
    assert same(c.S[:400], a.S) and same(c.X[:400], a.X)


def test_resume_reuses_saved_chunks(tmp_path):
    m = vsb30()
    ck = tmp_path / "chunks"
    first = run_montecarlo(m, 300, seed=5, chunk=100, progress=False, checkpoint_dir=ck,
                           keep_checkpoint=True)
    saved = sorted(ck.glob("chunk-*.npz"))
    assert len(saved) == 3
    saved[1].unlink()                                         # an interrupted study
    again = run_montecarlo(m, 400, seed=5, chunk=64, progress=False, checkpoint_dir=ck, resume=True)
    assert again.execution["flights_resumed"] == 200 and again.execution["flights_flown"] == 200
    fresh = run_montecarlo(m, 400, seed=5, progress=False)
    assert same(again.S, fresh.S) and same(again.X, fresh.X) and same(first.S, fresh.S[:300])
    assert not ck.exists()                                    # removed once the study is done
    # another seed never reuses the chunks of this one
    run_montecarlo(m, 100, seed=5, chunk=100, progress=False, checkpoint_dir=ck, keep_checkpoint=True)
    other = run_montecarlo(m, 100, seed=6, progress=False, checkpoint_dir=ck, resume=True)
    assert other.execution["flights_resumed"] == 0


# ---------------------------------------------------------------------------------------------
# Statistics against truth

def test_sigma_zero_flights_equal_the_nominal_single_flight():
    from lhvts.flight import simulate
    m = vsb30({p: {"sigma": 0.0} for p in ("launch.elevation_deg", "stage.S31.motor.thrust_scale",
                                            "stage.payload.inert_mass_kg",
                                            "stage.payload.aero.cd_scale")})
    r = run_montecarlo(m, 64, seed=2, progress=False)
    assert r.ok.all()
    summary = simulate(m, record=False).summary()
    assert summary["cost"]["method"] == "adaptive"

    def get(d, key):
        for part in key.split("."):
            if d is None:
                return None
            d = d.get(part)
        return d

    compared = 0
    for key in FLAT:
        ref = get(summary, key)
        col = r.column(key)
        if ref is None:
            assert np.all(np.isnan(col)), key
        else:
            assert np.all(col == float(ref)), (key, col[:3], ref)
            compared += 1
    assert compared >= 25
    st = r.statistics()
    assert st["apogee_altitude_m"]["std"] == 0.0
    assert st["apogee_altitude_m"]["mean"] == summary["apogee"]["altitude_m"]


def test_range_std_matches_linear_propagation_of_elevation_sigma():
    """One parameter with a linear effect: std(range) = |dR/d elevation| * sigma, within the
    chi-square bound of the sample std of n flights (99.9 %)."""
    from scipy.stats import chi2
    sigma, n = 0.05, 2000
    m = vsb30({"launch.elevation_deg": {"sigma": sigma}})
    r = run_montecarlo(m, n, seed=1, progress=False)
    assert r.ok.all()
    h = 0.05
    e0 = r.nominal_parameters["launch.elevation_deg"]
    fd = run_batch(m, {"launch.elevation_deg": np.array([e0 - h, e0 + h])})
    rng = fd.column("impact.downrange_m")
    slope = (rng[1] - rng[0]) / (2 * h)                     # m per degree
    assert slope < -1000                                      # steeper launch, shorter range
    s = r.column("impact.downrange_m").std(ddof=1)
    expect = abs(slope) * sigma
    lo, hi = (math.sqrt(chi2.ppf(q, n - 1) / (n - 1)) for q in (0.0005, 0.9995))
    assert lo * expect < s < hi * expect, (s, expect, lo, hi)
    # against the sample std of the drawn elevations the linear law is nearly exact
    assert s == pytest.approx(abs(slope) * r.X[:, 0].std(ddof=1), rel=5e-3)
    sens = r.statistics()["sensitivity"]["impact_downrange_m"]
    assert sens["ranking"][0]["parameter"] == "launch.elevation_deg"
    assert sens["ranking"][0]["pearson"] < -0.999 and sens["r_squared"] > 0.998


def test_failed_flights_are_counted_with_their_reason():
    # a payload mass of 400 +- 400 kg: every flight whose payload mass is negative must fail
    # (the mass becomes negative at the S30 jettison), and none may be dropped silently
    m = vsb30({"stage.payload.inert_mass_kg": {"sigma": 400.0}})
    r = run_montecarlo(m, 300, seed=4, progress=False)
    st = r.statistics()
    low = r.X[:, 0] < 0.0
    assert low.any() and st["failed_runs"] == int((~r.ok).sum()) > 0
    assert np.all(~r.ok[low])
    assert st["successful_runs"] + st["failed_runs"] == 300
    assert st["apogee_altitude_m"]["count"] == st["successful_runs"]
    assert len(st["failures"]) == st["failed_runs"] and not st["failures_truncated"]
    for f in st["failures"]:
        assert r.status[f["index"]] != L.ST_OK and f["reason"]
    i = int(np.nonzero(low)[0][0])
    f = next(f for f in st["failures"] if f["index"] == i)
    # a negative mass breaks the mission's rule (> 0): not flown, failed with that reason
    from lhvts.studies.batch import ST_INVALID
    assert r.status[i] == ST_INVALID and "stage.payload.inert_mass_kg: must be > 0" in f["reason"]
    table = r.table()
    assert len(table) == 300 and (table["failure_reason"] != "").sum() == st["failed_runs"]
    assert table.loc[~r.ok, "apogee.altitude_m"].isna().all()


# ---------------------------------------------------------------------------------------------
# The command line

def test_cli_json_identical_with_one_and_two_workers(tmp_path):
    runs = []
    for w in (1, 2):
        p = cli("montecarlo", "vsb30-v07", "-n", "2000", "--seed", "1", "--json", "--workers", str(w),
                "--no-plots", "--out", str(tmp_path / f"w{w}"), cwd=tmp_path)
        assert p.returncode == 0, p.stderr
        assert p.stdout.count("\n") == 1                      # exactly one JSON object
        runs.append(json.loads(p.stdout))
    a, b = runs
    assert deterministic(a) == deterministic(b)
    assert a["execution"]["workers"] == 1 and b["execution"]["workers"] == 2
    for key in ("runs", "seed", "failed_runs", "failures", "method", "sensitivity"):
        assert key in a
    assert a["runs"] == 2000 and a["seed"] == 1 and a["method"] == "adaptive"
    for key in ("apogee_altitude_m", "impact_downrange_m", "max_dynamic_pressure_descent_Pa",
                "max_mach_descent"):
        assert set(a[key]) >= {"mean", "std", "p05", "p50", "p95"}
        assert a[key]["p05"] < a[key]["p50"] < a[key]["p95"]
    assert 240e3 < a["apogee_altitude_m"]["mean"] < 265e3
    assert 0.0 <= a["window_probability"] <= 1.0
    # the files: the per-flight table and statistics.json (the same object)
    import pandas as pd
    t = pd.read_parquet(tmp_path / "w1" / "flights.parquet")
    assert len(t) == 2000 and list(t["flight"]) == list(range(2000))
    assert "launch.elevation_deg" in t and "impact.downrange_m" in t and "status" in t
    assert t["impact.downrange_m"].mean() == pytest.approx(a["impact_downrange_m"]["mean"], rel=1e-12)
    saved = json.loads((tmp_path / "w1" / "statistics.json").read_text())
    assert deterministic(saved) == deterministic(a)
    assert not list((tmp_path / "w1").glob(".*"))             # no temp files or chunks left


def test_cli_readable_table_csv_and_figures(tmp_path):
    p = cli("montecarlo", "vsb30-v07", "-n", "300", "--seed", "2", "--format", "csv",
            "--out", "mc", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert "impact downrange [km]" in p.stdout and "activation window" in p.stdout
    assert "launch.elevation_deg" in p.stdout
    out = tmp_path / "mc"
    assert (out / "flights.csv").is_file() and (out / "statistics.json").is_file()
    for name in ("impact_downrange.png", "apogee.png", "max_q_descent.png", "window.png",
                 "window_duration.png",
                 "sensitivity_scatter.png", "sensitivity.png"):
        assert (out / name).stat().st_size > 10_000, name
    import pandas as pd
    assert len(pd.read_csv(out / "flights.csv")) == 300


def test_cli_mission_without_dispersion_exits_2(tmp_path):
    text = BUILTIN.read_text(encoding="utf-8")
    (tmp_path / "nodisp.toml").write_text(text[:text.index("[dispersion]")], encoding="utf-8")
    p = cli("montecarlo", "nodisp.toml", "-n", "10", "--json", cwd=tmp_path)
    assert p.returncode == 2
    assert "dispersion" in p.stderr and "Traceback" not in p.stderr and p.stdout == ""
    p = cli("montecarlo", "vsb30-v07", "-n", "10", "--seed", "-3", "--json", cwd=tmp_path)
    assert p.returncode == 2 and "seed" in p.stderr


def test_method_option_is_read_when_the_parser_has_it(tmp_path, capsys):
    """`--method rk4|adaptive` (read with getattr: the parser may not have it yet); without it
    the Monte Carlo flies adaptive unless --set integrator.method says otherwise."""
    import argparse
    from lhvts.commands import montecarlo as cmd
    base = dict(mission="vsb30-v07", overrides=[], n=8, seed=1, workers=None, scheduler=None,
                json=True, out=str(tmp_path / "o"), format="csv", no_plots=True, resume=False)
    assert cmd._method(argparse.Namespace(**base)) == "adaptive"
    assert cmd._method(argparse.Namespace(**base, method="rk4")) == "rk4"
    assert cmd._method(argparse.Namespace(**(base | {"overrides": ["integrator.method=rk4"]}))) is None
    assert cmd.main(argparse.Namespace(**base, method="rk4")) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["method"] == "rk4" and out["runs"] == 8
