/* plot.c - the figure description and its builders, and the top-level
 * render: the layout of the grid of panels, then each panel drawn in
 * painter's order, then one upload, the draw calls and one read back.
 *
 * One render is: layout (ranges, ticks, margins aligned across the grid),
 * geometry (every primitive becomes triangles in one CPU vertex array, in
 * painter's order: plot_axes.c, plot_series.c, plot_text.c, plot_legend.c
 * through plot_tess.c), then one upload and a handful of draw calls (one
 * per change of scissor rectangle; plot_gl.c), then one glReadPixels.
 * plot_impl.h holds what these files share. */
#include "plot.h"
#include "grow.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "plot_impl.h"

#define PL_MAX_GRID 16
/* pixels of data line an automatic legend may hide before it moves out */
#define PL_LEGEND_HIDE_MAX 12.0

/* ---- colours -------------------------------------------------------------------- */

static const rnd_color pl_palette[] = {RND_BLUE, RND_VERMILLION, RND_GREEN, RND_ORANGE,
                                       RND_PURPLE, RND_SKYBLUE, RND_BLACK, RND_YELLOW};

rnd_color rnd_palette(int i)
{
    int n = (int)(sizeof pl_palette / sizeof pl_palette[0]);
    i %= n;
    return pl_palette[i < 0 ? i + n : i];
}

rnd_color rnd_colormap(double t)
{
    /* viridis (perceptually uniform, readable with colour-vision
     * deficiencies and in grey), sampled every tenth */
    static const rnd_color v[11] = {0x440154, 0x482475, 0x414487, 0x355f8d, 0x2a788e, 0x21918c,
                                    0x22a884, 0x44bf70, 0x7ad151, 0xbddf26, 0xfde725};
    if (!(t >= 0.0))
        t = 0.0;
    if (t > 1.0)
        t = 1.0;
    t *= 0.85; /* stop before the palest yellows, which vanish on white */
    double u = t * 10.0;
    int i = (int)u;
    if (i > 9)
        i = 9;
    double f = u - i;
    rnd_color out = 0;
    for (int sh = 0; sh <= 16; sh += 8) {
        double a = (double)(v[i] >> sh & 0xff), b = (double)(v[i + 1] >> sh & 0xff);
        out |= (rnd_color)lround(a + (b - a) * f) << sh;
    }
    return out;
}

/* ---- the description ---------------------------------------------------------- */

static void fig_record(rnd_fig *f, int code)
{
    if (f && !f->status)
        f->status = code;
}

/* Replace *dst with a copy of src ("" and NULL both mean none). */
static void fig_set_str(rnd_fig *f, char **dst, const char *src)
{
    char *c = NULL;
    if (src && *src) {
        c = strdup(src);
        if (!c) {
            fig_record(f, RND_ENOMEM);
            return;
        }
    }
    free(*dst);
    *dst = c;
}

rnd_fig *rnd_fig_new(int rows, int cols)
{
    if (rows < 1 || cols < 1 || rows > PL_MAX_GRID || cols > PL_MAX_GRID)
        return NULL;
    rnd_fig *f = calloc(1, sizeof *f);
    if (!f)
        return NULL;
    f->panels = calloc((size_t)rows * (size_t)cols, sizeof *f->panels);
    if (!f->panels) {
        free(f);
        return NULL;
    }
    f->rows = rows;
    f->cols = cols;
    f->w = PL_DEFAULT_PANEL_W * cols > 1600 ? 1600 : PL_DEFAULT_PANEL_W * cols;
    f->h = PL_DEFAULT_PANEL_H * rows > 1200 ? 1200 : PL_DEFAULT_PANEL_H * rows;
    for (int i = 0; i < rows * cols; i++) {
        rnd_panel *p = &f->panels[i];
        p->fig = f;
        p->xlo = p->xhi = p->ylo = p->yhi = PL_NAN;
        p->legend = RND_LEGEND_AUTO;
        p->grid = 1;
    }
    return f;
}

