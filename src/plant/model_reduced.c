/* model_reduced.c - the reduced model: no muscle mass, inverted
 * force-velocity curve (spec section 6, eq 5.18-5.27).
 *
 * How the cube root and the branch switch are handled (spec section 6):
 * written as an ODE, the muscle velocity is dlm = (Vmax/G) cbrt(q) with
 * q = (Ft - Fpe)/(a Fmax Fl) - 1, whose slope is infinite where q = 0, i.e.
 * whenever a muscle is near isometric; an explicit or BDF solver then needs
 * millions of steps.  We keep the normalized muscle velocities
 * u = G dlm/dt / Vmax as algebraic unknowns and integrate the index-1 DAE
 *
 *   theta' = dtheta
 *   Jg dtheta' = Ft1 - Ft2 - Bg_reduced dtheta - Kg theta
 *   Ft1' = Kt(Ft1) (-dtheta - Vmax u1)      Ft2' = Kt(Ft2) (dtheta - Vmax u2)
 *   a' = (n - a)/tau
 *   0 = a Fmax Fl(lm) (1 + u^3) + Fpe(lm) - Ft          (active, a > c)
 *   0 = (f(lm) + G Kt(Ft)) (Vmax/G) u -/+ Kt(Ft) dtheta (passive, a <= c)
 *
 * with IDA.  The constraint is polynomial in u, so Newton sees no infinite
 * slope; where u crosses zero its derivative is singular, but the iteration
 * matrix stays regular because u also enters the tendon equation.  The
 * algebraic variables are left out of the local error test (they are a
 * cube root of a force residual and cannot be resolved to the force's
 * tolerance).  The branch of each muscle is not decided inside the residual
 * (that would make Newton flip between branches); it is the model's own
 * state in the context (model_reduced.h), switched at the roots a - c = 0,
 * where the integrator stops and restarts from a consistent state.  The
 * same holds for the kinks of the curves: with Table 4.1 as printed, lt(Ft)
 * jumps by 8e-6 cm at Ftc and Fpe by 0.02 gt at lmc (spec section 2's
 * residuals).  Tiny, but u is a cube root of a force residual near zero,
 * so such a jump moves u by a lot and IDA crawls over it (measured: stuck
 * at t = 32 ms, the agonist tendon at Ftc).  The tendon branch (Ft >=
 * Ftc) and passive-muscle region (lms, lmc) are therefore branch state
 * too, switched at their own roots.
 *
 * Starting from rest.  With a muscle isometric (u = 0) the constraint's
 * slope 3 a Fmax Fl u^2 vanishes, the Newton matrix loses u from the
 * constraint rows and the tendon row gives du ~ dFt / h: no step size
 * converges (IDA_CONV_FAIL at t = 0 with initial = equilibrium, or at t1 for
 * a pulse onset after rest).  Such a piece starts with a few explicit
 * classical Runge-Kutta substeps of 0.1 us on the cube-root ODE (u solved
 * from the states), until |u| of every active muscle exceeds 1e-2 or 2 us
 * have passed; IDA takes over from there.  Where u merely crosses zero in
 * mid-piece, IDA's Newton copes (integrate.c raises its iteration limit).
 *
 * Unknowns y = [theta, dtheta, Ft1, Ft2, a1, a2, u1, u2]. */
#include "plant/curves.h"
#include "plant/model.h"
#include "plant/model_reduced.h"
#include "plant/traj.h"

#include <math.h>
#include <stdlib.h>
#include <sunmatrix/sunmatrix_dense.h>

enum { TH, W, F1, F2, A1, A2, U1, U2 };

static const char *const names[] = {"theta", "dtheta", "Ft1", "Ft2", "a1", "a2", "u1", "u2"};

/* The branch state of the context (model_reduced.h). */
#define BR(ctx) ((mdl_reduced_state *)(ctx)->state)

static void *state_new(void)
{
    mdl_reduced_state *b = malloc(sizeof *b);
    if (b)
        *b = (mdl_reduced_state){{1, 1}, {0, 0}, {1, 1}};
    return b;
}

