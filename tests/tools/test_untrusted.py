"""The `tav` commands against untrusted files and runaway work, run as a user runs them (the
`tav` executable in a child process, in a temporary tree):

  * crafted archives (made here): an SSP package or an FMU with an entry that climbs, is
    absolute, names a drive, climbs with backslashes, is a symlink, appears twice, or unpacks
    beyond a bound, is refused with one line naming the archive and the entry, and the whole
    tree (an existing file where `../../x.txt` would land included) is byte for byte what it
    was; a valid run writes only into its output folder and leaves no temporary file;
  * each command's size is checked before it starts: one line naming the bound and the flag;
  * output paths: an input, a second output, a wrong suffix or a file as the folder are refused
    before any work, and an existing output is replaced only by a complete file;
  * every error names its file; an empty mission says what it needs;
  * every table states the unit of each column, in one convention (SI, as the FMU: D in m,
    theta in rad); the figures say what they show (km, deg): test_figures.py.
"""

from __future__ import annotations

import os
import re
import shutil
import struct
import threading
import time
import zipfile
from pathlib import Path

import numpy as np
import pytest

from tavtools.ssp.writer import EXPERIMENT
from tools_harness import (
    EVIL,
    ROOT,
    add_entry,
    comments,
    one_line_error,
    read_csv,
    snapshot,
    tav,
    user_tree,
)

MISSION = """
[mission]
title = "a glide"
planet = 0
dynamics = 1
stop_time = 2.0
output_interval = 0.25

[[schedule]]
t = 0
eta = 0.0
Lambda = 3.0
"""


@pytest.fixture(scope="module")
def fmus(tav_fmu, tmp_path_factory):
    """TAV.fmu and Propulsion.fmu (built by `tav ssp build`), and a valid package."""
    d = tmp_path_factory.mktemp("fmus")
    shutil.copyfile(tav_fmu, d / "TAV.fmu")
    p = tav(
        "ssp",
        "build",
        "--tav",
        d / "TAV.fmu",
        "--propulsion",
        d / "Propulsion.fmu",
        "-o",
        d / "BoostGlide.ssp",
        cwd=d,
    )
    assert p.returncode == 0, p.stderr
    return d


# -- 1. archives --------------------------------------------------------------------------------


@pytest.mark.parametrize("importer", ["libcosim", "fmpy"])
@pytest.mark.parametrize("name, how, why", EVIL, ids=[e[0] for e in EVIL])
def test_a_crafted_package_is_refused_and_nothing_changes(fmus, tmp_path, importer, name, how, why):
    work, tmp = user_tree(tmp_path)
    evil = add_entry(fmus / "BoostGlide.ssp", work / "evil.ssp", name, **how)
    before = snapshot(tmp_path)
    p = tav(
        "ssp",
        "run",
        "evil.ssp",
        "--importer",
        importer,
        "--output-dir",
        "out",
        cwd=work,
        tmpdir=tmp,
    )
    line = one_line_error(p, "evil.ssp", repr(name), why, "refused", prefix="tav ssp: error:")
    assert snapshot(tmp_path) == before, line
    assert not Path("/tmp/tav_absolute_x.txt").exists()
    assert evil.exists()


@pytest.mark.parametrize(
    "name, how, why", EVIL[:7] + EVIL[-1:], ids=[e[0] for e in EVIL[:7] + EVIL[-1:]]
)
def test_a_crafted_fmu_inside_a_package_is_refused(fmus, tmp_path, name, how, why):
    work, tmp = user_tree(tmp_path)
    bad_fmu = add_entry(fmus / "TAV.fmu", tmp_path / "bad.fmu", name, **how)
    with (
        zipfile.ZipFile(fmus / "BoostGlide.ssp") as z,
        zipfile.ZipFile(work / "evil.ssp", "w") as out,
    ):
        for info in z.infolist():
            data = bad_fmu.read_bytes() if info.filename == "resources/TAV.fmu" else z.read(info)
            out.writestr(info, data)
    bad_fmu.unlink()
    before = snapshot(tmp_path)
    p = tav("ssp", "run", "evil.ssp", "--output-dir", "out", cwd=work, tmpdir=tmp)
    one_line_error(p, "evil.ssp: resources/TAV.fmu", repr(name), why)
    assert snapshot(tmp_path) == before


