"""TAV.fmu through real hosts, each instance in a child process (the programs of
tests/programs/): the fmpy command line, OSP's libcosim (libcosimpy) and fmpy's FMU2Slave /
FMU3Slave (FMU state, many instances in one process), for FMI 2.0 and 3.0 and, for the
instances, for the native FMU too.

Every FMU instance runs in a child process: pythonfmu prepends the FMU's resources folder to
sys.path and imports the bundled tavmodel there; in the pytest process (where tavmodel is
already imported) the FMU would silently run the repository's tavmodel instead, and a crash of
an instance would take the whole session down. Results come back as JSON (floats round-trip
exactly through repr), so "bit-identical" is checked with ==.

The oracle is tavmodel.closed_forms (dynamics 1, planet 0: the analytic solutions VI.2/VII.2 and
VI.5/VII.5 of VI.1), evaluated here in the test process; REL (fmu_harness) is the tolerance.
"""

from __future__ import annotations

import csv
import json
import math
import subprocess

import numpy as np
import pytest

import fmu_oracles as oracles
from fmu_harness import BIN, DISCARD, OK, REL, V_O, assert_rel, extracted, run_program
from fmu_src import interface
from tavmodel import closed_forms

OUTPUTS = [v.name for v in interface.VARIABLES if v.causality == "output"]
UPSILON_REST = 0.01  # upsilon_rest default (tavmodel.parameters)
EVENT_NONE, EVENT_ORBIT, EVENT_REST = 0, 1, 2
GLIDE = {"planet": 0, "dynamics": 1, "eta": 0.0, "Lambda": 2.0, "upsilon_0": 10.0}


@pytest.fixture(scope="module")
def fmu_dir(fmu, fmi, tmp_path_factory):
    return extracted(fmu, tmp_path_factory, f"tav{fmi}_hosts")


@pytest.fixture(scope="module")
def fmu2_dir(tav_fmu, tmp_path_factory):
    return extracted(tav_fmu, tmp_path_factory, "tav2_hosts")


# -- 1. the fmpy command line -----------------------------------------------------------------


@pytest.mark.parametrize(
    "v0, Lam, eta",
    [
        (5.0, 3.0, 0.5),  # s = 0.5: boost, orbit at tau = 49.9, after the stop time
        (5.0, 3.0, 1.0),  # s = 2: boost, orbit at tau = 17.9, before the stop time
    ],
    ids=["boost-no-orbit", "boost-to-orbit"],
)
def test_fmpy_cli_boost_matches_closed_forms(fmu, fmi, tmp_path, v0, Lam, eta):
    stop, h = 30.0, 0.1
    out = tmp_path / "out.csv"
    cmd = [
        str(BIN / "fmpy"),
        "simulate",
        str(fmu),
        "--start-values",
        "dynamics",
        "1",
        "upsilon_0",
        repr(v0),
        "Lambda",
        repr(Lam),
        "eta",
        repr(eta),
        "--stop-time",
        repr(stop),
        "--output-interval",
        repr(h),
        "--output-file",
        str(out),
    ]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    with open(out, newline="") as f:
        rows = list(csv.DictReader(f))
    assert rows, "empty result"
    col = {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}
    t, event = col["time"], col["event"].astype(int)

    t_orbit = float(closed_forms.time_to_orbit(v0, Lam, eta, V_O))
    flying = event == EVENT_NONE
    if t_orbit < stop:
        # the flight stops in the step (t_k, t_k + h] that contains the orbit and fmpy records
        # the event point as the last row: FMI 2.0 stamps it with fmi2LastSuccessfulTime, the
        # event time; fmpy's command line allows no early return in FMI 3.0, so there it is
        # stamped with the end of that step
        k = math.floor(t_orbit / h + 1e-9)
        assert list(event[:-1]) == [EVENT_NONE] * (len(rows) - 1)
        assert event[-1] == EVENT_ORBIT
        assert t[-2] == pytest.approx(k * h, abs=1e-9)
        if fmi == 2:
            assert t[-1] == col["event_time"][-1] and t[-2] < t[-1] <= t[-2] + h
        else:
            assert t[-1] == pytest.approx(math.ceil(t_orbit / h) * h, abs=1e-9)
        last = {name: c[-1] for name, c in col.items()}
        assert last["event_time"] == pytest.approx(t_orbit, rel=1e-9, abs=0)
        assert last["tau"] == pytest.approx(t_orbit, rel=1e-9, abs=0)
        assert last["upsilon"] == pytest.approx(V_O, rel=1e-12, abs=0)
        assert_rel(
            last["Delta"], closed_forms.distance_to_orbit(v0, Lam, eta, V_O), REL, "Delta at orbit"
        )
        # at orbit speed equilibrium needs no lift: mu = 0 (V.7)
        assert last["mu"] == 0.0
        flying[-1] = False
    else:
        assert (event == EVENT_NONE).all()
        assert (col["event_time"] == -1.0).all()
        assert t[-1] == pytest.approx(stop, abs=1e-9)
        assert len(rows) == round(stop / h) + 1

    tf = t[flying]
    assert np.all(np.diff(tf) > 0)
    assert np.allclose(np.diff(tf), h, rtol=0, atol=1e-9)
    # the FMU's time is tau in planet mode 0
    assert np.allclose(col["tau"][flying], tf, rtol=1e-14, atol=1e-12)
    assert_rel(
        col["upsilon"][flying], closed_forms.upsilon(tf, v0, Lam, eta, V_O), REL, "upsilon(tau)"
    )
    assert_rel(
        col["Delta"][flying], closed_forms.distance(tf, v0, Lam, eta, V_O), REL, "Delta(tau)"
    )
    # the mass burns at the constant rate of IV.8: m/m0 = exp(-eta tau / i_sp), i_sp = 10
    assert_rel(
        col["mass_ratio"][flying], closed_forms.mass_ratio(tf, eta, 10.0), REL, "mass_ratio(tau)"
    )


