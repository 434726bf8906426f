/* unit_model.c - the plant engine against independent evidence:
 * curves against values worked by hand, continuity and inverses, the static
 * equilibrium, rest without input, convergence in tolerance, CVODE against
 * a fixed-step Runge-Kutta written here, the structured Newton solve against
 * the dense LU, the M -> 0 limit, plausibility of a
 * 10 deg saccade, and robustness of both models over amplitudes 0.5-40 deg. */
#include "check.h"
#include "plant/curves.h"
#include "plant/equil.h"
#include "solve/integrate.h"
#include "plant/model.h"
#include "plant/model_reduced.h"
#include "job/sim.h"

#include <math.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <stdlib.h>
#include <string.h>

enum { F1_INDEX = 2, A1_INDEX = 4 }; /* the reduced model's unknowns (model_reduced.c) */

static sim_config defaults(void)
{
    sim_config c;
    char err[256];
    sim_config_defaults(&c);
    if (sim_config_finalize(&c, err, sizeof err) != SIM_OK)
        fprintf(stderr, "finalize: %s\n", err);
    return c;
}

/* Table 4.1 with ltc and lmc taken from the spec's derived relations, so
 * that the curves are exactly continuous at the knees. */
static prm_values consistent_params(void)
{
    prm_values p;
    char err[128];
    prm_defaults(&p);
    p.kte = (p.ks - p.ktl) / p.Ftc;
    p.kme = (p.kpm - p.kml) / p.Fmc;
    prm_finalize(&p, err, sizeof err);
    p.ltc = p.lts + log(p.ks / p.ktl) / (p.kte * p.G);
    p.lmc = p.lms + log(p.kpm / p.kml) / (p.kme * p.G);
    prm_finalize(&p, err, sizeof err);
    return p;
}

static void test_curves(void)
{
    prm_values p;
    char err[128];
    prm_defaults(&p);
    prm_finalize(&p, err, sizeof err);
    /* worked by hand (Table 4.1, G = 180/(pi 1.24) = 46.2062738) */
    CHECK_NEAR(p.G, 46.2062738009, 1e-9, "G");
    CHECK_NEAR(crv_fl(&p, 4.65), 1.0, 1e-15, "Fl(lopt)");
    CHECK_NEAR(crv_fl(&p, 4.0), 0.921840675223, 1e-11, "Fl(4.0)");
    CHECK_NEAR(crv_fl(&p, 2.0), 0.0, 0.0, "Fl clamped below 0");
    CHECK_NEAR(crv_fv(-1.0), 0.0, 1e-15, "Fv(-1)");
    CHECK_NEAR(crv_fv(1.0), 2.0, 1e-15, "Fv(+1)");
    CHECK_NEAR(crv_fv(0.5), 1.125, 1e-15, "Fv(0.5)");
    CHECK_NEAR(crv_fpe(&p, 4.0), 2.31141338819, 1e-10, "Fpe(4.0) = 2.31 gt (spec: not 3)");
    CHECK_NEAR(crv_fpe(&p, 5.0), 28.3171292842, 1e-9, "Fpe(5.0), linear branch");
    CHECK_NEAR(crv_fpe(&p, 3.6), 0.0, 0.0, "Fpe below slack");
    CHECK_NEAR(crv_ft(&p, 0.4), 16.2314773024, 1e-9, "Ft(0.4)");
    CHECK_NEAR(crv_ft(&p, 0.6), 37.8550665461, 1e-9, "Ft(0.6), linear branch");
    CHECK_NEAR(crv_lt(&p, 20.0), 0.438788888419, 1e-11, "lt(Ft0) = 0.4388 cm");
    CHECK_NEAR(p.ltmp, 4.438788888419, 1e-11, "ltmp = lmp + lt(Ft0)");
    CHECK_NEAR(crv_kt(&p, 10.0), 0.0333 * 10 + 1.5, 1e-15, "Kt(10)");
    CHECK_NEAR(crv_kt(&p, 40.0), 2.5, 0.0, "Kt(40)");
    CHECK_NEAR(0.17 * 100 * crv_fl(&p, 4.0), 15.6712914788, 1e-9, "initial Fact = 15.67 gt (spec)");

    /* Printed Table 4.1: the knees have the small jumps the residuals of
     * spec section 2 predict (Ft: 0.03 gt at ltc; Fpe: 0.02 gt at lmc). */
    double e = 1e-12;
    double jt = crv_ft(&p, p.ltc) - crv_ft(&p, p.ltc - e);
    double jp = crv_fpe(&p, p.lmc) - crv_fpe(&p, p.lmc - e);
    CHECK(fabs(jt) < 0.05 && fabs(jt) > 1e-3, "printed Ft jump at ltc %g", jt);
    CHECK(fabs(jp) < 0.05 && fabs(jp) > 1e-3, "printed Fpe jump at lmc %g", jp);

    /* With the relations exact, value and slope are continuous at both. */
    prm_values q = consistent_params();
    CHECK_NEAR(crv_ft(&q, q.ltc + e), crv_ft(&q, q.ltc - e), 1e-9, "Ft continuous at ltc");
    double st_lo = q.G * (q.kte * crv_ft(&q, q.ltc - e) + q.ktl), st_hi = q.G * q.ks;
    CHECK_REL(st_lo, st_hi, 1e-9, "Ft slope continuous at ltc");
    CHECK_NEAR(crv_fpe(&q, q.lmc + e), crv_fpe(&q, q.lmc - e), 1e-9, "Fpe continuous at lmc");
    CHECK_REL(crv_dfpe(&q, q.lmc - e), crv_dfpe(&q, q.lmc + e), 1e-9, "Fpe slope at lmc");
    CHECK_NEAR(crv_kt(&q, q.Ftc - e), crv_kt(&q, q.Ftc + e), 1e-9, "Kt continuous at Ftc");

    /* inverses */
    double worst = 0;
    for (double lt = q.lts + 1e-4; lt < 0.7; lt += 1e-3)
        worst = fmax(worst, fabs(crv_lt(&q, crv_ft(&q, lt)) - lt));
    CHECK(worst < 1e-12, "lt(Ft(lt)) = lt: worst %g cm", worst);
    worst = 0;
    for (double v = -1.5; v <= 1.5; v += 0.01)
        worst = fmax(worst, fabs(crv_fv_inv(crv_fv(v)) - v));
    CHECK(worst < 1e-12, "Fv inverse round-trips: worst %g", worst);
    CHECK_NEAR(crv_vnorm(&p, crv_vmuscle(&p, 0.3)), 0.3, 1e-15, "velocity normalization");
    /* dFl and dFpe against centred differences */
    for (double lm = 3.0; lm < 5.5; lm += 0.37) {
        double h = 1e-6;
        CHECK_NEAR(crv_dfl(&p, lm), (crv_fl(&p, lm + h) - crv_fl(&p, lm - h)) / (2 * h), 1e-6,
                   "dFl");
        if (fabs(lm - p.lms) > 1e-3 && fabs(lm - p.lmc) > 1e-3)
            CHECK_REL(crv_dfpe(&p, lm), (crv_fpe(&p, lm + h) - crv_fpe(&p, lm - h)) / (2 * h),
                      1e-6, "dFpe");
    }
}

static void test_equilibrium(void)
{
    sim_config c = defaults();
    const prm_values *p = &c.prm[0];
    double lm, ft;
    CHECK(eq_muscle(p, p->a0, p->ltmp, &lm, &ft) == EQ_OK, "resting muscle solves");
    double r1 = ft - (p->a0 * p->Fmax * crv_fl(p, lm) + crv_fpe(p, lm));
    double r2 = lm + crv_lt(p, ft) - p->ltmp;
    CHECK(fabs(r1) < 1e-10, "force balance residual %g gt", r1);
    CHECK(fabs(r2) < 1e-10, "path residual %g cm", r2);
    for (double th = 1; th <= 30; th += 7) {
        double ag, ant, torque;
        CHECK(eq_step_levels(p, th, &ag, &ant) == EQ_OK, "step levels for %g deg", th);
        CHECK(eq_torque(p, th, ag, ant, &torque) == EQ_OK && fabs(torque) < 1e-10,
              "torque residual at %g deg: %g gt", th, torque);
        CHECK(ag > p->a0 && ant < p->a0 && fabs((ag - p->a0) - (p->a0 - ant)) < 1e-12 + (ant == 0) * 1,
              "reciprocal innervation %g %g", ag, ant);
        double back;
        CHECK(eq_rest(p, ag, ant, &back) == EQ_OK && fabs(back - th) < 1e-9,
              "rest position of the step levels %g vs %g", back, th);
    }
    double ag, ant;
    CHECK(eq_step_levels(p, 45.0, &ag, &ant) == EQ_NOROOT, "45 deg cannot be held with a <= 1");
    /* one level given: the other holds the target with it */
    double other, torque;
    CHECK(eq_step_other(p, 10.0, 0, 0.3, &other) == EQ_OK, "antagonist level for step_ag 0.3");
    CHECK(eq_torque(p, 10.0, 0.3, other, &torque) == EQ_OK && fabs(torque) < 1e-10,
          "step_ag 0.3 with the solved antagonist %g holds 10 deg (%g)", other, torque);
    CHECK(eq_step_other(p, 10.0, 1, 0.05, &other) == EQ_OK &&
              eq_torque(p, 10.0, other, 0.05, &torque) == EQ_OK && fabs(torque) < 1e-10,
          "agonist level for step_ant 0.05: %g (%g)", other, torque);

    /* At rest with no pulse the state stays at rest (both models). */
    c.input.initial = INP_INITIAL_EQUILIBRIUM;
    c.input.amplitude = 0.0;
    c.input.pulse_ag = c.input.pulse_ant = c.input.step_ag = c.input.step_ant = p->a0;
    for (int m = 0; m < SIM_NMODELS; m++) {
        trj_traj *t = trj_new(4096);
        sim_result r;
        CHECK(sim_run(&c, m, &r, t) == SIM_OK, "%s at rest runs: %s", sim_model_names[m],
              r.message);
        double wth = 0, ww = 0, wf = 0;
        for (size_t i = 0; i < t->n; i++) {
            const double *row = trj_row(t, i);
            wth = fmax(wth, fabs(row[TRJ_THETA]));
            ww = fmax(ww, fabs(row[TRJ_DTHETA]));
            wf = fmax(wf, fabs(row[TRJ_FT1] - trj_row(t, 0)[TRJ_FT1]));
        }
        CHECK(wth < 1e-9 && ww < 1e-7 && wf < 1e-7, "%s stays at rest: |theta| %g, |w| %g, dFt %g",
              sim_model_names[m], wth, ww, wf);
        trj_free(t);
    }
}

