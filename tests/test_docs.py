"""The documentation (docs/, README.md, mkdocs.yml) agrees with the code and stands alone.

These are documentation tests, not physics tests. What each one checks, and against what:

- the mission-file reference page is exactly what ``lhvts.io.reference.render()`` makes from the
  validator's schema today (a changed schema makes the checked-in page stale), and the
  generator has a description for every schema entry;
- every relative link of README.md and docs/*.md resolves to a file inside the repository (and
  its anchor to a heading there), and nothing in README, docs or the built-in missions points
  to the team's notes outside the repository;
- ``mkdocs build --strict`` succeeds;
- the tutorial quotes its mission file verbatim, and its commands and Python blocks run in an
  empty folder (exit 0, no traceback, outputs with the numbers the tutorial shows);
- the Python blocks of the API page run; the command-line page names every option of every
  command; the VSB-30 page shows the current reproduction table.
"""

from __future__ import annotations

import json
import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import clirun

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
REGENERATE = "python -m lhvts.io.reference > docs/mission-reference.md"

TEAM_NOTES = "shared" + "/"      # the team's notes folder beside a checkout (not in a clone)

def _pages() -> list[Path]:
    return [ROOT / "README.md"] + sorted(DOCS.rglob("*.md"))


def _without_code(text: str) -> str:
    """Markdown text with fenced blocks and inline code removed (links there are not links)."""
    text = re.sub(r"^(```|~~~).*?^\1[^\n]*$", "", text, flags=re.S | re.M)
    return re.sub(r"`[^`\n]*`", "", text)


def _fences(text: str, info: str) -> list[str]:
    return re.findall(rf"^```{info}\n(.*?)^```", text, re.S | re.M)


def _anchors(path: Path) -> set[str]:
    """Heading ids as MkDocs makes them (Python-Markdown's toc slugify on the heading text)."""
    from markdown.extensions.toc import slugify

    ids = set()
    for line in _without_fences(path.read_text(encoding="utf-8")).splitlines():
        m = re.match(r"^#{1,6}\s+(.*?)\s*#*\s*$", line)
        if m:
            heading = re.sub(r"[`*_]|\[([^\]]*)\]\([^)]*\)", lambda g: g.group(1) or "", m.group(1))
            ids.add(slugify(heading, "-"))
    return ids


def _without_fences(text: str) -> str:
    return re.sub(r"^(```|~~~).*?^\1[^\n]*$", "", text, flags=re.S | re.M)


# ---------------------------------------------------------------------------------------------
# (a) the generated reference


def test_reference_page_is_generated_from_the_current_schema():
    """Oracle: lhvts.io.reference.render() on the schema of lhvts.input as it is now."""
    from lhvts.io.reference import render

    page = DOCS / "mission-reference.md"
    assert page.is_file(), f"docs/mission-reference.md is missing: generate it with `{REGENERATE}`"
    assert page.read_text(encoding="utf-8") == render(), (
        f"docs/mission-reference.md is stale (the mission schema changed): regenerate it with "
        f"`{REGENERATE}` and commit it")


def test_reference_module_prints_the_page():
    """Oracle: render(); `python -m lhvts.io.reference` is the regenerate command."""
    from lhvts.io.reference import render

    out = subprocess.run([sys.executable, "-m", "lhvts.io.reference"], capture_output=True,
                         text=True, timeout=120, cwd=ROOT)
    assert out.returncode == 0, out.stderr
    assert out.stdout == render()


