"""A user of fmpy's SSP module, for tests/tools/test_ssp.py: the package's system-level parameter
set as the one parameter_set fmpy applies to the whole system.

    python fmpy_ssp_user.py BoostGlide.ssp

Prints one line `RESULT {json}`: TAV.upsilon and TAV.mass_ratio at every row.
"""

import json
import sys

from fmpy.ssp.simulation import simulate_ssp
from fmpy.ssp.ssd import read_ssv

pset = read_ssv(sys.argv[1], resource="resources/BoostGlide.ssv")
r = simulate_ssp(sys.argv[1], stop_time=16.0, step_size=0.0625, parameter_set=pset)
print("RESULT " + json.dumps({n: r[n].tolist() for n in ("TAV.upsilon", "TAV.mass_ratio")}))
