"""A do-nothing slave with TAV's interface: the per-step floor set by fmpy and pythonfmu.

It is TAV's FMI layer (same variables, getters, XML, shim: tav_slave_fmi2.TAV on
tavfmi.slave_fmi2) with the physics taken out of its model."""

from fmu_src.tav_logic import TavLogic
from fmu_src.tav_slave_fmi2 import TAV


class FloorModel(TavLogic):
    def set_inputs(self, pairs):
        for name, value in pairs:
            setattr(self, name, value)

    def step(self, current_time, step_size):
        return True


class Floor(TAV):
    def make_model(self):
        return FloorModel(self.log_error, self.log_warning, self.log_event)


KEEP_ALIVE = []
