"""Mission files and built-in missions: locate, read TOML, apply overrides, hash the inputs."""

from __future__ import annotations

import hashlib
import json
import tomllib
from pathlib import Path
from typing import Any, Iterable, Mapping

from lhvts import spec
from lhvts.errors import InputError
from lhvts.input.build import mission_from_dict
from lhvts.input.context import _did_you_mean
from lhvts.input.paths import apply_overrides


BUILTIN_DIR = Path(__file__).resolve().parent.parent / "builtin"
DEFAULT_MISSION = "vsb30-v07"
# ---------------------------------------------------------------------------------------------
# Files and built-in missions

def builtin_path(name: str) -> Path:
    """Path of the built-in mission file ``name``; InputError (with did-you-mean) if unknown."""
    p = BUILTIN_DIR / f"{name}.toml"
    if isinstance(name, str) and "/" not in name and "\\" not in name and p.is_file():
        return p
    names = sorted(q.stem for q in BUILTIN_DIR.glob("*.toml"))
    raise InputError(f"no built-in mission named '{name}'{_did_you_mean(str(name), names)} "
                     f"(built-in missions: {', '.join(names)})")


def builtin_missions() -> dict[str, tuple[Path, str]]:
    """Built-in missions: name -> (file path, one-line description)."""
    out = {}
    for p in sorted(BUILTIN_DIR.glob("*.toml")):
        try:
            m = tomllib.loads(p.read_text(encoding="utf-8")).get("mission", {})
        except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError):
            m = {}
        text = ""
        if isinstance(m, dict):
            text = m.get("description") or m.get("name") or ""
        line = next((ln.strip() for ln in str(text).splitlines() if ln.strip()), "")
        out[p.stem] = (p, line)
    return out


def _locate(source) -> tuple[Path, str]:
    """(path, label for messages) of a mission file path or built-in name."""
    s = str(source)
    as_path = isinstance(source, Path) or "/" in s or "\\" in s or s.lower().endswith(".toml")
    p = Path(s).expanduser()
    if p.is_file():
        return p, s
    if not as_path and (BUILTIN_DIR / f"{s}.toml").is_file():
        return BUILTIN_DIR / f"{s}.toml", f"<{s}>"
    if p.is_dir():
        raise InputError("cannot read mission file: it is a folder", file=s)
    if as_path:
        raise InputError("cannot read mission file: no such file", file=s)
    names = sorted(q.stem for q in BUILTIN_DIR.glob("*.toml"))
    raise InputError(f"no such mission file, and no built-in mission named '{s}'"
                     f"{_did_you_mean(s, names)} (built-in missions: {', '.join(names)})", file=s)


def _read_toml(path: Path, label: str) -> dict:
    try:
        text = path.read_bytes().decode("utf-8-sig")   # a leading BOM (Windows editors) is dropped
    except OSError as exc:
        raise InputError(f"cannot read mission file: {exc.strerror or exc}", file=label) from None
    except UnicodeDecodeError as exc:
        raise InputError(f"the mission file is not UTF-8 text ({exc.reason} at byte {exc.start})",
                         file=label) from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"TOML syntax error: {exc}", file=label) from None


def load_mission(source: str | Path, overrides: Iterable[str] | Mapping[str, Any] = (), *,
                 allow_code: bool = False) -> spec.Mission:
    """Read and validate a mission: ``source`` is a TOML file path or a built-in mission name.

    ``overrides`` are ``"PATH=VALUE"`` strings (``--set``) or a dict {path: value}, applied to
    the raw TOML before validation. ``allow_code``: the mission's ``[[routine]]`` files may run
    (``--allow-code``); without it a mission naming routine files is refused (InputError).
    """
    path, label = _locate(source)
    raw = apply_overrides(_read_toml(path, label), overrides, file=label)
    return mission_from_dict(raw, source=str(path), base_dir=path.parent, label=label,
                             allow_code=allow_code)
# ---------------------------------------------------------------------------------------------
# Hash of the inputs

def _file_refs(raw: Mapping) -> list[tuple[str, str]]:
    """(key, file name) of every table given as a file."""
    refs = []
    env = raw.get("environment")
    if isinstance(env, dict) and isinstance(env.get("wind"), str):
        refs.append(("environment.wind", env["wind"]))
    if isinstance(env, dict) and isinstance(env.get("sounding"), str):
        refs.append(("environment.sounding", env["sounding"]))
    if isinstance(raw.get("pitch_program"), str):
        refs.append(("pitch_program", raw["pitch_program"]))
    stages = raw.get("stage")
    for i, st in enumerate(stages if isinstance(stages, list) else []):
        if not isinstance(st, dict):
            continue
        for sub, keys in (("motor", ("thrust", "propellant_remaining")), ("aero", ("cd", "cl", "cd_power_on"))):
            d = st.get(sub)
            if isinstance(d, dict):
                refs.extend((f"stage[{i}].{sub}.{k}", d[k]) for k in keys if isinstance(d.get(k), str))
        configs = st.get("aero_config")
        for j, d in enumerate(configs if isinstance(configs, list) else []):
            if isinstance(d, dict):
                refs.extend((f"stage[{i}].aero_config[{j}].{k}", d[k])
                            for k in ("cd", "cl", "cd_power_on") if isinstance(d.get(k), str))
    routines = raw.get("routine")
    for i, r in enumerate(routines if isinstance(routines, list) else []):
        if isinstance(r, dict) and isinstance(r.get("file"), str):
            refs.append((f"routine[{i}].file", r["file"]))
    return refs


def input_hash(raw: Mapping | spec.Mission, *, base_dir: Path | None = None) -> str:
    """sha256 (hex) of a canonical JSON of the raw mission dict plus the bytes of every table
    file it references (relative to ``base_dir``: default the Mission's folder or the working
    directory). Accepts the raw dict or a Mission."""
    if isinstance(raw, spec.Mission):
        if base_dir is None and raw.source:
            base_dir = Path(raw.source).parent
        raw = raw.raw or {}
    base = Path(base_dir) if base_dir is not None else Path.cwd()
    h = hashlib.sha256()
    h.update(json.dumps(raw, sort_keys=True, separators=(",", ":"), default=str).encode())
    for key, name in sorted(_file_refs(raw)):
        p = Path(name).expanduser()
        p = p if p.is_absolute() else base / p
        try:
            data = p.read_bytes()
        except OSError:
            data = b"<missing>"
        h.update(f"\0{key}\0{name}\0".encode())
        h.update(hashlib.sha256(data).digest())
    return h.hexdigest()
