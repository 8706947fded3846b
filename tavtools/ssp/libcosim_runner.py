"""Running an SSP package with OSP's libcosim (libcosimpy, CosimExecution.from_ssp_file) in a
child process (libcosim_child.py): a crash of the C++ master must not take the command down,
and the FMUs' Python (pythonfmu) runs in that process. The child steps in chunks (about 1 % of
the run each) and reports each; a SIGINT/SIGTERM stops it after its current chunk (libcosim's
C++ loop cannot be interrupted inside one), keeping the samples so far."""

from __future__ import annotations

import json
import re
import signal
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Optional, Union

from .. import interrupt
from .. import progress as _progress
from ..limits import Limits
from .errors import PartialSystemRun, SspError
from .reader import SSD_NAME, experiment, read_system

PathLike = Union[str, Path]
#: the child program: argv ssp, spec.json, out.json (it imports libcosimpy, never tavmodel)
CHILD = Path(__file__).resolve().with_name("libcosim_child.py")


def run_libcosim(
    ssp: PathLike,
    stop_time: Optional[float] = None,
    step_size: Optional[float] = None,
    limits: Optional[Limits] = None,
    progress: Optional[bool] = False,
    label: Optional[PathLike] = None,
) -> tuple:
    """Run with libcosim (libcosimpy) in a child process; returns (columns, rows, note), rows[k][0]
    = t_{k+1}, note a message when the run ended before the stop time (else None). ssp: a checked
    copy (checked_copy). A SIGINT/SIGTERM stops the child after its current chunk of steps and
    raises PartialSystemRun with the rows it completed; the child never outlives the call."""
    label = label or ssp
    system = read_system(Path(ssp), label, limits)
    if not system.literal_prefixes:
        raise SspError(
            f"{label}: libcosim needs the literal prefixes ssd:, ssc:, ssv: in {SSD_NAME}"
        )
    start, stop, h, n = experiment(system, stop_time, step_size, limits)
    if start != 0.0:
        raise SspError(f"startTime = {start!r}: this runner supports startTime 0 only")
    step_ns, stop_ns = round(h * 1e9), round(stop * 1e9)
    if step_ns * n != stop_ns or abs(step_ns - h * 1e9) > 1e-6:
        raise SspError(
            f"the step size {h!r} and stop time {stop!r} must be whole numbers of "
            f"nanoseconds (libcosim counts time in integer ns)"
        )
    columns = system.recorded()
    keys = [f"{comp}.{name}" for comp, name, _ in columns]
    with tempfile.TemporaryDirectory(prefix="tav_libcosim_") as tmp:
        tmp = Path(tmp)
        spec, out, err = tmp / "spec.json", tmp / "out.json", tmp / "stderr.txt"
        spec.write_text(
            json.dumps({"step_ns": step_ns, "stop_ns": stop_ns, "n": n, "columns": columns})
        )
        stopped = None
        bar = _progress.bar(n, "step", progress)
        with open(err, "w") as err_f:
            proc = subprocess.Popen(
                [sys.executable, str(CHILD), str(Path(ssp).resolve()), str(spec), str(out)],
                stdout=subprocess.PIPE,
                stderr=err_f,
                text=True,
                cwd=tmp,
            )
            lines = []
            try:
                try:
                    for line in proc.stdout:
                        if line.startswith("STEP ") and bar is not None:
                            bar.update(int(line.split()[1]) - bar.n)
                        elif not line.startswith("STEP "):
                            lines.append(line)
                    proc.wait()
                except interrupt.Interrupted as e:
                    stopped = e
                    _stop_child(proc)
            finally:
                if proc.poll() is None:
                    proc.kill()
                    proc.wait()
                proc.stdout.close()
                if bar is not None:
                    bar.close()
        if stopped is None and (proc.returncode != 0 or not out.exists()):
            text = err.read_text(errors="replace") + "".join(lines)
            found = [x for x in text.strip().splitlines() if x.strip()]
            # the first error libcosim logged is the cause; else the child's last words
            errors = [x for x in found if "[error]" in x or "[fatal]" in x]
            why = errors[0] if errors else found[-1] if found else "no message"
            why = re.sub(r"^(\s*\[[^\]]*\])+\s*", "", why)  # time, thread, level, status
            if proc.returncode < 0:
                why = f"{why} (libcosim was killed by signal {-proc.returncode})"
            raise SspError(f"libcosim failed: {why}")
        res = (
            json.loads(out.read_text()) if out.exists() else {"columns": [], "ok": False, "t_ns": 0}
        )
    rows = _libcosim_rows(res)
    if stopped is not None:
        raise PartialSystemRun(stopped.signum, keys, rows)
    note = None
    if not res["ok"] or res["t_ns"] != stop_ns:
        note = (
            f"libcosim stopped at t = {res['t_ns'] / 1e9!r} before the stop time "
            f"{stop!r}: a component ended the run (a Discard ends a libcosim run, e.g. TAV "
            f"reaching orbit or rest); the rows end at the last completed step"
        )
    return keys, rows, note


def _stop_child(proc, grace=30.0):
    """Ask the child to stop after its current chunk (SIGTERM) and wait; kill it if it hangs.
    Signals arriving meanwhile are only recorded."""
    with interrupt.deferred():
        if proc.poll() is None:
            proc.send_signal(signal.SIGTERM)
        try:
            for _ in proc.stdout:
                pass
            proc.wait(timeout=grace)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


def _libcosim_rows(res):
    if not res["columns"]:
        return []
    first = res["columns"][0]
    m = len(first["values"])
    for col in res["columns"]:
        if col["step"] != list(range(1, m + 1)) or len(col["values"]) != m:
            raise SspError("libcosim's observer returned inconsistent samples")
    return [
        [first["t_ns"][k] / 1e9] + [col["values"][k] for col in res["columns"]] for k in range(m)
    ]
