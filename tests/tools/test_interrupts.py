"""SIGINT and SIGTERM sent to a real `tav` process in the middle of its work: one line
("interrupted"), exit 130 (143), no traceback, no child process left (the process table is read
before the signal and after the exit), no temporary file left (TMPDIR is a folder of the test),
and what was finished kept: a simulation's rows so far, marked partial, a sweep's points done
(the rest with status `interrupted`), an SSP run's completed steps.

The signal goes to the process group when the test plays a terminal's Ctrl-C (it reaches the
command and every child it started), else to the command alone. The partial rows are checked
against the closed forms (tavmodel.closed_forms, dynamics 1), or against a complete shorter run.
"""

from __future__ import annotations

import contextlib
import os
import re
import shutil
import signal
import subprocess
import time
from pathlib import Path

import numpy as np
import psutil
import pytest

from tavmodel import closed_forms as cf
from tools_harness import CLOSED_FORM_REL, TAV, V_O, comments, read_csv

GLIDE = """
[mission]
planet = 0
dynamics = 1
stop_time = 300.0
output_interval = 0.001

[parameters]
upsilon_0 = 3.0
i_sp = 1e12

[[schedule]]
t = 0
eta = 0.5
Lambda = 2.0
"""


def start(args, cwd, tmpdir, group):
    env = dict(os.environ, TMPDIR=str(tmpdir))
    return subprocess.Popen(
        [TAV, *map(str, args)],
        cwd=cwd,
        env=env,
        stdout=subprocess.PIPE,
        stderr=open(Path(cwd) / "stderr.txt", "w"),
        text=True,
        start_new_session=group,
    )


