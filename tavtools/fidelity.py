"""`tav fidelity MISSION.toml`: one planet-mode mission flown at every level of the model, and
what each level's assumptions cost against the highest (docs/fidelity.md).

The mission's vehicle, start and input schedule are flown with
:class:`tavmodel.planet_flight.PlanetFlight` (no FMU: the library the FMU runs) at dynamics 1,
2 and 3, at dynamics 4 with each rotation (0 none, 1 due east, 2 due west) and each
atmosphere (0 isothermal, and 1 standard where the planet has one), and at dynamics 5 (three
dimensions: the mission's latitude_0, longitude_0 and heading_0, default the equator due east,
and its bank schedule) over the rotating planet in the standard atmosphere, with
inverse-square gravity and with J2. The reference is dynamics 4 over the standard atmosphere
(the isothermal one on a planet without one) with the mission's own `rotation` (default 0):
the level-5 rows read as what the three-dimensional geometry and J2 add to it. A setting
whose start PlanetFlight refuses (Mars 3.4 km/s due east: above the circular speed) is a row
saying why. Levels 1-4 fly lift up: a bank schedule acts at level 5 only.

Per level: how the flight ended (orbit, rest, ground, or stop_time) and when, the range (the
distance flown at levels 1-3, the ground range at level 4), the peak drag deceleration mu v^2
(surface g) and peak dynamic pressure (both sampled at the mission's output interval and at the
stop), the altitude at the end (levels 1-3 the altitude of the pressure in the isothermal
atmosphere, level 4 geometric), and the differences from the reference (percent; the end
altitude in m).

The mission is checked against the ranges of tavmodel.parameters (those the FMU declares); the
mission's `dynamics`, `atmosphere` and `gravity` choose nothing here (every level, atmosphere
and gravity is flown) and are reported as unused, as are the parameters of the
non-dimensional mode. Schedule steps
act at their own times (between output points too).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from types import SimpleNamespace
from typing import Any, Callable, List, Optional

import numpy as np

from tavmodel import parameters as P
from tavmodel import planets
from tavmodel.codes import ATMOSPHERE_NAMES, SPHERICAL, SPHERICAL_3D
from tavmodel.planet_flight import PlanetFlight
from tavmodel.scales import drag_deceleration

from .limits import Limits
from .mission import Mission, MissionError, finish, mission_from_dict, read_toml

#: the arguments of PlanetFlight a mission's [parameters] give (besides dynamics and the inputs)
FLIGHT_ARGUMENTS = tuple(
    n for n in PlanetFlight.PARAMETERS if n not in ("dynamics", "eta", "Lambda")
)
INPUTS = ("eta", "Lambda")
#: what levels 1-4 do not take: the level-5 settings (the bank is an input of level 5 only)
LEVEL5_ONLY = tuple(P.LEVEL5_PARAMETERS)
DIRECTIONS = {0: "", 1: ", east", 2: ", west"}
#: the table's columns and their units (tavtools.tables); d_* are the differences from the
#: reference (percent, the end altitude in m)
UNITS = {
    "level": "1",
    "rotation": "code",
    "atmosphere": "code",
    "setting": None,
    "end": None,
    "time": "s",
    "range": "m",
    "peak_deceleration": "g",
    "peak_q": "Pa",
    "end_altitude": "m",
    "d_time": "%",
    "d_range": "%",
    "d_peak_deceleration": "%",
    "d_peak_q": "%",
    "d_end_altitude": "m",
    "note": None,
}
QUANTITIES = ("time", "range", "peak_deceleration", "peak_q", "end_altitude")


# -- the mission ---------------------------------------------------------------------------------


def model_description() -> Any:
    """What tavtools.mission checks a mission against: the inputs and parameters of
    tavmodel.parameters as the FMU declares them (type, causality, start, min, max)."""

    def var(p, causality):
        lo, hi = p.declared
        return SimpleNamespace(
            name=p.name,
            causality=causality,
            start=p.default,
            type="Integer" if p.choices is not None else "Real",
            min=lo,
            max=hi,
            unit=p.unit or None,
            declaredType=None,
            description="",
        )

    inputs = INPUTS + ("sigma",)
    vs = [var(p, "input" if name in inputs else "parameter") for name, p in P.PARAMETERS.items()]
    return SimpleNamespace(
        modelName="tavmodel.PlanetFlight", modelVariables=vs, defaultExperiment=None
    )


def load(path, limits: Optional[Limits] = None) -> Mission:
    """The mission of a TOML file, checked: planet mode, a stop_time, every name and range."""
    md = model_description()
    data = read_toml(path, limits)
    mission, _ = mission_from_dict(data, md, source=str(path))
    if mission.planet == 0:
        raise MissionError(
            f"planet = 0 (non-dimensional) in {path}: tav fidelity compares "
            f"levels over a planet; give planet = Earth, Mars, Venus or Titan"
        )
    if mission.stop_time is None:
        raise MissionError(
            f"{path} has no stop_time in [mission]: tav fidelity flies each level "
            f"until its stop or stop_time (s)"
        )
    return finish(mission, md, limits)


@dataclass
class Setting:
    """One level of the comparison: dynamics and, at levels 4 and 5, rotation and atmosphere,
    at level 5 gravity."""

    dynamics: int
    rotation: int = 0
    atmosphere: int = 0
    gravity: int = 0

    @property
    def label(self) -> str:
        if self.dynamics == SPHERICAL_3D:
            rotating = ", rotating" if self.rotation else ""
            field = "J2" if self.gravity else "inverse-square"
            return f"5, {ATMOSPHERE_NAMES[self.atmosphere]}{rotating}, {field}"
        if self.dynamics != SPHERICAL:
            return f"level {self.dynamics}"
        return f"4, {ATMOSPHERE_NAMES[self.atmosphere]}{DIRECTIONS[self.rotation]}"


def settings(planet: planets.Planet) -> List[Setting]:
    """Levels 1, 2, 3, then 4 with each rotation over each atmosphere the planet has, then 5
    rotating in the planet's best atmosphere without and with J2."""
    out = [Setting(d) for d in (1, 2, 3)]
    for atmosphere in (0, 1) if planet.standard else (0,):
        out += [Setting(SPHERICAL, rotation, atmosphere) for rotation in (0, 1, 2)]
    best = 1 if planet.standard else 0
    out += [Setting(SPHERICAL_3D, 1, best, gravity) for gravity in (0, 1)]
    return out


