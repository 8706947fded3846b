"""Dynamics 5 in the native TAV.fmu (FMI 2.0 and 3.0): the C twin of tavmodel.spherical3d (the
rates and the circular speed translated, the track frame of tav_track.c kept by hand, the
(7, 7) kernel, the five events) against the pythonfmu TAV.fmu of the same FMI version, which
runs tavmodel's PlanetFlight.

Co-Simulation: fmpy flies both FMUs with the same start values and the same input signal
(a bank reversal); every column of every row, the stop and its time and the log agree exactly
(0 is asserted: the C performs the Python's operations in its order with the same libm). The
missions cross a pole, reach orbit along a heading, glide to the ground, stop at the vertical,
over every planet, with J2 and rotation on and off.

Model Exchange: the FMU's states, derivatives and event indicators are the library flight's
rates and events at the same state, in the layout x = [v, theta, zeta, lam, ln m, psi, phi],
bit for bit; and CVODE at rtol 1e-12 follows the Co-Simulation flight: measured 2.5e-10 in
speed, 3.5e-9 scale heights in altitude, 1.4e-9 rad in heading, 1e-11 in latitude and
longitude, 7e-12 radii in crossrange, 1.2e-11 in the time of the ground. ME_TOL = 1e-8 (that of
level 4's isothermal missions, test_native_level4.py) leaves 2.9x over the worst.
"""

import math
import zipfile

import numpy as np
import pytest

import fmu_oracles as oracles
from native_helpers import ERROR, OK, Instance, assert_tables_close, c_array, status_of
from tavmodel.planet_flight import PlanetFlight

#: (start values, stop time [s], output interval [s], the bank schedule [(t, sigma)], the stop)
MISSIONS = {
    "earth-bank-reversal": (
        dict(planet=1, V_0=7000.0, h_0=90e3, theta_0=-0.01, Lambda=1.0, latitude_0=0.5,
             longitude_0=-1.0, heading_0=0.3, rotation=1, atmosphere=1, gravity=1),
        3000.0,
        10.0,
        [(0.0, 0.6), (400.0, -0.6), (900.0, 0.3)],
        "ground",
    ),
    "mars-over-the-pole": (
        dict(planet=2, V_0=3400.0, h_0=60e3, theta_0=0.0, Lambda=0.4, latitude_0=1.45,
             heading_0=0.0, rotation=0, atmosphere=0, gravity=1),
        1500.0,
        5.0,
        [(0.0, 0.0)],
        "ground",
    ),
    "venus-boost-to-orbit": (
        dict(planet=3, V_0=6500.0, h_0=150e3, theta_0=0.0, Lambda=0.2, eta=1.5,
             latitude_0=-0.4, heading_0=2.2, rotation=1, atmosphere=1, gravity=0),
        800.0,
        2.0,
        [(0.0, -0.2)],
        "orbit",
    ),
    "titan-pull-up": (
        dict(planet=4, V_0=1400.0, h_0=80e3, theta_0=0.3, Lambda=5.0, latitude_0=-0.2,
             heading_0=4.0, rotation=0, atmosphere=1, gravity=1),
        400.0,
        1.0,
        [(0.0, 0.1)],
        "vertical",
    ),
}  # fmt: skip
ME_TOL = 1e-8


def _inputs(start, stop, bank):
    """The input signal: eta and Lambda held, sigma stepping at each time of bank (a repeated
    time stamp: a step change there)."""
    rows = []
    for k, (t, sigma) in enumerate(bank):
        if k:
            rows.append((t, bank[k - 1][1]))
        rows.append((t, sigma))
    rows.append((stop, bank[-1][1]))
    table = np.zeros(
        len(rows), dtype=[("time", float), ("eta", float), ("Lambda", float), ("sigma", float)]
    )
    table["time"], table["sigma"] = zip(*rows)
    table["eta"], table["Lambda"] = start.get("eta", 0.0), start["Lambda"]
    return table


