/* figures.c - the figure kinds (see figures.h for the option schema). */
#include "out/figures.h"
#include "out/fig_impl.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "plant/curves.h"
#include "util/util.h"

#define FIG_NAN ((double)NAN)

/* ---- kinds and their options ------------------------------------------- */

/* Options each kind accepts, NULL-terminated (title is the parser's). */
#define RUN_OPTS "select", "model", "width", "height", "scale", "t_max"
const char *const fig_opts_runs[] = {RUN_OPTS, NULL};
const char *const fig_opts_overlay[] = {RUN_OPTS, "y", NULL};
const char *const fig_opts_metric[] = {"select", "model", "width", "height", "scale", "x", "y",
                                          "reference", NULL};
const char *const fig_opts_sens[] = {"select", "model", "width", "height", "scale", "x", "y",
                                        NULL};
const char *const fig_opts_curves[] = {"which", "width", "height", "scale", NULL};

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

static double metric_value(const sim_result *r, const metric_info *mi)
{
    if (r->status != SIM_OK)
        return FIG_NAN;
    return sim_metric_get(&r->m, (size_t)(mi - sim_metric_table));
}

/* Trajectory columns by name, with labels. */
static const char *const col_labels[TRJ_NCOL] = {
    "t - Time (s)", "θ - Position (deg)", "Velocity (deg/s)", "Agonist muscle length (cm)",
    "Agonist muscle velocity (cm/s)", "Antagonist muscle length (cm)",
    "Antagonist muscle velocity (cm/s)", "Agonist tendon force (gt)",
    "Antagonist tendon force (gt)", "Agonist activation", "Antagonist activation",
    "Agonist innervation", "Antagonist innervation", "Agonist active force (gt)",
    "Antagonist active force (gt)", "Agonist passive force (gt)", "Antagonist passive force (gt)"};

static int column_find(const char *name)
{
    for (int c = 1; c < TRJ_NCOL; c++)
        if (!strcmp(trj_columns[c], name))
            return c;
    return -1;
}

/* Axis labels for swept paths: nicer words and units, and a display factor. */
static void path_label(const char *path, char *out, size_t len, double *factor)
{
    *factor = 1;
    if (!strcmp(path, "input.amplitude"))
        snprintf(out, len, "Amplitude (deg)");
    else if (!strcmp(path, "input.pulse_width")) {
        snprintf(out, len, "Pulse width (ms)");
        *factor = 1000;
    } else if (!strcmp(path, "input.width_error")) {
        snprintf(out, len, "Pulse-width error (ms)");
        *factor = 1000;
    } else if (!strcmp(path, "input.height_error")) {
        snprintf(out, len, "Pulse-height error (%%)");
        *factor = 100;
    } else if (!strncmp(path, "params.", 7)) {
        const char *key = strrchr(path, '.') + 1;
        const prm_info *pi = prm_find(key);
        int m = -1;
        char scope[48] = "";
        if (sim_param_key(path, &m) && m >= 0)
            snprintf(scope, sizeof scope, " (%s)", sim_model_names[m]);
        if (pi && pi->unit && *pi->unit && strcmp(pi->unit, "-"))
            snprintf(out, len, "%s%s (%s)", key, scope, pi->unit);
        else
            snprintf(out, len, "%s%s", key, scope);
    } else
        snprintf(out, len, "%s", path);
}

/* Model m's name with a capital, for titles ("Complete model ..."). */
static void model_title(int m, char *out, size_t len)
{
    snprintf(out, len, "%s", sim_model_names[m]);
    out[0] = (char)toupper((unsigned char)out[0]);
}

/* How many models a mask names. */
static int model_count(unsigned mask)
{
    int n = 0;
    for (int m = 0; m < SIM_NMODELS; m++)
        n += !!(mask & SIM_MASK(m));
    return n;
}

/* The look of model m's series, by its index: the palette's colour, and a
 * marker and dash of its own (the first model solid with circles, the
 * second dashed with squares, ...).  what says which of the three to set
 * (LOOK_*); the marker gets size msize. */
enum { LOOK_COLOR = 1, LOOK_MARKER = 2, LOOK_DASH = 4, LOOK_ALL = 7 };
static void model_look(rnd_series *se, int m, unsigned what, double msize)
{
    static const rnd_marker markers[] = {RND_MARKER_CIRCLE, RND_MARKER_SQUARE, RND_MARKER_DIAMOND,
                                         RND_MARKER_TRIANGLE};
    static const rnd_dash dashes[] = {RND_DASH_SOLID, RND_DASH_DASHED, RND_DASH_DOTTED,
                                      RND_DASH_DASHDOT};
    if (what & LOOK_COLOR)
        rnd_series_set_color(se, rnd_palette(m));
    if (what & LOOK_MARKER)
        rnd_series_set_marker(se, markers[m % 4], msize);
    if (what & LOOK_DASH)
        rnd_series_set_dash(se, dashes[m % 4]);
}

/* ---- option helpers ----------------------------------------------------- */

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

