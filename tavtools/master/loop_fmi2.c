/*
 * loop_fmi2.c - the compiled master loop of `tav simulate` and `tav sweep`: one FMI 2.0
 * Co-Simulation flight, from fmi2SetupExperiment to fmi2Terminate, with the outputs written
 * into arrays the caller (tavtools.master.loop, through ctypes) owns.
 *
 * Why it is a transcription of fmpy: the default master's rows must equal those of fmpy's
 * simulate_fmu (fmpy.simulation.simulateCS, fmpy 0.3) bit for bit, so the loop below is that
 * function statement for statement: the same communication points (start + (n + 1) * interval,
 * cut at the input's time events and at the stop time, compared with math.isclose), the input
 * applied before every step with fmpy's interpolation (Input.interpolate, continuous, taken
 * after an event), a sample after every step, and the same stop: fmi2Discard with
 * fmi2Terminated ends the run with a last sample at fmi2LastSuccessfulTime. The start values,
 * the input table and its event times are prepared in Python by fmpy's own functions
 * (tavtools.master.loop), so only the loop lives here.
 *
 * The caller resolves the FMU's functions (ctypes loads the library, as fmpy does) and passes
 * their addresses: no dlopen here, so the same file builds for every platform. A run is taken
 * in slices (tm_run returns after max_samples samples) so that the caller can drain the
 * trajectory buffer, update a progress bar and see a Ctrl-C between two slices.
 */
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2FunctionTypes.h"

#if defined(_WIN32)
#define TM_EXPORT __declspec(dllexport)
#else
#define TM_EXPORT __attribute__((visibility("default")))
#endif

/* the FMU's functions, in this order (tavtools.master.loop.FUNCTIONS) */
typedef struct {
    fmi2InstantiateTYPE *instantiate;
    fmi2FreeInstanceTYPE *freeInstance;
    fmi2SetupExperimentTYPE *setupExperiment;
    fmi2EnterInitializationModeTYPE *enterInitializationMode;
    fmi2ExitInitializationModeTYPE *exitInitializationMode;
    fmi2TerminateTYPE *terminate;
    fmi2ResetTYPE *reset;
    fmi2SetRealTYPE *setReal;
    fmi2SetIntegerTYPE *setInteger;
    fmi2SetBooleanTYPE *setBoolean;
    fmi2GetRealTYPE *getReal;
    fmi2GetIntegerTYPE *getInteger;
    fmi2GetBooleanTYPE *getBoolean;
    fmi2DoStepTYPE *doStep;
    fmi2GetBooleanStatusTYPE *getBooleanStatus;
    fmi2GetRealStatusTYPE *getRealStatus;
} tm_api;

/* a start value: kind 0 Real, 1 Integer, 2 Boolean, set one by one in this order (fmpy's) */
typedef struct {
    int kind;
    unsigned int vr;
    double real;
    int integer;
} tm_start;

/* one flight: everything tm_begin needs; the arrays stay the caller's and must outlive it */
typedef struct {
    double start_time, stop_time, output_interval;
    int tolerance_defined;
    double tolerance;
    int can_vary_step; /* canHandleVariableCommunicationStepSize */
    int n_start1, n_start2; /* before and after fmi2EnterInitializationMode */
    const tm_start *start1, *start2;
    /* continuous Real inputs: n_in value references, a table of n_t time stamps and the
       values row by row (table[k * n_t + i] is input k at t[i]), the sorted event times
       (ending with +inf) */
    int n_in, n_t, n_events;
    const unsigned int *in_vr;
    const double *t, *table, *events;
    /* the recorded variables, by type (fmpy's Recorder: Real, then Integer, then Boolean) */
    int n_real, n_int, n_bool;
    const unsigned int *real_vr, *int_vr, *bool_vr;
    /* the trajectory: every `every`-th sample (and always the last) into these row-major
       buffers of `capacity` rows; capacity 0: no trajectory, the summary only */
    long capacity, every;
    double *rec_time, *rec_real;
    int *rec_int, *rec_bool;
    /* with no trajectory and n_watch >= 0: only these Real columns (indices into real_vr) are
       read at every sample and have their extremes kept; every variable is read at the first
       sample and once more at the end, so the last row is whole (a read has no effect on the
       flight, so the rows flown are the same) */
    int n_watch;
    const int *watch;
    const unsigned int *watch_vr; /* real_vr[watch[k]], read in one call */
} tm_flight;

