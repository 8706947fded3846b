"""Running a sweep's points: serially, or in batches on Dask, through the compiled master loop.

A sweep's points are Jobs: point i's fmpy arguments, made where the point flies (a grid's
missions are built by the worker, from the base mission and the grid scattered to it once).
Points go to the workers in batches, sized as the sweep goes so that a batch takes about half a
second, and a worker extracts the FMU once (cached by its SHA-256) and keeps one compiled-loop
instance of it, reset between points: the per-point cost is the flight's, not the loading's.
The same code serves a LocalCluster and a real cluster (`scheduler=` address) whose workers have
tavmodel installed. Runs are deterministic: a point run on a worker is bit-identical to the same
point run serially (run_serial), which calls the very same fly_points.

Points that the FMU refuses (an initial speed above orbit, say) do not stop the sweep: their
outcome says why (`error`). A SIGINT/SIGTERM keeps every point finished and raises
SweepInterrupted.
"""

from __future__ import annotations

import atexit
import hashlib
import io
import logging
import os
import shutil
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Optional, Sequence, Union

from .. import interrupt
from .. import progress as _progress
from ..limits import Limits
from ..simulate import SimulationError, fly, fmpy_arguments
from .grid import Grid, mission_for
from .summary import INTERRUPTED, RowFormat, summary_row, time_unit

PathLike = Union[str, Path]
OnResult = Optional[Callable[[int, dict], Any]]

_CACHE = {}  # sha256 -> (extracted directory, model description), per process
BATCH_SECONDS = 0.5  # what a batch should take, once the points' cost is known
FIRST_BATCH = 1  # points per batch before any has finished (a Ctrl-C is seen after one)
MAX_BATCH = 2000
#: the outputs whose extremes a summary row holds (summary.summary_row)
WATCH = ("load_factor", "theta", "q")
#: Dask settings of the cluster a sweep starts itself: its tasks are batches of our own sizing,
#: so the scheduler's work stealing only moves them about; the workers' statistical profiler
#: (every 10 ms) and the 0.1-0.5 s monitors cost the flights CPU on a machine whose cores the
#: workers fill. Measured on 20 000 boost-glides with 2 workers: 5-8 % off the wall time.
LOCAL_CLUSTER_CONFIG = {
    "distributed.scheduler.work-stealing": False,
    "distributed.worker.profile.enabled": False,
    "distributed.admin.system-monitor.interval": "5s",
    "distributed.worker.memory.monitor-interval": "1s",
    "distributed.admin.tick.interval": "500ms",
}
#: How a local cluster's worker processes start: forked where forking is safe (Linux), a fresh
#: interpreter elsewhere (macOS's system libraries are not fork-safe; Windows cannot fork). A
#: forked worker has the command's modules already imported: measured here, a 2-worker cluster
#: starts in 0.47 s and closes in 0.03 s forked, against 0.93 s and 0.26 s spawned.
WORKER_START = "fork" if sys.platform.startswith("linux") else "spawn"


# --- what each point flies ---------------------------------------------------------------------


class Jobs:
    """Point i's fmpy arguments (tavtools.simulate.fmpy_arguments) given the FMU's model
    description; a list of such dicts is Jobs too (KwargsJobs)."""

    def __len__(self) -> int:
        raise NotImplementedError

    def kwargs(self, i: int, md: Any, limits: Optional[Limits] = None) -> dict:
        raise NotImplementedError


class KwargsJobs(Jobs):
    def __init__(self, kwargs_list: Sequence[dict]) -> None:
        self.items = list(kwargs_list)

    def __len__(self) -> int:
        return len(self.items)

    def kwargs(self, i, md, limits=None):
        return self.items[i]


