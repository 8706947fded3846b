/* The native FMU's level-4 atmospheres (fmu_native/src/tav_sphere.c) driven line by line from
 * stdin, for tests/native/test_native_sphere.py to compare with tavmodel.spherical.Sphere bit for bit.
 *
 *   iso MU_GROUND               tav_sphere_isothermal        -> "ok" or "err MESSAGE"
 *   planet INDEX ATMOSPHERE B K tav_sphere_of_planet (K the density_scale) -> "ok" or "err MESSAGE"
 *   mu ZETA LNM                 tav_sphere_mu                -> the double's 64 bits in hex
 *   ground                      tav_sphere_mu_ground         -> bits
 *   sound ZETA                  tav_sphere_speed_of_sound    -> bits
 *   copy                        memcpy the sphere into other storage, overwrite the old one
 *                               with 0xA5 bytes and go on with the copy -> "ok"
 * Numbers are read with strtod (Python's float.hex, inf, nan); a refused make keeps the
 * sphere as it was. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tav_sphere.h"

static void bits(double x)
{
    uint64_t u;
    memcpy(&u, &x, sizeof u);
    printf("%016llx\n", (unsigned long long)u);
}

int main(void)
{
    static TavSphere store[2];
    int cur = 0;
    char line[512], word[16], err[512];
    while (fgets(line, sizeof line, stdin)) {
        char a[128] = "", b[128] = "", c[128] = "", k[128] = "1";
        if (sscanf(line, "%15s %127s %127s %127s %127s", word, a, b, c, k) < 1) {
            continue;
        }
        TavSphere* s = &store[cur];
        if (strcmp(word, "iso") == 0 || strcmp(word, "planet") == 0) {
            const int ok = word[0] == 'i'
                               ? tav_sphere_isothermal(s, strtod(a, NULL), err, sizeof err)
                               : tav_sphere_of_planet(s, atoi(a), atoi(b), strtod(c, NULL),
                                                      strtod(k, NULL), err, sizeof err);
            if (ok) {
                puts("ok");
            } else {
                printf("err %s\n", err);
            }
        } else if (strcmp(word, "mu") == 0) {
            bits(tav_sphere_mu(s, strtod(a, NULL), strtod(b, NULL)));
        } else if (strcmp(word, "ground") == 0) {
            bits(tav_sphere_mu_ground(s));
        } else if (strcmp(word, "sound") == 0) {
            bits(tav_sphere_speed_of_sound(s, strtod(a, NULL)));
        } else if (strcmp(word, "copy") == 0) {
            unsigned char bytes[sizeof(TavSphere)]; /* as an FMU state would hold it */
            memcpy(bytes, s, sizeof bytes);
            memset(s, 0xA5, sizeof *s);
            cur = 1 - cur;
            memcpy(&store[cur], bytes, sizeof bytes);
            puts("ok");
        } else {
            printf("err unknown command %s\n", word);
        }
    }
    return 0;
}
