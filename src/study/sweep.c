/* sweep.c - the sweep: its entries into axes, the axes into jobs.
 *
 * Each axis is one swept setting with all its values (from a list or a
 * range); the expansion walks the job index as a mixed-radix number over
 * the axes (zip fastest, then the grid keys from last to first) and
 * finalizes every job, so that a study that loads has no job left to fail
 * its configuration. */
#include "study/study_impl.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define JOB_TABLE_MAX_BYTES ((size_t)1 << 30)

/* ---- sweep ----------------------------------------------------------------- */

/* Every value text fits a slot: "%.10g" needs at most 17 bytes, and the only
 * words are matched, thesis and equilibrium.  One block per axis, owned
 * through text[0], instead of a million small strings. */
#define TEXT_SLOT 24

static int axis_alloc(sp_ctx *c, study_axis *a, size_t n, size_t k)
{
    a->value = sp_calloc(n, sizeof *a->value);
    a->text = sp_calloc(n, sizeof *a->text);
    c->vat[k] = sp_calloc(n, sizeof *c->vat[k]);
    char *pool = sp_calloc(n, TEXT_SLOT);
    if (!a->value || !a->text || !c->vat[k] || !pool) {
        free(pool);
        return sp_fail_nomem(c);
    }
    for (size_t i = 0; i < n; i++)
        a->text[i] = pool + i * TEXT_SLOT;
    a->n = n;
    return 0;
}

static void axis_number_text(study_axis *a, size_t i, double v)
{
    snprintf(a->text[i], TEXT_SLOT, "%.10g", v);
    a->value[i] = v;
}

static int limit_steps(sp_ctx *c, const ynode *at, long n)
{
    if (n > STUDY_JOBS_HARD_LIMIT)
        return sp_fail(c, STUDY_ELIMIT, at, "%ld values: more than the hard limit of %ld jobs", n,
                       STUDY_JOBS_HARD_LIMIT);
    if (!c->force && n > c->s->max_jobs)
        return sp_fail(c, STUDY_ELIMIT, at,
                       "%ld values: more than max_jobs (%ld); raise max_jobs or force the run", n,
                    c->s->max_jobs);
    return 0;
}

static int sweep_list(sp_ctx *c, size_t k, const ynode *y)
{
    study_axis *a = &c->s->axes[k];
    if (!y->n)
        return sp_fail(c, STUDY_ESCHEMA, y, "empty list: give at least one value");
    int rc = limit_steps(c, y, y->n > (size_t)STUDY_JOBS_HARD_LIMIT ? STUDY_JOBS_HARD_LIMIT + 1 : (long)y->n);
    if (rc || (rc = axis_alloc(c, a, y->n, k)) != 0)
        return rc;
    for (size_t i = 0; i < y->n; i++) {
        const ynode *e = y->kid[i];
        int word;
        c->vat[k][i] = e;
        if ((rc = sp_set_from_node(c, &c->scratch, a->path, e, &word)) != 0)
            return rc;
        if (word) {
            a->value[i] = (double)NAN;
            snprintf(a->text[i], TEXT_SLOT, "%s", e->text);
        } else {
            double v = 0;
            sp_node_number(e, &v);
            axis_number_text(a, i, v);
        }
    }
    return 0;
}

