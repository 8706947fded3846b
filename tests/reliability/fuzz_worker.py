"""Serve generated cases against TAV.fmu with FMU2Slave, one after the other, in this process.

    python fuzz_worker.py FMU_DIR

stdin: one JSON case per line (NaN and +-Infinity as Python's json writes them). stdout: one
JSON line per case, flushed as soon as the case is done. The parent (tests/fmu/test_reliability.py)
sends a case, waits for its line and sends the next, so one worker process serves a whole batch
cheaply while a crash of this process loses only the case it was running: the parent sees EOF
instead of a line, counts a crash and starts a new worker. The FMU may print to fd 1 (pythonfmu
and Python code in the FMU can): fd 1 is pointed at stderr and the answers go to a private copy
of the original stdout.

A "run" case:
    {"id": 7, "kind": "run", "start": 0.0,
     "pre":  [[name, value], ...],   # set after fmi2Instantiate (instantiated state)
     "init": [[name, value], ...],   # set in initialisation mode
     "ops":  [["step", h] | ["set", name, value] | ["setvr", vr, "Real"|"Integer", value], ...]}
It answers {"id", "names" (of the reals), "calls": [[label, status, messages, reals, ints,
terminated], ...]}: one row per FMI call, with the status (the return value, or
FMICallException.status), the messages logged during the call ([status, category, text]),
every non-parameter Real and the Integer outputs read right after the call (None in
fmi2Instantiated, where FMI 2.0 allows no get, or if the get failed), and fmi2Terminated after
a doStep.
The master's time advances by h only after a doStep answering OK or Warning, as a master's does.

An "abort" case kills this process (os.abort): the parent's check that it counts crashes.

A "rollback" case: "init" and "ops" with also ["get", slot], ["restore", slot],
["ser", slot, blob], ["deser", blob], ["fresh", blob] (a new instance with the same parameters
that takes the serialised state) and ["bad", how] (the current state serialised, corrupted as
`how` says (CORRUPTIONS, on the bytes), deserialised and set: it must be refused and change
nothing). Every set and step since the initialisation that leads to the
current state is its "path"; the worker replays each path that ended a segment (the run up to
the next restore) on a fresh instance without any FMU state and compares statuses and all
outputs with == (on their JSON text: exact floats, NaN-safe). It answers {"id", "steps",
"restores", "mismatches", "nonfinite", "terminated_after_restore", "state_calls"}.
"""

import json
import os
import sys
import time
import traceback

from fmpy.fmi1 import FMICallException
from rel_harness import OK, WARNING, Instance, Model, finite


def run_case(model, case):
    calls = []
    inst = Instance(model)

    def rec(label, result, step=False, read=True):
        status, msgs = result
        r, i = inst.reals() if read else (None, None)
        calls.append([label, status, msgs, r, i, inst.terminated() if step else None])
        return status

    try:
        # fmi2Instantiated: FMI 2.0 allows no fmi2GetReal there (the native FMU refuses it)
        calls.append(["instantiate", OK, list(inst.log), None, None, None])
        for name, value in case.get("pre", []):
            rec(f"pre:{name}", inst.set(name, value), read=False)
        t = case.get("start", 0.0)
        rec("setup", inst.setup(t), read=False)
        rec("enter", inst.enter())
        for name, value in case.get("init", []):
            rec(f"init:{name}", inst.set(name, value))
        rec("exit", inst.exit())
        for k, op in enumerate(case["ops"]):
            if op[0] == "step":
                st = rec(f"{k}:step", inst.do_step(t, op[1]), step=True)
                if st in (OK, WARNING):
                    t += op[1]
            elif op[0] == "set":
                rec(f"{k}:set:{op[1]}", inst.set(op[1], op[2]))
            else:  # a raw value reference, possibly unknown or of the wrong type
                rec(f"{k}:setvr:{op[1]}:{op[2]}", inst.set_vr(op[1], op[2], op[3]))
    finally:
        inst.close()
    return {"id": case["id"], "names": model.reals, "calls": calls}


def _same(a, b):
    return json.dumps(a) == json.dumps(b)  # exact (repr of floats), NaN-safe


#: how a serialised state is corrupted: as arbitrary bytes, whatever the FMU's format (JSON
#: after a flag byte in the pythonfmu FMU, a binary record with a checksum in the native one)
CORRUPTIONS = ["truncate", "onebyte", "garbage", "flip", "zeros", "extended"]


