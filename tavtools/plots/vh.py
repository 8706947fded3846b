"""The V_H study's figure (tavtools.vh_study, `tav vh --plot`): the flight, V_H from US 1976,
the two log-derivatives and their ratio with the stretches where assumption III.12 fails."""

from __future__ import annotations

from typing import Any, Optional

import numpy as np

from tavmodel import planets as _planets

from ..vh_study import intervals
from .common import pyplot, short_title


def vh_figure(s: dict, title: Optional[str] = None) -> Any:
    """Four panels against t: h and V; V_H from US 1976 beside the isothermal model's constant
    V_H; |d ln V/d tau| and |d ln V_H/d tau|; their ratio with the threshold, the failing
    stretches shaded. In the standard's isothermal layers (11-20 km, 47-51 km) V_H is constant
    and its log-derivative is 0 (drawn at the panel's floor)."""
    plt = pyplot()
    fig, (ax1, ax2, ax3, ax4) = plt.subplots(4, 1, figsize=(9, 10), sharex=True)
    t = s["time"]
    ax1.plot(t, s["h"] / 1e3, color="C0", label="h [km]")
    ax1.set_ylabel("altitude h [km]")
    ax1b = ax1.twinx()
    ax1b.plot(t, s["V"] / 1e3, color="C1", label="V [km/s]")
    ax1b.set_ylabel("V [km/s]")
    ax1.legend(handles=ax1.get_lines() + ax1b.get_lines(), fontsize="small", loc="upper right")
    ax2.plot(t, s["V_H"], color="C2", label="V_H = sqrt(2 g(h) H(h)), US 1976")
    ax2.axhline(
        _planets.EARTH.V_H,
        color="0.4",
        ls="--",
        label=f"isothermal model: V_H = {_planets.EARTH.V_H:.0f} m/s",
    )
    ax2.set_ylabel("V_H [m/s]")
    ax2.legend(fontsize="small")
    floor = 1e-5
    ax3.semilogy(t, np.maximum(np.abs(s["dlnV_dtau"]), floor), label="|d ln V / d tau|")
    ax3.semilogy(
        t, np.maximum(np.abs(s["dlnVH_dtau"]), floor), label="|d ln V_H / d tau| (US 1976)"
    )
    ax3.set_ylim(bottom=floor / 2)
    ax3.set_ylabel("log-derivative per tau")
    ax3.legend(fontsize="small")
    rfloor = 1e-3
    ax4.semilogy(t, np.maximum(s["ratio"], rfloor), color="k", label="ratio")
    ax4.axhline(s["threshold"], color="r", ls="--", label=f"threshold {s['threshold']:g}")
    for a, b in intervals(s):
        ax4.axvspan(t[a], t[b], color="r", alpha=0.15, lw=0)
    ax4.set_ylim(bottom=rfloor / 2)
    ax4.set_ylabel("|dlnV_H| / |dlnV|")
    ax4.set_xlabel("t [s]")
    ax4.legend(fontsize="small", loc="lower left")
    for ax in (ax1, ax2, ax3, ax4):
        ax.grid(True, alpha=0.3)
    fig.suptitle(
        short_title(title or "Assumption III.12: V_H varies slowly beside V (Earth, US 1976)")
    )
    fig.tight_layout()
    return fig
