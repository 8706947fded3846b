"""Propulsion.fmu on its own: its model description; eta and the cut-offs through fmpy (a
minimal FMU2Slave master and fmpy.simulate_fmu, both in a child process: tests/programs/); the
robustness of the FMI layer it shares with TAV.fmu (tavfmi.slave_fmi2). The FMU is
build/Propulsion.fmu, built as `tav ssp build` builds it (the session fixture, conftest.py);
test_ssp.py flies it in the BoostGlide system.

Oracles: the thrust law eta = eta_0/mass_ratio and the cut-off rule of the issue (the first
communication point where mass_ratio <= burnout_mass_ratio, upsilon >= upsilon_cutoff or
t >= t_cutoff), evaluated here from the inputs the test feeds.
"""

from __future__ import annotations

import json
import subprocess
import xml.etree.ElementTree as ET
import zipfile

import numpy as np
import pytest

from fmu_harness import (
    BIN,
    ERROR,
    OK,
    WARNING,
    Instance,
    assert_rel,
    extracted,
    run_program,
    status_of,
)

CUTOFF_BURNOUT, CUTOFF_UPSILON, CUTOFF_TIME = 1, 2, 3


# -- 1. Propulsion.fmu: the model description ------------------------------------------------


def test_propulsion_fmu_validates(propulsion_fmu):
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(propulsion_fmu)) == []
    out = subprocess.run(
        [str(BIN / "fmpy"), "validate", str(propulsion_fmu)], capture_output=True, text=True
    )
    assert out.returncode == 0 and "No problems found" in out.stdout


def test_propulsion_model_description_contract(propulsion_fmu):
    with zipfile.ZipFile(propulsion_fmu) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
        names = z.namelist()
        entry = z.read("resources/propulsion_fmu_fmi2.py").decode()
        slavemodule = z.read("resources/slavemodule.txt").decode().strip()
    cs = root.find("CoSimulation")
    assert cs.get("modelIdentifier") == "Propulsion"
    svs = {sv.get("name"): sv for sv in root.find("ModelVariables")}
    contract = {
        "input": {"mass_ratio", "upsilon"},
        "output": {"eta", "cutoff", "cutoff_time"},
        "parameter": {"eta_0", "burnout_mass_ratio", "upsilon_cutoff", "t_cutoff"},
    }
    for causality, expected in contract.items():
        assert {n for n, sv in svs.items() if sv.get("causality") == causality} == expected
    units = {u.get("name") for u in root.find("UnitDefinitions")}
    for name, sv in svs.items():
        assert sv.get("variability") in ("continuous", "discrete", "fixed"), name
        assert sv.get("description"), name
        unit = sv[0].get("unit")
        assert unit is None or unit in units, name
        if sv.get("causality") == "parameter":
            assert sv.get("variability") == "fixed", name
    # the non-dimensional numbers carry unit "1"; times are in the master's unit (none given)
    for name in ("mass_ratio", "upsilon", "eta_0", "burnout_mass_ratio", "upsilon_cutoff", "eta"):
        assert svs[name][0].get("unit") == "1", name
    index = {sv.get("name"): i for i, sv in enumerate(root.find("ModelVariables"), start=1)}
    structure = root.find("ModelStructure")
    outputs = sorted(index[n] for n in contract["output"])
    assert [int(u.get("index")) for u in structure.find("Outputs")] == outputs
    assert [int(u.get("index")) for u in structure.find("InitialUnknowns")] == outputs
    # the shim is in front of pythonfmu's binary, and the entry script is tiny, uniquely named
    assert {"binaries/linux64/Propulsion.so", "binaries/linux64/pythonfmu-export.so"} <= set(names)
    assert slavemodule == "propulsion_fmu_fmi2" and "resources/tav_fmu_fmi2.py" not in names
    assert len(entry) < 1000 and "KEEP_ALIVE.append(globals())" in entry
    assert "documentation/index.html" in names


