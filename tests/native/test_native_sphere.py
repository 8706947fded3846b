"""The native FMU's level-4 atmospheres (fmu_native/src/tav_sphere.c over the tables that
fmu_native/sphere_tables.py generates) against tavmodel.spherical.Sphere, double for double.

The C performs Python's operations in Python's order on the same doubles, and CPython's math
module and the C call the same glibc libm (exp, log, pow, sqrt), so the defensible tolerance is
none: every mu, mu_ground and speed of sound is compared by its 64 bits (inf with INFINITY, and
NaN only with NaN). A wrong constant, operand order or cell shows as a different double.

Points: random altitudes and mass ratios over the flight's range and beyond, and the edges where
a wrong comparison or index would show: every cell boundary and table node of the prepared
cubics (and one ulp either side), US 1976's layer bases and whole geopotential km, 86 km, the
table ends, the lowest altitude answered, zeta far above the top, the exponent cap of 700 (and
one ulp either side), ln m = 0 and -0.0, infinities and NaN. The C driver is
tests/c_host/sphere_driver.c, compiled with the native build's flags against the generated
tables.
"""

import math
import random
import struct
import subprocess
from pathlib import Path

import pytest

from tavmodel import atmosphere as atm
from tavmodel import codes, planets
from tavmodel import parameters as P
from tavmodel import spherical as sp

ROOT = Path(__file__).resolve().parents[2]
DRIVER = ROOT / "tests" / "c_host" / "sphere_driver.c"
SEED = 20261216
N_RANDOM = 3000
#: the ballistic coefficients: the ends of the parameter's range and some between
BETAS = (P.ballistic_coefficient.low, 0.37, 300.0, 4.5e4, P.ballistic_coefficient.high)
MU_GROUNDS = (1e-300, 1e-12, 1e-3, 0.37, 1.0, 42.0, 1e6, 1e300)
PLANETS = [planets.BY_INDEX[code] for code in sorted(codes.PLANETS)]  # C index = code - 1
INF, NAN = math.inf, math.nan


def bits(x):
    return struct.unpack("<Q", struct.pack("<d", x))[0]


def same(c_bits, x):
    """The C's double (its 64 bits) is Python's x: bit for bit, NaN with any NaN."""
    c = struct.unpack("<d", struct.pack("<Q", c_bits))[0]
    return (math.isnan(c) and math.isnan(x)) or c_bits == bits(x)


def hx(x):
    return float(x).hex()


def build_driver(d, sanitize=False):
    """run(commands) -> the driver's answer lines; the driver built in d with the native
    build's flags (and its sanitizers: a report ends the process, which fails the run)."""
    from fmu_native import sphere_tables
    from fmu_native.generate import SRC, constants_header, equations_header
    from tavtools import compiler
    from tavtools.build_native import CFLAGS, SANITIZE

    try:
        compiler.command()
    except RuntimeError as exc:
        pytest.skip(str(exc))
    (d / "tav_sphere_tables.h").write_text(sphere_tables.header())
    (d / "tav_equations.h").write_text(equations_header())  # sc_mu_ratio, sph_mu_scale
    (d / "tav_constants.h").write_text(constants_header())  # the range of density_scale
    flags = [f for f in CFLAGS if f not in ("-shared", "-fPIC", "-fvisibility=hidden")]
    flags += SANITIZE if sanitize else []
    exe = d / "sphere_driver"
    sources = [DRIVER, SRC / "tav_sphere.c", SRC / "tav_checks.c"]
    try:
        compiler.run(
            flags + ["-Werror", f"-I{SRC}", f"-I{d}", *map(str, sources), "-lm", "-o", str(exe)],
            "test driver of tav_sphere.c",
        )
    except RuntimeError as exc:
        if sanitize and "sanitize" in str(exc) and "unrecognized" in str(exc):
            pytest.skip(f"the C compiler has no sanitizers: {exc}")
        raise

    def run(commands):
        proc = subprocess.run(
            [str(exe)], input="\n".join(commands) + "\n", capture_output=True, text=True
        )
        assert proc.returncode == 0 and not proc.stderr, proc.stderr[-2000:]
        out = proc.stdout.splitlines()
        assert len(out) == len(commands)
        return out

    return run


