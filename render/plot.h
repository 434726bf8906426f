/* plot.h - figures of panels of series, rendered with GL into a canvas/PNG.
 *
 * How to use
 * ----------
 *     rnd_ctx *ctx;                                 // once per process
 *     char why[256];
 *     if (rnd_ctx_new(&ctx, why, sizeof why) < 0) ... // why names the failed call
 *
 *     rnd_fig *fig = rnd_fig_new(2, 2);             // 2 x 2 panels, 1600 x 1200
 *     rnd_fig_set_title(fig, "Saccade 10 deg, linear model");
 *     rnd_panel *p = rnd_fig_panel(fig, 0, 0);      // row 0, column 0 (top left)
 *     rnd_panel_set_title(p, "Position");
 *     rnd_panel_set_xlabel(p, "time (s)");
 *     rnd_panel_set_ylabel(p, "θ (°)");
 *     // columns of a row-major table: stride in doubles
 *     rnd_series *s = rnd_panel_line(p, &tab[T], &tab[THETA], nrows, NCOL, "model");
 *     rnd_series_set_dash(s, RND_DASH_DASHED);      // colours default to Okabe-Ito
 *     rnd_panel_band(p, xs, lo, hi, m, 1, "empirical range");
 *     rnd_panel_hline(p, 10.0, "target");
 *     rnd_panel_set_yrange(p, NAN, 12.0);           // NaN end: automatic
 *
 *     int rc = rnd_fig_write_png(ctx, fig, "out/fig.png", &meta);   // or
 *     rc = rnd_fig_render(ctx, fig, &canvas);                       // pixels
 *     rnd_fig_free(fig);                            // data arrays stay yours
 *     rnd_ctx_free(ctx);
 *
 * Processes: create the context in the worker, after fork(); a GL context
 * (and llvmpipe's threads) does not survive a fork.  One thread a context.
 *
 * Data apart from drawing: a figure is a plain description (no GL) until
 * rnd_fig_render; it can be rendered again, by any context, any number of
 * times.  The figure KEEPS THE DATA POINTERS of its series (it copies no
 * arrays): the caller keeps x/y arrays alive and unchanged until the last
 * render of the figure.  Strings (titles, labels) are copied.
 *
 * Errors while building are sticky, as in a stream: a builder that fails
 * (out of memory, a panel out of range) returns NULL and records the code in
 * the figure; every setter accepts a NULL series or panel and does nothing;
 * rnd_fig_status() and rnd_fig_render() return the first recorded code.  So
 * a figure can be built without checking each call.
 *
 * Data rules: NaN or +-Inf in x or y leave a gap in a line (and in a band,
 * and no marker); an empty series draws nothing but keeps its legend entry;
 * a panel without finite data is drawn with its labels, axes 0..1 (or the
 * ranges set) and a "no data" note.
 *
 * Look: white background, light grid, dark frame with outward ticks on
 * 1-2-5 steps chosen so tick labels never overlap, DejaVu Sans; lines
 * anti-aliased analytically in the fragment shader (no multisampling,
 * whose resolve alone costs llvmpipe more than the whole fringe); dense
 * series are thinned on screen to within 0.05 px of the data before
 * drawing (a 2,000-point saccade keeps a few hundred vertices).  Sizes below are in pixels at
 * scale 1; the scale (default: automatic from the panel size, 1 for
 * 800 x 600 pixels a panel, i.e. 1600 x 1200 for 2 x 2) multiplies fonts,
 * line widths, marker sizes and paddings. */
#ifndef RND_PLOT_H
#define RND_PLOT_H

#include <stddef.h>
#include <stdint.h>

#include "canvas.h"
#include "png.h"

/* ---- colours ---------------------------------------------------------------- */

typedef uint32_t rnd_color; /* 0xRRGGBB */

/* Okabe & Ito (2008), distinguishable with the common colour-vision
 * deficiencies; yellow is last since it is faint on white. */
#define RND_BLUE 0x0072B2u
#define RND_VERMILLION 0xD55E00u
#define RND_GREEN 0x009E73u
#define RND_ORANGE 0xE69F00u
#define RND_PURPLE 0xCC79A7u
#define RND_SKYBLUE 0x56B4E9u
#define RND_BLACK 0x000000u
#define RND_YELLOW 0xF0E442u
#define RND_GREY 0x808080u

