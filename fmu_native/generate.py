"""Generate the native TAV.fmu's C headers and XML from the Python sources of the model.

Nothing here is typed a second time; each output is read from where the Python runtime has it:

  tav_equations.h  tavmodel/equations.py, tavmodel/scales.py, the isothermal atmosphere and
                   the level-4 functions of tavmodel/spherical.py (SPHERICAL_FUNCTIONS),
                   translated function by function (fmu_native/translate.py)
  tav_constants.h  the DOP853 step-size constants (tavmodel.integrator), the valid ranges of
                   tavmodel.parameters, the limits of tavmodel.flight, tavmodel.spherical and
                   tavmodel.planet_flight (with its level-4 refusals), the exponent cap of
                   tavmodel.equations, the codes of tavmodel.codes, the planets
                   (tavmodel.planets, their isothermal atmospheres, scales and rotation
                   rates, as exact doubles)
  tav_levels.h     the check of dynamics, rotation and atmosphere (fmu_src/tav_logic.py's:
                   dynamics 4 needs a planet; tavmodel.planet_flight's check_level_settings)
  tav_variables.h  the variable table of fmu_src/interface.py (names, value references, types,
                   causalities, start values), plus the Model Exchange variables of this FMU
  modelDescription.xml (FMI 2.0 or 3.0) and, for FMI 3.0, sources/buildDescription.xml

The DOP853 stages, error norm and dense output (src/tav_dop853_kernels.h) are generated with
the Python runtime's (tavmodel/_dop853_kernels.py) by tools/gen_dop853_kernels.py from
tavmodel._dop853_tableau, at development time: one description, spelled in both languages.

What it imports (it runs in `tav build --native`, so only what the package depends on): the
standard library; the project's tavmodel, fmu_src/interface.py (the FMI 3.0 enumeration items
too) and tavfmi.metadata (the metadata), read for the facts above; and fmpy, only for the
official FMI 2.0 and 3.0 headers it ships (fmpy/c-code), copied into sources/. None of it goes
into the FMU, whose binaries need only the C library (tavtools.platforms).
"""

import hashlib
import html
import importlib
import re
import shutil
import sys
import uuid
from pathlib import Path
from xml.sax.saxutils import quoteattr

from . import sphere_tables
from .translate import ListResult, Translator, c_string, hexfloat

HERE = Path(__file__).resolve().parent
SRC = HERE / "src"
FMU_SRC = HERE.parent / "fmu_src"
MODEL_IDENTIFIER = "TAV"

#: Hand-written C sources of the FMU (in sources/, compiled in this order), per FMI version.
COMMON_SOURCES = [
    "tav_checks.c",
    "tav_dop853.c",
    "tav_flight.c",
    "tav_logic.c",
    "tav_me.c",
    "tav_state.c",
    "tav_layer.c",
]
FMI_SOURCES = {2: "fmi2Functions.c", 3: "fmi3Functions.c"}
#: tav_dop853_kernels.h is generated too, at development time, with tavmodel/_dop853_kernels.py
#: (tools/gen_dop853_kernels.py; tests/test_dop853_kernels.py checks both are up to date)
HEADERS = [
    "tav_checks.h",
    "tav_dop853.h",
    "tav_dop853_kernels.h",
    "tav_flight.h",
    "tav_logic.h",
    "tav_logic_parts.h",
    "tav_layer.h",
    "tav_fp.h",
]
GENERATED = ["tav_equations.h", "tav_constants.h", "tav_levels.h", "tav_variables.h"]
# the level-4 atmospheres: tav_sphere.c and the tables sphere_tables.py writes for it
COMMON_SOURCES.append("tav_sphere.c")
HEADERS.append("tav_sphere.h")
# the level-5 track frame (spherical3d.TrackFrame's twin)
COMMON_SOURCES.append("tav_track.c")
HEADERS.append("tav_track.h")
GENERATED.append("tav_sphere_tables.h")
FMI_HEADERS = {
    2: ["fmi2Functions.h", "fmi2FunctionTypes.h", "fmi2TypesPlatform.h"],
    3: ["fmi3Functions.h", "fmi3FunctionTypes.h", "fmi3PlatformTypes.h"],
}

# Model Exchange: the continuous state is the integrator's state of the point mass (tavmodel.
# flight: y = [upsilon, theta, ln mu, Delta, ln m]); dynamics 4 holds its own five there, with
# the altitude zeta = h/H in the third slot (y = [upsilon, theta, zeta, Delta, ln m]: the names
# stay, importers and parameter files depend on them); the equilibrium dynamics use slots 0, 3,
# 4 and keep theta and ln mu (then algebraic: V.11, V.7) at 0 with derivative 0. mu and m are
# integrated as logarithms because they span decades; every state is then O(1) to O(1e3) (zeta
# up to 2 v_o^2, some 1e3 scale heights: one radius), so a nominal of 1 (absolute tolerance =
# relative tolerance) fits them all.
ME_STATES = [
    ("x_upsilon", "upsilon-number V/V_H (the Model Exchange state)"),
    ("x_theta", "flight-path angle [rad] (dynamics 3 and 4; 0 in the equilibrium dynamics)"),
    (
        "x_ln_mu",
        "ln of the mu-ratio (dynamics 3); the altitude zeta = h/H (dynamics 4); 0 in the "
        "equilibrium dynamics",
    ),
    ("x_Delta", "non-dimensional distance D/(2H) (dynamics 5: the downrange angle lam [rad])"),
    ("x_ln_mass_ratio", "ln(m/m0)"),
    # appended for dynamics 5 (0 at the other levels): no value reference before them moves
    ("x_psi", "heading from the track frame's north [rad] (dynamics 5; 0 at the other levels)"),
    ("x_phi", "crossrange angle, to the left of the initial great circle [rad] (dynamics 5)"),
]
ME_NOMINAL = 1.0
ME_INDICATORS = [
    (
        "z_orbit",
        "event indicator upsilon - upsilon_o (dynamics 4: minus the circular speed at the "
        "flight's radius): orbit where it reaches 0 from below",
    ),
    ("z_rest", "event indicator upsilon - upsilon_rest: rest where it reaches 0 from above"),
    ("z_ground", "event indicator of the ground (planet mode; -1 otherwise): reaches 0 from below"),
    (
        "z_vertical",
        "event indicator |theta| - (pi/2 - 1e-3) (dynamics 5; -1 otherwise): vertical where it "
        "reaches 0 from below",
    ),
    (
        "z_off_track",
        "event indicator |phi| - (pi/2 - 1e-2) (dynamics 5; -1 otherwise): off_track where it "
        "reaches 0 from below",
    ),
]

