"""What each `tav` command does, given its parsed command line (tavtools.cli builds the parsers
and prints what a command raises as one line on stderr, with a non-zero exit).

One function per command: tav_build, tav_run, tav_simulate, tav_plot, tav_sweep,
tav_montecarlo, tav_fidelity, tav_info, tav_map, tav_vh, tav_ssp_build, tav_ssp_run; the bigger
ones delegate to a module of their own. Each checks its inputs, bounds and outputs before any
work (tavtools.limits, tavtools.tables.plan). The heavy modules are imported inside them, so
that `tav --help` is quick and `tav ssp run` never imports tavmodel (tavtools.ssp).
"""

from __future__ import annotations

import math
import sys
import tempfile
from argparse import Namespace
from pathlib import Path
from typing import Any, Optional, Sequence

from . import interrupt, paths
from . import limits as _limits
from .command_inputs import (
    DEFAULT_FMU,
    build_native_fmu,
    build_python_fmu,
    built,
    check_title,
    default_output,
    fmu_of,
    mission_of,
)
from .tables import FIGURE, TABLE, TABLE_OR_PARQUET, plan, plan_folder


def _notes(command: str, mission: Any, fmu: Path) -> list:
    notes = [f"tav {command}: {mission.source} through {fmu}"]
    if mission.title:
        notes.append(f"title: {' '.join(mission.title.split())}")
    return notes


def _fly(
    fmu: Path,
    mission: Any,
    md: Any,
    lim: _limits.Limits,
    progress: Optional[bool],
    master: str = "c",
) -> tuple:
    """(result, log, the PartialRun or None): a run that an interruption cut short gives its
    rows so far."""
    from .simulate import PartialRun, run

    try:
        result, log = run(fmu, mission, md=md, progress=progress, limits=lim, master=master)
        return result, log, None
    except PartialRun as e:
        return e.result, e.log, e


# --- build, run --------------------------------------------------------------------------------


def tav_build(args: Namespace) -> None:
    """tav build: the FMI 2.0 FMU, or with --fmi3 the FMI 3.0 one."""
    if args.fmi3:  # the same model as an FMI 3.0 Co-Simulation FMU (docs/fmi3.md)
        from .build_fmi3 import DEFAULT_FMU as default
        from .build_fmi3 import build_tav as builder
    else:
        default, builder = DEFAULT_FMU, build_python_fmu
    (out,) = plan([("--output", args.output or default, (".fmu",), "an FMU")])
    print(f"wrote {builder(out)}")


def tav_run(args: Namespace) -> None:
    """tav run: `tav simulate` of the default mission (tavtools.mission.DEFAULT_MISSION) into
    --output-dir, with the figure of altitude against range."""
    from .mission import default_mission
    from .model_description import read_model_description, table_units
    from .plots import mission_figure, save
    from .tables import write_csv

    lim = _limits.of(args)
    fmu = Path(args.fmu)
    out = plan_folder("--output-dir", args.output_dir)
    if args.rebuild or not fmu.exists():
        built(fmu, build_python_fmu)
    md = read_model_description(fmu, lim)
    mission = default_mission(md, lim)
    csv_path, png_path = out / "default_mission.csv", out / "default_mission.png"
    plan([("", csv_path, TABLE, "a CSV table"), ("", png_path, (".png",), "a figure")], [fmu])
    result, lines, stopped = _fly(fmu, mission, md, lim, progress=False, master=args.master)
    if stopped is not None:
        t_end = float(result["time"][-1])
        write_csv(
            result,
            csv_path,
            units=table_units(md, mission.planet),
            status=f"partial: interrupted ({stopped}) at t = {t_end!r} s",
            notes=_notes("run", mission, fmu)[:1],
        )
        print(f"wrote {csv_path} ({len(result)} rows, partial)")
        raise stopped
    write_csv(
        result, csv_path, units=table_units(md, mission.planet), notes=_notes("run", mission, fmu)
    )
    save(mission_figure(result, mission), png_path)
    _report(lines, result, mission)
    print(f"wrote {csv_path} and {png_path}")


