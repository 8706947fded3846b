"""FMU sweeps: many missions through TAV.fmu, serially or on Dask, gathered into one table.

grid     the points (Grid, made on demand), their checks, the sweep's digest
engine   flying the points: run_serial, run_dask (batches), the workers' FMU
summary  a point's summary row, the summary and trajectory tables, their units
resume   the finished points of a partial summary table (--resume)
"""

from .engine import (
    GridJobs,
    Jobs,
    KwargsJobs,
    Recording,
    SweepInterrupted,
    Tally,
    extracted,
    fly_batch,
    fly_point,
    local_cluster,
    run_dask,
    run_serial,
)
from .grid import (
    MODES,
    Grid,
    check_grid,
    count_points,
    digest,
    grid_points,
    mission_for,
    missions_for,
    parse_grid,
    point_label,
    spec_from_table,
)
from .summary import (
    INTERRUPTED,
    SUMMARY_KEYS,
    RowFormat,
    columns,
    grid_planets,
    identical,
    summary_row,
    summary_table,
    summary_units,
    time_unit,
    trajectories_units,
    trajectory_columns,
)

__all__ = [
    "INTERRUPTED",
    "MODES",
    "SUMMARY_KEYS",
    "Grid",
    "GridJobs",
    "Jobs",
    "KwargsJobs",
    "Recording",
    "RowFormat",
    "SweepInterrupted",
    "Tally",
    "check_grid",
    "columns",
    "count_points",
    "digest",
    "extracted",
    "fly_batch",
    "fly_point",
    "grid_planets",
    "grid_points",
    "identical",
    "local_cluster",
    "mission_for",
    "missions_for",
    "parse_grid",
    "point_label",
    "run_dask",
    "run_serial",
    "spec_from_table",
    "summary_row",
    "summary_table",
    "summary_units",
    "time_unit",
    "trajectories_units",
    "trajectory_columns",
]
