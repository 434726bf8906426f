/* plot_impl.h - what the files of the plotter share; not for callers.
 *
 * plot.h is the manual; this is the inside, in the way cvode_impl.h and
 * lstate.h are for CVODE and Lua: the figure description, the rendering
 * context, the layout of a panel, and the functions one part of the
 * plotter calls in another.  Functions here are prefixed pl_; the small
 * ones on every vertex's path are static inline, so splitting the files
 * costs no calls.
 *
 * The parts, in the order a render uses them:
 *   plot.c         the figure description and its builders, the layout of
 *                  the grid of panels, the top-level render and its queries;
 *   plot_axes.c    data ranges, 1-2-5 ticks, vertical margins, the grid,
 *                  frame, ticks, tick labels, multipliers and axis labels;
 *   plot_series.c  lines, bands and reference lines as screen runs: split at
 *                  gaps, clipped, thinned, dashed; what they ink, for the legend;
 *   plot_text.c    measuring, fitting and drawing strings; the panel title
 *                  and the "no data" note;
 *   plot_legend.c  the legend's size, its place (the one hiding least) and
 *                  its drawing;
 *   plot_tess.c    screen geometry into triangles: the vertex and index
 *                  arrays, scissor commands, rectangles, markers, mitred
 *                  polylines, glyph quads, curve thinning, segment clipping;
 *   plot_gl.c      the context: GL program (whose shader reads the vertex
 *                  format below), buffers, upload and draw calls.
 *
 * Errors while building geometry are sticky in ctx->rc (the first one
 * wins); the builders return early once it is set. */
#ifndef RND_PLOT_IMPL_H
#define RND_PLOT_IMPL_H

#include <math.h>
#include <stddef.h>
#include <string.h>

#include "gl.h"
#include "plot.h"
#include "text.h"

/* NAN and INFINITY are float constants: spelled as doubles, so that
 * clang's -Wdouble-promotion stays quiet too */
#define PL_NAN ((double)NAN)
#define PL_INF ((double)INFINITY)
#define PL_DEFAULT_PANEL_W 800
#define PL_DEFAULT_PANEL_H 600

/* ---- the description (built by plot.c, only read while rendering) ------------- */

typedef enum { PL_LINE, PL_BAND, PL_HLINE, PL_VLINE, PL_BARH, PL_TEXT } pl_kind;

struct rnd_series {
    pl_kind kind;
    const double *x, *y, *y2; /* y2: the band's other edge */
    size_t n, stride;
    double at; /* hline y, vline x; barh: the bars' half height (data units) */
    double tx, ty; /* text: the point labelled (data units) */
    char *text;    /* text: the label drawn there (label, the legend's, stays NULL) */
    char *label;
    rnd_color color;
    int color_set;
    double alpha, width;
    rnd_dash dash;
    rnd_marker marker;
    double msize;
    size_t mevery;
};

struct rnd_panel {
    rnd_fig *fig;
    char *title, *xlabel, *ylabel, *legend_title;
    double xlo, xhi, ylo, yhi;
    rnd_legend_pos legend;
    int grid;
    int no_yticks; /* rnd_panel_set_yticks(p, 0) */
    int xlog2;     /* rnd_panel_set_xlog2(p, 1) */
    rnd_series **ser;
    size_t nser, cap;
};

struct rnd_fig {
    int rows, cols, w, h;
    double scale; /* <= 0: automatic */
    char *title;
    int status;
    rnd_panel *panels;
};

/* ---- the vertex format and the context ----------------------------------------------- */

/* What the fragment shader (plot_gl.c) does with a vertex: p[0] is one of
 * these, the rest of p and u, v, w, q are that mode's parameters. */
enum { PL_M_SOLID = 0, PL_M_GLYPH = 1, PL_M_LINE = 2, PL_M_BAND = 3, PL_M_MARK = 4 };

typedef struct pl_vtx {
    float x, y;    /* canvas pixels */
    float u, v, w, q; /* mode-specific distances / texel coordinates */
    unsigned char c[4];
    float p[4]; /* mode, then mode-specific parameters */
} pl_vtx;

typedef struct pl_cmd {
    size_t first, count; /* index range */
    int clip;            /* scissor on? */
    int r[4];            /* scissor x0, y0, x1, y1 */
} pl_cmd;

struct rnd_ctx {
    rnd_gl *gl;
    const rnd_glapi *api;
    rnd_font *font;
    GLuint prog, vao, vbo, ibo;
    GLint u_size, u_atlas;
    size_t vbo_cap, ibo_cap; /* bytes allocated in the GL buffers */

    pl_vtx *v;
    size_t nv, capv;
    unsigned *idx;
    size_t ni, capi;
    pl_cmd *cmd;
    size_t nc, capc;
    int clip, clip_r[4];

    double *run; /* a polyline run: x, y pairs */
    size_t nrun, caprun;
    double *brun; /* a band run: x, top, bottom triples */
    size_t nbrun, capbrun;
    double *pts; /* the panel's drawn data (pl_ink_push), for legend placement */
    size_t npts, cappts;

