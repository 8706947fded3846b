"""Microseconds per communication step of the native TAV.fmu, against a do-nothing C FMU built
the same way (the same sources and FMI layer compiled with -DTAV_FLOOR: a step only checks its
size), in a plain C master (native_step_cost.c), through fmpy and through libcosim; and the
pythonfmu TAV.fmu in the same C master on the point-mass entry, reading one output and all.

Per-step cost = (long run - short run) / (extra steps), best of the repeats, so instantiation,
initialisation and start-up drop out. Cases: the glide of benchmarks/fmu_step_cost.py (upsilon_0
10, L/D 5, steps of 0.001 tau) in dynamics 1, 2, 3, and the Mars point-mass entry of
examples/mars_glide.toml (3.4 km/s at 75 km, level: a phugoid about the equilibrium glide; steps
of 0.1 s = 0.0013 tau), all at the default rtol 1e-12; and that Mars entry at dynamics 4 beside
dynamics 3 (section 1c: each rotation the start allows and each atmosphere, the added
microseconds and the ratio, issue 14's 1.5x; and comparable flights over the standard
atmospheres of Venus and Titan, with the integrator's accepted and rejected steps).

    python benchmarks/native_step_cost.py [--repeats 5] [--against OTHER/TAV.fmu
        [--against-src OTHER_TREE]] [--level4-only]

--against: also the C-master rows of another native TAV.fmu (e.g. one built from an earlier
commit), each case alternating between the two builds, so a change is measured in one run;
--against-src: the source tree that build came from, whose tavmodel counts its solver steps.
--level4-only: only section 1c.
"""

import argparse
import json
import os
import subprocess
import sys
import sysconfig
import time
import zipfile
from pathlib import Path

from common import machine
from fmu_src import interface

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
BUILD = ROOT / "build" / "bench" / "native"

VR = {v.name: i for i, v in enumerate(interface.VARIABLES)}
INTEGERS = {v.name for v in interface.VARIABLES if v.type == "Integer"}
OUTPUTS = [v.name for v in interface.VARIABLES if v.causality == "output" and v.type == "Real"]
GLIDE = dict(upsilon_0=10.0, Lambda=5.0, eta=0.0)
CASES = {  # name: (start values, communication step in the FMU's time unit)
    "dynamics 1, glide": (dict(GLIDE, dynamics=1), 0.001),
    "dynamics 2, glide": (dict(GLIDE, dynamics=2, i_sp=1e300), 0.001),
    "dynamics 3, glide": (
        dict(
            GLIDE,
            dynamics=3,
            mu_0=(1 / 10.0**2 - 1 / 19.4**2) / 5.0,
            theta_0=-1 / 5.0 / (1 + 10.0**2),
        ),
        0.001,
    ),
    "dynamics 3, Mars entry (phugoid)": (
        dict(
            planet=2,
            dynamics=3,
            V_0=3400.0,
            h_0=75000.0,
            theta_0=0.0,
            ballistic_coefficient=400.0,
            Lambda=3.0,
            eta=0.0,
        ),
        0.1,
    ),
}
#: the Mars entry above at dynamics 4 (tavmodel.spherical), beside dynamics 3: the same start in
#: planet mode, each (rotation, atmosphere); due west, since 3.4 km/s due east is above Mars's
#: circular speed at 75 km (refused). Every one flies past the long run's 4100 s.
MARS_ENTRY = CASES["dynamics 3, Mars entry (phugoid)"]
LEVEL4_CASES = {
    "dynamics 3": MARS_ENTRY,
    "dynamics 4, isothermal, still": (dict(MARS_ENTRY[0], dynamics=4), 0.1),
    "dynamics 4, isothermal, west": (dict(MARS_ENTRY[0], dynamics=4, rotation=2), 0.1),
    "dynamics 4, Mars-GRAM, still": (dict(MARS_ENTRY[0], dynamics=4, atmosphere=1), 0.1),
    "dynamics 4, Mars-GRAM, west": (
        dict(MARS_ENTRY[0], dynamics=4, rotation=2, atmosphere=1),
        0.1,
    ),
}
#: comparable flights over the other tabulated standard atmospheres (the Mars entry's L/D and
#: ballistic coefficient, level starts high in each table), which also fly past 4100 s
OTHER_ATMOSPHERES = {
    "dynamics 4, VIRA (Venus), still": (
        dict(MARS_ENTRY[0], planet=3, dynamics=4, atmosphere=1, V_0=6000.0, h_0=110000.0),
        0.1,
    ),
    "dynamics 4, Titan-GRAM, still": (
        dict(MARS_ENTRY[0], planet=4, dynamics=4, atmosphere=1, V_0=1500.0, h_0=300000.0),
        0.1,
    ),
}
TARGET_US = {
    "dynamics 1, glide": 0.2,
    "dynamics 2, glide": 0.2,
    "dynamics 3, Mars entry (phugoid)": 0.5,
}


