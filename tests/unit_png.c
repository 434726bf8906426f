/* unit_png.c - the PNG writer's two paths, checked on their bytes.
 *
 * The sliced path (the default: rows deflated in slices on several threads,
 * render/png.h) against libpng's single stream (threads -1): round trips
 * through rnd_png_read at awkward sizes (1x1, a column, a row, odd widths,
 * raw bytes an exact multiple of the slice and one row more) on random, flat
 * and repeating images; the same bytes for 1, 2, 3 and more threads; the
 * IDAT data inflated by zlib itself equal to the filtered rows; every other
 * chunk equal to the single stream's; the zlib header as zlib writes it;
 * the size within 1 % of the single stream on the golden figures and on an
 * image whose rows repeat across slice boundaries (which only the preset
 * dictionary keeps small); refused arguments, a refusing sink, a zlib
 * error, and every allocation failing in turn (RND_ENOMEM, nothing leaked).
 * No GL context: the pixels are made here or read from tests/golden. */
#include <dirent.h>
#include <stdatomic.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

#include "check.h"
#include "membuf.h"
#include "render/png.h"

#define GOLDEN_DIR_DEFAULT "tests/golden"
#define SLICE_BYTES 262144 /* png.h: a slice is floor(262144 / (1 + 3w)) rows */

/* ---- counted allocations, failing on demand ------------------------------ */

/* malloc and friends interposed (glibc's __libc_* underneath) for the whole
 * process, libpng's and zlib's calls and the workers' included: live
 * counts what is allocated and not freed, fail_at > 0 makes the fail_at-th
 * allocation from now fail.  Not under ASan or TSan, which own malloc. */
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define COUNTED_ALLOC 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define COUNTED_ALLOC 0
#endif
#endif
#ifndef COUNTED_ALLOC
#define COUNTED_ALLOC 1
#endif

static atomic_long live, fail_at;

#if COUNTED_ALLOC
extern void *__libc_malloc(size_t n);
extern void *__libc_calloc(size_t n, size_t m);
extern void *__libc_realloc(void *p, size_t n);
extern void __libc_free(void *p);

static int alloc_fails(void)
{
    if (atomic_load(&fail_at) <= 0)
        return 0;
    return atomic_fetch_sub(&fail_at, 1) == 1;
}

void *malloc(size_t n);
void *calloc(size_t n, size_t m);
void *realloc(void *p, size_t n);
void free(void *p);

void *malloc(size_t n)
{
    void *p = alloc_fails() ? NULL : __libc_malloc(n);
    if (p)
        atomic_fetch_add(&live, 1);
    return p;
}

void *calloc(size_t n, size_t m)
{
    void *p = alloc_fails() ? NULL : __libc_calloc(n, m);
    if (p)
        atomic_fetch_add(&live, 1);
    return p;
}

void *realloc(void *p, size_t n)
{
    if (!p)
        return malloc(n);
    if (n == 0) {
        free(p);
        return NULL;
    }
    return alloc_fails() ? NULL : __libc_realloc(p, n);
}

void free(void *p)
{
    if (p)
        atomic_fetch_sub(&live, 1);
    __libc_free(p);
}
#endif

/* ---- helpers -------------------------------------------------------------- */

/* Encode c with threads (-1: the single stream) into m (emptied first). */
static int encode(const rnd_canvas *c, int threads, int level, int strategy, membuf *m)
{
    rnd_png_opts o = {level, 0, strategy, threads};
    m->n = 0;
    return rnd_png_write(c, NULL, &o, mem_write, m);
}

/* The chunks of a PNG split in two: the IDAT data concatenated, and every
 * other chunk whole (length, type, data, CRC) in order.  The sizes of the
 * IDAT chunks go to sizes (up to *nsizes of them; *nsizes becomes the
 * count).  0, or -1 for a malformed file. */
