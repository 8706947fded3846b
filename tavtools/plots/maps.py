"""Contours of a closed-form map (tavtools.maps) over two of its grid axes, one panel per
body, with the region where the equilibrium assumptions break hatched (`tav map --plot`)."""

from __future__ import annotations

from typing import Any, Optional

import numpy as np

from ..maps import GRID_AXES, QUANTITIES, Map, default_quantity
from .common import pyplot, short_title

#: what the contour plot multiplies a stored value by (m -> km, rad -> deg); the labels of
#: maps.QUANTITIES name the plotted unit
PLOT_SCALE = {"D_orbit": 1e-3, "D_glide": 1e-3, "theta_0": 180.0 / np.pi}


def contour_figure(
    m: Map,
    quantity: Optional[str] = None,
    x: str = "upsilon_0",
    y: str = "Lambda",
    title: Optional[str] = None,
) -> Any:
    """Filled contours of one quantity over two grid axes, one panel per body, with a common
    colour scale; hatched where the equilibrium assumptions break, blank where the limit is never
    reached (inf) or v0 >= v_o. The axis not drawn must have a single value."""
    plt = pyplot()
    from matplotlib.colors import LogNorm
    from matplotlib.patches import Patch

    quantity = quantity or default_quantity(m)
    if quantity not in QUANTITIES:
        raise ValueError(f"quantity = {quantity!r} is not one of {', '.join(QUANTITIES)}")
    for name, a in (("x", x), ("y", y)):
        if a not in GRID_AXES:
            raise ValueError(f"{name} = {a!r} is not one of {', '.join(GRID_AXES)}")
    if x == y:
        raise ValueError(f"x and y are both {x!r}")
    (rest,) = [a for a in GRID_AXES if a not in (x, y)]
    if len(m.axis(rest)) != 1:
        raise ValueError(
            f"{rest} has {len(m.axis(rest))} values: a contour plot over {x} and {y} "
            f"needs a single {rest}"
        )
    for a in (x, y):
        if len(m.axis(a)) < 2:
            raise ValueError(f"{a} has a single value: a contour plot needs at least 2 along {a}")
    order = [GRID_AXES.index(a) + 1 for a in (y, x)]  # rows y, columns x

    def plane(name, p):
        arr = np.take(m.data[name][p], 0, axis=GRID_AXES.index(rest))
        return arr if order[0] < order[1] else arr.T

    scale = PLOT_SCALE.get(quantity, 1.0)
    Z = [
        np.where(np.isfinite(plane(quantity, p)), plane(quantity, p) * scale, np.nan)
        for p in range(len(m.bodies))
    ]
    finite = np.concatenate([z[np.isfinite(z)] for z in Z]) if Z else np.array([])
    label = QUANTITIES[quantity][0]
    n = len(m.bodies)
    ncol = 2 if n == 4 else min(n, 3)
    nrow = int(np.ceil(n / ncol))
    fig, axes = plt.subplots(
        nrow,
        ncol,
        figsize=(4.2 * ncol + 1.6, 3.3 * nrow + 1.0),
        squeeze=False,
        sharex=True,
        sharey=True,
        layout="constrained",
    )
    norm, levels = None, 14
    decades = None
    if finite.size and finite.min() > 0 and finite.max() / finite.min() > 100:
        # quarter-decade levels, ticks on the decades
        lo = np.floor(4 * np.log10(finite.min())) / 4
        hi = np.ceil(4 * np.log10(finite.max())) / 4
        levels = 10.0 ** np.arange(lo, hi + 0.125, 0.25)
        norm = LogNorm(levels[0], levels[-1])
        decades = 10.0 ** np.arange(np.ceil(lo), np.floor(hi) + 1)
    elif finite.size:
        lo, hi = finite.min(), finite.max()
        levels = np.linspace(lo, hi if hi > lo else lo + 1.0, 15)
    X, Y = np.meshgrid(m.axis(x), m.axis(y))
    cs = None
    for p, ax in enumerate(axes.flat):
        if p >= n:
            ax.set_visible(False)
            continue
        body = m.bodies[p]
        if np.isfinite(Z[p]).any():
            cs = ax.contourf(X, Y, Z[p], levels=levels, norm=norm, cmap="viridis")
            cs.set_gid(f"{quantity} {body.name}")
        breaks = (plane("applicable", p) & ~plane("equilibrium_ok", p)).astype(float)
        if breaks.any():
            h = ax.contourf(X, Y, breaks, levels=[0.5, 1.5], colors="none", hatches=["///"])
            h.set_gid(f"breaks {body.name}")
            ax.contour(X, Y, breaks, levels=[0.5], colors="k", linewidths=0.8)
        if x == "upsilon_0" and body.upsilon_o <= m.upsilon_0.max():
            ax.axvline(body.upsilon_o, color="k", ls=":", lw=1, gid=f"v_o {body.name}")
        ax.set_title(body.name)
        ax.set_xlabel(x if x != "upsilon_0" else "upsilon_0 = V0/V_H")
        ax.set_ylabel(y if y != "Lambda" else "Lambda = L/D")
    if cs is not None:
        cb = fig.colorbar(cs, ax=[a for a in axes.flat if a.get_visible()], shrink=0.9)
        cb.set_label(label)
        if decades is not None:
            cb.set_ticks(decades)
    fixed = f"{rest} = {m.axis(rest)[0]:g}"
    hatch = Patch(
        facecolor="none",
        edgecolor="k",
        hatch="///",
        label=f"equilibrium doubtful: |theta| > {m.theta_limit:g} rad "
        f"({np.degrees(m.theta_limit):.2g} deg) or "
        f"upsilon < {m.upsilon_limit:g}",
    )
    vo = plt.Line2D([], [], color="k", ls=":", lw=1, label="v_o (blank beyond: v0 >= v_o)")
    fig.legend(
        handles=[hatch, vo], loc="outside lower center", fontsize="small", ncols=2, frameon=False
    )
    fig.suptitle(
        short_title(title)
        if title
        else f"{label}, {fixed}\n(closed forms VI, VII; blank: never reached)"
    )
    return fig
