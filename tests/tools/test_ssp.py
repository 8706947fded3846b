"""The BoostGlide system: the SSP package TAV.fmu + Propulsion.fmu through libcosim and
fmpy's SSP module against the piecewise closed forms, `tav ssp build` / `tav ssp run` end to end,
and one named parameter set for the whole system (fmpy, Ecos). Propulsion.fmu on its own is
test_propulsion.py's.

Oracles: tavmodel.closed_forms (dynamics 1, planet 0: VI.2/VII.2 and VI.5/VII.5) pieced together
at the times the thrust changes. TAV integrates VI.1 with DOP853 at rtol 1e-12, so 1e-8 relative
leaves four orders of magnitude for the error accumulated over 160 steps, while a cut-off one
step (h = 1/16) early or late, or a missed first step, is off by more than 1e-4 (checked: each
test also shows that the other hypothesis fails).

Importer behaviour measured here (and relied on, exactly, by the expected schedules below):
  * both masters exchange values once per communication step (Jacobi): an output a component
    computes at t_k reaches the other components' inputs for the step [t_k, t_k+1];
  * Propulsion's time cut-off on the grid is therefore seen by TAV at t_cutoff itself, while a
    cut-off caused by TAV's outputs (target upsilon, burnout) takes effect one step after the
    first communication point where the condition holds;
  * libcosim transfers the outputs after initialisation: TAV's first step has eta = eta_0;
  * fmpy's SSP master starts every connection at 0: TAV's first step has eta = 0 (a glide from
    upsilon_0 over [0, h]) and Propulsion sees mass_ratio = 0 (ignored: "no value yet").

Every FMU instance runs in a child process: the `tav ssp run` command (libcosim in a grandchild),
or a program of tests/programs/. pythonfmu imports the FMU's bundled modules in the host
process, where this test's imports (tavmodel) would shadow them, and a crash must not end the
session.
"""

from __future__ import annotations

import json
import math
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
import zipfile

import numpy as np
import pytest

from tavmodel import closed_forms as cf
from tools_harness import CLOSED_FORM_REL as REL
from tools_harness import (
    PNG,
    PROGRAMS,
    V_O,
    assert_rel,
    max_rel,
    ok,
    one_line_error,
    read_csv,
    run_program,
    tav,
)

# the system of the closed-form checks: TAV planet 0, dynamics 1, mass flow negligible
# (i_sp = 1e12: mass_ratio = exp(-eta tau / i_sp) = 1 - O(1e-11), so eta = eta_0 to 1e-11)
V0, LAM, ETA0 = 5.0, 2.0, 1.0
H, STOP = 0.0625, 10.0
N = round(STOP / H)
T_CUT = 5.0  # on the grid: 80 steps
V_CUT = 7.0  # reached between grid points (checked below)
COMMON = [
    "TAV.planet=0",
    "TAV.dynamics=1",
    f"TAV.upsilon_0={V0}",
    f"TAV.Lambda={LAM}",
    f"TAV.upsilon_o={V_O}",
    "TAV.i_sp=1e12",
    f"Propulsion.eta_0={ETA0}",
    "Propulsion.burnout_mass_ratio=0.5",
    f"--stop-time={STOP}",
    f"--step-size={H}",
]
VARIANTS = {
    "time": COMMON + [f"Propulsion.t_cutoff={T_CUT}", "Propulsion.upsilon_cutoff=1e300"],
    "upsilon": COMMON + ["Propulsion.t_cutoff=1e300", f"Propulsion.upsilon_cutoff={V_CUT}"],
}
CUTOFF_BURNOUT, CUTOFF_UPSILON, CUTOFF_TIME = 1, 2, 3


# -- helpers ------------------------------------------------------------------------------------


def build_args(items):
    out = []
    for item in items:
        out += [item] if item.startswith("--") else ["--set", item]
    return out


