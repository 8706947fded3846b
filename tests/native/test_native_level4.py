"""Dynamics 4 in the native TAV.fmu (build/native/TAV.fmu FMI 2.0, build/native/fmi3/TAV.fmu FMI
3.0): the C twin of tavmodel.spherical (the rates translated from point_mass_rates, the
events, the start checks, the (5, 5) kernel) with the atmosphere of tav_sphere.c, against the
pythonfmu TAV.fmu of the same FMI version, which runs tavmodel's PlanetFlight.

Co-Simulation: fmpy's simulate_fmu flies both FMUs with the same start values and the same
input signal; every column of every row, the stop and its time, and the log agree exactly
(the C performs the Python runtime's operations in its order with the same libm: 0 is asserted,
as for dynamics 1-3 in test_native.py). The missions: a boost to orbit, an Earth glide with the
engine cut at 100 s, a point-mass entry with a phugoid that ends at rest, and a Mars glide to
the ground, at every rotation (0 none, 1 east, 2 west) and atmosphere (0 isothermal, 1 standard).

Model Exchange: fmpy's CVODE (and fmusim's) integrate the FMU's state. CVODE at a relative
tolerance of 1e-12 follows the Co-Simulation flight (DOP853 at rtol 1e-12), measured over the
four missions at every setting: in the isothermal atmospheres to 6.5e-10 in speed, 4.2e-9 in
dynamic pressure and mu, 4.3e-9 scale heights in altitude, 4.9e-10 in the stop time; in the
standard ones the same but for the boost climbing due west through US 1976's table above 86
km, whose density has a kink at every node: 5e-8 in q and mu, 7e-8 scale heights in altitude,
1e-8 in Mach, 1.6e-9 in the stop time. ME_TOL is 1e-8 (isothermal) and 2e-7 (standard),
relative, in scale heights for h (which reaches 0) and in rad for theta (which passes through
0): a margin of 2.3x and 2.8x over the worst, and still 5000 times below what a wrong rate
term shows (the smallest, the transport term Omega^2 r, moves an Earth glide's speed by 1e-3).
"""

import math
import zipfile

import numpy as np
import pytest

import fmu_oracles as oracles
from native_helpers import DISCARD, ERROR, OK, Instance, assert_tables_close, c_array
from tavmodel import planets, spherical
from tavmodel.planet_flight import PlanetFlight

SETTINGS = [(r, a) for a in (0, 1) for r in (0, 1, 2)]
SETTING_IDS = [
    f"{('still', 'east', 'west')[r]}-{('isothermal', 'standard')[a]}" for r, a in SETTINGS
]
#: (start values, stop time [s], output interval [s], eta from 100 s on or None, the stop)
MISSIONS = {
    "earth-boost-to-orbit": (
        dict(planet=1, V_0=6000.0, h_0=100000.0, theta_0=0.0, Lambda=1.0, eta=1.0),
        600.0,
        2.0,
        None,
        "orbit",
    ),
    "earth-glide": (
        dict(planet=1, V_0=6000.0, h_0=80000.0, theta_0=0.0, Lambda=1.0, eta=0.3),
        2500.0,
        5.0,
        0.0,
        "ground",
    ),
    "earth-entry-phugoid": (
        dict(planet=1, V_0=7000.0, h_0=100000.0, theta_0=-0.05, Lambda=1.0, V_rest=1500.0),
        2000.0,
        5.0,
        None,
        "rest",
    ),
    "mars-glide": (
        dict(planet=2, V_0=3200.0, h_0=50000.0, theta_0=0.0, Lambda=0.5),
        2000.0,
        5.0,
        None,
        "ground",
    ),
}
ME_RTOL = 1e-12  # CVODE's relative tolerance
ME_TOL = {0: 1e-8, 1: 2e-7}  # Model Exchange against Co-Simulation, by atmosphere (docstring)


def _inputs(start, stop, eta_after):
    """The input signal: the start's eta, and eta_after from 100 s on (a repeated time stamp:
    a step change there), Lambda held."""
    if eta_after is None:
        return None
    rows = [(0.0, start["eta"]), (100.0, start["eta"]), (100.0, eta_after), (stop, eta_after)]
    table = np.zeros(len(rows), dtype=[("time", float), ("eta", float), ("Lambda", float)])
    table["time"], table["eta"] = zip(*rows)
    table["Lambda"] = start["Lambda"]
    return table


