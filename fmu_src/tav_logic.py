"""TAV's model behind both FMI bindings: the variables of interface.py mapped onto a
tavmodel.Flight (non-dimensional mode) or a tavmodel.PlanetFlight (planet mode), refusals as
logged errors.

:class:`TavLogic` knows no FMI version and no FMI state: the bindings (tav_slave_fmi2.py on
tavfmi.slave_fmi2 for FMI 2.0, tav_slave_fmi3.py for FMI 3.0) hold one, check each call against
tavfmi.states and route it here, and give it the three log functions. No exception leaves it
for a refusal or a physical limit: pythonfmu and pythonfmu3 turn any exception into a fatal
error and release the instance (no upstream issue found); the FMU's C status shim instead
returns an Error status for a call during which an error was logged, so the instance and its
last valid state survive.
Standard library only: this file is bundled into the FMU.
"""

import math

from fmu_src.interface import VARIABLES
from tavfmi import snapshot
from tavfmi.table import names
from tavmodel import parameters as P
from tavmodel import planets
from tavmodel.codes import DYNAMICS, EVENT_CODES, NONDIMENSIONAL, SPHERICAL, SPHERICAL_3D
from tavmodel.flight import THETA_WARNING, Flight, IntegrationError, check_inputs
from tavmodel.planet_flight import (
    DENSITY_SCALE_NEEDS_PLANET,
    LEVEL4_NEEDS_PLANET,
    LEVEL5_ONLY,
    PlanetFlight,
    check_level5_settings,
    check_level_settings,
)
from tavmodel.scales import mach_from_upsilon

PARAMETERS = names(VARIABLES, "parameter")
#: the outputs read from the flight when asked, not copied at every step (dynamics 5's
#: geographic position costs more than every other output together; most steps nobody reads it)
GEOGRAPHIC = ("latitude", "longitude", "heading")
#: logged (once an instance, until a reset) at the first step after a stop, which answers
#: Discard with the state held: a clean stop stays clean in an importer that steps on
STOPPED_ALREADY = (
    "the flight has already stopped ({reason}); this step and every later one is discarded, "
    "the state held at the stop (reset the FMU to fly again)"
)
#: the arguments of tavmodel.Flight that the non-dimensional mode passes, each from the FMU
#: variable of its name (planet mode passes PlanetFlight.PARAMETERS)
FLIGHT_ARGUMENTS = (
    "dynamics",
    "upsilon_0",
    "upsilon_o",
    "i_sp",
    "g_ratio",
    "eta",
    "Lambda",
    "theta_0",
    "mu_0",
    "rtol",
    "upsilon_rest",
)