@pytest.mark.parametrize(
    "name, how, why",
    [EVIL[0], EVIL[3], EVIL[6], EVIL[-1]],
    ids=["dotdot", "backslash", "symlink", "bomb"],
)
def test_a_crafted_fmu_is_refused_by_every_command(fmus, tmp_path, name, how, why):
    work, tmp = user_tree(tmp_path)
    add_entry(fmus / "TAV.fmu", work / "evil.fmu", name, **how)
    (work / "m.toml").write_text(MISSION)
    before = snapshot(tmp_path)
    for args in (
        ["simulate", "m.toml", "--fmu", "evil.fmu", "-o", "out/x.csv"],
        [
            "sweep",
            "m.toml",
            "--fmu",
            "evil.fmu",
            "--grid",
            "upsilon_0=5,6",
            "--serial",
            "-o",
            "out/s.csv",
        ],
        ["vh", "m.toml", "--fmu", "evil.fmu"],
        ["info", "evil.fmu"],
        ["run", "--fmu", "evil.fmu", "--output-dir", "out"],
        [
            "ssp",
            "build",
            "--tav",
            "evil.fmu",
            "--propulsion",
            fmus / "Propulsion.fmu",
            "-o",
            "out/p.ssp",
        ],
    ):
        p = tav(*args, cwd=work, tmpdir=tmp)
        one_line_error(p, "evil.fmu", repr(name), why)
        assert snapshot(tmp_path) == before, args


def test_archive_bounds_are_refused_with_the_flag_that_raises_them(fmus, tmp_path):
    work, tmp = user_tree(tmp_path)
    big = add_entry(
        fmus / "TAV.fmu",
        work / "big.fmu",
        "resources/noise.bin",
        data=os.urandom(3 << 20),
        compress=zipfile.ZIP_STORED,
    )
    dense = add_entry(
        fmus / "TAV.fmu", work / "dense.fmu", "resources/zeros.bin", data=bytes(3 << 20)
    )
    assert dense.stat().st_size < 2 << 20
    (work / "m.toml").write_text(MISSION)
    before = snapshot(tmp_path)
    # the FMU is read once, bounded: a file larger than the bound is refused before it is read
    p = tav("simulate", "m.toml", "--fmu", big, "--limit", "unpacked_mb=2", cwd=work, tmpdir=tmp)
    one_line_error(p, "big.fmu", "file size in MiB", "unpacked_mb = 2", "--limit unpacked_mb=N")
    # a small file that unpacks beyond the bound is refused from its central directory
    p = tav(
        "simulate",
        "m.toml",
        "--fmu",
        dense,
        "--limit",
        "unpacked_mb=2",
        "--limit",
        "ratio=1e9",
        cwd=work,
        tmpdir=tmp,
    )
    one_line_error(
        p, "dense.fmu", "unpacked size in MiB", "unpacked_mb = 2", "--limit unpacked_mb=N"
    )
    p = tav("simulate", "m.toml", "--fmu", big, "--limit", "entries=10", cwd=work, tmpdir=tmp)
    with zipfile.ZipFile(big) as z:
        entries = len(z.infolist())
    one_line_error(
        p,
        "big.fmu",
        f"number of entries = {entries} exceeds the limit entries = 10",
        "--limit entries=N",
    )
    p = tav(
        "simulate",
        "m.toml",
        "--fmu",
        fmus / "TAV.fmu",
        "--limit",
        "ratio=1e9",
        "-o",
        "out/ok.csv",
        cwd=work,
        tmpdir=tmp,
    )
    assert p.returncode == 0, p.stderr  # the bounds are what refused, not the archive
    assert snapshot(tmp_path).keys() - before.keys() == {"work/out", "work/out/ok.csv"}
    bomb = add_entry(
        fmus / "TAV.fmu", work / "bomb.fmu", "resources/zeros.bin", data=bytes(4 << 20)
    )
    p = tav("info", bomb, cwd=work, tmpdir=tmp)
    one_line_error(p, "bomb.fmu", "'resources/zeros.bin'", "ratio = 200", "--limit ratio=N")
    assert tav("info", bomb, "--limit", "ratio=10000", cwd=work).returncode == 0


#: entries that name, on Windows or macOS, another file or something else than a file
MERGED = [
    ("resources/tav.SSV", "appears twice (as 'resources/TAV.ssv'"),  # case folded
    ("resources/TAV.ssv:stream", "has a ':'"),
    ("resources/x.txt.", "ending in a dot or a space"),
    ("resources/x.txt ", "ending in a dot or a space"),
    ("resources/NUL", "reserved device name"),
    ("resources/com1.txt", "reserved device name"),
    ("resources/Con .txt", "reserved device name"),
]


