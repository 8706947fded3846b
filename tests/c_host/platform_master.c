/*
 * platform_master.c - an FMI 2.0 and 3.0 master (Co-Simulation, and Model Exchange with a
 * fixed-step explicit Euler solver) in portable C, cross-compiled by zig cc for each platform of
 * the native TAV.fmu and run there (Wine for Windows, qemu-user for ARM Linux) by
 * tests/native/test_platforms.py, which compares its rows with the same master's on x86-64 Linux.
 *
 *   platform_master FMI LIBRARY RESOURCE_URI TOKEN MISSION
 *
 *   FMI           2 or 3
 *   LIBRARY       the FMU's binary for this platform (dlopen / LoadLibraryA)
 *   RESOURCE_URI  passed to instantiate (TAV has no resources: any URI)
 *   TOKEN         the modelDescription's guid / instantiationToken
 *   MISSION       a text file, one item a line:
 *                   mode cs|me        Co-Simulation (default) or Model Exchange (Euler)
 *                   start T | stop T | step H
 *                   set K VR VALUE    a start value before initialisation; K is the kind:
 *                                     r real/Float64, i Integer/Int32, e Enumeration (Int64 in
 *                                     FMI 3.0, Integer in 2.0)
 *                   input K VR T VALUE  an input from time T on (piecewise constant; applied at
 *                                     each communication point t >= T - 1e-9 H)
 *                   out K VR          an output column (in the order given)
 *                   states N | indicators N   Model Exchange: the modelDescription's counts
 *
 * Prints a CSV row (time, then the outputs with %.17g) at the start and after every step, the
 * FMU's log as '# log STATUS CATEGORY MESSAGE', and '# end REASON' last: 'stop' (the stop time
 * reached), 'terminated' (the FMU ended the run), or 'failed STATUS' (an FMI call failed).
 * The Co-Simulation loop is fmpy's simulate_fmu without input events: the communication points
 * are start + n step, a Discard with fmi2Terminated (FMI 2.0) ends the run at
 * fmi2LastSuccessfulTime, an early return (FMI 3.0) stamps the row at lastSuccessfulTime.
 *
 * Exit codes: 0 the run ended (see '# end'), 1 usage or mission file, 2 cannot load.
 */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2FunctionTypes.h"
#include "fmi3FunctionTypes.h"

#ifdef _WIN32
#include <windows.h>
typedef HMODULE Library;
static Library load(const char* path) { return LoadLibraryA(path); }
static void* symbol(Library lib, const char* name) { return (void*)GetProcAddress(lib, name); }
#else
#include <dlfcn.h>
typedef void* Library;
static Library load(const char* path) { return dlopen(path, RTLD_NOW | RTLD_LOCAL); }
static void* symbol(Library lib, const char* name) { return dlsym(lib, name); }
#endif

#define MAXV 128
typedef struct {
    char kind;
    unsigned vr;
    double t, value;
} Item;

static struct {
    int me;
    double start, stop, step;
    int nx, nz;
    Item set[MAXV], input[MAXV], out[MAXV];
    int nset, ninput, nout;
} M; /* read_mission fills it; main sets the defaults first */

static Library lib;
static void* need(const char* name) {
    void* f = symbol(lib, name);
    if (!f) {
        printf("# end failed missing %s\n", name);
        exit(2);
    }
    return f;
}
#define F(prefix, name) ((prefix##name##TYPE*)need(#prefix #name))

static int read_mission(const char* path) {
    FILE* f = fopen(path, "r");
    char line[256], word[32], kind;
    if (!f) return 0;
    while (fgets(line, sizeof line, f)) {
        Item it = {0, 0, 0.0, 0.0};
        if (sscanf(line, "%31s", word) != 1) continue;
        if (!strcmp(word, "mode")) {
            char m[8];
            if (sscanf(line, "%*s %7s", m) != 1) return 0;
            M.me = !strcmp(m, "me");
        } else if (!strcmp(word, "start")) {
            if (sscanf(line, "%*s %lf", &M.start) != 1) return 0;
        } else if (!strcmp(word, "stop")) {
            if (sscanf(line, "%*s %lf", &M.stop) != 1) return 0;
        } else if (!strcmp(word, "step")) {
            if (sscanf(line, "%*s %lf", &M.step) != 1) return 0;
        } else if (!strcmp(word, "states")) {
            if (sscanf(line, "%*s %d", &M.nx) != 1) return 0;
        } else if (!strcmp(word, "indicators")) {
            if (sscanf(line, "%*s %d", &M.nz) != 1) return 0;
        } else if (!strcmp(word, "set") && M.nset < MAXV) {
            if (sscanf(line, "%*s %c %u %lf", &kind, &it.vr, &it.value) != 3) return 0;
            it.kind = kind;
            M.set[M.nset++] = it;
        } else if (!strcmp(word, "input") && M.ninput < MAXV) {
            if (sscanf(line, "%*s %c %u %lf %lf", &kind, &it.vr, &it.t, &it.value) != 4)
                return 0;
            it.kind = kind;
            M.input[M.ninput++] = it;
        } else if (!strcmp(word, "out") && M.nout < MAXV) {
            if (sscanf(line, "%*s %c %u", &kind, &it.vr) != 2) return 0;
            it.kind = kind;
            M.out[M.nout++] = it;
        } else {
            return 0;
        }
    }
    fclose(f);
    return 1;
}