/* Colour i (cycling) of the series palette, in the order above. */
rnd_color rnd_palette(int i);

/* A sequential colour for t in 0..1 (viridis, dark blue-purple to
 * yellow-green): for overlays keyed by a swept value, where the order of
 * the colours should say the order of the values.  NaN gives t = 0. */
rnd_color rnd_colormap(double t);

typedef enum rnd_dash {
    RND_DASH_SOLID,
    RND_DASH_DASHED,  /* 3.7 : 1.6 line widths, as matplotlib */
    RND_DASH_DOTTED,  /* 1 : 1.65 */
    RND_DASH_DASHDOT, /* 6.4 : 1.6 : 1 : 1.6 */
    RND_DASH_LONG     /* 8 : 3 */
} rnd_dash;

typedef enum rnd_marker {
    RND_MARKER_NONE,
    RND_MARKER_CIRCLE,
    RND_MARKER_SQUARE,
    RND_MARKER_DIAMOND,
    RND_MARKER_TRIANGLE,
    RND_MARKER_PLUS,
    RND_MARKER_CROSS,
    RND_MARKER_OPEN_CIRCLE,
    RND_MARKER_OPEN_SQUARE
} rnd_marker;

typedef enum rnd_legend_pos {
    RND_LEGEND_AUTO,  /* the inside corner (or edge middle) hiding least data */
    RND_LEGEND_NONE,
    RND_LEGEND_UPPER_RIGHT,
    RND_LEGEND_UPPER_LEFT,
    RND_LEGEND_LOWER_RIGHT,
    RND_LEGEND_LOWER_LEFT,
    RND_LEGEND_OUTSIDE    /* right of the plot area, space reserved */
} rnd_legend_pos;

/* ---- the rendering context -------------------------------------------------- */

typedef struct rnd_ctx rnd_ctx;

/* A GL context (gl.h; LP_NUM_THREADS as llvmpipe defaults), the DejaVu fonts, the
 * shader and reusable buffers: make one per process and pass it to every
 * render (creating it costs several figures' time, and so does the first
 * render, while llvmpipe compiles; bench_render measures both).  Owner:
 * the caller; rnd_ctx_free.  Errors: RND_EINVAL, RND_ENOMEM, RND_EGL,
 * RND_EFONT, with *out NULL and, when errmsg is not NULL, the failed
 * call named in errmsg[0..errlen-1].
 * Process-wide side effect (with glibc): malloc keeps up to 16 MB of freed
 * memory instead of returning it to the kernel after every figure
 * (mallopt M_TRIM_THRESHOLD 16 MB, M_MMAP_THRESHOLD 8 MB, so the next
 * figure does not fault the same pages in again), unless the
 * environment sets MALLOC_TRIM_THRESHOLD_ / MALLOC_MMAP_THRESHOLD_. */
int rnd_ctx_new(rnd_ctx **out, char *errmsg, size_t errlen);

/* Accepts NULL. */
void rnd_ctx_free(rnd_ctx *ctx);

/* The last failure in words, naming the failed call; "" when none. */
const char *rnd_ctx_errmsg(const rnd_ctx *ctx);

/* GL version and renderer of the context (for logs). */
const char *rnd_ctx_describe(const rnd_ctx *ctx);

/* The GL context inside ctx (borrowed: it lives as long as ctx), for
 * renderers that draw with GL themselves in the same context (eye3d.h,
 * schematic.h); NULL for a NULL ctx. */
struct rnd_gl;
struct rnd_gl *rnd_ctx_gl(rnd_ctx *ctx);

/* ---- figures ---------------------------------------------------------------- */

typedef struct rnd_fig rnd_fig;
typedef struct rnd_panel rnd_panel;
typedef struct rnd_series rnd_series;

/* A figure of rows x cols panels (1..16 each), size 800*cols x 600*rows
 * capped at 1600 x 1200 (so 2 x 2 is 1600 x 1200), automatic scale.
 * NULL when out of memory or rows/cols are out of range.  Owner: the
 * caller; rnd_fig_free (accepts NULL) frees the panels and series. */
