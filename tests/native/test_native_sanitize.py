"""The native FMU's C under AddressSanitizer, UndefinedBehaviorSanitizer (with float-to-integer
overflow) and LeakSanitizer, driven by random FMI call sequences (tests/native/fuzz_native.c,
linked with the FMU's own sources, FMI 2.0 and 3.0): 0 sanitizer reports, 0 statuses beyond
Error, 0 non-finite outputs, inputs or calculated parameters, corrupted serialised states
refused, replays from an FMU state bit-identical.

Deterministic seeds by default; TAV_FUZZ_RANDOM=1 draws new ones (printed), as
tests/fmu/test_reliability.py does. A sanitizer report ends the process with a non-zero code and
its text on stderr.
"""

import json
import os
import random
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
CASES = 2000  # per seed; ~0.3 s each under the sanitizers here
SEEDS = [1, 2, 3]
FLAGS = [
    "-std=c99",
    "-O1",
    "-g",
    "-fno-omit-frame-pointer",
    "-ffp-contract=off",
    "-fsanitize=address,undefined,float-cast-overflow",
    "-fno-sanitize-recover=all",
    "-Wall",
    "-Wextra",
    "-Werror",
]


def _cc():
    from tavtools.compiler import command as compiler

    return compiler()


@pytest.fixture(scope="module", params=[2, 3], ids=["fmi2", "fmi3"])
def fuzzer(request, tmp_path_factory):
    from fmu_native import generate

    fmi = request.param
    d = tmp_path_factory.mktemp(f"fuzz{fmi}")
    _, files = generate.write_sources(d / "sources", fmi)
    exe = d / "fuzz_native"
    cmd = (
        _cc()
        + FLAGS
        + [
            f"-DFUZZ_FMI={fmi}",
            "-I",
            str(d / "sources"),
            "-o",
            str(exe),
            str(ROOT / "tests" / "native" / "fuzz_native.c"),
        ]
    )
    cmd += [str(d / "sources" / f) for f in files] + ["-lm"]
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode != 0 and "sanitize" in res.stderr and "unrecognized" in res.stderr:
        pytest.skip(f"the C compiler has no sanitizers: {res.stderr.strip()[:200]}")
    assert res.returncode == 0, res.stderr
    return exe


def test_random_call_sequences_under_the_sanitizers(fuzzer):
    seeds = SEEDS
    if os.environ.get("TAV_FUZZ_RANDOM"):
        seeds = [random.randrange(1, 2**31) for _ in SEEDS]
    env = dict(
        os.environ,
        ASAN_OPTIONS="detect_leaks=1:halt_on_error=1:abort_on_error=0",
        UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1",
    )
    total = {
        "cases": 0,
        "calls": 0,
        "errors": 0,
        "replays": 0,
        "corrupted_refused": 0,
        "level4_flights": 0,
        "level5_flights": 0,
    }
    for seed in seeds:
        res = subprocess.run(
            [str(fuzzer), str(seed), str(CASES)],
            capture_output=True,
            text=True,
            env=env,
            timeout=300,
        )
        assert res.stderr == "", f"seed {seed}:\n{res.stderr[-4000:]}"
        assert res.returncode == 0, f"seed {seed}: {res.stdout}"
        summary = json.loads(res.stdout)
        assert summary["failures"] == 0 and summary["replay_mismatches"] == 0, (seed, summary)
        for k in total:
            total[k] += summary[k]
    print(f"\nsanitized fuzz, seeds {seeds}: {json.dumps(total)}")
    # the sequences did reach what they are for: refusals, restores, corrupted states
    assert total["errors"] > 0.2 * total["calls"] and total["replays"] > 0.3 * total["cases"]
    assert total["corrupted_refused"] > 0.5 * total["cases"]
    assert total["level4_flights"] > 0.05 * total["cases"]  # dynamics 4 flown under ASan too
    assert total["level5_flights"] > 0.03 * total["cases"]  # and dynamics 5


def test_sources_compile_cleanly_with_every_warning(tmp_path):
    """-Wall -Wextra -pedantic -Werror, C99, both FMI versions: what fmpy's --all-warnings
    compile of the FMU's sources/ would see."""
    from fmu_native import generate

    for fmi in (2, 3):
        d = tmp_path / f"s{fmi}"
        _, files = generate.write_sources(d, fmi)
        res = subprocess.run(
            _cc()
            + [
                "-std=c99",
                "-pedantic",
                "-Wall",
                "-Wextra",
                "-Werror",
                "-fsyntax-only",
                "-I",
                str(d),
            ]
            + [str(d / f) for f in files],
            capture_output=True,
            text=True,
        )
        assert res.returncode == 0, res.stderr
    assert shutil.which(_cc()[0])
