"""PlanetFlight(dynamics=4): planet mode over the spherical, rotating planet with its `rotation`
and `atmosphere`.

Three oracles: Flight(4) built by hand from the planet's numbers (PlanetFlight must fly exactly
that flight: the same floats); the inertial Cartesian flight of tests/model/test_spherical.py
(Newton's law in SI units, written separately, integrated by scipy); and the definitions of the
outputs, evaluated from the atmosphere tables directly (q = rho(h) V^2/2, Mach = V/a(h)).
"""

import dataclasses
import json
import math

import numpy as np
import pytest
from test_level4_flight import DIRECTION, assert_close, reference
from test_spherical import G0, planet_relative

from tavmodel import planets
from tavmodel import spherical as sp
from tavmodel.flight import Flight
from tavmodel.planet_flight import PlanetFlight

EARTH, MARS, VENUS, TITAN = planets.EARTH, planets.MARS, planets.VENUS, planets.TITAN
SETTINGS = [(r, a) for a in (0, 1) for r in (0, 1, 2)]
SETTING_IDS = [
    f"{('still', 'east', 'west')[r]}-{('isothermal', 'standard')[a]}" for r, a in SETTINGS
]
# a lifting glide of each planet: V_0 m/s, h_0 m, theta_0, L/D, m/(C_D S), I_sp s, V_rest m/s
GLIDES = {
    EARTH: (6000.0, 80e3, 0.0, 0.5, 300.0, 300.0, 1000.0),
    MARS: (3200.0, 50e3, 0.0, 0.5, 300.0, 300.0, 1000.0),
    VENUS: (7000.0, 110e3, -0.03, 0.8, 400.0, 300.0, 1000.0),
    TITAN: (1500.0, 300e3, -0.05, 0.5, 100.0, 300.0, 200.0),
}


def planet_flight(planet, rotation=0, atmosphere=0, eta=0.0, **changes):
    V0, h0, theta0, Lam, beta, Isp, Vrest = GLIDES[planet]
    kw = dict(
        dynamics=4,
        ballistic_coefficient=beta,
        V_0=V0,
        h_0=h0,
        theta_0=theta0,
        I_sp=Isp,
        V_rest=Vrest,
        eta=eta,
        Lambda=Lam,
        rotation=rotation,
        atmosphere=atmosphere,
    )
    kw.update(changes)
    return PlanetFlight(planet, **kw)


def by_hand(planet, rotation=0, atmosphere=0, eta=0.0):
    """The same flight as Flight(4) from the planet's numbers, the way docs/fidelity.md shows."""
    V0, h0, theta0, Lam, beta, Isp, Vrest = GLIDES[planet]
    return Flight(
        4,
        upsilon_0=V0 / planet.V_H,
        upsilon_o=planet.upsilon_o,
        i_sp=Isp / planet.t_H,
        g_ratio=planet.g_ratio,
        eta=eta,
        Lambda=Lam,
        theta_0=theta0,
        zeta_0=h0 / planet.H,
        upsilon_rest=Vrest / planet.V_H,
        sphere=sp.Sphere.of_planet(planet, beta, rotation, atmosphere),
    )


@pytest.mark.parametrize("rotation, atmosphere", SETTINGS, ids=SETTING_IDS)
@pytest.mark.parametrize("planet", [EARTH, MARS], ids=["earth", "mars"])
def test_is_flight_4_built_by_hand_exactly(planet, rotation, atmosphere):
    a, b = planet_flight(planet, rotation, atmosphere), by_hand(planet, rotation, atmosphere)
    k = 0
    while True:
        assert a.flight.y == b.y and a.tau == b.tau and a.reason == b.reason, k
        assert (a.upsilon, a.theta, a.zeta, a.Delta, a.mu) == (
            b.upsilon,
            b.theta,
            b.zeta,
            b.Delta,
            b.mu,
        )
        if a.reason is not None:
            break
        k += 1
        a.advance(20.0 * k)
        b.advance(20.0 * k / planet.t_H)
    assert a.reason == "rest" and k > 10