static sim_metrics metrics_at(sim_config *c, int m, double rtol, double atol)
{
    sim_result r;
    c->rtol = rtol, c->atol = atol;
    if (sim_run(c, m, &r, NULL) != SIM_OK)
        r.m.peak_velocity = NAN;
    return r.m;
}

/* The default tolerances against the criterion (halving them moves
 * peak velocity by < 0.01 %) and every metric against a run at rtol 1e-10,
 * atol 1e-12.  Measured at the defaults (rtol 1e-5, atol 1e-7), 10 deg:
 * halving moves the peak by 5e-6 (complete) and 1.2e-6 (reduced) relative;
 * against the tight run, peak velocity 2.7e-6 / 3.6e-7 relative, t_peak
 * 9e-8 / 1.1e-6 s (the peak is flat), duration < 1e-7 s, positions < 8e-6
 * deg, forces < 3e-5 gt.  The bounds below leave a factor of 3-10. */
static void test_convergence(void)
{
    sim_config c = defaults();
    double rtol = c.rtol, atol = c.atol;
    for (int m = 0; m < SIM_NMODELS; m++) {
        const char *name = sim_model_names[m];
        sim_metrics d = metrics_at(&c, m, rtol, atol), h = metrics_at(&c, m, rtol / 2, atol / 2);
        sim_metrics x = metrics_at(&c, m, 1e-10, 1e-12);
        CHECK(fabs(d.peak_velocity - h.peak_velocity) / h.peak_velocity < 1e-4,
              "%s: halving tolerances moves peak velocity by %.2g %%", name,
              100 * fabs(d.peak_velocity - h.peak_velocity) / h.peak_velocity);
        CHECK(fabs(d.peak_velocity - x.peak_velocity) / x.peak_velocity < 1e-5,
              "%s: peak velocity %.10g vs %.10g at rtol 1e-10", name, d.peak_velocity,
              x.peak_velocity);
        CHECK_NEAR(d.t_peak, x.t_peak, 5e-6, "t_peak vs rtol 1e-10");
        CHECK_NEAR(d.duration, x.duration, 1e-6, "duration vs rtol 1e-10");
        CHECK_NEAR(d.skewness, x.skewness, 1e-4, "skewness vs rtol 1e-10");
        CHECK_NEAR(d.amplitude, x.amplitude, 5e-5, "amplitude vs rtol 1e-10");
        CHECK_NEAR(d.final_position, x.final_position, 5e-5, "final position vs rtol 1e-10");
        CHECK_NEAR(d.glissade, x.glissade, 5e-5, "glissade vs rtol 1e-10");
        CHECK_NEAR(d.overshoot, x.overshoot, 5e-5, "overshoot vs rtol 1e-10");
        CHECK_NEAR(d.peak_force_ag, x.peak_force_ag, 3e-4, "peak_force_ag vs rtol 1e-10");
        CHECK_NEAR(d.peak_force_ant, x.peak_force_ant, 3e-4, "peak_force_ant vs rtol 1e-10");
        CHECK_NEAR(d.min_force_ant, x.min_force_ant, 3e-4, "min_force_ant vs rtol 1e-10");
    }
}

/* Classical Runge-Kutta, fixed step h, on the complete model's right-hand
 * side: independent of CVODE's error control and interpolation. */
static void rk4(mdl_ctx *ctx, double *y, double t0, double t1, double h, N_Vector yv,
                N_Vector kv)
{
    int n = 10;
    double *yy = N_VGetArrayPointer(yv), *k = N_VGetArrayPointer(kv);
    long steps = lround((t1 - t0) / h);
    ctx->tin = 0.5 * (t0 + t1); /* [t0, t1] lies inside one piece of the input */
    for (long s = 0; s < steps; s++) {
        double t = t0 + (double)s * h, k1[10], k2[10], k3[10], k4[10];
        for (int i = 0; i < n; i++) yy[i] = y[i];
        mdl_complete.rhs(t, yv, kv, (void *)ctx);
        for (int i = 0; i < n; i++) k1[i] = k[i], yy[i] = y[i] + 0.5 * h * k1[i];
        mdl_complete.rhs(t + 0.5 * h, yv, kv, (void *)ctx);
        for (int i = 0; i < n; i++) k2[i] = k[i], yy[i] = y[i] + 0.5 * h * k2[i];
        mdl_complete.rhs(t + 0.5 * h, yv, kv, (void *)ctx);
        for (int i = 0; i < n; i++) k3[i] = k[i], yy[i] = y[i] + h * k3[i];
        mdl_complete.rhs(t + h, yv, kv, (void *)ctx);
        for (int i = 0; i < n; i++) k4[i] = k[i];
        for (int i = 0; i < n; i++) y[i] += h / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    }
}

static void test_against_rk4(void)
{
    sim_config c = defaults();
    c.rtol = 1e-10, c.atol = 1e-12;
    trj_traj *t = trj_new(4096);
    sim_result r;
    CHECK(sim_run(&c, SIM_COMPLETE, &r, t) == SIM_OK, "complete runs");
    const prm_values *p = &c.prm[0];
    inp_pulse u = {0, 0.022, p->a0, 1.0, 0.0, r.step_ag, r.step_ant, p->tau_act, p->tau_deact};
    mdl_ctx ctx = {p, &u, 0.0, NULL}; /* the complete model has no private state */
    SUNContext sun;
    SUNContext_Create(NULL, &sun);
    N_Vector yv = N_VNew_Serial(10, sun), kv = N_VNew_Serial(10, sun);
    double y[10];
    mdl_complete.initial(&ctx, NULL, y);
    double h = 1e-6, worst_th = 0, worst_w = 0;
    /* grid points every 1e-4 s; 0.022 s is a grid point, so RK4 steps land on the edge */
    for (size_t i = 1; i < t->n && i <= 1000; i++) {
        rk4(&ctx, y, (double)(i - 1) * 1e-4, (double)i * 1e-4, h, yv, kv);
        worst_th = fmax(worst_th, fabs(y[0] - trj_row(t, i)[TRJ_THETA]));
        worst_w = fmax(worst_w, fabs(y[1] - trj_row(t, i)[TRJ_DTHETA]));
    }
    CHECK(worst_th < 1e-6, "CVODE (rtol 1e-10) vs RK4 (h 1 us): theta within %g deg", worst_th);
    CHECK(worst_w < 1e-4, "CVODE vs RK4: velocity within %g deg/s", worst_w);
    /* and the analytic Jacobian against differences of the right-hand side,
     * at states on every branch of the curves (none within a difference
     * step of a knee) */
    SUNMatrix J = SUNDenseMatrix(10, 10, sun);
    double *yy = N_VGetArrayPointer(yv);
    const double states[][10] = {{3, 200, 4.1, -5, 4.3, 3, 35, 15, 0.6, 0.05},
                                 {-8, -450, 3.6, 12, 5.2, -9, 55, 2, 1.0, 0.0},
                                 {12, 30, 4.9, -60, 3.65, 80, 28, 31, 0.02, 0.9},
                                 {0.5, -5, 5.6, 1, 4.7, -1, 90, 29.9, 0.3, 0.3}};
    double worst = 0;
    for (size_t st = 0; st < sizeof states / sizeof states[0]; st++) {
        const double *ys = states[st];
        for (int i = 0; i < 10; i++) yy[i] = ys[i];
        mdl_complete.jac(0.01, yv, NULL, J, &ctx, NULL, NULL, NULL);
        for (int j = 0; j < 10; j++) {
            double f1[10], f0[10], hj = 1e-6 * fmax(1.0, fabs(ys[j]));
            for (int i = 0; i < 10; i++) yy[i] = ys[i];
            yy[j] = ys[j] + hj;
            mdl_complete.rhs(0.01, yv, kv, &ctx);
            memcpy(f1, N_VGetArrayPointer(kv), sizeof f1);
            yy[j] = ys[j] - hj;
            mdl_complete.rhs(0.01, yv, kv, &ctx);
            memcpy(f0, N_VGetArrayPointer(kv), sizeof f0);
            for (int i = 0; i < 10; i++) {
                double fd = (f1[i] - f0[i]) / (2 * hj), an = SM_ELEMENT_D(J, i, j);
                worst = fmax(worst, fabs(fd - an) / fmax(1.0, fabs(an)));
            }
        }
    }
    CHECK(worst < 1e-5, "analytic Jacobian vs differences: worst relative %g", worst);
    SUNMatDestroy(J);
    N_VDestroy(yv);
    N_VDestroy(kv);
    SUNContext_Free(&sun);
    trj_free(t);
}

