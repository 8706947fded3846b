"""The native FMU's C against the Python runtime it is generated from, number by number.

The equations are translated from tavmodel by fmu_native/translate.py; what the C composes by
hand (which equations each dynamics uses, the events, the outputs, the checks of the
initialisation, the communication step) is written once more in fmu_native/src. Both are
compared here with the Python (tavmodel.equations, scales, atmosphere; tavmodel.flight.Flight;
fmu_src/tav_logic.TavLogic) on random arguments, random states and random flights, through a
small C library of the FMU's own sources (tests/native/test_api.c) loaded with ctypes.

Tolerance: 2 ulps (the C performs the same IEEE operations in the same order with the same libm,
so it should be 0: measured 0 everywhere); a wrong operand order, a wrong equation or a wrong
constant shows as millions of ulps.
"""

import ctypes
import json
import math
import random
import time
import types
from pathlib import Path

import numpy as np
import pytest

from fmu_src import interface
from fmu_src.tav_logic import TavLogic
from tavmodel import atmosphere, equations, scales, spherical, spherical3d
from tavmodel.codes import SPHERICAL, SPHERICAL_3D

ROOT = Path(__file__).resolve().parents[2]

ULPS = 2
NMAX, EVMAX = 7, 5
SEED = 20261216
STATES_PER_FLIGHT = 60
N_STATES = 100_000  # random states, over all flights (each: rhs, events, outputs)
N_STATES_LEVEL4 = 30_000  # the same at dynamics 4 (some 500 flights)
N_STATES_LEVEL5 = 24_000  # the same at dynamics 5 (some 400 flights)


# -- the C library ---------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def lib(tmp_path_factory):
    from fmu_native import generate
    from tavtools.build_native import compile_library

    d = tmp_path_factory.mktemp("native_api")
    src = d / "sources"
    _, files = generate.write_sources(src, 2)
    files = [f for f in files if f not in ("tav_logic.c", "fmi2Functions.c")]
    so = compile_library(
        src, files, d / "tav_test_api.so", extra=[ROOT / "tests" / "native" / "test_api.c"]
    )
    L = ctypes.CDLL(str(so))
    P, D, Int, DP = ctypes.c_void_p, ctypes.c_double, ctypes.c_int, ctypes.POINTER(ctypes.c_double)
    sig = {
        "tn_new": (P, [Int, Int]),
        "tn_free": (None, [P]),
        "tn_n_vr": (Int, []),
        "tn_log": (ctypes.c_char_p, [P]),
        "tn_clear_log": (None, [P]),
        "tn_set": (Int, [P, ctypes.c_uint, D]),
        "tn_initialize": (Int, [P, D]),
        "tn_step": (Int, [P, D, D]),
        "tn_has_flight": (Int, [P]),
        "tn_flight_n": (Int, [P]),
        "tn_reason": (Int, [P]),
        "tn_values": (None, [P, DP]),
        "tn_rhs": (None, [P, Int, DP, DP]),
        "tn_events": (None, [P, Int, DP, DP]),
        "tn_outputs": (None, [P, Int, DP, DP, DP, ctypes.POINTER(Int)]),
        "tn_repr": (None, [D, ctypes.c_char_p, Int]),
        "tn_n_equations": (Int, []),
        "tn_equation_name": (ctypes.c_char_p, [Int]),
        "tn_equation_nargs": (Int, [Int]),
        "tn_equation": (None, [Int, Int, DP, DP]),
    }
    for name, (res, args) in sig.items():
        f = getattr(L, name)
        f.restype, f.argtypes = res, args
    return L


def ptr(a):
    return a.ctypes.data_as(ctypes.POINTER(ctypes.c_double))


