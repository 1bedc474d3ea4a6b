"""The ahead-of-time compiled flight kernel (``lhvts._kernel``, built by setup.py with
numba.pycc from the same source as ``lhvts.core.integrate.fly``), used only when it was built from the
engine sources installed next to it; otherwise None and the JIT compiles ``fly``.

The kernel carries the hash of the sources it was compiled from (its function ``kernel_token``,
compiled in), so a kernel left over from an older build (a failed or interrupted rebuild keeps
the old extension) is never used with newer sources."""

from __future__ import annotations

import os

from lhvts.core.sources import engine_files, engine_token  # noqa: F401  (setup.py, checkpoint)

SIGNATURE = ("Tuple((int64, float64[::1], float64[:, ::1], float64[::1], int64[::1]))"
             "(float64[::1], int64[::1], float64[::1], boolean)")
TOKEN_DIGITS = 15                # hex digits of the sources' sha256 compiled into the kernel


def token_number(token: str) -> int:
    """The part of a sources' token the kernel carries (an int64)."""
    return int(token[:TOKEN_DIGITS], 16)


def token_function(token: str):
    """A Python function returning the token's number, for numba.pycc to compile into the
    kernel as ``kernel_token`` (the number a literal of its code)."""
    ns: dict = {}
    exec(f"def kernel_token():\n    return {token_number(token)}\n", ns)
    return ns["kernel_token"]


_cached = []


def aot_fly():
    """The AOT ``fly`` if it matches the installed engine sources, else None."""
    if _cached:
        return _cached[0]
    fn = None
    if os.environ.get("LHVTS_NO_AOT") != "1":
        try:
            from lhvts import _kernel  # type: ignore[attr-defined]
            here = os.path.dirname(os.path.abspath(__file__))
            built = getattr(_kernel, "kernel_token", None)
            if built is not None and built() == token_number(engine_token(here)):
                fn = _kernel.fly
        except (ImportError, OSError):
            fn = None
    _cached.append(fn)
    return fn
