"""The shimmed probe FMU in libcosim, for tests/fmu/test_shim.py.

python cosim_master.py FMU
"""

import json
import sys

from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy.CosimSlave import CosimLocalSlave

fmu = sys.argv[1]
ex = CosimExecution.from_step_size(step_size=int(1e8))
idx = ex.add_local_slave(CosimLocalSlave(fmu_path=fmu, instance_name="a"))
observer = CosimObserver.create_last_value()
ex.add_observer(observer)
ex.real_initial_value(idx, 1, 2.0)
ok = ex.simulate_until(int(1e9))
values = observer.last_real_values(idx, [0, 1, 2])
print("RESULT " + json.dumps({"ok": bool(ok), "values": values}), flush=True)
