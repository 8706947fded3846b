"""TAV.fmu's interface: one table of variables, read by the FMI 2.0 and 3.0 bindings, the
modelDescription extension, the native FMU's generator and the generated documentation.

The names are a contract (parameter files, SSP packages and users' scripts use them): change a
name only with a deprecation, never silently. The start values, min and max of the inputs and
parameters are tavmodel.parameters' defaults and ranges, the codes tavmodel.codes'
(tests/fmu/test_fmu_facts.py compares the modelDescription of every build with them). Standard
library only: this file is bundled into the FMU.
"""

from tavfmi.table import ND, Var
from tavmodel import parameters
from tavmodel.codes import (
    ATMOSPHERE_NAMES,
    DYNAMICS_NAMES,
    EVENTS,
    GRAVITY_NAMES,
    PLANETS,
    ROTATION_NAMES,
)

DESCRIPTION = (
    "Trans-atmospheric vehicle flight dynamics in the non-dimensional form "
    "(upsilon-number, mu-ratio) of the seed paper"
)

MODES = "planet 0 = non-dimensional (time tau); 1 Earth, 2 Mars, 3 Venus, 4 Titan (time in s)"


def _parameter(name, type_, causality, variability, unit, description):
    """A row for an input or parameter of tavmodel.parameters: its default and declared range."""
    p = parameters.PARAMETERS[name]
    return Var(name, type_, causality, variability, p.default, unit, description, *p.declared)


