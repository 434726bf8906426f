/* report.c - static HTML pages of finished studies (see report.h). */
#include "out/report.h"

#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <sys/stat.h>

#include <libfyaml.h>

#include "plant/equil.h"
#include "plant/params.h"
#include "util/util.h"

/* ---- small helpers ------------------------------------------------------ */

static char *slurp(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    char *buf = NULL;
    size_t n = 0, cap = 0;
    if (!f)
        return NULL;
    for (;;) {
        if (n + 4096 + 1 > cap) {
            size_t nc = cap ? cap * 2 : 16384;
            char *q = realloc(buf, nc);
            if (!q) {
                free(buf);
                fclose(f);
                return NULL;
            }
            buf = q;
            cap = nc;
        }
        size_t k = fread(buf + n, 1, cap - n - 1, f);
        n += k;
        if (k == 0)
            break;
    }
    fclose(f);
    buf[n] = 0;
    if (len)
        *len = n;
    return buf;
}

/* n bytes of s into HTML text or an attribute value */
static void escn(FILE *f, const char *s, size_t n)
{
    for (const char *e = s + n; s && s < e; s++)
        switch (*s) {
        case '<': fputs("&lt;", f); break;
        case '>': fputs("&gt;", f); break;
        case '&': fputs("&amp;", f); break;
        case '"': fputs("&quot;", f); break;
        case '\'': fputs("&#39;", f); break;
        default: fputc(*s, f);
        }
}

static void esc(FILE *f, const char *s)
{
    if (s)
        escn(f, s, strlen(s));
}

/* RFC 3986 unreserved characters: the only ones a path segment keeps as is. */
static int unreserved(unsigned char c)
{
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
           c == '-' || c == '.' || c == '_' || c == '~';
}

/* A file or directory name as one path segment of an href or src: every
 * byte but the unreserved ones as %XX, so '#', '?', '%' and ':' are data,
 * not URL syntax.  first: the segment starts the URL; a name that needed
 * encoding then gets "./" before it, so it can never read as a scheme
 * (javascript:), and a plain name is written as it is. */
static void url_seg(FILE *f, const char *name, int first)
{
    const unsigned char *s = (const unsigned char *)name;
    size_t plain = 0;
    while (s[plain] && unreserved(s[plain]))
        plain++;
    if (first && s[plain])
        fputs("./", f);
    for (; *s; s++)
        if (unreserved(*s))
            fputc(*s, f);
        else
            fprintf(f, "%%%02X", *s);
}

/* ---- study.json, read through libfyaml ----------------------------------- */

/* Called for every scalar of the document, in document order, with its
 * dotted path ("jobs[0].models.complete.params.r"): a string (str, is_str 1;
 * true, false and null arrive as the strings "true", "false" and ""), or a
 * number (num, is_str 0).  Returns 0, or -1 to stop (out of memory). */
typedef int (*json_fn)(void *user, const char *path, const char *str, double num, int is_str);

/* A path buffer that grows: keys of any length. */
typedef struct jpath {
    char *s;
    size_t len, cap;
} jpath;

static int jpath_put(jpath *p, size_t at, const char *sep, const char *txt, size_t n)
{
    size_t need = at + strlen(sep) + n + 1;
    if (need > p->cap) {
        size_t nc = p->cap ? p->cap : 256;
        while (nc < need)
            nc *= 2;
        char *q = realloc(p->s, nc);
        if (!q)
            return -1;
        p->s = q;
        p->cap = nc;
    }
    p->len = at;
    memcpy(p->s + p->len, sep, strlen(sep));
    p->len += strlen(sep);
    memcpy(p->s + p->len, txt, n);
    p->len += n;
    p->s[p->len] = 0;
    return 0;
}

/* A scalar's text as a C string in buf (valid until its next use); control characters other than tab and the
 * line ends become '?' (they have no place in HTML, and the runner writes
 * them as \u escapes, which the reader before libfyaml showed as '?'). */
static const char *json_text(struct fy_token *tok, jpath *buf)
{
    size_t n;
    const char *t = fy_token_get_text(tok, &n);
    if (!t || jpath_put(buf, 0, "", t, n) < 0)
        return NULL;
    for (size_t i = 0; i < n; i++) {
        unsigned char c = (unsigned char)t[i];
        if (c < 0x20 && c != '\t' && c != '\n' && c != '\r')
            buf->s[i] = '?';
    }
    return buf->s;
}

static void diag_sink(struct fy_diag *diag, void *user, const char *buf, size_t len)
{
    (void)diag, (void)user, (void)buf, (void)len;
}

/* One frame per open mapping or sequence. */
typedef struct jframe {
    int map;     /* 1 mapping, 0 sequence */
    int want_key; /* mapping: the next event is a key */
    long index;  /* sequence: the next element's index */
    size_t base; /* path length of the container itself */
} jframe;

enum { JSON_MAX_DEPTH = 64 };

/* Walk the JSON text with libfyaml's event parser and call fn for each
 * scalar.  Events, not a document: a document of a large study.json takes
 * about 50 times the file in memory, the events take none, and the scalars
 * met before a damaged part are delivered as they were read.  Content after
 * the first value is ignored.  Returns 0, or -1 when the text is not JSON
 * (empty, damaged, deeper than 64 levels) or memory runs out; fn has then
 * been called for what came before. */
static int json_walk(const char *text, json_fn fn, void *user)
{
    struct fy_diag_cfg dc;
    struct fy_parse_cfg pc;
    struct fy_diag *diag = NULL;
    struct fy_parser *fyp = NULL;
    struct fy_event *ev = NULL;
    jframe st[JSON_MAX_DEPTH];
    int depth = 0, rc = -1;
    jpath p = {0}, txt = {0}; /* the path, and a scalar's text */

    /* the library must never write to stderr: a damaged study.json is said
     * once, on the page */
    fy_diag_cfg_default(&dc);
    dc.fp = NULL;
    dc.output_fn = diag_sink;
    dc.level = FYET_ERROR;
    dc.colorize = false;
    memset(&pc, 0, sizeof pc);
    pc.flags = FYPCF_QUIET | FYPCF_JSON_FORCE;
    if (!(diag = fy_diag_create(&dc)))
        goto done;
    pc.diag = diag;
    if (!(fyp = fy_parser_create(&pc)) || fy_parser_set_string(fyp, text, strlen(text)) != 0 ||
        jpath_put(&p, 0, "", "", 0) < 0)
        goto done;
    while ((ev = fy_parser_parse(fyp))) {
        enum fy_event_type ty = ev->type;
        jframe *top = depth ? &st[depth - 1] : NULL;
        int done_value = 0; /* a whole value ended with this event */
        if (ty == FYET_STREAM_START || ty == FYET_DOCUMENT_START) {
            ;
        } else if (top && top->map && top->want_key) {
            /* a key (always a string in JSON), or the end of the mapping */
            if (ty == FYET_MAPPING_END) {
                depth--;
                done_value = 1;
            } else {
                const char *key =
                    ty == FYET_SCALAR && fy_token_scalar_style(ev->scalar.value) == FYSS_DOUBLE_QUOTED
                        ? json_text(ev->scalar.value, &txt)
                        : NULL;
                if (!key || jpath_put(&p, top->base, top->base ? "." : "", key, strlen(key)) < 0)
                    goto done;
                top->want_key = 0;
            }
        } else if (top && !top->map && ty == FYET_SEQUENCE_END) {
            depth--;
            done_value = 1;
        } else {
            /* a value: name its place, then a scalar or a new container */
            if (depth + 1 > JSON_MAX_DEPTH)
                goto done;
            if (top && !top->map) {
                char ix[32];
                int n = snprintf(ix, sizeof ix, "[%ld]", top->index++);
                if (jpath_put(&p, top->base, "", ix, (size_t)n) < 0)
                    goto done;
            }
            if (ty == FYET_SCALAR) {
                struct fy_token *tok = ev->scalar.value;
                const char *s = json_text(tok, &txt);
                int r = -1;
                if (s && fy_token_scalar_style(tok) == FYSS_DOUBLE_QUOTED) {
                    r = fn(user, p.s, s, NAN, 1);
                } else if (s && fy_token_scalar_style(tok) == FYSS_PLAIN) {
                    /* JSON mode lets only numbers and the three literals through */
                    char *end;
                    double v = strtod(s, &end);
                    if (!strcmp(s, "true") || !strcmp(s, "false"))
                        r = fn(user, p.s, s, NAN, 1);
                    else if (!strcmp(s, "null"))
                        r = fn(user, p.s, "", NAN, 1);
                    else if (end != s && !*end)
                        r = fn(user, p.s, NULL, v, 0);
                }
                if (r < 0)
                    goto done;
                done_value = 1;
            } else if (ty == FYET_MAPPING_START || ty == FYET_SEQUENCE_START) {
                st[depth++] = (jframe){ty == FYET_MAPPING_START, ty == FYET_MAPPING_START, 0,
                                       p.len};
            } else {
                goto done; /* an alias, or the end before any value */
            }
        }
        fy_parser_event_free(fyp, ev);
        ev = NULL;
        if (done_value) {
            if (!depth) { /* the first value is complete */
                rc = 0;
                break;
            }
            top = &st[depth - 1];
            p.s[p.len = top->base] = 0;
            top->want_key = top->map;
        }
    }
done:
    if (ev)
        fy_parser_event_free(fyp, ev);
    if (fyp)
        fy_parser_destroy(fyp);
    if (diag)
        fy_diag_destroy(diag);
    free(p.s);
    free(txt.s);
    return rc;
}