# its runtime's imports (the standard library, and what it bundles): test_fmu.py's
# test_runtime_imports_only_the_standard_library


# -- 2. Propulsion.fmu: eta and the cut-offs, through fmpy --------------------------------------

# A minimal master on fmpy's FMU2Slave (tests/programs/propulsion_master.py) runs the scenarios:
# at each communication point it sets the inputs, reads the outputs, then steps.

ETA_0 = 0.5
H_P = 0.1


def _ramp(name, values):
    return [[(name, x)] for x in values]


SCENARIOS = {
    # mass burns: 1, 0.96, ..., 0.64 (never reaches the burnout ratio 0.1)
    "rises": {
        "params": {"eta_0": ETA_0},
        "h": H_P,
        "points": _ramp("mass_ratio", [1.0 - 0.04 * k for k in range(10)]),
    },
    # mass falls through burnout_mass_ratio = 0.3, exactly onto it at point 4, then a value
    # above it again: the cut-off is latched
    "burnout": {
        "params": {"eta_0": ETA_0, "burnout_mass_ratio": 0.3},
        "h": H_P,
        "points": _ramp("mass_ratio", [0.6, 0.5, 0.4, 0.31, 0.3, 0.2, 0.9, 1.0]),
    },
    "burnout_between": {
        "params": {"eta_0": ETA_0, "burnout_mass_ratio": 0.33},
        "h": H_P,
        "points": _ramp("mass_ratio", [0.6, 0.5, 0.4, 0.31, 0.3, 0.9]),
    },
    # upsilon rises through upsilon_cutoff = 7 between points, then falls back
    "upsilon": {
        "params": {"eta_0": ETA_0, "upsilon_cutoff": 7.0},
        "h": H_P,
        "points": _ramp("upsilon", [5.0, 6.0, 6.9, 7.05, 7.5, 6.0, 5.0]),
    },
    # t_cutoff = 1.0 on the grid: with t accumulated as t += 0.1 the point is
    # 0.9999999999999999, which must count; t_cutoff = 1.05 between points: the next one
    "time_on_grid": {
        "params": {"eta_0": ETA_0, "t_cutoff": 1.0},
        "h": H_P,
        "points": [[] for _ in range(14)],
    },
    "time_between": {
        "params": {"eta_0": ETA_0, "t_cutoff": 1.05},
        "h": H_P,
        "points": [[] for _ in range(14)],
    },
    # inputs set twice at one point: the last value counts (the decision is taken at doStep)
    "last_value_counts": {
        "params": {"eta_0": ETA_0, "upsilon_cutoff": 7.0},
        "h": H_P,
        "points": [[("upsilon", 8.0), ("upsilon", 6.0)], [("upsilon", 6.5)]],
    },
    # bad inputs are refused with an error and the last valid value kept; 0 is "no value yet"
    "bad_inputs": {
        "params": {"eta_0": ETA_0},
        "h": H_P,
        "points": [
            [("mass_ratio", 0.8)],
            [("mass_ratio", -0.5)],
            [("mass_ratio", 1.5)],
            [("upsilon", -1.0)],
            [("upsilon", float("nan"))],
            [("upsilon", float("inf"))],
            [("mass_ratio", 0.0)],
            [("mass_ratio", 0.5)],
        ],
    },
}
BAD_PARAMETERS = [
    ("eta_0", -1.0),
    ("eta_0", 101.0),
    ("burnout_mass_ratio", 0.0),
    ("burnout_mass_ratio", 1.0),
    ("upsilon_cutoff", 0.0),
    ("t_cutoff", float("nan")),
    # eta = eta_0/mass_ratio would pass 100 (TAV's input range) before burnout 0.1
    ("eta_0", 20.0),
]
for _i, (_name, _value) in enumerate(BAD_PARAMETERS):
    SCENARIOS[f"bad_parameter_{_i}"] = {"params": {_name: _value}, "h": H_P, "points": [[]]}


