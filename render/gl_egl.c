/* gl_egl.c - the "egl" backend of gl.h: the only file that names EGL.
 * Compiled when the Makefile finds egl and opengl (GLVND's libEGL and
 * libOpenGL; it defines RND_GL_EGL).
 *
 * No window system and no surface: a display of the Mesa surfaceless
 * platform (EGL_MESA_platform_surfaceless), or, where that is missing or
 * fails, of the first device of EGL_EXT_platform_device that gives a
 * context; then a desktop GL 3.3 core context (eglBindAPI(EGL_OPENGL_API)),
 * the profile and version gl_osmesa.c asks OSMesa for, made current with
 * EGL_NO_SURFACE (EGL_KHR_surfaceless_context).  gl.c draws into
 * framebuffer objects, so no default framebuffer is ever needed.
 * SACCADE_EGL_PLATFORM=surfaceless|device forces one platform (gl.h). */
#include "gl_backend.h"

#ifdef RND_GL_EGL

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "canvas.h"

typedef struct egl_state {
    EGLDisplay dpy;
    EGLContext ctx;
} egl_state;

/* A platform display is one per (platform, device) in the process and is
 * never terminated: eglTerminate would end it for every other context on it
 * and unload Mesa's driver, which then loses what it allocated (LeakSanitizer
 * counts 240 bytes) and is loaded again by the next context.  Initialised
 * displays stay in EGL's list, reachable, until the process exits, as
 * OSMesa's own state does.  egl_contexts counts our live contexts, for
 * eglReleaseThread after the last.  (One thread, as gl.h says.) */
static int egl_contexts;

