"""FMU sweeps: many missions through TAV.fmu in parallel on Dask, gathered into one table.

A sweep is a base mission (tavtools.mission) and a grid of values for names that a mission
knows: mission keys (planet, stop_time, output_interval), FMU parameters, or FMU inputs (held
constant over the whole flight). In a mission file:

    [sweep]
    mode = "product"            # every combination (default); "zip": the i-th of each list
    V_0 = [2000.0, 3000.0]
    Lambda = [2.0, 4.0]

Each point is one fmpy.simulate_fmu run of the FMU, extracted once per process (worker) and
cached by the FMU's SHA-256; the FMU's bytes go to the workers once (scattered), so the same
code serves a LocalCluster and a real cluster (`scheduler=` address) whose workers have
tavmodel installed. The FMU runs Python in-process (pythonfmu) and instances in one process
share its GIL, so the local cluster is processes with one thread each. Runs are deterministic:
a point run on a worker is bit-identical to the same point run serially (run_serial), which
calls the very same run_point.

Points that the FMU refuses (an initial speed above orbit, say) do not stop the sweep: their
row says why (`status`), and the command exits non-zero after writing the table.
"""

from __future__ import annotations

import atexit
import hashlib
import itertools
import logging
import math
import os
import shutil
import tempfile
import time
from pathlib import Path
from typing import Any, Callable, Optional, Sequence, Union

import numpy as np

from tavmodel.codes import EVENTS

from . import interrupt
from . import progress as _progress
from .limits import Limits
from .mission import PLANET_NAME, Mission, finish
from .model_description import table_units
from .simulate import SimulationError, run_fmpy

PathLike = Union[str, Path]
OnResult = Optional[Callable[[int, dict], Any]]

MODES = ("product", "zip")
_CACHE = {}  # sha256 -> (extracted directory, model description), per process


# --- the grid ----------------------------------------------------------------------------------


def count_points(spec: dict, mode: str = "product") -> int:
    """How many points grid_points(spec, mode) gives, without making them (checks the spec)."""
    _check_spec(spec, mode)
    lengths = [len(v) for v in spec.values()]
    if mode == "zip":
        return lengths[0]
    return math.prod(lengths)


def _check_spec(spec, mode):
    if mode not in MODES:
        raise ValueError(f"sweep mode = {mode!r} is not one of {', '.join(MODES)}")
    if not spec:
        raise ValueError("the sweep has no names to vary (give [sweep] lists or --grid NAME=...)")
    for name, values in spec.items():
        if not isinstance(values, (list, tuple, np.ndarray)) or len(values) == 0:
            raise ValueError(f"sweep {name} = {values!r} is not a non-empty list of values")
    if mode == "zip":
        lengths = {n: len(spec[n]) for n in spec}
        if len(set(lengths.values())) > 1:
            raise ValueError(
                "zip sweep lists differ in length: "
                + ", ".join(f"{n} has {k}" for n, k in lengths.items())
            )


def grid_points(spec: dict, mode: str = "product") -> list:
    """A list of {name: value} points from {name: [values]}: every combination ("product", the
    last name varying fastest) or the i-th value of each list ("zip")."""
    _check_spec(spec, mode)
    names = list(spec)
    if mode == "zip":
        rows = zip(*(spec[n] for n in names))
    else:
        rows = itertools.product(*(spec[n] for n in names))
    return [dict(zip(names, row)) for row in rows]


def spec_from_table(table: Any, source: str = "[sweep]") -> tuple:
    """(spec, mode) from a mission file's [sweep] table."""
    if not isinstance(table, dict):
        raise ValueError(f"[sweep] in {source} must be a table")
    table = dict(table)
    mode = table.pop("mode", "product")
    return table, mode


def parse_grid(items: Optional[Sequence[str]]) -> dict:
    """{name: [text values]} from --grid NAME=V1,V2,... arguments."""
    spec = {}
    for item in items or ():
        name, sep, values = item.partition("=")
        name = name.strip()
        if not sep or not name or not values.strip():
            raise ValueError(f"--grid {item!r} is not NAME=VALUE1,VALUE2,...")
        if name in spec:
            raise ValueError(f"--grid names {name!r} twice")
        spec[name] = [v.strip() for v in values.split(",") if v.strip()]
    return spec


