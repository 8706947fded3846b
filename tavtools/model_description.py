"""An FMU's model description as the `tav` commands read it: fmpy's ModelDescription of a .fmu
file (checked as an untrusted archive first, tavtools.archives) or of an extracted FMU folder,
its variables by name and causality, the units of a simulation table, and `tav info`'s text."""

from __future__ import annotations

import hashlib
import io
import zipfile
from pathlib import Path
from typing import Any, Optional, Sequence, Union

from .limits import Limits

PathLike = Union[str, Path]

#: FMI types set as integers / floats (FMI 2.0 names and the FMI 3.0 ones of TAV.fmu)
INTEGER_TYPES = ("Integer", "Int64", "Int32", "Enumeration")
REAL_TYPES = ("Real", "Float64")


class ModelDescriptionError(ValueError):
    """A modelDescription.xml that fmpy cannot read: one line naming the FMU."""


def checked_source(fmu: PathLike, limits: Optional[Limits] = None) -> Any:
    """The FMU as fmpy may read it: an extracted FMU folder's path, or a .fmu file's bytes
    (io.BytesIO), read once with a bound and checked as an untrusted archive, so that what is
    parsed is what was checked (the path is not opened again, where it could have changed)."""
    from . import archives

    path = Path(fmu)
    if not path.exists():
        raise FileNotFoundError(f"FMU {str(fmu)!r} not found (build it with `tav build`)")
    if path.is_dir():
        if not (path / "modelDescription.xml").is_file():
            raise FileNotFoundError(f"FMU folder {str(fmu)!r} has no modelDescription.xml")
        return str(path)
    source = io.BytesIO(archives.read_bounded(path, f"FMU {fmu}", limits))
    with archives.open_zip(source, f"FMU {fmu}", limits) as z:
        archives.check(z, f"FMU {fmu}", limits)
        if "modelDescription.xml" not in z.namelist():
            raise archives.ArchiveError(
                f"FMU {fmu}: not an FMU (no modelDescription.xml at its root)"
            )
    source.seek(0)
    return source


def read_model_description(
    fmu: PathLike, limits: Optional[Limits] = None, source: Any = None
) -> Any:
    """fmpy's ModelDescription of a .fmu file (checked as an untrusted archive first) or an
    extracted FMU directory; every error names the file. source is what
    :func:`checked_source` gave for fmu, when the caller has it already."""
    from fmpy import read_model_description as fmpy_read

    if source is None:
        source = checked_source(fmu, limits)
    elif hasattr(source, "seek"):
        source.seek(0)
    try:
        return fmpy_read(source)
    except Exception as e:  # lxml and fmpy's own checks: say which file
        msg = " ".join(str(e).split()) or type(e).__name__
        raise ModelDescriptionError(
            f"FMU {fmu}: modelDescription.xml is not valid ({msg})"
        ) from None


def _indexed(md: Any) -> dict:
    """The lookups below, made once per model description (a sweep asks them per point); kept
    on the description itself, keyed by the variables' list so that a changed list is seen."""
    cached = getattr(md, "_tav_index", None)
    if cached is None or cached[0] is not md.modelVariables or cached[1] != len(md.modelVariables):
        index = {
            "variables": {v.name: v for v in md.modelVariables},
            "inputs": [v.name for v in md.modelVariables if v.causality == "input"],
            "outputs": [v.name for v in md.modelVariables if v.causality == "output"],
        }
        cached = (md.modelVariables, len(md.modelVariables), index)
        try:
            md._tav_index = cached
        except AttributeError:  # a description that takes no attribute: no cache
            pass
    return cached[2]


def variables(md: Any) -> dict:
    """{name: fmpy ScalarVariable} of the model description (do not change it)."""
    return _indexed(md)["variables"]


def input_names(md: Any) -> list:
    return list(_indexed(md)["inputs"])


def output_names(md: Any) -> list:
    return list(_indexed(md)["outputs"])


