/* fig_sens.c - the global sensitivity figures (issue 13), from the
 * analysis of out/sensitivity.h:
 *   sobol              per metric (rows) and model (columns, side by side):
 *                      horizontal bars of S1 and ST with their bootstrap
 *                      whiskers, the parameters sorted by ST (largest on top)
 *   sobol-convergence  ST of the parameters against the base rows N = 64,
 *                      128, .. up to the study's N, from prefixes of the
 *                      same sample (no bootstrap); the six largest by ST
 *   morris             mu* against sigma, a labelled point per parameter
 *                      (render/plot.h's labels never overlap)
 * When the analysis refuses (failed rows, sensitivity.h) the figure is not
 * drawn: said on stderr, the other figures go on. */
#include "out/fig_impl.h"
#include "out/sensitivity.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* A parameter's name on a figure: the path without "params." (a model's
 * own as "KEY (model)"), input.width_error as "width error". */
static void param_name(const char *path, char *out, size_t len)
{
    for (int m = 0; m < SIM_NMODELS; m++) {
        char pre[64];
        snprintf(pre, sizeof pre, "params.%s.", sim_model_names[m]);
        if (!strncmp(path, pre, strlen(pre))) {
            snprintf(out, len, "%s (%s)", path + strlen(pre), sim_model_names[m]);
            return;
        }
    }
    snprintf(out, len, "%s", fig_path_short(path));
}

/* "Peak velocity" of "Peak velocity (deg/s)". */
static void metric_title(const metric_info *mi, char *out, size_t len)
{
    const char *l = mi->label ? mi->label : mi->name;
    const char *p = strstr(l, " (");
    snprintf(out, len, "%.*s", p ? (int)(p - l) : (int)strlen(l), l);
}

/* The table, or NULL when refused (said) or failed (rc set, r->err). */
static sen_table *analysis(rctx *r, const study_figure *f, size_t n_base, size_t bootstrap,
                           int *rc)
{
    sen_table *t = NULL;
    char msg[1024];
    int src = sen_analyze(r->s, r->runs, r->nruns, n_base, bootstrap, &t, msg, sizeof msg);
    *rc = 0;
    if (src == SEN_EREFUSED) {
        fprintf(stderr, "saccade: %s: figure '%s' not drawn: %s\n", r->s->name, f->name, msg);
        sen_table_free(t);
        return NULL;
    }
    if (src != SEN_OK) {
        snprintf(r->err, r->errlen, "figure '%s': %s", f->name, msg);
        *rc = src == SEN_ENOMEM ? FIG_ENOMEM : FIG_ERENDER;
        return NULL;
    }
    return t;
}

/* qsort_r: parameter indices by ST (context), largest first, then index. */
static int cmp_desc(const void *a, const void *b, void *ctx)
{
    const double *v = ctx;
    size_t i = *(const size_t *)a, j = *(const size_t *)b;
    double x = isnan(v[i]) ? -1e300 : v[i], y = isnan(v[j]) ? -1e300 : v[j];
    if (x != y)
        return x < y ? 1 : -1;
    return (i > j) - (i < j);
}

