"""TAV.fmu (FMI 2.0 and 3.0) and Propulsion.fmu in importers nobody here wrote: fmusim and
FMUComplianceChecker (tests/importers.py), against fmpy on the same settings.

Each importer runs as its own process with the environment docs/importers.md recommends. fmusim
and fmpy use the same communication points (t_k = t_start + k h, aligned to input steps) and the
same FMU, so their results agree to the 16 digits fmusim writes: REL = 1e-12. fmuCheck adds up
its time step by step, so its runs use h = 1/16 (exact in binary) or compare times to 1e-12;
its input file gets a row at every communication point (see tests/importers.py).

What is checked, besides the equality: runs end at their stop time or at an event (orbit, rest,
ground), never at the theta note, which reaches the log as a warning-level message with every
call answering OK; the last row of a stopped run is stamped with the event time (fmpy, fmusim;
fmuCheck stamps the end of the step, its own loop); refusals give the importer's failure exit
code and the FMU's reason; fmuCheck reports 0 warnings and 0 errors on the default experiments.
"""

from __future__ import annotations

import math
import re
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

from fmu_harness import ERROR, WARNING
from importers import (
    ROOT,
    assert_same,
    dense,
    fmpy_run,
    fmucheck,
    fmusim,
    importer_env,
    reached_end,
    signal,
)
from tavmodel import closed_forms as cf
from tavmodel import planets
from tavtools.sweep.grid import Grid

pytestmark = pytest.mark.skipif(
    not sys.platform.startswith("linux"), reason="the FMUs have Linux binaries only"
)

FMI_ERROR_RC = 3  # fmusim exits with the FMIStatus that ended the run
H16 = 1.0 / 16.0  # exact in binary: fmuCheck's accumulated time stays on the grid
V_O = 19.4  # interface.py's default upsilon_o


@pytest.fixture(params=["fmi2", "fmi3"])
def tav(request):
    """(FMI version, TAV.fmu of that version)."""
    fixture = "tav_fmu" if request.param == "fmi2" else "tav3_fmu"
    return request.param, request.getfixturevalue(fixture)


def _early(version):
    """FMI 3.0 runs allow early return, so that the last row of a stopped run is stamped with
    lastSuccessfulTime (the event time) in fmusim and fmpy alike, as in FMI 2.0."""
    return version == "fmi3"


def _default_experiment(fmu):
    from fmpy import read_model_description

    de = read_model_description(str(fmu)).defaultExperiment
    return float(de.startTime), float(de.stopTime), float(de.stepSize)


def _warnings_in_log(text):
    return [x for x in text.splitlines() if x.startswith("[Warning]")]


# -- the default experiments ---------------------------------------------------------------------


def test_default_experiment_runs_to_its_stop_time_inside_the_models_validity(
    tav, third_party, tmp_path
):
    """fmusim with no settings at all runs the FMU's default experiment to its stop time; fmpy
    gives the same rows. The flight stays where the equilibrium model holds: |theta| well below
    the 0.2 rad of the note (no note is logged) and upsilon >= 3."""
    version, fmu = tav
    start, stop, h = _default_experiment(fmu)
    run = fmusim(third_party, fmu, tmp_path)
    assert run.returncode == 0, run
    assert reached_end(run.result, stop) == "stop"
    assert run.result["time"][-1] == stop and len(run.result["time"]) == round(stop / h) + 1
    assert _warnings_in_log(run.stdout) == []
    ref, log, exc = fmpy_run(fmu)
    assert exc is None
    assert_same(run.result, ref, f"{version} default experiment: fmusim vs fmpy")
    assert np.max(np.abs(ref["theta"])) < 0.1
    assert np.min(ref["upsilon"]) >= 3.0
    assert [m for m in log if m[0] >= WARNING] == []


