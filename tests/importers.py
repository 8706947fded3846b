"""Running FMUs in importers nobody here wrote: fmusim (Reference-FMUs 0.0.39, the FMI Project's
reference simulator) and fmuCheck.linux64 (FMUComplianceChecker with FMI Library 2.0.3), built
from ../shared/third_party by its build.sh (tests/conftest.py, fixture `third_party`), and fmpy
on the same settings for comparison.

What the importers do differently (measured; docs/importers.md):
- fmusim ends a run at the first status other than OK, writes 16 significant digits, stamps the
  last row of an FMI 2.0 run that stopped with fmi2LastSuccessfulTime, and of an FMI 3.0 run
  with lastSuccessfulTime when started with --early-return-allowed (else with the step's end);
  it interpolates CSV inputs linearly between rows, a repeated time stamp being a step.
- fmuCheck adds the step to the time (exact with h = 1/16), writes 17 digits, stamps every row
  with its own time (the end of the step, also the last one), interpolates its input file as
  v1 (1 - l) + v2 l (a held value can come out an ulp off, so give it a row at every
  communication point) and sets every input-file column before every step, so it can set a
  parameter (fixed after initialisation) only to see it refused.
"""

from __future__ import annotations

import csv
import math
import os
import re
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from tavtools.shim import find_libpython

ROOT = Path(__file__).resolve().parent.parent
SHARED_THIRD_PARTY = ROOT.parent / "shared" / "third_party"
THIRD_PARTY = ROOT / "build" / "third_party"
REL = 1e-12  # importer against fmpy: the same FMU, the same arithmetic; the CSV's 16 digits


def plain_env(**changes) -> dict:
    """The environment of a plain C program: os.environ without this session's Python variables
    (PYTHON*, VIRTUAL_ENV) and without LD_PRELOAD, LD_LIBRARY_PATH, TAV_LIBPYTHON; `changes`
    set (None removes)."""
    env = {
        k: v
        for k, v in os.environ.items()
        if not k.startswith("PYTHON")
        and k
        not in (
            "LD_PRELOAD",
            "LD_LIBRARY_PATH",
            "TAV_LIBPYTHON",
            "VIRTUAL_ENV",
            "PYTEST_CURRENT_TEST",
        )
    }
    for k, v in changes.items():
        if v is None:
            env.pop(k, None)
        else:
            env[k] = str(v)
    return env


def python_home() -> str:
    """PYTHONHOME of this interpreter's installation (prefix:exec_prefix when they differ)."""
    if sys.base_prefix == sys.base_exec_prefix:
        return sys.base_prefix
    return f"{sys.base_prefix}:{sys.base_exec_prefix}"


def importer_env(lookup: bool = False, **changes) -> dict:
    """The environment of a C importer, as docs/importers.md recommends: this interpreter's
    libpython (TAV_LIBPYTHON) and installation (PYTHONHOME), no user site-packages; none of this
    session's Python variables. lookup=True leaves TAV_LIBPYTHON out: the FMU finds libpython
    itself."""
    libpython = None if lookup else find_libpython()
    return plain_env(
        **{
            "PYTHONHOME": python_home(),
            "PYTHONNOUSERSITE": "1",
            "TAV_LIBPYTHON": libpython,
            **changes,
        }
    )


