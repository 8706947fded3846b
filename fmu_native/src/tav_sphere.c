/*
 * tav_sphere.c - see tav_sphere.h: the twin of tavmodel/spherical.py's mu_at closures
 * (_isothermal_mu, _us1976_mu, _tabulated_mu) and of Sphere.speed_of_sound over
 * tavmodel/atmosphere.py (IsothermalAtmosphere, US1976; TabulatedAtmosphere's on mu's cells,
 * spherical._tabulated_sound).
 *
 * The numbers are tavmodel's, written by fmu_native/sphere_tables.py into tav_sphere_tables.h;
 * each expression here is the Python's, operation for operation in Python's order, so that the
 * doubles are the same (tests/native/test_native_sphere.py compares them bit for bit). What holds the
 * ballistic coefficient (ln k, US 1976's layer constants) is computed by tav_sphere_of_planet
 * as spherical.py computes it when it builds the closure; the tables hold the numbers without
 * it, so that Python's c0 + ln k (added once, when the closure is built) is here
 * (c0 + lnk) + t (...), the same double.
 *
 * Where Python raises instead of answering (only far outside the flight's zeta >= -1): US 1976
 * below zeta H = -r0, where the geopotential altitude has no meaning (ZeroDivisionError,
 * IndexError), answers INFINITY (a rejected stage); US 1976 at zeta = NaN (int(nan) raises)
 * answers INFINITY, at zeta = +inf (int(inf) raises) 0, the limit that the other kinds answer.
 * speed_of_sound answers NaN where Python's atmosphere refuses the altitude (a non-finite h).
 */
#include "tav_fp.h"

#include "tav_sphere.h"

#include <math.h>
#include <string.h>

#include "tav_checks.h"
#include "tav_constants.h"
#include "tav_equations.h"
#include "tav_sphere_tables.h"

enum { KIND_ISOTHERMAL = 1, KIND_US1976, KIND_TABULATED };

/* the layer constants that hold k must fit in TavSphere.q */
typedef char tav_sphere_layers_fit[TAV_US1976_N_LAYERS <= TAV_SPHERE_MAX_LAYERS ? 1 : -1];

static const long ATMOSPHERE_CHOICES[] = {0, 1}; /* tavmodel.parameters.atmosphere */

/* ---- mu_at ------------------------------------------------------------------------------- */

/* spherical._isothermal_mu with per = 1 */
static double isothermal_mu(const TavSphere* s, double zeta, double lnm)
{
    const double e = s->ln_mu_ground - zeta - lnm;
    return e <= TAV_LN_MU_MAX ? exp(e) : INFINITY;
}

/* spherical._us1976_mu's mu_at */
static double us1976_mu(const TavSphere* s, const TavSpherePlanet* P, double zeta, double lnm)
{
    double e;
    if (zeta <= P->c.zeta_86) {
        const double zm = zeta * P->c.H;
        const double r = TAV_US1976_R0 + zm;
        if (r == 0.0) {
            return INFINITY; /* Python: ZeroDivisionError */
        }
        const double Hg = TAV_US1976_R0 * zm / r;
        int b = 0;
        if (Hg >= 0.0) {
            const double km = Hg / 1000.0;
            if (!(km < TAV_US1976_N_KM)) {
                return INFINITY; /* zeta H < -r0; Python: IndexError */
            }
            b = TAV_US1976_KM[(int)km];
        }
        const TavUs1976Layer* L = &TAV_US1976_LAYERS[b];
        if (L->L_b == 0.0) { /* q = ln(P_b M0/R* k/T_b), a the slope */
            e = s->q[b] + L->a * (Hg - L->H_b) - lnm;
            return e <= TAV_LN_MU_MAX ? exp(e) : INFINITY;
        }
        if (-lnm > TAV_LN_MU_MAX) {
            return INFINITY;
        }
        const double t_m = L->T_b + L->L_b * (Hg - L->H_b);
        return s->q[b] * pow(t_m / L->T_b, L->a) / t_m * exp(-lnm);
    }
    const double x = (zeta - P->c.zeta0) * P->c.per_zeta; /* > 0: zeta0 is zeta_86 */
    if (x < P->n_cells) {
        const TavSphereInterval* c = &P->interval[P->cell[(int)x]];
        const double t = (zeta - c->zeta_i) * c->per;
        e = (c->c0 + s->lnk) + t * (c->c1 + t * (c->c2 + t * c->c3)) - lnm;
    } else { /* above 1000 km, and NaN (Python: int(nan) raises) */
        e = s->e_high + P->c.top_per * zeta - lnm;
    }
    return e <= TAV_LN_MU_MAX ? exp(e) : INFINITY;
}

