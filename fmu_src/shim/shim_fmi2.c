/*
 * shim_fmi2.c - FMI 2.0 Co-Simulation status shim around pythonfmu's binary.
 *
 * This library is shipped as binaries/linux64/<modelIdentifier>.so; the
 * original pythonfmu binary sits next to it as pythonfmu-export.so and is
 * dlopen()ed (RTLD_NOW | RTLD_LOCAL) on the first fmi2Instantiate.
 *
 * Why: pythonfmu turns every Python exception into fmi2Fatal and destroys
 * the Python object, so a Python slave cannot answer fmi2Error and keep its
 * state.  With this shim a slave never raises; it reports refusals through
 * its log (self.log(msg, Fmi2Status.error)).  The inner instance is created
 * with loggingOn = fmi2True and with the shim's own logger, and every
 * forwarded call returns max(inner status, worst status logged during the
 * call) in the order OK < Warning < Discard < Error < Fatal.
 *
 * Messages reach the master's logger when their status is >= fmi2Error
 * (always) or when the master enabled logging and the category passes its
 * filter.  After any fmi2Fatal the inner instance is gone (pythonfmu has
 * released its Python objects): the shim never calls it again.  Built with
 * -DSHIM_WARNINGS_ARE_NOTES=1 (TAV.fmu), a logged warning is a note that
 * does not raise the return status (shim_common.h, counted()).
 *
 * fmi2GetRealStatus(fmi2LastSuccessfulTime) is answered here (pythonfmu says
 * the step's start): the end of the last step done, or, after an fmi2Discard
 * at a stop, the exact stop time, read from the Real output with value
 * reference SHIM_STOP_TIME_VR (built with -DSHIM_STOP_TIME_VR=n; TAV's
 * event_time).  fmi2GetBooleanStatus(fmi2Terminated) is answered here too.
 * Both travel with the FMU state.
 *
 * C hosts without libpython: on the first fmi2Instantiate the shim makes the
 * Python C API visible (RTLD_GLOBAL): $TAV_LIBPYTHON, a libpython already in
 * the process, the soname through the dynamic loader, the path in
 * libpython.txt next to the shim, the library folders of python3.X on PATH
 * (libpython_load in libpython.c).
 *
 * What this shim shares with shim_fmi3.c is in shim_common.h, and the libpython loader in
 * libpython.c (both next to this file).
 * Build (tavtools/shim_fmi2.py): cc -std=c99 -O2 -shared -fPIC -DSHIM_PYTHON_VERSION='"3.11"'
 *   -DSHIM_LIBPYTHON_SONAME='"libpython3.11.so.1.0"' [-DSHIM_STOP_TIME_VR=n]
 *   [-DSHIM_WARNINGS_ARE_NOTES=1] -o <id>.so shim_fmi2.c libpython.c -ldl
 */
#define _GNU_SOURCE
#include <math.h>
#include <stddef.h>

/* ---------------------------------------------------------------------- */
/* FMI 2.0 types (subset of fmi2TypesPlatform.h / fmi2FunctionTypes.h)     */
/* ---------------------------------------------------------------------- */

typedef void* fmi2Component;
typedef void* fmi2ComponentEnvironment;
typedef void* fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef char fmi2Char;
typedef const fmi2Char* fmi2String;
typedef char fmi2Byte;

#define fmi2True 1
#define fmi2False 0

typedef enum {
    fmi2OK = 0,
    fmi2Warning = 1,
    fmi2Discard = 2,
    fmi2Error = 3,
    fmi2Fatal = 4,
    fmi2Pending = 5
} fmi2Status;

typedef enum { fmi2ModelExchange = 0, fmi2CoSimulation = 1 } fmi2Type;

typedef enum {
    fmi2DoStepStatus = 0,
    fmi2PendingStatus = 1,
    fmi2LastSuccessfulTime = 2,
    fmi2Terminated = 3
} fmi2StatusKind;

typedef void (*fmi2CallbackLogger)(fmi2ComponentEnvironment, fmi2String instanceName,
                                   fmi2Status, fmi2String category, fmi2String message, ...);