def read_csv(path: Path) -> dict:
    """{column: float array} of an importer's CSV (quoted or bare names)."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        return {}
    names = [n.strip().strip('"') for n in rows[0]]
    data = np.array([[float(x) for x in r] for r in rows[1:] if r], dtype=float)
    data = data.reshape(-1, len(names))
    return {n: data[:, i] for i, n in enumerate(names)}


def write_input_csv(path: Path, signal) -> Path:
    """A structured array (time first, a repeated time a step) as the CSV both importers read;
    floats written with repr, so they read back bit for bit."""
    names = signal.dtype.names
    with open(path, "w", newline="") as f:
        f.write(",".join(f'"{n}"' for n in names) + "\n")
        for row in signal:
            f.write(",".join(repr(float(x)) for x in row) + "\n")
    return path


def signal(rows, names):
    """A structured array fmpy takes as input, from rows (time, value, ...)."""
    return np.array(
        [tuple(map(float, r)) for r in rows],
        dtype=[("time", np.float64)] + [(n, np.float64) for n in names],
    )


def dense(rows, names, h, stop, repeat_steps=False):
    """The piecewise-constant signal of `rows` (time, value, ...; a repeated time is a step)
    sampled at every communication point k h up to stop: a row each, so that the importers read
    the held values exactly (fmpy's w0 v0 + w1 v1 and fmuCheck's v1 (1 - l) + v2 l between two
    rows of one value can be an ulp off it, which the FMU takes as a new input). repeat_steps
    keeps a repeated time stamp at each step (fmpy and fmusim: a step there); without, the value
    changes from one row to the next (fmuCheck, which takes the first of two rows at a time)."""
    steps = [(float(r[0]), tuple(r[1:])) for r in rows]
    out = []
    for k in range(int(round(stop / h)) + 1):
        t = k * h
        before = [v for t_step, v in steps if t_step < t]
        at = [v for t_step, v in steps if t_step <= t]
        value = at[-1]
        if repeat_steps and before and before[-1] != value:
            out.append((t, *before[-1]))
        out.append((t, *value))
    return signal(out, names)


@dataclass
class Run:
    """One importer process: exit code, output, the result table and (fmuCheck) its summary."""

    returncode: int
    stdout: str
    stderr: str
    result: dict = field(default_factory=dict)

    def __repr__(self):
        return (
            f"rc = {self.returncode}\n--- stdout (tail)\n{self.stdout[-4000:]}\n"
            f"--- stderr (tail)\n{self.stderr[-2000:]}"
        )

    @property
    def text(self):
        return self.stdout + self.stderr

    def summary(self):
        """fmuCheck's counts: (FMU warnings and errors, checker warnings, checker errors)."""
        m = re.search(
            r"FMU reported:\s+(\d+) warning\(s\) and error\(s\)\s+Checker reported:\s+"
            r"(\d+) Warning\(s\)\s+(\d+) Error\(s\)",
            self.text,
        )
        assert m, self
        return tuple(int(x) for x in m.groups())


def fmusim(
    tools,
    fmu,
    out_dir: Path,
    start_values=None,
    inputs=None,
    stop_time=None,
    output_interval=None,
    early_return=False,
    logging_on=True,
    env=None,
    timeout=300,
) -> Run:
    """fmusim on `fmu` with --start-value for each of `start_values`, an input CSV from the
    structured array `inputs`; the result (--output-file) read back."""
    out_dir.mkdir(parents=True, exist_ok=True)
    out = out_dir / "fmusim_out.csv"
    cmd = [str(tools.fmusim)]
    for name, value in (start_values or {}).items():
        cmd += ["--start-value", name, repr(value) if isinstance(value, float) else str(value)]
    if inputs is not None:
        cmd += ["--input-file", str(write_input_csv(out_dir / "fmusim_in.csv", inputs))]
    if stop_time is not None:
        cmd += ["--stop-time", repr(float(stop_time))]
    if output_interval is not None:
        cmd += ["--output-interval", repr(float(output_interval))]
    if early_return:
        cmd.append("--early-return-allowed")
    if logging_on:
        cmd.append("--logging-on")
    cmd += ["--output-file", str(out), str(fmu)]
    proc = subprocess.run(
        cmd,
        capture_output=True,
        text=True,
        timeout=timeout,
        cwd=out_dir,
        env=env if env is not None else importer_env(),
    )
    return Run(proc.returncode, proc.stdout, proc.stderr, read_csv(out) if out.is_file() else {})


