/*
 * shim_fmi3.c - FMI 3.0 Co-Simulation status shim around pythonfmu3's binary.
 *
 * Shipped as binaries/x86_64-linux/<modelIdentifier>.so; pythonfmu3's binary sits next to it
 * as pythonfmu3-export.so and is dlopen()ed (RTLD_NOW | RTLD_LOCAL) on the first
 * fmi3InstantiateCoSimulation.  The FMI 2.0 sibling is shim_fmi2.c; this one follows it.
 *
 * Why: pythonfmu3 (0.3.4) answers fmi3OK for every call but fmi3DoStep, whatever the slave
 * logged, and turns a Python exception into fmi3Fatal after releasing the Python instance.  So a
 * Python slave cannot answer fmi3Error and keep its state.  With this shim it never raises; it
 * logs refusals with status error, and every forwarded call returns
 * max(inner status, worst status logged during the call) (OK < Warning < Discard < Error <
 * Fatal).  The inner instance is created with loggingOn = true and with the shim's logger; the
 * shim filters what reaches the master: messages >= fmi3Error always (as the Reference FMUs
 * do), the others when the master enabled logging and the category passes its filter.
 *
 * fmi3DoStep: pythonfmu3 writes neither earlyReturn nor eventHandlingNeeded, and sets
 * lastSuccessfulTime to the step's start for any status but OK.  The shim writes all four
 * outputs: lastSuccessfulTime = the end of the step (OK, Warning), its start (Error), or, when
 * the slave asks to terminate, the Float64 output with value reference SHIM_STOP_TIME_VR (the
 * exact stop time, if it lies in the step); earlyReturn = true when the importer allowed early
 * return and that stop lies before the end of the step.
 *
 * fmi3EnterInitializationMode: pythonfmu3 does not pass startTime on to Python.  Built with
 * -DSHIM_START_TIME_VR=n (the value reference of the FMU's independent variable), the shim sets
 * that variable to startTime through the inner fmi3SetFloat64 right after entering
 * initialisation mode (the slave accepts it there); a master's fmi3SetFloat64 of it is refused
 * (FMI 3.0: the independent variable is never set).
 *
 * Functions outside what the FMU declares (Model Exchange, Scheduled Execution, event mode,
 * clocks, types the FMU has no variables of, derivatives) answer fmi3Error with a message
 * instead of reaching pythonfmu3, whose stubs throw C++ exceptions through the C interface.
 * Value arrays must hold one value per value reference (the FMU has scalars only).
 * After any fmi3Fatal the inner instance is never called again (and is leaked on free: its
 * Python objects are already released).
 *
 * C hosts without libpython: on the first instantiation the shim makes the Python C API visible
 * (RTLD_GLOBAL), in the order of libpython_load in libpython.c: $TAV_LIBPYTHON, a libpython
 * already in the process, the soname through the dynamic loader, libpython.txt next to the
 * shim, the library folders of python3.X on PATH.  Built with -DSHIM_WARNINGS_ARE_NOTES=1
 * (TAV.fmu), a logged warning does not raise the return status.
 *
 * The FMI 3.0 headers are not needed: the types used are declared below.  What this shim shares
 * with shim_fmi2.c is in shim_common.h, and the libpython loader in libpython.c (both next to
 * this file).
 * Build (tavtools/shim_fmi3.py): cc -std=c99 -O2 -shared -fPIC -DSHIM_PYTHON_VERSION='"3.11"'
 *        -DSHIM_LIBPYTHON_SONAME='"libpython3.11.so.1.0"' [-DSHIM_STOP_TIME_VR=n]
 *        [-DSHIM_START_TIME_VR=m] [-DSHIM_WARNINGS_ARE_NOTES=1] -o <id>.so shim_fmi3.c libpython.c -ldl
 */
#define _GNU_SOURCE
#include <math.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

/* ---------------------------------------------------------------------- */
/* FMI 3.0 types (subset of fmi3PlatformTypes.h / fmi3FunctionTypes.h)     */
/* ---------------------------------------------------------------------- */

typedef void* fmi3Instance;
typedef void* fmi3InstanceEnvironment;
typedef void* fmi3FMUState;
typedef uint32_t fmi3ValueReference;
typedef float fmi3Float32;
typedef double fmi3Float64;
typedef int8_t fmi3Int8;
typedef uint8_t fmi3UInt8;
typedef int16_t fmi3Int16;
typedef uint16_t fmi3UInt16;
typedef int32_t fmi3Int32;
typedef uint32_t fmi3UInt32;
typedef int64_t fmi3Int64;
typedef uint64_t fmi3UInt64;
typedef bool fmi3Boolean;
typedef char fmi3Char;
typedef const fmi3Char* fmi3String;
typedef uint8_t fmi3Byte;
typedef const fmi3Byte* fmi3Binary;
typedef bool fmi3Clock;

