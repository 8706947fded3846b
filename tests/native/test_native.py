"""The native TAV.fmu (build/native/TAV.fmu, FMI 2.0; build/native/fmi3/TAV.fmu, FMI 3.0) in
Co-Simulation through fmpy: the build, the interface contract against the variable table and the
pythonfmu FMUs, every oracle case of fmu_oracles.py (closed forms, quadrature, scipy) and the
agreement with the pythonfmu FMUs on each, events, refusals with the same messages, FMU state,
instances, and a binary compiled by fmpy from the FMU's own sources.

Tolerances: the native FMU runs the same DOP853 as the Python runtime, operation for operation
(its kernels generated with the Python's from one description), so it agrees with the pythonfmu
FMU bit for bit (asserted; the issue asks 1e-12); against the closed forms
the integrator at rtol 1e-12 is good to ~1e-12 over whole trajectories, so 1e-9 leaves three
orders of magnitude while a wrong equation, time or input shows at >= 1e-4.
"""

import math
import re
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import numpy as np
import pytest

import fmu_oracles as oracles
from fmu_src import interface
from native_helpers import DISCARD, ERROR, OK, WARNING, Instance, assert_tables_close, status_of
from tavmodel import closed_forms as cf
from tavmodel import codes, planets

ROOT = Path(__file__).resolve().parents[2]
BIN = Path(sys.executable).parent

OUTPUTS = [v.name for v in interface.VARIABLES if v.causality == "output"]
# native against pythonfmu, every column of every oracle case: exactly equal, because the C does
# the Python runtime's operations in its order and calls the same libm (the issue asks 1e-12)
AGREE = 0.0
CLOSED = 1e-9  # native against the closed forms


def _md(fmu):
    with zipfile.ZipFile(fmu) as z:
        return ET.fromstring(z.read("modelDescription.xml")), z.namelist()


# --- the build ----------------------------------------------------------------------------------


def test_binary_needs_only_libc_and_libm(native, native_dir, fmi):
    root, names = _md(native)
    folder = "linux64" if fmi == 2 else "x86_64-linux"
    lib = native_dir / "binaries" / folder / "TAV.so"
    assert lib.exists() and not any(n.startswith("resources/") for n in names)
    out = subprocess.run(["readelf", "-d", str(lib)], capture_output=True, text=True, check=True)
    needed = set(re.findall(r"\(NEEDED\)\s+Shared library: \[([^\]]+)\]", out.stdout))
    assert needed and needed <= {"libm.so.6", "libc.so.6"}, needed
    # only the FMI functions are exported (two FMUs in one process share no symbol)
    syms = subprocess.run(
        ["nm", "-D", "--defined-only", str(lib)], capture_output=True, text=True, check=True
    ).stdout.split()
    exported = {s for s in syms if re.match(r"^[A-Za-z_]\w+$", s) and s not in "TtDdBbRrWwVv"}
    assert exported and all(s.startswith(f"fmi{fmi}") for s in exported), sorted(exported)[:5]
    # the sources the XML (FMI 2.0) or buildDescription.xml (FMI 3.0) lists are in sources/
    if fmi == 2:
        files = [f.get("name") for f in root.find("CoSimulation").findall("SourceFiles/File")]
        assert files == [
            f.get("name") for f in root.find("ModelExchange").findall("SourceFiles/File")
        ]
    else:
        with zipfile.ZipFile(native) as z:
            bd = ET.fromstring(z.read("sources/buildDescription.xml"))
        files = [f.get("name") for f in bd.iter("SourceFile")]
    assert files and all(f"sources/{f}" in names for f in files)
    for h in (f"fmi{fmi}Functions.h", f"fmi{fmi}FunctionTypes.h"):
        assert f"sources/{h}" in names  # the official headers, copied from fmpy's c-code


def test_fmi_headers_are_fmpy_s_official_copies(native_dir, fmi):
    import fmpy

    official = Path(fmpy.__file__).parent / "c-code"
    for h in official.glob(f"fmi{fmi}*.h"):
        assert (native_dir / "sources" / h.name).read_bytes() == h.read_bytes(), h.name


def test_fmpy_validate_reports_no_problems(native):
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(native)) == []
    out = subprocess.run(
        [str(BIN / "fmpy"), "validate", str(native)], capture_output=True, text=True
    )
    assert out.returncode == 0 and "No problems found" in out.stdout, out.stdout + out.stderr


def _variables(root):
    """{name: (vr, tag, causality, variability, description, {attribute: value})}"""
    out = {}
    for sv in root.find("ModelVariables"):
        typed = sv[0] if sv.tag == "ScalarVariable" else sv
        attrs = {
            k: v
            for k, v in typed.attrib.items()
            if k in ("unit", "min", "max", "start", "declaredType")
        }
        out[sv.get("name")] = (
            int(sv.get("valueReference")),
            typed.tag,
            sv.get("causality"),
            sv.get("variability"),
            sv.get("description"),
            attrs,
        )
    return out


def _num(s):
    return None if s is None else float(s)


