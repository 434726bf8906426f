/* unit_render.c - the figure renderer, checked on its pixels.
 *
 * Renders small figures into memory and looks at what landed where: the
 * background, the frame, a known straight line, a NaN gap, text inside its
 * layout box, an empty panel; PNG to memory and to a file, read back with
 * libpng, pixels and metadata; and a few golden images compared with a
 * tolerance (GOLDEN_UPDATE=1 rewrites them: make golden).  RENDER_KEEP=dir
 * writes the other pictures into dir, to look at. */
#include <dirent.h>
#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "membuf.h"
#include "render/figure.h"
#include "render/text.h"

/* NAN and INFINITY are float constants: spelled as doubles, so that
 * clang's -Wdouble-promotion stays quiet too */
#define T_NAN ((double)NAN)
#define T_INF ((double)INFINITY)

#define GOLDEN_DIR_DEFAULT "tests/golden"

/* The LeakSanitizer suppression of OSMesa's own state is in gl_osmesa.c. */

static rnd_ctx *ctx;

/* ---- helpers --------------------------------------------------------------- */

static const unsigned char *px(const rnd_canvas *c, int x, int y) { return rnd_canvas_at(c, x, y); }

static int is_white(const rnd_canvas *c, int x, int y)
{
    const unsigned char *p = px(c, x, y);
    return p[0] == 255 && p[1] == 255 && p[2] == 255;
}

/* Largest channel difference between pixel (x, y) and colour col. */
static int col_dist(const rnd_canvas *c, int x, int y, rnd_color col)
{
    const unsigned char *p = px(c, x, y);
    int d = 0, v[3] = {(int)(col >> 16 & 0xff), (int)(col >> 8 & 0xff), (int)(col & 0xff)};
    for (int k = 0; k < 3; k++)
        if (abs(p[k] - v[k]) > d)
            d = abs(p[k] - v[k]);
    return d;
}

/* Best match to col within +-r pixels of (x, y). */
static int col_near(const rnd_canvas *c, int x, int y, int r, rnd_color col)
{
    int best = 255;
    for (int j = y - r; j <= y + r; j++)
        for (int i = x - r; i <= x + r; i++)
            if (i >= 0 && j >= 0 && i < c->w && j < c->h && col_dist(c, i, j, col) < best)
                best = col_dist(c, i, j, col);
    return best;
}

static int count_nonwhite(const rnd_canvas *c, const int *box)
{
    int n = 0;
    for (int y = box[1]; y < box[3]; y++)
        for (int x = box[0]; x < box[2]; x++)
            n += !is_white(c, x, y);
    return n;
}

static int refuse_write(void *user, const void *data, size_t len)
{
    (void)user;
    (void)data;
    (void)len;
    return -1;
}

typedef struct texts {
    char title[128], software[128], study[128], desc[128];
    int n;
} texts;

static void on_text(void *user, const char *key, const char *value)
{
    texts *t = user;
    t->n++;
    if (!strcmp(key, "Title"))
        snprintf(t->title, sizeof t->title, "%s", value);
    else if (!strcmp(key, "Software"))
        snprintf(t->software, sizeof t->software, "%s", value);
    else if (!strcmp(key, "Study"))
        snprintf(t->study, sizeof t->study, "%s", value);
    else if (!strcmp(key, "Description"))
        snprintf(t->desc, sizeof t->desc, "%s", value);
}

/* RENDER_KEEP=dir writes the pictures the checks look at, to look at them. */
static void keep(const char *name, const rnd_canvas *c)
{
    const char *dir = getenv("RENDER_KEEP");
    char path[512];
    if (!dir || !*dir)
        return;
    snprintf(path, sizeof path, "%s/%s.png", dir, name);
    if (rnd_png_write_file(path, c, NULL, NULL) != 0)
        fprintf(stderr, "render: could not keep %s\n", path);
}

/* ---- figures used by several checks ------------------------------------------ */

static double lx[101], ly[101], gy[101], ex[1];

/* One panel, fixed ranges 0..10, a straight blue line y = x, labels. */
static rnd_fig *fig_line(void)
{
    for (int i = 0; i <= 100; i++) {
        lx[i] = i * 0.1;
        ly[i] = i * 0.1;
    }
    rnd_fig *f = rnd_fig_new(1, 1);
    rnd_fig_set_size(f, 400, 300);
    rnd_panel *p = rnd_fig_panel(f, 0, 0);
    rnd_panel_set_title(p, "Straight line");
    rnd_panel_set_xlabel(p, "x (s)");
    rnd_panel_set_ylabel(p, "θ (°)");
    rnd_panel_set_xrange(p, 0, 10);
    rnd_panel_set_yrange(p, 0, 10);
    rnd_panel_set_legend(p, RND_LEGEND_NONE);
    rnd_series *s = rnd_panel_line(p, lx, ly, 101, 1, "y = x");
    rnd_series_set_color(s, RND_BLUE);
    return f;
}

/* ---- checks ---------------------------------------------------------------- */

