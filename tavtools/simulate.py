"""Running a mission (tavtools.mission) through TAV.fmu: the compiled master loop or fmpy's.

A flight is flown by one of two masters with the same rows bit for bit: "c", the compiled loop
of tavtools.master (the default: fmpy's loop in C, one instance per process reset between
flights), or "fmpy", fmpy.simulate_fmu with our own logger always (fmpy's log proxy has one
global target, see tests/fmu_harness.py). Where the compiled loop cannot be built or the FMU is
not FMI 2.0 Co-Simulation, "c" falls back to fmpy's loop with one warning line. The FMU is a
.fmu file (checked as an untrusted archive and extracted by us, tavtools.archives) or an
already-extracted directory. A SIGINT/SIGTERM stops a run between two communication steps (fmpy)
or two slices of the compiled loop (tavtools.interrupt) and keeps the rows flown (PartialRun).
"""

from __future__ import annotations

import contextlib
import math
import os
import sys
from pathlib import Path
from typing import Any, Callable, Optional, Sequence, Union

import numpy as np

from tavmodel.codes import EVENTS

from . import interrupt
from . import progress as _progress
from .limits import Limits
from .mission import Mission, finish
from .model_description import input_names, output_names, read_model_description, variables

PathLike = Union[str, Path]
#: the masters a flight can be flown by (--master)
MASTERS = ("c", "fmpy")


class SimulationError(RuntimeError):
    """The FMU refused or failed: one line, with the FMU's own error message when it logged one."""


class PartialRun(interrupt.Interrupted):
    """A run stopped by SIGINT/SIGTERM between two communication steps: the rows flown so far
    (result, a structured array like fmpy's) and the FMU's log."""

    def __init__(self, signum: int, result: np.ndarray, log: list) -> None:
        super().__init__(signum)
        self.result, self.log = result, log


def input_signal(mission: Mission, md: Any) -> np.ndarray:
    """fmpy's input signal: every FMU input, piecewise constant, a repeated time stamp is a step."""
    names = input_names(md)
    vs = variables(md)
    value = {n: float(vs[n].start) for n in names}
    value.update(mission.constants)
    rows = []
    steps = [s for s in mission.schedule if s["t"] < mission.stop_time]
    if not steps or steps[0]["t"] > 0.0:
        rows.append((0.0, *(value[n] for n in names)))
    for step in steps:
        if rows:
            rows.append((step["t"], *(value[n] for n in names)))
        value.update({k: v for k, v in step.items() if k != "t"})
        rows.append((step["t"], *(value[n] for n in names)))
    rows.append((mission.stop_time, *(value[n] for n in names)))
    return np.array(rows, dtype=[("time", np.float64)] + [(n, np.float64) for n in names])


def fmpy_arguments(mission: Mission, md: Any, limits: Optional[Limits] = None) -> dict:
    """The keyword arguments of fmpy.simulate_fmu for this mission (plain data, picklable)."""
    finish(mission, md, limits)
    return dict(
        start_values=dict(mission.parameters),
        input=input_signal(mission, md),
        start_time=0.0,
        stop_time=mission.stop_time,
        output_interval=mission.output_interval,
        output=output_names(md) + input_names(md),
    )


def _text(b: Any) -> str:
    return b.decode(errors="replace") if isinstance(b, bytes) else str(b)


class _Log:
    """Our own fmpy logger: collects (status, category, message) of every FMU log call."""

    def __init__(self):
        self.lines = []

    def __call__(self, *args):
        # fmpy calls an FMI 2.0 logger with (component, instance, status, category, message)
        # and an FMI 3.0 one with (instance environment, status, category, message)
        status, category, message = args[-3:]
        self.lines.append((int(status), _text(category), _text(message)))

    def errors(self):
        return [m for s, _, m in self.lines if s >= 3]

    def messages(self):
        return [m for _, _, m in self.lines]


@contextlib.contextmanager
def _cwd_kept(here: str):
    """The working folder back where it was: fmpy (0.3.32, fmi1._FMU.__init__) changes into the
    FMU's binaries/ folder to load the library and, when the load fails, stays there, a folder
    the caller then removes, leaving the process in none."""
    try:
        yield
    finally:
        try:
            now = os.getcwd()
        except FileNotFoundError:
            now = None
        if now != here:
            os.chdir(here)


