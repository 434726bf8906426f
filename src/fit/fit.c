/* fit.c - one saccade, one model: GSL's trust-region Levenberg-Marquardt on
 * the engine's trajectory (fit.h). */
#include "fit/fit.h"

#include "fit/detect.h"
#include "fit/recording.h"

#include <gsl/gsl_blas.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_matrix.h>
#include <gsl/gsl_multifit_nlinear.h>
#include <gsl/gsl_vector.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char *const fit_status_names[FIT_NSTATUS] = {"ok", "bound", "no-convergence",
                                                   "solver-failed", "too-short"};

#define FD_STEP FIT_FD_STEP       /* forward-difference step in u (fit.h) */
#define FAIL_RESID FIT_FAIL_RESID /* deg: a trial point the model cannot run is rejected */

static const char *const default_free[] = {"input.pulse_ag", "input.pulse_width",
                                           "input.amplitude", "input.pulse_onset"};

void fit_opts_defaults(fit_opts *o)
{
    memset(o, 0, sizeof *o);
    sim_config_defaults(&o->base);
    o->base.rtol = FIT_RTOL;
    o->base.atol = FIT_ATOL;
    o->base.dt = FIT_DT;
    o->base.input.initial = INP_INITIAL_EQUILIBRIUM;
    o->max_iter = 100;
    o->nfree = sizeof default_free / sizeof default_free[0];
    for (size_t i = 0; i < o->nfree; i++) {
        snprintf(o->free[i].key, sizeof o->free[i].key, "%s", default_free[i]);
        o->free[i].lo = o->free[i].hi = NAN;
    }
}

/* The value of setting key in c for model (the initial value of a free
 * setting); NAN for a key that cannot be free.  sim.h has setting by path
 * but no getter: the input keys are read from their fields here. */
static double current_value(const sim_config *c, int model, const char *key)
{
    const inp_config *in = &c->input;
    if (!strncmp(key, "params.", 7)) {
        const char *k = key + 7;
        for (int m = 0; m < SIM_NMODELS; m++) {
            size_t len = strlen(sim_model_names[m]);
            if (!strncmp(k, sim_model_names[m], len) && k[len] == '.') {
                k += len + 1;
                model = m; /* a model's own value */
                break;
            }
        }
        const prm_info *info = prm_find(k);
        return info ? prm_get(&c->prm[model], info) : (double)NAN;
    }
    static const struct {
        const char *key;
        size_t off;
    } input_keys[] = {
        {"input.amplitude", offsetof(inp_config, amplitude)},
        {"input.pulse_width", offsetof(inp_config, pulse_width)},
        {"input.pulse_onset", offsetof(inp_config, pulse_onset)},
        {"input.pulse_ag", offsetof(inp_config, pulse_ag)},
        {"input.pulse_ant", offsetof(inp_config, pulse_ant)},
        {"input.step_ag", offsetof(inp_config, step_ag)},
        {"input.step_ant", offsetof(inp_config, step_ant)},
        {"input.width_error", offsetof(inp_config, width_error)},
        {"input.height_error", offsetof(inp_config, height_error)},
    };
    for (size_t i = 0; i < sizeof input_keys / sizeof input_keys[0]; i++)
        if (!strcmp(key, input_keys[i].key))
            return *(const double *)((const char *)in + input_keys[i].off);
    return NAN;
}

