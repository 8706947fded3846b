"""The Propulsion FMI 2.0 Co-Simulation slave: a constant-thrust engine with a cut-off, seen by
the vehicle (TAV.fmu) as its thrust-to-weight ratio eta.

With constant thrust F, eta = F/(m g) rises as propellant burns: eta = eta_0 / mass_ratio,
eta_0 = F/(m0 g), mass_ratio = m/m0 (TAV's output). The engine cuts off, for good, at the first
communication point where one of these holds (checked in this order, the first one is reported):
  1 burnout:       mass_ratio <= burnout_mass_ratio
  2 target speed:  upsilon >= upsilon_cutoff
  3 time:          t >= t_cutoff  (t the communication point, in the master's time unit; a
                   t_cutoff within 1e-6 of a step of a communication point counts as reached
                   there, so a cut-off time on the master's grid is hit despite rounding of
                   accumulated time)
eta is then 0. The FMU has no continuous state: eta is a function of the inputs, the parameters
and the current communication point (direct feedthrough), so it changes only at communication
points; the master samples it and the vehicle holds it over the next step. The decision is
committed (latched) at the next fmi2DoStep, so an input set twice at one communication point
counts with its last value.

Refusals are logged errors, never exceptions: pythonfmu turns an exception into fmi2Fatal; the
FMU's C shim (fmu_src/shim, installed by tavtools.build_propulsion) returns fmi2Error for a call
during which an error was logged. A mass_ratio of exactly 0 is read as "no value yet" (masters
that start every connection at 0, such as fmpy's SSP master, and TAV's outputs read during
initialisation send it) and ignored with a warning.

The FMI layer is TAV.fmu's (tavfmi.slave_fmi2: the FMI states, checked get/set, the XML, FMU states
that are refused rather than fatal when they do not decode); the engine is a composed object,
:class:`Engine`. Standard library only at run time (besides the pythonfmu wrapper bundled in the
FMU); it imports tavfmi and tavmodel.parameters, both bundled into Propulsion.fmu under names
unique to the project (TAV.fmu bundles the same copies).
"""

import math

from tavfmi import slave_fmi2
from tavfmi.table import ND, Var, names
from tavmodel import parameters

KEEP_ALIVE = []  # see propulsion_fmu_fmi2.py

NEVER = 1e300  # default of the optional cut-off thresholds: never reached
ETA_MAX = parameters.eta.high  # the largest eta (TAV.fmu's input range)

CUTOFF_NONE, CUTOFF_BURNOUT, CUTOFF_UPSILON, CUTOFF_TIME = 0, 1, 2, 3
CUTOFFS = {
    CUTOFF_NONE: "burning",
    CUTOFF_BURNOUT: "burnout",
    CUTOFF_UPSILON: "upsilon_cutoff reached",
    CUTOFF_TIME: "t_cutoff reached",
}

#: the interface contract: names are used by SSP packages and users' parameter files
VARIABLES = [
    # -- inputs --------------------------------------------------------------------------------
    Var(
        "mass_ratio",
        "Real",
        "input",
        "continuous",
        1.0,
        ND,
        "vehicle mass over its initial mass m/m0 (connect TAV.mass_ratio); 0 means 'no value "
        "yet' and is ignored with a warning",
        0.0,
        1.0,
    ),
    Var(
        "upsilon",
        "Real",
        "input",
        "continuous",
        0.0,
        ND,
        "vehicle upsilon-number V/V_H (connect TAV.upsilon), for the upsilon cut-off",
        0.0,
        None,
    ),
    # -- parameters ----------------------------------------------------------------------------
    Var(
        "eta_0",
        "Real",
        "parameter",
        "fixed",
        1.0,
        ND,
        "thrust-to-weight ratio F/(m0 g) at the initial mass; the thrust F is constant until "
        "cut-off, so eta = eta_0/mass_ratio (eta_0/burnout_mass_ratio <= 100)",
        0.0,
        ETA_MAX,
    ),
    Var(
        "burnout_mass_ratio",
        "Real",
        "parameter",
        "fixed",
        0.1,
        ND,
        "mass ratio m/m0 when the propellant is exhausted: cut-off once mass_ratio <= it; "
        "0 < burnout_mass_ratio < 1",
        0.0,
        1.0,
    ),
    Var(
        "upsilon_cutoff",
        "Real",
        "parameter",
        "fixed",
        NEVER,
        ND,
        "target upsilon-number: cut-off once the input upsilon >= it (default 1e300: never)",
        0.0,
        None,
    ),
    Var(
        "t_cutoff",
        "Real",
        "parameter",
        "fixed",
        NEVER,
        None,
        "time of the cut-off, in the master's time unit (tau with TAV planet = 0, s in planet "
        "mode): cut-off at the first communication point t >= t_cutoff (default 1e300: never)",
        None,
        None,
    ),
    # -- outputs -------------------------------------------------------------------------------
    Var(
        "eta",
        "Real",
        "output",
        "continuous",
        None,
        ND,
        "thrust-to-weight ratio F/(m g) = eta_0/mass_ratio while burning, 0 from the cut-off "
        "on; changes only at communication points (connect TAV.eta)",
        0.0,
        ETA_MAX,
    ),
    Var(
        "cutoff",
        "Integer",
        "output",
        "discrete",
        None,
        None,
        "why the engine is off: 0 burning, 1 burnout, 2 upsilon_cutoff reached, 3 t_cutoff reached",
        None,
        None,
    ),
    Var(
        "cutoff_time",
        "Real",
        "output",
        "discrete",
        None,
        None,
        "communication point at which the engine cut off, in the master's time unit; -1 while "
        "burning",
        None,
        None,
    ),
]

