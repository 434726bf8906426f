/* schematic.c - the 2-D pen (strokes, discs, fills, math labels) and
 * figure 2.2 drawn with it. */
#include "schematic.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "text.h"

#define SP_OBLIQUE "/usr/share/fonts/truetype/dejavu/DejaVuSans-Oblique.ttf"
#define SP_BOLD_OBLIQUE "/usr/share/fonts/truetype/dejavu/DejaVuSans-BoldOblique.ttf"

/* ---- GL program ------------------------------------------------------------------ */

enum { SP_SOLID = 0, SP_GLYPH = 1, SP_SEG = 2, SP_DISC = 3 };

/* Coverage of a pixel by a shape at signed distance d from the pixel
 * centre (d < 0 inside) is taken as clamp(0.5 - d): the box filter's
 * value for a straight edge, good to a few per cent for curves wider
 * than a pixel. */
static const char sp_vs[] =
    "#version 330 core\n"
    "layout(location = 0) in vec2 a_pos;\n"
    "layout(location = 1) in vec4 a_geo;\n"
    "layout(location = 2) in vec4 a_color;\n"
    "layout(location = 3) in vec2 a_prm;\n"
    "uniform vec2 u_size;\n"
    "out vec2 v_pos;\n"
    "flat out vec4 v_geo;\n"
    "out vec2 v_uv;\n"
    "out vec4 v_color;\n"
    "flat out vec2 v_prm;\n"
    "void main() {\n"
    "    gl_Position = vec4(a_pos / u_size * 2.0 - 1.0, 0.0, 1.0);\n"
    "    v_pos = a_pos;\n"
    "    v_geo = a_geo;\n"
    "    v_uv = a_geo.xy;\n"
    "    v_color = a_color;\n"
    "    v_prm = a_prm;\n"
    "}\n";

static const char sp_fs[] =
    "#version 330 core\n"
    "in vec2 v_pos;\n"
    "flat in vec4 v_geo;\n"
    "in vec2 v_uv;\n"
    "in vec4 v_color;\n"
    "flat in vec2 v_prm;\n"
    "uniform sampler2D u_atlas0;\n"
    "uniform sampler2D u_atlas1;\n"
    "out vec4 o_color;\n"
    "void main() {\n"
    "    int mode = int(v_prm.x + 0.5);\n"
    "    float c = 1.0;\n"
    "    if (mode == 1) {\n"
    "        ivec2 t = ivec2(floor(v_uv));\n"
    "        c = v_prm.y > 0.5 ? texelFetch(u_atlas1, t, 0).r : texelFetch(u_atlas0, t, 0).r;\n"
    "    } else if (mode == 2) {\n"
    "        vec2 pa = v_pos - v_geo.xy, ba = v_geo.zw - v_geo.xy;\n"
    "        float h = clamp(dot(pa, ba) / max(dot(ba, ba), 1e-9), 0.0, 1.0);\n"
    "        c = clamp(v_prm.y + 0.5 - length(pa - ba * h), 0.0, 1.0);\n"
    "    } else if (mode == 3) {\n"
    "        float d = length(v_pos - v_geo.xy) - v_geo.z;\n"
    "        c = v_geo.w > 0.0 ? clamp(0.5 * v_geo.w + 0.5 - abs(d), 0.0, 1.0) : clamp(0.5 - d, 0.0, 1.0);\n"
    "    }\n"
    "    o_color = vec4(v_color.rgb, v_color.a * c);\n"
    "}\n";

int rnd_schem_gl_program(const rnd_glapi *gl, const char *vs_src, const char *fs_src, unsigned *prog,
                         char *errmsg, size_t errlen)
{
    const char *src[2] = {vs_src, fs_src};
    const GLenum type[2] = {GL_VERTEX_SHADER, GL_FRAGMENT_SHADER};
    GLuint sh[2] = {0, 0}, p = 0;
    char log[256] = "";
    GLint ok = 0;
    int rc = RND_EGL;
    for (int i = 0; i < 2; i++) {
        if (!(sh[i] = gl->CreateShader(type[i]))) {
            snprintf(errmsg, errlen, "glCreateShader failed");
            goto done;
        }
        gl->ShaderSource(sh[i], 1, &src[i], NULL);
        gl->CompileShader(sh[i]);
        gl->GetShaderiv(sh[i], GL_COMPILE_STATUS, &ok);
        if (!ok) {
            gl->GetShaderInfoLog(sh[i], (GLsizei)sizeof log, NULL, log);
            snprintf(errmsg, errlen, "glCompileShader(%s): %s", i ? "fragment" : "vertex", log);
            goto done;
        }
    }
    if (!(p = gl->CreateProgram())) {
        snprintf(errmsg, errlen, "glCreateProgram failed");
        goto done;
    }
    gl->AttachShader(p, sh[0]);
    gl->AttachShader(p, sh[1]);
    gl->LinkProgram(p);
    gl->GetProgramiv(p, GL_LINK_STATUS, &ok);
    if (!ok) {
        gl->GetProgramInfoLog(p, (GLsizei)sizeof log, NULL, log);
        snprintf(errmsg, errlen, "glLinkProgram: %s", log);
        gl->DeleteProgram(p);
        goto done;
    }
    *prog = p;
    rc = RND_OK;
done:
    for (int i = 0; i < 2; i++)
        if (sh[i])
            gl->DeleteShader(sh[i]); /* flagged; freed with the program */
    return rc;
}

int rnd_schem_gl_check(const rnd_glapi *gl, const char *step, char *errmsg, size_t errlen)
{
    GLenum e = gl->GetError(), first = e;
    for (int guard = 0; e != GL_NO_ERROR && guard < 16; guard++)
        e = gl->GetError();
    if (first == GL_NO_ERROR)
        return RND_OK;
    snprintf(errmsg, errlen, "%s: GL error 0x%04x", step, (unsigned)first);
    return RND_EGL;
}

/* ---- the pen ----------------------------------------------------------------------- */

typedef struct sp_vtx {
    float x, y;
    float g[4];        /* mode geometry: segment ends, disc centre/radius/outline, texel uv */
    unsigned char c[4];
    float p[2];        /* mode, then half width (segments) or font (glyphs) */
} sp_vtx;

struct rnd_schem_pen {
    rnd_gl *gl;
    const rnd_glapi *api;
    rnd_font *font; /* upright: regular and bold */
    rnd_font *math; /* oblique (NULL: the upright font serves) */
    GLuint prog, vao, vbo, ibo;
    GLint u_size, u_at0, u_at1;
    size_t vbo_cap, ibo_cap;
    sp_vtx *v;
    size_t nv, capv;
    unsigned *idx;
    size_t ni, capi;
    int rc;
    char errmsg[256];
};