def build():
    from tavtools.build_fmi2 import build_tav
    from tavtools.build_native import build_native

    BUILD.mkdir(parents=True, exist_ok=True)
    fmus = {
        "native": build_native(BUILD / "TAV.fmu"),
        "floor": build_native(BUILD / "floor" / "TAV.fmu", defines=["TAV_FLOOR"]),
        "pythonfmu": build_tav(BUILD / "pythonfmu" / "TAV.fmu"),
    }
    dirs = {}
    for name, fmu in fmus.items():
        d = BUILD / f"{name}_dir"
        with zipfile.ZipFile(fmu) as z:
            z.extractall(d)
        dirs[name] = d
    master = BUILD / "native_step_cost"
    subprocess.run(
        ["cc", "-std=c99", "-O2", "-o", str(master), str(HERE / "native_step_cost.c"), "-ldl"],
        check=True,
    )
    return fmus, dirs, master


def guid(fmu_dir):
    import xml.etree.ElementTree as ET

    return ET.parse(fmu_dir / "modelDescription.xml").getroot().get("guid")


def python_env():
    """What a C host needs to load the pythonfmu FMU (README, Non-Python hosts)."""
    d, n = sysconfig.get_config_var("LIBDIR"), sysconfig.get_config_var("INSTSONAME")
    cands = [Path(d) / n, Path(d) / (sysconfig.get_config_var("MULTIARCH") or "") / n]
    lib = next((str(p) for p in cands if p.exists()), None)
    env = dict(os.environ, PYTHONHOME=sys.base_prefix, PYTHONNOUSERSITE="1")
    if lib:
        env["TAV_LIBPYTHON"] = lib
    return env


def c_master(master, fmu_dir, start, dt, reads, short, long, repeats, env=None):
    args = [
        str(master),
        str(fmu_dir),
        guid(fmu_dir),
        repr(dt),
        str(short),
        str(long),
        str(repeats),
        ",".join(str(VR[r]) for r in reads),
    ]
    args += [f"{'i' if k in INTEGERS else 'r'}:{VR[k]}={v!r}" for k, v in start.items()]
    cmd = ["taskset", "-c", "0"] + args if os.path.exists("/usr/bin/taskset") else args
    out = subprocess.run(cmd, capture_output=True, text=True, env=env, check=True)
    return json.loads(out.stdout)["us_per_step"]


def fmpy_run(fmu, start, dt, n):
    from fmpy import simulate_fmu

    t0 = time.perf_counter()
    simulate_fmu(str(fmu), start_values=start, stop_time=n * dt, output_interval=dt)
    return time.perf_counter() - t0


LIBCOSIM = r"""
import json, sys, time
from fmpy import read_model_description
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimSlave import CosimLocalSlave
fmu, n, start, step = sys.argv[1], int(sys.argv[2]), json.loads(sys.argv[3]), int(sys.argv[4])
var = {v.name: v for v in read_model_description(fmu).modelVariables}
ex = CosimExecution.from_step_size(step_size=step)
i = ex.add_local_slave(CosimLocalSlave(fmu_path=fmu, instance_name="x"))
for k, val in start.items():
    if var[k].type == "Real":
        ex.real_initial_value(i, var[k].valueReference, float(val))
    else:
        ex.integer_initial_value(i, var[k].valueReference, int(val))
t0 = time.perf_counter()
ok = ex.simulate_until(n * step)
print("RESULT " + json.dumps({"ok": bool(ok), "seconds": time.perf_counter() - t0}), flush=True)
"""


def libcosim_run(fmu, start, dt, n):
    out = subprocess.run(
        [
            "taskset",
            "-c",
            "0",
            sys.executable,
            "-c",
            LIBCOSIM,
            str(fmu),
            str(n),
            json.dumps(start),
            str(round(dt * 1e9)),
        ],
        capture_output=True,
        text=True,
        check=True,
    )
    r = json.loads(next(x for x in out.stdout.splitlines() if x.startswith("RESULT "))[7:])
    assert r["ok"], r
    return r["seconds"]


