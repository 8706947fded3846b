"""TAV.fmu through fmpy: the interface contract, the oracles, events, errors, planet mode.

Every test loads build/TAV.fmu (built once per session by `tav build`, see conftest.py)."""
import math
import subprocess
import sys
import zipfile
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from tavmodel import closed_forms as cf
from tavmodel import planets

V_O = 19.4  # the FMU's default upsilon_o


def simulate(fmu, stop, dt=0.1, inputs=None, **start):
    from fmpy import simulate_fmu

    log = []

    def logger(c, inst, status, cat, msg):
        log.append((status, msg.decode()))

    res = simulate_fmu(str(fmu), start_values=start, stop_time=stop, output_interval=dt,
                       input=inputs, logger=logger, debug_logging=True)
    return res, log


class Slave:
    """A bare FMU2Slave instance, for status-level checks."""

    def __init__(self, fmu, **params):
        from fmpy import extract, read_model_description
        from fmpy.fmi2 import FMU2Slave

        self.md = read_model_description(str(fmu))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.types = {v.name: v.type for v in self.md.modelVariables}
        self.log = []
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=extract(str(fmu)),
                             modelIdentifier="TAV", instanceName="t")
        self.fmu.instantiate(loggingOn=False, callbacks=self._callbacks())
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        for k, v in params.items():
            self.set(k, v)

    def _callbacks(self):
        # fmpy's log proxy has one global target: after a simulate_fmu(logger=...) it points at
        # that run's freed callback, so the default callbacks would crash when the FMU logs
        from fmpy.fmi2 import (fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                               fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)
        from fmpy import calloc, free
        from fmpy.logging import addLoggerProxy

        def logger(env, inst, status, cat, msg):
            self.log.append((status, msg.decode()))

        cb = fmi2CallbackFunctions()
        cb.logger = fmi2CallbackLoggerTYPE(logger)
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        addLoggerProxy(__import__("ctypes").byref(cb))
        self._cb = cb  # the FMU holds a pointer to it for the instance's life
        return cb

    def set(self, name, value):
        if self.types[name] == "Integer":
            self.fmu.setInteger([self.vr[name]], [value])
        else:
            self.fmu.setReal([self.vr[name]], [value])

    def get(self, name):
        if self.types[name] == "Integer":
            return self.fmu.getInteger([self.vr[name]])[0]
        return self.fmu.getReal([self.vr[name]])[0]


def status_of(call):
    from fmpy.fmi1 import FMICallException

    try:
        call()
        return 0
    except FMICallException as e:
        return e.status


# --- the model description ------------------------------------------------------------------

def test_fmpy_validate_reports_no_problems(tav_fmu):
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(tav_fmu)) == []
    out = subprocess.run([str(__import__("pathlib").Path(sys.executable).parent / "fmpy"),
                          "validate", str(tav_fmu)], capture_output=True, text=True)
    assert out.returncode == 0 and "No problems found" in out.stdout


def test_model_description_contract(tav_fmu):
    with zipfile.ZipFile(tav_fmu) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
        names = z.namelist()
        doc = z.read("documentation/index.html").decode()
    assert root.find("CoSimulation").get("modelIdentifier") == "TAV"
    assert root.find("CoSimulation").get("canGetAndSetFMUstate") == "true"
    assert root.find("CoSimulation").get("canSerializeFMUstate") == "true"
    assert root.find("CoSimulation").get("canHandleVariableCommunicationStepSize") == "true"
    assert root.find("DefaultExperiment") is not None
    units = {u.get("name") for u in root.find("UnitDefinitions")}
    svs = {sv.get("name"): sv for sv in root.find("ModelVariables")}
    contract = {
        "input": ["eta", "Lambda"],
        "output": ["upsilon", "theta", "mu", "Delta", "mass_ratio", "load_factor", "V", "h", "D",
                   "q", "Mach"],
        "parameter": ["dynamics", "upsilon_0", "theta_0", "mu_0", "upsilon_o", "i_sp", "g_ratio",
                      "rtol", "planet", "ballistic_coefficient"],
    }
    for causality, names_ in contract.items():
        for n in names_:
            assert svs[n].get("causality") == causality, n
    expected_units = {"theta": "rad", "V": "m/s", "h": "m", "D": "m", "q": "Pa",
                      "ballistic_coefficient": "kg/m2", "upsilon": "1"}
    for n, u in expected_units.items():
        assert svs[n][0].get("unit") == u
    for n, sv in svs.items():
        assert sv.get("description"), n
        assert sv.get("variability"), n
        if sv[0].tag == "Real" and n != "event_time":  # its unit is the mode's: tau or s
            assert sv[0].get("unit") in units, n
    assert svs["dynamics"][0].tag == "Integer" and svs["planet"][0].tag == "Integer"
    # every calculated output is an initial unknown, in index order
    index = {sv.get("name"): i for i, sv in enumerate(root.find("ModelVariables"), start=1)}
    unknowns = [int(u.get("index")) for u in root.find("ModelStructure/InitialUnknowns")]
    assert unknowns == sorted(unknowns)
    assert index["upsilon"] in unknowns and index["V_H"] in unknowns
    assert "documentation/index.html" in names and "upsilon_0" in doc and "orbit" in doc


