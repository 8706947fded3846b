/*
 * tav_track.h - the track frame of a level-5 flight: the C twin of tavmodel.spherical3d's
 * TrackFrame, operation for operation (a hand-kept twin: the FMUs' bit-for-bit tests hold it
 * to the Python on every output of flights at many starts).
 */
#ifndef TAV_TRACK_H
#define TAV_TRACK_H

#include "tav_fp.h"

typedef struct {
    /* the frame's axes x, y, z in the planet's axes (x at longitude 0, z north) */
    double axes[3][3];
    /* the planet's north axis k in the frame's axes */
    double axis[3];
} TavTrack;

/* TrackFrame(latitude_0, longitude_0, heading_0) */
void tav_track_init(TavTrack* t, double latitude_0, double longitude_0, double heading_0);
/* TrackFrame.geographic(lam, phi, psi): latitude, longitude, heading */
void tav_track_geographic(const TavTrack* t, double lam, double phi, double psi, double* latitude,
                          double* longitude, double* heading);

#endif
