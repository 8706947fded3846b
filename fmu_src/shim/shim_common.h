/*
 * shim_common.h - what the FMI 2.0 and FMI 3.0 status shims (shim_fmi2.c, shim_fmi3.c) share:
 * status ranking, the log filter and the worst-status tracking, loading the inner (pythonfmu /
 * pythonfmu3) binary once libpython.c's loader has made the Python C API visible, and the
 * instance bookkeeping.  Everything here is static; each shim #includes this file once, after
 * it has declared its FMI types and:
 *
 *   SHIM_FMI_PREFIX                      fmi2 or fmi3: the header uses <prefix>Status,
 *                                        <prefix>Boolean, <prefix>OK ... <prefix>Fatal,
 *                                        <prefix>True, <prefix>False, "<prefix>Name"
 *   SHIM_LAST_STATUS                     the highest valid status
 *   SHIM_PENDING (optional)              a status that is no failure (ranked as Warning)
 *   INNER_LIBRARY_NAME                   file name of the inner binary, next to the shim
 *   SHIM_INNER_FUNCTIONS(X)              X(return type, Name, (parameter types)) for each inner
 *                                        function the shim calls, SHIM_FMI "Name" in the binary
 *   ShimInstance, SHIM_MAGIC             the wrapper instance, with at least the members magic,
 *                                        inner, loggingOn, nCategories, categories, worst, dead
 *
 * and it defines, after the #include, to_master() and free_wrapper() (declared below).
 * The file sits next to the shims: `cc ... shim_fmi2.c libpython.c` finds it without -I.
 *
 * Compiler definitions (-D) that tavtools/shim.py passes, besides libpython.h's:
 *   SHIM_WARNINGS_ARE_NOTES 1            (optional) a logged Warning does not raise the return
 *                                        status (see counted())
 */
#ifndef TAV_SHIM_COMMON_H
#define TAV_SHIM_COMMON_H

#include <dlfcn.h>
#include <limits.h>
#include <pthread.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "libpython.h"

#define SHIM_CAT_(a, b) a##b
#define SHIM_CAT(a, b) SHIM_CAT_(a, b)
#define SHIM_STR_(a) #a
#define SHIM_STR(a) SHIM_STR_(a)

typedef SHIM_CAT(SHIM_FMI_PREFIX, Status) ShimStatus;
typedef SHIM_CAT(SHIM_FMI_PREFIX, Boolean) ShimBoolean;
#define SHIM_OK SHIM_CAT(SHIM_FMI_PREFIX, OK)
#define SHIM_WARNING SHIM_CAT(SHIM_FMI_PREFIX, Warning)
#define SHIM_DISCARD SHIM_CAT(SHIM_FMI_PREFIX, Discard)
#define SHIM_ERROR SHIM_CAT(SHIM_FMI_PREFIX, Error)
#define SHIM_FATAL SHIM_CAT(SHIM_FMI_PREFIX, Fatal)
#define SHIM_TRUE SHIM_CAT(SHIM_FMI_PREFIX, True)
#define SHIM_FALSE SHIM_CAT(SHIM_FMI_PREFIX, False)
#define SHIM_FMI SHIM_STR(SHIM_FMI_PREFIX) /* "fmi2": prefix of the function names */

#define SHIM_EXPORT __attribute__((visibility("default")))
#define SHIM_LOCAL static

#define SHIM_CATEGORY_ERROR "logStatusError"
#define SHIM_CATEGORY_FATAL "logStatusFatal"

#define SHIM_INNER_FIELD(ret, name, params) ret (*name) params;
typedef struct {
    SHIM_INNER_FUNCTIONS(SHIM_INNER_FIELD)
} InnerApi;

/* Defined by each shim after the #include. */
/* Hand one message, already filtered, to the master's logger (if it has one). */
SHIM_LOCAL void to_master(const ShimInstance* s, ShimStatus status, const char* category,
                          const char* message);
/* Free the wrapper and what it owns (not the inner instance). */
SHIM_LOCAL void free_wrapper(ShimInstance* s);

SHIM_LOCAL pthread_mutex_t g_lock = PTHREAD_MUTEX_INITIALIZER;
SHIM_LOCAL int g_loaded = 0;
SHIM_LOCAL void* g_inner_handle = NULL; /* never dlclose()d: Python lives in there */
SHIM_LOCAL void (*g_finalize_inner)(void) = NULL;
SHIM_LOCAL InnerApi g_inner;

/* pythonfmu's binary (and pythonfmu3's, which has the same code) resets its static shared_ptr
 * `pyState` in a library destructor that, for a library still loaded at exit, runs after the
 * C++ static destructors have already freed that pointer's control block: a use-after-free
 * (valgrind: "Invalid read ... in finalizePythonInterpreter") that corrupted the heap and aborted
 * Python hosts at exit ("corrupted double-linked list") once two pythonfmu FMUs had run in one
 * process. We reset it first, from a handler that runs when this shim is unloaded or the process
 * exits, before the inner's static destructors (registered earlier, so run later): they then
 * find it empty. */