static void pen_fail(rnd_schem_pen *p, int rc, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
static void pen_fail(rnd_schem_pen *p, int rc, const char *fmt, ...)
{
    if (p->rc)
        return; /* the first error is the one to report */
    p->rc = rc;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(p->errmsg, sizeof p->errmsg, fmt, ap);
    va_end(ap);
}

int rnd_schem_pen_new(rnd_gl *gl, rnd_schem_pen **out, char *errmsg, size_t errlen)
{
    char why[256] = "";
    if (errmsg && errlen)
        errmsg[0] = '\0';
    if (!gl || !out)
        return RND_EINVAL;
    *out = NULL;
    rnd_schem_pen *p = calloc(1, sizeof *p);
    if (!p)
        return RND_ENOMEM;
    p->gl = gl;
    p->api = rnd_gl_api(gl);
    int rc = rnd_font_new(NULL, NULL, &p->font);
    if (rc) {
        snprintf(why, sizeof why, "rnd_font_new (DejaVu Sans): %s", rnd_strerror(rc));
        goto fail;
    }
    /* the oblique face is cosmetic: without it math labels stay upright */
    if (rnd_font_new(SP_OBLIQUE, SP_BOLD_OBLIQUE, &p->math) != RND_OK)
        p->math = NULL;
    if ((rc = rnd_gl_begin(gl, 1, 1)) != RND_OK) {
        snprintf(why, sizeof why, "rnd_gl_begin: %s", rnd_gl_errmsg(gl));
        goto fail;
    }
    const rnd_glapi *a = p->api;
    unsigned prog = 0;
    if ((rc = rnd_schem_gl_program(a, sp_vs, sp_fs, &prog, why, sizeof why)) != RND_OK)
        goto fail;
    p->prog = prog;
    p->u_size = a->GetUniformLocation(p->prog, "u_size");
    p->u_at0 = a->GetUniformLocation(p->prog, "u_atlas0");
    p->u_at1 = a->GetUniformLocation(p->prog, "u_atlas1");
    a->GenVertexArrays(1, &p->vao);
    a->BindVertexArray(p->vao);
    a->GenBuffers(1, &p->vbo);
    a->GenBuffers(1, &p->ibo);
    a->BindBuffer(GL_ARRAY_BUFFER, p->vbo);
    a->BindBuffer(GL_ELEMENT_ARRAY_BUFFER, p->ibo);
    const GLsizei st = (GLsizei)sizeof(sp_vtx);
    a->VertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, st, (void *)offsetof(sp_vtx, x));
    a->VertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, st, (void *)offsetof(sp_vtx, g));
    a->VertexAttribPointer(2, 4, GL_UNSIGNED_BYTE, GL_TRUE, st, (void *)offsetof(sp_vtx, c));
    a->VertexAttribPointer(3, 2, GL_FLOAT, GL_FALSE, st, (void *)offsetof(sp_vtx, p));
    for (GLuint i = 0; i < 4; i++)
        a->EnableVertexAttribArray(i);
    a->BindVertexArray(0);
    if ((rc = rnd_schem_gl_check(a, "pen vertex array setup", why, sizeof why)) != RND_OK)
        goto fail;
    *out = p;
    return RND_OK;
fail:
    if (errmsg && errlen)
        snprintf(errmsg, errlen, "%s", why[0] ? why : rnd_strerror(rc));
    rnd_schem_pen_free(p);
    return rc;
}

void rnd_schem_pen_free(rnd_schem_pen *p)
{
    if (!p)
        return;
    if (rnd_gl_begin(p->gl, 1, 1) == RND_OK) {
        const rnd_glapi *a = p->api;
        rnd_font_release_gl(p->font, a);
        rnd_font_release_gl(p->math, a);
        if (p->prog)
            a->DeleteProgram(p->prog);
        if (p->vbo)
            a->DeleteBuffers(1, &p->vbo);
        if (p->ibo)
            a->DeleteBuffers(1, &p->ibo);
        if (p->vao)
            a->DeleteVertexArrays(1, &p->vao);
    }
    rnd_font_free(p->font);
    rnd_font_free(p->math);
    free(p->v);
    free(p->idx);
    free(p);
}

void rnd_schem_pen_begin(rnd_schem_pen *p)
{
    if (!p)
        return;
    p->nv = p->ni = 0;
    p->rc = 0;
    p->errmsg[0] = '\0';
    rnd_font_frame_begin(p->font);
    rnd_font_frame_begin(p->math);
}

const char *rnd_schem_pen_errmsg(const rnd_schem_pen *p) { return p ? p->errmsg : ""; }

/* Room for nv vertices and ni indices more; records RND_ENOMEM. */
static int pen_reserve(rnd_schem_pen *p, size_t nv, size_t ni)
{
    if (p->rc)
        return p->rc;
    if (p->nv + nv > p->capv) {
        size_t cap = p->capv ? p->capv : 4096;
        while (cap < p->nv + nv)
            cap *= 2;
        sp_vtx *v = realloc(p->v, cap * sizeof *v);
        if (!v) {
            pen_fail(p, RND_ENOMEM, "pen: out of memory for %zu vertices", cap);
            return p->rc;
        }
        p->v = v;
        p->capv = cap;
    }
    if (p->ni + ni > p->capi) {
        size_t cap = p->capi ? p->capi : 8192;
        while (cap < p->ni + ni)
            cap *= 2;
        unsigned *i = realloc(p->idx, cap * sizeof *i);
        if (!i) {
            pen_fail(p, RND_ENOMEM, "pen: out of memory for %zu indices", cap);
            return p->rc;
        }
        p->idx = i;
        p->capi = cap;
    }
    return RND_OK;
}

static void pen_vtx(rnd_schem_pen *p, double x, double y, const float g[4], rnd_color col, int mode, double prm)
{
    sp_vtx *t = &p->v[p->nv++];
    t->x = (float)x;
    t->y = (float)y;
    memcpy(t->g, g, sizeof t->g);
    t->c[0] = (unsigned char)(col >> 16 & 0xff);
    t->c[1] = (unsigned char)(col >> 8 & 0xff);
    t->c[2] = (unsigned char)(col & 0xff);
    t->c[3] = 255;
    t->p[0] = (float)mode;
    t->p[1] = (float)prm;
}

/* Two triangles over the last four vertices, in order around the quad. */
static void pen_quad(rnd_schem_pen *p)
{
    unsigned b = (unsigned)p->nv - 4, *i = &p->idx[p->ni];
    i[0] = b;
    i[1] = b + 1;
    i[2] = b + 2;
    i[3] = b;
    i[4] = b + 2;
    i[5] = b + 3;
    p->ni += 6;
}

