/*
 * tav_logic.c - see tav_logic.h. The functions without a Model Exchange or FMU-state part are
 * the methods of fmu_src/tav_logic.py's TavLogic (and of the bindings' get/set refusals) with
 * the same names and messages.
 */
#include "tav_logic.h"

#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "tav_checks.h"
#include "tav_logic_parts.h"
#include "tav_equations.h"
#include "tav_levels.h"

#define V(name) (L->d.value[VR_##name])
#define R(buf, x) (tav_repr((buf), sizeof(buf), (x)), (buf))

void tav_log(TavLogic* L, TavStatus status, const char* category, const char* fmt, ...)
{
    char msg[2 * TAV_MESSAGE];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    if (L->log) {
        L->log(L->layer, status, category, msg);
    }
}

#define LOG_ERROR(...) tav_log(L, TAV_ERROR, "logStatusError", __VA_ARGS__)

static double py_max(double a, double b) { return b > a ? b : a; }

/* -- setup ------------------------------------------------------------------------------------------- */

void tav_logic_reset(TavLogic* L)
{
    TavData* d = &L->d;
    memset(d, 0, sizeof *d);
    for (int vr = 0; vr < TAV_N_VR; vr++) {
        const TavVariable* v = &TAV_VARIABLES[vr];
        d->value[vr] = (v->causality == TAV_PARAMETER || v->causality == TAV_INPUT) ? v->start
                                                                                   : 0.0;
    }
    d->value[VR_event_time] = -1.0;
    d->t_start = 0.0;
    d->t_scale = 1.0; /* t_H in planet mode: FMU time = t_scale * tau */
    L->preview_dirty = 1;
    L->rhs_valid = 0;
    L->repeat_logged = 0;
}

void tav_rhs_changed(TavLogic* L)
{
    L->rhs_valid = 0;
}

void tav_logic_init(TavLogic* L, int fmi, int model_exchange, TavLog log, void* layer)
{
    L->fmi = fmi;
    L->model_exchange = model_exchange;
    L->log = log;
    L->layer = layer;
    tav_logic_reset(L);
}

/* -- the flight from the parameters (TavLogic._new_flight) ------------------------------------------ */

/* PlanetFlight at dynamics 4 and 5: h_0, the sphere (Sphere.of_planet), the start in planet
 * mode's own terms (_check_sphere_start: the circular speed at h_0 with the rotation, at 5
 * along heading_0), then the Flight */
static int new_sphere_flight(TavLogic* L, TavFlight* fl, const TavPlanet* body, double v0,
                             TavFlightArgs* a, char* err, size_t size, int* value_error)
{
    TavData* d = &L->d;
    const double h_0 = V(h_0);
    const long rotation = (long)V(rotation);
    const int level5 = a->dynamics == TAV_DYNAMICS_SPHERICAL_3D;
    if (!tav_check_interval(err, size, "h_0", h_0, TAV_RANGE_h_0)) {
        return -1;
    }
    TavSphere sphere;
    if (!tav_sphere_of_planet(&sphere, (int)(body - TAV_PLANETS), (int)V(atmosphere),
                              d->ballistic_coefficient, V(density_scale), err, size)) {
        return -1;
    }
    const double omega = sph_omega_number(body->rotation_rate, body->t_H, TAV_ROTATIONS[rotation]);
    const double zeta_0 = h_0 / body->H;
    char a1[40], a2[40], a3[40], a4[40];
    if (!tav_check_finite(err, size, "omega", omega) /* Sphere() */
        || !tav_check_interval(err, size, "h_0", h_0, 0.0, TAV_ZETA_0_MAX_OVER_2VO2 * body->R, 0,
                               0, " m")) {
        return -1;
    }
    double v_c;
    if (level5) {
        TavTrack track;
        tav_track_init(&track, V(latitude_0), 0.0, V(heading_0));
        const double* k = track.axis;
        v_c = s3d_upsilon_circular_3d(zeta_0, 0.0, 0.0, TAV_HALF_PI, body->upsilon_o, omega, k[0],
                                      k[1], k[2]);
    } else {
        v_c = sph_upsilon_circular(sph_r_ratio(zeta_0, body->upsilon_o), body->upsilon_o, omega);
    }
    if (!(sc_upsilon(V(V_0), body->V_H) < v_c)) {
        if (level5) {
            snprintf(err, size, TAV_LEVEL5_ABOVE_CIRCULAR, R(a1, V(V_0)), v_c * body->V_H,
                     R(a2, h_0), R(a3, V(latitude_0)), R(a4, V(heading_0)), body->name);
        } else {
            snprintf(err, size, TAV_LEVEL4_ABOVE_CIRCULAR, R(a1, V(V_0)), v_c * body->V_H,
                     R(a2, h_0), TAV_ROTATION_WAYS[rotation], body->name);
        }
        return -1;
    }
    a->upsilon_0 = v0;
    a->upsilon_o = body->upsilon_o;
    a->i_sp = sc_i_sp(V(I_sp), body->t_H);
    a->g_ratio = body->g_ratio;
    a->upsilon_rest = sc_upsilon(V(V_rest), body->V_H);
    a->zeta_0 = zeta_0;
    a->sphere = &sphere;
    a->omega = omega;
    a->j2 = level5 && V(gravity) == 1.0 ? body->J2 : 0.0;
    return tav_flight_init(fl, a, err, size, value_error);
}

