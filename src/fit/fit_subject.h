/* fit_subject.h - a subject fit: settings shared by every saccade of a
 * recording (issue 14, item 4).
 *
 * Unknowns: the shared settings g (params.*, common to all saccades) and,
 * for each saccade s, its own control settings p_s (o->free: by default the
 * pulse height and width, the amplitude, the onset).  One least-squares
 * problem over all of them, minimize sum_s sum_i (theta_s(t_i; g, p_s) -
 * x_si)^2, with gsl_multifit_nlinear (trust region LM, as fit.h, the same
 * bounded logistic transform; every run at the reported model's tolerances,
 * forward-difference step FIT_FD_STEP, GSL's own convergence test).
 *
 * The Jacobian is block-sparse: the rows of saccade s depend on g and on
 * p_s only, so its block is computed with 1 + |g| + |p_s| simulations of
 * saccade s alone (the columns of the other saccades' settings are zero
 * there and cost nothing).  A Jacobian costs S (1 + |g| + |p|) simulations,
 * a residual evaluation S: linear in the number of saccades.  Each
 * evaluation runs the saccades in parallel over nworkers forked processes
 * (fit_pool.h), one task per saccade, so the result does not depend on
 * nworkers.  The Jacobian is held dense (N rows x |g| + S |p| columns) for
 * GSL's QR: its linear algebra grows as S^3 but stays below a millisecond
 * per iteration for tens of saccades, far under the simulations.
 *
 * Standard errors from the whole problem's Jacobian at the solution, s^2 =
 * SSR / (N - P) (N samples, P unknowns), by the delta method as in fit.h.
 * Saccades with fewer than max(10, 3 |p|) valid samples are left out (their
 * row says too-short).
 *
 * Ownership: everything is the caller's; allocations only for the call. */
#ifndef FIT_FIT_SUBJECT_H
#define FIT_FIT_SUBJECT_H

#include "fit/fit.h"

typedef struct fit_subject_result {
    int status;       /* FIT_S_*: of the whole fit (bound: a shared setting at a bound) */
    char message[160];
    size_t nshared;
    double value[FIT_MAXFREE], se[FIT_MAXFREE]; /* the shared settings */
    double lo[FIT_MAXFREE], hi[FIT_MAXFREE];    /* their bounds */
    long iterations, simulations;
    size_t nsaccades;  /* fitted (not too short) */
    size_t nsamples;   /* N */
    size_t nparams;    /* P */
    double rms;        /* deg, over all fitted samples */
} fit_subject_result;

/* Fit model to the S saccades d[0..S) with o->free per saccade and
 * shared[0..nshared) common (bounds NAN: fit.h's defaults).  per[s]
 * receives saccade s's row: value[]/se[] hold its own settings then the
 * shared ones (nfree = o->nfree + nshared), rms, max_error, the fitted
 * model's peak velocity and duration, the fit's iterations, the
 * simulations of that saccade, status (the whole fit's, or bound when one
 * of its own settings is at a bound, or too-short).  Returns out->status,
 * FIT_EARG (too many settings, a key without default bounds: out->message)
 * or FIT_ENOMEM. */
int fit_subject(const fit_opts *o, const fit_free *shared, size_t nshared, int model,
                const fit_data *d, size_t S, size_t nworkers, fit_result *per,
                fit_subject_result *out);

#endif
