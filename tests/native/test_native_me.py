"""The native TAV.fmu in Model Exchange through fmpy (its CVODE, API and command line), FMI 2.0
and 3.0: the importer's solver integrates the FMU's continuous state and locates the stops on
its event indicators.

Tolerance: CVODE at a relative tolerance of 1e-13 (absolute = nominal 1 x that) reproduces the
closed forms to ~1e-11 (boost) and ~1e-9 (the glide near rest, where the relative error of
upsilon is ill-conditioned: dv/dtau stays ~ -1/Lambda while v -> 0) - measured; 1e-8 leaves
one to three orders of magnitude. Speeds below 0.1 are compared through the stop time instead.
A stop is found where the solver's root finder puts it: fmpy records the row at that time
before the event update, so its upsilon is the limit to the solver's tolerance.
"""

import math
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import fmu_oracles as oracles
from native_helpers import OK, Instance, c_array, status_of
from tavmodel import closed_forms as cf
from tavmodel import planets

BIN = Path(sys.executable).parent
V_O = oracles.V_O
RTOL = 1e-13  # the importer's solver
TOL = 1e-8  # against the closed forms


@pytest.fixture(scope="module", params=[2, 3], ids=["fmi2", "fmi3"])
def native(request, native_fmu, native3_fmu):
    return native_fmu if request.param == 2 else native3_fmu


def me(fmu, stop, dt=0.05, inputs=None, rtol=RTOL, **start):
    """fmpy's Model Exchange simulation with CVODE; returns (result, [messages])."""
    from fmpy import simulate_fmu

    log = []

    def logger(*args):
        log.append(args[-1].decode())

    res = simulate_fmu(
        str(fmu),
        fmi_type="ModelExchange",
        solver="CVode",
        relative_tolerance=rtol,
        start_values=start,
        stop_time=stop,
        output_interval=dt,
        input=inputs,
        logger=logger,
        debug_logging=True,
    )
    return res, log


def rel(a, b):
    return float(np.max(np.abs(np.asarray(a) - b) / np.abs(b)))


@pytest.mark.parametrize("v0, Lambda, eta", oracles.DYNAMICS1_CASES, ids=oracles.DYNAMICS1_IDS)
def test_dynamics1_against_closed_forms(native, v0, Lambda, eta):
    t_orbit = float(cf.time_to_orbit(v0, Lambda, eta, V_O))
    end = min(t_orbit, float(cf.tau_from_upsilon(0.01, v0, Lambda, eta, V_O)))
    res, log = me(
        native,
        end + 1.0 if math.isfinite(end) else 60.0,
        dynamics=1,
        upsilon_0=v0,
        Lambda=Lambda,
        eta=eta,
    )
    t = res["time"]
    v = cf.upsilon(t, v0, Lambda, eta, V_O)
    fast = v > 0.1
    assert rel(res["upsilon"][fast], v[fast]) < TOL
    assert rel(res["Delta"][1:], cf.distance(t[1:], v0, Lambda, eta, V_O)) < TOL
    np.testing.assert_array_equal(res["tau"], t)  # planet 0: the FMU's time is tau
    if math.isfinite(end):  # the run ends at the stop, which the event indicator located
        assert t[-1] == pytest.approx(end, rel=TOL, abs=0)
        orbit = end == t_orbit
        assert res["upsilon"][-1] == pytest.approx(V_O if orbit else 0.01, rel=1e-9)
        assert any(("orbit" if orbit else "rest") + ": the flight stopped" in m for m in log)
    else:
        assert t[-1] == pytest.approx(60.0)


def test_boost_cut_off_to_glide_through_an_input_signal(native):
    """An input event: fmpy hands eta = 0 to the FMU from tau = 12 on."""
    oracles.boost_cut_off_to_glide(
        lambda stop, dt, inputs=None, **s: me(native, stop, dt, inputs, **s)
    )


@pytest.mark.parametrize("v0, Lambda, eta", oracles.DYNAMICS2_CASES)
def test_dynamics2_against_exact_quadrature(native, v0, Lambda, eta):
    oracles.dynamics2(lambda stop, dt, **s: me(native, stop, dt, **s), v0, Lambda, eta)


