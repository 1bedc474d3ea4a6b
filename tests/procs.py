"""Process helpers for tests that start servers and commands as subprocesses (Dask scheduler,
workers, ``lhvts`` runs).

Every process a test starts must end with the test, even when the run is interrupted (Ctrl-C)
or pytest itself is killed (a CI timeout):

- ``spawn`` starts the process in its own process group (so ``stop`` can end it and whatever it
  started) and, on Linux, with the parent-death signal (``prctl(PR_SET_PDEATHSIG, SIGKILL)``):
  the kernel kills it when the pytest process that started it dies, however it dies;
- the ``processes`` fixture (tests/conftest.py) stops every process started through it at the
  end of the test, passed, failed or interrupted.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

PR_SET_PDEATHSIG = 1          # linux/prctl.h

try:                          # resolved here, in the parent: the child only makes the calls
    _libc = ctypes.CDLL(ctypes.util.find_library("c") or None, use_errno=True)
    _prctl = _libc.prctl
    _prctl.argtypes = [ctypes.c_int, ctypes.c_ulong, ctypes.c_ulong, ctypes.c_ulong,
                       ctypes.c_ulong]
    _signal = _libc.signal
    _signal.argtypes = [ctypes.c_int, ctypes.c_void_p]
    _signal.restype = ctypes.c_void_p
except (OSError, AttributeError):   # not Linux: the fixture's teardown alone ends them
    _prctl = _signal = None


def _die_with_parent() -> None:
    """preexec_fn: SIGKILL this child when the thread that started it (pytest's) ends; and
    SIGINT back to its default action, so that the child's Python turns a Ctrl-C into
    KeyboardInterrupt even when pytest itself runs with SIGINT ignored (a background job of a
    non-interactive shell: the disposition is inherited)."""
    if _prctl is not None:
        _prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
        _signal(signal.SIGINT, None)          # SIG_DFL


def spawn(argv, *, stdout=None, stderr=None, cwd=None, env=None) -> subprocess.Popen:
    """Start ``argv`` in a new process group that dies with this process (see the module doc)."""
    return subprocess.Popen(argv, stdout=stdout, stderr=stderr, cwd=cwd, env=env,
                            start_new_session=True, preexec_fn=_die_with_parent)


def free_port() -> int:
    """A port free now (another process may take it before it is used: prefer
    ``Processes.dask_scheduler``, which lets the scheduler pick its own)."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_for_port(port: int, proc: subprocess.Popen, timeout_s: float = 30.0) -> None:
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        if proc.poll() is not None:
            raise RuntimeError(f"the process exited with code {proc.returncode}")
        with socket.socket() as s:
            s.settimeout(0.5)
            if s.connect_ex(("127.0.0.1", port)) == 0:
                return
        time.sleep(0.2)
    raise RuntimeError(f"nothing listened on port {port} within {timeout_s} s")


def stop(proc: subprocess.Popen | None) -> None:
    """Terminate a process group we started (then kill it if it lingers), and reap it."""
    if proc is None:
        return
    for sig, wait_s in ((signal.SIGTERM, 10), (signal.SIGKILL, 10)):
        try:
            os.killpg(proc.pid, sig)
        except (ProcessLookupError, PermissionError):
            pass
        try:
            proc.wait(timeout=wait_s)
        except subprocess.TimeoutExpired:
            continue
        try:                     # the leader is gone: end anything left in its group
            os.killpg(proc.pid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            pass
        return


class Processes:
    """The processes one test started (the ``processes`` fixture); all stopped at its end."""

    def __init__(self):
        self.started: list[subprocess.Popen] = []

    def spawn(self, argv, **kw) -> subprocess.Popen:
        proc = spawn(argv, **kw)
        self.started.append(proc)
        return proc

    def dask_scheduler(self, folder: Path, log) -> tuple[subprocess.Popen, str]:
        """A Dask scheduler on 127.0.0.1 on a port the system picks (no race for a free port
        between parallel test workers); returns it and its address, read from the scheduler
        file it writes once it listens."""
        info = Path(folder) / f"scheduler-{len(self.started)}.json"
        proc = self.spawn([sys.executable, "-m", "dask", "scheduler", "--host", "127.0.0.1",
                           "--port", "0", "--no-dashboard", "--scheduler-file", str(info)],
                          stdout=log, stderr=subprocess.STDOUT)
        end = time.monotonic() + 60
        while time.monotonic() < end:
            if proc.poll() is not None:
                raise RuntimeError(f"the dask scheduler exited with code {proc.returncode}")
            try:
                return proc, json.loads(info.read_text())["address"]
            except (OSError, ValueError, KeyError):
                time.sleep(0.1)
        raise RuntimeError("the dask scheduler did not write its address within 60 s")

    def dask_worker(self, address: str, log, env=None) -> subprocess.Popen:
        """One single-thread Dask worker without a nanny: the worker is the process we
        started, so the parent-death signal and the group stop reach it directly."""
        return self.spawn([sys.executable, "-m", "dask", "worker", address, "--nthreads", "1",
                           "--no-nanny", "--no-dashboard"], stdout=log, stderr=subprocess.STDOUT,
                          env=env)

    def stop_all(self) -> None:
        for proc in reversed(self.started):
            stop(proc)
