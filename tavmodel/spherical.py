"""Dynamics 4: planar point-mass flight over a spherical, optionally rotating planet.

The same non-dimensional scales as the other levels (one planet's isothermal reference: H,
V_H = sqrt(2 g H), t_H = V_H/g, g the surface gravity), so that curves of every level compare:
    upsilon v = V/V_H (V planet-relative), tau = t/t_H, Delta = D/(2H) (D ground range along the
    surface), zeta = h/H (altitude in reference scale heights), theta the planet-relative
    flight-path angle, mu = (rho V_H^2/2)/(g m/(C_D S)), so that drag is mu v^2 surface weights
    whatever the atmosphere (with the isothermal one rho V_H^2/2 = p and mu is III.9's).
Geometry enters through r/R = 1 + zeta/(2 v_o^2) (H/R = 1/(2 v_o^2)); rotation through the
non-dimensional rate omega = Omega t_H, signed: > 0 when the flight goes the way the planet turns
(due east on a prograde planet), < 0 against it (due west; due east on Venus).

Equations (docs/fidelity.md derives them from the rotating-frame acceleration): for an
equatorial flight in the planet's frame, the Coriolis acceleration -2 Omega x V is normal to V,
2 Omega V, and the transport (centripetal) acceleration Omega^2 r is radial:
    dv/dtau       = eta - mu v^2 - (g/g0 - omega^2 v_o^2 r/R) sin(theta)
    v dtheta/dtau = Lambda mu v^2 - (g/g0 - v^2/(v_o^2 r/R) - omega^2 v_o^2 r/R) cos(theta)
                    + 2 omega v
    dzeta/dtau    = 2 v sin(theta)
    dDelta/dtau   = v cos(theta) / (r/R)
    dln(m)/dtau   = -(g0/G0) eta / i_sp                       [IV.8, unchanged]
with g/g0 = (R/r)^2. With r/R -> 1 and omega = 0 these are IV.4, IV.5 (centrifugal relief) and
dDelta/dtau = v cos(theta) exactly, and d ln(mu)/dtau = -dzeta/dtau - dln(m)/dtau is IV.9.
They are one function, point_mass_rates: the flight's right-hand side calls it once per
evaluation (two calls instead of six keep a level-4 step as cheap as a level-3 one).

Flight(dynamics=4) (tavmodel.flight) runs on what this module builds: the planet as a Sphere
(rotation and atmosphere, with a cheap mu(zeta, ln m) for the hot path), the right-hand side
with its input setter, the events (orbit at the circular speed, rest, ground at zeta = 0) and
the start checks. Standard library only: these run on the FMU's hot path.
"""

import math
from bisect import bisect_right
from math import cos, exp, inf, isfinite, sin, sqrt
from typing import Any, Callable, List, Optional, Tuple

from . import atmosphere as atm
from . import checks
from . import parameters as P
from .equations import EXPONENT_CAP, dlnm_dtau_IV8
from .integrator import Event
from .scales import mu_ratio

#: mu_at(zeta, ln m): the mu-ratio [-] at the altitude zeta = h/H for m/m0 = exp(ln m).
MuAt = Callable[[float, float], float]

#: The integrator's trial stages may look below the ground, which stops a flight at zeta = 0:
#: the atmosphere answers there down to one reference scale height (each standard atmosphere
#: continued as atmosphere.py continues it below its table, US 1976 by its lowest layer), and
#: a stage further down is rejected, so the step shrinks.
ZETA_TRIAL_MIN = -1.0
#: A flight starts at most one planet radius up (h_0 <= R): beyond, it is not in an atmosphere.
ZETA_0_MAX_OVER_2VO2 = 1.0
_LN_MU_MAX = EXPONENT_CAP  # a trial stage whose mu would leave the double range is rejected


def r_ratio(zeta: float, upsilon_o: float) -> float:
    """r/R = 1 + h/R = 1 + zeta/(2 v_o^2) [-], since H/R = 1/(2 v_o^2) (III.4 at V_o).

    zeta is the altitude h/H [-], upsilon_o (v_o in the formulas) the orbital upsilon-number [-]."""
    return 1.0 + zeta / (2.0 * upsilon_o * upsilon_o)