static void state_free(void *state) { free(state); }

/* Path length of muscle m: ltmp -/+ theta/G (convention 2). */
static double path_length(const prm_values *p, int m, double theta)
{
    return m == 0 ? p->ltmp - theta / p->G : p->ltmp + theta / p->G;
}

/* Muscle length on the current tendon branch. */
static double muscle_length(const mdl_ctx *ctx, int m, const double *y)
{
    return path_length(ctx->p, m, y[TH]) - crv_lt_branch(ctx->p, y[F1 + m], BR(ctx)->tlin[m]);
}

static void init_branches(mdl_ctx *ctx, double t, const double *y)
{
    (void)t;
    const prm_values *p = ctx->p;
    for (int m = 0; m < 2; m++) {
        BR(ctx)->active[m] = y[A1 + m] > p->c;
        BR(ctx)->tlin[m] = crv_tendon_linear(p, y[F1 + m]);
        BR(ctx)->preg[m] = crv_fpe_region(p, muscle_length(ctx, m, y));
    }
}

/* The velocity u that satisfies muscle m's constraint, given the states. */
static double solve_u(const mdl_ctx *ctx, int m, const double *y)
{
    const prm_values *p = ctx->p;
    double ft = y[F1 + m], a = y[A1 + m];
    double lm = muscle_length(ctx, m, y);
    if (BR(ctx)->active[m]) {
        double den = a * p->Fmax * crv_fl(p, lm);
        return den > 0 ? cbrt((ft - crv_fpe_branch(p, lm, BR(ctx)->preg[m])) / den - 1.0) : 0.0;
    }
    double kt = crv_kt_branch(p, ft, BR(ctx)->tlin[m]);
    double s = m == 0 ? -1.0 : 1.0;
    return s * kt * y[W] * p->G /
           ((crv_dfpe_branch(p, lm, BR(ctx)->preg[m]) + p->G * kt) * p->Vmax);
}

static void derivatives(const mdl_ctx *ctx, double t, const double *y, double *yp)
{
    const prm_values *p = ctx->p;
    (void)t; /* the input is read at ctx->tin */
    double tau = inp_tau(ctx->u, ctx->tin);
    yp[TH] = y[W];
    yp[W] = (y[F1] - y[F2] - p->Bg_red_eff * y[W] - p->Kg * y[TH]) / p->Jg;
    yp[F1] = crv_kt_branch(p, y[F1], BR(ctx)->tlin[0]) * (-y[W] - p->Vmax * y[U1]);
    yp[F2] = crv_kt_branch(p, y[F2], BR(ctx)->tlin[1]) * (y[W] - p->Vmax * y[U2]);
    yp[A1] = (inp_n(ctx->u, 0, ctx->tin) - y[A1]) / tau;
    yp[A2] = (inp_n(ctx->u, 1, ctx->tin) - y[A2]) / tau;
    yp[U1] = 0.0; /* unknown; IDA's first corrector fixes the predictor */
    yp[U2] = 0.0;
}

static int consistent(const mdl_ctx *ctx, double t, double *y, double *yp)
{
    y[U1] = solve_u(ctx, 0, y);
    y[U2] = solve_u(ctx, 1, y);
    if (!isfinite(y[U1]) || !isfinite(y[U2]))
        return 1;
    derivatives(ctx, t, y, yp);
    return 0;
}

/* The smallest |u| of an active muscle (the integrator starts or bridges
 * with explicit substeps below its thresholds, model.h). */
static double slowest(const mdl_ctx *ctx, const double *y)
{
    double v = INFINITY;
    for (int m = 0; m < 2; m++)
        if (BR(ctx)->active[m])
            v = fmin(v, fabs(y[U1 + m]));
    return v;
}

static int rk4_step(const mdl_ctx *ctx, double t, double *y, double h);

/* Explicit substeps must stay inside RK4's stability interval for the
 * globe's own mode, dtheta' ~ -(Bg_reduced/Jg) dtheta, of time constant
 * 0.44 ms with Table 4.1, far longer than the 0.1 us substeps; with a tiny
 * inertia (Jg = 1e-10: 0.74 ns) a 0.1 us step is 135 time constants, far
 * outside the interval, and the result was a one-sample spike of 1.2e8
 * deg/s reported as ok.  Each substep is split so that h Bg_reduced/Jg <= 0.5. */
