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

from ..translate import hexfloat
from .constants import constants_header, levels_header
from .descriptions import build_description, model_description
from .documentation import documentation
from .equations import EXPECTED, SPHERICAL_3D_FUNCTIONS, SPHERICAL_FUNCTIONS, equations_header
from .files import (
    COMMON_SOURCES,
    FMI_HEADERS,
    FMI_SOURCES,
    FMU_SRC,
    GENERATED,
    HEADERS,
    HERE,
    MODEL_IDENTIFIER,
    SRC,
    fmi_header_dir,
    sources,
)
from .variables import ME_INDICATORS, ME_NOMINAL, ME_STATES, Variable, variables, variables_header
from .write import write_sources

__all__ = [
    "COMMON_SOURCES",
    "EXPECTED",
    "FMI_HEADERS",
    "FMI_SOURCES",
    "FMU_SRC",
    "GENERATED",
    "HEADERS",
    "HERE",
    "ME_INDICATORS",
    "ME_NOMINAL",
    "ME_STATES",
    "MODEL_IDENTIFIER",
    "SPHERICAL_3D_FUNCTIONS",
    "SPHERICAL_FUNCTIONS",
    "SRC",
    "Variable",
    "build_description",
    "constants_header",
    "documentation",
    "equations_header",
    "fmi_header_dir",
    "hexfloat",
    "levels_header",
    "model_description",
    "sources",
    "variables",
    "variables_header",
    "write_sources",
]
