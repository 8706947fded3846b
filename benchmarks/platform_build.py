"""What `tav build --native` costs for each platform, in one run: the FMI 2.0 and 3.0 builds
with zig's cache in three states.

- cold: an empty zig cache (a fresh ZIG_GLOBAL_CACHE_DIR): zig first builds each target's C
  runtime pieces (glibc stubs, MinGW-w64's CRT, the macOS stubs), as on a new machine;
- warm: the toolchain's cache filled, the FMU's sources new to it (a define no build used
  before, as after an edit of the C): the cost a developer pays after a change;
- cached: the same sources again (zig answers from its cache).

Each line gives the seconds per platform (two platforms compile at a time, so they overlap)
and the whole build's wall time, and checks that the warm and the cached build give the same
bytes as each other (the cold one has another define list, so other bytes).

    python benchmarks/platform_build.py [--skip-cold]
"""

import argparse
import os
import tempfile
import time
import uuid
from pathlib import Path

from common import machine
from tavtools.build_native import build_native

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent


def one(dest, fmi3, defines):
    timings = {}
    start = time.perf_counter()
    build_native(dest, fmi3=fmi3, defines=defines, timings=timings)
    return time.perf_counter() - start, timings


def report(label, fmi, wall, timings):
    per = ", ".join(f"{k} {v:5.1f}" for k, v in sorted(timings.items()))
    print(f"  {label:<7} FMI {fmi}.0: {wall:6.1f} s wall   ({per})", flush=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--skip-cold", action="store_true", help="leave out the empty-cache build")
    args = ap.parse_args()
    print(machine())
    with tempfile.TemporaryDirectory(prefix="tav_bench_build_") as tmp:
        tmp = Path(tmp)
        if not args.skip_cold:
            saved = os.environ.get("ZIG_GLOBAL_CACHE_DIR")
            os.environ["ZIG_GLOBAL_CACHE_DIR"] = str(tmp / "zig-cold")
            try:
                for fmi3 in (False, True):
                    wall, t = one(tmp / f"cold{int(fmi3)}.fmu", fmi3, ["TAV_BENCH_COLD"])
                    report("cold", 3 if fmi3 else 2, wall, t)
            finally:
                if saved is None:
                    del os.environ["ZIG_GLOBAL_CACHE_DIR"]
                else:
                    os.environ["ZIG_GLOBAL_CACHE_DIR"] = saved
        nonce = "TAV_BENCH_" + uuid.uuid4().hex[:12]
        for fmi3 in (False, True):
            fmi = 3 if fmi3 else 2
            wall, t = one(tmp / f"warm{fmi}.fmu", fmi3, [nonce])
            report("warm", fmi, wall, t)
            wall, t = one(tmp / f"cached{fmi}.fmu", fmi3, [nonce])
            report("cached", fmi, wall, t)
            same = (tmp / f"warm{fmi}.fmu").read_bytes() == (tmp / f"cached{fmi}.fmu").read_bytes()
            print(f"  warm and cached FMI {fmi}.0 builds byte-identical: {same}")
            assert same


if __name__ == "__main__":
    main()
