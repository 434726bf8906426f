/* sweep.c - the sweep: its designs into axes, the axes into jobs.
 *
 * An axis is one swept setting with all its values.  The designs under
 * sweep: (grid, zip; later the sensitivity designs) are the rows of
 * axis_kinds[] below: each reads its mapping and appends its axes, every
 * value computed and checked.  The expansion then walks the job index as a
 * mixed-radix number, one digit per grid axis and one per point design
 * (whose axes advance together), the first digit slowest; it finalizes
 * every job, so that a study that loads has no job left to fail its
 * configuration.
 *
 * Adding a design: a STUDY_AXIS_* value in study.h, a row in axis_kinds[]
 * (rows in the order their digits come, slowest first), and its expand
 * function, which calls axis_add() and axis_values() for each of its axes
 * and fills value[], text[] and the value's node for messages (c->vat). */
#include "study/study_impl.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define JOB_TABLE_MAX_BYTES ((size_t)1 << 30)

/* ---- axes ------------------------------------------------------------------ */

/* Every value text fits a slot: "%.10g" needs at most 17 bytes, and the only
 * words are matched, thesis and equilibrium.  One block per axis, owned
 * through text[0], instead of a million small strings. */
#define TEXT_SLOT 24

/* Append an axis for the sweep entry at key (its text is the setting's
 * path); *k receives its index.  The arrays grow by doubling. */
static int axis_add(sp_ctx *c, const ynode *key, study_axis_kind kind, size_t *k)
{
    study *s = c->s;
    if (s->nswept == c->naxcap) {
        size_t old = c->naxcap, cap = old ? 2 * old : 8;
        study_axis *ax = sp_realloc(s->axes, cap * sizeof *ax);
        if (!ax)
            return sp_fail_nomem(c);
        s->axes = ax;
        memset(ax + old, 0, (cap - old) * sizeof *ax);
        const ynode **ak = sp_realloc(c->axkey, cap * sizeof *ak);
        if (!ak)
            return sp_fail_nomem(c);
        c->axkey = ak;
        const ynode ***va = sp_realloc(c->vat, cap * sizeof *va);
        if (!va)
            return sp_fail_nomem(c);
        c->vat = va;
        memset(va + old, 0, (cap - old) * sizeof *va);
        c->naxcap = cap;
    }
    study_axis *a = &s->axes[s->nswept];
    a->path = sp_strdup(key->text);
    if (!a->path)
        return sp_fail_nomem(c);
    a->kind = kind;
    a->line = key->line;
    a->col = key->col;
    c->axkey[s->nswept] = key;
    *k = s->nswept++;
    return 0;
}

/* Room for the n values of axis k. */
static int axis_values(sp_ctx *c, size_t k, size_t n)
{
    study_axis *a = &c->s->axes[k];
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

/* ---- the value forms of a grid or zip entry: a list, a range ---------------- */

static int values_list(sp_ctx *c, size_t k, const ynode *y)
{
    study_axis *a = &c->s->axes[k];
    if (!y->n)
        return sp_fail(c, STUDY_ESCHEMA, y, "empty list: give at least one value");
    int rc = limit_steps(c, y, y->n > (size_t)STUDY_JOBS_HARD_LIMIT ? STUDY_JOBS_HARD_LIMIT + 1 : (long)y->n);
    if (rc || (rc = axis_values(c, k, y->n)) != 0)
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

static int values_range(sp_ctx *c, size_t k, const ynode *y)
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
    if ((rc = axis_values(c, k, n)) != 0)
        return rc;
    /* the end points exactly as written; the inner ones evenly spaced in
     * the value or (scale log) in its logarithm */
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
        /* inner values can still fail: a range whose width overflows */
        if (sim_set_number(&c->scratch, a->path, v, msg, sizeof msg) != SIM_OK)
            return sp_fail(c, STUDY_EVALUE, y, "value %zu of the range: %s", i + 1, msg);
        axis_number_text(a, i, v);
    }
    return 0;
}

/* An entry's form follows from its node: a list of values or a range. */
static const struct value_form {
    int type; /* Y_SEQ, Y_MAP */
    int (*read)(sp_ctx *c, size_t k, const ynode *y);
} value_forms[] = {
    {Y_SEQ, values_list},
    {Y_MAP, values_range},
};