static int pen_finite(rnd_schem_pen *p, const char *what, double a, double b, double c, double d)
{
    if (isfinite(a) && isfinite(b) && isfinite(c) && isfinite(d))
        return 1;
    pen_fail(p, RND_EINVAL, "%s: coordinates not finite", what);
    return 0;
}

void rnd_schem_pen_line(rnd_schem_pen *p, double x0, double y0, double x1, double y1, double width,
                        rnd_color col)
{
    if (!p || p->rc || !pen_finite(p, "rnd_schem_pen_line", x0, y0, x1, y1))
        return;
    if (!(width >= 0.25 && width <= 200.0)) {
        pen_fail(p, RND_EINVAL, "rnd_schem_pen_line: width %g outside 0.25..200", width);
        return;
    }
    if (pen_reserve(p, 4, 6))
        return;
    double hw = 0.5 * width, e = hw + 1.0; /* the quad: stroke, cap and AA fringe */
    double dx = x1 - x0, dy = y1 - y0, l = hypot(dx, dy);
    double tx = l > 1e-9 ? dx / l : 1.0, ty = l > 1e-9 ? dy / l : 0.0;
    double nx = -ty * e, ny = tx * e, ex = tx * e, ey = ty * e;
    const float g[4] = {(float)x0, (float)y0, (float)x1, (float)y1};
    pen_vtx(p, x0 - ex + nx, y0 - ey + ny, g, col, SP_SEG, hw);
    pen_vtx(p, x1 + ex + nx, y1 + ey + ny, g, col, SP_SEG, hw);
    pen_vtx(p, x1 + ex - nx, y1 + ey - ny, g, col, SP_SEG, hw);
    pen_vtx(p, x0 - ex - nx, y0 - ey - ny, g, col, SP_SEG, hw);
    pen_quad(p);
}

void rnd_schem_pen_polyline(rnd_schem_pen *p, const double *xy, size_t n, int closed, double width,
                            rnd_color col)
{
    if (!p || p->rc)
        return;
    if (!xy || n < 2) {
        pen_fail(p, RND_EINVAL, "rnd_schem_pen_polyline: %zu points (at least 2)", n);
        return;
    }
    /* one capsule a segment: the round ends are the joins */
    for (size_t i = 0; i + 1 < n; i++)
        rnd_schem_pen_line(p, xy[2 * i], xy[2 * i + 1], xy[2 * i + 2], xy[2 * i + 3], width, col);
    if (closed && n > 2)
        rnd_schem_pen_line(p, xy[2 * n - 2], xy[2 * n - 1], xy[0], xy[1], width, col);
}

void rnd_schem_pen_fill(rnd_schem_pen *p, const double *xy, size_t n, rnd_color col)
{
    if (!p || p->rc)
        return;
    if (!xy || n < 3) {
        pen_fail(p, RND_EINVAL, "rnd_schem_pen_fill: %zu points (at least 3)", n);
        return;
    }
    for (size_t i = 0; i < n; i++)
        if (!pen_finite(p, "rnd_schem_pen_fill", xy[2 * i], xy[2 * i + 1], 0, 0))
            return;
    if (pen_reserve(p, n, 3 * (n - 2)))
        return;
    const float g[4] = {0, 0, 0, 0};
    unsigned b = (unsigned)p->nv;
    for (size_t i = 0; i < n; i++)
        pen_vtx(p, xy[2 * i], xy[2 * i + 1], g, col, SP_SOLID, 0);
    for (size_t i = 1; i + 1 < n; i++) {
        p->idx[p->ni++] = b;
        p->idx[p->ni++] = b + (unsigned)i;
        p->idx[p->ni++] = b + (unsigned)i + 1;
    }
}

void rnd_schem_pen_disc(rnd_schem_pen *p, double x, double y, double r, double outline_w, rnd_color col)
{
    if (!p || p->rc || !pen_finite(p, "rnd_schem_pen_disc", x, y, r, outline_w))
        return;
    if (r < 0 || outline_w < 0) {
        pen_fail(p, RND_EINVAL, "rnd_schem_pen_disc: radius %g, outline %g (>= 0)", r, outline_w);
        return;
    }
    if (pen_reserve(p, 4, 6))
        return;
    double e = r + 0.5 * outline_w + 1.0;
    const float g[4] = {(float)x, (float)y, (float)r, (float)outline_w};
    pen_vtx(p, x - e, y - e, g, col, SP_DISC, 0);
    pen_vtx(p, x + e, y - e, g, col, SP_DISC, 0);
    pen_vtx(p, x + e, y + e, g, col, SP_DISC, 0);
    pen_vtx(p, x - e, y + e, g, col, SP_DISC, 0);
    pen_quad(p);
}

void rnd_schem_pen_arrowhead(rnd_schem_pen *p, double x, double y, double dx, double dy, double len,
                             rnd_color col)
{
    double l = hypot(dx, dy);
    if (!p || p->rc || !(l > 0))
        return;
    double tx = dx / l, ty = dy / l, bx = x - tx * len, by = y - ty * len, hw = 0.4 * len;
    const double tri[6] = {x, y, bx - ty * hw, by + tx * hw, bx + ty * hw, by - tx * hw};
    rnd_schem_pen_fill(p, tri, 3, col);
    /* a hairline around it smooths the fill's hard edges */
    rnd_schem_pen_polyline(p, tri, 3, 1, 0.6, col);
}

/* ---- math labels --------------------------------------------------------------------- */

#define SP_SUB_SCALE 0.68
#define SP_SUB_DROP 0.24
#define SP_MAX_RUNS 24

typedef struct sp_run {
    char s[96];
    int sub;
} sp_run;

/* Split markup into runs of main text and subscripts; returns the count,
 * -1 when it does not fit. */
static int sp_parse(const char *m, sp_run *run)
{
    int n = 0;
    size_t k = 0;
    int sub = 0;
#define SP_FLUSH()                                                                 \
    do {                                                                           \
        if (k) {                                                                   \
            if (n == SP_MAX_RUNS)                                                  \
                return -1;                                                         \
            run[n].s[k] = '\0';                                                    \
            run[n++].sub = sub;                                                    \
            k = 0;                                                                 \
        }                                                                          \
    } while (0)
#define SP_PUT(ch)                                                                 \
    do {                                                                           \
        if (k + 1 >= sizeof run[0].s)                                              \
            return -1;                                                             \
        if (n == SP_MAX_RUNS)                                                      \
            return -1;                                                             \
        run[n].s[k++] = (ch);                                                      \
    } while (0)
    for (const char *c = m; *c;) {
        if (c[0] == '_' && c[1] == '_') {
            SP_PUT('_');
            c += 2;
        } else if (c[0] == '_') {
            SP_FLUSH();
            sub = 1;
            c++;
            if (*c == '{') {
                for (c++; *c && *c != '}'; c++)
                    SP_PUT(*c);
                if (*c == '}')
                    c++;
            } else {
                for (; (*c >= 'a' && *c <= 'z') || (*c >= 'A' && *c <= 'Z') || (*c >= '0' && *c <= '9'); c++)
                    SP_PUT(*c);
            }
            SP_FLUSH();
            sub = 0;
        } else {
            SP_PUT(*c);
            c++;
        }
    }
    SP_FLUSH();
    return n;
#undef SP_FLUSH
#undef SP_PUT
}

