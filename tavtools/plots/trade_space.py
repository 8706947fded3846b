"""The trade space of a sweep (`tav sweep --plot`): one summary column over the swept axes.

Two swept axes: filled contours of the column over the grid (a heat map where an axis is not
numeric, the planets say), refused points blank and marked with a cross; one axis: the column
against it; more: one panel per value of the third axis (further axes at their first value, the
title says so); a zip sweep (no grid): the points coloured by the column over its first two
names. The contour set carries gid "trade-space", the crosses "refused", so tests read back what
is drawn.
"""

from __future__ import annotations

from typing import Any, Optional, Sequence

import numpy as np

from .common import pyplot, short_title

#: the columns shown in other units than the table's (m -> km), with the unit shown
SHOWN = {"D_end": (1e-3, "km"), "h_end": (1e-3, "km")}
MAX_PANELS = 12


def _label(column: str, unit: Optional[str]) -> tuple:
    scale, shown = SHOWN.get(column, (1.0, unit or "-"))
    return scale, f"{column} [{shown}]"


def _axis_values(values: Sequence[Any]) -> tuple:
    """(numbers, tick labels or None): numbers for a numeric axis, else positions 0..n-1."""
    try:
        return np.array([float(v) for v in values]), None
    except (TypeError, ValueError):
        return np.arange(len(values), dtype=float), [str(v) for v in values]


def _panel(ax, x, y, Z, ok, norm_levels, xticks, yticks, xname, yname):
    """One panel over x (columns) and y (rows): contours, or a heat map for a text axis."""
    levels = norm_levels
    Zm = np.ma.masked_invalid(np.where(ok, Z, np.nan))
    drawn = None
    if xticks is None and yticks is None and len(x) > 1 and len(y) > 1 and Zm.count() >= 3:
        X, Y = np.meshgrid(x, y)
        drawn = ax.contourf(X, Y, Zm, levels=levels, cmap="viridis", extend="neither")
    else:
        drawn = ax.pcolormesh(
            _edges(x), _edges(y), Zm, cmap="viridis", vmin=levels[0], vmax=levels[-1]
        )
    drawn.set_gid("trade-space")
    bad = ~ok
    if bad.any():
        X, Y = np.meshgrid(x, y)
        _crosses(ax, X[bad], Y[bad], ms=6)
    if xticks is not None:
        ax.set_xticks(x, xticks)
    if yticks is not None:
        ax.set_yticks(y, yticks)
    ax.set_xlabel(xname)
    ax.set_ylabel(yname)
    return drawn


def _crosses(ax, x, y, legend=False, ms=7):
    """The refused (or failed) points, crossed out."""
    ax.plot(x, y, "x", color="tab:red", ms=ms, mew=1.5, gid="refused", label="refused or failed")
    if legend:
        ax.legend(fontsize="small")


def _edges(c):
    c = np.asarray(c, float)
    if len(c) == 1:
        return np.array([c[0] - 0.5, c[0] + 0.5])
    mid = (c[1:] + c[:-1]) / 2
    return np.concatenate([[c[0] - (mid[0] - c[0])], mid, [c[-1] + (c[-1] - mid[-1])]])


def _levels(z):
    finite = z[np.isfinite(z)]
    if not finite.size:
        return np.linspace(0.0, 1.0, 15)
    lo, hi = float(finite.min()), float(finite.max())
    return np.linspace(lo, hi if hi > lo else lo + (abs(lo) or 1.0) * 1e-6, 15)


