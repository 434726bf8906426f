/* unit_fit.c - the fit module: input.start (the model at rest away from
 * primary position), the recording reader, the saccade detector, and the
 * recovery of known controller settings from the engine's own saccades. */
#include "check.h"

#include "fit/detect.h"
#include "fit/fit.h"
#include "fit/recording.h"
#include "job/sim.h"
#include "plant/equil.h"
#include "plant/model.h"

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
        mdl_ctx ctx = {p, &u, 0.0, {1, 1}, {0, 0}, {1, 1}};
        for (int m = 0; m < SIM_NMODELS; m++) {
            const mdl_model *md = m ? &mdl_reduced : &mdl_complete;
            double y[MDL_MAXN], r[3];
            md->initial(&ctx, &rest, y);
            CHECK(y[0] == s && y[1] == 0, "%s: starts at theta %g", md->name, s);
            md->rates(&ctx, y, r);
            /* a torque error of 1e-12 gt over Jg 2.2e-5 gt s^2/deg is 5e-8 deg/s^2 */
            CHECK(fabs(r[0]) < 1e-6 && fabs(r[1]) < 1e-9 && fabs(r[2]) < 1e-9,
                  "%s at %g deg: rates %.3g deg/s^2, %.3g and %.3g gt/s", md->name, s, r[0], r[1],
                  r[2]);
        }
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

int main(void)
{
    test_start();
    return check_done("unit_fit");
}