def reference(planet: planets.Planet, mission: Mission) -> Setting:
    """The highest level: dynamics 4, the standard atmosphere where the planet has one, the
    mission's rotation."""
    return Setting(
        SPHERICAL,
        int(mission.parameters.get("rotation", P.rotation.default)),
        1 if planet.standard else 0,
    )


def unused(mission: Mission) -> List[str]:
    """The mission's names that choose nothing here."""
    return [
        n
        for n in mission.parameters
        if n in ("atmosphere", "gravity") or (n not in FLIGHT_ARGUMENTS and n != "planet")
    ]


# -- flying --------------------------------------------------------------------------------------


@dataclass
class Row:
    """One level flown (or refused): the table's row and the curves for the figure."""

    setting: Setting
    end: str = ""
    note: str = ""
    values: dict = field(default_factory=dict)  # QUANTITIES
    curves: dict = field(default_factory=dict)  # t, V, h, D arrays at the samples

    @property
    def flown(self) -> bool:
        return bool(self.values)


def flight_arguments(mission: Mission, level5: bool = False) -> dict:
    """PlanetFlight's arguments from the mission: the parameters it takes and the inputs held
    at the start (the start values, the constants, then a schedule step at t = 0); the
    level-5 settings and the bank only for level 5 (level5)."""
    inputs_ = INPUTS + (("sigma",) if level5 else ())
    kw = {
        n: v
        for n, v in mission.parameters.items()
        if n in FLIGHT_ARGUMENTS and (level5 or n not in LEVEL5_ONLY)
    }
    for n in ("rotation", "atmosphere", "gravity"):
        kw.pop(n, None)
    inputs = {n: P.PARAMETERS[n].default for n in inputs_}
    inputs.update({n: v for n, v in mission.constants.items() if n in inputs_})
    if mission.schedule and mission.schedule[0]["t"] == 0.0:
        inputs.update({n: v for n, v in mission.schedule[0].items() if n in inputs_})
    return {**kw, **inputs}