SHIM_LOCAL void finalize_inner(void)
{
    if (g_finalize_inner != NULL) {
        g_finalize_inner();
    }
}

/* ---------------------------------------------------------------------- */
/* Statuses and logging                                                    */
/* ---------------------------------------------------------------------- */

/* Rank in the order OK < Warning < Discard < Error < Fatal.  Pending (FMI 2.0) is not a
 * failure; it ranks with Warning.  Unknown values count as Error. */
SHIM_LOCAL int status_rank(ShimStatus s)
{
    switch (s) {
    case SHIM_OK: return 0;
    case SHIM_WARNING: return 1;
#ifdef SHIM_PENDING
    case SHIM_PENDING: return 1;
#endif
    case SHIM_DISCARD: return 2;
    case SHIM_ERROR: return 3;
    case SHIM_FATAL: return 4;
    default: return 3;
    }
}

SHIM_LOCAL ShimStatus normalize_status(ShimStatus s)
{
    if ((int)s < (int)SHIM_OK || (int)s > (int)SHIM_LAST_STATUS) {
        return SHIM_ERROR;
    }
    return s;
}

SHIM_LOCAL ShimStatus worse_status(ShimStatus a, ShimStatus b)
{
    a = normalize_status(a);
    b = normalize_status(b);
    return status_rank(b) > status_rank(a) ? b : a;
}

/* The status a logged message adds to the call's result (`worst`).  Built with
 * SHIM_WARNINGS_ARE_NOTES=1, a message of status Warning is a note: the master's logger gets it
 * with that status (when logging is on), and the function's return status is not raised by it.
 * The FMI standards keep the two apart: the logger's status is the severity of the message;
 * the return status says how the call went (a Warning return promises a logged message, not
 * the converse).  TAV.fmu is built this way, so that its model-validity note (theta beyond 0.2
 * rad) does not end a run in an importer that stops at any status above OK. */
SHIM_LOCAL ShimStatus counted(ShimStatus st)
{
#if defined(SHIM_WARNINGS_ARE_NOTES) && SHIM_WARNINGS_ARE_NOTES
    if (st == SHIM_WARNING) {
        return SHIM_OK;
    }
#endif
    return st;
}