def piecewise(t, segments):
    """upsilon and Delta at times t for eta piecewise constant: segments [(t_start, eta)], the
    first at 0; each piece is the closed form from the state where the previous one ended."""
    t = np.asarray(t, dtype=float)
    v, d = np.empty_like(t), np.empty_like(t)
    v_s, d_s = V0, 0.0
    ends = [s[0] for s in segments[1:]] + [math.inf]
    for (t0, eta), t1 in zip(segments, ends):
        m = (t >= t0) & (t <= t1)
        v[m] = cf.upsilon(t[m] - t0, v_s, LAM, eta, V_O)
        d[m] = d_s + cf.distance(t[m] - t0, v_s, LAM, eta, V_O)
        if math.isfinite(t1):
            dt = np.array([t1 - t0])
            v_s, d_s = (
                float(cf.upsilon(dt, v_s, LAM, eta, V_O)[0]),
                d_s + float(cf.distance(dt, v_s, LAM, eta, V_O)[0]),
            )
    return v, d


def eta_at(t, segments):
    out = np.empty_like(np.asarray(t, dtype=float))
    for t0, eta in segments:
        out[np.asarray(t) >= t0] = eta
    return out


def first_grid_point_at_or_after(t):
    k = math.ceil(t / H)
    # the discrete decision is robust only if the crossing is not within rounding of the grid
    assert min(k * H - t, t - (k - 1) * H) > 1e-3 * H
    return k


# -- fixtures -----------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def work(tav_fmu, tmp_path_factory):
    """A private TAV.fmu copy, Propulsion.fmu built by `tav ssp build` (it is missing), and the
    package at h = 1/16 (not the default 1/1000): the coupling's one-step lag is largest there,
    and the closed forms' pieces and every importer's time are exact in binary."""
    d = tmp_path_factory.mktemp("ssp")
    shutil.copyfile(tav_fmu, d / "TAV.fmu")
    ok(
        tav(
            "ssp",
            "build",
            "--tav",
            d / "TAV.fmu",
            "--propulsion",
            d / "Propulsion.fmu",
            "-o",
            d / "BoostGlide.ssp",
            f"--step-size={H}",
            cwd=d,
        )
    )
    return d


@pytest.fixture(scope="module")
def packages(work):
    paths = {}
    for name, items in VARIANTS.items():
        path = work / f"{name}.ssp"
        ok(
            tav(
                "ssp",
                "build",
                "--tav",
                work / "TAV.fmu",
                "--propulsion",
                work / "Propulsion.fmu",
                "-o",
                path,
                *build_args(items),
                cwd=work,
            )
        )
        paths[name] = path
    return paths


@pytest.fixture(scope="module")
def runs(packages, work):
    """{(variant, importer): CSV columns}, each run by `tav ssp run`."""
    out = {}
    for name, path in packages.items():
        for importer in ("libcosim", "fmpy"):
            d = work / f"out_{name}_{importer}"
            ok(tav("ssp", "run", path, "--importer", importer, "--output-dir", d, cwd=work))
            out[name, importer] = read_csv(d / f"{name}_{importer}.csv")
    return out


# -- 3. the SSP package -------------------------------------------------------------------------


