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


# Parallel runs (the README's `pytest -n auto --dist loadgroup`): the tests of one module run in
# one worker, so its module-scoped fixtures (a reference study, a flown mission) are computed
# once; the modules that compile numba's JIT kernels share one worker, so that on a cold cache
# the kernels are compiled once, not by two workers at the same time.
JIT_MODULES = ("test_aot", "test_batch_kernels")


@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(config, items):
    for item in items:
        if item.get_closest_marker("xdist_group") is not None:
            continue
        module = item.nodeid.split("::", 1)[0].rsplit("/", 1)[-1].removesuffix(".py")
        item.add_marker(pytest.mark.xdist_group("jit-kernels" if module in JIT_MODULES
                                                else module))