def test_fmucheck_default_experiments_no_warnings_no_errors(
    tav_fmu, propulsion_fmu, third_party, tmp_path
):
    """fmuCheck on TAV.fmu and Propulsion.fmu as it is run by default (XML check, then its own
    Co-Simulation run of the default experiment, stepping by stop/500 and adding up the time):
    0 warnings and 0 errors from the FMU and from the checker. With a row at each of those steps
    (-n 0: by default it drops rows its summed time puts just before an output point), its rows
    equal fmpy's on the same step (times to 1e-12: the sum against fmpy's k h)."""
    for fmu in (tav_fmu, propulsion_fmu):
        start, stop, _ = _default_experiment(fmu)
        run = fmucheck(third_party, fmu, tmp_path / fmu.stem, every_step=False)
        assert run.returncode == 0, run
        assert run.summary() == (0, 0, 0), run
        assert f"Simulation finished successfully at time {stop:g}" in run.text, run
        h = (stop - start) / 500
        run = fmucheck(third_party, fmu, tmp_path / f"{fmu.stem}-rows", step=h)
        assert run.returncode == 0 and run.summary() == (0, 0, 0), run
        ref, _, exc = fmpy_run(fmu, output_interval=h)
        assert exc is None
        assert_same(run.result, ref, f"{fmu.name}: fmuCheck vs fmpy", time_atol=1e-12)


# -- start values for each dynamics and each planet mode -----------------------------------------


def _start_cases():
    """(id, start values, stop time, output interval): the three dynamics in the non-dimensional
    mode and on each planet. On a planet the flight starts at 80 % of orbital speed, at the
    equilibrium altitude (V.7 for mu) for the point mass, with thrust eta = 0.2 (the mass
    changes) and L/D = 3; 200 steps of 0.2 t_H."""
    cases = [
        (
            "planet0-d1-boost-to-orbit",
            dict(dynamics=1, upsilon_0=3.0, Lambda=4.0, eta=0.5),
            50.0,
            0.25,
        ),
        (
            "planet0-d2-glide-to-rest",
            dict(dynamics=2, upsilon_0=3.0, Lambda=2.0, eta=0.0, upsilon_rest=0.5),
            20.0,
            0.1,
        ),
        (
            "planet0-d3-glide",
            dict(dynamics=3, upsilon_0=10.0, Lambda=2.0, eta=0.0, theta_0=-0.01, mu_0=0.004),
            20.0,
            0.1,
        ),
    ]
    beta, Lam = 400.0, 3.0
    for index, p in sorted(planets.BY_INDEX.items()):
        v0 = 0.8 * p.upsilon_o
        mu_eq = (1.0 / v0**2 - 1.0 / p.upsilon_o**2) / Lam  # V.7
        h_eq = p.H * math.log(p.p0 / (p.g * beta * mu_eq))
        for dyn in (1, 2, 3):
            start = dict(
                planet=index,
                dynamics=dyn,
                V_0=v0 * p.V_H,
                Lambda=Lam,
                eta=0.2,
                ballistic_coefficient=beta,
            )
            if dyn == 3:
                start.update(h_0=h_eq, theta_0=0.0)
            cases.append((f"{p.name}-d{dyn}", start, 40.0 * p.t_H, 0.2 * p.t_H))
    return cases


START_CASES = _start_cases()


@pytest.mark.parametrize("case", START_CASES, ids=[c[0] for c in START_CASES])
def test_start_values_each_dynamics_and_planet_mode(tav, third_party, tmp_path, case):
    """fmusim with --start-value for the parameters and inputs equals fmpy with the same start
    values, row for row, to 1e-12; every run ends at its stop time or at an event, and the last
    row of a stopped run is stamped with its event time."""
    version, fmu = tav
    name, start, stop, h = case
    run = fmusim(
        third_party,
        fmu,
        tmp_path,
        start_values=start,
        stop_time=stop,
        output_interval=h,
        early_return=_early(version),
    )
    assert run.returncode == 0, run
    ref, _, exc = fmpy_run(
        fmu, start_values=start, stop_time=stop, output_interval=h, early_return=_early(version)
    )
    assert exc is None
    assert_same(run.result, ref, f"{version} {name}: fmusim vs fmpy")
    if reached_end(run.result, stop) == "event":
        assert run.result["time"][-1] == run.result["event_time"][-1]


def test_start_cases_reach_stops_and_planets(tav_fmu):
    """The cases above are not all alike: they cover orbit and rest stops and the dimensional
    outputs of every planet (checked on the fmpy runs, which the importers equal)."""
    events, altitudes = set(), set()
    for _name, start, stop, h in START_CASES:
        ref, _, exc = fmpy_run(tav_fmu, start_values=start, stop_time=stop, output_interval=h)
        assert exc is None
        events.add(int(ref["event"][-1]))
        if start.get("planet", 0):
            assert np.all(ref["h"] > 0.0) and np.all(ref["V"] > 0.0)
            altitudes.add(start["planet"])
    assert {1, 2} <= events and altitudes == {1, 2, 3, 4}


