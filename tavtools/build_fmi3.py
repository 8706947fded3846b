"""Build build/fmi3/TAV.fmu: the same model as build/TAV.fmu as an FMI 3.0 Co-Simulation FMU, from
the same slave logic (fmu_src/tav_logic.py) and variable table (fmu_src/interface.py), with
pythonfmu3 (binding: fmu_src/tav_slave_fmi3.py, entry script: fmu_src/tav_fmu_fmi3.py)."""

import re

from . import paths
from .build import FMU_SRC, TAV_SHIM_OPTIONS, TAVFMI, TAVMODEL, documentation_html, run_fmu_builder

DEFAULT_FMU = paths.TAV_FMU3
MODEL_IDENTIFIER = "TAV"  # pythonfmu3 takes it from the entry script's class name

# the FMI 2.0 sentences of documentation.html and what the FMI 3.0 FMU does instead
_DOC_FMI3 = [
    ("An FMI 2.0 Co-Simulation FMU", "An FMI 3.0 Co-Simulation FMU"),
    (
        "fmi2DoStep returns\nfmi2Discard with fmi2Terminated = true. The last successful time "
        "is the event time, equal to\n<code>event_time</code>.",
        "fmi3DoStep returns\nfmi3OK with terminateSimulation = true and lastSuccessfulTime = the "
        "event time, equal to <code>event_time</code> (earlyReturn = true when the importer "
        "allowed early return).",
    ),
    ("The FMU has a Linux x86-64 binary only.", "The FMU has an x86_64-linux binary only."),
    (
        "fmi2ExitInitializationMode returns fmi2Error",
        "fmi3ExitInitializationMode returns fmi3Error",
    ),
    ("fmi2SetReal returns\nfmi2Error", "fmi3SetFloat64 returns\nfmi3Error"),
    ("fmi2GetFMUstate", "fmi3GetFMUState"),
    ("The Python runtime (pythonfmu)", "The Python runtime (pythonfmu3)"),
    (
        "<code>binaries/linux64/libpython.txt</code>",
        "<code>binaries/x86_64-linux/libpython.txt</code>",
    ),
]


def _documentation():
    """documentation/index.html of the FMI 3.0 FMU: the FMI 2.0 page with the FMI 3.0 calls."""
    text = documentation_html()
    for old, new in _DOC_FMI3:
        text = text.replace(old, new)  # a sentence edited since is left as it is
    # the type column: FMI 3.0 names (every Integer of the table is a coded one, an
    # Enumeration in tav_slave_fmi3.py; tests/fmu/test_fmi3.py checks the column against the XML)
    for old, new in (("Real", "Float64"), ("Integer", "Enumeration")):
        text = re.sub(
            rf"(<tr><td>[^<]*</td><td>[^<]*</td><td>){old}(</td>)", rf"\g<1>{new}\2", text
        )
    return text.replace("<title>TAV.fmu</title>", "<title>TAV.fmu (FMI 3.0)</title>")


def build_tav(dest=DEFAULT_FMU, shim=True):
    """Write the FMI 3.0 TAV.fmu to dest (default build/fmi3/TAV.fmu) and return its path."""
    from pythonfmu3.builder import FmuBuilder

    from .shim_fmi3 import install_shim

    return run_fmu_builder(
        FmuBuilder,
        FMU_SRC / "tav_fmu_fmi3.py",
        dest,
        project_files=[
            TAVMODEL,
            TAVFMI,
        ],
        documentation=_documentation(),
        install=(lambda fmu: install_shim(fmu, MODEL_IDENTIFIER, **TAV_SHIM_OPTIONS))
        if shim
        else None,
        canGetAndSetFMUState=True,
        canSerializeFMUState=True,
        needsExecutionTool=True,
        canHandleVariableCommunicationStepSize=True,
    )