/* M x = b with M = I - gamma J by dense LU with partial pivoting (SUNDIALS's
 * own routines), the reference for the structured solve. */
static void dense_solve(SUNMatrix J, double gamma, const double *b, double *x)
{
    double a[10][10], *cols[10];
    sunindextype piv[10];
    for (int j = 0; j < 10; j++) {
        cols[j] = a[j];
        for (int i = 0; i < 10; i++)
            a[j][i] = (i == j) - gamma * SM_ELEMENT_D(J, i, j);
    }
    memcpy(x, b, 10 * sizeof(double));
    SUNDlsMat_denseGETRF(cols, 10, 10, piv);
    SUNDlsMat_denseGETRS(cols, 10, piv, x);
}

/* The complete model's structured Newton solve (model.h lin_*) against the
 * dense LU, and by its residual, over states that take every branch of the
 * curves (slack, exponential and linear muscle; both tendon regions; both
 * signs of the velocities) and steps from 1 ns to 10 ms; then the pivot
 * check at a gamma where a muscle's pivot vanishes; then whole runs with
 * either solver. */
static void test_structured_solve(void)
{
    sim_config c = defaults();
    const prm_values *p = &c.prm[0];
    inp_pulse u = {0, 0.022, p->a0, 1.0, 0.0, 0.3, 0.05, p->tau_act, p->tau_deact};
    mdl_ctx ctx = {p, &u, 0.01, NULL};
    SUNContext sun;
    SUNContext_Create(NULL, &sun);
    N_Vector yv = N_VNew_Serial(10, sun);
    SUNMatrix J = SUNDenseMatrix(10, 10, sun);
    double *y = N_VGetArrayPointer(yv);
    const double states[][10] = {
        {0, 0, 4, 0, 4, 0, 20, 20, 0.17, 0.17},
        {3, 200, 4.1, -5, 4.3, 3, 35, 15, 0.6, 0.05},
        {-8, -450, 3.6, 12, 5.2, -9, 55, 2, 1.0, 0.0},
        {12, 30, 4.9, -60, 3.65, 80, 28, 31, 0.02, 0.9},
        {0.5, -5, 5.6, 1, 4.7, -1, 90, 29.9, 0.3, 0.3},
    };
    const double gammas[] = {1e-9, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2};
    double worst = 0, worst_res = 0;
    int fails = 0;
    srand(7);
    for (size_t s = 0; s < sizeof states / sizeof states[0]; s++)
        for (size_t g = 0; g < sizeof gammas / sizeof gammas[0]; g++) {
            memcpy(y, states[s], sizeof states[s]);
            double jz[MDL_MAXLIN], f[MDL_MAXLIN], b[10], x[10], xd[10];
            mdl_complete.jac(0, yv, NULL, J, &ctx, NULL, NULL, NULL);
            mdl_complete.lin_jac(&ctx, y, jz);
            if (mdl_complete.lin_factor(jz, gammas[g], f) != 0) {
                fails++;
                continue;
            }
            for (int i = 0; i < 10; i++)
                b[i] = (double)rand() / RAND_MAX - 0.5;
            memcpy(x, b, sizeof b);
            mdl_complete.lin_solve(f, x);
            dense_solve(J, gammas[g], b, xd);
            double xn = 0, dn = 0, rn = 0, mn = 0;
            for (int i = 0; i < 10; i++) {
                double r = b[i] - x[i], row = 1.0;
                for (int j = 0; j < 10; j++) {
                    r += gammas[g] * SM_ELEMENT_D(J, i, j) * x[j];
                    row += fabs(gammas[g] * SM_ELEMENT_D(J, i, j));
                }
                xn = fmax(xn, fabs(xd[i]));
                dn = fmax(dn, fabs(x[i] - xd[i]));
                rn = fmax(rn, fabs(r));
                mn = fmax(mn, row);
            }
            worst = fmax(worst, dn / xn);
            worst_res = fmax(worst_res, rn / (mn * xn));
        }
    CHECK(fails == 0, "structured solve: %d of the factorizations refused", fails);
    CHECK(worst < 1e-11, "structured vs dense LU: worst relative difference %g", worst);
    CHECK(worst_res < 1e-14, "structured solve: worst scaled residual %g", worst_res);

    /* Bpm = 0 and a fully active muscle far down the descending
     * force-length limb (6.5 cm: the active stiffness -69 gt/cm outweighs
     * the passive +42), not moving: d(dlm')/dlm > 0 and d(dlm')/d(dlm) = 0,
     * so the muscle's pivot 1 - gamma^2 J_VL vanishes at 1/sqrt(J_VL). */
    prm_values q = *p;
    q.Bpm = 0;
    mdl_ctx qctx = ctx;
    qctx.p = &q;
    const double rest[10] = {0, 0, 6.5, 0, 4, 0, 60, 20, 1.0, 0.17};
    memcpy(y, rest, sizeof rest);
    mdl_complete.jac(0, yv, NULL, J, &qctx, NULL, NULL, NULL);
    double jvl = SM_ELEMENT_D(J, 3, 2);
    CHECK(jvl > 0, "descending limb: J_VL %g > 0", jvl);
    if (jvl > 0) {
        double jz[MDL_MAXLIN], f[MDL_MAXLIN];
        mdl_complete.lin_jac(&qctx, y, jz);
        CHECK(mdl_complete.lin_factor(jz, 1.0 / sqrt(jvl), f) > 0,
              "a vanishing pivot is refused (recoverable)");
        CHECK(mdl_complete.lin_factor(jz, 0.5 / sqrt(jvl), f) == 0,
              "at half that gamma the pivot is 0.75 and accepted");
    }
    SUNMatDestroy(J);
    N_VDestroy(yv);
    SUNContext_Free(&sun);

    /* whole runs: the two solvers give the same solution to well within
     * the tolerance (the factorizations differ only by rounding) */
    sim_metrics run[2];
    for (int dense = 0; dense < 2; dense++) {
        sim_config d = defaults();
        d.dense_lin = dense;
        sim_result r;
        CHECK(sim_run(&d, SIM_COMPLETE, &r, NULL) == SIM_OK, "complete, %s solve",
              dense ? "dense" : "structured");
        run[dense] = r.m;
    }
    const sim_metrics *st = &run[0], *dn = &run[1];
    CHECK(fabs(dn->peak_velocity - st->peak_velocity) < 1e-7 * st->peak_velocity,
          "peak velocity, structured vs dense: %.12g vs %.12g", st->peak_velocity,
          dn->peak_velocity);
    CHECK_NEAR(dn->amplitude, st->amplitude, 1e-8, "amplitude, structured vs dense");
    CHECK_NEAR(dn->glissade, st->glissade, 1e-8, "glissade, structured vs dense");
    CHECK_NEAR(dn->peak_force_ag, st->peak_force_ag, 1e-7, "peak force, structured vs dense");
}

/* The engine's fast paths are the ones that run: the integrator calls the
 * complete model's structured solve (and not with dense_lin), runs the
 * reduced model by Newton's method proper (not with dense_lin), and the
 * solvers' own vectors, the ones they pass to the model, carry the kernels
 * of vec.h (and not with plain_vec).  Through copies of the models whose
 * callbacks count. */
static long lin_solves, tuned_calls, plain_calls;

static void counting_solve(const double *f, double *b)
{
    lin_solves++;
    mdl_complete.lin_solve(f, b);
}

static void count_ops(N_Vector v)
{
    if (v->ops->nvlinearsum == N_VLinearSum_Serial)
        plain_calls++;
    else
        tuned_calls++;
}

static int counting_rhs(double t, N_Vector y, N_Vector yd, void *ud)
{
    count_ops(y), count_ops(yd);
    return mdl_complete.rhs(t, y, yd, ud);
}