/* What a page needs from study.json.  Strings are malloc'ed, NULL when
 * study.json does not have them; info_free() releases them. */
typedef struct jinput { /* one scalar of jobs[0].input */
    char *key, *str; /* str NULL: a number */
    double num;
} jinput;

typedef struct info {
    char *title, *description, *source, *version, *commit, *started, *host;
    char *notes; /* the study's notes text (report.h), NULL when study.json has none */
    double wall, cpu;
    long njobs, ok, failed, workers;
    int have_params;
    char *model0; /* the first model entry of jobs[0] with a numeric parameter */
    prm_values prm;
    jinput *input; /* the first job's input, for the notes */
    size_t ninput;
} info;

static void info_free(info *in)
{
    char **s[] = {&in->title, &in->description, &in->source, &in->version, &in->commit,
                  &in->started, &in->host, &in->notes, &in->model0};
    for (size_t i = 0; i < sizeof s / sizeof s[0]; i++) {
        free(*s[i]);
        *s[i] = NULL;
    }
    for (size_t i = 0; i < in->ninput; i++) {
        free(in->input[i].key);
        free(in->input[i].str);
    }
    free(in->input);
    in->input = NULL;
    in->ninput = 0;
}

/* Keep jobs[0].input.KEY (a scalar directly under input). */
static int add_input(info *in, const char *key, const char *str, double num)
{
    jinput *q = realloc(in->input, (in->ninput + 1) * sizeof *q);
    if (!q)
        return -1;
    in->input = q;
    jinput *e = &q[in->ninput];
    *e = (jinput){strdup(key), str ? strdup(str) : NULL, num};
    if (!e->key || (str && !e->str)) {
        free(e->key);
        free(e->str);
        return -1;
    }
    in->ninput++;
    return 0;
}

/* s, or "" for a string study.json did not have */
static const char *str_of(const char *s)
{
    return s ? s : "";
}

static int set_str(char **dst, const char *src, size_t n)
{
    char *s = strndup(src, n);
    if (!s)
        return -1;
    free(*dst);
    *dst = s;
    return 0;
}

static int on_json(void *user, const char *path, const char *str, double num, int is_str)
{
    info *in = user;
    struct { const char *key; char **dst; } strs[] = {
        {"title", &in->title}, {"description", &in->description}, {"source", &in->source},
        {"engine_version", &in->version}, {"git_commit", &in->commit},
        {"started", &in->started}, {"host", &in->host}, {"notes", &in->notes}};
    for (size_t i = 0; i < sizeof strs / sizeof strs[0]; i++)
        if (is_str && !strcmp(path, strs[i].key))
            return set_str(strs[i].dst, str, strlen(str));
    if (!strncmp(path, "jobs[0].input.", 14) && !strpbrk(path + 14, ".[") &&
        add_input(in, path + 14, is_str ? str : NULL, num) < 0)
        return -1;
    if (is_str)
        return 0;
    if (!strcmp(path, "wall_seconds")) in->wall = num;
    else if (!strcmp(path, "njobs")) in->njobs = (long)num;
    else if (!strcmp(path, "ok")) in->ok = (long)num;
    else if (!strcmp(path, "failed")) in->failed = (long)num;
    else if (!strcmp(path, "workers")) in->workers = (long)num;
    const char *tail = strrchr(path, '.');
    if (tail && !strcmp(tail, ".cpu_seconds") && isfinite(num))
        in->cpu += num;
    /* jobs[0].models.MODEL.params.KEY of the first model met */
    if (!strncmp(path, "jobs[0].models.", 15)) {
        const char *m = path + 15, *dot = strchr(m, '.');
        if (dot && !strncmp(dot, ".params.", 8)) {
            size_t ml = (size_t)(dot - m);
            if (!in->model0 && set_str(&in->model0, m, ml) < 0)
                return -1;
            if (strlen(in->model0) == ml && !strncmp(in->model0, m, ml) && isfinite(num)) {
                char e[256];
                if (prm_set(&in->prm, dot + 8, num, e, sizeof e) == 0)
                    in->have_params = 1;
            }
        }
    }
    return 0;
}

/* Fill in from study.json at path: 0, or -1 when the file is missing or not
 * JSON (what was read before the damage is kept, the rest stays unset). */
static int read_info(const char *path, info *in)
{
    char *text = slurp(path, NULL);
    memset(in, 0, sizeof *in);
    in->wall = in->cpu = NAN;
    in->njobs = in->ok = in->failed = in->workers = -1;
    prm_defaults(&in->prm);
    if (!text)
        return -1;
    int rc = json_walk(text, on_json, in);
    free(text);
    if (in->have_params) {
        char e[256];
        if (prm_finalize(&in->prm, e, sizeof e) < 0)
            in->have_params = 0;
    }
    return rc;
}

/* ---- CSV ---------------------------------------------------------------- */

typedef struct csv {
    size_t nrows, ncols; /* rows include the header */
    char ***cell;
} csv;

static void csv_free(csv *t)
{
    for (size_t r = 0; r < t->nrows; r++) {
        for (size_t k = 0; t->cell[r] && t->cell[r][k]; k++)
            free(t->cell[r][k]);
        free(t->cell[r]);
    }
    free(t->cell);
    memset(t, 0, sizeof *t);
}

