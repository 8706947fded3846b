"""Closed forms of equilibrium ("aero-surfing") flight, vectorised over numpy arrays.

Sections VI (boost) and VII (glide) with theta neglected beside 1/Lambda, from VI.1:
    Lambda dv/dtau = v^2/v_o^2 + s,   s = Lambda eta - 1,  v(0) = v0 > 0,  Delta(0) = 0.
With y = v/(v_o k), x = k c tau, k = sqrt(|s|), c = 1/(Lambda v_o) it is y' = y^2 + 1 (boost,
s > 0, tan), y' = y^2 - 1 (glide and weak thrust, s < 0: tanh below the steady speed k v_o,
coth above it) or v' = v^2/(Lambda v_o^2) (neutral, s = 0). The paper drops the integration
constant C in VII.2; here C is kept so that v(0) = v0.

Also: Delta(v) [VI.7, VII.7], time and distance to orbit, glide range [VII.7, Eggers] and time
to rest, the exact quadrature of V.6 with V.11 fed back, and the Chapman/Vinh variables.
Every function takes floats or arrays (broadcast together) and returns float64 arrays (0-d for
scalar input); limits that are never reached come back as inf, never NaN. The public
functions spell v0 and v_o as the library does everywhere, upsilon_0 and upsilon_o.
"""

from typing import Tuple

import numpy as np
from numpy.typing import ArrayLike

from . import checks
from .equations import mu_V7, speed_V9, theta_V14, upsilon_V8  # noqa: F401  (re-exported)


def _prepare(v0, Lambda, eta, v_o, tau=None, v=None):
    checks.positive("Lambda", Lambda)
    checks.non_negative("eta", eta)
    checks.positive("upsilon_o", v_o)
    v0_bounds = None
    if np.ndim(v_o) == 0:
        v0_bounds = checks.bounds("upsilon_0", v0, 0.0, float(v_o), True, True)
    else:
        checks.positive("upsilon_0", v0)
        v0a, voa = np.broadcast_arrays(np.asarray(v0, dtype=float), np.asarray(v_o, dtype=float))
        bad = v0a >= voa
        if bad.any():
            raise ValueError(
                f"upsilon_0 = {v0a[bad].flat[0]!r} is outside the valid range "
                f"(0, upsilon_o = {voa[bad].flat[0]:g}): equilibrium needs v < v_o"
            )
    args = [np.asarray(a, dtype=float) for a in (v0, Lambda, eta, v_o)]
    if tau is not None:
        checks.non_negative("tau", tau)
        args.append(np.asarray(tau, dtype=float))
    if v is not None:
        checks.non_negative("upsilon", v)
        args.append(np.asarray(v, dtype=float))
    return args, v0_bounds


# Regimes of VI.1 from v(0) = v0 (y0 = v0/(v_o k)): the codes _dispatch hands to the kernels.
BOOST, NEUTRAL, TANH, STEADY, COTH = range(5)