static int start_step(const mdl_ctx *ctx, double t, double *y, double h)
{
    const prm_values *p = ctx->p;
    double hs = 0.5 * p->Jg / p->Bg_red_eff;
    int n = h > hs ? (int)ceil(h / hs) : 1;
    for (int i = 0; i < n; i++)
        if (rk4_step(ctx, t + i * (h / n), y, h / n) != 0)
            return 1;
    return 0;
}

/* One classical Runge-Kutta step of the differential states, with u solved
 * from them at every stage; y is left consistent. */
static int rk4_step(const mdl_ctx *ctx, double t, double *y, double h)
{
    double k[4][8], z[8], yp[8];
    static const double c[4] = {0.0, 0.5, 0.5, 1.0};
    for (int s = 0; s < 4; s++) {
        for (int i = 0; i < 8; i++)
            z[i] = s == 0 ? y[i] : y[i] + c[s] * h * k[s - 1][i];
        if (consistent(ctx, t + c[s] * h, z, yp) != 0)
            return 1;
        for (int i = 0; i < 8; i++)
            k[s][i] = yp[i];
    }
    for (int i = 0; i < 6; i++)
        y[i] += h / 6.0 * (k[0][i] + 2 * k[1][i] + 2 * k[2][i] + k[3][i]);
    return consistent(ctx, t + h, y, yp);
}

static void initial(const mdl_ctx *ctx, const eq_state *rest, double *y)
{
    const prm_values *p = ctx->p;
    double y0[] = {0, 0, p->Ft0, p->Ft0, p->a0, p->a0, 0, 0};
    if (rest) {
        double yr[] = {rest->theta, 0, rest->ft[0], rest->ft[1], rest->a[0], rest->a[1], 0, 0};
        for (int i = 0; i < 8; i++)
            y0[i] = yr[i];
    }
    for (int i = 0; i < 8; i++)
        y[i] = y0[i];
}

static int res(double t, N_Vector yv, N_Vector ypv, N_Vector rv, void *user_data)
{
    const mdl_ctx *ctx = user_data;
    const prm_values *p = ctx->p;
    const double *y = N_VGetArrayPointer(yv), *yp = N_VGetArrayPointer(ypv);
    double *r = N_VGetArrayPointer(rv);
    double d[8];
    derivatives(ctx, t, y, d);
    for (int i = 0; i < 6; i++)
        r[i] = yp[i] - d[i];
    for (int m = 0; m < 2; m++) {
        double ft = y[F1 + m], a = y[A1 + m], u = y[U1 + m];
        double lm = muscle_length(ctx, m, y);
        if (BR(ctx)->active[m]) {
            double fl = crv_fl(p, lm);
            if (fl <= 0.0)
                return 1; /* muscle outside its force-length range: shrink the step */
            r[U1 + m] =
                a * p->Fmax * fl * (1.0 + u * u * u) + crv_fpe_branch(p, lm, BR(ctx)->preg[m]) - ft;
        } else {
            double kt = crv_kt_branch(p, ft, BR(ctx)->tlin[m]), s = m == 0 ? 1.0 : -1.0;
            r[U1 + m] = (crv_dfpe_branch(p, lm, BR(ctx)->preg[m]) + p->G * kt) *
                            (p->Vmax / p->G) * u +
                        s * kt * y[W];
        }
    }
    return 0;
}

