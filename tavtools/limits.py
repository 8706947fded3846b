"""The bounds every `tav` command checks before it starts work (docs/untrusted-input.md).

Each command computes its size first (rows, steps, points, grid cells, workers, title length,
archive contents) and refuses what exceeds a bound with one line naming the bound and the flag
that raises it: `--limit NAME=VALUE` (repeatable, on every command that has the bound; the
flag is tavtools.cli's).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from typing import Any, Optional, Sequence


class LimitError(ValueError):
    """Work beyond a documented bound: one line naming the bound and how to raise it."""


@dataclass(frozen=True)
class Limit:
    name: str
    default: float
    what: str  # what is counted, for the message and the docs


def _cpu_bound():
    return max(2, os.cpu_count() or 1)


#: name -> Limit. The defaults keep one run within ~1 GB of memory and minutes of work here.
LIMITS = {
    lim.name: lim
    for lim in (
        Limit(
            "rows",
            500_000,
            "rows of a simulation table (stop_time / output_interval + 1, or "
            "the sum over a sweep's points for --trajectories)",
        ),
        Limit("steps", 100_000, "communication steps of an SSP run ((stop - start) / step size)"),
        Limit("points", 10_000_000, "points of a sweep"),
        Limit("cells", 2_000_000, "grid cells of a map (planets x Lambda x eta x upsilon_0)"),
        Limit("workers", _cpu_bound(), "local Dask worker processes (--workers)"),
        Limit("title", 1_000, "characters of a title (mission title or --title)"),
        Limit("input_mb", 64, "MiB of a mission file or a table read by tav plot"),
        Limit("unpacked_mb", 512, "MiB an archive (FMU or SSP package) unpacks to, in total"),
        Limit("entries", 10_000, "entries of an archive"),
        Limit("ratio", 200, "uncompressed / compressed size of an archive entry above 1 MiB"),
    )
}


class Limits:
    """The bounds in force for one command: the defaults, raised (or lowered) by --limit."""

    def __init__(self, overrides: Optional[dict] = None) -> None:
        self.values = {name: lim.default for name, lim in LIMITS.items()}
        self.values.update(overrides or {})

    def __getitem__(self, name: str) -> float:
        return self.values[name]

    def check(self, name: str, size: float, what: Optional[str] = None) -> float:
        """Raise LimitError when size exceeds the bound `name`; returns size."""
        bound = self.values[name]
        if not size <= bound:  # also catches NaN
            shown = f"{size:.4g}" if isinstance(size, float) or abs(size) >= 1e10 else str(size)
            raise LimitError(
                f"{what or LIMITS[name].what} = {shown} exceeds the limit "
                f"{name} = {show(bound)} (raise it with --limit {name}=N)"
            )
        return size


def show(x):
    return str(int(x)) if float(x).is_integer() else f"{x:g}"


def parse(items: Optional[Sequence[str]]) -> Limits:
    """Limits from --limit NAME=VALUE arguments."""
    overrides = {}
    for item in items or ():
        name, sep, value = item.partition("=")
        name = name.strip()
        if not sep or name not in LIMITS:
            raise LimitError(
                f"--limit {item!r}: expected NAME=VALUE with NAME one of {', '.join(LIMITS)}"
            )
        try:
            x = float(value)
        except ValueError:
            raise LimitError(f"--limit {item!r}: {value!r} is not a number") from None
        if not (x >= 1 and math.isfinite(x)):
            raise LimitError(f"--limit {item!r}: the value must be a finite number >= 1")
        overrides[name] = int(x) if x == int(x) else x
    return Limits(overrides)


def of(args: Any) -> Limits:
    """The Limits of a parsed command line (defaults when it has no --limit; tavtools.cli adds
    the flag)."""
    return parse(getattr(args, "limit", None))