void rnd_fig_free(rnd_fig *f)
{
    if (!f)
        return;
    for (int i = 0; i < f->rows * f->cols; i++) {
        rnd_panel *p = &f->panels[i];
        for (size_t k = 0; k < p->nser; k++) {
            free(p->ser[k]->label);
            free(p->ser[k]->text);
            free(p->ser[k]);
        }
        free(p->ser);
        free(p->title);
        free(p->xlabel);
        free(p->ylabel);
        free(p->legend_title);
    }
    free(f->panels);
    free(f->title);
    free(f);
}

int rnd_fig_status(const rnd_fig *f) { return f ? f->status : RND_EINVAL; }

void rnd_fig_set_size(rnd_fig *f, int w, int h)
{
    if (!f)
        return;
    if (w < 16 || h < 16 || w > 16384 || h > 16384) {
        fig_record(f, RND_EINVAL);
        return;
    }
    f->w = w;
    f->h = h;
}

void rnd_fig_set_scale(rnd_fig *f, double scale)
{
    if (f)
        f->scale = isfinite(scale) && scale > 0 ? scale : 0.0;
}

void rnd_fig_set_title(rnd_fig *f, const char *t)
{
    if (f)
        fig_set_str(f, &f->title, t);
}

rnd_panel *rnd_fig_panel(rnd_fig *f, int row, int col)
{
    if (!f)
        return NULL;
    if (row < 0 || col < 0 || row >= f->rows || col >= f->cols) {
        fig_record(f, RND_EINVAL);
        return NULL;
    }
    return &f->panels[row * f->cols + col];
}

void rnd_panel_set_title(rnd_panel *p, const char *t)
{
    if (p)
        fig_set_str(p->fig, &p->title, t);
}

void rnd_panel_set_xlabel(rnd_panel *p, const char *t)
{
    if (p)
        fig_set_str(p->fig, &p->xlabel, t);
}

void rnd_panel_set_ylabel(rnd_panel *p, const char *t)
{
    if (p)
        fig_set_str(p->fig, &p->ylabel, t);
}

static void panel_set_range(rnd_panel *p, double lo, double hi, double *dlo, double *dhi)
{
    if (!p)
        return;
    /* infinities are as good as "automatic" here; only a finite empty
     * interval is a caller's mistake */
    if (!isfinite(lo))
        lo = PL_NAN;
    if (!isfinite(hi))
        hi = PL_NAN;
    if (isfinite(lo) && isfinite(hi) && !(lo < hi)) {
        fig_record(p->fig, RND_EINVAL);
        return;
    }
    *dlo = lo;
    *dhi = hi;
}

void rnd_panel_set_xrange(rnd_panel *p, double lo, double hi)
{
    if (p)
        panel_set_range(p, lo, hi, &p->xlo, &p->xhi);
}

void rnd_panel_set_yrange(rnd_panel *p, double lo, double hi)
{
    if (p)
        panel_set_range(p, lo, hi, &p->ylo, &p->yhi);
}

void rnd_panel_set_legend(rnd_panel *p, rnd_legend_pos pos)
{
    if (p && pos >= RND_LEGEND_AUTO && pos <= RND_LEGEND_OUTSIDE)
        p->legend = pos;
}

void rnd_panel_set_legend_title(rnd_panel *p, const char *t)
{
    if (p)
        fig_set_str(p->fig, &p->legend_title, t);
}

void rnd_panel_set_grid(rnd_panel *p, int on)
{
    if (p)
        p->grid = on != 0;
}