static int new_flight(TavLogic* L, TavFlight* fl, char* err, size_t size, int* value_error)
{
    TavData* d = &L->d;
    *value_error = 1;
    const long planet = (long)V(planet), dynamics = (long)V(dynamics);
    if (!tav_check_one_of(err, size, "planet", planet, TAV_PLANET_CHOICES,
                          sizeof TAV_PLANET_CHOICES / sizeof TAV_PLANET_CHOICES[0])
        || !tav_check_levels(err, size, planet, dynamics, (long)V(rotation),
                             (long)V(atmosphere))
        || !tav_check_level5(err, size, dynamics, V(latitude_0), V(longitude_0), V(heading_0),
                             (long)V(gravity), V(sigma))) {
        return -1;
    }
    TavFlightArgs a = {dynamics, 0, 0, 0, 0, V(eta), V(Lambda), V(theta_0), 0, V(rtol), 0, 0, 0,
                       0, NULL, 0, V(sigma), V(latitude_0), V(longitude_0), V(heading_0), 0.0};
    if (planet == 0) {
        char ds[40], dd[40];
        if (!tav_check_interval(err, size, "density_scale", V(density_scale),
                                TAV_RANGE_density_scale)) {
            return -1;
        }
        if (V(density_scale) != TAV_DEFAULT_density_scale) { /* mu is the atmosphere itself */
            snprintf(err, size, TAV_DENSITY_SCALE_NEEDS_PLANET, R(ds, V(density_scale)),
                     R(dd, TAV_DEFAULT_density_scale));
            return -1;
        }
        d->planet_mode = 0;
        d->t_scale = 1.0;
        V(V_H) = V(t_H) = V(H) = 0.0;
        if (!tav_check_interval(err, size, "gamma", V(gamma), TAV_RANGE_gamma)) {
            return -1;
        }
        d->mach_per_upsilon = sc_mach_from_upsilon(1.0, V(gamma));
        a.upsilon_0 = V(upsilon_0);
        a.upsilon_o = V(upsilon_o);
        a.i_sp = V(i_sp);
        a.g_ratio = V(g_ratio);
        a.mu_0 = V(mu_0);
        a.upsilon_rest = V(upsilon_rest);
        return tav_flight_init(fl, &a, err, size, value_error);
    }
    if (!tav_check_one_of(err, size, "planet", planet, TAV_PLANET_INDEX_CHOICES, TAV_N_PLANETS)) {
        return -1;
    }
    const TavPlanet* body = &TAV_PLANETS[planet - 1];
    const double beta = V(ballistic_coefficient);
    if (!tav_check_interval(err, size, "ballistic_coefficient", beta,
                            TAV_RANGE_ballistic_coefficient)
        || !tav_check_positive(err, size, "V_0", V(V_0), " m/s")
        || !tav_check_positive(err, size, "I_sp", V(I_sp), " s")
        || !tav_check_positive(err, size, "V_rest", V(V_rest), " m/s")
        || !tav_check_positive(err, size, "ballistic_coefficient", beta, " kg/m2")) { /* Scales */
        return -1;
    }
    d->planet_mode = 1;
    d->V_H = body->V_H;
    d->t_H = body->t_H;
    d->H = body->H;
    d->g = body->g;
    d->ballistic_coefficient = beta;
    d->atm_H = body->atm_H;
    d->atm_p0 = body->atm_p0 * V(density_scale); /* the scaled isothermal atmosphere */
    d->t_scale = body->t_H;
    V(V_H) = body->V_H;
    V(t_H) = body->t_H;
    V(H) = body->H;
    /* PlanetFlight checks it after the scales are known (the calculated parameters are set) */
    if (!tav_check_interval(err, size, "density_scale", V(density_scale),
                            TAV_RANGE_density_scale)) {
        return -1;
    }
    d->mach_per_upsilon = sc_mach_from_upsilon(1.0, body->gamma);
    const double v0 = sc_upsilon(V(V_0), body->V_H);
    if (dynamics >= TAV_DYNAMICS_SPHERICAL) {
        return new_sphere_flight(L, fl, body, v0, &a, err, size, value_error);
    }
    if (!(v0 < body->upsilon_o)) {
        char vv[40];
        snprintf(err, size, "V_0 = %s m/s is outside the valid range (0, %.6g) m/s: at or above "
                 "%s's orbital speed", R(vv, V(V_0)), body->upsilon_o * body->V_H, body->name);
        return -1;
    }
    /* Scales.to_nondimensional(V_0, h)["mu"] at the initial mass: m = m0, mass_ratio = 1 */
    const double mass_ratio = 1.0 / 1.0;
    double mu_0 = 1.0;
    if (dynamics == TAV_DYNAMICS_POINT_MASS) {
        if (!tav_check_interval(err, size, "h_0", V(h_0), TAV_RANGE_h_0)
            || !atm_pressure_checks(err, size, d->atm_p0, body->atm_H, V(h_0))) {
            return -1;
        }
        mu_0 = sc_mu_ratio(atm_pressure(d->atm_p0, body->atm_H, V(h_0)), body->g,
                           beta * mass_ratio);
    }
    const double mu_ground = sc_mu_ratio(atm_pressure(d->atm_p0, body->atm_H, 0.0), body->g,
                                         beta * mass_ratio);
    a.upsilon_0 = v0;
    a.upsilon_o = body->upsilon_o;
    a.i_sp = sc_i_sp(V(I_sp), body->t_H);
    a.g_ratio = body->g_ratio;
    a.mu_0 = mu_0;
    a.upsilon_rest = sc_upsilon(V(V_rest), body->V_H);
    a.has_ground = 1;
    a.mu_ground = mu_ground;
    return tav_flight_init(fl, &a, err, size, value_error);
}

