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
#include <pthread.h>
#include <setjmp.h>
#include <stdatomic.h>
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
           !(opts && (opts->level > 9 || opts->threads < -1));
}

/* ---- the sliced stream: deflate on every core, pigz-style ------------------
 *
 * The filtered scanlines (filter byte 0 + 3w bytes a row) are cut into
 * slices of whole rows whose boundaries depend on the image size alone;
 * each slice is deflated raw on its own, with the previous slice's last
 * 32 KB of input as preset dictionary (so matches reach back across the cut
 * as in one stream) and ended by Z_SYNC_FLUSH (byte-aligned, no final block),
 * the last by Z_FINISH.  The slices concatenated, behind a zlib header and
 * before the adler32 of all raw bytes, are one zlib stream, the same bytes
 * whichever thread deflated which slice. */

#define PNG_SLICE_BYTES (1u << 18) /* raw bytes a slice aims at; png.h */
#define PNG_DICT_BYTES 32768u      /* deflate's window */
#define PNG_IDAT_BYTES (1u << 18)  /* IDAT chunk size, as the old path's buffer */
#define PNG_MAX_THREADS 8

typedef struct png_slice {
    unsigned char *z; /* its raw deflate bytes (malloc) */
    size_t n;         /* bytes in z */
    uLong adler;      /* adler32 of its raw bytes */
    size_t raw;       /* raw bytes */
} png_slice;

/* The work the threads share: slices taken in turn from next, the first
 * error kept in rc (then nobody takes more). */
typedef struct png_z {
    const rnd_canvas *c;
    int level, strategy;
    size_t rowbytes;  /* 1 + 3w */
    int rows;         /* rows a slice (the last may have fewer) */
    int nslices;
    png_slice *slice; /* nslices of them (calloc) */
    atomic_int next;
    atomic_int rc;
} png_z;

/* The next slice to deflate, or -1 when none is left or an error stopped
 * the work; rc != 0 is this worker's error, recorded first. */
static int png_z_take(png_z *z, int rc)
{
    if (rc) {
        int none = RND_OK;
        atomic_compare_exchange_strong(&z->rc, &none, rc);
    }
    if (atomic_load(&z->rc) != RND_OK)
        return -1;
    int k = atomic_fetch_add(&z->next, 1);
    return k < z->nslices ? k : -1;
}

/* Deflate slice k with zs (any earlier slice's stream: reset here) and buf,
 * room for the slice's rows and the dictionary's. */
static int png_z_slice(png_z *z, int k, z_stream *zs, unsigned char *buf)
{
    const rnd_canvas *c = z->c;
    int y0 = k * z->rows, y1 = y0 + z->rows < c->h ? y0 + z->rows : c->h;
    /* the rows before the slice that hold its dictionary, then its own */
    int d0 = y0 - (int)((PNG_DICT_BYTES + z->rowbytes - 1) / z->rowbytes);
    if (d0 < 0)
        d0 = 0;
    unsigned char *p = buf;
    for (int y = d0; y < y1; y++, p += z->rowbytes) {
        p[0] = 0; /* filter type NONE */
        memcpy(p + 1, c->pixels + (size_t)y * (size_t)c->stride, z->rowbytes - 1);
    }
    size_t before = (size_t)(y0 - d0) * z->rowbytes, dict = before < PNG_DICT_BYTES ? before : PNG_DICT_BYTES;
    png_slice *s = &z->slice[k];
    s->raw = (size_t)(y1 - y0) * z->rowbytes;
    s->adler = adler32(adler32(0, NULL, 0), buf + before, (uInt)s->raw);

    if (deflateReset(zs) != Z_OK)
        return RND_EPNG;
    if (dict && deflateSetDictionary(zs, buf + before - dict, (uInt)dict) != Z_OK)
        return RND_EPNG;
    /* deflateBound is for one Z_FINISH; a sync flush adds its empty stored
     * block, and the loop grows the buffer should even that not do */
    size_t cap = deflateBound(zs, (uLong)s->raw) + 16;
    s->z = malloc(cap);
    if (!s->z)
        return RND_ENOMEM;
    int flush = k == z->nslices - 1 ? Z_FINISH : Z_SYNC_FLUSH;
    zs->next_in = buf + before;
    zs->avail_in = (uInt)s->raw;
    for (;;) {
        zs->next_out = s->z + s->n;
        zs->avail_out = (uInt)(cap - s->n);
        int zr = deflate(zs, flush);
        s->n = cap - zs->avail_out;
        if (zr == Z_STREAM_ERROR)
            return RND_EPNG;
        if (flush == Z_FINISH ? zr == Z_STREAM_END : zs->avail_out > 0 && zs->avail_in == 0) {
            /* keep only what the slice took: the bound is about the raw
             * size, the whole image's worth until the chunks are written */
            unsigned char *q = s->n ? realloc(s->z, s->n) : NULL;
            if (q)
                s->z = q;
            return RND_OK;
        }
        unsigned char *q = realloc(s->z, 2 * cap);
        if (!q)
            return RND_ENOMEM;
        s->z = q;
        cap *= 2;
    }
}