# The translated functions the C composition (tav_flight.c, tav_logic.c) calls, with the
# parameters it passes: if tavmodel changes a signature, the build stops here, naming it.
EXPECTED = {
    "eq_dv_dtau_IV4": ["v", "theta", "mu", "eta"],
    "eq_dtheta_dtau_IV5": ["v", "theta", "mu", "Lambda", "upsilon_o"],
    "eq_dlnmu_dtau_IV9": ["v", "theta", "eta", "i_sp", "g_ratio"],
    "eq_dlnm_dtau_IV8": ["eta", "i_sp", "g_ratio"],
    "eq_dDelta_dtau": ["v", "theta"],
    "eq_mu_V7": ["v", "Lambda", "upsilon_o"],
    "eq_upsilon_V8": ["mu", "Lambda", "upsilon_o"],
    "eq_dv_dtau_V6": ["v", "theta", "eta", "Lambda", "upsilon_o"],
    "eq_theta_V11": ["v", "eta", "Lambda", "upsilon_o", "i_sp", "g_ratio"],
    "eq_dv_dtau_VI1": ["v", "eta", "Lambda", "upsilon_o"],
    "sph_point_mass_rates": [
        "v",
        "theta",
        "zeta",
        "mu",
        "eta",
        "Lambda",
        "upsilon_o",
        "omega",
        "dlnm",
    ],
    "sph_r_ratio": ["zeta", "upsilon_o"],
    "s3d_point_mass_rates_3d": [
        "v",
        "theta",
        "psi",
        "zeta",
        "lam",
        "phi",
        "mu",
        "eta",
        "lift_up",
        "lift_right",
        "upsilon_o",
        "omega",
        "kx",
        "ky",
        "kz",
        "j2",
        "dlnm",
    ],
    "s3d_upsilon_circular_3d": [
        "zeta",
        "lam",
        "phi",
        "psi",
        "upsilon_o",
        "omega",
        "kx",
        "ky",
        "kz",
    ],
    "sph_upsilon_circular": ["r_R", "upsilon_o", "omega"],
    "sph_omega_number": ["rotation_rate", "t_H", "direction"],
    "sph_mu_scale": ["V_H", "g", "ballistic_coefficient"],
    "sc_upsilon": ["V", "V_H"],
    "sc_mu_ratio": ["p", "g", "ballistic_coefficient"],
    "sc_i_sp": ["I_sp", "t_H"],
    "sc_mach_from_upsilon": ["v", "gamma"],
    "sc_dynamic_pressure": ["p", "v"],
    "sc_load_factor": ["mu", "v", "Lambda"],
    "atm_pressure": ["self_p0", "self_H", "h"],
    "scales_pressure": ["self_planet_g", "self_ballistic_coefficient", "mu", "mass_ratio"],
    "scales_to_dimensional_h": [
        "self_V_H",
        "self_t_H",
        "self_H",
        "self_m0",
        "self_planet_g",
        "self_ballistic_coefficient",
        "self_atmosphere_H",
        "self_atmosphere_p0",
        "upsilon",
        "mu",
        "tau",
        "Delta",
        "mass_ratio",
    ],
}


#: The functions of tavmodel/spherical.py the level-4 C (tav_flight.c, tav_logic.c, and
#: tav_sphere.c for mu_scale) calls, as sph_NAME; the atmosphere (Sphere.mu_at,
#: speed_of_sound) is tav_sphere.c's.
SPHERICAL_FUNCTIONS = (
    "r_ratio",
    "point_mass_rates",
    "omega_number",
    "upsilon_circular",
    "mu_scale",
)


#: The functions of tavmodel/spherical3d.py the level-5 C (tav_flight.c) calls, as s3d_NAME; the
#: track frame (spherical3d.TrackFrame) is tav_track.c's, a hand-kept twin.
SPHERICAL_3D_FUNCTIONS = ("point_mass_rates_3d", "upsilon_circular_3d")


def _fmu_src_module(name):
    """A module of the package fmu_src ("interface")."""
    return importlib.import_module(f"fmu_src.{name}")


# -- tav_equations.h ----------------------------------------------------------------------------


def equations_header():
    from tavmodel import atmosphere, equations, scales, spherical, spherical3d

    tr = Translator({(scales.Scales, "atmosphere"): atmosphere.IsothermalAtmosphere})
    table = {}
    table.update({c: p for c, p in tr.module(equations, "eq_").values()})
    table.update({c: p for c, p in tr.module(scales, "sc_").values()})
    table.update({c: p for c, p in tr.module(spherical, "sph_", SPHERICAL_FUNCTIONS).values()})
    table.update({c: p for c, p in tr.module(spherical3d, "s3d_", SPHERICAL_3D_FUNCTIONS).values()})
    iso = atmosphere.IsothermalAtmosphere
    table["atm_pressure"] = tr.function(iso.pressure, "atm_pressure")
    table["atm_altitude_from_pressure"] = tr.function(
        iso.altitude_from_pressure, "atm_altitude_from_pressure"
    )
    table["scales_pressure"] = tr.function(scales.Scales.pressure, "scales_pressure")
    for c_name, params in tr.function(
        scales.Scales.to_dimensional, "scales_to_dimensional"
    ).values():
        table[c_name] = params
    # for tests/test_native_composition.py: every translated function by name, called on an
    # array of arguments (compiled only with -DTAV_EQUATIONS_TABLE)
    rows, wrappers = [], []
    for c_name, params in table.items():
        if isinstance(params, dict):
            continue
        args = ", ".join(f"a[{i}]" for i in range(len(params)))
        if isinstance(params, ListResult):  # one entry per item: NAME[i]
            for i in range(params.n):
                wrappers.append(
                    f"static double tav_w_{c_name}_{i}(const double* a) {{ double out[{params.n}]; "
                    f"{c_name}({args}, out); return out[{i}]; }}"
                )
                rows.append(
                    f"    {{{c_string(f'{c_name}[{i}]')}, {len(params)}, tav_w_{c_name}_{i}}},"
                )
                if f"{c_name}_divides_by_zero(" in tr.text():  # the whole list's predicate
                    rows.append(
                        f"    {{{c_string(f'{c_name}[{i}]_divides_by_zero')}, {len(params)}, "
                        f"tav_w_{c_name}_divides_by_zero}},"
                    )
            if f"{c_name}_divides_by_zero(" in tr.text():
                wrappers.append(
                    f"static double tav_w_{c_name}_divides_by_zero(const double* a) {{ "
                    f"return {c_name}_divides_by_zero({args}); }}"
                )
            continue
        wrappers.append(
            f"static double tav_w_{c_name}(const double* a) {{ (void)a; return {c_name}({args}); }}"
        )
        rows.append(f"    {{{c_string(c_name)}, {len(params)}, tav_w_{c_name}}},")
        if f"{c_name}_divides_by_zero(" in tr.text():
            wrappers.append(
                f"static double tav_w_{c_name}_divides_by_zero(const double* a) {{ "
                f"(void)a; return {c_name}_divides_by_zero({args}); }}"
            )
            rows.append(
                f"    {{{c_string(c_name + '_divides_by_zero')}, {len(params)}, "
                f"tav_w_{c_name}_divides_by_zero}},"
            )
    table_text = (
        "\n#ifdef TAV_EQUATIONS_TABLE\n"
        + "\n".join(wrappers)
        + "\nstatic const struct {\n    const char* name;\n    int nargs;\n"
        "    double (*f)(const double*);\n} TAV_EQUATIONS[] = {\n"
        + "\n".join(rows)
        + "\n};\n#endif\n"
    )
    for c_name, params in EXPECTED.items():
        if table.get(c_name) != params:
            raise RuntimeError(
                f"{c_name} now takes ({', '.join(table.get(c_name) or ['?'])}); the native FMU's C "
                f"calls it with ({', '.join(params)}): update fmu_native/src and EXPECTED"
            )
    return (
        "/* Generated by fmu_native/generate.py from tavmodel/equations.py, tavmodel/"
        "scales.py and\n * tavmodel/atmosphere.py (IsothermalAtmosphere): do not edit. */\n"
        '#ifndef TAV_EQUATIONS_H\n#define TAV_EQUATIONS_H\n\n#include "tav_fp.h"\n'
        '#include <math.h>\n#include <stddef.h>\n\n#include "tav_checks.h"\n\n'
        + tr.text()
        + table_text
        + "\n#endif\n"
    )


