"""Flight(dynamics=4): the runtime (generated DOP853 kernels, events, rollback, input changes)
on the level-4 equations, against an independent integration of the spherical equations of
motion.

The oracle is the inertial Cartesian flight of tests/model/test_spherical.py (Newton's law in SI
units in an inertial frame, the atmosphere turning with the planet; nothing of tavmodel in it but
the atmosphere's density), imported from there, integrated here by scipy's DOP853 with its own
events. The Flight runs in reference scale heights, tau and upsilon over a Sphere made the way
planet mode makes it (Sphere.of_planet: the FMU's `rotation` and `atmosphere`), and is mapped
back to SI through the planet's scales.
"""

import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from test_spherical import G0, cartesian_rhs, cartesian_start, planet_relative

from piecewise_refs import schedule
from tavmodel import atmosphere as atm
from tavmodel import planets
from tavmodel import spherical as sp
from tavmodel.flight import Flight

EARTH, MARS, VENUS, TITAN = planets.EARTH, planets.MARS, planets.VENUS, planets.TITAN
DIRECTION = {0: 0, 1: +1, 2: -1}  # rotation 1 flies due east: the oracle's counterclockwise
ROTATIONS = [0, 1, 2]
ROTATION_IDS = ["still", "east", "west"]
ATMOSPHERE_IDS = ["isothermal", "standard"]
# The oracle at rtol 1e-12, the Flight at its 1e-12. Measured over the cases below: speed,
# flight-path angle and range agree to 1e-11-1e-10 on the isothermal atmospheres and to
# 2e-9 on the standard ones (measured when T and Z were linear between table nodes, so that
# the density had a kink at every node, which both integrators stepped across; now C1);
# altitude to 6e-11 R (the oracle's h = r - R gives up six digits of r). TOL = 1e-8
# relative (1e-9 R in altitude) keeps a fivefold margin and still catches any term of the
# equations: the smallest, the transport term Omega^2 r, is 3.5e-3 g on Earth and moves a
# glide's speed by 1e-3.
REF_RTOL = 1e-12
REF_ATOL = [1e-6, 1e-6, 1e-9, 1e-9, 1e-15]  # m, m, m/s, m/s, m/m0
TOL = 1e-8


def planet_flight(
    planet, V0, h0, gamma0, Lambda, beta, rotation=0, atmosphere=0, eta=0.0, I_sp=300.0, V_rest=None
):
    """The flight as planet mode builds it: Sphere.of_planet and the planet's scales."""
    sphere = sp.Sphere.of_planet(planet, beta, rotation, atmosphere)
    kw = dict(
        g_ratio=planet.g / G0,
        eta=eta,
        Lambda=Lambda,
        theta_0=gamma0,
        zeta_0=h0 / planet.H,
        sphere=sphere,
    )
    if V_rest is not None:
        kw["upsilon_rest"] = V_rest / planet.V_H
    return Flight(4, V0 / planet.V_H, planet.upsilon_o, I_sp / planet.t_H, **kw)


def si(flight, planet):
    """(t, V, gamma, h, D, m) of the flight's present state."""
    return (
        flight.tau * planet.t_H,
        flight.upsilon * planet.V_H,
        flight.theta,
        flight.zeta * planet.H,
        2.0 * planet.H * flight.Delta,
        flight.mass_ratio,
    )


def density_of(planet, atmosphere):
    return (planet.standard_atmosphere() if atmosphere else planet.atmosphere()).density


def reference(
    planet,
    V0,
    h0,
    gamma0,
    Lambda,
    beta,
    t,
    rotation=0,
    atmosphere=0,
    eta=0.0,
    I_sp=300.0,
    events=(),
):
    """The oracle at the times t (and its event times, for SI event functions g(t, y))."""
    d = DIRECTION[rotation]
    f = cartesian_rhs(planet, Lambda, beta, d, eta, I_sp, density_of(planet, atmosphere))
    for ev in events:
        ev.terminal = True
    sol = solve_ivp(
        f,
        (0.0, t[-1]),
        cartesian_start(planet, V0, h0, gamma0, d),
        method="DOP853",
        rtol=REF_RTOL,
        atol=REF_ATOL,
        t_eval=t,
        events=list(events) or None,
    )
    assert sol.success
    return sol


