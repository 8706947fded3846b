"""The inputs and parameters of a flight, each defined once: its default and its valid range.

Each is a :class:`Parameter` named as the FMU's variable (``parameters.eta``,
``parameters.I_sp``); `Flight` and `PlanetFlight` take their defaults from here and check
their arguments with them, the FMUs' variable table takes its start values, min and max from
here, and the native FMU's generator reads the same numbers. A bound that depends on another
argument (``upsilon_0 < upsilon_o``) is checked where both are known and named in
:attr:`Parameter.bound`.

The ranges are as wide as the arithmetic allows: beyond them a term of the equations overflows
or divides by zero (the reasons are in the comments below), far beyond any vehicle.

Standard library only: this module runs inside the FMU.
"""

import math
from typing import Optional, Tuple, Union

from . import checks, codes

Number = Union[int, float]


class Parameter:
    """One input or parameter: its name, default and valid range.

    Parameters
    ----------
    name : str
        The argument's name, also the FMU variable's.
    default : int or float
        The default (the FMU's start value).
    low, high : float
        The ends of the valid range (``-inf``, ``inf`` where there is none).
    low_open, high_open : bool
        Whether an end itself is outside the range.
    unit : str
        The unit as the refusal message writes it after the range ("" for none).
    choices : tuple of int, optional
        The valid codes of an Integer parameter (low and high are then their least and largest).
    declare_high : bool
        Whether the FMUs' modelDescription declares ``high`` as the variable's max (False for
        two overflow guards the published interface never declared: docs/design-decisions.md).
    bound : str
        A bound that depends on another argument, for the documentation ("" for none).
    """

    __slots__ = (
        "name",
        "default",
        "low",
        "high",
        "low_open",
        "high_open",
        "unit",
        "choices",
        "declare_high",
        "bound",
        "_unit_text",
    )

    def __init__(
        self,
        name: str,
        default: Number,
        low: float = -math.inf,
        high: float = math.inf,
        low_open: bool = False,
        high_open: bool = False,
        unit: str = "",
        choices: Optional[Tuple[int, ...]] = None,
        declare_high: bool = True,
        bound: str = "",
    ):
        self.name, self.default = name, default
        self.low, self.high, self.low_open, self.high_open = low, high, low_open, high_open
        self.unit, self.choices, self.declare_high, self.bound = unit, choices, declare_high, bound
        self._unit_text = f" {unit}" if unit else ""

    def __repr__(self) -> str:
        return f"Parameter({self.name!r}, default={self.default!r}, valid {self.range_text()})"

    def range_text(self) -> str:
        """The valid range as the refusal messages write it, e.g. ``[0, 100]`` or ``one of [1, 2,
        3]``."""
        if self.choices is not None:
            return f"one of {sorted(self.choices)}"
        return (
            f"{'(' if self.low_open else '['}{self.low:g}, {self.high:g}"
            f"{')' if self.high_open else ']'}{self._unit_text}"
        )

    def check(self, value: Number, name: Optional[str] = None) -> Number:
        """Return ``value`` if it is valid, else raise ValueError naming the parameter (or
        ``name``, say "Mars.gamma"), the value and the valid range (or the valid choices)."""
        if self.choices is not None:
            return checks.one_of(name or self.name, value, self.choices)
        return checks.interval(
            name or self.name,
            value,
            self.low,
            self.high,
            self.low_open,
            self.high_open,
            self._unit_text,
        )

    @property
    def declared(self) -> Tuple[Optional[Number], Optional[Number]]:
        """(min, max) as the FMUs' modelDescription declares them: the finite ends of the range
        (None for an infinite end and for a high end that is not declared)."""
        if self.choices is not None:
            return min(self.choices), max(self.choices)
        low = self.low if math.isfinite(self.low) else None
        high = self.high if math.isfinite(self.high) and self.declare_high else None
        return low, high


def _code(name: str, default: int, choices: Tuple[int, ...]) -> Parameter:
    return Parameter(name, default, min(choices), max(choices), choices=choices)


