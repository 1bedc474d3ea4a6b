"""The speed targets of lhvts, measured: one command, one table, one JSON file.

    python benchmarks/run.py            # everything (~5-10 min on 2 busy cores)
    python benchmarks/run.py --quick    # a fast subset (~1-2 min): fewer repeats, Monte Carlo
                                        # at n = 10^4 extrapolated to 10^5, no compile what-ifs

Prints the targets table (what, measured median, its reference and the ratio to it, the limit,
pass/fail), the scaling tables (flight length, step size, table sizes, number of flights) and the
anatomy of a right-hand-side call (benchmarks/rhs_anatomy.py) and the geodesy kernels beside it
(benchmarks/geodesy_bench.py); writes everything to
benchmarks/results.json (or --json PATH).

References are measured in the same run (timings on a shared machine are noisy; ratios against a
baseline taken at the same time are the robust numbers):
- the pure-Python reference flight of the same model (benchmarks/pyref.py), per RHS call;
- for the adaptive flight, the RK4 flight; for heating on, the same RK4 flight with heating off;
  for whole processes, ``python -c "import numba"``;
- for the cold first run, the second run on the same (then warm) cache; for the first study
  after install (empty numba cache: the AOT batch path), the same sweep on the warm cache;
- for Monte Carlo, N adaptive single flights divided over the cores; for size-payload, one RK4
  flight.
The machine is assumed warm (numba cache of the installed engine); the benchmark warms it first
(which, right after the engine changed, compiles: that first warm-up is not timed).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import pyref  # noqa: E402

MISSION = "vsb30-v07"
HEAVY = ("matplotlib", "scipy.optimize", "dask")           # must not be imported by `lhvts run`
INFO_MODULES = ("scipy", "scipy.integrate", "pandas", "pyarrow", "distributed", "tqdm", "pydantic")


def med(xs):
    return statistics.median(xs)


def lhvts_cmd() -> list[str]:
    exe = Path(sys.executable).with_name("lhvts")
    return [str(exe)] if exe.exists() else [sys.executable, "-m", "lhvts"]


def wall(cmd, env=None, cwd=None, check=True) -> tuple[float, subprocess.CompletedProcess]:
    t0 = time.perf_counter()
    p = subprocess.run(cmd, env=env, cwd=cwd, capture_output=True, text=True)
    dt = time.perf_counter() - t0
    if check and p.returncode != 0:
        raise RuntimeError(f"{' '.join(map(str, cmd))} failed ({p.returncode}):\n{p.stderr[-2000:]}")
    return dt, p


def compiled(overrides=()):
    from lhvts.core.compile import compile_mission
    from lhvts.flight import resolve
    return compile_mission(resolve(MISSION, tuple(overrides)))


def fly_summary(c):
    from lhvts.flight import run_compiled
    return run_compiled(c, record=False).summary()


def fly_median(c, repeats) -> tuple[float, dict]:
    """Median engine time of ``repeats`` warm flights of c, and the last summary."""
    fly_summary(c)
    times, s = [], None
    for _ in range(repeats):
        s = fly_summary(c)
        times.append(s["cost"]["engine_s"])
    return med(times), s


# ---------------------------------------------------------------------------------------------
# (a) RK4 flight vs the pure-Python reference

def bench_rk4(R) -> dict:
    c = compiled()
    fly_summary(c)
    eng_all = [fly_summary(c) for _ in range(R["flights"])]
    eng = eng_all[-1]
    eng_s = med([x["cost"]["engine_s"] for x in eng_all])
    best_s = min(x["cost"]["engine_s"] for x in eng_all)
    py_times, ref = [], None
    for _ in range(R["pyref"]):
        ref = pyref.simulate_reference(MISSION)
        py_times.append(ref["cost"]["engine_s"])
    py_s = med(py_times)
    diffs = pyref.compare(ref, eng, [k for k in pyref.COMPARED if not k.startswith("cost.")])
    # apogee and range agree to 1e-9; re-entry max q is located inside the steps by the engine
    # and taken at the step boundaries by the reference: it agrees to 1e-5 (tests/test_pyref.py)
    head = {k: diffs[k] for k in ("apogee.altitude_m", "impact.downrange_m")}
    head_q = diffs["max_dynamic_pressure_descent.value_Pa"]
    return {"engine_s": eng_s, "engine_best_s": best_s, "steps": eng["cost"]["steps"],
            "rhs_calls": eng["cost"]["rhs_calls"],
            "ns_per_call": eng_s / eng["cost"]["rhs_calls"] * 1e9,
            "pyref_s": py_s, "pyref_rhs_calls": ref["cost"]["rhs_calls"],
            "pyref_ns_per_call": py_s / ref["cost"]["rhs_calls"] * 1e9,
            "pyref_max_rel_diff_headline": max(head.values()), "pyref_rel_diff_max_q": head_q,
            "pyref_max_rel_diff_all": max(v for v in diffs.values() if v is not None),
            "pyref_rel_diff": diffs, "apogee_m": eng["apogee"]["altitude_m"]}


# (b) adaptive flight
def bench_adaptive(R, rk4_s) -> dict:
    c = compiled(("integrator.method=adaptive", "integrator.rtol=1e-8"))
    ad_s, ad = fly_median(c, R["adaptive"])
    # the same flight with 10x fewer summary samples (output grid 1 s): what the sampling costs
    coarse_s, _ = fly_median(compiled(("integrator.method=adaptive", "integrator.rtol=1e-8",
                                       "integrator.output_step_s=1.0")), R["adaptive"])
    fine = fly_summary(compiled(("integrator.step_s=0.005",)))
    return {"engine_s": ad_s, "rhs_calls": ad["cost"]["rhs_calls"], "steps": ad["cost"]["steps"],
            "apogee_m": ad["apogee"]["altitude_m"], "apogee_rk4_0005_m": fine["apogee"]["altitude_m"],
            "apogee_error_m": abs(ad["apogee"]["altitude_m"] - fine["apogee"]["altitude_m"]),
            "impact_range_error_m": abs(ad["impact"]["downrange_m"] - fine["impact"]["downrange_m"]),
            "speedup_vs_rk4": rk4_s / ad_s, "engine_s_output_step_1s": coarse_s,
            "sampling_share": (ad_s - coarse_s) / ad_s / 0.9}


# (b1) issue 13: the 3-D flight from a real site vs the equatorial one, same run
def bench_three_d(R) -> dict:
    from lhvts.core.compile import compile_mission
    from lhvts.flight import resolve
    out = {}
    for key, name, ov, n in (("v07_rk4", MISSION, (), R["flights"]),
                             ("alc_rk4", "vsb30-alcantara", (), R["flights"]),
                             ("alc_adaptive", "vsb30-alcantara", ("integrator.method=adaptive",),
                              R["adaptive"])):
        s, summ = fly_median(compile_mission(resolve(name, ov)), n)
        out[key] = {"engine_s": s, "rhs_calls": summ["cost"]["rhs_calls"],
                    "ns_per_call": s / summ["cost"]["rhs_calls"] * 1e9}
    out["ratio_per_call"] = out["alc_rk4"]["ns_per_call"] / out["v07_rk4"]["ns_per_call"]
    return out


# (b2) issue 14 item 4: heating on (the payload's nose radius) vs off, the same RK4 flight
def bench_heating(R) -> dict:
    import dataclasses
    from lhvts.core.compile import compile_mission
    from lhvts.flight import resolve
    on = resolve(MISSION)
    top = on.stages[-1]
    aero = dataclasses.replace(top.aero, nose_radius_m=None, emissivity=None)
    off = dataclasses.replace(on, stages=on.stages[:-1] + (dataclasses.replace(top, aero=aero),))
    c_on, c_off = compile_mission(on), compile_mission(off)
    assert c_on.P[c_on.paths["stage.payload.aero.nose_radius_m"]] > 0
    fly_summary(c_on), fly_summary(c_off)
    t_on, t_off, s_on, s_off = [], [], None, None
    for _ in range(R["flights"]):                  # interleaved: the same machine load for both
        s_off = fly_summary(c_off)
        s_on = fly_summary(c_on)
        t_off.append(s_off["cost"]["engine_s"])
        t_on.append(s_on["cost"]["engine_s"])
    ns_on = med(t_on) / s_on["cost"]["rhs_calls"] * 1e9
    ns_off = med(t_off) / s_off["cost"]["rhs_calls"] * 1e9
    return {"engine_s_on": med(t_on), "engine_s_off": med(t_off), "ns_per_call_on": ns_on,
            "ns_per_call_off": ns_off, "ratio": ns_on / ns_off, "ratio_best": min(t_on) / min(t_off)
            * s_off["cost"]["rhs_calls"] / s_on["cost"]["rhs_calls"],
            "rhs_calls_on": s_on["cost"]["rhs_calls"], "rhs_calls_off": s_off["cost"]["rhs_calls"],
            "max_heat_flux_Wpm2": s_on["max_heat_flux"]["value_Wpm2"]}


# (c) whole process, warm cache; lazy imports
_CHECK = r"""
import contextlib, io, json, sys, time
t0 = time.perf_counter()
import lhvts.cli
t1 = time.perf_counter()
buf = io.StringIO()
with contextlib.redirect_stdout(buf):
    rc = lhvts.cli.main(["run", "vsb30-v07", "--json", "--no-plots", "--out", sys.argv[1]])
