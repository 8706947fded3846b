/*
 * tav_me.c - Model Exchange (see tav_logic.h): the state layout x of the modelDescription, the
 * flight at the importer's time and state, its derivatives, indicators and events. The
 * importer integrates; the flight's equations are tav_flight.c's, the checks and outputs
 * tav_logic.c's (tav_logic_parts.h).
 */
#include "tav_logic.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "tav_checks.h"
#include "tav_logic_parts.h"

#define V(name) (L->d.value[VR_##name])
#define R(buf, x) (tav_repr((buf), sizeof(buf), (x)), (buf))
#define LOG_ERROR(...) tav_log(L, TAV_ERROR, "logStatusError", __VA_ARGS__)

/* -- the state layout of Model Exchange: x = [v, theta, ln mu, Delta, ln m, psi, phi] (dynamics 4:
 * zeta in the place of ln mu, the flight's own state; dynamics 5: x = [v, theta, zeta, lam,
 * ln m, psi, phi] of y = [v, theta, psi, zeta, lam, phi, ln m]; psi and phi 0 below it) ------- */

void tav_x_to_y(const TavFlight* f, const double* x, double* y)
{
    if (f->n == 7) {
        y[0] = x[0];
        y[1] = x[1];
        y[2] = x[5];
        y[3] = x[2];
        y[4] = x[3];
        y[5] = x[6];
        y[6] = x[4];
    } else if (f->n == 5) {
        memcpy(y, x, 5 * sizeof(double));
    } else {
        y[0] = x[0];
        y[1] = x[3];
        y[2] = x[4];
    }
}

void tav_y_to_x(const TavFlight* f, const double* y, double* x)
{
    if (f->n == 7) {
        x[0] = y[0];
        x[1] = y[1];
        x[2] = y[3];
        x[3] = y[4];
        x[4] = y[6];
        x[5] = y[2];
        x[6] = y[5];
        return;
    }
    if (f->n == 5) {
        memcpy(x, y, 5 * sizeof(double));
    } else {
        x[0] = y[0];
        x[1] = 0.0;
        x[2] = 0.0;
        x[3] = y[1];
        x[4] = y[2];
    }
    x[5] = 0.0;
    x[6] = 0.0;
}

/* -- Model Exchange: the flight at the importer's state and time ------------------------------------- */

void tav_me_outputs(TavLogic* L)
{
    TavData* d = &L->d;
    TavFlight* f = &d->flight;
    if (!d->has_flight || !L->model_exchange || f->reason != 0) {
        return;
    }
    f->tau = (d->time - d->t_start) / d->t_scale;
    tav_x_to_y(f, d->x, f->y);
    tav_flight_set_outputs(f);
    char err[TAV_MESSAGE];
    tav_copy_outputs(L, err, sizeof err); /* only mass_ratio = 0 fails: V, h, D, q then keep theirs */
}

/* -- Model Exchange ------------------------------------------------------------------------------------ */

/* a master's array of the wrong length: refused (the FMU has TAV_N_STATES states and
 * TAV_N_INDICATORS indicators, fixed in the modelDescription) */
static int wrong_count(TavLogic* L, size_t n, int expected, const char* what)
{
    if (n == (size_t)expected) {
        return 0;
    }
    LOG_ERROR("%zu %s given or asked for, the FMU has %d", n, what, expected);
    return 1;
}

TavStatus tav_me_set_time(TavLogic* L, double time)
{
    const double tau = (time - L->d.t_start) / L->d.t_scale;
    if (!isfinite(tau)) { /* a NaN or infinite time, or one whose tau overflows */
        char a[40], b[40], c[40];
        LOG_ERROR("time = %s is not a finite number or too far from the start time %s; the "
                  "valid range is (-inf, inf); keeping time = %s", R(a, time), R(b, L->d.t_start),
                  R(c, L->d.time));
        return TAV_ERROR;
    }
    L->d.time = time;
    L->rhs_valid = 0;
    return TAV_OK;
}