def _dispatch(kernels, v0_bounds, v0, Lambda, eta, v_o, *extra, default=np.inf):
    """Evaluate kernels[regime](v0, Lambda, v_o, k, s, *extra) point by point.

    When one regime holds everywhere (the usual study: scalar Lambda and eta over arrays of v0
    and tau) the kernel runs on the whole arrays, at the cost of the bare formula; otherwise on
    boolean subsets. v0_bounds, (min, max) of v0 from its check, spare a scan for the regime.
    A regime without a kernel gives `default` (a limit never reached)."""
    s = Lambda * eta - 1.0
    k = np.sqrt(np.abs(s))
    if np.ndim(s) == 0 and np.ndim(v_o) == 0:
        if s > 0:
            regime = BOOST
        elif s == 0:
            regime = NEUTRAL
        else:
            lo, hi = v0_bounds or (float(np.min(v0)), float(np.max(v0)))
            lo, hi = lo / (v_o * k), hi / (v_o * k)
            regime = TANH if hi < 1 else COTH if lo > 1 else STEADY if lo == hi == 1 else None
        if regime is not None:
            shape = np.broadcast_shapes(np.shape(v0), *(np.shape(e) for e in extra))
            if regime not in kernels:
                return np.full(shape, default)[()]
            out = np.asarray(kernels[regime](v0, Lambda, v_o, k, s, *extra), dtype=float)
            if out.shape != shape:  # a kernel that did not use every argument
                out = np.broadcast_to(out, shape).copy()
            return out[()]
    full = np.broadcast_arrays(v0, Lambda, eta, v_o, s, k, *extra)
    v0, Lambda, eta, v_o, s, k, *extra = full
    with np.errstate(divide="ignore", invalid="ignore"):
        y0 = np.where(s < 0, v0 / (v_o * k), np.nan)
    code = np.select([s > 0, s == 0, y0 < 1, y0 == 1], [BOOST, NEUTRAL, TANH, STEADY], COTH)
    out = np.full(v0.shape, default, dtype=float)
    for regime, kernel in kernels.items():
        m = code == regime
        if m.any():
            out[m] = kernel(v0[m], Lambda[m], v_o[m], k[m], s[m], *(e[m] for e in extra))
    return out[()]


# -- kernels: one per regime and quantity; each formula of VI/VII is written once, here -------


def _v_boost(v0, L, v_o, k, s, tau):
    """VI.2 with C = atan(v0/(v_o k)): v = v_o k tan(C + k tau/(Lambda v_o)), held at v_o
    from orbit (tan = 1/k) on."""
    a = np.asarray(np.arctan(v0 / (v_o * k)) + (k / (L * v_o)) * tau)
    np.minimum(a, np.arctan(1.0 / k), out=a)
    np.tan(a, out=a)
    a *= v_o * k
    return a


def _v_tanh(v0, L, v_o, k, s, tau):
    """VII.2 with C = atanh(v0/(v_o k)) kept: v = v_o k tanh(C - k tau/(Lambda v_o)), 0 at rest."""
    a = np.asarray(np.arctanh(v0 / (v_o * k)) - (k / (L * v_o)) * tau)
    np.maximum(a, 0.0, out=a)
    np.tanh(a, out=a)
    a *= v_o * k
    return a


def _v_coth(v0, L, v_o, k, s, tau):
    """Weak thrust above its steady speed: v = v_o k coth(acoth(y0) - k tau/(Lambda v_o))."""
    a = np.asarray(np.arctanh(v_o * k / v0) - (k / (L * v_o)) * tau)
    np.maximum(a, np.arctanh(k), out=a)  # orbit: coth = 1/k
    return v_o * k / np.tanh(a)


def _v_neutral(v0, L, v_o, k, s, tau):
    """Lambda eta = 1: v = 1/(1/v0 - tau/(Lambda v_o^2)), held at v_o from orbit on."""
    r = np.asarray(1.0 / v0 - tau / (L * v_o**2))
    np.maximum(r, 1.0 / v_o, out=r)
    return 1.0 / r


def _v_steady(v0, L, v_o, k, s, tau):
    return v0 + 0.0 * tau


def _d_boost(v0, L, v_o, k, s, tau):
    """VI.5 with C: Delta = Lambda v_o^2 ln[cos C / cos(C + x)], held at orbit."""
    C = np.arctan(v0 / (v_o * k))
    a = np.asarray(C + (k / (L * v_o)) * tau)
    np.minimum(a, np.arctan(1.0 / k), out=a)
    return L * v_o**2 * np.log(np.cos(C) / np.cos(a))


def _d_tanh(v0, L, v_o, k, s, tau):
    """VII.5 with C kept: Delta = Lambda v_o^2 ln[cosh C / cosh(C - x)], held at rest."""
    C = np.arctanh(v0 / (v_o * k))
    a = np.asarray(C - (k / (L * v_o)) * tau)
    np.maximum(a, 0.0, out=a)
    return L * v_o**2 * np.log(np.cosh(C) / np.cosh(a))


