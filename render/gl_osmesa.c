/* gl_osmesa.c - the OSMesa backend of gl.h: the only file that names OSMesa.
 *
 * OSMesa wants a client buffer for its default framebuffer; we give it a
 * 1x1 dummy and draw into our own framebuffer object instead, because that
 * is what an EGL surfaceless backend will do too, and because it lets the
 * target grow without recreating the context. */
#include "gl.h"

#include <GL/osmesa.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

struct rnd_gl {
    OSMesaContext osm;
    unsigned char dummy[4 * 4]; /* OSMesa's default framebuffer, 1x1 RGBA */
    rnd_glapi api;
    GLuint fbo, rbo;
    int cap_w, cap_h; /* size of the colour renderbuffer */
    int max_size;     /* GL_MAX_RENDERBUFFER_SIZE */
    int cur_w, cur_h; /* area of the last rnd_gl_begin */
    char errmsg[256];
    char desc[256];
};

static void gl_fail(rnd_gl *g, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void gl_fail(rnd_gl *g, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(g->errmsg, sizeof g->errmsg, fmt, ap);
    va_end(ap);
}

/* Drain the GL error queue; the first error, named after the step, fails. */
static int gl_check(rnd_gl *g, const char *step)
{
    GLenum e, first = GL_NO_ERROR;
    int guard = 16; /* a lost context may report errors for ever */
    while ((e = g->api.GetError()) != GL_NO_ERROR && guard-- > 0)
        if (first == GL_NO_ERROR)
            first = e;
    if (first == GL_NO_ERROR)
        return RND_OK;
    gl_fail(g, "%s: GL error 0x%04x", step, (unsigned)first);
    return RND_EGL;
}

static int gl_make_current(rnd_gl *g)
{
    if (OSMesaGetCurrentContext() == g->osm)
        return RND_OK;
    if (!OSMesaMakeCurrent(g->osm, g->dummy, GL_UNSIGNED_BYTE, 1, 1)) {
        gl_fail(g, "OSMesaMakeCurrent failed");
        return RND_EGL;
    }
    return RND_OK;
}

/* (Re)allocate the colour renderbuffer at w x h and check completeness. */
static int gl_target(rnd_gl *g, int w, int h)
{
    const rnd_glapi *gl = &g->api;
    if (w > g->max_size || h > g->max_size) {
        gl_fail(g, "target %dx%d exceeds GL_MAX_RENDERBUFFER_SIZE %d", w, h, g->max_size);
        return RND_ESIZE;
    }
    if (!g->fbo)
        gl->GenFramebuffers(1, &g->fbo);
    if (!g->rbo)
        gl->GenRenderbuffers(1, &g->rbo);
    gl->BindFramebuffer(GL_FRAMEBUFFER, g->fbo);
    gl->BindRenderbuffer(GL_RENDERBUFFER, g->rbo);
    gl->RenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, w, h);
    gl->FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, g->rbo);
    int rc = gl_check(g, "glRenderbufferStorage");
    if (rc)
        return rc;
    GLenum st = gl->CheckFramebufferStatus(GL_FRAMEBUFFER);
    if (st != GL_FRAMEBUFFER_COMPLETE) {
        gl_fail(g, "glCheckFramebufferStatus: 0x%04x for %dx%d", (unsigned)st, w, h);
        return RND_EGL;
    }
    g->cap_w = w;
    g->cap_h = h;
    return RND_OK;
}

int rnd_gl_new(int w, int h, rnd_gl **out, char *errmsg, size_t errlen)
{
    int rc = RND_EGL;
    rnd_gl *g = NULL;
    if (errmsg && errlen)
        errmsg[0] = '\0';
    if (!out || w < 1 || h < 1)
        return RND_EINVAL;
    *out = NULL;
    g = calloc(1, sizeof *g);
    if (!g)
        return RND_ENOMEM;

    /* llvmpipe reads LP_NUM_THREADS when its screen is created, i.e. with
     * the first context: set it before.  The study forks one worker per
     * core, so one rasteriser thread each; the user's value wins. */
    if (setenv("LP_NUM_THREADS", "1", 0) != 0) {
        gl_fail(g, "setenv(LP_NUM_THREADS) failed");
        rc = RND_ENOMEM;
        goto fail;
    }

    const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA,
                           OSMESA_DEPTH_BITS, 0,
                           OSMESA_STENCIL_BITS, 0,
                           OSMESA_ACCUM_BITS, 0,
                           OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION, 3,
                           OSMESA_CONTEXT_MINOR_VERSION, 3,
                           0};
    g->osm = OSMesaCreateContextAttribs(attribs, NULL);
    if (!g->osm) {
        gl_fail(g, "OSMesaCreateContextAttribs(core 3.3) failed");
        goto fail;
    }
    if (!OSMesaMakeCurrent(g->osm, g->dummy, GL_UNSIGNED_BYTE, 1, 1)) {
        gl_fail(g, "OSMesaMakeCurrent failed");
        goto fail;
    }

