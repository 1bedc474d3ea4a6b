"""The studies' batch on the ahead-of-time flight kernel (``lhvts._kernel.fly``, built at
``pip install``), for when numba's cache holds no compiled parallel kernel
(``lhvts.core.integrate.fly_batch``): the first study after an install then waits for no
compilation (15-40 s otherwise).

The AOT kernel is the same source as the JIT one, compiled by numba.pycc; pycc has no
``prange`` and its exported functions hold the GIL, so the parallelism is processes: the rows
of the parameter matrix are split into contiguous chunks flown by a pool of worker processes
(spawned once per process, ~0.2 s, reused by every later batch), each looping over its rows
with ``fly(P, I, T, False)``. Each flight depends on its own row only, so the summaries are
bit-identical to ``fly_batch``'s, whatever the chunking (tests/test_batch_kernels.py).

The workers never run the caller's ``__main__``: a script that calls ``lhvts.sweep`` at its top
level, without ``if __name__ == "__main__":``, runs once (a spawned worker normally re-imports
the parent's main module to find pickled functions; the pool's functions all live here, so the
workers start as they would from a notebook, whose main module has no file).

This module imports only numpy and ``lhvts._aot``: a worker starts without numba.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import multiprocessing.context
import signal
import sys

import numpy as np

MIN_ROWS_PER_CHUNK = 4      # fewer rows a worker than this: not worth a round trip
CHUNKS_PER_WORKER = 4       # chunks per worker: flights differ in cost, small chunks balance them

_pool = None
_pool_workers = 0
_atexit: list = []


def fly_rows(Pm: np.ndarray, I: np.ndarray, T: np.ndarray):
    """(status, S) of every row of Pm, flown in this process by the AOT kernel."""
    from lhvts._aot import aot_fly
    fly = aot_fly()
    if fly is None:
        raise RuntimeError("the ahead-of-time kernel is not available in this process")
    Pm = np.ascontiguousarray(Pm, dtype=float)
    n = Pm.shape[0]
    status = np.empty(n, dtype=np.int64)
    S = None
    for i in range(n):
        st, s, _, _, _ = fly(Pm[i], I, T, False)
        if S is None:
            S = np.empty((n, s.size))
        status[i] = st
        S[i] = s
    return status, S


def _init_worker() -> None:
    # Ctrl-C is the parent's to handle (it cancels the pending chunks); a worker finishes its
    # chunk and stays quiet
    signal.signal(signal.SIGINT, signal.SIG_IGN)


@contextlib.contextmanager
def _main_module_hidden():
    """While a worker is launched: ``__main__`` without the ``__spec__`` and ``__file__`` that
    multiprocessing's spawn passes to the child, so the child does not re-run the script."""
    main = sys.modules.get("__main__")
    saved = {k: main.__dict__[k] for k in ("__spec__", "__file__")
             if main is not None and k in main.__dict__}
    try:
        if main is not None:
            main.__dict__.pop("__file__", None)
            main.__spec__ = None
        yield
    finally:
        if main is not None:
            main.__dict__.update(saved)
            if "__spec__" not in saved:
                main.__dict__.pop("__spec__", None)


class _SpawnProcess(multiprocessing.context.SpawnProcess):
    """A spawned process that does not import the parent's ``__main__`` (see the module doc)."""

    @staticmethod
    def _Popen(process_obj):
        with _main_module_hidden():
            return multiprocessing.context.SpawnProcess._Popen(process_obj)


class _SpawnContext(multiprocessing.context.SpawnContext):
    Process = _SpawnProcess


def _get_pool(workers: int):
    global _pool, _pool_workers
    if _pool is None or _pool_workers < workers:
        from concurrent.futures import ProcessPoolExecutor
        if _pool is not None:
            _pool.shutdown(wait=False, cancel_futures=True)
        # spawn, not fork: the parent may run threads (Dask, tqdm) that fork would copy mid-lock
        _pool = ProcessPoolExecutor(max_workers=workers, initializer=_init_worker,
                                    mp_context=_SpawnContext())
        _pool_workers = workers
        if not _atexit:     # stopped before the interpreter tears its modules down
            import atexit
            atexit.register(shutdown_quietly, True)
            _atexit.append(True)
    return _pool


def shutdown() -> None:
    """Stop the worker processes (they are also stopped at interpreter exit)."""
    global _pool, _pool_workers
    if _pool is not None:
        _pool.shutdown(wait=True, cancel_futures=True)
    _pool, _pool_workers = None, 0


def fly_parallel(Pm: np.ndarray, I: np.ndarray, T: np.ndarray, workers: int):
    """(status, S) of every row of Pm on ``workers`` processes (in this process when there is
    one worker, few rows, or this process may not have children: a daemonic Dask worker)."""
    n = Pm.shape[0]
    k = min(int(workers), n // MIN_ROWS_PER_CHUNK)
    if k <= 1 or multiprocessing.current_process().daemon:
        return fly_rows(Pm, I, T)
    chunks = max(k, min(CHUNKS_PER_WORKER * k, n // MIN_ROWS_PER_CHUNK))
    bounds = np.linspace(0, n, chunks + 1).astype(np.int64)
    Pm = np.ascontiguousarray(Pm, dtype=float)
    try:
        pool = _get_pool(k)
        futures = [pool.submit(fly_rows, Pm[a:b], I, T) for a, b in zip(bounds[:-1], bounds[1:])]
    except (OSError, RuntimeError):     # no processes here (limits, a broken pool): fly serially
        shutdown_quietly()
        return fly_rows(Pm, I, T)
    try:
        parts = [f.result() for f in futures]
    except KeyboardInterrupt:
        for f in futures:
            f.cancel()
        raise
    except Exception:   # a worker died (killed, out of memory): the batch is flown here instead
        shutdown_quietly()
        return fly_rows(Pm, I, T)
    return (np.concatenate([p[0] for p in parts]),
            np.concatenate([p[1] for p in parts], axis=0))


def shutdown_quietly(wait: bool = False) -> None:
    global _pool, _pool_workers
    if _pool is not None:
        try:
            _pool.shutdown(wait=wait, cancel_futures=True)
        except Exception:
            pass
    _pool, _pool_workers = None, 0
