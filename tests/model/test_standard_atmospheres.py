"""Tests of the planets' standard atmospheres (tavmodel.atmosphere.TabulatedAtmosphere and the
generated tables) and of the planets' rotation rates.

Published values are typed from the sources, not from the code:
  * VIRA low-latitude model, Seiff et al. 1985 (Adv. Space Res. 5(11), 3-58), its table every
    5 km (T [K], p [bar], rho [kg/m^3]);
  * the Mars-GRAM and Titan-GRAM mean profiles (the rows printed in the carrier files named in
    docs/fidelity.md);
  * Huygens HASI at Titan's surface and tropopause, Fulchignoni et al. 2005 (Nature 438, 785):
    1467 hPa, 93.65 K; minimum 70.43 K at 44 km;
  * sidereal rotation periods of the NASA planetary fact sheets and Earth's IERS rate.
The interpolation is checked against scipy's PchipInterpolator on the source tables, an
implementation nobody here wrote.
"""

import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.interpolate import PchipInterpolator

from tavmodel import planets
from tavmodel.atmosphere import TABLES, TabulatedAtmosphere, pchip_slopes
from tavmodel.scales import Scales

ROOT = Path(__file__).resolve().parents[2]
BODIES = {"venus": planets.VENUS, "mars": planets.MARS, "titan": planets.TITAN}


