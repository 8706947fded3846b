"""FMU sweeps: many missions through TAV.fmu in parallel on Dask, gathered into one table.

A sweep is a base mission (tavtools.simulate) and a grid of values for names that a mission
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
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from . import simulate as sim

MODES = ("product", "zip")
_CACHE = {}  # sha256 -> (extracted directory, model description), per process


# --- the grid ----------------------------------------------------------------------------------

def grid_points(spec, mode="product"):
    """A list of {name: value} points from {name: [values]}: every combination ("product", the
    last name varying fastest) or the i-th value of each list ("zip")."""
    if mode not in MODES:
        raise ValueError(f"sweep mode = {mode!r} is not one of {', '.join(MODES)}")
    if not spec:
        raise ValueError("the sweep has no names to vary (give [sweep] lists or --grid NAME=...)")
    for name, values in spec.items():
        if not isinstance(values, (list, tuple, np.ndarray)) or len(values) == 0:
            raise ValueError(f"sweep {name} = {values!r} is not a non-empty list of values")
    names = list(spec)
    if mode == "zip":
        lengths = {n: len(spec[n]) for n in names}
        if len(set(lengths.values())) > 1:
            raise ValueError("zip sweep lists differ in length: " +
                             ", ".join(f"{n} has {k}" for n, k in lengths.items()))
        rows = zip(*(spec[n] for n in names))
    else:
        rows = itertools.product(*(spec[n] for n in names))
    return [dict(zip(names, row)) for row in rows]


def spec_from_table(table, source="[sweep]"):
    """(spec, mode) from a mission file's [sweep] table."""
    if not isinstance(table, dict):
        raise ValueError(f"[sweep] in {source} must be a table")
    table = dict(table)
    mode = table.pop("mode", "product")
    return table, mode


def parse_grid(items):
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


def point_label(point):
    """name=value, ... with numbers in short form (7110.0 -> 7110)."""
    def fmt(v):
        return f"{v:g}" if isinstance(v, float) else str(v)

    return ", ".join(f"{k}={fmt(v)}" for k, v in point.items())


def missions_for(base, points, md):
    """One validated Mission per point (base with the point's values set); the first bad name or
    value raises before anything runs."""
    out = []
    for i, point in enumerate(points):
        m = base.copy()
        m.source = f"sweep point {i} ({point_label(point)})"
        for name, value in point.items():
            m.set(name, value, md)
        sim.finish(m, md)
        m.title = point_label(point)
        out.append(m)
    return out


# --- one point ---------------------------------------------------------------------------------

def _cleanup(path):
    shutil.rmtree(path, ignore_errors=True)


def extracted(digest, blob):
    """(directory, model description) of the FMU with this SHA-256, extracted once per process."""
    if digest not in _CACHE:
        from fmpy import extract, read_model_description

        if hashlib.sha256(blob).hexdigest() != digest:
            raise ValueError("the FMU's bytes do not match its SHA-256")
        work = tempfile.mkdtemp(prefix="tav_sweep_")
        atexit.register(_cleanup, work)
        fmu_file = Path(work) / "TAV.fmu"
        fmu_file.write_bytes(blob)
        unzipped = extract(str(fmu_file), unzipdir=str(Path(work) / "fmu"))
        _CACHE[digest] = (unzipped, read_model_description(str(unzipped)))
    return _CACHE[digest]


def run_point(digest, blob, kwargs):
    """Run one point (fmpy keyword arguments from simulate.fmpy_arguments) on the cached FMU;
    returns {"result", "log", "error", "seconds", "pid"}. FMU refusals come back in "error"."""
    directory, md = extracted(digest, blob)
    start = time.perf_counter()
    try:
        result, log = sim.run_fmpy(directory, md, kwargs)
        error = None
    except sim.SimulationError as e:
        result, log, error = None, [], str(e)
    return {"result": result, "log": log, "error": error,
            "seconds": time.perf_counter() - start, "pid": os.getpid()}


def _fmu_bytes(fmu):
    path = Path(fmu)
    if not path.is_file():
        raise FileNotFoundError(f"FMU {str(fmu)!r} not found (build it with `tav build`)")
    blob = path.read_bytes()
    return hashlib.sha256(blob).hexdigest(), blob


def _bar(total, progress):
    if progress is False:
        return None
    from tqdm import tqdm

    return tqdm(total=total, unit="point", file=sys.stderr, leave=False,
                disable=None if progress is None else False)


def run_serial(fmu, kwargs_list, progress=False):
    """Every point in this process, one after another (the reference for run_dask)."""
    digest, blob = _fmu_bytes(fmu)
    bar = _bar(len(kwargs_list), progress)
    out = []
    try:
        for kw in kwargs_list:
            out.append(run_point(digest, blob, kw))
            if bar is not None:
                bar.update(1)
    finally:
        if bar is not None:
            bar.close()
    return out


def local_cluster(n_workers=2):
    """The default cluster: processes with one thread each (the FMU's Python holds the GIL).
    Its HTTP server takes a free port (":0"), so clusters started side by side do not clash."""
    from dask.distributed import LocalCluster

    return LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True,
                        dashboard_address=":0", silence_logs=logging.ERROR)