static rnd_series *panel_add(rnd_panel *p, pl_kind kind, const char *label)
{
    if (!p)
        return NULL;
    rnd_series **ns = rnd_grow(p->ser, &p->cap, p->nser + 1, sizeof *ns, 8);
    if (!ns) {
        fig_record(p->fig, RND_ENOMEM);
        return NULL;
    }
    p->ser = ns;
    rnd_series *s = calloc(1, sizeof *s);
    if (!s) {
        fig_record(p->fig, RND_ENOMEM);
        return NULL;
    }
    if (label && *label && !(s->label = strdup(label))) {
        free(s);
        fig_record(p->fig, RND_ENOMEM);
        return NULL;
    }
    s->kind = kind;
    s->alpha = 1.0;
    s->width = 2.25;
    s->msize = 4.0;
    s->mevery = 1;
    s->stride = 1;
    p->ser[p->nser++] = s;
    return s;
}

rnd_series *rnd_panel_line(rnd_panel *p, const double *x, const double *y, size_t n, size_t stride,
                           const char *label)
{
    rnd_series *s = panel_add(p, PL_LINE, label);
    if (!s)
        return NULL;
    s->x = x;
    s->y = y;
    s->n = y ? n : 0;
    s->stride = stride ? stride : 1;
    return s;
}

rnd_series *rnd_panel_band(rnd_panel *p, const double *x, const double *ylo, const double *yhi,
                           size_t n, size_t stride, const char *label)
{
    rnd_series *s = panel_add(p, PL_BAND, label);
    if (!s)
        return NULL;
    s->x = x;
    s->y = ylo;
    s->y2 = yhi;
    s->n = ylo && yhi ? n : 0;
    s->stride = stride ? stride : 1;
    s->color = 0x808080u;
    s->color_set = 1;
    s->alpha = 0.3;
    return s;
}

static rnd_series *panel_refline(rnd_panel *p, pl_kind kind, double at, const char *label)
{
    rnd_series *s = panel_add(p, kind, label);
    if (!s)
        return NULL;
    s->at = at;
    s->color = 0x555555u;
    s->color_set = 1;
    s->width = 1.5;
    s->dash = RND_DASH_DASHED;
    return s;
}

rnd_series *rnd_panel_hline(rnd_panel *p, double y, const char *label)
{
    return panel_refline(p, PL_HLINE, y, label);
}

rnd_series *rnd_panel_vline(rnd_panel *p, double x, const char *label)
{
    return panel_refline(p, PL_VLINE, x, label);
}

rnd_series *rnd_panel_barh(rnd_panel *p, const double *y, const double *x, size_t n,
                           size_t stride, double half_height, const char *label)
{
    rnd_series *s = panel_add(p, PL_BARH, label);
    if (!s)
        return NULL;
    s->x = x;
    s->y = y;
    s->n = x && y ? n : 0;
    s->stride = stride ? stride : 1;
    s->at = half_height;
    return s;
}

rnd_series *rnd_panel_text(rnd_panel *p, double x, double y, const char *text)
{
    rnd_series *s = panel_add(p, PL_TEXT, NULL);
    if (!s)
        return NULL;
    if (!(s->text = strdup(text ? text : ""))) {
        fig_record(p->fig, RND_ENOMEM);
        return NULL; /* s stays in the panel, freed with it */
    }
    s->tx = x;
    s->ty = y;
    s->color = PL_COL_TEXT;
    s->color_set = 1;
    return s;
}

void rnd_panel_set_yticks(rnd_panel *p, int on)
{
    if (p)
        p->no_yticks = !on;
}

void rnd_panel_set_xlog2(rnd_panel *p, int on)
{
    if (p)
        p->xlog2 = !!on;
}

void rnd_series_set_color(rnd_series *s, rnd_color c)
{
    if (s) {
        s->color = c & 0xffffffu;
        s->color_set = 1;
    }
}

void rnd_series_set_width(rnd_series *s, double w)
{
    if (s && w >= 0.0 && w <= 50.0)
        s->width = w;
}

void rnd_series_set_dash(rnd_series *s, rnd_dash d)
{
    if (s && d >= RND_DASH_SOLID && d <= RND_DASH_LONG)
        s->dash = d;
}

