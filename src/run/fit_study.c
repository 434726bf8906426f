/* fit_study.c - a study's fit: section, from the recording to the tables
 * (fit_study.h). */
#include "run/fit_study.h"

#include "fit/fit_pool.h"
#include "job/jobkey.h"
#include "run/outputs.h"
#include "util/util.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* An error at a study key (the parser's form). */
static int key_error(const study *s, const study_fit_param *p, const char *what, const char *why,
                     char *err, size_t errlen)
{
    char key[160];
    snprintf(key, sizeof key, "fit.%s.%s", what, p->key);
    study_errorf(err, errlen, s->path, p->line, p->col, key, "%s", why);
    return FIT_EARG;
}

/* The fitted settings of list into o (one fit_free_parse per key, so that
 * an error names its key's line). */
static int set_free(const study *s, const study_fit_param *list, size_t n, const char *what,
                    fit_opts *o, char *err, size_t errlen)
{
    char text[4096] = "", why[512];
    size_t used = 0;
    for (size_t i = 0; i < n; i++) {
        char one[256];
        if (isnan(list[i].lo))
            snprintf(one, sizeof one, "%s", list[i].key);
        else
            snprintf(one, sizeof one, "%s=%.17g:%.17g", list[i].key, list[i].lo, list[i].hi);
        fit_opts t = *o;
        if (fit_free_parse(&t, one, why, sizeof why) != FIT_OK)
            return key_error(s, &list[i], what, why, err, errlen);
        used += (size_t)snprintf(text + used, sizeof text - used, "%s%s", i ? "," : "", one);
    }
    if (n && fit_free_parse(o, text, why, sizeof why) != FIT_OK)
        return key_error(s, &list[0], what, why, err, errlen);
    return 0;
}

static int make_jobs(fit_study_run *r);