def test_runtime_imports_only_the_standard_library(tav_fmu, tmp_path):
    """Run the slave exactly as the FMU ships it, in a fresh interpreter, and list what it
    imported that is not the standard library."""
    with zipfile.ZipFile(tav_fmu) as z:
        z.extractall(tmp_path)
    script = f"""
import sys
sys.path[:] = [{str(tmp_path / 'resources')!r}] + [p for p in sys.path if 'site-packages' not in p]
from tav_slave import TAV
s = TAV(instance_name="x")
s.dynamics = 3
s.setup_experiment(0.0)
s.enter_initialization_mode(); s.exit_initialization_mode()
for i in range(50):
    s.do_step(0.1 * i, 0.1)
names = {{m.split('.')[0] for m in sys.modules}}
print(sorted(n for n in names - set(sys.stdlib_module_names) if not n.startswith('_')))
"""
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True)
    assert eval(out.stdout.strip()) == sorted(["interface", "pythonfmu", "tav_logic", "tav_slave", "tavmodel"])


# --- dynamics 1 against the closed forms --------------------------------------------------

@pytest.mark.parametrize("v0, Lambda, eta", [(3.0, 4.0, 0.5), (15.0, 3.0, 0.0), (5.0, 4.0, 0.25),
                                             (5.0, 4.0, 0.2), (18.0, 4.0, 0.2)],
                         ids=["boost", "glide", "neutral", "weak-thrust", "weak-above-steady"])
def test_dynamics1_against_closed_forms(tav_fmu, v0, Lambda, eta):
    end = min(cf.time_to_orbit(v0, Lambda, eta, V_O),
              cf.tau_from_upsilon(0.01, v0, Lambda, eta, V_O))
    stop = float(end) + 1.0 if np.isfinite(end) else 60.0
    res, log = simulate(tav_fmu, stop, 0.05, dynamics=1, upsilon_0=v0, Lambda=Lambda, eta=eta)
    t = res["time"]
    flying = res["event"] == 0
    np.testing.assert_allclose(res["upsilon"][flying], cf.upsilon(t[flying], v0, Lambda, eta, V_O),
                               rtol=1e-8)
    np.testing.assert_allclose(res["Delta"][flying][1:],
                               cf.distance(t[flying][1:], v0, Lambda, eta, V_O), rtol=1e-8)
    np.testing.assert_allclose(res["tau"][flying], t[flying], rtol=1e-15)  # time is tau here
    if np.isfinite(end):
        last = res[-1]
        assert last["event"] in (1, 2)
        assert last["event_time"] == pytest.approx(float(end), rel=1e-9)
        assert last["upsilon"] == (V_O if last["event"] == 1 else 0.01)
        assert any(("orbit" if last["event"] == 1 else "rest") in m for _, m in log)


def test_boost_cut_off_to_glide_through_an_input_signal(tav_fmu):
    v0, Lambda, eta, t_cut, stop = 3.0, 4.0, 0.5, 12.0, 35.0  # rest comes at 37.6
    signal = np.array([(0.0, eta, Lambda), (t_cut, eta, Lambda), (t_cut, 0.0, Lambda),
                       (stop, 0.0, Lambda)],
                      dtype=[("time", float), ("eta", float), ("Lambda", float)])
    res, _ = simulate(tav_fmu, stop, 0.1, inputs=signal, dynamics=1, upsilon_0=v0)
    t = res["time"]
    boost = t <= t_cut
    v_cut = float(cf.upsilon(t_cut, v0, Lambda, eta, V_O))
    d_cut = float(cf.distance(t_cut, v0, Lambda, eta, V_O))
    expected_v = np.where(boost, cf.upsilon(np.minimum(t, t_cut), v0, Lambda, eta, V_O),
                          cf.upsilon(np.maximum(t - t_cut, 0), v_cut, Lambda, 0.0, V_O))
    expected_d = np.where(boost, cf.distance(np.minimum(t, t_cut), v0, Lambda, eta, V_O),
                          d_cut + cf.distance(np.maximum(t - t_cut, 0), v_cut, Lambda, 0.0, V_O))
    assert res["event"][-1] == 0 and t[-1] == pytest.approx(stop)
    np.testing.assert_allclose(res["upsilon"], expected_v, rtol=1e-8)
    np.testing.assert_allclose(res["Delta"][1:], expected_d[1:], rtol=1e-8)
    assert res["mass_ratio"][-1] == pytest.approx(math.exp(-eta * t_cut / 10.0), rel=1e-10)


