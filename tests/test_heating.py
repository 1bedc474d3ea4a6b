"""Heating and flow quantities on the flight (issue 14 item 4): stagnation-point heat flux
(Sutton-Graves, cold wall), heat load, radiative-equilibrium wall temperature, total enthalpy,
unit Reynolds number, q alpha; their summary figures and window extremes; the inputs.

Oracles, per test (named in each docstring): hand-computed Sutton-Graves values; an independent
published correlation (Detra, Kemp & Riddell 1957); the trapezoid integral of a 0.01 s RK4
history; the defining equation sigma eps T^4 = q at every sample; the viscosity table of the
U.S. Standard Atmosphere 1976; the maximum of a dense history; the no-feedback property (a
quadrature must not change the trajectory, bit for bit).
"""

from __future__ import annotations

import dataclasses
import json
import math
import sys

import numpy as np
import pytest

import lhvts
from helpers import vsb30
from lhvts.core import heating as H
from lhvts.errors import InputError
from lhvts.input import BUILTIN_DIR, load_mission, mission_from_dict
import clirun

RN = 0.05
EPS = 0.8


def _with_nose(m, rn=RN, eps=EPS, k=None):
    """Mission m with the topmost stage's nose radius, emissivity (and Sutton-Graves k)."""
    top = m.stages[-1]
    aero = dataclasses.replace(top.aero, nose_radius_m=rn, emissivity=eps, sutton_graves_k=k)
    return dataclasses.replace(m, stages=m.stages[:-1] + (dataclasses.replace(top, aero=aero),))


def _without_nose(m):
    return _with_nose(m, None, None, None)


@pytest.fixture(scope="module")
def dense():
    """vsb30 (RK4 0.01 s) with a nose radius, sampled every 0.01 s."""
    return lhvts.simulate(_with_nose(vsb30(output_step=0.01)))


# ---------------------------------------------------------------------------------------------
# Sutton-Graves

# (rho kg/m^3, V m/s, R_n m, q W/m^2) computed by hand: q = 1.7415e-4 * sqrt(rho / R_n) * V^3
#   sqrt(1.225 / 1)     = 1.1067972,  * 1e9        * 1.7415e-4 = 192 748.73
#   sqrt(0.004 / 0.25)  = 0.12649111, * 8e9        * 1.7415e-4 = 176 227.41
#   sqrt(1e-4 / 0.5)    = 0.01414214, * 3.43e11    * 1.7415e-4 = 844 758.55
HAND = [(1.225, 1000.0, 1.0, 192748.73), (4.0e-3, 2000.0, 0.25, 176227.41),
        (1.0e-4, 7000.0, 0.5, 844758.55)]


@pytest.mark.parametrize("rho, v, rn, q", HAND)
def test_sutton_graves_matches_hand_computed_values(rho, v, rn, q):
    """Oracle: hand-computed values of k sqrt(rho/R_n) V^3 at tabulated points (to the 8
    digits written)."""
    assert H.SUTTON_GRAVES_K_EARTH == 1.7415e-4
    got = H.sutton_graves.py_func(H.SUTTON_GRAVES_K_EARTH, rho, rn, v)
    assert got == pytest.approx(q, rel=5e-8)


def test_sutton_graves_agrees_with_the_detra_kemp_riddell_correlation():
    """Oracle: an independent published correlation, Detra, Kemp & Riddell (1957), Jet
    Propulsion 27(12), 1256: q = 11030 W/cm^2 / sqrt(R_n [m]) sqrt(rho / rho_SL) (V / V_c)^3.15,
    rho_SL = 1.225 kg/m^3, V_c = 7924.8 m/s (26 000 ft/s). The two correlations were fitted to
    different data; over 2-8 km/s they agree within 15 % (the ratio is 0.87 at V_c and ~1.0 near
    3 km/s), which is the tolerance."""
    for v in (2000.0, 3000.0, 5000.0, 7924.8):
        for rho, rn in ((1e-2, 0.05), (1e-4, 0.5), (3e-1, 1.0)):
            sg = H.sutton_graves.py_func(H.SUTTON_GRAVES_K_EARTH, rho, rn, v)
            dkr = 11030e4 / math.sqrt(rn) * math.sqrt(rho / 1.225) * (v / 7924.8) ** 3.15
            assert 0.85 < sg / dkr < 1.15, (v, rho, rn, sg / dkr)


