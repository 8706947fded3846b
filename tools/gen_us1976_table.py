"""Write tavmodel/_us1976_table.py: the U.S. Standard Atmosphere 1976 above 86 km.

Run once at development time (`python tools/gen_us1976_table.py`); needs numpy, scipy and the
`ussa1976` package (the test extras). The generated module holds plain floats, so the FMU's
runtime atmosphere needs none of them.

The standard's high-altitude model (NOAA-S/T 76-1562, eqs. 33-40: number densities of N2, O,
O2, Ar, He and H from the diffusion and mixing equations) is integrated on a uniform 2 m grid
with the building blocks of ussa1976 0.3.4 (https://github.com/rayference/ussa1976), with two
corrections that make it reproduce the standard's Table VIII:
  * atomic oxygen below 115 km mixes with the mean molar mass M0 below 100 km (M(N2) above), as
    O2 does; ussa1976 0.3.4 uses M(N2) throughout for O, which leaves its n(O) 7 % above
    Table VIII from 100 km up;
  * Ar and He mix with the N2+O+O2 mean molar mass above 100 km.
tests/model/test_atmosphere.py imports standard_above_86km from here, checks it against Table VIII
and checks that table_rows() reproduces the committed module.
"""

from pathlib import Path

import numpy as np

JUMPS = (100e3, 110e3, 150e3)  # N2 mixing mass, T (elliptical -> linear), H switched on
# Breakpoints of the model (a temperature segment, the eddy-diffusion, transport-term or
# hydrogen regime changes): each appears twice in the table, with its left and right slopes.
HYDROGEN_ON = 150e3
BREAKPOINTS = (91e3, 95e3, 97e3, 100e3, 110e3, 115e3, 120e3, 150e3, 500e3)
OUTPUT = Path(__file__).resolve().parent.parent / "tavmodel" / "_us1976_table.py"


def grid(dz):
    # A point at each jump is doubled (left value, then nextafter for the right value), so that
    # the trapezoid rule never straddles a discontinuous integrand.
    g = list(np.round(np.arange(86e3, 1000e3 + dz / 2, dz), 6))
    for zj in sorted(JUMPS, reverse=True):
        i = g.index(zj)
        g.insert(i + 1, np.nextafter(zj, np.inf))
    return np.array(g)


def standard_above_86km(dz=2.0):
    """(grid, T, p, rho, number densities) of the 1976 standard, 86-1000 km (eqs. 33-40)."""
    from scipy.integrate import cumulative_trapezoid
    from ussa1976 import constants as k
    from ussa1976 import core as c

    z = grid(dz)
    m = c.compute_mean_molar_mass_high_altitude(z=z)  # M0 to 100 km, M(N2) above
    g = c.compute_gravity(z=z)
    t = c.compute_temperature_high_altitude(z=z)
    dt = c.compute_temperature_gradient_high_altitude(z=z)
    b115 = z < 115e3
    eddy = c.eddy_diffusion_coefficient(z[b115])

    def cum(y):
        return cumulative_trapezoid(y, z, initial=0.0)

    def profile(n7, y):
        return n7 * (k.T7 / t) * np.exp(-cum(y))

    def diffusing(s, nbg, mbg):
        d = c.thermal_diffusion_coefficient(nbg[b115], t[b115], k.A[s], k.B[s])
        return c.thermal_diffusion_term(s, z, g, t, dt, mbg, d, eddy)

    n = {"N2": profile(k.N2_7, m * g / (k.R * t))}
    n["O"] = profile(k.O_7, diffusing("O", n["N2"], m) + c.velocity_term_atomic_oxygen(z))
    n["O2"] = profile(k.O2_7, diffusing("O2", n["N2"], m) + c.velocity_term("O2", z))
    bg = n["N2"] + n["O"] + n["O2"]
    mbg = np.where(
        z <= 100e3, k.M0, (n["N2"] * k.M["N2"] + n["O"] * k.M["O"] + n["O2"] * k.M["O2"]) / bg
    )
    n["Ar"] = profile(k.AR_7, diffusing("Ar", bg, mbg) + c.velocity_term("Ar", z))
    n["He"] = profile(k.HE_7, diffusing("He", bg, mbg) + c.velocity_term("He", z))

    # Atomic hydrogen (eqs. 39-40): none up to 150 km; from 150 to 500 km the upward flux phi
    # adds to diffusive equilibrium, integrated down from n_H(500 km); above 500 km equilibrium.
    alpha = k.ALPHA["H"]
    y_h = k.M["H"] * g / (k.R * t)
    i500 = int(np.searchsorted(z, 500e3))
    tau = cum(y_h) - cum(y_h)[i500]
    mid = (z > 150e3) & (z <= 500e3)
    nbg = bg + n["Ar"] + n["He"]
    d_h = c.thermal_diffusion_coefficient(nbg[mid], t[mid], k.A["H"], k.B["H"])
    y = (k.PHI / d_h) * (t[mid] / k.T11) ** (1 + alpha) * np.exp(tau[mid])
    flux = -cumulative_trapezoid(y[::-1], z[mid][::-1], initial=0.0)[::-1]  # integral z..500 km
    n_h = np.zeros_like(z)
    n_h[mid] = (k.H_11 + flux) * (k.T11 / t[mid]) ** (1 + alpha) * np.exp(-tau[mid])
    top = z > 500e3
    n_h[top] = k.H_11 * (k.T11 / t[top]) ** (1 + alpha) * np.exp(-tau[top])
    n["H"] = n_h

    n_tot = sum(n.values())
    p = k.K * n_tot * t
    rho = sum(n[s] * k.M[s] for s in n) / k.NA
    return z, t, p, rho, n