# --- dynamics 2 and 3 ------------------------------------------------------------------------

@pytest.mark.parametrize("v0, Lambda, eta", [(3.0, 4.0, 0.5), (12.0, 3.0, 0.0), (4.0, 4.0, 0.25)])
def test_dynamics2_against_exact_quadrature(tav_fmu, v0, Lambda, eta):
    res, _ = simulate(tav_fmu, 20.0, 0.1, dynamics=2, upsilon_0=v0, Lambda=Lambda, eta=eta,
                      i_sp=1e300)
    ok = (res["event"] == 0) & (res["time"] > 0)
    tau, delta = cf.equilibrium_quadrature(res["upsilon"][ok], v0, Lambda, eta, V_O)
    np.testing.assert_allclose(tau, res["time"][ok], rtol=1e-8)
    np.testing.assert_allclose(delta, res["Delta"][ok], rtol=1e-8)


def test_dynamics3_against_scipy(tav_fmu):
    v0, th0, mu0, Lambda, eta, i_sp, g = 9.0, 0.03, 0.01, 3.0, 0.3, 8.0, 1.0

    def rhs(t, y):  # IV.4, IV.5 with centrifugal relief, IV.9 with '+', as EQUATIONS.md has them
        v, th, lnmu, D, lnm = y
        mu = np.exp(lnmu)
        return [eta - mu * v * v - np.sin(th),
                (Lambda * mu * v * v - (1 - v * v / V_O ** 2) * np.cos(th)) / v,
                g * eta / i_sp - 2 * v * np.sin(th), v * np.cos(th), -g * eta / i_sp]

    res, _ = simulate(tav_fmu, 20.0, 0.1, dynamics=3, upsilon_0=v0, theta_0=th0, mu_0=mu0,
                      Lambda=Lambda, eta=eta, i_sp=i_sp)
    sol = solve_ivp(rhs, (0, 20), [v0, th0, np.log(mu0), 0, 0], method="DOP853", rtol=1e-12,
                    atol=1e-14, t_eval=res["time"])
    np.testing.assert_allclose(res["upsilon"], sol.y[0], rtol=1e-8)
    np.testing.assert_allclose(res["theta"], sol.y[1], rtol=1e-7, atol=1e-10)
    np.testing.assert_allclose(np.log(res["mu"]), sol.y[2], rtol=1e-8, atol=1e-9)
    np.testing.assert_allclose(res["Delta"], sol.y[3], rtol=1e-8, atol=1e-12)
    np.testing.assert_allclose(res["load_factor"],
                               res["mu"] * res["upsilon"] ** 2 * math.sqrt(1 + Lambda ** 2),
                               rtol=1e-12)


def test_dynamics3_started_on_the_glide_follows_it_on_average(tav_fmu):
    v0, Lambda = 15.0, 4.0
    mu0 = (1 / v0 ** 2 - 1 / V_O ** 2) / Lambda  # V.7
    th0 = -1 / Lambda / (1 + v0 ** 2)  # V.14, eta = 0
    res, _ = simulate(tav_fmu, 40.0, 0.01, dynamics=3, upsilon_0=v0, theta_0=th0, mu_0=mu0,
                      Lambda=Lambda, eta=0.0)
    v_eq = cf.upsilon(res["time"], v0, Lambda, 0.0, V_O)
    k = np.ones(400) / 400
    rel = np.abs(np.convolve(res["upsilon"], k, "valid") - np.convolve(v_eq, k, "valid"))
    assert (rel / np.convolve(v_eq, k, "valid")).max() < 0.02


# --- events --------------------------------------------------------------------------------

