"""What importing lhvts and reading a mission cost: no numba, no matplotlib, no scipy (the
command line and scripts that only read or check missions start fast). Oracle: sys.modules of
a fresh interpreter."""

import json
import subprocess
import sys

_CODE = """
import json, sys
import lhvts
lhvts.load_mission("vsb30-v07")
print(json.dumps(sorted(m for m in ("numba", "matplotlib", "scipy", "dask", "pandas") if m in sys.modules)))
"""


def test_import_and_load_mission_import_no_compiler_or_plotting():
    p = subprocess.run([sys.executable, "-c", _CODE], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    assert json.loads(p.stdout.strip().splitlines()[-1]) == []


# ---------------------------------------------------------------------------------------------
# Layers run one way. Oracle: the import statements of every module (module level and inside
# functions), read with ast.

import ast  # noqa: E402
from pathlib import Path  # noqa: E402

SRC = Path(__file__).resolve().parents[1] / "src" / "lhvts"

# module prefix -> prefixes it must never import
FORBIDDEN = {
    "lhvts.core": ("lhvts.io", "lhvts.studies", "lhvts.commands", "lhvts.cli", "lhvts.plots",
                   "lhvts.geoplots", "lhvts.windplots", "lhvts.trajectory", "lhvts.flight",
                   "lhvts.routines", "lhvts.validation", "lhvts.reproduction", "lhvts.reference"),
    "lhvts.input": ("lhvts.studies", "lhvts.commands", "lhvts.cli", "lhvts.trajectory",
                         "lhvts.flight", "lhvts.plots"),
    "lhvts.io": ("lhvts.studies", "lhvts.commands", "lhvts.cli"),
    "lhvts.geography": ("lhvts.studies", "lhvts.commands", "lhvts.cli", "lhvts.io"),
    "lhvts.plots": ("lhvts.studies", "lhvts.commands", "lhvts.cli"),
    "lhvts.geoplots": ("lhvts.studies", "lhvts.commands", "lhvts.cli"),
    "lhvts.windplots": ("lhvts.studies", "lhvts.commands", "lhvts.cli"),
    "lhvts.studies": ("lhvts.commands", "lhvts.cli"),
}


def _module_name(path: Path) -> str:
    rel = path.relative_to(SRC.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _imports(path: Path) -> set[str]:
    out = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            out.add(node.module)
            out.update(f"{node.module}.{a.name}" for a in node.names)
    return {m for m in out if m.startswith("lhvts")}


def _under(name: str, prefix: str) -> bool:
    return name == prefix or name.startswith(prefix + ".")


def test_layers_import_one_way():
    bad = []
    for path in sorted(SRC.rglob("*.py")):
        mod = _module_name(path)
        rules = [p for p in FORBIDDEN if _under(mod, p)]
        if not rules:
            continue
        rule = max(rules, key=len)            # the most specific layer's rule
        for imp in sorted(_imports(path)):
            if any(_under(imp, f) for f in FORBIDDEN[rule]):
                bad.append(f"{mod} imports {imp}")
    assert not bad, "imports against the layers:\n" + "\n".join(bad)
