/*
 * fmi2_shim.c - FMI 2.0 Co-Simulation status shim around pythonfmu's binary.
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
 * released its Python objects): the shim never calls it again.
 *
 * C hosts without libpython: before loading the inner binary, if
 * Py_IsInitialized is not visible globally, the shim loads (RTLD_GLOBAL) the
 * library named by $TAV_LIBPYTHON, else the path on the first line of
 * libpython.txt next to the shim.
 *
 * Build: cc -std=c99 -O2 -shared -fPIC -o <id>.so fmi2_shim.c -ldl
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <limits.h>
#include <pthread.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define SHIM_EXPORT __attribute__((visibility("default")))
#define SHIM_LOCAL static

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

typedef struct {
    fmi2Status (*SetDebugLogging)(fmi2Component, fmi2Boolean, size_t, const fmi2String[]);
    fmi2Component (*Instantiate)(fmi2String, fmi2Type, fmi2String, fmi2String,
                                 const fmi2CallbackFunctions*, fmi2Boolean, fmi2Boolean);
    void (*FreeInstance)(fmi2Component);
    fmi2Status (*SetupExperiment)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real);
    fmi2Status (*EnterInitializationMode)(fmi2Component);
    fmi2Status (*ExitInitializationMode)(fmi2Component);
    fmi2Status (*Terminate)(fmi2Component);
    fmi2Status (*Reset)(fmi2Component);
    fmi2Status (*GetReal)(fmi2Component, const fmi2ValueReference[], size_t, fmi2Real[]);
    fmi2Status (*GetInteger)(fmi2Component, const fmi2ValueReference[], size_t, fmi2Integer[]);
    fmi2Status (*GetBoolean)(fmi2Component, const fmi2ValueReference[], size_t, fmi2Boolean[]);
    fmi2Status (*GetString)(fmi2Component, const fmi2ValueReference[], size_t, fmi2String[]);
    fmi2Status (*SetReal)(fmi2Component, const fmi2ValueReference[], size_t, const fmi2Real[]);
    fmi2Status (*SetInteger)(fmi2Component, const fmi2ValueReference[], size_t, const fmi2Integer[]);
    fmi2Status (*SetBoolean)(fmi2Component, const fmi2ValueReference[], size_t, const fmi2Boolean[]);
    fmi2Status (*SetString)(fmi2Component, const fmi2ValueReference[], size_t, const fmi2String[]);
    fmi2Status (*GetFMUstate)(fmi2Component, fmi2FMUstate*);
    fmi2Status (*SetFMUstate)(fmi2Component, fmi2FMUstate);
    fmi2Status (*FreeFMUstate)(fmi2Component, fmi2FMUstate*);
    fmi2Status (*SerializedFMUstateSize)(fmi2Component, fmi2FMUstate, size_t*);
    fmi2Status (*SerializeFMUstate)(fmi2Component, fmi2FMUstate, fmi2Byte[], size_t);
    fmi2Status (*DeSerializeFMUstate)(fmi2Component, const fmi2Byte[], size_t, fmi2FMUstate*);
    fmi2Status (*GetDirectionalDerivative)(fmi2Component, const fmi2ValueReference[], size_t,
                                           const fmi2ValueReference[], size_t,
                                           const fmi2Real[], fmi2Real[]);
    fmi2Status (*SetRealInputDerivatives)(fmi2Component, const fmi2ValueReference[], size_t,
                                          const fmi2Integer[], const fmi2Real[]);
    fmi2Status (*GetRealOutputDerivatives)(fmi2Component, const fmi2ValueReference[], size_t,
                                           const fmi2Integer[], fmi2Real[]);
    fmi2Status (*DoStep)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);
    fmi2Status (*CancelStep)(fmi2Component);
    fmi2Status (*GetStatus)(fmi2Component, const fmi2StatusKind, fmi2Status*);
    fmi2Status (*GetRealStatus)(fmi2Component, const fmi2StatusKind, fmi2Real*);
    fmi2Status (*GetIntegerStatus)(fmi2Component, const fmi2StatusKind, fmi2Integer*);
    fmi2Status (*GetBooleanStatus)(fmi2Component, const fmi2StatusKind, fmi2Boolean*);
    fmi2Status (*GetStringStatus)(fmi2Component, const fmi2StatusKind, fmi2String*);
} InnerApi;

#define INNER_LIBRARY_NAME "pythonfmu-export.so"
#define LIBPYTHON_TXT "libpython.txt"
#define LIBPYTHON_ENV "TAV_LIBPYTHON"
#define SHIM_CATEGORY_ERROR "logStatusError"
#define SHIM_CATEGORY_FATAL "logStatusFatal"

SHIM_LOCAL pthread_mutex_t g_lock = PTHREAD_MUTEX_INITIALIZER;
SHIM_LOCAL int g_loaded = 0;
SHIM_LOCAL void* g_inner_handle = NULL; /* never dlclose()d: Python lives in there */
SHIM_LOCAL void (*g_finalize_inner)(void) = NULL;