def test_names_that_merge_on_windows_or_macos_are_refused(fmus, tmp_path):
    work, tmp = user_tree(tmp_path)
    ssp = fmus / "BoostGlide.ssp"
    for i, (name, _why) in enumerate(MERGED):
        add_entry(ssp, work / f"m{i}.ssp", name)
    # the same name twice, once precomposed (NFC) and once decomposed (NFD)
    add_entry(
        add_entry(ssp, work / "nfc.ssp.tmp", "resources/caf\u00e9.txt"),
        work / "nfd.ssp",
        "resources/cafe\u0301.txt",
    )
    os.unlink(work / "nfc.ssp.tmp")
    before = snapshot(tmp_path)
    for i, (name, why) in enumerate(MERGED):
        p = tav(
            "ssp",
            "run",
            f"m{i}.ssp",
            "--importer",
            "fmpy",
            "--output-dir",
            "out",
            cwd=work,
            tmpdir=tmp,
        )
        one_line_error(p, f"m{i}.ssp: entry {name!r}", why, "refused")
    p = tav("ssp", "run", "nfd.ssp", "--output-dir", "out", cwd=work, tmpdir=tmp)
    one_line_error(
        p, "nfd.ssp: entry 'resources/cafe\u0301.txt' appears twice (as 'resources/caf\u00e9.txt'"
    )
    assert snapshot(tmp_path) == before


def test_a_component_source_is_found_by_its_normal_form(fmus, tmp_path):
    """An SSD may name its FMU `resources/./TAV.fmu`, stored under that name: the package runs,
    as with the plain name."""
    work, tmp = user_tree(tmp_path)
    with (
        zipfile.ZipFile(fmus / "BoostGlide.ssp") as z,
        zipfile.ZipFile(work / "dot.ssp", "w", zipfile.ZIP_DEFLATED) as out,
    ):
        for info in z.infolist():
            data = z.read(info)
            if info.filename == "SystemStructure.ssd":
                assert data.count(b'source="resources/TAV.fmu"') == 1
                data = data.replace(b'source="resources/TAV.fmu"', b'source="resources/./TAV.fmu"')
            name = info.filename.replace("resources/TAV.fmu", "resources/./TAV.fmu")
            out.writestr(name, data)
    for importer in ("fmpy", "libcosim"):
        p = tav(
            "ssp",
            "run",
            "dot.ssp",
            "--importer",
            importer,
            "--output-dir",
            "out",
            "--stop-time",
            "1",
            cwd=work,
            tmpdir=tmp,
        )
        assert p.returncode == 0, p.stderr
        t = read_csv(work / "out" / f"dot_{importer}.csv")
        assert t["time"][-1] == 1.0 and len(t["time"]) == round(1.0 / EXPERIMENT["stepSize"])
    assert os.listdir(tmp) == []


def test_archive_sizes_are_bounded_before_zipfile_reads_the_archive(fmus, tmp_path):
    """The entry count of the end of central directory record, and the archive file's size,
    are checked before zipfile builds its structures or a command reads the FMU whole."""
    work, tmp = user_tree(tmp_path)
    blob = (fmus / "TAV.fmu").read_bytes()
    at = blob.rfind(b"PK\x05\x06")
    # a record that says 60000 entries (zipfile itself reads the directory by its size)
    lying = blob[: at + 8] + struct.pack("<2H", 60000, 60000) + blob[at + 12 :]
    (work / "lying.fmu").write_bytes(lying)
    # 3 MiB of other bytes before a valid FMU: zipfile reads it, and it unpacks to < 1 MiB
    (work / "padded.fmu").write_bytes(os.urandom(3 << 20) + blob)
    # one that says 1 entry: the directory's headers are counted as zipfile reads them
    (work / "low.fmu").write_bytes(blob[: at + 8] + struct.pack("<2H", 1, 1) + blob[at + 12 :])
    (work / "m.toml").write_text(MISSION)
    before = snapshot(tmp_path)
    p = tav("info", "lying.fmu", cwd=work, tmpdir=tmp)
    one_line_error(
        p,
        "FMU lying.fmu: number of entries = 60000 exceeds the limit entries = 10000",
        "--limit entries=N",
    )
    p = tav("info", "low.fmu", "--limit", "entries=10", cwd=work, tmpdir=tmp)
    one_line_error(p, "FMU low.fmu: number of entries = more than 10", "--limit entries=N")
    for args in (
        ["simulate", "m.toml", "--fmu"],
        ["sweep", "m.toml", "--serial", "--grid", "upsilon_0=2,3", "--fmu"],
        ["info"],
    ):
        p = tav(*args, "padded.fmu", "--limit", "unpacked_mb=2", cwd=work, tmpdir=tmp)
        one_line_error(p, "FMU padded.fmu: file size in MiB", "exceeds the limit unpacked_mb = 2")
    assert snapshot(tmp_path) == before
    p = tav("simulate", "m.toml", "--fmu", "padded.fmu", "-o", "out/ok.csv", cwd=work, tmpdir=tmp)
    assert p.returncode == 0, p.stderr  # within the default bound, the padded FMU is an FMU
    # a bound raised holds in the sweep's workers too, which extract the FMU again: an entry of
    # 4 MiB of zeros (compressed ~1000:1) passes with --limit ratio=10000 everywhere
    add_entry(fmus / "TAV.fmu", work / "zeros.fmu", "resources/zeros.bin", data=bytes(4 << 20))
    for args in (["--serial"], ["--workers", "1"]):
        p = tav(
            "sweep",
            "m.toml",
            "--fmu",
            "zeros.fmu",
            "--grid",
            "upsilon_0=2,3",
            *args,
            "--limit",
            "ratio=10000",
            "-o",
            "out/s.csv",
            cwd=work,
            tmpdir=tmp,
        )
        assert p.returncode == 0, p.stderr
        assert read_csv(work / "out" / "s.csv")["status"].tolist() == ["ok", "ok"]


