"""Instantiate a probe FMU whose script does not compile: fmi2Instantiate returns NULL (three
times), for tests/fmu/test_shim.py.

    python broken_master.py FMU_DIR MODEL_ID
"""

import sys

from fmpy import read_model_description
from fmpy.fmi2 import FMU2Slave

fmu_dir, model_id = sys.argv[1], sys.argv[2]
guid = read_model_description(fmu_dir + "/modelDescription.xml").guid
for i in range(3):
    s = FMU2Slave(
        guid=guid, unzipDirectory=fmu_dir, modelIdentifier=model_id, instanceName=f"broken{i}"
    )
    try:
        s.instantiate(loggingOn=False)
    except Exception as exc:
        print("INSTANTIATE_FAILED", exc, flush=True)
    else:
        print("INSTANTIATED", flush=True)
    s.freeLibrary()
print("END", flush=True)