# -- 2. libcosim (FMI 2.0) --------------------------------------------------------------------


def _cosim(tav_fmu, stop, step, params):
    return run_program(
        "cosim_run", tav_fmu, round(stop * 1e9), round(step * 1e9), json.dumps(params)
    )


def test_libcosim_glide_matches_closed_forms(tav_fmu):
    v0, Lam, eta = GLIDE["upsilon_0"], GLIDE["Lambda"], GLIDE["eta"]
    t_rest = float(closed_forms.tau_from_upsilon(UPSILON_REST, v0, Lam, eta, V_O))
    stop, h = 20.0, 0.1
    assert stop < t_rest  # 22.1: the run ends before rest
    r = _cosim(tav_fmu, stop, h, GLIDE)
    assert r["ok"] is True
    assert r["t_ns"] == round(stop * 1e9)
    s = r["samples"]["upsilon"]
    n = round(stop / h)
    assert s["step"] == list(range(1, n + 1))
    assert s["t_ns"] == [k * round(h * 1e9) for k in range(1, n + 1)]
    tau = np.array(s["t_ns"]) / 1e9
    assert np.allclose(r["samples"]["tau"]["values"], tau, rtol=1e-14, atol=1e-12)
    assert_rel(s["values"], closed_forms.upsilon(tau, v0, Lam, eta, V_O), REL, "upsilon(tau)")
    assert_rel(
        r["samples"]["Delta"]["values"],
        closed_forms.distance(tau, v0, Lam, eta, V_O),
        REL,
        "Delta(tau)",
    )
    assert r["last"]["upsilon"] == s["values"][-1]
    assert r["last_event"] == EVENT_NONE and r["last"]["event_time"] == -1.0


def test_libcosim_stops_cleanly_at_rest(tav_fmu):
    """The glide reaches rest (upsilon_rest = 0.01) at tau = 22.1015, inside the step
    (22.1, 22.2]: fmi2DoStep returns Discard there and libcosim ends the run.

    libcosim does not read the outputs after a failed step: its observers keep the values of the
    last completed communication point (22.1), not the event point the FMU's outputs hold
    (upsilon = upsilon_rest, event = 2; checked through fmpy in test_fmpy_cli_* and
    test_the_outputs_hold_the_rest_point)."""
    v0, Lam, eta = GLIDE["upsilon_0"], GLIDE["Lambda"], GLIDE["eta"]
    t_rest = float(closed_forms.tau_from_upsilon(UPSILON_REST, v0, Lam, eta, V_O))
    h = 0.1
    k = math.floor(t_rest / h)  # the last completed step ends at k h
    assert k * h < t_rest <= (k + 1) * h
    r = _cosim(tav_fmu, 30.0, h, GLIDE)  # no crash: the child exited 0
    assert r["ok"] is False  # simulate_until reports the failure
    assert r["t_ns"] == k * round(h * 1e9)
    assert r["ok2"] is False and r["t_ns_after"] == r["t_ns"]  # and the time stops there
    s = r["samples"]["upsilon"]
    assert s["step"] == list(range(1, k + 1))
    tau = np.array(s["t_ns"]) / 1e9
    assert_rel(s["values"], closed_forms.upsilon(tau, v0, Lam, eta, V_O), REL, "upsilon(tau)")
    last = r["last"]["upsilon"]
    assert last == s["values"][-1]
    assert last == pytest.approx(
        float(closed_forms.upsilon(k * h, v0, Lam, eta, V_O)), rel=REL, abs=0
    )
    assert UPSILON_REST < last < 0.02  # one step before rest


