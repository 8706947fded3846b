"""Per-step cost of dynamics 5 against dynamics 4 on the same flight (issue 22, item 5: a level-5
step within 1.5x a level-4 step, in Flight and in the native FMU), measured side by side.

1. Flight, in-process (Flight.set_inputs + Flight.advance per communication step, as the FMU's
   logic calls them), on level4_cost.py's two Earth flights: a point-mass entry with a phugoid
   (6.1 km/s at 88 km, L/D 2, thrust 0.05 g) and a lifting glide (6 km/s at 80 km, L/D 0.5).
   Level 4 due east in the isothermal and the US 1976 atmosphere; level 5 on the same flight
   (the equator due east, unbanked, inverse-square: level 4's flight in seven states), and off
   it (latitude 0.5, heading 0.3, banked 0.3 rad, with J2). Communication steps 0.01 and 0.1 in
   tau, masters "constant" and "changing" (L/D and thrust +-10 % sinusoids set at every step).
   The best of --repeats runs, the levels alternating within each round.
2. The native FMU in a plain C master (native_step_cost.c, pinned to CPU 0, one output read
   per step), on native_step_cost.py's Mars entry (3.4 km/s at 75 km, a phugoid; steps of 0.1 s):
   dynamics 4 due west beside dynamics 5 due west on the equator and off it, both atmospheres.

    python benchmarks/level5_cost.py [--repeats 5] [--short 1000] [--long 41000]
"""

import argparse
import math
import subprocess
import zipfile
from pathlib import Path

from common import machine
from level4_cost import EARTH, FLIGHTS, MASTERS, STEPS, run
from native_step_cost import MARS_ENTRY, c_master

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
BUILD = ROOT / "build" / "bench" / "level5"
from tavmodel import spherical as sp  # noqa: E402
from tavmodel.flight import Flight  # noqa: E402

BETA = 300.0
#: name: (dynamics, atmosphere, the level-5 arguments)
LEVELS = {
    "4 iso east": (4, 0, None),
    "5 iso equator": (5, 0, {}),
    "5 iso banked J2": (5, 0, dict(latitude_0=0.5, heading_0=0.3, sigma=0.3, j2=EARTH.J2)),
    "4 std east": (4, 1, None),
    "5 std equator": (5, 1, {}),
    "5 std banked J2": (5, 1, dict(latitude_0=0.5, heading_0=0.3, sigma=0.3, j2=EARTH.J2)),
}
BASE = {"5 iso equator": "4 iso east", "5 iso banked J2": "4 iso east"}
BASE.update({"5 std equator": "4 std east", "5 std banked J2": "4 std east"})


def make(flight, level):
    V0, h0, theta0, Lam, eta, I_sp, _ = FLIGHTS[flight]
    dynamics, atmosphere, extra = LEVELS[level]
    kw = dict(
        upsilon_0=V0 / EARTH.V_H,
        upsilon_o=EARTH.upsilon_o,
        i_sp=I_sp / EARTH.t_H,
        g_ratio=EARTH.g_ratio,
        eta=eta,
        Lambda=Lam,
        theta_0=theta0,
        zeta_0=h0 / EARTH.H,
    )
    sphere = sp.Sphere.of_planet(EARTH, BETA, 1, atmosphere)  # due east, the Earth's rate
    return Flight(dynamics, sphere=sphere, **kw, **(extra or {}))


def library(repeats):
    print("1. Flight in-process: us per communication step, and the ratio to level 4 due east")
    print(
        "| flight | h | master | level | us/step | ratio to 4 | added us | integrator steps "
        "| us per integrator step |"
    )
    print("|---|---:|---|---|---:|---:|---:|---:|---:|")
    worst = {}
    for flight in FLIGHTS:
        for h in STEPS:
            n = int(round(FLIGHTS[flight][-1] / h))
            for master in MASTERS:
                best, steps = {lv: math.inf for lv in LEVELS}, {}
                for _ in range(repeats):
                    for lv in LEVELS:
                        t, s, reason = run(flight, lv, h, master, make)
                        assert reason is None, (flight, lv, reason)
                        best[lv] = min(best[lv], t)
                        steps[lv] = s
                for lv in LEVELS:
                    us = best[lv] / n * 1e6
                    base = best[BASE.get(lv, lv)] / n * 1e6
                    if lv in BASE:
                        worst[lv] = max(worst.get(lv, 0.0), us / base)
                    print(
                        f"| {flight} | {h} | {master} | {lv} | {us:.2f} | {us / base:.2f} | "
                        f"{us - base:+.2f} | {steps[lv]} | {best[lv] / steps[lv] * 1e6:.1f} |",
                        flush=True,
                    )
    print("worst ratio to level 4: " + ", ".join(f"{k} {v:.2f}" for k, v in worst.items()))


NATIVE_CASES = {  # the Mars entry: level 4 due west, level 5 on the equator due west and off it
    "4, isothermal, west": dict(dynamics=4, rotation=2),
    "5, isothermal, equator west": dict(dynamics=5, rotation=1, heading_0=3 * math.pi / 2),
    "5, isothermal, lat 0.5 banked J2": dict(
        dynamics=5, rotation=1, latitude_0=0.5, heading_0=4.0, sigma=0.3, gravity=1
    ),
    "4, Mars-GRAM, west": dict(dynamics=4, rotation=2, atmosphere=1),
    "5, Mars-GRAM, equator west": dict(
        dynamics=5, rotation=1, heading_0=3 * math.pi / 2, atmosphere=1
    ),
    "5, Mars-GRAM, lat 0.5 banked J2": dict(
        dynamics=5, rotation=1, latitude_0=0.5, heading_0=4.0, sigma=0.3, gravity=1, atmosphere=1
    ),
}


def native(a, rounds=3):
    from tavtools.build_native import build_native

    BUILD.mkdir(parents=True, exist_ok=True)
    fmu = build_native(BUILD / "TAV.fmu")
    d = BUILD / "native_dir"
    with zipfile.ZipFile(fmu) as z:
        z.extractall(d)
    master = BUILD / "native_step_cost"
    subprocess.run(
        ["cc", "-std=c99", "-O2", "-o", str(master), str(HERE / "native_step_cost.c"), "-ldl"],
        check=True,
    )
    start, dt = MARS_ENTRY
    print()
    print(
        f"2. the native FMU, plain C master pinned to CPU 0, one output read per step: the Mars "
        f"entry, steps {a.long} - {a.short} of {dt} s (us per step, best of {rounds} rounds of "
        f"{a.repeats})"
    )
    print("| case | us/step | ratio to 4 | added us |")
    print("|---|---:|---:|---:|")
    best = {}
    for _ in range(rounds):
        for name, extra in NATIVE_CASES.items():
            us = c_master(
                master, d, dict(start, **extra), dt, ["upsilon"], a.short, a.long, a.repeats
            )
            best[name] = min(best.get(name, us), us)
    for name in NATIVE_CASES:
        base = best[("4, isothermal, west" if "isothermal" in name else "4, Mars-GRAM, west")]
        print(f"| {name} | {best[name]:.3f} | {best[name] / base:.2f} | {best[name] - base:+.3f} |")


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--short", type=int, default=1000)
    p.add_argument("--long", type=int, default=41000)
    p.add_argument("--native-only", action="store_true")
    a = p.parse_args()
    print(f"# {machine()}")
    if not a.native_only:
        library(a.repeats)
    native(a)


if __name__ == "__main__":
    main()
