/* fig_common.c - what the figure kinds' draw functions share: names and
 * looks (axis labels of swept paths, model titles, the per-model series
 * look), the runs a figure selects and their trajectories, legends and run
 * colours, the canvas and the file writes, the overlaid run lines, and the
 * CSV text buffer (fig_impl.h). */
#include "out/fig_impl.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "util/util.h"

/* ---- names and looks -------------------------------------------------------- */

/* Axis labels for swept paths: nicer words and units, and a display factor. */
void fig_path_label(const char *path, char *out, size_t len, double *factor)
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
void fig_model_title(int m, char *out, size_t len)
{
    snprintf(out, len, "%s", sim_model_names[m]);
    out[0] = (char)toupper((unsigned char)out[0]);
}

/* How many models a mask names. */
int fig_model_count(unsigned mask)
{
    int n = 0;
    for (int m = 0; m < SIM_NMODELS; m++)
        n += !!(mask & SIM_MASK(m));
    return n;
}

/* The look of model m's series, by its index: the palette's colour, and a
 * marker and dash of its own (the first model solid with circles, the
 * second dashed with squares, ...).  what says which of the three to set
 * (FIG_LOOK_*); the marker gets size msize. */
void fig_model_look(rnd_series *se, int m, unsigned what, double msize)
{
    static const rnd_marker markers[] = {RND_MARKER_CIRCLE, RND_MARKER_SQUARE, RND_MARKER_DIAMOND,
                                         RND_MARKER_TRIANGLE};
    static const rnd_dash dashes[] = {RND_DASH_SOLID, RND_DASH_DASHED, RND_DASH_DOTTED,
                                      RND_DASH_DASHDOT};
    if (what & FIG_LOOK_COLOR)
        rnd_series_set_color(se, rnd_palette(m));
    if (what & FIG_LOOK_MARKER)
        rnd_series_set_marker(se, markers[m % 4], msize);
    if (what & FIG_LOOK_DASH)
        rnd_series_set_dash(se, dashes[m % 4]);
}

/* ---- runs, legends, files ---------------------------------------------------- */

/* Selected runs of the figure, in run order; only SIM_OK when ok_only. */
static size_t select_runs(const rctx *r, const fig_spec *sp, size_t *idx, int ok_only)
{
    size_t n = 0;
    for (size_t i = 0; i < r->nruns; i++) {
        const fig_run *u = &r->runs[i];
        if (!(sp->models & SIM_MASK(u->model)) || !fig_job_selected(r->s, sp->select, u->job))
            continue;
        if (ok_only && u->res->status != SIM_OK)
            continue;
        idx[n++] = i;
    }
    return n;
}

/* The trajectory of run i, simulating it again when the runner kept none. */
const trj_traj *fig_run_traj(rctx *r, size_t i)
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
    fig_path_label(s->swept_paths[k], lab, sizeof lab, &f);
    if (isnan(j->swept_value[k]))
        snprintf(out, len, "%s", j->swept_text[k]);
    else if (!strcmp(s->swept_paths[k], "input.width_error") ||
             !strcmp(s->swept_paths[k], "input.height_error"))
        snprintf(out, len, "%+.4g", j->swept_value[k] * f); /* errors: signed */
    else
        snprintf(out, len, "%.4g", j->swept_value[k] * f);
}

/* The short name of a swept path for a legend entry "A 10". */
const char *fig_path_short(const char *path)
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
        fig_path_label(r->s->swept_paths[axes[a]], lab, sizeof lab, &f);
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
                                     fig_path_short(r->s->swept_paths[axes[a]]), v, unit);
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
        fig_path_label(r->s->swept_paths[axes[0]], lab, sizeof lab, &f);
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

rnd_fig *fig_new(const fig_spec *sp, int rows, int cols, int w, int h)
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
int fig_write_file(rctx *r, const char *path, const char *text, size_t len,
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

int fig_write_csv(rctx *r, const study_figure *f, const fig_sbuf *csv)
{
    char path[4096];
    if (csv->oom)
        return FIG_ENOMEM;
    snprintf(path, sizeof path, "%s/%s.csv", r->figdir, f->name);
    return fig_write_file(r, path, csv->p, csv->n, NULL);
}

/* Render fig and write it as <figdir>/<name>.png, titled title. */
int fig_write_png(rctx *r, const study_figure *f, rnd_fig *fig, const char *title)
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
    return fig_write_file(r, path, NULL, 0, &meta);
}

double fig_run_tmax(const fig_spec *sp, const trj_traj *t)
{
    if (!isnan(sp->t_max))
        return sp->t_max;
    return t && t->n ? trj_row(t, t->n - 1)[TRJ_T] : FIG_NAN;
}

/* Lines of column ycol vs xcol for every selected run into p. */
void fig_overlay_lines(rctx *r, const fig_spec *sp, const size_t *idx, size_t n, rnd_panel *p,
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
        const trj_traj *t = fig_run_traj(r, idx[i]);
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
            fig_model_look(se, u->model, FIG_LOOK_DASH, 0);
        if (dash2 != RND_DASH_SOLID)
            rnd_series_set_dash(se, dash2);
        tmax = fmax(tmax, fig_run_tmax(sp, t));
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

/* The end of every draw function: the figure and the index freed, an out
 * of memory said unless something more precise was. */
int fig_draw_done(rctx *r, const study_figure *f, rnd_fig *fig, void *tmp, int rc)
{
    if (rc == FIG_ENOMEM && !r->err[0])
        snprintf(r->err, r->errlen, "figure '%s': out of memory", f->name);
    rnd_fig_free(fig);
    free(tmp);
    return rc;
}

/* The successful runs the figure selects (n of them, malloc'ed). */
size_t *fig_selected_ok(const rctx *r, const fig_spec *sp, size_t *n)
{
    size_t *idx = malloc((r->nruns + 1) * sizeof *idx);
    *n = idx ? select_runs(r, sp, idx, 1) : 0;
    return idx;
}

void fig_sb_printf(fig_sbuf *b, const char *fmt, ...)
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

void fig_sb_num(fig_sbuf *b, double v)
{
    if (isfinite(v)) fig_sb_printf(b, "%.9g", v);
}
