"""Flight(dynamics=5) and PlanetFlight at dynamics 5, beyond the Cartesian oracle of
test_spherical3d.py: the reduction to level 4, the bank angle's turn, the singular points'
stops, the refusals and the state replay."""

import math

import pytest

from tavmodel import planets, spherical, spherical3d
from tavmodel.flight import Flight
from tavmodel.planet_flight import PlanetFlight

EARTH = planets.EARTH
VO = EARTH.upsilon_o


def _pair(way, atmosphere):
    """The level-4 and the level-5 flight of one Earth entry along the equator, due east
    (way 1) or due west (way 2), on the rotating planet."""
    kw = dict(V_0=7000.0, h_0=90e3, theta_0=-0.02, Lambda=0.8, rotation=way, atmosphere=atmosphere)
    f4 = PlanetFlight("Earth", dynamics=4, **kw)
    kw["rotation"] = 1  # at dynamics 5 the heading sets the direction
    f5 = PlanetFlight("Earth", dynamics=5, heading_0=math.pi / 2 * (1 if way == 1 else 3), **kw)
    return f4, f5


@pytest.mark.parametrize("atmosphere", [0, 1])
@pytest.mark.parametrize("way", [1, 2])
def test_along_the_equator_level_5_is_level_4(way, atmosphere):
    """Due east or west on the equator, unbanked, inverse-square gravity: the same flight to
    1e-10 (the two integrate 7 and 5 states at rtol 1e-12, so their steps differ)."""
    f4, f5 = _pair(way, atmosphere)
    for t in [100.0, 400.0, 800.0, 1200.0, 5000.0]:
        r4, r5 = f4.advance(t), f5.advance(t)
        assert r4 == r5
        for name in ("V", "theta", "h", "D", "q", "Mach", "mass_ratio"):
            a, b = getattr(f4, name), getattr(f5, name)
            assert b == pytest.approx(a, rel=1e-10, abs=1e-10 * max(1.0, abs(a))), (name, t)
        assert f5.t == pytest.approx(f4.t, rel=1e-10)
        assert abs(f5.latitude) < 1e-12 and abs(f5.crossrange) < 1e-6  # m
        lon = (1 if way == 1 else -1) * f4.D / EARTH.R
        assert abs((f5.longitude - lon + math.pi) % (2 * math.pi) - math.pi) < 1e-10
        assert f5.heading == pytest.approx(math.pi / 2 * (1 if way == 1 else 3), abs=1e-12)
    assert f4.reason == "ground"


def _level5(**kw):
    args = dict(
        upsilon_0=0.8 * VO,
        upsilon_o=VO,
        i_sp=30.0,
        Lambda=1.0,
        theta_0=-0.02,
        zeta_0=12.0,
        sphere=spherical.Sphere.isothermal(30.0),
        rtol=1e-12,
    )
    args.update(kw)
    return Flight(5, **args)


@pytest.mark.parametrize("sigma", [0.3, -0.8, 2.0])
def test_a_bank_turns_the_heading_at_its_small_angle_rate(sigma):
    """On a non-rotating planet without J2, along the equator due east, the heading's rate is
    Lambda mu v sin(sigma)/cos(theta) alone (every other term of dpsi/dtau vanishes there):
    over a short arc the heading moves by that rate times the time, to first order. At tau =
    1e-4 the second-order part is below 1e-4 of the first."""
    f = _level5(sigma=sigma)
    rate = f.Lambda * f.mu * f.upsilon * math.sin(sigma) / math.cos(f.theta)
    tau = 1e-4
    f.advance(tau)
    turned = (f.heading - math.pi / 2 + math.pi) % (2 * math.pi) - math.pi
    assert turned == pytest.approx(rate * tau, rel=1e-4)
    # to the right for sigma > 0: flying east, a right turn heads south, the crossrange > 0
    assert math.copysign(1.0, turned) == math.copysign(1.0, sigma)


def test_a_bank_reversal_reverses_the_crossrange_growth():
    """Banked right the crossrange grows; reversed (sigma -> -sigma) the heading swings back
    and the crossrange, still positive, starts to shrink."""
    f = _level5(sigma=0.6, Lambda=1.5)
    x = []
    for tau in (5.0, 8.0, 11.0):
        f.advance(tau)
        x.append(f.Delta_cross)
    assert 0 < x[0] < x[1] < x[2]
    f.set_inputs(f.eta, f.Lambda, -0.6)
    assert f.sigma == -0.6
    later = []
    for tau in (20.0, 22.0, 24.0):
        assert f.advance(tau) is None
        later.append(f.Delta_cross)
    assert later[0] > later[1] > later[2]