static int counting_res(double t, N_Vector y, N_Vector yp, N_Vector r, void *ud)
{
    count_ops(y), count_ops(yp), count_ops(r);
    return mdl_reduced.res(t, y, yp, r, ud);
}

static void test_fast_paths_run(void)
{
    sim_config c = defaults();
    sim_result r;
    sim_run(&c, SIM_COMPLETE, &r, NULL);
    const prm_values *p = &c.prm[0];
    inp_pulse u = {0, 0.022, p->a0, 1.0, 0.0, r.step_ag, r.step_ant, p->tau_act, p->tau_deact};
    mdl_model cm = mdl_complete, rm = mdl_reduced;
    cm.lin_solve = counting_solve;
    cm.rhs = counting_rhs;
    rm.res = counting_res;
    itg_work *w = itg_work_new();
    char err[160];
    for (int variant = 0; variant < 2; variant++) {
        itg_opts o = {0.05, 1e-4, c.rtol, c.atol, 0, variant, variant};
        itg_output out = {NULL, NULL, NULL};
        itg_stats st;
        for (int m = 0; m < 2; m++) {
            const mdl_model *model = m ? &rm : &cm;
            mdl_ctx ctx;
            CHECK(mdl_ctx_init(&ctx, model, m ? &c.prm[1] : p, &u) == 0, "context");
            double y0[MDL_MAXN];
            model->initial(&ctx, NULL, y0);
            lin_solves = tuned_calls = plain_calls = 0;
            CHECK(itg_run(w, model, &ctx, y0, &o, &out, &st, err, sizeof err) == ITG_OK, "%s: %s",
                  model->name, err);
            if (!m)
                CHECK(variant ? lin_solves == 0 : lin_solves > st.steps,
                      "%s solve: %ld structured solves in %ld steps", variant ? "dense" : "structured",
                      lin_solves, st.steps);
            else /* Newton proper forms a matrix per iteration; modified Newton keeps one */
                CHECK(variant ? st.jac_evals < st.steps / 2 : st.jac_evals > st.steps,
                      "reduced, %s: %ld Newton matrices in %ld steps",
                      variant ? "library LU, modified Newton" : "Newton proper", st.jac_evals,
                      st.steps);
            CHECK(variant ? tuned_calls == 0 && plain_calls > 0 : plain_calls == 0 && tuned_calls > 0,
                  "%s, %s kernels: the solver's vectors had tuned ops %ld times, library ops %ld",
                  model->name, variant ? "library" : "tuned", tuned_calls, plain_calls);
            mdl_ctx_release(&ctx, model);
        }
    }
    itg_work_free(w);
}

/* The complete model with M -> 0 and Bpm = 0 approaches the reduced model
 * with the same globe viscosity.  The approach is slow (about sqrt(M)): the
 * massless limit leaves a fast muscle oscillation at sqrt(980 Kt G / M)
 * whose only damping is the force-velocity curve, and that damping is
 * proportional to v^2, zero at isometric.  Measured: peak velocity differs
 * by 1.2 % at M/10, 0.27 % at M/100, 0.055 % at M/1000. */
static void test_mass_limit(void)
{
    char err[256];
    sim_config c;
    sim_config_defaults(&c);
    sim_set_number(&c, "params.Bpm", 0.0, err, sizeof err); /* Bg_reduced = Bg + 0 = Bg */
    sim_config_finalize(&c, err, sizeof err);
    CHECK_NEAR(c.prm[SIM_REDUCED].Bg_red_eff, c.prm[SIM_COMPLETE].Bg, 0.0, "same globe viscosity");
    sim_result red;
    trj_traj *tr = trj_new(4096), *tc = trj_new(4096);
    CHECK(sim_run(&c, SIM_REDUCED, &red, tr) == SIM_OK, "reduced, Bpm 0: %s", red.message);
    double prev = INFINITY;
    for (double f = 0.01; f >= 0.0009; f /= 10) {
        sim_config cm = c;
        cm.prm[SIM_COMPLETE].M = 0.748 * f;
        sim_result com;
        CHECK(sim_run(&cm, SIM_COMPLETE, &com, tc) == SIM_OK, "complete, M %g: %s", 0.748 * f,
              com.message);
        double rel = fabs(com.m.peak_velocity - red.m.peak_velocity) / red.m.peak_velocity;
        double dth = 0;
        for (size_t i = 0; i < tc->n && i < tr->n; i++)
            dth = fmax(dth, fabs(trj_row(tc, i)[TRJ_THETA] - trj_row(tr, i)[TRJ_THETA]));
        CHECK(rel < prev, "difference shrinks with M: %g at M = %g", rel, 0.748 * f);
        prev = rel;
        if (f < 0.005) {
            CHECK(rel < 1e-3, "M/1000: peak velocity within 0.1 %% of reduced (%.3g %%)", 100 * rel);
            CHECK(dth < 0.05, "M/1000: position within 0.05 deg of reduced (%g)", dth);
        }
    }
    trj_free(tr);
    trj_free(tc);
}

static void test_plausibility(void)
{
    sim_config c = defaults();
    c.input.matched = 1;
    for (int m = 0; m < SIM_NMODELS; m++) {
        sim_result r;
        CHECK(sim_run(&c, m, &r, NULL) == SIM_OK, "%s matched 10 deg: %s", sim_model_names[m],
              r.message);
        /* spec section 11 at A = 10: Inchingolo 333 deg/s, exponential fits 432-532 */
        double lo = 1000 * 10 / (18 + 1.2 * 10), hi = 700 * (1 - exp(-10.0 / 7));
        if (m == SIM_COMPLETE)
            CHECK(r.m.peak_velocity >= lo && r.m.peak_velocity <= hi,
                  "complete 10 deg peak velocity %g in the main-sequence band [%g, %g]",
                  r.m.peak_velocity, lo, hi);
        CHECK(fabs(r.m.amplitude - 10) < 0.5, "%s lands within 0.5 deg: %g", sim_model_names[m],
              r.m.amplitude);
        CHECK(r.m.pulse_width > 0.020 && r.m.pulse_width < 0.025 + 0.002 * m,
              "%s matched width %g s near Clark's 20-25 ms", sim_model_names[m], r.m.pulse_width);
    }
}

/* Both models on every amplitude 0.5-40 deg; above the hold limit (about
 * 36.5 deg with step_ag <= 1) with full reciprocal step levels (1, 0). */
static void test_robustness(void)
{
    double amps[] = {0.5, 1, 2, 5, 10, 15, 20, 25, 30, 35, 38, 40};
    for (size_t i = 0; i < sizeof amps / sizeof amps[0]; i++) {
        sim_config c = defaults();
        c.input.amplitude = amps[i];
        /* Up to 30 deg matched widths.  Above, the over-damped reduced model
         * creeps for more than 0.2 s (its antagonist on the passive branch
         * leaves out a Fmax Fl, so it settles short of the static target:
         * 34.7 deg for 35) and no width lands it; use a long fixed pulse. */
        if (amps[i] <= 30) {
            c.input.matched = 1;
        } else {
            c.t_end = 0.4;
            c.input.pulse_width = 0.15;
        }
        if (amps[i] >= 36.5)
            c.input.step_ag = 1.0, c.input.step_ant = 0.0;
        for (int m = 0; m < SIM_NMODELS; m++) {
            sim_result r;
            int st = sim_run(&c, m, &r, NULL);
            CHECK(st == SIM_OK, "%s %g deg: %s", sim_model_names[m], amps[i], r.message);
            CHECK(r.m.steps < 5000, "%s %g deg: %ld steps", sim_model_names[m], amps[i],
                  r.m.steps);
        }
    }
}

/* The reduced model at tolerances other than the defaults.  (1) A muscle velocity u crossing zero fast stopped IDA at tight
 * tolerances (IDA_CONV_FAIL at 0.5 ms: 1 deg, a 0.2 ms pulse, or the 1 deg
 * matched width at rtol 1e-8); the explicit bridge carries it across.
 * (2) With the tendon curve's printed jump at Ftc the agonist force slides
 * along the knee for about 15 us (19 deg, 15.5 ms pulse, 34.4 ms); switching
 * at the knee itself made the final position depend on the tolerance by
 * 0.008 deg, or cost 40,000 steps at rtol 1e-8; the hysteresis band makes it
 * agree to 2e-5 deg from rtol 1e-4 to 1e-9. */
