/* A minimal C master of the shimmed probe FMU, for tests/fmu/test_shim.py: dlopen the binary, run
 * one instance (a refused input, a step), print each call's status and every log message.
 *
 *     c_master FMU_DIR MODEL_ID GUID
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
typedef void* C;
typedef void (*Logger)(void*, const char*, int, const char*, const char*, ...);
typedef struct { Logger logger; void* (*alloc)(size_t, size_t); void (*freem)(void*);
                 void* stepFinished; void* env; } Callbacks;
static void logger(void* env, const char* name, int status, const char* cat, const char* fmt, ...) {
    char buf[4096]; va_list ap; va_start(ap, fmt); vsnprintf(buf, sizeof buf, fmt, ap); va_end(ap);
    printf("LOG %s %d %s %s\n", name, status, cat ? cat : "(null)", buf); fflush(stdout);
}
int main(int argc, char** argv) {
    char lib[4096], res[4096];
    if (argc != 4) return 1;
    snprintf(lib, sizeof lib, "%s/binaries/linux64/%s.so", argv[1], argv[2]);
    snprintf(res, sizeof res, "file://%s/resources", argv[1]);
    void* h = dlopen(lib, RTLD_NOW | RTLD_LOCAL);
    if (!h) { printf("DLOPEN_FAILED %s\n", dlerror()); return 2; }
    C (*inst)(const char*, int, const char*, const char*, const Callbacks*, int, int) = dlsym(h, "fmi2Instantiate");
    int (*setup)(C, int, double, double, int, double) = dlsym(h, "fmi2SetupExperiment");
    int (*enter)(C) = dlsym(h, "fmi2EnterInitializationMode");
    int (*exitm)(C) = dlsym(h, "fmi2ExitInitializationMode");
    int (*setr)(C, const unsigned*, size_t, const double*) = dlsym(h, "fmi2SetReal");
    int (*getr)(C, const unsigned*, size_t, double*) = dlsym(h, "fmi2GetReal");
    int (*step)(C, double, double, int) = dlsym(h, "fmi2DoStep");
    int (*term)(C) = dlsym(h, "fmi2Terminate");
    void (*freei)(C) = dlsym(h, "fmi2FreeInstance");
    Callbacks cb = { logger, calloc, free, NULL, NULL };
    C c = inst("cmaster", 1, argv[3], res, &cb, 0, 0);
    if (!c) { printf("INSTANTIATE_NULL\n"); return 3; }
    unsigned vu = 1, vx = 2; double v, x = -99.0;
    printf("SETUP %d\n", setup(c, 0, 0.0, 0.0, 0, 0.0));
    printf("ENTER %d\n", enter(c));
    printf("EXIT %d\n", exitm(c));
    v = -1.0; printf("SETREAL_NEG %d\n", setr(c, &vu, 1, &v));
    v = 2.0; printf("SETREAL_OK %d\n", setr(c, &vu, 1, &v));
    printf("DOSTEP %d\n", step(c, 0.0, 0.5, 1));
    printf("GETREAL %d\n", getr(c, &vx, 1, &x));
    printf("X %g\n", x);
    printf("TERMINATE %d\n", term(c));
    freei(c);
    printf("DONE\n");
    fflush(stdout);
    return 0;
}