UNITS = {ND: {}}
DEFAULT_EXPERIMENT = {"startTime": 0.0, "stopTime": 10.0, "stepSize": 0.0625}
TIME_TOLERANCE = 1e-6  # in units of the communication step: see the module docstring
DESCRIPTION = (
    "Constant-thrust propulsion for TAV.fmu: eta = eta_0/mass_ratio, cut off at "
    "burnout, at a target upsilon-number or at a time"
)

_PARAMETERS = names(VARIABLES, "parameter")
_INPUTS = names(VARIABLES, "input")


def _range_text(low, high, low_open, high_open):
    return f"{'(' if low_open else '['}{low!r}, {high!r}{')' if high_open else ']'}"


def _check(name, value, low=-math.inf, high=math.inf, low_open=False, high_open=False):
    """None if value is a number in the range, else the reason (naming name, value, range)."""
    rng = _range_text(low, high, low_open, high_open)
    try:
        x = float(value)
    except (TypeError, ValueError):
        return f"{name} = {value!r} is not a number (valid range {rng})"
    if math.isnan(x):
        return f"{name} = {value!r} is outside the valid range {rng}"
    if x < low or x > high or (low_open and x == low) or (high_open and x == high):
        return f"{name} = {value!r} is outside the valid range {rng}"
    return None


