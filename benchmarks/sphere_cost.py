"""What a level-4 atmosphere costs per mu evaluation in the native FMU's C (tav_sphere_mu,
fmu_native/src/tav_sphere.c) for each planet and atmosphere, against the bare isothermal
exp() (mu_ground exp(-zeta - ln m), inline), and Sphere.mu_at in Python on the same points, in
one run. The right-hand side asks for mu some 13 times per integrator step.

Points: zeta in [0, 15] (0-125 km on Earth), ln m in [-0.5, 0]; "random" draws them uniformly
(every call in another layer or cell: the branch predictor's worst case), "descent" walks zeta
down smoothly as a flight does. The ballistic coefficient is 300 kg/m^2. Best of --repeats.

    python benchmarks/sphere_cost.py [--n 100000] [--repeats 20]

Run pinned on a busy machine: taskset -c 0 .venv/bin/python benchmarks/sphere_cost.py
"""

import argparse
import random
import subprocess
import timeit
from pathlib import Path

from common import machine
from fmu_native import sphere_tables
from fmu_native.generate import SRC, equations_header
from tavmodel import codes, planets
from tavmodel import spherical as sp
from tavtools import compiler
from tavtools.build_native import CFLAGS

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
BUILD = ROOT / "build" / "bench" / "sphere"


def build():
    BUILD.mkdir(parents=True, exist_ok=True)
    (BUILD / "tav_sphere_tables.h").write_text(sphere_tables.header())
    (BUILD / "tav_equations.h").write_text(equations_header())
    exe = BUILD / "sphere_cost"
    flags = [f for f in CFLAGS if f not in ("-shared", "-fPIC", "-fvisibility=hidden")]
    compiler.run(
        flags
        + [f"-I{SRC}", f"-I{BUILD}", str(HERE / "sphere_cost.c"), str(SRC / "tav_sphere.c")]
        + [str(SRC / "tav_checks.c"), "-lm", "-o", str(exe)],
        "sphere benchmark",
    )
    return exe


def python_ns(sphere, n, repeats):
    """ns per Sphere.mu_at call on random points, less the loop's own cost."""
    rng = random.Random(20261216)
    pts = [(15.0 * rng.random(), -0.5 * rng.random()) for _ in range(n)]
    f = sphere.mu_at
    calls = min(timeit.repeat(lambda: [f(z, m) for z, m in pts], number=1, repeat=repeats))
    loop = min(timeit.repeat(lambda: [(z, m) for z, m in pts], number=1, repeat=repeats))
    return (calls - loop) / n * 1e9


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=100_000)
    ap.add_argument("--repeats", type=int, default=20)
    args = ap.parse_args()
    out = subprocess.run(
        [str(build()), str(args.n), str(args.repeats)], check=True, capture_output=True, text=True
    ).stdout.split("\n")
    rows = {}
    for line in filter(None, out):
        planet, kind, random_ns, descent_ns = line.split()
        rows[planet, kind] = (float(random_ns), float(descent_ns))
    base = rows.pop(("exp", "inline"))
    print(machine())
    print(
        "| atmosphere | C random, ns/call | added ns | ratio to exp | C descent, ns/call "
        "| added ns | ratio to exp | Python mu_at, ns/call |"
    )
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    print(f"| exp() inline | {base[0]:.1f} | +0.0 | 1.0 | {base[1]:.1f} | +0.0 | 1.0 | |")
    for code in sorted(codes.PLANETS):
        planet = planets.BY_INDEX[code]
        for atmosphere, kind in enumerate(("isothermal", "standard")):
            r, d = rows[planet.name, kind]
            sphere = sp.Sphere.of_planet(planet, 300.0, atmosphere=atmosphere)
            py = python_ns(sphere, min(args.n, 20_000), max(3, args.repeats // 4))
            name = f"{planet.name}, {kind}"
            if atmosphere == 1:
                name += f" ({planet.standard_atmosphere()!r})"
            print(
                f"| {name} | {r:.1f} | {r - base[0]:+.1f} | {r / base[0]:.1f} | {d:.1f} "
                f"| {d - base[1]:+.1f} | {d / base[1]:.1f} | {py:.0f} |"
            )


if __name__ == "__main__":
    main()
