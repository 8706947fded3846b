"""One FMI 2.0 Co-Simulation instance flown by the compiled loop (loop_fmi2.c) through ctypes.

A Master loads the FMU's library once (ctypes, as fmpy does), instantiates once, and flies any
number of flights with fmi2Reset between them. The start values, the input table and its time
events are prepared by fmpy's own functions (apply_start_values, Input.findEvents) so that the
loop's rows are fmpy's bit for bit; the C side only runs the loop.

A flight returns a Flown: the trajectory as fmpy's structured array (every k-th row and the
last, or none), the last row, each Real column's maximum and maximum |x|, the number of rows
fmpy would have recorded, and the FMU's log lines.
"""

from __future__ import annotations

import ctypes as C
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, List, Optional, Sequence

import numpy as np

from .build import MasterUnavailable, library

FUNCTIONS = [
    "Instantiate",
    "FreeInstance",
    "SetupExperiment",
    "EnterInitializationMode",
    "ExitInitializationMode",
    "Terminate",
    "Reset",
    "SetReal",
    "SetInteger",
    "SetBoolean",
    "GetReal",
    "GetInteger",
    "GetBoolean",
    "DoStep",
    "GetBooleanStatus",
    "GetRealStatus",
]

SLICE = 4096  # samples per tm_run call: Ctrl-C and the progress bar are seen between slices


class _Api(C.Structure):
    _fields_ = [(name, C.c_void_p) for name in FUNCTIONS]


class _Start(C.Structure):
    _fields_ = [("kind", C.c_int), ("vr", C.c_uint), ("real", C.c_double), ("integer", C.c_int)]


_P = C.POINTER


class _Many(C.Structure):
    _fields_ = [
        ("n_var", C.c_int),
        ("slot", _P(C.c_int)),
        ("value", _P(C.c_double)),
        ("n_in_var", C.c_int),
        ("in_col", _P(C.c_int)),
        ("in_value", _P(C.c_double)),
        ("max_samples", C.c_long),
        ("error_size", C.c_int),
        ("last_time", _P(C.c_double)),
        ("last_real", _P(C.c_double)),
        ("max_real", _P(C.c_double)),
        ("maxabs_real", _P(C.c_double)),
        ("last_int", _P(C.c_int)),
        ("last_bool", _P(C.c_int)),
        ("status", _P(C.c_int)),
        ("samples", _P(C.c_long)),
        ("errors", C.c_char_p),
    ]


class _Flight(C.Structure):
    _fields_ = [
        ("start_time", C.c_double),
        ("stop_time", C.c_double),
        ("output_interval", C.c_double),
        ("tolerance_defined", C.c_int),
        ("tolerance", C.c_double),
        ("can_vary_step", C.c_int),
        ("n_start1", C.c_int),
        ("n_start2", C.c_int),
        ("start1", _P(_Start)),
        ("start2", _P(_Start)),
        ("n_in", C.c_int),
        ("n_t", C.c_int),
        ("n_events", C.c_int),
        ("in_vr", _P(C.c_uint)),
        ("t", _P(C.c_double)),
        ("table", _P(C.c_double)),
        ("events", _P(C.c_double)),
        ("n_real", C.c_int),
        ("n_int", C.c_int),
        ("n_bool", C.c_int),
        ("real_vr", _P(C.c_uint)),
        ("int_vr", _P(C.c_uint)),
        ("bool_vr", _P(C.c_uint)),
        ("capacity", C.c_long),
        ("every", C.c_long),
        ("rec_time", _P(C.c_double)),
        ("rec_real", _P(C.c_double)),
        ("rec_int", _P(C.c_int)),
        ("rec_bool", _P(C.c_int)),
        ("n_watch", C.c_int),
        ("watch", _P(C.c_int)),
        ("watch_vr", _P(C.c_uint)),
    ]