def test_interface_is_the_pythonfmu_fmu_s_and_the_table_s(native, python_fmu, fmi):
    root, _ = _md(native)
    ref, _ = _md(python_fmu)
    nat, py = _variables(root), _variables(ref)
    # the table's variables, same value references, types, causalities, variabilities,
    # descriptions, units, ranges and start values as the pythonfmu FMU of the same FMI version
    for vr, v in enumerate(interface.VARIABLES):
        a, b = nat[v.name], py[v.name]
        assert a[:5] == b[:5] and a[0] == vr, v.name
        for key in ("unit", "declaredType"):
            assert a[5].get(key) == b[5].get(key), (v.name, key)
        for key in ("min", "max", "start"):
            assert _num(a[5].get(key)) == _num(b[5].get(key)), (v.name, key)
            bound = getattr(v, key if key != "start" else "start")
            assert _num(a[5].get(key)) == (None if bound is None else float(bound)), (v.name, key)
    if fmi == 3:
        # after the table (37 since rotation and atmosphere joined it, 35 before)
        assert (
            nat["time"][:4]
            == py["time"][:4]
            == (len(interface.VARIABLES), "Float64", "independent", "continuous")
        )
        types = lambda r: ET.tostring(r.find("TypeDefinitions"))  # noqa: E731
        assert types(root) == types(ref) or [
            (t.get("name"), [(i.get("name"), i.get("value")) for i in t])
            for t in root.find("TypeDefinitions")
        ] == [
            (t.get("name"), [(i.get("name"), i.get("value")) for i in t])
            for t in ref.find("TypeDefinitions")
        ]
    units = {
        u.get("name"): {k: int(e) for k, e in u.find("BaseUnit").attrib.items()}
        for u in root.find("UnitDefinitions")
    }
    assert units == interface.UNITS
    exp = root.find("DefaultExperiment")
    assert {k: float(exp.get(k)) for k in interface.DEFAULT_EXPERIMENT} == {
        k: float(v) for k, v in interface.DEFAULT_EXPERIMENT.items()
    }
    # both interfaces, one identifier, no Python needed
    for kind in ("CoSimulation", "ModelExchange"):
        el = root.find(kind)
        assert el is not None and el.get("modelIdentifier") == "TAV", kind
        assert el.get("needsExecutionTool") in (None, "false"), kind
        caps = (
            ("canGetAndSetFMUstate", "canSerializeFMUstate")
            if fmi == 2
            else ("canGetAndSetFMUState", "canSerializeFMUState")
        )
        assert all(el.get(c) == "true" for c in caps), kind
    assert root.find("CoSimulation").get("canHandleVariableCommunicationStepSize") == "true"


def test_model_exchange_variables_states_derivatives_indicators(native, fmi):
    root, _ = _md(native)
    nat = _variables(root)
    svs = list(root.find("ModelVariables"))
    index = {sv.get("name"): i for i, sv in enumerate(svs, start=1)}
    by_vr = {int(sv.get("valueReference")): sv.get("name") for sv in svs}
    states = ["x_upsilon", "x_theta", "x_ln_mu", "x_Delta", "x_ln_mass_ratio", "x_psi", "x_phi"]
    first = len(interface.VARIABLES) + 1  # after the table (and FMI 3.0's time)
    assert [nat[s][0] for s in states] == list(range(first, first + 7))
    for s in states:
        typed = svs[index[s] - 1]
        typed = typed[0] if fmi == 2 else typed
        assert nat[s][2:4] == ("local", "continuous") and float(typed.get("nominal")) == 1.0
    structure = root.find("ModelStructure")
    if fmi == 2:
        assert root.get("numberOfEventIndicators") == "5"
        ders = [svs[int(u.get("index")) - 1] for u in structure.find("Derivatives")]
        assert [svs[int(d[0].get("derivative")) - 1].get("name") for d in ders] == states
        initial = [
            svs[int(u.get("index")) - 1].get("name") for u in structure.find("InitialUnknowns")
        ]
    else:
        ders = [
            svs[[int(v.get("valueReference")) for v in svs].index(int(u.get("valueReference")))]
            for u in structure.findall("ContinuousStateDerivative")
        ]
        assert [by_vr[int(d.get("derivative"))] for d in ders] == states
        assert [
            by_vr[int(u.get("valueReference"))] for u in structure.findall("EventIndicator")
        ] == ["z_orbit", "z_rest", "z_ground", "z_vertical", "z_off_track"]
        initial = [by_vr[int(u.get("valueReference"))] for u in structure.findall("InitialUnknown")]
    assert [d.get("name") for d in ders] == [f"der({s})" for s in states]
    assert set(states) | {f"der({s})" for s in states} <= set(initial)
    assert {v.name for v in interface.VARIABLES if v.causality == "output"} <= set(initial)


# --- every oracle case, against its oracle and against the pythonfmu FMU -------------------------


