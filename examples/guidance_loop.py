"""A closed guidance loop around TAV.fmu, as a co-simulation engineer writes one with fmpy.

The Mars glide of examples/mars_glide.toml (point mass, 3.4 km/s from 75 km) swings about its
equilibrium glide: a phugoid. Here a controller closes the loop on the flight-path angle: every
communication step it reads theta and sets the lift-to-drag ratio

    Lambda = clip(Lambda_0 - gain * theta, Lambda_min, Lambda_max)

so that a climb (theta > 0) gets less lift and a dive more, which damps the phugoid. The loop
is fmpy's FMU2Slave, called directly: parameters set before initialisation, one fmi2DoStep per
communication step, and the stop handled as FMI 2.0 says: at the ground the FMU answers the step
with fmi2Discard and fmi2Terminated = true, and fmi2LastSuccessfulTime is the touchdown time.
The same loop flies the pythonfmu FMU and the native one (they give the same rows).

    python examples/guidance_loop.py [FMU] [--gain 20] [--step 1.0]

writes nothing; prints the touchdown and the phugoid's swing in theta with and without the loop.
"""

import argparse
import shutil

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave, fmi2Discard, fmi2LastSuccessfulTime, fmi2Terminated

START = {"planet": 2, "dynamics": 3, "V_0": 3400.0, "h_0": 75000.0, "theta_0": 0.0}
LAMBDA_0, LAMBDA_MIN, LAMBDA_MAX = 3.0, 0.5, 6.0


def fly(fmu_path, gain=20.0, step=1.0, stop_time=10000.0):
    """The guided glide; returns (rows as {name: array}, the FMU's stop event code)."""
    md = read_model_description(fmu_path)
    unzipped = extract(fmu_path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU2Slave(
        guid=md.guid,
        unzipDirectory=unzipped,
        modelIdentifier=md.coSimulation.modelIdentifier,
        instanceName="guided",
    )
    names = ["theta", "h", "V", "D", "load_factor"]
    rows = {n: [] for n in ["time", *names, "Lambda"]}

    def record(t, Lambda):
        rows["time"].append(t)
        for n, x in zip(names, fmu.getReal([vr[n] for n in names])):
            rows[n].append(x)
        rows["Lambda"].append(Lambda)

    try:
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0, stopTime=stop_time)
        fmu.setInteger([vr["planet"], vr["dynamics"]], [START["planet"], START["dynamics"]])
        fmu.setReal(
            [vr[n] for n in ("V_0", "h_0", "theta_0")],
            [START[n] for n in ("V_0", "h_0", "theta_0")],
        )
        fmu.setReal([vr["eta"], vr["Lambda"]], [0.0, LAMBDA_0])
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        t, Lambda = 0.0, LAMBDA_0
        record(t, Lambda)
        while t < stop_time:
            (theta,) = fmu.getReal([vr["theta"]])
            Lambda = float(np.clip(LAMBDA_0 - gain * theta, LAMBDA_MIN, LAMBDA_MAX))
            fmu.setReal([vr["Lambda"]], [Lambda])
            try:
                fmu.doStep(currentCommunicationPoint=t, communicationStepSize=step)
            except FMICallException as e:
                # the clean stop: Discard with Terminated; the outputs hold the stop's state
                if e.status == fmi2Discard and fmu.getBooleanStatus(fmi2Terminated):
                    t = fmu.getRealStatus(fmi2LastSuccessfulTime)
                    record(t, Lambda)
                    break
                raise
            t += step
            record(t, Lambda)
        (event,) = fmu.getInteger([vr["event"]])
        fmu.terminate()
    finally:
        fmu.freeInstance()
        shutil.rmtree(unzipped, ignore_errors=True)
    return {k: np.array(v) for k, v in rows.items()}, int(event)


def swing(rows, start=2000.0, end=4000.0):
    """The phugoid's swing: peak-to-peak theta from start to end [s], after the first swings and
    before the final descent [rad]."""
    t = rows["time"]
    theta = rows["theta"][(t >= start) & (t <= end)]
    return float(theta.max() - theta.min())


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("fmu", nargs="?", default="build/TAV.fmu")
    p.add_argument("--gain", type=float, default=20.0)
    p.add_argument("--step", type=float, default=1.0)
    a = p.parse_args(argv)
    open_loop, _ = fly(a.fmu, gain=0.0, step=a.step)
    guided, event = fly(a.fmu, gain=a.gain, step=a.step)
    stop = {0: "flying at the stop time", 1: "orbit", 2: "rest", 3: "ground"}[event]
    print(
        f"{stop} at t = {guided['time'][-1]:.1f} s, D = {guided['D'][-1] / 1e3:.0f} km "
        f"(open loop: t = {open_loop['time'][-1]:.1f} s, D = {open_loop['D'][-1] / 1e3:.0f} km)"
    )
    print(
        f"theta swing from 2000 to 4000 s: {swing(open_loop):.4f} rad open loop, "
        f"{swing(guided):.4f} rad with gain {a.gain:g}"
    )


if __name__ == "__main__":
    main()
