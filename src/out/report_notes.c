/* report_notes.c - a study's notes in its report page: paragraphs, emphasis
 * and placeholders filled from the run (grammar in report.h). */
#include "out/report_impl.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "plant/equil.h"

typedef rep_notes_src nctx;

/* n bytes of s as element text.  Only & < > need escaping there; quotes and
 * apostrophes stay as written (they are prose, and never in an attribute). */
static void put_text(FILE *f, const char *s, size_t n)
{
    for (const char *e = s + n; s < e; s++)
        switch (*s) {
        case '<': fputs("&lt;", f); break;
        case '>': fputs("&gt;", f); break;
        case '&': fputs("&amp;", f); break;
        default: fputc(*s, f);
        }
}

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
int rep_num_of(const char *s, double *v)
{
    char *end;
    if (!*s)
        return 0;
    *v = strtod(s, &end);
    return !*end && isfinite(*v);
}

/* Row r's cell in column k, "" past the row's end. */
const char *rep_cell(const csv *t, size_t r, long k)
{
    for (long i = 0; i <= k; i++)
        if (!t->cell[r][i])
            return "";
    return t->cell[r][k];
}

long rep_column(const csv *t, const char *name)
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
        if ((fl->col[fl->n] = rep_column(t, tok)) < 0) {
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
        const char *c = rep_cell(t, r, fl->col[i]);
        double a, b;
        int eq = !strcmp(c, fl->val[i]) || (rep_num_of(c, &a) && rep_num_of(fl->val[i], &b) && a == b);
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
        if ((k[i] = rep_column(c->t, arg[i])) < 0) {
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
        if (row_matches(c->t, r, &fl) && rep_num_of(rep_cell(c->t, r, k), &v) &&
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
        const char *s = rep_cell(c->t, r, k);
        double v;
        if (rep_num_of(s, &v))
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
    if (!rep_num_of(arg[2], &frac) || frac <= 0 || frac > 1) {
        snprintf(out, len, "FRACTION '%s' is not a number in (0, 1]", arg[2]);
        return -1;
    }
    char *filt[NOTE_MAX_ARGS] = {arg[0], arg[1], narg > 3 ? arg[3] : NULL};
    if (select_cols(c, filt, narg > 3 ? 3 : 2, 2, k, &fl, out, len) < 0)
        return -1;
    for (int pass = 0; pass < 2; pass++)
        for (size_t r = 1; r < c->t->nrows; r++)
            if (row_matches(c->t, r, &fl) && rep_num_of(rep_cell(c->t, r, k[0]), &x) &&
                rep_num_of(rep_cell(c->t, r, k[1]), &y)) {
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
    if (c->have_params)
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
    double v = prm_get(c->prm, pi);
    if (!strcmp(pi->key, "Bg_reduced") && !c->prm->bg_reduced_set)
        v = c->prm->Bg_red_eff;
    fmt_num(out, len, v, fm);
    return 0;
}

/* input:KEY of the first job (jobs[0].input.KEY); the last one wins */
static int nk_input(const nctx *c, const char *kind, char **arg, int narg, const nfmt *fm,
                    char *out, size_t len)
{
    (void)kind, (void)narg;
    for (size_t i = c->ninput; i-- > 0;) {
        const jinput *e = &c->input[i];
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
    int nres = prm_residuals(c->prm, res, 16), hit = -1;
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
    if (!rep_num_of(arg[0], &a1) || !rep_num_of(arg[1], &a2) || a1 < 0 || a1 > 1 || a2 < 0 || a2 > 1) {
        snprintf(out, len, "activations must be numbers in [0, 1]");
        return -1;
    }
    if (eq_rest(c->prm, a1, a2, &theta) != EQ_OK) {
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
        put_text(f, out, strlen(out));
        return;
    }
    fprintf(stderr, "saccade: report: %s: notes: {%.*s}: %s\n", c->where, (int)n, spec, out);
    fputs("<span class=\"fail\">[?", f);
    put_text(f, spec, n);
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
            put_text(f, ++s, 1);
        } else if (*s == '{') {
            const char *e = strchr(s + 1, '}');
            if (!e) {
                fprintf(stderr, "saccade: report: %s: notes: '{%s': no closing '}'\n", c->where,
                        s + 1);
                fputs("<span class=\"fail\">[?", f);
                put_text(f, s + 1, strlen(s + 1));
                fputs("]</span>", f);
                break;
            }
            placeholder(f, c, s + 1, (size_t)(e - s - 1));
            s = e;
        } else if (*s == '*' && (em || star_closes(s + 1))) {
            fputs(em ? "</em>" : "<em>", f);
            em = !em;
        } else {
            put_text(f, s, 1);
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
static void failed_note(FILE *f, long failed)
{
    if (failed > 0)
        fprintf(f, "<p class=\"note fail\">%ld run(s) failed; they are the empty rows of the "
                   "summary and the gaps in the metric plots (see study.json for the messages).</p>\n",
                failed);
}

/* See report_impl.h. */
int rep_notes_section(FILE *f, const char *notes, long failed, const rep_notes_src *src)
{
    int blank = !notes || strspn(notes, " \t\r\n") == strlen(notes);
    if (blank && failed <= 0)
        return 0; /* nothing to say, no section */
    fputs("<h2>Notes</h2>\n", f);
    failed_note(f, failed);
    return blank ? 0 : render_notes(f, notes, src);
}
