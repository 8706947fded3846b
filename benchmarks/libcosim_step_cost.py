"""Microseconds per step of TAV.fmu in libcosimpy (OSP's C++ master), against the floor FMU.

Run pinned to one CPU (`taskset -c 0 python benchmarks/libcosim_step_cost.py`; the script also
pins itself): unpinned on 2 cores, libcosim timings were seen to vary 3-6x. Each figure is a long
run minus a short run, in a fresh process, so load and instantiation costs drop out."""

import json
import os
import subprocess
import sys

from common import build_fmus, machine

WORKER = r"""
import json, sys, time
from fmpy import read_model_description
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimSlave import CosimLocalSlave
fmu, n, start = sys.argv[1], int(sys.argv[2]), json.loads(sys.argv[3])
var = {v.name: v for v in read_model_description(fmu).modelVariables}
step = 1_000_000  # 1e-3 in the FMU's time unit (tau)
ex = CosimExecution.from_step_size(step_size=step)
i = ex.add_local_slave(CosimLocalSlave(fmu_path=fmu, instance_name="x"))
for k, val in start.items():
    v = var[k]
    if v.type == "Real":
        ex.real_initial_value(i, v.valueReference, float(val))
    else:
        ex.integer_initial_value(i, v.valueReference, int(val))
t0 = time.perf_counter()
ok = ex.simulate_until(n * step)
print("RESULT " + json.dumps({"ok": bool(ok), "seconds": time.perf_counter() - t0}), flush=True)
"""


def timed(fmu, n, start):
    env = dict(os.environ)
    out = subprocess.run(
        ["taskset", "-c", "0", sys.executable, "-c", WORKER, str(fmu), str(n), json.dumps(start)],
        capture_output=True,
        text=True,
        check=True,
        env=env,
    )
    r = json.loads(next(x for x in out.stdout.splitlines() if x.startswith("RESULT "))[7:])
    assert r["ok"], r
    return r["seconds"]


def per_step(fmu, start, short=2000, long=22000, repeats=3):
    s = min(timed(fmu, short, start) for _ in range(repeats))
    lg = min(timed(fmu, long, start) for _ in range(repeats))
    return (lg - s) / (long - short) * 1e6


def main():
    os.sched_setaffinity(0, {0})
    tav, floor = build_fmus()
    base = {"upsilon_0": 10.0, "Lambda": 5.0, "eta": 0.0}
    print(f"machine: {machine()}; libcosim pinned to CPU 0 (taskset -c 0)")
    f = per_step(floor, base)
    print(f"{'FMU':<22}{'us/step':>10}{'ratio':>8}")
    print(f"{'floor (do-nothing)':<22}{f:10.2f}{1.0:8.2f}")
    for dyn in (1, 2, 3):
        t = per_step(tav, dict(base, dynamics=dyn))
        print(f"{'TAV dynamics ' + str(dyn):<22}{t:10.2f}{t / f:8.2f}")


if __name__ == "__main__":
    main()
