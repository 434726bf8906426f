/* plot_series.c - a panel's data: lines (with markers), bands and
 * reference lines turned into screen runs (split at non-finite values,
 * clipped to the plot area, thinned to PL_SIMPLIFY_TOL pixels, dashed),
 * tessellated by plot_tess.c; and what each inks, recorded for the
 * legend's placement. */
#include "plot.h"
#include "grow.h"

#include <math.h>
#include <stdlib.h>

#include "plot_impl.h"

/* how far, in pixels, a thinned run may stray from the data */
#ifndef PL_SIMPLIFY_TOL
#define PL_SIMPLIFY_TOL 0.05
#endif

static int run_push(rnd_ctx *c, double x, double y)
{
    double *p = rnd_grow(c->run, &c->caprun, c->nrun + 1, 2 * sizeof *p, 4096);
    if (!p)
        return c->rc = RND_ENOMEM;
    c->run = p;
    c->run[2 * c->nrun] = x;
    c->run[2 * c->nrun + 1] = y;
    c->nrun++;
    return RND_OK;
}

/* What the legend should not hide: kind 0 a drawn segment (x0, y0, x1, y1;
 * a marker is a segment across it), kind 1 a filled area's box. */
int pl_ink_push(rnd_ctx *c, int kind, double x0, double y0, double x1, double y1)
{
    double *p = rnd_grow(c->pts, &c->cappts, c->npts + 1, 5 * sizeof *p, 4096);
    if (!p)
        return c->rc = RND_ENOMEM;
    c->pts = p;
    double *q = &c->pts[5 * c->npts++];
    q[0] = kind;
    q[1] = x0;
    q[2] = y0;
    q[3] = x1;
    q[4] = y1;
    return RND_OK;
}

void pl_line_style(const pl_style *st, const rnd_series *s, rnd_color col, pl_lstyle *ls)
{
    double w = s->width * st->s;
    ls->col = pl_col(col, s->alpha);
    ls->hw = 0.5 * w;
    double u = fmax(w, 1.0);
    ls->on = ls->period = ls->phase = 0.0;
    switch (s->dash) {
    case RND_DASH_DASHED: ls->on = 3.7 * u; ls->period = 5.3 * u; break;
    case RND_DASH_DOTTED: ls->on = 1.0 * u; ls->period = 2.65 * u; break;
    case RND_DASH_DASHDOT: ls->on = 6.4 * u; ls->period = 10.6 * u; break; /* + pl_dot_style */
    case RND_DASH_LONG: ls->on = 8.0 * u; ls->period = 11.0 * u; break;
    default: break;
    }
}

/* The dot of dash-dot: a second pattern in the middle of the gap. */
const pl_lstyle *pl_dot_style(const rnd_series *s, const pl_lstyle *ls, pl_lstyle *dot)
{
    if (s->dash != RND_DASH_DASHDOT)
        return NULL;
    double u = ls->period / 10.6;
    *dot = *ls;
    dot->on = 1.0 * u;
    dot->phase = 8.0 * u;
    return dot;
}

/* Draw the current run as a polyline (plus the dot of dash-dot). */
static void run_flush(rnd_ctx *c, const pl_lstyle *ls, const pl_lstyle *dot)
{
    size_t n = pl_simplify(c->run, c->nrun, PL_SIMPLIFY_TOL);
    if (n >= 2) {
        pl_geo_polyline(c, c->run, n, ls);
        if (dot)
            pl_geo_polyline(c, c->run, n, dot);
    }
    for (size_t i = 1; i < n; i++)
        pl_ink_push(c, 0, c->run[2 * i - 2], c->run[2 * i - 1], c->run[2 * i], c->run[2 * i + 1]);
    c->nrun = 0;
}

/* A data series as screen runs: split at non-finite values, clipped to the
 * plot area (plus the line's width, so the scissor, not a cap, ends a line
 * at the frame), simplified (above), drawn. */