/* TavLogic._copy_outputs: 0, or -1 with the ValueError of Scales.to_dimensional */
int tav_copy_outputs(TavLogic* L, char* err, size_t size)
{
    TavData* d = &L->d;
    const TavFlight* f = &d->flight;
    V(upsilon) = f->upsilon;
    V(theta) = f->theta;
    V(mu) = f->mu;
    V(Delta) = f->Delta;
    V(mass_ratio) = f->mass_ratio;
    V(load_factor) = f->load_factor;
    V(tau) = f->tau;
    V(Mach) = f->upsilon * d->mach_per_upsilon;
    V(event) = f->reason;
    if (d->planet_mode && f->dynamics >= TAV_DYNAMICS_SPHERICAL) {
        /* PlanetFlight's dynamics 4 and 5: V planet-relative, h geometric, D along the surface,
         * q = rho V^2/2 (mu's isothermal-equivalent pressure is rho V_H^2/2), Mach of the
         * atmosphere in use; at 5 the geographic position and the crossrange */
        if (f->dynamics == TAV_DYNAMICS_SPHERICAL_3D) {
            V(crossrange) = 2.0 * d->H * f->Delta_cross;
            d->geographic_pending = 1; /* latitude, longitude, heading: when read */
        }
#define DIM(key) scales_to_dimensional_##key(d->V_H, d->t_H, d->H, 1.0, d->g, \
    d->ballistic_coefficient, d->atm_H, d->atm_p0, f->upsilon, f->mu, f->tau, f->Delta, \
    f->mass_ratio)
        V(V) = DIM(V);
        V(h) = py_max(f->zeta * d->H, 0.0);
        V(D) = DIM(D);
#undef DIM
        V(q) = sc_dynamic_pressure(scales_pressure(d->g, d->ballistic_coefficient, f->mu,
                                                   f->mass_ratio), f->upsilon);
        V(Mach) = V(V) / tav_sphere_speed_of_sound(&f->sphere, f->zeta);
    } else if (d->planet_mode) {
        double mu = f->mu;
        const double p = scales_pressure(d->g, d->ballistic_coefficient, mu, f->mass_ratio);
        if (!(p >= TAV_P_FLOOR)) { /* only where h = H ln(p0/p) has no finite value */
            mu = TAV_P_FLOOR / scales_pressure(d->g, d->ballistic_coefficient, 1.0, f->mass_ratio);
        }
        if (!scales_to_dimensional_checks(err, size, d->V_H, d->t_H, d->H, 1.0, d->g,
                                          d->ballistic_coefficient, d->atm_H, d->atm_p0,
                                          f->upsilon, mu, f->tau, f->Delta, f->mass_ratio)) {
            return -1;
        }
#define DIM(key) scales_to_dimensional_##key(d->V_H, d->t_H, d->H, 1.0, d->g, \
    d->ballistic_coefficient, d->atm_H, d->atm_p0, f->upsilon, mu, f->tau, f->Delta, f->mass_ratio)
        V(V) = DIM(V);
        V(h) = py_max(DIM(h), 0.0);
        V(D) = DIM(D);
