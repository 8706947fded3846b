"""density_scale: the atmosphere's density and pressure times k at every altitude, in tavmodel
(PlanetFlight, through the Sphere at dynamics 4) and in every TAV.fmu.

The oracle is the isothermal atmosphere's own symmetry: with p = k p0 exp(-h/H), the flight with
(k, h_0 + H ln k) sees at every point the pressure the flight with (1, h_0) sees H ln k lower, so
over a flat planet (dynamics 1-3: constant g) the two are one flight shifted up by H ln k. The
two integrate the same mu from mu_0 values one rounding apart, so V, theta and D agree to
1e-10 (relative) while h differs by H ln k. At dynamics 4 gravity falls with r and the shift is
no symmetry; there the fact is that the dynamic pressure rho V^2/2 at the same state is k times
the nominal one, in both atmospheres. The FMUs: the native TAV.fmu is the pythonfmu one's bit
for bit (CS and ME start outputs), and the refusals are the same line.
"""

import math

import numpy as np
import pytest

import fmu_oracles as oracles
from native_helpers import ERROR, OK, Instance, assert_tables_close
from tavmodel import parameters as P
from tavmodel import planets
from tavmodel.planet_flight import PlanetFlight


@pytest.mark.parametrize("k", [0.3, 2.5])
@pytest.mark.parametrize(
    "planet, dynamics, start",
    [
        ("Earth", 3, dict(V_0=6000.0, h_0=60000.0, theta_0=-0.02, Lambda=1.0)),
        ("Mars", 3, dict(V_0=3300.0, h_0=40000.0, theta_0=-0.05, Lambda=0.3)),
        ("Earth", 2, dict(V_0=2000.0, eta=0.6, Lambda=4.0)),
        ("Titan", 1, dict(V_0=1200.0, Lambda=2.0)),
    ],
)
def test_a_scaled_isothermal_flight_is_the_nominal_one_shifted_up(planet, dynamics, start, k):
    H = planets.get(planet).H
    shift = H * math.log(k)
    h_0 = start.get("h_0", 0.0)
    a = PlanetFlight(planet, dynamics=dynamics, **start)
    b = PlanetFlight(planet, dynamics=dynamics, density_scale=k, **{**start, "h_0": h_0 + shift})
    if dynamics == 3:
        assert b.h == pytest.approx(h_0 + shift, abs=1e-9 * H)
    compared = 0
    for t in np.arange(5.0, 3000.0, 5.0):
        ra, rb = a.advance(t), b.advance(t)
        if ra is not None or rb is not None:
            break
        assert b.V == pytest.approx(a.V, rel=1e-10)
        assert b.D == pytest.approx(a.D, rel=1e-10, abs=1e-10 * H)
        assert b.theta == pytest.approx(a.theta, abs=1e-10)
        assert b.h - a.h == pytest.approx(shift, abs=1e-9 * H)
        assert b.q == pytest.approx(a.q, rel=1e-9)  # p upsilon^2: the same p
        compared += 1
    assert compared >= 20


@pytest.mark.parametrize("dynamics, atmosphere", [(3, 0), (4, 0), (4, 1)])
def test_drag_at_the_same_altitude_is_k_times_the_nominal(dynamics, atmosphere):
    start = dict(V_0=6500.0, h_0=70000.0, theta_0=-0.01, Lambda=0.5)
    kw = dict(dynamics=dynamics, atmosphere=atmosphere) if dynamics == 4 else dict(dynamics=3)
    a = PlanetFlight("Earth", **kw, **start)
    for k in (0.1, 0.8, 3.0, 10.0):
        b = PlanetFlight("Earth", density_scale=k, **kw, **start)
        assert b.h == pytest.approx(a.h, rel=1e-12)  # h stays the geometric altitude
        assert b.q == pytest.approx(k * a.q, rel=1e-12)
        assert b.load_factor == pytest.approx(k * a.load_factor, rel=1e-12)
        assert b.Mach == a.Mach  # the speed of sound is the atmosphere's, unscaled


def test_density_scale_1_is_the_nominal_flight_bit_for_bit():
    start = dict(dynamics=4, atmosphere=1, V_0=3300.0, h_0=80000.0, theta_0=-0.01, Lambda=1.0)
    a = PlanetFlight("Mars", **start)
    b = PlanetFlight("Mars", density_scale=1.0, **start)
    for t in (100.0, 400.0):
        a.advance(t), b.advance(t)
        assert (a.V, a.h, a.D, a.q) == (b.V, b.h, b.D, b.q)


