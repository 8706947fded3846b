"""What the tests of the FMUs share: bare fmpy instances of either FMI version (the slave
factory, with the logger workaround), status helpers, the tolerances, and the test programs run
in child processes.

Importable by the test programs of tests/programs/ too (they put tests/ on sys.path): it
imports fmpy and numpy, never tavmodel, so that an FMU running in a child process imports the
tavmodel it bundles.

The logger workaround: ctypes cannot receive C varargs, so fmpy formats an FMI 2.0 message in a
native proxy (fmpy.logging.addLoggerProxy, from https://github.com/CATIA-Systems/FMPy/pull/116),
and that proxy has a single global target, the Python function of the last addLoggerProxy
call. With a logger per instance, the last one registered receives every instance's messages,
and a logger freed after its run (fmpy.simulate_fmu's) crashes the next instance that logs.
Here one logger serves the whole process and is never freed; it is registered again for every
instance (a simulate_fmu since may have moved the target) and files each message under its
instance's name (every Instance has a unique one). No upstream issue about the single target
was found. FMI 3.0's logMessage has no varargs: each instance has its own.
"""

from __future__ import annotations

import ctypes
import itertools
import json
import os
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np

TESTS = Path(__file__).resolve().parent
ROOT = TESTS.parent
PROGRAMS = TESTS / "programs"
BIN = Path(sys.executable).parent

OK, WARNING, DISCARD, ERROR, FATAL = range(5)
TERMINATED = 3  # fmi2Terminated, the fmi2StatusKind of fmi2GetBooleanStatus

#: the FMU's default upsilon_o (tavmodel.parameters; tests/fmu/test_fmu_facts.py ties the XML to
#: it), the v_o of the closed forms
V_O = 19.4
#: TAV integrates with DOP853 at rtol 1e-12: 1e-8 relative against the closed forms leaves four
#: orders of magnitude for the error accumulated over a few hundred steps, while a wrong time,
#: an input held wrongly or a step missed is off by more than 1e-4
REL = 1e-8


# -- statuses -----------------------------------------------------------------------------------


def status_of(call, *args, **kwargs) -> int:
    """The status of an fmpy call: fmpy raises FMICallException for Discard and worse and
    returns otherwise (OK here stands for OK or Warning)."""
    from fmpy.fmi1 import FMICallException

    try:
        call(*args, **kwargs)
    except FMICallException as e:
        return e.status
    return OK


def assert_rel(actual, expected, rel, what):
    """|actual - expected| <= rel |expected| elementwise (so an expected 0 must be exactly 0),
    or one line saying where not."""
    actual, expected = np.asarray(actual, dtype=float), np.asarray(expected, dtype=float)
    err = np.abs(actual - expected)
    bad = ~(err <= rel * np.abs(expected))
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        with np.errstate(divide="ignore", invalid="ignore"):
            worst = float(np.nanmax(err / np.abs(expected)))
        raise AssertionError(
            f"{what}: {int(bad.sum())} of {bad.size} values off by more than "
            f"{rel:g} relative; first at index {i}: {actual.flat[i]!r} vs "
            f"{expected.flat[i]!r}; worst relative error {worst:.3g}"
        )


# -- the FMI 2.0 logger, one for the process ----------------------------------------------------

LOGS: dict = {}  # instance name -> [(status, category, message), ...]
_NAMES = itertools.count(1)


def _dispatch(env, instance_name, status, category, message):
    name = instance_name.decode(errors="replace") if instance_name else ""
    LOGS.setdefault(name, []).append(
        (
            int(status),
            category.decode(errors="replace") if category else "",
            message.decode(errors="replace") if message else "",
        )
    )


_FUNCTIONS = []  # the logger and memory functions, made once and kept for the process


def fmi2_callbacks():
    """fmi2CallbackFunctions whose logger files messages in LOGS by instance name. The FMU keeps
    a pointer to the structure for the instance's life: the caller keeps it as long."""
    from fmpy import calloc, free
    from fmpy.fmi2 import (
        fmi2CallbackAllocateMemoryTYPE,
        fmi2CallbackFreeMemoryTYPE,
        fmi2CallbackFunctions,
        fmi2CallbackLoggerTYPE,
    )
    from fmpy.logging import addLoggerProxy

    if not _FUNCTIONS:
        _FUNCTIONS.extend(
            (
                fmi2CallbackLoggerTYPE(_dispatch),
                fmi2CallbackAllocateMemoryTYPE(calloc),
                fmi2CallbackFreeMemoryTYPE(free),
            )
        )
    cb = fmi2CallbackFunctions()
    cb.logger, cb.allocateMemory, cb.freeMemory = _FUNCTIONS
    addLoggerProxy(ctypes.byref(cb))  # (again: a simulate_fmu since may have moved the target)
    return cb