int fit_free_parse(fit_opts *o, const char *list, char *err, size_t errlen)
{
    fit_free f[FIT_MAXFREE];
    size_t n = 0;
    const char *p = list;
    if (!*list)
        return fit_errorf(err, errlen, FIT_EARG, "no free setting given");
    while (*p) {
        size_t len = strcspn(p, ",");
        if (n == FIT_MAXFREE)
            return fit_errorf(err, errlen, FIT_EARG, "more than %d free settings", FIT_MAXFREE);
        char item[160];
        if (len == 0 || len >= sizeof item)
            return fit_errorf(err, errlen, FIT_EARG, "free setting %zu: %s", n + 1,
                           len ? "too long" : "empty (two commas?)");
        memcpy(item, p, len);
        item[len] = '\0';
        p += len + (p[len] == ',');
        char *eq = strchr(item, '=');
        double lo = NAN, hi = NAN;
        if (eq) {
            *eq = '\0';
            char *colon = strchr(eq + 1, ':'), *end1, *end2;
            if (!colon)
                return fit_errorf(err, errlen, FIT_EARG, "bounds of '%s': need LO:HI, got '%s'", item, eq + 1);
            *colon = '\0';
            lo = strtod(eq + 1, &end1);
            hi = strtod(colon + 1, &end2);
            if (end1 == eq + 1 || *end1 || end2 == colon + 1 || *end2 || !isfinite(lo) ||
                !isfinite(hi))
                return fit_errorf(err, errlen, FIT_EARG, "bounds of '%s': '%s:%s' are not two numbers",
                               item, eq + 1, colon + 1);
            if (!(lo < hi))
                return fit_errorf(err, errlen, FIT_EARG, "bounds of '%s': lo %g >= hi %g", item, lo, hi);
        }
        if (strlen(item) >= sizeof f[0].key || !sim_path_valid(item)) {
            sim_config tmp;
            sim_config_defaults(&tmp);
            char why[256];
            sim_set_number(&tmp, item, 0.0, why, sizeof why); /* for its suggestion */
            return fit_errorf(err, errlen, FIT_EARG, "free setting: %s", why);
        }
        if (isnan(current_value(&o->base, SIM_COMPLETE, item)))
            return fit_errorf(err, errlen, FIT_EARG, "'%s' cannot be a free setting (only input.* levels, "
                           "times and heights, and params.*)", item);
        /* A constant that a derive switch computes (params.derive_tendon:
         * kte, ltc; derive_passive: kme, lmc) cannot be free: the switch
         * refuses it at every trial point, so every fit would fail at its
         * start.  Said here, where the key is, for the study and --free. */
        sim_config tmp = o->base;
        char why[256];
        if (sim_config_finalize(&tmp, why, sizeof why) == SIM_OK &&
            sim_set_number(&tmp, item, current_value(&o->base, SIM_COMPLETE, item), why,
                           sizeof why) == SIM_OK &&
            sim_config_finalize(&tmp, why, sizeof why) != SIM_OK)
            return fit_errorf(err, errlen, FIT_EARG, "free setting '%s': %s", item, why);
        for (size_t i = 0; i < n; i++)
            if (!strcmp(f[i].key, item))
                return fit_errorf(err, errlen, FIT_EARG, "free setting '%s' given twice", item);
        snprintf(f[n].key, sizeof f[n].key, "%s", item);
        f[n].lo = lo;
        f[n].hi = hi;
        n++;
    }
    memcpy(o->free, f, n * sizeof f[0]);
    o->nfree = n;
    return FIT_OK;
}

fit_data fit_window(const fit_recording *rec, const fit_saccade *q, double *t, double *x)
{
    size_t n = 0;
    for (size_t j = q->first; j <= q->last; j++)
        if (rec->ok[j]) {
            t[n] = rec->t[j] - rec->t[q->first];
            x[n] = q->direction * rec->x[j];
            n++;
        }
    return (fit_data){t, x, n, q->start, q->amplitude, rec->t[q->onset] - rec->t[q->first]};
}

/* ---- the model at the sample times ------------------------------------------ */

typedef struct fit_ctx {
    const fit_opts *o;
    int model;
    const fit_data *d;
    size_t p;
    double lo[FIT_MAXFREE], hi[FIT_MAXFREE];
    int above1[FIT_MAXFREE]; /* input.pulse_ag allowed above 1 */
    int k_onset;      /* the free input.pulse_onset, or -1 */
    double rtol, atol; /* of the runs: the search's or the model's (fit.h) */
    double fd_step;   /* forward-difference step in u */
    double t_max;     /* the last time asked for */
    trj_traj *traj;
    sim_result last;  /* of the last successful run */
    long sims;
    /* the last evaluation, reused by the Jacobian at the same point */
    gsl_vector *u_last, *f_last;
    double *dth_last; /* dtheta at the samples of the last evaluation (onset's column) */
    int have_last;
    sim_result *res_out; /* fit_model_eval's */
    char why[256];    /* the last failure */
} fit_ctx;

double fit_u_to_p(double lo, double hi, double u)
{
    return lo + (hi - lo) / (1.0 + exp(-u));
}

double fit_p_to_u(double lo, double hi, double p)
{
    double s = (p - lo) / (hi - lo);
    s = fmin(fmax(s, 1e-6), 1.0 - 1e-6); /* a start on a bound: just inside */
    return log(s / (1.0 - s));
}