int fig_draw_sobol(rctx *r, const study_figure *f, const fig_spec *sp)
{
    const study_sens *se = r->s->sens;
    size_t D = se->D;
    int rc = 0, cols = fig_model_count(sp->models), rows = (int)sp->ny;
    sen_table *t = analysis(r, f, 0, SIZE_MAX, &rc);
    if (!t)
        return rc;
    rnd_fig *fig = NULL;
    /* per panel: y, S1, ST, whisker x and y (3 points a whisker), order */
    size_t per = 2 * D + 2 * D + 6 * D * 2 + D;
    double *buf = malloc((size_t)(rows * cols) * per * sizeof *buf + 1);
    rc = FIG_ENOMEM;
    if (!buf || !(fig = fig_new(sp, rows, cols, 760 * cols, 120 + 40 * (int)D * rows)))
        goto done;
    /* one x range per metric for both models, so that they compare */
    double rlo[SIM_NMETRICS], rhi[SIM_NMETRICS];
    for (int k = 0; k < rows; k++) {
        rlo[k] = 0, rhi[k] = 0;
        for (int m = 0; m < SIM_NMODELS; m++) {
            int c = (sp->models & SIM_MASK(m)) ? sen_cell(t, m, (int)(sp->y[k] - sim_metric_table)) : -1;
            for (size_t j = 0; c >= 0 && j < D; j++) {
                const sens_sobol_result *sr = t->sobol[c];
                double v[6] = {sr->S1[j], sr->S1_lo[j], sr->S1_hi[j], sr->ST[j], sr->ST_lo[j], sr->ST_hi[j]};
                for (int i = 0; i < 6; i++)
                    if (isfinite(v[i]))
                        rlo[k] = fmin(rlo[k], v[i]), rhi[k] = fmax(rhi[k], v[i]);
            }
        }
    }
    int col = 0;
    for (int m = 0; m < SIM_NMODELS; m++) {
        if (!(sp->models & SIM_MASK(m)))
            continue;
        for (int k = 0; k < rows; k++) {
            int c = sen_cell(t, m, (int)(sp->y[k] - sim_metric_table));
            const sens_sobol_result *sr = t->sobol[c];
            double *b = buf + (size_t)(k * cols + col) * per;
            double *ys1 = b, *yst = b + D, *s1 = b + 2 * D, *st = b + 3 * D;
            double *wx = b + 4 * D, *wy = wx + 6 * D;
            size_t *order = (size_t *)(wy + 6 * D);
            _Static_assert(sizeof(size_t) == sizeof(double), "order shares the buffer");
            for (size_t j = 0; j < D; j++)
                order[j] = j;
            qsort_r(order, D, sizeof *order, cmp_desc, sr->ST);
            rnd_panel *p = rnd_fig_panel(fig, k, col);
            char mt[96], title[160], mname[32];
            metric_title(sp->y[k], mt, sizeof mt);
            fig_model_title(m, mname, sizeof mname);
            snprintf(title, sizeof title, "%s: %s", mname, mt);
            rnd_panel_set_title(p, title);
            rnd_panel_set_xlabel(p, "Sobol index");
            rnd_panel_set_yticks(p, 0);
            rnd_panel_set_grid(p, 1);
            double xmax = 0, xmin = 0;
            /* rank 0 on top: y = D - 1 - rank */
            for (size_t q = 0; q < D; q++) {
                size_t j = order[q];
                double y = (double)(D - 1 - q);
                yst[q] = y + 0.2;
                ys1[q] = y - 0.2;
                st[q] = sr->ST[j];
                s1[q] = sr->S1[j];
                double lo[2] = {sr->ST_lo[j], sr->S1_lo[j]}, hi[2] = {sr->ST_hi[j], sr->S1_hi[j]};
                for (int w = 0; w < 2; w++) {
                    wx[6 * q + 3 * w] = lo[w];
                    wx[6 * q + 3 * w + 1] = hi[w];
                    wx[6 * q + 3 * w + 2] = FIG_NAN;
                    wy[6 * q + 3 * w] = wy[6 * q + 3 * w + 1] = w ? ys1[q] : yst[q];
                    wy[6 * q + 3 * w + 2] = FIG_NAN;
                }
                double top = fmax(fmax(st[q], s1[q]), fmax(hi[0], hi[1]));
                double bot = fmin(fmin(st[q], s1[q]), fmin(lo[0], lo[1]));
                if (isfinite(top))
                    xmax = fmax(xmax, top);
                if (isfinite(bot))
                    xmin = fmin(xmin, bot);
            }
            rnd_series *a = rnd_panel_barh(p, yst, st, D, 1, 0.18, "ST (total)");
            rnd_series_set_color(a, RND_SKYBLUE);
            rnd_series *s = rnd_panel_barh(p, ys1, s1, D, 1, 0.18, "S1 (first order)");
            rnd_series_set_color(s, RND_BLUE);
            rnd_series *wl = rnd_panel_line(p, wx, wy, 6 * D, 1, "95 % interval");
            rnd_series_set_color(wl, RND_BLACK);
            rnd_series_set_width(wl, 1.5);
            /* names right of each parameter's longest whisker */
            for (size_t q = 0; q < D; q++) {
                char name[96];
                param_name(r->s->axes[order[q]].path, name, sizeof name);
                double x = fmax(fmax(st[q], s1[q]), fmax(wx[6 * q + 1], wx[6 * q + 4]));
                rnd_panel_text(p, isfinite(x) ? fmax(x, 0) : 0, (double)(D - 1 - q), name);
            }
            xmin = rlo[k], xmax = rhi[k];
            double span = xmax - xmin > 0 ? xmax - xmin : 1;
            rnd_panel_set_xrange(p, xmin - 0.02 * span, xmax + 0.28 * span);
            rnd_panel_set_yrange(p, -0.6, (double)D - 0.4);
            rnd_panel_set_legend(p, k == 0 ? RND_LEGEND_LOWER_RIGHT : RND_LEGEND_NONE);
        }
        col++;
    }
    rc = fig_write_png(r, f, fig, f->title);
done:
    sen_table_free(t);
    return fig_draw_done(r, f, fig, buf, rc);
}

