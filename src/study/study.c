/* study.c - study files: YAML -> checked tree -> study with expanded jobs.
 *
 * Two stages.  First the libfyaml event stream is turned into a small tree
 * of our own (ynode) that keeps every node's line and column and its dotted
 * key path (the document API of libfyaml 0.7 exposes no positions for
 * collections); aliases, tags, duplicate keys and NUL bytes are refused
 * there.  Then the schema walk reads the tree into a study, checking each
 * value through sim_set(), and the sweep is expanded into finalized jobs.
 * The tree lives in an arena freed in one go; the study is built with
 * checked allocations so that any failure frees it through study_free(). */
#include "study/study.h"

#include <libfyaml.h>

#include <ctype.h>
#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#define MAX_DEPTH 32       /* of the YAML tree; libfyaml's own limit is 64 */
#define MAX_PATH_TEXT 200  /* key paths are for messages: longer ones are cut */
#define MAX_NAME 64
#define MAX_TITLE 256
#define MAX_BASE 128       /* base settings: 12 + 3 x the parameter count fit */
#define JOB_TABLE_MAX_BYTES ((size_t)1 << 30)

/* ---- allocation (with the test-only fault switch) ------------------------ */

static long alloc_countdown = -1;

long study_test_fail_alloc(long n)
{
    long prev = alloc_countdown;
    alloc_countdown = n < 0 ? -1 : n;
    return prev;
}

static int alloc_fails(void)
{
    if (alloc_countdown < 0)
        return 0;
    return alloc_countdown-- == 0;
}

static void *xmalloc(size_t n)
{
    if (alloc_fails())
        return NULL;
    return malloc(n ? n : 1);
}

static void *xcalloc(size_t n, size_t size)
{
    if (size && n > SIZE_MAX / size)
        return NULL;
    if (alloc_fails())
        return NULL;
    return calloc(n ? n : 1, size ? size : 1);
}

static void *xrealloc(void *p, size_t n)
{
    if (alloc_fails())
        return NULL;
    return realloc(p, n ? n : 1);
}

static char *xstrndup(const char *s, size_t n)
{
    char *d = xmalloc(n + 1);
    if (d) {
        memcpy(d, s, n);
        d[n] = '\0';
    }
    return d;
}

static char *xstrdup(const char *s)
{
    return xstrndup(s, strlen(s));
}

/* ---- arena for the tree ---------------------------------------------------- */

typedef struct chunk {
    struct chunk *next;
    size_t used, cap;
} chunk;
#define CHUNK_HDR ((sizeof(chunk) + 15) & ~(size_t)15)
#define CHUNK_SIZE ((size_t)16384)

typedef struct arena {
    chunk *head;
} arena;

static void *arena_alloc(arena *a, size_t n)
{
    if (n > SIZE_MAX - 32)
        return NULL;
    n = (n + 15) & ~(size_t)15;
    chunk *h = a->head;
    if (!h || h->cap - h->used < n) {
        /* big requests get a chunk of their own, behind the current one, so
         * that the current chunk's free space is not lost */
        size_t cap = n > CHUNK_SIZE / 4 ? n : CHUNK_SIZE;
        chunk *c = xmalloc(CHUNK_HDR + cap);
        if (!c)
            return NULL;
        c->used = 0;
        c->cap = cap;
        if (h && cap == n) {
            c->next = h->next;
            h->next = c;
        } else {
            c->next = h;
            a->head = c;
        }
        h = c;
    }
    void *p = (char *)h + CHUNK_HDR + h->used;
    h->used += n;
    memset(p, 0, n);
    return p;
}

static void arena_free(arena *a)
{
    chunk *c = a->head;
    while (c) {
        chunk *next = c->next;
        free(c);
        c = next;
    }
    a->head = NULL;
}

static char *arena_strndup(arena *a, const char *s, size_t n)
{
    char *d = arena_alloc(a, n + 1);
    if (d) {
        memcpy(d, s, n);
        d[n] = '\0';
    }
    return d;
}

/* ---- the tree -------------------------------------------------------------- */

enum { Y_SCALAR, Y_SEQ, Y_MAP };

typedef struct ynode {
    int type;
    int line, col;       /* 1-based */
    const char *path;    /* dotted key path, for messages */
    const char *text;    /* Y_SCALAR: NUL-terminated (no NUL inside) */
    size_t len;
    int quoted;          /* Y_SCALAR: not plain */
    size_t n;            /* Y_SEQ: items; Y_MAP: pairs */
    struct ynode **kid;  /* Y_SEQ: kid[i]; Y_MAP: kid[2i] key, kid[2i+1] value */
} ynode;

typedef struct base_ref {
    const char *path;
    const ynode *at;
} base_ref;

/* Everything one load needs. */
typedef struct ld {
    const char *file;
    char *err;
    size_t errlen;
    int code; /* the first error, kept */
    struct fy_parser *fyp;
    struct fy_diag *diag;
    int last_line, last_col;
    arena ar;
    study *s;
    int force, count_only;
    sim_config scratch; /* for checking single values */
    base_ref base[MAX_BASE];
    size_t nbase;
    const ynode *sweep_node;
    const ynode **axkey;  /* per axis: the entry's key node */
    const ynode ***vat;   /* per axis: the node of each value, for messages */
    size_t naxcap;
} ld;

/* ---- messages -------------------------------------------------------------- */

/* One line, always: control characters (a key may hold a quoted "\n") become '?'. */
static void one_line(char *s)
{
    for (; *s; s++)
        if ((unsigned char)*s < 0x20 || *s == 0x7f)
            *s = '?';
}

static void vformat_error(char *err, size_t errlen, const char *file, int line, int col,
                          const char *key, const char *fmt, va_list ap)
    __attribute__((format(printf, 7, 0)));
static void vformat_error(char *err, size_t errlen, const char *file, int line, int col,
                          const char *key, const char *fmt, va_list ap)
{
    if (!err || !errlen)
        return;
    int k;
    if (line > 0)
        k = snprintf(err, errlen, "%s:%d:%d: ", file, line, col > 0 ? col : 1);
    else
        k = snprintf(err, errlen, "%s: ", file);
    size_t used = k < 0 ? 0 : (size_t)k;
    if (used < errlen && key && *key) {
        k = snprintf(err + used, errlen - used, "key '%s': ", key);
        used += k < 0 ? 0 : (size_t)k;
    }
    if (used < errlen)
        vsnprintf(err + used, errlen - used, fmt, ap);
    one_line(err);
}

char *study_errorf(char *err, size_t errlen, const char *file, int line, int col, const char *key,
                   const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vformat_error(err, errlen, file ? file : "?", line, col, key, fmt, ap);
    va_end(ap);
    return err;
}

static int fail_at(ld *c, int code, int line, int col, const char *key, const char *fmt, ...)
    __attribute__((format(printf, 6, 7)));
static int fail_at(ld *c, int code, int line, int col, const char *key, const char *fmt, ...)
{
    if (c->code)
        return c->code;
    c->code = code;
    va_list ap;
    va_start(ap, fmt);
    vformat_error(c->err, c->errlen, c->file, line, col, key, fmt, ap);
    va_end(ap);
    return code;
}