double fit_dp_du(double lo, double hi, double p)
{
    return (p - lo) * (hi - p) / (hi - lo);
}

static double to_p(const fit_ctx *c, size_t k, double u)
{
    return fit_u_to_p(c->lo[k], c->hi[k], u);
}

static double to_u(const fit_ctx *c, size_t k, double p)
{
    return fit_p_to_u(c->lo[k], c->hi[k], p);
}

static double dp_du(const fit_ctx *c, size_t k, double p)
{
    return fit_dp_du(c->lo[k], c->hi[k], p);
}

/* Run the model with the settings values[] and write theta at t[0..n)
 * (and its rate at t into dtheta, when not NULL).
 *
 * The eye rests at the start until the pulse begins, so the run starts at
 * the pulse onset: it simulates with input.pulse_onset 0 and theta(t) is
 * the run's theta at t - onset (the rest state before it).  The model is
 * time-invariant and the rest state is its equilibrium, so this is the
 * same solution as a run from the window's first sample, without the
 * integration of the rest before the pulse; and the onset moves the
 * samples along one trajectory (theta is exactly smooth in the onset:
 * its Jacobian column is -dtheta, no simulation).  The run ends two grid
 * steps after the last time asked for, or after the pulse when that is
 * later (sim_run refuses a pulse past the end). */
static int run_at(fit_ctx *c, const double *values, const double *t, size_t n, double *theta,
                  double *dtheta)
{
    const fit_opts *o = c->o;
    sim_config cfg = o->base;
    char err[256];
    cfg.models = SIM_MASK(c->model);
    cfg.dt = FIT_DT;
    cfg.rtol = c->rtol;
    cfg.atol = c->atol;
    cfg.input.start = c->d->start;
    cfg.input.initial = INP_INITIAL_EQUILIBRIUM;
    for (size_t k = 0; k < c->p; k++) {
        int rc;
        if (c->above1[k] && values[k] > 1.0) {
            /* The settings table keeps input.pulse_ag in [0, 1] (a firing
             * rate as a fraction of the maximum); bounds above 1 are the
             * caller's permission, and sim_run() reads the field as given. */
            cfg.input.pulse_ag = values[k];
            rc = SIM_OK;
        } else {
            rc = sim_set_number(&cfg, o->free[k].key, values[k], err, sizeof err);
        }
        if (rc != SIM_OK) {
            snprintf(c->why, sizeof c->why, "%s", err);
            return 1;
        }
    }
    double onset = cfg.input.pulse_onset;
    double pulse = cfg.input.matched ? 0.0 : cfg.input.pulse_width + cfg.input.width_error;
    cfg.input.pulse_onset = 0.0;
    cfg.t_end = fmax(c->t_max - onset, pulse) + 2 * FIT_DT;
    if (sim_config_finalize(&cfg, err, sizeof err) != SIM_OK) {
        snprintf(c->why, sizeof c->why, "%s", err);
        return 1;
    }
    sim_result res;
    c->sims++;
    if (sim_run(&cfg, c->model, &res, c->traj) != SIM_OK) {
        snprintf(c->why, sizeof c->why, "%s", res.message);
        return 1;
    }
    c->last = res;
    if (c->res_out)
        *c->res_out = res;
    /* cubic Hermite between the grid rows around each t (fit.h) */
    const trj_traj *tr = c->traj;
    for (size_t i = 0; i < n; i++) {
        double tau = t[i] - onset;
        if (tau <= 0) { /* at rest */
            theta[i] = trj_row(tr, 0)[TRJ_THETA];
            if (dtheta)
                dtheta[i] = 0.0;
            continue;
        }
        double kf = floor(tau / FIT_DT);
        size_t k = (size_t)kf;
        if (k + 1 >= tr->n)
            k = tr->n - 2;
        const double *a = trj_row(tr, k), *b = trj_row(tr, k + 1);
        double h = b[TRJ_T] - a[TRJ_T], s = (tau - a[TRJ_T]) / h;
        double s2 = s * s, s3 = s2 * s;
        theta[i] = (2 * s3 - 3 * s2 + 1) * a[TRJ_THETA] + (s3 - 2 * s2 + s) * h * a[TRJ_DTHETA] +
                   (-2 * s3 + 3 * s2) * b[TRJ_THETA] + (s3 - s2) * h * b[TRJ_DTHETA];
        if (dtheta) /* the interpolant's own slope */
            dtheta[i] = 6 * (s2 - s) * (a[TRJ_THETA] - b[TRJ_THETA]) / h +
                        (3 * s2 - 4 * s + 1) * a[TRJ_DTHETA] + (3 * s2 - 2 * s) * b[TRJ_DTHETA];
    }
    return 0;
}

