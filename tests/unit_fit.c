/* unit_fit.c - the fit module: input.start (the model at rest away from
 * primary position), the recording reader, the saccade detector, and the
 * recovery of known controller settings from the engine's own saccades. */
#include "check.h"

#include "fit/detect.h"
#include "fit/fit.h"
#include "fit/fit_subject.h"
#include "fit/recording.h"
#include "job/sim.h"
#include "plant/equil.h"
#include "plant/model.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_linalg.h>
#include <gsl/gsl_matrix.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* ---- input.start ---------------------------------------------------------- */

/* With start = s the model is at rest at theta = s at t = 0: every rate of
 * both models ~0 (the levels are solved to 1e-15, the muscles to 1e-15 cm),
 * and a run whose input never changes (pulse levels = the holding levels,
 * amplitude 0) stays at s. */
static void test_start(void)
{
    const double starts[] = {-20, -7.5, 3, 15};
    for (size_t i = 0; i < sizeof starts / sizeof starts[0]; i++) {
        double s = starts[i];
        sim_config c;
        char err[200], text[32];
        sim_config_defaults(&c);
        snprintf(text, sizeof text, "%g", s);
        CHECK(sim_set(&c, "input.start", text, err, sizeof err) == SIM_OK,
              "input.start is a setting: %s", err);
        CHECK(c.input.start == s, "input.start set to %g", s);
        CHECK(sim_config_finalize(&c, err, sizeof err) == SIM_OK, "finalize: %s", err);
        const prm_values *p = &c.prm[0];
        double ag, ant;
        CHECK(eq_hold_levels(p, s, &ag, &ant) == EQ_OK, "levels hold %g deg", s);
        CHECK(s > 0 ? ag > ant : ag < ant, "the muscle on the side of %g deg is the more active", s);
        eq_state rest;
        CHECK(eq_state_at(p, s, ag, ant, &rest) == EQ_OK, "rest state at %g deg", s);
        inp_pulse u = {0.05, 0.07, p->a0, 1, 0, ag, ant, p->tau_act, p->tau_deact, ag - p->a0,
                       ant - p->a0};
        mdl_ctx ctx;
        for (int m = 0; m < SIM_NMODELS; m++) {
            const mdl_model *md = m ? &mdl_reduced : &mdl_complete;
            double y[MDL_MAXN], r[3];
            CHECK(mdl_ctx_init(&ctx, md, p, &u) == 0, "%s: context", md->name);
            md->initial(&ctx, &rest, y);
            CHECK(y[0] == s && y[1] == 0, "%s: starts at theta %g", md->name, s);
            md->rates(&ctx, y, r);
            /* a torque error of 1e-12 gt over Jg 2.2e-5 gt s^2/deg is 5e-8 deg/s^2 */
            CHECK(fabs(r[0]) < 1e-6 && fabs(r[1]) < 1e-9 && fabs(r[2]) < 1e-9,
                  "%s at %g deg: rates %.3g deg/s^2, %.3g and %.3g gt/s", md->name, s, r[0], r[1],
                  r[2]);
            mdl_ctx_release(&ctx, md);
        }
        CHECK(mdl_ctx_init(&ctx, &mdl_complete, p, &u) == 0, "complete: context");
        SUNContext sun;
        SUNContext_Create(NULL, &sun);
        N_Vector yv = N_VNew_Serial(10, sun), fv = N_VNew_Serial(10, sun);
        mdl_complete.initial(&ctx, &rest, N_VGetArrayPointer(yv));
        ctx.tin = 0.0;
        mdl_complete.rhs(0.0, yv, fv, &ctx);
        double worst = 0;
        for (int k = 0; k < 10; k++)
            worst = fmax(worst, fabs(N_VGetArrayPointer(fv)[k]));
        CHECK(worst < 1e-6, "complete model at %g deg: every derivative ~0 (max %.3g)", s, worst);
        N_VDestroy(yv);
        N_VDestroy(fv);
        SUNContext_Free(&sun);
        mdl_ctx_release(&ctx, &mdl_complete);

        /* the whole run: an input that never changes keeps the eye at s */
        c.input.amplitude = 0;
        c.input.pulse_ag = ag;
        c.input.pulse_ant = ant;
        c.input.pulse_onset = 0.01;
        trj_traj *t = trj_new(2048);
        for (int m = 0; m < SIM_NMODELS; m++) {
            sim_result res;
            CHECK(sim_run(&c, m, &res, t) == SIM_OK, "%s runs at rest: %s", sim_model_names[m],
                  res.message);
            CHECK_NEAR(res.step_ag, ag, 1e-12, "amplitude 0: the step holds the start (agonist)");
            CHECK_NEAR(res.step_ant, ant, 1e-12, "amplitude 0: the step holds the start");
            double drift = 0;
            for (size_t k = 0; k < t->n; k++)
                drift = fmax(drift, fabs(trj_row(t, k)[TRJ_THETA] - s));
            CHECK(drift < 1e-6, "%s, start %g, amplitude 0: stays at the start (drift %.3g deg)",
                  sim_model_names[m], s, drift);
        }
        /* and after a real pulse from s the step holds s + amplitude (given
         * the time to settle: 1 s) */
        c.t_end = 1.0;
        c.input.amplitude = 10;
        c.input.pulse_ag = 1;
        c.input.pulse_ant = 0;
        c.input.pulse_width = 0.022;
        sim_result res;
        CHECK(sim_run(&c, SIM_COMPLETE, &res, NULL) == SIM_OK, "10 deg from %g", s);
        CHECK(fabs(res.m.final_position - (s + 10)) < 0.01,
              "10 deg from %g settles at %g: %g", s, s + 10, res.m.final_position);
        trj_free(t);
    }
    /* start 0 is the primary position: the levels a0 */
    sim_config c;
    sim_config_defaults(&c);
    CHECK(c.input.start == 0.0, "input.start defaults to 0");
    double ag, ant;
    CHECK(eq_hold_levels(&c.prm[0], 0.0, &ag, &ant) == EQ_OK && ag == c.prm[0].a0 &&
              ant == c.prm[0].a0, "levels at 0 deg are a0 (%g, %g)", ag, ant);
}

/* ---- recovery ------------------------------------------------------------- */

/* A recording made by the engine: the complete model's theta on its own
 * grid (dt 0.1 ms, rtol 1e-10), sampled every 1/rate s over [0, dur], with
 * Gaussian noise of sd deg; t and x receive n samples. */
