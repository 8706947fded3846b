"""Helpers shared by the benchmarks: building the FMUs under test and the floor FMU."""
import platform
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
BUILD = ROOT / "build" / "bench"


def build_fmus():
    """(TAV.fmu, Floor.fmu), built the same way in this run."""
    sys.path.insert(0, str(ROOT))
    from tavtools.build import build_fmu, build_tav

    BUILD.mkdir(parents=True, exist_ok=True)
    tav = build_tav(BUILD / "TAV.fmu")
    floor = build_fmu(HERE / "floor_fmu.py", "Floor", BUILD / "Floor.fmu",
                      extra_files=[HERE / "floor_slave.py"])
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

    return (f"{platform.platform()}, Python {platform.python_version()}, {cpu}, "
            f"{os.cpu_count()} CPUs")
