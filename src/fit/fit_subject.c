/* fit_subject.c - shared settings over the saccades of a recording
 * (fit_subject.h): one GSL problem, block-sparse Jacobian, saccades
 * evaluated in parallel. */
#include "fit/fit_subject.h"

#include "fit/fit_pool.h"
#include "fit/recording.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_matrix.h>
#include <gsl/gsl_multifit_nlinear.h>
#include <gsl/gsl_vector.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* MODE_F: the search's residuals and rates; MODE_J: the search's Jacobian
 * block; MODE_R: the reported model's residuals and metrics (fit.h,
 * "Tolerances"). */
enum { MODE_F, MODE_J, MODE_R };
#define HEAD 4 /* per task: simulations, ok, peak velocity, duration */

typedef struct sub_ctx {
    fit_opts oc;          /* o->free then the shared settings */
    int model;
    const fit_data *d;
    size_t *idx, ns;      /* the fitted saccades (indices into d) */
    size_t kl, kg, P, N;
    size_t *row0;         /* first row of each fitted saccade */
    double *lo, *hi;      /* P bounds, in u order: shared, then saccade by saccade */
    size_t maxn, slot;    /* doubles per task: HEAD, f, dtheta, J block */
    size_t nworkers;
    int mode;
    const double *u;      /* the point to evaluate (read by the forked workers) */
    double *f_last, *dth_last, *u_last; /* the last successful MODE_F */
    int have_last;
    long *sims;           /* per fitted saccade */
    double *buf;          /* ns * slot doubles */
    unsigned char *done;
    int failed;           /* a worker died */
} sub_ctx;

/* Column j of u for saccade i's setting k of c->oc (its own, then the
 * shared). */
static size_t col_of(const sub_ctx *c, size_t i, size_t k)
{
    return k < c->kl ? c->kg + i * c->kl + k : k - c->kl;
}

/* Saccade i's variables at u, their bounds and values, in c->oc's order. */
static void local_at(const sub_ctx *c, size_t i, const double *u, double *ul, double *lo,
                     double *hi, double *v)
{
    for (size_t k = 0; k < c->kl + c->kg; k++) {
        size_t j = col_of(c, i, k);
        ul[k] = u[j];
        lo[k] = c->lo[j];
        hi[k] = c->hi[j];
        v[k] = fit_u_to_p(lo[k], hi[k], u[j]);
    }
}

/* One task: saccade i's residuals and rates (MODE_F), its Jacobian block
 * (MODE_J: n rows of kl + kg columns after the rates), or its reported
 * residuals and metrics (MODE_R). */
static void task(size_t i, void *out, void *data)
{
    const sub_ctx *c = data;
    const fit_data *d = &c->d[c->idx[i]];
    size_t n = d->n;
    double *o = out, *f = o + HEAD, *dth = f + c->maxn, *J = dth + c->maxn;
    double ul[FIT_MAXFREE], lo[FIT_MAXFREE], hi[FIT_MAXFREE], v[FIT_MAXFREE];
    long sims = 0;
    int rc = 0;
    local_at(c, i, c->u, ul, lo, hi, v);
    if (c->mode == MODE_R) {
        sim_result res;
        sims++;
        rc = fit_model_eval(&c->oc, c->model, d, v, d->t, n, f, &res);
        for (size_t r = 0; r < n && !rc; r++)
            f[r] -= d->x[r];
        o[2] = rc ? (double)NAN : res.m.peak_velocity;
        o[3] = rc ? (double)NAN : res.m.duration;
    } else if (c->mode == MODE_J && c->have_last &&
               !memcmp(c->u, c->u_last, c->P * sizeof *c->u)) {
        /* GSL asks for the Jacobian where it has just evaluated f */
        memcpy(f, c->f_last + c->row0[i], n * sizeof *f);
        memcpy(dth, c->dth_last + c->row0[i], n * sizeof *dth);
    } else {
        rc = fit_search_resid(&c->oc, c->model, d, lo, hi, ul, f, dth, &sims);
    }
    if (c->mode == MODE_J && !rc)
        rc = fit_search_jac(&c->oc, c->model, d, lo, hi, ul, f, dth, J, c->kl + c->kg, &sims);
    if (rc == FIT_ENOMEM)
        abort(); /* a worker's allocation policy (pool.h) */
    o[0] = (double)sims;
    o[1] = rc == 0;
}

