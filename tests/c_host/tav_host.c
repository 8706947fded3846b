/*
 * tav_host.c - a minimal FMI 2.0 Co-Simulation master in C for TAV.fmu, used by
 * tests/fmu/test_c_host.py and shown in docs/hosts.md.
 *
 * It does what any C/C++ master does: dlopen binaries/linux64/<id>.so, resolve the
 * fmi2 functions with dlsym, instantiate with the resource location URI
 * file:///<abs path>/resources, fly a mission and print the outputs as CSV on stdout.
 * Lines starting with '#' are comments (status, timings, the FMU's log messages).
 *
 *   tav_host FMU_DIR [--cycles N] [--state K] [--libpython PATH] [--pyinfo]
 *                    [--dlclose] [--logging] [--keep]
 *
 *   FMU_DIR          an extracted TAV.fmu
 *   --cycles N       instantiate / fly / free N times in this process (default 1)
 *   --state K        in the first cycle take fmi2GetFMUstate after step K, fly on to the
 *                    end, fmi2SetFMUstate back and replay: the replay must be bit-identical
 *   --libpython PATH dlopen(PATH, RTLD_NOW | RTLD_GLOBAL) before loading the FMU (what a
 *                    host that embeds Python itself does)
 *   --pyinfo         after the last mission print what the FMU's Python sees (sys.prefix,
 *                    sys.path, where every imported module came from) as '# PY ' lines
 *   --dlclose        dlclose the FMU's library before exiting
 *   --logging        instantiate with loggingOn = fmi2True
 *   --keep           leave the last instance alive at exit (no fmi2Terminate / FreeInstance)
 *
 * The mission: planet 0, dynamics 1, upsilon_0 3, Lambda 4, eta 0.5 (a boost, s = 1),
 * communication steps of 0.1 until the FMU stops at orbit (fmi2DoStep returns
 * fmi2Discard and fmi2GetBooleanStatus(fmi2Terminated) is fmi2True); the '# run' line then
 * gives fmi2GetRealStatus(fmi2LastSuccessfulTime), the time up to which the last step was done.
 *
 * Exit codes: 0 ok, 1 usage, 2 cannot load the FMU, 3 fmi2Instantiate returned NULL,
 * 4 an FMI call failed, 5 the FMU-state replay differed.
 *
 * Build: gcc -std=c99 -O2 -o tav_host tav_host.c -ldl
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <limits.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* ---- FMI 2.0 types (as in fmi2TypesPlatform.h / fmi2FunctionTypes.h) ------------------ */
typedef void* fmi2Component;
typedef void* fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef const char* fmi2String;
#define fmi2True 1
#define fmi2False 0
enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending };
enum { fmi2ModelExchange, fmi2CoSimulation };
enum { fmi2DoStepStatus, fmi2PendingStatus, fmi2LastSuccessfulTime, fmi2Terminated };
typedef int fmi2Status;
typedef void (*fmi2CallbackLogger)(void*, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
typedef struct {
    fmi2CallbackLogger logger;
    void* (*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void*);
    void (*stepFinished)(void*, fmi2Status);
    void* componentEnvironment;
} fmi2CallbackFunctions;

typedef struct {
    fmi2Component (*Instantiate)(fmi2String, int, fmi2String, fmi2String,
                                 const fmi2CallbackFunctions*, fmi2Boolean, fmi2Boolean);
    void (*FreeInstance)(fmi2Component);
    fmi2Status (*SetupExperiment)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean,
                                  fmi2Real);
    fmi2Status (*EnterInitializationMode)(fmi2Component);
    fmi2Status (*ExitInitializationMode)(fmi2Component);
    fmi2Status (*Terminate)(fmi2Component);
    fmi2Status (*GetReal)(fmi2Component, const fmi2ValueReference*, size_t, fmi2Real*);
    fmi2Status (*GetInteger)(fmi2Component, const fmi2ValueReference*, size_t, fmi2Integer*);
    fmi2Status (*SetReal)(fmi2Component, const fmi2ValueReference*, size_t, const fmi2Real*);
    fmi2Status (*SetInteger)(fmi2Component, const fmi2ValueReference*, size_t,
                             const fmi2Integer*);
    fmi2Status (*DoStep)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);
    fmi2Status (*GetBooleanStatus)(fmi2Component, int, fmi2Boolean*);
    fmi2Status (*GetRealStatus)(fmi2Component, int, fmi2Real*);
    fmi2Status (*GetFMUstate)(fmi2Component, fmi2FMUstate*);
    fmi2Status (*SetFMUstate)(fmi2Component, fmi2FMUstate);
    fmi2Status (*FreeFMUstate)(fmi2Component, fmi2FMUstate*);
} Api;