/* pythonfmu's binary resets its static shared_ptr `pyState` in a library destructor that, for a
 * library still loaded at exit, runs after the C++ static destructors have already freed that
 * pointer's control block: a use-after-free (valgrind: "Invalid read ... in
 * finalizePythonInterpreter") that corrupted the heap and aborted Python hosts at exit
 * ("corrupted double-linked list") once two pythonfmu FMUs had run in one process. We reset it
 * first, from a handler that runs when this shim is unloaded or the process exits, before the
 * inner's static destructors (registered earlier, so run later): they then find it empty. */
SHIM_LOCAL void finalize_inner(void)
{
    if (g_finalize_inner != NULL) {
        g_finalize_inner();
    }
}
SHIM_LOCAL InnerApi g_inner;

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
} ShimInstance;

/* Rank in the order OK < Warning < Discard < Error < Fatal.  Pending is not a
 * failure; it ranks with Warning.  Unknown values count as Error. */
SHIM_LOCAL int status_rank(fmi2Status s)
{
    switch (s) {
    case fmi2OK: return 0;
    case fmi2Warning: return 1;
    case fmi2Pending: return 1;
    case fmi2Discard: return 2;
    case fmi2Error: return 3;
    case fmi2Fatal: return 4;
    default: return 3;
    }
}

SHIM_LOCAL fmi2Status normalize_status(fmi2Status s)
{
    if ((int)s < (int)fmi2OK || (int)s > (int)fmi2Pending) {
        return fmi2Error;
    }
    return s;
}

SHIM_LOCAL fmi2Status worse_status(fmi2Status a, fmi2Status b)
{
    a = normalize_status(a);
    b = normalize_status(b);
    return status_rank(b) > status_rank(a) ? b : a;
}

SHIM_LOCAL const char* default_category(fmi2Status s)
{
    switch (s) {
    case fmi2Warning: return "logStatusWarning";
    case fmi2Discard: return "logStatusDiscard";
    case fmi2Error: return "logStatusError";
    case fmi2Fatal: return "logStatusFatal";
    default: return "logAll";
    }
}

SHIM_LOCAL int category_passes(const ShimInstance* s, const char* category)
{
    size_t i;
    if (s->nCategories == 0) {
        return 1;
    }
    for (i = 0; i < s->nCategories; ++i) {
        if (strcmp(s->categories[i], "logAll") == 0) {
            return 1;
        }
        if (category != NULL && strcmp(s->categories[i], category) == 0) {
            return 1;
        }
    }
    return 0;
}

/* Forward one message to the master if the contract says so.  The text is
 * passed as ("%s", message): it may contain '%'. */
SHIM_LOCAL void forward_message(const ShimInstance* s, fmi2Status status,
                                const char* category, const char* message)
{
    int always;
    if (s == NULL || s->master.logger == NULL) {
        return;
    }
    status = normalize_status(status);
    if (category == NULL || category[0] == '\0') {
        category = default_category(status);
    }
    always = status_rank(status) >= status_rank(fmi2Error);
    if (!always && !(s->loggingOn && category_passes(s, category))) {
        return;
    }
    s->master.logger(s->master.componentEnvironment,
                     s->instanceName != NULL ? s->instanceName : "",
                     status, category, "%s", message != NULL ? message : "");
}

/* The shim's own messages (printf-style, formatted here). */
SHIM_LOCAL void shim_log(const ShimInstance* s, fmi2Status status, const char* category,
                         const char* fmt, ...)
{
    char buf[2048];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    forward_message(s, status, category, buf);
}

/* Logger handed to the inner binary.  pythonfmu passes the message as the
 * format argument without variadic arguments, so `message` is the text. */
SHIM_LOCAL void shim_logger(fmi2ComponentEnvironment env, fmi2String instanceName,
                            fmi2Status status, fmi2String category, fmi2String message, ...)
{
    ShimInstance* s = (ShimInstance*)env;
    (void)instanceName;
    if (s == NULL) {
        return;
    }
    status = normalize_status(status);
    s->worst = worse_status(s->worst, status);
    if (status == fmi2Fatal) {
        s->dead = 1;
    }
    forward_message(s, status, category, message);
}

