"""A dimensional flight over a planet, in seconds: the FMU's planet mode as a library object.

:class:`PlanetFlight` converts a vehicle (ballistic coefficient, specific impulse) and a start
(airspeed, altitude) into the non-dimensional numbers of the paper with the planet's
:class:`~tavmodel.scales.Scales` [III], flies them with :class:`~tavmodel.flight.Flight` and
gives the dimensional outputs (airspeed, altitude, distance, dynamic pressure, Mach number)
beside the non-dimensional ones. The flight stops at the ground, where the planet's isothermal
atmosphere has its surface pressure (dynamics 1-3), or at h = 0 (dynamics 4).

Dynamics 4 (docs/fidelity.md) flies over the spherical planet of
:meth:`Sphere.of_planet <tavmodel.spherical.Sphere.of_planet>`, with the `rotation` and
`atmosphere` of planet mode; its outputs are planet-relative, h geometric, D along the surface.
Dynamics 5 (tavmodel.spherical3d) flies the same planet in three dimensions from `latitude_0`,
`longitude_0` and `heading_0`, banked by the input `sigma`, with `gravity` 1 adding J2; D is
then the downrange along the initial great circle and `crossrange` the distance off it.

Standard library only: this module runs inside the FMU.
"""

import math
from typing import Any, Dict, Optional, Union

from . import checks, planets, spherical, spherical3d
from . import parameters as P
from .codes import POINT_MASS, SPHERICAL, SPHERICAL_3D
from .flight import Flight
from .parameters import check_inputs
from .planets import Planet
from .scales import Scales, dynamic_pressure, i_sp, mach_from_upsilon, upsilon

#: Pa: the lowest pressure whose altitude h = H ln(p0/p) is reported. Below ~1e-302 Pa, p0/p
#: leaves the double range (inf), and mu = 0 (orbit in dynamics 1 and 2, V.7) has no finite
#: altitude: only there is h capped (about 700 scale heights up); q, Mach and D need no cap.
P_FLOOR = 1e-300


#: The refusal of a level-4 setting at dynamics 1-3 (the native FMU's generator writes it as
#: a C format: name, then value, dynamics, dynamics and default as integers).
LEVEL4_ONLY = (
    "{name} = {value} is valid only at dynamics 4 and 5 (dynamics = {dynamics} flies a "
    "non-rotating planet in its isothermal atmosphere); the valid value at dynamics "
    "{dynamics} is {default}"
)


#: The refusal of dynamics 4 or 5 in the non-dimensional mode (planet = 0): value the dynamics,
#: choices the list of the dynamics valid there (the FMUs' logic raises it; the native FMU's
#: generator writes it as a C format).
LEVEL4_NEEDS_PLANET = (
    "dynamics = {value} needs a planet: levels 4 and 5 fly over a spherical planet, in "
    "planet mode only (planet = 1-4); the valid dynamics at planet = 0 are {choices}"
)


#: The refusal of a density_scale other than 1 in the non-dimensional mode (the FMUs' logic
#: raises it; the native FMU's generator writes it as a C format: value as repr, default as
#: repr): there the mu-ratio is the atmosphere itself.
DENSITY_SCALE_NEEDS_PLANET = (
    "density_scale = {value} is valid only in planet mode (planet = 1-4): at planet = 0 the "
    "mu-ratio is the atmosphere itself (scale mu_0 instead); the valid value at planet = 0 "
    "is {default}"
)


#: The refusal of a level-4 start at or above the circular speed (PlanetFlight; the native FMU's
#: generator writes it as a C format): V_0 and h_0 as repr, V_max the circular speed at h_0 in
#: m/s to 6 digits, way one of ROTATION_WAYS, planet the planet's name.
LEVEL4_ABOVE_CIRCULAR = (
    "V_0 = {V_0} m/s is outside the valid range (0, {V_max}) m/s at h_0 = {h_0} m {way}: at "
    "or above {planet}'s circular speed there (dynamics 4)"
)
#: How each `rotation` code flies, as the refusal above says it.
ROTATION_WAYS = ("on the non-rotating planet", "flying due east", "flying due west")