static void draw_series_line(rnd_ctx *c, const pl_style *st, const pl_panel *pp, const rnd_series *s,
                             rnd_color col)
{
    pl_map m = panel_map(pp);
    pl_lstyle ls, dotst;
    pl_line_style(st, s, col, &ls);
    const pl_lstyle *dot = pl_dot_style(s, &ls, &dotst);
    double marg = ls.hw + 3.0;
    const double r[4] = {pp->x0 - marg, pp->y0 - marg, pp->x1 + marg, pp->y1 + marg};
    int have_prev = 0, in_run = 0;
    double prx = 0, pry = 0, kx = 0, ky = 0;
    c->nrun = 0;
    /* the line: a run ends at a gap, where a segment leaves the clip
     * rectangle, and at the end; each run is thinned and drawn on its own */
    if (s->width > 0.0) {
        for (size_t i = 0; i < s->n && !c->rc; i++) {
            double x = ser_x(s, i), y = s->y[i * s->stride];
            double X = map_x(&m, x), Y = map_y(&m, y);
            if (!isfinite(X) || !isfinite(Y)) {
                if (in_run)
                    run_flush(c, &ls, dot);
                in_run = have_prev = 0;
                continue;
            }
            if (!have_prev) {
                prx = X;
                pry = Y;
                have_prev = 1;
                continue;
            }
            double t0, t1;
            if (!pl_clip_seg(r, prx, pry, X, Y, &t0, &t1)) {
                if (in_run)
                    run_flush(c, &ls, dot);
                in_run = 0;
                prx = X;
                pry = Y;
                continue;
            }
            double ax = prx + t0 * (X - prx), ay = pry + t0 * (Y - pry);
            double bx = prx + t1 * (X - prx), by = pry + t1 * (Y - pry);
            if (!in_run || t0 > 0.0) {
                if (in_run)
                    run_flush(c, &ls, dot);
                run_push(c, ax, ay);
                kx = ax;
                ky = ay;
                in_run = 1;
            }
            /* the polyline wants distinct consecutive points */
            double dx = bx - kx, dy = by - ky;
            if (dx * dx + dy * dy > 1e-6) {
                run_push(c, bx, by);
                kx = bx;
                ky = by;
            }
            if (t1 < 1.0) {
                run_flush(c, &ls, dot);
                in_run = 0;
            }
            prx = X;
            pry = Y;
        }
        if (in_run)
            run_flush(c, &ls, dot);
    }
    /* markers over the line, only those that can show in the plot area */
    if (s->marker != RND_MARKER_NONE) {
        double rad = s->msize * st->s;
        double ow = fmax(1.0, 1.5 * st->s);
        pl_rgba mc = pl_col(col, s->alpha);
        for (size_t i = 0; i < s->n && !c->rc; i += s->mevery) {
            double X = map_x(&m, ser_x(s, i)), Y = map_y(&m, s->y[i * s->stride]);
            if (!isfinite(X) || !isfinite(Y) || X < pp->x0 - rad - 2 || X > pp->x1 + rad + 2 ||
                Y < pp->y0 - rad - 2 || Y > pp->y1 + rad + 2)
                continue;
            pl_geo_marker(c, X, Y, rad, s->marker, ow, mc);
            pl_ink_push(c, 0, X - rad, Y, X + rad, Y);
        }
    }
}

static int brun_push(rnd_ctx *c, double x, double t, double b)
{
    double *p = rnd_grow(c->brun, &c->capbrun, c->nbrun + 1, 3 * sizeof *p, 4096);
    if (!p)
        return c->rc = RND_ENOMEM;
    c->brun = p;
    double *q = &c->brun[3 * c->nbrun++];
    q[0] = x;
    q[1] = t;
    q[2] = b;
    return RND_OK;
}

/* One gap-free stretch of a band: simplified, then a quad between each
 * pair of kept samples, with vertical sides so that neighbours tile the
 * columns exactly (no pixel blended twice), and the signed perpendicular
 * distances to the top (u) and bottom (v) edge for the shader's AA. */
static void band_flush(rnd_ctx *c, const pl_panel *pp, pl_rgba bc)
{
    size_t n = pl_simplify_band(c->brun, c->nbrun, PL_SIMPLIFY_TOL);
    c->nbrun = 0;
    for (size_t i = 1; i < n; i++) {
        const double *a = &c->brun[3 * (i - 1)], *b = &c->brun[3 * i];
        pl_ink_push(c, 1, fmin(a[0], b[0]), fmin(a[1], b[1]), fmax(a[0], b[0]), fmax(a[2], b[2]));
    }
    for (size_t i = 1; i < n && !c->rc; i++) {
        const double *a = &c->brun[3 * (i - 1)], *b = &c->brun[3 * i];
        double px = a[0], pt = a[1], pb = a[2], X = b[0], T = b[1], Bo = b[2];
        if (X == px || fmax(X, px) < pp->x0 - 2 || fmin(X, px) > pp->x1 + 2)
            continue;
        double dx = X - px;
        double kt = (T - pt) / dx, kb = (Bo - pb) / dx;
        double ct = 1.0 / sqrt(1.0 + kt * kt), cb = 1.0 / sqrt(1.0 + kb * kb);
        /* reach one pixel past each edge, measured perpendicular to it */
        double et = fmin(1.0 / ct, 64.0), eb = fmin(1.0 / cb, 64.0);
        if (pl_geo_reserve(c, 4, 6))
            return;
        size_t v = c->nv;
        double ya = pt - et, yb = T - et, yc = Bo + eb, yd = pb + eb;
        pl_geo_vtx(c, px, ya, et * ct, (ya - pb) * cb, 0, bc, PL_M_BAND, 0, 0, 0);
        pl_geo_vtx(c, X, yb, et * ct, (yb - Bo) * cb, 0, bc, PL_M_BAND, 0, 0, 0);
        pl_geo_vtx(c, X, yc, (T - yc) * ct, eb * cb, 0, bc, PL_M_BAND, 0, 0, 0);
        pl_geo_vtx(c, px, yd, (pt - yd) * ct, eb * cb, 0, bc, PL_M_BAND, 0, 0, 0);
        pl_geo_quad(c, v, v + 1, v + 2, v + 3);
    }
}