# -- tav_levels.h -------------------------------------------------------------------------------


def levels_header():
    """tav_check_levels: fmu_src/tav_logic.py's checks of dynamics, rotation and atmosphere
    (TavLogic._new_flight: dynamics 4 needs a planet, then tavmodel.planet_flight's
    check_level_settings) on the FMU's parameters (only tav_logic.c includes it)."""
    from tavmodel import codes, planet_flight
    from tavmodel import parameters as P

    def choices(p):
        return "{" + ", ".join(str(c) for c in sorted(p.choices)) + "}"

    level4_only = c_string(
        planet_flight.LEVEL4_ONLY.format(name="%s", value="%ld", dynamics="%ld", default="%ld")
    )
    needs_planet = c_string(
        planet_flight.LEVEL4_NEEDS_PLANET.format(value="%ld", choices=list(codes.DYNAMICS))
    )
    level5_rotation = c_string(planet_flight.LEVEL5_ROTATION.format(value="%ld"))
    level5_only = c_string(
        planet_flight.LEVEL5_ONLY.format(name="%s", value="%s", dynamics="%ld", default="%s")
    )
    # check_level5_settings, one block per setting in its order
    level5 = []
    for name, p in P.LEVEL5_PARAMETERS.items():
        if p.choices is not None:
            table = f"TAV_{name.upper()}_CHOICES"
            level5.append(
                f"""    if (!tav_check_one_of(err, size, "{name}", (long){name}, {table},
                          sizeof {table} / sizeof {table}[0])) {{
        return 0;
    }}
    if (dynamics != {codes.SPHERICAL_3D} && {name} != {p.default}) {{
        snprintf(v, sizeof v, "%ld", (long){name});
        snprintf(err, size, {level5_only}, "{name}", v, dynamics, dynamics, "{p.default!r}");
        return 0;
    }}"""
            )
        else:
            level5.append(
                f"""    if (!tav_check_interval(err, size, "{name}", {name}, TAV_RANGE_{name})) {{
        return 0;
    }}
    if (dynamics != {codes.SPHERICAL_3D} && {name} != {hexfloat(p.default)}) {{
        tav_repr(v, sizeof v, {name});
        snprintf(err, size, {level5_only}, "{name}", v, dynamics, dynamics, "{p.default!r}");
        return 0;
    }}"""
            )
    level5_args = ", ".join(
        f"{'long' if p.choices is not None else 'double'} {name}"
        for name, p in P.LEVEL5_PARAMETERS.items()
    )
    level5_choices = "\n".join(
        f"static const long TAV_{name.upper()}_CHOICES[] = {choices(p)};"
        for name, p in P.LEVEL5_PARAMETERS.items()
        if p.choices is not None
    )
    level5_body = "\n".join(level5)
    return f"""/* Generated by fmu_native/generate.py: do not edit. */
#ifndef TAV_LEVELS_H
#define TAV_LEVELS_H

#include <stdio.h>

#include "tav_checks.h"
#include "tav_constants.h"

static const long TAV_ROTATION_CHOICES[] = {choices(P.rotation)};
static const long TAV_ATMOSPHERE_CHOICES[] = {choices(P.atmosphere)};
{level5_choices}

/* 1, or 0 with why in err: a code out of its choices, dynamics {codes.SPHERICAL} at planet =
 * {codes.NONDIMENSIONAL}, a rotation or atmosphere other than 0 at dynamics 1-3 */
static int tav_check_levels(char* err, size_t size, long planet, long dynamics, long rotation,
                            long atmosphere)
{{
    if (!tav_check_one_of(err, size, "dynamics", dynamics, TAV_DYNAMICS_CHOICES,
                          sizeof TAV_DYNAMICS_CHOICES / sizeof TAV_DYNAMICS_CHOICES[0])) {{
        return 0;
    }}
    if (planet == {codes.NONDIMENSIONAL}
        && (dynamics == {codes.SPHERICAL} || dynamics == {codes.SPHERICAL_3D})) {{
        snprintf(err, size, {needs_planet}, dynamics);
        return 0;
    }}
    if (!tav_check_one_of(err, size, "rotation", rotation, TAV_ROTATION_CHOICES,
                          sizeof TAV_ROTATION_CHOICES / sizeof TAV_ROTATION_CHOICES[0])
        || !tav_check_one_of(err, size, "atmosphere", atmosphere, TAV_ATMOSPHERE_CHOICES,
                             sizeof TAV_ATMOSPHERE_CHOICES / sizeof TAV_ATMOSPHERE_CHOICES[0])) {{
        return 0;
    }}
    if (dynamics == {codes.SPHERICAL_3D}) {{
        if (rotation == 2) {{
            snprintf(err, size, {level5_rotation}, rotation);
            return 0;
        }}
        return 1;
    }}
    if (dynamics == {codes.SPHERICAL}) {{
        return 1;
    }}
    if (rotation != {P.rotation.default}) {{
        snprintf(err, size, {level4_only}, "rotation", rotation, dynamics, dynamics,
                 {P.rotation.default}L);
        return 0;
    }}
    if (atmosphere != {P.atmosphere.default}) {{
        snprintf(err, size, {level4_only}, "atmosphere", atmosphere, dynamics, dynamics,
                 {P.atmosphere.default}L);
        return 0;
    }}
    return 1;
}}

/* 1, or 0 with why in err: tavmodel.planet_flight.check_level5_settings (each level-5 setting
 * in its range and, at dynamics 1-4, its default) */
static int tav_check_level5(char* err, size_t size, long dynamics, {level5_args})
{{
    char v[40];
{level5_body}
    return 1;
}}

#endif
"""


