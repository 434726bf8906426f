/* shard.c - shard slices, Slurm's array variables, manifests (see shard.h). */
#include "run/shard.h"

#include "job/jobkey.h"
#include "study/study.h"

#include <ctype.h>
#include <errno.h>
#include <fcntl.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

int shard_owns(const shard_spec *sp, size_t i)
{
    return sp->count <= 0 || (int)(i % (size_t)sp->count) == sp->index - 1;
}

static int parse_long(const char *s, const char **end, long *v)
{
    char *e;
    errno = 0;
    long x = strtol(s, &e, 10);
    if (e == s || errno || *s == '-' || *s == '+' || *s == ' ')
        return -1;
    *end = e;
    *v = x;
    return 0;
}

int shard_parse(const char *text, shard_spec *sp, char *err, size_t errlen)
{
    const char *p;
    long i, n;
    if (parse_long(text, &p, &i) != 0 || *p != '/' || parse_long(p + 1, &p, &n) != 0 || *p ||
        n < 1 || n > 100000 || i < 1 || i > n) {
        snprintf(err, errlen, "--shard must be I/N with 1 <= I <= N <= 100000, got '%s'", text);
        return SHARD_EARG;
    }
    sp->index = (int)i;
    sp->count = (int)n;
    return SHARD_OK;
}

static int env_long(const char *name, long dflt, long *v, char *err, size_t errlen)
{
    const char *s = getenv(name), *end;
    if (!s || !*s) {
        if (dflt < 0) {
            snprintf(err, errlen, "%s is not set (needed with SLURM_ARRAY_TASK_ID; or give --shard I/N)",
                     name);
            return SHARD_EARG;
        }
        *v = dflt;
        return 0;
    }
    if (parse_long(s, &end, v) != 0 || *end) {
        snprintf(err, errlen, "%s is not a non-negative integer: '%s'", name, s);
        return SHARD_EARG;
    }
    return 0;
}

int shard_from_env(shard_spec *sp, char *err, size_t errlen)
{
    const char *id_s = getenv("SLURM_ARRAY_TASK_ID");
    if (!id_s || !*id_s)
        return 0;
    long id, count, min, step;
    if (env_long("SLURM_ARRAY_TASK_ID", -1, &id, err, errlen) ||
        env_long("SLURM_ARRAY_TASK_COUNT", -1, &count, err, errlen) ||
        env_long("SLURM_ARRAY_TASK_MIN", 1, &min, err, errlen) ||
        env_long("SLURM_ARRAY_TASK_STEP", 1, &step, err, errlen))
        return SHARD_EARG;
    /* task ids start wherever --array says (0 or 1, usually): normalize */
    if (count < 1 || count > 100000 || step < 1 || id < min || (id - min) % step != 0 ||
        (id - min) / step >= count) {
        snprintf(err, errlen,
                 "Slurm array task %ld does not map to a shard (SLURM_ARRAY_TASK_MIN %ld, "
                 "STEP %ld, COUNT %ld): use a contiguous --array, or give --shard I/N",
                 id, min, step, count);
        return SHARD_EARG;
    }
    sp->index = (int)((id - min) / step + 1);
    sp->count = (int)count;
    return 1;
}

/* A path on one line: backslash, and every byte below 0x20 or 0x7f, as a
 * C-like escape (\\, \n, \r, \t, \xHH). */
static void put_escaped(FILE *f, const char *s)
{
    for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
        switch (*p) {
        case '\\': fputs("\\\\", f); break;
        case '\n': fputs("\\n", f); break;
        case '\r': fputs("\\r", f); break;
        case '\t': fputs("\\t", f); break;
        default:
            if (*p < 0x20 || *p == 0x7f)
                fprintf(f, "\\x%02x", *p);
            else
                fputc(*p, f);
        }
    }
}

/* The inverse, in place; -1 for a malformed escape or a NUL byte. */
static int unescape(char *s)
{
    char *w = s;
    for (const char *r = s; *r; r++) {
        if (*r != '\\') {
            *w++ = *r;
            continue;
        }
        switch (*++r) {
        case '\\': *w++ = '\\'; break;
        case 'n': *w++ = '\n'; break;
        case 'r': *w++ = '\r'; break;
        case 't': *w++ = '\t'; break;
        case 'x': {
            char hex[3] = {r[1], r[1] ? r[2] : 0, 0}, *end;
            long v = strtol(hex, &end, 16);
            if (!isxdigit((unsigned char)hex[0]) || !isxdigit((unsigned char)hex[1]) || *end || !v)
                return -1;
            *w++ = (char)v;
            r += 2;
            break;
        }
        default: return -1;
        }
    }
    *w = '\0';
    return 0;
}

int shard_manifest_write(FILE *f, const shard_manifest *m, const char *const *ids)
{
    char hex[17];
    fprintf(f, "saccade-shard 2\nstudy %s\nstudy_file ", m->study);
    put_escaped(f, m->study_file);
    if (m->study_abs[0]) {
        fputs("\nstudy_abs ", f);
        put_escaped(f, m->study_abs);
    }
    fprintf(f, "\nstudy_hash %s\nengine %s\nshard %d %d\nnjobs %zu\n", key_hex(m->study_hash, hex),
            m->engine, m->spec.index, m->spec.count, m->njobs_total);
    for (size_t i = 0; i < m->n; i++)
        fprintf(f, "job %zu %s %s\n", m->job[i], ids[i], key_hex(m->key[i], hex));
    fputs("end\n", f);
    return ferror(f) ? -1 : 0;
}

void shard_manifest_free(shard_manifest *m)
{
    if (!m)
        return;
    free(m->job);
    free(m->key);
    free(m);
}