def test_package_layout(work):
    ssp = work / "BoostGlide.ssp"
    with zipfile.ZipFile(ssp) as z:
        names = set(z.namelist())
        raw = z.read("SystemStructure.ssd")
        tav_bytes, prop_bytes = z.read("resources/TAV.fmu"), z.read("resources/Propulsion.fmu")
        ssv = {c: ET.fromstring(z.read(f"resources/{c}.ssv")) for c in ("TAV", "Propulsion")}
    assert {
        "SystemStructure.ssd",
        "resources/TAV.fmu",
        "resources/Propulsion.fmu",
        "resources/TAV.ssv",
        "resources/Propulsion.ssv",
    } <= names
    assert tav_bytes == (work / "TAV.fmu").read_bytes()
    assert prop_bytes == (work / "Propulsion.fmu").read_bytes()
    # libcosim reads the prefixes literally
    for prefix in (
        b"<ssd:SystemStructureDescription",
        b"<ssd:Component",
        b"<ssc:Real",
        b"<ssd:Connection ",
        b"<osp:FixedStepAlgorithm",
    ):
        assert prefix in raw
    ns = {
        "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
        "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
        "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
        "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations",
    }
    root = ET.fromstring(raw)
    assert root.get("version") == "1.0"
    conns = {
        (c.get("startElement"), c.get("startConnector"), c.get("endElement"), c.get("endConnector"))
        for c in root.iter(f"{{{ns['ssd']}}}Connection")
    }
    assert conns == {
        ("Propulsion", "eta", "TAV", "eta"),
        ("TAV", "mass_ratio", "Propulsion", "mass_ratio"),
        ("TAV", "upsilon", "Propulsion", "upsilon"),
    }
    de = root.find("ssd:DefaultExperiment", ns)
    step = de.find("ssd:Annotations/ssc:Annotation/osp:Algorithm/osp:FixedStepAlgorithm", ns)
    h = float(step.get("baseStepSize"))
    assert h > 0 and (h * 1e9).is_integer()  # whole nanoseconds for libcosim
    assert float(de.get("startTime")) == 0.0 and float(de.get("stopTime")) > 0
    # each component's parameters come from its .ssv through a ParameterBinding
    for comp in root.iter(f"{{{ns['ssd']}}}Component"):
        b = comp.find("ssd:ParameterBindings/ssd:ParameterBinding", ns)
        assert b.get("source") == f"resources/{comp.get('name')}.ssv"
    params = {p.get("name") for p in ssv["TAV"].iter(f"{{{ns['ssv']}}}Parameter")}
    assert {"planet", "dynamics", "upsilon_0", "i_sp"} <= params
    # fmpy reads it against the SSP 1.0 schema
    from fmpy.ssp.ssd import read_ssd

    ssd = read_ssd(str(ssp), validate=True)
    assert {c.name for c in ssd.system.elements} == {"TAV", "Propulsion"}


@pytest.mark.parametrize("importer", ["libcosim", "fmpy"])
def test_rows_are_the_communication_points(runs, importer):
    for variant in VARIANTS:
        r = runs[variant, importer]
        assert np.array_equal(r["time"], np.arange(1, N + 1) * H)  # t_1 .. t_N, exact
        assert np.allclose(r["TAV.tau"], r["time"], rtol=1e-14, atol=0)  # planet 0: FMU time = tau


def _schedule(importer, variant):
    """When the thrust TAV flies with changes, from the closed forms and each master's rules."""
    start = [(0.0, ETA0)] if importer == "libcosim" else [(0.0, 0.0), (H, ETA0)]
    if variant == "time":
        return start + [(T_CUT, 0.0)], T_CUT
    # the first communication point where TAV's upsilon >= V_CUT, from the boost closed form
    if importer == "libcosim":
        t0, v_start = 0.0, V0
    else:
        t0, v_start = H, float(piecewise([H], [(0, 0)])[0][0])
    tau = float(cf.tau_from_upsilon(V_CUT, v_start, LAM, ETA0, V_O))
    k = first_grid_point_at_or_after(t0 + tau)
    return start + [((k + 1) * H, 0.0)], k * H  # seen by TAV one step later (Jacobi exchange)


@pytest.mark.parametrize("importer", ["libcosim", "fmpy"])
@pytest.mark.parametrize("variant", list(VARIANTS))
def test_system_matches_the_piecewise_closed_form(runs, importer, variant):
    r = runs[variant, importer]
    t = r["time"]
    segments, t_decision = _schedule(importer, variant)
    v, d = piecewise(t, segments)
    assert_rel(r["TAV.upsilon"], v, REL, f"{importer} {variant}: upsilon")
    assert_rel(r["TAV.Delta"], d, REL, f"{importer} {variant}: Delta")
    # the thrust TAV held over the step ending at each row (mass flow negligible: eta = eta_0)
    held = eta_at(t - H, segments)
    assert np.all(r["TAV.eta"][held == 0.0] == 0.0)
    assert_rel(r["TAV.eta"][held > 0], held[held > 0], 1e-10, "TAV.eta")
    # Propulsion reports the communication point of its decision and why
    off = r["Propulsion.cutoff"] != 0
    code = CUTOFF_TIME if variant == "time" else CUTOFF_UPSILON
    assert np.all(r["Propulsion.cutoff"][off] == code)
    assert np.all(r["Propulsion.cutoff_time"][off] == t_decision)
    # a time cut-off shows in Propulsion's outputs at t_cutoff itself; one caused by an input
    # shows a step later (the master reads the outputs after the step, before it sets the
    # inputs of the new communication point)
    assert t[off][0] == t_decision + (0.0 if variant == "time" else H)
    assert np.all(r["Propulsion.eta"][off] == 0.0)
    # the hypotheses this run rules out: the cut-off one step earlier or later, and (fmpy) a
    # first step with thrust
    others = [segments[:-1] + [(segments[-1][0] + dt, 0.0)] for dt in (-H, H)]
    if importer == "fmpy":
        others.append([(0.0, ETA0)] + segments[2:])
    for alt in others:
        assert max_rel(r["TAV.upsilon"], piecewise(t, alt)[0]) > 1e3 * REL


