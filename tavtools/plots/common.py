"""What every figure of the `tav` commands shares: the Agg backend, one-line titles, the
shading of a thrust phase, the time axis of a trajectory table and saving a figure."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Optional, Union

import numpy as np

from ..simulate import exact_times

TITLE_CHARACTERS = 90  # a title on a figure is cut to this length


def pyplot() -> Any:
    """matplotlib.pyplot on the Agg backend (nothing is shown)."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def short_title(text: Any, n: int = TITLE_CHARACTERS) -> str:
    """A title for a figure: one line of at most n characters (cut with '...')."""
    text = " ".join(str(text or "").split())
    return text if len(text) <= n else text[: n - 3].rstrip() + "..."


def shade_thrust(ax: Any, t: Any, eta: Any, label: Optional[str] = None) -> Any:
    """Shade where the engine burns (eta > 0); fmpy records at each communication point the
    input held over the step that ends there. Returns the last span (or None)."""
    burn = np.asarray(eta, float) > 0
    edges = np.flatnonzero(np.diff(np.concatenate([[0], burn.astype(int), [0]])))
    span = None
    for a, b in zip(edges[::2], edges[1::2]):
        span = ax.axvspan(t[max(a - 1, 0)], t[b - 1], color="tab:orange", alpha=0.12, lw=0)
        span.set_gid("thrust")
    if span is not None and label:
        span.set_label(label)
    return span


def planet_mode(cols: dict) -> bool:
    """True if the table comes from planet mode (dimensional V, h filled in)."""
    return "V" in cols and "h" in cols and bool(np.any(np.asarray(cols["V"], float) > 0))


def time_axis(cols: dict, x: str = "tau") -> tuple:
    """(values, label) of the time axis: the FMU's tau output, or t with the stop row's time
    replaced by the FMU's exact event_time (tavtools.simulate.exact_times)."""
    if x == "tau":
        if "tau" not in cols:
            raise ValueError("the table has no 'tau' column")
        return np.asarray(cols["tau"], float), "tau = t/t_H"
    if x != "t":
        raise ValueError(f"x = {x!r} is not one of 'tau', 't'")
    return exact_times(cols), "t [s]" if planet_mode(cols) else "t (= tau)"


def save(fig: Any, path: Union[str, Path], dpi: int = 100) -> Path:
    """Write the figure (its format from the suffix: .png, .pdf or .svg) under a temporary name,
    renamed at the end, and close it; returns the path."""
    from ..tables import atomic

    plt = pyplot()
    path = Path(path)
    try:
        with atomic(path) as tmp:
            fig.savefig(tmp, dpi=dpi, format=path.suffix.lstrip(".").lower() or "png")
    finally:
        plt.close(fig)
    return path
