/*
 * fuzz_native.c - random FMI call sequences against the native TAV.fmu, for a build with
 * -fsanitize=address,undefined (tests/native/test_native_sanitize.py). Linked with the FMU's own
 * sources (FMI 2.0 with -DFUZZ_FMI=2, FMI 3.0 with -DFUZZ_FMI=3), so that the sanitizers see
 * every line of it.
 *
 *   fuzz_native SEED CASES
 *
 * Each case: instantiate (Co-Simulation or Model Exchange; now and then with a wrong token),
 * random parameters and inputs (any value reference, NaN, inf, huge, subnormal), a start time,
 * the initialisation, then random calls - steps of any size, input changes, gets of everything,
 * FMU states taken, restored, serialised, corrupted and deserialised, the Model Exchange calls,
 * calls in the wrong state, resets - and free. After every call it checks what the FMU
 * promises: no status beyond Error, every table value finite; and once per Co-Simulation case a
 * replay from an FMU state must give the same values bit for bit.
 *
 * Prints one summary line; exit 0 when every check held, 1 otherwise (the first failure is
 * printed). The sanitizers report on stderr (and end the process, halt_on_error).
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#if FUZZ_FMI == 2
#include "fmi2Functions.h"
#else
#include "fmi3Functions.h"
#endif
#include "tav_variables.h"

static uint64_t rng_state;

static uint64_t next_u64(void)
{
    uint64_t x = rng_state; /* xorshift64* */
    x ^= x >> 12;
    x ^= x << 25;
    x ^= x >> 27;
    rng_state = x;
    return x * 2685821657736338717ull;
}

static double uniform(void) { return (double)(next_u64() >> 11) / 9007199254740992.0; }
static int below(int n) { return (int)(next_u64() % (uint64_t)n); }
static double span(double lo, double hi) { return lo + (hi - lo) * uniform(); }

static double odd_value(void)
{
    static const double odd[] = {0.0, -0.0, 1.0, -1.0, 1e300, -1e300, 5e-324, 1e-300, 100.0, 1e-6};
    switch (below(4)) {
    case 0: return NAN;
    case 1: return below(2) ? INFINITY : -INFINITY;
    default: return odd[below((int)(sizeof odd / sizeof odd[0]))];
    }
}

/* a value for a variable: mostly plausible, sometimes anything */
static double value_for(unsigned vr)
{
    if (below(10) == 0) {
        return odd_value();
    }
    switch (vr) {
    case VR_eta: return below(3) ? span(0, 2) : span(-1, 120);
    case VR_Lambda: return pow(10.0, span(-7, 2.1));
    case VR_dynamics: return 1 + below(5) + (below(12) == 0 ? 2 : 0);
    case VR_rotation: return below(3) + (below(12) == 0 ? 2 : 0);
    case VR_atmosphere: return below(2) + (below(12) == 0 ? 1 : 0);
    case VR_planet: return below(5) + (below(12) == 0 ? 3 : 0);
    case VR_upsilon_0: return span(0.05, 20);
    case VR_theta_0: return span(-1.6, 1.6);
    case VR_mu_0: return pow(10.0, span(-6, 1));
    case VR_upsilon_o: return span(2, 25);
    case VR_i_sp: return pow(10.0, span(-6, 3));
    case VR_rtol: return pow(10.0, span(-13, -3));
    case VR_upsilon_rest: return pow(10.0, span(-2, 0));
    case VR_V_0: return span(100, 8000);
    case VR_h_0: return span(0, 120e3);
    case VR_ballistic_coefficient: return pow(10.0, span(0, 5));
    case VR_I_sp: return pow(10.0, span(0, 3.5));
    case VR_V_rest: return pow(10.0, span(0, 2.5));
    case VR_gravity: return below(2) + (below(12) == 0 ? 2 : 0);
    case VR_latitude_0: return span(-1.6, 1.6);
    case VR_heading_0: return span(-0.1, 6.4);
    case VR_sigma: return span(-4, 4);
    default: return span(-10, 10);
    }
}

static long calls, errors, failures, level4_flights, level5_flights;
static char first_failure[512];

static void fail(const char* what, long k)
{
    failures++;
    if (failures == 1) {
        snprintf(first_failure, sizeof first_failure, "%s (call %ld)", what, k);
    }
}