/* ---- the FMI calls both versions need, behind one small table -------------------------- */

static int fmi3;
static void* inst;

static void logger2(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                 fmi2String category, fmi2String message, ...) {
    char text[2048];
    va_list ap;
    (void)env;
    (void)name;
    va_start(ap, message);
    vsnprintf(text, sizeof text, message, ap);
    va_end(ap);
    printf("# log %d %s %s\n", (int)status, category, text);
}

static void logger3(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category,
                 fmi3String message) {
    (void)env;
    printf("# log %d %s %s\n", (int)status, category, message);
}

static int set_value(char kind, unsigned vr, double value) {
    if (fmi3) {
        if (kind == 'r') return F(fmi3, SetFloat64)(inst, &vr, 1, &value, 1);
        if (kind == 'e') {
            fmi3Int64 v = (fmi3Int64)value;
            return F(fmi3, SetInt64)(inst, &vr, 1, &v, 1);
        }
        {
            fmi3Int32 v = (fmi3Int32)value;
            return F(fmi3, SetInt32)(inst, &vr, 1, &v, 1);
        }
    }
    if (kind == 'r') return F(fmi2, SetReal)(inst, &vr, 1, &value);
    {
        fmi2Integer v = (fmi2Integer)value;
        return F(fmi2, SetInteger)(inst, &vr, 1, &v);
    }
}

static double get_value(char kind, unsigned vr) {
    if (fmi3) {
        if (kind == 'r') {
            fmi3Float64 v = NAN;
            F(fmi3, GetFloat64)(inst, &vr, 1, &v, 1);
            return v;
        }
        if (kind == 'e') {
            fmi3Int64 v = 0;
            F(fmi3, GetInt64)(inst, &vr, 1, &v, 1);
            return (double)v;
        }
        {
            fmi3Int32 v = 0;
            F(fmi3, GetInt32)(inst, &vr, 1, &v, 1);
            return (double)v;
        }
    }
    if (kind == 'r') {
        fmi2Real v = NAN;
        F(fmi2, GetReal)(inst, &vr, 1, &v);
        return v;
    }
    {
        fmi2Integer v = 0;
        F(fmi2, GetInteger)(inst, &vr, 1, &v);
        return (double)v;
    }
}

static void row(double t) {
    int i;
    printf("%.17g", t);
    for (i = 0; i < M.nout; i++) printf(",%.17g", get_value(M.out[i].kind, M.out[i].vr));
    printf("\n");
}

/* the inputs in force at t: for each input, the last entry whose time is <= t (a tolerance of
 * 1e-9 steps, so that an entry on a communication point is in force from that point on) */
static int apply_inputs(double t) {
    int i, j, status = 0;
    for (i = 0; i < M.ninput; i++) {
        int last = -1, seen = 0;
        for (j = 0; j < i; j++) seen |= M.input[j].vr == M.input[i].vr;
        if (seen) continue;
        for (j = 0; j < M.ninput; j++)
            if (M.input[j].vr == M.input[i].vr && M.input[j].t <= t + 1e-9 * M.step) last = j;
        if (last >= 0) {
            int s = set_value(M.input[last].kind, M.input[last].vr, M.input[last].value);
            if (s > status) status = s;
        }
    }
    return status;
}

static int close_to(double a, double b) { return fabs(a - b) <= 1e-9 * fmax(fabs(b), M.step); }

static int finish(const char* reason, int status) {
    if (status) printf("# end %s %d\n", reason, status);
    else printf("# end %s\n", reason);
    return 0;
}