static int job_selected(const study *s, const study_opt *sel, const study_job *j)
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
        n += (size_t)job_selected(s, sp->select, &s->jobs[j]);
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
    int nm = model_count(sp->models);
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
        if (!job_selected(s, sp->select, &s->jobs[a]))
            continue;
        for (size_t b = a + 1; b < s->njobs; b++)
            if (job_selected(s, sp->select, &s->jobs[b]) &&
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
        if (isnan(s->jobs[j].swept_value[sp->xaxis]) && job_selected(s, sp->select, &s->jobs[j]))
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
        if (job_selected(s, sp->select, &s->jobs[a]) && !(s->jobs[a].swept_value[sp->xaxis] > 0))
            return opt_fail(v, study_figure_opt(v->f, "x"),
                            "sensitivity needs positive values of %s (job %s: %s)",
                            s->swept_paths[sp->xaxis], s->jobs[a].id,
                            s->jobs[a].swept_text[sp->xaxis]);
    return 0;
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

const fig_kind *fig_kind_find(const char *name)
{
    for (size_t k = 0; k < fig_nkinds; k++)
        if (!strcmp(name, fig_kinds[k].name))
            return &fig_kinds[k];
    return NULL;
}

/* The options every kind shares, then the kind's own check. */
static int parse_spec(const study *s, const study_figure *f, fig_spec *sp, char *err,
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
        prm_suggest_from(f->kind, names, fig_nkinds < 64 ? fig_nkinds : 64, near, sizeof near);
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

int fig_validate(const study *s, char *err, size_t errlen)
{
    fig_spec sp;
    for (size_t i = 0; i < s->nfigures; i++) {
        int rc = parse_spec(s, &s->figures[i], &sp, err, errlen);
        if (rc < 0)
            return rc;
    }
    return 0;
}

int fig_needs_trajectories(const study *s)
{
    for (size_t i = 0; i < s->nfigures; i++) {
        const fig_kind *k = fig_kind_find(s->figures[i].kind);
        if (k && k->needs_trajectories)
            return 1;
    }
    return 0;
}

const char *fig_strerror(int code)
{
    switch (code) {
    case FIG_OK: return "ok";
    case FIG_EOPTION: return "bad figure option";
    case FIG_ENOMEM: return "out of memory";
    case FIG_ERENDER: return "rendering failed";
    case FIG_EIO: return "cannot write a figure file";
    case FIG_ESIM: return "re-simulation failed";
    default: return "unknown figure error";
    }
}

/* ---- rendering helpers ------------------------------------------------- */

/* Selected runs of the figure, in run order; only SIM_OK when ok_only. */
static size_t select_runs(const rctx *r, const fig_spec *sp, size_t *idx, int ok_only)
{
    size_t n = 0;
    for (size_t i = 0; i < r->nruns; i++) {
        const fig_run *u = &r->runs[i];
        if (!(sp->models & SIM_MASK(u->model)) || !job_selected(r->s, sp->select, u->job))
            continue;
        if (ok_only && u->res->status != SIM_OK)
            continue;
        idx[n++] = i;
    }
    return n;
}

/* The trajectory of run i, simulating it again when the runner kept none. */
static const trj_traj *run_traj(rctx *r, size_t i)
{
    if (r->traj[i])
        return r->traj[i];
    trj_traj *t = trj_new(2048);
    sim_result res;
    if (!t)
        return NULL;
    if (sim_run(&r->runs[i].job->cfg, r->runs[i].model, &res, t) != SIM_OK) {
        /* left out of the plots like a failed run, but said */
        fprintf(stderr, "saccade: figures: job %s %s could not be simulated again: %s\n",
                r->runs[i].job->id, sim_model_names[r->runs[i].model], res.message);
        trj_free(t);
        return NULL;
    }
    r->own[i] = t;
    r->traj[i] = t;
    return t;
}

/* Swept axes that differ among the selected runs, and whether models do. */
static size_t varying_axes(const rctx *r, const size_t *idx, size_t n, int *axes, int *models_vary)
{
    size_t na = 0;
    *models_vary = 0;
    for (size_t i = 1; i < n; i++)
        if (r->runs[idx[i]].model != r->runs[idx[0]].model)
            *models_vary = 1;
    for (size_t k = 0; k < r->s->nswept && na < 64; k++) {
        int varies = 0, implied = 0;
        for (size_t i = 1; i < n && !varies; i++)
            varies = strcmp(r->runs[idx[i]].job->swept_text[k], r->runs[idx[0]].job->swept_text[k]);
        /* an axis fixed by one already kept (a zip partner: 10 deg <-> 22 ms)
         * adds nothing to a legend */
        for (size_t a = 0; a < na && varies && !implied; a++) {
            implied = 1;
            for (size_t i = 0; i < n && implied; i++)
                for (size_t q = i + 1; q < n && implied; q++) {
                    const study_job *ji = r->runs[idx[i]].job, *jq = r->runs[idx[q]].job;
                    if (!strcmp(ji->swept_text[axes[a]], jq->swept_text[axes[a]]) &&
                        strcmp(ji->swept_text[k], jq->swept_text[k]))
                        implied = 0;
                }
        }
        if (varies && !implied)
            axes[na++] = (int)k;
    }
    return na;
}

/* A swept value for display (ms for times, % for heights). */
static void value_text(const study *s, const study_job *j, int k, char *out, size_t len)
{
    char lab[128];
    double f;
    path_label(s->swept_paths[k], lab, sizeof lab, &f);
    if (isnan(j->swept_value[k]))
        snprintf(out, len, "%s", j->swept_text[k]);
    else if (!strcmp(s->swept_paths[k], "input.width_error") ||
             !strcmp(s->swept_paths[k], "input.height_error"))
        snprintf(out, len, "%+.4g", j->swept_value[k] * f); /* errors: signed */
    else
        snprintf(out, len, "%.4g", j->swept_value[k] * f);
}

/* The short name of a swept path for a legend entry "A 10". */
static const char *path_short(const char *path)
{
    if (!strcmp(path, "input.amplitude")) return "A";
    if (!strcmp(path, "input.pulse_width")) return "width";
    if (!strcmp(path, "input.width_error")) return "width error";
    if (!strcmp(path, "input.height_error")) return "height error";
    const char *d = strrchr(path, '.');
    return d ? d + 1 : path;
}

/* Legend label of run u given the varying axes; legend title when a single
 * axis names all entries. */
static void run_label(const rctx *r, const fig_run *u, const int *axes, size_t na,
                      int models_vary, char *out, size_t len)
{
    size_t used = 0;
    out[0] = 0;
    for (size_t a = 0; a < na && used < len; a++) {
        char v[64], lab[128];
        double f;
        value_text(r->s, u->job, axes[a], v, sizeof v);
        path_label(r->s->swept_paths[axes[a]], lab, sizeof lab, &f);
        if (na == 1 && !models_vary)
            used += (size_t)snprintf(out + used, len - used, "%s", v);
        else {
            /* unit from the label's parentheses */
            const char *p = strrchr(lab, '(');
            char unit[32] = "";
            if (p && strlen(p) < sizeof unit) {
                snprintf(unit, sizeof unit, " %s", p + 1);
                unit[strlen(unit) - 1] = 0;
            }
            if (!strcmp(unit, " deg"))
                snprintf(unit, sizeof unit, "°");
            used += (size_t)snprintf(out + used, len - used, "%s%s %s%s", a ? ", " : "",
                                     path_short(r->s->swept_paths[axes[a]]), v, unit);
        }
    }
    if (models_vary && used < len)
        snprintf(out + used, len - used, "%s%s", used ? ", " : "", sim_model_names[u->model]);
}

static void legend_title(const rctx *r, const int *axes, size_t na, int models_vary,
                         rnd_panel *p)
{
    if (na == 1 && !models_vary) {
        char lab[128];
        double f;
        path_label(r->s->swept_paths[axes[0]], lab, sizeof lab, &f);
        rnd_panel_set_legend_title(p, lab);
    }
}

/* Colour of the i-th of n runs: ordered colours when one numeric axis
 * varies, else the palette. */
static rnd_color run_color(const rctx *r, const fig_run *u, const int *axes, size_t na,
                           const size_t *idx, size_t n, size_t i)
{
    if (na == 1 && !isnan(u->job->swept_value[axes[0]])) {
        double lo = INFINITY, hi = -INFINITY, x = u->job->swept_value[axes[0]];
        for (size_t q = 0; q < n; q++) {
            double y = r->runs[idx[q]].job->swept_value[axes[0]];
            lo = fmin(lo, y);
            hi = fmax(hi, y);
        }
        /* stop short of viridis' faint yellow end */
        return rnd_colormap(hi > lo ? 0.85 * (x - lo) / (hi - lo) : 0.0);
    }
    if (na == 0)
        return rnd_palette(u->model);
    /* several axes: the palette by distinct job */
    size_t k = 0;
    for (size_t q = 0; q < i; q++)
        if (r->runs[idx[q]].job != u->job &&
            (q == 0 || r->runs[idx[q - 1]].job != r->runs[idx[q]].job))
            k++;
    return rnd_palette((int)k);
}

static rnd_fig *new_fig(const fig_spec *sp, int rows, int cols, int w, int h)
{
    rnd_fig *f = rnd_fig_new(rows, cols);
    if (!f)
        return NULL;
    rnd_fig_set_size(f, !isnan(sp->width) ? (int)sp->width : w,
                     !isnan(sp->height) ? (int)sp->height : h);
    if (!isnan(sp->scale))
        rnd_fig_set_scale(f, sp->scale);
    return f;
}

/* Sink of the PNG encoder: the open output file. */
static int png_to_file(void *user, const void *data, size_t len)
{
    return fwrite(data, 1, len, user) == len ? 0 : -1;
}

/* Write len bytes (an encoder when text is NULL) to path through ut_out, so
 * that a reader never sees part of a file. */
static int write_file(rctx *r, const char *path, const char *text, size_t len,
                      const rnd_png_meta *meta)
{
    ut_out o;
    int rc = 0;
    if (ut_out_open(&o, path) != 0) {
        snprintf(r->err, r->errlen, "%s: cannot write: %s", path, strerror(errno));
        return FIG_EIO;
    }
    if (text ? fwrite(text, 1, len, o.f) != len
             : (rc = rnd_png_write(&r->canvas, meta, NULL, png_to_file, o.f)) < 0) {
        int e = errno;
        ut_out_abort(&o);
        if (rc == RND_ENOMEM || (rc < 0 && rc != RND_EIO)) {
            snprintf(r->err, r->errlen, "%s: %s", path, rnd_strerror(rc));
            return rc == RND_ENOMEM ? FIG_ENOMEM : FIG_ERENDER;
        }
        snprintf(r->err, r->errlen, "%s: cannot write: %s", path, strerror(e));
        errno = e;
        return FIG_EIO;
    }
    if (ut_out_commit(&o) != 0) {
        snprintf(r->err, r->errlen, "%s: cannot write: %s", path, strerror(errno));
        return FIG_EIO;
    }
    return 0;
}

/* Render fig and write it as <figdir>/<name>.png, titled title. */
static int write_fig(rctx *r, const study_figure *f, rnd_fig *fig, const char *title)
{
    char path[4096];
    rnd_png_meta meta = {.title = title, .study = r->s->name, .description = r->s->title};
    snprintf(path, sizeof path, "%s/%s.png", r->figdir, f->name);
    if (title)
        rnd_fig_set_title(fig, title);
    int rc = rnd_fig_render(r->ctx, fig, &r->canvas);
    if (rc < 0) {
        snprintf(r->err, r->errlen, "%s: figure '%s': %s: %s", path, f->name, rnd_strerror(rc),
                 rnd_ctx_errmsg(r->ctx));
        return rc == RND_ENOMEM ? FIG_ENOMEM : FIG_ERENDER;
    }
    return write_file(r, path, NULL, 0, &meta);
}

static double run_tmax(const fig_spec *sp, const trj_traj *t)
{
    if (!isnan(sp->t_max))
        return sp->t_max;
    return t && t->n ? trj_row(t, t->n - 1)[TRJ_T] : FIG_NAN;
}

/* Lines of column ycol vs xcol for every selected run into p. */
static void overlay_lines(rctx *r, const fig_spec *sp, const size_t *idx, size_t n, rnd_panel *p,
                          int xcol, int ycol, rnd_dash dash2, const char *suffix, int labels)
{
    int axes[64], mv;
    size_t na = varying_axes(r, idx, n, axes, &mv);
    double tmax = -INFINITY;
    /* Past two dozen runs a legend entry per run fills the figure (seen: 120
     * runs, a legend over everything): one entry says what the colours mean. */
    int many = labels && n > 24;
    if (many) {
        char lab[256];
        snprintf(lab, sizeof lab, "%zu runs%s", n,
                 na == 1 ? ", dark to light: low to high swept value" : "");
        rnd_series_set_color(rnd_panel_line(p, NULL, NULL, 0, 1, lab), RND_GREY);
        labels = 0;
    }
    for (size_t i = 0; i < n; i++) {
        const fig_run *u = &r->runs[idx[i]];
        const trj_traj *t = run_traj(r, idx[i]);
        char lab[256] = "";
        if (!t)
            continue;
        if (labels) {
            run_label(r, u, axes, na, mv, lab, sizeof lab);
            if (suffix && *suffix) {
                size_t l = strlen(lab);
                snprintf(lab + l, sizeof lab - l, "%s%s", l ? ", " : "", suffix);
            }
            if (!lab[0])
                snprintf(lab, sizeof lab, "%s", sim_model_names[u->model]);
        }
        rnd_series *se = rnd_panel_line(p, &t->data[xcol], &t->data[ycol], t->n, TRJ_NCOL,
                                        lab[0] ? lab : NULL);
        rnd_series_set_color(se, run_color(r, u, axes, na, idx, n, i));
        if (mv) /* models told apart by their dash */
            model_look(se, u->model, LOOK_DASH, 0);
        if (dash2 != RND_DASH_SOLID)
            rnd_series_set_dash(se, dash2);
        tmax = fmax(tmax, run_tmax(sp, t));
    }
    if (labels || many)
        legend_title(r, axes, na, mv, p);
    /* A long legend hides curves wherever it goes inside the plot (seen:
     * the 14 runs of position-vs-Bpm): put it beside the plot instead. */
    if (labels && n > 8)
        rnd_panel_set_legend(p, RND_LEGEND_OUTSIDE);
    if (xcol == TRJ_T && isfinite(tmax))
        rnd_panel_set_xrange(p, 0, tmax);
}

/* ---- the kinds --------------------------------------------------------- */

/* The end of every draw function: the figure and the index freed, an out
 * of memory said unless something more precise was. */
static int draw_done(rctx *r, const study_figure *f, rnd_fig *fig, void *tmp, int rc)
{
    if (rc == FIG_ENOMEM && !r->err[0])
        snprintf(r->err, r->errlen, "figure '%s': out of memory", f->name);
    rnd_fig_free(fig);
    free(tmp);
    return rc;
}

/* The successful runs the figure selects (n of them, malloc'ed). */
static size_t *selected_ok(const rctx *r, const fig_spec *sp, size_t *n)
{
    size_t *idx = malloc((r->nruns + 1) * sizeof *idx);
    *n = idx ? select_runs(r, sp, idx, 1) : 0;
    return idx;
}

/* One quantity against another, every selected run overlaid. */
static int draw_xy(rctx *r, const study_figure *f, const fig_spec *sp, int xc, int yc,
                   const char *title)
{
    size_t n;
    size_t *idx = selected_ok(r, sp, &n);
    rnd_fig *fig = idx ? new_fig(sp, 1, 1, 1200, 900) : NULL;
    if (!fig)
        return draw_done(r, f, fig, idx, FIG_ENOMEM);
    rnd_panel *p = rnd_fig_panel(fig, 0, 0);
    rnd_panel_set_xlabel(p, col_labels[xc]);
    rnd_panel_set_ylabel(p, col_labels[yc]);
    overlay_lines(r, sp, idx, n, p, xc, yc, RND_DASH_SOLID, NULL, 1);
    return draw_done(r, f, fig, idx, write_fig(r, f, fig, f->title ? f->title : title));
}

int fig_draw_trajectory(rctx *r, const study_figure *f, const fig_spec *sp)
{
    return draw_xy(r, f, sp, TRJ_T, TRJ_THETA, "Eye position");
}

int fig_draw_velocity(rctx *r, const study_figure *f, const fig_spec *sp)
{
    return draw_xy(r, f, sp, TRJ_T, TRJ_DTHETA, "Eye velocity");
}

int fig_draw_phase(rctx *r, const study_figure *f, const fig_spec *sp)
{
    return draw_xy(r, f, sp, TRJ_THETA, TRJ_DTHETA, "Phase portrait");
}

int fig_draw_overlay(rctx *r, const study_figure *f, const fig_spec *sp)
{
    return draw_xy(r, f, sp, TRJ_T, sp->ycol, col_labels[sp->ycol]);
}

/* Both muscles of run t into p, agonist blue, antagonist vermillion: the
 * tendon forces (force; the antagonist dashed) with labels lab[0], lab[1],
 * or innervation (thin, dashed) and activation, labels n1, a1, n2, a2. */
static void muscle_lines(rnd_panel *p, const trj_traj *t, int force, const char *const *lab)
{
    static const int fcols[] = {TRJ_FT1, TRJ_FT2}, acols[] = {TRJ_N1, TRJ_A1, TRJ_N2, TRJ_A2};
    int nl = force ? 2 : 4;
    for (int i = 0; i < nl; i++) {
        int col = force ? fcols[i] : acols[i], antagonist = force ? i : i >= 2;
        rnd_series *se = rnd_panel_line(p, &t->data[TRJ_T], &t->data[col], t->n, TRJ_NCOL, lab[i]);
        rnd_series_set_color(se, antagonist ? RND_VERMILLION : RND_BLUE);
        if (!force && i % 2 == 0) /* innervation */
            rnd_series_set_width(se, 1.5);
        if (force ? antagonist : i % 2 == 0)
            rnd_series_set_dash(se, RND_DASH_DASHED);
    }
    if (!force)
        rnd_panel_set_yrange(p, -0.05, 1.1);
}

/* One run: both muscles in one panel, coloured by muscle. */
static void muscles_one(rctx *r, const fig_spec *sp, const size_t *idx, size_t n, rnd_panel *p,
                        int force)
{
    static const char *const flab[] = {"agonist", "antagonist"};
    static const char *const alab[] = {"agonist innervation n1", "agonist activation a1",
                                       "antagonist innervation n2", "antagonist activation a2"};
    const trj_traj *t = n ? run_traj(r, idx[0]) : NULL;
    rnd_panel_set_xlabel(p, col_labels[TRJ_T]);
    rnd_panel_set_ylabel(p, force ? "Tendon force (gt)" : "Innervation n, activation a");
    if (!t)
        return;
    muscle_lines(p, t, force, force ? flab : alab);
    rnd_panel_set_xrange(p, 0, run_tmax(sp, t));
    rnd_panel_set_legend(p, RND_LEGEND_UPPER_RIGHT);
}

/* Tendon forces or innervation and activation: one run in one panel, or
 * every selected run overlaid in a panel per muscle. */
static int draw_muscles(rctx *r, const study_figure *f, const fig_spec *sp, int force)
{
    size_t n;
    size_t *idx = selected_ok(r, sp, &n);
    int two = n > 1;
    rnd_fig *fig = idx ? new_fig(sp, 1, two ? 2 : 1, two ? 1800 : 1200, two ? 750 : 900) : NULL;
    if (!fig)
        return draw_done(r, f, fig, idx, FIG_ENOMEM);
    rnd_panel *p = rnd_fig_panel(fig, 0, 0), *q = two ? rnd_fig_panel(fig, 0, 1) : NULL;
    const char *title = f->title ? f->title
                        : force  ? "Tendon forces"
                                 : "Innervation and activation";
    if (!two) {
        muscles_one(r, sp, idx, n, p, force);
        return draw_done(r, f, fig, idx, write_fig(r, f, fig, title));
    }
    rnd_panel_set_title(p, force ? "Agonist (Ft1)" : "Agonist: a1 solid, n1 dashed");
    rnd_panel_set_title(q, force ? "Antagonist (Ft2)" : "Antagonist: a2 solid, n2 dashed");
    rnd_panel_set_xlabel(p, col_labels[TRJ_T]);
    rnd_panel_set_xlabel(q, col_labels[TRJ_T]);
    rnd_panel_set_ylabel(p, force ? "Tendon force (gt)" : "Activation, innervation");
    rnd_panel_set_ylabel(q, force ? "Tendon force (gt)" : "Activation, innervation");
    overlay_lines(r, sp, idx, n, p, TRJ_T, force ? TRJ_FT1 : TRJ_A1, RND_DASH_SOLID, NULL, 1);
    overlay_lines(r, sp, idx, n, q, TRJ_T, force ? TRJ_FT2 : TRJ_A2, RND_DASH_SOLID, NULL, 1);
    if (!force) {
        overlay_lines(r, sp, idx, n, p, TRJ_T, TRJ_N1, RND_DASH_DOTTED, NULL, 0);
        overlay_lines(r, sp, idx, n, q, TRJ_T, TRJ_N2, RND_DASH_DOTTED, NULL, 0);
    }
    return draw_done(r, f, fig, idx, write_fig(r, f, fig, title));
}

int fig_draw_force(rctx *r, const study_figure *f, const fig_spec *sp)
{
    return draw_muscles(r, f, sp, 1);
}

int fig_draw_activation(rctx *r, const study_figure *f, const fig_spec *sp)
{
    return draw_muscles(r, f, sp, 0);
}

int fig_draw_four(rctx *r, const study_figure *f, const fig_spec *sp)
{
    size_t idx[4];
    size_t n = 0;
    for (size_t i = 0; i < r->nruns && n < 1; i++)
        if ((sp->models & SIM_MASK(r->runs[i].model)) && job_selected(r->s, sp->select, r->runs[i].job))
            idx[n++] = i;
    if (!n) {
        snprintf(r->err, r->errlen, "figure '%s': no run selected", f->name);
        return FIG_EOPTION;
    }
    const fig_run *u = &r->runs[idx[0]];
    const trj_traj *t = u->res->status == SIM_OK ? run_traj(r, idx[0]) : NULL;
    rnd_fig *fig = new_fig(sp, 2, 2, 1600, 1200);
    char title[256];
    if (!fig)
        return FIG_ENOMEM;
    if (f->title)
        snprintf(title, sizeof title, "%s", f->title);
    else {
        char mt[32];
        model_title(u->model, mt, sizeof mt);
        snprintf(title, sizeof title, "%s model simulation - %g deg saccade", mt,
                 u->job->cfg.input.amplitude);
    }
    if (u->res->status != SIM_OK) {
        size_t l = strlen(title);
        snprintf(title + l, sizeof title - l, " (run failed: %s)", u->res->message);
    }
    rnd_panel *p0 = rnd_fig_panel(fig, 0, 0), *p1 = rnd_fig_panel(fig, 0, 1),
              *p2 = rnd_fig_panel(fig, 1, 0), *p3 = rnd_fig_panel(fig, 1, 1);
    rnd_panel_set_title(p0, "Position");
    rnd_panel_set_xlabel(p0, "t - Time (s)");
    rnd_panel_set_ylabel(p0, "θ - Position (deg)");
    rnd_panel_set_title(p1, "Phase portrait");
    rnd_panel_set_xlabel(p1, "θ - Position (deg)");
    rnd_panel_set_ylabel(p1, "Velocity (deg/s)");
    rnd_panel_set_title(p2, "Tendon force");
    rnd_panel_set_xlabel(p2, "t - Time (s)");
    rnd_panel_set_ylabel(p2, "Tendon force (gt)");
    rnd_panel_set_title(p3, "Innervation and activation");
    rnd_panel_set_xlabel(p3, "t - Time (s)");
    rnd_panel_set_ylabel(p3, "n, a (0-1)");
    if (t) {
        const double *T = &t->data[TRJ_T];
        size_t m = t->n;
        double tmax = run_tmax(sp, t);
        rnd_series *se = rnd_panel_line(p0, T, &t->data[TRJ_THETA], m, TRJ_NCOL, NULL);
        rnd_series_set_color(se, RND_BLUE);
        rnd_panel_hline(p0, u->job->cfg.input.amplitude, "target");
        se = rnd_panel_line(p1, &t->data[TRJ_THETA], &t->data[TRJ_DTHETA], m, TRJ_NCOL, NULL);
        rnd_series_set_color(se, RND_BLUE);
        static const char *const flab[] = {"agonist", "antagonist"};
        static const char *const alab[] = {"agonist n1", "agonist a1", "antagonist n2",
                                           "antagonist a2"};
        muscle_lines(p2, t, 1, flab);
        muscle_lines(p3, t, 0, alab);
        rnd_panel_set_xrange(p0, 0, tmax);
        rnd_panel_set_xrange(p2, 0, tmax);
        rnd_panel_set_xrange(p3, 0, tmax);
    }
    int rc = write_fig(r, f, fig, title);
    rnd_fig_free(fig);
    return rc;
}

/* Per model: the selected runs sorted by the x axis value. */
typedef struct series_xy {
    size_t n;
    double *x, *y; /* n each (y: ny blocks of n) */
    const fig_run **run;
} series_xy;

/* qsort_r order of runs by their value of swept axis *axis. */
static int cmp_run_x(const void *a, const void *b, void *axis)
{
    int k = *(const int *)axis;
    const fig_run *ra = *(const fig_run *const *)a, *rb = *(const fig_run *const *)b;
    double xa = ra->job->swept_value[k], xb = rb->job->swept_value[k];
    return (xa > xb) - (xa < xb);
}

static int collect_xy(const rctx *r, const fig_spec *sp, int model, series_xy *o)
{
    memset(o, 0, sizeof *o);
    o->run = malloc((r->nruns + 1) * sizeof *o->run);
    o->x = malloc((r->nruns + 1) * sizeof *o->x);
    o->y = malloc((r->nruns + 1) * (sp->ny + 1) * sizeof *o->y);
    if (!o->run || !o->x || !o->y)
        return FIG_ENOMEM;
    for (size_t i = 0; i < r->nruns; i++)
        if (r->runs[i].model == model && job_selected(r->s, sp->select, r->runs[i].job))
            o->run[o->n++] = &r->runs[i];
    int axis = sp->xaxis;
    qsort_r(o->run, o->n, sizeof *o->run, cmp_run_x, &axis);
    for (size_t i = 0; i < o->n; i++)
        o->x[i] = o->run[i]->job->swept_value[sp->xaxis];
    return 0;
}

static void free_xy(series_xy *o)
{
    free(o->run);
    free(o->x);
    free(o->y);
}

/* Main-sequence references over [lo, hi] of amplitude (spec section 11). */
#define NREF 200
typedef struct refs {
    double a[NREF], inch_v[NREF], exp_lo[NREF], exp_hi[NREF];
    double bahill[NREF], baloh[NREF], inch_d[NREF], skew[NREF];
} refs;

static void make_refs(refs *q, double lo, double hi)
{
    for (int i = 0; i < NREF; i++) {
        double A = lo + (hi - lo) * i / (NREF - 1);
        q->a[i] = A;
        q->inch_v[i] = 1000 * A / (18 + 1.2 * A);
        double e1 = 684 * (1 - exp(-A / 10)), e2 = 700 * (1 - exp(-A / 7));
        q->exp_lo[i] = fmin(e1, e2);
        q->exp_hi[i] = fmax(e1, e2);
        q->bahill[i] = 2.2 * A + 21;
        q->baloh[i] = 20 + 2.7 * A;
        q->inch_d[i] = 1.38 * A + 35.5;
        q->skew[i] = A <= 10 ? 0.45 : A >= 50 ? 0.2 : 0.45 - 0.25 * (A - 10) / 40;
    }
}

int fig_draw_metric(rctx *r, const study_figure *f, const fig_spec *sp)
{
    series_xy xy[SIM_NMODELS];
    refs *q = NULL;
    rnd_fig *fig = NULL;
    int rc = FIG_ENOMEM;
    memset(xy, 0, sizeof xy);
    for (int m = 0; m < SIM_NMODELS; m++)
        if (collect_xy(r, sp, m, &xy[m]) < 0)
            goto done;
    double lo = INFINITY, hi = -INFINITY, xf;
    char xlab[128];
    path_label(r->s->swept_paths[sp->xaxis], xlab, sizeof xlab, &xf);
    for (int m = 0; m < SIM_NMODELS; m++)
        for (size_t i = 0; i < xy[m].n; i++) {
            xy[m].x[i] *= xf;
            lo = fmin(lo, xy[m].x[i]);
            hi = fmax(hi, xy[m].x[i]);
            for (size_t k = 0; k < sp->ny; k++)
                xy[m].y[k * xy[m].n + i] = metric_value(xy[m].run[i]->res, sp->y[k]) *
                                           sp->y[k]->scale;
        }
    if (sp->reference) {
        if (!(q = malloc(sizeof *q)))
            goto done;
        make_refs(q, fmin(lo, 0.5), hi);
    }
    int rows = (int)sp->ny, cols = 1;
    if (sp->ny == 4) rows = cols = 2;
    else if (sp->ny > 4) { rows = 2; cols = 3; }
    int w = cols == 1 ? (rows == 1 ? 1200 : 1100) : 1600;
    int h = rows == 1 ? 900 : rows == 2 ? 1200 : 1500;
    if (!(fig = new_fig(sp, rows, cols, w, h)))
        goto done;
    for (size_t k = 0; k < sp->ny; k++) {
        rnd_panel *p = rnd_fig_panel(fig, (int)k / cols, (int)k % cols);
        rnd_panel_set_xlabel(p, xlab);
        rnd_panel_set_ylabel(p, sp->y[k]->label);
        if (q && !strcmp(sp->y[k]->name, "peak_velocity")) {
            rnd_series *b = rnd_panel_band(p, q->a, q->exp_lo, q->exp_hi, NREF, 1,
                                           "Vmax(1-exp(-A/C)), Vmax,C: 684,10 to 700,7");
            (void)b;
            rnd_series *l = rnd_panel_line(p, q->a, q->inch_v, NREF, 1, "Inchingolo 1000A/(18+1.2A)");
            rnd_series_set_color(l, RND_GREY);
            rnd_series_set_dash(l, RND_DASH_DASHDOT);
        } else if (q && !strcmp(sp->y[k]->name, "duration")) {
            rnd_series *l = rnd_panel_line(p, q->a, q->bahill, NREF, 1, "Bahill 2.2A+21");
            rnd_series_set_color(l, RND_GREY);
            rnd_series_set_dash(l, RND_DASH_DASHDOT);
            l = rnd_panel_line(p, q->a, q->baloh, NREF, 1, "Baloh 20+2.7A");
            rnd_series_set_color(l, RND_GREY);
            rnd_series_set_dash(l, RND_DASH_DOTTED);
            l = rnd_panel_line(p, q->a, q->inch_d, NREF, 1, "Inchingolo 1.38A+35.5");
            rnd_series_set_color(l, RND_BLACK);
            rnd_series_set_dash(l, RND_DASH_LONG);
            rnd_series_set_width(l, 1.5);
        } else if (q && !strcmp(sp->y[k]->name, "skewness")) {
            rnd_series *l = rnd_panel_line(p, q->a, q->skew, NREF, 1, "Collewijn 1988 (0.45 to 0.2)");
            rnd_series_set_color(l, RND_GREY);
            rnd_series_set_dash(l, RND_DASH_DASHDOT);
        }
        for (int m = 0; m < SIM_NMODELS; m++) {
            if (!(sp->models & SIM_MASK(m)) || !xy[m].n)
                continue;
            char lab[64], mt[32];
            model_title(m, mt, sizeof mt);
            snprintf(lab, sizeof lab, "%s model", mt);
            rnd_series *se = rnd_panel_line(p, xy[m].x, &xy[m].y[k * xy[m].n], xy[m].n, 1, lab);
            model_look(se, m, LOOK_ALL, xy[m].n > 30 ? 2.5 : 4);
        }
        if (!strncmp(r->s->swept_paths[sp->xaxis], "params.", 7)) {
            /* mark the Table 4.1 value */
            const prm_info *pi = prm_find(strrchr(r->s->swept_paths[sp->xaxis], '.') + 1);
            if (pi && pi->value >= lo && pi->value <= hi)
                rnd_panel_vline(p, pi->value, "Table 4.1");
        }
    }
    char title[256];
    if (f->title)
        snprintf(title, sizeof title, "%s", f->title);
    else
        snprintf(title, sizeof title, "%s vs %s", sp->y[0]->name,
                 path_short(r->s->swept_paths[sp->xaxis]));
    rc = write_fig(r, f, fig, title);
done:
    if (rc == FIG_ENOMEM)
        snprintf(r->err, r->errlen, "figure '%s': out of memory", f->name);
    rnd_fig_free(fig);
    free(q);
    for (int m = 0; m < SIM_NMODELS; m++)
        free_xy(&xy[m]);
    return rc;
}

/* Growing text buffer for CSVs. */
typedef struct sbuf {
    char *p;
    size_t n, cap;
    int oom;
} sbuf;

static void sb_printf(sbuf *b, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void sb_printf(sbuf *b, const char *fmt, ...)
{
    va_list ap;
    for (;;) {
        if (b->oom)
            return;
        va_start(ap, fmt);
        int k = vsnprintf(b->p ? b->p + b->n : NULL, b->p ? b->cap - b->n : 0, fmt, ap);
        va_end(ap);
        if (k < 0) { b->oom = 1; return; }
        if (b->p && b->n + (size_t)k < b->cap) { b->n += (size_t)k; return; }
        size_t nc = (b->cap + (size_t)k + 1) * 2;
        char *q = realloc(b->p, nc);
        if (!q) { b->oom = 1; return; }
        b->p = q;
        b->cap = nc;
    }
}

static void sb_num(sbuf *b, double v)
{
    if (isfinite(v)) sb_printf(b, "%.9g", v);
}

int fig_draw_sens(rctx *r, const study_figure *f, const fig_spec *sp)
{
    series_xy xy[SIM_NMODELS];
    double *coef[SIM_NMODELS] = {NULL, NULL};
    rnd_fig *fig = NULL;
    sbuf csv = {0};
    int rc = FIG_ENOMEM;
    memset(xy, 0, sizeof xy);
    for (int m = 0; m < SIM_NMODELS; m++) {
        if (collect_xy(r, sp, m, &xy[m]) < 0 ||
            !(coef[m] = malloc((xy[m].n + 1) * sp->ny * sizeof *coef[m])))
            goto done;
        size_t n = xy[m].n;
        for (size_t k = 0; k < sp->ny; k++) {
            double *y = &xy[m].y[k * n], *c = &coef[m][k * n];
            for (size_t i = 0; i < n; i++) {
                double v = metric_value(xy[m].run[i]->res, sp->y[k]);
                y[i] = v > 0 ? log(v) : FIG_NAN;
            }
            for (size_t i = 0; i < n; i++) {
                /* three-point derivative on a non-uniform grid in ln x */
                if (n < 2) { c[i] = FIG_NAN; continue; }
                size_t a = i == 0 ? 0 : i - 1, b = i + 1 < n ? i + 1 : n - 1;
                double la = log(xy[m].x[a]), lb = log(xy[m].x[b]), li = log(xy[m].x[i]);
                if (i == 0 || i == n - 1)
                    c[i] = (y[b] - y[a]) / (lb - la);
                else {
                    double h1 = li - la, h2 = lb - li;
                    c[i] = (-h2 / (h1 * (h1 + h2))) * y[a] + ((h2 - h1) / (h1 * h2)) * y[i] +
                           (h1 / (h2 * (h1 + h2))) * y[b];
                }
            }
        }
    }
    double xf;
    char xlab[128];
    path_label(r->s->swept_paths[sp->xaxis], xlab, sizeof xlab, &xf);
    sb_printf(&csv, "model,metric,%s,value,coefficient\n", r->s->swept_paths[sp->xaxis]);
    for (int m = 0; m < SIM_NMODELS; m++)
        for (size_t k = 0; k < sp->ny && (sp->models & SIM_MASK(m)); k++)
            for (size_t i = 0; i < xy[m].n; i++) {
                sb_printf(&csv, "%s,%s,%.9g,", sim_model_names[m], sp->y[k]->name, xy[m].x[i]);
                sb_num(&csv, metric_value(xy[m].run[i]->res, sp->y[k]));
                sb_printf(&csv, ",");
                sb_num(&csv, coef[m][k * xy[m].n + i]);
                sb_printf(&csv, "\n");
            }
    if (csv.oom)
        goto done;
    char path[4096];
    snprintf(path, sizeof path, "%s/%s.csv", r->figdir, f->name);
    if ((rc = write_file(r, path, csv.p, csv.n, NULL)) < 0)
        goto done;
    /* the CSV keeps the path's own units; the axis shows its label's (ms, %) */
    for (int m = 0; m < SIM_NMODELS; m++)
        for (size_t i = 0; i < xy[m].n; i++)
            xy[m].x[i] *= xf;
    rc = FIG_ENOMEM;
    int cols = (int)sp->ny;
    if (!(fig = new_fig(sp, 1, cols, cols * 600 > 1800 ? 1800 : cols * 600 < 1000 ? 1000 : cols * 600, 650)))
        goto done;
    for (size_t k = 0; k < sp->ny; k++) {
        rnd_panel *p = rnd_fig_panel(fig, 0, (int)k);
        char t[128];
        snprintf(t, sizeof t, "%s", sp->y[k]->name);
        rnd_panel_set_title(p, t);
        rnd_panel_set_xlabel(p, xlab);
        rnd_panel_set_ylabel(p, k == 0 ? "d ln(metric) / d ln(parameter)" : NULL);
        rnd_panel_hline(p, 0, NULL);
        for (int m = 0; m < SIM_NMODELS; m++) {
            if (!(sp->models & SIM_MASK(m)) || !xy[m].n)
                continue;
            rnd_series *se = rnd_panel_line(p, xy[m].x, &coef[m][k * xy[m].n], xy[m].n, 1,
                                            sim_model_names[m]);
            model_look(se, m, LOOK_ALL, 4);
        }
    }
    char title[256];
    if (f->title)
        snprintf(title, sizeof title, "%s", f->title);
    else
        snprintf(title, sizeof title, "Normalized sensitivity to %s",
                 path_short(r->s->swept_paths[sp->xaxis]));
    rc = write_fig(r, f, fig, title);
done:
    if (rc == FIG_ENOMEM)
        snprintf(r->err, r->errlen, "figure '%s': out of memory", f->name);
    rnd_fig_free(fig);
    free(csv.p);
    for (int m = 0; m < SIM_NMODELS; m++) {
        free(coef[m]);
        free_xy(&xy[m]);
    }
    return rc;
}

#define NCURVE 400
int fig_draw_curves(rctx *r, const study_figure *f, const fig_spec *sp)
{
    const prm_values *p = &r->s->jobs[0].cfg.prm[SIM_COMPLETE];
    double *x = malloc(2 * NCURVE * sizeof *x), *y = x ? x + NCURVE : NULL;
    rnd_fig *fig = NULL;
    int rc = FIG_ENOMEM;
    const char *title = f->title, *xl = "", *yl = "";
    if (!x || !(fig = new_fig(sp, 1, 1, 1200, 900)))
        goto done;
    rnd_panel *pa = rnd_fig_panel(fig, 0, 0);
    for (int i = 0; i < NCURVE; i++) {
        double s = (double)i / (NCURVE - 1);
        if (!strcmp(sp->which, "force-length")) {
            x[i] = 2.0 + 5.5 * s;
            y[i] = crv_fl(p, x[i]);
        } else if (!strcmp(sp->which, "force-velocity")) {
            double v = -1 + 2 * s;
            x[i] = crv_vmuscle(p, v);
            y[i] = crv_fv(v);
        } else if (!strcmp(sp->which, "tendon")) {
            x[i] = 0.15 + 0.5 * s;
            y[i] = crv_ft(p, x[i]);
        } else {
            x[i] = 3.5 + 2.0 * s;
            y[i] = crv_fpe(p, x[i]);
        }
    }
    rnd_series *se = rnd_panel_line(pa, x, y, NCURVE, 1, NULL);
    rnd_series_set_color(se, RND_BLUE);
    if (!strcmp(sp->which, "force-length")) {
        xl = "Muscle length lm (cm)";
        yl = "Normalized force Fl";
        if (!title) title = "Force-length relation (Fig. 3.1)";
        rnd_panel_vline(pa, p->lopt, "lopt");
        rnd_series_set_dash(rnd_panel_vline(pa, p->lmp, "lmp (primary)"), RND_DASH_DOTTED);
        rnd_panel_set_yrange(pa, 0, 1.1);
    } else if (!strcmp(sp->which, "force-velocity")) {
        xl = "Muscle velocity (cm/s), lengthening positive";
        yl = "Normalized force Fv";
        if (!title) title = "Force-velocity relation (Fig. 3.2)";
        rnd_panel_hline(pa, 1, NULL);
        rnd_panel_vline(pa, 0, NULL);
    } else if (!strcmp(sp->which, "tendon")) {
        xl = "Tendon length lt (cm)";
        yl = "Tendon force Ft (gt)";
        if (!title) title = "Series tendon elasticity (Fig. 3.4)";
        rnd_panel_vline(pa, p->lts, "lts (slack)");
        rnd_series_set_dash(rnd_panel_vline(pa, p->ltc, "ltc (linear above)"), RND_DASH_DOTTED);
    } else {
        xl = "Muscle length lm (cm)";
        yl = "Passive force Fpe (gt)";
        if (!title) title = "Passive muscle elasticity (Fig. 3.5)";
        rnd_panel_vline(pa, p->lms, "lms (slack)");
        rnd_series_set_dash(rnd_panel_vline(pa, p->lmc, "lmc (linear above)"), RND_DASH_DOTTED);
    }
    rnd_panel_set_xlabel(pa, xl);
    rnd_panel_set_ylabel(pa, yl);
    rnd_panel_set_legend(pa, RND_LEGEND_UPPER_LEFT);
    rc = write_fig(r, f, fig, title);
done:
    if (rc == FIG_ENOMEM)
        snprintf(r->err, r->errlen, "figure '%s': out of memory", f->name);
    rnd_fig_free(fig);
    free(x);
    return rc;
}

int fig_draw_glissade(rctx *r, const study_figure *f, const fig_spec *sp)
{
    size_t *idx = malloc((r->nruns + 1) * 2 * sizeof *idx);
    rnd_fig *fig = NULL;
    sbuf csv = {0};
    int rc = FIG_ENOMEM;
    if (!idx)
        goto done;
    size_t *wi = idx, *hi = idx + r->nruns + 1, nw = 0, nh = 0;
    sb_printf(&csv, "model,kind,error,peak_velocity,amplitude,final_position,glissade,overshoot\n");
    for (size_t i = 0; i < r->nruns; i++) {
        const fig_run *u = &r->runs[i];
        if (!(sp->models & SIM_MASK(u->model)) || !job_selected(r->s, sp->select, u->job))
            continue;
        double we = u->job->cfg.input.width_error, he = u->job->cfg.input.height_error;
        for (int kind = 0; kind < 2; kind++) {
            if (kind == 0 ? he != 0 : we != 0)
                continue;
            if (kind == 0) wi[nw++] = i; else hi[nh++] = i;
            const sim_metrics *m = &u->res->m;
            sb_printf(&csv, "%s,%s,%.6g,", sim_model_names[u->model], kind ? "height_pct" : "width_ms",
                      kind ? he * 100 : we * 1000);
            int ok = u->res->status == SIM_OK;
            sb_num(&csv, ok ? m->peak_velocity : FIG_NAN); sb_printf(&csv, ",");
            sb_num(&csv, ok ? m->amplitude : FIG_NAN); sb_printf(&csv, ",");
            sb_num(&csv, ok ? m->final_position : FIG_NAN); sb_printf(&csv, ",");
            sb_num(&csv, ok ? m->glissade : FIG_NAN); sb_printf(&csv, ",");
            sb_num(&csv, ok ? m->overshoot : FIG_NAN); sb_printf(&csv, "\n");
        }
    }
    if (csv.oom)
        goto done;
    char path[4096];
    snprintf(path, sizeof path, "%s/%s.csv", r->figdir, f->name);
    if ((rc = write_file(r, path, csv.p, csv.n, NULL)) < 0)
        goto done;
    rc = FIG_ENOMEM;
    if (!(fig = new_fig(sp, 1, 2, 1800, 800)))
        goto done;
    for (int kind = 0; kind < 2; kind++) {
        rnd_panel *p = rnd_fig_panel(fig, 0, kind);
        size_t *ix = kind ? hi : wi, n = kind ? nh : nw;
        rnd_panel_set_title(p, kind ? "Pulse-height errors" : "Pulse-width errors");
        rnd_panel_set_xlabel(p, "t - Time (s)");
        rnd_panel_set_ylabel(p, "θ - Position (deg)");
        rnd_panel_set_legend_title(p, kind ? "height error (%), peak vel. (deg/s)"
                                           : "width error (ms), peak vel. (deg/s)");
        double tmax = -INFINITY;
        /* legend in the order of the errors */
        for (size_t q = 1; q < n; q++)
            for (size_t z = q; z > 0; z--) {
                const study_job *ja = r->runs[ix[z - 1]].job, *jb = r->runs[ix[z]].job;
                double ea = kind ? ja->cfg.input.height_error : ja->cfg.input.width_error;
                double eb = kind ? jb->cfg.input.height_error : jb->cfg.input.width_error;
                if (ea <= eb)
                    break;
                size_t tmp = ix[z - 1];
                ix[z - 1] = ix[z];
                ix[z] = tmp;
            }
        for (size_t q = 0; q < n; q++) {
            const fig_run *u = &r->runs[ix[q]];
            if (u->res->status != SIM_OK)
                continue;
            const trj_traj *t = run_traj(r, ix[q]);
            if (!t)
                continue;
            double e = kind ? u->job->cfg.input.height_error * 100
                            : u->job->cfg.input.width_error * 1000;
            char lab[96];
            snprintf(lab, sizeof lab, "%+g, %.0f%s%s", e, u->res->m.peak_velocity,
                     model_count(sp->models) > 1 ? " " : "",
                     model_count(sp->models) > 1 ? sim_model_names[u->model] : "");
            rnd_series *se = rnd_panel_line(p, &t->data[TRJ_T], &t->data[TRJ_THETA], t->n,
                                            TRJ_NCOL, lab);
            /* order of the error -> colour: errors sorted by value in the legend */
            double lo = INFINITY, hh = -INFINITY;
            for (size_t z = 0; z < n; z++) {
                const study_job *j = r->runs[ix[z]].job;
                double ez = kind ? j->cfg.input.height_error : j->cfg.input.width_error;
                lo = fmin(lo, ez);
                hh = fmax(hh, ez);
            }
            double ee = kind ? u->job->cfg.input.height_error : u->job->cfg.input.width_error;
            rnd_series_set_color(se, e == 0 ? RND_BLACK
                                            : rnd_colormap(hh > lo ? 0.85 * (ee - lo) / (hh - lo) : 0));
            if (e == 0)
                rnd_series_set_width(se, 3);
            model_look(se, u->model, LOOK_DASH, 0);
            tmax = fmax(tmax, run_tmax(sp, t));
        }
        if (isfinite(tmax))
            rnd_panel_set_xrange(p, 0, tmax);
        rnd_panel_set_legend(p, RND_LEGEND_LOWER_RIGHT);
    }
    rc = write_fig(r, f, fig, f->title ? f->title : "Glissadic overshoot due to pulse width and height errors");
done:
    if (rc == FIG_ENOMEM)
        snprintf(r->err, r->errlen, "figure '%s': out of memory", f->name);
    rnd_fig_free(fig);
    free(csv.p);
    free(idx);
    return rc;
}

int fig_render_study_ctx(rnd_ctx *ctx, const study *s, const fig_run *runs, size_t nruns,
                         const char *figdir, char *err, size_t errlen)
{
    char dummy[8];
    if (!err || !errlen) {
        err = dummy;
        errlen = sizeof dummy;
    }
    err[0] = 0;
    rctx r = {ctx, s, runs, nruns, NULL, NULL, figdir, err, errlen, {0}};
    int first = 0;
    r.traj = calloc(nruns + 1, sizeof *r.traj);
    r.own = calloc(nruns + 1, sizeof *r.own);
    if (!r.traj || !r.own) {
        snprintf(err, errlen, "figures of %s: out of memory", s->name);
        first = FIG_ENOMEM;
        goto done;
    }
    for (size_t i = 0; i < nruns; i++)
        r.traj[i] = runs[i].traj;
    for (size_t i = 0; i < s->nfigures; i++) {
        const study_figure *f = &s->figures[i];
        fig_spec sp;
        char msg[1024] = "";
        char *keep = r.err;
        size_t keeplen = r.errlen;
        /* later failures must not overwrite the first message */
        if (first) {
            r.err = msg;
            r.errlen = sizeof msg;
        }
        int rc = parse_spec(s, f, &sp, r.err, r.errlen);
        if (rc == 0)
            rc = sp.kind->draw(&r, f, &sp);
        r.err = keep;
        r.errlen = keeplen;
        if (rc < 0 && !first)
            first = rc;
    }
done:
    for (size_t i = 0; r.own && i < nruns; i++)
        trj_free(r.own[i]);
    free(r.own);
    free(r.traj);
    rnd_canvas_release(&r.canvas);
    return first;
}

int fig_render_study(const study *s, const fig_run *runs, size_t nruns, const char *figdir,
                     char *err, size_t errlen)
{
    rnd_ctx *ctx = NULL;
    char why[256];
    if (!s->nfigures)
        return 0;
    if (rnd_ctx_new(&ctx, why, sizeof why) < 0) {
        if (err && errlen)
            snprintf(err, errlen, "figures of %s: %s", s->name, why);
        return FIG_ERENDER;
    }
    int rc = fig_render_study_ctx(ctx, s, runs, nruns, figdir, err, errlen);
    rnd_ctx_free(ctx);
    return rc;
}

/* ---- the kinds ------------------------------------------------------------ */

#define FIG_ROW(name, options, traj, check, draw) {name, options, traj, check, draw},
const fig_kind fig_kinds[] = {FIG_KINDS(FIG_ROW)};
#undef FIG_ROW
const size_t fig_nkinds = sizeof fig_kinds / sizeof fig_kinds[0];

const char *fig_kind_name(size_t i) { return i < fig_nkinds ? fig_kinds[i].name : NULL; }
