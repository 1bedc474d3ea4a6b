"""Tables of a mission file: inline columns, CSV files (grid or long form), RASP .eng thrust
curves."""

from __future__ import annotations

import csv
import math
import numpy as np
from pathlib import Path
from typing import Callable, Mapping

from lhvts import spec
from lhvts.core.tablepack import check_breakpoints, check_values
from lhvts.errors import InputError
from lhvts.input.context import _check_unknown, _fmt, _is_number, _what
from lhvts.input.schema import _TABLES, _TableKind


# ---------------------------------------------------------------------------------------------
# Tables

def _num_list(v, key, ctx) -> list[float]:
    if not isinstance(v, list):
        raise ctx.err(f"expected a list of numbers, got {_what(v)}", key)
    out = []
    for i, x in enumerate(v):
        if not _is_number(x):
            raise ctx.err(f"element {i} is {_what(x)}, expected a number", key)
        try:
            out.append(float(x))
        except OverflowError:
            raise ctx.err(f"element {i} is too large", key) from None
    return out


def _table_from_columns(cols: Mapping, tk: _TableKind, key: str, ctx) -> spec.Table:
    allowed = [a for a in spec.TABLE_AXES if any(a in ax for ax in tk.axes)] + [tk.value_key]
    _check_unknown(cols, allowed, key, ctx)
    axes = tuple(a for a in spec.TABLE_AXES if a in cols and a != tk.value_key)
    if axes not in tk.axes:
        forms = " or ".join("(" + ", ".join(ax) + ")" for ax in tk.axes)
        got = ", ".join(axes) if axes else "none"
        raise ctx.err(f"needs breakpoints {forms} (got {got}); e.g. {tk.example}", key)
    if tk.value_key not in cols:
        raise ctx.err(f"missing '{tk.value_key}' (the table values); e.g. {tk.example}",
                      f"{key}.{tk.value_key}")
    grid = tuple(check_breakpoints(_num_list(cols[a], f"{key}.{a}", ctx), key=f"{key}.{a}",
                                   file=ctx.label, min_points=tk.min_points) for a in axes)
    shape = tuple(g.size for g in grid)
    vkey = f"{key}.{tk.value_key}"
    raw_values = cols[tk.value_key]
    if len(axes) == 1:
        vals = _num_list(raw_values, vkey, ctx)
        if len(vals) != shape[0]:
            raise ctx.err(f"has {len(vals)} values but {axes[0]} has {shape[0]} breakpoints "
                          "(the lengths must match)", vkey)
    elif len(axes) == 2:
        if not isinstance(raw_values, list) or not all(isinstance(r, list) for r in raw_values):
            raise ctx.err(f"a 2-D table needs a list of rows, one per {axes[0]} breakpoint, each "
                          f"with one value per {axes[1]} breakpoint", vkey)
        if len(raw_values) != shape[0]:
            raise ctx.err(f"has {len(raw_values)} rows but {axes[0]} has {shape[0]} breakpoints", vkey)
        vals = []
        for i, row in enumerate(raw_values):
            r = _num_list(row, f"{vkey}[{i}]", ctx)
            if len(r) != shape[1]:
                raise ctx.err(f"row {i} has {len(r)} values but {axes[1]} has {shape[1]} breakpoints",
                              vkey)
            vals.append(r)
    else:
        vals = _nested(raw_values, axes, shape, vkey, ctx)
    arr = check_values(vals, shape, key=vkey, file=ctx.label)
    if tk.nonneg and np.any(arr < 0):
        raise ctx.err(f"values must be >= 0 (found {_fmt(float(arr.min()))})", vkey)
    for a in grid:
        a.setflags(write=False)
    arr.setflags(write=False)
    return spec.Table(axes=axes, grid=grid, values=arr)