#undef DIM
        /* q = p upsilon^2 [III.5] with the state's own p: exactly 0 at orbit */
        V(q) = sc_dynamic_pressure(p, f->upsilon);
    }
    return 0;
}

/* the flight's latitude, longitude and heading into the values, where copy_outputs left them
 * to be computed when read */
void tav_fill_geographic(TavLogic* L)
{
    TavData* d = &L->d;
    if (d->geographic_pending) {
        tav_flight_geographic(&d->flight);
        V(latitude) = d->flight.latitude;
        V(longitude) = d->flight.longitude;
        V(heading) = d->flight.heading;
        d->geographic_pending = 0;
    }
}

void tav_log_stop_or_warning(TavLogic* L)
{
    TavData* d = &L->d;
    TavFlight* f = &d->flight;
    char a[40], b[40], c[40], e[40];
    if (f->reason != 0) {
        /* Model Exchange: the importer's event time itself */
        V(event_time) = L->model_exchange ? d->time : d->t_start + f->tau * d->t_scale;
        tav_log(L, TAV_OK, "logEvents", "%s: the flight stopped at t = %s (tau = %s), upsilon = %s, "
                "mu = %s; the outputs hold this point; the FMU asks to terminate",
                TAV_EVENT_NAMES[f->reason], R(a, V(event_time)), R(b, f->tau), R(c, f->upsilon),
                R(e, f->mu));
    } else if (f->theta_warned) {
        tav_log(L, TAV_WARNING, "logStatusWarning", "theta = %s rad at tau = %s: beyond %s rad the "
                "small-angle equilibrium model is doubtful", R(a, f->theta), R(b, f->tau),
                TAV_THETA_WARNING_TEXT);
    }
}