def unique_name(prefix="t"):
    return f"{prefix}{next(_NAMES)}"


# -- the slave factory --------------------------------------------------------------------------


class Instance:
    """A bare fmpy FMU2Slave / FMU3Slave (Co-Simulation) or FMU2Model / FMU3Model (Model
    Exchange) on an extracted FMU (a folder) or an .fmu, with its own log of (status,
    category, message).

    Made in initialisation mode (``init=True``: after fmi2SetupExperiment and
    EnterInitializationMode at ``start_time``), with ``params`` set there; ``t`` is the
    master's time, advanced by :meth:`step`."""

    def __init__(
        self,
        fmu,
        kind="cs",
        early_return=False,
        start_time=0.0,
        logging=True,
        init=True,
        name=None,
        **params,
    ):
        from fmpy import extract, read_model_description

        fmu_dir = str(fmu) if Path(fmu).is_dir() else extract(str(fmu))
        self.md = read_model_description(fmu_dir)
        self.fmi3 = self.md.fmiVersion.startswith("3")
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.types = {v.name: v.type for v in self.md.modelVariables}
        self.outputs_names = [v.name for v in self.md.modelVariables if v.causality == "output"]
        ident = (self.md.coSimulation if kind == "cs" else self.md.modelExchange).modelIdentifier
        self.name = name or unique_name()
        self.t = start_time
        self.early_return = early_return
        if self.fmi3:
            from fmpy.fmi3 import FMU3Model, FMU3Slave

            self.log = []
            cls = FMU3Slave if kind == "cs" else FMU3Model
            self.fmu = cls(
                guid=self.md.guid,
                unzipDirectory=fmu_dir,
                modelIdentifier=ident,
                instanceName=self.name,
            )
            kw = dict(earlyReturnAllowed=early_return) if kind == "cs" else {}
            self.fmu.instantiate(loggingOn=logging, logMessage=self._logger3, **kw)
            if init:
                self.fmu.enterInitializationMode(startTime=start_time)
        else:
            from fmpy.fmi2 import FMU2Model, FMU2Slave

            self.log = LOGS.setdefault(self.name, [])
            del self.log[:]
            cls = FMU2Slave if kind == "cs" else FMU2Model
            self.fmu = cls(
                guid=self.md.guid,
                unzipDirectory=fmu_dir,
                modelIdentifier=ident,
                instanceName=self.name,
            )
            self._cb = fmi2_callbacks()  # the FMU keeps a pointer to it
            self.fmu.instantiate(loggingOn=logging, callbacks=self._cb)
            if init:
                self.fmu.setupExperiment(startTime=start_time)
                self.fmu.enterInitializationMode()
        for k, v in params.items():
            self.set(k, v)

    def _logger3(self, env, status, category, message):
        self.log.append((status, category.decode(), message.decode()))

    # -- values ---------------------------------------------------------------------------------
    def _real(self, name):
        return self.types[name] in ("Real", "Float64")

    def set(self, name, value):
        vr = [self.vr[name]]
        if self.fmi3:
            (self.fmu.setFloat64 if self._real(name) else self.fmu.setInt64)(vr, [value])
        else:
            (self.fmu.setReal if self._real(name) else self.fmu.setInteger)(vr, [value])

    def get(self, name):
        vr = [self.vr[name]]
        if self.fmi3:
            return (self.fmu.getFloat64 if self._real(name) else self.fmu.getInt64)(vr)[0]
        return (self.fmu.getReal if self._real(name) else self.fmu.getInteger)(vr)[0]

    def values(self, names):
        return [self.get(n) for n in names]

    def outputs(self):
        """Every output, in the table's order."""
        return self.values(self.outputs_names)

    def messages(self, status=None):
        return [m for s, _, m in self.log if status is None or s == status]

    def errors(self):
        return self.messages(ERROR)

    # -- Co-Simulation --------------------------------------------------------------------------
    def exit(self):
        return status_of(self.fmu.exitInitializationMode)

    def step(self, h):
        """One doStep from self.t; returns the status (FMI 3.0: and the four flags
        eventHandlingNeeded, terminateSimulation, earlyReturn, lastSuccessfulTime) and advances
        self.t after an OK step that did not ask to terminate."""
        from fmpy.fmi1 import FMICallException

        if self.fmi3:
            try:
                flags = self.fmu.doStep(self.t, h, noSetFMUStatePriorToCurrentPoint=False)
            except FMICallException as e:
                return e.status, None
            if not flags[1]:
                self.t += h
            return OK, flags
        status = status_of(lambda: self.fmu.doStep(self.t, h))
        if status == OK:
            self.t += h
        return status, None

    def step_flags(self, h):
        """One doStep from self.t that also reads what the FMU answers beside the status when
        that is Discard or worse (fmpy raises then): FMI 3.0 (status, the four flags), by the
        binary's fmi3DoStep; FMI 2.0 (status, (fmi2Terminated, fmi2LastSuccessfulTime)).
        self.t moves as in step()."""
        if not self.fmi3:
            from fmpy.fmi2 import fmi2LastSuccessfulTime

            status, _ = self.step(h)
            flags = (
                bool(self.fmu.getBooleanStatus(TERMINATED)),
                self.fmu.getRealStatus(fmi2LastSuccessfulTime),
            )
            return status, flags
        event, terminate, early = ctypes.c_bool(), ctypes.c_bool(), ctypes.c_bool()
        last = ctypes.c_double()
        status = self.fmu.dll.fmi3DoStep(
            self.fmu.component,
            ctypes.c_double(self.t),
            ctypes.c_double(h),
            ctypes.c_bool(False),
            ctypes.byref(event),
            ctypes.byref(terminate),
            ctypes.byref(early),
            ctypes.byref(last),
        )
        if status == OK and not terminate.value:
            self.t += h
        return status, (event.value, terminate.value, early.value, last.value)

    def reset(self, start_time=0.0):
        """fmi2Reset/fmi3Reset, then back into initialisation mode at start_time; returns the
        status of the reset."""
        status = status_of(self.fmu.reset)
        if self.fmi3:
            self.fmu.enterInitializationMode(startTime=start_time)
        else:
            self.fmu.setupExperiment(startTime=start_time)
            self.fmu.enterInitializationMode()
        self.t = start_time
        return status

    # -- FMU state (either version's spelling) -------------------------------------------------
    def get_state(self):
        return self.fmu.getFMUState() if self.fmi3 else self.fmu.getFMUstate()

    def set_state(self, state):
        return (self.fmu.setFMUState if self.fmi3 else self.fmu.setFMUstate)(state)

    def serialize(self, state):
        return (self.fmu.serializeFMUState if self.fmi3 else self.fmu.serializeFMUstate)(state)

    def deserialize(self, blob):
        return (self.fmu.deserializeFMUState if self.fmi3 else self.fmu.deSerializeFMUstate)(blob)

    def free_state(self, state):
        return (self.fmu.freeFMUState if self.fmi3 else self.fmu.freeFMUstate)(state)

    def close(self):
        try:
            self.fmu.terminate()
        except Exception:
            pass
        self.fmu.freeInstance()
        if not self.fmi3:
            LOGS.pop(self.name, None)


