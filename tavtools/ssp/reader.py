"""Reading an SSP 1.0 package: the system its runners need (read_system), a checked copy for
the importers (checked_copy), the variables of the FMUs it packs (fmu_variables) and the units
of a run's table (table_units).

read_system checks the archive first (tavtools.archives); then the SSD and every parameter set
it binds, each against its SSP 1.0 schema (fmpy ships the schemas: fmpy.ssp.ssd.validate_tree),
each refusal naming the file; then fmpy's SSD reader (fmpy.ssp.ssd.read_ssd) gives the
components, connectors, connections and parameter values, and the checked bytes what that reader
leaves out: the type of each connector, the DefaultExperiment and the OSP FixedStepAlgorithm's
step size.
"""

from __future__ import annotations

import io
import math
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional, Union
from xml.etree import ElementTree as ET

from .. import archives
from ..limits import Limits
from .errors import SspError

PathLike = Union[str, Path]

SSD_NAME = "SystemStructure.ssd"
NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
    "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations",
    # OpenModelica's vendor annotations (OMSimulator writes and reads them with this prefix)
    "oms": "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd",
}
OSP_ANNOTATION = "com.opensimulationplatform"
#: OMSimulator learns a system's type and step only from this vendor annotation on the system
#: (ssd:System/ssd:Annotations/ssc:Annotation[@type]/oms:Annotations/oms:SimulationInformation/
#: oms:FixedStepMaster[@stepSize]); without it its SSP import fails ("[NewSystem] internal error")
OMS_ANNOTATION = "org.openmodelica"


def q(prefix: str, tag: str) -> str:
    """The ElementTree name of tag in the namespace of prefix (NS)."""
    return f"{{{NS[prefix]}}}{tag}"


@dataclass
class Component:
    """One FMU of the system. connectors: [(name, kind, type)] in SSD order; parameters:
    [(name, type, value text)] of its ParameterBindings; units: {variable: unit} from the FMU's
    modelDescription.xml."""

    source: str
    connectors: list
    parameters: list
    units: dict = field(default_factory=dict)


@dataclass
class System:
    """The parts of an SSP 1.0 package that the runners need. step_size is None when the SSD
    has no OSP FixedStepAlgorithm annotation; literal_prefixes: the SSD spells the prefixes
    ssd:, ssc:, ssv: literally (libcosim reads them so)."""

    name: str
    components: dict
    connections: list  # [(start element, start connector, end element, end connector)]
    system_parameters: list  # [(Component.variable, type, value text)]
    start_time: float
    stop_time: Optional[float]
    step_size: Optional[float]
    literal_prefixes: bool

    def recorded(self) -> list:
        """The recorded columns: every Real or Integer input/output connector, in SSD order:
        [(component, connector, type)]."""
        return [
            (comp, name, type_)
            for comp, c in self.components.items()
            for name, kind, type_ in c.connectors
            if kind in ("input", "output") and type_ in ("Real", "Integer")
        ]

    def kinds(self, columns: list) -> list:
        """The kind (input, output) of each recorded column."""
        kinds = {
            (comp, name): kind
            for comp, c in self.components.items()
            for name, kind, _ in c.connectors
        }
        return [kinds[(comp, name)] for comp, name, _ in columns]


