/* plot_gl.c - the rendering context: the GL context, the fonts, the shader
 * program and its buffers; uploading a figure's triangles and drawing them.
 *
 * Anti-aliasing is analytic, at one sample a pixel: each vertex carries the
 * signed distances the fragment shader needs (across and along a line, to
 * the edges of a band, from a marker's centre; plot_tess.c writes them),
 * and coverage is the exact one-dimensional box-filter overlap.  On
 * llvmpipe multisampling's resolve alone costs more than the whole fill of
 * a one-pixel fringe. */
#include "plot.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#ifdef __GLIBC__
#include <malloc.h>
#endif

#include "plot_impl.h"

/* ---- GL program ------------------------------------------------------------------ */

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

void pl_ctx_fail(rnd_ctx *c, const char *fmt, ...)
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
    pl_ctx_fail(c, "%s: GL error 0x%04x", step, (unsigned)e);
    return RND_EGL;
}

static int ctx_shader(rnd_ctx *c, GLenum type, const char *src, GLuint *out)
{
    const rnd_glapi *gl = c->api;
    GLuint sh = gl->CreateShader(type);
    if (!sh) {
        pl_ctx_fail(c, "glCreateShader failed");
        return RND_EGL;
    }
    gl->ShaderSource(sh, 1, &src, NULL);
    gl->CompileShader(sh);
    GLint ok = 0;
    gl->GetShaderiv(sh, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        char log[256] = "";
        gl->GetShaderInfoLog(sh, (GLsizei)sizeof log, NULL, log);
        pl_ctx_fail(c, "glCompileShader(%s): %s", type == GL_VERTEX_SHADER ? "vertex" : "fragment", log);
        gl->DeleteShader(sh);
        return RND_EGL;
    }
    *out = sh;
    return RND_OK;
}

static int ctx_gl_setup(rnd_ctx *c)
{
    const rnd_glapi *gl = c->api;
    /* the program; its shaders are freed with it */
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
        pl_ctx_fail(c, "glCreateProgram failed");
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
        pl_ctx_fail(c, "glLinkProgram: %s", log);
        return RND_EGL;
    }
    /* its uniforms, then the vertex format of plot_impl.h's pl_vtx */
    c->u_size = gl->GetUniformLocation(c->prog, "u_size");
    c->u_atlas = gl->GetUniformLocation(c->prog, "u_atlas");
    if (c->u_size < 0 || c->u_atlas < 0) {
        pl_ctx_fail(c, "glGetUniformLocation: u_size/u_atlas missing");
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
 * page (dear in a VM).  Keeping up to 16 MB at the top of the heap, and serving blocks up to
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
        pl_ctx_fail(c, "rnd_font_new: %s (DejaVu Sans under /usr/share/fonts/truetype/dejavu/)",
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

rnd_gl *rnd_ctx_gl(rnd_ctx *c) { return c ? c->gl : NULL; }


/* ---- drawing ------------------------------------------------------------------ */

int pl_gl_draw(rnd_ctx *c, int w, int h)
{
    const rnd_glapi *gl = c->api;
    /* glyphs rasterised since the last frame go up first: the quads use them */
    unsigned tex = 0;
    int rc = rnd_font_sync(c->font, gl, &tex);
    if (rc) {
        pl_ctx_fail(c, "rnd_font_sync: glyph atlas upload failed");
        return rc;
    }
    /* the white background, the whole frame */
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
     * glBufferData every frame makes llvmpipe allocate, and fault in,
     * fresh pages each time.  In-place writes do not stall here: the last
     * frame was read back, so the GPU is idle. */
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
    /* one draw call per scissor change, blended in painter's order */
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
