"""FMU sweeps on Dask (tavtools.sweep): grids, every point bit-identical to its serial run on a
2-worker LocalCluster, and `tav sweep` end to end against that cluster's scheduler (the path a
real cluster takes), with failing points and the corridor plot.

One cluster serves the whole module (processes, one thread each, as tav sweep starts it)."""

import numpy as np
import pytest

from tavtools import sweep as sw
from tavtools.mission import load_mission
from tavtools.model_description import read_model_description
from tavtools.simulate import fmpy_arguments, run
from tools_harness import EXAMPLES, PNG, comments, one_line_error, read_csv, tav_main

MISSION = """
[mission]
title = "glides"
planet = 0
dynamics = 2
stop_time = 20.0
output_interval = 0.1

[[schedule]]
t = 0
eta = 0.0
Lambda = 3.0

[[schedule]]
t = 5.0
eta = 0.5

[sweep]
upsilon_0 = [6.0, 12.0]
Lambda = [2.0, 4.0]
"""


@pytest.fixture(scope="module")
def client():
    from dask.distributed import Client

    cluster = sw.local_cluster(n_workers=2)
    c = Client(cluster)
    yield c
    c.close()
    cluster.close()


@pytest.fixture()
def mission_file(tmp_path):
    path = tmp_path / "sweep.toml"
    path.write_text(MISSION)
    return path


def test_grid_points():
    assert sw.grid_points({"a": [1, 2], "b": [3, 4]}) == [
        {"a": 1, "b": 3},
        {"a": 1, "b": 4},
        {"a": 2, "b": 3},
        {"a": 2, "b": 4},
    ]
    assert sw.grid_points({"a": [1, 2], "b": [3, 4]}, "zip") == [{"a": 1, "b": 3}, {"a": 2, "b": 4}]
    with pytest.raises(ValueError, match="a has 2, b has 3"):
        sw.grid_points({"a": [1, 2], "b": [3, 4, 5]}, "zip")
    with pytest.raises(ValueError, match="sweep mode = 'cross'"):
        sw.grid_points({"a": [1]}, "cross")
    with pytest.raises(ValueError, match=r"sweep a = 3 is not a non-empty list"):
        sw.grid_points({"a": 3})
    assert sw.parse_grid(["V_0=1,2", "planet=Earth,Mars"]) == {
        "V_0": ["1", "2"],
        "planet": ["Earth", "Mars"],
    }
    with pytest.raises(ValueError, match="--grid 'V_0'"):
        sw.parse_grid(["V_0"])


def test_sweep_points_equal_their_serial_runs(tav_fmu, mission_file, client):
    md = read_model_description(tav_fmu)
    base, table = load_mission(mission_file, md, allow_sweep=True)
    spec, mode = sw.spec_from_table(table)
    points = sw.grid_points(spec, mode)
    missions = sw.missions_for(base, points, md)
    assert len(points) == 4
    # the sweep's values reach the FMU: upsilon_0 a parameter, Lambda an input held throughout
    assert [m.parameters["upsilon_0"] for m in missions] == [6.0, 6.0, 12.0, 12.0]
    assert [m.constants["Lambda"] for m in missions] == [2.0, 4.0, 2.0, 4.0]
    kwargs = [fmpy_arguments(m, md) for m in missions]
    parallel = sw.run_dask(tav_fmu, kwargs, client=client)
    serial = sw.run_serial(tav_fmu, kwargs)
    for p, s in zip(parallel, serial):
        assert p["error"] is None and s["error"] is None
        assert sw.identical(p["result"], s["result"])
        for name in p["result"].dtype.names:  # == on every column, not approx
            assert np.array_equal(p["result"][name], s["result"][name])
    # the points differ from each other, and Lambda is what the sweep set
    assert not sw.identical(parallel[0]["result"], parallel[1]["result"])
    assert np.all(parallel[1]["result"]["Lambda"] == 4.0)
    assert len({o["pid"] for o in parallel}) >= 1
    table = sw.summary_table(sw.Grid(spec, mode), [o["row"] for o in parallel])
    assert table["status"].tolist() == ["ok"] * 4
    assert table["Lambda"].tolist() == [2.0, 4.0, 2.0, 4.0]


