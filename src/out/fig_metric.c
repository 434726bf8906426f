/* fig_metric.c - the kinds that draw metrics against a swept path:
 * metric (with the main-sequence references) and sensitivity. */
#include "out/fig_impl.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static double metric_value(const sim_result *r, const metric_info *mi)
{
    if (r->status != SIM_OK)
        return FIG_NAN;
    return sim_metric_get(&r->m, (size_t)(mi - sim_metric_table));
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
        if (r->runs[i].model == model && fig_job_selected(r->s, sp->select, r->runs[i].job))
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
#define NREF FIG_NREF
typedef fig_refs refs;

void fig_make_refs(fig_refs *q, double lo, double hi)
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
    /* x and every metric in the axes' units (ms for times) */
    double lo = INFINITY, hi = -INFINITY, xf;
    char xlab[128];
    fig_path_label(r->s->swept_paths[sp->xaxis], xlab, sizeof xlab, &xf);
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
        fig_make_refs(q, fmin(lo, 0.5), hi);
    }
    /* a panel per metric: a column of up to three, else two rows */
    int rows = (int)sp->ny, cols = 1;
    if (sp->ny == 4) rows = cols = 2;
    else if (sp->ny > 4) { rows = 2; cols = 3; }
    int w = cols == 1 ? (rows == 1 ? 1200 : 1100) : 1600;
    int h = rows == 1 ? 900 : rows == 2 ? 1200 : 1500;
    if (!(fig = fig_new(sp, rows, cols, w, h)))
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
            fig_model_title(m, mt, sizeof mt);
            snprintf(lab, sizeof lab, "%s model", mt);
            rnd_series *se = rnd_panel_line(p, xy[m].x, &xy[m].y[k * xy[m].n], xy[m].n, 1, lab);
            fig_model_look(se, m, FIG_LOOK_ALL, xy[m].n > 30 ? 2.5 : 4);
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
                 fig_path_short(r->s->swept_paths[sp->xaxis]));
    rc = fig_write_png(r, f, fig, title);
done:
    rc = fig_draw_done(r, f, fig, q, rc);
    for (int m = 0; m < SIM_NMODELS; m++)
        free_xy(&xy[m]);
    return rc;
}

int fig_draw_sens(rctx *r, const study_figure *f, const fig_spec *sp)
{
    series_xy xy[SIM_NMODELS];
    double *coef[SIM_NMODELS] = {NULL};
    rnd_fig *fig = NULL;
    fig_sbuf csv = {0};
    int rc = FIG_ENOMEM;
    memset(xy, 0, sizeof xy);
    /* per model: the runs in x order, ln of each metric, its derivative in ln x */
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
    fig_path_label(r->s->swept_paths[sp->xaxis], xlab, sizeof xlab, &xf);
    /* the CSV first: it is the result, the figure shows it */
    fig_sb_printf(&csv, "model,metric,%s,value,coefficient\n", r->s->swept_paths[sp->xaxis]);
    for (int m = 0; m < SIM_NMODELS; m++)
        for (size_t k = 0; k < sp->ny && (sp->models & SIM_MASK(m)); k++)
            for (size_t i = 0; i < xy[m].n; i++) {
                fig_sb_printf(&csv, "%s,%s,%.9g,", sim_model_names[m], sp->y[k]->name, xy[m].x[i]);
                fig_sb_num(&csv, metric_value(xy[m].run[i]->res, sp->y[k]));
                fig_sb_printf(&csv, ",");
                fig_sb_num(&csv, coef[m][k * xy[m].n + i]);
                fig_sb_printf(&csv, "\n");
            }
    if ((rc = fig_write_csv(r, f, &csv)) < 0)
        goto done;
    /* the CSV keeps the path's own units; the axis shows its label's (ms, %) */
    for (int m = 0; m < SIM_NMODELS; m++)
        for (size_t i = 0; i < xy[m].n; i++)
            xy[m].x[i] *= xf;
    rc = FIG_ENOMEM;
    /* a panel per metric, a line per model */
    int cols = (int)sp->ny;
    int w = cols * 600 > 1800 ? 1800 : cols * 600 < 1000 ? 1000 : cols * 600;
    if (!(fig = fig_new(sp, 1, cols, w, 650)))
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
            fig_model_look(se, m, FIG_LOOK_ALL, 4);
        }
    }
    char title[256];
    if (f->title)
        snprintf(title, sizeof title, "%s", f->title);
    else
        snprintf(title, sizeof title, "Normalized sensitivity to %s",
                 fig_path_short(r->s->swept_paths[sp->xaxis]));
    rc = fig_write_png(r, f, fig, title);
done:
    rc = fig_draw_done(r, f, fig, csv.p, rc);
    for (int m = 0; m < SIM_NMODELS; m++) {
        free(coef[m]);
        free_xy(&xy[m]);
    }
    return rc;
}
