"""Atmosphere models: an isothermal exponential atmosphere, the U.S. Standard Atmosphere 1976,
and the tabulated standard atmospheres of Venus, Mars and Titan (TabulatedAtmosphere; sources
in the generated modules tavmodel/_atmosphere_*.py and in docs/fidelity.md).

IsothermalAtmosphere  p = p0 exp(-h/H), H = R_s T / g [II.2 of the seed paper]; the model the
                      non-dimensional scales are built on, for any planet.
US1976                NOAA/NASA/USAF, U.S. Standard Atmosphere, 1976, NOAA-S/T 76-1562
                      (U.S. Government Printing Office, Washington D.C., 1976), 0 to 1000 km
                      geometric altitude.

Only the standard library is imported (math, bisect): this module runs inside the FMU, whose
runtime has no numpy. Every function takes and returns plain floats (np.vectorize them for arrays).
Altitudes are geometric metres above sea level, SI units throughout.

US1976, how it is computed
  0-86 km   the standard's defining layers, closed form: seven layers linear in molecular-scale
            temperature T_M versus geopotential altitude H = r0 Z / (r0 + Z), pressure from the
            hydrostatic equation with M0; kinetic temperature T = T_M M/M0 with M/M0 from Table 8
            of the standard (80-86 km, linear in Z; M/M0 = 1 below 80 km).
  86-1000 km  temperature from the standard's closed forms (isothermal, elliptical, linear,
            exponential segments); pressure and density interpolated in a table of the standard's
            values (below), piecewise cubic Hermite in ln p and ln rho with the tabulated
            logarithmic slopes, so d ln p/dZ is continuous inside each smooth piece of the model.

The table was generated once, offline, from the standard's high-altitude equations (number
densities of N2, O, O2, Ar, He and H from the diffusion and mixing equations, eqs. 33-40), using
the building blocks of the `ussa1976` package 0.3.4 (https://github.com/rayference/ussa1976) on a
uniform 2 m grid (converged to 1e-8), with two corrections that make it reproduce the standard:
  * atomic oxygen below 115 km mixes with the mean molar mass M0 below 100 km (M(N2) above), as O2
    does; ussa1976 0.3.4 uses M(N2) throughout for O, which leaves its n(O) 7 % above Table VIII
    from 100 km up and its pressure 0.3 % high at 100 km, 1.3 % at 120 km, up to 6 % at 300-500 km;
  * Ar and He mix with the N2+O+O2 mean molar mass above 100 km (Table VIII then within 2e-4).
That generator is tools/gen_us1976_table.py, which writes the table as the module
tavmodel/_us1976_table.py; the tabulated slopes are differences on its grid that never straddle
a breakpoint of the model. Nodes every 1 km to 150 km (0.5 km from 105 km and 0.25 km from
108 km, where the elliptical temperature segment bends sharply before 110 km), 2 km to 200 km,
5 km to 500 km, 10 km to 1000 km; each breakpoint (86, 91, 95, 97, 100, 110, 115, 120, 150,
500 km) twice, with its left and right slopes.

Two adjustments keep pressure continuous and strictly decreasing, so that its inverse is well
defined: the standard's two regions differ by 1.1e-5 in pressure at 86 km (its 86 km number
densities are printed to 7 digits), so all tabulated p and rho are scaled by one factor (number
densities scaled, T kept) to join the layers below; and the standard switches atomic hydrogen on
at 150 km, a 7e-6 step up in pressure, which the table folds into the interval 149-150 km.

Accuracy (measured in tests/model/test_atmosphere.py):
  * interpolation against the generator: ln p within 2.7e-7 and ln rho within 6.7e-7 from 86 to
    1000 km, except ln p within 7.3e-6 in 149-150 km (the hydrogen step); scale_height within
    5e-6 of the generator's -1/(d ln p/dZ), 2.5e-4 in 149-150 km;
  * against the published Table I: T within its printed 0.01 K, p within 7e-5 (5 digits), rho
    within the rounding of its 4 digits;
  * against the stock ussa1976 package: 0-86 km p and rho within 1.1e-5 (it computes M0 =
    28.964425 from the composition instead of the standard's 28.9644), T_M to rounding; 86-95 km
    within 7.4e-4; above 95 km its oxygen error (above).

scale_height(h) is -1 / (d ln p / dh) of this pressure. Below 86 km that is R* T_M / (M0 g(h)) =
R_s T_M / g(h), the standard's pressure scale height H_P. Above 86 km the standard's pressure is
not exactly hydrostatic for its mean molar mass M (N2 is integrated with M0 up to 100 km, the
species separate by diffusion), so there -1/(d ln p/dh) differs from R* T/(M g) by up to 1.5 %
near 100 km and by less than 1e-4 above 130 km.
"""

