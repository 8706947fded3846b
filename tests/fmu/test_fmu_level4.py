"""Dynamics 4 through build/TAV.fmu and build/fmi3/TAV.fmu (fmpy): planet mode with the
parameters `rotation` and `atmosphere`.

The FMU runs tavmodel's PlanetFlight: flown to the same communication points with the same
input changes, the library in this process and the FMU give the same outputs bit for bit (a
communication step is an advance to its end, an input change a restart there, on both sides).
The physics of level 4 itself is tested in tests/model/test_level4_flight.py and
tests/model/test_planet_flight_level4.py; here, what the FMU adds: each setting reaches the model
(the start's dynamic pressure and Mach number are US 1976's at 80 km, or the isothermal
atmosphere's; east lengthens an Earth glide, west shortens it), the stops (ground, rest) by
each FMI version's rules with the exact event time, the refusals (fmi2Error/fmi3Error, the log
naming the parameter, its value and why, the instance kept), and rollback.
"""

import csv
import math
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

import fmu_oracles as oracles
from fmu_harness import DISCARD, ERROR, OK, TERMINATED, Instance, extracted, status_of
from fmu_src import interface
from tavmodel import planets
from tavmodel.codes import EVENT_CODES
from tavmodel.planet_flight import PlanetFlight

#: an Earth lifting glide from 6 km/s at 80 km (docs/fidelity.md's), engine on for 100 s
START = dict(planet=1, dynamics=4, V_0=6000.0, h_0=80000.0, theta_0=0.0, Lambda=1.0, eta=0.3)
#: (time [s], inputs set at that communication point): the engine off, then more lift
CHANGES = {100.0: dict(eta=0.0), 400.0: dict(Lambda=1.5)}
STEP = 10.0
#: every output of the FMU, from its interface table
OUTPUTS = [v.name for v in interface.VARIABLES if v.causality == "output"]


def _library_outputs(f, reason=None):
    """The FMU's outputs as PlanetFlight f gives them: the event as its code, and event_time
    -1 while flying (the FMU starts at t = 0, so f.event_time is the FMU's time then)."""
    special = {
        "event": EVENT_CODES.get(reason, 0),
        "event_time": -1.0 if f.event_time is None else f.event_time,
    }
    return [special[n] if n in special else getattr(f, n) for n in OUTPUTS]


SETTINGS = [(0, 0), (1, 0), (2, 0), (0, 1), (1, 1), (2, 1)]


@pytest.fixture(scope="module")
def fmu_dir(fmu, fmi, tmp_path_factory):
    return extracted(fmu, tmp_path_factory, f"tav{fmi}_level4")


def _library(rotation, atmosphere, **kw):
    args = {k: v for k, v in dict(START, **kw).items() if k != "planet"}
    return PlanetFlight(
        planets.get(START["planet"]), rotation=rotation, atmosphere=atmosphere, **args
    )


def _stopped(s, status, flags):
    """Did this step stop the flight, by the version's rules (FMI 2.0: fmi2Discard with
    fmi2Terminated; FMI 3.0: OK with terminateSimulation)?"""
    if s.fmi3:
        assert status == OK, s.errors()
        return flags[1]
    assert status in (OK, DISCARD), s.errors()
    assert bool(s.fmu.getBooleanStatus(TERMINATED)) is (status == DISCARD)
    return status == DISCARD


def _last_successful_time(s, flags):
    from fmpy.fmi2 import fmi2LastSuccessfulTime

    return flags[3] if s.fmi3 else s.fmu.getRealStatus(fmi2LastSuccessfulTime)


def _fly_both(s, f, step=STEP, changes=CHANGES, max_steps=2000):
    """Step the FMU instance s and the library flight f to the same points, with the same input
    changes, comparing every output after each step; returns the last step's flags."""
    for _ in range(max_steps):
        if s.t in changes:
            for name, value in changes[s.t].items():
                s.set(name, value)
            eta, Lam = changes[s.t].get("eta", f.eta), changes[s.t].get("Lambda", f.Lambda)
            f.set_inputs(eta, Lam)
        t = s.t
        status, flags = s.step(step)
        stopped = _stopped(s, status, flags)
        reason = f.advance(t + step)
        assert stopped is (reason is not None), (t, reason)
        assert s.values(OUTPUTS) == _library_outputs(f, reason), t
        if stopped:
            assert s.get("event_time") == f.t == _last_successful_time(s, flags)
            assert t < f.t < t + step
            return reason
    raise AssertionError("no stop")


