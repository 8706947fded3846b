"""Missions through `tav simulate` and `tav run`: a TOML file and/or flags flown through
build/TAV.fmu (the session fixture, conftest.py), its errors (one line on stderr, exit 1), the
examples and the default mission shipped with the package, in FMI 2.0 and 3.0.

The oracle for the flights is tavmodel.closed_forms (dynamics 1, planet 0: the analytic
solutions of VI.1), as in test_fmu.py.
"""

import numpy as np
import pytest

from tavmodel import closed_forms as cf
from tavmodel import equations as eq
from tavmodel import planets as planets_
from tavtools import mission as mission_
from tavtools.model_description import read_model_description
from tavtools.simulate import exact_times
from tools_harness import (
    CLOSED_FORM_REL,
    EXAMPLES,
    PNG,
    ROOT,
    V_O,
    comments,
    one_line_error,
    read_csv,
    tav,
    tav_main,
    write_mission,
)

GLIDE_BOOST = """
[mission]
title = "non-dimensional glide then boost"
planet = 0
dynamics = 1
stop_time = 6.0
output_interval = 0.25

[parameters]
upsilon_0 = 8.0

[[schedule]]
t = 0
eta = 0.0
Lambda = 3.0

[[schedule]]
t = 2.0
eta = 0.8
"""


# --- simulate ------------------------------------------------------------------------------


def test_simulate_toml_schedule_matches_closed_forms(tav_fmu, tmp_path, capsys):
    mission = write_mission(tmp_path, GLIDE_BOOST)
    out = tmp_path / "run.csv"
    png = tmp_path / "run.png"
    assert tav_main("simulate", mission, "--fmu", tav_fmu, "-o", out, "--plot", png) == 0
    text = capsys.readouterr().out
    assert f"wrote {out}" in text and "flying at t = 6" in text
    c = read_csv(out)
    assert np.allclose(c["time"], np.arange(0, 6.0001, 0.25))
    for name in ("upsilon", "mu", "theta", "Delta", "tau", "eta", "Lambda", "event"):
        assert name in c
    # glide at eta = 0 to tau = 2, then a boost at eta = 0.8 from the speed reached there
    v2 = cf.upsilon(np.array([2.0]), 8.0, 3.0, 0.0, V_O)[0]
    tau = c["tau"]
    expect = np.where(
        tau <= 2.0,
        cf.upsilon(np.minimum(tau, 2.0), 8.0, 3.0, 0.0, V_O),
        cf.upsilon(np.maximum(tau - 2.0, 0.0), v2, 3.0, 0.8, V_O),
    )
    assert np.allclose(c["upsilon"], expect, rtol=CLOSED_FORM_REL, atol=0)
    assert np.allclose(c["mu"], eq.mu_V7(c["upsilon"], 3.0, V_O), rtol=1e-12)
    # the recorded input is the one held over the step ending at each row
    assert np.all(c["eta"][c["time"] <= 2.0] == 0.0) and np.all(c["eta"][c["time"] > 2.0] == 0.8)
    assert np.all(c["Lambda"] == 3.0)
    assert png.read_bytes()[:8] == PNG


def test_simulate_from_flags_only(tav_fmu, tmp_path, capsys):
    out = tmp_path / "flags.csv"
    assert (
        tav_main(
            "simulate",
            "--fmu",
            tav_fmu,
            "--planet",
            "0",
            "--dynamics",
            "1",
            "--stop-time",
            "3",
            "--output-interval",
            "0.5",
            "--start-values",
            "upsilon_0",
            "6",
            "upsilon_o",
            "15",
            "--eta",
            "0",
            "--Lambda",
            "2",
            "-o",
            out,
        )
        == 0
    )
    c = read_csv(out)
    assert np.allclose(
        c["upsilon"], cf.upsilon(c["tau"], 6.0, 2.0, 0.0, 15.0), rtol=CLOSED_FORM_REL
    )
    assert np.all(c["Lambda"] == 2.0)


