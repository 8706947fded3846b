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
scalar input); limits that are never reached come back as inf, never NaN.
"""
import numpy as np

from . import checks
from .equations import mu_V7, theta_V14, upsilon_V8, speed_V9  # noqa: F401  (re-exported)


def _prepare(v0, Lambda, eta, v_o, tau=None, v=None):
    checks.positive("Lambda", Lambda)
    checks.non_negative("eta", eta)
    checks.positive("upsilon_o", v_o)
    checks.positive("upsilon_0", v0)
    checks.finite("upsilon_0", v0)
    v0a, voa = np.broadcast_arrays(np.asarray(v0, dtype=float), np.asarray(v_o, dtype=float))
    bad = v0a >= voa
    if bad.any():
        raise ValueError(f"upsilon_0 = {v0a[bad].flat[0]!r} is outside the valid range "
                         f"(0, upsilon_o = {voa[bad].flat[0]:g}): equilibrium needs v < v_o")
    args = [np.asarray(a, dtype=float) for a in (v0, Lambda, eta, v_o)]
    if tau is not None:
        checks.non_negative("tau", tau)
        args.append(np.asarray(tau, dtype=float))
    if v is not None:
        checks.non_negative("upsilon", v)
        args.append(np.asarray(v, dtype=float))
    return [np.array(a) for a in np.broadcast_arrays(*args)]


def _regimes(s, y0):
    """Masks: boost (s > 0), neutral (s = 0), tanh (s < 0, y0 < 1), steady (y0 = 1), coth."""
    boost = s > 0
    neutral = s == 0
    weak = s < 0
    return boost, neutral, weak & (y0 < 1), weak & (y0 == 1), weak & (y0 > 1)


def _common(v0, Lambda, eta, v_o):
    s = Lambda * eta - 1.0
    k = np.sqrt(np.abs(s))
    with np.errstate(divide="ignore", invalid="ignore"):
        y0 = np.where(s != 0, v0 / (v_o * k), np.inf)
    c = 1.0 / (Lambda * v_o)
    return s, k, y0, c


def upsilon(tau, v0, Lambda, eta, v_o):
    """v(tau) [VI.2, VII.2 with C kept]. Past orbit or rest the formula has no meaning: v is
    clipped to [0, v_o] there (use time_to_orbit / time_to_rest for the limits)."""
    v0, Lambda, eta, v_o, tau = _prepare(v0, Lambda, eta, v_o, tau)
    s, k, y0, c = _common(v0, Lambda, eta, v_o)
    boost, neutral, tanh_, steady, coth_ = _regimes(s, y0)
    x = k * c * tau
    out = np.empty_like(tau)
    with np.errstate(all="ignore"):
        C = np.arctan(y0)
        arg = np.minimum(C + x, np.pi / 2)  # at orbit before the pole (checked by clipping)
        out[boost] = (v_o * k * np.tan(arg))[boost]
        out[neutral] = (1.0 / (1.0 / v0 - tau / (Lambda * v_o ** 2)))[neutral]
        Ct = np.arctanh(np.minimum(y0, 1.0))
        out[tanh_] = (v_o * k * np.tanh(np.maximum(Ct - x, 0.0)))[tanh_]
        out[steady] = v0[steady]
        Cc = np.arctanh(1.0 / y0)  # acoth(y0)
        out[coth_] = (v_o * k / np.tanh(Cc - x))[coth_]
    # the neutral and coth forms change sign past their pole: that is orbit too
    past = (neutral | coth_) & (out <= 0)
    out[past] = np.inf
    return np.clip(out, 0.0, v_o)[()]


def distance(tau, v0, Lambda, eta, v_o):
    """Delta(tau) [VI.5, VII.5 with C kept]; held at its value at orbit or rest beyond them."""
    v0, Lambda, eta, v_o, tau = _prepare(v0, Lambda, eta, v_o, tau)
    tau = np.minimum(tau, np.minimum(time_to_orbit(v0, Lambda, eta, v_o),
                                     time_to_rest(v0, Lambda, eta, v_o)))
    s, k, y0, c = _common(v0, Lambda, eta, v_o)
    boost, neutral, tanh_, steady, coth_ = _regimes(s, y0)
    x = k * c * tau
    L = Lambda * v_o ** 2
    out = np.empty_like(tau)
    with np.errstate(all="ignore"):
        C = np.arctan(y0)
        out[boost] = (L * np.log(np.cos(C) / np.cos(C + x)))[boost]
        out[neutral] = (-L * np.log1p(-v0 * tau / L))[neutral]
        Ct = np.arctanh(np.minimum(y0, 1.0))
        out[tanh_] = (L * np.log(np.cosh(Ct) / np.cosh(Ct - x)))[tanh_]
        out[steady] = (v0 * tau)[steady]
        Cc = np.arctanh(1.0 / y0)
        out[coth_] = (L * np.log(np.sinh(Cc) / np.sinh(Cc - x)))[coth_]
    return out[()]


def distance_from_upsilon(v, v0, Lambda, eta, v_o):
    """Delta(v) = (Lambda v_o^2 / 2) ln[(s + v^2/v_o^2) / (s + v0^2/v_o^2)] [VI.7, VII.7].

    One formula for every regime: d Delta/dv = v / (dv/dtau) = Lambda v / (s + v^2/v_o^2)."""
    v0, Lambda, eta, v_o, v = _prepare(v0, Lambda, eta, v_o, v=v)
    s = Lambda * eta - 1.0
    with np.errstate(divide="ignore"):
        return (0.5 * Lambda * v_o ** 2 * np.log((s + (v / v_o) ** 2) / (s + (v0 / v_o) ** 2)))[()]


def tau_from_upsilon(v, v0, Lambda, eta, v_o):
    """tau at which the speed is v (the inverse of upsilon(tau)); inf where never reached."""
    v0, Lambda, eta, v_o, v = _prepare(v0, Lambda, eta, v_o, v=v)
    s, k, y0, c = _common(v0, Lambda, eta, v_o)
    boost, neutral, tanh_, steady, coth_ = _regimes(s, y0)
    with np.errstate(all="ignore"):
        y = v / (v_o * k)
        t = np.full_like(v0, np.inf)
        t[boost] = ((np.arctan(y) - np.arctan(y0)) / (k * c))[boost]
        t[neutral] = (Lambda * v_o ** 2 * (1.0 / v0 - 1.0 / v))[neutral]
        t[tanh_] = ((np.arctanh(y0) - np.arctanh(y)) / (k * c))[tanh_]
        t[coth_] = ((np.arctanh(1.0 / y0) - np.arctanh(1.0 / y)) / (k * c))[coth_]
        t[steady & (v == v0)] = 0.0
    # a speed on the wrong side of v0, or beyond the limit the flight tends to, is never reached
    t[~np.isfinite(t) | (t < 0)] = np.inf
    return t[()]


def time_to_orbit(v0, Lambda, eta, v_o):
    """tau at which v reaches v_o (VI.2 up to v = v_o, before its tan pole); inf if never."""
    v0, Lambda, eta, v_o = _prepare(v0, Lambda, eta, v_o)
    return tau_from_upsilon(v_o, v0, Lambda, eta, v_o)


def distance_to_orbit(v0, Lambda, eta, v_o):
    """Delta at orbit, (Lambda v_o^2/2) ln[Lambda eta / (s + v0^2/v_o^2)]; inf if never."""
    v0, Lambda, eta, v_o = _prepare(v0, Lambda, eta, v_o)
    d = distance_from_upsilon(np.asarray(v_o), v0, Lambda, eta, v_o)
    return np.where(np.isfinite(time_to_orbit(v0, Lambda, eta, v_o)), d, np.inf)[()]


def time_to_rest(v0, Lambda, eta, v_o):
    """tau at which v reaches 0: tau_f = Lambda v_o atanh(v0/(v_o k)) / k; inf if never."""
    v0, Lambda, eta, v_o = _prepare(v0, Lambda, eta, v_o)
    return tau_from_upsilon(np.zeros_like(v0), v0, Lambda, eta, v_o)


def glide_range(v0, Lambda, eta, v_o):
    """Delta to rest, (Lambda v_o^2/2) ln[s / (s + v0^2/v_o^2)]; for eta = 0 Eggers' formula
    -(Lambda v_o^2/2) ln(1 - v0^2/v_o^2) [VII.7]; inf where rest is never reached."""
    v0, Lambda, eta, v_o = _prepare(v0, Lambda, eta, v_o)
    d = distance_from_upsilon(np.zeros_like(v0), v0, Lambda, eta, v_o)
    return np.where(np.isfinite(time_to_rest(v0, Lambda, eta, v_o)), d, np.inf)[()]


def mass_ratio(tau, eta, i_sp, g_ratio=1.0):
    """m/m0 = exp(-(g/g0) eta tau / i_sp) at constant eta [IV.8 integrated]."""
    checks.positive("i_sp", i_sp)
    return np.exp(-np.asarray(g_ratio) * eta * np.asarray(tau) / i_sp)[()]


# --- exact quadrature of V.6 with V.11 fed back (i_sp term dropped) -------------------------

def _quadrature_antiderivatives(v, s, Lambda, v_o):
    """tau(v) and Delta(v) antiderivatives of
        dv/dtau = (s + v^2/v_o^2) v^2 / (Lambda (1 + v^2)),
    by partial fractions: (1+v^2)/(v^2 (s + a v^2)) = 1/(s v^2) + (1 - a/s)/(s + a v^2)."""
    a = 1.0 / v_o ** 2
    k = np.sqrt(np.abs(s))
    ra = np.sqrt(a)
    with np.errstate(all="ignore"):
        # integral of dv / (s + a v^2)
        I_boost = np.arctan(ra * v / k) / (ra * k)
        z = ra * v / k
        I_weak = -np.where(z < 1, np.arctanh(np.minimum(z, 1.0)), np.arctanh(1.0 / z)) / (ra * k)
        I = np.where(s > 0, I_boost, I_weak)
        tau = Lambda * (-1.0 / (s * v) + (1.0 - a / s) * I)
        Delta = Lambda * (np.log(v) / s + (1.0 - a / s) / (2.0 * a) * np.log(np.abs(s + a * v * v)))
        tau0 = Lambda * v_o ** 2 * (-1.0 / (3.0 * v ** 3) - 1.0 / v)
        Delta0 = Lambda * v_o ** 2 * (np.log(v) - 0.5 / v ** 2)
    return np.where(s == 0, tau0, tau), np.where(s == 0, Delta0, Delta)


def equilibrium_quadrature(v, v0, Lambda, eta, v_o):
    """(tau, Delta) at speed v of equilibrium flight with theta from V.11 (i_sp term dropped)
    fed back into V.6, which makes dv/dtau = (eta - (1-u)/Lambda) v^2/(1+v^2) exactly
    integrable. v and v0 must lie on the same side of the steady speed k v_o."""
    checks.positive("upsilon", v)
    v0, Lambda, eta, v_o, v = _prepare(v0, Lambda, eta, v_o, v=v)
    s = Lambda * eta - 1.0
    t1, d1 = _quadrature_antiderivatives(v, s, Lambda, v_o)
    t0, d0 = _quadrature_antiderivatives(v0, s, Lambda, v_o)
    return (t1 - t0)[()], (d1 - d0)[()]


def equilibrium_quadrature_isp(v, v0, Lambda, eta, v_o, i_sp, g_ratio=1.0):
    """(tau, Delta) at speed v with the full V.11 (i_sp term kept) fed back into V.6, by
    adaptive quadrature of dtau = dv / (dv/dtau) (scipy.integrate.quad, epsrel 1e-13)."""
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

    v0, Lambda, eta, v_o = _prepare(v0, Lambda, eta, v_o)
    t, d = np.vectorize(one)(v, v0, Lambda, eta, v_o)
    return t[()], d[()]


# --- Chapman and Vinh variables [Discussion] -------------------------------------------------

def chapman_Z(mu, v):
    """Chapman's Z in Vinh's form, Z = mu v / sqrt(2)."""
    return mu * v / np.sqrt(2.0)


def vinh_u(v, v_o):
    """Vinh's u = v^2 / v_o^2 (orbital speed fraction squared)."""
    return (np.asarray(v) / v_o) ** 2


def vinh_Z_equilibrium(u, Lambda, H_over_R):
    """Vinh (11.30): Z = (1/Lambda) sqrt(H/R) (1 - u)/sqrt(u), which is V.7 again."""
    return (1.0 / Lambda) * np.sqrt(H_over_R) * (1.0 - u) / np.sqrt(u)


def vinh_glide_angle(v, Lambda, v_o):
    """Vinh's variable-gravity glide angle theta = -(1/Lambda) [1 + v^2 + u^2/(2(1-u))]^-1."""
    u = vinh_u(v, v_o)
    return -1.0 / (Lambda * (1.0 + np.asarray(v) ** 2 + u ** 2 / (2.0 * (1.0 - u))))


def glide_angle_difference(v, v_o):
    """Relative difference (theta_paper - theta_Vinh)/theta_Vinh of the glide angles (V.14 with
    eta = 0 against Vinh); independent of Lambda: u^2 / (2 (1-u) (1 + v^2))."""
    u = vinh_u(v, v_o)
    return u ** 2 / (2.0 * (1.0 - u) * (1.0 + np.asarray(v) ** 2))
