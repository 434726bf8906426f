/* metrics.h - saccade metrics of the continuous solution (spec section 8).
 *
 * The metrics are read off the solver's own solution, not off the output
 * grid: the integrator hands every step end to a met_acc, with a way to
 * evaluate the solution anywhere inside the step just taken (the solver's
 * interpolating polynomial).  Where a quantity the metrics need changes sign
 * within a step, its root is found on that polynomial (GSL Brent, to 1e-10 s):
 *
 *   dtheta -/+ 20 deg/s   onset (|dtheta| rises through 20) and end (falls)
 *   d(dtheta)/dt          velocity extrema: peak_velocity, t_peak
 *   dtheta                position extrema: overshoot
 *   dFt1/dt, dFt2/dt      force extrema: peak_force_ag/ant, min_force_ant
 *
 * and every step end is a candidate for the extrema too.  So the metrics do
 * not depend on the output grid dt, and a run that writes no trajectory
 * samples no grid at all.
 * Two sign changes of one quantity inside a single step cancel and go unseen;
 * the solver's error control keeps such a step from existing where the
 * quantity matters (a step is far shorter than the half-period of any mode
 * it resolves).
 *
 * Definitions: onset is the first time |dtheta| > 20 deg/s; end the first
 * time after the velocity peak that |dtheta| < 20 deg/s.  A solution whose
 * speed never exceeds the threshold has no onset: duration, skewness and
 * glissade are NaN and amplitude is the final position minus the initial
 * one; a movement still going at t_end has no end (the same NaNs). */
#ifndef MET_METRICS_H
#define MET_METRICS_H

#include <stddef.h>

#define MET_THRESHOLD 20.0 /* deg/s */

/* What the metrics read at a point of the solution: theta, dtheta and its
 * rate, Ft1, Ft2 and their rates (sim.c reads them off the state).
 * Inside a step the rates are the derivatives of the solver's polynomials,
 * so that a root of a rate is the extremum of that polynomial. */
enum { MET_TH, MET_W, MET_DW, MET_F1, MET_F2, MET_DF1, MET_DF2, MET_NQ };

/* The quantities at time t inside the current step; 0 ok, nonzero failure. */
typedef int (*met_eval)(void *data, double t, double q[MET_NQ]);

/* The metrics read off the solution, in the order of the CSV columns:
 *
 *   X(name, type, source, unit, axis label, display factor)
 *
 * the rows of job/sim.h's SIM_METRICS (which adds the settings echoed, the
 * solver's counts and the CPU time around them); type and source are
 * always double and RUN here.  unit: SI unit of the value ("1" for a pure
 * number); the axis label and factor are the figures' (s shown in ms).
 * A new metric is a row here and its computation in met_finish(): its
 * field, CSV column and figure name all come from the row. */
#define MET_VALUES(X)                                                                   \
    X(peak_velocity, double, RUN, "deg/s", "Peak velocity (deg/s)", 1)                  \
    X(t_peak, double, RUN, "s", "Time of peak velocity (ms)", 1000)                      \
    X(duration, double, RUN, "s", "Duration (ms)", 1000)                                 \
    X(amplitude, double, RUN, "deg", "Amplitude (deg)", 1)                               \
    X(final_position, double, RUN, "deg", "Final position (deg)", 1)                     \
    X(overshoot, double, RUN, "deg", "Overshoot (deg)", 1)                               \
    X(glissade, double, RUN, "deg", "Glissade (deg)", 1)                                 \
    X(skewness, double, RUN, "1", "Skewness (t_peak - onset) / duration", 1)             \
    X(peak_force_ag, double, RUN, "gt", "Peak agonist tendon force (gt)", 1)             \
    X(peak_force_ant, double, RUN, "gt", "Peak antagonist tendon force (gt)", 1)         \
    X(min_force_ant, double, RUN, "gt", "Min antagonist tendon force (gt)", 1)

typedef struct met_values {
    double onset, end, theta_end; /* the events (theta_end: where the movement ended) */
#define MET_VALUE_FIELD(name, type, ...) type name;
    MET_VALUES(MET_VALUE_FIELD)
#undef MET_VALUE_FIELD
} met_values;

/* The running state; plain data, no ownership. */
typedef struct met_acc {
    long points;          /* points taken so far */
    double t, q[MET_NQ];  /* the last point */
    double theta0;        /* the first point's theta */
    double vmax, t_peak;  /* largest |dtheta| so far and where */
    double onset;         /* NaN until |dtheta| first exceeds the threshold */
    double end, theta_end; /* first fall below it after the current peak, or NaN */
    double thmax, f1max, f2max, f2min;
    /* the plausibility check (met_plausible): theta at the peak, and the
     * mean speed over the MET_PLAUS_WINDOW after it (NaN until known) */
    double pk_theta, pk_mean;
} met_acc;

/* A velocity peak is a property of the motion, not of one solver step: over
 * the 0.5 ms after it a real saccade's mean speed stays close to the peak
 * (a model saccade's velocity profile is milliseconds wide).  A solver
 * artefact (a one-step spike of dtheta) moves the position hardly at all,
 * so its mean speed is a tiny fraction of the peak. */
#define MET_PLAUS_WINDOW 0.5e-3 /* s */
#define MET_PLAUS_RATIO 0.5     /* mean speed / peak below this: implausible */

void met_init(met_acc *a);

/* Take the solution point q at time t.  With eval, the step from the last
 * point to t is searched for the events above (eval gives q inside it; it
 * must agree with q at t).  With eval NULL the point starts a new piece:
 * nothing before it is searched (the input edges and the reduced model's
 * branch switches may make the derivatives jump there).  Returns 0, or -1
 * when eval failed. */
int met_point(met_acc *a, double t, const double q[MET_NQ], met_eval eval, void *data);

/* The metrics of everything taken; -1 when no point was taken. */
int met_finish(const met_acc *a, met_values *out);

/* 0 when the peak velocity is plausible (or cannot be judged: no movement
 * above the threshold, or the run ended within the window after the peak);
 * 1 when the mean speed over the window after the peak is below
 * MET_PLAUS_RATIO of the peak, with a message in msg. */
int met_plausible(const met_acc *a, char *msg, size_t len);

#endif
