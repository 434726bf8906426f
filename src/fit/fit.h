/* fit.h - fit the model to one recorded saccade (issue 14, item 3).
 *
 * Least squares between the recorded positions x_i (deg, mirrored to the
 * rightward convention, detect.h) at the sample times t_i (s from the
 * window's first sample, which is the model's t = 0) and the model's
 * theta(t_i), over the free settings, each within bounds [lo, hi]:
 *
 *   minimize  sum_i (theta(t_i; p) - x_i)^2
 *
 * The model starts at rest at the recorded start position (input.start,
 * input.initial = equilibrium), and input.amplitude is the size of the
 * movement (final position - start).
 *
 * Solver.  GSL's gsl_multifit_nlinear, trust region with Levenberg-
 * Marquardt steps (gsl_multifit_nlinear_trs_lm, More scaling, QR).  Bounds by
 * a logistic transform: the solver works on u in R, p = lo + (hi - lo) /
 * (1 + exp(-u)), so every trial point is inside the bounds and the model
 * is never asked for an inadmissible value (a clamp would put a flat
 * residual outside and stall the steps).  A fit within 1e-3 (hi - lo) of a
 * bound has status "bound": the data ask for more than the bounds allow
 * (a finding, not a failure).
 *
 * Tolerances.  The reported model (rms, max_error, peak velocity and
 * duration of the solution; fit_model_at() and fit_model_eval()) runs at
 * o->base's solver.rtol and atol: FIT_RTOL 1e-8 and FIT_ATOL 1e-9 by
 * default (studies take the tighter of theirs and these).  The search (the
 * iterations and their Jacobians) runs at 10 times those, at most
 * FIT_SEARCH_RTOL 1e-7 and FIT_SEARCH_ATOL 1e-8, never tighter than the
 * reported model's.  Measured on 12-28 deg saccades of both models, theta
 * at rtol 1e-7 is within 3e-6 deg of a run at rtol 1e-11 (a bias that
 * moves a fit at 0.02 deg noise, 150 samples, by at most 3e-6 sqrt(150) /
 * 0.02 = 2e-3 of its standard errors), and a run costs about 0.8 of one
 * at 1e-8.
 *
 * Jacobian.  Forward differences in u with step h = sqrt(10 rtol) of the
 * search (1e-3 at 1e-7), where the difference's truncation (~ h) and the
 * solver's noise (~ 10 rtol / h: the global error runs about 10 times
 * rtol) balance; each column one simulation, the residuals at u from the
 * evaluation the solver just made; backward where the forward point
 * fails.  Against central differences at rtol 1e-11 the columns are
 * within 3e-3 relative (2-norm) on 3-28 deg saccades of both models
 * (tests/unit_fit.c; 1.2e-2 with h = sqrt(rtol), near a bound where a
 * step in u moves theta least).  The onset's column needs no simulation:
 * the eye rests until the pulse, so a run starts at the pulse onset and
 * the onset only slides the samples along its trajectory (theta(t) =
 * theta_run(t - onset), the rest position before it); the column is
 * -dtheta/dt at the samples, exact for the interpolant below.  A Jacobian
 * of the four default settings costs 3 simulations.
 *
 * Convergence.  GSL's trust-region iteration, ended by GSL's own test
 * (x_tol 1e-6, g_tol 1e-8), by an accepted step that lowered chi^2 =
 * SSR / s^2 (s^2 = SSR / (n - p) after the step) by at most FIT_CHI2_STEP
 * 1e-4, or when no step lowers the cost any more (GSL_ENOPROG: 15
 * rejected steps in a row, the minimum at the solver's noise floor).
 * GSL's test alone asks for steps of 1e-6 relative, which the iterations
 * reach only at the noise floor, after rejected steps; a chi^2 1e-4 above
 * the minimum is a few hundredths of a standard error from it.
 *
 * Model output at the sample times.  The engine samples theta and dtheta on
 * its grid t_k = k dt from the solver's own interpolant (integrate.h), with
 * dt = FIT_DT = 0.25 ms here, and theta at t_i is the cubic Hermite
 * interpolant of the two grid points around it (value and slope at both):
 * the error is at most h^4/384 max|theta''''|: measured at h = 0.25 ms on
 * 3-30 deg saccades, under 5e-8 deg for the complete model and 1.2e-6 deg
 * for the reduced one (its rates have corners where a muscle changes
 * branch); 16 times that at 0.5 ms.  A run ends two grid steps after the
 * last sample, or after the pulse when that is later.
 *
 * Uncertainty.  At the solution, cov(u) = s^2 (J^T J)^-1 with s^2 =
 * SSR / (n - p) (J the Jacobian in u, n samples, p free settings), and the
 * standard error of setting k is |dp_k/du_k| sqrt(cov(u)_kk) (the delta
 * method; exact for the linearized problem).  Near a bound it says little
 * (the logistic's slope vanishes there): read it with the status.
 *
 * Status:
 *   ok             converged ("Convergence" above), inside the bounds
 *   bound          converged with a setting at a bound
 *   no-convergence the iteration limit was reached
 *   solver-failed  the model could not be simulated at the start point or
 *                  around the solution, or GSL failed
 *   too-short      fewer than max(10, 3 p) valid samples in the window
 *
 * Ownership: everything here works on the caller's structures; fit_one()
 * allocates only for its call. */