#define fmi3True true
#define fmi3False false

typedef enum { fmi3OK, fmi3Warning, fmi3Discard, fmi3Error, fmi3Fatal } fmi3Status;
typedef enum {
    fmi3Independent, fmi3Constant, fmi3Fixed, fmi3Tunable, fmi3Discrete, fmi3Dependent
} fmi3DependencyKind;
typedef enum {
    fmi3IntervalNotYetKnown, fmi3IntervalUnchanged, fmi3IntervalChanged
} fmi3IntervalQualifier;

typedef void (*fmi3LogMessageCallback)(fmi3InstanceEnvironment, fmi3Status, fmi3String category,
                                       fmi3String message);
typedef void (*fmi3ClockUpdateCallback)(fmi3InstanceEnvironment);
typedef void (*fmi3IntermediateUpdateCallback)(fmi3InstanceEnvironment, fmi3Float64, fmi3Boolean,
                                               fmi3Boolean, fmi3Boolean, fmi3Boolean,
                                               fmi3Boolean*, fmi3Float64*);
typedef void (*fmi3LockPreemptionCallback)(void);
typedef void (*fmi3UnlockPreemptionCallback)(void);

/* ---------------------------------------------------------------------- */
/* Inner (pythonfmu3) function table: the Co-Simulation functions it implements */
/* ---------------------------------------------------------------------- */

#define SHIM_INNER_FUNCTIONS(X)                                                     \
    X(fmi3Status, SetDebugLogging, (fmi3Instance, fmi3Boolean, size_t, const fmi3String[])) \
    X(fmi3Instance, InstantiateCoSimulation, (fmi3String, fmi3String, fmi3String, fmi3Boolean, \
                                              fmi3Boolean, fmi3Boolean, fmi3Boolean, \
                                              const fmi3ValueReference[], size_t,   \
                                              fmi3InstanceEnvironment, fmi3LogMessageCallback, \
                                              fmi3IntermediateUpdateCallback))      \
    X(void, FreeInstance, (fmi3Instance))                                           \
    X(fmi3Status, EnterInitializationMode, (fmi3Instance, fmi3Boolean, fmi3Float64, fmi3Float64, \
                                            fmi3Boolean, fmi3Float64))              \
    X(fmi3Status, ExitInitializationMode, (fmi3Instance))                           \
    X(fmi3Status, Terminate, (fmi3Instance))                                        \
    X(fmi3Status, Reset, (fmi3Instance))                                            \
    X(fmi3Status, GetFloat64, (fmi3Instance, const fmi3ValueReference[], size_t, fmi3Float64[], \
                               size_t))                                             \
    X(fmi3Status, GetInt32, (fmi3Instance, const fmi3ValueReference[], size_t, fmi3Int32[], size_t)) \
    X(fmi3Status, GetInt64, (fmi3Instance, const fmi3ValueReference[], size_t, fmi3Int64[], size_t)) \
    X(fmi3Status, GetUInt64, (fmi3Instance, const fmi3ValueReference[], size_t, fmi3UInt64[], \
                              size_t))                                              \
    X(fmi3Status, GetBoolean, (fmi3Instance, const fmi3ValueReference[], size_t, fmi3Boolean[], \
                               size_t))                                             \
    X(fmi3Status, GetString, (fmi3Instance, const fmi3ValueReference[], size_t, fmi3String[], \
                              size_t))                                              \
    X(fmi3Status, SetFloat64, (fmi3Instance, const fmi3ValueReference[], size_t,   \
                               const fmi3Float64[], size_t))                        \
    X(fmi3Status, SetInt32, (fmi3Instance, const fmi3ValueReference[], size_t,     \
                             const fmi3Int32[], size_t))                            \
    X(fmi3Status, SetInt64, (fmi3Instance, const fmi3ValueReference[], size_t,     \
                             const fmi3Int64[], size_t))                            \
    X(fmi3Status, SetUInt64, (fmi3Instance, const fmi3ValueReference[], size_t,    \
                              const fmi3UInt64[], size_t))                          \
    X(fmi3Status, SetBoolean, (fmi3Instance, const fmi3ValueReference[], size_t,   \
                               const fmi3Boolean[], size_t))                        \
    X(fmi3Status, SetString, (fmi3Instance, const fmi3ValueReference[], size_t,    \
                              const fmi3String[], size_t))                          \
    X(fmi3Status, GetFMUState, (fmi3Instance, fmi3FMUState*))                       \
    X(fmi3Status, SetFMUState, (fmi3Instance, fmi3FMUState))                        \
    X(fmi3Status, FreeFMUState, (fmi3Instance, fmi3FMUState*))                      \
    X(fmi3Status, SerializedFMUStateSize, (fmi3Instance, fmi3FMUState, size_t*))    \
    X(fmi3Status, SerializeFMUState, (fmi3Instance, fmi3FMUState, fmi3Byte[], size_t)) \
    X(fmi3Status, DeserializeFMUState, (fmi3Instance, const fmi3Byte[], size_t, fmi3FMUState*)) \
    X(fmi3Status, EnterStepMode, (fmi3Instance))                                    \
    X(fmi3Status, DoStep, (fmi3Instance, fmi3Float64, fmi3Float64, fmi3Boolean, fmi3Boolean*, \
                           fmi3Boolean*, fmi3Boolean*, fmi3Float64*))