t2 = time.perf_counter()
mods = [m for m in sys.argv[2].split(",") if m in sys.modules]
print(json.dumps({"rc": rc, "loaded": mods, "import_cli_s": t1 - t0, "main_s": t2 - t1,
                  "numba_loaded": "numba" in sys.modules}))
"""


def _importtime(out_dir) -> list:
    """Top-level imports of `lhvts run` by cumulative import time (python -X importtime)."""
    code = ("import lhvts.cli, sys; lhvts.cli.main(['run', 'vsb30-v07', '--json', '--no-plots', "
            f"'--out', {str(out_dir)!r}])")
    _, p = wall([sys.executable, "-X", "importtime", "-c", code])
    rows = []
    for line in p.stderr.splitlines():
        if not line.startswith("import time:") or "|" not in line:
            continue
        parts = line[len("import time:"):].split("|")
        try:
            cum = int(parts[1])
        except ValueError:
            continue
        name = parts[2]                      # " " + two spaces per nesting level + name
        if name.startswith(" ") and not name.startswith("  "):   # top level only
            rows.append((name.strip(), cum / 1e6))
    rows.sort(key=lambda r: -r[1])
    return rows[:8]


_PHASES = r"""
import json, sys, time
from pathlib import Path
T = [("start", time.perf_counter())]
def mark(n): T.append((n, time.perf_counter()))
import numpy; mark("import numpy")
import numba; mark("import numba")
import lhvts.cli; mark("import lhvts.cli")
from lhvts.input import load_mission; mark("import lhvts.input")
m = load_mission("vsb30-v07"); mark("load_mission (TOML, validation)")
from lhvts.core.compile import compile_mission; c = compile_mission(m); mark("compile_mission")
from lhvts.flight import ensure_compiled, run_compiled; import lhvts.core.integrate; mark("import simulate, integrate")
ensure_compiled(); mark("load fly from the numba cache")
tr = run_compiled(c, record=True); mark("fly (record=True) + Trajectory")
from lhvts.commands import run as R; mark("import lhvts.commands.run")
R._write_run(tr, m, Path(sys.argv[1]), "csv"); mark("write history.csv, summary.json, events.json")
from lhvts.io import output; output.dumps(tr.summary()); mark("summary JSON")
print(json.dumps([[b, t1 - t0] for (a, t0), (b, t1) in zip(T, T[1:])]))
"""

_COLD_PARTS = r"""
import json, time
t0 = time.perf_counter()
from numba import types
import lhvts.core.atmosphere as A, lhvts.core.dynamics as D, lhvts.core.integrate as G
out = [["import lhvts.core.integrate", time.perf_counter() - t0]]
f8, i8, b1 = types.float64, types.int64, types.boolean
a1, ai = types.float64[::1], types.int64[::1]
for name, fn, sig in (("atmosphere_state", A.atmosphere_state, (i8, f8, f8, f8)),
                      ("evaluate (with its callees)", D.evaluate, (f8, a1, a1, ai, a1, a1, b1, a1, a1)),
                      ("fly (the rest)", G.fly, (a1, ai, a1, b1)),
                      ("fly_batch (parallel)", G.fly_batch, (types.float64[:, ::1], ai, a1))):
    t = time.perf_counter(); fn.compile(sig); out.append([name, time.perf_counter() - t])