# -- tav_constants.h ----------------------------------------------------------------------------


def _range_macro(p):
    """TAV_RANGE_<name>: the low, high, low_open, high_open and unit arguments of
    tav_check_interval for a parameter of tavmodel.parameters."""
    return (
        f"#define TAV_RANGE_{p.name} {hexfloat(p.low)}, {hexfloat(p.high)}, "
        f"{int(p.low_open)}, {int(p.high_open)}, "
        f"{c_string(' ' + p.unit if p.unit else '')} /* {p.name} in {p.range_text()} */"
    )


def constants_header():
    from tavmodel import _dop853_tableau as T
    from tavmodel import (
        codes,
        equations,
        flight,
        integrator,
        planet_flight,
        planets,
        spherical,
        spherical3d,
    )
    from tavmodel import parameters as P

    out = [
        "/* Generated by fmu_native/generate.py: do not edit. The numbers are read from the "
        "Python\n * runtime (tavmodel, fmu_src) and written as exact doubles. */",
        "#ifndef TAV_CONSTANTS_H",
        "#define TAV_CONSTANTS_H",
        "",
        "#include <math.h>",
        "",
    ]

    def define(name, value, why):
        out.append(f"#define {name} {value} /* {why} */")

    out.append("/* --- tavmodel.integrator and tavmodel._dop853_tableau --- */")
    define("TAV_SAFETY", hexfloat(integrator.SAFETY), f"SAFETY = {integrator.SAFETY!r}")
    define("TAV_MIN_FACTOR", hexfloat(integrator.MIN_FACTOR), f"{integrator.MIN_FACTOR!r}")
    define("TAV_MAX_FACTOR", hexfloat(integrator.MAX_FACTOR), f"{integrator.MAX_FACTOR!r}")
    define(
        "TAV_ERROR_EXPONENT", hexfloat(integrator.ERROR_EXPONENT), f"{integrator.ERROR_EXPONENT!r}"
    )
    define(
        "TAV_MAX_STEPS_PER_ADVANCE",
        f"{int(integrator.MAX_STEPS_PER_ADVANCE)}L",
        "the work budget of one advance",
    )
    define("TAV_N_STAGES", T.N_STAGES, "stages of one step (the kernels: tav_dop853_kernels.h)")
    # Python builtins.sum (the RMS of the starting step): Neumaier-compensated from 3.12 on
    define(
        "TAV_PY_SUM_NEUMAIER",
        int(sys.version_info >= (3, 12)),
        f"the generating Python is {sys.version_info.major}.{sys.version_info.minor}",
    )
    out.append("")
    out.append("/* --- tavmodel.parameters: the valid ranges --- */")
    for p in P.PARAMETERS.values():
        if p.choices is None:
            out.append(_range_macro(p))
    define(
        "TAV_DEFAULT_density_scale",
        hexfloat(P.density_scale.default),
        "the only density_scale of the non-dimensional mode",
    )
    define("TAV_ETA_MIN", hexfloat(P.eta.low), f"eta in {P.eta.range_text()}")
    define("TAV_ETA_MAX", hexfloat(P.eta.high), "")
    define("TAV_LAMBDA_MIN", hexfloat(P.Lambda.low), f"Lambda in {P.Lambda.range_text()}")
    define("TAV_LAMBDA_MAX", hexfloat(P.Lambda.high), "")
    define("TAV_UPSILON_REST_MIN", hexfloat(P.upsilon_rest.low), f"{P.upsilon_rest.low!r}")
    define("TAV_I_SP_MIN", hexfloat(P.i_sp.low), f"{P.i_sp.low!r}")
    define("TAV_G_RATIO_MAX", hexfloat(P.g_ratio.high), f"{P.g_ratio.high!r}")
    define("TAV_MU_0_MIN", hexfloat(P.mu_0.low), f"mu_0 in {P.mu_0.range_text()}")
    define("TAV_MU_0_MAX", hexfloat(P.mu_0.high), "")
    out.append("")
    out.append("/* --- tavmodel.flight --- */")
    define("TAV_HALF_PI", hexfloat(flight.HALF_PI), "math.pi / 2")
    define(
        "TAV_LN_MASS_RATIO_MIN",
        hexfloat(flight.LN_MASS_RATIO_MIN),
        f"LN_MASS_RATIO_MIN = {flight.LN_MASS_RATIO_MIN!r} (planet mode)",
    )
    define("TAV_THETA_WARNING", hexfloat(flight.THETA_WARNING), f"{flight.THETA_WARNING!r} rad")
    define("TAV_THETA_WARNING_TEXT", c_string(str(flight.THETA_WARNING)), "as Python prints it")
    define(
        "TAV_MU_REPORTED_MAX",
        hexfloat(flight.MU_REPORTED_MAX),
        "MU_REPORTED_MAX = exp(EXPONENT_CAP): the largest mu an output reports",
    )
    out.append("")
    out.append("/* --- tavmodel.equations and tavmodel.spherical (dynamics 4) --- */")
    define(
        "TAV_EXPONENT_CAP",
        hexfloat(equations.EXPONENT_CAP),
        f"EXPONENT_CAP = {equations.EXPONENT_CAP!r}: the largest exponent handed to exp()",
    )
    define(
        "TAV_ZETA_TRIAL_MIN",
        hexfloat(spherical.ZETA_TRIAL_MIN),
        f"ZETA_TRIAL_MIN = {spherical.ZETA_TRIAL_MIN!r}: a trial stage further down is rejected",
    )
    define(
        "TAV_ZETA_0_MAX_OVER_2VO2",
        hexfloat(spherical.ZETA_0_MAX_OVER_2VO2),
        f"{spherical.ZETA_0_MAX_OVER_2VO2!r}: h_0 at most one radius",
    )
    out.append("/* --- tavmodel.spherical3d (dynamics 5) --- */")
    for name in ("THETA_LIMIT", "PHI_LIMIT", "THETA_TRIAL_MAX", "PHI_TRIAL_MAX", "TWO_PI"):
        value = getattr(spherical3d, name)
        define(f"TAV_{name}", hexfloat(value), f"{name} = {value!r}")
    rotations = sorted(spherical.ROTATIONS)
    if rotations != list(range(len(rotations))):
        raise RuntimeError(f"spherical.ROTATIONS is not 0..n-1: {rotations}")
    out.append(
        "/* spherical.ROTATIONS: the direction (omega_number's) of each `rotation` code */\n"
        "static const double TAV_ROTATIONS[] = {"
        + ", ".join(hexfloat(spherical.ROTATIONS[k]) for k in rotations)
        + "};"
    )
    out.append("")
    out.append("/* --- tavmodel.codes: the dynamics --- */")
    define("TAV_DYNAMICS_SIMPLE", codes.EQUILIBRIUM_SIMPLE, "")
    define("TAV_DYNAMICS_EQUILIBRIUM", codes.EQUILIBRIUM, "")
    define("TAV_DYNAMICS_POINT_MASS", codes.POINT_MASS, "")
    define("TAV_DYNAMICS_SPHERICAL", codes.SPHERICAL, "planet mode only")
    define("TAV_DYNAMICS_SPHERICAL_3D", codes.SPHERICAL_3D, "planet mode only")
    out.append(
        "static const long TAV_DYNAMICS_CHOICES[] = {"
        + ", ".join(str(d) for d in sorted(codes.LEVELS))
        + "};"
    )
    out.append("")
    out.append("/* --- fmu_src/tav_logic.py --- */")
    define(
        "TAV_STOPPED_ALREADY",
        c_string(_fmu_src_module("tav_logic").STOPPED_ALREADY.format(reason="%s")),
        "a step after a stop: the event's name",
    )
    out.append("")
    out.append("/* --- tavmodel.planet_flight --- */")
    define(
        "TAV_LEVEL4_ABOVE_CIRCULAR",
        c_string(
            planet_flight.LEVEL4_ABOVE_CIRCULAR.format(
                V_0="%s", V_max="%.6g", h_0="%s", way="%s", planet="%s"
            )
        ),
        "V_0, the circular speed, h_0, the way, the planet",
    )
    define(
        "TAV_LEVEL5_ABOVE_CIRCULAR",
        c_string(
            planet_flight.LEVEL5_ABOVE_CIRCULAR.format(
                V_0="%s", V_max="%.6g", h_0="%s", latitude_0="%s", heading_0="%s", planet="%s"
            )
        ),
        "V_0, the circular speed, h_0, latitude_0, heading_0, the planet",
    )
    define(
        "TAV_LEVEL5_ONLY",
        c_string(
            planet_flight.LEVEL5_ONLY.format(name="%s", value="%s", dynamics="%ld", default="%s")
        ),
        "the setting's name, its value as repr, the dynamics twice, its default as repr",
    )
    define(
        "TAV_DENSITY_SCALE_NEEDS_PLANET",
        c_string(planet_flight.DENSITY_SCALE_NEEDS_PLANET.format(value="%s", default="%s")),
        "density_scale and its default, as repr",
    )
    out.append(
        "static const char* const TAV_ROTATION_WAYS[] = {"
        + ", ".join(c_string(w) for w in planet_flight.ROTATION_WAYS)
        + "};"
    )
    define(
        "TAV_P_FLOOR",
        hexfloat(planet_flight.P_FLOOR),
        f"P_FLOOR = {planet_flight.P_FLOOR!r} Pa: the lowest pressure whose altitude is reported",
    )
    out.append("")
    out.append("/* --- tavmodel.codes: event codes --- */")
    events = dict(codes.EVENTS)
    out.append(f"#define TAV_N_EVENT_NAMES {len(events)}")
    out.append(
        "static const char* const TAV_EVENT_NAMES[] = {"
        + ", ".join(c_string(events[k]) for k in sorted(events))
        + "};"
    )
    for name in ("orbit", "rest", "ground", "vertical", "off_track"):
        define(f"TAV_EVENT_{name.upper()}", codes.EVENT_CODES[name], f"codes.EVENTS: {name}")
    out.append("")
    out.append("/* --- tavmodel.planets: the FMU's planet = index (0 = non-dimensional) --- */")
    idx = sorted(planets.BY_INDEX)
    if idx != list(range(1, len(idx) + 1)):
        raise RuntimeError(f"planets.BY_INDEX is not 1..n: {idx}")
    out.append(f"#define TAV_N_PLANETS {len(idx)}")
    out.append(
        "typedef struct {\n    const char* name;\n    double g, R, p0, T, R_s, gamma;\n"
        "    double H, V_H, t_H, upsilon_o, g_ratio; /* Planet's properties */\n"
        "    double rotation_rate; /* sidereal, rad/s (< 0 retrograde) */\n"
        "    double J2; /* the gravity field's J2 (dynamics 5, gravity = 1) */\n"
        "    double atm_p0, atm_H; /* its IsothermalAtmosphere */\n} TavPlanet;"
    )
    rows = []
    for i in idx:
        p = planets.BY_INDEX[i]
        atm = p.atmosphere()
        vals = [
            p.g,
            p.R,
            p.p0,
            p.T,
            p.R_s,
            p.gamma,
            p.H,
            p.V_H,
            p.t_H,
            p.upsilon_o,
            p.g_ratio,
            p.rotation_rate,
            p.J2,
            atm.p0,
            atm.H,
        ]
        rows.append("    {" + c_string(p.name) + ", " + ", ".join(hexfloat(v) for v in vals) + "}")
    out.append(
        "static const TavPlanet TAV_PLANETS[TAV_N_PLANETS] = {\n" + ",\n".join(rows) + "\n};"
    )
    out.append(
        "static const long TAV_PLANET_CHOICES[] = {" + ", ".join(str(i) for i in [0] + idx) + "};"
    )
    out.append(
        "static const long TAV_PLANET_INDEX_CHOICES[] = {" + ", ".join(str(i) for i in idx) + "};"
    )
    out += ["", "#endif", ""]
    return "\n".join(out)


