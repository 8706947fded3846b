"""The BoostGlide SSP 1.0 package (TAV.fmu + Propulsion.fmu): its definition and build_ssp,
which writes it (`tav ssp build`). The FMUs are checked as untrusted archives before they are
read or packed."""

from __future__ import annotations

import math
import zipfile
from pathlib import Path
from typing import Optional, Union
from xml.etree import ElementTree as ET

from .. import archives, paths
from ..limits import Limits
from ..tables import atomic
from .errors import SspError
from .reader import NS, OMS_ANNOTATION, OSP_ANNOTATION, SSD_NAME, fmu_variables, q

PathLike = Union[str, Path]

SYSTEM_NAME = "BoostGlide"
DEFAULT_SSP = paths.SSP
DEFAULT_TAV = paths.TAV_FMU
DEFAULT_PROPULSION = paths.PROPULSION_FMU
#: tav ssp build --native: the native C TAV.fmu (tav build --native) and its own package
DEFAULT_NATIVE_TAV = paths.NATIVE_FMU
DEFAULT_NATIVE_SSP = paths.NATIVE_SSP
#: the name of every parameter set of the package (component-level and system-level)
PARAMETER_SET = SYSTEM_NAME
SYSTEM_SSV = f"resources/{SYSTEM_NAME}.ssv"

#: the default experiment: time is tau (TAV planet = 0). The mission's answer is first order in
#: the step (Propulsion finds its burnout at a communication point): 1/1000, a whole number of
#: nanoseconds for libcosim, puts it within 0.07 % of the converged one in libcosim, fmpy and
#: OMSimulator (4 % at 1/16; docs/ssp.md has the table)
EXPERIMENT = {"startTime": 0.0, "stopTime": 16.0, "stepSize": 0.001}

#: components: name -> (FMU file name, [(connector, kind)]). Inputs must all be connected
#: (fmpy's master feeds every input connector from a connection); outputs that are not
#: connected are there to be recorded.
COMPONENTS = {
    "TAV": (
        "TAV.fmu",
        [
            ("eta", "input"),
            ("upsilon", "output"),
            ("mass_ratio", "output"),
            ("Delta", "output"),
            ("mu", "output"),
            ("theta", "output"),
            ("load_factor", "output"),
            ("tau", "output"),
            ("event", "output"),
        ],
    ),
    "Propulsion": (
        "Propulsion.fmu",
        [
            ("mass_ratio", "input"),
            ("upsilon", "input"),
            ("eta", "output"),
            ("cutoff", "output"),
            ("cutoff_time", "output"),
        ],
    ),
}
CONNECTIONS = [
    ("Propulsion", "eta", "TAV", "eta"),
    ("TAV", "mass_ratio", "Propulsion", "mass_ratio"),
    ("TAV", "upsilon", "Propulsion", "upsilon"),
]

#: the parameter values (.ssv): a non-dimensional boost from upsilon 5 at L/D = 2 with a
#: constant-thrust engine (eta_0 = 0.8, i_sp = 10: eta rises as mass burns) that burns out when
#: 40 % of the mass is gone (tau ~ 5; or cuts off at the target speed upsilon = 15, if reached
#: first), then a glide
PARAMETERS = {
    "TAV": {
        "planet": 0,
        "dynamics": 1,
        "upsilon_0": 5.0,
        "upsilon_o": 19.4,
        "i_sp": 10.0,
        "Lambda": 2.0,
    },
    "Propulsion": {"eta_0": 0.8, "burnout_mass_ratio": 0.6, "upsilon_cutoff": 15.0},
}

for _prefix, _uri in NS.items():  # the literal prefixes libcosim reads
    ET.register_namespace(_prefix, _uri)


def _format_value(type_, value, bounds=(None, None)):
    """The .ssv text of value, checked against the FMU's type and its (min, max) texts."""
    if type_ in ("Real", "Integer"):
        x = float(value)
        if not math.isfinite(x):
            raise SspError(f"value {value!r} is not a finite number")
        if type_ == "Integer" and x != int(x):
            raise SspError(f"value {value!r} is not an integer")
        lo, hi = bounds
        if not (lo is None or float(lo) <= x) or not (hi is None or x <= float(hi)):
            raise SspError(
                f"outside the FMU's range "
                f"[{'-inf' if lo is None else lo}, {'inf' if hi is None else hi}]"
            )
        return repr(x) if type_ == "Real" else str(int(x))
    if type_ == "Boolean":
        return "true" if str(value).lower() in ("1", "true") else "false"
    return str(value)


