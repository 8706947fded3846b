"""A Python exception in the probe slave (u = 13 raises in doStep): fmi2Fatal, then every call on
that instance refused (fmi2Error; fmi2Fatal for fmi2DoStep), a healthy instance beside it; five
rounds, for tests/fmu/test_shim.py.

    python fatal_master.py FMU_DIR MODEL_ID
"""

import sys

from fmpy import read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave

fmu_dir, model_id = sys.argv[1], sys.argv[2]
guid = read_model_description(fmu_dir + "/modelDescription.xml").guid


def status(call, *args):
    try:
        call(*args)
    except FMICallException as exc:
        return exc.status
    return 0


def new(name):
    s = FMU2Slave(guid=guid, unzipDirectory=fmu_dir, modelIdentifier=model_id, instanceName=name)
    s.instantiate(loggingOn=False)
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    return s


for i in range(5):  # repeated: freeing a dead instance must stay safe
    s = new(f"fatal{i}")
    s.setReal([1], [13.0])
    print("STEP13", status(s.doStep, 0.0, 0.1), flush=True)
    print("GETREAL", status(s.getReal, [2]), flush=True)
    print("SETREAL", status(s.setReal, [1], [1.0]), flush=True)
    print("DOSTEP", status(s.doStep, 0.1, 0.1), flush=True)
    print("TERMINATE", status(s.terminate), flush=True)
    s.freeInstance()
    h = new(f"healthy{i}")
    h.setReal([1], [2.0])
    h.doStep(0.0, 0.5)
    print("HEALTHY", h.getReal([2])[0], flush=True)
    h.terminate()
    h.freeInstance()
print("END", flush=True)
