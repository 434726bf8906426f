/* unit_vec.c - the vector kernels of vec.c against SUNDIALS's own serial
 * kernels, bit for bit: every tuned op, every special case of its
 * coefficients (1, -1, 0, a == b, a == -b, other) and every aliasing of its
 * arguments the library distinguishes; then whole runs of both models with
 * and without the tuned kernels (metrics and trajectories identical). */
#include "check.h"
#include "job/sim.h"
#include "plant/traj.h"
#include "solve/vec.h"

#include <nvector/nvector_serial.h>
#include <stdlib.h>
#include <string.h>

enum { NV = 6, LEN = 13 }; /* 13: odd, so no kernel can rely on pairs */

static SUNContext sun;
static N_Vector tv[NV], rv[NV]; /* tuned, reference (the library's ops) */
static int fails;

static void fill(void)
{
    for (int k = 0; k < NV; k++)
        for (int i = 0; i < LEN; i++) {
            /* mixed signs and magnitudes, some zeros (inv, masks) */
            double x = ((double)rand() / RAND_MAX - 0.5) * pow(10.0, rand() % 7 - 3);
            if (rand() % 11 == 0)
                x = 0.0;
            NV_Ith_S(tv[k], i) = NV_Ith_S(rv[k], i) = x;
        }
}

/* every vector equal bit for bit, and the scalar results too */
static void same(const char *what, double t, double r)
{
    int ok = memcmp(&t, &r, sizeof t) == 0 || (isnan(t) && isnan(r));
    for (int k = 0; k < NV; k++)
        ok = ok && memcmp(NV_DATA_S(tv[k]), NV_DATA_S(rv[k]), LEN * sizeof(double)) == 0;
    if (!ok)
        fails++;
    CHECK(ok, "%s: tuned kernel differs from the library's", what);
}

static void test_kernels(void)
{
    const double coef[] = {1.0, -1.0, 0.0, 2.5, -2.5, 0.3};
    const int nc = sizeof coef / sizeof coef[0];
    char what[96];
    /* linear sum: every coefficient pair and every aliasing of z */
    for (int ia = 0; ia < nc; ia++)
        for (int ib = 0; ib < nc; ib++)
            for (int alias = 0; alias < 4; alias++) {
                double a = coef[ia], b = coef[ib];
                int x = 0, y = alias == 3 ? 0 : 1, z = alias == 1 ? 0 : alias == 2 ? 1 : 2;
                fill();
                N_VLinearSum(a, tv[x], b, tv[y], tv[z]);
                N_VLinearSum_Serial(a, rv[x], b, rv[y], rv[z]);
                snprintf(what, sizeof what, "linear sum a %g b %g alias %d", a, b, alias);
                same(what, 0, 0);
            }
    /* a == b and a == -b with other values */
    double pairs[][2] = {{0.7, 0.7}, {0.7, -0.7}, {-3, -3}, {0, 0}};
    for (int p = 0; p < 4; p++) {
        fill();
        N_VLinearSum(pairs[p][0], tv[0], pairs[p][1], tv[1], tv[2]);
        N_VLinearSum_Serial(pairs[p][0], rv[0], pairs[p][1], rv[1], rv[2]);
        same("linear sum a == +-b", 0, 0);
    }
    for (int ic = 0; ic < nc; ic++)
        for (int alias = 0; alias < 2; alias++) {
            double c = coef[ic];
            int z = alias ? 0 : 1;
            fill();
            N_VScale(c, tv[0], tv[z]);
            N_VScale_Serial(c, rv[0], rv[z]);
            same("scale", 0, 0);
            fill();
            N_VAddConst(tv[0], c, tv[z]);
            N_VAddConst_Serial(rv[0], c, rv[z]);
            same("add const", 0, 0);
            fill();
            N_VConst(c, tv[z]);
            N_VConst_Serial(c, rv[z]);
            same("const", 0, 0);
        }
    for (int alias = 0; alias < 2; alias++) {
        int z = alias ? 0 : 2;
        fill();
        N_VProd(tv[0], tv[1], tv[z]);
        N_VProd_Serial(rv[0], rv[1], rv[z]);
        same("prod", 0, 0);
        fill();
        N_VDiv(tv[0], tv[1], tv[z]);
        N_VDiv_Serial(rv[0], rv[1], rv[z]);
        same("div", 0, 0);
        fill();
        N_VAbs(tv[0], tv[z]);
        N_VAbs_Serial(rv[0], rv[z]);
        same("abs", 0, 0);
        fill();
        N_VInv(tv[0], tv[z]);
        N_VInv_Serial(rv[0], rv[z]);
        same("inv", 0, 0);
    }
    for (int rep = 0; rep < 20; rep++) {
        fill();
        same("max norm", N_VMaxNorm(tv[0]), N_VMaxNorm_Serial(rv[0]));
        same("wrms norm", N_VWrmsNorm(tv[0], tv[1]), N_VWrmsNorm_Serial(rv[0], rv[1]));
        same("wrms norm mask", N_VWrmsNormMask(tv[0], tv[1], tv[2]),
             N_VWrmsNormMask_Serial(rv[0], rv[1], rv[2]));
    }
    /* fused: linear combination of 1..5 vectors, z apart or X[0], c[0] 1 or not */
    for (int nvec = 1; nvec <= 5; nvec++)
        for (int alias = 0; alias < 2; alias++)
            for (int first = 0; first < 2; first++) {
                double c[5] = {first ? 1.0 : 0.4, -1.0, 2.0, 1.0, -0.25};
                N_Vector X[5], R[5];
                for (int k = 0; k < nvec; k++)
                    X[k] = tv[k], R[k] = rv[k];
                int z = alias ? 0 : 5;
                fill();
                int a = N_VLinearCombination(nvec, c, X, tv[z]);
                int b = N_VLinearCombination_Serial(nvec, c, R, rv[z]);
                snprintf(what, sizeof what, "linear combination n %d alias %d c0 %g", nvec, alias,
                         c[0]);
                same(what, a, b);
            }
    /* scale-add-multi and scale-vector-array: Z apart or Z == Y (== X) */
    for (int nvec = 1; nvec <= 3; nvec++)
        for (int alias = 0; alias < 2; alias++) {
            double a[3] = {1.0, -2.0, 0.5};
            N_Vector Y[3], Z[3], RY[3], RZ[3];
            for (int k = 0; k < nvec; k++) {
                Y[k] = tv[1 + k], RY[k] = rv[1 + k];
                Z[k] = alias ? Y[k] : tv[4 + k % 2], RZ[k] = alias ? RY[k] : rv[4 + k % 2];
            }
            fill();
            int p = N_VScaleAddMulti(nvec, a, tv[0], Y, alias ? Y : Z);
            int q = N_VScaleAddMulti_Serial(nvec, a, rv[0], RY, alias ? RY : RZ);
            same("scale add multi", p, q);
            fill();
            p = N_VScaleVectorArray(nvec, a, Y, alias ? Y : Z);
            q = N_VScaleVectorArray_Serial(nvec, a, RY, alias ? RY : RZ);
            same("scale vector array", p, q);
        }
}

