"""What the tests of the `tav` tools share: the command run as a user runs it (a child process)
and in-process (tavtools.cli.main, for capsys and speed), the test programs of tests/programs/
run in a child process, a reader of the tables the commands write that owes nothing to
tavtools.tables, the tolerances, and crafted archives with a user's folder to check them in.
"""

from __future__ import annotations

import csv
import hashlib
import json
import os
import stat
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

from tavtools.cli import main

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"
PROGRAMS = Path(__file__).resolve().parent / "programs"
BIN = Path(sys.executable).parent
TAV = str(BIN / "tav")

#: the FMU's default upsilon_o (fmu_src/interface.py), the v_o of the closed forms
V_O = 19.4
#: TAV integrates with DOP853 at rtol 1e-12: 1e-8 relative against the closed forms leaves four
#: orders of magnitude for the error accumulated over a few hundred steps, while a step of the
#: inputs held wrongly or a step missed is off by more than 1e-4
CLOSED_FORM_REL = 1e-8
PNG = b"\x89PNG\r\n\x1a\n"


# -- the tav command ----------------------------------------------------------------------------


def tav(*args, cwd, timeout=300, tmpdir=None) -> subprocess.CompletedProcess:
    """`tav ARGS` in a child process, as a user runs it; TMPDIR set to tmpdir if given."""
    env = dict(os.environ)
    if tmpdir is not None:
        env["TMPDIR"] = str(tmpdir)
    return subprocess.run(
        [TAV, *map(str, args)], capture_output=True, text=True, cwd=cwd, timeout=timeout, env=env
    )


def tav_main(*args) -> int:
    """`tav ARGS` in this process (tavtools.cli.main): its exit code; the output goes to
    pytest's capsys."""
    return main([str(a) for a in args])


def ok(proc: subprocess.CompletedProcess) -> subprocess.CompletedProcess:
    assert proc.returncode == 0, f"rc = {proc.returncode}\n{proc.stdout}\n{proc.stderr}"
    return proc


def one_line_error(result, *words, prefix="tav ") -> str:
    """result (a finished child process, or the stderr of an in-process run) failed with
    exactly one line on stderr, starting with prefix, saying error and naming every word; no
    traceback. Returns the line."""
    if isinstance(result, subprocess.CompletedProcess):
        assert result.returncode != 0, result.stdout + result.stderr
        assert "Traceback" not in result.stderr + result.stdout
        err = result.stderr
    else:
        err = result
    lines = [x for x in err.splitlines() if x.strip()]
    assert len(lines) == 1, err
    assert lines[0].startswith(prefix) and "error" in lines[0], lines[0]
    for w in words:
        assert w in lines[0], (w, lines[0])
    return lines[0]


def run_program(name: str, *args, cwd, timeout=300) -> dict:
    """Run tests/programs/NAME.py ARGS in a child process (an FMU's Python must not meet this
    process's tavmodel, and a crash must not end the session); returns the JSON of its last
    `RESULT ` line."""
    proc = subprocess.run(
        [sys.executable, str(PROGRAMS / f"{name}.py"), *map(str, args)],
        capture_output=True,
        text=True,
        timeout=timeout,
        cwd=cwd,
        env=dict(os.environ, PYTHONPATH=str(PROGRAMS.parent)),  # the harnesses by name
    )
    assert proc.returncode == 0, (
        f"{name}: rc = {proc.returncode}\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}"
    )
    line = [x for x in proc.stdout.splitlines() if x.startswith("RESULT ")][-1]
    return json.loads(line[len("RESULT ") :])


def write_mission(folder: Path, text: str, name: str = "mission.toml") -> Path:
    path = Path(folder) / name
    path.write_text(text)
    return path


# -- tables -------------------------------------------------------------------------------------


def read_csv(path) -> dict:
    """{column: numpy array} of a table the commands wrote: the comment lines (#) skipped, a
    column of numbers as floats, any other as strings."""
    with open(path, newline="") as f:
        rows = list(csv.reader(line for line in f if not line.startswith("#")))
    out = {}
    for i, name in enumerate(rows[0]):
        col = [r[i] for r in rows[1:]]
        try:
            out[name] = np.array([float(x) for x in col])
        except ValueError:
            out[name] = np.array(col)
    return out


