"""TAV.fmu through fmpy, FMI 2.0 (build/TAV.fmu) and FMI 3.0 (build/fmi3/TAV.fmu) side by side:
the promises both versions make, each test run for both (the `fmi` fixture); what only one
version has (its XML, its status inquiries) is at the end, and FMI 3.0's own in test_fmi3.py.

The FMUs are built once per session by `tav build` and `tav build --fmi3` (conftest.py). The
instances run in this process (fmu_harness.Instance): pythonfmu then finds the tavmodel already
imported here, the repository's, not the FMU's bundled copy; the bundled copy runs in a fresh
interpreter in test_runtime_imports_only_the_standard_library and in test_fmu_hosts.py. The
oracle cases are fmu_oracles.py's: closed forms, exact quadrature, scipy, the atmospheres.
"""

import math
import os
import subprocess
import xml.etree.ElementTree as ET
import zipfile
from functools import partial

import numpy as np
import pytest

import fmu_oracles as oracles
from fmu_harness import (
    BIN,
    DISCARD,
    ERROR,
    OK,
    V_O,
    Instance,
    extracted,
    run_program,
    status_of,
)
from fmu_src import interface
from tavmodel import closed_forms as cf
from tavmodel import planets

OUTPUTS = [v.name for v in interface.VARIABLES if v.causality == "output"]
_INDEX = {v.name: i for i, v in enumerate(interface.VARIABLES)}


@pytest.fixture(scope="module")
def fmu_dir(fmu, fmi, tmp_path_factory):
    return extracted(fmu, tmp_path_factory, f"tav{fmi}")


@pytest.fixture(scope="module")
def sim(fmu, fmi):
    """`sim` of fmu_oracles: fmpy.simulate_fmu; FMI 3.0 with early return allowed (fmpy then
    stamps the last row of a stopped run with lastSuccessfulTime, as FMI 2.0's
    fmi2LastSuccessfulTime)."""
    return partial(oracles.simulate, fmu, early_return=fmi == 3)


def _value_text(name, value):
    """The value as the FMU's log writes it."""
    return (
        repr(float(value)) if interface.VARIABLES[_INDEX[name]].type == "Real" else repr(int(value))
    )


def _flying(fmu_dir, dynamics, n_steps):
    s = Instance(fmu_dir, dynamics=dynamics, upsilon_0=8.0, eta=0.3, Lambda=3.0)
    assert s.exit() == OK
    for _ in range(n_steps):
        assert s.step(0.1)[0] == OK, s.errors()
    return s


# --- the model description and the runtime ---------------------------------------------------


def test_fmpy_validate_reports_no_problems(fmu):
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(fmu)) == []
    out = subprocess.run([str(BIN / "fmpy"), "validate", str(fmu)], capture_output=True, text=True)
    assert out.returncode == 0 and "No problems found" in out.stdout, out.stdout + out.stderr


@pytest.mark.parametrize("kind", ["tav2", "tav3", "propulsion"])
def test_runtime_imports_only_the_standard_library(
    kind, tav_fmu, tav3_fmu, propulsion_fmu, tmp_path
):
    """The FMU's Python as it ships, in a fresh interpreter without site-packages: besides the
    standard library it imports only what it bundles (its slave, tavmodel, tavfmi, pythonfmu)."""
    fmu = {"tav2": tav_fmu, "tav3": tav3_fmu, "propulsion": propulsion_fmu}[kind]
    with zipfile.ZipFile(fmu) as z:
        z.extractall(tmp_path)
    resources = str(tmp_path / "resources")
    env = dict(os.environ, PYTHONPATH=resources)
    r = run_program("fmu_imports", resources, kind, env=env, python=("-S",))
    expected = {
        "tav2": ["pythonfmu", "tav_fmu_fmi2"],
        "tav3": ["pythonfmu3", "tav_fmu_fmi3"],
        "propulsion": ["propulsion_fmu_fmi2", "pythonfmu"],
    }[kind]
    assert r["modules"] == sorted(expected + ["fmu_src", "tavfmi", "tavmodel"])
    assert all(r["steps"]) and len(r["steps"]) >= 5


# --- dynamics 1 against the closed forms ----------------------------------------------------


@pytest.mark.parametrize("v0, Lambda, eta", oracles.DYNAMICS1_CASES, ids=oracles.DYNAMICS1_IDS)
def test_dynamics1_against_closed_forms(sim, v0, Lambda, eta):
    res, log, end = oracles.dynamics1(sim, v0, Lambda, eta)
    if np.isfinite(end):  # the last row is the event point, stamped with the event time
        assert res["time"][-1] == res["event_time"][-1] == res["tau"][-1]
        assert np.all(np.diff(res["time"]) > 0)
    else:
        assert (res["event"] == 0).all() and (res["event_time"] == -1.0).all()