@pytest.fixture(scope="module")
def driver(tmp_path_factory):
    return build_driver(tmp_path_factory.mktemp("sphere"))


@pytest.fixture(scope="module")
def sanitized_driver(tmp_path_factory):
    return build_driver(tmp_path_factory.mktemp("sphere_sanitized"), sanitize=True)


def make_command(planet_index, atmosphere, beta, density_scale=1.0):
    return f"planet {planet_index} {atmosphere} {hx(beta)} {hx(density_scale)}"


def around(x, n=1):
    """x and the doubles n ulps either side."""
    out = [x]
    lo = hi = x
    for _ in range(n):
        lo, hi = math.nextafter(lo, -INF), math.nextafter(hi, INF)
        out += [lo, hi]
    return out


def edge_zetas(planet, atmosphere):
    """The altitudes (zeta) where the C could part from the Python: cells, nodes, layers, ends."""
    z = [0.0, -0.0, sp.ZETA_TRIAL_MIN, -0.5, 1e3, 1e6, 1e300, -1e300]
    if atmosphere == 1:
        H = planet.H
        a = planet.standard_atmosphere()
        if isinstance(a, atm.US1976):
            _, layers, zeta_86, cubic, _ = sp.us1976_tables(H)
            nodes = atm._TZ
            r0 = atm.R0
            geopotential = [layer[0] for layer in layers] + [1000.0 * i for i in range(87)]
            z += [r0 * g / (r0 - g) / H for g in geopotential] + [zeta_86, 0.999 * -r0 / H]
        else:
            cubic, _, _ = sp.tabulated_tables(a, H)
            nodes = a._z
            z += [a.h_min / H, (a.h_bottom - 3 * a.H_bottom) / H]
        zeta0, per_zeta, intervals, cells = cubic
        z += [zeta0 + c / per_zeta for c in range(len(cells) + 2)]
        z += [iv[0] for iv in intervals if iv is not None]
        z += [n / H for n in nodes]
    return sorted({x for y in z for x in around(y)}, key=lambda v: (v, math.copysign(1, v)))


def points(sphere, zetas, rng):
    """(zeta, ln m) pairs: each edge with ln m = 0, -0.0, a few values and the cap of 700 (the
    ln m at which ln mu reaches 700, and one ulp either side), then random pairs."""
    out = []
    for zeta in zetas:
        out += [(zeta, 0.0), (zeta, -0.0), (zeta, -2.5), (zeta, 1.5)]
        mu = python_mu(sphere, zeta, 0.0)
        if 0.0 < mu < INF:
            out += [(zeta, lnm) for lnm in around(math.log(mu) - sp._LN_MU_MAX, 2)]
    out += [(z, lnm) for z in (0.3, 12.0) for lnm in around(-sp._LN_MU_MAX, 2)]
    out += [(z, lnm) for z in (0.0, 5.0, 300.0) for lnm in (-INF, INF, NAN, -1e308, 1e308)]
    out += [(NAN, 0.0), (NAN, -3.0), (-INF, 0.0)]
    for _ in range(N_RANDOM):
        zeta = rng.uniform(sp.ZETA_TRIAL_MIN, 160.0)
        if rng.random() < 0.1:
            zeta = rng.choice((-1, 1)) * 10.0 ** rng.uniform(-8, 4)
        lnm = -rng.expovariate(0.5) if rng.random() < 0.9 else rng.uniform(-800.0, 5.0)
        out.append((zeta, lnm))
    return out


