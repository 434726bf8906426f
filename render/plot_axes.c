/* plot_axes.c - a panel's axes: data ranges, 1-2-5 ticks whose labels never
 * overlap, the margins they need, and the grid, frame, outward ticks, tick
 * labels, multipliers ("×10⁻³") and axis labels. */
#include "plot.h"

#include <float.h>
#include <math.h>
#include <stdio.h>

#include "plot_impl.h"

/* ---- ticks ------------------------------------------------------------------- */

static const char *const pl_sup[10] = {"⁰", "¹", "²", "³", "⁴", "⁵", "⁶", "⁷", "⁸", "⁹"};

/* Exponent for a multiplier label, from the axis range alone. */
static int axis_exp(double lo, double hi)
{
    double m = fmax(fabs(lo), fabs(hi));
    if (!(m > 0) || !isfinite(m))
        return 0;
    int e = (int)floor(log10(m));
    if (e >= 5 || e <= -4)
        return e;
    return 0;
}

static void axis_mult_text(pl_axis *a)
{
    a->mult[0] = '\0';
    if (!a->exp10)
        return;
    int e = a->exp10;
    char *p = a->mult;
    p += sprintf(p, "×10");
    if (e < 0) {
        p += sprintf(p, "⁻");
        e = -e;
    }
    char d[12];
    snprintf(d, sizeof d, "%d", e);
    for (char *q = d; *q; q++)
        p += sprintf(p, "%s", pl_sup[*q - '0']);
}

/* Format v (already divided by the multiplier) with dec decimals, the
 * typographic minus for negatives. */
static void fmt_tick(char *out, size_t len, double v, int dec)
{
    char buf[36];
    snprintf(buf, sizeof buf, "%.*f", dec, v);
    if (buf[0] == '-') {
        /* "-0.0" after rounding is zero */
        int zero = 1;
        for (const char *q = buf + 1; *q; q++)
            if (*q >= '1' && *q <= '9')
                zero = 0;
        if (zero)
            snprintf(out, len, "%s", buf + 1);
        else
            snprintf(out, len, "−%s", buf + 1);
    } else {
        snprintf(out, len, "%s", buf);
    }
}

/* Ticks at multiples of step in [lo, hi]; labels formatted; false when the
 * step gives too many ticks. */
static int axis_fill(rnd_ctx *c, const pl_style *st, pl_axis *a, double step, int k10)
{
    double kmin = ceil(a->lo / step - 1e-9), kmax = floor(a->hi / step + 1e-9);
    /* Past 2^52 multiples of the step, k + 1 == k in double and the loop
     * below would never end (a span tiny against its values); too many
     * ticks is refused here, before anything is written. */
    if (!(fabs(kmin) < 4503599627370496.0 && fabs(kmax) < 4503599627370496.0) ||
        kmax - kmin + 1 > PL_MAX_TICKS)
        return 0;
    int dec = k10 - a->exp10 < 0 ? -(k10 - a->exp10) : 0;
    double scale = pow(10.0, -a->exp10);
    a->n = 0;
    a->maxw = 0;
    long nk = (long)(kmax - kmin) + 1;
    for (long i_k = 0; i_k < nk && a->n < PL_MAX_TICKS; i_k++) {
        double v = (kmin + (double)i_k) * step;
        if (fabs(v) < step * 1e-9)
            v = 0.0;
        int i = a->n++;
        a->v[i] = v;
        if (a->log2)
            snprintf(a->lab[i], sizeof a->lab[i], "%.0f", exp2(v));
        else
            fmt_tick(a->lab[i], sizeof a->lab[i], v * scale, dec);
        rnd_text_metrics m;
        int rc = rnd_text_measure(c->font, RND_FACE_REGULAR, st->fs_tick, a->lab[i], &m);
        if (rc) {
            if (!c->rc)
                c->rc = rc;
            return 0;
        }
        a->labw[i] = m.width;
        if (m.width > a->maxw)
            a->maxw = m.width;
    }
    return 1;
}

/* Choose 1-2-5 ticks for an axis of len pixels: the smallest step whose
 * spacing is at least min_px and clears the labels (x: their widths plus a
 * gap; y: their height plus a gap), with at least two ticks when any step
 * that clears the labels gives two. */
