"""The ahead-of-time kernel (built by setup.py with numba.pycc from the same source as the JIT
kernel). Oracle: the JIT-compiled ``lhvts.core.integrate.fly`` on the same inputs; and the guard that
an AOT kernel built from other engine sources is never used."""

import os

import numpy as np
import pytest

from lhvts import _aot
from lhvts.core.compile import compile_mission
from lhvts.input import load_mission


def test_engine_token_changes_with_the_sources(tmp_path):
    here = os.path.dirname(_aot.__file__)
    names = _aot.engine_files(here)
    assert "core/integrate/loop.py" in [n.replace(os.sep, "/") for n in names]
    for name in names:
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_bytes(open(os.path.join(here, name), "rb").read())
    t1 = _aot.engine_token(str(tmp_path))
    assert t1 == _aot.engine_token(here)
    with open(tmp_path / "core" / "dynamics.py", "a") as f:
        f.write("\n# changed\n")
    assert _aot.engine_token(str(tmp_path)) != t1


def test_aot_kernel_flies_exactly_like_the_jit_kernel():
    fly_aot = _aot.aot_fly()
    if fly_aot is None:
        pytest.skip("no ahead-of-time kernel in this install (editable install or AOT build "
                    "failed): the JIT kernel is used")
    from lhvts.core.integrate import fly
    for name in ("vsb30-v07", "vsb30-hypersonic"):
        c = compile_mission(load_mission(name, ["integrator.max_time_s=600"]))
        a = fly_aot(c.P, c.I, c.T, True)
        b = fly(c.P, c.I, c.T, True)
        assert a[0] == b[0]
        np.testing.assert_allclose(a[1], b[1], rtol=1e-12, atol=0, equal_nan=True)
        np.testing.assert_allclose(a[2], b[2], rtol=1e-12, atol=1e-9, equal_nan=True)


def test_kernel_carries_the_token_of_its_sources():
    """The guard against a stale kernel (a failed or interrupted rebuild keeps the old
    extension): the number compiled into the kernel is the sources' token, and a kernel whose
    number is another one is not used (aot_fly compares them)."""
    here = os.path.dirname(_aot.__file__)
    tok = _aot.engine_token(here)
    assert _aot.token_function(tok)() == _aot.token_number(tok) == int(tok[:15], 16)
    assert _aot.token_number("f" * 64) != _aot.token_number(tok)
    try:
        from lhvts import _kernel
    except ImportError:
        pytest.skip("no ahead-of-time kernel in this install: the JIT kernel is used")
    if _aot.aot_fly() is not None:
        assert _kernel.kernel_token() == _aot.token_number(tok)
    else:                      # a kernel from other sources: present but refused
        assert _kernel.kernel_token() != _aot.token_number(tok)
