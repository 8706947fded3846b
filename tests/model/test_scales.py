"""Scales, planets and identities, checked against dimensional physics computed here."""

import math

import numpy as np
import pytest

from tavmodel import equations as eq
from tavmodel import planets, scales
from tavmodel.scales import Scales

# EQUATIONS.md's planet table: H km, V_H m/s, v_o (rounded as printed)
TABLE = {
    "Earth": (8.43, 407, 19.4),
    "Mars": (10.8, 284, 12.5),
    "Venus": (15.9, 531, 13.8),
    "Titan": (21.0, 239, 7.8),
}


@pytest.mark.parametrize("name", TABLE)
def test_planet_presets_match_the_equation_sheet(name):
    p = planets.get(name)
    H, V_H, v_o = TABLE[name]
    assert p.H / 1000 == pytest.approx(H, abs=0.05)
    assert p.V_H == pytest.approx(V_H, abs=0.5)
    assert p.upsilon_o == pytest.approx(v_o, abs=0.05)
    # V_H = sqrt(2 R_s T) [III.3b] and t_H = V_H/g = 2H/V_H [III.10]
    assert p.V_H == pytest.approx(math.sqrt(2 * p.R_s * p.T), rel=1e-12)
    assert p.t_H == pytest.approx(p.V_H / p.g, rel=1e-12)
    assert p.t_H == pytest.approx(2 * p.H / p.V_H, rel=1e-12)
    # orbital speed sqrt(g R) in V_H units
    assert p.upsilon_o == pytest.approx(math.sqrt(p.g * p.R) / p.V_H, rel=1e-12)


def test_user_defined_planet_and_lookup_errors():
    exo = planets.Planet("Exo", g=12.0, R=8.0e6, p0=2.0e5, T=250.0, R_s=300.0, gamma=1.35)
    assert exo.H == pytest.approx(300.0 * 250.0 / 12.0)
    with pytest.raises(ValueError, match=r"^Exo.g = -1.0 is outside the valid range"):
        planets.Planet("Exo", g=-1.0, R=8.0e6, p0=2.0e5, T=250.0, R_s=300.0, gamma=1.35)
    with pytest.raises(ValueError, match="planet = 'Pluto'"):
        planets.get("Pluto")
    with pytest.raises(ValueError, match="planet = 7"):
        planets.get(7)


@pytest.mark.parametrize(
    "planet", [planets.EARTH, planets.MARS, planets.VENUS, planets.TITAN], ids=lambda p: p.name
)
def test_identities(planet):
    atm = planet.atmosphere()
    V, h = 3000.0, 25000.0
    p, rho, c = atm.pressure(h), atm.density(h), atm.speed_of_sound(h)
    v = scales.upsilon(V, planet.V_H)
    # q = p v^2 [III.5] equals 1/2 rho V^2
    assert scales.dynamic_pressure(p, v) == pytest.approx(0.5 * rho * V**2, rel=1e-12)
    # v = sqrt(gamma/2) M [III.7]
    assert v == pytest.approx(scales.upsilon_from_mach(V / c, planet.gamma), rel=1e-12)
    assert scales.mach_from_upsilon(v, planet.gamma) == pytest.approx(V / c, rel=1e-12)
    # drag deceleration in g's [III.8]: q C_D S / (m g) = mu v^2
    beta = 500.0
    mu = scales.mu_ratio(p, planet.g, beta)
    assert scales.drag_deceleration(mu, v) == pytest.approx(
        0.5 * rho * V**2 / (beta * planet.g), rel=1e-12
    )
    # load factor with L = Lambda D
    Lam = 2.0
    D_over_W = 0.5 * rho * V**2 / (beta * planet.g)
    assert scales.load_factor(mu, v, Lam) == pytest.approx(
        math.hypot(D_over_W, Lam * D_over_W), rel=1e-12
    )
    # D = 2 H Delta
    assert 2 * planet.H * scales.Delta(1.0e6, planet.H) == pytest.approx(1.0e6, rel=1e-15)


@pytest.mark.parametrize(
    "planet", [planets.EARTH, planets.MARS, planets.VENUS, planets.TITAN], ids=lambda p: p.name
)
def test_dimensional_round_trip(planet):
    s = Scales(planet, ballistic_coefficient=350.0, m0=9000.0)
    nd = s.to_nondimensional(V=2500.0, h=31000.0, t=120.0, D=4.0e5, m=7000.0)
    back = s.to_dimensional(**nd)
    for k, x in dict(V=2500.0, h=31000.0, t=120.0, D=4.0e5, m=7000.0).items():
        assert back[k] == pytest.approx(x, rel=1e-12), k
    # mu is the air mass above in ballistic coefficients of the current mass
    p = planet.atmosphere().pressure(31000.0)
    assert nd["mu"] == pytest.approx(p / planet.g / (350.0 * 7000.0 / 9000.0), rel=1e-12)


def test_V7_V8_round_trip_and_V9():
    v_o, Lam = 19.43, 3.0
    v = np.linspace(0.5, 19.0, 50)
    mu = eq.mu_V7(v, Lam, v_o)
    np.testing.assert_allclose(eq.upsilon_V8(mu, Lam, v_o), v, rtol=1e-12)
    # V.9 (Eggers, dimensional) is V.8 in disguise: mu = rho H / beta, V = V_H v
    p = planets.EARTH
    beta = 400.0
    rho = np.array([1e-6, 1e-4, 1e-2, 1.0])
    mu = rho * p.H / beta
    V9 = eq.speed_V9(p.g, Lam, rho, beta, p.R)
    np.testing.assert_allclose(V9, p.V_H * eq.upsilon_V8(mu, Lam, p.upsilon_o), rtol=1e-12)


def test_V11_limits():
    v_o = 19.43
    # at low speed V.11 tends to V.13; at v = 1 with the i_sp term off it is half of it (V.14)
    assert eq.theta_V11(1e-4, 0.5, 5.0, v_o, 1e300, 1.0) == pytest.approx(
        eq.theta_V13(0.5, 5.0), rel=1e-6
    )
    assert eq.theta_V14(1.0, 0.5, 5.0, 1e300) == pytest.approx(
        eq.theta_V13(0.5, 5.0) / 2, rel=1e-12
    )
