"""Missions: what one run of TAV.fmu flies, from a small TOML file (or command-line flags),
checked against the FMU's model description. tavtools.simulate runs them.

A mission file:

    [mission]
    planet = "Earth"          # or 0 for non-dimensional (time tau), 1-4, Earth/Mars/Venus/Titan
    dynamics = 2              # the FMU's `dynamics` parameter
    stop_time = 4000.0        # in the FMU's time unit: s in planet mode, tau when planet = 0
    output_interval = 1.0     # fmpy's communication step and output interval
    title = "..."             # optional, used by plots

    [parameters]              # any FMU parameter, by its FMU name
    V_0 = 2000.0
    ballistic_coefficient = 400.0

    [[schedule]]              # piecewise-constant inputs: a step at time t
    t = 0
    eta = 0.6
    Lambda = 4
    [[schedule]]
    t = 300
    eta = 0.0                 # an input not given at a step keeps its value

Every name is checked against the FMU's model description (parameters by causality, inputs,
types, min/max), and every refusal is a MissionError: one line naming the file, the key and the
value. Before the first step the inputs hold their FMU start values.

The default mission of `tav run` is a mission file shipped with the package (DEFAULT_MISSION,
tavtools/missions/earth_boost_glide.toml).
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Optional, Union

import numpy as np

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - python < 3.11
    import tomli as tomllib

from tavmodel import planets as _planets

from .limits import Limits
from .model_description import INTEGER_TYPES, REAL_TYPES, input_names, variables

PathLike = Union[str, Path]

MISSION_KEYS = ("planet", "dynamics", "stop_time", "output_interval", "title")
TOP_LEVEL = ("mission", "parameters", "schedule", "sweep", "dispersions")
#: the tables only one command reads, and that command
OPTIONAL_TABLES = {"sweep": "tav sweep", "dispersions": "tav montecarlo"}
#: the FMU's `planet` parameter by name (0 is the non-dimensional mode)
PLANET_INDEX = {"non-dimensional": 0, **{p.name.lower(): i for i, p in _planets.BY_INDEX.items()}}
PLANET_NAME = {0: "non-dimensional", **{i: p.name for i, p in _planets.BY_INDEX.items()}}
#: the mission `tav run` flies (package data)
DEFAULT_MISSION = Path(__file__).resolve().parent / "missions" / "earth_boost_glide.toml"


class MissionError(ValueError):
    """A mission that cannot run: one line naming the key and the value."""


def _suggest(name: str, names) -> str:
    close = difflib.get_close_matches(name, list(names), n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""


def _range(var: Any) -> tuple:
    lo = float(var.min) if var.min is not None else -math.inf
    hi = float(var.max) if var.max is not None else math.inf
    return lo, hi


def coerce_value(name: str, value: Any, var: Any, where: str = "") -> Union[int, float]:
    """value converted to the variable's FMI type and checked against its min/max."""
    at = f" in {where}" if where else ""
    integer = var.type in INTEGER_TYPES
    if isinstance(value, str):
        text = value.strip()
        try:
            value = int(text) if integer else float(text)
        except ValueError:
            raise MissionError(
                f"{name} = {value!r}{at} is not {'an integer' if integer else 'a number'}"
            ) from None
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise MissionError(f"{name} = {value!r}{at} is not a number")
    if integer:
        if float(value) != int(value):
            raise MissionError(f"{name} = {value!r}{at} is not an integer")
        value = int(value)
    elif var.type in REAL_TYPES:
        value = float(value)
    else:
        raise MissionError(f"{name}{at} is a {var.type} variable; only Real and Integer are set")
    if not math.isfinite(value):
        raise MissionError(f"{name} = {value!r}{at} is not a finite number")
    lo, hi = _range(var)
    if not lo <= value <= hi:
        raise MissionError(
            f"{name} = {value!r}{at} is outside the FMU's range "
            f"[{var.min if var.min is not None else '-inf'}, "
            f"{var.max if var.max is not None else 'inf'}]"
        )
    return value