/* The Newton matrix of res(): dF/dy + cj dF/dy', exact on the branches
 * of the context.  Rows as res()'s; with s = -1 for the agonist (m = 0)
 * and +1 for the antagonist, lm = ltmp + s theta/G - lt(Ft), so
 * dlm/dtheta = s/G and dlm/dFt = -1/(G Kt) (crv_lt_branch's slope, the
 * slack extension included).  The tendon rows are Ft' = Kt(Ft) (s dtheta -
 * Vmax u); the constraint rows differentiate res()'s two forms.  Checked
 * against central differences of res() on every branch in
 * tests/unit_model.c.  Replacing IDA's difference quotients (8 residuals a
 * Jacobian, 37 % of a default run's residuals) it also gives IDA the exact
 * matrix where u is small and the quotient's increment is not.
 *
 * The nonzeros of muscle m's rows (its tendon row f, activation row a and
 * constraint row u), which res_jac() and dae_factor() both read; the
 * globe's rows are the constants cj, -1 and cj + Bg_reduced/Jg, Kg/Jg,
 * -/+ 1/Jg. */
typedef struct muscle_jac {
    double ff, fw, fu; /* tendon row: dFt, ddtheta, du */
    double aa;         /* activation row */
    double uth, uw, uf, ua, uu; /* constraint row: dtheta, ddtheta, dFt, da, du */
} muscle_jac;

static void muscle_rows(const mdl_ctx *ctx, int m, double cj, const double *y, muscle_jac *j)
{
    const prm_values *p = ctx->p;
    int tl = BR(ctx)->tlin[m], pr = BR(ctx)->preg[m];
    double s = m == 0 ? -1.0 : 1.0, ft = y[F1 + m], um = y[U1 + m], w = y[W];
    double kt = crv_kt_branch(p, ft, tl), dkt = crv_dkt_branch(p, ft, tl);
    j->ff = cj - dkt * (s * w - p->Vmax * um);
    j->fw = -s * kt;
    j->fu = kt * p->Vmax;
    j->aa = cj + 1.0 / inp_tau(ctx->u, ctx->tin);
    double lm = muscle_length(ctx, m, y), dlm_th = s / p->G, dlm_ft = -1.0 / (p->G * kt);
    double dfpe = crv_dfpe_branch(p, lm, pr);
    if (BR(ctx)->active[m]) {
        double fl = crv_fl(p, lm), fv = 1.0 + um * um * um;
        double dr_lm = y[A1 + m] * p->Fmax * crv_dfl(p, lm) * fv + dfpe;
        j->uth = dr_lm * dlm_th;
        j->uw = 0.0;
        j->uf = dr_lm * dlm_ft - 1.0;
        j->ua = p->Fmax * fl * fv;
        j->uu = 3.0 * y[A1 + m] * p->Fmax * fl * um * um;
    } else {
        /* res: (f(lm) + G Kt) (Vmax/G) u - s Kt dtheta */
        double vg = p->Vmax / p->G, dr_lm = crv_ddfpe_branch(p, lm, pr) * vg * um;
        j->uth = dr_lm * dlm_th;
        j->uw = -s * kt;
        j->uf = dr_lm * dlm_ft + p->G * dkt * vg * um - s * dkt * w;
        j->ua = 0.0;
        j->uu = (dfpe + p->G * kt) * vg;
    }
}

static int res_jac(double t, double cj, N_Vector yv, N_Vector ypv, N_Vector rv, SUNMatrix J,
                   void *user_data, N_Vector t1, N_Vector t2, N_Vector t3)
{
    (void)t, (void)ypv, (void)rv, (void)t1, (void)t2, (void)t3;
    const mdl_ctx *ctx = user_data;
    const prm_values *p = ctx->p;
    const double *y = N_VGetArrayPointer(yv);
    double **col = SUNDenseMatrix_Cols(J);
    for (int j = 0; j < 8; j++)
        for (int i = 0; i < 8; i++)
            col[j][i] = 0.0;
#define JE(i, j) col[j][i]
    JE(TH, TH) = cj;
    JE(TH, W) = -1.0;
    JE(W, W) = cj + p->Bg_red_eff / p->Jg;
    JE(W, TH) = p->Kg / p->Jg;
    JE(W, F1) = -1.0 / p->Jg;
    JE(W, F2) = 1.0 / p->Jg;
    for (int m = 0; m < 2; m++) {
        int f = F1 + m, a = A1 + m, u = U1 + m;
        muscle_jac mj;
        muscle_rows(ctx, m, cj, y, &mj);
        JE(f, f) = mj.ff, JE(f, W) = mj.fw, JE(f, u) = mj.fu;
        JE(a, a) = mj.aa;
        JE(u, TH) = mj.uth, JE(u, W) = mj.uw, JE(u, f) = mj.uf, JE(u, a) = mj.ua, JE(u, u) = mj.uu;
    }
#undef JE
    return 0;
}

