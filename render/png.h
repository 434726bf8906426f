/* png.h - PNG in and out of a canvas (libpng), behind one small interface.
 *
 * Writing: 8-bit RGB, no alpha, no interlace; zlib level 3 with no row
 * filter by default: on our figures (mostly flat white with thin lines)
 * several times faster than libpng's defaults (level 6, adaptive filters)
 * for about 40 % more bytes, and filters cost more time than the bytes
 * they save (bench_render compares the settings).  Text metadata goes
 * into tEXt chunks (iTXt, UTF-8, when a value is not plain ASCII, since
 * tEXt is Latin-1 only).  Output to a callback (memory, tests) or to a file.
 *
 * Reading (tests and tools): any PNG libpng reads, converted to 8-bit RGB
 * (palette expanded, alpha composited over white, 16-bit stripped). */
#ifndef RND_PNG_H
#define RND_PNG_H

#include <stddef.h>

#include "canvas.h"

/* Metadata; any field may be NULL (then no chunk, except software, which
 * defaults to "saccade <version>", and renderer, which defaults to the
 * process's GL backend, gl.h rnd_gl_backend(): "osmesa" or "egl", no chunk
 * while the process has made no GL context).  Strings are copied while
 * writing.  The chunks come in the order of the fields, Renderer last. */
typedef struct rnd_png_meta {
    const char *title;       /* keyword "Title" */
    const char *software;    /* keyword "Software" */
    const char *study;       /* keyword "Study" (the study name or file) */
    const char *description; /* keyword "Description" */
    const char *renderer;    /* keyword "Renderer": the GL backend that drew the
                              * pixels; "" for no chunk even with a context */
} rnd_png_meta;

/* Encoder knobs, for the benchmark; NULL means the defaults above. */
typedef struct rnd_png_opts {
    int level;    /* zlib level 0..9, -1 for the default (3) */
    int filters;  /* libpng PNG_FILTER_* mask, 0 for the default (none) */
    int strategy; /* zlib strategy (Z_DEFAULT_STRATEGY, Z_RLE, ...), -1 default */
} rnd_png_opts;

/* Sink for encoded bytes: return 0 when all len bytes were taken, non-zero
 * to abort the encoding (rnd_png_write then returns RND_EIO). */
typedef int (*rnd_png_write_fn)(void *user, const void *data, size_t len);

/* Encode canvas c as PNG into fn.  c is only read.  Errors: RND_EINVAL,
 * RND_ENOMEM, RND_EPNG (libpng failed), RND_EIO (fn refused bytes).  After
 * an error fn may have received part of a file. */
int rnd_png_write(const rnd_canvas *c, const rnd_png_meta *meta, const rnd_png_opts *opts,
                  rnd_png_write_fn fn, void *user);

/* Encode c into the file path, for tests and tools: a plain write
 * (open with O_WRONLY | O_CREAT | O_TRUNC, mode 0666 less umask; write;
 * close), with NO atomicity: a reader may see part of the file while it is
 * written, and after an error path may be left truncated or holding part
 * of a PNG.  Writing into place (temporary name, fsync, rename) is the
 * caller's business: give rnd_png_write a sink that does it.  Errors:
 * RND_EINVAL (as rnd_png_write, or an empty path) before path is touched;
 * RND_EPNG, RND_ENOMEM; RND_EIO with errno set for open/write/close. */
int rnd_png_write_file(const char *path, const rnd_canvas *c, const rnd_png_meta *meta,
                       const rnd_png_opts *opts);

/* Called once per text chunk (tEXt, zTXt or iTXt) met while reading. */
typedef void (*rnd_png_text_fn)(void *user, const char *key, const char *value);

/* Decode the PNG in data[0..len-1] into out (allocated with
 * rnd_canvas_alloc: out must be zeroed or a canvas from it; free with
 * rnd_canvas_release).  text may be NULL.  Errors: RND_EINVAL, RND_ENOMEM,
 * RND_EPNG (not a PNG or corrupt). */
int rnd_png_read(const void *data, size_t len, rnd_canvas *out, rnd_png_text_fn text, void *user);

/* The same from a file; RND_EIO when it cannot be read. */
int rnd_png_read_file(const char *path, rnd_canvas *out, rnd_png_text_fn text, void *user);

#endif
