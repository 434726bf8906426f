/* report.c - static HTML pages of finished studies (see report.h). */
#include "out/report.h"

#include <ctype.h>
#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "plant/params.h"

/* ---- small helpers ------------------------------------------------------ */

static char *slurp(const char *path, size_t *len)
{
    /* a FIFO or device would block or never end: regular files only */
    struct stat st;
    if (stat(path, &st) != 0 || !S_ISREG(st.st_mode))
        return NULL;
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

static void esc(FILE *f, const char *s)
{
    for (; s && *s; s++)
        switch (*s) {
        case '<': fputs("&lt;", f); break;
        case '>': fputs("&gt;", f); break;
        case '&': fputs("&amp;", f); break;
        case '"': fputs("&quot;", f); break;
        case '\'': fputs("&#39;", f); break;
        default: fputc(*s, f);
        }
}

/* ---- a minimal JSON walker: calls back with dotted paths of scalars ----- */

typedef struct jsctx {
    const char *p;
    void (*fn)(void *user, const char *path, const char *str, double num, int is_str);
    void *user;
    int depth;
} jsctx;

static void js_ws(jsctx *c)
{
    while (*c->p && isspace((unsigned char)*c->p))
        c->p++;
}

/* A JSON string into out (escapes decoded simply: \uXXXX becomes '?'). */
static int js_string(jsctx *c, char *out, size_t len)
{
    size_t n = 0;
    if (*c->p != '"')
        return -1;
    c->p++;
    while (*c->p && *c->p != '"') {
        char ch = *c->p++;
        if (ch == '\\') {
            ch = *c->p++;
            switch (ch) {
            case 'n': ch = '\n'; break;
            case 't': ch = '\t'; break;
            case 'r': ch = '\r'; break;
            case 'b': case 'f': ch = ' '; break;
            case 'u':
                for (int k = 0; k < 4 && *c->p; k++)
                    c->p++;
                ch = '?';
                break;
            case 0: return -1;
            default: break;
            }
        }
        if (n + 1 < len)
            out[n++] = ch;
    }
    if (*c->p != '"')
        return -1;
    c->p++;
    out[n] = 0;
    return 0;
}

static int js_value(jsctx *c, char *path, size_t plen);

static int js_value(jsctx *c, char *path, size_t plen)
{
    size_t base = strlen(path);
    char buf[4096];
    if (++c->depth > 64)
        return -1;
    js_ws(c);
    if (*c->p == '{') {
        c->p++;
        js_ws(c);
        if (*c->p == '}') {
            c->p++;
            c->depth--;
            return 0;
        }
        for (;;) {
            js_ws(c);
            if (js_string(c, buf, sizeof buf) < 0)
                return -1;
            js_ws(c);
            if (*c->p++ != ':')
                return -1;
            snprintf(path + base, plen - base, "%s%s", base ? "." : "", buf);
            if (js_value(c, path, plen) < 0)
                return -1;
            path[base] = 0;
            js_ws(c);
            if (*c->p == ',') { c->p++; continue; }
            if (*c->p == '}') { c->p++; break; }
            return -1;
        }
    } else if (*c->p == '[') {
        c->p++;
        js_ws(c);
        if (*c->p == ']') {
            c->p++;
            c->depth--;
            return 0;
        }
        for (int i = 0;; i++) {
            snprintf(path + base, plen - base, "[%d]", i);
            if (js_value(c, path, plen) < 0)
                return -1;
            path[base] = 0;
            js_ws(c);
            if (*c->p == ',') { c->p++; continue; }
            if (*c->p == ']') { c->p++; break; }
            return -1;
        }
    } else if (*c->p == '"') {
        if (js_string(c, buf, sizeof buf) < 0)
            return -1;
        c->fn(c->user, path, buf, NAN, 1);
    } else if (!strncmp(c->p, "true", 4) || !strncmp(c->p, "null", 4)) {
        c->fn(c->user, path, c->p[0] == 't' ? "true" : "", NAN, 1);
        c->p += 4;
    } else if (!strncmp(c->p, "false", 5)) {
        c->fn(c->user, path, "false", NAN, 1);
        c->p += 5;
    } else {
        char *end;
        double v = strtod(c->p, &end);
        if (end == c->p)
            return -1;
        c->p = end;
        c->fn(c->user, path, NULL, v, 0);
    }
    c->depth--;
    return 0;
}

/* What a page needs from study.json. */
typedef struct info {
    char name[128], title[512], description[4096], source[1024];
    char version[64], commit[64], started[64], host[256];
    double wall, cpu;
    long njobs, ok, failed, workers;
    int have_params;
    int job0_model_seen; /* the first model entry of jobs[0] */
    char model0[32];
    prm_values prm;
} info;

static void on_json(void *user, const char *path, const char *str, double num, int is_str)
{
    info *in = user;
    struct { const char *key; char *dst; size_t len; } strs[] = {
        {"name", in->name, sizeof in->name}, {"title", in->title, sizeof in->title},
        {"description", in->description, sizeof in->description},
        {"source", in->source, sizeof in->source}, {"engine_version", in->version, sizeof in->version},
        {"git_commit", in->commit, sizeof in->commit}, {"started", in->started, sizeof in->started},
        {"host", in->host, sizeof in->host}};
    for (size_t i = 0; i < sizeof strs / sizeof strs[0]; i++)
        if (is_str && !strcmp(path, strs[i].key)) {
            snprintf(strs[i].dst, strs[i].len, "%s", str);
            return;
        }
    if (!is_str) {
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
                if (!in->job0_model_seen) {
                    snprintf(in->model0, sizeof in->model0, "%.*s", (int)ml, m);
                    in->job0_model_seen = 1;
                }
                if (strlen(in->model0) == ml && !strncmp(in->model0, m, ml) && isfinite(num)) {
                    char e[256];
                    if (prm_set(&in->prm, dot + 8, num, e, sizeof e) == 0)
                        in->have_params = 1;
                }
            }
        }
    }
}