@pytest.fixture(scope="module")
def harness(propulsion_fmu, tmp_path_factory):
    d = tmp_path_factory.mktemp("propulsion_master")
    (d / "scenarios.json").write_text(json.dumps(SCENARIOS))
    return run_program("propulsion_master", propulsion_fmu, d / "scenarios.json", cwd=d)


def _inputs_at(points, name, start):
    """The value of input `name` at each point: the last one set, else the start value."""
    value, out = start, []
    for p in points:
        for k, v in p:
            if k == name:
                value = v
        out.append(value)
    return out


def test_eta_rises_as_mass_burns(harness):
    r = harness["rises"]
    assert r["init"] == OK
    m = _inputs_at(SCENARIOS["rises"]["points"], "mass_ratio", 1.0)
    eta = [p["eta"] for p in r["points"]]
    assert_rel(eta, [ETA_0 / x for x in m], 1e-15, "eta = eta_0 / mass_ratio")
    assert all(b > a for a, b in zip(eta, eta[1:]))  # strictly rising as the mass falls
    assert all(p["cutoff"] == 0 and p["cutoff_time"] == -1.0 for p in r["points"])
    assert all(p["step_status"] == OK for p in r["points"])


def _expect_cutoff(points, k_cut, code, t_cut, eta_before):
    for k, p in enumerate(points):
        if k < k_cut:
            assert p["eta"] == pytest.approx(eta_before[k], rel=1e-15), k
            assert (p["cutoff"], p["cutoff_time"]) == (0, -1.0), k
        else:
            assert p["eta"] == 0.0, k
            assert p["cutoff"] == code, k
            assert p["cutoff_time"] == pytest.approx(t_cut, rel=1e-15, abs=0), k


@pytest.mark.parametrize("scenario, k_cut", [("burnout", 4), ("burnout_between", 3)])
def test_burnout_cuts_off_at_the_first_point_at_or_below_the_burnout_ratio(
    harness, scenario, k_cut
):
    sc = SCENARIOS[scenario]
    m = _inputs_at(sc["points"], "mass_ratio", 1.0)
    burnout = sc["params"]["burnout_mass_ratio"]
    assert min(k for k, x in enumerate(m) if x <= burnout) == k_cut
    points = harness[scenario]["points"]
    _expect_cutoff(points, k_cut, CUTOFF_BURNOUT, points[k_cut]["t"], [ETA_0 / x for x in m])
    assert m[-1] > burnout  # and it stays off when the mass ratio input rises again


def test_upsilon_cutoff_at_the_first_point_at_or_above_the_target(harness):
    sc = SCENARIOS["upsilon"]
    v = _inputs_at(sc["points"], "upsilon", 0.0)
    k_cut = min(k for k, x in enumerate(v) if x >= sc["params"]["upsilon_cutoff"])
    points = harness["upsilon"]["points"]
    _expect_cutoff(points, k_cut, CUTOFF_UPSILON, points[k_cut]["t"], [ETA_0] * len(v))
    assert v[-1] < sc["params"]["upsilon_cutoff"]  # latched although upsilon fell back


@pytest.mark.parametrize("scenario, k_cut", [("time_on_grid", 10), ("time_between", 11)])
def test_time_cutoff_at_the_first_point_at_or_after_t_cutoff(harness, scenario, k_cut):
    points = harness[scenario]["points"]
    t_cutoff = SCENARIOS[scenario]["params"]["t_cutoff"]
    # on the grid, rounding of the accumulated time must not delay the cut-off by a step
    assert abs(points[k_cut]["t"] - round(points[k_cut]["t"] / H_P) * H_P) < 1e-12
    assert points[k_cut]["t"] >= t_cutoff - 1e-12 and points[k_cut - 1]["t"] < t_cutoff - 1e-3
    _expect_cutoff(points, k_cut, CUTOFF_TIME, points[k_cut]["t"], [ETA_0] * len(points))


