/* gl_osmesa.c - the "osmesa" backend of gl.h: the only file that names
 * OSMesa.  Compiled when the Makefile finds osmesa (it defines
 * RND_GL_OSMESA); Mesa 25.1 removed the library.
 *
 * OSMesa wants a client buffer for its default framebuffer; we give it a
 * 1x1 dummy and gl.c draws into framebuffer objects instead, as with EGL. */
#include "gl_backend.h"

#ifdef RND_GL_OSMESA

#include <GL/osmesa.h>
#include <stdio.h>
#include <stdlib.h>

#include "canvas.h"

typedef struct osm_state {
    OSMesaContext osm;
    unsigned char dummy[4 * 4]; /* OSMesa's default framebuffer, 1x1 RGBA */
} osm_state;

static int osm_make_current(void *state, int force, char *errmsg, size_t errlen)
{
    osm_state *s = state;
    if (!force && OSMesaGetCurrentContext() == s->osm)
        return RND_OK;
    if (!OSMesaMakeCurrent(s->osm, s->dummy, GL_UNSIGNED_BYTE, 1, 1)) {
        snprintf(errmsg, errlen, "OSMesaMakeCurrent failed");
        return RND_EGL;
    }
    return RND_OK;
}

static void osm_close(void *state)
{
    osm_state *s = state;
    if (!s)
        return;
    if (s->osm) {
        OSMesaMakeCurrent(NULL, NULL, GL_UNSIGNED_BYTE, 0, 0);
        OSMesaDestroyContext(s->osm);
    }
    free(s);
}

static int osm_open(void **out, char *errmsg, size_t errlen)
{
    osm_state *s = calloc(1, sizeof *s);
    *out = NULL;
    if (!s)
        return RND_ENOMEM;
    /* the depth of the default framebuffer: none, gl.c's targets have
     * their own */
    const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA,
                           OSMESA_DEPTH_BITS, 0,
                           OSMESA_STENCIL_BITS, 0,
                           OSMESA_ACCUM_BITS, 0,
                           OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION, 3,
                           OSMESA_CONTEXT_MINOR_VERSION, 3,
                           0};
    s->osm = OSMesaCreateContextAttribs(attribs, NULL);
    if (!s->osm) {
        snprintf(errmsg, errlen, "OSMesaCreateContextAttribs(core 3.3) failed");
        goto fail;
    }
    if (osm_make_current(s, 1, errmsg, errlen) != RND_OK)
        goto fail;
    *out = s;
    return RND_OK;
fail:
    osm_close(s);
    return RND_EGL;
}

static rnd_gl_proc osm_proc(void *state, const char *name)
{
    (void)state;
    return (rnd_gl_proc)OSMesaGetProcAddress(name);
}

const rnd_gl_impl rnd_gl_impl_osmesa = {"osmesa", osm_open, osm_make_current, osm_proc, osm_close};

#if defined(__SANITIZE_ADDRESS__)
/* Under SANITIZE=1: OSMesa keeps a few hundred bytes of per-process state
 * (its framebuffer list and context bookkeeping) that it never frees, even
 * after OSMesaDestroyContext; not ours to fix.  Every program linked with
 * the renderer gets this suppression, so it lives beside the only file that
 * calls OSMesa.  (The EGL backend needs none: gl_egl.c.) */
const char *__lsan_default_suppressions(void);
const char *__lsan_default_suppressions(void) { return "leak:libOSMesa.so\n"; }
#endif

#endif
