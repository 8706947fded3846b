/*
 * tav_flight.c - see tav_flight.h. Each function is the method of tavmodel.flight.Flight with
 * the same name; every formula is a generated function of tav_equations.h.
 */
#include "tav_flight.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "tav_checks.h"
#include "tav_equations.h"

/* Python's min(a, b): the first argument unless the second is strictly smaller */
static double py_min(double a, double b) { return b < a ? b : a; }

#define R(buf, x) (tav_repr((buf), sizeof(buf), (x)), (buf))

/* Flight._events(): orbit (rising), rest (falling), ground (rising, planet mode only; always at
 * dynamics 4 and 5, spherical.flight_events), and at dynamics 5 vertical and off_track (rising,
 * spherical3d.flight_events_3d) */
const int TAV_EVENT_DIRECTIONS[TAV_EVMAX] = {+1, -1, +1, +1, +1};
const int TAV_EVENT_CODES[TAV_EVMAX] = {TAV_EVENT_ORBIT, TAV_EVENT_REST, TAV_EVENT_GROUND,
                                        TAV_EVENT_VERTICAL, TAV_EVENT_OFF_TRACK};

int tav_check_inputs(double eta, double Lambda, char* err, size_t size)
{
    return tav_check_interval(err, size, "eta", eta, TAV_ETA_MIN, TAV_ETA_MAX, 0, 0, "")
           && tav_check_interval(err, size, "Lambda", Lambda, TAV_LAMBDA_MIN, TAV_LAMBDA_MAX, 0,
                                 0, "");
}

/* -- model (Flight._rhs, Flight._events) ------------------------------------------------------ */

void tav_flight_rhs(const TavFlight* fl, const double* y, double* f)
{
    const double eta = fl->eta, Lam = fl->Lambda, v_o = fl->upsilon_o;
    const double i_sp = fl->i_sp, g = fl->g_ratio;
    if (fl->dynamics == TAV_DYNAMICS_SIMPLE) {
        const double v = y[0];
        f[0] = eq_dv_dtau_VI1(v, eta, Lam, v_o);
        f[1] = v;
        f[2] = fl->dlnm;
    } else if (fl->dynamics == TAV_DYNAMICS_EQUILIBRIUM) {
        const double v = y[0];
        if (eq_theta_V11_divides_by_zero(v, eta, Lam, v_o, i_sp, g)) {
            f[0] = f[1] = f[2] = INFINITY; /* v = v_o exactly, only in a trial stage */
            return;
        }
        const double theta = eq_theta_V11(v, eta, Lam, v_o, i_sp, g);
        f[0] = eq_dv_dtau_V6(v, theta, eta, Lam, v_o);
        f[1] = v;
        f[2] = fl->dlnm;
    } else if (fl->dynamics == TAV_DYNAMICS_SPHERICAL_3D) { /* spherical3d.flight_rhs_3d's f */
        const double v = y[0], theta = y[1], psi = y[2], zeta = y[3], lam = y[4], phi = y[5];
        double mu;
        /* a trial stage far outside (Python: v = 0, zeta below ZETA_TRIAL_MIN, NaN or +inf,
         * theta or phi through the singular points, mu inf; sin/cos of an infinite psi or lam
         * raise ValueError): reject the step */
        if (v == 0.0 || !(zeta >= TAV_ZETA_TRIAL_MIN && zeta < INFINITY)
            || !(-TAV_THETA_TRIAL_MAX < theta && theta < TAV_THETA_TRIAL_MAX)
            || !(-TAV_PHI_TRIAL_MAX < phi && phi < TAV_PHI_TRIAL_MAX)
            || (mu = tav_sphere_mu(&fl->sphere, zeta, y[6])) == INFINITY || isinf(psi)
            || isinf(lam)) {
            for (int i = 0; i < 7; i++) {
                f[i] = INFINITY;
            }
            return;
        }
        const double* k = fl->track.axis;
        s3d_point_mass_rates_3d(v, theta, psi, zeta, lam, phi, mu, eta, fl->lift_up,
                                fl->lift_right, v_o, fl->omega, k[0], k[1], k[2], fl->j2,
                                fl->dlnm, f);
    } else if (fl->dynamics == TAV_DYNAMICS_SPHERICAL) { /* spherical.flight_rhs's f */
        const double v = y[0], theta = y[1], zeta = y[2];
        double mu;
        /* a trial stage far outside (Python: v = 0, zeta below ZETA_TRIAL_MIN, NaN or +inf, mu
         * inf; sin/cos of an infinite theta raise ValueError): reject the step */
        if (v == 0.0 || !(zeta >= TAV_ZETA_TRIAL_MIN && zeta < INFINITY)
            || (mu = tav_sphere_mu(&fl->sphere, zeta, y[4])) == INFINITY || isinf(theta)) {
            for (int i = 0; i < 5; i++) {
                f[i] = INFINITY;
            }
            return;
        }
        sph_point_mass_rates(v, theta, zeta, mu, eta, Lam, v_o, fl->omega, fl->dlnm, f);
    } else {
        const double v = y[0], theta = y[1], lnmu = y[2];
        /* a trial stage far outside (Python: mu overflows, 1/v; sin/cos of an infinite theta
         * raise ValueError): reject the step */
        if (lnmu > TAV_EXPONENT_CAP || v == 0.0 || isinf(theta)) {
            for (int i = 0; i < 5; i++) {
                f[i] = INFINITY;
            }
            return;
        }
        const double mu = exp(lnmu);
        f[0] = eq_dv_dtau_IV4(v, theta, mu, eta);
        f[1] = eq_dtheta_dtau_IV5(v, theta, mu, Lam, v_o);
        f[2] = eq_dlnmu_dtau_IV9(v, theta, eta, i_sp, g);
        f[3] = eq_dDelta_dtau(v, theta);
        f[4] = fl->dlnm;
    }
}