def _fly(fmu, fmi, mission, **extra):
    start, stop, dt, bank, _ = MISSIONS[mission]
    params = dict(start, dynamics=5, **extra)
    kw = dict(early_return=True) if fmi == 3 else {}
    return oracles.simulate(fmu, stop, dt, _inputs(start, stop, bank), **kw, **params)


# -- Co-Simulation: bit for bit with the pythonfmu FMU --------------------------------------------


@pytest.mark.parametrize("mission", list(MISSIONS))
def test_a_level5_mission_is_the_pythonfmu_fmu_s_bit_for_bit(native, python_fmu, fmi, mission):
    a, log_a = _fly(native, fmi, mission)
    b, log_b = _fly(python_fmu, fmi, mission)
    assert assert_tables_close(b, a, 0.0, label=mission) == 0.0
    assert [m for _, m in log_a] == [m for _, m in log_b if not m.startswith("libpython: ")]
    stop = MISSIONS[mission][4]
    assert a["event"][-1] == oracles.EVENT_CODES[stop] and (a["event"][:-1] == 0).all()
    assert a["time"][-1] == a["event_time"][-1] == b["event_time"][-1]
    assert sum(f"{stop}: the flight stopped" in m for _, m in log_a) == 1
    for name in ("latitude", "longitude", "heading", "crossrange"):
        assert np.all(np.isfinite(a[name])), name
    if mission == "mars-over-the-pole":  # over it: the longitude jumps by pi, heading north
        # turns south (no rotation, J2 pulls in the meridian plane)
        assert a["latitude"].max() > 1.56 and np.abs(np.diff(a["longitude"])).max() > 3.1
        assert a["heading"][1] < 1e-9 and abs(a["heading"][-1] - math.pi) < 1e-9
    if mission == "earth-bank-reversal":  # the reversals turn the crossrange's growth
        x = a["crossrange"]
        assert np.sum(np.diff(np.sign(np.diff(x))) != 0) >= 1 and np.ptp(x) > 1e5


@pytest.mark.parametrize("gravity, rotation", [(0, 0), (1, 0), (0, 1)])
def test_the_settings_reach_the_native_flight(native_dir, gravity, rotation):
    """J2 and the rotation each move the native flight's end (so the comparison above, with
    both on, compares flights that depend on them)."""
    ends = []
    for g, r in ((gravity, rotation), (1, 1)):
        start = dict(MISSIONS["earth-bank-reversal"][0], dynamics=5, gravity=g, rotation=r)
        s = Instance(native_dir, **start)
        assert s.exit() == OK
        for _ in range(60):
            assert s.step(10.0)[0] == OK
        ends.append((s.get("latitude"), s.get("longitude"), s.get("D")))
        s.close()
    assert all(abs(p - q) > 1e-6 * max(1.0, abs(p)) for p, q in zip(*ends)), ends


# -- refusals: the pythonfmu FMU's messages -------------------------------------------------------

LEVEL5_REFUSALS = [
    dict(planet=0, dynamics=5),
    dict(planet=1, dynamics=5, rotation=2),
    dict(planet=1, dynamics=5, V_0=7920.0, h_0=0.0, heading_0=0.0),
    dict(planet=2, dynamics=5, V_0=3000.0, latitude_0=1.6),
    dict(planet=2, dynamics=5, V_0=3000.0, heading_0=6.283185307179586),
    dict(planet=2, dynamics=5, V_0=3000.0, longitude_0=-7.0),
    dict(planet=3, dynamics=5, V_0=3000.0, gravity=2),
    dict(planet=4, dynamics=5, V_0=1000.0, theta_0=1.5703),
    dict(planet=1, dynamics=4, latitude_0=0.1),
    dict(planet=1, dynamics=3, heading_0=0.0),
    dict(planet=0, dynamics=2, gravity=1),
    dict(planet=0, dynamics=1, longitude_0=0.2),
]


