"""A dimensional flight over a planet, in seconds: the FMU's planet mode as a library object.

:class:`PlanetFlight` converts a vehicle (ballistic coefficient, specific impulse) and a start
(airspeed, altitude) into the non-dimensional numbers of the paper with the planet's
:class:`~tavmodel.scales.Scales` [III], flies them with :class:`~tavmodel.flight.Flight` and
gives the dimensional outputs (airspeed, altitude, distance, dynamic pressure, Mach number)
beside the non-dimensional ones. The flight stops at the ground, where the planet's isothermal
atmosphere has its surface pressure.

Standard library only: this module runs inside the FMU.
"""
from typing import Any, Dict, Optional, Union

from . import parameters as P
from . import planets
from .codes import POINT_MASS
from .flight import Flight
from .parameters import check_inputs
from .planets import Planet
from .scales import Scales, dynamic_pressure, i_sp, mach_from_upsilon, upsilon

#: Pa: the lowest pressure whose altitude h = H ln(p0/p) is reported. Below ~1e-302 Pa, p0/p
#: leaves the double range (inf), and mu = 0 (orbit in dynamics 1 and 2, V.7) has no finite
#: altitude: only there is h capped (about 700 scale heights up); q, Mach and D need no cap.
P_FLOOR = 1e-300


class PlanetFlight:
    """A flight over a planet from a dimensional start, in seconds.

    Parameters
    ----------
    planet : Planet or str
        The planet: a :class:`~tavmodel.planets.Planet` or a preset's name ("Earth", "mars").
    dynamics : int
        1, 2 or 3 (:mod:`tavmodel.codes`, :mod:`tavmodel.flight`).
    ballistic_coefficient : float
        m0/(C_D S) at the initial mass [kg/m2], in [1e-3, 1e7].
    V_0 : float
        Initial airspeed [m/s], 0 < V_0 < the planet's orbital speed upsilon_o V_H.
    h_0 : float
        Initial altitude [m] (dynamics 3), in [0, 1e6]; in dynamics 1 and 2 the equilibrium
        glide's altitude follows from V_0 (V.7).
    theta_0 : float
        Initial flight-path angle [rad] (dynamics 3), in [-pi/2, pi/2].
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
        Airspeed [m/s], altitude in the planet's isothermal atmosphere [m], distance flown [m],
        dynamic pressure [Pa] and Mach number at t.
    upsilon, theta, mu, Delta, mass_ratio, load_factor, tau : float
        The non-dimensional outputs of :class:`~tavmodel.flight.Flight` at t.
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
    PARAMETERS = ("dynamics", "ballistic_coefficient", "V_0", "h_0", "theta_0", "I_sp", "V_rest",
                  "eta", "Lambda", "rtol")
    #: The arguments the scales need, checked first, in this order.
    SCALE_ARGUMENTS = ("ballistic_coefficient", "V_0", "I_sp", "V_rest")

    def __init__(self, planet: Union[Planet, str], dynamics: int = P.dynamics.default,
                 ballistic_coefficient: float = P.ballistic_coefficient.default,
                 V_0: float = P.V_0.default, h_0: float = P.h_0.default,
                 theta_0: float = P.theta_0.default, I_sp: float = P.I_sp.default,
                 V_rest: float = P.V_rest.default, eta: float = P.eta.default,
                 Lambda: float = P.Lambda.default, rtol: float = P.rtol.default) -> None:
        body = planet if isinstance(planet, Planet) else planets.get(planet)
        P.dynamics.check(dynamics)
        for name, value in zip(self.SCALE_ARGUMENTS, (ballistic_coefficient, V_0, I_sp, V_rest)):
            P.PARAMETERS[name].check(value)
        s = Scales(body, ballistic_coefficient)
        v0 = upsilon(V_0, s.V_H)
        if not v0 < s.upsilon_o:
            raise ValueError(f"V_0 = {V_0!r} m/s is outside the valid range (0, "
                             f"{s.upsilon_o * s.V_H:.6g}) m/s: at or above {body.name}'s orbital "
                             f"speed")
        point_mass = {}
        if dynamics == POINT_MASS:
            P.h_0.check(h_0)
            point_mass["mu_0"] = s.to_nondimensional(V_0, h_0)["mu"]
        # the ground: the surface pressure as a mu-ratio of the initial mass [III.9]
        mu_ground = s.to_nondimensional(V_0, 0.0)["mu"]
        self.flight = Flight(dynamics, upsilon_0=v0, upsilon_o=s.upsilon_o,
                             i_sp=i_sp(I_sp, s.t_H), g_ratio=body.g_ratio, eta=eta,
                             Lambda=Lambda, theta_0=theta_0, rtol=rtol,
                             upsilon_rest=upsilon(V_rest, s.V_H), mu_ground=mu_ground,
                             **point_mass)
        self.planet = body
        self.scales = s
        self.V_H, self.t_H, self.H = s.V_H, s.t_H, s.H
        self._mach_per_upsilon = mach_from_upsilon(1.0, body.gamma)  # M = v sqrt(2/gamma)
        self._set_outputs()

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

    def set_inputs(self, eta: float, Lambda: float) -> None:
        """Hold new inputs from now on (a stop they put the flight at happens now).

        Parameters
        ----------
        eta : float
            Thrust-to-weight ratio F/(m g), in [0, 100].
        Lambda : float
            Lift-to-drag ratio L/D, in [1e-6, 100].

        Raises
        ------
        ValueError
            An input out of its range; the flight is then unchanged.
        """
        check_inputs(eta, Lambda)
        self.flight.set_inputs(eta, Lambda)
        self._set_outputs()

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
        self.Mach = f.upsilon * self._mach_per_upsilon
        s = self.scales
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


__all__ = ["P_FLOOR", "PlanetFlight"]
