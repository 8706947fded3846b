"""dispersion_figure: a Monte Carlo set (tav montecarlo) as histograms of its main summary
columns, the percentiles marked, and a footprint of two columns with the 3-sigma ellipse."""

from __future__ import annotations

from typing import Any, Dict, Optional, Sequence, Tuple

import numpy as np

from .common import pyplot, short_title

#: the columns drawn as histograms, in this order, where they vary
HISTOGRAMS = ("D_end", "t_end", "max_load_factor", "max_q", "V_end", "h_end")
#: the percentiles marked on every histogram (-3, 0, +3 sigma of a normal)
MARKED = ("p0.135", "p50", "p99.865")


def _label(name: str, units: Dict[str, str]) -> str:
    u = units.get(name) or ""
    return f"{name} [{u}]" if u and u != "1" else name


def ellipse(x: np.ndarray, y: np.ndarray, k: float = 3.0, n: int = 181) -> Optional[tuple]:
    """The points of the k-sigma ellipse of (x, y): Mahalanobis distance k from the mean under
    the sample covariance. None when the covariance is singular (a column constant)."""
    c = np.cov(np.vstack([x, y]))
    if not np.all(np.isfinite(c)) or np.linalg.det(c) <= 0:
        return None
    w, v = np.linalg.eigh(c)
    a = np.linspace(0, 2 * np.pi, n)
    circle = np.vstack([np.cos(a), np.sin(a)]) * k * np.sqrt(w)[:, None]
    pts = v @ circle
    return x.mean() + pts[0], y.mean() + pts[1]


def dispersion_figure(
    table: Dict[str, np.ndarray],
    stats: Sequence[dict],
    units: Dict[str, str],
    footprint: Tuple[str, str] = ("t_end", "D_end"),
    title: Any = None,
) -> Any:
    """Histograms of HISTOGRAMS (those that vary over the samples that flew) with MARKED drawn
    as vertical lines (gid "p0.135", ...), and the footprint: footprint[1] against
    footprint[0] for every sample 1..N that flew, the nominal (sample 0) as a star, the 3-sigma
    ellipse (gid "ellipse_3sigma")."""
    from ..montecarlo.stats import ok_mask

    plt = pyplot()
    by = {s["column"]: s for s in stats}
    flew = ok_mask(table)
    ok = flew & (table["sample"] >= 1)
    shown = [
        c
        for c in HISTOGRAMS
        if c in table and by.get(c, {}).get("n") and by[c]["max"] > by[c]["min"]
    ][:5]
    n = len(shown) + 1
    cols = 3
    rows = -(-n // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4.6 * cols, 3.6 * rows), squeeze=False)
    flat = list(axes.ravel())
    for ax, name in zip(flat, shown):
        x = np.asarray(table[name], float)[ok]
        x = x[np.isfinite(x)]
        ax.hist(x, bins=min(60, max(10, int(np.sqrt(len(x))))), color="tab:blue", alpha=0.75)
        s = by[name]
        for key, style in zip(MARKED, ("--", "-", "--")):
            line = ax.axvline(
                s[key], color="tab:red", ls=style, lw=1.2, label=f"{key} {s[key]:.4g}"
            )
            line.set_gid(key)
        ax.set_xlabel(_label(name, units))
        ax.set_ylabel("samples")
        ax.legend(fontsize=7)
    ax = flat[len(shown)]
    fx, fy = footprint
    x = np.asarray(table[fx], float)[ok]
    y = np.asarray(table[fy], float)[ok]
    good = np.isfinite(x) & np.isfinite(y)
    x, y = x[good], y[good]
    pts = ax.scatter(x, y, s=4, alpha=0.5, color="tab:blue", label=f"{len(x)} samples")
    pts.set_gid("samples")
    nominal = table["sample"] == 0
    if nominal.any() and flew[nominal][0]:
        star = ax.scatter(
            np.asarray(table[fx], float)[nominal],
            np.asarray(table[fy], float)[nominal],
            marker="*",
            s=120,
            color="black",
            label="nominal (sample 0)",
        )
        star.set_gid("nominal")
    e = ellipse(x, y) if len(x) > 2 else None
    if e is not None:
        (line,) = ax.plot(*e, color="tab:red", lw=1.5, label="3-sigma ellipse")
        line.set_gid("ellipse_3sigma")
    ax.set_xlabel(_label(fx, units))
    ax.set_ylabel(_label(fy, units))
    ax.set_title("footprint", fontsize=10)
    ax.legend(fontsize=7)
    for ax in flat[len(shown) + 1 :]:
        ax.set_visible(False)
    refused = int(np.sum(~flew & (table["sample"] >= 1)))
    head = short_title(title)
    fig.suptitle(
        f"{head}\n{int(np.sum(table['sample'] >= 1))} samples, {refused} refused", fontsize=11
    )
    fig.tight_layout()
    return fig