def wait_for(cwd, pattern, proc, timeout=120):
    """Wait until the command's stderr (its progress bar) matches pattern."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        text = (Path(cwd) / "stderr.txt").read_text().replace("\r", "\n")
        if re.search(pattern, text):
            return
        assert proc.poll() is None, f"exited early: {text}"
        time.sleep(0.2)
    raise AssertionError(f"no {pattern!r} within {timeout} s")


def interrupt(proc, sig, group):
    family = [proc.pid] + [c.pid for c in psutil.Process(proc.pid).children(recursive=True)]
    if group:
        os.killpg(proc.pid, sig)
    else:
        proc.send_signal(sig)
    out, _ = proc.communicate(timeout=120)
    return out, family


def flood(proc, sig):
    """An impatient user: the signal again and again, every 5 ms, until the command exits (the
    later ones arrive while the partial result is written)."""
    family = [proc.pid] + [c.pid for c in psutil.Process(proc.pid).children(recursive=True)]
    end = time.monotonic() + 60
    while proc.poll() is None and time.monotonic() < end:
        with contextlib.suppress(ProcessLookupError):
            proc.send_signal(sig)
        time.sleep(0.005)
    out, _ = proc.communicate(timeout=120)
    return out, family


def assert_clean(proc, out, cwd, tmpdir, family, code, command):
    err = (Path(cwd) / "stderr.txt").read_text()
    lines = [
        x
        for x in err.replace("\r", "\n").splitlines()
        if x.strip() and "%|" not in x and "step/s" not in x and "point/s" not in x
    ]
    assert proc.returncode == code, err
    assert lines == [f"tav {command}: interrupted" if command else "tav: interrupted"], err
    assert "Traceback" not in err + out and "KeyboardInterrupt" not in err
    time.sleep(0.5)
    alive = []
    for pid in family:
        try:
            if psutil.Process(pid).status() != psutil.STATUS_ZOMBIE:
                alive.append(pid)
        except psutil.NoSuchProcess:
            pass
    assert not alive, f"left running: {alive}"
    assert os.listdir(tmpdir) == [], os.listdir(tmpdir)


@pytest.fixture()
def place(tmp_path):
    work, tmp = tmp_path / "work", tmp_path / "tmp"
    work.mkdir()
    tmp.mkdir()
    return work, tmp


@pytest.mark.parametrize(
    "sig, group, code",
    [(signal.SIGINT, True, 130), (signal.SIGTERM, False, 143), (signal.SIGINT, "flood", 130)],
)
def test_simulate_keeps_the_rows_flown(tav_fmu, place, sig, group, code):
    work, tmp = place
    glide = GLIDE.replace("eta = 0.5", "eta = 0.0").replace("Lambda = 2.0", "Lambda = 50.0")
    (work / "m.toml").write_text(glide.replace("upsilon_0 = 3.0", "upsilon_0 = 15.0"))
    (work / "out.csv").write_text("the previous run\n")
    proc = start(
        ["simulate", "m.toml", "--fmu", tav_fmu, "-o", "out.csv", "--progress"],
        work,
        tmp,
        group is True,
    )
    wait_for(work, r"[1-9]\d{3,}/\d+", proc)
    out, family = flood(proc, sig) if group == "flood" else interrupt(proc, sig, group)
    assert_clean(proc, out, work, tmp, family, code, "simulate")
    meta = comments(work / "out.csv")
    t = read_csv(work / "out.csv")
    n = len(t["time"])
    assert meta["status"].startswith(
        f"partial: interrupted ({signal.Signals(sig).name}) after {n} of up to 300001 rows"
    )
    assert 1000 < n < 300001 and f"wrote out.csv ({n} rows, partial)" in out
    assert np.allclose(t["time"], np.arange(n) * 0.001, rtol=0, atol=1e-9)
    # the rows are the flight: a glide from upsilon 15 at L/D 50 (VII.2), to 1e-8
    assert np.allclose(
        t["upsilon"], cf.upsilon(t["tau"], 15.0, 50.0, 0.0, V_O), rtol=CLOSED_FORM_REL
    )
    assert sorted(os.listdir(work)) == ["m.toml", "out.csv", "stderr.txt"]


@pytest.mark.parametrize(
    "sig, group, code, serial",
    [
        (signal.SIGINT, True, 130, False),
        (signal.SIGINT, True, 130, True),
        (signal.SIGTERM, False, 143, True),
        (signal.SIGINT, "flood", 130, True),
        (signal.SIGINT, "flood", 130, False),
    ],
)
def test_sweep_keeps_the_points_done(tav_fmu, place, sig, group, code, serial):
    """serial: --serial, or with --workers 1 the Dask path; "flood": the signal every 5 ms until
    the command exits, to the command alone."""
    work, tmp = place
    # 40 000 steps a point (the compiled master loop flies 12 000 in well under the time it
    # takes to see the progress bar and send the signal); the trajectories stay under the
    # default bound of 500 000 rows
    (work / "m.toml").write_text(GLIDE.replace("stop_time = 300.0", "stop_time = 40.0"))
    grid = ",".join(str(2.0 + 0.1 * i) for i in range(12))
    args = [
        "sweep",
        "m.toml",
        "--fmu",
        tav_fmu,
        "--grid",
        f"upsilon_0={grid}",
        "-o",
        "s.csv",
        "--trajectories",
        "t.csv",
        "--progress",
    ]
    args += ["--serial"] if serial else ["--workers", "1" if group == "flood" else "2"]
    proc = start(args, work, tmp, group is True)
    wait_for(work, r"\b[1-9]\d*/12\b", proc)
    out, family = flood(proc, sig) if group == "flood" else interrupt(proc, sig, group)
    if not serial:
        # the Dask cluster's processes are counted too: the command and a process per worker
        # (and spawn's resource tracker where the workers are spawned)
        assert len(family) >= 1 + (1 if group == "flood" else 2)
    assert_clean(proc, out, work, tmp, family, code, "sweep")
    s = read_csv(work / "s.csv")
    status = s["status"].tolist()
    ok = [i for i, x in enumerate(status) if x == "ok"]  # workers finish in any order
    assert 1 <= len(ok) < 12 and set(status) == {"ok", "interrupted"}
    assert (
        comments(work / "s.csv")["status"]
        == f"partial: interrupted ({signal.Signals(sig).name}) after {len(ok)} of 12 points"
    )
    t = read_csv(work / "t.csv")
    assert sorted(set(t["point"].tolist())) == ok
    for i in ok:  # each point done is its whole flight: L eta = 1 (VI.1's neutral case)
        rows = t["point"] == i
        assert len(t["time"][rows]) == 40001
        v0 = 2.0 + 0.1 * i
        assert np.allclose(
            t["upsilon"][rows], cf.upsilon(t["tau"][rows], v0, 2.0, 0.5, V_O), rtol=CLOSED_FORM_REL
        )


@pytest.mark.parametrize(
    "importer, sig, group, code",
    [
        ("libcosim", signal.SIGINT, False, 130),
        ("libcosim", signal.SIGINT, True, 130),
        ("fmpy", signal.SIGTERM, False, 143),
    ],
)
def test_ssp_run_keeps_the_steps_done(tav_fmu, place, importer, sig, group, code):
    work, tmp = place
    shutil.copyfile(tav_fmu, work / "TAV.fmu")
    sets = [
        "--set",
        "TAV.i_sp=1e12",
        "--set",
        "Propulsion.eta_0=0.5",
        "--set",
        "Propulsion.burnout_mass_ratio=0.01",
        "--set",
        "TAV.upsilon_0=3",
    ]
    for name, stop in (("long", "64"), ("short", "2")):
        p = subprocess.run(
            [
                TAV,
                "ssp",
                "build",
                "--tav",
                "TAV.fmu",
                "--propulsion",
                "Propulsion.fmu",
                "-o",
                f"{name}.ssp",
                "--stop-time",
                stop,
                "--step-size",
                "0.001953125",
                *sets,
            ],
            cwd=work,
            capture_output=True,
            text=True,
        )
        assert p.returncode == 0, p.stderr
    p = subprocess.run(
        [TAV, "ssp", "run", "short.ssp", "--importer", importer, "--output-dir", "short"],
        cwd=work,
        capture_output=True,
        text=True,
    )
    assert p.returncode == 0, p.stderr
    proc = start(
        ["ssp", "run", "long.ssp", "--importer", importer, "--output-dir", "out", "--progress"],
        work,
        tmp,
        group,
    )
    wait_for(work, r"[1-9]\d{3,}/32768", proc)
    out, family = interrupt(proc, sig, group)
    if importer == "libcosim":
        assert len(family) >= 2  # the libcosim child
    assert_clean(proc, out, work, tmp, family, code, "ssp")
    path = work / "out" / f"long_{importer}.csv"
    t = read_csv(path)
    n = len(t["time"])
    assert (
        comments(path)["status"]
        == f"partial: interrupted ({signal.Signals(sig).name}) after {n} steps"
    )
    assert 1024 < n < 32768
    assert np.array_equal(t["time"], np.arange(1, n + 1) * 0.001953125)
    full = read_csv(work / "short" / f"short_{importer}.csv")
    for name in full:  # the steps kept are those of a run that was not interrupted
        assert np.array_equal(t[name][:1024], full[name]), name
    assert not (work / "out" / f"long_{importer}.png").exists()


def _caught(pid):
    """The signals a process catches (SigCgt of /proc/PID/status), as a set of numbers."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("SigCgt:"):
            mask = int(line.split()[1], 16)
            return {i + 1 for i in range(64) if mask >> i & 1}
    return set()


