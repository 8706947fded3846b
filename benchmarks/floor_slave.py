"""A do-nothing slave with TAV's interface: the per-step floor set by fmpy and pythonfmu.

It is TAV's FMI layer (same variables, getters, XML, shim) with the physics taken out."""
from tav_slave import TavSlave


class Floor(TavSlave):
    def set_input(self, name, value):
        setattr(self, name, value)

    def do_step(self, current_time, step_size):
        return True


KEEP_ALIVE = []
