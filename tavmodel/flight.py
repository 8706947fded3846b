"""One flight of the vehicle: the dynamics, its state, the inputs and the physical limits.

This is what the FMU runs, without any FMI in it: pure Python floats and the standard library.
Time is tau throughout; :class:`tavmodel.planet_flight.PlanetFlight` flies in seconds on top of
it (the FMU's planet mode).

Dynamics (the FMU's `dynamics` parameter, codes in :mod:`tavmodel.codes`):

- 1, equilibrium, theta neglected beside 1/Lambda: dv/dtau from VI.1 (VII.1 for eta = 0);
  state (v, Delta, ln m); theta reported from V.11, mu from V.7.
- 2, equilibrium with theta from V.11 fed back into V.6; state (v, Delta, ln m).
- 3, point mass: IV.4, IV.5 with centrifugal relief, IV.9 with the sign fix;
  state (v, theta, ln mu, Delta, ln m).
- 4, point mass over a spherical, optionally rotating planet, in an isothermal or a standard
  atmosphere (tavmodel.spherical, docs/fidelity.md); state (v, theta, zeta, Delta, ln m).
- 5, point mass over a rotating spherical planet in three dimensions, banked, with J2
  (tavmodel.spherical3d); state (v, theta, psi, zeta, lam, phi, ln m) in the track frame.

Equilibrium flight assumes small theta, so dDelta/dtau = v in 1 and 2 (as VI.5, VII.5 do).
The valid ranges and defaults of the arguments are those of :mod:`tavmodel.parameters`.
"""

import math
import weakref
from typing import Any, Dict, Optional

from . import checks, spherical, spherical3d
from . import equations as eq
from . import parameters as P
from .codes import (
    DYNAMICS,
    EQUILIBRIUM,
    EQUILIBRIUM_SIMPLE,
    LEVELS,
    POINT_MASS,
    SPHERICAL,
    SPHERICAL_3D,
)
from .integrator import Event, IntegrationError, Solver
from .parameters import check_inputs
from .scales import load_factor

HALF_PI = math.pi / 2
THETA_WARNING = 0.2  # rad; beyond it the small-angle equilibrium model is doubtful
#: ln(m/m0) below which a flight with a ground (planet mode) refuses to go: there m/m0 ~ 1e-304,
#: and a little further the ground's mu-ratio mu_ground m0/m overflows (e^709) and m/m0 itself
#: underflows to 0 (e^-745), where no pressure or altitude follows from mu: the exponent cap
LN_MASS_RATIO_MIN = -eq.EXPONENT_CAP
#: The largest mu-ratio an output reports (a state's ln mu, or a level-4 atmosphere's mu far below
#: the ground in a dense output, capped at the exponent cap rather than overflowing)
MU_REPORTED_MAX = math.exp(eq.EXPONENT_CAP)


def _level5_only(name: str, value: float, dynamics: int, default: float) -> ValueError:
    return ValueError(
        f"{name} = {value!r} is valid only at dynamics 5; the valid value at dynamics "
        f"{dynamics} is {default!r}"
    )


