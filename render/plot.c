/* plot.c - figure description, layout, tessellation and the GL draw.
 *
 * One render is: layout (ranges, ticks, margins aligned across the grid),
 * geometry (every primitive becomes triangles in one CPU vertex array, in
 * painter's order), then one upload and a handful of draw calls (one per
 * change of scissor rectangle), then one glReadPixels.
 *
 * Anti-aliasing is analytic, at one sample a pixel: each vertex carries the
 * signed distances the fragment shader needs (across and along a line, to
 * the edges of a band, from a marker's centre), and coverage is the exact
 * one-dimensional box-filter overlap.  Multisampling 4x cost ~20 ms a
 * 1600 x 1200 frame in the resolve alone on llvmpipe; this costs the fill of
 * a one-pixel fringe.  Lines are mitred triangle strips whose consecutive
 * quads share edges, so a dense polyline (2,000 points in 700 pixels) does
 * not blend its fringe over itself at every joint. */
#include "plot.h"

#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#ifdef __GLIBC__
#include <malloc.h>
#endif

#include "gl.h"
#include "text.h"

/* NAN and INFINITY are float constants: spelled as doubles, so that
 * clang's -Wdouble-promotion stays quiet too */
#define PL_NAN ((double)NAN)
#define PL_INF ((double)INFINITY)

#define PL_MAX_GRID 16
/* pixels of data line an automatic legend may hide before it moves out */
#define PL_LEGEND_HIDE_MAX 12.0
#define PL_DEFAULT_PANEL_W 800
#define PL_DEFAULT_PANEL_H 600

/* ---- the description ---------------------------------------------------------- */

typedef enum { PL_LINE, PL_BAND, PL_HLINE, PL_VLINE } pl_kind;

struct rnd_series {
    pl_kind kind;
    const double *x, *y, *y2; /* y2: the band's other edge */
    size_t n, stride;
    double at; /* hline y, vline x */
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
    if (p->nser == p->cap) {
        size_t nc = p->cap ? p->cap * 2 : 8;
        rnd_series **ns = realloc(p->ser, nc * sizeof *ns);
        if (!ns) {
            fig_record(p->fig, RND_ENOMEM);
            return NULL;
        }
        p->ser = ns;
        p->cap = nc;
    }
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

/* ---- GL program ------------------------------------------------------------------ */

enum { PL_M_SOLID = 0, PL_M_GLYPH = 1, PL_M_LINE = 2, PL_M_BAND = 3, PL_M_MARK = 4 };

/* Coverage of the pixel's 1-pixel box by an interval whose edges lie a and
 * b pixels beyond the pixel centre (positive = centre inside): exact for an
 * axis-aligned box filter, and used across lines, along dashes, across
 * band edges. */
static const char pl_vs[] =
    "#version 330 core\n"
    "layout(location = 0) in vec2 a_pos;\n"
    "layout(location = 1) in vec4 a_uvw;\n"
    "layout(location = 2) in vec4 a_color;\n"
    "layout(location = 3) in vec4 a_prm;\n"
    "uniform vec2 u_size;\n"
    "out vec4 v_uvw;\n"
    "out vec4 v_color;\n"
    "flat out vec4 v_prm;\n"
    "void main() {\n"
    /* canvas pixels, y down, straight to window rows (gl.h: row y = canvas row y) */
    "    gl_Position = vec4(a_pos / u_size * 2.0 - 1.0, 0.0, 1.0);\n"
    "    v_uvw = a_uvw;\n"
    "    v_color = a_color;\n"
    "    v_prm = a_prm;\n"
    "}\n";

static const char pl_fs[] =
    "#version 330 core\n"
    "in vec4 v_uvw;\n"
    "in vec4 v_color;\n"
    "flat in vec4 v_prm;\n"
    "uniform sampler2D u_atlas;\n"
    "out vec4 o_color;\n"
    "float cov(float a, float b) {\n"
    "    return clamp(clamp(a, 0.0, 1.0) + clamp(b, 0.0, 1.0) - 1.0, 0.0, 1.0);\n"
    "}\n"
    "float shape(vec2 p, float r, int k) {\n"
    "    vec2 q = abs(p);\n"
    "    if (k == 2 || k == 8) return max(q.x, q.y) - r * 0.85;\n"
    "    if (k == 3) return (q.x + q.y) * 0.70710678 - r * 0.82;\n"
    "    if (k == 4) { float y = -p.y + r * 0.25;\n"
    "        return max(q.x * 0.8660254 + y * 0.5, -y) - r * 0.55; }\n"
    "    if (k == 5 || k == 6) {\n"
    "        if (k == 6) q = abs(vec2(p.x + p.y, p.x - p.y) * 0.70710678);\n"
    "        float t = max(0.75, r * 0.2);\n"
    "        return min(max(q.x - r, q.y - t), max(q.y - r, q.x - t)); }\n"
    "    return length(p) - r;\n"
    "}\n"
    "void main() {\n"
    "    int mode = int(v_prm.x + 0.5);\n"
    "    float c = 1.0;\n"
    "    if (mode == 1) {\n"
    "        c = texelFetch(u_atlas, ivec2(floor(v_uvw.xy)), 0).r;\n"
    "    } else if (mode == 2) {\n"
    "        float hw = v_prm.y;\n"
    "        c = cov(hw + 0.5 - v_uvw.x, hw + 0.5 + v_uvw.x);\n"
    "        c *= cov(v_uvw.y + 0.5, v_uvw.z + 0.5);\n"
    "        if (v_prm.w > 0.0) {\n"
    "            float on = v_prm.z, gap = v_prm.w - v_prm.z;\n"
    "            float u = mod(v_uvw.y - v_uvw.w + 0.5 * gap, v_prm.w) - 0.5 * gap;\n"
    "            c *= cov(u + 0.5, on - u + 0.5);\n"
    "        }\n"
    "    } else if (mode == 3) {\n"
    "        c = cov(0.5 - v_uvw.x, 0.5 - v_uvw.y);\n"
    "    } else if (mode == 4) {\n"
    "        int k = int(v_prm.z + 0.5);\n"
    "        float d = shape(v_uvw.xy, v_prm.y, k);\n"
    "        float ow = v_prm.w;\n"
    "        c = ow > 0.0 ? cov(0.5 * ow + 0.5 - d, 0.5 * ow + 0.5 + d) : clamp(0.5 - d, 0.0, 1.0);\n"
    "    }\n"
    "    o_color = vec4(v_color.rgb, v_color.a * c);\n"
    "}\n";

/* ---- the context -------------------------------------------------------------------- */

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
    double *pts; /* the panel's drawn data (ink_push), for legend placement */
    size_t npts, cappts;

    rnd_canvas png; /* the canvas rnd_fig_write_png renders into, kept */
    rnd_panel_layout *lay;
    int lay_rows, lay_cols, lay_valid;
    int rc; /* first error while building geometry */
    rnd_timing timing;
    char errmsg[320];
};