/* The same matrix, eliminated along the plant (model.h dae_factor): each
 * activation row stands alone; a muscle's tendon row gives du in terms of
 * dFt and ddtheta (its u coefficient Kt Vmax >= ktl Vmax never vanishes,
 * where the constraint's own 3 a Fmax Fl u^2 does at u = 0), its
 * constraint row then dFt in terms of dtheta and ddtheta, and the globe's
 * two rows are left, solved by substitution.  About 70 flops to factor and
 * 40 to solve, where the dense LU of the 8 x 8 matrix took 14 % and 8 % of
 * a run's instructions (callgrind) with Newton's method proper.  Without
 * pivoting, so the two kinds of pivot are checked (pivot_ok): the
 * constraint's dFt coefficient -1 - dFpe'/(G Kt) ... - (3 a Fmax Fl u^2 /
 * (Kt Vmax)) cj can cancel only where a strongly active muscle sits far
 * on the descending limb of Fl; the globe's cj^2 + (Bg/Jg) cj + Kg/Jg +
 * the muscles' terms has none of the sort.  A refused pivot hands the
 * solve to the dense LU with pivoting (integrate.c). */
enum { NF_CJ, NF_P, NF_Q, NF_ID, NF_IJG, NF_M }; /* then per muscle, NF_PER each: */
enum { NF_IAA, NF_UA, NF_G, NF_FW, NF_FF, NF_IFU, NF_ETH, NF_EW, NF_IEF, NF_PER };

/* A pivot d = sum of terms is refused when they cancel to below 1e-8 of
 * their size (as the complete model's lin_factor). */
static int pivot_ok(double d, double size) { return isfinite(d) && fabs(d) > 1e-8 * size; }

static int dae_factor(const mdl_ctx *ctx, double cj, const double *y, double *f)
{
    const prm_values *p = ctx->p;
    double ijg = 1.0 / p->Jg;
    /* globe rows: cj dth - dW = b0; (Kg/Jg) dth + (cj + B/Jg) dW - dF1/Jg + dF2/Jg = b1 */
    double P = p->Kg * ijg, Q = cj + p->Bg_red_eff * ijg, psize = fabs(P), qsize = fabs(Q);
    f[NF_CJ] = cj;
    f[NF_IJG] = ijg;
    for (int m = 0; m < 2; m++) {
        double *q = f + NF_M + m * NF_PER;
        muscle_jac j;
        muscle_rows(ctx, m, cj, y, &j);
        /* du = (bF - fw dW - ff dF) / fu into the constraint row:
         * uth dth + e_w dW + e_f dF = bU - ua da - g bF */
        double g = j.uu / j.fu, e_w = j.uw - g * j.fw, e_f = j.uf - g * j.ff;
        if (!pivot_ok(j.fu, j.fu) || !pivot_ok(e_f, fabs(j.uf) + fabs(g * j.ff)))
            return 1;
        q[NF_IAA] = 1.0 / j.aa;
        q[NF_UA] = j.ua;
        q[NF_G] = g;
        q[NF_FW] = j.fw;
        q[NF_FF] = j.ff;
        q[NF_IFU] = 1.0 / j.fu;
        q[NF_ETH] = j.uth;
        q[NF_EW] = e_w;
        q[NF_IEF] = 1.0 / e_f;
        /* dF = (e_b - uth dth - e_w dW) / e_f into the globe's second row,
         * where dF1 enters with -1/Jg and dF2 with +1/Jg */
        double sg = m == 0 ? ijg : -ijg;
        P += sg * j.uth / e_f;
        Q += sg * e_w / e_f;
        psize += fabs(sg * j.uth / e_f);
        qsize += fabs(sg * e_w / e_f);
    }
    /* [cj -1; P Q] [dth dW] = [b0 b1'] by Cramer's rule (substituting
     * dW = cj dth - b0 lost 2-3 digits in the globe row at large cj) */
    double d = P + Q * cj;
    if (!pivot_ok(d, psize + qsize * cj))
        return 1;
    f[NF_P] = P;
    f[NF_Q] = Q;
    f[NF_ID] = 1.0 / d;
    return 0;
}

