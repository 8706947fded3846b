"""tav montecarlo: the draws (moments against each declared distribution), their seeding, the
per-sample table against `tav simulate` flights, the statistics against numpy, serial against
2 workers, resume, bad input, and the figure's data.

Tolerances: a sample mean of N draws lies within 4 standard errors of the true mean with
probability 1 - 6e-5 (and the draws are fixed by the seed, so a pass is no luck that can turn);
the standard deviation's standard error is sigma/sqrt(2(N-1)) for a normal, and for the other
shapes sqrt((m4 - sigma^4)/(4 N sigma^2)) from the fourth central moment.
"""

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy import stats as sps

from tavtools.montecarlo import Dispersion, Samples, uniforms
from tavtools.tables import read_table

TAV = str(Path(sys.executable).parent / "tav")
N = 10_000

MISSION = """
[mission]
title = "Mars entry"
planet = "Mars"
dynamics = 3
stop_time = 3000.0
output_interval = 1.0

[parameters]
V_0 = 3300.0
h_0 = 60000.0
theta_0 = -0.1
ballistic_coefficient = 200.0

[[schedule]]
t = 0.0
eta = 0.0
Lambda = 0.3

[dispersions]
"""
DISPERSIONS = """density_scale = { distribution = "lognormal", sigma = 0.1 }
V_0 = { distribution = "normal", sigma = 20.0 }
theta_0 = { distribution = "uniform", low = -0.11, high = -0.09 }
"""


def _within(x, mean, se, k=4.0):
    assert abs(x - mean) <= k * se, (x, mean, se)


def _moments_ok(x, mean, var, m4):
    n = len(x)
    _within(np.mean(x), mean, math.sqrt(var / n))
    sd = math.sqrt(var)
    _within(np.std(x, ddof=1), sd, math.sqrt((m4 - var**2) / (4 * n * var)))


def test_normal_draws_have_the_declared_moments():
    d = Dispersion("V_0", "normal", center=3000.0, sigma=30.0)
    x = d.draw(uniforms(7, "V_0", N))
    _moments_ok(x, 3000.0, 900.0, 3 * 900.0**2)


def test_uniform_draws_have_the_declared_moments():
    d = Dispersion("theta_0", "uniform", low=-0.11, high=-0.09)
    x = d.draw(uniforms(7, "theta_0", N))
    w = 0.02
    _moments_ok(x, -0.1, w**2 / 12, w**4 / 80)
    assert x.min() >= -0.11 and x.max() <= -0.09


def test_lognormal_draws_have_the_declared_median_and_log_sigma():
    d = Dispersion("density_scale", "lognormal", center=1.0, sigma=0.2)
    x = d.draw(uniforms(7, "density_scale", N))
    _moments_ok(np.log(x), 0.0, 0.04, 3 * 0.04**2)
    m, v = sps.lognorm.stats(0.2, moments="mv")
    _within(np.mean(x), float(m), math.sqrt(float(v) / N))


def test_truncated_normal_draws_follow_the_truncated_distribution():
    d = Dispersion("Lambda", "normal", center=1.0, sigma=0.1, truncate=(0.95, 1.2), factor=True)
    x = d.draw(uniforms(3, "Lambda", N))
    assert x.min() >= 0.95 and x.max() <= 1.2
    t = sps.truncnorm((0.95 - 1.0) / 0.1, (1.2 - 1.0) / 0.1, loc=1.0, scale=0.1)
    m, v = t.stats(moments="mv")
    _within(np.mean(x), float(m), math.sqrt(float(v) / N))
    # the fraction below the median of the truncated law is one half
    _within(np.mean(x < t.median()), 0.5, math.sqrt(0.25 / N))


def test_a_sample_depends_on_the_seed_and_its_index_only():
    ds = [
        Dispersion("V_0", "normal", center=3000.0, sigma=30.0, nominal=3000.0),
        Dispersion("h_0", "uniform", low=1.0, high=2.0, nominal=1.5),
    ]
    a, b = Samples(ds, 5, 50), Samples(ds, 5, 30)
    assert a.values[0][:31] == b.values[0] and a.values[1][:31] == b.values[1]
    assert a.values[0][0] == 3000.0 and a.values[1][0] == 1.5  # sample 0: the nominal
    assert Samples(ds, 6, 30).values[0][1:] != b.values[0][1:]
    # another dispersion added (first) leaves the draws of the others as they were
    more = Samples([Dispersion("I_sp", "normal", center=400.0, sigma=5.0)] + ds, 5, 30)
    assert more.values[1] == b.values[0] and more.values[2] == b.values[1]


