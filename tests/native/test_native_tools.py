"""`tav simulate` and `tav sweep` with `--fmu build/native/TAV.fmu` (and `tav simulate` with
build/native/fmi3/TAV.fmu), run as a user runs them (the installed `tav` command in a child
process): the same rows as with build/TAV.fmu (build/fmi3/TAV.fmu), the pythonfmu FMU, bit for
bit (the CSVs print every float with Python's repr), the same summary
line, the same one-line refusal.

Only what names the FMU file (the CSV's first comment line) and the sweep's per-point wall
time (`seconds`) may differ.
"""

import csv
import io
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
TAV = Path(sys.executable).parent / "tav"
EXAMPLES = ROOT / "examples"


def tav(*args, cwd):
    return subprocess.run(
        [str(TAV), *map(str, args), "--no-progress"],
        capture_output=True,
        text=True,
        cwd=cwd,
        timeout=600,
    )


def table(path, drop=()):
    """(comment lines but the first, header, rows) of a tav CSV; columns in drop removed."""
    text = Path(path).read_text()
    comments = [x for x in text.splitlines() if x.startswith("#")]
    rows = list(
        csv.reader(io.StringIO("\n".join(x for x in text.splitlines() if not x.startswith("#"))))
    )
    keep = [i for i, name in enumerate(rows[0]) if name not in drop]
    return comments[1:], [[r[i] for i in keep] for r in rows]


def both(tmp_path, fmus, *args):
    """The command with each FMU, writing out.csv into a folder of its own; returns
    {name: (process, folder)}."""
    runs = {}
    for name, fmu in fmus.items():
        d = tmp_path / name
        d.mkdir()
        proc = tav(*args, "--fmu", fmu, "-o", d / "out.csv", cwd=d)
        assert proc.returncode == 0, proc.stderr
        runs[name] = (proc, d)
    return runs


@pytest.fixture(scope="module")
def fmus(native_fmu, tav_fmu):
    return {"native": native_fmu, "pythonfmu": tav_fmu}


@pytest.mark.parametrize("mission", ["earth_boost_glide", "mars_glide"])
@pytest.mark.parametrize("fmi", [2, 3])
def test_simulate_gives_the_pythonfmu_fmu_s_rows(tmp_path, request, mission, fmi):
    """A boost-glide in planet mode (dynamics 2, eta switched at 300 s) and a point-mass Mars
    entry (dynamics 3), FMI 2.0 and 3.0: both stop at the ground; every row and the summary
    line identical."""
    names = ("native_fmu", "tav_fmu") if fmi == 2 else ("native3_fmu", "tav3_fmu")
    fmus = {k: request.getfixturevalue(f) for k, f in zip(("native", "pythonfmu"), names)}
    runs = both(tmp_path, fmus, "simulate", EXAMPLES / f"{mission}.toml")
    (a, da), (b, db) = runs["native"], runs["pythonfmu"]
    ta, tb = table(da / "out.csv"), table(db / "out.csv")
    assert ta == tb
    assert len(ta[1]) > 1000 and ta[1][-1][ta[1][0].index("event")] == "3"  # the ground
    assert a.stdout.splitlines()[0] == b.stdout.splitlines()[0]
    assert a.stdout.splitlines()[0].startswith("ground at t = ")


@pytest.mark.parametrize("fmi", [2, 3])
def test_simulate_a_level4_mission_gives_the_pythonfmu_fmu_s_rows(tmp_path, request, fmi):
    """The Mars glide at dynamics 4, due west in the Mars-GRAM atmosphere (flags over the
    mission file): every row and the summary line identical, the ground reached."""
    names = ("native_fmu", "tav_fmu") if fmi == 2 else ("native3_fmu", "tav3_fmu")
    fmus = {k: request.getfixturevalue(f) for k, f in zip(("native", "pythonfmu"), names)}
    args = ["simulate", EXAMPLES / "mars_glide.toml", "--dynamics", "4"]
    runs = both(tmp_path, fmus, *args, "--start-values", "rotation", "2", "atmosphere", "1")
    (a, da), (b, db) = runs["native"], runs["pythonfmu"]
    ta, tb = table(da / "out.csv"), table(db / "out.csv")
    assert ta == tb
    assert len(ta[1]) > 1000 and ta[1][-1][ta[1][0].index("event")] == "3"  # the ground
    assert a.stdout.splitlines()[0] == b.stdout.splitlines()[0]
    assert a.stdout.startswith("ground at t = ")


