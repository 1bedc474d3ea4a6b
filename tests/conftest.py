"""Shared fixtures. ``tests/`` is on sys.path (pytest's rootdir-relative import of conftest), so
test modules import helpers such as ``procs`` by name."""

from __future__ import annotations

import pytest

from procs import Processes


@pytest.fixture
def processes():
    """Start subprocesses through this (``processes.spawn``, ``dask_scheduler``,
    ``dask_worker``): every one is stopped when the test ends, however it ends, and each also
    dies with pytest if pytest is killed (tests/procs.py)."""
    procs = Processes()
    try:
        yield procs
    finally:
        procs.stop_all()
