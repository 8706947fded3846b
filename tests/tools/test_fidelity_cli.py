"""`tav fidelity MISSION.toml` as a user runs it (a child process): the table's rows against
PlanetFlight flown here, a refused setting as a row, bad input as one line, Ctrl-C keeping the
rows flown, outputs written whole and never over the mission."""

import math
import os
import re
import signal
import subprocess
import time

import numpy as np
import pytest

from tavmodel import planets
from tavmodel.planet_flight import PlanetFlight
from tools_harness import (
    EXAMPLES,
    PNG,
    ROOT,
    TAV,
    comments,
    ok,
    one_line_error,
    read_csv,
    tav,
    write_mission,
)

MARS_EAST = """
[mission]
planet = "Mars"
stop_time = 3000.0
output_interval = 1.0
[parameters]
V_0 = 3400.0
h_0 = 50000.0
ballistic_coefficient = 300.0
V_rest = 1000.0
I_sp = 300.0
rotation = 1
[[schedule]]
t = 0.0
eta = 0.0
Lambda = 0.5
"""

EARTH_LEVELS = """
[mission]
planet = "Earth"
stop_time = 2000.0
output_interval = 1.0
[parameters]
V_0 = 6000.0
h_0 = 80000.0
ballistic_coefficient = 300.0
V_rest = 1000.0
[[schedule]]
t = 0.0
eta = 0.0
Lambda = 0.5
"""

# a boost then a glide: a schedule step between output points, and thrust (mass flow)
EARTH_BOOST = """
[mission]
planet = "Earth"
stop_time = 900.0
output_interval = 2.0
[parameters]
V_0 = 3000.0
h_0 = 40000.0
theta_0 = 0.02
ballistic_coefficient = 400.0
I_sp = 350.0
V_rest = 800.0
[[schedule]]
t = 0.0
eta = 0.4
Lambda = 1.5
[[schedule]]
t = 101.3
eta = 0.0
"""


def fly_directly(planet, dynamics, rotation, atmosphere, params, steps, dt, t_end):
    """The mission flown with PlanetFlight here: (end, time, range, peak decel, peak q, h end),
    peaks sampled at every multiple of dt and at the stop; steps [(t, eta, Lambda)] acting at
    their own times."""
    eta, Lam = steps[0][1], steps[0][2]
    f = PlanetFlight(
        planet,
        dynamics=dynamics,
        rotation=rotation,
        atmosphere=atmosphere,
        eta=eta,
        Lambda=Lam,
        **params,
    )
    peak_a, peak_q = f.mu * f.upsilon**2, f.q
    later = [s for s in steps[1:]]
    k = 0
    while f.reason is None and k * dt < t_end:
        k += 1
        T = min(k * dt, t_end)
        while later and later[0][0] <= T and f.reason is None:
            t_step, e, L = later.pop(0)
            f.advance(t_step)
            if f.reason is None:
                f.set_inputs(e if e is not None else f.eta, L if L is not None else f.Lambda)
        if f.reason is None:
            f.advance(T)
        peak_a, peak_q = max(peak_a, f.mu * f.upsilon**2), max(peak_q, f.q)
    return f.reason or "stop_time", f.t, f.D, peak_a, peak_q, f.h


def row_of(t, level, rotation=0, atmosphere=0):
    i = [
        j
        for j in range(len(t["level"]))
        if t["level"][j] == level
        and t["rotation"][j] == rotation
        and t["atmosphere"][j] == atmosphere
    ]
    assert len(i) == 1
    return i[0]


GLIDE = dict(
    V_0=6000.0, h_0=80e3, theta_0=0.0, ballistic_coefficient=300.0, I_sp=300.0, V_rest=1000.0
)


@pytest.fixture(scope="module")
def earth_example(tmp_path_factory):
    d = tmp_path_factory.mktemp("earth")
    proc = ok(
        tav(
            "fidelity",
            EXAMPLES / "earth_glide_fidelity.toml",
            "-o",
            d / "t.csv",
            "--plot",
            d / "f.png",
            cwd=d,
        )
    )
    return proc, read_csv(d / "t.csv"), d


