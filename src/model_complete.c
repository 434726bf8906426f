/* model_complete.c - the complete model: 10 states, muscle mass and
 * viscosity (spec section 5, eq 4.12-4.15).
 *
 * x = [theta, dtheta, lm1, dlm1, lm2, dlm2, Ft1, Ft2, a1, a2]
 * Units: deg, deg/s, cm, cm/s, gt; M in g, so 980/M turns gt into cm/s^2. */
#include "curves.h"
#include "model.h"
#include "traj.h"

#include <math.h>
#include <sunmatrix/sunmatrix_dense.h>

enum { TH, W, L1, V1, L2, V2, F1, F2, A1, A2 };

static const char *const names[] = {"theta", "dtheta", "lm1", "dlm1", "lm2",
                                    "dlm2",  "Ft1",    "Ft2", "a1",   "a2"};

static void initial(const mdl_ctx *ctx, const double rest[2], double *y)
{
    const prm_values *p = ctx->p;
    double lm = rest ? rest[0] : p->lmp, ft = rest ? rest[1] : p->Ft0;
    double y0[] = {0, 0, lm, 0, lm, 0, ft, ft, p->a0, p->a0};
    for (int i = 0; i < 10; i++)
        y[i] = y0[i];
}

static int rhs(double t, N_Vector yv, N_Vector ydotv, void *user_data)
{
    (void)t; /* the input is read at ctx->tin */
    const mdl_ctx *ctx = user_data;
    const prm_values *p = ctx->p;
    const double *y = N_VGetArrayPointer(yv);
    double *yd = N_VGetArrayPointer(ydotv);
    const double G = p->G, k = 980.0 / p->M, tau = inp_tau(ctx->u, ctx->tin);

    double v1 = G * y[V1] / p->Vmax, v2 = G * y[V2] / p->Vmax;
    double fact1 = y[A1] * p->Fmax * crv_fl(p, y[L1]) * (1.0 + v1 * v1 * v1);
    double fact2 = y[A2] * p->Fmax * crv_fl(p, y[L2]) * (1.0 + v2 * v2 * v2);

    yd[TH] = y[W];
    yd[W] = (y[F1] - y[F2] - p->Bg * y[W] - p->Kg * y[TH]) / p->Jg;
    yd[L1] = y[V1];
    yd[V1] = k * (y[F1] - fact1 - crv_fpe(p, y[L1]) - p->Bpm * G * y[V1]);
    yd[L2] = y[V2];
    yd[V2] = k * (y[F2] - fact2 - crv_fpe(p, y[L2]) - p->Bpm * G * y[V2]);
    yd[F1] = crv_kt(p, y[F1]) * (-y[W] - G * y[V1]);
    yd[F2] = crv_kt(p, y[F2]) * (y[W] - G * y[V2]);
    yd[A1] = (inp_n(ctx->u, 0, ctx->tin) - y[A1]) / tau;
    yd[A2] = (inp_n(ctx->u, 1, ctx->tin) - y[A2]) / tau;
    return 0;
}

static int jac(double t, N_Vector yv, N_Vector fy, SUNMatrix J, void *user_data, N_Vector t1,
               N_Vector t2, N_Vector t3)
{
    (void)t, (void)fy, (void)t1, (void)t2, (void)t3;
    const mdl_ctx *ctx = user_data;
    const prm_values *p = ctx->p;
    const double *y = N_VGetArrayPointer(yv);
    const double G = p->G, k = 980.0 / p->M, tau = inp_tau(ctx->u, ctx->tin);
    SUNMatZero(J);
#define S(i, j, v) SM_ELEMENT_D(J, i, j) = (v)
    S(TH, W, 1.0);
    S(W, TH, -p->Kg / p->Jg);
    S(W, W, -p->Bg / p->Jg);
    S(W, F1, 1.0 / p->Jg);
    S(W, F2, -1.0 / p->Jg);
    for (int m = 0; m < 2; m++) {
        int L = m ? L2 : L1, V = m ? V2 : V1, F = m ? F2 : F1, A = m ? A2 : A1;
        double v = G * y[V] / p->Vmax, fv = 1.0 + v * v * v;
        double fl = crv_fl(p, y[L]);
        S(L, V, 1.0);
        S(V, L, -k * (y[A] * p->Fmax * crv_dfl(p, y[L]) * fv + crv_dfpe(p, y[L])));
        S(V, V, -k * (y[A] * p->Fmax * fl * 3.0 * v * v * G / p->Vmax + p->Bpm * G));
        S(V, F, k);
        S(V, A, -k * p->Fmax * fl * fv);
        double kt = crv_kt(p, y[F]), dkt = crv_dkt(p, y[F]);
        double sgn = m ? 1.0 : -1.0; /* the globe stretches the antagonist tendon */
        S(F, F, dkt * (sgn * y[W] - G * y[V]));
        S(F, W, sgn * kt);
        S(F, V, -kt * G);
        S(A, A, -1.0 / tau);
    }
#undef S
    return 0;
}

/* d(dtheta)/dt, dFt1/dt, dFt2/dt at y, as rhs() (for the metrics). */
static void rates(const mdl_ctx *ctx, const double *y, double r[3])
{
    const prm_values *p = ctx->p;
    r[0] = (y[F1] - y[F2] - p->Bg * y[W] - p->Kg * y[TH]) / p->Jg;
    r[1] = crv_kt(p, y[F1]) * (-y[W] - p->G * y[V1]);
    r[2] = crv_kt(p, y[F2]) * (y[W] - p->G * y[V2]);
}

static void outputs(const mdl_ctx *ctx, double t, const double *y, double *row)
{
    const prm_values *p = ctx->p;
    row[TRJ_T] = t;
    row[TRJ_THETA] = y[TH];
    row[TRJ_DTHETA] = y[W];
    row[TRJ_LM1] = y[L1];
    row[TRJ_DLM1] = y[V1];
    row[TRJ_LM2] = y[L2];
    row[TRJ_DLM2] = y[V2];
    row[TRJ_FT1] = y[F1];
    row[TRJ_FT2] = y[F2];
    row[TRJ_A1] = y[A1];
    row[TRJ_A2] = y[A2];
    row[TRJ_N1] = inp_n(ctx->u, 0, t);
    row[TRJ_N2] = inp_n(ctx->u, 1, t);
    row[TRJ_FACT1] = crv_fact(p, y[A1], y[L1], y[V1]);
    row[TRJ_FACT2] = crv_fact(p, y[A2], y[L2], y[V2]);
    row[TRJ_FPE1] = crv_fpe(p, y[L1]);
    row[TRJ_FPE2] = crv_fpe(p, y[L2]);
}

const mdl_model mdl_complete = {
    .name = "complete",
    .n = 10,
    .ndiff = 10,
    .is_dae = 0,
    .names = names,
    .ift = {F1, F2},
    .initial = initial,
    .rhs = rhs,
    .jac = jac,
    .rates = rates,
    .outputs = outputs,
};