# -- the variables --------------------------------------------------------------------------------


class Variable:
    """One variable of the native FMU, as both modelDescriptions and tav_variables.h see it."""

    def __init__(
        self,
        vr,
        name,
        type_,
        causality,
        variability,
        start,
        unit,
        description,
        lo,
        hi,
        initial=None,
        derivative_of=None,
        nominal=None,
        extension=False,
    ):
        self.vr, self.name, self.type, self.causality = vr, name, type_, causality
        self.variability, self.start, self.unit = variability, start, unit
        self.description, self.min, self.max = description, lo, hi
        self.initial, self.derivative_of, self.nominal = initial, derivative_of, nominal
        self.extension = extension


def variables(fmi_version):
    """The interface table (value reference = its index, as in build/TAV.fmu), FMI 3.0's
    independent variable `time` next (as in build/fmi3/TAV.fmu), then the Model Exchange
    variables of this FMU (value references after `time` in both versions)."""
    itf = _fmu_src_module("interface")
    out = []
    for vr, v in enumerate(itf.VARIABLES):
        initial = "calculated" if v.causality in ("output", "calculatedParameter") else None
        out.append(
            Variable(
                vr,
                v.name,
                v.type,
                v.causality,
                v.variability,
                v.start,
                v.unit,
                v.description,
                v.min,
                v.max,
                initial,
            )
        )
    time_vr = len(out)
    if fmi_version == 3:
        out.append(
            Variable(
                time_vr,
                "time",
                "Real",
                "independent",
                "continuous",
                None,
                None,
                "the FMU's time: tau (planet = 0) or s (planet mode)",
                None,
                None,
            )
        )
    vr = time_vr + 1
    states = []
    for name, text in ME_STATES:
        out.append(
            Variable(
                vr,
                name,
                "Real",
                "local",
                "continuous",
                None,
                None,
                text,
                None,
                None,
                "calculated",
                nominal=ME_NOMINAL,
                extension=True,
            )
        )
        states.append(out[-1])
        vr += 1
    for s in states:
        out.append(
            Variable(
                vr,
                f"der({s.name})",
                "Real",
                "local",
                "continuous",
                None,
                None,
                f"time derivative of {s.name} (per unit of the FMU's time)",
                None,
                None,
                "calculated",
                derivative_of=s,
                extension=True,
            )
        )
        vr += 1
    for name, text in ME_INDICATORS:
        out.append(
            Variable(
                vr,
                name,
                "Real",
                "local",
                "continuous",
                None,
                None,
                text,
                None,
                None,
                "calculated",
                extension=True,
            )
        )
        vr += 1
    return out