# -- the command ----------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def mission(tmp_path_factory):
    p = tmp_path_factory.mktemp("mc") / "mars_entry.toml"
    p.write_text(MISSION + DISPERSIONS)
    return p


def _tav(*args, cwd):
    return subprocess.run([TAV, *map(str, args)], capture_output=True, text=True, cwd=cwd)


@pytest.fixture(scope="module")
def serial_run(mission, native_fmu, tmp_path_factory):
    work = tmp_path_factory.mktemp("serial")
    p = _tav(
        "montecarlo", mission, "--fmu", native_fmu, "-n", 60, "--seed", 11, "--serial",
        "-o", "mc.csv", "--stats", "stats.csv", "--plot", "mc.png", "--no-progress", cwd=work,
    )  # fmt: skip
    assert p.returncode == 0, p.stderr
    return work, p


def test_the_stats_are_numpy_s_of_the_table(serial_run):
    work, p = serial_run
    t = read_table(work / "mc.csv")
    s = read_table(work / "stats.csv")
    assert len(t["sample"]) == 61 and list(t["sample"]) == list(range(61))
    ok = (t["status"] == "ok") & (t["sample"] >= 1)
    for j, col in enumerate(s["column"]):
        if col.startswith("count:"):
            continue
        x = t[col][ok]

        def f(key):
            return float(s[key][j])  # the count rows leave these columns empty: text

        assert f("n") == len(x)
        assert f("mean") == np.mean(x)
        for q in (0.135, 2.275, 50.0, 97.725, 99.865):
            assert f(f"p{q:g}") == np.percentile(x, q)
        assert f("se_mean") == pytest.approx(np.std(x, ddof=1) / math.sqrt(len(x)), rel=1e-12)
    counts = {c[6:]: float(n) for c, n in zip(s["column"], s["n"]) if c.startswith("count:")}
    assert counts["samples"] == 60 and counts["refused"] == 0
    assert counts["ground"] == np.sum(t["stop"][1:] == "ground")
    assert "se" in p.stdout and "p99.865" in p.stdout  # the table printed, standard errors too


@pytest.mark.parametrize("sample", [0, 17, 42])
def test_a_sample_re_flown_alone_gives_its_row_bit_for_bit(serial_run, mission, native_fmu, sample):
    work, _ = serial_run
    t = read_table(work / "mc.csv")
    i = list(t["sample"]).index(sample)
    values = []
    for name in ("density_scale", "V_0", "theta_0"):
        values += [name, repr(float(t[name][i]))]
    plain = mission.parent / "plain.toml"
    plain.write_text(MISSION.replace("[dispersions]\n", ""))
    out = work / f"alone{sample}.csv"
    p = _tav("simulate", plain, "--fmu", native_fmu, "--start-values", *values, "-o", out, cwd=work)
    assert p.returncode == 0, p.stderr
    r = read_table(out)
    assert r["event_time"][-1] == t["t_end"][i]
    for k in ("V", "h", "D", "mu", "upsilon"):
        assert r[k][-1] == t[f"{k}_end"][i], k
    assert np.max(r["load_factor"]) == t["max_load_factor"][i]
    assert np.max(r["q"]) == t["max_q"][i]


def test_two_workers_give_the_serial_table(serial_run, mission, native_fmu, tmp_path):
    work, _ = serial_run
    p = _tav(
        "montecarlo", mission, "--fmu", native_fmu, "-n", 60, "--seed", 11, "--workers", 2,
        "-o", "mc2.csv", "--no-progress", cwd=tmp_path,
    )  # fmt: skip
    assert p.returncode == 0, p.stderr
    a, b = read_table(work / "mc.csv"), read_table(tmp_path / "mc2.csv")
    for k in a:
        if k != "seconds":
            assert np.array_equal(a[k], b[k]), k