class Twin:
    """`sim` for fmu_oracles: runs the native FMU (whose result the oracle checks) and the
    pythonfmu FMU of the same FMI version with the same arguments, and holds both."""

    def __init__(self, native, python_fmu):
        self.native, self.python = native, python_fmu
        self.runs = []
        # FMI 3.0: with early return fmpy stamps the last row at lastSuccessfulTime
        self.fmi3 = "fmi3" in str(native)

    def __call__(self, stop, dt=0.1, inputs=None, **start):
        kw = dict(early_return=True) if self.fmi3 else {}
        a, log_a = oracles.simulate(self.native, stop, dt, inputs, **kw, **start)
        b, log_b = oracles.simulate(self.python, stop, dt, inputs, **kw, **start)
        self.runs.append((a, b, log_a, log_b))
        return a, log_a

    def agree(self):
        """Every column of every row to AGREE, the time of the last row (the event time at a
        stop) included; the same messages (the theta note among them), but for the pythonfmu
        FMU's note of the libpython it loaded."""
        assert self.runs
        worst = 0.0
        for a, b, log_a, log_b in self.runs:
            worst = max(worst, assert_tables_close(b, a, AGREE))
            if (a["event"] != 0).any():
                assert a["time"][-1] == a["event_time"][-1] == b["time"][-1]
            assert [m for _, m in log_a] == [m for _, m in log_b if not m.startswith("libpython: ")]
        return worst


@pytest.mark.parametrize("v0, Lambda, eta", oracles.DYNAMICS1_CASES, ids=oracles.DYNAMICS1_IDS)
def test_dynamics1_against_closed_forms_and_pythonfmu(native, python_fmu, v0, Lambda, eta):
    twin = Twin(native, python_fmu)
    res, _, end = oracles.dynamics1(twin, v0, Lambda, eta)
    twin.agree()
    flying = (res["event"] == 0) & (res["time"] > 0)
    t = res["time"][flying]
    for name, exact in (
        ("upsilon", cf.upsilon(t, v0, Lambda, eta, oracles.V_O)),
        ("Delta", cf.distance(t, v0, Lambda, eta, oracles.V_O)),
    ):
        assert np.max(np.abs(res[name][flying] - exact) / exact) < CLOSED, name
    if np.isfinite(end):
        assert res["event_time"][-1] == pytest.approx(end, rel=CLOSED, abs=0)


def test_boost_cut_off_to_glide_against_closed_forms_and_pythonfmu(native, python_fmu):
    twin = Twin(native, python_fmu)
    oracles.boost_cut_off_to_glide(twin)
    twin.agree()


@pytest.mark.parametrize("v0, Lambda, eta", oracles.DYNAMICS2_CASES)
def test_dynamics2_against_quadrature_and_pythonfmu(native, python_fmu, v0, Lambda, eta):
    twin = Twin(native, python_fmu)
    oracles.dynamics2(twin, v0, Lambda, eta)
    twin.agree()


def test_dynamics3_against_scipy_and_pythonfmu(native, python_fmu):
    twin = Twin(native, python_fmu)
    oracles.dynamics3(twin)
    oracles.dynamics3_on_the_glide(twin)
    twin.agree()


@pytest.mark.parametrize("index", [1, 2, 3, 4])
@pytest.mark.parametrize("dynamics", [1, 3])
def test_planet_mode_scales_and_pythonfmu(native, python_fmu, index, dynamics):
    twin = Twin(native, python_fmu)
    oracles.planet_scales(twin, index, dynamics, start_time=100.0 if index == 2 else 0.0)
    twin.agree()


def test_terminal_events_agree_with_pythonfmu(native, python_fmu):
    """The three stops through simulate_fmu: the same rows as the pythonfmu FMU, the exact
    values at the stop (closed form, quadrature, atmosphere), the last row at the event time."""
    twin = Twin(native, python_fmu)
    for name, start in oracles.TERMINAL_EVENTS.items():
        res, log = twin(2000.0 if name == "ground" else 60.0, 1.0, **start)
        expected, rel = oracles.expected_event(name)
        last = res[-1]
        assert last["event"] == oracles.EVENT_CODES[name]
        for out, value in expected.items():
            assert last[out] == pytest.approx(value, rel=CLOSED, abs=0), (name, out)
        assert res["time"][-1] == last["event_time"]  # fmi2LastSuccessfulTime / early return
    twin.agree()


# --- inputs changed at every communication point (the cases of test_changing_inputs.py) --------

ENTRY = dict(upsilon_0=15.0, Lambda=2.0, eta=0.05, theta_0=-0.05, mu_0=1e-3)  # a phugoid
CHANGING = {  # id: (start values, span)
    "cruise-1": (dict(upsilon_0=5.0, Lambda=5.0, eta=0.2, dynamics=1), 20.0),
    "cruise-2": (dict(upsilon_0=5.0, Lambda=5.0, eta=0.2, dynamics=2), 20.0),
    "entry-3": (dict(ENTRY, dynamics=3), 20.0),
    "orbit-1": (dict(upsilon_0=15.0, Lambda=4.0, eta=0.5, dynamics=1), 40.0),
    "orbit-3": (dict(ENTRY, eta=0.3, dynamics=3), 40.0),
    "rest-1": (dict(upsilon_0=3.0, Lambda=2.0, eta=0.0, dynamics=1), 40.0),
    # seconds: a Mars glide to the ground under a swinging L/D
    "ground-mars": (dict(planet=2, dynamics=1, V_0=800.0, Lambda=2.0, eta=0.0), 400.0),
}