VARIABLES = [
    # -- inputs ------------------------------------------------------------------------------
    _parameter(
        "eta",
        "Real",
        "input",
        "continuous",
        ND,
        "thrust-to-weight ratio F/(m g), held over each communication step",
    ),
    _parameter(
        "Lambda",
        "Real",
        "input",
        "continuous",
        ND,
        "lift-to-drag ratio L/D (>= 1e-6), held over each communication step",
    ),
    # -- parameters --------------------------------------------------------------------------
    _parameter(
        "dynamics",
        "Integer",
        "parameter",
        "fixed",
        None,
        "1 = equilibrium, theta neglected beside 1/Lambda (VI.1, VII.1); 2 = equilibrium "
        "with theta from V.11 fed back into V.6; 3 = point mass (IV.4, IV.5 with "
        "centrifugal relief, IV.9 with the sign fix); 4 = point mass over a spherical "
        "planet, planet mode only (gravity g0 (R/r)^2, centrifugal V^2/r, ground range "
        "along the surface, with the parameters rotation and atmosphere); 5 = point mass "
        "over a rotating spherical planet in three dimensions, planet mode only (the input "
        "sigma, the parameters latitude_0, longitude_0, heading_0 and gravity)",
    ),
    _parameter(
        "upsilon_0",
        "Real",
        "parameter",
        "fixed",
        ND,
        "initial upsilon-number V/V_H (planet = 0; planet mode uses V_0); 0 < upsilon_0 "
        "< upsilon_o",
    ),
    _parameter(
        "theta_0",
        "Real",
        "parameter",
        "fixed",
        "rad",
        "initial flight-path angle (dynamics 3, 4 and 5; in 1 and 2 theta is V.11)",
    ),
    _parameter(
        "mu_0",
        "Real",
        "parameter",
        "fixed",
        ND,
        "initial mu-ratio (dynamics 3, planet = 0; planet mode uses h_0; in 1 and 2 mu is V.7)",
    ),
    _parameter(
        "upsilon_o",
        "Real",
        "parameter",
        "fixed",
        ND,
        "orbital upsilon-number sqrt(R/(2H)) (planet = 0; planet mode takes it from the planet)",
    ),
    _parameter(
        "i_sp",
        "Real",
        "parameter",
        "fixed",
        ND,
        "non-dimensional specific impulse I_sp/t_H (planet = 0; planet mode uses I_sp)",
    ),
    _parameter(
        "g_ratio",
        "Real",
        "parameter",
        "fixed",
        ND,
        "g/g0, gravity over standard gravity (planet = 0; planet mode takes the planet's)",
    ),
    _parameter(
        "rtol", "Real", "parameter", "fixed", ND, "relative tolerance of the DOP853 integrator"
    ),
    _parameter(
        "upsilon_rest",
        "Real",
        "parameter",
        "fixed",
        ND,
        "a glide counts as at rest when upsilon falls to this (planet = 0; planet mode "
        "uses V_rest)",
    ),
    _parameter(
        "gamma",
        "Real",
        "parameter",
        "fixed",
        ND,
        "ratio of specific heats for Mach (planet = 0; planet mode takes the planet's)",
    ),
    _parameter("planet", "Integer", "parameter", "fixed", None, MODES),
    _parameter(
        "ballistic_coefficient",
        "Real",
        "parameter",
        "fixed",
        "kg/m2",
        "ballistic coefficient m0/(C_D S) at the initial mass (planet mode)",
    ),
    _parameter("V_0", "Real", "parameter", "fixed", "m/s", "initial airspeed (planet mode)"),
    _parameter(
        "h_0",
        "Real",
        "parameter",
        "fixed",
        "m",
        "initial altitude (planet mode, dynamics 3, 4 and 5; in 1 and 2 h follows from V.7)",
    ),
    _parameter("I_sp", "Real", "parameter", "fixed", "s", "specific impulse (planet mode)"),
    _parameter(
        "V_rest",
        "Real",
        "parameter",
        "fixed",
        "m/s",
        "a glide counts as at rest when V falls to this (planet mode)",
    ),
    # -- calculated parameters ---------------------------------------------------------------
    Var(
        "V_H",
        "Real",
        "calculatedParameter",
        "fixed",
        None,
        "m/s",
        "atmospheric scale speed sqrt(2 g H) (planet mode; 0 when planet = 0)",
        None,
        None,
    ),
    Var(
        "t_H",
        "Real",
        "calculatedParameter",
        "fixed",
        None,
        "s",
        "atmospheric scale time sqrt(2 H/g) (planet mode; 0 when planet = 0)",
        None,
        None,
    ),
    Var(
        "H",
        "Real",
        "calculatedParameter",
        "fixed",
        None,
        "m",
        "scale height R_s T/g (planet mode; 0 when planet = 0)",
        None,
        None,
    ),
    # -- outputs -----------------------------------------------------------------------------
    Var("upsilon", "Real", "output", "continuous", None, ND, "upsilon-number V/V_H", None, None),
    Var(
        "theta",
        "Real",
        "output",
        "continuous",
        None,
        "rad",
        "flight-path angle (V.11 in dynamics 1 and 2)",
        None,
        None,
    ),
    Var(
        "mu",
        "Real",
        "output",
        "continuous",
        None,
        ND,
        "mu-ratio (p/g)/(m/(C_D S)), a pressure altitude (V.7 in dynamics 1 and 2)",
        None,
        None,
    ),
    Var(
        "Delta",
        "Real",
        "output",
        "continuous",
        None,
        ND,
        "non-dimensional distance D/(2H)",
        None,
        None,
    ),
    Var("mass_ratio", "Real", "output", "continuous", None, ND, "m/m0", None, None),
    Var(
        "load_factor",
        "Real",
        "output",
        "continuous",
        None,
        ND,
        "aerodynamic load factor sqrt(L^2+D^2)/(m g) = mu upsilon^2 sqrt(1+Lambda^2)",
        None,
        None,
    ),
    Var("tau", "Real", "output", "continuous", None, ND, "non-dimensional time t/t_H", None, None),
    Var("V", "Real", "output", "continuous", None, "m/s", "airspeed (planet mode)", None, None),
    Var(
        "h",
        "Real",
        "output",
        "continuous",
        None,
        "m",
        "altitude in the planet's isothermal atmosphere (planet mode; dynamics 4 and 5: geometric "
        "altitude above the mean radius)",
        None,
        None,
    ),
    Var(
        "D",
        "Real",
        "output",
        "continuous",
        None,
        "m",
        "distance flown (planet mode; dynamics 4: ground range along the surface; 5: downrange "
        "along the initial great circle)",
        None,
        None,
    ),
    Var(
        "q",
        "Real",
        "output",
        "continuous",
        None,
        "Pa",
        "dynamic pressure p upsilon^2 (planet mode)",
        None,
        None,
    ),
    Var(
        "Mach",
        "Real",
        "output",
        "continuous",
        None,
        ND,
        "Mach number upsilon sqrt(2/gamma)",
        None,
        None,
    ),
    Var(
        "event",
        "Integer",
        "output",
        "discrete",
        None,
        None,
        "why the flight stopped: 0 flying, 1 orbit, 2 rest, 3 ground, 4 vertical (dynamics "
        "5: theta within 1e-3 rad of +-pi/2, where the heading is undefined), 5 off_track "
        "(dynamics 5: 89.4 degrees off the initial great circle)",
        None,
        None,
    ),
    Var(
        "event_time",
        "Real",
        "output",
        "discrete",
        None,
        None,
        "exact time of the stop, in the FMU's time unit (tau, or s in planet mode); -1 while "
        "flying",
        None,
        None,
    ),
    # -- the parameters of dynamics 4, after every other variable: no value reference moves --
    _parameter(
        "rotation",
        "Integer",
        "parameter",
        "fixed",
        None,
        "dynamics 4 and 5 in planet mode only (dynamics 1-3 take only 0): 0 = non-rotating "
        "planet; 1 = rotating planet (its sidereal rate), at dynamics 4 the flight due east "
        "along the equator, at 5 the heading sets the direction; 2 = rotating planet, the "
        "flight due west along the equator (dynamics 4 only)",
    ),
    _parameter(
        "atmosphere",
        "Integer",
        "parameter",
        "fixed",
        None,
        "dynamics 4 and 5 in planet mode only (dynamics 1-3 take only 0): 0 = the planet's "
        "isothermal atmosphere, as in dynamics 1-3; 1 = its standard atmosphere (US 1976 "
        "for Earth, reference atmospheres for Mars, Venus and Titan)",
    ),
    # -- appended after the level-4 parameters: no value reference moves ---------------------
    _parameter(
        "density_scale",
        "Real",
        "parameter",
        "fixed",
        ND,
        "planet mode, every dynamics (planet = 0 takes only 1): the atmosphere's density and "
        "pressure over the nominal ones at every altitude, for dispersions; drag and lift are "
        "density_scale times the nominal ones at the same geometric altitude h",
    ),
    # -- dynamics 5, appended: no value reference moves ---------------------------------------
    _parameter(
        "sigma",
        "Real",
        "input",
        "continuous",
        "rad",
        "bank angle, held over each communication step (dynamics 5; the other levels take "
        "only 0): 0 = lift up in the vertical plane, > 0 = lift turned to the right of the "
        "velocity (a vehicle flying north turns east)",
    ),
    _parameter(
        "latitude_0",
        "Real",
        "parameter",
        "fixed",
        "rad",
        "dynamics 5 (the other levels take only 0): the start's geocentric latitude",
    ),
    _parameter(
        "longitude_0",
        "Real",
        "parameter",
        "fixed",
        "rad",
        "dynamics 5 (the other levels take only 0): the start's longitude, east positive",
    ),
    _parameter(
        "heading_0",
        "Real",
        "parameter",
        "fixed",
        "rad",
        "dynamics 5 (the other levels take only pi/2): the start's heading, the azimuth of "
        "the planet-relative velocity clockwise from north (pi/2 = due east)",
    ),
    _parameter(
        "gravity",
        "Integer",
        "parameter",
        "fixed",
        None,
        "dynamics 5 (the other levels take only 0): 0 = inverse-square gravity; 1 = with "
        "the planet's J2 (oblateness)",
    ),
    Var(
        "latitude",
        "Real",
        "output",
        "continuous",
        None,
        "rad",
        "geocentric latitude (dynamics 5; 0 at the other levels)",
        None,
        None,
    ),
    Var(
        "longitude",
        "Real",
        "output",
        "continuous",
        None,
        "rad",
        "longitude, east positive, in (-pi, pi] (dynamics 5; 0 at the other levels)",
        None,
        None,
    ),
    Var(
        "heading",
        "Real",
        "output",
        "continuous",
        None,
        "rad",
        "heading, the azimuth of the planet-relative velocity clockwise from north, in "
        "[0, 2 pi) (dynamics 5; 0 at the other levels)",
        None,
        None,
    ),
    Var(
        "crossrange",
        "Real",
        "output",
        "continuous",
        None,
        "m",
        "distance from the initial great circle along the surface, positive to the right "
        "(dynamics 5, where D is the downrange along that circle; 0 at the other levels)",
        None,
        None,
    ),
]

