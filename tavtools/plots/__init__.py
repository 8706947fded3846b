"""Every figure of the `tav` commands. Each function returns a matplotlib Figure (Agg backend,
nothing shown) whose axes carry the labels and whose lines, patches and contours carry labels
or gids, so tests can check what is drawn; `save` writes it.

    common      the backend, one-line titles, thrust shading, the time axis, save
    trajectory  trajectory_figure (tav simulate, tav plot), mission_figure (tav run)
    corridor    corridor_figure: the upsilon-mu corridor (tav plot, tav sweep)
    maps        contour_figure: a closed-form map (tav map)
    vh          vh_figure: assumption III.12 along a flight (tav vh)
    fidelity    fidelity_figure: one mission at every level (tav fidelity)
    ssp         ssp_figure: an SSP run (tav ssp run)
    trade_space trade_space_figure: a summary column over a sweep's axes (tav sweep)
    dispersions dispersion_figure: histograms and the footprint of a Monte Carlo set
    ground_track ground_track_figure: a three-dimensional flight (tav simulate, dynamics 5)
"""

from .common import TITLE_CHARACTERS, pyplot, save, shade_thrust, short_title, time_axis
from .corridor import corridor_figure
from .dispersions import dispersion_figure
from .fidelity import fidelity_figure
from .ground_track import ground_track_figure, is_three_dimensional, track_segments
from .maps import contour_figure
from .ssp import ssp_figure
from .trade_space import trade_space_figure
from .trajectory import mission_figure, split_points, start_state, trajectory_figure
from .vh import vh_figure

__all__ = [
    "TITLE_CHARACTERS",
    "contour_figure",
    "corridor_figure",
    "dispersion_figure",
    "fidelity_figure",
    "ground_track_figure",
    "is_three_dimensional",
    "mission_figure",
    "pyplot",
    "save",
    "shade_thrust",
    "short_title",
    "split_points",
    "ssp_figure",
    "start_state",
    "time_axis",
    "trade_space_figure",
    "track_segments",
    "trajectory_figure",
    "vh_figure",
]