def test_the_outputs_hold_the_rest_point(fmu_dir, fmi):
    """The contract libcosim cannot show: after the step that reaches rest (FMI 2.0: fmi2Discard,
    fmi2Terminated; FMI 3.0: terminateSimulation), the outputs are the event point and the last
    successful time is the event time."""
    v0, Lam, eta = GLIDE["upsilon_0"], GLIDE["Lambda"], GLIDE["eta"]
    t_rest = float(closed_forms.tau_from_upsilon(UPSILON_REST, v0, Lam, eta, V_O))
    r = run_program("fly_to_stop", fmu_dir, json.dumps(GLIDE), 0.1)
    assert r["status"] == (DISCARD if fmi == 2 else OK)
    assert r["terminated"] is True
    out = r["outputs"]
    assert out["event"] == EVENT_REST
    assert out["upsilon"] == pytest.approx(UPSILON_REST, rel=1e-12, abs=0)
    assert out["event_time"] == pytest.approx(t_rest, rel=1e-9, abs=0)
    assert r["last_successful_time"] == out["event_time"]
    assert out["tau"] == pytest.approx(t_rest, rel=1e-9, abs=0)
    # Delta at upsilon_rest from VII.7 (Delta(v), independent of the time)
    assert_rel(
        out["Delta"],
        closed_forms.distance_from_upsilon(UPSILON_REST, v0, Lam, eta, V_O),
        REL,
        "Delta at rest",
    )
    assert r["t"] < t_rest <= r["t"] + 0.1 + 1e-12


# -- 3. FMU state ----------------------------------------------------------------------------

# the replay cases (variable step sizes, input changes around the state): fmu_oracles.py
STEPS, K, STATE_CASES = oracles.STATE_STEPS, oracles.STATE_K, oracles.STATE_CASES


def _replay(fmu_dir, dynamics, case):
    cfg = dict(params=oracles.state_params(dynamics), steps=STEPS, k=K, **STATE_CASES[case])
    return run_program("state_replay", fmu_dir, json.dumps(cfg))


@pytest.mark.parametrize("case", list(STATE_CASES))
@pytest.mark.parametrize("dynamics", [1, 2, 3])
def test_fmu_state_replay_is_bit_identical(fmu_dir, dynamics, case):
    """A state taken mid-flight, restored on its instance (twice), from its serialized bytes,
    and into a fresh instance: the outputs at the state's time come back, and the same steps
    and inputs replayed give the same rows, bit for bit."""
    r = _replay(fmu_dir, dynamics, case)
    names, ref = r["names"], r["reference"]
    # the run is a real one: every step succeeded, the time advanced, the state moved
    assert all(row[0] == OK for row in r["head"] + ref), [row[0] for row in r["head"] + ref]
    i_tau, i_v = 1 + names.index("tau"), 1 + names.index("upsilon")
    assert ref[-1][i_tau] == pytest.approx(sum(STEPS), rel=1e-12)
    assert r["head"][-1][i_tau] == pytest.approx(sum(STEPS[:K]), rel=1e-12)
    assert ref[-1][i_v] != r["at_k"][i_v - 1]
    for key in ("set", "set-again", "deserialized", "fresh-instance"):
        assert r["restored"][key] == r["at_k"], key  # the outputs at the state's time ...
        assert r["replays"][key] == ref, key  # ... and the same rows, bit for bit
    assert r["blob_size"] > 0 and r["errors"] == []


def test_fmu_state_input_change_after_restore_changes_the_run(fmu_dir):
    """A control: the replay test above could pass trivially if the inputs set around the state
    were ignored. With the step change of eta the tail must differ from the constant tail and,
    in dynamics 1, follow the closed forms from the state's point (tau_k, v_k) on."""
    tails = {case: _replay(fmu_dir, 1, case) for case in STATE_CASES}
    names = tails["constant"]["names"]
    i_v = names.index("upsilon")
    const, change = tails["constant"], tails["eta-step-change"]
    assert const["at_k"] == change["at_k"]
    # setting eta just before or just after getFMUstate leaves the same FMU before the next step
    assert tails["state-after-eta-change"]["reference"] == change["reference"]
    assert const["reference"][0][1 + i_v] < const["at_k"][i_v]  # glide: slowing
    assert change["reference"][0][1 + i_v] > change["at_k"][i_v]  # eta 0.8, L/D 2: boost
    # closed forms from the state's point (tau_k, v_k) with the new inputs, up to the Lambda
    # change 15 steps later
    t = np.cumsum(STEPS)
    tau_k, v_k = t[K - 1], change["at_k"][i_v]
    assert_rel(v_k, closed_forms.upsilon(tau_k, 10.0, 2.0, 0.0, V_O), REL, "upsilon at the state")
    got = [row[1 + i_v] for row in change["reference"][:15]]
    assert_rel(
        got,
        closed_forms.upsilon(t[K : K + 15] - tau_k, v_k, 2.0, 0.8, V_O),
        REL,
        "upsilon after the step change of eta",
    )


