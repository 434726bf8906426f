/* jobkey.c - job keys and checksums (see jobkey.h). */
#include "job/jobkey.h"

#include <string.h>

#ifndef SAC_VERSION
#define SAC_VERSION "unknown"
#endif

#ifndef SAC_ENGINE_ID
#define SAC_ENGINE_ID SAC_VERSION
#endif

const char *key_engine_id(void)
{
    return SAC_ENGINE_ID;
}

#define KEY_PRIME UINT64_C(0x100000001b3)

static uint64_t word_le(const unsigned char *b)
{
    return (uint64_t)b[0] | (uint64_t)b[1] << 8 | (uint64_t)b[2] << 16 | (uint64_t)b[3] << 24 |
           (uint64_t)b[4] << 32 | (uint64_t)b[5] << 40 | (uint64_t)b[6] << 48 |
           (uint64_t)b[7] << 56;
}

/* One word: FNV-1a's xor and multiply, then a xor-shift, because a
 * multiplication only carries differences upwards: without it a change in a
 * double's high bits would never reach the hash's low bits.  Each of the
 * three steps is a bijection of h. */
static uint64_t mix_word(uint64_t h, uint64_t w)
{
    h = (h ^ w) * KEY_PRIME;
    return h ^ (h >> 29);
}

void key_init(key_state *st, uint64_t h)
{
    st->h = h;
    st->len = 0;
    st->ntail = 0;
}

void key_add(key_state *st, const void *p, size_t n)
{
    const unsigned char *b = p;
    st->len += n;
    /* complete a word left over from the previous piece */
    while (st->ntail && st->ntail < 8 && n) {
        st->tail[st->ntail++] = *b++;
        n--;
    }
    if (st->ntail == 8) {
        st->h = mix_word(st->h, word_le(st->tail));
        st->ntail = 0;
    }
    /* words: a trajectory file is hashed at memory speed */
    uint64_t h = st->h;
    while (n >= 8) {
        h = mix_word(h, word_le(b));
        b += 8;
        n -= 8;
    }
    st->h = h;
    while (n--)
        st->tail[st->ntail++] = *b++;
}

uint64_t key_final(const key_state *st)
{
    uint64_t h = st->h;
    for (unsigned i = 0; i < st->ntail; i++)
        h = (h ^ st->tail[i]) * KEY_PRIME;
    /* the length, so that "ab" + "c" and "a" + "bc" differ as pieces, then
     * splitmix64's finalizer so that every input bit reaches every output bit */
    h = (h ^ st->len) * KEY_PRIME;
    h = (h ^ (h >> 30)) * UINT64_C(0xbf58476d1ce4e5b9);
    h = (h ^ (h >> 27)) * UINT64_C(0x94d049bb133111eb);
    return h ^ (h >> 31);
}

uint64_t key_hash(uint64_t h, const void *p, size_t n)
{
    key_state st;
    key_init(&st, h);
    key_add(&st, p, n);
    return key_final(&st);
}

static uint64_t put_str(uint64_t h, const char *s)
{
    return key_hash(h, s, strlen(s) + 1);
}

static uint64_t put_double(uint64_t h, double v)
{
    uint64_t bits;
    memcpy(&bits, &v, sizeof bits); /* the exact bit pattern, not a rounding */
    unsigned char b[8];
    for (int i = 0; i < 8; i++)
        b[i] = (unsigned char)(bits >> (8 * i));
    return key_hash(h, b, sizeof b);
}

static uint64_t put_int(uint64_t h, long v)
{
    unsigned char b[4];
    for (int i = 0; i < 4; i++)
        b[i] = (unsigned char)((unsigned long)v >> (8 * i));
    return key_hash(h, b, sizeof b);
}

uint64_t key_job(const sim_config *c)
{
    uint64_t h = put_str(KEY_SEED, "saccade-job-key/1");
    h = put_str(h, SAC_ENGINE_ID);
    h = put_int(h, (long)c->models);
    size_t nt;
    const prm_info *t = prm_table(&nt);
    for (int m = 0; m < SIM_NMODELS; m++) {
        if (!(c->models & SIM_MASK(m)))
            continue;
        h = put_str(h, sim_model_names[m]);
        for (size_t k = 0; k < nt; k++) {
            h = put_str(h, t[k].key);
            h = put_double(h, prm_get(&c->prm[m], &t[k]));
        }
        h = put_int(h, c->prm[m].bg_reduced_set);
    }
    const inp_config *in = &c->input;
    h = put_str(h, "input");
    h = put_double(h, in->amplitude);
    h = put_double(h, in->pulse_width);
    h = put_int(h, in->matched);
    h = put_double(h, in->pulse_onset);
    h = put_double(h, in->pulse_ag);
    h = put_double(h, in->pulse_ant);
    h = put_double(h, in->step_ag);
    h = put_double(h, in->step_ant);
    h = put_int(h, in->initial);
    h = put_double(h, in->width_error);
    h = put_double(h, in->height_error);
    h = put_double(h, in->start);
    h = put_str(h, "time-solver");
    h = put_double(h, c->t_end);
    h = put_double(h, c->dt);
    h = put_double(h, c->rtol);
    h = put_double(h, c->atol);
    return h;
}

char *key_hex(uint64_t k, char *buf)
{
    static const char d[] = "0123456789abcdef";
    for (int i = 15; i >= 0; i--, k >>= 4)
        buf[i] = d[k & 15];
    buf[16] = '\0';
    return buf;
}

int key_parse(const char *s, uint64_t *k)
{
    uint64_t v = 0;
    for (int i = 0; i < 16; i++) {
        int c = (unsigned char)s[i], x;
        if (c >= '0' && c <= '9')
            x = c - '0';
        else if (c >= 'a' && c <= 'f')
            x = c - 'a' + 10;
        else if (c >= 'A' && c <= 'F')
            x = c - 'A' + 10;
        else
            return -1;
        v = v << 4 | (uint64_t)x;
    }
    if (s[16] != '\0')
        return -1;
    *k = v;
    return 0;
}