def test_boost_cut_off_to_glide_through_an_input_signal(sim):
    oracles.boost_cut_off_to_glide(sim)


# --- dynamics 2 and 3 ------------------------------------------------------------------------


@pytest.mark.parametrize("v0, Lambda, eta", oracles.DYNAMICS2_CASES)
def test_dynamics2_against_exact_quadrature(sim, v0, Lambda, eta):
    oracles.dynamics2(sim, v0, Lambda, eta)


def test_dynamics3_against_scipy(sim):
    oracles.dynamics3(sim)


def test_dynamics3_started_on_the_glide_follows_it_on_average(sim):
    oracles.dynamics3_on_the_glide(sim)


# --- planet mode --------------------------------------------------------------------------


@pytest.mark.parametrize("index", [1, 2, 3, 4])
@pytest.mark.parametrize("dynamics", [1, 3])
def test_planet_mode_scales(sim, index, dynamics):
    oracles.planet_scales(sim, index, dynamics)


@pytest.mark.parametrize("dynamics", [1, 3])
def test_planet_mode_with_a_start_time(sim, dynamics):
    """t = t_start + t_H tau from a start time of 100 s (FMI 3.0: pythonfmu3 does not pass
    fmi3EnterInitializationMode's startTime to Python; the shim does)."""
    res = oracles.planet_scales(sim, 1, dynamics, start_time=100.0)
    assert res["time"][0] == 100.0 and res["tau"][0] == 0.0


def test_altitude_follows_mu_above_the_old_cap(sim):
    oracles.high_arc_altitude(sim)


def test_altitude_capped_only_at_orbit(sim):
    oracles.altitude_at_orbit(sim)


@pytest.mark.parametrize("params", oracles.BAD_PLANET_PARAMETERS)
def test_planet_mode_rejects_orbital_start_and_bad_dimensional_parameters(fmu_dir, params):
    s = Instance(fmu_dir, **params)
    assert s.exit() == ERROR, params
    (msg,) = s.errors()
    name = next(k for k in params if k not in ("planet", "dynamics"))
    assert f"{name} = {_value_text(name, params[name])}" in msg and "valid range" in msg, msg
    s.close()


def test_outputs_are_computed_in_initialisation_mode(fmu_dir):
    """Masters read calculated outputs before exiting initialisation (libcosim does)."""
    p = planets.EARTH
    s = Instance(fmu_dir, planet=1, dynamics=1, V_0=2000.0, Lambda=4.0, ballistic_coefficient=400.0)
    assert s.get("upsilon") == pytest.approx(2000.0 / p.V_H, rel=1e-14)
    assert s.get("mass_ratio") == 1.0 and s.get("event") == 0
    assert s.get("V_H") == pytest.approx(p.V_H, rel=1e-14)
    mu = (1 / s.get("upsilon") ** 2 - 1 / p.upsilon_o**2) / 4.0  # V.7
    assert s.get("mu") == pytest.approx(mu, rel=1e-12)
    s.set("V_0", 3000.0)  # a later parameter change shows at once
    assert s.get("upsilon") == pytest.approx(3000.0 / p.V_H, rel=1e-14)
    assert s.exit() == OK
    assert s.get("upsilon") == pytest.approx(3000.0 / p.V_H, rel=1e-14)
    s.close()


# --- the stops: orbit, rest, ground --------------------------------------------------------------


@pytest.mark.parametrize("name", list(oracles.TERMINAL_EVENTS))
def test_each_terminal_event_stops_at_the_event(fmu_dir, name):
    """The step that reaches a stop asks to terminate (FMI 2.0: fmi2Discard with fmi2Terminated;
    FMI 3.0: terminateSimulation); the last successful time is the event time, bit for bit; the
    outputs hold the event point; a further step is refused with an error and moves nothing.
    (With FMI 3.0's early return: test_fmi3.py.)"""
    oracles.terminal_event(Instance(fmu_dir, **oracles.TERMINAL_EVENTS[name]), name)


# --- bad input ------------------------------------------------------------------------------


