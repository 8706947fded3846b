"""The BoostGlide package in Ecos (ecospy), for tests/tools/test_ssp.py.

    python ecos_run.py BoostGlide.ssp PARAMETER_SET STEPS NAMES_JSON

PARAMETER_SET: the name of the set Ecos applies to the whole system ("" for none); NAMES: the
"Component.variable" values to read after initialisation. Prints one line `RESULT {json}`:
{"values": {name: value}, "rows": [[time, TAV.upsilon, TAV.mass_ratio, TAV.eta,
Propulsion.eta]] after each step}.
"""

import ctypes
import glob
import json
import os
import sys

lib = glob.glob(os.path.join(sys.prefix, "lib", "libtbb.so.12*"))
if lib:  # ecospy's binary needs oneTBB; the tbb wheel puts it in the environment's lib/
    ctypes.CDLL(lib[0], mode=ctypes.RTLD_GLOBAL)
from ecospy import EcosSimulation  # noqa: E402

ssp, pset, n = sys.argv[1], sys.argv[2] or None, int(sys.argv[3])
sim = EcosSimulation(ssp_path=ssp, step_size=0.0625)
sim.init(parameter_set=pset)
values = {}
for name in json.loads(sys.argv[4]):
    comp, var = name.split(".", 1)
    get = sim.get_integer if var in ("planet", "dynamics") else sim.get_real
    values[name] = get(f"{comp}::{var}")
rows = []
for _ in range(n):
    sim.step(1)
    rows.append(
        [sim.get_time()]
        + [
            sim.get_real(v)
            for v in ("TAV::upsilon", "TAV::mass_ratio", "TAV::eta", "Propulsion::eta")
        ]
    )
sim.terminate()
sim.free()
print("RESULT " + json.dumps({"values": values, "rows": rows}))