def test_the_vertical_is_a_clean_stop():
    """A hard pull-up in dense air climbs to the vertical, where the heading is undefined:
    the flight stops there ('vertical') with theta on the limit and finite outputs."""
    f = _level5(Lambda=5.0, zeta_0=3.0, theta_0=0.3, upsilon_0=0.5 * VO)
    assert f.advance(50.0) == "vertical"
    assert f.theta == spherical3d.THETA_LIMIT
    for name in ("upsilon", "heading", "latitude", "longitude", "mu", "Delta", "Delta_cross"):
        assert math.isfinite(getattr(f, name)), name
    assert f.advance(60.0) == "vertical" and f.tau < 1.0


def test_89_degrees_off_the_initial_track_is_a_clean_stop():
    """A long banked glide on a small planet curves round to the track frame's pole: the
    flight stops there ('off_track') with finite outputs; the crossrange is then 89.4 degrees
    of arc, to the right for a right bank."""
    vo = 3.0
    f = Flight(
        5,
        upsilon_0=2.0,
        upsilon_o=vo,
        i_sp=1e6,
        Lambda=100.0,
        zeta_0=4.0,
        sphere=spherical.Sphere.isothermal(0.05),
        sigma=0.4,
        rtol=1e-10,
    )
    assert f.advance(2000.0) == "off_track"
    assert f.Delta_cross == pytest.approx(vo * vo * spherical3d.PHI_LIMIT, rel=1e-15)
    for name in ("upsilon", "theta", "heading", "latitude", "longitude", "mu", "Delta"):
        assert math.isfinite(getattr(f, name)), name


def test_orbit_stops_at_the_circular_speed_along_the_heading():
    """Boosting north from the equator of the rotating Earth, the orbit stop comes at the
    planet-relative speed at which the inertial speed along the heading is circular: with
    the surface moving east, across a northward heading, that is v_o/sqrt(r/R) at first."""
    omega = EARTH.rotation_rate * EARTH.t_H
    f = _level5(
        eta=3.0,
        Lambda=0.01,
        theta_0=0.0,
        zeta_0=40.0,
        upsilon_0=0.9 * VO,
        heading_0=0.0,
        sphere=spherical.Sphere.isothermal(30.0, omega),
    )
    assert f.advance(10.0) == "orbit"
    r_R = 1.0 + f.zeta / (2.0 * VO * VO)
    # the heading has turned a little from north (Coriolis), so the surface speed along it
    # is small: the stop is within 1e-3 of v_o/sqrt(r/R)
    assert f.upsilon == pytest.approx(VO / math.sqrt(r_R), rel=1e-3)
    k = f.frame.axis
    y = f.y
    assert f.upsilon == spherical3d.upsilon_circular_3d(y[3], y[4], y[5], y[2], VO, omega, *k)


def test_a_restored_state_replays_bit_for_bit():
    f = _level5(sigma=0.4, latitude_0=0.7, heading_0=5.0, j2=EARTH.J2)
    f.advance(3.0)
    state = f.get_state()
    rows = []
    for tau in (4.0, 5.0):
        f.advance(tau)
        rows.append((f.upsilon, f.theta, f.heading, f.latitude, f.longitude, f.Delta_cross))
    f.set_inputs(0.0, 1.0, -0.4)
    f.advance(8.0)
    g = _level5(sigma=0.4, latitude_0=0.7, heading_0=5.0, j2=EARTH.J2)
    g.set_state(state)
    for tau, row in zip((4.0, 5.0), rows):
        g.advance(tau)
        assert (g.upsilon, g.theta, g.heading, g.latitude, g.longitude, g.Delta_cross) == row


@pytest.mark.parametrize(
    "kw, words",
    [
        (dict(latitude_0=1.6), "latitude_0 = 1.6 is outside the valid range [-1.5708, 1.5708] rad"),
        (
            dict(heading_0=2 * math.pi),
            "heading_0 = 6.283185307179586 is outside the valid range [0, 6.28319) rad",
        ),
        (dict(heading_0=-0.1), "heading_0 = -0.1 is outside"),
        (
            dict(longitude_0=7.0),
            "longitude_0 = 7.0 is outside the valid range [-6.28319, 6.28319] rad",
        ),
        (dict(gravity=2), "gravity = 2 is not one of [0, 1]"),
        (dict(sigma=math.inf), "sigma = inf is not a finite number"),
        (dict(sigma=math.nan), "sigma = nan is not a finite number"),
        (dict(rotation=2), "rotation = 2 is not valid at dynamics 5"),
        (
            dict(theta_0=math.pi / 2),
            "theta_0 = 1.5707963267948966 is outside the valid range (-1.5698, 1.5698) rad",
        ),
        (dict(V_0=8500.0), "V_0 = 8500.0 m/s is outside the valid range (0, 7"),
        (dict(dynamics=4, latitude_0=0.5), "latitude_0 = 0.5 is valid only at dynamics 5"),
        (dict(dynamics=4, gravity=1), "gravity = 1 is valid only at dynamics 5"),
        (dict(dynamics=3, sigma=0.1), "sigma = 0.1 is valid only at dynamics 5"),
    ],
)
def test_bad_settings_are_refused_naming_the_value_and_range(kw, words):
    args = dict(dynamics=5, V_0=7000.0, h_0=80e3, theta_0=-0.01)
    args.update(kw)
    with pytest.raises(ValueError) as e:
        PlanetFlight("Earth", **args)
    assert words in str(e.value)


