"""The figure of `tav fidelity` (tavtools.fidelity): every level's altitude against velocity and
against range, and one panel of each level's differences from the reference."""

from __future__ import annotations

from typing import Any, Optional, Sequence

import numpy as np

from ..fidelity import differences
from .common import pyplot, short_title

#: the differences shown, as the table names them
BARS = (
    ("time", "time"),
    ("range", "range"),
    ("peak_deceleration", "peak decel."),
    ("peak_q", "peak q"),
)


def fidelity_figure(rows: Sequence[Any], ref: Optional[Any], title: Optional[str] = None) -> Any:
    """Three panels: h against V and h against D for every level flown (the reference drawn
    black and thick; level 4 solid, levels 1-3 dashed); the percent differences of time,
    range, peak deceleration and peak q from the reference, one group of bars per level."""

    plt = pyplot()
    fig = plt.figure(figsize=(11, 8))
    grid = fig.add_gridspec(2, 2, height_ratios=(1.2, 1))
    ax_hv, ax_hd = fig.add_subplot(grid[0, 0]), fig.add_subplot(grid[0, 1])
    ax_d = fig.add_subplot(grid[1, :])
    flown = [r for r in rows if r.flown]
    if not flown:
        raise ValueError("no level flew: nothing to plot")
    for i, r in enumerate(flown):
        c = r.curves
        label = r.setting.label + (" (reference)" if r is ref else "")
        style = (
            dict(color="k", lw=2.2, zorder=5)
            if r is ref
            else dict(color=f"C{i % 10}", lw=1.2, ls="-" if r.setting.dynamics == 4 else "--")
        )
        for ax, x in ((ax_hv, c["V"] / 1e3), (ax_hd, c["D"] / 1e3)):
            (line,) = ax.plot(x, c["h"] / 1e3, label=label, **style)
            line.set_gid(label)
    ax_hv.set_xlabel("V [km/s]")
    ax_hd.set_xlabel("range D [km]")
    for ax in (ax_hv, ax_hd):
        ax.set_ylabel("altitude h [km]")
        ax.grid(True, alpha=0.3)
    ax_hv.invert_xaxis()  # a glide runs from fast to slow
    ax_hd.legend(fontsize="x-small", loc="upper right")
    diffs = differences(rows, ref)
    others = [(r, d) for r, d in zip(rows, diffs) if r.flown and r is not ref]
    x = np.arange(len(others))
    width = 0.8 / len(BARS)
    for k, (key, name) in enumerate(BARS):
        values = [d[key] for _, d in others]
        bars = ax_d.bar(x + (k - (len(BARS) - 1) / 2) * width, values, width, label=name)
        for patch in bars.patches:
            patch.set_gid(f"d_{key}")
    ax_d.axhline(0.0, color="k", lw=0.8)
    ax_d.set_xticks(x)
    ax_d.set_xticklabels([r.setting.label for r, _ in others], fontsize="small", rotation=15)
    ref_label = ref.setting.label if ref is not None else "none"
    ax_d.set_ylabel(f"difference from {ref_label} [%]")
    ax_d.legend(fontsize="small", ncol=len(BARS))
    ax_d.grid(True, axis="y", alpha=0.3)
    fig.suptitle(short_title(title or "every level"))
    fig.tight_layout()
    return fig


__all__ = ["fidelity_figure"]