typedef struct sp_glyphcb {
    rnd_schem_pen *p;
    rnd_color col;
    float font;
} sp_glyphcb;

static int sp_glyph(void *user, const rnd_glyph_quad *q)
{
    sp_glyphcb *t = user;
    rnd_schem_pen *p = t->p;
    if (pen_reserve(p, 4, 6))
        return p->rc;
    for (int k = 0; k < 4; k++) {
        const float g[4] = {q->u[k], q->v[k], 0, 0};
        pen_vtx(p, (double)q->x[k], (double)q->y[k], g, t->col, SP_GLYPH, (double)t->font);
    }
    pen_quad(p);
    return 0;
}

/* Lay out (draw != 0) or only measure markup; the box as the header says. */
static int sp_text(rnd_schem_pen *p, const char *markup, double x, double y, double size, int flags,
                   rnd_color col, double box[4], int draw)
{
    sp_run run[SP_MAX_RUNS];
    double wrun[SP_MAX_RUNS];
    if (!p || !markup || !(size > 1.0 && size < 2000.0) || !isfinite(x) || !isfinite(y))
        return RND_EINVAL;
    int n = sp_parse(markup, run);
    if (n < 0) {
        pen_fail(p, RND_EINVAL, "label \"%.40s\": too long or too many subscripts", markup);
        return RND_EINVAL;
    }
    rnd_font *f = (flags & RND_SCHEM_MATH) && p->math ? p->math : p->font;
    int face = flags & RND_SCHEM_BOLD ? RND_FACE_BOLD : RND_FACE_REGULAR;
    rnd_text_metrics m, cap;
    int rc = rnd_text_measure(f, face, size, "H", &cap);
    if (!rc)
        rc = rnd_text_measure(f, face, size, "", &m);
    double width = 0.0, desc = m.descent;
    for (int i = 0; i < n && !rc; i++) {
        double sz = run[i].sub ? size * SP_SUB_SCALE : size;
        rnd_text_metrics r;
        if ((rc = rnd_text_measure(f, face, sz, run[i].s, &r)) != RND_OK)
            break;
        wrun[i] = r.width;
        width += r.width;
        if (run[i].sub && SP_SUB_DROP * size + r.descent > desc)
            desc = SP_SUB_DROP * size + r.descent;
    }
    if (rc) {
        pen_fail(p, rc, "measuring label \"%.40s\": %s", markup, rnd_strerror(rc));
        return rc;
    }
    int h = flags & 3, v = flags & 12;
    double x0 = h == RND_SCHEM_CENTER ? x - 0.5 * width : h == RND_SCHEM_RIGHT ? x - width : x;
    double base = v == RND_SCHEM_MIDDLE ? y + 0.5 * cap.ink_top
                  : v == RND_SCHEM_TOP  ? y + m.ascent
                  : v == RND_SCHEM_BOTTOM ? y - desc
                                          : y;
    if (box) {
        box[0] = x0;
        box[1] = base - m.ascent;
        box[2] = x0 + width;
        box[3] = base + desc;
    }
    if (!draw || p->rc)
        return p->rc;
    sp_glyphcb cb = {p, col, f == p->math ? 1.0f : 0.0f};
    double cx = x0;
    for (int i = 0; i < n; i++) {
        double sz = run[i].sub ? size * SP_SUB_SCALE : size;
        double by = run[i].sub ? base + SP_SUB_DROP * size : base;
        rc = rnd_text_layout(f, face, sz, run[i].s, cx, by, 0, sp_glyph, &cb);
        if (rc) {
            pen_fail(p, rc, "rnd_text_layout(\"%.40s\"): %s", run[i].s, rnd_strerror(rc));
            return rc;
        }
        cx += wrun[i];
    }
    return RND_OK;
}

int rnd_schem_pen_text(rnd_schem_pen *p, const char *markup, double x, double y, double size, int flags,
                       rnd_color col, double box[4])
{
    if (box)
        memset(box, 0, 4 * sizeof *box);
    if (p && p->rc)
        return p->rc;
    int rc = sp_text(p, markup, x, y, size, flags, col, box, 1);
    if (rc && p)
        pen_fail(p, rc, "rnd_schem_pen_text(\"%.40s\"): bad argument", markup ? markup : "(null)");
    return rc;
}

int rnd_schem_pen_measure(rnd_schem_pen *p, const char *markup, double size, int flags, double box[4])
{
    if (!box)
        return RND_EINVAL;
    memset(box, 0, 4 * sizeof *box);
    return sp_text(p, markup, 0.0, 0.0, size, flags, 0, box, 0);
}

int rnd_schem_pen_flush(rnd_schem_pen *p, int w, int h)
{
    if (!p || w < 1 || h < 1)
        return RND_EINVAL;
    if (p->rc)
        return p->rc;
    const rnd_glapi *a = p->api;
    unsigned tex0 = 0, tex1 = 0;
    int rc = rnd_font_sync(p->font, a, &tex0);
    if (!rc && p->math)
        rc = rnd_font_sync(p->math, a, &tex1);
    if (rc) {
        pen_fail(p, rc, "rnd_font_sync: glyph atlas upload failed");
        return rc;
    }
    if (p->ni == 0)
        return RND_OK;
    /* rnd_font_sync binds unit 0: put each atlas on its own unit after */
    a->ActiveTexture(GL_TEXTURE1);
    a->BindTexture(GL_TEXTURE_2D, p->math ? tex1 : tex0);
    a->ActiveTexture(GL_TEXTURE0);
    a->BindTexture(GL_TEXTURE_2D, tex0);
    a->UseProgram(p->prog);
    a->Uniform2f(p->u_size, (float)w, (float)h);
    a->Uniform1i(p->u_at0, 0);
    a->Uniform1i(p->u_at1, 1);
    a->BindVertexArray(p->vao);
    a->BindBuffer(GL_ARRAY_BUFFER, p->vbo);
    size_t vb = p->nv * sizeof *p->v, ib = p->ni * sizeof *p->idx;
    /* grow only, then overwrite in place (plot.c measured why) */
    if (vb > p->vbo_cap) {
        p->vbo_cap = vb + vb / 2;
        a->BufferData(GL_ARRAY_BUFFER, (GLsizeiptr)p->vbo_cap, NULL, GL_DYNAMIC_DRAW);
    }
    if (ib > p->ibo_cap) {
        p->ibo_cap = ib + ib / 2;
        a->BufferData(GL_ELEMENT_ARRAY_BUFFER, (GLsizeiptr)p->ibo_cap, NULL, GL_DYNAMIC_DRAW);
    }
    a->BufferSubData(GL_ARRAY_BUFFER, 0, (GLsizeiptr)vb, p->v);
    a->BufferSubData(GL_ELEMENT_ARRAY_BUFFER, 0, (GLsizeiptr)ib, p->idx);
    a->Disable(GL_DEPTH_TEST);
    a->Disable(GL_CULL_FACE);
    a->Enable(GL_BLEND);
    a->BlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    a->DrawElements(GL_TRIANGLES, (GLsizei)p->ni, GL_UNSIGNED_INT, NULL);
    a->Disable(GL_BLEND);
    a->BindVertexArray(0);
    p->nv = p->ni = 0;
    rc = rnd_schem_gl_check(a, "pen draw (glBufferData/glDrawElements)", p->errmsg, sizeof p->errmsg);
    if (rc)
        p->vbo_cap = p->ibo_cap = 0; /* the sizes may not have been allocated */
    return rc;
}