def _d_coth(v0, L, v_o, k, s, tau):
    C = np.arctanh(v_o * k / v0)
    a = np.asarray(C - (k / (L * v_o)) * tau)
    np.maximum(a, np.arctanh(k), out=a)
    return L * v_o**2 * np.log(np.sinh(C) / np.sinh(a))


def _d_neutral(v0, L, v_o, k, s, tau):
    r = np.asarray(1.0 / v0 - tau / (L * v_o**2))
    np.maximum(r, 1.0 / v_o, out=r)
    return -L * v_o**2 * np.log(v0 * r)


def _d_steady(v0, L, v_o, k, s, tau):
    return v0 * tau


def _orbit_boost(v0, L, v_o, k, s):
    """(atan(1/k) - atan(v0/(v_o k))) Lambda v_o / k: VI.2 solved for v = v_o."""
    a = np.asarray(v0 * (1.0 / (v_o * k)))
    np.arctan(a, out=a)
    np.subtract(np.arctan(1.0 / k), a, out=a)
    a *= L * v_o / k
    return a


def _orbit_coth(v0, L, v_o, k, s):
    return (np.arctanh(v_o * k / v0) - np.arctanh(k)) * (L * v_o / k)


def _orbit_neutral(v0, L, v_o, k, s):
    return L * v_o**2 * (1.0 / v0 - 1.0 / v_o)


def _rest_tanh(v0, L, v_o, k, s):
    """tau_f = Lambda v_o atanh(v0/(v_o k)) / k."""
    return np.arctanh(v0 / (v_o * k)) * (L * v_o / k)


def _distance_v(v, v0, L, v_o, s):
    """Delta(v) = (Lambda v_o^2 / 2) ln[(s + v^2/v_o^2) / (s + v0^2/v_o^2)] [VI.7, VII.7]: one
    formula for every regime, since dDelta/dv = v/(dv/dtau) = Lambda v/(s + v^2/v_o^2)."""
    den = np.asarray(v0 / v_o)
    np.multiply(den, den, out=den)
    den += s
    num = s + (v / v_o) ** 2
    if np.shape(num) == den.shape or np.ndim(num) == 0:  # in place where the shapes allow
        np.divide(num, den, out=den)
    else:
        den = num / den
    np.log(den, out=den)
    den *= 0.5 * L * v_o**2
    return den


def _range_tanh(v0, L, v_o, k, s):
    return _distance_v(0.0, v0, L, v_o, s)


def _distance_to_orbit(v0, L, v_o, k, s):
    return _distance_v(v_o, v0, L, v_o, s)


# -- public closed forms --------------------------------------------------------------------


def upsilon(
    tau: ArrayLike, upsilon_0: ArrayLike, Lambda: ArrayLike, eta: ArrayLike, upsilon_o: ArrayLike
) -> np.ndarray:
    """v(tau) [VI.2; VII.2 with C kept]; held at v_o after orbit and at 0 after rest.

    Parameters
    ----------
    tau : array_like
        Time t/t_H [-] (III.11), >= 0.
    upsilon_0 : array_like
        Initial upsilon-number [-] (III.4), 0 < upsilon_0 < upsilon_o.
    Lambda : array_like
        Lift-to-drag ratio L/D [-], > 0.
    eta : array_like
        Thrust-to-weight ratio F/(m g) [-], >= 0, constant.
    upsilon_o : array_like
        Orbital upsilon-number sqrt(R/(2H)) [-], > 0.

    Returns
    -------
    ndarray
        upsilon [-] at tau, broadcast over the arguments (0-d for scalars).

    Raises
    ------
    ValueError
        An argument out of its range, naming it, its first offending value and the range.
    """
    (upsilon_0, Lambda, eta, upsilon_o, tau), b = _prepare(upsilon_0, Lambda, eta, upsilon_o, tau)
    return _dispatch(
        {BOOST: _v_boost, NEUTRAL: _v_neutral, TANH: _v_tanh, STEADY: _v_steady, COTH: _v_coth},
        b,
        upsilon_0,
        Lambda,
        eta,
        upsilon_o,
        tau,
    )