def _declare(lib: C.CDLL) -> C.CDLL:
    if getattr(lib, "_tav_declared", False):
        return lib
    vp = C.c_void_p
    lib.tm_new.restype = vp
    lib.tm_new.argtypes = [_P(_Api)]
    lib.tm_log.restype = C.c_char_p
    lib.tm_log.argtypes = [vp, _P(C.c_long)]
    lib.tm_clear_log.argtypes = [vp]
    lib.tm_error.restype = C.c_char_p
    lib.tm_error.argtypes = [vp]
    lib.tm_instantiate.argtypes = [vp, C.c_char_p, C.c_char_p, C.c_char_p, C.c_int]
    lib.tm_reset.argtypes = [vp]
    lib.tm_free.argtypes = [vp]
    lib.tm_begin.argtypes = [vp, _P(_Flight)]
    lib.tm_run.argtypes = [vp, C.c_long]
    lib.tm_rows.restype = C.c_long
    lib.tm_rows.argtypes = [vp]
    lib.tm_drain.argtypes = [vp]
    lib.tm_samples.restype = C.c_long
    lib.tm_samples.argtypes = [vp]
    lib.tm_time.restype = C.c_double
    lib.tm_time.argtypes = [vp]
    lib.tm_refresh.argtypes = [vp]
    lib.tm_used.argtypes = [vp]
    lib.tm_fly_many.restype = C.c_long
    lib.tm_fly_many.argtypes = [vp, _P(_Flight), _P(_Many), C.c_long, C.c_long]
    lib.tm_summary.argtypes = [vp] + [_P(C.c_double)] * 2 + [_P(C.c_int)] * 2 + [_P(C.c_double)] * 2
    lib._tav_declared = True
    return lib


def _ptr(a: np.ndarray, ctype: Any) -> Any:
    return C.cast(a.ctypes.data, _P(ctype))


class BinaryUnloadable(MasterUnavailable):
    """The FMU's own library does not load: fmpy's loop, which cannot load it either, says
    why (so no warning of ours goes before its error)."""


class FlightError(RuntimeError):
    """An FMI call of the flight failed: `call` (what the loop says) and the FMU's log."""

    def __init__(self, call: str, log: list) -> None:
        super().__init__(call)
        self.call, self.log = call, log


class Interrupted(Exception):
    """The caller's `keep_going` said stop between two slices; the rows so far are kept."""

    def __init__(self, flown: "Flown") -> None:
        super().__init__("interrupted")
        self.flown = flown


@dataclass
class Flown:
    """One flight: fmpy's rows (or every k-th and the last; None without a trajectory), the
    last row, the Real columns' maxima and maxima of |x|, the number of rows fmpy records."""

    result: Optional[np.ndarray]
    last: np.ndarray
    maximum: dict
    max_abs: dict
    rows: int
    log: List[tuple] = field(default_factory=list)


def _recorded(md: Any, names: list) -> tuple:
    """fmpy's Recorder columns: (dtype, {type: [(name, vr)]}) for the names asked, Real first,
    then Integer, then Boolean, each in the model description's order."""
    by = {"Real": [], "Integer": [], "Boolean": []}
    for v in md.modelVariables:
        if v.name != "time" and v.name in names:
            t = "Integer" if v.type == "Enumeration" else v.type
            if t not in by:
                raise MasterUnavailable(f"the compiled loop records no {t} variable ({v.name})")
            by[t].append((v.name, v.valueReference))
    kinds = {"Real": np.float64, "Integer": np.int32, "Boolean": np.bool_}
    dtype = [("time", np.float64)] + [(n, kinds[t]) for t in by for n, _ in by[t]]
    return np.dtype(dtype), by


class _Recorder:
    """What fmpy.simulation.apply_start_values calls on its `fmu`: the setter calls in order."""

    def __init__(self):
        self.calls = []

    def setReal(self, vr, value):
        self.calls.append((0, vr[0], float(value[0]), 0))

    def setInteger(self, vr, value):
        self.calls.append((1, vr[0], 0.0, int(value[0])))

    def setBoolean(self, vr, value):
        self.calls.append((2, vr[0], 0.0, int(bool(value[0]))))

    def setString(self, vr, value):
        raise MasterUnavailable("the compiled loop sets no String start value")