def test_burning_mass_raises_eta_through_the_system(work):
    """The default package (i_sp = 10): Propulsion's eta = eta_0/mass_ratio rises as TAV burns,
    the sample-and-hold coupling gives m(t_k) = m(t_k-1) exp(-eta_k h / i_sp) exactly (IV.8 with
    the thrust held over the step), and the burnout decision is taken at the first point where
    TAV's mass ratio is at or below the burnout ratio."""
    ssv = {}
    with zipfile.ZipFile(work / "BoostGlide.ssp") as z:
        for comp in ("TAV", "Propulsion"):
            for p in ET.fromstring(z.read(f"resources/{comp}.ssv")).iter():
                if p.tag.endswith("}Parameter"):
                    ssv[f"{comp}.{p.get('name')}"] = float(p[0].get("value"))
        de = ET.fromstring(z.read("SystemStructure.ssd"))
    (step,) = [e for e in de.iter() if e.tag.endswith("FixedStepAlgorithm")]
    h = float(step.get("baseStepSize"))
    eta_0, i_sp = ssv["Propulsion.eta_0"], ssv["TAV.i_sp"]
    burnout = ssv["Propulsion.burnout_mass_ratio"]
    for importer in ("libcosim", "fmpy"):
        out = work / f"default_{importer}"
        ok(
            tav(
                "ssp",
                "run",
                work / "BoostGlide.ssp",
                "--importer",
                importer,
                "--output-dir",
                out,
                cwd=work,
            )
        )
        r = read_csv(out / f"BoostGlide_{importer}.csv")
        m, eta_used = r["TAV.mass_ratio"], r["TAV.eta"]
        m_prev = np.concatenate([[1.0], m[:-1]])
        assert_rel(m, m_prev * np.exp(-eta_used * h / i_sp), 1e-9, f"{importer}: mass ratio")
        burning = r["Propulsion.cutoff"] == 0
        assert burning.sum() > 10 and not burning[-1]  # it burns, then burns out
        assert np.all(r["Propulsion.cutoff"][~burning] == CUTOFF_BURNOUT)
        # Propulsion's eta at t_k comes from the mass ratio of t_k-1 (its input over the step;
        # fmpy's placeholder 0 of the first step is ignored, the start value 1 kept)
        eta = r["Propulsion.eta"][burning]
        assert_rel(eta, eta_0 / m_prev[burning], 1e-12, "eta = eta_0/mass_ratio")
        assert np.all(np.diff(eta) >= 0) and eta[-1] > eta[0] / burnout**0.5
        k = int(np.argmax(m <= burnout))  # TAV's first communication point at burnout
        assert r["Propulsion.cutoff_time"][~burning][0] == r["time"][k]
        # the decision reaches TAV one step later: one more step of burn, then none; so the
        # mass ends below the burnout ratio by at most two steps' burn at the highest eta
        assert m[k + 1] < m[k] and np.all(m[k + 1 :] == m[k + 1])
        assert m[k + 1] >= burnout * math.exp(-2 * eta_0 / burnout * h / i_sp)


# -- 4. the command line ------------------------------------------------------------------------