import math
from bisect import bisect_right
from types import ModuleType
from typing import Tuple

from . import _atmosphere_mars, _atmosphere_titan, _atmosphere_venus, checks
from . import parameters as P
from ._us1976_table import TABLE_ABOVE_86KM as _TABLE_ABOVE_86KM


class IsothermalAtmosphere:
    """p = p0 exp(-h/H) with H = R_s T / g [II.2]; T, g and the composition fixed.

    Defined for every finite altitude, negative ones included. Every method takes plain floats.

    Parameters
    ----------
    p0 : float
        Surface pressure [Pa], > 0.
    T : float
        Temperature [K], > 0.
    R_s : float
        Specific gas constant [J/(kg K)], > 0.
    g : float
        Gravity [m/s2], > 0, constant with altitude (as the scales assume).
    gamma : float
        Ratio of specific heats [-], in the range of :data:`tavmodel.parameters.gamma`.

    Attributes
    ----------
    H : float
        Scale height R_s T / g [m] (II.2).

    Raises
    ------
    ValueError
        An argument out of its range, naming it, its value and the valid range; each method
        likewise for a non-finite altitude h (or a non-positive pressure p).
    """

    def __init__(self, p0: float, T: float, R_s: float, g: float, gamma: float) -> None:
        checks.positive("p0", p0, " Pa")
        checks.positive("T", T, " K")
        checks.positive("R_s", R_s, " J/(kg K)")
        checks.positive("g", g, " m/s2")
        P.gamma.check(gamma)
        self.p0 = float(p0)
        self.T = float(T)
        self.R_s = float(R_s)
        self.g = float(g)
        self.gamma = float(gamma)
        self.H = self.R_s * self.T / self.g

    def __repr__(self):
        return (
            f"IsothermalAtmosphere(p0={self.p0!r}, T={self.T!r}, R_s={self.R_s!r}, "
            f"g={self.g!r}, gamma={self.gamma!r})"
        )

    def pressure(self, h: float) -> float:
        """Pressure p0 exp(-h/H) [Pa] at the altitude h [m] (II.2)."""
        checks.finite("h", h)
        return self.p0 * math.exp(-h / self.H)

    def temperature(self, h: float) -> float:
        """Temperature [K] at h [m]: T everywhere."""
        checks.finite("h", h)
        return self.T

    def density(self, h: float) -> float:
        """Density p / (R_s T) [kg/m3] at h [m] (ideal gas)."""
        return self.pressure(h) / (self.R_s * self.T)

    def scale_height(self, h: float) -> float:
        """Pressure scale height -1/(d ln p/dh) [m] at h [m]: H everywhere [II.2]."""
        checks.finite("h", h)
        return self.H

    def speed_of_sound(self, h: float) -> float:
        """Speed of sound sqrt(gamma R_s T) [m/s] at h [m] (the one III.7 uses)."""
        checks.finite("h", h)
        return math.sqrt(self.gamma * self.R_s * self.T)

    def altitude_from_pressure(self, p: float) -> float:
        """Altitude h = H ln(p0/p) [m] of the pressure p [Pa], any p > 0: the inverse of
        :meth:`pressure` [II.2]."""
        checks.positive("p", p, " Pa")
        return self.H * math.log(self.p0 / p)


# ---- U.S. Standard Atmosphere 1976: constants of the standard ---------------------------------

R_STAR = 8314.32  # J/(kmol K), the standard's value (not CODATA), so its tables are reproduced
M0 = 28.9644  # kg/kmol, sea-level mean molar mass
G0 = 9.80665  # m/s^2
R0 = 6356.766e3  # m, effective Earth radius of the geopotential conversion
GAMMA = 1.40
P0 = 101325.0  # Pa
T0 = 288.15  # K
R_AIR = R_STAR / M0  # 287.053 J/(kg K)

