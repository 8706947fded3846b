"""Install the FMI 3.0 status shim (fmu_src/shim/shim_fmi3.c) into a pythonfmu3 FMU.

pythonfmu3 answers fmi3OK for every call but fmi3DoStep whatever the slave logged, and turns a
Python exception into fmi3Fatal after releasing the Python instance. The shim becomes
``binaries/x86_64-linux/<modelIdentifier>.so``; it loads pythonfmu3's binary (moved to
``binaries/x86_64-linux/pythonfmu3-export.so``) and returns, for every call, the worst of the
inner status and the statuses the slave logged during that call. It also fills in what
pythonfmu3 leaves out of fmi3DoStep (lastSuccessfulTime at a stop, earlyReturn), so the
modelDescription.xml gets ``mightReturnEarlyFromDoStep="true"``. pythonfmu3's Windows binary
and its C++ sources (which build that binary, without the shim) are left out of the FMU.
"""

from __future__ import annotations

import zipfile
from pathlib import Path
from typing import Optional

from .shim import check_fmu, compile_shim_library, replace_binary, shim_file, value_reference

__all__ = ["INNER_LIBRARY", "UNSHIMMED", "compile_shim", "install_shim", "shim_source"]

#: name of pythonfmu3's binary inside binaries/x86_64-linux once the shim is installed
INNER_LIBRARY = "pythonfmu3-export.so"
#: what install_shim leaves out: pythonfmu3's Windows binary and the C++ sources of its binary,
#: neither with the shim (they do not keep the FMU's status contract) and both untested
UNSHIMMED = ("binaries/x86_64-windows/", "sources/")

_PLATFORM_DIR = "binaries/x86_64-linux"
_SOURCE_NAME = "shim_fmi3.c"


def shim_source() -> Path:
    """Path of shim_fmi3.c (source checkout first, then the installed ``fmu_src`` package)."""
    return shim_file(_SOURCE_NAME)


def compile_shim(
    dest: Path,
    stop_time_vr: Optional[int] = None,
    start_time_vr: Optional[int] = None,
    warnings_are_notes: bool = False,
    python_version: Optional[str] = None,
) -> Path:
    """Compile the FMI 3.0 shim into the shared library ``dest`` and return ``dest``.

    Runs ``$CC -std=c99 -O2 -shared -fPIC <tavtools.shim.python_defines>
    [-DSHIM_STOP_TIME_VR=n] [-DSHIM_START_TIME_VR=m] [-DSHIM_WARNINGS_ARE_NOTES=1] -o dest
    shim_fmi3.c libpython.c -ldl``; raises RuntimeError naming the command when no compiler
    exists or it fails."""
    defines = [] if stop_time_vr is None else [f"-DSHIM_STOP_TIME_VR={int(stop_time_vr)}"]
    if start_time_vr is not None:
        defines.append(f"-DSHIM_START_TIME_VR={int(start_time_vr)}")
    if warnings_are_notes:
        defines.append("-DSHIM_WARNINGS_ARE_NOTES=1")
    return compile_shim_library(shim_source(), dest, defines, "FMI 3.0 shim", python_version)


def _declare_early_return(model_description: bytes) -> bytes:
    """Add mightReturnEarlyFromDoStep="true" to <CoSimulation>, keeping the file as written."""
    text = model_description.decode("utf-8")
    start = text.index("<CoSimulation")
    if "mightReturnEarlyFromDoStep" not in text[start : text.index(">", start)]:
        text = (
            text[:start]
            + '<CoSimulation mightReturnEarlyFromDoStep="true"'
            + text[start + len("<CoSimulation") :]
        )
    return text.encode("utf-8")


def install_shim(
    fmu_path: Path,
    model_identifier: str,
    stop_time_variable: Optional[str] = "event_time",
    start_time_variable: Optional[str] = "time",
    warnings_are_notes: bool = False,
) -> None:
    """Put the shim in front of pythonfmu3's x86_64-linux binary inside ``fmu_path`` (in place).

    ``stop_time_variable`` names the Float64 output that holds the exact time at which the
    slave stopped; a step asking to terminate reports it as lastSuccessfulTime.
    ``start_time_variable`` names the independent variable: the shim sets it to
    fmi3EnterInitializationMode's startTime (which pythonfmu3 does not pass on) and refuses a
    master's fmi3SetFloat64 of it; the slave must accept that set in initialisation mode.
    ``warnings_are_notes``: see tavtools.shim_fmi2.compile_shim. The libpython of the running
    interpreter is named in ``binaries/x86_64-linux/libpython.txt`` for C hosts. UNSHIMMED is
    left out; other entries are copied byte-identical; the archive is replaced atomically.
    """
    fmu_path = Path(fmu_path)
    check_fmu(fmu_path, _PLATFORM_DIR, model_identifier, INNER_LIBRARY)
    with zipfile.ZipFile(fmu_path) as z:
        md = z.read("modelDescription.xml")
    vrs = {}
    for key, name in (("stop", stop_time_variable), ("start", start_time_variable)):
        if name is not None:
            vrs[key] = value_reference(md, name)
            if vrs[key] is None:
                raise ValueError(f"{fmu_path}: no variable {name!r}")
    replace_binary(
        fmu_path,
        _PLATFORM_DIR,
        model_identifier,
        INNER_LIBRARY,
        lambda dest: compile_shim(dest, vrs.get("stop"), vrs.get("start"), warnings_are_notes),
        rewrite={"modelDescription.xml": _declare_early_return},
        drop=UNSHIMMED,
    )