#: The refusal of a level-5 setting at dynamics 1-4 (the native FMU's generator writes it as a C
#: format: name, value as repr, dynamics, dynamics, default as repr).
LEVEL5_ONLY = (
    "{name} = {value} is valid only at dynamics 5 (dynamics = {dynamics} flies in the "
    "equatorial plane, lift up, with inverse-square gravity); the valid value at dynamics "
    "{dynamics} is {default}"
)
#: The refusal of rotation = 2 at dynamics 5, where the heading sets the direction (a C format
#: too: value as an integer).
LEVEL5_ROTATION = (
    "rotation = {value} is not valid at dynamics 5, where heading_0 sets the direction of "
    "flight: the valid values there are [0, 1] (0 non-rotating, 1 the planet's sidereal rate)"
)
#: The refusal of a level-5 start at or above the circular speed (V_0, h_0 as repr, V_max in
#: m/s to 6 digits, latitude_0 and heading_0 as repr, planet the planet's name; a C format too).
LEVEL5_ABOVE_CIRCULAR = (
    "V_0 = {V_0} m/s is outside the valid range (0, {V_max}) m/s at h_0 = {h_0} m, "
    "latitude_0 = {latitude_0} rad, heading_0 = {heading_0} rad: at or above {planet}'s "
    "circular speed there (dynamics 5)"
)


def check_level_settings(dynamics: int, rotation: int, atmosphere: int) -> None:
    """Raise ValueError unless dynamics, rotation and atmosphere are valid codes, rotation and
    atmosphere are their defaults (0) at dynamics 1-3 and rotation is 0 or 1 at dynamics 5.

    Levels 1-3 fly a non-rotating planet in its isothermal atmosphere: a setting they would
    ignore is refused (an importer sets every parameter; silence would mislead). The FMUs'
    non-dimensional mode checks the same (it flies levels 1-3 only)."""
    P.dynamics.check(dynamics)
    P.rotation.check(rotation)
    P.atmosphere.check(atmosphere)
    if dynamics == SPHERICAL_3D:
        if rotation == 2:
            raise ValueError(LEVEL5_ROTATION.format(value=rotation))
        return
    if dynamics != SPHERICAL:
        for p, value in ((P.rotation, rotation), (P.atmosphere, atmosphere)):
            if value != p.default:
                raise ValueError(
                    LEVEL4_ONLY.format(
                        name=p.name, value=value, dynamics=dynamics, default=p.default
                    )
                )


def check_level5_settings(
    dynamics: int,
    latitude_0: float,
    longitude_0: float,
    heading_0: float,
    gravity: int,
    sigma: float,
) -> None:
    """Raise ValueError unless each level-5 setting is in its range and, at dynamics 1-4, its
    default (checked in this order; the FMUs check the same in both modes)."""
    values = (latitude_0, longitude_0, heading_0, gravity, sigma)
    for (name, p), value in zip(P.LEVEL5_PARAMETERS.items(), values):
        p.check(value)
        if dynamics != SPHERICAL_3D and value != p.default:
            raise ValueError(
                LEVEL5_ONLY.format(
                    name=name, value=repr(value), dynamics=dynamics, default=repr(p.default)
                )
            )