/* -- initialisation ---------------------------------------------------------------------------------- */

static void preview_outputs(TavLogic* L)
{
    /* outputs and calculated parameters in initialisation mode, from the parameters set so far:
     * masters (libcosim) read them there; a parameter out of range leaves them as they were */
    char err[TAV_MESSAGE];
    int value_error;
    TavData* d = &L->d;
    const int had = d->has_flight;
    const TavFlight saved = d->flight;
    L->has_preview = 0;
    if (new_flight(L, &d->flight, err, sizeof err, &value_error) == 0) {
        tav_copy_outputs(L, err, sizeof err);
        tav_fill_geographic(L); /* of the preview's flight, before the flight is put back */
        L->preview = d->flight;
        L->has_preview = 1;
    }
    d->flight = saved;
    d->has_flight = had;
    L->preview_dirty = 0;
}

TavStatus tav_start_time(TavLogic* L, double start_time)
{
    if (isfinite(start_time)) {
        L->d.t_start = start_time;
        return TAV_OK;
    }
    char a[40], b[40];
    LOG_ERROR("start time = %s is not a finite number; the valid range is (-inf, inf); keeping "
              "t_start = %s", R(a, start_time), R(b, L->d.t_start));
    return TAV_ERROR;
}

TavStatus tav_initialize(TavLogic* L)
{
    TavData* d = &L->d;
    char err[TAV_MESSAGE / 2];
    int value_error;
    d->initialized = 1;
    L->rhs_valid = 0;
    d->started = 0;
    d->terminated = 0;
    d->time = d->t_start;
    if (new_flight(L, &d->flight, err, sizeof err, &value_error) != 0
        || (value_error = 1, tav_copy_outputs(L, err, sizeof err) != 0)) {
        d->has_flight = 0;
        d->has_failure = 1;
        snprintf(d->failure, sizeof d->failure, "initialisation failed: %s%s",
                 value_error ? "" : "IntegrationError: ", err);
        LOG_ERROR("%s", d->failure);
        return TAV_ERROR;
    }
    d->has_flight = 1;
    d->has_failure = 0;
    d->failure[0] = '\0';
    tav_y_to_x(&d->flight, d->flight.y, d->x);
    tav_log_stop_or_warning(L);
    d->stop_unreported = d->flight.reason != 0;
    return TAV_OK;
}

/* -- inputs (TavLogic.set_input) ---------------------------------------------------------------------- */

static TavStatus set_input(TavLogic* L, unsigned vr, double value)
{
    TavData* d = &L->d;
    /* the input held, to the bit: nothing to check, restart or roll back. A master that sets
     * every input before every step (fmpy's loop, the compiled one of tav) would otherwise pay
     * for a copy of the flight per input per step, about half the cost of a glide's step */
    if (d->has_flight && !L->model_exchange && memcmp(&value, &d->value[vr], sizeof value) == 0) {
        return TAV_OK;
    }
    const char* name = TAV_VARIABLES[vr].name;
    const double eta = vr == VR_eta ? value : V(eta);
    const double Lam = vr == VR_Lambda ? value : V(Lambda);
    const double sigma = vr == VR_sigma ? value : V(sigma);
    char err[TAV_MESSAGE], old[40];
    if (vr == VR_sigma) { /* TavLogic._check_input */
        char v[40];
        if (!tav_check_interval(err, sizeof err, "sigma", value, TAV_RANGE_sigma)) {
            LOG_ERROR("input refused, keeping %s = %s: %s", name, R(old, d->value[vr]), err);
            return TAV_ERROR;
        }
        if (d->has_flight && value != 0.0 && V(dynamics) != TAV_DYNAMICS_SPHERICAL_3D) {
            LOG_ERROR("input refused, keeping %s = %s: " TAV_LEVEL5_ONLY, name,
                      R(old, d->value[vr]), "sigma", R(v, value), (long)V(dynamics),
                      (long)V(dynamics), "0.0");
            return TAV_ERROR;
        }
    } else if (!tav_check_inputs(eta, Lam, err, sizeof err)) {
        LOG_ERROR("input refused, keeping %s = %s: %s", name, R(old, d->value[vr]), err);
        return TAV_ERROR;
    }
    if (d->has_flight) {
        if (L->model_exchange && d->flight.reason == 0) {
            /* the importer's solver integrates */
            tav_flight_hold_inputs(&d->flight, eta, Lam, sigma);
        } else {
            const TavFlight before = d->flight;
            tav_flight_set_inputs(&d->flight, eta, Lam, sigma);
            if (tav_copy_outputs(L, err, sizeof err) != 0) {
                d->flight = before;
                tav_copy_outputs(L, err, sizeof err);
                LOG_ERROR("input refused, keeping %s = %s: ValueError: %s", name,
                          R(old, d->value[vr]), err);
                return TAV_ERROR;
            }
            if (d->flight.reason != 0 && before.reason == 0) {
                tav_log_stop_or_warning(L); /* e.g. less lift put an equilibrium glide below ground */
                d->stop_unreported = 1;
            }
        }
    }
    d->value[vr] = value;
    return TAV_OK;
}

