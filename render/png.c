/* png.c - libpng behind png.h.
 *
 * libpng reports errors by longjmp from its error callback; every function
 * here that calls it keeps what it must free in volatile locals or in a
 * struct reachable after the jump, and has a single cleanup path. */
#include "png.h"

#include "gl.h" /* rnd_gl_backend: the Renderer chunk's default */

#include <errno.h>
#include <fcntl.h>
/* <png.h> would find this directory's png.h first (-Irender): name
 * libpng's header by its directory */
#include <libpng16/png.h>
#include <setjmp.h>
#include <stdio.h>
#include <stdlib.h>
#include <stdint.h>
#include <string.h>
#include <unistd.h>
#include <zlib.h>

#ifndef SAC_VERSION
#define SAC_VERSION "unknown"
#endif

#define PNG_DEFAULT_LEVEL 3

/* What the error callback needs to classify a failure. */
typedef struct png_err {
    int code; /* RND_EPNG unless a sink or allocation said otherwise */
} png_err;

static void png_on_error(png_structp png, png_const_charp msg)
{
    (void)msg; /* the code says enough for our callers; libpng's text is for libpng */
    png_longjmp(png, 1);
}

static void png_on_warning(png_structp png, png_const_charp msg)
{
    (void)png;
    (void)msg; /* warnings (e.g. benign chunk quirks) are not failures */
}

/* ---- writing -------------------------------------------------------------- */

typedef struct png_sink {
    rnd_png_write_fn fn;
    void *user;
    png_err *err;
} png_sink;

static void png_sink_write(png_structp png, png_bytep data, size_t len)
{
    png_sink *s = png_get_io_ptr(png);
    if (s->fn(s->user, data, len) != 0) {
        s->err->code = RND_EIO;
        png_error(png, "write callback refused data");
    }
}

static void png_sink_flush(png_structp png) { (void)png; }

static int png_is_ascii(const char *s)
{
    for (; *s; s++)
        if ((unsigned char)*s >= 0x80)
            return 0;
    return 1;
}

static void png_text_entry(png_text *t, const char *key, const char *value)
{
    memset(t, 0, sizeof *t);
    /* tEXt is Latin-1: UTF-8 (theta, degree sign) goes into iTXt instead */
    t->compression = png_is_ascii(value) ? PNG_TEXT_COMPRESSION_NONE : PNG_ITXT_COMPRESSION_NONE;
    t->key = (png_charp)(uintptr_t)key;
    t->text = (png_charp)(uintptr_t)value;
    t->text_length = strlen(value);
    t->lang = NULL;
    t->lang_key = NULL;
}

/* The arguments rnd_png_write refuses with RND_EINVAL (all but a missing sink). */
static int png_args_ok(const rnd_canvas *c, const rnd_png_opts *opts)
{
    return c && c->pixels && c->w >= 1 && c->h >= 1 && c->stride >= 3 * c->w &&
           !(opts && opts->level > 9);
}

int rnd_png_write(const rnd_canvas *c, const rnd_png_meta *meta, const rnd_png_opts *opts,
                  rnd_png_write_fn fn, void *user)
{
    if (!png_args_ok(c, opts) || !fn)
        return RND_EINVAL;
    int level = opts && opts->level >= 0 ? opts->level : PNG_DEFAULT_LEVEL;
    int filters = opts && opts->filters ? opts->filters : PNG_FILTER_NONE;
    int strategy = opts && opts->strategy >= 0 ? opts->strategy : Z_DEFAULT_STRATEGY;

    /* libpng's structs; an error inside libpng lands at the setjmp */
    png_err err = {RND_EPNG};
    png_sink sink = {fn, user, &err};
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &err, png_on_error, png_on_warning);
    if (!png)
        return RND_ENOMEM;
    png_infop info = png_create_info_struct(png);
    if (!info) {
        png_destroy_write_struct(&png, NULL);
        return RND_ENOMEM;
    }
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        return err.code;
    }

    /* the format and the encoder settings */
    png_set_write_fn(png, &sink, png_sink_write, png_sink_flush);
    png_set_IHDR(png, info, (png_uint_32)c->w, (png_uint_32)c->h, 8, PNG_COLOR_TYPE_RGB,
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_set_compression_level(png, level);
    png_set_compression_strategy(png, strategy);
    png_set_filter(png, PNG_FILTER_TYPE_BASE, filters);
    /* one big deflate buffer: fewer IDAT chunks and sink calls */
    png_set_compression_buffer_size(png, 1u << 18);

    /* metadata before the pixels, where readers look first */
    png_text text[5];
    int ntext = 0;
    const char *software = meta && meta->software ? meta->software : "saccade " SAC_VERSION;
    const char *renderer = meta && meta->renderer ? meta->renderer : rnd_gl_backend();
    if (meta && meta->title)
        png_text_entry(&text[ntext++], "Title", meta->title);
    png_text_entry(&text[ntext++], "Software", software);
    if (meta && meta->study)
        png_text_entry(&text[ntext++], "Study", meta->study);
    if (meta && meta->description)
        png_text_entry(&text[ntext++], "Description", meta->description);
    if (renderer && *renderer)
        png_text_entry(&text[ntext++], "Renderer", renderer);
    png_set_text(png, info, text, ntext);

    /* header, rows top first (the canvas's order too), end */
    png_write_info(png, info);
    for (int y = 0; y < c->h; y++)
        png_write_row(png, c->pixels + (size_t)y * (size_t)c->stride);
    png_write_end(png, info);
    png_destroy_write_struct(&png, &info);
    return RND_OK;
}

typedef struct png_file_sink {
    int fd;
} png_file_sink;