@pytest.mark.parametrize(
    "level, rotation, atmosphere", [(3, 0, 0), (4, 0, 0), (4, 1, 1), (4, 2, 0)]
)
def test_rows_are_planet_flight_flown_directly(earth_example, level, rotation, atmosphere):
    _, t, _ = earth_example
    i = row_of(t, level, rotation, atmosphere)
    end, time_, D, a, q, h = fly_directly(
        "Earth", level, rotation, atmosphere, GLIDE, [(0.0, 0.0, 0.5)], 0.5, 2000.0
    )
    assert t["end"][i] == end == "rest"
    # the same library, the same floats: only the CSV's repr round trip in between
    for name, want in (
        ("time", time_),
        ("range", D),
        ("peak_deceleration", a),
        ("peak_q", q),
        ("end_altitude", h),
    ):
        assert t[name][i] == pytest.approx(want, rel=1e-12, abs=0), name


def test_every_level_and_setting_is_a_row_with_differences_from_the_reference(earth_example):
    proc, t, d = earth_example
    assert list(t["level"]) == [1, 2, 3] + [4] * 6 + [5] * 2
    assert [(r, a) for r, a in zip(t["rotation"][3:], t["atmosphere"][3:])] == [
        (0, 0),
        (1, 0),
        (2, 0),
        (0, 1),
        (1, 1),
        (2, 1),
        (1, 1),
        (1, 1),
    ]
    assert [s.split(", ")[-1] for s in t["setting"][-2:]] == ["inverse-square", "J2"]
    ref = row_of(t, 4, 0, 1)  # the highest: standard atmosphere, the mission's rotation 0
    assert "(reference)" in t["setting"][ref]
    assert "reference (the highest planar level): dynamics 4" in proc.stdout
    assert "standard atmosphere, non-rotating" in proc.stdout
    assert "peaks sampled every 0.5 s" in proc.stdout
    for i in range(len(t["level"])):
        for name in ("time", "range", "peak_deceleration", "peak_q"):
            assert t[f"d_{name}"][i] == pytest.approx(
                100.0 * (t[name][i] / t[name][ref] - 1.0), rel=1e-12, abs=1e-12
            )
        assert t["d_end_altitude"][i] == pytest.approx(
            t["end_altitude"][i] - t["end_altitude"][ref], abs=1e-9
        )
    units = comments(d / "t.csv")["units"]
    assert units["time"] == "s" and units["range"] == "m" and units["peak_q"] == "Pa"
    assert units["d_time"] == "%" and units["d_end_altitude"] == "m"
    assert comments(d / "t.csv")["status"] == "complete"
    assert (d / "f.png").read_bytes()[:8] == PNG


def test_level_5_rows_along_the_equator_are_level_4_east_and_j2_moves_them(earth_example):
    """The mission starts on the equator due east (latitude_0, heading_0 at their defaults):
    level 5 without J2 flies level 4's rotating standard case, to 1e-9 (7 states against 5 at
    rtol 1e-12); with J2 the Earth's oblateness (a stronger pull on the equator, 1 + 1.5 J2)
    shortens the glide by some 0.1 to 1 %."""
    _, t, _ = earth_example
    four, five, j2 = row_of(t, 4, 1, 1), len(t["level"]) - 2, len(t["level"]) - 1
    for name in ("time", "range", "peak_deceleration", "peak_q", "end_altitude"):
        assert t[name][five] == pytest.approx(t[name][four], rel=1e-9), name
    assert -0.01 < t["range"][j2] / t["range"][five] - 1 < -0.001