static void dae_solve(const double *f, double *b)
{
    double eb[2], b1 = b[W];
    for (int m = 0; m < 2; m++) {
        const double *q = f + NF_M + m * NF_PER;
        b[A1 + m] *= q[NF_IAA];
        eb[m] = b[U1 + m] - q[NF_UA] * b[A1 + m] - q[NF_G] * b[F1 + m];
        b1 += (m == 0 ? f[NF_IJG] : -f[NF_IJG]) * eb[m] * q[NF_IEF];
    }
    double dth = (f[NF_Q] * b[TH] + b1) * f[NF_ID];
    double dw = (f[NF_CJ] * b1 - f[NF_P] * b[TH]) * f[NF_ID];
    for (int m = 0; m < 2; m++) {
        const double *q = f + NF_M + m * NF_PER;
        double df = (eb[m] - q[NF_ETH] * dth - q[NF_EW] * dw) * q[NF_IEF];
        b[U1 + m] = (b[F1 + m] - q[NF_FW] * dw - q[NF_FF] * df) * q[NF_IFU];
        b[F1 + m] = df;
    }
    b[TH] = dth;
    b[W] = dw;
}

/* Roots: a - c, Ft - Ftc, lm - lms, lm - lmc for each muscle, in that order
 * (index 4 m + k).
 *
 * The knees of the curves switch with a small hysteresis: a branch is left
 * HYST (relative) beyond its knee, not at it.  With Table 4.1 as printed
 * the tendon curve jumps by 8e-6 cm at Ftc and Fpe by 0.02 gt at lmc, and
 * since u is a cube root of a force residual near zero such a jump can
 * reverse the force's rate: below Ftc the force rises, above it it falls
 * (measured: 19 deg, 15.5 ms pulse, 34.41 ms).  The exact solution then
 * slides along the knee (for about 15 us there); switching at the knee
 * itself, IDA restarted there thousands of times at tight tolerances (or
 * lost a crossing and stayed on the wrong branch: 0.008 deg at 0.3 s).
 * With the band, the force oscillates within +/- 3e-3 gt of Ftc a few times
 * while it slides, and the result no longer depends on the tolerance.  On a
 * branch extended 1e-4 beyond its knee the curves differ from the other
 * branch by the printed jump and the second-order term: nothing a metric
 * shows (tests/unit_model.c). */
#define HYST 1e-4

static int roots(double t, N_Vector yv, N_Vector ypv, double *g, void *user_data)
{
    (void)t, (void)ypv;
    const mdl_ctx *ctx = user_data;
    const prm_values *p = ctx->p;
    const double *y = N_VGetArrayPointer(yv);
    for (int m = 0; m < 2; m++) {
        double lm = muscle_length(ctx, m, y);
        double sf = BR(ctx)->tlin[m] ? -1.0 : 1.0;   /* leave the linear branch below Ftc */
        double ss = BR(ctx)->preg[m] >= 1 ? -1.0 : 1.0; /* the lms knee */
        double sc = BR(ctx)->preg[m] == 2 ? -1.0 : 1.0; /* the lmc knee */
        g[4 * m + 0] = y[A1 + m] - p->c; /* a is smooth whatever the branch */
        g[4 * m + 1] = y[F1 + m] - p->Ftc * (1.0 + sf * HYST);
        g[4 * m + 2] = lm - p->lms * (1.0 + ss * HYST);
        g[4 * m + 3] = lm - p->lmc * (1.0 + sc * HYST);
    }
    return 0;
}