/* ---- the mission ------------------------------------------------------------------------ */
#define STEP 0.1
#define MAX_STEPS 5000 /* orbit is at tau = 49.0, step 491 */

typedef struct { /* one communication point */
    int step;
    double time;
    int status;
    double upsilon, Delta, tau, event_time;
    int event;
} Row;

typedef struct {
    fmi2ValueReference planet, dynamics, upsilon_0, Lambda, eta;
    fmi2ValueReference upsilon, Delta, tau, event, event_time;
} Refs;

static char g_resources[PATH_MAX + 64];
static char g_resources_path[PATH_MAX + 16];
static int g_logging = 0;
static int g_keep_last = 0; /* --keep: exit without fmi2Terminate / fmi2FreeInstance */

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static void logger(void* env, fmi2String instance, fmi2Status status, fmi2String category,
                   fmi2String message, ...)
{
    char buf[8192];
    char *line, *save = NULL;
    int first = 1;
    va_list ap;
    (void)env;
    va_start(ap, message);
    vsnprintf(buf, sizeof buf, message, ap);
    va_end(ap);
    /* one comment line per line of the message; continuation lines start with "#   " */
    for (line = strtok_r(buf, "\n", &save); line != NULL; line = strtok_r(NULL, "\n", &save)) {
        if (first) {
            printf("# LOG %s %d %s %s\n", instance ? instance : "(null)", status,
                   category ? category : "(null)", line);
            first = 0;
        } else {
            printf("#   %s\n", line);
        }
    }
    if (first) {
        printf("# LOG %s %d %s\n", instance ? instance : "(null)", status,
               category ? category : "(null)");
    }
    fflush(stdout);
}

static char* read_text(const char* path)
{
    FILE* f = fopen(path, "rb");
    long n;
    char* text;
    if (f == NULL) return NULL;
    fseek(f, 0, SEEK_END);
    n = ftell(f);
    fseek(f, 0, SEEK_SET);
    text = malloc((size_t)n + 1);
    if (text == NULL || fread(text, 1, (size_t)n, f) != (size_t)n) {
        fclose(f);
        free(text);
        return NULL;
    }
    text[n] = '\0';
    fclose(f);
    return text;
}

/* The value of attribute `attr` in the first element that contains `anchor`. */
static int attribute(const char* xml, const char* anchor, const char* attr, char* out, size_t n)
{
    char key[128];
    const char *p = strstr(xml, anchor), *end, *q, *close;
    size_t len;
    if (p == NULL) return -1;
    while (p > xml && *p != '<') --p; /* start of the element */
    end = strchr(p, '>');
    snprintf(key, sizeof key, " %s=\"", attr);
    q = strstr(p, key);
    if (q == NULL || end == NULL || q > end) return -1;
    q += strlen(key);
    close = strchr(q, '"');
    len = (size_t)(close - q);
    if (close == NULL || len + 1 > n) return -1;
    memcpy(out, q, len);
    out[len] = '\0';
    return 0;
}

static int value_reference(const char* xml, const char* name, fmi2ValueReference* vr)
{
    char anchor[128], value[32];
    snprintf(anchor, sizeof anchor, "<ScalarVariable name=\"%s\"", name);
    if (attribute(xml, anchor, "valueReference", value, sizeof value) != 0) {
        printf("# NO_VARIABLE %s\n", name);
        return -1;
    }
    *vr = (fmi2ValueReference)strtoul(value, NULL, 10);
    return 0;
}