static void check_errors(void)
{
    for (int c = 0; c >= -8; c--)
        CHECK(rnd_strerror(c) && *rnd_strerror(c), "rnd_strerror(%d) names the code", c);
    CHECK(rnd_fig_new(0, 1) == NULL, "0 rows refused");
    CHECK(rnd_fig_new(1, 17) == NULL, "17 columns refused");

    rnd_fig *f = rnd_fig_new(1, 2);
    CHECK(f != NULL, "rnd_fig_new(1, 2)");
    CHECK(rnd_fig_status(f) == 0, "fresh figure has no error");
    CHECK(rnd_fig_panel(f, 1, 0) == NULL, "panel out of range is NULL");
    CHECK(rnd_fig_status(f) == RND_EINVAL, "and is recorded: %d", rnd_fig_status(f));
    /* setters on NULL do nothing */
    rnd_panel_set_title(NULL, "x");
    rnd_series_set_color(NULL, 0);
    CHECK(rnd_panel_line(NULL, lx, ly, 3, 1, "x") == NULL, "line on NULL panel is NULL");
    rnd_canvas c = {0};
    CHECK(rnd_fig_render(ctx, f, &c) == RND_EINVAL, "render returns the recorded error");
    rnd_fig_free(f);

    f = rnd_fig_new(1, 1);
    rnd_panel_set_xrange(rnd_fig_panel(f, 0, 0), 2.0, 1.0);
    CHECK(rnd_fig_status(f) == RND_EINVAL, "empty x range refused");
    rnd_fig_free(f);
    rnd_fig_free(NULL);
    rnd_canvas_release(&c);
    rnd_canvas_release(NULL);
}

static void check_pixels(void)
{
    rnd_fig *f = fig_line();
    rnd_canvas c = {0};
    int rc = rnd_fig_render(ctx, f, &c);
    CHECK(rc == 0, "render: %s %s", rnd_strerror(rc), rnd_ctx_errmsg(ctx));
    if (rc)
        goto done;
    keep("line", &c);
    CHECK(c.w == 400 && c.h == 300 && c.stride == 1200, "canvas 400x300, stride %d", c.stride);
    CHECK(is_white(&c, 0, 0) && is_white(&c, 399, 299) && is_white(&c, 399, 0), "corners are background");

    rnd_panel_layout l;
    CHECK(rnd_fig_layout(ctx, 0, 0, &l) == 0, "layout of panel 0,0");
    CHECK(rnd_fig_layout(ctx, 1, 0, &l) == RND_EINVAL, "no panel 1,0");
    rnd_fig_layout(ctx, 0, 0, &l);
    CHECK(l.plot[0] > 20 && l.plot[2] < 400 && l.plot[1] > 10 && l.plot[3] < 290 && l.plot[0] < l.plot[2],
          "plot area inside the canvas: %d %d %d %d", l.plot[0], l.plot[1], l.plot[2], l.plot[3]);
    CHECK(l.xlo == 0 && l.xhi == 10 && l.ylo == 0 && l.yhi == 10, "fixed ranges kept");
    CHECK(l.nxticks >= 3 && l.nxticks <= 11 && l.nyticks >= 3 && l.nyticks <= 11, "ticks: %d x, %d y",
          l.nxticks, l.nyticks);

    /* the frame: dark just outside the plot area on all four sides */
    int my = (l.plot[1] + l.plot[3]) / 2, mx = (l.plot[0] + l.plot[2]) / 2;
    CHECK(col_dist(&c, l.plot[0] - 1, my + 7, 0x3a3a3a) < 8, "left frame at x = %d", l.plot[0] - 1);
    CHECK(col_dist(&c, l.plot[2], my + 7, 0x3a3a3a) < 8, "right frame at x = %d", l.plot[2]);
    CHECK(col_dist(&c, mx + 7, l.plot[1] - 1, 0x3a3a3a) < 8, "top frame at y = %d", l.plot[1] - 1);
    CHECK(col_dist(&c, mx + 7, l.plot[3], 0x3a3a3a) < 8, "bottom frame at y = %d", l.plot[3]);
    CHECK(col_dist(&c, l.plot[0] + 3, l.plot[1] + 3, 0x3a3a3a) > 100, "no frame inside");

    /* the line y = x passes through its mapped pixels, and only there */
    for (double v = 1.0; v < 9.5; v += 1.5) {
        double X, Y;
        rnd_fig_map(ctx, 0, 0, v, v, &X, &Y);
        /* independently: the documented mapping of the plot rectangle */
        double X2 = l.plot[0] + v / 10.0 * (l.plot[2] - l.plot[0]);
        double Y2 = l.plot[3] - v / 10.0 * (l.plot[3] - l.plot[1]);
        CHECK_NEAR(X, X2, 1e-9, "map x");
        CHECK_NEAR(Y, Y2, 1e-9, "map y");
        /* a 1.1 px diagonal line (scale 0.5) covers the pixel it passes
         * through, or fully one of its neighbours */
        CHECK(col_near(&c, (int)X, (int)Y, 1, RND_BLUE) < 48, "line at data (%g, %g) = pixel (%d, %d): dist %d", v,
              v, (int)X, (int)Y, col_near(&c, (int)X, (int)Y, 1, RND_BLUE));
        CHECK(col_near(&c, (int)X, (int)Y - 12, 2, RND_BLUE) > 150, "no line 12 px above (%g, %g)", v, v);
    }

    /* texts inside their boxes; outside them, background */
    const int *boxes[3] = {l.title, l.xlabel, l.ylabel};
    const char *names[3] = {"title", "x label", "y label"};
    for (int k = 0; k < 3; k++) {
        const int *b = boxes[k];
        int area = (b[2] - b[0]) * (b[3] - b[1]);
        CHECK(area > 50, "%s box has an area (%d)", names[k], area);
        int ink = count_nonwhite(&c, b);
        CHECK(ink > area / 8, "%s drawn in its box: %d of %d pixels", names[k], ink, area);
    }
    int above[4] = {l.title[0], l.title[1] - 6, l.title[2], l.title[1] - 1};
    CHECK(above[1] < 0 || count_nonwhite(&c, above) == 0, "nothing just above the title");
    CHECK(l.ylabel[3] - l.ylabel[1] > l.ylabel[2] - l.ylabel[0], "y label is rotated (taller than wide)");
    CHECK(l.ylabel[2] < l.plot[0] && l.xlabel[1] > l.plot[3] && l.title[3] < l.plot[1],
          "labels outside the plot area");

    /* the same figure again, after a larger one in between: identical */
    rnd_canvas c2 = {0}, big = {0};
    rnd_fig *g = rnd_fig_new(2, 2);
    rnd_panel_line(rnd_fig_panel(g, 1, 1), lx, ly, 101, 1, NULL);
    CHECK(rnd_fig_render(ctx, g, &big) == 0 && big.w == 1600 && big.h == 1200, "1600x1200 in between");
    CHECK(rnd_fig_render(ctx, f, &c2) == 0, "small again");
    CHECK(c2.w == c.w && c2.h == c.h && memcmp(c.pixels, c2.pixels, (size_t)c.h * (size_t)c.stride) == 0,
          "rendering is deterministic across target sizes");
    rnd_fig_free(g);
    rnd_canvas_release(&c2);
    rnd_canvas_release(&big);
done:
    rnd_fig_free(f);
    rnd_canvas_release(&c);
}

