"""Closed-form maps (tavtools.maps): the columns against tavmodel.closed_forms point by point,
the peak load factor against the FMU, the validity flags, the throughput, the map's table (CSV,
Parquet) and `tav map` end to end. The contour plots are in test_figures.py."""

import time

import numpy as np
import pytest

from tavmodel import closed_forms as cf
from tavmodel import equations as eq
from tavmodel import planets
from tavtools import maps, tables
from tavtools.mission import Mission
from tavtools.model_description import read_model_description
from tavtools.simulate import run
from tools_harness import PNG, comments, read_csv, tav_main

LAMBDA = [0.5, 1.0, 2.5, 4.0, 8.0]
ETA = [0.0, 0.2, 0.4, 0.6, 1.5]  # glides, weak thrust (L eta < 1), neutral (2.5 x 0.4), boosts
V0 = [0.5, 2.0, 5.0, 7.5, 12.0, 15.0, 19.0]
BODIES = ["Earth", "Mars", "Titan", 19.4]


@pytest.fixture(scope="module")
def grid():
    return maps.compute(LAMBDA, ETA, V0, BODIES)


def test_columns_equal_the_closed_forms_point_by_point(grid):
    t = grid.table()
    assert len(t["Lambda"]) == grid.size == 4 * 5 * 5 * 7
    ok = t["applicable"]
    assert np.array_equal(ok, t["upsilon_0"] < t["upsilon_o"])
    a = [np.atleast_1d(t[k][ok]) for k in ("upsilon_0", "Lambda", "eta", "upsilon_o")]
    with np.errstate(all="ignore"):
        assert np.array_equal(t["tau_orbit"][ok], cf.time_to_orbit(*a))
        assert np.array_equal(t["tau_rest"][ok], cf.time_to_rest(*a))
        assert np.allclose(t["Delta_orbit"][ok], cf.distance_to_orbit(*a), rtol=1e-13)
        assert np.allclose(t["Delta_glide"][ok], cf.glide_range(*a), rtol=1e-13)
        assert np.array_equal(t["theta_0"][ok], cf.theta_V14(a[0], a[2], a[1], a[3]))
    for k in ("tau_orbit", "Delta_glide", "peak_load_factor", "theta_0"):
        assert np.all(np.isnan(t[k][~ok]))
    # the regimes are all there: orbit only, rest only, both never (steady), inf not NaN
    both = np.isfinite(t["tau_orbit"][ok]) & np.isfinite(t["tau_rest"][ok])
    assert not both.any()
    assert np.isfinite(t["tau_orbit"][ok]).any() and np.isfinite(t["tau_rest"][ok]).any()
    assert not np.isnan(t["tau_orbit"][ok]).any()
    # Eggers' glide range for eta = 0 [VII.7]
    g = ok & (t["eta"] == 0)
    eggers = (
        -0.5
        * t["Lambda"][g]
        * t["upsilon_o"][g] ** 2
        * np.log1p(-((t["upsilon_0"][g] / t["upsilon_o"][g]) ** 2))
    )
    assert np.allclose(t["Delta_glide"][g], eggers, rtol=1e-12)


def test_dimensional_columns_use_the_planet_scales(grid):
    t = grid.table()
    for name, body in (("Earth", planets.EARTH), ("Mars", planets.MARS)):
        sel = (t["planet"] == name) & t["applicable"]
        assert np.all(t["upsilon_o"][sel] == body.upsilon_o)
        with np.errstate(invalid="ignore"):
            assert np.allclose(t["t_orbit"][sel], t["tau_orbit"][sel] * body.t_H, equal_nan=True)
            assert np.allclose(
                t["D_glide"][sel], t["Delta_glide"][sel] * 2 * body.H, equal_nan=True
            )
    bare = t["planet"] == "upsilon_o=19.4"
    assert np.all(np.isnan(t["t_orbit"][bare])) and np.all(np.isnan(t["D_glide"][bare]))
    assert np.isfinite(t["tau_rest"][bare & t["applicable"] & (t["eta"] == 0)]).all()


def test_peak_load_factor(grid):
    t = grid.table()
    ok = t["applicable"]
    L, v0, vo = t["Lambda"][ok], t["upsilon_0"][ok], t["upsilon_o"][ok]
    glide = np.isfinite(t["tau_rest"][ok])
    n = t["peak_load_factor"][ok]
    # load factor = mu v^2 sqrt(1+L^2), mu from V.7 = (1-u) sqrt(1+L^2)/L: largest at the lowest u
    assert np.allclose(n[glide], np.sqrt(1 + L[glide] ** 2) / L[glide], rtol=1e-15)
    u0 = (v0 / vo) ** 2
    assert np.allclose(
        n[~glide], (1 - u0[~glide]) * np.sqrt(1 + L[~glide] ** 2) / L[~glide], rtol=1e-12
    )


@pytest.mark.parametrize("eta, v0", [(0.0, 12.0), (0.6, 6.0)])
def test_peak_load_factor_against_the_fmu(tav_fmu, eta, v0):
    """The FMU (dynamics 1) flown to rest or orbit: its largest load_factor output is the map's
    peak (at rest the FMU stops at upsilon_rest = 0.01, so u there is 2.7e-7)."""
    md = read_model_description(tav_fmu)
    m = Mission(
        parameters={"planet": 0, "dynamics": 1, "upsilon_0": v0},
        constants={"eta": eta, "Lambda": 3.0},
        stop_time=200.0,
        output_interval=0.5,
    )
    result, _ = run(tav_fmu, m, md=md)
    assert result["event"][-1] == (2 if eta == 0 else 1)
    peak = maps.compute([3.0], [eta], [v0], [19.4]).data["peak_load_factor"].item()
    assert np.max(result["load_factor"]) == pytest.approx(peak, rel=1e-6)


