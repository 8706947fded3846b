"""Scales and non-dimensional numbers [II, III], and conversions between dimensional and
non-dimensional states.

Written with arithmetic operators only, so each works on plain floats (the FMU runtime) and on
numpy arrays (studies) alike: one place per equation.
"""

from typing import Any, Dict, Optional, Union

from . import checks

#: A float, or a numpy array of them (the functions use arithmetic operators only; numpy is
#: not imported here, the FMU runtime has none).
Real = Union[float, "numpy.ndarray"]  # noqa: F821


def scale_speed(g: Real, H: Real) -> Real:
    """V_H = sqrt(2 g H), the free-fall speed from one scale height [III.3a].

    Parameters
    ----------
    g : float or ndarray
        Gravity [m/s2].
    H : float or ndarray
        Scale height of the atmosphere [m].

    Returns
    -------
    float or ndarray
        V_H [m/s].
    """
    return (2.0 * g * H) ** 0.5


def scale_time(g: Real, H: Real) -> Real:
    """t_H = sqrt(2 H / g) = V_H / g [III.10].

    Parameters
    ----------
    g : float or ndarray
        Gravity [m/s2].
    H : float or ndarray
        Scale height [m].

    Returns
    -------
    float or ndarray
        t_H [s].
    """
    return (2.0 * H / g) ** 0.5


def upsilon(V: Real, V_H: Real) -> Real:
    """upsilon-number v = V / V_H [III.4].

    Parameters
    ----------
    V : float or ndarray
        Airspeed [m/s].
    V_H : float or ndarray
        Scale speed sqrt(2 g H) [m/s].

    Returns
    -------
    float or ndarray
        upsilon [-].
    """
    return V / V_H


def mu_ratio(p: Real, g: Real, ballistic_coefficient: Real) -> Real:
    """mu = (p/g) / (m/(C_D S)) [III.9]: air mass above the vehicle in ballistic coefficients.

    Parameters
    ----------
    p : float or ndarray
        Pressure [Pa].
    g : float or ndarray
        Gravity [m/s2].
    ballistic_coefficient : float or ndarray
        m/(C_D S) at the current mass [kg/m2].

    Returns
    -------
    float or ndarray
        mu [-].
    """
    return p / g / ballistic_coefficient


def tau(t: Real, t_H: Real) -> Real:
    """tau = t / t_H [III.11].

    Parameters
    ----------
    t : float or ndarray
        Time [s].
    t_H : float or ndarray
        Scale time [s].

    Returns
    -------
    float or ndarray
        tau [-].
    """
    return t / t_H


def Delta(D: Real, H: Real) -> Real:
    """Delta = D / (2 H), the non-dimensional distance (dDelta/dtau = v cos theta, IV).

    Parameters
    ----------
    D : float or ndarray
        Distance flown [m].
    H : float or ndarray
        Scale height [m].

    Returns
    -------
    float or ndarray
        Delta [-].
    """
    return D / (2.0 * H)


def i_sp(I_sp: Real, t_H: Real) -> Real:
    """Non-dimensional specific impulse i_sp = I_sp / t_H (I_sp in seconds) [IV.8].

    Parameters
    ----------
    I_sp : float or ndarray
        Specific impulse [s].
    t_H : float or ndarray
        Scale time [s].

    Returns
    -------
    float or ndarray
        i_sp [-].
    """
    return I_sp / t_H


def upsilon_orbit(R: Real, H: Real) -> Real:
    """v_o = V_o / V_H = sqrt(R / (2 H)), V_o = sqrt(g R): the orbital upsilon (III.4 at V_o).

    Parameters
    ----------
    R : float or ndarray
        Planet radius [m].
    H : float or ndarray
        Scale height [m].

    Returns
    -------
    float or ndarray
        upsilon_o [-].
    """
    return (R / (2.0 * H)) ** 0.5


def upsilon_from_mach(M: Real, gamma: Real) -> Real:
    """v = sqrt(gamma/2) M [III.7].

    Parameters
    ----------
    M : float or ndarray
        Mach number [-] in the isothermal atmosphere (speed of sound sqrt(gamma R_s T)).
    gamma : float or ndarray
        Ratio of specific heats [-].

    Returns
    -------
    float or ndarray
        upsilon [-].
    """
    return (gamma / 2.0) ** 0.5 * M


def mach_from_upsilon(v: Real, gamma: Real) -> Real:
    """M = v sqrt(2/gamma), the inverse of III.7.

    Parameters
    ----------
    v : float or ndarray
        upsilon-number [-].
    gamma : float or ndarray
        Ratio of specific heats [-].

    Returns
    -------
    float or ndarray
        Mach number [-].
    """
    return v * (2.0 / gamma) ** 0.5


def dynamic_pressure(p: Real, v: Real) -> Real:
    """q = p v^2 [III.5].

    Parameters
    ----------
    p : float or ndarray
        Pressure [Pa].
    v : float or ndarray
        upsilon-number [-].

    Returns
    -------
    float or ndarray
        Dynamic pressure rho V^2 / 2 [Pa] (isothermal atmosphere: rho V^2/2 = p v^2).
    """
    return p * v * v


