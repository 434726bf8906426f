/* gl.c - gl.h's backend-independent part: the choice of backend, the
 * function table, the framebuffer-object targets and the readback.
 *
 * Every target is a framebuffer object of our own, never a backend's
 * default framebuffer: OSMesa gets a 1x1 dummy for it and EGL surfaceless
 * has none, so the same GL calls draw the same pixels in both, and a target
 * grows without recreating the context. */
#include "gl.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gl_backend.h"

/* The order SACCADE_GL unset tries them: OSMesa first, so a build with
 * both gives the bytes builds before the EGL backend gave. */
static const rnd_gl_impl *const backends[] = {
#ifdef RND_GL_OSMESA
    &rnd_gl_impl_osmesa,
#endif
#ifdef RND_GL_EGL
    &rnd_gl_impl_egl,
#endif
};
#define NBACKENDS (sizeof backends / sizeof backends[0])
#if !defined(RND_GL_OSMESA) && !defined(RND_GL_EGL)
#error "no GL backend: build with -DRND_GL_OSMESA and/or -DRND_GL_EGL (the Makefile's GL=)"
#endif

/* A kind of target: its framebuffer object and renderbuffers. */
typedef struct gl_target {
    int depth_bits, samples; /* the kind (rnd_gl_target) */
    GLuint fbo, color, depth;
    int w, h; /* allocated size, 0 before the first allocation */
} gl_target;

/* plain, plain+depth, and up to 4 more kinds a process may ask for */
#define MAX_TARGETS 6

struct rnd_gl {
    const rnd_gl_impl *be;
    void *bs; /* the backend's state */
    rnd_glapi api;
    gl_target tg[MAX_TARGETS]; /* tg[0]: the plain target, also the resolve target */
    int ntg;
    int cur;          /* index of the target of the last begin */
    int cur_w, cur_h; /* area of the last begin */
    int max_size;     /* GL_MAX_RENDERBUFFER_SIZE */
    int max_samples;  /* GL_MAX_SAMPLES */
    unsigned char *rgba; /* gl_read_one's RGBA rows, rgba_cap bytes */
    size_t rgba_cap;
    char errmsg[256];
    char desc[256];
};

/* The context last made current in this process, whatever its backend:
 * another one's make-current invalidates what a backend believes. */
static const rnd_gl *gl_current;
static const char *gl_last_backend;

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
    int rc = g->be->make_current(g->bs, gl_current != g, g->errmsg, sizeof g->errmsg);
    if (rc == RND_OK)
        gl_current = g;
    return rc;
}

/* (Re)allocate target t's renderbuffers at w x h and check completeness. */
static int gl_alloc(rnd_gl *g, gl_target *t, int w, int h)
{
    const rnd_glapi *gl = &g->api;
    if (w > g->max_size || h > g->max_size) {
        gl_fail(g, "target %dx%d exceeds GL_MAX_RENDERBUFFER_SIZE %d", w, h, g->max_size);
        return RND_ESIZE;
    }
    if (!t->fbo)
        gl->GenFramebuffers(1, &t->fbo);
    if (!t->color)
        gl->GenRenderbuffers(1, &t->color);
    gl->BindFramebuffer(GL_FRAMEBUFFER, t->fbo);
    gl->BindRenderbuffer(GL_RENDERBUFFER, t->color);
    if (t->samples)
        gl->RenderbufferStorageMultisample(GL_RENDERBUFFER, t->samples, GL_RGBA8, w, h);
    else
        gl->RenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, w, h);
    gl->FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, t->color);
    if (t->depth_bits) {
        GLenum fmt = t->depth_bits == 16 ? GL_DEPTH_COMPONENT16 : GL_DEPTH_COMPONENT24;
        if (!t->depth)
            gl->GenRenderbuffers(1, &t->depth);
        gl->BindRenderbuffer(GL_RENDERBUFFER, t->depth);
        if (t->samples)
            gl->RenderbufferStorageMultisample(GL_RENDERBUFFER, t->samples, fmt, w, h);
        else
            gl->RenderbufferStorage(GL_RENDERBUFFER, fmt, w, h);
        gl->FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, t->depth);
    }
    int rc = gl_check(g, t->samples ? "glRenderbufferStorageMultisample" : "glRenderbufferStorage");
    if (rc)
        return rc;
    GLenum st = gl->CheckFramebufferStatus(GL_FRAMEBUFFER);
    if (st != GL_FRAMEBUFFER_COMPLETE) {
        gl_fail(g, "glCheckFramebufferStatus: 0x%04x for %dx%d (depth %d, samples %d)", (unsigned)st, w, h,
                t->depth_bits, t->samples);
        return RND_EGL;
    }
    t->w = w;
    t->h = h;
    return RND_OK;
}