# -- inputs with step changes --------------------------------------------------------------------

STEPS = [
    (0.0, 0.5, 3.0),
    (5.0, 0.5, 3.0),
    (5.0, 0.0, 3.0),
    (10.0, 0.0, 3.0),
    (10.0, 0.0, 5.0),
    (20.0, 0.0, 5.0),
]  # (t, eta, Lambda): eta cut at t = 5, L/D raised at t = 10


def test_input_file_with_step_changes_of_eta_and_lambda(tav, third_party, tmp_path):
    """fmusim's --input-file with eta and Lambda stepped (repeated time stamps; a row at each
    communication point, see importers.dense) equals fmpy with the same signal; the steps act
    at t = 5 and t = 10 (before, the run equals one with those inputs held)."""
    version, fmu = tav
    start = dict(dynamics=1, upsilon_0=5.0)
    inputs = dense(STEPS, ["eta", "Lambda"], H16 * 4, 20.0, repeat_steps=True)
    assert list(inputs["time"]).count(5.0) == 2 and list(inputs["time"]).count(10.0) == 2
    run = fmusim(
        third_party,
        fmu,
        tmp_path,
        start_values=start,
        inputs=inputs,
        stop_time=20.0,
        output_interval=H16 * 4,
    )
    assert run.returncode == 0, run
    ref, _, exc = fmpy_run(
        fmu, start_values=start, inputs=inputs, stop_time=20.0, output_interval=H16 * 4
    )
    assert exc is None
    assert_same(run.result, ref, f"{version} input steps: fmusim vs fmpy")
    held, _, _ = fmpy_run(
        fmu, start_values=dict(start, eta=0.5, Lambda=3.0), stop_time=20.0, output_interval=H16 * 4
    )
    t = ref["time"]
    same = ref["upsilon"] == held["upsilon"]
    assert same[t <= 5.0].all() and not same[t > 5.0].any()
    # the boost closed form up to the cut (VI.2): the inputs were taken as given
    np.testing.assert_allclose(
        ref["upsilon"][t <= 5.0], cf.upsilon(t[t <= 5.0], 5.0, 3.0, 0.5, V_O), rtol=1e-8
    )


def test_fmucheck_input_file(tav_fmu, third_party, tmp_path):
    """fmuCheck with the same steps, given as a row at every communication point of h = 1/16
    (exact for its interpolation and its summed time), equals fmpy given the same rows."""
    inputs = dense(STEPS, ["eta", "Lambda"], H16, 20.0)
    run = fmucheck(third_party, tav_fmu, tmp_path, inputs=inputs, stop_time=20.0, step=H16)
    assert run.returncode == 0, run
    assert run.summary() == (0, 0, 0), run
    ref, _, exc = fmpy_run(tav_fmu, inputs=inputs, stop_time=20.0, output_interval=H16)
    assert exc is None
    assert_same(run.result, ref, "fmuCheck vs fmpy, input file")
    assert run.result["time"][-1] == 20.0


# -- refusals: exit code and the logged reason ---------------------------------------------------


def _errors(log):
    return [m[2] for m in log if m[0] == ERROR]


def test_refused_parameter(tav, third_party, tmp_path):
    """upsilon_0 above orbit: fmi2/fmi3ExitInitializationMode answers Error; fmusim prints the
    FMU's reason (also with logging off) and exits with the status; fmpy raises with the same
    reason logged."""
    version, fmu = tav
    run = fmusim(third_party, fmu, tmp_path, start_values=dict(upsilon_0=25.0), logging_on=False)
    reason = "initialisation failed: upsilon_0 = 25.0 is outside the valid range (0, 19.4)"
    assert run.returncode == FMI_ERROR_RC, run
    assert f"[Error] {reason}" in run.stdout.splitlines(), run
    _, log, exc = fmpy_run(fmu, start_values=dict(upsilon_0=25.0))
    assert exc is not None and exc.status == ERROR
    assert reason in _errors(log)


