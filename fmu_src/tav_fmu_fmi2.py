"""pythonfmu entry script of TAV.fmu: kept tiny, since the wrapper re-reads and runs it for
every instance. The slave lives in tav_slave_fmi2."""

from fmu_src import tav_slave_fmi2
from fmu_src.tav_slave_fmi2 import TAV  # noqa: F401  (the wrapper looks the class up in this module)

# The wrapper releases this script's globals once too often; an extra reference keeps
# instance-heavy runs (sweeps, many instantiate/free cycles) from crashing.
# (No upstream issue found for this crash; the nearest, a second instantiation crashing,
# is https://github.com/NTNU-IHB/PythonFMU/pull/213, a different cause.)
tav_slave_fmi2.KEEP_ALIVE.append(globals())
