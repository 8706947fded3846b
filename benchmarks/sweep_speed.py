"""What a sweep costs beside the flights themselves, measured side by side in one run.

1. 400 point-mass Earth glides (dynamics 3, V_0 from 1500 to 3495 m/s, L/D 3, 1 s steps to the
   ground: ~3300-4000 communication steps each) with the native TAV.fmu:
   - the FMU's own cost: a plain C master (benchmarks/plain_flights.c) flying the same flights,
     reading the outputs after every step;
   - `tav sweep --serial` (the compiled master loop), its wall time as the command reports it;
   - the per-point split: the point's mission and fmpy arguments (Python bookkeeping), the
     master's Python around a flight (start values, tables, summary), the master loop's C and
     the FMU;
   - fmpy's loop (`--master fmpy`) on the first 40 points, and the pythonfmu TAV.fmu on them
     with both masters.
2. The Earth boost-glide (examples/earth_boost_glide.toml: a 300 s boost, then the glide to the
   ground, up to 4000 steps) over V_0 x Lambda x ballistic_coefficient:
   - 20 000 points serially and on 2 local Dask workers (the speed-up);
   - 100 000 points on 2 workers (the wall time), and the memory of the command at 10 000 and
     100 000 points (its peak RSS, from /usr/bin/time or resource).

    python benchmarks/sweep_speed.py [--quick]

--quick: 1/10 of every count (a check that the script runs, not a measurement).
"""

import argparse
import csv
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
BIN = Path(sys.executable).parent
TAV = str(BIN / "tav")
NATIVE = ROOT / "build" / "native" / "TAV.fmu"
PYFMU = ROOT / "build" / "TAV.fmu"
BOOST_GLIDE = ROOT / "examples" / "earth_boost_glide.toml"

GLIDE = """
[mission]
title = "Earth point-mass glides"
planet = "Earth"
dynamics = 3
stop_time = 20000.0
output_interval = 1.0

[parameters]
ballistic_coefficient = 400.0

[[schedule]]
t = 0.0
eta = 0.0
Lambda = 3.0
"""


def machine():
    return f"{os.cpu_count()} cores, Python {sys.version.split()[0]}, {sys.platform}"


def ensure_fmus():
    if not NATIVE.exists():
        subprocess.run([TAV, "build", "--native"], check=True)
    if not PYFMU.exists():
        subprocess.run([TAV, "build"], check=True)


def values(a, b, n):
    return ",".join(f"{a + (b - a) * i / max(n - 1, 1):.6g}" for i in range(n))


TIME = "/usr/bin/time"  # GNU time: the peak RSS of the command's own process (%M, KiB)


def run_sweep(args, work):
    """`tav sweep ARGS` in a child process: (the seconds it reports, wall seconds, the peak RSS
    of the command's process in MiB, nan without GNU time; the workers are not counted)."""
    cmd = [TAV, "sweep", *args, "--no-progress"]
    timed = os.path.exists(TIME)
    if timed:
        cmd = [TIME, "-f", "maxrss %M", *cmd]
    t0 = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True, cwd=work)
    wall = time.perf_counter() - t0
    if p.returncode != 0:
        raise SystemExit(f"tav sweep failed: {p.stderr.strip()}")
    m = re.search(r"in ([0-9.]+) s", p.stdout)
    rss = re.findall(r"maxrss (\d+)", p.stderr) if timed else []
    return float(m.group(1)), wall, int(rss[-1]) / 1024 if rss else float("nan")


