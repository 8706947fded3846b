/*
 * tav_layer.c - see tav_layer.h.
 */
#include "tav_layer.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "tav_checks.h"

const char* const TAV_CATEGORIES[TAV_N_CATEGORIES] = {"logEvents", "logStatusWarning",
                                                      "logStatusError"};

int tav_allowed(TavLogic* L, const TavStates* states, unsigned state, unsigned mask,
                const char* call)
{
    if (state & mask) {
        return 1;
    }
    char list[512] = "";
    size_t used = 0;
    const char* now = "?";
    for (unsigned i = 0; i < states->n; i++) {
        if (mask & (1u << i)) {
            tav_append(list, sizeof list, &used, "%s%s", used ? ", " : "", states->names[i]);
        }
        if (state == (1u << i)) {
            now = states->names[i];
        }
    }
    tav_log(L, TAV_ERROR, "logStatusError", "%s is not allowed in the FMU state %s (allowed in: "
            "%s)", call, now, used ? list : "none: TAV.fmu does not provide it");
    return 0;
}

int tav_categories(TavLogic* L, const char* call, size_t n, const char* const categories[],
                   unsigned* mask)
{
    unsigned m = 0;
    if (n == 0) {
        *mask = (1u << TAV_N_CATEGORIES) - 1;
        return 1;
    }
    if (categories == NULL) {
        tav_log(L, TAV_ERROR, "logStatusError", "%s: categories is NULL", call);
        return 0;
    }
    for (size_t k = 0; k < n; k++) {
        unsigned i = 0;
        while (i < TAV_N_CATEGORIES
               && (categories[k] == NULL || strcmp(categories[k], TAV_CATEGORIES[i]) != 0)) {
            i++;
        }
        if (i == TAV_N_CATEGORIES) {
            tav_log(L, TAV_ERROR, "logStatusError", "%s: unknown log category %s (the FMU has "
                    "logEvents, logStatusWarning, logStatusError); nothing changed", call,
                    categories[k] ? categories[k] : "NULL");
            return 0;
        }
        m |= 1u << i;
    }
    *mask = m;
    return 1;
}

int tav_log_passes(int logging_on, unsigned mask, TavStatus status, const char* category)
{
    if (status >= TAV_ERROR) {
        return 1;
    }
    if (!logging_on) {
        return 0;
    }
    for (unsigned i = 0; i < TAV_N_CATEGORIES; i++) {
        if (strcmp(category, TAV_CATEGORIES[i]) == 0) {
            return (mask & (1u << i)) != 0;
        }
    }
    return 1;
}

/* -- integers ---------------------------------------------------------------------------------- */

#define CHUNK 64

TavStatus tav_get_integers(TavLogic* L, const char* call, const char* kind, const unsigned* vr,
                           size_t n, void* out, size_t bytes)
{
    double stack[CHUNK] = {0.0};
    double* buf = n <= CHUNK ? stack : (double*)malloc(n * sizeof(double));
    if (buf == NULL) {
        tav_log(L, TAV_ERROR, "logStatusError", "%s: out of memory", call);
        return TAV_ERROR;
    }
    TavStatus s = tav_get(L, call, kind, TAV_INTEGER, vr, n, buf);
    for (size_t i = 0; i < n; i++) { /* the values are integers already (or 0 after a refusal) */
        if (bytes == sizeof(int64_t)) {
            ((int64_t*)out)[i] = (int64_t)buf[i];
        } else {
            ((int32_t*)out)[i] = (int32_t)buf[i];
        }
    }
    if (buf != stack) {
        free(buf);
    }
    return s;
}

TavStatus tav_set_integers(TavLogic* L, const char* call, const char* kind, const unsigned* vr,
                           size_t n, const void* in, size_t bytes)
{
    double stack[CHUNK] = {0.0};
    double* buf = n <= CHUNK ? stack : (double*)malloc(n * sizeof(double));
    if (buf == NULL) {
        tav_log(L, TAV_ERROR, "logStatusError", "%s: out of memory", call);
        return TAV_ERROR;
    }
    for (size_t i = 0; i < n; i++) {
        buf[i] = bytes == sizeof(int64_t) ? (double)((const int64_t*)in)[i]
                                          : (double)((const int32_t*)in)[i];
    }
    TavStatus s = tav_set(L, call, kind, TAV_INTEGER, vr, n, buf);
    if (buf != stack) {
        free(buf);
    }
    return s;
}