static int residuals_u(fit_ctx *c, const gsl_vector *u, double *f, double *dth)
{
    double v[FIT_MAXFREE];
    for (size_t k = 0; k < c->p; k++)
        v[k] = to_p(c, k, gsl_vector_get(u, k));
    if (run_at(c, v, c->d->t, c->d->n, f, dth))
        return 1;
    for (size_t i = 0; i < c->d->n; i++)
        f[i] -= c->d->x[i];
    return 0;
}

static int same_point(const fit_ctx *c, const gsl_vector *u)
{
    if (!c->have_last)
        return 0;
    for (size_t k = 0; k < c->p; k++)
        if (gsl_vector_get(c->u_last, k) != gsl_vector_get(u, k))
            return 0;
    return 1;
}

/* The residuals at u, and u, f, dtheta kept as the last evaluation. */
static int eval_keep(fit_ctx *c, const gsl_vector *u, gsl_vector *f)
{
    if (residuals_u(c, u, f->data, c->dth_last)) {
        c->have_last = 0;
        return 1;
    }
    gsl_vector_memcpy(c->u_last, u);
    if (f != c->f_last)
        gsl_vector_memcpy(c->f_last, f);
    c->have_last = 1;
    return 0;
}

static int gsl_f(const gsl_vector *u, void *data, gsl_vector *f)
{
    fit_ctx *c = data;
    if (same_point(c, u)) { /* the start point, checked before the solver began */
        gsl_vector_memcpy(f, c->f_last);
        return GSL_SUCCESS;
    }
    if (eval_keep(c, u, f))
        /* a trial point the model cannot run: a large residual, so the
         * trust region rejects the step and shrinks */
        gsl_vector_set_all(f, FAIL_RESID);
    return GSL_SUCCESS;
}

/* The search's Jacobian in u at u (fit.h, "Jacobian") from the residuals
 * f0 and the rates dth of the evaluation at u: a simulation per column but
 * the onset's.  GSL_SUCCESS, or GSL_EFAILED when both difference points of
 * a column fail (or out of memory). */
static int jac_columns(fit_ctx *c, const gsl_vector *u, const double *f0, const double *dth,
                       gsl_matrix *J)
{
    size_t n = c->d->n;
    int rc = GSL_EFAILED;
    gsl_vector *f1 = gsl_vector_alloc(n), *uu = gsl_vector_alloc(c->p);
    if (!f1 || !uu)
        goto out;
    for (size_t k = 0; k < c->p; k++) {
        if ((int)k == c->k_onset) { /* exact: the samples slide along theta (run_at) */
            double dpdu = dp_du(c, k, to_p(c, k, gsl_vector_get(u, k)));
            for (size_t i = 0; i < n; i++)
                gsl_matrix_set(J, i, k, -dth[i] * dpdu);
            continue;
        }
        double h = c->fd_step;
        gsl_vector_memcpy(uu, u);
        gsl_vector_set(uu, k, gsl_vector_get(u, k) + h);
        if (residuals_u(c, uu, f1->data, NULL)) {
            h = -h; /* backward where the forward point fails */
            gsl_vector_set(uu, k, gsl_vector_get(u, k) + h);
            if (residuals_u(c, uu, f1->data, NULL))
                goto out;
        }
        for (size_t i = 0; i < n; i++)
            gsl_matrix_set(J, i, k, (f1->data[i] - f0[i]) / h);
    }
    rc = GSL_SUCCESS;
out:
    gsl_vector_free(f1);
    gsl_vector_free(uu);
    return rc;
}

static int gsl_df(const gsl_vector *u, void *data, gsl_matrix *J)
{
    fit_ctx *c = data;
    /* GSL asks for the Jacobian where it has just evaluated f */
    if (!same_point(c, u) && eval_keep(c, u, c->f_last))
        return GSL_EFAILED;
    return jac_columns(c, u, c->f_last->data, c->dth_last, J);
}

