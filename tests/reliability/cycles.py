"""Instantiate/free cycles of TAV.fmu and Propulsion.fmu in this one process.

    python cycles.py HOST TAV PROP N

HOST "fmpy" (TAV, PROP: extracted folders): each cycle creates a TAV instance (dynamics
1 + i % 3) and a Propulsion instance with FMU2Slave, initialises them, takes three coupled steps
and frees both; PROP "-": TAV alone, its eta held. HOST "libcosim" (TAV, PROP: .fmu files):
each cycle is a new libcosim execution with both FMUs connected, three steps, destroyed.
HOST "raw" (TAV: an extracted folder, PROP ignored): TAV alone through its binary's fmi2*
functions called with ctypes, the library loaded once and nothing of Python created per cycle,
so that RSS sees the FMU's own memory only. RSS (/proc/self/statm) after every cycle.
Prints RESULT {"cycles": N, "rss": [bytes after each cycle], "finals": {dynamics: [distinct
final rows]}, "statuses": [every status seen], "inner_copies": number of pythonfmu-export.so
mappings at the end}.
"""

import json
import sys

from rel_harness import OK, Instance, Model, rss_bytes

TAV_PARAMS = {"upsilon_0": 10.0, "Lambda": 2.0}
PROP_PARAMS = {"eta_0": 0.5, "burnout_mass_ratio": 0.5}


def fmpy_cycle(models, c, statuses):
    tav_model, prop_model = models
    tav = Instance(tav_model, name=f"tav{c}")
    prop = Instance(prop_model, name=f"prop{c}") if prop_model else None
    for inst, params in ((tav, dict(TAV_PARAMS, dynamics=1 + c % 3)), (prop, PROP_PARAMS)):
        if inst is None:
            continue
        statuses.add(inst.setup(0.0)[0])
        statuses.add(inst.enter()[0])
        for name, value in params.items():
            statuses.add(inst.set(name, value)[0])
        statuses.add(inst.exit()[0])
    t = 0.0
    for _ in range(3):
        if prop is not None:
            m, eta = tav.get("mass_ratio"), prop.get("eta")
            statuses.add(prop.set("mass_ratio", m)[0])
            statuses.add(tav.set("eta", eta)[0])
            statuses.add(prop.do_step(t, 0.5)[0])
        statuses.add(tav.do_step(t, 0.5)[0])
        t += 0.5
    r, i = tav.reals()
    tav.close()
    if prop is not None:
        prop.close()
    return r + i


class RawTav:
    """The FMU's binary, loaded once, and one set of callbacks for every instance."""

    def __init__(self, fmu_dir):
        import ctypes

        from fmpy import calloc, free
        from fmpy.fmi2 import (
            fmi2CallbackAllocateMemoryTYPE,
            fmi2CallbackFreeMemoryTYPE,
            fmi2CallbackFunctions,
            fmi2CallbackLoggerTYPE,
        )

        self.model = Model(fmu_dir)
        so = f"{fmu_dir}/binaries/linux64/{self.model.id}.so"
        self.lib = lib = ctypes.CDLL(so)
        P, D, Int, U = ctypes.c_void_p, ctypes.c_double, ctypes.c_int, ctypes.c_uint
        lib.fmi2Instantiate.restype = P
        lib.fmi2Instantiate.argtypes = [
            ctypes.c_char_p,
            Int,
            ctypes.c_char_p,
            ctypes.c_char_p,
            P,
            Int,
            Int,
        ]
        for name, args in (
            ("fmi2SetupExperiment", [P, Int, D, D, Int, D]),
            ("fmi2EnterInitializationMode", [P]),
            ("fmi2ExitInitializationMode", [P]),
            ("fmi2DoStep", [P, D, D, Int]),
            ("fmi2Terminate", [P]),
            ("fmi2SetReal", [P, P, ctypes.c_size_t, P]),
            ("fmi2SetInteger", [P, P, ctypes.c_size_t, P]),
            ("fmi2GetReal", [P, P, ctypes.c_size_t, P]),
        ):
            getattr(lib, name).argtypes = args
            getattr(lib, name).restype = Int
        lib.fmi2FreeInstance.argtypes = [P]
        lib.fmi2FreeInstance.restype = None
        self.cb = fmi2CallbackFunctions()
        self.cb.logger = fmi2CallbackLoggerTYPE(lambda *a: None)
        self.cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self.cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        vr = self.model.vars
        self.reals = (U * len(self.model.real_vr))(*self.model.real_vr)
        self.values = (D * len(self.model.real_vr))()
        self.upsilon_0 = ((U * 1)(vr["upsilon_0"].valueReference), (D * 1)(10.0))
        self.Lambda = ((U * 1)(vr["Lambda"].valueReference), (D * 1)(2.0))
        self.dynamics = ((U * 1)(vr["dynamics"].valueReference), (ctypes.c_int * 1)(1))
        self.guid = self.model.md.guid.encode()
        self.uri = f"file://{fmu_dir}/resources".encode()
        self.byref = ctypes.byref