def test_heat_flux_column_is_the_formula_on_the_flights_own_density_and_air_speed(dense):
    """Oracle: re-derivation, q = k sqrt(rho/R_n) V^3 from the history's density and air speed
    columns at every sample."""
    q = np.asarray(dense["heat_flux_Wpm2"])
    ref = H.SUTTON_GRAVES_K_EARTH * np.sqrt(np.asarray(dense["density_kgpm3"]) / RN) * \
        np.asarray(dense["speed_air_mps"]) ** 3
    assert np.isfinite(q).all()
    np.testing.assert_allclose(q, ref, rtol=1e-13, atol=1e-9)


def test_a_given_sutton_graves_constant_scales_the_heat_flux():
    """Oracle: q is linear in k (k = 2 x the default doubles q and the load at every sample)."""
    m = vsb30(method="adaptive", output_step=1.0)
    a = lhvts.simulate(_with_nose(m))
    b = lhvts.simulate(_with_nose(m, k=2 * H.SUTTON_GRAVES_K_EARTH))
    np.testing.assert_allclose(b["heat_flux_Wpm2"], 2 * np.asarray(a["heat_flux_Wpm2"]), rtol=1e-14)
    assert b.summary()["heat_load_Jpm2"] == pytest.approx(2 * a.summary()["heat_load_Jpm2"], rel=1e-14)


# ---------------------------------------------------------------------------------------------
# Heat load: integrated with the flight

def test_heat_load_equals_the_trapezoid_of_a_001_s_rk4_history(dense):
    """Oracle: the trapezoid integral of the 0.01 s RK4 history of the heat flux, to 1e-5
    relative (the quadrature state integrates the same flux with the RK4 steps themselves)."""
    t = np.asarray(dense["time_s"])
    q = np.asarray(dense["heat_flux_Wpm2"])
    trap = float(np.sum(0.5 * (q[1:] + q[:-1]) * np.diff(t)))
    s = dense.summary()
    assert s["heat_load_Jpm2"] == pytest.approx(trap, rel=1e-5)
    assert dense["heat_load_Jpm2"][-1] == s["heat_load_Jpm2"]
    assert np.all(np.diff(dense["heat_load_Jpm2"]) >= 0.0)          # q >= 0: never decreases


def test_heat_load_does_not_depend_on_the_output_grid():
    """Oracle: a located quantity is never read from samples: the same flight on a 0.01 s and a
    1 s output grid gives the same heat load and max heat flux, bit for bit."""
    a = lhvts.simulate(_with_nose(vsb30(output_step=0.01)), record=True).summary()
    b = lhvts.simulate(_with_nose(vsb30(output_step=1.0)), record=False).summary()
    assert a["heat_load_Jpm2"] == b["heat_load_Jpm2"]
    assert a["max_heat_flux"] == b["max_heat_flux"]


# ---------------------------------------------------------------------------------------------
# Located max heat flux

def test_located_max_heat_flux_bounds_coarse_samples_and_matches_a_dense_history(dense):
    """Oracle: the maximum of a dense (0.01 s) history: the located max is >= every sample of a
    1 s history and of the dense one, and the dense history's max is within 1e-6 of it (the
    flux is flat at its max), at a time within one dense sample."""
    s = dense.summary()["max_heat_flux"]
    coarse = lhvts.simulate(_with_nose(vsb30(output_step=1.0)))
    assert coarse.summary()["max_heat_flux"] == s
    assert s["value_Wpm2"] >= np.nanmax(coarse["heat_flux_Wpm2"])
    q = np.asarray(dense["heat_flux_Wpm2"])
    assert s["value_Wpm2"] >= q.max()
    assert q.max() == pytest.approx(s["value_Wpm2"], rel=1e-6)
    i = int(np.argmax(q))
    assert abs(dense["time_s"][i] - s["time_s"]) <= 0.01
    assert abs(dense["altitude_m"][i] - s["altitude_m"]) < 20.0