int tav_flight_n_events(const TavFlight* fl)
{
    return fl->dynamics == TAV_DYNAMICS_SPHERICAL_3D ? 5 : fl->has_ground ? 3 : 2;
}

double tav_flight_event(const TavFlight* fl, int event, const double* y)
{
    if (fl->dynamics == TAV_DYNAMICS_SPHERICAL_3D) { /* spherical3d.flight_events_3d */
        const double v_o = fl->upsilon_o;
        const double* k = fl->track.axis;
        switch (event) {
        case 0: /* orbit: v reaches the circular speed along the heading */
            if (!(1.0 + y[3] / (2.0 * v_o * v_o) > 0.0) || isinf(y[2]) || isinf(y[4])) {
                return -INFINITY;
            }
            return y[0] - s3d_upsilon_circular_3d(y[3], y[4], y[5], y[2], v_o, fl->omega, k[0],
                                                  k[1], k[2]);
        case 1:
            return y[0] - fl->upsilon_rest;
        case 2:
            return -y[3];
        case 3:
            return fabs(y[1]) - TAV_THETA_LIMIT;
        default:
            return fabs(y[5]) - TAV_PHI_LIMIT;
        }
    }
    if (fl->dynamics == TAV_DYNAMICS_SPHERICAL) { /* spherical.flight_events */
        if (event == 0) { /* orbit: v reaches the circular speed at the flight's r */
            const double v_o = fl->upsilon_o, vo2 = v_o * v_o, w = fl->omega * vo2;
            const double r_R = 1.0 + y[2] / (2.0 * vo2);
            return r_R > 0.0 ? y[0] - (v_o / sqrt(r_R) - w * r_R) : -INFINITY;
        }
        return event == 1 ? y[0] - fl->upsilon_rest : -y[2];
    }
    switch (event) {
    case 0:
        return y[0] - fl->upsilon_o;
    case 1:
        return y[0] - fl->upsilon_rest;
    default:
        if (fl->dynamics == TAV_DYNAMICS_POINT_MASS) {
            /* p/p_ground = mu m / (mu_ground m0): the ground moves up in mu as mass burns */
            return exp(py_min(y[2] + y[4], TAV_EXPONENT_CAP)) / fl->mu_ground - 1.0;
        }
        /* in speed, not mu: V.7 is not monotone past v = 0, where a trial step may land;
         * the exponent capped because the solver may step beyond TAV_LN_MASS_RATIO_MIN */
        return eq_upsilon_V8(fl->mu_ground * exp(py_min(-y[2], TAV_EXPONENT_CAP)), fl->Lambda,
                             fl->upsilon_o) - y[0];
    }
}

