/* sensitivity.c - see sensitivity.h. */
#include "out/sensitivity.h"

#include "sens/csv.h"
#include "util/util.h"

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

void sen_table_free(sen_table *t)
{
    if (!t)
        return;
    size_t nc = t->nmodels * t->nmetrics;
    for (size_t c = 0; c < nc; c++) {
        if (t->sobol)
            sens_sobol_result_free(t->sobol[c]);
        if (t->morris)
            sens_morris_result_free(t->morris[c]);
    }
    free(t->sobol);
    free(t->morris);
    free(t->n_failed);
    free(t->n_undef);
    free(t);
}

int sen_cell(const sen_table *t, int model, int metric)
{
    for (size_t mi = 0; mi < t->nmodels; mi++)
        for (size_t k = 0; k < t->nmetrics; k++)
            if (t->model[mi] == model && t->s->sens->metric[k] == metric)
                return (int)(mi * t->nmetrics + k);
    return -1;
}

/* Rows per base row (Sobol block, Morris trajectory). */
static size_t group_width(const study_sens *se)
{
    return se->method == STUDY_AXIS_SOBOL ? se->sobol_design->block : se->D + 1;
}

/* Count the unusable groups of one cell: a group with a failed (or missing)
 * run, else one whose metric is not finite. */
static void count_unusable(const sim_result *const *res, const double *y, size_t ngroups,
                           size_t width, size_t *failed, size_t *undef)
{
    *failed = *undef = 0;
    for (size_t g = 0; g < ngroups; g++) {
        int f = 0, u = 0;
        for (size_t i = g * width; i < (g + 1) * width; i++) {
            if (!res[i] || res[i]->status != SIM_OK)
                f = 1;
            else if (!isfinite(y[i]))
                u = 1;
        }
        *failed += f;
        *undef += !f && u;
    }
}