@pytest.mark.parametrize("params", LEVEL5_REFUSALS, ids=str)
def test_level5_refusals_are_the_pythonfmu_fmu_s(native_dir, python_dir, params):
    """fmi2Error/fmi3Error at initialisation with the pythonfmu FMU's one error line, the
    instance kept: a step is refused with it, the outputs stay finite, a reset flies the
    defaults."""
    msgs = []
    for fmu_dir in (native_dir, python_dir):
        s = Instance(fmu_dir, **params)
        assert s.exit() == ERROR
        msgs.append(s.errors())
        (msg,) = s.errors()
        assert msg.startswith("initialisation failed: "), msg
        assert s.step(1.0)[0] == ERROR and s.errors()[-1] == msg
        assert all(math.isfinite(x) for x in s.outputs())
        assert s.reset() == OK and s.exit() == OK and s.step(0.5)[0] == OK
        s.close()
    assert msgs[0] == msgs[1]


@pytest.mark.parametrize("dynamics, value", [(5, math.nan), (5, -math.inf), (4, 0.3), (2, 0.1)])
def test_a_refused_bank_is_the_pythonfmu_fmu_s_and_keeps_the_flight(
    native_dir, python_dir, dynamics, value
):
    """sigma not finite (or not 0 below dynamics 5) while flying: Error with one line naming it,
    the value held kept, the flight going on as if it had not been set."""
    planet_start = dict(planet=2, V_0=3000.0, h_0=50e3, Lambda=0.5, dynamics=dynamics)
    if dynamics < 3:
        planet_start = dict(dynamics=dynamics)
    rows = []
    for fmu_dir in (native_dir, python_dir):
        s = Instance(fmu_dir, **planet_start)
        assert s.exit() == OK and s.step(1.0)[0] == OK
        assert status_of(lambda: s.set("sigma", value)) == ERROR
        (msg,) = s.errors()
        assert msg.startswith("input refused, keeping sigma = 0.0: sigma = "), msg
        assert s.get("sigma") == 0.0 and s.step(1.0)[0] == OK
        rows.append((msg, s.outputs()))
        s.close()
    assert rows[0] == rows[1]


# -- FMU state ------------------------------------------------------------------------------------


def test_a_native_level5_state_replays_bit_for_bit(native_dir):
    """getFMUstate mid-entry, and the same state serialized and read back into a second
    instance: both replay the steps the first flew, a bank reversal and the stop included."""
    start = dict(MISSIONS["earth-bank-reversal"][0], dynamics=5)
    s = Instance(native_dir, **start)
    assert s.exit() == OK
    s.set("sigma", 0.6)
    for _ in range(30):
        assert s.step(10.0)[0] == OK
    t0, state = s.t, s.get_state()
    blob = s.serialize(state)
    run = []
    for k in range(400):
        if k == 20:
            s.set("sigma", -0.6)
        status, flags = s.step(10.0)
        run.append((status, s.outputs(), s.get("event_time")))
        if status != OK or (flags and flags[1]):
            break
    assert s.get("event") == 3
    s.set_state(state)
    s.t = t0
    other = Instance(native_dir, **start)
    assert other.exit() == OK
    other.set_state(other.deserialize(blob))
    other.t = t0
    for inst in (s, other):
        replay = []
        for k in range(len(run)):
            if k == 20:
                inst.set("sigma", -0.6)
            status, flags = inst.step(10.0)
            replay.append((status, inst.outputs(), inst.get("event_time")))
        assert replay == run
        inst.close()


# -- Model Exchange -------------------------------------------------------------------------------