_Z_86 = 86000.0
_H_BASE = (0.0, 11000.0, 20000.0, 32000.0, 47000.0, 51000.0, 71000.0)  # geopotential m
_LAPSE = (-6.5e-3, 0.0, 1.0e-3, 2.8e-3, 0.0, -2.8e-3, -2.0e-3)  # K per geopotential m
_GMR = G0 * M0 / R_STAR  # K/m, the hydrostatic constant of the layers


def _layer_bases():
    # Base values chained through the layers, as the standard derives them, so each layer is
    # continuous with the one below rather than with rounded published base pressures.
    t_base, p_base = [T0], [P0]
    for b in range(1, len(_H_BASE)):
        dh = _H_BASE[b] - _H_BASE[b - 1]
        t, p, lapse = t_base[-1], p_base[-1], _LAPSE[b - 1]
        if lapse == 0.0:
            p_base.append(p * math.exp(-_GMR * dh / t))
        else:
            p_base.append(p * ((t + lapse * dh) / t) ** (-_GMR / lapse))
        t_base.append(t + lapse * dh)
    return tuple(t_base), tuple(p_base)


_T_BASE, _P_BASE = _layer_bases()
# descending pressures negated, for bisect in the inverse
_NEG_P_BASE = tuple(-p for p in _P_BASE)

# Table 8 of the standard: M/M0 at Z = 80.0, 80.5, ..., 86.0 km. Dissociation of O2 starts here;
# the standard keeps T_M (and so p and rho) on the M0 layers and reports kinetic T = T_M M/M0.
_M_RATIO_Z0 = 80000.0
_M_RATIO_DZ = 500.0
_M_RATIO = (
    1.000000, 0.999996, 0.999989, 0.999971, 0.999941, 0.999909, 0.999870,
    0.999829, 0.999786, 0.999741, 0.999694, 0.999641, 0.999579,
)  # fmt: skip


def _geopotential(z):
    return R0 * z / (R0 + z)


def _low_layer(z):
    """(layer index, geopotential altitude, molecular-scale temperature) for 0 <= z <= 86 km."""
    H = _geopotential(z)
    b = min(bisect_right(_H_BASE, H) - 1, len(_H_BASE) - 1)
    return b, H, _T_BASE[b] + _LAPSE[b] * (H - _H_BASE[b])


def _low_pressure(b, H, t_m):
    if _LAPSE[b] == 0.0:
        return _P_BASE[b] * math.exp(-_GMR * (H - _H_BASE[b]) / _T_BASE[b])
    return _P_BASE[b] * (t_m / _T_BASE[b]) ** (-_GMR / _LAPSE[b])


def _m_ratio(z):
    if z <= _M_RATIO_Z0:
        return 1.0
    x = (z - _M_RATIO_Z0) / _M_RATIO_DZ
    i = min(int(x), len(_M_RATIO) - 2)
    f = x - i
    return _M_RATIO[i] + f * (_M_RATIO[i + 1] - _M_RATIO[i])


# Kinetic temperature above 86 km, the standard's segments (eqs. 25-31). The elliptical
# segment's rounded constants give 239.99973 K at 110 km against T9 = 240 K above; kept as
# published.
_T7, _Z8, _Z9, _Z10 = 186.8673, 91000.0, 110000.0, 120000.0
_TC, _A_ELL, _a_ELL = 263.1905, -76.3232, -19942.9
_T9, _LK9, _T10, _T_INF = 240.0, 12.0e-3, 360.0, 1000.0
_LAMBDA = _LK9 / (_T_INF - _T10)  # 1.875e-5 /m


def _high_temperature(z):
    if z <= _Z8:
        return _T7
    if z <= _Z9:
        x = (z - _Z8) / _a_ELL
        return _TC + _A_ELL * math.sqrt(1.0 - x * x)
    if z <= _Z10:
        return _T9 + _LK9 * (z - _Z9)
    xi = (z - _Z10) * (R0 + _Z10) / (R0 + z)
    return _T_INF - (_T_INF - _T10) * math.exp(-_LAMBDA * xi)


