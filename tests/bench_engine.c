/* bench_engine.c - CPU time per job of each model at default settings
 * (10 deg, 22 ms pulse, 0-0.2 s, dt 0.1 ms, default tolerances), measured
 * side by side in one run, with the solver counts beside the times, and
 * the complete model once more with SUNDIALS's dense LU in place of its
 * structured Newton solve.
 * Goals (issue 2): complete <= 0.3 ms, reduced <= 2 ms CPU per job. */
#include "sim.h"

#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static double cpu(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int main(int argc, char **argv)
{
    int reps = argc > 1 ? atoi(argv[1]) : 200;
    sim_config c;
    char err[256];
    sim_config_defaults(&c);
    if (sim_config_finalize(&c, err, sizeof err)) {
        fprintf(stderr, "%s\n", err);
        return 1;
    }
    /* the complete model twice: with its structured Newton solve (the
     * default) and with SUNDIALS's dense LU, for the ratio */
    static const struct {
        int model, dense;
        const char *name;
        double goal;
    } cases[] = {{SIM_COMPLETE, 0, "complete", 0.3e-3},
                 {SIM_REDUCED, 0, "reduced", 2e-3},
                 {SIM_COMPLETE, 1, "complete, dense LU", 0}};
    enum { NCASES = sizeof cases / sizeof cases[0] };
    double *t[NCASES];
    sim_result r[NCASES];
    for (int k = 0; k < NCASES; k++) {
        t[k] = malloc((size_t)reps * sizeof(double));
        c.dense_lin = cases[k].dense;
        sim_run(&c, cases[k].model, &r[k], NULL); /* warm: solver objects are created once */
    }
    /* interleaved so that all cases see the same machine load */
    for (int i = 0; i < reps; i++)
        for (int k = 0; k < NCASES; k++) {
            c.dense_lin = cases[k].dense;
            double t0 = cpu();
            sim_run(&c, cases[k].model, &r[k], NULL);
            t[k][i] = cpu() - t0;
        }
    printf("bench_engine: %d jobs per case, default settings (rtol %g, atol %g)\n", reps, c.rtol,
           c.atol);
    double med[NCASES];
    for (int k = 0; k < NCASES; k++) {
        qsort(t[k], (size_t)reps, sizeof(double), cmp);
        med[k] = t[k][reps / 2];
        printf("  %-18s median %.3f ms  (p10 %.3f, p90 %.3f)  ", cases[k].name, 1e3 * med[k],
               1e3 * t[k][reps / 10], 1e3 * t[k][reps * 9 / 10]);
        if (cases[k].goal > 0)
            printf("goal <= %.1f ms  ", 1e3 * cases[k].goal);
        printf("steps %ld  rhs %ld  jac %ld  status %d\n", r[k].m.steps, r[k].m.rhs_calls,
               r[k].m.jac_evals, r[k].status);
        free(t[k]);
    }
    printf("  complete: structured / dense LU time ratio %.2f\n", med[0] / med[2]);
    return 0;
}