void pl_axis_ticks(rnd_ctx *c, const pl_style *st, pl_axis *a, double len, int horizontal,
                   double label_h)
{
    static const double mant[3] = {1.0, 2.0, 5.0};
    double span = a->hi - a->lo;
    a->exp10 = a->log2 ? 0 : axis_exp(a->lo, a->hi);
    axis_mult_text(a);
    a->n = 0;
    if (!(span > 0) || !(len > 0))
        return;
    double min_px = horizontal ? st->xtick_min : st->ytick_min;
    double gap = horizontal ? 16.0 * st->s : 8.0 * st->s;
    int e0 = (int)floor(log10(span)) - 3;
    int best_ok = 0;
    double best_step = 0;
    int best_k10 = 0;
    for (int e = e0; e < e0 + 8; e++) {
        for (int mi = 0; mi < 3; mi++) {
            double step = mant[mi] * pow(10.0, e);
            double px = step / span * len;
            if (px < 4.0 || !isfinite(step) || (a->log2 && step < 1.0))
                continue;
            if (!axis_fill(c, st, a, step, e))
                continue;
            double need = horizontal ? a->maxw + gap : label_h + gap;
            if (px < need)
                continue;
            if (!best_ok) {
                best_ok = 1;
                best_step = step;
                best_k10 = e;
            }
            if (px >= min_px && a->n >= 2) {
                return; /* a is filled with this step */
            }
            if (px >= min_px && a->n < 2) {
                /* wide spacing leaves one tick: a closer step that still
                 * clears the labels is better than a lone tick */
                axis_fill(c, st, a, best_step, best_k10);
                return;
            }
        }
    }
    if (best_ok)
        axis_fill(c, st, a, best_step, best_k10);
    else
        a->n = 0;
}

/* ---- ranges -------------------------------------------------------------------- */

typedef struct pl_range {
    double lo, hi;
} pl_range;

static void range_add(pl_range *r, double v)
{
    if (!isfinite(v))
        return;
    if (v < r->lo)
        r->lo = v;
    if (v > r->hi)
        r->hi = v;
}

/* Final [lo, hi] from the data range r, the caller's limits and a margin. */
static void range_finish(double *lo, double *hi, pl_range r, double ulo, double uhi, double margin)
{
    int have = r.lo <= r.hi;
    double dlo = have ? r.lo : 0.0, dhi = have ? r.hi : 1.0;
    if (isfinite(ulo))
        dlo = ulo;
    if (isfinite(uhi))
        dhi = uhi;
    /* A span within rounding of its values is constant data too: ticks at
     * that scale cannot be told apart (and past 2^52 steps, not counted). */
    if (dlo < dhi && !isfinite(ulo) && !isfinite(uhi) &&
        dhi - dlo < 64.0 * DBL_EPSILON * fmax(fabs(dlo), fabs(dhi)))
        dhi = dlo = 0.5 * (dlo + dhi);
    if (!(dlo < dhi)) {
        /* constant data (or a fixed end beyond the data): open a sensible
         * window around it */
        double v = isfinite(ulo) ? ulo : isfinite(uhi) ? uhi : dlo;
        double d = fabs(v) > 0 ? fabs(v) * 0.1 : 1.0;
        dlo = isfinite(ulo) ? ulo : v - d;
        dhi = isfinite(uhi) ? uhi : v + d;
        if (!(dlo < dhi)) {
            dlo = v - d;
            dhi = v + d;
        }
        *lo = dlo;
        *hi = dhi;
        return;
    }
    double span = dhi - dlo;
    if (!isfinite(span)) {
        /* data near +-DBL_MAX: a span that overflows would make the pixel
         * scale 0; halve the ends instead of adding margins */
        *lo = fmax(dlo, -0.25 * DBL_MAX);
        *hi = fmin(dhi, 0.25 * DBL_MAX);
        return;
    }
    *lo = isfinite(ulo) ? ulo : dlo - (have ? margin * span : 0.0);
    *hi = isfinite(uhi) ? uhi : dhi + (have ? margin * span : 0.0);
    if (!isfinite(*lo) || !isfinite(*hi)) {
        *lo = dlo;
        *hi = dhi;
    }
}

int pl_panel_has_data(const rnd_panel *p)
{
    for (size_t k = 0; k < p->nser; k++) {
        const rnd_series *s = p->ser[k];
        if ((s->kind == PL_HLINE || s->kind == PL_VLINE) && isfinite(s->at))
            return 1;
        for (size_t i = 0; i < s->n; i++) {
            double x = ser_x(s, i), y = s->y[i * s->stride];
            if (isfinite(x) && isfinite(y))
                return 1;
        }
    }
    return 0;
}