static int split_chunks(const membuf *png, membuf *idat, membuf *other, size_t *sizes, int *nsizes)
{
    int max = *nsizes, n = 0;
    idat->n = other->n = 0;
    if (png->n < 8 || memcmp(png->p, "\x89PNG\r\n\x1a\n", 8) != 0)
        return -1;
    for (size_t i = 8; i < png->n;) {
        if (png->n - i < 12)
            return -1;
        const unsigned char *q = png->p + i;
        size_t len = (size_t)q[0] << 24 | (size_t)q[1] << 16 | (size_t)q[2] << 8 | q[3];
        if (len > png->n - i - 12)
            return -1;
        if (!memcmp(q + 4, "IDAT", 4)) {
            if (n < max)
                sizes[n] = len;
            n++;
            if (mem_write(idat, q + 8, len))
                return -1;
        } else if (mem_write(other, q, len + 12)) {
            return -1;
        }
        i += len + 12;
    }
    *nsizes = n;
    return 0;
}

/* A w x h canvas with a stride of 3w + pad: kind 0 random, 1 flat grey, 2
 * rows that repeat every period rows (random otherwise), 3 a gradient. */
static rnd_canvas make_canvas(int w, int h, int pad, int kind, int period)
{
    rnd_canvas c = {w, h, 3 * w + pad, NULL};
    c.pixels = malloc((size_t)c.stride * (size_t)h);
    if (!c.pixels)
        return c;
    uint32_t x = 2463534242u;
    for (int y = 0; y < h; y++) {
        unsigned char *row = c.pixels + (size_t)y * (size_t)c.stride;
        if (kind == 2 && y >= period) {
            memcpy(row, row - (size_t)period * (size_t)c.stride, (size_t)c.stride);
            continue;
        }
        for (int i = 0; i < c.stride; i++) {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            row[i] = kind == 1 ? 0x80 : kind == 3 ? (unsigned char)(i / 3 + y) : (unsigned char)x;
        }
    }
    return c;
}

/* The filtered rows the IDAT stream holds: filter byte 0, then 3w bytes. */
static unsigned char *filtered_rows(const rnd_canvas *c, size_t *n)
{
    size_t rb = 1 + 3 * (size_t)c->w;
    unsigned char *r = malloc(rb * (size_t)c->h);
    if (r)
        for (int y = 0; y < c->h; y++) {
            r[rb * (size_t)y] = 0;
            memcpy(r + rb * (size_t)y + 1, c->pixels + (size_t)y * (size_t)c->stride, rb - 1);
        }
    *n = rb * (size_t)c->h;
    return r;
}

/* Inflate the zlib stream in z with zlib's own inflate: 1 when it is one
 * complete stream (adler32 checked by zlib) of exactly want[0..n-1]. */
static int inflates_to(const membuf *z, const unsigned char *want, size_t n)
{
    z_stream s;
    memset(&s, 0, sizeof s);
    unsigned char *out = malloc(n + 16);
    if (!out || inflateInit(&s) != Z_OK) {
        free(out);
        return 0;
    }
    s.next_in = z->p;
    s.avail_in = (uInt)z->n;
    s.next_out = out;
    s.avail_out = (uInt)(n + 16);
    int zr = inflate(&s, Z_FINISH);
    int ok = zr == Z_STREAM_END && s.avail_in == 0 && s.total_out == n && memcmp(out, want, n) == 0;
    inflateEnd(&s);
    free(out);
    return ok;
}

static int same_pixels(const rnd_canvas *a, const rnd_canvas *b)
{
    if (a->w != b->w || a->h != b->h)
        return 0;
    for (int y = 0; y < a->h; y++)
        if (memcmp(a->pixels + (size_t)y * (size_t)a->stride, b->pixels + (size_t)y * (size_t)b->stride,
                   3 * (size_t)a->w) != 0)
            return 0;
    return 1;
}

/* ---- checks --------------------------------------------------------------- */