def run_fmpy(
    fmu: PathLike,
    md: Any,
    kwargs: dict,
    step_finished: Optional[Callable[[float, Any], Any]] = None,
) -> tuple:
    """One fmpy.simulate_fmu run; returns (structured result, log lines). fmu is an extracted
    FMU directory (or a .fmu file, which fmpy then extracts itself); md its model description
    (not read again). A SIGINT/SIGTERM during the run stops it after the current communication
    step and raises PartialRun with the rows so far."""
    from fmpy import simulate_fmu
    from fmpy.fmi1 import FMICallException

    log = _Log()
    recorder = []
    here = os.getcwd()

    def finished(time, rec):
        if not recorder:
            recorder.append(rec)
        if step_finished is not None:
            step_finished(time, rec)
        return interrupt.requested() is None

    try:
        with interrupt.deferred(), _cwd_kept(here):
            result = simulate_fmu(
                str(fmu),
                model_description=md,
                logger=log,
                debug_logging=True,
                step_finished=finished,
                **kwargs,
            )
    except FMICallException as e:
        errors = log.errors()
        raise SimulationError(f"{errors[-1]} ({e})" if errors else str(e)) from None
    except Exception as e:
        errors = log.errors()
        msg = " ".join(str(e).split())
        raise SimulationError(f"{errors[-1]} ({msg})" if errors else msg) from None
    if interrupt.requested() is not None:
        raise PartialRun(interrupt.requested(), result, log.messages())
    return result, log.messages()


_COMPILED = {}  # (extracted directory, FMU instantiation token) -> Master, per process
_WARNED = []


def _warn_once(text: str) -> None:
    if not _WARNED:
        _WARNED.append(text)
        print(f"warning: {text}; flying with fmpy's loop instead", file=sys.stderr)


def compiled_master(directory: PathLike, md: Any) -> Any:
    """This process's compiled-loop instance of the extracted FMU (made once, reset between
    flights), or None after one warning line when the loop cannot fly it here."""
    from .master import FlightError, Master, MasterUnavailable
    from .master.loop import BinaryUnloadable

    key = (str(directory), md.guid)
    if key not in _COMPILED:
        try:
            _COMPILED[key] = Master(directory, md)
        except BinaryUnloadable:
            _COMPILED[key] = None  # fmpy's loop fails to load it too, and says why
        except MasterUnavailable as e:
            _warn_once(str(e))
            _COMPILED[key] = None
        except FlightError as e:
            raise SimulationError(_message(e.log, str(e))) from None
    return _COMPILED[key]


def _message(log: list, call: str) -> str:
    errors = [m for s, _, m in log if s >= 3]
    return f"{errors[-1]} ({call})" if errors else call


def _sample_bound(kwargs: dict) -> int:
    """More samples than fmpy's loop can take on this flight: one per regular point, one per
    input event, the first and the stop."""
    span = (kwargs["stop_time"] - kwargs["start_time"]) / kwargs["output_interval"]
    events = 0 if kwargs.get("input") is None else len(kwargs["input"])
    return int(min(math.ceil(span), 2**62)) + events + 3


def fly(
    fmu: PathLike,
    md: Any,
    kwargs: dict,
    master: str = "c",
    trajectory: bool = True,
    every: int = 1,
    step_finished: Optional[Callable[[int], Any]] = None,
    watch: Optional[Sequence[str]] = None,
) -> Any:
    """One flight of fmpy_arguments `kwargs` on the extracted FMU by `master` ("c" or "fmpy");
    returns a tavtools.master.Flown (the rows when `trajectory`, every `every`-th and the last;
    always the last row, the extremes, the row count and the log). step_finished(samples) is
    called as the flight goes (each step with fmpy, each slice with the compiled loop).
    watch: without a trajectory, the outputs whose extremes are needed (the compiled loop reads
    only those at every step; None: all). Raises SimulationError when the FMU refuses or fails,
    PartialRun on a SIGINT/SIGTERM."""
    from .master import FlightError, Interrupted

    if master not in MASTERS:
        raise ValueError(f"master = {master!r} is not one of {', '.join(MASTERS)}")
    loop = compiled_master(fmu, md) if master == "c" else None
    if loop is None:
        result, log = run_fmpy(
            fmu,
            md,
            kwargs,
            step_finished=None
            if step_finished is None
            else (lambda time, rec: step_finished(len(rec.rows))),
        )
        return flown_from_rows(result, log, trajectory, every)

    def keep_going(samples):
        if step_finished is not None:
            step_finished(samples)
        return interrupt.requested() is None

    try:
        with interrupt.deferred():
            flown = loop.fly(
                **kwargs,
                trajectory=trajectory,
                every=every,
                max_rows=_sample_bound(kwargs),
                keep_going=keep_going,
                watch=watch,
            )
    except Interrupted as e:
        raise PartialRun(interrupt.requested(), e.flown.result, _texts(e.flown.log)) from None
    except FlightError as e:
        raise SimulationError(_message(e.log, e.call)) from None
    except ValueError as e:
        raise SimulationError(" ".join(str(e).split())) from None
    flown.log = _texts(flown.log)
    if interrupt.requested() is not None:
        raise PartialRun(interrupt.requested(), flown.result, flown.log)
    return flown