/* Is word a whole entry of the space-separated list exts? */
static int has_ext(const char *exts, const char *word)
{
    size_t n = strlen(word);
    for (const char *p = exts; p && (p = strstr(p, word)) != NULL; p += n)
        if ((p == exts || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0'))
            return 1;
    return 0;
}

/* Initialise dpy and create a current GL 3.3 core context on it. */
static int egl_context(egl_state *s, EGLDisplay dpy, const char *what, char *errmsg, size_t errlen)
{
    EGLint major = 0, minor = 0;
    if (dpy == EGL_NO_DISPLAY) {
        snprintf(errmsg, errlen, "eglGetPlatformDisplayEXT(%s) failed: EGL error 0x%04x", what,
                 (unsigned)eglGetError());
        return RND_EGL;
    }
    if (!eglInitialize(dpy, &major, &minor)) {
        snprintf(errmsg, errlen, "eglInitialize(%s) failed: EGL error 0x%04x", what, (unsigned)eglGetError());
        return RND_EGL;
    }
    s->dpy = dpy;
    const char *exts = eglQueryString(dpy, EGL_EXTENSIONS);
    if (!has_ext(exts, "EGL_KHR_surfaceless_context")) {
        snprintf(errmsg, errlen, "%s: EGL %d.%d without EGL_KHR_surfaceless_context", what, (int)major, (int)minor);
        return RND_EGL;
    }
    if (!has_ext(exts, "EGL_KHR_create_context") && major * 10 + minor < 15) {
        snprintf(errmsg, errlen, "%s: EGL %d.%d cannot ask for a GL 3.3 core context (no EGL_KHR_create_context)",
                 what, (int)major, (int)minor);
        return RND_EGL;
    }
    if (!eglBindAPI(EGL_OPENGL_API)) {
        snprintf(errmsg, errlen, "eglBindAPI(EGL_OPENGL_API) on %s failed: EGL error 0x%04x", what,
                 (unsigned)eglGetError());
        return RND_EGL;
    }
    /* no config needed without a surface, where the display allows it */
    EGLConfig cfg = EGL_NO_CONFIG_KHR;
    if (!has_ext(exts, "EGL_KHR_no_config_context")) {
        const EGLint want[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_SURFACE_TYPE, 0, EGL_NONE};
        EGLint n = 0;
        if (!eglChooseConfig(dpy, want, &cfg, 1, &n) || n < 1) {
            snprintf(errmsg, errlen, "eglChooseConfig(EGL_OPENGL_BIT) on %s: no config (EGL error 0x%04x)", what,
                     (unsigned)eglGetError());
            return RND_EGL;
        }
    }
    const EGLint attribs[] = {EGL_CONTEXT_MAJOR_VERSION, 3,
                              EGL_CONTEXT_MINOR_VERSION, 3,
                              EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                              EGL_NONE};
    s->ctx = eglCreateContext(dpy, cfg, EGL_NO_CONTEXT, attribs);
    if (s->ctx == EGL_NO_CONTEXT) {
        snprintf(errmsg, errlen, "eglCreateContext(GL 3.3 core) on %s failed: EGL error 0x%04x", what,
                 (unsigned)eglGetError());
        return RND_EGL;
    }
    egl_contexts++;
    if (!eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, s->ctx)) {
        snprintf(errmsg, errlen, "eglMakeCurrent(EGL_NO_SURFACE) on %s failed: EGL error 0x%04x", what,
                 (unsigned)eglGetError());
        return RND_EGL;
    }
    return RND_OK;
}

/* Undo egl_context, whatever part of it was done. */
static void egl_drop(egl_state *s)
{
    if (s->dpy == EGL_NO_DISPLAY)
        return;
    if (s->ctx != EGL_NO_CONTEXT) {
        if (eglGetCurrentContext() == s->ctx)
            eglMakeCurrent(s->dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
        eglDestroyContext(s->dpy, s->ctx);
        if (--egl_contexts == 0)
            eglReleaseThread(); /* EGL's per-thread state */
    }
    s->dpy = EGL_NO_DISPLAY;
    s->ctx = EGL_NO_CONTEXT;
}

static void egl_close(void *state)
{
    egl_state *s = state;
    if (!s)
        return;
    egl_drop(s);
    free(s);
}

/* The fallback: every device EGL enumerates, the first that gives one. */
static int egl_try_devices(egl_state *s, PFNEGLGETPLATFORMDISPLAYEXTPROC get_display, const char *client,
                           char *errmsg, size_t errlen)
{
    PFNEGLQUERYDEVICESEXTPROC query_devices = (PFNEGLQUERYDEVICESEXTPROC)eglGetProcAddress("eglQueryDevicesEXT");
    EGLDeviceEXT dev[16];
    EGLint n = 0;
    if (!has_ext(client, "EGL_EXT_platform_device") || !query_devices) {
        snprintf(errmsg, errlen, "no EGL_EXT_platform_device / eglQueryDevicesEXT");
        return RND_EGL;
    }
    if (!query_devices(16, dev, &n) || n < 1) {
        snprintf(errmsg, errlen, "eglQueryDevicesEXT: no device (EGL error 0x%04x)", (unsigned)eglGetError());
        return RND_EGL;
    }
    PFNEGLQUERYDEVICESTRINGEXTPROC query_string =
        (PFNEGLQUERYDEVICESTRINGEXTPROC)eglGetProcAddress("eglQueryDeviceStringEXT");
    int rc = RND_EGL;
    /* software devices in the first pass, the others in the second */
    for (int pass = 0; pass < 2; pass++)
        for (EGLint i = 0; i < n; i++) {
            const char *dx = query_string ? query_string(dev[i], EGL_EXTENSIONS) : NULL;
            if (has_ext(dx, "EGL_MESA_device_software") != (pass == 0))
                continue;
            char what[80];
            snprintf(what, sizeof what, "EGL_PLATFORM_DEVICE_EXT device %d of %d%s", (int)i + 1, (int)n,
                     pass ? "" : " (software)");
            rc = egl_context(s, get_display(EGL_PLATFORM_DEVICE_EXT, dev[i], NULL), what, errmsg, errlen);
            if (rc == RND_OK)
                return RND_OK;
            egl_drop(s);
        }
    return rc; /* errmsg: the last device's reason */
}

static int egl_open(void **out, char *errmsg, size_t errlen)
{
    *out = NULL;
    const char *force = getenv("SACCADE_EGL_PLATFORM");
    if (force && *force && strcmp(force, "surfaceless") && strcmp(force, "device")) {
        snprintf(errmsg, errlen, "SACCADE_EGL_PLATFORM=%s: accepted values: surfaceless, device (or unset)", force);
        return RND_EGL;
    }
    /* llvmpipe on every machine, as OSMesa's: the figures' pixels must not
     * depend on the GPU (read by Mesa's EGL at eglInitialize); the user's
     * value wins */
    if (setenv("LIBGL_ALWAYS_SOFTWARE", "1", 0) != 0) {
        snprintf(errmsg, errlen, "setenv(LIBGL_ALWAYS_SOFTWARE) failed");
        return RND_ENOMEM;
    }
    egl_state *s = calloc(1, sizeof *s);
    if (!s)
        return RND_ENOMEM;
    s->dpy = EGL_NO_DISPLAY;
    s->ctx = EGL_NO_CONTEXT;

    /* client extensions: EGL_NO_DISPLAY's list (EGL_EXT_client_extensions) */
    const char *client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    PFNEGLGETPLATFORMDISPLAYEXTPROC get_display =
        (PFNEGLGETPLATFORMDISPLAYEXTPROC)eglGetProcAddress("eglGetPlatformDisplayEXT");
    if (!client || !has_ext(client, "EGL_EXT_platform_base") || !get_display) {
        snprintf(errmsg, errlen, "EGL without EGL_EXT_platform_base (client extensions: %s)",
                 client ? client : "none");
        goto fail;
    }
    char first[256] = "";
    if (!force || !*force || !strcmp(force, "surfaceless")) {
        if (!has_ext(client, "EGL_MESA_platform_surfaceless"))
            snprintf(first, sizeof first, "no EGL_MESA_platform_surfaceless");
        else if (egl_context(s, get_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, NULL),
                             "EGL_PLATFORM_SURFACELESS_MESA", first, sizeof first) == RND_OK)
            goto done;
        egl_drop(s);
        if (force && *force) {
            snprintf(errmsg, errlen, "%s", first);
            goto fail;
        }
    }
    if (egl_try_devices(s, get_display, client, errmsg, errlen) != RND_OK) {
        if (first[0]) {
            /* both platforms failed: say both */
            char dev[256];
            snprintf(dev, sizeof dev, "%s", errmsg);
            snprintf(errmsg, errlen, "%s; fallback: %s", first, dev);
        }
        goto fail;
    }
done:
    *out = s;
    return RND_OK;
fail:
    egl_close(s);
    return RND_EGL;
}

static int egl_make_current(void *state, int force, char *errmsg, size_t errlen)
{
    egl_state *s = state;
    if (!force && eglGetCurrentContext() == s->ctx)
        return RND_OK;
    if (!eglMakeCurrent(s->dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, s->ctx)) {
        snprintf(errmsg, errlen, "eglMakeCurrent failed: EGL error 0x%04x", (unsigned)eglGetError());
        return RND_EGL;
    }
    return RND_OK;
}

/* GLVND's eglGetProcAddress gives core GL functions too (EGL 1.5, and
 * EGL_KHR_get_all_proc_addresses before it): GLVND's dispatch stubs, which
 * call the current context's vendor library (Mesa). */
static rnd_gl_proc egl_proc(void *state, const char *name)
{
    (void)state;
    return (rnd_gl_proc)eglGetProcAddress(name);
}

const rnd_gl_impl rnd_gl_impl_egl = {"egl", egl_open, egl_make_current, egl_proc, egl_close};

#endif