@pytest.mark.parametrize("name, value", oracles.BAD_PARAMETERS)
def test_bad_parameter_fails_initialisation_with_error(fmu_dir, fmi, name, value):
    params = {"dynamics": 3} if name in oracles.NEEDS_DYNAMICS_3 else {}
    s = Instance(fmu_dir, **params)
    if name in ("Lambda", "eta"):  # an input out of range is refused at once
        assert status_of(s.set, name, value) == ERROR
        assert s.get(name) == interface.VARIABLES[_INDEX[name]].start
        assert s.exit() == OK  # the default stands
        s.close()
        return
    s.set(name, value)
    assert s.exit() == ERROR
    # the log line names the parameter, its value and the valid range (or the valid choices)
    (msg,) = s.errors()
    assert f"{name} = {_value_text(name, value)}" in msg, msg
    assert "valid range" in msg or "is not one of" in msg, msg
    # the instance survives: stepping says why it cannot, the outputs are numbers, and after a
    # reset it flies with the defaults
    assert s.step(0.1)[0] == ERROR
    assert s.errors()[-1] == msg
    assert all(math.isfinite(x) for x in s.outputs())
    assert s.reset() == OK
    assert s.exit() == OK
    assert s.step(0.5)[0] == OK
    assert s.get("upsilon") == pytest.approx(float(cf.upsilon(0.5, 10.0, 2.0, 0.0, V_O)), rel=1e-8)
    s.close()


def test_bad_parameter_log_names_parameter_value_and_range_on_the_command_line(fmu, fmi):
    res = subprocess.run(
        [str(BIN / "fmpy"), "simulate", str(fmu), "--start-values", "upsilon_0", "25"],
        capture_output=True,
        text=True,
    )
    text = res.stdout + res.stderr
    assert res.returncode != 0
    assert "upsilon_0 = 25.0 is outside the valid range (0, 19.4)" in text
    assert f"fmi{fmi}ExitInitializationMode failed with status 3 (error)" in text


@pytest.mark.parametrize("name, value", oracles.BAD_INPUTS)
@pytest.mark.parametrize("dynamics", [1, 3])
def test_bad_input_during_a_step_is_refused_and_state_kept(fmu_dir, name, value, dynamics):
    s = _flying(fmu_dir, dynamics, 10)
    before = s.outputs() + [s.get(name)]
    assert status_of(s.set, name, value) == ERROR
    assert f"input refused, keeping {name} = " in s.errors()[-1]
    assert s.outputs() + [s.get(name)] == before  # nothing moved, the input kept its value
    # and the flight goes on from the last valid point as if nothing had been sent
    ref = _flying(fmu_dir, dynamics, 20)
    for _ in range(10):
        assert s.step(0.1)[0] == OK
    assert s.outputs() == ref.outputs()
    s.close()
    ref.close()


def test_both_inputs_set_in_one_call_take_effect_together(fmu_dir, fmi):
    """fmi2SetReal / fmi3SetFloat64 of eta and Lambda at once: the flight restarts once with
    both, and the tail is the closed form from that point with the new inputs (dynamics 1);
    with one of them refused, the other still takes effect."""
    s = _flying(fmu_dir, 1, 10)
    t_k, v_k = s.t, s.get("upsilon")
    vrs = [s.vr["Lambda"], s.vr["eta"]]
    setter = s.fmu.setFloat64 if fmi == 3 else s.fmu.setReal
    assert status_of(setter, vrs, [4.5, 0.9]) == OK
    assert (s.get("Lambda"), s.get("eta")) == (4.5, 0.9)
    for _ in range(10):
        assert s.step(0.1)[0] == OK
    assert s.get("upsilon") == pytest.approx(
        float(cf.upsilon(s.t - t_k, v_k, 4.5, 0.9, V_O)), rel=1e-8
    )
    assert status_of(setter, vrs, [-1.0, 0.2]) == ERROR
    assert "input refused, keeping Lambda = 4.5" in s.errors()[-1]
    assert (s.get("Lambda"), s.get("eta")) == (4.5, 0.2)
    s.close()


def _refused_calls(s, fmi):
    """Calls the FMU must refuse with an error, each changing nothing."""
    vr = s.vr
    calls = [
        lambda: s.fmu.doStep(s.t, -0.1),
        lambda: s.fmu.doStep(s.t, 0.0),
        lambda: s.fmu.doStep(s.t, math.nan),
        lambda: s.fmu.doStep(s.t, math.inf),
        lambda: s.set("upsilon_0", 3.0),
        lambda: s.set("dynamics", 2),
        lambda: s.set("upsilon", 1.0),
        lambda: s.set("V_H", 1.0),
    ]
    if fmi == 2:
        return calls + [
            lambda: s.fmu.setReal([vr["dynamics"]], [2.0]),
            lambda: s.fmu.getInteger([vr["upsilon"]]),
            lambda: s.fmu.getReal([999]),
            lambda: s.fmu.setInteger([999], [1]),
        ]
    return calls + [
        lambda: s.fmu.doStep(math.nan, 0.1),
        lambda: s.fmu.doStep(-math.inf, 0.1),
        lambda: s.fmu.setFloat64([vr["time"]], [3.0]),
        lambda: s.fmu.setFloat64([vr["dynamics"]], [2.0]),
        lambda: s.fmu.getInt64([vr["upsilon"]]),
        lambda: s.fmu.getFloat64([999]),
        lambda: s.fmu.getInt32([vr["event"]]),
    ]