def point_mass_rates(
    v: float,
    theta: float,
    zeta: float,
    mu: float,
    eta: float,
    Lambda: float,
    upsilon_o: float,
    omega: float,
    dlnm: float,
) -> List[float]:
    """The level-4 rates [dv, dtheta, dzeta, dDelta, dln m]/dtau at y = (v, theta, zeta, Delta,
    ln m) with mu the mu-ratio there and dlnm the mass flow (IV.8):
        tangential    dv/dtau = eta - mu v^2 - (g/g0 - omega^2 v_o^2 r/R) sin(theta)
                      (IV.4 with inverse-square gravity and the transport term)
        normal        v dtheta/dtau = Lambda mu v^2 - (g/g0 - v^2/(v_o^2 r/R)
                      - omega^2 v_o^2 r/R) cos(theta) + 2 omega v
                      (IV.5 with g(r), V^2/r, the transport and the Coriolis terms)
        altitude      dzeta/dtau = 2 v sin(theta) (V_H t_H = 2H)
        ground range  dDelta/dtau = v cos(theta) R/r
    with g/g0 = (R/r)^2 and r/R = r_ratio(zeta, v_o): IV.4, IV.5 extended to the planar
    equatorial case of the equations over a rotating spherical planet (Vinh, Busemann & Culp,
    Hypersonic and Planetary Entry Flight Mechanics, 1980, ch. 2), derived in docs/fidelity.md.

    Parameters
    ----------
    v, theta, zeta, mu : float
        upsilon-number [-], flight-path angle [rad], altitude h/H [-] and mu-ratio [-] there.
    eta, Lambda : float
        Thrust-to-weight F/(m g) and lift-to-drag L/D [-].
    upsilon_o : float
        Orbital upsilon-number upsilon_o [-].
    omega : float
        Rotation number Omega t_H [-], signed (:func:`omega_number`).
    dlnm : float
        The mass flow dln(m)/dtau [-] (IV.8).

    Returns
    -------
    list of float
        [dv, dtheta, dzeta, dDelta, dln m]/dtau [-] (dtheta in rad).
    """
    vo2 = upsilon_o * upsilon_o
    r_R = 1.0 + zeta / (2.0 * vo2)
    gravity = 1.0 / (r_R * r_R)
    transport = omega * omega * vo2 * r_R
    s = sin(theta)
    c = cos(theta)
    drag = mu * v * v
    return [
        eta - drag - (gravity - transport) * s,
        (Lambda * drag - (gravity - v * v / (vo2 * r_R) - transport) * c) / v + 2.0 * omega,
        2.0 * v * s,
        v * c / r_R,
        dlnm,
    ]


def mu_isothermal(zeta: float, lnm: float, mu_ground: float) -> float:
    """mu [-] over the isothermal reference: mu_ground exp(-zeta) m0/m (p/p0 = exp(-h/H),
    II.2 in III.9), at zeta = h/H [-] and lnm = ln(m/m0) [-]."""
    return mu_ground * exp(-zeta - lnm)


def mu_scale(V_H: float, g: float, ballistic_coefficient: float) -> float:
    """The factor that turns density into mu at the reference mass: V_H^2/(2 g m0/(C_D S));
    mu = rho * mu_scale * m0/m (III.9 with rho V_H^2/2 for p).

    Parameters
    ----------
    V_H : float
        Scale speed [m/s].
    g : float
        Surface gravity [m/s2].
    ballistic_coefficient : float
        m0/(C_D S) [kg/m2].

    Returns
    -------
    float
        mu per unit density [m3/kg].
    """
    return V_H * V_H / (2.0 * g * ballistic_coefficient)


def omega_number(rotation_rate: float, t_H: float, direction: int) -> float:
    """omega = direction Omega t_H [-]: direction +1 due east, -1 due west, 0 non-rotating
    (Omega < 0 for a retrograde planet).

    rotation_rate is Omega [rad/s], t_H the scale time [s] (III.10)."""
    return direction * rotation_rate * t_H


def upsilon_circular(r_R: float, upsilon_o: float, omega: float) -> float:
    """Planet-relative speed of a circular orbit at r along the flight: the normal balance
    g - V^2/r - 2 Omega V - Omega^2 r = 0, i.e. (V + Omega r)^2 = g r, in upsilon:
    v = v_o / sqrt(r/R) - omega v_o^2 r/R [-]. v_o without rotation at r = R.

    r_R is r/R [-] (:func:`r_ratio`), upsilon_o (v_o) the orbital upsilon-number [-], omega
    the signed rotation number [-] (:func:`omega_number`)."""
    return upsilon_o / sqrt(r_R) - omega * upsilon_o * upsilon_o * r_R