/* ---------------------------------------------------------------------- */
/* Loading libpython and the inner binary                                  */
/* ---------------------------------------------------------------------- */

/* Directory of this shared library (no trailing slash). */
SHIM_LOCAL int own_directory(char* out, size_t size)
{
    Dl_info info;
    fmi2CallbackLogger fn = shim_logger;
    void* self = NULL;
    char resolved[PATH_MAX];
    const char* path;
    const char* slash;
    size_t len;

    memset(&info, 0, sizeof info);
    /* any function of this library will do; memcpy avoids the ISO C
     * function-to-object pointer cast */
    memcpy(&self, &fn, sizeof self);
    if (dladdr(self, &info) == 0 || info.dli_fname == NULL) {
        return -1;
    }
    path = info.dli_fname;
    if (realpath(path, resolved) != NULL) {
        path = resolved;
    }
    slash = strrchr(path, '/');
    if (slash == NULL) {
        if (size < 2) return -1;
        strcpy(out, ".");
        return 0;
    }
    len = (size_t)(slash - path);
    if (len == 0) {
        len = 1; /* library in "/" */
    }
    if (len + 1 > size) {
        return -1;
    }
    memcpy(out, path, len);
    out[len] = '\0';
    return 0;
}

SHIM_LOCAL void trim(char* str)
{
    size_t n = strlen(str);
    while (n > 0 && (str[n - 1] == '\n' || str[n - 1] == '\r' || str[n - 1] == ' ' || str[n - 1] == '\t')) {
        str[--n] = '\0';
    }
}

/* dlopen(RTLD_GLOBAL) one libpython candidate; on failure append the reason
 * to `tried`.  Returns 0 when the Python C API is then globally visible. */
SHIM_LOCAL int try_libpython(const char* path, char* tried, size_t size)
{
    size_t used = strlen(tried);
    void* h = dlopen(path, RTLD_NOW | RTLD_GLOBAL);
    if (h == NULL) {
        const char* err = dlerror();
        snprintf(tried + used, size - used, " [%s: %s]", path, err != NULL ? err : "cannot load");
        return -1;
    }
    if (dlsym(RTLD_DEFAULT, "Py_IsInitialized") == NULL) {
        snprintf(tried + used, size - used, " [%s: no Py_IsInitialized]", path);
        return -1;
    }
    return 0;
}

/* Make the Python C API globally visible (needed by pythonfmu-export.so,
 * which does not link libpython).  Returns 0 on success. */
SHIM_LOCAL int ensure_libpython(const ShimInstance* s, const char* dir)
{
    char tried[3 * PATH_MAX + 256];
    const char* env;
    char txt_path[PATH_MAX + 32];
    char line[PATH_MAX + 2];
    FILE* f;

    if (dlsym(RTLD_DEFAULT, "Py_IsInitialized") != NULL) {
        return 0; /* host already provides libpython (e.g. a Python master) */
    }
    tried[0] = '\0';

    env = getenv(LIBPYTHON_ENV);
    if (env != NULL && env[0] != '\0') {
        if (try_libpython(env, tried, sizeof tried) == 0) {
            return 0;
        }
    } else {
        snprintf(tried + strlen(tried), sizeof tried - strlen(tried), " [%s: not set]", LIBPYTHON_ENV);
    }

    snprintf(txt_path, sizeof txt_path, "%s/%s", dir, LIBPYTHON_TXT);
    f = fopen(txt_path, "r");
    if (f != NULL) {
        if (fgets(line, sizeof line, f) != NULL) {
            trim(line);
            if (line[0] != '\0') {
                if (try_libpython(line, tried, sizeof tried) == 0) {
                    fclose(f);
                    return 0;
                }
            }
        }
        fclose(f);
    } else {
        snprintf(tried + strlen(tried), sizeof tried - strlen(tried), " [%s: missing]", txt_path);
    }

    shim_log(s, fmi2Fatal, SHIM_CATEGORY_FATAL,
             "libpython not found: set TAV_LIBPYTHON=/path/libpython3.X.so or LD_PRELOAD it (tried:%s)",
             tried);
    return -1;
}

#define LOAD_SYM(field, name)                                                       \
    do {                                                                            \
        void* sym_ = dlsym(handle, name);                                           \
        if (sym_ == NULL) {                                                         \
            missing = name;                                                         \
            goto fail;                                                              \
        }                                                                           \
        memcpy(&api.field, &sym_, sizeof sym_);                                     \
    } while (0)