#define CHECK(call)                                                                         \
    do {                                                                                    \
        fmi2Status st_ = (call);                                                            \
        if (st_ != fmi2OK) {                                                                \
            printf("# CALL_FAILED %s -> %d\n", #call, st_);                               \
            fflush(stdout);                                                                 \
            return 4;                                                                       \
        }                                                                                   \
    } while (0)

static int read_row(const Api* f, fmi2Component c, const Refs* r, Row* row)
{
    fmi2ValueReference reals[4] = {r->upsilon, r->Delta, r->tau, r->event_time};
    double v[4];
    CHECK(f->GetReal(c, reals, 4, v));
    CHECK(f->GetInteger(c, &r->event, 1, &row->event));
    row->upsilon = v[0];
    row->Delta = v[1];
    row->tau = v[2];
    row->event_time = v[3];
    return 0;
}

static void print_row(int run, int pass, const Row* w)
{
    printf("%d,%d,%d,%.17g,%d,%.17g,%.17g,%.17g,%d,%.17g\n", run, pass, w->step, w->time,
           w->status, w->upsilon, w->Delta, w->tau, w->event, w->event_time);
}

static int same_row(const Row* a, const Row* b)
{
    return a->step == b->step && a->status == b->status && a->event == b->event &&
           memcmp(&a->time, &b->time, sizeof a->time) == 0 &&
           memcmp(&a->upsilon, &b->upsilon, sizeof a->upsilon) == 0 &&
           memcmp(&a->Delta, &b->Delta, sizeof a->Delta) == 0 &&
           memcmp(&a->tau, &b->tau, sizeof a->tau) == 0 &&
           memcmp(&a->event_time, &b->event_time, sizeof a->event_time) == 0;
}

/* Steps from communication point `first` until the FMU stops or communication point
 * `until` (0: no limit) is reached; rows go to out[first+1..].  Returns 0 and sets *last to
 * the final step, or an exit code. */
static int fly(const Api* f, fmi2Component c, const Refs* r, int first, int until, Row* out,
               int* last)
{
    int k, rc;
    for (k = first; k < MAX_STEPS; ++k) {
        Row* w = &out[k + 1];
        fmi2Status st = f->DoStep(c, k * STEP, STEP, fmi2False);
        w->step = k + 1;
        w->time = (k + 1) * STEP;
        w->status = st;
        if (st != fmi2OK && st != fmi2Warning && st != fmi2Discard) {
            printf("# CALL_FAILED fmi2DoStep at t = %.17g -> %d\n", k * STEP, st);
            return 4;
        }
        if ((rc = read_row(f, c, r, w)) != 0) return rc;
        if (st == fmi2Discard || k + 1 == until) {
            *last = k + 1;
            return 0;
        }
    }
    printf("# NO_STOP after %d steps\n", MAX_STEPS);
    return 4;
}

static int mission(const Api* f, const Refs* r, const char* guid, int run, int state_at)
{
    static Row rows[MAX_STEPS + 2], replay[MAX_STEPS + 2];
    char name[32];
    fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    fmi2Component c;
    fmi2Boolean terminated = fmi2False;
    fmi2Real last_successful = -1.0;
    fmi2FMUstate state = NULL;
    int k, last = 0, last2 = 0, rc, equal = 1;
    double t0 = now(), t1;
    const fmi2Integer ints[2] = {0, 1}; /* planet, dynamics */
    const fmi2ValueReference int_vr[2] = {r->planet, r->dynamics};
    const fmi2Real reals[3] = {3.0, 4.0, 0.5}; /* upsilon_0, Lambda, eta */
    const fmi2ValueReference real_vr[3] = {r->upsilon_0, r->Lambda, r->eta};

    snprintf(name, sizeof name, "tav%d", run);
    c = f->Instantiate(name, fmi2CoSimulation, guid, g_resources, &cb, fmi2False,
                       g_logging ? fmi2True : fmi2False);
    if (c == NULL) {
        printf("# INSTANTIATE_NULL\n");
        fflush(stdout);
        return 3;
    }
    t1 = now();
    CHECK(f->SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0));
    CHECK(f->EnterInitializationMode(c));
    CHECK(f->SetInteger(c, int_vr, 2, ints));
    CHECK(f->SetReal(c, real_vr, 3, reals));
    CHECK(f->ExitInitializationMode(c));
    rows[0].step = 0;
    rows[0].time = 0.0;
    rows[0].status = fmi2OK;
    if ((rc = read_row(f, c, r, &rows[0])) != 0) return rc;

    if (state_at > 0) {
        /* fly to step state_at, take the state, fly on to orbit (the reference), set the
         * state back and replay to orbit: the replay must be bit-identical */
        Row back;
        if ((rc = fly(f, c, r, 0, state_at, rows, &last)) != 0) return rc;
        if (rows[last].status == fmi2Discard) {
            printf("# STATE_STEP_TOO_LATE %d\n", state_at);
            return 4;
        }
        CHECK(f->GetFMUstate(c, &state));
        if ((rc = fly(f, c, r, state_at, 0, rows, &last)) != 0) return rc;
        CHECK(f->GetBooleanStatus(c, fmi2Terminated, &terminated));
        printf("# terminated_before_set %d\n", terminated);
        CHECK(f->SetFMUstate(c, state));
        back = rows[state_at];
        if ((rc = read_row(f, c, r, &back)) != 0) return rc;
        equal = same_row(&back, &rows[state_at]);
        printf("# restored_equal %d\n", equal);
        CHECK(f->GetBooleanStatus(c, fmi2Terminated, &terminated));
        printf("# terminated_after_set %d\n", terminated);
        if ((rc = fly(f, c, r, state_at, 0, replay, &last2)) != 0) return rc;
        CHECK(f->FreeFMUstate(c, &state));
        equal = equal && last2 == last;
        for (k = state_at + 1; equal && k <= last; ++k) equal = same_row(&replay[k], &rows[k]);
        printf("# replay_equal %d (state after step %d, replayed steps %d..%d)\n", equal,
               state_at, state_at + 1, last2);
        for (k = state_at + 1; k <= last2; ++k) print_row(run, 1, &replay[k]);
    } else if ((rc = fly(f, c, r, 0, 0, rows, &last)) != 0) {
        return rc;
    }
    for (k = 0; k <= last; ++k) print_row(run, 0, &rows[k]);
    CHECK(f->GetBooleanStatus(c, fmi2Terminated, &terminated));
    CHECK(f->GetRealStatus(c, fmi2LastSuccessfulTime, &last_successful));
    printf("# run %d terminated %d steps %d last_successful_time %.17g instantiate_s %.4f "
           "total_s %.4f\n", run, terminated, last, last_successful, t1 - t0, now() - t0);
    if (!g_keep_last) {
        CHECK(f->Terminate(c));
        f->FreeInstance(c);
    }
    fflush(stdout);
    return equal ? 0 : 5;
}