# ---- the flight's right-hand side, events and start -------------------------------------------


def flight_rhs(
    mu_at: MuAt, upsilon_o: float, omega: float, i_sp: float, g_ratio: float
) -> Tuple[Callable[[List[float]], List[float]], Callable[[float, float], None]]:
    """(f, set_inputs): the level-4 right-hand side f(y), y = (v, theta, zeta, Delta, ln m), and
    the setter of the inputs (eta, Lambda) it holds in its closure's cells, so that an input
    change costs no new function (Flight.set_inputs). mu_at(zeta, lnm) gives mu (a Sphere's
    mu_at, or any function; inf rejects the stage). f returns infinities for a trial stage it
    cannot evaluate, which makes the solver shrink the step.

    Parameters
    ----------
    mu_at : callable
        mu_at(zeta, ln m) -> mu [-].
    upsilon_o, omega : float
        Orbital upsilon-number and signed rotation number [-].
    i_sp, g_ratio : float
        Non-dimensional specific impulse I_sp/t_H and g/g0 [-] (the mass flow, IV.8).

    Returns
    -------
    tuple
        (f, set_inputs): f(y) -> the rates of :func:`point_mass_rates`; set_inputs(eta,
        Lambda) -> None. Call set_inputs before f.
    """
    eta = Lam = dlnm = None
    inf5 = [inf] * 5
    rates = point_mass_rates

    def set_inputs(eta_new, Lambda_new):
        nonlocal eta, Lam, dlnm
        eta, Lam = eta_new, Lambda_new
        dlnm = dlnm_dtau_IV8(eta, i_sp, g_ratio)

    def f(y):
        v, zeta = y[0], y[2]
        # a trial stage far outside (below the floor, NaN, or zeta = +inf: a stage after one
        # that was rejected holds infinities, where a standard atmosphere's cell index would
        # overflow): reject
        if v == 0.0 or not ZETA_TRIAL_MIN <= zeta < inf:
            return inf5
        mu = mu_at(zeta, y[4])
        if mu == inf:
            return inf5
        try:
            return rates(v, y[1], zeta, mu, eta, Lam, upsilon_o, omega, dlnm)
        except ValueError:  # sin/cos of an infinite theta in a trial stage: reject
            return inf5

    return f, set_inputs


def point_mass_rhs(
    eta: float,
    Lambda: float,
    upsilon_o: float,
    omega: float,
    i_sp: float,
    g_ratio: float,
    mu_at: MuAt,
) -> Callable[[List[float]], List[float]]:
    """The level-4 right-hand side f(y) for inputs held constant (flight_rhs's f). mu_at(zeta,
    lnm) gives mu: mu_isothermal, or a standard atmosphere's density times mu_scale times
    exp(-lnm). Arguments as :func:`flight_rhs` and :func:`point_mass_rates` (all [-])."""
    f, set_inputs = flight_rhs(mu_at, upsilon_o, omega, i_sp, g_ratio)
    set_inputs(eta, Lambda)
    return f


def flight_events(upsilon_o: float, upsilon_rest: float, omega: float) -> List[Event]:
    """The stops of a level-4 flight, as those of dynamics 3:
      orbit   v rises to upsilon_circular at the flight's r: the planet-relative speed at which
              the normal acceleration needs no lift (theta = 0), i.e. the inertial speed
              V + Omega r of a circular orbit at r;
      rest    v falls to upsilon_rest;
      ground  zeta falls to 0 (h = 0, the planet's mean radius).

    upsilon_o, upsilon_rest and omega are the orbital upsilon-number, the rest speed and the
    signed rotation number [-]; returns the three Events in that order."""
    vo2 = upsilon_o * upsilon_o
    w = omega * vo2

    def orbit(y):
        r_R = 1.0 + y[2] / (2.0 * vo2)
        return y[0] - (upsilon_o / sqrt(r_R) - w * r_R) if r_R > 0.0 else -inf

    return [
        Event("orbit", orbit, +1),
        Event("rest", lambda y: y[0] - upsilon_rest, -1),
        Event("ground", lambda y: -y[2], +1),
    ]