/* ---- figure 2.2 ------------------------------------------------------------------------ */

#define SC_INK 0x1E2328u
#define SC_VALUE 0x4A5560u
#define SC_GLOBE_FILL 0xF1F4F8u
#define SC_CE_FILL 0xFBE3CBu
#define SC_BLOCK_FILL 0xFFF6ECu
#define SC_MASS_FILL 0x8C9BAAu
#define SC_FLUID 0xD6E4F0u
#define SC_FORCE 0xC0392Bu
#define SC_BG 0xFFFFFFu
#define SC_MAX_LABELS 64
#define SC_DESIGN_H 720.0 /* design units: 1600 x 720, y 0 at the top */

typedef struct sc_label {
    char sym[24];
    double box[4];
} sc_label;

struct rnd_schem {
    rnd_schem_pen *pen;
    rnd_gl *gl;
    double s, ox, oy; /* design units (1600 x 900) to pixels */
    double lw, thin;  /* stroke widths, pixels */
    const rnd_schem_in *in;
    sc_label lab[SC_MAX_LABELS];
    int nlab, valid;
    double gx, gy, gr;
    char errmsg[320];
};

void rnd_schem_defaults(rnd_schem_in *in)
{
    if (!in)
        return;
    memset(in, 0, sizeof *in);
    in->w = 1600;
    in->h = 720;
}

int rnd_schem_new(rnd_gl *gl, rnd_schem **out, char *errmsg, size_t errlen)
{
    if (!out)
        return RND_EINVAL;
    *out = NULL;
    rnd_schem *s = calloc(1, sizeof *s);
    if (!s)
        return RND_ENOMEM;
    int rc = rnd_schem_pen_new(gl, &s->pen, errmsg, errlen);
    if (rc) {
        free(s);
        return rc;
    }
    s->gl = gl;
    *out = s;
    return RND_OK;
}

void rnd_schem_free(rnd_schem *s)
{
    if (!s)
        return;
    rnd_schem_pen_free(s->pen);
    free(s);
}

const char *rnd_schem_errmsg(const rnd_schem *s) { return s ? s->errmsg : ""; }

/* design units to pixels */
static double SX(const rnd_schem *s, double u) { return s->ox + s->s * u; }
static double SY(const rnd_schem *s, double u) { return s->oy + s->s * u; }

static void sc_line(rnd_schem *s, double x0, double y0, double x1, double y1, double w)
{
    rnd_schem_pen_line(s->pen, SX(s, x0), SY(s, y0), SX(s, x1), SY(s, y1), w, SC_INK);
}

static void sc_rect(rnd_schem *s, double x0, double y0, double x1, double y1, rnd_color fill, double w)
{
    const double q[8] = {SX(s, x0), SY(s, y0), SX(s, x1), SY(s, y0), SX(s, x1), SY(s, y1), SX(s, x0), SY(s, y1)};
    rnd_schem_pen_fill(s->pen, q, 4, fill);
    rnd_schem_pen_polyline(s->pen, q, 4, 1, w, SC_INK);
}

/* The value entry for symbol, or NULL. */
static const rnd_schem_value *sc_value(const rnd_schem *s, const char *sym)
{
    for (size_t i = 0; i < s->in->n_values; i++)
        if (!strcmp(s->in->values[i].symbol, sym))
            return &s->in->values[i];
    return NULL;
}

/* A symbol's label at design (x, y) with flags; the value of valkey (NULL:
 * of sym itself), when given, at design height vy: below the label when vy
 * is the label's own y and the label hangs down (TOP), else as its own
 * line at vy (TOP-anchored when vy > y, BOTTOM-anchored above), so a value
 * never lands on the element the label names.  A value of another symbol
 * (F_max beside F_act) is written "F_max = 100 gt".  The box (label and
 * value) is recorded for rnd_schem_label_box. */
static void sc_label_at(rnd_schem *s, const char *sym, double x, double y, int flags, const char *valkey,
                        double vy)
{
    double box[4], vb[4];
    const double fs = 30.0 * s->s, vfs = 21.0 * s->s;
    const rnd_schem_value *v = sc_value(s, valkey ? valkey : sym);
    char txt[256];
    if (v)
        snprintf(txt, sizeof txt, "%s%s%s%s%s", valkey ? valkey : "", valkey ? " = " : "", v->value,
                 v->unit[0] ? " " : "", v->unit);
    int h = flags & 3;
    if (v && vy == y && (flags & 12) == RND_SCHEM_BOTTOM) {
        /* stacked upward: the value next to the element, the label above */
        rnd_schem_pen_text(s->pen, txt, SX(s, x), SY(s, y), vfs, h | RND_SCHEM_BOTTOM, SC_VALUE, vb);
        rnd_schem_pen_text(s->pen, sym, SX(s, x), vb[1] - 1.0 * s->s, fs, h | RND_SCHEM_BOTTOM | RND_SCHEM_MATH,
                           SC_INK, box);
    } else {
        rnd_schem_pen_text(s->pen, sym, SX(s, x), SY(s, y), fs, flags | RND_SCHEM_MATH, SC_INK, box);
        if (v) {
            int below = vy == y || vy > y;
            double py = vy == y ? box[3] + 2.0 * s->s : SY(s, vy);
            rnd_schem_pen_text(s->pen, txt, SX(s, x), py, vfs, h | (below ? RND_SCHEM_TOP : RND_SCHEM_BOTTOM),
                               SC_VALUE, vb);
        }
    }
    if (v) {
        box[0] = fmin(box[0], vb[0]);
        box[1] = fmin(box[1], vb[1]);
        box[2] = fmax(box[2], vb[2]);
        box[3] = fmax(box[3], vb[3]);
    }
    if (s->nlab < SC_MAX_LABELS) {
        sc_label *l = &s->lab[s->nlab++];
        snprintf(l->sym, sizeof l->sym, "%s", sym);
        memcpy(l->box, box, sizeof l->box);
    }
}

