"""Trajectories from `tav simulate` tables: four panels against tau or t, and the figure of
`tav run`'s mission (altitude against range).

Trajectory tables are dicts of numpy columns (tavtools.tables.read_table) or fmpy's structured
results: `time`, `tau`, `upsilon`, `mu`, `theta`, `Delta`, and in planet mode `V`, `h`, `D`
(zero when planet = 0). At a stop (orbit, rest, ground) fmpy records the stop state at the
start of the last step; the FMU's `tau` output and `event_time` hold the exact time, and the
time axis uses them.
"""

from __future__ import annotations

from typing import Any, Optional, Sequence

import numpy as np

from ..mission import PLANET_NAME, Mission
from ..tables import columns
from .common import planet_mode, pyplot, shade_thrust, short_title, time_axis


def trajectory_figure(tables: Sequence[tuple], x: str = "tau", title: Optional[str] = None) -> Any:
    """Four panels against tau or t: upsilon; altitude (planet mode) or mu (log); theta; Delta.

    tables: a list of (label, table). Each table adds one line to each panel."""
    plt = pyplot()
    tables = [(label, columns(t)) for label, t in tables]
    if not tables:
        raise ValueError("no trajectory to plot")
    dimensional = all(planet_mode(c) for _, c in tables)
    fig, axes = plt.subplots(2, 2, figsize=(10, 6.5), sharex=True)
    ax_v, ax_h, ax_th, ax_d = axes.flat
    for label, c in tables:
        for name in ("upsilon", "mu", "theta", "Delta"):
            if name not in c:
                raise ValueError(f"table {label!r} has no {name!r} column")
        t, xlabel = time_axis(c, x)
        ax_v.plot(t, c["upsilon"], label=label)
        if dimensional:
            ax_h.plot(t, np.asarray(c["h"], float) / 1e3, label=label)
        else:
            mu = np.asarray(c["mu"], float)
            ax_h.plot(t[mu > 0], mu[mu > 0], label=label)
        ax_th.plot(t, np.degrees(np.asarray(c["theta"], float)), label=label)
        ax_d.plot(t, c["Delta"], label=label)
    ax_v.set_ylabel("upsilon = V/V_H")
    if dimensional:
        ax_h.set_ylabel("altitude h [km]")
    else:
        ax_h.set_ylabel("mu (pressure altitude)")
        ax_h.set_yscale("log")
        ax_h.invert_yaxis()  # low mu is high altitude
    ax_th.set_ylabel("theta [deg]")
    ax_d.set_ylabel("Delta = D/(2H)")
    for ax in axes[1]:
        ax.set_xlabel(xlabel)
    for ax in axes.flat:
        ax.grid(True, alpha=0.3)
    if len(tables) == 1 and "eta" in tables[0][1]:
        c = tables[0][1]
        t, _ = time_axis(c, x)
        spans = [shade_thrust(ax, t, c["eta"], "thrust (eta > 0)") for ax in axes.flat]
        if spans[0] is not None:
            ax_v.legend(handles=[spans[0]], fontsize="small")
    if len(tables) > 1:
        ax_v.legend(fontsize="small")
    fig.suptitle(short_title(title or ", ".join(label for label, _ in tables)))
    fig.tight_layout()
    return fig


def split_points(cols: dict) -> list:
    """A long table with a `point` column (tav sweep --trajectories) as a list of (label,
    table), one per point; any other table as one (None, table)."""
    if "point" not in cols:
        return [(None, cols)]
    point = np.asarray(cols["point"])
    out = []
    for p in dict.fromkeys(point.tolist()):
        sel = point == p
        part = {k: np.asarray(v)[sel] for k, v in cols.items()}
        label = str(part["label"][0]) if "label" in part else f"point {int(p)}"
        out.append((label, part))
    return out


def start_state(result: np.ndarray, mission: Mission) -> str:
    """One line: the state the flight starts from (the first row) and the inputs flown."""
    r0 = result[0]
    planet = PLANET_NAME[mission.planet]
    burn = [s for s in mission.schedule if "eta" in s]
    cut = next((s["t"] for s in burn if s["eta"] == 0.0), None)
    inputs = (
        f"eta = {burn[0]['eta']:g}" + (f" until t = {cut:g} s, then 0" if cut else "")
        if burn
        else "eta = 0"
    )
    lam = next((s["Lambda"] for s in mission.schedule if "Lambda" in s), None)
    return (
        f"start: {planet}, dynamics {mission.parameters.get('dynamics')}, "
        f"V = {r0['V']:.0f} m/s, h = {r0['h'] / 1e3:.1f} km (equilibrium altitude), "
        f"theta = {np.degrees(r0['theta']):.2f} deg, m/m0 = {r0['mass_ratio']:.2f}; "
        f"{inputs}" + (f", L/D = {lam:g}" if lam is not None else "")
    )


def mission_figure(result: np.ndarray, mission: Mission) -> Any:
    """`tav run`'s figure of a planet-mode flight: altitude against range (the flight's shape,
    the boost drawn thick), with V, theta and the mass ratio against time beside it (the boost
    shaded); the title and the start state on top."""
    plt = pyplot()
    t, D, h = result["time"], result["D"] / 1e3, result["h"] / 1e3
    fig = plt.figure(figsize=(11, 7))
    grid = fig.add_gridspec(3, 2, width_ratios=(1.6, 1.0))
    ax = fig.add_subplot(grid[:, 0])
    ax.plot(D, h, color="C0", label="trajectory")
    burn = result["eta"] > 0
    ax.plot(D[burn], h[burn], color="tab:orange", lw=3, label="boost (eta > 0)")
    ax.plot(D[:1], h[:1], "o", color="k", label="start")
    ax.plot(D[-1:], h[-1:], "x", color="k", ms=8, label="end")
    ax.set_xlabel("range D [km]")
    ax.set_ylabel("altitude h [km]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small", loc="upper right")
    right = [fig.add_subplot(grid[i, 1]) for i in range(3)]
    for a, (name, label, scale) in zip(
        right,
        [
            ("V", "V [km/s]", 1e-3),
            ("theta", "theta [deg]", 180 / np.pi),
            ("mass_ratio", "m/m0", 1.0),
        ],
    ):
        a.plot(t, result[name] * scale, color="C0")
        a.set_ylabel(label)
        a.grid(True, alpha=0.3)
        shade_thrust(a, t, result["eta"])
    right[-1].set_xlabel("t [s]")
    for a in right[:-1]:
        a.sharex(right[-1])
        a.tick_params(labelbottom=False)
    fig.suptitle(
        short_title(mission.title) + "\n" + start_state(result, mission), fontsize="medium"
    )
    fig.tight_layout()
    return fig