@pytest.mark.skipif(not Path("/proc/self/status").exists(), reason="needs Linux's /proc")
def test_a_signal_during_the_imports_is_one_line(place):
    """The handlers go in before the heavy imports (numpy, a quarter of a second): the command
    is stopped (SIGSTOP) as soon as it catches SIGTERM (Python itself catches only SIGINT), numpy
    is not loaded yet, and a SIGINT then ends it with one line and 130."""
    work, tmp = place
    proc = start(["map", "--Lambda", "2", "--upsilon-0", "3", "-o", "map.csv"], work, tmp, False)
    end = time.monotonic() + 60
    while signal.SIGTERM not in _caught(proc.pid):
        assert proc.poll() is None and time.monotonic() < end, "never caught SIGTERM"
    os.kill(proc.pid, signal.SIGSTOP)
    try:
        maps = Path(f"/proc/{proc.pid}/maps").read_text()
        assert "_multiarray_umath" not in maps, "numpy was imported before the handlers"
        os.kill(proc.pid, signal.SIGINT)
    finally:
        os.kill(proc.pid, signal.SIGCONT)
    out, _ = proc.communicate(timeout=60)
    assert_clean(proc, out, work, tmp, [proc.pid], 130, "")


@pytest.mark.skipif(not hasattr(os, "fork"), reason="the platform cannot fork")
def test_a_child_forked_while_children_start_has_the_signals_of_a_spawned_one():
    """The local Dask cluster forks its workers on Linux (tavtools.sweep.engine.WORKER_START):
    a worker must not inherit the command's SIGTERM handler (it would take the nanny's
    terminate for the user's stop) nor a recorded stop, and must ignore a terminal's Ctrl-C
    (the command stops its workers itself), as a spawned worker does."""
    from tavtools import interrupt as it

    def forked():
        r, w = os.pipe()
        pid = os.fork()
        if pid == 0:  # the child: report and leave at once
            os.write(w, repr((signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM),
                              it.requested())).encode())  # fmt: skip
            os._exit(0)
        os.close(w)
        with os.fdopen(r) as f:
            text = f.read()
        assert os.waitpid(pid, 0)[1] == 0
        return text

    with it.handling():
        assert signal.getsignal(signal.SIGTERM) is it._handler
        with it.ignored_by_children():
            inside = forked()
        after = forked()  # a fork of the command outside a start keeps its handlers
    assert inside == repr((signal.SIG_IGN, signal.SIG_DFL, None))
    assert after == repr((it._handler, it._handler, None))