class GridJobs(Jobs):
    """The points of a grid over a base mission: point i's mission is made where it flies, and
    its summary row formatted there too (`fields`), so the collecting process only writes it."""

    def __init__(self, base: Any, grid: Grid) -> None:
        self.base, self.grid = base, grid
        self._format = self._plan = None
        self._no_plan = False

    def fields(self, i: int, row: dict) -> list:
        if self._format is None:
            self._format = RowFormat(self.grid)
        return self._format.fields(i, row)

    def __getstate__(self):
        return {
            "base": self.base,
            "grid": self.grid,
            "_format": None,
            "_plan": None,
            "_no_plan": False,
        }

    def plan(self, md: Any, limits: Optional[Limits] = None) -> Optional[dict]:
        """What varies from point to point, when only FMU parameters and inputs are swept (the
        points then share one shape and fly in one call of the compiled loop): {"starts":
        {name: [coerced values]}, "inputs": {name: [...]}, "units": [time unit per value of a
        swept planet] or None}; None when a mission key (stop_time, output_interval) is swept.
        The values are coerced as a point's mission coerces them (Mission.set)."""
        if self._plan is not None or self._no_plan:
            return self._plan
        from ..model_description import variables

        vs = variables(md)
        starts, inputs = {}, {}
        try:
            for name, values in zip(self.grid.names, self.grid.values):
                if name not in vs or vs[name].causality not in ("parameter", "input"):
                    raise ValueError(f"{name} is a mission key")
                for value in values:
                    m = self.base.copy()
                    m.set(name, value, md)
                    held = name in m.constants  # an input, held over the whole flight
                    (inputs if held else starts).setdefault(name, []).append(
                        m.constants[name] if held else m.parameters[name]
                    )
        except ValueError:  # a mission key, or a value a point's mission refuses
            self._no_plan = True
            return None
        self._plan = {"starts": starts, "inputs": inputs}
        return self._plan

    def __len__(self) -> int:
        return len(self.grid)

    def kwargs(self, i, md, limits=None):
        m = mission_for(self.base, self.grid.point(i), md, limits, i)
        return fmpy_arguments(m, md, limits)


def as_jobs(jobs: Any) -> Jobs:
    return jobs if isinstance(jobs, Jobs) else KwargsJobs(jobs)


@dataclass
class Recording:
    """What each point keeps besides its summary row: its rows (every `every`-th and the
    last), for all points (`points` None) or only those of the set; or none (`trajectories`
    False)."""

    trajectories: bool = True
    points: Optional[frozenset] = None
    every: int = 1

    def wants(self, i: int) -> bool:
        return self.trajectories and (self.points is None or i in self.points)


# --- one process's FMU -------------------------------------------------------------------------


def _cleanup(path):
    shutil.rmtree(path, ignore_errors=True)


def _work_folder():
    """Where this process extracts FMUs: a Dask worker's own folder (removed with the worker),
    else a temporary folder removed at exit. A process that has not imported distributed is
    no worker (and a serial sweep does not pay the 0.7 s of importing it)."""
    if "distributed" in sys.modules:
        try:
            from distributed import get_worker

            return tempfile.mkdtemp(prefix="tav_sweep_", dir=get_worker().local_directory)
        except ValueError:
            pass
    work = tempfile.mkdtemp(prefix="tav_sweep_")
    atexit.register(_cleanup, work)
    return work


def extracted(digest: str, blob: bytes, limits: Optional[Limits] = None) -> tuple:
    """(directory, model description) of the FMU with this SHA-256, extracted once per process
    (checked as an untrusted archive: tavtools.archives)."""
    if digest not in _CACHE:
        from fmpy import read_model_description

        from .. import archives

        if hashlib.sha256(blob).hexdigest() != digest:
            raise ValueError("the FMU's bytes do not match its SHA-256")
        work = Path(_work_folder())
        fmu_file = work / "TAV.fmu"
        fmu_file.write_bytes(blob)
        unzipped = archives.extract(fmu_file, work / "fmu", "the sweep's FMU", limits)
        _CACHE[digest] = (str(unzipped), read_model_description(str(unzipped)))
    return _CACHE[digest]