static void ctx_fail(rnd_ctx *c, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void ctx_fail(rnd_ctx *c, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(c->errmsg, sizeof c->errmsg, fmt, ap);
    va_end(ap);
}

static int ctx_glcheck(rnd_ctx *c, const char *step)
{
    GLenum e = c->api->GetError();
    if (e == GL_NO_ERROR)
        return RND_OK;
    while (c->api->GetError() != GL_NO_ERROR) {
    }
    ctx_fail(c, "%s: GL error 0x%04x", step, (unsigned)e);
    return RND_EGL;
}

static int ctx_shader(rnd_ctx *c, GLenum type, const char *src, GLuint *out)
{
    const rnd_glapi *gl = c->api;
    GLuint sh = gl->CreateShader(type);
    if (!sh) {
        ctx_fail(c, "glCreateShader failed");
        return RND_EGL;
    }
    gl->ShaderSource(sh, 1, &src, NULL);
    gl->CompileShader(sh);
    GLint ok = 0;
    gl->GetShaderiv(sh, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        char log[256] = "";
        gl->GetShaderInfoLog(sh, (GLsizei)sizeof log, NULL, log);
        ctx_fail(c, "glCompileShader(%s): %s", type == GL_VERTEX_SHADER ? "vertex" : "fragment", log);
        gl->DeleteShader(sh);
        return RND_EGL;
    }
    *out = sh;
    return RND_OK;
}

static int ctx_gl_setup(rnd_ctx *c)
{
    const rnd_glapi *gl = c->api;
    GLuint vs = 0, fs = 0;
    int rc = ctx_shader(c, GL_VERTEX_SHADER, pl_vs, &vs);
    if (rc)
        return rc;
    if ((rc = ctx_shader(c, GL_FRAGMENT_SHADER, pl_fs, &fs)) != RND_OK) {
        gl->DeleteShader(vs);
        return rc;
    }
    c->prog = gl->CreateProgram();
    if (!c->prog) {
        gl->DeleteShader(vs);
        gl->DeleteShader(fs);
        ctx_fail(c, "glCreateProgram failed");
        return RND_EGL;
    }
    gl->AttachShader(c->prog, vs);
    gl->AttachShader(c->prog, fs);
    gl->LinkProgram(c->prog);
    gl->DeleteShader(vs); /* flagged; freed with the program */
    gl->DeleteShader(fs);
    GLint ok = 0;
    gl->GetProgramiv(c->prog, GL_LINK_STATUS, &ok);
    if (!ok) {
        char log[256] = "";
        gl->GetProgramInfoLog(c->prog, (GLsizei)sizeof log, NULL, log);
        ctx_fail(c, "glLinkProgram: %s", log);
        return RND_EGL;
    }
    c->u_size = gl->GetUniformLocation(c->prog, "u_size");
    c->u_atlas = gl->GetUniformLocation(c->prog, "u_atlas");
    if (c->u_size < 0 || c->u_atlas < 0) {
        ctx_fail(c, "glGetUniformLocation: u_size/u_atlas missing");
        return RND_EGL;
    }
    gl->GenVertexArrays(1, &c->vao);
    gl->BindVertexArray(c->vao);
    gl->GenBuffers(1, &c->vbo);
    gl->GenBuffers(1, &c->ibo);
    gl->BindBuffer(GL_ARRAY_BUFFER, c->vbo);
    gl->BindBuffer(GL_ELEMENT_ARRAY_BUFFER, c->ibo);
    const GLsizei st = (GLsizei)sizeof(pl_vtx);
    gl->VertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, st, (void *)offsetof(pl_vtx, x));
    gl->VertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, st, (void *)offsetof(pl_vtx, u));
    gl->VertexAttribPointer(2, 4, GL_UNSIGNED_BYTE, GL_TRUE, st, (void *)offsetof(pl_vtx, c));
    gl->VertexAttribPointer(3, 4, GL_FLOAT, GL_FALSE, st, (void *)offsetof(pl_vtx, p));
    for (GLuint i = 0; i < 4; i++)
        gl->EnableVertexAttribArray(i);
    return ctx_glcheck(c, "vertex array setup");
}

/* Every figure allocates and frees a few megabytes (llvmpipe's binned
 * scene, zlib's deflate state), and glibc's defaults hand that memory back
 * to the kernel each time: the next figure faults it in again, page by
 * page, which cost 5 of 24 ms a figure here (a VM, where faults are dear).
 * Keeping up to 16 MB at the top of the heap, and serving blocks up to
 * 8 MB from it, removes that.  The user's MALLOC_*_THRESHOLD_ wins. */
static void ctx_tune_malloc(void)
{
#ifdef __GLIBC__
    if (!getenv("MALLOC_MMAP_THRESHOLD_"))
        mallopt(M_MMAP_THRESHOLD, 8 << 20);
    if (!getenv("MALLOC_TRIM_THRESHOLD_"))
        mallopt(M_TRIM_THRESHOLD, 16 << 20);
#endif
}

int rnd_ctx_new(rnd_ctx **out, char *errmsg, size_t errlen)
{
    if (errmsg && errlen)
        errmsg[0] = '\0';
    if (!out)
        return RND_EINVAL;
    *out = NULL;
    ctx_tune_malloc();
    rnd_ctx *c = calloc(1, sizeof *c);
    if (!c)
        return RND_ENOMEM;
    int rc = rnd_gl_new(PL_DEFAULT_PANEL_W * 2, PL_DEFAULT_PANEL_H * 2, &c->gl, c->errmsg, sizeof c->errmsg);
    if (rc)
        goto fail;
    c->api = rnd_gl_api(c->gl);
    if ((rc = rnd_font_new(NULL, NULL, &c->font)) != RND_OK) {
        ctx_fail(c, "rnd_font_new: %s (DejaVu Sans under /usr/share/fonts/truetype/dejavu/)",
                 rnd_strerror(rc));
        goto fail;
    }
    if ((rc = ctx_gl_setup(c)) != RND_OK)
        goto fail;
    *out = c;
    return RND_OK;
fail:
    if (errmsg && errlen)
        snprintf(errmsg, errlen, "%s", c->errmsg[0] ? c->errmsg : rnd_strerror(rc));
    rnd_ctx_free(c);
    return rc;
}

void rnd_ctx_free(rnd_ctx *c)
{
    if (!c)
        return;
    if (c->gl && rnd_gl_begin(c->gl, 1, 1) == RND_OK) {
        const rnd_glapi *gl = c->api;
        rnd_font_release_gl(c->font, gl);
        if (c->prog)
            gl->DeleteProgram(c->prog);
        if (c->vbo)
            gl->DeleteBuffers(1, &c->vbo);
        if (c->ibo)
            gl->DeleteBuffers(1, &c->ibo);
        if (c->vao)
            gl->DeleteVertexArrays(1, &c->vao);
    }
    rnd_font_free(c->font);
    rnd_gl_free(c->gl);
    free(c->v);
    free(c->idx);
    free(c->cmd);
    free(c->run);
    free(c->brun);
    free(c->pts);
    free(c->lay);
    rnd_canvas_release(&c->png);
    free(c);
}

const char *rnd_ctx_errmsg(const rnd_ctx *c) { return c ? c->errmsg : ""; }

const char *rnd_ctx_describe(const rnd_ctx *c) { return c && c->gl ? rnd_gl_describe(c->gl) : ""; }

/* ---- geometry ------------------------------------------------------------------- */

typedef struct pl_rgba {
    unsigned char c[4];
} pl_rgba;

static pl_rgba pl_col(rnd_color col, double alpha)
{
    pl_rgba r;
    r.c[0] = (unsigned char)(col >> 16 & 0xff);
    r.c[1] = (unsigned char)(col >> 8 & 0xff);
    r.c[2] = (unsigned char)(col & 0xff);
    r.c[3] = (unsigned char)lround(fmin(fmax(alpha, 0.0), 1.0) * 255.0);
    return r;
}

/* Room for nv more vertices and ni more indices; records RND_ENOMEM. */
static int geo_reserve(rnd_ctx *c, size_t nv, size_t ni)
{
    if (c->rc)
        return c->rc;
    if (c->nv + nv > c->capv) {
        size_t cap = c->capv ? c->capv : 1 << 14;
        while (cap < c->nv + nv)
            cap *= 2;
        pl_vtx *p = realloc(c->v, cap * sizeof *p);
        if (!p)
            return c->rc = RND_ENOMEM;
        c->v = p;
        c->capv = cap;
    }
    if (c->ni + ni > c->capi) {
        size_t cap = c->capi ? c->capi : 1 << 15;
        while (cap < c->ni + ni)
            cap *= 2;
        unsigned *p = realloc(c->idx, cap * sizeof *p);
        if (!p)
            return c->rc = RND_ENOMEM;
        c->idx = p;
        c->capi = cap;
    }
    return RND_OK;
}