static int sweep_range(sp_ctx *c, size_t k, const ynode *y)
{
    static const char *const keys[] = {"from", "to", "steps", "scale"};
    study_axis *a = &c->s->axes[k];
    char msg[256];
    double from, to;
    long steps;
    int logscale = 0, rc;
    size_t nw;

    if (sp_path_words(a->path, &nw) && !strcmp(a->path, "input.initial"))
        return sp_fail(c, STUDY_ESCHEMA, y, "'%s' takes words: give a list, not a range", a->path);
    if ((rc = sp_check_keys(c, y, keys, 4)) != 0)
        return rc;
    const ynode *yf = sp_map_get(y, "from"), *yt = sp_map_get(y, "to"), *ys = sp_map_get(y, "steps"),
                *yc = sp_map_get(y, "scale");
    const char *missing = !yf ? "from" : !yt ? "to" : !ys ? "steps" : NULL;
    if (missing)
        return sp_fail(c, STUDY_ESCHEMA, y, "a range needs '%s' (from, to, steps; scale optional)",
                       missing);
    if ((rc = sp_want_number(c, yf, &from)) || (rc = sp_want_number(c, yt, &to)) ||
        (rc = sp_want_count(c, ys, &steps)))
        return rc;
    if (yc) {
        if (yc->type != Y_SCALAR || sp_is_null(yc)) {
            char what[120];
            sp_describe(yc, what, sizeof what);
            return sp_fail(c, STUDY_ESCHEMA, yc, "expected linear or log, got %s", what);
        }
        if (!strcmp(yc->text, "log"))
            logscale = 1;
        else if (strcmp(yc->text, "linear"))
            return sp_fail(c, STUDY_EVALUE, yc, "must be 'linear' or 'log', got '%.60s'", yc->text);
    }
    /* the endpoints are checked where they are written */
    if (sim_set_number(&c->scratch, a->path, from, msg, sizeof msg) != SIM_OK)
        return sp_fail(c, STUDY_EVALUE, yf, "%s", msg);
    if (sim_set_number(&c->scratch, a->path, to, msg, sizeof msg) != SIM_OK)
        return sp_fail(c, STUDY_EVALUE, yt, "%s", msg);
    if (logscale && !(from > 0))
        return sp_fail(c, STUDY_EVALUE, yf, "scale log needs from > 0, got %g", from);
    if (logscale && !(to > 0))
        return sp_fail(c, STUDY_EVALUE, yt, "scale log needs to > 0, got %g", to);
    if ((rc = limit_steps(c, ys, steps)) != 0)
        return rc;
    size_t n = (size_t)steps;
    if ((rc = axis_alloc(c, a, n, k)) != 0)
        return rc;
    double lf = logscale ? log(from) : from, lt = logscale ? log(to) : to;
    for (size_t i = 0; i < n; i++) {
        double v;
        if (i == 0)
            v = from;
        else if (i == n - 1)
            v = to;
        else {
            v = lf + (double)i * (lt - lf) / (double)(n - 1);
            if (logscale)
                v = exp(v);
        }
        c->vat[k][i] = i == 0 ? yf : i == n - 1 ? yt : y;
        /* inner values can still sp_fail: a range whose width overflows */
        if (sim_set_number(&c->scratch, a->path, v, msg, sizeof msg) != SIM_OK)
            return sp_fail(c, STUDY_EVALUE, y, "value %zu of the range: %s", i + 1, msg);
        axis_number_text(a, i, v);
    }
    return 0;
}

static int sweep_part(sp_ctx *c, const ynode *part, int zip)
{
    study *s = c->s;
    int rc = sp_want_map(c, part, 0, " of settings to sweep");
    if (rc)
        return rc;
    if (!part->n)
        return sp_fail(c, STUDY_ESCHEMA, part, "empty mapping: give at least one setting to sweep");
    size_t first_zip = s->nswept;
    for (size_t i = 0; i < part->n; i++) {
        const ynode *k = part->kid[2 * i], *v = part->kid[2 * i + 1];
        if (!sim_path_valid(k->text)) {
            size_t n;
            const char *const *paths = sim_paths(&n);
            return sp_unknown_key(c, k, paths, n, "setting");
        }
        for (size_t j = 0; j < s->nswept; j++)
            if (!strcmp(s->axes[j].path, k->text)) {
                /* grid is read before zip: name the later one in the file */
                const ynode *a = c->axkey[j], *b = k;
                if (a->line > b->line || (a->line == b->line && a->col > b->col))
                    a = k, b = c->axkey[j];
                return sp_fail(c, STUDY_ESCHEMA, b, "'%s' is swept twice (first at %d:%d)", k->text,
                               a->line, a->col);
            }
        size_t ax = s->nswept;
        study_axis *a = &s->axes[ax];
        a->path = sp_strdup(k->text);
        if (!a->path)
            return sp_fail_nomem(c);
        a->zip = zip;
        a->line = k->line;
        a->col = k->col;
        c->axkey[ax] = k;
        s->nswept++;
        if (v->type == Y_SEQ)
            rc = sweep_list(c, ax, v);
        else if (v->type == Y_MAP)
            rc = sweep_range(c, ax, v);
        else {
            char what[120];
            sp_describe(v, what, sizeof what);
            rc = sp_fail(c, STUDY_ESCHEMA, v,
                         "expected a list of values or a range {from, to, steps}, got %s", what);
        }
        if (rc)
            return rc;
        if (zip && ax > first_zip && a->n != s->axes[first_zip].n)
            return sp_fail(c, STUDY_ESCHEMA, v, "zip lengths differ (%zu vs %zu of '%s')", a->n,
                           s->axes[first_zip].n, s->axes[first_zip].path);
    }
    return 0;
}

