"""The bank-reversal example through `tav simulate` (dynamics 5, the native FMU) and its figure:
the example's claim (one reversal at 693 s ends the entry 300 km right of its entry ground
track) and what the figure draws, read back from it."""

import math

import numpy as np
import pytest

from tavmodel import planets
from tavtools.plots import ground_track_figure, track_segments
from tavtools.plots.ground_track import great_circle
from tools_harness import EXAMPLES, read_csv, tav_main

EXAMPLE = EXAMPLES / "earth_bank_reversal.toml"


@pytest.fixture(scope="module")
def flown(native_fmu, tmp_path_factory):
    d = tmp_path_factory.mktemp("bank_reversal")
    out, png = d / "ebr.csv", d / "ebr.png"
    assert tav_main("simulate", EXAMPLE, "--fmu", native_fmu, "-o", out, "--plot", png) == 0
    return read_csv(out), png


def test_the_reversal_ends_the_entry_300_km_right_of_its_track(flown):
    """As the example's comment says: at rest (V_rest = 200 m/s) 298.5 km right of the initial
    great circle and 6309 km along it; the bank held +60 degrees to 693 s, -60 after."""
    c, png = flown
    assert c["event"][-1] == 2 and c["V"][-1] == pytest.approx(200.0, rel=1e-12)
    assert c["crossrange"][-1] == pytest.approx(298.5e3, abs=0.1e3)
    assert c["D"][-1] == pytest.approx(6309e3, abs=1e3)
    sigma = np.degrees(c["sigma"])
    t = c["time"]
    assert np.allclose(sigma[(t > 0) & (t <= 693)], 60.0) and np.allclose(sigma[t > 694], -60.0)
    assert c["crossrange"].max() > 500e3  # banked right first, then back
    assert png.stat().st_size < 200_000


def test_the_figure_draws_the_flight(flown):
    c, _ = flown
    fig = ground_track_figure(c, title="x", radius=planets.EARTH.R)
    track_ax = fig.axes[0]
    lines = {ln.get_gid(): ln for ln in track_ax.lines if ln.get_gid()}
    # the ground track is the table's, in degrees (one segment: no wrap here)
    x, y = lines["track"].get_data()
    assert np.array_equal(x, np.degrees(c["longitude"])) and np.array_equal(
        y, np.degrees(c["latitude"])
    )
    # one reversal, marked where the table's bank changes sign
    rx, ry = lines["reversals"].get_data()
    k = int(np.flatnonzero(np.sign(c["sigma"][1:]) != np.sign(c["sigma"][:-1]))[0])
    assert len(rx) == 1 and rx[0] == math.degrees(c["longitude"][k])
    # the great circle starts at the start, along the start's heading
    gx, gy = lines["great-circle"].get_data()
    assert gx[0] == pytest.approx(math.degrees(c["longitude"][0]))
    assert gy[0] == pytest.approx(math.degrees(c["latitude"][0]))
    # dlat/dlon = cos(heading) cos(latitude) / sin(heading) at the start
    h0, lat0 = c["heading"][0], c["latitude"][0]
    slope = math.cos(h0) * math.cos(lat0) / math.sin(h0)
    assert (gy[1] - gy[0]) / (gx[1] - gx[0]) == pytest.approx(slope, rel=1e-2)


def test_the_track_is_cut_where_the_longitude_wraps():
    lon = np.array([170.0, 175.0, 179.0, -178.0, -170.0])
    lat = np.arange(5.0)
    segments = track_segments(lon, lat)
    assert [list(s[0]) for s in segments] == [[170.0, 175.0, 179.0], [-178.0, -170.0]]


def test_a_great_circle_along_the_equator_stays_on_it():
    lon, lat = great_circle(0.0, 0.0, math.pi / 2, math.pi / 2, n=5)
    assert np.allclose(lat, 0.0) and np.allclose(lon, [0.0, 22.5, 45.0, 67.5, 90.0])


BANKED_SWEEP = """
[mission]
planet = "Mars"
dynamics = 5
stop_time = 2000.0
output_interval = 2.0
[parameters]
V_0 = 3300.0
h_0 = 60000.0
latitude_0 = 0.4
heading_0 = 0.8
rotation = 1
gravity = 1
V_rest = 500.0
[[schedule]]
t = 0.0
eta = 0.0
Lambda = 0.6
[sweep]
sigma = [-0.5, 0.0, 0.5]
"""


def test_a_sweep_over_the_bank_reports_the_end_crossrange(native_fmu, tmp_path):
    """The summary's level-5 columns: each point's crossrange, latitude, longitude and heading
    at its end are the library flight's (PlanetFlight flown directly: the native FMU is its
    twin bit for bit, 1e-12 leaves the CSV's round trip); banked right the end lies further
    right of the track, banked left further left (unbanked, the Coriolis acceleration alone
    moves it some 150 km)."""
    from tavmodel import PlanetFlight

    m = tmp_path / "banked.toml"
    m.write_text(BANKED_SWEEP)
    out = tmp_path / "s.csv"
    assert tav_main("sweep", m, "--fmu", native_fmu, "--serial", "-o", out) == 0
    s = read_csv(out)
    assert list(s["sigma"]) == [-0.5, 0.0, 0.5] and all(s["stop"] == "rest")
    for i, sigma in enumerate(s["sigma"]):
        f = PlanetFlight(
            "Mars", dynamics=5, V_0=3300.0, h_0=60e3, latitude_0=0.4, heading_0=0.8,
            rotation=1, gravity=1, V_rest=500.0, Lambda=0.6, sigma=float(sigma),
        )  # fmt: skip
        assert f.advance(2000.0) == "rest"
        for name in ("crossrange", "latitude", "longitude", "heading", "D"):
            assert s[f"{name}_end"][i] == pytest.approx(getattr(f, name), rel=1e-12), name
    x = s["crossrange_end"]
    assert x[1] - x[0] > 1e5 and x[2] - x[1] > 1e5