/* spherical._tabulated_mu's mu_at */
static double tabulated_mu(const TavSphere* s, const TavSpherePlanet* P, double zeta,
                           double lnm)
{
    double e, ZT;
    if (zeta >= P->c.zeta0) {
        const double x = (zeta - P->c.zeta0) * P->c.per_zeta;
        if (x < P->n_cells) {
            const TavSphereInterval* c = &P->interval[P->cell[(int)x]];
            const double t = (zeta - c->zeta_i) * c->per;
            e = (c->c0 + s->lnk) + t * (c->c1 + t * (c->c2 + t * c->c3)) - lnm;
            if (e > TAV_LN_MU_MAX) {
                return INFINITY;
            }
            return exp(e) / ((c->Z0 + t * (c->Z1 + t * (c->Z2 + t * c->Z3)))
                             * (c->T0 + t * (c->T1 + t * (c->T2 + t * c->T3))));
        }
        e = s->e_high - zeta * P->c.top_per - lnm;
        ZT = P->c.top_ZT;
    } else {
        e = s->e_low - zeta * P->c.bottom_per - lnm;
        ZT = P->c.bottom_ZT;
    }
    return e <= TAV_LN_MU_MAX ? exp(e) / ZT : INFINITY;
}

double tav_sphere_mu(const TavSphere* s, double zeta, double lnm)
{
    switch (s->kind) {
    case KIND_US1976:
        return us1976_mu(s, &TAV_SPHERE_PLANETS[s->planet], zeta, lnm);
    case KIND_TABULATED:
        return tabulated_mu(s, &TAV_SPHERE_PLANETS[s->planet], zeta, lnm);
    default:
        return isothermal_mu(s, zeta, lnm);
    }
}

double tav_sphere_mu_ground(const TavSphere* s)
{
    return s->mu_ground;
}

/* ---- making one ---------------------------------------------------------------------------- */

/* Sphere.__init__: mu_ground = mu_at(0, 0), which must be positive; then *s = *t */
static int finish(TavSphere* s, TavSphere* t, char* err, size_t size)
{
    t->mu_ground = tav_sphere_mu(t, 0.0, 0.0);
    if (!tav_check_positive(err, size, "mu_ground", t->mu_ground, "")) {
        return 0;
    }
    memcpy(s, t, sizeof *s);
    return 1;
}

/* Sphere.isothermal's check and _isothermal_mu's ln mu_ground, into a zeroed t */
static int isothermal(TavSphere* t, double mu_ground, char* err, size_t size)
{
    if (!tav_check_positive(err, size, "mu_ground", mu_ground, "")) {
        return 0;
    }
    memset(t, 0, sizeof *t); /* padding too: the state's bytes are checksummed */
    t->kind = KIND_ISOTHERMAL;
    t->planet = -1;
    t->ln_mu_ground = log(mu_ground);
    return 1;
}

int tav_sphere_isothermal(TavSphere* s, double mu_ground, char* err, size_t size)
{
    TavSphere t;
    return isothermal(&t, mu_ground, err, size) && finish(s, &t, err, size);
}

int tav_sphere_of_planet(TavSphere* s, int planet_index, int atmosphere,
                         double ballistic_coefficient, double density_scale, char* err,
                         size_t size)
{
    long planets[TAV_SPHERE_N_PLANETS];
    for (int i = 0; i < TAV_SPHERE_N_PLANETS; i++) {
        planets[i] = i;
    }
    if (!tav_check_one_of(err, size, "planet_index", planet_index, planets,
                          TAV_SPHERE_N_PLANETS)
        || !tav_check_one_of(err, size, "atmosphere", atmosphere, ATMOSPHERE_CHOICES,
                             sizeof ATMOSPHERE_CHOICES / sizeof ATMOSPHERE_CHOICES[0])
        || !tav_check_interval(err, size, "density_scale", density_scale,
                               TAV_RANGE_density_scale)
        || !tav_check_positive(err, size, "ballistic_coefficient", ballistic_coefficient,
                               " kg/m2")) {
        return 0;
    }
    const TavSpherePlanet* P = &TAV_SPHERE_PLANETS[planet_index];
    TavSphere t;
    if (atmosphere == 0) { /* III.9 at the ground */
        if (!isothermal(&t, sc_mu_ratio(P->c.p0 * density_scale, P->c.g, ballistic_coefficient),
                        err, size)) {
            return 0;
        }
        t.planet = planet_index;
        return finish(s, &t, err, size);
    }
    /* spherical.mu_scale, checked as Sphere.standard checks it */
    const double k = sph_mu_scale(P->c.V_H, P->c.g, ballistic_coefficient) * density_scale;
    if (!tav_check_positive(err, size, "mu_scale", k, "")) {
        return 0;
    }
    memset(&t, 0, sizeof t);
    t.planet = planet_index;
    if (P->standard == TAV_SPHERE_STD_US1976) {
        t.kind = KIND_US1976;
        for (int b = 0; b < TAV_US1976_N_LAYERS; b++) {
            const TavUs1976Layer* L = &TAV_US1976_LAYERS[b];
            t.q[b] = L->L_b == 0.0 ? log(L->pm * k / L->T_b) : L->pm * k;
        }
        t.lnk = log(k);
        t.e_high = P->c.top_lnr + t.lnk - P->c.top_lnr_z;
    } else {
        t.kind = KIND_TABULATED;
        t.lnk = log(k / P->c.R_s); /* rho = p/(Z R_s T) */
        t.e_low = P->c.bottom_lnp + t.lnk + P->c.bottom_lnp_z;
        t.e_high = P->c.top_lnp + t.lnk + P->c.top_lnp_z;
    }
    return finish(s, &t, err, size);
}

