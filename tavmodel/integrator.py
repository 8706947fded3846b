"""Runtime integrator: Dormand-Prince 8(5,3) (DOP853) on plain Python floats.

Adaptive step size with the 5th/3rd-order error estimate and the 7th-order dense output of
Hairer, Norsett & Wanner (Solving ODEs I, II.10), as scipy's DOP853 does; terminal events located
on the dense output. Standard library only: the FMU calls this, and a C host that loads the FMU
must not get numpy or scipy (measured here: a scipy import makes a C host crash at exit). The
stages, error norm and dense-output coefficients are generated code, unrolled per state size
(tavmodel/_dop853_kernels.py, written by tools/gen_dop853_kernels.py from the tableau).

The solver runs ahead of the caller: a step is taken once, and every communication point that
falls inside it is served from the dense output. That is what keeps a co-simulation step cheap
when the communication step is shorter than the integrator's step. The right-hand side is
autonomous, fun(y) -> list: the caller holds its inputs constant and calls restart() when they
change. After a restart the solver does not run ahead: the next advance ends its last step on
its target, because a master that changed an input is likely to change it again at the next
communication point, which would throw the rest of a longer step away.
"""

import math
from typing import Any, Callable, Dict, Iterable, List, Optional, Sequence, Tuple

from ._dop853_kernels import KERNELS

#: A right-hand side: the state (or its first `reads` components) to its derivative.
RHS = Callable[[List[float]], List[float]]

SAFETY = 0.9
MIN_FACTOR = 0.2
MAX_FACTOR = 10.0
#: Work budget of one advance() call. One FMU communication step must come back: past it the
#: call raises IntegrationError with the state unchanged (a point-mass flight looping at low speed
#: while its mass burns away was seen to need millions of steps). ~1-5 s here.
MAX_STEPS_PER_ADVANCE = 100_000
ERROR_EXPONENT = -1.0 / 8.0


class IntegrationError(RuntimeError):
    """The solver could not continue (step size underflow or a non-finite derivative)."""


class Event:
    """A terminal event: g(y) crosses zero in `direction` (+1 rising, -1 falling).

    It counts as reached at a point where direction * g(y) >= 0, so a flight that starts past
    its limit stops at once instead of running through it. The solver locates the crossing on
    the dense output by Illinois regula falsi, to a few ulps of t.

    Parameters
    ----------
    name : str
        The event's name, which the flight reports as its stop reason ('orbit').
    g : callable
        g(y) -> float of the whole state y (a list of floats).
    direction : int
        +1: reached where g rises through 0; -1: where it falls through 0.
    """

    __slots__ = ("name", "g", "direction")

    def __init__(self, name: str, g: Callable[[List[float]], float], direction: int) -> None:
        self.name = name
        self.g = g
        self.direction = direction