def variables_header(fmi_version, token):
    itf = _fmu_src_module("interface")
    vs = variables(fmi_version)
    n_vr = max(v.vr for v in vs) + 1
    kinds = {
        "input": "TAV_INPUT",
        "output": "TAV_OUTPUT",
        "parameter": "TAV_PARAMETER",
        "calculatedParameter": "TAV_CALCULATED",
        "local": "TAV_LOCAL",
        "independent": "TAV_INDEPENDENT",
    }
    out = [
        "/* Generated by fmu_native/generate.py from fmu_src/interface.py: do not edit. */",
        "#ifndef TAV_VARIABLES_H",
        "#define TAV_VARIABLES_H",
        "",
        f"#define TAV_FMI_VERSION {fmi_version}",
        f"#define TAV_MODEL_IDENTIFIER {c_string(MODEL_IDENTIFIER)}",
        f"#define TAV_TOKEN {c_string(token)} /* the GUID / instantiation token */",
        f"#define TAV_N_VR {n_vr} /* value references 0 .. TAV_N_VR - 1 */",
        f"#define TAV_N_TABLE {len(itf.VARIABLES)} /* the interface table's variables */",
        f"#define TAV_N_STATES {len(ME_STATES)}",
        f"#define TAV_N_INDICATORS {len(ME_INDICATORS)}",
        f"#define TAV_NOMINAL {hexfloat(ME_NOMINAL)}",
        "",
        "typedef enum { TAV_REAL, TAV_INTEGER } TavType;",
        "typedef enum { TAV_INPUT, TAV_OUTPUT, TAV_PARAMETER, TAV_CALCULATED, TAV_LOCAL, "
        "TAV_INDEPENDENT, TAV_NONE } TavCausality;",
        "typedef struct {\n    const char* name;\n    TavType type;\n    TavCausality "
        "causality;\n    double start; /* inputs and parameters */\n} TavVariable;",
        "",
        "enum {",
    ]
    for v in vs:
        out.append(f"    VR_{re.sub(r'[^A-Za-z0-9_]', '_', v.name)} = {v.vr},")
    out.append("};")
    out.append("")
    out.append("/* by value reference; a hole (no variable) has name NULL */")
    out.append("static const TavVariable TAV_VARIABLES[TAV_N_VR] = {")
    by_vr = {v.vr: v for v in vs}
    for vr in range(n_vr):
        v = by_vr.get(vr)
        if v is None:
            out.append("    {NULL, TAV_REAL, TAV_NONE, 0.0},")
            continue
        start = hexfloat(v.start) if v.start is not None else "0.0"
        out.append(
            f"    {{{c_string(v.name)}, {'TAV_REAL' if v.type == 'Real' else 'TAV_INTEGER'},"
            f" {kinds[v.causality]}, {start}}},"
        )
    out.append("};")
    first_state = next(v.vr for v in vs if v.name == ME_STATES[0][0])
    first_der = next(v.vr for v in vs if v.derivative_of is not None)
    first_ind = next(v.vr for v in vs if v.name == ME_INDICATORS[0][0])
    out += [
        f"#define TAV_VR_FIRST_STATE {first_state}",
        f"#define TAV_VR_FIRST_DERIVATIVE {first_der}",
        f"#define TAV_VR_FIRST_INDICATOR {first_ind}",
    ]
    if fmi_version == 3:
        out.append(f"#define TAV_VR_TIME {next(v.vr for v in vs if v.name == 'time')}")
    out += ["", "#endif", ""]
    return "\n".join(out)


# -- modelDescription.xml -----------------------------------------------------------------------


def _num(x, type_):
    if type_ == "Real":
        return repr(float(x))
    return str(int(x))


def _enumerations():
    return _fmu_src_module("interface").ENUMERATIONS


