"""A sweep's tables: one summary row per point, and the long table of trajectories.

A point's summary row is made where it flew (a worker) from the flight's last row and extremes
(tavtools.master.Flown), so that only the row travels back. The summary table streams to its
file row by row in point order (SummaryTable): its memory does not grow with the points.
"""

from __future__ import annotations

import math
from typing import Any, Optional, Sequence

import numpy as np

from tavmodel.codes import EVENTS

from ..mission import PLANET_NAME, Mission, planet_index
from ..model_description import table_units
from .grid import Grid, point_label

END_STATE = ("tau", "upsilon", "mu", "Delta", "mass_ratio", "V", "h", "D")
#: dynamics 5's end state (0 at the other levels; NaN from an FMU without these outputs)
END_STATE_3D = ("latitude", "longitude", "heading", "crossrange")
SUMMARY_KEYS = (
    ["status", "event", "stop", "t_end", "time_unit"]
    + [f"{k}_end" for k in END_STATE]
    + ["max_load_factor", "max_abs_theta", "max_q", "rows", "seconds"]
    + [f"{k}_end" for k in END_STATE_3D]
)
_TEXT = ("status", "stop", "time_unit")
_INTEGER = ("event", "rows")
INTERRUPTED = "interrupted"

UNITS = {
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
    "latitude_end": "rad",
    "longitude_end": "rad",
    "heading_end": "rad",
    "crossrange_end": "m",
    "max_load_factor": "1",
    "max_abs_theta": "rad",
    "max_q": "Pa",
    "rows": "1",
    "seconds": "s",
    "planet": "text",
}


def time_unit(kwargs: dict) -> str:
    """The time unit of a flight from its fmpy arguments: tau at planet 0, else s."""
    return "tau" if int(kwargs["start_values"].get("planet", 0)) == 0 else "s"


def summary_row(unit: str, flown: Any, error: Optional[str], seconds: float) -> dict:
    """The summary of one point: how and when the flight ended, its final state, its peaks.
    flown: a tavtools.master.Flown, or None when the point did not fly (error says why)."""
    row = {"status": "ok" if error is None else error}
    if flown is not None and flown.rows:
        last = flown.last[0]
        ev = int(last["event"])
        row.update(
            event=ev,
            stop=EVENTS.get(ev, str(ev)),
            t_end=float(last["event_time"]) if ev else float(last["time"]),
            time_unit=unit,
            **{f"{k}_end": float(last[k]) for k in END_STATE},
            **{
                f"{k}_end": float(last[k]) if k in last.dtype.names else math.nan
                for k in END_STATE_3D
            },
            max_load_factor=float(flown.maximum["load_factor"]),
            max_abs_theta=float(flown.max_abs["theta"]),
            max_q=float(flown.maximum["q"]),
            rows=int(flown.rows),
        )
    row["seconds"] = float(seconds)
    return row


def summary_units(names: Sequence[str], md: Any, planet: int, spec: dict) -> dict:
    """{column: unit} of the summary table: t_end in the point's time_unit (s or 1 = tau), a
    swept FMU variable in the FMU's unit, a swept stop_time or output_interval in time_unit."""
    out = {n: UNITS.get(n) for n in names}
    # a swept planet is written by name (text), not as the FMU's integer code
    out.update({k: u for k, u in table_units(md, planet).items() if k in spec and k != "planet"})
    out.update({k: "s or 1 (time_unit)" for k in ("stop_time", "output_interval") if k in spec})
    return out


def trajectories_units(md: Any, planet: int, planets: Sequence[int]) -> dict:
    """{column: unit} of the long table of the points' trajectories: the base mission's
    (planet: its planet), time in both units when the points mix planet = 0 and planet mode."""
    units = {"point": "1", "label": "text", **table_units(md, planet)}
    modes = {p != 0 for p in planets}
    if len(modes) > 1:
        units["time"] = units["event_time"] = "s or 1 (planet = 0)"
    elif modes:
        units["time"] = units["event_time"] = "s" if modes.pop() else "1"
    return units


def grid_planets(base: Mission, grid: Grid) -> list:
    """The planets the points fly on (the swept ones, or the base's)."""
    if "planet" in grid.names:
        return sorted({planet_index(v) for v in grid.values[grid.names.index("planet")]})
    return [base.planet]


def columns(grid: Grid) -> list:
    """The summary table's columns in order."""
    cols = ["point", "label", *grid.names]
    if "planet" in grid.names:
        cols.append("planet")
    return cols + SUMMARY_KEYS


def _number(x: Any) -> str:
    return repr(float(x))


class RowFormat:
    """Formats a point's summary row as the CSV fields of columns(grid), as write_csv would
    (floats by repr, so that they read back bit for bit)."""

    def __init__(self, grid: Grid) -> None:
        self.grid = grid
        self.numeric = [grid.numeric(n) for n in grid.names]

    def fields(self, i: int, row: dict) -> list:
        point = self.grid.point(i)
        out = [str(i), point_label(point)]
        out += [_number(v) if num else str(v) for v, num in zip(point.values(), self.numeric)]
        if "planet" in point:
            out.append(PLANET_NAME[planet_index(point["planet"])])
        return out + summary_fields(row)


def summary_fields(row: dict) -> list:
    """A summary row's SUMMARY_KEYS as CSV fields (floats by repr; -1 and nan where the point
    did not fly)."""
    out = []
    for k in SUMMARY_KEYS:
        v = row.get(k)
        if k in _TEXT:
            out.append("" if v is None else str(v))
        elif k in _INTEGER:
            out.append(str(-1 if v is None else int(v)))
        else:
            out.append(_number(math.nan if v is None else v))
    return out


def summary_table(grid: Grid, rows: Sequence[dict]) -> dict:
    """The summary as a dict of numpy columns (for a sweep held in memory): one row per point."""
    fmt = RowFormat(grid)
    names = columns(grid)
    fields = [fmt.fields(i, r) for i, r in enumerate(rows)]
    out = {}
    for j, name in enumerate(names):
        col = [f[j] for f in fields]
        if name in ("point", *_INTEGER):
            out[name] = np.array([int(x) for x in col])
        else:
            try:
                out[name] = np.array([float(x) for x in col])
            except ValueError:
                out[name] = np.array(col)
    return out


def trajectory_columns(i: int, point: dict, result: np.ndarray) -> dict:
    """One point's trajectory as the long table's columns: point, label, the FMU's."""
    cols = {
        "point": np.full(len(result), i),
        "label": np.full(len(result), point_label(point), dtype=object).astype(str),
    }
    for n in result.dtype.names:
        cols[n] = result[n]
    return cols


def identical(a: Optional[np.ndarray], b: Optional[np.ndarray]) -> bool:
    """Bit-identical results: same fields, dtype, length and bytes."""
    if a is None or b is None:
        return a is b
    return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()