static void check_status(int status, const char* fn)
{
    calls++;
    if (status == 3) {
        errors++;
    }
    if (status < 0 || status > 3) {
        fail(fn, calls);
    }
}

/* ---------------------------------------------------------------------------------------- */
#if FUZZ_FMI == 2

typedef fmi2Component Inst;
typedef fmi2FMUstate State;

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...)
{
    (void)env, (void)name, (void)status, (void)category, (void)message;
}

static const fmi2CallbackFunctions CALLBACKS = {logger, calloc, free, NULL, NULL};

static Inst inst_new(int me, int bad_token)
{
    return fmi2Instantiate("fuzz", me ? fmi2ModelExchange : fmi2CoSimulation,
                           bad_token ? "{not-the-guid}" : TAV_TOKEN, "", &CALLBACKS, 0,
                           below(2));
}

static void inst_free(Inst c) { fmi2FreeInstance(c); }
static int enter_init(Inst c, double t0)
{
    check_status(fmi2SetupExperiment(c, 0, 0.0, t0, 0, 0.0), "setup");
    return fmi2EnterInitializationMode(c);
}
static int exit_init(Inst c) { return fmi2ExitInitializationMode(c); }
static int set_value(Inst c, unsigned vr, double v)
{
    if (vr < TAV_N_VR && TAV_VARIABLES[vr].name && TAV_VARIABLES[vr].type == TAV_INTEGER) {
        int i = isfinite(v) && fabs(v) < 1e9 ? (int)v : 7;
        return fmi2SetInteger(c, &vr, 1, &i);
    }
    return fmi2SetReal(c, &vr, 1, &v);
}
static int get_real(Inst c, const unsigned* vr, size_t n, double* out)
{
    return fmi2GetReal(c, vr, n, out);
}
static int get_int(Inst c, unsigned vr, double* out)
{
    int i = 0;
    int s = fmi2GetInteger(c, &vr, 1, &i);
    *out = i;
    return s;
}
static int do_step(Inst c, double t, double h) { return fmi2DoStep(c, t, h, 0); }
static int get_state(Inst c, State* s) { return fmi2GetFMUstate(c, s); }
static int set_state(Inst c, State s) { return fmi2SetFMUstate(c, s); }
static int free_state(Inst c, State* s) { return fmi2FreeFMUstate(c, s); }
static int serialize(Inst c, State s, unsigned char** blob, size_t* size)
{
    int st = fmi2SerializedFMUstateSize(c, s, size);
    if (st != 0) {
        return st;
    }
    *blob = (unsigned char*)malloc(*size);
    return fmi2SerializeFMUstate(c, s, (fmi2Byte*)*blob, *size);
}
static int deserialize(Inst c, const unsigned char* blob, size_t size, State* s)
{
    return fmi2DeSerializeFMUstate(c, (const fmi2Byte*)blob, size, s);
}
static int terminate(Inst c) { return fmi2Terminate(c); }
static int reset(Inst c) { return fmi2Reset(c); }
static int me_random_call(Inst c, double* x, double* t)
{
    fmi2EventInfo info;
    fmi2Boolean enter, term;
    double dx[TAV_N_STATES], z[TAV_N_INDICATORS];
    switch (below(9)) {
    case 0: return fmi2EnterEventMode(c);
    case 1: return fmi2NewDiscreteStates(c, &info);
    case 2: return fmi2EnterContinuousTimeMode(c);
    case 3: *t += span(0, 2); return fmi2SetTime(c, below(20) ? *t : odd_value());
    case 4:
        for (int i = 0; i < TAV_N_STATES; i++) {
            x[i] += below(8) ? span(-0.1, 0.1) : odd_value();
        }
        return fmi2SetContinuousStates(c, x, below(15) ? TAV_N_STATES : 4);
    case 5: return fmi2GetDerivatives(c, dx, TAV_N_STATES);
    case 6: return fmi2GetEventIndicators(c, z, below(15) ? TAV_N_INDICATORS : 2);
    case 7: return fmi2CompletedIntegratorStep(c, 1, &enter, &term);
    default: return fmi2GetContinuousStates(c, x, TAV_N_STATES);
    }
}

#else /* FMI 3.0 */

typedef fmi3Instance Inst;
typedef fmi3FMUState State;

static void logger(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category,
                   fmi3String message)
{
    (void)env, (void)status, (void)category, (void)message;
}