def test_model_exchange_states_derivatives_and_indicators_are_the_flight_s(native, tmp_path):
    """In the layout x = [v, theta, zeta, lam, ln m, psi, phi]: the start state, the derivatives
    (the library's rates per second) and the five indicators (its events) at several states,
    bit for bit; a state past the vertical stops the flight on the limit."""
    d = tmp_path / "me"
    with zipfile.ZipFile(native) as z:
        z.extractall(d)
    start = dict(MISSIONS["earth-bank-reversal"][0], dynamics=5, sigma=0.4)
    s = Instance(d, kind="me", **start)
    pf = PlanetFlight(**{k if k != "planet" else "planet": v for k, v in start.items()})
    lib, t_H = pf.flight, pf.t_H
    fmu, fmi3 = s.fmu, s.fmi3

    def get(fn, n):
        a, ptr = c_array(n)
        fn(ptr, n)
        return list(a)

    def to_x(y):  # y = [v, theta, psi, zeta, lam, phi, ln m]
        return [y[0], y[1], y[3], y[4], y[6], y[2], y[5]]

    states = lambda: get(fmu.getContinuousStates, 7)  # noqa: E731
    derivatives = lambda: get(  # noqa: E731
        fmu.getContinuousStateDerivatives if fmi3 else fmu.getDerivatives, 7
    )
    indicators = lambda: get(fmu.getEventIndicators, 5)  # noqa: E731
    assert s.exit() == OK
    fmu.updateDiscreteStates() if fmi3 else fmu.newDiscreteStates()
    fmu.enterContinuousTimeMode()
    assert states() == to_x(lib.y)
    rhs, _ = lib._rhs()
    events = lib._events()
    y0 = list(lib.y)
    for y in (
        y0,
        [y0[0] * 0.9, -0.1, 1.2, 20.0, 0.3, -0.2, -0.05],
        [5.0, 0.4, 2.5, 3.0, 1.0, 0.9, 0.0],
    ):
        _, ptr = c_array(to_x(y))
        fmu.setContinuousStates(ptr, 7)
        assert derivatives() == to_x([r / t_H for r in rhs(list(y))])
        assert indicators() == [e.g(list(y)) for e in events]
    fmu.setTime(50.0)
    _, ptr = c_array(to_x([5.0, 1.5699, 2.5, 3.0, 1.0, 0.2, 0.0]))
    fmu.setContinuousStates(ptr, 7)
    assert indicators()[3] > 0
    fmu.enterEventMode()
    flags = fmu.updateDiscreteStates() if fmi3 else fmu.newDiscreteStates()
    assert flags[1]  # terminateSimulation
    assert s.get("event") == 4 and s.get("event_time") == 50.0
    assert states()[1] == 1.5697963267948967  # on the limit, pi/2 - 1e-3
    assert any("vertical: the flight stopped at t = 50.0" in m for m in s.messages())
    s.close()


def test_model_exchange_follows_co_simulation(native, fmi):
    """CVODE at rtol 1e-12 over the banked Earth entry (the bank held at its first value: fmpy's
    Model Exchange loop interpolates inputs): speed, altitude, latitude, longitude, heading
    and crossrange to ME_TOL (relative; h in scale heights, angles in rad, crossrange in
    radii), the ground reached within ME_TOL of the time."""
    from fmpy import simulate_fmu

    start, stop, dt, bank, _ = MISSIONS["earth-bank-reversal"]
    params = dict(start, dynamics=5, sigma=bank[0][1])
    me = simulate_fmu(
        str(native),
        fmi_type="ModelExchange",
        solver="CVode",
        relative_tolerance=1e-12,
        start_values=params,
        stop_time=stop,
        output_interval=dt,
    )
    kw = dict(early_return=True) if fmi == 3 else {}
    cs, _ = oracles.simulate(native, stop, dt, None, **kw, **params)
    n = min(len(me), len(cs)) - 1
    H, R = 8.5e3, 6.371e6  # Earth's scale height and radius, about
    assert np.max(np.abs(me["V"][:n] / cs["V"][:n] - 1)) < ME_TOL
    assert np.max(np.abs(me["h"][:n] - cs["h"][:n])) / H < ME_TOL
    for name in ("latitude", "longitude", "heading"):
        assert np.max(np.abs(me[name][:n] - cs[name][:n])) < ME_TOL, name
    assert np.max(np.abs(me["crossrange"][:n] - cs["crossrange"][:n])) / R < ME_TOL
    # fmpy records the row at the importer's root before the event update: the last row is
    # the ground (h = 0) at the stop's time, its event code comes after it
    assert cs["event"][-1] == 3 and me["h"][-1] == 0.0
    assert abs(me["time"][-1] - cs["event_time"][-1]) < ME_TOL * cs["event_time"][-1]