class Engine:
    """The engine behind Propulsion.fmu: the values of its variables (outputs as properties,
    computed at the current communication point) and what the FMI calls do with them.

    Holds the parameters (eta_0, burnout_mass_ratio, upsilon_cutoff, t_cutoff) and inputs
    (mass_ratio, upsilon) as attributes of their variables' names, the communication point,
    the committed cut-off (the latch) and why initialisation failed, if it did. It knows no
    FMI state: :class:`Propulsion` (on tavfmi.slave_fmi2) checks each call against tavfmi.states and
    routes fmi2SetupExperiment to :meth:`setup_experiment`, fmi2ExitInitializationMode to
    :meth:`initialize`, fmi2DoStep to :meth:`step`, fmi2SetReal of an input to
    :meth:`set_inputs`, fmi2GetReal/GetInteger to the attributes and properties, and
    fmi2GetFMUstate/SetFMUstate (and their serialised forms) to :meth:`state` and
    :meth:`restore`. No exception leaves it for a refusal: it logs an error instead.

    Parameters
    ----------
    log_error, log_warning, log_info : callable
        Log a message (str) with status Error (the call then answers Error), Warning, or OK.

    Attributes
    ----------
    eta : float
        Output: thrust-to-weight ratio eta_0 / mass_ratio [-], 0 after the cut-off.
    cutoff : int
        Output: the cut-off's code (CUTOFFS: 0 none, 1 burnout, 2 target speed, 3 time).
    cutoff_time : float
        Output: the communication point of the cut-off, in the master's time unit; -1 before.
    """

    #: what an FMU state holds besides the parameters and inputs, with the type each must have
    _STATE = {
        "time": float,
        "last_step": float,
        "latched": int,
        "latched_time": float,
        "initialized": bool,
    }

    def __init__(self, log_error, log_warning, log_info):
        self.log_error, self.log_warning, self.log_info = log_error, log_warning, log_info
        for v in VARIABLES:
            if v.start is not None:
                setattr(self, v.name, v.start)
        self.time = 0.0  # the current communication point
        self.last_step = 0.0  # the step that ended at self.time (0 before the first step)
        self.latched = CUTOFF_NONE  # the committed cut-off
        self.latched_time = -1.0
        self.failure = None  # why initialisation failed, if it did
        self.initialized = False

    # -- the outputs -----------------------------------------------------------------------------
    @property
    def eta(self) -> float:
        """Thrust-to-weight ratio F/(m g) [-] at the current communication point."""
        return self._status()[0]

    @property
    def cutoff(self) -> int:
        """The cut-off code at the current communication point (CUTOFF_NONE while burning)."""
        return self._status()[1]

    @property
    def cutoff_time(self) -> float:
        """When the engine cut off, in the master's time unit; -1 while it has not."""
        return self._status()[2]

    def _condition(self):
        """The cut-off condition at the current communication point: a CUTOFF_* code."""
        if self.mass_ratio <= self.burnout_mass_ratio:
            return CUTOFF_BURNOUT
        if self.upsilon >= self.upsilon_cutoff:
            return CUTOFF_UPSILON
        if self.time >= self.t_cutoff - TIME_TOLERANCE * self.last_step:
            return CUTOFF_TIME
        return CUTOFF_NONE

    def _status(self):
        """(eta, cutoff, cutoff_time) at the current communication point."""
        if self.latched != CUTOFF_NONE:
            return 0.0, self.latched, self.latched_time
        if self.failure is not None or (not self.initialized and self._check_parameters()):
            return 0.0, CUTOFF_NONE, -1.0  # no thrust from an engine with bad parameters
        reason = self._condition()
        if reason != CUTOFF_NONE:
            return 0.0, reason, self.time
        return self.eta_0 / self.mass_ratio, CUTOFF_NONE, -1.0

    # -- inputs and parameters -------------------------------------------------------------------
    def set_inputs(self, pairs) -> None:
        """Take (name, value) pairs of the inputs mass_ratio and upsilon (fmi2SetReal); a value
        out of range is refused with a logged error and the last valid one kept, a mass_ratio
        of 0 ("no value yet") ignored with a warning."""
        for name, value in pairs:
            self._set_input(name, value)

    def _set_input(self, name, value):
        if name == "mass_ratio":
            if value == 0.0:
                self.log_warning(
                    f"mass_ratio = 0.0 read as 'no value yet' (a master that starts "
                    f"connections at 0, or the vehicle's outputs read before its "
                    f"initialisation) and ignored: keeping mass_ratio = "
                    f"{self.mass_ratio!r}"
                )
                return
            reason = _check("mass_ratio", value, 0.0, 1.0, low_open=True)
        else:
            reason = _check("upsilon", value, 0.0, math.inf, high_open=True)
        if reason is not None:
            self.log_error(f"input refused, keeping {name} = {getattr(self, name)!r}: {reason}")
            return
        setattr(self, name, float(value))

    def _check_parameters(self):
        checks = [
            _check("eta_0", self.eta_0, 0.0, ETA_MAX),
            _check(
                "burnout_mass_ratio",
                self.burnout_mass_ratio,
                0.0,
                1.0,
                low_open=True,
                high_open=True,
            ),
            _check("upsilon_cutoff", self.upsilon_cutoff, 0.0, math.inf, low_open=True),
            _check("t_cutoff", self.t_cutoff),
        ]
        problems = [c for c in checks if c is not None]
        if not problems and self.eta_0 / self.burnout_mass_ratio > ETA_MAX:
            # eta = eta_0/mass_ratio stays below eta_0/burnout_mass_ratio: keep it in range
            problems.append(
                f"eta_0 = {self.eta_0!r} with burnout_mass_ratio = "
                f"{self.burnout_mass_ratio!r} gives eta up to eta_0/"
                f"burnout_mass_ratio = {self.eta_0 / self.burnout_mass_ratio!r}, "
                f"outside the valid range [0.0, {ETA_MAX!r}] of eta"
            )
        return problems

    # -- the FMI calls ---------------------------------------------------------------------------
    def setup_experiment(self, start_time: float) -> None:
        """fmi2SetupExperiment: the first communication point, in the master's time unit."""
        self.time = start_time
        self.last_step = 0.0

    def initialize(self) -> None:
        """fmi2ExitInitializationMode: check the parameters together (eta_0 / burnout_mass_ratio
        within eta's range); on a failure log it as an error and refuse every step after."""
        problems = self._check_parameters()
        if problems:
            self.failure = "initialisation failed: " + "; ".join(problems)
            self.log_error(self.failure)
            return
        self.failure = None
        self.initialized = True

    def step(self, current_time: float, step_size: float) -> bool:
        """fmi2DoStep: commit a cut-off reached at current_time, then move to the step's end.

        Returns
        -------
        bool
            False if the step was refused (not initialised, or a bug caught and logged), True
            otherwise (a refused step size is logged as an error, the time kept).
        """
        try:
            return self._step(current_time, step_size)
        except Exception as e:  # a bug must not become fmi2Fatal and lose the instance
            self.log_error(f"doStep at t = {current_time!r} failed: {type(e).__name__}: {e}")
            return False

    def _step(self, current_time, step_size):
        if not self.initialized:
            self.log_error(self.failure or "doStep before initialisation")
            return False
        if not (step_size > 0.0 and math.isfinite(step_size)):
            self.log_error(
                f"communication step size = {step_size!r} is outside the valid range (0, inf)"
            )
            return True
        self.time = current_time
        if self.latched == CUTOFF_NONE:
            reason = self._condition()
            if reason != CUTOFF_NONE:  # commit the decision taken at this communication point
                self.latched, self.latched_time = reason, current_time
                self.log_info(
                    f"engine cut-off ({CUTOFFS[reason]}) at t = {current_time!r}: "
                    f"mass_ratio = {self.mass_ratio!r}, upsilon = {self.upsilon!r}"
                )
        self.time = current_time + step_size
        self.last_step = step_size
        return True

    # -- FMU state: parameters, inputs and the latch ---------------------------------------------
    def state(self) -> dict:
        """The parameters, inputs, time, latch and failure as JSON-friendly values (FMU state)."""
        state = {name: getattr(self, name) for name in _PARAMETERS + _INPUTS}
        state.update({name: getattr(self, name) for name in self._STATE}, failure=self.failure)
        return state

    def restore(self, state):
        """Take a state of :meth:`state`; raises on one that does not fit (a missing entry, a
        value of the wrong type, an unknown cut-off), having changed nothing."""
        values = {name: float(state[name]) for name in _PARAMETERS + _INPUTS}
        for name, type_ in self._STATE.items():
            value = state[name]
            if type(value) is not type_ and not (type_ is float and type(value) is int):
                raise TypeError(f"{name} = {value!r} is not a {type_.__name__}")
            values[name] = type_(value)
        if values["latched"] not in CUTOFFS:
            raise ValueError(f"latched = {values['latched']!r} is not one of {sorted(CUTOFFS)}")
        failure = state["failure"]
        if failure is not None and not isinstance(failure, str):
            raise TypeError(f"failure = {failure!r} is neither None nor a str")
        for name, value in values.items():
            setattr(self, name, value)
        self.failure = failure