int sen_analyze(const study *s, const fig_run *runs, size_t nruns, size_t n_base, size_t bootstrap,
                sen_table **out, char *err, size_t errlen)
{
    const study_sens *se = s ? s->sens : NULL;
    const sim_result **res = NULL;
    double *y = NULL;
    sen_table *t = NULL;
    char why[600] = "";
    int rc = SEN_OK;
    *out = NULL;
    if (!se || s->njobs == 0) {
        snprintf(err, errlen, "the study has no sobol or morris design");
        return SEN_EARG;
    }
    size_t width = group_width(se), all = s->njobs / width;
    if (n_base == 0 || se->method == STUDY_AXIS_MORRIS || n_base > all)
        n_base = all;
    sens_opts opts = se->opts;
    if (bootstrap != SIZE_MAX)
        opts.bootstrap = bootstrap;
    /* the refusal is decided here, with counts of each kind; src/sens then
     * drops the non-finite rows only when asked to */
    int drop = opts.drop_failed;
    opts.drop_failed = 1;

    t = calloc(1, sizeof *t);
    res = calloc(s->njobs, sizeof *res);
    y = malloc(s->njobs * sizeof *y);
    if (!t || !res || !y)
        goto nomem;
    t->s = s;
    t->n_base = n_base;
    t->nmetrics = se->nmetrics;
    for (int m = 0; m < SIM_NMODELS; m++)
        if (s->models & SIM_MASK(m))
            t->model[t->nmodels++] = m;
    size_t nc = t->nmodels * t->nmetrics;
    t->n_failed = calloc(nc, sizeof *t->n_failed);
    t->n_undef = calloc(nc, sizeof *t->n_undef);
    if (se->method == STUDY_AXIS_SOBOL)
        t->sobol = calloc(nc, sizeof *t->sobol);
    else
        t->morris = calloc(nc, sizeof *t->morris);
    if (!t->n_failed || !t->n_undef || (!t->sobol && !t->morris))
        goto nomem;
    for (size_t mi = 0; mi < t->nmodels; mi++) {
        int m = t->model[mi];
        /* the runs by job index: y never depends on the order of the runs */
        memset(res, 0, s->njobs * sizeof *res);
        for (size_t i = 0; i < nruns; i++)
            if (runs[i].model == m && runs[i].job->index < s->njobs)
                res[runs[i].job->index] = runs[i].res;
        for (size_t k = 0; k < t->nmetrics; k++) {
            size_t c = mi * t->nmetrics + k;
            int metric = se->metric[k];
            for (size_t i = 0; i < s->njobs; i++)
                y[i] = res[i] && res[i]->status == SIM_OK ? sim_metric_get(&res[i]->m, (size_t)metric)
                                                          : (double)NAN;
            count_unusable(res, y, n_base, width, &t->n_failed[c], &t->n_undef[c]);
            int src;
            if (se->method == STUDY_AXIS_SOBOL) {
                if (!(t->sobol[c] = sens_sobol_result_new(se->D, se->sobol.second_order)))
                    goto nomem;
            } else if (!(t->morris[c] = sens_morris_result_new(se->D))) {
                goto nomem;
            }
            if ((t->n_failed[c] || t->n_undef[c]) && !drop) {
                if (!t->refused)
                    snprintf(why, sizeof why,
                             "model %s, metric %s: %zu of %zu %s unusable (%zu with a failed run, "
                             "%zu with the metric undefined)",
                             sim_model_names[m], sim_metric_table[metric].name,
                             t->n_failed[c] + t->n_undef[c], n_base,
                             se->method == STUDY_AXIS_SOBOL ? "base rows" : "trajectories",
                             t->n_failed[c], t->n_undef[c]);
                t->refused = 1;
                continue;
            }
            src = se->method == STUDY_AXIS_SOBOL
                      ? sens_sobol_analyze(se->D, se->sobol.second_order, y, n_base, &opts, t->sobol[c])
                      : sens_morris_analyze(se->morris_design, y, &opts, t->morris[c]);
            if (src == SENS_ENOMEM)
                goto nomem;
            if (src != SENS_OK) {
                snprintf(err, errlen, "sensitivity: model %s, metric %s: %s", sim_model_names[m],
                         sim_metric_table[metric].name, sens_strerror(src));
                rc = SEN_EANALYSIS;
                goto fail;
            }
        }
    }
    free(res);
    free(y);
    *out = t;
    if (t->refused) {
        snprintf(err, errlen,
                 "sensitivity: refused: %s; leaving rows out would bias the indices: "
                 "sensitivity.csv not written; set analysis.drop_failed: true to leave such rows out",
                 why);
        return SEN_EREFUSED;
    }
    return SEN_OK;
nomem:
    snprintf(err, errlen, "sensitivity: out of memory");
    rc = SEN_ENOMEM;
fail:
    sen_table_free(t);
    free(res);
    free(y);
    return rc;
}

/* ---- sensitivity.csv --------------------------------------------------------- */

static int fill_csv(FILE *f, void *ctx)
{
    const sen_table *t = ctx;
    const study *s = t->s;
    const char **pn = malloc(s->sens->D * sizeof *pn);
    int rc = 0;
    if (!pn)
        return ENOMEM;
    for (size_t j = 0; j < s->sens->D; j++)
        pn[j] = s->axes[j].path;
    rc = t->sobol ? sens_csv_sobol_header(f) : sens_csv_morris_header(f);
    for (size_t mi = 0; mi < t->nmodels && !rc; mi++)
        for (size_t k = 0; k < t->nmetrics && !rc; k++) {
            size_t c = mi * t->nmetrics + k;
            const char *model = sim_model_names[t->model[mi]];
            const char *metric = sim_metric_table[s->sens->metric[k]].name;
            rc = t->sobol ? sens_csv_sobol_rows(f, model, metric, pn, t->sobol[c])
                          : sens_csv_morris_rows(f, model, metric, pn, t->morris[c]);
        }
    free(pn);
    return rc ? EIO : 0;
}

int sen_write_csv(const sen_table *t, const char *path, char *err, size_t errlen)
{
    if (t->refused) {
        snprintf(err, errlen, "sensitivity: the analysis was refused: nothing to write");
        return SEN_EARG;
    }
    errno = 0;
    if (ut_write_file(path, fill_csv, (void *)t) != 0) {
        snprintf(err, errlen, "cannot write '%s': %s", path, strerror(errno ? errno : EIO));
        return SEN_EIO;
    }
    return SEN_OK;
}