def _fly(fmu, fmi, mission, rotation, atmosphere, **extra):
    start, stop, dt, eta_after, _ = MISSIONS[mission]
    params = dict(start, dynamics=4, rotation=rotation, atmosphere=atmosphere, **extra)
    kw = dict(early_return=True) if fmi == 3 else {}
    return oracles.simulate(fmu, stop, dt, _inputs(start, stop, eta_after), **kw, **params)


# -- Co-Simulation: bit for bit with the pythonfmu FMU --------------------------------------------


@pytest.mark.parametrize("rotation, atmosphere", SETTINGS, ids=SETTING_IDS)
@pytest.mark.parametrize("mission", list(MISSIONS))
def test_a_level4_mission_is_the_pythonfmu_fmu_s_bit_for_bit(
    native, python_fmu, fmi, mission, rotation, atmosphere
):
    a, log_a = _fly(native, fmi, mission, rotation, atmosphere)
    b, log_b = _fly(python_fmu, fmi, mission, rotation, atmosphere)
    assert assert_tables_close(b, a, 0.0, label=mission) == 0.0
    assert [m for _, m in log_a] == [m for _, m in log_b if not m.startswith("libpython: ")]
    # the stop the mission was chosen for, at the same time in both, the last row there
    stop = MISSIONS[mission][4]
    assert a["event"][-1] == oracles.EVENT_CODES[stop] and (a["event"][:-1] == 0).all()
    assert a["time"][-1] == a["event_time"][-1] == b["event_time"][-1]
    assert sum(f"{stop}: the flight stopped" in m for _, m in log_a) == 1
    if stop == "ground":
        assert a["h"][-1] == 0.0
    if stop == "rest":
        assert a["V"][-1] == pytest.approx(MISSIONS[mission][0]["V_rest"], rel=1e-14)
    if mission == "earth-entry-phugoid":  # theta swings: a phugoid
        assert np.sum(np.diff(np.sign(np.diff(a["theta"]))) != 0) >= 6


def test_the_settings_reach_the_native_flight(native, fmi):
    """Each rotation and atmosphere changes the flight (east lengthens an Earth glide, west
    shortens it; the standard atmosphere moves it), so the comparisons above compare six
    different flights, not one six times."""
    ends = {}
    for rotation, atmosphere in SETTINGS:
        res, _ = _fly(native, fmi, "earth-glide", rotation, atmosphere)
        ends[rotation, atmosphere] = res["event_time"][-1]
    assert len(set(ends.values())) == 6, ends
    for a in (0, 1):
        assert ends[1, a] > 1.05 * ends[0, a] and ends[2, a] < 0.95 * ends[0, a], ends


def test_the_start_outputs_are_planetflight_s(native_dir):
    """At initialisation (no step): V, h, q, Mach of the start, as PlanetFlight has them (q =
    rho V^2/2 of the atmosphere in use, Mach = V/a(h))."""
    start = MISSIONS["earth-glide"][0]
    for rotation, atmosphere in SETTINGS:
        s = Instance(native_dir, dynamics=4, rotation=rotation, atmosphere=atmosphere, **start)
        assert s.exit() == OK, s.errors()
        f = PlanetFlight(
            planets.EARTH,
            dynamics=4,
            rotation=rotation,
            atmosphere=atmosphere,
            **{k: v for k, v in start.items() if k != "planet"},
        )
        for name in ("V", "h", "D", "q", "Mach", "mu", "upsilon", "theta", "load_factor"):
            assert s.get(name) == getattr(f, name), name
        s.close()


# -- refusals: the pythonfmu FMU's messages -------------------------------------------------------

LEVEL4_REFUSALS = [
    dict(planet=0, dynamics=4),
    dict(planet=1, dynamics=4, rotation=3),
    dict(planet=1, dynamics=4, atmosphere=2),
    dict(planet=1, dynamics=4, rotation=-1, atmosphere=5),
    dict(planet=2, dynamics=4, V_0=3400.0, h_0=50000.0, rotation=1),  # above circular, east
    dict(planet=1, dynamics=4, V_0=9000.0, h_0=0.0),
    dict(planet=1, dynamics=4, V_0=5000.0, h_0=2e6),
    dict(planet=1, dynamics=4, V_0=5000.0, h_0=-1.0),
    dict(planet=3, dynamics=4, V_0=5000.0, h_0=9e4, theta_0=2.0),
    dict(planet=4, dynamics=4, V_0=1000.0, h_0=9e4, V_rest=1000.0),
    dict(planet=1, dynamics=4, V_0=5000.0, h_0=9e4, ballistic_coefficient=0.0),
    dict(planet=1, dynamics=4, V_0=5000.0, h_0=9e4, I_sp=0.0),
    dict(planet=1, dynamics=4, V_0=5000.0, h_0=9e4, rtol=1.0),
    dict(planet=1, dynamics=3, rotation=1),
    dict(planet=2, dynamics=2, atmosphere=1),
]


