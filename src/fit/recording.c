/* recording.c - read an eye-tracker CSV into samples, with a report of what
 * was missing, invalid, duplicated or interrupted (recording.h). */
#include "fit/recording.h"

#include "util/util.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

void fit_rec_opts_defaults(fit_rec_opts *o)
{
    memset(o, 0, sizeof *o);
    o->valid_value = 0.0;
}

double fit_px_to_deg(double px, double size_px, double cm_per_px, double distance_cm)
{
    double offset_cm = (px - 0.5 * size_px) * cm_per_px;
    return atan(offset_cm / distance_cm) * (180.0 / M_PI);
}

int fit_errorf(char *err, size_t errlen, int code, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
    return code;
}

void fit_rec_free(fit_recording *r)
{
    if (!r)
        return;
    free(r->path);
    free(r->t);
    free(r->x);
    free(r->y);
    free(r->target);
    free(r->label);
    free(r->row);
    free(r->ok);
    free(r->report.issues);
    free(r);
}

/* ---- reading ------------------------------------------------------------ */

enum { C_TIME, C_X, C_Y, C_VALID, C_TARGET, C_LABEL, C_N };

typedef struct reader {
    const char *path;
    const fit_rec_opts *o;
    char delim;
    int col[C_N];          /* field index of each wanted column, -1 none */
    const char *name[C_N]; /* their names */
    char **field;          /* the current line's fields (pointers into line) */
    size_t nfield, capfield;
    size_t cap;            /* samples allocated */
    size_t capissues;
    char *err;
    size_t errlen;
} reader;