def _unpack_table():
    # ln p and ln rho vary smoothly and almost linearly, so Hermite cubics in the logarithms need
    # few nodes; the tabulated scale heights give each cubic its end slopes.
    z = [r[0] for r in _TABLE_ABOVE_86KM]
    lnp = [math.log(r[1]) for r in _TABLE_ABOVE_86KM]
    dlnp = [-1.0 / r[2] for r in _TABLE_ABOVE_86KM]
    lnr = [math.log(r[3]) for r in _TABLE_ABOVE_86KM]
    dlnr = [-1.0 / r[4] for r in _TABLE_ABOVE_86KM]
    b, H, t_m = _low_layer(_Z_86)
    shift = math.log(_low_pressure(b, H, t_m)) - lnp[0]  # see module docstring: continuity at 86 km
    lnp = [v + shift for v in lnp]
    lnr = [v + shift for v in lnr]
    lnp[0] = math.log(_low_pressure(b, H, t_m))  # exact, not merely within rounding
    return tuple(z), tuple(lnp), tuple(dlnp), tuple(lnr), tuple(dlnr)


_TZ, _TLNP, _TDLNP, _TLNR, _TDLNR = _unpack_table()
_TNEG_LNP = tuple(-v for v in _TLNP)  # non-decreasing, for bisect in the inverse
_Z_MAX = _TZ[-1]


def _segment(z):
    # bisect_right skips the zero-length interval between a breakpoint's two rows
    return min(bisect_right(_TZ, z) - 1, len(_TZ) - 2)


def _hermite(zs, i, z, y, dy):
    """Value and derivative at z of the cubic Hermite on interval i of nodes zs, with node
    values y and node slopes dy."""
    z0 = zs[i]
    h = zs[i + 1] - z0
    t = (z - z0) / h
    y0, y1, m0, m1 = y[i], y[i + 1], dy[i] * h, dy[i + 1] * h
    t2 = t * t
    t3 = t2 * t
    value = (
        (2.0 * t3 - 3.0 * t2 + 1.0) * y0
        + (t3 - 2.0 * t2 + t) * m0
        + (-2.0 * t3 + 3.0 * t2) * y1
        + (t3 - t2) * m1
    )
    slope = (
        (6.0 * t2 - 6.0 * t) * (y0 - y1)
        + (3.0 * t2 - 4.0 * t + 1.0) * m0
        + (3.0 * t2 - 2.0 * t) * m1
    ) / h
    return value, slope


def _hermite_root(zs, i, y, dy, target):
    """z in interval i where the decreasing Hermite of _hermite equals target.

    The cubic is monotone on the interval (Fritsch-Carlson conditions hold for every table
    interval, checked by the tests), so safeguarded Newton converges to the unique root."""
    z0, z1 = zs[i], zs[i + 1]
    y0, y1 = y[i], y[i + 1]
    lo, hi = z0, z1
    z = z0 + (z1 - z0) * (target - y0) / (y1 - y0)
    for _ in range(100):
        v, dv = _hermite(zs, i, z, y, dy)
        f = v - target
        if f > 0.0:
            lo = z
        else:
            hi = z
        if f == 0.0 or hi - lo <= 1e-9:
            break
        z_new = z - f / dv if dv < 0.0 else 0.5 * (lo + hi)
        if not (lo < z_new < hi):
            z_new = 0.5 * (lo + hi)
        if abs(z_new - z) <= 1e-10:
            z = z_new
            break
        z = z_new
    return z


