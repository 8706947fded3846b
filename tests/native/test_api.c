/*
 * test_api.c - the native FMU's model and slave logic as a small library for
 * tests/native/test_native_composition.py (loaded with ctypes): the generated equations by name, the
 * flight's right-hand sides, events and outputs at given states, the initialisation and the
 * communication steps, with the log captured. Not part of the FMU.
 *
 * It includes tav_logic.c itself, so that the composition's static functions (new_flight) are
 * reached beside what tav_logic_parts.h shares (tav_copy_outputs); build it with the FMU's
 * other sources but without tav_logic.c.
 */
#define TAV_EQUATIONS_TABLE
#include "tav_equations.h"
#include "tav_logic.c"

#include <stdlib.h>

/* the library is built with the FMU's flags (-fvisibility=hidden): export these */
#define TN_API __attribute__((visibility("default")))

typedef struct {
    TavLogic L;
    char log[16384];
    size_t used;
} TestInstance;

static void capture(void* layer, TavStatus status, const char* category, const char* message)
{
    TestInstance* T = (TestInstance*)layer;
    tav_append(T->log, sizeof T->log, &T->used, "%d\t%s\t%s\n", (int)status, category, message);
}

TN_API TestInstance* tn_new(int fmi, int model_exchange)
{
    TestInstance* T = (TestInstance*)calloc(1, sizeof *T);
    tav_logic_init(&T->L, fmi, model_exchange, capture, T);
    return T;
}

TN_API void tn_free(TestInstance* T) { free(T); }
TN_API int tn_n_vr(void) { return TAV_N_VR; }
TN_API const char* tn_log(TestInstance* T) { return T->log; }

TN_API void tn_clear_log(TestInstance* T)
{
    T->used = 0;
    T->log[0] = '\0';
}

TN_API int tn_set(TestInstance* T, unsigned vr, double value)
{
    const TavType type = TAV_VARIABLES[vr].type;
    return (int)tav_set(&T->L, "tn_set", type == TAV_REAL ? "Real" : "Integer", type, &vr, 1,
                        &value);
}

TN_API int tn_initialize(TestInstance* T, double t_start)
{
    T->L.d.t_start = t_start;
    return (int)tav_initialize(&T->L);
}

TN_API int tn_step(TestInstance* T, double t, double h) { return (int)tav_step(&T->L, t, h); }
TN_API int tn_has_flight(TestInstance* T) { return T->L.d.has_flight; }
TN_API int tn_flight_n(TestInstance* T) { return T->L.d.flight.n; }
TN_API int tn_reason(TestInstance* T) { return T->L.d.flight.reason; }

TN_API void tn_values(TestInstance* T, double* out)
{
    tav_fill_geographic(&T->L);
    memcpy(out, T->L.d.value, sizeof T->L.d.value);
}

/* the right-hand side at count states (rows of TAV_NMAX, the first n used) */
TN_API void tn_rhs(TestInstance* T, int count, const double* y, double* f)
{
    for (int k = 0; k < count; k++) {
        tav_flight_rhs(&T->L.d.flight, y + TAV_NMAX * k, f + TAV_NMAX * k);
    }
}

/* the events at count states (rows of TAV_EVMAX; the ground only in planet mode) */
TN_API void tn_events(TestInstance* T, int count, const double* y, double* g)
{
    const TavFlight* f = &T->L.d.flight;
    for (int k = 0; k < count; k++) {
        for (int e = 0; e < tav_flight_n_events(f); e++) {
            g[TAV_EVMAX * k + e] = tav_flight_event(f, e, y + TAV_NMAX * k);
        }
    }
}

/* the outputs at count (state, tau) pairs: Flight._set_outputs, then TavLogic._copy_outputs;
 * rows of TAV_N_VR values; ok[k] = 0 where copy_outputs refused (the message is logged) */
TN_API void tn_outputs(TestInstance* T, int count, const double* y, const double* tau, double* out,
                int* ok)
{
    TavFlight* f = &T->L.d.flight;
    const TavFlight saved = *f;
    double values[TAV_N_VR];
    tav_fill_geographic(&T->L); /* the values put back at the end are then complete */
    memcpy(values, T->L.d.value, sizeof values);
    char err[TAV_MESSAGE];
    for (int k = 0; k < count; k++) {
        memcpy(f->y, y + TAV_NMAX * k, sizeof f->y);
        f->tau = tau[k];
        tav_flight_set_outputs(f);
        ok[k] = tav_copy_outputs(&T->L, err, sizeof err) == 0;
        tav_fill_geographic(&T->L);
        memcpy(out + TAV_N_VR * k, T->L.d.value, sizeof T->L.d.value);
    }
    *f = saved;
    memcpy(T->L.d.value, values, sizeof values);
}

TN_API void tn_repr(double x, char* buf, int size) { tav_repr(buf, (size_t)size, x); }

TN_API int tn_n_equations(void) { return (int)(sizeof TAV_EQUATIONS / sizeof TAV_EQUATIONS[0]); }
TN_API const char* tn_equation_name(int i) { return TAV_EQUATIONS[i].name; }
TN_API int tn_equation_nargs(int i) { return TAV_EQUATIONS[i].nargs; }

/* equation i at count argument rows (nargs each) */
TN_API void tn_equation(int i, int count, const double* args, double* out)
{
    const int n = TAV_EQUATIONS[i].nargs;
    for (int k = 0; k < count; k++) {
        out[k] = TAV_EQUATIONS[i].f(args + n * k);
    }
}