def test_reference_describes_every_schema_entry_and_nothing_else():
    """Oracle: the validator's schema objects (lhvts.input); a key, section, condition or
    action without a description (or a description of one that no longer exists) fails."""
    from lhvts.input.schema import (
        _ACTION_FORMS, _COND_FORMS, _COND_NUMBER, _COND_PLAIN, _COND_QUANTITY, _COND_STAGE,
        _SCHEMA, _TOP_KEYS)
    from lhvts.io import reference as R

    keys = {(s, k) for s, ks in _SCHEMA.items() for k in ks}
    assert keys - set(R.KEYS) == set(), "add descriptions to lhvts/io/reference_text.py KEYS"
    assert set(R.KEYS) - keys == set(), "remove stale entries from lhvts/io/reference_text.py KEYS"
    assert set(_TOP_KEYS) | set(_SCHEMA) == set(R.SECTIONS)
    conditions = (set(_COND_PLAIN) | set(_COND_STAGE) | set(_COND_NUMBER)
                  | set(_COND_QUANTITY))
    assert conditions == set(R.CONDITIONS)
    assert {f.split(":", 1)[0] for f in _ACTION_FORMS} == set(R.ACTIONS)
    page = R.render()
    for sec, key in keys:
        assert f"| `{key}` |" in page, (sec, key)
    for form in _COND_FORMS:
        assert f"`{form}`" in page, form


def test_reference_units_and_defaults_come_from_the_schema():
    """Oracle: spec's dataclass defaults and the key suffixes; spot checks of rendered rows."""
    from lhvts.io.reference import render

    page = render()
    assert ("| `elevation_deg` | number | deg | `86.0` | > 0 and <= 90 | - | "
            "`launch.elevation_deg` |") in page
    assert "| `radius_m` | number | m | `6378137.0` | > 0 | `earth = \"sphere\"` |" in page
    assert "| `isp_g0_mps2` | number | m/s^2 | `9.80665` | > 0 | `isp_s` given |" in page
    assert "| `inert_mass_kg` | number | kg | **required** | > 0 |" in page
    assert "| `apogee.altitude_m` | number | yes |" in page


def test_documented_dispersion_forms_validate():
    """Oracle: the validator (mission_from_dict) accepts each form the reference documents and
    rejects an undocumented key."""
    from lhvts.errors import InputError
    from lhvts.input import mission_from_dict

    base = {"stage": [{"name": "a", "inert_mass_kg": 10.0,
                       "aero": {"reference_area_m2": 1.0, "cd": {"mach": [0.0], "value": [0.3]}}}]}
    for form in ({"sigma": 0.1}, {"sigma": 0.1, "mean": 85.0}, {"uniform": [84.0, 88.0]},
                 {"sigma": 0.1, "low": 85.0, "high": 87.0}):
        m = mission_from_dict({**base, "dispersion": {"launch.elevation_deg": form}})
        assert m.dispersion[0][0] == "launch.elevation_deg"
    with pytest.raises(InputError):
        mission_from_dict({**base, "dispersion": {"launch.elevation_deg": {"spread": 1.0}}})


# ---------------------------------------------------------------------------------------------
# (b) links, and no pointers outside the repository


def test_relative_links_resolve_inside_the_repository():
    """Oracle: the file system of this repository and the pages' own headings."""
    problems = []
    for page in _pages():
        text = _without_code(page.read_text(encoding="utf-8"))
        for target in re.findall(r"\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)", text):
            if re.match(r"^[a-z][a-z0-9+.-]*:", target):      # http:, https:, mailto: ...
                continue
            file_part, _, anchor = target.partition("#")
            dest = (page.parent / file_part).resolve() if file_part else page
            where = f"{page.relative_to(ROOT)} -> {target}"
            if ROOT not in dest.parents and dest != ROOT:
                problems.append(f"{where}: outside the repository")
            elif not dest.exists():
                problems.append(f"{where}: no such file")
            elif anchor and dest.suffix == ".md" and anchor not in _anchors(dest):
                problems.append(f"{where}: no heading with id '{anchor}' in {dest.name}")
    assert not problems, "\n".join(problems)


def test_docs_links_stay_inside_docs():
    """Oracle: MkDocs serves docs/ only, so a docs page may link only to files inside docs/."""
    for page in sorted(DOCS.rglob("*.md")):
        text = _without_code(page.read_text(encoding="utf-8"))
        for target in re.findall(r"\]\(\s*([^)\s]+)", text):
            if re.match(r"^[a-z][a-z0-9+.-]*:", target) or target.startswith("#"):
                continue
            dest = (page.parent / target.partition("#")[0]).resolve()
            assert DOCS in dest.parents, f"{page.relative_to(ROOT)} links outside docs/: {target}"