typedef void* (*fmi2CallbackAllocateMemory)(size_t, size_t);
typedef void (*fmi2CallbackFreeMemory)(void*);
typedef void (*fmi2StepFinished)(fmi2ComponentEnvironment, fmi2Status);

typedef struct {
    fmi2CallbackLogger logger;
    fmi2CallbackAllocateMemory allocateMemory;
    fmi2CallbackFreeMemory freeMemory;
    fmi2StepFinished stepFinished;
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

/* ---------------------------------------------------------------------- */
/* Inner (pythonfmu) function table                                        */
/* ---------------------------------------------------------------------- */

#define SHIM_INNER_FUNCTIONS(X)                                                     \
    X(fmi2Status, SetDebugLogging, (fmi2Component, fmi2Boolean, size_t, const fmi2String[])) \
    X(fmi2Component, Instantiate, (fmi2String, fmi2Type, fmi2String, fmi2String,   \
                                   const fmi2CallbackFunctions*, fmi2Boolean, fmi2Boolean)) \
    X(void, FreeInstance, (fmi2Component))                                          \
    X(fmi2Status, SetupExperiment, (fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, \
                                    fmi2Real))                                      \
    X(fmi2Status, EnterInitializationMode, (fmi2Component))                         \
    X(fmi2Status, ExitInitializationMode, (fmi2Component))                          \
    X(fmi2Status, Terminate, (fmi2Component))                                       \
    X(fmi2Status, Reset, (fmi2Component))                                           \
    X(fmi2Status, GetReal, (fmi2Component, const fmi2ValueReference[], size_t, fmi2Real[])) \
    X(fmi2Status, GetInteger, (fmi2Component, const fmi2ValueReference[], size_t, fmi2Integer[])) \
    X(fmi2Status, GetBoolean, (fmi2Component, const fmi2ValueReference[], size_t, fmi2Boolean[])) \
    X(fmi2Status, GetString, (fmi2Component, const fmi2ValueReference[], size_t, fmi2String[])) \
    X(fmi2Status, SetReal, (fmi2Component, const fmi2ValueReference[], size_t, const fmi2Real[])) \
    X(fmi2Status, SetInteger, (fmi2Component, const fmi2ValueReference[], size_t,  \
                               const fmi2Integer[]))                                \
    X(fmi2Status, SetBoolean, (fmi2Component, const fmi2ValueReference[], size_t,  \
                               const fmi2Boolean[]))                                \
    X(fmi2Status, SetString, (fmi2Component, const fmi2ValueReference[], size_t, const fmi2String[])) \
    X(fmi2Status, GetFMUstate, (fmi2Component, fmi2FMUstate*))                      \
    X(fmi2Status, SetFMUstate, (fmi2Component, fmi2FMUstate))                       \
    X(fmi2Status, FreeFMUstate, (fmi2Component, fmi2FMUstate*))                     \
    X(fmi2Status, SerializedFMUstateSize, (fmi2Component, fmi2FMUstate, size_t*))   \
    X(fmi2Status, SerializeFMUstate, (fmi2Component, fmi2FMUstate, fmi2Byte[], size_t)) \
    X(fmi2Status, DeSerializeFMUstate, (fmi2Component, const fmi2Byte[], size_t, fmi2FMUstate*)) \
    X(fmi2Status, GetDirectionalDerivative, (fmi2Component, const fmi2ValueReference[], size_t, \
                                             const fmi2ValueReference[], size_t,    \
                                             const fmi2Real[], fmi2Real[]))         \
    X(fmi2Status, SetRealInputDerivatives, (fmi2Component, const fmi2ValueReference[], size_t, \
                                            const fmi2Integer[], const fmi2Real[])) \
    X(fmi2Status, GetRealOutputDerivatives, (fmi2Component, const fmi2ValueReference[], size_t, \
                                             const fmi2Integer[], fmi2Real[]))      \
    X(fmi2Status, DoStep, (fmi2Component, fmi2Real, fmi2Real, fmi2Boolean))         \
    X(fmi2Status, CancelStep, (fmi2Component))                                      \
    X(fmi2Status, GetStatus, (fmi2Component, const fmi2StatusKind, fmi2Status*))    \
    X(fmi2Status, GetRealStatus, (fmi2Component, const fmi2StatusKind, fmi2Real*))  \
    X(fmi2Status, GetIntegerStatus, (fmi2Component, const fmi2StatusKind, fmi2Integer*)) \
    X(fmi2Status, GetBooleanStatus, (fmi2Component, const fmi2StatusKind, fmi2Boolean*)) \
    X(fmi2Status, GetStringStatus, (fmi2Component, const fmi2StatusKind, fmi2String*))

#define INNER_LIBRARY_NAME "pythonfmu-export.so"

/* ---------------------------------------------------------------------- */
/* Wrapper instance                                                        */
/* ---------------------------------------------------------------------- */

#define SHIM_MAGIC 0x54415653u /* "TAVS" */

typedef struct {
    unsigned magic;
    fmi2Component inner;            /* pythonfmu component */
    fmi2CallbackFunctions master;   /* copy of the master's callbacks */
    fmi2CallbackFunctions own;      /* handed to the inner: logger = shim_logger */
    char* instanceName;             /* master's instance name (copy) */
    fmi2Boolean loggingOn;          /* master's debug logging flag */
    size_t nCategories;             /* master's category filter (0 = all) */
    char** categories;
    fmi2Status worst;               /* worst status logged during the current call */
    int dead;                       /* inner returned/logged fmi2Fatal */
    int terminated;                 /* last fmi2DoStep: slave asked to terminate */
    fmi2Real lastTime;              /* fmi2LastSuccessfulTime (see fmi2GetRealStatus) */
    int lastTimeKnown;              /* 0 before fmi2SetupExperiment, after fmi2Reset or the
                                       restore of a deserialised flying state */
} ShimInstance;

#define SHIM_FMI_PREFIX fmi2
#define SHIM_PENDING fmi2Pending
#define SHIM_LAST_STATUS fmi2Pending

#include "shim_common.h"

/* The text is passed as ("%s", message): it may contain '%'. */
SHIM_LOCAL void to_master(const ShimInstance* s, fmi2Status status, const char* category,
                          const char* message)
{
    if (s->master.logger == NULL) {
        return;
    }
    s->master.logger(s->master.componentEnvironment,
                     s->instanceName != NULL ? s->instanceName : "",
                     status, category, "%s", message);
}

SHIM_LOCAL void free_wrapper(ShimInstance* s)
{
    free_categories(s);
    free(s->instanceName);
    s->magic = 0;
    free(s);
}

/* Logger handed to the inner binary.  pythonfmu passes the message as the
 * format argument without variadic arguments, so `message` is the text. */
SHIM_LOCAL void shim_logger(fmi2ComponentEnvironment env, fmi2String instanceName,
                            fmi2Status status, fmi2String category, fmi2String message, ...)
{
    (void)instanceName;
    inner_logged((ShimInstance*)env, status, category, message);
}

/* ---------------------------------------------------------------------- */
/* Call bracketing                                                         */
/* ---------------------------------------------------------------------- */

/* Opening of every forwarded call: NULL check, dead check, reset `worst`. */
#define SHIM_BEGIN(c, fname, deadStatus)                                            \
    ShimInstance* s = as_instance(c);                                               \
    if (s == NULL) {                                                                \
        return fmi2Error;                                                           \
    }                                                                               \
    if (s->dead) {                                                                  \
        log_unusable(s, fname);                                                     \
        return deadStatus;                                                          \
    }                                                                               \
    s->worst = fmi2OK

#define SHIM_FORWARD(c, fname, deadStatus, call)                                    \
    SHIM_BEGIN(c, fname, deadStatus);                                               \
    return finish(s, call)

/* ---------------------------------------------------------------------- */
/* FMI 2.0 API                                                             */
/* ---------------------------------------------------------------------- */

SHIM_EXPORT const char* fmi2GetTypesPlatform(void)
{
    return "default";
}

SHIM_EXPORT const char* fmi2GetVersion(void)
{
    return "2.0";
}

SHIM_EXPORT fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType,
                                          fmi2String fmuGUID, fmi2String fmuResourceLocation,
                                          const fmi2CallbackFunctions* functions,
                                          fmi2Boolean visible, fmi2Boolean loggingOn)
{
    ShimInstance* s;

    if (functions == NULL) {
        return NULL;
    }
    s = (ShimInstance*)calloc(1, sizeof *s);
    if (s == NULL) {
        return NULL;
    }
    s->magic = SHIM_MAGIC;
    s->master = *functions;
    s->instanceName = strdup(instanceName != NULL ? instanceName : "");
    s->loggingOn = loggingOn ? fmi2True : fmi2False;
    if (s->instanceName == NULL) {
        free_wrapper(s);
        return NULL;
    }
    s->own.logger = shim_logger;
    s->own.allocateMemory = calloc;
    s->own.freeMemory = free;
    s->own.stepFinished = NULL;
    s->own.componentEnvironment = s;

    if (load_inner(s) != 0) {
        free_wrapper(s);
        return NULL;
    }

    s->worst = fmi2OK;
    s->inner = g_inner.Instantiate(instanceName, fmuType, fmuGUID, fmuResourceLocation,
                                   &s->own, visible, fmi2True);
    return instantiated(s);
}

