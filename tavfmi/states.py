"""The FMI states of a Co-Simulation instance and the calls each allows: one table.

As the Reference-FMUs' FMI layer does (``#define MASK_fmi2SetReal (Instantiated | ...)``), each
call kind has the mask of the states in which it is allowed; the FMI 2.0 and FMI 3.0 bindings
move between the states and ask :func:`allowed` before they act. Reading the table answers
"may I call X now?".

The Python FMUs track three states: the instance made (``Instantiated``), initialisation mode,
and stepping (FMI 2.0's ``StepComplete``, FMI 3.0's ``StepMode``; a stop keeps the instance
there and the model refuses further steps with the reason). They are more lenient than the FMI
standard where their promises say so (docs/fmu-reference.md): values may be read in every
state, inputs set in every state. The native FMU (fmu_native/src/fmi2Functions.c) has the
standard's full state machine.

Standard library only.
"""

INSTANTIATED = 1 << 0  # after instantiation (and reset): parameters may be set
INITIALIZATION_MODE = 1 << 1  # between Enter- and ExitInitializationMode
STEP_MODE = 1 << 2  # after ExitInitializationMode: stepping (a stop included)

#: the states' names in the standards, by FMI version
NAMES = {
    2: {
        INSTANTIATED: "Instantiated",
        INITIALIZATION_MODE: "InitializationMode",
        STEP_MODE: "StepComplete",
    },
    3: {
        INSTANTIATED: "Instantiated",
        INITIALIZATION_MODE: "InitializationMode",
        STEP_MODE: "StepMode",
    },
}

ANY = INSTANTIATED | INITIALIZATION_MODE | STEP_MODE

#: call (or what a set or get does to a variable) -> the states in which it is allowed
ALLOWED = {
    "setup_experiment": INSTANTIATED,  # FMI 2.0 fmi2SetupExperiment
    "enter_initialization_mode": INSTANTIATED,
    "exit_initialization_mode": INITIALIZATION_MODE,
    "do_step": STEP_MODE,
    "get": ANY,
    # the getters first compute the outputs from the parameters set so far: masters (libcosim)
    # read them in initialisation mode to initialise connected inputs
    "preview": INITIALIZATION_MODE,
    "set_input": ANY,
    "set_parameter": INSTANTIATED | INITIALIZATION_MODE,
    "set_output": 0,
    "set_calculatedParameter": 0,
    # FMI 3.0's independent variable: only the status shim sets it, to the start time
    # (shim/shim_fmi3.c; pythonfmu3 does not pass startTime on)
    "set_independent": INITIALIZATION_MODE,
    "get_state": ANY,
    "set_state": ANY,
}


def allowed(call, state):
    """Whether ``call`` (a key of ALLOWED) is allowed in ``state``."""
    return bool(ALLOWED[call] & state)


def settable(causality, state):
    """Whether a variable of this causality may be set in ``state``."""
    return bool(ALLOWED[f"set_{causality}"] & state)


def refusal(fmi_call, call, state, fmi_version):
    """The log message of a call refused in ``state``, as the native FMU words it."""
    names = NAMES[fmi_version]
    where = ", ".join(name for bit, name in names.items() if ALLOWED[call] & bit)
    return (
        f"{fmi_call} is not allowed in the FMU state {names[state]} (allowed in: {where or 'none'})"
    )