def model_description(fmi_version, token, sources, generation_date=None):
    """modelDescription.xml; generation_date (ISO 8601) is written only when given, so that
    the bytes of a build do not depend on when it ran (tavtools.reproducible)."""
    from tavfmi import metadata
    from tavfmi.model_description import knowns, knowns3

    itf = _fmu_src_module("interface")
    vs = variables(fmi_version)
    index = {v.vr: i for i, v in enumerate(vs, start=1)}
    desc = itf.DESCRIPTION + "; native C (Co-Simulation and Model Exchange)"
    exp = itf.DEFAULT_EXPERIMENT
    a = quoteattr
    lines = ['<?xml version="1.0" encoding="UTF-8"?>']
    common = (
        f'modelName="TAV" description={a(desc)} author={a(metadata.AUTHOR)} '
        f"version={a(metadata.VERSION)} license={a(metadata.LICENSE)} "
        f'generationTool="tavmodel fmu_native" variableNamingConvention="structured"'
    )
    if generation_date is not None:
        common += f" generationDateAndTime={a(generation_date)}"
    cats = [
        ("logEvents", "Flight events: orbit, rest, ground (the FMU asks to terminate)"),
        ("logStatusWarning", "Messages with status Warning"),
        ("logStatusError", "Messages with status Error (always forwarded)"),
    ]
    ders = [v for v in vs if v.derivative_of is not None]
    if fmi_version == 2:
        lines.append(
            f'<fmiModelDescription fmiVersion="2.0" {common} guid={a(token)} '
            f'numberOfEventIndicators="{len(ME_INDICATORS)}">'
        )
        files = "".join(f"\n      <File name={a(f)}/>" for f in sources)
        caps = (
            'canGetAndSetFMUstate="true" canSerializeFMUstate="true" '
            'canNotUseMemoryManagementFunctions="true"'
        )
        lines.append(
            f'  <ModelExchange modelIdentifier="{MODEL_IDENTIFIER}" {caps} '
            f'completedIntegratorStepNotNeeded="false">\n    <SourceFiles>{files}\n'
            f"    </SourceFiles>\n  </ModelExchange>"
        )
        lines.append(
            f'  <CoSimulation modelIdentifier="{MODEL_IDENTIFIER}" {caps} '
            f'canHandleVariableCommunicationStepSize="true" '
            f'canInterpolateInputs="false">'
            f"\n    <SourceFiles>{files}\n    </SourceFiles>\n  </CoSimulation>"
        )
    else:
        lines.append(
            f'<fmiModelDescription fmiVersion="3.0" {common} instantiationToken={a(token)}>'
        )
        caps = 'canGetAndSetFMUState="true" canSerializeFMUState="true"'
        lines.append(
            f'  <ModelExchange modelIdentifier="{MODEL_IDENTIFIER}" {caps} '
            f'needsCompletedIntegratorStep="true"/>'
        )
        lines.append(
            f'  <CoSimulation modelIdentifier="{MODEL_IDENTIFIER}" {caps} '
            f'canHandleVariableCommunicationStepSize="true" '
            f'mightReturnEarlyFromDoStep="true" hasEventMode="false"/>'
        )
    lines.append("  <UnitDefinitions>")
    for name, exps in itf.UNITS.items():
        base = " ".join(f"{k}={a(str(e))}" for k, e in exps.items())
        lines.append(
            f"    <Unit name={a(name)}>\n      <BaseUnit{' ' + base if base else ''}/>\n    </Unit>"
        )
    lines.append("  </UnitDefinitions>")
    enums = _enumerations() if fmi_version == 3 else {}
    if enums:
        lines.append("  <TypeDefinitions>")
        for type_name, items in enums.values():
            lines.append(f"    <EnumerationType name={a(type_name)}>")
            for item, value, text in items:
                lines.append(f'      <Item name={a(item)} value="{value}" description={a(text)}/>')
            lines.append("    </EnumerationType>")
        lines.append("  </TypeDefinitions>")
    lines.append("  <LogCategories>")
    for name, text in cats:
        lines.append(f"    <Category name={a(name)} description={a(text)}/>")
    lines.append("  </LogCategories>")
    lines.append(
        f"  <DefaultExperiment startTime={a(repr(float(exp['startTime'])))} "
        f"stopTime={a(repr(float(exp['stopTime'])))} "
        f"stepSize={a(repr(float(exp['stepSize'])))}/>"
    )
    lines.append("  <ModelVariables>")
    for v in vs:
        attrs = (
            f'name={a(v.name)} valueReference="{v.vr}" description={a(v.description)} '
            f'causality="{v.causality}" variability="{v.variability}"'
        )
        if v.initial:
            attrs += f' initial="{v.initial}"'
        typed = []
        if v.start is not None:
            typed.append(f"start={a(_num(v.start, v.type))}")
        if v.unit is not None:
            typed.append(f"unit={a(v.unit)}")
        if v.min is not None:
            typed.append(f"min={a(_num(v.min, v.type))}")
        if v.max is not None:
            typed.append(f"max={a(_num(v.max, v.type))}")
        if v.nominal is not None:
            typed.append(f"nominal={a(repr(v.nominal))}")
        if fmi_version == 2:
            if v.derivative_of is not None:
                typed.append(f'derivative="{index[v.derivative_of.vr]}"')
            tag = "Real" if v.type == "Real" else "Integer"
            typed_attrs = "".join(" " + t for t in typed)
            lines.append(
                f"    <ScalarVariable {attrs}>\n      <{tag}{typed_attrs}/>\n    </ScalarVariable>"
            )
        else:
            if v.derivative_of is not None:
                typed.append(f'derivative="{v.derivative_of.vr}"')
            if v.name in enums:
                tag = "Enumeration"
                typed.insert(0, f"declaredType={a(enums[v.name][0])}")
            else:
                tag = "Float64" if v.type == "Real" else "Int32"
            lines.append(f"    <{tag} {attrs}{''.join(' ' + t for t in typed)}/>")
    lines.append("  </ModelVariables>")
    lines.append("  <ModelStructure>")
    outputs = [v for v in vs if v.causality == "output"]
    initial = [
        v
        for v in vs
        if v.initial in ("calculated", "approx")
        and (
            v.causality in ("output", "calculatedParameter")
            or v.nominal is not None
            or v.derivative_of is not None
        )
    ]
    # dependencies (tavfmi.model_description.knowns, knowns3 for FMI 3.0): an output names the
    # inputs it moves at once (interface.FEEDTHROUGH) and the continuous states; an output or
    # calculated parameter at initialisation its inputs and the parameters; the other initial
    # unknowns (states, derivatives) and the derivatives name none (they may depend on every
    # known)
    by_name = {v.name: v for v in vs}
    states = [v.derivative_of.name for v in ders]

    def deps(v, initial, key):
        if v.causality not in ("output", "calculatedParameter"):
            return ""
        if fmi_version == 3:  # value references: see knowns3 for what is left out and why
            names = None if initial else knowns3(v.name, itf.FEEDTHROUGH, states)
        else:
            names = knowns(v.name, itf.VARIABLES, itf.FEEDTHROUGH, initial, states)
        if names is None:
            return ""
        return f' dependencies="{" ".join(str(k) for k in sorted(key(by_name[n]) for n in names))}"'

    fmi2_key, fmi3_key = (lambda v: index[v.vr]), (lambda v: v.vr)
    if fmi_version == 2:
        lines.append("    <Outputs>")
        lines += [
            f'      <Unknown index="{index[v.vr]}"{deps(v, False, fmi2_key)}/>' for v in outputs
        ]
        lines.append("    </Outputs>\n    <Derivatives>")
        lines += [f'      <Unknown index="{index[v.vr]}"/>' for v in ders]
        lines.append("    </Derivatives>\n    <InitialUnknowns>")
        lines += [
            f'      <Unknown index="{index[v.vr]}"{deps(v, True, fmi2_key)}/>'
            for v in sorted(initial, key=lambda v: index[v.vr])
        ]
        lines.append("    </InitialUnknowns>")
    else:
        lines += [
            f'    <Output valueReference="{v.vr}"{deps(v, False, fmi3_key)}/>' for v in outputs
        ]
        lines += [f'    <ContinuousStateDerivative valueReference="{v.vr}"/>' for v in ders]
        lines += [
            f'    <InitialUnknown valueReference="{v.vr}"{deps(v, True, fmi3_key)}/>'
            for v in initial
        ]
        lines += [
            f'    <EventIndicator valueReference="{v.vr}"/>'
            for v in vs
            if v.name in dict(ME_INDICATORS)
        ]
    lines.append("  </ModelStructure>")
    lines.append("</fmiModelDescription>")
    return "\n".join(lines) + "\n"