static void test_tight_tolerances(void)
{
    static const double tols[][2] = {{1e-8, 1e-10}, {1e-9, 1e-11}};
    for (int k = 0; k < 2; k++) {
        sim_config c = defaults();
        c.t_end = 0.3;
        c.input.amplitude = 1;
        c.rtol = tols[k][0], c.atol = tols[k][1];
        sim_result r;
        c.input.pulse_width = 2e-4;
        CHECK(sim_run(&c, SIM_REDUCED, &r, NULL) == SIM_OK, "reduced, 0.2 ms pulse, rtol %g: %s",
              c.rtol, r.message);
        c.input.matched = 1;
        CHECK(sim_run(&c, SIM_REDUCED, &r, NULL) == SIM_OK, "reduced, 1 deg matched, rtol %g: %s",
              c.rtol, r.message);
    }
    /* (3) IDA failed with |u| = 0.012 at the last good state
     * (5 deg, rtol 1e-8); a muscle held near isometric for 2 ms made IDA fail
     * after every bridge (12.9 deg, a 27.22 ms pulse, rtol 1e-9: 1,000
     * bridges, then failure); the explicit start reached the end of a piece
     * and IDA was asked for a zero-length one (IDA_ILL_INPUT). */
    struct { double amp, width, t_end, rtol, atol; int init; double onset; } cs[] = {
        {5, 0.022, 0.2, 1e-8, 1e-10, INP_INITIAL_THESIS, 0},
        {12.9, 0.02722, 0.3, 1e-9, 1e-11, INP_INITIAL_THESIS, 0},
        {10, 0.022, 0.0322011, 1e-5, 1e-7, INP_INITIAL_THESIS, 0},
        {0.5, 1e-7, 0.2, 1e-5, 1e-7, INP_INITIAL_EQUILIBRIUM, 0.03},
    };
    double ref129 = NAN;
    for (size_t i = 0; i < sizeof cs / sizeof cs[0]; i++) {
        sim_config c = defaults();
        c.input.amplitude = cs[i].amp, c.input.pulse_width = cs[i].width;
        c.t_end = cs[i].t_end, c.rtol = cs[i].rtol, c.atol = cs[i].atol;
        c.input.initial = cs[i].init, c.input.pulse_onset = cs[i].onset;
        sim_result r;
        CHECK(sim_run(&c, SIM_REDUCED, &r, NULL) == SIM_OK, "reduced %g deg, width %g, rtol %g: %s",
              cs[i].amp, cs[i].width, cs[i].rtol, r.message);
        if (i == 1) {
            ref129 = r.m.final_position;
            CHECK(r.m.steps < 10000, "12.9 deg at rtol 1e-9 in %ld steps", r.m.steps);
        }
    }
    {
        sim_config c = defaults();
        c.input.amplitude = 12.9, c.input.pulse_width = 0.02722, c.t_end = 0.3;
        sim_result r;
        sim_run(&c, SIM_REDUCED, &r, NULL);
        CHECK_NEAR(r.m.final_position, ref129, 1e-5, "12.9 deg: default vs rtol 1e-9 (bridged)");
    }

    sim_config c = defaults();
    c.t_end = 0.3;
    c.input.amplitude = 19;
    c.input.pulse_width = 0.0155;
    sim_result d, x;
    CHECK(sim_run(&c, SIM_REDUCED, &d, NULL) == SIM_OK, "19 deg, default tolerances: %s",
          d.message);
    c.rtol = 1e-9, c.atol = 1e-11;
    CHECK(sim_run(&c, SIM_REDUCED, &x, NULL) == SIM_OK, "19 deg, rtol 1e-9: %s", x.message);
    CHECK_NEAR(d.m.final_position, x.m.final_position, 1e-4,
               "19 deg final position through the tendon knee, default vs rtol 1e-9");
    CHECK(x.m.steps < 5000, "19 deg at rtol 1e-9 in %ld steps (no chattering at the knee)",
          x.m.steps);
}

/* The reduced model's safety net for a crossing no root reported: a branch
 * the state is clearly beyond is put right, one inside the band is not. */
static void test_fix_branches(void)
{
    sim_config c = defaults();
    const prm_values *p = &c.prm[SIM_REDUCED];
    inp_pulse u = {0};
    mdl_ctx ctx;
    if (mdl_ctx_init(&ctx, &mdl_reduced, p, &u) != 0) {
        CHECK(0, "reduced model context");
        return;
    }
    mdl_reduced_state *b = ctx.state;
    CHECK(b && b->active[0] == 1 && b->tlin[0] == 0 && b->preg[0] == 1,
          "a new branch state: active, nonlinear tendon, exponential passive muscle");
    double y[8] = {0, 0, p->Ftc * 0.99, p->Ftc * 1.01, 0.5, 0.5, 0, 0};
    mdl_reduced.init_branches(&ctx, 0.0, y);
    CHECK(mdl_reduced.fix_branches(&ctx, y) == 0, "consistent branches: nothing to fix");
    b->tlin[0] = 1; /* linear tendon at 0.99 Ftc: beyond the band */
    CHECK(mdl_reduced.fix_branches(&ctx, y) == 1 && b->tlin[0] == 0,
          "a tendon left on the linear branch below the band is put right");
    y[F1_INDEX] = p->Ftc * (1 - 1e-4); /* inside the band */
    b->tlin[0] = 1;
    CHECK(mdl_reduced.fix_branches(&ctx, y) == 0 && b->tlin[0] == 1,
          "inside the hysteresis band the branch stays");
    y[A1_INDEX] = p->c * 0.5;
    b->active[0] = 1;
    CHECK(mdl_reduced.fix_branches(&ctx, y) >= 1 && b->active[0] == 0,
          "an active branch below c is put right");
    mdl_ctx_release(&ctx, &mdl_reduced);
}

/* Pieces that start from rest: the equilibrium initial state, and a pulse
 * onset after the muscles have relaxed (from rest the reduced model's DAE
 * cannot leave u = 0 by itself: model_reduced.c). */
static void test_start_from_rest(void)
{
    for (int k = 0; k < 4; k++) {
        sim_config c = defaults();
        c.input.initial = k & 1 ? INP_INITIAL_EQUILIBRIUM : INP_INITIAL_THESIS;
        c.input.pulse_onset = k & 2 ? 0.03 : 0.0;
        c.t_end = 0.25;
        c.input.matched = k == 3;
        for (int m = 0; m < SIM_NMODELS; m++) {
            sim_result r;
            int st = sim_run(&c, m, &r, NULL);
            CHECK(st == SIM_OK, "%s, initial %s, onset %g: %s", sim_model_names[m],
                  k & 1 ? "equilibrium" : "thesis", c.input.pulse_onset, r.message);
            CHECK(st != SIM_OK || fabs(r.m.final_position - 10) < 0.5,
                  "%s from rest ends near 10 deg: %g", sim_model_names[m], r.m.final_position);
        }
    }
}

/* Model identity: one table (sim.h SIM_MODELS) gives the indices, the
 * names, the rows that integrate them and the masks. */
static void test_model_table(void)
{
    unsigned all = 0;
    for (int m = 0; m < SIM_NMODELS; m++) {
        const mdl_model *row = sim_model_row(m);
        CHECK(row && !strcmp(row->name, sim_model_names[m]), "model %d: row %s, name %s", m,
              row ? row->name : "NULL", sim_model_names[m]);
        CHECK(sim_model_find(sim_model_names[m]) == m, "sim_model_find(%s)", sim_model_names[m]);
        CHECK(sim_models_parse(sim_model_names[m]) == SIM_MASK(m), "mask of %s",
              sim_model_names[m]);
        CHECK(strstr(sim_model_list(), sim_model_names[m]) != NULL, "%s listed in '%s'",
              sim_model_names[m], sim_model_list());
        for (int q = 0; q < m; q++)
            CHECK(strcmp(sim_model_names[q], sim_model_names[m]), "names unique");
        all |= SIM_MASK(m);
        /* a parameter path for this model only */
        char path[64];
        int which = -2;
        snprintf(path, sizeof path, "params.%s.Kg", sim_model_names[m]);
        CHECK(!strcmp(sim_param_key(path, &which), "Kg") && which == m, "%s", path);
        CHECK(sim_path_valid(path), "%s is a setting", path);
    }
    int which = -2;
    CHECK(all == SIM_ALL_MODELS && sim_models_parse("both") == SIM_ALL_MODELS, "both");
    CHECK(sim_model_find("nonsense") == -1 && sim_models_parse("nonsense") == 0, "unknown model");
    CHECK(!strcmp(sim_param_key("params.Kg", &which), "Kg") && which == -1, "params.Kg");
    CHECK(sim_param_key("input.amplitude", &which) == NULL, "not a parameter");
    size_t n, np, ns, nparam = 0;
    const char *const *paths = sim_paths(&n);
    prm_table(&np);
    prm_switches(&ns); /* derive_tendon, derive_passive */
    for (size_t i = 0; i < n; i++)
        nparam += !strncmp(paths[i], "params.", 7);
    CHECK(nparam == (np + ns) * (1 + SIM_NMODELS), "%zu parameter paths for %zu keys and %zu switches",
          nparam, np, ns);
    sim_config c;
    sim_config_defaults(&c);
    CHECK(c.models == SIM_ALL_MODELS, "every model runs by default");
}

/* IDA's Newton matrix is factored by integrate.c's own dense LU, the
 * library's elimination compiled here: it must change the time, not one
 * bit of a result.  With the model's Jacobian the driver runs Newton's
 * method proper, which the library's solver (dense_lin) does not; so the
 * model runs here without it (res_jac NULL: IDA's modified Newton and
 * difference quotients, both ways), through itg_run, every grid row
 * compared.  A default run, a tight tolerance and the tendon knee. */