int sp_parse_sweep(sp_ctx *c, const ynode *y)
{
    static const char *const keys[] = {"grid", "zip"};
    study *s = c->s;
    int rc = sp_want_map(c, y, 0, " with grid and/or zip");
    if (rc)
        return rc;
    if ((rc = sp_check_keys(c, y, keys, 2)) != 0)
        return rc;
    const ynode *grid = sp_map_get(y, "grid"), *zip = sp_map_get(y, "zip");
    if (!grid && !zip)
        return sp_fail(c, STUDY_ESCHEMA, y, "a sweep needs 'grid' or 'zip'");
    /* room for every entry: sizes known from the tree */
    size_t n = (grid && grid->type == Y_MAP ? grid->n : 0) + (zip && zip->type == Y_MAP ? zip->n : 0);
    s->axes = sp_calloc(n, sizeof *s->axes);
    c->axkey = sp_calloc(n, sizeof *c->axkey);
    c->vat = sp_calloc(n, sizeof *c->vat);
    if (!s->axes || !c->axkey || !c->vat)
        return sp_fail_nomem(c);
    c->naxcap = n;
    if (grid && (rc = sweep_part(c, grid, 0)) != 0)
        return rc;
    s->ngrid = s->nswept;
    if (zip && (rc = sweep_part(c, zip, 1)) != 0)
        return rc;
    s->swept_paths = sp_calloc(s->nswept, sizeof *s->swept_paths);
    if (!s->swept_paths)
        return sp_fail_nomem(c);
    for (size_t k = 0; k < s->nswept; k++)
        s->swept_paths[k] = s->axes[k].path;
    return 0;
}

/* ---- expansion --------------------------------------------------------------- */

static int is_both_model_param(const char *path)
{
    if (strncmp(path, "params.", 7))
        return 0;
    for (int m = 0; m < SIM_NMODELS; m++) {
        size_t l = strlen(sim_model_names[m]);
        if (!strncmp(path + 7, sim_model_names[m], l) && path[7 + l] == '.')
            return 0;
    }
    return 1;
}

/* Where in msg is path named ('path', or 'KEY' for a parameter path)? */
static const char *mention(const char *msg, const char *path)
{
    char q[MAX_PATH_TEXT + 4];
    snprintf(q, sizeof q, "'%s'", path);
    const char *p = strstr(msg, q);
    if (!p && !strncmp(path, "params.", 7)) {
        const char *key = strrchr(path, '.') + 1;
        snprintf(q, sizeof q, "'%s'", key);
        p = strstr(msg, q);
    }
    return p;
}

/* A job failed sim_config_finalize(): report it at the sweep value or base
 * setting that its message names first. */
static int job_failed(sp_ctx *c, size_t j, const size_t *idx, const char *msg)
{
    study *s = c->s;
    const ynode *at = NULL;
    const char *best = NULL;
    for (size_t k = 0; k < s->nswept; k++) {
        const char *p = mention(msg, s->axes[k].path);
        if (p && (!best || p < best)) {
            best = p;
            at = c->vat[k][idx[k]];
        }
    }
    /* no swept value named: the base settings, then */
    const ynode *base_at = NULL;
    for (size_t b = 0; !at && b < c->nbase; b++) {
        const char *p = mention(msg, c->base[b].path);
        if (p && (!base_at || p < best)) {
            best = p;
            base_at = c->base[b].at;
        }
    }
    if (!at)
        at = base_at;
    if (!at && s->nswept)
        at = c->vat[0][idx[0]];
    if (!s->nswept) {
        if (at)
            return sp_fail(c, STUDY_EVALUE, at, "%s", msg);
        return sp_fail_at(c, STUDY_EVALUE, 1, 1, NULL, "%s", msg);
    }
    char vals[160];
    size_t used = 0;
    vals[0] = '\0';
    for (size_t k = 0; k < s->nswept && used < sizeof vals; k++) {
        int n = snprintf(vals + used, sizeof vals - used, "%s%s=%s", k ? ", " : "", s->axes[k].path,
                         s->axes[k].text[idx[k]]);
        if (n < 0)
            break;
        used += (size_t)n;
    }
    return sp_fail(c, STUDY_EVALUE, at, "job %zu of %zu (%s): %s", j + 1, s->njobs, vals, msg);
}

static int apply_axis(sp_ctx *c, sim_config *cfg, size_t k, size_t i)
{
    study_axis *a = &c->s->axes[k];
    char msg[256];
    /* NAN marks a word: NaN numbers never get past the checks */
    int rc = isnan(a->value[i]) ? sim_set(cfg, a->path, a->text[i], msg, sizeof msg)
                                : sim_set_number(cfg, a->path, a->value[i], msg, sizeof msg);
    if (rc != SIM_OK) /* checked at parse time: cannot happen, but be safe */
        return sp_fail(c, STUDY_EVALUE, c->vat[k][i], "%s", msg);
    return 0;
}