def python_mu(sphere, zeta, lnm):
    """Sphere.mu_at, or what the C answers where it raises (tav_sphere.c's header comment:
    only for US 1976, far outside the flight's zeta >= -1)."""
    try:
        return sphere.mu_at(zeta, lnm)
    except (IndexError, ZeroDivisionError, OverflowError):
        if zeta == INF:  # int(inf)
            return 0.0
        assert zeta * sphere.H <= -atm.R0  # no geopotential altitude
        return INF
    except ValueError:  # int(nan)
        assert math.isnan(zeta)
        return INF


def compare_mu(driver, make, sphere, pairs):
    commands = [make, "ground"] + [f"mu {hx(z)} {hx(lnm)}" for z, lnm in pairs]
    out = driver(commands)
    assert out[0] == "ok", out[0]
    assert same(int(out[1], 16), sphere.mu_ground), ("mu_ground", out[1], sphere.mu_ground)
    bad = []
    expected = [python_mu(sphere, z, lnm) for z, lnm in pairs]
    for (z, lnm), c, x in zip(pairs, out[2:], expected):
        if not same(int(c, 16), x):
            bad.append((z, lnm, c, x))
    assert not bad, f"{len(bad)} of {len(pairs)} differ, e.g. {bad[:5]}"
    return expected


@pytest.mark.parametrize("atmosphere", [0, 1])
@pytest.mark.parametrize("planet", PLANETS, ids=lambda p: p.name)
def test_mu_of_every_planet_and_atmosphere_is_the_pythons_bit_for_bit(driver, planet, atmosphere):
    index = PLANETS.index(planet)
    rng = random.Random(SEED + 10 * index + atmosphere)
    zetas = edge_zetas(planet, atmosphere)
    kinds = set()
    for beta in BETAS:
        sphere = sp.Sphere.of_planet(planet, beta, atmosphere=atmosphere)
        pairs = points(sphere, zetas, rng)
        values = compare_mu(driver, make_command(index, atmosphere, beta), sphere, pairs)
        kinds |= {
            "inf" if v == INF else "0" if v == 0.0 else "nan" if v != v else "finite"
            for v in values
        }
    # the points reach every kind of answer: the cap (inf), underflow (0) and ordinary mu
    assert {"inf", "0", "finite"} <= kinds
    for k in (0.37, 2.9):  # a dispersed atmosphere: its density k times, to the bit as well
        sphere = sp.Sphere.of_planet(planet, 300.0, atmosphere=atmosphere, density_scale=k)
        compare_mu(
            driver, make_command(index, atmosphere, 300.0, k), sphere, points(sphere, zetas, rng)
        )


@pytest.mark.parametrize("mu_ground", MU_GROUNDS)
def test_mu_of_the_isothermal_sphere_is_the_pythons_bit_for_bit(driver, mu_ground):
    sphere = sp.Sphere.isothermal(mu_ground)
    rng = random.Random(SEED)
    compare_mu(driver, f"iso {hx(mu_ground)}", sphere, points(sphere, edge_zetas(None, 0), rng))


@pytest.mark.parametrize("atmosphere", [0, 1])
@pytest.mark.parametrize("planet", PLANETS, ids=lambda p: p.name)
def test_under_the_sanitizers_every_edge_is_answered_the_same(sanitized_driver, planet, atmosphere):
    # ASan and UBSan with float-cast-overflow: no read outside a table, no cast of a double
    # out of int's range (the cell and km indices), at every edge and the points far outside
    index = PLANETS.index(planet)
    sphere = sp.Sphere.of_planet(planet, 300.0, atmosphere=atmosphere)
    pairs = points(sphere, edge_zetas(planet, atmosphere), random.Random(SEED))
    compare_mu(sanitized_driver, make_command(index, atmosphere, 300.0), sphere, pairs)
    zetas = sound_zetas(planet, atmosphere, random.Random(SEED))
    out = sanitized_driver(
        [make_command(index, atmosphere, 300.0)] + [f"sound {hx(z)}" for z in zetas]
    )
    assert all(same(int(c, 16), python_sound(sphere, z)) for z, c in zip(zetas, out[1:]))