def _standalone_files() -> list[Path]:
    files = [ROOT / "README.md", ROOT / "mkdocs.yml"]
    files += [p for p in DOCS.rglob("*") if p.is_file()]
    files += sorted((ROOT / "src" / "lhvts" / "builtin").glob("*"))
    return [p for p in files if p.is_file()]


def test_nothing_points_to_the_team_notes_outside_the_repository():
    """Oracle: a clone has no folder of team notes beside it; README, docs and the built-in
    missions must not send readers there (nor to 'model.md section N' style notes)."""
    for path in _standalone_files():
        text = path.read_text(encoding="utf-8", errors="replace")
        rel = path.relative_to(ROOT)
        assert TEAM_NOTES not in text, f"{rel} mentions {TEAM_NOTES}"
        if path.suffix == ".toml":   # the built-in missions cite docs/<page>.md, never a bare note
            assert not re.search(r"(?<!docs/)\b(model|vsb30|mission-format)\.md", text), \
                f"{rel} cites a notes file instead of docs/<page>.md"


def test_code_and_tests_cite_the_repository_docs_not_the_team_notes():
    """Oracle: the same rule for comments and docstrings: every .py file of src/, tests/ and
    benchmarks/ cites docs/<page>.md, never the team's notes folder or a bare notes file."""
    bare = re.compile(r"(?<![\w/])(model|vsb30|mission-format|atmosphere|style)\.md")
    for folder in ("src", "tests", "benchmarks"):
        for path in sorted((ROOT / folder).rglob("*.py")):
            text = path.read_text(encoding="utf-8", errors="replace")
            rel = path.relative_to(ROOT)
            assert TEAM_NOTES not in text, f"{rel} mentions {TEAM_NOTES}"
            # these link docs pages (the reference page's texts, the docs test)
            if path.name not in ("reference.py", "reference_text.py", "test_docs.py"):
                assert not bare.search(text), f"{rel} cites a notes file: {bare.search(text)[0]}"


def test_docs_files_named_by_builtin_missions_exist():
    """Oracle: the repository's docs/ folder; the built-in missions cite docs/<page>.md."""
    cited = 0
    for path in sorted((ROOT / "src" / "lhvts" / "builtin").glob("*.toml")):
        for name, anchor in re.findall(r"docs/([\w./-]+\.md)(?:#([\w-]+))?",
                                       path.read_text(encoding="utf-8")):
            cited += 1
            assert (DOCS / name).is_file(), f"{path.name} cites docs/{name}, which does not exist"
            if anchor:
                assert anchor in _anchors(DOCS / name), f"{path.name}: docs/{name}#{anchor}"
    assert cited >= 2


# ---------------------------------------------------------------------------------------------
# (c) the site builds


def test_mkdocs_build_strict(tmp_path):
    """Oracle: MkDocs itself in strict mode (broken links, missing nav pages and anchors are
    errors)."""
    try:
        import material  # noqa: F401  (mkdocs-material, the theme)
        import mkdocs  # noqa: F401
    except ImportError:
        pytest.fail("mkdocs and mkdocs-material are in the test extra: pip install '.[test]'")
    site = tmp_path / "site"
    env = {**os.environ, "NO_MKDOCS_2_WARNING": "1"}     # mkdocs-material's banner, not a warning
    out = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "-f",
                          str(ROOT / "mkdocs.yml"), "-d", str(site)],
                         capture_output=True, text=True, timeout=300, cwd=ROOT, env=env)
    assert out.returncode == 0, out.stdout + out.stderr
    for page in ("index.html", "tutorial/index.html", "mission-reference/index.html",
                 "model/index.html", "vsb30/index.html", "cli/index.html", "api/index.html",
                 "examples/first_mission.toml"):
        assert (site / page).is_file(), page