def fmu_bytes(fmu: PathLike, limits: Optional[Limits] = None) -> tuple:
    """(SHA-256, bytes) of the FMU file, read once with a size bound and checked as an
    untrusted archive."""
    from .. import archives

    path = Path(fmu)
    if not path.is_file():
        raise FileNotFoundError(f"FMU {str(fmu)!r} not found (build it with `tav build`)")
    blob = archives.read_bounded(path, f"FMU {fmu}", limits)
    with archives.open_zip(io.BytesIO(blob), f"FMU {fmu}", limits) as z:
        archives.check(z, f"FMU {fmu}", limits)
    return hashlib.sha256(blob).hexdigest(), blob


# --- flying points -----------------------------------------------------------------------------


def fly_point(
    directory: str,
    md: Any,
    jobs: Jobs,
    i: int,
    master: str = "c",
    recording: Optional[Recording] = None,
    limits: Optional[Limits] = None,
) -> dict:
    """Point i on the extracted FMU: {"row" (its summary), "result" (its rows, where recorded,
    else None), "log" (where recorded, else []), "error", "seconds", "pid", and for a grid's
    point "fields", its summary row as CSV fields}. A refusal comes back in "error"."""
    rec = recording or Recording()
    start = time.perf_counter()
    flown, error, unit = None, None, "s"
    try:
        kwargs = jobs.kwargs(i, md, limits)
        unit = time_unit(kwargs)
        flown = fly(
            directory,
            md,
            kwargs,
            master=master,
            trajectory=rec.wants(i),
            every=rec.every,
            watch=WATCH,
        )
    except (SimulationError, ValueError) as e:
        error = " ".join(str(e).split())
    seconds = time.perf_counter() - start
    row = summary_row(unit, flown, error, seconds)
    out = {
        "row": row,
        "result": None if flown is None else flown.result,
        "log": [] if flown is None or not rec.wants(i) else flown.log,
        "error": error,
        "seconds": seconds,
        "pid": os.getpid(),
    }
    if isinstance(jobs, GridJobs):
        out["fields"] = jobs.fields(i, row)
    return out


def fly_points(
    directory: str,
    md: Any,
    jobs: Jobs,
    indices: Sequence[int],
    master: str = "c",
    recording: Optional[Recording] = None,
    limits: Optional[Limits] = None,
) -> list:
    """Points on the extracted FMU, their outcomes (as fly_point's). A grid's points that keep
    no trajectory and vary only parameters and inputs fly in one call of the compiled loop
    (fly_grid_points); the others one by one."""
    rec = recording or Recording()
    if (
        master == "c"
        and isinstance(jobs, GridJobs)
        and len(indices) > 1
        and not any(rec.wants(i) for i in indices)
    ):
        out = fly_grid_points(directory, md, jobs, indices, limits)
        if out is not None:
            return out
    return [fly_point(directory, md, jobs, i, master, rec, limits) for i in indices]


class _Row:
    """What summary_row reads of a flight (a Flown's summary), for one point of a batch."""

    def __init__(self, last, maximum, max_abs, rows):
        self.last, self.maximum, self.max_abs, self.rows = last, maximum, max_abs, rows


def fly_grid_points(
    directory: str, md: Any, jobs: "GridJobs", indices: Sequence[int], limits=None
) -> Optional[list]:
    """A grid's points in one call of the compiled loop (Master.fly_many), or None where the
    grid or the machine does not allow it. The rows are those of fly_point, but for "seconds",
    each point's share of the batch's time."""
    from ..simulate import _sample_bound, compiled_master

    plan = jobs.plan(md, limits)
    loop = compiled_master(directory, md) if plan is not None else None
    if loop is None:
        return None
    start = time.perf_counter()
    indices = list(indices)
    try:
        template = jobs.kwargs(indices[0], md, limits)
    except ValueError:
        return None  # the first point is refused before it flies: one by one says why
    g = jobs.grid
    axes = [g.axis_indices(i) for i in indices]
    column = {n: [k[j] for k in axes] for j, n in enumerate(g.names)}

    def per_point(values):
        return {n: [v[k] for k in column[n]] for n, v in values.items()}

    starts, inputs = per_point(plan["starts"]), per_point(plan["inputs"])
    res = loop.fly_many(template, starts, inputs, WATCH, _sample_bound(template))
    share = (time.perf_counter() - start) / len(indices)
    planets = starts.get("planet")
    base_unit = time_unit(template)
    out = []
    for j, i in enumerate(indices):
        err = res["error"][j]
        error = None if err is None else " ".join(err.split())
        unit = base_unit if planets is None else ("tau" if int(planets[j]) == 0 else "s")
        flown = None
        if error is None:
            flown = _Row(
                res["last"][j : j + 1],
                {w: float(res["maximum"][w][j]) for w in res["maximum"]},
                {w: float(res["max_abs"][w][j]) for w in res["max_abs"]},
                int(res["rows"][j]),
            )
        row = summary_row(unit, flown, error, share)
        out.append(
            {
                "row": row,
                "result": None,
                "log": [],
                "error": error,
                "seconds": share,
                "pid": os.getpid(),
                "fields": jobs.fields(i, row),
            }
        )
    return out