static Inst inst_new(int me, int bad_token)
{
    const char* token = bad_token ? "{not-the-token}" : TAV_TOKEN;
    if (me) {
        return fmi3InstantiateModelExchange("fuzz", token, "", 0, below(2), NULL, logger);
    }
    return fmi3InstantiateCoSimulation("fuzz", token, "", 0, below(2), below(20) == 0, below(2),
                                       NULL, 0, NULL, logger, NULL);
}

static void inst_free(Inst c) { fmi3FreeInstance(c); }
static int enter_init(Inst c, double t0) { return fmi3EnterInitializationMode(c, 0, 0.0, t0, 0, 0.0); }
static int exit_init(Inst c) { return fmi3ExitInitializationMode(c); }
static int set_value(Inst c, unsigned vr, double v)
{
    if (vr < TAV_N_VR && TAV_VARIABLES[vr].name && TAV_VARIABLES[vr].type == TAV_INTEGER) {
        fmi3Int64 i = isfinite(v) && fabs(v) < 1e15 ? (fmi3Int64)v : 7;
        return fmi3SetInt64(c, &vr, 1, &i, below(20) ? 1 : 2);
    }
    return fmi3SetFloat64(c, &vr, 1, &v, 1);
}
static int get_real(Inst c, const unsigned* vr, size_t n, double* out)
{
    return fmi3GetFloat64(c, vr, n, out, n);
}
static int get_int(Inst c, unsigned vr, double* out)
{
    fmi3Int64 i = 0;
    int s = fmi3GetInt64(c, &vr, 1, &i, 1);
    *out = (double)i;
    return s;
}
static int do_step(Inst c, double t, double h)
{
    fmi3Boolean ev, term, early;
    double last;
    int s = fmi3DoStep(c, t, h, 0, &ev, &term, &early, &last);
    return s == 0 && term ? 2 : s; /* a stop, as FMI 2.0's Discard */
}
static int get_state(Inst c, State* s) { return fmi3GetFMUState(c, s); }
static int set_state(Inst c, State s) { return fmi3SetFMUState(c, s); }
static int free_state(Inst c, State* s) { return fmi3FreeFMUState(c, s); }
static int serialize(Inst c, State s, unsigned char** blob, size_t* size)
{
    int st = fmi3SerializedFMUStateSize(c, s, size);
    if (st != 0) {
        return st;
    }
    *blob = (unsigned char*)malloc(*size);
    return fmi3SerializeFMUState(c, s, *blob, *size);
}
static int deserialize(Inst c, const unsigned char* blob, size_t size, State* s)
{
    return fmi3DeserializeFMUState(c, blob, size, s);
}
static int terminate(Inst c) { return fmi3Terminate(c); }
static int reset(Inst c) { return fmi3Reset(c); }
static int me_random_call(Inst c, double* x, double* t)
{
    fmi3Boolean a, b, cc, d, e;
    double next;
    double dx[TAV_N_STATES], z[TAV_N_INDICATORS];
    switch (below(9)) {
    case 0: return fmi3EnterEventMode(c);
    case 1: return fmi3UpdateDiscreteStates(c, &a, &b, &cc, &d, &e, &next);
    case 2: return fmi3EnterContinuousTimeMode(c);
    case 3: *t += span(0, 2); return fmi3SetTime(c, below(20) ? *t : odd_value());
    case 4:
        for (int i = 0; i < TAV_N_STATES; i++) {
            x[i] += below(8) ? span(-0.1, 0.1) : odd_value();
        }
        return fmi3SetContinuousStates(c, x, below(15) ? TAV_N_STATES : 4);
    case 5: return fmi3GetContinuousStateDerivatives(c, dx, TAV_N_STATES);
    case 6: return fmi3GetEventIndicators(c, z, below(15) ? TAV_N_INDICATORS : 2);
    case 7: return fmi3CompletedIntegratorStep(c, 1, &a, &b);
    default: return fmi3GetContinuousStates(c, x, TAV_N_STATES);
    }
}
#endif

/* ---------------------------------------------------------------------------------------- */

static unsigned TABLE_REALS[TAV_N_TABLE]; /* the outputs, inputs, calculated parameters */
static size_t N_TABLE_REALS;

/* the Real outputs, inputs and calculated parameters, read and checked finite (when the get is
 * allowed) */