/* A zig-zag spring from x0 to x1 at height y (design units): straight leads
 * of a sixth of the length at each end, n half-waves of amplitude amp. */
static void sc_spring(rnd_schem *s, double x0, double x1, double y, double amp, int n)
{
    double q[2 * 40];
    size_t m = 0;
    double lead = (x1 - x0) / 6.0, a = x0 + lead, b = x1 - lead;
    q[m++] = SX(s, x0);
    q[m++] = SY(s, y);
    q[m++] = SX(s, a);
    q[m++] = SY(s, y);
    for (int i = 0; i < n; i++) {
        q[m++] = SX(s, a + (b - a) * (i + 0.5) / n);
        q[m++] = SY(s, y + (i % 2 ? amp : -amp));
    }
    q[m++] = SX(s, b);
    q[m++] = SY(s, y);
    q[m++] = SX(s, x1);
    q[m++] = SY(s, y);
    rnd_schem_pen_polyline(s->pen, q, m / 2, 0, s->lw, SC_INK);
}

/* A dashpot from x0 to x1 at y: a cylinder (open toward x1) of half height
 * hh with fluid in it, and a piston on a rod from x1.  flip: the cylinder
 * at x1's end instead. */
static void sc_dashpot(rnd_schem *s, double x0, double x1, double y, double hh, int flip)
{
    double L = x1 - x0, c0 = x0 + 0.22 * L, c1 = x0 + 0.62 * L, pis = x0 + 0.50 * L;
    if (flip) {
        c0 = x1 - 0.22 * L;
        c1 = x1 - 0.62 * L;
        pis = x1 - 0.50 * L;
    }
    double lo = fmin(c0, c1), hi = fmax(c0, c1);
    const double fl[8] = {SX(s, lo), SY(s, y - hh), SX(s, hi), SY(s, y - hh),
                          SX(s, hi), SY(s, y + hh), SX(s, lo), SY(s, y + hh)};
    rnd_schem_pen_fill(s->pen, fl, 4, SC_FLUID);
    const double cup[8] = {SX(s, c1), SY(s, y - hh), SX(s, c0), SY(s, y - hh),
                           SX(s, c0), SY(s, y + hh), SX(s, c1), SY(s, y + hh)};
    rnd_schem_pen_polyline(s->pen, cup, 4, 0, s->lw, SC_INK);
    sc_line(s, flip ? x1 : x0, y, c0, y, s->lw);
    sc_line(s, pis, y - 0.72 * hh, pis, y + 0.72 * hh, s->lw * 1.6);
    sc_line(s, pis, y, flip ? x0 : x1, y, s->lw);
}

/* A fixed origin: a wall at x from y0 to y1, hatched on the side dir
 * (-1 left, +1 right). */
static void sc_wall(rnd_schem *s, double x, double y0, double y1, int dir)
{
    sc_line(s, x, y0, x, y1, s->lw * 1.4);
    for (double y = y0 + 6; y <= y1 + 1e-9; y += 14)
        sc_line(s, x, y, x + dir * 13, y - 13, s->thin);
}

/* A dimension line from x0 to x1 at y with extension lines up to yref0
 * (at x0) and yref1 (at x1), and the label below. */
static void sc_dimension(rnd_schem *s, double x0, double x1, double y, double yref0, double yref1,
                         const char *sym)
{
    sc_line(s, x0, yref0, x0, y + 10, s->thin);
    sc_line(s, x1, yref1, x1, y + 10, s->thin);
    sc_line(s, x0, y, x1, y, s->thin);
    double al = 16.0 * s->s;
    rnd_schem_pen_arrowhead(s->pen, SX(s, x0), SY(s, y), -1, 0, al, SC_INK);
    rnd_schem_pen_arrowhead(s->pen, SX(s, x1), SY(s, y), 1, 0, al, SC_INK);
    sc_label_at(s, sym, 0.5 * (x0 + x1), y + 10, RND_SCHEM_CENTER | RND_SCHEM_TOP, NULL, y + 10);
}

/* One muscle and its tendon, from the origin wall to the top of the globe:
 * dir -1 for the agonist (left of the globe), +1 for the antagonist. */
