/* schematic_pen.c - the 2-D pen of schematic.h: anti-aliased strokes,
 * discs, fills and math labels (subscripts), batched in canvas pixels and
 * drawn with one GL program; figure 2.2 (schematic.c) and figure 2.1's
 * labels (eye3d.c) draw with it. */
#include "schematic.h"

#include "bands.h"
#include "grow.h"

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
    sp_vtx *v = rnd_grow(p->v, &p->capv, p->nv + nv, sizeof *v, 4096);
    if (!v) {
        pen_fail(p, RND_ENOMEM, "pen: out of memory for %zu more vertices", nv);
        return p->rc;
    }
    p->v = v;
    unsigned *i = rnd_grow(p->idx, &p->capi, p->ni + ni, sizeof *i, 8192);
    if (!i) {
        pen_fail(p, RND_ENOMEM, "pen: out of memory for %zu more indices", ni);
        return p->rc;
    }
    p->idx = i;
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

int rnd_schem_pen_bands(const rnd_schem_pen *p, int band, int nb, double margin, double *xr)
{
    if (!p || band < 1 || nb < 0 || (nb > 0 && !xr))
        return RND_EINVAL;
    for (size_t i = 0; i + 2 < p->ni; i += 3) {
        const sp_vtx *a = &p->v[p->idx[i]], *b = &p->v[p->idx[i + 1]], *c = &p->v[p->idx[i + 2]];
        rnd_bands_fold(xr, nb, band, margin, fminf(a->x, fminf(b->x, c->x)), fminf(a->y, fminf(b->y, c->y)),
                       fmaxf(a->x, fmaxf(b->x, c->x)), fmaxf(a->y, fmaxf(b->y, c->y)));
    }
    return RND_OK;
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
