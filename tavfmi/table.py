"""The row type of an FMU's variable table, and what the bindings read from a table.

A table (TAV's fmu_src/interface.py, Propulsion's in fmu_src/propulsion_slave_fmi2.py) lists the
variables in value-reference order; the bindings register them, the XML and the documentation
are generated from it. Standard library only.
"""

from collections import namedtuple

#: One variable. type: Real | Integer; causality: input | output | parameter |
#: calculatedParameter; variability: continuous | discrete | fixed; start: None for calculated
#: values; unit: a name of the table's units (None for none); min, max: None where undeclared.
Var = namedtuple("Var", "name type causality variability start unit description min max")

ND = "1"  # the unit of a non-dimensional number

#: the causalities whose values are computed by the FMU (initial="calculated" in the XML)
CALCULATED = ("output", "calculatedParameter")


def names(variables, *causalities):
    """The names of the variables of the given causalities, in table order."""
    return [v.name for v in variables if v.causality in causalities]


def number_text(value, type_):
    """A bound or start value as the XML writes it: repr of the float for a Real, the integer
    for an Integer."""
    return repr(float(value)) if type_ == "Real" else str(int(value))
