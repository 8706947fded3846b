"""Toward dynamics 5: the point mass over a rotating spherical planet in three dimensions, with
bank-angle control and the planet's J2 (issue 22). The rates only, as pure functions; the
flight, the FMU variables and the C twin come next.

The scales are level 4's (tavmodel.spherical): v = V/V_H planet-relative, tau = t/t_H, zeta =
h/H, r/R = 1 + zeta/(2 v_o^2), mu the mu-ratio (drag mu v^2 surface weights), omega = Omega t_H
(here unsigned: the heading sets the direction). The new states are the heading psi (azimuth of
the planet-relative velocity, clockwise from north: pi/2 due east), the longitude lambda (east
positive) and the geocentric latitude phi. With the local frame (up, east, north), the velocity
direction (sin theta, cos theta sin psi, cos theta cos psi), the lift turned by the bank angle
sigma about the velocity (sigma > 0: lift to the right, a vehicle flying north turns east), the
rates are Vinh's (Vinh, Busemann & Culp, Hypersonic and Planetary Entry Flight Mechanics, 1980,
ch. 2, with psi measured from north instead of from east), in surface-gravity units:

    dv/dtau         = eta - mu v^2 - G_r sin(theta) + G_N cos(theta) cos(psi)
                      + T cos(phi) (sin(theta) cos(phi) - cos(theta) sin(phi) cos(psi))
    v dtheta/dtau   = Lambda mu v^2 cos(sigma) - G_r cos(theta) - G_N sin(theta) cos(psi)
                      + v^2 cos(theta)/(v_o^2 r/R) + 2 omega v cos(phi) sin(psi)
                      + T cos(phi) (cos(theta) cos(phi) + sin(theta) sin(phi) cos(psi))
    v dpsi/dtau     = (Lambda mu v^2 sin(sigma) - G_N sin(psi))/cos(theta)
                      + v^2 cos(theta) sin(psi) tan(phi)/(v_o^2 r/R)
                      - 2 omega v (tan(theta) cos(phi) cos(psi) - sin(phi))
                      + T sin(phi) cos(phi) sin(psi)/cos(theta)
    dzeta/dtau      = 2 v sin(theta)
    dlambda/dtau    = v cos(theta) sin(psi)/(v_o^2 r/R cos(phi))
    dphi/dtau       = v cos(theta) cos(psi)/(v_o^2 r/R)
    dln(m)/dtau     = the mass flow (IV.8)

with the transport T = omega^2 v_o^2 r/R and the gravity of the J2 potential,
G_r = (R/r)^2 (1 - 3/2 J2 (R/r)^2 (3 sin^2(phi) - 1)) inward and G_N = -3 J2 (R/r)^4 sin(phi)
cos(phi) northward. Along the equator due east (phi = 0, psi = pi/2, sigma = 0, J2 = 0) these
are level 4's point_mass_rates, with dlambda/dtau = dDelta/dtau / v_o^2;
tests/test_spherical3d.py holds them to an integration in inertial Cartesian coordinates.
The poles (cos(phi) = 0) and theta = +-pi/2 are the formulation's singular points.

Standard library only: these are to run on the FMU's hot path.
"""

from math import cos, sin, tan
from typing import List, Tuple

#: The planets' J2 (unnormalised second zonal harmonic), at each gravity model's reference
#: radius, taken here at the preset's R: Earth, EGM2008 (Pavlis et al. 2012, JGR 117, B04406);
#: Mars, MRO120D (Konopliv et al. 2016, Icarus 274, 253); Venus, Konopliv, Banerdt & Sjogren
#: 1999 (Icarus 139, 3); Titan, Iess et al. 2010 (Science 327, 1367).
J2 = {"Earth": 1.08262668e-3, "Mars": 1.9566e-3, "Venus": 4.458e-6, "Titan": 3.1808e-5}


def gravity_j2(r_R: float, phi: float, j2: float) -> Tuple[float, float]:
    """(G_r, G_N) [-]: the J2 gravity over the surface gravity g0 = GM/R^2, inward and
    northward, at r/R and the geocentric latitude phi [rad]; j2 = 0 gives ((R/r)^2, 0)."""
    q = 1.0 / (r_R * r_R)
    s = sin(phi)
    return (
        q * (1.0 - 1.5 * j2 * q * (3.0 * s * s - 1.0)),
        -3.0 * j2 * q * q * s * cos(phi),
    )


def point_mass_rates_3d(
    v: float,
    theta: float,
    psi: float,
    zeta: float,
    phi: float,
    mu: float,
    eta: float,
    Lambda: float,
    sigma: float,
    upsilon_o: float,
    omega: float,
    j2: float,
    dlnm: float,
) -> List[float]:
    """The rates [dv, dtheta, dpsi, dzeta, dlambda, dphi, dln m]/dtau of the module's equations
    at v [-], theta [rad], psi [rad, from north, clockwise], zeta = h/H [-], the latitude phi
    [rad], mu the mu-ratio there [-], eta = F/(m g) and Lambda = L/D [-], the bank angle sigma
    [rad], upsilon_o [-], omega = Omega t_H [-] (>= 0), J2 [-] and the mass flow dlnm [-]."""
    vo2 = upsilon_o * upsilon_o
    r_R = 1.0 + zeta / (2.0 * vo2)
    g_r, g_n = gravity_j2(r_R, phi, j2)
    transport = omega * omega * vo2 * r_R
    st, ct = sin(theta), cos(theta)
    sp, cp = sin(psi), cos(psi)
    sf, cf = sin(phi), cos(phi)
    drag = mu * v * v
    lift = Lambda * drag
    centrifugal = v * v / (vo2 * r_R)
    ground = v * ct / (vo2 * r_R)
    return [
        eta - drag - g_r * st + g_n * ct * cp + transport * cf * (st * cf - ct * sf * cp),
        (
            lift * cos(sigma)
            - g_r * ct
            - g_n * st * cp
            + centrifugal * ct
            + 2.0 * omega * v * cf * sp
            + transport * cf * (ct * cf + st * sf * cp)
        )
        / v,
        (
            (lift * sin(sigma) - g_n * sp) / ct
            + centrifugal * ct * sp * tan(phi)
            - 2.0 * omega * v * (tan(theta) * cf * cp - sf)
            + transport * sf * cf * sp / ct
        )
        / v,
        2.0 * v * st,
        ground * sp / cf,
        ground * cp,
        dlnm,
    ]


__all__ = ["J2", "gravity_j2", "point_mass_rates_3d"]
