"""Oracle cases shared by the tests of the FMI 2.0 FMU (test_fmu.py, build/TAV.fmu) and of the
FMI 3.0 FMU (test_fmi3.py, build/fmi3/TAV.fmu): the same model, so the same cases and the same
expected values, which come from tavmodel.closed_forms, its exact quadrature, scipy's DOP853 and
the planets' isothermal atmospheres, never from an FMU.

Each check takes `sim(stop, dt, inputs=None, **start_values) -> (result, log)`: one fmpy
simulate_fmu run of the FMU under test (see simulate()), so the checks know nothing of the FMI
version. Tolerances: the FMU integrates with DOP853 at rtol = 1e-12, so 1e-8 relative leaves
four orders of magnitude for the error accumulated over a few hundred steps while catching any
error of the model or the FMI layer (a wrong time, an input held wrongly, a missed step give
>= 1e-4).
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from tavmodel import closed_forms as cf
from tavmodel import planets

V_O = 19.4  # the FMU's default upsilon_o (interface.py)
EVENT_CODES = {"orbit": 1, "rest": 2, "ground": 3, "vertical": 4, "off_track": 5}


def simulate(fmu, stop, dt=0.1, inputs=None, early_return=False, start_time=None, **start):
    """fmpy.simulate_fmu with debug logging; returns (result, [(status, message)])."""
    from fmpy import simulate_fmu

    log = []

    def logger(*args):  # FMI 2.0: (env, instance, status, category, message); FMI 3.0: (env,
        log.append((args[-3], args[-1].decode()))  # status, category, message)

    kw = {} if start_time is None else {"start_time": start_time}
    if early_return:
        kw["early_return_allowed"] = True
    res = simulate_fmu(
        str(fmu),
        start_values=start,
        stop_time=stop,
        output_interval=dt,
        input=inputs,
        logger=logger,
        debug_logging=True,
        **kw,
    )
    return res, log


def assert_all_finite(res):
    for name in res.dtype.names:
        assert np.all(np.isfinite(res[name])), name


# --- dynamics 1 against the closed forms ----------------------------------------------------

DYNAMICS1_CASES = [
    (3.0, 4.0, 0.5),
    (15.0, 3.0, 0.0),
    (5.0, 4.0, 0.25),
    (5.0, 4.0, 0.2),
    (18.0, 4.0, 0.2),
]
DYNAMICS1_IDS = ["boost", "glide", "neutral", "weak-thrust", "weak-above-steady"]


def dynamics1(sim, v0, Lambda, eta):
    """The whole trajectory against VI.2/VII.2 and VI.5/VII.5; the stop (orbit or rest) at the
    closed-form time. Returns (result, log, exact stop time or inf)."""
    end = min(
        cf.time_to_orbit(v0, Lambda, eta, V_O), cf.tau_from_upsilon(0.01, v0, Lambda, eta, V_O)
    )
    stop = float(end) + 1.0 if np.isfinite(end) else 60.0
    res, log = sim(stop, 0.05, dynamics=1, upsilon_0=v0, Lambda=Lambda, eta=eta)
    assert_all_finite(res)
    t = res["time"]
    flying = res["event"] == 0
    np.testing.assert_allclose(
        res["upsilon"][flying], cf.upsilon(t[flying], v0, Lambda, eta, V_O), rtol=1e-8
    )
    np.testing.assert_allclose(
        res["Delta"][flying][1:], cf.distance(t[flying][1:], v0, Lambda, eta, V_O), rtol=1e-8
    )
    np.testing.assert_allclose(res["tau"][flying], t[flying], rtol=1e-15)  # time is tau here
    if np.isfinite(end):
        last = res[-1]
        assert last["event"] in (1, 2)
        assert last["event_time"] == pytest.approx(float(end), rel=1e-9)
        assert last["upsilon"] == (V_O if last["event"] == 1 else 0.01)
        assert any(("orbit" if last["event"] == 1 else "rest") in m for _, m in log)
    return res, log, float(end)


def boost_cut_off_to_glide(sim):
    """eta stepped from 0.5 to 0 at tau = 12 by an input signal: the boost closed form, then the
    glide closed form from the cut-off point."""
    v0, Lambda, eta, t_cut, stop = 3.0, 4.0, 0.5, 12.0, 35.0  # rest comes at 37.6
    signal = np.array(
        [(0.0, eta, Lambda), (t_cut, eta, Lambda), (t_cut, 0.0, Lambda), (stop, 0.0, Lambda)],
        dtype=[("time", float), ("eta", float), ("Lambda", float)],
    )
    res, _ = sim(stop, 0.1, inputs=signal, dynamics=1, upsilon_0=v0)
    t = res["time"]
    boost = t <= t_cut
    v_cut = float(cf.upsilon(t_cut, v0, Lambda, eta, V_O))
    d_cut = float(cf.distance(t_cut, v0, Lambda, eta, V_O))
    expected_v = np.where(
        boost,
        cf.upsilon(np.minimum(t, t_cut), v0, Lambda, eta, V_O),
        cf.upsilon(np.maximum(t - t_cut, 0), v_cut, Lambda, 0.0, V_O),
    )
    expected_d = np.where(
        boost,
        cf.distance(np.minimum(t, t_cut), v0, Lambda, eta, V_O),
        d_cut + cf.distance(np.maximum(t - t_cut, 0), v_cut, Lambda, 0.0, V_O),
    )
    assert res["event"][-1] == 0 and t[-1] == pytest.approx(stop)
    np.testing.assert_allclose(res["upsilon"], expected_v, rtol=1e-8)
    np.testing.assert_allclose(res["Delta"][1:], expected_d[1:], rtol=1e-8)
    assert res["mass_ratio"][-1] == pytest.approx(math.exp(-eta * t_cut / 10.0), rel=1e-10)


# --- dynamics 2 and 3 -------------------------------------------------------------------------

DYNAMICS2_CASES = [(3.0, 4.0, 0.5), (12.0, 3.0, 0.0), (4.0, 4.0, 0.25)]


def dynamics2(sim, v0, Lambda, eta):
    """Time and distance at each recorded upsilon against the exact V.6/V.11 quadrature."""
    res, _ = sim(20.0, 0.1, dynamics=2, upsilon_0=v0, Lambda=Lambda, eta=eta, i_sp=1e300)
    assert_all_finite(res)
    ok = (res["event"] == 0) & (res["time"] > 0)
    tau, delta = cf.equilibrium_quadrature(res["upsilon"][ok], v0, Lambda, eta, V_O)
    np.testing.assert_allclose(tau, res["time"][ok], rtol=1e-8)
    np.testing.assert_allclose(delta, res["Delta"][ok], rtol=1e-8)


def dynamics3(sim):
    """The point-mass equations integrated independently by scipy's DOP853 at rtol 1e-12."""
    v0, th0, mu0, Lambda, eta, i_sp, g = 9.0, 0.03, 0.01, 3.0, 0.3, 8.0, 1.0

    def rhs(t, y):  # IV.4, IV.5 with centrifugal relief, IV.9 with '+', as EQUATIONS.md has them
        v, th, lnmu, D, lnm = y
        mu = np.exp(lnmu)
        return [
            eta - mu * v * v - np.sin(th),
            (Lambda * mu * v * v - (1 - v * v / V_O**2) * np.cos(th)) / v,
            g * eta / i_sp - 2 * v * np.sin(th),
            v * np.cos(th),
            -g * eta / i_sp,
        ]

    res, _ = sim(
        20.0,
        0.1,
        dynamics=3,
        upsilon_0=v0,
        theta_0=th0,
        mu_0=mu0,
        Lambda=Lambda,
        eta=eta,
        i_sp=i_sp,
    )
    assert_all_finite(res)
    sol = solve_ivp(
        rhs,
        (0, 20),
        [v0, th0, np.log(mu0), 0, 0],
        method="DOP853",
        rtol=1e-12,
        atol=1e-14,
        t_eval=res["time"],
    )
    np.testing.assert_allclose(res["upsilon"], sol.y[0], rtol=1e-8)
    np.testing.assert_allclose(res["theta"], sol.y[1], rtol=1e-7, atol=1e-10)
    np.testing.assert_allclose(np.log(res["mu"]), sol.y[2], rtol=1e-8, atol=1e-9)
    np.testing.assert_allclose(res["Delta"], sol.y[3], rtol=1e-8, atol=1e-12)
    np.testing.assert_allclose(
        res["load_factor"], res["mu"] * res["upsilon"] ** 2 * math.sqrt(1 + Lambda**2), rtol=1e-12
    )


