"""Monte Carlo flights on a Dask distributed cluster (``lhvts montecarlo --scheduler ADDRESS``).

One task flies one chunk of flights (1000-5000) through the same batch kernel as a local run:
the task receives the mission (its raw TOML dict, ~4 kB, or the validated Mission when it was
built in Python), the seed and the chunk's flight range; it samples the chunk's parameters and
flies them on the worker. Nothing big travels: no samples, no compiled objects. The compiled
mission is cached per worker process, and the numba kernel is loaded on every worker once,
before the first task (``client.run``).

Results are gathered by flight index, so the per-flight values -- and the statistics -- are
bit-identical to a local run with the same seed (same software and CPU family: numba compiles
for the host CPU, and another instruction set may round differently).

Workers need lhvts installed, and the mission's table files (CSV, .eng) readable at the same
path as on the client. Dask is imported only here.
"""

from __future__ import annotations

import math
import threading
import uuid
from pathlib import Path

import re

from lhvts.errors import InputError

_ADDRESS = re.compile(r"(?:(?P<scheme>[a-z][a-z0-9+.-]*)://)?(?P<host>\[[0-9a-fA-F:.]+\]|[A-Za-z0-9_.-]+)"
                      r":(?P<port>[0-9]{1,5})/?")
SCHEMES = ("tcp", "tls")


def check_scheduler(address) -> str:
    """A Dask scheduler address of the form ``tcp://HOST:PORT`` (also ``tls://``, or
    ``HOST:PORT`` meaning tcp); InputError otherwise, before any connection is tried."""
    text = str(address).strip()
    m = _ADDRESS.fullmatch(text)
    if m is None or (m.group("scheme") is not None and m.group("scheme") not in SCHEMES):
        raise InputError(f"expected a Dask scheduler address tcp://HOST:PORT (e.g. "
                         f"tcp://127.0.0.1:8786), got {text!r}", key="--scheduler")
    port = int(m.group("port"))
    if not 1 <= port <= 65535:
        raise InputError(f"the port must be 1..65535 (got {port} in {text!r})", key="--scheduler")
    from lhvts.extras import require
    require("dask", key="--scheduler")
    return text


CONNECT_TIMEOUT_S = 15
WORKER_WAIT_S = 60
MIN_TASK, MAX_TASK = 1000, 5000      # flights per task

# ---------------------------------------------------------------------------------------------
# Worker side

_CACHE: dict = {}                    # token -> Compiled, per worker process
_KERNEL_LOCK = threading.Lock()      # one kernel call at a time per process: the kernel already
                                     # uses the worker's threads, and numba's workqueue threading
                                     # layer must not be entered concurrently


def _compiled(token: str, payload):
    c = _CACHE.get(token)
    if c is None:
        from lhvts.core.compile import compile_mission
        kind = payload[0]
        if kind == "raw":
            from lhvts.input import mission_from_dict
            _, raw, source, base_dir = payload
            m = mission_from_dict(raw, source=source, base_dir=Path(base_dir) if base_dir else None)
        # (a mission with routines arrives whole: its code is checked against its sha256 and
        # compiled here, from the text the client read)
        else:
            m = payload[1]
        c = compile_mission(m)
        if len(_CACHE) >= 8:
            _CACHE.clear()
        _CACHE[token] = c
    return c


def _threads() -> int:
    import numba
    try:
        from distributed import get_worker
        n = int(get_worker().state.nthreads)
    except (ImportError, ValueError, AttributeError):
        n = numba.config.NUMBA_NUM_THREADS
    return max(1, min(n, numba.config.NUMBA_NUM_THREADS))


def _warm(token: str, payload) -> str:
    """Load (or compile) the batch kernel and the mission in this worker process."""
    from lhvts.studies.batch import ensure_batch_compiled
    with _KERNEL_LOCK:
        kind = ensure_batch_compiled()
        _compiled(token, payload)
    if kind == "aot":       # the ahead-of-time kernel (a cold numba cache): no numba threads
        return "aot kernel"
    import numba
    try:
        return numba.threading_layer() if hasattr(numba, "threading_layer") else ""
    except ValueError:      # not started yet
        return ""