def check_sphere_and_altitude(
    sphere: "Sphere", upsilon_o: float, zeta_0: Optional[float], dynamics: int
) -> None:
    """Refuse a sphere that is not a Sphere and a zeta_0 outside [0, 2 v_o^2] (h_0 up to one
    radius) or None: the start checks of dynamics 4 and 5 that come first."""
    if not isinstance(sphere, Sphere):
        raise ValueError(
            f"sphere = {sphere!r} is not a tavmodel.spherical.Sphere; the valid "
            f"values at dynamics {dynamics} are a Sphere, or None with mu_ground given (the "
            f"isothermal non-rotating planet)"
        )
    zeta_max = ZETA_0_MAX_OVER_2VO2 * 2.0 * upsilon_o * upsilon_o
    if zeta_0 is None:
        raise ValueError(
            f"zeta_0 = None: dynamics {dynamics} starts from the altitude zeta_0 = h_0/H, "
            f"valid range [0, {zeta_max:g}]"
        )
    checks.in_range("zeta_0", zeta_0, 0.0, zeta_max)


def check_start(
    sphere: "Sphere", upsilon_o: float, upsilon_0: float, theta_0: float, zeta_0: Optional[float]
) -> None:
    """Refuse a level-4 start outside the valid ranges (ValueError naming the argument, its
    value and the range): zeta_0 in [0, 2 v_o^2] (h_0 up to one radius), theta_0 in
    [-pi/2, pi/2], |omega| below 1/v_o (the rate at which the equator would orbit), upsilon_0 in
    (0, upsilon_circular at zeta_0) (the start below orbit, as levels 1-3 ask of v_o).

    Raises
    ------
    ValueError
        sphere not a Sphere, zeta_0 None, or an argument out of its range.
    """
    check_sphere_and_altitude(sphere, upsilon_o, zeta_0, 4)
    checks.in_range("theta_0", theta_0, -math.pi / 2, math.pi / 2)
    checks.in_range(
        "omega", sphere.omega, -1.0 / upsilon_o, 1.0 / upsilon_o, low_open=True, high_open=True
    )
    v_c = upsilon_circular(r_ratio(zeta_0, upsilon_o), upsilon_o, sphere.omega)
    checks.in_range("upsilon_0", upsilon_0, 0.0, v_c, low_open=True, high_open=True)


# ---- the planet as level 4 sees it --------------------------------------------------------------


