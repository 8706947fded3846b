"""The runtime integrator against scipy's solve_ivp, per communication step, at equal accuracy.

A co-simulation step asks for the state one communication step ahead. The FMU's Flight serves
it from DOP853's dense output (restarting only when an input changes); an FMU built on scipy
would call solve_ivp over each step. Both are timed over the same glide with the same rtol, and
their errors against the closed form are printed next to the times."""

import time

import numpy as np

from tavmodel import closed_forms as cf
from tavmodel import equations as eq
from tavmodel.flight import Flight


def main(n=2000, h=0.01, rtol=1e-12):
    from scipy.integrate import solve_ivp

    v_o, Lambda, v0 = 19.4, 5.0, 10.0
    taus = h * np.arange(1, n + 1)
    exact = cf.upsilon(taus, v0, Lambda, 0.0, v_o)

    f = Flight(1, v0, v_o, i_sp=10.0, Lambda=Lambda, rtol=rtol)
    t0 = time.perf_counter()
    ours = []
    for t in taus:
        f.advance(t)
        ours.append(f.upsilon)
    t_ours = (time.perf_counter() - t0) / n

    def rhs(t, y):  # the same right-hand side: VI.1 and dDelta/dtau = v
        return [eq.dv_dtau_VI1(y[0], 0.0, Lambda, v_o), y[0]]

    def scipy_per_step(rtol_scipy):
        y = [v0, 0.0]
        t0 = time.perf_counter()
        theirs = []
        for k in range(n):
            sol = solve_ivp(
                rhs,
                (k * h, (k + 1) * h),
                y,
                method="DOP853",
                rtol=rtol_scipy,
                atol=rtol_scipy * 1e-3,
            )
            y = sol.y[:, -1]
            theirs.append(y[0])
        return (time.perf_counter() - t0) / n, np.max(np.abs(np.array(theirs) - exact) / exact)

    err_ours = np.max(np.abs(np.array(ours) - exact) / exact)
    print(f"{n} communication steps of {h} tau, rtol {rtol:g}")
    print(f"{'integrator':<46}{'us/step':>10}{'max rel err':>14}")
    print(f"{'tavmodel DOP853 (dense output)':<46}{t_ours * 1e6:10.2f}{err_ours:14.1e}")
    # equal accuracy: scipy at our rtol and looser; the fair rival is the fastest setting that
    # is at least as accurate as ours
    rows = []
    for r in (rtol, 1e-10, 1e-8):
        t_s, e_s = scipy_per_step(r)
        rows.append((t_s, e_s))
        print(f"{f'scipy solve_ivp DOP853 per step, rtol {r:g}':<46}{t_s * 1e6:10.2f}{e_s:14.1e}")
    t_scipy = (
        min(t for t, e in rows if e <= err_ours)
        if any(e <= err_ours for _, e in rows)
        else rows[0][0]
    )
    print(
        f"speed-up against the fastest scipy run at least as accurate: {t_scipy / t_ours:.0f}x "
        f"(target >= 20x)"
    )
    return t_scipy / t_ours


if __name__ == "__main__":
    main()
