"""What the commands that fly a mission read from their command line, shared by
tavtools.commands and the packages of the bigger commands (tavtools.sweep.command,
tavtools.montecarlo.command): the FMU (built first when it is the default and missing), the
mission from its file and the flags, checked against the FMU, and the default output path."""

from __future__ import annotations

import sys
from argparse import Namespace
from pathlib import Path
from typing import Any, Callable, Optional

from . import limits as _limits
from . import paths

DEFAULT_FMU = paths.TAV_FMU


def built(fmu: Path, builder: Callable[[Path], Any], stream=sys.stdout) -> None:
    """Build the FMU at fmu, saying so on stream."""
    builder(fmu)
    print(f"built {fmu}", file=stream)


def build_python_fmu(fmu: Path) -> Path:
    from .build_fmi2 import build_tav

    return build_tav(fmu)


def build_native_fmu(fmu: Path) -> Path:
    from .build_native import build_native

    return build_native(fmu)


def fmu_of(args: Namespace) -> Path:
    """The FMU to run: --fmu, built first when it is the default path and missing."""
    fmu = Path(args.fmu)
    if not fmu.exists():
        if fmu == DEFAULT_FMU:
            built(fmu, build_python_fmu, stream=sys.stderr)
        else:
            raise FileNotFoundError(
                f"--fmu {str(fmu)!r} not found (build it with `tav build -o {fmu}`)"
            )
    return fmu


def check_title(text: Optional[str], lim: _limits.Limits, what: str) -> None:
    if text is not None:
        lim.check("title", len(text), f"characters of the {what}")


def mission_of(
    args: Namespace,
    md: Any,
    allow_sweep: bool = False,
    lim: Optional[_limits.Limits] = None,
    allow: Optional[str] = None,
) -> tuple:
    """(Mission, sweep table) from the file and the flags, validated against the FMU."""
    from .mission import Mission, MissionError, finish, load_mission
    from .model_description import variables

    lim = lim or _limits.of(args)
    if args.mission:
        mission, sweep = load_mission(
            args.mission, md, allow_sweep=allow_sweep, limits=lim, allow=allow
        )
    else:
        mission, sweep = Mission(source="the command line"), None
    if len(args.start_values) % 2:
        raise MissionError(
            f"--start-values needs name value pairs; {args.start_values[-1]!r} has no value"
        )
    pairs = list(zip(args.start_values[::2], args.start_values[1::2]))
    for name, _value in pairs:
        if variables(md).get(name) is not None and variables(md)[name].causality == "input":
            raise MissionError(f"--start-values {name}: {name} is an input; use --{name}")
    mission.source = args.mission or "the command line"
    for flag, name in (
        ("planet", "planet"),
        ("dynamics", "dynamics"),
        ("stop_time", "stop_time"),
        ("output_interval", "output_interval"),
        ("eta", "eta"),
        ("Lambda", "Lambda"),
        ("sigma", "sigma"),
    ):
        value = getattr(args, flag, None)
        if value is not None:
            _set(mission, name, value, md, f"--{flag.replace('_', '-')}")
    for name, value in pairs:
        _set(mission, name, value, md, "--start-values")
    check_title(mission.title, lim, f"title in {mission.source}")
    check_title(getattr(args, "title", None), lim, "--title")
    if not allow_sweep:
        finish(mission, md, lim)
    return mission, sweep


def _set(mission: Any, name: str, value: Any, md: Any, flag: str) -> None:
    from .mission import MissionError

    try:
        mission.set(name, value, md)
    except MissionError as e:
        raise MissionError(f"{flag}: {e}".replace(f" in {mission.source}", "")) from None


def default_output(args: Namespace, suffix: str) -> Path:
    stem = Path(args.mission).stem if getattr(args, "mission", None) else "simulation"
    return Path("results") / f"{stem}{suffix}"