class Sphere:
    """The planet of a level-4 flight, in the non-dimensional scales of its isothermal
    reference: the rotation omega = Omega t_H (signed, see the module docstring) and the
    atmosphere as mu_at(zeta, lnm), the mu-ratio at altitude zeta = h/H for the mass ratio
    m/m0 = exp(lnm) (inf where it would overflow: the right-hand side then rejects the stage).

    Build one with Sphere.isothermal (any non-dimensional flight), Sphere.standard (a tabulated
    atmosphere) or Sphere.of_planet (planet mode: the FMU's `rotation` and `atmosphere`).
    mu_ground is mu at the ground for the initial mass; atmosphere and H (m) are the dimensional
    atmosphere and scale height behind it, where there are ones (speed_of_sound uses them).

    Parameters
    ----------
    mu_at : callable
        mu_at(zeta, ln m) -> mu [-]; mu_at(0, 0) > 0.
    omega : float
        The signed rotation number Omega t_H [-], finite.
    atmosphere : object, optional
        The dimensional atmosphere behind mu_at (speed_of_sound(h) [m/s] for Mach).
    H : float, optional
        The reference scale height [m] that zeta is measured in.
    description : str
        For repr.
    sound_at : callable, optional
        sound_at(zeta) -> the speed of sound [m/s], a cheaper twin of the atmosphere's (for
        Mach at every output); None: atmosphere.speed_of_sound.

    Raises
    ------
    ValueError
        omega not finite, or mu_at(0, 0) not positive.
    """

    __slots__ = ("omega", "mu_at", "mu_ground", "atmosphere", "H", "description", "sound_at")

    def __init__(
        self,
        mu_at: MuAt,
        omega: float = 0.0,
        atmosphere: Optional[Any] = None,
        H: Optional[float] = None,
        description: str = "",
        sound_at: Optional[Callable[[float], float]] = None,
    ) -> None:
        checks.finite("omega", omega)
        self.mu_at = mu_at
        self.omega = float(omega)
        self.atmosphere = atmosphere
        self.H = H
        self.description = description
        self.sound_at = sound_at
        self.mu_ground = mu_at(0.0, 0.0)
        checks.positive("mu_ground", self.mu_ground)

    def __repr__(self):
        return f"Sphere({self.description}, omega={self.omega!r})"

    @classmethod
    def isothermal(
        cls,
        mu_ground: float,
        omega: float = 0.0,
        atmosphere: Optional[Any] = None,
        H: Optional[float] = None,
    ) -> "Sphere":
        """The isothermal atmosphere of the scales: mu = mu_ground exp(-zeta) m0/m [II.2, III.9].

        mu_ground [-] > 0 is mu at the ground for the initial mass; the rest as the class."""
        checks.positive("mu_ground", mu_ground)
        return cls(
            _isothermal_mu(mu_ground, 1.0),
            omega,
            atmosphere,
            H,
            f"isothermal, mu_ground={mu_ground!r}",
        )

    @classmethod
    def standard(cls, atmosphere: Any, H: float, mu_scale: float, omega: float = 0.0) -> "Sphere":
        """A dimensional atmosphere (atmosphere.US1976, a TabulatedAtmosphere, or any object with
        density(h)) over the scale height H (m): mu = rho(zeta H) mu_scale m0/m.

        mu_scale [m3/kg] > 0 is that of :func:`mu_scale`; H [m] > 0."""
        checks.positive("H", H, " m")
        checks.positive("mu_scale", mu_scale)
        mu_at = _mu_function(atmosphere, H, mu_scale)
        sound_at = (
            _tabulated_sound(atmosphere, H)
            if isinstance(atmosphere, atm.TabulatedAtmosphere)
            else None
        )
        return cls(mu_at, omega, atmosphere, H, f"{atmosphere!r} over H={H!r} m", sound_at)

    @classmethod
    def of_planet(
        cls,
        planet: Any,
        ballistic_coefficient: float,
        rotation: int = 0,
        atmosphere: int = 0,
        density_scale: float = 1.0,
    ) -> "Sphere":
        """Planet mode: rotation 0 (non-rotating), 1 (the flight due east along the equator),
        2 (due west), at the planet's sidereal rate; atmosphere 0 (the planet's isothermal
        one, as the other levels) or 1 (its standard atmosphere). ballistic_coefficient is
        m0/(C_D S) in kg/m^2; planet a :class:`~tavmodel.planets.Planet`; density_scale the
        atmosphere's density over the nominal one at every altitude (speed of sound unchanged).

        Raises
        ------
        ValueError
            rotation or atmosphere not a valid code, atmosphere = 1 on a planet without a
            standard atmosphere, density_scale outside (0, 10], or ballistic_coefficient not
            positive.
        """
        P.rotation.check(rotation)
        P.atmosphere.check(atmosphere)
        P.density_scale.check(density_scale)
        checks.positive("ballistic_coefficient", ballistic_coefficient, " kg/m2")
        if atmosphere == 1 and not planet.standard:
            raise ValueError(
                f"atmosphere = 1 is not valid for planet {planet.name!r}, which has "
                f"no standard atmosphere; the valid values there are [0]"
            )
        omega = omega_number(planet.rotation_rate, planet.t_H, ROTATIONS[rotation])
        if atmosphere == 0:  # III.9 at the ground
            mu_ground = mu_ratio(planet.p0 * density_scale, planet.g, ballistic_coefficient)
            return cls.isothermal(mu_ground, omega, planet.atmosphere(density_scale), planet.H)
        k = mu_scale(planet.V_H, planet.g, ballistic_coefficient) * density_scale
        return cls.standard(planet.standard_atmosphere(), planet.H, k, omega)

    def speed_of_sound(self, zeta: float) -> float:
        """The atmosphere's speed of sound at zeta, m/s (for Mach): below the bottom of its
        range at the bottom, above the top at the top (where the flight's density is
        continued isothermally)."""
        if self.sound_at is not None:
            return self.sound_at(zeta)
        a = self.atmosphere
        h = zeta * self.H
        h = max(h, getattr(a, "h_min", h))
        h = min(h, getattr(a, "h_max", h))
        return a.speed_of_sound(h)


#: the direction (omega_number's) of each `rotation` code (tavmodel.parameters.rotation): 0
#: non-rotating, 1 due east, 2 due west
ROTATIONS = {0: 0, 1: +1, 2: -1}
#: the `atmosphere` codes (tavmodel.parameters.atmosphere): 0 the planet's isothermal
#: atmosphere, 1 its standard atmosphere
ATMOSPHERES = P.atmosphere.choices


