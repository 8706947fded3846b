"""A mission's [dispersions]: what varies, how it is distributed, and the samples drawn from it.

    [dispersions]
    density_scale = { distribution = "lognormal", sigma = 0.1 }          # median 1
    V_0 = { distribution = "normal", sigma = 30.0 }                      # mean: the mission's
    theta_0 = { distribution = "uniform", low = -0.06, high = -0.04 }
    Lambda = { distribution = "normal", mean = 1.0, sigma = 0.05, truncate = [0.8, 1.2] }

An FMU Real parameter is drawn as a value; an input (eta, Lambda) as a factor on the whole
schedule (its column is `Lambda_factor`). Each draw is one uniform number mapped through the
distribution's inverse CDF (the truncation too: no rejection loop), from a stream of its own
keyed by (seed, the name), at position i - 1 for sample i: sample i's values depend only on
the seed, i and its own entry, never on N, the workers or the order the samples fly in, and
adding a dispersion leaves the others' draws as they were. Sample 0 is the nominal mission
(every value as the mission has it, every factor 1); the statistics are over samples 1..N.
"""

from __future__ import annotations

import hashlib
import json
import math
import zlib
from dataclasses import dataclass, field
from typing import Any, List, Optional, Sequence, Tuple

import numpy as np

from ..mission import Mission, MissionError, _suggest, coerce_value, finish
from ..model_description import variables
from ..simulate import fmpy_arguments
from ..sweep.engine import GridJobs
from ..sweep.grid import mission_doc
from ..sweep.summary import SUMMARY_KEYS, _number, summary_fields

DISTRIBUTIONS = ("normal", "uniform", "lognormal")
#: the keys each distribution takes (besides distribution and truncate)
KEYS = {"normal": ("mean", "sigma"), "uniform": ("low", "high"), "lognormal": ("median", "sigma")}
INPUTS_AS_FACTORS = ("eta", "Lambda")


@dataclass
class Dispersion:
    """One entry: name (an FMU Real parameter, or an input drawn as a factor), distribution,
    its numbers (mean/median and sigma, or low and high), the truncation [lo, hi] or None."""

    name: str
    distribution: str
    center: float = math.nan  # the mean (normal), the median (lognormal)
    sigma: float = math.nan
    low: float = math.nan
    high: float = math.nan
    truncate: Optional[Tuple[float, float]] = None
    factor: bool = False
    nominal: float = math.nan
    unit: str = ""
    valid: Any = field(default=None, repr=False)  # tavmodel.parameters.Parameter, or None

    @property
    def column(self) -> str:
        return f"{self.name}_factor" if self.factor else self.name

    def support(self) -> Tuple[float, float]:
        """Where the draws can fall: the distribution's support cut by the truncation."""
        lo, hi = {
            "normal": (-math.inf, math.inf),
            "uniform": (self.low, self.high),
            "lognormal": (0.0, math.inf),
        }[self.distribution]
        if self.truncate is not None:
            lo, hi = max(lo, self.truncate[0]), min(hi, self.truncate[1])
        return lo, hi

    def draw(self, u: np.ndarray) -> np.ndarray:
        """The values at the uniform numbers u in (0, 1): the inverse CDF (of the truncated
        distribution where truncate is given)."""
        from scipy.special import ndtr, ndtri

        if self.distribution == "uniform":
            lo, hi = self.support()
            return lo + u * (hi - lo)
        lognormal = self.distribution == "lognormal"
        mu = math.log(self.center) if lognormal else self.center
        a, b = 0.0, 1.0
        if self.truncate is not None:
            lo, hi = self.truncate
            if lognormal:
                lo, hi = (math.log(lo) if lo > 0 else -math.inf), math.log(hi)
            a, b = float(ndtr((lo - mu) / self.sigma)), float(ndtr((hi - mu) / self.sigma))
        x = mu + self.sigma * ndtri(a + u * (b - a))
        return np.exp(x) if lognormal else x


def _number_of(entry: dict, key: str, where: str) -> float:
    v = entry.get(key)
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise MissionError(f"{where}: {key} = {v!r} is not a finite number")
    return float(v)