/* ---- the designs ------------------------------------------------------------- */

typedef struct axis_kind {
    const char *key; /* under sweep: */
    int product;     /* 1: each axis is a digit of the job index; 0: the axes advance together */
    int (*expand)(sp_ctx *c, const ynode *part, study_axis_kind kind);
} axis_kind;

static int expand_entries(sp_ctx *c, const ynode *part, study_axis_kind kind);
static int expand_sobol(sp_ctx *c, const ynode *part, study_axis_kind kind);
static int expand_morris(sp_ctx *c, const ynode *part, study_axis_kind kind);

/* One row per study_axis_kind, in its order (the order of the job index's
 * digits, slowest first); a design's own keys are its expand function's. */
static const axis_kind axis_kinds[] = {
    /* STUDY_AXIS_GRID */ {"grid", 1, expand_entries},
    /* STUDY_AXIS_ZIP */ {"zip", 0, expand_entries},
    /* STUDY_AXIS_SOBOL */ {"sobol", 0, expand_sobol},
    /* STUDY_AXIS_MORRIS */ {"morris", 0, expand_morris},
};
_Static_assert(sizeof axis_kinds / sizeof axis_kinds[0] == STUDY_NAXIS_KINDS,
               "one row of axis_kinds[] for each study_axis_kind");

/* grid and zip: {PATH: list or range, ...}, one axis per entry. */
static int expand_entries(sp_ctx *c, const ynode *part, study_axis_kind kind)
{
    study *s = c->s;
    int rc = sp_want_map(c, part, 0, " of settings to sweep");
    if (rc)
        return rc;
    if (!part->n)
        return sp_fail(c, STUDY_ESCHEMA, part, "empty mapping: give at least one setting to sweep");
    size_t first = s->nswept;
    for (size_t i = 0; i < part->n; i++) {
        const ynode *k = part->kid[2 * i], *v = part->kid[2 * i + 1];
        if (!sim_path_valid(k->text)) {
            size_t n;
            const char *const *paths = sim_paths(&n);
            return sp_unknown_key(c, k, paths, n, "setting");
        }
        for (size_t j = 0; j < s->nswept; j++)
            if (!strcmp(s->axes[j].path, k->text)) {
                /* the designs are read in table order: name the later one in the file */
                const ynode *a = c->axkey[j], *b = k;
                if (a->line > b->line || (a->line == b->line && a->col > b->col))
                    a = k, b = c->axkey[j];
                return sp_fail(c, STUDY_ESCHEMA, b, "'%s' is swept twice (first at %d:%d)", k->text,
                               a->line, a->col);
            }
        size_t ax = 0;
        if ((rc = axis_add(c, k, kind, &ax)) != 0)
            return rc;
        size_t f = 0;
        while (f < sizeof value_forms / sizeof value_forms[0] && value_forms[f].type != v->type)
            f++;
        if (f == sizeof value_forms / sizeof value_forms[0]) {
            char what[120];
            sp_describe(v, what, sizeof what);
            return sp_fail(c, STUDY_ESCHEMA, v,
                           "expected a list of values or a range {from, to, steps}, got %s", what);
        }
        if ((rc = value_forms[f].read(c, ax, v)) != 0)
            return rc;
        const study_axis *a = &s->axes[ax], *a0 = &s->axes[first];
        if (!axis_kinds[kind].product && ax > first && a->n != a0->n)
            return sp_fail(c, STUDY_ESCHEMA, v, "%s lengths differ (%zu vs %zu of '%s')",
                           axis_kinds[kind].key, a->n, a0->n, a0->path);
    }
    return 0;
}

/* ---- the sensitivity designs: sobol, morris (issue 13) ----------------------
 * Both read {params: {PATH: {from, to, scale}}, ...}, make their design
 * (src/sens) and append one axis per parameter whose value i is design
 * row i's: a point design (one digit), alone under sweep:, so that job i
 * is design row i. */

static int sens_fail(sp_ctx *c, const ynode *at, int code)
{
    if (code == SENS_ENOMEM)
        return sp_fail_nomem(c);
    return sp_fail(c, code == SENS_ETOOBIG ? STUDY_ELIMIT : STUDY_EVALUE, at, "%s",
                   sens_strerror(code));
}