/* Parse RFC-4180-ish CSV (quoted fields with "" escapes). */
static int csv_read(const char *path, csv *t)
{
    char *text = slurp(path, NULL), *p;
    size_t cap = 0;
    memset(t, 0, sizeof *t);
    if (!text)
        return REP_EIO;
    for (p = text; *p;) {
        char **row = NULL;
        size_t nf = 0, fcap = 0;
        for (;;) {
            /* measure the field first, so its buffer is the field's size,
             * not the rest of the file's (memory linear in the file) */
            const char *end = p;
            if (*end == '"') {
                for (end++; *end && !(*end == '"' && end[1] != '"'); end++)
                    if (*end == '"')
                        end++;
                if (*end == '"')
                    end++;
            }
            while (*end && *end != ',' && *end != '\n' && *end != '\r')
                end++;
            char *fld = malloc((size_t)(end - p) + 1);
            size_t n = 0;
            if (!fld)
                goto oom;
            if (*p == '"') {
                p++;
                while (*p && !(*p == '"' && p[1] != '"')) {
                    if (*p == '"')
                        p++;
                    fld[n++] = *p++;
                }
                if (*p == '"')
                    p++;
            }
            while (*p && *p != ',' && *p != '\n' && *p != '\r')
                fld[n++] = *p++;
            fld[n] = 0;
            if (nf + 2 > fcap) {
                fcap = fcap ? fcap * 2 : 32;
                char **q = realloc(row, fcap * sizeof *q);
                if (!q) {
                    free(fld);
                    goto oom;
                }
                row = q;
            }
            row[nf++] = fld;
            row[nf] = NULL;
            if (*p == ',') {
                p++;
                continue;
            }
            break;
        }
        while (*p == '\r' || *p == '\n')
            p++;
        if (t->nrows + 1 > cap) {
            cap = cap ? cap * 2 : 64;
            char ***q = realloc(t->cell, cap * sizeof *q);
            if (!q) {
                for (size_t k = 0; k < nf; k++)
                    free(row[k]);
                free(row);
                goto oom;
            }
            t->cell = q;
        }
        t->cell[t->nrows++] = row;
        if (nf > t->ncols)
            t->ncols = nf;
        continue;
    oom:
        free(text);
        csv_free(t);
        return REP_ENOMEM;
    }
    free(text);
    return 0;
}

/* A number rounded for reading: 4 significant digits; other text as is. */
static void cell_out(FILE *f, const char *s)
{
    char *end;
    double v = strtod(s, &end);
    if (*s && !*end && end != s && isfinite(v) && strspn(s, "0123456789") != strlen(s)) {
        char b[64];
        if (v != 0 && (fabs(v) < 1e-3 || fabs(v) >= 1e6))
            snprintf(b, sizeof b, "%.3e", v);
        else
            snprintf(b, sizeof b, "%.4g", v);
        fputs(b, f);
    } else
        esc(f, s);
}

/* ---- notes: the study's prose, its numbers filled from the run ----------- */

/* What the placeholders of a study's notes read (grammar in report.h). */
typedef struct nctx {
    const info *in;
    const csv *t;      /* summary.csv; nrows 0 when missing */
    const char *where; /* study.json's path, for the warnings */
} nctx;

typedef struct nfmt {
    double scale; /* ms: 1000 */
    int prec;
    char conv; /* 'g' significant digits, 'f' decimals */
} nfmt;

enum { NOTE_MAX_ARGS = 6, NOTE_MAX_CONDS = 8 };

/* FORMAT: comma-separated "ms", "Nf", "Ng"; 0 or -1. */
static int parse_fmt(char *s, nfmt *fm)
{
    char *save = NULL;
    *fm = (nfmt){1, 3, 'g'};
    for (char *tok = s ? strtok_r(s, ",", &save) : NULL; tok; tok = strtok_r(NULL, ",", &save)) {
        char *end;
        long n = strtol(tok, &end, 10);
        if (!strcmp(tok, "ms"))
            fm->scale = 1000;
        else if (end != tok && n >= 0 && n <= 12 && (*end == 'f' || *end == 'g') && !end[1])
            fm->prec = (int)n, fm->conv = *end;
        else
            return -1;
    }
    return 0;
}

static void fmt_num(char *out, size_t len, double v, const nfmt *fm)
{
    snprintf(out, len, fm->conv == 'f' ? "%.*f" : "%.*g", fm->prec, v * fm->scale);
    if (out[0] == '-' && strspn(out + 1, "0.") == strlen(out + 1))
        memmove(out, out + 1, strlen(out)); /* no "-0" from a tiny negative */
}

/* The whole of s is a finite number. */
static int num_of(const char *s, double *v)
{
    char *end;
    if (!*s)
        return 0;
    *v = strtod(s, &end);
    return !*end && isfinite(*v);
}

/* Row r's cell in column k, "" past the row's end. */
static const char *cell(const csv *t, size_t r, long k)
{
    for (long i = 0; i <= k; i++)
        if (!t->cell[r][i])
            return "";
    return t->cell[r][k];
}

static long column(const csv *t, const char *name)
{
    for (long k = 0; t->nrows && t->cell[0][k]; k++)
        if (!strcmp(t->cell[0][k], name))
            return k;
    return -1;
}

/* A FILTER, COL=TEXT or COL!=TEXT joined by ','; TEXT equal as text or as numbers. */
typedef struct nfilter {
    long col[NOTE_MAX_CONDS];
    const char *val[NOTE_MAX_CONDS];
    int neg[NOTE_MAX_CONDS], n;
} nfilter;

static int parse_filter(const csv *t, char *s, nfilter *fl, char *why, size_t len)
{
    char *save = NULL;
    fl->n = 0;
    for (char *tok = s ? strtok_r(s, ",", &save) : NULL; tok; tok = strtok_r(NULL, ",", &save)) {
        char *eq = strchr(tok, '=');
        if (!eq || eq == tok || fl->n == NOTE_MAX_CONDS) {
            snprintf(why, len, "bad filter '%s' (COL=VALUE or COL!=VALUE, at most %d)", tok,
                     NOTE_MAX_CONDS);
            return -1;
        }
        int neg = eq[-1] == '!';
        eq[-neg] = 0;
        if ((fl->col[fl->n] = column(t, tok)) < 0) {
            snprintf(why, len, "no column '%s' in summary.csv", tok);
            return -1;
        }
        fl->val[fl->n] = eq + 1;
        fl->neg[fl->n++] = neg;
    }
    return 0;
}

static int row_matches(const csv *t, size_t r, const nfilter *fl)
{
    for (int i = 0; i < fl->n; i++) {
        const char *c = cell(t, r, fl->col[i]);
        double a, b;
        int eq = !strcmp(c, fl->val[i]) || (num_of(c, &a) && num_of(fl->val[i], &b) && a == b);
        if (eq == fl->neg[i])
            return 0;
    }
    return 1;
}

/* The columns named by arg[0..ncol-1] and the filter in arg[ncol] (optional). */
static int select_cols(const nctx *c, char **arg, int narg, int ncol, long *k, nfilter *fl,
                       char *why, size_t len)
{
    if (!c->t->nrows) {
        snprintf(why, len, "summary.csv is missing or unreadable");
        return -1;
    }
    for (int i = 0; i < ncol; i++)
        if ((k[i] = column(c->t, arg[i])) < 0) {
            snprintf(why, len, "no column '%s' in summary.csv", arg[i]);
            return -1;
        }
    return parse_filter(c->t, narg > ncol ? arg[ncol] : NULL, fl, why, len);
}

/* Every kind fills out (len bytes) and returns 0, or writes why it cannot
 * into out and returns -1. */
typedef int (*nkind_fn)(const nctx *c, const char *kind, char **arg, int narg, const nfmt *fm,
                        char *out, size_t len);

/* max:COL[:FILTER], min:COL[:FILTER] */
static int nk_extreme(const nctx *c, const char *kind, char **arg, int narg, const nfmt *fm,
                      char *out, size_t len)
{
    long k;
    nfilter fl;
    double best = NAN, v;
    if (select_cols(c, arg, narg, 1, &k, &fl, out, len) < 0)
        return -1;
    for (size_t r = 1; r < c->t->nrows; r++)
        if (row_matches(c->t, r, &fl) && num_of(cell(c->t, r, k), &v) &&
            (isnan(best) || (kind[1] == 'a' ? v > best : v < best)))
            best = v;
    if (isnan(best)) {
        snprintf(out, len, "no number in column '%s' of the rows that match", arg[0]);
        return -1;
    }
    fmt_num(out, len, best, fm);
    return 0;
}