def _nested(raw, axes, shape, key: str, ctx) -> list:
    """The values of a table of 3 or more axes: lists nested one level per axis (the first
    axis outermost), each as long as its axis."""
    if len(axes) == 1:
        vals = _num_list(raw, key, ctx)
        if len(vals) != shape[0]:
            raise ctx.err(f"has {len(vals)} values but {axes[0]} has {shape[0]} breakpoints", key)
        return vals
    if not isinstance(raw, list) or len(raw) != shape[0]:
        n = len(raw) if isinstance(raw, list) else "no"
        raise ctx.err(f"needs a list of {shape[0]} entries, one per {axes[0]} breakpoint (got "
                      f"{n}), each nested over {', '.join(axes[1:])}", key)
    return [_nested(r, axes[1:], shape[1:], f"{key}[{i}]", ctx) for i, r in enumerate(raw)]


def _table_file(name: str, key: str, ctx) -> tuple[Path, str]:
    path = Path(name).expanduser()
    if not path.is_absolute():
        path = ctx.base_dir / path
    try:
        text = path.read_bytes().decode("utf-8-sig")
    except FileNotFoundError:
        raise ctx.err(f"table file '{name}' not found (looked for {path})", key) from None
    except IsADirectoryError:
        raise ctx.err(f"table file '{name}' is a folder ({path})", key) from None
    except OSError as exc:
        raise ctx.err(f"cannot read table file '{name}': {exc.strerror or exc}", key) from None
    except UnicodeDecodeError:
        raise ctx.err(f"table file '{name}' is not UTF-8 text", key) from None
    return path, text


def _all_numbers(cells: list[str]) -> bool:
    try:
        [float(c) for c in cells]
    except ValueError:
        return False
    return True


def _read_csv(name: str, tk: _TableKind, key: str, ctx) -> dict[str, list]:
    """CSV with a header row naming the columns (the same keys as an inline table); '#' starts a
    comment line. A 2-D table is given in long form: columns mach, alpha_deg, value, one row per
    grid point. A file of two numeric columns without a header row (RocketPy's drag curves) is
    read as (first axis, value) of a 1-D table, with a warning that says so."""
    _, text = _table_file(name, key, ctx)
    header: list[str] | None = None
    columns: dict[str, list[float]] = {}
    for lineno, line in enumerate(text.splitlines(), 1):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        cells = [c.strip() for c in next(csv.reader([line]))]
        if header is None and len(cells) == 2 and _all_numbers(cells):
            axis = next(ax[0] for ax in tk.axes if len(ax) == 1)
            header = [axis, tk.value_key]
            columns = {c: [] for c in header}
            ctx.warn(f"table file '{name}' has no header row: its two columns are read as "
                     f"({axis}, {tk.value_key})", key)
        if header is None:
            header = cells
            if any(not c for c in header):
                raise ctx.err(f"table file '{name}' line {lineno}: empty column name in the header", key)
            dup = [c for c in header if header.count(c) > 1]
            if dup:
                raise ctx.err(f"table file '{name}' line {lineno}: column '{dup[0]}' appears twice", key)
            columns = {c: [] for c in header}
            continue
        if len(cells) != len(header):
            raise ctx.err(f"table file '{name}' line {lineno}: {len(cells)} cells, the header has "
                          f"{len(header)} columns", key)
        for c, cell in zip(header, cells):
            try:
                columns[c].append(float(cell))
            except ValueError:
                raise ctx.err(f"table file '{name}' line {lineno}: column '{c}': '{cell}' is not a "
                              "number", key) from None
    if header is None:
        raise ctx.err(f"table file '{name}' is empty (expected a header row and data rows)", key)
    if not next(iter(columns.values()), []):
        raise ctx.err(f"table file '{name}' has a header but no data rows", key)
    if "mach" in columns and "alpha_deg" in columns:
        return _long_to_grid(columns, tk, name, key, ctx)
    return columns