def test_each_terminal_event_discards_with_terminated(tav_fmu):
    from fmpy.fmi2 import fmi2Terminated

    cases = {  # name: (params, event code)
        "orbit": (dict(dynamics=1, upsilon_0=5.0, eta=0.8, Lambda=4.0), 1),
        "rest": (dict(dynamics=2, upsilon_0=3.0, eta=0.0, Lambda=2.0, upsilon_rest=0.5), 2),
        "ground": (dict(dynamics=1, planet=1, V_0=1500.0, eta=0.0, Lambda=3.0), 3),
    }
    for name, (params, code) in cases.items():
        s = Slave(tav_fmu, **params)
        s.fmu.exitInitializationMode()
        t, status = 0.0, 0
        for _ in range(100000):
            status = status_of(lambda: s.fmu.doStep(t, 1.0))
            if status:
                break
            t += 1.0
        assert status == 2, name  # fmi2Discard
        assert s.fmu.getBooleanStatus(fmi2Terminated), name
        assert s.get("event") == code, name
        assert t <= s.get("event_time") <= t + 1.0, name
        for out in ("upsilon", "theta", "mu", "Delta", "h", "V", "q", "Mach", "load_factor"):
            assert math.isfinite(s.get(out)), (name, out)
        # a further step is refused, not run past the limit
        assert status_of(lambda: s.fmu.doStep(t, 1.0)) >= 2
        s.fmu.terminate()
        s.fmu.freeInstance()


# --- bad input ------------------------------------------------------------------------------

BAD_PARAMETERS = [
    ("upsilon_0", 0.0), ("upsilon_0", -2.0), ("upsilon_0", 19.4), ("upsilon_0", math.nan),
    ("upsilon_o", 0.5), ("upsilon_o", math.inf), ("i_sp", 0.0), ("i_sp", -1.0), ("mu_0", 0.0),
    ("theta_0", 2.0), ("rtol", 0.0), ("rtol", 0.5), ("g_ratio", 0.0), ("upsilon_rest", 0.0),
    ("upsilon_rest", 12.0), ("dynamics", 0), ("dynamics", 4), ("planet", 5), ("planet", -1),
    ("Lambda", 0.0), ("eta", -1.0), ("gamma", 1.0),
]


@pytest.mark.parametrize("name, value", BAD_PARAMETERS)
def test_bad_parameter_fails_initialisation_with_error(tav_fmu, name, value):
    params = {"dynamics": 3} if name in ("mu_0", "theta_0") else {}
    s = Slave(tav_fmu, **params)
    s.log = []
    if name in ("Lambda", "eta"):  # an input out of range is refused at once
        assert status_of(lambda: s.set(name, value)) == 3
        assert status_of(s.fmu.exitInitializationMode) == 0  # the default stands
        return
    s.set(name, value)
    assert status_of(s.fmu.exitInitializationMode) == 3  # fmi2Error
    # the instance is not usable for stepping, and says so with an error, not a crash
    assert status_of(lambda: s.fmu.doStep(0.0, 0.1)) == 3


def test_bad_parameter_log_names_parameter_value_and_range(tav_fmu):
    res = subprocess.run([str(__import__("pathlib").Path(sys.executable).parent / "fmpy"),
                          "simulate", str(tav_fmu), "--start-values", "upsilon_0", "25"],
                         capture_output=True, text=True)
    text = res.stdout + res.stderr
    assert "upsilon_0 = 25.0 is outside the valid range (0, 19.4)" in text


@pytest.mark.parametrize("name, value", [("Lambda", 0.0), ("Lambda", -3.0), ("Lambda", math.nan),
                                         ("Lambda", math.inf), ("eta", -0.5), ("eta", math.nan),
                                         ("eta", -math.inf), ("eta", 1e9)])
@pytest.mark.parametrize("dynamics", [1, 3])
def test_bad_input_during_a_step_is_refused_and_state_kept(tav_fmu, name, value, dynamics):
    s = Slave(tav_fmu, dynamics=dynamics, upsilon_0=8.0, eta=0.3, Lambda=3.0)
    s.fmu.exitInitializationMode()
    for i in range(10):
        s.fmu.doStep(0.1 * i, 0.1)
    before = {n: s.get(n) for n in ("upsilon", "theta", "mu", "Delta", name)}
    assert status_of(lambda: s.set(name, value)) == 3  # fmi2Error
    assert {n: s.get(n) for n in before} == before  # nothing moved, the input kept its value
    # and the flight goes on from the last valid point as if nothing had been sent
    ref = Slave(tav_fmu, dynamics=dynamics, upsilon_0=8.0, eta=0.3, Lambda=3.0)
    ref.fmu.exitInitializationMode()
    for i in range(20):
        ref.fmu.doStep(0.1 * i, 0.1)
    for i in range(10, 20):
        s.fmu.doStep(0.1 * i, 0.1)
    assert s.get("upsilon") == ref.get("upsilon") and s.get("Delta") == ref.get("Delta")


