"""modelDescription.xml (FMI 2.0 or 3.0) and FMI 3.0's sources/buildDescription.xml."""

from xml.sax.saxutils import quoteattr

from .files import MODEL_IDENTIFIER, _fmu_src_module
from .variables import ME_INDICATORS, variables

# -- modelDescription.xml -----------------------------------------------------------------------


def _num(x, type_):
    if type_ == "Real":
        return repr(float(x))
    return str(int(x))


def _enumerations():
    return _fmu_src_module("interface").ENUMERATIONS


def model_description(fmi_version, token, sources, generation_date=None):
    """modelDescription.xml; generation_date (ISO 8601) is written only when given, so that
    the bytes of a build do not depend on when it ran (tavtools.reproducible)."""
    from tavfmi import metadata
    from tavfmi.xml_additions import knowns, knowns3

    itf = _fmu_src_module("interface")
    vs = variables(fmi_version)
    index = {v.vr: i for i, v in enumerate(vs, start=1)}
    desc = itf.DESCRIPTION + "; native C (Co-Simulation and Model Exchange)"
    exp = itf.DEFAULT_EXPERIMENT
    a = quoteattr
    lines = ['<?xml version="1.0" encoding="UTF-8"?>']
    common = (
        f'modelName="TAV" description={a(desc)} author={a(metadata.AUTHOR)} '
        f"version={a(metadata.VERSION)} license={a(metadata.LICENSE)} "
        f'generationTool="tavmodel fmu_native" variableNamingConvention="structured"'
    )
    if generation_date is not None:
        common += f" generationDateAndTime={a(generation_date)}"
    cats = [
        ("logEvents", "Flight events: orbit, rest, ground (the FMU asks to terminate)"),
        ("logStatusWarning", "Messages with status Warning"),
        ("logStatusError", "Messages with status Error (always forwarded)"),
    ]
    ders = [v for v in vs if v.derivative_of is not None]
    if fmi_version == 2:
        lines.append(
            f'<fmiModelDescription fmiVersion="2.0" {common} guid={a(token)} '
            f'numberOfEventIndicators="{len(ME_INDICATORS)}">'
        )
        files = "".join(f"\n      <File name={a(f)}/>" for f in sources)
        caps = (
            'canGetAndSetFMUstate="true" canSerializeFMUstate="true" '
            'canNotUseMemoryManagementFunctions="true"'
        )
        lines.append(
            f'  <ModelExchange modelIdentifier="{MODEL_IDENTIFIER}" {caps} '
            f'completedIntegratorStepNotNeeded="false">\n    <SourceFiles>{files}\n'
            f"    </SourceFiles>\n  </ModelExchange>"
        )
        lines.append(
            f'  <CoSimulation modelIdentifier="{MODEL_IDENTIFIER}" {caps} '
            f'canHandleVariableCommunicationStepSize="true" '
            f'canInterpolateInputs="false">'
            f"\n    <SourceFiles>{files}\n    </SourceFiles>\n  </CoSimulation>"
        )
    else:
        lines.append(
            f'<fmiModelDescription fmiVersion="3.0" {common} instantiationToken={a(token)}>'
        )
        caps = 'canGetAndSetFMUState="true" canSerializeFMUState="true"'
        lines.append(
            f'  <ModelExchange modelIdentifier="{MODEL_IDENTIFIER}" {caps} '
            f'needsCompletedIntegratorStep="true"/>'
        )
        lines.append(
            f'  <CoSimulation modelIdentifier="{MODEL_IDENTIFIER}" {caps} '
            f'canHandleVariableCommunicationStepSize="true" '
            f'mightReturnEarlyFromDoStep="true" hasEventMode="false"/>'
        )
    lines.append("  <UnitDefinitions>")
    for name, exps in itf.UNITS.items():
        base = " ".join(f"{k}={a(str(e))}" for k, e in exps.items())
        lines.append(
            f"    <Unit name={a(name)}>\n      <BaseUnit{' ' + base if base else ''}/>\n    </Unit>"
        )
    lines.append("  </UnitDefinitions>")
    enums = _enumerations() if fmi_version == 3 else {}
    if enums:
        lines.append("  <TypeDefinitions>")
        for type_name, items in enums.values():
            lines.append(f"    <EnumerationType name={a(type_name)}>")
            for item, value, text in items:
                lines.append(f'      <Item name={a(item)} value="{value}" description={a(text)}/>')
            lines.append("    </EnumerationType>")
        lines.append("  </TypeDefinitions>")
    lines.append("  <LogCategories>")
    for name, text in cats:
        lines.append(f"    <Category name={a(name)} description={a(text)}/>")
    lines.append("  </LogCategories>")
    lines.append(
        f"  <DefaultExperiment startTime={a(repr(float(exp['startTime'])))} "
        f"stopTime={a(repr(float(exp['stopTime'])))} "
        f"stepSize={a(repr(float(exp['stepSize'])))}/>"
    )
    lines.append("  <ModelVariables>")
    for v in vs:
        attrs = (
            f'name={a(v.name)} valueReference="{v.vr}" description={a(v.description)} '
            f'causality="{v.causality}" variability="{v.variability}"'
        )
        if v.initial:
            attrs += f' initial="{v.initial}"'
        typed = []
        if v.start is not None:
            typed.append(f"start={a(_num(v.start, v.type))}")
        if v.unit is not None:
            typed.append(f"unit={a(v.unit)}")
        if v.min is not None:
            typed.append(f"min={a(_num(v.min, v.type))}")
        if v.max is not None:
            typed.append(f"max={a(_num(v.max, v.type))}")
        if v.nominal is not None:
            typed.append(f"nominal={a(repr(v.nominal))}")
        if fmi_version == 2:
            if v.derivative_of is not None:
                typed.append(f'derivative="{index[v.derivative_of.vr]}"')
            tag = "Real" if v.type == "Real" else "Integer"
            typed_attrs = "".join(" " + t for t in typed)
            lines.append(
                f"    <ScalarVariable {attrs}>\n      <{tag}{typed_attrs}/>\n    </ScalarVariable>"
            )
        else:
            if v.derivative_of is not None:
                typed.append(f'derivative="{v.derivative_of.vr}"')
            if v.name in enums:
                tag = "Enumeration"
                typed.insert(0, f"declaredType={a(enums[v.name][0])}")
            else:
                tag = "Float64" if v.type == "Real" else "Int32"
            lines.append(f"    <{tag} {attrs}{''.join(' ' + t for t in typed)}/>")
    lines.append("  </ModelVariables>")
    lines.append("  <ModelStructure>")
    outputs = [v for v in vs if v.causality == "output"]
    initial = [
        v
        for v in vs
        if v.initial in ("calculated", "approx")
        and (
            v.causality in ("output", "calculatedParameter")
            or v.nominal is not None
            or v.derivative_of is not None
        )
    ]
    # dependencies (tavfmi.xml_additions.knowns, knowns3 for FMI 3.0): an output names the
    # inputs it moves at once (interface.FEEDTHROUGH) and the continuous states; an output or
    # calculated parameter at initialisation its inputs and the parameters; the other initial
    # unknowns (states, derivatives) and the derivatives name none (they may depend on every
    # known)
    by_name = {v.name: v for v in vs}
    states = [v.derivative_of.name for v in ders]

    def deps(v, initial, key):
        if v.causality not in ("output", "calculatedParameter"):
            return ""
        if fmi_version == 3:  # value references: see knowns3 for what is left out and why
            names = None if initial else knowns3(v.name, itf.FEEDTHROUGH, states)
        else:
            names = knowns(v.name, itf.VARIABLES, itf.FEEDTHROUGH, initial, states)
        if names is None:
            return ""
        return f' dependencies="{" ".join(str(k) for k in sorted(key(by_name[n]) for n in names))}"'

    fmi2_key, fmi3_key = (lambda v: index[v.vr]), (lambda v: v.vr)
    if fmi_version == 2:
        lines.append("    <Outputs>")
        lines += [
            f'      <Unknown index="{index[v.vr]}"{deps(v, False, fmi2_key)}/>' for v in outputs
        ]
        lines.append("    </Outputs>\n    <Derivatives>")
        lines += [f'      <Unknown index="{index[v.vr]}"/>' for v in ders]
        lines.append("    </Derivatives>\n    <InitialUnknowns>")
        lines += [
            f'      <Unknown index="{index[v.vr]}"{deps(v, True, fmi2_key)}/>'
            for v in sorted(initial, key=lambda v: index[v.vr])
        ]
        lines.append("    </InitialUnknowns>")
    else:
        lines += [
            f'    <Output valueReference="{v.vr}"{deps(v, False, fmi3_key)}/>' for v in outputs
        ]
        lines += [f'    <ContinuousStateDerivative valueReference="{v.vr}"/>' for v in ders]
        lines += [
            f'    <InitialUnknown valueReference="{v.vr}"{deps(v, True, fmi3_key)}/>'
            for v in initial
        ]
        lines += [
            f'    <EventIndicator valueReference="{v.vr}"/>'
            for v in vs
            if v.name in dict(ME_INDICATORS)
        ]
    lines.append("  </ModelStructure>")
    lines.append("</fmiModelDescription>")
    return "\n".join(lines) + "\n"


def build_description(sources):
    files = "\n".join(f"      <SourceFile name={quoteattr(f)}/>" for f in sources)
    return (
        '<?xml version="1.0" encoding="UTF-8"?>\n<fmiBuildDescription fmiVersion="3.0">\n'
        f'  <BuildConfiguration modelIdentifier="{MODEL_IDENTIFIER}">\n'
        f'    <SourceFileSet language="C99">\n{files}\n    </SourceFileSet>\n'
        "  </BuildConfiguration>\n</fmiBuildDescription>\n"
    )