static size_t synth_fmax(int model, const double truth[4], double start, double rate,
                         double dur, double sd, gsl_rng *rng, double *t, double *x, double fmax);
static size_t synth(int model, const double truth[4], double start, double rate, double dur,
                    double sd, gsl_rng *rng, double *t, double *x)
{
    return synth_fmax(model, truth, start, rate, dur, sd, rng, t, x, NAN);
}

/* The same with params.Fmax = fmax (NAN: Table 4.1's). */
static size_t synth_fmax(int model, const double truth[4], double start, double rate,
                         double dur, double sd, gsl_rng *rng, double *t, double *x, double fmax)
{
    sim_config c;
    char err[200];
    sim_config_defaults(&c);
    if (!isnan(fmax) && sim_set_number(&c, "params.Fmax", fmax, err, sizeof err) != SIM_OK)
        return 0;
    c.models = SIM_MASK(model);
    c.rtol = 1e-10, c.atol = 1e-12, c.dt = 1e-4, c.t_end = dur + 1e-3;
    c.input.initial = INP_INITIAL_EQUILIBRIUM;
    c.input.start = start;
    c.input.pulse_ag = truth[0], c.input.pulse_width = truth[1];
    c.input.amplitude = truth[2], c.input.pulse_onset = truth[3];
    if (sim_config_finalize(&c, err, sizeof err) != SIM_OK)
        return 0;
    trj_traj *tr = trj_new(4096);
    sim_result r;
    size_t n = 0;
    if (sim_run(&c, model, &r, tr) == SIM_OK) {
        size_t step = (size_t)lround(1.0 / (rate * c.dt));
        for (size_t k = 0; k < tr->n && trj_row(tr, k)[TRJ_T] <= dur + 1e-12; k += step) {
            t[n] = trj_row(tr, k)[TRJ_T];
            x[n] = trj_row(tr, k)[TRJ_THETA] + (sd > 0 ? gsl_ran_gaussian(rng, sd) : 0.0);
            n++;
        }
    }
    trj_free(tr);
    return n;
}

/* Column k of the model's Jacobian at truth by central differences (below). */
static void central_column(const fit_opts *o, int model, const fit_data *d, const double *truth,
                           int k, double H, double *b);

/* The Cramer-Rao standard errors of the four controller settings for noise
 * sd: sd sqrt(diag (J^T J)^-1), J the model's Jacobian at the truth by
 * central differences at rtol 1e-11 (no fit involved), into se[]; and the
 * correlation of pulse height and width (element 0, 1 of the same
 * inverse) into *corr.  0, or 1 when J^T J is not positive definite. */
static int cramer_rao(int model, const fit_data *d, const double truth[4], double sd,
                      double se[4], double *corr)
{
    fit_opts ref;
    fit_opts_defaults(&ref);
    ref.base.rtol = 1e-11, ref.base.atol = 1e-13;
    static double J[4][400];
    for (int k = 0; k < 4; k++)
        central_column(&ref, model, d, truth, k, 1e-4 * truth[k], J[k]);
    gsl_matrix *A = gsl_matrix_alloc(4, 4);
    for (int j = 0; j < 4; j++)
        for (int k = 0; k < 4; k++) {
            double a = 0;
            for (size_t i = 0; i < d->n; i++)
                a += J[j][i] * J[k][i];
            gsl_matrix_set(A, j, k, a);
        }
    gsl_error_handler_t *old = gsl_set_error_handler_off();
    int rc = gsl_linalg_cholesky_decomp1(A) || gsl_linalg_cholesky_invert(A);
    gsl_set_error_handler(old);
    for (int k = 0; k < 4; k++)
        se[k] = sd * sqrt(gsl_matrix_get(A, k, k));
    *corr = gsl_matrix_get(A, 0, 1) / sqrt(gsl_matrix_get(A, 0, 0) * gsl_matrix_get(A, 1, 1));
    gsl_matrix_free(A);
    return rc != 0;
}

/* [lo, hi]: the counts within 3 binomial sd of N p. */
static void binomial_range(int N, double p, int *lo, int *hi)
{
    double m = N * p, s = sqrt(N * p * (1 - p));
    *lo = (int)ceil(m - 3 * s);
    *hi = (int)floor(m + 3 * s);
}

/* Recovery of the controller from the engine's own saccades, 1 kHz, noise
 * 0.02 deg (issue 14, "How it is checked"), over amplitudes: each case a
 * saccade of pulse height, width, amplitude and onset (the width the one
 * that lands on the amplitude, sim.c's matched width, rounded) from a start
 * position, fitted from the recorded amplitude 1.025 A and onset 26 ms.
 *
 * The errors are the data's, not the fit's: at 1 kHz / 0.02 deg the
 * spread of the fitted values over seeds is the Cramer-Rao standard error
 * from the Jacobian at the truth (measured, 2-30 deg, both models: sd / CR
 * SE 0.91-1.15 over 100 seeds, as an sd from 100 values spreads, and
 * 0.96-1.06 over 400; noise-free fits back to within 2e-6 relative), and
 * that SE grows fast below 10 deg: pulse height and width trade off
 * (their correlation -0.993 at 5 deg, -0.998 at 2 deg: a short pulse
 * through the activation's 9 ms time constant shows its area, not its
 * shape), 0.86 % / 0.77 % at 5 deg, 3.9 % / 3.5 % at 2 deg (pulse 0.5).
 * So the issue's 1 % holds where 3 SE are below it (from about 8 deg at
 * pulse height 0.8), checked at 12 and 30 deg; below,
 * every seed and setting is checked against max(1 %, 4 stated SE): the
 * errors are normal with the stated SE (P(|z| > 4) = 6e-5 per value, 3e-2
 * over the ~400 values here where 4 SE is above 1 %; the largest |z|
 * measured in 400 seeds x 4 settings was 3.8).  In every case:
 *   - the mean stated SE within 6 % of the CR SE (the stated one scales
 *     with s, whose relative sd is 1/sqrt(2 (n - 4)) = 6 % per seed, 1.4 %
 *     over 20 seeds: 3 sd is 4 %; plus up to 2 % measured at 2 deg, where
 *     the Jacobian moves with the fitted values);
 *   - the rms error over seeds (about the truth: a bias counts) within
 *     3/sqrt(2 N) of the CR SE (the sd of a chi_N / sqrt(N)): the fit
 *     reaches the information limit;
 *   - +-1 SE covers the truth within 3 binomial sd of 68.3 % of the seeds,
 *     +-1.96 SE at most 3 sd below 95 % (50 seeds: [25, 44] and >= 43;
 *     20 seeds: [8, 19] and >= 17).
 * And the residual's rms is the noise's.  The 12 deg case is the one this
 * test had before (start -5 deg, 150 ms), its checks as they were. */
