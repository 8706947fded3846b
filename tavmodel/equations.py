"""Equations of motion and equilibrium relations, one function per equation of the paper
(numbers in the names; docs/model/equations.md derives them, with the paper's errors fixed).

Symbols: v upsilon-number, theta flight-path angle [rad], mu mu-ratio, eta thrust-to-weight,
Lambda lift-to-drag, upsilon_o (v_o) orbital upsilon, i_sp non-dimensional specific impulse,
g_ratio g/g0, all non-dimensional [-] but theta; the rates are per unit tau = t/t_H [III.11].
The algebraic relations use operators only, so they serve floats and numpy arrays (`Real`); the
point-mass equations use math.sin/cos because they run on the FMU's hot path (floats).
"""

from math import cos, sin

from .scales import Real

#: The largest exponent the flight hands to exp() where a state may lie far outside the flight
#: (the integrator's trial stages, ln mu, the ground's m0/m = e^-ln m): e^700 ~ 1.0e304 is still
#: finite with a margin of e^9.78 ~ 1.8e4 below the double's overflow at e^709.78, so a product
#: of it with the other factors of a rate (mu v^2, ...) stays finite or is caught. Beyond it a
#: trial stage is rejected (the step shrinks) or the value is capped there. tavmodel.flight,
#: tavmodel.spherical and the native FMU's C (tav_constants.h) all read it from here.
EXPONENT_CAP = 700.0

# --- point-mass flight over a flat planet with centrifugal relief [IV.4, IV.5, IV.9] -------


def dv_dtau_IV4(v: float, theta: float, mu: float, eta: float) -> float:
    """Tangential equation: dv/dtau = eta - mu v^2 - sin(theta) [IV.4]."""
    return eta - mu * v * v - sin(theta)


def dtheta_dtau_IV5(v: float, theta: float, mu: float, Lambda: float, upsilon_o: float) -> float:
    """Normal equation with centrifugal relief:
    v dtheta/dtau = Lambda mu v^2 - (1 - v^2/upsilon_o^2) cos(theta) [IV.5, V.4]."""
    return (Lambda * mu * v * v - (1.0 - v * v / (upsilon_o * upsilon_o)) * cos(theta)) / v


def dlnmu_dtau_IV9(v: float, theta: float, eta: float, i_sp: float, g_ratio: float) -> float:
    """mu-equation with the sign fix: dln(mu)/dtau = (g/g0) eta/i_sp - 2 v sin(theta) [IV.9].

    The paper prints '-' before the i_sp term; burning propellant lowers m and so raises mu,
    and V.11 follows only from '+'."""
    return g_ratio * eta / i_sp - 2.0 * v * sin(theta)


def dlnm_dtau_IV8(eta: Real, i_sp: Real, g_ratio: Real) -> Real:
    """Mass flow: dln(m)/dtau = -(g/g0) eta / i_sp [IV.8]."""
    return -g_ratio * eta / i_sp


def dDelta_dtau(v: float, theta: float) -> float:
    """Distance flown: dDelta/dtau = v cos(theta) (Delta = D/(2H))."""
    return v * cos(theta)


# --- equilibrium ("aero-surfing") flight [V] ------------------------------------------------


def mu_V7(v: Real, Lambda: Real, upsilon_o: Real) -> Real:
    """Equilibrium mu-ratio: mu = (1/v^2 - 1/upsilon_o^2) / Lambda [V.7]."""
    return (1.0 / (v * v) - 1.0 / (upsilon_o * upsilon_o)) / Lambda


def upsilon_V8(mu: Real, Lambda: Real, upsilon_o: Real) -> Real:
    """Equilibrium speed at a pressure altitude: v = (Lambda mu + 1/upsilon_o^2)^(-1/2) [V.8]."""
    return (Lambda * mu + 1.0 / (upsilon_o * upsilon_o)) ** -0.5


def speed_V9(g: Real, Lambda: Real, rho: Real, ballistic_coefficient: Real, R: Real) -> Real:
    """Dimensional equilibrium speed (Eggers):
    V = sqrt(g) [ (L/D) rho / (2 m/(C_D S)) + 1/R ]^(-1/2) [V.9].

    V in m/s from g [m/s2], Lambda = L/D [-], the air density rho [kg/m3], the ballistic
    coefficient m/(C_D S) [kg/m2] and the radius R [m]."""
    return g**0.5 * (Lambda * rho / (2.0 * ballistic_coefficient) + 1.0 / R) ** -0.5


def dv_dtau_V6(v: Real, theta: Real, eta: Real, Lambda: Real, upsilon_o: Real) -> Real:
    """Combined v-theta equation: dv/dtau = eta - (1 - v^2/upsilon_o^2) (theta + 1/Lambda) [V.6]."""
    return eta - (1.0 - v * v / (upsilon_o * upsilon_o)) * (theta + 1.0 / Lambda)


def theta_V11(v: Real, eta: Real, Lambda: Real, upsilon_o: Real, i_sp: Real, g_ratio: Real) -> Real:
    """Equilibrium flight-path angle [V.11]:
    theta = { eta [ 1/(1-u) + (g/g0) v/(2 i_sp) ] - 1/Lambda } / (1 + v^2), u = v^2/upsilon_o^2."""
    u = v * v / (upsilon_o * upsilon_o)
    return (eta * (1.0 / (1.0 - u) + g_ratio * v / (2.0 * i_sp)) - 1.0 / Lambda) / (1.0 + v * v)


def theta_V13(eta: Real, Lambda: Real) -> Real:
    """Low-speed limit of V.11: theta = eta - 1/Lambda [V.13]."""
    return eta - 1.0 / Lambda


def theta_V14(v: Real, eta: Real, Lambda: Real, upsilon_o: Real) -> Real:
    """V.11 without the i_sp term: theta = (eta/(1-u) - 1/Lambda) / (1 + v^2) [V.14]."""
    u = v * v / (upsilon_o * upsilon_o)
    return (eta / (1.0 - u) - 1.0 / Lambda) / (1.0 + v * v)


# --- equilibrium with theta neglected beside 1/Lambda [VI.1, VII.1] -------------------------


def dv_dtau_VI1(v: Real, eta: Real, Lambda: Real, upsilon_o: Real) -> Real:
    """Lambda dv/dtau = v^2/upsilon_o^2 + Lambda eta - 1 [VI.1; VII.1 with eta = 0]."""
    return (v * v / (upsilon_o * upsilon_o) + Lambda * eta - 1.0) / Lambda