#define INNER_LIBRARY_NAME "pythonfmu3-export.so"

/* ---------------------------------------------------------------------- */
/* Wrapper instance                                                        */
/* ---------------------------------------------------------------------- */

#define SHIM_MAGIC 0x54415633u /* "TAV3" */

typedef struct {
    unsigned magic;
    fmi3Instance inner;                /* pythonfmu3 instance */
    fmi3InstanceEnvironment env;       /* master's environment */
    fmi3LogMessageCallback logger;     /* master's logger (may be NULL) */
    fmi3Boolean loggingOn;             /* master's debug logging flag */
    fmi3Boolean earlyReturnAllowed;    /* as instantiated */
    size_t nCategories;                /* master's category filter (0 = all) */
    char** categories;
    fmi3Status worst;                  /* worst status logged during the current call */
    int dead;                          /* inner returned/logged fmi3Fatal */
} ShimInstance;

#define SHIM_FMI_PREFIX fmi3
#define SHIM_LAST_STATUS fmi3Fatal

#include "shim_common.h"

SHIM_LOCAL void to_master(const ShimInstance* s, fmi3Status status, const char* category,
                          const char* message)
{
    if (s->logger == NULL) {
        return;
    }
    s->logger(s->env, status, category, message);
}

SHIM_LOCAL void free_wrapper(ShimInstance* s)
{
    free_categories(s);
    s->magic = 0;
    free(s);
}

/* Logger handed to the inner binary. */
SHIM_LOCAL void shim_logger(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category,
                            fmi3String message)
{
    inner_logged((ShimInstance*)env, status, category, message);
}

/* ---------------------------------------------------------------------- */
/* Call bracketing                                                         */
/* ---------------------------------------------------------------------- */

/* Opening of every forwarded call: NULL check, reset `worst`, dead check. */
#define SHIM_BEGIN(c, fname)                                                        \
    ShimInstance* s = as_instance(c);                                               \
    if (s == NULL) {                                                                \
        return fmi3Error;                                                           \
    }                                                                               \
    s->worst = fmi3OK;                                                              \
    if (s->dead) {                                                                  \
        log_unusable(s, fname);                                                     \
        return fmi3Error;                                                           \
    }

#define SHIM_FORWARD(c, fname, call)                                                \
    SHIM_BEGIN(c, fname)                                                            \
    return finish(s, call)

/* Value arrays: the FMU has scalar variables only, so one value per value reference. */
#define SHIM_CHECK_ARRAYS(fname, vr, nvr, values, nValues)                          \
    if (nValues != nvr || (nvr > 0 && (vr == NULL || values == NULL))) {            \
        shim_log(s, fmi3Error, SHIM_CATEGORY_ERROR,                                 \
                 "%s: %zu values for %zu value references (this FMU has scalar "    \
                 "variables only: one value each)", fname, (size_t)nValues,         \
                 (size_t)nvr);                                                      \
        return fmi3Error;                                                           \
    }

/* A function outside what the FMU declares: an error, never a call into pythonfmu3. */
#define SHIM_REFUSE(c, fname, why)                                                  \
    do {                                                                            \
        ShimInstance* s = as_instance(c);                                           \
        if (s != NULL) {                                                            \
            s->worst = fmi3OK;                                                      \
            shim_log(s, fmi3Error, SHIM_CATEGORY_ERROR,                             \
                     "%s is not supported by this FMU (%s)", fname, why);           \
        }                                                                           \
        return fmi3Error;                                                           \
    } while (0)