/* An integer in [lo, hi] (the seed may be 0, unlike sp_want_count's). */
static int sens_want_int(sp_ctx *c, const ynode *y, long lo, long hi, long *out)
{
    char what[120];
    double v;
    if (sp_node_number(y, &v) && isfinite(v) && v == floor(v) && strspn(y->text, "+-0123456789") == y->len) {
        if (v < (double)lo || v > (double)hi)
            return sp_fail(c, STUDY_EVALUE, y, "must be an integer in [%ld, %ld], got %.60s", lo, hi,
                           y->text);
        *out = (long)v;
        return 0;
    }
    sp_describe(y, what, sizeof what);
    return sp_fail(c, STUDY_ESCHEMA, y, "expected an integer, got %s", what);
}

/* One parameter's range {from, to, scale} into *p, its end points checked
 * as settings of path and as a range (sens_param_check), each error at
 * the node it is about. */
static int sens_range(sp_ctx *c, const char *path, const ynode *y, sens_param *p)
{
    static const char *const keys[] = {"from", "to", "scale"};
    char msg[256], what[120];
    int rc;
    if (y->type != Y_MAP) {
        sp_describe(y, what, sizeof what);
        return sp_fail(c, STUDY_ESCHEMA, y, "expected a range {from, to, scale}, got %s", what);
    }
    if ((rc = sp_check_keys(c, y, keys, 3)) != 0)
        return rc;
    const ynode *yf = sp_map_get(y, "from"), *yt = sp_map_get(y, "to"), *yc = sp_map_get(y, "scale");
    if (!yf || !yt)
        return sp_fail(c, STUDY_ESCHEMA, y, "a range needs '%s' (from, to; scale optional)",
                       !yf ? "from" : "to");
    if ((rc = sp_want_number(c, yf, &p->from)) || (rc = sp_want_number(c, yt, &p->to)))
        return rc;
    p->scale = SENS_LINEAR;
    if (yc) {
        if (yc->type == Y_SCALAR && !strcmp(yc->text, "log"))
            p->scale = SENS_LOG;
        else if (yc->type != Y_SCALAR || strcmp(yc->text, "linear")) {
            sp_describe(yc, what, sizeof what);
            return sp_fail(c, STUDY_EVALUE, yc, "must be 'linear' or 'log', got %s", what);
        }
    }
    if (sim_set_number(&c->scratch, path, p->from, msg, sizeof msg) != SIM_OK)
        return sp_fail(c, STUDY_EVALUE, yf, "%s", msg);
    if (sim_set_number(&c->scratch, path, p->to, msg, sizeof msg) != SIM_OK)
        return sp_fail(c, STUDY_EVALUE, yt, "%s", msg);
    rc = sens_param_check(p);
    if (rc == SENS_ELOG)
        return sp_fail(c, STUDY_EVALUE, !(p->from > 0) ? yf : yt,
                       "scale log needs from > 0 and to > 0 (a log range cannot reach or cross 0), "
                       "got from %g, to %g", p->from, p->to);
    if (rc == SENS_ERANGE)
        return sp_fail(c, STUDY_EVALUE, yt, "a range needs from < to, got from %g, to %g", p->from,
                       p->to);
    return rc ? sens_fail(c, y, rc) : 0;
}

/* The params: mapping of a design into axes (values to come) and ranges. */
static int sens_params(sp_ctx *c, const ynode *y, study_axis_kind kind, study_sens *se)
{
    int rc = sp_want_map(c, y, 0, " of parameters {PATH: {from, to, scale}}");
    if (rc)
        return rc;
    if (!y->n)
        return sp_fail(c, STUDY_ESCHEMA, y, "empty mapping: give at least one parameter");
    se->range = sp_calloc(y->n, sizeof *se->range);
    if (!se->range)
        return sp_fail_nomem(c);
    for (size_t i = 0; i < y->n; i++) {
        const ynode *k = y->kid[2 * i], *v = y->kid[2 * i + 1];
        if (!sim_path_valid(k->text)) {
            size_t n;
            const char *const *paths = sim_paths(&n);
            return sp_unknown_key(c, k, paths, n, "parameter");
        }
        if ((strncmp(k->text, "params.", 7) && strncmp(k->text, "input.", 6)) ||
            !strcmp(k->text, "input.initial"))
            return sp_fail(c, STUDY_ESCHEMA, k,
                           "'%s' cannot be a sensitivity parameter: give params.KEY, "
                           "params.MODEL.KEY or a numeric input.KEY", k->text);
        size_t ax = 0;
        if ((rc = sens_range(c, k->text, v, &se->range[i])) != 0 ||
            (rc = axis_add(c, k, kind, &ax)) != 0)
            return rc;
        se->D++;
    }
    return 0;
}

