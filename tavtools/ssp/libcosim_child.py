"""The child program of tavtools.ssp.libcosim_runner: runs an SSP package in libcosim
(libcosimpy) and writes the observed samples as JSON.

    python libcosim_child.py PACKAGE.ssp SPEC.json OUT.json

SPEC: {"step_ns", "stop_ns", "n", "columns": [[component, connector, "Real" or "Integer"]]}.
It steps in chunks of about 1 % of the run, prints "STEP k" after each, and on SIGINT or SIGTERM
stops after the current chunk, writing the samples so far: {"ok", "t_ns", "columns": [{"t_ns",
"step", "values"}], "stopped"}. It imports only the standard library and libcosimpy (the FMUs'
Python must find their own bundled modules, never an already imported tavmodel).
"""

import json
import signal
import sys

STOP = []  # the signals received: the run stops after the current chunk
for _s in (signal.SIGINT, signal.SIGTERM):  # before the slow import of libcosimpy
    signal.signal(_s, lambda signum, frame: STOP.append(signum))

from libcosimpy.CosimEnums import CosimVariableType  # noqa: E402
from libcosimpy.CosimExecution import CosimExecution  # noqa: E402
from libcosimpy.CosimObserver import CosimObserver  # noqa: E402


def main(ssp, spec_path, out_path):
    with open(spec_path) as f:
        spec = json.load(f)
    step_ns, n = spec["step_ns"], spec["n"]
    ex = CosimExecution.from_ssp_file(ssp, step_size=step_ns)
    series = CosimObserver.create_time_series(buffer_size=n + 10)
    assert ex.add_observer(series)
    refs = []
    for comp, name, type_ in spec["columns"]:
        idx = ex.slave_index_from_instance_name(comp)
        if idx is None:
            raise SystemExit(f"libcosim has no component {comp!r}")
        vrs = [v.reference for v in ex.slave_variables(idx) if v.name.decode() == name]
        if not vrs:
            raise SystemExit(f"libcosim: {comp} has no variable {name!r}")
        kind = CosimVariableType.REAL if type_ == "Real" else CosimVariableType.INTEGER
        assert series.start_time_series(idx, vrs[0], kind)
        refs.append((idx, vrs[0], type_))
    chunk = max(1, n // 100)
    k, ok = 0, True
    while k < n and not STOP:
        k = min(n, k + chunk)
        ok = ex.simulate_until(k * step_ns)
        done = ex.status().current_time // step_ns
        print(f"STEP {done}", flush=True)
        if not ok or done < k:
            break
    t_ns = ex.status().current_time
    columns = []
    for idx, vr, type_ in refs:
        # from step 1: libcosimpy trims its sample arrays by counting step numbers equal to 0
        get = (
            series.time_series_real_samples
            if type_ == "Real"
            else series.time_series_integer_samples
        )
        times, steps, values = get(idx, vr, 1, n) if t_ns // step_ns > 0 else ([], [], [])
        columns.append({"t_ns": list(times), "step": list(steps), "values": list(values)})
    with open(out_path, "w") as f:
        json.dump({"ok": bool(ok), "t_ns": t_ns, "columns": columns, "stopped": bool(STOP)}, f)


if __name__ == "__main__":
    main(*sys.argv[1:4])