def test_a_bad_bank_input_leaves_the_flight_unchanged():
    f = PlanetFlight("Mars", dynamics=5, V_0=3000.0, h_0=60e3, sigma=0.2)
    f.advance(10.0)
    before = f.get_state()
    for bad in (math.nan, math.inf, -math.inf):
        with pytest.raises(ValueError, match="sigma = .* is not a finite number"):
            f.set_inputs(0.0, 1.0, bad)
        assert f.get_state() == before and f.sigma == 0.2
    g = PlanetFlight("Mars", dynamics=4, V_0=3000.0, h_0=60e3)
    with pytest.raises(ValueError, match="sigma = 0.2 is valid only at dynamics 5"):
        g.set_inputs(0.0, 1.0, 0.2)


@pytest.mark.parametrize("planet", ["Earth", "Venus"])
def test_the_flight_mirrored_in_the_equator_is_the_mirror_flight(planet):
    """The rotating planet with J2 is symmetric under the reflection in its equatorial plane
    (the rotation, an axial vector along the axis, is unchanged by it), which swaps left and
    right: (latitude, heading, sigma) -> (-latitude, pi - heading, -sigma) flies the mirror
    flight, latitude and crossrange negated, heading pi - heading, the rest the same (to
    1e-8: the two take different steps at rtol 1e-12, and a 1000 s entry decelerating from
    6.5 to 1.3 km/s amplifies the difference to ~1e-9)."""
    kw = dict(dynamics=5, V_0=6500.0, h_0=100e3, theta_0=-0.01, Lambda=0.7, rotation=1)
    kw.update(gravity=1, atmosphere=1)
    a = PlanetFlight(planet, latitude_0=0.6, heading_0=0.4, sigma=0.5, **kw)
    b = PlanetFlight(planet, latitude_0=-0.6, heading_0=math.pi - 0.4, sigma=-0.5, **kw)
    for t in (200.0, 600.0, 1000.0):
        assert a.advance(t) == b.advance(t)
        for name in ("V", "theta", "h", "D", "longitude"):
            assert getattr(b, name) == pytest.approx(getattr(a, name), rel=1e-8), name
        assert b.latitude == pytest.approx(-a.latitude, rel=1e-8)
        assert b.crossrange == pytest.approx(-a.crossrange, rel=1e-8)
        mirrored = (math.pi - a.heading) % (2 * math.pi)
        assert abs((b.heading - mirrored + math.pi) % (2 * math.pi) - math.pi) < 1e-8
    assert abs(a.latitude - 0.6) > 0.05 and abs(a.crossrange) > 1e4  # it went somewhere


@pytest.mark.parametrize(
    "planet, h_0, lat, head, sigma",
    [
        ("Earth", 80e3, 0.5, 1.0, 0.6),
        ("Mars", 60e3, -1.2, 5.0, -0.9),
        ("Titan", 400e3, 1.4, 0.2, 0.3),
    ],
)
def test_the_crossrange_and_downrange_are_the_spherical_trigonometry_of_the_track(
    planet, h_0, lat, head, sigma
):
    """The outputs' geometry against the navigator's formulas on the sphere, from the start and
    the reported latitude and longitude alone: the cross-track distance asin(sin d sin(b -
    heading_0)) R (d the angle from the start, b the initial bearing to the point) is the
    crossrange, and acos(cos d / cos(crossrange/R)) R the downrange D (below half a turn).
    Both to 1e-9 R: the formulas and the track frame round differently."""
    body = planets.get(planet)
    f = PlanetFlight(
        planet, dynamics=5, V_0=0.85 * body.upsilon_o * body.V_H, h_0=h_0, theta_0=0.0,
        Lambda=1.0, sigma=sigma, latitude_0=lat, heading_0=head, longitude_0=0.4, rotation=1,
        gravity=1,
    )  # fmt: skip
    lat0, lon0, R = lat, 0.4, body.R
    checked = 0
    for t in range(20, 2000, 20):
        if f.advance(float(t)) is not None:
            break
        la, dlon = f.latitude, f.longitude - lon0
        d = math.acos(
            max(
                -1.0,
                min(
                    1.0,
                    math.sin(lat0) * math.sin(la) + math.cos(lat0) * math.cos(la) * math.cos(dlon),
                ),
            )
        )
        b = math.atan2(
            math.sin(dlon) * math.cos(la),
            math.cos(lat0) * math.sin(la) - math.sin(lat0) * math.cos(la) * math.cos(dlon),
        )
        xt = math.asin(math.sin(d) * math.sin(b - head))
        assert f.crossrange == pytest.approx(xt * R, abs=1e-9 * R), t
        if d < 3.0:
            at = math.acos(max(-1.0, min(1.0, math.cos(d) / math.cos(xt))))
            assert f.D == pytest.approx(at * R, abs=1e-9 * R), t
        checked += 1
    assert checked > 5 and abs(f.crossrange) > 1e4  # banked: off the great circle


