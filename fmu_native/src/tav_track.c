/*
 * tav_track.c - see tav_track.h. Each line is the Python's, in its order of operations.
 */
#include "tav_track.h"

#include <math.h>

#include "tav_constants.h"

/* Python's min(a, b) and max(a, b): the first argument unless the second is strictly beyond */
static double py_min(double a, double b) { return b < a ? b : a; }
static double py_max(double a, double b) { return b > a ? b : a; }

void tav_track_init(TavTrack* t, double latitude_0, double longitude_0, double heading_0)
{
    const double sf = sin(latitude_0), cf = cos(latitude_0);
    const double sl = sin(longitude_0), cl = cos(longitude_0);
    const double sh = sin(heading_0), ch = cos(heading_0);
    const double up[3] = {cf * cl, cf * sl, sf};
    const double east[3] = {-sl, cl, 0.0};
    const double north[3] = {(-sf) * cl, (-sf) * sl, cf};
    for (int i = 0; i < 3; i++) {
        t->axes[0][i] = up[i];
        t->axes[1][i] = ch * north[i] + sh * east[i];
        t->axes[2][i] = sh * north[i] - ch * east[i]; /* up x north = -east, up x east = north */
    }
    t->axis[0] = sf;
    t->axis[1] = ch * cf;
    t->axis[2] = sh * cf;
}

void tav_track_geographic(const TavTrack* t, double lam, double phi, double psi, double* latitude,
                          double* longitude, double* heading)
{
    const double sl = sin(lam), cl = cos(lam), sf = sin(phi), cf = cos(phi);
    const double r[3] = {cf * cl, cf * sl, sf};
    const double* x = t->axes[0];
    const double* y = t->axes[1];
    const double* z = t->axes[2];
    const double px = r[0] * x[0] + r[1] * y[0] + r[2] * z[0];
    const double py = r[0] * x[1] + r[1] * y[1] + r[2] * z[1];
    const double pz = r[0] * x[2] + r[1] * y[2] + r[2] * z[2];
    const double kx = t->axis[0], ky = t->axis[1], kz = t->axis[2];
    const double sp = sin(psi), cp = cos(psi);
    const double h[3] = {(-sp) * sl - cp * sf * cl, sp * cl - cp * sf * sl, cp * cf};
    const double kr[3] = {ky * r[2] - kz * r[1], kz * r[0] - kx * r[2], kx * r[1] - ky * r[0]};
    double head = atan2(h[0] * kr[0] + h[1] * kr[1] + h[2] * kr[2],
                        h[0] * kx + h[1] * ky + h[2] * kz);
    if (head < 0.0) {
        head += TAV_TWO_PI;
        if (head == TAV_TWO_PI) { /* -tiny + 2 pi rounds up */
            head = 0.0;
        }
    }
    *latitude = asin(py_max(-1.0, py_min(1.0, pz)));
    *longitude = atan2(py, px);
    *heading = head;
}