/* value:COL[:FILTER]: what every matching row shows (formatted), or missing */
static int nk_value(const nctx *c, const char *kind, char **arg, int narg, const nfmt *fm,
                    char *out, size_t len)
{
    long k;
    nfilter fl;
    char one[128];
    int n = 0;
    (void)kind;
    if (select_cols(c, arg, narg, 1, &k, &fl, out, len) < 0)
        return -1;
    for (size_t r = 1; r < c->t->nrows; r++) {
        if (!row_matches(c->t, r, &fl))
            continue;
        const char *s = cell(c->t, r, k);
        double v;
        if (num_of(s, &v))
            fmt_num(one, sizeof one, v, fm);
        else
            snprintf(one, sizeof one, "%s", s);
        if (n++ && strcmp(one, out)) {
            char first[128];
            snprintf(first, sizeof first, "%s", out);
            snprintf(out, len, "the rows that match differ ('%s', '%s')", first, one);
            return -1;
        }
        snprintf(out, len, "%s", one);
    }
    if (!n) {
        snprintf(out, len, "no row matches");
        return -1;
    }
    if (!*out) {
        snprintf(out, len, "column '%s' is empty in the rows that match", arg[0]);
        return -1;
    }
    return 0;
}

/* reach:X:Y:FRACTION[:FILTER]: the smallest X at which Y reaches FRACTION
 * of its largest value over the matching rows */
static int nk_reach(const nctx *c, const char *kind, char **arg, int narg, const nfmt *fm,
                    char *out, size_t len)
{
    long k[2];
    nfilter fl;
    double frac, ymax = NAN, best = NAN, x, y;
    (void)kind;
    if (!num_of(arg[2], &frac) || frac <= 0 || frac > 1) {
        snprintf(out, len, "FRACTION '%s' is not a number in (0, 1]", arg[2]);
        return -1;
    }
    char *filt[NOTE_MAX_ARGS] = {arg[0], arg[1], narg > 3 ? arg[3] : NULL};
    if (select_cols(c, filt, narg > 3 ? 3 : 2, 2, k, &fl, out, len) < 0)
        return -1;
    for (int pass = 0; pass < 2; pass++)
        for (size_t r = 1; r < c->t->nrows; r++)
            if (row_matches(c->t, r, &fl) && num_of(cell(c->t, r, k[0]), &x) &&
                num_of(cell(c->t, r, k[1]), &y)) {
                if (!pass && (isnan(ymax) || y > ymax))
                    ymax = y;
                if (pass && y >= frac * ymax && (isnan(best) || x < best))
                    best = x;
            }
    if (isnan(best)) {
        snprintf(out, len, "no row with numbers in '%s' and '%s' matches", arg[0], arg[1]);
        return -1;
    }
    fmt_num(out, len, best, fm);
    return 0;
}

/* Kinds that read the first job's parameters need study.json to have them. */
static int need_params(const nctx *c, char *out, size_t len)
{
    if (c->in->have_params)
        return 0;
    snprintf(out, len, "study.json has no parameters of a first job");
    return -1;
}

/* param:KEY, as the Parameters table shows it */
static int nk_param(const nctx *c, const char *kind, char **arg, int narg, const nfmt *fm,
                    char *out, size_t len)
{
    const prm_info *pi = prm_find(arg[0]);
    (void)kind, (void)narg;
    if (need_params(c, out, len) < 0)
        return -1;
    if (!pi) {
        snprintf(out, len, "no parameter '%s'", arg[0]);
        return -1;
    }
    double v = prm_get(&c->in->prm, pi);
    if (!strcmp(pi->key, "Bg_reduced") && !c->in->prm.bg_reduced_set)
        v = c->in->prm.Bg_red_eff;
    fmt_num(out, len, v, fm);
    return 0;
}

/* input:KEY of the first job (jobs[0].input.KEY); the last one wins */
static int nk_input(const nctx *c, const char *kind, char **arg, int narg, const nfmt *fm,
                    char *out, size_t len)
{
    (void)kind, (void)narg;
    for (size_t i = c->in->ninput; i-- > 0;) {
        const jinput *e = &c->in->input[i];
        if (strcmp(e->key, arg[0]))
            continue;
        if (e->str && !*e->str) {
            snprintf(out, len, "jobs[0].input.%s is null", arg[0]);
            return -1;
        }
        if (e->str)
            snprintf(out, len, "%s", e->str);
        else
            fmt_num(out, len, e->num, fm);
        return 0;
    }
    snprintf(out, len, "study.json has no jobs[0].input.%s", arg[0]);
    return -1;
}

/* relation:PREFIX:printed|derived|residual, a row of the derived relations */
static int nk_relation(const nctx *c, const char *kind, char **arg, int narg, const nfmt *fm,
                       char *out, size_t len)
{
    prm_residual res[16];
    int nres = prm_residuals(&c->in->prm, res, 16), hit = -1;
    (void)kind, (void)narg;
    if (need_params(c, out, len) < 0)
        return -1;
    for (int i = 0; i < nres; i++)
        if (!strncmp(res[i].relation, arg[0], strlen(arg[0]))) {
            if (hit >= 0) {
                snprintf(out, len, "more than one relation starts with '%s'", arg[0]);
                return -1;
            }
            hit = i;
        }
    if (hit < 0) {
        snprintf(out, len, "no relation starts with '%s'", arg[0]);
        return -1;
    }
    const prm_residual *r = &res[hit];
    if (!strcmp(arg[1], "printed"))
        fmt_num(out, len, r->printed, fm);
    else if (!strcmp(arg[1], "derived"))
        fmt_num(out, len, r->derived, fm);
    else if (!strcmp(arg[1], "residual"))
        fmt_num(out, len, r->residual, fm);
    else {
        snprintf(out, len, "'%s' is not printed, derived or residual", arg[1]);
        return -1;
    }
    return 0;
}

/* rest:A1:A2, the globe's rest position (deg) with those activations */
static int nk_rest(const nctx *c, const char *kind, char **arg, int narg, const nfmt *fm,
                   char *out, size_t len)
{
    double a1, a2, theta;
    (void)kind, (void)narg;
    if (need_params(c, out, len) < 0)
        return -1;
    if (!num_of(arg[0], &a1) || !num_of(arg[1], &a2) || a1 < 0 || a1 > 1 || a2 < 0 || a2 > 1) {
        snprintf(out, len, "activations must be numbers in [0, 1]");
        return -1;
    }
    if (eq_rest(&c->in->prm, a1, a2, &theta) != EQ_OK) {
        snprintf(out, len, "no rest position with these activations");
        return -1;
    }
    fmt_num(out, len, theta, fm);
    return 0;
}

/* The placeholder kinds: a new one is a row and its function. */
static const struct nkind {
    const char *name;
    int min, max; /* arguments after the kind */
    nkind_fn fn;
} nkinds[] = {
    {"max", 1, 2, nk_extreme},   {"min", 1, 2, nk_extreme},  {"value", 1, 2, nk_value},
    {"reach", 3, 4, nk_reach},   {"param", 1, 1, nk_param},  {"input", 1, 1, nk_input},
    {"relation", 2, 2, nk_relation}, {"rest", 2, 2, nk_rest},
};

/* One placeholder's text (between the braces, n bytes) into the page: its
 * value, or "[?text]" marked and a warning on stderr. */