def test_where_python_raises_the_c_rejects_the_stage_or_takes_the_limit(driver):
    # US 1976 only, and only where the flight never asks (it rejects zeta < -1 first)
    sphere = sp.Sphere.of_planet(planets.EARTH, 300.0, atmosphere=1)
    cases = [(-2.0 * atm.R0 / planets.EARTH.H, 0.0, IndexError, INF), (NAN, 0.0, ValueError, INF)]
    cases.append((INF, 0.0, OverflowError, 0.0))
    out = driver([make_command(0, 1, 300.0)] + [f"mu {hx(z)} {hx(m)}" for z, m, _, _ in cases])
    for (zeta, lnm, error, c_answer), c in zip(cases, out[1:]):
        with pytest.raises(error):
            sphere.mu_at(zeta, lnm)
        assert same(int(c, 16), c_answer), (zeta, c)


def sound_zetas(planet, atmosphere, rng):
    z = edge_zetas(planet, atmosphere) + [rng.uniform(-2.0, 200.0) for _ in range(N_RANDOM)]
    return z + [INF, -INF, NAN]


def python_sound(sphere, zeta):
    """Sphere.speed_of_sound, NaN where it raises (the atmosphere refuses a non-finite h)."""
    try:
        return sphere.speed_of_sound(zeta)
    except ValueError:
        assert not math.isfinite(zeta * sphere.H)
        return NAN


@pytest.mark.parametrize("atmosphere", [0, 1])
@pytest.mark.parametrize("planet", PLANETS, ids=lambda p: p.name)
def test_speed_of_sound_is_the_pythons_bit_for_bit(driver, planet, atmosphere):
    rng = random.Random(SEED + atmosphere)
    sphere = sp.Sphere.of_planet(planet, 300.0, atmosphere=atmosphere)
    zetas = sound_zetas(planet, atmosphere, rng)
    out = driver(
        [make_command(PLANETS.index(planet), atmosphere, 300.0)] + [f"sound {hx(z)}" for z in zetas]
    )
    assert out[0] == "ok"
    bad = [(z, c, python_sound(sphere, z)) for z, c in zip(zetas, out[1:])]
    bad = [b for b in bad if not same(int(b[1], 16), b[2])]
    assert not bad, f"{len(bad)} of {len(zetas)} differ, e.g. {bad[:5]}"
    finite = [python_sound(sphere, z) for z in zetas]
    assert sum(math.isfinite(v) for v in finite) >= len(zetas) - 3


@pytest.mark.parametrize(
    "make, python",
    [
        (f"iso {hx(v)}", lambda v=v: sp.Sphere.isothermal(v))
        for v in (0.0, -0.0, -1.0, NAN, INF, -INF, 1e305, 5e-324)
    ]
    + [
        (make_command(i, a, b), lambda i=i, a=a, b=b: sp.Sphere.of_planet(PLANETS[i], b, 0, a))
        for i in range(len(PLANETS))
        for a in (0, 1)
        for b in (0.0, -300.0, NAN, INF, 5e-324, 1e-300, 1e308)
    ]
    + [
        (make_command(0, a, 300.0), lambda a=a: sp.Sphere.of_planet(planets.EARTH, 300.0, 0, a))
        for a in (2, -1)
    ]
    + [
        (
            make_command(1, a, 300.0, k),
            lambda a=a, k=k: sp.Sphere.of_planet(planets.MARS, 300.0, 0, a, k),
        )
        for a in (0, 1)
        for k in (0.0, -1.0, 10.5, NAN, INF)
    ],
)
def test_a_refusal_carries_pythons_message_and_keeps_the_sphere(driver, make, python):
    try:
        python()
        message = None
    except ValueError as exc:
        message = str(exc)
    good = sp.Sphere.of_planet(planets.MARS, 300.0, atmosphere=1)
    out = driver([make_command(1, 1, 300.0), make, "ground", "mu 0x1.8p+1 -0x1p-1"])
    assert out[0] == "ok"
    assert out[1] == ("ok" if message is None else f"err {message}")
    if message is not None:  # the sphere made before is kept
        assert same(int(out[2], 16), good.mu_ground)
        assert same(int(out[3], 16), good.mu_at(3.0, -0.5))


