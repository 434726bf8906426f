/* report.c - a finished study's HTML page: its sections in reading order
 * (report.h; the index: report_index.c). */
#include "out/report.h"
#include "out/report_impl.h"

#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <sys/stat.h>

#include "plant/params.h"
#include "util/util.h"

/* ---- small helpers ------------------------------------------------------ */

char *rep_slurp(const char *path, size_t *len)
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

void rep_esc(FILE *f, const char *s)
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
void rep_url_seg(FILE *f, const char *name, int first)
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
    char *text = rep_slurp(path, NULL), *p;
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
        rep_esc(f, s);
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

void rep_head(FILE *f, const char *title)
{
    fputs("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n"
          "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>", f);
    rep_esc(f, title);
    fprintf(f, "</title>\n<style>%s</style></head><body>\n", css);
}

/* Sorted names in dir ending with ext; caller frees. */
char **rep_list_dir(const char *dir, const char *ext, size_t *n)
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

void rep_free_list(char **v, size_t n)
{
    for (size_t i = 0; i < n; i++)
        free(v[i]);
    free(v);
}

/* Title, the study's name and description, and whether study.json was read. */
static void page_top(FILE *f, const char *sname, const char *title, const rep_info *in, int have_json)
{
    rep_head(f, title);
    fputs("<nav><a href=\"../report.html\">&larr; all studies</a></nav>\n<h1>", f);
    rep_esc(f, title);
    fputs("</h1>\n<p class=\"muted\">Study <code>", f);
    rep_esc(f, sname);
    fputs("</code></p>\n", f);
    if (in->description && *in->description) {
        fputs("<p>", f);
        rep_esc(f, in->description);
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
    char **png = rep_list_dir(figdir, ".png", &npng), **csvs = rep_list_dir(figdir, ".csv", &ncsv);
    /* animated WebPs (eye3d-animation) among them, in name order: an <img>
     * plays them (Chromium, Firefox) */
    size_t nwebp = 0;
    char **webp = rep_list_dir(figdir, ".webp", &nwebp), **all = NULL;
    if (nwebp && (all = realloc(png, (npng + nwebp) * sizeof *all))) {
        memcpy(all + npng, webp, nwebp * sizeof *webp);
        npng += nwebp;
        nwebp = 0;
        qsort(all, npng, sizeof *all, ut_cmp_str);
        png = all;
    }
    if (nwebp)
        rep_free_list(webp, nwebp); /* not merged (out of memory): left out */
    else
        free(webp); /* its names moved into png */
    fputs("<h2>Figures</h2>\n", f);
    if (!npng)
        fputs("<p class=\"muted\">No figures.</p>\n", f);
    for (size_t i = 0; i < npng; i++) {
        fputs("<figure><img src=\"figures/", f);
        rep_url_seg(f, png[i], 0);
        fputs("\" alt=\"", f);
        rep_esc(f, png[i]);
        fputs("\" loading=\"lazy\"><figcaption>", f);
        rep_esc(f, png[i]);
        fputs("</figcaption></figure>\n", f);
    }
    if (ncsv) {
        fputs("<p>Tables beside the figures: ", f);
        for (size_t i = 0; i < ncsv; i++) {
            fputs(i ? ", <a href=\"figures/" : "<a href=\"figures/", f);
            rep_url_seg(f, csvs[i], 0);
            fputs("\">", f);
            rep_esc(f, csvs[i]);
            fputs("</a>", f);
        }
        fputs("</p>\n", f);
    }
    rep_free_list(png, npng);
    rep_free_list(csvs, ncsv);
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
                rep_esc(f, c);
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
static void page_params(FILE *f, rep_info *in)
{
    fputs("<h2>Parameters</h2>\n", f);
    fputs("<p class=\"muted\">Of the first job", f);
    if (in->have_params) {
        fputs(" (", f);
        rep_esc(f, in->model0);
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
        rep_esc(f, pt[k].key);
        fprintf(f, "</code></td><td>%.6g%s</td><td class=\"l\">", v,
                derived ? " (Bg + 2 Bpm)"
                        : fabs(v - pt[k].value) > 1e-12 * fmax(1, fabs(v)) ? " *" : "");
        rep_esc(f, pt[k].unit);
        fputs("</td><td class=\"l\">", f);
        rep_esc(f, pt[k].meaning);
        fputs("</td></tr>\n", f);
    }
    fputs("</table></div>\n<h3>Derived relations (printed value minus the value the relation "
          "gives)</h3>\n<div class=\"scroll\"><table><tr><th class=\"l\">relation</th>"
          "<th>printed</th><th>derived</th><th>residual</th><th class=\"l\">unit</th></tr>\n", f);
    prm_residual res[16];
    int nres = prm_residuals(&in->prm, res, 16);
    for (int i = 0; i < nres; i++) {
        fputs("<tr><td class=\"l\">", f);
        rep_esc(f, res[i].relation);
        fprintf(f, "</td><td>%.6g</td><td>%.6g</td><td>%.3g</td><td class=\"l\">", res[i].printed,
                res[i].derived, res[i].residual);
        rep_esc(f, res[i].unit);
        fputs("</td></tr>\n", f);
    }
    fputs("</table></div>\n", f);
}

/* Engine, commit, date, host, study file, job counts and times. */
static void page_provenance(FILE *f, const rep_info *in)
{
    fputs("<h2>Provenance</h2>\n<table>\n", f);
    struct { const char *k, *v; } prov[] = {{"engine version", in->version}, {"git commit", in->commit},
                                            {"started", in->started}, {"host", in->host},
                                            {"study file", in->source}};
    for (size_t i = 0; i < sizeof prov / sizeof prov[0]; i++) {
        fputs("<tr><th class=\"l\">", f);
        rep_esc(f, prov[i].k);
        fputs("</th><td class=\"l\">", f);
        rep_esc(f, prov[i].v && *prov[i].v ? prov[i].v : "unknown");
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
    table_rows(f, t, t->nrows);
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
            rep_esc(f, rep_cell(&mc, best_r, km));
            fprintf(f, "</b> model fits better (mean %.4g deg; lowest in %.0f of %.0f saccades); "
                       "by AIC the <b>", fit_num(&mc, best_r, "rms_mean"),
                    fit_num(&mc, best_r, "better_rms"), fit_num(&mc, best_r, "fits"));
            rep_esc(f, rep_cell(&mc, best_a, km));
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
int rep_page(const char *outdir, const char *sname, rep_info *in, char *err, size_t errlen)
{
    char dir[4096], json[4200], path[4200], html[4200];
    ut_out o;
    csv t;
    int rc = 0;
    /* both inputs first: a page is written whatever is missing, and the
     * notes' placeholders need the summary before its section */
    snprintf(dir, sizeof dir, "%s/%s", outdir, sname);
    snprintf(json, sizeof json, "%s/study.json", dir);
    int have_json = rep_read_info(json, in) == 0;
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
