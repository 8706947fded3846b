"""Monte Carlo dispersions: N copies of a mission, their [dispersions] drawn, through the FMU.

dispersions  the [dispersions] table (parse), the samples (Samples: a sweep grid), their jobs
stats        moments, standard errors, percentiles and the counts of each end
command      `tav montecarlo`
"""

from .dispersions import DISTRIBUTIONS, Dispersion, MonteCarloJobs, Samples, parse, uniforms
from .stats import PERCENTILES, counts, statistics

__all__ = [
    "DISTRIBUTIONS",
    "Dispersion",
    "MonteCarloJobs",
    "PERCENTILES",
    "Samples",
    "counts",
    "parse",
    "statistics",
    "uniforms",
]