def dynamics3_on_the_glide(sim):
    """Started on the equilibrium glide, the point mass oscillates about it: 2 % on average."""
    v0, Lambda = 15.0, 4.0
    mu0 = (1 / v0**2 - 1 / V_O**2) / Lambda  # V.7
    th0 = -1 / Lambda / (1 + v0**2)  # V.14, eta = 0
    res, _ = sim(
        40.0, 0.01, dynamics=3, upsilon_0=v0, theta_0=th0, mu_0=mu0, Lambda=Lambda, eta=0.0
    )
    v_eq = cf.upsilon(res["time"], v0, Lambda, 0.0, V_O)
    k = np.ones(400) / 400
    rel = np.abs(np.convolve(res["upsilon"], k, "valid") - np.convolve(v_eq, k, "valid"))
    assert (rel / np.convolve(v_eq, k, "valid")).max() < 0.02


# --- planet mode ------------------------------------------------------------------------------


def planet_scales(sim, index, dynamics, start_time=0.0):
    """V = V_H upsilon, D = 2 H Delta, t - t_start = t_H tau, q = p upsilon^2 = rho V^2 / 2,
    Mach, mu from the pressure, the mass flow in seconds; dynamics 1 against its closed form."""
    p = planets.get(index)
    beta = 300.0
    V0 = 0.5 * p.upsilon_o * p.V_H
    kw = {"start_time": start_time} if start_time else {}
    res, _ = sim(
        start_time + 60.0,
        1.0,
        planet=index,
        dynamics=dynamics,
        V_0=V0,
        h_0=60e3,
        ballistic_coefficient=beta,
        Lambda=3.0,
        eta=0.2,
        I_sp=350.0,
        **kw,
    )
    assert_all_finite(res)
    t = res["time"] - start_time
    assert t[0] == 0.0 and t[-1] == pytest.approx(60.0)
    np.testing.assert_allclose(res["V"], p.V_H * res["upsilon"], rtol=1e-13)
    np.testing.assert_allclose(res["D"], 2 * p.H * res["Delta"], rtol=1e-13)
    np.testing.assert_allclose(res["tau"], t / p.t_H, rtol=1e-12)
    # q = p upsilon^2 with p from the isothermal atmosphere at h, and = 1/2 rho V^2
    atm = p.atmosphere()
    pres = np.array([atm.pressure(h) for h in res["h"]])
    rho = np.array([atm.density(h) for h in res["h"]])
    np.testing.assert_allclose(res["q"], pres * res["upsilon"] ** 2, rtol=1e-9)
    np.testing.assert_allclose(res["q"], 0.5 * rho * res["V"] ** 2, rtol=1e-9)
    np.testing.assert_allclose(
        res["Mach"], res["V"] / np.array([atm.speed_of_sound(h) for h in res["h"]]), rtol=1e-12
    )
    # mu is the air mass above in ballistic coefficients of the current mass
    np.testing.assert_allclose(res["mu"], pres / p.g / (beta * res["mass_ratio"]), rtol=1e-9)
    # mass flow with I_sp in seconds: m/m0 = exp(-g eta t / (g0 I_sp))
    np.testing.assert_allclose(
        res["mass_ratio"], np.exp(-p.g * 0.2 * t / (9.80665 * 350.0)), rtol=1e-10
    )
    if dynamics == 1:  # in time seconds the closed form: tau = g t / V_H
        np.testing.assert_allclose(
            res["upsilon"],
            cf.upsilon(t * p.g / p.V_H, V0 / p.V_H, 3.0, 0.2, p.upsilon_o),
            rtol=1e-8,
        )
    return res