static void draw_series_band(rnd_ctx *c, const pl_panel *pp, const rnd_series *s, rnd_color col)
{
    pl_map m = panel_map(pp);
    pl_rgba bc = pl_col(col, s->alpha);
    /* far-off values are pulled in: float vertices stay exact, and what is
     * beyond this is outside the scissor anyway */
    const double ylim0 = pp->y0 - 4096.0, ylim1 = pp->y1 + 4096.0;
    c->nbrun = 0;
    for (size_t i = 0; i < s->n && !c->rc; i++) {
        double X = map_x(&m, ser_x(s, i));
        double A = map_y(&m, s->y[i * s->stride]), B = map_y(&m, s->y2[i * s->stride]);
        if (!isfinite(X) || !isfinite(A) || !isfinite(B)) {
            band_flush(c, pp, bc);
            continue;
        }
        brun_push(c, X, fmax(fmin(A, B), ylim0), fmin(fmax(A, B), ylim1));
    }
    band_flush(c, pp, bc);
}

static void draw_refline(rnd_ctx *c, const pl_style *st, const pl_panel *pp, const rnd_series *s,
                         rnd_color col)
{
    if (!isfinite(s->at) || s->width <= 0.0)
        return;
    pl_map m = panel_map(pp);
    pl_lstyle ls;
    pl_line_style(st, s, col, &ls);
    /* on a pixel centre, so a thin line is as crisp as the grid */
    if (s->kind == PL_HLINE) {
        double Y = floor(map_y(&m, s->at)) + 0.5;
        if (Y < pp->y0 - 10 || Y > pp->y1 + 10)
            return;
        pl_geo_segment(c, pp->x0, Y, pp->x1, Y, &ls);
        pl_ink_push(c, 0, pp->x0, Y, pp->x1, Y);
    } else {
        double X = floor(map_x(&m, s->at)) + 0.5;
        if (X < pp->x0 - 10 || X > pp->x1 + 10)
            return;
        pl_geo_segment(c, X, pp->y1, X, pp->y0, &ls);
        pl_ink_push(c, 0, X, pp->y0, X, pp->y1);
    }
}

static void draw_series_barh(rnd_ctx *c, const pl_panel *pp, const rnd_series *s, rnd_color col)
{
    pl_map m = panel_map(pp);
    pl_rgba bc = pl_col(col, s->alpha);
    pl_geo_clip(c, (const int[4]){pp->x0, pp->y0, pp->x1, pp->y1});
    for (size_t i = 0; i < s->n; i++) {
        double x = s->x[i * s->stride], y = s->y[i * s->stride];
        if (!isfinite(x) || !isfinite(y))
            continue;
        double X0 = map_x(&m, fmin(0.0, x)), X1 = map_x(&m, fmax(0.0, x));
        double Y0 = map_y(&m, y + s->at), Y1 = map_y(&m, y - s->at);
        if (X1 - X0 < 1.0) /* a zero still shows as a hairline at 0 */
            X1 = X0 + 1.0;
        pl_geo_rect(c, X0, Y0, X1, Y1, bc);
        pl_ink_push(c, 1, X0, Y0, X1, Y1);
    }
    pl_geo_clip(c, NULL);
}

static int boxes_meet(const double *a, const double *b)
{
    return a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3];
}

/* The text labels in order, each at the first candidate place that meets
 * no label placed before it and stays inside the plot (plot.h). */