enum { TM_LOG_CAP = 65536, TM_MSG = 2048, SLICE_MANY = 1 << 20 };

typedef struct {
    tm_api f;
    fmi2CallbackFunctions callbacks;
    fmi2Component c;
    int in_step; /* between fmi2ExitInitializationMode and fmi2Terminate */
    int used;    /* a flight began since fmi2Instantiate or the last fmi2Reset */
    /* the log: "status\tcategory\tmessage\n" lines, bounded (dropped lines are counted) */
    char log[TM_LOG_CAP];
    size_t log_len;
    long log_dropped;
    char error[TM_MSG]; /* what went wrong in the master, or "" */
    /* the flight being run */
    tm_flight fl;
    double time;
    long n_steps, samples, rows;
    int finished, stopped;
    double *in_values; /* n_in */
    /* the last sample, the running max and max |x| of every Real column */
    double last_time;
    double *last_real, *max_real, *maxabs_real;
    int *last_int, *last_bool;
} tm_master;

/* ---- fmpy's arithmetic ------------------------------------------------------------------ */

/* math.isclose(a, b) with rel_tol = 1e-9, abs_tol = 0, as CPython computes it */
static int isclose(double a, double b) {
    double diff;
    if (a == b) return 1;
    if (isinf(a) || isinf(b)) return 0;
    diff = fabs(b - a);
    return diff <= fabs(1e-9 * b) || diff <= fabs(1e-9 * a);
}