# -- the inputs --------------------------------------------------------------------------------
#: Thrust-to-weight ratio F/(m g); 100 g is far beyond any vehicle and keeps IV.4 finite.
eta = Parameter("eta", 0.0, 0.0, 100.0)
#: Lift-to-drag ratio L/D: > 0 (no equilibrium without lift, V.7); below 1e-6
#: mu = (1/v^2 - 1/v_o^2)/Lambda [V.7] overflows.
Lambda = Parameter("Lambda", 2.0, 1e-6, 100.0)

# -- the parameters of every mode ---------------------------------------------------------------
#: The dynamics (tavmodel.codes.LEVELS; dynamics 4 and 5 in planet mode only).
dynamics = _code("dynamics", codes.EQUILIBRIUM_SIMPLE, codes.LEVELS)
#: Initial flight-path angle [rad] (dynamics 3): beyond the vertical there is no angle.
theta_0 = Parameter("theta_0", 0.0, -math.pi / 2, math.pi / 2)
#: Relative tolerance of the DOP853 integrator.
rtol = Parameter("rtol", 1e-12, 1e-14, 1e-3)
#: The FMU's mode: 0 non-dimensional, else a planet preset (tavmodel.codes).
planet = _code("planet", codes.NONDIMENSIONAL, codes.PLANET_MODES)

# -- the non-dimensional mode ---------------------------------------------------------------------
#: Initial upsilon-number V/V_H.
upsilon_0 = Parameter(
    "upsilon_0",
    10.0,
    0.0,
    math.inf,
    low_open=True,
    high_open=True,
    bound="< upsilon_o (equilibrium needs lift, V.4)",
)
#: Initial mu-ratio (dynamics 3): beyond, mu v^2 in IV.4 overflows.
mu_0 = Parameter("mu_0", 0.004, 1e-100, 1e100)
#: Orbital upsilon-number sqrt(R/(2H)): > 1, up to 1e4 (the presets have 19-27).
upsilon_o = Parameter("upsilon_o", 19.4, 1.0, 1e4, low_open=True, declare_high=False)
#: Non-dimensional specific impulse I_sp/t_H: real engines give 0.1-100; a subnormal i_sp made
#: the mass flow of IV.8 and theta of V.11 overflow.
i_sp = Parameter("i_sp", 10.0, 1e-6, math.inf, high_open=True)
#: g/g0: real planets 0.1-3; a huge g_ratio made IV.8, IV.9 and V.11 overflow.
g_ratio = Parameter("g_ratio", 1.0, 0.0, 1e3, low_open=True)
#: The upsilon-number at which a glide counts as at rest: >= 1e-6 keeps 1/v^2 in V.7 finite.
upsilon_rest = Parameter("upsilon_rest", 0.01, 1e-6, math.inf, high_open=True, bound="< upsilon_0")
#: Ratio of specific heats: > 1 for any gas, 5/3 for a monatomic one.
gamma = Parameter("gamma", 1.4, 1.0, 5.0 / 3.0, low_open=True)

# -- planet mode ----------------------------------------------------------------------------------
#: Ballistic coefficient m0/(C_D S) [kg/m2]: parachutes ~1, capsules ~300, slender darts ~1e4;
#: far outside, mu overflows (dynamics 3).
ballistic_coefficient = Parameter("ballistic_coefficient", 400.0, 1e-3, 1e7, unit="kg/m2")
#: Initial airspeed [m/s].
V_0 = Parameter(
    "V_0",
    4000.0,
    0.0,
    math.inf,
    low_open=True,
    high_open=True,
    unit="m/s",
    bound="< the planet's orbital speed upsilon_o V_H",
)
#: Initial altitude [m] (dynamics 3), up to 1000 km.
h_0 = Parameter("h_0", 40000.0, 0.0, 1e6, unit="m", declare_high=False)
#: Specific impulse [s].
I_sp = Parameter("I_sp", 400.0, 0.0, math.inf, low_open=True, high_open=True, unit="s")
#: The airspeed at which a glide counts as at rest [m/s].
V_rest = Parameter(
    "V_rest",
    4.0,
    0.0,
    math.inf,
    low_open=True,
    high_open=True,
    unit="m/s",
    bound="< V_0, and V_rest/V_H >= 1e-6 (upsilon_rest)",
)