def drag_deceleration(mu: Real, v: Real) -> Real:
    """Drag deceleration in g's, D/(m g) = mu v^2 [III.8].

    Parameters
    ----------
    mu : float or ndarray
        mu-ratio [-].
    v : float or ndarray
        upsilon-number [-].

    Returns
    -------
    float or ndarray
        D/(m g) [-].
    """
    return mu * v * v


def load_factor(mu: Real, v: Real, Lambda: Real) -> Real:
    """Load factor sqrt(L^2 + D^2)/(m g) = mu v^2 sqrt(1 + Lambda^2) (III.8 with L = Lambda D).

    Parameters
    ----------
    mu : float or ndarray
        mu-ratio [-].
    v : float or ndarray
        upsilon-number [-].
    Lambda : float or ndarray
        Lift-to-drag ratio L/D [-].

    Returns
    -------
    float or ndarray
        sqrt(L^2 + D^2)/(m g) [-].
    """
    return mu * v * v * (1.0 + Lambda * Lambda) ** 0.5


class Scales:
    """Conversions between a dimensional state (V, h, t, D, m) and the non-dimensional one
    (upsilon, mu, tau, Delta, mass_ratio) for one planet and one vehicle [III].

    At mass m the ballistic coefficient is ballistic_coefficient m/m0 (C_D S fixed, as IV.6
    assumes).

    Parameters
    ----------
    planet : Planet
        The planet (tavmodel.planets): g, H, V_H, t_H, upsilon_o.
    ballistic_coefficient : float
        m0/(C_D S) at the reference mass m0 [kg/m2], > 0.
    m0 : float
        The reference mass [kg], > 0 (only the ratio m/m0 enters the numbers).
    atmosphere : object, optional
        Anything with pressure(h) [Pa] and altitude_from_pressure(p) [m] (US1976 for Earth,
        say); the planet's isothermal atmosphere by default. V_H and t_H always come from the
        planet's isothermal scale height.

    Raises
    ------
    ValueError
        ballistic_coefficient or m0 not positive, naming it, its value and the valid range.
    """

    def __init__(
        self,
        planet: Any,
        ballistic_coefficient: float,
        m0: float = 1.0,
        atmosphere: Optional[Any] = None,
    ) -> None:
        checks.positive("ballistic_coefficient", ballistic_coefficient, " kg/m2")
        checks.positive("m0", m0, " kg")
        self.planet = planet
        self.ballistic_coefficient = ballistic_coefficient
        self.m0 = m0
        self.atmosphere = atmosphere if atmosphere is not None else planet.atmosphere()
        self.H = planet.H
        self.V_H = planet.V_H
        self.t_H = planet.t_H
        self.upsilon_o = planet.upsilon_o

    def to_nondimensional(
        self, V: float, h: float, t: float = 0.0, D: float = 0.0, m: Optional[float] = None
    ) -> Dict[str, float]:
        """The non-dimensional state of a dimensional one [III.4, III.9, III.11].

        Parameters
        ----------
        V : float
            Airspeed [m/s].
        h : float
            Altitude in the atmosphere [m].
        t, D : float
            Time [s] and distance flown [m].
        m : float, optional
            Mass [kg], > 0; m0 by default.

        Returns
        -------
        dict
            upsilon, mu (at the mass m), tau, Delta and mass_ratio m/m0.
        """
        m = self.m0 if m is None else m
        checks.positive("m", m, " kg")
        mass_ratio = m / self.m0
        p = self.atmosphere.pressure(h)
        return {
            "upsilon": upsilon(V, self.V_H),
            "mu": mu_ratio(p, self.planet.g, self.ballistic_coefficient * mass_ratio),
            "tau": tau(t, self.t_H),
            "Delta": Delta(D, self.H),
            "mass_ratio": mass_ratio,
        }

    def pressure(self, mu: float, mass_ratio: float = 1.0) -> float:
        """The pressure at a mu-ratio, p = g m/(C_D S) mu [Pa], inverting mu_ratio [III.9] for
        the current mass m = mass_ratio m0."""
        return mu * self.planet.g * self.ballistic_coefficient * mass_ratio

    def to_dimensional(
        self,
        upsilon: float,
        mu: float,
        tau: float = 0.0,
        Delta: float = 0.0,
        mass_ratio: float = 1.0,
    ) -> Dict[str, float]:
        """The dimensional state of a non-dimensional one, the inverse of to_nondimensional.

        Parameters
        ----------
        upsilon, mu, tau, Delta : float
            upsilon-number, mu-ratio (> 0) at the mass mass_ratio m0, tau and Delta.
        mass_ratio : float
            m/m0, > 0.

        Returns
        -------
        dict
            V [m/s], h [m] (the atmosphere's altitude of the pressure of mu), t [s], D [m] and
            m [kg].
        """
        checks.positive("mu", mu)
        checks.positive("mass_ratio", mass_ratio)
        p = self.pressure(mu, mass_ratio)
        return {
            "V": upsilon * self.V_H,
            "h": self.atmosphere.altitude_from_pressure(p),
            "t": tau * self.t_H,
            "D": 2.0 * self.H * Delta,
            "m": mass_ratio * self.m0,
        }