rnd_fig *rnd_fig_new(int rows, int cols);
void rnd_fig_free(rnd_fig *fig);

/* The first error recorded while building (0 when none). */
int rnd_fig_status(const rnd_fig *fig);

/* Canvas size in pixels, 16..16384 each (else RND_EINVAL is recorded). */
void rnd_fig_set_size(rnd_fig *fig, int w, int h);
/* Multiplies fonts, widths and paddings; <= 0 restores the automatic scale
 * sqrt(panel area / (800 x 600)), clamped to 0.5..4. */
void rnd_fig_set_scale(rnd_fig *fig, double scale);
/* Bold, centred above the panels; NULL or "" for none.  Copied. */
void rnd_fig_set_title(rnd_fig *fig, const char *title);

/* Panel (row, col), row 0 at the top: owned by the figure, valid until
 * rnd_fig_free.  NULL (and RND_EINVAL recorded) when out of range. */
rnd_panel *rnd_fig_panel(rnd_fig *fig, int row, int col);

/* Texts (UTF-8, copied; NULL or "" for none).  Units belong in the
 * label: "velocity (°/s)".  Too long a text is cut with an ellipsis. */
void rnd_panel_set_title(rnd_panel *p, const char *title);
void rnd_panel_set_xlabel(rnd_panel *p, const char *label);
void rnd_panel_set_ylabel(rnd_panel *p, const char *label);

/* Axis limits; NaN for an automatic end (finite data range plus a margin
 * of 2 % for x, 5 % for y; y from the points inside a fixed x range).
 * lo >= hi with both finite records RND_EINVAL. */
void rnd_panel_set_xrange(rnd_panel *p, double lo, double hi);
void rnd_panel_set_yrange(rnd_panel *p, double lo, double hi);

/* AUTO (the default) puts the legend inside the plot where it hides the
 * least data, and to the right of the plot when every place inside would
 * hide some; many entries wrap into columns. */
void rnd_panel_set_legend(rnd_panel *p, rnd_legend_pos pos);
/* A heading over the entries, for overlays keyed by a swept value:
 * title "pulse width (ms)", entries "10", "20", ...  Copied. */
void rnd_panel_set_legend_title(rnd_panel *p, const char *title);
void rnd_panel_set_grid(rnd_panel *p, int on);               /* default on */

/* A polyline through (x[i*stride], y[i*stride]), i < n (x NULL: x = i).
 * label NULL or "": no legend entry.  Colour: the next palette colour of
 * the panel; width 2.25; solid; no markers.  The arrays are kept, not
 * copied (see above).  NULL on failure (recorded). */
rnd_series *rnd_panel_line(rnd_panel *p, const double *x, const double *y, size_t n, size_t stride,
                           const char *label);

/* A shaded band between ylo[i*stride] and yhi[i*stride] over x[i*stride]
 * (either may be the larger): an empirical range, a confidence band.
 * Grey by default, always at 30 % opacity; drawn beneath lines.  Kept, not copied. */
rnd_series *rnd_panel_band(rnd_panel *p, const double *x, const double *ylo, const double *yhi,
                           size_t n, size_t stride, const char *label);

/* Reference lines across the whole plot area at y (hline) or x (vline);
 * default dark grey, width 1.5, dashed.  They count in automatic ranges. */
rnd_series *rnd_panel_hline(rnd_panel *p, double y, const char *label);

/* Horizontal bars: bar i spans x from 0 to x[i] (either side) at height
 * y[i], half_height data units above and below it, filled in the series
 * colour (rnd_series_set_color), opaque; the legend shows a filled box.  NaN x or y: no bar.  Ranges take 0, x and y +- half_height. */
rnd_series *rnd_panel_barh(rnd_panel *p, const double *y, const double *x, size_t n,
                           size_t stride, double half_height, const char *label);

/* A text label beside the data point (x, y), in the tick font: to its
 * right and vertically centred, unless that overlaps a label placed
 * before it on the panel or leaves the plot area; then above, below, to
 * the left, and further up or down, the first free place (a label that
 * found none is drawn at the first).  So labels drawn in order never
 * overlap one another.  Not in the legend nor in the ranges.  The text is
 * copied; colour: rnd_series_set_color (default dark grey). */