def assert_close(got, want, what, R, tol=TOL):
    """got and want: (V, gamma, h, D, m) arrays; gamma absolute (it crosses 0), h absolute to
    tol/10 of the radius R, the others relative."""
    V, gamma, h, D, m = (np.asarray(x, dtype=float) for x in got)
    V_r, gamma_r, h_r, D_r, m_r = (np.asarray(x, dtype=float) for x in want)
    np.testing.assert_allclose(V, V_r, rtol=tol, atol=0, err_msg=f"{what}: V")
    np.testing.assert_allclose(gamma, gamma_r, rtol=0, atol=tol, err_msg=f"{what}: theta")
    np.testing.assert_allclose(h, h_r, rtol=0, atol=0.1 * tol * R, err_msg=f"{what}: h")
    np.testing.assert_allclose(D, D_r, rtol=tol, atol=1e-6, err_msg=f"{what}: D")
    np.testing.assert_allclose(m, m_r, rtol=tol, atol=0, err_msg=f"{what}: m")


# ---- whole flights against the oracle ----------------------------------------------------------

CASES = [  # planet, V0 m/s, h0 m, gamma0 rad, L/D, m/(C_D S) kg/m^2, seconds, eta
    (EARTH, 6000.0, 80e3, 0.0, 0.5, 300.0, 400.0, 0.0),  # the glide, to ~1 km/s
    (EARTH, 2500.0, 30e3, 0.08, 0.4, 600.0, 150.0, 0.6),  # thrust and mass flow, climbing
    (MARS, 3000.0, 45e3, -0.02, 0.6, 150.0, 450.0, 0.0),  # below circular speed east too
    (VENUS, 7000.0, 110e3, -0.03, 0.8, 400.0, 250.0, 0.0),  # retrograde: east flies against
    (TITAN, 1500.0, 300e3, -0.05, 0.5, 100.0, 1200.0, 0.0),
]
CASE_IDS = ["earth-glide", "earth-boost", "mars-glide", "venus-glide", "titan-glide"]


@pytest.mark.parametrize("atmosphere", [0, 1], ids=ATMOSPHERE_IDS)
@pytest.mark.parametrize("rotation", ROTATIONS, ids=ROTATION_IDS)
@pytest.mark.parametrize("planet, V0, h0, gamma0, Lam, beta, t_end, eta", CASES, ids=CASE_IDS)
def test_flight_against_the_inertial_cartesian_oracle(
    planet, V0, h0, gamma0, Lam, beta, t_end, eta, rotation, atmosphere
):
    t = np.linspace(0.0, t_end, 21)
    sol = reference(planet, V0, h0, gamma0, Lam, beta, t, rotation, atmosphere, eta)
    want = planet_relative(planet, t, sol.y, DIRECTION[rotation])
    f = planet_flight(planet, V0, h0, gamma0, Lam, beta, rotation, atmosphere, eta)
    rows = []
    for tk in t:
        assert f.advance(tk / planet.t_H) is None
        rows.append(si(f, planet)[1:])
    assert_close(
        np.array(rows).T, want, f"{planet.name} rotation {rotation} atm {atmosphere}", planet.R
    )


def test_the_standard_atmosphere_and_rotation_change_the_flight_beyond_the_tolerance():
    # the oracle comparison above can fail: the settings move the Earth glide by far more than
    # TOL (rotation by 10 %, the standard atmosphere by 4 % in range: docs/fidelity.md)
    ends = {}
    for rotation in ROTATIONS:
        for atmosphere in (0, 1):
            f = planet_flight(EARTH, 6000.0, 80e3, 0.0, 0.5, 300.0, rotation, atmosphere)
            f.advance(400.0 / EARTH.t_H)
            ends[rotation, atmosphere] = si(f, EARTH)
    base = ends[0, 0]
    for key, end in ends.items():
        if key != (0, 0):
            assert abs(end[4] / base[4] - 1.0) > 1e-2, key  # ground range


# ---- the level-3 limit ----------------------------------------------------------------------

ENTRY = dict(upsilon_0=15.0, i_sp=10.0, eta=0.05, Lambda=2.0, theta_0=-0.05)  # a phugoid
MU_GROUND, MU_0 = 40.0, 1e-3


