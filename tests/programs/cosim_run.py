"""TAV.fmu alone in OSP's libcosim (libcosimpy), fixed step, observed every step.

    python cosim_run.py FMU STOP_NS STEP_NS PARAMS_JSON

libcosim is given the .fmu file (CosimLocalSlave on an unzipped folder segfaults). After the run
a second simulate_until asks for 10 more steps (after a stop the time must not move on).
Prints RESULT {"ok", "ok2", "state", "t_ns", "t_ns_after", "samples": {name: {"t_ns", "step",
"values"}}, "last": {name: value}, "last_event"}.
"""

import json
import sys

from fmpy import read_model_description
from libcosimpy.CosimEnums import CosimVariableType
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy.CosimSlave import CosimLocalSlave

fmu_path, stop_ns, step_ns = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
params = json.loads(sys.argv[4])
md = read_model_description(fmu_path)
var = {v.name: v for v in md.modelVariables}

ex = CosimExecution.from_step_size(step_size=step_ns)
idx = ex.add_local_slave(CosimLocalSlave(fmu_path=fmu_path, instance_name="tav"))
series = CosimObserver.create_time_series()
last = CosimObserver.create_last_value()
assert ex.add_observer(series) and ex.add_observer(last)
for name, value in params.items():
    v = var[name]
    if v.type == "Real":
        assert ex.real_initial_value(idx, v.valueReference, float(value)), name
    else:
        assert ex.integer_initial_value(idx, v.valueReference, int(value)), name
reals = ["upsilon", "Delta", "tau", "event_time"]
for name in reals:
    assert series.start_time_series(idx, var[name].valueReference, CosimVariableType.REAL)

ok = ex.simulate_until(stop_ns)
status = ex.status()
t1 = status.current_time
ok2 = ex.simulate_until(stop_ns + 10 * step_ns) if not ok else None
t2 = ex.status().current_time

n = stop_ns // step_ns + 10
samples = {}
for name in reals:
    # from step 1: libcosimpy trims its sample arrays by counting step numbers equal to 0, which
    # drops one real sample whenever step 0 is among them
    times, steps, values = series.time_series_real_samples(idx, var[name].valueReference, 1, n)
    samples[name] = {"t_ns": list(times), "step": list(steps), "values": list(values)}
res = {
    "ok": bool(ok),
    "ok2": ok2,
    "state": int(status.state),
    "t_ns": t1,
    "t_ns_after": t2,
    "samples": samples,
    "last": dict(zip(reals, last.last_real_values(idx, [var[x].valueReference for x in reals]))),
    "last_event": last.last_integer_values(idx, [var["event"].valueReference])[0],
}
print("RESULT " + json.dumps(res), flush=True)
