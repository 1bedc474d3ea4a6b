"""``lhvts run [MISSION] [--set P=V]... [--json] [--out DIR] [--format csv|parquet] [--no-plots]
[--compare MISSION2]``: fly one mission, print its summary, write its files.

Writes into ``--out`` (default ``./lhvts-out/<mission name>/``): ``history.csv`` (or
``history.parquet``), ``summary.json``, ``events.json``, ``track.geojson`` and ``track.kml``
(ground track, events, impact and the mission's range-safety area; docs/geodesy.md) and, unless
``--no-plots``, the figures (``lhvts.plots.figures`` and ``ground_track.png``). With ``--compare B`` the second mission B (without the ``--set``
overrides, which apply to MISSION only) is flown too; its files and the overlay figures (both
missions on the same axes) go to ``<out>/compare-<B name>/``.

``--json`` prints exactly one JSON object on stdout: the summary (docs/mission-reference.md), plus
``"compare"`` (B's summary) with ``--compare``; nothing else goes to stdout, and NaN never
appears (values that do not occur are null). Without ``--json``: the readable table and where the
files were written.
"""

from __future__ import annotations

import contextlib
import re
import sys
from pathlib import Path

from lhvts.errors import InputError

_UNSAFE = re.compile(r"[\x00-\x1f/\\:*?\"<>|]")


def folder_name(name: str) -> str:
    """A mission name made safe as one folder name (no separators or control characters)."""
    s = _UNSAFE.sub("_", str(name)).strip().strip(".")
    return s or "mission"


def _events(traj, mission) -> list[dict]:
    """The event log, with the mission file's ``when`` / ``do`` for its own events and the state
    at each entry."""
    raw_events = (mission.raw or {}).get("event") if mission.raw else None
    out = []
    for e in traj.events:
        d = {"time_s": e["time_s"], "event": e["event"]}
        m = re.fullmatch(r"event\[(\d+)\]", str(e["event"]))
        if m and isinstance(raw_events, list) and int(m.group(1)) < len(raw_events):
            ev = raw_events[int(m.group(1))]
            if isinstance(ev, dict):
                for key in ("when", "after", "delay_s", "do"):
                    if key in ev:
                        d[key] = ev[key]
        if "note" in e:                    # e.g. a deploy of a disabled device
            d["note"] = e["note"]
        d.update({k: v for k, v in e.items() if k not in d})    # its state
        out.append(d)
    return out


def _mkdir(folder: Path) -> None:
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"cannot create the output folder: {exc.strerror or exc}",
                         key=f"--out {str(folder)!r}") from None


TRACK_GEOJSON = "track.geojson"
TRACK_KML = "track.kml"


def _write_geo(traj, mission, folder: Path, notes: list) -> list[Path]:
    """track.geojson and track.kml: ground track, events, impact, range-safety area."""
    from lhvts.io import geo
    features = geo.trajectory_features(traj, _events(traj, mission), mission.range_safety, notes)
    return [geo.write_geojson(folder / TRACK_GEOJSON, features),
            geo.write_kml(folder / TRACK_KML, features, name=f"{mission.name} ground track")]


def _ground_track(traj, mission, folder: Path, notes: list) -> list[Path]:
    """The ground-track figure (geoplots.GROUND_TRACK) with the events of the time plots
    (``plots.event_marks``), the apogee and the impact marked; none for a summary-only flight."""
    from lhvts import geoplots
    from lhvts.plots import event_marks
    if len(traj["time_s"]) == 0:
        notes.append(f"no {geoplots.GROUND_TRACK} for {mission.name}: no history recorded")
        return []
    summary = traj.summary()
    at = {}
    for e in traj.events:
        at.setdefault(e["time_s"], e)
    marks = []
    for t, label in event_marks(traj, mission):
        e = at.get(t)
        if e is not None:
            marks.append({"name": label, "latitude_deg": e.get("latitude_deg"),
                          "longitude_deg": e.get("longitude_deg")})
    for key in ("apogee", "impact"):
        p = summary.get(key) or {}
        marks.append({"name": key, "latitude_deg": p.get("latitude_deg"),
                      "longitude_deg": p.get("longitude_deg")})
    marks = _merge_close(marks, traj["latitude_deg"], traj["longitude_deg"])
    rs = mission.range_safety
    return [geoplots.ground_track(folder / geoplots.GROUND_TRACK, traj["latitude_deg"],
                                  traj["longitude_deg"], traj["altitude_m"], marks,
                                  title=f"{mission.name}: ground track",
                                  polygon=rs.polygon if rs is not None else None,
                                  polygon_name=rs.label if rs is not None else None)]


def _merge_close(marks: list[dict], lat, lon, fraction: float = 0.03) -> list[dict]:
    """Marks closer than ``fraction`` of the track's extent to the previous kept one share its
    label (the boost events of a sounding rocket lie within a few km of the launch)."""
    import math

    import numpy as np
    ok = np.isfinite(lat) & np.isfinite(lon)
    span = max(float(np.ptp(lat[ok])), float(np.ptp(lon[ok])), 1e-9) if ok.any() else 1e-9
    out: list[dict] = []
    for m in marks:
        la, lo = m["latitude_deg"], m["longitude_deg"]
        if la is None or lo is None or not (math.isfinite(la) and math.isfinite(lo)):
            continue
        if out and math.hypot(la - out[-1]["latitude_deg"],
                              lo - out[-1]["longitude_deg"]) < fraction * span:
            out[-1] = {**out[-1], "name": f"{out[-1]['name']}, {m['name']}"}
        else:
            out.append(dict(m))
    return out