SHIM_EXPORT void fmi2FreeInstance(fmi2Component c)
{
    free_instance(c);
}

SHIM_EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn,
                                           size_t nCategories, const fmi2String categories[])
{
    SHIM_BEGIN(c, "fmi2SetDebugLogging", fmi2Error);
    return set_debug_logging(s, loggingOn, nCategories, categories);
}

SHIM_EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined,
                                           fmi2Real tolerance, fmi2Real startTime,
                                           fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    fmi2Status status;
    SHIM_BEGIN(c, "fmi2SetupExperiment", fmi2Error);
    status = finish(s, g_inner.SetupExperiment(s->inner, toleranceDefined, tolerance, startTime,
                                               stopTimeDefined, stopTime));
    if (status_rank(status) < status_rank(fmi2Error)) {
        s->lastTime = startTime;
        s->lastTimeKnown = 1;
    }
    return status;
}

SHIM_EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    SHIM_FORWARD(c, "fmi2EnterInitializationMode", fmi2Error,
                 g_inner.EnterInitializationMode(s->inner));
}

SHIM_EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    SHIM_FORWARD(c, "fmi2ExitInitializationMode", fmi2Error,
                 g_inner.ExitInitializationMode(s->inner));
}

SHIM_EXPORT fmi2Status fmi2Terminate(fmi2Component c)
{
    SHIM_FORWARD(c, "fmi2Terminate", fmi2Error, g_inner.Terminate(s->inner));
}

