/* gl_backend.h - what a GL backend gives gl.c (private to render/gl*.c).
 *
 * A backend owns the context and nothing else: gl.c loads the function
 * table through proc, makes the framebuffer objects the figures draw into,
 * reads them back and picks the backend (SACCADE_GL, see gl.h).  Adding a
 * backend is one more row: a file defining an rnd_gl_impl, compiled when
 * its packages are present (the Makefile defines RND_GL_NAME for each one it
 * builds), and its line in gl.c's table. */
#ifndef RND_GL_BACKEND_H
#define RND_GL_BACKEND_H

#include <stddef.h>

/* any GL entry point, cast to its own type by the loader */
typedef void (*rnd_gl_proc)(void);

typedef struct rnd_gl_impl {
    const char *name; /* what SACCADE_GL calls it */
    /* Create a GL >= 3.3 core context (any default framebuffer: nobody
     * draws into it), make it current, store the backend's state in *out.
     * Errors: RND_ENOMEM, RND_EGL with the failed call in errmsg. */
    int (*open)(void **out, char *errmsg, size_t errlen);
    /* Make the context current; force: even when the backend believes it
     * is, because another backend's context has been made current since. */
    int (*make_current)(void *state, int force, char *errmsg, size_t errlen);
    /* The GL function called name ("glClear"), NULL when missing; only
     * while the context is current. */
    rnd_gl_proc (*proc)(void *state, const char *name);
    /* Release and destroy the context.  Accepts NULL. */
    void (*close)(void *state);
} rnd_gl_impl;

#ifdef RND_GL_OSMESA
extern const rnd_gl_impl rnd_gl_impl_osmesa;
#endif
#ifdef RND_GL_EGL
extern const rnd_gl_impl rnd_gl_impl_egl;
#endif

#endif
