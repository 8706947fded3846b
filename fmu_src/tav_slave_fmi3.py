"""TAV.fmu's FMI 3.0 binding (pythonfmu3): the variables of interface.py as FMI 3.0 types (Real ->
Float64 with its unit, the coded Integers -> Enumeration), units, ranges, logging and FMU state;
the behaviour is a composed tav_logic.TavLogic, shared with the FMI 2.0 binding (tav_slave_fmi2.py),
and the FMI states and what each allows are tavfmi.states'.

What pythonfmu3 0.3.4 does not carry, and how this binding copes:
- min/max: its Float64/Int32/Enumeration write neither; to_xml() adds them from the table
  (no upstream issue found).
- Enumeration get/set: broken in pythonfmu3 0.3.4 (see _Enumeration), mended here; fixed
  upstream after 0.3.4 by https://github.com/StephenSmith25/PythonFMU3/pull/33.
- the start time: fmi3EnterInitializationMode's startTime never reaches Python (no
  setup_experiment call). On Linux the shim sets the independent variable `time` to it in
  initialisation mode (the only time this binding accepts a set of `time`); without the shim,
  FMI 3.0 making the first fmi3DoStep start at startTime, the first step fixes t_start (no
  upstream issue found).
- statuses: only do_step can choose its status (Fmi3StepResult.status); any other call answers
  OK or, on a Python exception, Fatal (and the Python instance is gone). So no exception leaves
  this class; refusals are logged errors, and on Linux the FMU's C shim (shim/shim_fmi3.c)
  turns an error logged during a call into fmi3Error and reports the exact stop time of a
  terminating step as lastSuccessfulTime (no upstream issue found).
- a serialized FMU state that does not decode: pythonfmu3's _fmu_state_from_bytes raising would
  be fatal; here it yields a marker that fmi3SetFMUState refuses with an error, state kept
  (tavfmi.snapshot; no upstream issue found).
- outputs in initialisation mode: as in the FMI 2.0 binding, the getters compute them from the
  parameters set so far (TavLogic.preview_outputs).
Standard library only: this file is bundled into the FMU.
"""

import ctypes
import math
from functools import partial

from pythonfmu3 import (
    DefaultExperiment,
    Enumeration,
    EnumerationType,
    Float64,
    Fmi3Causality,
    Fmi3Initial,
    Fmi3Slave,
    Fmi3Status,
    Fmi3StepResult,
    Fmi3Variability,
    Int32,
    Unit,
)

from fmu_src.interface import (
    DEFAULT_EXPERIMENT,
    DESCRIPTION,
    ENUMERATIONS,
    FEEDTHROUGH,
    UNITS,
    VARIABLES,
    WARNING_CATEGORY,
)
from fmu_src.tav_logic import TavLogic
from tavfmi import metadata, snapshot, states, xml_additions

INDEPENDENT = "time"  # FMI 3.0's independent variable (no unit: tau or s, as the mode says)

# which FMI 3.0 type each interface type becomes (Integer: Enumeration when it is coded)
FMI3_TYPE = {
    v.name: (
        "Float64" if v.type == "Real" else "Enumeration" if v.name in ENUMERATIONS else "Int32"
    )
    for v in VARIABLES
}


class _EnumType(EnumerationType):
    def __init__(self, name, items):
        super().__init__(name, values=[])
        for item, value, description in items:
            self.add_value(item, value, description)


class _Enumeration(Enumeration):
    """pythonfmu3 0.3.4's Enumeration lacks the scalar interface its get_int64/set_int64 use
    (AttributeError: no `dimensions`, no `size`): every get or set of one would be fatal.
    Fixed upstream after 0.3.4: https://github.com/StephenSmith25/PythonFMU3/pull/33."""

    dimensions = ()

    def size(self, variables):
        return 1