def test_refused_input(tav, third_party, tmp_path):
    """eta = -1 from t = 1 on: the fmi2SetReal/fmi3SetFloat64 of it answers Error, fmusim stops
    there with the FMU's reason and the status as exit code, its rows up to t = 1 equal fmpy's;
    fmpy raises with the same reason."""
    version, fmu = tav
    inputs = signal(
        [(0.0, 0.5, 3.0), (1.0, 0.5, 3.0), (1.0, -1.0, 3.0), (3.0, -1.0, 3.0)], ["eta", "Lambda"]
    )
    start = dict(dynamics=1, upsilon_0=10.0)
    run = fmusim(
        third_party,
        fmu,
        tmp_path,
        start_values=start,
        inputs=inputs,
        stop_time=3.0,
        output_interval=0.25,
        logging_on=False,
    )
    reason = "input refused, keeping eta = 0.5: eta = -1.0 is outside the valid range [0, 100]"
    assert run.returncode == FMI_ERROR_RC, run
    assert f"[Error] {reason}" in run.stdout.splitlines(), run
    assert run.result["time"][-1] == 1.0
    until_1, _, _ = fmpy_run(
        fmu, start_values=dict(start, eta=0.5, Lambda=3.0), stop_time=1.0, output_interval=0.25
    )
    assert_same(run.result, until_1, f"{version} refused input: fmusim rows before the refusal")
    _, log, exc = fmpy_run(
        fmu, start_values=start, inputs=inputs, stop_time=3.0, output_interval=0.25
    )
    assert exc is not None and exc.status == ERROR
    assert reason in _errors(log)


def test_fmucheck_refusals(tav_fmu, third_party, tmp_path):
    """fmuCheck sets its input file's columns before the setup (parameters allowed) and again
    before every step. A bad parameter: its initialisation fails (exit 1) with the FMU's reason.
    A bad input from t = 1: the loop stops there. A valid parameter: refused at the first step,
    since a fixed parameter cannot be set after initialisation (fmuCheck cannot set start values
    the FMU keeps; the other importers set them before)."""
    bad_param = signal([(0.0, 25.0)], ["upsilon_0"])
    run = fmucheck(third_party, tav_fmu, tmp_path / "param", inputs=bad_param)
    assert run.returncode == 1, run
    assert (
        "[FMU][logStatusError][FMU status:Error] initialisation failed: upsilon_0 = 25.0 is "
        "outside the valid range (0, 19.4)"
    ) in run.text, run
    assert "Failed to initialize FMU for simulation" in run.text
    assert run.summary()[0] == 1

    bad_input = dense([(0.0, 0.5), (1.0, -1.0)], ["eta"], H16, 3.0)
    run = fmucheck(
        third_party, tav_fmu, tmp_path / "input", inputs=bad_input, stop_time=3.0, step=H16
    )
    assert run.returncode == 1, run
    assert (
        "[FMU][logStatusError][FMU status:Error] input refused, keeping eta = 0.5: eta = -1.0 "
        "is outside the valid range [0, 100]"
    ) in run.text, run
    assert "Simulation loop terminated at time 1 since FMU returned status: Error" in run.text

    valid_param = signal([(0.0, 5.0)], ["upsilon_0"])
    run = fmucheck(third_party, tav_fmu, tmp_path / "valid", inputs=valid_param)
    assert run.returncode == 1, run
    assert (
        "fmi2SetReal refused, nothing was set: upsilon_0 cannot be set after initialisation"
        in run.text
    ), run


# -- the event time ------------------------------------------------------------------------------

ORBIT = dict(dynamics=1, upsilon_0=5.0, eta=0.8, Lambda=4.0)  # s = 3.2: orbit at tau ~ 15.2