def nodes():
    """Table altitudes, m: 1 km to 150 km (0.5 km from 105 km, 0.25 km from 108 to 110 km,
    where the elliptical temperature segment bends sharply), 2 km to 200 km, 5 km to 500 km,
    10 km to 1000 km; each breakpoint twice (left, right)."""
    z = list(np.arange(86e3, 105e3, 1e3)) + list(np.arange(105e3, 108e3, 500.0))
    z += list(np.arange(108e3, 110e3, 250.0)) + list(np.arange(110e3, 150e3, 1e3))
    z += list(np.arange(150e3, 200e3, 2e3)) + list(np.arange(200e3, 500e3, 5e3))
    z += list(np.arange(500e3, 1000e3 + 1.0, 10e3))
    out = []
    for x in z:
        out.append((float(x), "left"))
        if x in BREAKPOINTS:
            out.append((float(x), "right"))
    return out


def table_rows(standard=None):
    """Rows (Z, p, -1/(d ln p/dZ), rho, -1/(d ln rho/dZ)), formatted as the module prints them.

    Slopes are differences on the grid that never straddle a kink: central at an ordinary
    node, second-order one-sided at a breakpoint (the left row looks down, the right row up)
    and at the ends of the table.
    """
    z, _, p, rho, _ = standard if standard is not None else standard_above_86km()
    lnp, lnr = np.log(p), np.log(rho)
    rows = []
    for x, side in nodes():
        i = int(np.searchsorted(z, x))
        if side == "right" and x in JUMPS:
            i += 1  # the doubled grid point, just above the jump
        # Hydrogen switches on at 150 km, a 7e-6 step up in pressure: both rows take the value
        # above it, so the step is folded into 149-150 km and pressure stays monotone.
        iv = int(np.searchsorted(z, x)) + 1 if x == HYDROGEN_ON else i
        if (side == "left" and x in BREAKPOINTS) or i + 2 >= len(z):

            def slope(y):
                return (3 * y[i] - 4 * y[i - 1] + y[i - 2]) / (z[i] - z[i - 2])
        elif side == "right" or i == 0:

            def slope(y):
                return (-3 * y[i] + 4 * y[i + 1] - y[i + 2]) / (z[i + 2] - z[i])
        else:

            def slope(y):
                return (y[i + 1] - y[i - 1]) / (z[i + 1] - z[i - 1])

        rows.append(
            f"    ({x!r}, {p[iv]:.10e}, {-1 / slope(lnp):.9g}, {rho[iv]:.10e}, "
            f"{-1 / slope(lnr):.9g}),"
        )
    return rows


def module_text(rows):
    head = [
        '"""U.S. Standard Atmosphere 1976 above 86 km: the table tavmodel.atmosphere.US1976',
        "interpolates.",
        "",
        "Generated by tools/gen_us1976_table.py (see there how); do not edit. Columns: Z [m],",
        "p [Pa], -1/(d ln p/dZ) [m], rho [kg/m^3], -1/(d ln rho/dZ) [m], before the 86 km",
        "continuity scaling that tavmodel.atmosphere applies. A breakpoint of the model appears",
        "twice, with its left and right slopes: the slope of ln p jumps by 3 % at 100 km, where N2",
        "changes from M0 to M(N2), and density jumps by 1e-6 at 110 km with temperature.",
        '"""',
        "TABLE_ABOVE_86KM = (",
    ]
    return "\n".join(head + rows + [")", ""])


if __name__ == "__main__":
    OUTPUT.write_text(module_text(table_rows()))
    print(f"wrote {OUTPUT}")
