"""The upsilon-mu corridor: the equilibrium line V.8 for several L/D and planets, the band
where equilibrium flight is doubtful, and trajectories overlaid (`tav plot --kind corridor`,
`tav sweep --plot`)."""

from __future__ import annotations

from typing import Any, Optional, Sequence

import numpy as np

from tavmodel import closed_forms as cf
from tavmodel import planets as _planets

from ..tables import columns
from .common import pyplot, short_title

#: the corridor's planet line styles
PLANET_STYLES = {"Earth": "-", "Mars": "--", "Venus": "-.", "Titan": ":"}
UPSILON_LARGE = 3.0  # below it upsilon is not large beside 1 (equilibrium doubtful)
#: colours of the corridor: cool ones for the V.8 lines (one per L/D), warm and dark ones for
#: the trajectories, so that a trajectory never takes an equilibrium line's colour
LINE_COLOURS = ["tab:blue", "tab:green", "tab:purple", "tab:cyan", "tab:olive", "tab:gray"]
TRAJECTORY_COLOURS = [
    "tab:red",
    "tab:orange",
    "black",
    "tab:brown",
    "tab:pink",
    "gold",
    "darkred",
    "saddlebrown",
]


def _arrows(ax, v, m, colour):
    """Direction markers: arrowheads where the flight has covered a quarter, half and three
    quarters of its travel in upsilon, each along the chord of the last 3 % of that travel (a
    phugoid's swings in mu do not turn the arrow)."""
    if len(v) < 3:
        return
    s = np.concatenate([[0.0], np.cumsum(np.abs(np.diff(v)))])
    if s[-1] <= 0:
        return
    for f in (0.25, 0.5, 0.75):
        k = min(max(int(np.searchsorted(s, f * s[-1])), 1), len(v) - 1)
        j = min(int(np.searchsorted(s, s[k] - 0.03 * s[-1])), k - 1)
        ax.annotate(
            "",
            xy=(v[k], m[k]),
            xytext=(v[j], m[j]),
            arrowprops=dict(arrowstyle="-|>", color=colour, lw=0, mutation_scale=22),
            gid="direction",
        )


def _body(p):
    """(name, upsilon_o) of a planet given by name, Planet or a bare upsilon_o number."""
    if isinstance(p, _planets.Planet):
        return p.name, p.upsilon_o
    if isinstance(p, (int, float, np.floating)) and not isinstance(p, bool):
        return f"upsilon_o = {float(p):g}", float(p)
    body = _planets.get(str(p))
    return body.name, body.upsilon_o


def corridor_figure(
    planets: Sequence[Any] = ("Earth", "Mars", "Venus", "Titan"),
    Lambda: Sequence[float] = (1, 2, 4, 8),
    trajectories: Sequence[tuple] = (),
    mu_range: tuple = (1e-5, 1e2),
    title: Optional[str] = None,
) -> Any:
    """The upsilon-mu plane: the equilibrium line V.8, v = (Lambda mu + 1/v_o^2)^(-1/2), for
    each Lambda (colour) and planet (line style), the band upsilon < 3 where equilibrium flight
    is doubtful, and trajectories (label, table) overlaid. mu is log-scaled and inverted, so
    altitude goes up."""
    plt = pyplot()
    from matplotlib.lines import Line2D

    bodies = [_body(p) for p in planets]
    if not bodies:
        raise ValueError("planets is empty: the corridor needs at least one planet")
    Lambdas = [float(L) for L in Lambda]
    for L in Lambdas:
        if not L > 0:
            raise ValueError(f"Lambda = {L!r} is outside the valid range (0, inf)")
    fig, ax = plt.subplots(figsize=(11.5, 6.2), layout="constrained")
    colours = {L: LINE_COLOURS[i % len(LINE_COLOURS)] for i, L in enumerate(Lambdas)}
    mu = np.logspace(np.log10(mu_range[0]), np.log10(mu_range[1]), 400)
    styles = {}
    for k, (name, v_o) in enumerate(bodies):
        style = PLANET_STYLES.get(name, [(0, (5, 1, 1, 1)), (0, (1, 2)), (0, (8, 2))][k % 3])
        styles[name] = style
        for L in Lambdas:
            v = cf.upsilon_V8(mu, L, v_o)
            (line,) = ax.plot(v, mu, color=colours[L], ls=style, lw=1.2)
            line.set_gid(f"V.8 {name} Lambda={L:g}")
    vmax = max(v_o for _, v_o in bodies)
    band = ax.axvspan(0, UPSILON_LARGE, color="0.85", alpha=0.5, lw=0, zorder=0)
    band.set_gid("upsilon < 3")
    handles = [Line2D([], [], color=colours[L], lw=2, label=f"V.8, L/D = {L:g}") for L in Lambdas]
    handles += [
        Line2D([], [], color="0.3", ls=styles[name], label=f"{name} (v_o = {v_o:.1f})")
        for name, v_o in bodies
    ]
    band.set_label("upsilon < 3: equilibrium doubtful")
    handles.append(band)
    trajectories = list(trajectories)
    for i, (label, table) in enumerate(trajectories):
        c = columns(table)
        v, m = np.asarray(c["upsilon"], float), np.asarray(c["mu"], float)
        keep = m > 0
        colour = TRAJECTORY_COLOURS[i % len(TRAJECTORY_COLOURS)]
        (line,) = ax.plot(
            v[keep], m[keep], color=colour, lw=2.0, alpha=0.9, label=short_title(label, 40)
        )
        line.set_gid(f"trajectory {label}")
        if keep.any():
            ax.plot(v[keep][:1], m[keep][:1], "o", color=colour, ms=6, zorder=5, gid="start")
            ax.plot(v[keep][-1:], m[keep][-1:], "s", color=colour, ms=5, zorder=5, gid="end")
            _arrows(ax, v[keep], m[keep], colour)
        handles.append(line)
        vmax = max(vmax, float(np.max(v)))
    if trajectories:
        handles.append(Line2D([], [], color="0.2", marker="o", ls="none", label="start"))
        handles.append(Line2D([], [], color="0.2", marker="s", ls="none", label="end"))
        handles.append(
            Line2D(
                [],
                [],
                color="0.2",
                marker=r"$\rightarrow$",
                ms=12,
                ls="none",
                label="direction of flight",
            )
        )
    ax.set_xlim(0, 1.03 * vmax)
    ax.set_ylim(mu_range[1], mu_range[0])
    ax.set_yscale("log")
    ax.set_xlabel("upsilon = V/V_H [1]")
    ax.set_ylabel("mu = (p/g)/(m/(C_D S)) [1]  (log; up = higher altitude)")
    ax.grid(True, which="major", alpha=0.3)
    fig.legend(handles=handles, fontsize="small", loc="outside right upper")
    ax.set_title(short_title(title or "upsilon-mu corridor: equilibrium flight V.8"))
    return fig