/* fmi3<Name>(params) refused with `why`: SHIM_REFUSE, all parameters but c unused. */
#define SHIM_REFUSED(Name, why, params)                                             \
    _Pragma("GCC diagnostic push")                                                  \
    _Pragma("GCC diagnostic ignored \"-Wunused-parameter\"")                        \
    SHIM_EXPORT fmi3Status fmi3##Name params                                        \
    {                                                                               \
        SHIM_REFUSE(c, "fmi3" #Name, why);                                          \
    }                                                                               \
    _Pragma("GCC diagnostic pop")

#define NO_VARIABLES "it has no variables of this type"
#define NO_CLOCKS "it has no clocks"
#define NO_EVENT_MODE "Co-Simulation without event mode"
#define NO_ME "it implements Co-Simulation only"

/* ---------------------------------------------------------------------- */
/* FMI 3.0 API: common functions                                           */
/* ---------------------------------------------------------------------- */

SHIM_EXPORT const char* fmi3GetVersion(void)
{
    return "3.0";
}

SHIM_EXPORT fmi3Status fmi3SetDebugLogging(fmi3Instance c, fmi3Boolean loggingOn,
                                           size_t nCategories, const fmi3String categories[])
{
    SHIM_BEGIN(c, "fmi3SetDebugLogging")
    return set_debug_logging(s, loggingOn, nCategories, categories);
}

SHIM_EXPORT fmi3Instance fmi3InstantiateCoSimulation(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
    fmi3Boolean visible, fmi3Boolean loggingOn, fmi3Boolean eventModeUsed,
    fmi3Boolean earlyReturnAllowed, const fmi3ValueReference requiredIntermediateVariables[],
    size_t nRequiredIntermediateVariables, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage, fmi3IntermediateUpdateCallback intermediateUpdate)
{
    ShimInstance* s;
    (void)intermediateUpdate; /* the FMU provides no intermediate update */

    s = (ShimInstance*)calloc(1, sizeof *s);
    if (s == NULL) {
        return NULL;
    }
    s->magic = SHIM_MAGIC;
    s->env = instanceEnvironment;
    s->logger = logMessage;
    s->loggingOn = loggingOn ? fmi3True : fmi3False;
    s->earlyReturnAllowed = earlyReturnAllowed ? fmi3True : fmi3False;
    if (eventModeUsed) {
        shim_log(s, fmi3Error, SHIM_CATEGORY_ERROR,
                 "fmi3InstantiateCoSimulation: eventModeUsed = true, but this FMU has no event "
                 "mode (hasEventMode = false)");
        free_wrapper(s);
        return NULL;
    }
    if (load_inner(s) != 0) {
        free_wrapper(s);
        return NULL;
    }
    s->worst = fmi3OK;
    s->inner = g_inner.InstantiateCoSimulation(instanceName, instantiationToken, resourcePath,
                                               visible, fmi3True, fmi3False, earlyReturnAllowed,
                                               requiredIntermediateVariables,
                                               nRequiredIntermediateVariables, s, shim_logger,
                                               NULL);
    return instantiated(s);
}

SHIM_EXPORT fmi3Instance fmi3InstantiateModelExchange(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
    fmi3Boolean visible, fmi3Boolean loggingOn, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage)
{
    (void)instanceName; (void)instantiationToken; (void)resourcePath; (void)visible;
    (void)loggingOn;
    if (logMessage != NULL) {
        logMessage(instanceEnvironment, fmi3Error, SHIM_CATEGORY_ERROR,
                   "fmi3InstantiateModelExchange: this FMU implements Co-Simulation only");
    }
    return NULL;
}

SHIM_EXPORT fmi3Instance fmi3InstantiateScheduledExecution(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
    fmi3Boolean visible, fmi3Boolean loggingOn, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage, fmi3ClockUpdateCallback clockUpdate,
    fmi3LockPreemptionCallback lockPreemption, fmi3UnlockPreemptionCallback unlockPreemption)
{
    (void)instanceName; (void)instantiationToken; (void)resourcePath; (void)visible;
    (void)loggingOn; (void)clockUpdate; (void)lockPreemption; (void)unlockPreemption;
    if (logMessage != NULL) {
        logMessage(instanceEnvironment, fmi3Error, SHIM_CATEGORY_ERROR,
                   "fmi3InstantiateScheduledExecution: this FMU implements Co-Simulation only");
    }
    return NULL;
}

SHIM_EXPORT void fmi3FreeInstance(fmi3Instance c)
{
    free_instance(c);
}

SHIM_EXPORT fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean toleranceDefined,
                                                   fmi3Float64 tolerance, fmi3Float64 startTime,
                                                   fmi3Boolean stopTimeDefined,
                                                   fmi3Float64 stopTime)
{
    fmi3Status status;
    SHIM_BEGIN(c, "fmi3EnterInitializationMode")
    status = finish(s, g_inner.EnterInitializationMode(s->inner, toleranceDefined, tolerance,
                                                       startTime, stopTimeDefined, stopTime));
#ifdef SHIM_START_TIME_VR
    if (status_rank(status) <= status_rank(fmi3Warning)) {
        const fmi3ValueReference vr = (fmi3ValueReference)(SHIM_START_TIME_VR);
        if (!isfinite(startTime)) {
            shim_log(s, fmi3Error, SHIM_CATEGORY_ERROR,
                     "fmi3EnterInitializationMode: startTime = %g is not a finite number",
                     startTime);
            return fmi3Error;
        }
        status = finish(s, worse_status(status, g_inner.SetFloat64(s->inner, &vr, 1, &startTime,
                                                                    1)));
    }
#endif
    return status;
}

