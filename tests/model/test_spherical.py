"""Tests of the level-4 equations (tavmodel.spherical): planar flight over a spherical,
rotating planet.

The oracle is an independent integration written here: Newton's law in an inertial Cartesian
frame in SI units (inverse-square gravity GM = g R^2, an atmosphere turning with the planet, drag
against and lift normal to the air-relative velocity, thrust along it), integrated by scipy's
DOP853. Nothing of tavmodel enters it but the atmosphere's density. The level-4 functions are
integrated in their non-dimensional form and mapped back to SI through the planet's scales.
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from tavmodel import equations as eq
from tavmodel import planets
from tavmodel import spherical as sp

G0 = 9.80665
RTOL = 1e-11


# ---- the independent oracle -------------------------------------------------------------------


def _frame(planet, direction):
    # the planet's rate (0: not turning) and the flight's sense (+1 counterclockwise)
    return planet.rotation_rate if direction else 0.0, 1.0 if direction >= 0 else -1.0


def cartesian_rhs(planet, Lambda, beta0, direction=0, eta=0.0, I_sp=300.0, density=None):
    """f(t, y) of the inertial 2-D flight in the equatorial plane, y = (X, Y, VX, VY, m/m0) in
    SI units. The planet turns counterclockwise at Omega = planet.rotation_rate (direction
    +1: the flight goes counterclockwise = with a prograde planet's turn, due east; -1
    clockwise); drag against and lift normal to the air-relative velocity, thrust eta m g
    along it."""
    R, g = planet.R, planet.g
    Om, s = _frame(planet, direction)
    if density is None:
        iso = planet.atmosphere()
        density = iso.density

    def air_relative(X, Y, VX, VY):
        return VX + Om * Y, VY - Om * X

    def f(t, y):
        X, Y, VX, VY, m = y
        r = math.hypot(X, Y)
        ux, uy = air_relative(X, Y, VX, VY)
        V = math.hypot(ux, uy)
        rho = density(r - R)
        beta = beta0 * m  # m counted in units of m0
        drag = rho * V * V / (2.0 * beta)
        ex, ey = ux / V, uy / V
        nx, ny = s * ey, -s * ex  # normal to the air-relative velocity, away from the planet
        thrust = eta * g
        ax = -g * R * R * X / r**3 + (thrust - drag) * ex + Lambda * drag * nx
        ay = -g * R * R * Y / r**3 + (thrust - drag) * ey + Lambda * drag * ny
        return [VX, VY, ax, ay, -eta * g * m / (G0 * I_sp)]

    return f


def cartesian_start(planet, V0, h0, gamma0, direction=0):
    """The inertial state of a planet-relative start (V0, flight-path angle gamma0, h0)."""
    Om, s = _frame(planet, direction)
    r0 = planet.R + h0
    ux, uy = V0 * math.sin(gamma0), s * V0 * math.cos(gamma0)  # at (r0, 0): radial x, east y
    return [r0, 0.0, ux, uy + Om * r0, 1.0]


def planet_relative(planet, t, y, direction=0):
    """Planet-relative speed, flight-path angle, altitude, ground range and mass of inertial
    states y (5 x n, or 5) at times t."""
    Om, s = _frame(planet, direction)
    X, Y, VX, VY, m = np.asarray(y, dtype=float)
    r = np.hypot(X, Y)
    ux, uy = VX + Om * Y, VY - Om * X
    V = np.hypot(ux, uy)
    gamma = np.arcsin((ux * X + uy * Y) / (r * V))
    longitude = np.unwrap(np.atleast_1d(np.arctan2(Y, X))) - Om * np.atleast_1d(t)
    D = s * planet.R * longitude  # along the surface, planet-relative
    return V, gamma, r - planet.R, D if np.ndim(t) else D[0], m


def cartesian(
    planet,
    V0,
    h0,
    gamma0,
    Lambda,
    beta0,
    t_end,
    direction=0,
    eta=0.0,
    I_sp=300.0,
    density=None,
    n_out=41,
):
    """The inertial flight (cartesian_rhs) integrated by scipy's DOP853: times and, at each,
    the planet-relative speed, flight-path angle, altitude, ground range and mass."""
    f = cartesian_rhs(planet, Lambda, beta0, direction, eta, I_sp, density)
    t = np.linspace(0.0, t_end, n_out)
    sol = solve_ivp(
        f,
        (0.0, t_end),
        cartesian_start(planet, V0, h0, gamma0, direction),
        method="DOP853",
        rtol=RTOL,
        atol=1e-9,
        t_eval=t,
    )
    assert sol.success
    return (t, *planet_relative(planet, t, sol.y, direction))


def level4(
    planet, V0, h0, gamma0, Lambda, beta0, t, direction=0, eta=0.0, I_sp=300.0, density=None
):
    """The same flight from tavmodel.spherical, in tau, mapped back to SI."""
    H, V_H, t_H, v_o = planet.H, planet.V_H, planet.t_H, planet.upsilon_o
    omega = sp.omega_number(planet.rotation_rate, t_H, direction)
    if density is None:
        mu_ground = planet.p0 / (planet.g * beta0)

        def mu_at(zeta, lnm):
            return sp.mu_isothermal(zeta, lnm, mu_ground)
    else:
        k = sp.mu_scale(V_H, planet.g, beta0)

        def mu_at(zeta, lnm):
            return density(zeta * H) * k * math.exp(-lnm)

    f = sp.point_mass_rhs(eta, Lambda, v_o, omega, I_sp / t_H, planet.g / G0, mu_at)
    y0 = [V0 / V_H, gamma0, h0 / H, 0.0, 0.0]
    sol = solve_ivp(
        lambda tau, y: f(y),
        (0.0, t[-1] / t_H),
        y0,
        method="DOP853",
        rtol=RTOL,
        atol=1e-12,
        t_eval=t / t_H,
    )
    assert sol.success
    v, theta, zeta, Delta, lnm = sol.y
    return v * V_H, theta, zeta * H, 2.0 * H * Delta, np.exp(lnm)


def rates_at(v, theta, mu, eta, Lam, r_R, omega, v_o):
    """[dv, dtheta, dzeta, dDelta]/dtau of tavmodel.spherical at the radius r_R (the altitude
    zeta = 2 v_o^2 (r/R - 1): r/R = 1 exactly at zeta = 0)."""
    return sp.point_mass_rates(
        v, theta, 2.0 * v_o * v_o * (r_R - 1.0), mu, eta, Lam, v_o, omega, 0.0
    )[:4]


def assert_same_flight(a, b, what):
    _, V, gamma, h, D, m = a
    V4, theta, h4, D4, m4 = b
    # both integrations at rtol 1e-11: agreement to 1e-7 leaves room for the conditioning of a
    # few hundred seconds of flight, and catches any missing term (the smallest here, the
    # transport term Omega^2 r, is 3.5e-3 g on Earth)
    assert np.allclose(V4, V, rtol=1e-7, atol=0), what
    assert np.allclose(theta, gamma, rtol=0, atol=1e-7), what
    assert np.allclose(h4, h, rtol=0, atol=1e-7 * h[0] + 1e-3), what
    assert np.allclose(D4, D, rtol=1e-7, atol=1e-3), what
    assert np.allclose(m4, m, rtol=1e-9, atol=0), what


CASES = [  # planet, V0 m/s, h0 m, gamma0 rad, L/D, m/(C_D S) kg/m^2, seconds, eta
    (planets.EARTH, 6000.0, 80e3, -0.02, 1.0, 300.0, 400.0, 0.0),
    (planets.EARTH, 3000.0, 40e3, 0.05, 0.3, 800.0, 200.0, 0.4),  # thrust and mass flow
    (planets.MARS, 3400.0, 50e3, 0.0, 0.5, 150.0, 400.0, 0.0),
    (planets.VENUS, 7000.0, 110e3, -0.03, 0.8, 400.0, 300.0, 0.0),  # retrograde
    (planets.TITAN, 1500.0, 300e3, -0.05, 0.5, 100.0, 1500.0, 0.0),
]
IDS = ["earth-glide", "earth-boost", "mars-glide", "venus-glide", "titan-glide"]


@pytest.mark.parametrize("direction", [0, 1, -1], ids=["still", "east", "west"])
@pytest.mark.parametrize("planet, V0, h0, gamma0, Lam, beta, t_end, eta", CASES, ids=IDS)
def test_against_inertial_cartesian(planet, V0, h0, gamma0, Lam, beta, t_end, eta, direction):
    args = (planet, V0, h0, gamma0, Lam, beta)
    ref = cartesian(*args, t_end, direction=direction, eta=eta)
    assert_same_flight(
        ref,
        level4(*args, ref[0], direction=direction, eta=eta),
        f"{planet.name} direction {direction}",
    )


@pytest.mark.parametrize("direction", [0, 1, -1], ids=["still", "east", "west"])
@pytest.mark.parametrize(
    "planet", [planets.EARTH, planets.MARS, planets.VENUS, planets.TITAN], ids=lambda p: p.name
)
def test_standard_atmosphere_against_inertial_cartesian(planet, direction):
    # the density of the standard atmosphere replaces the exponential in both: mu follows it
    atm = planet.standard_atmosphere()
    V0, h0 = 0.5 * planet.upsilon_o * planet.V_H, 6.0 * planet.H
    args = (planet, V0, h0, -0.01, 0.7, 300.0)
    ref = cartesian(*args, 150.0, direction=direction, density=atm.density)
    assert_same_flight(
        ref, level4(*args, ref[0], direction=direction, density=atm.density), planet.name
    )


# ---- the level-3 limit ----------------------------------------------------------------------


def test_reduces_exactly_to_dynamics_3_at_r_equal_R():
    # r/R = 1 and omega = 0: IV.4, IV.5 with centrifugal relief, dDelta = v cos(theta) and, with
    # d ln mu = -dzeta - d ln m, IV.9 with its sign fix, to the last bit
    rng = np.random.default_rng(4)
    for v, theta, mu, eta, Lam, v_o, i_sp, g in zip(
            rng.uniform(0.1, 19, 200), rng.uniform(-1.5, 1.5, 200), rng.uniform(1e-4, 10, 200),
            rng.uniform(0, 3, 200), rng.uniform(0.1, 5, 200), rng.uniform(5, 30, 200),
            rng.uniform(1, 20, 200), rng.uniform(0.1, 3, 200)):  # fmt: skip
        dv, dth, dzeta, dD = rates_at(v, theta, mu, eta, Lam, 1.0, 0.0, v_o)
        assert dv == eq.dv_dtau_IV4(v, theta, mu, eta)
        assert dth == pytest.approx(
            eq.dtheta_dtau_IV5(v, theta, mu, Lam, v_o), rel=1e-14, abs=1e-15
        )
        assert dD == eq.dDelta_dtau(v, theta)
        dlnmu = -dzeta - eq.dlnm_dtau_IV8(eta, i_sp, g)
        assert dlnmu == pytest.approx(
            eq.dlnmu_dtau_IV9(v, theta, eta, i_sp, g), rel=1e-14, abs=1e-15
        )


def test_departure_is_first_order_in_h_over_R():
    # At altitude h the level-4 terms differ from level 3 by their first derivatives in
    # eps = h/R: gravity -2 eps, centrifugal relief -eps v^2/v_o^2 (V^2/r), range -eps v cos
    v, theta, mu, eta, Lam, v_o = 15.0, -0.05, 2e-3, 0.0, 1.0, 19.4
    for eps in (1e-2, 1e-3, 1e-4):
        r_R = 1.0 + eps
        dv, dth, _, dD = rates_at(v, theta, mu, eta, Lam, r_R, 0.0, v_o)
        d_v = dv - eq.dv_dtau_IV4(v, theta, mu, eta)
        assert d_v == pytest.approx(2.0 * eps * math.sin(theta), rel=4 * eps)
        d_th = dth - eq.dtheta_dtau_IV5(v, theta, mu, Lam, v_o)
        first = eps * (2.0 - v * v / v_o**2) * math.cos(theta) / v
        assert d_th == pytest.approx(first, rel=4 * eps)
        d_D = dD - eq.dDelta_dtau(v, theta)
        assert d_D == pytest.approx(-eps * v * math.cos(theta), rel=2 * eps)
    assert sp.r_ratio(2.0 * v_o**2 * 1e-3, v_o) == pytest.approx(1.001, rel=1e-15)


def _level3_flight(y0, tau_end, Lam, v_o, mu_ground):
    def f(tau, y):
        v, theta, zeta = y[0], y[1], y[2]
        mu = mu_ground * math.exp(-zeta)
        return [
            eq.dv_dtau_IV4(v, theta, mu, 0.0),
            eq.dtheta_dtau_IV5(v, theta, mu, Lam, v_o),
            2.0 * v * math.sin(theta),
            eq.dDelta_dtau(v, theta),
            0.0,
        ]

    return solve_ivp(
        f, (0, tau_end), y0, method="DOP853", rtol=RTOL, atol=1e-13, dense_output=True
    ).sol


def test_R_to_infinity_is_dynamics_3():
    # Same flight in reference scale heights while the planet's radius grows as k R: level 4
    # approaches level 3 (with the same v_o, so the centrifugal relief is kept) as 1/k.
    Lam, mu_ground, v_o = 1.0, 40.0, planets.EARTH.upsilon_o
    y0 = [15.0, -0.01, 9.5, 0.0, 0.0]
    taus = np.linspace(0.0, 6.0, 13)
    ref = _level3_flight(y0, taus[-1], Lam, v_o, mu_ground)(taus)
    errors = []
    for k in (1.0, 10.0, 100.0, 1000.0):
        # r/R = 1 + zeta H/(k R): only the geometry sees k (zeta enters the rates through r/R
        # alone, so they get zeta/k); v_o stays in the centrifugal term
        def f(tau, y):
            mu = mu_ground * math.exp(-y[2])
            return sp.point_mass_rates(y[0], y[1], y[2] / k, mu, 0.0, Lam, v_o, 0.0, 0.0)

        got = solve_ivp(f, (0, taus[-1]), y0, method="DOP853", rtol=RTOL, atol=1e-13, t_eval=taus).y
        errors.append(np.max(np.abs(got[0] - ref[0]) / ref[0]))
    # O(h/R): each factor 10 in R divides the departure by 10 (to 5 %)
    for e_small, e_big in zip(errors[1:], errors[:-1]):
        assert e_big / e_small == pytest.approx(10.0, rel=0.05)
    assert errors[0] > 1e-2 and errors[-1] < 2e-5  # 1.3 % at Earth's size, 1.3e-5 at 1000 R


# ---- rotation, circular orbit ---------------------------------------------------------------


def test_coriolis_and_transport_terms():
    # omega only adds 2 omega v to v dtheta/dtau and omega^2 v_o^2 r/R (the transport
    # acceleration Omega^2 r in g's) to both relief terms
    v, theta, mu, Lam, v_o, r_R, w = 12.0, 0.1, 1e-2, 1.5, 19.4, 1.01, 3e-3
    still = rates_at(v, theta, mu, 0.0, Lam, r_R, 0.0, v_o)[1]
    turning = rates_at(v, theta, mu, 0.0, Lam, r_R, w, v_o)[1]
    assert turning - still == pytest.approx(
        2 * w + w * w * v_o**2 * r_R * math.cos(theta) / v, rel=1e-9
    )
    dv = (
        rates_at(v, theta, mu, 0.0, Lam, r_R, w, v_o)[0]
        - rates_at(v, theta, mu, 0.0, Lam, r_R, 0.0, v_o)[0]
    )
    assert dv == pytest.approx(w * w * v_o**2 * r_R * math.sin(theta), rel=1e-9)
    # Earth: Omega^2 R / g = 3.46e-3 (the equator's centripetal acceleration, 0.034 m/s^2)
    e = planets.EARTH
    w_e = sp.omega_number(e.rotation_rate, e.t_H, 1)
    assert w_e * w_e * e.upsilon_o**2 == pytest.approx(e.rotation_rate**2 * e.R / e.g, rel=1e-9)
    assert w_e * w_e * e.upsilon_o**2 == pytest.approx(3.46e-3, rel=2e-3)


@pytest.mark.parametrize("direction", [0, 1, -1])
def test_circular_orbit_is_an_equilibrium(direction):
    # at upsilon_circular, without air, theta = 0 stays 0 and v stays v
    e = planets.EARTH
    w = sp.omega_number(e.rotation_rate, e.t_H, direction)
    r_R = 1.02
    v = sp.upsilon_circular(r_R, e.upsilon_o, w)
    dv, dth, _, _ = rates_at(v, 0.0, 0.0, 0.0, 1.0, r_R, w, e.upsilon_o)
    assert dth == pytest.approx(0.0, abs=1e-13)
    assert dv == 0.0
    # inertial speed sqrt(g R^2/r) less (east) or more (west) the ground's Omega r
    V = v * e.V_H
    expected = math.sqrt(e.g * e.R / r_R) - direction * e.rotation_rate * e.R * r_R
    assert V == pytest.approx(expected, rel=1e-12)


# ---- physical cross-check: what the paper's assumptions cost a lifting glide ---------------


def glide_to(planet, V0, h0, Lambda, beta, level, direction=0, density=None, V_end=1000.0):
    """Glide from V0 at h0 (theta0 = 0) to V_end: {t [s], range [m], decel (peak drag in
    surface g's), h_end [m]}. Level 3 integrates IV.4, IV.5, IV.9 (dynamics 3, flat range);
    level 4 tavmodel.spherical."""
    H, V_H, t_H, v_o = planet.H, planet.V_H, planet.t_H, planet.upsilon_o
    mu_ground = planet.p0 / (planet.g * beta)
    if level == 3:

        def f(tau, y):
            v, theta, zeta = y[0], y[1], y[2]
            mu = mu_ground * math.exp(-zeta)
            return [
                eq.dv_dtau_IV4(v, theta, mu, 0.0),
                eq.dtheta_dtau_IV5(v, theta, mu, Lambda, v_o),
                2.0 * v * math.sin(theta),
                eq.dDelta_dtau(v, theta),
                0.0,
            ]

        def mu_of(zeta):
            return mu_ground * np.exp(-zeta)
    else:
        omega = sp.omega_number(planet.rotation_rate, t_H, direction)
        if density is None:

            def mu_at(zeta, lnm):
                return sp.mu_isothermal(zeta, lnm, mu_ground)
        else:
            k = sp.mu_scale(V_H, planet.g, beta)

            def mu_at(zeta, lnm):
                return density(zeta * H) * k * math.exp(-lnm)

        rhs = sp.point_mass_rhs(0.0, Lambda, v_o, omega, 1.0, planet.g / G0, mu_at)

        def f(tau, y):
            return rhs(y)

        def mu_of(zeta):
            return np.array([mu_at(z, 0.0) for z in zeta])

    def slow(tau, y):
        return y[0] - V_end / V_H

    slow.terminal = True
    sol = solve_ivp(
        f,
        (0.0, 1e4),
        [V0 / V_H, 0.0, h0 / H, 0.0, 0.0],
        method="DOP853",
        rtol=1e-10,
        atol=1e-12,
        events=slow,
        dense_output=True,
    )
    tau_end = sol.t_events[0][0]
    taus = np.linspace(0.0, tau_end, 6001)
    v, _, zeta, _, _ = sol.sol(taus)
    decel = mu_of(zeta) * v * v
    return {
        "t": tau_end * t_H,
        "range": 2 * H * sol.sol(tau_end)[3],
        "decel": decel.max(),
        "h_end": sol.sol(tau_end)[2] * H,
    }


def difference(a, b):
    return {k: a[k] / b[k] - 1.0 for k in ("t", "range", "decel")}


def test_earth_glide_level_3_against_level_4():
    # Issue 14 quotes, for a lifting glide from 6 km/s at 80 km on the same exponential
    # atmosphere, dynamics 3 reaching 1 km/s 2.3-2.5 % sooner with 2.5-2.8 % less range and peak
    # loads 0.2-2.6 % high. Measured here (L/D 0.5, 300 kg/m^2): 2.3 % sooner, 1.4 % less
    # ground range, peak deceleration 1.8 % high. The cause,
    # gravity falling as (R/(R+h))^2 over a glide at 40-80 km, is 2h/R = 1.3-2.5 %: the
    # sooner-arrival must sit in that band (widened to 1.5-3.5 % for the centrifugal term), the
    # range deficit below it by about h/R (the surface is shorter than the flight path).
    e = planets.EARTH
    d = difference(
        glide_to(e, 6000.0, 80e3, 0.5, 300.0, 3), glide_to(e, 6000.0, 80e3, 0.5, 300.0, 4)
    )
    assert -0.035 < d["t"] < -0.015
    assert -0.03 < d["range"] < -0.008
    assert 0.0 < d["decel"] < 0.03


def test_mars_glide_level_3_against_level_4():
    # Issue 14: Mars glides from 3.4 km/s 3-6 % sooner with 3-7 % less range. Measured (50 km,
    # L/D 0.5, 300 kg/m^2): 5.1 % sooner, 4.1 % less range; Mars' larger H/R (3.2e-3 against
    # 1.3e-3) makes the same altitudes in scale heights cost twice as much as on Earth.
    m = planets.MARS
    d = difference(
        glide_to(m, 3400.0, 50e3, 0.5, 300.0, 3), glide_to(m, 3400.0, 50e3, 0.5, 300.0, 4)
    )
    assert -0.07 < d["t"] < -0.03
    assert -0.07 < d["range"] < -0.025


def test_rotation_east_and_west_earth():
    # Flying east, the Coriolis term 2 Omega V and the transport term Omega^2 r lift the vehicle:
    # it stays higher in thinner air and glides longer; west, shorter. Issue 14 quotes 8-23 %
    # (east or west). First-order size: 2 Omega V/g = 9 % of the weight at 6 km/s against the
    # (1 - V^2/gR) = 42 % the lift carries. Measured (L/D 0.5): east +10.7 % time, +12.9 %
    # range; west -7.5 %, -8.9 %.
    e = planets.EARTH
    still = glide_to(e, 6000.0, 80e3, 0.5, 300.0, 4)
    east = difference(glide_to(e, 6000.0, 80e3, 0.5, 300.0, 4, direction=1), still)
    west = difference(glide_to(e, 6000.0, 80e3, 0.5, 300.0, 4, direction=-1), still)
    assert 0.05 < east["range"] < 0.25 and 0.05 < east["t"] < 0.25
    assert -0.25 < west["range"] < -0.05 and -0.25 < west["t"] < -0.05
    # not symmetric: the transport term helps both ways, the Coriolis term changes sign
    assert abs(east["range"]) > abs(west["range"])


def test_rotation_east_and_west_mars():
    # At 3.4 km/s Mars' glide is near orbit (V^2/gR = 0.92): the weight left for lift is 8 %,
    # less than the Coriolis term 2 Omega V/g = 13 %. East, the inertial speed V + Omega R =
    # 3.64 km/s exceeds the circular 3.55 km/s, and the vehicle glides far longer (+58 % time
    # measured, +67 % range); west it loses 21 % and 23 %.
    m = planets.MARS
    assert 3400.0 + m.rotation_rate * m.R > math.sqrt(m.g * m.R)
    still = glide_to(m, 3400.0, 50e3, 0.5, 300.0, 4)
    east = difference(glide_to(m, 3400.0, 50e3, 0.5, 300.0, 4, direction=1), still)
    west = difference(glide_to(m, 3400.0, 50e3, 0.5, 300.0, 4, direction=-1), still)
    assert east["range"] > 0.3 and east["t"] > 0.3
    assert -0.35 < west["range"] < -0.1 and -0.35 < west["t"] < -0.1


def test_runtime_imports_only_the_standard_library():
    # the level-4 equations and the standard atmospheres run inside the FMU (no numpy there)
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    code = ("import sys; import tavmodel.spherical, tavmodel.planets as p; "
            "[b.standard_atmosphere().density(1e4) for b in p.BY_INDEX.values()]; "
            "bad = [m for m in ('numpy', 'scipy') if m in sys.modules]; "
            "sys.exit('imported: %s' % bad if bad else 0)")  # fmt: skip
    result = subprocess.run(
        [sys.executable, "-c", code],
        cwd=root,
        capture_output=True,
        text=True,
        env={"PYTHONPATH": str(root)},
    )
    assert result.returncode == 0, result.stderr + result.stdout


@pytest.mark.parametrize("planet", [planets.EARTH, planets.MARS, planets.VENUS, planets.TITAN])
def test_a_trial_stage_far_outside_is_rejected_not_raised(planet):
    """The integrator's stages after a rejected one hold infinities (y + h a inf): the
    right-hand side answers such a state, in either atmosphere, with infinities (the step is
    rejected and shrinks), never with an exception; NaN, +inf, -inf and zeta below the trial
    floor alike. A valid state next to them still gives finite rates."""
    for atmosphere in (0, 1):
        sphere = sp.Sphere.of_planet(planet, 300.0, 1, atmosphere)
        f, set_inputs = sp.flight_rhs(sphere.mu_at, planet.upsilon_o, sphere.omega, 10.0, 1.0)
        set_inputs(0.0, 1.0)
        for zeta in (math.inf, -math.inf, math.nan, sp.ZETA_TRIAL_MIN * 1.01):
            assert f([10.0, 0.1, zeta, 0.0, 0.0]) == [math.inf] * 5, (atmosphere, zeta)
        assert f([math.inf, math.inf, math.inf, math.inf, math.inf]) == [math.inf] * 5
        assert all(math.isfinite(r) for r in f([10.0, 0.1, 5.0, 0.0, 0.0]))
