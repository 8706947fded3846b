"""tavmodel.PlanetFlight: a dimensional flight over a planet, in seconds, without an FMU.

Oracles: the planet-mode cases of fmu_oracles.py (the scales V = V_H upsilon, D = 2 H Delta,
t = t_H tau; q and Mach from the planets' isothermal atmospheres; the mass flow in seconds;
dynamics 1 against its closed form), flown here by the library alone; the FMU's planet mode is
this object (tav_logic maps the FMI variables onto it), so its outputs equal the library's
bit for bit; refusals name the argument, its value and its range; a state replays bit for bit.
"""

import math

import numpy as np
import pytest

import fmu_oracles as oracles
from fmu_harness import OK, Instance, extracted
from fmu_src import interface
from tavmodel import PlanetFlight, codes, planets
from tavmodel.integrator import IntegrationError

#: the FMU's outputs that PlanetFlight has as attributes (event and event_time it gives as
#: reason and event_time), from the interface table
COLUMNS = [
    v.name
    for v in interface.VARIABLES
    if v.causality == "output" and v.name not in ("event", "event_time")
]
#: PlanetFlight's reason (None flying) -> the FMU's event code
EVENT_CODES = {None: 0, **codes.EVENT_CODES}


def fly(stop, dt, inputs=None, planet=1, start_time=0.0, **args):
    """`sim` of fmu_oracles for the library: a row every dt seconds from start_time, the last one
    at the stop's time if the flight stops (as an importer stamps it with the last successful
    time); returns (a structured array with fmpy's columns, [])."""
    assert inputs is None
    f = PlanetFlight(planets.get(planet), **args)
    rows = []

    def row(t):
        rows.append(
            (
                t,
                *(getattr(f, c) for c in COLUMNS),
                EVENT_CODES[f.reason],
                -1.0 if f.event_time is None else start_time + f.event_time,
            )
        )

    row(start_time)
    n = int(round((stop - start_time) / dt))
    for k in range(1, n + 1):
        if f.advance(k * dt) is not None:
            row(start_time + f.event_time)
            break
        row(start_time + k * dt)
    names = ["time"] + COLUMNS + ["event", "event_time"]
    return np.array(rows, dtype=[(n_, int if n_ == "event" else float) for n_ in names]), []


@pytest.mark.parametrize("index", [1, 2, 3, 4])
@pytest.mark.parametrize("dynamics", [1, 3])
def test_planet_scales(index, dynamics):
    oracles.planet_scales(fly, index, dynamics)


def test_altitude_follows_mu_on_a_high_arc():
    oracles.high_arc_altitude(fly)


def test_altitude_capped_only_at_orbit():
    oracles.altitude_at_orbit(fly)


def test_the_earth_boost_glide_of_the_tour():
    """The README's library mission: a boost at 0.6 g for 300 s from 2 km/s, then a glide at
    L/D = 4 (dynamics 2) to the ground. Independent checks: the mass ratio after the boost is
    exp(-g eta t/(g0 I_sp)) [IV.8 in seconds], the stop is the ground (h = 0) at the time the
    event reports, and the distance is 2 H Delta."""
    earth = planets.EARTH
    f = PlanetFlight(
        "Earth", dynamics=2, ballistic_coefficient=400.0, V_0=2000.0, eta=0.6, Lambda=4.0
    )
    assert f.advance(300.0) is None and f.event_time is None
    assert f.t == 300.0
    assert f.mass_ratio == pytest.approx(
        math.exp(-earth.g * 0.6 * 300.0 / (9.80665 * 400.0)), rel=1e-10
    )
    f.set_inputs(0.0, 4.0)
    assert f.advance(4000.0) == "ground"
    assert f.event_time == f.t == pytest.approx(f.tau * earth.t_H, rel=1e-15)
    assert 300.0 < f.event_time < 4000.0 and f.h == 0.0
    assert f.D == pytest.approx(2 * earth.H * f.Delta, rel=1e-13)
    assert f.advance(5000.0) == "ground" and f.t == f.event_time  # the stop is for good


def test_a_planet_by_name_or_object_is_the_same_flight():
    a = PlanetFlight("mars", V_0=3000.0, Lambda=2.0)
    b = PlanetFlight(planets.MARS, V_0=3000.0, Lambda=2.0)
    for f in (a, b):
        f.advance(50.0)
    assert [getattr(a, c) for c in COLUMNS] == [getattr(b, c) for c in COLUMNS]