int fit_study_prepare(const study *s, FILE *report, fit_study_run **out, char *err,
                      size_t errlen)
{
    const study_fit *sf = s->fit;
    fit_rec_opts ro;
    fit_det_opts dop;
    int rc = FIT_ENOMEM;
    *out = NULL;
    if (!sf)
        return fit_errorf(err, errlen, FIT_EARG, "%s: no fit: section", s->path);
    for (size_t i = 0; i < s->nfigures; i++)
        if (strncmp(s->figures[i].kind, "fit-", 4)) {
            study_errorf(err, errlen, s->path, s->figures[i].line, s->figures[i].col,
                         "outputs.figures.kind",
                         "'%s' draws simulation runs: a fit study draws fit-overlay, "
                         "fit-main-sequence, fit-params", s->figures[i].kind);
            return FIT_EARG;
        }
    fit_study_run *r = calloc(1, sizeof *r);
    if (!r)
        return fit_errorf(err, errlen, FIT_ENOMEM, "out of memory");
    r->s = s;
    r->models = s->models;
    fit_opts_defaults(&r->fo);
    r->fo.base = s->jobs[0].cfg;
    r->fo.base.rtol = fmin(r->fo.base.rtol, FIT_RTOL);
    r->fo.base.atol = fmin(r->fo.base.atol, FIT_ATOL);
    r->fo.base.dt = FIT_DT;
    r->fo.base.input.initial = INP_INITIAL_EQUILIBRIUM;
    if (sf->max_iter)
        r->fo.max_iter = (int)sf->max_iter;
    if ((rc = set_free(s, sf->free, sf->nfree, "free", &r->fo, err, errlen)) != 0)
        goto fail;
    r->all = r->fo;
    if (sf->nshared) {
        fit_opts sh = r->fo;
        if ((rc = set_free(s, sf->shared, sf->nshared, "shared", &sh, err, errlen)) != 0)
            goto fail;
        r->nshared = sh.nfree;
        memcpy(r->shared, sh.free, sh.nfree * sizeof sh.free[0]);
        memcpy(r->all.free + r->fo.nfree, sh.free, sh.nfree * sizeof sh.free[0]);
        r->all.nfree += sh.nfree;
    }
    fit_rec_opts_defaults(&ro);
    ro.time_col = sf->time_col;
    ro.rate = sf->rate;
    ro.time_ms = sf->time_ms;
    ro.x_col = sf->x_col;
    ro.y_col = sf->y_col;
    ro.valid_col = sf->valid_col;
    ro.valid_value = sf->valid_value;
    ro.target_col = sf->target_col;
    ro.label_col = sf->label_col;
    ro.unit_px = sf->unit_px;
    ro.width_px = sf->width_px;
    ro.width_cm = sf->width_cm;
    ro.height_px = sf->height_px;
    ro.distance_cm = sf->distance_cm;
    if ((rc = fit_rec_read(sf->path, &ro, &r->rec, err, errlen)) != FIT_OK)
        goto fail;
    if (report && r->rec->report.nissues)
        fit_rec_report_print(report, r->rec);
    fit_det_opts_defaults(&dop);
    dop.use_labels = sf->label_col != NULL;
    dop.label_value = sf->label_value;
    double *dv[] = {&dop.threshold,  &dop.min_duration,  &dop.min_amplitude, &dop.merge_gap,
                    &dop.half_width, &dop.margin_before, &dop.margin_after};
    const double sv[] = {sf->threshold,  sf->min_duration,  sf->min_amplitude, sf->merge_gap,
                         sf->half_width, sf->margin_before, sf->margin_after};
    for (size_t k = 0; k < 7; k++)
        if (!isnan(sv[k]))
            *dv[k] = sv[k];
    if ((rc = fit_detect(r->rec, &dop, &r->sac, &r->ns, err, errlen)) != FIT_OK)
        goto fail;
    size_t nm = 0;
    for (int m = 0; m < SIM_NMODELS; m++)
        nm += (r->models & SIM_MASK(m)) != 0;
    rc = FIT_ENOMEM;
    size_t total = 0;
    for (size_t q = 0; q < r->ns; q++)
        total += r->sac[q].last - r->sac[q].first + 1;
    if (!(r->rows = calloc(r->ns * nm + 1, sizeof *r->rows)) ||
        !(r->res = calloc(r->ns * nm + 1, sizeof *r->res)) ||
        !(r->tbuf = malloc((total + 1) * sizeof *r->tbuf)) ||
        !(r->xbuf = malloc((total + 1) * sizeof *r->xbuf)) ||
        !(r->data = calloc(r->ns + 1, sizeof *r->data))) {
        fit_errorf(err, errlen, FIT_ENOMEM, "out of memory");
        goto fail;
    }
    /* neighbouring windows may share samples: each its own part */
    for (size_t q = 0, at = 0; q < r->ns; q++) {
        r->data[q] = fit_window(r->rec, &r->sac[q], r->tbuf + at, r->xbuf + at);
        at += r->sac[q].last - r->sac[q].first + 1;
    }
    for (size_t q = 0; q < r->ns; q++)
        for (int m = 0; m < SIM_NMODELS; m++)
            if (r->models & SIM_MASK(m))
                r->rows[r->nrows++] = (fit_row){q, m};
    if (make_jobs(r) != 0) {
        rc = fit_errorf(err, errlen, FIT_ENOMEM, "out of memory");
        goto fail;
    }
    *out = r;
    return 0;
fail:
    fit_study_free(r);
    return rc;
}

/* ---- the fits as jobs of the runner -------------------------------------------
 * Job layout (fit_study.h): per-saccade, job i is rows[i] and its result one
 * fit_result; a subject fit, job k is model job_model[k] and its result a
 * fit_subject_result followed by ns fit_results (one per saccade). */

static size_t job_size(const fit_study_run *r)
{
    return r->nshared ? sizeof(fit_subject_result) + r->ns * sizeof(fit_result)
                      : sizeof(fit_result);
}

static int row_ok(const fit_result *x)
{
    return x->status == FIT_S_OK || x->status == FIT_S_BOUND;
}