@pytest.mark.parametrize("rotation, atmosphere", [(1, 1), (2, 0)], ids=["east-std", "west-iso"])
@pytest.mark.parametrize("planet", [EARTH, TITAN], ids=["earth", "titan"])
def test_outputs_against_the_inertial_cartesian_oracle(planet, rotation, atmosphere):
    V0, h0, theta0, Lam, beta, Isp, _ = GLIDES[planet]
    t = np.linspace(0.0, 300.0, 7)
    sol = reference(planet, V0, h0, theta0, Lam, beta, t, rotation, atmosphere)
    V, gamma, h, D, m = planet_relative(planet, t, sol.y, DIRECTION[rotation])
    f = planet_flight(planet, rotation, atmosphere)
    rows = []
    for tk in t:
        assert f.advance(tk) is None
        rows.append((f.V, f.theta, f.h, f.D, f.mass_ratio))
        assert f.t == pytest.approx(tk, rel=1e-15, abs=0)
    assert_close(
        np.array(rows).T, (V, gamma, h, D, m), f"{planet.name} {rotation} {atmosphere}", planet.R
    )


@pytest.mark.parametrize("rotation, atmosphere", SETTINGS, ids=SETTING_IDS)
@pytest.mark.parametrize(
    "planet", [EARTH, MARS, VENUS, TITAN], ids=["earth", "mars", "venus", "titan"]
)
def test_q_and_mach_are_their_definitions_from_the_atmosphere(planet, rotation, atmosphere):
    # q = rho(h) V^2/2 and Mach = V/a(h), rho and a read from the atmosphere objects (the
    # tables' own evaluation, not the flight's cheap mu(zeta)); the cheap one matches the table
    # to 1e-13 (tests/model/test_level4_flight.py), and h = zeta H carries rtol-sized error: 1e-10
    V0, h0, theta0, Lam, beta, Isp, Vrest = GLIDES[planet]
    if rotation == 1 and planet is MARS and V0 >= 3285.0:
        pytest.skip("above the circular speed due east")
    air = planet.standard_atmosphere() if atmosphere else planet.atmosphere()
    f = planet_flight(planet, rotation, atmosphere)
    checked = 0
    for k in range(1, 400):
        reason = f.advance(3.0 * k)
        if getattr(air, "h_min", 0.0) <= f.h <= getattr(air, "h_max", math.inf):
            rho = air.density(f.h)
            assert f.q == pytest.approx(0.5 * rho * f.V**2, rel=1e-10), k
            assert f.Mach == pytest.approx(f.V / air.speed_of_sound(f.h), rel=1e-10), k
            checked += 1
        if reason is not None:
            break
    assert checked >= 5


def test_drag_deceleration_is_q_over_the_weight_per_area():
    # mu v^2 (surface g) = q / (g m/(C_D S)): the table's peak deceleration reads it
    f = planet_flight(EARTH, 0, 1)
    beta = GLIDES[EARTH][4]
    for k in range(1, 20):
        f.advance(20.0 * k)
        assert f.mu * f.upsilon**2 == pytest.approx(
            f.q / (EARTH.g * beta * f.mass_ratio), rel=1e-13
        )


def test_ground_is_h_zero_and_outputs_stay_finite():
    f = planet_flight(EARTH, 0, 1, theta_0=-0.5, V_0=3000.0, h_0=20e3, V_rest=10.0)
    while f.advance(f.t + 5.0) is None:
        assert f.t < 500.0
    assert f.reason == "ground" and f.event_time == f.t
    assert f.h == 0.0 or abs(f.h) < 1e-6
    assert all(math.isfinite(x) for x in (f.V, f.D, f.q, f.Mach)) and f.V > 10.0