/* ---- after a run --------------------------------------------------------------- */

/* Is parameter j without effect on model mi in every metric? */
static int inert_everywhere(const sen_table *t, size_t mi, size_t j)
{
    for (size_t k = 0; k < t->nmetrics; k++) {
        size_t c = mi * t->nmetrics + k;
        if (t->sobol && !t->sobol[c]->inert[j])
            return 0;
        if (t->morris &&
            !(t->morris[c]->mu_star[j] == 0 && t->morris[c]->sigma[j] == 0 && t->morris[c]->n_used))
            return 0;
    }
    return t->nmetrics > 0;
}

static void notes(const sen_table *t, const char *name)
{
    const study_sens *se = t->s->sens;
    for (size_t mi = 0; mi < t->nmodels; mi++) {
        for (size_t k = 0; k < t->nmetrics; k++) {
            size_t c = mi * t->nmetrics + k;
            if (t->n_failed[c] || t->n_undef[c])
                fprintf(stderr,
                        "saccade: %s: sensitivity: model %s, metric %s: %zu of %zu %s dropped "
                        "(%zu with a failed run, %zu with the metric undefined)\n",
                        name, sim_model_names[t->model[mi]],
                        sim_metric_table[se->metric[k]].name, t->n_failed[c] + t->n_undef[c],
                        t->n_base, t->sobol ? "base rows" : "trajectories", t->n_failed[c],
                        t->n_undef[c]);
        }
        for (size_t j = 0; j < se->D; j++)
            if (inert_everywhere(t, mi, j))
                fprintf(stderr,
                        "saccade: %s: sensitivity: model %s: %s has no effect (every index exactly 0)\n",
                        name, sim_model_names[t->model[mi]], t->s->axes[j].path);
    }
}

int sen_study_outputs(const study *s, const fig_run *runs, size_t nruns, const char *outdir,
                      int quiet, sen_outcome *o, char *err, size_t errlen)
{
    sen_outcome dummy;
    char path[4200];
    sen_table *t = NULL;
    if (!o)
        o = &dummy;
    memset(o, 0, sizeof *o);
    if (!s || !s->sens)
        return SEN_OK;
    /* a shard has only its slice: the analysis is merge's */
    size_t want = 0;
    for (int m = 0; m < SIM_NMODELS; m++)
        want += (s->models & SIM_MASK(m)) ? s->njobs : 0;
    if (nruns < want)
        return SEN_OK;
    double t0 = ut_now_mono();
    o->ran = 1;
    snprintf(path, sizeof path, "%s/sensitivity.csv", outdir);
    int rc = sen_analyze(s, runs, nruns, 0, SIZE_MAX, &t, err, errlen);
    if (rc == SEN_EREFUSED) {
        /* an old table would pass for this run's */
        if (unlink(path) != 0 && errno != ENOENT) {
            sen_table_free(t);
            snprintf(err, errlen, "cannot remove the old '%s': %s", path, strerror(errno));
            return SEN_EIO;
        }
        fprintf(stderr, "saccade: %s: %s\n", s->name, err);
        o->refused = 1;
    } else if (rc == SEN_OK) {
        rc = sen_write_csv(t, path, err, errlen);
        if (rc == SEN_OK && !quiet)
            notes(t, s->name);
    }
    o->seconds = ut_now_mono() - t0;
    if (rc == SEN_OK && !quiet) {
        const study_sens *se = s->sens;
        if (se->method == STUDY_AXIS_SOBOL)
            fprintf(stderr, "saccade: %s: sensitivity: sobol, %zu parameters, N %zu, ", s->name,
                    se->D, se->sobol.N);
        else
            fprintf(stderr, "saccade: %s: sensitivity: morris, %zu parameters, %zu trajectories, ",
                    s->name, se->D, se->morris.r);
        fprintf(stderr, "%zu metric%s x %zu model%s, %zu resamples: %.3f s; %s\n", t->nmetrics,
                t->nmetrics == 1 ? "" : "s", t->nmodels, t->nmodels == 1 ? "" : "s",
                se->opts.bootstrap, o->seconds, path);
    }
    sen_table_free(t);
    return rc;
}