static void draw_texts(rnd_ctx *c, const pl_style *st, const pl_panel *pp)
{
    const rnd_panel *p = pp->p;
    pl_map m = panel_map(pp);
    size_t nt = 0;
    for (size_t i = 0; i < p->nser; i++)
        nt += p->ser[i]->kind == PL_TEXT;
    if (!nt)
        return;
    double *placed = malloc(nt * 4 * sizeof *placed);
    if (!placed) {
        c->rc = RND_ENOMEM;
        return;
    }
    size_t np = 0;
    rnd_text_metrics dm = {0};
    rnd_text_measure(c->font, RND_FACE_REGULAR, st->fs_tick, "Ag", &dm);
    double th = dm.ascent + dm.descent, gap = 6.0 * st->s;
    for (size_t i = 0; i < p->nser; i++) {
        const rnd_series *s = p->ser[i];
        if (s->kind != PL_TEXT || !isfinite(s->tx) || !isfinite(s->ty))
            continue;
        double X = map_x(&m, s->tx), Y = map_y(&m, s->ty);
        double w = pl_text_w(c, RND_FACE_REGULAR, st->fs_tick, s->text);
        /* candidates: the box's left and top edges */
        double cand[40][2];
        int nc = 0;
        cand[nc][0] = X + gap, cand[nc++][1] = Y - 0.5 * th;
        cand[nc][0] = X - 0.5 * w, cand[nc++][1] = Y - gap - th;
        cand[nc][0] = X - 0.5 * w, cand[nc++][1] = Y + gap;
        cand[nc][0] = X - gap - w, cand[nc++][1] = Y - 0.5 * th;
        for (int k = 1; nc + 4 <= 40; k++) {
            double d = k * 0.8 * th;
            cand[nc][0] = X + gap, cand[nc++][1] = Y - 0.5 * th - d;
            cand[nc][0] = X + gap, cand[nc++][1] = Y - 0.5 * th + d;
            cand[nc][0] = X - gap - w, cand[nc++][1] = Y - 0.5 * th - d;
            cand[nc][0] = X - gap - w, cand[nc++][1] = Y - 0.5 * th + d;
        }
        int pick = -1;
        for (int k = 0; k < nc && pick < 0; k++) {
            double b[4] = {cand[k][0], cand[k][1], cand[k][0] + w, cand[k][1] + th};
            int free_ = b[0] >= pp->x0 && b[2] <= pp->x1 && b[1] >= pp->y0 && b[3] <= pp->y1;
            for (size_t q = 0; q < np && free_; q++)
                free_ = !boxes_meet(b, &placed[4 * q]);
            if (free_)
                pick = k;
        }
        if (pick < 0)
            pick = 0;
        double *b = &placed[4 * np++];
        b[0] = cand[pick][0], b[1] = cand[pick][1], b[2] = b[0] + w, b[3] = b[1] + th;
        if (pick >= 4) { /* moved off its point: a thin leader to it */
            pl_lstyle ls = {pl_col(0x999999u, 1.0), 0.5 * st->s, 0, 0, 0};
            double lx = b[0] > X ? b[0] - 1 : b[2] + 1, ly = 0.5 * (b[1] + b[3]);
            pl_geo_segment(c, X, Y, lx, ly, &ls);
        }
        pl_draw_text(c, RND_FACE_REGULAR, st->fs_tick, s->text, b[0], b[1] + dm.ascent, 0,
                     s->color, NULL);
        pl_ink_push(c, 1, b[0], b[1], b[2], b[3]);
    }
    free(placed);
}

void pl_series_draw(rnd_ctx *c, const pl_style *st, const pl_panel *pp, const rnd_color *cols)
{
    const rnd_panel *p = pp->p;
    for (size_t i = 0; i < p->nser; i++)
        if (p->ser[i]->kind == PL_BARH)
            draw_series_barh(c, pp, p->ser[i], cols[i]);
    /* bands beneath reference lines beneath series */
    for (size_t i = 0; i < p->nser; i++)
        if (p->ser[i]->kind == PL_BAND)
            draw_series_band(c, pp, p->ser[i], cols[i]);
    for (size_t i = 0; i < p->nser; i++)
        if (p->ser[i]->kind == PL_HLINE || p->ser[i]->kind == PL_VLINE)
            draw_refline(c, st, pp, p->ser[i], cols[i]);
    for (size_t i = 0; i < p->nser; i++)
        if (p->ser[i]->kind == PL_LINE)
            draw_series_line(c, st, pp, p->ser[i], cols[i]);
    draw_texts(c, st, pp);
}