def ulps(a, b):
    """ulps between two float arrays; 0 where both are the same non-finite value."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    same = (a == b) | (np.isnan(a) & np.isnan(b))
    with np.errstate(invalid="ignore", over="ignore"):
        d = np.abs(a - b) / np.spacing(np.maximum(np.abs(a), np.abs(b)))
    return np.where(same, 0.0, np.where(np.isfinite(d), d, np.inf))


# -- 1. every translated function on random arguments ---------------------------------------------


def _python_of(c_name):
    """The Python callable a generated C function was translated from, taking the C function's
    arguments in the C order."""
    iso, sc = atmosphere.IsothermalAtmosphere, scales.Scales
    if c_name.startswith("eq_"):
        return getattr(equations, c_name[3:])
    if c_name.startswith("sc_"):
        return getattr(scales, c_name[3:])
    if c_name.startswith("sph_") and c_name.endswith("]"):  # a list return: item i
        name, i = c_name[4:-1].split("[")
        return lambda *a: getattr(spherical, name)(*a)[int(i)]
    if c_name.startswith("sph_"):
        return getattr(spherical, c_name[4:])
    if c_name.startswith("s3d_") and c_name.endswith("]"):
        name, i = c_name[4:-1].split("[")
        return lambda *a: getattr(spherical3d, name)(*a)[int(i)]
    if c_name.startswith("s3d_"):
        return getattr(spherical3d, c_name[4:])
    if c_name == "atm_pressure":
        return lambda p0, H, h: iso.pressure(types.SimpleNamespace(p0=p0, H=H), h)
    if c_name == "atm_altitude_from_pressure":
        return lambda H, p0, p: iso.altitude_from_pressure(types.SimpleNamespace(H=H, p0=p0), p)
    if c_name == "scales_pressure":
        return lambda g, beta, mu, mr: sc.pressure(
            types.SimpleNamespace(planet=types.SimpleNamespace(g=g), ballistic_coefficient=beta),
            mu,
            mr,
        )
    if c_name.startswith("scales_to_dimensional_"):
        key = c_name[len("scales_to_dimensional_") :]

        def f(V_H, t_H, H, m0, g, beta, atm_H, atm_p0, v, mu, tau, Delta, mr):
            atm = types.SimpleNamespace(H=atm_H, p0=atm_p0)
            atm.altitude_from_pressure = types.MethodType(iso.altitude_from_pressure, atm)
            self = types.SimpleNamespace(
                V_H=V_H,
                t_H=t_H,
                H=H,
                m0=m0,
                atmosphere=atm,
                planet=types.SimpleNamespace(g=g),
                ballistic_coefficient=beta,
            )
            self.pressure = types.MethodType(sc.pressure, self)
            return sc.to_dimensional(self, v, mu, tau, Delta, mr)[key]

        return f
    raise KeyError(c_name)


def _random_argument(rng):
    r = rng.random()
    if r < 0.05:
        return rng.choice([0.0, 1.0, -1.0, 2.0, 0.5, 5e-324, 1e-300, 1e300])
    sign = -1.0 if rng.random() < 0.2 else 1.0
    return sign * 10.0 ** rng.uniform(-4, 4)


def test_every_translated_function_equals_its_python(lib):
    rng = random.Random(SEED)
    n = lib.tn_n_equations()
    names = [lib.tn_equation_name(i).decode() for i in range(n)]
    assert {
        "eq_dv_dtau_IV4",
        "eq_theta_V11",
        "sc_load_factor",
        "atm_pressure",
        "scales_to_dimensional_h",
        "sph_point_mass_rates[1]",
        "sph_upsilon_circular",
    } <= set(names)
    per_function = 3000
    compared = raised = 0
    for i, name in enumerate(names):
        if name.endswith("_divides_by_zero"):
            continue
        k = lib.tn_equation_nargs(i)
        py = _python_of(name)
        divides = (
            names.index(name + "_divides_by_zero") if name + "_divides_by_zero" in names else None
        )
        args = np.array([[_random_argument(rng) for _ in range(k)] for _ in range(per_function)])
        out = np.zeros(per_function)
        lib.tn_equation(i, per_function, ptr(args), ptr(out))
        zero_div = np.zeros(per_function)
        if divides is not None:
            lib.tn_equation(divides, per_function, ptr(args), ptr(zero_div))
        expected, keep = [], []
        for j, row in enumerate(args):
            try:
                value = py(*map(float, row))
            except ZeroDivisionError:
                # the one exception the C composition must see coming: the predicate says so
                assert divides is not None and zero_div[j] == 1.0, (name, row)
                raised += 1
                continue
            except (OverflowError, ValueError):  # Python refuses; C gives inf or NaN
                raised += 1
                continue
            if isinstance(value, complex):  # a negative base to a fractional power
                continue
            assert divides is None or zero_div[j] == 0.0, (name, row)
            expected.append(value)
            keep.append(j)
        d = ulps(out[keep], expected)
        assert d.max(initial=0) <= ULPS, (
            name,
            args[keep][int(np.argmax(d))],
            out[keep][int(np.argmax(d))],
            expected[int(np.argmax(d))],
        )
        compared += len(keep)
    assert compared > 0.7 * per_function * len([x for x in names if "divides" not in x])


def test_python_repr_of_floats(lib):
    """The messages print numbers as Python's repr does (tav_checks.c)."""
    rng = random.Random(SEED)
    values = [
        0.1,
        25.0,
        1e16,
        1e15,
        1e-5,
        1e-4,
        -0.0,
        5e-324,
        1.7976931348623157e308,
        19.4,
        math.inf,
        -math.inf,
        math.nan,
        123456789012345678.0,
    ]
    values += [rng.uniform(-1e3, 1e3) for _ in range(20000)]
    values += [10.0 ** rng.uniform(-320, 308) for _ in range(20000)]
    values += [
        np.frombuffer(rng.getrandbits(64).to_bytes(8, "little"), float)[0] for _ in range(20000)
    ]
    buf = ctypes.create_string_buffer(64)
    bad = []
    for v in values:
        lib.tn_repr(float(v), buf, 64)
        if buf.value.decode() != repr(float(v)):
            bad.append((repr(float(v)), buf.value.decode()))
    assert bad == []


