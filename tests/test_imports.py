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
