"""A 1000-point `tav sweep` with the native TAV.fmu against the same sweep with the pythonfmu
TAV.fmu, side by side in one run, through the `tav` command as a user runs it.

The points are the Earth boost-glide of examples/earth_boost_glide.toml (dynamics 2, eta 0.6
for 300 s then a glide to the ground, 1 s output interval: up to 4000 communication steps each)
over a 10 x 10 x 10 grid of V_0, Lambda and the ballistic coefficient. Each FMU runs the sweep
on Dask's local cluster (2 workers, the command's default) and, with --serial, point by point
too; the runs alternate FMUs --repeats times (load from other processes then hits both alike).
Prints wall times, ms per point, us per communication step (wall time over the summed rows of
the sweep's summary), the ratio and the milliseconds the pythonfmu FMU adds per point, and
checks that both summaries are identical but for the per-point wall time.

    python benchmarks/native_sweep.py [--repeats 1] [--serial] [--points 1000]
"""

import argparse
import csv
import io
import os
import subprocess
import sys
import time
from pathlib import Path

from common import machine

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
BUILD = ROOT / "build" / "bench" / "sweep"


TAV = Path(sys.executable).parent / "tav"
MISSION = ROOT / "examples" / "earth_boost_glide.toml"


def grid(points):
    """--grid flags of a 10 x 10 x 10 grid (cut to the first `points` in product order)."""
    n = round(points ** (1 / 3))
    assert n**3 == points, "--points must be a cube (1000 = 10^3)"
    lin = lambda a, b: ",".join(f"{a + (b - a) * i / (n - 1):.6g}" for i in range(n))  # noqa
    return [
        "--grid",
        f"V_0={lin(1500.0, 3500.0)}",
        "--grid",
        f"Lambda={lin(2.0, 6.5)}",
        "--grid",
        f"ballistic_coefficient={lin(200.0, 2000.0)}",
    ]


def summary(path):
    """The summary table without its comments and its wall-time column."""
    lines = [x for x in Path(path).read_text().splitlines() if not x.startswith("#")]
    rows = list(csv.reader(io.StringIO("\n".join(lines))))
    drop = rows[0].index("seconds")
    return [r[:drop] + r[drop + 1 :] for r in rows], rows[0].index("rows")


def sweep(fmu, flags, out):
    t0 = time.perf_counter()
    proc = subprocess.run(
        [
            str(TAV),
            "sweep",
            str(MISSION),
            "--fmu",
            str(fmu),
            *flags,
            "-o",
            str(out),
            "--no-progress",
        ],
        capture_output=True,
        text=True,
    )
    seconds = time.perf_counter() - t0
    if proc.returncode != 0:
        raise SystemExit(f"tav sweep failed:\n{proc.stdout}\n{proc.stderr}")
    return seconds


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=1000)
    ap.add_argument("--repeats", type=int, default=1)
    ap.add_argument("--serial", action="store_true", help="also run the sweeps point by point")
    args = ap.parse_args(argv)

    from tavtools.build_fmi2 import build_tav
    from tavtools.build_native import build_native

    BUILD.mkdir(parents=True, exist_ok=True)
    fmus = {
        "native": build_native(BUILD / "native" / "TAV.fmu"),
        "pythonfmu": build_tav(BUILD / "TAV.fmu"),
    }
    modes = {"2 Dask workers": []}
    if args.serial:
        modes["serial"] = ["--serial"]
    print(
        f"{args.points}-point tav sweep of {MISSION.relative_to(ROOT)} (V_0 x Lambda x "
        f"ballistic_coefficient); {machine()}"
    )
    print(f"load average before: {os.getloadavg()[0]:.2f}")
    best = {}
    tables = {}
    for r in range(args.repeats):
        for mode, flags in modes.items():
            for name, fmu in fmus.items():
                out = BUILD / f"{name}_{mode.split()[0]}.csv"
                t = sweep(fmu, grid(args.points) + flags, out)
                best[name, mode] = min(t, best.get((name, mode), t))
                tables[name, mode] = summary(out)
                print(f"  run {r + 1}, {mode:14s} {name:9s} {t:7.1f} s")
    table, rows_col = tables["native", "2 Dask workers"]
    steps = sum(int(row[rows_col]) for row in table[1:])
    same = all(t[0] == table for t in tables.values())
    print(f"communication steps in the sweep: {steps} ({steps / args.points:.0f} a point)")
    print(f"{'mode':16s} {'FMU':10s} {'wall s':>8s} {'ms/point':>9s} {'us/step':>8s}")
    for (name, mode), t in best.items():
        print(f"{mode:16s} {name:10s} {t:8.1f} {t / args.points * 1e3:9.1f} {t / steps * 1e6:8.2f}")
    for mode in modes:
        n, p = best["native", mode], best["pythonfmu", mode]
        print(
            f"{mode}: the pythonfmu FMU takes {p / n:.2f}x the native one's time, "
            f"+{(p - n) / args.points * 1e3:.1f} ms a point, +{(p - n) / steps * 1e6:.2f} us a "
            f"step"
        )
    print(f"summaries identical but for the wall time per point: {same}")
    if not same:
        raise SystemExit(1)


if __name__ == "__main__":
    main()