def level3_and_level4(v_o, taus):
    """The same entry at dynamics 3 and 4 (isothermal, non-rotating, started at the altitude
    of mu_0): rows of (v, theta, mu, Delta, ln m) at taus."""
    f3 = Flight(3, upsilon_o=v_o, mu_0=MU_0, mu_ground=MU_GROUND, **ENTRY)
    f4 = Flight(4, upsilon_o=v_o, zeta_0=math.log(MU_GROUND / MU_0), mu_ground=MU_GROUND, **ENTRY)
    rows = []
    for f in (f3, f4):
        out = []
        for tau in taus:
            assert f.advance(tau) is None
            out.append((f.upsilon, f.theta, f.mu, f.Delta, math.log(f.mass_ratio)))
        rows.append(np.array(out).T)
    return rows


def test_R_to_infinity_is_dynamics_3():
    # r/R = 1 + zeta/(2 v_o^2): the same entry with v_o (and so R/H = 2 v_o^2) grown by k
    # departs from dynamics 3 by O(h/R), 1/k^2: each decade of v_o divides it by 100 (5 %)
    taus = np.linspace(0.5, 22.0, 44)
    departures = []
    for k in (5.0, 50.0, 500.0):  # upsilon_o up to 9700 (its range ends at 1e4)
        (v3, th3, mu3, D3, m3), (v4, th4, mu4, D4, m4) = level3_and_level4(19.4 * k, taus)
        np.testing.assert_allclose(m4, m3, rtol=0, atol=1e-15)  # the same mass flow
        departures.append(
            max(
                np.max(np.abs(v4 / v3 - 1)),
                np.max(np.abs(th4 - th3)),
                np.max(np.abs(mu4 / mu3 - 1)),
                np.max(np.abs(D4 / D3 - 1)),
            )
        )
    assert departures[0] / departures[1] == pytest.approx(100.0, rel=0.05)
    assert departures[1] / departures[2] == pytest.approx(100.0, rel=0.05)
    # and of the order of h/R itself (zeta ~ 10 here: h/R = 5.6e-4 at k = 5)
    h_R = math.log(MU_GROUND / MU_0) / (2.0 * (19.4 * 5.0) ** 2)
    assert 0.1 * h_R < departures[0] < 100.0 * h_R


def test_small_h_over_R_departs_at_the_first_order_rates():
    # At Earth's size, over a short time the two levels part at the rate difference of the
    # first-order terms in eps = h/R (tests/model/test_spherical.py derives them): gravity 2 eps
    # sin(theta) in dv/dtau, eps (2 - v^2/v_o^2) cos(theta)/v in dtheta/dtau. Here eps =
    # 0.014: the second order (gravity (1 + eps)^-2 = 1 - 2 eps + 3 eps^2) departs by 1.5 eps
    # = 2.1 % (measured 2.0 and 2.4 %), the second order in time by 1e-3.
    v_o, tau = EARTH.upsilon_o, 1e-3
    (v3, th3, *_), (v4, th4, *_) = level3_and_level4(v_o, [tau])
    v, theta, zeta = ENTRY["upsilon_0"], ENTRY["theta_0"], math.log(MU_GROUND / MU_0)
    eps = zeta / (2.0 * v_o * v_o)
    assert (v4[0] - v3[0]) / tau == pytest.approx(2.0 * eps * math.sin(theta), rel=0.04)
    assert (th4[0] - th3[0]) / tau == pytest.approx(
        eps * (2.0 - v * v / v_o**2) * math.cos(theta) / v, rel=0.04
    )


# ---- the stops --------------------------------------------------------------------------------


def event(planet, rotation, kind, value=None):
    """The oracle's stop as a function of its inertial state: rest (planet-relative speed at
    value), ground (r = R), orbit (planet-relative speed plus the ground's speed along the
    flight, Omega r, equal to the circular speed sqrt(g R^2/r))."""
    d = DIRECTION[rotation]

    def g(t, y):
        V, _, h, _, _ = planet_relative(planet, t, y, d)
        if kind == "rest":
            return float(V) - value
        if kind == "ground":
            return float(h)
        r = planet.R + float(h)
        return float(V) + d * planet.rotation_rate * r - math.sqrt(planet.g * planet.R**2 / r)

    g.direction = {"rest": -1, "ground": -1, "orbit": +1}[kind]
    return g


