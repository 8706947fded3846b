"""Run an FMU's Python as the FMU ships it, in this fresh interpreter without site-packages, and
list what it imported that is not the standard library.

    PYTHONPATH=RESOURCES python -S fmu_imports.py RESOURCES KIND

RESOURCES: the FMU's extracted resources/ folder (also PYTHONPATH); KIND: tav2 (build/TAV.fmu), tav3
(build/fmi3/TAV.fmu) or propulsion (build/Propulsion.fmu). The slave is made, initialised and
stepped (TAV: a point-mass flight, 50 steps) through its Python methods, as the wrapper calls
them. Prints RESULT {"modules": [sorted top-level names], "steps": [...]}.
"""

import json
import sys

resources, kind = sys.argv[1], sys.argv[2]
# the interpreter the FMU meets: its resources/ on the path (-S: no site-packages, and so no
# installed copy of tavmodel or pythonfmu to fall back on)
if "site" in sys.modules or resources not in sys.path:
    raise SystemExit(f"run me as PYTHONPATH={resources} python -S {sys.argv[0]} ...")

steps = []
if kind == "tav2":
    from tav_fmu_fmi2 import TAV

    s = TAV(instance_name="x")
    s.setup_experiment(0.0)
    s.enter_initialization_mode()
    s.set_integer([2], [3])  # dynamics = point mass
    s.exit_initialization_mode()
    for i in range(50):
        steps.append(s.do_step(0.1 * i, 0.1))
elif kind == "tav3":
    from tav_fmu_fmi3 import TAV

    s = TAV(instance_name="x")
    s.enter_initialization_mode()
    s.set_int64([2], [3])  # dynamics = point mass
    s.exit_initialization_mode()
    for i in range(50):
        r = s.do_step(0.1 * i, 0.1)
        steps.append(r.status == 0 and not r.terminateSimulation)
else:
    from propulsion_fmu_fmi2 import Propulsion

    s = Propulsion(instance_name="x")
    s.setup_experiment(0.0)
    s.enter_initialization_mode()
    s.exit_initialization_mode()
    for i in range(5):
        s.set_real([0], [1.0 - 0.1 * i])
        steps.append(s.do_step(0.1 * i, 0.1))
names = {m.split(".")[0] for m in sys.modules}
print(
    "RESULT "
    + json.dumps(
        {
            "modules": sorted(
                n for n in names - set(sys.stdlib_module_names) if not n.startswith("_")
            ),
            "steps": steps,
        }
    )
)
