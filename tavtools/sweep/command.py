"""`tav sweep`: a grid of missions through the FMU; the summary table, the trajectories, the
trade-space figure and the corridor of a few trajectories.

The summary streams to its file in point order as the points finish (its memory does not grow
with the points); a Ctrl-C keeps every finished point, and `--resume FILE` flies only the points
a partial table lacks. The points fly through the compiled master loop unless `--master fmpy`.
"""

from __future__ import annotations

import sys
import time
from argparse import Namespace
from collections import deque
from pathlib import Path

import numpy as np

from .. import interrupt
from .. import limits as _limits
from ..command_inputs import default_output, fmu_of, mission_of
from ..tables import FIGURE, TABLE, plan
from . import engine
from . import grid as _grid
from . import resume as _resume
from . import summary as _summary

#: the summary columns --color may name (the numeric ones)
COLOR_COLUMNS = [
    k for k in _summary.SUMMARY_KEYS if k not in ("status", "stop", "time_unit", "event")
]


def _corridor_path(png: Path) -> Path:
    return png.with_name(f"{png.stem}_corridor{png.suffix}")


def tav_sweep(args: Namespace) -> None:
    from ..mission import PLANET_NAME
    from ..model_description import read_model_description, variables
    from ..tables import CsvStream

    lim = _limits.of(args)
    fmu = fmu_of(args)
    md = read_model_description(fmu, lim)
    base, table = mission_of(args, md, allow_sweep=True, lim=lim)
    spec, mode = _grid.spec_from_table(table, args.mission) if table else ({}, "product")
    spec.update(_grid.parse_grid(args.grid))  # a name the file sweeps keeps its place
    if args.mode:
        mode = args.mode
    n = lim.check("points", _grid.count_points(spec, mode), "points of the sweep")
    if not args.serial and not args.scheduler:
        if not 1 <= args.workers <= lim["workers"]:
            raise _limits.LimitError(
                f"--workers {args.workers} is outside [1, {int(lim['workers'])}] (the limit "
                f"workers = {int(lim['workers'])}, this machine's cores; raise it with --limit "
                f"workers=N)"
            )
    if args.every < 1:
        raise ValueError(f"--every {args.every} is outside [1, inf): every k-th row, k >= 1")
    if args.plot_trajectories < 0:
        raise ValueError(f"--plot-trajectories {args.plot_trajectories} is outside [0, inf)")
    planet_mode = base.planet != 0 or "planet" in spec
    color = args.color or ("D_end" if planet_mode else "Delta_end")
    if color not in COLOR_COLUMNS:
        raise ValueError(f"--color {color!r} is not one of {', '.join(COLOR_COLUMNS)}")
    g = _grid.Grid(spec, mode)
    rows = _grid.check_grid(base, g, md, lim)  # every value checked before anything runs
    if args.trajectories:
        rows = rows if args.every == 1 else rows / args.every + len(g)
        lim.check("rows", rows, "rows of --trajectories (all points)")
    digest = _grid.digest(base, g)
    names = _summary.columns(g)
    out = Path(args.output_file) if args.output_file else default_output(args, "_sweep.csv")
    kept = {}
    if args.resume:
        kept = _resume.finished_rows(Path(args.resume), digest, n, names, lim)
    # the table being resumed is an input unless it is the output itself, which is then
    # completed: replaced, atomically, by a table holding each of its finished rows unchanged
    inputs = [args.mission, fmu]
    if args.resume and Path(args.resume).resolve() != out.resolve():
        inputs.append(args.resume)
    out, traj_path, png = plan(
        [
            ("-o", out, TABLE, "a CSV table"),
            ("--trajectories", args.trajectories, TABLE, "a CSV table"),
            ("--plot", args.plot, FIGURE, "a figure"),
        ],
        inputs,
    )
    corridor_png = None
    if png and args.plot_trajectories:
        (corridor_png,) = plan([("--plot", _corridor_path(png), FIGURE, "a figure")], inputs)
    spread = set(g.spread(args.plot_trajectories)) if corridor_png else set()
    recording = engine.Recording(
        trajectories=bool(traj_path or spread),
        points=None if traj_path else frozenset(spread),
        every=args.every,
    )
    fmt = _summary.RowFormat(g)
    value = np.full(n, np.nan)
    ok = np.zeros(n, dtype=bool)
    column = names.index(color)
    status = names.index("status")
    for i, r in kept.items():
        ok[i] = r[status] == "ok"
        try:
            value[i] = float(r[column])
        except ValueError:
            pass
    pending = deque(sorted(kept))
    summary = CsvStream(out)
    stream = CsvStream(traj_path) if traj_path else None
    plotted = []

    def flush_kept(upto):
        while pending and pending[0] < upto:
            i = pending.popleft()
            summary.append_fields(names, [kept[i]])

    def on_result(i, o):
        flush_kept(i)
        row = o["row"]
        summary.append_fields(names, [o["fields"] if "fields" in o else fmt.fields(i, row)])
        ok[i] = o["error"] is None
        v = row.get(color)
        value[i] = np.nan if v is None else float(v)
        r = o["result"]
        if r is not None:
            if stream is not None:
                stream.append(_summary.trajectory_columns(i, g.point(i), r))
            if i in spread:
                plotted.append((_grid.point_label(g.point(i)), r))

    start = time.perf_counter()
    stopped = None
    todo = n - len(kept)
    common = dict(
        progress=args.progress,
        on_result=on_result,
        limits=lim,
        master=args.master,
        recording=recording,
        skip=sorted(kept),
    )
    jobs = engine.GridJobs(base, g)
    try:
        tally, how = fly_jobs(args, fmu, jobs, todo, common)
    except engine.SweepInterrupted as e:
        tally, stopped, how = e.outcomes, e, "before the interruption"
    except BaseException:
        summary.discard()
        if stream is not None:
            stream.discard()
        raise
    flush_kept(n)
    wall = time.perf_counter() - start
    done = tally.done + len(kept)
    state = (
        "complete"
        if stopped is None
        else f"partial: interrupted ({stopped}) after {done} of {n} points"
    )
    notes = [f"tav sweep: {base.source} through {fmu}, {n} points ({mode})"]
    notes.append(_resume.header(digest, n))
    if kept:
        notes.append(f"resumed from {args.resume}: {len(kept)} finished points kept")
    with interrupt.shielded():  # the tables of the points done are written whole
        summary.finish(
            units=_summary.summary_units(names, md, base.planet, spec), notes=notes, status=state
        )
        again = f" ({len(kept)} kept from {args.resume})" if kept else ""
        print(f"{tally.done} of {todo} points {how} in {wall:.2f} s{again}; wrote {out}")
        if stream is not None:
            if stream.names is None:
                stream.discard()
                print("no point ran: no trajectory table written", file=sys.stderr)
            else:
                units = _summary.trajectories_units(md, base.planet, _summary.grid_planets(base, g))
                more = [f"rows: every {args.every}th of each point and its last"]
                more = more if args.every > 1 else []
                print(f"wrote {stream.finish(units=units, notes=notes + more, status=state)}")
    if stopped is not None:
        raise stopped
    if png:
        from ..plots import save, trade_space_figure

        units = _summary.summary_units([color, *g.names], md, base.planet, spec)
        title = args.title or base.title or f"{color} over {', '.join(g.names)}: {base.source}"
        fig = trade_space_figure(
            g.names, g.values, g.mode, _Points(g), value, ok, color, units, title=title
        )
        print(f"wrote {save(fig, png)}")
    if corridor_png:
        _corridor(args, md, base, g, plotted, corridor_png, variables, PLANET_NAME)
    failed = tally.failed + sum(r[status] != "ok" for r in kept.values())
    if failed:
        first = tally.first_failure
        old = [(i, r[status]) for i, r in sorted(kept.items()) if r[status] != "ok"]
        if old and (first is None or old[0][0] < first[0]):
            first = old[0]
        i, err = first
        raise RuntimeError(
            f"{failed} of {n} points failed (first: point {i}, "
            f"{_grid.point_label(g.point(i))}: {err}); see {out}"
        )