def fmucheck(
    tools,
    fmu,
    out_dir: Path,
    inputs=None,
    stop_time=None,
    step=None,
    every_step=True,
    env=None,
    timeout=300,
) -> Run:
    """fmuCheck.linux64 (log level 4: info) on `fmu`, -i input CSV from `inputs`, -s, -h,
    -n 0 (a row at every step) unless every_step is False; the result (-o) read back."""
    out_dir.mkdir(parents=True, exist_ok=True)
    out = out_dir / "fmucheck_out.csv"
    cmd = [str(tools.fmucheck), "-l", "4", "-o", str(out), "-t", str(out_dir)]
    if inputs is not None:
        cmd += ["-i", str(write_input_csv(out_dir / "fmucheck_in.csv", inputs))]
    if stop_time is not None:
        cmd += ["-s", repr(float(stop_time))]
    if step is not None:
        cmd += ["-h", repr(float(step))]
    if every_step:
        cmd += ["-n", "0"]
    cmd.append(str(fmu))
    proc = subprocess.run(
        cmd,
        capture_output=True,
        text=True,
        timeout=timeout,
        cwd=out_dir,
        env=env if env is not None else importer_env(),
    )
    return Run(
        proc.returncode,
        proc.stdout,
        proc.stderr,
        read_csv(out) if out.is_file() and out.stat().st_size else {},
    )


def fmpy_run(
    fmu, start_values=None, inputs=None, stop_time=None, output_interval=None, early_return=False
):
    """fmpy.simulate_fmu in this process on the same settings: ({column: array}, [(status,
    category, message)], the exception it raised or None)."""
    from fmpy import simulate_fmu
    from fmpy.fmi1 import FMICallException

    log = []

    def logger(*args):  # FMI 2.0: (env, instance, status, category, message); FMI 3.0: (env,
        log.append((int(args[-3]), args[-2].decode(), args[-1].decode()))  # status, cat, msg)

    kw = dict(
        start_values=dict(start_values or {}), input=inputs, logger=logger, debug_logging=True
    )
    if stop_time is not None:
        kw["stop_time"] = stop_time
    if output_interval is not None:
        kw["output_interval"] = output_interval
    if early_return:
        kw["early_return_allowed"] = True
    try:
        res = simulate_fmu(str(fmu), **kw)
    except FMICallException as e:
        return {}, log, e
    return {n: np.asarray(res[n], dtype=float) for n in res.dtype.names}, log, None


def assert_same(a: dict, b: dict, what: str, rtol: float = REL, time_atol: float = 0.0):
    """Every column the two results share, row for row, to rtol (times also to time_atol)."""
    names = [n for n in a if n in b]
    assert "time" in names and len(names) > 1, (what, list(a), list(b))
    assert len(a["time"]) == len(b["time"]), f"{what}: {len(a['time'])} rows vs {len(b['time'])}"
    np.testing.assert_allclose(
        a["time"], b["time"], rtol=rtol, atol=time_atol, err_msg=f"{what}: time"
    )
    for n in names:
        if n != "time":
            np.testing.assert_allclose(a[n], b[n], rtol=rtol, atol=0, err_msg=f"{what}: {n}")


def reached_end(result: dict, stop_time: float) -> str:
    """'stop' if the run's last row is at the stop time, 'event' if it holds a stop (event != 0,
    at event_time); else AssertionError."""
    t, event = result["time"], result["event"]
    assert np.all(np.diff(t) > 0), "two rows share a time stamp"
    if event[-1] != 0:
        return "event"
    assert math.isclose(t[-1], stop_time, rel_tol=1e-12, abs_tol=1e-12), (t[-1], stop_time)
    return "stop"


__all__ = [
    "REL",
    "ROOT",
    "Run",
    "SHARED_THIRD_PARTY",
    "THIRD_PARTY",
    "assert_same",
    "dense",
    "fmpy_run",
    "fmucheck",
    "fmusim",
    "importer_env",
    "plain_env",
    "python_home",
    "reached_end",
    "read_csv",
    "signal",
    "write_input_csv",
]