# -- 2. random parameters, states and flights through the composition ------------------------------

PARAMS = [v for v in interface.VARIABLES if v.causality in ("parameter", "input")]
VR = {v.name: i for i, v in enumerate(interface.VARIABLES)}
TABLE = [v.name for v in interface.VARIABLES]


class Logic(TavLogic):
    """The pythonfmu FMUs' slave logic without a binding: messages into a list."""

    def __init__(self):
        self.log = []
        super().__init__(
            lambda m: self.log.append((3, "logStatusError", m)),
            lambda m: self.log.append((1, "logStatusWarning", m)),
            lambda m: self.log.append((0, "logEvents", m)),
        )

    @property
    def nd_flight(self):
        """The non-dimensional Flight: the logic's own, or the one under its PlanetFlight."""
        return getattr(self.flight, "flight", self.flight)


PLAUSIBLE = {  # name: a draw of a plausible value (valid or not: the checks decide)
    "eta": lambda r: r.choice([0.0, r.uniform(0, 2), r.uniform(0, 120)]),
    "Lambda": lambda r: 10 ** r.uniform(-7, 2.1),
    "dynamics": lambda r: r.choice([1, 2, 3] * 5 + [0, 4, 5, 6]),
    "upsilon_0": lambda r: r.uniform(0, 25),
    "theta_0": lambda r: r.uniform(-1.8, 1.8),
    "mu_0": lambda r: 10 ** r.uniform(-6, 1),
    "upsilon_o": lambda r: r.choice([19.4, r.uniform(0.5, 30)]),
    "i_sp": lambda r: 10 ** r.uniform(-7, 3),
    "g_ratio": lambda r: 10 ** r.uniform(-1, 3.2),
    "rtol": lambda r: 10 ** r.uniform(-15, -2),
    "upsilon_rest": lambda r: 10 ** r.uniform(-7, 0.5),
    "gamma": lambda r: r.uniform(0.9, 1.8),
    "planet": lambda r: r.choice([0, 0, 0, 1, 2, 3, 4, 5, -1]),
    "ballistic_coefficient": lambda r: 10 ** r.uniform(-4, 7.5),
    "V_0": lambda r: r.uniform(0, 9000),
    "h_0": lambda r: r.uniform(-2e4, 1.2e6),
    "I_sp": lambda r: 10 ** r.uniform(-5, 3.5),
    "V_rest": lambda r: 10 ** r.uniform(-3, 2.5),
    "rotation": lambda r: r.choice([0] * 6 + [1, 2, 3, -1]),
    "atmosphere": lambda r: r.choice([0] * 6 + [1, 2, -1]),
    "density_scale": lambda r: r.choice([1.0] * 4 + [r.uniform(0.05, 3.0), r.uniform(8, 12)]),
    "sigma": lambda r: r.choice([0.0] * 4 + [r.uniform(-3.5, 3.5), r.uniform(-20, 20)]),
    "latitude_0": lambda r: r.choice(
        [0.0] * 4 + [r.uniform(-1.6, 1.6), r.choice([-1, 1]) * 1.5707963267948966]
    ),
    "longitude_0": lambda r: r.choice([0.0] * 4 + [r.uniform(-7, 7)]),
    "heading_0": lambda r: r.choice([1.5707963267948966] * 4 + [r.uniform(-0.1, 6.4), 0.0]),
    "gravity": lambda r: r.choice([0] * 6 + [1, 2, -1]),
}
ODD = [math.nan, math.inf, -math.inf, 0.0, -1.0, 1e300, 5e-324]


