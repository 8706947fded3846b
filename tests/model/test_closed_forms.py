"""Closed forms of equilibrium flight against scipy's DOP853 at rtol 1e-12.

The reference solutions integrate VI.1 (and V.6 with V.11) written out here from
EQUATIONS.md, not imported from tavmodel, so a transcription error in either shows up.
"""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from tavmodel import closed_forms as cf
from tavmodel import planets

PLANETS = [planets.EARTH, planets.MARS, planets.VENUS, planets.TITAN]

# (name, v0 as a fraction of v_o, Lambda, eta): boost, glide, neutral, weak thrust below and
# above its steady speed k v_o
CASES = [
    ("boost", 0.2, 4.0, 0.5),
    ("glide", 0.8, 3.0, 0.0),
    ("neutral", 0.3, 4.0, 0.25),
    ("weak-below", 0.3, 4.0, 0.2),
    ("weak-above", 0.95, 4.0, 0.2),
]


def reference(v0, Lambda, eta, v_o, t_end, n=400):
    s = Lambda * eta - 1.0

    def rhs(t, y):  # Lambda dv/dtau = v^2/v_o^2 + Lambda eta - 1 ; dDelta/dtau = v
        return [(y[0] ** 2 / v_o**2 + s) / Lambda, y[0]]

    tt = np.linspace(0.0, t_end, n)
    sol = solve_ivp(
        rhs, (0.0, t_end), [v0, 0.0], method="DOP853", rtol=1e-12, atol=1e-14, t_eval=tt
    )
    assert sol.success
    return tt, sol.y[0], sol.y[1]


def horizon(v0, Lambda, eta, v_o):
    """A time short of the first limit (orbit or rest), or 100 if neither comes."""
    lim = min(cf.time_to_orbit(v0, Lambda, eta, v_o), cf.time_to_rest(v0, Lambda, eta, v_o))
    return 0.99 * lim if np.isfinite(lim) else 100.0


@pytest.mark.parametrize("planet", PLANETS, ids=lambda p: p.name)
@pytest.mark.parametrize("case", CASES, ids=lambda c: c[0])
def test_upsilon_and_distance_against_dop853(planet, case):
    _, frac, Lambda, eta = case
    v_o = planet.upsilon_o
    v0 = frac * v_o
    tt, v_ref, d_ref = reference(v0, Lambda, eta, v_o, horizon(v0, Lambda, eta, v_o))
    v = cf.upsilon(tt, v0, Lambda, eta, v_o)
    d = cf.distance(tt, v0, Lambda, eta, v_o)
    np.testing.assert_allclose(v, v_ref, rtol=1e-9)
    np.testing.assert_allclose(d, d_ref, rtol=1e-9, atol=1e-9 * np.max(np.abs(d_ref)))
    # Delta(v) [VI.7, VII.7] and tau(v) along the same reference trajectory
    d_of_v = cf.distance_from_upsilon(v_ref, v0, Lambda, eta, v_o)
    np.testing.assert_allclose(d_of_v, d_ref, rtol=1e-8, atol=1e-9 * np.max(np.abs(d_ref)))
    t_of_v = cf.tau_from_upsilon(v_ref[1:], v0, Lambda, eta, v_o)
    np.testing.assert_allclose(t_of_v, tt[1:], rtol=1e-7)


@pytest.mark.parametrize("planet", PLANETS, ids=lambda p: p.name)
def test_time_and_distance_to_orbit_match_the_dop853_event(planet):
    v_o = planet.upsilon_o
    for v0, Lambda, eta in [
        (0.1 * v_o, 5.0, 0.4),
        (0.5 * v_o, 2.0, 1.0),
        (0.3 * v_o, 4.0, 0.25),
        (0.9 * v_o, 4.0, 0.2),
    ]:
        s = Lambda * eta - 1.0

        def orbit(t, y):
            return y[0] - v_o

        orbit.terminal = True
        sol = solve_ivp(
            lambda t, y: [(y[0] ** 2 / v_o**2 + s) / Lambda, y[0]],
            (0, 1e5),
            [v0, 0.0],
            method="DOP853",
            rtol=1e-12,
            atol=1e-14,
            events=orbit,
        )
        t_e, d_e = sol.t_events[0][0], sol.y_events[0][0][1]
        assert cf.time_to_orbit(v0, Lambda, eta, v_o) == pytest.approx(t_e, rel=1e-9)
        assert cf.distance_to_orbit(v0, Lambda, eta, v_o) == pytest.approx(d_e, rel=1e-9)


