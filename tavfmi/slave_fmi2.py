"""The FMI 2.0 Co-Simulation base of the project's pythonfmu FMUs (TAV.fmu, Propulsion.fmu).

:class:`Slave` registers the variables of a table (tavfmi.table) onto a composed model object
that holds their values and the behaviour (TAV's fmu_src/tav_logic.TavLogic, Propulsion's
engine), checks every get and set, moves between the FMI states of tavfmi.states and routes the
FMI calls to the model. What it mends in pythonfmu 0.7:

- pythonfmu turns any Python exception into fmi2Fatal and releases the instance. The base
  raises none for a refusal: it logs an error, which the FMU's C status shim (fmu_src/shim,
  tavtools/shim.py) turns into fmi2Error for the call, the instance and its state kept (no
  upstream issue found; https://github.com/NTNU-IHB/PythonFMU/issues/11 improved the native
  error handling without a non-fatal status).
- pythonfmu raises on an unknown value reference or a wrong type and sets anything (outputs,
  fixed parameters after initialisation); here a set or get that breaks the table or the
  state table is refused as a whole with the reason (fmi2Error), at the cost of one set lookup
  per call (no upstream issue found).
- the default FMU state holds the registered variables only (JSON); here it is the model's
  whole state (``model.state()``), and bytes that do not decode are refused, not fatal (no
  upstream issue found).
- pythonfmu writes no units, min/max or InitialUnknowns (fmpy validate fails without them):
  units are https://github.com/NTNU-IHB/PythonFMU/issues/33; none found for the others.

The model object has the table's variables as attributes (or properties) and the methods
``set_inputs([(name, value), ...])`` (one call per fmi2SetReal, whatever the number of inputs
set), ``setup_experiment(start_time)``, ``initialize()``, ``step(t, h) -> bool`` (False asks the
master to terminate), ``state()`` and ``restore(state)``; optionally ``preview_outputs()``,
called before a get in initialisation mode.
"""

from functools import partial

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real
from pythonfmu.default_experiment import DefaultExperiment
from pythonfmu.enums import Fmi2Initial, Fmi2Status

from . import metadata, snapshot, states, xml_additions
from .table import CALCULATED

_TYPES = {"Real": Real, "Integer": Integer}