SHIM_EXPORT fmi2Status fmi2Reset(fmi2Component c)
{
    fmi2Status status;
    SHIM_BEGIN(c, "fmi2Reset", fmi2Error);
    status = finish(s, g_inner.Reset(s->inner));
    if (status_rank(status) < status_rank(fmi2Error)) {
        s->terminated = 0;
        s->lastTimeKnown = 0;
    }
    return status;
}

SHIM_EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                   fmi2Real value[])
{
    SHIM_FORWARD(c, "fmi2GetReal", fmi2Error, g_inner.GetReal(s->inner, vr, nvr, value));
}

SHIM_EXPORT fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                      fmi2Integer value[])
{
    SHIM_FORWARD(c, "fmi2GetInteger", fmi2Error, g_inner.GetInteger(s->inner, vr, nvr, value));
}

SHIM_EXPORT fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                      fmi2Boolean value[])
{
    SHIM_FORWARD(c, "fmi2GetBoolean", fmi2Error, g_inner.GetBoolean(s->inner, vr, nvr, value));
}

SHIM_EXPORT fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                     fmi2String value[])
{
    SHIM_FORWARD(c, "fmi2GetString", fmi2Error, g_inner.GetString(s->inner, vr, nvr, value));
}

SHIM_EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                   const fmi2Real value[])
{
    SHIM_FORWARD(c, "fmi2SetReal", fmi2Error, g_inner.SetReal(s->inner, vr, nvr, value));
}

SHIM_EXPORT fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                      const fmi2Integer value[])
{
    SHIM_FORWARD(c, "fmi2SetInteger", fmi2Error, g_inner.SetInteger(s->inner, vr, nvr, value));
}

