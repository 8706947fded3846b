"""What a master that changes an input at every communication point pays per step.

A guidance loop through fmpy's FMU2Slave: setReal(Lambda, eta), doStep(k h, h), getReal of
every output, at every communication point. Three masters per case, timed side by side in one
run of this script: inputs never set ("none"), the same values set every step ("constant"),
and sinusoids (+-10 % about the base values, period 10 tau) set every step ("changing").
Cases: dynamics 1 and 2 on a thrusting cruise (v 5 -> 6, Lambda 5, eta 0.2), dynamics 3 on a
point-mass entry with a phugoid (v 15 -> 8, theta swinging +-0.05 rad, mu by 20x), at h = 0.01
and 0.1 over tau 0 -> 22. Also the Flight alone, in-process, constant against changing.

Each FMU runs in a worker process of its own (an FMU built by pythonfmu runs in the host's
interpreter: two builds of tavmodel must not share one). With --baseline REV, TAV.fmu is also
built from `git archive REV` and measured in the same run, workers alternating; every figure
is the best of --repeats. Run it pinned (`taskset -c 0`) on a busy machine. Accuracy on the
same runs: dynamics 1 against the closed forms chained step by step, 2 and 3 against scipy's
DOP853 restarted at every step (tests/piecewise_refs.py).
"""

import argparse
import json
import math
import sys
import time
from pathlib import Path

from common import BUILD, ROOT, baseline_tree, build_fmus, machine, run_in

CASES = {
    1: dict(dynamics=1, upsilon_0=5.0, Lambda=5.0, eta=0.2),
    2: dict(dynamics=2, upsilon_0=5.0, Lambda=5.0, eta=0.2),
    3: dict(dynamics=3, upsilon_0=15.0, Lambda=2.0, eta=0.05, theta_0=-0.05, mu_0=1e-3),
}
STEPS = (0.01, 0.1)
SPAN = 22.0  # tau
MASTERS = ("none", "constant", "changing")
OUTPUTS = [
    "upsilon",
    "theta",
    "mu",
    "Delta",
    "mass_ratio",
    "load_factor",
    "V",
    "h",
    "D",
    "q",
    "Mach",
    "tau",
    "event_time",
]


def schedule(n, h, Lambda0, eta0):
    # the same sinusoids as tests/piecewise_refs.schedule (kept here: the workers import
    # nothing of the repository, see the module docstring)
    return [
        (
            Lambda0 * (1.0 + 0.1 * math.sin(2 * math.pi * k * h / 10.0)),
            eta0 * (1.0 + 0.1 * math.cos(2 * math.pi * k * h / 10.0)),
        )
        for k in range(n)
    ]


# -- workers ---------------------------------------------------------------------------------


def fmu_worker(unzipped, repeats, floor):
    """us/step of each (dynamics, h, master) for one extracted FMU; the changing runs' states."""
    from fmpy import read_model_description
    from fmpy.fmi2 import FMU2Slave

    md = read_model_description(unzipped)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    ident = md.coSimulation.modelIdentifier
    vr_in, vr_out = [vr["Lambda"], vr["eta"]], [vr[n] for n in OUTPUTS]
    results = {}
    for dyn, params in CASES.items():
        for h in STEPS:
            n = int(round(SPAN / h))
            sched = schedule(n, h, params["Lambda"], params["eta"])
            const = [(params["Lambda"], params["eta"])] * n
            for master in MASTERS:
                best, rows = math.inf, None
                for _ in range(repeats):
                    fmu = FMU2Slave(
                        guid=md.guid,
                        unzipDirectory=unzipped,
                        modelIdentifier=ident,
                        instanceName="bench",
                    )
                    fmu.instantiate()
                    fmu.setupExperiment(startTime=0.0)
                    fmu.enterInitializationMode()
                    for name, value in params.items():
                        if name == "dynamics":
                            fmu.setInteger([vr[name]], [value])
                        else:
                            fmu.setReal([vr[name]], [value])
                    fmu.exitInitializationMode()
                    values = (
                        None if master == "none" else (sched if master == "changing" else const)
                    )
                    out = []
                    t0 = time.perf_counter()
                    for k in range(n):
                        if values is not None:
                            fmu.setReal(vr_in, values[k])
                        fmu.doStep(k * h, h)
                        out.append(fmu.getReal(vr_out))
                    best = min(best, time.perf_counter() - t0)
                    rows = out
                    fmu.terminate()
                    fmu.freeInstance()
                key = f"{dyn} {h} {master}"
                results[key] = best / n * 1e6
                if master == "changing" and not floor:
                    results[key + " rows"] = [
                        (r[OUTPUTS.index("tau")], r[0], r[1], r[2], r[3], r[4]) for r in rows
                    ]
    return results