/* What the FMU's Python sees; libpython is global once fmi2Instantiate succeeded. */
static const char PYINFO[] =
    "import json, os, sys, sysconfig\n"
    "def _tav_host_info():\n"
    "    res = os.path.abspath(sys.argv_resources)\n"
    "    paths = sysconfig.get_paths()\n"
    "    std = [os.path.abspath(paths[k]) for k in ('stdlib', 'platstdlib')]\n"
    "    site = [os.path.abspath(p) for p in (paths['purelib'], paths['platlib'])]\n"
    "    origin = {}\n"
    "    for name, m in sorted(sys.modules.items()):\n"
    "        f = getattr(m, '__file__', None)\n"
    "        if not f or '.' in name:\n"
    "            continue\n"
    "        f = os.path.abspath(f)\n"
    "        if f.startswith(res + os.sep):\n"
    "            origin[name] = 'resources'\n"
    "        elif any(f.startswith(s + os.sep) for s in std) and not "
    "any(f.startswith(s + os.sep) for s in site) and 'site-packages' not in f:\n"
    "            origin[name] = 'stdlib'\n"
    "        else:\n"
    "            origin[name] = f\n"
    "    info = {'version': sys.version.split()[0], 'executable': sys.executable,\n"
    "            'prefix': sys.prefix, 'base_prefix': sys.base_prefix,\n"
    "            'exec_prefix': sys.exec_prefix, 'path': sys.path,\n"
    "            'stdlib': paths['stdlib'], 'purelib': paths['purelib'],\n"
    "            'enable_user_site': __import__('site').ENABLE_USER_SITE,\n"
    "            'no_site': sys.flags.no_site, 'origin': origin}\n"
    "    try:\n"
    "        sys.path.insert(0, res)\n"
    "        __import__('tav_fmu_fmi2')\n"
    "        info['import_entry_script'] = 'ok'\n"
    "    except BaseException as e:\n"
    "        info['import_entry_script'] = type(e).__name__ + ': ' + str(e)\n"
    "    finally:\n"
    "        sys.path.remove(res)\n"
    "    for k, v in info.items():\n"
    "        print('# PY ' + k + '=' + json.dumps(v), flush=True)\n"
    "_tav_host_info()\n"
    "del _tav_host_info\n";

