"""pythonfmu3 entry script of build/fmi3/TAV.fmu (FMI 3.0). Its file name must differ from every
other Python FMU's entry script loaded in the same process (they share one interpreter and its
module cache: https://github.com/NTNU-IHB/PythonFMU/issues/36 for pythonfmu; none found for
pythonfmu3). pythonfmu3 finds the slave class by searching this file's text for a class
statement whose bases name Fmi3Slave (so never write one in a comment or docstring here; no
upstream issue found); the slave itself lives in tav_slave_fmi3."""

from pythonfmu3 import Fmi3Slave

from fmu_src import tav_slave_fmi3


class TAV(tav_slave_fmi3.Tav3Slave, Fmi3Slave):
    """Trans-atmospheric vehicle: inputs eta, Lambda; see documentation/index.html.

    The FMI 3.0 Co-Simulation instance pythonfmu3 creates; everything is tav_slave_fmi3.Tav3Slave's
    (the FMI layer) and its composed tav_logic.TavLogic's (the model).
    """
