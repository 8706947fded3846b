"""Every TAV.fmu and the BoostGlide SSP package in OpenModelica's OMSimulator, the Modelica
toolchain's FMI/SSP simulator, built from ../shared/third_party by its build.sh (about 4 minutes
on 2 cores the first time, then copied from a cache outside the clone; skipped, saying so,
where that folder is absent).

What OMSimulator does differently (measured; docs/importers.md): it writes every communication
point twice and a Model Exchange result repeats the event time (rows are kept last-per-time
here); it writes 12 significant digits; its CLI ignores a package's stop time (default 1 s:
pass --stopTime); its FMI 3.0 Co-Simulation ignores terminateSimulation and steps again, and
stops at the Discard the FMU then answers; its Python API (OMSimulator.SSP) takes no step from
a package, so the step is set from the package's own annotation.
"""

import csv
import json
import os
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

import fmu_oracles as oracles
from fmu_src import interface
from run_once import built_once
from tavtools.ssp import reader

ROOT = Path(__file__).resolve().parents[2]
SHARED = ROOT.parent / "shared" / "third_party"
DEST = ROOT / "build" / "third_party"
CHILD = Path(__file__).resolve().parents[1] / "omsimulator_child.py"
TAV = str(Path(sys.executable).parent / "tav")
#: OMSimulator against fmpy on the same FMU and communication points: its CSV's 12 digits
REL = 1e-10
INTEGERS = {v.name for v in interface.VARIABLES if v.type == "Integer"}
OUTPUTS = [v.name for v in interface.VARIABLES if v.causality == "output"]


@pytest.fixture(scope="session")
def omsimulator():
    """(the OMSimulator CLI, its Python API's lib folder), built by build.sh if needed."""
    if not (SHARED / "build.sh").is_file():
        pytest.skip(f"{SHARED} is absent: OMSimulator is built from its archive")

    def build():
        command = ["bash", str(SHARED / "build.sh"), str(DEST), "omsimulator"]
        proc = subprocess.run(command, capture_output=True, text=True, timeout=3000)
        assert proc.returncode == 0, f"build.sh omsimulator failed:\n{proc.stdout}\n{proc.stderr}"

    built_once("omsimulator", build)
    cli = DEST / "omsimulator" / "bin" / "OMSimulator"
    lib = DEST / "omsimulator" / "lib" / "x86_64-linux-gnu"
    assert cli.is_file() and (lib / "OMSimulator").is_dir()
    return cli, lib


def read_csv(path, prefix):
    """{column: array} of an OMSimulator result, the columns named after `prefix` (the last row
    of each time: it writes every communication point twice)."""
    with open(path) as f:
        rows = list(csv.reader(f))
    names = [n.strip().strip('"') for n in rows[0]]
    data = {}
    for row in rows[1:]:
        values = [float(x) for x in row]
        data[values[0]] = values  # the last row of each time wins
    table = np.array(list(data.values()))
    out = {"time": table[:, 0]}
    for i, name in enumerate(names):
        if name.startswith(prefix):
            out[name[len(prefix) :]] = table[:, i]
    return out


def run_child(lib, job, tmp_path):
    job = dict(job, temp=str(tmp_path))
    path = tmp_path / "job.json"
    path.write_text(json.dumps(job))
    env = dict(os.environ, PYTHONPATH=str(lib), LD_LIBRARY_PATH=str(lib))
    proc = subprocess.run(
        [sys.executable, str(CHILD), str(path)],
        capture_output=True,
        text=True,
        env=env,
        timeout=600,
        cwd=tmp_path,
    )
    assert proc.returncode == 0, (proc.stdout[-3000:], proc.stderr[-3000:])
    (line,) = [ln for ln in proc.stdout.splitlines() if ln.startswith('{"status"')]
    status = json.loads(line)["status"]
    return status, proc.stdout + proc.stderr


def fly(lib, fmu, start, step, stop, tmp_path, mode="cs", tolerance=1e-12):
    result = tmp_path / "r.csv"
    job = {
        "kind": "fmu",
        "fmu": str(fmu),
        "mode": mode,
        "start": {
            k: ["int" if k in INTEGERS else "real", int(v) if k in INTEGERS else float(v)]
            for k, v in start.items()
        },
        "step": step,
        "stop": stop,
        "result": str(result),
        "tolerance": tolerance,
    }
    status, log = run_child(lib, job, tmp_path)
    return status, log, read_csv(result, "model.root.tav.")