class US1976:
    """U.S. Standard Atmosphere 1976 (NOAA-S/T 76-1562), 0 to 1000 km geometric altitude.

    All methods take geometric altitude h in metres (plain floats). temperature() is the
    kinetic temperature (T_M M/M0 from 80 to 86 km, per Table 8 of the standard);
    molecular_scale_temperature() is T_M. How each quantity is computed and how closely it
    reproduces the standard's tables: the module docstring.

    Attributes
    ----------
    h_min, h_max : float
        The range of altitudes [m], 0 to 1000 km.
    p_min, p_max : float
        The pressures [Pa] at h_max and at h_min (101325 Pa).
    gamma : float
        Ratio of specific heats, 1.40 [-].
    R_air : float
        Specific gas constant R*/M0 of sea-level air [J/(kg K)].

    Raises
    ------
    ValueError
        From every method, for h outside [h_min, h_max] or not finite (p outside
        [p_min, p_max] for altitude_from_pressure), naming the value and the range.
    TypeError
        From every method, for an h (or p) that is not a number.
    """

    h_min = 0.0
    h_max = _Z_MAX
    p_max = P0
    p_min = math.exp(_TLNP[-1])
    gamma = GAMMA
    R_air = R_AIR

    def __repr__(self):
        return "US1976()"

    def _check_h(self, h):
        if not (isinstance(h, (int, float)) or hasattr(h, "__float__")):
            raise TypeError(f"h = {h!r} is not a number")
        h = float(h)
        if not (self.h_min <= h <= self.h_max):  # also refuses nan
            raise ValueError(
                f"h = {h!r} m is outside the US 1976 range [{self.h_min:.0f}, {self.h_max:.0f}] m"
            )
        return h

    def pressure(self, h: float) -> float:
        """Pressure [Pa] at h [m]: the standard's hydrostatic layers to 86 km, its tabulated
        values interpolated above."""
        z = self._check_h(h)
        if z <= _Z_86:
            return _low_pressure(*_low_layer(z))
        i = _segment(z)
        return math.exp(_hermite(_TZ, i, z, _TLNP, _TDLNP)[0])

    def temperature(self, h: float) -> float:
        """Kinetic temperature [K] at h [m] (the standard's eqs. 25-31 above 86 km)."""
        z = self._check_h(h)
        if z <= _Z_86:
            return _low_layer(z)[2] * _m_ratio(z)
        return _high_temperature(z)

    def molecular_scale_temperature(self, h: float) -> float:
        """T_M = T M0/M [K] at h [m]: the temperature the standard's 0-86 km layers are linear
        in."""
        z = self._check_h(h)
        if z <= _Z_86:
            return _low_layer(z)[2]
        return _high_temperature(z) * M0 / self.mean_molar_mass(z)

    def mean_molar_mass(self, h: float) -> float:
        """Mean molar mass M [kg/kmol] at h [m] (M0 = 28.9644 below 80 km, Table 8 to 86 km,
        rho R* T / p above)."""
        z = self._check_h(h)
        if z <= _Z_86:
            return M0 * _m_ratio(z)
        return self.density(z) * R_STAR * _high_temperature(z) / self.pressure(z)

    def density(self, h: float) -> float:
        """Mass density [kg/m3] at h [m]."""
        z = self._check_h(h)
        if z <= _Z_86:
            b, H, t_m = _low_layer(z)
            return _low_pressure(b, H, t_m) * M0 / (R_STAR * t_m)
        i = _segment(z)
        return math.exp(_hermite(_TZ, i, z, _TLNR, _TDLNR)[0])

    def speed_of_sound(self, h: float) -> float:
        """Speed of sound sqrt(gamma p / rho) = sqrt(gamma R* T / M) [m/s] at h [m], gamma 1.4.

        The standard defines it to 86 km only (there with T_M and M0, the same value); above,
        this is the same ideal-gas formula with the local mean molar mass, for Mach numbers of
        a vehicle flying there, not a statement about sound propagating in a rarefied gas.
        """
        z = self._check_h(h)
        if z <= _Z_86:
            return math.sqrt(GAMMA * R_STAR * _low_layer(z)[2] / M0)
        return math.sqrt(GAMMA * self.pressure(z) / self.density(z))

    def gravity(self, h: float) -> float:
        """Gravity g0 (r0/(r0 + h))^2 [m/s2] at h [m], r0 the standard's effective radius."""
        z = self._check_h(h)
        r = R0 / (R0 + z)
        return G0 * r * r

    def scale_height(self, h: float) -> float:
        """Local pressure scale height -1 / (d ln p / dh) [m] at h [m].

        Below 86 km this equals R* T_M / (M0 g(h)); above, see the module docstring.
        """
        z = self._check_h(h)
        if z <= _Z_86:
            t_m = _low_layer(z)[2]
            r = R0 / (R0 + z)
            return R_STAR * t_m / (M0 * G0 * r * r)
        i = _segment(z)
        return -1.0 / _hermite(_TZ, i, z, _TLNP, _TDLNP)[1]

    def altitude_from_pressure(self, p: float) -> float:
        """Geometric altitude h [m] where pressure(h) == p, for p [Pa] in [p_min, p_max]: the
        layers' closed-form inverse to 86 km, a safeguarded Newton root of the table above."""
        if not (isinstance(p, (int, float)) or hasattr(p, "__float__")):
            raise TypeError(f"p = {p!r} is not a number")
        p = float(p)
        if not (self.p_min <= p <= self.p_max):
            raise ValueError(
                f"p = {p!r} Pa is outside the US 1976 range "
                f"[{self.p_min:.6g}, {self.p_max:.6g}] Pa (h from {self.h_max:.0f} m down to 0 m)"
            )
        if p >= math.exp(_TLNP[0]):
            return self._low_altitude_from_pressure(p)
        return self._high_altitude_from_pressure(math.log(p))

    @staticmethod
    def _low_altitude_from_pressure(p):
        # closed-form inverse of each layer, then geopotential -> geometric
        b = bisect_right(_NEG_P_BASE, -p) - 1
        if _LAPSE[b] == 0.0:
            H = _H_BASE[b] - _T_BASE[b] / _GMR * math.log(p / _P_BASE[b])
        else:
            t_m = _T_BASE[b] * (p / _P_BASE[b]) ** (-_LAPSE[b] / _GMR)
            H = _H_BASE[b] + (t_m - _T_BASE[b]) / _LAPSE[b]
        return min(R0 * H / (R0 - H), _Z_86)

    @staticmethod
    def _high_altitude_from_pressure(lnp):
        i = min(bisect_right(_TNEG_LNP, -lnp) - 1, len(_TZ) - 2)
        return _hermite_root(_TZ, i, _TLNP, _TDLNP, lnp)