def flight_worker(repeats):
    """us/step of Flight.set_inputs + advance in-process (this tree or the baseline's)."""
    from tavmodel.flight import Flight

    results = {"tavmodel": str(Path(sys.modules["tavmodel"].__file__).parent)}
    for dyn, params in CASES.items():
        p = dict(params)
        kw = dict(dynamics=p.pop("dynamics"), upsilon_o=19.4, i_sp=10.0, **p)
        for h in STEPS:
            n = int(round(SPAN / h))
            for master, values in (
                ("constant", None),
                ("changing", schedule(n, h, p["Lambda"], p["eta"])),
            ):
                best = math.inf
                for _ in range(repeats):
                    f = Flight(**kw)
                    t0 = time.perf_counter()
                    for k in range(n):
                        if values is not None:
                            f.set_inputs(values[k][1], values[k][0])
                        f.advance(k * h + h)
                    best = min(best, time.perf_counter() - t0)
                results[f"{dyn} {h} {master}"] = best / n * 1e6
    return results


# -- the run ---------------------------------------------------------------------------------


def extract(fmu, dest):
    from fmpy import extract as fmpy_extract

    return fmpy_extract(str(fmu), unzipdir=str(dest))


def build_baseline(rev):
    """TAV.fmu of revision rev, built by that revision's own tools, and its source tree."""
    src = baseline_tree(rev)
    fmu = BUILD / "baseline" / "TAV.fmu"
    code = (
        "import tavmodel; from tavtools.build_fmi2 import build_tav; "
        f"assert tavmodel.__file__.startswith({str(src)!r}), tavmodel.__file__; "
        f"build_tav({str(fmu)!r})"
    )
    run_in(src, ["-c", code], cwd=src)
    return fmu, src


def worker(kind, arg, repeats, tree, floor=False):
    args = [__file__, "--worker", kind, arg, "--repeats", repeats] + (["--floor"] if floor else [])
    return json.loads(run_in(tree, args, capture_output=True, text=True, cwd=BUILD).stdout)


def best_of(runs):
    """Per key the minimum over the runs (rows from the first)."""
    out = dict(runs[0])
    for r in runs[1:]:
        for k, v in r.items():
            if not k.endswith("rows") and isinstance(v, float):
                out[k] = min(out[k], v)
    return out