def distance(
    tau: ArrayLike, upsilon_0: ArrayLike, Lambda: ArrayLike, eta: ArrayLike, upsilon_o: ArrayLike
) -> np.ndarray:
    """Delta(tau) [VI.5, VII.5 with C kept]; held at its value at orbit or rest beyond them.

    Parameters
    ----------
    tau : array_like
        Time t/t_H [-] (III.11), >= 0.
    upsilon_0 : array_like
        Initial upsilon-number [-] (III.4), 0 < upsilon_0 < upsilon_o.
    Lambda : array_like
        Lift-to-drag ratio L/D [-], > 0.
    eta : array_like
        Thrust-to-weight ratio F/(m g) [-], >= 0, constant.
    upsilon_o : array_like
        Orbital upsilon-number sqrt(R/(2H)) [-], > 0.

    Returns
    -------
    ndarray
        Delta = D/(2H) [-] flown by tau.

    Raises
    ------
    ValueError
        An argument out of its range, naming it, its first offending value and the range.
    """
    (upsilon_0, Lambda, eta, upsilon_o, tau), b = _prepare(upsilon_0, Lambda, eta, upsilon_o, tau)
    return _dispatch(
        {BOOST: _d_boost, NEUTRAL: _d_neutral, TANH: _d_tanh, STEADY: _d_steady, COTH: _d_coth},
        b,
        upsilon_0,
        Lambda,
        eta,
        upsilon_o,
        tau,
    )


def distance_from_upsilon(
    v: ArrayLike, upsilon_0: ArrayLike, Lambda: ArrayLike, eta: ArrayLike, upsilon_o: ArrayLike
) -> np.ndarray:
    """Delta at speed v [VI.7, VII.7] (v on the way from v0 to the flight's limit).

    Parameters
    ----------
    v : array_like
        upsilon-number [-], >= 0.
    upsilon_0 : array_like
        Initial upsilon-number [-] (III.4), 0 < upsilon_0 < upsilon_o.
    Lambda : array_like
        Lift-to-drag ratio L/D [-], > 0.
    eta : array_like
        Thrust-to-weight ratio F/(m g) [-], >= 0, constant.
    upsilon_o : array_like
        Orbital upsilon-number sqrt(R/(2H)) [-], > 0.

    Returns
    -------
    ndarray
        Delta [-] at which the flight has the speed v.

    Raises
    ------
    ValueError
        An argument out of its range, naming it, its first offending value and the range.
    """
    (upsilon_0, Lambda, eta, upsilon_o, v), _ = _prepare(upsilon_0, Lambda, eta, upsilon_o, v=v)
    with np.errstate(divide="ignore"):
        return _distance_v(v, upsilon_0, Lambda, upsilon_o, Lambda * eta - 1.0)[()]


