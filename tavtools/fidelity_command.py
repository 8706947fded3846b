"""`tav fidelity`: a mission flown at every fidelity level and atmosphere with
tavmodel.PlanetFlight (no FMU), the table of their differences from the reference (stdout and
-o CSV) and the figure (--plot). The comparison itself is tavtools.fidelity."""

from __future__ import annotations

import signal
from pathlib import Path
from typing import Any, List

from tavmodel import planets

from . import interrupt
from . import limits as _limits
from .fidelity import (
    UNITS,
    Row,
    Setting,
    find,
    fly,
    load,
    markdown,
    reference,
    reference_line,
    sampling_line,
    settings,
    start,
    table,
    unused,
)
from .mission import MissionError
from .tables import FIGURE, TABLE, plan, write_csv


def tav_fidelity(args: Any) -> None:
    """tav fidelity: the table (stdout and -o CSV) and the figure (--plot)."""
    lim = _limits.of(args)
    mission = load(args.mission, lim)
    planet = planets.BY_INDEX[mission.planet]
    todo = settings(planet)
    lim.check(
        "rows",
        mission.rows() * len(todo),
        f"rows of {mission.source} over {len(todo)} levels "
        f"(levels x (stop_time / output_interval + 1))",
    )
    if mission.title:
        lim.check("title", len(mission.title), "characters of the mission's title")
    out = (
        Path(args.output_file)
        if args.output_file
        else Path("results") / f"{Path(args.mission).stem.removesuffix('_fidelity')}_fidelity.csv"
    )
    out, png = plan(
        [("-o", out, TABLE, "a CSV table"), ("--plot", args.plot, FIGURE, "a figure")],
        [args.mission],
    )
    try:  # what the paper's model refuses is the mission's fault, not a level's
        start(planet, mission, Setting(3))
    except ValueError as e:
        raise MissionError(f"{mission.source}: {' '.join(str(e).split())}") from None
    ref_setting = reference(planet, mission)
    print(f"{planet.name}: {mission.title or mission.source}")
    print(reference_line(planet, mission, ref_setting, None))
    if unused(mission):
        print(f"not used here (every level and atmosphere is flown): {', '.join(unused(mission))}")
    rows: List[Row] = []

    def done(row):
        rows.append(row)
        what = (
            f"{row.end} after {row.values['time']:.1f} s" if row.flown else f"refused: {row.note}"
        )
        print(f"  flown {row.setting.label}: {what}", flush=True)

    notes = [
        f"tav fidelity: {mission.source} with tavmodel.PlanetFlight",
        reference_line(planet, mission, ref_setting, None),
        sampling_line(mission),
    ]
    if mission.title:
        notes.insert(1, f"title: {' '.join(mission.title.split())}")
    try:
        for s in todo:
            done(fly(planet, mission, s))
    except interrupt.Interrupted as e:  # keep the rows flown (differences need the reference)
        ref_row = find(rows, ref_setting)
        name = signal.Signals(e.signum).name
        write_csv(
            table(rows, ref_row),
            out,
            units=UNITS,
            notes=notes,
            status=f"partial: interrupted ({name}) after {len(rows)} of {len(todo)} levels",
        )
        print(f"wrote {out} (partial: {len(rows)} of {len(todo)} levels)")
        raise
    ref_row = find(rows, ref_setting)
    print()
    print("\n".join(markdown(rows, ref_row)))
    print()
    print(reference_line(planet, mission, ref_setting, ref_row))
    print(sampling_line(mission))
    write_csv(table(rows, ref_row), out, units=UNITS, notes=notes)
    print(f"wrote {out}")
    if png:
        from .plots import fidelity_figure, save

        title = args.title or mission.title or f"{planet.name}: every level"
        print(f"wrote {save(fidelity_figure(rows, ref_row, title=title), png)}")
