"""The native FMU's variables (the interface table, FMI 3.0's time, the Model Exchange states,
derivatives and indicators) and tav_variables.h."""

import re
from dataclasses import dataclass
from typing import Any, Optional

from ..translate import c_string, hexfloat
from .files import MODEL_IDENTIFIER, _fmu_src_module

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

# -- the variables --------------------------------------------------------------------------------


@dataclass(frozen=True)
class Variable:
    """One variable of the native FMU, as both modelDescriptions and tav_variables.h see it:
    its value reference, name, type, causality, variability and description, then what only
    some variables have (start, unit, range; initial; the state a derivative is of; the
    nominal; extension: a Model Exchange variable of this FMU, not of the interface table)."""

    vr: int
    name: str
    type: str
    causality: str
    variability: str
    description: str
    start: Any = None
    unit: Optional[str] = None
    min: Any = None
    max: Any = None
    initial: Optional[str] = None
    derivative_of: Optional["Variable"] = None
    nominal: Optional[float] = None
    extension: bool = False


def variables(fmi_version):
    """The interface table (value reference = its index, as in build/TAV.fmu), FMI 3.0's
    independent variable `time` next (as in build/fmi3/TAV.fmu), then the Model Exchange
    variables of this FMU (value references after `time` in both versions)."""
    itf = _fmu_src_module("interface")
    out = []
    for vr, v in enumerate(itf.VARIABLES):
        out.append(
            Variable(
                vr=vr,
                name=v.name,
                type=v.type,
                causality=v.causality,
                variability=v.variability,
                description=v.description,
                start=v.start,
                unit=v.unit,
                min=v.min,
                max=v.max,
                initial="calculated" if v.causality in ("output", "calculatedParameter") else None,
            )
        )
    time_vr = len(out)
    if fmi_version == 3:
        out.append(
            Variable(
                vr=time_vr,
                name="time",
                type="Real",
                causality="independent",
                variability="continuous",
                description="the FMU's time: tau (planet = 0) or s (planet mode)",
            )
        )
    local = dict(type="Real", causality="local", variability="continuous", initial="calculated")
    vr = time_vr + 1
    states = []
    for name, text in ME_STATES:
        states.append(
            Variable(
                vr=vr, name=name, description=text, nominal=ME_NOMINAL, extension=True, **local
            )
        )
        vr += 1
    out += states
    for s in states:
        out.append(
            Variable(
                vr=vr,
                name=f"der({s.name})",
                description=f"time derivative of {s.name} (per unit of the FMU's time)",
                derivative_of=s,
                extension=True,
                **local,
            )
        )
        vr += 1
    for name, text in ME_INDICATORS:
        out.append(Variable(vr=vr, name=name, description=text, extension=True, **local))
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