def _unset(names) -> ValueError:
    return ValueError(
        "The start values for the following variables could not be set: " + ", ".join(names)
    )


def _call(v: Any, value: Any) -> tuple:
    """One setter call of fmpy's apply_start_values for a scalar start value."""
    if v.type == "Boolean" and isinstance(value, str):
        if value.lower() not in ("true", "false"):
            raise ValueError(
                f'The start value "{value}" for variable "{v.name}" could not be converted to '
                "Boolean"
            )
        value = value.lower() == "true"
    x = v._python_type(value)
    if v.type == "Real":
        return (0, v.valueReference, float(x), 0)
    if v.type in ("Integer", "Enumeration"):
        return (1, v.valueReference, 0.0, int(x))
    if v.type == "Boolean":
        return (2, v.valueReference, 0.0, int(bool(x)))
    raise MasterUnavailable(f"the compiled loop sets no {v.type} start value ({v.name})")


def _find_events(signal: np.ndarray, md: Any) -> np.ndarray:
    from fmpy.simulation import Input

    return Input.findEvents(signal, md)


def _starts(calls: list) -> Any:
    arr = (_Start * max(1, len(calls)))()
    for i, c in enumerate(calls):
        arr[i] = _Start(*c)
    return arr


def _parse_log(text: bytes, dropped: int) -> list:
    lines = []
    for line in text.decode(errors="replace").splitlines():
        status, _, rest = line.partition("\t")
        category, _, message = rest.partition("\t")
        try:
            lines.append((int(status), category, message))
        except ValueError:
            continue
    if dropped:
        lines.append((1, "logWarning", f"[the master dropped {dropped} log messages]"))
    return lines