# ---------------------------------------------------------------------------------------------
# (d) the tutorial runs


TUTORIAL = DOCS / "tutorial.md"
EXAMPLE = DOCS / "examples" / "first_mission.toml"


def test_tutorial_quotes_its_mission_file():
    """Oracle: docs/examples/first_mission.toml, byte for byte."""
    blocks = _fences(TUTORIAL.read_text(encoding="utf-8"), "toml")
    assert blocks and blocks[0] == EXAMPLE.read_text(encoding="utf-8")


def _lhvts(cmd: str, cwd: Path) -> subprocess.CompletedProcess:
    argv = shlex.split(cmd)
    assert argv[0] == "lhvts", cmd
    env = {**os.environ, "MPLBACKEND": "Agg"}
    return clirun.run([sys.executable, "-m", "lhvts", *argv[1:]], capture_output=True,
                      text=True, timeout=600, cwd=cwd, env=env)


def test_tutorial_commands_run(tmp_path, monkeypatch):
    """Oracle: the tutorial's own text. Its shell and Python blocks run in document order in an
    empty folder holding first_mission.toml; each command exits 0 without a traceback, and the
    files and numbers the tutorial describes are there."""
    text = TUTORIAL.read_text(encoding="utf-8")
    shutil.copy(EXAMPLE, tmp_path / "first_mission.toml")
    blocks = re.findall(r"^```(shell|python)\n(.*?)^```", text, re.S | re.M)
    commands = []
    for kind, body in blocks:
        if kind == "shell":
            for line in body.replace("\\\n", " ").splitlines():
                line = line.strip()
                if line and not line.startswith("#"):
                    out = _lhvts(line, tmp_path)
                    assert out.returncode == 0, f"{line}\n{out.stderr}"
                    assert "Traceback" not in out.stderr, f"{line}\n{out.stderr}"
                    commands.append((line, out))
        else:
            monkeypatch.chdir(tmp_path)
            exec(compile(body, "tutorial.md", "exec"), {})
    names = [c.split()[1] for c, _ in commands]
    assert names == ["run", "run", "sweep", "montecarlo", "run", "run"], names
    # (the fifth: vsb30-alcantara; the sixth: vsb30-scramjet)

    # the first run: the summary table the tutorial shows
    run_out = commands[0][1].stdout
    shown = re.search(r"```text\n(mission: first-mission.*?)```", text, re.S).group(1)
    apo_shown = [float(x) for x in re.search(r"apogee\s+([\d.]+)\s+([\d.]+)\s+([\d.]+)", shown).groups()]
    apo_run = [float(x) for x in re.search(r"apogee\s+([\d.]+)\s+([\d.]+)\s+([\d.]+)", run_out).groups()]
    assert apo_run == pytest.approx(apo_shown, rel=0.01), (apo_run, apo_shown)
    # the --json run (80 deg) wrote the summary the tutorial describes
    summary = json.loads(commands[1][1].stdout)
    assert summary["mission"] == "first-mission"
    assert summary["apogee"]["altitude_m"] == pytest.approx(46.1e3, rel=0.01)
    assert summary["impact"]["downrange_m"] == pytest.approx(35e3, rel=0.02)
    assert json.loads((tmp_path / "lhvts-out/first-mission/summary.json").read_text()) == summary
    # the sweep: five elevations, range falling as elevation rises, the table shown
    sweep_csv = (tmp_path / "lhvts-out/first-mission-sweep/sweep.csv").read_text().splitlines()
    assert len(sweep_csv) == 1 + 5
    shown_rows = re.findall(r"^\s+(8\d)\s+([\d.]+)\s+([\d.]+)", text, re.M)
    run_rows = re.findall(r"^\s+(8\d)\s+([\d.]+)\s+([\d.]+)", commands[2][1].stdout, re.M)
    assert len(shown_rows) == len(run_rows) == 5
    for (e1, a1, r1), (e2, a2, r2) in zip(shown_rows, run_rows):
        assert e1 == e2 and float(a1) == pytest.approx(float(a2), rel=0.01)
        assert float(r1) == pytest.approx(float(r2), rel=0.01)
    # the Monte Carlo: 200 flights, none failed, the impact spread the text quotes
    stats = json.loads((tmp_path / "lhvts-out/first-mission-montecarlo/statistics.json").read_text())
    assert stats["runs"] == 200 and stats["failed_runs"] == 0
    assert stats["impact_downrange_m"]["mean"] == pytest.approx(21.4e3, rel=0.03)
    assert 1.0e3 < stats["impact_downrange_m"]["std"] < 3.0e3
    assert (tmp_path / "lhvts-out/first-mission/history.csv").is_file()
    # section 5: vsb30-alcantara in 3-D, the table shown and the ground-track files
    shown = re.search(r"```text\n(mission: vsb30-alcantara.*?)```", text, re.S).group(1)
    apo = r"apogee\s+([\d.]+)\s+([\d.]+)\s+([\d.]+)"
    apo_shown = [float(x) for x in re.search(apo, shown).groups()]
    apo_run = [float(x) for x in re.search(apo, commands[4][1].stdout).groups()]
    assert apo_run == pytest.approx(apo_shown, rel=0.01), (apo_run, apo_shown)
    for name in ("track.geojson", "track.kml", "ground_track.png"):
        assert (tmp_path / "lhvts-out/vsb30-alcantara" / name).is_file(), name
    # section 6: vsb30-scramjet, the scramjet rows shown
    shown = re.search(r"```text\n(mission: vsb30-scramjet.*?)```", text, re.S).group(1)
    burn = r"scramjet payload\s+burn ([\d.]+) s\s+([\d.]+)"
    assert ([float(x) for x in re.search(burn, commands[5][1].stdout).groups()]
            == pytest.approx([float(x) for x in re.search(burn, shown).groups()], rel=0.01))
    dur = r"window duration\s+([\d.]+) s\s+engine off ([\d.]+) s"
    assert ([float(x) for x in re.search(dur, commands[5][1].stdout).groups()]
            == pytest.approx([float(x) for x in re.search(dur, shown).groups()], rel=0.01))