SHIM_LOCAL int load_inner(const ShimInstance* s)
{
    char dir[PATH_MAX];
    char path[PATH_MAX + 32];
    void* handle;
    InnerApi api;
    const char* missing = NULL;
    int rc = -1;

    pthread_mutex_lock(&g_lock);
    if (g_loaded) {
        pthread_mutex_unlock(&g_lock);
        return 0;
    }
    if (own_directory(dir, sizeof dir) != 0) {
        shim_log(s, fmi2Fatal, SHIM_CATEGORY_FATAL, "fmi2 shim: cannot determine its own directory");
        goto out;
    }
    if (ensure_libpython(s, dir) != 0) {
        goto out;
    }
    snprintf(path, sizeof path, "%s/%s", dir, INNER_LIBRARY_NAME);
    handle = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (handle == NULL) {
        const char* err = dlerror();
        shim_log(s, fmi2Fatal, SHIM_CATEGORY_FATAL, "fmi2 shim: cannot load %s: %s",
                 path, err != NULL ? err : "unknown error");
        goto out;
    }
    memset(&api, 0, sizeof api);
    LOAD_SYM(SetDebugLogging, "fmi2SetDebugLogging");
    LOAD_SYM(Instantiate, "fmi2Instantiate");
    LOAD_SYM(FreeInstance, "fmi2FreeInstance");
    LOAD_SYM(SetupExperiment, "fmi2SetupExperiment");
    LOAD_SYM(EnterInitializationMode, "fmi2EnterInitializationMode");
    LOAD_SYM(ExitInitializationMode, "fmi2ExitInitializationMode");
    LOAD_SYM(Terminate, "fmi2Terminate");
    LOAD_SYM(Reset, "fmi2Reset");
    LOAD_SYM(GetReal, "fmi2GetReal");
    LOAD_SYM(GetInteger, "fmi2GetInteger");
    LOAD_SYM(GetBoolean, "fmi2GetBoolean");
    LOAD_SYM(GetString, "fmi2GetString");
    LOAD_SYM(SetReal, "fmi2SetReal");
    LOAD_SYM(SetInteger, "fmi2SetInteger");
    LOAD_SYM(SetBoolean, "fmi2SetBoolean");
    LOAD_SYM(SetString, "fmi2SetString");
    LOAD_SYM(GetFMUstate, "fmi2GetFMUstate");
    LOAD_SYM(SetFMUstate, "fmi2SetFMUstate");
    LOAD_SYM(FreeFMUstate, "fmi2FreeFMUstate");
    LOAD_SYM(SerializedFMUstateSize, "fmi2SerializedFMUstateSize");
    LOAD_SYM(SerializeFMUstate, "fmi2SerializeFMUstate");
    LOAD_SYM(DeSerializeFMUstate, "fmi2DeSerializeFMUstate");
    LOAD_SYM(GetDirectionalDerivative, "fmi2GetDirectionalDerivative");
    LOAD_SYM(SetRealInputDerivatives, "fmi2SetRealInputDerivatives");
    LOAD_SYM(GetRealOutputDerivatives, "fmi2GetRealOutputDerivatives");
    LOAD_SYM(DoStep, "fmi2DoStep");
    LOAD_SYM(CancelStep, "fmi2CancelStep");
    LOAD_SYM(GetStatus, "fmi2GetStatus");
    LOAD_SYM(GetRealStatus, "fmi2GetRealStatus");
    LOAD_SYM(GetIntegerStatus, "fmi2GetIntegerStatus");
    LOAD_SYM(GetBooleanStatus, "fmi2GetBooleanStatus");
    LOAD_SYM(GetStringStatus, "fmi2GetStringStatus");
    g_inner = api;
    g_inner_handle = handle;
    g_loaded = 1;
    {
        void* fin = dlsym(handle, "finalizePythonInterpreter");
        if (fin != NULL) {
            memcpy(&g_finalize_inner, &fin, sizeof fin);
            atexit(finalize_inner);
        }
    }
    rc = 0;
    goto out;
fail:
    shim_log(s, fmi2Fatal, SHIM_CATEGORY_FATAL, "fmi2 shim: %s does not export %s", path, missing);
    dlclose(handle);
out:
    pthread_mutex_unlock(&g_lock);
    return rc;
}

/* ---------------------------------------------------------------------- */
/* Call bracketing                                                         */
/* ---------------------------------------------------------------------- */

SHIM_LOCAL void log_unusable(const ShimInstance* s, const char* function)
{
    shim_log(s, fmi2Error, SHIM_CATEGORY_ERROR,
             "%s: instance is unusable after a fatal error", function);
}