void rnd_series_set_marker(rnd_series *s, rnd_marker m, double size)
{
    if (!s || m < RND_MARKER_NONE || m > RND_MARKER_OPEN_SQUARE)
        return;
    s->marker = m;
    if (size > 0.0 && size <= 100.0)
        s->msize = size;
}

void rnd_series_set_marker_every(rnd_series *s, size_t every)
{
    if (s)
        s->mevery = every ? every : 1;
}

/* ---- layout style ------------------------------------------------------------- */

static void style_init(pl_style *st, double s)
{
    st->s = s;
    st->fs_fig = 25.0 * s;
    st->fs_title = 21.0 * s;
    st->fs_label = 19.0 * s;
    st->fs_tick = 17.0 * s;
    st->fs_legend = 16.0 * s;
    st->fs_note = 18.0 * s;
    st->pad_out = 12.0 * s;
    st->pad = 8.0 * s;
    st->tick_gap = 5.0 * s;
    st->tick_len = 7.0 * s;
    st->aw = (int)lround(fmax(1.0, 1.3 * s));
    st->line_w = 2.25 * s;
    st->xtick_min = 70.0 * s;
    st->ytick_min = 48.0 * s;
    st->legend_sample = 36.0 * s;
    st->legend_pad = 8.0 * s;
    st->legend_gap = 8.0 * s;
}

/* ---- drawing a panel ------------------------------------------------------------- */

static void draw_panel(rnd_ctx *c, const pl_style *st, pl_panel *pp, int canvas_w, int canvas_h)
{
    const rnd_panel *p = pp->p;
    const int plot[4] = {pp->x0, pp->y0, pp->x1, pp->y1};
    c->npts = 0;

    /* colours: palette in order of the lines asking for one */
    rnd_color cols_local[64], *cols = cols_local;
    if (p->nser > 64) {
        cols = malloc(p->nser * sizeof *cols);
        if (!cols) {
            c->rc = RND_ENOMEM;
            return;
        }
    }
    int next = 0;
    for (size_t i = 0; i < p->nser; i++)
        cols[i] = p->ser[i]->color_set ? p->ser[i]->color : rnd_palette(next++);

    /* grid and data clipped to the plot area; the data over the grid */
    pl_geo_clip(c, plot);
    if (p->grid)
        pl_axes_grid(c, pp);
    pl_series_draw(c, st, pp, cols);
    /* frame, ticks and labels unclipped, over the data's ends */
    pl_geo_clip(c, NULL);
    pl_axes_draw(c, st, pp);
    pl_panel_texts(c, st, pp);
    /* the legend last: it is placed by what the rest inked */
    pl_legend_draw(c, st, pp, cols, canvas_w, canvas_h);
    if (cols != cols_local)
        free(cols);
}

/* ---- render ------------------------------------------------------------------ */

static double pl_now_ms(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec * 1e3 + (double)t.tv_nsec * 1e-6;
}

/* The figure title, centred on top; returns the height it takes. */
static double fig_title(rnd_ctx *c, const rnd_fig *f, const pl_style *st, int W)
{
    if (!f->title)
        return 0.0;
    rnd_text_metrics tm = {0};
    rnd_text_measure(c->font, RND_FACE_BOLD, st->fs_fig, "", &tm);
    char buf[512];
    const char *t = pl_text_fit(c, RND_FACE_BOLD, st->fs_fig, f->title, W - 2 * st->pad_out, buf, sizeof buf);
    double w = pl_text_w(c, RND_FACE_BOLD, st->fs_fig, t);
    pl_draw_text(c, RND_FACE_BOLD, st->fs_fig, t, 0.5 * (W - w), st->pad_out + tm.ascent, 0, PL_COL_TEXT, NULL);
    return st->pad_out + tm.ascent + tm.descent;
}

/* Each panel's cell below the title, its data ranges and the margins that
 * do not depend on tick labels; the rest of pp but the legend mode is cleared. */