def _report(log: Sequence[str], result: Any, mission: Any) -> None:
    """What `tav run` and `tav simulate` say of a flight, alike: the FMU's notes (a refusal, a
    failure, the model-validity note) on stderr, then how the flight ended in one line."""
    from .simulate import stop_summary

    for line in log:
        if any(word in line for word in ("refused", "doubtful", "failed")):
            print(f"FMU: {line}", file=sys.stderr)
    print(stop_summary(result, mission))


# --- simulate ----------------------------------------------------------------------------------


def tav_simulate(args: Namespace) -> None:
    """tav simulate: one mission (file and/or flags) through the FMU; a CSV, a figure."""
    from .model_description import read_model_description, table_units
    from .plots import ground_track_figure, is_three_dimensional, save, trajectory_figure
    from .tables import columns, write_csv

    lim = _limits.of(args)
    fmu = fmu_of(args)
    md = read_model_description(fmu, lim)
    mission, _ = mission_of(args, md, lim=lim)
    out = Path(args.output_file) if args.output_file else default_output(args, ".csv")
    out, png = plan(
        [("-o", out, TABLE, "a CSV table"), ("--plot", args.plot, FIGURE, "a figure")],
        [args.mission, fmu],
    )
    late = mission.unreached_steps()
    if late:
        print(
            f"note: {len(late)} schedule step(s) at t >= stop_time = {mission.stop_time:g} "
            f"never act",
            file=sys.stderr,
        )
    result, log, stopped = _fly(fmu, mission, md, lim, args.progress, master=args.master)
    status = "complete"
    if stopped is not None:
        t_end = float(result["time"][-1])
        status = (
            f"partial: interrupted ({stopped}) after {len(result)} of up to "
            f"{mission.rows()} rows, at t = {t_end!r} {mission.time_unit}"
        )
    else:
        _report(log, result, mission)
    with interrupt.shielded():
        write_csv(
            result,
            out,
            units=table_units(md, mission.planet),
            status=status,
            notes=_notes("simulate", mission, fmu),
        )
        print(f"wrote {out} ({len(result)} rows{', partial' if stopped else ''})")
    if stopped is not None:
        raise stopped
    if png:
        title = mission.title or f"tav simulate: {mission.source}"
        if is_three_dimensional(columns(result)):  # dynamics 5: the ground track
            from tavmodel import planets

            radius = planets.get(mission.planet).R
            fig = ground_track_figure(result, title=title, radius=radius)
        else:
            fig = trajectory_figure(
                [(mission.title or Path(out).stem, result)], x=args.x, title=title
            )
        print(f"wrote {save(fig, png)}")


# --- plot --------------------------------------------------------------------------------------


def tav_plot(args: Namespace) -> None:
    """tav plot: trajectories from CSV tables, or the upsilon-mu corridor."""
    from .plots import corridor_figure, save, split_points, trajectory_figure
    from .tables import read_table

    lim = _limits.of(args)
    check_title(args.title, lim, "--title")
    if args.kind == "trajectory":
        if not args.tables:
            raise ValueError("a trajectory plot needs at least one CSV table (from tav simulate)")
        default = Path(args.tables[0]).with_suffix(".png")
    else:
        default = Path("results") / "corridor.png"
    (out,) = plan([("-o", args.output or default, FIGURE, "a figure")], args.tables)
    tables = []
    for f in args.tables:
        for label, t in split_points(read_table(f, lim)):
            tables.append((label or Path(f).stem, t))
    if args.kind == "trajectory":
        fig = trajectory_figure(tables, x=args.x, title=args.title)
    else:
        fig = corridor_figure(
            planets=args.planets, Lambda=args.Lambda, trajectories=tables, title=args.title
        )
    print(f"wrote {save(fig, out)}")


# --- sweep -------------------------------------------------------------------------------------