STOPS = [  # kind, planet, V0, h0, gamma0, L/D, beta, eta, V_rest
    ("rest", EARTH, 6000.0, 80e3, 0.0, 0.5, 300.0, 0.0, 1000.0),  # the end condition
    ("ground", MARS, 3000.0, 40e3, -0.3, 0.2, 200.0, 0.0, None),
    ("orbit", EARTH, 7000.0, 100e3, 0.0, 1.0, 300.0, 0.5, None),  # a boost to orbit
]


@pytest.mark.parametrize("atmosphere", [0, 1], ids=ATMOSPHERE_IDS)
@pytest.mark.parametrize("rotation", ROTATIONS, ids=ROTATION_IDS)
@pytest.mark.parametrize("stop", STOPS, ids=[s[0] for s in STOPS])
def test_stops_at_the_oracles_event_time(stop, rotation, atmosphere):
    kind, planet, V0, h0, gamma0, Lam, beta, eta, V_rest = stop
    sol = reference(
        planet,
        V0,
        h0,
        gamma0,
        Lam,
        beta,
        [0.0, 5000.0],
        rotation,
        atmosphere,
        eta,
        events=[event(planet, rotation, kind, V_rest)],
    )
    ((t_ref,),) = sol.t_events
    want = planet_relative(planet, t_ref, sol.y_events[0][0], DIRECTION[rotation])
    f = planet_flight(planet, V0, h0, gamma0, Lam, beta, rotation, atmosphere, eta, V_rest=V_rest)
    assert f.advance(1e4) == kind == f.reason
    t, *got = si(f, planet)
    # the oracle locates its event on its dense output, to its integration error: measured,
    # the two agree to 2e-12 over the isothermal atmospheres and to 7e-9 over the standard
    # ones (whose density kinks at every node: the oracle's own time moves by 7e-9 between
    # rtol 1e-11 and 1e-13 on the Mars ground case)
    assert t == pytest.approx(t_ref, rel=3e-8 if atmosphere else 1e-10)
    assert_close(got, want, kind, planet.R)
    if kind == "ground":
        assert f.zeta == 0.0  # the state put exactly on the limit
    elif kind == "rest":
        assert f.upsilon == f.upsilon_rest
    else:
        r_R = sp.r_ratio(f.zeta, planet.upsilon_o)
        assert f.upsilon == sp.upsilon_circular(r_R, planet.upsilon_o, f.sphere.omega)
    # a stopped flight stays stopped, with finite outputs
    assert f.advance(2e4) == kind and f.tau == t / planet.t_H
    assert all(
        math.isfinite(x)
        for x in (f.upsilon, f.theta, f.mu, f.Delta, f.zeta, f.mass_ratio, f.load_factor)
    )


def test_orbit_is_the_circular_speed_of_the_rotating_planet():
    # Flying east the ground's own speed Omega r helps: the planet-relative orbit speed is
    # lower than without rotation, west higher, by Omega r (465 m/s on Earth at 100 km)
    v_c = {}
    for rotation in ROTATIONS:
        f = planet_flight(EARTH, 7000.0, 100e3, 0.0, 1.0, 300.0, rotation, 0, eta=0.5)
        assert f.advance(1e4) == "orbit"
        v_c[rotation] = f.upsilon * EARTH.V_H, EARTH.R + f.zeta * EARTH.H
    for rotation, sign in ((1, -1.0), (2, +1.0)):
        V, r = v_c[rotation]
        assert V == pytest.approx(
            math.sqrt(EARTH.g * EARTH.R**2 / r) + sign * EARTH.rotation_rate * r, rel=1e-12
        )
    V, r = v_c[0]
    assert V == pytest.approx(math.sqrt(EARTH.g * EARTH.R**2 / r), rel=1e-12)


def test_a_start_above_the_circular_speed_is_refused():
    # Mars at 3.4 km/s due east: V + Omega R = 3.64 km/s exceeds the circular 3.55 km/s at any
    # altitude, so the start is above orbit, as upsilon_0 >= upsilon_o is at levels 1-3
    with pytest.raises(ValueError) as e:
        planet_flight(MARS, 3400.0, 50e3, 0.0, 0.5, 300.0, rotation=1)
    assert str(e.value).startswith("upsilon_0 = ")
    for rotation in (0, 2):
        planet_flight(MARS, 3400.0, 50e3, 0.0, 0.5, 300.0, rotation=rotation)


# ---- inputs changing at every communication point ------------------------------------------------


