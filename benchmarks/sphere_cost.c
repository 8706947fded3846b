/* Nanoseconds per tav_sphere_mu call (fmu_native/src/tav_sphere.c) for each planet and
 * atmosphere, against the bare isothermal exp() (mu_ground exp(-zeta - ln m), inline), in one
 * run: see sphere_cost.py, which builds and runs this.
 *
 *   sphere_cost N REPEATS   -> one line per case: name, ns per call on random points, ns per
 *                              call along a descent (zeta falling smoothly), checksum
 * Points: zeta in [0, 15] (the flight's range: 0-125 km on Earth), ln m in [-0.5, 0]. */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "tav_sphere.h"

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

static volatile double sink;

/* best ns per call over the repeats; s NULL: the inline exp */
static double cost(const TavSphere* s, double mu_ground, const double* z, const double* l,
                   int n, int repeats)
{
    double best = INFINITY;
    for (int r = 0; r < repeats; r++) {
        double acc = 0.0;
        const double t0 = now();
        if (s) {
            for (int i = 0; i < n; i++) {
                acc += tav_sphere_mu(s, z[i], l[i]);
            }
        } else {
            for (int i = 0; i < n; i++) {
                acc += mu_ground * exp(-z[i] - l[i]);
            }
        }
        const double dt = now() - t0;
        sink = acc;
        if (dt < best) {
            best = dt;
        }
    }
    return best / n * 1e9;
}

int main(int argc, char** argv)
{
    const int n = argc > 1 ? atoi(argv[1]) : 100000;
    const int repeats = argc > 2 ? atoi(argv[2]) : 20;
    double* zr = malloc(sizeof(double) * n);
    double* lr = malloc(sizeof(double) * n);
    double* zd = malloc(sizeof(double) * n);
    double* ld = malloc(sizeof(double) * n);
    if (!zr || !lr || !zd || !ld) {
        return 1;
    }
    srand(20261216);
    for (int i = 0; i < n; i++) {
        zr[i] = 15.0 * rand() / RAND_MAX;
        lr[i] = -0.5 * rand() / RAND_MAX;
        zd[i] = 15.0 * (1.0 - (double)i / n);
        ld[i] = -0.5 * i / n;
    }
    static const char* planets[] = {"Earth", "Mars", "Venus", "Titan"};
    static const char* atmospheres[] = {"isothermal", "standard"};
    char err[256];
    TavSphere s;
    printf("exp inline %.2f %.2f\n", cost(NULL, 0.37, zr, lr, n, repeats),
           cost(NULL, 0.37, zd, ld, n, repeats));
    for (int p = 0; p < 4; p++) {
        for (int a = 0; a < 2; a++) {
            if (!tav_sphere_of_planet(&s, p, a, 300.0, err, sizeof err)) {
                fprintf(stderr, "%s\n", err);
                return 1;
            }
            printf("%s %s %.2f %.2f\n", planets[p], atmospheres[a],
                   cost(&s, 0.0, zr, lr, n, repeats), cost(&s, 0.0, zd, ld, n, repeats));
        }
    }
    free(zr);
    free(lr);
    free(zd);
    free(ld);
    return 0;
}