def test_flags_override_the_file(tav_fmu, tmp_path, capsys):
    mission = write_mission(tmp_path, GLIDE_BOOST)
    out = tmp_path / "o.csv"
    assert (
        tav_main(
            "simulate",
            mission,
            "--fmu",
            tav_fmu,
            "-o",
            out,
            "--eta",
            "0",
            "--stop-time",
            "1",
            "--start-values",
            "upsilon_0",
            "5",
        )
        == 0
    )
    c = read_csv(out)
    assert c["time"][-1] == 1.0 and np.all(c["eta"] == 0.0)
    assert c["upsilon"][0] == 5.0
    assert "1 schedule step(s) at t >= stop_time = 1 never act" in capsys.readouterr().err


def test_simulate_planet_mode_stops_at_ground(tav_fmu, tmp_path, capsys):
    out = tmp_path / "earth.csv"
    assert (
        tav_main(
            "simulate",
            EXAMPLES / "earth_boost_glide.toml",
            "--fmu",
            tav_fmu,
            "-o",
            out,
            "--no-progress",
        )
        == 0
    )
    text = capsys.readouterr().out
    assert "ground at t = 3698" in text
    c = read_csv(out)
    assert c["event"][-1] == 3 and abs(c["h"][-1]) < 1e-6
    t = exact_times(c)
    assert t[-1] == c["event_time"][-1] and np.all(np.diff(t) > 0)


def test_progress_bar(tav_fmu, tmp_path, capsys):
    mission = write_mission(tmp_path, GLIDE_BOOST)
    assert (
        tav_main("simulate", mission, "--fmu", tav_fmu, "-o", tmp_path / "p.csv", "--progress") == 0
    )
    err = capsys.readouterr().err
    assert "%|" in err and "tau" in err  # tqdm's bar over simulated time
    # a short run shows none by default
    assert tav_main("simulate", mission, "--fmu", tav_fmu, "-o", tmp_path / "p.csv") == 0
    assert "%|" not in capsys.readouterr().err


BAD_MISSIONS = [
    ("[parameters]\nV0 = 3.0\n", ("'V0'", "did you mean 'V_0'")),
    ("[parameters]\nV_H = 3.0\n", ("'V_H'", "calculatedParameter", "cannot be set")),
    ("[parameters]\nupsilon = 3.0\n", ("'upsilon'", "output")),
    ("[parameters]\neta = 0.5\n", ("'eta'", "input", "[[schedule]]")),
    ("[parameters]\nupsilon_0 = 'fast'\n", ("upsilon_0 = 'fast'", "not a number")),
    ("[parameters]\ndynamics = 2.5\n", ("dynamics = 2.5", "not an integer")),
    ("[parameters]\nrtol = 1.0\n", ("rtol = 1.0", "outside the FMU's range")),
    ("[mission]\nplanet = 'Jupiter'\n", ("planet = 'Jupiter'", "Earth")),
    ("[mission]\nstop = 5\n", ("'stop'", "[mission]", "stop_time")),
    ("[mission]\nstop_time = -1\n", ("stop_time = -1", "(0, inf)")),
    ("[mision]\nstop_time = 1\n", ("'mision'", "did you mean 'mission'")),
    ("[[schedule]]\nt = 0\netta = 0.1\n", ("'etta'", "did you mean 'eta'")),
    ("[[schedule]]\nt = 0\nupsilon_0 = 5\n", ("'upsilon_0'", "not an input")),
    ("[[schedule]]\nt = 1\neta = 0.1\n[[schedule]]\nt = 1\neta = 0.2\n", ("t = 1", "not after")),
    ("[[schedule]]\nt = 0\nLambda = 200.0\n", ("Lambda = 200.0", "range")),
    ("[mission]\nstop_time = = 1\n", ("not valid TOML",)),
    ("[sweep]\nV_0 = [1, 2]\n", ("[sweep]", "tav sweep")),
]


