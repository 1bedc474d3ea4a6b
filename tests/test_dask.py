"""Monte Carlo through a real Dask distributed scheduler (``lhvts montecarlo --scheduler``).

Truth source: the same study run locally. A scheduler and one worker process are started on
127.0.0.1 as subprocesses (the ``processes`` fixture ends them with the test); the statistics
and the per-flight table through Dask must be bit-identical to the local run with the same
seed.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

from procs import free_port


def lhvts(*argv, cwd, processes):
    """``lhvts ...`` as a subprocess that ends with the test; (returncode, stdout, stderr)."""
    out, err = Path(cwd) / f"lhvts-{len(processes.started)}.out", Path(cwd) / "lhvts.err"
    with open(out, "w") as fo, open(err, "w") as fe:
        proc = processes.spawn([sys.executable, "-m", "lhvts", *argv], cwd=cwd, stdout=fo,
                               stderr=fe)
    rc = proc.wait(timeout=300)
    return rc, out.read_text(), err.read_text()


def test_dask_scheduler_gives_the_local_results(tmp_path, processes):
    import pandas as pd

    with open(tmp_path / "dask.log", "w") as logs:
        sched, address = processes.dask_scheduler(tmp_path, logs)
        worker = processes.dask_worker(address, logs)
        common = ["montecarlo", "vsb30-v07", "-n", "2000", "--seed", "1", "--json", "--no-plots"]
        rc, out, err = lhvts(*common, "--scheduler", address, "--out", "dask", cwd=tmp_path,
                             processes=processes)
        assert rc == 0, err + (tmp_path / "dask.log").read_text()
        rc, out_local, err = lhvts(*common, "--out", "local", cwd=tmp_path, processes=processes)
        assert rc == 0, err
        a, b = json.loads(out), json.loads(out_local)
        ea, eb = a.pop("execution"), b.pop("execution")
        assert ea["scheduler"] == address and eb["scheduler"] is None
        assert ea["chunks"] >= 2                     # chunks of flights per task, not one task
        assert a == b                                # identical statistics
        assert a["runs"] == 2000 and a["failed_runs"] == 0
        assert a["impact_dispersion"]["impacts"] == 2000             # issue 13, both paths
        assert (tmp_path / "dask" / "impacts.geojson").read_bytes() == \
            (tmp_path / "local" / "impacts.geojson").read_bytes()
        ta = pd.read_parquet(tmp_path / "dask" / "flights.parquet")
        tb = pd.read_parquet(tmp_path / "local" / "flights.parquet")
        pd.testing.assert_frame_equal(ta, tb, check_exact=True)   # bit-identical per flight
        processes.stop_all()
    assert worker.poll() is not None and sched.poll() is not None


def test_unreachable_scheduler_is_a_clear_input_error(monkeypatch):
    from lhvts.errors import InputError
    from lhvts.studies import distributed
    from lhvts.studies.montecarlo import run_montecarlo
    monkeypatch.setattr(distributed, "CONNECT_TIMEOUT_S", 2)
    with pytest.raises(InputError, match="--scheduler.*cannot connect"):
        run_montecarlo("vsb30-v07", 10, 1, scheduler=f"tcp://127.0.0.1:{free_port()}",
                       progress=False, method="adaptive")