def build_description(sources):
    files = "\n".join(f"      <SourceFile name={quoteattr(f)}/>" for f in sources)
    return (
        '<?xml version="1.0" encoding="UTF-8"?>\n<fmiBuildDescription fmiVersion="3.0">\n'
        f'  <BuildConfiguration modelIdentifier="{MODEL_IDENTIFIER}">\n'
        f'    <SourceFileSet language="C99">\n{files}\n    </SourceFileSet>\n'
        "  </BuildConfiguration>\n</fmiBuildDescription>\n"
    )


# -- documentation/index.html -------------------------------------------------------------------


def documentation(fmi_version):
    """The pythonfmu FMU's page (fmu_src/documentation.html) with what differs in the native
    FMU: the interfaces, the stop, the runtime, and the Model Exchange variables."""
    text = (FMU_SRC / "documentation.html").read_text()
    v = "2.0" if fmi_version == 2 else "3.0"
    text = re.sub(r"<title>[^<]*</title>", f"<title>TAV.fmu (native, FMI {v})</title>", text)
    text = re.sub(
        r"An FMI [0-9.]+ Co-Simulation FMU",
        f"An FMI {v} FMU in C (Co-Simulation and Model Exchange)",
        text,
        count=1,
    )
    stop = (
        "The step ends at the event, the outputs hold the event point, <code>event</code> "
        "(1 orbit, 2 rest, 3 ground) and <code>event_time</code> (exact time) are set and the "
        "reason is logged. Co-Simulation: "
        + (
            "fmi2DoStep returns fmi2Discard with fmi2Terminated = true and "
            "fmi2LastSuccessfulTime = the event time."
            if fmi_version == 2
            else "fmi3DoStep returns fmi3OK with terminateSimulation = true and lastSuccessfulTime "
            "= the event time (earlyReturn = true when allowed)."
        )
        + " Model Exchange: the event indicators z_orbit, z_rest and z_ground cross zero "
        "there, and the event update asks to terminate."
    )
    text = re.sub(
        r"(<li><b>orbit</b>.*?ground</b> \(planet mode\): h reaches 0\.)(.*?)(At orbit)",
        lambda m: m.group(1) + " " + stop + "\n" + m.group(3),
        text,
        count=1,
        flags=re.S,
    )
    text = re.sub(
        r"At orbit mu = 0: h is then capped at the altitude where p = 1e-9 p0",
        "At orbit (mu = 0 only) h is capped at the altitude where p = 1e-9 p0",
        text,
    )
    runtime = (
        "<h2>How to run it</h2>\n<pre>fmpy simulate TAV.fmu --start-values dynamics 1 "
        "upsilon_0 5 Lambda 3 --stop-time 40 --output-interval 0.1\nfmpy simulate TAV.fmu "
        "--interface-type ModelExchange --start-values dynamics 1 upsilon_0 5 Lambda 3"
        "</pre>\n"
        "<p>Native C: binaries for Linux x86-64 (and in FMI 3.0 ARM64; glibc 2.17 or newer: "
        "libc and libm only), Windows x86-64 (KERNEL32 and the Universal C Runtime) and macOS "
        "(Intel and Apple silicon: libSystem only); <code>sources/</code> holds its "
        "C sources (any importer can compile them). Co-Simulation integrates with the "
        "same DOP853 as the Python runtime (rtol = <code>rtol</code>); Model Exchange hands "
        "the state <code>x_*</code> to the importer's solver.</p>\n"
    )
    text = re.sub(
        r"<h2>How to run it</h2>.*?(?=<h2>Variables</h2>)",
        lambda m: runtime,
        text,
        count=1,
        flags=re.S,
    )
    if fmi_version == 3:  # the FMI 3.0 names of the calls the page mentions
        for old, new in (("SetReal", "SetFloat64"), ("GetFMUstate", "GetFMUState")):
            text = text.replace("fmi2" + old, "fmi3" + new)
        text = re.sub(r"fmi2(?=[A-Z])", "fmi3", text)
    rows = []
    for var in variables(fmi_version):
        rng = ""
        if var.min is not None or var.max is not None:
            rng = f"[{'' if var.min is None else var.min}, {'' if var.max is None else var.max}]"
        rows.append(
            "<tr>"
            + "".join(
                f"<td>{html.escape(str(x))}</td>"
                for x in (
                    var.name,
                    var.causality,
                    var.type,
                    "" if var.start is None else var.start,
                    var.unit or "",
                    rng,
                    var.description,
                )
            )
            + "</tr>"
        )
    return text.replace("<!--VARIABLES-->", "\n".join(rows))


# -- everything ---------------------------------------------------------------------------------


def sources(fmi_version):
    """The C files an importer compiles, in order."""
    return COMMON_SOURCES + [FMI_SOURCES[fmi_version]]


def fmi_header_dir():
    """fmpy's copy of the official FMI headers (fmpy/c-code)."""
    import fmpy

    d = Path(fmpy.__file__).resolve().parent / "c-code"
    if not (d / "fmi2Functions.h").exists():
        raise RuntimeError(f"the FMI headers are not in {d}")
    return d


def write_sources(dest, fmi_version):
    """Write sources/ (C, headers, generated headers, FMI headers) into dest; returns the
    instantiation token and the list of compiled files."""
    dest = Path(dest)
    dest.mkdir(parents=True, exist_ok=True)
    files = sources(fmi_version)
    generated = {
        "tav_equations.h": equations_header(),
        "tav_constants.h": constants_header(),
        "tav_levels.h": levels_header(),
        "tav_sphere_tables.h": sphere_tables.header(),
    }
    # the token: a hash of every input of the FMU, so that a different build never takes a
    # state or an instance meant for another
    h = hashlib.sha256()
    for name in files + HEADERS:
        h.update((SRC / name).read_bytes())
    for text in generated.values():
        h.update(text.encode())
    h.update(variables_header(fmi_version, "").encode())
    h.update(model_description(fmi_version, "", files).encode())
    token = "{" + str(uuid.UUID(bytes=h.digest()[:16], version=4)) + "}"
    generated["tav_variables.h"] = variables_header(fmi_version, token)
    for name in files + HEADERS:
        shutil.copyfile(SRC / name, dest / name)
    for name, text in generated.items():
        (dest / name).write_text(text)
    hdr = fmi_header_dir()
    for name in FMI_HEADERS[fmi_version]:
        shutil.copyfile(hdr / name, dest / name)
    if fmi_version == 3:
        (dest / "buildDescription.xml").write_text(build_description(files))
    return token, files