@pytest.mark.parametrize("planet", PLANETS, ids=lambda p: p.name)
def test_glide_range_and_time_to_rest(planet):
    v_o = planet.upsilon_o
    for v0, Lambda, eta in [(0.9 * v_o, 4.0, 0.0), (0.3 * v_o, 2.0, 0.0), (0.3 * v_o, 4.0, 0.2)]:
        s = Lambda * eta - 1.0

        def rest(t, y):
            return y[0]

        rest.terminal = True
        sol = solve_ivp(
            lambda t, y: [(y[0] ** 2 / v_o**2 + s) / Lambda, y[0]],
            (0, 1e5),
            [v0, 0.0],
            method="DOP853",
            rtol=1e-12,
            atol=1e-14,
            events=rest,
        )
        assert cf.time_to_rest(v0, Lambda, eta, v_o) == pytest.approx(sol.t_events[0][0], rel=1e-9)
        assert cf.glide_range(v0, Lambda, eta, v_o) == pytest.approx(
            sol.y_events[0][0][1], rel=1e-9
        )
    # Eggers' formula as the paper states it, for an unpowered glide
    v0, Lambda = 0.7 * v_o, 3.0
    eggers = -(Lambda * v_o**2 / 2) * np.log(1 - v0**2 / v_o**2)
    assert cf.glide_range(v0, Lambda, 0.0, v_o) == pytest.approx(eggers, rel=1e-13)
    assert cf.time_to_rest(v0, Lambda, 0.0, v_o) == pytest.approx(
        Lambda * v_o * np.arctanh(v0 / v_o), rel=1e-13
    )


def test_unreached_limits_are_inf_not_nan():
    v_o = 19.4
    assert cf.time_to_orbit(5.0, 3.0, 0.0, v_o) == np.inf  # a glide never reaches orbit
    assert cf.time_to_rest(5.0, 3.0, 0.5, v_o) == np.inf  # a boost never comes to rest
    assert cf.glide_range(5.0, 3.0, 0.5, v_o) == np.inf
    v = cf.upsilon(np.linspace(0, 1e4, 50), 5.0, 3.0, 0.5, v_o)
    assert np.all(np.isfinite(v)) and v.max() == pytest.approx(v_o, rel=1e-14)  # held at orbit


def test_vectorised_and_float_agree():
    rng = np.random.default_rng(1)
    n = 1000
    v_o = 19.4
    v0 = rng.uniform(0.5, 18.0, n)
    Lambda = rng.uniform(0.5, 8.0, n)
    eta = rng.uniform(0.0, 1.0, n)
    tau = rng.uniform(0.0, 5.0, n)
    vec = cf.upsilon(tau, v0, Lambda, eta, v_o)
    one = np.array([float(cf.upsilon(t, a, b, c, v_o)) for t, a, b, c in zip(tau, v0, Lambda, eta)])
    assert np.array_equal(vec, one)
    assert isinstance(cf.time_to_orbit(5.0, 3.0, 0.5, v_o), float)


def test_mass_ratio_against_dop853():
    eta, i_sp, g_ratio = 0.7, 9.0, 0.38
    sol = solve_ivp(
        lambda t, y: [-g_ratio * eta / i_sp],
        (0, 30),
        [0.0],
        method="DOP853",
        rtol=1e-12,
        atol=1e-14,
        t_eval=np.linspace(0, 30, 31),
    )
    np.testing.assert_allclose(
        cf.mass_ratio(sol.t, eta, i_sp, g_ratio), np.exp(sol.y[0]), rtol=1e-12
    )


# --- V.6 with V.11 fed back --------------------------------------------------------------


def v6_v11_rhs(Lambda, eta, v_o, i_sp=np.inf, g_ratio=1.0):
    def rhs(t, y):
        v = y[0]
        u = v * v / v_o**2
        isp_term = 0.0 if np.isinf(i_sp) else g_ratio * v / (2 * i_sp)
        theta = (eta * (1 / (1 - u) + isp_term) - 1 / Lambda) / (1 + v * v)  # V.11
        return [eta - (1 - u) * (theta + 1 / Lambda), v]  # V.6, dDelta/dtau = v

    return rhs


@pytest.mark.parametrize("planet", PLANETS, ids=lambda p: p.name)
@pytest.mark.parametrize(
    "case",
    [
        ("boost", 0.2, 4.0, 0.5),
        ("glide", 0.6, 3.0, 0.0),
        ("neutral", 0.3, 4.0, 0.25),
        ("weak", 0.3, 4.0, 0.2),
    ],
    ids=lambda c: c[0],
)
def test_equilibrium_quadrature_against_dop853(planet, case):
    _, frac, Lambda, eta = case
    v_o = planet.upsilon_o
    v0 = frac * v_o
    t_end = 20.0
    tt = np.linspace(0, t_end, 200)
    sol = solve_ivp(
        v6_v11_rhs(Lambda, eta, v_o),
        (0, t_end),
        [v0, 0.0],
        method="DOP853",
        rtol=1e-12,
        atol=1e-14,
        t_eval=tt,
    )
    tau, delta = cf.equilibrium_quadrature(sol.y[0][1:], v0, Lambda, eta, v_o)
    np.testing.assert_allclose(tau, tt[1:], rtol=1e-8)
    np.testing.assert_allclose(delta, sol.y[1][1:], rtol=1e-8)


