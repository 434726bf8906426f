/* fig_fit.c - the figures of a fit study (issue 14): fit-overlay (each
 * saccade's samples against both models' fitted trajectories, residuals
 * below), fit-main-sequence (peak velocity and duration against amplitude:
 * recording, fits, the empirical curves of spec section 11) and fit-params
 * (the fitted pulse height and width against amplitude). */
#include "out/fig_impl.h"

#include "run/fit_study.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int fig_render_fit(const study *s, const struct fit_study_run *fit, const char *figdir,
                   char *err, size_t errlen)
{
    rnd_ctx *ctx = NULL;
    char why[256], dummy[8];
    if (!err || !errlen) {
        err = dummy;
        errlen = sizeof dummy;
    }
    err[0] = 0;
    if (!s->nfigures)
        return 0;
    if (rnd_ctx_new(&ctx, why, sizeof why) < 0) {
        snprintf(err, errlen, "figures of %s: %s", s->name, why);
        return FIG_ERENDER;
    }
    rctx r = {ctx, s, NULL, 0, NULL, NULL, figdir, err, errlen, {0}, fit, NULL};
    int first = 0;
    for (size_t i = 0; i < s->nfigures; i++) {
        fig_spec sp;
        char msg[1024];
        char *keep = r.err;
        size_t keeplen = r.errlen;
        if (first) { /* the first failure's message is kept */
            r.err = msg;
            r.errlen = sizeof msg;
        }
        int rc = fig_parse_spec(s, &s->figures[i], &sp, r.err, r.errlen);
        if (rc == 0)
            rc = sp.kind->draw(&r, &s->figures[i], &sp);
        r.err = keep;
        r.errlen = keeplen;
        if (rc < 0 && !first)
            first = rc;
    }
    rnd_canvas_release(&r.canvas);
    rnd_ctx_free(ctx);
    return first;
}

/* The row of saccade q and model m, or NULL. */
static const fit_result *fit_row_of(const fit_study_run *f, size_t q, int m)
{
    for (size_t i = 0; i < f->nrows; i++)
        if (f->rows[i].saccade == q && f->rows[i].model == m)
            return &f->res[i];
    return NULL;
}

static int fit_usable(const fit_result *x)
{
    return x && (x->status == FIT_S_OK || x->status == FIT_S_BOUND) && isfinite(x->rms);
}

/* The index of key among the fitted settings, or -1. */
static int fit_key(const fit_study_run *f, const char *key)
{
    for (size_t k = 0; k < f->all.nfree; k++)
        if (!strcmp(f->all.free[k].key, key))
            return (int)k;
    return -1;
}

/* ---- fit-overlay ------------------------------------------------------------- */

/* Per saccade: the samples in ms and deg (the recording's frame), and per
 * model the fitted theta and the residual at the samples. */
typedef struct ov_sac {
    size_t n;
    double *t, *x;
    double *theta[SIM_NMODELS], *res[SIM_NMODELS];
} ov_sac;