@pytest.mark.parametrize("atmosphere", [0, 1], ids=ATMOSPHERE_IDS)
@pytest.mark.parametrize("h", [0.1, 1.0])
def test_inputs_changing_every_step_equal_the_piecewise_oracle(h, atmosphere):
    # Earth, flying east, thrusting: L/D and thrust swing +-10 % (piecewise_refs.schedule),
    # held over each communication step as an FMU holds them; the oracle restarts at every step
    # from its own end state with that step's inputs
    planet, rotation, beta, I_sp = EARTH, 1, 400.0, 300.0
    V0, h0, gamma0, Lam0, eta0 = 4000.0, 50e3, 0.02, 1.0, 0.3
    n = int(round(20.0 / h))
    inputs = schedule(n, h, Lam0, eta0)
    f = planet_flight(planet, V0, h0, gamma0, Lam0, beta, rotation, atmosphere, eta0, I_sp)
    d = DIRECTION[rotation]
    y = cartesian_start(planet, V0, h0, gamma0, d)
    dt = h * planet.t_H
    got, want = [], []
    for k, (lam, eta) in enumerate(inputs):
        f.set_inputs(eta, lam)
        assert f.advance((k + 1) * h) is None
        got.append(si(f, planet)[1:])
        rhs = cartesian_rhs(planet, lam, beta, d, eta, I_sp, density_of(planet, atmosphere))
        sol = solve_ivp(
            rhs, (k * dt, (k + 1) * dt), y, method="DOP853", rtol=REF_RTOL, atol=REF_ATOL
        )
        y = sol.y[:, -1]
        want.append(planet_relative(planet, (k + 1) * dt, y, d))
    assert_close(np.array(got).T, np.array(want).T, f"h = {h}", planet.R)
    # the inputs did change the flight: held at the start values it ends elsewhere
    held = planet_flight(planet, V0, h0, gamma0, Lam0, beta, rotation, atmosphere, eta0, I_sp)
    held.advance(n * h)
    assert abs(held.zeta / f.zeta - 1.0) > 1e-4


def test_an_unchanged_input_set_again_costs_no_restart():
    # a master that sets the same values at every point flies exactly the flight of one that
    # never sets them: the same steps (no restart), the same doubles
    flights = [planet_flight(EARTH, 6000.0, 80e3, 0.0, 0.5, 300.0, 1, 1) for _ in range(2)]
    rows = [[], []]
    for k in range(1, 400):
        for i, f in enumerate(flights):
            if i:
                f.set_inputs(0.0, 0.5)
            f.advance(k * 0.05)
            rows[i].append((f.upsilon, f.theta, f.zeta, f.Delta, f.solver.n_steps))
    assert rows[0] == rows[1]


# ---- rollback ------------------------------------------------------------------------------------


def fly_changing(f, k0, k1, h=0.1):
    out = []
    for k, (lam, eta) in enumerate(schedule(k1, h, 1.0, 0.3)[k0:], start=k0):
        f.set_inputs(eta, lam)
        reason = f.advance((k + 1) * h)
        out.append((f.tau, f.upsilon, f.theta, f.zeta, f.Delta, f.mass_ratio, f.mu, reason))
    return out


@pytest.mark.parametrize("atmosphere", [0, 1], ids=ATMOSPHERE_IDS)
def test_state_round_trip_replays_bit_identically(atmosphere):
    # through JSON, as an FMU serialises it; across the ground stop at the end
    f = planet_flight(MARS, 3000.0, 40e3, -0.15, 0.5, 200.0, 2, atmosphere, eta=0.3)
    fly_changing(f, 0, 40)
    state = json.loads(json.dumps(f.get_state()))
    first = fly_changing(f, 40, 400)
    assert first[-1][-1] == "ground"  # the replay includes the stop
    f.set_state(state)
    assert fly_changing(f, 40, 400) == first
    # a fresh flight given the state continues the same way
    g = planet_flight(MARS, 3000.0, 40e3, -0.15, 0.5, 200.0, 2, atmosphere, eta=0.3)
    g.set_state(state)
    assert fly_changing(g, 40, 400) == first


# ---- refusals ------------------------------------------------------------------------------------