def comments(path) -> dict:
    """{"status": ..., "units": {column: unit}} from the comment lines of a table."""
    out = {"status": None, "units": {}}
    with open(path) as f:
        for line in f:
            if not line.startswith("#"):
                break
            key, _, text = line[1:].strip().partition(": ")
            if key == "status":
                out["status"] = text
            elif key == "units":
                out["units"] = dict(item[:-1].rsplit(" [", 1) for item in text.split(", "))
    return out


def assert_rel(actual, expected, rel, what):
    """Every value within rel (relative) of the expected one, or one line saying where not."""
    actual, expected = np.asarray(actual, dtype=float), np.asarray(expected, dtype=float)
    err = np.abs(actual - expected)
    bad = ~(err <= rel * np.abs(expected))
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise AssertionError(
            f"{what}: {int(bad.sum())} of {bad.size} values off by more than "
            f"{rel:g} relative; first at index {i}: {actual.flat[i]!r} vs "
            f"{expected.flat[i]!r}; worst {np.nanmax(err / np.abs(expected)):.3g}"
        )


def max_rel(actual, expected) -> float:
    return float(np.max(np.abs(np.asarray(actual) - expected) / np.abs(expected)))


# -- crafted archives and the user's folder -----------------------------------------------------


def user_tree(tmp_path: Path) -> tuple:
    """A user's folder: work/ (the command's cwd), x.txt beside it and in it (where ../x.txt of
    an archive extracted in work/out would land), tmp/ as TMPDIR. Returns (work, tmp)."""
    work, tmp = tmp_path / "work", tmp_path / "tmp"
    work.mkdir()
    tmp.mkdir()
    (tmp_path / "x.txt").write_text("the user's file\n")
    (work / "x.txt").write_text("another of the user's files\n")
    return work, tmp


def snapshot(root) -> dict:
    """{relative path: (kind, sha256 or target, mode, mtime_ns)} of everything below root (a
    folder's mtime is left out: temporary files created and removed in it change it)."""
    out = {}
    for dirpath, dirnames, filenames in os.walk(root, followlinks=False):
        for name in dirnames + filenames:
            p = Path(dirpath) / name
            st = p.lstat()
            if stat.S_ISLNK(st.st_mode):
                what = ("link", os.readlink(p))
            elif stat.S_ISDIR(st.st_mode):
                what = ("dir", None)
            else:
                what = ("file", hashlib.sha256(p.read_bytes()).hexdigest())
            mtime = None if what[0] == "dir" else st.st_mtime_ns
            out[str(p.relative_to(root))] = (*what, st.st_mode, mtime)
    return out


class _nothing:
    def __enter__(self):
        return self

    def __exit__(self, *a):
        return False


def add_entry(src, dest, name, data=b"pwned\n", mode=None, compress=zipfile.ZIP_DEFLATED):
    """Copy the zip src to dest with one more entry (name as given, unnormalised)."""
    with zipfile.ZipFile(src) as z, zipfile.ZipFile(dest, "w", compress) as out:
        for info in z.infolist():
            out.writestr(info, z.read(info))
        info = zipfile.ZipInfo(name)
        info.compress_type = compress
        if mode is not None:
            info.create_system = 3
            info.external_attr = mode << 16
        with pytest.warns(UserWarning) if name in z.namelist() else _nothing():
            out.writestr(info, data)
    return dest


#: crafted entries: (name, add_entry arguments, what the refusal says)
EVIL = [
    ("../../x.txt", {}, "climbs"),
    ("resources/../../x.txt", {}, "climbs"),
    ("/tmp/tav_absolute_x.txt", {}, "absolute"),
    ("..\\..\\x.txt", {}, "climbs"),
    ("\\x.txt", {}, "absolute"),
    ("C:/x.txt", {}, "drive"),
    ("resources/link", {"data": b"../../x.txt", "mode": 0o120777}, "symbolic link"),
    ("SystemStructure.ssd", {"data": b"<x/>"}, "appears twice"),
    ("resources/./TAV.ssv", {"data": b"<x/>"}, "appears twice"),
    ("SystemStructure.ssd/inner", {}, "lies below the file"),
    ("resources/fifo", {"mode": 0o010644}, "not a regular file"),
    ("resources/bomb.bin", {"data": bytes(3 << 20)}, "compressed"),
]