@pytest.mark.parametrize("h", [0.01, 0.1])
@pytest.mark.parametrize("case", list(CHANGING))
def test_inputs_changed_at_every_step_agree_with_pythonfmu(native, python_fmu, case, h):
    """eta and Lambda set to new values at every communication point (the integrator restarts
    each time, lands on the next point, derives at its first step): the same rows, bit for
    bit, the stop and its time included."""
    import piecewise_refs as ref

    start, span = CHANGING[case]
    if "planet" in start:
        h *= 7.0  # s: 0.07 and 0.7 s on a glide of ~270 s
    n = int(round(span / h))
    inputs = ref.schedule(
        n, h, start["Lambda"], start["eta"], swing=0.3 if "planet" in start else 0.1
    )
    table = np.zeros(n + 1, dtype=[("time", float), ("Lambda", float), ("eta", float)])
    table["time"] = np.arange(n + 1) * h
    table["Lambda"][:n], table["eta"][:n] = zip(*inputs)
    table["Lambda"][n], table["eta"][n] = inputs[-1]
    twin = Twin(native, python_fmu)
    res, _ = twin(n * h, h, table, **start)
    twin.agree()
    assert len(res) > 50
    if case.split("-")[0] in ("orbit", "rest", "ground"):
        assert res["event"][-1] == oracles.EVENT_CODES[case.split("-")[0]]
    else:
        assert (res["event"] == 0).all()
    # a new Lambda at every communication point the flight reached
    assert all(a[0] != b[0] for a, b in zip(inputs[: len(res)], inputs[1 : len(res)]))


# --- events, status by status ------------------------------------------------------------------


@pytest.mark.parametrize("name", list(oracles.TERMINAL_EVENTS))
def test_a_stop_ends_the_step_at_the_exact_event_time(native_dir, fmi, name):
    from fmpy.fmi2 import fmi2LastSuccessfulTime, fmi2Terminated

    s = Instance(native_dir, early_return=True, **oracles.TERMINAL_EVENTS[name])
    assert s.exit() == OK
    for _ in range(100000):
        status, flags = s.step(1.0)
        if status != OK or (flags and flags[1]):
            break
    expected, rel = oracles.expected_event(name)
    event_time = s.get("event_time")
    assert event_time == pytest.approx(expected["event_time"], rel=CLOSED, abs=0)
    assert s.t <= event_time <= s.t + 1.0
    if fmi == 2:  # fmi2Discard, fmi2Terminated, the last successful time = the event time
        assert status == DISCARD
        assert s.fmu.getBooleanStatus(fmi2Terminated)
        assert s.fmu.getRealStatus(fmi2LastSuccessfulTime) == event_time
    else:  # fmi3OK with terminateSimulation, earlyReturn, lastSuccessfulTime = event_time
        event_handling, terminate, early, last = flags
        assert status == OK and terminate and early and not event_handling
        assert last == event_time
    assert s.get("event") == oracles.EVENT_CODES[name]
    for out, value in expected.items():
        assert s.get(out) == pytest.approx(value, rel=CLOSED, abs=0), out
    assert any(name in m and "the flight stopped" in m for m in s.messages())
    oracles.steps_after_the_stop(s, name)  # Discard, nothing moved, logged once
    s.close()


@pytest.fixture(params=["native", "pythonfmu"])
def either_dir(request, native_dir, python_dir):
    """The contract tests below hold for both FMUs (the native one and build/TAV.fmu)."""
    return native_dir if request.param == "native" else python_dir


def test_theta_note_is_logged_as_a_warning_but_the_step_is_ok(either_dir):
    """Contract: beyond 0.2 rad (equilibrium dynamics) the note is logged with
    logStatusWarning, once, and the step answers OK (strict importers stop at a Warning)."""
    s = Instance(either_dir, dynamics=1, upsilon_0=3.0, Lambda=4.0, eta=0.5)  # orbit at 49
    assert s.exit() == OK
    statuses = [s.step(0.5)[0] for _ in range(98)]  # theta passes 0.2 rad at tau ~ 48.9
    assert statuses == [OK] * 98 and s.get("event") == 0
    assert abs(s.get("theta")) > 0.2
    notes = [(st, c, m) for st, c, m in s.log if "small-angle" in m]
    assert len(notes) == 1 and notes[0][:2] == (WARNING, "logStatusWarning"), notes
    s.close()