def run_dask(fmu, kwargs_list, client=None, scheduler=None, n_workers=2, progress=False,
             timeout=10.0):
    """Every point as one Dask task; results in point order. Uses `client` if given, else
    connects to `scheduler` (an address), else starts a local cluster of n_workers processes
    for the duration of the call. timeout: seconds to wait for the scheduler."""
    from dask.distributed import Client, as_completed

    digest, blob = _fmu_bytes(fmu)
    own_cluster = own_client = None
    if client is None:
        if scheduler:
            try:
                client = own_client = Client(scheduler, timeout=f"{timeout}s")
            except (OSError, TimeoutError) as e:
                msg = " ".join(str(e).split())
                raise ConnectionError(f"--scheduler {scheduler!r}: cannot connect within "
                                      f"{timeout:g} s ({msg})") from None
        else:
            own_cluster = local_cluster(n_workers)
            client = own_client = Client(own_cluster)
    try:
        blob_future = client.scatter(blob, broadcast=True, hash=False)
        futures = [client.submit(run_point, digest, blob_future, kw, pure=False,
                                 key=f"tav-point-{i}-{digest[:8]}-{time.time_ns()}")
                   for i, kw in enumerate(kwargs_list)]
        bar = _bar(len(futures), progress)
        try:
            for _ in as_completed(futures):
                if bar is not None:
                    bar.update(1)
        finally:
            if bar is not None:
                bar.close()
        out = []
        for i, f in enumerate(futures):
            try:
                out.append(f.result())
            except Exception as e:  # a worker died (KilledWorker) or the task failed
                msg = " ".join(str(e).split())
                out.append({"result": None, "log": [], "error": f"{type(e).__name__}: {msg}",
                            "seconds": float("nan"), "pid": -1})
        return out
    finally:
        if own_client is not None:
            own_client.close()
        if own_cluster is not None:
            own_cluster.close()


# --- tables ------------------------------------------------------------------------------------

def _value_column(values):
    try:
        return np.array([float(v) for v in values])
    except (TypeError, ValueError):
        return np.array([str(v) for v in values])


def summary_table(points, missions, outcomes):
    """One row per point: the swept values, the status, how and when the flight ended, the final
    state and the peaks along the flight."""
    names = list(points[0]) if points else []
    cols = {"point": np.arange(len(points)), "label": np.array([point_label(p) for p in points])}
    for name in names:
        cols[name] = _value_column([p[name] for p in points])
    if "planet" in names:
        cols["planet"] = np.array([sim.PLANET_NAME[m.planet] for m in missions])
    rows = []
    for m, o in zip(missions, outcomes):
        r = o["result"]
        row = {"status": "ok" if o["error"] is None else o["error"]}
        if r is not None and len(r):
            last = r[-1]
            ev = int(last["event"])
            row.update(event=ev, stop=sim.EVENT_NAMES.get(ev, str(ev)),
                       t_end=float(last["event_time"]) if ev else float(last["time"]),
                       time_unit=m.time_unit,
                       **{f"{k}_end": float(last[k]) for k in
                          ("tau", "upsilon", "mu", "Delta", "mass_ratio", "V", "h", "D")},
                       max_load_factor=float(np.max(r["load_factor"])),
                       max_abs_theta=float(np.max(np.abs(r["theta"]))),
                       rows=len(r))
        row["seconds"] = float(o["seconds"])
        rows.append(row)
    keys = ["status", "event", "stop", "t_end", "time_unit"] + \
        [f"{k}_end" for k in ("tau", "upsilon", "mu", "Delta", "mass_ratio", "V", "h", "D")] + \
        ["max_load_factor", "max_abs_theta", "rows", "seconds"]
    for k in keys:
        vals = [row.get(k) for row in rows]
        if k in ("status", "stop", "time_unit"):
            cols[k] = np.array(["" if v is None else str(v) for v in vals])
        elif k in ("event", "rows"):
            cols[k] = np.array([-1 if v is None else int(v) for v in vals])
        else:
            cols[k] = np.array([np.nan if v is None else float(v) for v in vals])
    return cols


def trajectories_table(points, outcomes):
    """All points' trajectories in one long table: point, label, then the FMU's columns."""
    parts = [(i, o["result"]) for i, o in enumerate(outcomes) if o["result"] is not None]
    if not parts:
        raise ValueError("no point of the sweep ran: there is no trajectory to write")
    names = parts[0][1].dtype.names
    cols = {"point": np.concatenate([np.full(len(r), i) for i, r in parts]),
            "label": np.concatenate([np.full(len(r), point_label(points[i]), dtype=object)
                                     for i, r in parts]).astype(str)}
    for n in names:
        cols[n] = np.concatenate([r[n] for _, r in parts])
    return cols


def identical(a, b):
    """Bit-identical fmpy results: same fields, dtype, length and bytes."""
    if a is None or b is None:
        return a is b
    return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()
