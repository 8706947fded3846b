"""Helpers shared by the benchmarks: building the FMUs under test and the floor FMU."""

import os
import platform
import shutil
import subprocess
import sys
import tarfile
from io import BytesIO
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
BUILD = ROOT / "build" / "bench"


def build_fmus():
    """(TAV.fmu, Floor.fmu), built the same way in this run."""
    from tavtools.build_fmi2 import build_fmu, build_tav

    BUILD.mkdir(parents=True, exist_ok=True)
    tav = build_tav(BUILD / "TAV.fmu")
    floor = build_fmu(
        HERE / "floor_fmu.py", "Floor", BUILD / "Floor.fmu", extra_files=[HERE / "floor_slave.py"]
    )
    return tav, floor


def machine():
    cpu = "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    import os

    return (
        f"{platform.platform()}, Python {platform.python_version()}, {cpu}, {os.cpu_count()} CPUs"
    )


def baseline_tree(rev):
    """The files of git revision rev (git archive), fresh in build/bench/baseline/src: an
    earlier version to measure beside this one in the same run."""
    src = BUILD / "baseline" / "src"
    if src.exists():
        shutil.rmtree(src)
    src.mkdir(parents=True)
    data = subprocess.run(["git", "archive", rev], cwd=ROOT, check=True, capture_output=True).stdout
    with tarfile.open(fileobj=BytesIO(data)) as tar:
        tar.extractall(src)
    return src


def run_in(tree, args, **kw):
    """Run python with args, importing tavmodel, tavtools and fmu_src from tree first."""
    env = dict(os.environ)
    env["PYTHONPATH"] = str(tree)
    return subprocess.run([sys.executable, *map(str, args)], env=env, check=True, **kw)