/* Everything one image must satisfy; name says which image. */
static void check_image(const char *name, const rnd_canvas *c)
{
    membuf png = {0}, one = {0}, idat = {0}, other = {0}, sidat = {0}, sother = {0};
    rnd_canvas back = {0};
    size_t sizes[64];
    int nsizes = 64, ns2 = 64;
    int rc = encode(c, 0, -1, -1, &png);
    CHECK(rc == 0, "%s: encode: %s", name, rnd_strerror(rc));
    rc = rnd_png_read(png.p, png.n, &back, NULL, NULL);
    CHECK(rc == 0 && same_pixels(c, &back), "%s: read back with the same pixels (%s)", name, rnd_strerror(rc));

    /* the stream: zlib's inflate gives exactly the filtered rows */
    CHECK(split_chunks(&png, &idat, &other, sizes, &nsizes) == 0, "%s: chunks parse", name);
    size_t nraw;
    unsigned char *raw = filtered_rows(c, &nraw);
    CHECK(raw && inflates_to(&idat, raw, nraw), "%s: IDAT inflates (zlib) to the %zu filtered bytes", name, nraw);
    int full = 1;
    for (int i = 0; i + 1 < nsizes && i < 64; i++)
        full &= sizes[i] == SLICE_BYTES;
    CHECK(full && nsizes >= 1 && sizes[nsizes < 64 ? nsizes - 1 : 63] <= SLICE_BYTES,
          "%s: %d IDAT chunks of 256 KB, the last shorter", name, nsizes);

    /* the same bytes on any number of threads */
    static const int threads[] = {1, 2, 3, 8, 100};
    for (size_t k = 0; k < sizeof threads / sizeof threads[0]; k++) {
        rc = encode(c, threads[k], -1, -1, &one);
        CHECK(rc == 0 && one.n == png.n && memcmp(one.p, png.p, png.n) == 0,
              "%s: %d threads give the same %zu bytes (%zu)", name, threads[k], png.n, one.n);
    }

    /* against the single stream: the same chunks but IDAT, in the same
     * order, and the same rows inside */
    rc = encode(c, -1, -1, -1, &one);
    CHECK(rc == 0 && split_chunks(&one, &sidat, &sother, sizes, &ns2) == 0, "%s: single stream", name);
    CHECK(other.n == sother.n && memcmp(other.p, sother.p, other.n) == 0,
          "%s: every chunk but IDAT as the single stream's (%zu, %zu bytes)", name, other.n, sother.n);
    CHECK(raw && inflates_to(&sidat, raw, nraw), "%s: the single stream holds the same rows", name);

    free(raw);
    free(png.p);
    free(one.p);
    free(idat.p);
    free(other.p);
    free(sidat.p);
    free(sother.p);
    rnd_canvas_release(&back);
}

static void check_sizes(void)
{
    static const struct {
        int w, h, pad, kind;
    } img[] = {
        {1, 1, 0, 0},      {1, 2000, 0, 0},  {2000, 1, 0, 0}, {7, 5, 1, 0},
        {333, 777, 2, 0},  {333, 777, 0, 1}, {641, 480, 3, 3},
        /* 1 + 3 * 1365 = 4096: 64 rows a slice, 128 rows exactly 2 slices,
         * 129 one row more */
        {1365, 128, 0, 0}, {1365, 129, 0, 0}, {1365, 192, 5, 1},
        {1280, 960, 0, 0}, /* fig 2.1's size, random: 15 slices */
    };
    for (size_t k = 0; k < sizeof img / sizeof img[0]; k++) {
        rnd_canvas c = make_canvas(img[k].w, img[k].h, img[k].pad, img[k].kind, 0);
        char name[64];
        snprintf(name, sizeof name, "%dx%d pad %d kind %d", img[k].w, img[k].h, img[k].pad, img[k].kind);
        CHECK(c.pixels != NULL, "%s: allocated", name);
        if (c.pixels)
            check_image(name, &c);
        free(c.pixels);
    }
}

/* The zlib header: what zlib's deflate writes for the same level and
 * strategy (with a 32 KB window, as the sliced stream's). */