class Flight:
    """A flight from v(0) = upsilon_0 with inputs eta, Lambda held between set_inputs calls.

    Time is tau = t/t_H [III.11]; every quantity is non-dimensional (upsilon-number, mu-ratio,
    Delta = D/(2H)). The flight stops for good at the first physical limit: 'orbit' (upsilon
    reaches upsilon_o), 'rest' (upsilon falls to upsilon_rest) and, given a ground, 'ground'.

    Parameters
    ----------
    dynamics : int
        1, 2, 3, 4 or 5 (:mod:`tavmodel.codes`; see the module docstring).
    upsilon_0 : float
        Initial upsilon-number V/V_H [III.4], 0 < upsilon_0 < upsilon_o.
    upsilon_o : float
        Orbital upsilon-number sqrt(R/(2H)), in (1, 1e4].
    i_sp : float
        Non-dimensional specific impulse I_sp/t_H [IV.8], >= 1e-6.
    g_ratio : float
        g/g0, in (0, 1e3].
    eta : float
        Thrust-to-weight ratio F/(m g), in [0, 100]; an input (:meth:`set_inputs`).
    Lambda : float
        Lift-to-drag ratio L/D, in [1e-6, 100]; an input.
    theta_0 : float
        Initial flight-path angle [rad] (dynamics 3), in [-pi/2, pi/2]; in 1 and 2 theta is V.11.
    mu_0 : float
        Initial mu-ratio [III.9] (dynamics 3), in [1e-100, 1e100]; in 1 and 2 mu is V.7.
    rtol : float
        Relative tolerance of the DOP853 integrator, in [1e-14, 1e-3] (atol = 1e-3 rtol).
    upsilon_rest : float
        The upsilon-number at which a glide counts as at rest, 1e-6 <= upsilon_rest < upsilon_0.
    mu_ground : float, optional
        The mu-ratio at the ground for the initial mass, p0/(g m0/(C_D S)) [III.9] (planet mode);
        the flight then stops there ('ground') and refuses to burn below m/m0 = e^-700.
    zeta_0 : float, optional
        Initial altitude h_0/H (dynamics 4 and 5, which start from it instead of mu_0).
    sphere : tavmodel.spherical.Sphere, optional
        The planet of dynamics 4 and 5 (rotation and atmosphere); mu_ground alone instead gives
        the isothermal non-rotating planet. Its ground is zeta = 0 and its orbit the circular
        speed at the flight's radius (spherical.flight_events); zeta is then an output too. At
        dynamics 5 its omega is the rotation about the planet's north axis (< 0 retrograde).
    sigma : float
        Bank angle [rad] (dynamics 5; 0 elsewhere), finite: 0 lift up, > 0 lift to the right of
        the velocity; an input (:meth:`set_inputs`).
    latitude_0, longitude_0, heading_0 : float
        Dynamics 5: the start's geographic latitude in [-pi/2, pi/2], longitude (east) in
        [-2 pi, 2 pi] and heading (clockwise from north) in [0, 2 pi) [rad]; elsewhere their
        defaults 0, 0 and pi/2.
    j2 : float
        Dynamics 5: the planet's J2 in [-0.1, 0.1] (0, the default: inverse-square gravity).

    Attributes
    ----------
    tau : float
        The time reached.
    upsilon, theta, mu, Delta, mass_ratio, load_factor : float
        The outputs at tau: upsilon-number, flight-path angle [rad], mu-ratio, distance
        D/(2H), m/m0 and the aerodynamic load factor sqrt(L^2 + D^2)/(m g).
    zeta : float or None
        The altitude h/H (dynamics 4 and 5), None in the others.
    latitude, longitude, heading, Delta_cross : float or None
        Dynamics 5: geographic latitude [-pi/2, pi/2], longitude (-pi, pi], heading [0, 2 pi)
        [rad], and the crossrange over 2H (positive to the right of the initial great circle,
        along which Delta is then measured); None in the others.
    reason : str or None
        Why the flight stopped ('orbit', 'rest', 'ground'; at dynamics 5 also 'vertical' and
        'off_track', tavmodel.spherical3d), None while flying.

    Raises
    ------
    ValueError
        An argument out of its range, naming it, its value and the valid range
        (:mod:`tavmodel.parameters`).
    """

    def __init__(
        self,
        dynamics: int,
        upsilon_0: float,
        upsilon_o: float,
        i_sp: float,
        g_ratio: float = P.g_ratio.default,
        eta: float = P.eta.default,
        Lambda: float = P.Lambda.default,
        theta_0: float = P.theta_0.default,
        mu_0: float = P.mu_0.default,
        rtol: float = P.rtol.default,
        upsilon_rest: float = P.upsilon_rest.default,
        mu_ground: Optional[float] = None,
        zeta_0: Optional[float] = None,
        sphere: Optional["spherical.Sphere"] = None,
        sigma: float = 0.0,
        latitude_0: float = 0.0,
        longitude_0: float = 0.0,
        heading_0: float = HALF_PI,
        j2: float = 0.0,
    ) -> None:
        checks.one_of("dynamics", dynamics, LEVELS)
        checks.positive("upsilon_o", upsilon_o)
        P.upsilon_o.check(upsilon_o)
        checks.finite("sigma", sigma)
        # -- dynamics 4 and 5: the start and the planet (its orbit speed depends on r, omega) --
        self.sphere = self.frame = None
        self.zeta = None  # altitude h/H, an output of dynamics 4 and 5
        self.Delta_cross = None  # dynamics 5; latitude, longitude, heading: properties
        self._geographic = None
        if dynamics != SPHERICAL_3D:
            for name, value, default in (
                ("sigma", sigma, 0.0),
                ("latitude_0", latitude_0, 0.0),
                ("longitude_0", longitude_0, 0.0),
                ("heading_0", heading_0, HALF_PI),
                ("j2", j2, 0.0),
            ):
                if value != default:
                    raise _level5_only(name, value, dynamics, default)
        if dynamics >= SPHERICAL:
            if sphere is None and mu_ground is not None:
                sphere = spherical.Sphere.isothermal(mu_ground)
            elif mu_ground is not None:
                raise ValueError(
                    f"mu_ground = {mu_ground!r} is set by the sphere at dynamics {dynamics} "
                    f"(its atmosphere at zeta = 0); the valid value is None"
                )
            if dynamics == SPHERICAL:
                spherical.check_start(sphere, upsilon_o, upsilon_0, theta_0, zeta_0)
            else:
                spherical3d.check_start_3d(
                    sphere, upsilon_o, upsilon_0, theta_0, zeta_0, latitude_0, longitude_0,
                    heading_0, j2,
                )  # fmt: skip
                self.frame = spherical3d.TrackFrame(latitude_0, longitude_0, heading_0)
            self.sphere = sphere
            mu_ground = sphere.mu_ground
        else:
            checks.below_orbit("upsilon_0", upsilon_0, upsilon_o)
        # -- end of dynamics 4 and 5 --
        checks.in_range("upsilon_rest", upsilon_rest, P.upsilon_rest.low, upsilon_0, high_open=True)
        # finite ranges that keep every term of IV.8, IV.9 and V.11 finite (a subnormal i_sp or a
        # huge g_ratio made the mass flow and theta overflow: inf, NaN, ZeroDivisionError)
        P.i_sp.check(i_sp)
        P.g_ratio.check(g_ratio)
        P.rtol.check(rtol)
        check_inputs(eta, Lambda)
        if dynamics == POINT_MASS:
            P.theta_0.check(theta_0)
            P.mu_0.check(mu_0)
        if mu_ground is not None:
            checks.positive("mu_ground", mu_ground)
        self.dynamics = dynamics
        self.upsilon_o = upsilon_o
        self.i_sp = i_sp
        self.g_ratio = g_ratio
        self.upsilon_rest = upsilon_rest
        self.mu_ground = mu_ground
        # the lowest ln(m/m0) a reported point may have (no limit without a ground)
        self.ln_mass_ratio_min = -math.inf if mu_ground is None else LN_MASS_RATIO_MIN
        self.eta = eta
        self.Lambda = Lambda
        self.sigma = sigma
        self.j2 = j2
        self.tau = 0.0
        self.reason = None  # why the flight stopped: 'orbit', 'rest', 'ground'
        self.theta_warned = False
        if dynamics == POINT_MASS:
            y0 = [upsilon_0, theta_0, math.log(mu_0), 0.0, 0.0]
        elif dynamics == SPHERICAL:
            y0 = [upsilon_0, theta_0, zeta_0, 0.0, 0.0]
        elif dynamics == SPHERICAL_3D:  # the track frame's equator, heading its east
            y0 = [upsilon_0, theta_0, HALF_PI, zeta_0, 0.0, 0.0, 0.0]
        else:
            y0 = [upsilon_0, 0.0, 0.0]
        self.y = y0
        atol = rtol * 1e-3
        rhs, self._set_rhs_inputs = self._rhs()
        reads = {POINT_MASS: 3, SPHERICAL: 5, SPHERICAL_3D: 7}.get(dynamics, 1)
        self.solver = Solver(rhs, 0.0, y0, rtol=rtol, atol=atol, events=self._events(), reads=reads)
        if self.solver.event is not None:
            self._stop(self.solver.event, self.solver.event_y)
        self._set_outputs()

    # -- model ------------------------------------------------------------------------------
    def _rhs(self):
        """(f, set_inputs): the right-hand side, and the setter of the inputs it holds,
        set_inputs(eta, Lambda, sigma).

        The inputs live in the closure's cells, as fast to read as constants; set_inputs
        rebinds them, so an input change costs no new function (a master may change one
        at every communication point)."""
        v_o, i_sp, g = self.upsilon_o, self.i_sp, self.g_ratio
        if self.dynamics == SPHERICAL_3D:  # -- dynamics 5: tavmodel.spherical3d --
            f, set_inputs = spherical3d.flight_rhs_3d(
                self.sphere.mu_at, v_o, self.sphere.omega, self.frame.axis, self.j2, i_sp, g
            )
            set_inputs(self.eta, self.Lambda, self.sigma)
            return f, set_inputs
        if self.dynamics == SPHERICAL:  # -- dynamics 4: tavmodel.spherical --
            f, set_inputs4 = spherical.flight_rhs(
                self.sphere.mu_at, v_o, self.sphere.omega, i_sp, g
            )
            set_inputs4(self.eta, self.Lambda)
            return f, lambda eta, Lambda, sigma: set_inputs4(eta, Lambda)
        eta = Lam = dlnm = None
        inf3 = [math.inf] * 3
        inf5 = [math.inf] * 5
        # the equations bound here, not looked up in their module at each of the ~13 calls
        # per step (a tenth of a point-mass right-hand side's cost)
        exp = math.exp
        cap = eq.EXPONENT_CAP
        VI1, V6, V11 = eq.dv_dtau_VI1, eq.dv_dtau_V6, eq.theta_V11
        IV4, IV5, IV9, dDelta = (
            eq.dv_dtau_IV4,
            eq.dtheta_dtau_IV5,
            eq.dlnmu_dtau_IV9,
            eq.dDelta_dtau,
        )

        def set_inputs(eta_new, Lambda_new, sigma_new=0.0):
            nonlocal eta, Lam, dlnm
            eta, Lam = eta_new, Lambda_new
            dlnm = eq.dlnm_dtau_IV8(eta, i_sp, g)

        # the stages pass only the components each reads (Solver's reads): v for dynamics 1
        # and 2, (v, theta, ln mu) for 3; Delta and ln m are quadratures of them
        if self.dynamics == EQUILIBRIUM_SIMPLE:

            def f(y):
                v = y[0]
                return [VI1(v, eta, Lam, v_o), v, dlnm]
        elif self.dynamics == EQUILIBRIUM:

            def f(y):
                v = y[0]
                try:
                    theta = V11(v, eta, Lam, v_o, i_sp, g)
                except ZeroDivisionError:  # v = v_o exactly, only in a trial stage
                    return inf3
                return [V6(v, theta, eta, Lam, v_o), v, dlnm]
        else:

            def f(y):
                v, theta, lnmu = y[0], y[1], y[2]
                if lnmu > cap or v == 0.0:  # a trial stage far outside: reject the step
                    return inf5
                mu = exp(lnmu)
                try:
                    return [
                        IV4(v, theta, mu, eta),
                        IV5(v, theta, mu, Lam, v_o),
                        IV9(v, theta, eta, i_sp, g),
                        dDelta(v, theta),
                        dlnm,
                    ]
                except ValueError:  # sin/cos of an infinite theta in a trial stage: reject
                    return inf5

        set_inputs(self.eta, self.Lambda)
        return f, set_inputs

    def _events(self):
        v_o, v_rest = self.upsilon_o, self.upsilon_rest
        if self.dynamics == SPHERICAL_3D:  # -- dynamics 5: and the singular points --
            return spherical3d.flight_events_3d(v_o, v_rest, self.sphere.omega, self.frame.axis)
        if self.dynamics == SPHERICAL:  # -- dynamics 4: orbit at the circular speed at r --
            return spherical.flight_events(v_o, v_rest, self.sphere.omega)
        events = [
            Event("orbit", lambda y: y[0] - v_o, +1),
            Event("rest", lambda y: y[0] - v_rest, -1),
        ]
        if self.mu_ground is not None:
            mu_g = self.mu_ground
            if self.dynamics == POINT_MASS:
                # p/p_ground = mu m / (mu_ground m0): the ground moves up in mu as mass burns
                def ground(y):
                    return math.exp(min(y[2] + y[4], eq.EXPONENT_CAP)) / mu_g - 1.0
            else:
                # Lambda read when evaluated, so that an input change needs no new event (a
                # proxy: the solver holding this event must not keep its flight alive)
                flight = weakref.proxy(self)

                # in speed, not mu: V.7 is not monotone past v = 0, where a trial step may land;
                # the exponent capped because the solver may step beyond LN_MASS_RATIO_MIN, where
                # exp(-ln m) overflows (the ground speed is then 0 to the double's precision)
                def ground(y):
                    return (
                        eq.upsilon_V8(
                            mu_g * math.exp(min(-y[2], eq.EXPONENT_CAP)), flight.Lambda, v_o
                        )
                        - y[0]
                    )

            events.append(Event("ground", ground, +1))
        return events

    # -- running ----------------------------------------------------------------------------
    def set_inputs(self, eta: float, Lambda: float, sigma: Optional[float] = None) -> None:
        """Hold new inputs from now on.

        Restarts the solver only if they changed: a master that sets the same values every step
        costs nothing. A stop the new inputs put the flight at (less lift puts an equilibrium
        glide below its ground) happens here, at tau.

        Parameters
        ----------
        eta : float
            Thrust-to-weight ratio F/(m g), already checked (:func:`check_inputs`).
        Lambda : float
            Lift-to-drag ratio L/D, already checked.
        sigma : float, optional
            Bank angle [rad], finite (dynamics 5; elsewhere only 0); None keeps it.

        Raises
        ------
        ValueError
            sigma not finite, or not 0 at dynamics 1-4; the flight is then unchanged.
        """
        if sigma is None:
            sigma = self.sigma
        elif sigma != self.sigma:
            checks.finite("sigma", sigma)
            if self.dynamics != SPHERICAL_3D:
                raise _level5_only("sigma", sigma, self.dynamics, 0.0)
        if eta == self.eta and Lambda == self.Lambda and sigma == self.sigma:
            return
        self.eta, self.Lambda, self.sigma = eta, Lambda, sigma
        if self.reason is not None:
            self._set_outputs()
            return
        s = self.solver
        self._set_rhs_inputs(eta, Lambda, sigma)
        s.restart(self.tau, self.y)
        if s.event is not None:  # e.g. less lift puts an equilibrium glide below the ground
            self._stop(s.event, s.event_y)
        self._set_outputs()

    def advance(self, tau: float) -> Optional[str]:
        """Fly to tau, or to the first physical limit before it.

        Parameters
        ----------
        tau : float
            The time to fly to, t/t_H; a tau inside the last solver step costs only its dense
            output.

        Returns
        -------
        str or None
            The stop reason ('orbit', 'rest', 'ground'), None if the flight reached tau.

        Raises
        ------
        IntegrationError
            The solver cannot continue (its work budget), or the point reached (tau, or the stop
            before it) has ln(m/m0) below ln_mass_ratio_min; the state is then unchanged.
        """
        if self.reason is not None:
            return self.reason
        s = self.solver
        if tau <= s.t and s.event is None:  # inside the last solver step: dense output only
            y = s.solution_at(tau)
            if y[-1] < self.ln_mass_ratio_min:
                raise IntegrationError(self._burnt_out(y))
            self.y = y
            self.tau = tau
            self._set_outputs()
            return None
        # the solver replaces its attributes and never mutates them (integrator.Solver), so a
        # shallow copy takes it back; needed only where a point can be refused (planet mode)
        saved = None if self.mu_ground is None else vars(s).copy()
        y, event = s.advance(tau)
        if y[-1] < self.ln_mass_ratio_min:
            vars(s).update(saved)
            raise IntegrationError(self._burnt_out(y))
        if event is not None:
            self._stop(event, y)
        else:
            self.tau = tau
            self.y = y
        self._set_outputs()
        return self.reason

    def _burnt_out(self, y):
        return (
            f"the mass ratio m/m0 = exp({y[-1]!r}) there is below exp({LN_MASS_RATIO_MIN!r}) "
            f"~ 1e-304, the least a flight with a ground goes on with (the ground's mu-ratio "
            f"and the pressure leave the double range): the engine has burnt nearly all the "
            f"vehicle"
        )

    def _stop(self, event, y):
        y = list(y)
        # the event is located to a few ulps; put the state exactly on the limit it reached
        name = event.name
        if name == "orbit":
            y[0] = self.upsilon_o
            if self.dynamics == SPHERICAL:  # -- dynamics 4: the circular speed there --
                y[0] = spherical.upsilon_circular(
                    spherical.r_ratio(y[2], self.upsilon_o), self.upsilon_o, self.sphere.omega
                )
            elif self.dynamics == SPHERICAL_3D:
                k = self.frame.axis
                y[0] = spherical3d.upsilon_circular_3d(
                    y[3], y[4], y[5], y[2], self.upsilon_o, self.sphere.omega, *k
                )
        elif name == "rest":
            y[0] = self.upsilon_rest
        elif name == "ground" and self.dynamics == SPHERICAL:  # -- dynamics 4: h = 0 --
            y[2] = 0.0
        elif name == "ground" and self.dynamics == SPHERICAL_3D:
            y[3] = 0.0
        elif name == "vertical":
            y[1] = math.copysign(spherical3d.THETA_LIMIT, y[1])
        elif name == "off_track":
            y[5] = math.copysign(spherical3d.PHI_LIMIT, y[5])
        self.tau = self.solver.event_time
        self.y = y
        self.reason = event.name

    # -- outputs ----------------------------------------------------------------------------
    def _set_outputs(self):
        y = self.y
        v = y[0]
        Lam = self.Lambda
        if self.dynamics == POINT_MASS:
            theta = y[1]
            mu = math.exp(y[2]) if y[2] < eq.EXPONENT_CAP else MU_REPORTED_MAX
            self.Delta = y[3]
            lnm = y[4]
        elif self.dynamics == SPHERICAL:  # -- dynamics 4: mu from the sphere's atmosphere --
            theta, self.zeta, self.Delta, lnm = y[1], y[2], y[3], y[4]
            mu = min(self.sphere.mu_at(self.zeta, lnm), MU_REPORTED_MAX)
        elif self.dynamics == SPHERICAL_3D:  # -- dynamics 5: and the geographic position --
            theta, self.zeta, lnm = y[1], y[3], y[6]
            vo2 = self.upsilon_o * self.upsilon_o
            self.Delta, self.Delta_cross = vo2 * y[4], -vo2 * y[5]
            self._geographic = None  # computed when read: most steps nobody asks
            mu = min(self.sphere.mu_at(self.zeta, lnm), MU_REPORTED_MAX)
        else:
            v_o = self.upsilon_o
            mu = eq.mu_V7(v, Lam, v_o)
            if mu < 0.0:
                mu = 0.0
            if v < v_o:
                theta = eq.theta_V11(v, self.eta, Lam, v_o, self.i_sp, self.g_ratio)
                # a flight-path angle beyond the vertical is no angle at all
                if theta > HALF_PI:
                    theta = HALF_PI
                elif theta < -HALF_PI:
                    theta = -HALF_PI
            else:  # V.11 diverges at orbit speed, where the equilibrium assumption ends
                theta = HALF_PI if self.eta > 0.0 else -HALF_PI
            self.Delta = y[1]
            lnm = y[2]
        self.upsilon = v
        self.theta = theta
        self.mu = mu
        self.mass_ratio = math.exp(lnm) if lnm else 1.0
        self.load_factor = load_factor(mu, v, Lam)

    def _geography(self):
        if self.frame is None:
            return (None, None, None)
        if self._geographic is None:
            y = self.y
            self._geographic = self.frame.geographic(y[4], y[5], y[2])
        return self._geographic

    @property
    def latitude(self) -> Optional[float]:
        """The geographic latitude [rad] at tau (dynamics 5; None in the others)."""
        return self._geography()[0]

    @property
    def longitude(self) -> Optional[float]:
        """The longitude [rad], east positive, in (-pi, pi] (dynamics 5; None in the others)."""
        return self._geography()[1]

    @property
    def heading(self) -> Optional[float]:
        """The heading [rad] from north, clockwise, in [0, 2 pi) (dynamics 5; None in the
        others)."""
        return self._geography()[2]

    def theta_is_large(self) -> bool:
        """True once per flight, when the equilibrium theta (dynamics 1, 2) first leaves the
        small-angle range |theta| <= THETA_WARNING."""
        if self.dynamics < POINT_MASS and not self.theta_warned and abs(self.theta) > THETA_WARNING:
            self.theta_warned = True
            return True
        return False

    # -- state for rollback -----------------------------------------------------------------
    def get_state(self) -> Dict[str, Any]:
        """Everything a replay needs (inputs, time, state, stop, solver), as JSON-friendly
        values: :meth:`set_state` on a flight of the same arguments continues bit-identically."""
        return {
            "eta": self.eta,
            "Lambda": self.Lambda,
            "sigma": self.sigma,
            "tau": self.tau,
            "y": list(self.y),
            "reason": self.reason,
            "theta_warned": self.theta_warned,
            "solver": self.solver.get_state(),
        }

    def set_state(self, s: Dict[str, Any]) -> None:
        """Take a state of :meth:`get_state` (of a flight made with the same arguments)."""
        self.eta, self.Lambda, self.sigma = s["eta"], s["Lambda"], s["sigma"]
        self.tau, self.y = s["tau"], list(s["y"])
        self.reason, self.theta_warned = s["reason"], s["theta_warned"]
        self._set_rhs_inputs(self.eta, self.Lambda, self.sigma)
        self.solver.set_state(s["solver"])
        self._set_outputs()


__all__ = ["DYNAMICS", "LEVELS", "Flight", "IntegrationError", "check_inputs"]