/* ---- speed of sound ------------------------------------------------------------------------ */

/* bisect.bisect_right */
static int bisect_right(const double* a, int n, double x)
{
    int lo = 0, hi = n;
    while (lo < hi) {
        const int mid = (lo + hi) / 2;
        if (x < a[mid]) {
            hi = mid;
        } else {
            lo = mid + 1;
        }
    }
    return lo;
}

/* atmosphere._hermite's value */
static double hermite(const double* zs, int i, double z, const double* y, const double* dy)
{
    const double z0 = zs[i];
    const double h = zs[i + 1] - z0;
    const double t = (z - z0) / h;
    const double y0 = y[i], y1 = y[i + 1], m0 = dy[i] * h, m1 = dy[i + 1] * h;
    const double t2 = t * t;
    const double t3 = t2 * t;
    return (2.0 * t3 - 3.0 * t2 + 1.0) * y0 + (t3 - 2.0 * t2 + t) * m0
           + (-2.0 * t3 + 3.0 * t2) * y1 + (t3 - t2) * m1;
}

/* US1976.speed_of_sound at 0 <= z <= h_max */
static double us1976_sound(double z)
{
    if (z <= TAV_US1976_Z_86) { /* atmosphere._low_layer */
        const double H = TAV_US1976_R0 * z / (TAV_US1976_R0 + z);
        int b = bisect_right(TAV_US1976_H_BASE, TAV_US1976_N_LAYERS, H) - 1;
        if (b > TAV_US1976_N_LAYERS - 1) {
            b = TAV_US1976_N_LAYERS - 1;
        }
        const double t_m = TAV_US1976_T_BASE[b] + TAV_US1976_LAPSE[b] * (H - TAV_US1976_H_BASE[b]);
        return sqrt(TAV_US1976_GAMMA * TAV_US1976_R_STAR * t_m / TAV_US1976_M0);
    }
    int i = bisect_right(TAV_US1976_Z, TAV_US1976_N_NODES, z) - 1; /* atmosphere._segment */
    if (i > TAV_US1976_N_NODES - 2) {
        i = TAV_US1976_N_NODES - 2;
    }
    const double p = exp(hermite(TAV_US1976_Z, i, z, TAV_US1976_LNP, TAV_US1976_DLNP));
    const double rho = exp(hermite(TAV_US1976_Z, i, z, TAV_US1976_LNR, TAV_US1976_DLNR));
    return sqrt(TAV_US1976_GAMMA * p / rho);
}

/* spherical._tabulated_sound's sound_at: on mu's cells, constant beyond the table */
static double tabulated_sound(const TavSpherePlanet* P, double zeta)
{
    const int last = P->n_nodes - 1;
    if (zeta >= P->c.zeta0) {
        const double x = (zeta - P->c.zeta0) * P->c.per_zeta;
        if (x < P->n_cells) {
            const TavSphereInterval* c = &P->interval[P->cell[(int)x]];
            const double t = (zeta - c->zeta_i) * c->per;
            const double Z = c->Z0 + t * (c->Z1 + t * (c->Z2 + t * c->Z3));
            const double T = c->T0 + t * (c->T1 + t * (c->T2 + t * c->T3));
            return sqrt(P->c.gamma * Z * P->c.R_s * T);
        }
        return sqrt(P->c.gamma * P->Z[last] * P->c.R_s * P->T[last]);
    }
    return sqrt(P->c.gamma * P->Z[0] * P->c.R_s * P->T[0]);
}

double tav_sphere_speed_of_sound(const TavSphere* s, double zeta)
{
    if (s->planet < 0 || s->planet >= TAV_SPHERE_N_PLANETS) {
        return NAN; /* Sphere.isothermal(mu_ground) has no dimensional atmosphere */
    }
    const TavSpherePlanet* P = &TAV_SPHERE_PLANETS[s->planet];
    double h = zeta * P->c.H;
    switch (s->kind) {
    case KIND_US1976: /* max(h, h_min), min(h, h_max) as Python's max and min pick */
        if (TAV_US1976_H_MIN > h) {
            h = TAV_US1976_H_MIN;
        }
        if (TAV_US1976_H_MAX < h) {
            h = TAV_US1976_H_MAX;
        }
        return TAV_US1976_H_MIN <= h && h <= TAV_US1976_H_MAX ? us1976_sound(h) : NAN;
    case KIND_TABULATED: /* Python: a non-finite h is refused */
        return isfinite(h) ? tabulated_sound(P, zeta) : NAN;
    default: /* IsothermalAtmosphere.speed_of_sound */
        return isfinite(h) ? sqrt(P->c.iso_gamma * P->c.iso_R_s * P->c.iso_T) : NAN;
    }
}
