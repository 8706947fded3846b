"""Running an SSP package with fmpy's SSP master (fmpy.ssp.simulation.simulate_ssp), in this
process. It ignores ParameterBindings: the .ssv values are read here and passed through its
parameter_set argument. Its rows are stamped with the start time of the step they end: they are
re-stamped with the communication point they hold."""

from __future__ import annotations

import contextlib
import io
import shutil
import sys
import tempfile
from pathlib import Path
from typing import Optional, Union

from .. import interrupt
from .. import progress as _progress
from ..limits import Limits
from .errors import PartialSystemRun, SspError
from .reader import experiment, read_system

PathLike = Union[str, Path]


class _Stop(Exception):
    pass


def run_fmpy(
    ssp: PathLike,
    stop_time: Optional[float] = None,
    step_size: Optional[float] = None,
    limits: Optional[Limits] = None,
    progress: Optional[bool] = False,
    label: Optional[PathLike] = None,
) -> tuple:
    """Run with fmpy.ssp.simulation.simulate_ssp; returns (columns, rows), rows[k][0] = t_{k+1}.
    ssp: a checked copy (checked_copy). fmpy's own temporary folders go into a folder of ours
    (fmpy leaves them behind when its master raises). Each component's step is observed (the
    values it held and gave), which shows progress and lets a SIGINT/SIGTERM stop the run after
    a whole step, keeping its rows (PartialSystemRun)."""
    import fmpy.ssp.simulation as fss
    from fmpy.ssp.ssd import Parameter, ParameterSet

    label = label or ssp
    system = read_system(ssp, label, limits)
    start, stop, h, n = experiment(system, stop_time, step_size, limits)
    ends = {(b, bc) for _, _, b, bc in system.connections}
    for comp, c in system.components.items():
        for name, kind, _ in c.connectors:
            if kind == "input" and (comp, name) not in ends:
                raise SspError(
                    f"{label}: input connector {comp}.{name} is not connected (fmpy's "
                    f"SSP master needs a connection for every input connector)"
                )
    # fmpy ignores ParameterBindings: give it the .ssv values as one parameter set whose names
    # carry the component path, which its parameter_set argument applies before initialisation
    pset = ParameterSet(
        name="ssv",
        parameters=[
            Parameter(name=f"{comp}.{name}", type=type_, value=value)
            for comp, c in system.components.items()
            for name, type_, value in c.parameters
        ],
    )
    columns = system.recorded()
    keys = [f"{comp}.{name}" for comp, name, _ in columns]
    last = list(system.components)[-1]
    seen, observed, components = {}, [], {}
    bar = _progress.bar(n, "step", progress)
    original = fss.do_step

    def do_step(component, time, step):
        if interrupt.requested() is not None:
            raise _Stop()
        components[component.name] = component
        original(component, time, step)
        seen[component.name] = {c.name: c.value for c in component.connectors}
        if component.name == last and len(observed) < n:
            observed.append(
                [start + (len(observed) + 1) * h] + [seen[comp][name] for comp, name, _ in columns]
            )
            if bar is not None:
                bar.update(1)

    log = io.StringIO()  # fmpy prints the FMUs' log messages: keep them for the error line
    scratch = Path(tempfile.mkdtemp(prefix="tav_fmpy_"))
    old_tempdir, tempfile.tempdir = tempfile.tempdir, str(scratch)
    fss.do_step = do_step
    try:
        with contextlib.redirect_stdout(log), interrupt.deferred():
            result = fss.simulate_ssp(
                str(ssp), start_time=start, stop_time=stop, step_size=h, parameter_set=pset
            )
    except _Stop:
        for c in components.values():  # fmpy's master has no clean-up of its own
            with contextlib.suppress(Exception):
                c.fmu.terminate()
                c.fmu.freeInstance()
        raise PartialSystemRun(interrupt.requested(), keys, observed) from None
    except Exception as e:
        errors = [x for x in log.getvalue().splitlines() if x.startswith("[ERROR]")]
        why = f": {errors[0][len('[ERROR]') :].strip()}" if errors else ""
        if "discard" in str(e).lower():
            why += (
                " (a component ended the run, e.g. TAV reached orbit, rest or the ground; "
                "fmpy's SSP master then raises and drops every result: use --importer "
                "libcosim or an earlier --stop-time)"
            )
        raise SspError(f"fmpy failed: {str(e).rstrip('.')}{why}") from None
    finally:
        fss.do_step = original
        tempfile.tempdir = old_tempdir
        shutil.rmtree(scratch, ignore_errors=True)
        if bar is not None:
            bar.close()
    sys.stdout.write(log.getvalue())
    missing = [k for k in keys if k not in result.dtype.names]
    if missing:
        raise SspError(f"fmpy's result has no column {missing[0]!r}")
    is_input = [kind == "input" for kind in system.kinds(columns)]
    rows = []
    previous = [0.0 if inp else None for inp in is_input]  # fmpy starts every connector at 0
    for k, row in enumerate(result):
        # fmpy loops `while time < stop: time += h`: with a step that is not exact in binary it
        # takes an extra step past the stop time, dropped here
        if k + 1 > n:
            break
        values = [row[key].item() for key in keys]
        # fmpy stamps a row with the start of the step it ends: it holds t_{k+1}. Its input
        # connectors hold the value for the *next* step; the CSV convention (libcosim's) is the
        # value the component held over the step that ended at the row's time
        used = [prev if inp else v for inp, prev, v in zip(is_input, previous, values)]
        previous = values
        rows.append([start + (k + 1) * h] + used)
    return keys, rows