typedef struct grid_rows {
    double y[4096][8];
    long n;
} grid_rows;

static int keep_row(void *data, double t, const double *y)
{
    (void)t;
    grid_rows *g = data;
    if (g->n >= 4096)
        return 1;
    memcpy(g->y[g->n++], y, sizeof g->y[0]);
    return 0;
}

static void test_dae_dense_lu(void)
{
    struct { double amp, width, t_end, rtol, atol; } cs[] = {
        {10, 0.022, 0.2, 1e-5, 1e-7}, {1, 2e-4, 0.3, 1e-8, 1e-10}, {19, 0.0155, 0.3, 1e-5, 1e-7}};
    static grid_rows g[2];
    mdl_model dq = mdl_reduced;
    dq.res_jac = NULL;
    itg_work *w = itg_work_new();
    for (size_t i = 0; w && i < sizeof cs / sizeof cs[0]; i++) {
        sim_config c = defaults();
        c.input.amplitude = cs[i].amp, c.input.pulse_width = cs[i].width;
        sim_result r;
        sim_run(&c, SIM_REDUCED, &r, NULL); /* for the step levels */
        const prm_values *p = &c.prm[SIM_REDUCED];
        inp_pulse u = {.t1 = 0, .t2 = cs[i].width, .a0 = p->a0, .pulse_ag = 1, .pulse_ant = 0,
                       .step_ag = r.step_ag, .step_ant = r.step_ant, .tau_act = p->tau_act,
                       .tau_deact = p->tau_deact};
        itg_stats st[2];
        for (int dense = 0; dense < 2; dense++) {
            mdl_ctx ctx;
            char err[160];
            if (mdl_ctx_init(&ctx, &dq, p, &u) != 0) {
                CHECK(0, "context");
                break;
            }
            double y0[MDL_MAXN];
            dq.initial(&ctx, NULL, y0);
            itg_opts o = {cs[i].t_end, 1e-4, cs[i].rtol, cs[i].atol, 0, dense, 0};
            itg_output out = {keep_row, NULL, &g[dense]};
            g[dense].n = 0;
            CHECK(itg_run(w, &dq, &ctx, y0, &o, &out, &st[dense], err, sizeof err) == ITG_OK,
                  "reduced %g deg, %s LU: %s", cs[i].amp, dense ? "library" : "our", err);
            mdl_ctx_release(&ctx, &dq);
        }
        CHECK(st[0].steps == st[1].steps && st[0].rhs_calls == st[1].rhs_calls &&
                  st[0].jac_evals == st[1].jac_evals,
              "reduced %g deg, rtol %g: our LU and the library's, steps %ld vs %ld", cs[i].amp,
              cs[i].rtol, st[0].steps, st[1].steps);
        CHECK(g[0].n == g[1].n && g[0].n > 1000 &&
                  memcmp(g[0].y, g[1].y, (size_t)g[0].n * sizeof g[0].y[0]) == 0,
              "reduced %g deg: %ld grid rows identical", cs[i].amp, g[0].n);
    }
    itg_work_free(w);
}

/* The reduced model's analytic Newton matrix (res_jac) against central
 * differences of res(): column j of dF/dy + cj dF/dy' is the difference of
 * the residuals at (y +/- h e_j, y' +/- cj h e_j) over 2h.  On every branch
 * of both muscles (active or passive, tendon linear or not, the three
 * passive regions: 12 x 12 combinations; a branch is evaluated wherever the
 * state is, as IDA does within a piece), at five states from rest to mid
 * saccade (one tendon above Ftc, one force below zero), two values of cj,
 * before and after the pulse's end (tau).  Tolerance: 1e-6 of the entry
 * plus 1e-8 of the row's largest (central differences with h = 1e-6
 * relative: truncation about 1e-12, rounding about 1e-10 of the row). */
static void test_reduced_jacobian(void)
{
    sim_config c = defaults();
    const prm_values *p = &c.prm[SIM_REDUCED];
    inp_pulse u = {.t1 = 0, .t2 = 0.022, .a0 = p->a0, .pulse_ag = 1, .pulse_ant = 0,
                   .step_ag = 0.3, .step_ant = 0.05, .tau_act = p->tau_act,
                   .tau_deact = p->tau_deact};
    mdl_ctx ctx;
    SUNContext sun;
    if (mdl_ctx_init(&ctx, &mdl_reduced, p, &u) != 0 || SUNContext_Create(NULL, &sun) != 0) {
        CHECK(0, "reduced model context");
        return;
    }
    N_Vector yv = N_VNew_Serial(8, sun), ypv = N_VNew_Serial(8, sun);
    N_Vector rp = N_VNew_Serial(8, sun), rm = N_VNew_Serial(8, sun);
    SUNMatrix J = SUNDenseMatrix(8, 8, sun);
    double *y = N_VGetArrayPointer(yv), *yp = N_VGetArrayPointer(ypv);
    static const double states[][8] = {
        {0, 0, 20, 20, 0.17, 0.17, 0.1, -0.1},
        {5, 400, 55, 8, 0.8, 0.05, -0.2, 0.09},
        {10, -30, 35, 2, 0.3, 0.008, 0.02, -0.005},
        {-3, 100, 25, 45, 0.5, 0.5, -0.6, 0.4},
        {2, 10, -0.5, 10, 0.2, 0.2, 0.05, 0.05},
    };
    static const double yps[8] = {300, -2e4, 1e3, -500, 10, -3, 0.5, -0.2};
    mdl_reduced_state *b = ctx.state;
    double worst = 0.0, worst_solve = 0.0;
    long bad = 0, entries = 0, refused = 0;
    for (size_t k = 0; k < sizeof states / sizeof states[0]; k++)
        for (int combo = 0; combo < 144; combo++)
            for (int q = 0; q < 4; q++) {
                double cj = q & 1 ? 1e5 : 1e3;
                ctx.tin = q & 2 ? 0.03 : 0.01;
                for (int m = 0; m < 2; m++) {
                    int v = m ? combo / 12 : combo % 12;
                    b->active[m] = v & 1, b->tlin[m] = (v >> 1) & 1, b->preg[m] = v / 4;
                }
                memcpy(y, states[k], sizeof states[k]);
                memcpy(yp, yps, sizeof yps);
                mdl_reduced.res_jac(0.0, cj, yv, ypv, NULL, J, &ctx, NULL, NULL, NULL);
                /* the structured solve (dae_factor/dae_solve) of J x = b:
                 * the residual against the matrix, relative to |J| |x| + |b| */
                double f[MDL_MAXLIN], x[8], rhs[8];
                for (int i = 0; i < 8; i++)
                    rhs[i] = x[i] = sin(1.0 + i + combo + k);
                if (mdl_reduced.dae_factor(&ctx, cj, y, f) != 0) {
                    refused++;
                } else {
                    mdl_reduced.dae_solve(f, x);
                    for (int i = 0; i < 8; i++) {
                        double r = -rhs[i], size = fabs(rhs[i]);
                        for (int j = 0; j < 8; j++) {
                            r += SM_ELEMENT_D(J, i, j) * x[j];
                            size += fabs(SM_ELEMENT_D(J, i, j) * x[j]);
                        }
                        worst_solve = fmax(worst_solve, fabs(r) / size);
                    }
                }
                double fd[8][8];
                int ok = 1;
                for (int j = 0; j < 8; j++) {
                    double h = 1e-6 * fmax(1.0, fabs(states[k][j]));
                    y[j] = states[k][j] + h, yp[j] = yps[j] + cj * h;
                    ok &= mdl_reduced.res(0.0, yv, ypv, rp, &ctx) == 0;
                    y[j] = states[k][j] - h, yp[j] = yps[j] - cj * h;
                    ok &= mdl_reduced.res(0.0, yv, ypv, rm, &ctx) == 0;
                    y[j] = states[k][j], yp[j] = yps[j];
                    for (int i = 0; i < 8; i++)
                        fd[i][j] = (NV_Ith_S(rp, i) - NV_Ith_S(rm, i)) / (2 * h);
                }
                if (!ok) {
                    bad++;
                    continue;
                }
                for (int i = 0; i < 8; i++) {
                    double rowmax = 0.0;
                    for (int j = 0; j < 8; j++)
                        rowmax = fmax(rowmax, fabs(SM_ELEMENT_D(J, i, j)));
                    for (int j = 0; j < 8; j++) {
                        double an = SM_ELEMENT_D(J, i, j);
                        double e = fabs(an - fd[i][j]) / (1e-6 * fabs(an) + 1e-8 * rowmax);
                        entries++;
                        if (e > worst)
                            worst = e;
                        if (e > 1.0 && bad++ < 5)
                            CHECK(0, "state %zu, branches %d, cj %g, tin %g: J[%d][%d] %.10g, "
                                  "differences %.10g", k, combo, cj, ctx.tin, i, j, an, fd[i][j]);
                    }
                }
            }
    CHECK(bad == 0 && entries == 5L * 144 * 4 * 64,
          "analytic Jacobian within tolerance of central differences: %ld entries, %ld bad, "
          "worst %.3g of the tolerance", entries, bad, worst);
    CHECK(refused == 0 && worst_solve < 1e-13,
          "structured Newton solve: %ld of %ld refused, worst residual %.3g of |J| |x| + |b|",
          refused, 5L * 144 * 4, worst_solve);

    /* A strongly active agonist far on the descending limb (lm about 5.97
     * at theta = -100 deg, a = 1, lengthening at u = 1.5): the
     * constraint's dFt coefficient -1 + |dFact/dlm + dFpe/dlm| / (G Kt) is
     * positive, and at one cj the Newton matrix's own term cancels it.
     * That pivot is refused (the integrator then solves with pivoting); a
     * cj 10 % away is accepted. */
    b->active[0] = 1, b->tlin[0] = 1, b->preg[0] = 2;
    b->active[1] = 0, b->tlin[1] = 0, b->preg[1] = 1;
    double ys[8] = {-100, 0, 40, 5, 1.0, 0.05, 1.5, 0.0};
    memcpy(y, ys, sizeof ys);
    double f[MDL_MAXLIN], lo = 1e-3, hi = 1e9;
    /* the cj where that coefficient, J(U1,F1) - J(U1,U1) J(F1,F1) / J(F1,U1)
     * (u1 eliminated by the tendon row), changes sign: by bisection */
    double cu = NAN;
    {
        double pm[2];
        for (int e = 0; e < 2; e++) {
            double cj = e ? hi : lo;
            mdl_reduced.res_jac(0.0, cj, yv, ypv, NULL, J, &ctx, NULL, NULL, NULL);
            pm[e] = SM_ELEMENT_D(J, 6, 2) -
                    SM_ELEMENT_D(J, 6, 6) / SM_ELEMENT_D(J, 2, 6) * SM_ELEMENT_D(J, 2, 2);
        }
        if (pm[0] * pm[1] < 0) {
            for (int it = 0; it < 200; it++) {
                double mid = sqrt(lo * hi);
                mdl_reduced.res_jac(0.0, mid, yv, ypv, NULL, J, &ctx, NULL, NULL, NULL);
                double pmid = SM_ELEMENT_D(J, 6, 2) -
                              SM_ELEMENT_D(J, 6, 6) / SM_ELEMENT_D(J, 2, 6) * SM_ELEMENT_D(J, 2, 2);
                if (pmid * pm[0] > 0)
                    lo = mid, pm[0] = pmid;
                else
                    hi = mid;
            }
            cu = lo;
        }
    }
    CHECK(isfinite(cu), "descending limb: the agonist's pivot changes sign at some cj");
    if (isfinite(cu)) {
        CHECK(mdl_reduced.dae_factor(&ctx, cu, y, f) > 0,
              "a cancelling pivot (cj %.6g) is refused", cu);
        CHECK(mdl_reduced.dae_factor(&ctx, 1.1 * cu, y, f) == 0 &&
                  mdl_reduced.dae_factor(&ctx, 0.9 * cu, y, f) == 0,
              "10 %% either side of it, accepted");
    }
    SUNMatDestroy(J);
    N_VDestroy(yv), N_VDestroy(ypv), N_VDestroy(rp), N_VDestroy(rm);
    SUNContext_Free(&sun);
    mdl_ctx_release(&ctx, &mdl_reduced);
}