def test_ssp_build_packs_the_bytes_it_checked(fmus, tmp_path):
    """Each FMU is read once: from a named pipe, which gives its bytes once, the package gets
    exactly those bytes (a second read of the path after the check would find nothing)."""
    work, tmp = user_tree(tmp_path)
    for name in ("TAV.fmu", "Propulsion.fmu"):
        os.mkfifo(work / name)
    blobs = {n: (fmus / n).read_bytes() for n in ("TAV.fmu", "Propulsion.fmu")}

    def feed(name):
        with open(work / name, "wb") as f:
            f.write(blobs[name])

    feeders = [threading.Thread(target=feed, args=(n,), daemon=True) for n in blobs]
    for t in feeders:
        t.start()
    p = tav(
        "ssp",
        "build",
        "--tav",
        "TAV.fmu",
        "--propulsion",
        "Propulsion.fmu",
        "-o",
        "p.ssp",
        cwd=work,
        tmpdir=tmp,
        timeout=60,
    )
    assert p.returncode == 0, p.stderr
    with zipfile.ZipFile(work / "p.ssp") as z:
        for name, data in blobs.items():
            assert z.read(f"resources/{name}") == data, name


def test_tav_info_parses_the_bytes_it_checked(fmus, tmp_path):
    """`tav info` reads an FMU once: from a named pipe, which gives its bytes once, it still
    prints the model and its platform (a second open of the path after the check would block
    on the pipe and find nothing)."""
    work, tmp = user_tree(tmp_path)
    os.mkfifo(work / "TAV.fmu")
    blob = (fmus / "TAV.fmu").read_bytes()

    def feed():
        with open(work / "TAV.fmu", "wb") as f:
            f.write(blob)

    threading.Thread(target=feed, daemon=True).start()
    p = tav("info", "TAV.fmu", cwd=work, tmpdir=tmp, timeout=60)
    assert p.returncode == 0, p.stderr
    assert re.search(r"Model Name\s+TAV\b", p.stdout), p.stdout
    assert re.search(r"Platforms\s+linux64", p.stdout), p.stdout


@pytest.mark.parametrize("importer", ["libcosim", "fmpy"])
def test_a_valid_run_writes_only_into_its_output_folder(fmus, tmp_path, importer):
    work, tmp = user_tree(tmp_path)
    shutil.copyfile(fmus / "BoostGlide.ssp", work / "BoostGlide.ssp")
    before = snapshot(tmp_path)
    p = tav(
        "ssp",
        "run",
        "BoostGlide.ssp",
        "--importer",
        importer,
        "--output-dir",
        "out",
        cwd=work,
        tmpdir=tmp,
    )
    assert p.returncode == 0, p.stderr
    after = snapshot(tmp_path)
    assert {k: v for k, v in after.items() if k in before} == before
    assert set(after) - set(before) == {
        "work/out",
        f"work/out/BoostGlide_{importer}.csv",
        f"work/out/BoostGlide_{importer}.png",
    }