/* n zero-padded to width digits (width < sizeof id). */
static void job_id(char id[16], size_t n, int width)
{
    char digits[24];
    int len = snprintf(digits, sizeof digits, "%zu", n);
    int pad = width > len ? width - len : 0;
    if (len < 0 || pad + len > 15) {
        pad = 0;
        len = len < 0 ? 0 : len > 15 ? 15 : len;
    }
    memset(id, '0', (size_t)pad);
    memcpy(id + pad, digits, (size_t)len);
    id[pad + len] = '\0';
}

int sp_expand(sp_ctx *c)
{
    study *s = c->s;
    size_t K = s->nswept, G = s->ngrid;
    size_t nj = K > G ? s->axes[G].n : 1;
    size_t *idx = NULL, *order = NULL;
    int rc = 0;
    const ynode *where = c->sweep_node;

    for (size_t g = 0; g < G; g++) {
        if (s->axes[g].n > (size_t)STUDY_JOBS_HARD_LIMIT / nj)
            return sp_fail(c, STUDY_ELIMIT, where, "expands to more than the hard limit of %ld jobs",
                           STUDY_JOBS_HARD_LIMIT);
        nj *= s->axes[g].n;
    }
    if (nj > (size_t)STUDY_JOBS_HARD_LIMIT)
        return sp_fail(c, STUDY_ELIMIT, where, "expands to more than the hard limit of %ld jobs",
                       STUDY_JOBS_HARD_LIMIT);
    if (!c->force && nj > (size_t)s->max_jobs)
        return sp_fail(c, STUDY_ELIMIT, where,
                       "expands to %zu jobs, more than max_jobs (%ld); raise max_jobs or force the run",
                    nj, s->max_jobs);
    size_t per = sizeof(study_job) + K * (sizeof(char *) + sizeof(double));
    if (nj > JOB_TABLE_MAX_BYTES / per)
        return sp_fail(c, STUDY_ELIMIT, where, "%zu jobs of %zu settings need more than %zu MiB", nj,
                       K, JOB_TABLE_MAX_BYTES >> 20);
    s->njobs = nj;
    if (c->count_only)
        return 0;

    s->jobs = sp_calloc(nj, sizeof *s->jobs);
    idx = sp_calloc(K, sizeof *idx);
    order = sp_calloc(K, sizeof *order);
    if (!s->jobs || !idx || !order) {
        rc = sp_fail_nomem(c);
        goto done;
    }
    if (K) {
        char **tb = sp_calloc(nj * K, sizeof *tb);
        double *vb = tb ? sp_calloc(nj * K, sizeof *vb) : NULL;
        if (!vb) {
            free(tb);
            rc = sp_fail_nomem(c);
            goto done;
        }
        /* job 0 owns the blocks (see study_free()) */
        for (size_t j = 0; j < nj; j++) {
            s->jobs[j].swept_text = tb + j * K;
            s->jobs[j].swept_value = vb + j * K;
        }
    }
    /* both-model parameters first, so that per-model paths win */
    size_t no = 0;
    for (size_t k = 0; k < K; k++)
        if (is_both_model_param(s->axes[k].path))
            order[no++] = k;
    for (size_t k = 0; k < K; k++)
        if (!is_both_model_param(s->axes[k].path))
            order[no++] = k;

    int width = 3;
    for (size_t t = nj; t >= 1000; t /= 10)
        width++;
    for (size_t j = 0; j < nj; j++) {
        study_job *job = &s->jobs[j];
        char msg[256];
        size_t rem = j;
        /* zip fastest, then the grid from last key to first */
        if (K > G) {
            for (size_t k = G; k < K; k++)
                idx[k] = rem % s->axes[G].n;
            rem /= s->axes[G].n;
        }
        for (size_t g = G; g-- > 0;) {
            idx[g] = rem % s->axes[g].n;
            rem /= s->axes[g].n;
        }
        job->index = j;
        job_id(job->id, j + 1, width);
        job->cfg = s->base;
        for (size_t o = 0; o < K; o++)
            if ((rc = apply_axis(c, &job->cfg, order[o], idx[order[o]])) != 0)
                goto done;
        for (size_t k = 0; k < K; k++) {
            job->swept_text[k] = s->axes[k].text[idx[k]];
            job->swept_value[k] = s->axes[k].value[idx[k]];
        }
        if (sim_config_finalize(&job->cfg, msg, sizeof msg) != SIM_OK) {
            rc = job_failed(c, j, idx, msg);
            goto done;
        }
    }
done:
    free(idx);
    free(order);
    return rc;
}