# -- planet mode at dynamics 4 (tavmodel.spherical) ---------------------------------------------
#: The planet's rotation (dynamics 4): 0 non-rotating, 1 the flight due east along the equator,
#: 2 due west, at the planet's sidereal rate (tavmodel.spherical.ROTATIONS).
rotation = _code("rotation", 0, (0, 1, 2))
#: The atmosphere (dynamics 4): 0 the planet's isothermal one (as levels 1-3), 1 its standard
#: atmosphere (planets.Planet.standard_atmosphere).
atmosphere = _code("atmosphere", 0, (0, 1))

# -- planet mode, every dynamics ----------------------------------------------------------------
#: The atmosphere's density (and pressure) over the nominal one at every altitude, the largest
#: uncertainty of a real entry (a Monte Carlo set disperses it): (0, 10], beyond any measured
#: departure (Mars' dust storms move it by some 50 %). Planet mode only.
density_scale = Parameter("density_scale", 1.0, 0.0, 10.0, low_open=True)

# -- planet mode at dynamics 5 (tavmodel.spherical3d) --------------------------------------------
#: The bank angle [rad], an input (dynamics 5): 0 lift up, > 0 lift to the right of the velocity
#: (a vehicle flying north turns east). Any finite angle.
sigma = Parameter("sigma", 0.0, -math.inf, math.inf, low_open=True, high_open=True, unit="rad")
#: The start's geocentric latitude [rad] (dynamics 5).
latitude_0 = Parameter("latitude_0", 0.0, -math.pi / 2, math.pi / 2, unit="rad")
#: The start's longitude [rad], east positive (dynamics 5): two turns either way.
longitude_0 = Parameter("longitude_0", 0.0, -2.0 * math.pi, 2.0 * math.pi, unit="rad")
#: The start's heading [rad], the azimuth of the planet-relative velocity clockwise from north
#: (dynamics 5): pi/2 is due east, level 4's way.
heading_0 = Parameter("heading_0", math.pi / 2, 0.0, 2.0 * math.pi, high_open=True, unit="rad")
#: The gravity field (dynamics 5): 0 inverse-square, 1 with the planet's J2 (planets.Planet.J2).
gravity = _code("gravity", 0, (0, 1))

_ETA, _LAMBDA = eta, Lambda

#: Every parameter and input by name.
PARAMETERS = {
    p.name: p
    for p in (
        eta,
        Lambda,
        dynamics,
        upsilon_0,
        theta_0,
        mu_0,
        upsilon_o,
        i_sp,
        g_ratio,
        rtol,
        upsilon_rest,
        gamma,
        planet,
        ballistic_coefficient,
        V_0,
        h_0,
        I_sp,
        V_rest,
        rotation,
        atmosphere,
        density_scale,
        sigma,
        latitude_0,
        longitude_0,
        heading_0,
        gravity,
    )
}


#: The inputs and parameters of dynamics 5 (the other levels take only their defaults).
LEVEL5_PARAMETERS = {p.name: p for p in (latitude_0, longitude_0, heading_0, gravity, sigma)}


def check_inputs(eta: float, Lambda: float) -> None:
    """Raise ValueError unless both inputs are in their ranges (eta checked first).

    Parameters
    ----------
    eta : float
        Thrust-to-weight ratio F/(m g).
    Lambda : float
        Lift-to-drag ratio L/D.
    """
    _ETA.check(eta)
    _LAMBDA.check(Lambda)


__all__ = [
    "LEVEL5_PARAMETERS",
    "PARAMETERS",
    "Parameter",
    "check_inputs",
    *PARAMETERS,
]
