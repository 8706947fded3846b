"""Tests of tavmodel.atmosphere.

References:
  * the published standard, NOAA/NASA/USAF, U.S. Standard Atmosphere, 1976, NOAA-S/T 76-1562:
    Table 4 (layer base values), Table 8 (M/M0 near 86 km), Tables I-III (properties by geometric
    altitude), Table VIII (number densities above 86 km); values quoted at their printed precision;
  * the ussa1976 package (https://github.com/rayference/ussa1976), an independent implementation
    of the same equations (its high-altitude atomic oxygen is 7 % high, see
    test_stock_ussa1976_above_86km);
  * tools/gen_us1976_table.py: the ussa1976 building blocks with that error corrected, the
    generator of the module's table above 86 km (tavmodel/_us1976_table.py).
"""

import importlib.util
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from tavmodel.atmosphere import US1976, IsothermalAtmosphere

ussa1976 = pytest.importorskip("ussa1976")

R0 = 6356766.0  # m, the standard's geopotential radius
G0 = 9.80665
R_S_AIR = 287.053  # J/(kg K), R*/M0 = 8314.32/28.9644 rounded as the standard prints it


def z_of_geopotential(H):
    return R0 * H / (R0 - H)


@pytest.fixture(scope="module")
def atm():
    return US1976()


def vec(f, z):
    return np.array([f(float(x)) for x in z])


# ---- the standard's high-altitude model, generator of the module's table ---------------------


def _load_tool(name):
    path = Path(__file__).resolve().parents[2] / "tools" / f"{name}.py"
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


gen_us1976 = _load_tool("gen_us1976_table")


@pytest.fixture(scope="module")
def standard_high():
    return gen_us1976.standard_above_86km()


def _at(grid, values, z):
    """Values at altitudes on the grid (the right-hand copy at a doubled point)."""
    i = np.searchsorted(grid, np.nextafter(z, np.inf), side="right") - 1
    assert np.allclose(grid[i], z, rtol=0, atol=1e-6)
    return values[i]


# ---- published values ------------------------------------------------------------------------

# Table 4: geopotential base altitude (m), T_M (K), pressure (Pa).
TABLE_4 = [
    (0.0, 288.15, 101325.0),
    (11000.0, 216.65, 22632.06),
    (20000.0, 216.65, 5474.889),
    (32000.0, 228.65, 868.0187),
    (47000.0, 270.65, 110.9063),
    (51000.0, 270.65, 66.93887),
    (71000.0, 214.65, 3.956420),
]

# Table I (geometric altitude): Z (m), T (K), p (Pa), rho (kg/m^3). T to 0.01 K or better,
# p to 5 significant digits, rho to 4 (5 below 86 km).
TABLE_I = [
    (0.0, 288.150, 1.01325e5, 1.2250),
    (20000.0, 216.650, 5.5293e3, 8.8910e-2),
    (50000.0, 270.650, 7.9779e1, 1.0269e-3),
    (86000.0, 186.87, 3.7338e-1, 6.958e-6),
    (90000.0, 186.87, 1.8359e-1, 3.416e-6),
    (95000.0, 188.42, 7.5966e-2, 1.393e-6),
    (100000.0, 195.08, 3.2011e-2, 5.604e-7),
    (110000.0, 240.00, 7.1042e-3, 9.708e-8),
    (120000.0, 360.00, 2.5382e-3, 2.222e-8),
    (130000.0, 469.27, 1.2505e-3, 8.152e-9),
    (150000.0, 634.39, 4.5422e-4, 2.076e-9),
    (200000.0, 854.56, 8.4736e-5, 2.541e-10),
    (300000.0, 976.01, 8.7704e-6, 1.916e-11),
    (500000.0, 999.24, 3.0236e-7, 5.215e-13),
    (1000000.0, 1000.00, 7.5138e-9, 3.561e-15),
]

# Table VIII: number densities (m^-3).
TABLE_VIII_Z = [86e3, 90e3, 95e3, 100e3, 110e3, 120e3, 150e3, 200e3, 300e3, 400e3, 500e3,
                600e3, 700e3, 800e3, 900e3, 1000e3]  # fmt: skip