def tau_from_upsilon(
    v: ArrayLike, upsilon_0: ArrayLike, Lambda: ArrayLike, eta: ArrayLike, upsilon_o: ArrayLike
) -> np.ndarray:
    """tau at which the speed is v (VI.2, VII.2 solved for tau: the inverse of :func:`upsilon`).

    Parameters
    ----------
    v : array_like
        upsilon-number [-], >= 0.
    upsilon_0 : array_like
        Initial upsilon-number [-] (III.4), 0 < upsilon_0 < upsilon_o.
    Lambda : array_like
        Lift-to-drag ratio L/D [-], > 0.
    eta : array_like
        Thrust-to-weight ratio F/(m g) [-], >= 0, constant.
    upsilon_o : array_like
        Orbital upsilon-number sqrt(R/(2H)) [-], > 0.

    Returns
    -------
    ndarray
        tau [-]; inf where v is never reached (the wrong side of upsilon_0, or beyond the
        flight's limit).

    Raises
    ------
    ValueError
        An argument out of its range, naming it, its first offending value and the range.
    """
    (upsilon_0, Lambda, eta, upsilon_o, v), b = _prepare(upsilon_0, Lambda, eta, upsilon_o, v=v)

    def at(f):  # the time to v is the time to the limit, less the time from v to it
        def kernel(v0_, L, vo, k, s, v_):
            return f(v0_, L, vo, k, s) - f(v_, L, vo, k, s)

        return kernel

    with np.errstate(all="ignore"):
        t = np.asarray(
            _dispatch(
                {
                    BOOST: at(_orbit_boost),
                    NEUTRAL: at(_orbit_neutral),
                    COTH: at(_orbit_coth),
                    TANH: at(_rest_tanh),
                },
                b,
                upsilon_0,
                Lambda,
                eta,
                upsilon_o,
                v,
            ),
            dtype=float,
        )
        steady = np.broadcast_to((Lambda * eta - 1.0 < 0) & (v == upsilon_0), t.shape)
        t = np.where(steady, 0.0, t)
    # a speed on the wrong side of upsilon_0, or beyond the flight's limit, is never reached
    return np.where(np.isfinite(t) & (t >= 0), t, np.inf)[()]


def time_to_orbit(
    upsilon_0: ArrayLike, Lambda: ArrayLike, eta: ArrayLike, upsilon_o: ArrayLike
) -> np.ndarray:
    """tau at which v reaches v_o (VI.2 up to v = v_o, before its tan pole).

    Parameters
    ----------
    upsilon_0 : array_like
        Initial upsilon-number [-] (III.4), 0 < upsilon_0 < upsilon_o.
    Lambda : array_like
        Lift-to-drag ratio L/D [-], > 0.
    eta : array_like
        Thrust-to-weight ratio F/(m g) [-], >= 0, constant.
    upsilon_o : array_like
        Orbital upsilon-number sqrt(R/(2H)) [-], > 0.

    Returns
    -------
    ndarray
        tau [-] at orbit; inf where the flight never reaches it.

    Raises
    ------
    ValueError
        An argument out of its range, naming it, its first offending value and the range.
    """
    (upsilon_0, Lambda, eta, upsilon_o), b = _prepare(upsilon_0, Lambda, eta, upsilon_o)
    return _dispatch(
        {BOOST: _orbit_boost, NEUTRAL: _orbit_neutral, COTH: _orbit_coth},
        b,
        upsilon_0,
        Lambda,
        eta,
        upsilon_o,
    )


def distance_to_orbit(
    upsilon_0: ArrayLike, Lambda: ArrayLike, eta: ArrayLike, upsilon_o: ArrayLike
) -> np.ndarray:
    """Delta at orbit, (Lambda v_o^2/2) ln[Lambda eta / (s + v0^2/v_o^2)] (VI.7 at v = v_o).

    Parameters
    ----------
    upsilon_0 : array_like
        Initial upsilon-number [-] (III.4), 0 < upsilon_0 < upsilon_o.
    Lambda : array_like
        Lift-to-drag ratio L/D [-], > 0.
    eta : array_like
        Thrust-to-weight ratio F/(m g) [-], >= 0, constant.
    upsilon_o : array_like
        Orbital upsilon-number sqrt(R/(2H)) [-], > 0.

    Returns
    -------
    ndarray
        Delta [-] at orbit; inf where the flight never reaches it.

    Raises
    ------
    ValueError
        An argument out of its range, naming it, its first offending value and the range.
    """
    (upsilon_0, Lambda, eta, upsilon_o), b = _prepare(upsilon_0, Lambda, eta, upsilon_o)
    return _dispatch(
        {BOOST: _distance_to_orbit, NEUTRAL: _distance_to_orbit, COTH: _distance_to_orbit},
        b,
        upsilon_0,
        Lambda,
        eta,
        upsilon_o,
    )