def test_validity_flags(grid):
    t = grid.table()
    ok = t["applicable"]
    th = t["theta_0"]
    assert np.array_equal(t["breaks_theta"], ok & (np.abs(np.nan_to_num(th)) > 0.1))
    assert np.array_equal(t["breaks_upsilon"], ok & (t["upsilon_0"] < 3.0))
    assert np.array_equal(t["equilibrium_ok"], ok & ~t["breaks_theta"] & ~t["breaks_upsilon"])
    # a low-speed glide at L/D = 2.5: theta = -1/(L (1 + v^2)) = -0.08 at v = 2 (small) but
    # v < 3; at L/D = 0.5, v = 5: theta = -0.077 and v is large: fine
    one = maps.compute([2.5, 0.5], [0.0], [2.0, 5.0], ["Earth"])
    assert one.data["breaks_theta"].tolist() == [[[[False, False]], [[True, False]]]]
    assert one.data["breaks_upsilon"][0, :, 0].tolist() == [[True, False], [True, False]]
    # V.11 with i_sp instead of V.14
    m = maps.compute([4.0], [0.5], [10.0], ["Earth"], i_sp=10.0)
    e = planets.EARTH
    assert m.data["theta_0"].item() == eq.theta_V11(10.0, 0.5, 4.0, e.upsilon_o, 10.0, e.g_ratio)
    # the limits are arguments
    m = maps.compute([4.0], [0.0], [2.0], ["Earth"], theta_limit=0.01, upsilon_limit=1.0)
    assert m.data["breaks_theta"].item() and not m.data["breaks_upsilon"].item()


def test_throughput(capsys):
    n, rate = maps.throughput(1_000_000, repeat=3)
    with capsys.disabled():
        print(f"\n  closed-form map: {n} grid points, {rate:.3g} points/s (best of 3)")
    assert n >= 1_000_000
    assert rate > 2e5  # the target is >= 1e6/s; a loose floor for noisy CI machines


def test_bad_axes_name_the_argument():
    with pytest.raises(ValueError, match=r"Lambda = -1.0 is outside the valid range"):
        maps.compute([-1.0, 2.0], [0.0], [5.0])
    with pytest.raises(ValueError, match=r"eta = -0.5"):
        maps.compute([2.0], [-0.5], [5.0])
    with pytest.raises(ValueError, match=r"planet = 'Pluto'"):
        maps.compute([2.0], [0.0], [5.0], ["Pluto"])
    with pytest.raises(ValueError, match=r"--eta = '1:x:3'"):
        maps.parse_values("--eta", "1:x:3")
    assert maps.parse_values("--Lambda", "1:3:3").tolist() == [1.0, 2.0, 3.0]
    assert maps.parse_values("--Lambda", "1,4").tolist() == [1.0, 4.0]


def test_table_round_trip(grid, tmp_path):
    t = grid.table()
    path = tables.write(t, tmp_path / "map.csv", units=maps.UNITS)
    back = read_csv(path)
    assert comments(path)["units"] == {k: maps.UNITS[k] for k in t}
    for k in ("Lambda", "upsilon_0", "tau_orbit", "D_glide", "peak_load_factor"):
        assert np.array_equal(back[k], t[k], equal_nan=True)
    assert np.array_equal(back["equilibrium_ok"], t["equilibrium_ok"].astype(float))
    assert back["planet"].tolist() == t["planet"].tolist()
    try:
        import pyarrow.parquet as pq
    except ImportError:
        with pytest.raises(ValueError, match="pyarrow"):
            tables.write(t, tmp_path / "map.parquet", units=maps.UNITS)
    else:
        path = tables.write(t, tmp_path / "map.parquet", units=maps.UNITS)
        p = pq.read_table(path)
        assert np.array_equal(p.column("D_glide").to_numpy(), t["D_glide"], equal_nan=True)
        assert p.schema.metadata[b"unit:D_glide"] == b"m"
    with pytest.raises(ValueError, match=r"\.csv or \.parquet"):
        tables.write(t, tmp_path / "map.xlsx")


def test_map_command_end_to_end(tmp_path, capsys):
    out, png = tmp_path / "m.csv", tmp_path / "m.png"
    assert (
        tav_main(
            "map",
            "--planet",
            "Earth",
            "Mars",
            "--Lambda",
            "1:8:8",
            "--eta",
            "0.6",
            "--upsilon-0",
            "1:12:12",
            "-o",
            out,
            "--plot",
            png,
            "--quantity",
            "t_orbit",
        )
        == 0
    )
    text = capsys.readouterr().out
    assert "192 grid points" in text and "points/s" in text
    t = read_csv(out)
    assert len(t["Lambda"]) == 192 and set(t["planet"]) == {"Earth", "Mars"}
    assert png.read_bytes()[:8] == PNG
    start = time.perf_counter()
    assert tav_main("map", "--Lambda", "0:4:5", "-o", out) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["tav map: error: Lambda = 0.0 is outside the valid range (0, inf)"]
    assert time.perf_counter() - start < 5
