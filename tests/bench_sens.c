/* bench_sens.c - speed of the sensitivity analysis (src/sens, make bench).
 *
 * The shipped global-sensitivity study's shape (issue 13): D = 18
 * parameters, N = 512 base rows without second order (10,240 jobs), 4
 * metrics x 2 models = 8 outputs, 1000 bootstrap resamples at 95 %.
 * Goal: the analysis of all 8 outputs <= 1 s.  Reported beside it: making
 * the design, the convergence prefixes (64 .. 512, with the bootstrap),
 * second order for scale, and the Morris screening (50 trajectories of 19
 * rows, 4 levels, selected from a pool of 200) with its 8 analyses.
 *
 * The outputs are synthetic (the model is not run here): smooth functions
 * of the unit coordinates with main effects and interactions, so every term
 * and every branch of the estimators is exercised; the speed does not
 * depend on the values.  Times are the median of REPS runs, CPU and wall. */
#include "sens/morris.h"
#include "sens/sobol.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#define D 18
#define N 512
#define NOUT 8
#define REPS 5

static double cpu(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static double wall(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, cmp);
    return v[n / 2];
}

/* output k at unit point u: weights falling with the parameter index, a
 * different emphasis per output, one interaction */
static double synth(int k, const double *u)
{
    double s = 0;
    for (int j = 0; j < D; j++)
        s += (1.0 + (double)((j + k) % 5)) / (1.0 + j) * sin(3.0 * u[j] + 0.3 * k);
    return s + 2.0 * u[0] * u[1 + k % 3];
}

/* y[k][row] for every output */
static double *outputs(const double *unit, size_t nrows)
{
    double *y = malloc(NOUT * nrows * sizeof *y);
    for (int k = 0; k < NOUT; k++)
        for (size_t r = 0; r < nrows; r++)
            y[k * nrows + r] = synth(k, unit + r * D);
    return y;
}

typedef struct timing {
    double cpu, wall;
} timing;

static int sobol_case(const char *what, int so, int prefixes, double goal)
{
    sens_param p[D];
    for (int j = 0; j < D; j++)
        p[j] = (sens_param){0.75, 1.25, j % 2 ? SENS_LOG : SENS_LINEAR};
    sens_sobol_cfg cfg = {N, so, 0, 1};
    sens_opts o = {1000, 0.95, 1, 0};
    sens_sobol_design *d = NULL;
    double tc[REPS], tw[REPS], dc[REPS];
    int rc = 0;
    for (int rep = 0; rep < REPS; rep++) {
        double c0 = cpu();
        sens_sobol_design_free(d);
        d = NULL;
        if ((rc = sens_sobol_design_new(p, D, &cfg, &d, NULL)) != SENS_OK) {
            fprintf(stderr, "bench_sens: design: %s\n", sens_strerror(rc));
            return 1;
        }
        dc[rep] = cpu() - c0;
    }
    double *y = outputs(d->unit, d->nrows);
    sens_sobol_result *r = sens_sobol_result_new(D, so);
    for (int rep = 0; rep < REPS; rep++) {
        double c0 = cpu(), w0 = wall();
        for (int k = 0; k < NOUT && rc == SENS_OK; k++) {
            if (!prefixes) {
                rc = sens_sobol_analyze(D, so, y + (size_t)k * d->nrows, N, &o, r);
                continue;
            }
            for (size_t n = 64; n <= N && rc == SENS_OK; n *= 2)
                rc = sens_sobol_analyze(D, so, y + (size_t)k * d->nrows, n, &o, r);
        }
        tc[rep] = cpu() - c0;
        tw[rep] = wall() - w0;
    }
    if (rc != SENS_OK) {
        fprintf(stderr, "bench_sens: analyze: %s\n", sens_strerror(rc));
        return 1;
    }
    printf("  %-34s %6zu jobs  design %6.1f ms  analysis of %d outputs: %7.1f ms CPU, %7.1f ms "
           "wall",
           what, d->nrows, 1e3 * median(dc, REPS), NOUT, 1e3 * median(tc, REPS),
           1e3 * median(tw, REPS));
    if (goal > 0)
        printf("  (goal <= %.0f ms)", 1e3 * goal);
    printf("\n");
    free(y);
    sens_sobol_result_free(r);
    sens_sobol_design_free(d);
    return 0;
}

static int morris_case(void)
{
    sens_param p[D];
    for (int j = 0; j < D; j++)
        p[j] = (sens_param){0.75, 1.25, j % 2 ? SENS_LOG : SENS_LINEAR};
    sens_morris_cfg cfg = {50, 4, 200, 1};
    sens_opts o = {1000, 0.95, 1, 0};
    sens_morris_design *d = NULL;
    double dc[REPS], tc[REPS];
    int rc = 0;
    for (int rep = 0; rep < REPS; rep++) {
        double c0 = cpu();
        sens_morris_design_free(d);
        d = NULL;
        if ((rc = sens_morris_design_new(p, D, &cfg, &d, NULL)) != SENS_OK) {
            fprintf(stderr, "bench_sens: Morris design: %s\n", sens_strerror(rc));
            return 1;
        }
        dc[rep] = cpu() - c0;
    }
    double *y = outputs(d->unit, d->nrows);
    sens_morris_result *r = sens_morris_result_new(D);
    for (int rep = 0; rep < REPS; rep++) {
        double c0 = cpu();
        for (int k = 0; k < NOUT && rc == SENS_OK; k++)
            rc = sens_morris_analyze(d, y + (size_t)k * d->nrows, &o, r);
        tc[rep] = cpu() - c0;
    }
    if (rc != SENS_OK) {
        fprintf(stderr, "bench_sens: Morris analyze: %s\n", sens_strerror(rc));
        return 1;
    }
    char what[64];
    snprintf(what, sizeof what, "Morris r 50, 4 levels, D %d", D);
    printf("  %-34s %6zu jobs  design %6.1f ms (pool %zu, spread %.1f)  analysis of %d outputs: "
           "%.1f ms CPU\n",
           what, d->nrows, 1e3 * median(dc, REPS), cfg.pool, d->spread, NOUT, 1e3 * median(tc, REPS));
    free(y);
    sens_morris_result_free(r);
    sens_morris_design_free(d);
    return 0;
}

int main(void)
{
    printf("bench_sens: D %d, N %d, %d outputs (4 metrics x 2 models), 1000 bootstrap resamples, "
           "median of %d\n",
           D, N, NOUT, REPS);
    if (sobol_case("Sobol first/total order", 0, 0, 1.0) ||
        sobol_case("Sobol prefixes 64..512 (convergence)", 0, 1, 0) ||
        sobol_case("Sobol with second order", 1, 0, 0) || morris_case())
        return 1;
    return 0;
}