def high_arc_altitude(sim):
    """A point-mass flight on Venus that arcs above 332 km (where p = 1e-9 p0, the altitude at
    which h was once held): h follows the state's mu everywhere, h = H ln(p0/p) with
    p = g (m/(C_D S)) mu from the isothermal atmosphere (II.2), written out here from the
    planet's constants; it rises above 332 km and comes down again, never flat."""
    p = planets.VENUS
    beta = 400.0
    res, _ = sim(
        1000.0,
        10.0,
        planet=3,
        dynamics=3,
        V_0=7000.0,
        h_0=300e3,
        theta_0=0.05,
        Lambda=1.0,
        eta=0.0,
        ballistic_coefficient=beta,
    )
    assert_all_finite(res)
    H = p.R_s * p.T / p.g
    pressure = p.g * beta * res["mass_ratio"] * res["mu"]
    np.testing.assert_allclose(res["h"], H * np.log(p.p0 / pressure), rtol=1e-12)
    top = H * math.log(1e9)  # 329.6 km
    above = res["h"] > top
    assert above.sum() >= 10 and res["h"].max() > top + 30e3
    assert np.all(np.diff(res["h"]) != 0.0)
    i = int(np.argmax(res["h"]))
    assert 0 < i < len(res) - 1 and res["h"][-1] < top  # up and down again
    return res


