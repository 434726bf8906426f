/* boot.c - see boot.h. */
#include "sens/boot.h"
#include "sens/sens.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

gsl_rng *sens_rng_new(unsigned long seed, int purpose)
{
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    if (r)
        gsl_rng_set(r, sens_stream_seed(seed, purpose));
    return r;
}

double sens_quantile_sorted(const double *x, size_t n, double p)
{
    double h = (double)(n - 1) * p;
    size_t k = (size_t)floor(h);
    if (k + 1 >= n)
        return x[n - 1];
    if (x[k] == x[k + 1])
        return x[k]; /* exact, and no 0 * inf */
    return x[k] + (h - (double)k) * (x[k + 1] - x[k]);
}

static int cmp_nan_last(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    if (isnan(x) || isnan(y))
        return isnan(x) - isnan(y);
    return (x > y) - (x < y);
}

void sens_interval(double *rep, size_t n, double conf, double *lo, double *hi)
{
    qsort(rep, n, sizeof *rep, cmp_nan_last);
    while (n > 0 && isnan(rep[n - 1]))
        n--;
    if (n == 0) {
        *lo = *hi = NAN;
        return;
    }
    *lo = sens_quantile_sorted(rep, n, 0.5 * (1 - conf));
    *hi = sens_quantile_sorted(rep, n, 0.5 * (1 + conf));
}

void sens_draw_indices(gsl_rng *r, size_t *idx, size_t n, size_t m)
{
    for (size_t i = 0; i < n; i++)
        idx[i] = (size_t)gsl_rng_uniform_int(r, (unsigned long)m);
}

size_t sens_finite_groups(const double *y, size_t ngroups, size_t width, size_t *keep)
{
    size_t n = 0;
    for (size_t i = 0; i < ngroups; i++) {
        const double *yi = y + i * width;
        size_t t = 0;
        while (t < width && isfinite(yi[t]))
            t++;
        if (t == width)
            keep[n++] = i;
    }
    return n;
}

void sens_resample_sums(gsl_rng *r, const double *terms, size_t n, size_t T, size_t *draw,
                        double *sum)
{
    sens_draw_indices(r, draw, n, n);
    memset(sum, 0, T * sizeof *sum);
    for (size_t i = 0; i < n; i++) {
        const double *t = terms + draw[i] * T;
        for (size_t k = 0; k < T; k++)
            sum[k] += t[k];
    }
}
