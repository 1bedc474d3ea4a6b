"""Monte Carlo throughput: flights per second with 1 and 2 numba threads and through a local Dask
cluster (two worker processes, one thread each), for N dispersed flights of vsb30-v07.

    python benchmarks/bench_montecarlo.py [--n 10000] [--seed 1] [--method adaptive|rk4]
                                          [--mission vsb30-v07] [--no-dask]

Also checks that every configuration gives identical statistics (the reproducibility contract).
What to expect on 2 cores (performance.md): ~0.33 ms per adaptive flight with 2 threads, i.e.
~3000 flights/s for the synthetic case; RK4 at 0.01 s is ~20-30x slower.
"""

from __future__ import annotations

import argparse
import os
import sys
import time


def _deterministic(stats: dict) -> dict:
    return {k: v for k, v in stats.items() if k != "execution"}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=10000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--method", choices=["adaptive", "rk4"], default="adaptive")
    ap.add_argument("--mission", default="vsb30-v07")
    ap.add_argument("--no-dask", action="store_true")
    ap.add_argument("--dask-workers", type=int, default=2, help="worker processes (1 thread each)")
    args = ap.parse_args(argv)

    from lhvts.studies.batch import ensure_batch_compiled
    from lhvts.studies.montecarlo import prepare, run_montecarlo

    t = time.perf_counter()
    ensure_batch_compiled(jit=True)
    print(f"kernel ready in {time.perf_counter() - t:.2f} s (numba cache load or compile)")
    m = prepare(args.mission, (), args.method)
    run_montecarlo(m, 200, args.seed, progress=False)          # warm: first parallel launch

    rows, ref = [], None
    configs = [("local, 1 thread", dict(workers=1)), ("local, 2 threads", dict(workers=2))]
    cluster = None
    if not args.no_dask:
        from distributed import LocalCluster
        t = time.perf_counter()
        cluster = LocalCluster(n_workers=args.dask_workers, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        print(f"LocalCluster with {args.dask_workers} worker processes up in "
              f"{time.perf_counter() - t:.1f} s")
        configs.append((f"dask LocalCluster, {args.dask_workers}x1 threads",
                        dict(scheduler=cluster.scheduler_address)))
    try:
        for label, kw in configs:
            t = time.perf_counter()
            r = run_montecarlo(m, args.n, args.seed, progress=False, **kw)
            wall = time.perf_counter() - t
            st = r.statistics()
            ex = st["execution"]
            same = ref is None or _deterministic(st) == ref
            if ref is None:
                ref = _deterministic(st)
            rows.append((label, wall, ex["flight_s"], args.n / ex["flight_s"], st["failed_runs"], same))
    finally:
        if cluster is not None:
            cluster.close()

    print(f"\n{args.n} flights of {m.name}, integrator {m.integrator.method}, seed {args.seed}, "
          f"{os.cpu_count()} CPUs")
    print(f"{'configuration':<34}{'wall [s]':>10}{'flying [s]':>12}{'flights/s':>11}"
          f"{'ms/flight':>11}{'failed':>8}  identical")
    for label, wall, fly, rate, failed, same in rows:
        print(f"{label:<34}{wall:>10.2f}{fly:>12.2f}{rate:>11.0f}{1e3 / rate:>11.3f}{failed:>8}  "
              f"{'yes' if same else 'NO'}")
    return 0 if all(r[-1] for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
