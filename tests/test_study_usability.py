"""What a new user meets first when running studies: a plain script without a main guard, and
a ``[dispersion]`` entry naming something that cannot be dispersed.

Oracles: counting the script's own output lines (it prints one line each time it runs: once is
the truth, whatever the worker processes do), and the mission file itself (the keys it writes
are the paths a dispersion may name; a path in another section is not a suggestion for it).
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from lhvts import _aot
from lhvts.input import builtin_path

SRC = str(Path(__file__).resolve().parents[1] / "src")


def run_script(tmp_path: Path, body: str, **env) -> subprocess.CompletedProcess:
    script = tmp_path / "study.py"
    script.write_text(textwrap.dedent(body))
    e = dict(os.environ, **env)
    import lhvts
    e["PYTHONPATH"] = os.pathsep.join([str(Path(lhvts.__file__).parents[1]),
                                       e.get("PYTHONPATH", "")])
    return subprocess.run([sys.executable, str(script)], cwd=tmp_path, capture_output=True,
                          text=True, timeout=300, env=e)


def test_worker_processes_do_not_run_an_unguarded_script_again(tmp_path):
    """Oracle: the script prints 'script ran' once per execution; its body (no main guard)
    starts two of the studies' worker processes and has them answer. Without the fix each
    spawned worker re-imports the script as its main module (three lines, or a worker that
    dies starting its own pool)."""
    r = run_script(tmp_path, """
        import os
        from lhvts.studies import aotpool
        print("script ran", flush=True)
        pool = aotpool._get_pool(2)
        pids = {f.result() for f in [pool.submit(os.getpid) for _ in range(8)]}
        print("workers", len(pids), os.getpid() not in pids, flush=True)
        aotpool.shutdown()
    """)
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert lines.count("script ran") == 1, r.stdout
    assert lines[-1].startswith("workers ") and lines[-1].endswith(" True"), r.stdout


def test_an_unguarded_sweep_on_the_ahead_of_time_workers_runs_once(tmp_path):
    """Oracle: as above, one 'script ran' line per execution, for a real lhvts.sweep flown by
    the ahead-of-time kernel in worker processes (LHVTS_BATCH_KERNEL=aot); and the sweep's
    eight flights are all there."""
    if _aot.aot_fly() is None:
        pytest.skip("no ahead-of-time kernel in this install: the studies use no worker process")
    r = run_script(tmp_path, """
        import lhvts
        print("script ran", flush=True)
        sw = lhvts.sweep("vsb30-v07", "launch.elevation_deg",
                         [84.0, 84.5, 85.0, 85.5, 86.0, 86.5, 87.0, 87.5],
                         overrides={"integrator.method": "adaptive",
                                    "integrator.max_time_s": 200})
        print("rows", len(sw.to_pandas()), flush=True)
    """, LHVTS_BATCH_KERNEL="aot")
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert lines.count("script ran") == 1 and lines.count("rows 8") == 1, r.stdout


def _wind_mission(tmp_path: Path, dispersed: str) -> Path:
    text = Path(builtin_path("vsb30-v07")).read_text()
    text = text.replace('atmosphere = "us1962"', 'atmosphere = "us1962"\nwind = { altitude_m = '
                        '[0.0, 10000.0], east_mps = [4.0, 6.0], north_mps = [1.0, 2.0] }', 1)
    head, sep, _ = text.partition("[dispersion]")
    assert sep, "the built-in mission has a [dispersion] table"
    path = tmp_path / "windy.toml"
    path.write_text(head + sep + f'\n"{dispersed}" = {{ sigma = 0.3 }}\n')
    return path


def lhvts_cli(*argv, cwd):
    return subprocess.run([sys.executable, "-m", "lhvts", *argv], cwd=cwd, capture_output=True,
                          text=True, timeout=300)


def test_dispersing_the_wind_says_what_can_be_dispersed_and_suggests_nothing_unrelated(tmp_path):
    """Oracle: the mission file. The wind is a table, so `environment.wind.east_mps` has no
    parameter path: exit 2, one message naming the file and the dispersion key, saying the wind
    table is the reason and listing what can be dispersed (the [launch] keys the file writes are
    among them); no 'did you mean' pointing into another section (it used to suggest
    'event.3.delay_s')."""
    mission = _wind_mission(tmp_path, "environment.wind.east_mps")
    r = lhvts_cli("montecarlo", str(mission), "-n", "4", "--seed", "1", "--no-plots",
                  "--out", "mc", cwd=tmp_path)
    assert r.returncode == 2 and r.stdout == ""
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in r.stderr, r.stderr
    msg = lines[0]
    assert str(mission) in msg and 'dispersion."environment.wind.east_mps"' in msg
    assert "'environment.wind' is a table" in msg
    assert "what can be dispersed" in msg
    for key in ("altitude_m", "elevation_deg", "rail_length_m"):     # [launch] in the file
        assert key in msg.split("launch.{", 1)[1].split("}", 1)[0]
    assert "did you mean" not in msg and "event.3.delay_s?" not in msg


def test_a_close_misspelling_is_still_suggested_and_a_far_one_is_not(tmp_path):
    """Oracle: the mission file's own keys. A typo of a [launch] key gets that key as the
    suggestion; a path into a section that has no such key (an event index past the last
    event) gets none, only the list of what can be dispersed."""
    r = lhvts_cli("montecarlo", str(_wind_mission(tmp_path, "launch.elevaton_deg")), "-n", "4",
                  "--seed", "1", "--no-plots", cwd=tmp_path)
    assert r.returncode == 2 and "did you mean 'launch.elevation_deg'?" in r.stderr, r.stderr
    r = lhvts_cli("montecarlo", str(_wind_mission(tmp_path, "event.9.delay_s")), "-n", "4",
                  "--seed", "1", "--no-plots", cwd=tmp_path)
    assert r.returncode == 2 and "did you mean" not in r.stderr, r.stderr
    assert "what can be dispersed" in r.stderr and "event.3.{delay_s, value}" in r.stderr