/* Following indices use the scissor rectangle r (NULL: none). */
static void geo_clip(rnd_ctx *c, const int *r)
{
    int on = r != NULL;
    if (on == c->clip && (!on || memcmp(r, c->clip_r, sizeof c->clip_r) == 0))
        return;
    c->clip = on;
    if (on)
        memcpy(c->clip_r, r, sizeof c->clip_r);
    if (c->nc && c->cmd[c->nc - 1].count == 0)
        c->nc--; /* an empty command: reuse it */
    if (c->nc == c->capc) {
        size_t cap = c->capc ? c->capc * 2 : 64;
        pl_cmd *p = realloc(c->cmd, cap * sizeof *p);
        if (!p) {
            if (!c->rc)
                c->rc = RND_ENOMEM;
            return;
        }
        c->cmd = p;
        c->capc = cap;
    }
    pl_cmd *k = &c->cmd[c->nc++];
    k->first = c->ni;
    k->count = 0;
    k->clip = on;
    if (on)
        memcpy(k->r, r, sizeof k->r);
}

static pl_vtx *geo_vtx(rnd_ctx *c, double x, double y, double u, double v, double w, pl_rgba col,
                       int mode, double p1, double p2, double p3)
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
static void geo_quad_idx(rnd_ctx *c, size_t a, size_t b, size_t cc, size_t d)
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

/* Solid axis-aligned rectangle [x0, x1) x [y0, y1). */
static void geo_rect(rnd_ctx *c, double x0, double y0, double x1, double y1, pl_rgba col)
{
    if (x1 <= x0 || y1 <= y0 || geo_reserve(c, 4, 6))
        return;
    size_t b = c->nv;
    geo_vtx(c, x0, y0, 0, 0, 0, col, PL_M_SOLID, 0, 0, 0);
    geo_vtx(c, x1, y0, 0, 0, 0, col, PL_M_SOLID, 0, 0, 0);
    geo_vtx(c, x1, y1, 0, 0, 0, col, PL_M_SOLID, 0, 0, 0);
    geo_vtx(c, x0, y1, 0, 0, 0, col, PL_M_SOLID, 0, 0, 0);
    geo_quad_idx(c, b, b + 1, b + 2, b + 3);
}

static void geo_marker(rnd_ctx *c, double x, double y, double r, rnd_marker m, double ow, pl_rgba col)
{
    if (geo_reserve(c, 4, 6))
        return;
    int k = (int)m;
    double e = r + ow + 1.5; /* quad half-size: shape, outline, AA fringe */
    if (m == RND_MARKER_OPEN_CIRCLE)
        k = 1;
    if (m == RND_MARKER_OPEN_SQUARE)
        k = 8;
    if (m != RND_MARKER_OPEN_CIRCLE && m != RND_MARKER_OPEN_SQUARE)
        ow = 0.0;
    size_t b = c->nv;
    geo_vtx(c, x - e, y - e, -e, -e, 0, col, PL_M_MARK, r, k, ow);
    geo_vtx(c, x + e, y - e, e, -e, 0, col, PL_M_MARK, r, k, ow);
    geo_vtx(c, x + e, y + e, e, e, 0, col, PL_M_MARK, r, k, ow);
    geo_vtx(c, x - e, y + e, -e, e, 0, col, PL_M_MARK, r, k, ow);
    geo_quad_idx(c, b, b + 1, b + 2, b + 3);
}

typedef struct pl_lstyle {
    pl_rgba col;
    double hw;         /* half width, pixels */
    double on, period; /* dash pattern along the line; period 0: solid */
    double phase;      /* the pattern starts this far along the line */
} pl_lstyle;

static void line_vtx(rnd_ctx *c, double x, double y, double d, double s, double L, const pl_lstyle *st)
{
    pl_vtx *t = geo_vtx(c, x, y, d, s, L - s, st->col, PL_M_LINE, st->hw, st->period > 0 ? st->on : 0.0,
                        st->period);
    t->q = (float)st->phase;
}

/* A polyline through m >= 2 screen points q (x, y pairs), consecutive
 * points distinct, as one mitred triangle strip (two vertices a point).
 * Turns sharper than about 145 degrees break the strip and get a round
 * join instead, since a mitre there would spike far past the corner. */
static void geo_polyline(rnd_ctx *c, const double *q, size_t m, const pl_lstyle *st)
{
    /* worst case a point: two vertex pairs and a join disc */
    if (m < 2 || geo_reserve(c, 8 * m + 8, 18 * m + 12))
        return;
    const double h = st->hw + 1.0; /* half extent: line plus AA fringe */
    const double ext = 1.0;        /* ends reach 1 px past the butt for its AA */
    double L = 0.0;
    for (size_t k = 1; k < m; k++)
        L += hypot(q[2 * k] - q[2 * k - 2], q[2 * k + 1] - q[2 * k - 1]);
    double s = 0.0;
    size_t prev = 0; /* first vertex of the previous pair */
    for (size_t k = 0; k < m; k++) {
        double px = q[2 * k], py = q[2 * k + 1];
        double tx0 = 0, ty0 = 0, tx1 = 0, ty1 = 0;
        if (k > 0) {
            double dx = px - q[2 * k - 2], dy = py - q[2 * k - 1], l = hypot(dx, dy);
            tx0 = dx / l;
            ty0 = dy / l;
            s += l;
        }
        if (k + 1 < m) {
            double dx = q[2 * k + 2] - px, dy = q[2 * k + 3] - py, l = hypot(dx, dy);
            tx1 = dx / l;
            ty1 = dy / l;
        }
        size_t b = c->nv;
        if (k == 0 || k + 1 == m) {
            double tx = k == 0 ? tx1 : tx0, ty = k == 0 ? ty1 : ty0;
            double e = k == 0 ? -ext : ext;
            double bx = px + e * tx, by = py + e * ty, sv = k == 0 ? -ext : L + ext;
            line_vtx(c, bx - ty * h, by + tx * h, h, sv, L, st);
            line_vtx(c, bx + ty * h, by - tx * h, -h, sv, L, st);
            if (k > 0)
                geo_quad_idx(c, prev, b, b + 1, prev + 1);
            prev = b;
            continue;
        }
        /* normals (left of travel) and the mitre between them */
        double n0x = -ty0, n0y = tx0, n1x = -ty1, n1y = tx1;
        double mx = n0x + n1x, my = n0y + n1y, ml = hypot(mx, my);
        double dot = ml > 1e-9 ? (mx * n1x + my * n1y) / ml : 0.0;
        if (dot > 0.3) {
            double f = h / dot / ml;
            line_vtx(c, px + mx * f, py + my * f, h, s, L, st);
            line_vtx(c, px - mx * f, py - my * f, -h, s, L, st);
            geo_quad_idx(c, prev, b, b + 1, prev + 1);
            prev = b;
        } else {
            /* end the strip square to the incoming segment, start again
             * square to the outgoing one, fill the corner with a disc */
            line_vtx(c, px + n0x * h, py + n0y * h, h, s, L, st);
            line_vtx(c, px - n0x * h, py - n0y * h, -h, s, L, st);
            geo_quad_idx(c, prev, b, b + 1, prev + 1);
            b = c->nv;
            line_vtx(c, px + n1x * h, py + n1y * h, h, s, L, st);
            line_vtx(c, px - n1x * h, py - n1y * h, -h, s, L, st);
            prev = b;
            if (st->period <= 0.0)
                geo_marker(c, px, py, st->hw, RND_MARKER_CIRCLE, 0.0, st->col);
        }
    }
}