/* Grow t to cover w x h and every size seen, so alternating sizes settle. */
static int gl_cover(rnd_gl *g, gl_target *t, int w, int h)
{
    if (w <= t->w && h <= t->h)
        return RND_OK;
    int rc = gl_alloc(g, t, w > t->w ? w : t->w, h > t->h ? h : t->h);
    if (rc != RND_OK && (w < t->w || h < t->h)) {
        /* the cover of a wide and then a tall size (16384 x 64, 64 x 16384)
         * can be more than GL gives: w x h alone then */
        (void)gl_check(g, "retry");
        rc = gl_alloc(g, t, w, h);
    }
    return rc;
}

/* Load the table, check the version, allocate the plain target. */
static int gl_setup(rnd_gl *g, int w, int h)
{
#define RND_GL_LOAD_(type, fn)                                                     \
    /* via void (*)(void), the generic function pointer: no cast warning */  \
    g->api.fn = (type)g->be->proc(g->bs, "gl" #fn);                                \
    if (!g->api.fn) {                                                              \
        gl_fail(g, "%s: get-proc-address(gl" #fn ") returned NULL", g->be->name);   \
        return RND_EGL;                                                            \
    }
    RND_GL_FUNCS(RND_GL_LOAD_)
#undef RND_GL_LOAD_

    const char *ver = (const char *)g->api.GetString(GL_VERSION);
    const char *ren = (const char *)g->api.GetString(GL_RENDERER);
    int major = 0, minor = 0, rc;
    if (!ver || sscanf(ver, "%d.%d", &major, &minor) != 2 || major * 10 + minor < 33) {
        gl_fail(g, "%s: GL_VERSION \"%s\" is older than 3.3", g->be->name, ver ? ver : "(null)");
        return RND_EGL;
    }
    snprintf(g->desc, sizeof g->desc, "%s / %s", ver, ren ? ren : "?");

    g->api.GetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &g->max_size);
    g->api.GetIntegerv(GL_MAX_SAMPLES, &g->max_samples);
    if ((rc = gl_check(g, "glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, GL_MAX_SAMPLES)")) != RND_OK)
        return rc;
    g->ntg = 1; /* tg[0] is the plain target, zeroed by calloc */
    if ((rc = gl_alloc(g, &g->tg[0], w, h)) != RND_OK)
        return rc;
    g->cur = 0;
    g->cur_w = w;
    g->cur_h = h;
    return RND_OK;
}

/* One backend's try: a context with its plain target, or an error. */
static int gl_open(const rnd_gl_impl *be, int w, int h, rnd_gl **out)
{
    rnd_gl *g = calloc(1, sizeof *g);
    if (!g)
        return RND_ENOMEM;
    g->be = be;
    int rc = be->open(&g->bs, g->errmsg, sizeof g->errmsg);
    if (rc == RND_OK) {
        gl_current = g;
        rc = gl_setup(g, w, h);
    }
    *out = g; /* also on failure: the caller takes the message, then frees */
    return rc;
}

/* Which backends SACCADE_GL lets rnd_gl_new try: *first..*first+*n-1. */
static int gl_choose(size_t *first, size_t *n, char *errmsg, size_t errlen)
{
    const char *want = getenv("SACCADE_GL");
    *first = 0;
    *n = NBACKENDS;
    if (!want || !*want)
        return RND_OK;
    for (size_t i = 0; i < NBACKENDS; i++)
        if (!strcmp(want, backends[i]->name)) {
            *first = i;
            *n = 1;
            return RND_OK;
        }
    if (errmsg && errlen) {
        if (!strcmp(want, "osmesa") || !strcmp(want, "egl"))
            snprintf(errmsg, errlen, "SACCADE_GL=%s: this build has no %s backend (built with: %s; make GL=)", want,
                     want, rnd_gl_backends());
        else
            snprintf(errmsg, errlen,
                     "SACCADE_GL=%s: unknown GL backend; accepted values: osmesa, egl (this build: %s), or "
                     "unset for the first that works",
                     want, rnd_gl_backends());
    }
    return RND_EINVAL;
}

int rnd_gl_new(int w, int h, rnd_gl **out, char *errmsg, size_t errlen)
{
    char why[512] = "";
    size_t first, n, len = 0;
    if (errmsg && errlen)
        errmsg[0] = '\0';
    if (!out || w < 1 || h < 1)
        return RND_EINVAL;
    *out = NULL;
    int rc = gl_choose(&first, &n, errmsg, errlen);
    if (rc)
        return rc;

    /* LP_NUM_THREADS is left to the user and to llvmpipe (its default is
     * one rasteriser thread per online core).  It used to be forced to 1 on
     * the grounds that a study's workers hold every core, but the figures
     * are drawn by the parent after the workers are done, when the cores
     * are free: measured with bench_eye3d under load 3.5, fig 2.1 at
     * 1280x960 with 4 samples took 82 ms on one thread and 52 ms on two.
     * The pixels do not depend on the thread count (llvmpipe's tiles are
     * rasterised independently; tests/cli_eye3d.sh compares). */

    for (size_t i = first; i < first + n; i++) {
        rnd_gl *g = NULL;
        rc = gl_open(backends[i], w, h, &g);
        if (rc == RND_OK) {
            gl_last_backend = g->be->name;
            *out = g;
            return RND_OK;
        }
        if (!g)
            return rc; /* out of memory */
        /* keep every backend's reason: "osmesa: ...; egl: ..." */
        if (len < sizeof why)
            len += (size_t)snprintf(why + len, sizeof why - len, "%s%s: %s", len ? "; " : "", backends[i]->name,
                                    g->errmsg[0] ? g->errmsg : rnd_strerror(rc));
        rnd_gl_free(g);
        if (rc != RND_EGL)
            break; /* RND_ESIZE, RND_ENOMEM: another backend will not help */
    }
    if (errmsg && errlen)
        snprintf(errmsg, errlen, "%s", why);
    return rc;
}

int rnd_gl_env_check(char *errmsg, size_t errlen)
{
    size_t first, n;
    if (errmsg && errlen)
        errmsg[0] = '\0';
    return gl_choose(&first, &n, errmsg, errlen);
}

void rnd_gl_free(rnd_gl *g)
{
    if (!g)
        return;
    /* GL names belong to the context: delete them while it is current */
    if (g->bs && g->api.DeleteFramebuffers && gl_make_current(g) == RND_OK) {
        for (int i = 0; i < g->ntg; i++) {
            gl_target *t = &g->tg[i];
            if (t->fbo)
                g->api.DeleteFramebuffers(1, &t->fbo);
            if (t->color)
                g->api.DeleteRenderbuffers(1, &t->color);
            if (t->depth)
                g->api.DeleteRenderbuffers(1, &t->depth);
        }
    }
    g->be->close(g->bs);
    if (gl_current == g)
        gl_current = NULL;
    free(g->rgba);
    free(g);
}

int rnd_gl_begin_target(rnd_gl *g, int w, int h, const rnd_gl_target *t)
{
    rnd_gl_target want = t ? *t : (rnd_gl_target){0, 0};
    if (!g || w < 1 || h < 1)
        return RND_EINVAL;
    g->errmsg[0] = '\0';
    if (want.depth_bits != 0 && want.depth_bits != 16 && want.depth_bits != 24) {
        gl_fail(g, "depth_bits %d: accepted 0, 16, 24", want.depth_bits);
        return RND_EINVAL;
    }
    if (want.samples != 0 && want.samples != 2 && want.samples != 4 && want.samples != 8 && want.samples != 16) {
        gl_fail(g, "samples %d: accepted 0, 2, 4, 8, 16", want.samples);
        return RND_EINVAL;
    }
    if (want.samples > g->max_samples) {
        gl_fail(g, "samples %d exceeds GL_MAX_SAMPLES %d (%s)", want.samples, g->max_samples, g->desc);
        return RND_ESIZE;
    }
    int rc = gl_make_current(g);
    if (rc)
        return rc;
    int k = 0;
    while (k < g->ntg && (g->tg[k].depth_bits != want.depth_bits || g->tg[k].samples != want.samples))
        k++;
    if (k == g->ntg) {
        if (k == MAX_TARGETS) {
            gl_fail(g, "more than %d kinds of target in one context", MAX_TARGETS);
            return RND_ESIZE;
        }
        g->tg[k] = (gl_target){.depth_bits = want.depth_bits, .samples = want.samples};
        g->ntg++;
    }
    gl_target *tg = &g->tg[k];
    if ((rc = gl_cover(g, tg, w, h)) != RND_OK)
        return rc;
    g->api.BindFramebuffer(GL_FRAMEBUFFER, tg->fbo);
    g->api.Viewport(0, 0, w, h);
    g->cur = k;
    g->cur_w = w;
    g->cur_h = h;
    return gl_check(g, "glBindFramebuffer/glViewport");
}

int rnd_gl_begin(rnd_gl *g, int w, int h) { return rnd_gl_begin_target(g, w, h, NULL); }

/* The rectangle rc4 of the bound read framebuffer into c (checked by the
 * caller), through g's RGBA buffer in strips of at most 1 MiB: RGBA, the
 * target's own layout, with the alpha dropped here, since Mesa converts
 * to RGB through a generic path (measured: 1.33 ms against 0.15 ms plus
 * 0.47 ms for this loop, 1136 x 761). */
static int gl_read_one(rnd_gl *g, rnd_canvas *c, const int *rc4)
{
    const rnd_glapi *gl = &g->api;
    const int x = rc4[0], w = rc4[2] - rc4[0];
    int rows = (int)((1u << 20) / (4u * (unsigned)w));
    if (rows < 1)
        rows = 1;
    if (rows > rc4[3] - rc4[1])
        rows = rc4[3] - rc4[1];
    size_t need = (size_t)w * (size_t)rows * 4;
    if (need > g->rgba_cap) {
        unsigned char *p = realloc(g->rgba, need);
        if (!p) {
            gl_fail(g, "rnd_gl_read_rects: out of memory for %d rows of %d pixels", rows, w);
            return RND_ENOMEM;
        }
        g->rgba = p;
        g->rgba_cap = need;
    }
    for (int y = rc4[1]; y < rc4[3]; y += rows) {
        const int h = y + rows <= rc4[3] ? rows : rc4[3] - y;
        gl->ReadPixels(x, y, w, h, GL_RGBA, GL_UNSIGNED_BYTE, g->rgba);
        int rc = gl_check(g, "glReadPixels");
        if (rc)
            return rc;
        for (int r = 0; r < h; r++) {
            const unsigned char *restrict s = g->rgba + (size_t)r * (size_t)w * 4;
            unsigned char *restrict d = c->pixels + (size_t)(y + r) * (size_t)c->stride + (size_t)x * 3;
            for (int i = 0; i < w; i++) {
                d[3 * i] = s[4 * i];
                d[3 * i + 1] = s[4 * i + 1];
                d[3 * i + 2] = s[4 * i + 2];
            }
        }
    }
    return RND_OK;
}

int rnd_gl_read_rects(rnd_gl *g, rnd_canvas *c, const int (*rects)[4], int n)
{
    if (!g || !c || !c->pixels || c->w != g->cur_w || c->h != g->cur_h || c->stride < 3 * c->w || n < 0 ||
        (n > 0 && !rects))
        return RND_EINVAL;
    for (int k = 0; k < n; k++) {
        const int *q = rects[k];
        if (q[0] < 0 || q[1] < 0 || q[2] < q[0] || q[3] < q[1] || q[2] > c->w || q[3] > c->h)
            return RND_EINVAL;
    }
    long px = 0;
    for (int k = 0; k < n; k++)
        px += (long)(rects[k][2] - rects[k][0]) * (rects[k][3] - rects[k][1]);
    if (px == 0)
        return RND_OK; /* nothing to read: no context switch, no resolve target */
    const rnd_glapi *gl = &g->api;
    int rc = gl_make_current(g);
    if (rc)
        return rc;
    gl_target *src = &g->tg[g->cur];
    if (src->samples) {
        /* resolve: each pixel of the plain target the mean of the samples
         * (a blit from a multisampled buffer must keep the rectangle); only
         * the rectangles: llvmpipe's resolve is a draw, its time goes with
         * the pixels it covers */
        if ((rc = gl_cover(g, &g->tg[0], c->w, c->h)) != RND_OK)
            goto done;
        gl->BindFramebuffer(GL_READ_FRAMEBUFFER, src->fbo);
        gl->BindFramebuffer(GL_DRAW_FRAMEBUFFER, g->tg[0].fbo);
        for (int k = 0; k < n; k++) {
            const int *q = rects[k];
            if (q[2] > q[0] && q[3] > q[1])
                gl->BlitFramebuffer(q[0], q[1], q[2], q[3], q[0], q[1], q[2], q[3], GL_COLOR_BUFFER_BIT, GL_NEAREST);
        }
        if ((rc = gl_check(g, "glBlitFramebuffer (multisample resolve)")) != RND_OK)
            goto done;
        src = &g->tg[0];
    }
    gl->BindFramebuffer(GL_READ_FRAMEBUFFER, src->fbo);
    gl->PixelStorei(GL_PACK_ALIGNMENT, 1);
    gl->PixelStorei(GL_PACK_ROW_LENGTH, 0);
    for (int k = 0; k < n && rc == RND_OK; k++)
        if (rects[k][2] > rects[k][0] && rects[k][3] > rects[k][1])
            rc = gl_read_one(g, c, rects[k]);
done:
    /* the target of the last begin stays bound, also after a failure */
    gl->BindFramebuffer(GL_FRAMEBUFFER, g->tg[g->cur].fbo);
    return rc;
}

int rnd_gl_read_area(rnd_gl *g, rnd_canvas *c, int x, int y, int w, int h)
{
    if (w < 0 || h < 0)
        return RND_EINVAL;
    const int rect[1][4] = {{x, y, x + w, y + h}};
    return rnd_gl_read_rects(g, c, rect, 1);
}

int rnd_gl_read(rnd_gl *g, rnd_canvas *c)
{
    if (!c)
        return RND_EINVAL;
    return rnd_gl_read_area(g, c, 0, 0, c->w, c->h);
}

const rnd_glapi *rnd_gl_api(const rnd_gl *g) { return &g->api; }

const char *rnd_gl_errmsg(const rnd_gl *g) { return g ? g->errmsg : ""; }

const char *rnd_gl_describe(const rnd_gl *g) { return g ? g->desc : ""; }

int rnd_gl_max_samples(const rnd_gl *g) { return g ? g->max_samples : 0; }

const char *rnd_gl_backend_of(const rnd_gl *g) { return g ? g->be->name : ""; }

const char *rnd_gl_backend(void) { return gl_last_backend; }

const char *rnd_gl_backends(void)
{
#if defined(RND_GL_OSMESA) && defined(RND_GL_EGL)
    return "osmesa egl";
#elif defined(RND_GL_OSMESA)
    return "osmesa";
#else
    return "egl";
#endif
}
