/* membuf.h - a growing buffer in memory as rnd_png_write's sink, for the
 * tests and benchmarks that encode PNGs (header-only, like check.h).
 *
 * membuf m = {0}; rnd_png_write(c, meta, opts, mem_write, &m); then m.p
 * holds m.n bytes (free(m.p) at the end; set m.n = 0 to reuse the buffer).
 * A non-zero m.limit makes the sink refuse the call that would pass limit
 * bytes (a sink failing part-way). */
#ifndef TESTS_MEMBUF_H
#define TESTS_MEMBUF_H

#include <stdlib.h>
#include <string.h>

typedef struct membuf {
    unsigned char *p;
    size_t n, cap;
    size_t limit; /* refuse bytes past this many, 0 for none */
} membuf;

static int mem_write(void *user, const void *data, size_t len)
{
    membuf *m = user;
    if (m->limit && m->n + len > m->limit)
        return -1;
    if (m->n + len > m->cap) {
        size_t cap = m->cap ? m->cap * 2 : 1 << 16;
        while (cap < m->n + len)
            cap *= 2;
        unsigned char *q = realloc(m->p, cap);
        if (!q)
            return -1;
        m->p = q;
        m->cap = cap;
    }
    memcpy(m->p + m->n, data, len);
    m->n += len;
    return 0;
}

#endif
