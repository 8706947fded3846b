/*
 * libpython.h - making the Python C API visible in a process that has none, for the status
 * shims (shim_fmi2.c, shim_fmi3.c): pythonfmu's and pythonfmu3's binaries call CPython without
 * linking it, so the shim loads libpython (RTLD_GLOBAL) before it loads them.
 *
 * The loader knows nothing of FMI: it reports what it did through a callback, and each shim
 * turns a report into a log message of its own FMI version (status and category).
 *
 * Compiler definitions (-D) that tavtools/shim.py passes to the whole compile:
 *   SHIM_PYTHON_VERSION "3.11"           the CPython the FMU was built with (major.minor)
 *   SHIM_LIBPYTHON_SONAME "libpython3.11.so.1.0"   its shared library's soname
 *   SHIM_MULTIARCH "x86_64-linux-gnu"    (optional) Debian's multiarch library folder
 * Without them (a hand-built shim) only TAV_LIBPYTHON, the process's own libpython and
 * libpython.txt are tried.
 */
#ifndef TAV_LIBPYTHON_H
#define TAV_LIBPYTHON_H

#include <stddef.h>

/* What the FMU exports is its FMI functions only. */
#define LIBPYTHON_HIDDEN __attribute__((visibility("hidden")))

/* The weight of a report: a note says which library was used, a warning that a library the
 * user named was not, fatal that the FMU cannot run in this process. */
typedef enum { LIBPYTHON_NOTE, LIBPYTHON_WARNING, LIBPYTHON_FATAL } LibpythonSeverity;

/* Receives each report of libpython_load, formatted (at most 2047 characters). */
typedef void (*LibpythonReport)(void* context, LibpythonSeverity severity, const char* message);

/* The folder of the shared library this code is linked into, without a trailing slash.
 * Returns 0 on success. */
LIBPYTHON_HIDDEN int libpython_own_directory(char* out, size_t size);

/* Make the Python C API globally visible; `dir` is the folder holding libpython.txt.  Reports
 * the library used (a note) or, when none works, everything tried (fatal).  Not reentrant:
 * the caller serialises the calls (the shims hold their load lock).  Returns 0 on success. */
LIBPYTHON_HIDDEN int libpython_load(const char* dir, LibpythonReport report, void* context);

#endif /* TAV_LIBPYTHON_H */