static void test_recovery(void)
{
    const struct {
        int model;
        double truth[4], start, dur;
        int nseed, within1; /* the issue's 1 % applies (3 CR SE below it) */
    } cases[] = {
        {SIM_COMPLETE, {0.8, 0.033, 12.0, 0.020}, -5.0, 0.15, 50, 1},
        {SIM_COMPLETE, {0.5, 0.00915, 2.0, 0.020}, -1.0, 0.126, 50, 0},
        {SIM_COMPLETE, {0.8, 0.01355, 5.0, 0.020}, -2.5, 0.135, 50, 0},
        {SIM_COMPLETE, {0.8, 0.0723, 30.0, 0.020}, -15.0, 0.21, 50, 1},
        {SIM_REDUCED, {0.8, 0.01415, 5.0, 0.020}, -2.5, 0.135, 20, 0},
        {SIM_REDUCED, {0.8, 0.0769, 30.0, 0.020}, -15.0, 0.21, 20, 1},
    };
    const char *names[4] = {"pulse_ag", "pulse_width", "amplitude", "pulse_onset"};
    static double t[400], x[400], x0[400];
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    fit_opts o;
    fit_opts_defaults(&o);
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        const double *truth = cases[c].truth, A = truth[2], start = cases[c].start;
        const int m = cases[c].model, nseed = cases[c].nseed;
        const char *mn = sim_model_names[m];
        /* the noise-free recording once; each seed adds its noise as
         * synth() would (the same draws in the same order) */
        size_t n = synth(m, truth, start, 1000.0, cases[c].dur, 0.0, NULL, t, x0);
        fit_data d = {t, x0, n, start, 1.025 * A, 0.026};
        double cr[4] = {NAN, NAN, NAN, NAN}, corr = NAN;
        CHECK(n > 0 && cramer_rao(m, &d, truth, 0.02, cr, &corr) == 0,
              "%s %g deg: Cramer-Rao SE from the Jacobian at the truth", mn, A);
        printf("recovery %s %g deg: CR SE %.3f %% height, %.3f %% width, correlation %.4f\n", mn,
               A, 100 * cr[0] / truth[0], 100 * cr[1] / truth[1], corr);
        int in68[4] = {0}, in95[4] = {0}, ok = 0, over[4] = {0};
        double worst[4] = {0}, se_sum[4] = {0}, e2[4] = {0}, rms_sum = 0;
        for (int seed = 0; seed < nseed; seed++) {
            gsl_rng_set(rng, (unsigned long)seed + 1);
            for (size_t i = 0; i < n; i++)
                x[i] = x0[i] + gsl_ran_gaussian(rng, 0.02);
            d = (fit_data){t, x, n, start, 1.025 * A, 0.026};
            fit_result r;
            fit_one(&o, m, &d, &r);
            if (r.status != FIT_S_OK) {
                CHECK(0, "%s %g deg seed %d: status %s (%s)", mn, A, seed,
                      fit_status_names[r.status], r.message);
                continue;
            }
            ok++;
            for (int k = 0; k < 4; k++) {
                double e = fabs(r.value[k] - truth[k]);
                worst[k] = fmax(worst[k], e / truth[k]);
                in68[k] += e <= r.se[k];
                in95[k] += e <= 1.96 * r.se[k];
                over[k] += e > fmax(0.01 * truth[k], 4 * r.se[k]);
                se_sum[k] += r.se[k];
                e2[k] += e * e;
            }
            rms_sum += r.rms;
        }
        CHECK(ok == nseed, "%s %g deg: every seed fits: %d of %d", mn, A, ok, nseed);
        if (!ok)
            continue;
        /* the residual is the noise: E rms ~ 0.02 sqrt((n - p) / n), the
         * mean's sd over the seeds 0.02 / sqrt(2 n N) (1.6e-4 for 151
         * samples, 50 seeds): within 3 sd, and 5e-4 where that is less */
        double rms_tol = fmax(5e-4, 3 * 0.02 / sqrt(2.0 * (double)n * ok));
        CHECK(fabs(rms_sum / ok - 0.02 * sqrt((n - 4.0) / n)) < rms_tol,
              "%s %g deg: mean rms %.5g deg is the noise's", mn, A, rms_sum / ok);
        int lo68, hi68, lo95, hi95;
        binomial_range(ok, 0.683, &lo68, &hi68);
        binomial_range(ok, 0.95, &lo95, &hi95);
        for (int k = 0; k < 4; k++) {
            double mse = se_sum[k] / ok, rmse = sqrt(e2[k] / ok);
            printf("recovery %s %g deg %-11s worst error %.3f %%, mean SE %.3f %% (CR %.3f %%), "
                   "rms error %.3f %%, coverage 68 %%: %d/%d, 95 %%: %d/%d\n", mn, A, names[k],
                   100 * worst[k], 100 * mse / truth[k], 100 * cr[k] / truth[k],
                   100 * rmse / truth[k], in68[k], ok, in95[k], ok);
            if (cases[c].within1)
                CHECK(worst[k] < 0.01, "%s %g deg: %s within 1 %% over %d seeds (worst %.3g %%)",
                      mn, A, names[k], ok, 100 * worst[k]);
            CHECK(over[k] == 0, "%s %g deg: %s within max(1 %%, 4 SE) in every seed (%d outside)",
                  mn, A, names[k], over[k]);
            CHECK(fabs(mse / cr[k] - 1) < 0.06,
                  "%s %g deg: %s mean stated SE %.4g within 6 %% of the Cramer-Rao SE %.4g", mn,
                  A, names[k], mse, cr[k]);
            CHECK(fabs(rmse / cr[k] - 1) < 3 / sqrt(2.0 * ok),
                  "%s %g deg: %s rms error %.4g is the Cramer-Rao SE %.4g within %.2f", mn, A,
                  names[k], rmse, cr[k], 3 / sqrt(2.0 * ok));
            CHECK(in68[k] >= lo68 && in68[k] <= hi68,
                  "%s %g deg: %s: +-1 SE covers the truth %d of %d times ([%d, %d])", mn, A,
                  names[k], in68[k], ok, lo68, hi68);
            CHECK(in95[k] >= lo95, "%s %g deg: %s: +-1.96 SE covers the truth %d of %d times "
                  "(>= %d)", mn, A, names[k], in95[k], ok, lo95);
        }
    }
    gsl_rng_free(rng);
}