/* A worker: one deflate stream and one row buffer, reused over the slices
 * it takes.  The calling thread is one of them. */
static void *png_z_worker(void *arg)
{
    png_z *z = arg;
    z_stream zs;
    memset(&zs, 0, sizeof zs);
    int rows_dict = (int)((PNG_DICT_BYTES + z->rowbytes - 1) / z->rowbytes);
    unsigned char *buf = malloc((size_t)(z->rows + rows_dict) * z->rowbytes);
    int rc = buf ? RND_OK : RND_ENOMEM, zinit = 0;
    if (!rc) {
        int zr = deflateInit2(&zs, z->level, Z_DEFLATED, -15, 8, z->strategy);
        zinit = zr == Z_OK;
        rc = zinit ? RND_OK : zr == Z_MEM_ERROR ? RND_ENOMEM : RND_EPNG;
    }
    for (int k; (k = png_z_take(z, rc)) >= 0;)
        rc = png_z_slice(z, k, &zs, buf);
    if (zinit)
        deflateEnd(&zs);
    free(buf);
    return NULL;
}

/* The zlib header deflate writes for level and strategy (RFC 1950): CM 8,
 * CINFO 7 (32 KB window), no dictionary, FLEVEL as deflate.c sets it, and
 * FCHECK making the pair a multiple of 31. */
static void png_z_header(int level, int strategy, unsigned char h[2])
{
    unsigned flevel = strategy >= Z_HUFFMAN_ONLY || level < 2 ? 0 : level < 6 ? 1 : level == 6 ? 2 : 3;
    unsigned v = 0x7800u | flevel << 6;
    v += 31 - v % 31;
    h[0] = (unsigned char)(v >> 8);
    h[1] = (unsigned char)v;
}

/* Deflate c's rows into z's slices on up to threads workers (0 = online
 * CPUs).  Every thread started here is joined before it returns: the runner
 * forks its workers later, and no thread may outlive the call.  A thread
 * that cannot be started leaves its share to the others (same bytes).
 * z->slice must be freed with png_z_free whatever the result. */
static int png_z_deflate(png_z *z, const rnd_canvas *c, int level, int strategy, int threads)
{
    z->c = c;
    z->level = level;
    z->strategy = strategy;
    z->rowbytes = 1 + 3 * (size_t)c->w;
    z->rows = PNG_SLICE_BYTES / z->rowbytes > 0 ? (int)(PNG_SLICE_BYTES / z->rowbytes) : 1;
    z->nslices = (c->h + z->rows - 1) / z->rows;
    atomic_init(&z->next, 0);
    atomic_init(&z->rc, RND_OK);
    z->slice = calloc((size_t)z->nslices, sizeof *z->slice);
    if (!z->slice)
        return RND_ENOMEM;

    long ncpu = sysconf(_SC_NPROCESSORS_ONLN);
    long want = threads > 0 ? threads : ncpu > 0 ? ncpu : 1;
    if (want > z->nslices)
        want = z->nslices;
    if (want > PNG_MAX_THREADS)
        want = PNG_MAX_THREADS;
    pthread_t tid[PNG_MAX_THREADS];
    int started = 0;
    while (started < want - 1 && pthread_create(&tid[started], NULL, png_z_worker, z) == 0)
        started++;
    png_z_worker(z);
    for (int i = 0; i < started; i++)
        pthread_join(tid[i], NULL);
    return atomic_load(&z->rc);
}

static void png_z_free(png_z *z)
{
    if (z->slice)
        for (int k = 0; k < z->nslices; k++)
            free(z->slice[k].z);
    free(z->slice);
    z->slice = NULL;
}

/* z's stream as IDAT chunks of PNG_IDAT_BYTES (the last shorter): the
 * header, the slices, the adler32 of all raw bytes, big-endian. */