@pytest.mark.parametrize(
    "args, words",
    [
        (dict(V_0=8000.0), ["V_0 = 8000.0 m/s", "Earth's orbital speed"]),
        (dict(V_0=-1.0), ["V_0 = -1.0", "(0, inf) m/s"]),
        (dict(ballistic_coefficient=0.0), ["ballistic_coefficient = 0.0", "[0.001, 1e+07] kg/m2"]),
        (dict(I_sp=0.0), ["I_sp = 0.0", "(0, inf) s"]),
        (dict(dynamics=3, h_0=-5.0), ["h_0 = -5.0", "[0, 1e+06] m"]),
        (dict(V_rest=3000.0, V_0=2000.0), ["upsilon_rest = ", "valid range"]),
        (dict(dynamics=6), ["dynamics = 6 is not one of [1, 2, 3, 4, 5]"]),
        (dict(Lambda=0.0), ["Lambda = 0.0", "[1e-06, 100]"]),
    ],
)
def test_refusals_name_the_argument_its_value_and_its_range(args, words):
    with pytest.raises(ValueError) as e:
        PlanetFlight("Earth", **args)
    for w in words:
        assert w in str(e.value), (w, str(e.value))


def test_a_refused_input_leaves_the_flight_as_it_was():
    f = PlanetFlight("Earth", V_0=3000.0, Lambda=3.0)
    f.advance(20.0)
    before = [getattr(f, c) for c in COLUMNS] + [f.eta, f.Lambda]
    with pytest.raises(ValueError, match="eta = -1.0"):
        f.set_inputs(-1.0, 3.0)
    assert [getattr(f, c) for c in COLUMNS] + [f.eta, f.Lambda] == before


def test_a_step_past_the_least_mass_ratio_is_refused_with_the_state_kept():
    """A burn that would leave m/m0 below e^-700 (planet mode has a ground) raises, and the
    flight stays where it was."""
    f = PlanetFlight("Earth", dynamics=1, V_0=1000.0, eta=2.0, Lambda=2.0, I_sp=1.0)
    f.advance(1.0)
    before = [getattr(f, c) for c in COLUMNS]
    with pytest.raises(IntegrationError, match="mass ratio"):
        f.advance(1e4)
    assert [getattr(f, c) for c in COLUMNS] == before


def test_a_state_replays_bit_for_bit():
    def venus():
        return PlanetFlight("Venus", dynamics=3, V_0=6000.0, h_0=80e3, theta_0=-0.02, Lambda=1.5)

    def fly_on(f):  # from t = 30 s, an input change at the fifth point
        rows = []
        for k in range(1, 20):
            if k == 5:
                f.set_inputs(0.3, 2.0)
            f.advance(30.0 + 5.0 * k)
            rows.append([getattr(f, c) for c in COLUMNS])
        return rows

    f = venus()
    f.advance(30.0)
    state = f.get_state()
    rows = fly_on(f)
    g = venus()
    g.set_state(state)
    replay = fly_on(g)
    assert replay == rows and rows[0] != rows[-1]


@pytest.fixture(scope="module")
def fmu_dir(tav_fmu, tmp_path_factory):
    return extracted(tav_fmu, tmp_path_factory, "tav2_planet")


@pytest.mark.parametrize("planet, dynamics", [(1, 1), (2, 2), (3, 3), (4, 1)])
def test_the_fmu_planet_mode_is_this_flight(fmu_dir, planet, dynamics):
    """The FMU's planet mode (build/TAV.fmu) and PlanetFlight from the same arguments: the same
    outputs, bit for bit, at every communication point, an input change included."""
    args = dict(
        dynamics=dynamics,
        V_0=0.4 * planets.get(planet).upsilon_o * planets.get(planet).V_H,
        h_0=60e3,
        Lambda=2.5,
        eta=0.1,
        I_sp=300.0,
        ballistic_coefficient=250.0,
    )
    s = Instance(fmu_dir, planet=planet, **args)
    assert s.exit() == OK
    f = PlanetFlight(planets.get(planet), **args)
    for k in range(1, 40):
        if k == 10:
            s.set("eta", 0.0)
            f.set_inputs(0.0, 2.5)
        assert s.step(3.0)[0] == OK
        f.advance(3.0 * k)
        assert s.values(COLUMNS) == [getattr(f, c) for c in COLUMNS], k
    assert s.values(["V_H", "t_H", "H"]) == [f.V_H, f.t_H, f.H]
    s.close()
