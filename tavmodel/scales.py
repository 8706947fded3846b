"""Scales and non-dimensional numbers [II, III], and conversions between dimensional and
non-dimensional states.

Written with arithmetic operators only, so each works on plain floats (the FMU runtime) and on
numpy arrays (studies) alike: one place per equation.
"""
from . import checks


def scale_speed(g, H):
    """V_H = sqrt(2 g H), the free-fall speed from one scale height [III.3a]."""
    return (2.0 * g * H) ** 0.5


def scale_time(g, H):
    """t_H = sqrt(2 H / g) = V_H / g [III.10]."""
    return (2.0 * H / g) ** 0.5


def upsilon(V, V_H):
    """upsilon-number v = V / V_H [III.4]."""
    return V / V_H


def mu_ratio(p, g, ballistic_coefficient):
    """mu = (p/g) / (m/(C_D S)) [III.9]: air mass above the vehicle in ballistic coefficients."""
    return p / g / ballistic_coefficient


def tau(t, t_H):
    """tau = t / t_H [III.11]."""
    return t / t_H


def Delta(D, H):
    """Delta = D / (2 H), the non-dimensional distance (dDelta/dtau = v cos theta)."""
    return D / (2.0 * H)


def i_sp(I_sp, t_H):
    """Non-dimensional specific impulse i_sp = I_sp / t_H (I_sp in seconds) [IV.8]."""
    return I_sp / t_H


def upsilon_orbit(R, H):
    """v_o = V_o / V_H = sqrt(R / (2 H)), V_o = sqrt(g R)."""
    return (R / (2.0 * H)) ** 0.5


def upsilon_from_mach(M, gamma):
    """v = sqrt(gamma/2) M [III.7]."""
    return (gamma / 2.0) ** 0.5 * M


def mach_from_upsilon(v, gamma):
    """M = v sqrt(2/gamma), the inverse of III.7."""
    return v * (2.0 / gamma) ** 0.5


def dynamic_pressure(p, v):
    """q = p v^2 [III.5]."""
    return p * v * v


def drag_deceleration(mu, v):
    """Drag deceleration in g's, D/(m g) = mu v^2 [III.8]."""
    return mu * v * v


def load_factor(mu, v, Lambda):
    """Aerodynamic load factor sqrt(L^2 + D^2)/(m g) = mu v^2 sqrt(1 + Lambda^2)."""
    return mu * v * v * (1.0 + Lambda * Lambda) ** 0.5


class Scales:
    """Conversions between a dimensional state (V, h, t, D, m) and the non-dimensional one
    (upsilon, mu, tau, Delta, mass_ratio) for one planet and one vehicle.

    ballistic_coefficient is m0/(C_D S) at the reference mass m0; at mass m the ballistic
    coefficient is that times m/m0 (C_D S fixed, as IV.6 assumes). The atmosphere defaults to the
    planet's isothermal one, whose scale height also sets V_H and t_H; any object with
    pressure(h) and altitude_from_pressure(p) serves (US1976 for Earth, say).
    """

    def __init__(self, planet, ballistic_coefficient, m0=1.0, atmosphere=None):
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

    def to_nondimensional(self, V, h, t=0.0, D=0.0, m=None):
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

    def pressure(self, mu, mass_ratio=1.0):
        """The pressure at a mu-ratio, p = g m/(C_D S) mu, inverting mu_ratio for the current
        mass m = mass_ratio m0."""
        return mu * self.planet.g * self.ballistic_coefficient * mass_ratio

    def to_dimensional(self, upsilon, mu, tau=0.0, Delta=0.0, mass_ratio=1.0):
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