def test_a_bank_schedule_acts_at_level_5_only(tmp_path):
    """A mission that banks: levels 1-4 fly lift up (as the same mission without the bank),
    level 5 turns off its track, so its downrange is shorter."""
    rows = {}
    for name, extra in (("flat", ""), ("banked", "sigma = 0.8\n")):
        m = write_mission(
            tmp_path,
            EARTH_LEVELS.replace("Lambda = 0.5\n", "Lambda = 0.5\n" + extra),
            name=f"{name}.toml",
        )
        ok(tav("fidelity", m, "-o", f"{name}.csv", cwd=tmp_path))
        rows[name] = read_csv(tmp_path / f"{name}.csv")
    flat, banked = rows["flat"], rows["banked"]
    n = len(flat["level"])
    assert list(flat["range"][: n - 2]) == list(banked["range"][: n - 2])
    assert banked["range"][-1] < 0.99 * flat["range"][-1]


def test_levels_differ_beyond_the_sampling(earth_example):
    # the comparison can fail: level 3 and level 4 over the same isothermal air differ by more
    # than the 0.5 s sampling can explain (docs/fidelity.md: 2.2 % in time)
    _, t, _ = earth_example
    t3, t4 = t["time"][row_of(t, 3)], t["time"][row_of(t, 4)]
    assert 0.015 < (t4 - t3) / t4 < 0.03


def test_a_refused_setting_is_a_row_saying_why(tmp_path):
    m = write_mission(tmp_path, MARS_EAST)
    proc = ok(tav("fidelity", m, "-o", "t.csv", cwd=tmp_path))
    t = read_csv(tmp_path / "t.csv")
    refused = [i for i in range(len(t["end"])) if t["end"][i] == "refused"]
    # due east at level 4, and level 5 on the equator due east (its default start), rotating
    assert [(t["level"][i], t["rotation"][i], t["atmosphere"][i]) for i in refused] == [
        (4, 1, 0),
        (4, 1, 1),
        (5, 1, 1),
        (5, 1, 1),
    ]
    for i in refused:
        assert "V_0 = 3400.0" in t["note"][i] and "circular speed" in t["note"][i]
        assert math.isnan(t["time"][i]) and math.isnan(t["d_time"][i])
    # the mission's rotation 1 makes the refused setting the reference: no differences
    assert "refused at the start, so no differences" in proc.stdout
    assert all(math.isnan(x) for x in t["d_range"])
    assert "refused: V_0 = 3400.0 m/s" in proc.stdout
    flown = [i for i in range(len(t["end"])) if t["end"][i] != "refused"]
    assert len(flown) == 7 and all(t["end"][i] == "rest" for i in flown)


def test_a_schedule_with_thrust_between_output_points(tmp_path):
    m = write_mission(tmp_path, EARTH_BOOST)
    ok(tav("fidelity", m, "-o", "t.csv", cwd=tmp_path))
    t = read_csv(tmp_path / "t.csv")
    params = dict(
        V_0=3000.0, h_0=40e3, theta_0=0.02, ballistic_coefficient=400.0, I_sp=350.0, V_rest=800.0
    )
    for level, rotation, atmosphere in ((2, 0, 0), (3, 0, 0), (4, 1, 1)):
        i = row_of(t, level, rotation, atmosphere)
        want = fly_directly(
            "Earth",
            level,
            rotation,
            atmosphere,
            params,
            [(0.0, 0.4, 1.5), (101.3, 0.0, None)],
            2.0,
            900.0,
        )
        assert t["end"][i] == want[0]
        got = [t[n][i] for n in ("time", "range", "peak_deceleration", "peak_q", "end_altitude")]
        np.testing.assert_allclose(got, want[1:], rtol=1e-12, atol=0)


