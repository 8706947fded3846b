"""documentation/index.html of the native FMU."""

import html
import re

from .files import FMU_SRC
from .variables import variables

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
    return text.replace("<!--VARIABLES-->", variable_rows(variables(fmi_version)))


def variable_rows(table):
    """The rows of a documentation/index.html's variable table (name, causality, type, start,
    unit, range, description), one per variable (this FMU's Variable or tavfmi.table.Var: the
    pythonfmu FMUs' pages use it too)."""
    rows = []
    for v in table:
        rng = ""
        if v.min is not None or v.max is not None:
            rng = f"[{'' if v.min is None else v.min}, {'' if v.max is None else v.max}]"
        cells = (
            v.name,
            v.causality,
            v.type,
            "" if v.start is None else v.start,
            v.unit or "",
            rng,
            v.description,
        )
        rows.append("<tr>" + "".join(f"<td>{html.escape(str(x))}</td>" for x in cells) + "</tr>")
    return "\n".join(rows)