def test_tav_ssp_build_and_run_end_to_end(tmp_path):
    """A user's session in an empty directory: build (the FMUs are missing), run both importers."""
    proc = ok(tav("ssp", "build", cwd=tmp_path))
    for f in ("build/TAV.fmu", "build/Propulsion.fmu", "build/BoostGlide.ssp"):
        assert (tmp_path / f).is_file(), f
    assert "wrote build/BoostGlide.ssp" in proc.stdout
    for importer in ("libcosim", "fmpy"):
        proc = ok(
            tav(
                "ssp",
                "run",
                "build/BoostGlide.ssp",
                "--importer",
                importer,
                "--output-dir",
                "out",
                cwd=tmp_path,
            )
        )
        csv_path = tmp_path / "out" / f"BoostGlide_{importer}.csv"
        png = tmp_path / "out" / f"BoostGlide_{importer}.png"
        assert png.read_bytes()[:8] == PNG
        r = read_csv(csv_path)
        assert {"time", "TAV.upsilon", "TAV.eta", "Propulsion.eta", "Propulsion.cutoff"} <= set(r)
        assert len(r["time"]) > 100 and np.all(np.diff(r["time"]) > 0)
        assert str(csv_path.relative_to(tmp_path)) in proc.stdout


def _one_line_error(proc):
    return one_line_error(proc, prefix="tav ssp: error:")


@pytest.mark.parametrize("importer", ["libcosim", "fmpy"])
def test_bad_files_give_a_one_line_error(tmp_path, importer):
    (tmp_path / "text.ssp").write_text("not a zip\n")
    with zipfile.ZipFile(tmp_path / "empty.ssp", "w") as z:
        z.writestr("readme.txt", "no SystemStructure.ssd here")
    for name, words in (
        ("text.ssp", "not an SSP package"),
        ("empty.ssp", "SystemStructure.ssd"),
        ("missing.ssp", "no such file"),
    ):
        line = _one_line_error(
            tav("ssp", "run", name, "--importer", importer, "--output-dir", "out", cwd=tmp_path)
        )
        assert name in line and words in line
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("importer", ["libcosim", "fmpy"])
def test_bad_parameter_in_a_package_gives_a_one_line_error(work, tmp_path, importer):
    """libcosim aborts the process (signal 6) when an FMU fails initialisation: the run is in a
    child process, so the command still reports the FMU's reason in one line."""
    bad = tmp_path / "bad.ssp"  # tav ssp build refuses eta_0 = -1 (below): edited afterwards
    with zipfile.ZipFile(work / "BoostGlide.ssp") as z, zipfile.ZipFile(bad, "w") as out:
        for info in z.infolist():
            data = z.read(info)
            if info.filename in ("resources/Propulsion.ssv", "resources/BoostGlide.ssv"):
                assert data.count(b'value="0.8"') == 1  # eta_0, the only 0.8 of the sets
                data = data.replace(b'value="0.8"', b'value="-1"')
            out.writestr(info, data)
    line = _one_line_error(
        tav("ssp", "run", bad, "--importer", importer, "--output-dir", "out", cwd=tmp_path)
    )
    assert "eta_0 = -1.0" in line and "valid range" in line


def _edited(src, dest, name, old, new):
    """A copy of the package src with one replacement in its entry name."""
    with zipfile.ZipFile(src) as z, zipfile.ZipFile(dest, "w") as out:
        for info in z.infolist():
            data = z.read(info)
            if info.filename == name:
                assert old in data
                data = data.replace(old, new)
            out.writestr(info, data)
    return dest


@pytest.mark.parametrize("importer", ["libcosim", "fmpy"])
def test_a_package_the_ssp_schemas_refuse_is_a_one_line_error(work, tmp_path, importer):
    """The SSD and every parameter set it binds are checked against the SSP 1.0 schemas before
    either importer sees them; the refusal names the file and the element."""
    ssp = work / "BoostGlide.ssp"
    _edited(
        ssp,
        tmp_path / "ssd.ssp",
        "SystemStructure.ssd",
        b"<ssd:Connections>",
        b"<ssd:Bogus/><ssd:Connections>",
    )
    _edited(ssp, tmp_path / "ssv.ssp", "resources/Propulsion.ssv", b"<ssv:Real", b"<ssv:Rael")
    for name, file, element in (
        ("ssd.ssp", "SystemStructure.ssd", "Bogus"),
        ("ssv.ssp", "resources/Propulsion.ssv", "Rael"),
    ):
        line = _one_line_error(
            tav("ssp", "run", name, "--importer", importer, "--output-dir", "out", cwd=tmp_path)
        )
        assert f"{name}: {file} does not follow the SSP 1.0 schema" in line and element in line
    assert not (tmp_path / "out").exists()


