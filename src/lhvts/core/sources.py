"""The engine's sources and their hash: every ``.py`` file under ``core/``. The cache guard
(``core/__init__``) and the ahead-of-time kernel (``lhvts._aot``, setup.py) key compiled code
by this hash. Plain Python (os, hashlib), so that the core needs nothing outside itself."""

from __future__ import annotations

import hashlib
import os

_PACKAGE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))   # the lhvts folder


def engine_files(folder: str | None = None) -> list[str]:
    """The engine sources the kernel is compiled from: every ``.py`` file under ``core/``,
    relative to the package folder, sorted."""
    folder = folder or _PACKAGE
    core = os.path.join(folder, "core")
    out = []
    for root, dirs, files in os.walk(core):
        dirs[:] = sorted(d for d in dirs if d != "__pycache__")
        out += [os.path.relpath(os.path.join(root, f), folder) for f in files if f.endswith(".py")]
    return sorted(out)


def engine_token(folder: str | None = None) -> str:
    """sha256 of the engine sources (the files the kernel is compiled from)."""
    folder = folder or _PACKAGE
    h = hashlib.sha256()
    for name in engine_files(folder):
        with open(os.path.join(folder, name), "rb") as f:
            h.update(name.replace(os.sep, "/").encode() + b"\0" + f.read())
    return h.hexdigest()
