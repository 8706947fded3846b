"""What a Monte Carlo set says: per summary column, the moments, the standard error of the mean
and the percentiles of the Gaussian sigma levels; the counts of refused samples and of each end.

The percentiles are numpy's (linear interpolation between order statistics) of the column over
the dispersed samples that flew (1..N with status ok; sample 0, the nominal flight, is apart).
p0.135/p99.865 and p2.275/p97.725 are where a normal distribution's -3/+3 and -2/+2 sigma lie:
the "3-sigma" values of an entry analysis, read from the samples, not from a fitted normal.
"""

from __future__ import annotations

import math
from typing import Dict, List, Sequence

import numpy as np

from tavmodel.codes import EVENTS

#: the percentiles reported (-3, -2, 0, +2, +3 sigma of a normal)
PERCENTILES = (0.135, 2.275, 50.0, 97.725, 99.865)
STAT_COLUMNS = (
    ["column", "unit", "n", "mean", "std", "se_mean", "min"]
    + [f"p{p:g}" for p in PERCENTILES]
    + ["max"]
)
#: the summary columns the statistics cover (those that are numbers of the flight)
COLUMNS = (
    "t_end",
    "D_end",
    "V_end",
    "h_end",
    "max_load_factor",
    "max_q",
    "max_abs_theta",
    "Delta_end",
    "upsilon_end",
    "mu_end",
    "mass_ratio_end",
    "crossrange_end",
    "latitude_end",
    "longitude_end",
    "heading_end",
)
#: how a flight can end, as the counts name them (event 0 with status ok: the stop time)
ENDS = tuple(EVENTS[k] for k in sorted(EVENTS) if k) + ("stop_time",)


def ok_mask(table: Dict[str, np.ndarray]) -> np.ndarray:
    """Which samples flew: the column "ok" (as the command collects them), else status "ok"
    (a per-sample table read back)."""
    return np.asarray(table["ok"] if "ok" in table else table["status"] == "ok", dtype=bool)


def statistics(table: Dict[str, np.ndarray], units: Dict[str, str]) -> List[dict]:
    """One dict per column of COLUMNS (keys STAT_COLUMNS), over the samples 1..N that flew."""
    ok = ok_mask(table) & (np.asarray(table["sample"]) >= 1)
    out = []
    for name in COLUMNS:
        x = np.asarray(table[name], dtype=float)[ok]
        x = x[np.isfinite(x)]
        n = len(x)
        row = {"column": name, "unit": units.get(name, ""), "n": n}
        if n:
            std = float(np.std(x, ddof=1)) if n > 1 else math.nan
            pct = np.percentile(x, PERCENTILES)
            row.update(
                mean=float(np.mean(x)),
                std=std,
                se_mean=std / math.sqrt(n),
                min=float(np.min(x)),
                max=float(np.max(x)),
                **{f"p{p:g}": float(v) for p, v in zip(PERCENTILES, pct)},
            )
        out.append(row)
    return out


def counts(table: Dict[str, np.ndarray]) -> Dict[str, int]:
    """{"samples", "refused", each end of ENDS}: over the dispersed samples 1..N (an end from
    the event code; 0, still flying, is the stop time)."""
    disp = np.asarray(table["sample"]) >= 1
    ok = ok_mask(table)[disp]
    event = np.asarray(table["event"], dtype=float)[disp]
    out = {"samples": int(disp.sum()), "refused": int((~ok).sum())}
    codes = {name: code for code, name in EVENTS.items()}
    for end in ENDS:
        out[end] = int(np.sum(ok & (event == (0 if end == "stop_time" else codes[end]))))
    return out


def stats_rows(stats: Sequence[dict], tally: Dict[str, int]) -> List[list]:
    """The --stats table's rows: a row per column, then a row per count (its n only)."""
    rows = [[_field(s.get(k, "")) for k in STAT_COLUMNS] for s in stats]
    for name, k in tally.items():
        rows.append([f"count:{name}", "samples", str(k)] + [""] * (len(STAT_COLUMNS) - 3))
    return rows


def _field(v) -> str:
    return repr(v) if isinstance(v, float) else str(v)


def printed(stats: Sequence[dict], tally: Dict[str, int]) -> str:
    """The statistics as the command prints them."""
    head = f"{'column':<16} {'unit':<5} {'n':>6} {'mean':>12} {'+-se':>10} {'std':>11}"
    head += "".join(f" {'p' + format(p, 'g'):>11}" for p in PERCENTILES)
    lines = [head]
    for s in stats:
        if not s["n"]:
            lines.append(f"{s['column']:<16} {s['unit']:<5} {0:>6}")
            continue
        line = (
            f"{s['column']:<16} {s['unit']:<5} {s['n']:>6} {s['mean']:>12.6g} "
            f"{s['se_mean']:>10.3g} {s['std']:>11.4g}"
        )
        line += "".join(f" {s[f'p{p:g}']:>11.6g}" for p in PERCENTILES)
        lines.append(line)
    lines.append(", ".join(f"{k}: {v}" for k, v in tally.items()))
    return "\n".join(lines)