static void check_gaps_and_empty(void)
{
    /* y = 5 with a NaN and an Inf in the middle: two pieces of line */
    for (int i = 0; i <= 100; i++)
        gy[i] = 5.0;
    gy[49] = T_NAN;
    gy[50] = T_NAN;
    gy[51] = T_INF;
    rnd_fig *f = rnd_fig_new(1, 2);
    rnd_fig_set_size(f, 600, 300);
    rnd_panel *p = rnd_fig_panel(f, 0, 0);
    rnd_panel_set_xrange(p, 0, 10);
    rnd_panel_set_yrange(p, 0, 10);
    rnd_series_set_color(rnd_panel_line(p, lx, gy, 101, 1, NULL), RND_VERMILLION);
    rnd_panel_set_grid(p, 0);
    rnd_panel *e = rnd_fig_panel(f, 0, 1);
    rnd_panel_set_title(e, "Nothing here");
    rnd_panel_set_xlabel(e, "x");
    rnd_panel_line(e, ex, ex, 0, 1, "empty");
    rnd_panel_line(e, NULL, NULL, 5, 1, "null data");
    rnd_canvas c = {0};
    int rc = rnd_fig_render(ctx, f, &c);
    CHECK(rc == 0, "render with NaN, Inf and empty series: %s %s", rnd_strerror(rc), rnd_ctx_errmsg(ctx));
    if (rc)
        goto done;
    keep("gaps", &c);
    double X, Y;
    rnd_fig_map(ctx, 0, 0, 5.0, 5.0, &X, &Y);
    CHECK(col_near(&c, (int)X, (int)Y, 1, RND_VERMILLION) > 150, "gap at x = 5 (NaN, Inf)");
    rnd_fig_map(ctx, 0, 0, 3.0, 5.0, &X, &Y);
    CHECK(col_near(&c, (int)X, (int)Y, 1, RND_VERMILLION) < 30, "line left of the gap");
    rnd_fig_map(ctx, 0, 0, 7.0, 5.0, &X, &Y);
    CHECK(col_near(&c, (int)X, (int)Y, 1, RND_VERMILLION) < 30, "line right of the gap");

    rnd_panel_layout l;
    rnd_fig_layout(ctx, 0, 1, &l);
    CHECK(l.xlo == 0 && l.xhi == 1 && l.ylo == 0 && l.yhi == 1, "empty panel gets 0..1 axes");
    CHECK(l.nxticks >= 2 && l.nyticks >= 2, "and ticks on them");
    int mid[4] = {(l.plot[0] + l.plot[2]) / 2 - 40, (l.plot[1] + l.plot[3]) / 2 - 12,
                  (l.plot[0] + l.plot[2]) / 2 + 40, (l.plot[1] + l.plot[3]) / 2 + 12};
    CHECK(count_nonwhite(&c, mid) > 30, "\"no data\" written in the empty panel");
    CHECK(count_nonwhite(&c, l.title) > 30, "empty panel keeps its title");
    CHECK(l.legend[2] > l.legend[0], "empty series keep their legend entries");
done:
    rnd_fig_free(f);
    rnd_canvas_release(&c);
}