/* Run every saccade's task at u; 0, or 1 when a saccade failed. */
static int eval_all(sub_ctx *c, const double *u, int mode)
{
    c->u = u;
    c->mode = mode;
    if (fit_pool_run(c->ns, c->slot * sizeof(double), task, c, c->nworkers, c->buf, c->done))
        return 1;
    int bad = 0;
    for (size_t i = 0; i < c->ns; i++) {
        double *o = c->buf + i * c->slot;
        if (!c->done[i]) {
            c->failed = 1;
            bad = 1;
            continue;
        }
        c->sims[i] += (long)o[0];
        bad |= o[1] == 0;
    }
    return bad;
}

static int gsl_f(const gsl_vector *u, void *data, gsl_vector *f)
{
    sub_ctx *c = data;
    if (eval_all(c, u->data, MODE_F)) {
        gsl_vector_set_all(f, FIT_FAIL_RESID); /* rejected: the region shrinks */
        c->have_last = 0;
        return GSL_SUCCESS;
    }
    for (size_t i = 0; i < c->ns; i++) {
        size_t n = c->d[c->idx[i]].n;
        const double *fi = c->buf + i * c->slot + HEAD;
        memcpy(f->data + c->row0[i], fi, n * sizeof(double));
        memcpy(c->dth_last + c->row0[i], fi + c->maxn, n * sizeof(double));
    }
    memcpy(c->u_last, u->data, c->P * sizeof(double));
    memcpy(c->f_last, f->data, c->N * sizeof(double));
    c->have_last = 1;
    return GSL_SUCCESS;
}

static int gsl_df(const gsl_vector *u, void *data, gsl_matrix *J)
{
    sub_ctx *c = data;
    if (eval_all(c, u->data, MODE_J))
        return GSL_EFAILED;
    gsl_matrix_set_zero(J);
    size_t nc = c->kg + c->kl;
    for (size_t i = 0; i < c->ns; i++) {
        size_t n = c->d[c->idx[i]].n;
        const double *Ji = c->buf + i * c->slot + HEAD + 2 * c->maxn;
        for (size_t r = 0; r < n; r++)
            for (size_t k = 0; k < nc; k++)
                gsl_matrix_set(J, c->row0[i] + r, col_of(c, i, k), Ji[r * nc + k]);
    }
    return GSL_SUCCESS;
}

static int at_bound(double p, double lo, double hi)
{
    double tol = 1e-3 * (hi - lo);
    return p - lo < tol || hi - p < tol;
}