/* A row without a fit: status solver-failed, msg why. */
static void lost_row(fit_result *res, size_t nfree, const char *msg)
{
    memset(res, 0, sizeof *res);
    res->status = FIT_S_SOLVER;
    res->nfree = nfree;
    for (size_t k = 0; k < FIT_MAXFREE; k++)
        res->value[k] = res->se[k] = NAN;
    res->rms = res->max_error = res->peak_velocity = res->duration = NAN;
    snprintf(res->message, sizeof res->message, "%s", msg);
}

static void task_run(void *data, size_t i, int fault, void *out)
{
    const fit_study_run *r = data;
    fit_opts o = r->fo;
    o.base.fault = fault; /* the test switch's kind 1: a genuine solver failure */
    if (!r->nshared) {
        fit_result *res = out;
        if (fit_one(&o, r->rows[i].model, &r->data[r->rows[i].saccade], res) < 0)
            lost_row(res, r->fo.nfree, "out of memory");
        return;
    }
    fit_subject_result *sub = out;
    fit_result *per = (fit_result *)(sub + 1);
    int rc = fit_subject(&o, r->shared, r->nshared, r->job_model[i], r->data, r->ns,
                         (size_t)r->inner, per, sub);
    if (rc == FIT_ENOMEM) {
        for (size_t q = 0; q < r->ns; q++)
            lost_row(&per[q], r->all.nfree, "out of memory");
        sub->status = FIT_S_SOLVER;
        snprintf(sub->message, sizeof sub->message, "out of memory");
    }
}

static void task_lost(void *data, size_t i, int status, const char *msg, void *out)
{
    const fit_study_run *r = data;
    char why[160];
    snprintf(why, sizeof why, "%s: %s", run_status_name(status), msg);
    if (!r->nshared) {
        lost_row(out, r->fo.nfree, why);
        return;
    }
    fit_subject_result *sub = out;
    fit_result *per = (fit_result *)(sub + 1);
    (void)i;
    memset(sub, 0, sizeof *sub);
    sub->status = FIT_S_SOLVER;
    sub->nshared = r->nshared;
    sub->rms = NAN;
    for (size_t k = 0; k < FIT_MAXFREE; k++)
        sub->value[k] = sub->se[k] = sub->lo[k] = sub->hi[k] = NAN;
    snprintf(sub->message, sizeof sub->message, "%s", why);
    for (size_t q = 0; q < r->ns; q++)
        lost_row(&per[q], r->all.nfree, why);
}

static int task_ok(void *data, size_t i, const void *res)
{
    const fit_study_run *r = data;
    (void)i;
    if (!r->nshared)
        return row_ok(res);
    const fit_result *per = (const fit_result *)((const fit_subject_result *)res + 1);
    for (size_t q = 0; q < r->ns; q++)
        if (!row_ok(&per[q]))
            return 0;
    return 1;
}

/* Job j's result (size bytes at res) into r->res and r->sub. */
static void install(fit_study_run *r, size_t j, const void *res)
{
    if (!r->nshared) {
        memcpy(&r->res[j], res, sizeof r->res[j]);
        return;
    }
    int m = r->job_model[j];
    const fit_subject_result *sub = res;
    const fit_result *per = (const fit_result *)(sub + 1);
    r->sub[m] = *sub;
    for (size_t i = 0; i < r->nrows; i++)
        if (r->rows[i].model == m)
            r->res[i] = per[r->rows[i].saccade];
}

/* Is row i's job one of the done ones (done NULL: all)? */
static int row_done(const fit_study_run *r, const unsigned char *done, size_t i)
{
    if (!done)
        return 1;
    if (!r->nshared)
        return done[i];
    for (size_t j = 0; j < r->njobs; j++)
        if (r->job_model[j] == r->rows[i].model)
            return done[j];
    return 0;
}

static int write_tables(const fit_study_run *r, const char *dir, int whole,
                        const unsigned char *done, char *err, size_t errlen);