def point_label(point: dict) -> str:
    """name=value, ... with numbers in short form (7110.0 -> 7110)."""

    def fmt(v):
        return f"{v:g}" if isinstance(v, float) else str(v)

    return ", ".join(f"{k}={fmt(v)}" for k, v in point.items())


def missions_for(
    base: Mission, points: Sequence[dict], md: Any, limits: Optional[Limits] = None
) -> list:
    """One validated Mission per point (base with the point's values set); the first bad name or
    value raises before anything runs."""
    out = []
    for i, point in enumerate(points):
        m = base.copy()
        m.source = f"sweep point {i} ({point_label(point)})"
        for name, value in point.items():
            m.set(name, value, md)
        finish(m, md, limits)
        m.title = point_label(point)
        out.append(m)
    return out


# --- one point ---------------------------------------------------------------------------------

INTERRUPTED = "interrupted"


class SweepInterrupted(interrupt.Interrupted):
    """A sweep stopped by SIGINT/SIGTERM: outcomes of every point, the unfinished ones with
    error = "interrupted"."""

    def __init__(self, signum: int, outcomes: list) -> None:
        super().__init__(signum)
        self.outcomes = outcomes


def _cleanup(path):
    shutil.rmtree(path, ignore_errors=True)


def _work_folder():
    """Where this process extracts FMUs: a Dask worker's own folder (removed with the worker),
    else a temporary folder removed at exit."""
    try:
        from distributed import get_worker

        return tempfile.mkdtemp(prefix="tav_sweep_", dir=get_worker().local_directory)
    except (ImportError, ValueError):
        work = tempfile.mkdtemp(prefix="tav_sweep_")
        atexit.register(_cleanup, work)
        return work


def extracted(digest: str, blob: bytes, limits: Optional[Limits] = None) -> tuple:
    """(directory, model description) of the FMU with this SHA-256, extracted once per process
    (checked as an untrusted archive: tavtools.archives)."""
    if digest not in _CACHE:
        from fmpy import read_model_description

        from . import archives

        if hashlib.sha256(blob).hexdigest() != digest:
            raise ValueError("the FMU's bytes do not match its SHA-256")
        work = Path(_work_folder())
        fmu_file = work / "TAV.fmu"
        fmu_file.write_bytes(blob)
        unzipped = archives.extract(fmu_file, work / "fmu", "the sweep's FMU", limits)
        _CACHE[digest] = (str(unzipped), read_model_description(str(unzipped)))
    return _CACHE[digest]


def run_point(digest: str, blob: bytes, kwargs: dict, limits: Optional[Limits] = None) -> dict:
    """Run one point (fmpy keyword arguments from simulate.fmpy_arguments) on the cached FMU;
    returns {"result", "log", "error", "seconds", "pid"}. FMU refusals come back in "error"."""
    directory, md = extracted(digest, blob, limits)
    start = time.perf_counter()
    try:
        result, log = run_fmpy(directory, md, kwargs)
        error = None
    except SimulationError as e:
        result, log, error = None, [], str(e)
    return {
        "result": result,
        "log": log,
        "error": error,
        "seconds": time.perf_counter() - start,
        "pid": os.getpid(),
    }


def _unfinished():
    return {"result": None, "log": [], "error": INTERRUPTED, "seconds": float("nan"), "pid": -1}


def _fmu_bytes(fmu, limits=None):
    """(SHA-256, bytes) of the FMU file, read once with a size bound and checked as an
    untrusted archive."""
    import io

    from . import archives

    path = Path(fmu)
    if not path.is_file():
        raise FileNotFoundError(f"FMU {str(fmu)!r} not found (build it with `tav build`)")
    blob = archives.read_bounded(path, f"FMU {fmu}", limits)
    with archives.open_zip(io.BytesIO(blob), f"FMU {fmu}", limits) as z:
        archives.check(z, f"FMU {fmu}", limits)
    return hashlib.sha256(blob).hexdigest(), blob