@pytest.mark.parametrize("params", LEVEL4_REFUSALS, ids=str)
def test_level4_refusals_are_the_pythonfmu_fmu_s(native_dir, python_dir, params):
    """fmi2Error/fmi3Error at initialisation with the pythonfmu FMU's one error line (the
    parameter, its value and the valid range), the instance kept: a step is refused with it,
    the outputs stay finite, a reset flies the defaults."""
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


# -- FMU state ------------------------------------------------------------------------------------


@pytest.mark.parametrize("rotation, atmosphere", [(1, 1), (2, 0)])
def test_a_native_level4_state_replays_bit_for_bit(native_dir, rotation, atmosphere):
    """getFMUstate mid-glide, and the same state serialized and read back into a second
    instance: both replay the steps the first flew, exactly, the stop included."""
    start = dict(MISSIONS["mars-glide"][0], dynamics=4, rotation=rotation, atmosphere=atmosphere)
    s = Instance(native_dir, **start)
    assert s.exit() == OK
    for _ in range(50):
        assert s.step(5.0)[0] == OK
    t0, state = s.t, s.get_state()
    blob = s.serialize(state)
    run = []
    for _ in range(400):
        status, flags = s.step(5.0)
        run.append((status, s.outputs(), s.get("event_time")))
        if status != OK or (flags and flags[1]):
            break
    assert s.get("event") == 3  # the glide reached the ground
    s.set_state(state)
    s.t = t0
    other = Instance(native_dir, **start)
    assert other.exit() == OK
    other.set_state(other.deserialize(blob))
    other.t = t0
    for inst in (s, other):
        replay = []
        for _ in run:
            status, flags = inst.step(5.0)
            replay.append((status, inst.outputs(), inst.get("event_time")))
        assert replay == run
        inst.close()


# -- Model Exchange -------------------------------------------------------------------------------


def _me(fmu, mission, rotation, atmosphere):
    from fmpy import simulate_fmu

    start, stop, dt, eta_after, _ = MISSIONS[mission]
    log = []
    res = simulate_fmu(
        str(fmu),
        fmi_type="ModelExchange",
        solver="CVode",
        relative_tolerance=ME_RTOL,
        start_values=dict(start, dynamics=4, rotation=rotation, atmosphere=atmosphere),
        stop_time=stop,
        output_interval=dt,
        input=_inputs(start, stop, eta_after),
        logger=lambda *a: log.append(a[-1].decode()),
        debug_logging=True,
    )
    return res, log


@pytest.mark.parametrize("rotation, atmosphere", SETTINGS, ids=SETTING_IDS)
@pytest.mark.parametrize("mission", list(MISSIONS))
def test_model_exchange_follows_co_simulation(native, fmi, mission, rotation, atmosphere):
    """fmpy's CVODE on the FMU's state and event indicators against the native Co-Simulation
    flight at rtol 1e-12: the same trajectory and the same stop, to ME_TOL."""
    tol = ME_TOL[atmosphere]
    cs, _ = _fly(native, fmi, mission, rotation, atmosphere, rtol=1e-12)
    me, log = _me(native, mission, rotation, atmosphere)
    stop = MISSIONS[mission][4]
    # fmpy records the last row at the located crossing, before the event update
    assert me["time"][-1] == pytest.approx(cs["event_time"][-1], rel=tol, abs=0)
    assert sum(f"{stop}: the flight stopped" in m for m in log) == 1
    # the communication points both flew, the stop's left out; fmpy's ME run records an input
    # event (the engine cut) twice, before and after: the row after it is the one compared
    cs, me = cs[:-1], me[:-1]
    me = me[np.r_[me["time"][1:] != me["time"][:-1], True]]
    assert len(cs) > 50 and np.array_equal(cs["time"], me["time"])
    for name in ("V", "D", "q", "Mach", "mass_ratio", "upsilon", "mu"):
        a, b = cs[name], me[name]
        floor = 1e-3 * np.max(np.abs(a))  # D starts at 0
        assert np.max(np.abs(b - a) / np.maximum(np.abs(a), floor)) < tol, name
    # the altitude in the unit the state holds it in (zeta = h/H), as it reaches 0
    H = planets.get(MISSIONS[mission][0]["planet"]).H
    assert np.max(np.abs(me["h"] - cs["h"])) < tol * H
    assert np.max(np.abs(me["theta"] - cs["theta"])) < tol  # rad