UNITS = {  # unit name -> SI base unit exponents, for UnitDefinitions
    ND: {},
    "rad": {"rad": 1},
    "m": {"m": 1},
    "s": {"s": 1},
    "m/s": {"m": 1, "s": -1},
    "Pa": {"kg": 1, "m": -1, "s": -2},
    "kg/m2": {"kg": 1, "m": -2},
}

# A glide inside the model's validity: with the start values above (dynamics 1, upsilon_0 = 10,
# Lambda = 2, eta = 0) upsilon falls to 3.5 and |theta| stays below 0.04 rad by tau = 15 (later
# the glide leaves it: upsilon < 3, and |theta| passes 0.2 rad near tau = 19.6).
DEFAULT_EXPERIMENT = {"startTime": 0.0, "stopTime": 15.0, "stepSize": 0.1}

#: the FMI 3.0 enumerations of the coded Integers: variable name -> (type name, [(item name,
#: value, description)]); the items' descriptions of `dynamics`, `rotation` and `atmosphere`
#: are their table descriptions
ENUMERATIONS = {}  # filled below, from the table


def _coded_items(text):
    """{code: description} from a table description written as 'N = text; M = text' (what
    precedes the first code is not an item's)."""
    items = {}
    for part in text.split(";"):
        code, sep, rest = part.strip().partition(" = ")
        code = code.rpartition(" ")[2]
        if sep and code.isdigit():
            items[int(code)] = rest.strip()
    return items


