"""The files the `tav` commands write and read: every CSV and Parquet table with its units, the
output paths of figures too, and the checks that keep the user's files safe.

Every CSV starts with comment lines (`#`) before the header: what wrote it, whether it is
complete or partial (an interrupted run), and the unit of every column in order:

    # tav simulate: examples/earth_boost_glide.toml through build/TAV.fmu
    # status: complete
    # units: time [s], tau [1], upsilon [1], theta [rad], ..., D [m]
    time,tau,upsilon,theta,...

Units are the FMU's (SI: m, s, rad, m/s, Pa; `1` non-dimensional) in every table of every
command; figures may show km or deg and say so in their labels. Floats are written with repr
(they read back bit for bit). pandas reads the tables with `comment="#"`. A map's table may be
Parquet instead (`write` with a .parquet name, needs pyarrow): the units go into the schema's
metadata (`unit:COLUMN`).

Outputs are planned before any work (`plan`: suffix, not an input, not twice, folder
writable) and written to a temporary name in the same folder, renamed at the end (`atomic`): a
failure or an interruption never leaves a half file, and an existing file is replaced only by a
complete one.
"""

from __future__ import annotations

import contextlib
import csv
import os
import shutil
import tempfile
from pathlib import Path
from typing import Any, Callable, Iterator, Optional, Sequence, Union

import numpy as np

from . import interrupt
from .limits import Limits

PathLike = Union[str, Path]
#: suffixes of the outputs: CSV tables, tables that may be Parquet too (tav map), figures
TABLE = (".csv",)
TABLE_OR_PARQUET = (".csv", ".parquet")
FIGURE = (".png", ".pdf", ".svg")


class OutputError(ValueError):
    """An output path that cannot be written safely: one line naming the flag and the path."""


class TableError(ValueError):
    """A table that cannot be read: one line naming the file (and the line)."""


# --- output paths ---------------------------------------------------------------------------


def _same(a, b):
    try:
        if a.exists() and b.exists():
            return os.path.samefile(a, b)
    except OSError:
        pass
    return a.resolve() == b.resolve()


def _writable_folder(path):
    """The nearest existing ancestor folder of path, checked for writing; OutputError if not."""
    d = path.parent
    while not d.exists():
        if d.parent == d:
            break
        d = d.parent
    if not d.is_dir():
        raise OutputError(f"{d} is not a folder")
    if not os.access(d, os.W_OK | os.X_OK):
        raise OutputError(f"the folder {d} is not writable")
    return d


def plan(outputs: Sequence[tuple], inputs: Sequence[Optional[PathLike]] = ()) -> list:
    """Check the outputs before any work. outputs: [(flag, path, suffixes, format name)];
    inputs: paths read by the command. Returns the output paths (Path), in order."""
    out, seen = [], []
    inputs = [Path(p) for p in inputs if p is not None]
    for flag, path, suffixes, fmt in outputs:
        if path is None:
            out.append(None)
            continue
        path = Path(path)
        where = f"{flag} {str(path)!r}" if flag else str(path)
        if path.is_dir():
            raise OutputError(f"{where} is a folder, not a file name")
        if suffixes and path.suffix.lower() not in suffixes:
            raise OutputError(
                f"{where}: {fmt} is written there; give a name ending in {' or '.join(suffixes)}"
            )
        for p in inputs:
            if _same(path, p):
                raise OutputError(
                    f"{where} is an input of this command ({p}); refusing to overwrite it"
                )
        for other_flag, q in seen:
            if _same(path, q):
                raise OutputError(f"{where} is also the output of {other_flag}")
        try:
            _writable_folder(path)
        except OutputError as e:
            raise OutputError(f"{where}: {e}") from None
        seen.append((flag or "another output", path))
        out.append(path)
    return out


def plan_folder(flag: str, folder: PathLike) -> Path:
    """An output folder: an existing folder or one that can be created, writable."""
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise OutputError(f"{flag} {str(folder)!r} is not a folder")
    try:
        _writable_folder(folder / "x")
    except OutputError as e:
        raise OutputError(f"{flag} {str(folder)!r}: {e}") from None
    return folder


