/* fig_options.c - a figure's options checked against its study: the
 * options every kind shares (fig_parse_spec), the helpers for select, model,
 * x and y, and each kind's own check (the fig_check_* of FIG_KINDS).  Errors
 * have the study parser's form FILE:LINE:COL: key 'KEY': MESSAGE. */
#include "out/fig_impl.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

/* Options each kind accepts, NULL-terminated (title is the parser's). */
#define RUN_OPTS "select", "model", "width", "height", "scale", "t_max"
const char *const fig_opts_runs[] = {RUN_OPTS, NULL};
const char *const fig_opts_overlay[] = {RUN_OPTS, "y", NULL};
const char *const fig_opts_metric[] = {"select", "model", "width", "height", "scale",
                                       "x", "y", "reference", NULL};
const char *const fig_opts_sens[] = {"select", "model", "width", "height", "scale", "x", "y", NULL};
const char *const fig_opts_curves[] = {"which", "width", "height", "scale", NULL};
const char *const fig_opts_fit[] = {"model", "width", "height", "scale", NULL};
/* sobol, sobol-convergence, morris (issue 13) */
const char *const fig_opts_gsa[] = {"model", "width", "height", "scale", "y", NULL};

/* The figure metrics: the columns of sim.h's SIM_METRICS with an axis
 * label, those read off the solution first, then the settings echoed
 * (pulse_width), the order the option messages list them in. */
static size_t figure_metrics(const metric_info **out)
{
    size_t n = 0;
    for (int pass = 0; pass < 2; pass++)
        for (size_t i = 0; i < SIM_NMETRICS; i++) {
            const metric_info *c = &sim_metric_table[i];
            if (c->label && (c->source == SIM_SRC_RUN) == (pass == 0))
                out[n++] = c;
        }
    return n;
}

static const metric_info *metric_find(const char *name)
{
    int i = sim_metric_find(name);
    return i >= 0 && sim_metric_table[i].label ? &sim_metric_table[i] : NULL;
}

/* Trajectory columns by name (overlay y). */
static int column_find(const char *name)
{
    for (int c = 1; c < TRJ_NCOL; c++)
        if (!strcmp(trj_columns[c], name))
            return c;
    return -1;
}

/* ---- option helpers --------------------------------------------------------- */