TABLE_VIII = {
    "N2": [1.130e20, 5.547e19, 2.268e19, 9.210e18, 1.641e18, 3.726e17, 3.124e16, 2.925e15,
           9.593e13, 4.669e12, 2.592e11, 1.575e10, 1.038e9, 7.377e7, 5.641e6, 4.626e5],
    "O": [8.600e16, 2.443e17, 4.365e17, 4.298e17, 2.303e17, 9.275e16, 1.780e16, 4.050e15,
          5.443e14, 9.584e13, 1.836e13, 3.707e12, 7.840e11, 1.732e11, 3.989e10, 9.562e9],
    "O2": [3.031e19, 1.479e19, 5.830e18, 2.151e18, 2.621e17, 4.395e16, 2.750e15, 1.918e14,
           3.942e12, 1.252e11, 4.607e9, 1.880e8, 8.410e6, 4.105e5, 2.177e4, 1.251e3],
    "Ar": [1.351e18, 6.574e17, 2.583e17, 9.501e16, 1.046e16, 1.366e15, 5.000e13, 1.938e12,
           1.568e10, 2.124e8, 3.445e6, 6.351e4, 1.313e3, 3.027e1, 7.741e-1, 2.188e-2],
    "He": [7.582e14, 3.976e14, 1.973e14, 1.133e14, 5.821e13, 3.888e13, 2.106e13, 1.310e13,
           7.566e12, 4.868e12, 3.215e12, 2.154e12, 1.461e12, 1.001e12, 6.933e11, 4.850e11],
    "H": [0, 0, 0, 0, 0, 0, 3.767e11, 1.630e11, 1.049e11, 8.960e10, 8.000e10, 7.231e10,
          6.556e10, 5.961e10, 5.434e10, 4.967e10],
}  # fmt: skip


def test_layer_bases_table_4(atm):
    # Table 4 prints 7 significant digits; the bases chain through the layers exactly as here.
    for H, t_m, p in TABLE_4:
        z = z_of_geopotential(H)
        assert atm.molecular_scale_temperature(z) == pytest.approx(t_m, abs=1e-9)
        assert atm.pressure(z) == pytest.approx(p, rel=1e-6)


def test_tropopause_and_20km_geopotential(atm):
    # 11 km geopotential = 11019.07 m geometric; 20 km geopotential = 20063 m geometric. The often
    # quoted 5474.9 Pa belongs to 20 km geopotential, Table I gives 5529.3 Pa at 20 km geometric.
    z11 = z_of_geopotential(11000.0)
    assert z11 == pytest.approx(11019.07, abs=0.01)
    assert atm.temperature(z11) == pytest.approx(216.65, abs=1e-9)
    assert atm.temperature(z11 + 500.0) == pytest.approx(216.65, abs=1e-9)
    assert atm.pressure(z_of_geopotential(20000.0)) == pytest.approx(5474.9, abs=0.05)
    assert atm.pressure(20000.0) == pytest.approx(5529.3, abs=0.05)


def test_sea_level(atm):
    assert atm.pressure(0.0) == 101325.0
    assert atm.temperature(0.0) == 288.15
    assert atm.density(0.0) == pytest.approx(1.2250, abs=5e-5)
    assert atm.speed_of_sound(0.0) == pytest.approx(340.294, abs=5e-4)  # Table III
    assert atm.gravity(0.0) == G0
    assert atm.scale_height(0.0) == pytest.approx(R_S_AIR * 288.15 / G0, abs=1.0)
    assert atm.scale_height(0.0) == pytest.approx(8434.5, abs=0.05)  # Table II, H_P


@pytest.mark.parametrize("z, T, p, rho", TABLE_I)
def test_table_I(atm, z, T, p, rho):
    # T to its printed 0.01 K (the 110 km value is 239.9997 K from the standard's rounded
    # elliptical constants). p: 1e-4, twice the printed resolution at worst; the standard's own
    # quadrature above 86 km differs from a fine one by up to 6e-5. rho: 4 digits, 1.393 at 95 km
    # is resolved only to 3.6e-4.
    assert atm.temperature(z) == pytest.approx(T, abs=0.005 + 1e-9)
    assert atm.pressure(z) == pytest.approx(p, rel=1e-4)
    assert atm.density(z) == pytest.approx(rho, rel=4e-4)


def test_gravity_table_II(atm):
    assert atm.gravity(86000.0) == pytest.approx(9.5466, abs=5e-5)
    assert atm.gravity(1000000.0) == pytest.approx(7.3218, abs=5e-5)