/* -- values by value reference ------------------------------------------------------------------------ */

static const char* causality_name(TavCausality c)
{
    switch (c) {
    case TAV_INPUT: return "input";
    case TAV_OUTPUT: return "output";
    case TAV_PARAMETER: return "parameter";
    case TAV_CALCULATED: return "calculatedParameter";
    case TAV_LOCAL: return "local";
    case TAV_INDEPENDENT: return "independent";
    default: return "none";
    }
}

static int settable(const TavLogic* L, const TavVariable* v)
{
    return v->causality == TAV_INPUT || (v->causality == TAV_PARAMETER && !L->d.initialized);
}

/* why a get (set) of vr as type is refused, or NULL */
static const char* refusal(const TavLogic* L, unsigned vr, TavType type, const char* kind,
                           int set, char* why, size_t size)
{
    if (vr >= TAV_N_VR || TAV_VARIABLES[vr].name == NULL) {
        snprintf(why, size, "no variable with value reference %u", vr);
        return why;
    }
    const TavVariable* v = &TAV_VARIABLES[vr];
    if (v->type != type) {
        snprintf(why, size, "value reference %u (%s) is not %s %s", vr, v->name,
                 strchr("AEIOU", kind[0]) ? "an" : "a", kind);
        return why;
    }
    if (!set || settable(L, v)) {
        return NULL;
    }
    if (L->fmi == 3) { /* the wording of fmu_src/tav_slave_fmi3.py */
        if (v->causality == TAV_PARAMETER) {
            snprintf(why, size, "%s is a fixed parameter: settable only before "
                     "fmi3ExitInitializationMode", v->name);
        } else {
            snprintf(why, size, "%s is not settable (causality %s)", v->name,
                     causality_name(v->causality));
        }
    } else if (v->causality == TAV_PARAMETER) {
        snprintf(why, size, "%s cannot be set after initialisation (a fixed parameter: set it "
                 "before fmi2ExitInitializationMode)", v->name);
    } else {
        snprintf(why, size, "%s cannot be set: it is %s %s", v->name,
                 v->causality == TAV_OUTPUT || v->causality == TAV_INPUT
                     || v->causality == TAV_INDEPENDENT ? "an" : "a",
                 causality_name(v->causality));
    }
    return why;
}

static double tav_current_time(const TavLogic* L)
{
    const TavData* d = &L->d;
    if (L->model_exchange) {
        return d->time;
    }
    return d->t_start + (d->has_flight ? d->flight.tau : 0.0) * d->t_scale;
}

double tav_time(const TavLogic* L)
{
    return tav_current_time(L);
}

