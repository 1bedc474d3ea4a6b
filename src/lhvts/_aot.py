"""The ahead-of-time compiled flight kernel (``lhvts._kernel``, built by setup.py with
numba.pycc from the same source as ``lhvts.core.integrate.fly``), used only when it was built from the
engine sources installed next to it; otherwise None and the JIT compiles ``fly``."""

from __future__ import annotations

import hashlib
import os

SIGNATURE = ("Tuple((int64, float64[::1], float64[:, ::1], float64[::1], int64[::1]))"
             "(float64[::1], int64[::1], float64[::1], boolean)")
TOKEN_FILE = "_kernel_token.txt"


def engine_files(folder: str | None = None) -> list[str]:
    """The engine sources the kernel is compiled from: every ``.py`` file under ``core/``,
    relative to the package folder, sorted."""
    folder = folder or os.path.dirname(os.path.abspath(__file__))
    core = os.path.join(folder, "core")
    out = []
    for root, dirs, files in os.walk(core):
        dirs[:] = sorted(d for d in dirs if d != "__pycache__")
        out += [os.path.relpath(os.path.join(root, f), folder) for f in files if f.endswith(".py")]
    return sorted(out)


def engine_token(folder: str | None = None) -> str:
    """sha256 of the engine sources (the files the kernel is compiled from)."""
    folder = folder or os.path.dirname(os.path.abspath(__file__))
    h = hashlib.sha256()
    for name in engine_files(folder):
        with open(os.path.join(folder, name), "rb") as f:
            h.update(name.replace(os.sep, "/").encode() + b"\0" + f.read())
    return h.hexdigest()


def write_token(folder: str, token: str) -> None:
    with open(os.path.join(folder, TOKEN_FILE), "w") as f:
        f.write(token + "\n")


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
            with open(os.path.join(here, TOKEN_FILE)) as f:
                if f.read().strip() == engine_token(here):
                    fn = _kernel.fly
        except (ImportError, OSError):
            fn = None
    _cached.append(fn)
    return fn
