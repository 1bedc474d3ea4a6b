"""[dispersion.wind]: the random wind-profile error of a Monte Carlo study (studies.winddisp),
and the wind's share in the impact sensitivities.

Oracles: the specified covariance sigma_i sigma_j exp(-|h_i - h_j| / L), written out here from
the formula, against the sample covariance of many drawn profiles (the standard error of a
Gaussian sample covariance, sqrt((C_ii C_jj + C_ij^2) / N), sets the tolerance); the flight of a
drawn error against the same mission with the summed wind table written in the file; the
reproducibility contract (flight i depends only on (seed, i)); zero sigma against the study
without [dispersion.wind], bit for bit; the validator's rules; a variance decomposition (a study
dispersing only the wind gives the wind a share ~ 1, east wind rules downrange and north wind
cross-range for an eastward flight).
"""

import math
import subprocess
import sys
import tomllib

import numpy as np
import pytest

import lhvts
from lhvts.errors import InputError
from lhvts.input import builtin_path, mission_from_dict
from lhvts.studies import winddisp as W

LEVELS = [0.0, 1500.0, 4000.0, 9000.0]
SIGMA = [1.0, 2.0, 3.0, 4.0]
L = 2500.0
WIND = {"altitude_m": LEVELS, "east_mps": [0.3, 0.8, 1.2, 0.5],
        "north_mps": [-0.1, 0.2, 0.4, 0.0]}


def _raw(wind_disp=None, dispersion=None, wind=None):
    raw = tomllib.loads(builtin_path("vsb30-v07").read_text())
    raw.setdefault("integrator", {})["method"] = "adaptive"
    raw["dispersion"] = dict(dispersion or {})
    if wind_disp is not None:
        raw["dispersion"]["wind"] = wind_disp
    if wind is not None:
        raw.setdefault("environment", {})["wind"] = wind
    return raw


def _mission(wind_disp=None, dispersion=None, wind=None, source="wind-disp"):
    return mission_from_dict(_raw(wind_disp, dispersion, wind), source=source)


def _spec(sigma=SIGMA, levels=LEVELS, length=L):
    return {"altitude_m": levels, "sigma_mps": sigma, "correlation_length_m": length}


def test_sample_covariance_matches_the_specified_one():
    """Oracle: C_ij = sigma_i sigma_j exp(-|h_i - h_j| / L) from the formula; east and north
    uncorrelated. N = 40000 profiles (fixed seed); every element within 5 standard errors of a
    Gaussian sample covariance (a false alarm over the 48 elements has probability ~ 3e-5)."""
    m = _mission(_spec())
    n = 40000
    err = W.sample_errors(m, n, seed=11)
    assert err.shape == (n, 2, 4)
    h, s = np.array(LEVELS), np.array(SIGMA)
    C = np.array([[s[i] * s[j] * math.exp(-abs(h[i] - h[j]) / L) for j in range(4)]
                  for i in range(4)])
    se = np.sqrt((np.outer(np.diag(C), np.diag(C)) + C ** 2) / n)
    for c in range(2):
        x = err[:, c, :]
        assert np.all(np.abs(x.mean(axis=0)) < 5 * s / math.sqrt(n))
        assert np.all(np.abs(np.cov(x, rowvar=False) - C) < 5 * se)
    cross = (err[:, 0, :] - err[:, 0, :].mean(0)).T @ (err[:, 1, :] - err[:, 1, :].mean(0)) / (n - 1)
    assert np.all(np.abs(cross) < 5 * np.sqrt(np.outer(np.diag(C), np.diag(C)) / n))
    # the correlation of neighbouring levels is the kernel's, not 0 nor 1
    r01 = np.corrcoef(err[:, 0, 0], err[:, 0, 1])[0, 1]
    assert r01 == pytest.approx(math.exp(-1500.0 / L), abs=0.02)


def test_draws_depend_only_on_seed_and_flight():
    """Oracle: the reproducibility contract: flight i's draws whatever the chunking, and
    unchanged by adding a [dispersion] parameter; another seed draws other profiles."""
    m = _mission(_spec())
    whole = W.sample_errors(m, 10, seed=5)
    parts = np.concatenate([W.sample_errors(m, 3, 5, start=0), W.sample_errors(m, 7, 5, start=3)])
    assert np.array_equal(whole, parts)
    more = _mission(_spec(), {"launch.elevation_deg": {"sigma": 0.3}})
    assert np.array_equal(W.sample_errors(more, 10, seed=5), whole)
    assert not np.allclose(W.sample_errors(m, 10, seed=6), whole)


def test_a_drawn_error_flies_as_the_summed_table_written_in_the_file():
    """Oracle: the mission with environment.wind = its profile + the error at the same levels,
    validated and flown as a file would be (bit for bit)."""
    m = _mission(_spec(sigma=[0.1, 0.1, 0.2, 0.2]), wind=WIND)
    err = W.sample_errors(m, 2, seed=3)
    r = lhvts.montecarlo(m, n=2, seed=3)
    for i in range(2):
        written = {"altitude_m": LEVELS,
                   "east_mps": [a + float(b) for a, b in zip(WIND["east_mps"], err[i, 0])],
                   "north_mps": [a + float(b) for a, b in zip(WIND["north_mps"], err[i, 1])]}
        raw = _raw(wind=written)
        del raw["dispersion"]
        s = lhvts.simulate(mission_from_dict(raw, source="written"), record=False).summary()
        assert r.column("impact.latitude_deg")[i] == s["impact"]["latitude_deg"]
        assert r.column("impact.longitude_deg")[i] == s["impact"]["longitude_deg"]


