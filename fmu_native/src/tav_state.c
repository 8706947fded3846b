/*
 * tav_state.c - the FMU state serialised (see tav_logic.h): a header (magic, format version,
 * size, FMI version, instantiation token, FNV-1a checksum of the data) and the instance's data
 * as it is, refused on the way back in when anything of it does not match or is implausible.
 */
#include "tav_logic.h"

#include <stdint.h>
#include <stdio.h>
#include <string.h>

/* -- FMU state ------------------------------------------------------------------------------------------ */

#define STATE_MAGIC "TAVN"
#define STATE_VERSION 2u /* 2: dynamics 5 (a 7-component state) */

typedef struct {
    char magic[4];
    uint32_t version;
    uint32_t size;
    uint32_t fmi;
    char token[40];
    uint64_t checksum;
} StateHeader;

static uint64_t fnv1a(const unsigned char* p, size_t n)
{
    uint64_t h = 1469598103934665603ull;
    for (size_t i = 0; i < n; i++) {
        h ^= p[i];
        h *= 1099511628211ull;
    }
    return h;
}

size_t tav_serialized_size(void)
{
    return sizeof(StateHeader) + sizeof(TavData);
}

void tav_serialize(const TavData* d, unsigned char* out)
{
    StateHeader h;
    memset(&h, 0, sizeof h);
    memcpy(h.magic, STATE_MAGIC, 4);
    h.version = STATE_VERSION;
    h.size = (uint32_t)sizeof(TavData);
    h.fmi = TAV_FMI_VERSION;
    strncpy(h.token, TAV_TOKEN, sizeof h.token - 1);
    h.checksum = fnv1a((const unsigned char*)d, sizeof *d);
    memcpy(out, &h, sizeof h);
    memcpy(out + sizeof h, d, sizeof *d);
}

/* the indices a state carries must stay inside the arrays they index */
static int plausible(const TavData* d)
{
    const TavFlight* f = &d->flight;
    if (!d->has_flight) {
        return 1;
    }
    return (f->dynamics >= 1 && f->dynamics <= TAV_DYNAMICS_SPHERICAL_3D)
           && f->n == (f->dynamics < TAV_DYNAMICS_POINT_MASS        ? 3
                       : f->dynamics == TAV_DYNAMICS_SPHERICAL_3D ? 7
                                                                  : 5)
           && f->reason >= 0 && f->reason < TAV_N_EVENT_NAMES && f->solver.n == f->n
           && f->solver.event >= -1 && f->solver.event < tav_flight_n_events(f)
           && memchr(d->failure, '\0', sizeof d->failure) != NULL;
}

int tav_deserialize(const unsigned char* in, size_t size, TavData* d, char* err, size_t errsize)
{
    StateHeader h;
    const size_t want = tav_serialized_size();
    if (in == NULL || size != want) {
        snprintf(err, errsize, "the serialized state does not decode (%zu bytes, a state of this "
                 "FMU has %zu)", size, want);
        return -1;
    }
    memcpy(&h, in, sizeof h);
    if (memcmp(h.magic, STATE_MAGIC, 4) != 0 || h.version != STATE_VERSION
        || h.size != sizeof(TavData) || h.fmi != TAV_FMI_VERSION) {
        snprintf(err, errsize, "the serialized state does not decode (not a state of a native "
                 "TAV.fmu, format %u)", STATE_VERSION);
        return -1;
    }
    char token[sizeof h.token] = {0}; /* the whole field: a stray byte after the NUL counts */
    strncpy(token, TAV_TOKEN, sizeof token - 1);
    if (memcmp(h.token, token, sizeof token) != 0) {
        snprintf(err, errsize, "the serialized state belongs to another build of TAV.fmu (%.39s, "
                 "this one is %s)", h.token, TAV_TOKEN);
        return -1;
    }
    TavData tmp;
    memcpy(&tmp, in + sizeof h, sizeof tmp);
    if (fnv1a((const unsigned char*)&tmp, sizeof tmp) != h.checksum || !plausible(&tmp)) {
        snprintf(err, errsize, "the serialized state does not decode (checksum or contents "
                 "wrong: a corrupted state)");
        return -1;
    }
    if (tmp.has_flight && tmp.flight.dynamics >= TAV_DYNAMICS_SPHERICAL) {
        /* the sphere is rebuilt from the state's parameters, not taken from its bytes: its
         * indices into the atmosphere tables must stay inside them (a state is input from
         * outside), and it is a function of those parameters anyway */
        /* compared as doubles before any cast: a crafted value beyond int's range would make
         * the cast undefined */
        const double planet = tmp.value[VR_planet], atmosphere = tmp.value[VR_atmosphere];
        char why[TAV_MESSAGE];
        if (!(planet >= 1.0 && planet <= TAV_N_PLANETS && planet == floor(planet))
            || !(fabs(atmosphere) <= 1e9 && atmosphere == floor(atmosphere))
            || !tav_sphere_of_planet(&tmp.flight.sphere, (int)planet - 1, (int)atmosphere,
                                     tmp.ballistic_coefficient, tmp.value[VR_density_scale], why,
                                     sizeof why)) {
            snprintf(err, errsize, "the serialized state does not decode (checksum or contents "
                     "wrong: a corrupted state)");
            return -1;
        }
    }
    *d = tmp;
    return 0;
}