def fly_batch(
    digest: str,
    blob: bytes,
    jobs: Jobs,
    indices: Sequence[int],
    master: str = "c",
    recording: Optional[Recording] = None,
    limits: Optional[Limits] = None,
) -> list:
    """A batch of points on the process's copy of the FMU (a Dask task); their outcomes."""
    directory, md = extracted(digest, blob, limits)
    return fly_points(directory, md, jobs, indices, master, recording, limits)


def _unfinished():
    row = {"status": INTERRUPTED, "seconds": float("nan")}
    return {
        "row": row,
        "result": None,
        "log": [],
        "error": INTERRUPTED,
        "seconds": float("nan"),
        "pid": -1,
    }


@dataclass
class Tally:
    """What a sweep that handed every outcome to on_result keeps: counts and the first failure
    (its memory does not grow with the points)."""

    n: int
    done: int = 0
    failed: int = 0
    first_failure: Optional[tuple] = None


class SweepInterrupted(interrupt.Interrupted):
    """A sweep stopped by SIGINT/SIGTERM: the outcomes (or the Tally) of every point, the
    unfinished ones with error = "interrupted"."""

    def __init__(self, signum: int, outcomes: Any) -> None:
        super().__init__(signum)
        self.outcomes = outcomes


class _Sink:
    """Outcomes in point order: kept in a list, or each passed to on_result(i, outcome) and
    dropped, counted in a Tally (the command's path: memory stays bounded)."""

    def __init__(self, n, on_result, skip=()):
        self.n, self.on_result = n, on_result
        self.skip = set(skip)
        self.out = [] if on_result is None else Tally(n)
        self.waiting, self.next = {}, 0
        self._advance()

    def _advance(self):
        while self.next in self.skip:
            self.skip.discard(self.next)
            self.next += 1

    def put(self, i, outcome):
        self.put_many(((i, outcome),))

    def put_many(self, outcomes):
        """(index, outcome) pairs: a batch's points, taken in one deferred section."""
        with interrupt.deferred():  # a point is written and counted whole, or not at all
            waiting = self.waiting
            for i, outcome in outcomes:
                waiting[i] = outcome
            while self.next in waiting:
                o = waiting.pop(self.next)
                if self.on_result is None:
                    self.out.append(o)
                else:
                    self.on_result(self.next, o)
                    t = self.out
                    if o["error"] != INTERRUPTED:
                        t.done += 1
                    if o["error"] is not None and o["error"] != INTERRUPTED:
                        t.failed += 1
                        if t.first_failure is None:
                            t.first_failure = (self.next, o["error"])
                self.next += 1
                self._advance()

    def fill_unfinished(self, todo):
        for i in todo:
            if i >= self.next:
                self.waiting.setdefault(i, _unfinished())
        while self.next < self.n and self.next in self.waiting:
            self.put(self.next, self.waiting.pop(self.next))
        return self.out


def _progress_bar(n, progress):
    return _progress.bar(n, "point", progress)