def _coded(name, names):
    items = _coded_items(next(v.description for v in VARIABLES if v.name == name))
    return [(item, code, items.get(code, "")) for code, item in names.items()]


def _enumerations():
    planet = [
        (
            "nondimensional",
            0,
            "non-dimensional mode: time tau, the non-dimensional parameters apply",
        )
    ]
    planet += [
        (name, code, f"{name} (time in s, dimensional parameters)")
        for code, name in sorted(PLANETS.items())
    ]
    event = [
        (name, code, "flying" if code == 0 else f"the flight stopped: {name}")
        for code, name in sorted(EVENTS.items())
    ]
    return {
        "dynamics": ("DynamicsType", _coded("dynamics", DYNAMICS_NAMES)),
        "planet": ("PlanetType", planet),
        "event": ("EventType", event),
        "rotation": ("RotationType", _coded("rotation", ROTATION_NAMES)),
        "atmosphere": ("AtmosphereType", _coded("atmosphere", ATMOSPHERE_NAMES)),
        "gravity": ("GravityType", _coded("gravity", GRAVITY_NAMES)),
    }


ENUMERATIONS.update(_enumerations())

#: the description of the log category of the model-validity note (theta beyond 0.2 rad in the
#: equilibrium dynamics): logged with status Warning, it changes no function's return status
WARNING_CATEGORY = (
    "Notes on the model's validity, logged with status Warning (theta beyond "
    "0.2 rad in the equilibrium dynamics); they do not change the status any "
    "function returns"
)

#: the outputs an input moves at once, without a step (direct feedthrough: ModelStructure's
#: dependencies, so that importers see no algebraic loop where there is none). At dynamics 1 and
#: 2 the flight is an equilibrium: theta holds eta and Lambda (V.11), mu holds Lambda (V.7), and
#: through mu the altitude h and the dynamic pressure q; the load factor is the lift over the
#: weight (Lambda times the drag) at every level; and a lower Lambda can put an equilibrium glide
#: below the ground, which stops it at the input change (event, event_time). Every other output
#: is a function of the state alone. tests/fmu/test_dependencies.py perturbs each input on flights
#: of every level and holds this map to what moves.
FEEDTHROUGH = {
    "theta": ("eta", "Lambda"),
    "mu": ("Lambda",),
    "load_factor": ("Lambda",),
    "h": ("Lambda",),
    "q": ("Lambda",),
    "event": ("Lambda",),
    "event_time": ("Lambda",),
}