int fig_draw_fit_overlay(rctx *r, const study_figure *f, const fig_spec *sp)
{
    const fit_study_run *fr = r->fit;
    size_t ns = fr->ns;
    int cols = ns <= 1 ? 1 : ns <= 4 ? (int)ns : ns <= 9 ? 3 : 4;
    if (ns == 8 || ns == 7)
        cols = 4;
    int srows = (int)((ns + (size_t)cols - 1) / (size_t)cols);
    rnd_fig *fig = NULL;
    int rc = FIG_ENOMEM;
    ov_sac *o = calloc(ns + 1, sizeof *o);
    if (!o)
        goto done;
    if (!(fig = fig_new(sp, 2 * srows, cols, 480 * cols, 560 * srows)))
        goto done;
    for (size_t q = 0; q < ns; q++) {
        const fit_data *d = &fr->data[q];
        const fit_saccade *sq = &fr->sac[q];
        ov_sac *v = &o[q];
        v->n = d->n;
        if (!(v->t = malloc((d->n + 1) * sizeof *v->t)) || !(v->x = malloc((d->n + 1) * sizeof *v->x)))
            goto done;
        for (size_t i = 0; i < d->n; i++) {
            v->t[i] = 1000 * d->t[i];
            v->x[i] = sq->direction * d->x[i];
        }
        int row = 2 * (int)(q / (size_t)cols), col = (int)(q % (size_t)cols);
        rnd_panel *p = rnd_fig_panel(fig, row, col), *pr = rnd_fig_panel(fig, row + 1, col);
        char title[96];
        snprintf(title, sizeof title, "saccade %zu: %+.1f°", q + 1, sq->direction * sq->amplitude);
        rnd_panel_set_title(p, title);
        if (col == 0) {
            rnd_panel_set_ylabel(p, "position (°)");
            rnd_panel_set_ylabel(pr, "fit − data (°)");
        }
        rnd_panel_set_xlabel(pr, "time in window (ms)");
        rnd_series *se = rnd_panel_line(p, v->t, v->x, v->n, 1, q == 0 ? "recording" : NULL);
        rnd_series_set_color(se, RND_GREY);
        rnd_series_set_width(se, 0);
        rnd_series_set_marker(se, RND_MARKER_CIRCLE, 2.0);
        rnd_panel_hline(pr, 0.0, NULL);
        for (int m = 0; m < SIM_NMODELS; m++) {
            const fit_result *x = fit_row_of(fr, q, m);
            if (!(sp->models & SIM_MASK(m)) || !fit_usable(x))
                continue;
            if (!(v->theta[m] = malloc((d->n + 1) * sizeof(double))) ||
                !(v->res[m] = malloc((d->n + 1) * sizeof(double))))
                goto done;
            if (fit_model_at(&fr->all, m, d, x->value, d->t, d->n, v->theta[m]) != 0)
                continue;
            for (size_t i = 0; i < d->n; i++) {
                v->res[m][i] = v->theta[m][i] - d->x[i]; /* in the model's frame */
                v->theta[m][i] *= sq->direction;
            }
            char lab[64], mt[32];
            fig_model_title(m, mt, sizeof mt);
            snprintf(lab, sizeof lab, "%s model", mt);
            se = rnd_panel_line(p, v->t, v->theta[m], d->n, 1, q == 0 ? lab : NULL);
            fig_model_look(se, m, FIG_LOOK_COLOR | FIG_LOOK_DASH, 0);
            se = rnd_panel_line(pr, v->t, v->res[m], d->n, 1, NULL);
            fig_model_look(se, m, FIG_LOOK_COLOR | FIG_LOOK_DASH, 0);
            rnd_series_set_width(se, 1.5);
        }
    }
    char title[256];
    if (f->title)
        snprintf(title, sizeof title, "%s", f->title);
    else
        snprintf(title, sizeof title, "%s: recorded saccades and fitted models%s", r->s->name,
                 fr->nshared ? " (shared plant)" : "");
    rc = fig_write_png(r, f, fig, title);
done:
    rc = fig_draw_done(r, f, fig, NULL, rc);
    for (size_t q = 0; o && q < ns; q++) {
        free(o[q].t);
        free(o[q].x);
        for (int m = 0; m < SIM_NMODELS; m++) {
            free(o[q].theta[m]);
            free(o[q].res[m]);
        }
    }
    free(o);
    return rc;
}

/* ---- fit-main-sequence and fit-params ----------------------------------------- */

/* x (amplitude) and ny columns of y for the recording (model -1) or a
 * model's usable fits. */
typedef struct pts {
    size_t n;
    double x[512], y[4][512];
} pts;

int fig_draw_fit_ms(rctx *r, const study_figure *f, const fig_spec *sp)
{
    const fit_study_run *fr = r->fit;
    rnd_fig *fig = NULL;
    int rc = FIG_ENOMEM;
    pts *pt = calloc(SIM_NMODELS + 1, sizeof *pt);
    fig_refs *q = malloc(sizeof *q);
    if (!pt || !q)
        goto done;
    double hi = 1;
    pts *rec = &pt[SIM_NMODELS];
    for (size_t s = 0; s < fr->ns && s < 512; s++) {
        const fit_saccade *sq = &fr->sac[s];
        hi = fmax(hi, sq->amplitude);
        rec->x[rec->n] = sq->amplitude;
        rec->y[0][rec->n] = sq->peak_velocity;
        rec->y[1][rec->n] = 1000 * sq->duration;
        rec->n++;
        for (int m = 0; m < SIM_NMODELS; m++) {
            const fit_result *x = fit_row_of(fr, s, m);
            if (!(sp->models & SIM_MASK(m)) || !fit_usable(x))
                continue;
            pts *p = &pt[m];
            p->x[p->n] = sq->amplitude;
            p->y[0][p->n] = x->peak_velocity;
            p->y[1][p->n] = 1000 * x->duration;
            p->n++;
        }
    }
    fig_make_refs(q, 0.5, hi * 1.05);
    if (!(fig = fig_new(sp, 1, 2, 1600, 700)))
        goto done;
    for (int k = 0; k < 2; k++) {
        rnd_panel *p = rnd_fig_panel(fig, 0, k);
        rnd_panel_set_xlabel(p, "amplitude (°)");
        rnd_panel_set_ylabel(p, k == 0 ? "peak velocity (°/s)" : "duration (ms)");
        rnd_panel_set_title(p, k == 0 ? "Peak velocity" : "Duration");
        rnd_series *l;
        if (k == 0) {
            rnd_panel_band(p, q->a, q->exp_lo, q->exp_hi, FIG_NREF, 1,
                           "Vmax(1-exp(-A/C)), 684,10 to 700,7");
            l = rnd_panel_line(p, q->a, q->inch_v, FIG_NREF, 1, "Inchingolo 1000A/(18+1.2A)");
            rnd_series_set_color(l, RND_GREY);
            rnd_series_set_dash(l, RND_DASH_DASHDOT);
        } else {
            l = rnd_panel_line(p, q->a, q->bahill, FIG_NREF, 1, "Bahill 2.2A+21");
            rnd_series_set_color(l, RND_GREY);
            rnd_series_set_dash(l, RND_DASH_DASHDOT);
            l = rnd_panel_line(p, q->a, q->baloh, FIG_NREF, 1, "Baloh 20+2.7A");
            rnd_series_set_color(l, RND_GREY);
            rnd_series_set_dash(l, RND_DASH_DOTTED);
        }
        l = rnd_panel_line(p, rec->x, rec->y[k], rec->n, 1,
                           k == 0 ? "recording" : "recording");
        rnd_series_set_color(l, RND_BLACK);
        rnd_series_set_width(l, 0);
        rnd_series_set_marker(l, RND_MARKER_CIRCLE, 6);
        for (int m = 0; m < SIM_NMODELS; m++) {
            if (!(sp->models & SIM_MASK(m)) || !pt[m].n)
                continue;
            char lab[64], mt[32];
            fig_model_title(m, mt, sizeof mt);
            snprintf(lab, sizeof lab, "%s model fit", mt);
            l = rnd_panel_line(p, pt[m].x, pt[m].y[k], pt[m].n, 1, lab);
            fig_model_look(l, m, FIG_LOOK_COLOR | FIG_LOOK_MARKER, 5);
            rnd_series_set_width(l, 0);
        }
    }
    char title[256];
    if (f->title)
        snprintf(title, sizeof title, "%s", f->title);
    else
        snprintf(title, sizeof title, "%s: main sequence, recording and fits", r->s->name);
    rc = fig_write_png(r, f, fig, title);
done:
    rc = fig_draw_done(r, f, fig, q, rc);
    free(pt);
    return rc;
}