def fmu_variables(fmu: Union[PathLike, bytes], label: str, limits: Optional[Limits] = None) -> dict:
    """{name: (type, causality, unit, (min, max))} from an FMU's modelDescription.xml (a file,
    or the bytes of an FMU inside a package), the FMU checked as an untrusted archive first;
    min and max are text, or None where the variable and its declared type give none."""
    source = io.BytesIO(fmu) if isinstance(fmu, bytes) else fmu
    try:
        with archives.open_zip(source, label, limits) as z:
            entries = dict((norm, info) for info, norm in archives.check(z, label, limits))
            if "modelDescription.xml" not in entries:
                raise SspError(f"{label}: not an FMU (no modelDescription.xml at its root)")
            root = ET.fromstring(archives.read_entry(z, entries["modelDescription.xml"], label))
    except ET.ParseError as e:
        raise SspError(f"{label}: modelDescription.xml is not well-formed XML ({e})") from None
    except archives.ArchiveError as e:
        raise SspError(str(e)) from None
    units, bounds = {}, {}
    for tdef in root.iter("SimpleType"):
        for t in tdef:
            if t.get("unit"):
                units[tdef.get("name")] = t.get("unit")
            bounds[tdef.get("name")] = (t.get("min"), t.get("max"))
    out = {}
    variables = root.find("ModelVariables")
    if variables is None:
        raise SspError(f"{label}: modelDescription.xml has no ModelVariables")
    for sv in variables:
        if len(sv) == 0:
            raise SspError(f"{label}: variable {sv.get('name')!r} has no type element")
        t = sv[0]
        declared = bounds.get(t.get("declaredType"), (None, None))
        out[sv.get("name")] = (
            t.tag,
            sv.get("causality", "local"),
            t.get("unit") or units.get(t.get("declaredType")),
            (t.get("min", declared[0]), t.get("max", declared[1])),
        )
    return out


def _number(text: Optional[str], what: str, label: PathLike) -> float:
    try:
        return float(text)
    except (TypeError, ValueError):
        raise SspError(f"{label}: {SSD_NAME}: {what} = {text!r} is not a number") from None


def read_system(
    ssp: PathLike, label: Optional[PathLike] = None, limits: Optional[Limits] = None
) -> System:
    """The system of an SSP 1.0 package, checked; raises SspError. The archive is checked
    (tavtools.archives) before anything reads it; give the importers a checked_copy."""
    ssp = Path(ssp)
    label = label or ssp
    if not ssp.is_file():
        raise SspError(f"{label}: no such file")
    try:
        z = archives.open_zip(ssp, str(label), limits)
    except archives.ArchiveError as e:
        raise SspError(str(e)) from None
    with z:
        try:
            checked = {norm: info for info, norm in archives.check(z, str(label), limits)}
        except archives.ArchiveError as e:
            raise SspError(str(e)) from None
        names = set(checked)  # normalised: a reference is looked up by its normal form too

        def read(name):
            try:
                return archives.read_entry(z, checked[archives.entry_name(name)], str(label))
            except archives.ArchiveError as e:
                raise SspError(str(e)) from None

        if SSD_NAME not in names:
            raise SspError(f"{label}: not an SSP package (no {SSD_NAME} at its root)")
        raw = read(SSD_NAME)
        root = _parse(raw, SSD_NAME, label, "SystemStructureDescription.xsd")
        if root.tag != q("ssd", "SystemStructureDescription"):
            raise SspError(f"{label}: {SSD_NAME} is not an SSP 1.0 system structure description")
        element = root.find("ssd:System", NS)
        if element is None:
            raise SspError(f"{label}: {SSD_NAME} has no ssd:System")
        types = {}
        for c in element.findall("ssd:Elements/ssd:Component", NS):
            name, source = c.get("name"), c.get("source")
            if source is None or archives.entry_name(source) not in names:
                raise SspError(f"{label}: component {name!r}: {source!r} is not in the package")
            _check_bindings(c, names, read, label, f"component {name!r}")
            for con in c.findall("ssd:Connectors/ssd:Connector", NS):
                typed = [t for t in con if t.tag.startswith(f"{{{NS['ssc']}}}")]
                types[name, con.get("name")] = typed[0].tag.split("}")[1] if typed else None
        _check_bindings(element, names, read, label, "the system")
        start, stop, step = _experiment_of(root, label)
        fmus = {
            archives.entry_name(c.get("source")): read(c.get("source"))
            for c in element.findall("ssd:Elements/ssd:Component", NS)
        }
    ssd = _fmpy_ssd(ssp, label)
    components = {}
    for e in ssd.system.elements:
        if not hasattr(e, "source"):  # a signal dictionary reference or a sub-system
            continue
        units = {
            n: u
            for n, (_, _, u, _) in fmu_variables(
                fmus[archives.entry_name(e.source)], f"{label}: {e.source}", limits
            ).items()
        }
        components[e.name] = Component(
            source=e.source,
            connectors=[(c.name, c.kind, types.get((e.name, c.name))) for c in e.connectors],
            parameters=_values(e),
            units=units,
        )
    system = System(
        name=ssd.system.name,
        components=components,
        connections=[
            (c.startElement, c.startConnector, c.endElement, c.endConnector)
            for c in ssd.system.connections
        ],
        system_parameters=_values(ssd.system),
        start_time=start,
        stop_time=stop,
        step_size=step,
        literal_prefixes=b"<ssd:SystemStructureDescription" in raw,
    )
    _agree(system, label)
    if not system.components:
        raise SspError(f"{label}: the system has no components")
    return system