def time_to_rest(
    upsilon_0: ArrayLike, Lambda: ArrayLike, eta: ArrayLike, upsilon_o: ArrayLike
) -> np.ndarray:
    """tau at which v reaches 0: tau_f = Lambda v_o atanh(v0/(v_o k)) / k (VII.2 with C kept,
    at v = 0).

    Parameters
    ----------
    upsilon_0 : array_like
        Initial upsilon-number [-] (III.4), 0 < upsilon_0 < upsilon_o.
    Lambda : array_like
        Lift-to-drag ratio L/D [-], > 0.
    eta : array_like
        Thrust-to-weight ratio F/(m g) [-], >= 0, constant.
    upsilon_o : array_like
        Orbital upsilon-number sqrt(R/(2H)) [-], > 0.

    Returns
    -------
    ndarray
        tau [-] at rest; inf where the flight never comes to rest (Lambda eta >= 1, or above
        the steady speed).

    Raises
    ------
    ValueError
        An argument out of its range, naming it, its first offending value and the range.
    """
    (upsilon_0, Lambda, eta, upsilon_o), b = _prepare(upsilon_0, Lambda, eta, upsilon_o)
    return _dispatch({TANH: _rest_tanh}, b, upsilon_0, Lambda, eta, upsilon_o)


def glide_range(
    upsilon_0: ArrayLike, Lambda: ArrayLike, eta: ArrayLike, upsilon_o: ArrayLike
) -> np.ndarray:
    """Delta to rest, (Lambda v_o^2/2) ln[s / (s + v0^2/v_o^2)]; for eta = 0 Eggers' formula
    -(Lambda v_o^2/2) ln(1 - v0^2/v_o^2) [VII.7] (Eggers, Allen & Neice, NACA Report 1382).

    Parameters
    ----------
    upsilon_0 : array_like
        Initial upsilon-number [-] (III.4), 0 < upsilon_0 < upsilon_o.
    Lambda : array_like
        Lift-to-drag ratio L/D [-], > 0.
    eta : array_like
        Thrust-to-weight ratio F/(m g) [-], >= 0, constant.
    upsilon_o : array_like
        Orbital upsilon-number sqrt(R/(2H)) [-], > 0.

    Returns
    -------
    ndarray
        Delta [-] at rest; inf where rest is never reached.

    Raises
    ------
    ValueError
        An argument out of its range, naming it, its first offending value and the range.
    """
    (upsilon_0, Lambda, eta, upsilon_o), b = _prepare(upsilon_0, Lambda, eta, upsilon_o)
    return _dispatch({TANH: _range_tanh}, b, upsilon_0, Lambda, eta, upsilon_o)


def mass_ratio(
    tau: ArrayLike, eta: ArrayLike, i_sp: ArrayLike, g_ratio: ArrayLike = 1.0
) -> np.ndarray:
    """m/m0 = exp(-(g/g0) eta tau / i_sp) at constant eta [IV.8 integrated].

    Parameters
    ----------
    tau : array_like
        Time t/t_H [-].
    eta : array_like
        Thrust-to-weight ratio [-], constant.
    i_sp : array_like
        Non-dimensional specific impulse I_sp/t_H [-], > 0.
    g_ratio : array_like
        g/g0 [-].

    Returns
    -------
    ndarray
        m/m0 [-].

    Raises
    ------
    ValueError
        i_sp not positive, naming its value and the range.
    """
    checks.positive("i_sp", i_sp)
    return np.exp(-np.asarray(g_ratio) * eta * np.asarray(tau) / i_sp)[()]


# --- exact quadrature of V.6 with V.11 fed back (i_sp term dropped) -------------------------


