"""Sweep speed-up: the same FMU sweep serially and on a 2-worker Dask LocalCluster.

    .venv/bin/python benchmarks/sweep_speedup.py [--points 40] [--workers 2]

The points are the Earth boost-glide of examples/earth_boost_glide.toml with V_0 and Lambda
varied (up to 4000 communication steps each). Serial and parallel runs alternate --repeat times
(load from other processes then hits both alike); prints each pair, the best times, the
speed-ups (also with the cluster's start), and checks that every point is bit-identical to its
serial run. Builds its own FMU (build/bench/TAV_sweep.fmu).
"""

import argparse
import platform
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=40)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)

    import numpy as np
    from dask.distributed import Client

    from tavtools import sweep as sw
    from tavtools.build_fmi2 import build_tav
    from tavtools.mission import load_mission
    from tavtools.model_description import read_model_description
    from tavtools.simulate import fmpy_arguments

    fmu = build_tav(ROOT / "build" / "bench" / "TAV_sweep.fmu")
    md = read_model_description(fmu)
    base, _ = load_mission(ROOT / "examples" / "earth_boost_glide.toml", md)
    n_lambda = 5
    n_v = max(args.points // n_lambda, 1)
    spec = {
        "V_0": [float(v) for v in np.linspace(1500.0, 3250.0, n_v)],
        "Lambda": [float(x) for x in np.linspace(2.0, 6.0, n_lambda)],
    }
    points = sw.grid_points(spec)[: args.points]
    kwargs = [fmpy_arguments(m, md) for m in sw.missions_for(base, points, md)]
    steps = sum(int(k["stop_time"] / k["output_interval"]) for k in kwargs)
    print(
        f"{len(points)} points (V_0 x Lambda, Earth boost-glide, dynamics 2), up to {steps} "
        f"communication steps; {platform.processor() or platform.machine()}, "
        f"{__import__('os').cpu_count()} cores"
    )

    import os

    print(
        f"load average before: {os.getloadavg()[0]:.2f} (other processes on the machine "
        f"slow both runs and shrink the speed-up)"
    )
    t0 = time.perf_counter()
    cluster = sw.local_cluster(args.workers)
    client = Client(cluster)
    t_start = time.perf_counter() - t0
    t_serial, t_par, same, pids = [], [], True, set()
    try:
        first = None
        for r in range(args.repeat):  # interleaved, so load from elsewhere hits both alike
            t0 = time.perf_counter()
            serial = sw.run_serial(fmu, kwargs)
            t_serial.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            par = sw.run_dask(fmu, kwargs, client=client)
            t_par.append(time.perf_counter() - t0)
            first = t_par[0] if first is None else first
            pids |= {o["pid"] for o in par}
            same &= all(sw.identical(a["result"], b["result"]) for a, b in zip(serial, par))
            print(
                f"  run {r + 1}: serial {t_serial[-1]:6.2f} s, {args.workers} workers "
                f"{t_par[-1]:6.2f} s, speed-up {t_serial[-1] / t_par[-1]:.2f}x"
            )
    finally:
        client.close()
        cluster.close()
    ts, tp = min(t_serial), min(t_par)
    print(
        f"serial (best of {args.repeat}):          {ts:6.2f} s  ({ts / len(points) * 1e3:.0f} ms "
        f"a point)"
    )
    print(f"{args.workers} workers (best of {args.repeat}):       {tp:6.2f} s")
    print(
        f"{args.workers}-worker cluster start:          {t_start:6.2f} s; first sweep "
        f"{first:.2f} s (workers extract the FMU)"
    )
    print(f"speed-up (best times):             {ts / tp:.2f}x")
    print(f"speed-up with cluster start, first sweep: {t_serial[0] / (t_start + first):.2f}x")
    print(f"worker processes used: {len(pids)}; every point bit-identical to serial: {same}")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