class PlanetFlight:
    """A flight over a planet from a dimensional start, in seconds.

    Parameters
    ----------
    planet : Planet or str
        The planet: a :class:`~tavmodel.planets.Planet` or a preset's name ("Earth", "mars").
    dynamics : int
        1, 2, 3, 4 or 5 (:mod:`tavmodel.codes`, :mod:`tavmodel.flight`).
    ballistic_coefficient : float
        m0/(C_D S) at the initial mass [kg/m2], in [1e-3, 1e7].
    V_0 : float
        Initial airspeed [m/s], 0 < V_0 < the planet's orbital speed upsilon_o V_H; at dynamics 4
        the planet-relative speed, below the circular speed at h_0 with the rotation.
    h_0 : float
        Initial altitude [m] (dynamics 3 and 4), in [0, 1e6]; in dynamics 1 and 2 the
        equilibrium glide's altitude follows from V_0 (V.7).
    theta_0 : float
        Initial flight-path angle [rad] (dynamics 3 and 4), in [-pi/2, pi/2].
    I_sp : float
        Specific impulse [s], > 0 (i_sp = I_sp/t_H [IV.8]).
    V_rest : float
        The airspeed at which a glide counts as at rest [m/s], 0 < V_rest < V_0.
    eta : float
        Thrust-to-weight ratio F/(m g), in [0, 100]; an input (:meth:`set_inputs`).
    Lambda : float
        Lift-to-drag ratio L/D, in [1e-6, 100]; an input.
    rtol : float
        Relative tolerance of the DOP853 integrator, in [1e-14, 1e-3].
    rotation : int
        Dynamics 4: 0 a non-rotating planet, 1 the flight due east along the equator, 2 due west
        (the planet's sidereal rate). Dynamics 5: 0 or 1 (the planet's sidereal rate; the
        heading sets the direction). Levels 1-3 fly a non-rotating planet: they take only 0.
    atmosphere : int
        Dynamics 4 and 5: 0 the planet's isothermal atmosphere, 1 its standard atmosphere
        (refused on a planet without one). Levels 1-3 fly the isothermal one: they take only 0.
    density_scale : float
        The atmosphere's density and pressure over the nominal ones at every altitude, in
        (0, 10] (a dispersed atmosphere): drag and lift are density_scale times the nominal
        ones at the same geometric altitude, h stays the geometric altitude, the speed of
        sound is unchanged. Over the isothermal atmosphere (dynamics 1-3) the flight with
        (k, h_0 + H ln k) is the nominal one from h_0 shifted up by H ln k.
    latitude_0, longitude_0, heading_0 : float
        Dynamics 5: the start's geocentric latitude in [-pi/2, pi/2], longitude (east) in
        [-2 pi, 2 pi] and heading (clockwise from north) in [0, 2 pi) [rad]; the other levels
        take only their defaults 0, 0, pi/2 (due east along the equator).
    gravity : int
        Dynamics 5: 0 inverse-square, 1 with the planet's J2 (:attr:`Planet.J2
        <tavmodel.planets.Planet.J2>`); the other levels take only 0.
    sigma : float
        Bank angle [rad], finite; an input (:meth:`set_inputs`), dynamics 5 only (0 elsewhere).

    Attributes
    ----------
    planet : Planet
        The planet.
    scales : Scales
        The planet's scales for this vehicle; V_H, t_H and H are also attributes.
    flight : Flight
        The non-dimensional flight underneath (time tau = t/t_H).
    t : float
        The time reached [s] since the start.
    V, h, D, q, Mach : float
        Airspeed [m/s], altitude [m], distance [m], dynamic pressure [Pa] and Mach number at t.
        Dynamics 1-3: h the altitude of the pressure in the planet's isothermal atmosphere, D
        the distance flown, q = p upsilon^2 [III.5], Mach = V/a of the isothermal atmosphere.
        Dynamics 4: V planet-relative, h = zeta H geometric above the mean radius, D the ground
        range along the surface, q = rho V^2/2 = mu v^2 g m/(C_D S), Mach = V/a(h) of the
        atmosphere in use. Dynamics 5: as 4, D the downrange along the initial great circle.
    latitude, longitude, heading, crossrange : float
        Dynamics 5: geocentric latitude, longitude (-pi, pi], heading [0, 2 pi) [rad] and the
        distance off the initial great circle [m] along the surface, positive to the right;
        0 at the other levels (as the FMU's outputs).
    upsilon, theta, mu, Delta, mass_ratio, load_factor, tau : float
        The non-dimensional outputs of :class:`~tavmodel.flight.Flight` at t.
    zeta : float or None
        The altitude h/H (dynamics 4), None in the others.
    reason : str or None
        Why the flight stopped ('orbit', 'rest', 'ground'), None while flying.

    Raises
    ------
    ValueError
        An argument out of its range, naming it, its value and the valid range
        (:mod:`tavmodel.parameters`).

    Examples
    --------
    >>> f = PlanetFlight("Earth", dynamics=2, V_0=2000.0, eta=0.6, Lambda=4.0)
    >>> f.advance(300.0)          # boost for 300 s
    >>> f.set_inputs(0.0, 4.0)    # engine off: glide
    >>> f.advance(4000.0)
    'ground'
    """

    #: The arguments besides the planet, named as the FMU's variables (its planet mode passes
    #: these); a new argument goes here too.
    PARAMETERS = (
        "dynamics",
        "ballistic_coefficient",
        "V_0",
        "h_0",
        "theta_0",
        "I_sp",
        "V_rest",
        "eta",
        "Lambda",
        "rtol",
        "rotation",
        "atmosphere",
        "density_scale",
        "latitude_0",
        "longitude_0",
        "heading_0",
        "gravity",
        "sigma",
    )
    #: The arguments the scales need, checked first, in this order.
    SCALE_ARGUMENTS = ("ballistic_coefficient", "V_0", "I_sp", "V_rest")

    def __init__(
        self,
        planet: Union[Planet, str],
        dynamics: int = P.dynamics.default,
        ballistic_coefficient: float = P.ballistic_coefficient.default,
        V_0: float = P.V_0.default,
        h_0: float = P.h_0.default,
        theta_0: float = P.theta_0.default,
        I_sp: float = P.I_sp.default,
        V_rest: float = P.V_rest.default,
        eta: float = P.eta.default,
        Lambda: float = P.Lambda.default,
        rtol: float = P.rtol.default,
        rotation: int = P.rotation.default,
        atmosphere: int = P.atmosphere.default,
        density_scale: float = P.density_scale.default,
        latitude_0: float = P.latitude_0.default,
        longitude_0: float = P.longitude_0.default,
        heading_0: float = P.heading_0.default,
        gravity: int = P.gravity.default,
        sigma: float = P.sigma.default,
    ) -> None:
        body = planet if isinstance(planet, Planet) else planets.get(planet)
        check_level_settings(dynamics, rotation, atmosphere)
        check_level5_settings(dynamics, latitude_0, longitude_0, heading_0, gravity, sigma)
        for name, value in zip(self.SCALE_ARGUMENTS, (ballistic_coefficient, V_0, I_sp, V_rest)):
            P.PARAMETERS[name].check(value)
        P.density_scale.check(density_scale)
        # the pressure altitude of dynamics 1-3 (mu_0 from h_0, the ground, h from mu) in the
        # scaled isothermal atmosphere
        s = Scales(body, ballistic_coefficient, atmosphere=body.atmosphere(density_scale))
        v0 = upsilon(V_0, s.V_H)
        kw = dict(
            upsilon_0=v0,
            upsilon_o=s.upsilon_o,
            i_sp=i_sp(I_sp, s.t_H),
            g_ratio=body.g_ratio,
            eta=eta,
            Lambda=Lambda,
            theta_0=theta_0,
            rtol=rtol,
            upsilon_rest=upsilon(V_rest, s.V_H),
        )
        self.sphere = None
        if dynamics == SPHERICAL_3D:
            P.h_0.check(h_0)
            sphere = spherical.Sphere.of_planet(
                body, ballistic_coefficient, rotation, atmosphere, density_scale
            )
            zeta_0 = h_0 / s.H
            k = spherical3d.TrackFrame(latitude_0, 0.0, heading_0).axis
            v_c = spherical3d.upsilon_circular_3d(
                zeta_0, 0.0, 0.0, math.pi / 2, s.upsilon_o, sphere.omega, *k
            )
            refusal = LEVEL5_ABOVE_CIRCULAR.format(
                V_0=repr(V_0),
                V_max="{V_max}",
                h_0=repr(h_0),
                latitude_0=repr(latitude_0),
                heading_0=repr(heading_0),
                planet="{planet}",
            )
            self._check_sphere_start(body, s, v_c, V_0, h_0, refusal)
            self.flight = Flight(
                dynamics,
                zeta_0=zeta_0,
                sphere=sphere,
                sigma=sigma,
                latitude_0=latitude_0,
                longitude_0=longitude_0,
                heading_0=heading_0,
                j2=body.J2 if gravity == 1 else 0.0,
                **kw,
            )
            self.sphere = sphere
        elif dynamics == SPHERICAL:
            P.h_0.check(h_0)
            sphere = spherical.Sphere.of_planet(
                body, ballistic_coefficient, rotation, atmosphere, density_scale
            )
            zeta_0 = h_0 / s.H
            v_c = spherical.upsilon_circular(
                spherical.r_ratio(zeta_0, s.upsilon_o), s.upsilon_o, sphere.omega
            )
            refusal = LEVEL4_ABOVE_CIRCULAR.format(
                V_0=repr(V_0),
                V_max="{V_max}",
                h_0=repr(h_0),
                way=ROTATION_WAYS[rotation],
                planet="{planet}",
            )
            self._check_sphere_start(body, s, v_c, V_0, h_0, refusal)
            self.flight = Flight(dynamics, zeta_0=zeta_0, sphere=sphere, **kw)
            self.sphere = sphere
        else:
            if not v0 < s.upsilon_o:
                raise ValueError(
                    f"V_0 = {V_0!r} m/s is outside the valid range (0, "
                    f"{s.upsilon_o * s.V_H:.6g}) m/s: at or above {body.name}'s "
                    f"orbital speed"
                )
            if dynamics == POINT_MASS:
                P.h_0.check(h_0)
                kw["mu_0"] = s.to_nondimensional(V_0, h_0)["mu"]
            # the ground: the surface pressure as a mu-ratio of the initial mass [III.9]
            kw["mu_ground"] = s.to_nondimensional(V_0, 0.0)["mu"]
            self.flight = Flight(dynamics, **kw)
        self.dynamics, self.rotation, self.atmosphere = dynamics, rotation, atmosphere
        self.density_scale = density_scale
        self.latitude_0, self.longitude_0, self.heading_0 = latitude_0, longitude_0, heading_0
        self.gravity = gravity
        self.planet = body
        self.scales = s
        self.V_H, self.t_H, self.H = s.V_H, s.t_H, s.H
        self._mach_per_upsilon = mach_from_upsilon(1.0, body.gamma)  # M = v sqrt(2/gamma)
        self._set_outputs()

    @staticmethod
    def _check_sphere_start(body, s, v_c, V_0, h_0, refusal):
        """Refuse a level-4 or -5 start in planet mode's own terms (V_0, h_0 in SI) before
        Flight refuses it in tau's: h_0 up to one radius, V_0 below the circular speed v_c
        at h_0 (refusal the message, V_max and planet filled in)."""
        h_max = spherical.ZETA_0_MAX_OVER_2VO2 * body.R
        checks.in_range("h_0", h_0, 0.0, h_max, unit=" m")
        if not upsilon(V_0, s.V_H) < v_c:
            raise ValueError(refusal.format(V_max=f"{v_c * s.V_H:.6g}", planet=body.name))

    # -- flying -----------------------------------------------------------------------------------
    def advance(self, t: float) -> Optional[str]:
        """Fly to t seconds after the start, or to the first physical limit before it.

        Parameters
        ----------
        t : float
            The time [s] since the start.

        Returns
        -------
        str or None
            The stop reason ('orbit', 'rest', 'ground'), None if the flight reached t.

        Raises
        ------
        IntegrationError
            As :meth:`Flight.advance <tavmodel.flight.Flight.advance>`; the state is then
            unchanged.
        """
        reason = self.flight.advance(t / self.t_H)
        self._set_outputs()
        return reason

    def set_inputs(self, eta: float, Lambda: float, sigma: Optional[float] = None) -> None:
        """Hold new inputs from now on (a stop they put the flight at happens now).

        Parameters
        ----------
        eta : float
            Thrust-to-weight ratio F/(m g), in [0, 100].
        Lambda : float
            Lift-to-drag ratio L/D, in [1e-6, 100].
        sigma : float, optional
            Bank angle [rad], finite (dynamics 5; 0 elsewhere); None keeps it.

        Raises
        ------
        ValueError
            An input out of its range; the flight is then unchanged.
        """
        check_inputs(eta, Lambda)
        if sigma is not None:
            P.sigma.check(sigma)
        self.flight.set_inputs(eta, Lambda, sigma)
        self._set_outputs()

    @property
    def latitude(self) -> float:
        """The geocentric latitude [rad] (dynamics 5; 0 in the others)."""
        return self.flight.latitude if self.flight.frame is not None else 0.0

    @property
    def longitude(self) -> float:
        """The longitude [rad], east positive, in (-pi, pi] (dynamics 5; 0 in the others)."""
        return self.flight.longitude if self.flight.frame is not None else 0.0

    @property
    def heading(self) -> float:
        """The heading [rad] from north, clockwise, in [0, 2 pi) (dynamics 5; 0 in the
        others)."""
        return self.flight.heading if self.flight.frame is not None else 0.0

    @property
    def sigma(self) -> float:
        """The bank angle held now [rad]."""
        return self.flight.sigma

    @property
    def eta(self) -> float:
        """The thrust-to-weight ratio held now."""
        return self.flight.eta

    @property
    def Lambda(self) -> float:
        """The lift-to-drag ratio held now."""
        return self.flight.Lambda

    @property
    def event_time(self) -> Optional[float]:
        """The time of the stop [s] since the start, None while flying."""
        return None if self.reason is None else self.t

    def theta_is_large(self) -> bool:
        """True once per flight, when the equilibrium theta leaves the small-angle range
        (:meth:`Flight.theta_is_large <tavmodel.flight.Flight.theta_is_large>`)."""
        large = self.flight.theta_is_large()
        self.theta_warned = self.flight.theta_warned
        return large

    # -- outputs ----------------------------------------------------------------------------------
    def _set_outputs(self) -> None:
        f = self.flight
        self.upsilon, self.theta, self.mu = f.upsilon, f.theta, f.mu
        self.Delta, self.mass_ratio, self.load_factor = f.Delta, f.mass_ratio, f.load_factor
        self.tau, self.reason, self.theta_warned = f.tau, f.reason, f.theta_warned
        self.zeta = f.zeta
        s = self.scales
        # levels 1-4: 0, as the FMU's outputs
        self.crossrange = 0.0 if f.Delta_cross is None else 2.0 * s.H * f.Delta_cross
        if self.sphere is not None:  # dynamics 4, 5: geometric altitude, ground range, rho V^2/2
            self.V, self.t = f.upsilon * s.V_H, f.tau * s.t_H
            self.h, self.D = max(f.zeta * s.H, 0.0), 2.0 * s.H * f.Delta
            # mu = (rho V_H^2/2)/(g m/(C_D S)): its isothermal-equivalent pressure is rho V_H^2/2
            self.q = dynamic_pressure(s.pressure(f.mu, f.mass_ratio), f.upsilon)
            self.Mach = self.V / self.sphere.speed_of_sound(f.zeta)
            return
        self.Mach = f.upsilon * self._mach_per_upsilon
        mu = f.mu
        p = s.pressure(mu, f.mass_ratio)
        if not p >= P_FLOOR:  # only where h = H ln(p0/p) has no finite value: see P_FLOOR
            mu = P_FLOOR / s.pressure(1.0, f.mass_ratio)
        d = s.to_dimensional(f.upsilon, mu, f.tau, f.Delta, f.mass_ratio)
        self.V, self.h, self.D, self.t = d["V"], max(d["h"], 0.0), d["D"], d["t"]
        # q = p upsilon^2 [III.5] with the state's own p: exactly 0 at orbit
        self.q = dynamic_pressure(p, f.upsilon)

    # -- state for rollback ---------------------------------------------------------------------
    def get_state(self) -> Dict[str, Any]:
        """The flight's state (:meth:`Flight.get_state <tavmodel.flight.Flight.get_state>`):
        everything else follows from the arguments."""
        return self.flight.get_state()

    def set_state(self, state: Dict[str, Any]) -> None:
        """Take a state of :meth:`get_state` of a PlanetFlight made with the same arguments."""
        self.flight.set_state(state)
        self._set_outputs()


__all__ = [
    "DENSITY_SCALE_NEEDS_PLANET",
    "LEVEL4_ABOVE_CIRCULAR",
    "LEVEL4_NEEDS_PLANET",
    "LEVEL4_ONLY",
    "LEVEL5_ABOVE_CIRCULAR",
    "LEVEL5_ONLY",
    "LEVEL5_ROTATION",
    "ROTATION_WAYS",
    "P_FLOOR",
    "PlanetFlight",
    "check_level5_settings",
    "check_level_settings",
]
