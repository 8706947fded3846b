"""The runtime integrator (pure-Python DOP853 in tavmodel.flight.Flight) against the closed
forms, the exact V.6/V.11 quadrature and an independent scipy solution of the point-mass
equations, to <= 1e-9 relative over whole trajectories at the default rtol."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from piecewise_refs import point_mass_rhs
from tavmodel import closed_forms as cf
from tavmodel import planets
from tavmodel.flight import Flight
from tavmodel.integrator import Event, IntegrationError, Solver

PLANETS = [planets.EARTH, planets.MARS, planets.VENUS, planets.TITAN]
CASES = [
    ("boost", 0.2, 4.0, 0.5),
    ("glide", 0.8, 3.0, 0.0),
    ("neutral", 0.3, 4.0, 0.25),
    ("weak", 0.3, 4.0, 0.2),
    ("weak-above", 0.95, 4.0, 0.2),
]


def fly(flight, taus):
    out = []
    for t in taus:
        flight.advance(t)
        out.append((flight.upsilon, flight.Delta, flight.theta, flight.mu, flight.mass_ratio))
    return np.array(out).T


@pytest.mark.parametrize("planet", PLANETS, ids=lambda p: p.name)
@pytest.mark.parametrize("case", CASES, ids=lambda c: c[0])
def test_dynamics1_against_closed_forms(planet, case):
    _, frac, Lambda, eta = case
    v_o = planet.upsilon_o
    v0 = frac * v_o
    rest = 1e-3
    f = Flight(1, v0, v_o, i_sp=10.0, eta=eta, Lambda=Lambda, upsilon_rest=rest)
    end = min(
        cf.time_to_orbit(v0, Lambda, eta, v_o), cf.tau_from_upsilon(rest, v0, Lambda, eta, v_o)
    )
    taus = np.linspace(0, end if np.isfinite(end) else 100.0, 3001)[:-1]
    v, d, theta, mu, m = fly(f, taus)
    np.testing.assert_allclose(v, cf.upsilon(taus, v0, Lambda, eta, v_o), rtol=1e-9)
    np.testing.assert_allclose(d[1:], cf.distance(taus, v0, Lambda, eta, v_o)[1:], rtol=1e-9)
    np.testing.assert_allclose(m, np.exp(-eta * taus / 10.0), rtol=1e-12)
    # the end: the limit, at the closed-form time
    reason = f.advance(1e9)
    if np.isfinite(end):
        assert reason == ("orbit" if cf.time_to_orbit(v0, Lambda, eta, v_o) == end else "rest")
        assert f.tau == pytest.approx(end, rel=1e-9)
        assert f.Delta == pytest.approx(
            float(cf.distance_from_upsilon(f.upsilon, v0, Lambda, eta, v_o)), rel=1e-9
        )


@pytest.mark.parametrize("planet", PLANETS, ids=lambda p: p.name)
@pytest.mark.parametrize("case", CASES[:4], ids=lambda c: c[0])
def test_dynamics2_against_exact_quadrature(planet, case):
    _, frac, Lambda, eta = case
    v_o = planet.upsilon_o
    v0 = frac * v_o
    f = Flight(2, v0, v_o, i_sp=1e300, eta=eta, Lambda=Lambda, upsilon_rest=1e-3)
    taus = np.linspace(0, 30.0, 601)
    v, d, *_ = fly(f, taus)
    assert f.reason is None or f.reason == "orbit"
    keep = (taus > 0) & (taus <= f.tau)
    tau_q, d_q = cf.equilibrium_quadrature(v[keep], v0, Lambda, eta, v_o)
    np.testing.assert_allclose(tau_q, taus[keep], rtol=1e-9)
    np.testing.assert_allclose(d_q, d[keep], rtol=1e-9)


def test_dynamics2_with_isp_term_against_quadrature():
    v_o, Lambda, eta, i_sp = planets.EARTH.upsilon_o, 4.0, 0.6, 9.6
    f = Flight(2, 4.0, v_o, i_sp=i_sp, eta=eta, Lambda=Lambda)
    taus = np.linspace(0, 15, 61)
    v, d, theta, mu, m = fly(f, taus)
    tau_q, d_q = cf.equilibrium_quadrature_isp(v[1:], 4.0, Lambda, eta, v_o, i_sp)
    np.testing.assert_allclose(tau_q, taus[1:], rtol=1e-9)
    np.testing.assert_allclose(d_q, d[1:], rtol=1e-9)
    # reported theta and mu are V.11 and V.7 of the state
    u = v**2 / v_o**2
    np.testing.assert_allclose(
        theta, (eta * (1 / (1 - u) + v / (2 * i_sp)) - 1 / Lambda) / (1 + v**2), rtol=1e-12
    )
    np.testing.assert_allclose(mu, (1 / v**2 - 1 / v_o**2) / Lambda, rtol=1e-12)


def point_mass_reference(v0, theta0, mu0, Lambda, eta, v_o, i_sp, g_ratio, taus):
    """IV.4, IV.5 with centrifugal relief, IV.9 with '+', written out from EQUATIONS.md."""
    sol = solve_ivp(
        point_mass_rhs(Lambda, eta, v_o, i_sp, g_ratio),
        (0, taus[-1]),
        [v0, theta0, np.log(mu0), 0, 0],
        method="DOP853",
        rtol=1e-12,
        atol=1e-14,
        t_eval=taus,
    )
    assert sol.success
    return sol.y


@pytest.mark.parametrize("planet", PLANETS, ids=lambda p: p.name)
@pytest.mark.parametrize("eta", [0.0, 0.3])
def test_dynamics3_against_scipy(planet, eta):
    v_o, Lambda = planet.upsilon_o, 3.0
    v0, theta0, mu0 = 0.5 * v_o, 0.02, 0.01
    f = Flight(
        3,
        v0,
        v_o,
        i_sp=8.0,
        g_ratio=planet.g_ratio,
        eta=eta,
        Lambda=Lambda,
        theta_0=theta0,
        mu_0=mu0,
    )
    taus = np.linspace(0, 20, 401)
    v, d, theta, mu, m = fly(f, taus)
    assert f.reason is None
    ref = point_mass_reference(v0, theta0, mu0, Lambda, eta, v_o, 8.0, planet.g_ratio, taus)
    np.testing.assert_allclose(v, ref[0], rtol=1e-9)
    np.testing.assert_allclose(theta, ref[1], rtol=1e-8, atol=1e-10)
    np.testing.assert_allclose(np.log(mu), ref[2], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(d, ref[3], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(np.log(m), ref[4], rtol=1e-9, atol=1e-15)


def test_dynamics3_phugoid_averages_to_the_equilibrium_glide():
    """Started on the equilibrium glide (mu from V.7, theta from V.14), the point-mass glide
    oscillates about it (phugoid); averaged over the oscillation it follows the closed form."""
    p = planets.EARTH
    v_o, Lambda, v0 = p.upsilon_o, 4.0, 0.8 * p.upsilon_o
    mu0 = (1 / v0**2 - 1 / v_o**2) / Lambda
    theta0 = -1 / Lambda / (1 + v0**2)
    f = Flight(3, v0, v_o, i_sp=10.0, eta=0.0, Lambda=Lambda, theta_0=theta0, mu_0=mu0)
    taus = np.linspace(0, 40, 4001)
    v, d, theta, mu, m = fly(f, taus)
    v_eq = cf.upsilon(taus, v0, Lambda, 0.0, v_o)
    window = 400  # tau = 4 wide: several phugoid periods at these speeds
    kernel = np.ones(window) / window
    v_avg = np.convolve(v, kernel, mode="valid")
    veq_avg = np.convolve(v_eq, kernel, mode="valid")
    rel = np.abs(v_avg - veq_avg) / veq_avg
    print(f"max relative deviation of the averaged point-mass glide: {rel.max():.2e}")
    assert rel.max() < 0.02
    # it does oscillate: the instantaneous theta swings around the equilibrium angle
    assert np.ptp(theta[:1000]) > 0.0


def test_planet_ground_event():
    """In planet mode an equilibrium glide stops where V.7 puts mu at the ground value."""
    p = planets.EARTH
    Lambda, mu_g = 3.0, 20.0
    f = Flight(1, 5.0, p.upsilon_o, i_sp=10.0, eta=0.0, Lambda=Lambda, mu_ground=mu_g)
    assert f.advance(1e6) == "ground"
    v_ground = (Lambda * mu_g + 1 / p.upsilon_o**2) ** -0.5  # V.8
    assert f.upsilon == pytest.approx(v_ground, rel=1e-10)
    assert f.mu == pytest.approx(mu_g, rel=1e-10)
    assert f.tau == pytest.approx(
        float(cf.tau_from_upsilon(v_ground, 5.0, Lambda, 0.0, p.upsilon_o)), rel=1e-9
    )


def test_input_change_restarts_from_the_current_point():
    v_o, Lambda = 19.4, 4.0
    f = Flight(1, 3.0, v_o, i_sp=10.0, eta=0.5, Lambda=Lambda)
    f.advance(10.0)
    v_cut, d_cut = f.upsilon, f.Delta
    assert v_cut == pytest.approx(float(cf.upsilon(10.0, 3.0, Lambda, 0.5, v_o)), rel=1e-11)
    f.set_inputs(0.0, Lambda)
    f.advance(30.0)
    assert f.upsilon == pytest.approx(float(cf.upsilon(20.0, v_cut, Lambda, 0.0, v_o)), rel=1e-10)
    assert f.Delta - d_cut == pytest.approx(
        float(cf.distance(20.0, v_cut, Lambda, 0.0, v_o)), rel=1e-10
    )


def test_state_round_trip_replays_bit_identically():
    import json

    f = Flight(3, 8.0, 19.4, i_sp=8.0, eta=0.2, Lambda=3.0, theta_0=0.01, mu_0=0.01)
    f.advance(3.3)
    snap = json.loads(json.dumps(f.get_state()))
    first = fly(f, np.linspace(3.4, 9.0, 40))
    g = Flight(3, 1.0, 19.4, i_sp=8.0)  # different start: everything comes from the state
    g.set_state(snap)
    assert np.array_equal(fly(g, np.linspace(3.4, 9.0, 40)), first)


def test_solver_dense_output_and_event_on_a_known_ode():
    # y'' = -y: y = sin t; the falling zero crossing of cos t is at pi/2
    s = Solver(
        lambda y: [y[1], -y[0]],
        0.0,
        [0.0, 1.0],
        rtol=1e-12,
        atol=1e-14,
        events=[Event("cos-zero", lambda y: y[1], -1)],
    )
    for t in np.linspace(0, 1.5, 31):
        y, ev = s.advance(t)
        assert ev is None
        assert y[0] == pytest.approx(math.sin(t), abs=1e-11)  # global error ~ rtol
    y, ev = s.advance(3.0)
    assert ev.name == "cos-zero"
    assert s.event_time == pytest.approx(math.pi / 2, abs=1e-11)  # the state is good to ~1e-12


def test_solver_raises_on_a_blow_up():
    # y' = y^2 from 1 reaches infinity at t = 1: the solver must refuse, not return inf
    s = Solver(lambda y: [y[0] * y[0]], 0.0, [1.0], rtol=1e-10, atol=1e-12)
    with pytest.raises(IntegrationError):
        s.advance(2.0)


def test_solver_work_budget_raises_and_leaves_the_state_as_it_was():
    """dy/dt = -y: an advance needing more steps than the budget raises IntegrationError and
    the solver is exactly as before, so a shorter advance then equals one that never failed."""

    def make():
        return Solver(lambda y: [-y[0]], 0.0, [1.0], rtol=1e-12, max_steps_per_advance=20)

    s, ref = make(), make()
    y_half, _ = s.advance(0.5)
    assert ref.advance(0.5)[0] == y_half
    before = s.get_state()
    with pytest.raises(IntegrationError, match="more than 20 integrator steps"):
        s.advance(50.0)
    assert s.get_state() == before
    assert s.advance(0.6) == ref.advance(0.6)
    assert math.isclose(s.advance(0.6)[0][0], math.exp(-0.6), rel_tol=1e-11)


def test_a_time_before_the_last_input_change_is_an_integration_error_and_keeps_the_state():
    """Before an input change the dense output of the last step serves an earlier time; after
    it nothing does (the solution there was for other inputs): IntegrationError, state kept."""
    f = Flight(1, 10.0, 19.4, i_sp=10.0, Lambda=5.0)
    f.advance(1.0)
    f.advance(0.99)
    assert f.upsilon == pytest.approx(float(cf.upsilon(0.99, 10.0, 5.0, 0.0, 19.4)), rel=1e-11)
    f.advance(1.0)
    f.set_inputs(0.0, 4.0)
    before = f.get_state()
    with pytest.raises(IntegrationError, match="no integrator step covers t = 0.99"):
        f.advance(0.99)
    assert f.get_state() == before
    assert f.advance(1.5) is None and f.tau == 1.5


def test_a_point_below_the_least_mass_ratio_is_refused_with_the_state_kept():
    """With a ground (planet mode), ln(m/m0) may not fall below LN_MASS_RATIO_MIN = -700:
    d ln m/d tau = -eta/i_sp = -1000 here, so tau = 0.7 is the limit. An advance past it raises
    IntegrationError with the whole state (solver included) as before, whether the point lies
    inside the solver's last step or the solver had to step to it (after an input change); one
    short of it goes on, with ln m = -1000 tau (a quadrature of a constant). (Dynamics 1: in 2
    and 3 such a mass flow ends at rest long before, see tests/native/test_native.py.)"""
    below = r"m/m0 = exp\(-7\d\d\.\d+\) there is below exp\(-700.0\)"
    f = Flight(1, 10.0, 19.4, i_sp=1e-3, eta=1.0, Lambda=5.0, mu_ground=1e3)
    f.advance(0.5)
    assert f.solver.t > 0.75  # ran ahead: 0.75 lies inside its last step
    before = f.get_state()
    with pytest.raises(IntegrationError, match=below):
        f.advance(0.75)
    assert f.get_state() == before
    f.set_inputs(1.0, 5.5)  # a restart at 0.5: the next advance steps, landing on its target
    before = f.get_state()
    with pytest.raises(IntegrationError, match=below):
        f.advance(0.75)
    assert f.get_state() == before and f.solver.t == 0.5
    assert f.advance(0.69) is None
    assert math.log(f.mass_ratio) == pytest.approx(-690.0, rel=1e-12)
    # no ground, no limit: m/m0 underflows to 0, a finite output
    g = Flight(1, 10.0, 19.4, i_sp=1e-3, eta=1.0, Lambda=5.0)
    assert g.advance(0.8) is None and g.mass_ratio == math.exp(-800.0) == 0.0


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(Lambda=0.0), "Lambda"),
        (dict(Lambda=-1.0), "Lambda"),
        (dict(eta=-0.1), "eta"),
        (dict(eta=math.nan), "eta"),
        (dict(Lambda=math.inf), "Lambda"),
        (dict(upsilon_0=0.0), "upsilon_0"),
        (dict(upsilon_0=19.4), "upsilon_0"),
        (dict(upsilon_0=25.0), "upsilon_0"),
        (dict(i_sp=0.0), "i_sp"),
        (dict(i_sp=-3.0), "i_sp"),
        (dict(dynamics=6), "dynamics"),
        (dict(mu_0=0.0, dynamics=3), "mu_0"),
        (dict(upsilon_o=math.inf), "upsilon_o"),
        (dict(rtol=0.0), "rtol"),
    ],
)
def test_flight_rejects_bad_arguments_naming_them(kwargs, name):
    args = dict(dynamics=1, upsilon_0=5.0, upsilon_o=19.4, i_sp=10.0)
    args.update(kwargs)
    with pytest.raises(ValueError) as e:
        Flight(**args)
    msg = str(e.value)
    assert msg.startswith(f"{name} = ")
    assert "range" in msg or "finite" in msg or "one of" in msg
