"""Peak RSS of a 10^6-step TAV.fmu run, and whether RSS grows with run length.

Steps the FMU with fmpy's FMU2Slave directly (simulate_fmu would store every row); RSS is read
from /proc/self/statm at 10^4, 10^5 and 10^6 steps, in a fresh process."""

import json
import subprocess
import sys

from common import build_fmus, machine

WORKER = r"""
import json, resource, sys
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
fmu, dyn = sys.argv[1], int(sys.argv[2])
md = read_model_description(fmu)
vr = {v.name: v.valueReference for v in md.modelVariables}
outs = [v.valueReference for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
s = FMU2Slave(guid=md.guid, unzipDirectory=extract(fmu), modelIdentifier="TAV", instanceName="m")
s.instantiate()
s.setupExperiment(startTime=0.0)
s.enterInitializationMode()
s.setInteger([vr["dynamics"]], [dyn])
s.setReal([vr["upsilon_0"], vr["Lambda"]], [10.0, 5.0])
s.exitInitializationMode()
page = 4096
def rss():
    return int(open("/proc/self/statm").read().split()[1]) * page / 2**20
marks = {}
h = 1e-5  # 10^6 steps cover tau = 10 of a glide that lasts ~26
for i in range(1, 1_000_001):
    s.doStep(i * h - h, h)
    s.getReal(outs)
    if i in (10_000, 100_000, 1_000_000):
        marks[i] = rss()
peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print(json.dumps({"rss_mb": marks, "peak_mb": peak_mb}))
"""


def main():
    tav, _ = build_fmus()
    print(f"machine: {machine()}")
    print(
        f"{'dynamics':<10}{'RSS 1e4':>10}{'RSS 1e5':>10}{'RSS 1e6':>10}{'growth 1e5->1e6':>18}"
        f"{'peak':>8}  (MB)"
    )
    for dyn in (1, 3):
        out = subprocess.run(
            [sys.executable, "-c", WORKER, str(tav), str(dyn)],
            capture_output=True,
            text=True,
            check=True,
        )
        r = json.loads(out.stdout.strip().splitlines()[-1])
        m = {int(k): v for k, v in r["rss_mb"].items()}
        print(
            f"{dyn:<10}{m[10000]:10.1f}{m[100000]:10.1f}{m[1000000]:10.1f}"
            f"{m[1000000] - m[100000]:18.2f}{r['peak_mb']:8.1f}"
        )


if __name__ == "__main__":
    main()
