"""The studies' two batch kernels: the parallel JIT ``fly_batch`` (numba threads, used when it is
compiled or in numba's cache) and the ahead-of-time ``fly`` in worker processes (used on a cold
cache, so the first study after an install compiles nothing). Oracle: ``fly_batch`` itself on
the same parameter matrix (bit-identical summaries), and numba's dispatcher (no signature
compiled) and cache folder (empty) for "no compilation"."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from lhvts import _aot
from lhvts.core.compile import compile_mission
from lhvts.input import load_mission
from lhvts.studies import aotpool
from lhvts.studies.batch import batch_kernel, ensure_batch_compiled, parameter_matrix
from lhvts.studies.dispersion import sample

needs_aot = pytest.mark.skipif(_aot.aot_fly() is None,
                               reason="no ahead-of-time kernel in this install: the JIT is the only path")


def _dispersed_matrix(name, n, overrides=()):
    c = compile_mission(load_mission(name, list(overrides)))
    vals = sample(c, n, 7, 0)
    return c, parameter_matrix(c, {k: v for k, v in vals.items() if k in c.paths}, n)


@needs_aot
@pytest.mark.parametrize("name", ["vsb30-v07", "vsb30-hypersonic"])
def test_aot_worker_batch_is_bit_identical_to_the_jit_batch(name):
    """64 dispersed flights (some flights differ in length, so chunks differ in cost) through
    fly_batch and through the AOT kernel on 2 worker processes and serially: identical
    statuses and summary vectors, bit for bit."""
    from lhvts.core.integrate import fly_batch
    c, Pm = _dispersed_matrix(name, 64, ["integrator.method=adaptive"])
    ensure_batch_compiled(jit=True)
    st_j, S_j = fly_batch(np.ascontiguousarray(Pm), c.I, c.T)
    st_p, S_p = aotpool.fly_parallel(Pm, c.I, c.T, 2)
    st_s, S_s = aotpool.fly_rows(Pm[:9], c.I, c.T)
    assert np.array_equal(st_j, st_p) and np.array_equal(st_j[:9], st_s)
    assert np.array_equal(S_j, S_p, equal_nan=True)
    assert np.array_equal(S_j[:9], S_s, equal_nan=True)
    assert np.isfinite(S_j[:, 0]).all() and np.unique(S_j[:, 0]).size > 1   # not a trivial batch


def test_a_compiled_jit_kernel_is_the_one_used(monkeypatch):
    """Once fly_batch is compiled in the process (or cached), studies use it (auto mode)."""
    monkeypatch.delenv("LHVTS_BATCH_KERNEL", raising=False)
    ensure_batch_compiled(jit=True)
    assert batch_kernel() == "jit"


def test_unknown_kernel_choice_exits_2_with_one_message(tmp_path):
    env = dict(os.environ, LHVTS_BATCH_KERNEL="gpu")
    p = subprocess.run([sys.executable, "-m", "lhvts", "sweep", "vsb30-v07", "--param",
                        "launch.elevation_deg", "--values", "85:86:1", "--no-plots",
                        "--out", str(tmp_path / "o")], env=env, capture_output=True, text=True)
    assert p.returncode == 2
    assert "LHVTS_BATCH_KERNEL" in p.stderr and "Traceback" not in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1


_COLD = r"""
import contextlib, io, json, sys
import lhvts.cli
buf = io.StringIO()
with contextlib.redirect_stdout(buf):
    rc = lhvts.cli.main(["sweep", "vsb30-v07", "--param", "launch.elevation_deg", "--values",
                         "84:86:0.25", "--set", "integrator.method=adaptive", "--json",
                         "--no-plots", "--out", sys.argv[1]])
from lhvts.core.integrate import fly, fly_batch
from lhvts.studies.batch import batch_kernel
print(json.dumps({"rc": rc, "kernel": batch_kernel(), "batch_sigs": len(fly_batch.signatures),
                  "fly_sigs": len(fly.signatures), "result": json.loads(buf.getvalue())}))
"""


@needs_aot
def test_first_sweep_on_an_empty_numba_cache_compiles_nothing(tmp_path, monkeypatch):
    """A fresh process with an empty numba cache (a new install) runs a sweep on the AOT kernel:
    no flight-kernel signature is compiled or written to the cache, and the results equal the
    same sweep on the warm JIT kernel (this process)."""
    cache = tmp_path / "numba-cache"
    cache.mkdir()
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache))
    env.pop("LHVTS_BATCH_KERNEL", None)
    p = subprocess.run([sys.executable, "-c", _COLD, str(tmp_path / "o")], env=env,
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    got = json.loads(p.stdout.strip().splitlines()[-1])
    assert got["rc"] == 0 and got["kernel"] == "aot"
    assert got["batch_sigs"] == 0 and got["fly_sigs"] == 0
    # (core/compile.py calls two one-line layout helpers from Python: ~0.4 s, not the kernel)
    kernels = [p.name for p in cache.rglob("*.nbi") if p.name.startswith("loop.")]
    assert not kernels, f"the flight kernel was compiled into the empty cache: {kernels}"

    from lhvts.studies.sweep import sweep
    monkeypatch.delenv("LHVTS_BATCH_KERNEL", raising=False)
    ensure_batch_compiled(jit=True)
    warm = sweep(load_mission("vsb30-v07", ["integrator.method=adaptive"]), "launch.elevation_deg",
                 np.arange(84.0, 86.0 + 1e-9, 0.25))
    assert batch_kernel() == "jit"
    assert got["result"]["results"] == json.loads(json.dumps(warm["results"]))


def test_compile_command_leaves_both_jit_kernels_in_the_cache():
    """`lhvts compile` (the README's test line runs it before the suite): afterwards a fresh
    process finds both JIT kernels in numba's cache. Oracle: numba's own cache index, through
    a new interpreter (the parallel kernel's index key; the flight kernel's dispatcher counts a
    cache hit, not a compile)."""
    p = subprocess.run([sys.executable, "-m", "lhvts", "compile"], capture_output=True,
                       text=True, timeout=1800)
    assert p.returncode == 0, p.stderr
    states = dict(line.split(" kernel: ") for line in p.stdout.splitlines())
    assert set(states) == {"flight", "batch"}
    assert all(s.split()[0] in ("compiled", "loaded") for s in states.values())
    probe = ("from lhvts.studies.batch import jit_batch_cached; "
             "from lhvts.commands.compile import compile_kernel; "
             "print(jit_batch_cached(), compile_kernel('flight'))")
    q = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                       timeout=600)
    assert q.returncode == 0, q.stderr
    assert q.stdout.split() == ["True", "loaded"]