def test_located_max_heat_flux_adaptive_matches_rk4():
    """Oracle: two integrators, one quantity: the adaptive flight's located max heat flux and
    heat load agree with the RK4 0.01 s flight's to 1e-4."""
    a = lhvts.simulate(_with_nose(vsb30(method="adaptive")), record=False).summary()
    r = lhvts.simulate(_with_nose(vsb30()), record=False).summary()
    assert a["max_heat_flux"]["value_Wpm2"] == pytest.approx(r["max_heat_flux"]["value_Wpm2"], rel=1e-4)
    assert a["max_heat_flux"]["time_s"] == pytest.approx(r["max_heat_flux"]["time_s"], abs=0.01)
    assert a["heat_load_Jpm2"] == pytest.approx(r["heat_load_Jpm2"], rel=1e-4)


# ---------------------------------------------------------------------------------------------
# Wall temperature, enthalpy, Reynolds, q alpha

def test_radiative_equilibrium_holds_at_every_sample(dense):
    """Oracle: the defining equation sigma eps T_w^4 = q at every sample (sigma CODATA 2018),
    and the summary's peak wall temperature is that of the max heat flux."""
    assert H.STEFAN_BOLTZMANN == 5.670374419e-8
    tw = np.asarray(dense["wall_temperature_K"])
    q = np.asarray(dense["heat_flux_Wpm2"])
    np.testing.assert_allclose(5.670374419e-8 * EPS * tw ** 4, q, rtol=1e-12, atol=1e-12)
    s = dense.summary()
    peak = s["max_wall_temperature"]
    assert 5.670374419e-8 * EPS * peak["value_K"] ** 4 == pytest.approx(s["max_heat_flux"]["value_Wpm2"], rel=1e-13)
    assert peak["time_s"] == s["max_heat_flux"]["time_s"]
    assert peak["value_K"] >= np.nanmax(tw)


def test_sutherland_viscosity_matches_the_us1976_table():
    """Oracle: U.S. Standard Atmosphere 1976 (NOAA-S/T 76-1562), Table I: dynamic viscosity
    1.7894e-5 kg/(m s) at sea level (288.15 K) and 1.4216e-5 in the isothermal layer (216.65 K),
    to the half unit of the printed last digit."""
    assert H.sutherland_viscosity.py_func(288.15) == pytest.approx(1.7894e-5, abs=0.00005e-5)
    assert H.sutherland_viscosity.py_func(216.65) == pytest.approx(1.4216e-5, abs=0.00005e-5)


def test_reynolds_enthalpy_and_q_alpha_columns(dense):
    """Oracle: re-derivation from the flight's own columns: Re = rho V / mu(T) (Sutherland),
    h0 = cp T + V^2/2 with cp = gamma R / (gamma - 1) of the atmosphere's air (1004.7 J/(kg K)),
    q alpha = q * alpha."""
    rho, v, temp = (np.asarray(dense[k]) for k in ("density_kgpm3", "speed_air_mps", "temperature_K"))
    mu = 1.458e-6 * temp ** 1.5 / (temp + 110.4)
    np.testing.assert_allclose(dense["unit_reynolds_per_m"], rho * v / mu, rtol=1e-13)
    assert H.CP_AIR_J_PER_KG_K == pytest.approx(1004.7, abs=0.05)
    np.testing.assert_allclose(dense["total_enthalpy_Jpkg"],
                               H.CP_AIR_J_PER_KG_K * temp + 0.5 * v * v, rtol=1e-14)
    qa = np.asarray(dense["dynamic_pressure_Pa"]) * np.asarray(dense["alpha_deg"])
    np.testing.assert_allclose(dense["q_alpha_Pa_deg"], qa, rtol=1e-14, equal_nan=True)