/* A straight line segment as a polyline of two points. */
static void geo_segment(rnd_ctx *c, double x0, double y0, double x1, double y1, const pl_lstyle *st)
{
    if (x0 == x1 && y0 == y1)
        return;
    const double q[4] = {x0, y0, x1, y1};
    geo_polyline(c, q, 2, st);
}

/* ---- glyphs ----------------------------------------------------------------- */

typedef struct pl_textcb {
    rnd_ctx *c;
    pl_rgba col;
    int box[4]; /* ink bounds, accumulated */
} pl_textcb;

static int geo_glyph(void *user, const rnd_glyph_quad *q)
{
    pl_textcb *t = user;
    rnd_ctx *c = t->c;
    if (geo_reserve(c, 4, 6))
        return c->rc;
    size_t b = c->nv;
    for (int k = 0; k < 4; k++) {
        geo_vtx(c, (double)q->x[k], (double)q->y[k], (double)q->u[k], (double)q->v[k], 0, t->col, PL_M_GLYPH, 0, 0, 0);
        int xi = (int)q->x[k], yi = (int)q->y[k];
        if (xi < t->box[0])
            t->box[0] = xi;
        if (yi < t->box[1])
            t->box[1] = yi;
        if (xi > t->box[2])
            t->box[2] = xi;
        if (yi > t->box[3])
            t->box[3] = yi;
    }
    geo_quad_idx(c, b, b + 1, b + 2, b + 3);
    return 0;
}

/* ---- layout style ------------------------------------------------------------- */

typedef struct pl_style {
    double s;
    double fs_fig, fs_title, fs_label, fs_tick, fs_legend, fs_note;
    double pad_out, pad, tick_gap, tick_len;
    int aw; /* frame width, whole pixels */
    double line_w;
    double xtick_min, ytick_min; /* minimum tick spacing, pixels */
    double legend_sample, legend_pad, legend_gap;
} pl_style;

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

#define PL_COL_TEXT 0x1a1a1au
#define PL_COL_TICKTEXT 0x333333u
#define PL_COL_FRAME 0x3a3a3au
#define PL_COL_GRID 0xe4e4e4u
#define PL_COL_NOTE 0x8c8c8cu