static int fail(reader *rd, long line, long row, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
static int fail(reader *rd, long line, long row, const char *fmt, ...)
{
    char what[200];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(what, sizeof what, fmt, ap);
    va_end(ap);
    if (row >= 0)
        snprintf(rd->err, rd->errlen, "%s:%ld (row %ld): %s", rd->path, line, row, what);
    else if (line > 0)
        snprintf(rd->err, rd->errlen, "%s:%ld: %s", rd->path, line, what);
    else
        snprintf(rd->err, rd->errlen, "%s: %s", rd->path, what);
    return FIT_EDATA;
}

/* Split line in place at rd->delim; strips a CR, surrounding blanks and
 * double quotes of each field. */
static int split(reader *rd, char *line)
{
    size_t len = strlen(line);
    while (len && (line[len - 1] == '\n' || line[len - 1] == '\r'))
        line[--len] = '\0';
    rd->nfield = 0;
    char *p = line;
    for (;;) {
        if (rd->nfield == rd->capfield) {
            size_t cap = rd->capfield ? 2 * rd->capfield : 16;
            char **f = realloc(rd->field, cap * sizeof *f);
            if (!f)
                return FIT_ENOMEM;
            rd->field = f;
            rd->capfield = cap;
        }
        char *end = strchr(p, rd->delim);
        if (end)
            *end = '\0';
        while (*p == ' ' || *p == '\t')
            p++;
        size_t n = strlen(p);
        while (n && (p[n - 1] == ' ' || p[n - 1] == '\t'))
            p[--n] = '\0';
        if (n >= 2 && p[0] == '"' && p[n - 1] == '"') {
            p[n - 1] = '\0';
            p++;
        }
        rd->field[rd->nfield++] = p;
        if (!end)
            break;
        p = end + 1;
    }
    return 0;
}

/* The delimiter: the most frequent of tab, ';' and ',' in the header. */
static char detect_delim(const char *header)
{
    const char cand[] = {'\t', ';', ','};
    size_t best = 0;
    char d = ',';
    for (int i = 0; i < 3; i++) {
        size_t k = 0;
        for (const char *p = header; *p; p++)
            k += *p == cand[i];
        if (k > best) {
            best = k;
            d = cand[i];
        }
    }
    return d;
}

/* A number field: 0 and *v (NAN for empty or "nan"), or -1 for text. */
static int number(const reader *rd, const char *s, double *v)
{
    if (!*s) {
        *v = NAN;
        return 0;
    }
    char buf[64];
    if (rd->delim == ';' && strchr(s, ',') && !strchr(s, '.') && strlen(s) < sizeof buf) {
        /* decimal comma */
        strcpy(buf, s);
        *strchr(buf, ',') = '.';
        s = buf;
    }
    char *end;
    errno = 0;
    double x = strtod(s, &end);
    if (end == s || *end != '\0')
        return -1;
    *v = isfinite(x) ? x : (double)NAN;
    return 0;
}

static int add_issue(reader *rd, fit_recording *r, int kind, long row, const char *col)
{
    fit_rec_report *rep = &r->report;
    /* a run: extend the last entry of the same kind and column */
    for (size_t i = rep->nissues; i-- > 0;) {
        fit_issue *is = &rep->issues[i];
        if (is->kind == kind && is->column == col) {
            if (is->row_last == row - 1 && kind != FIT_ISSUE_GAP) {
                is->row_last = row;
                return 0;
            }
            break;
        }
    }
    if (rep->nissues == rd->capissues) {
        size_t cap = rd->capissues ? 2 * rd->capissues : 16;
        fit_issue *p = realloc(rep->issues, cap * sizeof *p);
        if (!p)
            return FIT_ENOMEM;
        rep->issues = p;
        rd->capissues = cap;
    }
    rep->issues[rep->nissues++] = (fit_issue){kind, row, row, col};
    return 0;
}

static int grow(reader *rd, fit_recording *r)
{
    size_t cap = rd->cap ? 2 * rd->cap : 4096;
    double **arr[] = {&r->t, &r->x, &r->y, &r->target, &r->label};
    int want[] = {1, 1, rd->col[C_Y] >= 0, rd->col[C_TARGET] >= 0, rd->col[C_LABEL] >= 0};
    for (int i = 0; i < 5; i++) {
        if (!want[i])
            continue;
        double *p = realloc(*arr[i], cap * sizeof *p);
        if (!p)
            return FIT_ENOMEM;
        *arr[i] = p;
    }
    long *rows = realloc(r->row, cap * sizeof *rows);
    if (!rows)
        return FIT_ENOMEM;
    r->row = rows;
    unsigned char *ok = realloc(r->ok, cap);
    if (!ok)
        return FIT_ENOMEM;
    r->ok = ok;
    rd->cap = cap;
    return 0;
}

static int find_columns(reader *rd, long line)
{
    const fit_rec_opts *o = rd->o;
    const char *want[C_N] = {o->time_col, o->x_col, o->y_col, o->valid_col, o->target_col,
                             o->label_col};
    for (int c = 0; c < C_N; c++) {
        rd->col[c] = -1;
        rd->name[c] = want[c];
        if (!want[c])
            continue;
        for (size_t i = 0; i < rd->nfield; i++)
            if (!strcmp(rd->field[i], want[c])) {
                rd->col[c] = (int)i;
                break;
            }
        if (rd->col[c] < 0) {
            char names[160] = "";
            size_t used = 0;
            for (size_t i = 0; i < rd->nfield && used + 4 < sizeof names; i++) {
                int k = snprintf(names + used, sizeof names - used, "%s'%s'", i ? ", " : "",
                                 rd->field[i]);
                if (k < 0 || (size_t)k >= sizeof names - used) {
                    strcpy(names + sizeof names - 5, "...");
                    break;
                }
                used += (size_t)k;
            }
            return fail(rd, line, -1, "no column '%s' (the header has %s)", want[c], names);
        }
    }
    return 0;
}

/* Median of the positive time steps (0 when there are none). */
static double median_step(const fit_recording *r)
{
    if (r->n < 2)
        return 0.0;
    double *d = malloc((r->n - 1) * sizeof *d);
    if (!d)
        return NAN;
    for (size_t i = 1; i < r->n; i++)
        d[i - 1] = r->t[i] - r->t[i - 1];
    qsort(d, r->n - 1, sizeof *d, ut_cmp_double);
    double m = d[(r->n - 1) / 2];
    free(d);
    return m;
}

int fit_rec_read_stream(FILE *f, const char *path, const fit_rec_opts *o,
                        fit_recording **out, char *err, size_t errlen)
{
    reader rd = {path, o, ',', {0}, {0}, NULL, 0, 0, 0, 0, err, errlen};
    fit_recording *r = calloc(1, sizeof *r);
    char *line = NULL;
    size_t linecap = 0;
    int rc = FIT_ENOMEM;
    *out = NULL;
    if (!r || !(r->path = strdup(path)))
        goto fail;
    if (!o->x_col) {
        rc = fail(&rd, 0, -1, "no position column named");
        goto fail;
    }
    if (!o->time_col && !(o->rate > 0)) {
        rc = fail(&rd, 0, -1, "no time column and no sampling rate");
        goto fail;
    }
    if (o->unit_px && !(o->width_px > 0 && o->width_cm > 0 && o->distance_cm > 0 &&
                        (!o->y_col || o->height_px > 0))) {
        rc = fail(&rd, 0, -1, "positions in px need the screen width (px, cm)%s and the "
                  "viewing distance (cm), all > 0", o->y_col ? ", height (px)" : "");
        goto fail;
    }

    /* header: the first line that is not blank */
    long lineno = 0;
    ssize_t got;
    for (;;) {
        errno = 0;
        got = getline(&line, &linecap, f);
        if (got < 0) {
            rc = errno == ENOMEM ? FIT_ENOMEM
                                 : fail(&rd, 0, -1, "empty file (no header line)");
            goto fail;
        }
        lineno++;
        if (strspn(line, " \t\r\n") < (size_t)got)
            break;
    }
    char *hdr = line;
    if ((unsigned char)hdr[0] == 0xEF && (unsigned char)hdr[1] == 0xBB &&
        (unsigned char)hdr[2] == 0xBF)
        hdr += 3; /* UTF-8 byte-order mark */
    rd.delim = detect_delim(hdr);
    if ((rc = split(&rd, hdr)) || (rc = find_columns(&rd, lineno)))
        goto fail;
    size_t need = 0;
    for (int c = 0; c < C_N; c++)
        if (rd.col[c] >= 0 && (size_t)rd.col[c] + 1 > need)
            need = (size_t)rd.col[c] + 1;

    double cm_per_px = o->unit_px ? o->width_cm / o->width_px : 0.0;
    long row = -1;
    double t_prev = NAN, t_first = NAN;
    long row_prev = -1;
    int have_prev = 0;
    while ((got = getline(&line, &linecap, f)) >= 0) {
        lineno++;
        if (strspn(line, " \t\r\n") == (size_t)got)
            continue; /* blank */
        row++;
        r->report.rows++;
        if ((rc = split(&rd, line)))
            goto fail;
        if (rd.nfield < need) {
            rc = fail(&rd, lineno, row, "%zu fields, the header names %zu", rd.nfield, need);
            goto fail;
        }
        double v[C_N];
        for (int c = 0; c < C_N; c++) {
            v[c] = NAN;
            if (rd.col[c] >= 0 && number(&rd, rd.field[rd.col[c]], &v[c])) {
                rc = fail(&rd, lineno, row, "column '%s': '%s' is not a number", rd.name[c],
                          rd.field[rd.col[c]]);
                goto fail;
            }
        }
        double t = o->time_col ? (o->time_ms ? v[C_TIME] * 1e-3 : v[C_TIME]) : row / o->rate;
        if (isnan(t)) {
            r->report.dropped++;
            if ((rc = add_issue(&rd, r, FIT_ISSUE_NOTIME, row, rd.name[C_TIME])))
                goto fail;
            continue;
        }
        if (have_prev && t < t_prev) {
            rc = fail(&rd, lineno, row, "column '%s': time goes backwards (%.9g s after "
                      "%.9g s at row %ld)", rd.name[C_TIME], t, t_prev, row_prev);
            goto fail;
        }
        if (have_prev && t == t_prev) {
            r->report.dropped++;
            if ((rc = add_issue(&rd, r, FIT_ISSUE_DUPLICATE, row, rd.name[C_TIME])))
                goto fail;
            continue;
        }
        if (!have_prev)
            t_first = t;
        if (r->n == rd.cap && (rc = grow(&rd, r)))
            goto fail;
        size_t i = r->n++;
        r->t[i] = t - t_first;
        r->row[i] = row;
        double x = v[C_X], y = v[C_Y];
        if (o->unit_px) {
            x = fit_px_to_deg(x, o->width_px, cm_per_px, o->distance_cm);
            y = fit_px_to_deg(y, o->height_px, cm_per_px, o->distance_cm);
        }
        r->x[i] = x;
        if (r->y)
            r->y[i] = y;
        if (r->target)
            r->target[i] = o->unit_px ? fit_px_to_deg(v[C_TARGET], o->width_px, cm_per_px,
                                                      o->distance_cm)
                                      : v[C_TARGET];
        if (r->label)
            r->label[i] = v[C_LABEL];
        r->ok[i] = 1;
        if (isnan(x) || (r->y && isnan(y))) {
            r->ok[i] = 0;
            r->report.missing++;
            if ((rc = add_issue(&rd, r, FIT_ISSUE_MISSING, row, isnan(x) ? rd.name[C_X]
                                                                       : rd.name[C_Y])))
                goto fail;
        } else if (rd.col[C_VALID] >= 0 && !(v[C_VALID] == o->valid_value)) {
            r->ok[i] = 0;
            r->report.invalid++;
            if ((rc = add_issue(&rd, r, FIT_ISSUE_INVALID, row, rd.name[C_VALID])))
                goto fail;
        }
        t_prev = t;
        row_prev = row;
        have_prev = 1;
    }
    if (ferror(f)) {
        rc = FIT_EIO;
        snprintf(err, errlen, "%s: read error: %s", path, strerror(errno));
        goto fail;
    }
    if (row < 0) {
        rc = fail(&rd, lineno, -1, "no data rows after the header");
        goto fail;
    }
    if (r->n < 2) {
        rc = fail(&rd, lineno, -1, "%zu sample%s with a time: a recording needs 2 or more",
                  r->n, r->n == 1 ? "" : "s");
        goto fail;
    }
    r->dt_median = median_step(r);
    if (isnan(r->dt_median))
        goto fail;
    for (size_t i = 1; i < r->n; i++)
        if (r->t[i] - r->t[i - 1] > 1.5 * r->dt_median) {
            r->report.gaps++;
            if ((rc = add_issue(&rd, r, FIT_ISSUE_GAP, r->row[i - 1], "time")))
                goto fail;
            r->report.issues[r->report.nissues - 1].row_last = r->row[i];
        }
    free(line);
    free(rd.field);
    *out = r;
    return FIT_OK;
fail:
    if (rc == FIT_ENOMEM)
        snprintf(err, errlen, "%s: out of memory", path);
    free(line);
    free(rd.field);
    fit_rec_free(r);
    return rc;
}

int fit_rec_read(const char *path, const fit_rec_opts *opts, fit_recording **out, char *err,
                 size_t errlen)
{
    FILE *f = fopen(path, "r");
    if (!f) {
        *out = NULL;
        snprintf(err, errlen, "%s: %s", path, strerror(errno));
        return FIT_EIO;
    }
    int rc = fit_rec_read_stream(f, path, opts, out, err, errlen);
    fclose(f);
    return rc;
}

void fit_rec_report_print(FILE *f, const fit_recording *r)
{
    static const char *const what[] = {"missing position", "invalid (validity flag)",
                                       "duplicated timestamp, row dropped",
                                       "time gap (samples missing between these rows)",
                                       "no time, row dropped"};
    const fit_rec_report *rep = &r->report;
    for (size_t i = 0; i < rep->nissues; i++) {
        const fit_issue *is = &rep->issues[i];
        if (is->row_first == is->row_last)
            fprintf(f, "%s: row %ld: %s ('%s')\n", r->path, is->row_first, what[is->kind],
                    is->column);
        else
            fprintf(f, "%s: rows %ld-%ld: %s ('%s')\n", r->path, is->row_first, is->row_last,
                    what[is->kind], is->column);
    }
    fprintf(f, "%s: %ld rows, %zu samples kept, %ld dropped, %ld missing, %ld invalid, "
            "%ld gaps; median step %.6g s\n",
            r->path, rep->rows, r->n, rep->dropped, rep->missing, rep->invalid, rep->gaps,
            r->dt_median);
}