def altitude_at_orbit(sim):
    """At orbit in equilibrium flight mu = 0 (V.7) and h = H ln(p0/p) has no finite value: the
    one place the FMU caps h, at the altitude of p = 1e-300 Pa (about 700 H). Before the stop
    every h follows mu; the cap is above all of them; q = 0 there."""
    p = planets.EARTH
    beta = 400.0
    res, _ = sim(
        2000.0,
        10.0,
        planet=1,
        dynamics=1,
        V_0=0.6 * p.upsilon_o * p.V_H,
        eta=0.8,
        Lambda=4.0,
        ballistic_coefficient=beta,
    )
    assert res["event"][-1] == 1 and res["mu"][-1] == 0.0 and res["q"][-1] == 0.0
    H = p.R_s * p.T / p.g
    flying = res["event"] == 0
    pressure = p.g * beta * res["mass_ratio"][flying] * res["mu"][flying]
    np.testing.assert_allclose(res["h"][flying], H * np.log(p.p0 / pressure), rtol=1e-12)
    assert res["h"][-1] == pytest.approx(H * math.log(p.p0 / 1e-300), rel=1e-12)
    assert res["h"][-1] > res["h"][flying].max()
    return res


# --- terminal events, with their exact values ------------------------------------------------

TERMINAL_EVENTS = {  # name: start values (orbit at tau = 22.0, rest at 8.4, ground at 450 s)
    "orbit": dict(dynamics=1, upsilon_0=5.0, eta=0.8, Lambda=4.0),
    "rest": dict(dynamics=2, upsilon_0=3.0, eta=0.0, Lambda=2.0, upsilon_rest=0.5),
    "ground": dict(dynamics=1, planet=1, V_0=1500.0, eta=0.0, Lambda=3.0),
}