static void check_legend(void)
{
    /* a long legend over data that fills the plot: moved out, never clipped */
    static double x[50], y[10][50];
    static char lab[10][40];
    rnd_fig *f = rnd_fig_new(1, 1);
    rnd_fig_set_size(f, 500, 300);
    rnd_panel *p = rnd_fig_panel(f, 0, 0);
    for (int k = 0; k < 10; k++) {
        for (int i = 0; i < 50; i++) {
            x[i] = i;
            y[k][i] = sin(i * 0.3 + k) + k * 0.2;
        }
        snprintf(lab[k], sizeof lab[k], "series number %d", k);
        rnd_panel_line(p, x, y[k], 50, 1, lab[k]);
    }
    rnd_canvas c = {0};
    int rc = rnd_fig_render(ctx, f, &c);
    CHECK(rc == 0, "render legend figure: %s", rnd_strerror(rc));
    keep("legend", &c);
    rnd_panel_layout l;
    rnd_fig_layout(ctx, 0, 0, &l);
    CHECK(l.legend[0] >= 0 && l.legend[1] >= 0 && l.legend[2] <= c.w && l.legend[3] <= c.h,
          "legend inside the canvas: %d %d %d %d", l.legend[0], l.legend[1], l.legend[2], l.legend[3]);
    CHECK(l.legend[2] - l.legend[0] > 40 && l.legend[3] - l.legend[1] > 20, "legend has a size");
    rnd_fig_free(f);
    rnd_canvas_release(&c);
}

/* Data that would break a careless renderer: each must render (rc 0). */
/* Spans within rounding of their values (review finding: the tick loop
 * never ended once k + 1 == k, and wrote past the tick arrays): a flat
 * metric that differs in the last bit, and a big offset with a small span. */
static void check_rounding_spans(void)
{
    static double x5[5] = {0, 1, 2, 3, 4}, ulp[5], off[5], xo[5];
    for (int i = 0; i < 5; i++) {
        ulp[i] = i % 2 ? nextafter(10.0, 20.0) : 10.0;
        off[i] = 1e16 + 2.0 * i;
        xo[i] = 1e16 + 2.0 * i;
    }
    rnd_fig *f = rnd_fig_new(1, 3);
    rnd_fig_set_size(f, 480, 200);
    rnd_panel_line(rnd_fig_panel(f, 0, 0), x5, ulp, 5, 1, "last bit");
    rnd_panel_line(rnd_fig_panel(f, 0, 1), x5, off, 5, 1, "1e16 + 2i");
    rnd_panel_line(rnd_fig_panel(f, 0, 2), xo, x5, 5, 1, "x at 1e16");
    rnd_canvas c = {0};
    int rc = rnd_fig_render(ctx, f, &c);
    CHECK(rc == 0, "rounding-level spans render: %s %s", rnd_strerror(rc), rnd_ctx_errmsg(ctx));
    rnd_panel_layout l;
    for (int k = 0; k < 3 && rc == 0; k++) {
        rnd_fig_layout(ctx, 0, k, &l);
        CHECK(l.nyticks >= 1 && l.nyticks <= 64 && l.nxticks >= 1 && l.nxticks <= 64,
              "panel %d: %d x ticks, %d y ticks", k, l.nxticks, l.nyticks);
    }
    rnd_canvas_release(&c);
    rnd_fig_free(f);
}