/* Column k of the model's Jacobian at truth by central differences of
 * step H (in the setting), into b (d->n values). */
static void central_column(const fit_opts *o, int model, const fit_data *d, const double *truth,
                           int k, double H, double *b)
{
    double v[FIT_MAXFREE], fp[400], fm[400];
    memcpy(v, truth, o->nfree * sizeof v[0]);
    v[k] = truth[k] + H;
    fit_model_at(o, model, d, v, d->t, d->n, fp);
    v[k] = truth[k] - H;
    fit_model_at(o, model, d, v, d->t, d->n, fm);
    for (size_t i = 0; i < d->n; i++)
        b[i] = (fp[i] - fm[i]) / (2 * H);
}

/* |a - b| / |b| (2-norms), a read with a stride. */
static double rel_error(const double *a, size_t stride, const double *b, size_t n)
{
    double num = 0, den = 0;
    for (size_t i = 0; i < n; i++) {
        num += (a[i * stride] - b[i]) * (a[i * stride] - b[i]);
        den += b[i] * b[i];
    }
    return sqrt(num / den);
}

/* Forward differences at the reported model's tolerance (rtol 1e-8, step
 * FIT_FD_STEP 1e-4 in u, i.e. dp = 1e-4 dp/du: the subject fit's) against
 * central differences 10 times wider: the Jacobian is not noise. */
static void test_jacobian(void)
{
    const double truth[4] = {0.8, 0.033, 12.0, 0.020};
    const double lo[4] = {0.05, 0.002, 0.0, 0.0}, hi[4] = {1.0, 0.15, 60.0, 0.036};
    double t[200], x[200], f0[200], f1[200];
    size_t n = synth(SIM_COMPLETE, truth, -5.0, 1000.0, 0.15, 0.0, NULL, t, x);
    fit_opts o;
    fit_opts_defaults(&o);
    fit_data d = {t, x, n, -5.0, 12, 0.026};
    CHECK(fit_model_at(&o, SIM_COMPLETE, &d, truth, t, n, f0) == 0, "model at the truth");
    double worst = 0;
    for (size_t i = 0; i < n; i++)
        worst = fmax(worst, fabs(f0[i] - x[i]));
    CHECK(worst < 2e-6, "the fit's model (rtol 1e-8, Hermite on 0.25 ms) matches the recording "
          "(rtol 1e-10, its own grid) within %.3g deg", worst);
    for (int k = 0; k < 4; k++) {
        double v[4], dpdu = (truth[k] - lo[k]) * (hi[k] - truth[k]) / (hi[k] - lo[k]);
        double h = 1e-4 * dpdu, a[200], b[200];
        memcpy(v, truth, sizeof v);
        v[k] = truth[k] + h;
        fit_model_at(&o, SIM_COMPLETE, &d, v, t, n, f1);
        for (size_t i = 0; i < n; i++)
            a[i] = (f1[i] - f0[i]) / h;
        central_column(&o, SIM_COMPLETE, &d, truth, k, 1e-3 * dpdu, b);
        double e = rel_error(a, 1, b, n);
        CHECK(e < 1e-3, "Jacobian column %d: forward vs central differ by %.3g "
              "(relative, 2-norm)", k, e);
    }
}

/* The search's Jacobian (fit_jacobian(): forward differences at the
 * search's tolerance, step sqrt(10 rtol) in u, the onset's column from
 * dtheta) against central differences of the model at rtol 1e-11 (step
 * 1e-3 in u): 3, 12 and 28 deg saccades of both models, the 28 deg one
 * with its pulse height near the bound 1 (fit.h, "Jacobian"). */
static void test_search_jacobian(void)
{
    const struct {
        int model;
        double truth[4], start;
    } cases[] = {
        {SIM_COMPLETE, {0.8, 0.033, 12.0, 0.020}, -5.0},
        {SIM_COMPLETE, {0.95, 0.060, 28.0, 0.020}, -14.0},
        {SIM_REDUCED, {0.8, 0.033, 12.0, 0.020}, -5.0},
        {SIM_REDUCED, {0.95, 0.060, 28.0, 0.020}, -14.0},
        {SIM_COMPLETE, {0.3, 0.010, 3.0, 0.015}, 2.0},
        {SIM_REDUCED, {0.3, 0.010, 3.0, 0.015}, 2.0},
    };
    const double lo[4] = {0.05, 0.002, 0.0, 0.0}, hi[4] = {1.0, 0.15, 60.0, 0.036};
    static double t[200], x[200], J[200 * 4];
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        const double *truth = cases[c].truth;
        int m = cases[c].model;
        size_t n = synth(m, truth, cases[c].start, 1000.0, 0.15, 0.0, NULL, t, x);
        fit_opts o, ref;
        fit_opts_defaults(&o);
        ref = o;
        ref.base.rtol = 1e-11, ref.base.atol = 1e-13;
        fit_data d = {t, x, n, cases[c].start, truth[2], 0.026};
        CHECK(fit_jacobian(&o, m, &d, truth, J) == 0, "case %zu: the search's Jacobian", c);
        for (int k = 0; k < 4; k++) {
            double b[200], H = 1e-3 * (truth[k] - lo[k]) * (hi[k] - truth[k]) / (hi[k] - lo[k]);
            central_column(&ref, m, &d, truth, k, H, b);
            double e = rel_error(J + k, 4, b, n);
            printf("search Jacobian, %s %g deg, column %d: %.3g from central differences at "
                   "rtol 1e-11\n", sim_model_names[m], truth[2], k, e);
            CHECK(e < 3e-3, "%s %g deg: search Jacobian column %d within 3e-3 (relative, "
                  "2-norm) of central differences at rtol 1e-11: %.3g", sim_model_names[m],
                  truth[2], k, e);
        }
    }
}

