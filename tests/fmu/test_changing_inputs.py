"""Inputs changed at every communication point, as a guidance loop sets them: the restarted
integrator against references that know nothing of it, through the library (Flight) and
through build/TAV.fmu with fmpy, at h = 0.01 and 0.1.

References (tests/piecewise_refs.py): dynamics 1, the closed forms chained step by step from
their own values; dynamics 2 and 3, scipy's DOP853 at rtol 1e-13 restarted at every step from
its own state, right-hand sides written out independently. Tolerance 1e-9 relative (theta,
which crosses zero, 1e-9 absolute): the FMU integrates at rtol 1e-12 and, over 2000 restarts,
stays within 3e-12 of them here (1e-14 for upsilon); an input held a step late moves upsilon
by ~1e-4.
"""

import math

import numpy as np
import pytest

import piecewise_refs as ref
from tavmodel import closed_forms as cf
from tavmodel.flight import Flight

SPAN = 20.0  # tau: two swings of the inputs
STEPS = [0.01, 0.1]
CRUISE = dict(upsilon_0=5.0, Lambda=5.0, eta=0.2)  # thrust about balancing drag: stays ~5-7
ENTRY = dict(upsilon_0=15.0, Lambda=2.0, eta=0.05, theta_0=-0.05, mu_0=1e-3)  # phugoid
OUT = ["tau", "upsilon", "theta", "mu", "Delta", "mass_ratio", "event", "event_time"]


# -- the two ways in -------------------------------------------------------------------------


def fly_library(params, h, inputs, mu_ground=None):
    """Flight with set_inputs before every advance; rows (tau, v, theta, ln mu, Delta, ln m)."""
    p = dict(params)
    f = Flight(upsilon_o=ref.V_O, i_sp=ref.I_SP, mu_ground=mu_ground, **p)
    rows = []
    for k, (lam, eta) in enumerate(inputs):
        f.set_inputs(eta, lam)
        if f.reason is not None or f.advance(k * h + h) is not None:
            break
        rows.append((f.tau, f.upsilon, f.theta, math.log(f.mu), f.Delta, math.log(f.mass_ratio)))
    return np.array(rows).T, (f.reason, f.tau, f.upsilon), inputs


def fly_fmu(fmu, params, h, inputs):
    """fmpy simulate_fmu with an input table at every communication point. The inputs the FMU
    actually held over each step are read back from the result (fmpy interpolates the table)."""
    from fmpy import simulate_fmu

    n = len(inputs)
    table = np.zeros(n + 1, dtype=[("time", float), ("Lambda", float), ("eta", float)])
    table["time"] = np.arange(n + 1) * h
    table["Lambda"][:n], table["eta"][:n] = zip(*inputs)
    table["Lambda"][n], table["eta"][n] = inputs[-1]
    res = simulate_fmu(
        str(fmu),
        start_values=params,
        stop_time=n * h,
        output_interval=h,
        input=table,
        output=OUT + ["Lambda", "eta"],
    )
    held = list(zip(res["Lambda"][1:], res["eta"][1:]))  # row k + 1: the value over step k
    flying = res["event"][1:] == 0
    r = res[1:][flying]
    rows = np.array(
        [r["tau"], r["upsilon"], r["theta"], np.log(r["mu"]), r["Delta"], np.log(r["mass_ratio"])]
    )
    last = res[-1]
    stop = (None, None, None)
    if last["event"] != 0:
        stop = (
            {1: "orbit", 2: "rest", 3: "ground"}[int(last["event"])],
            float(last["event_time"]),
            float(last["upsilon"]),
        )
    return rows, stop, held


@pytest.fixture(params=["library", "fmu"])
def fly(request):
    if request.param == "library":
        return fly_library
    fmu = request.getfixturevalue("tav_fmu")
    return lambda params, h, inputs: fly_fmu(fmu, params, h, inputs)


def swings(params, h, span=SPAN):
    return ref.schedule(int(round(span / h)), h, params["Lambda"], params["eta"])


# -- trajectories ----------------------------------------------------------------------------


@pytest.mark.parametrize("h", STEPS)
def test_dynamics1_equals_the_closed_forms_chained_step_by_step(fly, h):
    params = dict(CRUISE, dynamics=1)
    got, stop, held = fly(params, h, swings(params, h))
    rows, ref_stop = ref.chained_closed_forms(h, params["upsilon_0"], held)
    want = ref.as_array(rows)
    assert stop[0] is None and ref_stop is None and got.shape[1] == want.shape[1]
    # tau: the master's time (k h + h, or fmpy's own sum of steps), to rounding
    np.testing.assert_allclose(got[0], want[0], rtol=1e-15, atol=0)
    np.testing.assert_allclose(got[1], want[1], rtol=1e-9)
    np.testing.assert_allclose(got[4], want[2], rtol=1e-9)
    np.testing.assert_allclose(got[5], want[3], rtol=1e-12)
    # the inputs did change at every step (the test is not one of constant inputs)
    assert all(a[0] != b[0] and a[1] != b[1] for a, b in zip(held, held[1:]))


@pytest.mark.parametrize("h", STEPS)
def test_dynamics2_equals_scipy_restarted_at_every_step(fly, h):
    params = dict(CRUISE, dynamics=2)
    got, stop, held = fly(params, h, swings(params, h))
    rows, _ = ref.piecewise_scipy(ref.equilibrium_rhs, [params["upsilon_0"], 0.0, 0.0], h, held)
    want = ref.as_array(rows)
    assert stop[0] is None and got.shape[1] == want.shape[1]
    np.testing.assert_allclose(got[1], want[1], rtol=1e-9)
    np.testing.assert_allclose(got[4], want[2], rtol=1e-9)
    np.testing.assert_allclose(got[5], want[3], rtol=1e-12)