static int read_info(const char *path, info *in)
{
    size_t len;
    char *text = slurp(path, &len), jpath[1024] = "";
    memset(in, 0, sizeof *in);
    in->wall = in->cpu = NAN;
    in->njobs = in->ok = in->failed = in->workers = -1;
    prm_defaults(&in->prm);
    if (!text)
        return -1;
    jsctx c = {text, on_json, in, 0};
    int rc = js_value(&c, jpath, sizeof jpath);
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
            /* measure the field first: a buffer the size of the rest of the
             * file per field made memory grow with the square of the file */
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

static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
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
        qsort(v, *n, sizeof *v, cmp_str);
    return v;
}

static void free_list(char **v, size_t n)
{
    for (size_t i = 0; i < n; i++)
        free(v[i]);
    free(v);
}

/* Honest notes per study: where the model departs from the thesis or the
 * empirical main sequence. */
static void notes(FILE *f, const char *name, const info *in)
{
    fputs("<h2>Notes</h2>\n", f);
    if (in->failed > 0)
        fprintf(f, "<p class=\"note fail\">%ld run(s) failed; they are the empty rows of the "
                   "summary and the gaps in the metric plots (see study.json for the messages).</p>\n",
                in->failed);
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

static int page(const char *outdir, const char *sname, info *in, char *err, size_t errlen)
{
    char dir[4096], path[4200], tmp[4300], html[4200];
    snprintf(dir, sizeof dir, "%s/%s", outdir, sname);
    snprintf(path, sizeof path, "%s/study.json", dir);
    int have_json = read_info(path, in) == 0;
    if (!in->name[0])
        snprintf(in->name, sizeof in->name, "%s", sname);
    snprintf(html, sizeof html, "%s/report.html", dir);
    snprintf(tmp, sizeof tmp, "%s.tmp%ld", html, (long)getpid());
    FILE *f = fopen(tmp, "w");
    if (!f) {
        snprintf(err, errlen, "%s: cannot write: %s", tmp, strerror(errno));
        return REP_EIO;
    }
    head(f, in->title[0] ? in->title : sname);
    fputs("<nav><a href=\"../report.html\">&larr; all studies</a></nav>\n<h1>", f);
    esc(f, in->title[0] ? in->title : sname);
    fputs("</h1>\n<p class=\"muted\">Study <code>", f);
    esc(f, sname);
    fputs("</code></p>\n", f);
    if (in->description[0]) {
        fputs("<p>", f);
        esc(f, in->description);
        fputs("</p>\n", f);
    }
    if (!have_json)
        fputs("<p class=\"note fail\">study.json is missing or unreadable: no provenance.</p>\n", f);

    /* figures */
    char figdir[4200];
    size_t npng = 0, ncsv = 0;
    snprintf(figdir, sizeof figdir, "%s/figures", dir);
    char **png = list_dir(figdir, ".png", &npng), **csvs = list_dir(figdir, ".csv", &ncsv);
    fputs("<h2>Figures</h2>\n", f);
    if (!npng)
        fputs("<p class=\"muted\">No figures.</p>\n", f);
    for (size_t i = 0; i < npng; i++) {
        fputs("<figure><img src=\"figures/", f);
        esc(f, png[i]);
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
            esc(f, csvs[i]);
            fputs("\">", f);
            esc(f, csvs[i]);
            fputs("</a>", f);
        }
        fputs("</p>\n", f);
    }
    free_list(png, npng);
    free_list(csvs, ncsv);

    notes(f, sname, in);

    /* summary */
    csv t;
    snprintf(path, sizeof path, "%s/summary.csv", dir);
    fputs("<h2>Summary</h2>\n", f);
    if (csv_read(path, &t) == 0 && t.nrows) {
        size_t shown = t.nrows > 401 ? 401 : t.nrows;
        fprintf(f, "<p class=\"muted\">%zu rows, numbers to 4 significant digits "
                   "(full precision in <a href=\"summary.csv\">summary.csv</a>); times in s, "
                   "angles in deg, velocities in deg/s, forces in gt.</p>\n",
                t.nrows - 1);
        fputs("<div class=\"scroll\"><table>\n", f);
        for (size_t r = 0; r < shown; r++) {
            fputs("<tr>", f);
            for (size_t k = 0; t.cell[r][k]; k++) {
                const char *c = t.cell[r][k];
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
        fputs("</table></div>\n", f);
        if (shown < t.nrows)
            fprintf(f, "<p class=\"muted\">First 400 rows shown.</p>\n");
        csv_free(&t);
    } else
        fputs("<p class=\"note fail\">summary.csv is missing or unreadable.</p>\n", f);

    /* parameters and residuals */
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

    /* provenance */
    fputs("<h2>Provenance</h2>\n<table>\n", f);
    struct { const char *k, *v; } prov[] = {{"engine version", in->version}, {"git commit", in->commit},
                                            {"started", in->started}, {"host", in->host},
                                            {"study file", in->source}};
    for (size_t i = 0; i < sizeof prov / sizeof prov[0]; i++) {
        fputs("<tr><th class=\"l\">", f);
        esc(f, prov[i].k);
        fputs("</th><td class=\"l\">", f);
        esc(f, prov[i].v[0] ? prov[i].v : "unknown");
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
    int bad = ferror(f);
    if (fclose(f) != 0 || bad || rename(tmp, html) != 0) {
        snprintf(err, errlen, "%s: cannot write: %s", html, strerror(errno));
        remove(tmp);
        return REP_EIO;
    }
    return 0;
}

int rep_write(const char *outdir, char *err, size_t errlen)
{
    char dummy[8], path[4200], tmp[4300];
    char **names = NULL;
    size_t n = 0, cap = 0;
    int rc = 0, first = 0;
    info *in = NULL;
    FILE *f = NULL;
    if (!err || !errlen) {
        err = dummy;
        errlen = sizeof dummy;
    }
    err[0] = 0;
    DIR *d = opendir(outdir);
    if (!d) {
        snprintf(err, errlen, "%s: cannot read: %s", outdir, strerror(errno));
        return REP_EIO;
    }
    struct dirent *e;
    while ((e = readdir(d))) {
        struct stat st;
        if (e->d_name[0] == '.')
            continue;
        snprintf(path, sizeof path, "%s/%s/summary.csv", outdir, e->d_name);
        if (stat(path, &st) != 0 || !S_ISREG(st.st_mode))
            continue; /* a FIFO there would block the report */
        if (n + 1 > cap) {
            cap = cap ? cap * 2 : 16;
            char **q = realloc(names, cap * sizeof *q);
            if (!q) {
                rc = REP_ENOMEM;
                break;
            }
            names = q;
        }
        if (!(names[n] = strdup(e->d_name))) {
            rc = REP_ENOMEM;
            break;
        }
        n++;
    }
    closedir(d);
    if (rc < 0) {
        snprintf(err, errlen, "report: out of memory");
        goto fail;
    }
    if (!n) {
        snprintf(err, errlen, "%s: no study results (no */summary.csv)", outdir);
        rc = REP_ENONE;
        goto fail;
    }
    qsort(names, n, sizeof *names, cmp_str);
    if (!(in = calloc(n, sizeof *in))) {
        snprintf(err, errlen, "report: out of memory");
        rc = REP_ENOMEM;
        goto fail;
    }
    for (size_t i = 0; i < n; i++) {
        char msg[1024];
        int r = page(outdir, names[i], &in[i], first ? msg : err, first ? sizeof msg : errlen);
        if (r < 0 && !first)
            first = r;
    }
    snprintf(path, sizeof path, "%s/report.html", outdir);
    snprintf(tmp, sizeof tmp, "%s.tmp%ld", path, (long)getpid());
    if (!(f = fopen(tmp, "w"))) {
        snprintf(err, errlen, "%s: cannot write: %s", tmp, strerror(errno));
        rc = REP_EIO;
        goto fail;
    }
    head(f, "Saccade studies");
    fputs("<h1>Saccade studies</h1>\n<p>Batch studies of the saccadic eye-movement plant "
          "(complete and reduced models). Each study has its own page with its figures, "
          "summary table, parameters and provenance.</p>\n<table><tr><th class=\"l\">study</th>"
          "<th class=\"l\">title</th><th>jobs</th><th>failed</th><th class=\"l\">started</th>"
          "<th class=\"l\">commit</th></tr>\n", f);
    for (size_t i = 0; i < n; i++) {
        fputs("<tr><td class=\"l\"><a href=\"", f);
        esc(f, names[i]);
        fputs("/report.html\">", f);
        esc(f, names[i]);
        fputs("</a></td><td class=\"l\">", f);
        esc(f, in[i].title);
        if (in[i].njobs >= 0)
            fprintf(f, "</td><td>%ld</td><td>%ld</td>", in[i].njobs, in[i].failed);
        else
            fputs("</td><td></td><td></td>", f);
        fputs("<td class=\"l\">", f);
        esc(f, in[i].started);
        fputs("</td><td class=\"l\"><code>", f);
        esc(f, in[i].commit);
        fputs("</code></td></tr>\n", f);
    }
    fputs("</table>\n", f);
    /* the thesis figures at a glance, in the thesis's order (fig-3-1 ...),
     * whichever study drew them */
    fputs("<h2>Thesis figures</h2>\n<div class=\"grid\">\n", f);
    typedef struct thumb {
        char name[256];
        size_t study;
    } thumb;
    thumb th[64];
    size_t nth = 0;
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
        esc(f, study);
        fputs("/report.html\"><img src=\"", f);
        esc(f, study);
        fputs("/figures/", f);
        esc(f, th[k].name);
        fputs("\" alt=\"", f);
        esc(f, th[k].name);
        fputs("\" loading=\"lazy\"></a><figcaption>", f);
        esc(f, th[k].name);
        fputs(" (", f);
        esc(f, study);
        fputs(")</figcaption></figure>\n", f);
    }
    fputs("</div>\n", f);
    fputs("</body></html>\n", f);
    int bad = ferror(f);
    if (fclose(f) != 0 || bad || rename(tmp, path) != 0) {
        f = NULL;
        snprintf(err, errlen, "%s: cannot write: %s", path, strerror(errno));
        remove(tmp);
        rc = REP_EIO;
        goto fail;
    }
    f = NULL;
    rc = first;
fail:
    for (size_t i = 0; i < n; i++)
        free(names[i]);
    free(names);
    free(in);
    return rc;
}

const char *rep_strerror(int code)
{
    switch (code) {
    case REP_OK: return "ok";
    case REP_EIO: return "cannot read or write the report files";
    case REP_ENOMEM: return "out of memory";
    case REP_ENONE: return "no study results";
    default: return "unknown report error";
    }
}
