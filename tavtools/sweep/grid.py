"""A sweep's grid: the points, made on demand from the lists of values, and their checks.

A sweep is a base mission (tavtools.mission) and a grid of values for names that a mission
knows: mission keys (planet, stop_time, output_interval), FMU parameters, or FMU inputs (held
constant over the whole flight). In a mission file:

    [sweep]
    mode = "product"            # every combination (default); "zip": the i-th of each list
    V_0 = [2000.0, 3000.0]
    Lambda = [2.0, 4.0]

A Grid never holds its points: point i is made from the lists when asked (the last name varies
fastest, as itertools.product), so a 10^6-point grid costs what its lists cost. Every value is
checked once per list before anything runs (check_grid), which is what a point's mission checks
too, but for the combinations of stop_time and output_interval, checked point by point.
"""

from __future__ import annotations

import hashlib
import json
import math
from typing import Any, Iterator, Optional, Sequence

import numpy as np

from ..limits import Limits
from ..mission import Mission, finish

MODES = ("product", "zip")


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


class Grid:
    """The points of {name: [values]}: every combination ("product", the last name varying
    fastest) or the i-th value of each list ("zip"), made one by one on demand."""

    def __init__(self, spec: dict, mode: str = "product") -> None:
        _check_spec(spec, mode)
        self.mode = mode
        self.names = list(spec)
        self.values = [list(spec[n]) for n in self.names]
        self.shape = tuple(len(v) for v in self.values)
        self.size = self.shape[0] if mode == "zip" else math.prod(self.shape)

    def __len__(self) -> int:
        return self.size

    def axis_indices(self, i: int) -> tuple:
        """The index into each name's list of point i."""
        if not 0 <= i < self.size:
            raise IndexError(f"point {i} is outside the grid's {self.size} points")
        if self.mode == "zip":
            return (i,) * len(self.names)
        return tuple(int(k) for k in np.unravel_index(i, self.shape))

    def point(self, i: int) -> dict:
        """Point i as {name: value}."""
        return {n: v[k] for n, v, k in zip(self.names, self.values, self.axis_indices(i))}

    def __iter__(self) -> Iterator[dict]:
        return (self.point(i) for i in range(self.size))

    def numeric(self, name: str) -> bool:
        """Whether every value of a name reads as a number (its column is then a float)."""
        try:
            [float(v) for v in self.values[self.names.index(name)]]
            return True
        except (TypeError, ValueError):
            return False

    def spread(self, k: int) -> list:
        """k point indices spread evenly over the grid, first and last included."""
        k = max(0, min(int(k), self.size))
        if k == 0:
            return []
        return sorted({int(round(x)) for x in np.linspace(0, self.size - 1, k)})


def count_points(spec: dict, mode: str = "product") -> int:
    """How many points the grid has, without making them (checks the spec)."""
    return len(Grid(spec, mode))


def grid_points(spec: dict, mode: str = "product") -> list:
    """A list of {name: value} points from {name: [values]} (see Grid)."""
    return list(Grid(spec, mode))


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


def mission_for(
    base: Mission, point: dict, md: Any, limits: Optional[Limits] = None, index: int = 0
) -> Mission:
    """The validated Mission of one point: the base with the point's values set."""
    m = base.copy()
    m.source = f"sweep point {index} ({point_label(point)})"
    for name, value in point.items():
        m.set(name, value, md)
    finish(m, md, limits)
    m.title = point_label(point)
    return m


def missions_for(
    base: Mission, points: Sequence[dict], md: Any, limits: Optional[Limits] = None
) -> list:
    """One validated Mission per point; the first bad name or value raises before anything
    runs."""
    return [mission_for(base, p, md, limits, i) for i, p in enumerate(points)]


_TIMES = ("stop_time", "output_interval")


def check_grid(base: Mission, grid: Grid, md: Any, limits: Optional[Limits] = None) -> int:
    """Check every value of every list as a point's mission would (the first bad name or value
    raises, naming it), and where stop_time or output_interval is swept, every combination of
    the two; returns the rows of all points' trajectories (for the bound on --trajectories)."""
    lim = limits or Limits()
    for name, values in zip(grid.names, grid.values):
        for value in values:
            m = base.copy()
            m.source = f"sweep {name} = {value!r}"
            m.set(name, value, md)
    if not any(n in _TIMES for n in grid.names):
        one = mission_for(base, grid.point(0), md, lim)
        return len(grid) * one.rows()
    rows = 0
    for i in range(len(grid)):  # the combinations: cheap, no mission is kept
        rows += mission_for(base, grid.point(i), md, lim, i).rows()
    return rows


def mission_doc(base: Mission) -> dict:
    """What a mission flies, as a digest reads it."""
    return {
        "parameters": base.parameters,
        "schedule": base.schedule,
        "constants": base.constants,
        "stop_time": base.stop_time,
        "output_interval": base.output_interval,
    }


def digest(base: Mission, grid: Grid) -> str:
    """SHA-256 of the mission and the grid, as a resumed table's header must carry it."""
    doc = {
        **mission_doc(base),
        "mode": grid.mode,
        "grid": [[n, [repr(v) for v in vals]] for n, vals in zip(grid.names, grid.values)],
    }
    text = json.dumps(doc, sort_keys=True, default=repr)
    return hashlib.sha256(text.encode()).hexdigest()