@pytest.mark.parametrize("h", STEPS)
def test_dynamics3_entry_with_a_phugoid_equals_scipy_restarted_at_every_step(fly, h):
    params = dict(ENTRY, dynamics=3)
    got, stop, held = fly(params, h, swings(params, h))
    y0 = [params["upsilon_0"], params["theta_0"], math.log(params["mu_0"]), 0.0, 0.0]
    rows, _ = ref.piecewise_scipy(ref.point_mass_rhs, y0, h, held)
    want = ref.as_array(rows)
    assert stop[0] is None and got.shape[1] == want.shape[1]
    # a real phugoid: theta swings through zero several times, mu by an order of magnitude
    assert np.sum(np.diff(np.sign(got[2])) != 0) >= 4 and np.ptp(got[3]) > 2.0
    np.testing.assert_allclose(got[1], want[1], rtol=1e-9)
    np.testing.assert_allclose(got[2], want[2], rtol=0, atol=1e-9)
    np.testing.assert_allclose(got[3], want[3], rtol=0, atol=1e-9)
    np.testing.assert_allclose(got[4], want[4], rtol=1e-9)
    np.testing.assert_allclose(got[5], want[5], rtol=1e-12)


# -- the limits, located under changing inputs -----------------------------------------------


@pytest.mark.parametrize("h", STEPS)
@pytest.mark.parametrize(
    "case, params",
    [
        ("orbit", dict(upsilon_0=15.0, Lambda=4.0, eta=0.5)),
        ("rest", dict(upsilon_0=3.0, Lambda=2.0, eta=0.0)),
    ],
)
def test_dynamics1_orbit_and_rest_at_the_chained_closed_form_time(fly, h, case, params):
    params = dict(params, dynamics=1)
    got, stop, held = fly(params, h, swings(params, h, span=40.0))
    _, ref_stop = ref.chained_closed_forms(h, params["upsilon_0"], held)
    assert ref_stop[0] == case and stop[0] == case
    assert stop[1] == pytest.approx(ref_stop[1], rel=1e-9)
    assert stop[2] == ref_stop[2]  # exactly on the limit


@pytest.mark.parametrize("h", STEPS)
def test_dynamics1_ground_under_a_changing_lambda(h):
    """The ground speed (V.8) moves with Lambda: located at the chained closed form's time."""
    params = dict(upsilon_0=8.0, Lambda=3.0, eta=0.0, dynamics=1)
    inputs = ref.schedule(int(40 / h), h, 3.0, 0.0, swing=0.3)
    _, stop, _ = fly_library(params, h, inputs, mu_ground=0.05)
    _, ref_stop = ref.chained_closed_forms(h, 8.0, inputs, mu_ground=0.05)
    assert stop[0] == ref_stop[0] == "ground"
    assert stop[1] == pytest.approx(ref_stop[1], rel=1e-9)
    assert stop[2] == pytest.approx(ref_stop[2], rel=1e-10)


def test_less_lift_below_the_ground_stops_at_the_change_itself():
    f = Flight(1, 8.0, ref.V_O, i_sp=ref.I_SP, Lambda=3.0, mu_ground=0.05)
    f.advance(1.0)
    tau, v = f.tau, f.upsilon
    assert v < (0.2 * 0.05 + 1 / ref.V_O**2) ** -0.5  # V.8: below the ground at Lambda = 0.2
    f.set_inputs(0.0, 0.2)
    assert (f.reason, f.tau, f.upsilon) == ("ground", tau, v)


@pytest.mark.parametrize("h", STEPS)
@pytest.mark.parametrize("case", ["orbit", "ground"])
def test_dynamics3_orbit_and_ground_at_scipys_event_time(h, case):
    if case == "orbit":
        params, mu_g = dict(ENTRY, eta=0.3, dynamics=3), None
        event = (lambda y: y[0] - ref.V_O, 1)
    else:
        params, mu_g = dict(ENTRY, dynamics=3), 0.004
        event = (lambda y: y[2] + y[4] - math.log(mu_g), 1)  # mu m / m0 = mu_ground
    inputs = swings(params, h, span=40.0)
    got, stop, _ = fly_library(params, h, inputs, mu_ground=mu_g)
    y0 = [params["upsilon_0"], params["theta_0"], math.log(params["mu_0"]), 0.0, 0.0]
    rows, ref_stop = ref.piecewise_scipy(ref.point_mass_rhs, y0, h, inputs, event=event)
    assert stop[0] == case and ref_stop is not None
    assert stop[1] == pytest.approx(ref_stop[0], rel=1e-9)
    assert got.shape[1] == len(rows)  # stopped in the same step


# -- what the cheap path does and does not do ------------------------------------------------


def test_a_held_input_after_a_change_goes_back_to_long_steps():
    """The cut step at a change keeps the step-size guess: with the inputs then held, the
    solver steps ahead again and serves communication points from the dense output."""
    f = Flight(1, 10.0, ref.V_O, i_sp=ref.I_SP, Lambda=5.0)
    for i in range(1, 101):
        f.advance(0.01 * i)
    before = f.solver.n_steps
    f.set_inputs(0.0, 5.5)
    for i in range(101, 301):
        f.advance(0.01 * i)
    assert f.solver.n_steps - before <= 5  # 200 communication steps, a few integrator steps
    assert f.upsilon == pytest.approx(
        float(cf.upsilon(2.0, float(cf.upsilon(1.0, 10.0, 5.0, 0.0, ref.V_O)), 5.5, 0.0, ref.V_O)),
        rel=1e-11,
    )