def test_our_extraction_keeps_inside_and_refuses_what_check_refuses(tmp_path):
    from tavtools import archives

    good = tmp_path / "good.zip"
    with zipfile.ZipFile(good, "w") as z:
        z.writestr("a/b.txt", "b")
        z.writestr("a\\c.txt", "c")  # a backslash that does not climb is a plain name part
        z.writestr("./d.txt", "d")
    out = archives.extract(good, tmp_path / "x")
    assert sorted(str(p.relative_to(out)) for p in out.rglob("*") if p.is_file()) == [
        "a/b.txt",
        "a/c.txt",
        "d.txt",
    ]
    with pytest.raises(archives.ArchiveError, match="appears twice"):
        archives.extract(add_entry(good, tmp_path / "dup.zip", "a\\b.txt"), tmp_path / "y")
    assert not (tmp_path / "y").exists()  # refused before anything was written
    # an entry whose data is longer than its declared size is cut there and fails its CRC
    raw = bytearray(good.read_bytes())
    with zipfile.ZipFile(good) as z:
        info = z.getinfo("a/b.txt")
    raw[info.header_offset + 30 + len("a/b.txt")] ^= 0xFF  # corrupt the stored byte
    bad = tmp_path / "crc.zip"
    bad.write_bytes(bytes(raw))
    with pytest.raises(archives.ArchiveError, match="corrupt"):
        archives.extract(bad, tmp_path / "z")


# -- 2. bounded work, said before it starts -------------------------------------------------------


def test_runaway_simulations_are_refused_upfront(tav_fmu, tmp_path):
    work, tmp = user_tree(tmp_path)
    (work / "tiny.toml").write_text(
        MISSION.replace("output_interval = 0.25", "output_interval = 1e-300")
    )
    (work / "long.toml").write_text(MISSION.replace("stop_time = 2.0", "stop_time = 1e12"))
    # the count itself overflows a float: refused as inf rows, not a conversion error
    (work / "overflow.toml").write_text(
        MISSION.replace("stop_time = 2.0", "stop_time = 1e308").replace(
            "output_interval = 0.25", "output_interval = 1e-308"
        )
    )
    before = snapshot(tmp_path)
    for name, shown in (("tiny.toml", "2e+300"), ("long.toml", "4e+12"), ("overflow.toml", "inf")):
        start = time.perf_counter()
        p = tav("simulate", name, "--fmu", tav_fmu, "-o", "out.csv", cwd=work, tmpdir=tmp)
        one_line_error(p, name, f"= {shown} exceeds the limit rows = 500000", "--limit rows=N")
        assert time.perf_counter() - start < 20
    assert snapshot(tmp_path) == before
    # the bound can be moved: 9 rows pass a limit of 9 and fail one of 8
    p = tav(
        "simulate",
        "tiny.toml",
        "--fmu",
        tav_fmu,
        "--output-interval",
        "0.25",
        "--limit",
        "rows=8",
        "-o",
        "o.csv",
        cwd=work,
    )
    one_line_error(p, "rows of tiny.toml", "= 9 exceeds the limit rows = 8")
    p = tav(
        "simulate",
        "tiny.toml",
        "--fmu",
        tav_fmu,
        "--output-interval",
        "0.25",
        "--limit",
        "rows=9",
        "-o",
        "o.csv",
        cwd=work,
    )
    assert p.returncode == 0 and "(9 rows)" in p.stdout
    p = tav("simulate", "tiny.toml", "--limit", "rows", cwd=work)
    one_line_error(p, "--limit 'rows'", "NAME=VALUE")


def test_sweep_points_and_workers_are_bounded(tav_fmu, tmp_path):
    work, tmp = user_tree(tmp_path)
    (work / "m.toml").write_text(MISSION)
    values = ",".join(str(1 + i / 10_000) for i in range(10_000))
    before = snapshot(tmp_path)
    start = time.perf_counter()
    p = tav(
        "sweep",
        "m.toml",
        "--fmu",
        tav_fmu,
        "--grid",
        f"upsilon_0={values}",
        "--grid",
        f"Lambda={values}",
        cwd=work,
        tmpdir=tmp,
    )
    one_line_error(
        p,
        "points of the sweep = 100000000 exceeds the limit points = 10000000",
        "--limit points=N",
    )
    assert time.perf_counter() - start < 20  # refused before a point is made
    bound = max(2, os.cpu_count())
    for workers in ("0", "-3", "10000"):
        p = tav(
            "sweep",
            "m.toml",
            "--fmu",
            tav_fmu,
            "--grid",
            "upsilon_0=5,6",
            "--workers",
            workers,
            cwd=work,
            tmpdir=tmp,
        )
        one_line_error(p, f"--workers {workers} is outside [1, {bound}]", "--limit workers=N")
    assert snapshot(tmp_path) == before