SHIM_EXPORT fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                      const fmi2Boolean value[])
{
    SHIM_FORWARD(c, "fmi2SetBoolean", fmi2Error, g_inner.SetBoolean(s->inner, vr, nvr, value));
}

SHIM_EXPORT fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                     const fmi2String value[])
{
    SHIM_FORWARD(c, "fmi2SetString", fmi2Error, g_inner.SetString(s->inner, vr, nvr, value));
}

/* The exact time of the slave's stop: the Real output with value reference SHIM_STOP_TIME_VR
 * (TAV's event_time), if the FMU was built with one and it lies in [from, to].  Returns whether
 * *out was set.  The inner call's log does not count towards the caller's status. */
SHIM_LOCAL int stop_time(ShimInstance* s, fmi2Real from, fmi2Real to, fmi2Real* out)
{
#ifdef SHIM_STOP_TIME_VR
    const fmi2ValueReference vr = (fmi2ValueReference)(SHIM_STOP_TIME_VR);
    fmi2Real t = NAN;
    fmi2Status worst = s->worst;
    fmi2Status st = g_inner.GetReal(s->inner, &vr, 1, &t);
    s->worst = worst;
    if (st == fmi2OK && isfinite(t) && t >= from && t <= to) {
        *out = t;
        return 1;
    }
#else
    (void)s; (void)from; (void)to; (void)out;
#endif
    return 0;
}

/* FMU states: pythonfmu's state object wrapped with the shim's own `terminated` flag, which
 * pythonfmu cannot report, so that a master rolling back past a stop sees the FMU alive again
 * (and one restoring a stopped state sees it stopped). Serialised as one flag byte followed by
 * pythonfmu's bytes. */
typedef struct {
    unsigned magic;
    fmi2FMUstate inner;
    int terminated;
    fmi2Real lastTime;  /* not serialised: a deserialised state has lastTimeKnown = 0 */
    int lastTimeKnown;
} ShimState;

#define SHIM_STATE_MAGIC 0x54415653u /* "TAVS" */

SHIM_LOCAL ShimState* as_state(fmi2FMUstate state)
{
    ShimState* w = (ShimState*)state;
    return (w != NULL && w->magic == SHIM_STATE_MAGIC) ? w : NULL;
}

SHIM_EXPORT fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate* state)
{
    ShimState* w;
    fmi2FMUstate inner = NULL;
    fmi2Status status;
    SHIM_BEGIN(c, "fmi2GetFMUstate", fmi2Error);
    if (state == NULL) {
        shim_log(s, fmi2Error, SHIM_CATEGORY_ERROR, "fmi2GetFMUstate: state is NULL");
        return fmi2Error;
    }
    status = finish(s, g_inner.GetFMUstate(s->inner, &inner));
    if (status > fmi2Warning) {
        return status;
    }
    w = as_state(*state);
    if (w != NULL) { /* FMI: a state passed in is overwritten */
        fmi2FMUstate old = w->inner;
        g_inner.FreeFMUstate(s->inner, &old);
    } else {
        w = (ShimState*)calloc(1, sizeof *w);
        if (w == NULL) {
            g_inner.FreeFMUstate(s->inner, &inner);
            return fmi2Error;
        }
        w->magic = SHIM_STATE_MAGIC;
    }
    w->inner = inner;
    w->terminated = s->terminated;
    w->lastTime = s->lastTime;
    w->lastTimeKnown = s->lastTimeKnown;
    *state = w;
    return status;
}

SHIM_EXPORT fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state)
{
    ShimState* w;
    fmi2Status status;
    SHIM_BEGIN(c, "fmi2SetFMUstate", fmi2Error);
    w = as_state(state);
    if (w == NULL) {
        shim_log(s, fmi2Error, SHIM_CATEGORY_ERROR, "fmi2SetFMUstate: not a state of this FMU");
        return fmi2Error;
    }
    status = finish(s, g_inner.SetFMUstate(s->inner, w->inner));
    if (status <= fmi2Warning) {
        s->terminated = w->terminated;
        s->lastTime = w->lastTime;
        s->lastTimeKnown = w->lastTimeKnown;
        if (!s->lastTimeKnown && s->terminated) {
            /* a stopped state from bytes: it stopped at its event time */
            s->lastTimeKnown = stop_time(s, -INFINITY, INFINITY, &s->lastTime);
        }
    }
    return status;
}

