"""TAV.fmu's FMI 2.0 binding (pythonfmu): the variables of interface.py on a composed
tav_logic.TavLogic, through the project's FMI 2.0 base (tavfmi.slave_fmi2: the FMI states, checked
get/set, the XML pythonfmu does not write, logging, FMU state). Standard library only (and the
bundled pythonfmu): this file is bundled into the FMU."""

from pythonfmu import Fmi2Slave

from fmu_src.interface import (
    DEFAULT_EXPERIMENT,
    DESCRIPTION,
    FEEDTHROUGH,
    UNITS,
    VARIABLES,
    WARNING_CATEGORY,
)
from fmu_src.tav_logic import TavLogic
from tavfmi import slave_fmi2


class TAV(slave_fmi2.Slave):
    """Trans-atmospheric vehicle: inputs eta, Lambda; see documentation/index.html.

    The FMI 2.0 Co-Simulation slave of TAV.fmu that pythonfmu instantiates (tav_fmu_fmi2.py names
    it): tavfmi.slave_fmi2.Slave over the variables of interface.VARIABLES, with a
    :class:`tav_logic.TavLogic` (make_model) as its model. Every FMI call reaches tavfmi.slave_fmi2
    first, which checks it against the state table tavfmi.states and routes it to the logic
    (fmi2SetupExperiment, fmi2ExitInitializationMode, fmi2DoStep, fmi2Set/GetReal and
    fmi2Set/GetInteger, fmi2Get/SetFMUstate); it adds the logEvents and logStatusWarning log
    categories.
    """

    description = DESCRIPTION
    VARIABLES = VARIABLES
    UNITS = UNITS
    DEFAULT_EXPERIMENT = DEFAULT_EXPERIMENT
    FEEDTHROUGH = FEEDTHROUGH
    log_categories = dict(
        Fmi2Slave.log_categories,
        logStatusWarning=WARNING_CATEGORY,
        logEvents="Flight events: orbit, rest, ground (fmi2DoStep then returns "
        "fmi2Discard, fmi2Terminated = true)",
    )

    def make_model(self):
        return TavLogic(self.log_error, self.log_warning, self.log_event)


KEEP_ALIVE = []  # see tav_fmu_fmi2.py
