"""Argument checking shared by the whole package.

Every refusal is a ValueError that names the argument, its value and the valid range, so the
message can go unchanged into a CLI error line or an FMU log. Every check is a finite interval;
it works on plain floats (the FMU runtime: no numpy) and on numpy arrays, where two reductions
decide and only a refused array is searched for its first offender, so checking costs little
beside the closed forms it guards.
"""

import math
from typing import Any, Container, Tuple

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


def interval(
    name: str,
    value: Any,
    low: float = -INF,
    high: float = INF,
    low_open: bool = False,
    high_open: bool = False,
    unit: str = "",
) -> Any:
    """Refuse a value outside [low, high] (open ends as asked) or not finite.

    Parameters
    ----------
    name : str
        The argument's name, as the message shows it.
    value : float or array_like
        A number, or anything numpy reads as an array of them (every element is checked; an
        empty array passes).
    low, high : float
        The ends of the valid range, in the value's unit (infinite by default).
    low_open, high_open : bool
        Whether each end is excluded (False: included).
    unit : str
        Appended to the range in the message (" m/s"); "" for a non-dimensional value.

    Returns
    -------
    float or array_like
        value, unchanged.

    Raises
    ------
    ValueError
        "NAME = VALUE is outside the valid range [LOW, HIGH]UNIT", or "... is not a finite
        number; the valid range is ..." for a NaN or an infinity (the first offender of an
        array).
    """
    bounds(name, value, low, high, low_open, high_open, unit)
    return value


def bounds(
    name: str,
    value: Any,
    low: float = -INF,
    high: float = INF,
    low_open: bool = False,
    high_open: bool = False,
    unit: str = "",
) -> Tuple[float, float]:
    """:func:`interval` that returns the value's (min, max), which callers may reuse.

    Parameters and Raises as :func:`interval`.

    Returns
    -------
    tuple of float
        (min, max) of the value; (value, value) for a number, (inf, -inf) for an empty array.
    """
    if isinstance(value, (int, float)):
        if not (math.isfinite(value) and _inside(value, low, high, low_open, high_open)):
            _refuse(name, value, low, high, low_open, high_open, unit)
        return value, value
    import numpy as np  # only for array input, never on the FMU runtime path

    a = np.asarray(value, dtype=float)
    if a.size == 0:
        return INF, -INF
    lo, hi = float(a.min()), float(a.max())  # a NaN makes both NaN, failing the test below
    if (
        math.isfinite(lo)
        and math.isfinite(hi)
        and _inside(lo, low, high, low_open, high_open)
        and _inside(hi, low, high, low_open, high_open)
    ):
        return lo, hi
    ok = (
        np.isfinite(a)
        & ((a > low) if low_open else (a >= low))
        & ((a < high) if high_open else (a <= high))
    )
    _refuse(name, a[~ok].flat[0], low, high, low_open, high_open, unit)


def finite(name: str, value: Any) -> Any:
    """Refuse a NaN or an infinity; returns value (:func:`interval` without ends)."""
    return interval(name, value)


def positive(name: str, value: Any, unit: str = "") -> Any:
    """Refuse a value outside (0, inf); returns value (:func:`interval`, unit as there)."""
    return interval(name, value, 0.0, INF, low_open=True, high_open=True, unit=unit)


def non_negative(name: str, value: Any, unit: str = "") -> Any:
    """Refuse a value outside [0, inf); returns value (:func:`interval`, unit as there)."""
    return interval(name, value, 0.0, INF, high_open=True, unit=unit)


def in_range(
    name: str,
    value: Any,
    low: float,
    high: float,
    low_open: bool = False,
    high_open: bool = False,
    unit: str = "",
) -> Any:
    """Refuse a value outside [low, high] (open ends as asked); :func:`interval` with both
    ends required."""
    return interval(name, value, low, high, low_open, high_open, unit)


def below_orbit(name: str, value: Any, upsilon_o: float) -> Any:
    """Refuse an upsilon-number outside (0, upsilon_o): equilibrium flight needs lift, which
    V.4 makes negative at and above orbital speed.

    Parameters
    ----------
    name : str
        The argument's name.
    value : float or array_like
        An upsilon-number V/V_H [-] (III.4).
    upsilon_o : float
        The orbital upsilon-number [-].

    Returns
    -------
    float or array_like
        value, unchanged.

    Raises
    ------
    ValueError
        As :func:`interval`.
    """
    return interval(name, value, 0.0, upsilon_o, low_open=True, high_open=True)


def one_of(name: str, value: Any, choices: Container[Any]) -> Any:
    """Refuse a value not among choices; returns value.

    Parameters
    ----------
    name : str
        The argument's name.
    value : object
        The value (a code, a key).
    choices : container
        The valid values (a dict's keys count), sortable for the message.

    Raises
    ------
    ValueError
        "NAME = VALUE is not one of [CHOICES]".
    """
    if value not in choices:
        raise ValueError(f"{name} = {value!r} is not one of {sorted(choices)}")
    return value