#define CONV_TOP 6 /* parameters drawn: the largest ST at the study's N */

int fig_draw_sobol_convergence(rctx *r, const study_figure *f, const fig_spec *sp)
{
    const study_sens *se = r->s->sens;
    size_t D = se->D, sizes[32];
    size_t np = sens_sobol_prefixes(se->sobol.N, sizes, 32);
    int rc = 0, cols = fig_model_count(sp->models), rows = (int)sp->ny;
    sen_table **tt = calloc(np, sizeof *tt);
    double *buf = NULL;
    rnd_fig *fig = NULL;
    if (!tt)
        return fig_draw_done(r, f, NULL, NULL, FIG_ENOMEM);
    for (size_t i = 0; i < np; i++)
        if (!(tt[i] = analysis(r, f, sizes[i], 0, &rc)))
            goto done;
    /* per panel: x (log2 N), then ST by parameter and size */
    size_t per = np + D * np;
    rc = FIG_ENOMEM;
    if (!(buf = malloc((size_t)(rows * cols) * per * sizeof *buf + 1)) ||
        !(fig = fig_new(sp, rows, cols, 760 * cols, 140 + 460 * rows)))
        goto done;
    int col = 0;
    for (int m = 0; m < SIM_NMODELS; m++) {
        if (!(sp->models & SIM_MASK(m)))
            continue;
        for (int k = 0; k < rows; k++) {
            int metric = (int)(sp->y[k] - sim_metric_table);
            double *x = buf + (size_t)(k * cols + col) * per, *y = x + np;
            for (size_t i = 0; i < np; i++) {
                x[i] = log2((double)sizes[i]);
                const sens_sobol_result *sr = tt[i]->sobol[sen_cell(tt[i], m, metric)];
                for (size_t j = 0; j < D; j++)
                    y[j * np + i] = sr->ST[j];
            }
            size_t order[SENS_SOBOL_MAX_D];
            double last[SENS_SOBOL_MAX_D];
            for (size_t j = 0; j < D; j++)
                order[j] = j, last[j] = y[j * np + np - 1];
            qsort_r(order, D, sizeof *order, cmp_desc, last);
            rnd_panel *p = rnd_fig_panel(fig, k, col);
            char mt[96], title[200], mname[32];
            metric_title(sp->y[k], mt, sizeof mt);
            fig_model_title(m, mname, sizeof mname);
            snprintf(title, sizeof title, "%s: %s (the %d largest ST)", mname, mt,
                     D < CONV_TOP ? (int)D : CONV_TOP);
            rnd_panel_set_title(p, title);
            rnd_panel_set_xlabel(p, "base rows N (log scale)");
            rnd_panel_set_xlog2(p, 1);
            rnd_panel_set_ylabel(p, "ST");
            for (size_t q = 0; q < D && q < CONV_TOP; q++) {
                char name[96];
                param_name(r->s->axes[order[q]].path, name, sizeof name);
                rnd_series *s = rnd_panel_line(p, x, y + order[q] * np, np, 1, name);
                rnd_series_set_color(s, rnd_palette((int)q));
                rnd_series_set_marker(s, RND_MARKER_CIRCLE, 5);
                rnd_series_set_width(s, 2);
            }
            rnd_panel_set_legend(p, RND_LEGEND_OUTSIDE);
        }
        col++;
    }
    rc = fig_write_png(r, f, fig, f->title);
done:
    for (size_t i = 0; i < np; i++)
        sen_table_free(tt[i]);
    free(tt);
    return fig_draw_done(r, f, fig, buf, rc);
}