#: (start values, step, stop): the default experiment, a boost to orbit (the FMI 3.0 case that
#: failed before the FMU answered Discard after its stop), an equilibrium glide to rest, an
#: Earth point-mass glide to the ground in planet mode, a level-4 Mars glide
FLIGHTS = {
    "default": ({}, 0.1, 15.0),
    "boost-to-orbit": (dict(dynamics=1, upsilon_0=5.0, eta=0.8, Lambda=4.0), 0.5, 40.0),
    "glide-to-rest": (dict(dynamics=2, upsilon_0=10.0, Lambda=4.0, upsilon_rest=1.0), 0.1, 30.0),
    "earth-glide": (dict(planet=1, dynamics=3, V_0=3000.0, Lambda=3.0), 5.0, 3000.0),
    "mars-level4": (
        dict(planet=2, dynamics=4, V_0=3200.0, h_0=5e4, Lambda=0.5, atmosphere=1, rotation=2),
        5.0,
        3000.0,
    ),
}


@pytest.fixture(params=["python-fmi2", "python-fmi3", "native-fmi2", "native-fmi3"])
def any_tav(request, tav_fmu, tav3_fmu, native_fmu, native3_fmu):
    return {
        "python-fmi2": tav_fmu,
        "python-fmi3": tav3_fmu,
        "native-fmi2": native_fmu,
        "native-fmi3": native3_fmu,
    }[request.param]


@pytest.mark.parametrize("flight", list(FLIGHTS))
def test_every_tav_fmu_flies_in_omsimulator_as_in_fmpy(omsimulator, any_tav, flight, tmp_path):
    """Co-Simulation: OMSimulator's rows equal fmpy's at every communication point before the
    stop (REL); the run ends cleanly (simulate answers ok, no error logged) with the stop's
    event and event time in its last row, also in FMI 3.0 after its extra step."""
    start, step, stop = FLIGHTS[flight]
    status, log, oms = fly(omsimulator[1], any_tav, start, step, stop, tmp_path)
    assert status == "ok", log[-2000:]
    assert "error:" not in log, log[-2000:]
    kw = dict(early_return=True) if "fmi3" in str(any_tav) else {}
    ref, _ = oracles.simulate(any_tav, stop, step, **kw, **start)
    flying = ref["event"] == 0
    times = ref["time"][flying]
    index = {t: i for i, t in enumerate(np.round(oms["time"], 9))}
    rows = [index[round(t, 9)] for t in times]
    for name in OUTPUTS:
        np.testing.assert_allclose(
            oms[name][rows],
            ref[name][flying],
            rtol=REL,
            atol=REL * max(1.0, np.abs(ref[name]).max()),
            err_msg=f"{flight}: {name}",
        )
    if not flying.all():  # the stop: OMSimulator's last row holds it
        for name in ("event", "event_time", "upsilon", "Delta"):
            assert oms[name][-1] == pytest.approx(ref[name][-1], rel=REL, abs=REL), name


@pytest.mark.parametrize("native_version", [2, 3])
def test_native_model_exchange_under_cvode_agrees_with_co_simulation(
    omsimulator, native_fmu, native3_fmu, native_version, tmp_path
):
    """The native FMU's Model Exchange under OMSimulator's CVODE (rtol 1e-12) against its own
    Co-Simulation (DOP853 at rtol 1e-12) through fmpy, on the point-mass glide: the two
    integrations agree to 1e-7 (measured 2.5e-10 on upsilon, 1.4e-9 on mu: CVODE's error
    control is looser than its rtol; 1e-7 leaves a margin that a wrong derivative, state or
    event, >= 1e-4, does not fit), with the stop at rest found by OMSimulator's event
    handling."""
    fmu = native_fmu if native_version == 2 else native3_fmu
    start = dict(dynamics=3, upsilon_0=6.0, Lambda=3.0, eta=0.0, upsilon_rest=1.0)
    status, log, oms = fly(omsimulator[1], fmu, start, 0.05, 40.0, tmp_path, mode="me")
    assert status == "ok" and "error:" not in log, log[-2000:]
    kw = dict(early_return=True) if native_version == 3 else {}
    ref, _ = oracles.simulate(fmu, 40.0, 0.05, **kw, **start)
    flying = ref["event"] == 0
    index = {t: i for i, t in enumerate(np.round(oms["time"], 9))}
    rows = [index[round(t, 9)] for t in ref["time"][flying] if round(t, 9) in index]
    assert len(rows) == flying.sum()
    for name in ("upsilon", "theta", "Delta", "mu"):
        np.testing.assert_allclose(
            oms[name][rows], ref[name][flying], rtol=1e-7, atol=1e-9, err_msg=name
        )
    assert oms["event"][-1] == oracles.EVENT_CODES["rest"]
    assert oms["event_time"][-1] == pytest.approx(ref["event_time"][-1], rel=1e-7)


# --- the SSP package ---------------------------------------------------------------------------


@pytest.fixture(scope="module")
def package(tav_fmu, propulsion_fmu, tmp_path_factory):
    out = tmp_path_factory.mktemp("oms-ssp") / "BoostGlide.ssp"
    subprocess.run(
        [
            TAV,
            "ssp",
            "build",
            "-o",
            str(out),
            "--tav",
            str(tav_fmu),
            "--propulsion",
            str(propulsion_fmu),
        ],
        check=True,
        capture_output=True,
    )
    return out


