/* detect.c - saccades from labels or a velocity threshold (detect.h). */
#include "fit/detect.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

void fit_det_opts_defaults(fit_det_opts *o)
{
    memset(o, 0, sizeof *o);
    o->threshold = 30.0;
    o->min_duration = 0.010;
    o->min_amplitude = 0.5;
    o->merge_gap = 0.010;
    o->half_width = 0.004;
    o->margin_before = 0.020;
    o->margin_after = 0.080;
}

void fit_velocity(const fit_recording *r, double h, double *v)
{
    size_t lo = 0, hi = 0; /* the samples within reach: [lo, hi) */
    for (size_t i = 0; i < r->n; i++) {
        double ti = r->t[i];
        while (r->t[lo] < ti - h * (1 + 1e-9))
            lo++;
        while (hi < r->n && r->t[hi] <= ti + h * (1 + 1e-9))
            hi++;
        /* least-squares slope, times centred on their mean */
        double st = 0, sx = 0;
        size_t k = 0;
        for (size_t j = lo; j < hi; j++)
            if (r->ok[j]) {
                st += r->t[j] - ti;
                sx += r->x[j];
                k++;
            }
        if (k < 3) {
            v[i] = NAN;
            continue;
        }
        double mt = st / (double)k, mx = sx / (double)k, stt = 0, stx = 0;
        for (size_t j = lo; j < hi; j++)
            if (r->ok[j]) {
                double dt = r->t[j] - ti - mt;
                stt += dt * dt;
                stx += dt * (r->x[j] - mx);
            }
        v[i] = stt > 0 ? stx / stt : (double)NAN;
    }
}

/* The position of the valid sample nearest to i within [lo, hi]. */
static double position_near(const fit_recording *r, size_t i, size_t lo, size_t hi)
{
    for (size_t d = 0; d <= hi - lo; d++) {
        if (i >= lo + d && r->ok[i - d])
            return r->x[i - d];
        if (i + d <= hi && r->ok[i + d])
            return r->x[i + d];
    }
    return NAN;
}

/* Runs of label == value, or of |v| > threshold, as [onset, end] pairs. */
static size_t find_runs(const fit_recording *r, const fit_det_opts *o, const double *v,
                        size_t *run)
{
    size_t n = 0;
    int in = 0;
    for (size_t i = 0; i <= r->n; i++) {
        int on = 0;
        if (i < r->n)
            on = o->use_labels ? r->label[i] == o->label_value : fabs(v[i]) > o->threshold;
        if (on && !in) {
            run[2 * n] = i;
            in = 1;
        } else if (!on && in) {
            run[2 * n + 1] = i - 1;
            n++;
            in = 0;
        }
    }
    return n;
}

int fit_detect(const fit_recording *r, const fit_det_opts *o, fit_saccade **out, size_t *nout,
               char *err, size_t errlen)
{
    *out = NULL;
    *nout = 0;
    if (o->use_labels && !r->label)
        return fit_errorf(err, errlen, FIT_EDATA, "%s: saccades from labels, but no label column", r->path);
    double *v = malloc(r->n * sizeof *v);
    size_t *run = malloc((r->n + 1) * sizeof *run); /* at most n/2 + 1 runs */
    fit_saccade *s = NULL;
    int rc = FIT_ENOMEM;
    if (!v || !run)
        goto out;
    fit_velocity(r, o->half_width, v);
    size_t nrun = find_runs(r, o, v, run);

    /* detector: merge close runs, then drop the short and the small */
    if (!o->use_labels && nrun) {
        size_t k = 0;
        for (size_t i = 1; i < nrun; i++) {
            if (r->t[run[2 * i]] - r->t[run[2 * k + 1]] < o->merge_gap)
                run[2 * k + 1] = run[2 * i + 1];
            else {
                k++;
                run[2 * k] = run[2 * i];
                run[2 * k + 1] = run[2 * i + 1];
            }
        }
        nrun = k + 1;
        k = 0;
        for (size_t i = 0; i < nrun; i++) {
            size_t a = run[2 * i], b = run[2 * i + 1];
            double amp = fabs(position_near(r, b, a, b) - position_near(r, a, a, b));
            if (r->t[b] - r->t[a] >= o->min_duration && amp >= o->min_amplitude) {
                run[2 * k] = a;
                run[2 * k + 1] = b;
                k++;
            }
        }
        nrun = k;
    }
    if (!nrun) {
        if (o->use_labels)
            rc = fit_errorf(err, errlen, FIT_EDATA, "%s: no saccade: no row has the label %g", r->path,
                      o->label_value);
        else
            rc = fit_errorf(err, errlen, FIT_EDATA, "%s: no saccade detected (threshold %g deg/s, at least "
                      "%g s and %g deg)", r->path, o->threshold, o->min_duration,
                      o->min_amplitude);
        goto out;
    }
    if (!(s = calloc(nrun, sizeof *s)))
        goto out;
    for (size_t i = 0; i < nrun; i++) {
        size_t a = run[2 * i], b = run[2 * i + 1];
        if (a == b) {
            rc = fit_errorf(err, errlen, FIT_EDATA, "%s: row %ld: a saccade of 1 sample (label %g); a saccade "
                      "needs an onset and an end", r->path, r->row[a], o->label_value);
            goto out;
        }
        double t0 = r->t[a] - o->margin_before, t1 = r->t[b] + o->margin_after;
        if (t0 < r->t[0] - 1e-9 || t1 > r->t[r->n - 1] + 1e-9) {
            rc = fit_errorf(err, errlen, FIT_EDATA, "%s: rows %ld-%ld: the saccade's window (%g s before, %g s "
                      "after) runs past the %s of the recording (rows %ld-%ld)", r->path,
                      r->row[a], r->row[b], o->margin_before, o->margin_after,
                      t0 < r->t[0] - 1e-9 ? "start" : "end", r->row[0], r->row[r->n - 1]);
            goto out;
        }
        /* the window: the margins, cut at the neighbours */
        size_t first = a, last = b;
        size_t floor_i = i ? run[2 * i - 1] + 1 : 0;
        size_t ceil_i = i + 1 < nrun ? run[2 * i + 2] - 1 : r->n - 1;
        while (first > floor_i && r->t[first - 1] >= t0 - 1e-9)
            first--;
        while (last < ceil_i && r->t[last + 1] <= t1 + 1e-9)
            last++;
        fit_saccade *q = &s[i];
        q->onset = a;
        q->end = b;
        q->first = first;
        q->last = last;
        double xs = position_near(r, a, first, b), xe = position_near(r, b, a, last);
        q->direction = xe >= xs ? 1 : -1;
        q->amplitude = fabs(xe - xs);
        double sum = 0;
        size_t k = 0;
        /* the fixation before the onset (the onset sample itself when the
         * window starts there) */
        for (size_t j = first; j <= (a > first ? a - 1 : a); j++)
            if (r->ok[j]) {
                sum += r->x[j];
                k++;
            }
        q->start = q->direction * (k ? sum / (double)k : xs);
        q->duration = r->t[b] - r->t[a];
        q->peak_velocity = 0;
        for (size_t j = a; j <= b; j++)
            if (fabs(v[j]) > q->peak_velocity)
                q->peak_velocity = fabs(v[j]);
        for (size_t j = first; j <= last; j++)
            q->nvalid += r->ok[j];
    }
    *out = s;
    *nout = nrun;
    s = NULL;
    rc = FIT_OK;
out:
    if (rc == FIT_ENOMEM)
        snprintf(err, errlen, "%s: out of memory", r->path);
    free(v);
    free(run);
    free(s);
    return rc;
}
