"""examples/guidance_loop.py, the closed-loop example of docs/examples.md: an fmpy FMU2Slave loop
that sets Lambda every step from theta, run as a user runs it and through its functions, with
the pythonfmu and the native TAV.fmu."""

import importlib.util
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "guidance_loop.py"


@pytest.fixture(scope="module")
def example():
    spec = importlib.util.spec_from_file_location("guidance_loop", EXAMPLE)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def flights(example, tav_fmu, native_fmu):
    return {
        (kind, gain): example.fly(str(path), gain=gain)
        for kind, path in (("pythonfmu", tav_fmu), ("native", native_fmu))
        for gain in (0.0, 20.0)
    }


def test_the_loop_damps_the_phugoid_and_stops_cleanly_at_the_ground(example, flights):
    (open_rows, open_event), (rows, event) = flights["native", 0.0], flights["native", 20.0]
    assert open_event == event == 3  # the ground, reached through Discard + Terminated
    for r in (open_rows, rows):
        assert r["time"][-1] < 10000.0 and np.all(np.isfinite(r["theta"]))
        assert r["h"][-1] == pytest.approx(0.0, abs=1e-6)  # the outputs hold the touchdown
        assert r["V"][0] == 3400.0 and r["h"][0] == 75000.0
    assert np.all(open_rows["Lambda"] == 3.0)
    # the loop acts (Lambda moves within its bounds) and takes out most of the swing
    assert rows["Lambda"].min() >= 0.5 and rows["Lambda"].max() <= 6.0
    assert np.ptp(rows["Lambda"]) > 0.5
    assert example.swing(rows) < 0.4 * example.swing(open_rows)


@pytest.mark.parametrize("gain", [0.0, 20.0])
def test_the_native_fmu_flies_the_loop_as_the_pythonfmu_one(flights, gain):
    (a, ea), (b, eb) = flights["pythonfmu", gain], flights["native", gain]
    assert ea == eb
    for name in a:
        assert a[name].tobytes() == b[name].tobytes(), name


def test_the_example_runs_as_written(native_fmu):
    p = subprocess.run(
        [sys.executable, str(EXAMPLE), str(native_fmu)], capture_output=True, text=True
    )
    assert p.returncode == 0, p.stderr
    lines = p.stdout.splitlines()
    assert lines[0].startswith("ground at t = ") and "theta swing" in lines[1]