/* numpy.searchsorted(t, time) (side 'left'): the first index with t[i] >= time */
static int searchsorted(const double *t, int n, double time) {
    int lo = 0, hi = n;
    while (lo < hi) {
        int mid = lo + (hi - lo) / 2;
        if (t[mid] < time)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo;
}

/* fmpy's Input.interpolate(time, t, table, discrete=False, after_event) into out[n_in] */
static void interpolate(const tm_flight *fl, double time, int after_event, double *out) {
    const int n = fl->n_t;
    const double *t = fl->t;
    int k, i0, i1;
    double w0, w1;
    if (n < 2) {
        for (k = 0; k < fl->n_in; k++) out[k] = fl->table[k * n];
        return;
    }
    i0 = searchsorted(t, n, time);
    if (i0 == 0 || i0 == n) {
        int i = i0 == 0 ? 0 : n - 1;
        for (k = 0; k < fl->n_in; k++) out[k] = fl->table[k * n + i];
        return;
    }
    if (isclose(time, t[i0]) && i0 < n - 1 && isclose(t[i0], t[i0 + 1])) {
        if (after_event)
            while (i0 < n - 1 && isclose(t[i0], t[i0 + 1])) i0++;
        for (k = 0; k < fl->n_in; k++) out[k] = fl->table[k * n + i0];
        return;
    }
    i0 -= 1;
    i1 = i0 + 1;
    w0 = (t[i1] - time) / (t[i1] - t[i0]);
    w1 = 1 - w0;
    for (k = 0; k < fl->n_in; k++) out[k] = w0 * fl->table[k * n + i0] + w1 * fl->table[k * n + i1];
}

/* fmpy's Input.nextEvent(time) */
static double next_event(const tm_flight *fl, double time) {
    int i;
    if (fl->n_in == 0) return INFINITY;
    for (i = 0; i < fl->n_events; i++)
        if (fl->events[i] > time && !isclose(fl->events[i], time)) return fl->events[i];
    return INFINITY;
}

/* ---- the FMU's callbacks ---------------------------------------------------------------- */

static void logger(fmi2ComponentEnvironment env, fmi2String instance, fmi2Status status,
                   fmi2String category, fmi2String message, ...) {
    tm_master *m = (tm_master *)env;
    char text[TM_MSG];
    int n;
    va_list args;
    (void)instance;
    if (m == NULL) return;
    va_start(args, message);
    vsnprintf(text, sizeof text, message ? message : "", args);
    va_end(args);
    /* one line per message: the caller splits on tabs and newlines */
    for (char *p = text; *p; p++)
        if (*p == '\n' || *p == '\t' || *p == '\r') *p = ' ';
    n = snprintf(m->log + m->log_len, TM_LOG_CAP - m->log_len, "%d\t%s\t%s\n", (int)status,
                 category ? category : "", text);
    if (n < 0 || (size_t)n >= TM_LOG_CAP - m->log_len) {
        m->log[m->log_len] = '\0';
        m->log_dropped++;
    } else {
        m->log_len += (size_t)n;
    }
}

/* ---- the master ------------------------------------------------------------------------- */

/* the message of fmpy's FMICallException, so that a refusal reads the same in both masters */
static int fail(tm_master *m, const char *call, fmi2Status status) {
    static const char *labels[] = {"ok", "warning", "discard", "error", "fatal", "pending"};
    const char *label = (int)status >= 0 && (int)status < 6 ? labels[status] : "illegal return code";
    snprintf(m->error, sizeof m->error, "%s failed with status %d (%s).", call, (int)status, label);
    return -1;
}

TM_EXPORT tm_master *tm_new(const tm_api *api) {
    tm_master *m = (tm_master *)calloc(1, sizeof *m);
    if (m == NULL) return NULL;
    m->f = *api;
    m->callbacks.logger = logger;
    m->callbacks.allocateMemory = calloc;
    m->callbacks.freeMemory = free;
    m->callbacks.componentEnvironment = m;
    return m;
}

TM_EXPORT const char *tm_log(tm_master *m, long *dropped) {
    *dropped = m->log_dropped;
    return m->log;
}

TM_EXPORT void tm_clear_log(tm_master *m) {
    m->log_len = 0;
    m->log[0] = '\0';
    m->log_dropped = 0;
}

TM_EXPORT const char *tm_error(tm_master *m) { return m->error; }

/* fmi2Instantiate (Co-Simulation, invisible); 0, or -1 when it returned NULL */
TM_EXPORT int tm_instantiate(tm_master *m, const char *name, const char *guid,
                             const char *resources, int logging_on) {
    m->c = m->f.instantiate(name, fmi2CoSimulation, guid, resources, &m->callbacks, fmi2False,
                            logging_on ? fmi2True : fmi2False);
    if (m->c == NULL) {
        snprintf(m->error, sizeof m->error, "fmi2Instantiate returned NULL");
        return -1;
    }
    return 0;
}

/* fmi2Reset: the instance as instantiated again, for the next flight; its status */
TM_EXPORT int tm_reset(tm_master *m) {
    m->in_step = 0;
    m->used = 0;
    return (int)m->f.reset(m->c);
}

TM_EXPORT int tm_used(tm_master *m) { return m->used; }

static void free_flight(tm_master *m) {
    free(m->in_values);
    free(m->last_real);
    free(m->max_real);
    free(m->maxabs_real);
    free(m->last_int);
    free(m->last_bool);
    m->in_values = m->last_real = m->max_real = m->maxabs_real = NULL;
    m->last_int = m->last_bool = NULL;
}

TM_EXPORT void tm_free(tm_master *m) {
    if (m == NULL) return;
    if (m->c != NULL) {
        if (m->in_step) m->f.terminate(m->c);
        m->f.freeInstance(m->c);
    }
    free_flight(m);
    free(m);
}

static int set_starts(tm_master *m, const tm_start *s, int n) {
    int i;
    fmi2Status st;
    for (i = 0; i < n; i++) {
        fmi2ValueReference vr = s[i].vr;
        if (s[i].kind == 0) {
            fmi2Real v = s[i].real;
            st = m->f.setReal(m->c, &vr, 1, &v);
        } else if (s[i].kind == 1) {
            fmi2Integer v = s[i].integer;
            st = m->f.setInteger(m->c, &vr, 1, &v);
        } else {
            fmi2Boolean v = s[i].integer ? fmi2True : fmi2False;
            st = m->f.setBoolean(m->c, &vr, 1, &v);
        }
        if (st > fmi2Warning)
            return fail(m, s[i].kind == 0 ? "fmi2SetReal" : s[i].kind == 1 ? "fmi2SetInteger"
                                                                           : "fmi2SetBoolean",
                        st);
    }
    return 0;
}

static int apply_input(tm_master *m, double time, int after_event) {
    fmi2Status st;
    if (m->fl.n_in == 0) return 0;
    interpolate(&m->fl, time, after_event, m->in_values);
    st = m->f.setReal(m->c, m->fl.in_vr, (size_t)m->fl.n_in, m->in_values);
    return st > fmi2Warning ? fail(m, "fmi2SetReal", st) : 0;
}

/* every recorded variable into the last sample */
static int read_all(tm_master *m) {
    tm_flight *fl = &m->fl;
    fmi2Status st;
    if (fl->n_real) {
        st = m->f.getReal(m->c, fl->real_vr, (size_t)fl->n_real, m->last_real);
        if (st > fmi2Warning) return fail(m, "fmi2GetReal", st);
    }
    if (fl->n_int) {
        st = m->f.getInteger(m->c, fl->int_vr, (size_t)fl->n_int, m->last_int);
        if (st > fmi2Warning) return fail(m, "fmi2GetInteger", st);
    }
    if (fl->n_bool) {
        st = m->f.getBoolean(m->c, fl->bool_vr, (size_t)fl->n_bool, m->last_bool);
        if (st > fmi2Warning) return fail(m, "fmi2GetBoolean", st);
    }
    return 0;
}

static void extremes(tm_master *m, int k) {
    double x = m->last_real[k];
    /* a NaN is kept once seen, as numpy's max propagates it */
    if (m->samples == 0 || isnan(x) || x > m->max_real[k]) m->max_real[k] = x;
    if (m->samples == 0 || isnan(x) || fabs(x) > m->maxabs_real[k]) m->maxabs_real[k] = fabs(x);
}

/* fmpy's Recorder.sample(time): read every recorded variable (or, watching, the watched
   ones); keep the last sample and the running extremes; write it to the trajectory when it is
   an every-th sample */
static int sample(tm_master *m, double time) {
    tm_flight *fl = &m->fl;
    int k;
    if (fl->capacity == 0 && fl->n_watch >= 0 && m->samples > 0) {
        double got[64];
        if (fl->n_watch > 0) {
            fmi2Status st = m->f.getReal(m->c, fl->watch_vr, (size_t)fl->n_watch, got);
            if (st > fmi2Warning) return fail(m, "fmi2GetReal", st);
        }
        for (k = 0; k < fl->n_watch; k++) {
            m->last_real[fl->watch[k]] = got[k];
            extremes(m, fl->watch[k]);
        }
        m->last_time = time;
        m->samples++;
        return 0;
    }
    if (read_all(m)) return -1;
    m->last_time = time;
    for (k = 0; k < fl->n_real; k++) extremes(m, k);
    if (fl->capacity > 0 && m->samples % fl->every == 0) {
        if (m->rows >= fl->capacity) {
            snprintf(m->error, sizeof m->error, "the trajectory buffer is full");
            return -1;
        }
        fl->rec_time[m->rows] = time;
        memcpy(fl->rec_real + m->rows * fl->n_real, m->last_real, sizeof(double) * fl->n_real);
        memcpy(fl->rec_int + m->rows * fl->n_int, m->last_int, sizeof(int) * fl->n_int);
        memcpy(fl->rec_bool + m->rows * fl->n_bool, m->last_bool, sizeof(int) * fl->n_bool);
        m->rows++;
    }
    m->samples++;
    return 0;
}

/* the last sample into the trajectory when the every-th rule skipped it */
static int keep_last(tm_master *m) {
    tm_flight *fl = &m->fl;
    if (fl->capacity > 0 && (m->samples - 1) % fl->every != 0) {
        if (m->rows >= fl->capacity) {
            snprintf(m->error, sizeof m->error, "the trajectory buffer is full");
            return -1;
        }
        fl->rec_time[m->rows] = m->last_time;
        memcpy(fl->rec_real + m->rows * fl->n_real, m->last_real, sizeof(double) * fl->n_real);
        memcpy(fl->rec_int + m->rows * fl->n_int, m->last_int, sizeof(int) * fl->n_int);
        memcpy(fl->rec_bool + m->rows * fl->n_bool, m->last_bool, sizeof(int) * fl->n_bool);
        m->rows++;
    }
    return 0;
}

static int alloc_flight(tm_master *m) {
    const tm_flight *fl = &m->fl;
    free_flight(m);
    m->in_values = (double *)calloc((size_t)fl->n_in + 1, sizeof(double));
    m->last_real = (double *)calloc((size_t)fl->n_real + 1, sizeof(double));
    m->max_real = (double *)calloc((size_t)fl->n_real + 1, sizeof(double));
    m->maxabs_real = (double *)calloc((size_t)fl->n_real + 1, sizeof(double));
    m->last_int = (int *)calloc((size_t)fl->n_int + 1, sizeof(int));
    m->last_bool = (int *)calloc((size_t)fl->n_bool + 1, sizeof(int));
    if (!m->in_values || !m->last_real || !m->max_real || !m->maxabs_real || !m->last_int ||
        !m->last_bool) {
        snprintf(m->error, sizeof m->error, "out of memory");
        return -1;
    }
    return 0;
}

/* fmpy's initialisation (FMI 2.0 branch) and the first sample; 0 or -1 (tm_error says why) */
TM_EXPORT int tm_begin(tm_master *m, const tm_flight *flight) {
    fmi2Status st;
    m->fl = *flight;
    m->used = 1;
    m->error[0] = '\0';
    m->time = m->fl.start_time;
    m->n_steps = m->samples = m->rows = 0;
    m->finished = m->stopped = 0;
    if (m->fl.every < 1) m->fl.every = 1;
    if (alloc_flight(m)) return -1;
    st = m->f.setupExperiment(m->c, m->fl.tolerance_defined ? fmi2True : fmi2False,
                              m->fl.tolerance, m->time, fmi2True, m->fl.stop_time);
    if (st > fmi2Warning) return fail(m, "fmi2SetupExperiment", st);
    if (set_starts(m, m->fl.start1, m->fl.n_start1)) return -1;
    st = m->f.enterInitializationMode(m->c);
    if (st > fmi2Warning) return fail(m, "fmi2EnterInitializationMode", st);
    if (set_starts(m, m->fl.start2, m->fl.n_start2)) return -1;
    if (apply_input(m, m->time, 0)) return -1;
    st = m->f.exitInitializationMode(m->c);
    if (st > fmi2Warning) return fail(m, "fmi2ExitInitializationMode", st);
    m->in_step = 1;
    return sample(m, m->time);
}

/* fmpy's simulation loop (FMI 2.0 branch) until the flight ends or max_samples more samples
   are taken: 1 = more to fly, 0 = finished (fmi2Terminate called), -1 = an FMI call failed
   (tm_error says which; the instance is left for tm_reset) */
TM_EXPORT int tm_run(tm_master *m, long max_samples) {
    tm_flight *fl = &m->fl;
    long until = m->samples + max_samples;
    fmi2Status st;
    if (m->finished) return 0;
    while (m->samples < until) {
        double next_regular, next_cp, next_input, step;
        if (m->time > fl->stop_time || isclose(m->time, fl->stop_time)) break;
        next_regular = fl->start_time + (double)(m->n_steps + 1) * fl->output_interval;
        next_cp = next_regular;
        next_input = next_event(fl, m->time);
        if (fl->can_vary_step && next_cp > next_input && !isclose(next_cp, next_input))
            next_cp = next_input;
        if (next_cp > fl->stop_time && !isclose(next_cp, fl->stop_time)) {
            if (fl->can_vary_step)
                next_cp = fl->stop_time;
            else
                break;
        }
        step = next_cp - m->time;
        if (apply_input(m, m->time, 1)) return -1;
        st = m->f.doStep(m->c, m->time, step, fmi2True);
        if (st == fmi2OK || st == fmi2Warning) {
            m->time = next_cp;
        } else if (st == fmi2Discard) {
            fmi2Boolean terminated = fmi2False;
            st = m->f.getBooleanStatus(m->c, fmi2Terminated, &terminated);
            if (st > fmi2Warning) return fail(m, "fmi2GetBooleanStatus", st);
            if (terminated) {
                fmi2Real last = m->time;
                st = m->f.getRealStatus(m->c, fmi2LastSuccessfulTime, &last);
                if (st > fmi2Warning) return fail(m, "fmi2GetRealStatus", st);
                m->time = last;
                if (sample(m, m->time)) return -1;
                m->stopped = 1;
                goto done;
            }
            /* a Discard without fmi2Terminated: fmpy samples and tries the step again; an FMU
               that answers so forever would never end, which the sample budget stops */
        } else {
            return fail(m, "fmi2DoStep", st);
        }
        if (sample(m, m->time)) return -1;
        if (isclose(m->time, next_regular)) m->n_steps++;
    }
    if (m->samples >= until && !(m->time > fl->stop_time || isclose(m->time, fl->stop_time)))
        return 1;
done:
    if (keep_last(m)) return -1;
    if (fl->capacity == 0 && fl->n_watch >= 0 && read_all(m)) return -1;
    st = m->f.terminate(m->c);
    m->in_step = 0;
    m->finished = 1;
    if (st > fmi2Warning) return fail(m, "fmi2Terminate", st);
    return 0;
}

/* every recorded variable read into the last sample (a flight interrupted between slices) */
TM_EXPORT int tm_refresh(tm_master *m) { return read_all(m); }

/* after tm_run: rows written since the last tm_drain (the caller copies them out first) */
TM_EXPORT long tm_rows(tm_master *m) { return m->rows; }
TM_EXPORT void tm_drain(tm_master *m) { m->rows = 0; }
TM_EXPORT long tm_samples(tm_master *m) { return m->samples; }
TM_EXPORT double tm_time(tm_master *m) { return m->time; }

/* the last sample and the extremes of every Real column, into the caller's arrays */
TM_EXPORT void tm_summary(tm_master *m, double *last_time, double *last_real, int *last_int,
                          int *last_bool, double *max_real, double *maxabs_real) {
    const tm_flight *fl = &m->fl;
    *last_time = m->last_time;
    memcpy(last_real, m->last_real, sizeof(double) * fl->n_real);
    memcpy(last_int, m->last_int, sizeof(int) * fl->n_int);
    memcpy(last_bool, m->last_bool, sizeof(int) * fl->n_bool);
    memcpy(max_real, m->max_real, sizeof(double) * fl->n_real);
    memcpy(maxabs_real, m->maxabs_real, sizeof(double) * fl->n_real);
}

/* ---- many flights of one shape: a sweep's batch in one call ------------------------------ */

/* Point p of a batch is the template flight with some start values and some inputs of its
   own: start value slot[j] (an index into start1 then start2) takes value[p * n_var + j], and
   input column in_col[j] of the table is in_value[p * n_in_var + j] at every row (an input
   the sweep holds over the whole flight). Every point is flown whole, summary only (the
   template's capacity must be 0), and its outcome written to the arrays below: the last row
   and the watched extremes as tm_summary gives them, the samples fmpy would record, and its
   status, 0 or -1 with the message (the FMU's last error line, then the failed call, as
   tavtools.simulate words a SimulationError) in errors[p * error_size]. */
typedef struct {
    int n_var;
    const int *slot;
    const double *value;
    int n_in_var;
    const int *in_col;
    const double *in_value;
    long max_samples; /* a flight that takes more fails (an FMU that does not advance) */
    int error_size;
    double *last_time, *last_real, *max_real, *maxabs_real;
    int *last_int, *last_bool, *status;
    long *samples;
    char *errors;
} tm_many;

/* the last logged line of status >= fmi2Error, or "" */
static void last_error_line(const tm_master *m, char *out, size_t size) {
    const char *p = m->log, *best = NULL;
    size_t best_len = 0;
    out[0] = '\0';
    while (*p) {
        const char *end = strchr(p, '\n');
        size_t len = end ? (size_t)(end - p) : strlen(p);
        if (p[0] >= '3' && p[0] <= '9' && p[1] == '\t') {
            const char *msg = memchr(p + 2, '\t', len - 2);
            if (msg) {
                best = msg + 1;
                best_len = len - (size_t)(msg + 1 - p);
            }
        }
        if (!end) break;
        p = end + 1;
    }
    if (best) snprintf(out, size, "%.*s", (int)best_len, best);
}

static void point_error(tm_master *m, const tm_many *b, long p) {
    char *out = b->errors + (size_t)p * (size_t)b->error_size;
    char line[TM_MSG];
    last_error_line(m, line, sizeof line);
    if (line[0])
        snprintf(out, (size_t)b->error_size, "%s (%s)", line, m->error);
    else
        snprintf(out, (size_t)b->error_size, "%s", m->error);
    b->status[p] = -1;
}

/* points [first, first + count) of the batch; returns the number flown (refused ones
   included), or -1 when the master itself cannot go on (out of memory, a reset refused) */
TM_EXPORT long tm_fly_many(tm_master *m, const tm_flight *tmpl, const tm_many *b, long first,
                           long count) {
    const int n1 = tmpl->n_start1, n2 = tmpl->n_start2;
    const size_t table_len = (size_t)tmpl->n_in * (size_t)tmpl->n_t;
    tm_start *starts = (tm_start *)malloc(sizeof(tm_start) * (size_t)(n1 + n2 + 1));
    double *table = (double *)malloc(sizeof(double) * (table_len + 1));
    tm_flight fl = *tmpl;
    long p, done = 0;
    if (starts == NULL || table == NULL) {
        free(starts);
        free(table);
        snprintf(m->error, sizeof m->error, "out of memory");
        return -1;
    }
    for (p = first; p < first + count; p++) {
        const size_t nr = (size_t)tmpl->n_real, ni = (size_t)tmpl->n_int, nb = (size_t)tmpl->n_bool;
        int j, k, rc = 0;
        memcpy(starts, tmpl->start1, sizeof(tm_start) * (size_t)n1);
        memcpy(starts + n1, tmpl->start2, sizeof(tm_start) * (size_t)n2);
        for (j = 0; j < b->n_var; j++) {
            tm_start *s = &starts[b->slot[j]];
            const double v = b->value[(size_t)p * (size_t)b->n_var + (size_t)j];
            if (s->kind == 0)
                s->real = v;
            else
                s->integer = (int)v;
        }
        if (table_len) memcpy(table, tmpl->table, sizeof(double) * table_len);
        for (j = 0; j < b->n_in_var; j++) {
            const double v = b->in_value[(size_t)p * (size_t)b->n_in_var + (size_t)j];
            for (k = 0; k < tmpl->n_t; k++) table[(size_t)b->in_col[j] * (size_t)tmpl->n_t + k] = v;
        }
        fl.start1 = starts;
        fl.start2 = starts + n1;
        fl.table = table;
        if (m->used) {
            fmi2Status st = m->f.reset(m->c);
            m->in_step = 0;
            m->used = 0;
            if (st > fmi2Warning) {
                fail(m, "fmi2Reset", st);
                free(starts);
                free(table);
                return -1;
            }
        }
        tm_clear_log(m);
        b->status[p] = 0;
        if (tm_begin(m, &fl) != 0) {
            rc = -1;
        } else {
            while ((rc = tm_run(m, SLICE_MANY)) == 1) {
                if (m->samples > b->max_samples) {
                    snprintf(m->error, sizeof m->error,
                             "the flight took more than %ld samples without reaching its stop "
                             "time", b->max_samples);
                    rc = -1;
                    break;
                }
            }
        }
        if (rc < 0) {
            point_error(m, b, p);
        } else {
            b->last_time[p] = m->last_time;
            memcpy(b->last_real + (size_t)p * nr, m->last_real, sizeof(double) * nr);
            memcpy(b->max_real + (size_t)p * nr, m->max_real, sizeof(double) * nr);
            memcpy(b->maxabs_real + (size_t)p * nr, m->maxabs_real, sizeof(double) * nr);
            memcpy(b->last_int + (size_t)p * ni, m->last_int, sizeof(int) * ni);
            memcpy(b->last_bool + (size_t)p * nb, m->last_bool, sizeof(int) * nb);
            b->samples[p] = m->samples;
        }
        done++;
    }
    free(starts);
    free(table);
    return done;
}