def test_simulate_from_flags_with_the_theta_note_and_an_orbit(tmp_path, fmus):
    """No mission file: flags only, dynamics 1 to orbit; the FMU's theta note is printed the
    same way by both (it is logged with status Warning, the step answers OK)."""
    args = [
        "simulate",
        "--dynamics",
        "1",
        "--start-values",
        "upsilon_0",
        "3",
        "--eta",
        "0.5",
        "--Lambda",
        "4",
        "--stop-time",
        "60",
        "--output-interval",
        "0.5",
    ]
    runs = both(tmp_path, fmus, *args)
    (a, da), (b, db) = runs["native"], runs["pythonfmu"]
    assert table(da / "out.csv") == table(db / "out.csv")
    assert a.stdout.splitlines()[0] == b.stdout.splitlines()[0]
    assert a.stdout.startswith("orbit at t = 49.0412 tau")
    assert (
        [x for x in a.stderr.splitlines() if "small-angle" in x]
        == [x for x in b.stderr.splitlines() if "small-angle" in x]
        != []
    )


def test_simulate_refusal_is_the_same_one_line(tmp_path, fmus):
    """A parameter the FMU refuses at initialisation: exit code 1, one line, the same text."""
    lines = {}
    for name, fmu in fmus.items():
        proc = tav(
            "simulate",
            "--fmu",
            fmu,
            "--dynamics",
            "1",
            "--start-values",
            "upsilon_0",
            "25",
            "--stop-time",
            "1",
            "-o",
            tmp_path / f"{name}.csv",
            cwd=tmp_path,
        )
        assert proc.returncode == 1 and len(proc.stderr.splitlines()) == 1, proc.stderr
        lines[name] = proc.stderr
    assert lines["native"] == lines["pythonfmu"]
    assert "upsilon_0 = 25.0 is outside the valid range (0, 19.4)" in lines["native"]


def test_sweep_gives_the_pythonfmu_fmu_s_rows(tmp_path, fmus):
    """One vehicle on four planets (examples/vehicle_across_planets.toml, dynamics 3): the
    native FMU through Dask's local cluster (2 workers), the pythonfmu FMU point by point; the
    same summary rows (but the wall time per point) and the same trajectories."""
    mission = EXAMPLES / "vehicle_across_planets.toml"
    d = {}
    for name, fmu, mode in (
        ("native", fmus["native"], []),
        ("pythonfmu", fmus["pythonfmu"], ["--serial"]),
    ):
        d[name] = tmp_path / name
        d[name].mkdir()
        proc = tav(
            "sweep",
            mission,
            "--fmu",
            fmu,
            *mode,
            "-o",
            d[name] / "sweep.csv",
            "--trajectories",
            d[name] / "traj.csv",
            cwd=d[name],
        )
        assert proc.returncode == 0, proc.stderr
        assert "4 of 4 points" in proc.stdout, proc.stdout
    a = table(d["native"] / "sweep.csv", drop=("seconds",))
    b = table(d["pythonfmu"] / "sweep.csv", drop=("seconds",))
    assert a == b
    stops = [r[a[1][0].index("stop")] for r in a[1][1:]]
    assert len(stops) == 4 and set(stops) <= {"rest", "ground"}
    assert table(d["native"] / "traj.csv") == table(d["pythonfmu"] / "traj.csv")


def test_build_native_checks_its_output_like_the_other_builds(tmp_path):
    """`tav build --native -o` takes a .fmu name (as `tav build` does): anything else is one
    line and exit code 1, with nothing written."""
    proc = subprocess.run(
        [str(TAV), "build", "--native", "-o", "x.txt"], capture_output=True, text=True, cwd=tmp_path
    )
    assert proc.returncode == 1 and proc.stderr.splitlines() == [
        "tav build: error: --output 'x.txt': an FMU is written there; give a name ending in .fmu"
    ]
    assert list(tmp_path.iterdir()) == []
