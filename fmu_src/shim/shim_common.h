/*
 * shim_common.h - what the FMI 2.0 and FMI 3.0 status shims (fmi2_shim.c, fmi3_shim.c) share:
 * status ranking, the log filter and the worst-status tracking, loading libpython and the
 * inner (pythonfmu / pythonfmu3) binary, and the instance bookkeeping.  Everything here is
 * static; each shim #includes this file once, after it has declared its FMI types and:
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
 * The file sits next to the shims: `cc ... fmi2_shim.c` finds it without -I.
 *
 * Compiler definitions (-D) that tavtools/shim.py passes:
 *   SHIM_PYTHON_VERSION "3.11"           the CPython the FMU was built with (major.minor)
 *   SHIM_LIBPYTHON_SONAME "libpython3.11.so.1.0"   its shared library's soname
 *   SHIM_MULTIARCH "x86_64-linux-gnu"    (optional) Debian's multiarch library folder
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

#define LIBPYTHON_TXT "libpython.txt"
#define LIBPYTHON_ENV "TAV_LIBPYTHON"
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

/* Directory of this shared library (no trailing slash). */
SHIM_LOCAL int own_directory(char* out, size_t size)
{
    Dl_info info;
    int (*fn)(char*, size_t) = own_directory;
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

/* The CPython the FMU was built with, compiled in by tavtools/shim.py: its "major.minor" and
 * the soname of its shared library, libpython<version><abiflags>.so.1.0.  Without them (a
 * hand-built shim) only TAV_LIBPYTHON, the process's own libpython and libpython.txt are
 * tried. */
#ifdef SHIM_PYTHON_VERSION
#define SHIM_PYTHON_EXE "python" SHIM_PYTHON_VERSION
#else
#define SHIM_PYTHON_EXE "python3"
#endif

/* What ensure_libpython tried, for the message when nothing works. */
typedef struct {
    char text[8192];
} Tried;

SHIM_LOCAL void tried_add(Tried* t, const char* fmt, ...)
{
    size_t used = strlen(t->text);
    va_list ap;
    if (used + 1 >= sizeof t->text) {
        return;
    }
    va_start(ap, fmt);
    vsnprintf(t->text + used, sizeof t->text - used, fmt, ap);
    va_end(ap);
}

/* The file that holds the Python C API now visible to the whole process, or "" if none. */
SHIM_LOCAL const char* global_libpython(void)
{
    Dl_info info;
    void* sym = dlsym(RTLD_DEFAULT, "Py_IsInitialized");
    if (sym == NULL) {
        return "";
    }
    memset(&info, 0, sizeof info);
    if (dladdr(sym, &info) == 0 || info.dli_fname == NULL || info.dli_fname[0] == '\0') {
        return "(the host program)";
    }
    return info.dli_fname;
}

/* The CPython version ("3.12.1 (main, ...) [GCC ...]") of the Python C API that `sym`, a handle
 * or RTLD_DEFAULT, resolves; NULL if it has no Py_GetVersion.  Safe before Py_Initialize: it
 * formats compile-time constants. */
SHIM_LOCAL const char* python_version_of(void* sym)
{
    const char* (*get)(void);
    void* f = dlsym(sym, "Py_GetVersion");
    if (f == NULL) {
        return NULL;
    }
    memcpy(&get, &f, sizeof f);
    return get();
}

/* Whether `version` (Py_GetVersion's text) is the CPython the FMU was built with: the same
 * major.minor, so "3.1" is not "3.11". */
SHIM_LOCAL int version_matches(const char* version)
{
#ifdef SHIM_PYTHON_VERSION
    size_t n = strlen(SHIM_PYTHON_VERSION);
    return version != NULL && strncmp(version, SHIM_PYTHON_VERSION, n) == 0 &&
           (version[n] == '.' || version[n] == ' ' || version[n] == '\0');
#else
    return version != NULL;
#endif
}

/* The major.minor.micro of Py_GetVersion's text, for messages. */
SHIM_LOCAL int version_length(const char* version)
{
    int n = 0;
    while (version[n] != '\0' && version[n] != ' ' && n < 32) ++n;
    return n;
}

/* dlopen(RTLD_GLOBAL) one libpython candidate (a path, or a bare soname for the loader's own
 * search); on failure note why in `tried`.  With `check_version` the library is first opened
 * RTLD_LOCAL and kept only if it is the FMU's CPython major.minor: a path a user names may be
 * any CPython, and running the FMU's binary, built for one C API, on another kills the host
 * ("Fatal Python error") where a refusal keeps it.  The lookups by file name (the soname, the
 * library folders of python3.X) carry the version in the name.  Returns 0 when the Python C
 * API is then globally visible. */
SHIM_LOCAL int try_libpython(const char* label, const char* path, int check_version,
                             Tried* tried)
{
    void* h = dlopen(path, RTLD_NOW | (check_version ? RTLD_LOCAL : RTLD_GLOBAL));
    if (h == NULL) {
        const char* err = dlerror();
        tried_add(tried, " [%s%s: %s]", label, path, err != NULL ? err : "cannot load");
        return -1;
    }
    if (check_version) {
        const char* version = python_version_of(h);
        if (version == NULL) {
            tried_add(tried, " [%s%s: loads, but has no Py_GetVersion]", label, path);
            dlclose(h);
            return -1;
        }
        if (!version_matches(version)) {
            tried_add(tried, " [%s%s: is CPython %.*s, not %s]", label, path,
                      version_length(version), version,
#ifdef SHIM_PYTHON_VERSION
                      SHIM_PYTHON_VERSION
#else
                      "3"
#endif
            );
            dlclose(h);
            return -1;
        }
        /* the right one: make it global (RTLD_NOLOAD only changes the flags of the open one) */
        if (dlopen(path, RTLD_NOW | RTLD_GLOBAL | RTLD_NOLOAD) == NULL) {
            const char* err = dlerror();
            tried_add(tried, " [%s%s: %s]", label, path, err != NULL ? err : "cannot load");
            dlclose(h);
            return -1;
        }
        dlclose(h); /* the RTLD_NOLOAD open holds its own reference */
    }
    if (dlsym(RTLD_DEFAULT, "Py_IsInitialized") == NULL) {
        tried_add(tried, " [%s%s: loads, but has no Py_IsInitialized]", label, path);
        dlclose(h);
        return -1;
    }
    return 0;
}

SHIM_LOCAL int same_file(const char* a, const char* b)
{
    char ra[PATH_MAX], rb[PATH_MAX];
    if (realpath(a, ra) == NULL || realpath(b, rb) == NULL) {
        return strcmp(a, b) == 0;
    }
    return strcmp(ra, rb) == 0;
}

#ifdef SHIM_LIBPYTHON_SONAME
/* "home = DIR" of a venv's pyvenv.cfg (DIR: the base interpreter's bin folder). */
SHIM_LOCAL int venv_home(const char* cfg, char* out, size_t size)
{
    char line[PATH_MAX + 32];
    FILE* f = fopen(cfg, "r");
    int found = -1;
    if (f == NULL) {
        return -1;
    }
    while (found != 0 && fgets(line, sizeof line, f) != NULL) {
        char* p = line;
        trim(line);
        while (*p == ' ' || *p == '\t') ++p;
        if (strncmp(p, "home", 4) != 0) continue;
        p += 4;
        while (*p == ' ' || *p == '\t') ++p;
        if (*p != '=') continue;
        ++p;
        while (*p == ' ' || *p == '\t') ++p;
        if (*p != '\0' && strlen(p) < size) {
            strcpy(out, p);
            found = 0;
        }
    }
    fclose(f);
    return found;
}

/* Candidate libraries next to one bin folder: BIN/../lib, BIN/../lib/<multiarch>, BIN/../lib64. */
SHIM_LOCAL int try_lib_folders(const char* bin, const char* why, Tried* tried, char seen[][PATH_MAX + 64],
                               size_t* nseen, size_t maxseen)
{
    static const char* const subdirs[] = {
        "lib",
#ifdef SHIM_MULTIARCH
        "lib/" SHIM_MULTIARCH,
#endif
        "lib64",
    };
    char path[PATH_MAX + 64];
    char label[PATH_MAX + 64];
    size_t i, k;
    for (i = 0; i < sizeof subdirs / sizeof subdirs[0]; ++i) {
        int dup = 0;
        snprintf(path, sizeof path, "%s/../%s/%s", bin, subdirs[i], SHIM_LIBPYTHON_SONAME);
        for (k = 0; k < *nseen; ++k) {
            if (strcmp(seen[k], path) == 0) dup = 1;
        }
        if (dup) continue;
        if (*nseen < maxseen) {
            snprintf(seen[(*nseen)++], PATH_MAX + 64, "%s", path);
        }
        if (access(path, F_OK) != 0) {
            tried_add(tried, " [%s: %s: no such file]", why, path);
            continue;
        }
        snprintf(label, sizeof label, "%s: ", why);
        if (try_libpython(label, path, 0, tried) == 0) {
            return 0;
        }
    }
    return -1;
}

/* Step 5: the library folders of each python3.X on PATH (the executable's own folder, the
 * folder it links to, and a venv's base interpreter). */
SHIM_LOCAL int try_path_pythons(Tried* tried, char* found, size_t size)
{
    static char seen[48][PATH_MAX + 64]; /* under g_lock */
    size_t nseen = 0;
    const char* path = getenv("PATH");
    const char* p;
    int any = 0;
    if (path == NULL || path[0] == '\0') {
        tried_add(tried, " [PATH: not set]");
        return -1;
    }
    for (p = path; *p != '\0';) {
        char dir[PATH_MAX], exe[PATH_MAX + 32], real[PATH_MAX], cfg[PATH_MAX + 32];
        char home[PATH_MAX];
        const char* colon = strchr(p, ':');
        size_t len = colon != NULL ? (size_t)(colon - p) : strlen(p);
        if (len == 0 || len >= sizeof dir) {
            p += len + (colon != NULL);
            continue;
        }
        memcpy(dir, p, len);
        dir[len] = '\0';
        p += len + (colon != NULL);
        snprintf(exe, sizeof exe, "%s/%s", dir, SHIM_PYTHON_EXE);
        if (access(exe, X_OK) != 0) {
            continue;
        }
        any = 1;
        if (try_lib_folders(dir, exe, tried, seen, &nseen, 48) == 0) {
            snprintf(found, size, "%s (the library folder of %s on PATH)", global_libpython(), exe);
            return 0;
        }
        if (realpath(exe, real) != NULL) {
            char* slash = strrchr(real, '/');
            if (slash != NULL) {
                *slash = '\0';
                if (try_lib_folders(real, exe, tried, seen, &nseen, 48) == 0) {
                    snprintf(found, size, "%s (the library folder of %s on PATH)",
                             global_libpython(), exe);
                    return 0;
                }
            }
        }
        snprintf(cfg, sizeof cfg, "%s/../pyvenv.cfg", dir);
        if (venv_home(cfg, home, sizeof home) == 0
            && try_lib_folders(home, exe, tried, seen, &nseen, 48) == 0) {
            snprintf(found, size, "%s (the library folder of the base interpreter of %s on PATH)",
                     global_libpython(), exe);
            return 0;
        }
    }
    if (!any) {
        tried_add(tried, " [PATH: no %s]", SHIM_PYTHON_EXE);
    }
    return -1;
}
#endif /* SHIM_LIBPYTHON_SONAME */

/* Make the Python C API globally visible (the inner binary calls it without linking libpython).
 * The first of these that works, in this order (docs/importers.md):
 *   1. $TAV_LIBPYTHON;
 *   2. a libpython already in the process (a Python host, LD_PRELOAD, a host linked with it);
 *   3. the soname libpython3.X.so.1.0, through the dynamic loader's own search
 *      (LD_LIBRARY_PATH, the ld.so cache, /lib, /usr/lib);
 *   4. the path on the first line of libpython.txt in `dir` (the build machine's libpython);
 *   5. the library folders of each python3.X on PATH.
 * A process holds one CPython: when one is already loaded, TAV_LIBPYTHON naming another is not
 * loaded (a warning says so).  Which library was used is logged (status OK, category logAll);
 * when none works, everything tried is (status Fatal).  Returns 0 on success. */
SHIM_LOCAL int ensure_libpython(ShimInstance* s, const char* dir)
{
    static Tried tried;  /* under g_lock */
    char found[3 * PATH_MAX];
    char txt_path[PATH_MAX + 32];
    char line[PATH_MAX + 2];
    const char* env = getenv(LIBPYTHON_ENV);
    const char* loaded = global_libpython();
    int env_failed = 0;
    FILE* f;

    tried.text[0] = '\0';
    found[0] = '\0';
    if (loaded[0] != '\0' && !version_matches(python_version_of(RTLD_DEFAULT))) {
        const char* version = python_version_of(RTLD_DEFAULT);
        shim_log(s, SHIM_FATAL, SHIM_CATEGORY_FATAL,
                 "libpython: this process already runs CPython %.*s (%s), and a process holds one "
                 "CPython: this FMU needs CPython %s; load it in a process of that version",
                 version != NULL ? version_length(version) : 7,
                 version != NULL ? version : "unknown", loaded,
#ifdef SHIM_PYTHON_VERSION
                 SHIM_PYTHON_VERSION
#else
                 "3"
#endif
        );
        return -1;
    }
    if (env != NULL && env[0] != '\0') {
        if (loaded[0] != '\0') {
            if (!same_file(env, loaded)) {
                shim_log(s, SHIM_WARNING, "logStatusWarning",
                         "libpython: %s=%s is not loaded: this process already runs the libpython "
                         "%s, and a process holds one CPython", LIBPYTHON_ENV, env, loaded);
            }
            snprintf(found, sizeof found, "%s (already in the process)", loaded);
        } else if (try_libpython(LIBPYTHON_ENV "=", env, 1, &tried) == 0) {
            snprintf(found, sizeof found, "%s (%s)", env, LIBPYTHON_ENV);
        } else {
            env_failed = 1;
        }
    } else {
        tried_add(&tried, " [%s: not set]", LIBPYTHON_ENV);
    }
    if (found[0] == '\0' && loaded[0] != '\0') {
        snprintf(found, sizeof found, "%s (already in the process)", loaded);
    }
    if (found[0] == '\0') {
        tried_add(&tried, " [already in the process: no]");
#ifdef SHIM_LIBPYTHON_SONAME
        if (try_libpython("dynamic loader: ", SHIM_LIBPYTHON_SONAME, 0, &tried) == 0) {
            snprintf(found, sizeof found, "%s (the soname %s, found by the dynamic loader)",
                     global_libpython(), SHIM_LIBPYTHON_SONAME);
        }
#else
        tried_add(&tried, " [dynamic loader: the shim was built without a Python version]");
#endif
    }
    if (found[0] == '\0') {
        snprintf(txt_path, sizeof txt_path, "%s/%s", dir, LIBPYTHON_TXT);
        f = fopen(txt_path, "r");
        if (f == NULL) {
            tried_add(&tried, " [%s: missing]", txt_path);
        } else {
            if (fgets(line, sizeof line, f) != NULL) {
                trim(line);
                if (line[0] == '\0') {
                    tried_add(&tried, " [%s: empty]", txt_path);
                } else if (try_libpython(LIBPYTHON_TXT ": ", line, 0, &tried) == 0) {
                    snprintf(found, sizeof found, "%s (recorded at build time in %s)", line,
                             txt_path);
                }
            } else {
                tried_add(&tried, " [%s: empty]", txt_path);
            }
            fclose(f);
        }
    }
#ifdef SHIM_LIBPYTHON_SONAME
    if (found[0] == '\0') {
        try_path_pythons(&tried, found, sizeof found);
    }
#endif
    if (found[0] == '\0') {
        shim_log(s, SHIM_FATAL, SHIM_CATEGORY_FATAL,
                 "libpython not found: this FMU needs the shared library of CPython %s "
                 "(%s, built with --enable-shared); set %s=/path/%s, put its folder on "
                 "LD_LIBRARY_PATH, or put its %s first on PATH (tried:%s)",
#ifdef SHIM_PYTHON_VERSION
                 SHIM_PYTHON_VERSION,
#else
                 "3",
#endif
#ifdef SHIM_LIBPYTHON_SONAME
                 SHIM_LIBPYTHON_SONAME, LIBPYTHON_ENV, SHIM_LIBPYTHON_SONAME,
#else
                 "libpython3.X.so.1.0", LIBPYTHON_ENV, "libpython3.X.so.1.0",
#endif
                 SHIM_PYTHON_EXE, tried.text);
        return -1;
    }
    if (env_failed) {
        shim_log(s, SHIM_WARNING, "logStatusWarning",
                 "libpython: %s=%s does not load (tried:%s); using %s", LIBPYTHON_ENV, env,
                 tried.text, found);
    }
    shim_log(s, SHIM_OK, "logAll", "libpython: %s", found);
    return 0;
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
    if (own_directory(dir, sizeof dir) != 0) {
        shim_log(s, SHIM_FATAL, SHIM_CATEGORY_FATAL, SHIM_FMI " shim: cannot determine its own directory");
        goto out;
    }
    if (ensure_libpython(s, dir) != 0) {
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