class Tav3Slave(Fmi3Slave):
    """FMI 3.0 Co-Simulation layer: variables from the interface table, logging, XML, state.

    Holds the FMI state (tavfmi.states), the worst status logged during the current call (the
    C shim turns an Error into fmi3Error), the inputs of a set call under way and a composed
    :class:`tav_logic.TavLogic` (attribute ``logic``), which holds the variables' values. It
    registers every variable of interface.VARIABLES as its FMI 3.0 type (Float64, Int32 or an
    enumeration) with getters and setters on the logic, plus the independent variable time.
    fmi3EnterInitializationMode and fmi3ExitInitializationMode (logic.initialize), fmi3DoStep
    (logic.step), fmi3Set/GetFloat64, Int32 (logic.set_inputs for inputs,
    logic.preview_outputs for outputs read during initialisation) and fmi3Get/SetFMUState
    (logic.state, logic.restore_or_refuse) are checked against the state table here before
    they reach the logic. The FMU's entry script (tav_fmu_fmi3.py) derives the class pythonfmu3
    instantiates from this one.
    """

    log_categories = dict(
        Fmi3Slave.log_categories,
        logStatusWarning=WARNING_CATEGORY,
        logEvents="Flight events: orbit, rest, ground (the FMU asks to terminate)",
    )

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.author = metadata.AUTHOR
        self.description = DESCRIPTION
        self.version = metadata.VERSION
        self.license = metadata.LICENSE
        self.default_experiment = DefaultExperiment(
            start_time=DEFAULT_EXPERIMENT["startTime"],
            stop_time=DEFAULT_EXPERIMENT["stopTime"],
            step_size=DEFAULT_EXPERIMENT["stepSize"],
        )
        self.logic = TavLogic(self.log_error, self.log_warning, self.log_event)
        self._worst = Fmi3Status.ok  # worst status logged during the current do_step
        self._started = False  # has a step been taken since initialisation (fixes t_start)
        self._state = states.INSTANTIATED
        self._pending = None  # the inputs of the set call under way, applied at its end
        self.register_units([Unit(name, **exps) for name, exps in UNITS.items()])
        types = {}
        for v in VARIABLES:
            var, enum = self._make_variable(v)
            if enum is not None:
                type_name, items = enum
                types.setdefault(type_name, _EnumType(type_name, items))
                self.register_variable(var, var_type=types[type_name])
            else:
                self.register_variable(var)
        # FMI 3.0 wants exactly one independent variable; last, so that the table's variables
        # keep the value references they have in the FMI 2.0 FMU
        self.register_variable(
            Float64(
                INDEPENDENT,
                causality=Fmi3Causality.independent,
                variability=Fmi3Variability.continuous,
                getter=self._time,
                setter=self._rebase,
                description="the FMU's time: tau (planet = 0) or s (planet mode)",
            )
        )

    def _make_variable(self, v):
        logic = self.logic
        kw = dict(
            causality=getattr(Fmi3Causality, v.causality),
            variability=getattr(Fmi3Variability, v.variability),
            description=v.description,
            getter=partial(getattr, logic, v.name),
        )
        if v.causality in ("output", "calculatedParameter"):
            kw["initial"] = Fmi3Initial.calculated
        elif v.causality == "input":
            kw["setter"] = partial(self._set_input, v.name)
        else:
            kw["setter"] = partial(setattr, logic, v.name)
        kind = FMI3_TYPE[v.name]
        if kind == "Float64":
            return Float64(v.name, unit=v.unit, **kw), None
        if kind == "Enumeration":
            return _Enumeration(v.name, **kw), ENUMERATIONS[v.name]
        return Int32(v.name, **kw), None

    def _set_input(self, name, value):
        if self._pending is None:
            self.logic.set_inputs([(name, value)])
        else:  # within a set call: the inputs are applied together at its end
            self._pending.append((name, value))

    def _flush_inputs(self):
        pending, self._pending = self._pending, None
        if pending:
            self.logic.set_inputs(pending)

    # -- logging: an error logged during a call makes the shim return fmi3Error ---------------
    def log_error(self, message):
        self._worst = max(self._worst, Fmi3Status.error)
        self.log(message, Fmi3Status.error, "logStatusError")

    def log_warning(self, message):
        # a note (docs/importers.md): logged with status Warning, it does not make the call
        # return fmi3Warning (the shim, built with SHIM_WARNINGS_ARE_NOTES, does the same)
        self.log(message, Fmi3Status.warning, "logStatusWarning")

    def log_event(self, message):
        self.log(message, Fmi3Status.ok, "logEvents")

    # -- the XML pythonfmu3 does not write -----------------------------------------------------
    def to_xml(self, model_options=None):
        root = super().to_xml({} if model_options is None else model_options)
        cs = root.find("CoSimulation")
        # pythonfmu3 0.3.4 writes this flag from the wrong option; the build sets it again (no
        # upstream issue found)
        cs.set("canHandleVariableCommunicationStepSize", "true")
        xml_additions.add_ranges3(root, VARIABLES)
        xml_additions.add_dependencies3(root, FEEDTHROUGH)
        return root

    # -- the FMI calls (the FMI states: tavfmi.states) -----------------------------------------
    def _allowed(self, call, fmi_call):
        if states.allowed(call, self._state):
            return True
        self.log_error(states.refusal(fmi_call, call, self._state, 3))
        return False

    def enter_initialization_mode(self):
        if self._allowed("enter_initialization_mode", "fmi3EnterInitializationMode"):
            self._started = False
            self._state = states.INITIALIZATION_MODE

    def exit_initialization_mode(self):
        if self._allowed("exit_initialization_mode", "fmi3ExitInitializationMode"):
            self._state = states.STEP_MODE
            self.logic.initialize()

    def do_step(self, current_time, step_size):
        self._worst = Fmi3Status.ok
        logic = self.logic
        if self._state != states.STEP_MODE:
            self.log_error("doStep before initialisation")
            return Fmi3StepResult(status=self._worst, terminateSimulation=True)
        if not self._started and -math.inf < current_time < math.inf:
            # FMI 3.0: the first step starts at startTime (pythonfmu3 does not pass it on; the
            # shim sets it in initialisation mode, so this only matters without the shim)
            self._started = True
            self._rebase(current_time)
        flight = logic.flight
        # a step after a stop that was reported: Discard (not OK), so that an importer that
        # ignores terminateSimulation stops all the same (OMSimulator 2026 does)
        already = flight is not None and flight.reason is not None and not logic.stop_unreported
        go_on = logic.step(current_time, step_size)
        stopped = logic.flight is not None and logic.flight.reason is not None
        status = max(self._worst, Fmi3Status.discard) if already else self._worst
        return Fmi3StepResult(status=status, terminateSimulation=stopped or not go_on)

    def _time(self):
        logic = self.logic
        tau = logic.flight.tau if logic.flight is not None else 0.0
        return logic.t_start + tau * logic.t_scale

    def _rebase(self, start_time):
        logic = self.logic
        if not logic.start_time_ok(start_time):
            return
        if start_time == logic.t_start:
            return
        if logic.flight is not None and logic.flight.reason is not None:
            logic.event_time += start_time - logic.t_start  # stopped during initialisation
        logic.t_start = start_time

    def _not_settable(self, var):
        causality = var.causality.name
        if (
            causality == "independent"
            and states.settable(causality, self._state)
            and not self._started
        ):
            return None  # the start time, set by the shim (see shim/shim_fmi3.c)
        if causality in ("output", "calculatedParameter", "independent"):
            return f"not settable (causality {causality})"
        if not states.settable(causality, self._state):
            return "a fixed parameter: settable only before fmi3ExitInitializationMode"
        return None

    # -- FMU state: the whole flight, not only the registered variables ----------------------
    def _get_fmu_state(self):
        state = self.logic.state()
        state["started"] = self._started
        return snapshot.snapshot(state)

    @staticmethod
    def _fmu_state_from_bytes(data):  # fmi3DeserializeFMUState; never raises
        return snapshot.decode(data)

    def _set_fmu_state(self, state):
        state = dict(state)  # decode() and _get_fmu_state give dicts; keep the caller's
        started = state.pop("started", True)
        if self.logic.restore_or_refuse(state, "fmi3SetFMUState"):
            self._started = started