def _parse(data: bytes, name: str, label: PathLike, schema: str) -> ET.Element:
    """The element tree of one of the package's XML files, checked against its SSP 1.0 schema
    (fmpy's copy of the schemas and its validate_tree)."""
    from fmpy.ssp.ssd import validate_tree
    from lxml import etree

    try:
        root = ET.fromstring(data)
    except ET.ParseError as e:
        raise SspError(f"{label}: {name} is not well-formed XML ({e})") from None
    try:
        validate_tree(etree.fromstring(data), schema)
    except Exception as e:  # fmpy raises a bare Exception holding the schema's error log
        errors = [x.strip() for x in str(e).splitlines()[1:] if x.strip()]
        raise SspError(
            f"{label}: {name} does not follow the SSP 1.0 schema ({errors[0] if errors else e})"
        ) from None
    return root


def _check_bindings(element: ET.Element, names: set, read, label: PathLike, owner: str) -> None:
    """Every parameter set an element binds is in the package and well-formed XML."""
    for b in element.findall("ssd:ParameterBindings/ssd:ParameterBinding", NS):
        src = b.get("source")
        if src is None:
            continue
        if archives.entry_name(src) not in names:
            raise SspError(f"{label}: {owner}: parameter values {src!r} are not in the package")
        _parse(read(src), src, label, "SystemStructureParameterValues.xsd")


def _experiment_of(root: ET.Element, label: PathLike) -> tuple:
    """(startTime, stopTime or None, OSP baseStepSize or None) of the DefaultExperiment."""
    de = root.find("ssd:DefaultExperiment", NS)
    if de is None:
        return 0.0, None, None
    start = _number(de.get("startTime", 0.0), "startTime", label)
    stop = _number(de.get("stopTime"), "stopTime", label) if de.get("stopTime") else None
    step = None
    for a in de.findall("ssd:Annotations/ssc:Annotation", NS):
        if a.get("type") == OSP_ANNOTATION:
            f = a.find("osp:Algorithm/osp:FixedStepAlgorithm", NS)
            if f is not None and f.get("baseStepSize"):
                step = _number(f.get("baseStepSize"), "baseStepSize", label)
    oms = _oms_step(root, label)
    if step is not None and oms is not None and oms != step:
        raise SspError(
            f"{label}: the OSP annotation's baseStepSize = {step!r} and OMSimulator's "
            f"oms:FixedStepMaster stepSize = {oms!r} differ: a package must give one step"
        )
    return start, stop, step if step is not None else oms


def _oms_step(root: ET.Element, label: PathLike):
    """The stepSize of OMSimulator's annotation on the system (OMS_ANNOTATION), or None."""
    path = "ssd:System/ssd:Annotations/ssc:Annotation"
    for a in root.findall(path, NS):
        if a.get("type") == OMS_ANNOTATION:
            f = a.find("oms:Annotations/oms:SimulationInformation/oms:FixedStepMaster", NS)
            if f is not None and f.get("stepSize"):
                return _number(f.get("stepSize"), "stepSize", label)
    return None


def _fmpy_ssd(ssp: Path, label: PathLike):
    """fmpy's reading of the SSD and the parameter sets it binds (validated already)."""
    from fmpy.ssp.ssd import read_ssd

    try:
        return read_ssd(str(ssp), validate=False)
    except Exception as e:
        msg = " ".join(str(e).split()) or type(e).__name__
        raise SspError(f"{label}: fmpy cannot read {SSD_NAME} ({msg})") from None