def trade_space_figure(
    names: Sequence[str],
    axes_values: Sequence[Sequence[Any]],
    mode: str,
    points: Sequence[dict],
    value: np.ndarray,
    ok: np.ndarray,
    column: str,
    units: Optional[dict] = None,
    title: Optional[str] = None,
) -> Any:
    """The figure of `column` (value[i] for point i, ok[i] False where the point was refused or
    failed) over a sweep's axes (names, their lists of values, product or zip mode; points: the
    points in order, used in zip mode); units: {column or name: unit} for the labels."""
    plt = pyplot()
    units = units or {}
    scale, label = _label(column, units.get(column))
    names = list(names)
    axis = {n: (f"{n} [{units[n]}]" if units.get(n) not in (None, "text") else n) for n in names}
    z = np.where(ok, np.asarray(value, float), np.nan) * scale
    ok = np.asarray(ok, bool) & np.isfinite(z)
    levels = _levels(z)
    note = ""
    if mode == "zip" or len(names) == 1:
        fig, ax = plt.subplots(figsize=(7.0, 4.6), layout="constrained")
        if len(names) == 1:
            x, ticks = _axis_values(
                axes_values[0] if mode != "zip" else [p[names[0]] for p in points]
            )
            ax.plot(x[ok], z[ok], "o-", color="tab:blue", ms=4, gid="trade-space", label=column)
            if (~ok).any():
                lo = np.nanmin(z) if ok.any() else 0.0
                _crosses(ax, x[~ok], np.full((~ok).sum(), lo), legend=True)
            if ticks is not None:
                ax.set_xticks(x, ticks)
            ax.set_xlabel(axis[names[0]])
            ax.set_ylabel(label)
        else:
            x, xt = _axis_values([p[names[0]] for p in points])
            y, yt = _axis_values([p[names[1]] for p in points])
            sc = ax.scatter(
                x[ok],
                y[ok],
                c=z[ok],
                cmap="viridis",
                vmin=levels[0],
                vmax=levels[-1],
                s=24,
                gid="trade-space",
            )
            if (~ok).any():
                _crosses(ax, x[~ok], y[~ok], legend=True)
            if xt is not None:
                ax.set_xticks(x, xt)
            if yt is not None:
                ax.set_yticks(y, yt)
            ax.set_xlabel(axis[names[0]])
            ax.set_ylabel(axis[names[1]])
            fig.colorbar(sc, ax=ax).set_label(label)
            if len(names) > 2:
                note = f" (zip sweep: coloured over {names[0]} and {names[1]})"
        fig.suptitle(short_title(title or f"tav sweep: {label}", 72) + note)
        return fig
    shape = tuple(len(v) for v in axes_values)
    Z, OK = z.reshape(shape), ok.reshape(shape)
    # rows y = the first name, columns x = the second (the grid's fastest axis after it)
    y, yt = _axis_values(axes_values[0])
    x, xt = _axis_values(axes_values[1])
    if len(names) == 2:
        panels = [(None, Z, OK)]
    else:
        fixed = [f"{n} = {v[0]}" for n, v in zip(names[3:], axes_values[3:])]
        if fixed:
            note = f" ({', '.join(fixed)})"
        third = list(range(shape[2]))
        if len(third) > MAX_PANELS:
            third = sorted({int(round(k)) for k in np.linspace(0, shape[2] - 1, MAX_PANELS)})
            note += f" ({len(third)} of {shape[2]} values of {names[2]})"
        sub = (slice(None), slice(None))
        rest = (0,) * (len(names) - 3)
        panels = [
            (f"{names[2]} = {axes_values[2][k]}", Z[sub + (k,) + rest], OK[sub + (k,) + rest])
            for k in third
        ]
    n = len(panels)
    ncol = min(n, 3)
    nrow = int(np.ceil(n / ncol))
    fig, axs = plt.subplots(
        nrow,
        ncol,
        figsize=(4.4 * ncol + 1.4, 3.5 * nrow + 1.0),
        squeeze=False,
        sharex=True,
        sharey=True,
        layout="constrained",
    )
    drawn = None
    for k, ax in enumerate(axs.flat):
        if k >= n:
            ax.set_visible(False)
            continue
        head, Zk, OKk = panels[k]
        drawn = _panel(ax, x, y, Zk, OKk, levels, xt, yt, axis[names[1]], axis[names[0]])
        if head:
            ax.set_title(head, fontsize="medium")
    cb = fig.colorbar(drawn, ax=[a for a in axs.flat if a.get_visible()], shrink=0.9)
    cb.set_label(label)
    refused = int((~ok).sum())
    tail = f"; {refused} refused or failed (x)" if refused else ""
    fig.suptitle(short_title(title or f"tav sweep: {label}", 72 if n == 1 else 110) + note + tail)
    return fig
