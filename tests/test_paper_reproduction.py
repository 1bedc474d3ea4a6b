"""The built-in VSB-30 missions against the paper's published results (oracle: the paper's
Figs. 4-7 and text, tabulated in docs/model.md). Three parameters of vsb30-v07
were calibrated to apogee, range and re-entry max q (documented in the mission file); the
re-entry Mach, its altitude, the activation window and the sizing are checks, not fits."""

import pytest

from lhvts.reproduction import ROWS, compute, within


@pytest.fixture(scope="module")
def rows():
    return compute()


@pytest.mark.parametrize("i", range(len(ROWS)), ids=[f"{r[0]}: {r[1]}" for r in ROWS])
def test_paper_row(rows, i):
    case, qty, paper, unit, tol, val, ok = rows[i]
    assert within(val, paper, tol), f"{case} {qty}: lhvts {val:.4g} vs paper {paper:g} (tolerance {tol})"


def test_hypersonic_angle_of_attack_at_turn_start_below_8_deg_then_decreasing():
    """Oracle: the paper's Fig. 6b: alpha below 8 deg at the start of the re-entry turn (460 s),
    then decreasing toward 0 (lhvts' alpha is air-relative, positive nose above the velocity)."""
    import numpy as np
    from lhvts.flight import simulate
    tr = simulate("vsb30-hypersonic")
    t = np.asarray(tr["time_s"])
    a = np.asarray(tr["alpha_deg"])
    q = np.asarray(tr["dynamic_pressure_Pa"])
    i460 = int(np.searchsorted(t, 460.0))
    assert 0 < abs(a[i460]) < 8.0
    imax = int(np.argmax(q))
    assert abs(a[imax]) < abs(a[i460])