def expected_event(name):
    """{output: exact value at the event} and a relative tolerance, from the closed forms, the
    quadrature or the atmosphere; times in the FMU's time unit (tau, or s in planet mode)."""
    c = TERMINAL_EVENTS[name]
    if name == "orbit":  # VI.3: the boost reaches upsilon_o in finite time
        v0, Lam, eta = c["upsilon_0"], c["Lambda"], c["eta"]
        return {
            "event_time": float(cf.time_to_orbit(v0, Lam, eta, V_O)),
            "upsilon": V_O,
            "mu": 0.0,
            "Delta": float(cf.distance_to_orbit(v0, Lam, eta, V_O)),
        }, 1e-8
    if name == "rest":  # dynamics 2: the exact quadrature of V.6/V.11 down to upsilon_rest
        v0, Lam, eta, vr = c["upsilon_0"], c["Lambda"], c["eta"], c["upsilon_rest"]
        tau, delta = cf.equilibrium_quadrature(np.array([vr]), v0, Lam, eta, V_O)
        return {"event_time": float(tau[0]), "upsilon": vr, "Delta": float(delta[0])}, 1e-8
    # ground, Earth, dynamics 1, eta = 0 (constant mass): V.7 gives mu(upsilon); the ground is
    # where mu is the surface pressure's p0/(g m0/(C_D S)), m0/(C_D S) = 400 kg/m2 (default)
    p = planets.get(c["planet"])
    beta, Lam = 400.0, c["Lambda"]
    mu_ground = p.atmosphere().pressure(0.0) / (p.g * beta)
    v_ground = 1.0 / math.sqrt(Lam * mu_ground + 1.0 / p.upsilon_o**2)
    tau = float(cf.tau_from_upsilon(v_ground, c["V_0"] / p.V_H, Lam, 0.0, p.upsilon_o))
    return {"event_time": p.t_H * tau, "V": p.V_H * v_ground, "h": 0.0, "tau": tau}, 1e-8


def terminal_event(s, name):
    """Fly the instance s (fmu_harness.Instance, in initialisation mode with the start values of
    TERMINAL_EVENTS[name]) in steps of 1.0 to its stop, and check it by the version's rules:
    FMI 2.0 fmi2Discard with fmi2Terminated, FMI 3.0 OK with terminateSimulation (earlyReturn
    where the instance allows it); the last successful time is the event time, bit for bit;
    the outputs hold the event point (expected_event), finite; the stop is logged in
    logEvents; every further step answers Discard and moves nothing (steps_after_the_stop)."""
    from fmpy.fmi2 import fmi2LastSuccessfulTime

    from fmu_harness import DISCARD, OK, TERMINATED

    early_return = s.early_return
    assert s.exit() == OK
    stopped = False
    for _ in range(1000):  # the ground comes at 450 s
        t = s.t
        status, flags = s.step(1.0)
        if s.fmi3:
            assert status == OK, s.errors()
            event_flag, stopped, early, last = flags
            assert event_flag is False
            assert early is (early_return and stopped)  # early only at the stop, if allowed
        else:
            assert status in (OK, DISCARD), s.errors()
            stopped = status == DISCARD
            assert bool(s.fmu.getBooleanStatus(TERMINATED)) is stopped
            last = s.fmu.getRealStatus(fmi2LastSuccessfulTime)
        if stopped:
            break
        assert last == s.t
    assert stopped, name
    assert s.get("event") == EVENT_CODES[name]
    t_event = s.get("event_time")
    assert t < t_event < t + 1.0 and last == t_event
    expected, rel = expected_event(name)
    for out, value in expected.items():
        assert s.get(out) == pytest.approx(value, rel=rel, abs=0), out
    outputs = s.outputs()
    assert all(math.isfinite(x) for x in outputs), outputs
    assert any(
        f"{name}: the flight stopped" in m and st == OK and cat == "logEvents"
        for st, cat, m in s.log
    ), s.log
    steps_after_the_stop(s, name)
    s.close()