def start(planet: planets.Planet, mission: Mission, s: Setting) -> PlanetFlight:
    """The flight of one setting (ValueError if PlanetFlight refuses its start)."""
    level5 = s.dynamics == SPHERICAL_3D
    extra = {"gravity": s.gravity} if level5 else {}
    return PlanetFlight(
        planet,
        dynamics=s.dynamics,
        rotation=s.rotation,
        atmosphere=s.atmosphere,
        **extra,
        **flight_arguments(mission, level5),
    )


def fly(planet: planets.Planet, mission: Mission, s: Setting) -> Row:
    """Fly one setting over the mission's schedule to its stop or stop_time, sampling at the
    output interval; a refused start is a row with the reason."""
    row = Row(s)
    try:
        f = start(planet, mission, s)
    except ValueError as e:
        row.end, row.note = "refused", " ".join(str(e).split())
        return row
    dt, t_end = mission.output_interval, mission.stop_time
    grid = [min(k * dt, t_end) for k in range(1, mission.rows())]
    steps = {st["t"]: st for st in mission.schedule if 0.0 < st["t"] < t_end}
    times = sorted(set(grid) | set(steps))
    samples = []

    def sample():
        samples.append((f.t, f.V, f.h, f.D, drag_deceleration(f.mu, f.upsilon), f.q))

    sample()
    on_grid = set(grid)
    for T in times if f.reason is None else ():
        reason = f.advance(T)
        if step := (steps.get(T) if reason is None else None):
            sigma = step.get("sigma") if s.dynamics == SPHERICAL_3D else None
            f.set_inputs(step.get("eta", f.eta), step.get("Lambda", f.Lambda), sigma)
            reason = f.reason
        if T in on_grid or reason is not None:
            sample()
        if reason is not None:
            break
    a = np.array(samples, dtype=float)
    row.end = f.reason or "stop_time"
    row.values = {
        "time": f.t,
        "range": f.D,
        "peak_deceleration": float(a[:, 4].max()),
        "peak_q": float(a[:, 5].max()),
        "end_altitude": f.h,
    }
    row.curves = {"t": a[:, 0], "V": a[:, 1], "h": a[:, 2], "D": a[:, 3]}
    return row


def differences(rows: List[Row], ref: Optional[Row]) -> List[dict]:
    """The d_* of each row against the reference row (NaN where either was not flown)."""
    out = []
    for r in rows:
        d = {}
        for q in QUANTITIES:
            if ref is None or not (r.flown and ref.flown):
                d[q] = math.nan
            elif q == "end_altitude":
                d[q] = r.values[q] - ref.values[q]
            else:
                d[q] = 100.0 * (r.values[q] / ref.values[q] - 1.0) if ref.values[q] else math.nan
        out.append(d)
    return out


def compare(
    planet: planets.Planet, mission: Mission, on_row: Optional[Callable[[Row], Any]] = None
) -> List[Row]:
    """Every setting flown in order; on_row(row) after each (an interruption keeps the rows
    flown: the caller catches it)."""
    rows = []
    for s in settings(planet):
        rows.append(fly(planet, mission, s))
        if on_row is not None:
            on_row(rows[-1])
    return rows


def find(rows: List[Row], s: Setting) -> Optional[Row]:
    return next((r for r in rows if r.setting == s), None)