def planet_index(value: Any, where: str = "") -> int:
    """The FMU's planet index from a name (case-insensitive), 0 or 1-4."""
    at = f" in {where}" if where else ""
    names = ", ".join(PLANET_NAME[i] for i in range(1, 5))
    if isinstance(value, str):
        key = value.strip().lower()
        if key in PLANET_INDEX:
            return PLANET_INDEX[key]
        if not key.isdigit():
            close = _suggest(value.strip().capitalize(), PLANET_NAME.values())
            raise MissionError(
                f"planet = {value!r}{at} is not one of 0 (non-dimensional), {names}{close}"
            )
        value = int(key)
    if (
        isinstance(value, bool)
        or not isinstance(value, (int, np.integer))
        or value not in PLANET_NAME
    ):
        raise MissionError(
            f"planet = {value!r}{at} is not one of 0 (non-dimensional), 1-4 or {names}"
        )
    return int(value)


@dataclass
class Mission:
    """What one FMU run needs. Times are in the FMU's unit (s in planet mode, tau otherwise)."""

    parameters: dict = field(default_factory=dict)  # FMU name -> value (planet, dynamics too)
    schedule: list = field(default_factory=list)  # [{"t": 0.0, "eta": 0.6, ...}], t increasing
    constants: dict = field(default_factory=dict)  # inputs held over the whole flight
    stop_time: Optional[float] = None
    output_interval: Optional[float] = None
    title: Optional[str] = None
    source: str = "mission"  # where it came from, for error messages

    @property
    def planet(self) -> int:
        return int(self.parameters.get("planet", 0))

    @property
    def time_unit(self) -> str:
        return "tau" if self.planet == 0 else "s"

    def copy(self) -> "Mission":
        # the values are numbers and strings: copying the containers is a deep copy, at a
        # twentieth of copy.deepcopy's cost (a sweep copies the base once per point)
        return dataclasses.replace(
            self,
            parameters=dict(self.parameters),
            schedule=[dict(s) for s in self.schedule],
            constants=dict(self.constants),
        )

    def rows(self) -> Union[int, float]:
        """Rows of the run's table: the start and one per communication step; inf when the
        count overflows a float (stop_time = 1e308, output_interval = 1e-308), so that the
        bound on rows refuses it before anything is allocated."""
        steps = self.stop_time / self.output_interval * (1 - 1e-12)
        return math.ceil(steps) + 1 if math.isfinite(steps) else math.inf

    def unreached_steps(self) -> list:
        """Schedule steps at or after stop_time (they never act)."""
        return [s for s in self.schedule if self.stop_time is not None and s["t"] >= self.stop_time]

    def hold_input(self, name: str, value: float) -> None:
        """Hold input `name` at `value` for the whole flight (drops it from the schedule)."""
        self.constants[name] = value
        for step in self.schedule:
            step.pop(name, None)

    def set(self, name: str, value: Any, md: Any) -> None:
        """Set a mission key, an FMU parameter or (held constant) an FMU input by name."""
        if name in ("stop_time", "output_interval"):
            setattr(self, name, _positive_time(name, value, self.source))
        elif name == "title":
            self.title = str(value)
        elif name == "planet":
            self.parameters["planet"] = planet_index(value)
        else:
            kind = _kind(name, md, self.source)
            if kind == "input":
                self.hold_input(name, coerce_value(name, value, variables(md)[name], self.source))
            else:
                self.parameters[name] = coerce_value(name, value, variables(md)[name], self.source)


def _kind(name: str, md: Any, where: str) -> str:
    vs = variables(md)
    if name not in vs:
        known = list(vs) + list(MISSION_KEYS)
        raise MissionError(
            f"unknown name {name!r} in {where}: not a variable of "
            f"{md.modelName}{_suggest(name, known)}"
        )
    c = vs[name].causality
    if c not in ("parameter", "input"):
        raise MissionError(
            f"{name!r} in {where} is {_a(c)} of {md.modelName}, not a parameter "
            f"or an input: it cannot be set"
        )
    return c