def test_kinetic_temperature_80_to_86km_table_8(atm):
    # T = T_M M/M0; Table 8 gives M/M0 = 1 at 80 km, 0.999870 at 83 km, 0.999579 at 86 km.
    for z, ratio in ((80000.0, 1.0), (83000.0, 0.999870), (86000.0, 0.999579)):
        assert atm.temperature(z) / atm.molecular_scale_temperature(z) == pytest.approx(
            ratio, abs=1e-9
        )
    # ... which joins the standard's upper region, T7 = 186.8673 K from 86 to 91 km
    assert atm.temperature(86000.0) == pytest.approx(186.8673, abs=2e-4)
    assert atm.temperature(86000.5) == 186.8673
    # M/M0 falls monotonically from 80 to 86 km
    T_over_TM = vec(lambda z: atm.temperature(z) / atm.molecular_scale_temperature(z),
                    np.arange(80000.0, 86001.0, 50.0))  # fmt: skip
    assert np.all(np.diff(T_over_TM) <= 0.0)


def test_continuity_at_86km(atm):
    below, above = 86000.0, 86000.0 + 1e-6
    assert atm.pressure(above) == pytest.approx(atm.pressure(below), rel=1e-9)
    # the standard's two regions: rho differs by 3e-6 (its k N_A = 8314.34 vs R* = 8314.32),
    # T by 1e-4 K, H_P by 5e-4 (the high region's pressure is not quite hydrostatic, see module)
    assert atm.density(above) == pytest.approx(atm.density(below), rel=5e-6)
    assert atm.temperature(above) == pytest.approx(atm.temperature(below), abs=2e-4)
    assert atm.speed_of_sound(above) == pytest.approx(atm.speed_of_sound(below), rel=5e-6)
    assert atm.scale_height(above) == pytest.approx(atm.scale_height(below), rel=1e-3)


# ---- against the ussa1976 package -------------------------------------------------------------


@pytest.fixture(scope="module")
def z_low():
    z = np.linspace(0.0, 86000.0, 1721)
    bases = [z_of_geopotential(H) for H, _, _ in TABLE_4]
    return np.unique(np.concatenate([z, bases, np.array(bases) + 1e-3, np.array(bases[1:]) - 1e-3]))


def test_ussa1976_below_86km(atm, z_low):
    ds = ussa1976.compute(z=z_low, variables=["t", "p", "rho", "cs", "hp"])
    # ussa1976 reports T_M as its temperature below 86 km (no Table 8 correction): same closed
    # form, so agreement to rounding; the kinetic T agrees to 0.01 K below 80 km only.
    assert np.allclose(vec(atm.molecular_scale_temperature, z_low), ds.t.values, rtol=0, atol=1e-6)
    below80 = z_low <= 80000.0
    assert np.allclose(vec(atm.temperature, z_low[below80]), ds.t.values[below80], rtol=0,
                       atol=0.01)  # fmt: skip
    # ussa1976 takes M0 = 28.964425 from the composition instead of the standard's 28.9644,
    # which moves ln p by 8.7e-7 ln(p0/p) <= 1.2e-5 at 86 km: 2e-5 covers it.
    assert np.allclose(vec(atm.pressure, z_low), ds.p.values, rtol=2e-5, atol=0)
    assert np.allclose(vec(atm.density, z_low), ds.rho.values, rtol=2e-5, atol=0)
    assert np.allclose(vec(atm.speed_of_sound, z_low), ds.cs.values, rtol=2e-6, atol=0)
    assert np.allclose(vec(atm.scale_height, z_low), ds.hp.values, rtol=2e-6, atol=0)


def test_stock_ussa1976_above_86km(atm):
    z = np.linspace(86500.0, 1000e3, 1828)
    ds = ussa1976.compute(z=z, variables=["t", "p", "rho"])
    # same temperature formulas
    assert np.allclose(vec(atm.temperature, z), ds.t.values, rtol=1e-9, atol=0)
    # ussa1976 0.3.4 makes atomic oxygen 7 % too dense above 100 km (Table VIII); up to 95 km,
    # before much oxygen has built up, pressure and density agree to the 1e-3 asked for.
    lo = z <= 95000.0
    assert np.allclose(vec(atm.pressure, z[lo]), ds.p.values[lo], rtol=1e-3, atol=0)
    assert np.allclose(vec(atm.density, z[lo]), ds.rho.values[lo], rtol=1e-3, atol=0)
    # above, ussa1976 sits above the standard by the extra oxygen, at most 7 % of the total;
    # near 1000 km, where O is a minor species, its coarse log-log interpolation grid is left
    # (1e-3)
    hi = ~lo
    ratio = ds.p.values[hi] / vec(atm.pressure, z[hi])
    assert np.all((ratio > 0.998) & (ratio < 1.07))