def test_fmusim_model_exchange_and_co_simulation_land_together(third_party, native, tmp_path):
    """fmusim (the FMI Project's reference simulator), CVODE at 1e-12 and its Co-Simulation
    loop: the Mars glide due east in the standard atmosphere ends on the ground, both at the
    stop time of fmpy's Co-Simulation run, h = 0 there."""
    import subprocess

    start, stop, dt, _, _ = MISSIONS["mars-glide"]
    params = dict(start, dynamics=4, rotation=1, atmosphere=1, rtol=1e-12)
    ref, _ = _fly(native, 3 if "fmi3" in str(native) else 2, "mars-glide", 1, 1, rtol=1e-12)
    for kind in ("cs", "me"):
        out = tmp_path / f"fmusim_{kind}.csv"
        cmd = [str(third_party.fmusim), "--interface-type", kind, "--stop-time", str(stop)]
        cmd += ["--output-interval", str(dt), "--output-file", str(out), "--logging-on"]
        if kind == "me":
            cmd += ["--solver", "cvode", "--tolerance", str(ME_RTOL)]
        for k, v in params.items():
            if kind == "me" and k == "rtol":
                continue
            cmd += ["--start-value", k, str(v)]
        res = subprocess.run(cmd + [str(native)], capture_output=True, text=True, timeout=300)
        assert res.returncode == 0, res.stdout[-2000:] + res.stderr[-2000:]
        assert "[Error]" not in res.stdout + res.stderr
        d = np.genfromtxt(out, delimiter=",", names=True)
        last = d[-1]  # fmusim records the point after the event update: the stop itself
        assert last["event"] == 3 and last["h"] == 0.0
        tol = 1e-15 if kind == "cs" else ME_TOL[1]  # fmusim prints 16 digits
        assert last["event_time"] == pytest.approx(ref["event_time"][-1], rel=tol, abs=0)
        assert "ground: the flight stopped" in res.stdout + res.stderr


def test_model_exchange_calls_at_dynamics_4(native, tmp_path):
    """The state is the flight's (v, theta, zeta, Delta, ln m) in x_upsilon .. x_ln_mass_ratio;
    the derivatives are tavmodel.spherical's rates per second (flight_rhs over t_H, exactly);
    the indicators are flight_events' (orbit at the circular speed at r with omega, rest, the
    ground -zeta); the event update at the ground puts zeta on 0 and terminates."""
    d = tmp_path / "me4"
    with zipfile.ZipFile(native) as z:
        z.extractall(d)
    p = planets.MARS
    start = dict(planet=2, dynamics=4, V_0=3200.0, h_0=50000.0, Lambda=0.5, eta=0.2, rotation=2)
    s = Instance(d, kind="me", atmosphere=1, **start)
    lib = PlanetFlight(
        p, **{k: v for k, v in start.items() if k != "planet"}, atmosphere=1
    ).flight  # the non-dimensional flight, its right-hand side and events
    fmu, fmi3 = s.fmu, s.fmi3

    def get(fn, n):
        a, ptr = c_array(n)
        fn(ptr, n)
        return list(a)

    states = lambda: get(fmu.getContinuousStates, 7)[:5]  # noqa: E731

    def derivatives():
        return get(fmu.getContinuousStateDerivatives if fmi3 else fmu.getDerivatives, 7)[:5]

    indicators = lambda: get(fmu.getEventIndicators, 5)[:3]  # noqa: E731
    assert s.exit() == OK
    fmu.updateDiscreteStates() if fmi3 else fmu.newDiscreteStates()
    fmu.enterContinuousTimeMode()
    x = states()
    assert x == lib.y == [3200.0 / p.V_H, 0.0, 50000.0 / p.H, 0.0, 0.0]
    rhs, _ = lib._rhs()
    events = lib._events()
    for y in (x, [x[0] * 0.9, -0.1, 20.0, 3.0, -0.05], [0.5, -0.4, 1e-3, 40.0, -0.2]):
        _, ptr = c_array(y + [0.0, 0.0])
        fmu.setContinuousStates(ptr, 7)
        assert derivatives() == [r / p.t_H for r in rhs(list(y))]
        assert indicators() == [e.g(list(y)) for e in events]
    z = indicators()
    v_c = spherical.upsilon_circular(
        spherical.r_ratio(1e-3, p.upsilon_o), p.upsilon_o, lib.sphere.omega
    )
    assert z[0] == pytest.approx(0.5 - v_c, rel=1e-15) and z[2] == -1e-3
    # below the ground: the indicator crossed, the event update stops the flight on h = 0
    fmu.setTime(600.0)
    below, ptr = c_array([0.4, -0.5, -1e-9, 45.0, -0.25, 0.0, 0.0])
    fmu.setContinuousStates(ptr, 7)
    assert indicators()[2] > 0
    fmu.enterEventMode()
    flags = fmu.updateDiscreteStates() if fmi3 else fmu.newDiscreteStates()
    assert flags[1]  # terminateSimulation
    assert s.get("event") == 3 and s.get("event_time") == 600.0 and s.get("h") == 0.0
    assert states() == [0.4, -0.5, 0.0, 45.0, -0.25]
    assert any("ground: the flight stopped at t = 600.0" in m for m in s.messages())
    s.close()