def _a(word: str) -> str:
    return ("an " if word[0] in "aeiou" else "a ") + word


def _positive_time(name: str, value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise MissionError(f"{name} = {value!r} in {where} is not a number")
    try:
        x = float(value)
    except ValueError:
        raise MissionError(f"{name} = {value!r} in {where} is not a number") from None
    if not (x > 0 and math.isfinite(x)):
        raise MissionError(f"{name} = {value!r} in {where} is outside the valid range (0, inf)")
    return x


def read_toml(path: PathLike, limits: Optional[Limits] = None) -> dict:
    """The parsed TOML of a mission file; every error names the file (and line)."""
    path = Path(path)
    limits = limits or Limits()
    if path.is_dir():
        raise MissionError(f"mission file {str(path)!r} is a folder, not a TOML file")
    try:
        size = path.stat().st_size
    except FileNotFoundError:
        raise FileNotFoundError(f"mission file {str(path)!r} not found") from None
    limits.check("input_mb", size / (1 << 20), f"mission file {path}: size in MiB")
    try:
        raw = path.read_bytes()
    except OSError as e:
        raise MissionError(f"mission file {path}: cannot be read ({e.strerror})") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as e:
        line = raw[: e.start].count(b"\n") + 1
        raise MissionError(
            f"{path} line {line}: not a UTF-8 text file (byte "
            f"0x{raw[e.start]:02x} at offset {e.start}); a mission is a TOML "
            f"text file"
        ) from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise MissionError(f"{path}: not valid TOML: {e}") from None
    if not data:
        raise MissionError(
            f"{path} is empty: a mission file needs at least one of [mission] "
            f"(planet, dynamics, stop_time, output_interval, title), "
            f"[parameters] or [[schedule]]"
        )
    return data


def mission_from_dict(
    data: dict,
    md: Any,
    source: str = "mission",
    allow_sweep: bool = False,
    allow: Optional[str] = None,
) -> tuple:
    """A validated Mission from the parsed TOML tables; returns (mission, the table `allow`
    names, [sweep] with allow_sweep, or None)."""
    allow = allow or ("sweep" if allow_sweep else None)
    for key in data:
        if key not in TOP_LEVEL or (key in OPTIONAL_TABLES and key != allow):
            if key in OPTIONAL_TABLES:
                raise MissionError(
                    f"{source} has a [{key}] table: run it with `{OPTIONAL_TABLES[key]}`"
                )
            raise MissionError(
                f"unknown table or key {key!r} in {source}; expected "
                f"[mission], [parameters], [[schedule]]"
                f"{f', [{allow}]' if allow else ''}{_suggest(key, TOP_LEVEL)}"
            )
    m = Mission(source=str(source))
    head = data.get("mission", {})
    if not isinstance(head, dict):
        raise MissionError(f"[mission] in {source} must be a table")
    if "mission" in data and not head:  # a table left empty is a mission not said
        raise MissionError(
            f"[mission] in {source} is empty: give at least one of "
            f"{', '.join(MISSION_KEYS)}, or leave the table out"
        )
    for key in head:
        if key not in MISSION_KEYS:
            raise MissionError(
                f"unknown key {key!r} in [mission] of {source}; expected one of "
                f"{', '.join(MISSION_KEYS)}{_suggest(key, MISSION_KEYS)}"
            )
    params = data.get("parameters", {})
    if not isinstance(params, dict):
        raise MissionError(f"[parameters] in {source} must be a table")
    for key in ("planet", "dynamics"):
        if key in head and key in params:
            raise MissionError(f"{key} is given both in [mission] and in [parameters] of {source}")
    where = f"[mission] of {source}"
    for key, value in head.items():
        if key == "planet":
            m.parameters["planet"] = planet_index(value, where)
        elif key == "dynamics":
            m.parameters["dynamics"] = coerce_value(
                "dynamics", value, variables(md)["dynamics"], where
            )
        elif key == "title":
            m.title = str(value)
        else:
            setattr(m, key, _positive_time(key, value, where))
    where = f"[parameters] of {source}"
    for key, value in params.items():
        if _kind(key, md, where) == "input":
            raise MissionError(
                f"{key!r} in {where} is an input of {md.modelName}: give it in [[schedule]] steps"
            )
        if key == "planet":
            m.parameters["planet"] = planet_index(value, where)
        else:
            m.parameters[key] = coerce_value(key, value, variables(md)[key], where)
    m.schedule = _schedule(data.get("schedule", []), md, source)
    return m, data.get(allow) if allow else None


def _schedule(steps: Any, md: Any, source: str) -> list:
    if not isinstance(steps, list):
        raise MissionError(f"schedule in {source} must be an array of tables [[schedule]]")
    inputs = input_names(md)
    out, last = [], -math.inf
    for i, step in enumerate(steps, start=1):
        where = f"[[schedule]] step {i} of {source}"
        if not isinstance(step, dict):
            raise MissionError(f"{where} must be a table")
        if "t" not in step:
            raise MissionError(f"{where} has no time t")
        t = step["t"]
        if isinstance(t, bool) or not isinstance(t, (int, float)) or not math.isfinite(t) or t < 0:
            raise MissionError(f"t = {t!r} in {where} is not a time >= 0")
        if not t > last:
            raise MissionError(
                f"t = {t!r} in {where} is not after the previous step's t = {last!r}"
            )
        last = float(t)
        row = {"t": float(t)}
        for key, value in step.items():
            if key == "t":
                continue
            if key not in inputs:
                kind = _kind(key, md, where)  # unknown names fail here, with a suggestion
                raise MissionError(
                    f"{key!r} in {where} is {_a(kind)}, not an input: give it in [parameters]"
                )
            row[key] = coerce_value(key, value, variables(md)[key], where)
        out.append(row)
    return out


def load_mission(
    path: PathLike,
    md: Any,
    allow_sweep: bool = False,
    limits: Optional[Limits] = None,
    allow: Optional[str] = None,
) -> tuple:
    """(Mission, sweep table (or the table `allow` names) or None) from a TOML file, validated
    against the FMU."""
    return mission_from_dict(
        read_toml(path, limits), md, source=str(path), allow_sweep=allow_sweep, allow=allow
    )


def finish(mission: Mission, md: Any, limits: Optional[Limits] = None) -> Mission:
    """Fill the defaults from the FMU's default experiment; returns the mission (changed in
    place). Schedule steps at or after the stop time are kept but never act (unreached_steps)."""
    de = md.defaultExperiment
    if mission.stop_time is None:
        mission.stop_time = float(de.stopTime) if de is not None and de.stopTime else 1.0
    if mission.output_interval is None:
        mission.output_interval = (
            float(de.stepSize) if de is not None and de.stepSize else mission.stop_time / 500
        )
    if mission.output_interval > mission.stop_time:
        raise MissionError(
            f"output_interval = {mission.output_interval!r} in {mission.source} "
            f"is longer than stop_time = {mission.stop_time!r}"
        )
    (limits or Limits()).check(
        "rows", mission.rows(), f"rows of {mission.source} (stop_time / output_interval + 1)"
    )
    return mission


def default_mission(md: Any, limits: Optional[Limits] = None) -> Mission:
    """The mission of `tav run` (DEFAULT_MISSION), validated against the FMU and finished."""
    mission, _ = load_mission(DEFAULT_MISSION, md, limits=limits)
    mission.source = "the default mission"
    return finish(mission, md, limits)