#define CHECK(call)                                                  \
    do {                                                             \
        int s_ = (call);                                             \
        if (s_ > 1) return finish("failed", s_); /* Discard or worse */ \
    } while (0)

/* ---- Co-Simulation ------------------------------------------------------------------------ */

static int cosimulation(void) {
    double t = M.start;
    long n = 0;
    row(t);
    while (!(t > M.stop || close_to(t, M.stop))) {
        double next = M.start + (double)(n + 1) * M.step;
        if (next > M.stop && !close_to(next, M.stop)) next = M.stop;
        CHECK(apply_inputs(t));
        if (fmi3) {
            fmi3Boolean event = 0, terminate = 0, early = 0;
            fmi3Float64 last = t;
            int s = F(fmi3, DoStep)(inst, t, next - t, fmi3True, &event, &terminate, &early, &last);
            if (s > fmi3Warning) return finish("failed", s);
            t = (early && last < next) ? last : next;
            row(t);
            if (terminate) return finish("terminated", 0);
        } else {
            int s = F(fmi2, DoStep)(inst, t, next - t, fmi2True);
            if (s == fmi2Discard) {
                fmi2Boolean terminated = 0;
                F(fmi2, GetBooleanStatus)(inst, fmi2Terminated, &terminated);
                if (terminated) {
                    F(fmi2, GetRealStatus)(inst, fmi2LastSuccessfulTime, &t);
                    row(t);
                    return finish("terminated", 0);
                }
            }
            if (s > fmi2Warning) return finish("failed", s);
            t = next;
            row(t);
        }
        if (close_to(t, M.start + (double)(n + 1) * M.step)) n++;
    }
    return finish("stop", 0);
}

/* ---- Model Exchange: explicit Euler at the step, events where an indicator changes sign ---- */

static int events(int* terminate) {
    if (fmi3) {
        fmi3Boolean update = 1, term = 0, nominals = 0, values = 0, timed = 0;
        fmi3Float64 next_time = 0;
        while (update && !term)
            CHECK(F(fmi3, UpdateDiscreteStates)(inst, &update, &term, &nominals, &values, &timed,
                                               &next_time));
        *terminate = term;
    } else {
        fmi2EventInfo info;
        info.newDiscreteStatesNeeded = fmi2True;
        info.terminateSimulation = fmi2False;
        while (info.newDiscreteStatesNeeded && !info.terminateSimulation)
            CHECK(F(fmi2, NewDiscreteStates)(inst, &info));
        *terminate = info.terminateSimulation;
    }
    return -1;
}

static int model_exchange(void) {
    double x[16], dx[16], z[16], z_new[16], t = M.start;
    size_t nx = (size_t)M.nx, nz = (size_t)M.nz, i;
    long n = 0;
    int terminate = 0, r;
    if (fmi3) { /* FMI 3.0 tells them: they must be the modelDescription's */
        size_t n3x = 0, n3z = 0;
        F(fmi3, GetNumberOfContinuousStates)(inst, &n3x);
        F(fmi3, GetNumberOfEventIndicators)(inst, &n3z);
        if (n3x != nx || n3z != nz) return finish("failed counts", 4);
    }
    if (nx > 16 || nz > 16) return finish("failed", 4);
    if ((r = events(&terminate)) >= 0) return r;
    row(t);
    if (terminate) return finish("terminated", 0);
    CHECK(fmi3 ? F(fmi3, EnterContinuousTimeMode)(inst) : F(fmi2, EnterContinuousTimeMode)(inst));
    CHECK(fmi3 ? F(fmi3, GetEventIndicators)(inst, z, nz)
               : F(fmi2, GetEventIndicators)(inst, z, nz));
    while (!(t > M.stop || close_to(t, M.stop))) {
        double next = M.start + (double)(n + 1) * M.step;
        int enter = 0, crossed = 0;
        if (next > M.stop) next = M.stop;
        CHECK(apply_inputs(t));
        CHECK(fmi3 ? F(fmi3, GetContinuousStates)(inst, x, nx)
                   : F(fmi2, GetContinuousStates)(inst, x, nx));
        CHECK(fmi3 ? F(fmi3, GetContinuousStateDerivatives)(inst, dx, nx)
                   : F(fmi2, GetDerivatives)(inst, dx, nx));
        for (i = 0; i < nx; i++) x[i] += (next - t) * dx[i];
        t = next;
        n++;
        CHECK(fmi3 ? F(fmi3, SetTime)(inst, t) : F(fmi2, SetTime)(inst, t));
        CHECK(fmi3 ? F(fmi3, SetContinuousStates)(inst, x, nx)
                   : F(fmi2, SetContinuousStates)(inst, x, nx));
        CHECK(fmi3 ? F(fmi3, GetEventIndicators)(inst, z_new, nz)
                   : F(fmi2, GetEventIndicators)(inst, z_new, nz));
        for (i = 0; i < nz; i++) crossed |= (z[i] > 0) != (z_new[i] > 0);
        memcpy(z, z_new, sizeof(double) * nz);
        if (fmi3) {
            fmi3Boolean e = 0, term = 0;
            CHECK(F(fmi3, CompletedIntegratorStep)(inst, fmi3True, &e, &term));
            enter = e;
            terminate = term;
        } else {
            fmi2Boolean e = 0, term = 0;
            CHECK(F(fmi2, CompletedIntegratorStep)(inst, fmi2True, &e, &term));
            enter = e;
            terminate = term;
        }
        if (terminate) {
            row(t);
            return finish("terminated", 0);
        }
        if (crossed || enter) {
            CHECK(fmi3 ? F(fmi3, EnterEventMode)(inst) : F(fmi2, EnterEventMode)(inst));
            if ((r = events(&terminate)) >= 0) return r;
            row(t);
            if (terminate) return finish("terminated", 0);
            CHECK(fmi3 ? F(fmi3, EnterContinuousTimeMode)(inst)
                       : F(fmi2, EnterContinuousTimeMode)(inst));
            CHECK(fmi3 ? F(fmi3, GetEventIndicators)(inst, z, nz)
                       : F(fmi2, GetEventIndicators)(inst, z, nz));
        } else {
            row(t);
        }
    }
    return finish("stop", 0);
}

