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
 * The pixels, by default, are deflated on every core, pigz-style: the
 * filtered rows (filter byte 0 + 3w bytes each) are cut into slices of
 * max(1, floor(262144 / (1 + 3w))) whole rows (about 256 KB, the image
 * size alone decides), each deflated raw with the previous slice's last
 * 32 KB as preset dictionary and joined by sync flushes into ONE zlib
 * stream (header as zlib writes it for the level, adler32 of all rows),
 * written as IDAT chunks of 256 KB (the last shorter).  The bytes are the
 * same for any number of threads and CPUs; the size is within 2 % of
 * libpng's single stream (fig 2.1 1.7 % smaller, small figures up to
 * 0.5 % larger).  Every thread is joined before
 * rnd_png_write returns.  Which path an option takes is in rnd_png_opts.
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

/* Encoder knobs, for the benchmark; NULL (or all fields zero) means the
 * defaults above.  Filter NONE (0 or PNG_FILTER_NONE) with threads >= 0
 * takes the sliced path; any other filter mask, or threads -1, libpng's
 * own single stream (rows handed to png_write_row: the encoder before the
 * slices, kept for the filters and for comparison).  level and strategy
 * apply to both paths. */
typedef struct rnd_png_opts {
    int level;    /* zlib level 0..9, -1 for the default (3) */
    int filters;  /* libpng PNG_FILTER_* mask, 0 for the default (none) */
    int strategy; /* zlib strategy (Z_DEFAULT_STRATEGY, Z_RLE, ...), -1 default */
    int threads;  /* sliced path's threads: 0 = online CPUs, n > 0 = at most n
                   * (both at most 8 and the number of slices); -1 = libpng's
                   * single stream; < -1 refused */
} rnd_png_opts;

/* Sink for encoded bytes: return 0 when all len bytes were taken, non-zero
 * to abort the encoding (rnd_png_write then returns RND_EIO). */
typedef int (*rnd_png_write_fn)(void *user, const void *data, size_t len);

/* Encode canvas c as PNG into fn.  c is only read (by several threads at
 * once on the sliced path).  fn is called on the calling thread only: on
 * the sliced path after all pixels are deflated, on the single stream from
 * within libpng as its buffer fills.  Errors: RND_EINVAL, RND_ENOMEM, RND_EPNG
 * (libpng or zlib failed), RND_EIO (fn refused bytes).  After an error fn
 * may have received part of a file; nothing allocated is left behind. */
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