def _quadrature_antiderivatives(v, s, Lambda, upsilon_o):
    """tau(v) and Delta(v) antiderivatives of
        dv/dtau = (s + v^2/v_o^2) v^2 / (Lambda (1 + v^2)),
    by partial fractions: (1+v^2)/(v^2 (s + a v^2)) = 1/(s v^2) + (1 - a/s)/(s + a v^2)."""
    a = 1.0 / upsilon_o**2
    k = np.sqrt(np.abs(s))
    ra = np.sqrt(a)
    with np.errstate(all="ignore"):
        # integral of dv / (s + a v^2)
        I_boost = np.arctan(ra * v / k) / (ra * k)
        z = ra * v / k
        I_weak = -np.where(z < 1, np.arctanh(np.minimum(z, 1.0)), np.arctanh(1.0 / z)) / (ra * k)
        I_both = np.where(s > 0, I_boost, I_weak)
        tau = Lambda * (-1.0 / (s * v) + (1.0 - a / s) * I_both)
        Delta = Lambda * (np.log(v) / s + (1.0 - a / s) / (2.0 * a) * np.log(np.abs(s + a * v * v)))
        tau0 = Lambda * upsilon_o**2 * (-1.0 / (3.0 * v**3) - 1.0 / v)
        Delta0 = Lambda * upsilon_o**2 * (np.log(v) - 0.5 / v**2)
    return np.where(s == 0, tau0, tau), np.where(s == 0, Delta0, Delta)


def equilibrium_quadrature(
    v: ArrayLike, upsilon_0: ArrayLike, Lambda: ArrayLike, eta: ArrayLike, upsilon_o: ArrayLike
) -> Tuple[np.ndarray, np.ndarray]:
    """(tau, Delta) at speed v of equilibrium flight with theta from V.11 (i_sp term dropped,
    V.14) fed back into V.6, which makes dv/dtau = (eta - (1-u)/Lambda) v^2/(1+v^2) exactly
    integrable (partial fractions). v and v0 must lie on the same side of the steady speed
    k v_o.

    Parameters
    ----------
    v : array_like
        upsilon-number [-], > 0.
    upsilon_0 : array_like
        Initial upsilon-number [-] (III.4), 0 < upsilon_0 < upsilon_o.
    Lambda : array_like
        Lift-to-drag ratio L/D [-], > 0.
    eta : array_like
        Thrust-to-weight ratio F/(m g) [-], >= 0, constant.
    upsilon_o : array_like
        Orbital upsilon-number sqrt(R/(2H)) [-], > 0.

    Returns
    -------
    tuple of ndarray
        (tau, Delta) [-] from upsilon_0 to v.

    Raises
    ------
    ValueError
        An argument out of its range, naming it, its first offending value and the range.
    """
    checks.positive("upsilon", v)
    (upsilon_0, Lambda, eta, upsilon_o, v), _ = _prepare(upsilon_0, Lambda, eta, upsilon_o, v=v)
    s = Lambda * eta - 1.0
    t1, d1 = _quadrature_antiderivatives(v, s, Lambda, upsilon_o)
    t0, d0 = _quadrature_antiderivatives(upsilon_0, s, Lambda, upsilon_o)
    return (t1 - t0)[()], (d1 - d0)[()]