print(json.dumps(out))
"""


def bench_process(R, tmp) -> dict:
    cmd = lhvts_cmd() + ["run", MISSION, "--json", "--no-plots", "--out", str(tmp / "run")]
    wall(cmd)                                               # warm (cache, page cache)
    runs = [wall(cmd)[0] for _ in range(R["process"])]
    _, p = wall(cmd)
    summary = json.loads(p.stdout)
    base_numba = med([wall([sys.executable, "-c", "import numba"])[0] for _ in range(3)])
    base_python = med([wall([sys.executable, "-c", "pass"])[0] for _ in range(3)])
    _, chk = wall([sys.executable, "-c", _CHECK, str(tmp / "check"), ",".join(HEAVY + INFO_MODULES)])
    info = json.loads(chk.stdout.strip().splitlines()[-1])
    wall([sys.executable, "-c", _PHASES, str(tmp / "phases")])
    _, ph = wall([sys.executable, "-c", _PHASES, str(tmp / "phases")])
    return {"wall_s": med(runs), "runs_s": runs, "python_s": base_python, "import_numba_s": base_numba,
            "phases_s": json.loads(ph.stdout.strip().splitlines()[-1]),
            "heavy_loaded": [m for m in info["loaded"] if m in HEAVY],
            "other_loaded": [m for m in info["loaded"] if m not in HEAVY],
            "in_process_import_cli_s": info["import_cli_s"], "in_process_main_s": info["main_s"],
            "engine_s_in_process": summary["cost"]["engine_s"],
            "importtime_top": _importtime(tmp / "imptime")}


# (d) cold first run
def bench_cold(R, tmp) -> dict:
    parts = None
    if R["cold_parts"]:          # where the cold compile goes, function by function
        env = dict(os.environ, NUMBA_CACHE_DIR=tempfile.mkdtemp(prefix="numba-parts-", dir=tmp))
        _, p = wall([sys.executable, "-c", _COLD_PARTS], env=env)
        parts = json.loads(p.stdout.strip().splitlines()[-1])
    cache = Path(tempfile.mkdtemp(prefix="numba-cold-", dir=tmp))
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache))
    cmd = lhvts_cmd() + ["run", MISSION, "--json", "--no-plots", "--out", str(tmp / "cold")]
    _, p = wall([sys.executable, "-c", "from lhvts._aot import aot_fly; print(aot_fly() is not None)"])
    aot = p.stdout.strip().endswith("True")
    cold, _ = wall(cmd, env=env)
    second, _ = wall(cmd, env=env)
    third, _ = wall(cmd, env=env)
    # the JIT-only path (no ahead-of-time kernel), from an empty numba cache
    jcache = Path(tempfile.mkdtemp(prefix="numba-jit-", dir=tmp))
    jenv = dict(os.environ, NUMBA_CACHE_DIR=str(jcache), LHVTS_NO_AOT="1")
    jit_cold, _ = wall(cmd, env=jenv)
    files = sum(1 for _ in jcache.rglob("*.nbi"))
    jit_second, _ = wall(cmd, env=jenv)
    return {"cold_s": cold, "second_s": second, "third_s": third, "aot_kernel": aot,
            "jit_cold_s": jit_cold, "jit_second_s": jit_second, "cache_index_files": files,
            "compile_parts_s": parts}


# (d2) the first study after install: the batch kernel not in numba's cache
def bench_first_study(R, tmp) -> dict:
    """A small `lhvts sweep` in a fresh process with an empty numba cache (a new install: the
    studies fly the AOT kernel in worker processes), against the same sweep on the warm cache
    (the JIT prange kernel loaded from the cache); and what it was before the AOT batch path
    (LHVTS_BATCH_KERNEL=jit: the cold process compiles fly_batch)."""
    def cmd(name):
        return lhvts_cmd() + ["sweep", MISSION, "--param", "launch.elevation_deg", "--values",
                              "84:86:0.25", "--set", "integrator.method=adaptive", "--json",
                              "--no-plots", "--out", str(tmp / name)]

    def fresh_env(**extra):
        return dict(os.environ, NUMBA_CACHE_DIR=tempfile.mkdtemp(prefix="numba-first-", dir=tmp),
                    **extra)

    wall(cmd("warm"))
    warm_runs = [wall(cmd("warm"))[0] for _ in range(R["process"])]
    cold_runs, engine = [], []
    for _ in range(R["process"]):
        w, p = wall(cmd("cold"), env=fresh_env())
        cold_runs.append(w)
        engine.append(json.loads(p.stdout)["engine_s"])
    _, pw = wall(cmd("warm"))
    same = json.loads(pw.stdout)["results"] == json.loads(p.stdout)["results"]
    jit_cold, _ = wall(cmd("jit-cold"), env=fresh_env(LHVTS_BATCH_KERNEL="jit"))
    # throughput of the two kernels on a warm cache: is the JIT prange one worth keeping?
    n = R["mc_n"] // 10
    mc = lhvts_cmd() + ["montecarlo", MISSION, "-n", str(n), "--seed", "1", "--json", "--no-plots"]
    thr = {}
    for kind in ("jit", "aot"):
        env = dict(os.environ, LHVTS_BATCH_KERNEL=kind)
        wall(mc + ["--out", str(tmp / f"mc-{kind}")], env=env)
        ts = [json.loads(wall(mc + ["--out", str(tmp / f"mc-{kind}")], env=env)[1].stdout)
              ["execution"]["flight_s"] for _ in range(2)]
        thr[kind] = min(ts)
    return {"mc_n": n, "mc_flight_s_jit": thr["jit"], "mc_flight_s_aot": thr["aot"],"warm_s": med(warm_runs), "cold_s": med(cold_runs), "warm_runs_s": warm_runs,
            "cold_runs_s": cold_runs, "cold_engine_s": med(engine),
            "wait_s": med(cold_runs) - med(warm_runs), "jit_cold_s": jit_cold,
            "jit_wait_s": jit_cold - med(warm_runs), "identical_results": same}


# (e) Monte Carlo
_RSS = r"""
import json, resource, subprocess, sys, time
t0 = time.perf_counter()
with open(sys.argv[1], "w") as out:
    p = subprocess.run(sys.argv[2:], stdout=out, stderr=subprocess.PIPE, text=True)