def paired(run, fmus, start, dt, short, long, repeats):
    """us per step of each FMU (best of the repeats) and the median over the repeats of the
    per-repeat ratio native / floor. Within a repeat the four runs follow each other (floor
    short, native short, floor long, native long), so that a slow moment of the shared machine
    hits both FMUs of a ratio alike; the median drops the repeats it did not."""
    best, ratios = {}, []
    for _ in range(repeats):
        t = {}
        for n in (short, long):
            for name, fmu in fmus.items():
                t[name, n] = run(fmu, start, dt, n)
                best[name, n] = min(best.get((name, n), t[name, n]), t[name, n])
        ratios.append(
            (t["native", long] - t["native", short]) / (t["floor", long] - t["floor", short])
        )
    per_step = {
        name: (best[name, long] - best[name, short]) / (long - short) * 1e6 for name in fmus
    }
    return per_step, sorted(ratios)[len(ratios) // 2]


def against(master, dirs, a, rounds=3):
    """The C-master rows of --against beside this build's: per case, rounds of (against, this),
    each the best of a.repeats; the best of the rounds."""
    print()
    print(
        f"1b. plain C master, one output read per step: --against {a.against} and this build "
        f"(us per step, best of {rounds} alternating rounds)"
    )
    print(f"{'case':<36}{'against':>9}{'this':>8}{'added ns':>10}")
    for name, (start, dt) in CASES.items():
        best = {}
        for _ in range(rounds):
            for key in ("against", "native"):
                us = c_master(master, dirs[key], start, dt, ["upsilon"], a.short, a.long, a.repeats)
                best[key] = min(best.get(key, us), us)
        print(
            f"{name:<36}{best['against']:9.3f}{best['native']:8.3f}"
            f"{(best['native'] - best['against']) * 1e3:10.1f}"
        )


def level4(master, dirs, a, rounds=3):
    """Dynamics 4 beside dynamics 3 on the Mars entry, one output read per step: per case,
    rounds over all the cases in turn (a slow moment of the machine hits them alike), each the
    best of a.repeats; the best of the rounds. Added us and the ratio are against dynamics 3
    (of the same build); the Venus and Titan flights have no dynamics 3 twin here. With
    --against, that build's rows beside this one's, measured in the same rounds."""
    builds = ["native"] + (["against"] if "against" in dirs else [])
    cases = {**LEVEL4_CASES, **OTHER_ATMOSPHERES}
    print()
    print(
        "1c. plain C master, one output read per step: dynamics 4 beside dynamics 3 on the Mars "
        f"entry (us per step, best of {rounds} rounds; issue 14 asks level 4 within 1.5x)"
    )
    head = f"{'case':<36}{'us/step':>9}{'added us':>10}{'ratio':>7}{'steps':>7}{'rejected':>10}"
    print(head + ("   | against:" + head[36:] if "against" in dirs else ""))
    best = {}
    for _ in range(rounds):
        for name, (start, dt) in cases.items():
            for b in builds:
                us = c_master(master, dirs[b], start, dt, ["upsilon"], a.short, a.long, a.repeats)
                best[b, name] = min(best.get((b, name), us), us)
    roots = {"native": ROOT, "against": a.against_src}
    for name in cases:
        row = f"{name:<36}"
        for b in builds:
            us, base = best[b, name], best[b, "dynamics 3"]
            steps = solver_steps(*cases[name], a.short, a.long, roots[b])
            ratio = f"{us / base:7.2f}" if name in LEVEL4_CASES else f"{'':7}"
            added = f"{us - base:10.3f}" if name in LEVEL4_CASES else f"{'':10}"
            accepted, rejected = steps if steps else ("?", "?")
            row += ("   | " if b == "against" else "") + f"{us:9.3f}{added}{ratio}"
            row += f"{accepted:>7}{rejected:>10}"
        print(row)
    print(
        "   steps, rejected: the DOP853 steps accepted and rejected between the short and the "
        "long run's ends (the native FMU takes the Python runtime's, bit for bit; tavmodel "
        "counts them; for --against, that of --against-src, '?' without it)"
    )


STEPS = r"""
import json, sys
from tavmodel import planets
from tavmodel.planet_flight import PlanetFlight
start, dt, short, long = json.loads(sys.argv[1])
kw = {k: v for k, v in start.items() if k != "planet"}
f = PlanetFlight(planets.BY_INDEX[start["planet"]], **kw)
f.advance(short * dt)
n, r = f.flight.solver.n_steps, f.flight.solver.n_rejected
f.advance(long * dt)
print(json.dumps([f.flight.solver.n_steps - n, f.flight.solver.n_rejected - r]))
"""


def solver_steps(start, dt, short, long, root=ROOT):
    """(accepted, rejected): the integrator steps PlanetFlight takes between t = short dt and
    long dt, the native FMU's, whose flight is the Python's step for step; counted by the
    tavmodel of the tree root (None for no tree), in a process of its own."""
    if root is None:
        return None
    out = subprocess.run(
        [sys.executable, "-c", STEPS, json.dumps([start, dt, short, long])],
        capture_output=True,
        text=True,
        check=True,
        env=dict(os.environ, PYTHONPATH=str(root)),  # that tree's tavmodel, first
    )
    return tuple(json.loads(out.stdout))


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--short", type=int, default=1000)
    p.add_argument("--long", type=int, default=41000)
    p.add_argument("--skip-importers", action="store_true", help="only the C master")
    p.add_argument("--against", type=Path, help="another native TAV.fmu to compare with")
    p.add_argument("--against-src", type=Path, help="the source tree --against was built from")
    p.add_argument("--level4-only", action="store_true", help="only section 1c")
    a = p.parse_args()
    fmus, dirs, master = build()
    if a.against:
        dirs["against"] = BUILD / "against_dir"
        with zipfile.ZipFile(a.against) as z:
            z.extractall(dirs["against"])
    print(f"machine: {machine()}")
    print(f"C master pinned to CPU 0; steps {a.long} - {a.short}, best of {a.repeats}")
    if a.level4_only:
        level4(master, dirs, a)
        return
    print()
    print("1. plain C master, one output read per step (us per communication step)")
    print(f"{'case':<36}{'floor':>8}{'native':>8}{'added':>8}{'all outputs':>13}{'target':>8}")
    for name, (start, dt) in CASES.items():
        floor = c_master(master, dirs["floor"], start, dt, ["upsilon"], a.short, a.long, a.repeats)
        nat = c_master(master, dirs["native"], start, dt, ["upsilon"], a.short, a.long, a.repeats)
        every = c_master(master, dirs["native"], start, dt, OUTPUTS, a.short, a.long, a.repeats)
        target = TARGET_US.get(name)
        mark = "" if target is None else f"<= {target}" + (" ok" if nat <= target else " MISSED")
        print(f"{name:<36}{floor:8.3f}{nat:8.3f}{nat - floor:8.3f}{every:13.3f}{mark:>12}")
    if a.against:
        against(master, dirs, a)
    level4(master, dirs, a)
    print()
    start, dt = CASES["dynamics 3, Mars entry (phugoid)"]
    env = python_env()
    n_long = min(a.long, 11000)
    one = c_master(master, dirs["pythonfmu"], start, dt, ["upsilon"], a.short, n_long, 3, env)
    every = c_master(master, dirs["pythonfmu"], start, dt, OUTPUTS, a.short, n_long, 3, env)
    nat = c_master(master, dirs["native"], start, dt, ["upsilon"], a.short, a.long, a.repeats)
    print("2. the pythonfmu TAV.fmu in the same C master, Mars entry (us per step)")
    print(
        f"   one output {one:.2f}, all {len(OUTPUTS)} Real outputs {every:.2f}; native one "
        f"output {nat:.3f} ({one / nat:.0f}x less)"
    )
    if a.skip_importers:
        return
    print()
    print(
        "3. through importers (us per step, best of the repeats; ratio native / do-nothing C "
        "FMU, the median of the repeats' ratios; target <= 1.1)"
    )
    print(
        f"{'case':<36}{'fmpy floor':>11}{'native':>8}{'ratio':>7}{'libcosim floor':>16}"
        f"{'native':>8}{'ratio':>7}"
    )
    os.sched_setaffinity(0, {0})  # fmpy runs in this process: pinned as the others are
    pair = {"floor": fmus["floor"], "native": fmus["native"]}
    for name, (start, dt) in CASES.items():
        f, rf = paired(fmpy_run, pair, start, dt, 1000, 21000, a.repeats)
        c, rc = paired(libcosim_run, pair, start, dt, 2000, 22000, a.repeats)
        print(
            f"{name:<36}{f['floor']:11.2f}{f['native']:8.2f}{rf:7.3f}"
            f"{c['floor']:16.2f}{c['native']:8.2f}{rc:7.3f}"
        )


if __name__ == "__main__":
    main()