static void check_hostile(void)
{
    static double big[6] = {1e300, -1e300, 1e300, 5, -5, 1e-300};
    static double huge[4] = {DBL_MAX, -DBL_MAX, 0.0, DBL_MAX};
    static double tiny[6] = {1e-300, 2e-300, 3e-300, 4e-300, 5e-300, 6e-300};
    static double cst[6] = {3, 3, 3, 3, 3, 3};
    static double nan6[6] = {T_NAN, T_NAN, T_NAN, T_NAN, T_NAN, T_NAN};
    static double zig[2000], zx[2000], many[3000];
    for (int i = 0; i < 2000; i++) {
        zx[i] = i % 2 ? 1.0 : 0.0; /* x back and forth: bands overlap themselves */
        zig[i] = i % 3 ? 1.0 : -1.0;
    }
    for (int i = 0; i < 3000; i++)
        many[i] = sin(i * 0.01) * 1e6 + 1e9; /* huge offset, small span */
    const char *longlabel =
        "a label far too long to fit under any panel of this little figure, which must be cut with an ellipsis "
        "rather than run over its neighbours";
    rnd_fig *f = rnd_fig_new(3, 3);
    rnd_fig_set_size(f, 480, 360);
    rnd_panel *p = rnd_fig_panel(f, 0, 0);
    rnd_panel_line(p, big, big + 1, 5, 1, "±1e300");
    rnd_panel_line(p, huge, huge + 1, 3, 1, NULL);
    p = rnd_fig_panel(f, 0, 1);
    rnd_panel_line(p, tiny, tiny, 6, 1, "1e-300");
    p = rnd_fig_panel(f, 0, 2);
    rnd_panel_line(p, cst, cst, 6, 1, "constant");
    rnd_panel_set_xlabel(p, longlabel);
    rnd_panel_set_title(p, longlabel);
    p = rnd_fig_panel(f, 1, 0);
    rnd_panel_line(p, nan6, nan6, 6, 1, "all NaN");
    rnd_panel_band(p, nan6, nan6, nan6, 6, 1, "NaN band");
    p = rnd_fig_panel(f, 1, 1);
    rnd_panel_band(p, zx, zig, zig + 1, 1999, 1, NULL);
    rnd_series_set_marker(rnd_panel_line(p, zx, zig, 2000, 1, NULL), RND_MARKER_CROSS, 3);
    p = rnd_fig_panel(f, 1, 2);
    rnd_panel_line(p, NULL, many, 3000, 1, "offset 1e9");
    rnd_panel_set_ylabel(p, longlabel);
    p = rnd_fig_panel(f, 2, 0);
    rnd_panel_set_xrange(p, 1e-3, 2e-3); /* the data are all outside */
    rnd_panel_line(p, lx, ly, 101, 1, "outside");
    rnd_panel_hline(p, T_INF, "inf line");
    p = rnd_fig_panel(f, 2, 1);
    rnd_panel_set_yrange(p, -1e-12, 1e-12);
    rnd_panel_line(p, lx, ly, 101, 1, "steep");
    rnd_panel_set_legend(p, RND_LEGEND_OUTSIDE);
    p = rnd_fig_panel(f, 2, 2);
    rnd_series *s = rnd_panel_line(p, lx, ly, 101, 1, "markers only");
    rnd_series_set_width(s, 0);
    rnd_series_set_marker(s, RND_MARKER_DIAMOND, 60);
    rnd_series_set_marker_every(s, 10);
    rnd_canvas c = {0};
    int rc = rnd_fig_render(ctx, f, &c);
    CHECK(rc == 0, "hostile data render: %s %s", rnd_strerror(rc), rnd_ctx_errmsg(ctx));
    keep("hostile", &c);
    rnd_panel_layout l;
    for (int r = 0; r < 3 && rc == 0; r++)
        for (int k = 0; k < 3; k++) {
            rnd_fig_layout(ctx, r, k, &l);
            CHECK(l.xlo < l.xhi && l.ylo < l.yhi && isfinite(l.xhi - l.xlo) && isfinite(l.yhi - l.ylo),
                  "panel %d,%d has a finite, non-empty range [%g, %g] x [%g, %g]", r, k, l.xlo, l.xhi, l.ylo, l.yhi);
            CHECK(l.legend[2] <= c.w && l.legend[3] <= c.h && l.legend[0] >= 0 && l.legend[1] >= 0,
                  "panel %d,%d legend inside the canvas", r, k);
            CHECK(l.xlabel[2] <= c.w && l.title[2] <= c.w && l.xlabel[0] >= 0 && l.title[0] >= 0,
                  "panel %d,%d texts inside the canvas", r, k);
        }
    /* the cut title stays inside its cell */
    rnd_fig_layout(ctx, 0, 2, &l);
    CHECK(l.title[2] - l.title[0] <= c.w / 3, "long title cut to its cell: %d px", l.title[2] - l.title[0]);
    rnd_fig_free(f);
    rnd_canvas_release(&c);
}

static void check_text(void)
{
    rnd_font *font = NULL;
    int rc = rnd_font_new(NULL, NULL, &font);
    CHECK(rc == 0, "rnd_font_new: %s", rnd_strerror(rc));
    if (rc)
        return;
    rnd_text_metrics m, m2;
    CHECK(rnd_text_measure(font, RND_FACE_REGULAR, 16, "θ (°) µm² −1", &m) == 0, "measure UTF-8");
    CHECK(m.width > 40 && m.width < 200, "width %g", m.width);
    CHECK(m.ascent > 10 && m.descent > 2 && m.ink_top > 8, "metrics %g %g %g", m.ascent, m.descent, m.ink_top);
    CHECK(rnd_text_measure(font, RND_FACE_REGULAR, 32, "θ (°) µm² −1", &m2) == 0, "measure at 32 px");
    CHECK_REL(m2.width, 2.0 * m.width, 0.1, "width scales with size");
    CHECK(rnd_text_measure(font, RND_FACE_BOLD, 16, "bold", &m2) == 0, "bold face");
    /* malformed UTF-8 is replaced, not fatal */
    CHECK(rnd_text_measure(font, RND_FACE_REGULAR, 16, "a\xff\xc3(b\xe2\x82", &m) == 0, "malformed UTF-8");
    CHECK(rnd_text_measure(font, RND_FACE_REGULAR, 16, "", &m) == 0 && m.width == 0, "empty string");
    CHECK(rnd_text_measure(font, RND_FACE_REGULAR, 0.0, "x", &m) == RND_EINVAL, "size 0 refused");
    rnd_font_free(font);
    rnd_font_free(NULL);
    CHECK(rnd_font_new("/nonexistent/font.ttf", NULL, &font) == RND_EFONT && font == NULL, "missing font");
}