static void layout_cells(rnd_ctx *c, const rnd_fig *f, pl_panel *pp, const pl_style *st, int W, int H,
                         double top)
{
    double cw = (double)W / f->cols, chh = (H - top) / f->rows;
    for (int r = 0; r < f->rows; r++)
        for (int k = 0; k < f->cols; k++) {
            pl_panel *q = &pp[r * f->cols + k];
            int mode = q->legend_mode;
            memset(q, 0, sizeof *q);
            q->legend_mode = mode;
            q->p = &f->panels[r * f->cols + k];
            q->cx0 = floor(k * cw);
            q->cx1 = floor((k + 1) * cw);
            q->cy0 = floor(top + r * chh);
            q->cy1 = floor(top + (r + 1) * chh);
            q->has_data = pl_panel_has_data(q->p);
            pl_panel_ranges(q->p, &q->xa.lo, &q->xa.hi, &q->ya.lo, &q->ya.hi);
            q->xa.log2 = q->p->xlog2;
            pl_panel_vmargins(c, st, q);
        }
}

/* Rows share top and bottom margins, so plot areas line up; then the y
 * ticks, whose label widths, with the legend outside, set L and R. */
static void layout_rows(rnd_ctx *c, const rnd_fig *f, pl_panel *pp, const pl_style *st)
{
    for (int r = 0; r < f->rows; r++) {
        double T = 0, B = 0;
        for (int k = 0; k < f->cols; k++) {
            T = fmax(T, pp[r * f->cols + k].T);
            B = fmax(B, pp[r * f->cols + k].B);
        }
        for (int k = 0; k < f->cols; k++) {
            pl_panel *q = &pp[r * f->cols + k];
            q->T = T;
            q->B = B;
            q->y0 = (int)floor(q->cy0 + T);
            q->y1 = (int)floor(q->cy1 - B);
            if (q->y1 < q->y0 + 8)
                q->y1 = q->y0 + 8;
            pl_axis_ticks(c, st, &q->ya, q->y1 - q->y0, 0, pl_text_h(c, st->fs_tick));
            q->L = st->pad_out + (q->p->ylabel ? pl_text_h(c, st->fs_label) + st->pad : 0) + q->ya.maxw + st->tick_gap +
                   st->tick_len + st->aw;
            pl_legend_measure(c, st, q);
            q->R = st->pad_out * 1.5;
            if (q->legend_mode == RND_LEGEND_OUTSIDE && q->nlegend)
                q->R += q->legend_w + st->pad;
        }
    }
}

/* Columns share left and right margins; then the x ticks, whose last label
 * may hang over the right edge: widen R once if it does. */
static void layout_cols(rnd_ctx *c, const rnd_fig *f, pl_panel *pp, const pl_style *st)
{
    for (int pass = 0; pass < 2; pass++) {
        for (int k = 0; k < f->cols; k++) {
            double L = 0, R = 0;
            for (int r = 0; r < f->rows; r++) {
                L = fmax(L, pp[r * f->cols + k].L);
                R = fmax(R, pp[r * f->cols + k].R);
            }
            for (int r = 0; r < f->rows; r++) {
                pl_panel *q = &pp[r * f->cols + k];
                q->L = L;
                q->R = R;
                q->x0 = (int)floor(q->cx0 + L);
                q->x1 = (int)floor(q->cx1 - R);
                if (q->x1 < q->x0 + 8)
                    q->x1 = q->x0 + 8;
                pl_axis_ticks(c, st, &q->xa, q->x1 - q->x0, 1, 0);
                if (q->xa.n) {
                    double last = (q->xa.v[q->xa.n - 1] - q->xa.lo) / (q->xa.hi - q->xa.lo) * (q->x1 - q->x0);
                    double hang = last + 0.5 * q->xa.labw[q->xa.n - 1] - (q->x1 - q->x0);
                    double need = hang + st->pad_out;
                    if (q->legend_mode == RND_LEGEND_OUTSIDE && q->nlegend)
                        need = fmax(need, q->legend_w + st->pad + st->pad_out);
                    if (need > q->R)
                        q->R = need;
                }
            }
        }
    }
}

