"""[dispersion]: the distributions of dispersible parameters."""

from __future__ import annotations

import math
from typing import Mapping

from lhvts import spec
from lhvts.errors import InputError
from lhvts.input.context import _check_unknown, _fmt, _number, _what
from lhvts.input.paths import _close_path, _find, _path_hint, _slots, check_path_used, numeric_paths
from lhvts.input.tables import _num_list


# ---------------------------------------------------------------------------------------------
# Dispersion

def _distribution(v, nominal: float, key: str, ctx) -> spec.Distribution:
    if not isinstance(v, dict):
        raise ctx.err("expected an inline table: { sigma = s }, { uniform = [low, high] } or "
                      f"{{ sigma = s, low = a, high = b }}, got {_what(v)}", key)
    _check_unknown(v, ("sigma", "uniform", "low", "high", "mean"), key, ctx)
    if "uniform" in v:
        extra = [k for k in v if k != "uniform"]
        if extra:
            raise ctx.err(f"uniform = [low, high] takes no '{extra[0]}'", f"{key}.{extra[0]}")
        bounds = _num_list(v["uniform"], f"{key}.uniform", ctx)
        if len(bounds) != 2:
            raise ctx.err(f"expected [low, high], got {len(bounds)} numbers", f"{key}.uniform")
        lo, hi = (_number(b, f"{key}.uniform", ctx) for b in bounds)
        if not lo < hi:
            raise ctx.err(f"low must be < high (got [{_fmt(lo)}, {_fmt(hi)}])", f"{key}.uniform")
        return spec.Distribution("uniform", low=lo, high=hi)
    if "sigma" not in v:
        raise ctx.err("missing 'sigma' (or give uniform = [low, high])", f"{key}.sigma")
    sigma = _number(v["sigma"], f"{key}.sigma", ctx, (">=0",))
    mean = _number(v["mean"], f"{key}.mean", ctx) if "mean" in v else None
    if "low" not in v and "high" not in v:
        return spec.Distribution("normal", sigma=sigma, mean=mean)
    lo = _number(v["low"], f"{key}.low", ctx) if "low" in v else -math.inf
    hi = _number(v["high"], f"{key}.high", ctx) if "high" in v else math.inf
    if not lo < hi:
        raise ctx.err(f"low must be < high (got {_fmt(lo)}, {_fmt(hi)})", key)
    centre = nominal if mean is None else mean
    if not lo <= centre <= hi:
        raise ctx.err(f"the {'mean' if mean is not None else 'nominal value'} {_fmt(centre)} lies "
                      f"outside [low, high] = [{_fmt(lo)}, {_fmt(hi)}]", key)
    return spec.Distribution("truncnormal", sigma=sigma, low=lo, high=hi, mean=mean)


def dispersible(nominal: Mapping[str, float]) -> str:
    """What a ``[dispersion]`` table can name in this mission: its numeric parameter paths
    (``numeric_paths``), grouped by their section, for an error message."""
    if not nominal:
        return "this mission has no numeric parameter to disperse"
    groups: dict[str, list[str]] = {}
    for p in nominal:
        head, _, last = p.rpartition(".")
        groups.setdefault(head, []).append(last)
    listed = "; ".join(f"{h}.{{{', '.join(v)}}}" if len(v) > 1 else f"{h}.{v[0]}"
                       for h, v in groups.items())
    return (f"what can be dispersed here: the numeric parameters ({listed}); tables (wind, "
            "thrust, CD...) and text are not dispersible")


def _dispersion(raw_disp, raw, ctx) -> tuple[tuple[str, spec.Distribution], ...]:
    if raw_disp is None:
        return ()
    if not isinstance(raw_disp, dict):
        raise ctx.err(f"expected a table of parameter paths, got {_what(raw_disp)}", "dispersion")
    nominal = numeric_paths(raw)
    out = []
    for path, v in raw_disp.items():
        if path == "wind":           # [dispersion.wind]: the profile error (input.winddisp)
            continue
        key = f'dispersion."{path}"'
        try:
            check_path_used(raw, path, file=ctx.label)
        except InputError as exc:
            raise ctx.err(exc.reason, key) from None
        if path not in nominal:
            try:
                _find(raw, path)
                known = True
            except InputError:
                known = False
            if known:
                raise ctx.err(f"'{path}' is not a numeric parameter of this mission; "
                              + dispersible(nominal), key)
            s = _close_path(path, nominal)
            if s:
                raise ctx.err(f"unknown parameter path '{path}'; did you mean '{s}'?", key)
            slots = {}
            for slot in _slots(raw):
                slots.setdefault(slot.path, slot)
            raise ctx.err(f"unknown parameter path '{path}'{_path_hint(path, slots)}; "
                          + dispersible(nominal), key)
        out.append((path, _distribution(v, nominal[path], key, ctx)))
    return tuple(out)


def _wind_dispersion(raw_disp, ctx):
    """``[dispersion.wind]`` (``input.winddisp``), or None."""
    if not isinstance(raw_disp, dict) or "wind" not in raw_disp:
        return None
    from lhvts.input.winddisp import parse_wind_dispersion
    return parse_wind_dispersion(raw_disp["wind"], ctx)