/* Default bounds of a free setting (fit.h); 0, or FIT_EARG with why. */
static int default_bounds(const fit_opts *o, int model, const fit_data *d, const char *key,
                          double *lo, double *hi, char *why, size_t whylen)
{
    if (!strcmp(key, "input.pulse_ag"))
        *lo = 0.05, *hi = 1.0;
    else if (!strcmp(key, "input.pulse_ant") || !strcmp(key, "input.step_ag") ||
             !strcmp(key, "input.step_ant"))
        *lo = 0.0, *hi = 1.0;
    else if (!strcmp(key, "input.pulse_width"))
        *lo = 0.002, *hi = 0.15;
    else if (!strcmp(key, "input.amplitude"))
        *lo = 0.0, *hi = 60.0;
    else if (!strcmp(key, "input.pulse_onset"))
        *lo = 0.0, *hi = fmax(d->onset, 0.0) + 0.01;
    else {
        double v = current_value(&o->base, model, key);
        if (!(v > 0))
            return fit_errorf(why, whylen, FIT_EARG, "'%s' (default %g) needs bounds", key, v);
        *lo = v / 4, *hi = 4 * v;
    }
    return 0;
}

/* Initial value of a free setting from the data, else its current value. */
static double initial_value(const fit_ctx *c, size_t k)
{
    const char *key = c->o->free[k].key;
    const fit_data *d = c->d;
    double v;
    if (!strcmp(key, "input.amplitude"))
        v = d->amplitude;
    else if (!strcmp(key, "input.pulse_onset"))
        v = d->onset - 0.006; /* the eye moves about 6 ms after the pulse begins */
    else if (!strcmp(key, "input.pulse_width"))
        v = 0.004 + 0.0018 * d->amplitude; /* sim.c's main-sequence guess */
    else if (!strcmp(key, "input.pulse_ag"))
        v = 0.8 * c->hi[k] + 0.2 * c->lo[k]; /* inside: a start on the bound stalls */
    else
        v = current_value(&c->o->base, c->model, key);
    return fmin(fmax(v, c->lo[k]), c->hi[k]);
}