def test_equilibrium_quadrature_with_isp_term():
    v_o, Lambda, eta, i_sp, g_ratio = 19.43, 4.0, 0.6, 9.6, 1.0
    v0 = 4.0
    tt = np.linspace(0, 15, 40)
    sol = solve_ivp(
        v6_v11_rhs(Lambda, eta, v_o, i_sp, g_ratio),
        (0, 15),
        [v0, 0.0],
        method="DOP853",
        rtol=1e-12,
        atol=1e-14,
        t_eval=tt,
    )
    tau, delta = cf.equilibrium_quadrature_isp(sol.y[0][1:], v0, Lambda, eta, v_o, i_sp, g_ratio)
    np.testing.assert_allclose(tau, tt[1:], rtol=1e-8)
    np.testing.assert_allclose(delta, sol.y[1][1:], rtol=1e-8)
    # the i_sp term changes the answer: the test above would catch it being dropped
    tau0, _ = cf.equilibrium_quadrature(sol.y[0][-1], v0, Lambda, eta, v_o)
    assert abs(tau0 - tt[-1]) > 1e-3 * tt[-1]


# --- Chapman / Vinh ------------------------------------------------------------------------


def test_vinh_equilibrium_Z_is_V7():
    p = planets.EARTH
    v = np.linspace(1.0, 0.99 * p.upsilon_o, 50)
    Lambda = 2.5
    mu = (1 / v**2 - 1 / p.upsilon_o**2) / Lambda  # V.7
    Z = cf.chapman_Z(mu, v)
    np.testing.assert_allclose(
        Z, cf.vinh_Z_equilibrium(cf.vinh_u(v, p.upsilon_o), Lambda, p.H / p.R), rtol=1e-12
    )


def test_glide_angle_against_vinh(capsys):
    """The paper: its glide angle and Vinh's differ by under 2% for u < 0.95."""
    from tavmodel.equations import theta_V14

    Lambda = 3.0
    figures = {}
    for label, v_o in [
        ("Earth H = 8.43 km", planets.EARTH.upsilon_o),
        ("Earth H = 7.2 km (entry fit)", np.sqrt(6371.0e3 / (2 * 7.2e3))),
    ]:
        u = np.linspace(0.01, 0.95, 2000)
        v = np.sqrt(u) * v_o
        ours = theta_V14(v, 0.0, Lambda, v_o)
        vinh = cf.vinh_glide_angle(v, Lambda, v_o)
        rel = (ours - vinh) / vinh
        np.testing.assert_allclose(rel, cf.glide_angle_difference(v, v_o), rtol=1e-10)
        u_2pct = u[np.argmax(rel > 0.02)]
        figures[label] = (rel[-1], u_2pct)
        with capsys.disabled():
            print(
                f"\n{label}: v_o = {v_o:.2f}; glide-angle difference at u = 0.95: "
                f"{100 * rel[-1]:.2f}%; it passes 2% at u = {u_2pct:.3f}"
            )
    assert figures["Earth H = 7.2 km (entry fit)"][0] == pytest.approx(0.0215, abs=0.0005)
    assert figures["Earth H = 8.43 km"][0] == pytest.approx(0.0251, abs=0.0005)
    # under 2% up to u ~ 0.945 with the entry-fit H, as the paper's "u < 0.95" suggests
    assert 0.94 < figures["Earth H = 7.2 km (entry fit)"][1] < 0.95


def test_results_are_writable_arrays_of_the_broadcast_shape():
    tau = np.linspace(0, 3, 7)
    for f in (
        lambda: cf.upsilon(tau, 5.0, 3.0, 0.0, 19.4),
        lambda: cf.distance(tau, np.full(7, 5.0), 3.0, 0.5, 19.4),
        lambda: cf.glide_range(np.full(7, 5.0), 3.0, 0.0, 19.4),
        lambda: cf.time_to_orbit(5.0, np.full(7, 3.0), 0.5, 19.4),
    ):
        r = f()
        assert r.shape == (7,) and r.flags.writeable


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: cf.upsilon(1.0, 5.0, 0.0, 0.5, 19.4), "Lambda"),
        (lambda: cf.upsilon(1.0, 5.0, -2.0, 0.5, 19.4), "Lambda"),
        (lambda: cf.upsilon(1.0, 0.0, 2.0, 0.5, 19.4), "upsilon_0"),
        (lambda: cf.upsilon(1.0, np.array([5.0, 20.0]), 2.0, 0.5, 19.4), "upsilon_0"),
        (lambda: cf.upsilon(np.array([1.0, np.nan]), 5.0, 2.0, 0.5, 19.4), "tau"),
        (lambda: cf.upsilon(-1.0, 5.0, 2.0, 0.5, 19.4), "tau"),
        (lambda: cf.glide_range(5.0, 2.0, -0.1, 19.4), "eta"),
        (lambda: cf.glide_range(5.0, 2.0, 0.0, np.inf), "upsilon_o"),
        (lambda: cf.mass_ratio(1.0, 0.5, 0.0), "i_sp"),
        (lambda: cf.equilibrium_quadrature(-1.0, 5.0, 2.0, 0.0, 19.4), "upsilon"),
    ],
)
def test_closed_forms_reject_bad_arguments_naming_them(call, name):
    with pytest.raises(ValueError) as e:
        call()
    assert str(e.value).startswith(f"{name} = ")
    assert "valid range" in str(e.value)
