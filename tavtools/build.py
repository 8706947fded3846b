"""Build build/TAV.fmu from fmu_src/ with pythonfmu, bundling tavmodel and tavfmi as project
files."""

import shutil
import sys
import tempfile
from pathlib import Path

import fmu_src
import tavfmi
import tavmodel
from fmu_native.generate.documentation import variable_rows

from . import paths

FMU_SRC = Path(fmu_src.__file__).resolve().parent
TAVMODEL = Path(tavmodel.__file__).resolve().parent
#: the FMI layer both Python FMUs share (bundled into each under its own, unique name)
TAVFMI = Path(tavfmi.__file__).resolve().parent
DEFAULT_FMU = paths.TAV_FMU
#: FmuBuilder.build_FMU capability flags of the pythonfmu (FMI 2.0) FMUs
PYTHONFMU_OPTIONS = dict(
    canGetAndSetFMUstate=True,
    canSerializeFMUstate=True,
    needsExecutionTool=True,
    canHandleVariableCommunicationStepSize=True,
)


#: The modules of fmu_src that every Python FMU bundles, as the package fmu_src beside tavmodel
#: and tavfmi: all of them in each, since FMUs run in one process share one interpreter and its
#: module cache, so the first FMU's fmu_src serves every later one (TAV.fmu's FMI 2.0 and 3.0
#: and Propulsion.fmu in one master). The entry scripts stay top-level files, as the builders
#: require.
FMU_SRC_MODULES = (
    "__init__.py",
    "interface.py",
    "tav_logic.py",
    "tav_slave.py",
    "tav3_slave.py",
    "propulsion_slave.py",
)


def _interface():
    from fmu_src import interface

    return interface


def documentation_html():
    """documentation/index.html, generated from the same variable table as the XML."""
    body = (FMU_SRC / "documentation.html").read_text()
    return body.replace("<!--VARIABLES-->", variable_rows(_interface().VARIABLES))


#: how TAV's status shims are built: fmi2LastSuccessfulTime / lastSuccessfulTime after a stop
#: is the event_time output, and the model-validity note (theta beyond 0.2 rad, logged with
#: status Warning) does not raise any return status (docs/importers.md)
TAV_SHIM_OPTIONS = dict(stop_time_variable="event_time", warnings_are_notes=True)


def build_tav(dest=DEFAULT_FMU, shim=True):
    """Write TAV.fmu to dest and return its path."""
    return build_fmu(FMU_SRC / "tav_fmu.py", "TAV", dest, shim=shim)


def build_fmu(entry_script, model_identifier, dest, extra_files=(), shim=True):
    """Build a pythonfmu FMU on TAV's FMI layer (tavmodel, tavfmi and fmu_src bundled)."""
    from pythonfmu.builder import FmuBuilder

    from .shim import install_shim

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


def run_fmu_builder(
    builder, entry_script, dest, project_files, documentation, install=None, **options
):
    """Build an FMU with ``builder`` (pythonfmu's or pythonfmu3's FmuBuilder) from
    ``entry_script`` and ``project_files``, with the text ``documentation`` as
    documentation/index.html and the builder's ``options``; on Linux ``install(fmu_path)`` (if
    given) then installs the status shim. The package fmu_src (FMU_SRC_MODULES) is bundled
    beside ``project_files``. Writes the FMU to ``dest`` and returns ``dest``."""
    dest = Path(dest)
    dest.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="tav_build_") as tmp:
        tmp = Path(tmp)
        package = tmp / "package" / "fmu_src"
        package.mkdir(parents=True)
        for name in FMU_SRC_MODULES:
            shutil.copy2(FMU_SRC / name, package / name)
        project_files = [*project_files, package]
        doc = tmp / "documentation"
        doc.mkdir()
        (doc / "index.html").write_text(documentation)
        out = tmp / "out"
        fmu = builder.build_FMU(
            Path(entry_script),
            dest=out,
            project_files=project_files,
            documentation_folder=doc,
            **options,
        )
        if install is not None and sys.platform.startswith("linux"):
            install(Path(fmu))
        from .reproducible import normalize_fmu
        from .tables import atomic

        normalize_fmu(Path(fmu))
        with atomic(dest) as tmp_dest:
            shutil.copyfile(fmu, tmp_dest)
    return dest
