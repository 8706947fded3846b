"""Microseconds per communication step of TAV.fmu through fmpy, against the floor FMU.

Per-step cost = (long run - short run) / (extra steps), so fixed per-run costs (instantiate,
initialise, result allocation) drop out; those are reported separately. Errors against the
closed forms are measured on the same runs (dynamics 1 and 2 on their oracles; dynamics 3, which
has none, against scipy's DOP853 at rtol 1e-13)."""

import argparse
import time

import numpy as np

from common import build_fmus, machine


def run(fmu, n_steps, dt, start):
    from fmpy import simulate_fmu

    t0 = time.perf_counter()
    res = simulate_fmu(str(fmu), start_values=start, stop_time=n_steps * dt, output_interval=dt)
    return time.perf_counter() - t0, res


def per_step(fmu, start, dt, short, long, repeats):
    best_short = min(run(fmu, short, dt, start)[0] for _ in range(repeats))
    times = []
    for _ in range(repeats):
        t, res = run(fmu, long, dt, start)
        times.append(t)
    best_long = min(times)
    return (best_long - best_short) / (long - short) * 1e6, best_short * 1e3, res


def point_mass_reference(times, start):
    """upsilon(t) of IV.4, IV.5, IV.9 (tavmodel.equations) from scipy's DOP853."""
    import math

    from scipy.integrate import solve_ivp

    from tavmodel import equations as eq

    L, v_o = start["Lambda"], 19.4

    def rhs(t, y):
        v, th, lnmu = y[0], y[1], y[2]
        mu = math.exp(lnmu)
        return [
            eq.dv_dtau_IV4(v, th, mu, 0.0),
            eq.dtheta_dtau_IV5(v, th, mu, L, v_o),
            eq.dlnmu_dtau_IV9(v, th, 0.0, 10.0, 1.0),
        ]

    y0 = [start["upsilon_0"], start["theta_0"], math.log(start["mu_0"])]
    sol = solve_ivp(
        rhs, (0.0, times[-1]), y0, method="DOP853", rtol=1e-13, atol=1e-15, t_eval=times
    )
    return sol.y[0]


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--short", type=int, default=1000)
    p.add_argument("--long", type=int, default=21000)
    p.add_argument("--repeats", type=int, default=3)
    a = p.parse_args()
    from tavmodel import closed_forms as cf

    tav, floor = build_fmus()
    # a glide slow enough to last the long run: v0 = 10, Lambda = 5, v_o = 19.4, dt = 0.001
    dt = 0.001
    base = dict(upsilon_0=10.0, Lambda=5.0, eta=0.0)
    print(f"machine: {machine()}")
    print(f"steps: {a.long} - {a.short}, dt = {dt} tau, best of {a.repeats}")
    floor_us, floor_fixed, _ = per_step(floor, base, dt, a.short, a.long, a.repeats)
    print(f"{'FMU':<22}{'us/step':>10}{'ratio':>8}{'fixed ms':>10}{'max rel err':>14}")
    print(f"{'floor (do-nothing)':<22}{floor_us:10.2f}{1.0:8.2f}{floor_fixed:10.1f}{'':>14}")
    for dyn in (1, 2, 3):
        start = dict(base, dynamics=dyn)
        if dyn == 2:
            start["i_sp"] = 1e300
        if dyn == 3:  # on the equilibrium glide: mu from V.7, theta from V.14
            start.update(mu_0=(1 / 10.0**2 - 1 / 19.4**2) / 5.0, theta_0=-1 / 5.0 / (1 + 10.0**2))
        us, fixed, res = per_step(tav, start, dt, a.short, a.long, a.repeats)
        err = ""
        if dyn == 1:
            ref = cf.upsilon(res["time"], 10.0, 5.0, 0.0, 19.4)
            err = f"{np.max(np.abs(res['upsilon'] - ref) / ref):.1e}"
        elif dyn == 2:
            tau, _ = cf.equilibrium_quadrature(res["upsilon"][1:], 10.0, 5.0, 0.0, 19.4)
            err = f"{np.max(np.abs(tau - res['time'][1:]) / res['time'][1:]):.1e}"
        else:  # no closed form: an independent scipy DOP853 solution at rtol 1e-13
            ref = point_mass_reference(res["time"], start)
            err = f"{np.max(np.abs(res['upsilon'] - ref) / ref):.1e}"
        print(
            f"{'TAV dynamics ' + str(dyn):<22}{us:10.2f}{us / floor_us:8.2f}{fixed:10.1f}{err:>14}"
        )


if __name__ == "__main__":
    main()
