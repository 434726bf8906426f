/* report.c - static HTML pages of finished studies (see report.h). */
#include "out/report.h"
#include "out/report_impl.h"

#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <sys/stat.h>

#include "plant/params.h"
#include "util/util.h"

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

/* What a page needs from study.json.  Strings are malloc'ed, NULL when
 * study.json does not have them; info_free() releases them. */
typedef struct info {
    char *title, *description, *source, *version, *commit, *started, *host;
    char *notes; /* the study's notes text (report.h), NULL when study.json has none */
    double wall, cpu; /* cpu: the sum of the cpu_seconds met, have_cpu of them */
    int have_cpu;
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
    if (tail && !strcmp(tail, ".cpu_seconds") && isfinite(num)) {
        in->cpu += num;
        in->have_cpu = 1;
    }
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
    in->wall = NAN; /* cpu starts at 0 (memset): a sum */
    in->njobs = in->ok = in->failed = in->workers = -1;
    prm_defaults(&in->prm);
    if (!text)
        return -1;
    int rc = rep_json_walk(text, on_json, in);
    free(text);
    if (in->have_params) {
        char e[256];
        if (prm_finalize(&in->prm, e, sizeof e) < 0)
            in->have_params = 0;
    }
    return rc;
}

/* ---- CSV ---------------------------------------------------------------- */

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
    /* animated WebPs (eye3d-animation) among them, in name order: an <img>
     * plays them (Chromium, Firefox) */
    size_t nwebp = 0;
    char **webp = list_dir(figdir, ".webp", &nwebp), **all = NULL;
    if (nwebp && (all = realloc(png, (npng + nwebp) * sizeof *all))) {
        memcpy(all + npng, webp, nwebp * sizeof *webp);
        npng += nwebp;
        nwebp = 0;
        qsort(all, npng, sizeof *all, ut_cmp_str);
        png = all;
    }
    if (nwebp)
        free_list(webp, nwebp); /* not merged (out of memory): left out */
    else
        free(webp); /* its names moved into png */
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
    if (in->have_cpu)
        fprintf(f, "<tr><th class=\"l\">CPU time of the runs</th><td class=\"l\">%.3g s</td></tr>\n",
                in->cpu);
    fputs("</table>\n</body></html>\n", f);
}

/* ---- a fit study's section (issue 14) ---------------------------------- */

/* A CSV as a table, numbers rounded for reading. */
static void fit_table(FILE *f, const csv *t)
{
    fputs("<div class=\"scroll\"><table>\n", f);
    for (size_t r = 0; r < t->nrows; r++) {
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
    fputs("</table></div>\n", f);
}

/* The number in row r, column name of t, NAN when absent. */
static double fit_num(const csv *t, size_t r, const char *name)
{
    double v = NAN;
    long k = rep_column(t, name);
    return k >= 0 && rep_num_of(rep_cell(t, r, k), &v) ? v : (double)NAN;
}

/* The model comparison (models.csv, computed by the fit: fit_study.h), the
 * shared settings (shared.csv) and the fits (fits.csv). */
static void page_fit(FILE *f, const char *dir, const csv *fits)
{
    char path[4200];
    csv mc, sh;
    fputs("<h2>Fits</h2>\n", f);
    snprintf(path, sizeof path, "%s/models.csv", dir);
    if (csv_read(path, &mc) != 0)
        memset(&mc, 0, sizeof mc);
    if (mc.nrows > 1) {
        size_t best_r = 1, best_a = 1;
        for (size_t r = 2; r < mc.nrows; r++) {
            if (fit_num(&mc, r, "rms_mean") < fit_num(&mc, best_r, "rms_mean"))
                best_r = r;
            if (fit_num(&mc, r, "aic") < fit_num(&mc, best_a, "aic"))
                best_a = r;
        }
        long km = rep_column(&mc, "model");
        fputs("<p>Model comparison over the saccades every model fitted: ", f);
        if (km >= 0 && mc.nrows > 2) {
            fputs("by RMS the <b>", f);
            esc(f, rep_cell(&mc, best_r, km));
            fprintf(f, "</b> model fits better (mean %.4g deg; lowest in %.0f of %.0f saccades); "
                       "by AIC the <b>", fit_num(&mc, best_r, "rms_mean"),
                    fit_num(&mc, best_r, "better_rms"), fit_num(&mc, best_r, "fits"));
            esc(f, rep_cell(&mc, best_a, km));
            fprintf(f, "</b> model (total AIC %.6g; lowest in %.0f saccades). "
                       "AIC = n ln(SSR/n) + 2k per saccade, summed.</p>\n",
                    fit_num(&mc, best_a, "aic"), fit_num(&mc, best_a, "better_aic"));
        } else {
            fputs("one model only.</p>\n", f);
        }
        fit_table(f, &mc);
    }
    snprintf(path, sizeof path, "%s/shared.csv", dir);
    if (csv_read(path, &sh) == 0 && sh.nrows > 1) {
        fputs("<h3>Shared settings (subject fit)</h3>\n", f);
        fit_table(f, &sh);
    }
    fputs("<h3>Per saccade</h3>\n<p class=\"muted\">Full precision in "
          "<a href=\"fits.csv\">fits.csv</a>; times in s, angles in deg, velocities in deg/s.</p>\n", f);
    fit_table(f, fits);
    csv_free(&mc);
    csv_free(&sh);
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
    csv fits;
    snprintf(path, sizeof path, "%s/fits.csv", dir);
    if (t.nrows || csv_read(path, &fits) != 0)
        memset(&fits, 0, sizeof fits);
    snprintf(html, sizeof html, "%s/report.html", dir);
    if (ut_out_open(&o, html) != 0) {
        snprintf(err, errlen, "%s: cannot write: %s", html, strerror(errno));
        rc = REP_EIO;
        goto done;
    }
    /* the sections in reading order */
    page_top(o.f, sname, in->title && *in->title ? in->title : sname, in, have_json);
    page_figures(o.f, dir);
    rep_notes_src ns = {&t, in->have_params, &in->prm, in->input, in->ninput, json};
    if (rep_notes_section(o.f, in->notes, in->failed, &ns) < 0) {
        snprintf(err, errlen, "%s: out of memory", html);
        ut_out_abort(&o);
        rc = REP_ENOMEM;
        goto done;
    }
    page_sensitivity(o.f, dir);
    if (fits.nrows)
        page_fit(o.f, dir, &fits); /* a fit study: its fits, not a summary */
    else
        page_summary(o.f, &t);
    page_params(o.f, in);
    page_provenance(o.f, in);
    if (ut_out_commit(&o) != 0) {
        snprintf(err, errlen, "%s: cannot write: %s", html, strerror(errno));
        rc = REP_EIO;
    }
done:
    csv_free(&t);
    csv_free(&fits);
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
        if (stat(path, &st) != 0 || !S_ISREG(st.st_mode)) {
            /* a fit study's directory has fits.csv instead (a FIFO at
             * either would block the report) */
            snprintf(path, sizeof path, "%s/%s/fits.csv", outdir, e->d_name);
            if (stat(path, &st) != 0 || !S_ISREG(st.st_mode))
                continue;
        }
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