int fig_draw_fit_params(rctx *r, const study_figure *f, const fig_spec *sp)
{
    const fit_study_run *fr = r->fit;
    rnd_fig *fig = NULL;
    int rc = FIG_ENOMEM;
    int kh = fit_key(fr, "input.pulse_ag"), kw = fit_key(fr, "input.pulse_width");
    int panels = (kh >= 0) + (kw >= 0);
    if (!panels) {
        snprintf(r->err, r->errlen, "%s: figure %s: neither input.pulse_ag nor "
                 "input.pulse_width is fitted", r->s->path, f->name);
        return FIG_EOPTION;
    }
    pts *pt = calloc(SIM_NMODELS, sizeof *pt);
    if (!pt)
        goto done;
    for (size_t s = 0; s < fr->ns && s < 512; s++)
        for (int m = 0; m < SIM_NMODELS; m++) {
            const fit_result *x = fit_row_of(fr, s, m);
            if (!(sp->models & SIM_MASK(m)) || !fit_usable(x))
                continue;
            pts *p = &pt[m];
            p->x[p->n] = fr->sac[s].amplitude;
            p->y[0][p->n] = kh >= 0 ? x->value[kh] : FIG_NAN;
            p->y[1][p->n] = kw >= 0 ? 1000 * x->value[kw] : FIG_NAN;
            p->n++;
        }
    if (!(fig = fig_new(sp, 1, panels, panels == 2 ? 1600 : 900, 700)))
        goto done;
    int col = 0;
    for (int k = 0; k < 2; k++) {
        if ((k == 0 && kh < 0) || (k == 1 && kw < 0))
            continue;
        rnd_panel *p = rnd_fig_panel(fig, 0, col++);
        rnd_panel_set_xlabel(p, "amplitude (°)");
        rnd_panel_set_ylabel(p, k == 0 ? "pulse height (fraction of maximum firing)"
                                       : "pulse width (ms)");
        rnd_panel_set_title(p, k == 0 ? "Fitted pulse height" : "Fitted pulse width");
        if (k == 0)
            rnd_panel_hline(p, 1.0, "maximum (1)");
        for (int m = 0; m < SIM_NMODELS; m++) {
            if (!(sp->models & SIM_MASK(m)) || !pt[m].n)
                continue;
            char lab[64], mt[32];
            fig_model_title(m, mt, sizeof mt);
            snprintf(lab, sizeof lab, "%s model", mt);
            rnd_series *l = rnd_panel_line(p, pt[m].x, pt[m].y[k], pt[m].n, 1, lab);
            fig_model_look(l, m, FIG_LOOK_COLOR | FIG_LOOK_MARKER, 6);
            rnd_series_set_width(l, 0);
        }
    }
    char title[256];
    if (f->title)
        snprintf(title, sizeof title, "%s", f->title);
    else
        snprintf(title, sizeof title, "%s: fitted control signal against amplitude",
                 r->s->name);
    rc = fig_write_png(r, f, fig, title);
done:
    rc = fig_draw_done(r, f, fig, pt, rc);
    return rc;
}