/* Layout and geometry of the whole figure into c's vertex arrays.  The
 * legend mode of each panel comes in pp[i].legend_mode (the rest of pp is
 * rebuilt). */
static int fig_build(rnd_ctx *c, const rnd_fig *f, pl_panel *pp, const pl_style *st, int W, int H)
{
    /* empty arrays, opened by a command without scissor */
    int np = f->rows * f->cols;
    c->nv = c->ni = c->nc = 0;
    c->clip = -1;
    c->rc = RND_OK;
    pl_geo_clip(c, NULL);
    /* the layout: vertical margins first, since the y ticks' count (and so
     * their labels' widths, the left margin) depends on the plot height */
    layout_cells(c, f, pp, st, W, H, fig_title(c, f, st, W));
    layout_rows(c, f, pp, st);
    layout_cols(c, f, pp, st);
    /* the geometry, panel by panel, until the first error */
    for (int i = 0; i < np && !c->rc; i++)
        draw_panel(c, st, &pp[i], W, H);
    if (c->rc && !c->errmsg[0])
        pl_ctx_fail(c, "building geometry: %s", rnd_strerror(c->rc));
    return c->rc;
}

/* Keep the layout of the render for rnd_fig_layout and rnd_fig_map. */
static int keep_layout(rnd_ctx *c, const rnd_fig *f, const pl_panel *pp)
{
    int np = f->rows * f->cols;
    if (c->lay_rows * c->lay_cols < np) {
        rnd_panel_layout *nl = realloc(c->lay, (size_t)np * sizeof *nl);
        if (!nl)
            return RND_ENOMEM;
        c->lay = nl;
    }
    c->lay_rows = f->rows;
    c->lay_cols = f->cols;
    for (int i = 0; i < np; i++) {
        rnd_panel_layout *l = &c->lay[i];
        *l = pp[i].out;
        l->plot[0] = pp[i].x0;
        l->plot[1] = pp[i].y0;
        l->plot[2] = pp[i].x1;
        l->plot[3] = pp[i].y1;
        l->xlo = pp[i].xa.lo;
        l->xhi = pp[i].xa.hi;
        l->ylo = pp[i].ya.lo;
        l->yhi = pp[i].ya.hi;
        l->nxticks = pp[i].xa.n;
        l->nyticks = pp[i].ya.n;
    }
    c->lay_valid = 1;
    return RND_OK;
}

/* The figure's scale, or the automatic one from the panel size. */
static double fig_scale(const rnd_fig *f)
{
    if (f->scale > 0)
        return f->scale;
    double s = sqrt((double)f->w / f->cols * ((double)f->h / f->rows) / (PL_DEFAULT_PANEL_W * PL_DEFAULT_PANEL_H));
    return fmin(fmax(s, 0.5), 4.0);
}