def test_an_input_that_puts_the_glide_below_the_ground_stops_it_at_once(either_dir):
    """Less lift raises the equilibrium speed at the ground (V.8): an Earth glide flying below
    it stops at the input change, with the event time of that moment, logged as any stop, and
    the next step reports it as a stop, and the steps after it answer Discard (the pythonfmu FMU
    once left event_time at -1, logged nothing and answered that step with Error)."""
    s = Instance(either_dir, planet=1, dynamics=1, V_0=2000.0, Lambda=4.0)
    assert s.exit() == OK
    while s.get("h") > 3000.0:
        assert s.step(1.0)[0] == OK
    t = s.t
    # V.8 at the ground's mu for Lambda = 0.5: above the speed the glide has now
    assert s.get("V") < 2000.0 and s.get("h") > 0.0
    s.set("Lambda", 0.5)
    assert s.get("event") == oracles.EVENT_CODES["ground"]
    assert s.get("event_time") == t == s.get("tau") * planets.EARTH.t_H
    assert [m for m in s.messages() if "the flight stopped" in m] == [
        f"ground: the flight stopped at t = {t!r} (tau = {s.get('tau')!r}), upsilon = "
        f"{s.get('upsilon')!r}, mu = {s.get('mu')!r}; the outputs hold this point; the FMU asks "
        f"to terminate"
    ]
    # the next step reports the stop as a step that reached it would, and moves nothing
    held = s.values(OUTPUTS)
    n_log = len(s.log)
    status, flags = s.step(1.0)
    if s.fmi3:  # OK with terminateSimulation; lastSuccessfulTime = the event time
        assert status == OK and flags[1] and flags[3] == t
    else:  # fmi2Discard, fmi2Terminated, fmi2LastSuccessfulTime = the event time
        from fmpy.fmi2 import fmi2LastSuccessfulTime, fmi2Terminated

        assert status == DISCARD and s.fmu.getBooleanStatus(fmi2Terminated)
        assert s.fmu.getRealStatus(fmi2LastSuccessfulTime) == t
    assert s.values(OUTPUTS) == held and not s.messages(ERROR)[n_log:]
    oracles.steps_after_the_stop(s, "ground")
    s.close()


def test_a_step_past_the_least_mass_ratio_is_refused_and_the_state_kept(either_dir):
    """Planet mode: an engine of I_sp 1 ms at eta = 1 burns ln(m/m0) down by 1000 per second
    (d ln m/dt = -eta (g/g0)/I_sp); e^-709 later the ground's mu-ratio mu_ground m0/m
    overflowed (the pythonfmu FMU: 'doStep ... failed: OverflowError', its solver left a step
    ahead, so that the same step then went through with m/m0 ~ 1e-308). Now the step whose end
    has m/m0 < e^-700 is refused with Error and the reason, the state kept: the same step is
    refused again, every output is as before, and a step ending short of the limit goes on,
    with m/m0 as IV.8 integrates it. (Dynamics 1: in 2, V.11's theta at such an I_sp is
    beyond the vertical, and the glide comes to rest first; in 3, mu = p/(g m/(C_D S)) grows as
    m burns, and the drag brings it to rest.)"""
    s = Instance(either_dir, planet=1, dynamics=1, V_0=2000.0, Lambda=4.0, eta=1.0, I_sp=1e-3)
    assert s.exit() == OK
    t_H = planets.EARTH.t_H
    dlnm = -planets.EARTH.g / planets.G0 / 1e-3 * t_H  # d ln m/dt = -eta (g/g0)/I_sp, per tau
    h = 0.05
    for _ in range(40):
        status, _ = s.step(h)
        if status != OK:
            break
    assert status == ERROR
    t_limit = -700.0 / dlnm * t_H  # where m/m0 = e^-700
    assert s.t <= t_limit < s.t + h  # not earlier: the step that passes it, not one before
    message = s.messages(ERROR)[-1]
    assert (
        message.startswith(
            f"integration failed, state kept at t = {s.t!r}: the mass ratio m/m0 = exp("
        )
        and "below exp(-700.0)" in message
    ), message
    held = s.values(OUTPUTS)
    assert all(math.isfinite(x) for x in held)
    assert math.log(s.get("mass_ratio")) == pytest.approx(dlnm * s.get("tau"), rel=1e-12)
    assert s.step(h)[0] == ERROR and s.messages(ERROR)[-1] == message
    assert s.values(OUTPUTS) == held
    short = 0.5 * (t_limit - s.t)
    assert s.step(short)[0] == OK
    assert math.log(s.get("mass_ratio")) == pytest.approx(dlnm * s.get("tau"), rel=1e-12)
    assert -700.0 < math.log(s.get("mass_ratio")) and s.get("tau") * t_H == pytest.approx(s.t)
    s.close()


# --- refusals: the pythonfmu FMU's statuses and messages ----------------------------------------


def _errors_after(fmu_dir, pre, call):
    s = Instance(fmu_dir, **pre)
    n = len(s.log)
    status = call(s)
    msgs = [m for st, _, m in s.log[n:] if st == ERROR]
    s.close()
    return status, msgs