static void png_z_write_idat(png_structp png, const png_z *z)
{
    unsigned char head[2], tail[4];
    png_z_header(z->level, z->strategy, head);
    uLong adler = z->slice[0].adler;
    size_t total = sizeof head + sizeof tail + z->slice[0].n;
    for (int k = 1; k < z->nslices; k++) {
        adler = adler32_combine(adler, z->slice[k].adler, (z_off_t)z->slice[k].raw);
        total += z->slice[k].n;
    }
    for (int i = 0; i < 4; i++)
        tail[i] = (unsigned char)(adler >> (24 - 8 * i));

    /* the pieces in stream order: -1 the header, 0.. the slices, nslices the tail */
    int piece = -1;
    size_t off = 0;
    while (total > 0) {
        size_t len = total < PNG_IDAT_BYTES ? total : PNG_IDAT_BYTES;
        png_write_chunk_start(png, (png_const_bytep) "IDAT", (png_uint_32)len);
        for (size_t left = len; left > 0;) {
            const unsigned char *p = piece < 0 ? head : piece < z->nslices ? z->slice[piece].z : tail;
            size_t n = piece < 0 ? sizeof head : piece < z->nslices ? z->slice[piece].n : sizeof tail;
            size_t take = n - off < left ? n - off : left;
            if (take > 0)
                png_write_chunk_data(png, p + off, take);
            off += take;
            left -= take;
            if (off == n) {
                piece++;
                off = 0;
            }
        }
        png_write_chunk_end(png);
        total -= len;
    }
}

/* ---- the PNG around the pixels ----------------------------------------------- */

/* The encoder settings rnd_png_write resolved from its opts. */
typedef struct png_set {
    int level, filters, strategy;
    int threads; /* as rnd_png_opts.threads; < 0 libpng's single stream */
} png_set;

static int png_sliced(const png_set *set) { return set->threads >= 0 && set->filters == PNG_FILTER_NONE; }

/* The PNG of c into fn: libpng writes the chunks; the pixels are
 * compressed by libpng itself (one stream, any filter), or, when
 * png_sliced(set), deflated in slices into z and written as IDAT chunks
 * here.  z (zeroed) is the caller's to png_z_free after. */
static int png_encode(const rnd_canvas *c, const rnd_png_meta *meta, const png_set *set, png_z *z,
                      rnd_png_write_fn fn, void *user)
{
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

    /* the format (libpng checks the size here, before any deflating) and
     * the encoder settings */
    png_set_write_fn(png, &sink, png_sink_write, png_sink_flush);
    png_set_IHDR(png, info, (png_uint_32)c->w, (png_uint_32)c->h, 8, PNG_COLOR_TYPE_RGB,
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_set_compression_level(png, set->level);
    png_set_compression_strategy(png, set->strategy);
    png_set_filter(png, PNG_FILTER_TYPE_BASE, set->filters);
    /* one big deflate buffer: fewer IDAT chunks and sink calls */
    png_set_compression_buffer_size(png, PNG_IDAT_BYTES);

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

    if (png_sliced(set)) {
        /* no libpng call runs on the workers: nothing longjmps off a thread */
        int rc = png_z_deflate(z, c, set->level, set->strategy, set->threads);
        if (rc) {
            err.code = rc;
            png_error(png, "deflate failed");
        }
        /* header and text chunks, the stream, IEND: png_write_end would
         * complain that libpng wrote no IDAT */
        png_write_info(png, info);
        png_z_write_idat(png, z);
        png_write_chunk(png, (png_const_bytep) "IEND", NULL, 0);
    } else {
        /* header, rows top first (the canvas's order too), end */
        png_write_info(png, info);
        for (int y = 0; y < c->h; y++)
            png_write_row(png, c->pixels + (size_t)y * (size_t)c->stride);
        png_write_end(png, info);
    }
    png_destroy_write_struct(&png, &info);
    return RND_OK;
}

int rnd_png_write(const rnd_canvas *c, const rnd_png_meta *meta, const rnd_png_opts *opts,
                  rnd_png_write_fn fn, void *user)
{
    if (!png_args_ok(c, opts) || !fn)
        return RND_EINVAL;
    png_set set = {
        opts && opts->level >= 0 ? opts->level : PNG_DEFAULT_LEVEL,
        opts && opts->filters ? opts->filters : PNG_FILTER_NONE,
        opts && opts->strategy >= 0 ? opts->strategy : Z_DEFAULT_STRATEGY,
        opts ? opts->threads : 0,
    };
    png_z z = {0};
    int rc = png_encode(c, meta, &set, &z, fn, user);
    png_z_free(&z);
    return rc;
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