def _write_run(traj, mission, folder: Path, fmt: str, overrides=(), notes=None) -> list[Path]:
    from lhvts.io import output

    _mkdir(folder)
    meta = output.metadata_for(mission)
    meta["source"] = mission.source or ""
    if overrides:
        meta["overrides"] = list(overrides)
    try:
        paths = [output.write_history(traj, folder / f"history.{fmt}", fmt, meta),
                 output.write_json(traj.summary() | {"events": _events(traj, mission)},
                                   folder / "summary.json"),
                 output.write_json(_events(traj, mission), folder / "events.json")]
        paths += _write_geo(traj, mission, folder, notes if notes is not None else [])
    except OSError as exc:
        raise InputError(f"cannot write the output files: {exc.strerror or exc}",
                         key=f"--out {str(folder)!r}") from None
    return paths


def main(args) -> int:
    from lhvts.io import output

    as_json = bool(getattr(args, "json", False))
    overrides = list(getattr(args, "overrides", None) or [])
    fmt = getattr(args, "format", None) or "csv"
    if fmt == "parquet":
        from lhvts.extras import require
        require("parquet", key="--format parquet")
    plots = not getattr(args, "no_plots", False)
    compare = getattr(args, "compare", None)
    real_stdout = sys.stdout

    # In --json mode stdout carries the one JSON object only: anything else that would print
    # (a library's notice) goes to stderr.
    redirect = contextlib.redirect_stdout(sys.stderr) if as_json else contextlib.nullcontext()
    with redirect:
        from lhvts.commands.common import usable_out_dir
        from lhvts.flight import simulate
        from lhvts.input import load_mission

        # every input (missions, --out) is checked before any compilation or flight
        allow = bool(getattr(args, "allow_code", False))
        mission = load_mission(args.mission, overrides, allow_code=allow)
        other_mission = load_mission(compare, allow_code=allow) if compare else None
        out_dir = Path(args.out) if getattr(args, "out", None) else \
            Path("lhvts-out") / folder_name(mission.name)
        usable_out_dir(out_dir)
        traj = simulate(mission)
        other = (other_mission, simulate(other_mission)) if compare else None

        notes: list[str] = []
        written = _write_run(traj, mission, out_dir, fmt, overrides, notes)
        cmp_dir = None
        if other is not None:
            cmp_dir = out_dir / f"compare-{folder_name(other[0].name)}"
            written += _write_run(other[1], other[0], cmp_dir, fmt, notes=notes)
        if plots:
            written += _figures(traj, mission, other, out_dir, cmp_dir, overrides, notes)

    summary = traj.summary()
    summary["events"] = _events(traj, mission)     # with the file's when / do
    for text in summary.get("warnings", []):
        sys.stderr.write(f"lhvts: warning: {mission.name}: {text}\n")
    if as_json:     # stdout carries the JSON object only
        for text in dict.fromkeys(notes):
            sys.stderr.write(f"lhvts: note: {text}\n")
    if as_json:
        if other is not None:
            summary["compare"] = other[1].summary()
            summary["compare"]["events"] = _events(other[1], other[0])
        real_stdout.write(output.dumps(summary) + "\n")
        real_stdout.flush()
        return 0

    _print_report(summary, other, notes, written, out_dir)
    return 0


def _figures(traj, mission, other, out_dir: Path, cmp_dir, overrides, notes) -> list[Path]:
    """The run's figures and ground track, and with --compare the overlay of both missions."""
    from lhvts import plots as P
    written = P.figures([traj], out_dir, window=mission.window, missions=[mission], notes=notes)
    written += _ground_track(traj, mission, out_dir, notes)
    if other is None:
        return written
    written += _ground_track(other[1], other[0], cmp_dir, notes)
    label_a = mission.name
    if overrides:
        label_a += " (" + ", ".join(overrides) + ")"
    label_b = other[0].name
    if label_b == label_a:
        label_a, label_b = label_a + " (A)", label_b + " (B)"
    written += P.figures([traj, other[1]], cmp_dir, window=mission.window or other[0].window,
                         labels=[label_a, label_b], missions=[mission, other[0]], notes=notes)
    return written


def _print_report(summary, other, notes, written, out_dir: Path) -> None:
    """The readable summary (and the compared mission's), the notes and the files written."""
    from lhvts.io import output
    print(output.summary_table(summary))
    if other is not None:
        print()
        print(output.summary_table(other[1].summary() | {"events": _events(other[1], other[0])}))
    print()
    for text in dict.fromkeys(notes):
        print(f"note: {text}")
    print(f"wrote {len(written)} files to {out_dir}/")
    for p in written:
        try:
            shown = p.relative_to(out_dir)
        except ValueError:
            shown = p
        print(f"  {shown}")
