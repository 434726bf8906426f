/* bench_engine.c - CPU time per job of each model at default settings
 * (10 deg, 22 ms pulse, 0-0.2 s, dt 0.1 ms, default tolerances), measured
 * side by side in one run, with the solver counts beside the times, and
 * each model again without the engine's speed-ups: SUNDIALS's dense LU in
 * place of the complete model's structured Newton solve, and the library's
 * own (unoptimized, vec.h) vector kernels; the reduced model also with
 * IDA's modified Newton on SUNDIALS's dense LU, and at the fits' rtol 1e-8.  Switching costs a solver
 * re-creation per job when the kernels change, a few microseconds.
 * Goals (issue 2): complete <= 0.3 ms, reduced <= 2 ms CPU per job. */
#include "job/sim.h"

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
    /* the defaults, then each model again without the engine's two speed-ups
     * (the complete model's structured Newton solve; the vector kernels
     * compiled here, vec.h), for the ratios */
    static const struct {
        int model, dense, plain;
        const char *name;
        double goal, rtol; /* rtol 0: the default */
    } cases[] = {{SIM_COMPLETE, 0, 0, "complete", 0.3e-3, 0},
                 {SIM_REDUCED, 0, 0, "reduced", 2e-3, 0},
                 {SIM_COMPLETE, 1, 0, "complete, dense LU", 0, 0},
                 {SIM_COMPLETE, 1, 1, "complete, neither", 0, 0},
                 {SIM_REDUCED, 0, 1, "reduced, lib. vec.", 0, 0},
                 /* IDA's modified Newton on SUNDIALS's dense LU (integrate.h) */
                 {SIM_REDUCED, 1, 0, "reduced, lib. LU", 0, 0},
                 /* the fits' tolerance (src/fit) */
                 {SIM_REDUCED, 0, 0, "reduced, rtol 1e-8", 0, 1e-8}};
    enum { NCASES = sizeof cases / sizeof cases[0] };
    double *t[NCASES], rtol0 = c.rtol;
    sim_result r[NCASES];
    for (int k = 0; k < NCASES; k++) {
        t[k] = malloc((size_t)reps * sizeof(double));
        c.dense_lin = cases[k].dense;
        c.plain_vec = cases[k].plain;
        c.rtol = cases[k].rtol > 0 ? cases[k].rtol : rtol0;
        sim_run(&c, cases[k].model, &r[k], NULL); /* warm: solver objects are created once */
    }
    /* interleaved so that all cases see the same machine load */
    for (int i = 0; i < reps; i++)
        for (int k = 0; k < NCASES; k++) {
            c.dense_lin = cases[k].dense;
            c.plain_vec = cases[k].plain;
            c.rtol = cases[k].rtol > 0 ? cases[k].rtol : rtol0;
            double t0 = cpu();
            sim_run(&c, cases[k].model, &r[k], NULL);
            t[k][i] = cpu() - t0;
        }
    printf("bench_engine: %d jobs per case, default settings (rtol %g, atol %g)\n", reps, rtol0,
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
    printf("  time ratios: complete %.2f of dense LU, %.2f of neither (library vector kernels "
           "and dense LU); reduced %.2f of library vector kernels\n",
           med[0] / med[2], med[0] / med[3], med[1] / med[4]);
    printf("  reduced: Newton proper on the structured solve %.2f of IDA's modified Newton on the "
           "library's dense LU\n",
           med[1] / med[5]);
    return 0;
}