def parse(table: Any, base: Mission, md: Any, source: str) -> List[Dispersion]:
    """The [dispersions] table checked against the FMU and the mission: each name known (with a
    suggestion), each distribution listed, sigma > 0, low < high, a truncation [lo, hi] with
    lo < hi, and the draws' support inside the variable's valid range where it is bounded (an
    unbounded tail that leaves it is refused sample by sample, in that sample's row)."""
    from tavmodel import parameters as P

    if not isinstance(table, dict) or not table:
        raise MissionError(f"[dispersions] in {source} must be a table naming what varies")
    vs = variables(md)
    out = []
    for name, entry in table.items():
        where = f"[dispersions] {name} in {source}"
        var = vs.get(name)
        if var is None:
            known = [n for n, v in vs.items() if v.causality in ("parameter", "input")]
            raise MissionError(
                f"unknown name {name!r} in [dispersions] of {source}: not a parameter or input "
                f"of {md.modelName}{_suggest(name, known)}"
            )
        if var.causality not in ("parameter", "input") or var.type != "Real":
            raise MissionError(
                f"{where}: {name} is {'an' if var.type[0] in 'AEIOU' else 'a'} {var.type} "
                f"{var.causality}; only Real parameters and the inputs eta and Lambda can be "
                f"dispersed"
            )
        if not isinstance(entry, dict):
            raise MissionError(f"{where} must be an inline table {{ distribution = ..., ... }}")
        dist = entry.get("distribution")
        if dist not in DISTRIBUTIONS:
            raise MissionError(
                f"{where}: distribution = {dist!r} is not one of {', '.join(DISTRIBUTIONS)}"
            )
        allowed = {"distribution", "truncate", *KEYS[dist]}
        for key in entry:
            if key not in allowed:
                raise MissionError(
                    f"{where}: unknown key {key!r} for a {dist} distribution; expected "
                    f"{', '.join(sorted(allowed))}{_suggest(key, sorted(allowed))}"
                )
        factor = var.causality == "input"
        if factor:
            nominal = 1.0
        elif name in base.parameters:
            nominal = float(base.parameters[name])
        else:
            nominal = float(var.start)
        d = Dispersion(name, dist, factor=factor, nominal=nominal)
        d.valid = None if factor else P.PARAMETERS.get(name)
        d.unit = "1" if factor else (var.unit or "1")
        if dist in ("normal", "lognormal"):
            d.sigma = _number_of(entry, "sigma", where)
            if not d.sigma > 0:
                raise MissionError(
                    f"{where}: sigma = {d.sigma!r} is outside the valid range (0, inf)"
                )
            key = KEYS[dist][0]
            d.center = _number_of(entry, key, where) if key in entry else nominal
            if dist == "lognormal" and not d.center > 0:
                raise MissionError(
                    f"{where}: the median {d.center!r} is outside the valid range (0, inf) of a "
                    f"lognormal distribution"
                )
        else:
            d.low, d.high = _number_of(entry, "low", where), _number_of(entry, "high", where)
            if not d.low < d.high:
                raise MissionError(f"{where}: low = {d.low!r} is not below high = {d.high!r}")
        if "truncate" in entry:
            t = entry["truncate"]
            if not isinstance(t, list) or len(t) != 2:
                raise MissionError(f"{where}: truncate = {t!r} is not a list [lo, hi]")
            lo, hi = (_number_of({"truncate": x}, "truncate", where) for x in t)
            if not lo < hi:
                raise MissionError(f"{where}: truncate = [{lo!r}, {hi!r}] needs lo < hi")
            d.truncate = (lo, hi)
            s_lo, s_hi = d.support()
            if not s_lo < s_hi:
                raise MissionError(
                    f"{where}: truncate = [{lo!r}, {hi!r}] leaves no value of the {dist} "
                    f"distribution"
                )
        _check_support(d, where)
        out.append(d)
    return out


def _check_support(d: Dispersion, where: str) -> None:
    if d.valid is None:
        return
    p = d.valid
    natural = {"normal": (), "uniform": (), "lognormal": (0.0,)}[d.distribution]
    for end in d.support():  # the ends a draw can come near: uniform's, the truncation's
        if math.isfinite(end) and end not in natural and not _inside(p, end):
            what = "truncate" if d.truncate else "[low, high]"
            raise MissionError(
                f"{where}: the draws ({what}) reach {d.name} = {end!r}, outside its valid "
                f"range {p.range_text()}"
            )
    center = d.center if d.distribution != "uniform" else 0.5 * (d.low + d.high)
    if not _inside(p, center):
        raise MissionError(
            f"{where}: the {'median' if d.distribution == 'lognormal' else 'mean'} {center!r} "
            f"is outside {d.name}'s valid range {p.range_text()}"
        )


def _inside(p: Any, x: float) -> bool:
    try:
        p.check(x)
        return True
    except ValueError:
        return False


# -- the samples ---------------------------------------------------------------------------------


def uniforms(seed: int, name: str, n: int) -> np.ndarray:
    """n numbers strictly inside (0, 1), the first n of the stream of (seed, name)."""
    rng = np.random.default_rng(np.random.SeedSequence([int(seed), zlib.crc32(name.encode())]))
    k = rng.integers(0, 1 << 53, size=n, dtype=np.int64)
    return (k.astype(np.float64) + 0.5) / float(1 << 53)