# -- 4. many instances in one process ----------------------------------------------------------

MULTI = [
    {"dynamics": 1, "upsilon_0": 10.0, "Lambda": 2.0, "eta": 0.0},
    {"dynamics": 1, "upsilon_0": 15.0, "Lambda": 3.0, "eta": 1.0},  # orbit at tau = 4.74
    {"dynamics": 1, "upsilon_0": 6.0, "Lambda": 2.0, "eta": 0.0, "upsilon_rest": 5.0},  # 2.18
    {"dynamics": 2, "upsilon_0": 8.0, "Lambda": 4.0, "eta": 0.3, "i_sp": 5.0},
    {"dynamics": 3, "upsilon_0": 10.0, "Lambda": 2.0, "eta": 0.0, "theta_0": -0.05},
    {"dynamics": 3, "upsilon_0": 12.0, "Lambda": 3.0, "eta": 0.5, "mu_0": 0.002, "rtol": 1e-10},
    {"planet": 1, "dynamics": 1, "V_0": 5000.0, "Lambda": 2.0, "eta": 0.2},
    {"planet": 2, "dynamics": 3, "V_0": 3000.0, "h_0": 30000.0, "Lambda": 1.5, "eta": 0.0},
]
MULTI_STEPS = [[0.1, 0.25, 0.05, 0.3][i % 4] for i in range(60)]


def test_eight_alternating_instances_equal_their_solo_runs(fmu_dir, fmi):
    args = (fmu_dir, json.dumps(MULTI), json.dumps(MULTI_STEPS))
    together = run_program("alternating", *args, "alternate")
    for i, cfg in enumerate(MULTI):
        solo = run_program("alternating", *args, i)[str(i)]
        assert together[str(i)] == solo, f"instance {i} {cfg}: alternating run != solo run"
    # the configurations differ (the comparison is not trivial) and the stops happened
    finals = [tuple(together[str(i)][-1][1:]) for i in range(len(MULTI))]
    assert len(set(finals)) == len(MULTI)
    stop = DISCARD if fmi == 2 else OK  # FMI 3.0 stops with terminateSimulation, status OK
    statuses = {i: [row[0] for row in together[str(i)]] for i in range(len(MULTI))}
    for i, code in ((1, EVENT_ORBIT), (2, EVENT_REST)):
        assert statuses[i][-1] == stop and len(statuses[i]) < len(MULTI_STEPS), i
        assert together[str(i)][-1][1 + OUTPUTS.index("event")] == code
    for i in (0, 3, 4, 5, 6, 7):
        assert statuses[i] == [OK] * len(MULTI_STEPS), (i, statuses[i])


CYCLES = 100
CYCLE_RSS = 4 * 2**20  # bytes, cycles 10 -> 100 (tests/fmu/test_reliability.py's bound)


@pytest.mark.parametrize("build", ["fmi2", "fmi3", "native-fmi2", "native-fmi3"])
def test_hundred_instantiate_free_cycles(build, request, tmp_path_factory):
    """100 cycles of instantiate, initialise (dynamics 1, 2, 3 in turn), three steps, free, in one
    process through fmpy: no crash, every status OK, the same outputs in every cycle of one
    dynamics (three distinct results), dynamics 1 on its closed form, RSS from cycle 10 to 100
    within the bound of tests/fmu/test_reliability.py (fmpy's own objects add ~20 KB a cycle)."""
    fixture = {
        "fmi2": "tav_fmu",
        "fmi3": "tav3_fmu",
        "native-fmi2": "native_fmu",
        "native-fmi3": "native3_fmu",
    }[build]
    fmu_dir = extracted(request.getfixturevalue(fixture), tmp_path_factory, f"cycles_{build}")
    r = run_program("tav_cycles", fmu_dir, CYCLES)
    assert r["cycles"] == CYCLES and r["statuses"] == [OK]
    assert {k: len(v) for k, v in r["finals"].items()} == {"1": 1, "2": 1, "3": 1}
    (row,) = r["finals"]["1"]
    assert row[r["names"].index("upsilon")] == pytest.approx(
        float(closed_forms.upsilon(1.5, 10.0, 2.0, 0.0, V_O)), rel=REL, abs=0
    )
    assert r["rss"][-1] - r["rss"][9] < CYCLE_RSS
