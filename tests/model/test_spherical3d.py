"""Dynamics 5 (tavmodel.spherical3d, Flight(dynamics=5)) against an independent integration in
inertial Cartesian coordinates: position and velocity, the J2 gravity as the gradient of its
potential, drag against and thrust along the planet-relative velocity, lift normal to it in
the plane of the local vertical turned by the bank angle about it, the mass burnt by the
thrust. scipy's DOP853 integrates it at rtol 1e-12 from the same start; the geographic state
is recovered from the Cartesian one. Flight integrates in its track frame at rtol 1e-12; over
a few hundred to a thousand seconds the two agree to ~1e-10. 1e-8 relative (1e-8 rad for the
angles) leaves a margin of 100 while a wrong sign of any term (the smallest, J2's northward
pull or the transport term, move a 600 s flight by 1e-5 or more) fails it.
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from tavmodel import planets, spherical
from tavmodel.flight import Flight

RTOL = 1e-12
MU_GROUND = 30.0


def _omega(body, rotating=True):
    return body.rotation_rate * body.t_H if rotating else 0.0  # signed: Venus turns westward


def _frame(r):
    """(up, east, north) unit vectors at the position r (planet axes)."""
    up = r / np.linalg.norm(r)
    east = np.cross([0.0, 0.0, 1.0], up)
    east /= np.linalg.norm(east)
    return up, east, np.cross(up, east)


def cartesian_rhs(vo, omega, j2, eta, Lambda, sigma, i_sp, g_ratio=1.0):
    """Lengths in V_H t_H = 2H, times in t_H: R = v_o^2, g0 = 1, Omega = omega; the state is
    inertial position, velocity and ln(m/m0)."""
    R = vo * vo
    w = np.array([0.0, 0.0, omega])
    dlnm = -g_ratio * eta / i_sp  # F = eta m g burnt at I_sp: dm/dt = -F/(g0 I_sp)

    def gravity(x):
        r = np.linalg.norm(x)
        s = x[2] / r
        k = R * R  # GM in these units (g0 R^2)
        # -grad of -GM/r (1 - J2 (R/r)^2 P2(s)), P2 = (3 s^2 - 1)/2
        a = -k * x / r**3 * (1.0 - 1.5 * j2 * (R / r) ** 2 * (5.0 * s * s - 1.0))
        a[2] -= k / r**2 * 3.0 * j2 * (R / r) ** 2 * s
        return a

    def f(t, y):
        x, u, lnm = y[:3], y[3:6], y[6]
        rel = u - np.cross(w, x)
        speed = np.linalg.norm(rel)
        vhat = rel / speed
        zeta = 2.0 * (np.linalg.norm(x) - R)  # h/H, lengths in 2H
        up = x / np.linalg.norm(x)
        lift_up = up - np.dot(up, vhat) * vhat
        lift_up /= np.linalg.norm(lift_up)
        right = np.cross(vhat, lift_up)
        drag = MU_GROUND * math.exp(-zeta - lnm) * speed * speed
        a = gravity(x) + (eta - drag) * vhat
        a += Lambda * drag * (math.cos(sigma) * lift_up + math.sin(sigma) * right)
        return np.concatenate([u, a, [dlnm]])

    return f


def to_cartesian(v, theta, heading, zeta, lon, lat, vo, omega):
    r = vo * vo * (1.0 + zeta / (2.0 * vo * vo))
    x = r * np.array([math.cos(lat) * math.cos(lon), math.cos(lat) * math.sin(lon), math.sin(lat)])
    up, east, north = _frame(x)
    ct = math.cos(theta)
    rel = v * (
        math.sin(theta) * up + ct * math.sin(heading) * east + ct * math.cos(heading) * north
    )
    return np.concatenate([x, rel + np.cross([0.0, 0.0, omega], x), [0.0]])


def to_geographic(c, t, vo, omega):
    """(v, theta, heading, zeta, longitude, latitude) of the inertial state at time t (the
    planet turned by omega t)."""
    a = -omega * t
    rot = np.array([[math.cos(a), -math.sin(a), 0.0], [math.sin(a), math.cos(a), 0.0], [0, 0, 1]])
    x_in, u_in = c[:3], c[3:6]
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


def angle_difference(a, b):
    return abs((a - b + math.pi) % (2 * math.pi) - math.pi)


def fly_both(planet, lat, lon, head, sigma, rotating, with_j2, eta, Lambda, seconds, n=6):
    """Flight(dynamics=5) and the Cartesian oracle from one start: yields (t, the flight at t,
    the oracle's geographic state at t) at n times."""
    body = planets.get(planet)
    vo, omega = body.upsilon_o, _omega(body, rotating)
    j2 = body.J2 if with_j2 else 0.0
    # a start near the top of the atmosphere, below circular speed, descending gently
    v0, theta0, zeta0, i_sp = 0.8 * vo, -0.02, 14.0, 30.0
    flight = Flight(
        5,
        upsilon_0=v0,
        upsilon_o=vo,
        i_sp=i_sp,
        eta=eta,
        Lambda=Lambda,
        theta_0=theta0,
        zeta_0=zeta0,
        sphere=spherical.Sphere.isothermal(MU_GROUND, omega),
        sigma=sigma,
        latitude_0=lat,
        longitude_0=lon,
        heading_0=head,
        j2=j2,
        rtol=RTOL,
    )
    tau = seconds / body.t_H
    ts = np.linspace(0.0, tau, n)
    car = solve_ivp(
        cartesian_rhs(vo, omega, j2, eta, Lambda, sigma, i_sp),
        (0, tau),
        to_cartesian(v0, theta0, head, zeta0, lon, lat, vo, omega),
        method="DOP853",
        rtol=RTOL,
        atol=1e-12,
        t_eval=ts,
    )
    assert car.success
    for k, t in enumerate(ts):
        assert flight.advance(t) is None
        yield t, flight, to_geographic(car.y[:, k], t, vo, omega)


def assert_same(flight, b, where):
    assert flight.upsilon == pytest.approx(b[0], rel=1e-8), ("v", where)
    assert flight.zeta == pytest.approx(b[3], rel=1e-8, abs=1e-8), ("zeta", where)
    assert abs(flight.theta - b[1]) < 1e-8, ("theta", where, flight.theta, b[1])
    assert abs(flight.latitude - b[5]) < 1e-8, ("latitude", where, flight.latitude, b[5])
    assert angle_difference(flight.heading, b[2]) < 1e-8, ("heading", where)
    assert angle_difference(flight.longitude, b[4]) < 1e-8, ("longitude", where)
    for name in ("upsilon", "theta", "heading", "latitude", "longitude", "mu", "Delta"):
        assert math.isfinite(getattr(flight, name)), name


CASES = [
    # planet, latitude, longitude, heading, bank, rotating, J2, eta, Lambda, seconds
    ("Earth", 0.5, 0.2, 0.3, 0.4, True, True, 0.0, 1.0, 600.0),
    ("Earth", -0.9, -2.0, 2.5, -0.7, True, False, 0.2, 0.5, 500.0),
    ("Earth", 1.2, 3.0, 4.0, 0.0, False, True, 0.0, 2.0, 800.0),
    ("Earth", 0.0, 0.0, math.pi / 2, 0.0, False, False, 0.0, 1.5, 600.0),
    ("Mars", 0.3, 1.0, 5.5, 0.6, True, True, 0.0, 0.3, 600.0),
    ("Mars", -1.3, 0.5, 3.0, -1.2, True, False, 0.5, 0.8, 500.0),
    ("Venus", -0.4, 4.0, 1.0, -0.3, True, True, 0.0, 0.5, 400.0),
    ("Titan", 0.8, -1.0, 3.3, 0.5, True, True, 0.0, 0.4, 1000.0),
]


@pytest.mark.parametrize("case", CASES, ids=[f"{c[0]}-{i}" for i, c in enumerate(CASES)])
def test_level_5_is_the_inertial_cartesian_flight(case):
    planet, lat, lon, head, sigma = case[:5]
    last = None
    for t, flight, b in fly_both(*case):
        assert_same(flight, b, t)
        last = flight
    # the flight went somewhere: down, along and (off the equator's east-west) across the
    # parallels, and turned when banked
    assert last.zeta < 14.0 and angle_difference(last.longitude, lon) > 1e-3
    if lat or math.sin(head) != 1.0:
        assert abs(last.latitude - lat) > 1e-3
    if sigma:
        assert angle_difference(last.heading, head) > 1e-3


def test_a_flight_across_the_pole_is_regular():
    """Over the north pole along a meridian (no rotation, no bank: J2 pulls in the meridian
    plane): the latitude peaks at pi/2 - tiny, the longitude jumps by pi, the heading turns
    from north to south, the downrange grows smoothly and the crossrange stays 0."""
    body = planets.get("Earth")
    vo = body.upsilon_o
    lats, lons, heads, downs = [], [], [], []
    for t, f, b in fly_both("Earth", 1.45, 0.3, 0.0, 0.0, False, True, 0.0, 0.3, 250.0, n=13):
        assert_same(f, b, t)
        lats.append(f.latitude)
        lons.append(f.longitude)
        heads.append(f.heading)
        downs.append(f.Delta / vo**2)  # the angle along the track
        assert abs(f.Delta_cross) < 1e-9
    assert max(lats) > math.pi / 2 - 0.02
    assert lats[-1] < max(lats)  # over the pole and down the other side
    assert angle_difference(lons[-1], 0.3 + math.pi) < 1e-9
    assert angle_difference(heads[0], 0.0) < 1e-12 and angle_difference(heads[-1], math.pi) < 1e-9
    # the angle flown is the arc from the start over the pole: (pi/2 - 1.45) + (pi/2 - lat_end)
    assert downs[-1] == pytest.approx(math.pi - 1.45 - lats[-1], rel=1e-9)
    assert all(b > a for a, b in zip(downs, downs[1:]))
