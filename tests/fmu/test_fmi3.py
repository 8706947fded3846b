"""build/fmi3/TAV.fmu, the FMI 3.0 Co-Simulation FMU, through fmpy: what only FMI 3.0 has. The
promises both versions make are tested for both in test_fmu.py; here: the FMI 3.0 XML (units,
enumerations, ranges, the independent variable), early return and terminateSimulation at the
events, the independent variable `time` and the start time the status shim hands over, the
logging filter.

The FMU is built once per session by `tav build --fmi3` (conftest.py); the instances run in this
process (fmu_harness.Instance), as in test_fmu.py.
"""

import math
import re
import shutil
import xml.etree.ElementTree as ET
import zipfile

import pytest

import fmu_oracles as oracles
from fmu_harness import ERROR, OK, V_O, Instance, extracted, status_of
from fmu_src import interface
from tavmodel import closed_forms as cf
from tavmodel import planets


@pytest.fixture(scope="module")
def fmu3(tav3_fmu, tmp_path_factory):
    """A private copy of the session's FMI 3.0 TAV.fmu."""
    dest = tmp_path_factory.mktemp("tav3") / "TAV.fmu"
    shutil.copyfile(tav3_fmu, dest)
    return dest


@pytest.fixture(scope="module")
def fmu3_dir(fmu3, tmp_path_factory):
    return extracted(fmu3, tmp_path_factory, "tav3_dir")


def _md(fmu):
    with zipfile.ZipFile(fmu) as z:
        return (
            ET.fromstring(z.read("modelDescription.xml")),
            z.namelist(),
            z.read("documentation/index.html").decode(),
        )


# --- the model description ------------------------------------------------------------------


def test_model_description_is_fmi3_with_units_enumerations_and_ranges(fmu3):
    root, names, doc = _md(fmu3)
    assert root.get("fmiVersion") == "3.0"
    cs = root.find("CoSimulation")
    assert root.find("ModelExchange") is None and root.find("ScheduledExecution") is None
    for attr in (
        "canGetAndSetFMUState",
        "canSerializeFMUState",
        "canHandleVariableCommunicationStepSize",
        "mightReturnEarlyFromDoStep",
    ):
        assert cs.get(attr) == "true", attr
    assert cs.get("modelIdentifier") == "TAV"
    # the documented default: a glide inside the validity of the model (tests/fmu/test_importers.py)
    assert root.find("DefaultExperiment").get("stopTime") == "15.0"
    units = {
        u.get("name"): {k: int(v) for k, v in u.find("BaseUnit").attrib.items()}
        for u in root.find("UnitDefinitions")
    }
    assert units == interface.UNITS
    svs = list(root.find("ModelVariables"))
    # the table's variables in its order, so with the FMI 2.0 FMU's value references, then the
    # one independent variable FMI 3.0 asks for
    assert [sv.get("name") for sv in svs] == [v.name for v in interface.VARIABLES] + ["time"]
    assert [int(sv.get("valueReference")) for sv in svs] == list(range(len(svs)))
    assert svs[-1].tag == "Float64" and svs[-1].get("causality") == "independent"
    enum_types = {
        t.get("name"): {int(i.get("value")): i.get("name") for i in t}
        for t in root.find("TypeDefinitions")
        if t.tag == "EnumerationType"
    }
    expected_items = {
        "dynamics": {
            1: "equilibrium",
            2: "equilibrium_theta",
            3: "point_mass",
            4: "spherical",
            5: "spherical_3d",
        },
        "planet": {0: "nondimensional", **{i: p.name for i, p in planets.BY_INDEX.items()}},
        "event": dict(interface.EVENTS),
        "rotation": {0: "none", 1: "east", 2: "west"},
        "atmosphere": {0: "isothermal", 1: "standard"},
        "gravity": {0: "inverse_square", 1: "j2"},
    }
    assert expected_items["planet"] == {
        0: "nondimensional",
        1: "Earth",
        2: "Mars",
        3: "Venus",
        4: "Titan",
    }
    for sv, v in zip(svs, interface.VARIABLES):
        n = v.name
        assert sv.get("causality") == v.causality and sv.get("variability") == v.variability, n
        assert sv.get("description") == v.description, n
        if v.type == "Real":
            assert sv.tag == "Float64", n
            assert sv.get("unit") == v.unit, n
            assert v.unit is None or v.unit in units, n
        else:
            assert sv.tag == "Enumeration", n
            assert enum_types[sv.get("declaredType")] == expected_items[n], n
        for attr in ("min", "max"):
            bound = getattr(v, attr)
            if bound is None:
                assert sv.get(attr) is None, (n, attr)
            else:
                assert float(sv.get(attr)) == bound, (n, attr)
        if v.start is not None:
            assert float(sv.get("start")) == v.start, n
    assert {"upsilon", "q", "event"} <= {sv.get("name") for sv in svs if sv.get("initial")}
    # every Float64 but the two whose unit is the mode's (tau or s) names a defined unit
    assert sorted(sv.get("name") for sv in svs if sv.tag == "Float64" and not sv.get("unit")) == [
        "event_time",
        "time",
    ]
    structure = root.find("ModelStructure")
    by_vr = {int(sv.get("valueReference")): sv.get("name") for sv in svs}
    assert [by_vr[int(u.get("valueReference"))] for u in structure.findall("Output")] == [
        v.name for v in interface.VARIABLES if v.causality == "output"
    ]
    assert [by_vr[int(u.get("valueReference"))] for u in structure.findall("InitialUnknown")] == [
        v.name for v in interface.VARIABLES if v.causality in ("output", "calculatedParameter")
    ]
    # the documentation is the FMI 3.0 one, its type column the XML's
    assert "documentation/index.html" in names and "fmi2" not in doc.lower()
    doc_types = dict(re.findall(r"<tr><td>([^<]*)</td><td>[^<]*</td><td>([^<]*)</td>", doc))
    assert doc_types == {sv.get("name"): sv.tag for sv in svs[:-1]}
    assert "binaries/x86_64-linux/TAV.so" in names
    assert "binaries/x86_64-linux/pythonfmu3-export.so" in names  # behind the status shim


