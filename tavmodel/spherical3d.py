"""Dynamics 5: point-mass flight over a rotating spherical planet in three dimensions, with
bank-angle control and the planet's J2.

The scales are level 4's (tavmodel.spherical): v = V/V_H planet-relative, tau = t/t_H, zeta =
h/H, r/R = 1 + zeta/(2 v_o^2), mu the mu-ratio (drag is mu v^2 surface weights), omega = Omega
t_H the planet's rotation about its north axis (negative for a retrograde planet).

The track frame. The flight is integrated in spherical coordinates whose equator is the initial
great circle, the one through the start along the initial heading: the longitude lam there is
the downrange angle (Delta = D/(2H) = v_o^2 lam, the distance along that circle), the latitude
phi the crossrange angle (positive to the left; the outputs' crossrange is positive to the
right), psi the heading from the frame's north (pi/2 at the start). Geographic latitude,
longitude and heading are outputs (TrackFrame.geographic). Two reasons for the frame: the
downrange is a state, not an angle that wraps, and the coordinates' singular points (their
poles) lie 90 degrees off the initial track, not at the planet's poles, so a flight across a
pole is as regular as any other. The planet's axis is a constant unit vector k in the frame.

The rates. With the local frame (up, east, north) of the track frame, the velocity direction
(sin theta, cos theta sin psi, cos theta cos psi), e_theta = (cos theta, -sin theta sin psi,
-sin theta cos psi) and e_psi = (0, cos psi, -sin psi) (horizontal, to the right), and G the
gravity and transport accelerations in surface-gravity units,

    dv/dtau              = eta - mu v^2 + G.v_hat
    v dtheta/dtau        = Lambda mu v^2 cos(sigma) + G.e_theta + 2 omega v (k_n sin psi -
                           k_e cos psi) + v^2 cos(theta) / (v_o^2 r/R)
    v cos(theta) dpsi/dtau = Lambda mu v^2 sin(sigma) + G.e_psi + 2 omega v (k_u cos theta -
                           sin theta (k_n cos psi + k_e sin psi)) + v^2 cos^2(theta) sin(psi)
                           tan(phi) / (v_o^2 r/R)
    dzeta/dtau           = 2 v sin(theta)
    dlam/dtau            = v cos(theta) sin(psi) / (v_o^2 r/R cos(phi))
    dphi/dtau            = v cos(theta) cos(psi) / (v_o^2 r/R)
    dln(m)/dtau          = the mass flow (IV.8)

(Vinh, Busemann & Culp, Hypersonic and Planetary Entry Flight Mechanics, 1980, ch. 2, with psi
from north and the rotation about any axis: the Coriolis terms are -2 omega k x v projected).
The gravity of the J2 potential GM/r (1 - J2 (R/r)^2 P2(s)), s = k.up the sine of the
geographic latitude, q = (R/r)^2, is -q (1 - 3/2 J2 q (5 s^2 - 1)) up - 3 J2 q^2 s k; the
transport Omega^2 (r - (k.r) k) is T (up - s k), T = omega^2 v_o^2 r/R. The bank angle sigma
turns the lift about the velocity: 0 lift up, > 0 to the right (a vehicle flying north turns
east). Along the equator due east or west (k = (0, 0, +-1), phi = 0, sigma = 0, J2 = 0) these
are level 4's point_mass_rates with omega signed by the direction.

Singular points, where the flight stops with a reason instead of dividing by zero: theta at
+-THETA_LIMIT (the heading of a vertical velocity is undefined: 'vertical') and phi at
+-PHI_LIMIT (89.4 degrees off the initial track: 'off_track').

Standard library only: these run on the FMU's hot path.
"""

import math
from math import asin, atan2, cos, inf, sin, sqrt
from typing import Callable, List, Optional, Tuple

from . import checks
from . import parameters as P
from .equations import dlnm_dtau_IV8
from .integrator import Event
from .spherical import ZETA_TRIAL_MIN, MuAt, Sphere, check_sphere_and_altitude

TWO_PI = 2.0 * math.pi
INFS = (inf, -inf)
#: |theta| at which a flight stops ('vertical'): within 1e-3 rad (0.06 degree) of the vertical
#: the heading's rate grows as 1/cos(theta) and is undefined at the vertical itself.
THETA_LIMIT = math.pi / 2 - 1e-3
#: |phi| (the crossrange angle) at which a flight stops ('off_track'): 89.4 degrees off the
#: initial great circle, near the track frame's poles, where dlam/dtau grows as 1/cos(phi).
PHI_LIMIT = math.pi / 2 - 1e-2
#: A trial stage may step a little past the singular points the events stop the flight at;
#: beyond these it is rejected (the rates divide by cos(theta) and cos(phi)).
THETA_TRIAL_MAX = THETA_LIMIT + 0.5e-3
PHI_TRIAL_MAX = PHI_LIMIT + 0.5e-2