void pl_panel_ranges(const rnd_panel *p, double *xlo, double *xhi, double *ylo, double *yhi)
{
    pl_range xr = {PL_INF, -PL_INF}, yr = {PL_INF, -PL_INF};
    for (size_t k = 0; k < p->nser; k++) {
        const rnd_series *s = p->ser[k];
        if (s->kind == PL_VLINE)
            range_add(&xr, s->at);
        if (s->kind == PL_BARH) {
            for (size_t i = 0; i < s->n; i++)
                if (isfinite(s->x[i * s->stride]) && isfinite(s->y[i * s->stride])) {
                    range_add(&xr, 0.0);
                    range_add(&xr, s->x[i * s->stride]);
                    range_add(&yr, s->y[i * s->stride] - s->at);
                    range_add(&yr, s->y[i * s->stride] + s->at);
                }
            continue;
        }
        if (s->kind != PL_LINE && s->kind != PL_BAND)
            continue;
        for (size_t i = 0; i < s->n; i++) {
            double x = ser_x(s, i), y = s->y[i * s->stride];
            if (isfinite(x) && (isfinite(y) || (s->y2 && isfinite(s->y2[i * s->stride]))))
                range_add(&xr, x);
        }
    }
    range_finish(xlo, xhi, xr, p->xlo, p->xhi, 0.02);
    /* y from what is visible in x when x is fixed; from everything else */
    int xfixed = isfinite(p->xlo) || isfinite(p->xhi);
    for (size_t k = 0; k < p->nser; k++) {
        const rnd_series *s = p->ser[k];
        if (s->kind == PL_HLINE)
            range_add(&yr, s->at);
        if (s->kind != PL_LINE && s->kind != PL_BAND)
            continue;
        for (size_t i = 0; i < s->n; i++) {
            double x = ser_x(s, i);
            if (!isfinite(x) || (xfixed && (x < *xlo || x > *xhi)))
                continue;
            range_add(&yr, s->y[i * s->stride]);
            if (s->y2)
                range_add(&yr, s->y2[i * s->stride]);
        }
    }
    range_finish(ylo, yhi, yr, p->ylo, p->yhi, 0.05);
}

/* Margins that do not depend on the tick labels' widths. */
void pl_panel_vmargins(rnd_ctx *c, const pl_style *st, pl_panel *pp)
{
    const rnd_panel *p = pp->p;
    double th = pl_text_h(c, st->fs_tick);
    pp->T = st->pad_out;
    if (p->title)
        pp->T += pl_text_h(c, st->fs_title) + st->pad;
    /* room for the top y tick label's upper half, or the y multiplier */
    double extra = th * 0.5;
    if (axis_exp(pp->ya.lo, pp->ya.hi))
        extra = th + st->pad * 0.5;
    pp->T += extra;
    pp->B = st->aw + st->tick_len + st->tick_gap + th + st->pad_out;
    if (p->xlabel || axis_exp(pp->xa.lo, pp->xa.hi))
        pp->B += st->pad + pl_text_h(c, st->fs_label);
}

/* ---- drawing ------------------------------------------------------------------ */

/* Grid lines on the ticks, skipping those on the frame. */
void pl_axes_grid(rnd_ctx *c, const pl_panel *pp)
{
    pl_map m = panel_map(pp);
    pl_rgba g = pl_col(PL_COL_GRID, 1.0);
    for (int i = 0; i < pp->xa.n; i++) {
        int X = (int)floor(map_x(&m, pp->xa.v[i]));
        if (X > pp->x0 && X < pp->x1 - 1)
            pl_geo_rect(c, X, pp->y0, X + 1, pp->y1, g);
    }
    for (int i = 0; i < pp->ya.n; i++) {
        int Y = (int)floor(map_y(&m, pp->ya.v[i]));
        if (Y > pp->y0 && Y < pp->y1 - 1)
            pl_geo_rect(c, pp->x0, Y, pp->x1, Y + 1, g);
    }
}

