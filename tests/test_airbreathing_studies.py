"""Studies over an air-breathing motor: its quantities (airbreathing.<stage>.*) as a sweep's
columns and as the optimiser's objective and constraints (sizing the fuel for a burn time)."""

from __future__ import annotations

import pytest

from test_airbreathing import A_C, F_ST, RHO, V0, _cruise, _engine


def test_optimiser_sizes_the_fuel_for_a_burn_time():
    """Oracle (closed form): in the held level flight of test_airbreathing the fuel flow is
    constant, m_dot = phi f_st rho V A_c eta, so the smallest load that burns 5 s is 5 m_dot;
    the optimiser minimising the fuel used under burn_time_s >= 5 finds it."""
    from lhvts.studies.optimize import optimize
    m = _cruise(_engine(), cd=0.5 * A_C / 0.125, tmax=12.0)
    path = "stage.vehicle.airbreathing.fuel_mass_kg"
    r = optimize(m, [f"{path}=0.5:3.0"], "min:airbreathing.vehicle.fuel_used_kg",
                 ["airbreathing.vehicle.burn_time_s>=5"])
    flow = 0.8 * F_ST * RHO * V0 * A_C * 0.9
    assert r["feasible"]
    assert r["best"]["parameters"][path] == pytest.approx(5.0 * flow, rel=1e-4)


def test_sweep_columns_equal_single_flights():
    """Oracle: each sweep row's airbreathing.<stage>.* columns equal the single flight with that
    value (the same engine, one flight at a time)."""
    from dataclasses import replace
    from lhvts.flight import simulate
    from lhvts.studies.sweep import sweep
    m = _cruise(_engine(), cd=0.5 * A_C / 0.125, tmax=12.0)
    path = "stage.vehicle.airbreathing.equivalence_ratio"
    r = sweep(m, path, [0.5, 1.0])
    for row, phi in zip(r["results"], (0.5, 1.0)):
        one = simulate(replace(m, stages=(replace(m.stages[0], airbreathing=replace(
            m.stages[0].airbreathing, equivalence_ratio=phi)),))).summary()["airbreathing"]["vehicle"]
        for key in ("burn_time_s", "fuel_used_kg", "delta_v_mps", "burn_end_time_s"):
            assert row[f"airbreathing.vehicle.{key}"] == one[key], key


def test_montecarlo_gives_the_engine_quantities():
    """Oracle: the Monte Carlo's statistics of airbreathing.<stage>.* are those of its own
    per-flight column (mean of the column), and each flight's value equals the single flight
    with that flight's sampled performance_scale."""
    from dataclasses import replace
    import numpy as np
    from lhvts.flight import simulate
    from lhvts.spec import Distribution
    from lhvts.studies.montecarlo import run_montecarlo
    m = _cruise(_engine(), cd=0.5 * A_C / 0.125, tmax=6.0)
    m = replace(m, dispersion=(("stage.vehicle.airbreathing.capture_efficiency_scale",
                                Distribution("normal", sigma=0.05)),))
    r = run_montecarlo(m, 4, seed=2)
    key = "airbreathing.vehicle.fuel_used_kg"
    col = r.column(key)
    assert np.isfinite(col).all()
    assert r.statistics()["quantities"][key]["mean"] == pytest.approx(col.mean(), rel=1e-14)
    s = float(r.X[0, 0])
    ab = replace(m.stages[0].airbreathing, capture_efficiency_scale=s)
    one = simulate(replace(m, stages=(replace(m.stages[0], airbreathing=ab),), dispersion=()))
    assert col[0] == one.summary()["airbreathing"]["vehicle"]["fuel_used_kg"]
