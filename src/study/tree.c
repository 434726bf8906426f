/* tree.c - the YAML tree: study text -> libfyaml events -> ynodes.
 *
 * The libfyaml event stream is turned into a small tree of our own (ynode)
 * that keeps every node's line and column and its dotted key path (the
 * document API of libfyaml 0.7 exposes no positions for collections);
 * aliases, tags, duplicate keys and NUL bytes are refused here, and bytes
 * that are not printable UTF-8 before libfyaml sees them.  The tree lives in
 * an arena freed in one go.  This file also holds what every stage uses:
 * the allocation fault switch and the messages (FILE:LINE:COL: key 'K': ...). */
#include "study/study_impl.h"

#include <libfyaml.h>

#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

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

void *sp_malloc(size_t n)
{
    if (alloc_fails())
        return NULL;
    return malloc(n ? n : 1);
}

void *sp_calloc(size_t n, size_t size)
{
    if (size && n > SIZE_MAX / size)
        return NULL;
    if (alloc_fails())
        return NULL;
    return calloc(n ? n : 1, size ? size : 1);
}

void *sp_realloc(void *p, size_t n)
{
    if (alloc_fails())
        return NULL;
    return realloc(p, n ? n : 1);
}

static char *sp_strndup(const char *s, size_t n)
{
    char *d = sp_malloc(n + 1);
    if (d) {
        memcpy(d, s, n);
        d[n] = '\0';
    }
    return d;
}

char *sp_strdup(const char *s)
{
    return sp_strndup(s, strlen(s));
}

/* ---- arena for the tree ---------------------------------------------------- */

struct sp_chunk {
    sp_chunk *next;
    size_t used, cap;
};
#define CHUNK_HDR ((sizeof(sp_chunk) + 15) & ~(size_t)15)
#define CHUNK_SIZE ((size_t)16384)

void *sp_arena_alloc(sp_arena *a, size_t n)
{
    if (n > SIZE_MAX - 32)
        return NULL;
    n = (n + 15) & ~(size_t)15;
    sp_chunk *h = a->head;
    if (!h || h->cap - h->used < n) {
        /* big requests get a chunk of their own, behind the current one, so
         * that the current chunk's free space is not lost */
        size_t cap = n > CHUNK_SIZE / 4 ? n : CHUNK_SIZE;
        sp_chunk *c = sp_malloc(CHUNK_HDR + cap);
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

void sp_arena_free(sp_arena *a)
{
    sp_chunk *c = a->head;
    while (c) {
        sp_chunk *next = c->next;
        free(c);
        c = next;
    }
    a->head = NULL;
}

char *sp_arena_strndup(sp_arena *a, const char *s, size_t n)
{
    char *d = sp_arena_alloc(a, n + 1);
    if (d) {
        memcpy(d, s, n);
        d[n] = '\0';
    }
    return d;
}

/* ---- sets of names: duplicate checks in O(log n) a name ------------------- */

/* An AVL tree: a mapping may hold hundreds of thousands of keys, and a
 * hostile file must not make the check quadratic (or hash-collision prone). */
struct sp_keynode {
    const char *text;
    size_t len;
    const void *item;
    sp_keynode *kid[2]; /* less, greater */
    int height;
};

static int key_cmp(const char *a, size_t al, const char *b, size_t bl)
{
    int d = memcmp(a, b, al < bl ? al : bl);
    return d ? d : (al > bl) - (al < bl);
}

static int key_height(const sp_keynode *n)
{
    return n ? n->height : 0;
}

static void key_fix(sp_keynode *n)
{
    int l = key_height(n->kid[0]), r = key_height(n->kid[1]);
    n->height = 1 + (l > r ? l : r);
}

/* dir 1: the left kid comes up (a right rotation); dir 0: the right one. */
static sp_keynode *key_rotate(sp_keynode *n, int dir)
{
    sp_keynode *k = n->kid[!dir];
    if (!k) /* never, when called by key_balance(): the taller side */
        return n;
    n->kid[!dir] = k->kid[dir];
    k->kid[dir] = n;
    key_fix(n);
    key_fix(k);
    return k;
}

static sp_keynode *key_balance(sp_keynode *n)
{
    key_fix(n);
    int b = key_height(n->kid[0]) - key_height(n->kid[1]);
    if (b > 1) {
        if (key_height(n->kid[0]->kid[0]) < key_height(n->kid[0]->kid[1]))
            n->kid[0] = key_rotate(n->kid[0], 0);
        return key_rotate(n, 1);
    }
    if (b < -1) {
        if (key_height(n->kid[1]->kid[1]) < key_height(n->kid[1]->kid[0]))
            n->kid[1] = key_rotate(n->kid[1], 1);
        return key_rotate(n, 0);
    }
    return n;
}

static sp_keynode *key_insert(sp_keynode *n, sp_keynode *add, const void **first)
{
    if (!n)
        return add;
    int d = key_cmp(add->text, add->len, n->text, n->len);
    if (!d) {
        *first = n->item;
        return n;
    }
    n->kid[d > 0] = key_insert(n->kid[d > 0], add, first);
    return *first ? n : key_balance(n);
}

int sp_keyset_add(sp_ctx *c, sp_keyset *set, const char *text, size_t len, const void *item,
                  const void **first)
{
    sp_keynode *add = sp_arena_alloc(&c->ar, sizeof *add);
    *first = NULL;
    if (!add)
        return -1;
    add->text = text;
    add->len = len;
    add->item = item;
    add->height = 1;
    set->root = key_insert(set->root, add, first);
    return 0;
}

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

int sp_fail_at(sp_ctx *c, int code, int line, int col, const char *key, const char *fmt, ...)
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

int sp_fail(sp_ctx *c, int code, const ynode *y, const char *fmt, ...)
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

int sp_fail_nomem(sp_ctx *c)
{
    return sp_fail_at(c, STUDY_ENOMEM, 0, 0, NULL, "out of memory");
}

/* ---- building the tree from libfyaml events -------------------------------- */

static int syntax_error(sp_ctx *c)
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
        return sp_fail_at(c, STUDY_ESYNTAX, e->line > 0 ? e->line : c->last_line,
                          e->column > 0 ? e->column : 1, NULL, "syntax error: %s", msg);
    }
    return sp_fail_at(c, STUDY_ESYNTAX, c->last_line, c->last_col, NULL, "syntax error");
}