class _Sink:
    """Outcomes in point order: kept in a list, or each passed to on_result(i, outcome) and
    then dropped (the command's path: memory stays bounded whatever the number of points)."""

    def __init__(self, n, on_result):
        self.n, self.on_result = n, on_result
        self.out, self.waiting, self.next = [], {}, 0

    def put(self, i, outcome):
        with interrupt.deferred():  # a point is written and counted whole, or not at all
            self.waiting[i] = outcome
            while self.next in self.waiting:
                o = self.waiting.pop(self.next)
                if self.on_result is not None:
                    self.on_result(self.next, o)
                    o = {k: v for k, v in o.items() if k not in ("result", "log")}
                self.out.append(o)
                self.next += 1

    def fill_unfinished(self):
        for i in range(self.next, self.n):
            self.waiting.setdefault(i, _unfinished())
        if self.next < self.n:
            self.put(self.next, self.waiting.pop(self.next))
        return self.out


def run_serial(
    fmu: PathLike,
    kwargs_list: Sequence[dict],
    progress: Optional[bool] = False,
    on_result: OnResult = None,
    limits: Optional[Limits] = None,
) -> list:
    """Every point in this process, one after another (the reference for run_dask). A SIGINT or
    SIGTERM stops after the current point (its partial run is dropped) and raises
    SweepInterrupted with the outcomes so far."""
    digest, blob = _fmu_bytes(fmu, limits)
    bar = _progress.bar(len(kwargs_list), "point", progress)
    sink = _Sink(len(kwargs_list), on_result)
    try:
        for i, kw in enumerate(kwargs_list):
            sink.put(i, run_point(digest, blob, kw, limits))
            if bar is not None:
                bar.update(1)
            if interrupt.requested() is not None:
                raise interrupt.Interrupted(interrupt.requested())
    except interrupt.Interrupted as e:  # in a point (PartialRun, dropped) or between two
        raise SweepInterrupted(e.signum, sink.fill_unfinished()) from None
    finally:
        if bar is not None:
            bar.close()
    return sink.out


def local_cluster(n_workers: int = 2, local_directory: Optional[PathLike] = None) -> Any:
    """The default cluster: processes with one thread each (the FMU's Python holds the GIL).
    Its HTTP server takes a free port (":0"), so clusters started side by side do not clash.
    local_directory: the workers' scratch space (default: Dask's, under the system's temporary
    folder). The workers start with SIGINT ignored: a Ctrl-C reaches the command, which stops
    them."""
    from dask.distributed import LocalCluster

    with interrupt.ignored_by_children():
        return LocalCluster(
            n_workers=n_workers,
            threads_per_worker=1,
            processes=True,
            dashboard_address=":0",
            silence_logs=logging.ERROR,
            local_directory=local_directory,
        )


def run_dask(
    fmu: PathLike,
    kwargs_list: Sequence[dict],
    client: Any = None,
    scheduler: Optional[str] = None,
    n_workers: int = 2,
    progress: Optional[bool] = False,
    timeout: float = 10.0,
    on_result: OnResult = None,
    limits: Optional[Limits] = None,
    window: Optional[int] = None,
) -> list:
    """Every point as one Dask task; results in point order. Uses `client` if given, else
    connects to `scheduler` (an address), else starts a local cluster of n_workers processes
    (scratch space in a temporary folder of ours) for the duration of the call. timeout:
    seconds to wait for the scheduler. At most `window` tasks are in flight (default: all when
    the outcomes are kept, 4 per worker thread with on_result), so memory stays bounded. A
    SIGINT/SIGTERM cancels what is unfinished and raises SweepInterrupted."""
    import dask
    from dask.distributed import Client

    digest, blob = _fmu_bytes(fmu, limits)
    own_cluster = own_client = scratch = None
    try:
        if client is None:
            if scheduler:
                try:
                    client = own_client = Client(scheduler, timeout=f"{timeout}s")
                except (OSError, TimeoutError) as e:
                    msg = " ".join(str(e).split())
                    raise ConnectionError(
                        f"--scheduler {scheduler!r}: cannot connect within {timeout:g} s ({msg})"
                    ) from None
            else:
                scratch = tempfile.mkdtemp(prefix="tav_dask_")
                config = dask.config.set({"temporary-directory": scratch})
                own_cluster = local_cluster(n_workers, local_directory=scratch)
                client = own_client = Client(own_cluster)
        return _run_on(client, digest, blob, kwargs_list, progress, on_result, window, limits)
    finally:
        if own_client is not None:
            own_client.close()
        if own_cluster is not None:
            own_cluster.close()
        if scratch is not None:
            config.__exit__(None, None, None)
            shutil.rmtree(scratch, ignore_errors=True)