def corrupt(blob, how):
    """A serialised state made invalid."""
    if how == "truncate":
        return blob[: len(blob) // 2]
    if how == "onebyte":
        return blob[:1]
    if how == "garbage":
        return b"\xff\xfe not a state"
    if how == "flip":  # one byte in the middle, all its bits
        i = len(blob) // 2
        return blob[:i] + bytes([blob[i] ^ 0xFF]) + blob[i + 1 :]
    if how == "zeros":
        return bytes(len(blob))
    return blob + b"\0"  # "extended": one byte too many


def bad_restore(inst, how, snap):
    """Serialise the current state, corrupt it, deserialise and set it: [how, deserialize
    status, set status (None if not reached), values unchanged, messages logged]."""
    f = inst.fmu
    state = f.getFMUstate()
    blob = bytes(f.serializeFMUstate(state))
    f.freeFMUstate(state)
    before, n = snap(inst), len(inst.log)
    deser, setst = OK, None
    try:
        bad = f.deSerializeFMUstate(corrupt(blob, how))
    except FMICallException as e:
        deser, bad = e.status, None
    if bad is not None:
        try:
            f.setFMUstate(bad)
            setst = OK
        except FMICallException as e:
            setst = e.status
        try:
            f.freeFMUstate(bad)
        except FMICallException:
            pass
    after = snap(inst)
    return [how, deser, setst, _same(before[1:], after[1:]), inst.log[n:]]


def run_rollback(model, case):
    init = case.get("init", [])
    state_calls = []  # [op, status] of every FMU-state call that did not answer OK

    def fresh():
        inst = Instance(model)
        inst.setup(0.0)
        inst.enter()
        for name, value in init:
            inst.set(name, value)
        inst.exit()
        return inst

    def snap(inst, status=None):
        r, i = inst.reals()
        return [status, r, i]

    def state_call(label, fn, *args):
        try:
            return fn(*args)
        except FMICallException as e:
            state_calls.append([label, e.status])
            raise

    inst = fresh()
    path, t = [], 0.0
    slots, blobs = {}, {}
    segments = []  # (the path at the segment's end, [(path length, record), ...])
    rows = []
    restores = []  # (path, outputs right after the restore, fmi2Terminated then)
    nonfinite = []
    bad_restores = []
    steps = 0

    def check_finite(where, r):
        if not (finite(r[1]) and r[2] is not None):
            nonfinite.append([where, r[1], r[2]])

    check_finite("init", snap(inst))
    for k, op in enumerate(case["ops"]):
        kind = op[0]
        if kind in ("step", "set"):
            if kind == "step":
                status, _ = inst.do_step(t, op[1])
                path.append(["step", t, op[1]])
                if status in (OK, WARNING):
                    t += op[1]
                steps += 1
            else:
                status, _ = inst.set(op[1], op[2])
                path.append(["set", op[1], op[2]])
            r = snap(inst, status)
            check_finite(k, r)
            rows.append((len(path), r))
        elif kind == "get":
            if op[1] in slots:  # FMI: a state passed in is overwritten; here: freed first
                state_call("free", inst.fmu.freeFMUstate, slots[op[1]][0])
            slots[op[1]] = (state_call("get", inst.fmu.getFMUstate), list(path), t)
        elif kind == "bad":  # a corrupted blob: refused, the state and the path unchanged
            bad_restores.append(bad_restore(inst, op[1], snap))
        elif kind == "ser":
            if op[1] in slots:
                state, p, ts = slots[op[1]]
                blobs[op[2]] = (state_call("ser", inst.fmu.serializeFMUstate, state), p, ts)
        else:  # a restore: restore / deser / fresh
            if kind == "restore":
                if op[1] not in slots:
                    continue
                state, p, ts = slots[op[1]]
                state_call("set", inst.fmu.setFMUstate, state)
            else:
                if op[1] not in blobs:
                    continue
                blob, p, ts = blobs[op[1]]
                if kind == "fresh":  # a new instance: the old one's states go with it
                    for state, _, _ in slots.values():
                        inst.fmu.freeFMUstate(state)
                    slots.clear()
                    inst.close()
                    inst = fresh()
                state = state_call("deser", inst.fmu.deSerializeFMUstate, blob)
                state_call("set", inst.fmu.setFMUstate, state)
                inst.fmu.freeFMUstate(state)
            segments.append((list(path), rows))
            rows = []
            path, t = list(p), ts
            r = snap(inst)
            check_finite(k, r)
            restores.append((list(path), r, inst.terminated()))
    segments.append((list(path), rows))
    for state, _, _ in slots.values():
        inst.fmu.freeFMUstate(state)
    inst.close()

    # the references: a fresh instance, no FMU state, runs each path once
    cache = {}

    def reference(p):
        key = json.dumps(p)
        if key not in cache:
            ref = fresh()
            out = [snap(ref)]
            for e in p:
                status, _ = ref.do_step(e[1], e[2]) if e[0] == "step" else ref.set(e[1], e[2])
                out.append(snap(ref, status))
            out.append(ref.terminated())
            ref.close()
            cache[key] = out
        return cache[key]

    mismatches = []
    for p, seg_rows in segments:
        if seg_rows:
            ref = reference(p)
            for n, r in seg_rows:
                if not _same(r, ref[n]):
                    mismatches.append({"path": p[:n], "got": r, "expected": ref[n]})
    terminated_after_restore = []
    for p, r, term in restores:
        ref = reference(p)
        if not _same(r[1:], ref[len(p)][1:]):  # the outputs right after the restore
            mismatches.append({"path": p, "restore": True, "got": r, "expected": ref[len(p)]})
        # fmi2Terminated right after a restore, against the reference at the end of that path
        terminated_after_restore.append([term, ref[-1]])
    return {
        "id": case["id"],
        "steps": steps,
        "restores": len(restores),
        "mismatches": mismatches[:3],
        "n_mismatches": len(mismatches),
        "nonfinite": nonfinite[:3],
        "terminated_after_restore": terminated_after_restore,
        "state_calls": state_calls,
        "bad_restores": bad_restores,
    }


def main():
    out = os.fdopen(os.dup(1), "w")  # the answers; fd 1 (anything the FMU prints) -> stderr
    os.dup2(2, 1)
    model = Model(sys.argv[1])
    for line in sys.stdin:
        if not line.strip():
            continue
        case = json.loads(line)
        t0 = time.perf_counter()
        if case.get("kind") == "abort":  # the parent's self-check of its crash counting
            os.abort()
        try:
            res = (
                run_rollback(model, case)
                if case.get("kind") == "rollback"
                else run_case(model, case)
            )
        except Exception:
            res = {"id": case["id"], "harness_error": traceback.format_exc()}
        res["seconds"] = time.perf_counter() - t0
        out.write(json.dumps(res) + "\n")
        out.flush()


if __name__ == "__main__":
    main()