def test_resume_flies_only_the_missing_samples(serial_run, mission, native_fmu, tmp_path):
    work, _ = serial_run
    lines = (work / "mc.csv").read_text().splitlines(keepends=True)
    partial = tmp_path / "partial.csv"
    partial.write_text("".join(lines[:-20]))  # the last 20 samples missing
    p = _tav(
        "montecarlo", mission, "--fmu", native_fmu, "-n", 60, "--seed", 11, "--serial",
        "--resume", partial, "-o", "done.csv", "--no-progress", cwd=tmp_path,
    )  # fmt: skip
    assert p.returncode == 0, p.stderr
    assert "20 of 20 flights" in p.stdout
    a, b = read_table(work / "mc.csv"), read_table(tmp_path / "done.csv")
    for k in a:
        if k != "seconds":
            assert np.array_equal(a[k], b[k]), k
    other = _tav(
        "montecarlo", mission, "--fmu", native_fmu, "-n", 60, "--seed", 12, "--serial",
        "--resume", partial, "-o", "other.csv", "--no-progress", cwd=tmp_path,
    )  # fmt: skip
    assert other.returncode != 0 and "another sweep" in other.stderr
    assert not (tmp_path / "other.csv").exists()


def test_a_sample_outside_the_fmu_s_range_is_a_row_with_the_reason(mission, native_fmu, tmp_path):
    m = tmp_path / "wide.toml"
    m.write_text(MISSION + 'V_0 = { distribution = "normal", sigma = 200.0 }\n')
    p = _tav(
        "montecarlo", m, "--fmu", native_fmu, "-n", 200, "--serial", "-o", "w.csv",
        "--stats", "s.csv", "--no-progress", cwd=tmp_path,
    )  # fmt: skip
    assert p.returncode == 0, p.stderr
    t = read_table(tmp_path / "w.csv")
    bad = t["status"] != "ok"
    assert bad.any() and np.all(t["V_0"][bad] >= 3554.0)  # above Mars's orbital speed
    assert all("V_0 = " in s and "orbital speed" in s for s in t["status"][bad])
    s = read_table(tmp_path / "s.csv")
    counts = {c[6:]: float(n) for c, n in zip(s["column"], s["n"]) if c.startswith("count:")}
    assert counts["refused"] == bad.sum()
    assert float(s["n"][list(s["column"]).index("D_end")]) == 200 - bad.sum()
    assert "refused" in p.stderr


BAD = [
    ('densty_scale = { distribution = "lognormal", sigma = 0.1 }', "density_scale"),
    ('V_0 = { distribution = "gamma", sigma = 1.0 }', "not one of normal, uniform, lognormal"),
    ('V_0 = { distribution = "normal", sigma = 0.0 }', "sigma = 0.0 is outside"),
    ('theta_0 = { distribution = "uniform", low = 0.1, high = 0.1 }', "low = 0.1 is not below"),
    ('V_0 = { distribution = "normal", sigma = 9.0, truncate = [-10.0, 4000.0] }', "-10.0"),
    ('dynamics = { distribution = "normal", sigma = 1.0 }', "Integer"),
    ('V_0 = { distribution = "normal", sigma = 9.0, mean = 3300.0 }', "mean"),
]


@pytest.mark.parametrize("entry, says", BAD, ids=[b[1] for b in BAD])
def test_bad_dispersions_are_one_line_and_nothing_is_written(native_fmu, tmp_path, entry, says):
    m = tmp_path / "bad.toml"
    m.write_text(MISSION + entry + "\n")
    if says == "mean":  # a normal takes a mean: this one is valid (the control)
        p = _tav("montecarlo", m, "--fmu", native_fmu, "-n", 3, "--serial", "-o", "x.csv",
                 "--no-progress", cwd=tmp_path)  # fmt: skip
        assert p.returncode == 0, p.stderr
        return
    p = _tav("montecarlo", m, "--fmu", native_fmu, "-n", 3, "--serial", "-o", "x.csv",
             cwd=tmp_path)  # fmt: skip
    assert p.returncode != 0
    assert len(p.stderr.strip().splitlines()) == 1, p.stderr
    assert says in p.stderr
    assert not (tmp_path / "x.csv").exists()


def test_a_set_over_the_limit_is_refused_before_it_starts(mission, native_fmu, tmp_path):
    p = _tav("montecarlo", mission, "--fmu", native_fmu, "-n", 10**7, "-o", "x.csv", cwd=tmp_path)
    assert p.returncode != 0 and "points" in p.stderr and "--limit" in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1 and not (tmp_path / "x.csv").exists()