SHIM_LOCAL fmi2Status finish(ShimInstance* s, fmi2Status status)
{
    fmi2Status result = worse_status(normalize_status(status), s->worst);
    if (result == fmi2Fatal) {
        s->dead = 1;
    }
    return result;
}

/* Opening of every forwarded call: NULL check, dead check, reset `worst`. */
#define SHIM_BEGIN(c, fname, deadStatus)                                            \
    ShimInstance* s = (ShimInstance*)(c);                                           \
    if (s == NULL || s->magic != SHIM_MAGIC) {                                      \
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

SHIM_LOCAL void free_categories(ShimInstance* s)
{
    size_t i;
    for (i = 0; i < s->nCategories; ++i) {
        free(s->categories[i]);
    }
    free(s->categories);
    s->categories = NULL;
    s->nCategories = 0;
}

SHIM_LOCAL void free_wrapper(ShimInstance* s)
{
    free_categories(s);
    free(s->instanceName);
    s->magic = 0;
    free(s);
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
    if (s->inner == NULL) {
        free_wrapper(s);
        return NULL;
    }
    if (s->worst == fmi2Fatal) {
        s->dead = 1;
    }
    return s;
}

SHIM_EXPORT void fmi2FreeInstance(fmi2Component c)
{
    ShimInstance* s = (ShimInstance*)c;
    if (s == NULL || s->magic != SHIM_MAGIC) {
        return;
    }
    if (s->inner != NULL && !s->dead) {
        s->worst = fmi2OK;
        g_inner.FreeInstance(s->inner);
    }
    /* A dead inner instance is deliberately leaked: after a Python exception
     * pythonfmu has already released its Python objects without clearing the
     * pointers, and its destructor would release them a second time. */
    s->inner = NULL;
    free_wrapper(s);
}

SHIM_EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn,
                                           size_t nCategories, const fmi2String categories[])
{
    size_t i;
    char** copy = NULL;
    SHIM_BEGIN(c, "fmi2SetDebugLogging", fmi2Error);

    if (loggingOn && nCategories > 0) {
        if (categories == NULL) {
            shim_log(s, fmi2Error, SHIM_CATEGORY_ERROR,
                     "fmi2SetDebugLogging: nCategories > 0 but categories is NULL");
            return fmi2Error;
        }
        copy = (char**)calloc(nCategories, sizeof *copy);
        if (copy == NULL) {
            return fmi2Error;
        }
        for (i = 0; i < nCategories; ++i) {
            copy[i] = strdup(categories[i] != NULL ? categories[i] : "");
            if (copy[i] == NULL) {
                while (i > 0) free(copy[--i]);
                free(copy);
                return fmi2Error;
            }
        }
    }
    free_categories(s);
    s->loggingOn = loggingOn ? fmi2True : fmi2False;
    s->categories = copy;
    s->nCategories = copy != NULL ? nCategories : 0;
    /* the inner keeps logging everything; the shim filters */
    return finish(s, g_inner.SetDebugLogging(s->inner, fmi2True, 0, NULL));
}

SHIM_EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined,
                                           fmi2Real tolerance, fmi2Real startTime,
                                           fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    SHIM_FORWARD(c, "fmi2SetupExperiment", fmi2Error,
                 g_inner.SetupExperiment(s->inner, toleranceDefined, tolerance, startTime,
                                         stopTimeDefined, stopTime));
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

/* FMU states: pythonfmu's state object wrapped with the shim's own `terminated` flag, which
 * pythonfmu cannot report, so that a master rolling back past a stop sees the FMU alive again
 * (and one restoring a stopped state sees it stopped). Serialised as one flag byte followed by
 * pythonfmu's bytes. */
typedef struct {
    unsigned magic;
    fmi2FMUstate inner;
    int terminated;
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
    fmi2Status inner;
    SHIM_BEGIN(c, "fmi2DoStep", fmi2Fatal);
    inner = g_inner.DoStep(s->inner, currentCommunicationPoint, communicationStepSize,
                           noSetFMUStatePriorToCurrentPoint);
    /* pythonfmu answers fmi2Discard exactly when do_step() returned False,
     * i.e. the slave wants to terminate (fmi2GetBooleanStatus(fmi2Terminated)). */
    s->terminated = (inner == fmi2Discard);
    return finish(s, inner);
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
    SHIM_FORWARD(c, "fmi2GetRealStatus", fmi2Error, g_inner.GetRealStatus(s->inner, kind, value));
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
