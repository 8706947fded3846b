"""Closed-form maps: equilibrium flight over grids of (planet, Lambda, eta, upsilon_0).

Everything comes from tavmodel.closed_forms (theta neglected beside 1/Lambda, VI.1/VII.1), whose
functions broadcast over numpy arrays; nothing is re-derived here. Per grid point:

  tau_orbit, t_orbit [s]          time to orbit (v = v_o); inf if never reached
  Delta_orbit, D_orbit [m]        distance to orbit, Delta(v_o) [VI.7]; inf if never reached
  tau_rest, t_rest [s]            time to rest (v = 0); inf if never reached
  Delta_glide, D_glide [m]        glide range, Delta(0) [VII.7, Eggers for eta = 0]; inf if never
  peak_load_factor                the largest load factor mu v^2 sqrt(1+Lambda^2) along the
                                  flight, mu from V.7: with V.7 it is (1-u) sqrt(1+L^2)/L, largest
                                  at the lowest speed flown: at v0 for a flight to orbit (or a
                                  steady one), at rest (sqrt(1+L^2)/L) for a glide
  theta_0                         the equilibrium flight-path angle at (v0, eta, Lambda): V.14
                                  (i_sp term dropped, as the closed forms do), or V.11 with i_sp
  breaks_theta                    |theta_0| > theta_limit (0.1 rad): theta is not small
  breaks_upsilon                  v0 < upsilon_limit (3): upsilon is not large beside 1
  equilibrium_ok                  neither
  applicable                      v0 < v_o (equilibrium needs it; other points are NaN)

Dimensional columns use the planet's t_H and H (NaN for a bare upsilon_o), in SI units like
every table of the tav commands (D in m, t in s, theta in rad; UNITS); the contour plot
(tavtools.plots.maps) shows km and deg and says so. Map.table() is written by tavtools.tables
(CSV, or Parquet if pyarrow is installed).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any, Optional, Sequence

import numpy as np

from tavmodel import checks
from tavmodel import closed_forms as cf
from tavmodel import equations as eq
from tavmodel import planets as _planets
from tavmodel.scales import load_factor

GRID_AXES = ("Lambda", "eta", "upsilon_0")
THETA_LIMIT = 0.1  # rad
UPSILON_LIMIT = 3.0

#: name -> (label, dimensional?); the labels name the unit plotted (tavtools.plots.maps)
QUANTITIES = {
    "tau_orbit": ("time to orbit, tau", False),
    "t_orbit": ("time to orbit [s]", True),
    "Delta_orbit": ("distance to orbit, Delta = D/(2H)", False),
    "D_orbit": ("distance to orbit [km]", True),  # plotted in km, stored in m
    "tau_rest": ("time to rest, tau", False),
    "t_rest": ("time to rest [s]", True),
    "Delta_glide": ("glide range, Delta = D/(2H)", False),
    "D_glide": ("glide range [km]", True),
    "peak_load_factor": ("peak load factor [g]", False),
    "theta_0": ("equilibrium flight-path angle at v0 [deg]", False),  # plotted in deg
}
#: units of the table's columns (tavtools.tables)
UNITS = {
    "planet": "text",
    "upsilon_o": "1",
    "Lambda": "1",
    "eta": "1",
    "upsilon_0": "1",
    "tau_orbit": "1",
    "t_orbit": "s",
    "Delta_orbit": "1",
    "D_orbit": "m",
    "tau_rest": "1",
    "t_rest": "s",
    "Delta_glide": "1",
    "D_glide": "m",
    "peak_load_factor": "1",
    "theta_0": "rad",
    "breaks_theta": "0/1",
    "breaks_upsilon": "0/1",
    "equilibrium_ok": "0/1",
    "applicable": "0/1",
}
FLAGS = ("breaks_theta", "breaks_upsilon", "equilibrium_ok", "applicable")


@dataclass
class Body:
    name: str
    upsilon_o: float
    t_H: float = float("nan")  # s
    H: float = float("nan")  # m
    g_ratio: float = 1.0

    @classmethod
    def of(cls, p: Any) -> "Body":
        """A Body from a planet name, a Planet, or a bare upsilon_o (non-dimensional)."""
        if isinstance(p, Body):
            return p
        if isinstance(p, _planets.Planet):
            return cls(p.name, p.upsilon_o, p.t_H, p.H, p.g_ratio)
        if isinstance(p, (int, float, np.floating)) and not isinstance(p, bool):
            checks.in_range("upsilon_o", p, 1.0, 1e4, low_open=True)
            return cls(f"upsilon_o={float(p):g}", float(p))
        return cls.of(_planets.get(str(p)))


@dataclass
class Map:
    """The grid (bodies x Lambda x eta x upsilon_0) and one array per quantity of that shape."""

    bodies: list
    Lambda: np.ndarray
    eta: np.ndarray
    upsilon_0: np.ndarray
    data: dict = field(default_factory=dict)
    theta_limit: float = THETA_LIMIT
    upsilon_limit: float = UPSILON_LIMIT
    seconds: float = 0.0  # wall time of the computation

    @property
    def shape(self) -> tuple:
        return (len(self.bodies), len(self.Lambda), len(self.eta), len(self.upsilon_0))

    @property
    def size(self) -> int:
        return int(np.prod(self.shape))

    @property
    def rate(self) -> float:
        """Grid points computed per second."""
        return self.size / self.seconds if self.seconds > 0 else float("inf")

    def axis(self, name: str) -> np.ndarray:
        return {"Lambda": self.Lambda, "eta": self.eta, "upsilon_0": self.upsilon_0}[name]

    def table(self) -> dict:
        """Flat columns, one row per grid point (C order: body, Lambda, eta, upsilon_0)."""
        shape = self.shape
        idx = np.indices(shape).reshape(4, -1)
        out = {
            "planet": np.array([b.name for b in self.bodies])[idx[0]],
            "upsilon_o": np.array([b.upsilon_o for b in self.bodies])[idx[0]],
            "Lambda": self.Lambda[idx[1]],
            "eta": self.eta[idx[2]],
            "upsilon_0": self.upsilon_0[idx[3]],
        }
        for name, arr in self.data.items():
            out[name] = arr.reshape(-1)
        return out


def _axis(name, values):
    a = np.atleast_1d(np.asarray(values, dtype=float))
    if a.ndim != 1 or a.size == 0:
        raise ValueError(f"{name} must be a non-empty list of numbers")
    checks.finite(name, a)
    if name in ("Lambda", "upsilon_0"):
        checks.positive(name, a)
    else:
        checks.non_negative(name, a)
    return a


def compute(
    Lambda: Any,
    eta: Any,
    upsilon_0: Any,
    planets: Sequence[Any] = ("Earth",),
    theta_limit: float = THETA_LIMIT,
    upsilon_limit: float = UPSILON_LIMIT,
    i_sp: Optional[float] = None,
) -> Map:
    """The closed-form map over the grid; planets are names, Planets or bare upsilon_o numbers.

    i_sp (non-dimensional, optional) switches theta_0 from V.14 to V.11 with the body's g/g0."""
    bodies = [Body.of(p) for p in planets]
    if not bodies:
        raise ValueError("planets is empty: the map needs at least one planet")
    m = Map(
        bodies,
        _axis("Lambda", Lambda),
        _axis("eta", eta),
        _axis("upsilon_0", upsilon_0),
        theta_limit=float(theta_limit),
        upsilon_limit=float(upsilon_limit),
    )
    checks.positive("theta_limit", theta_limit)
    checks.positive("upsilon_limit", upsilon_limit)
    if i_sp is not None:
        checks.positive("i_sp", i_sp)
    start = time.perf_counter()
    col = lambda a: np.asarray(a, float)[:, None, None, None]  # noqa: E731
    vo, t_H, H, g_ratio = (
        col([getattr(b, k) for b in bodies]) for k in ("upsilon_o", "t_H", "H", "g_ratio")
    )
    L, e, v0 = (
        m.Lambda[None, :, None, None],
        m.eta[None, None, :, None],
        m.upsilon_0[None, None, None, :],
    )
    vo, t_H, H, g_ratio, L, e, v0 = (
        np.ascontiguousarray(a) for a in np.broadcast_arrays(vo, t_H, H, g_ratio, L, e, v0)
    )
    ok = v0 < vo
    sel = lambda a: a[ok]  # noqa: E731
    vo_, L_, e_, v0_ = sel(vo), sel(L), sel(e), sel(v0)
    out = {}
    with np.errstate(all="ignore"):
        tto = cf.time_to_orbit(v0_, L_, e_, vo_)
        dto = np.where(np.isfinite(tto), cf.distance_from_upsilon(vo_, v0_, L_, e_, vo_), np.inf)
        ttr = cf.time_to_rest(v0_, L_, e_, vo_)
        rests = np.isfinite(ttr)
        dgl = np.where(
            rests, cf.distance_from_upsilon(np.zeros_like(v0_), v0_, L_, e_, vo_), np.inf
        )
        # the load factor with V.7's mu at v0, and its limit v -> 0 at rest
        n_v0 = load_factor(cf.mu_V7(v0_, L_, vo_), v0_, L_)
        n_rest = load_factor(1.0 / L_, 1.0, L_)  # V.7: mu v^2 -> 1/Lambda as v -> 0
        peak = np.where(rests, n_rest, n_v0)
        if i_sp is None:
            th = cf.theta_V14(v0_, e_, L_, vo_)
        else:
            th = eq.theta_V11(v0_, e_, L_, vo_, float(i_sp), sel(g_ratio))
    parts = {
        "tau_orbit": tto,
        "Delta_orbit": dto,
        "tau_rest": ttr,
        "Delta_glide": dgl,
        "peak_load_factor": peak,
        "theta_0": th,
    }
    for name, values in parts.items():
        full = np.full(m.shape, np.nan)
        full[ok] = values
        out[name] = full
    out["t_orbit"] = out["tau_orbit"] * t_H
    out["t_rest"] = out["tau_rest"] * t_H
    out["D_orbit"] = out["Delta_orbit"] * 2.0 * H
    out["D_glide"] = out["Delta_glide"] * 2.0 * H
    out["breaks_theta"] = ok & (np.abs(out["theta_0"]) > theta_limit)
    out["breaks_upsilon"] = ok & (v0 < upsilon_limit)
    out["equilibrium_ok"] = ok & ~out["breaks_theta"] & ~out["breaks_upsilon"]
    out["applicable"] = ok
    m.seconds = time.perf_counter() - start
    m.data = {k: out[k] for k in list(QUANTITIES) + list(FLAGS)}
    return m