static void check_png(void)
{
    rnd_fig *f = fig_line();
    rnd_canvas c = {0}, back = {0};
    membuf mb = {0};
    int rc = rnd_fig_render(ctx, f, &c);
    CHECK(rc == 0, "render for PNG");
    if (rc)
        goto done;
    rnd_png_meta meta = {"Trajectory θ(t)", NULL, "unit-test study", "a straight line", NULL};
    rc = rnd_png_write(&c, &meta, NULL, mem_write, &mb);
    CHECK(rc == 0, "PNG to memory: %s", rnd_strerror(rc));
    CHECK(mb.n > 1000 && mb.n < 200000, "PNG size %zu", mb.n);
    CHECK(mb.n > 8 && memcmp(mb.p, "\x89PNG\r\n\x1a\n", 8) == 0, "PNG signature");
    /* 8-bit RGB: IHDR bit depth 8, colour type 2 */
    CHECK(mb.n > 26 && mb.p[24] == 8 && mb.p[25] == 2, "IHDR: 8-bit RGB (depth %d, type %d)", mb.p[24], mb.p[25]);
    texts t = {0};
    rc = rnd_png_read(mb.p, mb.n, &back, on_text, &t);
    CHECK(rc == 0, "read back: %s", rnd_strerror(rc));
    CHECK(back.w == c.w && back.h == c.h, "same size");
    int same = back.w == c.w && back.h == c.h;
    for (int y = 0; same && y < c.h; y++)
        same = memcmp(rnd_canvas_at(&c, 0, y), rnd_canvas_at(&back, 0, y), (size_t)c.w * 3) == 0;
    CHECK(same, "same pixels after PNG round trip");
    CHECK(!strcmp(t.title, "Trajectory θ(t)"), "Title (UTF-8, iTXt): \"%s\"", t.title);
    CHECK(!strncmp(t.software, "saccade ", 8), "Software: \"%s\"", t.software);
    CHECK(!strcmp(t.study, "unit-test study"), "Study: \"%s\"", t.study);
    CHECK(!strcmp(t.desc, "a straight line"), "Description: \"%s\"", t.desc);

    /* a sink that refuses: an error, no crash */
    CHECK(rnd_png_write(&c, NULL, NULL, refuse_write, NULL) == RND_EIO, "refusing sink gives RND_EIO");
    CHECK(rnd_png_read(mb.p, 100, &back, NULL, NULL) == RND_EPNG, "truncated PNG refused");
    CHECK(rnd_png_read("not a png at all", 16, &back, NULL, NULL) == RND_EPNG, "non-PNG refused");

    /* to a file */
    char dir[] = "/tmp/unit_render.XXXXXX";
    if (!mkdtemp(dir)) {
        CHECK(0, "mkdtemp: %s", strerror(errno));
        goto done;
    }
    char path[256];
    snprintf(path, sizeof path, "%s/fig.png", dir);
    rc = rnd_fig_write_png(ctx, f, path, &meta);
    CHECK(rc == 0, "rnd_fig_write_png: %s %s", rnd_strerror(rc), rnd_ctx_errmsg(ctx));
    rnd_canvas_release(&back);
    memset(&t, 0, sizeof t);
    CHECK(rnd_png_read_file(path, &back, on_text, &t) == 0 && back.w == 400, "file reads back");
    CHECK(!strcmp(t.study, "unit-test study"), "file metadata");
    /* a plain writer: over a longer file, exactly the encoder's bytes */
    FILE *fp = fopen(path, "wb");
    for (int k = 0; fp && k < 3; k++)
        fwrite(mb.p, 1, mb.n, fp);
    if (fp)
        fclose(fp);
    rc = rnd_png_write_file(path, &c, &meta, NULL);
    CHECK(rc == 0, "rnd_png_write_file over a file: %s", rnd_strerror(rc));
    unsigned char *got = malloc(mb.n + 1);
    size_t ngot = 0;
    if (got && (fp = fopen(path, "rb"))) {
        ngot = fread(got, 1, mb.n + 1, fp);
        fclose(fp);
    }
    CHECK(got && ngot == mb.n && memcmp(got, mb.p, mb.n) == 0,
          "file truncated and equal to the PNG in memory (%zu bytes, %zu expected)", ngot, mb.n);
    free(got);
    /* bad arguments and a missing directory create nothing */
    rnd_canvas none = {0};
    snprintf(path, sizeof path, "%s/empty.png", dir);
    CHECK(rnd_png_write_file(path, &none, NULL, NULL) == RND_EINVAL && access(path, F_OK) != 0,
          "empty canvas: RND_EINVAL, no file");
    snprintf(path, sizeof path, "%s/no/such/dir/fig.png", dir);
    errno = 0;
    CHECK(rnd_png_write_file(path, &c, NULL, NULL) == RND_EIO && errno == ENOENT, "missing directory: RND_EIO, ENOENT");
    int entries = 0;
    DIR *d = opendir(dir);
    struct dirent *de;
    while (d && (de = readdir(d)))
        if (de->d_name[0] != '.')
            entries++;
    if (d)
        closedir(d);
    CHECK(entries == 1, "only fig.png in the directory (%d entries)", entries);
    snprintf(path, sizeof path, "%s/fig.png", dir);
    unlink(path);
    rmdir(dir);
done:
    free(mb.p);
    rnd_fig_free(f);
    rnd_canvas_release(&c);
    rnd_canvas_release(&back);
}

/* ---- golden images ----------------------------------------------------------- */

#define GN 400
static double gt[GN], gth[GN], gv[GN], gf1[GN], gf2[GN], gn1[GN], ga1[GN];
static double ms_a[10], ms_v[10], ms_lo[10], ms_hi[10], sc_x[80], sc_y[80];