def random_parameters(rng):
    out = {}
    for v in PARAMS:
        if rng.random() < 0.7:
            continue  # keep the start value
        if v.type == "Integer":
            out[v.name] = PLAUSIBLE[v.name](rng)
        elif rng.random() < 0.06:
            out[v.name] = rng.choice(ODD)
        else:
            out[v.name] = PLAUSIBLE[v.name](rng)
    return out


def level4_parameters(rng):
    """Random planet-mode parameters at dynamics 4 (valid or not: the checks decide), drawn
    where level-4 flights start: every planet, rotation and atmosphere, V_0 around the
    circular speed, h_0 up to 200 km (and odd values now and then)."""
    out = random_parameters(rng)
    out.update(dynamics=SPHERICAL, planet=rng.choice([1, 2, 3, 4, 1, 2, 0]))
    out["rotation"] = rng.choice([0, 1, 2, 0, 1, 2, 3])
    out["atmosphere"] = rng.choice([0, 1, 0, 1, 2])
    out["V_0"] = rng.uniform(200.0, 8000.0) if rng.random() < 0.9 else rng.choice(ODD)
    out["h_0"] = rng.uniform(0.0, 2e5) if rng.random() < 0.9 else rng.choice(ODD + [2e6])
    out["theta_0"] = rng.uniform(-0.3, 0.3) if rng.random() < 0.9 else rng.uniform(-2, 2)
    out["Lambda"] = 10 ** rng.uniform(-1, 0.7)
    out["eta"] = rng.choice([0.0, 0.0, rng.uniform(0, 2)])
    out["ballistic_coefficient"] = 10 ** rng.uniform(1, 4)
    out["V_rest"] = 10 ** rng.uniform(0, 3)
    return out


def level5_parameters(rng):
    """Random planet-mode parameters at dynamics 5 (valid or not: the checks decide): level
    4's draw, any latitude, longitude and heading (now and then at a pole, on an end of a
    range or beyond), a bank, J2 on and off, rotation 0 and 1 (2 refused)."""
    out = level4_parameters(rng)
    out.update(dynamics=SPHERICAL_3D)
    out["rotation"] = rng.choice([0, 1, 0, 1, 2])
    out["latitude_0"] = (
        rng.uniform(-1.5707963267948966, 1.5707963267948966)
        if rng.random() < 0.9
        else rng.choice([1.5707963267948966, -1.5707963267948966, 1.6])
    )
    out["longitude_0"] = rng.uniform(-7.0, 7.0)
    out["heading_0"] = rng.uniform(0.0, 6.2832) if rng.random() < 0.95 else 6.283185307179586
    out["gravity"] = rng.choice([0, 1, 1, 2])
    out["sigma"] = rng.uniform(-3.2, 3.2) if rng.random() < 0.95 else rng.choice(ODD)
    out["theta_0"] = rng.uniform(-0.3, 0.3) if rng.random() < 0.95 else rng.uniform(-1.6, 1.6)
    return out


def messages(lib, T):
    text = lib.tn_log(T).decode()
    lib.tn_clear_log(T)
    return [
        tuple([int(a), b, c]) for a, b, c in (line.split("\t", 2) for line in text.splitlines())
    ]


def c_values(lib, T):
    out = np.zeros(lib.tn_n_vr())
    lib.tn_values(T, ptr(out))
    return out


