"""References for flights whose inputs change at every communication point (held constant over
each step, as an FMU holds them): the closed forms chained step by step (dynamics 1) and a tight
scipy integration restarted at every step (dynamics 2 and 3, right-hand sides written out here
from EQUATIONS.md, not taken from tavmodel). Used by tests/fmu/test_changing_inputs.py,
tests/model/test_flight.py and benchmarks/changing_input_cost.py.
"""

import math

import numpy as np
from scipy.integrate import solve_ivp

from tavmodel import closed_forms as cf

V_O = 19.4  # the FMU's default upsilon_o
I_SP = 10.0  # the FMU's default i_sp
PERIOD = 10.0  # tau: one swing of the inputs, 1000 steps of 0.01 (a slow guidance command)


def schedule(n, h, Lambda0, eta0, swing=0.1):
    """(Lambda_k, eta_k) held over [k h, (k+1) h]: sinusoids of +-swing about the base values
    (eta0 = 0 stays 0)."""
    out = []
    for k in range(n):
        w = 2.0 * math.pi * k * h / PERIOD
        out.append((Lambda0 * (1.0 + swing * math.sin(w)), eta0 * (1.0 + swing * math.cos(w))))
    return out


def chained_closed_forms(h, v0, inputs, v_o=V_O, i_sp=I_SP, rest=0.01, mu_ground=None):
    """Dynamics 1 [VI.2/VII.2, VI.5/VII.5, IV.8] restarted at every step from its own values.

    Returns (rows, stop): rows[k] = (tau, upsilon, Delta, ln m) at the end of step k while
    flying; stop = (reason, tau, upsilon) of the first limit (orbit, rest, or, with mu_ground
    and eta = 0, the ground where V.8 puts mu at mu_ground), or None."""
    rows, v, d, lnm = [], v0, 0.0, 0.0
    for k, (lam, eta) in enumerate(inputs):
        t0 = k * h
        limits = [
            (float(cf.time_to_orbit(v, lam, eta, v_o)), "orbit", v_o),
            (float(cf.tau_from_upsilon(rest, v, lam, eta, v_o)), "rest", rest),
        ]
        if mu_ground is not None:
            assert eta == 0.0  # m constant: the ground speed is constant over the step
            v_ground = (lam * mu_ground + 1.0 / v_o**2) ** -0.5  # V.8
            dt = 0.0 if v <= v_ground else float(cf.tau_from_upsilon(v_ground, v, lam, 0.0, v_o))
            limits.append((dt, "ground", v_ground))
        dt, reason, v_stop = min(limits)
        if dt <= h:
            return rows, (reason, t0 + dt, v_stop)
        d += float(cf.distance(h, v, lam, eta, v_o))
        v = float(cf.upsilon(h, v, lam, eta, v_o))
        lnm -= eta * h / i_sp
        rows.append((t0 + h, v, d, lnm))
    return rows, None


def equilibrium_rhs(Lambda, eta, v_o=V_O, i_sp=I_SP, g_ratio=1.0):
    """Dynamics 2: V.6 with theta from V.11; state (v, Delta, ln m)."""

    def rhs(t, y):
        v = y[0]
        u = v * v / v_o**2
        theta = (eta * (1 / (1 - u) + g_ratio * v / (2 * i_sp)) - 1 / Lambda) / (1 + v * v)
        return [eta - (1 - u) * (theta + 1 / Lambda), v, -g_ratio * eta / i_sp]

    return rhs


def point_mass_rhs(Lambda, eta, v_o=V_O, i_sp=I_SP, g_ratio=1.0):
    """Dynamics 3: IV.4, IV.5 with centrifugal relief, IV.9 with '+', dDelta = v cos theta,
    IV.8; state (v, theta, ln mu, Delta, ln m)."""

    def rhs(t, y):
        v, th, lnmu = y[0], y[1], y[2]
        mu = math.exp(lnmu)
        return [
            eta - mu * v * v - math.sin(th),
            (Lambda * mu * v * v - (1 - v * v / v_o**2) * math.cos(th)) / v,
            g_ratio * eta / i_sp - 2 * v * math.sin(th),
            v * math.cos(th),
            -g_ratio * eta / i_sp,
        ]

    return rhs


def piecewise_scipy(make_rhs, y0, h, inputs, event=None, rtol=1e-13, atol=1e-15):
    """scipy DOP853 over each step with that step's inputs, restarted from its own end state.

    event: (g(y), direction) of a terminal limit. Returns (rows, stop): rows[k] = (tau, *y) at
    the end of step k; stop = (tau, y) where the event was reached, or None."""
    rows, y = [], list(y0)
    ev = None
    if event is not None:

        def ev(t, yy):
            return event[0](yy)

        ev.terminal, ev.direction = True, event[1]
    for k, (lam, eta) in enumerate(inputs):
        t0 = k * h
        sol = solve_ivp(
            make_rhs(lam, eta), (t0, t0 + h), y, method="DOP853", rtol=rtol, atol=atol, events=ev
        )
        assert sol.success, sol.message
        if ev is not None and sol.t_events[0].size:
            return rows, (float(sol.t_events[0][0]), list(sol.y_events[0][0]))
        y = list(sol.y[:, -1])
        rows.append((t0 + h, *y))
    return rows, None


def as_array(rows):
    return np.array(rows, dtype=float).T