    rnd_canvas png; /* the canvas rnd_fig_write_png renders into, kept */
    rnd_panel_layout *lay;
    int lay_rows, lay_cols, lay_valid;
    int rc; /* first error while building geometry */
    rnd_timing timing;
    char errmsg[320];
};

void pl_ctx_fail(rnd_ctx *c, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* Upload c's vertex and index arrays and draw them into a w x h frame,
 * then wait for GL; the frame is not read back. */
int pl_gl_draw(rnd_ctx *c, int w, int h);

/* ---- geometry (plot_tess.c) ------------------------------------------------------ */

typedef struct pl_rgba {
    unsigned char c[4];
} pl_rgba;

static inline pl_rgba pl_col(rnd_color col, double alpha)
{
    pl_rgba r;
    r.c[0] = (unsigned char)(col >> 16 & 0xff);
    r.c[1] = (unsigned char)(col >> 8 & 0xff);
    r.c[2] = (unsigned char)(col & 0xff);
    r.c[3] = (unsigned char)lround(fmin(fmax(alpha, 0.0), 1.0) * 255.0);
    return r;
}

/* Room for nv more vertices and ni more indices; records RND_ENOMEM. */
int pl_geo_reserve(rnd_ctx *c, size_t nv, size_t ni);

/* Following indices use the scissor rectangle r (NULL: none). */
void pl_geo_clip(rnd_ctx *c, const int *r);

/* One vertex; room must have been reserved. */
static inline pl_vtx *pl_geo_vtx(rnd_ctx *c, double x, double y, double u, double v, double w,
                                 pl_rgba col, int mode, double p1, double p2, double p3)
{
    pl_vtx *t = &c->v[c->nv++];
    t->x = (float)x;
    t->y = (float)y;
    t->u = (float)u;
    t->v = (float)v;
    t->w = (float)w;
    t->q = 0.0f;
    memcpy(t->c, col.c, 4);
    t->p[0] = (float)mode;
    t->p[1] = (float)p1;
    t->p[2] = (float)p2;
    t->p[3] = (float)p3;
    return t;
}

/* Two triangles over vertices a, b, c, d (in order around the quad). */
static inline void pl_geo_quad(rnd_ctx *c, size_t a, size_t b, size_t cc, size_t d)
{
    unsigned *i = &c->idx[c->ni];
    i[0] = (unsigned)a;
    i[1] = (unsigned)b;
    i[2] = (unsigned)cc;
    i[3] = (unsigned)a;
    i[4] = (unsigned)cc;
    i[5] = (unsigned)d;
    c->ni += 6;
    c->cmd[c->nc - 1].count += 6;
}

typedef struct pl_lstyle {
    pl_rgba col;
    double hw;         /* half width, pixels */
    double on, period; /* dash pattern along the line; period 0: solid */
    double phase;      /* the pattern starts this far along the line */
} pl_lstyle;

/* Solid axis-aligned rectangle [x0, x1) x [y0, y1). */
void pl_geo_rect(rnd_ctx *c, double x0, double y0, double x1, double y1, pl_rgba col);
/* Marker m of radius r centred on (x, y); ow: the outline width of the
 * open shapes. */
void pl_geo_marker(rnd_ctx *c, double x, double y, double r, rnd_marker m, double ow, pl_rgba col);
/* A polyline through m >= 2 screen points q (x, y pairs), consecutive
 * points distinct. */
void pl_geo_polyline(rnd_ctx *c, const double *q, size_t m, const pl_lstyle *st);
/* A straight line segment as a polyline of two points. */
void pl_geo_segment(rnd_ctx *c, double x0, double y0, double x1, double y1, const pl_lstyle *st);

/* rnd_text_layout's callback: a glyph quad in colour col, whose ink bounds
 * are accumulated in box. */
typedef struct pl_textcb {
    rnd_ctx *c;
    pl_rgba col;
    int box[4]; /* ink bounds, accumulated */
} pl_textcb;
int pl_geo_glyph(void *user, const rnd_glyph_quad *q);

/* Thin the screen points q[0..n-1] (x, y pairs) in place to within tol
 * pixels, keeping both ends; returns how many are left.  _band: (x, top,
 * bottom) triples, a sample dropped only when both edges can do without. */
size_t pl_simplify(double *q, size_t n, double tol);
size_t pl_simplify_band(double *q, size_t n, double tol);

/* Liang-Barsky: the part t in [t0, t1] of segment a->b inside r. */
int pl_clip_seg(const double *r, double ax, double ay, double bx, double by, double *t0, double *t1);

/* ---- the layout ------------------------------------------------------------- */

typedef struct pl_style {
    double s;
    double fs_fig, fs_title, fs_label, fs_tick, fs_legend, fs_note;
    double pad_out, pad, tick_gap, tick_len;
    int aw; /* frame width, whole pixels */
    double line_w;
    double xtick_min, ytick_min; /* minimum tick spacing, pixels */
    double legend_sample, legend_pad, legend_gap;
} pl_style;

#define PL_COL_TEXT 0x1a1a1au
#define PL_COL_TICKTEXT 0x333333u
#define PL_COL_FRAME 0x3a3a3au
#define PL_COL_GRID 0xe4e4e4u
#define PL_COL_NOTE 0x8c8c8cu

#define PL_MAX_TICKS 64

typedef struct pl_axis {
    double lo, hi;
    int n;
    double v[PL_MAX_TICKS];
    char lab[PL_MAX_TICKS][40];
    double labw[PL_MAX_TICKS];
    int exp10; /* labels show v / 10^exp10; 0: plain */
    char mult[48]; /* "×10⁻³" when exp10 != 0 */
    double maxw;   /* widest label */
    int log2;      /* values are log2 of the quantity: whole ticks, labels 2^v */
} pl_axis;

static inline double ser_x(const rnd_series *s, size_t i)
{
    return s->x ? s->x[i * s->stride] : (double)i;
}

typedef struct pl_panel {
    const rnd_panel *p;
    int has_data;
    pl_axis xa, ya;
    double L, R, T, B;      /* margins within the cell */
    double cx0, cy0, cx1, cy1; /* the cell */
    int x0, y0, x1, y1;     /* plot area */
    double legend_w, legend_h;
    int legend_cols, legend_rows, nlegend;
    double legend_roww;
    int legend_mode;     /* the panel's, or OUTSIDE when AUTO found no room */
    double legend_score; /* data hidden at the chosen place (ink_under) */
    rnd_panel_layout out;
} pl_panel;

typedef struct pl_map {
    double x0, y1, sx, sy, xlo, ylo;
} pl_map;

static inline pl_map panel_map(const pl_panel *pp)
{
    pl_map m;
    m.x0 = pp->x0;
    m.y1 = pp->y1;
    m.xlo = pp->xa.lo;
    m.ylo = pp->ya.lo;
    m.sx = (pp->x1 - pp->x0) / (pp->xa.hi - pp->xa.lo);
    m.sy = (pp->y1 - pp->y0) / (pp->ya.hi - pp->ya.lo);
    return m;
}

static inline double map_x(const pl_map *m, double x) { return m->x0 + (x - m->xlo) * m->sx; }
static inline double map_y(const pl_map *m, double y) { return m->y1 - (y - m->ylo) * m->sy; }

/* ---- the parts' entry points -------------------------------------------------------- */

/* plot_axes.c */
int pl_panel_has_data(const rnd_panel *p);
/* Axis ranges from the data and the panel's limits. */
void pl_panel_ranges(const rnd_panel *p, double *xlo, double *xhi, double *ylo, double *yhi);
/* Top and bottom margins (those that do not depend on tick label widths). */
void pl_panel_vmargins(rnd_ctx *c, const pl_style *st, pl_panel *pp);
/* 1-2-5 ticks for a->lo..a->hi over len pixels, labels formatted. */
void pl_axis_ticks(rnd_ctx *c, const pl_style *st, pl_axis *a, double len, int horizontal, double label_h);
/* Grid lines inside the plot area (clip set by the caller). */
void pl_axes_grid(rnd_ctx *c, const pl_panel *pp);
/* Frame, outward ticks, tick labels, multipliers and the axis labels. */
void pl_axes_draw(rnd_ctx *c, const pl_style *st, pl_panel *pp);

/* plot_series.c */
/* Record what the legend should not hide: kind 0 a drawn segment, kind 1
 * a filled area's box. */
int pl_ink_push(rnd_ctx *c, int kind, double x0, double y0, double x1, double y1);
/* The dash pattern and width of series s in colour col, at st's scale;
 * _dot: the second pattern of dash-dot (NULL for other dashes). */
void pl_line_style(const pl_style *st, const rnd_series *s, rnd_color col, pl_lstyle *ls);
const pl_lstyle *pl_dot_style(const rnd_series *s, const pl_lstyle *ls, pl_lstyle *dot);
/* Every series of the panel, cols[i] the colour of series i: bands
 * beneath reference lines beneath lines. */
void pl_series_draw(rnd_ctx *c, const pl_style *st, const pl_panel *pp, const rnd_color *cols);

/* plot_text.c */
double pl_text_h(rnd_ctx *c, double size);
double pl_text_w(rnd_ctx *c, int face, double size, const char *s);
const char *pl_text_fit(rnd_ctx *c, int face, double size, const char *s, double maxw, char *buf, size_t len);
void pl_draw_text(rnd_ctx *c, int face, double size, const char *s, double x, double y, int rot, rnd_color col,
                  int *box);
/* The panel title and, without data, the "no data" note. */
void pl_panel_texts(rnd_ctx *c, const pl_style *st, pl_panel *pp);

/* plot_legend.c */
/* Legend entries, columns and size of the panel (pp->legend_mode). */
void pl_legend_measure(rnd_ctx *c, const pl_style *st, pl_panel *pp);
/* Place (AUTO: where it hides least of what is drawn) and draw the legend. */
void pl_legend_draw(rnd_ctx *c, const pl_style *st, pl_panel *pp, const rnd_color *cols, int canvas_w,
                    int canvas_h);

#endif