# ---- published reference atmospheres of Venus, Mars and Titan ---------------------------------


def pchip_slopes(x: Tuple[float, ...], y: Tuple[float, ...]) -> Tuple[float, ...]:
    """The monotone (PCHIP) node slopes dy/dx of the data y at the strictly increasing nodes x, as
    scipy.interpolate.PchipInterpolator computes them (Fritsch and Butland 1984, SIAM J. Sci.
    Stat. Comput. 5(2), 300-304: a weighted harmonic mean of the neighbouring secants, 0 at a
    local extremum or a flat secant; at the ends the three-point formula, limited to keep the
    Fritsch-Carlson monotonicity conditions).

    The cubic Hermite through (x, y) with these slopes is C1 and never overshoots the data: it
    is monotone wherever the data are, and stays between the neighbouring node values.

    Parameters
    ----------
    x, y : tuple of float
        The nodes (at least two, strictly increasing) and the values there.

    Returns
    -------
    tuple of float
        The slope at each node.
    """
    n = len(x)
    h = [x[i + 1] - x[i] for i in range(n - 1)]
    d = [(y[i + 1] - y[i]) / h[i] for i in range(n - 1)]
    if n == 2:
        return (d[0], d[0])
    m = [0.0] * n
    for k in range(1, n - 1):
        if d[k - 1] == 0.0 or d[k] == 0.0 or (d[k - 1] > 0.0) != (d[k] > 0.0):
            continue
        w1, w2 = 2.0 * h[k] + h[k - 1], h[k] + 2.0 * h[k - 1]
        m[k] = 1.0 / ((w1 / d[k - 1] + w2 / d[k]) / (w1 + w2))
    m[0] = _pchip_end(h[0], h[1], d[0], d[1])
    m[-1] = _pchip_end(h[-1], h[-2], d[-1], d[-2])
    return tuple(m)


def _sign(v):
    return (v > 0.0) - (v < 0.0)


def _pchip_end(h0, h1, d0, d1):
    # scipy's PchipInterpolator._edge_case
    m = ((2.0 * h0 + h1) * d0 - h0 * d1) / (h0 + h1)
    if _sign(m) != _sign(d0):
        return 0.0
    if _sign(d0) != _sign(d1) and abs(m) > 3.0 * abs(d0):
        return 3.0 * d0
    return m