int rnd_fig_render(rnd_ctx *c, const rnd_fig *f, rnd_canvas *out)
{
    if (!c || !f || !out || !c->gl || !c->font || !c->prog)
        return RND_EINVAL;
    c->errmsg[0] = '\0';
    c->lay_valid = 0;
    if (f->status) {
        pl_ctx_fail(c, "figure was built with an error: %s", rnd_strerror(f->status));
        return f->status;
    }
    /* the panels' layouts, the canvas and a GL frame of the figure's size */
    int rc = RND_OK;
    int W = f->w, H = f->h, np = f->rows * f->cols;
    pl_panel *pp = calloc((size_t)np, sizeof *pp);
    if (!pp)
        return RND_ENOMEM;
    if ((rc = rnd_canvas_alloc(out, W, H)) != RND_OK)
        goto done;
    if ((rc = rnd_gl_begin(c->gl, W, H)) != RND_OK) {
        pl_ctx_fail(c, "rnd_gl_begin: %s", rnd_gl_errmsg(c->gl));
        goto done;
    }

    /* layout and geometry on the CPU, timed apart from GL */
    double t0 = pl_now_ms();
    rnd_font_frame_begin(c->font);
    pl_style st;
    style_init(&st, fig_scale(f));
    for (int i = 0; i < np; i++)
        pp[i].legend_mode = f->panels[i].legend;
    if ((rc = fig_build(c, f, pp, &st, W, H)) != RND_OK)
        goto done;
    /* An automatic legend that could only hide data inside the plot goes
     * to the right of it instead; that changes the layout, so build again
     * (rare, and cheap beside the draw). */
    int again = 0;
    for (int i = 0; i < np; i++) {
        pl_panel *q = &pp[i];
        if (q->legend_mode == RND_LEGEND_AUTO && q->nlegend && q->legend_score > PL_LEGEND_HIDE_MAX &&
            q->legend_w < 0.4 * (q->cx1 - q->cx0)) {
            q->legend_mode = RND_LEGEND_OUTSIDE;
            again = 1;
        }
    }
    if (again && (rc = fig_build(c, f, pp, &st, W, H)) != RND_OK)
        goto done;

    /* GL: upload and draw, then read the frame back into out */
    double t1 = pl_now_ms();
    if ((rc = pl_gl_draw(c, W, H)) != RND_OK)
        goto done;
    double t2 = pl_now_ms();
    if ((rc = rnd_gl_read(c->gl, out)) != RND_OK) {
        pl_ctx_fail(c, "rnd_gl_read: %s", rnd_gl_errmsg(c->gl));
        goto done;
    }

    /* what rnd_fig_layout, rnd_fig_map and rnd_ctx_timing report */
    if ((rc = keep_layout(c, f, pp)) != RND_OK)
        goto done;
    c->timing.layout_ms = t1 - t0;
    c->timing.draw_ms = t2 - t1;
    c->timing.read_ms = pl_now_ms() - t2;
    c->timing.vertices = c->nv;
    c->timing.triangles = c->ni / 3;
    c->timing.draw_calls = c->nc;
done:
    free(pp);
    return rc;
}

int rnd_fig_write_png(rnd_ctx *c, const rnd_fig *f, const char *path, const rnd_png_meta *meta)
{
    if (!c || !f || !path)
        return RND_EINVAL;
    int rc = rnd_fig_render(c, f, &c->png);
    if (rc)
        return rc;
    rnd_png_meta m = {0};
    if (meta)
        m = *meta;
    if (!m.title)
        m.title = f->title;
    rc = rnd_png_write_file(path, &c->png, &m, NULL);
    if (rc)
        pl_ctx_fail(c, "rnd_png_write_file(%s): %s", path, rnd_strerror(rc));
    return rc;
}

int rnd_ctx_timing(const rnd_ctx *c, rnd_timing *out)
{
    if (!c || !out || !c->lay_valid)
        return RND_EINVAL;
    *out = c->timing;
    return RND_OK;
}

int rnd_fig_layout(const rnd_ctx *c, int row, int col, rnd_panel_layout *out)
{
    if (!c || !out || !c->lay_valid || row < 0 || col < 0 || row >= c->lay_rows || col >= c->lay_cols)
        return RND_EINVAL;
    *out = c->lay[row * c->lay_cols + col];
    return RND_OK;
}

int rnd_fig_map(const rnd_ctx *c, int row, int col, double x, double y, double *px, double *py)
{
    rnd_panel_layout l;
    int rc = rnd_fig_layout(c, row, col, &l);
    if (rc)
        return rc;
    if (px)
        *px = l.plot[0] + (x - l.xlo) / (l.xhi - l.xlo) * (l.plot[2] - l.plot[0]);
    if (py)
        *py = l.plot[3] - (y - l.ylo) / (l.yhi - l.ylo) * (l.plot[3] - l.plot[1]);
    return RND_OK;
}