/* The design's rows into the axes' values: axis j's value i is x[i D + j]. */
static int sens_fill_axes(sp_ctx *c, const ynode *params, const double *x, size_t nrows)
{
    study_sens *se = c->s->sens;
    for (size_t j = 0; j < se->D; j++) {
        int rc = axis_values(c, j, nrows);
        if (rc)
            return rc;
        study_axis *a = &c->s->axes[j];
        for (size_t i = 0; i < nrows; i++) {
            axis_number_text(a, i, x[i * se->D + j]);
            c->vat[j][i] = params->kid[2 * j + 1];
        }
    }
    return 0;
}

/* What sobol and morris share before their own keys: the study_sens, the
 * params, the default analysis. */
static int sens_begin(sp_ctx *c, const ynode *part, study_axis_kind kind, const char *const *keys,
                      size_t nkeys, const ynode **params)
{
    int rc = sp_want_map(c, part, 0, " describing the design");
    if (rc || (rc = sp_check_keys(c, part, keys, nkeys)) != 0)
        return rc;
    if (!(*params = sp_map_get(part, "params")))
        return sp_fail(c, STUDY_ESCHEMA, part, "a %s design needs 'params'", axis_kinds[kind].key);
    study_sens *se = c->s->sens = sp_calloc(1, sizeof *se);
    if (!se)
        return sp_fail_nomem(c);
    se->method = kind;
    se->line = part->line;
    se->col = part->col;
    /* the analysis's defaults (sp_parse_analysis may change them): every
     * metric read off the solution, 1000 resamples, 95 % */
    for (size_t i = 0; i < SIM_NMETRICS; i++)
        if (sim_metric_table[i].source == SIM_SRC_RUN)
            se->metric[se->nmetrics++] = (int)i;
    se->opts.bootstrap = 1000;
    se->opts.confidence = 0.95;
    se->opts.seed = 1;
    return sens_params(c, *params, kind, se);
}

/* The design's job count against the limits, before it is made. */
static int sens_limit(sp_ctx *c, const ynode *at, size_t nrows)
{
    if (nrows > (size_t)STUDY_JOBS_HARD_LIMIT)
        return sp_fail(c, STUDY_ELIMIT, at, "%zu jobs: more than the hard limit of %ld jobs", nrows,
                       STUDY_JOBS_HARD_LIMIT);
    if (!c->force && nrows > (size_t)c->s->max_jobs)
        return sp_fail(c, STUDY_ELIMIT, at,
                       "the design has %zu jobs, more than max_jobs (%ld); raise max_jobs or force the run",
                       nrows, c->s->max_jobs);
    return 0;
}

static int sens_seed(sp_ctx *c, const ynode *part, unsigned long *seed)
{
    const ynode *y = sp_map_get(part, "seed");
    long v = 1;
    int rc = y ? sens_want_int(c, y, 0, 4294967295L, &v) : 0;
    *seed = (unsigned long)v;
    c->s->sens->opts.seed = *seed;
    return rc;
}

