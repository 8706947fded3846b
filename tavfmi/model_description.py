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
    element."""
    by_name = {v.name: v for v in variables}
    for sv in root.find("ModelVariables"):
        v = by_name[sv.get("name")]
        typed = sv[0]
        if v.unit is not None:
            typed.set("unit", v.unit)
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
    """FMI 3.0: the min and max of each table variable as attributes of its element (the
    variables pythonfmu3 adds beyond the table, such as the independent one, are left as they
    are)."""
    by_name = {v.name: v for v in variables}
    for sv in root.find("ModelVariables"):
        v = by_name.get(sv.get("name"))
        if v is None:
            continue
        for attr in ("min", "max"):
            bound = getattr(v, attr)
            if bound is not None:
                sv.set(attr, number_text(bound, v.type))