BASE = dict(dynamics=4, upsilon_0=10.0, upsilon_o=19.4, i_sp=10.0, zeta_0=8.0, mu_ground=40.0)


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(zeta_0=None), "zeta_0"),
        (dict(zeta_0=-0.1), "zeta_0"),
        (dict(zeta_0=math.nan), "zeta_0"),
        (dict(zeta_0=2.0 * 19.4**2 * 1.01), "zeta_0"),
        (dict(theta_0=2.0), "theta_0"),
        (dict(upsilon_0=19.4), "upsilon_0"),
        (dict(upsilon_0=0.0), "upsilon_0"),
        (dict(upsilon_0=math.inf), "upsilon_0"),
        (dict(mu_ground=None), "sphere"),
        (dict(mu_ground=-1.0), "mu_ground"),
        (dict(mu_ground=math.inf), "mu_ground"),
        (dict(mu_ground=None, sphere="earth"), "sphere"),
        (dict(sphere=sp.Sphere.isothermal(40.0)), "mu_ground"),
        (dict(mu_ground=None, sphere=sp.Sphere.isothermal(40.0, omega=0.06)), "omega"),
        (dict(eta=-1.0), "eta"),
        (dict(Lambda=0.0), "Lambda"),
        (dict(i_sp=0.0), "i_sp"),
        (dict(upsilon_rest=10.0), "upsilon_rest"),
        (dict(rtol=1.0), "rtol"),
    ],
)
def test_dynamics4_refuses_bad_arguments_naming_them(kwargs, name):
    args = dict(BASE, **kwargs)
    with pytest.raises(ValueError) as e:
        Flight(**args)
    msg = str(e.value)
    assert msg.startswith(f"{name} = "), msg
    assert "range" in msg or "finite" in msg or "valid" in msg or "one of" in msg, msg


def test_the_circular_speed_bounds_the_start():
    # just below the circular speed at zeta_0 flies, at it is refused (r > R: below v_o)
    v_c = sp.upsilon_circular(sp.r_ratio(8.0, 19.4), 19.4, 0.0)
    assert v_c < 19.4
    Flight(**dict(BASE, upsilon_0=math.nextafter(v_c, 0.0)))
    with pytest.raises(ValueError, match=r"^upsilon_0 = .* outside the valid range \(0, "):
        Flight(**dict(BASE, upsilon_0=v_c))


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: sp.Sphere.of_planet(EARTH, 300.0, rotation=3), "rotation"),
        (lambda: sp.Sphere.of_planet(EARTH, 300.0, rotation=-1), "rotation"),
        (lambda: sp.Sphere.of_planet(EARTH, 300.0, atmosphere=2), "atmosphere"),
        (lambda: sp.Sphere.of_planet(EARTH, 0.0), "ballistic_coefficient"),
        (lambda: sp.Sphere.of_planet(EARTH, math.nan), "ballistic_coefficient"),
        (
            lambda: sp.Sphere.of_planet(
                planets.Planet("Rock", 9.0, 6e6, 1e5, 250.0, 287.0, 1.4), 300.0, atmosphere=1
            ),
            "atmosphere",
        ),
        (lambda: sp.Sphere.isothermal(0.0), "mu_ground"),
        (lambda: sp.Sphere.isothermal(1.0, omega=math.inf), "omega"),
        (lambda: sp.Sphere.standard(EARTH.standard_atmosphere(), 0.0, 1.0), "H"),
    ],
)
def test_sphere_refuses_bad_arguments_naming_them(call, name):
    with pytest.raises(ValueError) as e:
        call()
    assert str(e.value).startswith(f"{name} = "), str(e.value)


@pytest.mark.parametrize("zeta_0", [10.0, 300.0])
def test_an_engine_burning_the_vehicle_away_ends_at_rest(zeta_0):
    # d ln m/d tau = -1000: the drag per unit mass grows as m0/m (mu = mu_ref(zeta) m0/m), so,
    # as at dynamics 2 and 3, the flight ends at rest long before LN_MASS_RATIO_MIN (-700),
    # near the ground or 300 scale heights up, cleanly: finite outputs
    f = Flight(
        4, 5.0, 19.4, i_sp=1e-3, eta=1.0, Lambda=1.0, theta_0=0.3, zeta_0=zeta_0, mu_ground=40.0
    )
    assert f.advance(1.0) == "rest"
    assert -700.0 < math.log(f.mass_ratio) < -10.0
    assert all(math.isfinite(x) for x in (f.upsilon, f.theta, f.mu, f.Delta, f.zeta))
    assert f.mu * f.upsilon**2 > 1.0  # drag above the thrust of one weight at the stop