/* The fit ends at the minimum (fit.h, "Convergence"): along each fitted
 * setting k, chi^2 = SSR / s^2 of the reported model at the fitted values
 * moved by +-0.1 of its standard error, D+ and D- above the fitted one,
 * puts the minimum of the parabola through the three at 0.05 (D- - D+) /
 * (D+ + D-) standard errors from the fitted value: within 0.01 for the 12
 * deg saccade of test_recovery with both models, over 5 seeds. */
static void test_converged(void)
{
    const double truth[4] = {0.8, 0.033, 12.0, 0.020};
    double t[400], x[400], th[400];
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    fit_opts o;
    fit_opts_defaults(&o);
    for (int m = 0; m < SIM_NMODELS; m++)
        for (int seed = 0; seed < 5; seed++) {
            gsl_rng_set(rng, (unsigned long)seed + 101);
            size_t n = synth(m, truth, -5.0, 1000.0, 0.15, 0.02, rng, t, x);
            fit_data d = {t, x, n, -5.0, 12.3, 0.026};
            fit_result r;
            fit_one(&o, m, &d, &r);
            CHECK(r.status == FIT_S_OK, "%s seed %d: %s", sim_model_names[m], seed, r.message);
            double ss0 = r.rms * r.rms * (double)n, s2 = ss0 / (double)(n - 4), worst = 0;
            for (int k = 0; k < 4; k++) {
                double D[2];
                for (int j = 0; j < 2; j++) {
                    double v[4], ss = 0;
                    memcpy(v, r.value, sizeof v);
                    v[k] += (j ? -0.1 : 0.1) * r.se[k];
                    CHECK(fit_model_at(&o, m, &d, v, t, n, th) == 0, "model runs");
                    for (size_t i = 0; i < n; i++)
                        ss += (th[i] - x[i]) * (th[i] - x[i]);
                    D[j] = (ss - ss0) / s2;
                }
                double off = 0.05 * (D[1] - D[0]) / (D[0] + D[1]);
                CHECK(D[0] > 0 && D[1] > 0 && fabs(off) < 0.01,
                      "%s seed %d, setting %d: the minimum %.3g SE from the fit (chi^2 +%.3g, "
                      "+%.3g at +-0.1 SE)", sim_model_names[m], seed, k, off, D[0], D[1]);
                worst = fmax(worst, fabs(off));
            }
            printf("converged: %s seed %d, %ld simulations: the minimum within %.4f SE\n",
                   sim_model_names[m], seed, r.simulations, worst);
        }
    gsl_rng_free(rng);
}

/* ---- reader --------------------------------------------------------------- */

static int read_text(const char *text, const fit_rec_opts *o, fit_recording **r, char *err,
                     size_t errlen)
{
    FILE *f = fmemopen((void *)text, strlen(text), "r");
    int rc = fit_rec_read_stream(f, "mem.csv", o, r, err, errlen);
    fclose(f);
    return rc;
}