/* A stall without a failure (integrate.c, HSTALL): job 5571 of the shipped
 * Sobol study at rtol 1e-5.  The agonist's u1 crosses zero 7 us after the
 * pulse's end; with IDA's difference-quotient Jacobian (as at 3149b25) IDA
 * accepted ever shorter steps, down to 1e-19 s where t no longer moves,
 * and spent the 50,000-step budget ("stalled at t = 0.0232999 s").  The
 * analytic Jacobian happens to pass this crossing; the model without it
 * (res_jac NULL) is run through itg_run to show the bridge carries it.
 * Both agree with rtol 1e-9. */
static void test_stall_without_failure(void)
{
    static const struct { const char *key; double v; } job[] = {
        {"params.Jg", 4.866608758539183e-05}, {"params.M", 0.9234117184918207},
        {"params.Bg", 0.014619336101217593}, {"params.Bpm", 0.05115538415140469},
        {"params.Kg", 0.8264057890012355}, {"params.kpm", 0.8571932155161842},
        {"params.kml", 0.10872019562045587}, {"params.kme", 0.0458605772462883},
        {"params.Fmax", 85.0890163798965}, {"params.Vmax", 5494.628394524691},
        {"params.w", 0.6056631063693058}, {"params.ks", 1.9778016424191651},
        {"params.tau_act", 0.010371431607321737}, {"params.tau_deact", 0.004576506354872587},
        {"input.width_error", 0.0012929687499999998}};
    sim_result r[2];
    for (int k = 0; k < 2; k++) {
        sim_config c;
        char err[256];
        sim_config_defaults(&c);
        for (size_t i = 0; i < sizeof job / sizeof job[0]; i++)
            CHECK(sim_set_number(&c, job[i].key, job[i].v, err, sizeof err) == SIM_OK, "%s", err);
        c.rtol = k ? 1e-9 : 1e-5, c.atol = k ? 1e-11 : 1e-7;
        CHECK(sim_config_finalize(&c, err, sizeof err) == SIM_OK, "%s", err);
        CHECK(sim_run(&c, SIM_REDUCED, &r[k], NULL) == SIM_OK, "Sobol job 5571, rtol %g: %s",
              c.rtol, r[k].message);
    }
    CHECK(r[0].m.steps < 1000, "job 5571 at rtol 1e-5 in %ld steps", r[0].m.steps);
    CHECK(fabs(r[0].m.peak_velocity - r[1].m.peak_velocity) < 2e-5 * r[1].m.peak_velocity,
          "job 5571 peak velocity, rtol 1e-5 vs 1e-9: %.9g vs %.9g", r[0].m.peak_velocity,
          r[1].m.peak_velocity);
    CHECK_NEAR(r[0].m.final_position, r[1].m.final_position, 1e-5,
               "job 5571 final position, rtol 1e-5 vs 1e-9");
    CHECK_NEAR(r[0].m.duration, r[1].m.duration, 1e-6, "job 5571 duration, rtol 1e-5 vs 1e-9");

    sim_config c;
    char err[256];
    sim_config_defaults(&c);
    for (size_t i = 0; i < sizeof job / sizeof job[0]; i++)
        sim_set_number(&c, job[i].key, job[i].v, err, sizeof err);
    sim_config_finalize(&c, err, sizeof err);
    const prm_values *p = &c.prm[SIM_REDUCED];
    inp_pulse u = {.t1 = 0, .t2 = r[0].m.pulse_width, .a0 = p->a0, .pulse_ag = 1, .pulse_ant = 0,
                   .step_ag = r[0].step_ag, .step_ant = r[0].step_ant, .tau_act = p->tau_act,
                   .tau_deact = p->tau_deact};
    mdl_model dq = mdl_reduced;
    dq.res_jac = NULL;
    mdl_ctx ctx;
    itg_work *w = itg_work_new();
    if (!w || mdl_ctx_init(&ctx, &dq, p, &u) != 0) {
        CHECK(0, "integrator and context");
        itg_work_free(w);
        return;
    }
    double y0[MDL_MAXN];
    dq.initial(&ctx, NULL, y0);
    itg_opts o = {0.2, 1e-4, 1e-5, 1e-7, 0, 0, 0};
    itg_output out = {NULL, NULL, NULL};
    itg_stats st;
    int rc = itg_run(w, &dq, &ctx, y0, &o, &out, &st, err, sizeof err);
    CHECK(rc == ITG_OK && st.steps < 1000,
          "job 5571, difference-quotient Jacobian, rtol 1e-5: rc %d in %ld steps: %s", rc,
          st.steps, err);
    mdl_ctx_release(&ctx, &dq);
    itg_work_free(w);
}

/* The integrator's fallback where the structured solve refuses a pivot:
 * a copy of the model whose dae_factor always refuses runs on the dense
 * LU of res_jac's matrix, and agrees with the structured runs to well
 * within the tolerance (the two eliminations differ by rounding only). */
static int refuse_factor(const mdl_ctx *ctx, double cj, const double *y, double *f)
{
    (void)ctx, (void)cj, (void)y, (void)f;
    return 1;
}

