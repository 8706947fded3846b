"""The assumption under III.12: the scale speed V_H varies slowly beside the speed V.

The non-dimensional model holds V_H = sqrt(2 g H) fixed (one isothermal scale height). Along an
Earth trajectory from the FMU in planet mode (outputs time, tau, V, h), this evaluates the real
atmosphere's V_H(h) = sqrt(2 g(h) H(h)) from the U.S. Standard Atmosphere 1976
(tavmodel.atmosphere.US1976: gravity(h), scale_height(h) = -1/(d ln p/dh)) and compares

    r = |d ln V_H / d tau| / |d ln V / d tau|

along the flight; the assumption fails where r > threshold (0.1). Derivatives are taken on the
FMU's samples against its exact tau output (np.gradient, second order), one input segment at a
time: where the schedule steps eta, dV/dtau jumps, and a difference across the step would
average the two sides into a spurious zero.

Altitude: the FMU's h is the altitude of the trajectory's pressure in the isothermal Earth
atmosphere. `altitude="geometric"` (default) evaluates US1976 at that h; `altitude="pressure"`
at the US1976 altitude of the same pressure p = p0 exp(-h/H), the altitude the vehicle would
fly at for the same mu in the standard atmosphere.

The figure is tavtools.plots.vh.vh_figure; `tav vh` writes the columns with tavtools.tables.
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from tavmodel import planets as _planets
from tavmodel.atmosphere import US1976
from tavmodel.scales import scale_speed

from .simulate import exact_times
from .tables import columns

THRESHOLD = 0.1
#: units of the study's table (tavtools.tables)
UNITS = {
    "time": "s",
    "tau": "1",
    "h": "m",
    "V": "m/s",
    "h_US1976": "m",
    "g": "m/s2",
    "H": "m",
    "V_H": "m/s",
    "dlnV_dtau": "1",
    "dlnVH_dtau": "1",
    "ratio": "1",
    "fails": "0/1",
}


def _segments(time, step_times):
    """Index ranges [a, b] (inclusive) between input steps; neighbours share their boundary row."""
    n = len(time)
    cuts = [0]
    for ts in sorted(step_times):
        k = int(np.searchsorted(time, ts, side="left"))
        if 0 < k < n - 1 and k > cuts[-1]:
            cuts.append(k)
    cuts.append(n - 1)
    return list(zip(cuts[:-1], cuts[1:]))


def _gradient(y, x, segments):
    d = np.empty_like(y)
    for a, b in segments:
        seg = slice(a, b + 1)
        if b - a >= 2:
            d[seg] = np.gradient(y[seg], x[seg], edge_order=2)
        elif b > a:
            d[seg] = (y[b] - y[a]) / (x[b] - x[a])
        else:
            d[seg] = np.nan
    return d


def study(
    result: Any,
    step_times: Sequence[float] = (),
    threshold: float = THRESHOLD,
    altitude: str = "geometric",
) -> dict:
    """Columns along the trajectory: time, tau, h, V, h_US1976 (where V_H is evaluated), g, H,
    V_H, dlnV_dtau, dlnVH_dtau, ratio, fails. step_times: the schedule's step times (FMU time)."""
    c = columns(result)
    for name in ("time", "tau", "V", "h"):
        if name not in c:
            raise ValueError(f"the trajectory has no {name!r} column")
    if not np.any(np.asarray(c["V"], float) > 0):
        raise ValueError(
            "the trajectory is not in planet mode (V = 0): the V_H study needs planet = Earth"
        )
    if altitude not in ("geometric", "pressure"):
        raise ValueError(f"altitude = {altitude!r} is not one of 'geometric', 'pressure'")
    if not threshold > 0:
        raise ValueError(f"threshold = {threshold!r} is outside the valid range (0, inf)")
    t = exact_times(c)
    tau = np.asarray(c["tau"], float)
    keep = np.concatenate([[True], np.diff(tau) > 0])  # the stop row repeats a time stamp
    t, tau = t[keep], tau[keep]
    V = np.asarray(c["V"], float)[keep]
    h = np.asarray(c["h"], float)[keep]
    atm = US1976()
    if altitude == "pressure":
        iso = _planets.EARTH.atmosphere()
        h_us = np.array(
            [atm.altitude_from_pressure(min(max(iso.pressure(x), atm.p_min), atm.p_max)) for x in h]
        )
    else:
        h_us = np.clip(h, atm.h_min, atm.h_max)
    g = np.array([atm.gravity(x) for x in h_us])
    H = np.array([atm.scale_height(x) for x in h_us])
    V_H = scale_speed(g, H)
    segs = _segments(np.asarray(c["time"], float)[keep], step_times)
    with np.errstate(divide="ignore", invalid="ignore"):
        dlnV = _gradient(np.log(V), tau, segs)
        dlnVH = _gradient(np.log(V_H), tau, segs)
        ratio = np.abs(dlnVH) / np.abs(dlnV)
    return {
        "time": t,
        "tau": tau,
        "h": h,
        "V": V,
        "h_US1976": h_us,
        "g": g,
        "H": H,
        "V_H": V_H,
        "dlnV_dtau": dlnV,
        "dlnVH_dtau": dlnVH,
        "ratio": ratio,
        "fails": (ratio > threshold).astype(int),
        "threshold": threshold,
    }


def intervals(s: dict) -> list:
    """The stretches of the flight where the assumption fails: [(i0, i1)] inclusive indices."""
    f = np.asarray(s["fails"], bool)
    out, start = [], None
    for i, bad in enumerate(f):
        if bad and start is None:
            start = i
        if not bad and start is not None:
            out.append((start, i - 1))
            start = None
    if start is not None:
        out.append((start, len(f) - 1))
    return out


def summary_lines(s: dict, max_intervals: int = 8) -> list:
    """A short report: the ratio's range, the share of the flight where it fails and where."""
    tau, r = s["tau"], s["ratio"]
    dtau = np.diff(tau)
    mid_fail = (s["fails"][:-1] + s["fails"][1:]) / 2.0
    share = float(np.sum(dtau * mid_fail) / (tau[-1] - tau[0])) if len(tau) > 1 else 0.0
    finite = np.isfinite(r)
    k = int(np.nanargmax(np.where(finite, r, -np.inf))) if finite.any() else 0
    lines = [
        f"III.12 along {len(tau)} samples, t = {s['time'][0]:.0f}-{s['time'][-1]:.0f} s, "
        f"h = {s['h'].min() / 1e3:.1f}-{s['h'].max() / 1e3:.1f} km: "
        f"|dlnV_H/dtau| / |dlnV/dtau| median {np.nanmedian(r):.3g}, max {r[k]:.3g} at "
        f"t = {s['time'][k]:.0f} s (h = {s['h'][k] / 1e3:.1f} km)",
        f"ratio > {s['threshold']:g} (V_H not slow beside V) over {100 * share:.1f} % of the "
        f"flight time",
    ]
    iv = intervals(s)
    for a, b in iv[:max_intervals]:
        lines.append(
            f"  fails t = {s['time'][a]:.0f}-{s['time'][b]:.0f} s, "
            f"h = {s['h'][a : b + 1].min() / 1e3:.1f}-{s['h'][a : b + 1].max() / 1e3:.1f} km, "
            f"V = {s['V'][a : b + 1].min():.0f}-{s['V'][a : b + 1].max():.0f} m/s, "
            f"max ratio {np.nanmax(s['ratio'][a : b + 1]):.3g}"
        )
    if len(iv) > max_intervals:
        lines.append(f"  ... and {len(iv) - max_intervals} more stretches")
    return lines