# ---- cheap mu(zeta, ln m) of the standard atmospheres --------------------------------------------
# The right-hand side asks for the density some 13 times per step. These evaluate what
# tavmodel.atmosphere evaluates (the same layers and Hermite cubics; a test
# holds them to its density within 1e-13), with each table interval's cubic expanded once into
# powers of its fraction t and found by a uniform cell index from the altitude spacing (every
# node lies on a multiple of the smallest spacing) instead of a bisection, in zeta directly.


def _mu_function(a, H, k):
    if isinstance(a, atm.IsothermalAtmosphere):
        return _isothermal_mu(a.p0 / (a.R_s * a.T) * k, H / a.H)
    if isinstance(a, atm.US1976):
        return _us1976_mu(H, k)
    if isinstance(a, atm.TabulatedAtmosphere):
        return _tabulated_mu(a, H, k)
    return _generic_mu(a, H, k)


def _isothermal_mu(mu_ground, per):
    """mu_isothermal (per = 1: the atmosphere of the scales; else one of scale height H/per),
    with its overflow caught."""
    ln_mu_ground = math.log(mu_ground)
    if per == 1.0:

        def mu_at(zeta, lnm):
            e = ln_mu_ground - zeta - lnm
            return exp(e) if e <= _LN_MU_MAX else inf
    else:

        def mu_at(zeta, lnm):
            e = ln_mu_ground - zeta * per - lnm
            return exp(e) if e <= _LN_MU_MAX else inf

    return mu_at


def _generic_mu(a, H, k):
    def mu_at(zeta, lnm):
        if -lnm > _LN_MU_MAX:
            return inf
        try:
            return a.density(zeta * H) * k * exp(-lnm)
        except ValueError:  # outside the atmosphere's range: reject the stage
            return inf

    return mu_at


def _hermite_powers(y0, y1, m0, m1):
    """The cubic Hermite of atmosphere._hermite as c0 + t (c1 + t (c2 + t c3)), t in [0, 1]
    (m0, m1 the end slopes times the interval)."""
    return y0, m0, 3.0 * (y1 - y0) - 2.0 * m0 - m1, 2.0 * (y0 - y1) + m0 + m1


def cubic_table(
    z: Tuple[float, ...],
    y: Tuple[float, ...],
    dy: Tuple[float, ...],
    H: float,
    columns: Tuple[Tuple[float, ...], ...] = (),
) -> Tuple[float, float, List[Optional[Tuple[float, ...]]], List[int]]:
    """The Hermite cubic through nodes z with values y and slopes dy, prepared to be found by
    cell (the mu-ratio functions below, and the native FMU's twin of them, which
    fmu_native/sphere_tables.py writes from this).

    The cells are the smallest spacing wide, so each lies in one table interval (the one
    bisect_right finds at its start, as atmosphere.py). Each interval of positive length holds
    (zeta_i, 1/its length in zeta, c0, c1, c2, c3), the cubic as c0 + t (c1 + t (c2 + t c3))
    in its fraction t, then the four coefficients, in the same powers of the same t, of the
    Hermite cubic of each of columns.

    Parameters
    ----------
    z : tuple of float
        The nodes [m], sorted; a breakpoint may be listed twice (a zero-length interval).
    y, dy : tuple of float
        The values at the nodes and their slopes [1/m].
    H : float
        The scale height [m] that zeta = z/H is measured in.
    columns : tuple of (tuple of float, tuple of float)
        Further (node values, node slopes [1/m]), each a Hermite cubic as y with dy.

    Returns
    -------
    tuple
        (zeta of the first node, cells per unit zeta, the intervals (None for a zero-length
        one), the interval of each cell).

    Raises
    ------
    ValueError
        A node not on a multiple of the smallest spacing.
    """
    width = min(b - a for a, b in zip(z, z[1:]) if b > a)
    n = round((z[-1] - z[0]) / width)
    if any(abs((zi - z[0]) / width - round((zi - z[0]) / width)) > 1e-9 for zi in z):
        raise ValueError("the table's nodes are not on multiples of its smallest spacing")
    intervals: List[Optional[Tuple[float, ...]]] = []
    for i in range(len(z) - 1):
        h = z[i + 1] - z[i]
        if h <= 0.0:
            intervals.append(None)
            continue
        c0, c1, c2, c3 = _hermite_powers(y[i], y[i + 1], dy[i] * h, dy[i + 1] * h)
        more = [
            x
            for c, dc in columns
            for x in _hermite_powers(c[i], c[i + 1], dc[i] * h, dc[i + 1] * h)
        ]
        intervals.append((z[i] / H, H / h, c0, c1, c2, c3, *more))
    cells = [min(bisect_right(z, z[0] + c * width) - 1, len(z) - 2) for c in range(n)]
    return z[0] / H, H / width, intervals, cells