def test_the_figure_marks_the_percentiles_and_the_3_sigma_ellipse(serial_run):
    from tavtools.montecarlo import statistics
    from tavtools.plots import dispersion_figure

    work, _ = serial_run
    t = read_table(work / "mc.csv")
    st = statistics(t, {"D_end": "m", "t_end": "s"})
    fig = dispersion_figure(t, st, {"D_end": "m", "t_end": "s"})
    by = {s["column"]: s for s in st}
    ax = next(a for a in fig.axes if a.get_xlabel() == "D_end [m]")
    lines = {ln.get_gid(): ln.get_xdata()[0] for ln in ax.lines}
    assert lines["p0.135"] == by["D_end"]["p0.135"] and lines["p99.865"] == by["D_end"]["p99.865"]
    foot = next(a for a in fig.axes if a.get_title() == "footprint")
    (ell,) = [ln for ln in foot.lines if ln.get_gid() == "ellipse_3sigma"]
    x, y = ell.get_xdata(), ell.get_ydata()
    ok = (t["status"] == "ok") & (t["sample"] >= 1)
    assert np.mean(x) == pytest.approx(np.mean(t["t_end"][ok]), rel=1e-3)
    assert np.mean(y) == pytest.approx(np.mean(t["D_end"][ok]), rel=1e-3)
    # a 3-sigma ellipse of 60 samples encloses them all (P(outside) = 1.1 % each, seed fixed)
    c = np.cov(np.vstack([t["t_end"][ok], t["D_end"][ok]]))
    d = np.vstack([t["t_end"][ok] - t["t_end"][ok].mean(), t["D_end"][ok] - t["D_end"][ok].mean()])
    r2 = np.einsum("ij,ij->j", d, np.linalg.solve(c, d))
    assert np.all(r2 < 9.0 * 1.5)
    assert (work / "mc.png").stat().st_size > 10_000


def test_an_input_factor_scales_the_schedule(mission, native_fmu, tmp_path):
    m = tmp_path / "lift.toml"
    m.write_text(MISSION + 'Lambda = { distribution = "normal", mean = 1.0, sigma = 0.1 }\n')
    p = _tav("montecarlo", m, "--fmu", native_fmu, "-n", 8, "--serial", "-o", "l.csv",
             "--no-progress", cwd=tmp_path)  # fmt: skip
    assert p.returncode == 0, p.stderr
    t = read_table(tmp_path / "l.csv")
    assert t["Lambda_factor"][0] == 1.0 and len(set(t["Lambda_factor"])) == 9
    plain = tmp_path / "plain.toml"
    plain.write_text(MISSION.replace("[dispersions]\n", ""))
    i = 5
    held = 0.3 * float(t["Lambda_factor"][i])  # the schedule's Lambda times the factor
    p = _tav("simulate", plain, "--fmu", native_fmu, "--Lambda", repr(held), "-o", "a.csv",
             cwd=tmp_path)  # fmt: skip
    assert p.returncode == 0, p.stderr
    r = read_table(tmp_path / "a.csv")
    assert r["D"][-1] == t["D_end"][i] and r["event_time"][-1] == t["t_end"][i]


def test_an_unknown_footprint_column_is_refused_before_any_flight(mission, native_fmu, tmp_path):
    p = _tav("montecarlo", mission, "--fmu", native_fmu, "-n", 3, "--serial", "-o", "x.csv",
             "--footprint", "t_end", "range", cwd=tmp_path)  # fmt: skip
    assert p.returncode != 0 and "--footprint Y = 'range' is not one of" in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1 and not (tmp_path / "x.csv").exists()


def test_the_batched_plan_is_what_each_sample_s_mission_sets(mission, native_fmu):
    """MonteCarloJobs.plan coerces the values without a mission per value: it must be what
    GridJobs.plan gets by setting each value on a copy of the mission."""
    from tavtools.mission import load_mission
    from tavtools.model_description import read_model_description
    from tavtools.montecarlo import MonteCarloJobs, parse
    from tavtools.sweep import GridJobs

    md = read_model_description(native_fmu)
    base, table = load_mission(mission, md, allow="dispersions")
    samples = Samples(parse(table, base, md, str(mission)), 4, 40)
    fast = MonteCarloJobs(base, samples).plan(md)
    slow = GridJobs(base, samples).plan(md)
    assert fast["starts"] == slow["starts"] and not slow["inputs"] and fast["inputs"] == {}
    assert all(isinstance(v, float) for vals in fast["starts"].values() for v in vals)