static void placeholder(FILE *f, const nctx *c, const char *spec, size_t n)
{
    char buf[512], out[512], *arg[NOTE_MAX_ARGS + 1];
    int narg = 0, rc = -1;
    nfmt fm;
    if (n >= sizeof buf) {
        snprintf(out, sizeof out, "too long");
        goto shown;
    }
    memcpy(buf, spec, n);
    buf[n] = 0;
    char *bar = strchr(buf, '|');
    if (bar)
        *bar++ = 0;
    if (parse_fmt(bar, &fm) < 0) {
        snprintf(out, sizeof out, "bad format '%s' (ms, Nf, Ng, comma-separated)", bar);
        goto shown;
    }
    /* KIND:ARG:...: the kind, then its arguments */
    for (char *p = buf; p && narg <= NOTE_MAX_ARGS; narg++) {
        arg[narg] = p;
        if ((p = strchr(p, ':')))
            *p++ = 0;
    }
    for (size_t i = 0; i < sizeof nkinds / sizeof nkinds[0]; i++) {
        const struct nkind *k = &nkinds[i];
        if (strcmp(arg[0], k->name))
            continue;
        if (narg - 1 < k->min || narg - 1 > k->max) {
            snprintf(out, sizeof out, "%s takes %d to %d arguments", k->name, k->min, k->max);
            goto shown;
        }
        rc = k->fn(c, k->name, arg + 1, narg - 1, &fm, out, sizeof out);
        goto shown;
    }
    snprintf(out, sizeof out, "unknown kind '%s' (max, min, value, reach, param, input, "
                              "relation, rest)", arg[0]);
shown:
    if (rc == 0) {
        esc(f, out);
        return;
    }
    fprintf(stderr, "saccade: report: %s: notes: {%.*s}: %s\n", c->where, (int)n, spec, out);
    fputs("<span class=\"fail\">[?", f);
    escn(f, spec, n);
    fputs("]</span>", f);
}

/* Is there a closing '*' (not escaped) after s? */
static int star_closes(const char *s)
{
    for (; *s; s++)
        if (*s == '\\' && s[1])
            s++;
        else if (*s == '*')
            return 1;
    return 0;
}

/* One paragraph: HTML escaped, *emphasis*, placeholders, \ escapes. */
static void note_para(FILE *f, const char *s, const nctx *c)
{
    int em = 0;
    fputs("<p class=\"note\">", f);
    for (; *s; s++) {
        if (*s == '\\' && s[1] && strchr("\\{}*", s[1])) {
            escn(f, ++s, 1);
        } else if (*s == '{') {
            const char *e = strchr(s + 1, '}');
            if (!e) {
                fprintf(stderr, "saccade: report: %s: notes: '{%s': no closing '}'\n", c->where,
                        s + 1);
                fputs("<span class=\"fail\">[?", f);
                esc(f, s + 1);
                fputs("]</span>", f);
                break;
            }
            placeholder(f, c, s + 1, (size_t)(e - s - 1));
            s = e;
        } else if (*s == '*' && (em || star_closes(s + 1))) {
            fputs(em ? "</em>" : "<em>", f);
            em = !em;
        } else {
            escn(f, s, 1);
        }
    }
    fputs("</p>\n", f);
}

/* The notes text: paragraphs split at blank lines, the lines of one joined
 * by a space.  Returns 0, or -1 when out of memory. */
static int render_notes(FILE *f, const char *text, const nctx *c)
{
    char *para = malloc(strlen(text) + 1);
    size_t n = 0;
    if (!para)
        return -1;
    for (const char *p = text;;) {
        const char *eol = strchr(p, '\n');
        size_t l = eol ? (size_t)(eol - p) : strlen(p);
        size_t a = 0, b = l;
        while (a < b && strchr(" \t\r", p[a]))
            a++;
        while (b > a && strchr(" \t\r", p[b - 1]))
            b--;
        if (a < b) { /* a line of the paragraph */
            if (n)
                para[n++] = ' ';
            memcpy(para + n, p + a, b - a);
            n += b - a;
        }
        if ((a == b || !eol) && n) { /* a blank line or the end closes it */
            para[n] = 0;
            note_para(f, para, c);
            n = 0;
        }
        if (!eol)
            break;
        p = eol + 1;
    }
    free(para);
    return 0;
}

/* One line per failed run count: the gaps in the tables and plots. */
static void failed_note(FILE *f, const info *in)
{
    if (in->failed > 0)
        fprintf(f, "<p class=\"note fail\">%ld run(s) failed; they are the empty rows of the "
                   "summary and the gaps in the metric plots (see study.json for the messages).</p>\n",
                in->failed);
}

/* ---- the pages ---------------------------------------------------------- */

static const char css[] =
    "body{font:15px/1.45 -apple-system,'DejaVu Sans',Helvetica,Arial,sans-serif;color:#222;"
    "max-width:1180px;margin:0 auto;padding:1em 1.5em;background:#fff}"
    "h1{font-size:1.6em;margin:.3em 0}h2{font-size:1.25em;margin-top:1.6em;border-bottom:1px "
    "solid #ddd;padding-bottom:.2em}h3{font-size:1.05em}"
    "figure{margin:1em 0;break-inside:avoid;page-break-inside:avoid}"
    "figure img{max-width:100%;height:auto;border:1px solid #eee}"
    "figcaption{font-size:.9em;color:#555}"
    "table{border-collapse:collapse;font-size:.85em;margin:.5em 0}"
    "th,td{border:1px solid #ddd;padding:2px 6px;text-align:right;white-space:nowrap}"
    "th{background:#f4f4f4}td.l,th.l{text-align:left}"
    ".scroll{overflow-x:auto;max-width:100%}"
    ".note{background:#fff8e5;border-left:4px solid #e69f00;padding:.4em .8em;margin:.5em 0}"
    ".fail{color:#b00}.muted{color:#777}"
    "nav a{margin-right:1em}"
    ".grid{display:grid;grid-template-columns:repeat(auto-fill,minmax(330px,1fr));gap:0 1.2em}"
    ".grid figure{margin:.5em 0}"
    "@media print{body{max-width:none;font-size:11pt}nav{display:none}.scroll{overflow:visible}"
    "h2{break-after:avoid}figure img{max-width:100%;border:none}a{color:inherit;"
    "text-decoration:none}}";

static void head(FILE *f, const char *title)
{
    fputs("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n"
          "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>", f);
    esc(f, title);
    fprintf(f, "</title>\n<style>%s</style></head><body>\n", css);
}

/* Sorted names in dir ending with ext; caller frees. */
static char **list_dir(const char *dir, const char *ext, size_t *n)
{
    DIR *d = opendir(dir);
    char **v = NULL;
    size_t cap = 0;
    struct dirent *e;
    *n = 0;
    if (!d)
        return NULL;
    while ((e = readdir(d))) {
        size_t l = strlen(e->d_name), le = strlen(ext);
        if (e->d_name[0] == '.' || l <= le || strcmp(e->d_name + l - le, ext))
            continue;
        if (*n + 1 > cap) {
            cap = cap ? cap * 2 : 16;
            char **q = realloc(v, cap * sizeof *q);
            if (!q)
                break;
            v = q;
        }
        if (!(v[*n] = strdup(e->d_name)))
            break;
        (*n)++;
    }
    closedir(d);
    if (v)
        qsort(v, *n, sizeof *v, ut_cmp_str);
    return v;
}

static void free_list(char **v, size_t n)
{
    for (size_t i = 0; i < n; i++)
        free(v[i]);
    free(v);
}

/* LEGACY: the notes per study as they were typed in, shown while study.json
 * has no "notes" (the runner does not write them yet).  Their text, with the
 * numbers as placeholders, is in notes-draft.yaml for the study files; once
 * the runner writes "notes", delete this function and its call in
 * notes_section(). */
