"""Output files (lhvts.io.output): atomic writes, the CSV / Parquet time history with its metadata,
strict JSON, and the readable summary table.

Truth source: the contract of docs/mission-reference.md (JSON without NaN, values that do not
occur are null / printed as a dash) and the POSIX rename semantics of os.replace.
"""

from __future__ import annotations

import json
import math
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

from lhvts.io import output
from lhvts.io.output import DASH, atomic_open, summary_table, write_history, write_json


def _fake_traj(n=5):
    t = np.linspace(0.0, 1.0, n)
    alpha = np.full(n, 0.5)
    alpha[0] = np.nan
    return SimpleNamespace(
        mission_name="fake",
        columns={"time_s": t, "phase": np.array(["ramp"] + ["free"] * (n - 1), dtype=object),
                 "stage": np.arange(n, dtype=np.int64), "alpha_deg": alpha,
                 "altitude_m": 1000.0 * t})


META = {"mission": "fake", "lhvts_version": "0.0-test", "input_hash": "abc123",
        "created_utc": "2024-01-01T00:00:00Z"}


def _leftovers(folder):
    return sorted(p.name for p in folder.iterdir() if p.name.endswith(".tmp"))


# ---------------------------------------------------------------------------------------------
# Atomic writes

def test_atomic_write_replaces_and_leaves_no_temporary_file(tmp_path):
    p = tmp_path / "a.txt"
    p.write_text("old\n")
    with atomic_open(p, "w") as f:
        f.write("new\n")
    assert p.read_text() == "new\n"
    assert _leftovers(tmp_path) == []
    assert sorted(q.name for q in tmp_path.iterdir()) == ["a.txt"]


@pytest.mark.parametrize("exc", [RuntimeError, KeyboardInterrupt])
def test_atomic_write_that_raises_midway_keeps_the_previous_file(tmp_path, exc):
    p = tmp_path / "a.txt"
    p.write_text("previous content\n")
    with pytest.raises(exc):
        with atomic_open(p, "w") as f:
            f.write("half of the new")
            f.flush()
            raise exc("interrupted")
    assert p.read_text() == "previous content\n"
    assert _leftovers(tmp_path) == []


def test_atomic_write_that_raises_midway_creates_nothing(tmp_path):
    p = tmp_path / "new.json"
    with pytest.raises(RuntimeError):
        with atomic_open(p, "w") as f:
            f.write("{")
            raise RuntimeError("boom")
    assert list(tmp_path.iterdir()) == []


def test_parquet_writer_failing_midway_keeps_the_previous_history(tmp_path, monkeypatch):
    import pyarrow.parquet as pq

    p = tmp_path / "history.parquet"
    write_history(_fake_traj(), p, "parquet", META)
    before = p.read_bytes()

    def broken(table, where, *a, **k):
        where.write(b"PAR1 half a file")
        raise OSError("disk full")

    monkeypatch.setattr(pq, "write_table", broken)
    with pytest.raises(OSError):
        write_history(_fake_traj(9), p, "parquet", META)
    assert p.read_bytes() == before
    assert _leftovers(tmp_path) == []


def test_written_files_get_the_usual_permissions(tmp_path):
    import os
    p = write_json({"a": 1}, tmp_path / "x.json")
    mask = os.umask(0)
    os.umask(mask)
    assert (p.stat().st_mode & 0o777) == (0o666 & ~mask)


# ---------------------------------------------------------------------------------------------
# JSON

def test_write_json_has_no_nan(tmp_path):
    p = write_json({"a": float("nan"), "b": [np.float64(np.inf), np.int64(3)], "c": None,
                    "d": (1.5, np.nan)}, tmp_path / "s.json")
    text = p.read_text()
    assert "NaN" not in text and "Infinity" not in text
    assert json.loads(text) == {"a": None, "b": [None, 3], "c": None, "d": [1.5, None]}


# ---------------------------------------------------------------------------------------------
# The time history

def test_csv_history_has_metadata_header_and_columns(tmp_path):
    p = write_history(_fake_traj(), tmp_path / "history.csv", "csv", META)
    lines = p.read_text().splitlines()
    assert lines[:4] == ["# mission: fake", "# lhvts_version: 0.0-test", "# input_hash: abc123",
                         "# created_utc: 2024-01-01T00:00:00Z"]
    assert lines[4] == "time_s,phase,stage,alpha_deg,altitude_m"
    df = pd.read_csv(p, comment="#")
    assert list(df.columns) == ["time_s", "phase", "stage", "alpha_deg", "altitude_m"]
    assert len(df) == 5 and math.isnan(df["alpha_deg"][0]) and df["phase"][0] == "ramp"
    np.testing.assert_array_equal(df["time_s"].to_numpy(), np.linspace(0.0, 1.0, 5))  # round trip
    assert output.read_history_metadata(p) == META


