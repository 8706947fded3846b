"""Install the FMI 2.0 status shim (fmu_src/shim/shim_fmi2.c) into a pythonfmu FMU.

pythonfmu's binary turns every Python exception into fmi2Fatal and destroys the Python
instance, so a slave cannot answer fmi2Error and keep its state. The shim becomes
``binaries/linux64/<modelIdentifier>.so``; it loads the pythonfmu binary (moved to
``binaries/linux64/pythonfmu-export.so``) and returns, for every call, the worst of the inner
status and the statuses the slave logged during that call. A slave therefore refuses an input
with ``self.log(msg, Fmi2Status.error)`` instead of raising. pythonfmu's win64 binary is left
out of the FMU: it has no shim (it answers fmi2Fatal where the FMU's contract says fmi2Error)
and is untested. What the FMI 3.0 install shares with this one is tavtools.shim's.
"""

from __future__ import annotations

import zipfile
from pathlib import Path
from typing import Optional

from .shim import compile_shim_library, replace_binary, shim_file, value_reference

__all__ = ["INNER_LIBRARY", "UNSHIMMED", "compile_shim", "install_shim", "shim_source"]

#: name of the pythonfmu binary inside binaries/linux64 once the shim is installed
INNER_LIBRARY = "pythonfmu-export.so"
#: entries (folder prefixes) of pythonfmu's FMUs that install_shim leaves out: binaries without
#: the shim, which do not keep the FMU's status contract and are untested
UNSHIMMED = ("binaries/win64/",)

_PLATFORM_DIR = "binaries/linux64"
_SOURCE_NAME = "shim_fmi2.c"


def shim_source() -> Path:
    """Path of shim_fmi2.c (source checkout first, then the installed ``fmu_src`` package)."""
    return shim_file(_SOURCE_NAME)


def compile_shim(
    dest: Path,
    stop_time_vr: Optional[int] = None,
    warnings_are_notes: bool = False,
    python_version: Optional[str] = None,
) -> Path:
    """Compile the shim into the shared library ``dest`` and return ``dest``.

    Runs ``$CC -std=c99 -O2 -shared -fPIC -DSHIM_PYTHON_VERSION=... -DSHIM_LIBPYTHON_SONAME=...
    [-DSHIM_STOP_TIME_VR=n] [-DSHIM_WARNINGS_ARE_NOTES=1] -o dest shim_fmi2.c libpython.c -ldl``:
    ``stop_time_vr`` is the value reference of the Real output holding the exact stop time
    (reported as fmi2LastSuccessfulTime after a Discard); ``warnings_are_notes`` keeps logged
    warnings from raising the return status; ``python_version`` ("3.11") defaults to the
    running interpreter's. Raises RuntimeError naming the command when no compiler exists or it
    fails.
    """
    flags = [] if stop_time_vr is None else [f"-DSHIM_STOP_TIME_VR={int(stop_time_vr)}"]
    if warnings_are_notes:
        flags.append("-DSHIM_WARNINGS_ARE_NOTES=1")
    return compile_shim_library(shim_source(), dest, flags, "FMI shim", python_version)


def install_shim(
    fmu_path: Path,
    model_identifier: str,
    stop_time_variable: Optional[str] = None,
    warnings_are_notes: bool = False,
) -> None:
    """Put the shim in front of pythonfmu's linux64 binary inside ``fmu_path`` (in place).

    ``binaries/linux64/<id>.so`` (pythonfmu's binary) becomes
    ``binaries/linux64/pythonfmu-export.so``, the freshly compiled shim becomes
    ``binaries/linux64/<id>.so`` and ``binaries/linux64/libpython.txt`` names
    the running interpreter's libpython (omitted when none is found).
    ``stop_time_variable`` names the Real output holding the exact time at which the slave
    stopped (fmi2LastSuccessfulTime after a Discard); ``warnings_are_notes``: see
    compile_shim. pythonfmu's win64 binary (UNSHIMMED) is left out; all other entries are copied
    byte-identical; the archive is replaced atomically.
    """
    vr = None
    if stop_time_variable is not None:
        with zipfile.ZipFile(fmu_path) as z:
            vr = value_reference(z.read("modelDescription.xml"), stop_time_variable)
        if vr is None:
            raise ValueError(f"{fmu_path}: no variable {stop_time_variable!r}")
    replace_binary(
        fmu_path,
        _PLATFORM_DIR,
        model_identifier,
        INNER_LIBRARY,
        lambda dest: compile_shim(dest, vr, warnings_are_notes),
        drop=UNSHIMMED,
    )