static void notes(FILE *f, const char *name, const info *in)
{
    fputs("<h2>Notes</h2>\n", f);
    failed_note(f, in);
    if (!strcmp(name, "saccades"))
        fputs("<p class=\"note\">As the thesis says (chapter 6), the reduced model is over-damped: "
              "without muscle mass and muscle viscosity its globe viscosity is raised "
              "(Bg_reduced = Bg + 2 Bpm, convention 4), so its phase portrait is flatter and its "
              "peak velocity lower than the complete model's. The 10 deg runs use the 22 ms pulse "
              "of convention 6 (Clark's 20-25 ms); they end slightly short of the target and drift "
              "on (a glissade), which the matched width would remove. The 25 deg runs use the "
              "matched width.</p>\n"
              "<p class=\"note\">Peak velocity is the same for 10 and 25 deg: the pulse height is "
              "fixed at 1 and the velocity peaks before either pulse ends, so a larger saccade is "
              "only a longer one (the thesis notes the unrealistic flatness of the 25 deg phase "
              "portrait).</p>\n", f);
    else if (!strcmp(name, "main-sequence"))
        fputs("<p class=\"note\">Peak velocity saturates for amplitudes above about 10 deg (about "
              "474 deg/s complete, 406 deg/s reduced), whereas the empirical main sequence keeps "
              "rising towards 600-700 deg/s: the agonist pulse height is fixed at 1, and the peak "
              "is reached before the pulse ends, so the amplitude is set by the pulse width alone. "
              "Durations therefore grow faster than linearly and exceed the empirical lines above "
              "about 25 deg, and skewness falls well below 0.45 once the pulse is long.</p>\n"
              "<p class=\"note\">With Table 4.1 the plant cannot hold much more than about "
              "36.5 deg with step_ag &le; 1: there are no step levels beyond that. The reduced "
              "model stops short of its static target above about 34 deg (its antagonist, on "
              "the passive branch below a = c, leaves out a Fmax Fl, and it creeps for longer "
              "than the run), so no pulse width lands it there: the sweep stops at 33 deg, "
              "short of the 40 deg the study was asked to reach. A run whose matched width is "
              "not found is reported as failed (a gap in the plots).</p>\n", f);
    else if (!strcmp(name, "glissade"))
        fputs("<p class=\"note\">Pulse-width errors change the amplitude with almost the same peak "
              "velocity; pulse-height errors change the peak velocity markedly. This is the "
              "thesis's conclusion for figure 6.4: glissadic overshoot with normal peak velocity "
              "points to a pulse-width error. Heights above 1 (positive height errors) are "
              "deliberate.</p>\n", f);
    else if (!strcmp(name, "mass-viscosity"))
        fputs("<p class=\"note\">The reduced model has no muscle mass, so M leaves it unchanged; "
              "Bpm reaches it only through Bg_reduced = Bg + 2 Bpm. Sensitivity coefficients are "
              "d ln(metric)/d ln(parameter) by centred differences on the (non-uniform) sweep, "
              "one-sided at its ends; where a metric is 0 (no overshoot for larger Bpm) no "
              "coefficient exists and the line stops.</p>\n", f);
    else if (!strcmp(name, "muscle-curves"))
        fputs("<p class=\"note\">The curves are computed from Table 4.1 directly. With the printed "
              "values Fpe(lmp) is 2.31 gt, not the 3 gt the thesis states, and the initial active "
              "force is 15.67 gt, not 17 gt (see the residuals below); the table is kept as "
              "printed.</p>\n", f);
    else if (!strcmp(name, "activation"))
        fputs("<p class=\"note\">Activation follows innervation with tau_act = 9 ms during the "
              "pulse and tau_deact = 5.4 ms after it (convention 1, Enderle &amp; Zhou 2010; the "
              "thesis gives no values). The initial activation 0.17 is the thesis's a0, which is "
              "not exactly at rest (convention 5).</p>\n", f);
    else
        fputs("<p class=\"muted\">No notes for this study.</p>\n", f);
}

/* The Notes section: the failed runs, then the study's notes. */
static int notes_section(FILE *f, const char *sname, const info *in, const csv *t,
                         const char *where)
{
    if (!in->notes) { /* LEGACY: delete with notes() once the runner writes "notes" */
        notes(f, sname, in);
        return 0;
    }
    int blank = !in->notes || strspn(in->notes, " \t\r\n") == strlen(in->notes);
    if (blank && in->failed <= 0)
        return 0; /* nothing to say, no section */
    fputs("<h2>Notes</h2>\n", f);
    failed_note(f, in);
    nctx c = {in, t, where};
    return blank ? 0 : render_notes(f, in->notes, &c);
}

/* Title, the study's name and description, and whether study.json was read. */
static void page_top(FILE *f, const char *sname, const char *title, const info *in, int have_json)
{
    head(f, title);
    fputs("<nav><a href=\"../report.html\">&larr; all studies</a></nav>\n<h1>", f);
    esc(f, title);
    fputs("</h1>\n<p class=\"muted\">Study <code>", f);
    esc(f, sname);
    fputs("</code></p>\n", f);
    if (in->description && *in->description) {
        fputs("<p>", f);
        esc(f, in->description);
        fputs("</p>\n", f);
    }
    if (!have_json)
        fputs("<p class=\"note fail\">study.json is missing or unreadable: no provenance.</p>\n", f);
}

/* Every PNG of figures/ in name order, then links to the CSV tables there. */
static void page_figures(FILE *f, const char *dir)
{
    char figdir[4200];
    size_t npng = 0, ncsv = 0;
    snprintf(figdir, sizeof figdir, "%s/figures", dir);
    char **png = list_dir(figdir, ".png", &npng), **csvs = list_dir(figdir, ".csv", &ncsv);
    fputs("<h2>Figures</h2>\n", f);
    if (!npng)
        fputs("<p class=\"muted\">No figures.</p>\n", f);
    for (size_t i = 0; i < npng; i++) {
        fputs("<figure><img src=\"figures/", f);
        url_seg(f, png[i], 0);
        fputs("\" alt=\"", f);
        esc(f, png[i]);
        fputs("\" loading=\"lazy\"><figcaption>", f);
        esc(f, png[i]);
        fputs("</figcaption></figure>\n", f);
    }
    if (ncsv) {
        fputs("<p>Tables beside the figures: ", f);
        for (size_t i = 0; i < ncsv; i++) {
            fputs(i ? ", <a href=\"figures/" : "<a href=\"figures/", f);
            url_seg(f, csvs[i], 0);
            fputs("\">", f);
            esc(f, csvs[i]);
            fputs("</a>", f);
        }
        fputs("</p>\n", f);
    }
    free_list(png, npng);
    free_list(csvs, ncsv);
}

/* Rows 0..shown-1 of t as table rows, row 0 the header (escaped), numbers
 * rounded for reading (cell_out). */
static void table_rows(FILE *f, const csv *t, size_t shown)
{
    for (size_t r = 0; r < shown; r++) {
        fputs("<tr>", f);
        for (size_t k = 0; t->cell[r][k]; k++) {
            const char *c = t->cell[r][k];
            int text = r == 0 || strspn(c, "0123456789.eE+-") != strlen(c) || !*c;
            fputs(r == 0 ? "<th" : "<td", f);
            if (text && r)
                fputs(" class=\"l\"", f);
            fputs(">", f);
            if (r == 0)
                esc(f, c);
            else
                cell_out(f, c);
            fputs(r == 0 ? "</th>" : "</td>", f);
        }
        fputs("</tr>\n", f);
    }
}