@pytest.mark.parametrize("text, words", BAD_MISSIONS)
def test_bad_missions_are_one_line_errors(tav_fmu, tmp_path, capsys, text, words):
    mission = write_mission(tmp_path, text)
    assert tav_main("simulate", mission, "--fmu", tav_fmu, "-o", tmp_path / "x.csv") == 1
    one_line_error(capsys.readouterr().err, *words, prefix="tav simulate: error:")
    assert not (tmp_path / "x.csv").exists()


@pytest.mark.parametrize(
    "argv, words",
    [
        (["--start-values", "V0", "3"], ("--start-values", "'V0'", "'V_0'")),
        (["--start-values", "upsilon_0"], ("--start-values", "'upsilon_0'", "pairs")),
        (["--start-values", "eta", "0.3"], ("eta is an input", "--eta")),
        (["--planet", "Pluto"], ("--planet", "'Pluto'")),
        (["--dynamics", "7"], ("--dynamics", "dynamics = 7")),
        (["--eta", "-1"], ("--eta", "eta = -1.0")),
        (["--stop-time", "abc"], ("--stop-time", "'abc'")),
        (["missing.toml"], ("missing.toml", "not found")),
    ],
)
def test_bad_flags_are_one_line_errors(tav_fmu, capsys, argv, words):
    assert tav_main("simulate", "--fmu", tav_fmu, *argv) == 1
    one_line_error(capsys.readouterr().err, *words)


def test_fmu_refusal_is_one_line_through_the_real_command(tav_fmu, tmp_path):
    mission = write_mission(tmp_path, "[mission]\nplanet = 'Earth'\n[parameters]\nV_0 = 9000.0\n")
    p = tav("simulate", mission, "--fmu", tav_fmu, "-o", tmp_path / "x.csv", cwd=tmp_path)
    assert p.returncode == 1
    one_line_error(p, "V_0 = 9000.0", "orbital speed", prefix="tav simulate: error:")


# --- the examples --------------------------------------------------------------------------


@pytest.mark.parametrize(
    "name", ["earth_boost_glide", "mars_glide", "vehicle_across_planets", "earth_bank_reversal"]
)
def test_examples_validate_and_have_modest_figures(tav_fmu, name):
    md = read_model_description(tav_fmu)
    mission, sweep = mission_.load_mission(EXAMPLES / f"{name}.toml", md, allow_sweep=True)
    assert mission.title
    png = EXAMPLES / f"{name}.png"
    assert png.exists() and png.stat().st_size < 200_000
    assert name in (ROOT / "README.md").read_text()


def test_mars_example_end_to_end(tav_fmu, tmp_path, capsys):
    out = tmp_path / "mars.csv"
    assert (
        tav_main(
            "simulate",
            EXAMPLES / "mars_glide.toml",
            "--fmu",
            tav_fmu,
            "-o",
            out,
            "--plot",
            tmp_path / "mars.png",
            "--x",
            "t",
        )
        == 0
    )
    assert "ground at t = 5599" in capsys.readouterr().out
    c = read_csv(out)
    # point mass: the flight swings about the equilibrium line (V.7) and ends on the ground
    assert c["event"][-1] == 3 and c["theta"].max() > 0.005
    mars = planets_.MARS
    mid = (c["upsilon"] > 4) & (c["upsilon"] < 10)
    ratio = c["mu"][mid] / eq.mu_V7(c["upsilon"][mid], 3.0, mars.upsilon_o)
    assert 0.5 < ratio.min() and ratio.max() < 2.0


def test_simulate_runs_the_fmi3_fmu_too(tav3_fmu, tmp_path, capsys):
    """FMI 3.0 types (Float64, Enumeration) are set like FMI 2.0's Real and Integer."""
    out = tmp_path / "f3.csv"
    assert (
        tav_main(
            "simulate",
            "--fmu",
            tav3_fmu,
            "--dynamics",
            "1",
            "--stop-time",
            "3",
            "--output-interval",
            "0.5",
            "--start-values",
            "upsilon_0",
            "6",
            "--eta",
            "0",
            "--Lambda",
            "2",
            "-o",
            out,
        )
        == 0
    )
    c = read_csv(out)
    assert np.allclose(c["upsilon"], cf.upsilon(c["tau"], 6.0, 2.0, 0.0, V_O), rtol=CLOSED_FORM_REL)