static void check_header(void)
{
    rnd_canvas c = make_canvas(64, 64, 0, 3, 0);
    membuf png = {0}, idat = {0}, other = {0};
    size_t sizes[4];
    static const int strat[] = {Z_DEFAULT_STRATEGY, Z_FILTERED, Z_HUFFMAN_ONLY, Z_RLE, Z_FIXED};
    for (size_t s = 0; s < sizeof strat / sizeof strat[0]; s++)
        for (int level = 0; level <= 9; level++) {
            int n = 4;
            int rc = encode(&c, 2, level, strat[s], &png);
            CHECK(rc == 0 && split_chunks(&png, &idat, &other, sizes, &n) == 0 && idat.n > 2,
                  "level %d strategy %d encodes", level, strat[s]);
            unsigned char in[1] = {0}, ref[64];
            z_stream z;
            memset(&z, 0, sizeof z);
            CHECK(deflateInit2(&z, level, Z_DEFLATED, 15, 8, strat[s]) == Z_OK, "zlib deflateInit2");
            z.next_in = in;
            z.avail_in = 1;
            z.next_out = ref;
            z.avail_out = sizeof ref;
            CHECK(deflate(&z, Z_FINISH) == Z_STREAM_END, "zlib deflates a byte");
            deflateEnd(&z);
            CHECK(idat.n > 2 && idat.p[0] == ref[0] && idat.p[1] == ref[1],
                  "level %d strategy %d: header %02x %02x, zlib's %02x %02x", level, strat[s],
                  idat.n > 2 ? idat.p[0] : 0, idat.n > 2 ? idat.p[1] : 0, ref[0], ref[1]);
        }
    free(c.pixels);
    free(png.p);
    free(idat.p);
    free(other.p);
}

/* Size against the single stream, on the golden figures decoded and
 * re-encoded, and on rows repeating with a period shorter than the
 * dictionary but across every slice boundary: without the preset
 * dictionary each slice would send the period again (about 15 KB of noise
 * a slice, the image 15 times its single-stream size). */
static void check_ratio(void)
{
    const char *dir = getenv("GOLDEN_DIR") ? getenv("GOLDEN_DIR") : GOLDEN_DIR_DEFAULT;
    DIR *d = opendir(dir);
    CHECK(d != NULL, "golden directory %s", dir);
    int n = 0;
    membuf a = {0}, b = {0};
    for (struct dirent *e; d && (e = readdir(d));) {
        size_t len = strlen(e->d_name);
        if (len < 5 || strcmp(e->d_name + len - 4, ".png") != 0)
            continue;
        char path[1024];
        snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
        rnd_canvas c = {0};
        int rc = rnd_png_read_file(path, &c, NULL, NULL);
        CHECK(rc == 0, "%s reads: %s", path, rnd_strerror(rc));
        if (rc)
            continue;
        n++;
        check_image(e->d_name, &c);
        CHECK(encode(&c, 0, -1, -1, &a) == 0 && encode(&c, -1, -1, -1, &b) == 0, "%s: both paths", e->d_name);
        printf("unit_png: %-16s %4dx%-4d sliced %7zu bytes, single stream %7zu (%+.2f %%)\n", e->d_name, c.w, c.h,
               a.n, b.n, 100.0 * ((double)a.n / (double)b.n - 1));
        CHECK((double)a.n <= 1.01 * (double)b.n, "%s: sliced %zu bytes within 1 %% of the single stream's %zu",
              e->d_name, a.n, b.n);
        rnd_canvas_release(&c);
    }
    if (d)
        closedir(d);
    CHECK(n >= 3, "%d golden figures compared", n);

    /* 1 + 3 * 1000 = 3001 bytes a row, 87 rows a slice; the rows repeat
     * every 5 (15 KB) */
    rnd_canvas c = make_canvas(1000, 1000, 0, 2, 5);
    CHECK(c.pixels && encode(&c, 0, -1, -1, &a) == 0 && encode(&c, -1, -1, -1, &b) == 0, "repeating rows encode");
    printf("unit_png: repeating rows     1000x1000 sliced %7zu bytes, single stream %7zu (%+.2f %%)\n", a.n, b.n,
           100.0 * ((double)a.n / (double)b.n - 1));
    CHECK((double)a.n <= 1.01 * (double)b.n, "repeating rows: sliced %zu bytes within 1 %% of the single stream's %zu",
          a.n, b.n);
    free(c.pixels);
    free(a.p);
    free(b.p);
}

static int refuse(void *user, const void *data, size_t len)
{
    (void)user;
    (void)data;
    (void)len;
    return -1;
}

