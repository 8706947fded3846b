"""Build build/TAV.fmu, the FMI 2.0 Co-Simulation FMU, with pythonfmu (entry script:
fmu_src/tav_fmu_fmi2.py, binding: fmu_src/tav_slave_fmi2.py, over the slave logic
fmu_src/tav_logic.py and the variable table fmu_src/interface.py)."""

from pathlib import Path

from . import paths
from .build import FMU_SRC, TAV_SHIM_OPTIONS, TAVFMI, TAVMODEL, documentation_html, run_fmu_builder

DEFAULT_FMU = paths.TAV_FMU
MODEL_IDENTIFIER = "TAV"
#: FmuBuilder.build_FMU capability flags of the pythonfmu (FMI 2.0) FMUs
PYTHONFMU_OPTIONS = dict(
    canGetAndSetFMUstate=True,
    canSerializeFMUstate=True,
    needsExecutionTool=True,
    canHandleVariableCommunicationStepSize=True,
)


def build_tav(dest=DEFAULT_FMU, shim=True):
    """Write TAV.fmu to dest and return its path."""
    return build_fmu(FMU_SRC / "tav_fmu_fmi2.py", MODEL_IDENTIFIER, dest, shim=shim)


def build_fmu(entry_script, model_identifier, dest, extra_files=(), shim=True):
    """Build a pythonfmu FMU on TAV's FMI layer (tavmodel, tavfmi and fmu_src bundled)."""
    from pythonfmu.builder import FmuBuilder

    from .shim_fmi2 import install_shim

    return run_fmu_builder(
        FmuBuilder,
        entry_script,
        dest,
        project_files=[TAVMODEL, TAVFMI, *map(Path, extra_files)],
        documentation=documentation_html(),
        install=(lambda fmu: install_shim(fmu, model_identifier, **TAV_SHIM_OPTIONS))
        if shim
        else None,
        **PYTHONFMU_OPTIONS,
    )
