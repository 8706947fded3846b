"""Instantiate/free cycles of TAV.fmu (FMI 2.0 or 3.0, pythonfmu or native) in this process,
through fmpy's FMU2Slave / FMU3Slave as a Python master does it.

    python tav_cycles.py FMU_DIR N

Each cycle makes an instance (dynamics 1 + i % 3, upsilon_0 = 10, Lambda = 2), initialises it,
takes three steps of 0.5 and frees it. Prints RESULT {"cycles": N, "statuses": every status
seen, "finals": {dynamics: the distinct final outputs}, "names": the outputs, "rss": bytes
after each cycle}.
"""

import os
import sys

from fmu_harness import Instance, result

fmu_dir, n = sys.argv[1], int(sys.argv[2])


def rss():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


statuses, finals, sizes, names = set(), {}, [], None
for i in range(n):
    s = Instance(fmu_dir, dynamics=1 + i % 3, upsilon_0=10.0, Lambda=2.0)
    statuses.add(s.exit())
    for _ in range(3):
        statuses.add(s.step(0.5)[0])
    finals.setdefault(str(1 + i % 3), set()).add(tuple(s.outputs()))
    names = s.outputs_names
    s.close()
    sizes.append(rss())
result(
    {
        "cycles": n,
        "statuses": sorted(statuses),
        "names": names,
        "finals": {k: [list(v) for v in vs] for k, vs in finals.items()},
        "rss": sizes,
    }
)
