"""Vectorised closed forms over 10^6 points against a bare numpy expression of the same formula."""

import time

import numpy as np

from tavmodel import closed_forms as cf


def best(f, repeats=7):
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return min(times)


def main(n=1_000_000):
    rng = np.random.default_rng(0)
    v_o = 19.4
    tau = rng.uniform(0.0, 5.0, n)  # all points short of orbit and of rest
    v0 = rng.uniform(1.0, 15.0, n)
    print(f"{n} points; best of 7")
    print(f"{'formula':<26}{'tavmodel ms':>12}{'bare ms':>10}{'ratio':>8}{'Mpts/s':>8}")
    rows = []
    # boost, VI.2: v = v_o k tan(atan(v0/(v_o k)) + k tau/(Lambda v_o))
    L, eta = 4.0, 0.5
    k = np.sqrt(L * eta - 1)

    def bare_boost():
        return v_o * k * np.tan(np.arctan(v0 / (v_o * k)) + k * tau / (L * v_o))

    rows.append(("boost upsilon(tau)", lambda: cf.upsilon(tau, v0, L, eta, v_o), bare_boost))
    # glide, VII.2 with C: v = v_o tanh(atanh(v0/v_o) - tau/(Lambda v_o))
    Lg = 3.0

    def bare_glide():
        return v_o * np.tanh(np.maximum(np.arctanh(v0 / v_o) - tau / (Lg * v_o), 0.0))

    rows.append(("glide upsilon(tau)", lambda: cf.upsilon(tau, v0, Lg, 0.0, v_o), bare_glide))

    # glide range, VII.7 as implemented for any s < 0: (Lambda v_o^2/2) ln[s/(s + v0^2/v_o^2)]
    sg = -1.0

    def bare_range():
        return 0.5 * Lg * v_o**2 * np.log(sg / (sg + (v0 / v_o) ** 2))

    rows.append(("glide range (VII.7)", lambda: cf.glide_range(v0, Lg, 0.0, v_o), bare_range))
    # time to orbit of a boost: (atan(1/k) - atan(v0/(v_o k))) Lambda v_o / k

    def bare_orbit():
        return (np.arctan(1.0 / k) - np.arctan(v0 / (v_o * k))) * (L * v_o / k)

    rows.append(("boost time to orbit", lambda: cf.time_to_orbit(v0, L, eta, v_o), bare_orbit))
    ratios = []
    for name, ours, bare in rows:
        np.testing.assert_allclose(ours(), bare(), rtol=1e-12)
        t_o, t_b = best(ours), best(bare)
        ratios.append(t_o / t_b)
        print(f"{name:<26}{t_o * 1e3:12.1f}{t_b * 1e3:10.1f}{t_o / t_b:8.2f}{n / t_o / 1e6:8.1f}")
    print(f"worst ratio {max(ratios):.2f} (target <= 1.2)")


if __name__ == "__main__":
    main()
