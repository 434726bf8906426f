/* model_complete.c - the complete model: 10 states, muscle mass and
 * viscosity (spec section 5, eq 4.12-4.15).
 *
 * x = [theta, dtheta, lm1, dlm1, lm2, dlm2, Ft1, Ft2, a1, a2]
 * Units: deg, deg/s, cm, cm/s, gt; M in g, so 980/M turns gt into cm/s^2. */
#include "plant/curves.h"
#include "plant/model.h"
#include "plant/traj.h"

#include <math.h>
#include <sunmatrix/sunmatrix_dense.h>

enum { TH, W, L1, V1, L2, V2, F1, F2, A1, A2 };

static const char *const names[] = {"theta", "dtheta", "lm1", "dlm1", "lm2",
                                    "dlm2",  "Ft1",    "Ft2", "a1",   "a2"};

static void initial(const mdl_ctx *ctx, const eq_state *rest, double *y)
{
    const prm_values *p = ctx->p;
    double y0[] = {0, 0, p->lmp, 0, p->lmp, 0, p->Ft0, p->Ft0, p->a0, p->a0};
    if (rest) {
        double yr[] = {rest->theta, 0,           rest->lm[0], 0,          rest->lm[1],
                       0,           rest->ft[0], rest->ft[1], rest->a[0], rest->a[1]};
        for (int i = 0; i < 10; i++)
            y0[i] = yr[i];
    }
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

/* The nonzeros of the Jacobian, in the layout the structured solve reads:
 * the globe row, then per muscle m the block at JZ_M + m * JZ_PER. */
enum { JZ_WTH, JZ_WW, JZ_WF /* d(W')/dF1 = 1/Jg; d(W')/dF2 = -1/Jg */, JZ_M };
enum { JZ_VL, JZ_VV, JZ_VF, JZ_VA, JZ_FF, JZ_FW, JZ_FV, JZ_AA, JZ_PER };

static int lin_jac(const mdl_ctx *ctx, const double *y, double *jz)
{
    const prm_values *p = ctx->p;
    const double G = p->G, k = 980.0 / p->M, tau = inp_tau(ctx->u, ctx->tin);
    jz[JZ_WTH] = -p->Kg / p->Jg;
    jz[JZ_WW] = -p->Bg / p->Jg;
    jz[JZ_WF] = 1.0 / p->Jg;
    for (int m = 0; m < 2; m++) {
        int L = m ? L2 : L1, V = m ? V2 : V1, F = m ? F2 : F1, A = m ? A2 : A1;
        double *q = jz + JZ_M + m * JZ_PER;
        double v = G * y[V] / p->Vmax, fv = 1.0 + v * v * v;
        double fl = crv_fl(p, y[L]);
        q[JZ_VL] = -k * (y[A] * p->Fmax * crv_dfl(p, y[L]) * fv + crv_dfpe(p, y[L]));
        q[JZ_VV] = -k * (y[A] * p->Fmax * fl * 3.0 * v * v * G / p->Vmax + p->Bpm * G);
        q[JZ_VF] = k;
        q[JZ_VA] = -k * p->Fmax * fl * fv;
        double kt = crv_kt(p, y[F]), dkt = crv_dkt(p, y[F]);
        double sgn = m ? 1.0 : -1.0; /* the globe stretches the antagonist tendon */
        q[JZ_FF] = dkt * (sgn * y[W] - G * y[V]);
        q[JZ_FW] = sgn * kt;
        q[JZ_FV] = -kt * G;
        q[JZ_AA] = -1.0 / tau;
    }
    return 0;
}

static int jac(double t, N_Vector yv, N_Vector fy, SUNMatrix J, void *user_data, N_Vector t1,
               N_Vector t2, N_Vector t3)
{
    (void)t, (void)fy, (void)t1, (void)t2, (void)t3;
    double jz[MDL_MAXLIN];
    lin_jac(user_data, N_VGetArrayPointer(yv), jz);
    SUNMatZero(J);
#define S(i, j, v) SM_ELEMENT_D(J, i, j) = (v)
    S(TH, W, 1.0);
    S(W, TH, jz[JZ_WTH]);
    S(W, W, jz[JZ_WW]);
    S(W, F1, jz[JZ_WF]);
    S(W, F2, -jz[JZ_WF]);
    for (int m = 0; m < 2; m++) {
        int L = m ? L2 : L1, V = m ? V2 : V1, F = m ? F2 : F1, A = m ? A2 : A1;
        const double *q = jz + JZ_M + m * JZ_PER;
        S(L, V, 1.0);
        S(V, L, q[JZ_VL]);
        S(V, V, q[JZ_VV]);
        S(V, F, q[JZ_VF]);
        S(V, A, q[JZ_VA]);
        S(F, F, q[JZ_FF]);
        S(F, W, q[JZ_FW]);
        S(F, V, q[JZ_FV]);
        S(A, A, q[JZ_AA]);
    }
#undef S
    return 0;
}

/* The Newton matrix I - gamma J by elimination along the plant: each
 * activation row stands alone; a muscle's length row gives x_L = b_L +
 * gamma x_V, its velocity row then x_V in terms of x_F, and its tendon row
 * x_F = beta + alpha x_W; the globe's rows leave one equation in x_W.  So a
 * solve is some 60 flops and no division, where SUNDIALS's dense LU of the
 * 10 x 10 matrix (mostly zeros) costs far more (README, Speed).  The order is
 * fixed, without pivoting, so every pivot is checked.  Over the shipped
 * studies the smallest was 0.995 (the viscous and elastic terms add to the
 * diagonal; only the tendon's dKt/dFt term has either sign), but a
 * descending force-length limb with Bpm = 0 can make a muscle's pivot
 * cancel at one gamma; there the step is retried smaller (as gamma -> 0
 * every pivot -> 1). */
enum { LF_G, LF_GWTH, LF_GWF, LF_IW, LF_M };
enum { LF_IA, LF_GVL, LF_GVA, LF_GK, LF_IV, LF_GFV, LF_IF, LF_AL, LF_PER };

/* A pivot d = sum of terms is refused when the terms cancel to below 1e-8
 * of their size.  Close to that the solve loses about as many digits as the
 * cancellation (against a pivoted solve in long double: 7-8 digits
 * at 1e-8), which Newton's corrections tolerate; a refusal costs a step cut
 * and a fresh Jacobian. */
static int pivot_ok(double d, double size) { return isfinite(d) && fabs(d) > 1e-8 * size; }

static int lin_factor(const double *jz, double g, double *f)
{
    double dw = 1.0 - g * jz[JZ_WW] - g * g * jz[JZ_WTH];
    double wsize = 1.0 + fabs(g * jz[JZ_WW]) + fabs(g * g * jz[JZ_WTH]);
    f[LF_G] = g;
    f[LF_GWTH] = g * jz[JZ_WTH];
    f[LF_GWF] = g * jz[JZ_WF];
    for (int m = 0; m < 2; m++) {
        const double *q = jz + JZ_M + m * JZ_PER;
        double *r = f + LF_M + m * LF_PER;
        double dv = 1.0 - g * q[JZ_VV] - g * g * q[JZ_VL];
        if (!pivot_ok(dv, 1.0 + fabs(g * q[JZ_VV]) + fabs(g * g * q[JZ_VL])))
            return 1;
        r[LF_IA] = 1.0 / (1.0 - g * q[JZ_AA]);
        r[LF_GVL] = g * q[JZ_VL];
        r[LF_GVA] = g * q[JZ_VA];
        r[LF_GK] = g * q[JZ_VF];
        r[LF_IV] = 1.0 / dv;
        r[LF_GFV] = g * q[JZ_FV];
        double coupling = g * g * q[JZ_VF] * q[JZ_FV] / dv;
        double df = 1.0 - g * q[JZ_FF] - coupling;
        if (!pivot_ok(df, 1.0 + fabs(g * q[JZ_FF]) + fabs(coupling)))
            return 1;
        r[LF_IF] = 1.0 / df;
        r[LF_AL] = g * q[JZ_FW] / df;
        /* x_F2 enters the globe row with -1/Jg */
        double wterm = (m ? -1.0 : 1.0) * g * jz[JZ_WF] * r[LF_AL];
        dw -= wterm;
        wsize += fabs(wterm);
    }
    if (!pivot_ok(dw, wsize))
        return 1;
    f[LF_IW] = 1.0 / dw;
    return 0;
}

static void lin_solve(const double *f, double *b)
{
    const double g = f[LF_G];
    double rv[2], beta[2];
    double bw = b[W] + f[LF_GWTH] * b[TH];
    for (int m = 0; m < 2; m++) {
        int L = m ? L2 : L1, V = m ? V2 : V1, F = m ? F2 : F1, A = m ? A2 : A1;
        const double *r = f + LF_M + m * LF_PER;
        b[A] *= r[LF_IA];
        rv[m] = b[V] + r[LF_GVL] * b[L] + r[LF_GVA] * b[A];
        beta[m] = (b[F] + r[LF_GFV] * rv[m] * r[LF_IV]) * r[LF_IF];
        bw += (m ? -1.0 : 1.0) * f[LF_GWF] * beta[m];
    }
    b[W] = bw * f[LF_IW];
    b[TH] += g * b[W];
    for (int m = 0; m < 2; m++) {
        int L = m ? L2 : L1, V = m ? V2 : V1, F = m ? F2 : F1;
        const double *r = f + LF_M + m * LF_PER;
        b[F] = beta[m] + r[LF_AL] * b[W];
        b[V] = (rv[m] + r[LF_GK] * b[F]) * r[LF_IV];
        b[L] += g * b[V];
    }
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
    static const int idx[4] = {F1, F2, A1, A2};
    mdl_row_common(ctx, t, y, idx, row);
    row[TRJ_LM1] = y[L1];
    row[TRJ_DLM1] = y[V1];
    row[TRJ_LM2] = y[L2];
    row[TRJ_DLM2] = y[V2];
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
    .lin_jac = lin_jac,
    .lin_factor = lin_factor,
    .lin_solve = lin_solve,
    .rates = rates,
    .outputs = outputs,
};