def errors(rows, dyn, h):
    """Max relative error of upsilon (and theta absolute, dynamics 3) against the reference."""
    import importlib.util

    import numpy as np

    # the tests' piecewise references (tests/piecewise_refs.py), loaded from their file
    spec = importlib.util.spec_from_file_location(
        "piecewise_refs", ROOT / "tests" / "piecewise_refs.py"
    )
    ref = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(ref)

    p = CASES[dyn]
    inputs = schedule(len(rows), h, p["Lambda"], p["eta"])
    got = np.array(rows).T
    if dyn == 1:
        want = ref.as_array(ref.chained_closed_forms(h, p["upsilon_0"], inputs)[0])
        return float(np.max(np.abs(got[1] / want[1] - 1))), None
    if dyn == 2:
        y0, rhs = [p["upsilon_0"], 0.0, 0.0], ref.equilibrium_rhs
    else:
        y0, rhs = [p["upsilon_0"], p["theta_0"], math.log(p["mu_0"]), 0.0, 0.0], ref.point_mass_rhs
    want = ref.as_array(ref.piecewise_scipy(rhs, y0, h, inputs)[0])
    theta = float(np.max(np.abs(got[2] - want[2]))) if dyn == 3 else None
    return float(np.max(np.abs(got[1] / want[1] - 1))), theta


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=3, help="timed runs per figure and worker")
    ap.add_argument("--rounds", type=int, default=2, help="worker processes per FMU, alternating")
    ap.add_argument("--baseline", help="git revision to build and measure beside this tree")
    ap.add_argument("--worker", nargs=2, help=argparse.SUPPRESS)
    ap.add_argument("--floor", action="store_true", help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.worker:
        kind, arg = a.worker
        res = fmu_worker(arg, a.repeats, a.floor) if kind == "fmu" else flight_worker(a.repeats)
        print(json.dumps(res))
        return

    tav, floor = build_fmus()
    fmus = {"after": (extract(tav, BUILD / "x_after"), ROOT)}
    flights = {"after": ROOT}
    if a.baseline:
        base_fmu, base_src = build_baseline(a.baseline)
        fmus["before"] = (extract(base_fmu, BUILD / "x_before"), base_src)
        flights["before"] = base_src
    floor_dir = extract(floor, BUILD / "x_floor")
    runs = {k: [] for k in [*fmus, "floor"]}
    fl_runs = {k: [] for k in flights}
    for _ in range(a.rounds):
        for name, (d, src) in fmus.items():
            runs[name].append(worker("fmu", d, a.repeats, src))
        runs["floor"].append(worker("fmu", floor_dir, a.repeats, ROOT, floor=True))
        for name, src in flights.items():
            fl_runs[name].append(worker("flight", "-", a.repeats, src))
    res = {k: best_of(v) for k, v in runs.items()}
    fl = {k: best_of(v) for k, v in fl_runs.items()}

    print(f"machine: {machine()}")
    print(f"tau 0 -> {SPAN}; best of {a.repeats} x {a.rounds} rounds; us per communication step")
    if a.baseline:
        print(f"before = {a.baseline} ({fl['before']['tavmodel']}), after = this tree")
    print()
    print("through fmpy (FMU2Slave: setReal(Lambda, eta) + doStep + getReal of 13 outputs)")
    head = (
        f"{'case':<24}{'h':>6}{'floor':>8}{'none':>8}{'const':>8}{'chang.':>8}"
        f"{'ratio':>7}{'ratio/none':>11}{'added':>8}{'target':>8}{'max rel err':>13}"
    )
    print(head)
    for dyn in CASES:
        for h in STEPS:
            fl_chg = res["floor"][f"{dyn} {h} changing"]
            for name in fmus:
                r = res[name]
                none, const, chg = (r[f"{dyn} {h} {m}"] for m in MASTERS)
                err, th = errors(r[f"{dyn} {h} changing rows"], dyn, h)
                e = f"{err:.1e}" + (f" th {th:.0e}" if th is not None else "")
                ok = "met" if chg / const <= 3.0 else "MISSED"
                print(
                    f"{f'dynamics {dyn} {name}':<24}{h:>6}{fl_chg:8.1f}{none:8.1f}{const:8.1f}"
                    f"{chg:8.1f}{chg / const:7.2f}{chg / none:11.2f}{chg - const:8.1f}"
                    f"{ok:>8}  {e}"
                )
    print()
    print("in-process Flight (set_inputs + advance per step)")
    print(f"{'case':<24}{'h':>6}{'const':>8}{'chang.':>8}{'ratio':>7}{'added':>8}")
    for dyn in CASES:
        for h in STEPS:
            for name in flights:
                c, g = fl[name][f"{dyn} {h} constant"], fl[name][f"{dyn} {h} changing"]
                print(
                    f"{f'dynamics {dyn} {name}':<24}{h:>6}{c:8.2f}{g:8.2f}{g / c:7.2f}{g - c:8.2f}"
                )


if __name__ == "__main__":
    main()