def test_no_small_angle_warning_at_dynamics_4():
    f = planet_flight(MARS, 3000.0, 40e3, -0.3, 0.2, 200.0)
    f.advance(0.5)
    assert abs(f.theta) > 0.2 and not f.theta_is_large()


# ---- the atmosphere on the hot path ------------------------------------------------------------


def probe_altitudes(a):
    """Every 10 m over the table, and each node with its neighbouring doubles."""
    if isinstance(a, atm.US1976):
        nodes = [atm.R0 * H / (atm.R0 - H) for H in atm._H_BASE] + list(atm._TZ)
        top = a.h_max
    else:
        nodes, top = list(a._z), a.h_top
    hs = list(np.arange(0.0, top, 10.0)) + [top]
    for z in nodes:
        hs += [math.nextafter(z, -math.inf), z, math.nextafter(z, math.inf)]
    return [h for h in hs if 0.0 <= h <= top]


@pytest.mark.parametrize("planet", [EARTH, MARS, VENUS, TITAN], ids=lambda p: p.name)
def test_sphere_density_is_the_standard_atmospheres(planet):
    # Sphere.mu_at evaluates what tavmodel.atmosphere does, in zeta and another order of the
    # same operations (the cubic in powers of t, a cell index): to 1e-13 of its density,
    # except within a metre of 110 km on Earth, where US 1976's density steps by 1.1e-6 and
    # zeta H may round to the other side
    a = planet.standard_atmosphere()
    k = sp.mu_scale(planet.V_H, planet.g, 300.0)
    s = sp.Sphere.of_planet(planet, 300.0, atmosphere=1)
    worst = 0.0
    for h in probe_altitudes(a):
        if planet is EARTH and abs(h - 110e3) < 1.0:
            continue
        worst = max(worst, abs(s.mu_at(h / planet.H, 0.0) / (a.density(h) * k) - 1.0))
    assert worst < 1e-13
    # mass: mu = rho mu_scale m0/m
    assert s.mu_at(1.0, math.log(0.5)) == pytest.approx(2.0 * s.mu_at(1.0, 0.0), rel=1e-15)


@pytest.mark.parametrize("planet", [EARTH, MARS, VENUS, TITAN], ids=lambda p: p.name)
def test_sphere_density_beyond_the_table(planet):
    # above the table: continued with the top's local scale height (the tabulated planets as
    # TabulatedAtmosphere continues them; US 1976 in ln rho with its slope at 1000 km), so mu
    # falls exponentially and stays positive; below the ground (trial stages only) it grows
    a = planet.standard_atmosphere()
    s = sp.Sphere.of_planet(planet, 300.0, atmosphere=1)
    top = (a.h_max if isinstance(a, atm.US1976) else a.h_top) / planet.H
    m1, m2, m3 = (s.mu_at(top + dz, 0.0) for dz in (0.0, 1.0, 2.0))
    assert m1 > m2 > m3 > 0.0
    assert m2 / m1 == pytest.approx(m3 / m2, rel=1e-12)  # exponential
    assert s.mu_at(-0.5, 0.0) > s.mu_ground > s.mu_at(0.5, 0.0)
    if not isinstance(a, atm.US1976):
        assert s.mu_at(-0.5, 0.0) == pytest.approx(
            a.density(-0.5 * planet.H) * sp.mu_scale(planet.V_H, planet.g, 300.0), rel=1e-13
        )


@pytest.mark.parametrize("planet", [EARTH, MARS, VENUS, TITAN], ids=lambda p: p.name)
def test_isothermal_sphere_is_III9(planet):
    # rho V_H^2/2 = p over the isothermal atmosphere: mu from density is (p/g)/(m/(C_D S))
    iso = sp.Sphere.of_planet(planet, 300.0, atmosphere=0)
    k = sp.mu_scale(planet.V_H, planet.g, 300.0)
    via_density = sp.Sphere.standard(planet.atmosphere(), planet.H, k)
    for zeta in (0.0, 1.0, 7.5, 30.0):
        p = planet.atmosphere().pressure(zeta * planet.H)
        assert iso.mu_at(zeta, 0.0) == pytest.approx(p / (planet.g * 300.0), rel=1e-13)
        assert via_density.mu_at(zeta, 0.0) == pytest.approx(iso.mu_at(zeta, 0.0), rel=1e-13)