def _run_on(client, digest, blob, kwargs_list, progress, on_result, window, limits=None):
    from dask.distributed import wait

    n = len(kwargs_list)
    if window is None:
        threads = sum(client.nthreads().values()) or 1
        window = n if on_result is None else 4 * threads
    sink = _Sink(n, on_result)
    bar = _progress.bar(n, "point", progress)
    blob_future = client.scatter(blob, broadcast=True, hash=False)
    stamp = time.time_ns()
    running, submitted = {}, 0
    try:
        while sink.next < n:
            while submitted < n and submitted < sink.next + window:
                f = client.submit(
                    run_point,
                    digest,
                    blob_future,
                    kwargs_list[submitted],
                    limits,
                    pure=False,
                    key=f"tav-point-{submitted}-{digest[:8]}-{stamp}",
                )
                running[f] = submitted
                submitted += 1
            done, _ = wait(list(running), return_when="FIRST_COMPLETED")
            for f in done:
                i = running[f]
                try:
                    o = f.result()
                except Exception as e:  # a worker died (KilledWorker) or the task failed
                    msg = " ".join(str(e).split())
                    o = {
                        "result": None,
                        "log": [],
                        "error": f"{type(e).__name__}: {msg}",
                        "seconds": float("nan"),
                        "pid": -1,
                    }
                running.pop(f)
                sink.put(i, o)
                if bar is not None:
                    bar.update(1)
            if interrupt.requested() is not None:  # arrived while a point was written
                raise interrupt.Interrupted(interrupt.requested())
    except interrupt.Interrupted as e:
        for f, i in list(running.items()):  # finished, not yet collected: kept
            if f.status == "finished":
                sink.put(i, f.result())
                running.pop(f)
        client.cancel(list(running))
        raise SweepInterrupted(e.signum, sink.fill_unfinished()) from None
    finally:
        if bar is not None:
            bar.close()
    return sink.out


# --- tables ------------------------------------------------------------------------------------


def _value_column(values):
    try:
        return np.array([float(v) for v in values])
    except (TypeError, ValueError):
        return np.array([str(v) for v in values])


SUMMARY_KEYS = (
    ["status", "event", "stop", "t_end", "time_unit"]
    + [f"{k}_end" for k in ("tau", "upsilon", "mu", "Delta", "mass_ratio", "V", "h", "D")]
    + ["max_load_factor", "max_abs_theta", "rows", "seconds"]
)


def summary_units(names: Sequence[str], md: Any, planet: int, spec: dict) -> dict:
    """{column: unit} of the summary table: t_end in the point's time_unit (s or 1 = tau), a
    swept FMU variable in the FMU's unit, a swept stop_time or output_interval in time_unit."""
    units = {
        "point": "1",
        "label": "text",
        "status": "text",
        "event": "code",
        "stop": "text",
        "t_end": "s or 1 (time_unit)",
        "time_unit": "text",
        "tau_end": "1",
        "upsilon_end": "1",
        "mu_end": "1",
        "Delta_end": "1",
        "mass_ratio_end": "1",
        "V_end": "m/s",
        "h_end": "m",
        "D_end": "m",
        "max_load_factor": "1",
        "max_abs_theta": "rad",
        "rows": "1",
        "seconds": "s",
        "planet": "text",
    }
    out = {n: units.get(n) for n in names}
    # a swept planet is written by name (text), not as the FMU's integer code
    out.update({k: u for k, u in table_units(md, planet).items() if k in spec and k != "planet"})
    out.update({k: "s or 1 (time_unit)" for k in ("stop_time", "output_interval") if k in spec})
    return out


