"""The trade-space figure of `tav sweep --plot` (tavtools.plots.trade_space), read back from the
figure: what is drawn over which axes, its levels, its refused points, its labels and units;
and through the command, the figure of a real sweep with a refused point."""

import numpy as np
import pytest

from tavtools import sweep as sw
from tavtools.plots import trade_space_figure
from tools_harness import PNG, read_csv, tav_main


def _drawn(fig, gid):
    out = []
    for ax in fig.axes:
        for artist in [*ax.collections, *ax.lines, *getattr(ax, "containers", [])]:
            if getattr(artist, "get_gid", lambda: None)() == gid:
                out.append((ax, artist))
    return out


def _grid(spec):
    g = sw.Grid(spec)
    return g, [g.point(i) for i in range(len(g))]


def test_two_axes_are_filled_contours_with_the_refused_points_crossed():
    g, pts = _grid({"V_0": [1000.0, 2000.0, 3000.0, 4000.0], "Lambda": [1.0, 2.0, 3.0]})
    value = np.array([p["V_0"] * 10 + p["Lambda"] * 1000 for p in pts])  # m
    ok = np.ones(len(g), bool)
    ok[[2, 7]] = False
    fig = trade_space_figure(
        g.names,
        g.values,
        "product",
        pts,
        value,
        ok,
        "D_end",
        {"D_end": "m", "V_0": "m/s", "Lambda": "1"},
        title="t",
    )
    ((ax, cs),) = _drawn(fig, "trade-space")
    good = value[ok] / 1e3  # shown in km
    assert cs.levels[0] == pytest.approx(good.min()) and cs.levels[-1] == pytest.approx(good.max())
    assert ax.get_xlabel() == "Lambda [1]" and ax.get_ylabel() == "V_0 [m/s]"
    ((_, crosses),) = _drawn(fig, "refused")
    xy = sorted(zip(crosses.get_xdata(), crosses.get_ydata()))
    assert xy == sorted((pts[i]["Lambda"], pts[i]["V_0"]) for i in (2, 7))
    assert any("D_end [km]" in a.get_ylabel() for a in fig.axes)  # the colour bar
    assert "2 refused or failed" in fig._suptitle.get_text()


def test_one_axis_is_the_column_against_it():
    g, pts = _grid({"upsilon_0": [2.0, 4.0, 6.0, 8.0, 10.0]})
    value = np.array([1.0, 2.0, 4.0, 8.0, np.nan])
    ok = np.array([True, True, True, True, False])
    fig = trade_space_figure(g.names, g.values, "product", pts, value, ok, "Delta_end", {})
    ((ax, line),) = _drawn(fig, "trade-space")
    assert list(line.get_xdata()) == [2.0, 4.0, 6.0, 8.0]
    assert list(line.get_ydata()) == [1.0, 2.0, 4.0, 8.0]
    ((_, cross),) = _drawn(fig, "refused")
    assert list(cross.get_xdata()) == [10.0]
    assert ax.get_xlabel() == "upsilon_0"


def test_a_third_axis_gives_one_panel_per_value_and_text_axes_a_heat_map():
    g, pts = _grid({"planet": ["Earth", "Mars"], "Lambda": [1.0, 2.0, 4.0], "eta": [0.0, 0.5]})
    value = np.arange(len(g), dtype=float)
    ok = np.ones(len(g), bool)
    fig = trade_space_figure(g.names, g.values, "product", pts, value, ok, "t_end", {})
    panels = _drawn(fig, "trade-space")
    assert [ax.get_title() for ax, _ in panels] == ["eta = 0.0", "eta = 0.5"]
    _, mesh = panels[1]
    # a heat map (planet is text): rows planet, columns Lambda, eta = 0.5 -> odd points
    assert np.array_equal(np.asarray(mesh.get_array()).reshape(2, 3), value[1::2].reshape(2, 3))
    first = panels[0][0]  # the shared axis is labelled on the first panel
    assert [t.get_text() for t in first.get_yticklabels()] == ["Earth", "Mars"]


def test_a_zip_sweep_is_its_points_coloured():
    g = sw.Grid({"V_0": [1.0, 2.0, 3.0], "Lambda": [4.0, 5.0, 6.0]}, "zip")
    pts = list(g)
    fig = trade_space_figure(
        g.names, g.values, "zip", pts, np.array([7.0, 8.0, 9.0]), np.ones(3, bool), "t_end", {}
    )
    ((_, sc),) = _drawn(fig, "trade-space")
    assert np.array_equal(sc.get_offsets(), [[1.0, 4.0], [2.0, 5.0], [3.0, 6.0]])
    assert list(sc.get_array()) == [7.0, 8.0, 9.0]


def test_the_command_draws_the_sweeps_trade_space(native_fmu, tmp_path, capsys, monkeypatch):
    """Earth glides over V_0 and Lambda, one V_0 above orbit (refused): the figure's contours
    are of the table's D_end, the refused points crossed."""
    import tavtools.plots.trade_space as ts

    seen = {}
    real = ts.trade_space_figure

    def spy(*a, **k):
        seen["fig"] = fig = real(*a, **k)
        return fig

    monkeypatch.setattr("tavtools.plots.trade_space_figure", spy)
    m = tmp_path / "m.toml"
    m.write_text(
        '[mission]\nplanet = "Earth"\ndynamics = 2\nstop_time = 3000.0\noutput_interval = 5.0\n'
        "[[schedule]]\nt = 0.0\neta = 0.0\nLambda = 2.0\n"
    )
    png, out = tmp_path / "trade.png", tmp_path / "s.csv"
    code = tav_main(
        "sweep",
        m,
        "--fmu",
        native_fmu,
        "--serial",
        "--grid",
        "V_0=1500,2500,3500,9000",
        "--grid",
        "Lambda=1.5,3,4.5",
        "-o",
        out,
        "--plot",
        png,
    )
    assert code == 1  # V_0 = 9000 m/s is above orbit: three refused points, a non-zero exit
    assert png.read_bytes()[:8] == PNG
    s = read_csv(out)
    refused = s["status"] != "ok"
    assert refused.sum() == 3 and np.all(s["V_0"][refused] == 9000.0)
    ((_, cs),) = _drawn(seen["fig"], "trade-space")
    good = s["D_end"][~refused] / 1e3
    assert cs.levels[0] == pytest.approx(good.min()) and cs.levels[-1] == pytest.approx(good.max())
    ((_, crosses),) = _drawn(seen["fig"], "refused")
    assert sorted(crosses.get_ydata()) == [9000.0] * 3