static void fun(const void* ctx, const double* y, double* f)
{
    tav_flight_rhs((const TavFlight*)ctx, y, f);
}

static int g_event(const void* ctx, int event, const double* y, double* g, char* err,
                   size_t size)
{
    (void)err;
    (void)size;
    *g = tav_flight_event((const TavFlight*)ctx, event, y);
    return 0;
}

static TavProblem problem(const TavFlight* fl)
{
    TavProblem p = {fun, g_event, TAV_EVENT_DIRECTIONS, tav_flight_n_events(fl), fl};
    return p;
}

static void bind_inputs(TavFlight* fl)
{
    if (fl->dynamics == TAV_DYNAMICS_SPHERICAL_3D) { /* flight_rhs_3d's set_inputs */
        fl->lift_up = fl->Lambda * cos(fl->sigma); /* cos(0) = 1: level 4's lift at 0 */
        fl->lift_right = fl->Lambda * sin(fl->sigma);
    }
    fl->dlnm = eq_dlnm_dtau_IV8(fl->eta, fl->i_sp, fl->g_ratio);
}

void tav_flight_hold_inputs(TavFlight* fl, double eta, double Lambda, double sigma)
{
    fl->eta = eta;
    fl->Lambda = Lambda;
    fl->sigma = sigma;
    bind_inputs(fl);
}

/* -- outputs (Flight._set_outputs) ------------------------------------------------------------ */

void tav_flight_set_outputs(TavFlight* fl)
{
    const double* y = fl->y;
    const double v = y[0];
    const double Lam = fl->Lambda;
    double theta, mu, lnm;
    if (fl->dynamics == TAV_DYNAMICS_POINT_MASS) {
        theta = y[1];
        mu = y[2] < TAV_EXPONENT_CAP ? exp(y[2]) : TAV_MU_REPORTED_MAX;
        fl->Delta = y[3];
        lnm = y[4];
    } else if (fl->dynamics == TAV_DYNAMICS_SPHERICAL) { /* mu from the sphere's atmosphere */
        theta = y[1];
        fl->zeta = y[2];
        fl->Delta = y[3];
        lnm = y[4];
        mu = py_min(tav_sphere_mu(&fl->sphere, fl->zeta, lnm), TAV_MU_REPORTED_MAX);
    } else if (fl->dynamics == TAV_DYNAMICS_SPHERICAL_3D) { /* and the geographic position */
        theta = y[1];
        fl->zeta = y[3];
        lnm = y[6];
        const double vo2 = fl->upsilon_o * fl->upsilon_o;
        fl->Delta = vo2 * y[4];
        fl->Delta_cross = -vo2 * y[5];
        fl->geographic_stale = 1;
        mu = py_min(tav_sphere_mu(&fl->sphere, fl->zeta, lnm), TAV_MU_REPORTED_MAX);
    } else {
        const double v_o = fl->upsilon_o;
        mu = eq_mu_V7(v, Lam, v_o);
        if (mu < 0.0) {
            mu = 0.0;
        }
        if (v < v_o) {
            theta = eq_theta_V11(v, fl->eta, Lam, v_o, fl->i_sp, fl->g_ratio);
            /* a flight-path angle beyond the vertical is no angle at all */
            if (theta > TAV_HALF_PI) {
                theta = TAV_HALF_PI;
            } else if (theta < -TAV_HALF_PI) {
                theta = -TAV_HALF_PI;
            }
        } else { /* V.11 diverges at orbit speed, where the equilibrium assumption ends */
            theta = fl->eta > 0.0 ? TAV_HALF_PI : -TAV_HALF_PI;
        }
        fl->Delta = y[1];
        lnm = y[2];
    }
    fl->upsilon = v;
    fl->theta = theta;
    fl->mu = mu;
    fl->mass_ratio = lnm != 0.0 ? exp(lnm) : 1.0;
    fl->load_factor = sc_load_factor(mu, v, Lam);
}

