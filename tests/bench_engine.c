/* bench_engine.c - CPU time per job of each model at default settings
 * (10 deg, 22 ms pulse, 0-0.2 s, dt 0.1 ms, default tolerances), measured
 * side by side in one run, with the solver counts beside the times.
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
    double *t[SIM_NMODELS];
    sim_result r[SIM_NMODELS];
    for (int m = 0; m < SIM_NMODELS; m++) {
        t[m] = malloc((size_t)reps * sizeof(double));
        sim_run(&c, m, &r[m], NULL); /* warm: solver objects are created once */
    }
    /* interleaved so that both models see the same machine load */
    for (int i = 0; i < reps; i++)
        for (int m = 0; m < SIM_NMODELS; m++) {
            double t0 = cpu();
            sim_run(&c, m, &r[m], NULL);
            t[m][i] = cpu() - t0;
        }
    printf("bench_engine: %d jobs per model, default settings (rtol %g, atol %g)\n", reps, c.rtol,
           c.atol);
    double goal[] = {0.3e-3, 2e-3};
    for (int m = 0; m < SIM_NMODELS; m++) {
        qsort(t[m], (size_t)reps, sizeof(double), cmp);
        printf("  %-8s median %.3f ms  (p10 %.3f, p90 %.3f)  goal <= %.1f ms  steps %ld  rhs %ld  "
               "jac %ld  status %d\n",
               sim_model_names[m], 1e3 * t[m][reps / 2], 1e3 * t[m][reps / 10],
               1e3 * t[m][reps * 9 / 10], 1e3 * goal[m], r[m].m.steps, r[m].m.rhs_calls,
               r[m].m.jac_evals, r[m].status);
        free(t[m]);
    }
    return 0;
}
