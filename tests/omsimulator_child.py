"""One run in OpenModelica's OMSimulator through its Python API, in a child process of
tests/fmu/test_omsimulator.py (PYTHONPATH and LD_LIBRARY_PATH name OMSimulator's lib folder; a crash
there must not take the test session with it).

    python omsimulator_child.py JOB.json

JOB: {"kind": "fmu", "fmu": path, "mode": "cs"|"me", "start": {name: [type, value]}, "step": h,
"stop": T, "result": csv, "tolerance": rtol (me)} flies one FMU in a weakly coupled system (CS)
or a strongly coupled one under CVODE (ME) with the low-level Capi; {"kind": "ssp", "ssp":
path, "step": h, "result": csv} runs a package with the OMSimulator.SSP API. Prints one JSON
line: {"status": what simulate answered}.
"""

import json
import sys


def fly_fmu(job, Capi):
    Capi.setCommandLineOption(f"--mode={job['mode']}")
    Capi.setTempDirectory(job["temp"])
    Capi.newModel("model")
    # Co-Simulation: a weakly coupled system (oms_system_wc); Model Exchange: a strongly coupled
    # one (oms_system_sc) under CVODE, as the CLI builds it for one FMU
    Capi.addSystem("model.root", 2 if job["mode"] == "me" else 1)
    system = "model.root"
    status = Capi.addSubModel(f"{system}.tav", job["fmu"])
    if status.name != "ok":
        return f"addSubModel: {status.name}"
    for name, (kind, value) in job["start"].items():
        setter = Capi.setReal if kind == "real" else Capi.setInteger
        setter(f"{system}.tav.{name}", value)
    if job["mode"] == "me":
        Capi.setSolver(system, 3)  # CVODE
        Capi.setTolerance(system, job["tolerance"])
        # CVODE's steps (initial, least, largest: the CLI's defaults, the step the largest),
        # results at every communication step
        Capi.setVariableStepSize(system, 1e-6, 1e-12, job["step"])
        Capi.setLoggingInterval("model", job["step"])
    else:
        Capi.setFixedStepSize(system, job["step"])
    Capi.setResultFile("model", job["result"])
    Capi.setStopTime("model", job["stop"])
    Capi.instantiate("model")
    Capi.initialize("model")
    status = Capi.simulate("model").name
    Capi.terminate("model")
    Capi.delete("model")
    return status


def run_ssp(job):
    from OMSimulator import SSP

    model = SSP(job["ssp"], temp_dir=job["temp"]).instantiate()
    model.setResultFile(job["result"])
    model.setFixedStepSize(job["step"])  # the Python API takes no step from the package
    model.initialize()
    model.simulate()
    model.terminate()
    model.delete()
    return "ok"


def main():
    with open(sys.argv[1]) as f:
        job = json.load(f)
    from OMSimulator import Capi

    status = fly_fmu(job, Capi) if job["kind"] == "fmu" else run_ssp(job)
    print(json.dumps({"status": status}), flush=True)


if __name__ == "__main__":
    main()
