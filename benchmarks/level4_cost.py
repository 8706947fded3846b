"""Per-step cost of dynamics 4 against dynamics 3 on the same flight (issue 14, item 4: level 4
within 1.5x the per-step cost of dynamics 3), in-process: Flight.set_inputs + Flight.advance per
communication step, as the FMU's logic calls them.

Two Earth flights, built from the same planet-mode quantities at every level (m/(C_D S) = 300
kg/m^2; level 3 from mu_0 and mu_ground, level 4 from zeta_0 over Sphere.of_planet):
  entry  a point-mass entry with a phugoid: 6.1 km/s (upsilon 15) at 88 km (mu 1e-3), theta
         -0.05, L/D 2, thrust 0.05 g, I_sp 415 s (i_sp 10), tau 0 -> 22 (912 s);
  glide  the issue's lifting glide: 6 km/s at 80 km, theta 0, L/D 0.5, tau 0 -> 9.5 (394 s).
Level 4 flown four ways: isothermal and standard (US 1976) atmosphere, non-rotating and due
east. Communication steps 0.01 and 0.1 in tau; masters "constant" (inputs never changed) and
"changing" (L/D and thrust +-10 % sinusoids, period 10 tau, set at every step: a restart each
step). Every figure is the best of --repeats runs, the levels alternating within each round.
Also the integrator steps each flight takes (the standard atmosphere's layers and kinks cost
extra steps: a property of the atmosphere, not of the step) and the cost per integrator step.

A second table counts the integrator steps (and rejected ones) of a lifting glide on each
planet with each atmosphere: every place where a standard atmosphere's density has a kink (US
1976's layer boundaries) makes the step size collapse and recover, and the Mars, Venus and
Titan tables (C1: PCHIP ln p, T and Z) cost steps where their second derivative jumps.

Run pinned on a busy machine: taskset -c 0 .venv/bin/python benchmarks/level4_cost.py
"""

import argparse
import math
import time

from common import machine
from tavmodel import planets
from tavmodel import spherical as sp
from tavmodel.flight import Flight

EARTH = planets.EARTH
BETA = 300.0
FLIGHTS = {  # V0 m/s, h0 m, theta0, L/D, eta, I_sp s, span in tau
    "entry": (
        15.0 * EARTH.V_H,
        EARTH.H * math.log(EARTH.p0 / (EARTH.g * BETA) / 1e-3),
        -0.05,
        2.0,
        0.05,
        10.0 * EARTH.t_H,
        22.0,
    ),
    "glide": (6000.0, 80e3, 0.0, 0.5, 0.0, 300.0, 9.5),
}
LEVELS = {  # name: None for dynamics 3, else (rotation, atmosphere) of dynamics 4
    "3": None,
    "4 iso": (0, 0),
    "4 iso east": (1, 0),
    "4 std": (0, 1),
    "4 std east": (1, 1),
}
STEPS = (0.01, 0.1)
MASTERS = ("constant", "changing")


def make(flight, level):
    V0, h0, theta0, Lam, eta, I_sp, _ = FLIGHTS[flight]
    kw = dict(
        upsilon_0=V0 / EARTH.V_H,
        upsilon_o=EARTH.upsilon_o,
        i_sp=I_sp / EARTH.t_H,
        g_ratio=EARTH.g_ratio,
        eta=eta,
        Lambda=Lam,
        theta_0=theta0,
    )
    if LEVELS[level] is None:
        mu_ground = EARTH.p0 / (EARTH.g * BETA)
        return Flight(3, mu_0=mu_ground * math.exp(-h0 / EARTH.H), mu_ground=mu_ground, **kw)
    sphere = sp.Sphere.of_planet(EARTH, BETA, *LEVELS[level])
    return Flight(4, zeta_0=h0 / EARTH.H, sphere=sphere, **kw)


def schedule(n, h, Lambda0, eta0):
    # tests/piecewise_refs.schedule's sinusoids (kept here: a benchmark imports no test)
    return [
        (
            Lambda0 * (1.0 + 0.1 * math.sin(2 * math.pi * k * h / 10.0)),
            eta0 * (1.0 + 0.1 * math.cos(2 * math.pi * k * h / 10.0)),
        )
        for k in range(n)
    ]


def run(flight, level, h, master, make=make):
    """(seconds, integrator steps, stop reason) of one flight (made by make(flight, level))."""
    *_, Lam, eta, _, span = FLIGHTS[flight]
    n = int(round(span / h))
    values = schedule(n, h, Lam, eta) if master == "changing" else None
    f = make(flight, level)
    t0 = time.perf_counter()
    if values is None:
        for k in range(n):
            f.advance(k * h + h)
    else:
        for k in range(n):
            lam, e = values[k]
            f.set_inputs(e, lam)
            f.advance(k * h + h)
    return time.perf_counter() - t0, f.solver.n_steps, f.reason


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=5)
    a = ap.parse_args()
    print(f"# {machine()}")
    print(
        "| flight | h | master | level | us/step | ratio to 3 | added us | integrator steps "
        "| us per integrator step |"
    )
    print("|---|---:|---|---|---:|---:|---:|---:|---:|")
    for flight in FLIGHTS:
        for h in STEPS:
            n = int(round(FLIGHTS[flight][-1] / h))
            for master in MASTERS:
                best = {lv: math.inf for lv in LEVELS}
                steps = {}
                for _ in range(a.repeats):
                    for lv in LEVELS:
                        t, s, reason = run(flight, lv, h, master)
                        assert reason is None, (flight, lv, reason)
                        best[lv] = min(best[lv], t)
                        steps[lv] = s
                base = best["3"] / n * 1e6
                for lv in LEVELS:
                    us = best[lv] / n * 1e6
                    print(
                        f"| {flight} | {h} | {master} | {lv} | {us:.2f} | {us / base:.2f} | "
                        f"{us - base:+.2f} | {steps[lv]} | {best[lv] / steps[lv] * 1e6:.1f} |",
                        flush=True,
                    )
    steps_table()


GLIDES = {  # planet: V0 m/s, h0 m, L/D, m/(C_D S), seconds
    planets.EARTH: (6000.0, 80e3, 0.5, 300.0, 400.0),
    planets.MARS: (3000.0, 45e3, 0.6, 150.0, 450.0),
    planets.VENUS: (7000.0, 110e3, 0.8, 400.0, 250.0),
    planets.TITAN: (1500.0, 300e3, 0.5, 100.0, 1200.0),
}


def steps_table():
    print("\n| glide | isothermal: steps (rejected) | standard: steps (rejected) | ratio |")
    print("|---|---:|---:|---:|")
    for p, (V0, h0, Lam, beta, t_end) in GLIDES.items():
        counts = []
        for atmosphere in (0, 1):
            f = Flight(
                4,
                V0 / p.V_H,
                p.upsilon_o,
                300.0 / p.t_H,
                g_ratio=p.g_ratio,
                Lambda=Lam,
                zeta_0=h0 / p.H,
                sphere=sp.Sphere.of_planet(p, beta, 0, atmosphere),
            )
            assert f.advance(t_end / p.t_H) is None
            counts.append((f.solver.n_steps, f.solver.n_rejected))
        (a, b), (c, d) = counts
        print(
            f"| {p.name}, {V0 / 1e3:g} km/s at {h0 / 1e3:g} km, {t_end:g} s | {a} ({b}) | "
            f"{c} ({d}) | {(c + d) / (a + b):.1f} |"
        )


if __name__ == "__main__":
    main()
