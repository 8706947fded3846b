"""A minimal master of Propulsion.fmu on fmpy's FMU2Slave, for tests/fmu/test_propulsion.py.

    python propulsion_master.py Propulsion.fmu SCENARIOS.json

At each communication point it sets the inputs, reads the outputs (direct feedthrough: the same
point), then steps; time accumulates as t += h, as masters do. Each call's status is the
exception's, else the worst status logged during it. Then: an FMU state taken before a cut-off
and restored after it (in place, and serialised into a fresh instance), and 120 instances in
one process. Prints one line `RESULT {json}`.
"""

import json
import sys

from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave

from fmu_harness import LOGS, fmi2_callbacks

fmu_path = sys.argv[1]
with open(sys.argv[2]) as f:
    scenarios = json.load(f)
md = read_model_description(fmu_path)
vr = {v.name: v.valueReference for v in md.modelVariables}
unzipped = extract(fmu_path)
cb = fmi2_callbacks()


def call(f, *args):
    """(status, value, messages) of f, a method of an FMU2Slave: the exception's status, else
    the worst one the instance logged during the call."""
    log = LOGS.setdefault(f.__self__.instanceName, [])
    n = len(log)
    try:
        value = f(*args)
        status = max([s for s, _, _ in log[n:]], default=0)
    except FMICallException as e:
        value, status = None, e.status
    return status, value, [m for _, _, m in log[n:]]


def outputs(s):
    eta, cutoff_time = s.getReal([vr["eta"], vr["cutoff_time"]])
    return {"eta": eta, "cutoff": s.getInteger([vr["cutoff"]])[0], "cutoff_time": cutoff_time}


def slave(name, logging_on=False):
    s = FMU2Slave(
        guid=md.guid, unzipDirectory=unzipped, modelIdentifier="Propulsion", instanceName=name
    )
    s.instantiate(loggingOn=logging_on, callbacks=cb)
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    return s


results = {}
for name, sc in scenarios.items():
    s = slave(name, logging_on=True)
    for k, v in sc["params"].items():
        s.setReal([vr[k]], [float(v)])
    init = call(s.exitInitializationMode)
    rec = {"init": init[0], "init_log": init[2], "points": []}
    t, h = 0.0, sc["h"]
    for point in sc["points"]:
        sets = [call(s.setReal, [vr[k]], [float(v)]) for k, v in point]
        out = outputs(s)
        out["t"] = t
        out["set_status"] = [x[0] for x in sets]
        out["set_log"] = [m for x in sets for m in x[2]]
        step = call(s.doStep, t, h)
        out["step_status"], out["step_log"] = step[0], step[2]
        rec["points"].append(out)
        t += h
    s.terminate()
    s.freeInstance()
    results[name] = rec


def engine(name):
    """An instance that cuts off at upsilon 7."""
    s = slave(name)
    s.setReal([vr["upsilon_cutoff"]], [7.0])
    s.exitInitializationMode()
    return s


# FMU state: taken before the cut-off, restored after it (in place and, serialised, into a
# fresh instance): the engine burns again from there
A = engine("A")
A.setReal([vr["upsilon"]], [6.0])
A.doStep(0.0, 0.5)
state = A.getFMUstate()
blob = A.serializeFMUstate(state)
A.setReal([vr["upsilon"]], [8.0])
A.doStep(0.5, 0.5)
after = outputs(A)
A.setFMUstate(state)
restored = outputs(A)
B = engine("B")
B.setFMUstate(B.deSerializeFMUstate(blob))
fresh = outputs(B)
B.setReal([vr["upsilon"]], [8.0])
fresh_pending = outputs(B)
results["state"] = {
    "after": after,
    "restored": restored,
    "fresh": fresh,
    "fresh_pending": fresh_pending,
}

# many instances in one process (the KEEP_ALIVE trick)
for i in range(120):
    s = slave(f"many{i}")
    s.exitInitializationMode()
    s.doStep(0.0, 0.1)
    s.terminate()
    s.freeInstance()
results["instances"] = 120
print("RESULT " + json.dumps(results), flush=True)
