"""`tav montecarlo MISSION.toml -n N --seed S`: N dispersed copies of a mission through the FMU,
on the sweep's engine; the per-sample table, the statistics, the histograms and the footprint.

The per-sample table streams to its file in sample order (sample 0 the nominal flight, then
1..N); a Ctrl-C keeps every finished sample and `--resume FILE` flies only those a partial table
lacks (refusing a table of another mission, dispersion set, seed or N: a hash of all four is in
its header). The statistics and the figure are made from the finished table, read back.
"""

from __future__ import annotations

import math
import sys
import time
from argparse import Namespace
from collections import deque
from pathlib import Path

import numpy as np

from .. import interrupt
from .. import limits as _limits
from ..command_inputs import default_output, fmu_of, mission_of
from ..sweep import engine
from ..sweep import resume as _resume
from ..sweep import summary as _summary
from ..sweep.command import fly_jobs
from ..tables import FIGURE, TABLE, plan
from . import dispersions as _disp
from . import stats as _stats


def tav_montecarlo(args: Namespace) -> None:
    from ..mission import MissionError
    from ..model_description import read_model_description
    from ..tables import CsvStream

    lim = _limits.of(args)
    fmu = fmu_of(args)
    md = read_model_description(fmu, lim)
    if not args.mission:
        raise MissionError("tav montecarlo needs a mission file with a [dispersions] table")
    base, table = mission_of(args, md, lim=lim, allow="dispersions")
    if table is None:
        raise MissionError(f"{args.mission} has no [dispersions] table: nothing to disperse")
    dispersions = _disp.parse(table, base, md, args.mission)
    for flag, column in (("X", args.footprint_x), ("Y", args.footprint_y)):
        if column not in _stats.COLUMNS:
            raise ValueError(
                f"--footprint {flag} = {column!r} is not one of {', '.join(_stats.COLUMNS)}"
            )
    if args.samples < 1:
        raise ValueError(f"-n {args.samples} is outside [1, inf): the number of samples")
    lim.check("points", args.samples + 1, "flights of the Monte Carlo set (N + the nominal)")
    if not args.serial and not args.scheduler and not 1 <= args.workers <= lim["workers"]:
        raise _limits.LimitError(
            f"--workers {args.workers} is outside [1, {int(lim['workers'])}] (the limit workers, "
            f"this machine's cores; raise it with --limit workers=N)"
        )
    samples = _disp.Samples(dispersions, args.seed, args.samples)
    jobs = _disp.MonteCarloJobs(base, samples)
    jobs.mission(0, md, lim)  # the nominal mission is whole (a bad one stops here, not per row)
    n = len(samples)
    digest = _disp.digest(base, dispersions, args.seed, args.samples)
    names = _disp.columns(samples)
    out = Path(args.output_file) if args.output_file else default_output(args, "_montecarlo.csv")
    kept = {}
    if args.resume:
        kept = _resume.finished_rows(Path(args.resume), digest, n, names, lim)
    inputs = [args.mission, fmu]
    if args.resume and Path(args.resume).resolve() != out.resolve():
        inputs.append(args.resume)
    out, stats_path, png = plan(
        [
            ("-o", out, TABLE, "a CSV table"),
            ("--stats", args.stats, TABLE, "a CSV table"),
            ("--plot", args.plot, FIGURE, "a figure"),
        ],
        inputs,
    )
    pending = deque(sorted(kept))
    summary = CsvStream(out)
    # what the statistics need, kept as the samples finish (129 bytes a sample, not the table)
    cols = {"sample": np.arange(n), "ok": np.zeros(n, bool), "event": np.full(n, -1.0)}
    cols.update({c: np.full(n, math.nan) for c in _stats.COLUMNS})
    where = {c: names.index(c) for c in ("status", "event", *_stats.COLUMNS)}

    def flush_kept(upto):
        while pending and pending[0] < upto:
            i = pending.popleft()
            fields = kept[i]
            summary.append_fields(names, [fields])
            cols["ok"][i] = fields[where["status"]] == "ok"
            for c in ("event", *_stats.COLUMNS):
                cols[c][i] = float(fields[where[c]])

    def on_result(i, o):
        flush_kept(i)
        row = o["row"]
        summary.append_fields(names, [o["fields"] if "fields" in o else jobs.fields(i, row)])
        cols["ok"][i] = o["error"] is None
        cols["event"][i] = row.get("event", -1)
        for c in _stats.COLUMNS:
            cols[c][i] = row.get(c, math.nan)

    start = time.perf_counter()
    stopped = None
    common = dict(
        progress=args.progress,
        on_result=on_result,
        limits=lim,
        master=args.master,
        recording=engine.Recording(trajectories=False),
        skip=sorted(kept),
    )
    todo = n - len(kept)
    try:
        tally, how = fly_jobs(args, fmu, jobs, todo, common)
    except engine.SweepInterrupted as e:
        tally, stopped, how = e.outcomes, e, "before the interruption"
    except BaseException:
        summary.discard()
        raise
    flush_kept(n)
    wall = time.perf_counter() - start
    units = {"sample": "1", **{d.column: d.unit for d in dispersions}}
    units.update({k: _summary.UNITS.get(k) for k in _summary.SUMMARY_KEYS})
    units["t_end"] = "1" if base.planet == 0 else "s"  # tau at planet 0
    done = tally.done + len(kept)
    state = "complete" if stopped is None else f"partial: interrupted after {done} of {n} samples"
    notes = [
        f"tav montecarlo: {base.source} through {fmu}, N = {args.samples} samples + the "
        f"nominal (sample 0), seed {args.seed}",
        _resume.header(digest, n),
        "dispersions: " + "; ".join(_describe(d) for d in dispersions),
    ]
    if kept:
        notes.append(f"resumed from {args.resume}: {len(kept)} finished samples kept")
    with interrupt.shielded():
        summary.finish(units=units, notes=notes, status=state)
        again = f" ({len(kept)} kept from {args.resume})" if kept else ""
        print(f"{tally.done} of {todo} flights {how} in {wall:.2f} s{again}; wrote {out}")
    if stopped is not None:
        raise stopped
    stats = _stats.statistics(cols, units)
    tally_ends = _stats.counts(cols)
    print(_stats.printed(stats, tally_ends))
    if stats_path:
        _write_stats(stats_path, stats, tally_ends, notes)
        print(f"wrote {stats_path}")
    if png:
        from ..plots import dispersion_figure, save

        title = args.title or base.title or f"tav montecarlo: {base.source}"
        fig = dispersion_figure(
            cols, stats, units, footprint=(args.footprint_x, args.footprint_y), title=title
        )
        print(f"wrote {save(fig, png)}")
    if tally_ends["refused"]:
        print(
            f"{tally_ends['refused']} of {tally_ends['samples']} samples were refused "
            f"(their rows say why); the statistics are over the others",
            file=sys.stderr,
        )


def _describe(d) -> str:
    if d.distribution == "uniform":
        what = f"uniform [{d.low!r}, {d.high!r}]"
    elif d.distribution == "normal":
        what = f"normal mean {d.center!r} sigma {d.sigma!r}"
    else:
        what = f"lognormal median {d.center!r} sigma(ln) {d.sigma!r}"
    if d.truncate:
        what += f" truncated to [{d.truncate[0]!r}, {d.truncate[1]!r}]"
    return f"{d.column} {what}"


def _write_stats(path, stats, tally, notes) -> None:
    import csv

    from ..tables import atomic

    with atomic(Path(path)) as final:
        with open(final, "w", newline="", encoding="utf-8") as f:
            for note in notes:
                f.write(f"# {note}\n")
            w = csv.writer(f)
            w.writerow(_stats.STAT_COLUMNS)
            w.writerows(_stats.stats_rows(stats, tally))