def test_speed_of_sound_of_the_atmosphere_in_use():
    e = sp.Sphere.of_planet(EARTH, 300.0, atmosphere=1)
    assert e.speed_of_sound(15e3 / EARTH.H) == pytest.approx(295.07, abs=0.01)  # Table I
    assert e.speed_of_sound(2e6 / EARTH.H) == EARTH.standard_atmosphere().speed_of_sound(1e6)
    iso = sp.Sphere.of_planet(MARS, 300.0, atmosphere=0)
    assert iso.speed_of_sound(3.0) == pytest.approx(math.sqrt(1.31 * 191.8 * 210.0), rel=1e-14)


@pytest.mark.parametrize("planet", [MARS, VENUS, TITAN], ids=lambda p: p.name)
def test_the_tabulated_speed_of_sound_on_cells_is_the_atmospheres(planet):
    # Sphere.speed_of_sound finds the Hermites of Z and T by mu_at's cells (Mach at every
    # output): the same curve as TabulatedAtmosphere.speed_of_sound to rounding, below the
    # table (down to and past h_min) and above it, at the nodes and between them
    s = sp.Sphere.of_planet(planet, 300.0, atmosphere=1)
    a = planet.standard_atmosphere()
    rng = np.random.default_rng(8)
    nodes = np.array(a._z)
    hs = np.concatenate([nodes, nodes[1:] - 1e-3, rng.uniform(a.h_min, a.h_top, 3000),
                         [a.h_min - 5e3, a.h_top + 1e3, a.h_top + 1e7]])  # fmt: skip
    for h in hs:
        want = a.speed_of_sound(max(h, a.h_min))
        assert s.speed_of_sound(h / planet.H) == pytest.approx(want, rel=2e-15, abs=0), h
    for zeta in (math.nan, math.inf, 1e308):
        with pytest.raises(ValueError, match="h = "):
            s.speed_of_sound(zeta)


# ---- the C twin of the level-4 kernel ------------------------------------------------------------

C_DRIVER = Path(__file__).resolve().parents[1] / "c_host" / "level4_kernel_driver.c"


def test_the_c_kernel_of_dynamics_4_returns_the_python_kernels_doubles(tmp_path):
    # the kernel (5, 5) the native FMU flies dynamics 4 with: the same step, error norm and
    # interpolant, bit for bit (tests/native/test_native_level4.py compares whole flights)
    import shutil
    import subprocess

    from fmu_native.generate import SRC, constants_header
    from tavmodel._dop853_kernels import KERNELS
    from tavtools.build_native import CFLAGS
    from tavtools.compiler import command as compiler

    if not any(shutil.which(c) for c in ("cc", "gcc", "clang")):
        pytest.skip("no C compiler on PATH")
    (tmp_path / "tav_constants.h").write_text(constants_header())
    (tmp_path / "driver.c").write_text(C_DRIVER.read_text())
    flags = [f for f in CFLAGS if f not in ("-shared", "-fPIC", "-fvisibility=hidden")]
    exe = tmp_path / "driver"
    subprocess.run(
        compiler()
        + flags
        + [
            "-Werror",
            f"-I{SRC}",
            f"-I{tmp_path}",
            str(tmp_path / "driver.c"),
            str(SRC / "tav_checks.c"),
            "-lm",
            "-o",
            str(exe),
        ],
        check=True,
        capture_output=True,
        text=True,
    )
    out = [
        float.fromhex(x)
        for x in subprocess.run(
            [str(exe)], check=True, capture_output=True, text=True
        ).stdout.split()
    ]

    def fun(y):
        return [
            y[(i + 1) % 5] * 0.3 - 0.2 * y[i] + 0.1 * i + y[i] * y[(i + 2) % 5] * 0.01
            for i in range(5)
        ]

    step, dense = KERNELS[5, 5]
    y = [0.3, -0.5, 2.0, 0.0, -1.25]
    f = fun(y)
    y_new, err, K = step(fun, y, f, 0.37, 1e-15, 1e-12)
    F = dense(fun, y, y_new, f, fun(y_new), K, 0.37)
    assert out == [err, *y_new, *(c for row in F for c in row)]
    assert 0.0 < err < math.inf