TavStatus tav_me_set_states(TavLogic* L, const double* x, size_t n)
{
    if (wrong_count(L, n, TAV_N_STATES, "continuous states")) {
        return TAV_ERROR;
    }
    TavData* d = &L->d;
    if (!d->has_flight || d->flight.reason != 0) {
        return TAV_OK; /* no flight, or stopped: the state stays where the stop put it */
    }
    L->rhs_valid = 0;
    /* the outputs must stay finite (the FMU's promise): a state where they are not (a NaN, an
     * infinity, v <= 0 in the equilibrium dynamics, m/m0 or mu beyond exp(709)) is outside the
     * model's domain and refused, the last valid one kept */
    double before_x[TAV_N_STATES], before_v[TAV_N_VR];
    tav_fill_geographic(L); /* the values put back on a refusal are then complete */
    memcpy(before_x, d->x, sizeof before_x);
    memcpy(before_v, d->value, sizeof before_v);
    const TavFlight before_f = d->flight;
    memcpy(d->x, x, sizeof d->x);
    tav_me_outputs(L);
    tav_fill_geographic(L); /* checked below with every output */
    for (int vr = 0; vr < TAV_N_TABLE; vr++) {
        const TavCausality k = TAV_VARIABLES[vr].causality;
        if ((k == TAV_OUTPUT || k == TAV_CALCULATED) && !isfinite(d->value[vr])) {
            char a[40], b[40];
            tav_repr(b, sizeof b, d->value[vr]);
            int i = 0;
            while (i < TAV_N_STATES - 1 && isfinite(x[i])) {
                i++;
            }
            LOG_ERROR("the continuous states are outside the model's domain (%s = %s, %s = %s); "
                      "state kept", TAV_VARIABLES[TAV_VR_FIRST_STATE + i].name, R(a, x[i]),
                      TAV_VARIABLES[vr].name, b);
            memcpy(d->x, before_x, sizeof before_x);
            memcpy(d->value, before_v, sizeof before_v);
            d->flight = before_f;
            return TAV_ERROR;
        }
    }
    return TAV_OK;
}

TavStatus tav_me_get_states(TavLogic* L, double* x, size_t n)
{
    if (wrong_count(L, n, TAV_N_STATES, "continuous states")) {
        return TAV_ERROR;
    }
    for (size_t i = 0; i < n; i++) {
        x[i] = tav_extension_value(L, (unsigned)(TAV_VR_FIRST_STATE + i));
    }
    return TAV_OK;
}

TavStatus tav_me_get_nominals(TavLogic* L, double* x, size_t n)
{
    if (wrong_count(L, n, TAV_N_STATES, "nominals")) {
        return TAV_ERROR;
    }
    for (size_t i = 0; i < n; i++) {
        x[i] = TAV_NOMINAL;
    }
    return TAV_OK;
}

TavStatus tav_me_get_derivatives(TavLogic* L, double* dx, size_t n)
{
    if (wrong_count(L, n, TAV_N_STATES, "derivatives")) {
        return TAV_ERROR;
    }
    for (size_t i = 0; i < n; i++) {
        const unsigned vr = (unsigned)(TAV_VR_FIRST_DERIVATIVE + i);
        dx[i] = tav_extension_value(L, vr);
    }
    for (size_t i = 0; i < n; i++) {
        if (!isfinite(dx[i])) {
            char a[40];
            LOG_ERROR("the derivatives are not finite at t = %s: the state is outside the "
                      "model's domain", R(a, L->d.time));
            return TAV_ERROR;
        }
    }
    return TAV_OK;
}

TavStatus tav_me_get_indicators(TavLogic* L, double* z, size_t n)
{
    if (wrong_count(L, n, TAV_N_INDICATORS, "event indicators")) {
        return TAV_ERROR;
    }
    for (size_t i = 0; i < n; i++) {
        z[i] = tav_extension_value(L, (unsigned)(TAV_VR_FIRST_INDICATOR + i));
    }
    return TAV_OK;
}

TavStatus tav_me_event_update(TavLogic* L, int* terminate, int* states_changed)
{
    TavData* d = &L->d;
    TavFlight* f = &d->flight;
    *terminate = 0;
    *states_changed = 0;
    if (!d->has_flight) {
        return TAV_OK;
    }
    if (f->reason != 0) {
        *terminate = 1;
        return TAV_OK;
    }
    double y[TAV_NMAX];
    tav_x_to_y(f, d->x, y);
    for (int e = 0; e < tav_flight_n_events(f); e++) {
        if (TAV_EVENT_DIRECTIONS[e] * tav_flight_event(f, e, y) >= 0.0) {
            /* the importer located the crossing; put the state exactly on the limit */
            tav_me_outputs(L);
            tav_flight_on_limit(f, e, y);
            for (int i = 0; i < f->n; i++) {
                *states_changed |= y[i] != f->y[i];
            }
            L->rhs_valid = 0;
            memcpy(f->y, y, sizeof y);
            tav_y_to_x(f, f->y, d->x);
            f->tau = (d->time - d->t_start) / d->t_scale;
            f->reason = TAV_EVENT_CODES[e];
            tav_flight_set_outputs(f);
            char err[TAV_MESSAGE];
            tav_copy_outputs(L, err, sizeof err);
            tav_log_stop_or_warning(L);
            *terminate = 1;
            return TAV_OK;
        }
    }
    return TAV_OK;
}

TavStatus tav_me_completed_step(TavLogic* L, int* terminate)
{
    TavData* d = &L->d;
    *terminate = 0;
    if (!d->has_flight) {
        return TAV_OK;
    }
    if (d->flight.reason != 0) {
        *terminate = 1;
        return TAV_OK;
    }
    tav_me_outputs(L);
    if (!d->flight.theta_warned && tav_flight_theta_is_large(&d->flight)) {
        tav_log_stop_or_warning(L);
    }
    return TAV_OK;
}
