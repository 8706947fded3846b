/*
 * plain_flights.c - the FMU's own cost on a sweep's flights: a plain FMI 2.0 Co-Simulation
 * master in C that flies one flight per line of stdin, one after another in one process, as a
 * hand-written C master would: instantiate, set the start values, initialise, fmi2DoStep with a
 * fixed communication step until the stop time or the FMU's Discard (the stop), reading the
 * given Real outputs after every step, terminate, free. Used by benchmarks/sweep_speed.py as the
 * denominator of the sweep's cost.
 *
 *   plain_flights FMU_DIR GUID DT STOP READ_VRS < flights
 *
 * A line of stdin: start values as r:VR=VALUE or i:VR=VALUE, space-separated (the inputs too),
 * and input steps as s:VR=VALUE@TIME (the Real VR set to VALUE before the step that starts at
 * TIME, a multiple of DT). READ_VRS: the Real value references read after every
 * step, comma-separated, or - for none (stepping alone). Prints one JSON line: {"flights", "steps", "seconds", "checksum"}
 * (the time of the whole loop, loading excluded; the checksum keeps the reads).
 *
 * Build: cc -std=c99 -O2 -o plain_flights plain_flights.c -ldl
 */
#define _POSIX_C_SOURCE 200809L
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

typedef void* fmi2Component;
typedef unsigned int fmi2ValueReference;
typedef int fmi2Status;
typedef void (*Logger)(void*, const char*, fmi2Status, const char*, const char*, ...);
typedef struct {
    Logger logger;
    void* (*allocate)(size_t, size_t);
    void (*free)(void*);
    void* step_finished;
    void* env;
} Callbacks;

static void logger(void* env, const char* name, fmi2Status s, const char* cat, const char* fmt,
                   ...)
{
    (void)env, (void)name, (void)s, (void)cat, (void)fmt;
}

static void* need(void* lib, const char* name)
{
    void* f = dlsym(lib, name);
    if (f == NULL) {
        fprintf(stderr, "missing %s\n", name);
        exit(2);
    }
    return f;
}

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

int main(int argc, char** argv)
{
    if (argc != 6) {
        fprintf(stderr, "usage: plain_flights FMU_DIR GUID DT STOP READ_VRS < flights\n");
        return 1;
    }
    char path[4096], uri[4200];
    snprintf(path, sizeof path, "%s/binaries/linux64/TAV.so", argv[1]);
    snprintf(uri, sizeof uri, "file://%s/resources", argv[1]);
    void* lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (lib == NULL) {
        fprintf(stderr, "%s\n", dlerror());
        return 2;
    }
    fmi2Component (*Instantiate)(const char*, int, const char*, const char*, const Callbacks*,
                                 int, int) = need(lib, "fmi2Instantiate");
    fmi2Status (*Setup)(fmi2Component, int, double, double, int, double) =
        need(lib, "fmi2SetupExperiment");
    fmi2Status (*EnterInit)(fmi2Component) = need(lib, "fmi2EnterInitializationMode");
    fmi2Status (*ExitInit)(fmi2Component) = need(lib, "fmi2ExitInitializationMode");
    fmi2Status (*SetReal)(fmi2Component, const fmi2ValueReference*, size_t, const double*) =
        need(lib, "fmi2SetReal");
    fmi2Status (*SetInteger)(fmi2Component, const fmi2ValueReference*, size_t, const int*) =
        need(lib, "fmi2SetInteger");
    fmi2Status (*GetReal)(fmi2Component, const fmi2ValueReference*, size_t, double*) =
        need(lib, "fmi2GetReal");
    fmi2Status (*DoStep)(fmi2Component, double, double, int) = need(lib, "fmi2DoStep");
    fmi2Status (*Terminate)(fmi2Component) = need(lib, "fmi2Terminate");
    void (*Free)(fmi2Component) = need(lib, "fmi2FreeInstance");

    const double dt = atof(argv[3]), stop = atof(argv[4]);
    fmi2ValueReference reads[64];
    size_t n_reads = 0;
    if (strcmp(argv[5], "-") != 0)
        for (char* tok = strtok(argv[5], ","); tok && n_reads < 64; tok = strtok(NULL, ","))
            reads[n_reads++] = (fmi2ValueReference)atoi(tok);
    double values[64], checksum = 0.0;

    /* the flights first, so that parsing is not timed */
    enum { MAXF = 200000, MAXS = 16 };
    static char kinds[MAXF][MAXS];
    static fmi2ValueReference vrs[MAXF][MAXS];
    static double vals[MAXF][MAXS];
    static double at[MAXF][MAXS];
    static int counts[MAXF];
    int n = 0;
    char line[4096];
    while (n < MAXF && fgets(line, sizeof line, stdin)) {
        int k = 0;
        for (char* tok = strtok(line, " \n"); tok && k < MAXS; tok = strtok(NULL, " \n")) {
            unsigned vr;
            double v, t = -1.0;
            if (tok[0] == 's') {
                if (sscanf(tok + 2, "%u=%lf@%lf", &vr, &v, &t) != 3) continue;
            } else if (sscanf(tok + 2, "%u=%lf", &vr, &v) != 2) {
                continue;
            }
            kinds[n][k] = tok[0];
            vrs[n][k] = vr;
            vals[n][k] = v;
            at[n][k] = t;
            k++;
        }
        counts[n++] = k;
    }
    Callbacks cb = {logger, calloc, free, NULL, NULL};
    long steps = 0;
    double t0 = now();
    for (int f = 0; f < n; f++) {
        fmi2Component c = Instantiate("plain", 1, argv[2], uri, &cb, 0, 0);
        if (c == NULL) return 3;
        Setup(c, 0, 0.0, 0.0, 1, stop);
        for (int k = 0; k < counts[f]; k++) {
            if (kinds[f][k] == 's') continue;
            if (kinds[f][k] == 'i') {
                int v = (int)vals[f][k];
                SetInteger(c, &vrs[f][k], 1, &v);
            } else {
                SetReal(c, &vrs[f][k], 1, &vals[f][k]);
            }
        }
        if (EnterInit(c) > 1 || ExitInit(c) > 1) return 4;
        for (long i = 0; (double)i * dt < stop; i++) {
            for (int k = 0; k < counts[f]; k++)
                if (kinds[f][k] == 's' && at[f][k] == (double)i * dt)
                    SetReal(c, &vrs[f][k], 1, &vals[f][k]);
            fmi2Status st = DoStep(c, (double)i * dt, dt, 1);
            steps++;
            if (st > 1) break; /* Discard: the stop */
            if (n_reads) {
                GetReal(c, reads, n_reads, values);
                checksum += values[0];
            }
        }
        Terminate(c);
        Free(c);
    }
    double seconds = now() - t0;
    printf("{\"flights\": %d, \"steps\": %ld, \"seconds\": %.9f, \"checksum\": %.17g}\n", n, steps,
           seconds, checksum);
    return 0;
}
