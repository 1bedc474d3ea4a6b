"""The optional parts: Parquet files need the ``parquet`` extra (pyarrow), a Dask cluster the
``dask`` extra (dask.distributed); without them lhvts works and says which extra a feature
needs.

Oracle: the missing package is hidden by construction (``sys.modules[name] = None`` in the
child process makes every import of it fail, as when it is not installed); the message must
then name the option, the extra and the pip command, exit 2, before any flight; and the
Monte Carlo table, written as CSV instead, must hold the same flights as the study's own
``--json`` count.
"""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from lhvts.extras import EXTRAS


def lhvts_without(module: str, *argv, cwd):
    code = (f"import sys; sys.modules[{module!r}] = None; from lhvts.cli import main; "
            "raise SystemExit(main(sys.argv[1:]))")
    return subprocess.run([sys.executable, "-c", code, *argv], cwd=cwd, capture_output=True,
                          text=True, timeout=300)


@pytest.mark.parametrize("extra, argv, key", [
    ("parquet", ["run", "vsb30-v07", "--format", "parquet", "--no-plots"], "--format parquet"),
    ("parquet", ["montecarlo", "vsb30-v07", "-n", "4", "--format", "parquet"], "--format parquet"),
    ("dask", ["montecarlo", "vsb30-v07", "-n", "4", "--scheduler", "tcp://127.0.0.1:8786"],
     "--scheduler"),
])
def test_a_feature_whose_extra_is_missing_names_the_extra(tmp_path, extra, argv, key):
    """Exit 2, one line naming the option and `pip install 'lhvts[<extra>]'`, nothing written
    (the check comes before any flight)."""
    r = lhvts_without(EXTRAS[extra][0], *argv, "--out", "out", cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in r.stderr, r.stderr
    assert key in lines[0] and f"pip install 'lhvts[{extra}]'" in lines[0], lines[0]
    assert not any((tmp_path / "out").glob("*.*"))          # no flight, no file


def test_without_pyarrow_the_monte_carlo_table_is_csv(tmp_path):
    """Without the parquet extra and no --format, `lhvts montecarlo` writes flights.csv (one
    row per flight: as many as the JSON's `runs`) and no Parquet file."""
    pd = pytest.importorskip("pandas")
    r = lhvts_without("pyarrow", "montecarlo", "vsb30-v07", "-n", "6", "--seed", "1",
                      "--json", "--no-plots", "--out", "mc", "--set",
                      "integrator.max_time_s=200", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    stats = json.loads(r.stdout)
    table = pd.read_csv(tmp_path / "mc" / "flights.csv")
    assert len(table) == stats["runs"] == 6
    assert list(table["flight"]) == list(range(6))
    assert not (tmp_path / "mc" / "flights.parquet").exists()