def _cubic_cells(table, shift):
    """The cells of a cubic_table with c0 + shift (the ballistic coefficient's ln k) in each."""
    zeta0, per_zeta, intervals, cells = table
    shifted = [None if iv is None else (iv[0], iv[1], iv[2] + shift, *iv[3:]) for iv in intervals]
    return zeta0, per_zeta, [shifted[i] for i in cells]


def tabulated_tables(a: "atm.TabulatedAtmosphere", H: float) -> Tuple[Any, ...]:
    """What mu_at of a TabulatedAtmosphere is made of before the ballistic coefficient enters
    (fmu_native/sphere_tables.py writes the native FMU's copy from it).

    Parameters
    ----------
    a : TabulatedAtmosphere
        The atmosphere.
    H : float
        The reference scale height [m] of zeta.

    Returns
    -------
    tuple
        (cubic_table of ln p with the cubic columns Z and T, bottom, top): beyond the table,
        isothermal with the end's local scale height, each end as (ln p there, z/H_end, H/H_end, Z T
        there), so that mu = exp(ln p + ln(k/R_s) + z/H_end - zeta H/H_end - ln m)/(Z T).
    """
    z, lnp, Z, T = a._z, a._lnp, a._Z, a._T
    table = cubic_table(z, lnp, a._dlnp, H, ((Z, a._dZ), (T, a._dT)))
    bottom = (lnp[0], z[0] / a.H_bottom, H / a.H_bottom, Z[0] * T[0])
    top = (lnp[-1], z[-1] / a.H_top, H / a.H_top, Z[-1] * T[-1])
    return table, bottom, top


def _tabulated_mu(a, H, k):
    lnk = math.log(k / a.R_s)  # rho = p/(Z R_s T)
    cubic, b, t = tabulated_tables(a, H)
    zeta0, per_zeta, table = _cubic_cells(cubic, lnk)
    n = len(table)
    bottom = (b[0] + lnk + b[1], b[2], b[3])
    top = (t[0] + lnk + t[1], t[2], t[3])

    def mu_at(zeta, lnm):
        c = int((zeta - zeta0) * per_zeta) if zeta >= zeta0 else -1
        if 0 <= c < n:
            zi, per, c0, c1, c2, c3, Z0, Z1, Z2, Z3, T0, T1, T2, T3 = table[c]
            t = (zeta - zi) * per
            e = c0 + t * (c1 + t * (c2 + t * c3)) - lnm
            if e > _LN_MU_MAX:
                return inf
            return exp(e) / (
                (Z0 + t * (Z1 + t * (Z2 + t * Z3))) * (T0 + t * (T1 + t * (T2 + t * T3)))
            )
        e0, per, ZT = bottom if c < 0 else top
        e = e0 - zeta * per - lnm
        return exp(e) / ZT if e <= _LN_MU_MAX else inf

    return mu_at


def _tabulated_sound(a, H):
    """TabulatedAtmosphere.speed_of_sound(zeta H), sqrt(gamma Z R_s T), on mu_at's cells (the
    same Hermites of Z and T in powers of the fraction, found by cell instead of by bisection:
    the output Mach asks for it at every communication step); constant beyond the table, as
    there. A non-finite altitude goes to the atmosphere, which refuses it."""
    cubic, _, _ = tabulated_tables(a, H)
    zeta0, per_zeta, table = _cubic_cells(cubic, 0.0)
    n = len(table)
    gamma, R_s = a.gamma, a.R_s
    low = sqrt(gamma * a._Z[0] * R_s * a._T[0])
    high = sqrt(gamma * a._Z[-1] * R_s * a._T[-1])

    def sound_at(zeta):
        if not isfinite(zeta * H):
            return a.speed_of_sound(zeta * H)
        c = int((zeta - zeta0) * per_zeta) if zeta >= zeta0 else -1
        if 0 <= c < n:
            zi, per, _, _, _, _, Z0, Z1, Z2, Z3, T0, T1, T2, T3 = table[c]
            t = (zeta - zi) * per
            Z = Z0 + t * (Z1 + t * (Z2 + t * Z3))
            T = T0 + t * (T1 + t * (T2 + t * T3))
            return sqrt(gamma * Z * R_s * T)
        return low if c < 0 else high

    return sound_at


