"""The level-5 rates (tavmodel.spherical3d) against an independent integration in inertial
Cartesian coordinates: position and velocity, the J2 gravity as the gradient of its potential,
drag against and thrust along the planet-relative velocity, lift normal to it in the plane of
the local vertical turned by the bank angle about it. Both are integrated by scipy's DOP853 at
rtol 1e-12 from the same start; the spherical state is recovered from the Cartesian one. Over
a few hundred to a thousand seconds of flight the two agree to ~1e-10; 1e-8 relative (1e-8
rad for the angles) leaves a margin of 100 while a wrong sign of any term (the smallest, J2's
northward pull or the transport term, move a 600 s flight by 1e-5 or more) fails it.

And the reduction: along the equator due east or due west, sigma = 0 and J2 = 0, the rates are
level 4's point_mass_rates (the ground angle rate is dDelta/dtau / v_o^2), to 1e-12.
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from tavmodel import planets, spherical
from tavmodel.spherical3d import J2, gravity_j2, point_mass_rates_3d

RTOL = 1e-12


def _setup(planet, rotating=True):
    body = planets.get(planet)
    vo = body.upsilon_o
    omega = abs(spherical.omega_number(body.rotation_rate, body.t_H, 1)) if rotating else 0.0
    return body, vo, omega


def _mu(zeta, mu_ground):
    return mu_ground * math.exp(-zeta)  # the isothermal atmosphere at the initial mass


def _spherical_rhs(vo, omega, j2, eta, Lambda, sigma, mu_ground):
    def f(t, y):
        v, theta, psi, zeta, lam, phi = y
        return point_mass_rates_3d(
            v, theta, psi, zeta, phi, _mu(zeta, mu_ground), eta, Lambda, sigma, vo, omega, j2, 0.0
        )[:6]

    return f


def _frame(r):
    """(up, east, north) unit vectors at the position r (rotating frame)."""
    up = r / np.linalg.norm(r)
    east = np.cross([0.0, 0.0, 1.0], up)
    east /= np.linalg.norm(east)
    north = np.cross(up, east)
    return up, east, north


def _cartesian_rhs(vo, omega, j2, eta, Lambda, sigma, mu_ground):
    """Lengths in V_H t_H = 2H, times in t_H: R = v_o^2, g0 = 1, Omega = omega."""
    R = vo * vo
    w = np.array([0.0, 0.0, omega])

    def gravity(x):
        r = np.linalg.norm(x)
        s = x[2] / r
        k = R * R  # GM in these units (g0 R^2)
        # -grad of -GM/r (1 - J2 (R/r)^2 P2(s)), P2 = (3 s^2 - 1)/2
        a = -k * x / r**3 * (1.0 - 1.5 * j2 * (R / r) ** 2 * (5.0 * s * s - 1.0))
        a[2] -= k / r**2 * 3.0 * j2 * (R / r) ** 2 * s
        return a

    def f(t, y):
        x, u = y[:3], y[3:]
        rel = u - np.cross(w, x)
        speed = np.linalg.norm(rel)
        vhat = rel / speed
        zeta = 2.0 * (np.linalg.norm(x) - R)  # h/H, lengths in 2H
        up = x / np.linalg.norm(x)
        lift_up = up - np.dot(up, vhat) * vhat
        lift_up /= np.linalg.norm(lift_up)
        right = np.cross(vhat, lift_up)
        drag = _mu(zeta, mu_ground) * speed * speed
        a = gravity(x) + (eta - drag) * vhat
        a += Lambda * drag * (math.cos(sigma) * lift_up + math.sin(sigma) * right)
        return np.concatenate([u, a])

    return f


def _to_cartesian(y, vo, omega):
    v, theta, psi, zeta, lam, phi = y
    r = vo * vo * (1.0 + zeta / (2.0 * vo * vo))
    x = r * np.array([math.cos(phi) * math.cos(lam), math.cos(phi) * math.sin(lam), math.sin(phi)])
    up, east, north = _frame(x)
    rel = v * (
        math.sin(theta) * up
        + math.cos(theta) * math.sin(psi) * east
        + math.cos(theta) * math.cos(psi) * north
    )
    return np.concatenate([x, rel + np.cross([0.0, 0.0, omega], x)])


def _to_spherical(c, t, vo, omega):
    """The planet-relative state of the inertial one at time t (the planet turned by omega t)."""
    a = -omega * t
    rot = np.array([[math.cos(a), -math.sin(a), 0.0], [math.sin(a), math.cos(a), 0.0], [0, 0, 1]])
    x_in, u_in = c[:3], c[3:]
    rel_in = u_in - np.cross([0.0, 0.0, omega], x_in)
    x, rel = rot @ x_in, rot @ rel_in
    r = np.linalg.norm(x)
    up, east, north = _frame(x)
    v = np.linalg.norm(rel)
    return np.array(
        [
            v,
            math.asin(np.dot(rel, up) / v),
            math.atan2(np.dot(rel, east), np.dot(rel, north)) % (2 * math.pi),
            2.0 * (r - vo * vo),
            math.atan2(x[1], x[0]),
            math.asin(x[2] / r),
        ]
    )


CASES = [
    # planet, latitude, heading, bank, rotating, J2, eta, Lambda, seconds
    ("Earth", 0.5, 0.3, 0.4, True, True, 0.0, 1.0, 600.0),
    ("Earth", -0.9, 2.5, -0.7, True, False, 0.2, 0.5, 500.0),
    ("Earth", 1.2, 4.0, 0.0, False, True, 0.0, 2.0, 800.0),
    ("Mars", 0.3, 5.5, 0.6, True, True, 0.0, 0.3, 600.0),
    ("Venus", -0.4, 1.0, -0.3, True, True, 0.0, 0.5, 400.0),
    ("Titan", 0.8, 3.3, 0.5, True, True, 0.0, 0.4, 1000.0),
]


@pytest.mark.parametrize("case", CASES, ids=[f"{c[0]}-{i}" for i, c in enumerate(CASES)])
def test_the_rates_are_the_inertial_cartesian_flight_s(case):
    planet, lat, head, sigma, rotating, with_j2, eta, Lambda, seconds = case
    body, vo, omega = _setup(planet, rotating)
    j2 = J2[planet] if with_j2 else 0.0
    # a start near the top of the atmosphere, below circular speed, descending gently
    v0 = 0.8 * vo
    zeta0 = 14.0  # ~120 km on Earth: drag about 0.006 g at the start
    mu_ground = 30.0
    y0 = [v0, -0.02, head, zeta0, 0.2, lat]
    tau = seconds / body.t_H
    ts = np.linspace(0.0, tau, 6)
    args = (vo, omega, j2, eta, Lambda, sigma, mu_ground)
    sph = solve_ivp(
        _spherical_rhs(*args), (0, tau), y0, method="DOP853", rtol=RTOL, atol=1e-14, t_eval=ts
    )
    car = solve_ivp(
        _cartesian_rhs(*args),
        (0, tau),
        _to_cartesian(y0, vo, omega),
        method="DOP853",
        rtol=RTOL,
        atol=1e-12,
        t_eval=ts,
    )
    assert sph.success and car.success
    for k, t in enumerate(ts):
        a = sph.y[:, k]
        b = _to_spherical(car.y[:, k], t, vo, omega)
        assert b[0] == pytest.approx(a[0], rel=1e-8), ("v", t)
        assert b[3] == pytest.approx(a[3], rel=1e-8, abs=1e-8), ("zeta", t)
        for j, name in ((1, "theta"), (2, "psi"), (5, "phi")):
            assert abs(b[j] - a[j]) < 1e-8, (name, t, a[j], b[j])
        dlam = (b[4] - a[4] + math.pi) % (2 * math.pi) - math.pi
        assert abs(dlam) < 1e-8, ("lambda", t)
    # the flight went somewhere: a turn, a descent and a move in latitude
    assert abs(sph.y[2, -1] - head) > 1e-3 and abs(sph.y[5, -1] - lat) > 1e-3


@pytest.mark.parametrize("planet", ["Earth", "Mars", "Venus", "Titan"])
@pytest.mark.parametrize("way", [1, -1])
def test_along_the_equator_the_rates_are_level_4_s(planet, way):
    body, vo, omega = _setup(planet)
    rng = np.random.default_rng(3)
    for _ in range(50):
        v, theta, zeta = rng.uniform(0.1, vo), rng.uniform(-1.2, 1.2), rng.uniform(0, 40)
        mu, eta, Lambda, dlnm = 10 ** rng.uniform(-6, 1), rng.uniform(0, 2), rng.uniform(0, 5), -0.1
        psi = math.pi / 2 if way > 0 else 3 * math.pi / 2
        r5 = point_mass_rates_3d(
            v, theta, psi, zeta, 0.0, mu, eta, Lambda, 0.0, vo, omega, 0.0, dlnm
        )
        r4 = spherical.point_mass_rates(v, theta, zeta, mu, eta, Lambda, vo, way * omega, dlnm)
        assert r5[0] == pytest.approx(r4[0], rel=1e-12, abs=1e-14)
        assert r5[1] == pytest.approx(r4[1], rel=1e-12, abs=1e-14)
        assert abs(r5[2]) < 1e-14  # no turn
        assert r5[3] == pytest.approx(r4[2], rel=1e-12, abs=1e-14)
        assert r5[4] == pytest.approx(way * r4[3] / (vo * vo), rel=1e-12)
        assert abs(r5[5]) < 1e-14 * abs(r4[3])  # stays on the equator
        assert r5[6] == dlnm


def test_j2_gravity_is_the_gradient_of_its_potential():
    """G_r and G_N by central differences of GM/r (1 - J2 (R/r)^2 P2(sin phi)) with a step of
    1e-6: rounding bounds the difference's error by about 2e-10, truncation by 1e-12."""
    j2 = J2["Earth"]

    def pot(r, phi):
        s = math.sin(phi)
        return (1.0 / r) * (1.0 - j2 * (1.0 / r) ** 2 * (3 * s * s - 1) / 2)

    for r, phi in [(1.0, 0.3), (1.05, -1.1), (1.2, 0.0), (1.01, 1.5)]:
        h = 1e-6
        g_r, g_n = gravity_j2(r, phi, j2)
        # the acceleration is +grad of this potential: inward is -dU/dr, northward dU/dphi / r
        assert g_r == pytest.approx(-(pot(r + h, phi) - pot(r - h, phi)) / (2 * h), abs=1e-9)
        assert g_n == pytest.approx((pot(r, phi + h) - pot(r, phi - h)) / (2 * h) / r, abs=1e-9)