def throughput(n_points: int = 1_000_000, repeat: int = 3) -> tuple:
    """Grid points per second of compute() on about n_points (four planets, glide and boost
    thrusts): the best of `repeat` runs."""
    side = max(int(round((n_points / 4 / 2) ** 0.5)), 2)
    L = np.linspace(0.5, 10.0, side)
    eta = np.linspace(0.0, 1.5, 2)
    v0 = np.linspace(0.2, 19.0, side)
    best = None
    for _ in range(repeat):
        m = compute(L, eta, v0, ("Earth", "Mars", "Venus", "Titan"))
        best = m if best is None or m.seconds < best.seconds else best
    return best.size, best.rate


def default_quantity(m: Map) -> str:
    """What `tav map --plot` contours without --quantity: the glide range, or the distance to
    orbit when a thrust is given (dimensional when every body is a planet)."""
    dimensional = all(np.isfinite(b.t_H) for b in m.bodies)
    boost = bool(np.any(m.eta > 0))
    if boost:
        return "D_orbit" if dimensional else "Delta_orbit"
    return "D_glide" if dimensional else "Delta_glide"


def _axis_text(name, text):
    """(start, stop, count) of 'a:b:n', or the list of floats of 'a,b,c' or 'a'."""
    text = str(text).strip()
    try:
        if ":" in text:
            a, b, n = text.split(":")
            n = int(n)
            if n < 1:
                raise ValueError
            return float(a), float(b), n
        return [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise ValueError(
            f"{name} = {text!r} is not 'start:stop:count', 'a,b,c' or a number"
        ) from None


def value_count(name: str, text: Any) -> int:
    """How many values parse_values(name, text) gives, without making them (a map's cell
    count is checked before any array is allocated)."""
    axis = _axis_text(name, text)
    return axis[2] if isinstance(axis, tuple) else len(axis)


def parse_values(name: str, text: Any) -> np.ndarray:
    """'a:b:n' (n values from a to b), 'a,b,c' or 'a' as a float array; ValueError names it."""
    axis = _axis_text(name, text)
    if isinstance(axis, tuple):
        return np.linspace(*axis)
    return np.array(axis, dtype=float)
