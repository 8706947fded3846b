"""tav_equations.h: the functions of tavmodel the C composition calls, translated
(fmu_native/translate.py), and the signatures the hand-written C expects of them (EXPECTED)."""

from ..translate import ListResult, Translator, c_string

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
    # for tests/native/test_native_composition.py: every translated function by name, called on an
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