def _file_mode():
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


@contextlib.contextmanager
def atomic(path: PathLike) -> Iterator[Path]:
    """Yield a new temporary file (tempfile.mkstemp) in path's folder, ending in path's suffix;
    renamed to path on success (with the mode a new file gets), removed on any failure or
    interruption. Every file the tav commands write goes through here."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with interrupt.shielded():  # created and known, or not created
        fd, name = tempfile.mkstemp(
            prefix=f".{path.name}.", suffix=f".tmp{path.suffix}", dir=path.parent
        )
        os.close(fd)
    tmp = Path(name)
    try:
        yield tmp
        with interrupt.shielded():  # the rename is never cut short by a signal
            os.chmod(tmp, _file_mode())
            os.replace(tmp, path)
    finally:
        with interrupt.deferred(), contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)


# --- CSV ---------------------------------------------------------------------------------------


def _formatter(c):
    if c.dtype.kind == "f":
        return lambda x: repr(float(x))
    if c.dtype.kind in "iub":
        return lambda x: str(int(x))
    return str


def columns(data: Any) -> dict:
    """A dict of numpy columns from a structured array (fmpy's result) or a dict."""
    if isinstance(data, np.ndarray) and data.dtype.names:
        return {n: np.asarray(data[n]) for n in data.dtype.names}
    return {k: np.asarray(v) for k, v in data.items()}


def header_lines(
    notes: Sequence[str] = (),
    status: str = "complete",
    units: Optional[dict] = None,
    names: Sequence[str] = (),
) -> list:
    lines = [f"# {n}" for n in notes]
    lines.append(f"# status: {status}")
    if units is not None:
        lines.append("# units: " + ", ".join(f"{n} [{units.get(n) or '-'}]" for n in names))
    return lines


def write(
    data: Any,
    path: PathLike,
    units: Optional[dict] = None,
    notes: Sequence[str] = (),
    status: str = "complete",
    progress: Optional[Callable[[int], Any]] = None,
) -> Path:
    """Write a table by its suffix: .csv (write_csv) or .parquet (pyarrow, not a dependency:
    the units in the schema's metadata; notes and status are the CSV's alone)."""
    path = Path(path)
    if path.suffix == ".parquet":
        try:
            import pyarrow as pa
            import pyarrow.parquet as pq
        except ImportError:
            raise ValueError(
                f"{path}: Parquet needs pyarrow, which is not installed; write .csv instead"
            ) from None
        cols = columns(data)
        t = pa.table(cols)
        t = t.replace_schema_metadata(
            {f"unit:{k}": v for k, v in (units or {}).items() if k in cols}
        )
        with atomic(path) as tmp:
            pq.write_table(t, tmp)
        return path
    if path.suffix != ".csv":
        raise ValueError(f"{path}: the table's suffix must be .csv or .parquet")
    return write_csv(data, path, units=units, notes=notes, status=status, progress=progress)


def write_csv(
    data: Any,
    path: PathLike,
    units: Optional[dict] = None,
    notes: Sequence[str] = (),
    status: str = "complete",
    progress: Optional[Callable[[int], Any]] = None,
) -> Path:
    """Write a CSV (atomically): a structured array or a dict of equal-length columns, with the
    comment lines above. units: {column: unit} (a column without one is marked '-'). progress:
    progress(rows) makes a bar for a table of more than 100 000 rows (tavtools.progress)."""
    cols = columns(data)
    names = list(cols)
    cols = [cols[n] for n in names]
    n = len(cols[0]) if cols else 0
    for name, c in zip(names, cols):
        if len(c) != n:
            raise ValueError(f"column {name!r} has {len(c)} rows, not {n}")
    fmt = [_formatter(c) for c in cols]
    bar = progress(n) if progress is not None and n > 100_000 else None
    with atomic(path) as tmp:
        with open(tmp, "w", newline="") as f:
            for line in header_lines(notes, status, units, names):
                f.write(line + "\n")
            w = csv.writer(f)
            w.writerow(names)
            for i in range(n):
                w.writerow([f_(c[i]) for f_, c in zip(fmt, cols)])
                if bar is not None and i % 10_000 == 9_999:
                    bar.update(10_000)
    if bar is not None:
        bar.close()
    return Path(path)


class CsvStream:
    """Rows appended in pieces (a sweep's trajectories), written to a temporary file that
    `finish` renames; `discard` removes it."""

    def __init__(self, path: PathLike) -> None:
        self.path = Path(path)
        self._ctx = atomic(self.path)
        self.tmp = self._ctx.__enter__()
        self._f = open(self.tmp, "w", newline="")
        self._w = csv.writer(self._f)
        self.names = None
        self.rows = 0

    def append(self, data: Any) -> None:
        data = columns(data)
        names = list(data)
        if self.names is None:
            self.names = names
        elif names != self.names:
            raise ValueError(f"columns {names} differ from the table's {self.names}")
        cols = [data[k] for k in names]
        fmt = [_formatter(c) for c in cols]
        n = len(cols[0]) if cols else 0
        self._w.writerows([f_(c[i]) for f_, c in zip(fmt, cols)] for i in range(n))
        self.rows += n

    def append_fields(self, names: Sequence[str], rows: Sequence[Sequence[str]]) -> None:
        """Rows already formatted as CSV fields (a sweep's summary rows, tavtools.sweep)."""
        if self.names is None:
            self.names = list(names)
        elif list(names) != self.names:
            raise ValueError(f"columns {list(names)} differ from the table's {self.names}")
        self._w.writerows(rows)
        self.rows += len(rows)

    def finish(
        self, units: Optional[dict] = None, notes: Sequence[str] = (), status: str = "complete"
    ) -> Path:
        """Write the header (comments first), then the rows streamed so far, and rename."""
        self._f.close()
        try:
            with atomic(self.path) as final:
                with open(final, "w", newline="") as out, open(self.tmp, newline="") as body:
                    for line in header_lines(notes, status, units, self.names or []):
                        out.write(line + "\n")
                    csv.writer(out).writerow(self.names or [])
                    shutil.copyfileobj(body, out, 1 << 20)
        finally:
            self.discard()
        return self.path

    def discard(self) -> None:
        with contextlib.suppress(Exception):
            self._f.close()
        with contextlib.suppress(Exception):
            self._ctx.__exit__(RuntimeError, RuntimeError("discarded"), None)


def read_table(path: PathLike, limits: Optional[Limits] = None) -> dict:
    """A CSV written by write_csv (or any plain CSV) as a dict of numpy columns (float where
    every value parses as a number, else str). Comment lines before the header are skipped."""
    limits = limits or Limits()
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"table {str(path)!r} not found")
    if path.is_dir():
        raise TableError(f"{path} is a folder, not a table")
    limits.check("input_mb", path.stat().st_size / (1 << 20), f"{path}: size in MiB")
    try:
        with path.open(newline="", encoding="utf-8") as f:
            lines = (line for line in f if not line.startswith("#"))
            rows = list(csv.reader(lines))
    except UnicodeDecodeError as e:
        raise TableError(f"{path}: not a UTF-8 text table ({e.reason} at byte {e.start})") from None
    except csv.Error as e:
        raise TableError(f"{path}: not a CSV table ({e})") from None
    if not rows:
        raise TableError(f"{path} is empty: a table needs a header line and rows")
    head, body = rows[0], rows[1:]
    limits.check("rows", len(body), f"{path}: rows")
    skipped = _comment_lines(path)
    for i, r in enumerate(body, start=2 + skipped):
        if len(r) != len(head):
            raise TableError(f"{path} line {i} has {len(r)} fields, the header {len(head)}")
    out = {}
    for j, name in enumerate(head):
        col = [r[j] for r in body]
        try:
            out[name] = np.array([float(x) for x in col], dtype=float)
        except ValueError:
            out[name] = np.array(col, dtype=str)
    return out


def _comment_lines(path):
    n = 0
    with open(path, encoding="utf-8", errors="replace") as f:
        for line in f:
            if not line.startswith("#"):
                break
            n += 1
    return n