def test_other_refused_calls_keep_the_state(fmu_dir, fmi):
    """Step sizes <= 0 or not finite, a fixed parameter after initialisation, an output, a
    calculated parameter, a wrong type, an unknown value reference (FMI 3.0: also the
    independent variable, a time that is not finite): an error, the reason logged, nothing
    moved; the flight then goes on as if they had not been sent."""
    s = _flying(fmu_dir, 1, 5)
    ref = _flying(fmu_dir, 1, 10)
    before = s.outputs()
    for i, call in enumerate(_refused_calls(s, fmi)):
        n = len(s.errors())
        assert status_of(call) == ERROR, i
        assert len(s.errors()) == n + 1, i  # and says why
        assert s.outputs() == before, i
    for _ in range(5):
        assert s.step(0.1)[0] == OK
    assert s.outputs() == ref.outputs()
    s.close()
    ref.close()


def test_a_step_beyond_the_work_budget_is_an_error_and_keeps_the_state(fmu_dir):
    """Found by the reliability fuzzing: a point-mass flight at 25 g of thrust and low speed
    loops (theta grows without bound) while its mass burns away; a step of 466 tau would need
    millions of integrator steps. The FMU refuses it after its budget (100 000 steps, seconds
    here) with an error, the reason logged, the state as before; shorter steps go on."""
    import time

    s = Instance(
        fmu_dir,
        dynamics=3,
        upsilon_0=2.333127346749295,
        upsilon_o=9.998875595648773,
        i_sp=495.14631619900416,
        Lambda=0.3,
        mu_0=0.004,
    )
    assert s.exit() == OK
    s.step(6.0)
    s.set("eta", 25.082670906619448)
    s.set("Lambda", 2.7104104847856427)
    s.step(0.5)
    names = ["upsilon", "theta", "mu", "Delta", "mass_ratio", "tau"]
    before = s.values(names)
    t0 = time.perf_counter()
    assert s.step(466.0)[0] == ERROR
    assert time.perf_counter() - t0 < 60.0
    assert any("integrator steps" in m and "shorter steps" in m for m in s.errors())
    assert s.values(names) == before
    assert s.step(0.1)[0] == OK  # the instance goes on from where it was
    assert s.get("tau") == 6.6
    s.close()


def test_fmu_state_bad_blob_is_refused_and_state_kept(fmu_dir, fmi):
    s = _flying(fmu_dir, 3, 5)
    before = s.outputs()
    call = "fmi3SetFMUState" if fmi == 3 else "fmi2SetFMUstate"
    for blob in (b"not json", b"[1, 2]", b'{"dynamics": 1}'):
        state = s.deserialize(blob)
        assert status_of(s.set_state, state) == ERROR, blob
        assert f"{call} refused, state kept" in s.errors()[-1]
        assert s.outputs() == before
        s.free_state(state)
    assert s.step(0.1)[0] == OK
    s.close()


def test_non_finite_start_time_is_refused(fmu_dir, fmi):
    from fmpy.fmi1 import FMICallException

    if fmi == 3:
        with pytest.raises(FMICallException) as e:
            Instance(fmu_dir, start_time=math.nan)
        assert e.value.status == ERROR and e.value.function == "fmi3EnterInitializationMode"
        return
    s = Instance(fmu_dir, init=False)
    assert status_of(s.fmu.setupExperiment, None, math.nan) == ERROR
    assert "start time = nan is not a finite number" in s.errors()[-1]
    s.fmu.setupExperiment(startTime=2.0)
    s.fmu.enterInitializationMode()
    s.t = 2.0
    assert s.exit() == OK and s.step(0.5)[0] == OK and s.get("tau") == 0.5
    s.close()


