"""Resuming a sweep: the points a partial summary table holds, checked against the sweep.

A summary table names its sweep in a header line, `# sweep: sha256=<digest of the mission and
the grid> points=<n>` (tavtools.sweep.grid.digest). `tav sweep ... --resume FILE` reads FILE as
untrusted input (bounded, parsed as CSV), refuses it when the line is missing or names another
sweep, and keeps the rows of the points that finished (every status but "interrupted", a
refusal included: the FMU would refuse again); the sweep then flies the others only.
"""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Optional, Sequence

from ..limits import Limits
from ..tables import TableError
from .summary import INTERRUPTED

HEADER = "sweep: sha256={digest} points={n}"


def header(digest: str, n: int) -> str:
    return HEADER.format(digest=digest, n=n)


def finished_rows(
    path: Path, digest: str, n: int, names: Sequence[str], limits: Optional[Limits] = None
) -> dict:
    """{point: its row's fields} of the finished points of a partial summary table."""
    limits = limits or Limits()
    path = Path(path)
    what = f"--resume {path}"
    if not path.is_file():
        raise FileNotFoundError(f"{what}: no such table")
    limits.check("input_mb", path.stat().st_size / (1 << 20), f"{what}: size in MiB")
    want = "# " + header(digest, n)
    comments, body = [], []
    try:
        with path.open(newline="", encoding="utf-8") as f:
            for line in f:
                if line.startswith("#") and not body:
                    comments.append(line.rstrip("\r\n"))
                else:
                    body.append(line)
            rows = list(csv.reader(body))
    except UnicodeDecodeError as e:
        raise TableError(f"{what}: not a UTF-8 text table ({e.reason} at byte {e.start})") from None
    except csv.Error as e:
        raise TableError(f"{what}: not a CSV table ({e})") from None
    sweeps = [c for c in comments if c.startswith("# sweep: ")]
    if not sweeps:
        raise TableError(f"{what}: not a tav sweep summary (no '# sweep:' line in its header)")
    if sweeps[0] != want:
        raise TableError(
            f"{what} is the table of another sweep ({sweeps[0][2:]}; this mission and grid: "
            f"{want[2:]})"
        )
    if not rows or list(rows[0]) != list(names):
        raise TableError(f"{what}: its columns are not this sweep's ({', '.join(names[:4])}, ...)")
    limits.check("points", len(rows) - 1, f"{what}: rows")
    status, out = list(names).index("status"), {}
    for line, r in enumerate(rows[1:], start=len(comments) + 2):
        if len(r) != len(names):
            raise TableError(f"{what} line {line} has {len(r)} fields, the header {len(names)}")
        try:
            i = int(r[0])
        except ValueError:
            raise TableError(f"{what} line {line}: point {r[0]!r} is not an integer") from None
        if not 0 <= i < n or i in out:
            raise TableError(f"{what} line {line}: point {i} is not a new point of [0, {n})")
        if r[status] != INTERRUPTED:
            out[i] = r
    return out