def test_event_time_stamps_the_last_row(tav_fmu, tav3_fmu, third_party, tmp_path):
    """A boost to orbit. fmpy and fmusim (FMI 2.0; FMI 3.0 with early return) stamp the last
    row with the event time, equal to event_time, which equals the closed form VI.3; no two rows
    share a time stamp. fmusim on FMI 3.0 without early return, and fmuCheck (whose loop writes
    the row before it asks fmi2LastSuccessfulTime), stamp the end of the step that contains the
    event; fmuCheck logs the event time it got."""
    t_orbit = float(cf.time_to_orbit(5.0, 4.0, 0.8, V_O))
    stop, h = 30.0, 0.1
    k = math.floor(t_orbit / h)  # the orbit is inside the step (t_k, t_k + h]

    def check_last(res, what, at_event=True):
        t = res["time"]
        assert np.all(np.diff(t) > 0), f"{what}: two rows share a time stamp"
        assert res["event"][-1] == 1 and (res["event"][:-1] == 0).all(), what
        assert res["event_time"][-1] == pytest.approx(t_orbit, rel=1e-9), what
        assert t[-2] == pytest.approx(k * h, abs=1e-9), what
        if at_event:
            assert t[-1] == res["event_time"][-1], what
        else:
            assert t[-1] == pytest.approx((k + 1) * h, abs=1e-9), what

    for version, fmu in (("fmi2", tav_fmu), ("fmi3", tav3_fmu)):
        ref, log, exc = fmpy_run(
            fmu, start_values=ORBIT, stop_time=stop, output_interval=h, early_return=_early(version)
        )
        assert exc is None
        check_last(ref, f"fmpy {version}")
        run = fmusim(
            third_party,
            fmu,
            tmp_path / version,
            start_values=ORBIT,
            stop_time=stop,
            output_interval=h,
            early_return=_early(version),
        )
        assert run.returncode == 0, run
        check_last(run.result, f"fmusim {version}")
        assert_same(run.result, ref, f"fmusim vs fmpy {version}, orbit")
    run = fmusim(
        third_party,
        tav3_fmu,
        tmp_path / "fmi3-late",
        start_values=ORBIT,
        stop_time=stop,
        output_interval=h,
    )
    assert run.returncode == 0, run
    check_last(run.result, "fmusim fmi3 without early return", at_event=False)

    # fmuCheck cannot set start values: the default experiment's glide, to rest at h = 1/16
    rest = float(cf.tau_from_upsilon(0.01, 10.0, 2.0, 0.0, V_O))  # defaults, VII.2
    run = fmucheck(third_party, tav_fmu, tmp_path / "fmucheck", stop_time=30.0, step=H16)
    assert run.returncode == 0, run
    res = run.result
    assert np.all(np.diff(res["time"]) > 0)
    assert res["event"][-1] == 2 and res["event_time"][-1] == pytest.approx(rest, rel=1e-9)
    n = math.floor(res["event_time"][-1] / H16)
    assert res["time"][-1] == (n + 1) * H16 and res["time"][-2] == n * H16
    assert f"FMU requests to terminate simulation at time {res['event_time'][-1]:g}" in run.text, (
        run
    )


# -- libpython: an FMU from another machine ------------------------------------------------------


@pytest.mark.parametrize("version", ["fmi2", "fmi3"])
def test_fmu_with_a_missing_recorded_libpython(version, tav_fmu, tav3_fmu, third_party, tmp_path):
    """A copy of TAV.fmu whose libpython.txt names a path that does not exist here, run by
    fmusim without TAV_LIBPYTHON (the FMU looks for libpython itself): the same result as the
    original, and the log says which libpython it took (not the missing one). This venv's
    python3.X is on PATH last, for a machine whose loader has no libpython3.X."""
    fmu = tav_fmu if version == "fmi2" else tav3_fmu
    platform = "binaries/linux64" if version == "fmi2" else "binaries/x86_64-linux"
    gone = f"/nonexistent/lib/libpython{sys.version_info.major}.{sys.version_info.minor}.so.1.0"
    copy = tmp_path / "moved" / "TAV.fmu"
    copy.parent.mkdir()
    with zipfile.ZipFile(fmu) as zin, zipfile.ZipFile(copy, "w", zipfile.ZIP_DEFLATED) as zout:
        for info in zin.infolist():
            data = zin.read(info)
            if info.filename == f"{platform}/libpython.txt":
                data = (gone + "\n").encode()
            zout.writestr(info, data)
    env = importer_env(lookup=True)
    env["PATH"] = env.get("PATH", "") + ":" + str(Path(sys.executable).parent)
    settings = dict(
        start_values=ORBIT,
        stop_time=30.0,
        output_interval=0.1,
        early_return=_early(version),
        env=env,
    )
    original = fmusim(third_party, fmu, tmp_path / "original", **settings)
    moved = fmusim(third_party, copy, tmp_path / "copy", **settings)
    assert original.returncode == 0, original
    assert moved.returncode == 0, moved
    assert moved.result.keys() == original.result.keys()
    for name in original.result:
        assert np.array_equal(moved.result[name], original.result[name]), name
    [used] = [x for x in moved.stdout.splitlines() if x.startswith("[OK] libpython: ")]
    assert gone not in used


# -- what the FMUs ship --------------------------------------------------------------------------