def table(rows: List[Row], ref: Optional[Row]) -> dict:
    """The columns of the CSV (SI units, UNITS)."""
    diffs = differences(rows, ref)
    cols = {k: [] for k in UNITS}
    for r, d in zip(rows, diffs):
        cols["level"].append(r.setting.dynamics)
        cols["rotation"].append(r.setting.rotation)
        cols["atmosphere"].append(r.setting.atmosphere)
        cols["setting"].append(r.setting.label + (" (reference)" if r is ref else ""))
        cols["end"].append(r.end)
        for q in QUANTITIES:
            cols[q].append(r.values.get(q, math.nan))
            cols[f"d_{q}"].append(d[q])
        cols["note"].append(r.note)
    return {
        k: np.array(v) if k not in ("setting", "end", "note") else np.array(v, dtype=object)
        for k, v in cols.items()
    }


# -- the printed table -----------------------------------------------------------------------------


def significant(x: float, n: int = 4) -> str:
    """x to n significant digits, trailing zeros kept (1.780, 1648, 0.9011)."""
    if x == 0 or not math.isfinite(x):
        return f"{x:g}"
    decimals = max(n - 1 - math.floor(math.log10(abs(x))), 0)
    return f"{x:.{decimals}f}"


def markdown(rows: List[Row], ref: Optional[Row]) -> List[str]:
    """The table as docs/fidelity.md shows it: time s (0.1), range km, peak deceleration g and
    peak q kPa (4 significant digits), end altitude km (0.01); differences in brackets (percent
    to 0.1, the altitude in km to 0.01)."""
    lines = [
        "| level | end | time s | range km | peak decel. g | peak q kPa | end altitude km |",
        "|---|---|---:|---:|---:|---:|---:|",
    ]
    for r, d in zip(rows, differences(rows, ref)):
        label = r.setting.label + (" (reference)" if r is ref else "")
        if not r.flown:
            lines.append(f"| {label} | refused: {r.note} | | | | | |")
            continue
        v = r.values
        cells = [
            f"{v['time']:.1f}",
            significant(v["range"] / 1e3),
            significant(v["peak_deceleration"]),
            significant(v["peak_q"] / 1e3),
            f"{v['end_altitude'] / 1e3:.2f}",
        ]
        if r is not ref and not math.isnan(d["time"]):
            for i, q in enumerate(QUANTITIES[:4]):
                cells[i] += f" ({d[q]:+.1f} %)"
            cells[4] += f" ({d['end_altitude'] / 1e3:+.2f})"
        lines.append(f"| {label} | {r.end} | " + " | ".join(cells) + " |")
    return lines


def reference_line(
    planet: planets.Planet, mission: Mission, ref: Setting, ref_row: Optional[Row]
) -> str:
    way = {0: "non-rotating", 1: "due east", 2: "due west"}[ref.rotation]
    atm = (
        "its standard atmosphere"
        if ref.atmosphere
        else "its isothermal atmosphere (no standard one)"
    )
    text = (
        f"reference (the highest planar level): dynamics 4 over {planet.name}'s sphere, {atm}, "
        f"{way} (the mission's rotation = {ref.rotation})"
    )
    if ref_row is not None and not ref_row.flown:
        text += f"; refused at the start, so no differences: {ref_row.note}"
    return text


def sampling_line(mission: Mission) -> str:
    return (
        f"peaks sampled every {mission.output_interval:g} s (the mission's output_interval) "
        f"and at the stop; range: distance flown (levels 1-3), ground range (level 4), "
        f"downrange (level 5); end altitude: pressure altitude (levels 1-3), geometric "
        f"(levels 4, 5)"
    )


__all__ = [
    "FLIGHT_ARGUMENTS",
    "QUANTITIES",
    "Row",
    "Setting",
    "UNITS",
    "compare",
    "differences",
    "find",
    "flight_arguments",
    "fly",
    "load",
    "markdown",
    "model_description",
    "reference",
    "reference_line",
    "sampling_line",
    "settings",
    "start",
    "table",
    "unused",
]