def test_dynamics3_against_scipy(native):
    oracles.dynamics3(lambda stop, dt, **s: me(native, stop, dt, **s))


@pytest.mark.parametrize("index", [1, 2, 3, 4])
@pytest.mark.parametrize("dynamics", [1, 3])
def test_planet_mode_scales(native, index, dynamics):
    """Relations between the outputs (exact up to rounding) and dynamics 1's closed form: a
    solver tolerance of 1e-10 is enough, and CVODE needs no more than its 500 steps per output
    interval for the point mass decelerating hard in Venus' 92 bar (it does at 1e-13)."""
    oracles.planet_scales(
        lambda stop, dt, **s: me(native, stop, dt, rtol=1e-10, **s), index, dynamics
    )


@pytest.mark.parametrize("name", list(oracles.TERMINAL_EVENTS))
def test_each_stop_is_found_within_the_solver_tolerance(native, name):
    expected, _ = oracles.expected_event(name)
    res, log = me(
        native, 2000.0 if name == "ground" else 40.0, 1.0, **oracles.TERMINAL_EVENTS[name]
    )
    last = res[-1]
    assert last["time"] == pytest.approx(expected["event_time"], rel=TOL, abs=0)
    for out, value in expected.items():
        if out not in ("event_time", "h", "mu"):
            assert last[out] == pytest.approx(value, rel=TOL, abs=0), out
    if name == "ground":  # within the solver's tolerance of the ground, in metres
        assert abs(last["h"]) < 1e-3
    assert sum(f"{name}: the flight stopped" in m for m in log) == 1


def test_point_mass_entry_on_earth_reaches_the_ground(native):
    """Dynamics 3 in planet mode against scipy's DOP853 on the same equations (IV.4, IV.5,
    IV.9 in seconds), a phugoid down to the ground."""
    p = planets.EARTH
    beta, V0, h0, Lam = 400.0, 3000.0, 40e3, 2.0
    res, log = me(
        native,
        3000.0,
        2.0,
        planet=1,
        dynamics=3,
        V_0=V0,
        h_0=h0,
        Lambda=Lam,
        ballistic_coefficient=beta,
    )
    mu_g = p.p0 / (p.g * beta)
    mu0 = p.atmosphere().pressure(h0) / (p.g * beta)

    def rhs(t, y):
        v, th, lnmu, D = y[:4]
        mu = np.exp(lnmu)
        return [
            (-mu * v * v - np.sin(th)) / p.t_H,
            ((Lam * mu * v * v - (1 - v * v / p.upsilon_o**2) * np.cos(th)) / v) / p.t_H,
            (-2 * v * np.sin(th)) / p.t_H,
            v * np.cos(th) / p.t_H,
        ]

    ground = lambda t, y: np.exp(y[2]) / mu_g - 1.0  # noqa: E731
    ground.terminal, ground.direction = True, 1
    sol = solve_ivp(
        rhs,
        (0, 3000.0),
        [V0 / p.V_H, 0.0, np.log(mu0), 0.0],
        method="DOP853",
        rtol=1e-12,
        atol=1e-14,
        events=ground,
        dense_output=True,
    )
    t_ground = sol.t_events[0][0]
    assert res["time"][-1] == pytest.approx(t_ground, rel=TOL)
    t = res["time"][:-1]
    y = sol.sol(t)
    assert rel(res["upsilon"][:-1], y[0]) < TOL
    assert np.max(np.abs(res["theta"][:-1] - y[1])) < 1e-7
    assert rel(res["Delta"][1:-1], y[3][1:]) < TOL
    theta = res["theta"]
    assert np.sum(np.diff(np.sign(np.diff(theta))) != 0) >= 2  # it swings: a phugoid
    assert any("ground: the flight stopped" in m for m in log)