#ifndef FIT_FIT_H
#define FIT_FIT_H

#include <gsl/gsl_multifit_nlinear.h>
#include <stddef.h>

#include "job/sim.h"

#define FIT_MAXFREE 16
#define FIT_RTOL 1e-8
#define FIT_ATOL 1e-9
#define FIT_DT 2.5e-4
#define FIT_SEARCH_RTOL 1e-7
#define FIT_SEARCH_ATOL 1e-8
#define FIT_CHI2_STEP 1e-4

enum {
    FIT_S_OK,
    FIT_S_BOUND,
    FIT_S_NOCONV,
    FIT_S_SOLVER,
    FIT_S_SHORT,
    FIT_NSTATUS
};
/* "ok", "bound", "no-convergence", "solver-failed", "too-short" */
extern const char *const fit_status_names[FIT_NSTATUS];

typedef struct fit_free {
    char key[64];   /* a setting path (sim.h): input.* or params.* */
    double lo, hi;  /* bounds; both NAN: the defaults of fit_free_parse() */
} fit_free;

typedef struct fit_opts {
    sim_config base; /* every setting that is not free; models: ignored */
    size_t nfree;
    fit_free free[FIT_MAXFREE];
    int max_iter;    /* of the solver; default 100 */
} fit_opts;

/* base: sim_config_defaults() with solver.rtol FIT_RTOL, atol FIT_ATOL (the
 * reported model's; the search's follow from them, "Tolerances" above);
 * free: input.pulse_ag, input.pulse_width, input.amplitude,
 * input.pulse_onset with their default bounds. */
void fit_opts_defaults(fit_opts *o);

/* Replace the free settings by list: "KEY[=LO:HI],KEY[=LO:HI],...".  A key
 * must be a setting of input.* (not input.initial, input.start) or
 * params.*; without bounds it gets the defaults:
 *   input.pulse_ag [0.05, 1] (above 1 only when its bounds say so),
 *   input.pulse_ant, input.step_ag, input.step_ant [0, 1],
 *   input.pulse_width [0.002, 0.15] s, input.amplitude [0, 60] deg,
 *   input.pulse_onset [0, onset + 0.01] s (onset: the recorded onset,
 *     in window time),
 *   any other: [v/4, 4 v] around its default value v (> 0; a key whose
 *     default is 0 or negative needs bounds).
 * Errors (FIT_EARG, err names the key): unknown key, a key that cannot be
 * free, a key given twice, bounds not numbers or lo >= hi, more than
 * FIT_MAXFREE keys. */
int fit_free_parse(fit_opts *o, const char *list, char *err, size_t errlen);

/* One saccade's data, in the model's frame. */
typedef struct fit_data {
    const double *t; /* s from the window's first sample, increasing */
    const double *x; /* deg, mirrored; valid samples only */
    size_t n;
    double start;     /* deg, mirrored start position: input.start */
    double amplitude; /* deg, recorded (initial value of input.amplitude) */
    double onset;     /* s, recorded onset in window time (initial values) */
} fit_data;

/* Saccade q of rec as fit data (fit.h needs no recording: this is the one
 * bridge): the window's valid samples, times from its first sample, x
 * mirrored by its direction, into t and x (room for q->last - q->first + 1
 * values each, the caller's). */
struct fit_recording;
struct fit_saccade;
fit_data fit_window(const struct fit_recording *rec, const struct fit_saccade *q, double *t,
                    double *x);