def run_serial(
    fmu: PathLike,
    jobs: Any,
    progress: Optional[bool] = False,
    on_result: OnResult = None,
    limits: Optional[Limits] = None,
    master: str = "c",
    recording: Optional[Recording] = None,
    skip: Sequence[int] = (),
) -> Any:
    """Every point in this process, one after another (the reference for run_dask); jobs: a
    Jobs or a list of fmpy-argument dicts; skip: points not to fly (a resumed sweep's). Returns
    the outcomes in point order, or with on_result a Tally. A SIGINT or SIGTERM stops after the
    current point (its partial run is dropped) and raises SweepInterrupted."""
    jobs = as_jobs(jobs)
    digest, blob = fmu_bytes(fmu, limits)
    skipped = set(skip)
    todo = [i for i in range(len(jobs)) if i not in skipped]
    bar = _progress_bar(len(todo), progress)
    sink = _Sink(len(jobs), on_result, skip)
    try:
        directory, md = extracted(digest, blob, limits)
        pos, seconds = 0, []
        while pos < len(todo):
            # a few points at a time (about SERIAL_SECONDS): a Ctrl-C waits for them at most
            size = _chunk(seconds, len(todo) - pos)
            chunk = todo[pos : pos + size]
            for i, o in zip(
                chunk, fly_points(directory, md, jobs, chunk, master, recording, limits)
            ):
                sink.put(i, o)
                seconds.append(o["seconds"])
            pos += size
            if bar is not None:
                bar.update(len(chunk))
            if interrupt.requested() is not None:
                raise interrupt.Interrupted(interrupt.requested())
    except interrupt.Interrupted as e:  # in a point (PartialRun, dropped) or between two
        raise SweepInterrupted(e.signum, sink.fill_unfinished(todo)) from None
    finally:
        if bar is not None:
            bar.close()
    return sink.out


def local_cluster(n_workers: int = 2, local_directory: Optional[PathLike] = None) -> Any:
    """The default cluster: processes with one thread each (the pythonfmu FMU's Python holds
    the GIL). Its HTTP server takes a free port (":0"), so clusters started side by side do not
    clash. local_directory: the workers' scratch space (default: Dask's, under the system's
    temporary folder). The workers start with SIGINT ignored: a Ctrl-C reaches the command,
    which stops them. The workers start by WORKER_START. Dask's own log lines stay out of the
    command's output (CRITICAL only): what fails is in its point's row (a worker that died:
    KilledWorker), and a stop's cancellations log connections closed mid-transfer ("Couldn't
    gather keys", "Broken pipe") that say nothing to the user."""
    import dask
    from dask.distributed import LocalCluster

    method = {"distributed.worker.multiprocessing-method": WORKER_START}
    with interrupt.ignored_by_children(), dask.config.set(method):
        return LocalCluster(
            n_workers=n_workers,
            threads_per_worker=1,
            processes=True,
            dashboard_address=":0",
            silence_logs=logging.CRITICAL,
            local_directory=local_directory,
        )


def run_dask(
    fmu: PathLike,
    jobs: Any,
    client: Any = None,
    scheduler: Optional[str] = None,
    n_workers: int = 2,
    progress: Optional[bool] = False,
    timeout: float = 10.0,
    on_result: OnResult = None,
    limits: Optional[Limits] = None,
    window: Optional[int] = None,
    master: str = "c",
    recording: Optional[Recording] = None,
    skip: Sequence[int] = (),
    batch: Optional[int] = None,
) -> Any:
    """Every point on Dask, in batches; results in point order (as run_serial). Uses `client`
    if given, else connects to `scheduler` (an address), else starts a local cluster of
    n_workers processes (scratch space in a temporary folder of ours) for the duration of the
    call. timeout: seconds to wait for the scheduler. At most `window` batches are in flight
    (default 2 per worker thread), so memory stays bounded. batch: points per task (default:
    sized to take about BATCH_SECONDS once the first points are timed). A SIGINT/SIGTERM
    cancels what is unfinished and raises SweepInterrupted."""
    import dask
    from dask.distributed import Client

    digest, blob = fmu_bytes(fmu, limits)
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
                config = dask.config.set({"temporary-directory": scratch, **LOCAL_CLUSTER_CONFIG})
                own_cluster = local_cluster(n_workers, local_directory=scratch)
                client = own_client = Client(own_cluster)
        return _run_on(
            client,
            digest,
            blob,
            as_jobs(jobs),
            progress,
            on_result,
            window,
            limits,
            master,
            recording,
            skip,
            batch,
        )
    finally:
        if own_client is not None:
            own_client.close()
        if own_cluster is not None:
            own_cluster.close()
        if scratch is not None:
            config.__exit__(None, None, None)
            shutil.rmtree(scratch, ignore_errors=True)


