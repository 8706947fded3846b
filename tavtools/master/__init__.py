"""The compiled master loop: FMI 2.0 Co-Simulation flights at the component's speed.

fmpy's simulate_fmu spends about 10 us of Python on every communication step; the native
TAV.fmu steps in 0.05-0.6 us. This package runs fmpy's loop (the same communication points,
inputs and stop, so the same rows bit for bit) in C (loop_fmi2.c, built on first use by
tavtools.master.build) and keeps one instance per process, reset between flights
(tavtools.master.loop.Master). tav simulate and tav sweep fly through it by default and fall
back to fmpy's loop, with one warning line, where it cannot be built or the FMU is not FMI 2.0
Co-Simulation (`--master fmpy` asks for fmpy's loop).
"""

from .build import MasterUnavailable, library
from .loop import FlightError, Flown, Interrupted, Master

__all__ = ["FlightError", "Flown", "Interrupted", "Master", "MasterUnavailable", "library"]