class Propulsion(slave_fmi2.Slave):
    """Constant-thrust engine with burnout, target-speed and time cut-off; output eta.

    The FMI 2.0 Co-Simulation slave pythonfmu instantiates: tavfmi.slave_fmi2.Slave (the FMI states,
    checked get/set, logging, FMU states) over the variables of this module's VARIABLES table,
    with an :class:`Engine` (make_model) as its model. to_xml adds what pythonfmu does not
    write: every output depends on both inputs at the same communication point.
    """

    description = DESCRIPTION
    VARIABLES = VARIABLES
    UNITS = UNITS
    DEFAULT_EXPERIMENT = DEFAULT_EXPERIMENT

    def make_model(self):
        return Engine(
            self.log_error, self.log_warning, lambda message: self.log_event(message, "logAll")
        )

    def to_xml(self, model_options=None):
        root = super().to_xml(model_options)
        index = {sv.get("name"): i for i, sv in enumerate(root.find("ModelVariables"), start=1)}
        inputs = " ".join(str(index[name]) for name in _INPUTS)
        for unknown in root.find("ModelStructure").find("Outputs"):
            # every output is a function of the inputs at the same communication point
            unknown.set("dependencies", inputs)
            unknown.set("dependenciesKind", " ".join("dependent" for _ in _INPUTS))
        return root
