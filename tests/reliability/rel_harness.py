"""Shared by the reliability workers (run in child processes, never imported by pytest itself).

One FMU2Slave instance per `Instance`, always with the callbacks of tests/fmu_harness.py: one
Python logger for the whole process (fmpy's logger proxy has a single global target), kept
alive, filing each message under its instance's name in the instance's `log`.

Statuses: fmpy returns the status of a call up to fmi2Warning and raises FMICallException
(`.status`) for Discard and worse; `Instance.call` turns both into an int. The raw fmi2* wrappers
are used where fmpy's convenience methods drop the return value (doStep, setReal), so Warning is
seen too.
"""

import math
import os

from fmpy import read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave, fmi2False, fmi2Integer, fmi2Real, fmi2ValueReference

from fmu_harness import (  # noqa: F401
    DISCARD,
    ERROR,
    FATAL,
    LOGS,
    OK,
    TERMINATED,
    WARNING,
    fmi2_callbacks,
)


def rss_bytes():
    """Resident set size of this process, from /proc/self/statm (pages)."""
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


class Model:
    """An extracted FMU: model description, value references, variable groups."""

    def __init__(self, fmu_dir):
        self.dir = str(fmu_dir)
        self.md = read_model_description(self.dir)
        self.id = self.md.coSimulation.modelIdentifier
        self.vars = {v.name: v for v in self.md.modelVariables}
        mv = self.md.modelVariables
        # every Real that is not a parameter: outputs, calculated parameters, inputs
        self.reals = [v.name for v in mv if v.type == "Real" and v.causality != "parameter"]
        self.real_vr = [self.vars[n].valueReference for n in self.reals]
        self.outputs = [v.name for v in mv if v.causality == "output"]
        self.ints = [v.name for v in mv if v.type == "Integer" and v.causality == "output"]
        self.int_vr = [self.vars[n].valueReference for n in self.ints]


_COUNTER = [0]


class Instance:
    def __init__(self, model, name=None, logging_on=True):
        _COUNTER[0] += 1
        self.model = model
        self.name = name or f"i{_COUNTER[0]}"
        self.log = LOGS.setdefault(self.name, [])
        del self.log[:]
        self.fmu = FMU2Slave(
            guid=model.md.guid,
            unzipDirectory=model.dir,
            modelIdentifier=model.id,
            instanceName=self.name,
        )
        self._cb = fmi2_callbacks()  # the FMU keeps a pointer to it for the instance's life
        self.fmu.instantiate(loggingOn=logging_on, callbacks=self._cb)
        self.alive = True

    # -- calls returning (status, messages logged during the call) ----------------------------
    def call(self, fn, *args):
        n = len(self.log)
        try:
            res = fn(*args)
            status = res if isinstance(res, int) else OK
        except FMICallException as e:
            status = e.status
        return status, self.log[n:]

    def set(self, name, value):
        v = self.model.vars[name]
        vr = (fmi2ValueReference * 1)(v.valueReference)
        f = self.fmu
        if v.type == "Integer":
            return self.call(f.fmi2SetInteger, f.component, vr, 1, (fmi2Integer * 1)(int(value)))
        return self.call(f.fmi2SetReal, f.component, vr, 1, (fmi2Real * 1)(float(value)))

    def set_vr(self, vr, kind, value):
        """fmi2SetReal/fmi2SetInteger on a raw value reference (unknown ones included)."""
        f = self.fmu
        vrs = (fmi2ValueReference * 1)(int(vr))
        if kind == "Integer":
            return self.call(f.fmi2SetInteger, f.component, vrs, 1, (fmi2Integer * 1)(int(value)))
        return self.call(f.fmi2SetReal, f.component, vrs, 1, (fmi2Real * 1)(float(value)))

    def do_step(self, t, h):
        f = self.fmu
        return self.call(f.fmi2DoStep, f.component, float(t), float(h), fmi2False)

    def setup(self, start=0.0):
        return self.call(self.fmu.setupExperiment, None, start)

    def enter(self):
        return self.call(self.fmu.enterInitializationMode)

    def exit(self):
        return self.call(self.fmu.exitInitializationMode)

    def terminated(self):
        try:
            return bool(self.fmu.getBooleanStatus(TERMINATED))
        except FMICallException as e:
            return f"status {e.status}"

    def reals(self):
        """All non-parameter Reals (outputs, calculated parameters, inputs) and the Integer
        outputs; a failing get is reported as None."""
        try:
            r = self.fmu.getReal(self.model.real_vr)
        except FMICallException:
            r = None
        try:
            i = self.fmu.getInteger(self.model.int_vr)
        except FMICallException:
            i = None
        return r, i

    def get(self, name):
        v = self.model.vars[name]
        if v.type == "Integer":
            return self.fmu.getInteger([v.valueReference])[0]
        return self.fmu.getReal([v.valueReference])[0]

    def close(self):
        if self.alive:
            self.alive = False
            try:
                self.fmu.terminate()
            except FMICallException:
                pass
            self.fmu.freeInstance()
        LOGS.pop(self.name, None)


def finite(values):
    return values is not None and all(math.isfinite(x) for x in values)
