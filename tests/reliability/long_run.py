"""A long run of TAV.fmu in this process: N communication steps through the raw FMI calls.

    python long_run.py FMU_DIR N H PARAMS_JSON EVERY SCHEDULE_JSON

Each step does what a master does: fmi2SetReal(eta) (the value of SCHEDULE, [[i, eta], ...],
from step i on), fmi2DoStep t_i = i H -> (i + 1) H (the master's time computed, not
accumulated), fmi2GetReal of every Real output. The outputs are kept every EVERY steps and
RSS (/proc/self/statm) at fixed checkpoints. Prints
RESULT {"samples": [[i, tau, upsilon, Delta, mass_ratio, event_time], ...], "rss": {i: bytes},
"statuses": {status: count}, "seconds": s, "us_per_step": us}.
"""

import ctypes
import json
import sys
import time

from rel_harness import Instance, Model, rss_bytes


def main():
    fmu_dir, n, h, params, every, schedule = (
        sys.argv[1],
        int(sys.argv[2]),
        float(sys.argv[3]),
        json.loads(sys.argv[4]),
        int(sys.argv[5]),
        json.loads(sys.argv[6]),
    )
    model = Model(fmu_dir)
    inst = Instance(model, name="long", logging_on=False)
    inst.setup(0.0)
    inst.enter()
    for name, value in params.items():
        status, msgs = inst.set(name, value)
        assert status == 0, (name, value, msgs)
    status, msgs = inst.exit()
    assert status == 0, msgs
    f = inst.fmu
    lib = f.dll
    do_step, set_real, get_real = lib.fmi2DoStep, lib.fmi2SetReal, lib.fmi2GetReal
    do_step.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_int]
    set_real.argtypes = get_real.argtypes = [
        ctypes.c_void_p,
        ctypes.c_void_p,
        ctypes.c_size_t,
        ctypes.c_void_p,
    ]
    do_step.restype = set_real.restype = get_real.restype = ctypes.c_int
    outs = [v.name for v in model.md.modelVariables if v.causality == "output" and v.type == "Real"]
    out_vr = (ctypes.c_uint * len(outs))(*[model.vars[x].valueReference for x in outs])
    out_val = (ctypes.c_double * len(outs))()
    eta_vr = (ctypes.c_uint * 1)(model.vars["eta"].valueReference)
    eta_val = (ctypes.c_double * 1)(params.get("eta", 0.0))
    pick = [outs.index(x) for x in ("tau", "upsilon", "Delta", "mass_ratio", "event_time")]
    schedule = {int(i): float(eta) for i, eta in schedule}
    c = f.component
    checkpoints = {n // 100, n // 10, n // 4, n // 2, 3 * n // 4, n}
    rss = {0: rss_bytes()}
    samples, statuses = [], {}
    t0 = time.perf_counter()
    for i in range(n):
        if i in schedule:
            eta_val[0] = schedule[i]
        st = (
            set_real(c, eta_vr, 1, eta_val)
            | do_step(c, i * h, h, 0)
            | get_real(c, out_vr, len(outs), out_val)
        )
        if st:
            statuses[st] = statuses.get(st, 0) + 1
        k = i + 1
        if k % every == 0:
            samples.append([k] + [out_val[j] for j in pick])
        if k in checkpoints:
            rss[k] = rss_bytes()
    seconds = time.perf_counter() - t0
    log = list(inst.log)
    inst.close()
    print(
        "RESULT "
        + json.dumps(
            {
                "samples": samples,
                "rss": rss,
                "statuses": statuses,
                "seconds": seconds,
                "us_per_step": seconds / n * 1e6,
                "log": log[:5],
            }
        ),
        flush=True,
    )


if __name__ == "__main__":
    main()