def test_only_binaries_that_keep_the_contract(tav_fmu, tav3_fmu, propulsion_fmu):
    """Each FMU ships its Linux shim, the pythonfmu binary behind it and libpython.txt, and
    nothing else binary: no Windows DLL without the shim, no sources that build one."""
    expected = {
        tav_fmu: {
            "binaries/linux64/TAV.so",
            "binaries/linux64/pythonfmu-export.so",
            "binaries/linux64/libpython.txt",
        },
        propulsion_fmu: {
            "binaries/linux64/Propulsion.so",
            "binaries/linux64/pythonfmu-export.so",
            "binaries/linux64/libpython.txt",
        },
        tav3_fmu: {
            "binaries/x86_64-linux/TAV.so",
            "binaries/x86_64-linux/pythonfmu3-export.so",
            "binaries/x86_64-linux/libpython.txt",
        },
    }
    for fmu, binaries in expected.items():
        names = set(zipfile.ZipFile(fmu).namelist())
        assert {n for n in names if n.startswith("binaries/")} == binaries, fmu
        assert not any(n.startswith("sources/") for n in names), fmu


# -- Propulsion.fmu ------------------------------------------------------------------------------

BURN = dict(eta_0=2.0, burnout_mass_ratio=0.5, upsilon_cutoff=15.0, t_cutoff=8.0)


def _burn_inputs(h, stop, mass_ratio_end):
    """mass_ratio falling linearly from 1 and upsilon rising from 5 to 20, a row per step."""
    k = np.arange(int(round(stop / h)) + 1)
    t = k * h
    rows = zip(t, 1.0 - (1.0 - mass_ratio_end) * t / stop, 5.0 + 15.0 * t / stop)
    return signal(list(rows), ["mass_ratio", "upsilon"])


def test_propulsion_in_fmusim_and_fmucheck(propulsion_fmu, third_party, tmp_path):
    """Propulsion.fmu: the default experiment in fmusim equals fmpy; parameters set by fmusim
    with falling mass_ratio and rising upsilon inputs (burnout first) equal fmpy; fmuCheck with
    the inputs (its default parameters: burnout at 0.1) equals fmpy; the engine cuts off in each
    (cutoff 1, eta 0 from then on)."""
    run = fmusim(third_party, propulsion_fmu, tmp_path / "default")
    assert run.returncode == 0, run
    ref, _, exc = fmpy_run(propulsion_fmu)
    assert exc is None
    assert_same(run.result, ref, "Propulsion default: fmusim vs fmpy")

    inputs = _burn_inputs(H16, 10.0, 0.2)
    run = fmusim(
        third_party,
        propulsion_fmu,
        tmp_path / "burn",
        start_values=BURN,
        inputs=inputs,
        stop_time=10.0,
        output_interval=H16,
    )
    assert run.returncode == 0, run
    ref, _, exc = fmpy_run(
        propulsion_fmu, start_values=BURN, inputs=inputs, stop_time=10.0, output_interval=H16
    )
    assert exc is None
    assert_same(run.result, ref, "Propulsion burn: fmusim vs fmpy")
    assert ref["cutoff"][-1] == 1 and ref["eta"][-1] == 0.0 and ref["eta"][0] == 2.0

    inputs = _burn_inputs(H16, 10.0, 0.05)
    run = fmucheck(
        third_party, propulsion_fmu, tmp_path / "check", inputs=inputs, stop_time=10.0, step=H16
    )
    assert run.returncode == 0, run
    assert run.summary() == (0, 0, 0), run
    ref, _, exc = fmpy_run(propulsion_fmu, inputs=inputs, stop_time=10.0, output_interval=H16)
    assert exc is None
    assert_same(run.result, ref, "Propulsion: fmuCheck vs fmpy")
    assert ref["cutoff"][-1] == 1