static void check_errors(void)
{
    rnd_canvas c = make_canvas(700, 400, 0, 0, 0); /* 4 slices */
    membuf m = {0};
    rnd_png_opts bad_threads = {-1, 0, -1, -2}, bad_level = {10, 0, -1, 0};
    CHECK(rnd_png_write(&c, NULL, &bad_threads, mem_write, &m) == RND_EINVAL, "threads -2 refused");
    CHECK(rnd_png_write(&c, NULL, &bad_level, mem_write, &m) == RND_EINVAL, "level 10 refused");
    for (int t = -1; t <= 2; t++) {
        rnd_png_opts o = {-1, 0, -1, t};
        CHECK(rnd_png_write(&c, NULL, &o, refuse, NULL) == RND_EIO, "threads %d: refusing sink, RND_EIO", t);
        m.n = 0;
        m.limit = 100000; /* refused inside the IDAT chunks */
        CHECK(rnd_png_write(&c, NULL, &o, mem_write, &m) == RND_EIO, "threads %d: sink refusing at 100 KB", t);
        m.limit = 0;
        /* zlib refuses strategy 99 (on every worker) */
        rnd_png_opts z = {-1, 0, 99, t};
        CHECK(rnd_png_write(&c, NULL, &z, mem_write, &m) == RND_EPNG, "threads %d: zlib error, RND_EPNG", t);
    }

    /* is malloc ours?  Not under a sanitizer (compiled out) nor under
     * valgrind, which replaces malloc in the executable too */
    int counted = 0;
#if COUNTED_ALLOC
    {
        long b = atomic_load(&live);
        void *volatile probe = malloc(16);
        counted = atomic_load(&live) > b;
        free(probe);
    }
#endif
    if (!counted)
        printf("unit_png: allocation-failure checks skipped: malloc is not this test's (a sanitizer or valgrind)\n");
#if COUNTED_ALLOC
    /* every allocation in turn fails: RND_ENOMEM (or, when libpng's own
     * allocation fails inside it, RND_EPNG), and nothing stays allocated */
    for (int t = -1; t <= 3 && counted; t++) {
        rnd_png_opts o = {-1, 0, -1, t};
        int k = 1, leaks = 0, other = 0, nomem = 0, wrong = 0, rc;
        m.n = 0; /* the sink's buffer grown before: it allocates nothing below */
        CHECK(rnd_png_write(&c, NULL, &o, mem_write, &m) == 0, "threads %d: encodes", t);
        /* the file, for the failures that need not fail: a slice buffer
         * that cannot shrink to what it holds is kept as it is */
        size_t ref_n = m.n;
        unsigned char *ref = malloc(ref_n);
        if (ref)
            memcpy(ref, m.p, ref_n);
        for (;; k++) {
            m.n = 0;
            long before = atomic_load(&live);
            atomic_store(&fail_at, k);
            rc = rnd_png_write(&c, NULL, &o, mem_write, &m);
            int missed = atomic_load(&fail_at) > 0; /* fewer than k allocations */
            atomic_store(&fail_at, 0);
            leaks += atomic_load(&live) != before;
            if (missed)
                break;
            nomem += rc == RND_ENOMEM;
            other += rc != RND_OK && rc != RND_ENOMEM && rc != RND_EPNG && rc != RND_EIO;
            wrong += rc == RND_OK && (!ref || m.n != ref_n || memcmp(m.p, ref, ref_n) != 0);
        }
        free(ref);
        CHECK(wrong == 0, "threads %d: %d failed allocations let a different file through", t, wrong);
        CHECK(rc == 0, "threads %d: succeeds once allocations do (%s)", t, rnd_strerror(rc));
        CHECK(k > 5 && nomem > 0, "threads %d: %d allocations failed in turn, %d gave RND_ENOMEM", t, k - 1, nomem);
        CHECK(leaks == 0, "threads %d: %d of %d failed allocations leaked", t, leaks, k - 1);
        CHECK(other == 0, "threads %d: %d failed allocations gave another code", t, other);
    }
#endif
    free(c.pixels);
    free(m.p);
}

int main(void)
{
    check_sizes();
    check_header();
    check_ratio();
    check_errors();
    return check_done("unit_png");
}
