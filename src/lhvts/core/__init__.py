"""The compiled engine: flat arrays in, flat arrays out, no I/O, no CLI, no plotting.

Where things go (each a module of this package):

- ``registry``: every slot of the flat arrays and every reported quantity, with unit, frame and
  meaning; ``layout`` generates the constants from it. A new parameter, aux value, history column
  or summary quantity starts there.
- the right-hand side ``dynamics.evaluate``, in this order: ``environment`` (position,
  atmosphere, wind, air-relative velocity; gravity in ``earth``), ``propulsion`` (thrust, mass),
  ``aerodynamics`` (drag, lift), then ``phases`` (the dynamic models: ramp, turning, free,
  program). A new force model is a function beside these, added in ``dynamics.specific_force``;
  a new dynamic phase is a function in ``phases`` with a ``DYN_`` code.
- ``integrate``: the steppers, events, actions, the one locator (``integrate.locator``: every
  search inside a step), the located quantities (``integrate.located``, declared in the
  registry's ``LOCATED`` table: a new located maximum is a row there plus its monitor's formula
  in ``integrate.extrema``), the summary's bookkeeping (``integrate.summary``), the observer
  (history rows, warnings) and the loop.
- ``compile``: a validated mission to the flat arrays.

Cache guard: numba's on-disk cache keys a compiled function by its own source file only, so a
changed constant imported from another module would go unnoticed. On import, this package
compares a hash of every engine source with the one recorded next to the cache and, when they
differ, deletes the cached machine code of the engine so that numba recompiles it.
"""

import os as _os


def guard_cache(pkg: str) -> bool:
    """Delete numba's cached engine code under ``pkg/core`` if the engine sources changed since
    it was recorded; returns True when it did."""
    from lhvts.core.sources import engine_token
    core = _os.path.join(pkg, "core")
    cache = _os.path.join(core, "__pycache__")
    stamp = _os.path.join(cache, "lhvts-engine-token.txt")
    try:
        token = engine_token(pkg)
        with open(stamp) as f:
            if f.read().strip() == token:
                return False
    except OSError:
        pass
    try:
        for root, dirs, files in _os.walk(core):
            if _os.path.basename(root) == "__pycache__":
                for name in files:
                    if name.endswith((".nbi", ".nbc")):
                        try:
                            _os.remove(_os.path.join(root, name))
                        except FileNotFoundError:   # removed by a process importing at once
                            pass                    # (parallel test workers)
        _os.makedirs(cache, exist_ok=True)
        tmp = f"{stamp}.{_os.getpid()}"
        with open(tmp, "w") as f:
            f.write(token + "\n")
        _os.replace(tmp, stamp)
    except OSError:          # a read-only install: numba uses its own cache folder then
        pass
    return True


guard_cache(_os.path.dirname(_os.path.dirname(_os.path.abspath(__file__))))