static void sc_muscle(rnd_schem *s, int dir, double gx, double top)
{
    const char *n = dir < 0 ? "1" : "2";
    char sym[24];
    /* x positions measured from the globe's centre outward */
#define MX(d) (gx + dir * (d))
    const double wall = 715, rail_o = 680, rail_i = 360, mass_o = 335, mass_i = 265;
    const double yb[3] = {top - 118, top, top + 100}; /* CE, K_pe, B_pm */
    sc_wall(s, MX(wall), yb[0] - 70, yb[2] + 40, dir);
    sc_line(s, MX(wall), top, MX(rail_o), top, s->lw);
    /* the rails the three parallel elements hang between */
    sc_line(s, MX(rail_o), yb[0], MX(rail_o), yb[2], s->lw);
    sc_line(s, MX(rail_i), yb[0], MX(rail_i), yb[2], s->lw);
    sc_line(s, MX(rail_i), top, MX(mass_o), top, s->lw);

    /* contractile element: a box with the force-length and force-velocity
     * blocks, multiplied (with a F_max) into F_act */
    double c0 = MX(rail_o - 16), c1 = MX(rail_i + 16);
    double lo = fmin(c0, c1), hi = fmax(c0, c1);
    sc_line(s, MX(rail_o), yb[0], c0, yb[0], s->lw);
    sc_line(s, c1, yb[0], MX(rail_i), yb[0], s->lw);
    sc_rect(s, lo, yb[0] - 46, hi, yb[0] + 46, SC_CE_FILL, s->lw);
    double bw = 112, gap = (hi - lo - 2 * bw) / 3.0;
    const char *blk[2] = {"F_l(l_m)", "F_v(v)"};
    for (int k = 0; k < 2; k++) {
        /* the force-length block nearer the origin, on both sides */
        int slot = dir < 0 ? k : 1 - k;
        double b0 = lo + gap + slot * (bw + gap);
        sc_rect(s, b0, yb[0] - 27, b0 + bw, yb[0] + 27, SC_BLOCK_FILL, s->thin);
        rnd_schem_pen_text(s->pen, blk[k], SX(s, b0 + 0.5 * bw), SY(s, yb[0]), 24.0 * s->s,
                           RND_SCHEM_CENTER | RND_SCHEM_MIDDLE | RND_SCHEM_MATH, SC_INK, NULL);
    }
    rnd_schem_pen_text(s->pen, "×", SX(s, 0.5 * (lo + hi)), SY(s, yb[0]), 26.0 * s->s,
                       RND_SCHEM_CENTER | RND_SCHEM_MIDDLE, SC_INK, NULL);
    snprintf(sym, sizeof sym, "F_act%s", n);
    sc_label_at(s, sym, 0.5 * (lo + hi), yb[0] - 50, RND_SCHEM_CENTER | RND_SCHEM_BOTTOM, "F_max", yb[0] - 50);

    /* passive elasticity and viscosity */
    sc_spring(s, MX(rail_o), MX(rail_i), yb[1], 16, 10);
    sc_label_at(s, "K_pe", 0.5 * (MX(rail_o) + MX(rail_i)), yb[1] - 24, RND_SCHEM_CENTER | RND_SCHEM_BOTTOM, NULL,
                yb[1] + 22);
    sc_dashpot(s, fmin(MX(rail_o), MX(rail_i)), fmax(MX(rail_o), MX(rail_i)), yb[2], 22, dir > 0);
    sc_label_at(s, "B_pm", 0.5 * (MX(rail_o) + MX(rail_i)), yb[2] + 30, RND_SCHEM_CENTER | RND_SCHEM_TOP, NULL,
                yb[2] + 30);

    /* the muscle mass, then the series tendon to the globe */
    sc_rect(s, fmin(MX(mass_o), MX(mass_i)), top - 36, fmax(MX(mass_o), MX(mass_i)), top + 36, SC_MASS_FILL,
            s->lw);
    rnd_schem_pen_text(s->pen, "M", SX(s, MX(0.5 * (mass_o + mass_i))), SY(s, top), 30.0 * s->s,
                       RND_SCHEM_CENTER | RND_SCHEM_MIDDLE | RND_SCHEM_MATH, 0xFFFFFFu, NULL);
    const rnd_schem_value *mv = sc_value(s, "M");
    if (mv) {
        char txt[200];
        snprintf(txt, sizeof txt, "%s %s", mv->value, mv->unit);
        /* above the block: the extension line of l_m runs down from it */
        rnd_schem_pen_text(s->pen, txt, SX(s, MX(0.5 * (mass_o + mass_i))), SY(s, top - 42), 21.0 * s->s,
                           RND_SCHEM_CENTER | RND_SCHEM_BOTTOM, SC_VALUE, NULL);
    }
    sc_spring(s, MX(mass_i), MX(0), top, 14, 8);
    sc_label_at(s, "K_t", MX(0.5 * (mass_i + 60)), top - 26, RND_SCHEM_CENTER | RND_SCHEM_BOTTOM, NULL, top + 22);

    /* the tendon force on the globe, pulling toward the muscle */
    double fa0 = MX(30), fa1 = MX(120);
    rnd_schem_pen_line(s->pen, SX(s, fa0), SY(s, top - 66), SX(s, fa1), SY(s, top - 66), s->lw * 1.3, SC_FORCE);
    rnd_schem_pen_arrowhead(s->pen, SX(s, fa1 + dir * 6), SY(s, top - 66), dir, 0, 20.0 * s->s, SC_FORCE);
    snprintf(sym, sizeof sym, "F_t%s", n);
    sc_label_at(s, sym, 0.5 * (fa0 + fa1), top - 76, RND_SCHEM_CENTER | RND_SCHEM_BOTTOM, NULL, top - 76);

    /* the muscle length, from the origin to the mass */
    snprintf(sym, sizeof sym, "l_m%s", n);
    double wy = yb[2] + 40, my = top + 36;
    if (dir < 0)
        sc_dimension(s, MX(wall), MX(mass_o), yb[2] + 120, wy, my, sym);
    else
        sc_dimension(s, MX(mass_o), MX(wall), yb[2] + 120, my, wy, sym);

    /* side heading */
    rnd_schem_pen_text(s->pen, dir < 0 ? "agonist (muscle 1)" : "antagonist (muscle 2)",
                       SX(s, MX(0.5 * (wall + mass_i))), SY(s, yb[0] - 150), 27.0 * s->s,
                       RND_SCHEM_CENTER | RND_SCHEM_BOTTOM | RND_SCHEM_BOLD, SC_INK, NULL);
#undef MX
}

static void sc_globe(rnd_schem *s, double gx, double gy, double R)
{
    rnd_schem_pen *p = s->pen;
    rnd_schem_pen_disc(p, SX(s, gx), SY(s, gy), s->s * R, 0, SC_GLOBE_FILL);
    rnd_schem_pen_disc(p, SX(s, gx), SY(s, gy), s->s * R, s->lw * 1.3, SC_INK);
    rnd_schem_pen_disc(p, SX(s, gx), SY(s, gy), 4.5 * s->s, 0, SC_INK);
    /* the tendons' insertion at the top, where both forces act */
    rnd_schem_pen_disc(p, SX(s, gx), SY(s, gy - R), 6.0 * s->s, 0, SC_INK);
    sc_label_at(s, "J_g", gx, gy + 14, RND_SCHEM_CENTER | RND_SCHEM_TOP, NULL, gy + 14);

    /* θ: counter-clockwise on the page (the agonist pulls the top left),
     * an arc inside the rim from the upper right over the top */
    const int na = 40;
    double q[2 * 41], ra = R - 30, a0 = -20.0, a1 = -160.0; /* degrees, y down: negative is up */
    for (int i = 0; i <= na; i++) {
        double a = (a0 + (a1 - a0) * i / na) * M_PI / 180.0;
        q[2 * i] = SX(s, gx + ra * cos(a));
        q[2 * i + 1] = SY(s, gy + ra * sin(a));
    }
    rnd_schem_pen_polyline(p, q, (size_t)na + 1, 0, s->thin * 1.3, SC_INK);
    double ae = a1 * M_PI / 180.0;
    /* tangent of the arc at its end, in the direction of travel */
    rnd_schem_pen_arrowhead(p, SX(s, gx + ra * cos(ae)), SY(s, gy + ra * sin(ae)), -sin(ae), cos(ae), 18.0 * s->s,
                            SC_INK);
    sc_label_at(s, "θ", gx, gy - ra + 12, RND_SCHEM_CENTER | RND_SCHEM_TOP, NULL, gy - ra + 12);

    /* the orbit's elasticity and viscosity on the rim at the bottom */
    double by = gy + R;
    rnd_schem_pen_disc(p, SX(s, gx), SY(s, by), 6.0 * s->s, 0, SC_INK);
    sc_spring(s, gx - 240, gx, by, 14, 8);
    sc_wall(s, gx - 240, by - 36, by + 36, -1);
    sc_label_at(s, "K_g", gx - 120, by + 26, RND_SCHEM_CENTER | RND_SCHEM_TOP, NULL, by + 26);
    sc_dashpot(s, gx, gx + 240, by, 20, 1);
    sc_wall(s, gx + 240, by - 36, by + 36, 1);
    sc_label_at(s, "B_g", gx + 120, by + 30, RND_SCHEM_CENTER | RND_SCHEM_TOP, NULL, by + 30);
}

