/*
 * tav_logic.h - one TAV instance, independent of the FMI version: the C twin of
 * fmu_src/tav_logic.py (parameters and modes onto a flight, time and outputs in planet mode,
 * refusals as logged errors that name the variable, its value and its range), plus what only
 * the native FMU has: Model Exchange (continuous states, derivatives, event indicators) and a
 * byte-serialisable FMU state.
 *
 * The FMI layers (fmi2Functions.c, fmi3Functions.c) check each call against the FMI states in
 * which it is allowed and route it here; nothing in this file knows an FMI state.
 */
#ifndef TAV_LOGIC_H
#define TAV_LOGIC_H

#include "tav_fp.h"

#include <stddef.h>

#include "tav_flight.h"
#include "tav_variables.h"

#define TAV_MESSAGE 1024

typedef enum { TAV_OK, TAV_WARNING, TAV_DISCARD, TAV_ERROR, TAV_FATAL } TavStatus;

/* How a message reaches the master; the FMI layer filters and forwards it. */
typedef void (*TavLog)(void* layer, TavStatus status, const char* category, const char* message);

/* Everything an FMU state holds (plain data, no pointers: a copy is a state). */
typedef struct {
    double value[TAV_N_VR]; /* every variable by value reference (Integers as exact doubles) */
    double t_start, t_scale, mach_per_upsilon;
    int planet_mode; /* tav_logic.py's `scales is not None` */
    double V_H, t_H, H, g, ballistic_coefficient, atm_H, atm_p0; /* the planet's scales */
    int has_flight;
    TavFlight flight;
    int has_failure;
    char failure[TAV_MESSAGE];
    int initialized;  /* past ExitInitializationMode: the parameters are fixed */
    int started;      /* FMI 3.0: a step was taken since the initialisation */
    int terminated;   /* Co-Simulation: a step reported the stop (fmi2Terminated) */
    int stop_unreported; /* a stop reached outside a step (initialisation, input change): the
                          * next step reports it (TAV_DISCARD, nothing moved) */
    double time;      /* Model Exchange: the importer's time */
    int geographic_pending; /* latitude, longitude, heading of the flight not yet in value[] */
    double x[TAV_N_STATES];
} TavData;

typedef struct {
    TavData d;
    int fmi;          /* 2 or 3: which wording the refusals use */
    int model_exchange;
    TavLog log;
    void* layer;      /* the FMI layer's instance, passed back to log */
    int preview_dirty;
    int has_preview;  /* initialisation mode: the flight the parameters set so far give */
    TavFlight preview;
    /* Model Exchange: the derivatives at (time, x, inputs, parameters) as last evaluated, valid
     * until a set of one of them (tav_rhs_changed), so that a solver's reads of them, all at
     * once or one by one, evaluate the right-hand side once */
    int rhs_valid;
    double rhs[TAV_N_STATES];
    /* a step after a stop was logged (once an instance until a reset: an importer that steps
     * on, as OMSimulator does with FMI 3.0, gets Discard at every step but one log line) */
    int repeat_logged;
} TavLogic;

void tav_logic_init(TavLogic* L, int fmi, int model_exchange, TavLog log, void* layer);
void tav_logic_reset(TavLogic* L);
/* what the derivatives depend on may have changed (an FMU state taken, ...) */
void tav_rhs_changed(TavLogic* L);

/* -- values by value reference (get: 0 values after a refusal) --------------------------------- */
/* call: the FMI function for the messages ("fmi2GetReal"); kind: its type ("Real", "Float64") */
TavStatus tav_get(TavLogic* L, const char* call, const char* kind, TavType type,
                  const unsigned* vr, size_t n, double* out);
TavStatus tav_set(TavLogic* L, const char* call, const char* kind, TavType type,
                  const unsigned* vr, size_t n, const double* values);
/* initialisation mode: the outputs from the parameters set so far (before any get) */
void tav_preview(TavLogic* L);

/* -- Co-Simulation ------------------------------------------------------------------------------ */
TavStatus tav_start_time(TavLogic* L, double start_time); /* fmi2SetupExperiment */
TavStatus tav_initialize(TavLogic* L);                    /* ExitInitializationMode */
/* one communication step; TAV_DISCARD at a stop (d.flight.reason, the event time in
 * d.value[VR_event_time]) and at every step after it (the state held at the stop) */
TavStatus tav_step(TavLogic* L, double current_time, double step_size);
int tav_stopped(const TavLogic* L);
double tav_event_time(const TavLogic* L);
double tav_time(const TavLogic* L); /* t_start + tau t_scale */

/* -- Model Exchange ------------------------------------------------------------------------------ */
TavStatus tav_me_set_time(TavLogic* L, double time);
TavStatus tav_me_set_states(TavLogic* L, const double* x, size_t n);
TavStatus tav_me_get_states(TavLogic* L, double* x, size_t n);
TavStatus tav_me_get_derivatives(TavLogic* L, double* dx, size_t n);
TavStatus tav_me_get_indicators(TavLogic* L, double* z, size_t n);
TavStatus tav_me_get_nominals(TavLogic* L, double* x, size_t n);
/* event update: *terminate = 1 at a stop; *states_changed = 1 when the state was put on the
 * limit */
TavStatus tav_me_event_update(TavLogic* L, int* terminate, int* states_changed);
TavStatus tav_me_completed_step(TavLogic* L, int* terminate);

/* -- FMU state ----------------------------------------------------------------------------------- */
size_t tav_serialized_size(void);
void tav_serialize(const TavData* d, unsigned char* out);
/* 0, or -1 with the reason in err */
int tav_deserialize(const unsigned char* in, size_t size, TavData* d, char* err, size_t errsize);

/* log through the FMI layer */
void tav_log(TavLogic* L, TavStatus status, const char* category, const char* fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;

#endif