def test_build_rejects_unknown_parameters(work, tmp_path):
    line = _one_line_error(
        tav(
            "ssp",
            "build",
            "--tav",
            work / "TAV.fmu",
            "--propulsion",
            work / "Propulsion.fmu",
            "-o",
            tmp_path / "x.ssp",
            "--set",
            "TAV.no_such_parameter=1",
            cwd=tmp_path,
        )
    )
    assert "no_such_parameter" in line and not (tmp_path / "x.ssp").exists()


def test_build_refuses_a_value_outside_the_fmus_range(work, tmp_path):
    """--set is checked against the min and max of the FMU's modelDescription.xml (eta_0 in
    [0, 100], dynamics in [1, 5] there), the variable's declared type's where it has none."""
    for item, words in (
        ("Propulsion.eta_0=-1", "Propulsion.eta_0 = '-1': outside the FMU's range [0.0, 100.0]"),
        ("TAV.dynamics=6", "TAV.dynamics = '6': outside the FMU's range [1, 5]"),
        ("TAV.rotation=3", "TAV.rotation = '3': outside the FMU's range [0, 2]"),
        ("TAV.upsilon_0=-0.5", "TAV.upsilon_0 = '-0.5': outside the FMU's range [0.0, inf]"),
    ):
        line = _one_line_error(
            tav(
                "ssp",
                "build",
                "--tav",
                work / "TAV.fmu",
                "--propulsion",
                work / "Propulsion.fmu",
                "-o",
                tmp_path / "x.ssp",
                "--set",
                item,
                cwd=tmp_path,
            )
        )
        assert words in line, line
        assert not (tmp_path / "x.ssp").exists()
    ok(
        tav(
            "ssp",
            "build",
            "--tav",
            work / "TAV.fmu",
            "--propulsion",
            work / "Propulsion.fmu",
            "-o",
            tmp_path / "x.ssp",
            "--set",
            "Propulsion.eta_0=100",
            cwd=tmp_path,
        )
    )


def test_orbit_ends_a_libcosim_run_and_fails_an_fmpy_run(work, tmp_path):
    """TAV's Discard at orbit: libcosim stops the run (rows up to the last completed step, exit
    0, a note); fmpy's SSP master raises and keeps no rows (a one-line error)."""
    ssp = tmp_path / "orbit.ssp"
    ok(
        tav(
            "ssp",
            "build",
            "--tav",
            work / "TAV.fmu",
            "--propulsion",
            work / "Propulsion.fmu",
            "-o",
            ssp,
            *build_args(COMMON + ["Propulsion.eta_0=3", "Propulsion.upsilon_cutoff=1e300"]),
            cwd=tmp_path,
        )
    )
    t_orbit = float(cf.time_to_orbit(V0, LAM, 3.0, V_O))
    assert t_orbit < STOP
    proc = ok(tav("ssp", "run", ssp, "--importer", "libcosim", "--output-dir", "out", cwd=tmp_path))
    assert "stopped at" in proc.stdout
    r = read_csv(tmp_path / "out" / "orbit_libcosim.csv")
    assert r["time"][-1] == math.floor(t_orbit / H) * H  # the last completed step
    assert r["TAV.upsilon"][-1] < V_O
    line = _one_line_error(
        tav("ssp", "run", ssp, "--importer", "fmpy", "--output-dir", "out", cwd=tmp_path)
    )
    assert "discard" in line


# -- 5. one named parameter set for the whole system (issue 10, item 6) -------------------------

SSV_NS = "{http://ssp-standard.org/SSP1/SystemStructureParameterValues}"


def _ssv_values(root):
    return {p.get("name"): p[0].get("value") for p in root.iter(f"{SSV_NS}Parameter")}


