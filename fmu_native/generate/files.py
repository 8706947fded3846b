"""The files of the native FMU's sources/ and where they come from: the C and headers of
fmu_native/src, the generated headers, the official FMI headers (fmpy's copy)."""

import importlib
from pathlib import Path

#: fmu_native/
HERE = Path(__file__).resolve().parent.parent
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
#: (tools/gen_dop853_kernels.py; tests/model/test_dop853_kernels.py checks both are up to date)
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


def _fmu_src_module(name):
    """A module of the package fmu_src ("interface")."""
    return importlib.import_module(f"fmu_src.{name}")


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