def test_propulsion_refusals(propulsion_fmu, third_party, tmp_path):
    """A bad parameter (eta_0 = 200) and a bad input (mass_ratio = 2): Error with the reason, in
    fmusim (exit code 3) and fmuCheck (exit code 1), as in fmpy."""
    reason = "initialisation failed: eta_0 = 200.0 is outside the valid range [0.0, 100.0]"
    run = fmusim(
        third_party,
        propulsion_fmu,
        tmp_path / "p",
        start_values=dict(eta_0=200.0),
        logging_on=False,
    )
    assert run.returncode == FMI_ERROR_RC, run
    assert f"[Error] {reason}" in run.stdout.splitlines(), run
    run = fmucheck(
        third_party, propulsion_fmu, tmp_path / "pc", inputs=signal([(0.0, 200.0)], ["eta_0"])
    )
    assert run.returncode == 1 and reason in run.text, run
    _, log, exc = fmpy_run(propulsion_fmu, start_values=dict(eta_0=200.0))
    assert exc is not None and exc.status == ERROR and reason in _errors(log)

    bad = dense([(0.0, 1.0, 5.0), (1.0, 2.0, 5.0)], ["mass_ratio", "upsilon"], H16, 2.0)
    reason = (
        "input refused, keeping mass_ratio = 1.0: mass_ratio = 2.0 is outside the valid "
        "range (0.0, 1.0]"
    )
    run = fmusim(
        third_party,
        propulsion_fmu,
        tmp_path / "i",
        inputs=bad,
        stop_time=2.0,
        output_interval=H16,
        logging_on=False,
    )
    assert run.returncode == FMI_ERROR_RC, run
    assert f"[Error] {reason}" in run.stdout.splitlines(), run
    run = fmucheck(
        third_party, propulsion_fmu, tmp_path / "ic", inputs=bad, stop_time=2.0, step=H16
    )
    assert run.returncode == 1 and reason in run.text, run
    _, log, exc = fmpy_run(propulsion_fmu, inputs=bad, stop_time=2.0, output_interval=H16)
    assert exc is not None and exc.status == ERROR and reason in _errors(log)


# -- every example of the README and examples/ runs to its end in fmusim -------------------------


def _fmpy_commands():
    """(where, FMU path as written, start values, stop time, output interval) of every
    `fmpy simulate X.fmu ...` command in the README, docs/ and the FMU's own documentation page
    (backslash-continued lines joined; --output-file dropped)."""
    import shlex

    sources = [
        ROOT / "README.md",
        *sorted((ROOT / "docs").glob("*.md")),
        ROOT / "fmu_src" / "documentation.html",
    ]
    found = []
    for path in sources:
        if not path.is_file():
            continue
        text = path.read_text().replace("\\\n", " ")
        for m in re.finditer(r"fmpy simulate (\S+\.fmu)([^\n<`]*)", text):
            words = shlex.split(m.group(2))
            start, stop, h, i = {}, None, None, 0
            while i < len(words):
                w = words[i]
                if w == "--start-values":
                    i += 1
                    while i + 1 < len(words) and not words[i].startswith("--"):
                        value = words[i + 1]
                        start[words[i]] = (
                            int(value) if value.lstrip("-").isdigit() else float(value)
                        )
                        i += 2
                    continue
                if w == "--stop-time":
                    stop = float(words[i + 1])
                elif w == "--output-interval":
                    h = float(words[i + 1])
                i += 2 if w.startswith("--") else 1
            found.append((f"{path.relative_to(ROOT)}:{m.group(1)}", m.group(1), start, stop, h))
    return found


EXAMPLE_FILES = sorted((ROOT / "examples").glob("*.toml"))
EXAMPLES = (
    [p.stem for p in EXAMPLE_FILES] + ["tav-run"] + [c[0] for c in _fmpy_commands()] + ["c-host"]
)


def _grid_ends(grid):
    """The points of a sweep's grid at an end of every axis: a product grid's corners, a zip
    sweep's first and last point. They fly each axis's extreme values; an inner point differs
    from them in its numbers only, which fmusim carries as it carries these (`tav sweep`'s own
    tests fly every point)."""
    ends = [{0, len(values) - 1} for values in grid.values]
    return [
        grid.point(i)
        for i in range(len(grid))
        if all(k in e for k, e in zip(grid.axis_indices(i), ends))
    ]


def test_grid_ends_are_the_corners_of_a_product_and_the_ends_of_a_zip():
    product = Grid({"V_0": [1.0, 2.0, 3.0], "Lambda": [4.0, 5.0]}, "product")
    assert _grid_ends(product) == [{"V_0": v, "Lambda": L} for v in (1.0, 3.0) for L in (4.0, 5.0)]
    paired = Grid({"V_0": [1.0, 2.0, 3.0], "Lambda": [4.0, 5.0, 6.0]}, "zip")
    assert _grid_ends(paired) == [{"V_0": 1.0, "Lambda": 4.0}, {"V_0": 3.0, "Lambda": 6.0}]


