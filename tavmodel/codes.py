"""The integer codes of a flight, defined once: the dynamics, the planet presets and the stops.

They are the values of the FMU's Integer variables `dynamics`, `planet` and `event` (FMI 3.0
makes each an enumeration with the short names below), of `tav` mission files and of the native
FMU's C constants; all of them import the codes from here.

Standard library only: this module runs inside the FMU.
"""

#: Equilibrium flight with theta neglected beside 1/Lambda: dv/dtau from VI.1 (VII.1 for eta = 0).
EQUILIBRIUM_SIMPLE = 1
#: Equilibrium flight with theta from V.11 fed back into V.6.
EQUILIBRIUM = 2
#: Point mass: IV.4, IV.5 with centrifugal relief, IV.9 with the sign fix.
POINT_MASS = 3
#: Point mass over a spherical, optionally rotating planet (tavmodel.spherical), planet mode
#: only in the FMUs.
SPHERICAL = 4
#: Point mass over a rotating spherical planet in three dimensions, with bank-angle control and
#: J2 (tavmodel.spherical3d), planet mode only in the FMUs.
SPHERICAL_3D = 5
#: The dynamics codes of the paper's model, in order (the FMUs fly these at planet = 0).
DYNAMICS = (EQUILIBRIUM_SIMPLE, EQUILIBRIUM, POINT_MASS)
#: The dynamics codes Flight, PlanetFlight and the FMUs (Python and native) fly.
LEVELS = DYNAMICS + (SPHERICAL, SPHERICAL_3D)
#: Short names of the dynamics (identifiers: the FMI 3.0 enumeration's item names).
DYNAMICS_NAMES = {
    EQUILIBRIUM_SIMPLE: "equilibrium",
    EQUILIBRIUM: "equilibrium_theta",
    POINT_MASS: "point_mass",
    SPHERICAL: "spherical",
    SPHERICAL_3D: "spherical_3d",
}

#: The `planet` code of the non-dimensional mode (time in tau, no planet).
NONDIMENSIONAL = 0
#: The codes of the planet presets (tavmodel.planets builds its BY_INDEX from them).
PLANETS = {1: "Earth", 2: "Mars", 3: "Venus", 4: "Titan"}
#: Every valid `planet` code: the non-dimensional mode, then the presets.
PLANET_MODES = (NONDIMENSIONAL, *PLANETS)

#: Why a flight stopped (the FMU's `event` output; "none" while flying); 'vertical' and
#: 'off_track' are dynamics 5's stops at its coordinates' singular points (tavmodel.spherical3d).
EVENTS = {0: "none", 1: "orbit", 2: "rest", 3: "ground", 4: "vertical", 5: "off_track"}
#: Short names of the `rotation` codes (dynamics 4; tavmodel.spherical.ROTATIONS: the sign of
#: the planet's rate along the flight): the FMI 3.0 enumeration's item names.
ROTATION_NAMES = {0: "none", 1: "east", 2: "west"}
#: Short names of the `atmosphere` codes (dynamics 4): the FMI 3.0 enumeration's item names.
ATMOSPHERE_NAMES = {0: "isothermal", 1: "standard"}

#: Short names of the `gravity` codes (dynamics 5): the FMI 3.0 enumeration's item names.
GRAVITY_NAMES = {0: "inverse_square", 1: "j2"}

#: The code of each stop reason, the inverse of EVENTS.
EVENT_CODES = {name: code for code, name in EVENTS.items()}

__all__ = [
    "ATMOSPHERE_NAMES",
    "DYNAMICS",
    "DYNAMICS_NAMES",
    "EQUILIBRIUM",
    "EQUILIBRIUM_SIMPLE",
    "EVENTS",
    "EVENT_CODES",
    "GRAVITY_NAMES",
    "LEVELS",
    "NONDIMENSIONAL",
    "PLANETS",
    "PLANET_MODES",
    "POINT_MASS",
    "ROTATION_NAMES",
    "SPHERICAL",
    "SPHERICAL_3D",
]
