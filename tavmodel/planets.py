"""Planets: the Earth, Mars, Venus and Titan presets and user-defined bodies.

Surface values from the NASA planetary fact sheets (g = GM/R^2); T is the reference temperature
of the isothermal model, so H = R_s T / g is the scale height the non-dimensional scales use.
gamma (ratio of specific heats) is not in the fact sheets: 1.40 for the N2/O2 and N2
atmospheres; for CO2 it falls with temperature, about 1.31 at Mars' 210 K and 1.21 at Venus'
737 K (cp of CO2 from the JANAF tables).

rotation_rate is the sidereal rotation rate 2 pi / P, rad/s, from the sidereal rotation periods
P of the NASA planetary fact sheets (Earth 23.9345 h, Mars 24.6229 h, Venus -5832.6 h: negative,
retrograde, the planet turns westward) and Titan's synchronous rotation with its 15.945-day
orbit (NASA Saturnian satellite fact sheet). Positive turns eastward (prograde). A user-defined
planet does not rotate unless given one.

standard_atmosphere() is the planet's published reference atmosphere (docs/fidelity.md): US
1976 for Earth, VIRA (Venus-GRAM) for Venus, Mars-GRAM and Titan-GRAM mean profiles.
"""

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import Union

from . import checks, codes
from . import parameters as P
from .atmosphere import TABLES, US1976, IsothermalAtmosphere, TabulatedAtmosphere
from .scales import scale_speed, scale_time, upsilon_orbit

HOUR = 3600.0  # s

#: Standard gravity [m/s2], the unit of weight in I_sp and in g_ratio = g/g0.
G0 = 9.80665


@dataclass(frozen=True)
class Planet:
    """A planet with an isothermal reference atmosphere [II.2], SI units; immutable.

    The derived scales (H, V_H, t_H, upsilon_o, g_ratio) are properties, so they always follow
    from the fields by the equations of :mod:`tavmodel.scales`.

    Parameters
    ----------
    name : str
        The planet's name, used in messages ("Earth").
    g : float
        Surface gravity [m/s2], > 0 (constant with altitude, as the scales assume).
    R : float
        Mean radius [m], > 0.
    p0 : float
        Surface pressure [Pa], > 0.
    T : float
        Reference temperature of the isothermal atmosphere [K], > 0.
    R_s : float
        Specific gas constant of the atmosphere [J/(kg K)], > 0.
    gamma : float
        Ratio of specific heats [-], in the range of :data:`tavmodel.parameters.gamma`.
    rotation_rate : float
        Sidereal rotation rate Omega [rad/s]; > 0 prograde (eastward), < 0 retrograde; |Omega|
        below sqrt(g/R), the rate at which the equator would be in orbit. 0 by default.
    standard : str
        Key of the planet's standard atmosphere: "us1976", a key of
        :data:`tavmodel.atmosphere.TABLES`, or "" for none (the default).
    J2 : float
        The unnormalised second zonal harmonic of the gravity field at the radius R [-], in
        [-0.1, 0.1] (dynamics 5 with gravity = 1); 0 by default.

    Raises
    ------
    ValueError
        A field out of its range, naming it as ``NAME.FIELD``, its value and the valid range.
    """

    name: str
    g: float  # surface gravity, m/s^2
    R: float  # mean radius, m
    p0: float  # surface pressure, Pa
    T: float  # reference temperature, K
    R_s: float  # specific gas constant, J/(kg K)
    gamma: float  # ratio of specific heats
    rotation_rate: float = 0.0  # sidereal, rad/s; > 0 prograde (eastward), < 0 retrograde
    standard: str = ""  # key of the standard atmosphere: "us1976" or a key of atmosphere.TABLES
    J2: float = 0.0  # second zonal harmonic at R (dynamics 5, gravity = 1)

    def __post_init__(self) -> None:
        for field in ("g", "R", "p0", "T", "R_s"):
            checks.positive(f"{self.name}.{field}", getattr(self, field))
        P.gamma.check(self.gamma, f"{self.name}.gamma")
        # |Omega| below the rate at which the equator would be in orbit, sqrt(g/R)
        limit = math.sqrt(self.g / self.R)
        checks.in_range(
            f"{self.name}.rotation_rate",
            self.rotation_rate,
            -limit,
            limit,
            low_open=True,
            high_open=True,
            unit=" rad/s",
        )
        checks.one_of(f"{self.name}.standard", self.standard, ("", "us1976", *TABLES))
        checks.in_range(f"{self.name}.J2", self.J2, -0.1, 0.1)

    @property
    def H(self) -> float:
        """Scale height H = R_s T / g [m] (II.2)."""
        return self.R_s * self.T / self.g

    @property
    def V_H(self) -> float:
        """Scale speed V_H = sqrt(2 g H) [m/s] (III.3a)."""
        return scale_speed(self.g, self.H)

    @property
    def t_H(self) -> float:
        """Scale time t_H = sqrt(2 H / g) [s] (III.10)."""
        return scale_time(self.g, self.H)

    @property
    def upsilon_o(self) -> float:
        """Orbital upsilon-number upsilon_o = sqrt(R / (2 H)) [-] (III.4 at V_o = sqrt(g R))."""
        return upsilon_orbit(self.R, self.H)

    @property
    def g_ratio(self) -> float:
        """g/g0 [-], g0 = G0 the standard gravity (the weight unit of I_sp, IV.8)."""
        return self.g / G0

    def atmosphere(self, density_scale: float = 1.0) -> IsothermalAtmosphere:
        """The isothermal exponential atmosphere the scales are built on [II.2].

        Parameters
        ----------
        density_scale : float
            Its density and pressure over the nominal ones at every altitude (a dispersed
            atmosphere): the surface pressure is density_scale p0, H and T unchanged.

        Returns
        -------
        IsothermalAtmosphere
            p = density_scale p0 exp(-h/H) with this planet's p0, T, R_s, g and gamma.
        """
        return IsothermalAtmosphere(self.p0 * density_scale, self.T, self.R_s, self.g, self.gamma)

    def standard_atmosphere(self) -> Union[US1976, TabulatedAtmosphere]:
        """The planet's published reference atmosphere (same interface as :meth:`atmosphere`).

        US 1976 for Earth, VIRA (Venus-GRAM) for Venus, the Mars-GRAM and Titan-GRAM mean
        profiles (docs/fidelity.md); one object per planet, cached.

        Returns
        -------
        US1976 or TabulatedAtmosphere
            The atmosphere of the planet's ``standard`` key.

        Raises
        ------
        ValueError
            The planet has none (a user-defined planet, unless given a ``standard`` key).
        """
        if not self.standard:
            raise ValueError(
                f"planet {self.name!r} has no standard atmosphere; the valid "
                f"planets are {', '.join(p.name for p in BY_INDEX.values())} (or a "
                f"Planet with standard in {('us1976', *TABLES)})"
            )
        return _standard_atmosphere(self.standard, self.name, self.R_s, self.gamma)


