/* fit_subject.h - a subject fit: settings shared by every saccade of a
 * recording (issue 14, item 4).
 *
 * Unknowns: the shared settings g (params.*, common to all saccades) and,
 * for each saccade s, its own control settings p_s (o->free: by default the
 * pulse height and width, the amplitude, the onset).  One least-squares
 * problem over all of them, minimize sum_s sum_i (theta_s(t_i; g, p_s) -
 * x_si)^2, with gsl_multifit_nlinear (trust region LM, as fit.h, the same
 * bounded logistic transform).  The economies of fit_one() (fit.h):
 * every run starts at its pulse onset; the search (iterations and
 * Jacobians) runs at fit.h's search tolerances (rtol 1e-7 for the
 * reported model's 1e-8) with the difference step sqrt(10 rtol); an
 * onset's Jacobian column is -dtheta/dt at the samples, no simulation;
 * the reported residuals, RMS and metrics come from one run of each
 * saccade at the reported model's tolerances; fit_iterate()'s stopping
 * rules, with an accepted step's chi^2 limit FIT_SUBJECT_CHI2_STEP.
 *
 * Why 1e-3 and not fit_one()'s 1e-4: a setting these data hardly
 * determine (a shared Fmax whose standard error is 20-100 % of its value
 * on the GazeBase excerpt) is a long flat valley, and the trust region
 * crawls along it, each step lowering chi^2 by 1e-2 to 1e-4 for dozens of
 * iterations (the reduced model: 85 iterations at 1e-4, the last 70 of
 * them moving Fmax by 0.08 of its standard error and chi^2 by 0.2 in
 * all).  Against reference fits (search at rtol 1e-9, step 1e-4, no chi^2
 * test: GSL's own test, 12 to 99 iterations) of the GazeBase excerpt
 * (both models) and of bench_fit's 10 engine saccades, the fits at 1e-3
 * are within chi^2 0.025-0.21 of the reference and every shared setting
 * within 0.09 of its standard error; at 1e-2 within 0.17 of it (fewer
 * iterations still); at 1e-4 the reduced model's fit costs 2.5 times
 * 1e-3's.  The standard errors from the search's Jacobian agree with
 * those of a central-difference Jacobian at rtol 1e-11 at the same point
 * within 3 % on the GazeBase excerpt (Fmax 21.4 against 21.2 gt complete,
 * 102.6 against 102.6 reduced; tau_act within 9 %) and bench_fit's
 * saccades (3.40 against 3.38); the former method (rtol 1e-8, step 1e-4)
 * gave 10.6 for the complete model's 21.2: too little for a setting the
 * data hardly determine.
 *
 * The Jacobian is block-sparse: the rows of saccade s depend on g and on
 * p_s only, so its block is computed with |g| + |p_s| simulations of
 * saccade s alone (one less with the onset free; the residuals are the
 * evaluation's the solver just made; the columns of the other saccades'
 * settings are zero there and cost nothing).  A Jacobian costs
 * S (|g| + |p| - 1) simulations with the default settings, a residual
 * evaluation S: linear in the number of saccades.  Each
 * evaluation runs the saccades in parallel over nworkers forked processes
 * (fit_pool.h), one task per saccade, so the result does not depend on
 * nworkers.  The Jacobian is held dense (N rows x |g| + S |p| columns) for
 * GSL's QR: its linear algebra grows as S^3 but stays below a millisecond
 * per iteration for tens of saccades, far under the simulations.
 *
 * Standard errors from the whole problem's Jacobian at the solution (the
 * search's), s^2 = SSR / (N - P) (N samples, P unknowns; SSR of the
 * reported runs), by the delta method as in fit.h.
 * Saccades with fewer than max(10, 3 |p|) valid samples are left out (their
 * row says too-short).
 *
 * Ownership: everything is the caller's; allocations only for the call. */
#ifndef FIT_FIT_SUBJECT_H
#define FIT_FIT_SUBJECT_H

#include "fit/fit.h"

/* An accepted step lowering chi^2 by at most this ends the fit (above). */
#define FIT_SUBJECT_CHI2_STEP 1e-3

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