def test_generator_reproduces_table_viii(standard_high):
    # Justifies the corrected generator: 4-digit Table VIII to 2e-3 (the worst, O at 300 km, is
    # -1.8e-3; the others within 5e-4); stock ussa1976 has O 7 % high.
    grid, _, _, _, n = standard_high
    for s, published in TABLE_VIII.items():
        got = _at(grid, n[s], np.array(TABLE_VIII_Z))
        pub = np.array(published, dtype=float)
        if s == "H":
            got, pub = got[pub > 0], pub[pub > 0]
            assert np.all(_at(grid, n[s], np.array(TABLE_VIII_Z[:6])) == 0.0)
        assert np.allclose(got, pub, rtol=2e-3, atol=0), s


def test_generated_module_is_current(standard_high):
    # The committed table is what the generator writes today: nobody edited it by hand and the
    # generator still reproduces it digit for digit.
    committed = (Path(__file__).resolve().parents[2] / "tavmodel" / "_us1976_table.py").read_text()
    assert gen_us1976.module_text(gen_us1976.table_rows(standard_high)) == committed


def test_table_interpolation_above_86km(atm, standard_high):
    # The module's table is this generator, scaled once to be continuous with the 0-86 km
    # layers (a 2.2e-5 change) and interpolated: p/generator is that constant to 1e-5
    # (interpolation <= 7e-7 except the 7.3e-6 hydrogen step absorbed just below 150 km).
    grid, t, p, rho, _ = standard_high
    z = np.unique(np.concatenate([np.arange(86002.0, 1000e3, 734.0), np.arange(86e3, 1000e3, 1e3),
                                  np.arange(148e3, 152e3, 100.0), [1000e3]]))  # fmt: skip
    rp = vec(atm.pressure, z) / _at(grid, p, z)
    rr = vec(atm.density, z) / _at(grid, rho, z)
    scale = rp[0]
    assert abs(scale - 1.0) < 3e-5
    assert np.allclose(rp / scale, 1.0, rtol=0, atol=1e-5)
    assert np.allclose(rr / scale, 1.0, rtol=0, atol=1e-5)
    # 86 km itself belongs to the layers below; at 110 km the table takes the linear segment's
    # 240 K, temperature() the elliptical segment's 239.9997 K
    above = (z > 86000.0) & (z != 110e3)
    assert np.allclose(vec(atm.temperature, z[above]), _at(grid, t, z[above]), rtol=1e-12, atol=0)


def test_scale_height_matches_generator_slope(atm, standard_high):
    # -1/(d ln p/dz) of the standard by central differences on the 2 m grid, away from the
    # breakpoints where the slope is one-sided
    grid, _, p, _, _ = standard_high
    z = np.arange(86500.0, 999e3, 1370.0)
    breaks = np.array([86e3, 91e3, 95e3, 97e3, 100e3, 110e3, 115e3, 120e3, 150e3, 500e3])
    z = z[np.min(np.abs(z[:, None] - breaks[None, :]), axis=1) > 10.0]
    i = np.searchsorted(grid, z)
    assert np.allclose(grid[i], z)
    slope = (np.log(p[i + 1]) - np.log(p[i - 1])) / (grid[i + 1] - grid[i - 1])
    ratio = vec(atm.scale_height, z) * -slope
    # 149-150 km carries the hydrogen step the table absorbs (7.3e-6 in ln p over 1 km)
    step = (z > 149e3) & (z < 150e3)
    assert np.any(step)
    assert np.allclose(ratio[~step], 1.0, rtol=0, atol=2e-5)
    assert np.allclose(ratio[step], 1.0, rtol=0, atol=3e-4)


# ---- inverse, monotonicity, scale height ------------------------------------------------------


@pytest.fixture(scope="module")
def z_all():
    rng = np.random.default_rng(1976)
    layer_bases = [z_of_geopotential(H) for H, _, _ in TABLE_4]
    breaks = [80e3, 86e3, 91e3, 95e3, 97e3, 100e3, 108e3, 110e3, 115e3, 120e3, 150e3, 200e3,
              500e3, 1000e3]  # fmt: skip
    special = np.concatenate([layer_bases, breaks, np.arange(86e3, 150e3, 1e3)])
    return np.unique(np.concatenate([
        rng.uniform(0.0, 1000e3, 3000),
        rng.uniform(0.0, 130e3, 2000),
        special,
        special[special > 0.0] - 0.5,
        special[special < 1e6] + 0.5,
        [0.0, 1e-9, 86000.0 - 1e-9, 86000.0 + 1e-9, 1000e3 - 1e-6],
    ]))  # fmt: skip