def test_a_stop_refuses_a_further_native_level4_step(native_dir, fmi):
    """After the stop (the boost reaching the circular speed), a step is refused with the reason
    and moves nothing; FMI 2.0 reported the stop with fmi2Discard."""
    start = dict(MISSIONS["earth-boost-to-orbit"][0], dynamics=4, rotation=1, atmosphere=1)
    s = Instance(native_dir, **start)
    assert s.exit() == OK
    for _ in range(1000):
        status, flags = s.step(2.0)
        if status != OK or (flags and flags[1]):
            break
    assert status == (DISCARD if fmi == 2 else OK) and s.get("event") == 1
    body = planets.EARTH
    zeta = s.get("h") / body.H
    omega = spherical.omega_number(body.rotation_rate, body.t_H, 1)
    v_c = spherical.upsilon_circular(spherical.r_ratio(zeta, body.upsilon_o), body.upsilon_o, omega)
    assert s.get("upsilon") == pytest.approx(v_c, rel=1e-12)  # on the circular speed there
    oracles.steps_after_the_stop(s, "orbit", 2.0)
    s.close()


def _fnv1a(data):
    """The serialized state's checksum (tav_logic.c's fnv1a over TavData)."""
    h = 1469598103934665603
    for b in data:
        h = ((h ^ b) * 1099511628211) & 0xFFFFFFFFFFFFFFFF
    return h


@pytest.mark.parametrize(
    "name, value", [("atmosphere", 0.5), ("atmosphere", 1e300), ("planet", 2.5)]
)
def test_a_level4_state_whose_codes_are_not_codes_is_refused(native_dir, fmi, name, value):
    """A serialized level-4 state carries the planet and atmosphere its sphere is rebuilt from
    (tav_deserialize): one whose value there is no code (a half, a number beyond int's range)
    but whose checksum is right, as a crafted state has, is refused as corrupted, and the
    instance flies on unchanged; the genuine state is taken."""
    import struct

    from fmu_harness import status_of

    V_0 = 3217.123456789  # a start no other parameter holds: it locates the value table
    s = Instance(native_dir, **dict(MISSIONS["mars-glide"][0], dynamics=4, atmosphere=1, V_0=V_0))
    assert s.exit() == OK
    assert s.step(5.0)[0] == OK
    blob = bytearray(s.serialize(s.get_state()))
    header = 64  # StateHeader: magic, version, size, fmi, token[40], checksum (at 56)
    (checksum,) = struct.unpack_from("<Q", blob, 56)
    assert checksum == _fnv1a(blob[header:])  # the layout this test assumes
    at = blob.index(struct.pack("<d", V_0), header)
    offset = at + 8 * (s.vr[name] - s.vr["V_0"])
    assert struct.unpack_from("<d", blob, offset)[0] == float(
        dict(MISSIONS["mars-glide"][0], atmosphere=1)[name]
    )
    assert status_of(lambda: s.deserialize(bytes(blob))) == OK  # the genuine state
    struct.pack_into("<d", blob, offset, value)
    struct.pack_into("<Q", blob, 56, _fnv1a(blob[header:]))
    before = s.outputs()
    assert status_of(lambda: s.deserialize(bytes(blob))) == ERROR
    assert "does not decode" in s.errors()[-1]
    assert s.outputs() == before
    assert s.step(5.0)[0] == OK
    s.close()