def python_values(logic):
    """The slave's values, by value reference."""
    return np.array([float(getattr(logic, n)) for n in TABLE])


WORST = {"ulps": 0.0}  # the largest difference met, for the printed summary


def assert_same(c, py, what):
    d = ulps(c[: len(py)], py)
    WORST["ulps"] = max(WORST["ulps"], float(d.max(initial=0)))
    bad = np.nonzero(d > ULPS)[0]
    assert len(bad) == 0, (what, {TABLE[i]: (c[i], py[i]) for i in bad[:5]})


def new_pair(lib, params, start_time=0.0):
    T = lib.tn_new(2, 0)
    logic = Logic()
    for name, value in params.items():
        lib.tn_set(T, VR[name], float(value))
        if name in ("eta", "Lambda", "sigma"):
            logic.set_inputs([(name, value)])
        else:
            setattr(logic, name, value)
    lib.tn_initialize(T, start_time)
    logic.t_start = start_time
    logic.initialize()
    return T, logic


def random_states(rng, logic, n, trial=True):
    """States of the flight's layout: where the integrator's trial stages can land (trial), or
    where the flight itself can be (upsilon_rest <= v <= v_o, and in planet mode above the
    ground: the outputs are only ever asked there; at v = 0 Python's V.7 raises)."""
    f = logic.nd_flight
    v_o, v_rest = f.upsilon_o, f.upsilon_rest
    rows = np.zeros((n, NMAX))
    for k in range(n):
        r = rng.random()
        if not trial:
            v = v_o if r < 0.03 else (v_rest if r < 0.06 else rng.uniform(v_rest, v_o))
        else:
            v = v_o if r < 0.02 else (0.0 if r < 0.03 else v_o * 10 ** rng.uniform(-6, 0.2))
        # ln m/m0 mostly in the range a flight reports; in trial stages also far below, where
        # the ground event's exp(-ln m) would overflow (the solver steps beyond the limit)
        lnm = rng.uniform(-800, -60) if trial and rng.random() < 0.05 else rng.uniform(-60, 0)
        if f.dynamics == 3:
            lnmu = 701.0 if rng.random() < 0.01 else rng.uniform(-60, 15)
            if not trial and f.mu_ground is not None:  # the ground stops it: p <= p0
                lnmu = min(lnmu, math.log(f.mu_ground) - lnm)
            rows[k, :5] = [v, rng.uniform(-3.5, 3.5), lnmu, rng.uniform(0, 1e4), lnm]
        elif f.dynamics == SPHERICAL:  # zeta: below the trial floor, in and above the tables
            zeta_max = 2.0 * v_o * v_o
            z = rng.random()
            if not trial:
                zeta = 0.0 if z < 0.03 else rng.uniform(0, 60 if z < 0.8 else zeta_max)
            elif z < 0.01:
                zeta = rng.choice([math.nan, -1.0, math.inf])
            else:
                zeta = rng.uniform(-3.0 if z < 0.05 else -1.0, 60 if z < 0.8 else zeta_max)
            theta = math.inf if trial and rng.random() < 0.005 else rng.uniform(-3.5, 3.5)
            rows[k, :5] = [v, theta, zeta, rng.uniform(0, 1e4), lnm]
        elif f.dynamics == SPHERICAL_3D:  # and the heading, the track frame's angles
            zeta_max = 2.0 * v_o * v_o
            z = rng.random()
            if not trial:
                zeta = 0.0 if z < 0.03 else rng.uniform(0, 60 if z < 0.8 else zeta_max)
                theta = rng.uniform(-spherical3d.THETA_LIMIT, spherical3d.THETA_LIMIT)
                phi = rng.uniform(-spherical3d.PHI_LIMIT, spherical3d.PHI_LIMIT)
            else:
                zeta = (
                    rng.choice([math.nan, -1.0, math.inf])
                    if z < 0.01
                    else rng.uniform(-3.0 if z < 0.05 else -1.0, 60 if z < 0.8 else zeta_max)
                )
                theta = math.inf if rng.random() < 0.005 else rng.uniform(-1.6, 1.6)
                phi = rng.uniform(-1.6, 1.6)
            psi = math.inf if trial and rng.random() < 0.005 else rng.uniform(-7, 7)
            lam = rng.uniform(-1, 700)
            rows[k] = [v, theta, psi, zeta, lam, phi, lnm]
        else:
            rows[k, :3] = [v, rng.uniform(0, 1e4), lnm]
    return rows