static void golden_data(void)
{
    for (int i = 0; i < GN; i++) {
        double t = 0.2 * i / (GN - 1), z = (t - 0.05) / 0.01;
        gt[i] = t;
        gth[i] = 10.0 / (1.0 + exp(-z));
        gv[i] = 1000.0 * exp(-z) / pow(1.0 + exp(-z), 2);
        gf1[i] = 20.0 + 40.0 * exp(-pow((t - 0.045) / 0.008, 2));
        gf2[i] = 20.0 - 10.0 * exp(-pow((t - 0.05) / 0.01, 2));
        gn1[i] = t > 0.04 && t < 0.06 ? 1.0 : 0.25;
        ga1[i] = 0.25 + 0.7 * exp(-pow((t - 0.055) / 0.012, 2));
    }
    gth[200] = T_NAN; /* a gap, on purpose */
    for (int i = 0; i < 10; i++) {
        ms_a[i] = 2.0 * (i + 1);
        ms_v[i] = 650.0 * (1.0 - exp(-ms_a[i] / 12.0));
        ms_lo[i] = 0.8 * ms_v[i];
        ms_hi[i] = 1.2 * ms_v[i];
    }
    for (int i = 0; i < 80; i++) {
        sc_x[i] = 1e-5 * (0.5 + i / 79.0);
        sc_y[i] = -1e5 + 3e5 * exp(-pow((sc_x[i] - 1e-5) / 2e-6, 2));
    }
}

/* The thesis four-panel layout, small. */
static rnd_fig *golden_four(void)
{
    rnd_fig *f = rnd_fig_new(2, 2);
    rnd_fig_set_size(f, 400, 300);
    rnd_fig_set_title(f, "Saccade 10°");
    rnd_panel *p = rnd_fig_panel(f, 0, 0);
    rnd_panel_set_title(p, "Position");
    rnd_panel_set_xlabel(p, "t (s)");
    rnd_panel_set_ylabel(p, "θ (°)");
    rnd_panel_line(p, gt, gth, GN, 1, NULL);
    rnd_panel_hline(p, 10.0, NULL);
    p = rnd_fig_panel(f, 0, 1);
    rnd_panel_set_title(p, "Phase");
    rnd_panel_set_xlabel(p, "θ (°)");
    rnd_panel_set_ylabel(p, "dθ/dt (°/s)");
    rnd_panel_line(p, gth, gv, GN, 1, NULL);
    p = rnd_fig_panel(f, 1, 0);
    rnd_panel_set_title(p, "Tendon force");
    rnd_panel_set_xlabel(p, "t (s)");
    rnd_panel_set_ylabel(p, "F (gf)");
    rnd_panel_line(p, gt, gf1, GN, 1, "Ft1");
    rnd_series_set_dash(rnd_panel_line(p, gt, gf2, GN, 1, "Ft2"), RND_DASH_DASHED);
    p = rnd_fig_panel(f, 1, 1);
    rnd_panel_set_title(p, "Innervation");
    rnd_panel_set_xlabel(p, "t (s)");
    rnd_panel_line(p, gt, gn1, GN, 1, "n1");
    rnd_series_set_dash(rnd_panel_line(p, gt, ga1, GN, 1, "a1"), RND_DASH_DOTTED);
    return f;
}

/* A metric against a parameter: markers, a reference band, a legend. */
static rnd_fig *golden_metric(void)
{
    rnd_fig *f = rnd_fig_new(1, 1);
    rnd_fig_set_size(f, 400, 300);
    rnd_panel *p = rnd_fig_panel(f, 0, 0);
    rnd_panel_set_title(p, "Main sequence");
    rnd_panel_set_xlabel(p, "amplitude (°)");
    rnd_panel_set_ylabel(p, "peak velocity (°/s)");
    rnd_panel_band(p, ms_a, ms_lo, ms_hi, 10, 1, "literature ±20 %");
    rnd_series *s = rnd_panel_line(p, ms_a, ms_v, 10, 1, "model");
    rnd_series_set_marker(s, RND_MARKER_CIRCLE, 4);
    s = rnd_panel_line(p, ms_a, ms_hi, 10, 1, "upper");
    rnd_series_set_width(s, 0);
    rnd_series_set_marker(s, RND_MARKER_OPEN_SQUARE, 4);
    rnd_panel_vline(p, 10.0, "10°");
    return f;
}

/* Scientific axes, negative values, dash-dot, fixed range cutting data. */
static rnd_fig *golden_axes(void)
{
    rnd_fig *f = rnd_fig_new(1, 1);
    rnd_fig_set_size(f, 400, 300);
    rnd_fig_set_scale(f, 0.6);
    rnd_panel *p = rnd_fig_panel(f, 0, 0);
    rnd_panel_set_title(p, "Force–length, clipped above");
    rnd_panel_set_xlabel(p, "length (m)");
    rnd_panel_set_ylabel(p, "force (N)");
    rnd_panel_set_yrange(p, T_NAN, 1.5e5);
    rnd_series *s = rnd_panel_line(p, sc_x, sc_y, 80, 1, "F(l)");
    rnd_series_set_dash(s, RND_DASH_DASHDOT);
    rnd_series_set_width(s, 3);
    rnd_panel_hline(p, 0.0, NULL);
    return f;
}

/* Compare with tests/golden/NAME.png: mean absolute difference per
 * channel under 1.5 (of 255) and under 1 % of pixels off by more than 48
 * in some channel.  Font hinting and rasteriser versions move edges by a
 * fraction of a pixel; a layout change moves whole labels and fails. */