class Master:
    """A TAV.fmu (any FMI 2.0 Co-Simulation FMU with Real, Integer and Boolean variables)
    extracted in `directory`, instantiated once; fly() runs one flight and resets after.

    Raises MasterUnavailable when the loop's library cannot be built or the FMU is not one it
    flies (FMI 3.0, no Co-Simulation), and FlightError from fmi2Instantiate."""

    def __init__(self, directory: Any, md: Any, logging_on: bool = True) -> None:
        from fmpy import platform, sharedLibraryExtension

        if md.fmiVersion != "2.0" or md.coSimulation is None:
            raise MasterUnavailable(
                f"the compiled loop flies FMI 2.0 Co-Simulation FMUs (this is FMI "
                f"{md.fmiVersion}{'' if md.coSimulation else ' without Co-Simulation'})"
            )
        self.lib = _declare(library())
        self.md = md
        self.directory = Path(directory)
        cs = md.coSimulation
        path = (
            self.directory / "binaries" / platform / (cs.modelIdentifier + sharedLibraryExtension)
        )
        if not path.is_file():
            raise MasterUnavailable(f"the FMU has no binary for {platform} ({path.name})")
        if os.name == "nt":  # what fmpy does: the FMU's own DLLs beside it are found
            os.environ["PATH"] = str(path.parent) + os.pathsep + os.environ.get("PATH", "")
        try:  # what fmpy cannot load either: its loop then says why, as it always did
            self.fmu_lib = C.CDLL(str(path))
            api = _Api(*(C.cast(getattr(self.fmu_lib, "fmi2" + n), C.c_void_p) for n in FUNCTIONS))
        except (OSError, AttributeError) as e:
            raise BinaryUnloadable(
                f"the FMU's binary {path.name} does not load here ({e})"
            ) from None
        self.handle = self.lib.tm_new(C.byref(api))
        if not self.handle:
            raise MemoryError("tm_new")
        self.can_vary = bool(cs.canHandleVariableCommunicationStepSize)
        resources = (self.directory / "resources").resolve().as_uri()
        rc = self.lib.tm_instantiate(
            self.handle,
            cs.modelIdentifier.encode(),
            md.guid.encode(),
            resources.encode(),
            int(logging_on),
        )
        self._plans = {}
        if rc != 0:
            log = self._take_log()
            self.close()
            raise FlightError("fmi2Instantiate returned NULL", log)

    def close(self) -> None:
        if getattr(self, "handle", None):
            self.lib.tm_free(self.handle)
            self.handle = None

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass

    def __enter__(self) -> "Master":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def _start_calls(self, start_values: dict) -> tuple:
        """The setter calls of fmpy's apply_start_values, before and after
        fmi2EnterInitializationMode, as (kind, vr, real, integer): which variable is set when
        is fmpy's rule (kept per set of names), the value's conversion fmpy's too."""
        from fmpy.simulation import (
            apply_start_values,
            settable_in_initialization_mode,
            settable_in_instantiated,
        )

        if any(isinstance(v, tuple) for v in start_values.values()):  # (value, unit): fmpy's
            rec1, rec2 = _Recorder(), _Recorder()
            rest = apply_start_values(rec1, self.md, start_values, settable_in_instantiated)
            rest = apply_start_values(rec2, self.md, rest, settable_in_initialization_mode)
            if rest:
                raise _unset(rest)
            return rec1.calls, rec2.calls
        key = ("start", frozenset(start_values))
        if key not in self._plans:
            first, second, left = [], [], set(start_values)
            for phase, settable in (
                (first, settable_in_instantiated),
                (second, settable_in_initialization_mode),
            ):
                for v in self.md.modelVariables:
                    if v.name in left and settable(v):
                        left.discard(v.name)
                        phase.append(v)
            self._plans[key] = (first, second, left)
        first, second, left = self._plans[key]
        if left:
            raise _unset(left)
        return (
            [_call(v, start_values[v.name]) for v in first],
            [_call(v, start_values[v.name]) for v in second],
        )

    def _inputs(self, names: tuple) -> tuple:
        """The continuous Real inputs fmpy's Input sets from a signal with these columns."""
        key = ("input", names)
        if key not in self._plans:
            chosen = [
                v
                for v in self.md.modelVariables
                if (v.causality == "input" or v.variability == "tunable") and v.name in names
            ]
            if any(v.type != "Real" or v.variability in ("discrete", "tunable") for v in chosen):
                raise MasterUnavailable("the compiled loop applies continuous Real inputs only")
            vr = np.array([v.valueReference for v in chosen], dtype=np.uint32)
            self._plans[key] = ([v.name for v in chosen], vr)
        return self._plans[key]

    def _events(self, signal: np.ndarray, t: np.ndarray) -> np.ndarray:
        """fmpy's Input.findEvents: for continuous inputs a function of the time column alone
        (its repeated stamps), kept per time column."""
        key = ("events", t.tobytes())
        if key not in self._plans:
            if len(self._plans) > 1000:  # a sweep of many schedules: keep the cache bounded
                self._plans = {k: v for k, v in self._plans.items() if k[0] != "events"}
            self._plans[key] = np.ascontiguousarray(_find_events(signal, self.md), np.float64)
        return self._plans[key]

    def _recorded(self, output: list) -> tuple:
        key = ("output", tuple(output))
        if key not in self._plans:
            dtype, by = _recorded(self.md, output)
            vrs = {k: np.array([vr for _, vr in by[k]] or [0], dtype=np.uint32) for k in by}
            self._plans[key] = (dtype, by, vrs)
        return self._plans[key]

    def _take_log(self) -> list:
        dropped = C.c_long(0)
        text = self.lib.tm_log(self.handle, C.byref(dropped))
        lines = _parse_log(text or b"", dropped.value)
        self.lib.tm_clear_log(self.handle)
        return lines

    def fly(
        self,
        start_values: dict,
        input: Optional[np.ndarray],
        start_time: float,
        stop_time: float,
        output_interval: float,
        output: list,
        trajectory: bool = True,
        every: int = 1,
        max_rows: Optional[int] = None,
        keep_going: Optional[Callable[[int], bool]] = None,
        relative_tolerance: Optional[float] = None,
        watch: Optional[Sequence[str]] = None,
    ) -> Flown:
        """One flight with fmpy.simulate_fmu's arguments (tavtools.simulate.fmpy_arguments).

        trajectory: record fmpy's rows (every `every`-th sample and the last) or only the
        summary. max_rows bounds the samples (a flight that takes more fails: an FMU that does
        not advance cannot run forever). keep_going(samples) is asked between slices; False
        raises Interrupted with the rows so far. watch: without a trajectory, the Real
        outputs whose extremes are kept (the only ones read at every step; the last row is
        read whole at the end); None: all. The instance is reset before the next flight,
        whatever this one's outcome."""
        if self.lib.tm_used(self.handle):
            status = self.lib.tm_reset(self.handle)
            if status > 1:
                raise FlightError(f"fmi2Reset returned status {status}", self._take_log())
        fl, keep, dtype, by, rec, watched = self._prepare(
            start_values,
            input,
            start_time,
            stop_time,
            output_interval,
            output,
            trajectory,
            every,
            relative_tolerance,
            watch,
        )
        rec_t, rec_r, rec_i, rec_b = rec

        parts = []

        def drain():
            n = self.lib.tm_rows(self.handle)
            if n:
                parts.append(_rows(dtype, by, rec_t[:n], rec_r[:n], rec_i[:n], rec_b[:n]))
                self.lib.tm_drain(self.handle)

        def flown():
            drain()
            return self._flown(dtype, by, parts if trajectory else None, watched)

        if self.lib.tm_begin(self.handle, C.byref(fl)) != 0:
            raise FlightError(self.lib.tm_error(self.handle).decode(), self._take_log())
        while True:
            rc = self.lib.tm_run(self.handle, SLICE)
            if rc < 0:
                raise FlightError(self.lib.tm_error(self.handle).decode(), self._take_log())
            drain()
            samples = self.lib.tm_samples(self.handle)
            if rc == 0:
                break
            if max_rows is not None and samples > max_rows:
                raise FlightError(
                    f"the flight took more than {max_rows} samples without reaching its stop "
                    f"time (t = {self.lib.tm_time(self.handle)!r})",
                    self._take_log(),
                )
            if keep_going is not None and not keep_going(samples):
                if watched is not None and self.lib.tm_refresh(self.handle) != 0:
                    raise FlightError(self.lib.tm_error(self.handle).decode(), self._take_log())
                raise Interrupted(flown())
        del keep
        return flown()

    def _prepare(
        self,
        start_values,
        input,
        start_time,
        stop_time,
        output_interval,
        output,
        trajectory,
        every,
        relative_tolerance,
        watch,
    ):
        """The C flight of fmpy's arguments: (flight, the arrays it points into, the rows'
        dtype, the recorded variables by type, the trajectory buffers, the watched names)."""
        calls1, calls2 = self._start_calls(start_values)
        s1, s2 = _starts(calls1), _starts(calls2)
        fl = _Flight()
        fl.start_time, fl.stop_time = float(start_time), float(stop_time)
        fl.output_interval = float(output_interval)
        fl.tolerance_defined = relative_tolerance is not None
        fl.tolerance = 0.0 if relative_tolerance is None else float(relative_tolerance)
        fl.can_vary_step = self.can_vary
        fl.n_start1, fl.n_start2 = len(calls1), len(calls2)
        fl.start1, fl.start2 = s1, s2
        keep = [s1, s2]  # what the C side points into lives until the flight ends
        if input is not None:
            names, in_vr = self._inputs(input.dtype.names)
            t = np.ascontiguousarray(input[input.dtype.names[0]], dtype=np.float64)
            table = np.ascontiguousarray(np.stack([input[n] for n in names]), np.float64)
            events = self._events(input, t)
            keep += [t, table, events, in_vr]
            fl.n_in, fl.n_t, fl.n_events = len(names), len(t), len(events)
            fl.in_vr, fl.t = _ptr(in_vr, C.c_uint), _ptr(t, C.c_double)
            fl.table, fl.events = _ptr(table, C.c_double), _ptr(events, C.c_double)
        dtype, by, vrs = self._recorded(output)
        fl.n_real, fl.n_int, fl.n_bool = (len(by[k]) for k in ("Real", "Integer", "Boolean"))
        fl.real_vr = _ptr(vrs["Real"], C.c_uint)
        fl.int_vr = _ptr(vrs["Integer"], C.c_uint)
        fl.bool_vr = _ptr(vrs["Boolean"], C.c_uint)
        cap = SLICE + 2 if trajectory else 0
        rec_t = np.empty(max(cap, 1))
        rec_r = np.empty((max(cap, 1), max(fl.n_real, 1)))
        rec_i = np.empty((max(cap, 1), max(fl.n_int, 1)), dtype=np.intc)
        rec_b = np.empty((max(cap, 1), max(fl.n_bool, 1)), dtype=np.intc)
        keep += [rec_t, rec_r, rec_i, rec_b]
        fl.capacity, fl.every = cap, max(1, int(every))
        fl.rec_time, fl.rec_real = _ptr(rec_t, C.c_double), _ptr(rec_r, C.c_double)
        fl.rec_int, fl.rec_bool = _ptr(rec_i, C.c_int), _ptr(rec_b, C.c_int)
        reals = [n for n, _ in by["Real"]]
        watched = None
        fl.n_watch = -1
        if not trajectory and watch is not None:
            watched = [n for n in watch if n in reals][:64]
            cols = np.array([reals.index(n) for n in watched] or [0], dtype=np.intc)
            wvr = np.ascontiguousarray(vrs["Real"][cols], dtype=np.uint32)
            keep += [cols, wvr]
            fl.n_watch, fl.watch = len(watched), _ptr(cols, C.c_int)
            fl.watch_vr = _ptr(wvr, C.c_uint)
        return fl, keep, dtype, by, (rec_t, rec_r, rec_i, rec_b), watched

    def fly_many(
        self,
        kwargs: dict,
        starts: dict,
        inputs: dict,
        watch: Sequence[str],
        max_rows: int,
        error_size: int = 2048,
    ) -> dict:
        """Flights that differ from the template `kwargs` (fmpy's arguments) only in some start
        values and some inputs held over the whole flight: starts {name: values}, inputs
        {name: values}, one value per flight, in one call of the loop (no Python between two
        flights). Summary only, as fly(trajectory=False, watch=watch) gives it: returns
        {"last" (fmpy's dtype, a row per flight), "maximum", "max_abs" ({name: values} of the
        watched), "rows", "error" (a list: None, or what went wrong as the FMU logged it)}."""
        n = len(next(iter(starts.values()))) if starts else len(next(iter(inputs.values())))
        fl, keep, dtype, by, _, watched = self._prepare(
            kwargs["start_values"],
            kwargs.get("input"),
            kwargs["start_time"],
            kwargs["stop_time"],
            kwargs["output_interval"],
            kwargs["output"],
            False,
            1,
            None,
            watch,
        )
        first, second, left = self._plans[("start", frozenset(kwargs["start_values"]))]
        order = [v.name for v in first + second]
        kinds = {v.name: v.type for v in first + second}
        if any(kinds[k] not in ("Real", "Integer", "Enumeration") for k in starts):
            raise MasterUnavailable("fly_many varies Real and Integer start values only")
        slot = np.array([order.index(k) for k in starts] or [0], dtype=np.intc)
        value = np.ascontiguousarray(
            np.stack([np.asarray(v, dtype=np.float64) for v in starts.values()], axis=1)
            if starts
            else np.zeros((n, 1))
        )
        names, _ = self._inputs(kwargs["input"].dtype.names) if inputs else ([], None)
        in_col = np.array([names.index(k) for k in inputs] or [0], dtype=np.intc)
        in_value = np.ascontiguousarray(
            np.stack([np.asarray(v, dtype=np.float64) for v in inputs.values()], axis=1)
            if inputs
            else np.zeros((n, 1))
        )
        nr, ni, nb = (max(1, len(by[k])) for k in ("Real", "Integer", "Boolean"))
        out = {
            "last_time": np.zeros(n),
            "last_real": np.zeros((n, nr)),
            "max_real": np.zeros((n, nr)),
            "maxabs_real": np.zeros((n, nr)),
            "last_int": np.zeros((n, ni), dtype=np.intc),
            "last_bool": np.zeros((n, nb), dtype=np.intc),
            "status": np.zeros(n, dtype=np.intc),
            "samples": np.zeros(n, dtype=np.dtype(f"i{C.sizeof(C.c_long)}")),
        }
        errors = C.create_string_buffer(n * error_size)
        b = _Many()
        b.n_var, b.slot, b.value = len(starts), _ptr(slot, C.c_int), _ptr(value, C.c_double)
        b.n_in_var, b.in_col = len(inputs), _ptr(in_col, C.c_int)
        b.in_value = _ptr(in_value, C.c_double)
        b.max_samples, b.error_size = int(max_rows), error_size
        b.last_time = _ptr(out["last_time"], C.c_double)
        b.last_real = _ptr(out["last_real"], C.c_double)
        b.max_real = _ptr(out["max_real"], C.c_double)
        b.maxabs_real = _ptr(out["maxabs_real"], C.c_double)
        b.last_int = _ptr(out["last_int"], C.c_int)
        b.last_bool = _ptr(out["last_bool"], C.c_int)
        b.status = _ptr(out["status"], C.c_int)
        b.samples = _ptr(out["samples"], C.c_long)
        b.errors = C.cast(errors, C.c_char_p)
        done = self.lib.tm_fly_many(self.handle, C.byref(fl), C.byref(b), 0, n)
        self._take_log()
        if done != n:
            raise FlightError(self.lib.tm_error(self.handle).decode(), [])
        del keep
        reals = [name for name, _ in by["Real"]]
        last = _rows(
            dtype, by, out["last_time"], out["last_real"], out["last_int"], out["last_bool"]
        )
        raw = errors.raw
        error = [
            None
            if out["status"][i] == 0
            else raw[i * error_size : (i + 1) * error_size]
            .split(b"\0", 1)[0]
            .decode(errors="replace")
            for i in range(n)
        ]
        col = {name: k for k, name in enumerate(reals)}
        return {
            "last": last,
            "maximum": {w: out["max_real"][:, col[w]] for w in watched},
            "max_abs": {w: out["maxabs_real"][:, col[w]] for w in watched},
            "rows": out["samples"],
            "error": error,
        }

    def _flown(self, dtype, by, parts, watched=None) -> Flown:
        nr, ni, nb = (max(1, len(by[k])) for k in ("Real", "Integer", "Boolean"))
        lt = C.c_double(0.0)
        lr, mx, ma = np.zeros(nr), np.zeros(nr), np.zeros(nr)
        li, lb = np.zeros(ni, dtype=np.intc), np.zeros(nb, dtype=np.intc)
        self.lib.tm_summary(
            self.handle,
            C.byref(lt),
            _ptr(lr, C.c_double),
            _ptr(li, C.c_int),
            _ptr(lb, C.c_int),
            _ptr(mx, C.c_double),
            _ptr(ma, C.c_double),
        )
        last = _rows(dtype, by, np.array([lt.value]), lr[None, :], li[None, :], lb[None, :])
        reals = [n for n, _ in by["Real"]]
        result = None
        if parts is not None:
            result = np.concatenate(parts) if parts else np.empty(0, dtype)
        maximum, max_abs = dict(zip(reals, mx.tolist())), dict(zip(reals, ma.tolist()))
        if watched is not None:
            maximum = {n: maximum[n] for n in watched}
            max_abs = {n: max_abs[n] for n in watched}
        return Flown(
            result=result,
            last=last,
            maximum=maximum,
            max_abs=max_abs,
            rows=int(self.lib.tm_samples(self.handle)),
            log=self._take_log(),
        )


def _rows(dtype, by, t, r, i, b) -> np.ndarray:
    out = np.empty(len(t), dtype)
    out["time"] = t
    for k, (name, _) in enumerate(by["Real"]):
        out[name] = r[:, k]
    for k, (name, _) in enumerate(by["Integer"]):
        out[name] = i[:, k]
    for k, (name, _) in enumerate(by["Boolean"]):
        out[name] = b[:, k] != 0
    return out