def extracted(fmu, tmp_path_factory, name="fmu"):
    """The FMU unzipped into a fresh folder of the session's temporary tree."""
    d = tmp_path_factory.mktemp(name)
    with zipfile.ZipFile(fmu) as z:
        z.extractall(d)
    return d


# -- the test programs --------------------------------------------------------------------------


def program_env(base=None) -> dict:
    """The environment of a test program (tests/programs, tests/reliability): base (default
    this process's), with PYTHONPATH tests/ alone, so that the programs import the harnesses by
    name and nothing of the caller's PYTHONPATH reaches them."""
    return dict(os.environ if base is None else base, PYTHONPATH=str(TESTS))


def run_program(name, *args, cwd=None, timeout=300, env=None, python=()) -> dict:
    """Run tests/programs/NAME.py ARGS in a child process (an FMU's Python must not meet this
    process's tavmodel, and a crash must not end the session); returns the JSON of its last
    `RESULT ` line, asserting it exited 0. env: the program's environment (program_env's by
    default); python: the interpreter's options."""
    proc = subprocess.run(
        [sys.executable, *python, str(PROGRAMS / f"{name}.py"), *map(str, args)],
        capture_output=True,
        text=True,
        timeout=timeout,
        cwd=cwd,
        env=program_env() if env is None else env,
    )
    assert proc.returncode == 0, (
        f"{name}: rc = {proc.returncode}\n{proc.stdout[-4000:]}\n{proc.stderr[-4000:]}"
    )
    lines = [x for x in proc.stdout.splitlines() if x.startswith("RESULT ")]
    assert lines, f"{name}: no RESULT line\n{proc.stdout[-4000:]}\n{proc.stderr[-4000:]}"
    return json.loads(lines[-1][len("RESULT ") :])


def result(payload):
    """A test program's answer: one `RESULT {json}` line on stdout."""
    print("RESULT " + json.dumps(payload), flush=True)