def python_outputs(logic, y, tau):
    """TavLogic._copy_outputs after Flight._set_outputs at (y, tau) (and PlanetFlight's)."""
    f = logic.nd_flight
    f.y, f.tau = [float(x) for x in y[: len(f.y)]], float(tau)
    f._set_outputs()
    if logic.flight is not f:
        logic.flight._set_outputs()
    logic._copy_outputs()
    return python_values(logic)


def new_stats():
    return dict(
        parameter_sets=0,
        refused=0,
        flights=0,
        level4_flights=0,
        level4_standard=0,
        level5_flights=0,
        states=0,
        steps=0,
        step_errors=0,
        stops=0,
        input_changes=0,
        input_stops=0,
        mass_limit=0,
    )


def fly_random(lib, rng, draw, stats, n_states):
    """Parameter sets from draw(rng) until n_states random states were compared: the same
    acceptance, messages and values after initialisation, then the right-hand side, the events
    and the outputs at random states, then random steps and input changes."""
    t0 = time.perf_counter()
    while stats["states"] < n_states:
        params = draw(rng)
        T, logic = new_pair(lib, params)
        stats["parameter_sets"] += 1
        try:
            assert messages(lib, T) == logic.log, params
            assert bool(lib.tn_has_flight(T)) == (logic.flight is not None), params
            assert_same(c_values(lib, T), python_values(logic), ("init", params))
            logic.log.clear()
            if logic.flight is None:
                stats["refused"] += 1
                continue
            stats["flights"] += 1
            f = logic.nd_flight
            stats["level4_flights"] += f.dynamics == SPHERICAL
            stats["level4_standard"] += f.dynamics == SPHERICAL and logic.atmosphere == 1
            stats["level5_flights"] += f.dynamics == SPHERICAL_3D
            n = len(f.y)
            assert lib.tn_flight_n(T) == n
            saved = logic.flight.get_state()
            ys = random_states(rng, logic, STATES_PER_FLIGHT)
            taus = np.array([rng.uniform(0, 100) for _ in ys])
            # the right-hand side (Flight._rhs), the events (Flight._events)
            fc = np.zeros_like(ys)
            lib.tn_rhs(T, len(ys), ptr(ys), ptr(fc))
            rhs, _ = f._rhs()
            fp = np.array([rhs([float(x) for x in y[:n]]) + [0.0] * (NMAX - n) for y in ys])
            d = ulps(fc, fp)
            WORST["ulps"] = max(WORST["ulps"], float(d.max()))
            assert d.max() <= ULPS, ("rhs", params, ys[np.argmax(d.max(axis=1))])
            gc = np.zeros((len(ys), EVMAX))
            lib.tn_events(T, len(ys), ptr(ys), ptr(gc))
            events = f._events()
            gp = np.array(
                [
                    [ev.g([float(x) for x in y[:n]]) for ev in events]
                    + [0.0] * (EVMAX - len(events))
                    for y in ys
                ]
            )
            d = ulps(gc, gp)
            WORST["ulps"] = max(WORST["ulps"], float(d.max()))
            assert d.max() <= ULPS, ("events", params, ys[np.argmax(d.max(axis=1))])
            # the outputs (Flight._set_outputs, TavLogic._copy_outputs)
            ys = random_states(rng, logic, STATES_PER_FLIGHT, trial=False)
            oc = np.zeros((len(ys), lib.tn_n_vr()))
            ok = np.zeros(len(ys), dtype=np.int32)
            lib.tn_outputs(
                T,
                len(ys),
                ptr(ys),
                ptr(taus),
                ptr(oc),
                ok.ctypes.data_as(ctypes.POINTER(ctypes.c_int)),
            )
            assert ok.all()  # ln m >= -60: no mass ratio underflows to 0 here
            for y, tau, row in zip(ys, taus, oc):
                assert_same(row, python_outputs(logic, y, tau), ("outputs", params, list(y)))
            stats["states"] += len(ys)
            logic.flight.set_state(saved)
            logic._copy_outputs()
            _steps(lib, T, logic, rng, stats)
        finally:
            lib.tn_free(T)
    seconds = time.perf_counter() - t0
    print(
        "\ncomposition: "
        + json.dumps(dict(stats, max_ulps=WORST["ulps"], seconds=round(seconds, 1)))
    )