def test_parquet_history_has_metadata_in_the_schema(tmp_path):
    import pyarrow.parquet as pq

    p = write_history(_fake_traj(), tmp_path / "history.parquet", "parquet", META)
    md = pq.read_schema(p).metadata
    assert md[b"mission"] == b"fake" and md[b"input_hash"] == b"abc123"
    df = pd.read_parquet(p)
    assert list(df.columns) == ["time_s", "phase", "stage", "alpha_deg", "altitude_m"]
    assert df.attrs == META
    assert output.read_history_metadata(p) == META


def test_unknown_history_format_is_refused(tmp_path):
    with pytest.raises(ValueError):
        write_history(_fake_traj(), tmp_path / "h.xlsx", "xlsx", META)
    assert list(tmp_path.iterdir()) == []


def test_metadata_for_a_mission():
    import lhvts
    from lhvts.input import input_hash, load_mission

    m = load_mission("vsb30-v07")
    md = output.metadata_for(m)
    assert set(md) == {"mission", "lhvts_version", "input_hash", "created_utc"}
    assert md["mission"] == m.name and md["lhvts_version"] == lhvts.__version__
    assert md["input_hash"] == input_hash(m) and len(md["input_hash"]) == 64
    assert md["created_utc"].endswith("Z")
    m2 = load_mission("vsb30-v07", ["launch.elevation_deg=85"])
    assert output.metadata_for(m2)["input_hash"] != md["input_hash"]


# ---------------------------------------------------------------------------------------------
# The readable summary

def _summary():
    return {
        "mission": "demo",
        "apogee": {"altitude_m": 252900.0, "time_s": 261.0, "downrange_m": 76600.0},
        "impact": {"time_s": None, "downrange_m": None},
        "max_dynamic_pressure_ascent": {"value_Pa": 143500.0, "time_s": 24.7, "altitude_m": 10970.0},
        "max_dynamic_pressure_descent": {"value_Pa": None, "time_s": None, "altitude_m": None},
        "max_mach_ascent": {"value": 6.76, "time_s": 65.7, "altitude_m": 80000.0},
        "max_mach_descent": {"value": None, "time_s": None, "altitude_m": None},
        "final": {"time_s": 300.0, "altitude_m": 250000.0, "downrange_m": 90000.0,
                  "velocity_east_mps": 800.0, "velocity_up_mps": -300.0, "mass_kg": 400.0},
        "rail_exit": {"time_s": 0.76, "speed_mps": None},
        "burnouts": {"S31": {"time_s": 13.5, "altitude_m": 3980.0, "speed_air_mps": 478.5,
                             "mach": 1.47, "downrange_m": 490.0, "mass_kg": 1950.0}},
        "window": {"descent": None, "mach_at_altitude_max": None},
        "cost": {"steps": 50903, "rhs_calls": 208795, "engine_s": 0.0488, "method": "rk4"},
    }


def _row(table, label):
    return next(line for line in table.splitlines() if line.strip().startswith(label))


def test_summary_table_prints_a_dash_for_none_never_zero():
    t = summary_table(_summary())
    assert t.splitlines()[0] == "mission: demo"
    for label in ("max q descent", "max Mach descent", "impact"):
        row = _row(t, label)
        assert DASH in row, row
        assert not any(ch.isdigit() for ch in row), row
    assert DASH in _row(t, "rail exit")
    assert "does not occur" in _row(t, "activation window")
    assert "252.90" in _row(t, "apogee") and "76.60" in _row(t, "apogee")
    assert "143.5 kPa" in _row(t, "max q ascent")
    assert "48.8 ms" in t and "50 903 steps" in t


def test_summary_table_window_and_columns_align():
    s = _summary()
    s["window"]["descent"] = {"altitude_top_m": 29880.0, "altitude_bottom_m": 16810.0,
                              "time_start_s": 482.7, "time_end_s": 489.3}
    t = summary_table(s)
    assert "29.88" in t and "16.81" in t and "482.70" in t and "489.30" in t
    rows = [ln for ln in t.splitlines()[1:] if not ln.startswith("  cost")]
    header = rows[0]
    end = header.index("time s") + len("time s")
    # numbers in the time column end where its header ends
    assert _row(t, "apogee")[end - 6:end] == "261.00"


def test_summary_table_of_nothing_is_all_dashes():
    t = summary_table({})
    assert DASH in t
    assert not any(ch.isdigit() for ch in t)
