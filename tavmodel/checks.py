"""Argument checking shared by the whole package.

Every refusal is a ValueError that names the argument, its value and the valid range, so the
message can go unchanged into a CLI error line or an FMU log. Every check is a finite interval;
it works on plain floats (the FMU runtime: no numpy) and on numpy arrays, where two reductions
decide and only a refused array is searched for its first offender, so checking costs little
beside the closed forms it guards.
"""
import math

INF = math.inf


def _fmt(x):
    try:
        return repr(float(x))
    except (TypeError, ValueError):
        return repr(x)


def _inside(x, low, high, low_open, high_open):
    return ((x > low) if low_open else (x >= low)) and ((x < high) if high_open else (x <= high))


def _refuse(name, x, low, high, low_open, high_open, unit):
    valid = f"{'(' if low_open else '['}{low:g}, {high:g}{')' if high_open else ']'}{unit}"
    try:
        finite = math.isfinite(x)
    except (TypeError, ValueError):
        finite = True
    if finite:
        raise ValueError(f"{name} = {_fmt(x)} is outside the valid range {valid}")
    raise ValueError(f"{name} = {_fmt(x)} is not a finite number; the valid range is {valid}")


def interval(name, value, low=-INF, high=INF, low_open=False, high_open=False, unit=""):
    """low <= value <= high (open ends as asked) and finite; returns value."""
    bounds(name, value, low, high, low_open, high_open, unit)
    return value


def bounds(name, value, low=-INF, high=INF, low_open=False, high_open=False, unit=""):
    """interval() that returns (min, max) of the value, which callers may reuse."""
    if isinstance(value, (int, float)):
        if not (math.isfinite(value) and _inside(value, low, high, low_open, high_open)):
            _refuse(name, value, low, high, low_open, high_open, unit)
        return value, value
    import numpy as np  # only for array input, never on the FMU runtime path

    a = np.asarray(value, dtype=float)
    if a.size == 0:
        return INF, -INF
    lo, hi = float(a.min()), float(a.max())  # a NaN makes both NaN, failing the test below
    if math.isfinite(lo) and math.isfinite(hi) and _inside(lo, low, high, low_open, high_open) \
            and _inside(hi, low, high, low_open, high_open):
        return lo, hi
    ok = np.isfinite(a) & ((a > low) if low_open else (a >= low)) & \
        ((a < high) if high_open else (a <= high))
    _refuse(name, a[~ok].flat[0], low, high, low_open, high_open, unit)


def finite(name, value):
    return interval(name, value)


def positive(name, value, unit=""):
    """0 < value < inf."""
    return interval(name, value, 0.0, INF, low_open=True, high_open=True, unit=unit)


def non_negative(name, value, unit=""):
    return interval(name, value, 0.0, INF, high_open=True, unit=unit)


def in_range(name, value, low, high, low_open=False, high_open=False, unit=""):
    return interval(name, value, low, high, low_open, high_open, unit)


def below_orbit(name, value, upsilon_o):
    """Equilibrium flight needs 0 < upsilon < upsilon_o (V.4: lift cannot be negative)."""
    return interval(name, value, 0.0, upsilon_o, low_open=True, high_open=True)


def one_of(name, value, choices):
    if value not in choices:
        raise ValueError(f"{name} = {value!r} is not one of {sorted(choices)}")
    return value
