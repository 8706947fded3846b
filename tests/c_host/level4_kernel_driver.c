/* The C kernel (5, 5) of the native FMU's DOP853 on a fixed right-hand side: one step, its error
 * norm and the dense-output interpolant printed as hex doubles, for
 * tests/model/test_level4_flight.py to compare bit for bit with the Python kernel. */
#include "tav_dop853.c"
#include <stdio.h>

/* the right-hand side of the Python side below, in the same operations */
static void fun(const void* ctx, const double* y, double* f)
{
    (void)ctx;
    for (int i = 0; i < 5; i++) {
        f[i] = y[(i + 1) % 5] * 0.3 - 0.2 * y[i] + 0.1 * i + y[i] * y[(i + 2) % 5] * 0.01;
    }
}

int main(void)
{
    const double y[5] = {0.3, -0.5, 2.0, 0.0, -1.25};
    double f[5], y_new[5], K[TAV_N_STAGES - 1][TAV_NMAX], f_new[5], F[TAV_NMAX][TAV_NF];
    fun(0, y, f);
    const double err = tav_step_5_5(fun, 0, y, f, 0.37, 1e-15, 1e-12, y_new, K);
    fun(0, y_new, f_new);
    tav_dense_5_5(fun, 0, y, y_new, f, f_new, K, 0.37, F);
    printf("%a\n", err);
    for (int i = 0; i < 5; i++) {
        printf("%a\n", y_new[i]);
    }
    for (int i = 0; i < 5; i++) {
        for (int c = 0; c < TAV_NF; c++) {
            printf("%a\n", F[i][c]);
        }
    }
    return 0;
}
