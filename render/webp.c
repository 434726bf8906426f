/* webp.c - animated WebP through libwebpmux's WebPAnimEncoder. */
#include "webp.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <webp/encode.h>
#include <webp/mux.h>

struct rnd_webp {
    WebPAnimEncoder *enc;
    WebPConfig cfg;
    int w, h;
    int frames;
    int done;
    long t_ms; /* the next frame's timestamp: the sum of the durations so far */
    char errmsg[256];
};

static void wp_fail(rnd_webp *a, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void wp_fail(rnd_webp *a, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(a->errmsg, sizeof a->errmsg, fmt, ap);
    va_end(ap);
}

void rnd_webp_defaults(rnd_webp_opts *o)
{
    if (!o)
        return;
    o->lossless = 1;
    o->quality = 25.0;
    o->method = 0;
    o->loop_count = 0;
}

int rnd_webp_new(int w, int h, const rnd_webp_opts *opts, rnd_webp **out, char *errmsg, size_t errlen)
{
    rnd_webp_opts o;
    char why[256] = "";
    int rc = RND_EINVAL;
    if (errmsg && errlen)
        errmsg[0] = '\0';
    if (!out)
        return RND_EINVAL;
    *out = NULL;
    if (opts) {
        o = *opts;
    } else {
        rnd_webp_defaults(&o);
    }
    if (w < 1 || h < 1 || w > WEBP_MAX_DIMENSION || h > WEBP_MAX_DIMENSION) {
        snprintf(why, sizeof why, "size %dx%d: WebP takes 1..%d a side", w, h, WEBP_MAX_DIMENSION);
        goto fail;
    }
    if (!(o.quality >= 0 && o.quality <= 100) || o.method < 0 || o.method > 6 || o.loop_count < 0 ||
        o.loop_count > 65535 || (o.lossless != 0 && o.lossless != 1)) {
        snprintf(why, sizeof why, "options: lossless %d (0/1), quality %g (0..100), method %d (0..6), loop_count %d "
                 "(0..65535)", o.lossless, o.quality, o.method, o.loop_count);
        goto fail;
    }
    rnd_webp *a = calloc(1, sizeof *a);
    if (!a) {
        rc = RND_ENOMEM;
        goto fail;
    }
    a->w = w;
    a->h = h;
    if (!WebPConfigInit(&a->cfg)) {
        free(a);
        snprintf(why, sizeof why, "WebPConfigInit: libwebp version mismatch");
        rc = RND_EPNG;
        goto fail;
    }
    a->cfg.lossless = o.lossless;
    a->cfg.quality = (float)o.quality;
    a->cfg.method = o.method;
    /* exact: keep RGB also where alpha would allow cheating (no alpha here,
     * but sub-frames of an animation may carry transparent pixels) */
    a->cfg.exact = 1;
    WebPAnimEncoderOptions eo;
    if (!WebPAnimEncoderOptionsInit(&eo)) {
        free(a);
        snprintf(why, sizeof why, "WebPAnimEncoderOptionsInit: libwebpmux version mismatch");
        rc = RND_EPNG;
        goto fail;
    }
    eo.anim_params.loop_count = o.loop_count;
    eo.anim_params.bgcolor = 0xFFFFFFFFu; /* opaque white, like the figures */
    eo.allow_mixed = 0;
    eo.minimize_size = 0;
    a->enc = WebPAnimEncoderNew(w, h, &eo);
    if (!a->enc) {
        free(a);
        rc = RND_ENOMEM;
        snprintf(why, sizeof why, "WebPAnimEncoderNew(%d, %d) failed", w, h);
        goto fail;
    }
    *out = a;
    return RND_OK;
fail:
    if (errmsg && errlen)
        snprintf(errmsg, errlen, "%s", why[0] ? why : "out of memory");
    return rc;
}

void rnd_webp_free(rnd_webp *a)
{
    if (!a)
        return;
    WebPAnimEncoderDelete(a->enc);
    free(a);
}

int rnd_webp_frames(const rnd_webp *a) { return a ? a->frames : 0; }

const char *rnd_webp_errmsg(const rnd_webp *a) { return a ? a->errmsg : ""; }

int rnd_webp_add(rnd_webp *a, const rnd_canvas *c, int duration_ms)
{
    if (!a)
        return RND_EINVAL;
    a->errmsg[0] = '\0';
    if (a->done) {
        wp_fail(a, "rnd_webp_add after rnd_webp_finish");
        return RND_EINVAL;
    }
    if (!c || !c->pixels || c->w != a->w || c->h != a->h || c->stride < 3 * c->w) {
        wp_fail(a, "frame %d: canvas %dx%d, the animation is %dx%d", a->frames, c ? c->w : 0, c ? c->h : 0, a->w,
                a->h);
        return RND_EINVAL;
    }
    if (duration_ms < 1 || duration_ms > 65535) {
        wp_fail(a, "frame %d: duration %d ms outside 1..65535", a->frames, duration_ms);
        return RND_EINVAL;
    }
    if (a->frames >= RND_WEBP_MAX_FRAMES) {
        wp_fail(a, "frame %d: more than %d frames", a->frames, RND_WEBP_MAX_FRAMES);
        return RND_EINVAL;
    }
    WebPPicture pic;
    if (!WebPPictureInit(&pic)) {
        wp_fail(a, "WebPPictureInit: version mismatch");
        return RND_EPNG;
    }
    pic.width = a->w;
    pic.height = a->h;
    pic.use_argb = 1; /* lossless works on ARGB; lossy converts itself */
    if (!WebPPictureImportRGB(&pic, c->pixels, c->stride)) {
        WebPPictureFree(&pic);
        wp_fail(a, "WebPPictureImportRGB(%dx%d): out of memory", a->w, a->h);
        return RND_ENOMEM;
    }
    int ok = WebPAnimEncoderAdd(a->enc, &pic, (int)a->t_ms, &a->cfg);
    WebPPictureFree(&pic);
    if (!ok) {
        wp_fail(a, "WebPAnimEncoderAdd(frame %d): %s", a->frames, WebPAnimEncoderGetError(a->enc));
        return RND_EPNG;
    }
    a->t_ms += duration_ms;
    a->frames++;
    return RND_OK;
}

int rnd_webp_finish(rnd_webp *a, rnd_webp_write_fn fn, void *user)
{
    if (!a || !fn)
        return RND_EINVAL;
    a->errmsg[0] = '\0';
    if (a->done) {
        wp_fail(a, "rnd_webp_finish called twice");
        return RND_EINVAL;
    }
    if (a->frames == 0) {
        wp_fail(a, "an animation of 0 frames: add 1..%d", RND_WEBP_MAX_FRAMES);
        return RND_EINVAL;
    }
    a->done = 1;
    /* the closing timestamp gives the last frame its duration */
    if (!WebPAnimEncoderAdd(a->enc, NULL, (int)a->t_ms, NULL)) {
        wp_fail(a, "WebPAnimEncoderAdd(end): %s", WebPAnimEncoderGetError(a->enc));
        return RND_EPNG;
    }
    WebPData d;
    WebPDataInit(&d);
    if (!WebPAnimEncoderAssemble(a->enc, &d)) {
        wp_fail(a, "WebPAnimEncoderAssemble: %s", WebPAnimEncoderGetError(a->enc));
        return RND_EPNG;
    }
    int rc = fn(user, d.bytes, d.size) ? RND_EIO : RND_OK;
    if (rc)
        wp_fail(a, "the sink refused %zu bytes", d.size);
    WebPDataClear(&d);
    return rc;
}