int main(int argc, char** argv) {
    int i, r;
    fmi2CallbackFunctions callbacks = {logger2, calloc, free, NULL, NULL};
    if (argc != 6 || (strcmp(argv[1], "2") && strcmp(argv[1], "3"))) {
        fprintf(stderr, "usage: platform_master 2|3 LIBRARY RESOURCE_URI TOKEN MISSION\n");
        return 1;
    }
    fmi3 = argv[1][0] == '3';
    M.stop = 1.0;
    M.step = 0.1;
    if (!read_mission(argv[5])) {
        fprintf(stderr, "platform_master: cannot read the mission %s\n", argv[5]);
        return 1;
    }
    setvbuf(stdout, NULL, _IOFBF, 1 << 16);
    lib = load(argv[2]);
    if (!lib) {
        printf("# end failed cannot load %s\n", argv[2]);
        return 2;
    }
    if (fmi3)
        inst = M.me ? F(fmi3, InstantiateModelExchange)("tav", argv[4], argv[3], fmi3False,
                                                          fmi3True, NULL, logger3)
                    : F(fmi3, InstantiateCoSimulation)("tav", argv[4], argv[3], fmi3False,
                                                         fmi3True, fmi3False, fmi3True, NULL, 0,
                                                         NULL, logger3, NULL);
    else
        inst = F(fmi2, Instantiate)("tav", M.me ? fmi2ModelExchange : fmi2CoSimulation, argv[4],
                                    argv[3], &callbacks, fmi2False, fmi2True);
    if (!inst) return finish("failed instantiate", 3);
    if (!fmi3) CHECK(F(fmi2, SetupExperiment)(inst, fmi2False, 0.0, M.start, fmi2True, M.stop));
    for (i = 0; i < M.nset; i++) CHECK(set_value(M.set[i].kind, M.set[i].vr, M.set[i].value));
    CHECK(fmi3 ? F(fmi3, EnterInitializationMode)(inst, fmi3False, 0.0, M.start, fmi3True, M.stop)
               : F(fmi2, EnterInitializationMode)(inst));
    CHECK(apply_inputs(M.start));
    CHECK(fmi3 ? F(fmi3, ExitInitializationMode)(inst) : F(fmi2, ExitInitializationMode)(inst));
    r = M.me ? model_exchange() : cosimulation();
    if (fmi3) {
        F(fmi3, Terminate)(inst);
        F(fmi3, FreeInstance)(inst);
    } else {
        F(fmi2, Terminate)(inst);
        F(fmi2, FreeInstance)(inst);
    }
    fflush(stdout);
    return r;
}