class TabulatedAtmosphere:
    """A planet's standard atmosphere from a published table of T, p and rho by altitude.

    Inside the table: ln p is a cubic Hermite through the nodes with the generator's monotone
    (PCHIP) slopes, so p falls strictly and its inverse is unique; T and Z = p/(rho R_s T) of
    the table are cubic Hermites through the nodes with the PCHIP slopes of :func:`pchip_slopes`
    (computed here, from the table and R_s), and rho = p / (Z R_s T), so p = Z rho R_s T holds
    everywhere, rho is the published value at every node, and p, T, Z, rho and the speed of
    sound are continuous with continuous first derivatives through every node (a kink in
    rho's slope at every node would make the integrator reject a step at each). Z carries what a
    single R_s cannot: the table's own mean molar mass (it falls in a thermosphere: Z = 2.2 at
    150 km on Venus) and any non-ideal gas in it (Z = 0.95 at Titan's surface). Above the
    table: isothermal at the top temperature, p = p_top exp(-(h - h_top)/H_top) with the top's
    local scale height, any altitude. Below it (integrator trial steps, terrain below the datum
    such as Hellas at -8 km on Mars): isothermal at the bottom values with the bottom's scale
    height, down to h_min = h_bottom - H_bottom (at these two ends alone the slopes of T and Z
    jump to 0). speed_of_sound is sqrt(gamma p/rho) with the planet's gamma.

    Arguments: name (for messages), a generated table module (Z_M, T_K, P_PA, RHO, D_LNP_DZ,
    SOURCE), the planet's specific gas constant R_s and gamma.

    Parameters
    ----------
    name : str
        The planet's name, for messages ("Mars").
    table : module
        A generated table module of :data:`TABLES`: Z_M [m], T_K [K], P_PA [Pa], RHO [kg/m3],
        D_LNP_DZ [1/m] and SOURCE (the publication).
    R_s : float
        The planet's specific gas constant [J/(kg K)], > 0.
    gamma : float
        Ratio of specific heats [-], in the range of :data:`tavmodel.parameters.gamma`.

    Attributes
    ----------
    source : str
        The table's published source.
    h_bottom, h_top : float
        The table's lowest and highest altitudes [m].
    H_bottom, H_top : float
        The local scale heights there [m], which continue the table isothermally.
    h_min : float
        The lowest altitude answered, h_bottom - H_bottom [m].
    p_max : float
        The pressure at h_min [Pa].

    Raises
    ------
    ValueError
        R_s or gamma out of range; from every method, h below h_min or not finite (p outside
        (0, p_max] for altitude_from_pressure), naming the value and the range.
    TypeError
        From every method, for an h (or p) that is not a number.
    """

    def __init__(self, name: str, table: ModuleType, R_s: float, gamma: float) -> None:
        checks.positive("R_s", R_s, " J/(kg K)")
        P.gamma.check(gamma)
        self.name = name
        self.source = table.SOURCE
        self.R_s = float(R_s)
        self.gamma = float(gamma)
        self._z = tuple(table.Z_M)
        self._T = tuple(table.T_K)
        self._lnp = tuple(math.log(p) for p in table.P_PA)
        self._neg_lnp = tuple(-v for v in self._lnp)
        self._dlnp = tuple(table.D_LNP_DZ)
        self._Z = tuple(p / (r * self.R_s * t) for p, r, t in zip(table.P_PA, table.RHO, table.T_K))
        self._dT = pchip_slopes(self._z, self._T)
        self._dZ = pchip_slopes(self._z, self._Z)
        self.h_bottom, self.h_top = self._z[0], self._z[-1]
        self.H_bottom = -1.0 / self._dlnp[0]
        self.H_top = -1.0 / self._dlnp[-1]
        self.h_min = self.h_bottom - self.H_bottom
        self.p_max = math.exp(self._lnp[0] + 1.0)  # the pressure at h_min
        self._n = len(self._z)

    def __repr__(self):
        return f"TabulatedAtmosphere({self.name!r})"

    def _check_h(self, h):
        if not (isinstance(h, (int, float)) or hasattr(h, "__float__")):
            raise TypeError(f"h = {h!r} is not a number")
        h = float(h)
        if not (self.h_min <= h < math.inf):  # also refuses nan
            raise ValueError(
                f"h = {h!r} m is outside the {self.name} standard atmosphere's "
                f"range [{self.h_min:.6g}, inf) m"
            )
        return h

    def _locate(self, h):
        """(interval index, fraction) inside the table; index -1 below it, n - 1 above."""
        if h < self.h_bottom:
            return -1, 0.0
        if h >= self.h_top:
            return self._n - 1, 0.0
        i = bisect_right(self._z, h) - 1
        return i, (h - self._z[i]) / (self._z[i + 1] - self._z[i])

    def _ln_pressure(self, h):
        i, _ = self._locate(h)
        if i < 0:
            return self._lnp[0] - (h - self.h_bottom) / self.H_bottom
        if i == self._n - 1:
            return self._lnp[-1] - (h - self.h_top) / self.H_top
        return _hermite(self._z, i, h, self._lnp, self._dlnp)[0]

    def _column(self, column, slopes, h):
        i, _ = self._locate(h)
        if i < 0:
            return column[0]
        if i == self._n - 1:
            return column[-1]
        return _hermite(self._z, i, h, column, slopes)[0]

    def _temperature(self, h):
        return self._column(self._T, self._dT, h)

    def _gas_factor(self, h):
        return self._column(self._Z, self._dZ, h)

    def pressure(self, h: float) -> float:
        """Pressure [Pa] at h [m]."""
        return math.exp(self._ln_pressure(self._check_h(h)))

    def temperature(self, h: float) -> float:
        """Temperature [K] at h [m] (the table's, a PCHIP cubic between nodes; constant beyond
        it)."""
        return self._temperature(self._check_h(h))

    def gas_factor(self, h: float) -> float:
        """Z = p/(rho R_s T) [-] at h [m]: 1 for an ideal gas of the planet's mean molar mass."""
        return self._gas_factor(self._check_h(h))

    def density(self, h: float) -> float:
        """Mass density p / (Z R_s T) [kg/m3] at h [m]; the published value at every node."""
        h = self._check_h(h)
        return math.exp(self._ln_pressure(h)) / (
            self._gas_factor(h) * self.R_s * self._temperature(h)
        )

    def speed_of_sound(self, h: float) -> float:
        """Speed of sound sqrt(gamma p/rho) [m/s] at h [m], with the planet's constant gamma."""
        h = self._check_h(h)
        return math.sqrt(self.gamma * self._gas_factor(h) * self.R_s * self._temperature(h))

    def scale_height(self, h: float) -> float:
        """Local pressure scale height -1/(d ln p/dh) [m] at h [m]."""
        h = self._check_h(h)
        i, _ = self._locate(h)
        if i < 0:
            return self.H_bottom
        if i == self._n - 1:
            return self.H_top
        return -1.0 / _hermite(self._z, i, h, self._lnp, self._dlnp)[1]

    def altitude_from_pressure(self, p: float) -> float:
        """Geometric altitude h [m] where pressure(h) == p, for any p [Pa] in (0, p_max]."""
        if not (isinstance(p, (int, float)) or hasattr(p, "__float__")):
            raise TypeError(f"p = {p!r} is not a number")
        p = float(p)
        if not (0.0 < p <= self.p_max):
            raise ValueError(
                f"p = {p!r} Pa is outside the {self.name} standard atmosphere's "
                f"range (0, {self.p_max:.6g}] Pa (h from inf down to "
                f"{self.h_min:.6g} m)"
            )
        lnp = math.log(p)
        if lnp >= self._lnp[0]:
            return max(self.h_bottom - (lnp - self._lnp[0]) * self.H_bottom, self.h_min)
        if lnp <= self._lnp[-1]:
            return self.h_top + (self._lnp[-1] - lnp) * self.H_top
        i = min(bisect_right(self._neg_lnp, -lnp) - 1, self._n - 2)
        return _hermite_root(self._z, i, self._lnp, self._dlnp, lnp)


#: The generated tables of the planets' standard atmospheres (tools/gen_planet_atmospheres.py).
TABLES = {"venus": _atmosphere_venus, "mars": _atmosphere_mars, "titan": _atmosphere_titan}