static int png_file_write(void *user, const void *data, size_t len)
{
    png_file_sink *s = user;
    const unsigned char *p = data;
    while (len > 0) {
        ssize_t n = write(s->fd, p, len);
        if (n < 0 && errno == EINTR)
            continue;
        if (n <= 0)
            return -1;
        p += n;
        len -= (size_t)n;
    }
    return 0;
}

int rnd_png_write_file(const char *path, const rnd_canvas *c, const rnd_png_meta *meta,
                       const rnd_png_opts *opts)
{
    /* refuse bad arguments before path is created or truncated */
    if (!path || !*path || !png_args_ok(c, opts))
        return RND_EINVAL;
    png_file_sink sink = {open(path, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666)};
    if (sink.fd < 0)
        return RND_EIO;
    int rc = rnd_png_write(c, meta, opts, png_file_write, &sink);
    int saved_errno = errno; /* write()'s, when the sink refused */
    if (close(sink.fd) != 0 && rc == RND_OK) {
        saved_errno = errno;
        rc = RND_EIO;
    }
    if (rc)
        errno = saved_errno;
    return rc;
}

/* ---- reading -------------------------------------------------------------- */

typedef struct png_src {
    const unsigned char *data;
    size_t len, pos;
} png_src;

static void png_src_read(png_structp png, png_bytep out, size_t len)
{
    png_src *s = png_get_io_ptr(png);
    if (len > s->len - s->pos)
        png_error(png, "truncated PNG");
    memcpy(out, s->data + s->pos, len);
    s->pos += len;
}

int rnd_png_read(const void *data, size_t len, rnd_canvas *out, rnd_png_text_fn text, void *user)
{
    if (!data || !out)
        return RND_EINVAL;
    if (len < 8 || png_sig_cmp(data, 0, 8) != 0)
        return RND_EPNG;
    /* libpng's structs; an error inside libpng lands at the setjmp */
    png_err err = {RND_EPNG};
    png_src src = {data, len, 0};
    png_bytep *volatile rows = NULL;
    png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &err, png_on_error, png_on_warning);
    if (!png)
        return RND_ENOMEM;
    png_infop info = png_create_info_struct(png);
    if (!info) {
        png_destroy_read_struct(&png, NULL, NULL);
        return RND_ENOMEM;
    }
    if (setjmp(png_jmpbuf(png))) {
        free(rows);
        png_destroy_read_struct(&png, &info, NULL);
        return err.code;
    }
    png_set_read_fn(png, &src, png_src_read);
    png_read_info(png, info);

    png_uint_32 w = png_get_image_width(png, info), h = png_get_image_height(png, info);
    int ctype = png_get_color_type(png, info), depth = png_get_bit_depth(png, info);
    if (w > 1u << 15 || h > 1u << 15) {
        err.code = RND_EINVAL;
        png_error(png, "image too large");
    }
    /* everything to 8-bit RGB: a canvas has no alpha, so alpha is
     * composited over white (the renderer's background) */
    if (ctype == PNG_COLOR_TYPE_PALETTE)
        png_set_palette_to_rgb(png);
    if (ctype == PNG_COLOR_TYPE_GRAY || ctype == PNG_COLOR_TYPE_GRAY_ALPHA) {
        if (depth < 8)
            png_set_expand_gray_1_2_4_to_8(png);
        png_set_gray_to_rgb(png);
    }
    if (depth == 16)
        png_set_strip_16(png);
    if (png_get_valid(png, info, PNG_INFO_tRNS))
        png_set_tRNS_to_alpha(png);
    if (ctype & PNG_COLOR_MASK_ALPHA || png_get_valid(png, info, PNG_INFO_tRNS)) {
        png_color_16 white = {0, 255, 255, 255, 255};
        png_set_background(png, &white, PNG_BACKGROUND_GAMMA_SCREEN, 0, 1.0);
    }
    png_set_interlace_handling(png);
    png_read_update_info(png, info);
    if (png_get_rowbytes(png, info) != (size_t)w * 3) {
        png_error(png, "unexpected row size after conversion");
    }

    /* decode straight into the canvas rows */
    int rc = rnd_canvas_alloc(out, (int)w, (int)h);
    if (rc) {
        err.code = rc;
        png_error(png, "canvas allocation failed");
    }
    rows = malloc(sizeof *rows * h);
    if (!rows) {
        err.code = RND_ENOMEM;
        png_error(png, "out of memory");
    }
    for (png_uint_32 y = 0; y < h; y++)
        rows[y] = out->pixels + (size_t)y * (size_t)out->stride;
    png_read_image(png, rows);
    png_read_end(png, info);

    if (text) {
        png_textp t;
        int n = 0;
        png_get_text(png, info, &t, &n);
        for (int i = 0; i < n; i++)
            text(user, t[i].key, t[i].text ? t[i].text : "");
    }
    free(rows);
    png_destroy_read_struct(&png, &info, NULL);
    return RND_OK;
}

int rnd_png_read_file(const char *path, rnd_canvas *out, rnd_png_text_fn text, void *user)
{
    if (!path || !out)
        return RND_EINVAL;
    int rc = RND_EIO;
    unsigned char *buf = NULL;
    FILE *f = fopen(path, "rb");
    if (!f)
        return RND_EIO;
    if (fseek(f, 0, SEEK_END) != 0)
        goto done;
    long n = ftell(f);
    if (n < 0 || fseek(f, 0, SEEK_SET) != 0)
        goto done;
    buf = malloc((size_t)n + 1);
    if (!buf) {
        rc = RND_ENOMEM;
        goto done;
    }
    if (fread(buf, 1, (size_t)n, f) != (size_t)n)
        goto done;
    rc = rnd_png_read(buf, (size_t)n, out, text, user);
done:
    free(buf);
    fclose(f);
    return rc;
}