static int opt_fail(const vctx *v, const study_opt *o, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static int opt_fail(const vctx *v, const study_opt *o, const char *fmt, ...)
{
    char msg[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    if (o)
        study_errorf(v->err, v->errlen, v->s->path, o->line, o->col, o->path, "%s", msg);
    else {
        char key[64];
        snprintf(key, sizeof key, "outputs.figures[%d]", (int)(v->f - v->s->figures));
        study_errorf(v->err, v->errlen, v->s->path, v->f->line, v->f->col, key, "%s", msg);
    }
    return FIG_EOPTION;
}

static int swept_index(const study *s, const char *path)
{
    for (size_t k = 0; k < s->nswept; k++)
        if (!strcmp(s->swept_paths[k], path))
            return (int)k;
    return -1;
}

static void swept_list(const study *s, char *out, size_t len)
{
    size_t u = 0;
    out[0] = 0;
    for (size_t k = 0; k < s->nswept && u < len; k++)
        u += (size_t)snprintf(out + u, len - u, "%s%s", k ? ", " : "", s->swept_paths[k]);
    if (!s->nswept)
        snprintf(out, len, "none: the study has no sweep");
}

/* A scalar option as a number in [lo, hi]; absent: keep *v. */
static int opt_number(const vctx *v, const char *key, double lo, double hi, double *out)
{
    const study_opt *o = study_figure_opt(v->f, key);
    double x;
    if (!o)
        return 0;
    if (o->type != STUDY_OPT_SCALAR || study_opt_number(o, &x) < 0)
        return opt_fail(v, o, "expected a number");
    if (!(x >= lo && x <= hi))
        return opt_fail(v, o, "%g is out of range [%g, %g]", x, lo, hi);
    *out = x;
    return 0;
}

/* A scalar word option; absent: *out = NULL. */
static int opt_word(const vctx *v, const char *key, const char *const *allowed,
                    const char **out)
{
    const study_opt *o = study_figure_opt(v->f, key);
    *out = NULL;
    if (!o)
        return 0;
    if (o->type != STUDY_OPT_SCALAR)
        return opt_fail(v, o, "expected a word");
    for (size_t i = 0; allowed[i]; i++)
        if (!strcmp(o->text, allowed[i])) {
            *out = allowed[i];
            return 0;
        }
    char list[256];
    size_t u = 0;
    list[0] = 0;
    for (size_t i = 0; allowed[i] && u < sizeof list; i++)
        u += (size_t)snprintf(list + u, sizeof list - u, "%s%s", i ? ", " : "", allowed[i]);
    return opt_fail(v, o, "'%s' is not one of %s", o->text, list);
}

/* model: mask of models; default the study's. */
static int opt_models(const vctx *v, unsigned *mask)
{
    const study_opt *o = study_figure_opt(v->f, "model");
    *mask = v->s->models;
    if (!o)
        return 0;
    size_t n = o->type == STUDY_OPT_LIST ? o->n : 1;
    const char *names = sim_model_list();
    if (o->type == STUDY_OPT_MAP || n == 0)
        return opt_fail(v, o, "expected %s, both or a list of them", names);
    unsigned m = 0;
    for (size_t i = 0; i < n; i++) {
        const study_opt *it = o->type == STUDY_OPT_LIST ? &o->items[i] : o;
        unsigned one;
        if (it->type != STUDY_OPT_SCALAR)
            return opt_fail(v, it, "expected %s or both", names);
        if (!(one = sim_models_parse(it->text)))
            return opt_fail(v, it, "'%s' is not %s or both", it->text, names);
        m |= one;
    }
    unsigned missing = m & ~v->s->models;
    for (int k = 0; k < SIM_NMODELS; k++)
        if (missing & SIM_MASK(k))
            return opt_fail(v, o, "the study does not run the %s model", sim_model_names[k]);
    *mask = m;
    return 0;
}

/* A swept path option (x). */
static int opt_swept(const vctx *v, const char *key, int required, int *index)
{
    const study_opt *o = study_figure_opt(v->f, key);
    char list[512];
    *index = -1;
    if (!o) {
        if (required)
            return opt_fail(v, NULL, "kind '%s' needs '%s: PATH', a swept path", v->f->kind, key);
        return 0;
    }
    if (o->type != STUDY_OPT_SCALAR)
        return opt_fail(v, o, "expected a swept path");
    if ((*index = swept_index(v->s, o->text)) < 0) {
        swept_list(v->s, list, sizeof list);
        return opt_fail(v, o, "'%s' is not swept in this study (swept: %s)", o->text, list);
    }
    return 0;
}

/* Does a scalar select value match job's swept value k? */
static int value_matches(const study_opt *o, const study_job *j, size_t k)
{
    double x, y = j->swept_value[k];
    if (!o->quoted && study_opt_number(o, &x) == 0 && !isnan(y))
        return fabs(x - y) <= 1e-9 * fmax(fabs(x), fabs(y)) + 1e-15;
    return !strcmp(o->text, j->swept_text[k]);
}

/* Check the select option's form; NULL sel when absent. */
static int check_select(const vctx *v, const study_opt **sel)
{
    const study_opt *o = study_figure_opt(v->f, "select");
    char list[512];
    *sel = o;
    if (!o)
        return 0;
    if (o->type != STUDY_OPT_MAP)
        return opt_fail(v, o, "expected a mapping {PATH: VALUE, ...}");
    for (size_t i = 0; i < o->n; i++) {
        const study_opt *e = &o->items[i];
        if (swept_index(v->s, e->key) < 0) {
            swept_list(v->s, list, sizeof list);
            return opt_fail(v, e, "'%s' is not swept in this study (swept: %s)", e->key, list);
        }
        if (e->type == STUDY_OPT_MAP || (e->type == STUDY_OPT_LIST && e->n == 0))
            return opt_fail(v, e, "expected a value or a non-empty list of values");
        for (size_t q = 0; e->type == STUDY_OPT_LIST && q < e->n; q++)
            if (e->items[q].type != STUDY_OPT_SCALAR)
                return opt_fail(v, &e->items[q], "expected a value");
    }
    return 0;
}

int fig_job_selected(const study *s, const study_opt *sel, const study_job *j)
{
    if (!sel)
        return 1;
    for (size_t i = 0; i < sel->n; i++) {
        const study_opt *e = &sel->items[i];
        size_t k = (size_t)swept_index(s, e->key);
        int ok = 0;
        if (e->type == STUDY_OPT_SCALAR)
            ok = value_matches(e, j, k);
        for (size_t q = 0; e->type == STUDY_OPT_LIST && q < e->n && !ok; q++)
            ok = value_matches(&e->items[q], j, k);
        if (!ok)
            return 0;
    }
    return 1;
}

static int parse_y_metrics(const vctx *v, fig_spec *sp, int required)
{
    const study_opt *o = study_figure_opt(v->f, "y");
    char list[512];
    size_t u = 0;
    const metric_info *all[SIM_NMETRICS];
    size_t nall = figure_metrics(all);
    list[0] = 0;
    for (size_t i = 0; i < nall && u < sizeof list; i++)
        u += (size_t)snprintf(list + u, sizeof list - u, "%s%s", i ? ", " : "", all[i]->name);
    sp->ny = 0;
    if (!o) {
        if (required)
            return opt_fail(v, NULL, "kind '%s' needs 'y: METRIC' (one of %s)", v->f->kind, list);
        return 0;
    }
    size_t n = o->type == STUDY_OPT_LIST ? o->n : 1;
    if (o->type == STUDY_OPT_MAP || n == 0 || n > 6)
        return opt_fail(v, o, "expected a metric or a list of 1 to 6 metrics");
    for (size_t i = 0; i < n; i++) {
        const study_opt *it = o->type == STUDY_OPT_LIST ? &o->items[i] : o;
        const metric_info *mi;
        if (it->type != STUDY_OPT_SCALAR || !(mi = metric_find(it->text)))
            return opt_fail(v, it, "'%s' is not a metric (one of %s)",
                            it->type == STUDY_OPT_SCALAR ? it->text : "?", list);
        sp->y[sp->ny++] = mi;
    }
    return 0;
}

/* select and model: the options of every kind that draws runs. */
static int check_select_models(const vctx *v, fig_spec *sp)
{
    int rc;
    if ((rc = check_select(v, &sp->select)) < 0 || (rc = opt_models(v, &sp->models)) < 0)
        return rc;
    return 0;
}

/* The selection against the jobs: something must be left; *njobs (when
 * not NULL) gets how many. */
static int check_selection(const vctx *v, const fig_spec *sp, size_t *njobs)
{
    const study *s = v->s;
    size_t n = 0;
    for (size_t j = 0; j < s->njobs; j++)
        n += (size_t)fig_job_selected(s, sp->select, &s->jobs[j]);
    if (!n)
        return opt_fail(v, sp->select, "selects no job of the study");
    if (njobs)
        *njobs = n;
    return 0;
}

/* trajectory, velocity, phase, force, activation: runs, nothing else. */
int fig_check_runs(const vctx *v, fig_spec *sp)
{
    int rc = check_select_models(v, sp);
    return rc < 0 ? rc : check_selection(v, sp, NULL);
}

int fig_check_overlay(const vctx *v, fig_spec *sp)
{
    int rc;
    if ((rc = check_select_models(v, sp)) < 0)
        return rc;
    const study_opt *o = study_figure_opt(v->f, "y");
    if (!o)
        return opt_fail(v, NULL, "kind 'overlay' needs 'y: COLUMN' (theta, dtheta, Ft1, ...)");
    if (o->type != STUDY_OPT_SCALAR || (sp->ycol = column_find(o->text)) < 0)
        return opt_fail(v, o, "'%s' is not a trajectory column (theta, dtheta, lm1, dlm1, lm2, "
                              "dlm2, Ft1, Ft2, a1, a2, n1, n2, Fact1, Fact2, Fpe1, Fpe2)",
                        o->type == STUDY_OPT_SCALAR ? o->text : "?");
    return check_selection(v, sp, NULL);
}

int fig_check_four(const vctx *v, fig_spec *sp)
{
    size_t njobs;
    int rc;
    if ((rc = check_select_models(v, sp)) < 0 || (rc = check_selection(v, sp, &njobs)) < 0)
        return rc;
    int nm = fig_model_count(sp->models);
    if (njobs != 1 || nm != 1)
        return opt_fail(v, sp->select ? sp->select : study_figure_opt(v->f, "model"),
                        "four-panel draws one run: select and model leave %zu job(s) x %d "
                        "model(s)", njobs, nm);
    return 0;
}

int fig_check_glissade(const vctx *v, fig_spec *sp)
{
    int rc;
    if ((rc = check_select_models(v, sp)) < 0)
        return rc;
    /* its two panels sort the runs by which error is swept */
    int swept = 0;
    for (size_t k = 0; k < v->s->nswept; k++)
        swept |= !strcmp(v->s->swept_paths[k], "input.width_error") ||
                 !strcmp(v->s->swept_paths[k], "input.height_error");
    if (!swept)
        return opt_fail(v, NULL, "kind 'glissade' needs input.width_error or "
                                 "input.height_error swept");
    return check_selection(v, sp, NULL);
}

/* metric, sensitivity: one run per x value and model, so the other swept
 * axes must be fixed by the selection. */
static int check_unique_x(const vctx *v, const fig_spec *sp)
{
    const study *s = v->s;
    for (size_t a = 0; a < s->njobs; a++) {
        if (!fig_job_selected(s, sp->select, &s->jobs[a]))
            continue;
        for (size_t b = a + 1; b < s->njobs; b++)
            if (fig_job_selected(s, sp->select, &s->jobs[b]) &&
                !strcmp(s->jobs[a].swept_text[sp->xaxis], s->jobs[b].swept_text[sp->xaxis]))
                return opt_fail(v, study_figure_opt(v->f, "x"),
                                "jobs %s and %s have the same %s: fix the other swept "
                                "settings with select",
                                s->jobs[a].id, s->jobs[b].id, s->swept_paths[sp->xaxis]);
    }
    return 0;
}

/* metric, sensitivity: the runs, x (a swept path) and y (metrics). */
static int check_x_y(const vctx *v, fig_spec *sp, int y_required)
{
    int rc;
    if ((rc = check_select_models(v, sp)) < 0 || (rc = opt_swept(v, "x", 1, &sp->xaxis)) < 0 ||
        (rc = parse_y_metrics(v, sp, y_required)) < 0)
        return rc;
    return 0;
}

int fig_check_metric(const vctx *v, fig_spec *sp)
{
    const study *s = v->s;
    int rc;
    if ((rc = check_x_y(v, sp, 1)) < 0)
        return rc;
    static const char *const refs[] = {"main-sequence", "none", NULL};
    const char *r;
    if ((rc = opt_word(v, "reference", refs, &r)) < 0)
        return rc;
    sp->reference = r && !strcmp(r, "main-sequence");
    if (sp->reference && strcmp(s->swept_paths[sp->xaxis], "input.amplitude"))
        return opt_fail(v, study_figure_opt(v->f, "reference"),
                        "reference main-sequence needs x: input.amplitude");
    /* a metric is plotted against numbers: words (matched, thesis) have no place */
    for (size_t j = 0; j < s->njobs; j++)
        if (isnan(s->jobs[j].swept_value[sp->xaxis]) &&
            fig_job_selected(s, sp->select, &s->jobs[j]))
            return opt_fail(v, study_figure_opt(v->f, "x"),
                            "x: %s takes the word '%s' in job %s: a metric needs numbers "
                            "(select the numeric jobs)",
                            s->swept_paths[sp->xaxis], s->jobs[j].swept_text[sp->xaxis],
                            s->jobs[j].id);
    if ((rc = check_selection(v, sp, NULL)) < 0)
        return rc;
    return check_unique_x(v, sp);
}

int fig_check_sens(const vctx *v, fig_spec *sp)
{
    const study *s = v->s;
    int rc;
    if ((rc = check_x_y(v, sp, 0)) < 0)
        return rc;
    if (sp->ny == 0) {
        sp->y[0] = metric_find("peak_velocity");
        sp->y[1] = metric_find("duration");
        sp->y[2] = metric_find("overshoot");
        sp->ny = 3;
    }
    if ((rc = check_selection(v, sp, NULL)) < 0 || (rc = check_unique_x(v, sp)) < 0)
        return rc;
    for (size_t a = 0; a < s->njobs; a++)
        if (fig_job_selected(s, sp->select, &s->jobs[a]) &&
            !(s->jobs[a].swept_value[sp->xaxis] > 0))
            return opt_fail(v, study_figure_opt(v->f, "x"),
                            "sensitivity needs positive values of %s (job %s: %s)",
                            s->swept_paths[sp->xaxis], s->jobs[a].id,
                            s->jobs[a].swept_text[sp->xaxis]);
    return 0;
}

/* ---- the global sensitivity figures (issue 13): sobol, sobol-convergence,
 * morris.  The study's design must be the figure's; y: metrics of its
 * analysis (default all of them, in its order); model: as elsewhere. */
static int check_gsa(const vctx *v, fig_spec *sp, study_axis_kind method)
{
    const study_sens *se = v->s->sens;
    int rc;
    if (!se || se->method != method)
        return opt_fail(v, NULL, "kind '%s' needs a study with 'sweep: %s:'", v->f->kind,
                        method == STUDY_AXIS_SOBOL ? "sobol" : "morris");
    if ((rc = opt_models(v, &sp->models)) < 0 || (rc = parse_y_metrics(v, sp, 0)) < 0)
        return rc;
    for (size_t i = 0; i < sp->ny; i++) {
        size_t k = 0;
        while (k < se->nmetrics && &sim_metric_table[se->metric[k]] != sp->y[i])
            k++;
        if (k == se->nmetrics)
            return opt_fail(v, study_figure_opt(v->f, "y"),
                            "'%s' is not one of the analysis's metrics (analysis.metrics)",
                            sp->y[i]->name);
    }
    if (sp->ny == 0)
        for (size_t k = 0; k < se->nmetrics && sp->ny < 6; k++)
            if (sim_metric_table[se->metric[k]].label)
                sp->y[sp->ny++] = &sim_metric_table[se->metric[k]];
    if (sp->ny == 0)
        return opt_fail(v, NULL, "the analysis has no metric a figure can show: give y");
    return 0;
}

int fig_check_sobol(const vctx *v, fig_spec *sp)
{
    return check_gsa(v, sp, STUDY_AXIS_SOBOL);
}

int fig_check_morris(const vctx *v, fig_spec *sp)
{
    return check_gsa(v, sp, STUDY_AXIS_MORRIS);
}

int fig_check_curves(const vctx *v, fig_spec *sp)
{
    static const char *const which[] = {"force-length", "force-velocity", "tendon", "passive",
                                        NULL};
    int rc;
    if ((rc = opt_word(v, "which", which, &sp->which)) < 0)
        return rc;
    if (!sp->which)
        return opt_fail(v, NULL, "kind 'curves' needs 'which: force-length|force-velocity|"
                                 "tendon|passive'");
    return 0;
}

/* "a, b, c" of n names into buf (cut with "..." when it does not fit). */
static const char *name_list(const char **names, size_t n, char *buf, size_t len)
{
    size_t used = 0;
    buf[0] = '\0';
    for (size_t i = 0; i < n; i++) {
        int k = snprintf(buf + used, len - used, "%s%s", i ? ", " : "", names[i]);
        if (k < 0 || (size_t)k >= len - used) {
            snprintf(buf + (len > 4 ? len - 4 : 0), len > 4 ? 4 : len, "...");
            break;
        }
        used += (size_t)k;
    }
    return buf;
}

/* The options every kind shares, then the kind's own check. */
/* fit-overlay, fit-main-sequence, fit-params: a fit study's models. */
int fig_check_fit(const vctx *v, fig_spec *sp)
{
    if (!v->s->fit)
        return opt_fail(v, NULL, "kind '%s' draws the fits of a study with a fit: section",
                        v->f->kind);
    return check_select_models(v, sp);
}

int fig_parse_spec(const study *s, const study_figure *f, fig_spec *sp, char *err,
                      size_t errlen)
{
    vctx v = {s, f, err, errlen};
    int rc;
    memset(sp, 0, sizeof *sp);
    sp->width = sp->height = sp->scale = sp->t_max = FIG_NAN;
    sp->xaxis = -1;
    if (!(sp->kind = fig_kind_find(f->kind))) {
        const char *names[64];
        char near[256];
        for (size_t k = 0; k < fig_nkinds && k < 64; k++)
            names[k] = fig_kinds[k].name;
        size_t nk = fig_nkinds < 64 ? fig_nkinds : 64;
        prm_suggest_from(f->kind, names, nk, near, sizeof near);
        if (!near[0]) /* nothing close: say what there is */
            return opt_fail(&v, NULL, "unknown figure kind '%s' (kinds: %s)", f->kind,
                            name_list(names, nk, near, sizeof near));
        return opt_fail(&v, NULL, "unknown figure kind '%s' (did you mean %s?)", f->kind, near);
    }
    /* unknown options first, with suggestions */
    const char *const *allowed = sp->kind->options;
    size_t nallowed = 0;
    while (allowed[nallowed])
        nallowed++;
    for (size_t i = 0; i < f->nopts; i++) {
        size_t a = 0;
        while (a < nallowed && strcmp(allowed[a], f->opts[i].key))
            a++;
        if (a == nallowed) {
            char near[256];
            prm_suggest_from(f->opts[i].key, allowed, nallowed, near, sizeof near);
            if (!near[0])
                return opt_fail(&v, &f->opts[i], "unknown option '%s' for kind '%s' (options: %s)",
                                f->opts[i].key, f->kind,
                                name_list((const char **)allowed, nallowed, near, sizeof near));
            return opt_fail(&v, &f->opts[i], "unknown option '%s' for kind '%s' (did you mean %s?)",
                            f->opts[i].key, f->kind, near);
        }
    }
    if ((rc = opt_number(&v, "width", 16, 8000, &sp->width)) < 0 ||
        (rc = opt_number(&v, "height", 16, 8000, &sp->height)) < 0 ||
        (rc = opt_number(&v, "scale", 0.1, 8, &sp->scale)) < 0 ||
        (rc = opt_number(&v, "t_max", 1e-6, 1e6, &sp->t_max)) < 0)
        return rc;
    return sp->kind->check(&v, sp);
}

/* ---- eye3d, plant-schematic, eye3d-animation (issue 15; drawn in fig_eye.c) ---- */

#define EYE_OPTS "select", "model", "width", "height", "t_max", "azimuth", "elevation", "color", \
                 "samples", "inset", "run"
const char *const fig_opts_eye3d[] = {EYE_OPTS, "theta", "time", NULL};
const char *const fig_opts_eye3d_anim[] = {EYE_OPTS, "frames", "start", "duration", "fps", "slowdown",
                                           "strip", NULL};
const char *const fig_opts_schematic[] = {"width", "height", "values", NULL};

/* A true/false option; absent: keep *out. */
static int opt_bool(const vctx *v, const char *key, int *out)
{
    static const char *const tf[] = {"true", "false", NULL};
    const char *w;
    int rc = opt_word(v, key, tf, &w);
    if (rc == 0 && w)
        *out = !strcmp(w, "true");
    return rc;
}

/* An integer option in [lo, hi]; absent: keep *out. */
static int opt_int(const vctx *v, const char *key, int lo, int hi, int *out)
{
    double x = *out;
    int rc = opt_number(v, key, -1e300, 1e300, &x);
    if (rc < 0)
        return rc;
    if (x != floor(x) || x < lo || x > hi)
        return opt_fail(v, study_figure_opt(v->f, key), "%g is not an integer in [%d, %d]", x, lo, hi);
    *out = (int)x;
    return 0;
}

/* The options eye3d and eye3d-animation share: camera, colouring,
 * multisampling, inset, and which runs (run: a job id, or select and
 * model).  runs: whether the figure draws runs (time or animation). */
static int check_eye_common(const vctx *v, fig_spec *sp, int runs)
{
    static const char *const colors[] = {"activation", "force", "none", NULL};
    const study *s = v->s;
    const char *c = NULL;
    int rc;
    sp->eye.az = -50;
    sp->eye.el = 28;
    sp->eye.samples = 4;
    sp->eye.inset = runs;
    sp->eye.color = runs ? FIG_EYE_COLOR_ACTIVATION : FIG_EYE_COLOR_NONE;
    sp->eye.job = -1;
    if ((rc = opt_number(v, "azimuth", -360, 360, &sp->eye.az)) < 0 ||
        (rc = opt_number(v, "elevation", -90, 90, &sp->eye.el)) < 0 ||
        (rc = opt_word(v, "color", colors, &c)) < 0 || (rc = opt_bool(v, "inset", &sp->eye.inset)) < 0)
        return rc;
    const study_opt *so = study_figure_opt(v->f, "samples");
    if ((rc = opt_int(v, "samples", 0, 8, &sp->eye.samples)) < 0)
        return rc;
    if (sp->eye.samples != 0 && sp->eye.samples != 2 && sp->eye.samples != 4 && sp->eye.samples != 8)
        return opt_fail(v, so, "%d: multisampling takes 0, 2, 4 or 8 samples", sp->eye.samples);
    if (c)
        sp->eye.color = !strcmp(c, "activation") ? FIG_EYE_COLOR_ACTIVATION
                        : !strcmp(c, "force")    ? FIG_EYE_COLOR_FORCE
                                                 : FIG_EYE_COLOR_NONE;
    const char *need[] = {"color", "inset", "run", "select", "model", "t_max"};
    for (size_t i = 0; !runs && i < sizeof need / sizeof need[0]; i++) {
        const study_opt *o = study_figure_opt(v->f, need[i]);
        if (o && !(i == 0 && sp->eye.color == FIG_EYE_COLOR_NONE) && !(i == 1 && !sp->eye.inset))
            return opt_fail(v, o, "'%s' needs a run: give 'time: T' (s) to draw the runs at T", need[i]);
    }
    if (!runs)
        return 0;
    if ((rc = check_select_models(v, sp)) < 0)
        return rc;
    const study_opt *ro = study_figure_opt(v->f, "run");
    if (ro) {
        if (sp->select)
            return opt_fail(v, ro, "'run' and 'select' both choose the runs: give one");
        for (size_t j = 0; j < s->njobs && sp->eye.job < 0; j++)
            if (ro->type == STUDY_OPT_SCALAR && !strcmp(ro->text, s->jobs[j].id))
                sp->eye.job = (int)j;
        if (sp->eye.job < 0)
            return opt_fail(v, ro, "'%s' is not a job id of the study (%s .. %s)",
                            ro->type == STUDY_OPT_SCALAR ? ro->text : "?", s->jobs[0].id,
                            s->jobs[s->njobs - 1].id);
    }
    size_t njobs = 1;
    if (sp->eye.job < 0 && (rc = check_selection(v, sp, &njobs)) < 0)
        return rc;
    size_t n = njobs * (size_t)fig_model_count(sp->models);
    if (n > 4)
        return opt_fail(v, sp->select ? sp->select : NULL,
                        "draws the eyes of at most 4 runs side by side: select, run and model leave %zu "
                        "(%zu job(s) x %d model(s))",
                        n, njobs, fig_model_count(sp->models));
    return 0;
}

/* The shortest run end (time.end) of the jobs the figure draws. */
static double eye_t_end(const vctx *v, const fig_spec *sp)
{
    double t = INFINITY;
    for (size_t j = 0; j < v->s->njobs; j++)
        if (sp->eye.job >= 0 ? (int)j == sp->eye.job : fig_job_selected(v->s, sp->select, &v->s->jobs[j]))
            t = fmin(t, v->s->jobs[j].cfg.t_end);
    return t;
}

int fig_check_eye3d(const vctx *v, fig_spec *sp)
{
    const study_opt *to = study_figure_opt(v->f, "time"), *tho = study_figure_opt(v->f, "theta");
    int rc;
    sp->eye.theta = 0;
    sp->eye.time = FIG_NAN;
    if (to && tho)
        return opt_fail(v, tho, "'theta' and 'time' both set the eye position: give one");
    if ((rc = opt_number(v, "theta", -50, 50, &sp->eye.theta)) < 0 ||
        (rc = opt_number(v, "time", 0, 1e6, &sp->eye.time)) < 0 || (rc = check_eye_common(v, sp, to != NULL)) < 0)
        return rc;
    if (to) {
        double te = eye_t_end(v, sp);
        if (sp->eye.time > te)
            return opt_fail(v, to, "%g s is after the end of the runs (time.end %g s)", sp->eye.time, te);
    }
    return 0;
}

int fig_check_eye3d_anim(const vctx *v, fig_spec *sp)
{
    int rc;
    double fps = FIG_NAN, slow = 10;
    sp->eye.frames = 25;
    sp->eye.start = 0;
    sp->eye.duration = 0.1;
    sp->eye.time = FIG_NAN;
    if ((rc = check_eye_common(v, sp, 1)) < 0 || (rc = opt_int(v, "frames", 1, 2000, &sp->eye.frames)) < 0 ||
        (rc = opt_number(v, "start", 0, 1e6, &sp->eye.start)) < 0 ||
        (rc = opt_number(v, "duration", 1e-6, 1e6, &sp->eye.duration)) < 0 ||
        (rc = opt_number(v, "fps", 0.01, 1000, &fps)) < 0 || (rc = opt_number(v, "slowdown", 0.01, 1e4, &slow)) < 0 ||
        (rc = opt_bool(v, "strip", &sp->eye.strip)) < 0)
        return rc;
    const study_opt *fo = study_figure_opt(v->f, "fps"), *so = study_figure_opt(v->f, "slowdown");
    if (fo && so)
        return opt_fail(v, so, "'fps' and 'slowdown' both set the frame rate: give one");
    /* default: played at real time / slowdown, each frame for the time it covers */
    double ms = fo ? 1000.0 / fps : slow * 1000.0 * sp->eye.duration / sp->eye.frames;
    if (!(ms >= 0.5 && ms < 65535.5))
        return opt_fail(v, fo ? fo : so ? so : study_figure_opt(v->f, "frames"),
                        "each frame would be shown %.3g ms: WebP takes 1 to 65535 ms", ms);
    sp->eye.frame_ms = (int)lround(ms);
    double te = eye_t_end(v, sp);
    if (sp->eye.start + sp->eye.duration > te * (1 + 1e-12))
        return opt_fail(v, study_figure_opt(v->f, study_figure_opt(v->f, "duration") ? "duration" : "start"),
                        "start + duration = %g s is after the end of the runs (time.end %g s)",
                        sp->eye.start + sp->eye.duration, te);
    return 0;
}

int fig_check_schematic(const vctx *v, fig_spec *sp)
{
    sp->eye.values = 0;
    return opt_bool(v, "values", &sp->eye.values);
}
