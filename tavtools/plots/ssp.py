"""The figure of an SSP run (`tav ssp run`): one panel per recorded connector worth one."""

from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np

from ..ssp.reader import System, table_units
from .common import pyplot, short_title


def panels(columns: Sequence[str], rows: Sequence[Sequence[float]], system: System) -> list:
    """The columns worth a panel: not an input fed by a connection (it repeats the output it
    comes from, a step later), not constant, not a copy of the time axis; [(column, values)]."""
    fed = {f"{b}.{bc}" for _, _, b, bc in system.connections}
    t = [r[0] for r in rows]
    out = []
    for i, name in enumerate(columns, start=1):
        values = [r[i] for r in rows]
        if name in fed or len(set(values)) <= 1 or values == t:
            continue
        if any(values == v for _, v in out):
            continue
        out.append((name, values))
    return out


def ssp_figure(
    columns: Sequence[str], rows: Sequence[Sequence[float]], title: str, system: System
) -> Any:
    """One panel per column worth one (panels), titled with its unit; theta in deg."""
    plt = pyplot()
    u = table_units(system)
    shown = panels(columns, rows, system)
    t = [row[0] for row in rows]
    ncol = 3
    nrow = max(1, math.ceil(len(shown) / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(12, 2.4 * nrow + 0.8), sharex=True, squeeze=False)
    for i, ax in enumerate(axes.flat):
        if i >= len(shown):
            ax.set_visible(False)
            continue
        name, values = shown[i]
        unit = u.get(name)
        if unit == "rad":
            values, unit = list(np.degrees(values)), "deg"
        elif unit == "1" and name.endswith("time"):
            unit = "tau"  # a time in the master's unit, non-dimensional with TAV planet 0
        ax.plot(
            t,
            values,
            drawstyle="steps-post" if name.endswith(("eta", "cutoff", "event")) else "default",
        )
        ax.set_title(f"{name} [{unit}]" if unit and unit != "code" else name, fontsize=9)
        ax.set_gid(name)
        ax.grid(True, alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("time [tau]" if u["time"] == "1" else "time [s]")
    for i in range(len(shown), nrow * ncol):  # a hidden panel's column shows its x axis above
        if i >= ncol:
            axes.flat[i - ncol].set_xlabel(axes[-1][0].get_xlabel())
            axes.flat[i - ncol].tick_params(labelbottom=True)
    fig.suptitle(short_title(title))
    fig.tight_layout()
    return fig