def test_round_trip(atm, z_all):
    back = vec(lambda z: atm.altitude_from_pressure(atm.pressure(z)), z_all)
    assert np.max(np.abs(back - z_all)) <= 1e-6


def test_round_trip_from_pressure(atm):
    ps = np.geomspace(atm.p_min, 101325.0, 2001)
    ps[0], ps[-1] = atm.p_min, 101325.0
    back = vec(lambda p: atm.pressure(atm.altitude_from_pressure(p)), ps)
    assert np.allclose(back, ps, rtol=1e-12, atol=0)
    assert atm.altitude_from_pressure(101325.0) == 0.0
    assert atm.altitude_from_pressure(atm.p_min) == pytest.approx(1000e3, abs=1e-6)


def test_monotone(atm):
    z = np.concatenate([np.arange(0.0, 1000e3, 10.0), [1000e3]])
    p = vec(atm.pressure, z)
    rho = vec(atm.density, z)
    assert np.all(np.diff(p) < 0.0)
    assert np.all(np.diff(rho) < 0.0)
    assert np.all(vec(atm.scale_height, z) > 0.0)
    ps = np.geomspace(101325.0, atm.p_min * 1.0000001, 5000)
    assert np.all(np.diff(vec(atm.altitude_from_pressure, ps)) > 0.0)


def test_scale_height_is_log_pressure_slope(atm):
    # central difference of ln p over +-1 m: truncation (1 m / H)^2 / 6 < 1e-8, rounding 1e-11
    z = np.concatenate([np.linspace(10.0, 85990.0, 400), np.linspace(86010.0, 999990.0, 600)])
    z = z[(np.abs(z - 100e3) > 2.0) & (np.abs(z - 110e3) > 2.0)]

    def dlnp(x):
        return (math.log(atm.pressure(x + 1.0)) - math.log(atm.pressure(x - 1.0))) / 2.0

    slope = vec(dlnp, z)
    assert np.allclose(vec(atm.scale_height, z), -1.0 / slope, rtol=1e-5, atol=0)


def test_scale_height_hydrostatic(atm):
    # Below 86 km -1/(d ln p/dz) is R* T/(M g) exactly; above, the standard's pressure is not
    # hydrostatic for its mean molar mass: within 2 % near 100 km, 2e-4 above 130 km.
    def hydrostatic(z):
        return 8314.32 * atm.temperature(z) / (atm.mean_molar_mass(z) * atm.gravity(z))

    for z in np.linspace(0.0, 86000.0, 173):
        assert atm.scale_height(z) == pytest.approx(hydrostatic(z), rel=1e-12)
        assert atm.scale_height(z) == pytest.approx(
            R_S_AIR * atm.molecular_scale_temperature(z) / atm.gravity(z), rel=2e-6
        )
    for z in np.linspace(86001.0, 130000.0, 200):
        assert atm.scale_height(z) == pytest.approx(hydrostatic(z), rel=0.02)
    for z in np.linspace(130000.0, 1000e3, 200):
        assert atm.scale_height(z) == pytest.approx(hydrostatic(z), rel=2e-4)


def test_ideal_gas_and_sound(atm, z_all):
    for z in z_all[::10]:
        p, rho, T, M = atm.pressure(z), atm.density(z), atm.temperature(z), atm.mean_molar_mass(z)
        assert p == pytest.approx(rho * 8314.32 * T / M, rel=1e-12)
        assert atm.speed_of_sound(z) == pytest.approx(math.sqrt(1.4 * 8314.32 * T / M), rel=1e-12)


# ---- errors ---------------------------------------------------------------------------------

BAD_H = [-1.0, -1e-9, 1000e3 + 1e-6, 1.3e5 * 1e3, float("nan"), float("inf"), float("-inf")]


@pytest.mark.parametrize("h", BAD_H)
@pytest.mark.parametrize("method", ["pressure", "temperature", "density", "speed_of_sound",
                                    "gravity", "scale_height", "molecular_scale_temperature",
                                    "mean_molar_mass"])  # fmt: skip
def test_us1976_bad_altitude(atm, method, h):
    with pytest.raises(ValueError) as info:
        getattr(atm, method)(h)
    msg = str(info.value)
    assert msg.startswith("h = ")
    assert repr(h) in msg
    assert "[0, 1000000] m" in msg