def test_orbit_stop_under_thrust():
    f = planet_flight(
        EARTH, 1, 0, eta=3.0, V_0=6000.0, h_0=120e3, theta_0=0.0, Lambda=0.5, V_rest=1000.0
    )
    while f.advance(f.t + 5.0) is None:
        assert f.t < 1000.0
    assert f.reason == "orbit"
    # the inertial speed of a circular orbit at r: V + Omega r = sqrt(g R^2/r)
    r = EARTH.R + f.h
    assert f.V + EARTH.rotation_rate * r == pytest.approx(
        math.sqrt(EARTH.g * EARTH.R**2 / r), rel=1e-9
    )


def test_state_round_trip_replays_bit_identically():
    a = planet_flight(MARS, 2, 1)
    a.advance(100.0)
    saved = json.loads(json.dumps(a.get_state()))
    a.advance(250.0)
    first = (a.V, a.h, a.D, a.q, a.Mach, a.t)
    b = planet_flight(MARS, 2, 1)
    b.set_state(saved)
    assert b.t == pytest.approx(100.0, rel=1e-15)
    b.advance(250.0)
    assert (b.V, b.h, b.D, b.q, b.Mach, b.t) == first


def test_a_westward_start_above_the_flat_orbital_speed_flies():
    # at dynamics 4 the bound is the circular speed at h_0 with the rotation, not upsilon_o V_H:
    # due west the ground's 465 m/s comes on top
    V = EARTH.upsilon_o * EARTH.V_H + 100.0
    with pytest.raises(ValueError, match="V_0"):
        planet_flight(EARTH, 0, 0, V_0=V)
    f = planet_flight(EARTH, 2, 0, V_0=V)
    assert f.reason is None and f.V == pytest.approx(V, rel=1e-15)


FLATLAND = dataclasses.replace(EARTH, name="Flatland", standard="")


@pytest.mark.parametrize(
    "planet, kwargs, words",
    [
        (EARTH, dict(rotation=3), ["rotation = 3", "[0, 1, 2]"]),
        (EARTH, dict(rotation=-1), ["rotation = -1", "[0, 1, 2]"]),
        (EARTH, dict(atmosphere=2), ["atmosphere = 2", "[0, 1]"]),
        (FLATLAND, dict(atmosphere=1), ["atmosphere = 1", "Flatland", "[0]"]),
        (MARS, dict(V_0=3400.0, rotation=1), ["V_0 = 3400.0", "(0, 328", "due east"]),
        (EARTH, dict(h_0=-1.0), ["h_0 = -1.0", "[0, 1e+06]"]),
        (EARTH, dict(theta_0=2.0), ["theta_0 = 2.0"]),
        (EARTH, dict(dynamics=6), ["dynamics = 6", "[1, 2, 3, 4, 5]"]),
        (EARTH, dict(dynamics=3, rotation=1), ["rotation = 1", "dynamics 4", "is 0"]),
        (EARTH, dict(dynamics=2, atmosphere=1), ["atmosphere = 1", "dynamics 4", "is 0"]),
    ],
    ids=[
        "rotation-3",
        "rotation-neg",
        "atmosphere-2",
        "no-standard",
        "mars-east",
        "h0",
        "theta0",
        "dynamics-5",
        "rotation-at-3",
        "atmosphere-at-2",
    ],
)
def test_refusals_name_the_argument_its_value_and_the_range(planet, kwargs, words):
    if planet is FLATLAND:
        GLIDES[FLATLAND] = GLIDES[EARTH]
    with pytest.raises(ValueError) as e:
        planet_flight(planet, **kwargs)
    for w in words:
        assert w in str(e.value), (w, str(e.value))


def test_levels_1_to_3_take_the_defaults_and_fly_as_before():
    for d in (1, 2, 3):
        a = PlanetFlight("Earth", dynamics=d, rotation=0, atmosphere=0)
        b = PlanetFlight("Earth", dynamics=d)
        a.advance(50.0)
        b.advance(50.0)
        assert (a.V, a.h, a.D) == (b.V, b.h, b.D) and a.zeta is None


def test_g_ratio_is_the_planets():
    # the by-hand Flight above passes planet.g_ratio: make sure it is g/G0 (the oracle's G0)
    assert EARTH.g_ratio == pytest.approx(EARTH.g / G0, rel=1e-15)
