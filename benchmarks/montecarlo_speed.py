"""What a Monte Carlo set costs: 10^4 dispersed Earth boost-glides (examples/earth_boost_glide.toml
with V_0, the ballistic coefficient and the atmosphere's density dispersed) through the native
TAV.fmu and the compiled master loop, serially and on 2 local Dask workers, side by side; the
command's own reported time and its wall time with Python's start.

    python benchmarks/montecarlo_speed.py [--quick]

--quick: 10^3 samples (a check that the script runs, not a measurement).
"""

import argparse
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TAV = str(Path(sys.executable).parent / "tav")
NATIVE = ROOT / "build" / "native" / "TAV.fmu"
DISPERSIONS = """
[dispersions]
V_0 = { distribution = "normal", sigma = 50.0 }
ballistic_coefficient = { distribution = "normal", sigma = 20.0, truncate = [300.0, 500.0] }
density_scale = { distribution = "lognormal", sigma = 0.1 }
"""


def run(args, work):
    t0 = time.perf_counter()
    p = subprocess.run([TAV, "montecarlo", *args, "--no-progress"], capture_output=True,
                       text=True, cwd=work)  # fmt: skip
    wall = time.perf_counter() - t0
    if p.returncode != 0:
        raise SystemExit(p.stderr)
    return float(re.search(r"in ([0-9.]+) s", p.stdout).group(1)), wall


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    n = 1000 if ap.parse_args().quick else 10_000
    if not NATIVE.exists():
        subprocess.run([TAV, "build", "--native"], check=True)
    work = Path(tempfile.mkdtemp(prefix="tav_bench_mc_"))
    mission = work / "boost_glide_mc.toml"
    mission.write_text((ROOT / "examples" / "earth_boost_glide.toml").read_text() + DISPERSIONS)
    common = [str(mission), "--fmu", str(NATIVE), "-n", str(n)]
    rounds = {"serial": [], "2 workers": []}
    for _ in range(2):  # alternating, the best of each (the machine's speed drifts)
        rounds["serial"].append(run([*common, "--serial", "-o", "s.csv"], work))
        rounds["2 workers"].append(run([*common, "-o", "p.csv"], work))
    print(f"# {n} dispersed Earth boost-glides, native TAV.fmu")
    for how, r in rounds.items():
        t, wall = min(r)
        print(
            f"{how:>10}: {t:6.2f} s as reported ({1e3 * t / n:.3f} ms a sample), {wall:6.2f} s wall"
        )


if __name__ == "__main__":
    main()