def test_ssp_steps_and_map_cells_and_titles_are_bounded(fmus, tav_fmu, tmp_path):
    work, tmp = user_tree(tmp_path)
    before = snapshot(tmp_path)
    p = tav(
        "ssp",
        "run",
        fmus / "BoostGlide.ssp",
        "--step-size",
        "1e-9",
        "--output-dir",
        "out",
        cwd=work,
        tmpdir=tmp,
    )
    one_line_error(
        p, "communication steps", "1.6e+10 exceeds the limit steps = 100000", "--limit steps=N"
    )
    start = time.perf_counter()
    p = tav(
        "map",
        "--Lambda",
        "1:10:2000",
        "--eta",
        "0:1:2000",
        "--upsilon-0",
        "1:10:2000",
        cwd=work,
        tmpdir=tmp,
    )
    one_line_error(
        p,
        "grid cells (1 x 2000 x 2000 x 2000) = 8000000000 exceeds the limit cells = 2000000",
        "--limit cells=N",
    )
    # one axis of 10^11 values: refused from the counts, before an array is made (numpy would
    # refuse to allocate 745 GiB with a message that names no bound)
    p = tav("map", "--Lambda", "1:10:100000000000", cwd=work, tmpdir=tmp)
    one_line_error(
        p,
        "grid cells (1 x 100000000000 x 1 x 91) = 9.1e+12 exceeds the limit cells = 2000000",
        "--limit cells=N",
    )
    assert time.perf_counter() - start < 20
    (work / "t.toml").write_text(MISSION.replace('title = "a glide"', f'title = "{"x" * 5000}"'))
    p = tav("simulate", "t.toml", "--fmu", tav_fmu, "--plot", "t.png", cwd=work, tmpdir=tmp)
    one_line_error(
        p,
        "characters of the title in t.toml = 5000 exceeds the limit title = 1000",
        "--limit title=N",
    )
    p = tav("map", "--title", "y" * 1001, cwd=work, tmpdir=tmp)
    one_line_error(p, "characters of the --title = 1001")
    (work / "huge.toml").write_bytes(b"# " + b"z" * (2 << 20))
    p = tav("simulate", "huge.toml", "--fmu", tav_fmu, "--limit", "input_mb=1", cwd=work)
    one_line_error(p, "mission file huge.toml: size in MiB", "input_mb = 1")
    assert {k for k in snapshot(tmp_path)} - set(before) == {"work/t.toml", "work/huge.toml"}


def test_progress_shows_a_sane_rate_and_eta(tav_fmu, tmp_path):
    work, _ = user_tree(tmp_path)
    (work / "m.toml").write_text(
        MISSION.replace("output_interval = 0.25", "output_interval = 0.0005")
    )
    p = tav("simulate", "m.toml", "--fmu", tav_fmu, "--progress", "-o", "o.csv", cwd=work)
    assert p.returncode == 0, p.stderr
    bars = re.findall(
        r"(\d+)/(\d+) \[([0-9:]+)<([0-9:?]+), *([0-9.?]+)step/s\]", p.stderr.replace("\r", "\n")
    )
    assert bars, p.stderr
    for done, total, elapsed, remaining, rate in bars:
        assert int(total) == 4000 and int(done) <= 4000
        assert len(remaining) <= 8 and len(elapsed) <= 8  # mm:ss or h:mm:ss, not 300 digits
        assert rate == "?" or 10 < float(rate) < 1e7


# -- 4. the user's files ------------------------------------------------------------------------