BAD_CALLS = [  # (id, parameters set in initialisation mode, the call)
    *[
        (
            f"param-{n}={v}",
            {"dynamics": 3} if n in oracles.NEEDS_DYNAMICS_3 else {},
            (lambda n, v: lambda s: (s.set(n, v), s.exit())[1])(n, v),
        )
        for n, v in oracles.BAD_PARAMETERS
        if n not in ("Lambda", "eta")
    ],
    *[
        (
            f"planet-{i}",
            {},
            (lambda p: lambda s: ([s.set(k, v) for k, v in p.items()], s.exit())[1])(p),
        )
        for i, p in enumerate(oracles.BAD_PLANET_PARAMETERS)
    ],
    *[
        (f"input-{n}={v}", {}, (lambda n, v: lambda s: status_of(lambda: s.set(n, v)))(n, v))
        for n, v in oracles.BAD_INPUTS
    ],
    ("step-negative", {}, lambda s: (s.exit(), s.step(-0.1)[0])[1]),
    ("step-nan", {}, lambda s: (s.exit(), s.step(math.nan)[0])[1]),
    ("step-inf", {}, lambda s: (s.exit(), s.step(math.inf)[0])[1]),
    ("point-overflow", {}, lambda s: (s.exit(), setattr(s, "t", 1.7e308), s.step(1.7e308)[0])[2]),
    ("set-output", {}, lambda s: status_of(lambda: s.set("upsilon", 1.0))),
    ("set-calculated", {}, lambda s: status_of(lambda: s.set("V_H", 1.0))),
    (
        "set-parameter-after-init",
        {},
        lambda s: (s.exit(), status_of(lambda: s.set("upsilon_0", 4.0)))[1],
    ),
    (
        "set-integer-after-init",
        {},
        lambda s: (s.exit(), status_of(lambda: s.set("dynamics", 2)))[1],
    ),
]


@pytest.mark.parametrize("case", BAD_CALLS, ids=[c[0] for c in BAD_CALLS])
def test_refusals_answer_error_with_the_pythonfmu_fmu_s_message(native_dir, python_dir, fmi, case):
    _, pre, call = case
    st_n, msgs_n = _errors_after(native_dir, pre, call)
    st_p, msgs_p = _errors_after(python_dir, pre, call)
    assert st_n == st_p == ERROR
    assert msgs_n and msgs_n == msgs_p, (msgs_n, msgs_p)


#: the level-4 settings: refused alike by both FMUs (planet = 0 is the non-dimensional mode)
LEVEL_REFUSALS = [
    dict(planet=1, dynamics=3, rotation=1),
    dict(planet=1, dynamics=2, atmosphere=1),
    dict(planet=0, dynamics=1, rotation=2),
    dict(planet=1, dynamics=3, rotation=3),
    dict(planet=1, dynamics=1, atmosphere=2),
]


@pytest.mark.parametrize("params", LEVEL_REFUSALS, ids=str)
def test_level4_settings_at_dynamics_1_to_3_are_refused_with_the_pythonfmu_message(
    native_dir, python_dir, params
):
    msgs = []
    for fmu_dir in (native_dir, python_dir):
        s = Instance(fmu_dir, **params)
        assert s.exit() == ERROR
        msgs.append(s.errors())
        s.close()
    name = "rotation" if "rotation" in params else "atmosphere"
    assert len(msgs[0]) == 1 and f"{name} = {params[name]} " in msgs[0][0], msgs
    assert msgs[0] == msgs[1]


@pytest.mark.parametrize("planet", [0, 1, 3])
def test_dynamics_4_is_flown_natively_where_the_pythonfmu_fmu_flies_it(
    native_dir, python_dir, planet
):
    """Both FMUs fly dynamics 4 in planet mode and refuse it at planet = 0 with one message
    (fmi2Error/fmi3Error at initialisation, naming dynamics, its value and the valid choices
    there); the refused instance survives (a reset flies the defaults). The flights themselves
    are compared in tests/native/test_native_level4.py."""
    params = dict(planet=planet, dynamics=4, V_0=5000.0, h_0=70000.0)
    msgs = []
    for fmu_dir in (native_dir, python_dir):
        s = Instance(fmu_dir, **params)
        status = s.exit()
        msgs.append(s.errors())
        if planet == 0:
            assert status == ERROR
            (msg,) = s.errors()
            assert msg == (
                "initialisation failed: dynamics = 4 needs a planet: levels 4 and 5 fly over a "
                "spherical planet, in planet mode only (planet = 1-4); the valid dynamics at "
                f"planet = 0 are {list(codes.DYNAMICS)}"
            ), msg
            assert s.step(1.0)[0] == ERROR and s.errors()[-1] == msg
            assert all(math.isfinite(x) for x in s.outputs())
            assert status_of(s.fmu.reset) == OK
        else:
            assert status == OK and s.errors() == []
            assert s.step(1.0)[0] == OK and s.get("V") < 5000.0 and s.get("h") != 70000.0
        s.close()
    assert msgs[0] == msgs[1]


@pytest.mark.parametrize("name, value", oracles.BAD_INPUTS)
def test_a_refused_input_keeps_the_state(native_dir, name, value):
    s = Instance(native_dir, dynamics=3, upsilon_0=8.0, eta=0.3, Lambda=3.0)
    s.exit()
    for _ in range(10):
        s.step(0.1)
    before = s.values(OUTPUTS + [name])
    assert status_of(lambda: s.set(name, value)) == ERROR
    assert s.values(OUTPUTS + [name]) == before
    ref = Instance(native_dir, dynamics=3, upsilon_0=8.0, eta=0.3, Lambda=3.0)
    ref.exit()
    for _ in range(20):
        ref.step(0.1)
    for _ in range(10):
        s.step(0.1)
    assert s.values(OUTPUTS) == ref.values(OUTPUTS)
    s.close()
    ref.close()