/* the Model Exchange variables (and, in Co-Simulation, the same values of the flight) */
double tav_extension_value(TavLogic* L, unsigned vr)
{
    TavData* d = &L->d;
    TavFlight* f = &d->flight;
    if (!d->has_flight && !d->initialized && L->has_preview) {
        f = &L->preview; /* initialisation mode: the start point */
    } else if (!d->has_flight) {
        return 0.0;
    }
    double x[TAV_N_STATES];
    double y[TAV_NMAX];
    if (L->model_exchange && d->has_flight) {
        memcpy(x, d->x, sizeof x);
    } else {
        tav_y_to_x(f, f->y, x);
    }
    if (vr >= TAV_VR_FIRST_STATE && vr < TAV_VR_FIRST_STATE + TAV_N_STATES) {
        return x[vr - TAV_VR_FIRST_STATE];
    }
    tav_x_to_y(f, x, y);
    if (vr >= TAV_VR_FIRST_DERIVATIVE && vr < TAV_VR_FIRST_DERIVATIVE + TAV_N_STATES) {
        if (f->reason != 0) {
            return 0.0;
        }
        const int cached = L->model_exchange && d->has_flight;
        if (!cached || !L->rhs_valid) {
            double dy[TAV_NMAX], dx[TAV_N_STATES];
            tav_flight_rhs(f, y, dy);
            tav_y_to_x(f, dy, dx);
            for (int i = 0; i < TAV_N_STATES; i++) {
                L->rhs[i] = dx[i] / d->t_scale;
            }
            L->rhs_valid = cached;
        }
        return L->rhs[vr - TAV_VR_FIRST_DERIVATIVE];
    }
    const int e = (int)(vr - TAV_VR_FIRST_INDICATOR);
    if (e >= tav_flight_n_events(f)) {
        return -1.0; /* no ground: never crosses */
    }
    return tav_flight_event(f, e, y);
}

TavStatus tav_get(TavLogic* L, const char* call, const char* kind, TavType type,
                  const unsigned* vr, size_t n, double* out)
{
    char why[TAV_MESSAGE];
    for (size_t i = 0; i < n; i++) {
        if (refusal(L, vr[i], type, kind, 0, why, sizeof why)) {
            for (size_t k = 0; k < n; k++) {
                out[k] = 0.0;
            }
            LOG_ERROR("%s refused: %s", call, why);
            return TAV_ERROR;
        }
    }
    if (L->model_exchange) {
        tav_me_outputs(L);
    }
    if (L->d.geographic_pending) {
        for (size_t i = 0; i < n; i++) {
            if (vr[i] == VR_latitude || vr[i] == VR_longitude || vr[i] == VR_heading) {
                tav_fill_geographic(L);
                break;
            }
        }
    }
    for (size_t i = 0; i < n; i++) {
        const unsigned r = vr[i];
        if (TAV_VARIABLES[r].causality == TAV_LOCAL) {
            out[i] = tav_extension_value(L, r);
        } else if (TAV_VARIABLES[r].causality == TAV_INDEPENDENT) {
            out[i] = tav_current_time(L);
        } else {
            out[i] = L->d.value[r];
        }
    }
    return TAV_OK;
}

TavStatus tav_set(TavLogic* L, const char* call, const char* kind, TavType type,
                  const unsigned* vr, size_t n, const double* values)
{
    char why[TAV_MESSAGE];
    for (size_t i = 0; i < n; i++) {
        if (refusal(L, vr[i], type, kind, 1, why, sizeof why)) {
            LOG_ERROR("%s refused, nothing was set: %s", call, why);
            return TAV_ERROR;
        }
    }
    TavStatus status = TAV_OK;
    L->rhs_valid = 0;
    for (size_t i = 0; i < n; i++) {
        if (TAV_VARIABLES[vr[i]].causality == TAV_INPUT) {
            if (set_input(L, vr[i], values[i]) != TAV_OK) {
                status = TAV_ERROR;
            }
        } else {
            L->d.value[vr[i]] = values[i];
        }
    }
    L->preview_dirty = 1;
    return status;
}

void tav_preview(TavLogic* L)
{
    if (L->preview_dirty) {
        preview_outputs(L);
    }
}

