/* canvas.c - canvas memory and the error strings of the renderer. */
#include "canvas.h"

#include <limits.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

const char *rnd_strerror(int code)
{
    switch (code) {
    case RND_OK: return "ok";
    case RND_ENOMEM: return "out of memory";
    case RND_EINVAL: return "invalid argument";
    case RND_EGL: return "GL context or GL call failed";
    case RND_EFONT: return "font could not be loaded or rendered";
    case RND_EPNG: return "PNG encoding or decoding failed";
    case RND_EIO: return "file input/output failed";
    case RND_ESIZE: return "figure too large for the GL implementation";
    default: return "unknown renderer error";
    }
}

int rnd_canvas_alloc(rnd_canvas *c, int w, int h)
{
    if (!c || w < 1 || h < 1 || w > INT_MAX / 3)
        return RND_EINVAL;
    size_t need = (size_t)w * 3 * (size_t)h;
    if (need / (size_t)h != (size_t)w * 3)
        return RND_EINVAL;
    /* the old buffer held h * stride bytes: keep it when the new picture fits */
    size_t have = c->pixels ? (size_t)c->h * (size_t)c->stride : 0;
    if (need > have) {
        unsigned char *p = realloc(c->pixels, need);
        if (!p)
            return RND_ENOMEM;
        c->pixels = p;
    }
    c->w = w;
    c->h = h;
    c->stride = w * 3;
    return RND_OK;
}

void rnd_canvas_release(rnd_canvas *c)
{
    if (!c)
        return;
    free(c->pixels);
    memset(c, 0, sizeof *c);
}