int fit_subject(const fit_opts *o, const fit_free *shared, size_t nshared, int model,
                const fit_data *d, size_t S, size_t nworkers, fit_result *per,
                fit_subject_result *out)
{
    sub_ctx c;
    memset(&c, 0, sizeof c);
    memset(out, 0, sizeof *out);
    out->nshared = nshared;
    for (size_t k = 0; k < FIT_MAXFREE; k++)
        out->value[k] = out->se[k] = out->lo[k] = out->hi[k] = NAN;
    out->rms = NAN;
    size_t kl = o->nfree, kg = nshared, nf = kl + kg;
    for (size_t s = 0; s < S; s++) {
        memset(&per[s], 0, sizeof per[s]);
        per[s].nfree = nf;
        for (size_t k = 0; k < FIT_MAXFREE; k++)
            per[s].value[k] = per[s].se[k] = NAN;
        per[s].rms = per[s].max_error = per[s].peak_velocity = per[s].duration = NAN;
    }
    if (nf > FIT_MAXFREE || !kg) {
        out->status = FIT_S_SOLVER;
        snprintf(out->message, sizeof out->message, "%s", kg ? "more than 16 fitted settings"
                                                              : "no shared setting");
        return FIT_EARG;
    }
    c.oc = *o;
    for (size_t k = 0; k < kg; k++)
        c.oc.free[kl + k] = shared[k];
    c.oc.nfree = nf;
    c.model = model;
    c.d = d;
    c.kl = kl;
    c.kg = kg;
    c.nworkers = nworkers;
    int rc = FIT_ENOMEM;
    gsl_multifit_nlinear_workspace *w = NULL;
    gsl_vector *u0 = NULL;
    gsl_matrix *cov = NULL;
    gsl_error_handler_t *old = gsl_set_error_handler_off();
    if (!(c.idx = malloc((S + 1) * sizeof *c.idx)) || !(c.row0 = malloc((S + 1) * sizeof *c.row0)))
        goto out;
    size_t need = 3 * kl > 10 ? 3 * kl : 10;
    for (size_t s = 0; s < S; s++) {
        if (d[s].n < need) {
            per[s].status = FIT_S_SHORT;
            snprintf(per[s].message, sizeof per[s].message,
                     "%zu valid samples, a fit of %zu settings needs %zu", d[s].n, kl, need);
            continue;
        }
        c.row0[c.ns] = c.N;
        c.N += d[s].n;
        c.maxn = d[s].n > c.maxn ? d[s].n : c.maxn;
        c.idx[c.ns++] = s;
    }
    if (!c.ns) {
        out->status = FIT_S_SHORT;
        snprintf(out->message, sizeof out->message, "no saccade long enough to fit");
        rc = out->status;
        goto out;
    }
    c.P = kg + c.ns * kl;
    c.slot = HEAD + (2 + kg + kl) * c.maxn;
    if (!(c.lo = malloc(c.P * sizeof *c.lo)) || !(c.hi = malloc(c.P * sizeof *c.hi)) ||
        !(c.u_last = malloc(c.P * sizeof *c.u_last)) ||
        !(c.f_last = malloc(c.N * sizeof *c.f_last)) ||
        !(c.dth_last = malloc(c.N * sizeof *c.dth_last)) ||
        !(c.sims = calloc(c.ns, sizeof *c.sims)) ||
        !(c.buf = malloc(c.ns * c.slot * sizeof *c.buf)) || !(c.done = malloc(c.ns)) ||
        !(u0 = gsl_vector_alloc(c.P)) || !(cov = gsl_matrix_alloc(c.P, c.P)))
        goto out;
    /* bounds and start: shared from the first saccade (params.*: the same
     * for all), each saccade's own from its data */
    for (size_t j = 0; j < c.P; j++) {
        size_t i = j < kg ? 0 : (j - kg) / kl, k = j < kg ? kl + j : (j - kg) % kl;
        double init;
        if (fit_param_start(&c.oc, model, &d[c.idx[i]], k, &c.lo[j], &c.hi[j], &init,
                            out->message, sizeof out->message)) {
            out->status = FIT_S_SOLVER;
            rc = FIT_EARG;
            goto out;
        }
        gsl_vector_set(u0, j, fit_p_to_u(c.lo[j], c.hi[j], init));
    }
    for (size_t k = 0; k < kg; k++) {
        out->lo[k] = c.lo[k];
        out->hi[k] = c.hi[k];
    }
    gsl_multifit_nlinear_parameters fp = gsl_multifit_nlinear_default_parameters();
    fp.trs = gsl_multifit_nlinear_trs_lm;
    fp.scale = gsl_multifit_nlinear_scale_more;
    fp.solver = gsl_multifit_nlinear_solver_qr;
    if (!(w = gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &fp, c.N, c.P)))
        goto out;
    gsl_multifit_nlinear_fdf fdf = {gsl_f, gsl_df, NULL, c.N, c.P, &c, 0, 0, 0};
    int st = gsl_multifit_nlinear_init(u0, &fdf, w);
    if (st == GSL_SUCCESS && !c.have_last) {
        out->status = FIT_S_SOLVER;
        snprintf(out->message, sizeof out->message, "the model fails at the start point");
        rc = out->status;
        goto done;
    }
    if (st == GSL_SUCCESS)
        st = fit_iterate(w, o->max_iter, c.N, c.P, FIT_SUBJECT_CHI2_STEP);
    out->iterations = (long)gsl_multifit_nlinear_niter(w);
    if (st == GSL_EMAXITER) {
        out->status = FIT_S_NOCONV;
        snprintf(out->message, sizeof out->message, "no convergence in %d iterations", o->max_iter);
    } else if (st != GSL_SUCCESS) {
        out->status = FIT_S_SOLVER;
        snprintf(out->message, sizeof out->message, "gsl_multifit_nlinear: %s%s", gsl_strerror(st),
                 c.failed ? " (a worker process died)" : "");
    } else {
        out->status = FIT_S_OK;
    }
    const gsl_vector *u = gsl_multifit_nlinear_position(w);
    for (size_t k = 0; k < kg; k++) {
        out->value[k] = fit_u_to_p(c.lo[k], c.hi[k], u->data[k]);
        if (out->status == FIT_S_OK && at_bound(out->value[k], c.lo[k], c.hi[k])) {
            out->status = FIT_S_BOUND;
            snprintf(out->message, sizeof out->message, "'%s' %g at its bound [%g, %g]",
                     shared[k].key, out->value[k], c.lo[k], c.hi[k]);
        }
    }
    /* the solution once more: residuals and each saccade's metrics */
    if (out->status != FIT_S_SOLVER && eval_all(&c, u->data, MODE_R) == 0) {
        const gsl_matrix *J = gsl_multifit_nlinear_jac(w);
        double ssr = 0;
        for (size_t i = 0; i < c.ns; i++) {
            const double *f = c.buf + i * c.slot + HEAD;
            for (size_t r = 0; r < d[c.idx[i]].n; r++)
                ssr += f[r] * f[r];
        }
        int have_cov = c.N > c.P && gsl_multifit_nlinear_covar(J, 0.0, cov) == GSL_SUCCESS;
        double s2 = ssr / (double)(c.N - c.P);
        for (size_t k = 0; k < kg && have_cov; k++)
            out->se[k] = fabs(fit_dp_du(c.lo[k], c.hi[k], out->value[k])) *
                         sqrt(s2 * gsl_matrix_get(cov, k, k));
        out->rms = sqrt(ssr / (double)c.N);
        for (size_t i = 0; i < c.ns; i++) {
            size_t s = c.idx[i], n = d[s].n;
            const double *o4 = c.buf + i * c.slot, *f = o4 + HEAD;
            fit_result *r = &per[s];
            double ss = 0, mx = 0;
            for (size_t q = 0; q < n; q++) {
                ss += f[q] * f[q];
                mx = fmax(mx, fabs(f[q]));
            }
            r->rms = sqrt(ss / (double)n);
            r->max_error = mx;
            r->peak_velocity = o4[2];
            r->duration = o4[3];
            r->status = out->status;
            snprintf(r->message, sizeof r->message, "%s", out->message);
            double ul[FIT_MAXFREE], lo[FIT_MAXFREE], hi[FIT_MAXFREE];
            local_at(&c, i, u->data, ul, lo, hi, r->value);
            for (size_t k = 0; k < nf; k++) {
                size_t j = col_of(&c, i, k);
                if (have_cov)
                    r->se[k] = fabs(fit_dp_du(c.lo[j], c.hi[j], r->value[k])) *
                               sqrt(s2 * gsl_matrix_get(cov, j, j));
                if (k < kl && r->status == FIT_S_OK && at_bound(r->value[k], c.lo[j], c.hi[j])) {
                    r->status = FIT_S_BOUND;
                    snprintf(r->message, sizeof r->message, "'%s' %g at its bound [%g, %g]",
                             o->free[k].key, r->value[k], c.lo[j], c.hi[j]);
                }
            }
        }
    } else if (out->status != FIT_S_SOLVER) {
        out->status = FIT_S_SOLVER;
        snprintf(out->message, sizeof out->message, "the model fails at the solution");
    }
done:
    out->nsaccades = c.ns;
    out->nsamples = c.N;
    out->nparams = c.P;
    for (size_t i = 0; i < c.ns; i++) {
        fit_result *r = &per[c.idx[i]];
        r->iterations = out->iterations;
        r->simulations = c.sims[i];
        out->simulations += c.sims[i];
        if (out->status == FIT_S_SOLVER || out->status == FIT_S_NOCONV) {
            r->status = out->status;
            snprintf(r->message, sizeof r->message, "%s", out->message);
        }
    }
    rc = out->status;
out:
    if (rc == FIT_ENOMEM) {
        out->status = FIT_S_SOLVER;
        snprintf(out->message, sizeof out->message, "out of memory");
    }
    gsl_multifit_nlinear_free(w);
    gsl_vector_free(u0);
    gsl_matrix_free(cov);
    free(c.idx);
    free(c.row0);
    free(c.lo);
    free(c.hi);
    free(c.u_last);
    free(c.f_last);
    free(c.dth_last);
    free(c.sims);
    free(c.buf);
    free(c.done);
    gsl_set_error_handler(old);
    return rc;
}