static int expand_sobol(sp_ctx *c, const ynode *part, study_axis_kind kind)
{
    static const char *const keys[] = {"N", "second_order", "scramble", "seed", "params"};
    const ynode *params = NULL, *y;
    long n = 0;
    size_t nrows = 0, bad = 0;
    int rc = sens_begin(c, part, kind, keys, 5, &params);
    if (rc)
        return rc;
    study_sens *se = c->s->sens;
    sens_sobol_cfg *cfg = &se->sobol;
    if (!(y = sp_map_get(part, "N")))
        return sp_fail(c, STUDY_ESCHEMA, part, "a sobol design needs 'N' (base rows, a power of two)");
    if ((rc = sp_want_count(c, y, &n)) != 0)
        return rc;
    if (n > SENS_SOBOL_MAX_N)
        return sp_fail(c, STUDY_EVALUE, y, "must be at most %ld, got %ld", (long)SENS_SOBOL_MAX_N, n);
    cfg->N = (size_t)n;
    if (sens_sobol_warn_n(cfg->N)) {
        char w[200];
        snprintf(w, sizeof w, "%s:%d:%d: key '%s': warning: N = %ld is not a power of two (the "
                 "Sobol design is balanced only for powers of two)", c->file, y->line, y->col,
                 y->path, n);
        if (!(c->s->warning = sp_strdup(w)))
            return sp_fail_nomem(c);
    }
    if ((y = sp_map_get(part, "second_order")) && (rc = sp_want_bool(c, y, &cfg->second_order)))
        return rc;
    if ((y = sp_map_get(part, "scramble")) && (rc = sp_want_bool(c, y, &cfg->scramble)))
        return rc;
    if ((rc = sens_seed(c, part, &cfg->seed)) != 0)
        return rc;
    if ((rc = sens_sobol_rows(se->D, cfg->N, cfg->second_order, &nrows)) != 0)
        return rc == SENS_EDIM ? sp_fail(c, STUDY_EVALUE, params,
                                         "%zu parameters: a sobol design takes 1 to %d (GSL's "
                                         "Sobol sequence has 40 dimensions, the design needs 2D)",
                                         se->D, SENS_SOBOL_MAX_D)
                               : sens_fail(c, sp_map_get(part, "N"), rc);
    if ((rc = sens_limit(c, part, nrows)) != 0)
        return rc;
    if ((rc = sens_sobol_design_new(se->range, se->D, cfg, &se->sobol_design, &bad)) != 0)
        return sens_fail(c, params->kid[2 * (bad < se->D ? bad : 0) + 1], rc);
    return sens_fill_axes(c, params, se->sobol_design->x, se->sobol_design->nrows);
}

static int expand_morris(sp_ctx *c, const ynode *part, study_axis_kind kind)
{
    static const char *const keys[] = {"trajectories", "levels", "pool", "seed", "params"};
    const ynode *params = NULL, *y;
    long v = 0;
    size_t nrows = 0, bad = 0;
    int rc = sens_begin(c, part, kind, keys, 5, &params);
    if (rc)
        return rc;
    study_sens *se = c->s->sens;
    sens_morris_cfg *cfg = &se->morris;
    if (!(y = sp_map_get(part, "trajectories")))
        return sp_fail(c, STUDY_ESCHEMA, part, "a morris design needs 'trajectories'");
    if ((rc = sens_want_int(c, y, 2, SENS_MORRIS_MAX_TRAJ, &v)) != 0)
        return rc;
    cfg->r = (size_t)v;
    cfg->levels = 4;
    if ((y = sp_map_get(part, "levels"))) {
        if ((rc = sens_want_int(c, y, 2, 1000, &v)) != 0)
            return rc;
        if (v % 2)
            return sp_fail(c, STUDY_EVALUE, y, "must be even (the step is levels/2 grid levels), got %ld", v);
        cfg->levels = (unsigned)v;
    }
    if ((y = sp_map_get(part, "pool"))) {
        if ((rc = sens_want_int(c, y, (long)cfg->r + 1, SENS_MORRIS_MAX_TRAJ, &v)) != 0)
            return rc;
        cfg->pool = (size_t)v;
    }
    if ((rc = sens_seed(c, part, &cfg->seed)) != 0)
        return rc;
    if ((rc = sens_morris_rows(se->D, cfg, &nrows)) != 0)
        return sens_fail(c, rc == SENS_EDIM ? params : part, rc);
    if ((rc = sens_limit(c, part, nrows)) != 0)
        return rc;
    if ((rc = sens_morris_design_new(se->range, se->D, cfg, &se->morris_design, &bad)) != 0)
        return sens_fail(c, params->kid[2 * (bad < se->D ? bad : 0) + 1], rc);
    return sens_fill_axes(c, params, se->morris_design->x, se->morris_design->nrows);
}