def table_units(md: Any, planet: int) -> dict:
    """{column: unit} of a simulation table: the FMU's units; time and event_time in the FMU's
    time unit (s in planet mode, 1 = tau otherwise); the event code has none."""
    out = {}
    for v in md.modelVariables:
        u = v.unit or (v.declaredType.unit if v.declaredType is not None else None)
        out[v.name] = u or ("1" if v.type in REAL_TYPES else "code" if v.name == "event" else None)
    out["time"] = out["event_time"] = "s" if planet else "1"
    return out


def binary_folders(source: Any) -> list:
    """["linux64: TAV.so", "darwin64: TAV.dylib (x86_64, arm64)", ...]: each binaries/ folder of
    an FMU (a checked zip's file object) with its files, a Mach-O's architectures read from its
    header (bounded: the archive was checked before)."""
    from .macho import architectures

    out = {}
    with zipfile.ZipFile(source) as z:
        for info in z.infolist():
            parts = info.filename.split("/")
            if len(parts) != 3 or parts[0] != "binaries" or not parts[2]:
                continue
            text = parts[2]
            if text.endswith(".dylib"):
                with z.open(info) as f:
                    archs = architectures(f.read(4096))
                if archs:
                    text += f" ({', '.join(archs)})"
            out.setdefault(parts[1], []).append(text)
    return [f"{folder}: {', '.join(files)}" for folder, files in sorted(out.items())]


def info_lines(
    fmu: PathLike, causalities: Optional[Sequence[str]] = None, limits: Optional[Limits] = None
) -> list:
    """`fmpy info`-like text: the model, its default experiment, the variables and limits."""
    from fmpy import supported_platforms

    source = checked_source(fmu, limits)
    md = read_model_description(fmu, limits, source)
    if hasattr(source, "seek"):
        source.seek(0)
    platforms = supported_platforms(source) if hasattr(source, "seek") else ["(extracted)"]
    binaries, digest = [], "(an extracted folder)"
    if hasattr(source, "seek"):
        source.seek(0)
        binaries = binary_folders(source)
        digest = hashlib.sha256(source.getvalue()).hexdigest()
        source.seek(0)
    de = md.defaultExperiment
    kinds = [k for k in ("coSimulation", "modelExchange") if getattr(md, k) is not None]
    lines = ["", "Model Info", ""]
    for k, v in (
        ("FMI Version", md.fmiVersion),
        (
            "FMI Type",
            ", ".join("Co-Simulation" if k == "coSimulation" else "Model Exchange" for k in kinds),
        ),
        ("Model Name", md.modelName),
        ("Description", md.description),
        (
            "Platforms",
            ", ".join(platforms),
        ),
        ("Binaries", "; ".join(binaries) or "none"),
        ("SHA-256", digest),
        ("Variables", len(md.modelVariables)),
        ("Generation Tool", md.generationTool),
        ("Generation Date", md.generationDateAndTime),
    ):
        lines.append(f"  {k:<18} {v}")
    if de is not None:
        lines += ["", "Default Experiment", ""]
        for k, v in (
            ("Start Time", de.startTime),
            ("Stop Time", de.stopTime),
            ("Step Size", de.stepSize),
            ("Tolerance", de.tolerance),
        ):
            if v is not None:
                lines.append(f"  {k:<18} {v}")
    vs = [v for v in md.modelVariables if not causalities or v.causality in causalities]
    lines += ["", f"Variables ({', '.join(causalities) if causalities else 'all'})", ""]
    rows = [("Name", "Causality", "Type", "Start", "Unit", "Min", "Max", "Description")]
    for v in vs:
        rows.append(
            (
                v.name,
                v.causality,
                v.type,
                "" if v.start is None else str(v.start),
                v.unit or "",
                "" if v.min is None else str(v.min),
                "" if v.max is None else str(v.max),
                v.description or "",
            )
        )
    widths = [max(len(r[i]) for r in rows) for i in range(7)]
    for r in rows:
        lines.append("  " + "  ".join(f"{c:<{w}}" for c, w in zip(r[:7], widths)) + "  " + r[7])
    return lines
