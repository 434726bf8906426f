/* canvas.h - the renderer's base header: the canvas every drawing lands in,
 * and the error codes every rnd_ function returns.
 *
 * A canvas is plain memory: 8-bit RGB, 3 bytes a pixel in the order R, G, B,
 * rows TOP ROW FIRST (pixels + y * stride is row y, y = 0 the top of the
 * picture), stride >= 3 * w bytes between rows.  No alpha.
 *
 * Return codes, for every rnd_ function that returns int: 0 ok, < 0 an
 * error (one of RND_E*), never > 0.  rnd_strerror() names a code. */
#ifndef RND_CANVAS_H
#define RND_CANVAS_H

#include <stddef.h>

enum {
    RND_OK = 0,
    RND_ENOMEM = -1,  /* out of memory */
    RND_EINVAL = -2,  /* bad argument (size, NULL, range) */
    RND_EGL = -3,     /* the GL context or a GL call failed */
    RND_EFONT = -4,   /* FreeType could not open or render the font */
    RND_EPNG = -5,    /* libpng failed to encode or decode */
    RND_EIO = -6,     /* open, write, close or rename failed (errno kept) */
    RND_ESIZE = -7    /* figure larger than the GL implementation allows */
};

/* A static string naming code (never NULL, also for unknown codes). */
const char *rnd_strerror(int code);

typedef struct rnd_canvas {
    int w, h;              /* pixels */
    int stride;            /* bytes from one row to the next, >= 3 * w */
    unsigned char *pixels; /* h * stride bytes, top row first, RGB */
} rnd_canvas;

/* Allocate pixels for a w x h canvas (stride 3 * w), contents undefined.
 * Reuses the buffer already in c when it is big enough, so a canvas kept
 * across figures allocates once.  c must be zeroed (or from an earlier
 * rnd_canvas_alloc) before the first call.  RND_ENOMEM leaves c as it was;
 * RND_EINVAL for w or h < 1 or too large.  Release with rnd_canvas_release. */
int rnd_canvas_alloc(rnd_canvas *c, int w, int h);

/* Free the pixels of a canvas filled by rnd_canvas_alloc and zero it.
 * Accepts NULL and an already released (zeroed) canvas.  Never call it on a
 * canvas whose pixels the caller owns. */
void rnd_canvas_release(rnd_canvas *c);

/* Pixel (x, y) of c, no bounds check. */
static inline unsigned char *rnd_canvas_at(const rnd_canvas *c, int x, int y)
{
    return c->pixels + (size_t)y * (size_t)c->stride + (size_t)x * 3;
}

#endif