/* -- Co-Simulation ------------------------------------------------------------------------------------- */

int tav_stopped(const TavLogic* L)
{
    return L->d.has_flight && L->d.flight.reason != 0;
}

double tav_event_time(const TavLogic* L)
{
    return L->d.value[VR_event_time];
}

static void rebase(TavLogic* L, double start_time)
{
    /* FMI 3.0: the first step starts at the master's current time (tav_slave_fmi3._rebase) */
    TavData* d = &L->d;
    if (!isfinite(start_time) || start_time == d->t_start) {
        return;
    }
    if (d->has_flight && d->flight.reason != 0) {
        V(event_time) += start_time - d->t_start; /* stopped during initialisation */
    }
    d->t_start = start_time;
}

TavStatus tav_step(TavLogic* L, double t, double h)
{
    TavData* d = &L->d;
    char a[40], b[40];
    if (L->fmi == 3 && !d->started && isfinite(t)) {
        d->started = 1;
        rebase(L, t);
    }
    if (!d->has_flight) {
        LOG_ERROR("%s", d->has_failure ? d->failure : "doStep before initialisation");
        return TAV_ERROR;
    }
    TavFlight* f = &d->flight;
    if (f->reason != 0) {
        if (d->stop_unreported) { /* the stop was logged where it happened */
            d->stop_unreported = 0;
            d->terminated = 1;
            return TAV_DISCARD;
        }
        /* a clean stop stays clean: Discard (the master asked to terminate already), the
         * state and outputs held, logged once (tav_logic.py's step) */
        if (!L->repeat_logged) {
            L->repeat_logged = 1;
            tav_log(L, TAV_OK, "logEvents", TAV_STOPPED_ALREADY, TAV_EVENT_NAMES[f->reason]);
        }
        d->terminated = 1;
        return TAV_DISCARD;
    }
    if (!(h > 0.0 && h < INFINITY)) { /* also refuses NaN */
        LOG_ERROR("communication step size = %s is outside the valid range (0, inf)", R(a, h));
        return TAV_ERROR;
    }
#ifdef TAV_FLOOR
    /* the do-nothing FMU of benchmarks/native_step_cost.py: this FMI layer, no physics */
    (void)b;
    return TAV_OK;
#else
    const double tau = (t + h - d->t_start) / d->t_scale;
    if (!(-INFINITY < tau && tau < INFINITY)) { /* a NaN or infinite current time, an overflow */
        char e[40];
        LOG_ERROR("communication point t + h = %s is not a finite number; the valid range is "
                  "(-inf, inf) (t = %s, h = %s); state kept", R(e, t + h), R(a, t), R(b, h));
        return TAV_ERROR;
    }
    char err[TAV_MESSAGE];
    /* no copy of the flight for a rollback: advance refuses, the state unchanged, every point
     * the outputs in seconds could refuse (they need mu > 0 and m/m0 > 0: the solver's points
     * are finite, mu is floored at P_FLOOR, and m/m0 >= e^-700 where there is a ground) */
    if (tav_flight_advance(f, tau, err, sizeof err) != 0) {
        LOG_ERROR("integration failed, state kept at t = %s: %s", R(a, t), err);
        return TAV_ERROR;
    }
    char why[TAV_MESSAGE / 2];
    if (tav_copy_outputs(L, why, sizeof why) != 0) { /* cannot happen (above): never go on from it */
        d->has_flight = 0;
        d->has_failure = 1;
        snprintf(d->failure, sizeof d->failure, "doStep at t = %s failed: ValueError: %s",
                 R(a, t), why);
        LOG_ERROR("%s", d->failure);
        return TAV_ERROR;
    }
    if (f->reason != 0 || (!f->theta_warned && tav_flight_theta_is_large(f))) {
        tav_log_stop_or_warning(L);
    }
    if (f->reason != 0) {
        d->terminated = 1;
        return TAV_DISCARD;
    }
    return TAV_OK;
#endif
}