def trajectories_units(md: Any, planet: int, missions: Sequence[Mission]) -> dict:
    """{column: unit} of the long table of every point's trajectory: the base mission's
    (planet: its planet), time in both units when the points mix planet = 0 and planet mode."""
    units = {"point": "1", "label": "text", **table_units(md, planet)}
    modes = {m.planet != 0 for m in missions}  # the points' own planets, swept or not
    if len(modes) > 1:
        units["time"] = units["event_time"] = "s or 1 (planet = 0)"
    elif modes:
        units["time"] = units["event_time"] = "s" if modes.pop() else "1"
    return units


def summary_row(mission: Mission, outcome: dict) -> dict:
    """The summary of one point from its outcome (the result is not kept)."""
    r = outcome["result"]
    row = {"status": "ok" if outcome["error"] is None else outcome["error"]}
    if r is not None and len(r):
        last = r[-1]
        ev = int(last["event"])
        row.update(
            event=ev,
            stop=EVENTS.get(ev, str(ev)),
            t_end=float(last["event_time"]) if ev else float(last["time"]),
            time_unit=mission.time_unit,
            **{
                f"{k}_end": float(last[k])
                for k in ("tau", "upsilon", "mu", "Delta", "mass_ratio", "V", "h", "D")
            },
            max_load_factor=float(np.max(r["load_factor"])),
            max_abs_theta=float(np.max(np.abs(r["theta"]))),
            rows=len(r),
        )
    row["seconds"] = float(outcome["seconds"])
    return row


def summary_table(
    points: Sequence[dict], missions: Sequence[Mission], outcomes: Sequence[dict]
) -> dict:
    """One row per point: the swept values, the status, how and when the flight ended, the final
    state and the peaks along the flight. An outcome holds its "result", or its "row" already
    made by summary_row."""
    names = list(points[0]) if points else []
    cols = {"point": np.arange(len(points)), "label": np.array([point_label(p) for p in points])}
    for name in names:
        cols[name] = _value_column([p[name] for p in points])
    if "planet" in names:
        cols["planet"] = np.array([PLANET_NAME[m.planet] for m in missions])
    rows = [o["row"] if "row" in o else summary_row(m, o) for m, o in zip(missions, outcomes)]
    for k in SUMMARY_KEYS:
        vals = [row.get(k) for row in rows]
        if k in ("status", "stop", "time_unit"):
            cols[k] = np.array(["" if v is None else str(v) for v in vals])
        elif k in ("event", "rows"):
            cols[k] = np.array([-1 if v is None else int(v) for v in vals])
        else:
            cols[k] = np.array([np.nan if v is None else float(v) for v in vals])
    return cols


def trajectories_table(points: Sequence[dict], outcomes: Sequence[dict], first: int = 0) -> dict:
    """All points' trajectories in one long table: point (numbered from `first`), label, then
    the FMU's columns."""
    parts = [(i, o["result"]) for i, o in enumerate(outcomes) if o["result"] is not None]
    if not parts:
        raise ValueError("no point of the sweep ran: there is no trajectory to write")
    names = parts[0][1].dtype.names
    cols = {
        "point": np.concatenate([np.full(len(r), first + i) for i, r in parts]),
        "label": np.concatenate(
            [np.full(len(r), point_label(points[i]), dtype=object) for i, r in parts]
        ).astype(str),
    }
    for n in names:
        cols[n] = np.concatenate([r[n] for _, r in parts])
    return cols


def identical(a: Optional[np.ndarray], b: Optional[np.ndarray]) -> bool:
    """Bit-identical fmpy results: same fields, dtype, length and bytes."""
    if a is None or b is None:
        return a is b
    return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()