# --- events: terminateSimulation, lastSuccessfulTime, earlyReturn -------------------------------


@pytest.mark.parametrize("name", list(oracles.TERMINAL_EVENTS))
def test_each_terminal_event_returns_early_at_the_event(fmu3_dir, name):
    """With early return allowed, the step that reaches a stop returns early at the event time
    (earlyReturn, terminateSimulation, lastSuccessfulTime = event_time); the rest as without
    (test_fmu.py)."""
    oracles.terminal_event(
        Instance(fmu3_dir, early_return=True, **oracles.TERMINAL_EVENTS[name]), name
    )


def test_without_early_return_fmpy_stamps_the_event_at_the_step_end(fmu3):
    """fmpy (earlyReturnAllowed = false) records the event point at the end of the step that
    contains it; the exact time is in event_time (and in lastSuccessfulTime)."""
    v0, Lam, eta = 5.0, 4.0, 0.8
    res, _ = oracles.simulate(fmu3, 40.0, 0.1, dynamics=1, upsilon_0=v0, Lambda=Lam, eta=eta)
    t_orbit = float(cf.time_to_orbit(v0, Lam, eta, V_O))
    assert res["event"][-1] == 1 and (res["event"][:-1] == 0).all()
    assert res["time"][-1] == pytest.approx(math.ceil(t_orbit / 0.1) * 0.1, abs=1e-9)
    assert res["event_time"][-1] == pytest.approx(t_orbit, rel=1e-9)
    assert res["upsilon"][-1] == V_O


# --- the independent variable, the start time, logging -------------------------------------------


def test_independent_variable_starts_at_start_time(fmu3_dir):
    """The shim hands fmi3EnterInitializationMode's startTime to the slave (pythonfmu3 does not):
    `time` is startTime in and after initialisation mode, then the communication points."""
    p = planets.EARTH
    s = Instance(fmu3_dir, start_time=100.0, planet=1, dynamics=1, V_0=3000.0)
    assert s.get("time") == 100.0
    assert status_of(lambda: s.fmu.setFloat64([s.vr["time"]], [5.0])) == ERROR  # never settable
    assert "independent variable" in s.errors()[-1]
    s.fmu.exitInitializationMode()
    assert s.get("time") == 100.0 and s.get("tau") == 0.0
    assert s.step(2.0)[0] == OK
    assert s.get("time") == 102.0
    assert s.get("tau") == pytest.approx(2.0 / p.t_H, rel=1e-14)
    assert status_of(lambda: s.fmu.setFloat64([s.vr["time"]], [5.0])) == ERROR
    assert s.get("time") == 102.0
    s.close()


@pytest.mark.parametrize("mode", ["off", "events-only"])
def test_logging_filter(fmu3_dir, mode):
    """Errors reach the logger always; other messages when logging is on and their category
    passes fmi3SetDebugLogging's filter."""
    s = Instance(fmu3_dir, logging=False, **oracles.TERMINAL_EVENTS["orbit"])
    if mode == "events-only":
        s.fmu.setDebugLogging(True, ["logEvents"])
    s.fmu.exitInitializationMode()
    assert status_of(lambda: s.set("Lambda", -1.0)) == ERROR
    while not s.step(1.0)[1][1]:  # terminateSimulation
        pass
    statuses = [(st, cat) for st, cat, _ in s.log]
    events = [(OK, "logEvents")] if mode == "events-only" else []
    assert statuses == [(ERROR, "logStatusError")] + events, s.log
    s.close()


@pytest.mark.parametrize("t0", [math.nan, math.inf])
def test_non_finite_first_communication_point_is_refused(fmu3_dir, t0):
    """The first fmi3DoStep would fix the start time without the shim: a NaN or infinite one is
    refused and changes nothing; the flight then starts from startTime."""
    s = Instance(fmu3_dir)
    s.fmu.exitInitializationMode()
    before = s.outputs() + [s.get("time")]
    assert status_of(lambda: s.fmu.doStep(t0, 0.1)) == ERROR
    assert s.outputs() + [s.get("time")] == before and s.get("time") == 0.0
    assert s.step(0.5)[0] == OK and s.get("time") == 0.5
    assert s.get("upsilon") == pytest.approx(float(cf.upsilon(0.5, 10.0, 2.0, 0.0, V_O)), rel=1e-8)
    s.close()
