"""What the FMI 2.0 and FMI 3.0 status shims' installs share (shim_fmi2.py, shim_fmi3.py).

Each pythonfmu binary turns a Python exception into a fatal status and destroys the Python
instance, so a slave cannot refuse a call and keep its state. A status shim, compiled here from
``fmu_src/shim`` (``shim_fmi2.c`` or ``shim_fmi3.c`` with ``shim_common.h`` and the libpython
loader ``libpython.c``), takes the binary's place in the FMU, loads it under another name and
returns, for every call, the worst of its status and the statuses the slave logged during the
call. This module compiles a shim for the running CPython (its version and libpython soname are
compiled in: the shim resolves libpython at instantiation, see docs/importers.md), swaps it into
an FMU and names that CPython's libpython in ``libpython.txt`` for C hosts.
"""

from __future__ import annotations

import os
import shutil
import sys
import sysconfig
import tempfile
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path
from typing import Callable, Dict, Optional, Sequence

from . import compiler

__all__ = [
    "LIBPYTHON_TXT",
    "check_fmu",
    "compile_shim_library",
    "find_libpython",
    "python_defines",
    "replace_binary",
    "shim_file",
    "value_reference",
]

#: file next to the shim naming the libpython to load in C hosts
LIBPYTHON_TXT = "libpython.txt"
#: the libpython loader, compiled into every shim (fmu_src/shim/libpython.h)
LOADER_SOURCE = "libpython.c"


def shim_file(name: str) -> Path:
    """Path of fmu_src/shim/<name> (source checkout first, then the installed ``fmu_src``
    package). The shims #include shim_common.h and libpython.h from the same directory."""
    candidate = Path(__file__).resolve().parent.parent / "fmu_src" / "shim" / name
    if candidate.is_file():
        return candidate
    try:
        from importlib import resources

        ref = resources.files("fmu_src").joinpath("shim", name)
        if ref.is_file():
            # an installed (non-zipped) package is a real file on disk
            path = Path(str(ref))
            if path.is_file():
                return path
    except (ImportError, ModuleNotFoundError, TypeError, AttributeError):
        pass
    raise FileNotFoundError(f"{name} not found (looked at {candidate} and in the fmu_src package)")


def python_defines(python_version: Optional[str] = None) -> list:
    """The -D flags naming the CPython the shim resolves at instantiation: its major.minor
    version, the soname of its shared library (libpython3.X<abiflags>.so.1.0) and Debian's
    multiarch folder name. ``python_version`` defaults to the running interpreter's."""
    if python_version is None:
        python_version = f"{sys.version_info.major}.{sys.version_info.minor}"
    abiflags = (
        getattr(sys, "abiflags", "")
        if python_version == f"{sys.version_info.major}.{sys.version_info.minor}"
        else ""
    )
    flags = [
        f'-DSHIM_PYTHON_VERSION="{python_version}"',
        f'-DSHIM_LIBPYTHON_SONAME="libpython{python_version}{abiflags}.so.1.0"',
    ]
    multiarch = sysconfig.get_config_var("MULTIARCH")
    if multiarch:
        flags.append(f'-DSHIM_MULTIARCH="{multiarch}"')
    return flags


def compile_shim_library(
    src: Path, dest: Path, flags: Sequence[str], what: str, python_version: Optional[str] = None
) -> Path:
    """``$CC -std=c99 -O2 -shared -fPIC <python_defines> *flags -o dest src libpython.c -ldl``
    (the compiler of tavtools.compiler); returns ``dest``. Raises RuntimeError naming the
    command (and ``what``) when no compiler exists or it fails."""
    dest = Path(dest)
    dest.parent.mkdir(parents=True, exist_ok=True)
    args = [
        "-std=c99",
        "-O2",
        "-shared",
        "-fPIC",
        *python_defines(python_version),
        *flags,
        "-o",
        str(dest),
        str(src),
        str(shim_file(LOADER_SOURCE)),
        "-ldl",
    ]
    compiler.run(args, what)
    if not dest.is_file():
        raise RuntimeError(f"compiling the {what} wrote no {dest}")
    return dest


def find_libpython() -> Optional[Path]:
    """The libpython shared library of the running interpreter, or None."""
    ldlibrary = sysconfig.get_config_var("LDLIBRARY") or ""
    names = []
    if ldlibrary.endswith(".so") or ".so." in ldlibrary:
        names.append(ldlibrary)
    instsoname = sysconfig.get_config_var("INSTSONAME") or ""
    if instsoname and (instsoname.endswith(".so") or ".so." in instsoname):
        names.append(instsoname)
    dirs = [sysconfig.get_config_var(v) for v in ("LIBDIR", "LIBPL")]
    multiarch = sysconfig.get_config_var("MULTIARCH")
    libdir = sysconfig.get_config_var("LIBDIR")
    if multiarch and libdir:
        dirs.append(os.path.join(libdir, multiarch))
    for name in names:
        for d in dirs:
            if not d:
                continue
            path = Path(d) / name
            if path.is_file():
                return path.resolve()
    return None