def us1976_tables(H: float) -> Tuple[Any, ...]:
    """What mu_at of US 1976 is made of before the ballistic coefficient enters
    (fmu_native/sphere_tables.py writes the native FMU's copy from it).

    Parameters
    ----------
    H : float
        The reference scale height [m] of zeta.

    Returns
    -------
    tuple
        (km, layers, zeta_86, cubic, top): km[i] the layer of geopotential km i below 86 km
        (each layer's base on a whole km); each layer (H_b, L_b, P_b M0/R*, T_b, a) with
        a = -g0 M0/(R* T_b) (the ln rho slope of an isothermal layer, L_b = 0) or
        -g0 M0/(R* L_b) (the exponent of T_M/T_b); zeta_86 = 86 km / H; the cubic_table of
        ln rho above; top = (ln rho at 1000 km, its slope times 1000 km, the slope times H).
    """
    m0_r = atm.M0 / atm.R_STAR
    km = [0] * 86  # geopotential km -> layer (84.852 km at 86 km geometric)
    for b, base in enumerate(atm._H_BASE):
        for i in range(int(base / 1000.0), 86):
            km[i] = b
    layers = []
    for H_b, T_b, P_b, L_b in zip(atm._H_BASE, atm._T_BASE, atm._P_BASE, atm._LAPSE):
        a = -atm._GMR / T_b if L_b == 0.0 else -atm._GMR / L_b
        layers.append((H_b, L_b, P_b * m0_r, T_b, a))
    z, lnr, dlnr = atm._TZ, atm._TLNR, atm._TDLNR
    top = (lnr[-1], dlnr[-1] * z[-1], dlnr[-1] * H)
    return km, layers, atm._Z_86 / H, cubic_table(z, lnr, dlnr, H), top


def _us1976_mu(H, k):
    """US 1976's density (atmosphere.US1976.density) times k e^-lnm: the closed-form layers in
    geopotential to 86 km (each layer's base on a whole km of geopotential, so its index is
    the km), the ln rho Hermite of the high-altitude table above; below 0 the lowest layer
    continued, above 1000 km ln rho continued with its top slope."""
    r0 = atm.R0
    km, kfree, zeta_86, cubic, top_kfree = us1976_tables(H)
    layers = []
    for H_b, L_b, pm, T_b, a in kfree:
        if L_b == 0.0:  # rho = P_b exp(-GMR (Hg - H_b)/T_b) M0/(R* T_b): (ln q, slope)
            layers.append((H_b, 0.0, math.log(pm * k / T_b), a, 0.0))
        else:  # rho = P_b (T_M/T_b)^(-GMR/L_b) M0/(R* T_M)
            layers.append((H_b, L_b, pm * k, T_b, a))
    lnk = math.log(k)
    zeta0, per_zeta, table = _cubic_cells(cubic, lnk)
    n = len(table)
    top = (top_kfree[0] + lnk - top_kfree[1], top_kfree[2])

    def mu_at(zeta, lnm):
        if zeta <= zeta_86:
            zm = zeta * H
            Hg = r0 * zm / (r0 + zm)
            H_b, L_b, q, T_b, x = layers[km[int(Hg / 1000.0)] if Hg >= 0.0 else 0]
            if L_b == 0.0:  # (q, T_b) hold (ln q, slope)
                e = q + T_b * (Hg - H_b) - lnm
                return exp(e) if e <= _LN_MU_MAX else inf
            if -lnm > _LN_MU_MAX:
                return inf
            t_m = T_b + L_b * (Hg - H_b)
            return q * (t_m / T_b) ** x / t_m * exp(-lnm)
        c = int((zeta - zeta0) * per_zeta)
        if c < n:
            zi, per, c0, c1, c2, c3 = table[c]
            t = (zeta - zi) * per
            e = c0 + t * (c1 + t * (c2 + t * c3)) - lnm
        else:
            e = top[0] + top[1] * zeta - lnm
        return exp(e) if e <= _LN_MU_MAX else inf

    return mu_at