static int task_write(void *data, const run_results *rr, const char *setdir, char *err,
                      size_t errlen)
{
    fit_study_run *r = data;
    unsigned char *done = malloc(r->njobs + 1);
    if (!done) {
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    size_t size = job_size(r);
    for (size_t j = 0; j < r->njobs; j++) {
        done[j] = (unsigned char)(rr->jobs[j].done != 0);
        if (done[j])
            install(r, j, rr->task_res + j * size);
    }
    r->workers = rr->workers;
    r->wall_seconds = rr->wall_seconds;
    r->nreused = rr->nreused;
    snprintf(r->started, sizeof r->started, "%s", rr->started);
    int whole = !rr->shard || rr->shard->count == 0;
    int rc = write_tables(r, setdir, whole, done, err, errlen);
    free(done);
    return rc;
}

/* Continue key h over the fit options of model m: the base settings
 * (key_job: engine id, parameters, input, time, solver), the derive
 * switches, the free settings with their bounds, the iteration limit.
 * key_job leaves the switches out (for one run the derived values decide
 * it), but a fit moves tied settings such as params.ktl during its search,
 * and with derive_tendon on kte and ltc follow them, off they stay: the
 * same start values, different fits. */
static uint64_t key_opts(uint64_t h, const fit_opts *o, int m)
{
    sim_config b = o->base;
    b.models = SIM_MASK(m);
    uint64_t k = key_job(&b);
    h = key_hash(h, &k, sizeof k);
    int32_t sw[2] = {b.prm[m].derive_tendon, b.prm[m].derive_passive};
    h = key_hash(h, sw, sizeof sw);
    uint64_t n = o->nfree, it = (uint64_t)(int64_t)o->max_iter;
    h = key_hash(h, &n, sizeof n);
    for (size_t i = 0; i < o->nfree; i++) {
        h = key_hash(h, o->free[i].key, strlen(o->free[i].key) + 1);
        h = key_hash(h, &o->free[i].lo, sizeof(double));
        h = key_hash(h, &o->free[i].hi, sizeof(double));
    }
    return key_hash(h, &it, sizeof it);
}

/* ... and over one window's data. */
static uint64_t key_data(uint64_t h, const fit_data *d)
{
    uint64_t n = d->n;
    double v[3] = {d->start, d->amplitude, d->onset};
    h = key_hash(h, &n, sizeof n);
    h = key_hash(h, d->t, d->n * sizeof *d->t);
    h = key_hash(h, d->x, d->n * sizeof *d->x);
    return key_hash(h, v, sizeof v);
}

/* The jobs: their models, keys and ids.  0 or FIT_ENOMEM. */
static int make_jobs(fit_study_run *r)
{
    if (r->nshared)
        for (int m = 0; m < SIM_NMODELS; m++)
            if (r->models & SIM_MASK(m))
                r->job_model[r->njobs++] = m;
    if (!r->nshared)
        r->njobs = r->nrows;
    if (!(r->keys = calloc(r->njobs + 1, sizeof *r->keys)) ||
        !(r->idbuf = calloc(r->njobs + 1, sizeof *r->idbuf)) ||
        !(r->ids = calloc(r->njobs + 1, sizeof *r->ids)))
        return FIT_ENOMEM;
    for (size_t j = 0; j < r->njobs; j++) {
        uint64_t h;
        if (!r->nshared) {
            static const char tag[] = "saccade-fit-key/1";
            const fit_row *w = &r->rows[j];
            h = key_opts(key_hash(KEY_SEED, tag, sizeof tag), &r->fo, w->model);
            h = key_data(h, &r->data[w->saccade]);
            snprintf(r->idbuf[j], sizeof r->idbuf[j], "%03zu-%s", w->saccade + 1,
                     sim_model_names[w->model]);
        } else {
            static const char tag[] = "saccade-fit-subject-key/1";
            int m = r->job_model[j];
            fit_opts sh = r->fo;
            sh.nfree = r->nshared;
            memcpy(sh.free, r->shared, r->nshared * sizeof sh.free[0]);
            h = key_opts(key_hash(KEY_SEED, tag, sizeof tag), &r->fo, m);
            h = key_opts(h, &sh, m);
            for (size_t q = 0; q < r->ns; q++)
                h = key_data(h, &r->data[q]);
            snprintf(r->idbuf[j], sizeof r->idbuf[j], "subject-%s", sim_model_names[m]);
        }
        r->keys[j] = h;
        r->ids[j] = r->idbuf[j];
    }
    return 0;
}

const run_tasks *fit_study_tasks(fit_study_run *r, int jobs)
{
    /* Every subject job evaluates its saccades over all the workers: the
     * models' fits take unequal times (one about three times the other on
     * the shipped recording), and an even split would leave the longer one
     * on half the workers once the shorter ends; the processes exceed the
     * workers only while both run. */
    r->inner = jobs < 1 ? 1 : jobs;
    r->tasks = (run_tasks){.njobs = r->njobs,
                           .size = job_size(r),
                           .keys = r->keys,
                           .ids = r->ids,
                           .record = !r->nshared,
                           .data = r,
                           .run = task_run,
                           .lost = task_lost,
                           .ok = task_ok,
                           .write = task_write};
    return &r->tasks;
}

/* fit_pool's task: job i into out. */
static void pool_task(size_t i, void *out, void *data)
{
    task_run(data, i, 0, out);
}

int fit_study_fit(fit_study_run *r, int nworkers)
{
    double t0 = ut_now_mono();
    fit_study_tasks(r, nworkers);
    size_t size = job_size(r);
    r->workers = nworkers;
    unsigned char *done = malloc(r->njobs + 1), *buf = calloc(r->njobs + 1, size);
    int rc = FIT_ENOMEM;
    /* a subject fit's parallelism is inside its job (one per model) */
    if (!done || !buf || fit_pool_run(r->njobs, size, pool_task, r,
                                      r->nshared ? 1 : (size_t)nworkers, buf, done) != 0)
        goto out;
    rc = 0;
    for (size_t j = 0; j < r->njobs; j++) {
        if (!done[j])
            task_lost(r, j, RUN_STATUS_CRASHED, "the worker process died", buf + j * size);
        install(r, j, buf + j * size);
        if (!task_ok(r, j, buf + j * size))
            rc = 1;
    }
    r->wall_seconds = ut_now_mono() - t0;
out:
    free(done);
    free(buf);
    return rc;
}

/* ---- tables ------------------------------------------------------------------- */

/* ",%.9g", or "," for NaN. */
static void put(FILE *f, double v)
{
    if (isfinite(v))
        fprintf(f, ",%.9g", v);
    else
        fputc(',', f);
}

void fit_csv_write(FILE *f, const fit_recording *rec, const fit_saccade *sac,
                   const fit_opts *cols, const fit_row *rows, size_t n, const fit_result *res)
{
    fputs("saccade,model,status,start_row,end_row,onset,direction,amplitude,rms,max_error,"
          "peak_velocity_data,peak_velocity_fit,duration_data,duration_fit,iterations,"
          "simulations", f);
    for (size_t k = 0; k < cols->nfree; k++)
        fprintf(f, ",%s,%s_se", cols->free[k].key, cols->free[k].key);
    fputc('\n', f);
    for (size_t i = 0; i < n; i++) {
        const fit_saccade *q = &sac[rows[i].saccade];
        const fit_result *r = &res[i];
        fprintf(f, "%zu,%s,%s,%ld,%ld", rows[i].saccade + 1, sim_model_names[rows[i].model],
                fit_status_names[r->status], rec->row[q->first], rec->row[q->last]);
        put(f, rec->t[q->onset]);
        fprintf(f, ",%d", q->direction);
        put(f, q->amplitude);
        put(f, r->rms);
        put(f, r->max_error);
        put(f, q->peak_velocity);
        put(f, r->peak_velocity);
        put(f, q->duration);
        put(f, r->duration);
        fprintf(f, ",%ld,%ld", r->iterations, r->simulations);
        for (size_t k = 0; k < cols->nfree; k++) {
            put(f, r->value[k]);
            put(f, r->se[k]);
        }
        fputc('\n', f);
    }
}

/* The row of saccade q and model m, or NULL. */
static const fit_result *row_of(const fit_study_run *r, size_t q, int m)
{
    for (size_t i = 0; i < r->nrows; i++)
        if (r->rows[i].saccade == q && r->rows[i].model == m)
            return &r->res[i];
    return NULL;
}

void fit_study_compare(const fit_study_run *r, int m, size_t *nfit, size_t *nsamp,
                       double *rms_mean, double *aic, size_t *better_rms, size_t *better_aic)
{
    double rs = 0, as = 0;
    *nfit = *nsamp = *better_rms = *better_aic = 0;
    for (size_t q = 0; q < r->ns; q++) {
        double best_r = INFINITY, best_a = INFINITY, my_r = NAN, my_a = NAN;
        int all = 1;
        double n = (double)r->data[q].n, k = (double)r->fo.nfree;
        for (int j = 0; j < SIM_NMODELS; j++) {
            if (!(r->models & SIM_MASK(j)))
                continue;
            const fit_result *x = row_of(r, q, j);
            if (!x || !isfinite(x->rms) || !(x->rms > 0)) {
                all = 0;
                break;
            }
            double a = n * log(x->rms * x->rms) + 2 * k; /* n ln(SSR / n) + 2 k */
            best_r = fmin(best_r, x->rms);
            best_a = fmin(best_a, a);
            if (j == m)
                my_r = x->rms, my_a = a;
        }
        if (!all || isnan(my_r))
            continue;
        (*nfit)++;
        *nsamp += r->data[q].n;
        rs += my_r;
        as += my_a;
        *better_rms += my_r == best_r;
        *better_aic += my_a == best_a;
    }
    *rms_mean = *nfit ? rs / (double)*nfit : (double)NAN;
    *aic = *nfit ? as + 2.0 * (double)r->nshared : (double)NAN;
}

/* What write_tables() writes from. */
typedef struct tables {
    const fit_study_run *r;
    int whole;          /* the whole set, else a shard's slice */
    const fit_row *rows; /* the rows with results, and those results */
    const fit_result *res;
    size_t n;
} tables;

static int fill_fits(FILE *f, void *ctx)
{
    const tables *t = ctx;
    fit_csv_write(f, t->r->rec, t->r->sac, &t->r->all, t->rows, t->n, t->res);
    return ferror(f) ? -1 : 0;
}

static int fill_shared(FILE *f, void *ctx)
{
    const fit_study_run *r = ((const tables *)ctx)->r;
    fputs("model,key,value,se,lo,hi,status,saccades,samples,unknowns,rms,iterations,"
          "simulations\n", f);
    for (int m = 0; m < SIM_NMODELS; m++) {
        const fit_subject_result *u = &r->sub[m];
        if (!(r->models & SIM_MASK(m)))
            continue;
        for (size_t k = 0; k < r->nshared; k++) {
            fprintf(f, "%s,%s", sim_model_names[m], r->shared[k].key);
            put(f, u->value[k]);
            put(f, u->se[k]);
            put(f, u->lo[k]);
            put(f, u->hi[k]);
            fprintf(f, ",%s,%zu,%zu,%zu", fit_status_names[u->status], u->nsaccades,
                    u->nsamples, u->nparams);
            put(f, u->rms);
            fprintf(f, ",%ld,%ld\n", u->iterations, u->simulations);
        }
    }
    return ferror(f) ? -1 : 0;
}

static int fill_models(FILE *f, void *ctx)
{
    const fit_study_run *r = ((const tables *)ctx)->r;
    fputs("model,fits,samples,rms_mean,aic,better_rms,better_aic\n", f);
    for (int m = 0; m < SIM_NMODELS; m++) {
        if (!(r->models & SIM_MASK(m)))
            continue;
        size_t nf, ns, br, ba;
        double rm, aic;
        fit_study_compare(r, m, &nf, &ns, &rm, &aic, &br, &ba);
        fprintf(f, "%s,%zu,%zu", sim_model_names[m], nf, ns);
        put(f, rm);
        put(f, aic);
        fprintf(f, ",%zu,%zu\n", br, ba);
    }
    return ferror(f) ? -1 : 0;
}

static void json_str(FILE *f, const char *s)
{
    fputc('"', f);
    for (const unsigned char *p = (const unsigned char *)(s ? s : ""); *p; p++) {
        if (*p == '"' || *p == '\\')
            fprintf(f, "\\%c", *p);
        else if (*p == '\n')
            fputs("\\n", f);
        else if (*p == '\t')
            fputs("\\t", f);
        else if (*p < 0x20)
            fprintf(f, "\\u%04x", *p);
        else
            fputc(*p, f);
    }
    fputc('"', f);
}

static int fill_json(FILE *f, void *ctx)
{
    const tables *t = ctx;
    const fit_study_run *r = t->r;
    const study *s = r->s;
    size_t ok = 0;
    for (size_t i = 0; i < t->n; i++)
        ok += row_ok(&t->res[i]);
    fputs("{\n  \"name\": ", f);
    json_str(f, s->name);
    fputs(",\n  \"title\": ", f);
    json_str(f, s->title);
    if (s->description) {
        fputs(",\n  \"description\": ", f);
        json_str(f, s->description);
    }
    if (s->notes) {
        fputs(",\n  \"notes\": ", f);
        json_str(f, s->notes);
    }
    fputs(",\n  \"kind\": \"fit\",\n  \"source\": ", f);
    json_str(f, s->path);
    run_json_provenance(f, key_engine_id(), r->started);
    fputs(",\n  \"recording\": ", f);
    json_str(f, s->fit->path);
    /* njobs, ok, failed: fits.csv's rows (the report's counts); fit_jobs:
     * the runner's jobs (a subject fit: one per model) */
    fprintf(f, ",\n  \"saccades\": %zu,\n  \"njobs\": %zu,\n  \"ok\": %zu,\n  \"failed\": %zu,\n"
               "  \"shared\": %zu,\n  \"fit_jobs\": %zu,\n  \"reused\": %zu,\n"
               "  \"workers\": %d,\n  \"wall_seconds\": %.6f\n}\n",
            r->ns, t->n, ok, t->n - ok, r->nshared, r->njobs, r->nreused, r->workers,
            r->wall_seconds);
    return ferror(f) ? -1 : 0;
}

/* The tables of the rows whose job is done (done NULL: all) into dir;
 * whole: the set (models.csv, shared.csv too), else a shard's slice. */
static int write_tables(const fit_study_run *r, const char *dir, int whole,
                        const unsigned char *done, char *err, size_t errlen)
{
    tables t = {r, whole, NULL, NULL, 0};
    fit_row *rows = malloc((r->nrows + 1) * sizeof *rows);
    fit_result *res = malloc((r->nrows + 1) * sizeof *res);
    int rc = 0;
    if (!rows || !res) {
        rc = fit_errorf(err, errlen, FIT_ENOMEM, "out of memory");
        goto out;
    }
    for (size_t i = 0; i < r->nrows; i++)
        if (row_done(r, done, i)) {
            rows[t.n] = r->rows[i];
            res[t.n++] = r->res[i];
        }
    t.rows = rows;
    t.res = res;
    struct {
        const char *name;
        int (*fill)(FILE *, void *);
        int want;
    } files[] = {{"models.csv", fill_models, whole},
                 {"shared.csv", fill_shared, whole && r->nshared > 0},
                 {"study.json", fill_json, 1},
                 {"fits.csv", fill_fits, 1}}; /* fits.csv last: its presence says "done" */
    char path[4200];
    for (size_t i = 0; i < sizeof files / sizeof files[0] && !rc; i++) {
        if (!files[i].want)
            continue;
        snprintf(path, sizeof path, "%s/%s", dir, files[i].name);
        if (ut_write_file(path, files[i].fill, &t) != 0)
            rc = fit_errorf(err, errlen, FIT_EIO, "%s: cannot write: %s", path, strerror(errno));
    }
out:
    free(rows);
    free(res);
    return rc;
}

void fit_study_free(fit_study_run *r)
{
    if (!r)
        return;
    fit_rec_free(r->rec);
    free(r->sac);
    free(r->rows);
    free(r->res);
    free(r->tbuf);
    free(r->xbuf);
    free(r->data);
    free(r->keys);
    free(r->idbuf);
    free(r->ids);
    free(r);
}
