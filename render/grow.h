/* grow.h - the one way render/ grows an array (render/ stands apart from
 * src/util): room for need elements of elem bytes in p, whose capacity
 * *cap (in elements) starts at first and doubles.  Returns the array (p
 * itself when it is already big enough), or NULL on overflow or out of
 * memory, with p and *cap as they were: the caller records the error. */
#ifndef RND_GROW_H
#define RND_GROW_H

#include <stdint.h>
#include <stdlib.h>

static inline void *rnd_grow(void *p, size_t *cap, size_t need, size_t elem, size_t first)
{
    if (need <= *cap)
        return p;
    size_t c = *cap ? *cap : first;
    while (c < need) {
        if (c > SIZE_MAX / 2)
            return NULL;
        c *= 2;
    }
    if (c > SIZE_MAX / elem)
        return NULL;
    void *q = realloc(p, c * elem);
    if (q)
        *cap = c;
    return q;
}

#endif