def _chunk_task(token: str, payload, seed: int, start: int, n: int):
    import os

    from lhvts.studies.mcflights import HOLD_TASKS, fly_chunk, hold_for_test
    hold_for_test(HOLD_TASKS, f"task-{os.getpid()}-{start}")     # tests only (montecarlo.HOLD_ENV)
    c = _compiled(token, payload)
    with _KERNEL_LOCK:
        return start, fly_chunk(c, seed, start, n, _threads())


def _nominal_task(token: str, payload):
    from lhvts.studies.mcflights import fly_nominal
    c = _compiled(token, payload)
    with _KERNEL_LOCK:
        return fly_nominal(c, _threads())


# ---------------------------------------------------------------------------------------------
# Client side

class DaskRun:
    """A connection to a Dask scheduler for one Monte Carlo study."""

    def __init__(self, address: str, mission, compiled=None):
        from lhvts.extras import require
        require("dask", key="--scheduler")
        from distributed import Client
        from lhvts.studies.mcflights import mission_token
        self.address = address
        try:
            self.client = Client(address, timeout=CONNECT_TIMEOUT_S, set_as_default=False)
        except (OSError, TimeoutError, ValueError) as exc:
            raise InputError(f"cannot connect to the Dask scheduler at {address!r} "
                             f"within {CONNECT_TIMEOUT_S} s ({type(exc).__name__}: {exc})",
                             key="--scheduler") from None
        try:
            try:
                self.client.wait_for_workers(1, timeout=WORKER_WAIT_S)
            except (TimeoutError, OSError):
                raise InputError(f"no Dask worker joined the scheduler at {address!r} within "
                                 f"{WORKER_WAIT_S} s", key="--scheduler") from None
            self.token = mission_token(mission)
            from lhvts.input import raw_is_current
            # a mission with routines travels whole: the routine source by value (text and
            # sha256, checked and compiled on the worker), with its allow_code flag
            if mission.raw is not None and not mission.routines and raw_is_current(mission):
                base = str(Path(mission.source).parent) if mission.source else None
                self.payload = ("raw", mission.raw, mission.source, base)
            else:
                self.payload = ("mission", mission)
            # warm every worker once: the numba kernel (cache load, or a compile) and the mission
            self.layers = self.client.run(_warm, self.token, self.payload)
            self.nthreads = int(sum(self.client.nthreads().values()))
        except BaseException:
            self.client.close()
            raise
        self._futures = []

    def default_chunk(self, n: int) -> int:
        """Flights per task: about four tasks per worker thread, within [1000, 5000]."""
        per = math.ceil(n / max(1, 4 * self.nthreads))
        return max(1, min(n, max(MIN_TASK, min(MAX_TASK, per))))

    def nominal(self):
        f = self.client.submit(_nominal_task, self.token, self.payload, pure=False,
                               key=f"lhvts-nominal-{uuid.uuid4().hex}")
        self._futures.append(f)
        return f.result()

    def flights(self, seed: int, chunks):
        """Yield (start, (status, S, X)) per chunk as the tasks finish."""
        from distributed import as_completed
        tag = uuid.uuid4().hex[:12]
        futures = [self.client.submit(_chunk_task, self.token, self.payload, seed, start, n,
                                      pure=False, key=f"lhvts-mc-{tag}-{start}-{n}")
                   for start, n in chunks]
        self._futures.extend(futures)
        for f in as_completed(futures, loop=self.client.loop):
            start, res = f.result()
            f.release()
            yield start, res

    def close(self):
        try:
            if self._futures:
                self.client.cancel([f for f in self._futures if not f.done()])
        finally:
            self.client.close()