/* ---- ticks ------------------------------------------------------------------- */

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
} pl_axis;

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
static void axis_ticks(rnd_ctx *c, const pl_style *st, pl_axis *a, double len, int horizontal,
                       double label_h)
{
    static const double mant[3] = {1.0, 2.0, 5.0};
    double span = a->hi - a->lo;
    a->exp10 = axis_exp(a->lo, a->hi);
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
            if (px < 4.0 || !isfinite(step))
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

static double ser_x(const rnd_series *s, size_t i)
{
    return s->x ? s->x[i * s->stride] : (double)i;
}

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

static int panel_has_data(const rnd_panel *p)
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

static void panel_ranges(const rnd_panel *p, double *xlo, double *xhi, double *ylo, double *yhi)
{
    pl_range xr = {PL_INF, -PL_INF}, yr = {PL_INF, -PL_INF};
    for (size_t k = 0; k < p->nser; k++) {
        const rnd_series *s = p->ser[k];
        if (s->kind == PL_VLINE)
            range_add(&xr, s->at);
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

/* ---- the per-panel layout --------------------------------------------------------- */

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

static pl_map panel_map(const pl_panel *pp)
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

static double map_x(const pl_map *m, double x) { return m->x0 + (x - m->xlo) * m->sx; }
static double map_y(const pl_map *m, double y) { return m->y1 - (y - m->ylo) * m->sy; }

static double text_h(rnd_ctx *c, double size)
{
    rnd_text_metrics m;
    if (rnd_text_measure(c->font, RND_FACE_REGULAR, size, "", &m) != RND_OK)
        return size * 1.2;
    return m.ascent + m.descent;
}

static double text_w(rnd_ctx *c, int face, double size, const char *s)
{
    rnd_text_metrics m;
    int rc = rnd_text_measure(c->font, face, size, s, &m);
    if (rc) {
        if (!c->rc)
            c->rc = rc;
        return 0.0;
    }
    return m.width;
}

/* s cut with an ellipsis to fit maxw pixels, into buf. */
static const char *text_fit(rnd_ctx *c, int face, double size, const char *s, double maxw, char *buf,
                            size_t len)
{
    if (text_w(c, face, size, s) <= maxw)
        return s;
    size_t n = strlen(s);
    if (n + 4 > len)
        n = len - 4;
    while (n > 0) {
        /* back to the previous UTF-8 character boundary */
        do
            n--;
        while (n > 0 && ((unsigned char)s[n] & 0xc0) == 0x80);
        memcpy(buf, s, n);
        memcpy(buf + n, "…", 4);
        if (text_w(c, face, size, buf) <= maxw)
            return buf;
    }
    snprintf(buf, len, "…");
    return buf;
}

/* Draw text; returns its ink box in box (may be NULL). */
static void draw_text(rnd_ctx *c, int face, double size, const char *s, double x, double y, int rot,
                      rnd_color col, int *box)
{
    pl_textcb t = {c, pl_col(col, 1.0), {1 << 30, 1 << 30, -(1 << 30), -(1 << 30)}};
    if (c->rc)
        return;
    int rc = rnd_text_layout(c->font, face, size, s, x, y, rot, geo_glyph, &t);
    if (rc && !c->rc) {
        c->rc = rc;
        ctx_fail(c, "rnd_text_layout(\"%.40s\"): %s", s, rnd_strerror(rc));
    }
    if (box) {
        if (t.box[0] > t.box[2]) {
            memset(box, 0, 4 * sizeof *box);
        } else {
            memcpy(box, t.box, sizeof t.box);
        }
    }
}

/* Legend entries and size. */
static void legend_measure(rnd_ctx *c, const pl_style *st, pl_panel *pp)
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
        double w = text_w(c, RND_FACE_REGULAR, st->fs_legend, p->ser[k]->label);
        if (w > maxw)
            maxw = w;
    }
    if (!pp->nlegend)
        return;
    double rowh = text_h(c, st->fs_legend) * 1.15;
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
        pp->legend_w = fmax(pp->legend_w, 2 * st->legend_pad + text_w(c, RND_FACE_REGULAR, st->fs_legend, p->legend_title));
    pp->legend_h = 2 * st->legend_pad * 0.75 + pp->legend_rows * rowh + title_h;
}

/* Margins that do not depend on the tick labels' widths. */
static void panel_vmargins(rnd_ctx *c, const pl_style *st, pl_panel *pp)
{
    const rnd_panel *p = pp->p;
    double th = text_h(c, st->fs_tick);
    pp->T = st->pad_out;
    if (p->title)
        pp->T += text_h(c, st->fs_title) + st->pad;
    /* room for the top y tick label's upper half, or the y multiplier */
    double extra = th * 0.5;
    if (axis_exp(pp->ya.lo, pp->ya.hi))
        extra = th + st->pad * 0.5;
    pp->T += extra;
    pp->B = st->aw + st->tick_len + st->tick_gap + th + st->pad_out;
    if (p->xlabel || axis_exp(pp->xa.lo, pp->xa.hi))
        pp->B += st->pad + text_h(c, st->fs_label);
}

/* ---- drawing a panel ------------------------------------------------------------- */

static int run_push(rnd_ctx *c, double x, double y)
{
    if (c->nrun == c->caprun) {
        size_t cap = c->caprun ? c->caprun * 2 : 4096;
        double *p = realloc(c->run, cap * 2 * sizeof *p);
        if (!p)
            return c->rc = RND_ENOMEM;
        c->run = p;
        c->caprun = cap;
    }
    c->run[2 * c->nrun] = x;
    c->run[2 * c->nrun + 1] = y;
    c->nrun++;
    return RND_OK;
}

/* What the legend should not hide: kind 0 a drawn segment (x0, y0, x1, y1;
 * a marker is a segment across it), kind 1 a filled area's box. */
static int ink_push(rnd_ctx *c, int kind, double x0, double y0, double x1, double y1)
{
    if (c->npts == c->cappts) {
        size_t cap = c->cappts ? c->cappts * 2 : 4096;
        double *p = realloc(c->pts, cap * 5 * sizeof *p);
        if (!p)
            return c->rc = RND_ENOMEM;
        c->pts = p;
        c->cappts = cap;
    }
    double *q = &c->pts[5 * c->npts++];
    q[0] = kind;
    q[1] = x0;
    q[2] = y0;
    q[3] = x1;
    q[4] = y1;
    return RND_OK;
}

/* Liang-Barsky: the part t in [t0, t1] of segment a->b inside r. */
static int clip_seg(const double *r, double ax, double ay, double bx, double by, double *t0, double *t1)
{
    double dx = bx - ax, dy = by - ay;
    double p[4] = {-dx, dx, -dy, dy}, q[4] = {ax - r[0], r[2] - ax, ay - r[1], r[3] - ay};
    double lo = 0.0, hi = 1.0;
    for (int i = 0; i < 4; i++) {
        if (p[i] == 0.0) {
            if (q[i] < 0.0)
                return 0;
        } else {
            double t = q[i] / p[i];
            if (p[i] < 0.0) {
                if (t > lo)
                    lo = t;
            } else if (t < hi) {
                hi = t;
            }
        }
    }
    if (lo > hi)
        return 0;
    *t0 = lo;
    *t1 = hi;
    return 1;
}

static void line_style(const pl_style *st, const rnd_series *s, rnd_color col, pl_lstyle *ls)
{
    double w = s->width * st->s;
    ls->col = pl_col(col, s->alpha);
    ls->hw = 0.5 * w;
    double u = fmax(w, 1.0);
    ls->on = ls->period = ls->phase = 0.0;
    switch (s->dash) {
    case RND_DASH_DASHED: ls->on = 3.7 * u; ls->period = 5.3 * u; break;
    case RND_DASH_DOTTED: ls->on = 1.0 * u; ls->period = 2.65 * u; break;
    case RND_DASH_DASHDOT: ls->on = 6.4 * u; ls->period = 10.6 * u; break; /* + dot_style */
    case RND_DASH_LONG: ls->on = 8.0 * u; ls->period = 11.0 * u; break;
    default: break;
    }
}

/* The dot of dash-dot: a second pattern in the middle of the gap. */
static const pl_lstyle *dot_style(const rnd_series *s, const pl_lstyle *ls, pl_lstyle *dot)
{
    if (s->dash != RND_DASH_DASHDOT)
        return NULL;
    double u = ls->period / 10.6;
    *dot = *ls;
    dot->on = 1.0 * u;
    dot->phase = 8.0 * u;
    return dot;
}

/* Curve simplification, one pass (the "sleeve" idea of Zhao and
 * Saalfeld): from the last kept point A, the directions of rays passing
 * within tol of every point seen since form a cone; a point outside the
 * cone, or one turning back towards A, ends the segment at the point before
 * it.  llvmpipe pays about a microsecond a triangle whatever its size, and
 * a smooth curve sampled every half pixel needs a vertex only every few
 * pixels for a 0.2 px error, so this saves most of the draw time of dense
 * series (and of bands, whose thin slivers also shade whole 4x4 blocks). */
#ifndef PL_SIMPLIFY_TOL
#define PL_SIMPLIFY_TOL 0.05
#endif
typedef struct pl_cone {
    double ax, ay, lo, hi, ref, dmax;
    int have_ref;
} pl_cone;

static void cone_start(pl_cone *k, double ax, double ay)
{
    k->ax = ax;
    k->ay = ay;
    k->lo = -PL_INF;
    k->hi = PL_INF;
    k->dmax = 0.0;
    k->have_ref = 0;
}

/* Would the segment A -> (x, y) pass within tol of all points added so
 * far?  If so narrow the cone by (x, y) and say 1; else leave it, say 0. */
static int cone_add(pl_cone *k, double x, double y, double tol, int commit)
{
    double dx = x - k->ax, dy = y - k->ay, d = hypot(dx, dy);
    if (d <= tol)
        return 1; /* within tol of A: covered by any segment from A */
    double ang = atan2(dy, dx);
    double delta = k->have_ref ? remainder(ang - k->ref, 2.0 * M_PI) : 0.0;
    if (delta < k->lo || delta > k->hi || d + tol < k->dmax)
        return 0;
    if (commit) {
        if (!k->have_ref) {
            k->ref = ang;
            k->have_ref = 1;
        }
        double half = asin(tol / d);
        k->lo = fmax(k->lo, delta - half);
        k->hi = fmin(k->hi, delta + half);
        k->dmax = fmax(k->dmax, d);
    }
    return 1;
}

/* Simplify the points q[0..n-1] (x, y pairs) in place, keeping both ends;
 * returns how many are left. */
static size_t simplify(double *q, size_t n, double tol)
{
    if (n <= 2)
        return n;
    size_t out = 1; /* q[0] is kept; writes at out never pass the reads at i */
    pl_cone k;
    cone_start(&k, q[0], q[1]);
    for (size_t i = 1; i < n; i++) {
        if (cone_add(&k, q[2 * i], q[2 * i + 1], tol, 1))
            continue;
        /* the segment from A ends at i - 1: keep it, restart from there */
        double ax = q[2 * (i - 1)], ay = q[2 * (i - 1) + 1];
        q[2 * out] = ax;
        q[2 * out + 1] = ay;
        out++;
        cone_start(&k, ax, ay);
        cone_add(&k, q[2 * i], q[2 * i + 1], tol, 1);
    }
    q[2 * out] = q[2 * (n - 1)];
    q[2 * out + 1] = q[2 * (n - 1) + 1];
    return out + 1;
}

/* The same for a band's samples (x, top, bottom) triples: a sample is
 * dropped only when both edges can do without it. */
static size_t simplify_band(double *q, size_t n, double tol)
{
    if (n <= 2)
        return n;
    size_t out = 1;
    pl_cone kt, kb;
    cone_start(&kt, q[0], q[1]);
    cone_start(&kb, q[0], q[2]);
    for (size_t i = 1; i < n; i++) {
        const double *p = &q[3 * i];
        if (cone_add(&kt, p[0], p[1], tol, 0) && cone_add(&kb, p[0], p[2], tol, 0)) {
            cone_add(&kt, p[0], p[1], tol, 1);
            cone_add(&kb, p[0], p[2], tol, 1);
            continue;
        }
        const double *a = &q[3 * (i - 1)];
        double x = a[0], t = a[1], b = a[2];
        q[3 * out] = x;
        q[3 * out + 1] = t;
        q[3 * out + 2] = b;
        out++;
        cone_start(&kt, x, t);
        cone_start(&kb, x, b);
        cone_add(&kt, p[0], p[1], tol, 1);
        cone_add(&kb, p[0], p[2], tol, 1);
    }
    memmove(&q[3 * out], &q[3 * (n - 1)], 3 * sizeof *q);
    return out + 1;
}

/* Draw the current run as a polyline (plus the dot of dash-dot). */
static void run_flush(rnd_ctx *c, const pl_lstyle *ls, const pl_lstyle *dot)
{
    size_t n = simplify(c->run, c->nrun, PL_SIMPLIFY_TOL);
    if (n >= 2) {
        geo_polyline(c, c->run, n, ls);
        if (dot)
            geo_polyline(c, c->run, n, dot);
    }
    for (size_t i = 1; i < n; i++)
        ink_push(c, 0, c->run[2 * i - 2], c->run[2 * i - 1], c->run[2 * i], c->run[2 * i + 1]);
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
    line_style(st, s, col, &ls);
    const pl_lstyle *dot = dot_style(s, &ls, &dotst);
    double marg = ls.hw + 3.0;
    const double r[4] = {pp->x0 - marg, pp->y0 - marg, pp->x1 + marg, pp->y1 + marg};
    int have_prev = 0, in_run = 0;
    double prx = 0, pry = 0, kx = 0, ky = 0;
    c->nrun = 0;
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
            if (!clip_seg(r, prx, pry, X, Y, &t0, &t1)) {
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
    if (s->marker != RND_MARKER_NONE) {
        double rad = s->msize * st->s;
        double ow = fmax(1.0, 1.5 * st->s);
        pl_rgba mc = pl_col(col, s->alpha);
        for (size_t i = 0; i < s->n && !c->rc; i += s->mevery) {
            double X = map_x(&m, ser_x(s, i)), Y = map_y(&m, s->y[i * s->stride]);
            if (!isfinite(X) || !isfinite(Y) || X < pp->x0 - rad - 2 || X > pp->x1 + rad + 2 ||
                Y < pp->y0 - rad - 2 || Y > pp->y1 + rad + 2)
                continue;
            geo_marker(c, X, Y, rad, s->marker, ow, mc);
            ink_push(c, 0, X - rad, Y, X + rad, Y);
        }
    }
}

static int brun_push(rnd_ctx *c, double x, double t, double b)
{
    if (c->nbrun == c->capbrun) {
        size_t cap = c->capbrun ? c->capbrun * 2 : 4096;
        double *p = realloc(c->brun, cap * 3 * sizeof *p);
        if (!p)
            return c->rc = RND_ENOMEM;
        c->brun = p;
        c->capbrun = cap;
    }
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
    size_t n = simplify_band(c->brun, c->nbrun, PL_SIMPLIFY_TOL);
    c->nbrun = 0;
    for (size_t i = 1; i < n; i++) {
        const double *a = &c->brun[3 * (i - 1)], *b = &c->brun[3 * i];
        ink_push(c, 1, fmin(a[0], b[0]), fmin(a[1], b[1]), fmax(a[0], b[0]), fmax(a[2], b[2]));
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
        if (geo_reserve(c, 4, 6))
            return;
        size_t v = c->nv;
        double ya = pt - et, yb = T - et, yc = Bo + eb, yd = pb + eb;
        geo_vtx(c, px, ya, et * ct, (ya - pb) * cb, 0, bc, PL_M_BAND, 0, 0, 0);
        geo_vtx(c, X, yb, et * ct, (yb - Bo) * cb, 0, bc, PL_M_BAND, 0, 0, 0);
        geo_vtx(c, X, yc, (T - yc) * ct, eb * cb, 0, bc, PL_M_BAND, 0, 0, 0);
        geo_vtx(c, px, yd, (pt - yd) * ct, eb * cb, 0, bc, PL_M_BAND, 0, 0, 0);
        geo_quad_idx(c, v, v + 1, v + 2, v + 3);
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
    line_style(st, s, col, &ls);
    /* on a pixel centre, so a thin line is as crisp as the grid */
    if (s->kind == PL_HLINE) {
        double Y = floor(map_y(&m, s->at)) + 0.5;
        if (Y < pp->y0 - 10 || Y > pp->y1 + 10)
            return;
        geo_segment(c, pp->x0, Y, pp->x1, Y, &ls);
        ink_push(c, 0, pp->x0, Y, pp->x1, Y);
    } else {
        double X = floor(map_x(&m, s->at)) + 0.5;
        if (X < pp->x0 - 10 || X > pp->x1 + 10)
            return;
        geo_segment(c, X, pp->y1, X, pp->y0, &ls);
        ink_push(c, 0, X, pp->y0, X, pp->y1);
    }
}

/* Legend sample for series s in the box [x, x + w] around baseline-mid y. */
static void legend_sample(rnd_ctx *c, const pl_style *st, const rnd_series *s, rnd_color col, double x,
                          double y, double w, double h)
{
    if (s->kind == PL_BAND) {
        geo_rect(c, floor(x), floor(y - h * 0.35), floor(x + w), floor(y + h * 0.35), pl_col(col, s->alpha));
        return;
    }
    pl_lstyle ls;
    line_style(st, s, col, &ls);
    double yy = floor(y) + 0.5;
    if (s->width > 0.0) {
        pl_lstyle dotst;
        const pl_lstyle *dot = dot_style(s, &ls, &dotst);
        geo_segment(c, x, yy, x + w, yy, &ls);
        if (dot)
            geo_segment(c, x, yy, x + w, yy, dot);
    }
    if (s->kind == PL_LINE && s->marker != RND_MARKER_NONE)
        geo_marker(c, x + w * 0.5, yy, s->msize * st->s, s->marker, fmax(1.0, 1.5 * st->s),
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
            if (clip_seg(r, q[1], q[2], q[3], q[4], &t0, &t1))
                sum += (t1 - t0) * hypot(q[3] - q[1], q[4] - q[2]) + 1.0;
        } else {
            double w = fmin(x1, q[3]) - fmax(x0, q[1]), h = fmin(y1, q[4]) - fmax(y0, q[2]);
            if (w > 0 && h > 0)
                sum += 0.05 * w * h;
        }
    }
    return sum;
}

static void draw_legend(rnd_ctx *c, const pl_style *st, pl_panel *pp, const rnd_color *cols, int canvas_w,
                        int canvas_h)
{
    const rnd_panel *p = pp->p;
    if (!pp->nlegend)
        return;
    double w = ceil(pp->legend_w), h = ceil(pp->legend_h);
    double inset = 10.0 * st->s;
    double bx = 0, by = 0;
    pp->legend_score = 0.0;
    if (pp->legend_mode == RND_LEGEND_OUTSIDE) {
        bx = pp->x1 + st->aw + st->pad;
        by = pp->y0;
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
        bx = cand[pick][0];
        by = cand[pick][1];
    }
    /* never clipped: inside the canvas whatever the plot area's size */
    bx = floor(fmax(0.0, fmin(bx, canvas_w - w)));
    by = floor(fmax(0.0, fmin(by, canvas_h - h)));
    int box[4] = {(int)bx, (int)by, (int)(bx + w), (int)(by + h)};
    geo_clip(c, NULL);
    geo_rect(c, box[0], box[1], box[2], box[3], pl_col(0xbdbdbd, 1.0));
    geo_rect(c, box[0] + 1, box[1] + 1, box[2] - 1, box[3] - 1, pl_col(0xffffff, 0.92));
    memcpy(pp->out.legend, box, sizeof box);

    double rowh = text_h(c, st->fs_legend) * 1.15;
    rnd_text_metrics dm;
    double mid_off = 0;
    if (rnd_text_measure(c->font, RND_FACE_REGULAR, st->fs_legend, "x", &dm) == RND_OK)
        mid_off = dm.ink_top * 0.5;
    double top = by + st->legend_pad * 0.75;
    if (p->legend_title) {
        draw_text(c, RND_FACE_REGULAR, st->fs_legend, p->legend_title, bx + st->legend_pad,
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
        draw_text(c, RND_FACE_REGULAR, st->fs_legend, s->label, ex + st->legend_sample + st->legend_gap,
                  ey + mid_off, 0, PL_COL_TEXT, NULL);
    }
}

static void draw_panel(rnd_ctx *c, const pl_style *st, pl_panel *pp, int canvas_w, int canvas_h)
{
    const rnd_panel *p = pp->p;
    const int plot[4] = {pp->x0, pp->y0, pp->x1, pp->y1};
    pl_map m = panel_map(pp);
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

    /* grid (skipping lines on the frame) */
    geo_clip(c, plot);
    if (p->grid) {
        pl_rgba g = pl_col(PL_COL_GRID, 1.0);
        for (int i = 0; i < pp->xa.n; i++) {
            int X = (int)floor(map_x(&m, pp->xa.v[i]));
            if (X > pp->x0 && X < pp->x1 - 1)
                geo_rect(c, X, pp->y0, X + 1, pp->y1, g);
        }
        for (int i = 0; i < pp->ya.n; i++) {
            int Y = (int)floor(map_y(&m, pp->ya.v[i]));
            if (Y > pp->y0 && Y < pp->y1 - 1)
                geo_rect(c, pp->x0, Y, pp->x1, Y + 1, g);
        }
    }
    /* data: bands beneath reference lines beneath series */
    for (size_t i = 0; i < p->nser; i++)
        if (p->ser[i]->kind == PL_BAND)
            draw_series_band(c, pp, p->ser[i], cols[i]);
    for (size_t i = 0; i < p->nser; i++)
        if (p->ser[i]->kind == PL_HLINE || p->ser[i]->kind == PL_VLINE)
            draw_refline(c, st, pp, p->ser[i], cols[i]);
    for (size_t i = 0; i < p->nser; i++)
        if (p->ser[i]->kind == PL_LINE)
            draw_series_line(c, st, pp, p->ser[i], cols[i]);

    /* frame and outward ticks */
    geo_clip(c, NULL);
    int aw = st->aw;
    pl_rgba fc = pl_col(PL_COL_FRAME, 1.0);
    geo_rect(c, pp->x0 - aw, pp->y0 - aw, pp->x1 + aw, pp->y0, fc);
    geo_rect(c, pp->x0 - aw, pp->y1, pp->x1 + aw, pp->y1 + aw, fc);
    geo_rect(c, pp->x0 - aw, pp->y0, pp->x0, pp->y1, fc);
    geo_rect(c, pp->x1, pp->y0, pp->x1 + aw, pp->y1, fc);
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
        geo_rect(c, x0, pp->y1 + aw, x0 + aw, pp->y1 + aw + tl, fc);
        draw_text(c, RND_FACE_REGULAR, st->fs_tick, pp->xa.lab[i], Xi + 0.5 - pp->xa.labw[i] * 0.5, xbase, 0,
                  PL_COL_TICKTEXT, NULL);
    }
    for (int i = 0; i < pp->ya.n; i++) {
        double Y = map_y(&m, pp->ya.v[i]);
        int Yi = (int)floor(Y);
        if (Yi >= pp->y1)
            Yi = pp->y1 - 1;
        int y0 = Yi - (aw - 1) / 2;
        geo_rect(c, pp->x0 - aw - tl, y0, pp->x0 - aw, y0 + aw, fc);
        /* digits' ink centred on the tick */
        draw_text(c, RND_FACE_REGULAR, st->fs_tick, pp->ya.lab[i],
                  pp->x0 - aw - tl - st->tick_gap - pp->ya.labw[i], Yi + 0.5 + dm.ink_top * 0.5, 0,
                  PL_COL_TICKTEXT, NULL);
    }
    /* multipliers: y above the axis top, x at the right end of the label row */
    rnd_text_metrics lm = {0};
    rnd_text_measure(c->font, RND_FACE_REGULAR, st->fs_label, "", &lm);
    double xlab_base = xbase + dm.ink_bottom + st->pad + lm.ascent;
    if (pp->ya.exp10)
        draw_text(c, RND_FACE_REGULAR, st->fs_tick, pp->ya.mult, pp->x0 - aw, pp->y0 - aw - st->pad * 0.5 - dm.descent,
                  0, PL_COL_TICKTEXT, NULL);
    if (pp->xa.exp10) {
        double w = text_w(c, RND_FACE_REGULAR, st->fs_tick, pp->xa.mult);
        draw_text(c, RND_FACE_REGULAR, st->fs_tick, pp->xa.mult, pp->x1 - w, xlab_base, 0, PL_COL_TICKTEXT, NULL);
    }

    char buf[512];
    double pw = pp->x1 - pp->x0, ph = pp->y1 - pp->y0;
    if (p->xlabel) {
        double room = pw - (pp->xa.exp10 ? 2 * text_w(c, RND_FACE_REGULAR, st->fs_tick, pp->xa.mult) + 8 : 0);
        const char *t = text_fit(c, RND_FACE_REGULAR, st->fs_label, p->xlabel, room, buf, sizeof buf);
        double w = text_w(c, RND_FACE_REGULAR, st->fs_label, t);
        draw_text(c, RND_FACE_REGULAR, st->fs_label, t, pp->x0 + 0.5 * (pw - w), xlab_base, 0, PL_COL_TEXT,
                  pp->out.xlabel);
    }
    if (p->ylabel) {
        const char *t = text_fit(c, RND_FACE_REGULAR, st->fs_label, p->ylabel, ph + pp->B * 0.5, buf, sizeof buf);
        double w = text_w(c, RND_FACE_REGULAR, st->fs_label, t);
        double x = pp->cx0 + st->pad_out + lm.ascent;
        draw_text(c, RND_FACE_REGULAR, st->fs_label, t, x, pp->y0 + 0.5 * (ph + w), 1, PL_COL_TEXT, pp->out.ylabel);
    }
    if (p->title) {
        rnd_text_metrics tm = {0};
        rnd_text_measure(c->font, RND_FACE_REGULAR, st->fs_title, "", &tm);
        const char *t = text_fit(c, RND_FACE_REGULAR, st->fs_title, p->title, pp->cx1 - pp->cx0 - 2 * st->pad_out,
                                 buf, sizeof buf);
        double w = text_w(c, RND_FACE_REGULAR, st->fs_title, t);
        double x = pp->x0 + 0.5 * (pw - w);
        /* centred on the plot, but kept inside the cell */
        if (x + w > pp->cx1 - st->pad_out)
            x = pp->cx1 - st->pad_out - w;
        if (x < pp->cx0 + st->pad_out)
            x = pp->cx0 + st->pad_out;
        draw_text(c, RND_FACE_REGULAR, st->fs_title, t, x, pp->cy0 + st->pad_out + tm.ascent, 0, PL_COL_TEXT,
                  pp->out.title);
    }
    if (!pp->has_data) {
        rnd_text_metrics nm = {0};
        rnd_text_measure(c->font, RND_FACE_REGULAR, st->fs_note, "no data", &nm);
        double nx = pp->x0 + 0.5 * (pw - nm.width), ny = pp->y0 + 0.5 * (ph + nm.ink_top);
        draw_text(c, RND_FACE_REGULAR, st->fs_note, "no data", nx, ny, 0, PL_COL_NOTE, NULL);
        /* the legend should not hide the note either */
        ink_push(c, 0, nx, ny - 0.5 * nm.ink_top, nx + nm.width, ny - 0.5 * nm.ink_top);
        ink_push(c, 0, nx, ny - nm.ink_top, nx + nm.width, ny);
    }
    draw_legend(c, st, pp, cols, canvas_w, canvas_h);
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

static int gl_draw(rnd_ctx *c, int w, int h)
{
    const rnd_glapi *gl = c->api;
    unsigned tex = 0;
    int rc = rnd_font_sync(c->font, gl, &tex);
    if (rc) {
        ctx_fail(c, "rnd_font_sync: glyph atlas upload failed");
        return rc;
    }
    gl->ClearColor(1.0f, 1.0f, 1.0f, 1.0f);
    gl->Disable(GL_SCISSOR_TEST);
    gl->Clear(GL_COLOR_BUFFER_BIT);
    if (c->ni == 0)
        return ctx_glcheck(c, "glClear");
    gl->UseProgram(c->prog);
    gl->Uniform2f(c->u_size, (float)w, (float)h);
    gl->Uniform1i(c->u_atlas, 0);
    gl->BindVertexArray(c->vao);
    gl->BindBuffer(GL_ARRAY_BUFFER, c->vbo);
    /* Reallocate only to grow, then overwrite in place: orphaning with
     * glBufferData every frame made llvmpipe allocate fresh pages each
     * time, and page faults were a third of the frame.  In-place writes do
     * not stall here: the last frame was read back, so the GPU is idle. */
    size_t vb = c->nv * sizeof *c->v, ib = c->ni * sizeof *c->idx;
    if (vb > c->vbo_cap) {
        c->vbo_cap = vb + vb / 2;
        gl->BufferData(GL_ARRAY_BUFFER, (GLsizeiptr)c->vbo_cap, NULL, GL_DYNAMIC_DRAW);
    }
    if (ib > c->ibo_cap) {
        c->ibo_cap = ib + ib / 2;
        gl->BufferData(GL_ELEMENT_ARRAY_BUFFER, (GLsizeiptr)c->ibo_cap, NULL, GL_DYNAMIC_DRAW);
    }
    gl->BufferSubData(GL_ARRAY_BUFFER, 0, (GLsizeiptr)vb, c->v);
    gl->BufferSubData(GL_ELEMENT_ARRAY_BUFFER, 0, (GLsizeiptr)ib, c->idx);
    if ((rc = ctx_glcheck(c, "glBufferData")) != RND_OK) {
        /* the sizes recorded above may not have been allocated: start over */
        c->vbo_cap = c->ibo_cap = 0;
        return rc;
    }
    gl->Enable(GL_BLEND);
    gl->BlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    for (size_t i = 0; i < c->nc; i++) {
        const pl_cmd *k = &c->cmd[i];
        if (!k->count)
            continue;
        if (k->clip) {
            gl->Enable(GL_SCISSOR_TEST);
            gl->Scissor(k->r[0], k->r[1], k->r[2] - k->r[0], k->r[3] - k->r[1]);
        } else {
            gl->Disable(GL_SCISSOR_TEST);
        }
        gl->DrawElements(GL_TRIANGLES, (GLsizei)k->count, GL_UNSIGNED_INT, (void *)(k->first * sizeof(unsigned)));
    }
    gl->Disable(GL_SCISSOR_TEST);
    gl->Disable(GL_BLEND);
    /* wait here, not in the readback, so the timing splits draw and copy */
    gl->Finish();
    return ctx_glcheck(c, "glDrawElements");
}

/* Layout and geometry of the whole figure into c's vertex arrays.  The
 * legend mode of each panel comes in pp[i].legend_mode (the rest of pp is
 * rebuilt). */
static int fig_build(rnd_ctx *c, const rnd_fig *f, pl_panel *pp, const pl_style *st, int W, int H)
{
    int np = f->rows * f->cols;
    c->nv = c->ni = c->nc = 0;
    c->clip = -1;
    c->rc = RND_OK;
    geo_clip(c, NULL);

    /* figure title and the grid of cells */
    double top = 0;
    if (f->title) {
        rnd_text_metrics tm = {0};
        rnd_text_measure(c->font, RND_FACE_BOLD, st->fs_fig, "", &tm);
        char buf[512];
        const char *t = text_fit(c, RND_FACE_BOLD, st->fs_fig, f->title, W - 2 * st->pad_out, buf, sizeof buf);
        double w = text_w(c, RND_FACE_BOLD, st->fs_fig, t);
        draw_text(c, RND_FACE_BOLD, st->fs_fig, t, 0.5 * (W - w), st->pad_out + tm.ascent, 0, PL_COL_TEXT, NULL);
        top = st->pad_out + tm.ascent + tm.descent;
    }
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
            q->has_data = panel_has_data(q->p);
            panel_ranges(q->p, &q->xa.lo, &q->xa.hi, &q->ya.lo, &q->ya.hi);
            panel_vmargins(c, st, q);
        }
    /* rows share top and bottom margins, so plot areas line up */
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
            axis_ticks(c, st, &q->ya, q->y1 - q->y0, 0, text_h(c, st->fs_tick));
            q->L = st->pad_out + (q->p->ylabel ? text_h(c, st->fs_label) + st->pad : 0) + q->ya.maxw + st->tick_gap +
                   st->tick_len + st->aw;
            legend_measure(c, st, q);
            q->R = st->pad_out * 1.5;
            if (q->legend_mode == RND_LEGEND_OUTSIDE && q->nlegend)
                q->R += q->legend_w + st->pad;
        }
    }
    /* columns share left and right margins; then x ticks, whose last label
     * may hang over the right edge: widen R once if it does */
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
                axis_ticks(c, st, &q->xa, q->x1 - q->x0, 1, 0);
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
    for (int i = 0; i < np && !c->rc; i++) {
        draw_panel(c, st, &pp[i], W, H);
    }
    if (c->rc && !c->errmsg[0])
        ctx_fail(c, "building geometry: %s", rnd_strerror(c->rc));
    return c->rc;
}