SHIM_LOCAL const char* default_category(ShimStatus s)
{
    switch (s) {
    case SHIM_WARNING: return "logStatusWarning";
    case SHIM_DISCARD: return "logStatusDiscard";
    case SHIM_ERROR: return "logStatusError";
    case SHIM_FATAL: return "logStatusFatal";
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

/* Forward one message to the master if the contract says so: statuses >= Error always, the
 * others when the master enabled logging and the category passes its filter. */
SHIM_LOCAL void forward_message(const ShimInstance* s, ShimStatus status, const char* category,
                                const char* message)
{
    int always;
    if (s == NULL) {
        return;
    }
    status = normalize_status(status);
    if (category == NULL || category[0] == '\0') {
        category = default_category(status);
    }
    always = status_rank(status) >= status_rank(SHIM_ERROR);
    if (!always && !(s->loggingOn && category_passes(s, category))) {
        return;
    }
    to_master(s, status, category, message != NULL ? message : "");
}

/* The shim's own messages (printf-style, formatted here); they count towards `worst`. */
SHIM_LOCAL void shim_log(ShimInstance* s, ShimStatus status, const char* category,
                         const char* fmt, ...)
{
    char buf[2048];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    if (s != NULL) {
        s->worst = worse_status(s->worst, counted(status));
    }
    forward_message(s, status, category, buf);
}

/* A message of the inner binary (the body of each shim's logger callback). */
SHIM_LOCAL void inner_logged(ShimInstance* s, ShimStatus status, const char* category,
                             const char* message)
{
    if (s == NULL) {
        return;
    }
    status = normalize_status(status);
    s->worst = worse_status(s->worst, counted(status));
    if (status == SHIM_FATAL) {
        s->dead = 1;
    }
    forward_message(s, status, category, message);
}

/* ---------------------------------------------------------------------- */
/* Loading libpython and the inner binary                                  */
/* ---------------------------------------------------------------------- */

/* The loader's reports as this shim's log messages: they count towards `worst`. */
SHIM_LOCAL void libpython_reported(void* context, LibpythonSeverity severity,
                                   const char* message)
{
    ShimInstance* s = (ShimInstance*)context;
    switch (severity) {
    case LIBPYTHON_FATAL: shim_log(s, SHIM_FATAL, SHIM_CATEGORY_FATAL, "%s", message); break;
    case LIBPYTHON_WARNING: shim_log(s, SHIM_WARNING, "logStatusWarning", "%s", message); break;
    default: shim_log(s, SHIM_OK, "logAll", "%s", message); break;
    }
}

#define SHIM_LOAD_SYM(ret, name, params)                                            \
    {                                                                               \
        void* sym_ = dlsym(handle, SHIM_FMI #name);                                 \
        if (sym_ == NULL) {                                                         \
            missing = SHIM_FMI #name;                                               \
            goto fail;                                                              \
        }                                                                           \
        memcpy(&api.name, &sym_, sizeof sym_);                                      \
    }

/* Load libpython and the inner binary into g_inner, once per process (failures are logged to
 * `s` as fatal).  Returns 0 on success. */
SHIM_LOCAL int load_inner(ShimInstance* s)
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
    if (libpython_own_directory(dir, sizeof dir) != 0) {
        shim_log(s, SHIM_FATAL, SHIM_CATEGORY_FATAL, SHIM_FMI " shim: cannot determine its own directory");
        goto out;
    }
    if (libpython_load(dir, libpython_reported, s) != 0) {
        goto out;
    }
    snprintf(path, sizeof path, "%s/%s", dir, INNER_LIBRARY_NAME);
    handle = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (handle == NULL) {
        const char* err = dlerror();
        shim_log(s, SHIM_FATAL, SHIM_CATEGORY_FATAL, SHIM_FMI " shim: cannot load %s: %s",
                 path, err != NULL ? err : "unknown error");
        goto out;
    }
    memset(&api, 0, sizeof api);
    SHIM_INNER_FUNCTIONS(SHIM_LOAD_SYM)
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
    shim_log(s, SHIM_FATAL, SHIM_CATEGORY_FATAL, SHIM_FMI " shim: %s does not export %s", path, missing);
    dlclose(handle);
out:
    pthread_mutex_unlock(&g_lock);
    return rc;
}

/* ---------------------------------------------------------------------- */
/* Instances and call bracketing                                           */
/* ---------------------------------------------------------------------- */

SHIM_LOCAL ShimInstance* as_instance(void* c)
{
    ShimInstance* s = (ShimInstance*)c;
    return (s != NULL && s->magic == SHIM_MAGIC) ? s : NULL;
}

SHIM_LOCAL void log_unusable(ShimInstance* s, const char* function)
{
    shim_log(s, SHIM_ERROR, SHIM_CATEGORY_ERROR,
             "%s: instance is unusable after a fatal error", function);
}

/* Result of a forwarded call: the worse of the inner status and the worst logged during the
 * call; Fatal makes the instance dead (the inner is never called again). */
SHIM_LOCAL ShimStatus finish(ShimInstance* s, ShimStatus status)
{
    ShimStatus result = worse_status(counted(normalize_status(status)), s->worst);
    if (result == SHIM_FATAL) {
        s->dead = 1;
    }
    return result;
}

/* End of fmiXInstantiate*, after the inner's: NULL (wrapper freed) when that failed. */
SHIM_LOCAL ShimInstance* instantiated(ShimInstance* s)
{
    if (s->inner == NULL) {
        free_wrapper(s);
        return NULL;
    }
    if (s->worst == SHIM_FATAL) {
        s->dead = 1;
    }
    return s;
}

SHIM_LOCAL void free_instance(void* c)
{
    ShimInstance* s = as_instance(c);
    if (s == NULL) {
        return;
    }
    if (s->inner != NULL && !s->dead) {
        s->worst = SHIM_OK;
        g_inner.FreeInstance(s->inner);
    }
    /* A dead inner instance is deliberately leaked: after a Python exception the binding has
     * already released its Python objects without clearing the pointers, and its destructor
     * would release them a second time. */
    s->inner = NULL;
    free_wrapper(s);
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

/* fmiXSetDebugLogging after the instance checks: the shim keeps the master's flag and category
 * filter; the inner keeps logging everything. */
SHIM_LOCAL ShimStatus set_debug_logging(ShimInstance* s, ShimBoolean loggingOn,
                                        size_t nCategories, const char* const categories[])
{
    size_t i;
    char** copy = NULL;

    if (loggingOn && nCategories > 0) {
        if (categories == NULL) {
            shim_log(s, SHIM_ERROR, SHIM_CATEGORY_ERROR,
                     SHIM_FMI "SetDebugLogging: nCategories > 0 but categories is NULL");
            return SHIM_ERROR;
        }
        copy = (char**)calloc(nCategories, sizeof *copy);
        if (copy == NULL) {
            return SHIM_ERROR;
        }
        for (i = 0; i < nCategories; ++i) {
            copy[i] = strdup(categories[i] != NULL ? categories[i] : "");
            if (copy[i] == NULL) {
                while (i > 0) free(copy[--i]);
                free(copy);
                return SHIM_ERROR;
            }
        }
    }
    free_categories(s);
    s->loggingOn = loggingOn ? SHIM_TRUE : SHIM_FALSE;
    s->categories = copy;
    s->nCategories = copy != NULL ? nCategories : 0;
    return finish(s, g_inner.SetDebugLogging(s->inner, SHIM_TRUE, 0, NULL));
}

#endif /* TAV_SHIM_COMMON_H */
