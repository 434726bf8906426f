/* bench_fit.c - the fit's speed (issue 14): a four-parameter controller fit
 * (input.pulse_ag, pulse_width, amplitude, pulse_onset) of one 15 deg
 * saccade with the complete model, on the engine's own saccade (noise
 * 0.02 deg, 1 kHz) and on GazeBase's -15.6 deg one (tests/data/gazebase/,
 * CC BY 4.0); then every labelled saccade of the shipped excerpt with both
 * models, CPU in this process and wall with `saccade fit -j 2`.  CPU times
 * are the median of repeated fits; simulations per fit beside them.
 * Goal (issue 14): <= 50 ms CPU for the one-saccade fit. */
#include "fit/detect.h"
#include "fit/fit.h"
#include "fit/fit_subject.h"
#include "fit/recording.h"
#include "util/util.h"

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static double cpu(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* median CPU seconds of reps fits; the last result in *r */
static double time_fit(const fit_opts *o, int model, const fit_data *d, int reps, fit_result *r)
{
    double t[16];
    if (reps > 16)
        reps = 16;
    for (int i = 0; i < reps; i++) {
        double t0 = cpu();
        fit_one(o, model, d, r);
        t[i] = cpu() - t0;
    }
    qsort(t, (size_t)reps, sizeof t[0], ut_cmp_double);
    return t[reps / 2];
}

int main(void)
{
    fit_opts o;
    fit_opts_defaults(&o);
    fit_result r;
    char err[300];

    /* the engine's 15 deg saccade from -7.5 deg */
    sim_config c = o.base;
    c.models = SIM_MASK(SIM_COMPLETE);
    c.rtol = 1e-10, c.atol = 1e-12, c.dt = 1e-4, c.t_end = 0.17;
    c.input.start = -7.5, c.input.amplitude = 15, c.input.pulse_ag = 0.85;
    c.input.pulse_width = 0.040, c.input.pulse_onset = 0.02;
    if (sim_config_finalize(&c, err, sizeof err)) {
        fprintf(stderr, "bench_fit: %s\n", err);
        return 1;
    }
    trj_traj *tr = trj_new(2048);
    sim_result sr;
    if (sim_run(&c, SIM_COMPLETE, &sr, tr) != SIM_OK) {
        fprintf(stderr, "bench_fit: %s\n", sr.message);
        return 1;
    }
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    static double st[200], sx[200];
    size_t sn = 0;
    for (size_t k = 0; k < tr->n && sn < 161; k += 10, sn++) {
        st[sn] = trj_row(tr, k)[TRJ_T];
        sx[sn] = trj_row(tr, k)[TRJ_THETA] + gsl_ran_gaussian(rng, 0.02);
    }
    fit_data sd = {st, sx, sn, -7.5, 15.2, 0.026};
    double ts = time_fit(&o, SIM_COMPLETE, &sd, 9, &r);
    printf("fit, complete, engine 15 deg (4 settings, %zu samples): %6.1f ms CPU, %ld "
           "simulations, %ld iterations, rms %.4f deg, %s (goal <= 50 ms)\n",
           sn, 1e3 * ts, r.simulations, r.iterations, r.rms, fit_status_names[r.status]);

    fit_rec_opts ro;
    fit_rec_opts_defaults(&ro);
    ro.rate = 1000, ro.x_col = "x", ro.label_col = "lab", ro.valid_col = "val";
    fit_recording *rec;
    if (fit_rec_read("tests/data/gazebase/hss-excerpt.csv", &ro, &rec, err, sizeof err)) {
        fprintf(stderr, "bench_fit: %s\n", err);
        return 1;
    }
    fit_det_opts dop;
    fit_det_opts_defaults(&dop);
    dop.use_labels = 1, dop.label_value = 2;
    fit_saccade *sac;
    size_t ns;
    if (fit_detect(rec, &dop, &sac, &ns, err, sizeof err)) {
        fprintf(stderr, "bench_fit: %s\n", err);
        return 1;
    }
    double *t = malloc(rec->n * sizeof *t), *x = malloc(rec->n * sizeof *x);
    fit_data d = fit_window(rec, &sac[1], t, x);
    double tg = time_fit(&o, SIM_COMPLETE, &d, 9, &r);
    printf("fit, complete, GazeBase -15.6 deg (4 settings, %zu samples): %6.1f ms CPU, %ld "
           "simulations, %ld iterations, rms %.4f deg, %s (goal <= 50 ms)\n",
           d.n, 1e3 * tg, r.simulations, r.iterations, r.rms, fit_status_names[r.status]);

    for (int m = 0; m < SIM_NMODELS; m++) {
        double t0 = cpu();
        long sims = 0;
        for (size_t s = 0; s < ns; s++) {
            d = fit_window(rec, &sac[s], t, x);
            fit_one(&o, m, &d, &r);
            sims += r.simulations;
        }
        double dt = cpu() - t0;
        printf("fit, %-8s, the %zu GazeBase saccades: %6.3f s CPU, %ld simulations (%.0f per "
               "fit, %.2f ms each)\n", sim_model_names[m], ns, dt, sims, (double)sims / (double)ns,
               1e3 * dt / (double)sims);
    }
    const char *bin = getenv("SACCADE") ? getenv("SACCADE") : "build/saccade";
    char cmd[512];
    snprintf(cmd, sizeof cmd, "%s fit tests/data/gazebase/hss-excerpt.csv --rate 1000 --x x "
             "--labels lab=2 -j 2 >/dev/null", bin);
    double w0 = ut_now_mono();
    int rc = system(cmd);
    printf("saccade fit -j 2, both models, the whole excerpt: %.3f s wall (exit %d)\n",
           ut_now_mono() - w0, rc);
    /* a subject fit of 10 engine saccades (2-30 deg, 1 kHz, 0.02 deg noise),
     * Fmax and tau_act shared, over 2 workers */
    {
        enum { S = 10 };
        static double bt[S][200], bx[S][200];
        fit_data bd[S];
        fit_result per[S];
        fit_subject_result so;
        fit_free sh[2] = {{"params.Fmax", NAN, NAN}, {"params.tau_act", NAN, NAN}};
        for (int q = 0; q < S; q++) {
            sim_config cq = c;
            double A = 2 + 3.1 * q;
            cq.input.start = q % 2 ? -6 : 2, cq.input.amplitude = A;
            cq.input.pulse_ag = 0.6 + 0.03 * q, cq.input.pulse_width = 0.004 + 0.0018 * A;
            size_t n = 0;
            if (sim_config_finalize(&cq, err, sizeof err) || sim_run(&cq, SIM_COMPLETE, &sr, tr))
                return 1;
            for (size_t k = 0; k < tr->n && n < 161; k += 10, n++) {
                bt[q][n] = trj_row(tr, k)[TRJ_T];
                bx[q][n] = trj_row(tr, k)[TRJ_THETA] + gsl_ran_gaussian(rng, 0.02);
            }
            bd[q] = (fit_data){bt[q], bx[q], n, cq.input.start, A * 1.02, 0.026};
        }
        double w1 = ut_now_mono(), c1 = cpu();
        fit_subject(&o, sh, 2, SIM_COMPLETE, bd, S, 2, per, &so);
        printf("subject fit, complete, 10 engine saccades, Fmax and tau_act shared, 2 workers: "
               "%.3f s wall (%.3f s CPU in the parent), %ld iterations, %ld simulations "
               "(%.0f per saccade), status %s, Fmax %.4g +- %.3g (truth %.4g), tau_act %.4g +- "
               "%.2g ms (truth %.4g) (goal <= 5 s wall)\n", ut_now_mono() - w1, cpu() - c1,
               so.iterations, so.simulations, (double)so.simulations / S,
               fit_status_names[so.status], so.value[0], so.se[0], c.prm[SIM_COMPLETE].Fmax,
               1e3 * so.value[1], 1e3 * so.se[1], 1e3 * c.prm[SIM_COMPLETE].tau_act);
    }
    free(t);
    free(x);
    free(sac);
    fit_rec_free(rec);
    trj_free(tr);
    gsl_rng_free(rng);
    /* the two shipped fit studies, as make study-fit-gazebase runs them */
    const char *studies[] = {"studies/fit-gazebase.yaml", "studies/fit-gazebase-subject.yaml"};
    for (int k = 0; k < 2; k++) {
        snprintf(cmd, sizeof cmd, "%s run %s -q -j 2 --out build/bench-fit-out", bin, studies[k]);
        double ws = ut_now_mono();
        int rc2 = system(cmd);
        printf("saccade run %s -j 2: %.3f s wall (exit %d)\n", studies[k], ut_now_mono() - ws,
               rc2);
    }
    return 0;
}