def test_fmpy_cli_model_exchange(native, tmp_path):
    out = tmp_path / "me.csv"
    res = subprocess.run(
        [
            str(BIN / "fmpy"),
            "simulate",
            str(native),
            "--interface-type",
            "ModelExchange",
            "--solver",
            "CVode",
            "--relative-tolerance",
            str(RTOL),
            "--start-values",
            "dynamics",
            "1",
            "upsilon_0",
            "3",
            "Lambda",
            "4",
            "eta",
            "0.5",
            "--stop-time",
            "60",
            "--output-interval",
            "0.1",
            "--output-file",
            str(out),
        ],
        capture_output=True,
        text=True,
    )
    assert res.returncode == 0, res.stderr
    d = np.genfromtxt(out, delimiter=",", names=True)
    assert rel(d["upsilon"], cf.upsilon(d["time"], 3.0, 4.0, 0.5, V_O)) < TOL
    assert d["time"][-1] == pytest.approx(float(cf.time_to_orbit(3.0, 4.0, 0.5, V_O)), rel=TOL)


def test_model_exchange_calls_directly(native, tmp_path):
    """The continuous-time interface by hand: states, derivatives (= the right-hand side per
    unit of the FMU's time), indicators, nominals, the event update that terminates, and an
    FMU state that takes the time and the states back."""
    d = tmp_path / "me"
    with zipfile.ZipFile(native) as z:
        z.extractall(d)
    p = planets.MARS
    s = Instance(d, kind="me", planet=2, dynamics=1, V_0=2000.0, Lambda=3.0, eta=0.5)
    fmu, fmi3 = s.fmu, s.fmi3

    def get(fn, n):
        a, ptr = c_array(n)
        fn(ptr, n)
        return a

    states = lambda: get(fmu.getContinuousStates, 7)  # noqa: E731
    derivative_getter = fmu.getContinuousStateDerivatives if fmi3 else fmu.getDerivatives
    derivatives = lambda: get(derivative_getter, 7)  # noqa: E731
    indicators = lambda: get(fmu.getEventIndicators, 5)  # noqa: E731
    assert s.exit() == OK
    fmu.updateDiscreteStates() if fmi3 else fmu.newDiscreteStates()
    fmu.enterContinuousTimeMode()
    x = states()
    v0 = 2000.0 / p.V_H
    assert list(x) == [v0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    dx = derivatives()
    i_sp = 400.0 / p.t_H
    assert dx[0] == pytest.approx(
        ((v0 / p.upsilon_o) ** 2 + 3.0 * 0.5 - 1) / 3.0 / p.t_H, rel=1e-14
    )  # VI.1 per second
    assert dx[3] == pytest.approx(v0 / p.t_H, rel=1e-14)
    assert dx[4] == pytest.approx(-p.g_ratio * 0.5 / i_sp / p.t_H, rel=1e-14)
    assert dx[1] == dx[2] == 0.0  # the equilibrium dynamics keep theta, ln mu algebraic
    assert dx[5] == dx[6] == 0.0  # psi and phi: dynamics 5 only
    z = indicators()
    assert z[0] == pytest.approx(v0 - p.upsilon_o) and z[1] == pytest.approx(v0 - 4.0 / p.V_H)
    assert z[2] < 0  # above the ground
    assert z[3] == z[4] == -1.0  # vertical and off_track: dynamics 5 only
    assert list(get(fmu.getNominalsOfContinuousStates, 7)) == [1.0] * 7
    state = fmu.getFMUState() if fmi3 else fmu.getFMUstate()
    # the state at orbit speed: the indicator crosses, the event update stops the flight
    fmu.setTime(12.0)
    moved, ptr = c_array(x + [p.upsilon_o - v0 + 1e-9, 0, 0, 1.0, -0.01, 0, 0])
    fmu.setContinuousStates(ptr, 7)
    assert indicators()[0] > 0
    fmu.enterEventMode()
    flags = fmu.updateDiscreteStates() if fmi3 else fmu.newDiscreteStates()
    assert flags[1]  # terminateSimulation
    assert s.get("event") == 1 and s.get("event_time") == 12.0 and s.get("upsilon") == p.upsilon_o
    assert any("orbit: the flight stopped at t = 12.0" in m for m in s.messages())
    # the state from before the stop: the time and the states come back, the flight goes on
    (fmu.setFMUState if fmi3 else fmu.setFMUstate)(state)
    assert s.get("event") == 0 and list(states()) == list(x)
    fmu.enterContinuousTimeMode()
    _, ptr = c_array(4)
    assert status_of(lambda: fmu.setContinuousStates(ptr, 4)) != OK  # nx is 7
    s.close()


def test_derivatives_follow_every_change_of_what_they_depend_on(native, tmp_path):
    """The derivatives are evaluated once per change (a solver may read them all at once and one
    by one as der(x_*)): each read after a change of the states, an input or an FMU state gives
    the right-hand side there, IV.4, IV.5, IV.9, IV.8 of tavmodel.equations (the point mass,
    unit time scale), to 1e-15 relative (the C terms are the same doubles but for the order of
    a few products); going back to earlier states gives the earlier derivatives bit for bit."""
    from tavmodel import equations as eq

    d = tmp_path / "me"
    with zipfile.ZipFile(native) as z:
        z.extractall(d)
    s = Instance(
        d, kind="me", dynamics=3, upsilon_0=12.0, theta_0=0.02, mu_0=0.004, Lambda=3.0, eta=0.2
    )
    fmu, fmi3 = s.fmu, s.fmi3
    i_sp, g_ratio = s.get("i_sp"), s.get("g_ratio")
    names = [
        "der(x_upsilon)",
        "der(x_theta)",
        "der(x_ln_mu)",
        "der(x_Delta)",
        "der(x_ln_mass_ratio)",
        "der(x_psi)",
        "der(x_phi)",
    ]

    def derivatives():
        a, ptr = c_array(7)
        (fmu.getContinuousStateDerivatives if fmi3 else fmu.getDerivatives)(ptr, 7)
        assert list(a) == s.values(names)  # the same values whichever way they are read
        return list(a)

    def rhs(v, theta, ln_mu, Lambda, eta=0.2):
        mu = math.exp(ln_mu)
        return [
            eq.dv_dtau_IV4(v, theta, mu, eta),
            eq.dtheta_dtau_IV5(v, theta, mu, Lambda, V_O),
            eq.dlnmu_dtau_IV9(v, theta, eta, i_sp, g_ratio),
            eq.dDelta_dtau(v, theta),
            eq.dlnm_dtau_IV8(eta, i_sp, g_ratio),
            0.0,
            0.0,
        ]

    def set_states(x):
        _, ptr = c_array(x)
        assert status_of(lambda: fmu.setContinuousStates(ptr, 7)) == OK

    assert s.exit() == OK
    fmu.updateDiscreteStates() if fmi3 else fmu.newDiscreteStates()
    fmu.enterContinuousTimeMode()
    x1 = [12.0, 0.02, math.log(0.004), 0.0, 0.0, 0.0, 0.0]
    d1 = derivatives()
    assert d1 == pytest.approx(rhs(12.0, 0.02, math.log(0.004), 3.0), rel=1e-15, abs=1e-300)
    x2 = [11.5, -0.03, math.log(0.006), 2.0, -0.01, 0.0, 0.0]
    set_states(x2)
    d2 = derivatives()
    assert d2 == pytest.approx(rhs(11.5, -0.03, math.log(0.006), 3.0), rel=1e-15)
    assert d2[0] != d1[0] and d2[1] != d1[1]
    state = fmu.getFMUState() if fmi3 else fmu.getFMUstate()
    s.set("Lambda", 5.0)  # an input: IV.5's lift term
    d3 = derivatives()
    assert d3 == pytest.approx(rhs(11.5, -0.03, math.log(0.006), 5.0), rel=1e-15)
    assert d3[1] != d2[1]
    fmu.setTime(3.0)  # the dynamics are autonomous: the time changes nothing
    assert derivatives() == d3
    s.set("Lambda", 3.0)
    set_states(x1)
    assert derivatives() == d1
    (fmu.setFMUState if fmi3 else fmu.setFMUstate)(state)
    assert derivatives() == d2
    s.close()