# ---------------------------------------------------------------------------------------------
# The activation window

def test_window_extremes_bracket_every_sample_inside_the_window():
    """Oracle: the window's definition (the samples of a dense history inside the located window
    [time_start_s, time_end_s]) and the extremes' meaning: every such sample lies within the
    window's min and max of heat flux, q alpha and Reynolds number; the window's max heat flux
    does not exceed the flight's."""
    tr = lhvts.simulate("vsb30-hypersonic", overrides={"integrator.output_step_s": 0.01})
    s = tr.summary()
    w = s["window"]["descent"]
    t = np.asarray(tr["time_s"])
    inside = (t > w["time_start_s"]) & (t < w["time_end_s"])
    assert inside.sum() > 100
    for col, lo, hi in (("heat_flux_Wpm2", "heat_flux_min_Wpm2", "heat_flux_max_Wpm2"),
                        ("q_alpha_Pa_deg", "q_alpha_min_Pa_deg", "q_alpha_max_Pa_deg"),
                        ("unit_reynolds_per_m", "unit_reynolds_min_per_m", "unit_reynolds_max_per_m")):
        x = np.asarray(tr[col])[inside]
        assert w[lo] <= x.min() and x.max() <= w[hi], col
        # attained: the nearest samples are within one 0.01 s sample (q alpha: 0.2 %) of them
        assert x.min() == pytest.approx(w[lo], rel=5e-3) and x.max() == pytest.approx(w[hi], rel=5e-3)
    assert w["heat_flux_max_Wpm2"] <= s["max_heat_flux"]["value_Wpm2"]


# ---------------------------------------------------------------------------------------------
# No feedback, no nose radius

@pytest.mark.parametrize("method", ["rk4", "adaptive"])
def test_heating_changes_no_existing_number(method):
    """Oracle: a quadrature has no feedback on the trajectory: with and without a nose radius
    every other history column and every other summary value are identical, bit for bit (the
    heat load is outside the adaptive error norm)."""
    m = vsb30(method=method, output_step=0.5)
    a = lhvts.simulate(_without_nose(m))
    b = lhvts.simulate(_with_nose(m))
    new = {"heat_flux_Wpm2", "heat_load_Jpm2", "wall_temperature_K"}
    for col in a.columns:
        if col not in new:
            assert np.array_equal(np.asarray(a[col]), np.asarray(b[col]), equal_nan=True) \
                if a[col].dtype != object else list(a[col]) == list(b[col]), col
    sa, sb = a.summary(), b.summary()
    for key in ("max_heat_flux", "heat_load_Jpm2", "max_wall_temperature", "cost"):
        sa.pop(key), sb.pop(key)
    assert json.dumps(sa) == json.dumps(sb)


def test_without_a_nose_radius_heating_is_nan_and_null():
    """Oracle: definition (a quantity that does not occur is null, never 0): no nose radius ->
    NaN heat flux, heat load and wall temperature columns, null summary values; the flow
    quantities (Reynolds, enthalpy, q alpha) are still given."""
    tr = lhvts.simulate(_without_nose(vsb30(method="adaptive", output_step=1.0)))
    for col in ("heat_flux_Wpm2", "heat_load_Jpm2", "wall_temperature_K"):
        assert np.isnan(tr[col]).all(), col
    s = tr.summary()
    assert s["max_heat_flux"] == {"value_Wpm2": None, "time_s": None, "altitude_m": None}
    assert s["heat_load_Jpm2"] is None and s["max_wall_temperature"]["value_K"] is None
    assert np.isfinite(tr["unit_reynolds_per_m"]).all() and np.isfinite(tr["total_enthalpy_Jpkg"]).all()


def test_no_emissivity_gives_heat_flux_but_no_wall_temperature():
    """Oracle: definition: the wall temperature needs an emissivity; the heat flux does not."""
    tr = lhvts.simulate(_with_nose(vsb30(method="adaptive", output_step=1.0), eps=None))
    assert np.isnan(tr["wall_temperature_K"]).all()
    assert np.isfinite(tr["heat_flux_Wpm2"]).all()
    assert tr.summary()["max_wall_temperature"]["value_K"] is None


