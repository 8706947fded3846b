/*
 * libpython.c - finding and loading the CPython shared library a pythonfmu binary needs
 * (libpython.h).  The order of the search is libpython_load's, below, and docs/importers.md's.
 */
#define _GNU_SOURCE /* dladdr, RTLD_DEFAULT, RTLD_NOLOAD */
#include "libpython.h"

#include <dlfcn.h>
#include <limits.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define LIBPYTHON_TXT "libpython.txt"
#define LIBPYTHON_ENV "TAV_LIBPYTHON"

/* One report, formatted as printf does. */
static void say(LibpythonReport report, void* context, LibpythonSeverity severity,
                const char* fmt, ...)
{
    char buf[2048];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    report(context, severity, buf);
}

/* Directory of this shared library (no trailing slash). */
LIBPYTHON_HIDDEN int libpython_own_directory(char* out, size_t size)
{
    Dl_info info;
    int (*fn)(char*, size_t) = libpython_own_directory;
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

static void trim(char* str)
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

/* What libpython_load tried, for the message when nothing works. */
typedef struct {
    char text[8192];
} Tried;

static void tried_add(Tried* t, const char* fmt, ...)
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
static const char* global_libpython(void)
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
static const char* python_version_of(void* sym)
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
static int version_matches(const char* version)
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
static int version_length(const char* version)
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
static int try_libpython(const char* label, const char* path, int check_version,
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

static int same_file(const char* a, const char* b)
{
    char ra[PATH_MAX], rb[PATH_MAX];
    if (realpath(a, ra) == NULL || realpath(b, rb) == NULL) {
        return strcmp(a, b) == 0;
    }
    return strcmp(ra, rb) == 0;
}

#ifdef SHIM_LIBPYTHON_SONAME
/* "home = DIR" of a venv's pyvenv.cfg (DIR: the base interpreter's bin folder). */
static int venv_home(const char* cfg, char* out, size_t size)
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
static int try_lib_folders(const char* bin, const char* why, Tried* tried, char seen[][PATH_MAX + 64],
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
static int try_path_pythons(Tried* tried, char* found, size_t size)
{
    static char seen[48][PATH_MAX + 64]; /* the caller serialises (libpython.h) */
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
 * loaded (a warning says so).  Which library was used is reported as a note; when none works,
 * everything tried is reported as fatal.  Returns 0 on success. */
LIBPYTHON_HIDDEN int libpython_load(const char* dir, LibpythonReport report, void* context)
{
    static Tried tried;  /* the caller serialises (libpython.h) */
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
        say(report, context, LIBPYTHON_FATAL,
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
                say(report, context, LIBPYTHON_WARNING,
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
        say(report, context, LIBPYTHON_FATAL,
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
        say(report, context, LIBPYTHON_WARNING,
            "libpython: %s=%s does not load (tried:%s); using %s", LIBPYTHON_ENV, env,
            tried.text, found);
    }
    say(report, context, LIBPYTHON_NOTE, "libpython: %s", found);
    return 0;
}