def plain(fmu_dir, md, v0s, work, read=True):
    """The plain C master on the glides: seconds for all of them and the steps taken; read:
    every Real output read after every step (as a master recording them), else none."""
    exe = Path(work) / "plain_flights"
    subprocess.run(
        ["cc", "-std=c99", "-O2", "-o", str(exe), str(HERE / "plain_flights.c"), "-ldl"], check=True
    )
    vr = {v.name: v.valueReference for v in md.modelVariables}
    reads = [
        v.valueReference for v in md.modelVariables if v.causality == "output" and v.type == "Real"
    ]
    lines = [
        f"i:{vr['planet']}=1 i:{vr['dynamics']}=3 r:{vr['ballistic_coefficient']}=400 "
        f"r:{vr['V_0']}={v!r} r:{vr['eta']}=0 r:{vr['Lambda']}=3"
        for v in v0s
    ]
    best = None
    for _ in range(3):
        out = subprocess.run(
            [
                str(exe),
                str(fmu_dir),
                md.guid,
                "1.0",
                "20000",
                ",".join(map(str, reads)) if read else "-",
            ],
            input="\n".join(lines) + "\n",
            capture_output=True,
            text=True,
            check=True,
        )
        r = json.loads(out.stdout)
        best = r if best is None or r["seconds"] < best["seconds"] else best
    return best["seconds"], best["steps"]


def ceiling(fmu_dir, md, v0s, work, rounds=3):
    """What two cores give on perfectly parallel work of this kind: the plain C master flying
    the glides alone, then two copies of it at once (twice the work), best of `rounds`
    alternating; returns (seconds alone, wall seconds of the pair, the pair's speed-up)."""
    exe = Path(work) / "plain_flights"  # built by plain()
    vr = {v.name: v.valueReference for v in md.modelVariables}
    lines = "".join(
        f"i:{vr['planet']}=1 i:{vr['dynamics']}=3 r:{vr['ballistic_coefficient']}=400 "
        f"r:{vr['V_0']}={v!r} r:{vr['eta']}=0 r:{vr['Lambda']}=3\n"
        for v in v0s
    )
    cmd = [str(exe), str(fmu_dir), md.guid, "1.0", "20000", "-"]

    def run(copies):
        t0 = time.perf_counter()
        ps = [
            subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.DEVNULL, text=True)
            for _ in range(copies)
        ]
        for p in ps:
            p.stdin.write(lines)
            p.stdin.close()
        for p in ps:
            if p.wait() != 0:
                raise SystemExit("plain_flights failed")
        return time.perf_counter() - t0

    alone, pair = [], []
    for _ in range(rounds):
        alone.append(run(1))
        pair.append(run(2))
    return min(alone), min(pair), 2 * min(alone) / min(pair)