/* summary.csv as a table, numbers rounded for reading, 400 rows at most. */
static void page_summary(FILE *f, const csv *t)
{
    fputs("<h2>Summary</h2>\n", f);
    if (!t->nrows) {
        fputs("<p class=\"note fail\">summary.csv is missing or unreadable.</p>\n", f);
        return;
    }
    size_t shown = t->nrows > 401 ? 401 : t->nrows;
    fprintf(f, "<p class=\"muted\">%zu rows, numbers to 4 significant digits "
               "(full precision in <a href=\"summary.csv\">summary.csv</a>); times in s, "
               "angles in deg, velocities in deg/s, forces in gt.</p>\n",
            t->nrows - 1);
    fputs("<div class=\"scroll\"><table>\n", f);
    table_rows(f, t, shown);
    fputs("</table></div>\n", f);
    if (shown < t->nrows)
        fprintf(f, "<p class=\"muted\">First 400 rows shown.</p>\n");
}

/* sensitivity.csv (issue 13), when the study has one: the whole table
 * (one row per model x metric x parameter), numbers to 4 digits. */
static void page_sensitivity(FILE *f, const char *dir)
{
    char path[4200];
    csv t;
    snprintf(path, sizeof path, "%s/sensitivity.csv", dir);
    if (access(path, F_OK) != 0)
        return;
    fputs("<h2>Global sensitivity</h2>\n", f);
    if (csv_read(path, &t) != 0 || !t.nrows) {
        fputs("<p class=\"note fail\">sensitivity.csv is unreadable.</p>\n", f);
        return;
    }
    int sobol = t.cell[0][0] && t.cell[0][1] && t.cell[0][2] && t.cell[0][3] &&
                !strcmp(t.cell[0][3], "param2");
    fprintf(f, "<p class=\"muted\">%zu rows, numbers to 4 significant digits (full precision in "
               "<a href=\"sensitivity.csv\">sensitivity.csv</a>). %s A parameter that a model's "
               "equations do not contain (M in the reduced model) has indices of exactly 0.</p>\n",
            t.nrows - 1,
            sobol ? "S1: first-order Sobol index, ST: total-order index, S2: second-order; "
                    "_lo and _hi: the bootstrap interval."
                  : "Morris elementary effects, in output units per unit of the parameter's "
                    "(log) range: mu their mean, mu_star the mean of their absolute values "
                    "(with its bootstrap interval), sigma their standard deviation.");
    fputs("<div class=\"scroll\"><table>\n", f);
    table_rows(f, &t, t.nrows);
    fputs("</table></div>\n", f);
    csv_free(&t);
}

/* The first job's parameters against Table 4.1, and the derived relations. */
static void page_params(FILE *f, info *in)
{
    fputs("<h2>Parameters</h2>\n", f);
    fputs("<p class=\"muted\">Of the first job", f);
    if (in->have_params) {
        fputs(" (", f);
        esc(f, in->model0);
        fputs(" model)", f);
    } else {
        fputs(", Table 4.1 defaults: study.json had none", f);
    }
    fputs("; swept settings vary per job (see study.json). Values that differ from Table 4.1 "
          "are marked *.</p>\n", f);
    {
        char why[128]; /* G, ltmp and the derived Bg_reduced for the table */
        prm_finalize(&in->prm, why, sizeof why);
    }
    size_t nt;
    const prm_info *pt = prm_table(&nt);
    fputs("<div class=\"scroll\"><table><tr><th class=\"l\">key</th><th>value</th>"
          "<th class=\"l\">unit</th><th class=\"l\">meaning</th></tr>\n", f);
    for (size_t k = 0; k < nt; k++) {
        double v = prm_get(&in->prm, &pt[k]);
        int derived = !strcmp(pt[k].key, "Bg_reduced") && !in->prm.bg_reduced_set;
        if (derived)
            v = in->prm.Bg_red_eff;
        fputs("<tr><td class=\"l\"><code>", f);
        esc(f, pt[k].key);
        fprintf(f, "</code></td><td>%.6g%s</td><td class=\"l\">", v,
                derived ? " (Bg + 2 Bpm)"
                        : fabs(v - pt[k].value) > 1e-12 * fmax(1, fabs(v)) ? " *" : "");
        esc(f, pt[k].unit);
        fputs("</td><td class=\"l\">", f);
        esc(f, pt[k].meaning);
        fputs("</td></tr>\n", f);
    }
    fputs("</table></div>\n<h3>Derived relations (printed value minus the value the relation "
          "gives)</h3>\n<div class=\"scroll\"><table><tr><th class=\"l\">relation</th>"
          "<th>printed</th><th>derived</th><th>residual</th><th class=\"l\">unit</th></tr>\n", f);
    prm_residual res[16];
    int nres = prm_residuals(&in->prm, res, 16);
    for (int i = 0; i < nres; i++) {
        fputs("<tr><td class=\"l\">", f);
        esc(f, res[i].relation);
        fprintf(f, "</td><td>%.6g</td><td>%.6g</td><td>%.3g</td><td class=\"l\">", res[i].printed,
                res[i].derived, res[i].residual);
        esc(f, res[i].unit);
        fputs("</td></tr>\n", f);
    }
    fputs("</table></div>\n", f);
}

/* Engine, commit, date, host, study file, job counts and times. */
static void page_provenance(FILE *f, const info *in)
{
    fputs("<h2>Provenance</h2>\n<table>\n", f);
    struct { const char *k, *v; } prov[] = {{"engine version", in->version}, {"git commit", in->commit},
                                            {"started", in->started}, {"host", in->host},
                                            {"study file", in->source}};
    for (size_t i = 0; i < sizeof prov / sizeof prov[0]; i++) {
        fputs("<tr><th class=\"l\">", f);
        esc(f, prov[i].k);
        fputs("</th><td class=\"l\">", f);
        esc(f, prov[i].v && *prov[i].v ? prov[i].v : "unknown");
        fputs("</td></tr>\n", f);
    }
    if (in->njobs >= 0)
        fprintf(f, "<tr><th class=\"l\">jobs</th><td class=\"l\">%ld (%ld ok, %ld failed)</td></tr>\n",
                in->njobs, in->ok, in->failed);
    if (in->workers >= 0)
        fprintf(f, "<tr><th class=\"l\">workers</th><td class=\"l\">%ld</td></tr>\n", in->workers);
    if (isfinite(in->wall))
        fprintf(f, "<tr><th class=\"l\">wall time</th><td class=\"l\">%.3g s</td></tr>\n", in->wall);
    if (isfinite(in->cpu))
        fprintf(f, "<tr><th class=\"l\">CPU time of the runs</th><td class=\"l\">%.3g s</td></tr>\n",
                in->cpu);
    fputs("</table>\n</body></html>\n", f);
}

/* outdir/sname/report.html; in is filled from study.json for the index. */
static int page(const char *outdir, const char *sname, info *in, char *err, size_t errlen)
{
    char dir[4096], json[4200], path[4200], html[4200];
    ut_out o;
    csv t;
    int rc = 0;
    /* both inputs first: a page is written whatever is missing, and the
     * notes' placeholders need the summary before its section */
    snprintf(dir, sizeof dir, "%s/%s", outdir, sname);
    snprintf(json, sizeof json, "%s/study.json", dir);
    int have_json = read_info(json, in) == 0;
    snprintf(path, sizeof path, "%s/summary.csv", dir);
    if (csv_read(path, &t) != 0)
        memset(&t, 0, sizeof t);
    snprintf(html, sizeof html, "%s/report.html", dir);
    if (ut_out_open(&o, html) != 0) {
        snprintf(err, errlen, "%s: cannot write: %s", html, strerror(errno));
        rc = REP_EIO;
        goto done;
    }
    /* the sections in reading order */
    page_top(o.f, sname, in->title && *in->title ? in->title : sname, in, have_json);
    page_figures(o.f, dir);
    if (notes_section(o.f, sname, in, &t, json) < 0) {
        snprintf(err, errlen, "%s: out of memory", html);
        ut_out_abort(&o);
        rc = REP_ENOMEM;
        goto done;
    }
    page_sensitivity(o.f, dir);
    page_summary(o.f, &t);
    page_params(o.f, in);
    page_provenance(o.f, in);
    if (ut_out_commit(&o) != 0) {
        snprintf(err, errlen, "%s: cannot write: %s", html, strerror(errno));
        rc = REP_EIO;
    }
done:
    csv_free(&t);
    return rc;
}