class TavLogic:
    """The values of TAV's variables (as attributes) and what the FMI calls do with them.

    Parameters
    ----------
    log_error, log_warning, log_event : callable
        Log a message (str) with status Error (the call then answers Error), Warning (a note:
        the status stays) or OK in the category logEvents.
    """

    def __init__(self, log_error, log_warning, log_event):
        self.log_error, self.log_warning, self.log_event = log_error, log_warning, log_event
        self._geographic_source = None  # the PlanetFlight that GEOGRAPHIC are read from
        for v in VARIABLES:
            if v.name in GEOGRAPHIC:
                continue  # properties
            if v.causality in ("parameter", "input"):
                setattr(self, v.name, v.start)
            elif v.type == "Integer":
                setattr(self, v.name, 0)
            else:
                setattr(self, v.name, 0.0)
        self.event_time = -1.0
        # a stop reached outside a step (at the initialisation, at an input change): the next
        # step reports it as a step that reached it would (False, nothing moved)
        self.stop_unreported = False
        self.repeat_logged = False  # STOPPED_ALREADY was logged (not part of the FMU state)
        self.flight = None  # a Flight or a PlanetFlight: advance(t) in the FMU's time unit
        self.failure = None  # why initialisation failed, if it did
        self.t_start = 0.0
        self.t_scale = 1.0  # t_H in planet mode: FMU time = t_start + t_scale * tau
        self.planet_mode = False

    # -- inputs --------------------------------------------------------------------------------
    def set_inputs(self, pairs):
        """Set inputs, ``[(name, value), ...]`` in the order of the FMI call: each checked (a
        refused one logs why and keeps its value), the accepted ones applied to the flight at
        once, with one restart of its integrator."""
        held = {"eta": self.eta, "Lambda": self.Lambda, "sigma": self.sigma}
        pending = False
        for name, value in pairs:
            try:
                self._check_input(name, value, held)
            except ValueError as e:
                if pending:  # the inputs before it take effect first, as if set one by one
                    self._apply_inputs(**held)
                    pending = False
                self.log_error(f"input refused, keeping {name} = {held[name]!r}: {e}")
                continue
            held[name] = value
            pending = True
        if pending:
            self._apply_inputs(**held)

    def _check_input(self, name, value, held):
        if name == "sigma":
            P.sigma.check(value)
            flight = self.flight
            if flight is not None and value != 0.0 and self.dynamics != SPHERICAL_3D:
                raise ValueError(
                    LEVEL5_ONLY.format(
                        name="sigma", value=repr(value), dynamics=self.dynamics, default="0.0"
                    )
                )
        else:
            check_inputs(*(value if n == name else held[n] for n in ("eta", "Lambda")))

    def _apply_inputs(self, eta, Lambda, sigma):
        self.eta, self.Lambda, self.sigma = eta, Lambda, sigma
        flight = self.flight
        if flight is not None:
            flying = flight.reason is None
            flight.set_inputs(eta, Lambda, sigma)
            self._copy_outputs()
            if flying and flight.reason is not None:  # e.g. less lift put a glide below ground
                self._log_stop_or_warning()
                self.stop_unreported = True

    # -- initialisation ------------------------------------------------------------------------
    def setup_experiment(self, start_time):
        if self.start_time_ok(start_time):
            self.t_start = start_time

    def preview_outputs(self):
        """Outputs and calculated parameters in initialisation mode, from the parameters set so
        far: masters (libcosim) read them there to initialise connected inputs. A parameter
        out of range leaves them as they were; exiting initialisation reports it."""
        try:
            self.flight = self._new_flight()
            self._copy_outputs()
        except Exception:  # ValueError, or a bug: never fatal here; exiting initialisation logs
            pass
        self.flight = None

    def initialize(self):
        """Build the flight from the parameters (exit of initialisation mode). Never raises: a
        refusal (ValueError) or a bug is a logged error, and every later step refuses too."""
        self.stop_unreported = False
        try:
            self.flight = self._new_flight()
            self.failure = None
            self._copy_outputs()
        except Exception as e:
            self.flight = None
            why = str(e) if isinstance(e, ValueError) else f"{type(e).__name__}: {e}"
            self.failure = f"initialisation failed: {why}"
            self.log_error(self.failure)
            return
        self._log_stop_or_warning()
        self.stop_unreported = self.flight.reason is not None

    def _new_flight(self):
        P.planet.check(self.planet)
        P.dynamics.check(self.dynamics)
        if self.planet == NONDIMENSIONAL and self.dynamics in (SPHERICAL, SPHERICAL_3D):
            raise ValueError(
                LEVEL4_NEEDS_PLANET.format(value=repr(self.dynamics), choices=list(DYNAMICS))
            )
        # before the mode's own checks, in both modes (the native FMU checks in this order)
        check_level_settings(self.dynamics, self.rotation, self.atmosphere)
        check_level5_settings(
            self.dynamics, self.latitude_0, self.longitude_0, self.heading_0, self.gravity,
            self.sigma,
        )  # fmt: skip
        if self.planet == NONDIMENSIONAL:
            if P.density_scale.check(self.density_scale) != P.density_scale.default:
                raise ValueError(
                    DENSITY_SCALE_NEEDS_PLANET.format(
                        value=repr(self.density_scale), default=repr(P.density_scale.default)
                    )
                )
            self.planet_mode = False
            self.t_scale = 1.0
            self.V_H = self.t_H = self.H = 0.0
            self._mach_per_upsilon = mach_from_upsilon(1.0, P.gamma.check(self.gamma))
            return Flight(**{name: getattr(self, name) for name in FLIGHT_ARGUMENTS})
        body = planets.get(self.planet)
        for name in PlanetFlight.SCALE_ARGUMENTS:
            P.PARAMETERS[name].check(getattr(self, name))
        # the calculated parameters take the planet's scales as soon as the arguments of the
        # scales are valid, before the flight's own checks (the native FMU does the same)
        self.t_scale = body.t_H
        self.V_H, self.t_H, self.H = body.V_H, body.t_H, body.H
        flight = PlanetFlight(
            body, **{name: getattr(self, name) for name in PlanetFlight.PARAMETERS}
        )
        self.planet_mode = True
        return flight

    # -- stepping ------------------------------------------------------------------------------
    def step(self, current_time, step_size):
        """One communication step; False asks the master to terminate. (One frame, not two: it
        is the hot path of every co-simulation step.)"""
        try:
            flight = self.flight
            if flight is None:
                self.log_error(self.failure or "doStep before initialisation")
                return False
            if flight.reason is not None:
                if self.stop_unreported:  # the stop was logged where it happened
                    self.stop_unreported = False
                    return False
                if not self.repeat_logged:
                    self.repeat_logged = True
                    self.log_event(STOPPED_ALREADY.format(reason=flight.reason))
                return False
            if not (step_size > 0.0 and step_size < math.inf):  # also refuses NaN
                self.log_error(
                    f"communication step size = {step_size!r} is outside the valid range (0, inf)"
                )
                return True
            # the time since the start in the FMU's unit; tau = t exactly when t_scale = 1
            t = current_time + step_size - self.t_start
            if not -math.inf < t / self.t_scale < math.inf:  # a NaN or infinite time, an overflow
                self.log_error(
                    f"communication point t + h = {current_time + step_size!r} is not "
                    f"a finite number; the valid range is (-inf, inf) (t = "
                    f"{current_time!r}, h = {step_size!r}); state kept"
                )
                return True
            try:
                reason = flight.advance(t)
            except IntegrationError as e:
                self.log_error(f"integration failed, state kept at t = {current_time!r}: {e}")
                return True
            self._copy_outputs()
            if reason is not None or (not flight.theta_warned and flight.theta_is_large()):
                self._log_stop_or_warning()
            return reason is None
        except Exception as e:  # a bug must not become a fatal error and lose the instance
            self.log_error(f"doStep at t = {current_time!r} failed: {type(e).__name__}: {e}")
            return False

    def _log_stop_or_warning(self):
        flight = self.flight
        if flight.reason is not None:
            self.event_time = self.t_start + flight.tau * self.t_scale
            self.log_event(
                f"{flight.reason}: the flight stopped at t = {self.event_time!r} (tau = "
                f"{flight.tau!r}), upsilon = {flight.upsilon!r}, mu = {flight.mu!r}; "
                f"the outputs hold this point; the FMU asks to terminate"
            )
        elif flight.theta_warned:
            self.log_warning(
                f"theta = {flight.theta!r} rad at tau = {flight.tau!r}: beyond "
                f"{THETA_WARNING} rad the small-angle equilibrium model is doubtful"
            )

    def _copy_outputs(self):
        f = self.flight
        self.upsilon = f.upsilon
        self.theta = f.theta
        self.mu = f.mu
        self.Delta = f.Delta
        self.mass_ratio = f.mass_ratio
        self.load_factor = f.load_factor
        self.tau = f.tau
        self.event = EVENT_CODES[f.reason] if f.reason is not None else 0
        if self.planet_mode:  # PlanetFlight's dimensional outputs
            self.Mach, self.V, self.h, self.D, self.q = f.Mach, f.V, f.h, f.D, f.q
            self.crossrange = f.crossrange
            self._geographic_source = f
        else:
            self.Mach = f.upsilon * self._mach_per_upsilon
            self._geographic_source = None

    # the flight of the last _copy_outputs (the preview's in initialisation mode, as the values
    # copied there would be); 0 outside planet mode and at dynamics 1-4
    @property
    def latitude(self):
        f = self._geographic_source
        return 0.0 if f is None else f.latitude

    @property
    def longitude(self):
        f = self._geographic_source
        return 0.0 if f is None else f.longitude

    @property
    def heading(self):
        f = self._geographic_source
        return 0.0 if f is None else f.heading

    # -- rollback ------------------------------------------------------------------------------
    def state(self):
        """Everything a replay needs, as JSON-friendly values."""
        state = {name: getattr(self, name) for name in PARAMETERS}
        state.update(
            {
                "eta": self.eta,
                "Lambda": self.Lambda,
                "sigma": self.sigma,
                "t_start": self.t_start,
                "event_time": self.event_time,
                "failure": self.failure,
                "stop_unreported": self.stop_unreported,
                "flight": None if self.flight is None else self.flight.get_state(),
            }
        )
        return state

    def restore(self, s):
        """Take a state of :meth:`state` (raises on one that does not fit: the bindings restore
        through tavfmi.snapshot.restore_or_refuse)."""
        for name in PARAMETERS:
            setattr(self, name, s[name])
        self.eta, self.Lambda, self.sigma = s["eta"], s["Lambda"], s["sigma"]
        self.t_start, self.event_time, self.failure = s["t_start"], s["event_time"], s["failure"]
        self.stop_unreported = s["stop_unreported"]
        if s["flight"] is None:
            self.flight = None
            return
        self.flight = self._new_flight()  # the parameters may have come with the state
        self.flight.set_state(s["flight"])
        self._copy_outputs()

    def restore_or_refuse(self, state, call):
        """Restore an FMU state, or refuse it with a logged error, the current state kept;
        returns whether it was taken."""
        return snapshot.restore_or_refuse(self.state, self.restore, state, call, self.log_error)

    def start_time_ok(self, start_time):
        """False (and a logged error) for a start time that would make every later time NaN."""
        if -math.inf < start_time < math.inf:
            return True
        self.log_error(
            f"start time = {start_time!r} is not a finite number; the valid range is "
            f"(-inf, inf); keeping t_start = {self.t_start!r}"
        )
        return False