def test_outputs_that_would_harm_the_users_files_are_refused_before_the_run(tav_fmu, tmp_path):
    work, tmp = user_tree(tmp_path)
    (work / "m.toml").write_text(MISSION)
    (work / "keep.csv").write_text("the user's table\n")
    shutil.copyfile(tav_fmu, work / "TAV.fmu")
    before = snapshot(tmp_path)
    cases = [
        (
            ["simulate", "m.toml", "--fmu", "TAV.fmu", "-o", "m.toml"],
            ("-o 'm.toml'", "a CSV table", ".csv"),
        ),
        (
            ["simulate", "m.toml", "--fmu", "TAV.fmu", "-o", "m.csv", "--plot", "m.csv"],
            ("--plot 'm.csv'", "a figure", ".png or .pdf or .svg"),
        ),
        (["simulate", "m.toml", "--fmu", "TAV.fmu", "-o", "x.png"], ("-o 'x.png'", ".csv")),
        (
            ["simulate", "m.toml", "--fmu", "TAV.fmu", "-o", "x.txt/y.csv"],
            ("x.txt is not a folder",),
        ),
        (["simulate", "m.toml", "--fmu", "TAV.fmu", "-o", "out"], ()),
        (
            [
                "sweep",
                "m.toml",
                "--fmu",
                "TAV.fmu",
                "--grid",
                "upsilon_0=5,6",
                "-o",
                "s.csv",
                "--trajectories",
                "s.csv",
            ],
            ("--trajectories 's.csv' is also the output of -o",),
        ),
        (
            ["ssp", "build", "--tav", "TAV.fmu", "--propulsion", "TAV.fmu", "-o", "TAV.fmu"],
            ("--output 'TAV.fmu'", ".ssp"),
        ),
        (
            ["ssp", "build", "--tav", "TAV.fmu", "-o", "p.fmu.ssp", "--propulsion", "p.fmu.ssp"],
            ("is an input of this command",),
        ),
        (["plot", "keep.csv", "-o", "keep.csv"], ("-o 'keep.csv'", ".png")),
        (["map", "-o", "keep.txt"], ("-o 'keep.txt'", ".csv or .parquet")),
        (["build", "-o", "TAV.zip"], ("--output 'TAV.zip'", ".fmu")),
    ]
    (work / "x.txt").write_text("a file, not a folder\n")
    (work / "out").mkdir()
    before = snapshot(tmp_path)
    for args, words in cases:
        if args[-1] == "out":
            words = ("-o 'out' is a folder",)
        start = time.perf_counter()
        p = tav(*args, cwd=work, tmpdir=tmp)
        one_line_error(p, *words)
        assert time.perf_counter() - start < 30, args
        assert snapshot(tmp_path) == before, args
    p = tav("simulate", "m.toml", "--fmu", "TAV.fmu", "-o", "m.toml.csv", cwd=work)
    assert p.returncode == 0  # a name beside the input is fine


def test_an_existing_output_is_replaced_only_by_a_complete_file(tav_fmu, tmp_path):
    work, tmp = user_tree(tmp_path)
    (work / "bad.toml").write_text("[mission]\nplanet = 'Earth'\n[parameters]\nV_0 = 9000.0\n")
    (work / "out.csv").write_text("the previous run\n")
    before = snapshot(tmp_path)
    p = tav("simulate", "bad.toml", "--fmu", tav_fmu, "-o", "out.csv", cwd=work, tmpdir=tmp)
    one_line_error(p, "V_0 = 9000.0")
    assert snapshot(tmp_path) == before
    (work / "good.toml").write_text(MISSION)
    p = tav("simulate", "good.toml", "--fmu", tav_fmu, "-o", "out.csv", cwd=work, tmpdir=tmp)
    assert p.returncode == 0
    assert comments(work / "out.csv")["status"] == "complete"
    assert sorted(os.listdir(work)) == ["bad.toml", "good.toml", "out.csv", "x.txt"]
    assert os.listdir(tmp) == []


# -- 5. every error names its file ----------------------------------------------------------------


def test_every_error_names_its_file(tav_fmu, tmp_path):
    work, tmp = user_tree(tmp_path)
    (work / "bin.toml").write_bytes(b"[mission]\nstop_time = 1\n\xff\xfe\x00garbage")
    (work / "empty.toml").write_text("# nothing but a comment\n")
    (work / "head.toml").write_text("# the table, none of its keys\n[mission]\n")
    (work / "dir.toml").mkdir()
    (work / "text.fmu").write_text("not a zip\n")
    with zipfile.ZipFile(work / "nomd.fmu", "w") as z:
        z.writestr("resources/x.txt", "x")
    with zipfile.ZipFile(work / "badmd.fmu", "w") as z:
        z.writestr("modelDescription.xml", "<fmiModelDescription fmiVersion='2.0' <")
    (work / "m.toml").write_text(MISSION)
    (work / "bin.csv").write_bytes(b"time,x\n\xff\xfe,1\n")
    (work / "ragged.csv").write_text("# status: complete\ntime,x\n1,2\n3\n")
    cases = [
        (["simulate", "bin.toml", "--fmu", tav_fmu], ("bin.toml line 3", "not a UTF-8")),
        (
            ["simulate", "empty.toml", "--fmu", tav_fmu],
            ("empty.toml is empty", "[mission]", "[parameters]", "[[schedule]]"),
        ),
        (
            ["simulate", "head.toml", "--fmu", tav_fmu],
            ("[mission] in head.toml is empty", "planet, dynamics, stop_time, output_interval"),
        ),
        (
            ["sweep", "head.toml", "--fmu", tav_fmu, "--grid", "upsilon_0=2,3"],
            ("[mission] in head.toml is empty",),
        ),
        (["simulate", "dir.toml", "--fmu", tav_fmu], ("dir.toml", "is a folder")),
        (["simulate", "m.toml", "--fmu", "text.fmu"], ("FMU text.fmu", "not a zip archive")),
        (["simulate", "m.toml", "--fmu", "nomd.fmu"], ("FMU nomd.fmu", "no modelDescription")),
        (
            ["simulate", "m.toml", "--fmu", "badmd.fmu"],
            ("FMU badmd.fmu", "modelDescription.xml is not valid", "line 1"),
        ),
        (["info", "badmd.fmu"], ("FMU badmd.fmu", "modelDescription.xml")),
        (
            ["ssp", "build", "--tav", "text.fmu", "--propulsion", "text.fmu"],
            ("FMU text.fmu", "not a zip archive"),
        ),
        (["plot", "bin.csv"], ("bin.csv", "not a UTF-8")),
        (["plot", "ragged.csv"], ("ragged.csv line 4 has 1 fields",)),
        (["ssp", "run", "dir.toml"], ("dir.toml", "is a folder")),
    ]
    for args, words in cases:
        one_line_error(tav(*args, cwd=work, tmpdir=tmp), *words)
    assert os.listdir(tmp) == []


