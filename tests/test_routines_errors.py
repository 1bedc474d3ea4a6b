"""User code that fails or breaks its contract ends the command with exit 2 and one message
naming the routine, its file and line, and what it did (docs/routines.md, "Errors").

Oracles, per test: the routine written here does one known wrong thing (sys.exit, an exception,
a non-finite summary number, a write past its output array, a NaN force), so the message must
name exactly that routine, that line and that fault; exit code 2 is the CLI's contract for bad
input; the files a successful run writes (summary.json) must not exist.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from lhvts.cli import main

EXAMPLES = Path(__file__).resolve().parent.parent / "examples" / "routines"
BEFORE = EXAMPLES / "payload-geometry.toml"
AFTER = EXAMPLES / "structural-loads.toml"


def _with_routine(tmp_path: Path, mission: Path, file: str, source: str) -> Path:
    shutil.copy(mission, tmp_path / "m.toml")
    (tmp_path / file).write_text(source)
    return tmp_path / "m.toml"


def _fails(capsys, argv) -> str:
    capsys.readouterr()
    assert main(argv) == 2, argv
    err = capsys.readouterr().err
    assert "Traceback" not in err
    return err


@pytest.mark.parametrize("call", ["sys.exit(0)", "sys.exit()", "sys.exit(3)", "exit('bye')",
                                  "raise SystemExit"])
def test_before_routine_calling_sys_exit_is_exit_2_for_run_and_sweep(capsys, tmp_path, call):
    """Oracle: the routine's line 3 calls sys.exit: `lhvts run` and `lhvts sweep` end with exit 2
    (not the routine's own code, 0 or 3), name routine[0], the file, line 3 and SystemExit, and
    `run` writes no summary."""
    m = _with_routine(tmp_path, BEFORE, "payload_geometry.py",
                      "import sys\ndef payload_mass_and_area(mission, p):\n"
                      f"    {call}\n")
    out = tmp_path / "o"
    for argv in (["run", str(m), "--allow-code", "--no-plots", "--out", str(out)],
                 ["sweep", str(m), "--allow-code", "--param", "launch.elevation_deg",
                  "--values", "84:85:1"]):
        err = _fails(capsys, argv)
        assert "routine[0]" in err and "payload_geometry.py" in err, err
        assert "SystemExit" in err and "line 3" in err, err
    assert not (out / "summary.json").exists()


def test_after_routine_calling_sys_exit_is_exit_2(capsys, tmp_path):
    """Oracle: an after-routine whose line 2 calls sys.exit(0) after the flight: exit 2 naming
    routine[0], structural_loads.py, line 2 and SystemExit."""
    m = _with_routine(tmp_path, AFTER, "structural_loads.py",
                      "import sys\ndef q_alpha(trajectory, p):\n    sys.exit(0)\n")
    err = _fails(capsys, ["run", str(m), "--allow-code", "--no-plots", "--out",
                          str(tmp_path / "o")])
    assert "routine[0]" in err and "structural_loads.py" in err and "line 3" in err
    assert "SystemExit" in err


def test_routine_file_calling_sys_exit_at_import_is_exit_2(capsys, tmp_path):
    """Oracle: the file's line 2 calls sys.exit while it is loaded (before any function runs):
    exit 2 naming the routine, line 2 and SystemExit."""
    m = _with_routine(tmp_path, BEFORE, "payload_geometry.py",
                      "import sys\nsys.exit(1)\ndef payload_mass_and_area(mission, p):\n"
                      "    return {}\n")
    err = _fails(capsys, ["run", str(m), "--allow-code", "--no-plots", "--out",
                          str(tmp_path / "o")])
    assert "routine[0]" in err and "line 2" in err and "SystemExit" in err


DURING = EXAMPLES / "drag-skirt.toml"


def test_after_routine_returning_inf_is_exit_2_naming_the_key(capsys, tmp_path):
    """Oracle: the routine returns inf for max_q_alpha_Pa_deg (listed in its summary): exit 2
    naming routine[0] and that key; NaN for a quantity stays the documented null."""
    src = ("import math\ndef q_alpha(trajectory, p):\n"
           "    return {'max_q_alpha_Pa_deg': math.inf, 'max_q_alpha_time_s': 1.0,\n"
           "            'q_alpha_margin': math.nan}\n")
    m = _with_routine(tmp_path, AFTER, "structural_loads.py", src)
    err = _fails(capsys, ["run", str(m), "--allow-code", "--no-plots", "--out",
                          str(tmp_path / "o")])
    assert "routine[0]" in err and "max_q_alpha_Pa_deg" in err and "inf" in err


def test_during_routine_writing_past_its_outputs_is_refused(capsys, tmp_path):
    """Oracle: a force routine has 2 outputs (out[0], out[1]); one that writes out[2] is
    refused with exit 2 naming routine[0] and the size of its output array."""
    src = ("def skirt_drag(t, y, aux, p, out):\n    out[0] = 0.0\n    out[1] = 0.0\n"
           "    out[2] = 1.0\n")
    m = _with_routine(tmp_path, DURING, "drag_skirt.py", src)
    err = _fails(capsys, ["run", str(m), "--allow-code", "--no-plots", "--out",
                          str(tmp_path / "o")])
    assert "routine[0]" in err and "out[1]" in err and "2 outputs" in err


@pytest.mark.parametrize("method", ["rk4", "adaptive"])
def test_nan_force_from_a_routine_names_the_routine_not_the_rail(capsys, tmp_path, method):
    """Oracle: the routine's force is NaN from t = 0 (on the rail) or from t = 5 s (in flight):
    the message names routine[0], its file, NaN and the time of the first NaN (the first
    right-hand-side call at or after t0: within one step) as the cause, not "never leaves the
    rail" or "step size underflow" (those may follow as what the NaN then did)."""
    for t0, expect in ((-1.0, 0.0), (5.0, 5.0)):
        src = ("import math\ndef skirt_drag(t, y, aux, p, out):\n"
               f"    out[0] = math.nan if t >= {t0} else 0.0\n    out[1] = 0.0\n")
        m = _with_routine(tmp_path, DURING, "drag_skirt.py", src)
        err = _fails(capsys, ["run", str(m), "--allow-code", "--no-plots", "--set",
                              f"integrator.method={method}", "--out", str(tmp_path / "o")])
        assert "routine[0]" in err and "drag_skirt.py" in err and "NaN" in err, err
        cause = err.split("then failed")[0]          # the failure it caused comes after
        assert "never leaves the rail" not in cause and "underflow" not in cause, err
        t = float(err.split("at t = ")[1].split(" s")[0])
        assert expect <= t <= expect + 2.0, err       # the first call at or after t0