typedef struct fit_result {
    int status;      /* FIT_S_* */
    size_t nfree;
    double value[FIT_MAXFREE], se[FIT_MAXFREE]; /* NAN when not available */
    double rms, max_error;     /* deg, over the window's valid samples */
    double peak_velocity;      /* deg/s, the fitted model's (sim metrics) */
    double duration;           /* s, the fitted model's (spec section 8) */
    long iterations, simulations;
    char message[160];         /* why, for statuses other than ok */
} fit_result;

/* Fit model (SIM_COMPLETE or SIM_REDUCED) to d.  Returns the status (also
 * in res->status); < 0 only for out of memory (FIT_ENOMEM). */
int fit_one(const fit_opts *o, int model, const fit_data *d, fit_result *res);

/* The model's theta at the times t[0..n) for the settings values[] of
 * o->free (the fitted ones, say) and the data's start: for plots and
 * tests.  Returns 0, or > 0 when the run fails. */
int fit_model_at(const fit_opts *o, int model, const fit_data *d, const double *values,
                 const double *t, size_t n, double *theta);

/* The same, and the run's sim_result into *res (when not NULL: peak
 * velocity, duration of the fitted model). */
int fit_model_eval(const fit_opts *o, int model, const fit_data *d, const double *values,
                   const double *t, size_t n, double *theta, sim_result *res);

/* ---- for fits beyond one saccade (fit_subject.c) ---------------------------- */

/* The bounds (the given ones, else the defaults above) and the initial
 * value fit_one() uses for free setting k of o, model and d.  0, or
 * FIT_EARG (a key without default bounds) with why. */
int fit_param_start(const fit_opts *o, int model, const fit_data *d, size_t k, double *lo,
                    double *hi, double *init, char *why, size_t whylen);

/* The search's Jacobian at the settings values[] (fit_one()'s, "Jacobian"
 * above, at its tolerances), in the settings themselves: J[i * p + k] =
 * d theta(t_i) / d value_k for the data's samples, p = o->nfree, bounds as
 * fit_one() takes them.  For tests.  0, > 0 when a run fails, FIT_EARG (a
 * key without default bounds), FIT_ENOMEM. */
int fit_jacobian(const fit_opts *o, int model, const fit_data *d, const double *values,
                 double *J);

/* One saccade's part of a larger problem (fit_subject.c) by fit_one()'s
 * search ("Tolerances", "Jacobian" above): the settings o->free at the
 * solver's variables u[0..p) (p = o->nfree; bounds lo[], hi[], the
 * logistic below).  fit_search_resid(): the residuals theta(t_i) - x_i at
 * the data's samples into f[0..d->n), and dtheta/dt there into dth (the
 * onset's column; NULL: not wanted), one simulation.  fit_search_jac():
 * the Jacobian in u at u, J[i * ldj + k], from the residuals f and rates
 * dth at u (fit_search_resid()'s; dth may be NULL when the onset is not
 * free): one simulation per column but the onset's.  Both add their
 * simulations to *sims; 0, > 0 when a run fails, FIT_ENOMEM. */
int fit_search_resid(const fit_opts *o, int model, const fit_data *d, const double *lo,
                     const double *hi, const double *u, double *f, double *dth, long *sims);
int fit_search_jac(const fit_opts *o, int model, const fit_data *d, const double *lo,
                   const double *hi, const double *u, const double *f, const double *dth,
                   double *J, size_t ldj, long *sims);

/* fit_one()'s iteration on w (n residuals, p unknowns), to at most
 * max_iter iterations, with its stopping rules ("Convergence" above) but
 * an accepted step's chi^2 limit chi2_step (fit_one(): FIT_CHI2_STEP):
 * GSL_SUCCESS, GSL_EMAXITER, or GSL's failure. */
int fit_iterate(gsl_multifit_nlinear_workspace *w, int max_iter, size_t n, size_t p,
                double chi2_step);

/* The bounded transform of fit_one() (the logistic above). */
double fit_u_to_p(double lo, double hi, double u);
double fit_p_to_u(double lo, double hi, double p);
double fit_dp_du(double lo, double hi, double p);

/* A forward-difference step in u for runs at FIT_RTOL (sqrt(FIT_RTOL);
 * the fits' own step is the search's, "Jacobian" above) and the residual
 * of a trial point the model cannot run (deg), shared by every fitter. */
#define FIT_FD_STEP 1e-4
#define FIT_FAIL_RESID 1e3

#endif