void tav_flight_geographic(TavFlight* fl)
{
    if (fl->dynamics == TAV_DYNAMICS_SPHERICAL_3D && fl->geographic_stale) {
        tav_track_geographic(&fl->track, fl->y[4], fl->y[5], fl->y[2], &fl->latitude,
                             &fl->longitude, &fl->heading);
        fl->geographic_stale = 0;
    }
}

int tav_flight_theta_is_large(TavFlight* fl)
{
    if (fl->dynamics < TAV_DYNAMICS_POINT_MASS && !fl->theta_warned
        && fabs(fl->theta) > TAV_THETA_WARNING) {
        fl->theta_warned = 1;
        return 1;
    }
    return 0;
}

/* -- running ----------------------------------------------------------------------------------- */

void tav_flight_on_limit(const TavFlight* fl, int event, double* y)
{
    /* the event is located to a few ulps; put the state exactly on the limit it reached */
    const int spherical = fl->dynamics == TAV_DYNAMICS_SPHERICAL;
    const int spherical_3d = fl->dynamics == TAV_DYNAMICS_SPHERICAL_3D;
    const int code = TAV_EVENT_CODES[event];
    if (code == TAV_EVENT_ORBIT) {
        y[0] = fl->upsilon_o;
        if (spherical) { /* dynamics 4: the circular speed there */
            y[0] = sph_upsilon_circular(sph_r_ratio(y[2], fl->upsilon_o), fl->upsilon_o,
                                        fl->omega);
        } else if (spherical_3d) { /* dynamics 5: along the heading */
            const double* k = fl->track.axis;
            y[0] = s3d_upsilon_circular_3d(y[3], y[4], y[5], y[2], fl->upsilon_o, fl->omega,
                                           k[0], k[1], k[2]);
        }
    } else if (code == TAV_EVENT_REST) {
        y[0] = fl->upsilon_rest;
    } else if (code == TAV_EVENT_GROUND && spherical) { /* dynamics 4: h = 0 */
        y[2] = 0.0;
    } else if (code == TAV_EVENT_GROUND && spherical_3d) {
        y[3] = 0.0;
    } else if (code == TAV_EVENT_VERTICAL) {
        y[1] = copysign(TAV_THETA_LIMIT, y[1]);
    } else if (code == TAV_EVENT_OFF_TRACK) {
        y[5] = copysign(TAV_PHI_LIMIT, y[5]);
    }
}

static void stop(TavFlight* fl, int event, const double* y)
{
    memcpy(fl->y, y, sizeof(double) * (size_t)fl->n);
    tav_flight_on_limit(fl, event, fl->y);
    fl->tau = fl->solver.event_time;
    fl->reason = TAV_EVENT_CODES[event];
}

/* spherical.check_start: zeta_0 in [0, 2 v_o^2] (h_0 up to one radius), theta_0 in
 * [-pi/2, pi/2], |omega| below 1/v_o, upsilon_0 in (0, the circular speed at zeta_0) */
static int check_start(double omega, double v_o, double upsilon_0, double theta_0, double zeta_0,
                       char* err, size_t size)
{
    const double zeta_max = TAV_ZETA_0_MAX_OVER_2VO2 * 2.0 * v_o * v_o;
    if (!tav_check_interval(err, size, "zeta_0", zeta_0, 0.0, zeta_max, 0, 0, "")
        || !tav_check_interval(err, size, "theta_0", theta_0, -TAV_HALF_PI, TAV_HALF_PI, 0, 0, "")
        || !tav_check_interval(err, size, "omega", omega, -1.0 / v_o, 1.0 / v_o, 1, 1, "")) {
        return 0;
    }
    const double v_c = sph_upsilon_circular(sph_r_ratio(zeta_0, v_o), v_o, omega);
    return tav_check_interval(err, size, "upsilon_0", upsilon_0, 0.0, v_c, 1, 1, "");
}

/* spherical3d.check_start_3d after check_sphere_and_altitude's zeta_0: theta_0 inside the
 * vertical's limit, latitude_0, longitude_0, heading_0 and j2 in their ranges, |omega| below
 * 1/v_o, upsilon_0 below the circular speed along heading_0 at zeta_0; the track frame in *t */