def _texts(log: list) -> list:
    return [m for _, _, m in log]


def flown_from_rows(result: np.ndarray, log: list, trajectory: bool = True, every: int = 1) -> Any:
    """A Flown from fmpy's rows: what the compiled loop returns for the same flight."""
    from .master import Flown

    reals = [n for n in result.dtype.names if n != "time" and result.dtype[n].kind == "f"]
    kept = None
    if trajectory:
        pick = np.zeros(len(result), dtype=bool)
        pick[:: max(1, int(every))] = True
        pick[-1:] = True
        kept = result[pick]
    return Flown(
        result=kept,
        last=result[-1:].copy(),
        maximum={n: float(np.max(result[n])) for n in reals},
        max_abs={n: float(np.max(np.abs(result[n]))) for n in reals},
        rows=len(result),
        log=list(log),
    )


def run(
    fmu: PathLike,
    mission: Mission,
    md: Any = None,
    progress: Optional[bool] = False,
    limits: Optional[Limits] = None,
    master: str = "c",
) -> tuple:
    """Run a mission through the FMU; returns (result, log messages). progress: show a tqdm bar
    (True), never (False) or on long runs on a terminal (None). master: "c" (the compiled loop)
    or "fmpy" (fly). A .fmu file is checked as an untrusted archive and extracted to a temporary
    folder that the flight runs from."""
    from . import archives

    md = md if md is not None else read_model_description(fmu, limits)
    kwargs = fmpy_arguments(mission, md, limits)
    bar = _progress.bar(mission.rows() - 1, "step", progress, desc=f"flight ({mission.time_unit})")
    step = None if bar is None else (lambda samples: bar.update(samples - 1 - bar.n))

    def one(directory):
        flown = fly(directory, md, kwargs, master=master, step_finished=step)
        return flown.result, flown.log

    try:
        if Path(fmu).is_dir():
            return one(fmu)
        with archives.checked_folder(fmu, f"FMU {fmu}", limits) as unzipped:
            try:
                return one(unzipped)
            finally:
                _forget(unzipped)
    finally:
        if bar is not None:
            bar.close()


def _forget(directory: PathLike) -> None:
    """Free the compiled-loop instance of a folder about to be removed."""
    for key in [k for k in _COMPILED if k[0] == str(directory)]:
        loop = _COMPILED.pop(key)
        if loop is not None:
            loop.close()


def exact_times(cols: dict) -> np.ndarray:
    """The time column with the stop row's time replaced by the FMU's exact event_time (at a
    stop fmpy records the stop state at the start of the last step)."""
    t = np.array(cols["time"], dtype=float)
    if "event" in cols and "event_time" in cols:
        stopped = (np.asarray(cols["event"]) != 0) & (np.asarray(cols["event_time"], float) >= 0)
        t[stopped] = np.asarray(cols["event_time"], float)[stopped]
    return t


def stop_summary(result: np.ndarray, mission: Mission) -> str:
    """One line: how the flight ended."""
    last = result[-1]
    ev = int(last["event"]) if "event" in result.dtype.names else 0
    unit = mission.time_unit
    if ev:
        head = f"{EVENTS.get(ev, ev)} at t = {last['event_time']:.6g} {unit}"
    else:
        head = f"flying at t = {last['time']:.6g} {unit} (stop_time)"
    parts = [
        head,
        f"upsilon = {last['upsilon']:.5g}",
        f"mu = {last['mu']:.5g}",
        f"Delta = {last['Delta']:.6g}",
    ]
    if mission.planet:
        parts += [
            f"V = {last['V']:.1f} m/s",
            f"h = {last['h'] / 1e3:.2f} km",
            f"D = {last['D'] / 1e3:.1f} km",
        ]
    parts.append(f"m/m0 = {last['mass_ratio']:.4f}")
    return "  ".join(parts)