def test_random_parameters_states_and_flights(lib):
    rng = random.Random(SEED)
    stats = new_stats()
    fly_random(lib, rng, random_parameters, stats, N_STATES)
    assert stats["flights"] > 500 and stats["refused"] > 200 and stats["stops"] > 50
    assert stats["steps"] > 5000 and stats["input_changes"] > 1000
    # stops at an input change (event_time, the log) and steps refused at the least mass ratio
    assert stats["input_stops"] > 5 and stats["mass_limit"] > 5


def test_random_level4_parameters_states_and_flights(lib):
    """Dynamics 4 (tavmodel.spherical through PlanetFlight): the start checks of planet mode,
    the rates, the three events (orbit at the circular speed at r with omega, rest, ground
    -zeta), the outputs (h, D, q and Mach of the atmosphere in use) and the steps, over every
    planet, rotation and atmosphere."""
    rng = random.Random(SEED + 4)
    stats = new_stats()
    fly_random(lib, rng, level4_parameters, stats, N_STATES_LEVEL4)
    assert stats["level4_flights"] > 300 and stats["level4_standard"] > 100
    assert stats["refused"] > 200 and stats["stops"] > 100
    assert stats["steps"] > 3000 and stats["input_changes"] > 600


def test_random_level5_parameters_states_and_flights(lib):
    """Dynamics 5 (tavmodel.spherical3d through PlanetFlight): the level-5 settings' checks in
    both modes, the start checks, the rates in the track frame, the five events, the outputs
    (the geographic position and heading, the crossrange) and the steps with bank changes, over
    every planet, rotation, atmosphere and gravity."""
    rng = random.Random(SEED + 5)
    stats = new_stats()
    fly_random(lib, rng, level5_parameters, stats, N_STATES_LEVEL5)
    assert stats["level5_flights"] > 200
    assert stats["refused"] > 150 and stats["stops"] > 50
    assert stats["steps"] > 2000 and stats["input_changes"] > 400


def _steps(lib, T, logic, rng, stats):
    """Random communication steps and input changes: the same statuses, messages and values."""
    scale = logic.t_scale
    point_mass = logic.nd_flight.dynamics == 3
    t = 0.0
    for _ in range(12):
        if rng.random() < 0.3:
            name = rng.choice(["eta", "Lambda", "sigma"])
            value = PLAUSIBLE[name](rng)
            stopped = logic.flight.reason
            st_set = lib.tn_set(T, VR[name], value)
            logic.set_inputs([(name, value)])
            assert st_set == (3 if any(s == 3 for s, _, _ in logic.log) else 0), logic.log
            assert messages(lib, T) == logic.log, logic.log[-3:]
            logic.log.clear()
            assert_same(c_values(lib, T), python_values(logic), "input")
            stats["input_stops"] += logic.flight.reason is not None and stopped is None
            stats["input_changes"] += 1
        h = scale * 10 ** rng.uniform(-3, -0.3 if point_mass else 0.5)
        st_c = lib.tn_step(T, t, h)
        n_log = len(logic.log)
        go_on = logic.step(t, h)
        errors = any(s == 3 for s, _, _ in logic.log[n_log:])
        st_p = 3 if errors else (0 if go_on else 2)
        assert st_c == st_p, (st_c, st_p, logic.log[n_log:])
        assert not any("doStep at t =" in m for _, _, m in logic.log[n_log:])  # no exception
        stats["mass_limit"] += any("the mass ratio m/m0" in m for _, _, m in logic.log[n_log:])
        assert messages(lib, T) == logic.log, logic.log[-3:]
        logic.log.clear()
        assert_same(c_values(lib, T), python_values(logic), "step")
        stats["steps"] += 1
        stats["step_errors"] += st_c == 3
        if st_c == 2:
            stats["stops"] += 1
            break
        if st_c == 0:
            t += h