static void test_reader(void)
{
    fit_rec_opts o;
    fit_rec_opts_defaults(&o);
    o.time_col = "time";
    o.x_col = "x";
    o.time_ms = 1;
    char err[300];
    fit_recording *r;
    /* the same data three ways: delimiter and column order */
    const char *texts[] = {
        "time,x,other\r\n0,1.5,a\r\n1,2.5,b\r\n2,3.5,c\r\n",
        "x;\"time\"\n1,5;0\n2,5;1\n3,5;2\n",
        "\xEF\xBB\xBFother\tx\ttime\nq\t1.5\t0\n\nq\t2.5\t1\nq\t3.5\t2\n\n",
    };
    for (int i = 0; i < 3; i++) {
        int rc = read_text(texts[i], &o, &r, err, sizeof err);
        CHECK(rc == FIT_OK, "text %d reads: %s", i, err);
        if (rc)
            continue;
        CHECK(r->n == 3 && r->x[0] == 1.5 && r->x[2] == 3.5 && fabs(r->t[2] - 0.002) < 1e-15,
              "text %d: 3 samples, x 1.5..3.5, t in s from ms", i);
        CHECK(r->report.nissues == 0, "text %d: nothing to report", i);
        fit_rec_free(r);
    }
    /* NaN, empty, duplicated: kept or dropped, reported by row */
    const char *holes = "time,x,v\n0,1,0\n1,nan,0\n2,,0\n3,4,1\n4,5,1\n4,6,0\n5,7,0\n9,8,0\n"
                        "10,9,0\n";
    o.valid_col = "v";
    CHECK(read_text(holes, &o, &r, err, sizeof err) == FIT_OK, "holes read: %s", err);
    CHECK(r->n == 8 && r->report.rows == 9, "one duplicate dropped: %zu kept of %ld", r->n,
          r->report.rows);
    CHECK(!r->ok[1] && !r->ok[2] && !r->ok[3] && !r->ok[4] && r->ok[0] && r->ok[5],
          "NaN, empty and invalid samples marked");
    CHECK(r->row[5] == 6 && r->x[5] == 7, "the rows after the duplicate keep their own rows");
    int seen_missing = 0, seen_invalid = 0, seen_dup = 0, seen_gap = 0;
    for (size_t i = 0; i < r->report.nissues; i++) {
        const fit_issue *is = &r->report.issues[i];
        seen_missing |= is->kind == FIT_ISSUE_MISSING && is->row_first == 1 && is->row_last == 2;
        seen_invalid |= is->kind == FIT_ISSUE_INVALID && is->row_first == 3 && is->row_last == 4;
        seen_dup |= is->kind == FIT_ISSUE_DUPLICATE && is->row_first == 5;
        seen_gap |= is->kind == FIT_ISSUE_GAP && is->row_first == 6 && is->row_last == 7;
    }
    CHECK(seen_missing && seen_invalid && seen_dup && seen_gap,
          "report: missing rows 1-2 %d, invalid 3-4 %d, duplicate row 5 %d, gap 6-7 %d",
          seen_missing, seen_invalid, seen_dup, seen_gap);
    fit_rec_free(r);
    o.valid_col = NULL;
    /* errors name file, line, row and column */
    struct {
        const char *text, *needle;
    } bad[] = {
        {"time,x\n0,1\n1,abc\n", "mem.csv:3 (row 1): column 'x': 'abc' is not a number"},
        {"time,x\n0,1\n2,1\n1,1\n", "mem.csv:4 (row 2): column 'time': time goes backwards"},
        {"time,y\n0,1\n", "mem.csv:1: no column 'x'"},
        {"", "mem.csv: empty file"},
        {"time,x\n", "no data rows"},
        {"time,x\n0,1\n", "1 sample"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        err[0] = '\0';
        CHECK(read_text(bad[i].text, &o, &r, err, sizeof err) == FIT_EDATA && !r &&
                  strstr(err, bad[i].needle),
              "bad input %zu: '%s' names '%s'", i, err, bad[i].needle);
    }
    /* pixels: a 1920 px, 53 cm wide screen at 60 cm.  x = 1460 px is 500 px
     * right of the centre, 500 * 53/1920 = 13.802083 cm; 13.802083/60 =
     * 0.2300347, and atan by its series x - x^3/3 + x^5/5 - x^7/7 + x^9/9 =
     * 0.2300347 - 0.0040574 + 0.0001288 - 0.0000049 + 0.0000002 = 0.2261014
     * rad = 12.9546 deg */
    o.unit_px = 1, o.width_px = 1920, o.width_cm = 53, o.distance_cm = 60;
    CHECK(read_text("time,x\n0,960\n1,1460\n2,460\n", &o, &r, err, sizeof err) == FIT_OK,
          "px read: %s", err);
    CHECK_NEAR(r->x[0], 0.0, 1e-12, "screen centre is 0 deg");
    CHECK_NEAR(r->x[1], 0.2261014 * 180 / M_PI, 1e-5, "500 px right");
    CHECK_NEAR(r->x[1], 12.9546, 1e-4, "500 px right, 12.9546 deg");
    CHECK_NEAR(r->x[2], -r->x[1], 1e-12, "500 px left is the mirror");
    fit_rec_free(r);
    o.unit_px = 0;
    o.width_cm = 0;
    o.unit_px = 1;
    CHECK(read_text("time,x\n0,960\n1,1460\n", &o, &r, err, sizeof err) == FIT_EDATA &&
              strstr(err, "screen"), "px without geometry: %s", err);
}

/* ---- detector ------------------------------------------------------------- */

static void test_detect(void)
{
    /* three engine saccades in one trace: +12 deg at 0.2 s, -6 deg at 0.6 s,
     * +20 deg at 1.0 s, 1 kHz, noise 0.02 deg */
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(rng, 7);
    static double tt[1400], xx[1400], t[400], x[400];
    size_t n = 0;
    const double onsets[3] = {0.2, 0.6, 1.0}, amps[3] = {12, -6, 20};
    double pos = 0, pv_model[3], amp_model[3];
    for (int s = 0; s < 3; s++) {
        double tr[4] = {0.9, 0.004 + 0.0018 * fabs(amps[s]), fabs(amps[s]), 0.1};
        size_t k = synth(SIM_COMPLETE, tr, amps[s] > 0 ? pos : -pos, 1000.0, 0.399, 0.02, rng, t, x);
        for (size_t i = 0; i < k; i++) {
            tt[n] = onsets[s] - 0.1 + t[i];
            xx[n] = amps[s] > 0 ? x[i] : -x[i];
            n++;
        }
        /* the model's peak velocity, noise-free */
        sim_config c;
        sim_config_defaults(&c);
        c.input.pulse_ag = tr[0], c.input.pulse_width = tr[1], c.input.amplitude = tr[2];
        c.input.start = amps[s] > 0 ? pos : -pos, c.input.initial = INP_INITIAL_EQUILIBRIUM;
        sim_result res;
        sim_run(&c, SIM_COMPLETE, &res, NULL);
        pv_model[s] = res.m.peak_velocity;
        amp_model[s] = res.m.amplitude;
        pos = xx[n - 1];
    }
    fit_recording rec = {(char *)"synth", n, tt, xx, NULL, NULL, NULL, NULL, NULL, 0.001, {0}};
    long rows[1400];
    unsigned char ok[1400];
    for (size_t i = 0; i < n; i++)
        rows[i] = (long)i, ok[i] = 1;
    rec.row = rows;
    rec.ok = ok;
    fit_det_opts d;
    fit_det_opts_defaults(&d);
    fit_saccade *s;
    size_t ns;
    char err[200];
    CHECK(fit_detect(&rec, &d, &s, &ns, err, sizeof err) == FIT_OK, "detects: %s", err);
    CHECK(ns == 3, "three saccades (found %zu)", ns);
    for (size_t i = 0; i < ns && i < 3; i++) {
        /* the model's eye passes 30 deg/s about 5-8 ms after the pulse onset */
        double on = tt[s[i].onset] - onsets[i];
        CHECK(on > 0.002 && on < 0.012, "saccade %zu: onset %.4f s after the pulse", i, on);
        CHECK(s[i].direction == (amps[i] > 0 ? 1 : -1), "saccade %zu: direction %d", i,
              s[i].direction);
        /* the model's amplitude ends at 20 deg/s, the detector's at 30 */
        CHECK(fabs(s[i].amplitude / amp_model[i] - 1) < 0.05,
              "saccade %zu: amplitude %.3f vs the model's %.3f", i, s[i].amplitude, amp_model[i]);
        /* the 4 ms differentiator is low by about 5 % at 7 deg (a narrow
         * peak), the noise high by a few deg/s */
        CHECK(fabs(s[i].peak_velocity / pv_model[i] - 1) < 0.07,
              "saccade %zu: peak velocity %.1f vs the model's %.1f deg/s", i, s[i].peak_velocity,
              pv_model[i]);
        CHECK(tt[s[i].onset] - tt[s[i].first] <= d.margin_before + 1e-9 &&
                  tt[s[i].last] - tt[s[i].end] <= d.margin_after + 1e-9,
              "saccade %zu: window within its margins", i);
    }
    free(s);
    /* the noise-free differentiator on a 15 deg saccade: the peak it reads */
    double tr[4] = {0.9, 0.031, 15, 0.02};
    size_t k = synth(SIM_COMPLETE, tr, 0.0, 1000.0, 0.2, 0.0, NULL, t, x);
    double v[400], vmax = 0;
    fit_recording r2 = {(char *)"synth", k, t, x, NULL, NULL, NULL, rows, ok, 0.001, {0}};
    fit_velocity(&r2, d.half_width, v);
    for (size_t i = 0; i < k; i++)
        vmax = fmax(vmax, fabs(v[i]));
    sim_config c;
    sim_config_defaults(&c);
    c.input.pulse_ag = tr[0], c.input.pulse_width = tr[1], c.input.amplitude = tr[2];
    c.input.pulse_onset = tr[3], c.input.initial = INP_INITIAL_EQUILIBRIUM;
    sim_result res;
    sim_run(&c, SIM_COMPLETE, &res, NULL);
    printf("differentiator (+-%g ms) on a noise-free 15 deg saccade: peak %.2f of %.2f deg/s "
           "(%.2f %% low)\n", 1e3 * d.half_width, vmax, res.m.peak_velocity,
           100 * (1 - vmax / res.m.peak_velocity));
    CHECK(vmax < res.m.peak_velocity && vmax > 0.98 * res.m.peak_velocity,
          "the 4 ms differentiator reads the peak within 2 %%");
    /* labels: a 1-sample saccade is an error naming its row */
    double lab[1400] = {0};
    lab[300] = 2;
    rec.label = lab;
    d.use_labels = 1, d.label_value = 2;
    CHECK(fit_detect(&rec, &d, &s, &ns, err, sizeof err) == FIT_EDATA && strstr(err, "row 300"),
          "1-sample saccade: %s", err);
    lab[300] = 0;
    CHECK(fit_detect(&rec, &d, &s, &ns, err, sizeof err) == FIT_EDATA && strstr(err, "no saccade"),
          "no labelled saccade: %s", err);
    for (size_t i = n - 10; i < n - 1; i++)
        lab[i] = 2;
    CHECK(fit_detect(&rec, &d, &s, &ns, err, sizeof err) == FIT_EDATA &&
              strstr(err, "rows 1190-1198") && strstr(err, "end of the recording"),
          "window past the end: %s", err);
    gsl_rng_free(rng);
}

static void test_subject_search(const fit_opts *o, const fit_free *sh, const fit_data *d,
                                size_t S, const fit_subject_result *out, const fit_result *per);

/* A subject fit: 10 engine saccades (2-30 deg, 1 kHz, 0.02 deg noise) of
 * a plant with Fmax 15 % above Table 4.1's; Fmax shared, each saccade's
 * four controller settings its own; Fmax starts at Table 4.1's value. */
static void test_subject(void)
{
    enum { S = 10, NMAX = 400 };
    static double t[S][NMAX], x[S][NMAX];
    const double amp[S] = {2, 5, 8, 11, 14, 17, 20, 24, 27, 30};
    fit_data d[S];
    fit_result per[S];
    fit_subject_result out;
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    gsl_rng_set(rng, 7);
    fit_opts o;
    fit_opts_defaults(&o);
    double f0 = o.base.prm[SIM_COMPLETE].Fmax, truth = 1.15 * f0;
    double start[S], pa[S];
    for (int s = 0; s < S; s++) {
        double tr[4] = {0.6 + 0.03 * s, 0.004 + 0.0018 * amp[s], amp[s], 0.020};
        pa[s] = tr[0];
        start[s] = s % 2 ? -8.0 : 3.0;
        size_t n = synth_fmax(SIM_COMPLETE, tr, start[s], 1000.0, 0.16, 0.02, rng, t[s], x[s],
                              truth);
        d[s] = (fit_data){t[s], x[s], n, start[s], amp[s] * 1.02, 0.026};
    }
    fit_free sh = {"params.Fmax", NAN, NAN};
    int rc = fit_subject(&o, &sh, 1, SIM_COMPLETE, d, S, 2, per, &out);
    printf("subject: Fmax %.6g (truth %.6g, start %.6g) se %.3g, status %s, %ld iterations, "
           "%ld simulations, rms %.4g deg\n", out.value[0], truth, f0, out.se[0],
           fit_status_names[out.status], out.iterations, out.simulations, out.rms);
    CHECK(rc == FIT_S_OK, "subject fit ok: %s (%s)", fit_status_names[out.status], out.message);
    CHECK(fabs(out.value[0] / truth - 1) < 0.02, "shared Fmax within 2 %%: %g vs %g",
          out.value[0], truth);
    CHECK(out.se[0] > 0 && isfinite(out.se[0]), "Fmax has a standard error (%g)", out.se[0]);
    CHECK(out.nsaccades == S && out.nparams == 1 + 4 * S, "P = 1 + 4 S (%zu)", out.nparams);
    /* the residual is the noise */
    CHECK(out.rms < 0.025 && out.rms > 0.015, "rms %.4g deg is the noise's (0.02)", out.rms);
    for (int s = 0; s < S; s++) {
        CHECK(per[s].nfree == 5 && per[s].value[4] == out.value[0], "row %d carries the shared value", s);
        CHECK(fabs(per[s].value[0] - pa[s]) < 0.03 * pa[s], "saccade %d pulse height %g vs %g", s,
              per[s].value[0], pa[s]);
    }
    test_subject_search(&o, &sh, d, S, &out, per);
    gsl_rng_free(rng);
}

int main(void)
{
    test_subject();
    test_start();
    test_reader();
    test_detect();
    test_jacobian();
    test_search_jacobian();
    test_converged();
    test_recovery();
    return check_done("unit_fit");
}

/* ---- the subject fit's search (fit_subject.h) ------------------------------- */

/* test_subject()'s fit (o, the shared setting sh, the S saccades d, its
 * result out and rows per), which searches as fit_one() does (fit.h:
 * rtol 1e-7, the onset's column from dtheta) and stops at
 * FIT_SUBJECT_CHI2_STEP:
 * - the same to the bit at 1 and 3 workers;
 * - the residuals of the rows are the reported model's (rtol 1e-8), not the
 *   search's: rms as fit_model_at() gives it for the row's values;
 * - it stops near the minimum, not where its path happened to be: along
 *   Fmax (the rest held) the minimum of chi^2 is within 0.01 SE of it, and
 *   a fit started from its own Fmax (same bounds; the controllers from the
 *   data again) comes back within 0.1 SE, its chi^2 within 0.1;
 * - the search's block of a saccade (fit_search_jac(), at the solution):
 *   its 5 columns cost 4 simulations (the onset's none), each within 3e-3
 *   (relative, 2-norm) of central differences at rtol 1e-11, Fmax's too,
 *   as test_search_jacobian() asks of fit_one()'s. */
static void test_subject_search(const fit_opts *o, const fit_free *sh, const fit_data *d,
                                size_t S, const fit_subject_result *out, const fit_result *per)
{
    static fit_result per3[16], per2[16];
    fit_subject_result out3, out2;
    fit_subject(o, sh, 1, SIM_COMPLETE, d, S, 3, per3, &out3);
    int same = out3.value[0] == out->value[0] && out3.se[0] == out->se[0] &&
               out3.rms == out->rms && out3.simulations == out->simulations &&
               out3.iterations == out->iterations;
    for (size_t s = 0; s < S; s++)
        same &= !memcmp(per3[s].value, per[s].value, sizeof per[s].value) &&
                !memcmp(per3[s].se, per[s].se, sizeof per[s].se) && per3[s].rms == per[s].rms &&
                per3[s].peak_velocity == per[s].peak_velocity;
    CHECK(same, "subject fit at 3 workers = at 2, to the bit (Fmax %.17g vs %.17g)",
          out3.value[0], out->value[0]);

    fit_opts oc = *o; /* the rows' settings: the controllers, then Fmax */
    oc.free[oc.nfree++] = *sh;
    static double th[400];
    double ss0 = 0, worst_rms = 0;
    for (size_t s = 0; s < S; s++) {
        double ss = 0;
        CHECK(fit_model_at(&oc, SIM_COMPLETE, &d[s], per[s].value, d[s].t, d[s].n, th) == 0,
              "row %zu runs", s);
        for (size_t i = 0; i < d[s].n; i++)
            ss += (th[i] - d[s].x[i]) * (th[i] - d[s].x[i]);
        ss0 += ss;
        worst_rms = fmax(worst_rms, fabs(sqrt(ss / (double)d[s].n) - per[s].rms));
    }
    CHECK(worst_rms < 1e-12, "the rows' rms are the reported model's (|diff| %.3g deg)",
          worst_rms);
    double s2 = ss0 / (double)(out->nsamples - out->nparams), D[2];
    for (int j = 0; j < 2; j++) {
        double ss = 0;
        for (size_t s = 0; s < S; s++) {
            double v[FIT_MAXFREE];
            memcpy(v, per[s].value, sizeof v);
            v[oc.nfree - 1] += (j ? -0.1 : 0.1) * out->se[0];
            fit_model_at(&oc, SIM_COMPLETE, &d[s], v, d[s].t, d[s].n, th);
            for (size_t i = 0; i < d[s].n; i++)
                ss += (th[i] - d[s].x[i]) * (th[i] - d[s].x[i]);
        }
        D[j] = (ss - ss0) / s2;
    }
    double off = 0.05 * (D[1] - D[0]) / (D[0] + D[1]);
    CHECK(D[0] > 0 && D[1] > 0 && fabs(off) < 0.01, "subject fit: along Fmax the minimum %.3g SE "
          "from the fit (chi^2 +%.3g, +%.3g at +-0.1 SE)", off, D[0], D[1]);

    fit_opts o2 = *o;
    fit_free sh2 = {"params.Fmax", out->lo[0], out->hi[0]};
    char err[200];
    CHECK(sim_set_number(&o2.base, "params.Fmax", out->value[0], err, sizeof err) == SIM_OK, "%s",
          err);
    fit_subject(&o2, &sh2, 1, SIM_COMPLETE, d, S, 2, per2, &out2);
    double dchi2 = (out2.rms * out2.rms - out->rms * out->rms) * (double)out->nsamples / s2;
    printf("subject search: restarted at Fmax %.6g: %.6g (%+.3g SE), chi^2 %+.3g, %ld iterations; "
           "along Fmax the minimum %.3g SE off; %ld simulations in %ld iterations\n",
           out->value[0], out2.value[0], (out2.value[0] - out->value[0]) / out->se[0], dchi2,
           out2.iterations, off, out->simulations, out->iterations);
    CHECK(out2.status == FIT_S_OK && fabs(out2.value[0] - out->value[0]) < 0.1 * out->se[0] &&
              fabs(dchi2) < 0.1,
          "restarted from its own Fmax, the subject fit comes back within 0.1 SE (%.6g vs %.6g, "
          "se %.3g; chi^2 %+.3g)", out2.value[0], out->value[0], out->se[0], dchi2);
    /* the block of a small and the largest saccade at the solution */
    for (size_t s = 0; s < S; s += S - 1) {
        double lo[FIT_MAXFREE], hi[FIT_MAXFREE], u[FIT_MAXFREE], init, b[400];
        static double f[400], dth[400], J[400 * FIT_MAXFREE];
        size_t p = oc.nfree, n = d[s].n;
        for (size_t k = 0; k < p; k++) {
            fit_param_start(&oc, SIM_COMPLETE, &d[s], k, &lo[k], &hi[k], &init, err, sizeof err);
            u[k] = fit_p_to_u(lo[k], hi[k], per[s].value[k]);
        }
        long sf = 0, sj = 0;
        CHECK(fit_search_resid(&oc, SIM_COMPLETE, &d[s], lo, hi, u, f, dth, &sf) == 0 &&
                  fit_search_jac(&oc, SIM_COMPLETE, &d[s], lo, hi, u, f, dth, J, p, &sj) == 0,
              "saccade %zu: the search's residuals and Jacobian block", s);
        CHECK(sf == 1 && sj == (long)p - 1, "saccade %zu: residuals 1 simulation (%ld), the "
              "block of %zu columns %zu (%ld): the onset's costs none", s, sf, p, p - 1, sj);
        fit_opts ref = oc;
        ref.base.rtol = 1e-11, ref.base.atol = 1e-13;
        printf("subject search: saccade %zu (%g deg), block columns from central differences:", s,
               d[s].amplitude);
        for (size_t k = 0; k < p; k++) {
            double dpdu = fit_dp_du(lo[k], hi[k], per[s].value[k]);
            central_column(&ref, SIM_COMPLETE, &d[s], per[s].value, (int)k, 1e-3 * dpdu, b);
            for (size_t i = 0; i < n; i++)
                b[i] *= dpdu; /* d/du */
            double e = rel_error(J + k, p, b, n);
            printf(" %.2g", e);
            CHECK(e < 3e-3, "saccade %zu (%g deg): block column %zu (%s) within 3e-3 of central "
                  "differences at rtol 1e-11: %.3g", s, d[s].amplitude, k, oc.free[k].key, e);
        }
        printf("\n");
    }
}