static void golden(const char *name, rnd_fig *f)
{
    const char *dir = getenv("GOLDEN_DIR") ? getenv("GOLDEN_DIR") : GOLDEN_DIR_DEFAULT;
    int update = getenv("GOLDEN_UPDATE") && !strcmp(getenv("GOLDEN_UPDATE"), "1");
    char path[512];
    snprintf(path, sizeof path, "%s/%s.png", dir, name);
    rnd_canvas c = {0}, ref = {0};
    int rc = rnd_fig_render(ctx, f, &c);
    CHECK(rc == 0, "golden %s renders: %s %s", name, rnd_strerror(rc), rnd_ctx_errmsg(ctx));
    if (rc)
        goto done;
    if (update) {
        rnd_png_meta meta = {name, NULL, "golden image of tests/unit_render.c", NULL, NULL};
        rc = rnd_png_write_file(path, &c, &meta, NULL);
        CHECK(rc == 0, "golden %s written to %s: %s", name, path, rnd_strerror(rc));
        if (!rc)
            printf("render: wrote %s\n", path);
        goto done;
    }
    rc = rnd_png_read_file(path, &ref, NULL, NULL);
    CHECK(rc == 0, "golden %s: cannot read %s (make golden creates it)", name, path);
    if (rc)
        goto done;
    CHECK(ref.w == c.w && ref.h == c.h, "golden %s: size %dx%d vs %dx%d", name, c.w, c.h, ref.w, ref.h);
    if (ref.w != c.w || ref.h != c.h)
        goto done;
    double sum = 0.0;
    long off = 0;
    for (int y = 0; y < c.h; y++)
        for (int x = 0; x < c.w; x++) {
            const unsigned char *a = rnd_canvas_at(&c, x, y), *b = rnd_canvas_at(&ref, x, y);
            int big = 0;
            for (int k = 0; k < 3; k++) {
                int d = abs(a[k] - b[k]);
                sum += d;
                big |= d > 48;
            }
            off += big;
        }
    double mad = sum / (3.0 * c.w * c.h), frac = (double)off / ((double)c.w * c.h);
    CHECK(mad < 1.5, "golden %s: mean abs diff %.3f", name, mad);
    CHECK(frac < 0.01, "golden %s: %.3f %% pixels differ by > 48", name, 100.0 * frac);
    if (mad >= 1.5 || frac >= 0.01) {
        /* keep this run's picture next to the build (make test sets BUILD) */
        char out[512];
        const char *bdir = getenv("BUILD") && *getenv("BUILD") ? getenv("BUILD") : "/tmp";
        snprintf(out, sizeof out, "%s/golden_%s.actual.png", bdir, name);
        if (rnd_png_write_file(out, &c, NULL, NULL) == 0)
            fprintf(stderr, "render: golden %s differs; this run's picture is %s\n", name, out);
    }
done:
    rnd_fig_free(f);
    rnd_canvas_release(&c);
    rnd_canvas_release(&ref);
}

/* rnd_panel_set_xlog2: x data that are log2 of N = 64 .. 512 get ticks on
 * whole numbers only (4 of them, labelled 64 .. 512), where the 1-2-5
 * choice of a wide panel puts ticks at half or fifth steps. */
static void check_xlog2(void)
{
    static const double x[] = {6, 7, 8, 9}, y[] = {0.5, 0.4, 0.45, 0.42};
    int n[2] = {0, 0};
    for (int on = 0; on < 2; on++) {
        rnd_fig *f = rnd_fig_new(1, 1);
        rnd_fig_set_size(f, 900, 400);
        rnd_panel *p = rnd_fig_panel(f, 0, 0);
        rnd_panel_line(p, x, y, 4, 1, "ST");
        rnd_panel_set_xlog2(p, on);
        rnd_canvas c = {0};
        int rc = rnd_fig_render(ctx, f, &c);
        CHECK(rc == 0, "xlog2 %d: render: %s", on, rnd_strerror(rc));
        rnd_panel_layout l;
        if (rc == 0 && rnd_fig_layout(ctx, 0, 0, &l) == 0)
            n[on] = l.nxticks;
        if (on)
            keep("xlog2", &c);
        rnd_canvas_release(&c);
        rnd_fig_free(f);
    }
    CHECK(n[0] > 4, "plain axis over 6..9 on 900 px: finer than whole steps (%d ticks)", n[0]);
    CHECK(n[1] == 4, "log2 axis: ticks at 6, 7, 8, 9 only (%d ticks)", n[1]);
}

int main(void)
{
    char why[256];
    int rc = rnd_ctx_new(&ctx, why, sizeof why);
    CHECK(rc == 0 && ctx, "rnd_ctx_new: %s: %s", rnd_strerror(rc), why);
    if (rc)
        return check_done("render");
    check_errors();
    check_text();
    check_pixels();
    check_gaps_and_empty();
    check_legend();
    check_hostile();
    check_rounding_spans();
    check_xlog2();
    check_png();
    golden_data();
    golden("four_panel", golden_four());
    golden("metric", golden_metric());
    golden("axes", golden_axes());
    rnd_ctx_free(ctx);
    return check_done("render");
}