def test_without_a_wind_profile_the_error_is_the_wind():
    """Oracle: the definition (still air dispersed): the flown table is the error itself."""
    m = _mission(_spec())
    assert m.environment.wind is None
    err = W.sample_errors(m, 1, seed=2)[0]
    env = W.with_wind_error(m, err).environment
    assert np.array_equal(env.wind.grid[0], LEVELS) and np.array_equal(env.wind.values, err[0])
    assert np.array_equal(env.wind_north.values, err[1])


def test_zero_sigma_flies_the_undispersed_study_bit_for_bit():
    """Oracle: the same study without [dispersion.wind] (every summary value identical)."""
    disp = {"launch.elevation_deg": {"sigma": 0.3}}
    a = lhvts.montecarlo(_mission(None, disp, WIND), n=4, seed=9)
    b = lhvts.montecarlo(_mission(_spec(sigma=[0.0] * 4), disp, WIND), n=4, seed=9)
    assert np.array_equal(a.S, b.S, equal_nan=True) and np.array_equal(a.X, b.X)
    assert b.statistics()["wind_dispersion"] is None


@pytest.mark.parametrize("spec, key, text", [
    (_spec(sigma=[1.0, 2.0]), "dispersion.wind.sigma_mps", "one sigma per altitude"),
    (_spec(levels=[0.0, 3000.0, 2000.0, 9000.0]), "dispersion.wind.altitude_m", "increase strictly"),
    (_spec(levels=[0.0, 0.0, 4000.0, 9000.0]), "dispersion.wind.altitude_m", "increase strictly"),
    (_spec(sigma=[1.0, -2.0, 3.0, 4.0]), "dispersion.wind.sigma_mps", ">= 0"),
    (_spec(length=0.0), "dispersion.wind.correlation_length_m", "> 0"),
    (_spec(length=-5.0), "dispersion.wind.correlation_length_m", "> 0"),
    ({**_spec(), "sigma": 1.0}, "dispersion.wind.sigma", "unknown key"),
    ({"altitude_m": LEVELS, "sigma_mps": SIGMA}, "dispersion.wind.correlation_length_m", "missing"),
])
def test_bad_wind_dispersion_is_refused(spec, key, text):
    """Oracle: the rules of io.winddisp (one message naming the key)."""
    with pytest.raises(InputError) as exc:
        _mission(spec)
    assert exc.value.key == key and text in exc.value.reason


def test_bad_wind_dispersion_exits_2_with_one_message(tmp_path):
    """Oracle: the CLI's contract for bad input: exit code 2, no traceback, the key named."""
    text = builtin_path("vsb30-v07").read_text() + (
        "\n[dispersion.wind]\naltitude_m = [0, 1000]\nsigma_mps = [1]\ncorrelation_length_m = 500\n")
    f = tmp_path / "bad.toml"
    f.write_text(text)
    p = subprocess.run([sys.executable, "-m", "lhvts", "montecarlo", str(f), "-n", "2", "--json"],
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 2, p.stderr
    assert "Traceback" not in p.stderr and "dispersion.wind.sigma_mps" in p.stderr


def test_only_the_wind_dispersed_takes_the_whole_variance():
    """Oracle: a variance decomposition. With the wind error the only random input (small, so
    that the impact is linear in it) the linear model explains the impact (R^2 ~ 1) and the two
    wind groups' shares sum to it; for an eastward flight the east wind rules the downrange and
    the north wind the cross-range."""
    m = _mission(_spec(sigma=[0.05, 0.05, 0.05, 0.05]), wind=WIND)
    r = lhvts.montecarlo(m, n=60, seed=4)
    assert r.ok.all()
    sens = r.sensitivity()
    for out in ("impact_downrange_m", "impact_crossrange_m"):
        s = sens[out]
        assert s["r_squared"] > 0.99
        assert s["shares"]["wind.east"] + s["shares"]["wind.north"] == pytest.approx(
            s["r_squared"], abs=0.05)
    assert sens["impact_downrange_m"]["shares"]["wind.east"] > 0.9
    assert sens["impact_crossrange_m"]["shares"]["wind.north"] > 0.9
    # the report names the wind's share
    from lhvts.commands.montecarlo import report
    text = report(r.statistics())
    assert "wind profile error (east)" in text and "impact crossrange" in text


def test_wind_share_is_small_next_to_a_large_elevation_dispersion():
    """Oracle: the variance decomposition the other way: a 0.3 deg elevation sigma against a
    1 cm/s wind error; the elevation's share dominates the downrange."""
    m = _mission(_spec(sigma=[0.01] * 4), {"launch.elevation_deg": {"sigma": 0.3}}, WIND)
    r = lhvts.montecarlo(m, n=60, seed=8)
    sh = r.sensitivity()["impact_downrange_m"]["shares"]
    assert sh["launch.elevation_deg"] > 0.8
    assert sh["wind.east"] + sh["wind.north"] < 0.2
