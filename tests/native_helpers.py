"""Helpers of the native TAV.fmu's tests (test_native*.py): the comparison of two result
tables; bare fmpy instances of either FMI version and the status helpers come from
fmu_harness."""

import numpy as np

# the slave factory and the status helpers are the FMU tests' (tests/fmu_harness.py)
from fmu_harness import DISCARD, ERROR, FATAL, OK, WARNING, Instance, status_of  # noqa: F401


def assert_tables_close(a, b, rtol, skip=(), label=""):
    """Two fmpy result tables, column by column, to rtol (relative, with an absolute floor of
    rtol times the column's largest magnitude, for columns passing through 0)."""
    assert len(a) == len(b), (label, len(a), len(b))
    worst = 0.0
    for name in a.dtype.names:
        if name in skip:
            continue
        x, y = np.asarray(a[name], float), np.asarray(b[name], float)
        scale = max(np.max(np.abs(x)), 1e-300)
        err = np.abs(x - y) / np.maximum(np.abs(x), scale * 1e-3)
        worst = max(worst, float(np.max(err)) if len(err) else 0.0)
        np.testing.assert_allclose(y, x, rtol=rtol, atol=rtol * scale, err_msg=f"{label}: {name}")
    return worst


def c_array(values_or_n):
    """(a float array, a ctypes double pointer to it) for the FMI calls that fill or read one:
    of the values given, or of n zeros."""
    import ctypes

    a = (
        np.array(values_or_n, dtype=float)
        if not isinstance(values_or_n, int)
        else np.zeros(values_or_n)
    )
    return a, a.ctypes.data_as(ctypes.POINTER(ctypes.c_double))