static int check_start_3d(double omega, const TavFlightArgs* a, TavTrack* t, char* err,
                          size_t size)
{
    const double v_o = a->upsilon_o;
    const double zeta_max = TAV_ZETA_0_MAX_OVER_2VO2 * 2.0 * v_o * v_o;
    if (!tav_check_interval(err, size, "zeta_0", a->zeta_0, 0.0, zeta_max, 0, 0, "")
        || !tav_check_interval(err, size, "theta_0", a->theta_0, -TAV_THETA_LIMIT, TAV_THETA_LIMIT,
                               1, 1, " rad")
        || !tav_check_interval(err, size, "latitude_0", a->latitude_0, TAV_RANGE_latitude_0)
        || !tav_check_interval(err, size, "longitude_0", a->longitude_0, TAV_RANGE_longitude_0)
        || !tav_check_interval(err, size, "heading_0", a->heading_0, TAV_RANGE_heading_0)
        || !tav_check_interval(err, size, "j2", a->j2, -0.1, 0.1, 0, 0, "")
        || !tav_check_interval(err, size, "omega", omega, -1.0 / v_o, 1.0 / v_o, 1, 1, "")) {
        return 0;
    }
    tav_track_init(t, a->latitude_0, a->longitude_0, a->heading_0);
    const double* k = t->axis;
    const double v_c = s3d_upsilon_circular_3d(a->zeta_0, 0.0, 0.0, TAV_HALF_PI, v_o, omega,
                                               k[0], k[1], k[2]);
    return tav_check_interval(err, size, "upsilon_0", a->upsilon_0, 0.0, v_c, 1, 1, "");
}

/* Flight's refusal of a level-5 argument other than its default at dynamics 1-4 */
static int check_level5_defaults(const TavFlightArgs* a, char* err, size_t size)
{
    const struct {
        const char* name;
        double value, dflt;
        const char* text;
    } args[] = {
        {"sigma", a->sigma, 0.0, "0.0"},
        {"latitude_0", a->latitude_0, 0.0, "0.0"},
        {"longitude_0", a->longitude_0, 0.0, "0.0"},
        {"heading_0", a->heading_0, TAV_HALF_PI, "1.5707963267948966"},
        {"j2", a->j2, 0.0, "0.0"},
    };
    for (size_t i = 0; i < sizeof args / sizeof args[0]; i++) {
        if (args[i].value != args[i].dflt) {
            char v[40];
            snprintf(err, size, "%s = %s is valid only at dynamics 5; the valid value at dynamics "
                     "%ld is %s", args[i].name, R(v, args[i].value), a->dynamics, args[i].text);
            return 0;
        }
    }
    return 1;
}