static int next_event(sp_ctx *c, struct fy_event **ev)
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

static const char *path_join(sp_ctx *c, const char *parent, const char *key, size_t klen)
{
    char buf[MAX_PATH_TEXT + 1];
    int n = (int)(klen > MAX_PATH_TEXT ? MAX_PATH_TEXT : klen);
    if (*parent)
        snprintf(buf, sizeof buf, "%s.%.*s", parent, n, key);
    else
        snprintf(buf, sizeof buf, "%.*s", n, key);
    return sp_arena_strndup(&c->ar, buf, strlen(buf));
}

static const char *path_index(sp_ctx *c, const char *parent, size_t i)
{
    char buf[MAX_PATH_TEXT + 1];
    snprintf(buf, sizeof buf, "%s[%zu]", parent, i);
    return sp_arena_strndup(&c->ar, buf, strlen(buf));
}

const char *sp_kind_name(int type)
{
    return type == Y_SEQ ? "a list" : type == Y_MAP ? "a mapping" : "a scalar";
}

/* Append child to a growing array. */
static int push_kid(ynode ***kids, size_t *n, size_t *cap, ynode *y)
{
    if (*n == *cap) {
        size_t ncap = *cap ? 2 * *cap : 8;
        ynode **k = sp_realloc(*kids, ncap * sizeof *k);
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
 * with many escapes (a run of 38 single quotes, say). */
static int scalar_text(sp_ctx *c, struct fy_token *tok, char **out, size_t *len)
{
    struct fy_token_iter *it = fy_token_iter_create(tok);
    const struct fy_iter_chunk *ch = NULL;
    char *buf = NULL;
    size_t n = 0, cap = 0;
    int e = 0;

    *out = NULL;
    *len = 0;
    if (!it)
        return sp_fail_nomem(c);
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
            char *nb = sp_realloc(buf, ncap);
            if (!nb) {
                free(buf);
                fy_token_iter_destroy(it);
                return sp_fail_nomem(c);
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
        return sp_fail_at(c, STUDY_ESYNTAX, c->last_line, c->last_col, NULL,
                          "syntax error: unreadable scalar");
    }
    *out = buf;
    *len = n;
    return 0;
}

static int build_node(sp_ctx *c, struct fy_event *ev, const char *path, int depth, ynode **out);

/* The text of scalar y from its event. */
static int read_scalar(sp_ctx *c, struct fy_event *ev, ynode *y)
{
    size_t len = 0;
    char *t = NULL;
    int rc = scalar_text(c, ev->scalar.value, &t, &len);
    if (rc)
        return rc;
    /* a quoted "\0" would cut the C strings everything after relies on */
    if (len && memchr(t, '\0', len)) {
        free(t);
        return sp_fail_at(c, STUDY_ESCHEMA, y->line, y->col, y->path, "contains a NUL character");
    }
    y->text = sp_arena_strndup(&c->ar, t ? t : "", len);
    free(t);
    if (!y->text)
        return sp_fail_nomem(c);
    y->len = len;
    y->quoted = fy_token_scalar_style(ev->scalar.value) != FYSS_PLAIN;
    return 0;
}

/* The items of list or mapping y, up to its end event. */
static int read_items(sp_ctx *c, ynode *y, int depth)
{
    struct fy_event *ev = NULL;
    ynode **kids = NULL;
    size_t nk = 0, capk = 0;
    sp_keyset keyset = {NULL}; /* a mapping's keys so far */
    int rc = 0;

    for (;;) {
        if ((rc = next_event(c, &ev)) != 0)
            goto done;
        if (ev->type == FYET_SEQUENCE_END || ev->type == FYET_MAPPING_END)
            break;
        ynode *k = NULL, *v = NULL;
        if (y->type == Y_SEQ) {
            const char *ipath = path_index(c, y->path, nk);
            if (!ipath) {
                rc = sp_fail_nomem(c);
                goto done;
            }
            rc = build_node(c, ev, ipath, depth + 1, &v);
            ev = NULL;
            if (rc)
                goto done;
            if (push_kid(&kids, &nk, &capk, v)) {
                rc = sp_fail_nomem(c);
                goto done;
            }
            continue;
        }
        /* a mapping: the key, then its value */
        rc = build_node(c, ev, y->path, depth + 1, &k);
        ev = NULL;
        if (rc)
            goto done;
        if (k->type != Y_SCALAR) {
            rc = sp_fail(c, STUDY_ESCHEMA, k, "a key must be a name, not %s", sp_kind_name(k->type));
            goto done;
        }
        const char *vpath = path_join(c, y->path, k->text, k->len);
        if (!vpath) {
            rc = sp_fail_nomem(c);
            goto done;
        }
        k->path = vpath;
        /* checked as each key arrives, so that nothing after a duplicate
         * is read (its errors would come first otherwise) */
        const void *first = NULL;
        if (sp_keyset_add(c, &keyset, k->text, k->len, k, &first)) {
            rc = sp_fail_nomem(c);
            goto done;
        }
        if (first) {
            const ynode *f = first;
            rc = sp_fail(c, STUDY_ESCHEMA, k, "duplicate key (first at %d:%d)", f->line, f->col);
            goto done;
        }
        if ((rc = next_event(c, &ev)) != 0)
            goto done;
        rc = build_node(c, ev, vpath, depth + 1, &v);
        ev = NULL;
        if (rc)
            goto done;
        if (push_kid(&kids, &nk, &capk, k) || push_kid(&kids, &nk, &capk, v)) {
            rc = sp_fail_nomem(c);
            goto done;
        }
    }
    /* the growing array was malloc'ed: the node keeps an arena copy */
    y->n = y->type == Y_MAP ? nk / 2 : nk;
    if (nk) {
        y->kid = sp_arena_alloc(&c->ar, nk * sizeof *y->kid);
        if (!y->kid) {
            rc = sp_fail_nomem(c);
            goto done;
        }
        memcpy(y->kid, kids, nk * sizeof *y->kid);
    }
done:
    if (ev)
        fy_parser_event_free(c->fyp, ev);
    free(kids);
    return rc;
}

/* Build the node that starts with ev (consumed) at path. */
static int build_node(sp_ctx *c, struct fy_event *ev, const char *path, int depth, ynode **out)
{
    int rc = 0;
    ynode *y = NULL;
    const struct fy_mark *m = fy_event_start_mark(ev);
    int line = m && m->line >= 0 ? m->line + 1 : c->last_line;
    int col = m && m->column >= 0 ? m->column + 1 : c->last_col;
    struct fy_token *tag = NULL;
    int type;

    *out = NULL;
    /* what the event starts; an alias would make the tree a graph */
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
        rc = sp_fail_at(c, STUDY_ESYNTAX, line, col, path, "YAML aliases (*name) are not supported");
        goto done;
    default:
        rc = sp_fail_at(c, STUDY_ESYNTAX, line, col, path, "syntax error: unexpected YAML event");
        goto done;
    }
    if (type == Y_SCALAR) {
        /* libfyaml marks a quoted scalar after its opening quote: point at
         * the quote, where the value is written */
        enum fy_scalar_style st = fy_token_scalar_style(ev->scalar.value);
        if ((st == FYSS_SINGLE_QUOTED || st == FYSS_DOUBLE_QUOTED) && col > 1)
            col--;
    }
    /* refused before anything is allocated: tags, and a depth that would
     * let a hostile file recurse without bound */
    if (tag) {
        rc = sp_fail_at(c, STUDY_ESYNTAX, line, col, path, "YAML tags (!tag) are not supported");
        goto done;
    }
    if (depth > MAX_DEPTH) {
        rc = sp_fail_at(c, STUDY_ESCHEMA, line, col, path, "nested too deeply (more than %d levels)",
                        MAX_DEPTH);
        goto done;
    }
    y = sp_arena_alloc(&c->ar, sizeof *y);
    if (!y) {
        rc = sp_fail_nomem(c);
        goto done;
    }
    y->type = type;
    y->line = line;
    y->col = col;
    y->path = path;
    if (type == Y_SCALAR) {
        rc = read_scalar(c, ev, y);
    } else {
        /* the start event is done with: the items bring their own */
        fy_parser_event_free(c->fyp, ev);
        ev = NULL;
        rc = read_items(c, y, depth);
    }
done:
    if (ev)
        fy_parser_event_free(c->fyp, ev);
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
 * some invalid UTF-8 inside a directive ("%\xff"). */
static int check_text(sp_ctx *c, const unsigned char *t, size_t len)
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
            return sp_fail_at(c, STUDY_ESYNTAX, line, col, NULL, "not valid UTF-8 (byte 0x%02x)", b);
        }
        if (n > len - i)
            return sp_fail_at(c, STUDY_ESYNTAX, line, col, NULL, "not valid UTF-8 (truncated character)");
        for (size_t k = 1; k < n; k++) {
            if ((t[i + k] & 0xc0) != 0x80)
                return sp_fail_at(c, STUDY_ESYNTAX, line, col, NULL, "not valid UTF-8 (byte 0x%02x)", b);
            cp = cp << 6 | (t[i + k] & 0x3f);
        }
        /* overlong forms, surrogates, beyond U+10FFFF */
        if ((n == 3 && cp < 0x800) || (n == 4 && (cp < 0x10000 || cp > 0x10ffff)) ||
            (cp >= 0xd800 && cp <= 0xdfff))
            return sp_fail_at(c, STUDY_ESYNTAX, line, col, NULL, "not valid UTF-8 (bad sequence)");
        int printable = cp == 0x09 || cp == 0x0a || cp == 0x0d || (cp >= 0x20 && cp <= 0x7e) ||
                        cp == 0x85 || (cp >= 0xa0 && cp <= 0xfffd && cp != 0xfffe) || cp >= 0x10000;
        if (!printable)
            return sp_fail_at(c, STUDY_ESYNTAX, line, col, NULL,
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
static int build_tree(sp_ctx *c, const char *text, size_t len, ynode **root)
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
        return sp_fail_nomem(c);
    fy_diag_set_collect_errors(c->diag, true);
    memset(&pc, 0, sizeof pc);
    pc.flags = FYPCF_QUIET | FYPCF_COLLECT_DIAG | FYPCF_JSON_NONE;
    pc.diag = c->diag;
    c->fyp = fy_parser_create(&pc);
    if (!c->fyp)
        return sp_fail_nomem(c);
    /* libfyaml wants a non-NULL pointer even for empty input */
    if (fy_parser_set_string(c->fyp, len ? text : "", len) != 0)
        return sp_fail_nomem(c);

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
        rc = sp_fail_at(c, STUDY_ESCHEMA, 1, 1, NULL, "empty study file");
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
        rc = sp_fail_at(c, STUDY_ESYNTAX, c->last_line, c->last_col, NULL,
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

int sp_tree_build(sp_ctx *c, const char *text, size_t len, ynode **root)
{
    int rc = check_text(c, (const unsigned char *)text, len);
    if (!rc)
        rc = build_tree(c, text, len, root);
    /* the tree holds copies of everything it needs, in the arena */
    if (c->fyp)
        fy_parser_destroy(c->fyp);
    if (c->diag)
        fy_diag_destroy(c->diag);
    c->fyp = NULL;
    c->diag = NULL;
    return rc;
}