static void set_status(fit_result *r, int status, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static void set_status(fit_result *r, int status, const char *fmt, ...)
{
    va_list ap;
    r->status = status;
    va_start(ap, fmt);
    vsnprintf(r->message, sizeof r->message, fmt, ap);
    va_end(ap);
}

static double max_time(const double *t, size_t n)
{
    double m = 0.0;
    for (size_t i = 0; i < n; i++)
        m = fmax(m, t[i]);
    return m;
}

/* The search's runs (fit.h, "Tolerances", "Jacobian"): 10 times the
 * model's tolerances, at most FIT_SEARCH_RTOL and FIT_SEARCH_ATOL, never
 * tighter than the model's; the difference step sqrt(10 rtol); and which
 * column is the onset's. */
static void search_setup(fit_ctx *c, const double *t, size_t n)
{
    const sim_config *b = &c->o->base;
    c->rtol = fmax(b->rtol, fmin(10 * b->rtol, FIT_SEARCH_RTOL));
    c->atol = fmax(b->atol, fmin(10 * b->atol, FIT_SEARCH_ATOL));
    c->fd_step = sqrt(10 * c->rtol);
    c->t_max = max_time(t, n);
    c->k_onset = -1;
    for (size_t k = 0; k < c->p; k++)
        if (!strcmp(c->o->free[k].key, "input.pulse_onset"))
            c->k_onset = (int)k;
}

/* GSL's trust-region iteration (gsl_multifit_nlinear_driver's loop) with
 * a test of the fit's own (fit.h, "Convergence"; chi2_step: FIT_CHI2_STEP
 * here).  Returns GSL_SUCCESS (converged, or no step lowers the cost any
 * more: the minimum at the solver's noise floor), GSL_EMAXITER, or GSL's
 * failure. */
static int iterate(gsl_multifit_nlinear_workspace *w, int max_iter, size_t n, size_t p,
                   double chi2_step)
{
    for (int iter = 0; iter < max_iter; iter++) {
        double ss0 = gsl_blas_dnrm2(w->f);
        int rc = gsl_multifit_nlinear_iterate(w);
        if (rc == GSL_ENOPROG) /* 15 rejected steps in a row */
            return iter ? GSL_SUCCESS : GSL_EMAXITER; /* as GSL's driver */
        if (rc != GSL_SUCCESS)
            return rc;
        int info;
        if (gsl_multifit_nlinear_test(1e-6, 1e-8, 0.0, &info, w) == GSL_SUCCESS)
            return GSL_SUCCESS;
        double ss = gsl_blas_dnrm2(w->f);
        if (ss0 * ss0 - ss * ss <= chi2_step * ss * ss / (double)(n - p))
            return GSL_SUCCESS;
    }
    return GSL_EMAXITER;
}

int fit_one(const fit_opts *o, int model, const fit_data *d, fit_result *res)
{
    memset(res, 0, sizeof *res);
    res->nfree = o->nfree;
    for (size_t k = 0; k < FIT_MAXFREE; k++)
        res->value[k] = res->se[k] = NAN;
    res->rms = res->max_error = res->peak_velocity = res->duration = NAN;
    size_t p = o->nfree, n = d->n;
    fit_ctx c = {.o = o, .model = model, .d = d, .p = p};
    gsl_multifit_nlinear_workspace *w = NULL;
    gsl_vector *u0 = NULL;
    gsl_matrix *cov = NULL;
    int rc = FIT_ENOMEM;
    double fitted[FIT_MAXFREE];
    gsl_error_handler_t *old = gsl_set_error_handler_off();

    for (size_t k = 0; k < p; k++) {
        c.lo[k] = o->free[k].lo;
        c.hi[k] = o->free[k].hi;
        if (isnan(c.lo[k]) &&
            default_bounds(o, model, d, o->free[k].key, &c.lo[k], &c.hi[k], res->message,
                           sizeof res->message)) {
            res->status = FIT_S_SOLVER;
            rc = res->status;
            goto out;
        }
        c.above1[k] = !strcmp(o->free[k].key, "input.pulse_ag") && c.hi[k] > 1.0;
    }
    size_t need = 3 * p > 10 ? 3 * p : 10;
    if (n < need) {
        set_status(res, FIT_S_SHORT, "%zu valid samples, a fit of %zu settings needs %zu", n, p,
                   need);
        rc = res->status;
        goto out;
    }
    search_setup(&c, d->t, n);

    if (!(c.traj = trj_new((size_t)((c.t_max + 0.2) / FIT_DT) + 4)) ||
        !(c.u_last = gsl_vector_alloc(p)) || !(c.f_last = gsl_vector_alloc(n)) ||
        !(c.dth_last = malloc(n * sizeof *c.dth_last)) || !(u0 = gsl_vector_alloc(p)) ||
        !(cov = gsl_matrix_alloc(p, p)))
        goto out;
    for (size_t k = 0; k < p; k++)
        gsl_vector_set(u0, k, to_u(&c, k, initial_value(&c, k)));

    gsl_multifit_nlinear_parameters fp = gsl_multifit_nlinear_default_parameters();
    fp.trs = gsl_multifit_nlinear_trs_lm;
    fp.scale = gsl_multifit_nlinear_scale_more;
    fp.solver = gsl_multifit_nlinear_solver_qr;
    if (!(w = gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &fp, n, p)))
        goto out;
    gsl_multifit_nlinear_fdf fdf = {gsl_f, gsl_df, NULL, n, p, &c, 0, 0, 0};
    /* the start point must run: a failure there is the fit's (and GSL's
     * first evaluation reuses it) */
    if (eval_keep(&c, u0, c.f_last)) {
        set_status(res, FIT_S_SOLVER, "the model fails at the start point: %s", c.why);
        rc = res->status;
        goto out;
    }
    int st = gsl_multifit_nlinear_init(u0, &fdf, w);
    if (st == GSL_SUCCESS)
        st = iterate(w, o->max_iter, n, p, FIT_CHI2_STEP);
    res->iterations = (long)gsl_multifit_nlinear_niter(w);
    const gsl_vector *u = gsl_multifit_nlinear_position(w);
    for (size_t k = 0; k < p; k++)
        fitted[k] = to_p(&c, k, gsl_vector_get(u, k));
    if (st == GSL_EMAXITER)
        set_status(res, FIT_S_NOCONV, "no convergence in %d iterations", o->max_iter);
    else if (st != GSL_SUCCESS)
        set_status(res, FIT_S_SOLVER, "gsl_multifit_nlinear: %s%s%s", gsl_strerror(st),
                   c.why[0] ? ": " : "", c.why);
    else {
        res->status = FIT_S_OK;
        for (size_t k = 0; k < p; k++) {
            double tol = 1e-3 * (c.hi[k] - c.lo[k]);
            if (fitted[k] - c.lo[k] < tol || c.hi[k] - fitted[k] < tol) {
                set_status(res, FIT_S_BOUND, "'%s' %g at its bound [%g, %g]", o->free[k].key,
                           fitted[k], c.lo[k], c.hi[k]);
                break;
            }
        }
    }
    for (size_t k = 0; k < p; k++)
        res->value[k] = fitted[k];

    /* the residuals and metrics of the solution, from one more run at the
     * model's tolerance (fit.h) */
    double *f = c.f_last->data;
    c.rtol = o->base.rtol;
    c.atol = o->base.atol;
    if (res->status != FIT_S_SOLVER && residuals_u(&c, u, f, NULL) == 0) {
        double ss = 0, mx = 0;
        for (size_t i = 0; i < n; i++) {
            ss += f[i] * f[i];
            mx = fmax(mx, fabs(f[i]));
        }
        res->rms = sqrt(ss / (double)n);
        res->max_error = mx;
        res->peak_velocity = c.last.m.peak_velocity;
        res->duration = c.last.m.duration;
        const gsl_matrix *J = gsl_multifit_nlinear_jac(w);
        if (n > p && gsl_multifit_nlinear_covar(J, 0.0, cov) == GSL_SUCCESS) {
            double s2 = ss / (double)(n - p);
            for (size_t k = 0; k < p; k++)
                res->se[k] = fabs(dp_du(&c, k, fitted[k])) * sqrt(s2 * gsl_matrix_get(cov, k, k));
        }
    } else if (res->status != FIT_S_SOLVER) {
        set_status(res, FIT_S_SOLVER, "the model fails at the solution: %s", c.why);
    }
    rc = res->status;
out:
    res->simulations = c.sims;
    gsl_multifit_nlinear_free(w);
    gsl_vector_free(u0);
    gsl_matrix_free(cov);
    gsl_vector_free(c.u_last);
    gsl_vector_free(c.f_last);
    free(c.dth_last);
    trj_free(c.traj);
    gsl_set_error_handler(old);
    if (rc == FIT_ENOMEM)
        set_status(res, FIT_S_SOLVER, "out of memory");
    return rc;
}

