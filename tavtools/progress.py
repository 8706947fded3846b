"""The progress bars of the `tav` commands (tqdm, on stderr): communication steps of a flight or
an SSP run, points of a sweep, rows of a large table being written."""

from __future__ import annotations

import sys
from typing import Any, Optional


def bar(
    total: int,
    unit: str,
    progress: Optional[bool] = None,
    desc: Optional[str] = None,
    delay: Optional[float] = None,
) -> Any:
    """A tqdm bar over `total` units, or None. progress: True (always shown), False (never:
    None is returned) or None (on a terminal, once the work has taken 2 s). delay: seconds
    before the bar appears (default 2 with progress None, else 0)."""
    if progress is False:
        return None
    from tqdm import tqdm

    if delay is None:
        delay = 2.0 if progress is None else 0.0
    return tqdm(
        total=total,
        unit=unit,
        desc=desc,
        file=sys.stderr,
        leave=False,
        mininterval=0.5,
        disable=None if progress is None else False,
        delay=delay,
    )