/* Whole runs: the tuned kernels change the time, not one bit of a result. */
static void test_runs(void)
{
    char err[256];
    for (int m = 0; m < SIM_NMODELS; m++) {
        sim_result r[2];
        trj_traj *t[2] = {trj_new(4096), trj_new(4096)};
        for (int plain = 0; plain < 2; plain++) {
            sim_config c;
            sim_config_defaults(&c);
            sim_set(&c, "input.pulse_width", "matched", err, sizeof err);
            sim_config_finalize(&c, err, sizeof err);
            c.plain_vec = plain;
            CHECK(sim_run(&c, m, &r[plain], t[plain]) == SIM_OK, "%s runs: %s",
                  sim_model_names[m], r[plain].message);
        }
        r[0].m.cpu_seconds = r[1].m.cpu_seconds = 0;
        CHECK(memcmp(&r[0].m, &r[1].m, sizeof r[0].m) == 0,
              "%s: metrics with tuned and library kernels identical (peak %.17g vs %.17g)",
              sim_model_names[m], r[0].m.peak_velocity, r[1].m.peak_velocity);
        CHECK(t[0]->n == t[1]->n && t[0]->n > 0 &&
                  memcmp(trj_row(t[0], 0), trj_row(t[1], 0),
                         t[0]->n * TRJ_NCOL * sizeof(double)) == 0,
              "%s: trajectories identical", sim_model_names[m]);
        trj_free(t[0]);
        trj_free(t[1]);
    }
}

int main(void)
{
    SUNContext_Create(NULL, &sun);
    srand(11);
    for (int k = 0; k < NV; k++) {
        tv[k] = N_VNew_Serial(LEN, sun);
        rv[k] = N_VNew_Serial(LEN, sun);
        N_VEnableFusedOps_Serial(tv[k], SUNTRUE);
        CHECK(vec_tune(tv[k]) == 0, "a serial vector is tuned");
    }
    /* the table holds this file's kernels, and a clone (the solvers' work
     * vectors) inherits them */
    N_Vector clone = N_VClone(tv[0]);
    CHECK(tv[0]->ops->nvlinearsum != N_VLinearSum_Serial &&
              tv[0]->ops->nvwrmsnorm != N_VWrmsNorm_Serial &&
              tv[0]->ops->nvlinearcombination != N_VLinearCombination_Serial,
          "vec_tune replaces the library's kernels");
    CHECK(clone && clone->ops->nvlinearsum == tv[0]->ops->nvlinearsum &&
              clone->ops->nvscaleaddmulti == tv[0]->ops->nvscaleaddmulti,
          "a clone carries the tuned kernels");
    N_VDestroy(clone);
    test_kernels();
    CHECK(fails == 0, "%d kernel comparisons differ", fails);
    test_runs();
    for (int k = 0; k < NV; k++) {
        N_VDestroy(tv[k]);
        N_VDestroy(rv[k]);
    }
    SUNContext_Free(&sun);
    return check_done("vec");
}