def test_heat_flux_is_continuous_at_jettison(dense):
    """Oracle: stages leave from the bottom, so the nose (the last stage) is the same before and
    after a jettison: the two samples at the S30 jettison instant (59 s) have the same heat flux."""
    t = np.asarray(dense["time_s"])
    at = np.nonzero(np.abs(t - 59.0) < 1e-9)[0]
    assert len(at) >= 2
    q = np.asarray(dense["heat_flux_Wpm2"])[at]
    assert q[0] > 0 and np.all(q == q[0])


# ---------------------------------------------------------------------------------------------
# Inputs

def _raw(**aero):
    top = {"reference_area_m2": 0.02, "cd": {"mach": [0], "value": [0.3]}, **aero}
    return {"stage": [{"name": "booster", "inert_mass_kg": 100.0,
                       "motor": {"thrust": {"time_s": [0, 0.1, 5.0, 5.1],
                                            "thrust_N": [0, 20000, 20000, 0]},
                                 "propellant_mass_kg": 40.0},
                       "aero": {"reference_area_m2": 0.05,
                                "cd": {"mach": [0, 1, 3], "value": [0.4, 0.7, 0.4]}}},
                      {"name": "payload", "inert_mass_kg": 20.0, "aero": top}]}


@pytest.mark.parametrize("aero, key, text", [
    ({"nose_radius_m": -0.1}, "stage.payload.aero.nose_radius_m", "> 0"),
    ({"nose_radius_m": 0.1, "emissivity": 1.5}, "stage.payload.aero.emissivity", "<= 1"),
    ({"nose_radius_m": 0.1, "emissivity": 0.0}, "stage.payload.aero.emissivity", "> 0"),
    ({"emissivity": 0.8}, "stage.payload.aero.emissivity", "nose_radius_m"),
    ({"sutton_graves_k": 1e-4}, "stage.payload.aero.sutton_graves_k", "nose_radius_m"),
    ({"nose_radius_m": 0.1, "sutton_graves_k": -1.0}, "stage.payload.aero.sutton_graves_k", "> 0"),
])
def test_bad_heating_keys_name_the_key(aero, key, text):
    """Oracle: the input rules (docs/mission-reference.md): ranges and the nose-radius selector."""
    with pytest.raises(InputError) as e:
        mission_from_dict(_raw(**aero))
    assert key in str(e.value) and text in str(e.value)


def test_nose_radius_only_on_the_topmost_stage():
    """Oracle: the input rule: a nose radius below the topmost stage is refused, naming it (the
    file and the Python API alike)."""
    raw = _raw()
    raw["stage"][0]["aero"]["nose_radius_m"] = 0.1
    with pytest.raises(InputError, match=r"stage\.booster\.aero\.nose_radius_m.*topmost"):
        mission_from_dict(raw)
    m = vsb30()
    aero = dataclasses.replace(m.stages[0].aero, nose_radius_m=0.1)
    bad = dataclasses.replace(m, stages=(dataclasses.replace(m.stages[0], aero=aero),) + m.stages[1:])
    with pytest.raises(InputError, match=r"stage\.S31\.aero\.nose_radius_m"):
        lhvts.simulate(bad)


def test_bad_nose_radius_in_a_file_exits_2_with_one_message(tmp_path):
    """Oracle: the CLI contract: bad input is exit code 2 with one line naming file and key."""
    src = (BUILTIN_DIR / "vsb30-v07.toml").read_text()
    f = tmp_path / "bad_nose.toml"
    f.write_text(src.replace("nose_radius_m = 0.05", "nose_radius_m = -0.05"))
    p = clirun.run([sys.executable, "-m", "lhvts", "run", str(f), "--no-plots",
                    "--out", str(tmp_path / "o")], capture_output=True, text=True, timeout=300)
    assert p.returncode == 2
    err = p.stderr.strip()
    assert "bad_nose.toml" in err and "stage.payload.aero.nose_radius_m" in err
    assert "Traceback" not in err and len(err.splitlines()) == 1