def _ssv(name: str, values: dict, variables: dict, prefix: str = "") -> ET.Element:
    """A parameter set named PARAMETER_SET: values {variable: value} of the component `name`;
    with prefix "name." the names are the system-level ones."""
    root = ET.Element(q("ssv", "ParameterSet"), {"version": "1.0", "name": PARAMETER_SET})
    params = ET.SubElement(root, q("ssv", "Parameters"))
    for var, value in values.items():
        if var not in variables:
            raise SspError(f"{name} has no variable {var!r}")
        type_, causality, _, bounds = variables[var]
        if causality not in ("parameter", "input"):
            raise SspError(f"{name}.{var} is an {causality}, not a parameter or input")
        try:
            text = _format_value(type_, value, bounds)
        except (TypeError, ValueError, SspError) as e:
            raise SspError(f"{name}.{var} = {value!r}: {e}") from None
        p = ET.SubElement(params, q("ssv", "Parameter"), {"name": prefix + var})
        ET.SubElement(p, q("ssv", type_), {"value": text})
    return root


def _system_ssv(values: dict, variables: dict) -> ET.Element:
    """One system-level set: every component's values, named "Component.variable"."""
    root = None
    for comp in COMPONENTS:
        part = _ssv(comp, values[comp], variables[comp], prefix=f"{comp}.")
        if root is None:
            root = part
        else:
            root.find("ssv:Parameters", NS).extend(part.find("ssv:Parameters", NS))
    return root


def _ssd(experiment: dict, variables: dict) -> ET.Element:
    root = ET.Element(
        q("ssd", "SystemStructureDescription"),
        {
            "version": "1.0",
            "name": SYSTEM_NAME,
            "description": "TAV.fmu boost to a glide, thrust from Propulsion.fmu",
            "generationTool": "tavmodel (tav ssp build)",
        },
    )
    system = ET.SubElement(root, q("ssd", "System"), {"name": SYSTEM_NAME})
    bindings = ET.SubElement(system, q("ssd", "ParameterBindings"))
    ET.SubElement(
        bindings,
        q("ssd", "ParameterBinding"),
        {"source": SYSTEM_SSV, "type": "application/x-ssp-parameter-set"},
    )
    elements = ET.SubElement(system, q("ssd", "Elements"))
    for comp, (fmu_name, connectors) in COMPONENTS.items():
        c = ET.SubElement(
            elements,
            q("ssd", "Component"),
            {
                "name": comp,
                "source": f"resources/{fmu_name}",
                "type": "application/x-fmu-sharedlibrary",
            },
        )
        cs = ET.SubElement(c, q("ssd", "Connectors"))
        for name, kind in connectors:
            if name not in variables[comp]:
                raise SspError(f"{fmu_name} has no variable {name!r}")
            type_, causality, _, _ = variables[comp][name]
            if causality != kind:
                raise SspError(f"{comp}.{name} is an {causality} in {fmu_name}, not an {kind}")
            con = ET.SubElement(cs, q("ssd", "Connector"), {"name": name, "kind": kind})
            ET.SubElement(con, q("ssc", type_))
        bindings = ET.SubElement(c, q("ssd", "ParameterBindings"))
        ET.SubElement(
            bindings,
            q("ssd", "ParameterBinding"),
            {"source": f"resources/{comp}.ssv", "type": "application/x-ssp-parameter-set"},
        )
    connections = ET.SubElement(system, q("ssd", "Connections"))
    for a, ac, b, bc in CONNECTIONS:
        ET.SubElement(
            connections,
            q("ssd", "Connection"),
            {"startElement": a, "startConnector": ac, "endElement": b, "endConnector": bc},
        )
    # OMSimulator's own annotation of the system (the last child, where the schema puts
    # Annotations): its fixed-step master at the package's step (reader.OMS_ANNOTATION)
    oms = ET.SubElement(
        ET.SubElement(system, q("ssd", "Annotations")),
        q("ssc", "Annotation"),
        {"type": OMS_ANNOTATION},
    )
    info = ET.SubElement(
        ET.SubElement(oms, q("oms", "Annotations")), q("oms", "SimulationInformation")
    )
    ET.SubElement(
        info,
        q("oms", "FixedStepMaster"),
        {"description": "oms-ma", "stepSize": repr(float(experiment["stepSize"]))},
    )
    de = ET.SubElement(
        root,
        q("ssd", "DefaultExperiment"),
        {
            "startTime": repr(float(experiment["startTime"])),
            "stopTime": repr(float(experiment["stopTime"])),
        },
    )
    annotations = ET.SubElement(de, q("ssd", "Annotations"))
    annotation = ET.SubElement(annotations, q("ssc", "Annotation"), {"type": OSP_ANNOTATION})
    algorithm = ET.SubElement(annotation, q("osp", "Algorithm"))
    ET.SubElement(
        algorithm,
        q("osp", "FixedStepAlgorithm"),
        {"baseStepSize": repr(float(experiment["stepSize"]))},
    )
    return root


