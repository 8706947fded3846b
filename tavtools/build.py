"""What every Python FMU's build shares (build_fmi2.py, build_fmi3.py, build_propulsion.py): the
packages it bundles (tavmodel, tavfmi and fmu_src), its documentation page, and the call of the
builder (pythonfmu's or pythonfmu3's) that writes it and installs the status shim."""

import shutil
import sys
import tempfile
from pathlib import Path

import fmu_src
import tavfmi
import tavmodel
from fmu_native.generate.documentation import variable_rows

FMU_SRC = Path(fmu_src.__file__).resolve().parent
TAVMODEL = Path(tavmodel.__file__).resolve().parent
#: the FMI layer both Python FMUs share (bundled into each under its own, unique name)
TAVFMI = Path(tavfmi.__file__).resolve().parent


#: The modules of fmu_src that every Python FMU bundles, as the package fmu_src beside tavmodel
#: and tavfmi: all of them in each, since FMUs run in one process share one interpreter and its
#: module cache, so the first FMU's fmu_src serves every later one (TAV.fmu's FMI 2.0 and 3.0
#: and Propulsion.fmu in one master). The entry scripts stay top-level files, as the builders
#: require.
FMU_SRC_MODULES = (
    "__init__.py",
    "interface.py",
    "tav_logic.py",
    "tav_slave_fmi2.py",
    "tav_slave_fmi3.py",
    "propulsion_slave_fmi2.py",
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