# -- 6. tables and figures a reader trusts ------------------------------------------------------


def test_every_table_states_its_units_in_one_convention(tav_fmu, fmus, tmp_path):
    work, _ = user_tree(tmp_path)
    shutil.copyfile(ROOT / "examples" / "earth_boost_glide.toml", work / "e.toml")
    out = {}
    for _name, args in (
        ("simulate", ["simulate", "e.toml", "--fmu", tav_fmu, "-o", "sim.csv"]),
        (
            "sweep",
            [
                "sweep",
                "e.toml",
                "--fmu",
                tav_fmu,
                "--grid",
                "V_0=2000,2500",
                "--serial",
                "-o",
                "sweep.csv",
                "--trajectories",
                "traj.csv",
            ],
        ),
        (
            "map",
            ["map", "--planet", "Earth", "--Lambda", "2,4", "--upsilon-0", "5,10", "-o", "map.csv"],
        ),
        ("ssp", ["ssp", "run", fmus / "BoostGlide.ssp", "--output-dir", "."]),
        ("vh", ["vh", "e.toml", "--fmu", tav_fmu, "-o", "vh.csv"]),
    ):
        p = tav(*args, cwd=work)
        assert p.returncode == 0, p.stderr
    for f in ("sim.csv", "sweep.csv", "traj.csv", "map.csv", "BoostGlide_libcosim.csv", "vh.csv"):
        meta = comments(work / f)
        head = read_csv(work / f)
        assert list(meta["units"]) == list(head), f  # one unit per column, in order
        assert all(u and u != "-" for u in meta["units"].values()), (f, meta["units"])
        assert meta["status"] == "complete"
        out[f] = meta["units"]
    # one convention: distances in m, angles in rad, speeds in m/s, times in s (planet mode)
    assert out["sim.csv"]["D"] == out["traj.csv"]["D"] == out["sweep.csv"]["D_end"] == "m"
    assert out["map.csv"]["D_glide"] == out["map.csv"]["D_orbit"] == "m"
    assert out["sim.csv"]["h"] == out["vh.csv"]["h"] == out["sweep.csv"]["h_end"] == "m"
    assert out["sim.csv"]["theta"] == out["map.csv"]["theta_0"] == "rad"
    assert out["sweep.csv"]["max_abs_theta"] == out["BoostGlide_libcosim.csv"]["TAV.theta"] == "rad"
    assert out["sim.csv"]["V"] == out["vh.csv"]["V"] == "m/s"
    assert out["sim.csv"]["time"] == out["vh.csv"]["time"] == "s"
    assert out["BoostGlide_libcosim.csv"]["time"] == "1"  # tau: TAV planet 0
    # the values are in those units: the map's glide range in m is 2 H Delta
    m = read_csv(work / "map.csv")
    from tavmodel import planets

    assert np.allclose(m["D_glide"], 2 * planets.EARTH.H * m["Delta_glide"], rtol=1e-14)
    s = read_csv(work / "sim.csv")
    assert np.allclose(s["D"], 2 * planets.EARTH.H * s["Delta"], rtol=1e-12)
