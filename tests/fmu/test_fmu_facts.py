"""One source per fact: what every build's modelDescription declares is what the model checks.

For each input and parameter of build/TAV.fmu, build/fmi3/TAV.fmu and the native
build/native/TAV.fmu (FMI 2.0 and 3.0): the start value is tavmodel.parameters' default, min and
max are the ends of the range the library refuses values outside (tavmodel.parameters, the
codes of tavmodel.codes), and the model does refuse a value just outside a declared end and
accept the end itself where the range is closed there. Where the XML declares no end, the
reason is one of three: the end is infinite, it depends on another parameter (named in
Parameter.bound), or it is one of the two overflow guards the published interface never
declared (Parameter.declare_high, docs/design-decisions.md). Also: the event codes and the
FMI 3.0 enumerations are tavmodel.codes', the version is tavmodel.__version__, and
Propulsion.fmu's eta is TAV's eta range.
"""

import math
import xml.etree.ElementTree as ET
import zipfile

import pytest

import tavmodel
from tavmodel import codes, planets
from tavmodel import parameters as P
from tavmodel.flight import Flight
from tavmodel.planet_flight import PlanetFlight

BUILDS = {
    "fmi2": "tav_fmu",
    "fmi3": "tav3_fmu",
    "native-fmi2": "native_fmu",
    "native-fmi3": "native3_fmu",
}


def _model_description(fmu):
    with zipfile.ZipFile(fmu) as z:
        return ET.fromstring(z.read("modelDescription.xml"))


def _declared(root):
    """{name: (start, min, max)} as floats (None where absent), FMI 2.0 or 3.0."""
    out = {}
    for sv in root.find("ModelVariables"):
        typed = sv[0] if root.get("fmiVersion") == "2.0" else sv
        out[sv.get("name")] = tuple(
            None if typed.get(a) is None else float(typed.get(a)) for a in ("start", "min", "max")
        )
    return out


@pytest.fixture(scope="module", params=list(BUILDS))
def declared(request):
    root = _model_description(request.getfixturevalue(BUILDS[request.param]))
    return root, _declared(root)


def test_start_values_are_the_model_defaults(declared):
    _, xml = declared
    for name, p in P.PARAMETERS.items():
        assert xml[name][0] == float(p.default), name


def test_min_and_max_are_the_ends_of_the_model_ranges(declared):
    _, xml = declared
    undeclared = set()
    for name, p in P.PARAMETERS.items():
        _, lo, hi = xml[name]
        if p.choices is not None:
            assert (lo, hi) == (min(p.choices), max(p.choices)), name
            continue
        if lo is None:  # sigma: any finite angle, no end declared
            assert p.low == -math.inf, name
        else:
            assert lo == p.low, name
        if hi is not None:
            assert hi == p.high, name
        elif math.isfinite(p.high):
            assert not p.declare_high, name
            undeclared.add(name)
        else:
            assert p.high == math.inf, name
    # the two guards the interface never declared, and only they
    assert undeclared == {"upsilon_o", "h_0"}


def _nondimensional(**kw):
    args = dict(dynamics=3, upsilon_0=10.0, upsilon_o=19.4, i_sp=10.0)
    args.update(kw)
    return Flight(**args)


def _planet(**kw):
    return PlanetFlight("Earth", **dict(dict(dynamics=3, V_0=4000.0), **kw))


def _level4(**kw):
    return _planet(**dict(dict(dynamics=4), **kw))


#: how the library is given each parameter (every one but the FMU's mode code)
MAKERS = {
    name: _nondimensional
    for name in ("eta", "Lambda", "theta_0", "mu_0", "upsilon_o", "i_sp", "g_ratio", "rtol")
}
MAKERS.update(
    {
        name: _planet
        for name in ("dynamics", "ballistic_coefficient", "h_0", "V_0", "I_sp", "V_rest")
    }
)
MAKERS.update({name: _level4 for name in ("rotation", "atmosphere")})


def _step_out(x, direction):
    return math.nextafter(x, direction * math.inf)


@pytest.mark.parametrize("name", sorted(MAKERS))
def test_the_model_refuses_just_outside_its_range_and_takes_its_closed_ends(name):
    """The ranges the XML declares are the ones the library enforces, not a copy: a value one
    ulp outside an end is refused with the parameter's name, a closed end itself is taken."""
    p, make = P.PARAMETERS[name], MAKERS[name]
    if p.choices is not None:
        for bad in (min(p.choices) - 1, max(p.choices) + 1):
            with pytest.raises(ValueError, match=f"{name} = {bad}"):
                make(**{name: bad})
        for good in p.choices:
            make(**{name: good})
        return
    ends = [(p.low, -1, p.low_open)]
    if math.isfinite(p.high):
        ends.append((p.high, +1, p.high_open))
    for end, direction, is_open in ends:
        with pytest.raises(ValueError, match=f"^{name} = "):
            make(**{name: _step_out(end, direction)})
        if not is_open:
            make(**{name: end})


def test_the_gamma_of_the_non_dimensional_mode_is_the_planets_range():
    for bad in (1.0, _step_out(5.0 / 3.0, +1)):
        with pytest.raises(ValueError, match="Earth.gamma"):
            planets.Planet("Earth", 9.8, 6.4e6, 1e5, 288.0, 287.0, bad)
        with pytest.raises(ValueError, match="^gamma = "):
            P.gamma.check(bad)


def test_codes_enumerations_and_version(declared):
    root, _ = declared
    assert root.get("version") == tavmodel.__version__
    if root.get("fmiVersion") == "2.0":
        return
    items = {
        t.get("name"): {int(i.get("value")): i.get("name") for i in t}
        for t in root.find("TypeDefinitions")
        if t.tag == "EnumerationType"
    }
    assert items["DynamicsType"] == codes.DYNAMICS_NAMES
    assert items["PlanetType"] == {codes.NONDIMENSIONAL: "nondimensional", **codes.PLANETS}
    assert items["EventType"] == codes.EVENTS
    assert items["RotationType"] == codes.ROTATION_NAMES
    assert items["AtmosphereType"] == codes.ATMOSPHERE_NAMES
    assert items["GravityType"] == codes.GRAVITY_NAMES
    assert sorted(items["DynamicsType"]) == sorted(P.dynamics.choices) == list(codes.LEVELS)


def test_the_planet_codes_are_the_planets():
    assert {i: p.name for i, p in planets.BY_INDEX.items()} == codes.PLANETS


def test_propulsion_declares_tav_s_eta_range(propulsion_fmu):
    root = _model_description(propulsion_fmu)
    xml = _declared(root)
    assert root.get("version") == tavmodel.__version__
    assert xml["eta"][1:] == (P.eta.low, P.eta.high)
    assert xml["eta_0"][1:] == (P.eta.low, P.eta.high)