class Samples:
    """The N + 1 samples as a sweep grid (tavtools.sweep.engine reads it as one): names the
    columns, values[j] the column of each sample (sample 0 the nominal), axis_indices(i) the
    sample itself for every name."""

    mode = "montecarlo"

    def __init__(self, dispersions: Sequence[Dispersion], seed: int, n: int) -> None:
        self.dispersions = list(dispersions)
        self.seed, self.n = int(seed), int(n)
        self.names = [d.column for d in self.dispersions]
        self.values = []
        for d in self.dispersions:
            drawn = d.draw(uniforms(self.seed, d.name, self.n))
            self.values.append([d.nominal] + [float(x) for x in drawn])
        self.size = self.n + 1

    def __len__(self) -> int:
        return self.size

    def axis_indices(self, i: int) -> tuple:
        if not 0 <= i < self.size:
            raise IndexError(f"sample {i} is outside the {self.size} samples")
        return (i,) * len(self.names)

    def point(self, i: int) -> dict:
        return {n: v[i] for n, v in zip(self.names, self.values)}

    def numeric(self, name: str) -> bool:
        return True

    def spread(self, k: int) -> list:
        k = max(0, min(int(k), self.size))
        return sorted({int(round(x)) for x in np.linspace(0, self.size - 1, k)}) if k else []


def digest(base: Mission, dispersions: Sequence[Dispersion], seed: int, n: int) -> str:
    """SHA-256 of the mission, the dispersions, the seed and N (a resumed table's header)."""
    doc = {
        **mission_doc(base),
        "dispersions": [
            [
                d.name,
                d.distribution,
                repr(d.center),
                repr(d.sigma),
                repr(d.low),
                repr(d.high),
                repr(d.truncate),
            ]
            for d in dispersions
        ],
        "seed": int(seed),
        "n": int(n),
    }
    return hashlib.sha256(json.dumps(doc, sort_keys=True, default=repr).encode()).hexdigest()


def columns(samples: Samples) -> list:
    """The per-sample table's columns: the sample, every dispersed value, the summary."""
    return ["sample", *samples.names, *SUMMARY_KEYS]


def scale_input(m: Mission, name: str, factor: float, md: Any) -> None:
    """The input `name` times factor over the whole schedule (held value and steps alike)."""
    if name in m.constants:
        m.constants[name] *= factor
    held = [s for s in m.schedule if name in s]
    for step in held:
        step[name] *= factor
    if name not in m.constants and not held:  # the FMU's start value, held
        m.hold_input(name, float(variables(md)[name].start) * factor)


class MonteCarloJobs(GridJobs):
    """Sample i's mission and its row: the base with the sample's values set (a parameter) or
    applied as a factor (an input); flown as a sweep's points are (batched in one call of the
    compiled loop when only parameters vary)."""

    def __init__(self, base: Mission, samples: Samples) -> None:
        super().__init__(base, samples)
        self.factors = {d.column: d.name for d in samples.dispersions if d.factor}

    def __getstate__(self):  # what a worker gets: GridJobs' state and the factors
        return {**super().__getstate__(), "factors": self.factors}

    def plan(self, md, limits=None):
        """GridJobs.plan's answer, made without a mission per value (a set's values are N + 1
        a name, not a grid axis's few): every dispersed name is a Real parameter, which a
        sample's mission takes as coerce_value gives it. None where a factor varies (no held
        value: point by point) or a value is refused (its row says why, as a mission says it)."""
        if self.factors:
            return None
        if self._plan is not None or self._no_plan:
            return self._plan
        vs = variables(md)
        try:
            starts = {
                n: [coerce_value(n, v, vs[n]) for v in values]
                for n, values in zip(self.grid.names, self.grid.values)
            }
        except MissionError:
            self._no_plan = True
            return None
        self._plan = {"starts": starts, "inputs": {}}
        return self._plan

    def mission(self, i: int, md: Any, limits=None) -> Mission:
        m = self.base.copy()
        m.source = f"sample {i}"
        for name, value in self.grid.point(i).items():
            if name in self.factors:
                scale_input(m, self.factors[name], value, md)
            else:
                m.set(name, value, md)
        finish(m, md, limits)
        return m

    def kwargs(self, i, md, limits=None):
        return fmpy_arguments(self.mission(i, md, limits), md, limits)

    def fields(self, i: int, row: dict) -> list:
        return [str(i), *(_number(v) for v in self.grid.point(i).values()), *summary_fields(row)]