def test_the_last_input_value_at_a_point_counts(harness):
    p0, p1 = harness["last_value_counts"]["points"]
    assert (p0["eta"], p0["cutoff"]) == (ETA_0, 0)  # 8 then 6 at point 0: not cut off
    assert (p1["eta"], p1["cutoff"]) == (ETA_0, 0)


def test_bad_inputs_are_refused_with_an_error_and_the_last_value_kept(harness):
    pts = harness["bad_inputs"]["points"]
    assert pts[0]["set_status"] == [OK] and pts[0]["eta"] == ETA_0 / 0.8
    for k, name, value in (
        (1, "mass_ratio", "-0.5"),
        (2, "mass_ratio", "1.5"),
        (3, "upsilon", "-1.0"),
        (4, "upsilon", "nan"),
        (5, "upsilon", "inf"),
    ):
        assert pts[k]["set_status"] == [ERROR], k
        assert pts[k]["eta"] == ETA_0 / 0.8, k  # mass_ratio 0.8 and upsilon kept
        assert any(name in m and value in m and "valid range" in m for m in pts[k]["set_log"]), k
        assert pts[k]["step_status"] == OK, k  # the instance lives on
    # 0 is the placeholder of masters that start connections at 0: a warning, value kept
    assert pts[6]["set_status"] == [WARNING] and pts[6]["eta"] == ETA_0 / 0.8
    assert any("no value yet" in m for m in pts[6]["set_log"])
    assert pts[7]["set_status"] == [OK] and pts[7]["eta"] == ETA_0 / 0.5


@pytest.mark.parametrize("i", range(len(BAD_PARAMETERS)))
def test_bad_parameter_fails_initialisation_with_a_logged_error(harness, i):
    name, value = BAD_PARAMETERS[i]
    r = harness[f"bad_parameter_{i}"]
    assert r["init"] == ERROR  # fmi2Error, not fmi2Fatal: the instance survives
    assert any(name in m and repr(value) in m and "valid range" in m for m in r["init_log"])
    p = r["points"][0]
    assert p["eta"] == 0.0  # no thrust from an engine that failed to initialise
    assert p["step_status"] == ERROR


def test_fmu_state_restores_the_engine_before_its_cut_off(harness):
    r = harness["state"]
    assert r["after"] == {"eta": 0.0, "cutoff": CUTOFF_UPSILON, "cutoff_time": 0.5}
    burning = {"eta": 1.0, "cutoff": 0, "cutoff_time": -1.0}  # eta_0 default 1, mass ratio 1
    assert r["restored"] == burning and r["fresh"] == burning
    # restored at t = 0.5: upsilon 8 >= 7 there is the cut-off at that communication point
    assert r["fresh_pending"] == {"eta": 0.0, "cutoff": CUTOFF_UPSILON, "cutoff_time": 0.5}


def test_many_instances_in_one_process(harness):
    assert harness["instances"] == 120  # the child ran them all and exited 0


def test_time_cutoff_through_fmpy_simulate_fmu(propulsion_fmu, tmp_path):
    """fmpy's own loop: inputs at t_k, doStep, outputs recorded at t_k+1 (so a row holds eta of
    the previous point's inputs); the cut-off time on the output grid is hit exactly."""
    r = run_program("propulsion_simulate", propulsion_fmu, cwd=tmp_path, timeout=120)
    t = np.array(r["time"])
    assert np.allclose(t, np.arange(9) * 0.25, rtol=0, atol=1e-12)
    m_prev = 1 - 0.2 * np.maximum(t - 0.25, 0.0)  # the inputs fmpy set before the row's step
    burning = t < 1.5
    assert_rel(np.array(r["eta"])[burning], 0.5 / m_prev[burning], 1e-12, "eta")
    assert np.all(np.array(r["eta"])[~burning] == 0.0)
    assert np.all(np.array(r["cutoff"])[~burning] == CUTOFF_TIME)
    assert np.all(np.array(r["cutoff_time"])[~burning] == 1.5)


