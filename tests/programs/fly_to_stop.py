"""Fly TAV.fmu (FMI 2.0 or 3.0) with constant steps until a step does not succeed, and report
the last status and the outputs then.

    python fly_to_stop.py FMU_DIR PARAMS_JSON H

Prints RESULT {"status": of the last step, "t": the master's time then, "outputs": {name:
value}, "terminated": fmi2Terminated (FMI 2.0) or terminateSimulation (FMI 3.0),
"last_successful_time": fmi2LastSuccessfulTime or lastSuccessfulTime}.
"""

import json
import sys

from fmu_harness import OK, TERMINATED, Instance, result

fmu_dir, params, h = sys.argv[1], json.loads(sys.argv[2]), float(sys.argv[3])
s = Instance(fmu_dir, **params)
assert s.exit() == OK
status, flags = OK, None
while status == OK and s.t < 1e4:
    status, flags = s.step(h)
    if flags is not None and flags[1]:  # FMI 3.0: terminateSimulation
        break
if s.fmi3:
    terminated, last = bool(flags[1]), flags[3]
else:
    from fmpy.fmi2 import fmi2LastSuccessfulTime

    terminated = bool(s.fmu.getBooleanStatus(TERMINATED))
    last = s.fmu.getRealStatus(fmi2LastSuccessfulTime)
out = dict(zip(s.outputs_names, s.outputs()))
s.close()
result(
    {
        "status": status,
        "t": s.t,
        "outputs": out,
        "terminated": terminated,
        "last_successful_time": last,
    }
)