def _load_tool(name):
    spec = importlib.util.spec_from_file_location(name, ROOT / "tools" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


gen = _load_tool("gen_planet_atmospheres")


@pytest.fixture(params=sorted(BODIES), scope="module")
def body(request):
    return request.param


@pytest.fixture(scope="module")
def atm(body):
    return BODIES[body].standard_atmosphere()


def vec(f, z):
    return np.array([f(float(x)) for x in z])


# ---- against the published values ---------------------------------------------------------

# Seiff et al. 1985, low latitudes, every 10 km: z [km], T [K], p [bar], rho [kg/m^3]
VIRA = [
    (0, 735.3, 92.10, 64.79), (10, 658.2, 47.39, 37.72), (20, 580.7, 22.52, 20.39),
    (30, 496.9, 9.581, 10.15), (40, 417.6, 3.501, 4.404), (50, 350.5, 1.066, 1.594),
    (60, 262.8, 0.2357, 0.4694), (70, 229.8, 0.03690, 0.08393), (80, 197.1, 0.004476, 0.01186),
    (90, 169.4, 0.0003736, 0.001151),
]  # fmt: skip


@pytest.mark.parametrize("z_km, T, p_bar, rho", VIRA)
def test_venus_vira(z_km, T, p_bar, rho):
    a = planets.VENUS.standard_atmosphere()
    # 4 printed digits: half a unit of the last digit is at most 5e-4 relative
    assert a.temperature(z_km * 1e3) == pytest.approx(T, abs=0.05)
    assert a.pressure(z_km * 1e3) == pytest.approx(p_bar * 1e5, rel=5e-4)
    assert a.density(z_km * 1e3) == pytest.approx(rho, rel=5e-4)


def test_venus_gram_fairs_vira_above_90km():
    # VIRA prints 168.2 K, 9.814e-5 bar at 95 km and 175.4 K, 2.660e-5 bar at 100 km; the
    # Venus-GRAM profile the table follows fairs into the thermosphere model there
    a = planets.VENUS.standard_atmosphere()
    assert a.pressure(95e3) == pytest.approx(9.814, rel=1e-3)
    assert a.pressure(100e3) == pytest.approx(2.660, rel=5e-3)
    assert a.temperature(100e3) == pytest.approx(175.4, abs=2.5)


# rows of the GRAM mean profiles: z [km], T [K], p [Pa], rho [kg/m^3]
GRAM = {
    "mars": [(0, 227.50, 5.669e2, 1.319e-2), (25, 166.30, 4.093e1, 1.302e-3),
             (50, 131.00, 1.587, 6.420e-5), (100, 118.80, 1.846e-3, 7.749e-8),
             (125, 159.30, 5.203e-5, 1.632e-9)],
    "titan": [(0, 93.28, 1.46482e5, 5.43503), (1.5, 91.22, 1.35742e5, 5.14748),
              (40, 70.66, 1.41281e4, 6.73269e-1), (100, 142.06, 9.42505e2, 2.21942e-2),
              (500, 142.78, 1.38578e-1, 3.24451e-6), (1000, 175.00, 2.06414e-5, 3.89884e-10)],
}  # fmt: skip


@pytest.mark.parametrize(
    "name, z_km, T, p, rho", [(n, *row) for n, rows in GRAM.items() for row in rows]
)
def test_gram_rows(name, z_km, T, p, rho):
    a = BODIES[name].standard_atmosphere()
    assert a.temperature(z_km * 1e3) == pytest.approx(T, abs=0.005)
    assert a.pressure(z_km * 1e3) == pytest.approx(p, rel=5e-4)
    assert a.density(z_km * 1e3) == pytest.approx(rho, rel=5e-4)


def test_titan_against_huygens():
    # An independent measurement: HASI, 1467 hPa and 93.65 K at the surface, tropopause
    # minimum 70.43 K at 44 km. The Titan-GRAM mean is a model of the mean atmosphere, not of
    # that one descent: within 0.2 % in pressure, 0.5 K and 4 km.
    a = planets.TITAN.standard_atmosphere()
    assert a.pressure(0.0) == pytest.approx(1467e2, rel=2e-3)
    assert a.temperature(0.0) == pytest.approx(93.65, abs=0.5)
    z = np.arange(20e3, 80e3, 100.0)
    T = vec(a.temperature, z)
    assert T.min() == pytest.approx(70.43, abs=0.5)
    assert z[np.argmin(T)] == pytest.approx(44e3, abs=4e3)


# ---- the interpolation ----------------------------------------------------------------------


def test_generated_modules_are_current(body):
    committed = gen.output(body).read_text()
    assert gen.module_text(body) == committed


def test_pressure_is_scipy_pchip_of_the_source(body, atm):
    # the runtime's cubic Hermite with the tabulated slopes is PCHIP in ln p, as scipy computes it
    z, _, p, _ = gen.read_source(body)
    ref = PchipInterpolator(z, np.log(p))
    rng = np.random.default_rng(14)
    zs = np.concatenate([rng.uniform(z[0], z[-1], 3000), z])
    got = np.log(vec(atm.pressure, zs))
    assert np.allclose(got, ref(zs), rtol=0, atol=1e-12)
    H = vec(atm.scale_height, zs)
    assert np.allclose(-1.0 / H, ref.derivative()(zs), rtol=1e-9, atol=0)


def test_temperature_and_gas_factor_are_scipy_pchip_of_the_source(body, atm):
    # T and Z = p/(rho R_s T) are PCHIP cubics through the published nodes (no longer linear
    # between them: the kink of rho's slope at every node cost the integrator a rejected step
    # at each), so rho = p/(Z R_s T) is C1; scipy computes the reference from the source
    z, T, p, rho = gen.read_source(body)
    Z = p / (rho * BODIES[body].R_s * T)
    rng = np.random.default_rng(3)
    zs = np.concatenate([rng.uniform(z[0], z[-1], 3000), z])
    assert np.allclose(vec(atm.temperature, zs), PchipInterpolator(z, T)(zs), rtol=1e-13, atol=0)
    assert np.allclose(vec(atm.gas_factor, zs), PchipInterpolator(z, Z)(zs), rtol=1e-13, atol=0)
    # monotone between nodes, so T stays within its neighbouring published values (no
    # overshoot: T > 0 everywhere)
    i = np.searchsorted(z, zs, side="right").clip(1, len(z) - 1)
    got = vec(atm.temperature, zs)
    assert np.all(got >= np.minimum(T[i - 1], T[i]) - 1e-9)
    assert np.all(got <= np.maximum(T[i - 1], T[i]) + 1e-9)


def test_pchip_slopes_are_scipys():
    # the runtime's standard-library slopes against scipy's on data with extrema, flat runs and
    # uneven spacing (every branch of Fritsch-Butland and of the end formula)
    rng = np.random.default_rng(11)
    for n in (2, 3, 5, 40):
        x = np.cumsum(rng.uniform(0.1, 3.0, n))
        for y in (rng.normal(size=n), np.round(rng.normal(size=n)), np.cumsum(rng.normal(size=n))):
            ref = PchipInterpolator(x, y).derivative()(x)
            got = pchip_slopes(tuple(x.tolist()), tuple(y.tolist()))
            assert np.allclose(got, ref, rtol=1e-13, atol=1e-15), (n, y)


@pytest.mark.parametrize("name", ["density", "temperature", "speed_of_sound", "pressure"])
def test_slopes_continuous_at_interior_nodes(atm, name):
    # C1: the one-sided slopes of ln f at each interior node agree to 1e-4 of the slope scale
    # (the curvature over 0.1 m leaves < 1e-5; a kink as linear T and Z made, of 0.1-1 K/km in
    # T at ~200 K, is 1e-3-1e-1 of ln rho's slope 1/H)
    f = getattr(atm, name)
    d = 0.1
    for z in atm._z[1:-1]:
        left = (math.log(f(z)) - math.log(f(z - d))) / d
        right = (math.log(f(z + d)) - math.log(f(z))) / d
        scale = 1.0 / atm.scale_height(z)
        assert abs(right - left) <= 1e-4 * scale, (name, z, left, right)


def test_fritsch_carlson_monotone_intervals(body):
    # the sufficient condition for a monotone cubic, which the inverse's Newton relies on
    z, _, p, _ = gen.read_source(body)
    lnp = np.log(p)
    secant = np.diff(lnp) / np.diff(z)
    slopes = gen.pchip_slopes(z, lnp)
    a, b = slopes[:-1] / secant, slopes[1:] / secant
    assert np.all((a >= 0) & (b >= 0) & (a * a + b * b <= 9.0))


@pytest.fixture(scope="module")
def z_all(atm):
    rng = np.random.default_rng(5)
    nodes = np.array(atm._z)
    return np.unique(np.concatenate([
        rng.uniform(atm.h_min, atm.h_top + 10 * atm.H_top, 4000), nodes, nodes + 1e-3,
        nodes[1:] - 1e-3, [atm.h_min, atm.h_top + 1e6]]))  # fmt: skip


def test_pressure_and_density_monotone(atm, z_all):
    p = vec(atm.pressure, z_all)
    assert np.all(np.diff(p) < 0.0)
    assert np.all(vec(atm.density, z_all) > 0.0)
    assert np.all(vec(atm.scale_height, z_all) > 0.0)


def test_continuity_at_nodes_and_ends(atm):
    # every node (interior: both neighbouring cubics; ends: the isothermal extensions)
    for z in atm._z:
        lo, hi = z - 1e-6, z + 1e-6
        for f in (atm.pressure, atm.density, atm.temperature, atm.scale_height,
                  atm.speed_of_sound):  # fmt: skip
            assert f(hi) == pytest.approx(f(lo), rel=1e-8), (f.__name__, z)


def test_round_trip(atm, z_all):
    back = vec(lambda z: atm.altitude_from_pressure(atm.pressure(z)), z_all)
    assert np.max(np.abs(back - z_all)) <= 1e-6
    ps = np.geomspace(atm.pressure(atm.h_top + 20 * atm.H_top), atm.p_max, 1001)
    again = vec(lambda p: atm.pressure(atm.altitude_from_pressure(p)), ps)
    assert np.allclose(again, ps, rtol=1e-12, atol=0)


def test_gas_law(body, atm, z_all):
    # p = Z rho R_s T at every altitude, Z the table's p/(rho R_s T), equal to the published
    # values at the nodes
    R_s = BODIES[body].R_s
    for z in z_all[::20]:
        assert atm.pressure(z) == pytest.approx(
            atm.gas_factor(z) * atm.density(z) * R_s * atm.temperature(z), rel=1e-12
        )
        assert atm.speed_of_sound(z) == pytest.approx(
            math.sqrt(BODIES[body].gamma * atm.pressure(z) / atm.density(z)), rel=1e-12
        )
    z, T, p, rho = gen.read_source(body)
    Z = p / (rho * R_s * T)
    assert np.allclose(vec(atm.gas_factor, z), Z, rtol=1e-12)
    # the planet's R_s describes each table's gas below 100 km to 5 %: Venus' 43.44 kg/kmol
    # to 1.1 %, Mars to 5 %, Titan 5 % (its N2 near 94 K is dense, its CH4 light)
    below = z <= 100e3
    assert np.all(np.abs(Z[below] - 1.0) < 0.052)


def test_titan_and_low_venus_hydrostatic():
    # Where the source is hydrostatic, the interpolated scale height is p/(rho g): Titan to
    # 6e-3, Venus below 100 km to 3 % (VIRA). The Mars-GRAM mean is not (see docs).
    for planet, top, tol in ((planets.TITAN, 1000e3, 6e-3), (planets.VENUS, 100e3, 0.03)):
        a = planet.standard_atmosphere()
        for z in np.linspace(0.0, top, 97):
            g = planet.g * (planet.R / (planet.R + z)) ** 2
            assert a.scale_height(z) == pytest.approx(a.pressure(z) / (a.density(z) * g), rel=tol)


def test_beyond_the_table(atm):
    top, H = atm.h_top, atm.H_top
    for dz in (1.0, 1e3, 5 * H, 50 * H):
        assert atm.temperature(top + dz) == atm.temperature(top)
        assert atm.scale_height(top + dz) == H
        assert atm.pressure(top + dz) == pytest.approx(
            atm.pressure(top) * math.exp(-dz / H), rel=1e-12
        )
    bottom, H0 = atm.h_bottom, atm.H_bottom
    assert atm.h_min == pytest.approx(bottom - H0)
    assert atm.pressure(atm.h_min) == pytest.approx(atm.pressure(bottom) * math.e, rel=1e-12)
    assert atm.pressure(atm.h_min) == pytest.approx(atm.p_max, rel=1e-12)
    assert atm.temperature(atm.h_min) == atm.temperature(bottom)
    assert atm.altitude_from_pressure(atm.p_max) == pytest.approx(atm.h_min, abs=1e-6)


@pytest.mark.parametrize("h", [-1e9, float("nan"), float("inf"), float("-inf")])
def test_bad_altitude(atm, h):
    for f in (atm.pressure, atm.density, atm.temperature, atm.scale_height,
              atm.speed_of_sound):  # fmt: skip
        with pytest.raises(ValueError) as info:
            f(h)
        assert str(info.value).startswith("h = ") and repr(h) in str(info.value)
        assert "standard atmosphere's range" in str(info.value)
    with pytest.raises(TypeError):
        atm.pressure("1000")


@pytest.mark.parametrize("factor", [0.0, -1.0, 1.0 + 1e-9, float("nan"), float("inf")])
def test_bad_pressure(atm, factor):
    p = factor * atm.p_max if factor == factor and factor not in (0.0, -1.0) else factor
    with pytest.raises(ValueError) as info:
        atm.altitude_from_pressure(p)
    assert str(info.value).startswith("p = ") and repr(p) in str(info.value)


def test_scales_accept_a_standard_atmosphere(body, atm):
    # the interface Scales relies on: h -> (upsilon, mu) -> h
    s = Scales(BODIES[body], 300.0, atmosphere=atm)
    for h in (0.0, 12e3, 60e3, atm.h_top + 3e4):
        nd = s.to_nondimensional(2000.0, h)
        assert s.to_dimensional(nd["upsilon"], nd["mu"])["h"] == pytest.approx(h, abs=1e-6)


def test_earth_standard_is_us1976():
    a = planets.EARTH.standard_atmosphere()
    assert repr(a) == "US1976()"
    assert a is planets.EARTH.standard_atmosphere()  # one object per planet


def test_tables_registry():
    assert set(TABLES) == set(BODIES)
    assert isinstance(planets.MARS.standard_atmosphere(), TabulatedAtmosphere)
    for name, planet in BODIES.items():
        assert planet.standard == name
        assert "GRAM" in planet.standard_atmosphere().source


# ---- rotation ---------------------------------------------------------------------------------


@pytest.mark.parametrize("planet, period_h", [
    (planets.EARTH, 23.9345), (planets.MARS, 24.6229), (planets.VENUS, -5832.6),
    (planets.TITAN, 15.945 * 24)])  # fmt: skip
def test_sidereal_rotation_rates(planet, period_h):
    assert planet.rotation_rate * period_h * 3600.0 == pytest.approx(2 * math.pi, rel=1e-12)


def test_rotation_facts():
    assert planets.EARTH.rotation_rate == pytest.approx(7.292115e-5, rel=2e-6)  # IERS
    assert planets.VENUS.rotation_rate < 0.0  # retrograde: Venus turns westward
    assert 243.0 == pytest.approx(-2 * math.pi / planets.VENUS.rotation_rate / 86400.0, abs=0.1)
    exo = planets.Planet("Exo", g=12.0, R=8.0e6, p0=2.0e5, T=250.0, R_s=300.0, gamma=1.35)
    assert exo.rotation_rate == 0.0
    with pytest.raises(ValueError, match="no standard atmosphere"):
        exo.standard_atmosphere()


@pytest.mark.parametrize("omega", [1e-2, -1e-2, float("nan"), float("inf")])
def test_bad_rotation_rate(omega):
    with pytest.raises(ValueError) as info:
        planets.Planet(
            "Exo", g=12.0, R=8.0e6, p0=2.0e5, T=250.0, R_s=300.0, gamma=1.35, rotation_rate=omega
        )
    assert str(info.value).startswith("Exo.rotation_rate = ")


def test_bad_standard_key():
    with pytest.raises(ValueError, match="Exo.standard = 'pluto'"):
        planets.Planet(
            "Exo", g=12.0, R=8.0e6, p0=2.0e5, T=250.0, R_s=300.0, gamma=1.35, standard="pluto"
        )