def split(fmu, mission_file, n):
    """Per-point microseconds of each part of the serial engine on the first n glides."""
    from tavtools import sweep as sw
    from tavtools.mission import load_mission
    from tavtools.model_description import read_model_description
    from tavtools.simulate import compiled_master

    md = read_model_description(fmu)
    base, _ = load_mission(mission_file, md, allow_sweep=True)
    g = sw.Grid({"V_0": [1500.0 + 5 * i for i in range(n)]})
    jobs = sw.GridJobs(base, g)
    digest, blob = sw.engine.fmu_bytes(fmu)
    directory, md = sw.extracted(digest, blob)
    loop = compiled_master(directory, md)
    t0 = time.perf_counter()
    kw = [jobs.kwargs(i, md) for i in range(n)]
    t_kwargs = time.perf_counter() - t0
    t0 = time.perf_counter()
    flown = [loop.fly(**k, trajectory=False) for k in kw]
    t_fly = time.perf_counter() - t0
    # the master's fixed Python cost: the same flights cut to one step
    short = [dict(k, stop_time=k["output_interval"]) for k in kw]
    t0 = time.perf_counter()
    for k in short:
        loop.fly(**k, trajectory=False)
    t_fixed = time.perf_counter() - t0
    t0 = time.perf_counter()
    for i in range(n):
        sw.fly_point(directory, md, jobs, i, recording=sw.Recording(trajectories=False))
    t_point = time.perf_counter() - t0
    t0 = time.perf_counter()
    sw.engine.fly_grid_points(directory, md, jobs, list(range(n)))
    t_batch = time.perf_counter() - t0
    rows = sum(f.rows for f in flown)
    return dict(
        kwargs=t_kwargs / n,
        fly=t_fly / n,
        fixed=t_fixed / n,
        point=t_point / n,
        batch=t_batch / n,
        rows=rows / n,
    )


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    a = ap.parse_args()
    k = 10 if a.quick else 1
    ensure_fmus()
    from fmpy import extract

    from tavtools.model_description import read_model_description

    print(f"# sweep speed ({machine()})")
    work = tempfile.mkdtemp(prefix="tav_bench_sweep_")
    mission = Path(work) / "glides.toml"
    mission.write_text(GLIDE)
    n = 400 // k
    v0s = [1500.0 + 5 * i for i in range(n)]
    md = read_model_description(NATIVE)
    fmu_dir = extract(str(NATIVE), os.path.join(work, "native"))
    grid = ["--grid", "V_0=" + ",".join(repr(v) for v in v0s)]
    # three rounds of the three, alternating (this shared machine's speed drifts by up to 2x
    # over minutes): the best of each
    bare, read, swept = [], [], []
    for _ in range(3):
        t, steps = plain(fmu_dir, md, v0s, work, read=False)
        bare.append(t)
        read.append(plain(fmu_dir, md, v0s, work)[0])
        swept.append(
            run_sweep([str(mission), "--fmu", str(NATIVE), "--serial", *grid, "-o", "a.csv"], work)
        )
    t_bare, t_plain = min(bare), min(read)
    t_sweep, wall, _ = min(swept)
    print(f"\n## {n} point-mass Earth glides, native FMU, serially ({steps / n:.0f} steps each)")
    print(
        f"plain C master, stepping only:         {t_bare:7.3f} s  "
        f"{1e6 * t_bare / steps:6.3f} us/step  {1e3 * t_bare / n:6.3f} ms/point"
    )
    print(
        f"plain C master, reading the outputs:   {t_plain:7.3f} s  "
        f"{1e6 * t_plain / steps:6.3f} us/step  {1e3 * t_plain / n:6.3f} ms/point"
    )
    print(
        f"tav sweep --serial (as it reports):    {t_sweep:7.3f} s  "
        f"{1e6 * t_sweep / steps:6.3f} us/step  {1e3 * t_sweep / n:6.3f} ms/point  "
        f"ratio {t_sweep / t_bare:.2f}x stepping only (+{1e6 * (t_sweep - t_bare) / n:.0f} "
        f"us/point), {t_sweep / t_plain:.2f}x reading (+{1e6 * (t_sweep - t_plain) / n:.0f} "
        f"us/point); the command's wall with Python's start {wall:.2f} s"
    )
    one, two, gain = ceiling(fmu_dir, md, v0s, work)
    print(
        f"this machine's ceiling for 2 workers: one plain C master {one:.3f} s, two at once "
        f"(twice the flights) {two:.3f} s: {gain:.2f}x the work per second (2x were the cores "
        f"independent)"
    )
    s = split(NATIVE, mission, n)
    fmu_us = 1e6 * t_bare / n
    print(
        "per point (us): "
        f"mission + fmpy arguments {1e6 * s['kwargs']:.0f}; "
        f"master's Python around a flight {1e6 * s['fixed']:.0f}; "
        f"master loop's C {1e6 * (s['fly'] - s['fixed']) - fmu_us:.0f}; "
        f"FMU {fmu_us:.0f}; "
        f"a whole point flown alone {1e6 * s['point']:.0f} "
        f"(the rest: summary row, timing {1e6 * (s['point'] - s['fly'] - s['kwargs']):.0f}); "
        f"a point of a batch flown in one call, as tav sweep flies them, {1e6 * s['batch']:.0f}"
    )
    m = max(4, 40 // k)
    t_fmpy, _, _ = run_sweep(
        [
            str(mission),
            "--fmu",
            str(NATIVE),
            "--serial",
            "--master",
            "fmpy",
            "--grid",
            "V_0=" + ",".join(map(repr, v0s[:m])),
            "-o",
            "b.csv",
        ],
        work,
    )
    t_c40, _, _ = run_sweep(
        [
            str(mission),
            "--fmu",
            str(NATIVE),
            "--serial",
            "--grid",
            "V_0=" + ",".join(map(repr, v0s[:m])),
            "-o",
            "c.csv",
        ],
        work,
    )
    print(
        f"first {m} points, native:    compiled loop {1e3 * t_c40 / m:7.2f} ms/point, "
        f"fmpy's loop {1e3 * t_fmpy / m:7.2f} ms/point ({t_fmpy / t_c40:.0f}x)"
    )
    p_c, _, _ = run_sweep(
        [
            str(mission),
            "--fmu",
            str(PYFMU),
            "--serial",
            "--grid",
            "V_0=" + ",".join(map(repr, v0s[:m])),
            "-o",
            "d.csv",
        ],
        work,
    )
    p_f, _, _ = run_sweep(
        [
            str(mission),
            "--fmu",
            str(PYFMU),
            "--serial",
            "--master",
            "fmpy",
            "--grid",
            "V_0=" + ",".join(map(repr, v0s[:m])),
            "-o",
            "e.csv",
        ],
        work,
    )
    print(
        f"first {m} points, pythonfmu: compiled loop {1e3 * p_c / m:7.2f} ms/point, "
        f"fmpy's loop {1e3 * p_f / m:7.2f} ms/point ({p_f / p_c:.1f}x)"
    )

    print("\n## the Earth boost-glide over V_0 x Lambda x ballistic_coefficient, native FMU")

    def grid_args(nv, nl, nb):
        return [
            "--grid",
            f"V_0={values(1500, 3500, nv)}",
            "--grid",
            f"Lambda={values(2.0, 6.5, nl)}",
            "--grid",
            f"ballistic_coefficient={values(200, 2000, nb)}",
        ]

    g20 = grid_args(50 // k, 40, 10)
    n20 = (50 // k) * 40 * 10
    sers, pars = [], []
    for _ in range(2):  # alternating, the best of each (the machine's speed drifts)
        sers.append(
            run_sweep(
                [str(BOOST_GLIDE), "--fmu", str(NATIVE), "--serial", *g20, "-o", "s20.csv"], work
            )[0]
        )
        pars.append(
            run_sweep([str(BOOST_GLIDE), "--fmu", str(NATIVE), *g20, "-o", "p20.csv"], work)[0]
        )
    ser, par = min(sers), min(pars)
    print(
        f"{n20} points: serial {ser:6.1f} s ({1e3 * ser / n20:.3f} ms/point), "
        f"2 workers {par:6.1f} s ({1e3 * par / n20:.3f} ms/point): speed-up {ser / par:.2f}x "
        f"(the machine's ceiling measured above: {gain:.2f}x)"
    )
    n10 = (50 // k) * 20 * 10
    t10, w10, rss10 = run_sweep(
        [str(BOOST_GLIDE), "--fmu", str(NATIVE), *grid_args(50 // k, 20, 10), "-o", "p10.csv"], work
    )
    n100 = (50 // k) * 40 * 50
    t100, w100, rss100 = run_sweep(
        [str(BOOST_GLIDE), "--fmu", str(NATIVE), *grid_args(50 // k, 40, 50), "-o", "p100.csv"],
        work,
    )
    print(
        f"{n100} points on 2 workers: {t100:.1f} s as reported, {w100:.1f} s wall "
        f"({1e3 * t100 / n100:.3f} ms/point)"
    )
    print(
        f"peak RSS of the command's process (workers apart): {rss10:.0f} MiB at {n10} "
        f"points, {rss100:.0f} MiB at {n100} points"
    )
    with open(Path(work) / "p100.csv", newline="") as f:
        rows = list(csv.reader(line for line in f if not line.startswith("#")))
    ok = sum(r[rows[0].index("status")] == "ok" for r in rows[1:])
    print(f"the {n100}-point table: {len(rows) - 1} rows, {ok} ok")


if __name__ == "__main__":
    main()
