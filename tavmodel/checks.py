"""Argument checking shared by the whole package.

Every refusal is a ValueError that names the argument, its value and the valid range, so the
message can go unchanged into a CLI error line or an FMU log. Works on plain floats and on numpy
arrays (an array fails if any element does; the message shows the first offender).
"""
import math


def _first_bad(value, ok):
    """Return (is_bad, offending element) for a float or an array-like."""
    try:
        if ok(value):
            return False, value
        return True, value
    except (TypeError, ValueError):
        pass
    # numpy arrays: ok() returned an array, whose truth value is ambiguous
    import numpy as np  # only reached for array input, never on the FMU runtime path

    arr = np.asarray(value, dtype=float)
    good = np.asarray(ok(arr), dtype=bool)
    if good.all():
        return False, value
    return True, arr[~np.broadcast_to(good, arr.shape)].flat[0]


def _fmt(x):
    return repr(float(x)) if isinstance(x, (int, float)) or hasattr(x, "__float__") else repr(x)


def _isfinite(x):
    try:
        return math.isfinite(x)
    except TypeError:
        import numpy as np

        return np.isfinite(x)


def _refuse(name, x, valid):
    why = "is not a finite number" if not _isfinite(x) else "is outside"
    raise ValueError(f"{name} = {_fmt(x)} {why}; the valid range is {valid}".replace(
        "is outside; the valid range is", "is outside the valid range"))


def finite(name, value):
    bad, x = _first_bad(value, _isfinite)
    if bad:
        _refuse(name, x, "(-inf, inf)")
    return value


def positive(name, value, unit=""):
    """0 < value < inf."""
    bad, x = _first_bad(value, lambda v: (v > 0) & _isfinite(v))
    if bad:
        _refuse(name, x, f"(0, inf){unit}")
    return value


def non_negative(name, value, unit=""):
    bad, x = _first_bad(value, lambda v: (v >= 0) & _isfinite(v))
    if bad:
        _refuse(name, x, f"[0, inf){unit}")
    return value


def in_range(name, value, low, high, low_open=False, high_open=False, unit=""):
    """low <= value <= high (open ends as asked), finite."""

    def ok(v):
        above = (v > low) if low_open else (v >= low)
        below = (v < high) if high_open else (v <= high)
        return above & below & _isfinite(v)

    bad, x = _first_bad(value, ok)
    if bad:
        lo = "(" if low_open else "["
        hi = ")" if high_open else "]"
        _refuse(name, x, f"{lo}{low:g}, {high:g}{hi}{unit}")
    return value


def below_orbit(name, value, upsilon_o):
    """Equilibrium flight needs 0 < upsilon < upsilon_o (V.4: lift cannot be negative)."""
    return in_range(name, value, 0.0, upsilon_o, low_open=True, high_open=True)


def one_of(name, value, choices):
    if value not in choices:
        raise ValueError(f"{name} = {value!r} is not one of {sorted(choices)}")
    return value
