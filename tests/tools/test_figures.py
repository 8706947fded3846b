"""Every figure of the `tav` commands: what is drawn (lines, labels, units, gids), against the
tables it comes from and the closed forms: trajectories and the corridor (tav simulate, plot,
sweep), the default mission's (tav run), a closed-form map's contours (tav map), the V_H
study's (tav vh) and an SSP run's (tav ssp run).
"""

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

from tavmodel import closed_forms as cf  # noqa: E402
from tavmodel import planets as planets_  # noqa: E402
from tavtools import maps, plots, vh_study  # noqa: E402
from tavtools.mission import default_mission, load_mission  # noqa: E402
from tavtools.model_description import read_model_description  # noqa: E402
from tavtools.simulate import run  # noqa: E402
from tavtools.ssp.reader import read_system  # noqa: E402
from tools_harness import (  # noqa: E402
    CLOSED_FORM_REL,
    EXAMPLES,
    PNG,
    V_O,
    ok,
    one_line_error,
    read_csv,
    tav,
    tav_main,
)

# --- trajectories and the corridor -------------------------------------------------------------


@pytest.fixture(scope="module")
def two_tables(tav_fmu, tmp_path_factory):
    d = tmp_path_factory.mktemp("plots")
    paths = []
    for L in (2.0, 4.0):
        out = d / f"glide_L{L:g}.csv"
        assert (
            tav_main(
                "simulate",
                "--fmu",
                tav_fmu,
                "--stop-time",
                "4",
                "--output-interval",
                "0.5",
                "--Lambda",
                L,
                "--eta",
                "0",
                "-o",
                out,
            )
            == 0
        )
        paths.append(out)
    return paths


def test_trajectory_figure_axes_and_series(two_tables):
    tables = [(p.stem, read_csv(p)) for p in two_tables]
    fig = plots.trajectory_figure(tables, x="tau", title="two glides")
    axes = fig.axes
    assert [a.get_ylabel() for a in axes] == [
        "upsilon = V/V_H",
        "mu (pressure altitude)",
        "theta [deg]",
        "Delta = D/(2H)",
    ]
    assert [a.get_xlabel() for a in axes[2:]] == ["tau = t/t_H"] * 2
    assert all(len(a.get_lines()) == 2 for a in axes)
    assert axes[1].get_yscale() == "log" and axes[1].yaxis_inverted()
    assert [t.get_text() for t in axes[0].get_legend().get_texts()] == ["glide_L2", "glide_L4"]
    x, y = axes[0].get_lines()[1].get_data()
    assert np.allclose(y, cf.upsilon(x, 10.0, 4.0, 0.0, V_O), rtol=CLOSED_FORM_REL)
    assert fig._suptitle.get_text() == "two glides"
    plots.save(fig, two_tables[0].with_suffix(".png"))


def test_trajectory_figure_planet_mode_shows_altitude_and_thrust(tav_fmu, tmp_path):
    md = read_model_description(tav_fmu)
    mission, _ = load_mission(EXAMPLES / "earth_boost_glide.toml", md)
    mission.stop_time = 400.0
    result, _ = run(tav_fmu, mission, md=md)
    fig = plots.trajectory_figure([("earth", result)], x="t")
    assert fig.axes[1].get_ylabel() == "altitude h [km]"
    assert fig.axes[3].get_xlabel() == "t [s]"
    x, h = fig.axes[1].get_lines()[0].get_data()
    assert np.allclose(h, result["h"] / 1e3)
    spans = [p for a in fig.axes for p in a.patches if p.get_gid() == "thrust"]
    assert len(spans) == 4  # the boost (0-300 s) shaded in each panel
    assert [t.get_text() for t in fig.axes[0].get_legend().get_texts()] == ["thrust (eta > 0)"]