/* An error about node y, named by y's key path. */
static int fail(ld *c, int code, const ynode *y, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
static int fail(ld *c, int code, const ynode *y, const char *fmt, ...)
{
    if (c->code)
        return c->code;
    c->code = code;
    va_list ap;
    va_start(ap, fmt);
    vformat_error(c->err, c->errlen, c->file, y->line, y->col, y->path, fmt, ap);
    va_end(ap);
    return code;
}

static int fail_nomem(ld *c)
{
    return fail_at(c, STUDY_ENOMEM, 0, 0, NULL, "out of memory");
}

/* ---- building the tree from libfyaml events -------------------------------- */

static int syntax_error(ld *c)
{
    void *it = NULL;
    struct fy_diag_error *e = c->diag ? fy_diag_errors_iterate(c->diag, &it) : NULL;
    if (e && e->msg && *e->msg) {
        char msg[200];
        snprintf(msg, sizeof msg, "%s", e->msg);
        size_t n = strlen(msg);
        while (n && (msg[n - 1] == '\n' || msg[n - 1] == ' '))
            msg[--n] = '\0';
        /* fy_diag_error positions are already 1-based */
        return fail_at(c, STUDY_ESYNTAX, e->line > 0 ? e->line : c->last_line,
                       e->column > 0 ? e->column : 1, NULL, "syntax error: %s", msg);
    }
    return fail_at(c, STUDY_ESYNTAX, c->last_line, c->last_col, NULL, "syntax error");
}

static int next_event(ld *c, struct fy_event **ev)
{
    *ev = fy_parser_parse(c->fyp);
    if (!*ev)
        return syntax_error(c);
    const struct fy_mark *m = fy_event_start_mark(*ev);
    if (m && m->line >= 0) {
        c->last_line = m->line + 1;
        c->last_col = m->column + 1;
    }
    return 0;
}

static const char *path_join(ld *c, const char *parent, const char *key, size_t klen)
{
    char buf[MAX_PATH_TEXT + 1];
    int n = (int)(klen > MAX_PATH_TEXT ? MAX_PATH_TEXT : klen);
    if (*parent)
        snprintf(buf, sizeof buf, "%s.%.*s", parent, n, key);
    else
        snprintf(buf, sizeof buf, "%.*s", n, key);
    return arena_strndup(&c->ar, buf, strlen(buf));
}

static const char *path_index(ld *c, const char *parent, size_t i)
{
    char buf[MAX_PATH_TEXT + 1];
    snprintf(buf, sizeof buf, "%s[%zu]", parent, i);
    return arena_strndup(&c->ar, buf, strlen(buf));
}

static const char *kind_name(int type)
{
    return type == Y_SEQ ? "a list" : type == Y_MAP ? "a mapping" : "a scalar";
}

/* Append child to a growing array. */
static int push_kid(ynode ***kids, size_t *n, size_t *cap, ynode *y)
{
    if (*n == *cap) {
        size_t ncap = *cap ? 2 * *cap : 8;
        ynode **k = xrealloc(*kids, ncap * sizeof *k);
        if (!k)
            return -1;
        *kids = k;
        *cap = ncap;
    }
    (*kids)[(*n)++] = y;
    return 0;
}

/* The text of a scalar token, into *out (malloc'ed, not NUL-terminated,
 * may be NULL when empty).  Read through a token iterator: in libfyaml
 * 0.7.12 fy_token_get_text() leaks the buffer it builds for a quoted scalar
 * with many escapes (found by the fuzzer: a run of 38 single quotes). */
static int scalar_text(ld *c, struct fy_token *tok, char **out, size_t *len)
{
    struct fy_token_iter *it = fy_token_iter_create(tok);
    const struct fy_iter_chunk *ch = NULL;
    char *buf = NULL;
    size_t n = 0, cap = 0;
    int e = 0;

    *out = NULL;
    *len = 0;
    if (!it)
        return fail_nomem(c);
    while ((ch = fy_token_iter_chunk_next(it, ch, &e))) {
        if (!ch->len)
            continue;
        if (ch->len > SIZE_MAX / 2 - n) {
            e = -1;
            break;
        }
        if (n + ch->len > cap) {
            size_t ncap = cap ? cap : 64;
            while (ncap < n + ch->len)
                ncap *= 2;
            char *nb = xrealloc(buf, ncap);
            if (!nb) {
                free(buf);
                fy_token_iter_destroy(it);
                return fail_nomem(c);
            }
            buf = nb;
            cap = ncap;
        }
        memcpy(buf + n, ch->str, ch->len);
        n += ch->len;
    }
    fy_token_iter_destroy(it);
    if (e) {
        free(buf);
        return fail_at(c, STUDY_ESYNTAX, c->last_line, c->last_col, NULL,
                       "syntax error: unreadable scalar");
    }
    *out = buf;
    *len = n;
    return 0;
}

/* Build the node that starts with ev (consumed) at path. */
static int build_node(ld *c, struct fy_event *ev, const char *path, int depth, ynode **out)
{
    int rc = 0;
    ynode **kids = NULL;
    size_t nk = 0, capk = 0;
    ynode *y = NULL;
    const struct fy_mark *m = fy_event_start_mark(ev);
    int line = m && m->line >= 0 ? m->line + 1 : c->last_line;
    int col = m && m->column >= 0 ? m->column + 1 : c->last_col;
    struct fy_token *tag = NULL;
    int type;

    *out = NULL;
    switch (ev->type) {
    case FYET_SCALAR:
        tag = ev->scalar.tag;
        type = Y_SCALAR;
        break;
    case FYET_SEQUENCE_START:
        tag = ev->sequence_start.tag;
        type = Y_SEQ;
        break;
    case FYET_MAPPING_START:
        tag = ev->mapping_start.tag;
        type = Y_MAP;
        break;
    case FYET_ALIAS:
        rc = fail_at(c, STUDY_ESYNTAX, line, col, path, "YAML aliases (*name) are not supported");
        goto done;
    default:
        rc = fail_at(c, STUDY_ESYNTAX, line, col, path, "syntax error: unexpected YAML event");
        goto done;
    }
    if (type == Y_SCALAR) {
        /* libfyaml marks a quoted scalar after its opening quote: point at
         * the quote, where the value is written */
        enum fy_scalar_style st = fy_token_scalar_style(ev->scalar.value);
        if ((st == FYSS_SINGLE_QUOTED || st == FYSS_DOUBLE_QUOTED) && col > 1)
            col--;
    }
    if (tag) {
        rc = fail_at(c, STUDY_ESYNTAX, line, col, path, "YAML tags (!tag) are not supported");
        goto done;
    }
    if (depth > MAX_DEPTH) {
        rc = fail_at(c, STUDY_ESCHEMA, line, col, path, "nested too deeply (more than %d levels)",
                     MAX_DEPTH);
        goto done;
    }
    y = arena_alloc(&c->ar, sizeof *y);
    if (!y) {
        rc = fail_nomem(c);
        goto done;
    }
    y->type = type;
    y->line = line;
    y->col = col;
    y->path = path;

    if (type == Y_SCALAR) {
        size_t len = 0;
        char *t = NULL;
        if ((rc = scalar_text(c, ev->scalar.value, &t, &len)) != 0)
            goto done;
        if (len && memchr(t, '\0', len)) {
            free(t);
            rc = fail_at(c, STUDY_ESCHEMA, line, col, path, "contains a NUL character");
            goto done;
        }
        y->text = arena_strndup(&c->ar, t ? t : "", len);
        free(t);
        if (!y->text) {
            rc = fail_nomem(c);
            goto done;
        }
        y->len = len;
        y->quoted = fy_token_scalar_style(ev->scalar.value) != FYSS_PLAIN;
        goto done;
    }

    fy_parser_event_free(c->fyp, ev);
    ev = NULL;
    for (;;) {
        if ((rc = next_event(c, &ev)) != 0)
            goto done;
        if (ev->type == FYET_SEQUENCE_END || ev->type == FYET_MAPPING_END)
            break;
        ynode *k = NULL, *v = NULL;
        if (type == Y_SEQ) {
            const char *ipath = path_index(c, path, nk);
            if (!ipath) {
                rc = fail_nomem(c);
                goto done;
            }
            rc = build_node(c, ev, ipath, depth + 1, &v);
            ev = NULL;
            if (rc)
                goto done;
            if (push_kid(&kids, &nk, &capk, v)) {
                rc = fail_nomem(c);
                goto done;
            }
            continue;
        }
        /* a mapping: the key, then its value */
        rc = build_node(c, ev, path, depth + 1, &k);
        ev = NULL;
        if (rc)
            goto done;
        if (k->type != Y_SCALAR) {
            rc = fail(c, STUDY_ESCHEMA, k, "a key must be a name, not %s", kind_name(k->type));
            goto done;
        }
        const char *vpath = path_join(c, path, k->text, k->len);
        if (!vpath) {
            rc = fail_nomem(c);
            goto done;
        }
        k->path = vpath;
        for (size_t i = 0; i < nk; i += 2)
            if (kids[i]->len == k->len && !memcmp(kids[i]->text, k->text, k->len)) {
                rc = fail(c, STUDY_ESCHEMA, k, "duplicate key (first at %d:%d)", kids[i]->line,
                          kids[i]->col);
                goto done;
            }
        if ((rc = next_event(c, &ev)) != 0)
            goto done;
        rc = build_node(c, ev, vpath, depth + 1, &v);
        ev = NULL;
        if (rc)
            goto done;
        if (push_kid(&kids, &nk, &capk, k) || push_kid(&kids, &nk, &capk, v)) {
            rc = fail_nomem(c);
            goto done;
        }
    }
    y->n = type == Y_MAP ? nk / 2 : nk;
    if (nk) {
        y->kid = arena_alloc(&c->ar, nk * sizeof *y->kid);
        if (!y->kid) {
            rc = fail_nomem(c);
            goto done;
        }
        memcpy(y->kid, kids, nk * sizeof *y->kid);
    }
done:
    if (ev)
        fy_parser_event_free(c->fyp, ev);
    free(kids);
    if (!rc)
        *out = y;
    return rc;
}

static void diag_sink(struct fy_diag *diag, void *user, const char *buf, size_t len)
{
    (void)diag, (void)user, (void)buf, (void)len;
}

/* YAML streams are Unicode text of printable characters (YAML 1.2, 5.1).
 * Checked before libfyaml sees the bytes: version 0.7.12 loops forever on
 * some invalid UTF-8 inside a directive ("%\xff", found by the fuzzer). */
static int check_text(ld *c, const unsigned char *t, size_t len)
{
    int line = 1, col = 1;
    size_t i = 0;
    while (i < len) {
        unsigned char b = t[i];
        unsigned long cp;
        size_t n;
        if (b < 0x80) {
            cp = b;
            n = 1;
        } else if (b >= 0xc2 && b <= 0xdf) {
            cp = b & 0x1f;
            n = 2;
        } else if (b >= 0xe0 && b <= 0xef) {
            cp = b & 0x0f;
            n = 3;
        } else if (b >= 0xf0 && b <= 0xf4) {
            cp = b & 0x07;
            n = 4;
        } else {
            return fail_at(c, STUDY_ESYNTAX, line, col, NULL, "not valid UTF-8 (byte 0x%02x)", b);
        }
        if (n > len - i)
            return fail_at(c, STUDY_ESYNTAX, line, col, NULL, "not valid UTF-8 (truncated character)");
        for (size_t k = 1; k < n; k++) {
            if ((t[i + k] & 0xc0) != 0x80)
                return fail_at(c, STUDY_ESYNTAX, line, col, NULL, "not valid UTF-8 (byte 0x%02x)", b);
            cp = cp << 6 | (t[i + k] & 0x3f);
        }
        /* overlong forms, surrogates, beyond U+10FFFF */
        if ((n == 3 && cp < 0x800) || (n == 4 && (cp < 0x10000 || cp > 0x10ffff)) ||
            (cp >= 0xd800 && cp <= 0xdfff))
            return fail_at(c, STUDY_ESYNTAX, line, col, NULL, "not valid UTF-8 (bad sequence)");
        int printable = cp == 0x09 || cp == 0x0a || cp == 0x0d || (cp >= 0x20 && cp <= 0x7e) ||
                        cp == 0x85 || (cp >= 0xa0 && cp <= 0xfffd && cp != 0xfffe) || cp >= 0x10000;
        if (!printable)
            return fail_at(c, STUDY_ESYNTAX, line, col, NULL,
                           "character U+%04lX is not allowed in a YAML file", cp);
        if (cp == 0x0a) {
            line++;
            col = 1;
        } else {
            col++;
        }
        i += n;
    }
    return 0;
}

/* Parse the whole text into one document's root. */
static int build_tree(ld *c, const char *text, size_t len, ynode **root)
{
    struct fy_diag_cfg dc;
    struct fy_parse_cfg pc;
    struct fy_event *ev = NULL;
    int rc = 0;

    *root = NULL;
    /* Collect the diagnostics instead of printing them: the library must
     * never write to stderr, the caller gets one line in err. */
    fy_diag_cfg_default(&dc);
    dc.fp = NULL;
    dc.output_fn = diag_sink;
    dc.level = FYET_ERROR;
    dc.colorize = false;
    c->diag = fy_diag_create(&dc);
    if (!c->diag)
        return fail_nomem(c);
    fy_diag_set_collect_errors(c->diag, true);
    memset(&pc, 0, sizeof pc);
    pc.flags = FYPCF_QUIET | FYPCF_COLLECT_DIAG | FYPCF_JSON_NONE;
    pc.diag = c->diag;
    c->fyp = fy_parser_create(&pc);
    if (!c->fyp)
        return fail_nomem(c);
    /* libfyaml wants a non-NULL pointer even for empty input */
    if (fy_parser_set_string(c->fyp, len ? text : "", len) != 0)
        return fail_nomem(c);

    if ((rc = next_event(c, &ev)) != 0)
        goto done;
    if (ev->type != FYET_STREAM_START) {
        rc = syntax_error(c);
        goto done;
    }
    fy_parser_event_free(c->fyp, ev);
    if ((rc = next_event(c, &ev)) != 0)
        goto done;
    if (ev->type == FYET_STREAM_END) {
        rc = fail_at(c, STUDY_ESCHEMA, 1, 1, NULL, "empty study file");
        goto done;
    }
    if (ev->type != FYET_DOCUMENT_START) {
        rc = syntax_error(c);
        goto done;
    }
    fy_parser_event_free(c->fyp, ev);
    if ((rc = next_event(c, &ev)) != 0)
        goto done;
    rc = build_node(c, ev, "", 0, root);
    ev = NULL;
    if (rc)
        goto done;
    if ((rc = next_event(c, &ev)) != 0)
        goto done;
    if (ev->type != FYET_DOCUMENT_END) {
        rc = syntax_error(c);
        goto done;
    }
    fy_parser_event_free(c->fyp, ev);
    if ((rc = next_event(c, &ev)) != 0)
        goto done;
    if (ev->type == FYET_DOCUMENT_START) {
        rc = fail_at(c, STUDY_ESYNTAX, c->last_line, c->last_col, NULL,
                     "a second YAML document: a study file holds one");
        goto done;
    }
    if (ev->type != FYET_STREAM_END)
        rc = syntax_error(c);
done:
    if (ev)
        fy_parser_event_free(c->fyp, ev);
    if (rc)
        *root = NULL;
    return rc;
}

/* ---- scalars --------------------------------------------------------------- */

static int is_null(const ynode *y)
{
    if (y->type != Y_SCALAR || y->quoted)
        return 0;
    return y->len == 0 || !strcmp(y->text, "~") || !strcmp(y->text, "null") ||
           !strcmp(y->text, "Null") || !strcmp(y->text, "NULL");
}

/* A YAML 1.2 core-schema number (decimal int or float, .inf, .nan). */
static int scan_number(const char *s, double *v)
{
    const char *p = s;
    int neg = 0;
    if (*p == '+' || *p == '-')
        neg = *p++ == '-';
    if (!strcmp(p, ".inf") || !strcmp(p, ".Inf") || !strcmp(p, ".INF")) {
        *v = neg ? -HUGE_VAL : HUGE_VAL;
        return 1;
    }
    if (p == s && (!strcmp(p, ".nan") || !strcmp(p, ".NaN") || !strcmp(p, ".NAN"))) {
        *v = (double)NAN;
        return 1;
    }
    size_t nd = 0;
    while (isdigit((unsigned char)*p))
        p++, nd++;
    if (*p == '.') {
        p++;
        while (isdigit((unsigned char)*p))
            p++, nd++;
    }
    if (!nd)
        return 0;
    if (*p == 'e' || *p == 'E') {
        p++;
        if (*p == '+' || *p == '-')
            p++;
        if (!isdigit((unsigned char)*p))
            return 0;
        while (isdigit((unsigned char)*p))
            p++;
    }
    if (*p)
        return 0;
    /* overflow gives +-inf, which the range checks reject by name */
    *v = strtod(s, NULL);
    return 1;
}

static int node_number(const ynode *y, double *v)
{
    return y->type == Y_SCALAR && !y->quoted && scan_number(y->text, v);
}

int study_opt_number(const study_opt *o, double *v)
{
    if (!o || o->type != STUDY_OPT_SCALAR || o->quoted || !o->text)
        return -1;
    return scan_number(o->text, v) ? 0 : -1;
}

/* Describe a node that is not what was wanted. */
static void describe(const ynode *y, char *buf, size_t len)
{
    double v;
    if (y->type != Y_SCALAR)
        snprintf(buf, len, "%s", kind_name(y->type));
    else if (is_null(y))
        snprintf(buf, len, "nothing");
    else if (y->quoted && scan_number(y->text, &v))
        snprintf(buf, len, "the string '%.60s' (quoted, so not a number)", y->text);
    else
        snprintf(buf, len, "'%.60s'", y->text);
}

static int want_number(ld *c, const ynode *y, double *v)
{
    char what[120];
    if (node_number(y, v))
        return 0;
    describe(y, what, sizeof what);
    return fail(c, STUDY_ESCHEMA, y, "expected a number, got %s", what);
}

/* A positive integer that fits a long. */
static int want_count(ld *c, const ynode *y, long *out)
{
    char what[120];
    double v;
    if (y->type == Y_SCALAR && !y->quoted) {
        const char *p = y->text;
        if (*p == '+' || *p == '-')
            p++;
        int digits = *p != '\0';
        for (const char *q = p; *q; q++)
            digits &= isdigit((unsigned char)*q) != 0;
        if (digits) {
            errno = 0;
            long n = strtol(y->text, NULL, 10);
            if (errno == ERANGE || n < 1)
                return fail(c, STUDY_EVALUE, y, "must be an integer >= 1, got %.60s", y->text);
            *out = n;
            return 0;
        }
        if (scan_number(y->text, &v))
            return fail(c, STUDY_EVALUE, y, "must be an integer >= 1, got %.60s", y->text);
    }
    describe(y, what, sizeof what);
    return fail(c, STUDY_ESCHEMA, y, "expected an integer, got %s", what);
}

static int want_bool(ld *c, const ynode *y, int *out)
{
    char what[120];
    if (y->type == Y_SCALAR && !y->quoted) {
        const char *t = y->text;
        if (!strcmp(t, "true") || !strcmp(t, "True") || !strcmp(t, "TRUE")) {
            *out = 1;
            return 0;
        }
        if (!strcmp(t, "false") || !strcmp(t, "False") || !strcmp(t, "FALSE")) {
            *out = 0;
            return 0;
        }
    }
    describe(y, what, sizeof what);
    return fail(c, STUDY_ESCHEMA, y, "expected true or false, got %s", what);
}

/* A non-empty text scalar. */
static int want_text(ld *c, const ynode *y, const char **out)
{
    char what[120];
    if (y->type == Y_SCALAR && !is_null(y) && y->len) {
        *out = y->text;
        return 0;
    }
    describe(y, what, sizeof what);
    return fail(c, STUDY_ESCHEMA, y, "expected a text, got %s", what);
}

/* ---- mappings ------------------------------------------------------------ */

static const ynode *map_get(const ynode *map, const char *key)
{
    if (!map || map->type != Y_MAP)
        return NULL;
    for (size_t i = 0; i < map->n; i++)
        if (!strcmp(map->kid[2 * i]->text, key))
            return map->kid[2 * i + 1];
    return NULL;
}

static int unknown_key(ld *c, const ynode *k, const char *const *names, size_t n, const char *what)
{
    char near[200];
    prm_suggest_from(k->text, names, n, near, sizeof near);
    if (*near)
        return fail(c, STUDY_ESCHEMA, k, "unknown %s '%.60s' (did you mean %s?)", what, k->text, near);
    return fail(c, STUDY_ESCHEMA, k, "unknown %s '%.60s'", what, k->text);
}

/* Every key of map must be one of names. */
static int check_keys(ld *c, const ynode *map, const char *const *names, size_t n)
{
    for (size_t i = 0; i < map->n; i++) {
        const ynode *k = map->kid[2 * i];
        size_t j = 0;
        while (j < n && strcmp(k->text, names[j]))
            j++;
        if (j == n)
            return unknown_key(c, k, names, n, "key");
    }
    return 0;
}

/* A mapping, or (when allow_null) nothing: returns 1 for "absent". */
static int want_map(ld *c, const ynode *y, int allow_null, const char *hint)
{
    char what[120];
    if (y->type == Y_MAP)
        return 0;
    if (allow_null && is_null(y))
        return 1;
    describe(y, what, sizeof what);
    return fail(c, STUDY_ESCHEMA, y, "expected a mapping%s, got %s", hint, what);
}

/* ---- settings -------------------------------------------------------------- */

/* The words a path admits besides numbers, or NULL. */
static const char *const *path_words(const char *path, size_t *n)
{
    static const char *const pw[] = {"matched"};
    static const char *const init[] = {"thesis", "equilibrium"};
    if (!strcmp(path, "input.pulse_width")) {
        *n = 1;
        return pw;
    }
    if (!strcmp(path, "input.initial")) {
        *n = 2;
        return init;
    }
    *n = 0;
    return NULL;
}

/* Set path in cfg from node y: a number, or a word the path admits.  On
 * success *word tells whether a word was used. */
static int set_from_node(ld *c, sim_config *cfg, const char *path, const ynode *y, int *word)
{
    char msg[256], what[120];
    double v;
    size_t nw;
    const char *const *words = path_words(path, &nw);
    *word = 0;
    if (node_number(y, &v)) {
        if (sim_set_number(cfg, path, v, msg, sizeof msg) != SIM_OK)
            return fail(c, STUDY_EVALUE, y, "%s", msg);
        return 0;
    }
    int is_word = 0;
    for (size_t i = 0; words && i < nw; i++)
        is_word |= y->type == Y_SCALAR && y->text && !strcmp(y->text, words[i]);
    /* a quoted scalar passes as text only when it is one of the path's words:
     * a quoted "0.025" stays a string, as everywhere else, and is refused */
    if (words && y->type == Y_SCALAR && !is_null(y) && (is_word || !y->quoted)) {
        if (sim_set(cfg, path, y->text, msg, sizeof msg) != SIM_OK)
            return fail(c, STUDY_EVALUE, y, "%s", msg);
        *word = 1;
        return 0;
    }
    describe(y, what, sizeof what);
    if (!strcmp(path, "input.initial"))
        return fail(c, STUDY_ESCHEMA, y, "expected 'thesis' or 'equilibrium', got %s", what);
    if (words)
        return fail(c, STUDY_ESCHEMA, y, "expected a number or 'matched', got %s", what);
    return fail(c, STUDY_ESCHEMA, y, "expected a number, got %s", what);
}

static int set_base(ld *c, const char *path, const ynode *y)
{
    int word;
    int rc = set_from_node(c, &c->s->base, path, y, &word);
    if (rc)
        return rc;
    if (c->nbase < MAX_BASE) {
        c->base[c->nbase].path = path;
        c->base[c->nbase].at = y;
        c->nbase++;
    }
    return 0;
}

/* A section {KEY: value} whose keys map to "PREFIX.KEY" paths. */
static int parse_section(ld *c, const ynode *y, const char *prefix, const char *const *keys,
                         size_t nkeys)
{
    char hint[64];
    snprintf(hint, sizeof hint, " of %s settings", prefix);
    int rc = want_map(c, y, 1, hint);
    if (rc)
        return rc > 0 ? 0 : rc;
    if ((rc = check_keys(c, y, keys, nkeys)) != 0)
        return rc;
    for (size_t i = 0; i < y->n; i++) {
        const ynode *k = y->kid[2 * i];
        char path[96];
        snprintf(path, sizeof path, "%s.%s", prefix, k->text);
        /* kept for error attribution: the arena copy outlives this frame */
        const char *p = arena_strndup(&c->ar, path, strlen(path));
        if (!p)
            return fail_nomem(c);
        if ((rc = set_base(c, p, y->kid[2 * i + 1])) != 0)
            return rc;
    }
    return 0;
}

static int parse_params(ld *c, const ynode *y)
{
    size_t np;
    const prm_info *t = prm_table(&np);
    const char *names[64];
    size_t nn = 0;
    int rc = want_map(c, y, 1, " of parameters");
    if (rc)
        return rc > 0 ? 0 : rc;
    for (size_t i = 0; i < np && nn < 62; i++)
        names[nn++] = t[i].key;
    size_t nparam = nn;
    for (int m = 0; m < SIM_NMODELS; m++)
        names[nn++] = sim_model_names[m];
    if ((rc = check_keys(c, y, names, nn)) != 0)
        return rc;
    /* both-model keys first, then the per-model sections, whatever the file's
     * order: the more specific setting wins */
    for (int pass = 0; pass < 2; pass++) {
        for (size_t i = 0; i < y->n; i++) {
            const ynode *k = y->kid[2 * i], *v = y->kid[2 * i + 1];
            int model = -1;
            for (int m = 0; m < SIM_NMODELS; m++)
                if (!strcmp(k->text, sim_model_names[m]))
                    model = m;
            if ((model >= 0) != pass)
                continue;
            if (model < 0) {
                char path[96];
                snprintf(path, sizeof path, "params.%s", k->text);
                const char *p = arena_strndup(&c->ar, path, strlen(path));
                if (!p)
                    return fail_nomem(c);
                if ((rc = set_base(c, p, v)) != 0)
                    return rc;
                continue;
            }
            char prefix[32];
            snprintf(prefix, sizeof prefix, "params.%s", sim_model_names[model]);
            if ((rc = parse_section(c, v, prefix, names, nparam)) != 0)
                return rc;
        }
    }
    return 0;
}

/* ---- top-level scalars ----------------------------------------------------- */

static int parse_name(ld *c, const ynode *y)
{
    const char *t;
    int rc = want_text(c, y, &t);
    if (rc)
        return rc;
    if (y->len > MAX_NAME)
        return fail(c, STUDY_EVALUE, y, "longer than %d characters", MAX_NAME);
    for (const char *p = t; *p; p++) {
        int ok = (*p >= 'a' && *p <= 'z') || (*p >= '0' && *p <= '9') || (*p == '-' && p != t);
        if (!ok)
            return fail(c, STUDY_EVALUE, y,
                        "'%.60s' is not a valid name: use a-z, 0-9 and '-' (not first), it names out/NAME/",
                        t);
    }
    c->s->name = xstrdup(t);
    return c->s->name ? 0 : fail_nomem(c);
}

static int parse_title(ld *c, const ynode *y)
{
    const char *t;
    int rc = want_text(c, y, &t);
    if (rc)
        return rc;
    if (y->len > MAX_TITLE)
        return fail(c, STUDY_EVALUE, y, "longer than %d bytes", MAX_TITLE);
    for (const char *p = t; *p; p++)
        if ((unsigned char)*p < 0x20 || *p == 0x7f)
            return fail(c, STUDY_EVALUE, y, "must be one line of text (no control characters)");
    c->s->title = xstrdup(t);
    return c->s->title ? 0 : fail_nomem(c);
}

static int parse_description(ld *c, const ynode *y)
{
    char what[120];
    if (is_null(y))
        return 0;
    if (y->type != Y_SCALAR) {
        describe(y, what, sizeof what);
        return fail(c, STUDY_ESCHEMA, y, "expected a text, got %s", what);
    }
    c->s->description = xstrdup(y->text);
    return c->s->description ? 0 : fail_nomem(c);
}

static int parse_models(ld *c, const ynode *y)
{
    char what[120];
    unsigned mask = 0;
    if (y->type != Y_SEQ) {
        describe(y, what, sizeof what);
        return fail(c, STUDY_ESCHEMA, y, "expected a list of models (complete, reduced), got %s",
                    what);
    }
    if (!y->n)
        return fail(c, STUDY_ESCHEMA, y, "empty list: name at least one model");
    for (size_t i = 0; i < y->n; i++) {
        const ynode *e = y->kid[i];
        int model = -1;
        if (e->type == Y_SCALAR)
            for (int m = 0; m < SIM_NMODELS; m++)
                if (!strcmp(e->text, sim_model_names[m]))
                    model = m;
        if (model < 0) {
            if (e->type == Y_SCALAR && !is_null(e))
                return unknown_key(c, e, sim_model_names, SIM_NMODELS, "model");
            describe(e, what, sizeof what);
            return fail(c, STUDY_ESCHEMA, e, "expected a model name, got %s", what);
        }
        if (mask & SIM_MASK(model))
            return fail(c, STUDY_ESCHEMA, e, "model '%s' listed twice", sim_model_names[model]);
        mask |= SIM_MASK(model);
    }
    c->s->models = mask;
    return 0;
}

/* ---- sweep ----------------------------------------------------------------- */

/* Every value text fits a slot: "%.10g" needs at most 17 bytes, and the only
 * words are matched, thesis and equilibrium.  One block per axis, owned
 * through text[0], instead of a million small strings. */
#define TEXT_SLOT 24

static int axis_alloc(ld *c, study_axis *a, size_t n, size_t k)
{
    a->value = xcalloc(n, sizeof *a->value);
    a->text = xcalloc(n, sizeof *a->text);
    c->vat[k] = xcalloc(n, sizeof *c->vat[k]);
    char *pool = xcalloc(n, TEXT_SLOT);
    if (!a->value || !a->text || !c->vat[k] || !pool) {
        free(pool);
        return fail_nomem(c);
    }
    for (size_t i = 0; i < n; i++)
        a->text[i] = pool + i * TEXT_SLOT;
    a->n = n;
    return 0;
}

static void axis_number_text(study_axis *a, size_t i, double v)
{
    snprintf(a->text[i], TEXT_SLOT, "%.10g", v);
    a->value[i] = v;
}

static int limit_steps(ld *c, const ynode *at, long n)
{
    if (n > STUDY_JOBS_HARD_LIMIT)
        return fail(c, STUDY_ELIMIT, at, "%ld values: more than the hard limit of %ld jobs", n,
                    STUDY_JOBS_HARD_LIMIT);
    if (!c->force && n > c->s->max_jobs)
        return fail(c, STUDY_ELIMIT, at,
                    "%ld values: more than max_jobs (%ld); raise max_jobs or force the run", n,
                    c->s->max_jobs);
    return 0;
}

static int sweep_list(ld *c, size_t k, const ynode *y)
{
    study_axis *a = &c->s->axes[k];
    if (!y->n)
        return fail(c, STUDY_ESCHEMA, y, "empty list: give at least one value");
    int rc = limit_steps(c, y, y->n > (size_t)STUDY_JOBS_HARD_LIMIT ? STUDY_JOBS_HARD_LIMIT + 1 : (long)y->n);
    if (rc || (rc = axis_alloc(c, a, y->n, k)) != 0)
        return rc;
    for (size_t i = 0; i < y->n; i++) {
        const ynode *e = y->kid[i];
        int word;
        c->vat[k][i] = e;
        if ((rc = set_from_node(c, &c->scratch, a->path, e, &word)) != 0)
            return rc;
        if (word) {
            a->value[i] = (double)NAN;
            snprintf(a->text[i], TEXT_SLOT, "%s", e->text);
        } else {
            double v = 0;
            node_number(e, &v);
            axis_number_text(a, i, v);
        }
    }
    return 0;
}

static int sweep_range(ld *c, size_t k, const ynode *y)
{
    static const char *const keys[] = {"from", "to", "steps", "scale"};
    study_axis *a = &c->s->axes[k];
    char msg[256];
    double from, to;
    long steps;
    int logscale = 0, rc;
    size_t nw;

    if (path_words(a->path, &nw) && !strcmp(a->path, "input.initial"))
        return fail(c, STUDY_ESCHEMA, y, "'%s' takes words: give a list, not a range", a->path);
    if ((rc = check_keys(c, y, keys, 4)) != 0)
        return rc;
    const ynode *yf = map_get(y, "from"), *yt = map_get(y, "to"), *ys = map_get(y, "steps"),
                *yc = map_get(y, "scale");
    const char *missing = !yf ? "from" : !yt ? "to" : !ys ? "steps" : NULL;
    if (missing)
        return fail(c, STUDY_ESCHEMA, y, "a range needs '%s' (from, to, steps; scale optional)",
                    missing);
    if ((rc = want_number(c, yf, &from)) || (rc = want_number(c, yt, &to)) ||
        (rc = want_count(c, ys, &steps)))
        return rc;
    if (yc) {
        if (yc->type != Y_SCALAR || is_null(yc)) {
            char what[120];
            describe(yc, what, sizeof what);
            return fail(c, STUDY_ESCHEMA, yc, "expected linear or log, got %s", what);
        }
        if (!strcmp(yc->text, "log"))
            logscale = 1;
        else if (strcmp(yc->text, "linear"))
            return fail(c, STUDY_EVALUE, yc, "must be 'linear' or 'log', got '%.60s'", yc->text);
    }
    /* the endpoints are checked where they are written */
    if (sim_set_number(&c->scratch, a->path, from, msg, sizeof msg) != SIM_OK)
        return fail(c, STUDY_EVALUE, yf, "%s", msg);
    if (sim_set_number(&c->scratch, a->path, to, msg, sizeof msg) != SIM_OK)
        return fail(c, STUDY_EVALUE, yt, "%s", msg);
    if (logscale && !(from > 0))
        return fail(c, STUDY_EVALUE, yf, "scale log needs from > 0, got %g", from);
    if (logscale && !(to > 0))
        return fail(c, STUDY_EVALUE, yt, "scale log needs to > 0, got %g", to);
    if ((rc = limit_steps(c, ys, steps)) != 0)
        return rc;
    size_t n = (size_t)steps;
    if ((rc = axis_alloc(c, a, n, k)) != 0)
        return rc;
    double lf = logscale ? log(from) : from, lt = logscale ? log(to) : to;
    for (size_t i = 0; i < n; i++) {
        double v;
        if (i == 0)
            v = from;
        else if (i == n - 1)
            v = to;
        else {
            v = lf + (double)i * (lt - lf) / (double)(n - 1);
            if (logscale)
                v = exp(v);
        }
        c->vat[k][i] = i == 0 ? yf : i == n - 1 ? yt : y;
        /* inner values can still fail: a range whose width overflows */
        if (sim_set_number(&c->scratch, a->path, v, msg, sizeof msg) != SIM_OK)
            return fail(c, STUDY_EVALUE, y, "value %zu of the range: %s", i + 1, msg);
        axis_number_text(a, i, v);
    }
    return 0;
}

static int sweep_part(ld *c, const ynode *part, int zip)
{
    study *s = c->s;
    int rc = want_map(c, part, 0, " of settings to sweep");
    if (rc)
        return rc;
    if (!part->n)
        return fail(c, STUDY_ESCHEMA, part, "empty mapping: give at least one setting to sweep");
    size_t first_zip = s->nswept;
    for (size_t i = 0; i < part->n; i++) {
        const ynode *k = part->kid[2 * i], *v = part->kid[2 * i + 1];
        if (!sim_path_valid(k->text)) {
            size_t n;
            const char *const *paths = sim_paths(&n);
            return unknown_key(c, k, paths, n, "setting");
        }
        for (size_t j = 0; j < s->nswept; j++)
            if (!strcmp(s->axes[j].path, k->text)) {
                /* grid is read before zip: name the later one in the file */
                const ynode *a = c->axkey[j], *b = k;
                if (a->line > b->line || (a->line == b->line && a->col > b->col))
                    a = k, b = c->axkey[j];
                return fail(c, STUDY_ESCHEMA, b, "'%s' is swept twice (first at %d:%d)", k->text,
                            a->line, a->col);
            }
        size_t ax = s->nswept;
        study_axis *a = &s->axes[ax];
        a->path = xstrdup(k->text);
        if (!a->path)
            return fail_nomem(c);
        a->zip = zip;
        a->line = k->line;
        a->col = k->col;
        c->axkey[ax] = k;
        s->nswept++;
        if (v->type == Y_SEQ)
            rc = sweep_list(c, ax, v);
        else if (v->type == Y_MAP)
            rc = sweep_range(c, ax, v);
        else {
            char what[120];
            describe(v, what, sizeof what);
            rc = fail(c, STUDY_ESCHEMA, v,
                      "expected a list of values or a range {from, to, steps}, got %s", what);
        }
        if (rc)
            return rc;
        if (zip && ax > first_zip && a->n != s->axes[first_zip].n)
            return fail(c, STUDY_ESCHEMA, v, "zip lengths differ (%zu vs %zu of '%s')", a->n,
                        s->axes[first_zip].n, s->axes[first_zip].path);
    }
    return 0;
}

static int parse_sweep(ld *c, const ynode *y)
{
    static const char *const keys[] = {"grid", "zip"};
    study *s = c->s;
    int rc = want_map(c, y, 0, " with grid and/or zip");
    if (rc)
        return rc;
    if ((rc = check_keys(c, y, keys, 2)) != 0)
        return rc;
    const ynode *grid = map_get(y, "grid"), *zip = map_get(y, "zip");
    if (!grid && !zip)
        return fail(c, STUDY_ESCHEMA, y, "a sweep needs 'grid' or 'zip'");
    /* room for every entry: sizes known from the tree */
    size_t n = (grid && grid->type == Y_MAP ? grid->n : 0) + (zip && zip->type == Y_MAP ? zip->n : 0);
    s->axes = xcalloc(n, sizeof *s->axes);
    c->axkey = xcalloc(n, sizeof *c->axkey);
    c->vat = xcalloc(n, sizeof *c->vat);
    if (!s->axes || !c->axkey || !c->vat)
        return fail_nomem(c);
    c->naxcap = n;
    if (grid && (rc = sweep_part(c, grid, 0)) != 0)
        return rc;
    s->ngrid = s->nswept;
    if (zip && (rc = sweep_part(c, zip, 1)) != 0)
        return rc;
    s->swept_paths = xcalloc(s->nswept, sizeof *s->swept_paths);
    if (!s->swept_paths)
        return fail_nomem(c);
    for (size_t k = 0; k < s->nswept; k++)
        s->swept_paths[k] = s->axes[k].path;
    return 0;
}

/* ---- outputs ----------------------------------------------------------------- */

static int copy_opt(ld *c, const ynode *key, const ynode *y, study_opt *o)
{
    o->line = y->line;
    o->col = y->col;
    o->path = xstrdup(y->path);
    if (!o->path)
        return fail_nomem(c);
    if (key && !(o->key = xstrdup(key->text)))
        return fail_nomem(c);
    if (y->type == Y_SCALAR) {
        o->type = STUDY_OPT_SCALAR;
        o->quoted = y->quoted;
        o->text = xstrdup(y->text);
        return o->text ? 0 : fail_nomem(c);
    }
    o->type = y->type == Y_SEQ ? STUDY_OPT_LIST : STUDY_OPT_MAP;
    if (!y->n)
        return 0;
    o->items = xcalloc(y->n, sizeof *o->items);
    if (!o->items)
        return fail_nomem(c);
    o->n = y->n;
    for (size_t i = 0; i < y->n; i++) {
        int rc = y->type == Y_SEQ ? copy_opt(c, NULL, y->kid[i], &o->items[i])
                                  : copy_opt(c, y->kid[2 * i], y->kid[2 * i + 1], &o->items[i]);
        if (rc)
            return rc;
    }
    return 0;
}

static int parse_figure(ld *c, const ynode *y, size_t idx)
{
    study *s = c->s;
    study_figure *f = &s->figures[idx];
    const char *t;
    int rc = want_map(c, y, 0, " describing a figure (kind, name, ...)");
    if (rc)
        return rc;
    f->line = y->line;
    f->col = y->col;
    const ynode *yk = map_get(y, "kind"), *yn = map_get(y, "name"), *yt = map_get(y, "title");
    if (!yk || !yn)
        return fail(c, STUDY_ESCHEMA, y, "a figure needs '%s'", !yk ? "kind" : "name");
    if ((rc = want_text(c, yk, &t)) != 0)
        return rc;
    if (!(f->kind = xstrdup(t)))
        return fail_nomem(c);
    if ((rc = want_text(c, yn, &t)) != 0)
        return rc;
    if (yn->len > MAX_NAME)
        return fail(c, STUDY_EVALUE, yn, "longer than %d characters", MAX_NAME);
    for (const char *p = t; *p; p++)
        if (!(isalnum((unsigned char)*p) || *p == '-' || *p == '_' || (*p == '.' && p != t)))
            return fail(c, STUDY_EVALUE, yn,
                        "'%.60s' is not a valid figure name: use A-Z, a-z, 0-9, '-', '_' and '.' (not first)",
                        t);
    for (size_t j = 0; j < idx; j++)
        if (!strcmp(s->figures[j].name, t))
            return fail(c, STUDY_ESCHEMA, yn, "figure name '%s' used twice (first at %d:%d)", t,
                        s->figures[j].line, s->figures[j].col);
    if (!(f->name = xstrdup(t)))
        return fail_nomem(c);
    if (yt && !is_null(yt)) {
        if ((rc = want_text(c, yt, &t)) != 0)
            return rc;
        if (strlen(t) > 256) /* as the study's title: a figure title is one line */
            return fail(c, STUDY_ESCHEMA, yt, "a figure title is at most 256 bytes, got %zu",
                        strlen(t));
        if (!(f->title = xstrdup(t)))
            return fail_nomem(c);
    }
    size_t nopt = y->n - 2 - (yt ? 1 : 0);
    if (!nopt)
        return 0;
    f->opts = xcalloc(nopt, sizeof *f->opts);
    if (!f->opts)
        return fail_nomem(c);
    f->nopts = nopt;
    size_t j = 0;
    for (size_t i = 0; i < y->n; i++) {
        const ynode *k = y->kid[2 * i];
        if (!strcmp(k->text, "kind") || !strcmp(k->text, "name") || !strcmp(k->text, "title"))
            continue;
        if ((rc = copy_opt(c, k, y->kid[2 * i + 1], &f->opts[j++])) != 0)
            return rc;
    }
    return 0;
}

static int parse_outputs(ld *c, const ynode *y)
{
    static const char *const keys[] = {"trajectories", "figures"};
    study *s = c->s;
    int rc = want_map(c, y, 1, "");
    if (rc)
        return rc > 0 ? 0 : rc;
    if ((rc = check_keys(c, y, keys, 2)) != 0)
        return rc;
    const ynode *tr = map_get(y, "trajectories"), *fig = map_get(y, "figures");
    if (tr && (rc = want_bool(c, tr, &s->trajectories)) != 0)
        return rc;
    if (!fig)
        return 0;
    if (fig->type != Y_SEQ) {
        char what[120];
        describe(fig, what, sizeof what);
        return fail(c, STUDY_ESCHEMA, fig, "expected a list of figures, got %s", what);
    }
    if (!fig->n)
        return fail(c, STUDY_ESCHEMA, fig, "empty list: give at least one figure or leave out 'figures'");
    s->figures = xcalloc(fig->n, sizeof *s->figures);
    if (!s->figures)
        return fail_nomem(c);
    s->nfigures = fig->n;
    for (size_t i = 0; i < fig->n; i++)
        if ((rc = parse_figure(c, fig->kid[i], i)) != 0)
            return rc;
    return 0;
}

/* ---- expansion --------------------------------------------------------------- */

static int is_both_model_param(const char *path)
{
    if (strncmp(path, "params.", 7))
        return 0;
    for (int m = 0; m < SIM_NMODELS; m++) {
        size_t l = strlen(sim_model_names[m]);
        if (!strncmp(path + 7, sim_model_names[m], l) && path[7 + l] == '.')
            return 0;
    }
    return 1;
}

/* Where in msg is path named ('path', or 'KEY' for a parameter path)? */
static const char *mention(const char *msg, const char *path)
{
    char q[MAX_PATH_TEXT + 4];
    snprintf(q, sizeof q, "'%s'", path);
    const char *p = strstr(msg, q);
    if (!p && !strncmp(path, "params.", 7)) {
        const char *key = strrchr(path, '.') + 1;
        snprintf(q, sizeof q, "'%s'", key);
        p = strstr(msg, q);
    }
    return p;
}

/* A job failed sim_config_finalize(): report it at the sweep value or base
 * setting that its message names first. */
static int job_failed(ld *c, size_t j, const size_t *idx, const char *msg)
{
    study *s = c->s;
    const ynode *at = NULL;
    const char *best = NULL;
    for (size_t k = 0; k < s->nswept; k++) {
        const char *p = mention(msg, s->axes[k].path);
        if (p && (!best || p < best)) {
            best = p;
            at = c->vat[k][idx[k]];
        }
    }
    /* no swept value named: the base settings, then */
    const ynode *base_at = NULL;
    for (size_t b = 0; !at && b < c->nbase; b++) {
        const char *p = mention(msg, c->base[b].path);
        if (p && (!base_at || p < best)) {
            best = p;
            base_at = c->base[b].at;
        }
    }
    if (!at)
        at = base_at;
    if (!at && s->nswept)
        at = c->vat[0][idx[0]];
    if (!s->nswept) {
        if (at)
            return fail(c, STUDY_EVALUE, at, "%s", msg);
        return fail_at(c, STUDY_EVALUE, 1, 1, NULL, "%s", msg);
    }
    char vals[160];
    size_t used = 0;
    vals[0] = '\0';
    for (size_t k = 0; k < s->nswept && used < sizeof vals; k++) {
        int n = snprintf(vals + used, sizeof vals - used, "%s%s=%s", k ? ", " : "", s->axes[k].path,
                         s->axes[k].text[idx[k]]);
        if (n < 0)
            break;
        used += (size_t)n;
    }
    return fail(c, STUDY_EVALUE, at, "job %zu of %zu (%s): %s", j + 1, s->njobs, vals, msg);
}

static int apply_axis(ld *c, sim_config *cfg, size_t k, size_t i)
{
    study_axis *a = &c->s->axes[k];
    char msg[256];
    /* NAN marks a word: NaN numbers never get past the checks */
    int rc = isnan(a->value[i]) ? sim_set(cfg, a->path, a->text[i], msg, sizeof msg)
                                : sim_set_number(cfg, a->path, a->value[i], msg, sizeof msg);
    if (rc != SIM_OK) /* checked at parse time: cannot happen, but be safe */
        return fail(c, STUDY_EVALUE, c->vat[k][i], "%s", msg);
    return 0;
}

/* n zero-padded to width digits (width < sizeof id). */
static void job_id(char id[16], size_t n, int width)
{
    char digits[24];
    int len = snprintf(digits, sizeof digits, "%zu", n);
    int pad = width > len ? width - len : 0;
    if (len < 0 || pad + len > 15) {
        pad = 0;
        len = len < 0 ? 0 : len > 15 ? 15 : len;
    }
    memset(id, '0', (size_t)pad);
    memcpy(id + pad, digits, (size_t)len);
    id[pad + len] = '\0';
}

static int expand(ld *c)
{
    study *s = c->s;
    size_t K = s->nswept, G = s->ngrid;
    size_t nj = K > G ? s->axes[G].n : 1;
    size_t *idx = NULL, *order = NULL;
    int rc = 0;
    const ynode *where = c->sweep_node;

    for (size_t g = 0; g < G; g++) {
        if (s->axes[g].n > (size_t)STUDY_JOBS_HARD_LIMIT / nj)
            return fail(c, STUDY_ELIMIT, where, "expands to more than the hard limit of %ld jobs",
                        STUDY_JOBS_HARD_LIMIT);
        nj *= s->axes[g].n;
    }
    if (nj > (size_t)STUDY_JOBS_HARD_LIMIT)
        return fail(c, STUDY_ELIMIT, where, "expands to more than the hard limit of %ld jobs",
                    STUDY_JOBS_HARD_LIMIT);
    if (!c->force && nj > (size_t)s->max_jobs)
        return fail(c, STUDY_ELIMIT, where,
                    "expands to %zu jobs, more than max_jobs (%ld); raise max_jobs or force the run",
                    nj, s->max_jobs);
    size_t per = sizeof(study_job) + K * (sizeof(char *) + sizeof(double));
    if (nj > JOB_TABLE_MAX_BYTES / per)
        return fail(c, STUDY_ELIMIT, where, "%zu jobs of %zu settings need more than %zu MiB", nj,
                    K, JOB_TABLE_MAX_BYTES >> 20);
    s->njobs = nj;
    if (c->count_only)
        return 0;

    s->jobs = xcalloc(nj, sizeof *s->jobs);
    idx = xcalloc(K, sizeof *idx);
    order = xcalloc(K, sizeof *order);
    if (!s->jobs || !idx || !order) {
        rc = fail_nomem(c);
        goto done;
    }
    if (K) {
        char **tb = xcalloc(nj * K, sizeof *tb);
        double *vb = tb ? xcalloc(nj * K, sizeof *vb) : NULL;
        if (!vb) {
            free(tb);
            rc = fail_nomem(c);
            goto done;
        }
        /* job 0 owns the blocks (see study_free()) */
        for (size_t j = 0; j < nj; j++) {
            s->jobs[j].swept_text = tb + j * K;
            s->jobs[j].swept_value = vb + j * K;
        }
    }
    /* both-model parameters first, so that per-model paths win */
    size_t no = 0;
    for (size_t k = 0; k < K; k++)
        if (is_both_model_param(s->axes[k].path))
            order[no++] = k;
    for (size_t k = 0; k < K; k++)
        if (!is_both_model_param(s->axes[k].path))
            order[no++] = k;

    int width = 3;
    for (size_t t = nj; t >= 1000; t /= 10)
        width++;
    for (size_t j = 0; j < nj; j++) {
        study_job *job = &s->jobs[j];
        char msg[256];
        size_t rem = j;
        /* zip fastest, then the grid from last key to first */
        if (K > G) {
            for (size_t k = G; k < K; k++)
                idx[k] = rem % s->axes[G].n;
            rem /= s->axes[G].n;
        }
        for (size_t g = G; g-- > 0;) {
            idx[g] = rem % s->axes[g].n;
            rem /= s->axes[g].n;
        }
        job->index = j;
        job_id(job->id, j + 1, width);
        job->cfg = s->base;
        for (size_t o = 0; o < K; o++)
            if ((rc = apply_axis(c, &job->cfg, order[o], idx[order[o]])) != 0)
                goto done;
        for (size_t k = 0; k < K; k++) {
            job->swept_text[k] = s->axes[k].text[idx[k]];
            job->swept_value[k] = s->axes[k].value[idx[k]];
        }
        if (sim_config_finalize(&job->cfg, msg, sizeof msg) != SIM_OK) {
            rc = job_failed(c, j, idx, msg);
            goto done;
        }
    }
done:
    free(idx);
    free(order);
    return rc;
}

/* ---- the whole study ------------------------------------------------------- */

static int parse_root(ld *c, const ynode *root)
{
    static const char *const keys[] = {"name",   "title",  "description", "models",
                                       "time",   "solver", "params",      "input",
                                       "sweep",  "max_jobs", "outputs"};
    static const char *const time_keys[] = {"end", "dt"};
    static const char *const solver_keys[] = {"rtol", "atol"};
    static const char *const input_keys[] = {"amplitude", "pulse_width", "pulse_onset",
                                             "pulse_ag",  "pulse_ant",   "step_ag",
                                             "step_ant",  "initial"};
    study *s = c->s;
    const ynode *y;
    int rc;

    if (root->type != Y_MAP) {
        char what[120];
        describe(root, what, sizeof what);
        return fail_at(c, STUDY_ESCHEMA, root->line, root->col, NULL,
                       "a study file must be a mapping (name: ..., title: ...), got %s", what);
    }
    if ((rc = check_keys(c, root, keys, sizeof keys / sizeof keys[0])) != 0)
        return rc;
    if (!(y = map_get(root, "name")))
        return fail_at(c, STUDY_ESCHEMA, root->line, root->col, "name", "missing (required)");
    if ((rc = parse_name(c, y)) != 0)
        return rc;
    if (!(y = map_get(root, "title")))
        return fail_at(c, STUDY_ESCHEMA, root->line, root->col, "title", "missing (required)");
    if ((rc = parse_title(c, y)) != 0)
        return rc;
    if ((y = map_get(root, "description")) && (rc = parse_description(c, y)) != 0)
        return rc;
    s->models = SIM_MASK(SIM_COMPLETE) | SIM_MASK(SIM_REDUCED);
    if ((y = map_get(root, "models")) && (rc = parse_models(c, y)) != 0)
        return rc;
    s->max_jobs = STUDY_DEFAULT_MAX_JOBS;
    if ((y = map_get(root, "max_jobs"))) {
        if ((rc = want_count(c, y, &s->max_jobs)) != 0)
            return rc;
        if (s->max_jobs > STUDY_JOBS_HARD_LIMIT)
            return fail(c, STUDY_EVALUE, y, "must be at most %ld (the hard limit)",
                        STUDY_JOBS_HARD_LIMIT);
    }
    sim_config_defaults(&s->base);
    s->base.models = s->models;
    if ((y = map_get(root, "time")) && (rc = parse_section(c, y, "time", time_keys, 2)) != 0)
        return rc;
    if ((y = map_get(root, "solver")) && (rc = parse_section(c, y, "solver", solver_keys, 2)) != 0)
        return rc;
    if ((y = map_get(root, "params")) && (rc = parse_params(c, y)) != 0)
        return rc;
    if ((y = map_get(root, "input")) && (rc = parse_section(c, y, "input", input_keys, 8)) != 0)
        return rc;
    /* sweep values are checked one by one on a scratch copy of the base */
    c->scratch = s->base;
    if ((y = map_get(root, "sweep"))) {
        c->sweep_node = y;
        if ((rc = parse_sweep(c, y)) != 0)
            return rc;
    } else {
        c->sweep_node = root;
    }
    if ((y = map_get(root, "outputs")) && (rc = parse_outputs(c, y)) != 0)
        return rc;
    return expand(c);
}

static int load_text(const char *name, const char *text, size_t len, int force, int count_only,
                     study **out, char *err, size_t errlen)
{
    ld c;
    ynode *root = NULL;
    int rc;

    memset(&c, 0, sizeof c);
    c.file = name ? name : "(study)";
    c.err = err;
    c.errlen = err ? errlen : 0;
    c.force = force;
    c.count_only = count_only;
    c.last_line = c.last_col = 1;
    if (err && errlen)
        err[0] = '\0';
    if (out)
        *out = NULL;
    if (!out || (!text && len))
        return fail_at(&c, STUDY_EIO, 0, 0, NULL, "no study given");
    if (len > (size_t)STUDY_MAX_FILE_BYTES)
        return fail_at(&c, STUDY_ELIMIT, 0, 0, NULL, "larger than %ld bytes", STUDY_MAX_FILE_BYTES);

    c.s = xcalloc(1, sizeof *c.s);
    if (!c.s) {
        rc = fail_nomem(&c);
        goto done;
    }
    if (!(c.s->path = xstrdup(c.file))) {
        rc = fail_nomem(&c);
        goto done;
    }
    if ((rc = check_text(&c, (const unsigned char *)text, len)) != 0)
        goto done;
    if ((rc = build_tree(&c, text, len, &root)) != 0)
        goto done;
    rc = parse_root(&c, root);
done:
    if (c.fyp)
        fy_parser_destroy(c.fyp);
    if (c.diag)
        fy_diag_destroy(c.diag);
    arena_free(&c.ar);
    if (c.vat)
        for (size_t k = 0; k < c.naxcap; k++)
            free(c.vat[k]);
    free(c.vat);
    free(c.axkey);
    if (rc) {
        study_free(c.s);
        return rc;
    }
    *out = c.s;
    return 0;
}

int study_load_string(const char *name, const char *text, size_t len, int force, study **out,
                      char *err, size_t errlen)
{
    return load_text(name, text, len, force, 0, out, err, errlen);
}

static int load_file(const char *path, int force, int count_only, study **out, char *err,
                     size_t errlen)
{
    char *buf = NULL;
    size_t len = 0, cap = 0;
    int rc;
    if (out)
        *out = NULL;
    if (!path) {
        study_errorf(err, errlen, "(study)", 0, 0, NULL, "no file given");
        return STUDY_EIO;
    }
    FILE *f = fopen(path, "rb");
    if (!f) {
        study_errorf(err, errlen, path, 0, 0, NULL, "cannot read: %s", strerror(errno));
        return STUDY_EIO;
    }
    for (;;) {
        if (len == cap) {
            if (cap >= (size_t)STUDY_MAX_FILE_BYTES) {
                study_errorf(err, errlen, path, 0, 0, NULL, "larger than %ld bytes",
                             STUDY_MAX_FILE_BYTES);
                rc = STUDY_ELIMIT;
                goto done;
            }
            size_t ncap = cap ? 2 * cap : 8192;
            char *nb = xrealloc(buf, ncap);
            if (!nb) {
                study_errorf(err, errlen, path, 0, 0, NULL, "out of memory");
                rc = STUDY_ENOMEM;
                goto done;
            }
            buf = nb;
            cap = ncap;
        }
        size_t got = fread(buf + len, 1, cap - len, f);
        len += got;
        if (got == 0)
            break;
    }
    if (ferror(f)) {
        study_errorf(err, errlen, path, 0, 0, NULL, "cannot read: %s", strerror(errno));
        rc = STUDY_EIO;
        goto done;
    }
    rc = load_text(path, buf, len, force, count_only, out, err, errlen);
done:
    fclose(f);
    free(buf);
    return rc;
}

int study_load(const char *path, int force, study **out, char *err, size_t errlen)
{
    return load_file(path, force, 0, out, err, errlen);
}

static void opt_free(study_opt *o)
{
    free(o->key);
    free(o->path);
    free(o->text);
    for (size_t i = 0; i < o->n; i++)
        opt_free(&o->items[i]);
    free(o->items);
}

void study_free(study *s)
{
    if (!s)
        return;
    free(s->name);
    free(s->title);
    free(s->description);
    free(s->path);
    if (s->axes)
        for (size_t k = 0; k < s->nswept; k++) {
            free(s->axes[k].path);
            free(s->axes[k].value);
            if (s->axes[k].text && s->axes[k].n)
                free(s->axes[k].text[0]); /* the block of all the texts */
            free(s->axes[k].text);
        }
    free(s->axes);
    free(s->swept_paths);
    if (s->jobs) {
        free(s->jobs[0].swept_text);
        free(s->jobs[0].swept_value);
    }
    free(s->jobs);
    if (s->figures)
        for (size_t i = 0; i < s->nfigures; i++) {
            study_figure *f = &s->figures[i];
            free(f->kind);
            free(f->name);
            free(f->title);
            for (size_t j = 0; j < f->nopts; j++)
                opt_free(&f->opts[j]);
            free(f->opts);
        }
    free(s->figures);
    free(s);
}

const char *study_strerror(int code)
{
    switch (code) {
    case STUDY_OK: return "ok";
    case STUDY_EIO: return "cannot read the study file";
    case STUDY_ESYNTAX: return "YAML syntax error";
    case STUDY_ESCHEMA: return "invalid study (key, type or structure)";
    case STUDY_EVALUE: return "value out of range";
    case STUDY_ELIMIT: return "too many jobs or too large";
    case STUDY_ENOMEM: return "out of memory";
    default: return "unknown error";
    }
}

const study_opt *study_opt_find(const study_opt *items, size_t n, const char *key)
{
    for (size_t i = 0; items && key && i < n; i++)
        if (items[i].key && !strcmp(items[i].key, key))
            return &items[i];
    return NULL;
}

const study_opt *study_figure_opt(const study_figure *f, const char *key)
{
    return f ? study_opt_find(f->opts, f->nopts, key) : NULL;
}

/* ---- listing --------------------------------------------------------------- */

static int cmp_names(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

int study_list(const char *dir, FILE *out)
{
    DIR *d = opendir(dir);
    char **names = NULL;
    size_t n = 0, cap = 0;
    int rc = 0, broken = 0;
    struct dirent *e;

    if (!d)
        return STUDY_EIO;
    while ((e = readdir(d))) {
        size_t l = strlen(e->d_name);
        if (l < 6 || e->d_name[0] == '.' || strcmp(e->d_name + l - 5, ".yaml"))
            continue;
        /* a FIFO or device would block or never end: regular files only */
        struct stat st;
        if (fstatat(dirfd(d), e->d_name, &st, 0) != 0 || !S_ISREG(st.st_mode))
            continue;
        if (n == cap) {
            size_t ncap = cap ? 2 * cap : 16;
            char **nn = xrealloc(names, ncap * sizeof *nn);
            if (!nn) {
                rc = STUDY_ENOMEM;
                goto done;
            }
            names = nn;
            cap = ncap;
        }
        if (!(names[n] = xstrdup(e->d_name))) {
            rc = STUDY_ENOMEM;
            goto done;
        }
        n++;
    }
    if (n)
        qsort(names, n, sizeof *names, cmp_names);
    for (size_t i = 0; i < n; i++) {
        size_t plen = strlen(dir) + strlen(names[i]) + 2;
        char *path = xmalloc(plen);
        char err[512];
        study *s = NULL;
        if (!path) {
            rc = STUDY_ENOMEM;
            goto done;
        }
        snprintf(path, plen, "%s/%s", dir, names[i]);
        int r = load_file(path, 0, 0, &s, err, sizeof err);
        if (r == STUDY_ELIMIT) {
            /* listable all the same: it runs when forced */
            char err2[512];
            if (load_file(path, 1, 1, &s, err2, sizeof err2) == 0) {
                fprintf(out, "%-16s  %s  (%zu jobs: more than max_jobs %ld, needs force)\n", s->name,
                        s->title, s->njobs, s->max_jobs);
                study_free(s);
                s = NULL;
                free(path);
                continue;
            }
        }
        if (r == 0)
            fprintf(out, "%-16s  %s\n", s->name, s->title); /* a column for the titles */
        else {
            fprintf(out, "%-16s  error: %s\n", names[i], err);
            broken++;
        }
        study_free(s);
        free(path);
    }
    rc = broken;
done:
    closedir(d);
    for (size_t i = 0; i < n; i++)
        free(names[i]);
    free(names);
    return rc;
}
