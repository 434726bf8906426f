/* metrics.h - saccade metrics of a sampled trajectory (spec section 8).
 *
 * onset: first time |dtheta| > 20 deg/s; end: first time after the velocity
 * peak that |dtheta| < 20 deg/s; both found by linear interpolation between
 * grid samples.  The peak velocity and its time are refined by a parabola
 * through the largest sample and its neighbours (the grid alone would bias
 * the peak by up to v'' dt^2 / 8).  A trajectory whose speed never exceeds
 * the threshold has no onset: duration, skewness and glissade are NaN and
 * amplitude is the final position minus the initial one. */
#ifndef MET_METRICS_H
#define MET_METRICS_H

#include <stddef.h>

#define MET_THRESHOLD 20.0 /* deg/s */

typedef struct met_series {
    size_t n;
    const double *t, *theta, *dtheta, *ft1, *ft2;
    size_t stride; /* in doubles, for all five */
} met_series;

typedef struct met_values {
    double onset, end, peak_velocity, t_peak, duration, amplitude, theta_end, final_position,
        overshoot, glissade, skewness, peak_force_ag, peak_force_ant, min_force_ant;
} met_values;

/* Returns 0, or -1 for an empty series. */
int met_compute(const met_series *s, met_values *out);

#endif