def _missions(example, md):
    """[(FMU versions to run, fmpy keyword arguments)] of one worked example: an examples/*.toml
    file (a sweep's grid ends, _grid_ends, expanded as `tav sweep` does), the default mission of
    `tav run`, one of the fmpy commands of the docs, or the C host's mission (docs/hosts.md).
    The README's mission snippet is examples/earth_boost_glide.toml. `md`: the FMI 2.0
    model description the tools validate missions with (the names are the FMI 3.0 FMU's too)."""
    from tavtools import sweep
    from tavtools.mission import default_mission, finish, load_mission
    from tavtools.simulate import fmpy_arguments

    both = ("fmi2", "fmi3")
    files = {p.stem: p for p in EXAMPLE_FILES}
    if example in files:
        monte_carlo = "\n[dispersions]" in files[example].read_text()
        m, table = load_mission(files[example], md, allow="dispersions" if monte_carlo else "sweep")
        if table is None or monte_carlo:  # a Monte Carlo set: its nominal flight
            missions = [finish(m, md)]
        else:
            spec, mode = sweep.spec_from_table(table, str(files[example]))
            missions = sweep.missions_for(m, _grid_ends(Grid(spec, mode)), md)
        return [(both, fmpy_arguments(mission, md)) for mission in missions]
    if example == "tav-run":
        return [(both, fmpy_arguments(default_mission(md), md))]
    if example == "c-host":
        return [
            (
                both,
                dict(
                    start_values=dict(planet=0, dynamics=1, upsilon_0=3.0, Lambda=4.0, eta=0.5),
                    stop_time=60.0,
                    output_interval=0.1,
                ),
            )
        ]
    [(where, fmu, start, stop, h)] = [c for c in _fmpy_commands() if c[0] == example]
    versions = ("fmi3",) if "fmi3" in fmu else ("fmi2",) if "build/" in fmu else both
    return [(versions, dict(start_values=start, stop_time=stop, output_interval=h))]


def test_the_examples_are_all_found():
    """The list is not empty by accident: the three example files, the default mission, the
    README's and the FMU page's fmpy commands and the C host's mission."""
    assert {
        "earth_boost_glide",
        "mars_glide",
        "vehicle_across_planets",
        "tav-run",
        "c-host",
    } <= set(EXAMPLES)
    assert any(i.startswith("README.md:build/fmi3/TAV.fmu") for i in EXAMPLES), EXAMPLES
    assert any(i.startswith("fmu_src/documentation.html:") for i in EXAMPLES), EXAMPLES


@pytest.mark.parametrize("example", EXAMPLES)
def test_every_example_runs_to_its_end_in_fmusim(example, tav_fmu, tav3_fmu, third_party, tmp_path):
    """Each worked example, through fmusim as its start values and input CSV, in FMI 2.0 and
    3.0: exit code 0, the last row at the stop time or at the stop's event time (no run ends on
    the theta note, which the boosts log near orbit and the equilibrium glides near their end);
    the stop as fmpy gives it (as
    `tav simulate` runs it) to 1e-9 (fmpy's interpolated inputs can be an ulp off a held value,
    see importers.dense)."""
    from tavtools.model_description import read_model_description as model_description

    for k, (versions, kw) in enumerate(_missions(example, model_description(tav_fmu))):
        ref, _, exc = fmpy_run(
            tav_fmu,
            start_values=kw["start_values"],
            inputs=kw.get("input"),
            stop_time=kw["stop_time"],
            output_interval=kw["output_interval"],
        )
        assert exc is None
        for version in versions:
            fmu = tav_fmu if version == "fmi2" else tav3_fmu
            run = fmusim(
                third_party,
                fmu,
                tmp_path / f"{k}-{version}",
                start_values=kw["start_values"],
                inputs=kw.get("input"),
                stop_time=kw["stop_time"],
                output_interval=kw["output_interval"],
                early_return=_early(version),
            )
            assert run.returncode == 0, run
            res = run.result
            end = reached_end(res, kw["stop_time"] or _default_experiment(fmu)[1])
            if end == "event":
                assert res["time"][-1] == res["event_time"][-1]
                assert res["event"][-1] == ref["event"][-1]
                assert res["event_time"][-1] == pytest.approx(ref["event_time"][-1], rel=1e-9)
            else:
                assert ref["event"][-1] == 0
            for n in ("upsilon", "Delta", "mass_ratio"):
                assert res[n][-1] == pytest.approx(ref[n][-1], rel=1e-9), (k, version, n)
            if example == "c-host":
                assert any(x.startswith("[Warning] theta = ") for x in run.stdout.splitlines())