def tav_sweep(args: Namespace) -> None:
    """tav sweep: many missions on Dask (or --serial); the summary table, the trajectories,
    the trade-space figure (tavtools.sweep.command)."""
    from .sweep.command import tav_sweep as run

    run(args)


def tav_montecarlo(args: Namespace) -> None:
    """tav montecarlo: N dispersed copies of a mission through the FMU; the per-sample table,
    the statistics and the figure (tavtools.montecarlo.command)."""
    from .montecarlo.command import tav_montecarlo as run

    args.footprint_x, args.footprint_y = args.footprint
    run(args)


def tav_fidelity(args: Namespace) -> None:
    """tav fidelity: a mission at every level with tavmodel.PlanetFlight, no FMU; the table and
    the figure (tavtools.fidelity_command)."""
    from .fidelity_command import tav_fidelity as run

    run(args)


# --- info --------------------------------------------------------------------------------------


def tav_info(args: Namespace) -> None:
    """tav info: the FMU's model info, default experiment and variables (like fmpy info)."""
    from .model_description import info_lines

    fmu = Path(args.fmu)
    if not fmu.exists():
        raise FileNotFoundError(f"FMU {str(fmu)!r} not found (build it with `tav build`)")
    try:
        print("\n".join(info_lines(fmu, args.causality, _limits.of(args))))
        sys.stdout.flush()
    except BrokenPipeError:  # `tav info | head`: the reader left, that is no error
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())


# --- map ---------------------------------------------------------------------------------------


def tav_map(args: Namespace) -> None:
    """tav map: the closed-form map over (planet, Lambda, eta, upsilon_0); a table, contours."""
    from . import maps
    from .plots import contour_figure, save
    from .progress import bar
    from .tables import write

    lim = _limits.of(args)
    check_title(args.title, lim, "--title")
    bodies = list(args.planet or [])
    bodies += [float(x) for x in args.upsilon_o or []]
    if not bodies:
        bodies = ["Earth"]
    flags = (("--Lambda", args.Lambda), ("--eta", args.eta), ("--upsilon-0", args.upsilon_0))
    counts = [maps.value_count(flag, text) for flag, text in flags]
    lim.check(
        "cells",
        len(bodies) * math.prod(counts),
        f"grid cells ({len(bodies)} x {' x '.join(map(str, counts))})",
    )
    axes = [maps.parse_values(flag, text) for flag, text in flags]
    out = Path(args.output_file or Path("results") / "map.csv")
    out, png = plan(
        [
            ("-o", out, TABLE_OR_PARQUET, "a table (CSV, or Parquet with pyarrow)"),
            ("--plot", args.plot, FIGURE, "a figure"),
        ],
        [],
    )
    m = maps.compute(
        *axes,
        bodies,
        theta_limit=args.theta_limit,
        upsilon_limit=args.upsilon_limit,
        i_sp=args.i_sp,
    )
    ok = int(m.data["equilibrium_ok"].sum())
    print(
        f"{m.size} grid points ({' x '.join(str(n) for n in m.shape)}: planet x Lambda x eta x "
        f"upsilon_0) in {m.seconds * 1e3:.1f} ms ({m.rate:.3g} points/s); equilibrium "
        f"assumptions hold at {ok} of {int(m.data['applicable'].sum())} applicable points"
    )
    fig = None
    if png:  # drawn before the table is written: a bad --quantity fails before any output
        fig = contour_figure(m, args.quantity, x=args.x, y=args.y, title=args.title)
    notes = [
        f"tav map: closed forms over {' x '.join(map(str, m.shape))} cells "
        f"(planet x Lambda x eta x upsilon_0)"
    ]
    written = write(
        m.table(),
        out,
        units=maps.UNITS,
        notes=notes,
        progress=lambda rows: bar(rows, "row", True, desc="writing", delay=2.0),
    )
    print(f"wrote {written}")
    if fig is not None:
        print(f"wrote {save(fig, png)}")