static void read_all(Inst c, double* out)
{
    int s = get_real(c, TABLE_REALS, N_TABLE_REALS, out);
    check_status(s, "get");
    if (s == 0) {
        for (size_t i = 0; i < N_TABLE_REALS; i++) {
            if (!isfinite(out[i])) {
                char what[128];
                snprintf(what, sizeof what, "non-finite %s = %g", TAV_VARIABLES[TABLE_REALS[i]].name,
                         out[i]);
                fail(what, calls);
            }
        }
    }
    double ev;
    check_status(get_int(c, VR_event, &ev), "get event");
}

static long replays, replay_mismatches, corrupted_refused;

static void fuzz_case(void)
{
    const int me = below(3) == 0;
    Inst c = inst_new(me, below(30) == 0);
    calls++;
    if (c == NULL) {
        return; /* a wrong token (or event mode asked for in FMI 3.0 CS) is refused: fine */
    }
    double values[TAV_N_VR];
    for (int k = below(6); k > 0; k--) { /* in Instantiated */
        unsigned vr = (unsigned)below(TAV_N_VR + 3);
        check_status(set_value(c, vr, value_for(vr)), "pre set");
    }
    double t = below(10) ? span(-10, 100) : odd_value();
    check_status(enter_init(c, t), "enter");
    if (!isfinite(t)) {
        t = 0.0;
    }
    if (below(3) == 0) { /* a level-4 or -5 start (below every planet's circular speed),
                            * perturbed */
        const unsigned vrs[] = {VR_planet,     VR_dynamics, VR_rotation, VR_atmosphere,
                                VR_V_0,        VR_h_0,      VR_latitude_0, VR_heading_0,
                                VR_gravity,    VR_sigma};
        double vals[10]; /* drawn in order: an initializer's order of evaluation is unspecified */
        vals[0] = 1 + below(4);
        vals[1] = 4 + below(2);
        vals[2] = below(vals[1] == 5 ? 2 : 3);
        vals[3] = below(2);
        vals[4] = span(200, 1500);
        vals[5] = span(0, 120e3);
        vals[6] = vals[1] == 5 ? span(-1.5707963267948966, 1.5707963267948966) : 0.0;
        vals[7] = vals[1] == 5 ? span(0, 6.28) : 1.5707963267948966;
        vals[8] = vals[1] == 5 ? below(2) : 0;
        vals[9] = vals[1] == 5 ? span(-3, 3) : 0.0;
        for (int i = 0; i < 10; i++) {
            check_status(set_value(c, vrs[i], vals[i]), "level-4/5 set");
        }
    }
    for (int k = below(12); k > 0; k--) {
        unsigned vr = below(4) ? (unsigned)below(TAV_N_TABLE) : (unsigned)below(TAV_N_VR + 5);
        check_status(set_value(c, vr, value_for(vr)), "init set");
        if (below(3) == 0) {
            read_all(c, values);
        }
    }
    const int exit_status = exit_init(c);
    check_status(exit_status, "exit");
    double dynamics = 0.0;
    if (exit_status == 0 && get_int(c, VR_dynamics, &dynamics) == 0 && dynamics == 4.0) {
        level4_flights++; /* a level-4 flight started: the sphere and the (5, 5) kernel run */
    }
    if (exit_status == 0 && dynamics == 5.0) {
        level5_flights++; /* a level-5 flight: the track frame and the (7, 7) kernel run */
    }
    State saved = NULL;
    double t_saved = 0;
    double x[TAV_N_STATES] = {1, 0, 0, 0, 0};
    const int n_ops = 5 + below(60);
    for (int k = 0; k < n_ops; k++) {
        const int op = below(100);
        if (me && op < 50) {
            check_status(me_random_call(c, x, &t), "me");
        } else if (op < 50) {
            double h = below(12) ? pow(10.0, span(-4, 0.7)) : (below(2) ? -span(0, 1) : odd_value());
            if (below(200) == 0) {
                h = pow(10.0, span(3, 300)); /* huge: integrated to the first stop or budget */
            }
            int s = do_step(c, t, h);
            check_status(s, "step");
            if (s == 0) {
                t += h;
            }
        } else if (op < 65) {
            unsigned vr = below(5) ? (unsigned)(VR_eta + below(2)) : (unsigned)below(TAV_N_VR + 3);
            check_status(set_value(c, vr, value_for(vr)), "set");
        } else if (op < 80) {
            read_all(c, values);
        } else if (op < 86) {
            if (saved == NULL || below(2)) {
                check_status(get_state(c, &saved), "get state");
                t_saved = t;
            } else {
                check_status(set_state(c, saved), "set state");
                t = t_saved;
            }
        } else if (op < 93 && saved != NULL) {
            unsigned char* blob = NULL;
            size_t size = 0;
            int s = serialize(c, saved, &blob, &size);
            check_status(s, "serialize");
            if (s == 0 && blob != NULL) {
                size_t use = size;
                const int how = below(4);
                if (how == 1) {
                    use = (size_t)below((int)size); /* truncated */
                } else if (how == 2) {
                    blob[below((int)size)] ^= (unsigned char)(1u << below(8)); /* a bit flipped */
                } else if (how == 3) {
                    memset(blob, 0xA5, size); /* garbage */
                }
                State other = NULL;
                s = deserialize(c, blob, use, &other);
                check_status(s, "deserialize");
                if (how != 0 && s != 3) {
                    fail("a corrupted state was taken", calls);
                }
                corrupted_refused += how != 0 && s == 3;
                if (s == 0) {
                    check_status(set_state(c, other), "set deserialized");
                    t = t_saved;
                    check_status(free_state(c, &other), "free state");
                }
            }
            free(blob);
        } else if (op < 96) {
            check_status(terminate(c), "terminate");
        } else if (op < 98) {
            check_status(reset(c), "reset");
            check_status(enter_init(c, 0.0), "enter after reset");
            check_status(exit_init(c), "exit after reset");
            t = 0.0;
        } else {
            check_status(exit_init(c), "exit again"); /* in the wrong state */
        }
    }
    /* a replay from an FMU state: the same steps give the same values, bit for bit */
    if (!me && saved != NULL && set_state(c, saved) == 0) {
        double h[8], a[8][TAV_N_TABLE], b[8][TAV_N_TABLE];
        int st_a[8], st_b[8];
        for (int i = 0; i < 8; i++) {
            h[i] = pow(10.0, span(-3, 0));
        }
        for (int pass = 0; pass < 2; pass++) {
            double tt = t_saved;
            if (pass == 1) {
                check_status(set_state(c, saved), "replay set");
            }
            for (int i = 0; i < 8; i++) {
                int s = do_step(c, tt, h[i]);
                if (s == 0) {
                    tt += h[i];
                }
                (pass ? st_b : st_a)[i] = s;
                memset(pass ? b[i] : a[i], 0, sizeof a[i]);
                get_real(c, TABLE_REALS, N_TABLE_REALS, pass ? b[i] : a[i]);
            }
        }
        replays++;
        if (memcmp(st_a, st_b, sizeof st_a) != 0 || memcmp(a, b, sizeof a) != 0) {
            replay_mismatches++;
            fail("a replay from an FMU state differed", calls);
        }
    }
    if (saved != NULL) {
        check_status(free_state(c, &saved), "free state");
    }
    inst_free(c);
}