SHIM_EXPORT fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate* state)
{
    ShimState* w;
    fmi2Status status;
    SHIM_BEGIN(c, "fmi2FreeFMUstate", fmi2Error);
    if (state == NULL || *state == NULL) {
        return fmi2OK;
    }
    w = as_state(*state);
    if (w == NULL) {
        shim_log(s, fmi2Error, SHIM_CATEGORY_ERROR, "fmi2FreeFMUstate: not a state of this FMU");
        return fmi2Error;
    }
    status = finish(s, g_inner.FreeFMUstate(s->inner, &w->inner));
    w->magic = 0;
    free(w);
    *state = NULL;
    return status;
}

SHIM_EXPORT fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t* size)
{
    ShimState* w;
    fmi2Status status;
    SHIM_BEGIN(c, "fmi2SerializedFMUstateSize", fmi2Error);
    w = as_state(state);
    if (w == NULL || size == NULL) {
        shim_log(s, fmi2Error, SHIM_CATEGORY_ERROR, "fmi2SerializedFMUstateSize: bad arguments");
        return fmi2Error;
    }
    status = finish(s, g_inner.SerializedFMUstateSize(s->inner, w->inner, size));
    if (status <= fmi2Warning) {
        *size += 1;
    }
    return status;
}

SHIM_EXPORT fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state,
                                             fmi2Byte serializedState[], size_t size)
{
    ShimState* w;
    SHIM_BEGIN(c, "fmi2SerializeFMUstate", fmi2Error);
    w = as_state(state);
    if (w == NULL || serializedState == NULL || size < 1) {
        shim_log(s, fmi2Error, SHIM_CATEGORY_ERROR, "fmi2SerializeFMUstate: bad arguments");
        return fmi2Error;
    }
    serializedState[0] = (fmi2Byte)(w->terminated ? 1 : 0);
    return finish(s, g_inner.SerializeFMUstate(s->inner, w->inner, serializedState + 1, size - 1));
}

SHIM_EXPORT fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[],
                                               size_t size, fmi2FMUstate* state)
{
    ShimState* w;
    fmi2FMUstate inner = NULL;
    fmi2Status status;
    SHIM_BEGIN(c, "fmi2DeSerializeFMUstate", fmi2Error);
    if (serializedState == NULL || size < 1 || state == NULL) {
        shim_log(s, fmi2Error, SHIM_CATEGORY_ERROR, "fmi2DeSerializeFMUstate: bad arguments");
        return fmi2Error;
    }
    status = finish(s, g_inner.DeSerializeFMUstate(s->inner, serializedState + 1, size - 1, &inner));
    if (status > fmi2Warning) {
        return status;
    }
    w = (ShimState*)calloc(1, sizeof *w);
    if (w == NULL) {
        g_inner.FreeFMUstate(s->inner, &inner);
        return fmi2Error;
    }
    w->magic = SHIM_STATE_MAGIC;
    w->inner = inner;
    w->terminated = serializedState[0] != 0;
    w->lastTimeKnown = 0;
    *state = w;
    return status;
}

SHIM_EXPORT fmi2Status fmi2GetDirectionalDerivative(fmi2Component c,
                                                    const fmi2ValueReference vUnknown_ref[], size_t nUnknown,
                                                    const fmi2ValueReference vKnown_ref[], size_t nKnown,
                                                    const fmi2Real dvKnown[], fmi2Real dvUnknown[])
{
    SHIM_FORWARD(c, "fmi2GetDirectionalDerivative", fmi2Error,
                 g_inner.GetDirectionalDerivative(s->inner, vUnknown_ref, nUnknown, vKnown_ref,
                                                  nKnown, dvKnown, dvUnknown));
}

SHIM_EXPORT fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                                   size_t nvr, const fmi2Integer order[],
                                                   const fmi2Real value[])
{
    SHIM_FORWARD(c, "fmi2SetRealInputDerivatives", fmi2Error,
                 g_inner.SetRealInputDerivatives(s->inner, vr, nvr, order, value));
}