# --- vh ----------------------------------------------------------------------------------------


def tav_vh(args: Namespace) -> None:
    """tav vh: assumption III.12 along an Earth trajectory of the FMU (US 1976)."""
    from . import vh_study
    from .mission import PLANET_NAME, MissionError
    from .model_description import read_model_description
    from .plots import save, vh_figure
    from .simulate import run
    from .tables import write_csv

    lim = _limits.of(args)
    fmu = fmu_of(args)
    md = read_model_description(fmu, lim)
    if args.mission is None:
        raise ValueError(
            "give a mission file in Earth planet mode, e.g. examples/earth_boost_glide.toml"
        )
    mission, _ = mission_of(args, md, lim=lim)
    if mission.planet != 1:
        raise MissionError(
            f"planet = {PLANET_NAME[mission.planet]} in {mission.source}: "
            f'the V_H study needs planet = "Earth" (US 1976)'
        )
    out = Path(args.output_file) if args.output_file else default_output(args, "_vh.csv")
    out, png = plan(
        [("-o", out, TABLE, "a CSV table"), ("--plot", args.plot, FIGURE, "a figure")],
        [args.mission, fmu],
    )
    result, _ = run(fmu, mission, md=md, progress=args.progress, limits=lim)
    s = vh_study.study(
        result,
        [step["t"] for step in mission.schedule],
        threshold=args.threshold,
        altitude=args.altitude,
    )
    print("\n".join(vh_study.summary_lines(s)))
    write_csv(
        {k: v for k, v in s.items() if k != "threshold"},
        out,
        units=vh_study.UNITS,
        notes=_notes("vh", mission, fmu)
        + [f"altitude: {args.altitude}, threshold {args.threshold:g}"],
    )
    print(f"wrote {out}")
    if png:
        title = args.title or (f"III.12 along {mission.title}" if mission.title else None)
        print(f"wrote {save(vh_figure(s, title=title), png)}")


# --- ssp build, ssp run ------------------------------------------------------------------------


def _parse_set(items: Optional[list]) -> dict:
    """{component: {name: value text}} from --set COMPONENT.NAME=VALUE arguments."""
    from .ssp.errors import SspError

    out = {}
    for item in items or []:
        key, sep, value = item.partition("=")
        comp, dot, name = key.partition(".")
        if not sep or not dot or not comp or not name:
            raise SspError(f"--set {item!r}: expected COMPONENT.NAME=VALUE")
        out.setdefault(comp, {})[name] = value
    return out


def tav_ssp_build(args: Namespace) -> None:
    """tav ssp build: the BoostGlide package (the FMUs built first when missing)."""
    from .ssp.writer import build_ssp

    lim = _limits.of(args)
    native = getattr(args, "native", False)
    tav = Path(args.tav or (paths.NATIVE_FMU if native else paths.TAV_FMU))
    prop = Path(args.propulsion)
    output = args.output or (paths.NATIVE_SSP if native else paths.SSP)
    (out,) = plan([("--output", output, (".ssp",), "an SSP package")], [tav, prop])
    if args.rebuild or not tav.exists():
        built(tav, build_native_fmu if native else build_python_fmu)
    if args.rebuild or not prop.exists():
        from .build_propulsion import build_propulsion

        built(prop, build_propulsion)
    experiment = {
        k: v
        for k, v in (("stopTime", args.stop_time), ("stepSize", args.step_size))
        if v is not None
    }
    path = build_ssp(
        out, tav, prop, parameters=_parse_set(args.set), experiment=experiment, limits=lim
    )
    print(f"wrote {path}")


def _rows_table(columns: list, rows: list) -> dict:
    """The columns of an SSP run's rows ([t, value, ...]): time, then one per connector
    (integers kept as integers)."""
    import numpy as np

    out = {"time": [r[0] for r in rows]}
    for i, name in enumerate(columns, start=1):
        out[name] = [r[i] for r in rows]
    return {
        k: (
            np.array(v, dtype=np.int64)
            if v and all(isinstance(x, int) and not isinstance(x, bool) for x in v)
            else np.array(v, dtype=float)
        )
        for k, v in out.items()
    }