int fit_param_start(const fit_opts *o, int model, const fit_data *d, size_t k, double *lo,
                    double *hi, double *init, char *why, size_t whylen)
{
    fit_ctx c = {.o = o, .model = model, .d = d, .p = o->nfree};
    c.lo[k] = o->free[k].lo;
    c.hi[k] = o->free[k].hi;
    if (isnan(c.lo[k]) &&
        default_bounds(o, model, d, o->free[k].key, &c.lo[k], &c.hi[k], why, whylen))
        return FIT_EARG;
    *lo = c.lo[k];
    *hi = c.hi[k];
    *init = initial_value(&c, k);
    return 0;
}

int fit_model_at(const fit_opts *o, int model, const fit_data *d, const double *values,
                 const double *t, size_t n, double *theta)
{
    return fit_model_eval(o, model, d, values, t, n, theta, NULL);
}

int fit_model_eval(const fit_opts *o, int model, const fit_data *d, const double *values,
                   const double *t, size_t n, double *theta, sim_result *res)
{
    fit_ctx c = {.o = o, .model = model, .d = d, .p = o->nfree, .res_out = res};
    for (size_t k = 0; k < c.p; k++)
        c.above1[k] = !strcmp(o->free[k].key, "input.pulse_ag") && values[k] > 1.0;
    fit_data dd = *d;
    dd.t = t;
    dd.n = n;
    c.d = &dd;
    c.rtol = o->base.rtol;
    c.atol = o->base.atol;
    c.t_max = max_time(t, n);
    if (!(c.traj = trj_new((size_t)((c.t_max + 0.2) / FIT_DT) + 4)))
        return FIT_ENOMEM;
    int rc = run_at(&c, values, t, n, theta, NULL);
    trj_free(c.traj);
    return rc;
}