int rnd_fig_render(rnd_ctx *c, const rnd_fig *f, rnd_canvas *out)
{
    if (!c || !f || !out || !c->gl || !c->font || !c->prog)
        return RND_EINVAL;
    c->errmsg[0] = '\0';
    c->lay_valid = 0;
    if (f->status) {
        ctx_fail(c, "figure was built with an error: %s", rnd_strerror(f->status));
        return f->status;
    }
    int rc = RND_OK;
    int W = f->w, H = f->h, np = f->rows * f->cols;
    pl_panel *pp = calloc((size_t)np, sizeof *pp);
    if (!pp)
        return RND_ENOMEM;
    if ((rc = rnd_canvas_alloc(out, W, H)) != RND_OK)
        goto done;
    if ((rc = rnd_gl_begin(c->gl, W, H)) != RND_OK) {
        ctx_fail(c, "rnd_gl_begin: %s", rnd_gl_errmsg(c->gl));
        goto done;
    }
    double t0 = pl_now_ms();
    rnd_font_frame_begin(c->font);
    double s = f->scale;
    if (!(s > 0)) {
        s = sqrt((double)W / f->cols * ((double)H / f->rows) / (PL_DEFAULT_PANEL_W * PL_DEFAULT_PANEL_H));
        s = fmin(fmax(s, 0.5), 4.0);
    }
    pl_style st;
    style_init(&st, s);
    for (int i = 0; i < np; i++)
        pp[i].legend_mode = f->panels[i].legend;
    if ((rc = fig_build(c, f, pp, &st, W, H)) != RND_OK)
        goto done;
    /* An automatic legend that could only hide data inside the plot goes
     * to the right of it instead; that changes the layout, so build again
     * (rare, and 1-2 ms). */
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
    double t1 = pl_now_ms();
    if ((rc = gl_draw(c, W, H)) != RND_OK)
        goto done;
    double t2 = pl_now_ms();
    if ((rc = rnd_gl_read(c->gl, out)) != RND_OK) {
        ctx_fail(c, "rnd_gl_read: %s", rnd_gl_errmsg(c->gl));
        goto done;
    }

    /* keep the layout for rnd_fig_layout / rnd_fig_map */
    if (c->lay_rows * c->lay_cols < np) {
        rnd_panel_layout *nl = realloc(c->lay, (size_t)np * sizeof *nl);
        if (!nl) {
            rc = RND_ENOMEM;
            goto done;
        }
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
        ctx_fail(c, "rnd_png_write_file(%s): %s", path, rnd_strerror(rc));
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