def test_bad_step_size_is_an_error_and_keeps_the_state(tav_fmu):
    s = Slave(tav_fmu)
    s.fmu.exitInitializationMode()
    s.fmu.doStep(0.0, 0.5)
    v = s.get("upsilon")
    assert status_of(lambda: s.fmu.doStep(0.5, -0.1)) == 3
    assert status_of(lambda: s.fmu.doStep(0.5, math.nan)) == 3
    assert s.get("upsilon") == v


# --- planet mode --------------------------------------------------------------------------

@pytest.mark.parametrize("index", [1, 2, 3, 4])
@pytest.mark.parametrize("dynamics", [1, 3])
def test_planet_mode_scales(tav_fmu, index, dynamics):
    p = planets.get(index)
    beta = 300.0
    V0 = 0.5 * p.upsilon_o * p.V_H
    res, _ = simulate(tav_fmu, 60.0, 1.0, planet=index, dynamics=dynamics, V_0=V0, h_0=60e3,
                      ballistic_coefficient=beta, Lambda=3.0, eta=0.2, I_sp=350.0)
    t = res["time"]
    np.testing.assert_allclose(res["V"], p.V_H * res["upsilon"], rtol=1e-13)
    np.testing.assert_allclose(res["D"], 2 * p.H * res["Delta"], rtol=1e-13)
    np.testing.assert_allclose(res["tau"], t[: len(res)] / p.t_H, rtol=1e-12)
    # q = p upsilon^2 with p from the isothermal atmosphere at h, and = 1/2 rho V^2
    atm = p.atmosphere()
    pres = np.array([atm.pressure(h) for h in res["h"]])
    rho = np.array([atm.density(h) for h in res["h"]])
    np.testing.assert_allclose(res["q"], pres * res["upsilon"] ** 2, rtol=1e-9)
    np.testing.assert_allclose(res["q"], 0.5 * rho * res["V"] ** 2, rtol=1e-9)
    np.testing.assert_allclose(res["Mach"], res["V"] / np.array([atm.speed_of_sound(h) for h in res["h"]]),
                               rtol=1e-12)
    # mu is the air mass above in ballistic coefficients of the current mass
    np.testing.assert_allclose(res["mu"], pres / p.g / (beta * res["mass_ratio"]), rtol=1e-9)
    # mass flow with I_sp in seconds: m/m0 = exp(-g eta t / (g0 I_sp))
    np.testing.assert_allclose(res["mass_ratio"], np.exp(-p.g * 0.2 * t / (9.80665 * 350.0)),
                               rtol=1e-10)
    if dynamics == 1:  # in time seconds the closed form: tau = g t / V_H
        np.testing.assert_allclose(res["upsilon"],
                                   cf.upsilon(t * p.g / p.V_H, V0 / p.V_H, 3.0, 0.2, p.upsilon_o),
                                   rtol=1e-8)


def test_planet_mode_rejects_orbital_start_and_bad_dimensional_parameters(tav_fmu):
    for params in [dict(planet=1, V_0=8000.0), dict(planet=1, V_0=-1.0),
                   dict(planet=2, ballistic_coefficient=0.0), dict(planet=1, I_sp=0.0),
                   dict(planet=1, dynamics=3, h_0=-5.0)]:
        s = Slave(tav_fmu, **params)
        assert status_of(s.fmu.exitInitializationMode) == 3, params


def test_outputs_are_computed_in_initialisation_mode(tav_fmu):
    """Masters read calculated outputs before exiting initialisation (libcosim does)."""
    p = planets.EARTH
    s = Slave(tav_fmu, planet=1, dynamics=1, V_0=2000.0, Lambda=4.0, ballistic_coefficient=400.0)
    assert s.get("upsilon") == pytest.approx(2000.0 / p.V_H, rel=1e-14)
    assert s.get("mass_ratio") == 1.0
    assert s.get("V_H") == pytest.approx(p.V_H, rel=1e-14)
    mu = (1 / s.get("upsilon") ** 2 - 1 / p.upsilon_o ** 2) / 4.0  # V.7
    assert s.get("mu") == pytest.approx(mu, rel=1e-12)
    s.set("V_0", 3000.0)  # a later parameter change shows at once
    assert s.get("upsilon") == pytest.approx(3000.0 / p.V_H, rel=1e-14)
    s.fmu.exitInitializationMode()
    assert s.get("upsilon") == pytest.approx(3000.0 / p.V_H, rel=1e-14)