void pl_axes_draw(rnd_ctx *c, const pl_style *st, pl_panel *pp)
{
    const rnd_panel *p = pp->p;
    pl_map m = panel_map(pp);
    /* frame, then outward ticks with their labels (the digits' ink sets
     * where the x labels hang) */
    int aw = st->aw;
    pl_rgba fc = pl_col(PL_COL_FRAME, 1.0);
    pl_geo_rect(c, pp->x0 - aw, pp->y0 - aw, pp->x1 + aw, pp->y0, fc);
    pl_geo_rect(c, pp->x0 - aw, pp->y1, pp->x1 + aw, pp->y1 + aw, fc);
    pl_geo_rect(c, pp->x0 - aw, pp->y0, pp->x0, pp->y1, fc);
    pl_geo_rect(c, pp->x1, pp->y0, pp->x1 + aw, pp->y1, fc);
    double tl = floor(st->tick_len + 0.5);
    rnd_text_metrics dm = {0};
    rnd_text_measure(c->font, RND_FACE_REGULAR, st->fs_tick, "0123456789", &dm);
    double xbase = pp->y1 + aw + tl + st->tick_gap + dm.ink_top;
    for (int i = 0; i < pp->xa.n; i++) {
        double X = map_x(&m, pp->xa.v[i]);
        int Xi = (int)floor(X);
        if (Xi >= pp->x1)
            Xi = pp->x1 - 1;
        int x0 = Xi - (aw - 1) / 2;
        pl_geo_rect(c, x0, pp->y1 + aw, x0 + aw, pp->y1 + aw + tl, fc);
        pl_draw_text(c, RND_FACE_REGULAR, st->fs_tick, pp->xa.lab[i], Xi + 0.5 - pp->xa.labw[i] * 0.5, xbase, 0,
                     PL_COL_TICKTEXT, NULL);
    }
    for (int i = 0; i < (pp->p->no_yticks ? 0 : pp->ya.n); i++) {
        double Y = map_y(&m, pp->ya.v[i]);
        int Yi = (int)floor(Y);
        if (Yi >= pp->y1)
            Yi = pp->y1 - 1;
        int y0 = Yi - (aw - 1) / 2;
        pl_geo_rect(c, pp->x0 - aw - tl, y0, pp->x0 - aw, y0 + aw, fc);
        /* digits' ink centred on the tick */
        pl_draw_text(c, RND_FACE_REGULAR, st->fs_tick, pp->ya.lab[i],
                     pp->x0 - aw - tl - st->tick_gap - pp->ya.labw[i], Yi + 0.5 + dm.ink_top * 0.5, 0,
                     PL_COL_TICKTEXT, NULL);
    }
    /* multipliers: y above the axis top, x at the right end of the label row */
    rnd_text_metrics lm = {0};
    rnd_text_measure(c->font, RND_FACE_REGULAR, st->fs_label, "", &lm);
    double xlab_base = xbase + dm.ink_bottom + st->pad + lm.ascent;
    if (pp->ya.exp10)
        pl_draw_text(c, RND_FACE_REGULAR, st->fs_tick, pp->ya.mult, pp->x0 - aw, pp->y0 - aw - st->pad * 0.5 - dm.descent,
                     0, PL_COL_TICKTEXT, NULL);
    if (pp->xa.exp10) {
        double w = pl_text_w(c, RND_FACE_REGULAR, st->fs_tick, pp->xa.mult);
        pl_draw_text(c, RND_FACE_REGULAR, st->fs_tick, pp->xa.mult, pp->x1 - w, xlab_base, 0, PL_COL_TICKTEXT, NULL);
    }

    /* axis labels, centred on the plot, cut to the room they have */
    char buf[512];
    double pw = pp->x1 - pp->x0, ph = pp->y1 - pp->y0;
    if (p->xlabel) {
        double room = pw - (pp->xa.exp10 ? 2 * pl_text_w(c, RND_FACE_REGULAR, st->fs_tick, pp->xa.mult) + 8 : 0);
        const char *t = pl_text_fit(c, RND_FACE_REGULAR, st->fs_label, p->xlabel, room, buf, sizeof buf);
        double w = pl_text_w(c, RND_FACE_REGULAR, st->fs_label, t);
        pl_draw_text(c, RND_FACE_REGULAR, st->fs_label, t, pp->x0 + 0.5 * (pw - w), xlab_base, 0, PL_COL_TEXT,
                     pp->out.xlabel);
    }
    if (p->ylabel) {
        const char *t = pl_text_fit(c, RND_FACE_REGULAR, st->fs_label, p->ylabel, ph + pp->B * 0.5, buf, sizeof buf);
        double w = pl_text_w(c, RND_FACE_REGULAR, st->fs_label, t);
        double x = pp->cx0 + st->pad_out + lm.ascent;
        pl_draw_text(c, RND_FACE_REGULAR, st->fs_label, t, x, pp->y0 + 0.5 * (ph + w), 1, PL_COL_TEXT, pp->out.ylabel);
    }
}
