"""The native TAV.fmu in importers nobody here wrote: fmusim (the FMI Project's reference
simulator; CS and ME, FMI 2.0 and 3.0), FMUComplianceChecker, OSP's libcosim (libcosimpy), and
the project's own plain C master (tests/c_host/tav_host.c).

fmusim and fmuCheck come from build/third_party (built from ../shared/third_party/build.sh);
without them those tests are skipped with that reason. Tolerances as in test_native.py (CS:
1e-9 against the closed forms) and test_native_me.py (ME at a solver tolerance of 1e-13: 1e-8).
"""

import json
import os
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

import fmu_oracles as oracles
from tavmodel import closed_forms as cf

ROOT = Path(__file__).resolve().parents[2]
V_O = oracles.V_O


@pytest.fixture(scope="module", params=[2, 3], ids=["fmi2", "fmi3"])
def native(request, native_fmu, native3_fmu):
    return native_fmu if request.param == 2 else native3_fmu


def fmusim(tools, fmu, tmp_path, kind, stop, dt, tol=None, **start):
    out = tmp_path / f"fmusim_{kind}.csv"
    cmd = [
        str(tools.fmusim),
        "--interface-type",
        kind,
        "--stop-time",
        str(stop),
        "--output-interval",
        str(dt),
        "--output-file",
        str(out),
        "--logging-on",
    ]
    if kind == "me":
        cmd += ["--solver", "cvode", "--tolerance", str(tol)]
    for k, v in start.items():
        cmd += ["--start-value", k, str(v)]
    res = subprocess.run(cmd + [str(fmu)], capture_output=True, text=True, timeout=120)
    return res, np.genfromtxt(out, delimiter=",", names=True)


STOPS = [  # (start values, the stop's closed-form time, its name)
    (
        dict(dynamics=1, upsilon_0=3.0, Lambda=4.0, eta=0.5),
        float(cf.time_to_orbit(3.0, 4.0, 0.5, V_O)),
        "orbit",
    ),
    (
        dict(dynamics=1, upsilon_0=15.0, Lambda=3.0, eta=0.0),
        float(cf.tau_from_upsilon(0.01, 15.0, 3.0, 0.0, V_O)),
        "rest",
    ),
]


@pytest.mark.parametrize("kind", ["cs", "me"])
@pytest.mark.parametrize("start, end, name", STOPS, ids=[s[2] for s in STOPS])
def test_fmusim_flies_to_the_stop_against_the_closed_forms(
    third_party, native, tmp_path, kind, start, end, name
):
    res, d = fmusim(third_party, native, tmp_path, kind, 60.0, 0.05, tol=1e-13, **start)
    assert res.returncode == 0, res.stdout[-2000:] + res.stderr[-2000:]
    assert "[Error]" not in res.stdout + res.stderr
    v0, lam, eta = start["upsilon_0"], start["Lambda"], start["eta"]
    exact = cf.upsilon(d["time"], v0, lam, eta, V_O)
    fast = (exact > 0.1) & (d["event"] == 0)
    tol = 1e-9 if kind == "cs" else 1e-8
    assert np.max(np.abs(d["upsilon"][fast] - exact[fast]) / exact[fast]) < tol
    last = d[-1]  # fmusim records the point after the event update: the stop itself
    assert last["event"] == oracles.EVENT_CODES[name]
    assert last["event_time"] == pytest.approx(end, rel=tol, abs=0)
    assert last["upsilon"] == (V_O if name == "orbit" else 0.01)
    assert f"{name}: the flight stopped" in res.stdout + res.stderr


def test_fmusim_model_exchange_finds_the_ground(third_party, native, tmp_path):
    start = oracles.TERMINAL_EVENTS["ground"]
    expected, _ = oracles.expected_event("ground")
    res, d = fmusim(third_party, native, tmp_path, "me", 2000.0, 1.0, tol=1e-13, **start)
    assert res.returncode == 0, res.stdout[-2000:]
    last = d[-1]
    assert last["event"] == 3 and last["h"] == 0.0
    assert last["event_time"] == pytest.approx(expected["event_time"], rel=1e-8, abs=0)
    assert last["V"] == pytest.approx(expected["V"], rel=1e-8, abs=0)