static int pyinfo(void)
{
    int (*ensure)(void) = NULL;
    void (*release)(int) = NULL;
    int (*run)(const char*) = NULL;
    void* p;
    char setup[PATH_MAX + 64];
    int g, rc;
    /* memcpy: ISO C has no object-to-function pointer cast */
    if ((p = dlsym(RTLD_DEFAULT, "PyGILState_Ensure")) != NULL) memcpy(&ensure, &p, sizeof p);
    if ((p = dlsym(RTLD_DEFAULT, "PyGILState_Release")) != NULL) memcpy(&release, &p, sizeof p);
    if ((p = dlsym(RTLD_DEFAULT, "PyRun_SimpleString")) != NULL) memcpy(&run, &p, sizeof p);
    if (!ensure || !release || !run) {
        printf("# PYINFO_UNAVAILABLE\n");
        return 4;
    }
    fflush(stdout);
    g = ensure();
    snprintf(setup, sizeof setup, "import sys; sys.argv_resources = %s%s%s", "r'''",
             g_resources_path, "'''");
    rc = run(setup) || run(PYINFO) || run("del sys.argv_resources");
    release(g);
    return rc ? 4 : 0;
}

int main(int argc, char** argv)
{
    const char *dir = NULL, *libpython = NULL;
    int cycles = 1, state_at = 0, want_pyinfo = 0, want_dlclose = 0, i, rc = 0;
    char path[PATH_MAX + 256], abs_dir[PATH_MAX], id[128], guid[128];
    char* xml;
    void* h;
    Api f;
    Refs r;
    double t0 = now();

    for (i = 1; i < argc; ++i) {
        if (!strcmp(argv[i], "--cycles") && i + 1 < argc) cycles = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--state") && i + 1 < argc) state_at = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--libpython") && i + 1 < argc) libpython = argv[++i];
        else if (!strcmp(argv[i], "--pyinfo")) want_pyinfo = 1;
        else if (!strcmp(argv[i], "--dlclose")) want_dlclose = 1;
        else if (!strcmp(argv[i], "--logging")) g_logging = 1;
        else if (!strcmp(argv[i], "--keep")) g_keep_last = 1;
        else if (argv[i][0] != '-' && dir == NULL) dir = argv[i];
        else {
            fprintf(stderr, "usage: %s FMU_DIR [--cycles N] [--state K] [--libpython PATH] "
                            "[--pyinfo] [--dlclose] [--logging] [--keep]\n", argv[0]);
            return 1;
        }
    }
    if (dir == NULL || cycles < 1 || realpath(dir, abs_dir) == NULL) {
        fprintf(stderr, "usage: %s FMU_DIR ... (an extracted FMU)\n", argv[0]);
        return 1;
    }

    snprintf(path, sizeof path, "%s/modelDescription.xml", abs_dir);
    xml = read_text(path);
    if (xml == NULL || attribute(xml, "<fmiModelDescription", "guid", guid, sizeof guid) ||
        attribute(xml, "<CoSimulation", "modelIdentifier", id, sizeof id) ||
        value_reference(xml, "planet", &r.planet) ||
        value_reference(xml, "dynamics", &r.dynamics) ||
        value_reference(xml, "upsilon_0", &r.upsilon_0) ||
        value_reference(xml, "Lambda", &r.Lambda) || value_reference(xml, "eta", &r.eta) ||
        value_reference(xml, "upsilon", &r.upsilon) ||
        value_reference(xml, "Delta", &r.Delta) || value_reference(xml, "tau", &r.tau) ||
        value_reference(xml, "event", &r.event) ||
        value_reference(xml, "event_time", &r.event_time)) {
        printf("# BAD_MODEL_DESCRIPTION %s\n", path);
        return 2;
    }
    free(xml);
    /* pythonfmu strips "file://" and decodes only %20: keep the path otherwise verbatim */
    snprintf(g_resources_path, sizeof g_resources_path, "%s/resources", abs_dir);
    snprintf(g_resources, sizeof g_resources, "file://%s", g_resources_path);

    if (libpython != NULL && dlopen(libpython, RTLD_NOW | RTLD_GLOBAL) == NULL) {
        printf("# LIBPYTHON_DLOPEN_FAILED %s\n", dlerror());
        return 2;
    }
    snprintf(path, sizeof path, "%s/binaries/linux64/%s.so", abs_dir, id);
    h = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (h == NULL) {
        printf("# DLOPEN_FAILED %s\n", dlerror());
        return 2;
    }