def _xml_bytes(root):
    ET.indent(root)
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True) + b"\n"


def _check_experiment(experiment):
    start, stop, h = (float(experiment[k]) for k in ("startTime", "stopTime", "stepSize"))
    if not all(math.isfinite(x) for x in (start, stop, h)) or not (h > 0 and stop > start):
        raise SspError(f"experiment {experiment}: need startTime < stopTime and stepSize > 0")
    for name, x in (("startTime", start), ("stopTime", stop), ("stepSize", h)):
        if round(x * 1e9) != x * 1e9:
            raise SspError(
                f"{name} = {x!r} is not a whole number of nanoseconds (libcosim "
                f"counts time in integer ns)"
            )


def build_ssp(
    dest: PathLike = DEFAULT_SSP,
    tav_fmu: PathLike = DEFAULT_TAV,
    propulsion_fmu: PathLike = DEFAULT_PROPULSION,
    parameters: Optional[dict] = None,
    experiment: Optional[dict] = None,
    limits: Optional[Limits] = None,
) -> Path:
    """Write the BoostGlide SSP package to dest (atomically) and return its path. The FMUs are
    checked as untrusted archives before they are packed.

    parameters: {"Component": {"name": value}} merged over PARAMETERS; experiment: keys of
    EXPERIMENT to override."""
    dest = Path(dest)
    values = {comp: dict(p) for comp, p in PARAMETERS.items()}
    for comp, p in (parameters or {}).items():
        if comp not in COMPONENTS:
            raise SspError(f"no component {comp!r} (components: {', '.join(COMPONENTS)})")
        values[comp].update(p)
    exp = dict(EXPERIMENT, **(experiment or {}))
    _check_experiment(exp)
    fmus = {}  # the bytes read once: those checked are those packed
    for comp, path in (("TAV", Path(tav_fmu)), ("Propulsion", Path(propulsion_fmu))):
        try:
            fmus[comp] = archives.read_bounded(path, f"FMU {path}", limits)
        except archives.ArchiveError as e:
            raise SspError(str(e)) from None
    variables = {
        comp: fmu_variables(blob, f"FMU {path}", limits)
        for (comp, blob), path in zip(fmus.items(), (tav_fmu, propulsion_fmu))
    }
    entries = {SSD_NAME: _xml_bytes(_ssd(exp, variables))}
    for comp in COMPONENTS:
        entries[f"resources/{comp}.ssv"] = _xml_bytes(_ssv(comp, values[comp], variables[comp]))
    entries[SYSTEM_SSV] = _xml_bytes(_system_ssv(values, variables))
    with atomic(dest) as tmp:
        with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
            for name, data in entries.items():
                z.writestr(name, data)
            for comp, blob in fmus.items():
                z.writestr(f"resources/{COMPONENTS[comp][0]}", blob)
    return dest
