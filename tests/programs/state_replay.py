"""An FMU state taken mid-flight, restored four ways, the same steps replayed (TAV.fmu, FMI 2.0
or 3.0, pythonfmu or native).

    python state_replay.py FMU_DIR CONFIG_JSON

CONFIG: {"params": start values, "steps": communication step sizes, "k": the step after which
the state is taken, "changes": {step index: {input: value}} set before that step,
"state_after_change": the inputs of step k set before the state is taken}. The replays: the
state set on its own instance, set again, its serialized bytes deserialized and set, and the
bytes set into a fresh instance of the same parameters. Prints RESULT {"names": the outputs,
"head", "reference": rows [status, outputs...] before and after the state, "at_k": the outputs
when it was taken, "restored": {replay: outputs right after the restore}, "replays": {replay:
rows}, "blob_size", "errors": the error messages logged}.
"""

import json
import sys

from fmu_harness import OK, Instance, result

fmu_dir, cfg = sys.argv[1], json.loads(sys.argv[2])
hs, k = cfg["steps"], cfg["k"]
changes = {int(i): v for i, v in cfg["changes"].items()}


def run(s, first, last):
    rows = []
    for i in range(first, last):
        for name, value in changes.get(i, {}).items():
            s.set(name, value)
        status, _ = s.step(hs[i])
        rows.append([status] + s.outputs())
    return rows


def fresh():
    s = Instance(fmu_dir, **cfg["params"])
    assert s.exit() == OK
    return s


a = fresh()
head = run(a, 0, k)
if cfg.get("state_after_change"):  # the state must carry inputs set before it was taken
    for name, value in changes.pop(k).items():
        a.set(name, value)
at_k, t_k = a.outputs(), a.t
state = a.get_state()
blob = a.serialize(state)
reference = run(a, k, len(hs))

restored, replays, states = {}, {}, [(a, state)]
for key in ("set", "set-again", "deserialized", "fresh-instance"):
    s = a
    if key == "deserialized":
        st = a.deserialize(blob)
        states.append((a, st))
    elif key == "fresh-instance":
        s = b = fresh()
        st = b.deserialize(blob)
        states.append((b, st))
    else:
        st = state
    s.set_state(st)
    s.t = t_k
    restored[key] = s.outputs()
    replays[key] = run(s, k, len(hs))
errors = a.errors() + b.errors()
for s, st in states:
    s.free_state(st)
a.close()
b.close()
result(
    {
        "names": a.outputs_names,
        "head": head,
        "reference": reference,
        "at_k": at_k,
        "restored": restored,
        "replays": replays,
        "blob_size": len(blob),
        "errors": errors,
    }
)
