/* plot_legend.c - a panel's legend: its entries and size (wrapping into
 * columns), its place (AUTO: the inside position hiding the least of what
 * the panel inked), its frame, samples and labels. */
#include "plot.h"

#include <math.h>
#include <string.h>

#include "plot_impl.h"

/* Legend entries and size. */
void pl_legend_measure(rnd_ctx *c, const pl_style *st, pl_panel *pp)
{
    const rnd_panel *p = pp->p;
    pp->nlegend = 0;
    pp->legend_w = pp->legend_h = 0;
    if (pp->legend_mode == RND_LEGEND_NONE)
        return;
    double maxw = 0;
    for (size_t k = 0; k < p->nser; k++) {
        if (!p->ser[k]->label)
            continue;
        pp->nlegend++;
        double w = pl_text_w(c, RND_FACE_REGULAR, st->fs_legend, p->ser[k]->label);
        if (w > maxw)
            maxw = w;
    }
    if (!pp->nlegend)
        return;
    double rowh = pl_text_h(c, st->fs_legend) * 1.15;
    pp->legend_roww = st->legend_sample + st->legend_gap + maxw;
    pp->legend_cols = 1;
    pp->legend_rows = pp->nlegend;
    double title_h = p->legend_title ? rowh : 0.0;
    double plot_h = pp->y1 > pp->y0 ? pp->y1 - pp->y0 : pp->cy1 - pp->cy0;
    /* a long legend takes columns rather than a whole side of the plot
     * (outside the plot it may use the full height) */
    double avail_h = plot_h * (pp->legend_mode == RND_LEGEND_OUTSIDE ? 1.0 : 0.6) - title_h;
    while (pp->legend_rows * rowh > avail_h && pp->legend_cols < 4 && pp->legend_rows > 1) {
        pp->legend_cols++;
        pp->legend_rows = (pp->nlegend + pp->legend_cols - 1) / pp->legend_cols;
    }
    pp->legend_w = 2 * st->legend_pad + pp->legend_cols * pp->legend_roww +
                   (pp->legend_cols - 1) * 2 * st->legend_gap;
    if (p->legend_title)
        pp->legend_w = fmax(pp->legend_w, 2 * st->legend_pad + pl_text_w(c, RND_FACE_REGULAR, st->fs_legend, p->legend_title));
    pp->legend_h = 2 * st->legend_pad * 0.75 + pp->legend_rows * rowh + title_h;
}

/* Legend sample for series s in the box [x, x + w] around baseline-mid y. */
static void legend_sample(rnd_ctx *c, const pl_style *st, const rnd_series *s, rnd_color col, double x,
                          double y, double w, double h)
{
    if (s->kind == PL_BAND || s->kind == PL_BARH) {
        pl_geo_rect(c, floor(x), floor(y - h * 0.35), floor(x + w), floor(y + h * 0.35), pl_col(col, s->alpha));
        return;
    }
    pl_lstyle ls;
    pl_line_style(st, s, col, &ls);
    double yy = floor(y) + 0.5;
    if (s->width > 0.0) {
        pl_lstyle dotst;
        const pl_lstyle *dot = pl_dot_style(s, &ls, &dotst);
        pl_geo_segment(c, x, yy, x + w, yy, &ls);
        if (dot)
            pl_geo_segment(c, x, yy, x + w, yy, dot);
    }
    if (s->kind == PL_LINE && s->marker != RND_MARKER_NONE)
        pl_geo_marker(c, x + w * 0.5, yy, s->msize * st->s, s->marker, fmax(1.0, 1.5 * st->s),
                      pl_col(col, s->alpha));
}

/* How much data a box would hide: pixels of line under it, plus a
 * twentieth of the band area under it (a band is background, a line is
 * the message). */
static double ink_under(const rnd_ctx *c, double x0, double y0, double x1, double y1)
{
    const double r[4] = {x0, y0, x1, y1};
    double sum = 0.0;
    for (size_t i = 0; i < c->npts; i++) {
        const double *q = &c->pts[5 * i];
        if (q[0] == 0.0) {
            double t0, t1;
            if (pl_clip_seg(r, q[1], q[2], q[3], q[4], &t0, &t1))
                sum += (t1 - t0) * hypot(q[3] - q[1], q[4] - q[2]) + 1.0;
        } else {
            double w = fmin(x1, q[3]) - fmax(x0, q[1]), h = fmin(y1, q[4]) - fmax(y0, q[2]);
            if (w > 0 && h > 0)
                sum += 0.05 * w * h;
        }
    }
    return sum;
}

/* Top left corner (*bx, *by) of a w x h legend: right of the plot, a
 * fixed corner, or (AUTO) the place hiding the least data, whose score
 * goes into pp->legend_score. */
