"""`tav sweep --resume`: a partial summary table is completed by flying only the points it lacks;
its finished rows are kept unchanged; a table of another sweep, or one that is no sweep table,
is refused in one line before anything runs and left as it was. Also the grid made on demand
(Grid) against the list of points it replaces, and the trajectory options of the summary-only
sweep (--every, --plot-trajectories)."""

import csv
import itertools
import math

import pytest

from tavtools import sweep as sw
from tools_harness import PNG, comments, one_line_error, read_csv, tav_main

MISSION = """
[mission]
title = "glides"
planet = 0
dynamics = 3
stop_time = 20.0
output_interval = 0.1

[[schedule]]
t = 0
eta = 0.0
Lambda = 3.0
"""
GRID = ["--grid", "upsilon_0=4,6,8", "--grid", "Lambda=1.5,2,3,4"]


def _rows(path):
    lines = [x for x in path.read_text().splitlines() if not x.startswith("#")]
    return list(csv.reader(lines))


def _without_seconds(rows):
    k = rows[0].index("seconds")
    return [r[:k] + r[k + 1 :] for r in rows]


@pytest.fixture()
def work(tmp_path, native_fmu):
    (tmp_path / "m.toml").write_text(MISSION)
    full = tmp_path / "full.csv"
    args = ["sweep", tmp_path / "m.toml", "--fmu", native_fmu, "--serial", *GRID]
    assert tav_main(*args, "-o", full) == 0
    return tmp_path, args, full


def _partial(full, path, lost, marker):
    """The table an interrupted run writes: points `lost` interrupted, status partial; the
    kept rows' seconds set to `marker`, which only a copy keeps."""
    rows = _rows(full)
    names = rows[0]
    g = sw.Grid({"upsilon_0": ["4", "6", "8"], "Lambda": ["1.5", "2", "3", "4"]})
    fmt = sw.RowFormat(g)
    k = names.index("seconds")
    body = []
    for r in rows[1:]:
        i = int(r[0])
        if i in lost:
            body.append(fmt.fields(i, {"status": sw.INTERRUPTED, "seconds": math.nan}))
        else:
            body.append(r[:k] + [marker] + r[k + 1 :])
    head = [x for x in full.read_text().splitlines() if x.startswith("#")]
    head = [x.replace("# status: complete", "# status: partial: interrupted") for x in head]
    with path.open("w", newline="") as f:
        f.write("\n".join(head) + "\n")
        w = csv.writer(f)
        w.writerow(names)
        w.writerows(body)


@pytest.mark.parametrize("in_place", [True, False])
def test_resume_flies_only_the_missing_points(work, capsys, in_place):
    tmp, args, full = work
    partial = tmp / "partial.csv"
    lost = {3, 4, 5, 9, 11}
    _partial(full, partial, lost, "123.5")
    before = partial.read_bytes()
    out = partial if in_place else tmp / "done.csv"
    assert tav_main(*args, "--resume", partial, "-o", out) == 0
    said = capsys.readouterr().out
    assert f"{len(lost)} of {len(lost)} points serially" in said and "(7 kept from" in said
    got, want = _rows(out), _rows(full)
    assert _without_seconds(got) == _without_seconds(want)
    k = got[0].index("seconds")
    for r in got[1:]:
        assert (r[k] == "123.5") == (int(r[0]) not in lost)
    assert comments(out)["status"] == "complete"
    head = [x for x in out.read_text().splitlines() if x.startswith("#")]
    assert any("7 finished points kept" in x for x in head)
    if not in_place:
        assert partial.read_bytes() == before  # an input is never written


@pytest.mark.parametrize(
    "change, words",
    [
        (["--grid", "eta=0.0,0.1"], ("is the table of another sweep",)),
        (["--stop-time", "21"], ("is the table of another sweep",)),
        ("no header", ("not a tav sweep summary",)),
        ("bad point", ("point 99 is not a new point of [0, 12)",)),
    ],
)
def test_a_table_of_another_sweep_is_refused_and_kept(work, capsys, change, words):
    tmp, args, full = work
    partial = tmp / "partial.csv"
    _partial(full, partial, {1, 2}, "1.0")
    text = partial.read_text()
    extra = []
    if change == "no header":
        text = "\n".join(x for x in text.splitlines() if not x.startswith("# sweep:")) + "\n"
    elif change == "bad point":
        lines = text.splitlines()
        lines[-1] = "99" + lines[-1][lines[-1].index(",") :]
        text = "\n".join(lines) + "\n"
    else:
        extra = change
    partial.write_text(text)
    before = partial.read_bytes()
    assert tav_main(*args, *extra, "--resume", partial, "-o", partial) == 1
    one_line_error(
        capsys.readouterr().err, f"--resume {partial}", *words, prefix="tav sweep: error:"
    )
    assert partial.read_bytes() == before


def test_the_grid_is_made_on_demand_in_itertools_order():
    spec = {"a": [1, 2, 3], "b": ["x", "y"], "c": [0.5, 1.5, 2.5, 3.5]}
    g = sw.Grid(spec)
    want = [dict(zip(spec, v)) for v in itertools.product(*spec.values())]
    assert len(g) == 24 and [g.point(i) for i in range(24)] == want == list(g)
    z = sw.Grid({"a": [1, 2], "b": [3, 4]}, "zip")
    assert list(z) == [{"a": 1, "b": 3}, {"a": 2, "b": 4}]
    assert g.spread(4) == [0, 8, 15, 23] and g.spread(0) == [] and len(g.spread(99)) == 24
    with pytest.raises(IndexError):
        g.point(24)
    big = sw.Grid({"x": list(range(1000)), "y": list(range(1000)), "z": list(range(1000))})
    assert len(big) == 10**9 and big.point(10**9 - 1) == {"x": 999, "y": 999, "z": 999}


def test_every_kth_row_and_spread_trajectories(work, native_fmu, capsys):
    tmp, args, full = work
    traj, png = tmp / "t.csv", tmp / "trade.png"
    assert (
        tav_main(
            *args,
            "-o",
            tmp / "s.csv",
            "--trajectories",
            traj,
            "--every",
            "7",
            "--plot",
            png,
            "--plot-trajectories",
            "3",
        )
        == 0
    )
    s, t = read_csv(tmp / "s.csv"), read_csv(traj)
    for i in range(12):
        n = int(s["rows"][i])  # the rows fmpy records for the point
        mine = t["time"][t["point"] == i]
        want = len(range(0, n, 7)) + (1 if (n - 1) % 7 else 0)
        assert len(mine) == want
        assert mine[-1] == s["t_end"][i]  # the last row is always kept: the stop's
    assert png.read_bytes()[:8] == PNG
    assert (tmp / "trade_corridor.png").read_bytes()[:8] == PNG
    said = capsys.readouterr().out
    assert "wrote" in said and "trade_corridor.png" in said