def test_plot_command_writes_trajectory_and_corridor(two_tables, tmp_path, capsys):
    out = tmp_path / "traj.png"
    assert tav_main("plot", *two_tables, "-o", out, "--x", "t") == 0
    assert out.read_bytes()[:8] == PNG
    out = tmp_path / "corridor.png"
    assert (
        tav_main(
            "plot",
            "--kind",
            "corridor",
            *two_tables,
            "-o",
            out,
            "--planets",
            "Earth",
            "Mars",
            "--Lambda",
            "2",
            "4",
        )
        == 0
    )
    assert out.read_bytes()[:8] == PNG
    assert tav_main("plot") == 1
    one_line_error(capsys.readouterr().err, "at least one CSV")
    assert tav_main("plot", "--kind", "corridor", "--Lambda", "-1", "-o", out) == 1
    one_line_error(capsys.readouterr().err, "Lambda = -1.0")


def test_corridor_figure_lines_legend_and_axes(two_tables):
    import matplotlib.colors as mcolors

    names = ["Earth", "Mars", "Venus", "Titan"]
    Ls = [1.0, 2.0, 4.0]
    traj = [(p.stem, read_csv(p)) for p in two_tables]
    fig = plots.corridor_figure(names, Ls, trajectories=traj, title="a " * 200)
    (ax,) = fig.axes
    assert ax.get_xlabel() == "upsilon = V/V_H [1]"
    assert ax.get_ylabel().startswith("mu = (p/g)/(m/(C_D S)) [1]")
    assert ax.get_yscale() == "log" and ax.yaxis_inverted()
    v8 = [line for line in ax.get_lines() if (line.get_gid() or "").startswith("V.8")]
    assert len(v8) == len(names) * len(Ls)
    paths = [line for line in ax.get_lines() if (line.get_gid() or "").startswith("trajectory")]
    assert len(paths) == len(traj)
    for gid in ("start", "end"):  # a marker at each end of each trajectory
        assert len([line for line in ax.get_lines() if line.get_gid() == gid]) == len(traj)
    for line in v8:
        _, name, lam = line.get_gid().split()
        v, mu = line.get_data()
        body = planets_.get(name)
        assert np.allclose(v, cf.upsilon_V8(mu, float(lam.split("=")[1]), body.upsilon_o))
        assert v.max() < body.upsilon_o
    # distinguishable: one colour per L/D, none shared with a trajectory
    line_colours = {mcolors.to_hex(line.get_color()) for line in v8}
    assert len(line_colours) == len(Ls)
    path_colours = [mcolors.to_hex(line.get_color()) for line in paths]
    assert len(set(path_colours)) == len(traj) and not line_colours & set(path_colours)
    # direction markers point the way the flight went (tau increases along each glide)
    arrows = [a for a in ax.texts if a.get_gid() == "direction"]
    assert len(arrows) == 3 * len(traj)
    for a in arrows:
        (x1, _), (x0, _) = a.xy, a.xyann
        assert x1 < x0  # a glide loses speed: each arrow points to lower upsilon
    # the legend sits beside the axes, off the data
    assert ax.get_legend() is None and len(fig.legends) == 1
    fig.canvas.draw()
    box = fig.legends[0].get_window_extent()
    assert box.x0 >= ax.get_window_extent().x1
    legend = [t.get_text() for t in fig.legends[0].get_texts()]
    assert legend[:3] == ["V.8, L/D = 1", "V.8, L/D = 2", "V.8, L/D = 4"]
    assert legend[3:7] == [f"{n} (v_o = {planets_.get(n).upsilon_o:.1f})" for n in names]
    assert legend[7] == "upsilon < 3: equilibrium doubtful"
    assert legend[8:] == ["glide_L2", "glide_L4", "start", "end", "direction of flight"]
    # a long title is cut to one line of TITLE_CHARACTERS
    assert len(ax.get_title()) == plots.TITLE_CHARACTERS and ax.get_title().endswith("...")
    # an equilibrium trajectory (dynamics 1: mu from V.7) lies on its own V.8 line
    c = traj[1][1]
    assert np.allclose(c["upsilon"], cf.upsilon_V8(c["mu"], 4.0, V_O), rtol=1e-12)