int main(int argc, char** argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: %s SEED CASES\n", argv[0]);
        return 2;
    }
    rng_state = strtoull(argv[1], NULL, 10) * 0x9E3779B97F4A7C15ull + 1;
    const long cases = atol(argv[2]);
    for (unsigned vr = 0; vr < TAV_N_TABLE; vr++) { /* what the FMU promises finite */
        const TavCausality k = TAV_VARIABLES[vr].causality;
        if (TAV_VARIABLES[vr].type == TAV_REAL && (k == TAV_OUTPUT || k == TAV_INPUT
                                                   || k == TAV_CALCULATED)) {
            TABLE_REALS[N_TABLE_REALS++] = vr;
        }
    }
    for (long i = 0; i < cases; i++) {
        fuzz_case();
    }
    printf("{\"fmi\": %d, \"cases\": %ld, \"calls\": %ld, \"errors\": %ld, \"replays\": %ld, "
           "\"replay_mismatches\": %ld, \"corrupted_refused\": %ld, \"level4_flights\": %ld, "
           "\"level5_flights\": %ld, \"failures\": %ld, \"first_failure\": \"%s\"}\n", FUZZ_FMI,
           cases, calls, errors, replays, replay_mismatches, corrupted_refused, level4_flights,
           level5_flights, failures, first_failure);
    return failures == 0 ? 0 : 1;
}
