"""Install the FMI 3.0 status shim (fmu_src/shim/fmi3_shim.c) into a pythonfmu3 FMU.

pythonfmu3 answers fmi3OK for every call but fmi3DoStep whatever the slave logged, and turns a
Python exception into fmi3Fatal after releasing the Python instance. The shim becomes
``binaries/x86_64-linux/<modelIdentifier>.so``; it loads pythonfmu3's binary (moved to
``binaries/x86_64-linux/pythonfmu3-export.so``) and returns, for every call, the worst of the
inner status and the statuses the slave logged during that call. It also fills in what
pythonfmu3 leaves out of fmi3DoStep (lastSuccessfulTime at a stop, earlyReturn), so the
modelDescription.xml gets ``mightReturnEarlyFromDoStep="true"``.
"""
from __future__ import annotations

import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path
from typing import Optional

from .shim import _check_fmu, _compile, _replace_binary, _shim_file

__all__ = ["INNER_LIBRARY3", "compile_shim3", "install_shim3", "shim3_source"]

#: name of pythonfmu3's binary inside binaries/x86_64-linux once the shim is installed
INNER_LIBRARY3 = "pythonfmu3-export.so"

_PLATFORM_DIR = "binaries/x86_64-linux"
_SOURCE_NAME = "fmi3_shim.c"


def shim3_source() -> Path:
    """Path of fmi3_shim.c (source checkout first, then the installed ``fmu_src`` package)."""
    return _shim_file(_SOURCE_NAME)


def compile_shim3(dest: Path, stop_time_vr: Optional[int] = None,
                  start_time_vr: Optional[int] = None) -> Path:
    """Compile the FMI 3.0 shim into the shared library ``dest`` and return ``dest``.

    Runs ``${CC:-gcc} -std=c99 -O2 -shared -fPIC [-DSHIM_STOP_TIME_VR=n]
    [-DSHIM_START_TIME_VR=m] -o dest fmi3_shim.c -ldl``; raises RuntimeError naming the command
    when no compiler exists or it fails."""
    defines = [] if stop_time_vr is None else [f"-DSHIM_STOP_TIME_VR={int(stop_time_vr)}"]
    if start_time_vr is not None:
        defines.append(f"-DSHIM_START_TIME_VR={int(start_time_vr)}")
    return _compile(shim3_source(), dest, defines, "FMI 3.0 shim")


def _value_reference(model_description: bytes, name: str) -> Optional[int]:
    for sv in ET.fromstring(model_description).find("ModelVariables"):
        if sv.get("name") == name:
            return int(sv.get("valueReference"))
    return None


def _declare_early_return(model_description: bytes) -> bytes:
    """Add mightReturnEarlyFromDoStep="true" to <CoSimulation>, keeping the file as written."""
    text = model_description.decode("utf-8")
    start = text.index("<CoSimulation")
    if "mightReturnEarlyFromDoStep" not in text[start:text.index(">", start)]:
        text = text[:start] + '<CoSimulation mightReturnEarlyFromDoStep="true"' + \
            text[start + len("<CoSimulation"):]
    return text.encode("utf-8")


def install_shim3(fmu_path: Path, model_identifier: str,
                  stop_time_variable: Optional[str] = "event_time",
                  start_time_variable: Optional[str] = "time") -> None:
    """Put the shim in front of pythonfmu3's x86_64-linux binary inside ``fmu_path`` (in place).

    ``stop_time_variable`` names the Float64 output that holds the exact time at which the
    slave stopped; a step asking to terminate reports it as lastSuccessfulTime.
    ``start_time_variable`` names the independent variable: the shim sets it to
    fmi3EnterInitializationMode's startTime (which pythonfmu3 does not pass on) and refuses a
    master's fmi3SetFloat64 of it; the slave must accept that set in initialisation mode. The
    libpython of the running interpreter is named in ``binaries/x86_64-linux/libpython.txt``
    for C hosts. Other entries are copied byte-identical; the archive is replaced atomically.
    """
    fmu_path = Path(fmu_path)
    _check_fmu(fmu_path, _PLATFORM_DIR, model_identifier, INNER_LIBRARY3)
    with zipfile.ZipFile(fmu_path) as z:
        md = z.read("modelDescription.xml")
    vrs = {}
    for key, name in (("stop", stop_time_variable), ("start", start_time_variable)):
        if name is not None:
            vrs[key] = _value_reference(md, name)
            if vrs[key] is None:
                raise ValueError(f"{fmu_path}: no variable {name!r}")
    _replace_binary(fmu_path, _PLATFORM_DIR, model_identifier, INNER_LIBRARY3,
                    lambda dest: compile_shim3(dest, vrs.get("stop"), vrs.get("start")),
                    rewrite={"modelDescription.xml": _declare_early_return})