/* Values no element carries, in one line under the drawing. */
static void sc_other_values(rnd_schem *s, double y)
{
    static const char *const known[] = {"J_g", "B_g", "K_g", "K_pe", "B_pm", "K_t", "M", "F_max"};
    char line[1024];
    size_t k = 0;
    line[0] = '\0';
    for (size_t i = 0; i < s->in->n_values; i++) {
        const rnd_schem_value *v = &s->in->values[i];
        int is_known = 0;
        for (size_t j = 0; j < sizeof known / sizeof known[0]; j++)
            is_known |= !strcmp(v->symbol, known[j]);
        if (is_known || k + 8 >= sizeof line)
            continue;
        int m = snprintf(line + k, sizeof line - k, "%s%s = %s%s%s", k ? "    " : "", v->symbol, v->value,
                         v->unit[0] ? " " : "", v->unit);
        if (m < 0 || (size_t)m >= sizeof line - k)
            break;
        k += (size_t)m;
    }
    if (k)
        rnd_schem_pen_text(s->pen, line, SX(s, 800), SY(s, y), 22.0 * s->s, RND_SCHEM_CENTER | RND_SCHEM_BOTTOM,
                           SC_VALUE, NULL);
}

int rnd_schem_render(rnd_schem *s, const rnd_schem_in *in, rnd_canvas *out)
{
    if (!s)
        return RND_EINVAL;
    s->valid = 0;
    s->nlab = 0;
    s->errmsg[0] = '\0';
    if (!in || !out) {
        snprintf(s->errmsg, sizeof s->errmsg, "rnd_schem_render: NULL %s", in ? "canvas" : "input");
        return RND_EINVAL;
    }
    if (in->w < 200 || in->h < 200 || in->w > 16384 || in->h > 16384) {
        snprintf(s->errmsg, sizeof s->errmsg, "size %dx%d: w and h must be 200..16384", in->w, in->h);
        return RND_EINVAL;
    }
    if (in->samples != 0 && in->samples != 2 && in->samples != 4 && in->samples != 8) {
        snprintf(s->errmsg, sizeof s->errmsg, "samples %d: accepted 0, 2, 4, 8", in->samples);
        return RND_EINVAL;
    }
    if (in->n_values && !in->values) {
        snprintf(s->errmsg, sizeof s->errmsg, "values: NULL with n_values %zu", in->n_values);
        return RND_EINVAL;
    }
    for (size_t i = 0; i < in->n_values; i++)
        if (!in->values[i].symbol || !in->values[i].value || !in->values[i].unit) {
            snprintf(s->errmsg, sizeof s->errmsg, "values[%zu]: NULL symbol, value or unit", i);
            return RND_EINVAL;
        }
    /* the GL target first: a size GL refuses fails before any allocation */
    rnd_gl_target tg = {0, in->samples};
    int rc = rnd_gl_begin_target(s->gl, in->w, in->h, &tg);
    if (rc) {
        snprintf(s->errmsg, sizeof s->errmsg, "rnd_gl_begin_target(%dx%d): %s", in->w, in->h,
                 rnd_gl_errmsg(s->gl));
        return rc;
    }
    if ((rc = rnd_canvas_alloc(out, in->w, in->h)) != RND_OK) {
        snprintf(s->errmsg, sizeof s->errmsg, "rnd_canvas_alloc(%dx%d): %s", in->w, in->h, rnd_strerror(rc));
        return rc;
    }
    s->in = in;
    /* the design, scaled to fit and centred, under the title */
    double title_h = in->title && in->title[0] ? 60.0 : 0.0;
    s->s = fmin(in->w / 1600.0, in->h / (SC_DESIGN_H + title_h));
    s->ox = 0.5 * (in->w - 1600.0 * s->s);
    s->oy = 0.5 * (in->h - (SC_DESIGN_H + title_h) * s->s) + title_h * s->s;
    s->lw = fmax(1.0, 2.6 * s->s);
    s->thin = fmax(0.8, 1.5 * s->s);

    rnd_schem_pen_begin(s->pen);
    const double gx = 800, gy = 455, R = 125;
    sc_globe(s, gx, gy, R);
    sc_muscle(s, -1, gx, gy - R);
    sc_muscle(s, +1, gx, gy - R);
    sc_other_values(s, SC_DESIGN_H - 8);
    if (title_h > 0)
        rnd_schem_pen_text(s->pen, in->title, SX(s, 800), SY(s, -title_h + 12), 32.0 * s->s,
                           RND_SCHEM_CENTER | RND_SCHEM_TOP | RND_SCHEM_BOLD, SC_INK, NULL);
    const rnd_glapi *a = rnd_gl_api(s->gl);
    a->ClearColor(1.0f, 1.0f, 1.0f, 1.0f);
    a->Clear(GL_COLOR_BUFFER_BIT);
    rc = rnd_schem_pen_flush(s->pen, in->w, in->h);
    if (rc) {
        snprintf(s->errmsg, sizeof s->errmsg, "%s", rnd_schem_pen_errmsg(s->pen));
        return rc;
    }
    if ((rc = rnd_gl_read(s->gl, out)) != RND_OK) {
        snprintf(s->errmsg, sizeof s->errmsg, "rnd_gl_read: %s", rnd_gl_errmsg(s->gl));
        return rc;
    }
    s->gx = SX(s, gx);
    s->gy = SY(s, gy);
    s->gr = s->s * R;
    s->valid = 1;
    return RND_OK;
}

int rnd_schem_globe(const rnd_schem *s, double *cx, double *cy, double *r)
{
    if (!s || !s->valid)
        return RND_EINVAL;
    if (cx)
        *cx = s->gx;
    if (cy)
        *cy = s->gy;
    if (r)
        *r = s->gr;
    return RND_OK;
}

int rnd_schem_label_box(const rnd_schem *s, const char *symbol, int nth, double box[4])
{
    if (!s || !s->valid || !symbol || !box)
        return RND_EINVAL;
    for (int i = 0; i < s->nlab; i++)
        if (!strcmp(s->lab[i].sym, symbol) && nth-- == 0) {
            memcpy(box, s->lab[i].box, 4 * sizeof *box);
            return RND_OK;
        }
    return RND_EINVAL;
}