SHIM_EXPORT fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                                    size_t nvr, const fmi2Integer order[],
                                                    fmi2Real value[])
{
    SHIM_FORWARD(c, "fmi2GetRealOutputDerivatives", fmi2Error,
                 g_inner.GetRealOutputDerivatives(s->inner, vr, nvr, order, value));
}

SHIM_EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                                  fmi2Real communicationStepSize,
                                  fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    fmi2Status inner, status;
    const fmi2Real end = currentCommunicationPoint + communicationStepSize;
    SHIM_BEGIN(c, "fmi2DoStep", fmi2Fatal);
    inner = g_inner.DoStep(s->inner, currentCommunicationPoint, communicationStepSize,
                           noSetFMUStatePriorToCurrentPoint);
    /* pythonfmu answers fmi2Discard exactly when do_step() returned False,
     * i.e. the slave wants to terminate (fmi2GetBooleanStatus(fmi2Terminated)). */
    s->terminated = (inner == fmi2Discard);
    status = finish(s, inner);
    if (status == fmi2Discard) {
        /* the step was done up to the stop (or, a step after the stop, nothing was done and
         * the outputs stand at the stop); pythonfmu would say its start */
        if (!stop_time(s, -INFINITY, end, &s->lastTime)) {
            s->lastTime = currentCommunicationPoint;
        }
        s->lastTimeKnown = 1;
    } else if (status_rank(status) < status_rank(fmi2Error)) {
        s->lastTime = end;
        s->lastTimeKnown = 1;
    }
    return status;
}

SHIM_EXPORT fmi2Status fmi2CancelStep(fmi2Component c)
{
    SHIM_FORWARD(c, "fmi2CancelStep", fmi2Error, g_inner.CancelStep(s->inner));
}

SHIM_EXPORT fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind kind, fmi2Status* value)
{
    SHIM_FORWARD(c, "fmi2GetStatus", fmi2Error, g_inner.GetStatus(s->inner, kind, value));
}

SHIM_EXPORT fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind kind, fmi2Real* value)
{
    SHIM_BEGIN(c, "fmi2GetRealStatus", fmi2Error);
    if (kind == fmi2LastSuccessfulTime) {
        /* FMI 2.0: the time up to which the last fmi2DoStep was done; after an fmi2Discard at a
         * stop, the stop's exact time (the FMU's stop-time output), where the outputs stand */
        if (value == NULL) {
            shim_log(s, fmi2Error, SHIM_CATEGORY_ERROR, "fmi2GetRealStatus: value is NULL");
            return fmi2Error;
        }
        if (!s->lastTimeKnown) {
            shim_log(s, fmi2Discard, "logStatusDiscard",
                     "fmi2GetRealStatus(fmi2LastSuccessfulTime): not known (no fmi2SetupExperiment "
                     "yet, or a deserialised FMU state restored before any step)");
            return fmi2Discard;
        }
        *value = s->lastTime;
        return fmi2OK;
    }
    return finish(s, g_inner.GetRealStatus(s->inner, kind, value));
}

SHIM_EXPORT fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind kind,
                                            fmi2Integer* value)
{
    SHIM_FORWARD(c, "fmi2GetIntegerStatus", fmi2Error,
                 g_inner.GetIntegerStatus(s->inner, kind, value));
}

SHIM_EXPORT fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind kind,
                                            fmi2Boolean* value)
{
    SHIM_BEGIN(c, "fmi2GetBooleanStatus", fmi2Error);
    if (kind == fmi2Terminated) {
        /* pythonfmu does not implement this inquiry; the shim tracks it */
        if (value == NULL) {
            return fmi2Error;
        }
        *value = s->terminated ? fmi2True : fmi2False;
        return fmi2OK;
    }
    return finish(s, g_inner.GetBooleanStatus(s->inner, kind, value));
}

SHIM_EXPORT fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind kind,
                                           fmi2String* value)
{
    SHIM_FORWARD(c, "fmi2GetStringStatus", fmi2Error,
                 g_inner.GetStringStatus(s->inner, kind, value));
}