def raw_cycle(raw, c, statuses):
    lib = raw.lib
    inst = lib.fmi2Instantiate(b"raw", 1, raw.guid, raw.uri, raw.byref(raw.cb), 0, 0)
    statuses.add(OK if inst else "instantiate failed")
    raw.dynamics[1][0] = 1 + c % 3
    for st in (
        lib.fmi2SetupExperiment(inst, 0, 0.0, 0.0, 0, 0.0),
        lib.fmi2EnterInitializationMode(inst),
        lib.fmi2SetReal(inst, raw.upsilon_0[0], 1, raw.upsilon_0[1]),
        lib.fmi2SetReal(inst, raw.Lambda[0], 1, raw.Lambda[1]),
        lib.fmi2SetInteger(inst, raw.dynamics[0], 1, raw.dynamics[1]),
        lib.fmi2ExitInitializationMode(inst),
        *[lib.fmi2DoStep(inst, 0.5 * k, 0.5, 0) for k in range(3)],
        lib.fmi2GetReal(inst, raw.reals, len(raw.reals), raw.values),
        lib.fmi2Terminate(inst),
    ):
        statuses.add(st)
    row = list(raw.values)
    lib.fmi2FreeInstance(inst)
    return row


def libcosim_cycle(files, c, statuses):
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    (tav_fmu, tav_vars), (prop_fmu, prop_vars) = files
    ex = CosimExecution.from_step_size(step_size=500_000_000)
    a = ex.add_local_slave(CosimLocalSlave(fmu_path=tav_fmu, instance_name=f"tav{c}"))
    b = ex.add_local_slave(CosimLocalSlave(fmu_path=prop_fmu, instance_name=f"prop{c}"))
    for slave, variables, params in (
        (a, tav_vars, dict(TAV_PARAMS, dynamics=1 + c % 3)),
        (b, prop_vars, PROP_PARAMS),
    ):
        for name, value in params.items():
            vr = variables[name].valueReference
            ok = (
                ex.integer_initial_value(slave, vr, value)
                if isinstance(value, int)
                else ex.real_initial_value(slave, vr, value)
            )
            statuses.add(OK if ok else "initial value refused")
    for out, inp in (("mass_ratio", "mass_ratio"), ("upsilon", "upsilon")):
        ex.connect_real_variables(a, tav_vars[out].valueReference, b, prop_vars[inp].valueReference)
    ex.connect_real_variables(b, prop_vars["eta"].valueReference, a, tav_vars["eta"].valueReference)
    last = CosimObserver.create_last_value()
    ex.add_observer(last)
    statuses.add(OK if ex.step(3) else "step failed")
    reals = [
        v.valueReference for v in tav_vars.values() if v.causality == "output" and v.type == "Real"
    ]
    row = list(last.last_real_values(a, reals))
    del ex, last
    return row


def main():
    host, tav, prop, n = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])
    if host == "fmpy":
        cycle, arg = fmpy_cycle, (Model(tav), None if prop == "-" else Model(prop))
    elif host == "raw":
        cycle, arg = raw_cycle, RawTav(tav)
    else:
        from fmpy import read_model_description
        from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

        log_output_level(CosimLogLevel.ERROR)
        cycle = libcosim_cycle
        arg = [
            (f, {v.name: v for v in read_model_description(f).modelVariables}) for f in (tav, prop)
        ]
    rss, finals, statuses = [], {}, set()
    for c in range(n):
        row = cycle(arg, c, statuses)
        seen = finals.setdefault(1 + c % 3, [])
        if row not in seen:
            seen.append(row)
        rss.append(rss_bytes())
    with open("/proc/self/maps") as f:
        copies = len({line.split(maxsplit=5)[5] for line in f if "pythonfmu-export" in line})
    print(
        "RESULT "
        + json.dumps(
            {
                "cycles": n,
                "rss": rss,
                "finals": finals,
                "statuses": sorted(map(str, statuses)),
                "inner_copies": copies,
            }
        ),
        flush=True,
    )


if __name__ == "__main__":
    main()