@pytest.mark.parametrize("p", [0.0, -1.0, 101325.0 * (1 + 1e-12), 2e5, 1e-12, float("nan"),
                               float("inf"), float("-inf")])  # fmt: skip
def test_us1976_bad_pressure(atm, p):
    with pytest.raises(ValueError) as info:
        atm.altitude_from_pressure(p)
    msg = str(info.value)
    assert msg.startswith("p = ")
    assert repr(p) in msg
    assert "101325" in msg


def test_range_attributes(atm):
    assert atm.h_min == 0.0
    assert atm.h_max == 1000e3
    assert atm.p_min == pytest.approx(7.5138e-9, rel=1e-4)
    atm.pressure(0)  # ints are altitudes too
    with pytest.raises(TypeError):
        atm.pressure("1000")


# ---- isothermal ---------------------------------------------------------------------------------


@pytest.fixture
def iso():
    return IsothermalAtmosphere(101325.0, 288.15, 287.053, 9.80665, 1.4)


def test_isothermal(iso):
    H = 287.053 * 288.15 / 9.80665
    assert iso.H == pytest.approx(H, rel=1e-15)
    assert iso.scale_height(12345.0) == iso.H
    assert iso.pressure(0.0) == 101325.0
    assert iso.pressure(iso.H) == pytest.approx(101325.0 / math.e, rel=1e-15)
    assert iso.pressure(-iso.H) == pytest.approx(101325.0 * math.e, rel=1e-15)
    assert iso.pressure(10 * iso.H) == pytest.approx(101325.0 * math.exp(-10.0), rel=1e-14)
    assert iso.temperature(5e4) == 288.15
    assert iso.density(0.0) == pytest.approx(101325.0 / (287.053 * 288.15), rel=1e-15)
    assert iso.density(0.0) == pytest.approx(1.2250, abs=5e-5)
    assert iso.speed_of_sound(1e4) == pytest.approx(math.sqrt(1.4 * 287.053 * 288.15), rel=1e-15)


def test_isothermal_round_trip(iso):
    for h in [-5000.0, 0.0, 1.0, 8434.5, 5e4, 3e5, 1e6]:
        assert iso.altitude_from_pressure(iso.pressure(h)) == pytest.approx(h, abs=1e-6)
    for p in [1e-12, 1.0, 101325.0, 2e5]:
        assert iso.pressure(iso.altitude_from_pressure(p)) == pytest.approx(p, rel=1e-13)
    assert iso.altitude_from_pressure(101325.0) == 0.0


@pytest.mark.parametrize("p", [0.0, -1.0, float("nan"), float("inf")])
def test_isothermal_bad_pressure(iso, p):
    with pytest.raises(ValueError) as info:
        iso.altitude_from_pressure(p)
    assert str(info.value).startswith("p = ") and repr(p) in str(info.value)


@pytest.mark.parametrize("h", [float("nan"), float("inf"), float("-inf")])
def test_isothermal_bad_altitude(iso, h):
    for method in (iso.pressure, iso.temperature, iso.density, iso.scale_height,
                   iso.speed_of_sound):  # fmt: skip
        with pytest.raises(ValueError) as info:
            method(h)
        assert str(info.value).startswith("h = ") and repr(h) in str(info.value)


@pytest.mark.parametrize("name, args", [
    ("p0", (0.0, 288.15, 287.0, 9.8, 1.4)), ("T", (1e5, -1.0, 287.0, 9.8, 1.4)),
    ("R_s", (1e5, 288.15, float("nan"), 9.8, 1.4)), ("g", (1e5, 288.15, 287.0, 0.0, 1.4)),
    ("gamma", (1e5, 288.15, 287.0, 9.8, 1.0))])  # fmt: skip
def test_isothermal_bad_parameters(name, args):
    with pytest.raises(ValueError) as info:
        IsothermalAtmosphere(*args)
    assert str(info.value).startswith(f"{name} = ")


# ---- FMU runtime constraint ---------------------------------------------------------------------


def test_imports_no_numpy():
    root = Path(__file__).resolve().parents[2]
    code = ("import sys; import tavmodel.atmosphere as a; a.US1976().pressure(1e5); "
            "bad = [m for m in ('numpy', 'scipy') if m in sys.modules]; "
            "sys.exit('imported: %s' % bad if bad else 0)")  # fmt: skip
    result = subprocess.run([sys.executable, "-c", code], cwd=root, capture_output=True, text=True,
                            env={"PYTHONPATH": str(root)})  # fmt: skip
    assert result.returncode == 0, result.stderr + result.stdout