def equilibrium_quadrature_isp(
    v: ArrayLike,
    upsilon_0: ArrayLike,
    Lambda: ArrayLike,
    eta: ArrayLike,
    upsilon_o: ArrayLike,
    i_sp: ArrayLike,
    g_ratio: ArrayLike = 1.0,
) -> Tuple[np.ndarray, np.ndarray]:
    """(tau, Delta) at speed v with the full V.11 (i_sp term kept) fed back into V.6, by
    adaptive quadrature of dtau = dv / (dv/dtau) (scipy.integrate.quad, epsrel 1e-13).

    Parameters
    ----------
    v : array_like
        upsilon-number [-].
    upsilon_0 : array_like
        Initial upsilon-number [-] (III.4), 0 < upsilon_0 < upsilon_o.
    Lambda : array_like
        Lift-to-drag ratio L/D [-], > 0.
    eta : array_like
        Thrust-to-weight ratio F/(m g) [-], >= 0, constant.
    upsilon_o : array_like
        Orbital upsilon-number sqrt(R/(2H)) [-], > 0.
    i_sp : array_like
        Non-dimensional specific impulse I_sp/t_H [-], > 0.
    g_ratio : array_like
        g/g0 [-].

    Returns
    -------
    tuple of ndarray
        (tau, Delta) [-] from upsilon_0 to v.

    Raises
    ------
    ValueError
        An argument out of its range, naming it, its first offending value and the range.
    """
    from scipy.integrate import quad

    from .equations import dv_dtau_V6, theta_V11

    checks.positive("i_sp", i_sp)

    def rate(x, Lam, et, vo):
        return dv_dtau_V6(x, theta_V11(x, et, Lam, vo, i_sp, g_ratio), et, Lam, vo)

    def one(vv, vv0, Lam, et, vo):
        opts = dict(args=(Lam, et, vo), epsabs=0.0, epsrel=1e-13, limit=200)
        t, _ = quad(lambda x, *a: 1.0 / rate(x, *a), vv0, vv, **opts)
        d, _ = quad(lambda x, *a: x / rate(x, *a), vv0, vv, **opts)
        return t, d

    (upsilon_0, Lambda, eta, upsilon_o), _ = _prepare(upsilon_0, Lambda, eta, upsilon_o)
    t, d = np.vectorize(one)(v, upsilon_0, Lambda, eta, upsilon_o)
    return t[()], d[()]


# --- Chapman and Vinh variables [Discussion] -------------------------------------------------


def chapman_Z(mu: ArrayLike, v: ArrayLike) -> np.ndarray:
    """Chapman's Z in Vinh's form, Z = mu v / sqrt(2) [-] of the mu-ratio and upsilon-number
    (Chapman, NASA TR R-11; Vinh, Busemann & Culp, ch. 11)."""
    return mu * v / np.sqrt(2.0)


def vinh_u(v: ArrayLike, upsilon_o: ArrayLike) -> np.ndarray:
    """Vinh's u = v^2 / v_o^2 [-], the squared fraction of orbital speed (Vinh, Busemann &
    Culp, ch. 11)."""
    return (np.asarray(v) / upsilon_o) ** 2


def vinh_Z_equilibrium(u: ArrayLike, Lambda: ArrayLike, H_over_R: ArrayLike) -> np.ndarray:
    """Vinh (11.30): Z = (1/Lambda) sqrt(H/R) (1 - u)/sqrt(u) [-], which is V.7 again.

    u is :func:`vinh_u` [-], Lambda = L/D [-] and H_over_R the scale height over the radius
    [-] (1/(2 upsilon_o^2))."""
    return (1.0 / Lambda) * np.sqrt(H_over_R) * (1.0 - u) / np.sqrt(u)


def vinh_glide_angle(v: ArrayLike, Lambda: ArrayLike, upsilon_o: ArrayLike) -> np.ndarray:
    """Vinh's variable-gravity glide angle theta = -(1/Lambda) [1 + v^2 + u^2/(2(1-u))]^-1
    [rad] (Vinh, Busemann & Culp, ch. 11), u = :func:`vinh_u`."""
    u = vinh_u(v, upsilon_o)
    return -1.0 / (Lambda * (1.0 + np.asarray(v) ** 2 + u**2 / (2.0 * (1.0 - u))))


def glide_angle_difference(v: ArrayLike, upsilon_o: ArrayLike) -> np.ndarray:
    """Relative difference (theta_paper - theta_Vinh)/theta_Vinh of the glide angles (V.14 with
    eta = 0 against Vinh); independent of Lambda: u^2 / (2 (1-u) (1 + v^2))."""
    u = vinh_u(v, upsilon_o)
    return u**2 / (2.0 * (1.0 - u) * (1.0 + np.asarray(v) ** 2))