class Slave(Fmi2Slave):
    """An FMI 2.0 Co-Simulation slave whose variables (``VARIABLES``, a table) live on a
    composed model (``make_model()``).

    Subclasses set VARIABLES, UNITS, DEFAULT_EXPERIMENT ({startTime, stopTime, stepSize}) and
    description, and define make_model().
    """

    author = metadata.AUTHOR
    license = metadata.LICENSE
    version = metadata.VERSION
    VARIABLES = ()
    UNITS = {}
    DEFAULT_EXPERIMENT = None
    #: {output: the inputs it moves at once}, written as ModelStructure's dependencies; None
    #: writes none (every output may depend on every input)
    FEEDTHROUGH = None

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        exp = self.DEFAULT_EXPERIMENT
        if exp is not None:
            self.default_experiment = DefaultExperiment(
                start_time=exp["startTime"], stop_time=exp["stopTime"], step_size=exp["stepSize"]
            )
        self.model = model = self.make_model()
        for v in self.VARIABLES:
            self.register_variable(self._make_variable(v, model))
        self._getters = {vr: var.getter for vr, var in self.vars.items()}
        self._inputs = {
            vr: var.name for vr, var in self.vars.items() if var.causality == Fmi2Causality.input
        }
        by_type = {
            cls: frozenset(vr for vr, var in self.vars.items() if isinstance(var, cls))
            for cls in (Real, Integer)
        }
        self._gettable = by_type
        # what each FMI state lets one set, as one set per type: a set call checks one lookup
        self._settable_in = {
            state: {
                cls: frozenset(
                    vr for vr in vrs if states.settable(self.vars[vr].causality.name, state)
                )
                for cls, vrs in by_type.items()
            }
            for state in states.NAMES[2]
        }
        self._preview = False
        self._to(states.INSTANTIATED)

    def make_model(self):
        """The model object that holds the variables and the behaviour."""
        raise NotImplementedError

    def _make_variable(self, v, model):
        kw = dict(
            causality=getattr(Fmi2Causality, v.causality),
            variability=getattr(Fmi2Variability, v.variability),
            description=v.description,
            getter=partial(getattr, model, v.name),
        )
        if v.causality in CALCULATED:
            kw["initial"] = Fmi2Initial.calculated
        elif v.causality == "input":
            kw["setter"] = lambda value, name=v.name: model.set_inputs([(name, value)])
        else:
            kw["setter"] = partial(setattr, model, v.name)
        return _TYPES[v.type](v.name, **kw)

    # -- the FMI states (tavfmi.states) -------------------------------------------------------
    def _to(self, state):
        """Enter an FMI state: what may be set, whether a get previews the outputs, and the step
        (the model's own method while stepping is allowed, so the hot path has no frame of
        this layer)."""
        self._state = state
        self._settable = self._settable_in[state]
        self._preview = states.allowed("preview", state) and hasattr(self.model, "preview_outputs")
        if states.allowed("do_step", state):
            self.do_step = self.model.step
        else:
            self.__dict__.pop("do_step", None)

    def _allowed(self, call, fmi_call):
        if states.allowed(call, self._state):
            return True
        self.log_error(states.refusal(fmi_call, call, self._state, 2))
        return False

    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        if self._allowed("setup_experiment", "fmi2SetupExperiment"):
            self.model.setup_experiment(start_time)

    def enter_initialization_mode(self):
        if self._allowed("enter_initialization_mode", "fmi2EnterInitializationMode"):
            self._to(states.INITIALIZATION_MODE)

    def exit_initialization_mode(self):
        if self._allowed("exit_initialization_mode", "fmi2ExitInitializationMode"):
            self._to(states.STEP_MODE)  # parameters are fixed from now on
            self.model.initialize()

    def do_step(self, current_time, step_size):
        # only before initialisation: from then on the instance attribute (the model's step)
        self.log_error("doStep before initialisation")
        return False

    # -- logging: an error logged during a call makes the shim return fmi2Error ---------------
    def log_error(self, message):
        self.log(message, Fmi2Status.error, "logStatusError")

    def log_warning(self, message):
        self.log(message, Fmi2Status.warning, "logStatusWarning")

    def log_event(self, message, category="logEvents"):
        self.log(message, Fmi2Status.ok, category)

    # -- get/set: replace pythonfmu's loops at the same cost --------------------------------
    def get_real(self, vrs):
        if not self._gettable[Real].issuperset(vrs):
            return self._refuse(vrs, Real, "fmi2GetReal refused: ", 0.0)
        if self._preview:
            self.model.preview_outputs()
        g = self._getters
        return [float(g[vr]()) for vr in vrs]

    def get_integer(self, vrs):
        if not self._gettable[Integer].issuperset(vrs):
            return self._refuse(vrs, Integer, "fmi2GetInteger refused: ", 0)
        if self._preview:
            self.model.preview_outputs()
        g = self._getters
        return [int(g[vr]()) for vr in vrs]

    def set_real(self, vrs, values):
        if not self._settable[Real].issuperset(vrs):
            return self._refuse(vrs, Real, "fmi2SetReal refused, nothing was set: ")
        self._set(vrs, values)

    def set_integer(self, vrs, values):
        if not self._settable[Integer].issuperset(vrs):
            return self._refuse(vrs, Integer, "fmi2SetInteger refused, nothing was set: ")
        self._set(vrs, values)

    def _set(self, vrs, values):
        inputs = []
        names = self._inputs
        v = self.vars
        for vr, value in zip(vrs, values):
            if vr in names:
                inputs.append((names[vr], value))
            else:
                v[vr].setter(value)
        if inputs:  # all the inputs of the call at once (one restart of TAV's flight)
            self.model.set_inputs(inputs)

    def _refuse(self, vrs, cls, prefix, default=None):
        kind = cls.__name__
        for vr in vrs:
            var = self.vars.get(vr)
            if var is None:
                why = f"no variable with value reference {vr}"
            elif not isinstance(var, cls):
                article = "an" if kind[0] in "AEIOU" else "a"
                why = f"value reference {vr} ({var.name}) is not {article} {kind}"
            elif default is not None or vr in self._settable[cls]:
                continue
            elif var.causality in (Fmi2Causality.output, Fmi2Causality.calculatedParameter):
                article = "an" if var.causality == Fmi2Causality.output else "a"
                why = f"{var.name} cannot be set: it is {article} {var.causality.name}"
            else:
                why = (
                    f"{var.name} cannot be set after initialisation (a fixed parameter: set "
                    f"it before fmi2ExitInitializationMode)"
                )
            break
        else:
            why = f"value references {list(vrs)}"
        self.log_error(prefix + why)
        return None if default is None else [default] * len(vrs)

    # -- the XML pythonfmu does not write ------------------------------------------------------
    def to_xml(self, model_options=None):
        root = super().to_xml({} if model_options is None else model_options)
        xml_additions.add_unit_definitions(root, self.UNITS)
        xml_additions.add_units_and_ranges(root, self.VARIABLES)
        xml_additions.add_initial_unknowns(root)
        if self.FEEDTHROUGH is not None:
            xml_additions.add_dependencies(root, self.VARIABLES, self.FEEDTHROUGH)
        return root

    # -- FMU state: the whole model, not only the registered variables ----------------------
    def _get_fmu_state(self):
        return snapshot.snapshot(self.model.state())

    @staticmethod
    def _fmu_state_from_bytes(data):  # fmi2DeSerializeFMUstate; never raises
        return snapshot.decode(data)

    def _set_fmu_state(self, state):
        snapshot.restore_or_refuse(
            self.model.state, self.model.restore, state, "fmi2SetFMUstate", self.log_error
        )