def test_heating_parameters_are_study_paths():
    """Oracle: parameter paths of the mission format: a nose radius, emissivity and k are
    reachable by --set and dispersions (heat flux scales as R_n^-1/2)."""
    base = lhvts.simulate("vsb30-v07", overrides={"integrator.method": "adaptive"}, record=False).summary()
    four = lhvts.simulate("vsb30-v07", overrides={"integrator.method": "adaptive",
                                                  "stage.payload.aero.nose_radius_m": 0.2},
                          record=False).summary()
    assert four["max_heat_flux"]["value_Wpm2"] == pytest.approx(
        base["max_heat_flux"]["value_Wpm2"] / 2, rel=1e-12)
    assert four["apogee"] == base["apogee"]
    k2 = lhvts.simulate("vsb30-v07", overrides={"integrator.method": "adaptive",
                                                "stage.payload.aero.sutton_graves_k": 3.483e-4},
                        record=False).summary()
    assert k2["heat_load_Jpm2"] == pytest.approx(2 * base["heat_load_Jpm2"], rel=1e-12)


# ---------------------------------------------------------------------------------------------
# Studies and figures

def test_monte_carlo_reports_heating_statistics():
    """Oracle: the summary keys flow into the Monte Carlo statistics: the heating quantities have
    statistics over the successful flights, and each flight's value is its own summary's."""
    from lhvts.studies.montecarlo import run_montecarlo
    r = run_montecarlo("vsb30-hypersonic", n=6, seed=3, progress=False)
    st = r.statistics()["quantities"]
    for key in ("max_heat_flux.value_Wpm2", "heat_load_Jpm2", "max_wall_temperature.value_K",
                "window.descent.heat_flux_max_Wpm2"):
        assert st[key]["mean"] is not None and st[key]["mean"] > 0, key
    col = r.column("max_heat_flux.value_Wpm2")
    assert np.isfinite(col[r.ok]).all() and col[r.ok].std() > 0


def tr_integrator(m):
    return dataclasses.replace(m.integrator, method="adaptive")


def test_heating_figure_written_with_a_nose_radius_only(tmp_path):
    """Oracle: the figure rule: `heating_time.png` is written when the topmost stage has a nose
    radius (heat flux and load, window shaded), and not without one."""
    from lhvts import plots
    m = load_mission("vsb30-hypersonic")
    tr = lhvts.simulate(dataclasses.replace(m, integrator=tr_integrator(m)))
    seen = {}
    paths = plots.figures([tr], tmp_path / "a", window=m.window, missions=[m],
                          inspect=lambda n, f: seen.setdefault(n, f))
    assert "heating_time.png" in {p.name for p in paths}
    ax = seen["heating_time.png"].axes[0]
    assert any("activation window" in t.get_text() for t in ax.get_legend().get_texts())
    m0 = _without_nose(m)
    t0 = lhvts.simulate(dataclasses.replace(m0, integrator=tr_integrator(m0)))
    paths = plots.figures([t0], tmp_path / "b", window=m0.window, missions=[m0])
    assert "heating_time.png" not in {p.name for p in paths}


def test_run_table_shows_the_max_heat_flux_only_with_a_nose_radius():
    """Oracle: the summary table's rule (a quantity that does not apply has no row): the max
    heat flux row, with heat load and wall temperature, appears when the summary has one."""
    from lhvts.io.output import summary_table
    m = vsb30(method="adaptive", output_step=1.0)
    on = lhvts.simulate(_with_nose(m), record=False).summary()
    text = summary_table(on)
    row = [line for line in text.splitlines() if "max heat flux" in line]
    assert len(row) == 1 and "kW/m2" in row[0] and "MJ/m2" in row[0] and " K" in row[0]
    assert f"{on['max_heat_flux']['value_Wpm2'] / 1e3:.1f}" in row[0]
    assert "max heat flux" not in summary_table(lhvts.simulate(_without_nose(m), record=False).summary())