rnd_series *rnd_panel_text(rnd_panel *p, double x, double y, const char *text);

/* 0: no y tick labels nor ticks (for a categorical axis labelled with
 * rnd_panel_text); default 1. */
void rnd_panel_set_yticks(rnd_panel *p, int on);

/* 1: the x data are log2 of a quantity (sample sizes N = 64, 128, ...), so
 * x ticks fall on whole numbers only and are labelled 2^x ("64", "128"),
 * never at the half steps a 1-2-5 choice would give; default 0. */
void rnd_panel_set_xlog2(rnd_panel *p, int on);
rnd_series *rnd_panel_vline(rnd_panel *p, double x, const char *label);

/* Style; all accept NULL.  Width in pixels at scale 1 (lines: 0.5..50). */
void rnd_series_set_color(rnd_series *s, rnd_color c);
void rnd_series_set_width(rnd_series *s, double width);
void rnd_series_set_dash(rnd_series *s, rnd_dash dash);
/* size: radius in pixels at scale 1 (default 4); every: draw a marker on
 * every k-th point only (default 1).  Markers alone: width 0 hides the
 * line. */
void rnd_series_set_marker(rnd_series *s, rnd_marker m, double size);
void rnd_series_set_marker_every(rnd_series *s, size_t every);

/* ---- rendering -------------------------------------------------------------- */

/* Render fig into out (allocated or resized with rnd_canvas_alloc: out must
 * be zeroed or from rnd_canvas_alloc; release with rnd_canvas_release).
 * fig is only read.  Errors: the figure's recorded status, RND_EINVAL,
 * RND_ENOMEM, RND_EGL, RND_ESIZE, RND_EFONT; rnd_ctx_errmsg tells more. */
int rnd_fig_render(rnd_ctx *ctx, const rnd_fig *fig, rnd_canvas *out);

/* Render and write a PNG file with rnd_png_write_file (png.h: a plain
 * write, not atomic; to write into place, render with rnd_fig_render and
 * encode with rnd_png_write into a sink that does).  meta may be NULL; a
 * NULL meta->title uses the figure title.  Errors: those of rnd_fig_render
 * and rnd_png_write_file (RND_EIO with errno). */
int rnd_fig_write_png(rnd_ctx *ctx, const rnd_fig *fig, const char *path, const rnd_png_meta *meta);

/* Where things went in the last figure ctx rendered, for tests and for
 * placing annotations.  Boxes are pixel rectangles {x0, y0, x1, y1},
 * [x0, x1) x [y0, y1), y down; all zero when the thing is absent. */
typedef struct rnd_panel_layout {
    int plot[4];   /* the plot area, inside the frame */
    int title[4];  /* the panel title's ink box */
    int xlabel[4]; /* the x-axis label's ink box */
    int ylabel[4]; /* the y-axis label's ink box (rotated text) */
    int legend[4]; /* the legend box, frame included */
    double xlo, xhi, ylo, yhi; /* axis ranges used (after automatic ranging) */
    int nxticks, nyticks;
} rnd_panel_layout;

/* Layout of panel (row, col) of the last rnd_fig_render by ctx.  Errors:
 * RND_EINVAL when nothing was rendered or (row, col) is out of range. */
int rnd_fig_layout(const rnd_ctx *ctx, int row, int col, rnd_panel_layout *out);

/* Where the time of the last successful rnd_fig_render by ctx went (wall
 * clock, milliseconds), and how much geometry it drew. */
typedef struct rnd_timing {
    double layout_ms; /* ranges, ticks, text layout, tessellation (CPU) */
    double draw_ms;   /* upload, draw calls, until GL finished */
    double read_ms;   /* glReadPixels into the canvas */
    size_t vertices, triangles, draw_calls;
} rnd_timing;

int rnd_ctx_timing(const rnd_ctx *ctx, rnd_timing *out);

/* Map data (x, y) of panel (row, col) of the last render to canvas pixel
 * coordinates (continuous: pixel (i, j) covers [i, i+1) x [j, j+1)). */
int rnd_fig_map(const rnd_ctx *ctx, int row, int col, double x, double y, double *px, double *py);

#endif