@pytest.mark.parametrize(
    "text, words",
    [
        (MARS_EAST.replace('planet = "Mars"', "planet = 0"), ["planet = 0", "non-dimensional"]),
        (MARS_EAST.replace("rotation = 1", "rotation = 3"), ["rotation = 3", "[0, 2]"]),
        (MARS_EAST.replace("V_rest = 1000.0", "V_rest = 5000.0"), ["upsilon_rest", "valid range"]),
        (MARS_EAST.replace("V_0 = 3400.0", "V_0 = 9000.0"), ["V_0 = 9000.0", "orbital speed"]),
        (MARS_EAST.replace("stop_time = 3000.0\n", ""), ["no stop_time"]),
        (MARS_EAST.replace("h_0 =", "h_00 ="), ["h_00", "did you mean"]),
        ("[mission\n", ["not valid TOML"]),
    ],
    ids=["planet-0", "rotation", "V_rest", "V_0", "stop_time", "unknown", "toml"],
)
def test_bad_input_is_one_line_and_writes_nothing(tmp_path, text, words):
    m = write_mission(tmp_path, text)
    (tmp_path / "t.csv").write_text("the previous table\n")
    proc = tav("fidelity", m, "-o", "t.csv", "--plot", "f.png", cwd=tmp_path)
    one_line_error(proc, *words, prefix="tav fidelity: error")
    assert (tmp_path / "t.csv").read_text() == "the previous table\n"
    assert sorted(os.listdir(tmp_path)) == ["mission.toml", "t.csv"]


def test_outputs_never_overwrite_the_mission(tmp_path):
    m = write_mission(tmp_path, MARS_EAST, name="m.csv")
    before = m.read_bytes()
    proc = tav("fidelity", m, "-o", m, cwd=tmp_path)
    one_line_error(proc, "input of this command", prefix="tav fidelity: error")
    assert m.read_bytes() == before
    proc = tav("fidelity", write_mission(tmp_path, MARS_EAST), "-o", "t.txt", cwd=tmp_path)
    one_line_error(proc, ".csv", prefix="tav fidelity: error")


def test_the_rows_bound_is_checked_before_the_work(tmp_path):
    m = write_mission(
        tmp_path, MARS_EAST.replace("output_interval = 1.0", "output_interval = 0.01")
    )
    proc = tav("fidelity", m, "-o", "t.csv", cwd=tmp_path)
    one_line_error(proc, "levels", "--limit rows=", prefix="tav fidelity: error")


