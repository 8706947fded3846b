"""ModelStructure's dependencies in every TAV.fmu (pythonfmu FMI 2.0 and 3.0, native CS and ME)
are the true ones: an output names exactly the inputs that move it at once (without a step).

Without them FMI reads "every output depends on every input", and an importer that solves
algebraic loops (OMSimulator) finds one between TAV and Propulsion at every communication point.
The witness: each input perturbed, on flights of every dynamics level in both modes and at the
input change that stops a glide on the ground; the outputs that move, united over the flights,
must be the declared ones, no more and no fewer (FMI 2.0). FMI 3.0 lists value references,
which OMSimulator misreads, so there an output an input moves declares every known (no
attribute) and the others none (tavfmi.xml_additions.knowns3).
"""

import xml.etree.ElementTree as ET
import zipfile

import pytest

from fmu_harness import OK, Instance, extracted
from fmu_src import interface

OUTPUTS = [v.name for v in interface.VARIABLES if v.causality == "output"]
INPUTS = [v.name for v in interface.VARIABLES if v.causality == "input"]
PARAMETERS = {v.name for v in interface.VARIABLES if v.causality == "parameter"}
#: (start values, steps before the probe, step); the perturbed inputs stay in their ranges
FLIGHTS = [
    (dict(dynamics=1, upsilon_0=5.0, Lambda=3.0, eta=0.5), 3, 0.1),
    (dict(dynamics=2, upsilon_0=5.0, Lambda=3.0, eta=0.5), 3, 0.1),
    (dict(dynamics=3, upsilon_0=5.0, Lambda=3.0, eta=0.5), 3, 0.1),
    (dict(planet=1, dynamics=1, V_0=3000.0, Lambda=3.0, eta=0.5), 3, 1.0),
    (dict(planet=1, dynamics=2, V_0=3000.0, Lambda=3.0, eta=0.5), 3, 1.0),
    (dict(planet=1, dynamics=3, V_0=3000.0, Lambda=3.0, eta=0.5), 3, 1.0),
    (dict(planet=2, dynamics=4, V_0=3200.0, h_0=5e4, Lambda=0.5, eta=0.2, atmosphere=1), 3, 1.0),
]
PERTURBED = {"eta": 0.7, "Lambda": 0.8}


def declared(fmu):
    """{output: the knowns its Outputs entry depends on}, and the same of its InitialUnknowns
    entry (with the parameters it names), from the modelDescription; None where the entry has
    no dependencies attribute (every known)."""
    with zipfile.ZipFile(fmu) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
    fmi3 = root.get("fmiVersion").startswith("3")
    variables = list(root.find("ModelVariables"))
    if fmi3:
        name_of = {v.get("valueReference"): v.get("name") for v in variables}
        entries = {tag: root.find("ModelStructure").findall(tag) for tag in ("Output",)}
        outputs = entries["Output"]
        initial = root.find("ModelStructure").findall("InitialUnknown")
        key = "valueReference"
    else:
        name_of = {str(i): v.get("name") for i, v in enumerate(variables, start=1)}
        outputs = root.find("ModelStructure/Outputs").findall("Unknown")
        initial = root.find("ModelStructure/InitialUnknowns").findall("Unknown")
        key = "index"
    out, init = {}, {}
    for target, elements in ((out, outputs), (init, initial)):
        for e in elements:
            name = name_of[e.get(key)]
            if name not in OUTPUTS:
                continue
            deps = e.get("dependencies")
            target[name] = None if deps is None else {name_of[k] for k in deps.split()}
    return out, init, fmi3


def moved_outputs(s):
    """{input: the outputs that move when it is set, at once}: each input perturbed and set back."""
    base = s.values(OUTPUTS)
    moved = {}
    for name, value in PERTURBED.items():
        before = s.get(name)
        s.set(name, value)  # fmpy raises for a refusal
        now = s.values(OUTPUTS)
        moved[name] = {o for o, a, b in zip(OUTPUTS, base, now) if a != b}
        s.set(name, before)
    return moved


def ground_stop(s):
    """An Earth equilibrium glide near the ground: less lift puts it below the ground, which
    stops it at the input change (event, event_time move)."""
    while s.get("h") > 3000.0:
        assert s.step(1.0)[0] == OK
    base = s.values(OUTPUTS)
    s.set("Lambda", 0.5)
    assert s.get("event") != 0  # the witness of event and event_time: the glide stopped
    return {"Lambda": {o for o, a, b in zip(OUTPUTS, base, s.values(OUTPUTS)) if a != b}}


@pytest.fixture(params=["python", "native-cs", "native-me"])
def case(request, fmi, tav_fmu, tav3_fmu, native_fmu, native3_fmu, tmp_path_factory):
    fmu = {
        ("python", 2): tav_fmu,
        ("python", 3): tav3_fmu,
        ("native-cs", 2): native_fmu,
        ("native-cs", 3): native3_fmu,
        ("native-me", 2): native_fmu,
        ("native-me", 3): native3_fmu,
    }[(request.param, fmi)]
    kind = "me" if request.param == "native-me" else "cs"
    return fmu, extracted(fmu, tmp_path_factory, f"deps-{request.param}-{fmi}"), kind


def test_each_output_depends_on_exactly_the_inputs_that_move_it(case):
    fmu, fmu_dir, kind = case
    outputs, initial, fmi3 = declared(fmu)
    assert set(outputs) == set(OUTPUTS) == set(initial)
    seen = {o: set() for o in OUTPUTS}
    flights = FLIGHTS + [(dict(planet=1, dynamics=1, V_0=2000.0, Lambda=4.0), None, None)]
    for start, steps, h in flights:
        s = Instance(fmu_dir, kind=kind, **start)
        assert s.exit() == OK
        if kind == "me":
            s.fmu.enterContinuousTimeMode()
            moved = moved_outputs(s)
        elif steps is None:
            moved = ground_stop(s)
        else:
            for _ in range(steps):
                assert s.step(h)[0] == OK
            moved = moved_outputs(s)
        s.close()
        for name, outs in moved.items():
            for o in outs:
                seen[o].add(name)
    for o in OUTPUTS:
        if fmi3:
            # FMI 3.0 lists no input (OMSimulator misreads its value references: knowns3): an
            # output an input moves has no attribute, every other one names no input
            if outputs[o] is None:  # (ME: the stop at an input change is Co-Simulation's)
                assert interface.FEEDTHROUGH.get(o) and (seen[o] or kind == "me"), o
            else:
                assert not seen[o] and not outputs[o] & set(INPUTS), (o, seen[o])
                assert all(n.startswith("x_") for n in outputs[o]), o
                assert bool(outputs[o]) == ("native" in str(fmu)), o
            assert initial[o] is None, o
            continue
        assert outputs[o] is not None and initial[o] is not None, f"{o}: no dependencies"
        inputs = outputs[o] & set(INPUTS)
        if kind == "me" and o in ("event", "event_time"):
            # Model Exchange: the importer's event iteration stops the flight, not the input
            # change, so the witness is Co-Simulation's; declared the same in both (one XML)
            assert seen[o] <= inputs, o
        else:
            assert seen[o] == inputs, (o, seen[o], inputs)
        # at initialisation: the same inputs, and the parameters
        assert initial[o] & set(INPUTS) == inputs, o
        assert initial[o] - set(INPUTS) <= PARAMETERS, o
        # beside the inputs, only the continuous states (Model Exchange)
        others = outputs[o] - set(INPUTS)
        assert all(n.startswith("x_") for n in others), (o, others)
        assert bool(others) == ("native" in str(fmu)), o