void sp_sens_free(study_sens *se)
{
    if (!se)
        return;
    free(se->range);
    sens_sobol_design_free(se->sobol_design);
    sens_morris_design_free(se->morris_design);
    free(se);
}

/* Does axis k start a digit of the job index (or share its neighbour's)? */
static int starts_digit(const study *s, size_t k)
{
    study_axis_kind kind = s->axes[k].kind;
    return axis_kinds[kind].product || k == 0 || s->axes[k - 1].kind != kind;
}

int sp_parse_sweep(sp_ctx *c, const ynode *y)
{
    const char *keys[STUDY_NAXIS_KINDS];
    char hint[160], needs[160];
    size_t nk = STUDY_NAXIS_KINDS, hl = 0, nl = 0;
    study *s = c->s;
    int rc;

    /* "grid and/or zip", "'grid' or 'zip'": the designs, for the messages */
    hint[0] = needs[0] = '\0';
    for (size_t k = 0; k < nk; k++) {
        const char *sep = k == 0 ? "" : k + 1 < nk ? ", " : nk == 2 ? " and/or " : ", and/or ";
        const char *nsep = k == 0 ? "" : k + 1 < nk ? ", " : nk == 2 ? " or " : ", or ";
        keys[k] = axis_kinds[k].key;
        hl += (size_t)snprintf(hint + hl, sizeof hint - hl, "%s%s", sep, keys[k]);
        nl += (size_t)snprintf(needs + nl, sizeof needs - nl, "%s'%s'", nsep, keys[k]);
    }
    char with[170];
    snprintf(with, sizeof with, " with %s", hint);
    if ((rc = sp_want_map(c, y, 0, with)) != 0)
        return rc;
    if ((rc = sp_check_keys(c, y, keys, nk)) != 0)
        return rc;
    size_t given = 0;
    for (size_t k = 0; k < nk; k++)
        given += sp_map_get(y, keys[k]) != NULL;
    if (!given)
        return sp_fail(c, STUDY_ESCHEMA, y, "a sweep needs %s", needs);
    /* job i is design row i: a sensitivity design stands alone */
    for (size_t k = STUDY_AXIS_SOBOL; k <= STUDY_AXIS_MORRIS && given > 1; k++)
        if (sp_map_get(y, keys[k]))
            return sp_fail(c, STUDY_ESCHEMA, sp_map_get(y, keys[k]),
                           "a %s design stands alone under sweep: (job i is design row i); "
                           "remove the other designs", keys[k]);
    /* in table order, whatever the file's: the digits of the job index */
    for (size_t k = 0; k < nk; k++) {
        const ynode *part = sp_map_get(y, keys[k]);
        if (part && (rc = axis_kinds[k].expand(c, part, (study_axis_kind)k)) != 0)
            return rc;
        if (k == STUDY_AXIS_GRID)
            s->ngrid = s->nswept;
    }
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
    size_t K = s->nswept, nj = 1;
    size_t *idx = NULL, *order = NULL;
    int rc = 0;
    const ynode *where = c->sweep_node;

    /* the job count: the product of the digits' radices, within the limits */
    for (size_t k = 0; k < K; k++) {
        if (!starts_digit(s, k))
            continue;
        if (s->axes[k].n > (size_t)STUDY_JOBS_HARD_LIMIT / nj)
            return sp_fail(c, STUDY_ELIMIT, where, "expands to more than the hard limit of %ld jobs",
                           STUDY_JOBS_HARD_LIMIT);
        nj *= s->axes[k].n;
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

    /* the job table and its swept values: two blocks for all jobs */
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

    /* every job: the base, its swept values, finalized (ids padded to sort) */
    int width = 3;
    for (size_t t = nj; t >= 1000; t /= 10)
        width++;
    for (size_t j = 0; j < nj; j++) {
        study_job *job = &s->jobs[j];
        char msg[256];
        size_t rem = j;
        /* j's digits, the last fastest; the axes of a point design share one */
        for (size_t k = K; k-- > 0;) {
            if (k + 1 < K && !starts_digit(s, k + 1)) {
                idx[k] = idx[k + 1];
                continue;
            }
            idx[k] = rem % s->axes[k].n;
            rem /= s->axes[k].n;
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