int tav_flight_init(TavFlight* fl, const TavFlightArgs* a, char* err, size_t size,
                    int* value_error)
{
    *value_error = 1;
    if (!tav_check_one_of(err, size, "dynamics", a->dynamics, TAV_DYNAMICS_CHOICES,
                          sizeof TAV_DYNAMICS_CHOICES / sizeof TAV_DYNAMICS_CHOICES[0])
        || !tav_check_positive(err, size, "upsilon_o", a->upsilon_o, "")
        || !tav_check_interval(err, size, "upsilon_o", a->upsilon_o, TAV_RANGE_upsilon_o)
        || !tav_check_finite(err, size, "sigma", a->sigma)
        || (a->dynamics != TAV_DYNAMICS_SPHERICAL_3D && !check_level5_defaults(a, err, size))) {
        return -1;
    }
    /* -- dynamics 4 and 5: the start and the planet (its orbit speed depends on r, omega) -- */
    TavSphere sphere;
    TavTrack track;
    int has_ground = a->has_ground;
    double mu_ground = a->mu_ground;
    if (a->dynamics >= TAV_DYNAMICS_SPHERICAL) {
        if (a->sphere == NULL && has_ground) {
            if (!tav_sphere_isothermal(&sphere, mu_ground, err, size)) {
                return -1;
            }
        } else if (a->sphere == NULL || has_ground) {
            char m[40];
            if (a->sphere == NULL) {
                snprintf(err, size, "sphere = None is not a tavmodel.spherical.Sphere; the valid "
                         "values at dynamics %ld are a Sphere, or None with mu_ground given (the "
                         "isothermal non-rotating planet)", a->dynamics);
            } else {
                snprintf(err, size, "mu_ground = %s is set by the sphere at dynamics %ld (its "
                         "atmosphere at zeta = 0); the valid value is None", R(m, mu_ground),
                         a->dynamics);
            }
            return -1;
        } else {
            sphere = *a->sphere;
        }
        const double omega = a->sphere == NULL ? 0.0 : a->omega;
        if (a->dynamics == TAV_DYNAMICS_SPHERICAL
                ? !check_start(omega, a->upsilon_o, a->upsilon_0, a->theta_0, a->zeta_0, err, size)
                : !check_start_3d(omega, a, &track, err, size)) {
            return -1;
        }
        has_ground = 1;
        mu_ground = tav_sphere_mu_ground(&sphere);
    } else if (!tav_check_interval(err, size, "upsilon_0", a->upsilon_0, 0.0, a->upsilon_o, 1, 1,
                                   "")) {
        return -1;
    }
    /* -- end of dynamics 4 and 5 -- */
    if (!tav_check_interval(err, size, "upsilon_rest", a->upsilon_rest, TAV_UPSILON_REST_MIN,
                               a->upsilon_0, 0, 1, "")
        /* finite ranges that keep every term of IV.8, IV.9 and V.11 finite */
        || !tav_check_interval(err, size, "i_sp", a->i_sp, TAV_I_SP_MIN, INFINITY, 0, 1, "")
        || !tav_check_interval(err, size, "g_ratio", a->g_ratio, 0.0, TAV_G_RATIO_MAX, 1, 0, "")
        || !tav_check_interval(err, size, "rtol", a->rtol, TAV_RANGE_rtol)
        || !tav_check_inputs(a->eta, a->Lambda, err, size)) {
        return -1;
    }
    if (a->dynamics == TAV_DYNAMICS_POINT_MASS
        && (!tav_check_interval(err, size, "theta_0", a->theta_0, -TAV_HALF_PI, TAV_HALF_PI, 0, 0, "")
            || !tav_check_interval(err, size, "mu_0", a->mu_0, TAV_MU_0_MIN, TAV_MU_0_MAX, 0, 0,
                                   ""))) {
        return -1;
    }
    if (has_ground && !tav_check_positive(err, size, "mu_ground", mu_ground, "")) {
        return -1;
    }
    memset(fl, 0, sizeof *fl);
    if (a->dynamics >= TAV_DYNAMICS_SPHERICAL) {
        fl->sphere = sphere;
        fl->omega = a->sphere == NULL ? 0.0 : a->omega;
    }
    if (a->dynamics == TAV_DYNAMICS_SPHERICAL_3D) {
        fl->track = track;
        fl->j2 = a->j2;
    }
    fl->dynamics = (int)a->dynamics;
    fl->upsilon_o = a->upsilon_o;
    fl->i_sp = a->i_sp;
    fl->g_ratio = a->g_ratio;
    fl->upsilon_rest = a->upsilon_rest;
    fl->has_ground = has_ground;
    fl->mu_ground = mu_ground;
    fl->ln_mass_ratio_min = has_ground ? TAV_LN_MASS_RATIO_MIN : -INFINITY;
    fl->eta = a->eta;
    fl->Lambda = a->Lambda;
    fl->sigma = a->sigma;
    fl->tau = 0.0;
    fl->reason = 0;
    fl->theta_warned = 0;
    double y0[TAV_NMAX] = {0};
    if (fl->dynamics == TAV_DYNAMICS_POINT_MASS) {
        fl->n = 5;
        y0[0] = a->upsilon_0;
        y0[1] = a->theta_0;
        y0[2] = log(a->mu_0);
    } else if (fl->dynamics == TAV_DYNAMICS_SPHERICAL) {
        fl->n = 5;
        y0[0] = a->upsilon_0;
        y0[1] = a->theta_0;
        y0[2] = a->zeta_0;
    } else if (fl->dynamics == TAV_DYNAMICS_SPHERICAL_3D) { /* on the track frame's equator */
        fl->n = 7;
        y0[0] = a->upsilon_0;
        y0[1] = a->theta_0;
        y0[2] = TAV_HALF_PI;
        y0[3] = a->zeta_0;
    } else {
        fl->n = 3;
        y0[0] = a->upsilon_0;
    }
    memcpy(fl->y, y0, sizeof y0);
    bind_inputs(fl);
    const double atol = a->rtol * 1e-3;
    TavProblem p = problem(fl);
    *value_error = 0;
    /* the stages pass only the components each reads: v for dynamics 1 and 2, (v, theta,
     * ln mu) for 3, all five for 4 (mu needs zeta and ln m), all seven for 5; Delta and ln m
     * are quadratures */
    const int reads = fl->dynamics == TAV_DYNAMICS_POINT_MASS     ? 3
                      : fl->dynamics == TAV_DYNAMICS_SPHERICAL    ? 5
                      : fl->dynamics == TAV_DYNAMICS_SPHERICAL_3D ? 7
                                                                  : 1;
    if (tav_solver_init(&fl->solver, &p, fl->n, reads, 0.0, y0, a->rtol, atol, err, size) != 0) {
        return -1;
    }
    if (fl->solver.event >= 0) {
        stop(fl, fl->solver.event, fl->solver.event_y);
    }
    tav_flight_set_outputs(fl);
    return 0;
}

