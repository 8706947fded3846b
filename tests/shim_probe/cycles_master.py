"""N instantiate/free cycles of the shimmed probe FMU in one process, for tests/fmu/test_shim.py.

python cycles_master.py FMU_DIR MODEL_ID N
"""

import sys

from fmpy import read_model_description
from fmpy.fmi2 import FMU2Slave

fmu_dir, model_id, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
guid = read_model_description(fmu_dir + "/modelDescription.xml").guid
for i in range(n):
    s = FMU2Slave(guid=guid, unzipDirectory=fmu_dir, modelIdentifier=model_id, instanceName=f"c{i}")
    s.instantiate(loggingOn=False)
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    s.setReal([1], [float(i % 5)])
    s.doStep(0.0, 1.0)
    assert s.getReal([2]) == [float(i % 5)], (i, s.getReal([2]))
    s.terminate()
    s.freeInstance()
print("CYCLES", n, flush=True)