SHIM_EXPORT fmi3Status fmi3ExitInitializationMode(fmi3Instance c)
{
    SHIM_FORWARD(c, "fmi3ExitInitializationMode", g_inner.ExitInitializationMode(s->inner));
}

SHIM_REFUSED(EnterEventMode, NO_EVENT_MODE, (fmi3Instance c))

SHIM_EXPORT fmi3Status fmi3Terminate(fmi3Instance c)
{
    SHIM_FORWARD(c, "fmi3Terminate", g_inner.Terminate(s->inner));
}

SHIM_EXPORT fmi3Status fmi3Reset(fmi3Instance c)
{
    SHIM_FORWARD(c, "fmi3Reset", g_inner.Reset(s->inner));
}

/* -- getting and setting values ---------------------------------------- */

#define SHIM_GETSET(Name, T, CONST)                                                 \
    SHIM_EXPORT fmi3Status fmi3##Name(fmi3Instance c, const fmi3ValueReference vr[],  \
                                      size_t nvr, CONST T values[], size_t nValues) \
    {                                                                               \
        SHIM_BEGIN(c, "fmi3" #Name)                                                 \
        SHIM_CHECK_ARRAYS("fmi3" #Name, vr, nvr, values, nValues)                   \
        return finish(s, g_inner.Name(s->inner, vr, nvr, values, nValues));         \
    }

#define SHIM_GETSET_REFUSED(Name, T, CONST)                                         \
    SHIM_REFUSED(Name, NO_VARIABLES, (fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, \
                                      CONST T values[], size_t nValues))

#define NOCONST

SHIM_GETSET(GetFloat64, fmi3Float64, NOCONST)
SHIM_GETSET(GetInt32, fmi3Int32, NOCONST)
SHIM_GETSET(GetInt64, fmi3Int64, NOCONST)
SHIM_GETSET(GetUInt64, fmi3UInt64, NOCONST)
SHIM_GETSET(GetBoolean, fmi3Boolean, NOCONST)
SHIM_GETSET(GetString, fmi3String, NOCONST)
#ifdef SHIM_START_TIME_VR
SHIM_EXPORT fmi3Status fmi3SetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
                                      const fmi3Float64 values[], size_t nValues)
{
    size_t i;
    SHIM_BEGIN(c, "fmi3SetFloat64")
    SHIM_CHECK_ARRAYS("fmi3SetFloat64", vr, nvr, values, nValues)
    for (i = 0; i < nvr; ++i) {
        if (vr[i] == (fmi3ValueReference)(SHIM_START_TIME_VR)) {
            shim_log(s, fmi3Error, SHIM_CATEGORY_ERROR,
                     "fmi3SetFloat64 refused, nothing was set: value reference %u is the "
                     "independent variable (its value is startTime, then the time of the "
                     "communication points)", (unsigned)vr[i]);
            return fmi3Error;
        }
    }
    return finish(s, g_inner.SetFloat64(s->inner, vr, nvr, values, nValues));
}
#else
SHIM_GETSET(SetFloat64, fmi3Float64, const)
#endif
SHIM_GETSET(SetInt32, fmi3Int32, const)
SHIM_GETSET(SetInt64, fmi3Int64, const)
SHIM_GETSET(SetUInt64, fmi3UInt64, const)
SHIM_GETSET(SetBoolean, fmi3Boolean, const)
SHIM_GETSET(SetString, fmi3String, const)

SHIM_GETSET_REFUSED(GetFloat32, fmi3Float32, NOCONST)
SHIM_GETSET_REFUSED(GetInt8, fmi3Int8, NOCONST)
SHIM_GETSET_REFUSED(GetUInt8, fmi3UInt8, NOCONST)
SHIM_GETSET_REFUSED(GetInt16, fmi3Int16, NOCONST)
SHIM_GETSET_REFUSED(GetUInt16, fmi3UInt16, NOCONST)
SHIM_GETSET_REFUSED(GetUInt32, fmi3UInt32, NOCONST)
SHIM_GETSET_REFUSED(SetFloat32, fmi3Float32, const)
SHIM_GETSET_REFUSED(SetInt8, fmi3Int8, const)
SHIM_GETSET_REFUSED(SetUInt8, fmi3UInt8, const)
SHIM_GETSET_REFUSED(SetInt16, fmi3Int16, const)
SHIM_GETSET_REFUSED(SetUInt16, fmi3UInt16, const)
SHIM_GETSET_REFUSED(SetUInt32, fmi3UInt32, const)

SHIM_REFUSED(GetBinary, NO_VARIABLES,
             (fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, size_t valueSizes[],
              fmi3Binary values[], size_t nValues))

SHIM_REFUSED(SetBinary, NO_VARIABLES,
             (fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const size_t valueSizes[],
              const fmi3Binary values[], size_t nValues))

SHIM_REFUSED(GetClock, NO_VARIABLES,
             (fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3Clock values[]))

SHIM_REFUSED(SetClock, NO_VARIABLES,
             (fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3Clock values[]))

/* -- variable dependencies and derivatives ------------------------------- */

SHIM_REFUSED(GetNumberOfVariableDependencies, "no dependency information",
             (fmi3Instance c, fmi3ValueReference vr, size_t* nDependencies))

SHIM_REFUSED(GetVariableDependencies, "no dependency information",
             (fmi3Instance c, fmi3ValueReference dependent, size_t elementIndicesOfDependent[],
              fmi3ValueReference independents[], size_t elementIndicesOfIndependents[],
              fmi3DependencyKind dependencyKinds[], size_t nDependencies))

SHIM_REFUSED(GetDirectionalDerivative, "providesDirectionalDerivatives = false",
             (fmi3Instance c, const fmi3ValueReference u[], size_t nu, const fmi3ValueReference k[],
              size_t nk, const fmi3Float64 seed[], size_t nSeed, fmi3Float64 sensitivity[],
              size_t nSensitivity))

SHIM_REFUSED(GetAdjointDerivative, "providesAdjointDerivatives = false",
             (fmi3Instance c, const fmi3ValueReference u[], size_t nu, const fmi3ValueReference k[],
              size_t nk, const fmi3Float64 seed[], size_t nSeed, fmi3Float64 sensitivity[],
              size_t nSensitivity))

SHIM_REFUSED(GetOutputDerivatives, "maxOutputDerivativeOrder = 0",
             (fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, const fmi3Int32 orders[],
              fmi3Float64 values[], size_t nValues))

/* -- FMU states ------------------------------------------------------------ */

/* pythonfmu3's state is a bare Python object: wrapped with a magic number so that a foreign
 * pointer is refused instead of being handed to Python. */
typedef struct {
    unsigned magic;
    fmi3FMUState inner;
} ShimState;

#define SHIM_STATE_MAGIC 0x54565333u /* "TVS3" */

SHIM_LOCAL ShimState* as_state(fmi3FMUState state)
{
    ShimState* w = (ShimState*)state;
    return (w != NULL && w->magic == SHIM_STATE_MAGIC) ? w : NULL;
}

/* Put the inner state `inner` into *state, in the wrapper `w` (its old inner state freed) or,
 * when w is NULL, in a new one; returns `status`, or fmi3Error (inner freed) without memory. */
SHIM_LOCAL fmi3Status store_state(ShimInstance* s, ShimState* w, fmi3FMUState inner,
                                  fmi3FMUState* state, fmi3Status status)
{
    if (w != NULL) {
        fmi3FMUState old = w->inner;
        g_inner.FreeFMUState(s->inner, &old);
    } else {
        w = (ShimState*)calloc(1, sizeof *w);
        if (w == NULL) {
            g_inner.FreeFMUState(s->inner, &inner);
            return fmi3Error;
        }
        w->magic = SHIM_STATE_MAGIC;
    }
    w->inner = inner;
    *state = w;
    return status;
}

SHIM_EXPORT fmi3Status fmi3GetFMUState(fmi3Instance c, fmi3FMUState* state)
{
    fmi3FMUState inner = NULL;
    fmi3Status status;
    SHIM_BEGIN(c, "fmi3GetFMUState")
    if (state == NULL) {
        shim_log(s, fmi3Error, SHIM_CATEGORY_ERROR, "fmi3GetFMUState: FMUState is NULL");
        return fmi3Error;
    }
    if (*state != NULL && as_state(*state) == NULL) {
        shim_log(s, fmi3Error, SHIM_CATEGORY_ERROR, "fmi3GetFMUState: not a state of this FMU");
        return fmi3Error;
    }
    status = finish(s, g_inner.GetFMUState(s->inner, &inner));
    if (status_rank(status) > status_rank(fmi3Warning)) {
        return status;
    }
    /* FMI: a state passed in is overwritten */
    return store_state(s, as_state(*state), inner, state, status);
}

SHIM_EXPORT fmi3Status fmi3SetFMUState(fmi3Instance c, fmi3FMUState state)
{
    ShimState* w;
    SHIM_BEGIN(c, "fmi3SetFMUState")
    w = as_state(state);
    if (w == NULL) {
        shim_log(s, fmi3Error, SHIM_CATEGORY_ERROR, "fmi3SetFMUState: not a state of this FMU");
        return fmi3Error;
    }
    return finish(s, g_inner.SetFMUState(s->inner, w->inner));
}

SHIM_EXPORT fmi3Status fmi3FreeFMUState(fmi3Instance c, fmi3FMUState* state)
{
    ShimState* w;
    fmi3Status status;
    SHIM_BEGIN(c, "fmi3FreeFMUState")
    if (state == NULL || *state == NULL) {
        return fmi3OK;
    }
    w = as_state(*state);
    if (w == NULL) {
        shim_log(s, fmi3Error, SHIM_CATEGORY_ERROR, "fmi3FreeFMUState: not a state of this FMU");
        return fmi3Error;
    }
    status = finish(s, g_inner.FreeFMUState(s->inner, &w->inner));
    w->magic = 0;
    free(w);
    *state = NULL;
    return status;
}

SHIM_EXPORT fmi3Status fmi3SerializedFMUStateSize(fmi3Instance c, fmi3FMUState state, size_t* size)
{
    ShimState* w;
    SHIM_BEGIN(c, "fmi3SerializedFMUStateSize")
    w = as_state(state);
    if (w == NULL || size == NULL) {
        shim_log(s, fmi3Error, SHIM_CATEGORY_ERROR, "fmi3SerializedFMUStateSize: bad arguments");
        return fmi3Error;
    }
    return finish(s, g_inner.SerializedFMUStateSize(s->inner, w->inner, size));
}

SHIM_EXPORT fmi3Status fmi3SerializeFMUState(fmi3Instance c, fmi3FMUState state,
                                             fmi3Byte serializedState[], size_t size)
{
    ShimState* w;
    size_t needed = 0;
    fmi3Status status;
    SHIM_BEGIN(c, "fmi3SerializeFMUState")
    w = as_state(state);
    if (w == NULL || serializedState == NULL) {
        shim_log(s, fmi3Error, SHIM_CATEGORY_ERROR, "fmi3SerializeFMUState: bad arguments");
        return fmi3Error;
    }
    /* pythonfmu3 copies `size` bytes from a buffer of its own length: check it first */
    status = finish(s, g_inner.SerializedFMUStateSize(s->inner, w->inner, &needed));
    if (status_rank(status) > status_rank(fmi3Warning)) {
        return status;
    }
    if (size != needed) {
        shim_log(s, fmi3Error, SHIM_CATEGORY_ERROR,
                 "fmi3SerializeFMUState: size = %zu, but the state needs %zu bytes", size, needed);
        return fmi3Error;
    }
    return finish(s, g_inner.SerializeFMUState(s->inner, w->inner, serializedState, size));
}

SHIM_EXPORT fmi3Status fmi3DeserializeFMUState(fmi3Instance c, const fmi3Byte serializedState[],
                                               size_t size, fmi3FMUState* state)
{
    fmi3FMUState inner = NULL;
    fmi3Status status;
    SHIM_BEGIN(c, "fmi3DeserializeFMUState")
    if (serializedState == NULL || size == 0 || state == NULL) {
        shim_log(s, fmi3Error, SHIM_CATEGORY_ERROR, "fmi3DeserializeFMUState: bad arguments");
        return fmi3Error;
    }
    status = finish(s, g_inner.DeserializeFMUState(s->inner, serializedState, size, &inner));
    if (status_rank(status) > status_rank(fmi3Warning)) {
        return status;
    }
    return store_state(s, NULL, inner, state, status);
}

/* -- configuration, clocks, discrete states: not in this FMU --------------- */

SHIM_REFUSED(EnterConfigurationMode, "it has no structural parameters", (fmi3Instance c))

SHIM_REFUSED(ExitConfigurationMode, "it has no structural parameters", (fmi3Instance c))

SHIM_REFUSED(GetIntervalDecimal, NO_CLOCKS,
             (fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3Float64 intervals[],
              fmi3IntervalQualifier qualifiers[]))

SHIM_REFUSED(GetIntervalFraction, NO_CLOCKS,
             (fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3UInt64 counters[],
              fmi3UInt64 resolutions[], fmi3IntervalQualifier qualifiers[]))

SHIM_REFUSED(GetShiftDecimal, NO_CLOCKS,
             (fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3Float64 shifts[]))

SHIM_REFUSED(GetShiftFraction, NO_CLOCKS,
             (fmi3Instance c, const fmi3ValueReference vr[], size_t nvr, fmi3UInt64 counters[],
              fmi3UInt64 resolutions[]))

SHIM_REFUSED(SetIntervalDecimal, NO_CLOCKS,
             (fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
              const fmi3Float64 intervals[]))

SHIM_REFUSED(SetIntervalFraction, NO_CLOCKS,
             (fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
              const fmi3UInt64 counters[], const fmi3UInt64 resolutions[]))

SHIM_REFUSED(SetShiftDecimal, NO_CLOCKS,
             (fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
              const fmi3Float64 shifts[]))

SHIM_REFUSED(SetShiftFraction, NO_CLOCKS,
             (fmi3Instance c, const fmi3ValueReference vr[], size_t nvr,
              const fmi3UInt64 counters[], const fmi3UInt64 resolutions[]))

SHIM_REFUSED(EvaluateDiscreteStates, NO_EVENT_MODE, (fmi3Instance c))

SHIM_REFUSED(UpdateDiscreteStates, NO_EVENT_MODE,
             (fmi3Instance c, fmi3Boolean* discreteStatesNeedUpdate,
              fmi3Boolean* terminateSimulation, fmi3Boolean* nominalsOfContinuousStatesChanged,
              fmi3Boolean* valuesOfContinuousStatesChanged, fmi3Boolean* nextEventTimeDefined,
              fmi3Float64* nextEventTime))

/* -- Model Exchange and Scheduled Execution: not in this FMU --------------- */

SHIM_REFUSED(EnterContinuousTimeMode, NO_ME, (fmi3Instance c))

SHIM_REFUSED(CompletedIntegratorStep, NO_ME,
             (fmi3Instance c, fmi3Boolean noSetFMUState, fmi3Boolean* enterEventMode,
              fmi3Boolean* terminateSimulation))

SHIM_REFUSED(SetTime, NO_ME, (fmi3Instance c, fmi3Float64 time))

SHIM_REFUSED(SetContinuousStates, NO_ME, (fmi3Instance c, const fmi3Float64 x[], size_t nx))

SHIM_REFUSED(GetContinuousStateDerivatives, NO_ME, (fmi3Instance c, fmi3Float64 dx[], size_t nx))

SHIM_REFUSED(GetEventIndicators, NO_ME, (fmi3Instance c, fmi3Float64 z[], size_t nz))

SHIM_REFUSED(GetContinuousStates, NO_ME, (fmi3Instance c, fmi3Float64 x[], size_t nx))

SHIM_REFUSED(GetNominalsOfContinuousStates, NO_ME, (fmi3Instance c, fmi3Float64 n[], size_t nx))

SHIM_REFUSED(GetNumberOfEventIndicators, NO_ME, (fmi3Instance c, size_t* nz))

SHIM_REFUSED(GetNumberOfContinuousStates, NO_ME, (fmi3Instance c, size_t* nx))

SHIM_REFUSED(ActivateModelPartition, "it implements Co-Simulation only",
             (fmi3Instance c, fmi3ValueReference clockReference, fmi3Float64 activationTime))

/* -- Co-Simulation --------------------------------------------------------- */

SHIM_EXPORT fmi3Status fmi3EnterStepMode(fmi3Instance c)
{
    /* only meaningful after event mode, which this FMU does not have; harmless, so forwarded */
    SHIM_FORWARD(c, "fmi3EnterStepMode", g_inner.EnterStepMode(s->inner));
}

SHIM_EXPORT fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 currentCommunicationPoint,
                                  fmi3Float64 communicationStepSize,
                                  fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                  fmi3Boolean* eventHandlingNeeded,
                                  fmi3Boolean* terminateSimulation, fmi3Boolean* earlyReturn,
                                  fmi3Float64* lastSuccessfulTime)
{
    fmi3Boolean event = fmi3False, terminate = fmi3False, early = fmi3False;
    fmi3Float64 last = currentCommunicationPoint;
    fmi3Float64 end = currentCommunicationPoint + communicationStepSize;
    fmi3Status status;

    if (eventHandlingNeeded != NULL) *eventHandlingNeeded = fmi3False;
    if (terminateSimulation != NULL) *terminateSimulation = fmi3False;
    if (earlyReturn != NULL) *earlyReturn = fmi3False;
    if (lastSuccessfulTime != NULL) *lastSuccessfulTime = currentCommunicationPoint;
    {
        SHIM_BEGIN(c, "fmi3DoStep")
        status = finish(s, g_inner.DoStep(s->inner, currentCommunicationPoint,
                                          communicationStepSize, noSetFMUStatePriorToCurrentPoint,
                                          &event, &terminate, &early, &last));
        if (status_rank(status) >= status_rank(fmi3Error)) {
            last = currentCommunicationPoint; /* nothing was done */
        } else {
            /* Discard: a step after the stop, nothing done; the FMU's time is the stop's */
            const int discarded = status == fmi3Discard;
            last = discarded ? currentCommunicationPoint : end;
#ifdef SHIM_STOP_TIME_VR
            if (terminate) {
                const fmi3ValueReference vr = (fmi3ValueReference)(SHIM_STOP_TIME_VR);
                fmi3Float64 stop = NAN;
                fmi3Status worst = s->worst;
                if (g_inner.GetFloat64(s->inner, &vr, 1, &stop, 1) == fmi3OK && isfinite(stop)
                    && (discarded || stop >= currentCommunicationPoint) && stop <= end) {
                    last = stop;
                }
                s->worst = worst;
            }
#endif
            early = terminate && !discarded && s->earlyReturnAllowed && last < end;
        }
        if (terminateSimulation != NULL) *terminateSimulation = terminate;
        if (earlyReturn != NULL) *earlyReturn = early;
        if (lastSuccessfulTime != NULL) *lastSuccessfulTime = last;
        return status;
    }
}