@pytest.mark.parametrize("rotation, atmosphere", SETTINGS)
def test_an_earth_glide_at_dynamics_4_is_planetflight_s_bit_for_bit(fmu_dir, rotation, atmosphere):
    s = Instance(fmu_dir, rotation=rotation, atmosphere=atmosphere, **START)
    f = _library(rotation, atmosphere)
    assert s.exit() == OK, s.errors()
    assert s.values(OUTPUTS) == _library_outputs(f)
    assert _fly_both(s, f) == "ground"
    assert s.get("event") == 3 and 0.0 <= s.get("h") < 1e-6  # the ground is h = 0
    s.close()


def test_each_rotation_reaches_the_flight(fmu_dir):
    """Flying due east the planet turns under the vehicle with it: the Coriolis term 2 Omega V
    lifts it and the glide lasts longer; due west it sinks sooner (Earth: +10.7 % and -7.5 %,
    docs/fidelity.md); the start is the same planet-relative state."""
    times = {}
    for rotation in (0, 1, 2):
        s = Instance(fmu_dir, rotation=rotation, atmosphere=0, **dict(START, eta=0.0))
        assert s.exit() == OK
        assert s.get("V") == 6000.0 and s.get("h") == 80000.0
        for _ in range(2000):
            status, flags = s.step(STEP)
            if _stopped(s, status, flags):
                break
        assert s.get("event") == 3
        times[rotation] = s.get("event_time")
        s.close()
    assert times[1] > 1.05 * times[0] and times[2] < 0.95 * times[0], times


# US Standard Atmosphere 1976 (NOAA-S/T 76-1562, Table I) at 80 km geometric altitude
US1976_80KM_DENSITY = 1.8458e-5  # kg/m3
US1976_80KM_TEMPERATURE = 198.639  # K


@pytest.mark.parametrize("atmosphere", [0, 1])
def test_each_atmosphere_reaches_the_flight(fmu_dir, atmosphere):
    """At the start (initialisation outputs) q = rho V^2/2 and Mach = V/sqrt(gamma R_s T) of the
    atmosphere chosen: US 1976's published 80 km values (5 digits), or the planet's isothermal
    atmosphere rho = p0/(R_s T) exp(-h/H)."""
    e = planets.EARTH
    s = Instance(fmu_dir, rotation=0, atmosphere=atmosphere, **START)
    assert s.exit() == OK
    if atmosphere:
        rho, T, rel = US1976_80KM_DENSITY, US1976_80KM_TEMPERATURE, 1e-4
    else:
        rho, T, rel = e.p0 / (e.R_s * e.T) * math.exp(-80000.0 / e.H), e.T, 1e-12
    assert s.get("q") == pytest.approx(0.5 * rho * 6000.0**2, rel=rel)
    assert s.get("Mach") == pytest.approx(6000.0 / math.sqrt(e.gamma * e.R_s * T), rel=rel)
    s.close()


def test_the_rest_stop_at_dynamics_4(fmu_dir):
    """V_rest = 1 km/s is reached high above the ground: the step that reaches it stops (FMI 2.0
    fmi2Discard, FMI 3.0 terminateSimulation) at the exact event time, V = V_rest there, and a
    further step is refused with an error and moves nothing."""
    s = Instance(fmu_dir, rotation=2, atmosphere=1, V_rest=1000.0, **START)
    f = _library(2, 1, V_rest=1000.0)
    assert s.exit() == OK
    assert _fly_both(s, f) == "rest"
    assert s.get("event") == 2 and s.get("V") == pytest.approx(1000.0, rel=1e-9)
    assert s.get("h") > 10000.0
    oracles.steps_after_the_stop(s, "rest", STEP)
    s.close()


REFUSALS = [  # (parameters, what the one error line says)
    (dict(planet=1, dynamics=4, rotation=3), "rotation = 3 is not one of [0, 1, 2]"),
    (dict(planet=1, dynamics=4, atmosphere=2), "atmosphere = 2 is not one of [0, 1]"),
    (
        dict(planet=0, dynamics=4),
        "dynamics = 4 needs a planet: levels 4 and 5 fly over a spherical planet, in planet mode "
        "only",
    ),
    (
        dict(planet=1, dynamics=3, rotation=1),
        "rotation = 1 is valid only at dynamics 4 and 5 (dynamics "
        "= 3 flies a non-rotating planet in its isothermal "
        "atmosphere); the valid value at dynamics 3 is 0",
    ),
    (dict(planet=0, dynamics=1, atmosphere=1), "atmosphere = 1 is valid only at dynamics 4"),
    (dict(planet=0, dynamics=5), "dynamics = 5 needs a planet: levels 4 and 5 fly over"),
    (dict(planet=1, dynamics=5, rotation=2), "rotation = 2 is not valid at dynamics 5"),
    (dict(planet=2, dynamics=4, latitude_0=0.3), "latitude_0 = 0.3 is valid only at dynamics 5"),
    (dict(planet=0, dynamics=2, gravity=1), "gravity = 1 is valid only at dynamics 5"),
    (dict(planet=3, dynamics=3, sigma=0.2), "sigma = 0.2 is valid only at dynamics 5"),
    (
        dict(planet=1, dynamics=5, V_0=7920.0, h_0=0.0, heading_0=0.0),
        "V_0 = 7920.0 m/s is outside the valid range (0, 7904.45) m/s at h_0 = 0.0 m",
    ),
    (
        dict(planet=2, dynamics=4, V_0=3400.0, h_0=80000.0, rotation=1),
        "V_0 = 3400.0 m/s is outside the valid range (0, ",
    ),
]