def value_reference(model_description: bytes, name: str) -> Optional[int]:
    """The value reference of variable ``name`` in a modelDescription.xml (FMI 2.0 or 3.0)."""
    for sv in ET.fromstring(model_description).find("ModelVariables"):
        if sv.get("name") == name:
            return int(sv.get("valueReference"))
    return None


def check_fmu(fmu_path: Path, platform_dir: str, model_identifier: str, inner_library: str) -> None:
    """ValueError unless ``fmu_path`` has <platform_dir>/<id>.so and no shim installed yet."""
    lib_name = f"{platform_dir}/{model_identifier}.so"
    inner_name = f"{platform_dir}/{inner_library}"
    with zipfile.ZipFile(fmu_path) as zin:
        names = zin.namelist()
    if lib_name not in names:
        raise ValueError(f"{fmu_path}: no {lib_name} in the FMU")
    if inner_name in names:
        raise ValueError(f"{fmu_path}: the shim is already installed ({inner_name} exists)")


def replace_binary(
    fmu_path: Path,
    platform_dir: str,
    model_identifier: str,
    inner_library: str,
    compile_to: Callable[[Path], Path],
    rewrite: Optional[Dict[str, Callable[[bytes], bytes]]] = None,
    drop: Sequence[str] = (),
) -> None:
    """Install a shim into ``fmu_path`` (in place, atomically): ``<platform_dir>/<id>.so``
    becomes ``<platform_dir>/<inner_library>``, the shim that ``compile_to(dest)`` compiles takes
    its place, and ``<platform_dir>/libpython.txt`` names the running interpreter's libpython
    (omitted when none is found). Entries whose names start with one of ``drop`` are left out;
    the others are copied byte-identical, but for those named in ``rewrite`` (entry name ->
    function of its bytes)."""
    fmu_path = Path(fmu_path)
    rewrite = rewrite or {}
    lib_name = f"{platform_dir}/{model_identifier}.so"
    inner_name = f"{platform_dir}/{inner_library}"
    txt_name = f"{platform_dir}/{LIBPYTHON_TXT}"
    check_fmu(fmu_path, platform_dir, model_identifier, inner_library)

    libpython = find_libpython()
    fd, tmp_name = tempfile.mkstemp(prefix=f".{fmu_path.name}.", suffix=".tmp", dir=fmu_path.parent)
    os.close(fd)
    tmp = Path(tmp_name)
    try:
        with tempfile.TemporaryDirectory(prefix="tav_shim_") as build_dir:
            shim_so = compile_to(Path(build_dir) / f"{model_identifier}.so")
            with zipfile.ZipFile(fmu_path) as zin, zipfile.ZipFile(tmp, "w") as zout:
                for info in zin.infolist():
                    if info.filename == lib_name:
                        _copy_entry(zin, zout, info, rename=inner_name)
                        _write_file(zout, lib_name, shim_so.read_bytes(), template=info)
                        if libpython is not None:
                            _write_file(
                                zout, txt_name, (str(libpython) + "\n").encode(), template=None
                            )
                    elif info.filename == txt_name or info.filename.startswith(tuple(drop)):
                        continue  # replaced above, or left out
                    else:
                        _copy_entry(zin, zout, info, transform=rewrite.get(info.filename))
        shutil.copymode(fmu_path, tmp)
        os.replace(tmp, fmu_path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def _copy_entry(
    zin: zipfile.ZipFile,
    zout: zipfile.ZipFile,
    info: zipfile.ZipInfo,
    rename: Optional[str] = None,
    transform: Optional[Callable[[bytes], bytes]] = None,
) -> None:
    """Copy one entry; the stored bytes (and so the extracted file) are identical unless
    ``transform`` (a function of the bytes) is given."""
    data = zin.read(info)
    if transform is not None:
        data = transform(data)
    new_info = zipfile.ZipInfo(rename or info.filename, date_time=info.date_time)
    new_info.compress_type = info.compress_type
    new_info.external_attr = info.external_attr
    new_info.create_system = info.create_system
    new_info.comment = info.comment
    zout.writestr(new_info, data)


def _write_file(
    zout: zipfile.ZipFile, name: str, data: bytes, template: Optional[zipfile.ZipInfo]
) -> None:
    info = zipfile.ZipInfo(name, date_time=template.date_time if template else _now())
    info.compress_type = template.compress_type if template else zipfile.ZIP_DEFLATED
    info.external_attr = template.external_attr if template else (0o644 << 16)
    info.create_system = 3  # unix, so external_attr permissions apply
    zout.writestr(info, data)


def _now():
    import time

    return time.localtime(time.time())[:6]