static void test_newton_fallback(void)
{
    sim_config c = defaults();
    sim_result r;
    sim_run(&c, SIM_REDUCED, &r, NULL);
    const prm_values *p = &c.prm[SIM_REDUCED];
    inp_pulse u = {.t1 = 0, .t2 = 0.022, .a0 = p->a0, .pulse_ag = 1, .pulse_ant = 0,
                   .step_ag = r.step_ag, .step_ant = r.step_ant, .tau_act = p->tau_act,
                   .tau_deact = p->tau_deact};
    mdl_model fb = mdl_reduced;
    fb.dae_factor = refuse_factor;
    static grid_rows g[2];
    itg_work *w = itg_work_new();
    for (int k = 0; w && k < 2; k++) {
        const mdl_model *m = k ? &fb : &mdl_reduced;
        mdl_ctx ctx;
        char err[160];
        itg_stats st;
        if (mdl_ctx_init(&ctx, m, p, &u) != 0) {
            CHECK(0, "context");
            break;
        }
        double y0[MDL_MAXN];
        m->initial(&ctx, NULL, y0);
        itg_opts o = {0.2, 1e-4, c.rtol, c.atol, 0, 0, 0};
        itg_output out = {keep_row, NULL, &g[k]};
        g[k].n = 0;
        CHECK(itg_run(w, m, &ctx, y0, &o, &out, &st, err, sizeof err) == ITG_OK,
              "reduced, %s solve: %s", k ? "dense fallback" : "structured", err);
        mdl_ctx_release(&ctx, m);
    }
    double worst = 0.0;
    for (long i = 0; i < g[0].n && g[0].n == g[1].n; i++)
        worst = fmax(worst, fabs(g[0].y[i][0] - g[1].y[i][0]));
    CHECK(g[0].n == 2001 && g[1].n == 2001 && worst < 1e-6,
          "structured and dense-fallback runs: theta within %.3g deg over %ld rows", worst, g[0].n);
    itg_work_free(w);
}

/* derive_tendon / derive_passive: prm_finalize() computes kte, ltc (kme,
 * lmc) by spec section 2's relations from the others, for any of them
 * varied; an explicit derived constant is refused, naming it; with ktl
 * varied the reduced model's continuity check no longer refuses; and a
 * derived run is the run with the same values set by hand, bit for bit. */
static void test_derive(void)
{
    prm_values p;
    char err[256];
    prm_defaults(&p);
    prm_set(&p, "ktl", 1.2, err, sizeof err);
    prm_set(&p, "Ftc", 35.0, err, sizeof err);
    prm_set(&p, "ks", 2.8, err, sizeof err);
    prm_set(&p, "lts", 0.22, err, sizeof err);
    prm_set(&p, "kml", 0.1, err, sizeof err);
    prm_set(&p, "Fmc", 24.0, err, sizeof err);
    prm_set(&p, "kpm", 1.05, err, sizeof err);
    CHECK(prm_set_switch(&p, "derive_tendon", 1, err, sizeof err) == PRM_OK, "derive_tendon on");
    CHECK(prm_set_switch(&p, "derive_passive", 1, err, sizeof err) == PRM_OK, "derive_passive on");
    CHECK(prm_finalize(&p, err, sizeof err) == PRM_OK, "finalize with derive: %s", err);
    double G = 180.0 / (M_PI * 1.24);
    CHECK_REL(p.kte, (2.8 - 1.2) / 35.0, 1e-12, "kte = (ks - ktl)/Ftc");
    CHECK_REL(p.ltc, 0.22 + log(2.8 / 1.2) / (p.kte * G), 1e-12, "ltc = lts + ln(ks/ktl)/(kte G)");
    CHECK_REL(p.kme, (1.05 - 0.1) / 24.0, 1e-12, "kme = (kpm - kml)/Fmc");
    CHECK_REL(p.lmc, 3.7 + log(1.05 / 0.1) / (p.kme * G), 1e-12, "lmc = lms + ln(kpm/kml)/(kme G)");
    prm_residual r[8];
    int nr = prm_residuals(&p, r, 8);
    for (int i = 0; i < 4 && i < nr; i++)
        CHECK(fabs(r[i].residual) <= 1e-12 * fabs(r[i].printed), "residual of %s: %g", r[i].relation,
              r[i].residual);
    /* the curves are continuous at the knees to rounding */
    CHECK_NEAR(crv_lt_branch(&p, p.Ftc, 1), crv_lt_branch(&p, p.Ftc, 0), 1e-14, "lt(Ftc) one value");
    CHECK_NEAR(crv_fpe(&p, p.lmc * (1 - 1e-13)), crv_fpe(&p, p.lmc), 1e-9, "Fpe continuous at lmc");
    prm_values again = p;
    CHECK(prm_finalize(&again, err, sizeof err) == PRM_OK && again.kte == p.kte && again.ltc == p.ltc,
          "a second finalize changes nothing");

    /* an explicit derived constant: refused, named first */
    static const char *const derived[] = {"kte", "ltc", "kme", "lmc"};
    for (int i = 0; i < 4; i++) {
        prm_values q;
        prm_defaults(&q);
        prm_set_switch(&q, i < 2 ? "derive_tendon" : "derive_passive", 1, err, sizeof err);
        prm_set(&q, derived[i], i % 2 ? 0.6 + 4.0 * (i / 2) : 0.035, err, sizeof err);
        err[0] = '\0';
        int rc = prm_finalize(&q, err, sizeof err);
        char want[32];
        snprintf(want, sizeof want, "parameter '%s' is set", derived[i]);
        CHECK(rc == PRM_ERANGE && !strncmp(err, want, strlen(want)), "%s set with its switch: %s",
              derived[i], err);
    }
    prm_defaults(&p);
    prm_set(&p, "ktl", 2.6, err, sizeof err);
    prm_set_switch(&p, "derive_tendon", 1, err, sizeof err);
    CHECK(prm_finalize(&p, err, sizeof err) == PRM_ERANGE && strstr(err, "needs 'ks' > 'ktl'"),
          "ks < ktl refused with derive_tendon: %s", err);
    CHECK(prm_set_switch(&p, "derive_tendn", 1, err, sizeof err) == PRM_EUNKNOWN, "unknown switch");

    /* ktl varied: refused as a jump without the switch, runs with it */
    sim_config c;
    sim_config_defaults(&c);
    CHECK(sim_set(&c, "params.ktl", "1.2", err, sizeof err) == SIM_OK, "ktl 1.2");
    CHECK(sim_config_finalize(&c, err, sizeof err) == SIM_EVALUE && strstr(err, "jumps by"),
          "ktl 1.2 alone: the jump refused");
    sim_config_defaults(&c);
    sim_set(&c, "params.ktl", "1.2", err, sizeof err);
    CHECK(sim_set(&c, "params.derive_tendon", "true", err, sizeof err) == SIM_OK, "switch by path");
    CHECK(sim_set(&c, "params.derive_tendon", "yes", err, sizeof err) == SIM_EVALUE,
          "a switch is true or false: %s", err);
    CHECK(sim_set_number(&c, "params.reduced.derive_tendon", 1.0, err, sizeof err) == SIM_EVALUE,
          "a switch is not a number");
    CHECK(sim_config_finalize(&c, err, sizeof err) == SIM_OK, "ktl 1.2 with derive_tendon: %s", err);
    sim_config byhand;
    sim_config_defaults(&byhand);
    char text[40];
    sim_set(&byhand, "params.ktl", "1.2", err, sizeof err);
    snprintf(text, sizeof text, "%.17g", c.prm[0].kte);
    sim_set(&byhand, "params.kte", text, err, sizeof err);
    snprintf(text, sizeof text, "%.17g", c.prm[0].ltc);
    sim_set(&byhand, "params.ltc", text, err, sizeof err);
    CHECK(sim_config_finalize(&byhand, err, sizeof err) == SIM_OK, "by hand: %s", err);
    for (int m = 0; m < SIM_NMODELS; m++) {
        sim_result a, b;
        sim_run(&c, m, &a, NULL);
        sim_run(&byhand, m, &b, NULL);
        CHECK(a.status == SIM_OK && b.status == SIM_OK &&
                  a.m.peak_velocity == b.m.peak_velocity &&
                  a.m.duration == b.m.duration && a.m.glissade == b.m.glissade,
              "%s model: derived = set by hand, bit for bit (%.9g deg/s)", sim_model_names[m],
              a.m.peak_velocity);
    }
    /* per-model scoping: the switch in one model only */
    sim_config_defaults(&c);
    sim_set(&c, "params.reduced.derive_tendon", "true", err, sizeof err);
    sim_set(&c, "params.complete.kte", "0.03", err, sizeof err);
    CHECK(sim_config_finalize(&c, err, sizeof err) == SIM_OK && c.prm[SIM_COMPLETE].kte == 0.03 &&
              fabs(c.prm[SIM_REDUCED].kte - 1.0 / 30.0) < 1e-15,
          "params.reduced.derive_tendon with params.complete.kte: %s", err);
}

int main(void)
{
    test_model_table();
    test_curves();
    test_equilibrium();
    test_convergence();
    test_against_rk4();
    test_structured_solve();
    test_dae_dense_lu();
    test_reduced_jacobian();
    test_newton_fallback();
    test_fast_paths_run();
    test_mass_limit();
    test_plausibility();
    test_robustness();
    test_start_from_rest();
    test_tight_tolerances();
    test_stall_without_failure();
    test_fix_branches();
    test_derive();
    return check_done("model");
}
