/* report_index.c - rep_write (report.h): every study's page, then the
 * index outdir/report.html, a table of the studies and the thesis figures
 * at a glance. */
#include "out/report.h"
#include "out/report_impl.h"

#include <dirent.h>
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "util/util.h"

/* s, or "" for a string study.json did not have */
static const char *str_of(const char *s)
{
    return s ? s : "";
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
static void index_table(FILE *f, char **names, const rep_info *in, size_t n)
{
    fputs("<h1>Saccade studies</h1>\n<p>Batch studies of the saccadic eye-movement plant "
          "(complete and reduced models). Each study has its own page with its figures, "
          "summary table, parameters and provenance.</p>\n<table><tr><th class=\"l\">study</th>"
          "<th class=\"l\">title</th><th>jobs</th><th>failed</th><th class=\"l\">started</th>"
          "<th class=\"l\">commit</th></tr>\n", f);
    for (size_t i = 0; i < n; i++) {
        fputs("<tr><td class=\"l\"><a href=\"", f);
        rep_url_seg(f, names[i], 1);
        fputs("/report.html\">", f);
        rep_esc(f, names[i]);
        fputs("</a></td><td class=\"l\">", f);
        rep_esc(f, str_of(in[i].title));
        if (in[i].njobs >= 0)
            fprintf(f, "</td><td>%ld</td><td>%ld</td>", in[i].njobs, in[i].failed);
        else
            fputs("</td><td></td><td></td>", f);
        fputs("<td class=\"l\">", f);
        rep_esc(f, str_of(in[i].started));
        fputs("</td><td class=\"l\"><code>", f);
        rep_esc(f, str_of(in[i].commit));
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
        char **png = rep_list_dir(fd, ".png", &np);
        for (size_t k = 0; k < np && nth < sizeof th / sizeof th[0]; k++)
            if (!strncmp(png[k], "fig-", 4) && strlen(png[k]) < sizeof th[0].name) {
                snprintf(th[nth].name, sizeof th[nth].name, "%s", png[k]);
                th[nth++].study = i;
            }
        rep_free_list(png, np);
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
        rep_url_seg(f, study, 1);
        fputs("/report.html\"><img src=\"", f);
        rep_url_seg(f, study, 1);
        fputs("/figures/", f);
        rep_url_seg(f, th[k].name, 0);
        fputs("\" alt=\"", f);
        rep_esc(f, th[k].name);
        fputs("\" loading=\"lazy\"></a><figcaption>", f);
        rep_esc(f, th[k].name);
        fputs(" (", f);
        rep_esc(f, study);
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
    rep_info *in = NULL;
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
        int r = rep_page(outdir, names[i], &in[i], first ? msg : err, first ? sizeof msg : errlen);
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
    rep_head(o.f, "Saccade studies");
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
            rep_info_free(&in[i]);
    }
    free(names);
    free(in);
    return rc;
}