int fig_draw_morris(rctx *r, const study_figure *f, const fig_spec *sp)
{
    const study_sens *se = r->s->sens;
    size_t D = se->D;
    int rc = 0, cols = fig_model_count(sp->models), rows = (int)sp->ny;
    sen_table *t = analysis(r, f, 0, SIZE_MAX, &rc);
    if (!t)
        return rc;
    rnd_fig *fig = NULL;
    size_t per = 3 * D;
    double *buf = malloc((size_t)(rows * cols) * per * sizeof *buf + 1);
    rc = FIG_ENOMEM;
    if (!buf || !(fig = fig_new(sp, rows, cols, 760 * cols, 120 + 520 * rows)))
        goto done;
    int col = 0;
    for (int m = 0; m < SIM_NMODELS; m++) {
        if (!(sp->models & SIM_MASK(m)))
            continue;
        for (int k = 0; k < rows; k++) {
            const metric_info *mi = sp->y[k];
            const sens_morris_result *mr = t->morris[sen_cell(t, m, (int)(mi - sim_metric_table))];
            double *x = buf + (size_t)(k * cols + col) * per, *y = x + D;
            size_t *order = (size_t *)(y + D);
            /* in the metric's display unit (ms for times) */
            for (size_t j = 0; j < D; j++) {
                x[j] = mr->mu_star[j] * mi->scale;
                y[j] = mr->sigma[j] * mi->scale;
                order[j] = j;
            }
            /* the most influential labelled first: they keep their places */
            qsort_r(order, D, sizeof *order, cmp_desc, x);
            rnd_panel *p = rnd_fig_panel(fig, k, col);
            char mt[96], title[160], mname[32], lab[160];
            metric_title(mi, mt, sizeof mt);
            fig_model_title(m, mname, sizeof mname);
            snprintf(title, sizeof title, "%s: %s", mname, mt);
            rnd_panel_set_title(p, title);
            const char *unit = mi->label ? strstr(mi->label, " (") : NULL;
            snprintf(lab, sizeof lab, "mu*%s", unit ? unit : "");
            rnd_panel_set_xlabel(p, lab);
            snprintf(lab, sizeof lab, "sigma%s", unit ? unit : "");
            rnd_panel_set_ylabel(p, lab);
            rnd_series *s = rnd_panel_line(p, x, y, D, 1, NULL);
            rnd_series_set_width(s, 0);
            rnd_series_set_color(s, RND_BLUE);
            rnd_series_set_marker(s, RND_MARKER_CIRCLE, 6);
            double xmax = 0, ymax = 0;
            for (size_t q = 0; q < D; q++) {
                char name[96];
                size_t j = order[q];
                param_name(r->s->axes[j].path, name, sizeof name);
                rnd_panel_text(p, x[j], y[j], name);
                if (isfinite(x[j]))
                    xmax = fmax(xmax, x[j]);
                if (isfinite(y[j]))
                    ymax = fmax(ymax, y[j]);
            }
            /* room for the labels right of and above the points */
            rnd_panel_set_xrange(p, -0.04 * (xmax > 0 ? xmax : 1), 1.25 * (xmax > 0 ? xmax : 1));
            rnd_panel_set_yrange(p, -0.06 * (ymax > 0 ? ymax : 1), 1.15 * (ymax > 0 ? ymax : 1));
            rnd_panel_set_legend(p, RND_LEGEND_NONE);
        }
        col++;
    }
    rc = fig_write_png(r, f, fig, f->title);
done:
    sen_table_free(t);
    return fig_draw_done(r, f, fig, buf, rc);
}