int fit_jacobian(const fit_opts *o, int model, const fit_data *d, const double *values,
                 double *J)
{
    size_t p = o->nfree, n = d->n;
    fit_ctx c = {.o = o, .model = model, .d = d, .p = p};
    char why[160];
    int rc = FIT_ENOMEM;
    gsl_vector *u = NULL;
    for (size_t k = 0; k < p; k++) {
        c.lo[k] = o->free[k].lo;
        c.hi[k] = o->free[k].hi;
        if (isnan(c.lo[k]) &&
            default_bounds(o, model, d, o->free[k].key, &c.lo[k], &c.hi[k], why, sizeof why))
            return FIT_EARG;
        c.above1[k] = !strcmp(o->free[k].key, "input.pulse_ag") && c.hi[k] > 1.0;
    }
    search_setup(&c, d->t, n);
    gsl_matrix_view Jv = gsl_matrix_view_array(J, n, p);
    if (!(c.traj = trj_new((size_t)((c.t_max + 0.2) / FIT_DT) + 4)) ||
        !(c.u_last = gsl_vector_alloc(p)) || !(c.f_last = gsl_vector_alloc(n)) ||
        !(c.dth_last = malloc(n * sizeof *c.dth_last)) || !(u = gsl_vector_alloc(p)))
        goto out;
    for (size_t k = 0; k < p; k++)
        gsl_vector_set(u, k, to_u(&c, k, values[k]));
    rc = 1;
    if (gsl_df(u, &c, &Jv.matrix) != GSL_SUCCESS)
        goto out;
    for (size_t k = 0; k < p; k++) { /* d/du to d/dp at the point u stands for */
        gsl_vector_view col = gsl_matrix_column(&Jv.matrix, k);
        gsl_vector_scale(&col.vector, 1.0 / dp_du(&c, k, to_p(&c, k, gsl_vector_get(u, k))));
    }
    rc = 0;
out:
    gsl_vector_free(u);
    gsl_vector_free(c.u_last);
    gsl_vector_free(c.f_last);
    free(c.dth_last);
    trj_free(c.traj);
    return rc;
}

/* ---- one saccade's part of a larger problem (fit.h) ------------------------- */

/* c for the search's runs of o->free on d with the bounds lo[], hi[];
 * 0 or FIT_ENOMEM (c->traj, the caller's to free). */
static int block_open(fit_ctx *c, const fit_opts *o, int model, const fit_data *d,
                      const double *lo, const double *hi)
{
    *c = (fit_ctx){.o = o, .model = model, .d = d, .p = o->nfree};
    for (size_t k = 0; k < c->p; k++) {
        c->lo[k] = lo[k];
        c->hi[k] = hi[k];
        c->above1[k] = !strcmp(o->free[k].key, "input.pulse_ag") && hi[k] > 1.0;
    }
    search_setup(c, d->t, d->n);
    c->traj = trj_new((size_t)((c->t_max + 0.2) / FIT_DT) + 4);
    return c->traj ? 0 : FIT_ENOMEM;
}

int fit_search_resid(const fit_opts *o, int model, const fit_data *d, const double *lo,
                     const double *hi, const double *u, double *f, double *dth, long *sims)
{
    fit_ctx c;
    if (block_open(&c, o, model, d, lo, hi))
        return FIT_ENOMEM;
    gsl_vector_const_view uv = gsl_vector_const_view_array(u, c.p);
    int rc = residuals_u(&c, &uv.vector, f, dth);
    *sims += c.sims;
    trj_free(c.traj);
    return rc;
}

int fit_search_jac(const fit_opts *o, int model, const fit_data *d, const double *lo,
                   const double *hi, const double *u, const double *f, const double *dth,
                   double *J, size_t ldj, long *sims)
{
    fit_ctx c;
    if (block_open(&c, o, model, d, lo, hi))
        return FIT_ENOMEM;
    gsl_vector_const_view uv = gsl_vector_const_view_array(u, c.p);
    gsl_matrix_view Jv = gsl_matrix_view_array_with_tda(J, d->n, c.p, ldj);
    int rc = jac_columns(&c, &uv.vector, f, dth, &Jv.matrix) == GSL_SUCCESS ? 0 : 1;
    *sims += c.sims;
    trj_free(c.traj);
    return rc;
}

int fit_iterate(gsl_multifit_nlinear_workspace *w, int max_iter, size_t n, size_t p,
                double chi2_step)
{
    return iterate(w, max_iter, n, p, chi2_step);
}