def steps_after_the_stop(s, name, h=1.0):
    """Three steps after the stop: each answers Discard, not Error (an importer that steps on,
    as OMSimulator does in FMI 3.0, must see a clean end), with FMI 2.0's fmi2Terminated or FMI
    3.0's terminateSimulation, the event time as the last successful time, no early return; the
    outputs do not move; one line says why (status OK, category logEvents), no error."""
    from fmu_harness import DISCARD, OK

    held, t_event, n_log = s.outputs(), s.get("event_time"), len(s.log)
    for _ in range(3):
        status, flags = s.step_flags(h)
        assert status == DISCARD, (status, s.log[n_log:])
        if s.fmi3:
            event_flag, terminate, early, last = flags
            assert terminate and not early and not event_flag
        else:
            terminate, last = flags
            assert terminate
        assert last == t_event
        assert s.outputs() == held
    assert s.log[n_log:] == [
        (
            OK,
            "logEvents",
            f"the flight has already stopped ({name}); this step and every later one is "
            "discarded, the state held at the stop (reset the FMU to fly again)",
        )
    ]


# --- bad parameters and inputs ---------------------------------------------------------------

BAD_PARAMETERS = [
    ("upsilon_0", 0.0),
    ("upsilon_0", -2.0),
    ("upsilon_0", 19.4),
    ("upsilon_0", math.nan),
    ("upsilon_o", 0.5),
    ("upsilon_o", math.inf),
    ("i_sp", 0.0),
    ("i_sp", -1.0),
    ("mu_0", 0.0),
    ("theta_0", 2.0),
    ("rtol", 0.0),
    ("rtol", 0.5),
    ("g_ratio", 0.0),
    ("upsilon_rest", 0.0),
    ("upsilon_rest", 12.0),
    ("dynamics", 0),
    ("dynamics", 6),
    ("latitude_0", 2.0),
    ("heading_0", 6.3),
    ("longitude_0", math.nan),
    ("gravity", 2),
    ("planet", 5),
    ("planet", -1),
    ("Lambda", 0.0),
    ("eta", -1.0),
    ("gamma", 1.0),
]
NEEDS_DYNAMICS_3 = ("mu_0", "theta_0")  # parameters that only dynamics 3 reads

BAD_PLANET_PARAMETERS = [
    dict(planet=1, V_0=8000.0),
    dict(planet=1, V_0=-1.0),
    dict(planet=2, ballistic_coefficient=0.0),
    dict(planet=1, I_sp=0.0),
    dict(planet=1, dynamics=3, h_0=-5.0),
    dict(planet=1, dynamics=5, V_0=8500.0),
]

BAD_INPUTS = [
    ("Lambda", 0.0),
    ("Lambda", -3.0),
    ("Lambda", math.nan),
    ("Lambda", math.inf),
    ("eta", -0.5),
    ("eta", math.nan),
    ("eta", -math.inf),
    ("eta", 1e9),
    ("sigma", math.nan),
    ("sigma", math.inf),
]

# -- FMU state replay (test_fmu_hosts.py, test_fmi3.py) ---------------------------------------

# variable communication step sizes, 50 steps (tau ~ 8)
STATE_STEPS = [[0.1, 0.37, 0.05, 0.2, 0.013][i % 5] for i in range(50)]
STATE_K = 20  # the state is taken after 20 steps, then 30 more are replayed

STATE_CASES = {
    # inputs held constant
    "constant": dict(changes={}),
    # eta set to a new value right after getFMUstate (a step change at the state's time), and
    # Lambda changed half-way through the replayed steps
    "eta-step-change": dict(
        changes={str(STATE_K): {"eta": 0.8}, str(STATE_K + 15): {"Lambda": 3.0}}
    ),
    # eta set to the new value before getFMUstate, the state taken between the input change and
    # the next doStep: restoring it must restore the new eta (it is not set again)
    "state-after-eta-change": dict(
        changes={str(STATE_K): {"eta": 0.8}, str(STATE_K + 15): {"Lambda": 3.0}},
        state_after_change=True,
    ),
}


def state_params(dynamics):
    params = {"dynamics": dynamics, "upsilon_0": 10.0, "Lambda": 2.0, "eta": 0.0}
    if dynamics == 3:
        params.update(theta_0=-0.01, mu_0=0.004)
    return params