def point_mass_rates_3d(
    v: float,
    theta: float,
    psi: float,
    zeta: float,
    lam: float,
    phi: float,
    mu: float,
    eta: float,
    lift_up: float,
    lift_right: float,
    upsilon_o: float,
    omega: float,
    kx: float,
    ky: float,
    kz: float,
    j2: float,
    dlnm: float,
) -> List[float]:
    """The level-5 rates [dv, dtheta, dpsi, dzeta, dlam, dphi, dln m]/dtau of the module's
    equations in the track frame.

    Parameters
    ----------
    v, theta, psi : float
        upsilon-number [-], flight-path angle [rad], heading from the frame's north [rad].
    zeta, lam, phi : float
        Altitude h/H [-], the frame's longitude and latitude [rad] (downrange and crossrange
        angles).
    mu : float
        The mu-ratio there [-].
    eta : float
        Thrust-to-weight F/(m g) [-].
    lift_up, lift_right : float
        Lambda cos(sigma) and Lambda sin(sigma) [-]: the lift over the drag, up in the plane of
        the local vertical and to the right of the velocity (sigma the bank angle).
    upsilon_o : float
        Orbital upsilon-number [-].
    omega : float
        Omega t_H [-], the planet's rotation about its north axis k.
    kx, ky, kz : float
        The north axis k, a unit vector, in the frame's Cartesian axes (TrackFrame.axis).
    j2 : float
        The planet's J2 [-] (0: inverse-square gravity).
    dlnm : float
        The mass flow dln(m)/dtau [-] (IV.8).
    """
    vo2 = upsilon_o * upsilon_o
    r_R = 1.0 + zeta / (2.0 * vo2)
    q = 1.0 / (r_R * r_R)
    st = sin(theta)
    ct = cos(theta)
    sp = sin(psi)
    cp = cos(psi)
    sf = sin(phi)
    cf = cos(phi)
    sl = sin(lam)
    cl = cos(lam)
    kxy = kx * cl + ky * sl
    k_u = cf * kxy + kz * sf
    k_e = ky * cl - kx * sl
    k_n = kz * cf - sf * kxy
    transport = omega * omega * vo2 * r_R
    # gravity and transport: a radial part and a part along k
    g_k = -k_u * (3.0 * j2 * q * q + transport)
    g_u = -q * (1.0 - 1.5 * j2 * q * (5.0 * k_u * k_u - 1.0)) + transport + g_k * k_u
    g_e = g_k * k_e
    g_n = g_k * k_n
    g_h = g_e * sp + g_n * cp
    drag = mu * v * v
    coriolis = 2.0 * omega * v
    curvature = v / (vo2 * r_R)
    return [
        eta - drag + g_u * st + g_h * ct,
        (
            lift_up * drag
            + g_u * ct
            - g_h * st
            + coriolis * (k_n * sp - k_e * cp)
            + curvature * v * ct
        )
        / v,
        (
            lift_right * drag
            + g_e * cp
            - g_n * sp
            + coriolis * (k_u * ct - st * (k_n * cp + k_e * sp))
        )
        / (v * ct)
        + curvature * ct * sp * sf / cf,
        2.0 * v * st,
        curvature * ct * sp / cf,
        curvature * ct * cp,
        dlnm,
    ]


def upsilon_circular_3d(
    zeta: float,
    lam: float,
    phi: float,
    psi: float,
    upsilon_o: float,
    omega: float,
    kx: float,
    ky: float,
    kz: float,
) -> float:
    """The planet-relative speed [-] at which a flight at (zeta, lam, phi) heading psi is at
    circular speed: the inertial speed along the heading, v plus the surface's own speed
    omega v_o^2 r/R (k x up).h along it, equals v_o/sqrt(r/R). Due east or west on the
    equator it is level 4's upsilon_circular with omega signed by the direction."""
    vo2 = upsilon_o * upsilon_o
    r_R = 1.0 + zeta / (2.0 * vo2)
    sf = sin(phi)
    cf = cos(phi)
    sl = sin(lam)
    cl = cos(lam)
    k_e = ky * cl - kx * sl
    k_n = kz * cf - sf * (kx * cl + ky * sl)
    return upsilon_o / sqrt(r_R) - omega * vo2 * r_R * (k_n * sin(psi) - k_e * cos(psi))