def test_the_system_parameter_set_names_every_components_values(work):
    """Beside the component bindings libcosim reads, the package binds one system-level set
    (names "Component.variable") holding every value of every component's set; every set of
    the package has the same name, so an importer applying a named set finds them all."""
    with zipfile.ZipFile(work / "BoostGlide.ssp") as z:
        root = ET.fromstring(z.read("SystemStructure.ssd"))
        system = ET.fromstring(z.read("resources/BoostGlide.ssv"))
        parts = {c: ET.fromstring(z.read(f"resources/{c}.ssv")) for c in ("TAV", "Propulsion")}
    ssd = "{http://ssp-standard.org/SSP1/SystemStructureDescription}"
    (binding,) = root.find(f"{ssd}System").findall(f"{ssd}ParameterBindings/{ssd}ParameterBinding")
    assert binding.get("source") == "resources/BoostGlide.ssv"
    expected = {f"{c}.{n}": v for c, r in parts.items() for n, v in _ssv_values(r).items()}
    assert _ssv_values(system) == expected
    assert {"TAV.upsilon_0", "TAV.Lambda", "Propulsion.eta_0"} <= set(expected)
    assert {r.get("name") for r in [system, *parts.values()]} == {"BoostGlide"}
    # fmpy reads the system-level binding against the SSP 1.0 schema
    from fmpy.ssp.ssd import read_ssd

    ssd_obj = read_ssd(str(work / "BoostGlide.ssp"), validate=True)
    (pb,) = ssd_obj.system.parameterBindings
    assert {p.name for p in pb.parameterValues[0].parameters} == set(expected)


def test_a_package_whose_system_set_disagrees_is_refused(work, tmp_path):
    _edited(
        work / "BoostGlide.ssp",
        tmp_path / "odd.ssp",
        "resources/BoostGlide.ssv",
        b'name="TAV.upsilon_0">\n      <ssv:Real value="5.0"',
        b'name="TAV.upsilon_0">\n      <ssv:Real value="6.0"',
    )
    line = _one_line_error(tav("ssp", "run", "odd.ssp", "--output-dir", "out", cwd=tmp_path))
    assert "odd.ssp" in line and "TAV.upsilon_0 = '6.0'" in line and "'5.0'" in line
    assert not (tmp_path / "out").exists()


def test_fmpy_applies_the_system_set_as_its_one_parameter_set(work, tmp_path):
    """A user of fmpy's SSP module passes the package's system-level set as its parameter_set
    (fmpy applies one set to the whole system): the run equals `tav ssp run --importer fmpy`,
    which gathers the component bindings, row for row."""
    r = run_program("fmpy_ssp_user", work / "BoostGlide.ssp", cwd=tmp_path)
    ok(
        tav(
            "ssp",
            "run",
            work / "BoostGlide.ssp",
            "--importer",
            "fmpy",
            "--output-dir",
            "out",
            cwd=tmp_path,
        )
    )
    mine = read_csv(tmp_path / "out" / "BoostGlide_fmpy.csv")
    n = len(mine["time"])
    for name in ("TAV.upsilon", "TAV.mass_ratio"):  # outputs: row k holds t_{k+1}
        assert np.array_equal(np.array(r[name][:n]), mine[name]), name
    assert mine["TAV.upsilon"][0] != 10.0  # not the FMU's default start (upsilon_0 = 10)


def _ecos_available():
    p = subprocess.run(
        [sys.executable, str(PROGRAMS / "ecos_probe.py")], capture_output=True, text=True
    )
    return p.returncode == 0, p.stderr.strip().splitlines()[-1:] or ["?"]


