/* fit_study.c - a study's fit: section, from the recording to the tables
 * (fit_study.h). */
#include "run/fit_study.h"

#include "fit/fit_pool.h"
#include "job/jobkey.h"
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
    *out = r;
    return 0;
fail:
    fit_study_free(r);
    return rc;
}

static void fit_task(size_t i, void *out, void *data)
{
    const fit_study_run *r = data;
    fit_result *res = out;
    if (fit_one(&r->fo, r->rows[i].model, &r->data[r->rows[i].saccade], res) < 0)
        res->status = FIT_S_SOLVER;
}

/* A row whose worker died. */
static void lost_row(fit_result *res, size_t nfree)
{
    memset(res, 0, sizeof *res);
    res->status = FIT_S_SOLVER;
    res->nfree = nfree;
    for (size_t k = 0; k < FIT_MAXFREE; k++)
        res->value[k] = res->se[k] = NAN;
    res->rms = res->max_error = res->peak_velocity = res->duration = NAN;
    snprintf(res->message, sizeof res->message, "the worker process died");
}

int fit_study_fit(fit_study_run *r, int nworkers)
{
    double t0 = ut_now_mono();
    r->workers = nworkers;
    if (!r->nshared) {
        unsigned char *done = malloc(r->nrows + 1);
        if (!done)
            return FIT_ENOMEM;
        if (fit_pool_run(r->nrows, sizeof *r->res, fit_task, r, (size_t)nworkers, r->res,
                         done) != 0) {
            free(done);
            return FIT_ENOMEM;
        }
        for (size_t i = 0; i < r->nrows; i++)
            if (!done[i])
                lost_row(&r->res[i], r->fo.nfree);
        free(done);
    } else {
        fit_result *per = calloc(r->ns + 1, sizeof *per);
        if (!per)
            return FIT_ENOMEM;
        for (int m = 0; m < SIM_NMODELS; m++) {
            if (!(r->models & SIM_MASK(m)))
                continue;
            if (fit_subject(&r->fo, r->shared, r->nshared, m, r->data, r->ns, (size_t)nworkers,
                            per, &r->sub[m]) == FIT_ENOMEM) {
                free(per);
                return FIT_ENOMEM;
            }
            for (size_t i = 0; i < r->nrows; i++)
                if (r->rows[i].model == m)
                    r->res[i] = per[r->rows[i].saccade];
        }
        free(per);
    }
    r->wall_seconds = ut_now_mono() - t0;
    for (size_t i = 0; i < r->nrows; i++)
        if (r->res[i].status != FIT_S_OK && r->res[i].status != FIT_S_BOUND)
            return 1;
    return 0;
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

static int fill_fits(FILE *f, void *ctx)
{
    const fit_study_run *r = ctx;
    fit_csv_write(f, r->rec, r->sac, &r->all, r->rows, r->nrows, r->res);
    return ferror(f) ? -1 : 0;
}

static int fill_shared(FILE *f, void *ctx)
{
    const fit_study_run *r = ctx;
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
    const fit_study_run *r = ctx;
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
    const fit_study_run *r = ctx;
    const study *s = r->s;
    size_t ok = 0;
    for (size_t i = 0; i < r->nrows; i++)
        ok += r->res[i].status == FIT_S_OK || r->res[i].status == FIT_S_BOUND;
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
    fputs(",\n  \"engine_version\": ", f);
    json_str(f, key_engine_id());
    fputs(",\n  \"recording\": ", f);
    json_str(f, s->fit->path);
    fprintf(f, ",\n  \"saccades\": %zu,\n  \"njobs\": %zu,\n  \"ok\": %zu,\n  \"failed\": %zu,\n"
               "  \"shared\": %zu,\n  \"workers\": %d,\n  \"wall_seconds\": %.6f\n}\n",
            r->ns, r->nrows, ok, r->nrows - ok, r->nshared, r->workers, r->wall_seconds);
    return ferror(f) ? -1 : 0;
}

int fit_study_write(const fit_study_run *r, const char *dir, char *err, size_t errlen)
{
    struct {
        const char *name;
        int (*fill)(FILE *, void *);
        int want;
    } files[] = {{"models.csv", fill_models, 1},
                 {"shared.csv", fill_shared, r->nshared > 0},
                 {"study.json", fill_json, 1},
                 {"fits.csv", fill_fits, 1}}; /* fits.csv last: its presence says "done" */
    char path[4200];
    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++) {
        snprintf(path, sizeof path, "%s/%s", dir, files[i].name);
        if (!files[i].want) {
            if (remove(path) != 0 && errno != ENOENT)
                return fit_errorf(err, errlen, FIT_EIO, "%s: cannot remove: %s", path,
                                  strerror(errno));
            continue;
        }
        if (ut_write_file(path, files[i].fill, (void *)r) != 0)
            return fit_errorf(err, errlen, FIT_EIO, "%s: cannot write: %s", path, strerror(errno));
    }
    return 0;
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
    free(r);
}