#define LOAD(field, sym)                                                                    \
    do {                                                                                    \
        void* p_ = dlsym(h, sym);                                                           \
        if (p_ == NULL) {                                                                   \
            printf("# DLSYM_FAILED %s\n", sym);                                            \
            return 2;                                                                       \
        }                                                                                   \
        memcpy(&f.field, &p_, sizeof p_);                                                   \
    } while (0)
    LOAD(Instantiate, "fmi2Instantiate");
    LOAD(FreeInstance, "fmi2FreeInstance");
    LOAD(SetupExperiment, "fmi2SetupExperiment");
    LOAD(EnterInitializationMode, "fmi2EnterInitializationMode");
    LOAD(ExitInitializationMode, "fmi2ExitInitializationMode");
    LOAD(Terminate, "fmi2Terminate");
    LOAD(GetReal, "fmi2GetReal");
    LOAD(GetInteger, "fmi2GetInteger");
    LOAD(SetReal, "fmi2SetReal");
    LOAD(SetInteger, "fmi2SetInteger");
    LOAD(DoStep, "fmi2DoStep");
    LOAD(GetBooleanStatus, "fmi2GetBooleanStatus");
    LOAD(GetRealStatus, "fmi2GetRealStatus");
    LOAD(GetFMUstate, "fmi2GetFMUstate");
    LOAD(SetFMUstate, "fmi2SetFMUstate");
    LOAD(FreeFMUstate, "fmi2FreeFMUstate");

    printf("run,pass,step,time,status,upsilon,Delta,tau,event,event_time\n");
    for (i = 0; i < cycles && rc == 0; ++i) {
        int keep = g_keep_last;
        g_keep_last = keep && i == cycles - 1; /* only the last instance is kept */
        rc = mission(&f, &r, guid, i, i == 0 ? state_at : 0);
        g_keep_last = keep;
    }
    if (want_pyinfo && (rc == 0 || rc == 3) && dlsym(RTLD_DEFAULT, "Py_IsInitialized") != NULL) {
        int rc2 = pyinfo(); /* also after a failed fmi2Instantiate: why did it fail? */
        rc = rc ? rc : rc2;
    }
    if (want_dlclose && dlclose(h) != 0) {
        printf("# DLCLOSE_FAILED %s\n", dlerror());
        rc = rc ? rc : 4;
    }
    printf("# exit %d after %.4f s\n", rc, now() - t0);
    fflush(stdout);
    return rc;
}