# --- the default mission (tav run) -------------------------------------------------------------


def test_the_default_missions_figure_shows_altitude_against_range_and_the_start(tav_fmu, tmp_path):
    p = tav("run", "--fmu", tav_fmu, "--output-dir", "out", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert (tmp_path / "out" / "default_mission.png").read_bytes()[:8] == PNG
    t = read_csv(tmp_path / "out" / "default_mission.csv")
    md = read_model_description(tav_fmu)
    m = default_mission(md)
    result, _ = run(tav_fmu, m, md=md)
    assert np.array_equal(result["h"], t["h"])  # the command flew this mission
    fig = plots.mission_figure(result, m)
    ax = fig.axes[0]
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("range D [km]", "altitude h [km]")
    x, y = ax.get_lines()[0].get_data()
    assert np.array_equal(x, result["D"] / 1e3) and np.array_equal(y, result["h"] / 1e3)
    title = fig._suptitle.get_text()
    assert title.startswith(plots.short_title(m.title))
    r0 = result[0]
    assert (
        (f"start: Earth, dynamics 2, V = {r0['V']:.0f} m/s, h = {r0['h'] / 1e3:.1f} km" in title)
        and "V = 2000 m/s" in title
        and "eta = 0.6 until t = 300 s" in title
    )
    assert [a.get_ylabel() for a in fig.axes[1:]] == ["V [km/s]", "theta [deg]", "m/m0"]


# --- closed-form maps (tav map) ----------------------------------------------------------------


def test_contour_figure_panels_labels_and_hatching():
    m = maps.compute(
        np.linspace(0.5, 8, 12),
        [0.0],
        np.linspace(0.5, 19, 30),
        ["Earth", "Mars", "Venus", "Titan"],
    )
    fig = plots.contour_figure(m, "D_glide")
    panels = [a for a in fig.axes if a.get_title()]
    assert [a.get_title() for a in panels] == ["Earth", "Mars", "Venus", "Titan"]
    assert all(a.get_xlabel() == "upsilon_0 = V0/V_H" for a in panels)
    assert all(a.get_ylabel() == "Lambda = L/D" for a in panels)
    gids = [c.get_gid() for a in panels for c in a.collections]
    assert [g for g in gids if g and g.startswith("D_glide")] == [
        "D_glide Earth",
        "D_glide Mars",
        "D_glide Venus",
        "D_glide Titan",
    ]
    assert sum(1 for g in gids if g and g.startswith("breaks")) == 4  # v0 < 3 everywhere
    (cbar,) = [a for a in fig.axes if a.get_ylabel() == "glide range [km]"]
    assert cbar is not None
    vo = [
        line for a in panels for line in a.get_lines() if (line.get_gid() or "").startswith("v_o")
    ]
    assert len(vo) == 3  # Mars, Venus, Titan have v_o inside the upsilon_0 range
    assert [t.get_text() for t in fig.legends[0].get_texts()][0].startswith("equilibrium doubtful")
    with pytest.raises(ValueError, match="eta has 2 values"):
        plots.contour_figure(maps.compute([1, 2], [0, 1], [2, 3]), "D_glide")
    with pytest.raises(ValueError, match="quantity = 'speed'"):
        plots.contour_figure(m, "speed")


def test_the_map_stores_m_and_rad_and_plots_km_and_deg():
    m = maps.compute(np.linspace(1, 8, 6), [0.0], np.linspace(4, 15, 8), ["Earth"])
    for q, scale in (("D_glide", 1e-3), ("theta_0", 180 / np.pi)):
        fig = plots.contour_figure(m, q)
        (cs,) = [c for a in fig.axes for c in a.collections if c.get_gid() == f"{q} Earth"]
        values = m.data[q][0, :, 0, :] * scale
        finite = values[np.isfinite(values)]
        assert cs.levels[0] <= finite.min() and finite.max() <= cs.levels[-1]
        assert cs.levels[-1] < 2 * finite.max() or cs.levels[-1] - finite.max() < 0.2 * np.ptp(
            finite
        )  # the colour scale is in the plotted unit, not the stored one
    assert maps.QUANTITIES["D_glide"][0] == "glide range [km]"
    assert maps.QUANTITIES["theta_0"][0].endswith("[deg]") and maps.UNITS["theta_0"] == "rad"


# --- the V_H study (tav vh) --------------------------------------------------------------------


def test_vh_figure_panels(tav_fmu):
    md = read_model_description(tav_fmu)
    mission, _ = load_mission(EXAMPLES / "earth_boost_glide.toml", md)
    result, _ = run(tav_fmu, mission, md=md)
    s = vh_study.study(result, [300.0])
    fig = plots.vh_figure(s)
    assert [a.get_ylabel() for a in fig.axes[:4]] == [
        "altitude h [km]",
        "V_H [m/s]",
        "log-derivative per tau",
        "|dlnV_H| / |dlnV|",
    ]
    assert len(fig.axes[2].get_lines()) == 2 and fig.axes[3].get_yscale() == "log"
    # the failing stretches are shaded on the ratio's panel, one span each
    spans = [p for p in fig.axes[3].patches]
    assert len(spans) == len(vh_study.intervals(s)) > 0
    (ratio,) = [line for line in fig.axes[3].get_lines() if line.get_label() == "ratio"]
    assert np.array_equal(ratio.get_ydata(), np.maximum(s["ratio"], 1e-3))


# --- an SSP run (tav ssp run) ------------------------------------------------------------------


def test_the_ssp_figure_has_units_and_no_constant_or_repeated_panel(tav_fmu, tmp_path):
    import shutil

    shutil.copyfile(tav_fmu, tmp_path / "TAV.fmu")
    ok(
        tav(
            "ssp",
            "build",
            "--tav",
            "TAV.fmu",
            "--propulsion",
            "Propulsion.fmu",
            "-o",
            "BoostGlide.ssp",
            cwd=tmp_path,
        )
    )
    ok(tav("ssp", "run", "BoostGlide.ssp", "--output-dir", "out", cwd=tmp_path))
    t = read_csv(tmp_path / "out" / "BoostGlide_libcosim.csv")
    columns = [c for c in t if c != "time"]
    rows = [[t["time"][k]] + [t[c][k] for c in columns] for k in range(len(t["time"]))]
    system = read_system(tmp_path / "BoostGlide.ssp")
    fig = plots.ssp_figure(columns, rows, "BoostGlide.ssp (libcosim)", system)
    shown = [a.get_gid() for a in fig.axes if a.get_visible()]
    # left out: the inputs fed by a connection (TAV.eta, Propulsion.mass_ratio and .upsilon
    # repeat the outputs they come from), a constant (TAV.event) and the time axis (TAV.tau)
    assert shown == [
        "TAV.upsilon",
        "TAV.mass_ratio",
        "TAV.Delta",
        "TAV.mu",
        "TAV.theta",
        "TAV.load_factor",
        "Propulsion.eta",
        "Propulsion.cutoff",
        "Propulsion.cutoff_time",
    ]
    assert np.all(t["TAV.event"] == 0) and np.array_equal(t["TAV.tau"], t["time"])
    titles = {a.get_gid(): a.get_title() for a in fig.axes if a.get_visible()}
    assert titles["TAV.theta"] == "TAV.theta [deg]" and titles["TAV.upsilon"] == "TAV.upsilon [1]"
    assert titles["Propulsion.cutoff_time"] == "Propulsion.cutoff_time [tau]"
    theta = [a for a in fig.axes if a.get_gid() == "TAV.theta"][0].get_lines()[0].get_ydata()
    assert np.allclose(theta, np.degrees(t["TAV.theta"]), rtol=1e-15)
    for a in fig.axes:
        if a.get_visible():
            y = a.get_lines()[0].get_ydata()
            assert np.ptp(y) > 0  # no constant panel
    assert "time [tau]" in {a.get_xlabel() for a in fig.axes}