def test_calls_outside_their_fmi_state_are_refused_and_named(native_dir, fmi):
    s = Instance(native_dir, init=False)
    # in Instantiated, reading an output is not allowed by the FMI state machine
    assert status_of(lambda: s.get("upsilon")) == ERROR
    assert "is not allowed in the FMU state Instantiated" in s.messages(ERROR)[-1]
    s.close()
    s = Instance(native_dir)
    assert s.exit() == OK
    # a second ExitInitializationMode: not in InitializationMode any more
    assert s.exit() == ERROR
    assert re.search(r"fmi[23]ExitInitializationMode is not allowed in the FMU state", s.log[-1][2])
    assert s.step(0.1)[0] == OK  # the instance goes on
    s.close()


def test_unknown_and_wrong_type_value_references(native_dir, python_dir, fmi):
    for d in (native_dir, python_dir):
        s = Instance(d)
        s.exit()
        if fmi == 2:
            calls = [
                lambda: s.fmu.getReal([1000]),
                lambda: s.fmu.getReal([2]),
                lambda: s.fmu.setInteger([21], [1]),
            ]
        else:
            calls = [lambda: s.fmu.getFloat64([1000]), lambda: s.fmu.getInt64([21])]
        assert [status_of(c) for c in calls] == [ERROR] * len(calls)
        if fmi == 2:  # the FMI 2.0 wording is the pythonfmu binding's
            errs = s.messages(ERROR)
            if d == native_dir:
                nat = errs
            else:
                assert nat == errs
        else:
            assert any("1000" in m for m in s.messages(ERROR))
        s.close()


# --- FMU state ----------------------------------------------------------------------------------


def _run(s, first, last, changes):
    rows = []
    for i in range(first, last):
        for k, v in changes.get(str(i), {}).items():
            s.set(k, v)
        status, _ = s.step(oracles.STATE_STEPS[i])
        rows.append([status] + s.values(OUTPUTS))
    return rows


@pytest.mark.parametrize("case", list(oracles.STATE_CASES))
@pytest.mark.parametrize("dynamics", [1, 2, 3])
def test_fmu_state_replays_bit_identically(native_dir, fmi, dynamics, case):
    cfg = oracles.STATE_CASES[case]
    changes = dict(cfg["changes"])
    params = oracles.state_params(dynamics)
    k, n = oracles.STATE_K, len(oracles.STATE_STEPS)
    a = Instance(native_dir, **params)
    a.exit()
    _run(a, 0, k, {})
    if cfg.get("state_after_change"):
        for name, v in changes.pop(str(k)).items():
            a.set(name, v)
    at_k, t_k = a.values(OUTPUTS), a.t
    state = a.fmu.getFMUState() if fmi == 3 else a.fmu.getFMUstate()
    ser = a.fmu.serializeFMUState if fmi == 3 else a.fmu.serializeFMUstate
    deser = a.fmu.deserializeFMUState if fmi == 3 else a.fmu.deSerializeFMUstate
    set_state = a.fmu.setFMUState if fmi == 3 else a.fmu.setFMUstate
    blob = ser(state)
    reference = _run(a, k, n, changes)
    assert all(r[0] == OK for r in reference)
    assert reference[-1] != [OK] + at_k
    replays = {}
    for how in ("set", "deserialized", "fresh"):
        target = a
        if how == "set":
            set_state(state)
        elif how == "deserialized":
            set_state(deser(blob))
        else:
            target = Instance(native_dir, **params)
            target.exit()
            (target.fmu.setFMUState if fmi == 3 else target.fmu.setFMUstate)(
                (target.fmu.deserializeFMUState if fmi == 3 else target.fmu.deSerializeFMUstate)(
                    blob
                )
            )
        target.t = t_k
        assert target.values(OUTPUTS) == at_k, how
        replays[how] = _run(target, k, n, changes)
    for how, rows in replays.items():
        assert rows == reference, how
    a.close()