#define RND_GL_LOAD_(type, name)                                                   \
    /* via void (*)(void), the generic function pointer: no cast warning */  \
    g->api.name = (type)(void (*)(void))OSMesaGetProcAddress("gl" #name);         \
    if (!g->api.name) {                                                            \
        gl_fail(g, "OSMesaGetProcAddress(gl" #name ") returned NULL");            \
        goto fail;                                                                 \
    }
    RND_GL_FUNCS(RND_GL_LOAD_)
#undef RND_GL_LOAD_

    const char *ver = (const char *)g->api.GetString(GL_VERSION);
    const char *ren = (const char *)g->api.GetString(GL_RENDERER);
    int major = 0, minor = 0;
    if (!ver || sscanf(ver, "%d.%d", &major, &minor) != 2 || major * 10 + minor < 33) {
        gl_fail(g, "GL_VERSION \"%s\" is older than 3.3", ver ? ver : "(null)");
        goto fail;
    }
    snprintf(g->desc, sizeof g->desc, "%s / %s", ver, ren ? ren : "?");

    g->api.GetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &g->max_size);
    if ((rc = gl_check(g, "glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE)")) != RND_OK)
        goto fail;
    if ((rc = gl_target(g, w, h)) != RND_OK)
        goto fail;
    g->cur_w = w;
    g->cur_h = h;
    *out = g;
    return RND_OK;

fail:
    if (errmsg && errlen)
        snprintf(errmsg, errlen, "%s", g->errmsg);
    rnd_gl_free(g);
    return rc == RND_OK ? RND_EGL : rc;
}

void rnd_gl_free(rnd_gl *g)
{
    if (!g)
        return;
    if (g->osm) {
        /* GL names belong to the context: delete them while it is current */
        if (gl_make_current(g) == RND_OK && g->api.DeleteFramebuffers) {
            if (g->fbo)
                g->api.DeleteFramebuffers(1, &g->fbo);
            if (g->rbo)
                g->api.DeleteRenderbuffers(1, &g->rbo);
        }
        OSMesaMakeCurrent(NULL, NULL, GL_UNSIGNED_BYTE, 0, 0);
        OSMesaDestroyContext(g->osm);
    }
    free(g);
}

int rnd_gl_begin(rnd_gl *g, int w, int h)
{
    if (!g || w < 1 || h < 1)
        return RND_EINVAL;
    g->errmsg[0] = '\0';
    int rc = gl_make_current(g);
    if (rc)
        return rc;
    if (w > g->cap_w || h > g->cap_h) {
        /* grow to cover every size seen, so alternating sizes settle */
        rc = gl_target(g, w > g->cap_w ? w : g->cap_w, h > g->cap_h ? h : g->cap_h);
        if (rc)
            return rc;
    }
    g->api.BindFramebuffer(GL_FRAMEBUFFER, g->fbo);
    g->api.Viewport(0, 0, w, h);
    g->cur_w = w;
    g->cur_h = h;
    return gl_check(g, "glBindFramebuffer/glViewport");
}

int rnd_gl_read(rnd_gl *g, rnd_canvas *c)
{
    if (!g || !c || !c->pixels || c->w != g->cur_w || c->h != g->cur_h || c->stride < 3 * c->w)
        return RND_EINVAL;
    const rnd_glapi *gl = &g->api;
    int rc = gl_make_current(g);
    if (rc)
        return rc;
    gl->BindFramebuffer(GL_READ_FRAMEBUFFER, g->fbo);
    /* tightly packed RGB rows straight into the caller's buffer: no
     * intermediate copy, no alpha to strip afterwards */
    gl->PixelStorei(GL_PACK_ALIGNMENT, 1);
    if (c->stride % 3 == 0) {
        gl->PixelStorei(GL_PACK_ROW_LENGTH, c->stride / 3);
        gl->ReadPixels(0, 0, c->w, c->h, GL_RGB, GL_UNSIGNED_BYTE, c->pixels);
        gl->PixelStorei(GL_PACK_ROW_LENGTH, 0);
    } else {
        for (int y = 0; y < c->h; y++)
            gl->ReadPixels(0, y, c->w, 1, GL_RGB, GL_UNSIGNED_BYTE, c->pixels + (size_t)y * (size_t)c->stride);
    }
    return gl_check(g, "glReadPixels");
}

const rnd_glapi *rnd_gl_api(const rnd_gl *g) { return &g->api; }

const char *rnd_gl_errmsg(const rnd_gl *g) { return g ? g->errmsg : ""; }

const char *rnd_gl_describe(const rnd_gl *g) { return g ? g->desc : ""; }

#if defined(__SANITIZE_ADDRESS__)
/* Under SANITIZE=1: OSMesa keeps a few hundred bytes of per-process state
 * (its framebuffer list and context bookkeeping) that it never frees, even
 * after OSMesaDestroyContext; not ours to fix.  Every program linked with
 * the renderer gets this suppression, so it lives beside the only file that
 * calls OSMesa. */
const char *__lsan_default_suppressions(void);
const char *__lsan_default_suppressions(void) { return "leak:libOSMesa.so\n"; }
#endif
