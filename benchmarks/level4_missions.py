"""What the paper's assumptions cost a mission, measured with the library (issue 14): the same
lifting glide flown by Flight at dynamics 3 and at dynamics 4 with each rotation (none, due
east, due west) and atmosphere (isothermal, standard), in planet mode.

Missions (m/(C_D S) = 300 kg/m^2, theta_0 = 0, no thrust; the flight ends at 1 km/s, or at rest
or the ground if those come first):
  Earth  6 km/s at 80 km, L/D 0.5 and 1.0 (the issue's glide);
  Mars   3.4 km/s at 50 km, L/D 0.5 and 1.0 (due east this start is above the circular speed:
         refused, as upsilon_0 >= upsilon_o is at levels 1-3), and 3.2 km/s at 50 km, which flies
         east too.
Per flight: the time to the end, the range (level 3: the distance flown, IV's v cos theta;
level 4: along the surface), the peak drag deceleration mu v^2 (surface g) and dynamic pressure
rho V^2/2 = mu v^2 g m/(C_D S) (both sampled every 0.01 tau: 0.4 s on Earth, 0.8 s on Mars) and
the altitude at the end (level 3: from mu over the isothermal atmosphere, V.7's pressure
altitude; level 4: zeta H); differences against level 4 on the isothermal atmosphere without
rotation. Prints Markdown tables (docs/fidelity.md quotes them).

    .venv/bin/python benchmarks/level4_missions.py
"""

import math

from tavmodel import planets
from tavmodel import spherical as sp
from tavmodel.flight import Flight

BETA = 300.0
V_END = 1000.0
H_COMM = 0.01  # tau between the samples of the peaks
MISSIONS = [  # name, planet, V0 m/s, h0 m, L/D
    ("Earth, 6 km/s at 80 km, L/D 0.5", planets.EARTH, 6000.0, 80e3, 0.5),
    ("Earth, 6 km/s at 80 km, L/D 1.0", planets.EARTH, 6000.0, 80e3, 1.0),
    ("Mars, 3.4 km/s at 50 km, L/D 0.5", planets.MARS, 3400.0, 50e3, 0.5),
    ("Mars, 3.4 km/s at 50 km, L/D 1.0", planets.MARS, 3400.0, 50e3, 1.0),
    ("Mars, 3.2 km/s at 50 km, L/D 0.5", planets.MARS, 3200.0, 50e3, 0.5),
]
SETTINGS = [  # label, None for dynamics 3 or (rotation, atmosphere)
    ("level 3", None),
    ("level 4", (0, 0)),
    ("4, east", (1, 0)),
    ("4, west", (2, 0)),
    ("4, standard atm.", (0, 1)),
    ("4, standard, east", (1, 1)),
    ("4, standard, west", (2, 1)),
]
REFERENCE = "level 4"


def fly(planet, V0, h0, Lam, setting):
    """{stop, t s, range km, decel g, q kPa, h km} of one flight, or the refusal's text."""
    mu_ground = planet.p0 / (planet.g * BETA)
    kw = dict(
        upsilon_0=V0 / planet.V_H,
        upsilon_o=planet.upsilon_o,
        i_sp=300.0 / planet.t_H,
        g_ratio=planet.g_ratio,
        Lambda=Lam,
        upsilon_rest=V_END / planet.V_H,
    )
    try:
        if setting is None:
            f = Flight(3, mu_0=mu_ground * math.exp(-h0 / planet.H), mu_ground=mu_ground, **kw)
        else:
            f = Flight(
                4, zeta_0=h0 / planet.H, sphere=sp.Sphere.of_planet(planet, BETA, *setting), **kw
            )
    except ValueError as e:
        return str(e)
    decel = q = 0.0
    k = 0
    while True:
        a = f.mu * f.upsilon**2
        decel = max(decel, a)
        q = max(q, a * planet.g * BETA * f.mass_ratio)
        if f.reason is not None:
            break
        k += 1
        f.advance(k * H_COMM)
    if setting is None:  # the pressure altitude of mu over the isothermal atmosphere
        h = planet.H * (math.log(mu_ground) - math.log(f.mu) - math.log(f.mass_ratio))
    else:
        h = f.zeta * planet.H
    return {
        "stop": f.reason,
        "t": f.tau * planet.t_H,
        "range": 2.0 * planet.H * f.Delta / 1e3,
        "decel": decel,
        "q": q / 1e3,
        "h": h / 1e3,
    }


def main():
    keys = ("t", "range", "decel", "q", "h")
    for name, planet, V0, h0, Lam in MISSIONS:
        rows = {label: fly(planet, V0, h0, Lam, s) for label, s in SETTINGS}
        ref = rows[REFERENCE]
        print(f"\n{name} (m/(C_D S) = {BETA:g} kg/m^2), to {V_END / 1e3:g} km/s:\n")
        print("| flown | stop | time s | range km | peak decel. g | peak q kPa | end altitude km |")
        print("|---|---|---:|---:|---:|---:|---:|")
        for label, r in rows.items():
            if isinstance(r, str):
                print(
                    f"| {label} | refused: the start is above the circular speed "
                    f"(upsilon_0 in {r.split(' is outside the valid range ')[1]}) | | | | | |"
                )
                continue
            cells = []
            for key in keys:
                text = f"{r[key]:.4g}" if key != "t" else f"{r[key]:.1f}"
                if label != REFERENCE:
                    d = r[key] - ref[key] if key == "h" else 100.0 * (r[key] / ref[key] - 1.0)
                    text += f" ({d:+.2f} km)" if key == "h" else f" ({d:+.1f} %)"
                cells.append(text)
            print(f"| {label} | {r['stop']} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