void tav_flight_set_inputs(TavFlight* fl, double eta, double Lambda, double sigma)
{
    if (eta == fl->eta && Lambda == fl->Lambda && sigma == fl->sigma) {
        return;
    }
    fl->eta = eta;
    fl->Lambda = Lambda;
    fl->sigma = sigma;
    if (fl->reason != 0) {
        tav_flight_set_outputs(fl);
        return;
    }
    bind_inputs(fl);
    TavProblem p = problem(fl);
    char err[8]; /* the flight's events never refuse (Python's raise nothing) */
    tav_solver_restart(&fl->solver, &p, fl->tau, fl->y, err, sizeof err);
    if (fl->solver.event >= 0) { /* e.g. less lift puts an equilibrium glide below the ground */
        stop(fl, fl->solver.event, fl->solver.event_y);
    }
    tav_flight_set_outputs(fl);
}

static int burnt_out(const TavFlight* fl, const double* y, char* err, size_t size)
{
    char a[40], b[40];
    tav_repr(a, sizeof a, y[fl->n - 1]);
    tav_repr(b, sizeof b, TAV_LN_MASS_RATIO_MIN);
    snprintf(err, size, "the mass ratio m/m0 = exp(%s) there is below exp(%s) ~ 1e-304, the least "
             "a flight with a ground goes on with (the ground's mu-ratio and the pressure leave "
             "the double range): the engine has burnt nearly all the vehicle", a, b);
    return -1;
}

int tav_flight_advance(TavFlight* fl, double tau, char* err, size_t size)
{
    if (fl->reason != 0) {
        return 0;
    }
    TavSolver* s = &fl->solver;
    TavProblem p = problem(fl);
    double y[TAV_NMAX];
    if (tau <= s->t && s->event < 0) { /* inside the last solver step: dense output only */
        /* straight into the flight's state where no point can be refused (the hot path) */
        double* const out = fl->has_ground ? y : fl->y;
        if (tav_solver_solution_at(s, &p, tau, out, err, size) != 0) {
            return -1;
        }
        if (fl->has_ground) {
            if (y[fl->n - 1] < fl->ln_mass_ratio_min) {
                return burnt_out(fl, y, err, size);
            }
            memcpy(fl->y, y, sizeof(double) * (size_t)fl->n);
        }
        fl->tau = tau;
        tav_flight_set_outputs(fl);
        return 0;
    }
    int event;
    TavSolver saved; /* only where a point can be refused (planet mode), as in Python */
    if (fl->has_ground) {
        saved = *s;
    }
    if (tav_solver_advance(s, &p, tau, y, &event, err, size) != 0) {
        return -1;
    }
    if (y[fl->n - 1] < fl->ln_mass_ratio_min) {
        *s = saved;
        return burnt_out(fl, y, err, size);
    }
    if (event >= 0) {
        stop(fl, event, y);
    } else {
        fl->tau = tau;
        memcpy(fl->y, y, sizeof(double) * (size_t)fl->n);
    }
    tav_flight_set_outputs(fl);
    return 0;
}