def test_ctrl_c_keeps_the_levels_flown(tmp_path):
    # sampled every 2 ms, each level takes seconds: interrupt after the first is written
    m = write_mission(
        tmp_path,
        MARS_EAST.replace("output_interval = 1.0", "output_interval = 0.002").replace(
            "rotation = 1", "rotation = 0"
        ),
    )
    (tmp_path / "t.csv").write_text("the previous table\n")
    proc = subprocess.Popen(
        [TAV, "fidelity", str(m), "-o", "t.csv", "--limit", "rows=20000000"],
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    seen = []
    end = time.monotonic() + 240
    while time.monotonic() < end:
        line = proc.stdout.readline()
        assert line, f"exited early: {seen} {proc.stderr.read()}"
        seen.append(line)
        if line.startswith("  flown level 2"):
            break
    os.killpg(proc.pid, signal.SIGINT)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert [x for x in err.splitlines() if x.strip()] == ["tav fidelity: interrupted"]
    meta = comments(tmp_path / "t.csv")
    t = read_csv(tmp_path / "t.csv")
    n = len(t["level"])
    assert 2 <= n < 11
    assert meta["status"] == f"partial: interrupted (SIGINT) after {n} of 11 levels"
    assert list(t["level"][:2]) == [1, 2] and all(e == "rest" for e in t["end"])
    assert sorted(os.listdir(tmp_path)) == ["mission.toml", "t.csv"]


def test_the_figure_draws_every_level_and_the_differences():
    from tavtools import fidelity as fd
    from tavtools.plots import fidelity_figure

    mission = fd.load(EXAMPLES / "mars_glide_fidelity.toml")
    planet = planets.MARS
    rows = [fd.fly(planet, mission, s) for s in fd.settings(planet)]
    ref = fd.find(rows, fd.reference(planet, mission))
    fig = fidelity_figure(rows, ref)
    ax_hv, ax_hd, ax_d = fig.axes
    labels = [r.setting.label + (" (reference)" if r is ref else "") for r in rows]
    assert [ln.get_gid() for ln in ax_hv.get_lines()] == labels
    assert [ln.get_gid() for ln in ax_hd.get_lines()] == labels
    bars = [p for p in ax_d.patches if p.get_gid() == "d_range"]
    d = fd.differences(rows, ref)
    want = [x["range"] for r, x in zip(rows, d) if r is not ref]
    np.testing.assert_allclose([b.get_height() for b in bars], want, rtol=1e-12)
    # the curves start at the mission's start: level 3 and 4 at h_0 (level 3's pressure
    # altitude of mu_0 is h_0 by III.9), levels 1 and 2 on their equilibrium glide above it
    for r in rows:
        assert r.curves["V"][0] == pytest.approx(3200.0, rel=1e-12)
        if r.setting.dynamics >= 3:
            assert r.curves["h"][0] == pytest.approx(50.0e3, rel=1e-12)


# -- docs/fidelity.md cannot drift from the command ------------------------------------------------

NUMBER = re.compile(r"[-+]?\d+(?:\.(\d+))?")


def _table_after(lines, marker):
    i = lines.index(marker) + 1
    out = []
    while i < len(lines) and lines[i].startswith("|"):
        out.append(lines[i])
        i += 1
    return out


def _cells_agree(doc, run):
    """Same words, and every number within one unit of its last printed digit."""
    assert NUMBER.sub("#", doc) == NUMBER.sub("#", run), (doc, run)
    for d, r in zip(NUMBER.finditer(doc), NUMBER.finditer(run)):
        unit = 10.0 ** -len(d.group(1) or "")
        assert abs(float(d.group(0)) - float(r.group(0))) <= unit * (1 + 1e-9), (doc, run)


@pytest.mark.parametrize("example", ["earth_glide_fidelity", "mars_glide_fidelity"])
def test_the_docs_tables_are_the_commands_output(tmp_path, example):
    proc = ok(tav("fidelity", EXAMPLES / f"{example}.toml", "-o", "t.csv", cwd=tmp_path))
    run = [x for x in proc.stdout.splitlines() if x.startswith("|")]
    page = (ROOT / "docs" / "fidelity.md").read_text().splitlines()
    doc = _table_after(page, f"<!-- tav fidelity examples/{example}.toml -->")
    assert len(doc) == len(run) == 13
    for d, r in zip(doc, run):
        _cells_agree(d, r)


def test_a_planet_without_a_standard_atmosphere_is_compared_over_its_isothermal_one():
    import dataclasses

    from tavtools import fidelity as fd

    flatland = dataclasses.replace(planets.EARTH, name="Flatland", standard="")
    got = [(s.dynamics, s.rotation, s.atmosphere) for s in fd.settings(flatland)]
    assert (
        got == [(1, 0, 0), (2, 0, 0), (3, 0, 0), (4, 0, 0), (4, 1, 0), (4, 2, 0)] + [(5, 1, 0)] * 2
    )
    mission = fd.load(EXAMPLES / "earth_glide_fidelity.toml")
    assert fd.reference(flatland, mission) == fd.Setting(4, 0, 0)
    assert fd.reference(planets.EARTH, mission) == fd.Setting(4, 0, 1)


def test_what_chooses_nothing_is_reported_as_unused(tmp_path):
    m = write_mission(
        tmp_path,
        MARS_EAST.replace(
            "[parameters]", "[parameters]\ndynamics = 3\natmosphere = 0\nupsilon_0 = 5.0"
        ),
    )
    proc = ok(tav("fidelity", m, "-o", "t.csv", cwd=tmp_path))
    line = [x for x in proc.stdout.splitlines() if x.startswith("not used here")]
    assert line == [
        "not used here (every level and atmosphere is flown): dynamics, atmosphere, upsilon_0"
    ]