def fly_jobs(args: Namespace, fmu, jobs, todo: int, common: dict) -> tuple:
    """Every job serially (--serial) or on Dask (--scheduler, else --workers local processes,
    no more than there are points to fly): (the Tally, how it ran, as the command says it)."""
    if args.serial:
        return engine.run_serial(fmu, jobs, **common), "serially"
    workers = min(args.workers, max(todo, 1))
    tally = engine.run_dask(
        fmu,
        jobs,
        scheduler=args.scheduler,
        n_workers=workers,
        timeout=args.scheduler_timeout,
        **common,
    )
    return tally, f"on {args.scheduler}" if args.scheduler else f"on {workers} local workers"


class _Points:
    """The grid's points as a sequence, made on demand (a zip sweep's figure reads them)."""

    def __init__(self, g):
        self.g = g

    def __len__(self):
        return len(self.g)

    def __getitem__(self, i):
        return self.g.point(i)

    def __iter__(self):
        return iter(self.g)


def _corridor(args, md, base, g, plotted, png, variables, planet_name):
    from ..plots import corridor_figure, save, short_title

    bodies = []
    for p in _summary.grid_planets(base, g):
        body = (
            planet_name[p]
            if p
            else float(base.parameters.get("upsilon_o", variables(md)["upsilon_o"].start))
        )
        if body not in bodies:
            bodies.append(body)
    title = args.title or (
        f"{base.title} in the upsilon-mu corridor" if base.title else f"tav sweep: {base.source}"
    )
    if len(plotted) < len(g):
        title = f"{short_title(title, 60)} ({len(plotted)} of {len(g)} points, spread)"
    fig = corridor_figure(
        planets=bodies, Lambda=args.Lambda_lines, trajectories=plotted, title=title
    )
    print(f"wrote {save(fig, png)}")