def test_a_planet_index_out_of_range_is_refused_with_the_valid_ones(driver):
    choices = list(range(len(codes.PLANETS)))
    out = driver([make_command(len(choices), 1, 300.0), make_command(-1, 0, 300.0)])
    assert out == [
        f"err planet_index = {len(choices)} is not one of {choices}",
        f"err planet_index = -1 is not one of {choices}",
    ]


def test_a_sphere_copied_as_bytes_answers_as_the_original(driver):
    # the FMU state holds the TavSphere by value: a memcpy of it, with the original's memory
    # overwritten, must answer every question as before (no pointer into the original)
    rng = random.Random(SEED)
    for make, sphere in [
        (make_command(i, a, 300.0), sp.Sphere.of_planet(PLANETS[i], 300.0, 0, a))
        for i in range(len(PLANETS))
        for a in (0, 1)
    ] + [("iso 0x1.8p-3", sp.Sphere.isothermal(0.1875))]:
        pairs = [(rng.uniform(-1.0, 40.0), rng.uniform(-3.0, 0.0)) for _ in range(200)]
        sounds = [] if make.startswith("iso") else [z for z, _ in pairs[:50]]
        out = driver(
            [make, "copy", "ground"]
            + [f"mu {hx(z)} {hx(m)}" for z, m in pairs]
            + [f"sound {hx(z)}" for z in sounds]
        )
        assert out[:2] == ["ok", "ok"]
        assert same(int(out[2], 16), sphere.mu_ground)
        mus, sound_out = out[3 : 3 + len(pairs)], out[3 + len(pairs) :]
        assert all(same(int(c, 16), sphere.mu_at(z, m)) for (z, m), c in zip(pairs, mus))
        assert all(same(int(c, 16), sphere.speed_of_sound(z)) for z, c in zip(sounds, sound_out))


@pytest.mark.parametrize("planet", PLANETS, ids=lambda p: p.name)
def test_the_c_mu_is_the_atmospheres_density_times_the_mu_scale(driver, planet):
    # an oracle outside spherical.py: mu(zeta, 0) = rho(zeta H) V_H^2/(2 g beta) (III.9 with
    # rho V_H^2/2), rho from tavmodel.atmosphere (US 1976's layers and table; a tabulated
    # atmosphere's published density at its nodes). 1e-13: spherical.py's cubics in powers of t
    # and its cells against atmosphere.py's Hermite form and bisection (its comment's bound)
    beta = 300.0
    a = planet.standard_atmosphere()
    k = sp.mu_scale(planet.V_H, planet.g, beta)
    rng = random.Random(SEED)
    if isinstance(a, atm.US1976):
        hs = [rng.uniform(a.h_min, a.h_max) for _ in range(2000)]
        rhos = [a.density(h) for h in hs]
    else:
        table = atm.TABLES[planet.standard]
        hs, rhos = list(table.Z_M), list(table.RHO)
    out = driver(
        [make_command(PLANETS.index(planet), 1, beta)]
        + [f"mu {hx(h / planet.H)} 0x0p+0" for h in hs]
    )
    for h, rho, c in zip(hs, rhos, out[1:]):
        mu = struct.unpack("<d", struct.pack("<Q", int(c, 16)))[0]
        assert mu == pytest.approx(rho * k, rel=1e-13), h


def test_an_isothermal_sphere_has_no_speed_of_sound(driver):
    # Sphere.isothermal(mu_ground) has no dimensional atmosphere: Python cannot answer, C NaN
    with pytest.raises((AttributeError, TypeError)):
        sp.Sphere.isothermal(0.5).speed_of_sound(1.0)
    out = driver(["iso 0x1p-1", "sound 0x1p+0"])
    assert out[0] == "ok" and math.isnan(struct.unpack("<d", struct.pack("<Q", int(out[1], 16)))[0])