def test_ecos_applies_the_named_set_to_every_component(work, tmp_path):
    """Ecos (ecospy, an SSP importer nobody here wrote) applies one parameter set by name to the
    whole system: with "BoostGlide" it gets every value of every component's .ssv, and its run
    equals libcosim's (both exchange once per step and transfer outputs at initialisation); with
    no set named, the FMUs keep their defaults, so the set is what applied the values."""
    available, why = _ecos_available()
    if not available:
        pytest.skip(f"ecospy does not load here: {why[0]}")
    with zipfile.ZipFile(work / "BoostGlide.ssp") as z:
        expected = _ssv_values(ET.fromstring(z.read("resources/BoostGlide.ssv")))

    def ecos(pset, n):
        return run_program(
            "ecos_run", work / "BoostGlide.ssp", pset, n, json.dumps(list(expected)), cwd=tmp_path
        )

    named = ecos("BoostGlide", 256)
    for name, text in expected.items():
        assert named["values"][name] == float(text), name
    ok(tav("ssp", "run", work / "BoostGlide.ssp", "--output-dir", "out", cwd=tmp_path))
    lc = read_csv(tmp_path / "out" / "BoostGlide_libcosim.csv")
    rows = np.array(named["rows"])
    assert np.array_equal(rows[:, 0], lc["time"])
    for j, name in ((1, "TAV.upsilon"), (2, "TAV.mass_ratio")):
        assert_rel(rows[:, j], lc[name], 1e-12, f"ecos vs libcosim: {name}")
    # read after a step, Ecos's values already follow the exchange at that point: TAV's input
    # holds the value for the next step, and Propulsion's eta (direct feedthrough) has seen the
    # new mass ratio; libcosim's observer samples before the exchange (the CSV convention)
    for j, name in ((3, "TAV.eta"), (4, "Propulsion.eta")):
        assert_rel(rows[:-1, j], lc[name][1:], 1e-12, f"ecos vs libcosim: {name}")
    bare = ecos("", 1)
    assert bare["values"]["TAV.upsilon_0"] == 10.0 and bare["values"]["Propulsion.eta_0"] == 1.0


@pytest.mark.parametrize("importer", ["libcosim", "fmpy"])
def test_the_native_package_flies_as_the_pythonfmu_one(work, tmp_path, importer):
    """`tav ssp build --native` packs the native C TAV.fmu (built here from scratch, as a user's
    first call does) beside the same Propulsion.fmu, and `tav ssp run` gives every row of the
    pythonfmu package: the two TAV FMUs run the same DOP853 and are bit-identical in
    Co-Simulation (test_native.py), so the whole system is too."""
    variant = VARIANTS["time"]
    proc = ok(
        tav(
            "ssp",
            "build",
            "--native",
            "--propulsion",
            work / "Propulsion.fmu",
            *build_args(variant),
            cwd=tmp_path,
        )
    )
    assert "built build/native/TAV.fmu" in proc.stdout
    assert "wrote build/native/BoostGlide.ssp" in proc.stdout
    with zipfile.ZipFile(tmp_path / "build" / "native" / "BoostGlide.ssp") as z:
        with zipfile.ZipFile(z.open("resources/TAV.fmu")) as fmu:
            names = fmu.namelist()
    assert "sources/tav_flight.c" in names and not any("pythonfmu" in n for n in names)
    python = work / "py.ssp"
    ok(
        tav(
            "ssp",
            "build",
            "--tav",
            work / "TAV.fmu",
            "--propulsion",
            work / "Propulsion.fmu",
            "-o",
            python,
            *build_args(variant),
            cwd=work,
        )
    )
    rows = {}
    for name, path in (("native", tmp_path / "build/native/BoostGlide.ssp"), ("python", python)):
        d = tmp_path / f"out_{name}"
        ok(tav("ssp", "run", path, "--importer", importer, "--output-dir", d, cwd=tmp_path))
        rows[name] = read_csv(d / f"{path.stem}_{importer}.csv")
    assert set(rows["native"]) == set(rows["python"])
    for column, values in rows["python"].items():
        assert np.array_equal(rows["native"][column], values), column


def test_ssp_run_without_libcosimpy_runs_fmpy_or_names_both_ways_out(capsys):
    """libcosimpy is an optional dependency (tavmodel[libcosim]): without it the default
    importer is fmpy, said in one line, and asking for libcosim is one line naming the install
    and --importer fmpy."""
    from tavtools.commands import choose_importer

    assert choose_importer(None, True) == "libcosim"
    assert choose_importer("fmpy", True) == "fmpy" and choose_importer("fmpy", False) == "fmpy"
    assert capsys.readouterr().err == ""
    assert choose_importer(None, False) == "fmpy"
    (line,) = capsys.readouterr().err.splitlines()
    assert "libcosimpy is not installed" in line and "tavmodel[libcosim]" in line
    with pytest.raises(RuntimeError, match=r"pip install 'tavmodel\[libcosim\]'.*--importer fmpy"):
        choose_importer("libcosim", False)