w = time.perf_counter() - t0
ru = resource.getrusage(resource.RUSAGE_CHILDREN)
print(json.dumps({"rc": p.returncode, "wall_s": w, "maxrss_kb": ru.ru_maxrss, "stderr": p.stderr[-2000:]}))
"""


def bench_montecarlo(R, tmp, ad_s) -> dict:
    n = R["mc_n"]
    base = lhvts_cmd() + ["montecarlo", MISSION, "--seed", "1", "--json", "--no-plots"]
    wall(base + ["-n", "200", "--out", str(tmp / "mc-warm")])           # warm the batch kernel
    out = tmp / "mc.json"
    _, p = wall([sys.executable, "-c", _RSS, str(out)] + base + ["-n", str(n), "--out", str(tmp / "mc")])
    m = json.loads(p.stdout)
    if m["rc"] != 0:
        raise RuntimeError("montecarlo failed: " + m["stderr"])
    stats = json.loads(out.read_text())
    ex = stats.get("execution", {})
    cores = os.cpu_count() or 1
    scale = 100_000 / n
    return {"n": n, "wall_s": m["wall_s"], "peak_rss_mib": m["maxrss_kb"] / 1024.0,
            "wall_100k_s": m["wall_s"] * scale if n != 100_000 else m["wall_s"],
            "extrapolated": n != 100_000, "failed_runs": stats.get("failed_runs"),
            "method": stats.get("method"), "flight_s": ex.get("flight_s"), "elapsed_s": ex.get("elapsed_s"),
            "ideal_100k_s": 100_000 * ad_s / cores, "cores": cores}


# (f) size-payload
def bench_size(R, tmp) -> dict:
    cmd = lhvts_cmd() + ["size-payload", MISSION, "--mach", "6.8", "--altitude-m", "30000", "--json",
                         "--no-plots", "--out", str(tmp / "size")]
    wall(cmd)
    eng, walls, last = [], [], None
    for _ in range(R["size"]):
        w, p = wall(cmd)
        last = json.loads(p.stdout)
        eng.append(last["engine_s"])
        walls.append(w)
    return {"engine_s": med(eng), "wall_s": med(walls), "max_payload_kg": last["max_payload_kg"],
            "evaluations": last["evaluations"]}


# ---------------------------------------------------------------------------------------------
# (g) scaling

def _resample(raw_table: dict, xkey: str, ykey: str, n: int) -> dict:
    x = np.asarray(raw_table[xkey], float)
    y = np.asarray(raw_table[ykey], float)
    xs = np.linspace(x[0], x[-1], n)
    return {**raw_table, xkey: xs.tolist(), ykey: np.interp(xs, x, y).tolist()}


def table_variant(kind: str, n: int):
    """vsb30-v07 with every CD table (kind "cd") or both thrust tables ("thrust") resampled to n
    points (linear interpolation of the original)."""
    import copy

    from lhvts.core.compile import compile_mission
    from lhvts.input import load_mission, mission_from_dict
    m = load_mission(MISSION)
    raw = copy.deepcopy(m.raw)
    for st in raw["stage"]:
        if kind == "cd":
            for key in ("cd", "cd_power_on"):
                if key in st.get("aero", {}):
                    st["aero"][key] = _resample(st["aero"][key], "mach", "value", n)
        elif "motor" in st:
            st["motor"]["thrust"] = _resample(st["motor"]["thrust"], "time_s", "thrust_N", n)
    raw["integrator"]["max_steps"] = max(int(raw["integrator"].get("max_steps", 0)), 10_000_000)
    return compile_mission(mission_from_dict(raw, source=m.source))


def _scal_row(label, c, repeats, **extra):
    s_eng, s = fly_median(c, repeats)
    return {"case": label, "engine_ms": s_eng * 1e3, "steps": s["cost"]["steps"],
            "rhs_calls": s["cost"]["rhs_calls"], "ns_per_call": s_eng / s["cost"]["rhs_calls"] * 1e9,
            "apogee_m": s["apogee"]["altitude_m"], **extra}


def bench_scaling(R) -> dict:
    rep = R["scaling"]
    out = {}
    out["max_time"] = [_scal_row(f"max_time {mt:g} s", compiled((f"integrator.max_time_s={mt}",)), rep,
                                 max_time_s=mt) for mt in R["max_times"]]
    rows = [_scal_row(f"step {h:g} s", compiled((f"integrator.step_s={h}",)), rep, step_s=h)
            for h in R["steps"]]
    finest = rows[-1]["apogee_m"]
    for r in rows:
        r["apogee_minus_finest_m"] = r["apogee_m"] - finest
    out["step"] = rows
    out["table_cd"] = [_scal_row(f"CD tables {n} pts", table_variant("cd", n), rep, points=n)
                       for n in R["table_points"]]
    out["table_thrust"] = [_scal_row(f"thrust tables {n} pts", table_variant("thrust", n), rep, points=n)
                           for n in R["table_points"]]
    from lhvts.studies.montecarlo import prepare, run_montecarlo
    m = prepare(MISSION, (), "adaptive")
    run_montecarlo(m, 200, 1, progress=False)
    rows = []
    for n in R["batch"]:
        t0 = time.perf_counter()
        r = run_montecarlo(m, n, 1, progress=False)
        w = time.perf_counter() - t0
        rows.append({"case": f"{n} flights (adaptive, all cores)", "flights": n, "wall_s": w,
                     "ms_per_flight": w / n * 1e3, "failed": int((~r.ok).sum())})
    out["batch"] = rows
    return out


# ---------------------------------------------------------------------------------------------
# The table

def target_rows(res: dict, quick: bool) -> list[dict]:
    a, b, c, d, e, f = (res.get(k) for k in ("rk4", "adaptive", "process", "cold", "montecarlo", "size"))
    g = res.get("first_study")
    rows = []

    def add(what, measured, unit, limit, ok, reference="", ref_value=None, ratio=None, note=""):
        rows.append({"target": what, "measured": measured, "unit": unit, "limit": limit,
                     "pass": bool(ok), "reference": reference, "reference_value": ref_value,
                     "ratio": ratio, "note": note})

    if a:
        add("RK4 0.01 s flight (vsb30-v07)", a["engine_s"] * 1e3, "ms", "< 25 ms", a["engine_s"] < 0.025,
            "pyref flight [ms]", a["pyref_s"] * 1e3, a["pyref_s"] / a["engine_s"])
        add("  ns per RHS call (engine_s / rhs_calls)", a["ns_per_call"], "ns", "< 120 ns",
            a["ns_per_call"] < 120, "pyref [ns/call]", a["pyref_ns_per_call"],
            a["pyref_ns_per_call"] / a["ns_per_call"])
        sp = a["pyref_ns_per_call"] / a["ns_per_call"]
        add("  speed-up vs pure Python, per call", sp, "x", ">= 25x", sp >= 25, "pyref [ns/call]",
            a["pyref_ns_per_call"], sp)
        add("  pyref agrees (apogee, range)", a["pyref_max_rel_diff_headline"], "rel",
            "<= 1e-9", a["pyref_max_rel_diff_headline"] <= 1e-9, "engine summary", None, None,
            f"all compared fields: {a['pyref_max_rel_diff_all']:.1e}")
        add("  pyref agrees (re-entry max q, located vs step boundaries)", a["pyref_rel_diff_max_q"],
            "rel", "<= 1e-5", a["pyref_rel_diff_max_q"] <= 1e-5, "engine summary", None, None, "")
    if b:
        add("adaptive rtol 1e-8 flight", b["engine_s"] * 1e3, "ms", "< 0.4 ms", b["engine_s"] < 0.4e-3,
            "RK4 0.01 s flight [ms]", a["engine_s"] * 1e3 if a else None, b["speedup_vs_rk4"],
            f"{b['rhs_calls']} RHS calls")
        add("  apogee vs RK4 at 0.005 s", b["apogee_error_m"], "m", "< 1 m", b["apogee_error_m"] < 1.0,
            "RK4 0.005 apogee [m]", b["apogee_rk4_0005_m"], b["apogee_error_m"] / b["apogee_rk4_0005_m"])
    t3 = res.get("three_d")
    if t3:
        add("3-D RHS call (vsb30-alcantara, RK4) vs the equatorial vsb30-v07", t3["ratio_per_call"],
            "x", "<= 1.5x", t3["ratio_per_call"] <= 1.5, "vsb30-v07 [ns/call]",
            t3["v07_rk4"]["ns_per_call"], t3["ratio_per_call"],
            f"{t3['alc_rk4']['ns_per_call']:.0f} ns per call")
        add("  vsb30-alcantara adaptive flight, summary only", t3["alc_adaptive"]["engine_s"] * 1e3,
            "ms", "< 1 ms", t3["alc_adaptive"]["engine_s"] < 1e-3, "", None, None,
            f"{t3['alc_adaptive']['rhs_calls']} RHS calls")
    h = res.get("heating")
    if h:
        add("heating on (RK4 flight, payload nose radius): ns per RHS call", h["ns_per_call_on"],
            "ns", "<= 1.10x off", h["ratio"] <= 1.10, "heating off [ns/call]", h["ns_per_call_off"],
            h["ratio"], f"best-of ratio {h['ratio_best']:.3f}; RHS calls {h['rhs_calls_on']} on, "
            f"{h['rhs_calls_off']} off (the located heat-flux maxima)")
    if c:
        add("`lhvts run --json --no-plots`, warm", c["wall_s"], "s", "< 1.0 s", c["wall_s"] < 1.0,
            "python -c 'import numba' [s]", c["import_numba_s"], c["wall_s"] / c["import_numba_s"])
        add("  no matplotlib/scipy.optimize/dask loaded", len(c["heavy_loaded"]), "modules", "0",
            not c["heavy_loaded"], "", None, None,
            ("loaded: " + ", ".join(c["heavy_loaded"]) if c["heavy_loaded"] else "none")
            + ("; also: " + ", ".join(c["other_loaded"]) if c["other_loaded"] else ""))
    if d:
        add("first run, cold JIT cache", d["cold_s"], "s", "< 5 s", d["cold_s"] < 5.0,
            "2nd run, same cache [s]", d["second_s"], d["cold_s"] / d["second_s"],
            "ahead-of-time kernel in use" if d["aot_kernel"] else "no AOT kernel: JIT compile")
        reused = d["jit_second_s"] < 0.5 * d["jit_cold_s"] and d["cache_index_files"] > 0
        add("  JIT only (LHVTS_NO_AOT=1): cold", d["jit_cold_s"], "s", "(info)", True,
            "2nd run, same cache [s]", d["jit_second_s"], d["jit_cold_s"] / d["jit_second_s"],
            f"{d['cache_index_files']} cache index files; cache reused: {reused}")
    if g:
        add("first study after install (`lhvts sweep`, 9 flights, empty numba cache): wait",
            g["wait_s"], "s", "< 2 s", g["wait_s"] < 2.0, "same sweep, warm cache [s]",
            g["warm_s"], g["cold_s"] / g["warm_s"],
            f"cold {g['cold_s']:.2f} s (engine {g['cold_engine_s']:.2f} s, AOT workers); before "
            f"(JIT compile): {g['jit_cold_s']:.1f} s; same results: {g['identical_results']}")
        add(f"  warm Monte Carlo n={g['mc_n']}: AOT workers vs JIT prange", g["mc_flight_s_aot"],
            "s", "(info)", True, "JIT prange kernel [s]", g["mc_flight_s_jit"],
            g["mc_flight_s_aot"] / g["mc_flight_s_jit"], "flight time; the JIT one is kept when cached")
    if e:
        lbl = "`lhvts montecarlo -n 100000`" + (f" (n={e['n']} x{100_000 // e['n']}, EXTRAPOLATED)"
                                                  if e["extrapolated"] else "")
        add(lbl, e["wall_100k_s"], "s", "< 60 s", e["wall_100k_s"] < 60, "ideal: 1e5 x adaptive / cores [s]",
            e["ideal_100k_s"], e["wall_100k_s"] / e["ideal_100k_s"],
            f"method {e['method']}, failed {e['failed_runs']}")
        add("  peak RSS" + (f" (at n={e['n']})" if e["extrapolated"] else ""), e["peak_rss_mib"], "MiB",
            "< 1024 MiB", e["peak_rss_mib"] < 1024, "", None, None,
            "at 10^4 flights only: the 10^5 peak is not measured" if e["extrapolated"] else "")
    geo = res.get("geodesy")
    if geo:
        fr = geo["ns"]["geodetic frame (no atan2) + J2 vector"]
        add("geodesy per 3-D RHS call: geodetic frame + J2 vector", fr, "ns", "< 0.5x RHS",
            geo["frame_j2_over_rhs"] < 0.5, "2-D RHS call, median [ns]", geo["rhs_median_ns"],
            geo["frame_j2_over_rhs"], "the 3-D RHS may cost 1.5x the 2-D one: these two pieces "
            "must leave room for the rest")
        add("  with latitude/longitude angles (ecef_to_geodetic + J2)", geo["ns"]["geodetic + J2 vector"],
            "ns", "(info)", True, "2-D RHS call, median [ns]", geo["rhs_median_ns"],
            geo["geodetic_j2_over_rhs"], "downrange/cross-range foot point (observer, per sample): "
            f"{geo['ns']['downrange/cross-range (continued)']:.0f} ns")
    h = res.get("routines")
    if h:
        b_, a_ = h["before"], h["after"]
        add(f"study with a before-routine ({b_['mission']}, {b_['flights']} adaptive flights)",
            b_["routine_ms_per_flight"], "ms/flight", "< 1.25x", b_["ratio"] < 1.25,
            "same flights, no routine [ms/flight]", b_["plain_ms_per_flight"], b_["ratio"],
            "one Python call per flight before the batch kernel")
        add(f"study with an after-routine ({a_['mission']}, {a_['flights']} adaptive flights)",
            a_["routine_ms_per_flight"], "ms/flight", "(info)", True,
            "same flights, no routine [ms/flight]", a_["plain_ms_per_flight"], a_["ratio"],
            "each flight flown again with its history recorded, then the routine")
        for key_ in [k for k in h if k.startswith("during_")]:
            d_ = h[key_]
            method = key_.rsplit("_", 1)[1]
            if d_:
                add(f"flight with a during-routine ({d_['mission']}, {method}): per RHS call",
                    d_["routine_ns_per_rhs"], "ns", "<= 1.10x", d_["ratio"] <= 1.10,
                    "same flight without it [ns/call]", d_["plain_ns_per_rhs"], d_["ratio"],
                    f"the routine compiled in {d_['compile_s']:.2f} s (once per process)")
    if res.get("attitude"):
        import bench_attitude
        bench_attitude.rows(res["attitude"], add)
    if res.get("airbreathing"):
        import bench_engine
        bench_engine.rows(res["airbreathing"], add)
    if f:
        add("`lhvts size-payload` engine time", f["engine_s"], "s", "< 1 s", f["engine_s"] < 1.0,
            "one RK4 flight [s]", a["engine_s"] if a else None,
            f["engine_s"] / a["engine_s"] if a else None,
            f"{f['max_payload_kg']:.2f} kg, {f['evaluations']} flights, wall {f['wall_s']:.2f} s")
    return rows


def _fmt(v, unit=""):
    if v is None:
        return "-"
    if isinstance(v, int) and not isinstance(v, bool):
        return str(v)
    if unit == "rel" or (v != 0 and (abs(v) < 1e-3 or abs(v) >= 1e6)):
        return f"{v:.2e}"
    if abs(v) >= 100:
        return f"{v:.0f}"
    if abs(v) >= 10:
        return f"{v:.1f}"
    return f"{v:.3g}" if abs(v) < 1 else f"{v:.2f}"


def print_targets(rows):
    if not rows:
        print("(no targets measured)")
        return
    w = max(len(r["target"]) for r in rows) + 1
    head = (f"{'target':<{w}}{'measured':>11} {'unit':<8}{'limit':>12}  {'pass':<5}"
            f"{'reference':<36}{'ref value':>11}{'ratio':>9}  note")
    print(head)
    print("-" * len(head))
    for r in rows:
        print(f"{r['target']:<{w}}{_fmt(r['measured'], r['unit']):>11} {r['unit']:<8}{r['limit']:>12}  "
              f"{'PASS' if r['pass'] else 'FAIL':<5}{r['reference']:<36}{_fmt(r['reference_value']):>11}"
              f"{_fmt(r['ratio']):>9}  {r['note']}")


def print_scaling(s):
    def table(title, rows, cols):
        print(f"\n{title}")
        print("".join(f"{h:>{wd}}" for h, _, wd, _ in cols))
        for r in rows:
            print("".join(f"{fmt(r.get(k)) if r.get(k) is not None else '-':>{wd}}" for _, k, wd, fmt in cols))

    f0 = lambda v: f"{v:.0f}"  # noqa: E731
    f1 = lambda v: f"{v:.1f}"  # noqa: E731
    f2 = lambda v: f"{v:.2f}"  # noqa: E731
    f3 = lambda v: f"{v:.3f}"  # noqa: E731
    base = [("engine [ms]", "engine_ms", 13, f2), ("steps", "steps", 9, f0), ("RHS calls", "rhs_calls", 11, f0),
            ("ns/call", "ns_per_call", 9, f0)]
    if "max_time" in s:
        rows = s["max_time"]
        table("cost vs flight length (max_time_s; the flight ends at impact, ~500 s): linear in steps",
              rows, [("max_time [s]", "max_time_s", 13, f0)] + base)
    if "step" in s:
        table("cost vs RK4 step: ~1/step; apogee change vs the finest step",
              s["step"], [("step [s]", "step_s", 10, lambda v: f"{v:g}")] + base
              + [("apogee - finest [m]", "apogee_minus_finest_m", 21, f3)])
    if "table_cd" in s:
        table("CD tables (all stages, power on/off) resampled to N points: ~constant (bracket search "
              "is log N)", s["table_cd"], [("points", "points", 8, f0)] + base)
    if "table_thrust" in s:
        table("thrust tables (both motors) resampled to N points: every point is a breakpoint RK4 "
              "lands on, so steps grow; ns/call should stay ~constant", s["table_thrust"],
              [("points", "points", 8, f0)] + base)
    if "batch" in s:
        table("number of flights (run_montecarlo, adaptive, all cores): linear", s["batch"],
              [("flights", "flights", 9, f0), ("wall [s]", "wall_s", 11, f2),
               ("ms/flight", "ms_per_flight", 11, f3), ("failed", "failed", 8, f0)])


REPEATS = {
    "full": dict(flights=15, pyref=3, adaptive=41, process=7, size=3, mc_n=100_000, scaling=5,
                 max_times=(25, 50, 100, 200, 400, 3000), steps=(0.04, 0.02, 0.01, 0.005, 0.0025),
                 table_points=(10, 100, 1000, 10000), batch=(100, 1000, 10000),
                 anatomy_n=200_000, anatomy_repeats=5, variants=True, cold_parts=True,
                 geodesy_n=200_000, routine_flights=4000, routine_during=201),
    "quick": dict(flights=7, pyref=1, adaptive=21, process=3, size=1, mc_n=10_000, scaling=3,
                  max_times=(50, 200, 3000), steps=(0.02, 0.01, 0.005),
                  table_points=(10, 100, 1000, 10000), batch=(100, 1000),
                  anatomy_n=50_000, anatomy_repeats=3, variants=False, cold_parts=False,
                  geodesy_n=50_000, routine_flights=1000, routine_during=81),
}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="a fast subset (fewer repeats, MC at 10^4)")
    ap.add_argument("--json", default=str(HERE / "results.json"), help="where to write the results")
    ap.add_argument("--skip", default="", help="comma-separated sections to skip: "
                    "rk4,adaptive,heating,three_d,process,cold,first_study,montecarlo,size,scaling,geodesy,"
                    "attitude,airbreathing,routines,anatomy")
    args = ap.parse_args(argv)
    R = REPEATS["quick" if args.quick else "full"]
    skip = {s.strip() for s in args.skip.split(",") if s.strip()}
    t_start = time.perf_counter()
    res: dict = {"quick": args.quick, "started": time.strftime("%Y-%m-%d %H:%M:%S"),
                 "machine": {"python": platform.python_version(), "cpus": os.cpu_count(),
                             "platform": platform.platform(),
                             "load_average_start": os.getloadavg()}}
    import numba
    res["machine"]["numba"] = numba.__version__
    res["machine"]["numpy"] = np.__version__

    from lhvts.flight import ensure_compiled
    from lhvts.studies.batch import ensure_batch_compiled
    t0 = time.perf_counter()
    ensure_compiled()
    ensure_batch_compiled(jit=True)      # the JIT batch kernel in the cache: the warm machine
    res["warmup_compile_or_load_s"] = time.perf_counter() - t0
    print(f"kernels ready in {res['warmup_compile_or_load_s']:.1f} s (numba cache load, or a compile "
          f"if the engine changed); load average {os.getloadavg()[0]:.2f}", flush=True)

    def section(name, fn, *a):
        if name in skip:
            return
        t = time.perf_counter()
        try:
            res[name] = fn(*a)
        except Exception as exc:                             # keep the other measurements
            res[name] = None
            res.setdefault("errors", {})[name] = f"{type(exc).__name__}: {exc}"
            print(f"[{name}] FAILED: {exc}", flush=True)
        print(f"[{name}] {time.perf_counter() - t:.1f} s", flush=True)

    with tempfile.TemporaryDirectory(prefix="lhvts-bench-") as td:
        tmp = Path(td)
        section("rk4", bench_rk4, R)
        rk4_s = res["rk4"]["engine_s"] if res.get("rk4") else 0.04
        section("adaptive", bench_adaptive, R, rk4_s)
        section("heating", bench_heating, R)
        section("three_d", bench_three_d, R)
        ad_s = res["adaptive"]["engine_s"] if res.get("adaptive") else 1e-3
        section("process", bench_process, R, tmp)
        section("cold", bench_cold, R, tmp)
        section("first_study", bench_first_study, R, tmp)
        section("montecarlo", bench_montecarlo, R, tmp, ad_s)
        section("size", bench_size, R, tmp)
        section("scaling", bench_scaling, R)
    if "geodesy" not in skip:
        import geodesy_bench
        section("geodesy", geodesy_bench.bench, R["geodesy_n"], R["anatomy_repeats"])
    if "attitude" not in skip:
        import bench_attitude
        section("attitude", bench_attitude.bench, R)
    if "airbreathing" not in skip:
        import bench_engine
        section("airbreathing", bench_engine.bench, R)
    if "routines" not in skip:
        import bench_routines
        section("routines", bench_routines.bench_routines, R)
    if "anatomy" not in skip:
        import rhs_anatomy
        t = time.perf_counter()
        res["anatomy"] = rhs_anatomy.anatomy(R["anatomy_n"], R["anatomy_repeats"], MISSION,
                                             with_variants=R["variants"])
        print(f"[anatomy] {time.perf_counter() - t:.1f} s", flush=True)

    rows = target_rows(res, args.quick)
    res["targets"] = rows
    res["machine"]["load_average_end"] = os.getloadavg()
    res["total_s"] = time.perf_counter() - t_start
    print(f"\nlhvts speed targets ({'QUICK subset' if args.quick else 'full run'}; medians; "
          f"{os.cpu_count()} CPUs, load average {res['machine']['load_average_start'][0]:.2f} -> "
          f"{res['machine']['load_average_end'][0]:.2f})\n")
    print_targets(rows)
    if res.get("rk4"):
        a = res["rk4"]
        print(f"\nRK4 flight: best of {R['flights']} {a['engine_best_s'] * 1e3:.1f} ms "
              f"({a['engine_best_s'] / a['rhs_calls'] * 1e9:.0f} ns/call); {a['steps']} steps, {a['rhs_calls']} RHS calls; pyref {a['pyref_rhs_calls']} "
              f"calls (the engine counts +1 per event-shortened step); pyref vs engine, largest "
              f"relative difference over {len(a['pyref_rel_diff'])} summary values: "
              f"{a['pyref_max_rel_diff_all']:.1e}")
    if res.get("adaptive"):
        b = res["adaptive"]
        print(f"adaptive flight: {b['steps']} steps, {b['rhs_calls']} RHS calls "
              f"({b['engine_s'] / b['rhs_calls'] * 1e9:.0f} ns per call, all included); with a 1 s "
              f"output grid {b['engine_s_output_step_1s'] * 1e3:.2f} ms: summary sampling on the "
              f"0.1 s grid is ~{100 * b['sampling_share']:.0f} % of the flight")
    if res.get("process"):
        c = res["process"]
        print(f"whole process: python -c pass {c['python_s']:.3f} s, import numba {c['import_numba_s']:.3f} s, "
              f"in-process `import lhvts.cli` {c['in_process_import_cli_s']:.3f} s + main "
              f"{c['in_process_main_s']:.3f} s (engine {c['engine_s_in_process'] * 1e3:.0f} ms); "
              "-X importtime, top level (the first importer pays for shared dependencies): "
              + ", ".join(f"{n} {s:.2f} s" for n, s in c["importtime_top"][:5]))
        print("  phases of `lhvts run` in one process: " + ", ".join(
            f"{n} {1e3 * t:.0f} ms" for n, t in c["phases_s"]))
    if res.get("cold") and res["cold"].get("compile_parts_s"):
        print("cold compile, function by function (fresh cache): " + ", ".join(
            f"{n} {t:.1f} s" for n, t in res["cold"]["compile_parts_s"]))
    if res.get("scaling"):
        print_scaling(res["scaling"])
    if res.get("geodesy"):
        import geodesy_bench
        print()
        print(geodesy_bench.report(res["geodesy"]))
    if res.get("anatomy"):
        import rhs_anatomy
        print()
        print(rhs_anatomy.report(res["anatomy"]))
    if res.get("errors"):
        print("\nerrors:", json.dumps(res["errors"], indent=1))
    Path(args.json).write_text(json.dumps(res, indent=1, default=float, allow_nan=True) + "\n")
    print(f"\nwrote {args.json} ({res['total_s']:.0f} s)")
    return 0 if all(r["pass"] for r in rows) else 1


if __name__ == "__main__":
    raise SystemExit(main())