@pytest.mark.parametrize("how", ["truncated", "garbage", "flipped", "empty", "other-version"])
def test_a_corrupted_serialized_state_is_refused_and_changes_nothing(
    native_dir, fmi, how, native_fmu, native3_fmu
):
    s = Instance(native_dir, dynamics=2)
    s.exit()
    s.step(1.0)
    state = s.fmu.getFMUState() if fmi == 3 else s.fmu.getFMUstate()
    blob = bytes(s.fmu.serializeFMUState(state) if fmi == 3 else s.fmu.serializeFMUstate(state))
    if how == "truncated":
        bad = blob[: len(blob) // 2]
    elif how == "garbage":
        bad = b"\xff\xfe not a state"
    elif how == "flipped":
        bad = bytearray(blob)
        bad[len(bad) // 2] ^= 0x40
        bad = bytes(bad)
    elif how == "empty":
        bad = b""
    else:  # a state of the other FMI version's build (another token)
        other = _other_build_state(native_fmu if fmi == 3 else native3_fmu)
        bad = other
    before = s.values(OUTPUTS)
    deser = s.fmu.deserializeFMUState if fmi == 3 else s.fmu.deSerializeFMUstate
    assert status_of(lambda: deser(bad)) == ERROR
    assert "refused" in s.messages(ERROR)[-1]
    assert s.values(OUTPUTS) == before
    assert s.step(1.0)[0] == OK
    s.close()


def _other_build_state(fmu):
    """A serialized state of another build of the FMU."""
    import tempfile

    d = tempfile.mkdtemp(prefix="native_other_")
    with zipfile.ZipFile(fmu) as z:
        z.extractall(d)
    s = Instance(d, dynamics=2)
    s.exit()
    fmi3 = s.fmi3
    st = s.fmu.getFMUState() if fmi3 else s.fmu.getFMUstate()
    blob = bytes(s.fmu.serializeFMUState(st) if fmi3 else s.fmu.serializeFMUstate(st))
    s.close()
    shutil.rmtree(d, ignore_errors=True)
    return blob


def test_a_state_taken_before_a_stop_makes_the_flight_go_on(native_dir, fmi):
    from fmpy.fmi2 import fmi2Terminated

    s = Instance(native_dir, **oracles.TERMINAL_EVENTS["orbit"])
    s.exit()
    s.step(10.0)
    state = s.fmu.getFMUState() if fmi == 3 else s.fmu.getFMUstate()
    t = s.t
    status, flags = s.step(100.0)
    assert s.get("event") == 1
    (s.fmu.setFMUState if fmi == 3 else s.fmu.setFMUstate)(state)
    s.t = t
    assert s.get("event") == 0
    if fmi == 2:
        assert not s.fmu.getBooleanStatus(fmi2Terminated)
    assert s.step(1.0)[0] == OK
    s.close()


# --- instances ------------------------------------------------------------------------------

# the 100 instantiate/free cycles: tests/fmu/test_fmu_hosts.py (through fmpy, every build) and
# tests/fmu/test_reliability.py (the binary's own functions, RSS flat)


# --- the FMU compiled from its own sources by fmpy ---------------------------------------------


@pytest.mark.skipif(shutil.which("cmake") is None, reason="fmpy compiles with cmake, not found")
def test_a_binary_fmpy_compiles_from_the_sources_gives_the_same_results(native, fmi, tmp_path):
    src = tmp_path / "TAV.fmu"
    with zipfile.ZipFile(native) as zin, zipfile.ZipFile(src, "w") as zout:
        for item in zin.infolist():
            if not item.filename.startswith("binaries/"):  # a source-only FMU
                zout.writestr(item, zin.read(item.filename))
    if fmi == 2:  # the command line
        res = subprocess.run(
            [str(BIN / "fmpy"), "compile", str(src)], capture_output=True, text=True
        )
        assert res.returncode == 0, res.stdout[-2000:] + res.stderr[-2000:]
    else:  # the API
        from fmpy.build import build_platform_binary
        from fmpy.util import create_zip_archive

        d = tmp_path / "unzipped"
        with zipfile.ZipFile(src) as z:
            z.extractall(d)
        build_platform_binary(d)
        src.unlink()
        create_zip_archive(str(src), str(d))
    with zipfile.ZipFile(src) as z:
        assert any(n.startswith("binaries/") and n.endswith("TAV.so") for n in z.namelist())
    start = dict(dynamics=3, upsilon_0=9.0, theta_0=0.03, mu_0=0.01, Lambda=3.0, eta=0.3)
    a, _ = oracles.simulate(native, 20.0, 0.1, **start)
    b, _ = oracles.simulate(src, 20.0, 0.1, **start)
    for name in a.dtype.names:
        np.testing.assert_array_equal(a[name], b[name], err_msg=name)


def test_fmpy_cli_simulates_the_native_fmu(native, tmp_path):
    out = tmp_path / "out.csv"
    res = subprocess.run(
        [
            str(BIN / "fmpy"),
            "simulate",
            str(native),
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
            "30",
            "--output-interval",
            "0.1",
            "--output-file",
            str(out),
        ],
        capture_output=True,
        text=True,
    )
    assert res.returncode == 0, res.stderr
    data = np.genfromtxt(out, delimiter=",", names=True)
    ok = data["event"] == 0
    exact = cf.upsilon(data["time"][ok], 3.0, 4.0, 0.5, oracles.V_O)
    assert np.max(np.abs(data["upsilon"][ok] - exact) / exact) < CLOSED


def test_documentation_describes_the_native_fmu(native, fmi):
    with zipfile.ZipFile(native) as z:
        doc = z.read("documentation/index.html").decode()
    assert "Model Exchange" in doc and "libc and libm" in doc
    assert "pythonfmu" not in doc and "libpython" not in doc
    assert ("fmi2" not in doc) if fmi == 3 else ("fmi3" not in doc)
    # every variable of the FMU, the Model Exchange ones included, in the variables table
    names = re.findall(r"<tr><td>([^<]*)</td>", doc)
    root, _ = _md(native)
    assert names == [sv.get("name") for sv in root.find("ModelVariables")]