@pytest.mark.parametrize("kind", ["me", "cs"])
def test_fmu_compliance_checker_reports_nothing(third_party, native_fmu, tmp_path, kind):
    """FMUComplianceChecker (FMI 1.0/2.0 only) on the FMI 2.0 FMU, both interfaces, with its
    default experiment."""
    out = tmp_path / f"check_{kind}.csv"
    res = subprocess.run(
        [str(third_party.fmucheck), "-k", kind, "-l", "4", "-o", str(out), str(native_fmu)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    text = res.stdout + res.stderr
    assert res.returncode == 0, text[-3000:]
    report = text[text.rindex("Checker reported:") :]
    assert "0 Warning(s)" in report and "0 Error(s)" in report, report
    assert out.exists() and out.stat().st_size > 0


def _libcosim(fmu, tmp_path, start, until):
    script = Path(__file__).resolve().parents[1] / "programs" / "libcosim_last_values.py"
    res = subprocess.run(
        [sys.executable, str(script), str(fmu), json.dumps(start), str(until)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    line = next((x for x in res.stdout.splitlines() if x.startswith("RESULT ")), None)
    assert line, res.stdout[-2000:] + res.stderr[-2000:]
    return json.loads(line[7:])


def test_libcosim_flies_the_boost_against_the_closed_forms(native_fmu, tmp_path):
    r = _libcosim(native_fmu, tmp_path, dict(dynamics=1, upsilon_0=3.0, Lambda=4.0, eta=0.5), 20.0)
    assert r["ok"] and r["tau"] == pytest.approx(20.0, rel=1e-15)
    assert r["upsilon"] == pytest.approx(float(cf.upsilon(20.0, 3.0, 4.0, 0.5, V_O)), rel=1e-9)
    assert r["Delta"] == pytest.approx(float(cf.distance(20.0, 3.0, 4.0, 0.5, V_O)), rel=1e-9)


def test_libcosim_run_ends_at_the_stop(native_fmu, tmp_path):
    """A Discard ends a libcosim run: simulate_until answers False; the last completed step is
    the last observed point (libcosim reads no outputs after a Discarded step)."""
    end = float(cf.time_to_orbit(3.0, 4.0, 0.5, V_O))
    r = _libcosim(native_fmu, tmp_path, dict(dynamics=1, upsilon_0=3.0, Lambda=4.0, eta=0.5), 60.0)
    assert not r["ok"]
    assert end - 0.05 - 1e-9 <= r["tau"] < end
    assert r["upsilon"] == pytest.approx(float(cf.upsilon(r["tau"], 3.0, 4.0, 0.5, V_O)), rel=1e-9)


def test_the_project_s_c_host_flies_the_native_fmu(native_fmu, tmp_path):
    """tests/c_host/tav_host.c, written for the pythonfmu FMU, runs the native one unchanged
    and without any Python: the boost to orbit against the closed forms, a bit-identical
    replay from an FMU state, 20 instantiate/free cycles, dlclose, a clean exit."""
    host = tmp_path / "tav_host"
    subprocess.run(
        [
            "gcc",
            "-std=c99",
            "-O2",
            "-o",
            str(host),
            str(ROOT / "tests" / "c_host" / "tav_host.c"),
            "-ldl",
        ],
        check=True,
    )
    d = tmp_path / "TAV"
    with zipfile.ZipFile(native_fmu) as z:
        z.extractall(d)
    env = {k: v for k, v in os.environ.items() if not k.startswith("PYTHON")}
    env["PATH"] = "/usr/bin:/bin"  # no Python on the way: the FMU needs none
    res = subprocess.run(
        [str(host), str(d), "--state", "100", "--cycles", "20", "--dlclose"],
        capture_output=True,
        text=True,
        env=env,
        timeout=60,
    )
    assert res.returncode == 0 and res.stderr == "", res.stderr
    lines = res.stdout.splitlines()
    assert "# replay_equal 1 (state after step 100, replayed steps 101..491)" in lines
    assert sum(1 for x in lines if x.startswith("# run ") and "terminated 1" in x) == 20
    rows = [x.split(",") for x in lines if x and not x.startswith("#")]
    header, data = rows[0], np.array(rows[1:], dtype=float)
    col = {n: i for i, n in enumerate(header)}
    flying = data[:, col["event"]] == 0
    t = data[flying, col["tau"]]
    exact = cf.upsilon(t, 3.0, 4.0, 0.5, V_O)
    assert np.max(np.abs(data[flying, col["upsilon"]] - exact) / exact) < 1e-9
    last = data[-1]
    assert last[col["event"]] == 1
    assert last[col["event_time"]] == pytest.approx(
        float(cf.time_to_orbit(3.0, 4.0, 0.5, V_O)), rel=1e-9
    )