def _values(element) -> list:
    """[(name, type, value text)] of the parameter sets an fmpy element binds."""
    return [
        (p.name, p.type, p.value)
        for binding in element.parameterBindings
        for pset in binding.parameterValues
        for p in pset.parameters
    ]


def _agree(system: System, label: PathLike) -> None:
    """The system-level set and the component bindings must give the same values."""
    bound = {
        f"{comp}.{n}": (t, v) for comp, c in system.components.items() for n, t, v in c.parameters
    }
    for name, type_, value in system.system_parameters:
        if name in bound and bound[name] != (type_, value):
            raise SspError(
                f"{label}: the system parameter set gives {name} = {value!r} but "
                f"the component's binding {bound[name][1]!r}"
            )


def checked_copy(ssp: PathLike, folder: PathLike, limits: Optional[Limits] = None) -> Path:
    """A checked copy of the package at ssp in folder (tavtools.archives.repack; the FMUs in
    it are checked and re-packed too). Returns the copy's path."""
    ssp, folder = Path(ssp), Path(folder)
    if ssp.is_dir():
        raise SspError(f"{ssp}: is a folder; give the .ssp file")
    if not ssp.is_file():
        raise SspError(f"{ssp}: no such file")
    if not zipfile.is_zipfile(ssp):
        raise SspError(f"{ssp}: not an SSP package (not a zip file)")

    def inner(name, data):
        if not name.lower().endswith(".fmu"):
            return data
        src, out = folder / "inner.fmu", folder / "inner.checked.fmu"
        src.write_bytes(data)
        try:
            archives.repack(src, out, f"{ssp}: {name}", limits)
            return out.read_bytes()
        finally:
            for f in (src, out):
                f.unlink(missing_ok=True)

    copy = folder / "checked.ssp"
    try:
        return archives.repack(ssp, copy, str(ssp), limits, inner=inner)
    except archives.ArchiveError as e:
        raise SspError(str(e)) from None


def experiment(
    system: System,
    stop_time: Optional[float] = None,
    step_size: Optional[float] = None,
    limits: Optional[Limits] = None,
) -> tuple:
    """(start, stop, step size, number of steps) of a run: the SSD's default experiment unless
    stop_time / step_size are given; checked against the bound `steps`."""
    start = system.start_time
    stop = stop_time if stop_time is not None else system.stop_time
    h = step_size if step_size is not None else system.step_size
    if stop is None:
        raise SspError("no stop time: the SSD's DefaultExperiment has none; give --stop-time")
    if h is None:
        raise SspError(
            "no step size: the SSD has no osp:FixedStepAlgorithm baseStepSize "
            "annotation; give --step-size"
        )
    if not (math.isfinite(h) and math.isfinite(stop) and h > 0 and stop > start):
        raise SspError(
            f"need stop time > start time ({stop!r} > {start!r}) and a finite step size > 0 ({h!r})"
        )
    (limits or Limits()).check(
        "steps", (stop - start) / h, "communication steps ((stop - start) / step size)"
    )
    n = round((stop - start) / h)
    if abs(n * h - (stop - start)) > 1e-9 * h:
        raise SspError(
            f"the stop time {stop!r} is not a whole number of steps {h!r} after "
            f"the start time {start!r}"
        )
    return start, stop, h, n


def table_units(system: System) -> dict:
    """{column: unit} of a run's table: each connector's unit from its FMU's modelDescription
    (tavtools.tables' convention); time in the components' time unit (tau with TAV planet 0)."""
    out = {}
    planet = {
        n: v
        for n, _, v in (system.components["TAV"].parameters if "TAV" in system.components else [])
    }
    out["time"] = "1" if planet.get("planet", "0") == "0" else "s"
    for comp, c in system.components.items():
        for name, _, type_ in c.connectors:
            out[f"{comp}.{name}"] = c.units.get(name) or (
                "code" if type_ == "Integer" else out["time"] if "time" in name else None
            )
    return out