def _guard_get(kind, default):
    """pythonfmu3's getter with a wrong value reference raises, which is fatal; this logs. In
    initialisation mode the outputs are first computed from the parameters set so far
    (preview_outputs), as in the FMI 2.0 FMU: masters read them there to initialise inputs."""
    base = getattr(Fmi3Slave, f"get_{kind}")

    def get(self, vrs):
        try:
            if states.allowed("preview", self._state):
                self.logic.preview_outputs()
            return base(self, vrs)
        except Exception as e:
            self.log_error(f"fmi3Get{_FMI_NAME[kind]} refused: {type(e).__name__}: {e}")
            return [default() for _ in vrs]

    return get


def _guard_set(kind):
    """pythonfmu3's setter, refusing what FMI 3.0 forbids (outputs, calculated parameters, the
    independent variable, fixed parameters after initialisation) and never raising."""

    def set_(self, vrs, values):
        try:
            for vr in vrs:
                why = self._not_settable(self.vars[vr])
                if why:
                    self.log_error(
                        f"fmi3Set{_FMI_NAME[kind]} refused, nothing was set: "
                        f"{self.vars[vr].name} is {why}"
                    )
                    return
            self._pending = []  # the inputs set by this call take effect together, at its end
            getattr(Fmi3Slave, f"set_{kind}")(self, vrs, values)
            self._flush_inputs()
        except Exception as e:
            self._flush_inputs()  # what was set before the failure stands, as it did alone
            self.log_error(f"fmi3Set{_FMI_NAME[kind]} refused: {type(e).__name__}: {e}")

    return set_


_FMI_NAME = {
    "float64": "Float64",
    "int32": "Int32",
    "int64": "Int64",
    "uint64": "UInt64",
    "boolean": "Boolean",
    "string": "String",
}
_DEFAULTS = {
    "float64": float,
    "int32": int,
    "int64": int,
    "uint64": ctypes.c_uint64,
    "boolean": bool,
    "string": str,
}
for _kind, _default in _DEFAULTS.items():
    setattr(Tav3Slave, f"get_{_kind}", _guard_get(_kind, _default))
    setattr(Tav3Slave, f"set_{_kind}", _guard_set(_kind))


KEEP_ALIVE = []  # see tav_fmu_fmi3.py