def _long_to_grid(columns, tk, name, key, ctx) -> dict[str, list]:
    if tk.value_key not in columns:
        return columns  # reported by _table_from_columns
    ms, als, vs = columns["mach"], columns["alpha_deg"], columns[tk.value_key]
    if not all(math.isfinite(x) for x in ms + als):
        raise ctx.err(f"table file '{name}': breakpoints must be finite", key)
    mg, ag = sorted(set(ms)), sorted(set(als))
    cell: dict[tuple[float, float], float] = {}
    for m, a, v in zip(ms, als, vs):
        if (m, a) in cell:
            raise ctx.err(f"table file '{name}': the point mach = {_fmt(m)}, alpha_deg = {_fmt(a)} "
                          "appears twice", key)
        cell[(m, a)] = v
    if len(cell) != len(mg) * len(ag):
        missing = next((m, a) for m in mg for a in ag if (m, a) not in cell)
        raise ctx.err(f"table file '{name}': a 2-D table must list every (mach, alpha_deg) pair; "
                      f"missing mach = {_fmt(missing[0])}, alpha_deg = {_fmt(missing[1])}", key)
    out = {k: v for k, v in columns.items() if k not in ("mach", "alpha_deg", tk.value_key)}
    out.update(mach=mg, alpha_deg=ag)
    out[tk.value_key] = [[cell[(m, a)] for a in ag] for m in mg]
    return out


def _read_eng(name: str, key: str, ctx) -> tuple[dict[str, list], float, float]:
    """RASP .eng file: ';' comments, a header ``name diameter_mm length_mm delays propellant_kg
    total_kg maker``, then ``time thrust`` pairs. Only the first motor of the file is read; a
    curve that does not start at t = 0 gets a (0, 0) point (the RASP convention)."""
    _, text = _table_file(name, key, ctx)
    header = None
    ts: list[float] = []
    fs: list[float] = []
    for lineno, line in enumerate(text.splitlines(), 1):
        body = line.split(";", 1)[0].strip()
        if not body:
            continue
        parts = body.split()
        if header is None:
            if len(parts) < 7:
                raise ctx.err(f"RASP file '{name}' line {lineno}: the header must read 'name "
                              "diameter_mm length_mm delays propellant_kg total_kg maker'", key)
            try:
                propellant_kg = float(parts[4])
                total_kg = float(parts[5])
            except ValueError:
                raise ctx.err(f"RASP file '{name}' line {lineno}: propellant and total mass in the "
                              "header must be numbers (kg)", key) from None
            header = parts
            continue
        try:
            nums = [float(p) for p in parts]
        except ValueError:
            if ts:
                break  # the header of a second motor: keep the first one
            raise ctx.err(f"RASP file '{name}' line {lineno}: expected 'time thrust', got '{body}'",
                          key) from None
        if len(nums) != 2:
            raise ctx.err(f"RASP file '{name}' line {lineno}: expected two numbers 'time thrust', "
                          f"got '{body}'", key)
        ts.append(nums[0])
        fs.append(nums[1])
    if header is None or not ts:
        raise ctx.err(f"RASP file '{name}' has no thrust curve", key)
    if ts[0] > 0:
        ts.insert(0, 0.0)
        fs.insert(0, 0.0)
    return {"time_s": ts, "thrust_N": fs}, propellant_kg, total_kg


def _table(value, kind: str, key: str, ctx) -> spec.Table:
    tk = _TABLES[kind]
    if isinstance(value, str):
        cols = _read_csv(value, tk, key, ctx)
        return _in_file(lambda: _table_from_columns(cols, tk, key, ctx), value)
    if isinstance(value, dict):
        return _table_from_columns(value, tk, key, ctx)
    raise ctx.err(f"expected a table {tk.example} or the name of a CSV file, got {_what(value)}", key)


def _in_file(build: Callable[[], spec.Table], name: str) -> spec.Table:
    try:
        return build()
    except InputError as exc:
        raise InputError(f"{exc.reason} (in table file '{name}')", file=exc.file, key=exc.key) from None


def _thrust_table(value, key, ctx) -> tuple[spec.Table, tuple[float, float] | None]:
    """The thrust table, and (propellant_kg, total_kg) of a RASP .eng header."""
    tk = _TABLES["thrust"]
    eng = None
    if isinstance(value, str) and value.lower().endswith(".eng"):
        cols, *eng = _read_eng(value, key, ctx)
        table = _in_file(lambda: _table_from_columns(cols, tk, key, ctx), value)
    else:
        table = _table(value, "thrust", key, ctx)
    if table.grid[0][0] < 0:
        raise ctx.err("thrust times are since ignition and must start at >= 0", f"{key}.time_s")
    if not np.any(table.values > 0):
        raise ctx.err("thrust is zero everywhere", f"{key}.thrust_N")
    return table, (tuple(eng) if eng is not None else None)
