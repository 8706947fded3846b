/*
 * tav_dop853.h - Dormand-Prince 8(5,3) with 7th-order dense output and terminal events: the C
 * twin of tavmodel/integrator.py, operation for operation (same order of every sum and
 * product), so that it returns the same doubles as the Python runtime. The stages, error norm
 * and dense coefficients are tav_dop853_kernels.h, written with tavmodel/_dop853_kernels.py by
 * tools/gen_dop853_kernels.py from one description.
 *
 * The solver runs ahead of the caller: a step is taken once, and every point inside it is
 * served from the dense output. The right-hand side is autonomous, fun(ctx, y, f), and reads
 * only y[0..m-1] (the later components are quadratures); the caller holds its inputs constant
 * and calls tav_solver_restart() when they change. A restart is cheap: the derivative waits
 * for the next step, and the next advance ends its last step on its target. The whole state is
 * this plain struct (no pointers): copying it is fmi2GetFMUstate.
 */
#ifndef TAV_DOP853_H
#define TAV_DOP853_H

#include "tav_fp.h"

#include <stddef.h>

#include "tav_constants.h"

#define TAV_NMAX 7   /* components of the state (dynamics 5 has 7) */
#define TAV_EVMAX 5  /* terminal events (orbit, rest, ground; vertical, off_track) */
#define TAV_NF 8     /* dense output row: F0 .. F6, y_old */

typedef void (*TavFun)(const void* ctx, const double* y, double* f);

typedef struct {
    TavFun fun;
    /* the event function: 0 and *g, or -1 with the message of the IntegrationError the
     * Python event raises there */
    int (*g)(const void* ctx, int event, const double* y, double* g, char* err, size_t size);
    const int* directions; /* +1 rising, -1 falling */
    int n_events;
    const void* ctx;
} TavProblem;

typedef struct {
    int n, m;    /* n equations, fun reading y[0..m-1] */
    int kernel;  /* index into TAV_KERNELS */
    double rtol, atol, max_step;
    long max_steps_per_advance;
    double h_abs;
    long n_steps, n_rejected;
    double t_old, t;
    double y_old[TAV_NMAX], y[TAV_NMAX];
    int has_f; /* f_old and f (None in Python after a restart, until the next step) */
    double f_old[TAV_NMAX], f[TAV_NMAX];
    int has_K, has_F;
    double K[TAV_N_STAGES - 1][TAV_NMAX]; /* the stages 1-11 of the last step */
    double F[TAV_NMAX][TAV_NF];
    double h_step;
    int land;  /* the next advance ends its last step on its target */
    double g_old[TAV_EVMAX]; /* direction * g at the last point: all < 0 while flying */
    int event; /* index of the event reached, -1 none */
    double event_time;
    double event_y[TAV_NMAX];
} TavSolver;

/* Solver(fun, t0, y0, rtol, atol, events, reads=m): 0, or -1 with the IntegrationError's
 * message (or the ValueError's when (n, m) has no kernel) */
int tav_solver_init(TavSolver* s, const TavProblem* p, int n, int m, double t0, const double* y0,
                    double rtol, double atol, char* err, size_t size);
/* restart(t, y): 0, or -1 (an event raised; message in err) */
int tav_solver_restart(TavSolver* s, const TavProblem* p, double t, const double* y, char* err,
                       size_t size);
/* advance(t_target): 0 and y (the event's y if *event >= 0), or -1 (message in err) with the
 * solver as it was before the call (Python's IntegrationError) */
int tav_solver_advance(TavSolver* s, const TavProblem* p, double t_target, double* y, int* event,
                       char* err, size_t size);
/* solution_at(t): 0 and the dense output on the last step, or -1 (no step covers t) */
int tav_solver_solution_at(TavSolver* s, const TavProblem* p, double t, double* y, char* err,
                           size_t size);

#endif