# -- 3. the robustness of TAV.fmu's FMI layer (tavfmi.slave_fmi2) ----------------------------------
# Propulsion.fmu is built on the same FMI 2.0 base as TAV.fmu: every get and set is checked, a
# refusal is an error with the reason (never pythonfmu's fmi2Fatal, which loses the instance),
# and a serialized state that does not fit is refused with the current state kept.


@pytest.fixture(scope="module")
def prop_dir(propulsion_fmu, tmp_path_factory):
    return extracted(propulsion_fmu, tmp_path_factory, "propulsion")


def _burning(prop_dir):
    s = Instance(prop_dir, eta_0=0.5, burnout_mass_ratio=0.2)
    assert s.exit() == OK
    s.set("mass_ratio", 0.8)
    assert s.step(0.1)[0] == OK
    return s


def test_refused_gets_and_sets_are_errors_and_the_engine_goes_on(prop_dir):
    s = _burning(prop_dir)
    vr = s.vr
    refused = [
        (lambda: s.fmu.getReal([99]), "fmi2GetReal refused: no variable with value reference 99"),
        (
            lambda: s.fmu.getInteger([vr["eta"]]),
            f"fmi2GetInteger refused: value reference {vr['eta']} (eta) is not an Integer",
        ),
        (
            lambda: s.fmu.setReal([vr["eta"]], [1.0]),
            "fmi2SetReal refused, nothing was set: eta cannot be set: it is an output",
        ),
        (
            lambda: s.fmu.setReal([vr["mass_ratio"], vr["eta_0"]], [0.7, 2.0]),
            "fmi2SetReal refused, nothing was set: eta_0 cannot be set after initialisation",
        ),
        (
            lambda: s.fmu.setInteger([vr["cutoff"]], [1]),
            "fmi2SetInteger refused, nothing was set: cutoff cannot be set: it is an output",
        ),
    ]
    for call, message in refused:
        assert status_of(call) == ERROR, message
        assert s.errors()[-1].startswith(message), s.errors()[-1]
    # nothing was set (not even the valid mass_ratio of the refused call): eta = 0.5 / 0.8
    assert s.get("mass_ratio") == 0.8 and s.get("eta_0") == 0.5
    assert s.get("eta") == 0.5 / 0.8
    assert s.step(0.1)[0] == OK and s.get("cutoff") == 0
    s.close()


def test_a_serialized_state_that_does_not_fit_is_refused_and_the_state_kept(prop_dir):
    """Bytes that are not a state, and a state with an entry of the wrong type or an unknown
    cut-off code (the shim's flag byte, then pythonfmu's JSON): fmi2Error, the state kept; a
    good state still restores."""
    import json

    s = _burning(prop_dir)
    good = s.serialize(s.get_state())
    flag, payload = good[:1], json.loads(bytes(good[1:]).decode())
    bad = [
        b"\x00not json",
        b"\x00[1, 2]",
        flag + json.dumps(dict(payload, latched="x")).encode(),
        flag + json.dumps(dict(payload, latched=7)).encode(),
        flag + json.dumps({k: v for k, v in payload.items() if k != "time"}).encode(),
    ]
    s.set("mass_ratio", 0.1)  # burnout at the next step
    assert s.step(0.1)[0] == OK and s.get("cutoff") == CUTOFF_BURNOUT
    before = s.values(["eta", "cutoff", "cutoff_time", "mass_ratio"])
    for blob in bad:
        state = s.deserialize(blob)
        assert status_of(s.set_state, state) == ERROR, blob
        assert "fmi2SetFMUstate refused, state kept" in s.errors()[-1]
        assert s.values(["eta", "cutoff", "cutoff_time", "mass_ratio"]) == before
        s.free_state(state)
    state = s.deserialize(good)
    assert status_of(s.set_state, state) == OK
    assert s.values(["eta", "cutoff", "mass_ratio"]) == [0.5 / 0.8, 0, 0.8]
    s.free_state(state)
    s.close()