def _has_libcosimpy() -> bool:
    import importlib.util

    return importlib.util.find_spec("libcosimpy") is not None


def choose_importer(requested: Optional[str], libcosim_installed: bool) -> str:
    """The importer `tav ssp run` uses: the one asked for, else libcosim where libcosimpy is
    installed (an optional dependency: its wheels are not on every platform) and fmpy (always
    installed) otherwise, said in one line. libcosim asked for without libcosimpy is refused
    in one line that names both ways out."""
    if requested == "libcosim" and not libcosim_installed:
        raise RuntimeError(
            "--importer libcosim needs libcosimpy, which is not installed: pip install "
            "'tavmodel[libcosim]' (or libcosimpy), or run with --importer fmpy"
        )
    if requested is None and not libcosim_installed:
        print(
            "tav ssp run: libcosimpy is not installed, running with fmpy (pip install "
            "'tavmodel[libcosim]' for OSP libcosim)",
            file=sys.stderr,
        )
        return "fmpy"
    return requested or "libcosim"


def tav_ssp_run(args: Namespace) -> None:
    """tav ssp run: a package through libcosim or fmpy, from a checked copy; a CSV, a figure."""
    from .ssp.errors import PartialSystemRun, SspError
    from .ssp.reader import checked_copy, experiment, read_system, table_units
    from .tables import write_csv

    lim = _limits.of(args)
    ssp = Path(args.ssp)
    args.importer = choose_importer(args.importer, _has_libcosimpy())
    stem = f"{ssp.stem}_{args.importer}"
    with tempfile.TemporaryDirectory(prefix="tav_ssp_") as tmp:
        copy = checked_copy(ssp, tmp, lim)
        system = read_system(copy, ssp, lim)
        experiment(system, args.stop_time, args.step_size, lim)  # refused before any output
        out = plan_folder("--output-dir", args.output_dir)
        csv_path, png_path = plan(
            [
                ("", out / f"{stem}.csv", TABLE, "a CSV table"),
                ("", out / f"{stem}.png", (".png",), "a figure"),
            ],
            [ssp],
        )
        units = table_units(system)
        notes = [f"tav ssp run: {ssp} with {args.importer}"]
        try:
            if args.importer == "libcosim":
                from .ssp.libcosim_runner import run_libcosim

                columns, rows, note = run_libcosim(
                    copy, args.stop_time, args.step_size, lim, args.progress, label=ssp
                )
            else:
                from .ssp.fmpy_runner import run_fmpy

                columns, rows = run_fmpy(
                    copy, args.stop_time, args.step_size, lim, args.progress, label=ssp
                )
                note = None
        except PartialSystemRun as e:
            status = f"partial: interrupted ({e}) after {len(e.rows)} steps"
            write_csv(
                _rows_table(e.columns, e.rows), csv_path, units=units, notes=notes, status=status
            )
            print(f"wrote {csv_path} ({len(e.rows)} rows, partial)")
            raise
    if note:
        print(note)
    if not rows:
        raise SspError(f"{args.importer} completed no step")
    status = "complete" if note is None else f"partial: {note}"
    write_csv(_rows_table(columns, rows), csv_path, units=units, notes=notes, status=status)
    from .plots import save, ssp_figure  # after the run: plots import tavmodel

    save(ssp_figure(columns, rows, f"{ssp.name} ({args.importer})", system), png_path)
    last = dict(zip(["time"] + columns, rows[-1]))
    summary = "  ".join(
        f"{k} = {last[k]:.6g}"
        for k in ("time", "TAV.upsilon", "TAV.Delta", "TAV.mass_ratio", "Propulsion.cutoff")
        if k in last
    )
    print(summary)
    print(f"wrote {csv_path} and {png_path}")