/* The sorted names of outdir's study directories (those with a summary.csv);
 * 0, or REP_EIO / REP_ENOMEM with err set.  *names is the caller's to free. */
static int study_dirs(const char *outdir, char ***names, size_t *n, char *err, size_t errlen)
{
    char path[4200];
    size_t cap = 0;
    int rc = 0;
    DIR *d = opendir(outdir);
    *names = NULL;
    *n = 0;
    if (!d) {
        snprintf(err, errlen, "%s: cannot read: %s", outdir, strerror(errno));
        return REP_EIO;
    }
    for (struct dirent *e; (e = readdir(d));) {
        struct stat st;
        if (e->d_name[0] == '.')
            continue;
        snprintf(path, sizeof path, "%s/%s/summary.csv", outdir, e->d_name);
        if (stat(path, &st) != 0)
            continue;
        if (*n + 1 > cap) {
            cap = cap ? cap * 2 : 16;
            char **q = realloc(*names, cap * sizeof *q);
            if (!q) {
                rc = REP_ENOMEM;
                break;
            }
            *names = q;
        }
        if (!((*names)[*n] = strdup(e->d_name))) {
            rc = REP_ENOMEM;
            break;
        }
        (*n)++;
    }
    closedir(d);
    if (rc < 0)
        snprintf(err, errlen, "report: out of memory");
    else if (*n)
        qsort(*names, *n, sizeof **names, ut_cmp_str);
    return rc;
}

/* The index's table: one row per study with its link, title and counts. */
static void index_table(FILE *f, char **names, const info *in, size_t n)
{
    fputs("<h1>Saccade studies</h1>\n<p>Batch studies of the saccadic eye-movement plant "
          "(complete and reduced models). Each study has its own page with its figures, "
          "summary table, parameters and provenance.</p>\n<table><tr><th class=\"l\">study</th>"
          "<th class=\"l\">title</th><th>jobs</th><th>failed</th><th class=\"l\">started</th>"
          "<th class=\"l\">commit</th></tr>\n", f);
    for (size_t i = 0; i < n; i++) {
        fputs("<tr><td class=\"l\"><a href=\"", f);
        url_seg(f, names[i], 1);
        fputs("/report.html\">", f);
        esc(f, names[i]);
        fputs("</a></td><td class=\"l\">", f);
        esc(f, str_of(in[i].title));
        if (in[i].njobs >= 0)
            fprintf(f, "</td><td>%ld</td><td>%ld</td>", in[i].njobs, in[i].failed);
        else
            fputs("</td><td></td><td></td>", f);
        fputs("<td class=\"l\">", f);
        esc(f, str_of(in[i].started));
        fputs("</td><td class=\"l\"><code>", f);
        esc(f, str_of(in[i].commit));
        fputs("</code></td></tr>\n", f);
    }
    fputs("</table>\n", f);
}

/* The thesis figures at a glance, in the thesis's order (fig-3-1 ...),
 * whichever study drew them. */
static void index_thumbs(FILE *f, const char *outdir, char **names, size_t n)
{
    typedef struct thumb {
        char name[256];
        size_t study;
    } thumb;
    thumb th[64];
    size_t nth = 0;
    fputs("<h2>Thesis figures</h2>\n<div class=\"grid\">\n", f);
    for (size_t i = 0; i < n; i++) {
        size_t np = 0;
        char fd[4200];
        snprintf(fd, sizeof fd, "%s/%s/figures", outdir, names[i]);
        char **png = list_dir(fd, ".png", &np);
        for (size_t k = 0; k < np && nth < sizeof th / sizeof th[0]; k++)
            if (!strncmp(png[k], "fig-", 4) && strlen(png[k]) < sizeof th[0].name) {
                snprintf(th[nth].name, sizeof th[nth].name, "%s", png[k]);
                th[nth++].study = i;
            }
        free_list(png, np);
    }
    for (size_t a = 1; a < nth; a++) /* insertion sort: a handful of names */
        for (size_t b = a; b > 0 && strcmp(th[b - 1].name, th[b].name) > 0; b--) {
            thumb t = th[b];
            th[b] = th[b - 1];
            th[b - 1] = t;
        }
    for (size_t k = 0; k < nth; k++) {
        const char *study = names[th[k].study];
        fputs("<figure><a href=\"", f);
        url_seg(f, study, 1);
        fputs("/report.html\"><img src=\"", f);
        url_seg(f, study, 1);
        fputs("/figures/", f);
        url_seg(f, th[k].name, 0);
        fputs("\" alt=\"", f);
        esc(f, th[k].name);
        fputs("\" loading=\"lazy\"></a><figcaption>", f);
        esc(f, th[k].name);
        fputs(" (", f);
        esc(f, study);
        fputs(")</figcaption></figure>\n", f);
    }
    fputs("</div>\n", f);
}

int rep_write(const char *outdir, char *err, size_t errlen)
{
    char dummy[8], path[4200];
    char **names = NULL;
    size_t n = 0;
    int rc = 0, first = 0;
    info *in = NULL;
    ut_out o;
    struct sigaction ign, old_xfsz;
    if (!err || !errlen) {
        err = dummy;
        errlen = sizeof dummy;
    }
    err[0] = 0;
    /* past a file size limit write() fails with EFBIG, reported, instead of
     * SIGXFSZ killing the process with a temporary left behind (as run does) */
    memset(&ign, 0, sizeof ign);
    ign.sa_handler = SIG_IGN;
    sigemptyset(&ign.sa_mask);
    sigaction(SIGXFSZ, &ign, &old_xfsz);
    if ((rc = study_dirs(outdir, &names, &n, err, errlen)) < 0)
        goto fail;
    if (!n) {
        snprintf(err, errlen, "%s: no study results (no */summary.csv)", outdir);
        rc = REP_ENONE;
        goto fail;
    }
    if (!(in = calloc(n, sizeof *in))) {
        snprintf(err, errlen, "report: out of memory");
        rc = REP_ENOMEM;
        goto fail;
    }
    /* every page, even after one failed: the others are still worth having */
    for (size_t i = 0; i < n; i++) {
        char msg[1024];
        int r = page(outdir, names[i], &in[i], first ? msg : err, first ? sizeof msg : errlen);
        if (r < 0 && !first)
            first = r;
    }
    /* the index last, from what the pages read; a page's error, the first,
     * stays the one err reports */
    snprintf(path, sizeof path, "%s/report.html", outdir);
    if (ut_out_open(&o, path) != 0) {
        if (!first)
            snprintf(err, errlen, "%s: cannot write: %s", path, strerror(errno));
        rc = first ? first : REP_EIO;
        goto fail;
    }
    head(o.f, "Saccade studies");
    index_table(o.f, names, in, n);
    index_thumbs(o.f, outdir, names, n);
    fputs("</body></html>\n", o.f);
    if (ut_out_commit(&o) != 0) {
        if (!first)
            snprintf(err, errlen, "%s: cannot write: %s", path, strerror(errno));
        rc = first ? first : REP_EIO;
        goto fail;
    }
    rc = first;
fail:
    sigaction(SIGXFSZ, &old_xfsz, NULL);
    for (size_t i = 0; i < n; i++) {
        free(names[i]);
        if (in)
            info_free(&in[i]);
    }
    free(names);
    free(in);
    return rc;
}