SERIAL_SECONDS = 0.2


def _chunk(seconds, left):
    if not seconds:
        return 1
    per_point = max(sum(seconds[-50:]) / len(seconds[-50:]), 1e-6)
    return max(1, min(int(SERIAL_SECONDS / per_point), MAX_BATCH, left))


def _batch_size(fixed, seconds, threads, left):
    """Points for the next task: fixed, or enough to take BATCH_SECONDS at the points' mean
    cost so far, but never so many that a worker would be left idle at the end."""
    if fixed:
        return fixed
    if not seconds:
        return FIRST_BATCH
    per_point = max(sum(seconds) / len(seconds), 1e-6)
    size = int(BATCH_SECONDS / per_point)
    return max(1, min(size, MAX_BATCH, -(-left // (2 * threads))))


def _compact(indices):
    """A batch's indices as a range where they follow each other (as they do but after a
    resume's skips): Dask walks a list argument element by element when it submits a task."""
    if indices and indices[-1] - indices[0] == len(indices) - 1:
        return range(indices[0], indices[-1] + 1)
    return indices


def _run_on(
    client, digest, blob, jobs, progress, on_result, window, limits, master, recording, skip, batch
):
    from dask.distributed import wait

    n = len(jobs)
    skipped = set(skip)
    todo = [i for i in range(n) if i not in skipped]
    threads = sum(client.nthreads().values()) or 1
    window = window or 2 * threads
    sink = _Sink(n, on_result, skip)
    bar = _progress_bar(len(todo), progress)
    blob_future = client.scatter(blob, broadcast=True, hash=False)
    jobs_future = client.scatter(jobs, broadcast=True, hash=False)
    stamp = time.time_ns()
    running, pos, seconds = {}, 0, []
    try:
        while pos < len(todo) or running:
            while pos < len(todo) and len(running) < window:
                size = _batch_size(batch, seconds[-200:], threads, len(todo) - pos)
                indices = todo[pos : pos + size]
                f = client.submit(
                    fly_batch,
                    digest,
                    blob_future,
                    jobs_future,
                    _compact(indices),
                    master,
                    recording,
                    limits,
                    pure=False,
                    key=f"tav-batch-{indices[0]}-{digest[:8]}-{stamp}",
                )
                running[f] = indices
                pos += size
            done, _ = wait(list(running), return_when="FIRST_COMPLETED")
            for f in done:
                indices = running.pop(f)
                try:
                    outcomes = f.result()
                except Exception as e:  # a worker died (KilledWorker) or the task failed
                    msg = " ".join(str(e).split())
                    err = f"{type(e).__name__}: {msg}"
                    outcomes = [
                        {
                            "row": {"status": err, "seconds": float("nan")},
                            "result": None,
                            "log": [],
                            "error": err,
                            "seconds": float("nan"),
                            "pid": -1,
                        }
                        for _ in indices
                    ]
                sink.put_many(zip(indices, outcomes))
                seconds.extend(o["seconds"] for o in outcomes if o["seconds"] == o["seconds"])
                if bar is not None:
                    bar.update(len(indices))
            if interrupt.requested() is not None:  # arrived while a point was written
                raise interrupt.Interrupted(interrupt.requested())
    except interrupt.Interrupted as e:
        for f, indices in list(running.items()):  # finished, not yet collected: kept
            if f.status == "finished":
                for i, o in zip(indices, f.result()):
                    sink.put(i, o)
                running.pop(f)
        client.cancel(list(running))
        raise SweepInterrupted(e.signum, sink.fill_unfinished(todo)) from None
    finally:
        if bar is not None:
            bar.close()
    return sink.out