/* Copy the rest of a "word VALUE" line into dst (must fit, no spaces at the ends). */
static int take_rest(const char *line, const char *word, char *dst, size_t len)
{
    size_t w = strlen(word);
    if (strncmp(line, word, w) != 0 || line[w] != ' ')
        return -1;
    const char *v = line + w + 1;
    size_t n = strlen(v);
    if (n == 0 || n >= len)
        return -1;
    memcpy(dst, v, n + 1);
    return 0;
}

int shard_manifest_read(const char *dir, shard_manifest **out, char *err, size_t errlen)
{
    /* an escaped path may be 4 times its length (\xHH) */
    static char line[4 * 4096 + 64], esc[4 * 4096 + 64];
    char path[4200], hex[32];
    int rc = SHARD_EFORMAT, lineno = 0, version = 0;
    size_t cap = 0;
    FILE *f = NULL;
    shard_manifest *m = NULL;
    *out = NULL;
    snprintf(path, sizeof path, "%s/manifest.txt", dir);
    if (!(f = fopen(path, "r"))) {
        snprintf(err, errlen, "%s: not a shard directory (cannot read manifest.txt: %s)", dir,
                 strerror(errno));
        return SHARD_EIO;
    }
    if (!(m = calloc(1, sizeof *m))) {
        rc = SHARD_ENOMEM;
        snprintf(err, errlen, "out of memory");
        goto fail;
    }
    snprintf(m->dir, sizeof m->dir, "%s", dir);
    int ended = 0;
    while (fgets(line, sizeof line, f)) {
        lineno++;
        size_t n = strlen(line);
        if (n == 0 || line[n - 1] != '\n')
            goto bad;
        line[n - 1] = '\0';
        if (ended)
            goto bad;
        if (lineno == 1) {
            /* 1: paths as they were (a newline in one broke the file); 2:
             * escaped, and the absolute path beside the given one */
            if (!strcmp(line, "saccade-shard 1"))
                version = 1;
            else if (!strcmp(line, "saccade-shard 2"))
                version = 2;
            else
                goto bad;
        } else if (!strncmp(line, "job ", 4)) {
            if (m->n == cap) {
                size_t nc = cap ? 2 * cap : 256;
                size_t *j = realloc(m->job, nc * sizeof *j);
                if (j)
                    m->job = j;
                uint64_t *k = j ? realloc(m->key, nc * sizeof *k) : NULL;
                if (!k) {
                    rc = SHARD_ENOMEM;
                    snprintf(err, errlen, "out of memory");
                    goto fail;
                }
                m->key = k;
                cap = nc;
            }
            char id[32];
            if (sscanf(line, "job %zu %31s %31s", &m->job[m->n], id, hex) != 3 ||
                key_parse(hex, &m->key[m->n]) != 0)
                goto bad;
            m->n++;
        } else if (!strcmp(line, "end")) {
            ended = 1;
        } else if (!take_rest(line, "study", m->study, sizeof m->study) ||
                   !take_rest(line, "engine", m->engine, sizeof m->engine)) {
            continue;
        } else if (!take_rest(line, "study_file", esc, sizeof esc)) {
            if ((version > 1 && unescape(esc) != 0) || strlen(esc) >= sizeof m->study_file)
                goto bad;
            memcpy(m->study_file, esc, strlen(esc) + 1);
        } else if (version > 1 && !take_rest(line, "study_abs", esc, sizeof esc)) {
            if (unescape(esc) != 0 || strlen(esc) >= sizeof m->study_abs)
                goto bad;
            memcpy(m->study_abs, esc, strlen(esc) + 1);
        } else if (!take_rest(line, "study_hash", hex, sizeof hex)) {
            if (key_parse(hex, &m->study_hash) != 0)
                goto bad;
        } else if (sscanf(line, "shard %d %d", &m->spec.index, &m->spec.count) == 2) {
            if (m->spec.count < 1 || m->spec.index < 1 || m->spec.index > m->spec.count)
                goto bad;
        } else if (sscanf(line, "njobs %zu", &m->njobs_total) == 1) {
            continue;
        } else {
            goto bad;
        }
    }
    if (ferror(f)) {
        rc = SHARD_EIO;
        snprintf(err, errlen, "%s: %s", path, strerror(errno));
        goto fail;
    }
    /* a manifest cut short (a copy that did not finish) ends without "end" */
    if (!ended || !m->study[0] || !m->engine[0] || !m->study_file[0] || !m->spec.count) {
        snprintf(err, errlen, "%s: incomplete manifest (no 'end' line or a field missing)", path);
        goto fail;
    }
    fclose(f);
    *out = m;
    return SHARD_OK;
bad:
    snprintf(err, errlen, "%s:%d: not a shard manifest line", path, lineno);
fail:
    if (f)
        fclose(f);
    shard_manifest_free(m);
    return rc;
}

int shard_file_hash(const char *path, uint64_t *h)
{
    int fd = open(path, O_RDONLY | O_CLOEXEC);
    if (fd < 0)
        return -1;
    key_state st;
    key_init(&st, KEY_SEED);
    char buf[1 << 16];
    for (;;) {
        ssize_t k = read(fd, buf, sizeof buf);
        if (k < 0 && errno == EINTR)
            continue;
        if (k < 0) {
            int e = errno;
            close(fd);
            errno = e;
            return -1;
        }
        if (k == 0)
            break;
        key_add(&st, buf, (size_t)k);
    }
    close(fd);
    *h = key_final(&st);
    return 0;
}

int shard_read_study(const char *path, char **text, size_t *len, uint64_t *hash, char *err,
                     size_t errlen)
{
    /* the parser's own reader: its limits and messages */
    if (study_read_file(path, text, len, err, errlen) != STUDY_OK)
        return -1;
    *hash = key_hash(KEY_SEED, *text, *len);
    return 0;
}