# ---------------------------------------------------------------------------------------------
# the other pages


def test_api_page_examples_run(tmp_path, monkeypatch):
    """Oracle: the API page's text; its Python blocks run in order as one script."""
    code = "\n".join(_fences((DOCS / "api.md").read_text(encoding="utf-8"), "python"))
    monkeypatch.chdir(tmp_path)
    ns: dict = {}
    exec(compile(code, "api.md", "exec"), ns)
    assert ns["summary"]["apogee"]["altitude_m"] > 200e3
    assert ns["mission"].stages[-1].inert_mass_kg == 380.0


def test_cli_page_names_every_command_and_option():
    """Oracle: the argparse parser of lhvts.cli; a new option or command without a line on
    docs/cli.md fails."""
    from lhvts.cli import build_parser

    text = (DOCS / "cli.md").read_text(encoding="utf-8")
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    for name, p in sub.choices.items():
        m = re.search(rf"^## `lhvts {name}`\n(.*?)(?=^## |\Z)", text, re.S | re.M)
        assert m, f"docs/cli.md has no section '## `lhvts {name}`'"
        section = m.group(1)
        for action in p._actions:
            for opt in action.option_strings:
                if opt in ("-h", "--help"):
                    continue
                assert f"`{opt}" in section, f"docs/cli.md, lhvts {name}: {opt} is not documented"
    assert "--version" in text


def test_vsb30_page_and_readme_show_the_current_reproduction_table():
    """Oracle: lhvts.reproduction (the built-in missions flown now against the paper)."""
    from lhvts.reproduction import compute, markdown

    table = markdown(compute())
    for page in (DOCS / "vsb30.md", ROOT / "README.md"):
        assert table in page.read_text(encoding="utf-8"), (
            f"{page.relative_to(ROOT)}: paste the output of `python -m lhvts.reproduction`")