def test_calls_outside_their_fmi_state_are_refused(fmu_dir, fmi):
    """The FMI states of tavfmi.states: a second fmi2ExitInitializationMode, an
    EnterInitializationMode while stepping, a doStep before initialisation: an error naming the
    call (and the state), the instance going on as before."""
    s = Instance(fmu_dir)
    assert s.step(0.1)[0] == ERROR
    assert s.errors()[-1] == "doStep before initialisation"
    assert s.exit() == OK
    assert s.exit() == ERROR
    assert s.errors()[-1].startswith(
        f"fmi{fmi}ExitInitializationMode is not allowed in the FMU "
        f"state {'StepComplete' if fmi == 2 else 'StepMode'}"
    )
    enter = s.fmu.enterInitializationMode
    assert (status_of(enter) if fmi == 2 else status_of(enter, startTime=0.0)) == ERROR
    assert "EnterInitializationMode is not allowed" in s.errors()[-1]
    assert s.step(0.1)[0] == OK
    assert s.get("upsilon") == pytest.approx(float(cf.upsilon(0.1, 10.0, 2.0, 0.0, V_O)), rel=1e-8)
    s.close()


# --- FMI 2.0 only ---------------------------------------------------------------------------------


def test_fmi2_model_description_contract(tav_fmu):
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
        "output": [
            "upsilon",
            "theta",
            "mu",
            "Delta",
            "mass_ratio",
            "load_factor",
            "V",
            "h",
            "D",
            "q",
            "Mach",
        ],
        "parameter": [
            "dynamics",
            "upsilon_0",
            "theta_0",
            "mu_0",
            "upsilon_o",
            "i_sp",
            "g_ratio",
            "rtol",
            "planet",
            "ballistic_coefficient",
        ],
    }
    for causality, names_ in contract.items():
        for n in names_:
            assert svs[n].get("causality") == causality, n
    expected_units = {
        "theta": "rad",
        "V": "m/s",
        "h": "m",
        "D": "m",
        "q": "Pa",
        "ballistic_coefficient": "kg/m2",
        "upsilon": "1",
    }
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


def test_fmi2_status_inquiries(tav_fmu, tmp_path_factory):
    """What fmpy, fmusim and fmuCheck ask after fmi2DoStep: fmi2LastSuccessfulTime is the start
    time after fmi2SetupExperiment, t + h after an OK step and, after the fmi2Discard at a stop,
    the event time, bit-identical to the event_time output; fmi2Terminated turns true there. A
    state taken before the stop gives both back; so does its serialised form once restored,
    from its stop (the stop's time) or before it (not known: fmi2Discard, logged)."""
    from fmpy.fmi2 import fmi2LastSuccessfulTime, fmi2Terminated

    s = Instance(
        extracted(tav_fmu, tmp_path_factory, "tav2_status"),
        start_time=2.0,
        **oracles.TERMINAL_EVENTS["orbit"],
    )
    f = s.fmu
    assert s.exit() == OK
    assert f.getRealStatus(fmi2LastSuccessfulTime) == 2.0
    h, state = 0.5, None
    while True:
        if state is None and s.t >= 10.0:
            state, t_state = f.getFMUstate(), s.t
            blob = f.serializeFMUstate(state)
        t = s.t
        status, _ = s.step(h)
        if status == DISCARD:  # the orbit
            break
        assert status == OK
        assert f.getRealStatus(fmi2LastSuccessfulTime) == s.t
        assert f.getBooleanStatus(fmi2Terminated) is False
    event_time = s.get("event_time")
    t_orbit = 2.0 + oracles.expected_event("orbit")[0]["event_time"]
    assert event_time == pytest.approx(t_orbit, rel=1e-9) and t < event_time <= t + h
    assert f.getRealStatus(fmi2LastSuccessfulTime) == event_time
    assert f.getBooleanStatus(fmi2Terminated) is True
    stopped = f.serializeFMUstate(f.getFMUstate())
    f.setFMUstate(state)
    assert f.getRealStatus(fmi2LastSuccessfulTime) == t_state
    assert f.getBooleanStatus(fmi2Terminated) is False
    f.setFMUstate(f.deSerializeFMUstate(stopped))
    assert f.getRealStatus(fmi2LastSuccessfulTime) == event_time
    assert f.getBooleanStatus(fmi2Terminated) is True
    f.setFMUstate(f.deSerializeFMUstate(blob))
    f.setDebugLogging(True, [])
    assert status_of(f.getRealStatus, fmi2LastSuccessfulTime) == DISCARD
    assert any("fmi2LastSuccessfulTime): not known" in m for m in s.messages())
    f.doStep(t_state, h)  # the next step makes it known again
    assert f.getRealStatus(fmi2LastSuccessfulTime) == t_state + h
    s.close()