static void switch_branch(mdl_ctx *ctx, const int *found)
{
    /* found[i] is +1 when root function i rose through zero, -1 when it fell. */
    for (int m = 0; m < 2; m++) {
        const int *f = found + 4 * m;
        if (f[0])
            BR(ctx)->active[m] = f[0] > 0;
        if (f[1])
            BR(ctx)->tlin[m] = f[1] > 0;
        if (f[2])
            BR(ctx)->preg[m] = f[2] > 0 ? 1 : 0;
        if (f[3])
            BR(ctx)->preg[m] = f[3] > 0 ? 2 : 1;
    }
}

/* d(dtheta)/dt, dFt1/dt, dFt2/dt at y (for the metrics). */
static void rates(const mdl_ctx *ctx, const double *y, double r[3])
{
    double d[8];
    derivatives(ctx, 0.0, y, d);
    r[0] = d[W], r[1] = d[F1], r[2] = d[F2];
}

/* IDA does not report a root whose function is zero where a piece starts,
 * and after a switch the state sits at the root itself; a crossing can go
 * unseen (measured before the hysteresis above: Ft1 fell through Ftc, rose
 * through it at the same instant, then fell unseen and stayed on the linear
 * branch for the rest of the run).  So after every step a branch whose
 * variable is clearly beyond its band on the wrong side is put right and the
 * piece restarts there. */
static int fix_branches(mdl_ctx *ctx, const double *y)
{
    const prm_values *p = ctx->p;
    const double band = 2.0 * HYST;
    int fixed = 0;
    for (int m = 0; m < 2; m++) {
        double a = y[A1 + m], ft = y[F1 + m], ea = 1e-9 * fmax(p->c, 1e-3);
        if (BR(ctx)->active[m] ? a < p->c - ea : a > p->c + ea) {
            BR(ctx)->active[m] = !BR(ctx)->active[m];
            fixed++;
        }
        if (BR(ctx)->tlin[m] ? ft < p->Ftc * (1 - band) : ft > p->Ftc * (1 + band)) {
            BR(ctx)->tlin[m] = !BR(ctx)->tlin[m];
            fixed++;
        }
        double lm = muscle_length(ctx, m, y);
        int lo = crv_fpe_region(p, lm - band * p->lmc), hi = crv_fpe_region(p, lm + band * p->lmc);
        if (BR(ctx)->preg[m] < lo || BR(ctx)->preg[m] > hi) {
            BR(ctx)->preg[m] = crv_fpe_region(p, lm);
            fixed++;
        }
    }
    return fixed;
}

static void outputs(const mdl_ctx *ctx, double t, const double *y, double *row)
{
    const prm_values *p = ctx->p;
    for (int m = 0; m < 2; m++) {
        double a = y[A1 + m], u = y[U1 + m];
        /* on the branches of the piece being sampled, as the solver saw them */
        double lm = muscle_length(ctx, m, y);
        row[TRJ_LM1 + 2 * m] = lm;
        row[TRJ_DLM1 + 2 * m] = crv_vmuscle(p, u);
        row[TRJ_FACT1 + m] = a * p->Fmax * crv_fl(p, lm) * crv_fv(u);
        row[TRJ_FPE1 + m] = crv_fpe_branch(p, lm, BR(ctx)->preg[m]);
    }
    static const int idx[4] = {F1, F2, A1, A2};
    mdl_row_common(ctx, t, y, idx, row);
}

const mdl_model mdl_reduced = {
    .name = "reduced",
    .n = 8,
    .ndiff = 6,
    .is_dae = 1,
    .names = names,
    .state_new = state_new,
    .state_free = state_free,
    .ift = {F1, F2},
    .initial = initial,
    .res = res,
    .res_jac = res_jac,
    .dae_factor = dae_factor,
    .dae_solve = dae_solve,
    .consistent = consistent,
    .slowest = slowest,
    .start_u = 1e-2,  /* |u| from which IDA's Newton iteration is safe */
    .bridge_u = 5e-2, /* measured: below it IDA failed at rtol 1e-8 */
    .start_step = start_step,
    .nroots = 8,
    .init_branches = init_branches,
    .roots = roots,
    .switch_branch = switch_branch,
    .fix_branches = fix_branches,
    .rates = rates,
    .outputs = outputs,
};
