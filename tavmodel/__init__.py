"""tavmodel: flight dynamics of a trans-atmospheric vehicle in non-dimensional form.

Modules (physics as small pure functions, objects on top):

- ``scales``: V_H, t_H, upsilon, mu, tau, Delta, i_sp, upsilon_o, Mach, q, load factor,
  dimensional <-> non-dimensional conversions
- ``planets``: Earth, Mars, Venus, Titan presets (rotation rates, standard atmospheres) and
  user-defined planets
- ``atmosphere``: isothermal exponential atmosphere; US Standard Atmosphere 1976 (0-1000 km);
  tabulated standard atmospheres of Venus (VIRA), Mars and Titan (GRAM)
- ``equations``: right-hand sides and algebraic relations, named after the paper's equations
- ``closed_forms``: numpy-vectorised closed forms of equilibrium flight (VI, VII), V.6/V.11
  quadrature, Chapman/Vinh variables
- ``integrator``: pure-Python DOP853 with dense output and terminal events (the FMU's runtime)
- ``flight``: one flight, :class:`Flight`: dynamics choice, state, inputs, events; pure floats
- ``planet_flight``: :class:`PlanetFlight`, a dimensional flight over a planet in seconds (the
  FMU's planet mode)
- ``codes``, ``parameters``: the codes (dynamics, planets, stops) and the defaults and valid
  ranges of every input and parameter, each defined once
- ``checks``: argument checking (ValueError naming argument, value and valid range)

The runtime modules (scales, planets, atmosphere, equations, integrator, flight, planet_flight,
codes, parameters, checks) import only the standard library, so an FMU built on them runs in
non-Python hosts; closed_forms needs numpy (and scipy for the general quadrature).

``from tavmodel import Flight, PlanetFlight`` imports the flight modules when first asked, so
that ``import tavmodel`` alone stays light.
"""
__version__ = "0.1.0"

__all__ = ["Flight", "PlanetFlight", "__version__"]


def __getattr__(name):
    # PEP 562: the flight classes are imported when first asked for
    if name == "Flight":
        from .flight import Flight

        return Flight
    if name == "PlanetFlight":
        from .planet_flight import PlanetFlight

        return PlanetFlight
    raise AttributeError(f"module 'tavmodel' has no attribute {name!r}")