class Solver:
    """Integrate dy/dt = fun(y) from (t0, y0) with terminal events.

    advance(t) returns (y(t), None) or, if an event comes first, (y_event, event) with the event
    time in self.event_time. The whole internal state is plain floats and lists: get_state() and
    set_state() copy it for FMU rollback and serialisation.

    reads = m says that fun reads only y[:m] (the later components are quadratures of the
    first m): the stages then pass fun a list of those m values only. atol is one number for
    every component. The stages are the generated kernels of tavmodel._dop853_kernels, one per
    (state size, m) pair listed there. The method: Hairer, Norsett & Wanner, Solving Ordinary
    Differential Equations I (2nd ed., Springer 1993), section II.10 (DOP853, its error estimate
    and 7th-order dense output); the starting step is their algorithm of II.4.

    Parameters
    ----------
    fun : callable
        The autonomous right-hand side fun(y) -> list of floats, y the state (or its first
        `reads` components); non-finite values reject the trial step.
    t0 : float
        The initial time (the flight's tau [-]).
    y0 : sequence of float
        The initial state; its size and `reads` must have a generated kernel.
    rtol, atol : float
        Relative and absolute tolerances of the error norm (atol one number for every
        component).
    events : iterable of Event
        The terminal events, checked after each accepted step.
    max_step : float
        The largest step (inf: none).
    max_steps_per_advance : int
        The work budget of one :meth:`advance`.
    reads : int, optional
        m: fun reads only y[:m]; all of y by default.

    Attributes
    ----------
    t, y : float, list of float
        The end of the last step and the state there (the solver runs ahead of the caller).
    event, event_time, event_y : Event, float, list of float
        The event reached and where, None while none is.
    n_steps, n_rejected : int
        Accepted and rejected steps so far.

    Raises
    ------
    ValueError
        No generated kernel for this state size and `reads`, naming the valid pairs.
    IntegrationError
        A non-finite derivative at the start point.
    """

    def __init__(
        self,
        fun: RHS,
        t0: float,
        y0: Sequence[float],
        rtol: float = 1e-10,
        atol: float = 1e-12,
        events: Iterable[Event] = (),
        max_step: float = math.inf,
        max_steps_per_advance: int = MAX_STEPS_PER_ADVANCE,
        reads: Optional[int] = None,
    ) -> None:
        n = len(y0)
        m = n if reads is None else reads
        try:
            self._kernel, self._dense = KERNELS[n, m]
        except KeyError:
            raise ValueError(
                f"state size = {n} with the right-hand side reading y[:{m}] has no "
                f"generated DOP853 kernel; the valid (size, reads) pairs are "
                f"{sorted(KERNELS)}"
            ) from None
        self.fun = fun
        self.max_steps_per_advance = max_steps_per_advance
        self.rtol = rtol
        self.atol = float(atol)
        self.events = list(events)
        self.max_step = max_step
        self.h_abs = None
        self.n_steps = 0
        self.n_rejected = 0
        self.restart(t0, y0)
        self.land = False  # a new flight runs ahead from its first step
        self.f_old = self.f = self._start_derivative()
        self.h_abs = self._initial_step()

    # -- state ------------------------------------------------------------------------------
    def restart(self, t: float, y: Sequence[float]) -> None:
        """Start afresh at (t, y), e.g. after the inputs changed. Keeps the step-size guess.

        Cheap on purpose (a master may change an input at every communication point): fun(y)
        is evaluated only when the next step needs it, and the next advance() ends its last
        step exactly on its target, so that no dense output is formed for a step the next
        input change would throw away."""
        y = list(map(float, y))
        self.t_old = self.t = t
        self.y_old = self.y = y
        self.f_old = self.f = None
        self.K = None
        self.F = None
        self.h_step = 0.0
        self.land = True
        self.g_old = g = [ev.direction * ev.g(y) for ev in self.events]
        self.event = None
        self.event_time = None
        self.event_y = None
        if g and not max(g) < 0.0:
            for ev, gi in zip(self.events, g):
                if gi >= 0.0:
                    self._set_event(ev, t, y)
                    break

    def get_state(self) -> Dict[str, Any]:
        """Everything needed to continue bit-identically, as JSON-friendly values (floats,
        lists, None; the event as its index in `events`)."""
        return {
            "t_old": self.t_old,
            "t": self.t,
            "y_old": self.y_old,
            "y": self.y,
            "f_old": self.f_old,
            "f": self.f,
            "K": None if self.K is None else list(self.K),
            "F": None if self.F is None else [list(r) for r in self.F],
            "h_step": self.h_step,
            "h_abs": self.h_abs,
            "land": self.land,
            "g_old": self.g_old,
            "event": None if self.event is None else self.events.index(self.event),
            "event_time": self.event_time,
            "event_y": self.event_y,
            "n_steps": self.n_steps,
            "n_rejected": self.n_rejected,
        }

    def set_state(self, s: Dict[str, Any]) -> None:
        """Take a state of :meth:`get_state` of a solver with the same fun and events."""

        def copy(x):
            return None if x is None else list(x)

        self.t_old, self.t = s["t_old"], s["t"]
        self.y_old, self.y = list(s["y_old"]), list(s["y"])
        self.f_old, self.f = copy(s["f_old"]), copy(s["f"])
        self.K = copy(s["K"])
        self.F = None if s["F"] is None else [tuple(r) for r in s["F"]]
        self.h_step, self.h_abs, self.land = s["h_step"], s["h_abs"], s["land"]
        self.g_old = list(s["g_old"])
        self.event = None if s["event"] is None else self.events[s["event"]]
        self.event_time = s["event_time"]
        self.event_y = None if s["event_y"] is None else list(s["event_y"])
        self.n_steps, self.n_rejected = s["n_steps"], s["n_rejected"]

    # -- stepping ---------------------------------------------------------------------------
    def advance(self, t_target: float) -> Tuple[List[float], Optional[Event]]:
        """The state at t_target, or at the first event before it.

        Parameters
        ----------
        t_target : float
            The time to reach; one inside the last step costs only its dense output.

        Returns
        -------
        tuple
            (y(t_target), None), or (y at the event, the Event) with its time in event_time.

        Raises
        ------
        IntegrationError
            More than max_steps_per_advance steps, a step-size underflow or a derivative that
            stays non-finite; the solver's state is then that before the call.
        """
        if t_target <= self.t and self.event is None:  # the common case: inside the last step
            return self.solution_at(t_target), None
        saved = None
        steps = 0
        land = t_target if self.land else None
        while True:
            if self.event is not None and self.event_time <= t_target:
                self.land = False
                return self.event_y, self.event
            if t_target <= self.t or self.event is not None:
                # an event pending beyond t_target lies in the current step, as t_target does
                self.land = False
                return self.solution_at(t_target), None
            if saved is None:
                # steps only replace attributes, never mutate them: a shallow copy restores all
                saved = self.__dict__.copy()
            if steps >= self.max_steps_per_advance:
                self.__dict__.update(saved)
                raise IntegrationError(
                    f"more than {self.max_steps_per_advance} integrator steps on the way to "
                    f"{t_target!r} (a stiff or endless flight); use shorter steps"
                )
            try:
                self._step(land)
            except IntegrationError:
                self.__dict__.update(saved)  # the caller keeps the state before this call
                raise
            steps += 1

    def solution_at(self, t: float) -> List[float]:
        """The state at t from the dense output of the last step [t_old, t] (7th order,
        Hairer-Norsett-Wanner II.6 and II.10).

        Raises
        ------
        IntegrationError
            No step covers t (the solver restarted at t and has not stepped since).
        """
        if t == self.t:
            return self.y
        if t == self.t_old:
            return self.y_old
        if self.F is None:
            if self.K is None:  # restarted at self.t and not stepped since: nothing covers t
                raise IntegrationError(
                    f"no integrator step covers t = {t!r}: the solver restarted at t = {self.t!r}"
                )
            self.F = self._dense(
                self.fun, self.y_old, self.y, self.f_old, self.f, self.K, self.h_step
            )
        x = (t - self.t_old) / self.h_step
        r = 1.0 - x
        # scipy's Dop853DenseOutput evaluation, unrolled: y_old + x(F0 + r(F1 + x(F2 + ...)))
        return [
            y0 + x * (f0 + r * (f1 + x * (f2 + r * (f3 + x * (f4 + r * (f5 + x * f6))))))
            for f0, f1, f2, f3, f4, f5, f6, y0 in self.F
        ]

    def _start_derivative(self):
        f = self.fun(self.y)
        if not all(map(math.isfinite, f)):
            raise IntegrationError(f"non-finite derivative at the start point t = {self.t!r}")
        return f

    def _initial_step(self):
        # Hairer's starting step (scipy.integrate._ivp.common.select_initial_step)
        y, f = self.y, self.f
        scale = [self.atol + abs(a) * self.rtol for a in y]
        d0 = _rms([a / s for a, s in zip(y, scale)])
        d1 = _rms([a / s for a, s in zip(f, scale)])
        h0 = 1e-6 if d0 < 1e-5 or d1 < 1e-5 else 0.01 * d0 / d1
        y1 = [a + h0 * b for a, b in zip(y, f)]
        f1 = self.fun(y1)
        if not all(map(math.isfinite, f1)):
            return h0
        d2 = _rms([(a - b) / s for a, b, s in zip(f1, f, scale)]) / h0
        if d1 <= 1e-15 and d2 <= 1e-15:
            h1 = max(1e-6, h0 * 1e-3)
        else:
            h1 = (0.01 / max(d1, d2)) ** (1.0 / 8.0)
        return min(100 * h0, h1, self.max_step)

    def _step(self, t_land=None):
        """One accepted step. With t_land, a step that would reach or pass t_land is cut to end
        on it exactly (and the step-size guess is kept for the steps after it)."""
        fun, y, t = self.fun, self.y, self.t
        f = self.f
        if f is None:  # first step after a restart
            f = self.f_old = self.f = self._start_derivative()
        min_step = 10.0 * abs(math.nextafter(t, math.inf) - t)
        h = min(self.h_abs, self.max_step)
        landed = False
        if t_land is not None and min_step <= t_land - t <= h:
            h = t_land - t
            landed = True
        rejected = False
        while True:
            if h < min_step:
                raise IntegrationError(f"step size {h!r} underflow at t = {t!r}")
            y_new, err, K = self._kernel(fun, y, f, h, self.atol, self.rtol)
            if err < 1.0:
                f_new = fun(y_new)
                if all(map(math.isfinite, f_new)):
                    break
                err = math.inf
            self.n_rejected += 1
            h *= max(MIN_FACTOR, SAFETY * err**ERROR_EXPONENT) if math.isfinite(err) else MIN_FACTOR
            rejected = True
            landed = False
        if landed:
            # the step was cut short: its error bounds the guess (uncapped) but does not set it
            if err > 0.0:
                self.h_abs = min(self.h_abs, h * SAFETY * err**ERROR_EXPONENT)
        else:
            if err == 0.0:
                factor = MAX_FACTOR
            else:
                factor = min(MAX_FACTOR, SAFETY * err**ERROR_EXPONENT)
            if rejected:
                factor = min(1.0, factor)
            self.h_abs = h * factor
        self.n_steps += 1
        self.t_old, self.y_old, self.f_old = t, y, f
        self.t, self.y, self.f = (t_land if landed else t + h), y_new, f_new
        self.h_step = h
        self.K = K
        self.F = None
        self._locate_events()

    # -- events -----------------------------------------------------------------------------
    # g values are kept signed (direction * g): an event is reached where its value is >= 0,
    # and before every step all are < 0 (else the flight would have stopped).
    def _locate_events(self):
        y = self.y
        g_new = [ev.direction * ev.g(y) for ev in self.events]
        g_old, self.g_old = self.g_old, g_new
        if not g_new or max(g_new) < 0.0:  # the usual case (NaN-safe: max then is NaN or >= 0)
            return
        first = None
        for ev, g0, g1 in zip(self.events, g_old, g_new):
            if g0 < 0.0 <= g1:
                t_e = self._root(ev, g0, g1)
                if first is None or t_e < first[1]:
                    first = (ev, t_e)
        if first is not None:
            ev, t_e = first
            self._set_event(ev, t_e, self.solution_at(t_e))

    def _root(self, ev, g0, g1):
        """Illinois regula falsi on the dense output, to a few ulps of t."""
        a, b = self.t_old, self.t
        fa, fb = g0, g1
        d = ev.direction
        side = 0
        for _ in range(200):
            if b - a <= 4.0 * math.ulp(max(abs(a), abs(b))) + 1e-300:
                break
            c = b - fb * (b - a) / (fb - fa) if fb != fa else 0.5 * (a + b)
            if not a < c < b:
                c = 0.5 * (a + b)
            fc = d * ev.g(self.solution_at(c))
            if fc >= 0.0:
                b, fb = c, fc
                if side == 1:
                    fa *= 0.5
                side = 1
            else:
                a, fa = c, fc
                if side == -1:
                    fb *= 0.5
                side = -1
        return b  # the first point found with the event reached

    def _set_event(self, ev, t, y):
        self.event = ev
        self.event_time = t
        self.event_y = list(y)


def _rms(xs):
    return math.sqrt(sum(x * x for x in xs) / len(xs)) if xs else 0.0
