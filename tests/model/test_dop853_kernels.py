"""The generated DOP853 kernels (tavmodel/_dop853_kernels.py and the native FMU's
fmu_native/src/tav_dop853_kernels.h): up to date with their generator,
equal to scipy's DOP853 step and interpolant to rounding, and the work a changed input costs."""

import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest

from tavmodel._dop853_kernels import KERNELS
from tavmodel.integrator import Solver

ROOT = Path(__file__).resolve().parents[2]


def test_generated_modules_are_what_the_generator_writes():
    """Both spellings, Python (the runtime's) and C (the native FMU's), up to date with the one
    description in tools/gen_dop853_kernels.py."""
    spec = importlib.util.spec_from_file_location("gen", ROOT / "tools" / "gen_dop853_kernels.py")
    gen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen)
    assert (ROOT / "tavmodel" / "_dop853_kernels.py").read_text() == gen.source()
    assert (ROOT / "fmu_native" / "src" / "tav_dop853_kernels.h").read_text() == gen.c_source()
    assert sorted(KERNELS) == sorted(gen.SIZES)
    assert set(gen.C_SIZES) <= set(gen.SIZES)


@pytest.mark.parametrize("n, m", sorted(KERNELS))
def test_generated_step_and_dense_output_equal_scipys_dop853(n, m):
    """One step of each generated kernel against scipy.integrate.DOP853's first step of the
    same size on the same problem: new state, error norm and interpolant to rounding."""
    from scipy.integrate import DOP853

    def full(y):  # reads y[:m] only; the later components are quadratures
        x = y[:m]
        out = [math.sin(x[(i + 1) % m]) - 0.3 * x[i] + 0.1 * i for i in range(m)]
        return out + [x[0] * x[-1] + i for i in range(n - m)]

    y0 = [0.3 + 0.2 * i for i in range(n)]
    h, rtol, atol = 0.3, 1e-6, 1e-9
    sp = DOP853(lambda t, y: full(list(y)), 0.0, y0, 10.0, rtol=rtol, atol=atol, first_step=h)
    sp.step()
    assert sp.t == h  # taken as proposed
    step, dense = KERNELS[n, m]
    f0 = full(y0)
    y1, err, K = step(full, y0, f0, h, atol, rtol)
    np.testing.assert_allclose(y1, sp.y, rtol=1e-14, atol=1e-15)
    scale = atol + np.maximum(np.abs(y0), np.abs(sp.y)) * rtol
    # the estimate is a difference of nearly equal sums (cancellation): the summation order
    # alone moves its last 8 digits
    assert err == pytest.approx(sp._estimate_error_norm(sp.K, h, scale), rel=1e-6)
    F = dense(full, y0, y1, f0, full(y1), K, h)
    sp_dense = sp.dense_output()
    for x in (0.1, 0.37, 0.5, 0.9):
        r = 1 - x
        ours = [
            y + x * (a + r * (b + x * (c + r * (d + x * (e + r * (f + x * g))))))
            for a, b, c, d, e, f, g, y in F
        ]
        np.testing.assert_allclose(ours, sp_dense(x * h), rtol=1e-13, atol=1e-15)


def test_a_changed_input_costs_one_derivative_and_one_step_without_dense_output():
    """With the input changed at every communication point and one step enough to reach the
    next, a communication step evaluates the right-hand side 13 times: once at the restart
    point, 11 stages, once at the step's end (FSAL). No starting-step estimate (+1), no
    dense-output stages (+3), no rejected steps."""
    calls = [0]
    k = [1.0]

    def fun(y):
        calls[0] += 1
        return [y[1], -k[0] * y[0]]

    s = Solver(fun, 0.0, [0.0, 1.0], rtol=1e-12, atol=1e-14)
    t = 0.5
    y, _ = s.advance(t)  # settles the step-size guess beyond the communication step
    assert s.h_abs > 0.01
    for i in range(50):
        k[0] = 1.0 + 0.1 * math.sin(i)
        s.restart(t, y)  # as Flight does: at the communication point, from its state
        calls[0] = 0
        t += 0.01
        y, _ = s.advance(t)
        assert calls[0] == 13 and s.t == t and s.F is None
    assert s.n_rejected == 0
