"""Several TAV.fmu instances in one process, stepped in turn, or one of them alone.

    python alternating.py FMU_DIR CONFIGS_JSON STEPS_JSON WHICH

CONFIGS: a list of start values, one per instance; STEPS: the communication step sizes;
WHICH: "alternate" (every instance, one step each in turn) or the index of a solo run. An
instance whose step does not succeed, or asks to terminate, is not stepped again. Prints
RESULT {index: rows [status, outputs...]}.
"""

import json
import sys

from fmu_harness import OK, Instance, result

fmu_dir, cfgs, hs, which = (
    sys.argv[1],
    json.loads(sys.argv[2]),
    json.loads(sys.argv[3]),
    sys.argv[4],
)
chosen = list(range(len(cfgs))) if which == "alternate" else [int(which)]
inst = {}
for i in chosen:
    inst[i] = Instance(fmu_dir, name=f"tav{i}", **cfgs[i])
    assert inst[i].exit() == OK
rec = {i: [] for i in chosen}
live = set(chosen)
for h in hs:
    for i in chosen:
        if i in live:
            status, flags = inst[i].step(h)
            rec[i].append([status] + inst[i].outputs())
            if status != OK or (flags is not None and flags[1]):  # FMI 3.0 terminateSimulation
                live.discard(i)
for s in inst.values():
    s.close()
result({str(i): r for i, r in rec.items()})