static void legend_place(const rnd_ctx *c, const pl_style *st, pl_panel *pp, double w, double h, double *bx,
                         double *by)
{
    double inset = 10.0 * st->s;
    pp->legend_score = 0.0;
    if (pp->legend_mode == RND_LEGEND_OUTSIDE) {
        *bx = pp->x1 + st->aw + st->pad;
        *by = pp->y0;
    } else {
        /* candidates on a 5 x 5 grid of positions inside the plot area;
         * AUTO takes the one hiding the least data, corners preferred,
         * then the middles of the edges, then the rest */
        double l = pp->x0 + inset, r = pp->x1 - inset - w, t = pp->y0 + inset, b = pp->y1 - inset - h;
        double cand[25][2], pen[25];
        int nc = 0;
        static const int order[5] = {4, 0, 2, 1, 3}; /* right, left, middle, quarter, three quarters */
        static const int yorder[5] = {0, 4, 2, 1, 3}; /* top, bottom, middle, ... */
        for (int e = 0; e < 25; e++) {
            int ix = order[e % 5], iy = yorder[e / 5];
            cand[nc][0] = l + (r - l) * ix / 4.0;
            cand[nc][1] = t + (b - t) * iy / 4.0;
            int xedge = ix == 0 || ix == 4, yedge = iy == 0 || iy == 4;
            pen[nc] = xedge && yedge ? 0.0 : (xedge || yedge) ? (ix == 2 || iy == 2 ? 10.0 : 15.0) : 40.0;
            nc++;
        }
        int pick = 0;
        switch (pp->legend_mode) {
        case RND_LEGEND_UPPER_LEFT: pick = 1; break;
        case RND_LEGEND_LOWER_RIGHT: pick = 5; break;
        case RND_LEGEND_LOWER_LEFT: pick = 6; break;
        case RND_LEGEND_AUTO: {
            double best = PL_INF;
            for (int k = 0; k < nc; k++) {
                /* a small halo: data touching the frame is hidden too */
                double sc = ink_under(c, cand[k][0] - 3, cand[k][1] - 3, cand[k][0] + w + 3, cand[k][1] + h + 3) + pen[k];
                if (sc < best) {
                    best = sc;
                    pick = k;
                }
            }
            pp->legend_score = best - pen[pick];
            break;
        }
        default: break;
        }
        *bx = cand[pick][0];
        *by = cand[pick][1];
    }
}

void pl_legend_draw(rnd_ctx *c, const pl_style *st, pl_panel *pp, const rnd_color *cols, int canvas_w,
                    int canvas_h)
{
    const rnd_panel *p = pp->p;
    if (!pp->nlegend)
        return;
    double w = ceil(pp->legend_w), h = ceil(pp->legend_h);
    double bx = 0, by = 0;
    legend_place(c, st, pp, w, h, &bx, &by);
    /* never clipped: inside the canvas whatever the plot area's size */
    bx = floor(fmax(0.0, fmin(bx, canvas_w - w)));
    by = floor(fmax(0.0, fmin(by, canvas_h - h)));
    /* the box: a grey frame round nearly opaque white, over the data */
    int box[4] = {(int)bx, (int)by, (int)(bx + w), (int)(by + h)};
    pl_geo_clip(c, NULL);
    pl_geo_rect(c, box[0], box[1], box[2], box[3], pl_col(0xbdbdbd, 1.0));
    pl_geo_rect(c, box[0] + 1, box[1] + 1, box[2] - 1, box[3] - 1, pl_col(0xffffff, 0.92));
    memcpy(pp->out.legend, box, sizeof box);

    /* the title, then the entries down each column in the series' order */
    double rowh = pl_text_h(c, st->fs_legend) * 1.15;
    rnd_text_metrics dm;
    double mid_off = 0;
    if (rnd_text_measure(c->font, RND_FACE_REGULAR, st->fs_legend, "x", &dm) == RND_OK)
        mid_off = dm.ink_top * 0.5;
    double top = by + st->legend_pad * 0.75;
    if (p->legend_title) {
        pl_draw_text(c, RND_FACE_REGULAR, st->fs_legend, p->legend_title, bx + st->legend_pad,
                     top + rowh * 0.5 + mid_off, 0, PL_COL_TEXT, NULL);
        top += rowh;
    }
    int k = 0;
    for (size_t i = 0; i < p->nser; i++) {
        const rnd_series *s = p->ser[i];
        if (!s->label)
            continue;
        int col = k / pp->legend_rows, row = k % pp->legend_rows;
        k++;
        double ex = bx + st->legend_pad + col * (pp->legend_roww + 2 * st->legend_gap);
        double ey = top + row * rowh + rowh * 0.5; /* row middle */
        legend_sample(c, st, s, cols[i], ex, ey, st->legend_sample, rowh);
        pl_draw_text(c, RND_FACE_REGULAR, st->fs_legend, s->label, ex + st->legend_sample + st->legend_gap,
                     ey + mid_off, 0, PL_COL_TEXT, NULL);
    }
}