# -- what latitude, heading and J2 cost (docs/fidelity.md, "Latitude, heading and J2") ---------

GLIDES = {  # the glides of tav fidelity's examples, in the standard atmosphere, to 1 km/s
    "Earth": dict(V_0=6000.0, h_0=80e3),
    "Mars": dict(V_0=3200.0, h_0=50e3),
}
#: (latitude_0, heading_0) of the off-equator starts
STARTS = [(0.5, math.pi / 2), (1.0, math.pi / 2), (0.5, math.pi / 4), (-0.7, 2.5), (0.3, 4.0)]
STARTS += [(1.3, 1.0), (0.0, 0.0), (0.8, 0.0)]


def _glide_time(planet, **kw):
    f = PlanetFlight(
        planet, dynamics=5, theta_0=0.0, ballistic_coefficient=300.0, V_rest=1000.0,
        Lambda=0.5, atmosphere=1, **GLIDES[planet], **kw,
    )  # fmt: skip
    assert f.advance(3000.0) == "rest"
    return f.t


@pytest.mark.parametrize("planet, tolerance", [("Earth", 0.7), ("Mars", 5.5)])
def test_the_rotation_costs_the_eastward_share_of_the_due_east_or_west_cost(planet, tolerance):
    """The rule of thumb: off the equator, the rotation changes the glide's time by x times the
    due-east change (x > 0) or |x| times the due-west one (x < 0), x = cos(latitude)
    sin(heading) the share of the planet's turn along the flight; measured within 0.7 points
    (percent of the time) on Earth and 5.5 on Mars (whose due-east change, +39 %, is far from
    linear), and a flight due north or south at low latitude still gains the transport term
    (+0.5 % Earth, +1 % Mars): within the same tolerances."""
    still = _glide_time(planet, rotation=0)
    east = _glide_time(planet, rotation=1) / still - 1
    west = _glide_time(planet, rotation=1, heading_0=3 * math.pi / 2) / still - 1
    assert east > 0.1 and west < -0.07  # the rotation matters on both glides
    for lat, head in STARTS:
        x = math.cos(lat) * math.sin(head)
        rule = x * east if x > 0 else -x * west
        got = _glide_time(planet, rotation=1, latitude_0=lat, heading_0=head) / still - 1
        assert abs(100 * (got - rule)) < tolerance, (lat, head, got, rule)


@pytest.mark.parametrize("planet", ["Earth", "Mars"])
def test_j2_costs_its_change_of_the_surface_gravity_amplified_near_orbit(planet):
    """The rule of thumb: J2 changes the surface gravity at latitude phi by 1.5 J2 (1 - 3
    sin^2 phi) (stronger at the equator, weaker toward the poles), and the glide's time by
    about -k times that, k between 1 and 1/(1 - V_0^2/(g R)) (the weight net of the centrifugal
    relief, at the start): measured k = 1.3-1.4 on Earth (bound 2.4), 2.0-2.2 on Mars (bound
    5.3), on flights due east from the equator to 69 degrees."""
    body = planets.get(planet)
    bound = 1.0 / (1.0 - GLIDES[planet]["V_0"] ** 2 / (body.g * body.R))
    for lat in (0.0, 0.3, 1.0, 1.2):
        dg = 1.5 * body.J2 * (1.0 - 3.0 * math.sin(lat) ** 2)
        if abs(dg) < 0.3 * 1.5 * body.J2:
            continue  # near sin^2 = 1/3 the change is the latitude drift's, not the rule's
        a = _glide_time(planet, latitude_0=lat)
        b = _glide_time(planet, latitude_0=lat, gravity=1)
        k = -(b / a - 1) / dg
        assert 1.0 < k < bound, (lat, k, bound)