@pytest.mark.parametrize("value", [0.0, -1.0, 10.5, math.nan, math.inf])
def test_a_density_scale_out_of_range_is_refused_by_name(value):
    with pytest.raises(ValueError, match=r"density_scale = .* the valid range (is )?\(0, 10\]"):
        PlanetFlight("Earth", dynamics=3, density_scale=value)


# -- the FMUs ---------------------------------------------------------------------------------

FMU_CASES = {
    "earth-entry-d3": (
        dict(planet=1, dynamics=3, V_0=6000.0, h_0=70000.0, theta_0=-0.03, Lambda=0.8),
        1500.0,
        5.0,
    ),
    "earth-boost-glide-d2": (dict(planet=1, dynamics=2, V_0=2000.0, eta=0.0, Lambda=4.0), 900, 5),
    "mars-entry-d4-standard": (
        dict(planet=2, dynamics=4, atmosphere=1, V_0=3400.0, h_0=90000.0, theta_0=-0.08),
        1500.0,
        5.0,
    ),
    "venus-entry-d4-isothermal": (
        dict(planet=3, dynamics=4, rotation=1, V_0=6000.0, h_0=120000.0, theta_0=-0.05),
        1500.0,
        5.0,
    ),
}


@pytest.mark.parametrize("k", [0.6, 1.7])
@pytest.mark.parametrize("case", list(FMU_CASES))
def test_the_native_fmu_is_the_pythonfmu_fmu_s_bit_for_bit(native, python_fmu, fmi, case, k):
    start, stop, dt = FMU_CASES[case]
    kw = dict(early_return=True) if fmi == 3 else {}
    a, log_a = oracles.simulate(native, stop, dt, None, **kw, density_scale=k, **start)
    b, log_b = oracles.simulate(python_fmu, stop, dt, None, **kw, density_scale=k, **start)
    assert assert_tables_close(b, a, 0.0, label=case) == 0.0
    assert [m for _, m in log_a] == [m for _, m in log_b if not m.startswith("libpython: ")]
    nominal, _ = oracles.simulate(native, stop, dt, None, **kw, **start)
    # the parameter reaches the flight: from the same h_0 the first row's dynamic pressure is
    # k times; an equilibrium glide's mu follows from V (V.7), so there its altitude moves
    if start["dynamics"] >= 3:
        assert a["q"][0] == pytest.approx(k * nominal["q"][0], rel=1e-12)
        assert a["h"][0] == pytest.approx(nominal["h"][0], rel=1e-12)
    else:
        H = planets.get(oracles_planet(start["planet"])).H
        assert a["q"][0] == pytest.approx(nominal["q"][0], rel=1e-12)
        assert a["h"][0] - nominal["h"][0] == pytest.approx(H * math.log(k), rel=1e-9)


def oracles_planet(code):
    from tavmodel.codes import PLANETS

    return PLANETS[code]


def test_model_exchange_starts_from_the_scaled_atmosphere(native_fmu):
    from fmpy import simulate_fmu

    start, _, _ = FMU_CASES["mars-entry-d4-standard"]
    rows = {}
    for k in (1.0, 2.0):
        res = simulate_fmu(
            str(native_fmu),
            fmi_type="ModelExchange",
            solver="CVode",
            relative_tolerance=1e-10,
            stop_time=2.0,
            output_interval=1.0,
            start_values=dict(start, density_scale=k),
        )
        rows[k] = res
    assert rows[2.0]["q"][0] == pytest.approx(2.0 * rows[1.0]["q"][0], rel=1e-12)
    assert rows[2.0]["V"][-1] < rows[1.0]["V"][-1]  # twice the drag: slower after 2 s


REFUSALS = [
    dict(planet=1, dynamics=3, density_scale=0.0),
    dict(planet=2, dynamics=4, density_scale=10.5),
    dict(planet=0, dynamics=1, density_scale=2.0),
    dict(planet=0, dynamics=3, density_scale=-1.0),
]


@pytest.mark.parametrize("params", REFUSALS, ids=str)
def test_refusals_are_one_line_the_same_in_both_fmus(native_dir, python_dir, params):
    msgs = []
    for fmu_dir in (native_dir, python_dir):
        s = Instance(fmu_dir, **params)
        assert s.exit() == ERROR
        (msg,) = s.errors()
        assert "density_scale = " in msg, msg
        msgs.append(msg)
        assert s.reset() == OK and s.exit() == OK and s.step(0.5)[0] == OK
        s.close()
    assert msgs[0] == msgs[1]
    if params["planet"] == 0 and P.density_scale.low < params["density_scale"]:
        assert "valid only in planet mode" in msgs[0] and "is 1.0" in msgs[0]
    else:
        assert "outside the valid range (0, 10]" in msgs[0]
