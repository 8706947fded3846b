"""pythonfmu entry script of Propulsion.fmu: kept tiny (the wrapper re-reads and runs it for every
instance) and named apart from TAV's (two FMUs from scripts of one name crash one process:
they share one interpreter, https://github.com/NTNU-IHB/PythonFMU/issues/36 and
https://github.com/NTNU-IHB/PythonFMU/issues/228)."""

from fmu_src import propulsion_slave_fmi2
from fmu_src.propulsion_slave_fmi2 import Propulsion  # noqa: F401  (the wrapper looks the class up here)

# The wrapper releases this script's globals once too often; an extra reference keeps
# instance-heavy runs from crashing.
# (No upstream issue found for this crash; the nearest, a second instantiation crashing,
# is https://github.com/NTNU-IHB/PythonFMU/pull/213, a different cause.)
propulsion_slave_fmi2.KEEP_ALIVE.append(globals())
