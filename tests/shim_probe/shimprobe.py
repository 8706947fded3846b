"""Probe slave for tests/fmu/test_shim.py (built into an FMU by the tests).

It exercises the status contract of the C shim (fmu_src/shim/shim_fmi2.c):
refusals are reported with ``self.log(..., Fmi2Status.error)`` and never by
raising; the only exception raised on purpose (u == 13 in do_step) tests the
fatal path.  All code lives in this one file on purpose (see the pythonfmu
thin-entry-script trap in the shim tests).
"""

import math

from pythonfmu import Fmi2Causality, Fmi2Initial, Fmi2Slave, Fmi2Variability, Real
from pythonfmu.enums import Fmi2Status


class ShimProbe(Fmi2Slave):
    author = "tav"
    description = "Probe slave for the fmi2 status shim"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.p = 1.0
        self._u = 0.0
        self.x = 0.0
        self.register_variable(
            Real("p", causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed)
        )
        self.register_variable(
            Real("u", causality=Fmi2Causality.input, getter=lambda: self._u, setter=self._set_u)
        )
        self.register_variable(
            Real(
                "x",
                causality=Fmi2Causality.output,
                initial=Fmi2Initial.exact,
                variability=Fmi2Variability.continuous,
            )
        )

    def _set_u(self, value):
        value = float(value)
        if math.isnan(value) or value < 0.0:
            self.log(f"u = {value} is outside [0, inf)", Fmi2Status.error)
            return
        self._u = value
        self.log(f"probe info: u = {value} accepted", Fmi2Status.ok)

    def setup_experiment(self, start_time, stop_time, tolerance):
        # info-level message; the "%%" and "%d" check that the shim forwards the
        # text verbatim and never uses it as a printf format
        self.log("probe info: setup_experiment called (100%% %d literal)", Fmi2Status.ok)

    def exit_initialization_mode(self):
        if self.p < 0.0:
            self.log(f"p = {self.p} must be >= 0", Fmi2Status.error)

    def do_step(self, current_time, step_size):
        if self._u == 13.0:
            raise RuntimeError("probe: u == 13 raises on purpose")
        if self._u == 7.0:
            self.log("probe: u == 7 refuses the step", Fmi2Status.error)
            return True
        self.x += step_size * self._u
        # pythonfmu maps False to fmi2Discard: the slave wants to terminate
        return self.x <= 100.0