class TrackFrame:
    """The track frame of a flight that starts at geographic latitude_0, longitude_0 [rad]
    heading heading_0 [rad, clockwise from north]: x through the start, y along the initial
    heading, z = x cross y (the pole of the initial great circle, to the left of the track).

    At a pole, heading_0 is measured from the direction that is north along the meridian
    longitude_0 just before it."""

    __slots__ = ("latitude_0", "longitude_0", "heading_0", "axes", "axis")

    def __init__(self, latitude_0: float, longitude_0: float, heading_0: float) -> None:
        self.latitude_0, self.longitude_0, self.heading_0 = latitude_0, longitude_0, heading_0
        sf, cf = sin(latitude_0), cos(latitude_0)
        sl, cl = sin(longitude_0), cos(longitude_0)
        sh, ch = sin(heading_0), cos(heading_0)
        up = (cf * cl, cf * sl, sf)
        east = (-sl, cl, 0.0)
        north = (-sf * cl, -sf * sl, cf)
        y = tuple(ch * n + sh * e for n, e in zip(north, east))
        # up x north = -east, up x east = north
        z = tuple(sh * n - ch * e for n, e in zip(north, east))
        #: the frame's axes x, y, z in the planet's axes (x at longitude 0, z north)
        self.axes = (up, y, z)
        #: the planet's north axis k in the frame's axes: (sin lat0, cos head0 cos lat0,
        #: sin head0 cos lat0)
        self.axis = (sf, ch * cf, sh * cf)

    def geographic(self, lam: float, phi: float, psi: float) -> Tuple[float, float, float]:
        """(latitude [-pi/2, pi/2], longitude (-pi, pi], heading [0, 2 pi)) [rad] of the frame's
        longitude lam, latitude phi and heading psi. At a geographic pole the heading is
        atan2(0, 0) = 0."""
        sl, cl, sf, cf = sin(lam), cos(lam), sin(phi), cos(phi)
        r = (cf * cl, cf * sl, sf)  # the position in the frame's axes
        x, y, z = self.axes
        px = r[0] * x[0] + r[1] * y[0] + r[2] * z[0]
        py = r[0] * x[1] + r[1] * y[1] + r[2] * z[1]
        pz = r[0] * x[2] + r[1] * y[2] + r[2] * z[2]
        kx, ky, kz = self.axis
        sp, cp = sin(psi), cos(psi)
        # the horizontal direction of flight: sin psi east + cos psi north of the frame
        h = (-sp * sl - cp * sf * cl, sp * cl - cp * sf * sl, cp * cf)
        # heading = atan2(h.(k x r), h.k): north is k minus its radial part, east k x r
        kr = (ky * r[2] - kz * r[1], kz * r[0] - kx * r[2], kx * r[1] - ky * r[0])
        heading = atan2(
            h[0] * kr[0] + h[1] * kr[1] + h[2] * kr[2], h[0] * kx + h[1] * ky + h[2] * kz
        )
        if heading < 0.0:
            heading += TWO_PI
            if heading == TWO_PI:  # -tiny + 2 pi rounds up
                heading = 0.0
        return asin(max(-1.0, min(1.0, pz))), atan2(py, px), heading


def flight_rhs_3d(
    mu_at: MuAt,
    upsilon_o: float,
    omega: float,
    axis: Tuple[float, float, float],
    j2: float,
    i_sp: float,
    g_ratio: float,
) -> Tuple[Callable[[List[float]], List[float]], Callable[[float, float, float], None]]:
    """(f, set_inputs): the level-5 right-hand side f(y), y = (v, theta, psi, zeta, lam, phi,
    ln m), and the setter of the inputs (eta, Lambda, sigma) it holds in its closure's cells
    (as spherical.flight_rhs). f returns infinities for a trial stage it cannot evaluate (the
    solver then shrinks the step). axis is TrackFrame.axis; the rest as point_mass_rates_3d
    and spherical.flight_rhs."""
    eta = lift_up = lift_right = dlnm = None
    inf7 = [inf] * 7
    rates = point_mass_rates_3d
    kx, ky, kz = axis
    theta_max, phi_max = THETA_TRIAL_MAX, PHI_TRIAL_MAX
    zeta_min = ZETA_TRIAL_MIN

    def set_inputs(eta_new, Lambda_new, sigma_new):
        nonlocal eta, lift_up, lift_right, dlnm
        eta = eta_new
        lift_up = Lambda_new * cos(sigma_new)  # cos(0) = 1 exactly: level 4's lift at sigma = 0
        lift_right = Lambda_new * sin(sigma_new)
        dlnm = dlnm_dtau_IV8(eta, i_sp, g_ratio)

    def f(y):
        v, theta, psi, zeta, lam, phi, lnm = y
        # a trial stage far outside (below the floor, NaN, infinite; through the vertical or
        # the frame's pole, where the rates divide by zero): reject
        if (
            v == 0.0
            or not zeta_min <= zeta < inf
            or not -theta_max < theta < theta_max
            or not -phi_max < phi < phi_max
        ):
            return inf7
        mu = mu_at(zeta, lnm)
        if mu == inf:
            return inf7
        try:
            return rates(
                v, theta, psi, zeta, lam, phi, mu, eta, lift_up, lift_right, upsilon_o,
                omega, kx, ky, kz, j2, dlnm,
            )  # fmt: skip
        except ValueError:  # sin/cos of an infinite angle in a trial stage: reject
            return inf7

    return f, set_inputs


