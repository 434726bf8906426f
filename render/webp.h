/* webp.h - animated WebP from a sequence of canvases (libwebpmux's
 * WebPAnimEncoder), behind one small interface like png.h.
 *
 * Lossless by default, and why: the animation's frames are the eye3d
 * renders (figure 2.1) at moments of a saccade, and a reader (and the
 * tests) may set a frame beside the PNG of the same moment; lossless makes
 * the two equal to the byte, and it keeps the thin axes, labels and colour
 * bar crisp, where lossy VP8 smears edges and tints thin lines (4:2:0
 * chroma).  Measured (tests/bench_eye3d.c, 25 frames of figure 2.1 at
 * 800 x 600, rendering included): lossless 1.19 MB in 2.13 s, lossy q90
 * 224 KB in 2.56 s (lossy is not faster here); at 1280 x 960 2.80 MB and
 * 354 KB.  Lossy (opts.lossless = 0) is there for long animations where
 * size matters more.
 *
 * Frames: every frame has the size given to rnd_webp_new; a frame is shown
 * for its duration (milliseconds, 1..65535).  libwebp stores only the part
 * of a frame that changed, and a frame equal to the previous one is merged
 * into it (one frame of the summed duration): the decoded animation then
 * has fewer frames than were added, with the same total time.
 *
 * Life: rnd_webp_new -> rnd_webp_add (1..RND_WEBP_MAX_FRAMES times) ->
 * rnd_webp_finish (the bytes to a callback) -> rnd_webp_free. */
#ifndef RND_WEBP_H
#define RND_WEBP_H

#include <stddef.h>

#include "canvas.h"

#define RND_WEBP_MAX_FRAMES 2000

typedef struct rnd_webp_opts {
    int lossless;    /* 1 (default): exact pixels; 0: lossy VP8 at quality */
    double quality;  /* lossless: effort 0..100 (default 25, the fast end; not tuned);
                      * lossy: quality 0..100 (default 90) */
    int method;      /* 0 (fastest) .. 6; default 0 */
    int loop_count;  /* 0 (default): loop for ever */
} rnd_webp_opts;

/* Fill in the defaults above. */
void rnd_webp_defaults(rnd_webp_opts *o);

typedef struct rnd_webp rnd_webp;

/* An encoder for w x h frames (1..16383 each, WebP's limit); opts NULL:
 * the defaults.  Owner: the caller; rnd_webp_free.  Errors: RND_EINVAL
 * (size, an option out of range: errmsg says which), RND_ENOMEM; *out
 * stays NULL and errmsg (when not NULL) says why. */
int rnd_webp_new(int w, int h, const rnd_webp_opts *opts, rnd_webp **out, char *errmsg, size_t errlen);

/* Accepts NULL. */
void rnd_webp_free(rnd_webp *a);

/* Append frame c (only read; copied into the encoder's own state), shown
 * for duration_ms.  Errors: RND_EINVAL (c not w x h, duration outside
 * 1..65535, more than RND_WEBP_MAX_FRAMES frames, after finish),
 * RND_ENOMEM, RND_EPNG (libwebp failed: rnd_webp_errmsg has its words). */
int rnd_webp_add(rnd_webp *a, const rnd_canvas *c, int duration_ms);

/* Frames added so far. */
int rnd_webp_frames(const rnd_webp *a);

/* Sink for the file's bytes: return 0 when all len bytes were taken. */
typedef int (*rnd_webp_write_fn)(void *user, const void *data, size_t len);

/* Assemble the animation and give its bytes to fn (one call).  Errors:
 * RND_EINVAL (no frame added: an animation of 0 frames is refused; called
 * twice), RND_ENOMEM, RND_EPNG (libwebp), RND_EIO (fn refused). */
int rnd_webp_finish(rnd_webp *a, rnd_webp_write_fn fn, void *user);

/* The last failure in words ("" when none). */
const char *rnd_webp_errmsg(const rnd_webp *a);

#endif