def _libcosim_rows(package, tmp_path):
    d = tmp_path / "libcosim"
    subprocess.run(
        [TAV, "ssp", "run", str(package), "--output-dir", str(d), "--no-progress"],
        check=True,
        capture_output=True,
    )
    (path,) = d.glob("*.csv")
    with open(path) as f:
        rows = [r for r in csv.reader(f) if r and not r[0].startswith("#")]
    names = rows[0]
    return {n: np.array([float(r[i]) for r in rows[1:]]) for i, n in enumerate(names)}


def test_the_package_opens_and_runs_in_the_cli_at_its_own_step(omsimulator, package, tmp_path):
    """The CLI reads the system's type and step from the package's OMSimulator annotation (it
    aborted without it), runs it to the package's stop time at its step, finds no algebraic
    loop (TAV declares its outputs' dependencies), and ends near libcosim's answer: both are
    first-order in the step (docs/ssp.md), 4 % apart at h = 1/16."""
    cli, _ = omsimulator
    start, stop, h = reader._experiment_of(_ssd(package), package)
    result = tmp_path / "cli.csv"
    proc = subprocess.run(
        [str(cli), str(package), f"--stopTime={stop}", f"--resultFile={result}"],
        capture_output=True,
        text=True,
        timeout=600,
        cwd=tmp_path,
    )
    log = proc.stdout + proc.stderr
    assert proc.returncode == 0 and "error:" not in log, log[-2000:]
    assert "loop" not in log.lower() and "kinsol" not in log.lower(), log[-2000:]
    oms = read_csv(result, "BoostGlide.BoostGlide.")
    # (OMSimulator adds the step up: 1e-3 drifts by ulps)
    np.testing.assert_allclose(np.diff(oms["time"]), h, rtol=1e-9)
    assert oms["time"][-1] == pytest.approx(stop)
    # after the engine's cut-off eta is exactly 0 (a loop solver left 1e-9 there)
    assert oms["Propulsion.cutoff"][-1] == 1 and oms["TAV.eta"][-1] == 0.0
    ref = _libcosim_rows(package, tmp_path)
    for name in ("TAV.upsilon", "TAV.mass_ratio"):
        assert oms[name][-1] == pytest.approx(ref[name][-1], rel=0.05), name


def test_the_python_api_runs_the_package_as_the_cli(omsimulator, package, tmp_path):
    """OMSimulator.SSP builds the system from the package (components, connections, parameter
    sets); given the package's step, its rows are the CLI's (REL)."""
    cli, lib = omsimulator
    start, stop, h = reader._experiment_of(_ssd(package), package)
    api = tmp_path / "api.csv"
    status, log = run_child(
        lib, {"kind": "ssp", "ssp": str(package), "step": h, "result": str(api)}, tmp_path
    )
    assert status == "ok", log[-2000:]
    cli_csv = tmp_path / "cli.csv"
    subprocess.run(
        [str(cli), str(package), f"--stopTime={stop}", f"--resultFile={cli_csv}"],
        check=True,
        capture_output=True,
        cwd=tmp_path,
    )
    a, b = read_csv(api, "BoostGlide."), read_csv(cli_csv, "BoostGlide.BoostGlide.")
    assert len(a["time"]) == len(b["time"])
    for name in ("TAV.upsilon", "TAV.mass_ratio", "TAV.Delta", "Propulsion.eta"):
        np.testing.assert_allclose(a[name], b[name], rtol=REL, atol=REL, err_msg=name)


def _ssd(package):
    import xml.etree.ElementTree as ET

    with zipfile.ZipFile(package) as z:
        return ET.fromstring(z.read(reader.SSD_NAME))


def test_a_package_whose_two_steps_differ_is_refused(package, tmp_path):
    """`tav ssp run` refuses a package whose OMSimulator and OSP annotations give different
    steps, naming both, and writes nothing."""
    h = reader._experiment_of(_ssd(package), package)[2]
    bad = tmp_path / "bad.ssp"
    with zipfile.ZipFile(package) as zin, zipfile.ZipFile(bad, "w") as zout:
        for info in zin.infolist():
            data = zin.read(info)
            if info.filename == reader.SSD_NAME:
                text = data.decode()
                assert text.count(f'stepSize="{h!r}"') == 1
                data = text.replace(f'stepSize="{h!r}"', 'stepSize="0.125"').encode()
            zout.writestr(info, data)
    out = tmp_path / "out"
    p = subprocess.run(
        [TAV, "ssp", "run", str(bad), "--output-dir", str(out)], capture_output=True, text=True
    )
    assert p.returncode == 1 and len(p.stderr.strip().splitlines()) == 1, p.stderr
    assert f"baseStepSize = {h!r}" in p.stderr and "stepSize = 0.125" in p.stderr
    assert not out.exists() or not any(out.iterdir())
