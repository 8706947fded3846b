"""The native TAV.fmu in OSP's libcosim (libcosimpy), 0.05 tau steps, until a time.

    python libcosim_last_values.py FMU START_JSON UNTIL_S

Prints RESULT {"ok", "upsilon", "Delta", "tau", "event_time"}: the last values observed.
"""

import json
import sys

from fmpy import read_model_description
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy.CosimSlave import CosimLocalSlave

fmu, start, until_s = sys.argv[1], json.loads(sys.argv[2]), float(sys.argv[3])
var = {v.name: v for v in read_model_description(fmu).modelVariables}
ex = CosimExecution.from_step_size(step_size=50_000_000)  # 0.05 tau
i = ex.add_local_slave(CosimLocalSlave(fmu_path=fmu, instance_name="tav"))
obs = CosimObserver.create_last_value()
ex.add_observer(obs)
for k, val in start.items():
    if var[k].type == "Real":
        ex.real_initial_value(i, var[k].valueReference, float(val))
    else:
        ex.integer_initial_value(i, var[k].valueReference, int(val))
ok = ex.simulate_until(int(until_s * 1e9))
names = ["upsilon", "Delta", "tau", "event_time"]
vals = obs.last_real_values(i, [var[n].valueReference for n in names])
print("RESULT " + json.dumps({"ok": bool(ok), **dict(zip(names, vals))}), flush=True)