@pytest.mark.parametrize("which", ["fmi2", "fmi3"])
def test_simulate_passes_the_fmus_log_on_in_both_fmi_versions(
    which, tav_fmu, tav3_fmu, tmp_path, capsys
):
    """fmpy calls an FMI 3.0 logger with one argument fewer than an FMI 2.0 one: the FMU's notes
    (here the theta note of an equilibrium glide near rest) reach the user from both FMUs."""
    fmu = tav_fmu if which == "fmi2" else tav3_fmu
    assert (
        tav_main(
            "simulate",
            "--fmu",
            fmu,
            "--dynamics",
            "1",
            "--stop-time",
            "100",
            "--output-interval",
            "0.5",
            "--start-values",
            "upsilon_0",
            "6",
            "--eta",
            "0",
            "--Lambda",
            "2",
            "-o",
            tmp_path / "log.csv",
        )
        == 0
    )
    captured = capsys.readouterr()
    assert "beyond 0.2 rad the small-angle equilibrium model is doubtful" in captured.err
    assert captured.out.startswith("rest at t = ")


# --- the default mission of tav run ----------------------------------------------------------


def test_the_default_mission_is_the_earth_example_shipped_with_the_package():
    """One source: tav run flies the mission file of the package, and examples/ links to it."""
    shipped = mission_.DEFAULT_MISSION
    assert shipped.parent == ROOT / "tavtools" / "missions"
    assert (EXAMPLES / "earth_boost_glide.toml").resolve() == shipped
    assert "missions/*.toml" in (ROOT / "pyproject.toml").read_text()  # package data


def test_tav_run_is_tav_simulate_of_the_default_mission(tav_fmu, tmp_path):
    """`tav run` in an empty folder: the rows are those `tav simulate` gives for the shipped
    mission file (bit for bit), the CSV names the default mission, and the flight is the
    Earth boost-glide: a boost at eta = 0.6 for 300 s from 2 km/s, then a glide to the
    ground."""
    p = tav("run", "--fmu", tav_fmu, "--output-dir", "out", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert p.stdout.splitlines()[-1] == "wrote out/default_mission.csv and out/default_mission.png"
    summary = p.stdout.splitlines()[-2]
    assert summary.startswith("ground at t = ") and "D = " in summary
    # tav simulate says the same of the same flight, in the same words
    s = tav("simulate", mission_.DEFAULT_MISSION, "--fmu", tav_fmu, "-o", "s.csv", cwd=tmp_path)
    assert s.returncode == 0, s.stderr
    assert s.stdout.splitlines()[-2] == summary and s.stderr == p.stderr
    run = read_csv(tmp_path / "out" / "default_mission.csv")
    assert (tmp_path / "out" / "default_mission.png").read_bytes()[:8] == PNG
    header = (tmp_path / "out" / "default_mission.csv").read_text().splitlines()[:2]
    assert header == [
        f"# tav run: the default mission through {tav_fmu}",
        "# title: Earth boost-glide: eta = 0.6 for 300 s, then glide; L/D = 4",
    ]
    assert comments(tmp_path / "out" / "default_mission.csv")["status"] == "complete"
    p = tav("simulate", mission_.DEFAULT_MISSION, "--fmu", tav_fmu, "-o", "sim.csv", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    sim = read_csv(tmp_path / "sim.csv")
    assert list(run) == list(sim)
    for name in run:
        assert np.array_equal(run[name], sim[name]), name
    burn = run["time"] <= 300.0  # fmpy's interpolated input can be an ulp off the held value
    assert np.allclose(run["eta"][burn], 0.6, rtol=1e-15, atol=0)
    assert np.all(run["eta"][~burn] == 0.0)
    assert run["V"][0] == pytest.approx(2000.0, rel=1e-12) and run["event"][-1] == 3
