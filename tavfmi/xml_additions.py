"""What pythonfmu and pythonfmu3 leave out of a modelDescription.xml, added from the table.

pythonfmu 0.7 writes no units, no min/max and no InitialUnknowns (without which `fmpy validate`
fails an FMU whose outputs are calculated); pythonfmu3 0.3.4 writes no min/max. The functions
here edit the ElementTree the builders produce. Standard library only.
"""

from xml.etree.ElementTree import Element, SubElement

from .table import number_text


def add_unit_definitions(root, units):
    """FMI 2.0: a UnitDefinitions element right after CoSimulation (where the schema wants it),
    one Unit per name of ``units`` ({name: {SI base unit: exponent}})."""
    element = Element("UnitDefinitions")
    for name, exps in units.items():
        unit = SubElement(element, "Unit", name=name)
        SubElement(unit, "BaseUnit", {k: str(e) for k, e in exps.items()})
    root.insert(list(root).index(root.find("CoSimulation")) + 1, element)


def add_units_and_ranges(root, variables):
    """FMI 2.0: the unit, min and max of each table variable on its ScalarVariable's type
    element, and its start value as repr (pythonfmu 0.7 writes %.16g, which does not read
    back as the same double for every value: pi/2 comes back one ulp off)."""
    by_name = {v.name: v for v in variables}
    for sv in root.find("ModelVariables"):
        v = by_name[sv.get("name")]
        typed = sv[0]
        if v.unit is not None:
            typed.set("unit", v.unit)
        if typed.get("start") is not None and v.start is not None:
            typed.set("start", number_text(v.start, v.type))
        for attr in ("min", "max"):
            bound = getattr(v, attr)
            if bound is not None:
                typed.set(attr, number_text(bound, v.type))


def index_of(root):
    """FMI 2.0: {variable name: its index in ModelVariables (from 1)}."""
    return {sv.get("name"): i for i, sv in enumerate(root.find("ModelVariables"), start=1)}


def add_initial_unknowns(root):
    """FMI 2.0: ModelStructure/InitialUnknowns listing, in index order, every variable with
    initial="calculated" (outputs and calculated parameters computed in initialisation
    mode)."""
    initial = SubElement(root.find("ModelStructure"), "InitialUnknowns")
    for index, sv in enumerate(root.find("ModelVariables"), start=1):
        if sv.get("initial") == "calculated":
            SubElement(initial, "Unknown", index=str(index))


def add_ranges3(root, variables):
    """FMI 3.0: the min and max of each table variable as attributes of its element, and its
    start value as repr (pythonfmu3 writes %.16g, as pythonfmu does); the variables pythonfmu3
    adds beyond the table, such as the independent one, are left as they are."""
    by_name = {v.name: v for v in variables}
    for sv in root.find("ModelVariables"):
        v = by_name.get(sv.get("name"))
        if v is None:
            continue
        if sv.get("start") is not None and v.start is not None and v.type == "Real":
            sv.set("start", number_text(v.start, v.type))
        for attr in ("min", "max"):
            bound = getattr(v, attr)
            if bound is not None:
                sv.set(attr, number_text(bound, v.type))


def knowns(name, variables, feedthrough, initial, states=()):
    """The names of the knowns the unknown ``name`` depends on, for ModelStructure's
    ``dependencies``: the inputs of ``feedthrough`` ({output: inputs it moves at once}; an
    output that is not in it depends on no input), then, among the Outputs (``initial`` False),
    the continuous ``states`` (Model Exchange: every output is a function of them), or, among the
    InitialUnknowns (``initial`` True), every parameter (the knowns of initialisation mode)."""
    inputs = [n for n in feedthrough.get(name, ()) if n]
    if initial:
        return inputs + [v.name for v in variables if v.causality == "parameter"]
    return inputs + list(states)


def add_dependencies(root, variables, feedthrough):
    """FMI 2.0 (pythonfmu's XML): the dependencies of every Outputs and InitialUnknowns entry
    that is an output or a calculated parameter (knowns), as indices in ModelVariables' order."""
    index = index_of(root)
    by_index = {i: name for name, i in index.items()}
    causality = {v.name: v.causality for v in variables}
    structure = root.find("ModelStructure")
    for section, initial in (("Outputs", False), ("InitialUnknowns", True)):
        element = structure.find(section)
        for unknown in [] if element is None else element.findall("Unknown"):
            name = by_index[int(unknown.get("index"))]
            if causality.get(name) in ("output", "calculatedParameter"):
                deps = sorted(index[n] for n in knowns(name, variables, feedthrough, initial))
                unknown.set("dependencies", " ".join(map(str, deps)))


def knowns3(name, feedthrough, states=()):
    """FMI 3.0: the names of an Output's dependencies, or None to write none (every known).

    FMI 3.0 lists value references; OMSimulator (2026, through fmi4c) reads them as FMI 2.0's
    1-based indices and refuses the FMU at a 0 (TAV's eta) or takes another variable. So no
    input is listed: an output an input moves gets no attribute (its inputs are all the inputs,
    or a superset of them), the others list only the continuous states (none in Co-Simulation);
    InitialUnknowns get no attribute either (they may depend on every known)."""
    return None if feedthrough.get(name) else list(states)


def add_dependencies3(root, feedthrough):
    """FMI 3.0 (pythonfmu3's XML): the Outputs an input does not move depend on nothing
    (knowns3)."""
    by_vr = {int(sv.get("valueReference")): sv.get("name") for sv in root.find("ModelVariables")}
    for unknown in root.find("ModelStructure").findall("Output"):
        if knowns3(by_vr[int(unknown.get("valueReference"))], feedthrough) is not None:
            unknown.set("dependencies", "")