@pytest.mark.parametrize("params, text", REFUSALS, ids=[str(p) for p, _ in REFUSALS])
def test_level4_refusals_fail_initialisation_and_keep_the_instance(fmu_dir, params, text):
    s = Instance(fmu_dir, **params)
    assert s.exit() == ERROR
    (msg,) = s.errors()
    assert msg.startswith("initialisation failed: ") and text in msg, msg
    assert s.step(1.0)[0] == ERROR and s.errors()[-1] == msg
    assert all(math.isfinite(x) for x in s.outputs())
    assert s.reset() == OK  # the instance survives and flies the defaults
    assert s.exit() == OK and s.step(0.5)[0] == OK
    s.close()


def test_rotation_is_fixed_once_flying(fmu_dir):
    """A parameter of variability fixed set after initialisation is refused; the flight goes on
    as the library's with the rotation it started with."""
    s = Instance(fmu_dir, rotation=1, atmosphere=1, **START)
    f = _library(1, 1)
    assert s.exit() == OK and s.step(STEP)[0] == OK
    f.advance(STEP)
    before = s.outputs()
    assert status_of(s.set, "rotation", 2) == ERROR and "rotation" in s.errors()[-1]
    assert s.get("rotation") == 1 and s.outputs() == before
    assert _fly_both(s, f, changes={}) == "ground"
    s.close()


def test_a_level4_state_replays_bit_for_bit(fmu_dir):
    """getFMUstate mid-glide, serialized and read back, replays the same steps exactly."""
    s = Instance(fmu_dir, rotation=1, atmosphere=1, **START)
    assert s.exit() == OK
    for _ in range(20):
        assert s.step(STEP)[0] == OK
    t0 = s.t
    blob = s.serialize(s.get_state())
    run = []
    for _ in range(15):
        assert s.step(STEP)[0] == OK
        run.append(s.outputs())
    s.set_state(s.deserialize(blob))
    s.t = t0
    replay = []
    for _ in range(15):
        assert s.step(STEP)[0] == OK
        replay.append(s.outputs())
    assert replay == run
    s.close()


def test_the_fmpy_simulate_command_of_the_docs_flies_planetflight_s_flight(fmu, tmp_path):
    """The `fmpy simulate` command that docs/fidelity.md shows, run as printed (on this
    version's TAV.fmu): every row of its table is PlanetFlight's at that time, bit for bit."""
    root = Path(__file__).resolve().parents[2]
    page = (root / "docs" / "fidelity.md").read_text()
    block = re.search(r"```bash\n(fmpy simulate build/TAV\.fmu .*?)```", page, re.S).group(1)
    argv = shlex.split(block.replace("\\\n", " "))
    assert argv[:3] == ["fmpy", "simulate", "build/TAV.fmu"]
    out = tmp_path / "out.csv"
    fmpy = Path(sys.executable).with_name("fmpy")
    cmd = [str(fmpy), "simulate", str(fmu), *argv[3:], "--output-file", str(out)]
    run = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout + run.stderr
    integers = {v.name for v in interface.VARIABLES if v.type == "Integer"}
    cut = argv.index("--stop-time")
    pairs = argv[argv.index("--start-values") + 1 : cut]
    kw = {k: (int if k in integers else float)(v) for k, v in zip(pairs[::2], pairs[1::2])}
    stop = float(argv[cut + 1])
    step = float(argv[argv.index("--output-interval") + 1])
    planet = planets.get(kw.pop("planet"))
    f = PlanetFlight(planet, **kw)
    with open(out, newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == round(stop / step) + 1
    for i, row in enumerate(rows):
        t = float(row["time"])
        assert t == i * step
        if t > 0.0:
            f.advance(t)
        expected = _library_outputs(f)
        got = [float(row[n]) for n in OUTPUTS]
        assert got == expected, t
