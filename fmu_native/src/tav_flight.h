/*
 * tav_flight.h - one flight of the vehicle: the C twin of tavmodel/flight.py (class Flight).
 *
 * The dynamics (right-hand sides), the terminal events (orbit, rest, ground) and the outputs
 * are compositions of the generated tavmodel equations (tav_equations.h); which equations each
 * dynamics uses is written once more here, in C, and tests/native/test_native_composition.py proves
 * it equal to the Python composition on random states.
 */
#ifndef TAV_FLIGHT_H
#define TAV_FLIGHT_H

#include "tav_fp.h"

#include <stddef.h>

#include "tav_dop853.h"
#include "tav_sphere.h"
#include "tav_track.h"

typedef struct {
    int dynamics;
    double upsilon_o, i_sp, g_ratio, upsilon_rest;
    int has_ground;
    double mu_ground;
    double ln_mass_ratio_min; /* the lowest ln(m/m0) a reported point may have */
    double eta, Lambda, sigma;
    double dlnm; /* IV.8 at the current inputs (Flight._rhs binds it) */
    double lift_up, lift_right; /* dynamics 5: Lambda cos(sigma), Lambda sin(sigma) */
    double tau;
    int reason;  /* the event code that stopped the flight (TAV_EVENT_*), 0 flying */
    int theta_warned;
    int n;       /* 3 (equilibrium: v, Delta, ln m) or 5 (point mass: v, theta, ln mu, Delta, ln m;
                  * dynamics 4: v, theta, zeta, Delta, ln m) or 7 (dynamics 5: v, theta, psi,
                  * zeta, lam, phi, ln m) */
    double y[TAV_NMAX];
    /* dynamics 4: the planet (Flight.sphere: its atmosphere, and its rotation omega) */
    TavSphere sphere;
    double omega;
    /* dynamics 5: the track frame and J2 */
    TavTrack track;
    double j2;
    /* outputs (Flight._set_outputs); zeta only at dynamics 4 and 5, the geographic position
     * and the crossrange over 2H (Delta_cross) only at 5 */
    double upsilon, theta, mu, Delta, mass_ratio, load_factor, zeta;
    double Delta_cross;
    /* the geographic position and heading, computed when asked (tav_flight_geographic): most
     * communication steps nobody reads them, and they cost more than the rest of the outputs */
    int geographic_stale;
    double latitude, longitude, heading;
    TavSolver solver;
} TavFlight;

/* The arguments of Flight(...); has_ground says whether mu_ground is given (not None). Dynamics
 * 4: zeta_0, and the sphere (its atmosphere, NULL for Sphere.isothermal(mu_ground), and its
 * rotation number omega). */
typedef struct {
    long dynamics;
    double upsilon_0, upsilon_o, i_sp, g_ratio, eta, Lambda, theta_0, mu_0, rtol, upsilon_rest;
    int has_ground;
    double mu_ground;
    double zeta_0;
    const TavSphere* sphere;
    double omega;
    /* dynamics 5 (elsewhere their defaults) */
    double sigma, latitude_0, longitude_0, heading_0, j2;
} TavFlightArgs;

/* Flight(**args): 0, or -1 with the message of the ValueError (*value_error = 1) or of the
 * IntegrationError (*value_error = 0) the Python constructor would raise */
int tav_flight_init(TavFlight* f, const TavFlightArgs* a, char* err, size_t size, int* value_error);
/* check_inputs(eta, Lambda): 1, or 0 with the message */
int tav_check_inputs(double eta, double Lambda, char* err, size_t size);
/* set_inputs (already checked with tav_check_inputs; sigma finite, 0 below dynamics 5) */
void tav_flight_set_inputs(TavFlight* f, double eta, double Lambda, double sigma);
/* advance(tau): 0 (the stop reason in f->reason), or -1 (IntegrationError, message in err;
 * state unchanged) */
int tav_flight_advance(TavFlight* f, double tau, char* err, size_t size);
/* Model Exchange: the inputs held by the importer's solver (no restart, no solver) */
void tav_flight_hold_inputs(TavFlight* f, double eta, double Lambda, double sigma);
/* theta_is_large: 1 once per flight when equilibrium theta leaves the small-angle range */
int tav_flight_theta_is_large(TavFlight* f);

/* the model itself, for Model Exchange and the tests: the right-hand side, the events and the
 * outputs at a state y of the flight's layout (n components); on_limit puts a state that
 * reached event exactly on the limit (Flight._stop) */
void tav_flight_rhs(const TavFlight* f, const double* y, double* dydtau);
double tav_flight_event(const TavFlight* f, int event, const double* y);
void tav_flight_set_outputs(TavFlight* f); /* from f->y */
/* dynamics 5: latitude, longitude and heading from f->y, if stale (Flight's properties) */
void tav_flight_geographic(TavFlight* f);
int tav_flight_n_events(const TavFlight* f);
void tav_flight_on_limit(const TavFlight* f, int event, double* y);
extern const int TAV_EVENT_DIRECTIONS[TAV_EVMAX];
extern const int TAV_EVENT_CODES[TAV_EVMAX];

#endif