@lru_cache(maxsize=None)
def _standard_atmosphere(key, name, R_s, gamma):
    # one object per planet: the tables are parsed once
    if key == "us1976":
        return US1976()
    return TabulatedAtmosphere(name, TABLES[key], R_s, gamma)


def sidereal_rate(period_hours: float) -> float:
    """Omega = 2 pi / P, the rotation rate of a sidereal rotation period P.

    Parameters
    ----------
    period_hours : float
        Sidereal rotation period P [h], nonzero; negative for a retrograde planet.

    Returns
    -------
    float
        Omega [rad/s], negative for a negative period.
    """
    return 2.0 * math.pi / (period_hours * HOUR)


#: The presets: NASA planetary fact sheets (module docstring); Titan rotates synchronously.
#: J2 (unnormalised, at each gravity model's reference radius, taken here at R): Earth EGM2008
#: (Pavlis et al. 2012, JGR 117, B04406); Mars MRO120D (Konopliv et al. 2016, Icarus 274,
#: 253); Venus, Konopliv, Banerdt & Sjogren 1999 (Icarus 139, 3); Titan, Iess et al. 2010
#: (Science 327, 1367).
EARTH = Planet(
    "Earth",
    g=9.807,
    R=6371.0e3,
    p0=101325.0,
    T=288.15,
    R_s=287.05,
    gamma=1.40,
    rotation_rate=sidereal_rate(23.9345),
    standard="us1976",
    J2=1.08262668e-3,
)
MARS = Planet(
    "Mars",
    g=3.728,
    R=3389.5e3,
    p0=636.0,
    T=210.0,
    R_s=191.8,
    gamma=1.31,
    rotation_rate=sidereal_rate(24.6229),
    standard="mars",
    J2=1.9566e-3,
)
VENUS = Planet(
    "Venus",
    g=8.870,
    R=6051.8e3,
    p0=92.0e5,
    T=737.0,
    R_s=191.4,
    gamma=1.21,
    rotation_rate=sidereal_rate(-5832.6),
    standard="venus",
    J2=4.458e-6,
)
TITAN = Planet(
    "Titan",
    g=1.354,
    R=2574.7e3,
    p0=146.7e3,
    T=93.65,
    R_s=304.1,
    gamma=1.40,
    rotation_rate=sidereal_rate(15.945 * 24.0),
    standard="titan",
    J2=3.1808e-5,
)

#: The FMU's `planet` parameter: 0 is non-dimensional mode, 1-4 these bodies (tavmodel.codes).
BY_INDEX = {
    code: {p.name: p for p in (EARTH, MARS, VENUS, TITAN)}[name]
    for code, name in codes.PLANETS.items()
}
BY_NAME = {p.name.lower(): p for p in BY_INDEX.values()}


def get(name_or_index: Union[str, int]) -> Planet:
    """A preset by name or by the FMU's planet index.

    Parameters
    ----------
    name_or_index : str or int
        "Earth", "Mars", "Venus" or "Titan" (case-insensitive, spaces around ignored), or the
        FMU's ``planet`` code 1-4 (:data:`tavmodel.codes.PLANETS`).

    Returns
    -------
    Planet
        The preset.

    Raises
    ------
    ValueError
        An unknown name or code, naming it and the valid ones.
    """
    if isinstance(name_or_index, str):
        key = name_or_index.strip().lower()
        if key not in BY_NAME:
            raise ValueError(f"planet = {name_or_index!r} is not one of {sorted(BY_NAME)}")
        return BY_NAME[key]
    checks.one_of("planet", name_or_index, BY_INDEX)
    return BY_INDEX[name_or_index]
