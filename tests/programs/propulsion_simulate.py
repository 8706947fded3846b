"""Propulsion.fmu through fmpy's own loop (fmpy.simulate_fmu), for tests/fmu/test_propulsion.py:
mass_ratio falls as 1 - 0.2 t, the cut-off at t_cutoff = 1.5 on the output grid of 0.25.

    python propulsion_simulate.py Propulsion.fmu

Prints one line `RESULT {json}`: every column of fmpy's result.
"""

import json
import sys

import numpy as np
from fmpy import simulate_fmu

t = np.arange(0, 2.0001, 0.25)
signal = np.array(
    [(x, 1 - 0.2 * x, 0.0) for x in t],
    dtype=[("time", float), ("mass_ratio", float), ("upsilon", float)],
)
r = simulate_fmu(
    sys.argv[1],
    start_values={"eta_0": 0.5, "t_cutoff": 1.5},
    stop_time=2.0,
    output_interval=0.25,
    input=signal,
    output=["eta", "cutoff", "cutoff_time"],
)
print("RESULT " + json.dumps({n: r[n].tolist() for n in r.dtype.names}))
