"""The figure of a three-dimensional flight (dynamics 5) from a `tav simulate` table: the ground
track on a latitude-longitude map, the altitude against the speed, the bank angle and the
crossrange against time.

The table needs `time`, `latitude`, `longitude`, `h`, `V`, `crossrange` and the input `sigma`
(fmpy records at each communication point the input held over the step that ends there). The
track is split where the longitude wraps at +-180 degrees, so that no line crosses the map.
"""

from __future__ import annotations

from typing import Any, Optional

import numpy as np

from ..tables import columns
from .common import pyplot, short_title, time_axis

NEEDED = ("time", "latitude", "longitude", "h", "V", "crossrange", "sigma")


def is_three_dimensional(cols: dict) -> bool:
    """True for a table of a dynamics-5 flight: it has the columns and a non-zero latitude,
    longitude or heading somewhere (the other levels report 0)."""
    if not all(name in cols for name in NEEDED + ("heading",)):
        return False
    return any(
        np.any(np.asarray(cols[n], float) != 0) for n in ("latitude", "longitude", "heading")
    )


def track_segments(lon_deg: np.ndarray, lat_deg: np.ndarray) -> list:
    """[(lon, lat), ...]: the track cut where the longitude jumps by more than 180 degrees (the
    wrap at the antimeridian, or the flight over a pole)."""
    cuts = np.flatnonzero(np.abs(np.diff(lon_deg)) > 180.0) + 1
    return [(lo, la) for lo, la in zip(np.split(lon_deg, cuts), np.split(lat_deg, cuts))]


def great_circle(latitude_0: float, longitude_0: float, heading_0: float, arc: float, n: int = 200):
    """(longitude, latitude) [deg] of n points along the great circle from (latitude_0,
    longitude_0) at azimuth heading_0 [rad] over the angle arc [rad] (spherical trigonometry:
    the destination point at each angular distance)."""
    s = np.linspace(0.0, arc, n)
    lat = np.arcsin(
        np.sin(latitude_0) * np.cos(s) + np.cos(latitude_0) * np.sin(s) * np.cos(heading_0)
    )
    lon = longitude_0 + np.arctan2(
        np.sin(heading_0) * np.sin(s) * np.cos(latitude_0),
        np.cos(s) - np.sin(latitude_0) * np.sin(lat),
    )
    lon = (lon + np.pi) % (2 * np.pi) - np.pi
    return np.degrees(lon), np.degrees(lat)


def ground_track_figure(
    table: Any, title: Optional[str] = None, radius: Optional[float] = None
) -> Any:
    """Three panels: the ground track (the bank reversals marked; with the planet's radius
    [m], the initial great circle over the downrange flown too), h against V, and sigma and
    the crossrange against t."""
    plt = pyplot()
    c = columns(table)
    missing = [n for n in NEEDED if n not in c]
    if missing:
        raise ValueError(f"the table has no {', '.join(map(repr, missing))} column")
    t, xlabel = time_axis(c, "t")
    lat, lon = (
        np.degrees(np.asarray(c["latitude"], float)),
        np.degrees(np.asarray(c["longitude"], float)),
    )
    sigma = np.degrees(np.asarray(c["sigma"], float))
    fig = plt.figure(figsize=(11, 7))
    grid = fig.add_gridspec(2, 2, height_ratios=(1.3, 1.0))
    ax = fig.add_subplot(grid[0, :])
    arc = float(np.asarray(c["D"], float)[-1]) / radius if radius and "D" in c else 0.0
    if arc > 0:
        glo, gla = great_circle(c["latitude"][0], c["longitude"][0], c["heading"][0], arc)
        for k, (lo, la) in enumerate(track_segments(glo, gla)):
            ax.plot(lo, la, "--", color="0.5", lw=1, gid="great-circle",
                    label="initial great circle" if k == 0 else None)  # fmt: skip
    for k, (lo, la) in enumerate(track_segments(lon, lat)):
        ax.plot(lo, la, color="C0", label="ground track" if k == 0 else None, gid="track")
    # a reversal: the bank changes sign at a communication point (recorded on the step after)
    flips = np.flatnonzero(np.sign(sigma[1:]) * np.sign(sigma[:-1]) < 0)
    ax.plot(lon[flips], lat[flips], "v", color="tab:red", label="bank reversal", gid="reversals")
    ax.plot(lon[:1], lat[:1], "o", color="k", label="start")
    ax.plot(lon[-1:], lat[-1:], "x", color="k", ms=8, label="end")
    ax.set_xlabel("longitude [deg]")
    ax.set_ylabel("latitude [deg]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small", loc="best")
    ax_hv = fig.add_subplot(grid[1, 0])
    ax_hv.plot(np.asarray(c["V"], float) / 1e3, np.asarray(c["h"], float) / 1e3, color="C0")
    ax_hv.set_xlabel("V [km/s]")
    ax_hv.set_ylabel("altitude h [km]")
    ax_hv.grid(True, alpha=0.3)
    ax_s = fig.add_subplot(grid[1, 1])
    ax_s.step(t, sigma, where="pre", color="tab:red", label="bank sigma")
    ax_s.set_xlabel(xlabel)
    ax_s.set_ylabel("bank sigma [deg]")
    ax_s.grid(True, alpha=0.3)
    ax_x = ax_s.twinx()
    ax_x.plot(t, np.asarray(c["crossrange"], float) / 1e3, color="C0", label="crossrange")
    ax_x.set_ylabel("crossrange [km], right of the entry track")
    handles = ax_s.get_legend_handles_labels()[0] + ax_x.get_legend_handles_labels()[0]
    ax_s.legend(handles=handles, fontsize="small", loc="best")
    fig.suptitle(short_title(title or "ground track"))
    fig.tight_layout()
    return fig


__all__ = ["ground_track_figure", "is_three_dimensional", "track_segments"]