def test_sweep_command_against_a_scheduler(tav_fmu, mission_file, client, tmp_path, capsys):
    out, traj, png = tmp_path / "s.csv", tmp_path / "t.csv", tmp_path / "c.png"
    addr = client.scheduler.address
    assert (
        tav_main(
            "sweep",
            mission_file,
            "--fmu",
            tav_fmu,
            "--scheduler",
            addr,
            "--grid",
            "upsilon_0=6,12,18",
            "-o",
            out,
            "--trajectories",
            traj,
            "--plot",
            png,
        )
        == 0
    )
    text = capsys.readouterr().out
    assert f"6 points on {addr}" in text
    s = read_csv(out)
    assert s["upsilon_0"].tolist() == [6.0, 6.0, 12.0, 12.0, 18.0, 18.0]
    assert s["status"].tolist() == ["ok"] * 6
    assert set(s["stop"].tolist()) <= {"none", "orbit", "rest"}
    t = read_csv(traj)
    assert sorted(set(t["point"].tolist())) == [0, 1, 2, 3, 4, 5]
    last = [t["event"][t["point"] == i][-1] for i in range(6)]
    assert last == s["event"].tolist()
    # the long table's rows are the points' runs, bit for bit (CSV floats are repr)
    md = read_model_description(tav_fmu)
    base, _ = load_mission(mission_file, md, allow_sweep=True)
    (m,) = sw.missions_for(base, [{"upsilon_0": "12", "Lambda": 4.0}], md)
    ref, _ = run(tav_fmu, m, md=md)
    rows = t["point"] == 3
    for name in ref.dtype.names:
        assert np.array_equal(t[name][rows], ref[name].astype(float))
    assert png.read_bytes()[:8] == PNG


def test_failing_points_are_reported_and_the_exit_is_non_zero(
    tav_fmu, mission_file, client, tmp_path, capsys
):
    out = tmp_path / "s.csv"
    assert (
        tav_main(
            "sweep",
            mission_file,
            "--fmu",
            tav_fmu,
            "--scheduler",
            client.scheduler.address,
            "--grid",
            "upsilon_0=5,25",
            "--grid",
            "Lambda=3",
            "-o",
            out,
        )
        == 1
    )
    one_line_error(
        capsys.readouterr().err,
        "upsilon_0 = 25.0",
        prefix="tav sweep: error: 1 of 2 points failed (first: point 1, upsilon_0=25, Lambda=3:",
    )
    s = read_csv(out)
    assert s["status"][0] == "ok" and "upsilon_0 = 25.0" in s["status"][1]


@pytest.mark.parametrize(
    "argv, words",
    [
        (["--grid", "V0=1,2"], ("'V0'", "did you mean 'V_0'")),
        (["--grid", "planet=Pluto"], ("planet = 'Pluto'",)),
        (["--grid", "upsilon_0=a,b"], ("upsilon_0 = 'a'", "not a number")),
        (["--mode", "zip", "--grid", "upsilon_0=1,2,3"], ("zip sweep lists differ",)),
        (
            ["--scheduler", "tcp://127.0.0.1:1", "--scheduler-timeout", "1"],
            ("--scheduler", "tcp://127.0.0.1:1", "cannot connect"),
        ),
    ],
)
def test_sweep_errors_are_one_line_before_anything_runs(tav_fmu, mission_file, capsys, argv, words):
    assert tav_main("sweep", mission_file, "--fmu", tav_fmu, *argv) == 1
    one_line_error(capsys.readouterr().err, *words, prefix="tav sweep: error:")


def test_the_planets_example_through_the_cluster(tav_fmu, client, tmp_path, capsys):
    out, long = tmp_path / "planets.csv", tmp_path / "planets_trajectories.csv"
    assert (
        tav_main(
            "sweep",
            EXAMPLES / "vehicle_across_planets.toml",
            "--fmu",
            tav_fmu,
            "--scheduler",
            client.scheduler.address,
            "-o",
            out,
            "--trajectories",
            long,
            "--plot",
            tmp_path / "planets.png",
        )
        == 0
    )
    # the base mission has no planet (0); every point flies in planet mode, so in seconds, and
    # the swept planet is written by its name
    assert comments(long)["units"]["time"] == "s"
    assert comments(out)["units"]["planet"] == "text"
    assert comments(out)["units"]["t_end"] == "s or 1 (time_unit)"
    s = read_csv(out)
    assert s["planet"].tolist() == ["Earth", "Mars", "Venus", "Titan"]
    assert s["status"].tolist() == ["ok"] * 4
    assert set(s["stop"].tolist()) <= {"rest", "ground"}