def flight_events_3d(
    upsilon_o: float, upsilon_rest: float, omega: float, axis: Tuple[float, float, float]
) -> List[Event]:
    """The stops of a level-5 flight: orbit (v rises to upsilon_circular_3d), rest (v falls to
    upsilon_rest), ground (zeta falls to 0), vertical (|theta| rises to THETA_LIMIT) and
    off_track (|phi| rises to PHI_LIMIT), in that order."""
    kx, ky, kz = axis

    def orbit(y):
        # below the centre, or an angle that has no sine (a stage the solver rejects anyway;
        # an importer's Model Exchange state there is refused before the events are asked)
        if not 1.0 + y[3] / (2.0 * upsilon_o * upsilon_o) > 0.0 or y[2] in INFS or y[4] in INFS:
            return -inf
        return y[0] - upsilon_circular_3d(y[3], y[4], y[5], y[2], upsilon_o, omega, kx, ky, kz)

    return [
        Event("orbit", orbit, +1),
        Event("rest", lambda y: y[0] - upsilon_rest, -1),
        Event("ground", lambda y: -y[3], +1),
        Event("vertical", lambda y: abs(y[1]) - THETA_LIMIT, +1),
        Event("off_track", lambda y: abs(y[5]) - PHI_LIMIT, +1),
    ]


def check_start_3d(
    sphere: Sphere,
    upsilon_o: float,
    upsilon_0: float,
    theta_0: float,
    zeta_0: Optional[float],
    latitude_0: float,
    longitude_0: float,
    heading_0: float,
    j2: float,
) -> None:
    """Refuse a level-5 start outside the valid ranges (ValueError naming the argument, its
    value and the range): zeta_0 in [0, 2 v_o^2], theta_0 in (-THETA_LIMIT, THETA_LIMIT),
    latitude_0 in [-pi/2, pi/2], longitude_0 in [-2 pi, 2 pi], heading_0 in [0, 2 pi), j2 in
    [-0.1, 0.1], |omega| below 1/v_o, upsilon_0 in (0, the circular speed there); sphere must
    be a tavmodel.spherical.Sphere (its omega the rotation about the north axis)."""
    check_sphere_and_altitude(sphere, upsilon_o, zeta_0, 5)
    omega = sphere.omega
    checks.in_range(
        "theta_0", theta_0, -THETA_LIMIT, THETA_LIMIT, low_open=True, high_open=True, unit=" rad"
    )
    P.latitude_0.check(latitude_0)
    P.longitude_0.check(longitude_0)
    P.heading_0.check(heading_0)
    checks.in_range("j2", j2, -0.1, 0.1)
    checks.in_range(
        "omega", omega, -1.0 / upsilon_o, 1.0 / upsilon_o, low_open=True, high_open=True
    )
    kx, ky, kz = TrackFrame(latitude_0, longitude_0, heading_0).axis
    v_c = upsilon_circular_3d(zeta_0, 0.0, 0.0, math.pi / 2, upsilon_o, omega, kx, ky, kz)
    checks.in_range("upsilon_0", upsilon_0, 0.0, v_c, low_open=True, high_open=True)


__all__ = [
    "PHI_LIMIT",
    "THETA_LIMIT",
    "TrackFrame",
    "check_start_3d",
    "flight_events_3d",
    "flight_rhs_3d",
    "point_mass_rates_3d",
    "upsilon_circular_3d",
]