/* -- FMU states -------------------------------------------------------------------------------- */

#define FMU_STATE_MAGIC 0x53544154u

typedef struct {
    uint32_t magic;
    TavData data;
} FmuState;

static FmuState* checked(TavLogic* L, const char* call, const void* state)
{
    FmuState* s = (FmuState*)state;
    if (s == NULL || s->magic != FMU_STATE_MAGIC) {
        tav_log(L, TAV_ERROR, "logStatusError", "%s refused, state kept: not an FMU state of "
                "this FMU", call);
        return NULL;
    }
    return s;
}

static FmuState* new_state(TavLogic* L, const char* call)
{
    FmuState* s = (FmuState*)calloc(1, sizeof *s);
    if (s == NULL) {
        tav_log(L, TAV_ERROR, "logStatusError", "%s: out of memory", call);
        return NULL;
    }
    s->magic = FMU_STATE_MAGIC;
    return s;
}

TavStatus tav_state_get(TavLogic* L, const char* call, void** state)
{
    if (state == NULL) {
        tav_log(L, TAV_ERROR, "logStatusError", "%s: the FMU state pointer is NULL", call);
        return TAV_ERROR;
    }
    FmuState* s = (FmuState*)*state;
    if (s == NULL) { /* else the master hands back one of ours to overwrite */
        s = new_state(L, call);
    } else {
        s = checked(L, call, s);
    }
    if (s == NULL) {
        return TAV_ERROR;
    }
    s->data = L->d;
    *state = s;
    return TAV_OK;
}

TavStatus tav_state_set(TavLogic* L, const char* call, const void* state)
{
    const FmuState* s = checked(L, call, state);
    if (s == NULL) {
        return TAV_ERROR;
    }
    const int initialized = L->d.initialized; /* the parameters stay fixed (or free) */
    L->d = s->data;
    L->d.initialized = initialized;
    L->preview_dirty = 1;
    tav_rhs_changed(L);
    return TAV_OK;
}

TavStatus tav_state_free(TavLogic* L, const char* call, void** state)
{
    if (state == NULL || *state == NULL) {
        return TAV_OK;
    }
    FmuState* s = checked(L, call, *state);
    if (s == NULL) {
        return TAV_ERROR;
    }
    s->magic = 0;
    free(s);
    *state = NULL;
    return TAV_OK;
}

TavStatus tav_state_serialize(TavLogic* L, const char* call, const void* state,
                              unsigned char* out, size_t size)
{
    const FmuState* s = checked(L, call, state);
    if (s == NULL) {
        return TAV_ERROR;
    }
    if (out == NULL || size < tav_serialized_size()) {
        tav_log(L, TAV_ERROR, "logStatusError", "%s: %zu bytes given, the state needs %zu", call,
                out == NULL ? (size_t)0 : size, tav_serialized_size());
        return TAV_ERROR;
    }
    tav_serialize(&s->data, out);
    return TAV_OK;
}

TavStatus tav_state_deserialize(TavLogic* L, const char* call, const unsigned char* in,
                                size_t size, void** state)
{
    char err[TAV_MESSAGE];
    FmuState tmp;
    if (state == NULL) {
        tav_log(L, TAV_ERROR, "logStatusError", "%s: the FMU state pointer is NULL", call);
        return TAV_ERROR;
    }
    if (tav_deserialize(in, size, &tmp.data, err, sizeof err) != 0) {
        tav_log(L, TAV_ERROR, "logStatusError", "%s refused: %s", call, err);
        return TAV_ERROR;
    }
    FmuState* s = new_state(L, call);
    if (s == NULL) {
        return TAV_ERROR;
    }
    s->data = tmp.data;
    *state = s;
    return TAV_OK;
}

int tav_state_terminated(const TavLogic* L)
{
    return L->d.terminated;
}
