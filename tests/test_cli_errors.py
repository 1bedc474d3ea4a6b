"""Bad options are exit code 2 with one message, no traceback: found before any compilation or
flight. Oracle: docs/mission-reference.md's exit codes (2 for bad input, one message on stderr
naming the file or option, the key and what is wrong); and "before any flight" is checked, not
timed: the command runs with both flight kernels made unimportable (the JIT one's package and
the ahead-of-time extension: ``sys.modules[name] = None``), so a command that reached a flight
or a kernel compile would end in an ImportError traceback (exit 1), not in the one message."""

import subprocess
import sys

import pytest

NO_FLIGHT = ("import sys; sys.modules['lhvts.core.integrate'] = None; "
             "sys.modules['lhvts._kernel'] = None; "
             "from lhvts.cli import main; raise SystemExit(main(sys.argv[1:]))")


def _lhvts(*args, cwd):
    p = subprocess.run([sys.executable, "-c", NO_FLIGHT, *args], capture_output=True, text=True,
                       timeout=120, cwd=cwd)
    return p


def _assert_one_message(p, *needles):
    assert p.returncode == 2, p.stdout + p.stderr
    assert "Traceback" not in p.stderr
    lines = [ln for ln in p.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("lhvts: error: "), p.stderr
    for n in needles:
        assert n in lines[0], lines[0]


SETS = ["--set", "integrator.max_steps=1e30"]
CASES = {
    "montecarlo": ["montecarlo", "vsb30-v07", "-n", "10", "--no-plots"],
    # a flight that fails at once (tolerances no step can meet): were it flown before --out
    # is checked, its FlightError would be the message
    "run": ["run", "vsb30-v07", "--no-plots", "--set", "integrator.method=adaptive",
            "--set", "integrator.rtol=1e-30", "--set", "integrator.atol=1e-30"],
    "sweep": ["sweep", "vsb30-v07", "--param", "launch.elevation_deg", "--values", "85:86:1", "--no-plots"],
}


@pytest.fixture
def afile(tmp_path):
    f = tmp_path / "afile"
    f.write_text("not a folder\n")
    return f


@pytest.mark.parametrize("command", sorted(CASES))
def test_out_is_an_existing_file(command, afile, tmp_path):
    p = _lhvts(*CASES[command], "--out", str(afile), cwd=tmp_path)
    _assert_one_message(p, "--out", "existing file")
    assert afile.read_text() == "not a folder\n"            # left alone


@pytest.mark.parametrize("command", sorted(CASES))
def test_out_cannot_be_created(command, afile, tmp_path):
    """Tests run as root, which writes anywhere: a folder under a regular file is unwritable
    for everyone."""
    p = _lhvts(*CASES[command], "--out", str(afile / "sub"), cwd=tmp_path)
    _assert_one_message(p, "--out", "cannot create the output folder")


@pytest.mark.parametrize("args", [
    CASES["montecarlo"] + SETS,
    CASES["run"] + SETS,
    CASES["sweep"] + SETS,
    ["size-payload", "vsb30-v07"] + SETS,
    ["calibrate", "vsb30-v07", "--param", "launch.elevation_deg", "--target", "apogee.altitude_m=1"] + SETS,
], ids=["montecarlo", "run", "sweep", "size-payload", "calibrate"])
def test_max_steps_too_large_for_the_engine(args, tmp_path):
    """1e30 overflowed the engine's int64 (OverflowError traceback before)."""
    p = _lhvts(*args, cwd=tmp_path)
    _assert_one_message(p, "integrator.max_steps", "must be <=", "vsb30-v07")


def test_montecarlo_n_beyond_the_bound(tmp_path):
    """10^11 flights: MemoryError before; now refused against MAX_FLIGHTS (10^8)."""
    p = _lhvts("montecarlo", "vsb30-v07", "-n", "100000000000", cwd=tmp_path)
    _assert_one_message(p, "-n", "at most 100,000,000 flights")


def test_montecarlo_n_beyond_the_memory():
    """Below MAX_FLIGHTS but above this machine's memory: refused by the estimate."""
    from lhvts.errors import InputError
    from lhvts.input import load_mission
    from lhvts.studies.montecarlo import MAX_FLIGHTS, check_size
    m = load_mission("vsb30-v07")
    check_size(1000, m)
    with pytest.raises(InputError, match="GiB"):
        with pytest.MonkeyPatch.context() as mp:
            import os
            mp.setattr(os, "sysconf", lambda name: 4096 if name == "SC_PAGE_SIZE" else 2**18)  # 1 GiB
            check_size(MAX_FLIGHTS // 2, m)


def test_scheduler_address_form(tmp_path):
    """Was a traceback after a 31 s hang; now the form tcp://HOST:PORT is checked up front."""
    p = _lhvts(*CASES["montecarlo"], "--scheduler", "notanaddress", cwd=tmp_path)
    _assert_one_message(p, "--scheduler", "tcp://HOST:PORT", "'notanaddress'")


def test_scheduler_forms(monkeypatch):
    from lhvts.studies.distributed import check_scheduler
    from lhvts.errors import InputError
    from lhvts.studies.montecarlo import run_montecarlo
    for a in ("tcp://127.0.0.1:8786", "tls://sched.example.org:8786", "10.0.0.5:8786",
              "tcp://[::1]:8786"):
        assert check_scheduler(a) == a
    for a in ("tcp://127.0.0.1", "http://127.0.0.1:8786", "tcp://127.0.0.1:99999", ""):
        with pytest.raises(InputError, match="--scheduler"):
            check_scheduler(a)
    import lhvts.core.compile as compile_module

    def no_compile(*_a, **_k):
        raise AssertionError("compiled before checking --scheduler")
    monkeypatch.setattr(compile_module, "compile_mission", no_compile)
    with pytest.raises(InputError, match="--scheduler"):      # the library checks it too, first
        run_montecarlo("vsb30-v07", 10, 1, scheduler="notanaddress", progress=False)
