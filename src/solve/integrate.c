/* integrate.c - CVODE and IDA drivers with grid output from the interpolant. */
#include "solve/integrate.h"
#include "solve/vec.h"

#include <cvode/cvode.h>
#include <ida/ida.h>
#include <math.h>
#include <nvector/nvector_serial.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

struct itg_work {
    SUNContext sun;
    /* one solver of each kind, created on first use, sized MDL_MAXN */
    void *cvode;
    N_Vector cv_y, cv_tmp, cv_ip, cv_ipd; /* ip, ipd: interpolation for the step observer */
    SUNMatrix cv_A, cv_sA;          /* dense; structured (lin_mat below) */
    SUNLinearSolver cv_LS, cv_sLS;
    int cv_n;
    const mdl_model *cv_model; /* whose Jacobian and linear solver are attached */
    int cv_structured;
    int cv_plain; /* the library's own vector kernels (itg_opts.plain_vec) */
    void *ida;
    N_Vector ida_y, ida_yp, ida_tmp, ida_id, ida_atol, ida_ip, ida_ipd;
    SUNMatrix ida_A;
    SUNLinearSolver ida_LS, ida_dLS; /* dense LU: ours (dense_lu below); the library's */
    SUNLinearSolver ida_nLS;         /* Newton's method proper (newton_ls below) */
    int ida_dense;                   /* which is attached (itg_opts.dense_lin) */
    const mdl_model *ida_model;      /* whose Jacobian is attached */
    int ida_n;
    int ida_plain;
};

/* Checks a SUNDIALS call; on failure names it and jumps to the cleanup. */
#define TRY(call)                                                                  \
    do {                                                                           \
        int flag_ = (call);                                                        \
        if (flag_ < 0) {                                                           \
            snprintf(err, errlen, "%s failed (flag %d)", #call, flag_);           \
            rc = ITG_ESETUP;                                                       \
            goto fail;                                                             \
        }                                                                          \
    } while (0)

/* SUNDIALS prints its errors to stderr by default; ours go into the run's
 * row (itg_run's message names the call and the flag), so printing them
 * again would only duplicate them, once per failed job. */
static void quiet_errors(int code, const char *module, const char *function, char *msg,
                         void *data)
{
    (void)code, (void)module, (void)function, (void)msg, (void)data;
}

itg_work *itg_work_new(void)
{
    itg_work *w = calloc(1, sizeof *w);
    if (!w)
        return NULL;
    if (SUNContext_Create(NULL, &w->sun) != 0) {
        free(w);
        return NULL;
    }
    return w;
}

static void free_cvode(itg_work *w)
{
    if (w->cvode)
        CVodeFree(&w->cvode);
    if (w->cv_LS)
        SUNLinSolFree(w->cv_LS);
    if (w->cv_A)
        SUNMatDestroy(w->cv_A);
    if (w->cv_sLS)
        SUNLinSolFree(w->cv_sLS);
    if (w->cv_sA)
        SUNMatDestroy(w->cv_sA);
    if (w->cv_y)
        N_VDestroy(w->cv_y);
    if (w->cv_tmp)
        N_VDestroy(w->cv_tmp);
    if (w->cv_ip)
        N_VDestroy(w->cv_ip);
    if (w->cv_ipd)
        N_VDestroy(w->cv_ipd);
    w->cvode = NULL, w->cv_LS = NULL, w->cv_A = NULL, w->cv_sLS = NULL, w->cv_sA = NULL;
    w->cv_y = w->cv_tmp = w->cv_ip = w->cv_ipd = NULL;
    w->cv_model = NULL;
    w->cv_n = 0; /* a creation that failed half-way is not reused */
}

static void free_ida(itg_work *w)
{
    if (w->ida)
        IDAFree(&w->ida);
    if (w->ida_LS)
        SUNLinSolFree(w->ida_LS);
    if (w->ida_dLS)
        SUNLinSolFree(w->ida_dLS);
    if (w->ida_nLS)
        SUNLinSolFree(w->ida_nLS);
    if (w->ida_A)
        SUNMatDestroy(w->ida_A);
    N_Vector *v[] = {&w->ida_y, &w->ida_yp, &w->ida_tmp, &w->ida_id, &w->ida_atol, &w->ida_ip,
                     &w->ida_ipd};
    for (size_t i = 0; i < sizeof v / sizeof v[0]; i++)
        if (*v[i]) {
            N_VDestroy(*v[i]);
            *v[i] = NULL;
        }
    w->ida = NULL, w->ida_LS = NULL, w->ida_dLS = NULL, w->ida_nLS = NULL, w->ida_A = NULL;
    w->ida_n = 0;
}

void itg_work_free(itg_work *w)
{
    if (!w)
        return;
    free_cvode(w);
    free_ida(w);
    SUNContext_Free(&w->sun);
    free(w);
}

/* The structured Newton solve (model.h lin_*) as a SUNDIALS custom matrix
 * and direct linear solver.  CVODE keeps its own logic for when to
 * re-evaluate J (jok) and rescales the solution when gamma has moved since
 * the factorization, exactly as with its dense solver; only the storage and
 * the elimination are the model's.  The matrix holds J's nonzeros and the
 * factorization; the linear system function fills them, the solver reads
 * them. */
typedef struct lin_mat {
    const mdl_model *m;
    double jz[MDL_MAXLIN], f[MDL_MAXLIN];
} lin_mat;

static SUNMatrix_ID lin_mat_id(SUNMatrix A)
{
    (void)A;
    return SUNMATRIX_CUSTOM;
}

static void lin_mat_destroy(SUNMatrix A)
{
    free(A->content);
    A->content = NULL;
    SUNMatFreeEmpty(A);
}

/* CVODE clones the matrix only for its own linear system function (a saved
 * J), which CVodeSetJacFn would bring back: this makes that a reported
 * memory failure instead of a call through a NULL op. */
static SUNMatrix lin_mat_clone(SUNMatrix A)
{
    (void)A;
    return NULL;
}

static SUNMatrix lin_mat_new(SUNContext sun)
{
    SUNMatrix A = SUNMatNewEmpty(sun);
    if (!A)
        return NULL;
    if (!(A->content = calloc(1, sizeof(lin_mat)))) {
        SUNMatFreeEmpty(A);
        return NULL;
    }
    A->ops->getid = lin_mat_id;
    A->ops->clone = lin_mat_clone;
    A->ops->destroy = lin_mat_destroy;
    return A;
}

/* CVLsLinSysFn: A = I - gamma J, as the model's factorization. */
static int lin_sys(double t, N_Vector y, N_Vector fy, SUNMatrix A, sunbooleantype jok,
                   sunbooleantype *jcur, double gamma, void *user_data, N_Vector t1, N_Vector t2,
                   N_Vector t3)
{
    (void)t, (void)fy, (void)t1, (void)t2, (void)t3;
    lin_mat *c = A->content;
    *jcur = !jok;
    if (!jok) {
        int rc = c->m->lin_jac(user_data, N_VGetArrayPointer(y), c->jz);
        if (rc != 0)
            return rc;
    }
    return c->m->lin_factor(c->jz, gamma, c->f);
}

static SUNLinearSolver_Type lin_ls_type(SUNLinearSolver S)
{
    (void)S;
    return SUNLINEARSOLVER_DIRECT;
}

static SUNLinearSolver_ID lin_ls_id(SUNLinearSolver S)
{
    (void)S;
    return SUNLINEARSOLVER_CUSTOM;
}

static int lin_ls_setup(SUNLinearSolver S, SUNMatrix A)
{
    (void)S, (void)A; /* lin_sys() has factored already */
    return 0;
}

static int lin_ls_solve(SUNLinearSolver S, SUNMatrix A, N_Vector x, N_Vector b, double tol)
{
    (void)S, (void)tol;
    lin_mat *c = A->content;
    if (x != b)
        N_VScale(1.0, b, x);
    c->m->lin_solve(c->f, N_VGetArrayPointer(x));
    return 0;
}

/* Frees the content too (NULL for lin_ls: the matrix holds its data). */
static int custom_ls_free(SUNLinearSolver S)
{
    free(S->content);
    S->content = NULL;
    SUNLinSolFreeEmpty(S);
    return 0;
}

/* A direct linear solver of the given setup and solve, with content_size
 * zeroed bytes of content (none for 0); NULL when out of memory. */
static SUNLinearSolver custom_ls_new(SUNContext sun, size_t content_size,
                                     int (*setup)(SUNLinearSolver, SUNMatrix),
                                     int (*solve)(SUNLinearSolver, SUNMatrix, N_Vector, N_Vector,
                                                  double))
{
    SUNLinearSolver S = SUNLinSolNewEmpty(sun);
    if (!S)
        return NULL;
    if (content_size && !(S->content = calloc(1, content_size))) {
        SUNLinSolFreeEmpty(S);
        return NULL;
    }
    S->ops->gettype = lin_ls_type;
    S->ops->getid = lin_ls_id;
    S->ops->setup = setup;
    S->ops->solve = solve;
    S->ops->free = custom_ls_free;
    return S;
}

/* IDA's Newton matrix is solved by dense LU with partial pivoting, here
 * rather than by SUNDIALS's SUNLinSol_Dense: the library is built without
 * optimization (vec.h), and its triangular solves were the largest single
 * cost of a reduced-model run (18 % under perf, about 1300 solves of an
 * 8 x 8 system per run).  The elimination is the same as the library's,
 * operation for operation (pivot = first largest |entry|, multipliers
 * scaled by the pivot's reciprocal, column-oriented updates, the same
 * substitution order), so the results are bit-identical to it
 * (tests/unit_model.c); the matrix stays a SUNDIALS dense matrix, which
 * the model's Jacobian fills (or IDA's difference quotients). */
typedef struct dense_lu {
    sunindextype piv[MDL_MAXN];
} dense_lu;

static int dense_lu_setup(SUNLinearSolver S, SUNMatrix A)
{
    dense_lu *c = S->content;
    double **a = SUNDenseMatrix_Cols(A);
    int n = (int)SUNDenseMatrix_Columns(A);
    for (int k = 0; k < n; k++) {
        double *ck = a[k];
        int l = k;
        for (int i = k + 1; i < n; i++)
            if (fabs(ck[i]) > fabs(ck[l]))
                l = i;
        c->piv[k] = l;
        if (ck[l] == 0.0)
            return SUNLS_LUFACT_FAIL; /* recoverable: IDA retries with a smaller step */
        if (l != k)
            for (int j = 0; j < n; j++) {
                double t = a[j][l];
                a[j][l] = a[j][k];
                a[j][k] = t;
            }
        double mult = 1.0 / ck[k];
        for (int i = k + 1; i < n; i++)
            ck[i] *= mult;
        for (int j = k + 1; j < n; j++) {
            double *cj = a[j], akj = cj[k];
            if (akj != 0.0)
                for (int i = k + 1; i < n; i++)
                    cj[i] -= akj * ck[i];
        }
    }
    return 0;
}

static int dense_lu_solve(SUNLinearSolver S, SUNMatrix A, N_Vector x, N_Vector b, double tol)
{
    (void)tol;
    const dense_lu *c = S->content;
    double **a = SUNDenseMatrix_Cols(A), *v = N_VGetArrayPointer(x);
    int n = (int)SUNDenseMatrix_Columns(A);
    if (x != b)
        memcpy(v, N_VGetArrayPointer(b), (size_t)n * sizeof(double));
    for (int k = 0; k < n; k++)
        if (c->piv[k] != k) {
            double t = v[k];
            v[k] = v[c->piv[k]];
            v[c->piv[k]] = t;
        }
    for (int k = 0; k < n - 1; k++)
        for (int i = k + 1; i < n; i++)
            v[i] -= a[k][i] * v[k];
    for (int k = n - 1; k > 0; k--) {
        v[k] /= a[k][k];
        for (int i = 0; i < k; i++)
            v[i] -= a[k][i] * v[k];
    }
    v[0] /= a[0][0];
    return 0;
}

/* Newton's method proper for IDA, where the model has an analytic
 * Jacobian: the linear solver forms the Newton matrix at the current
 * iterate (IDAGetCurrentY/Yp/Cj) and factors it for every solve, instead of
 * IDA's modified Newton, which keeps a matrix until cj has moved by 25 %
 * or the iteration fails.  The reduced model's constraint has the slope
 * 3 a Fmax Fl u^2 in u, which changes by orders of magnitude while u heads
 * for zero: a kept matrix makes every correction fall short (integrate.c's
 * drifted() below) and the iteration crawls.  Measured, default 10 deg:
 * 1248 Newton iterations and 17 convergence failures in 377 steps with the
 * kept matrix, 596 and 4 in 364 steps; at rtol 1e-8, 4110 in 1317 steps
 * against 1332 in 947.  An 8 x 8 analytic matrix and its LU cost less than
 * the iteration they save.  IDA's own setup calls then form nothing
 * (jac_in_solve), and its rescaling of the solution for a cj that has
 * moved since the factorization is off (the factorization is at the
 * current cj).  The content starts with a dense_lu, so that
 * dense_lu_setup/solve work on it. */
typedef struct newton_ls {
    dense_lu lu;
    void *ida;
    const mdl_model *m;
    void *ud;  /* the model's context, as IDA's user data */
    long njac; /* matrices formed, for itg_stats */
    double f[MDL_MAXLIN]; /* the model's structured factorization (dae_factor) */
} newton_ls;

static int newton_solve(SUNLinearSolver S, SUNMatrix A, N_Vector x, N_Vector b, double tol)
{
    newton_ls *c = S->content;
    double t, cj;
    N_Vector y, yp;
    if (IDAGetCurrentTime(c->ida, &t) < 0 || IDAGetCurrentCj(c->ida, &cj) < 0 ||
        IDAGetCurrentY(c->ida, &y) < 0 || IDAGetCurrentYp(c->ida, &yp) < 0)
        return SUNLS_MEM_NULL;
    c->njac++;
    if (c->m->dae_factor && c->m->dae_factor(c->ud, cj, N_VGetArrayPointer(y), c->f) == 0) {
        if (x != b)
            N_VScale(1.0, b, x);
        c->m->dae_solve(c->f, N_VGetArrayPointer(x));
        return 0;
    }
    /* no structured solve, or a pivot it refused: dense LU with pivoting */
    if (c->m->res_jac(t, cj, y, yp, NULL, A, c->ud, NULL, NULL, NULL) != 0)
        return SUNLS_PACKAGE_FAIL_REC;
    int rc = dense_lu_setup(S, A);
    return rc != 0 ? rc : dense_lu_solve(S, A, x, b, tol);
}

static int newton_setup(SUNLinearSolver S, SUNMatrix A)
{
    (void)S, (void)A; /* newton_solve() factors */
    return 0;
}

/* IDA's Jacobian callback with newton_ls attached: the solve forms it. */
static int jac_in_solve(double t, double cj, N_Vector y, N_Vector yp, N_Vector r, SUNMatrix J,
                        void *user_data, N_Vector t1, N_Vector t2, N_Vector t3)
{
    (void)t, (void)cj, (void)y, (void)yp, (void)r, (void)J, (void)user_data, (void)t1, (void)t2,
        (void)t3;
    return 0;
}

/* Output bookkeeping shared by both drivers: the grid (kmax < 0 when none
 * is sampled) and the step observer. */
typedef struct grid {
    double dt;
    long k, kmax;
    itg_sink sink;
    itg_step step;
    void *data;
} grid;

/* The step observer's view of the last step: the solver's interpolant and
 * its derivative (for the DAE, the derivative of the differential states'
 * polynomials: the algebraic ones are outside the error test, so a rate
 * formed from them inside a step is not the rate of the states). */
typedef struct interp_data {
    void *mem;
    int is_dae;
    N_Vector v, vd;
    int n;
} interp_data;

static int interp(void *idata, double t, double *y, double *yp)
{
    interp_data *d = idata;
    int (*dky)(void *, double, int, N_Vector) = d->is_dae ? IDAGetDky : CVodeGetDky;
    if (dky(d->mem, t, 0, d->v) < 0 || dky(d->mem, t, 1, d->vd) < 0)
        return -1;
    memcpy(y, N_VGetArrayPointer(d->v), (size_t)d->n * sizeof(double));
    memcpy(yp, N_VGetArrayPointer(d->vd), (size_t)d->n * sizeof(double));
    return 0;
}

/* The explicit start's substeps: linear between their ends. */
typedef struct linear_data {
    const double *y0, *y1;
    double t0, h;
    int n;
} linear_data;

static int linear_interp(void *idata, double t, double *y, double *yp)
{
    const linear_data *d = idata;
    double wgt = (t - d->t0) / d->h;
    for (int i = 0; i < d->n; i++) {
        y[i] = d->y0[i] + wgt * (d->y1[i] - d->y0[i]);
        yp[i] = (d->y1[i] - d->y0[i]) / d->h;
    }
    return 0;
}

/* The observer's failure is the interpolant's (met_point), not memory. */
static int observe(grid *g, double t, const double *y, const double *yp, itg_interp f,
                   void *idata, char *err, size_t errlen)
{
    if (!g->step || g->step(g->data, t, y, yp, f, idata) == 0)
        return 0;
    snprintf(err, errlen, "evaluating the solution for the metrics failed near t = %.6g s", t);
    return ITG_FAIL;
}

static double grid_t(const grid *g, long k) { return (double)k * g->dt; }

/* In one-step mode the solvers' own step limit (per call) never trips, so
 * the drivers count steps themselves, across pieces. */
typedef struct budget {
    long used, max;
} budget_t;

/* A tiny slack so that a grid point that equals a piece end up to rounding
 * is taken in the piece that ends there. */
static int grid_due(const grid *g, double tcur)
{
    return g->k <= g->kmax && grid_t(g, g->k) <= tcur + 1e-12 * fmax(1.0, tcur);
}

static int run_cvode(itg_work *w, const mdl_model *m, mdl_ctx *ctx, const double *y0,
                     const itg_opts *o, grid *g, budget_t *budget, itg_stats *st, char *err,
                     size_t errlen)
{
    int rc = ITG_OK;
    int n = m->n;
    if (!w->cvode || w->cv_n != n || w->cv_plain != o->plain_vec) {
        free_cvode(w);
        w->cv_y = N_VNew_Serial(n, w->sun);
        w->cv_tmp = N_VNew_Serial(n, w->sun);
        w->cv_ip = N_VNew_Serial(n, w->sun);
        w->cv_ipd = N_VNew_Serial(n, w->sun);
        if (!w->cv_y || !w->cv_tmp || !w->cv_ip || !w->cv_ipd)
            return ITG_ENOMEM;
        /* Fused vector operations: without them CVodeGetDky's linear
         * combination of the Nordsieck columns runs as a chain of
         * N_VLinearSum calls, and sampling the 2001 grid points cost a third
         * of the run (callgrind). CVODE clones its work vectors from y. */
        N_Vector vs[] = {w->cv_y, w->cv_tmp, w->cv_ip, w->cv_ipd};
        for (size_t i = 0; i < sizeof vs / sizeof vs[0]; i++) {
            N_VEnableFusedOps_Serial(vs[i], SUNTRUE);
            if (!o->plain_vec)
                vec_tune(vs[i]); /* vec.h: the library's kernels are -O0 */
        }
        w->cvode = CVodeCreate(CV_BDF, w->sun);
        w->cv_A = SUNDenseMatrix(n, n, w->sun);
        w->cv_LS = SUNLinSol_Dense(w->cv_y, w->cv_A, w->sun);
        w->cv_sA = lin_mat_new(w->sun);
        w->cv_sLS = custom_ls_new(w->sun, 0, lin_ls_setup, lin_ls_solve);
        if (!w->cvode || !w->cv_A || !w->cv_LS || !w->cv_sA || !w->cv_sLS)
            return ITG_ENOMEM;
        memcpy(N_VGetArrayPointer(w->cv_y), y0, (size_t)n * sizeof(double));
        TRY(CVodeInit(w->cvode, m->rhs, 0.0, w->cv_y));
        TRY(CVodeSetErrHandlerFn(w->cvode, quiet_errors, NULL));
        w->cv_n = n;
        w->cv_plain = o->plain_vec;
    }
    void *cv = w->cvode;
    /* Attaching a linear solver allocates CVODE's interface memory anew, so
     * it happens only when the model or the choice changes.  Never call
     * CVodeSetJacFn with the structured solver attached: it replaces the
     * linear system function with CVODE's own, which needs a dense matrix. */
    int structured = m->lin_jac && m->lin_factor && m->lin_solve && !o->dense_lin;
    if (w->cv_model != m || w->cv_structured != structured) {
        w->cv_model = NULL;
        if (structured) {
            ((lin_mat *)w->cv_sA->content)->m = m;
            TRY(CVodeSetLinearSolver(cv, w->cv_sLS, w->cv_sA));
            TRY(CVodeSetLinSysFn(cv, lin_sys));
        } else {
            TRY(CVodeSetLinearSolver(cv, w->cv_LS, w->cv_A));
            TRY(CVodeSetJacFn(cv, m->jac));
        }
        w->cv_model = m;
        w->cv_structured = structured;
    }
    double *y = N_VGetArrayPointer(w->cv_y), *tmp = N_VGetArrayPointer(w->cv_tmp);
    memcpy(y, y0, (size_t)n * sizeof(double));

    double edges[2], ends[3];
    int ne = inp_edges(ctx->u, 0.0, o->t_end, edges), np = 0;
    for (int i = 0; i < ne; i++)
        ends[np++] = edges[i];
    ends[np++] = o->t_end;

    interp_data ip = {cv, 0, w->cv_ip, w->cv_ipd, n};
    double t0 = 0.0;
    for (int piece = 0; piece < np; piece++) {
        double tb = ends[piece];
        ctx->tin = 0.5 * (t0 + tb);
        if ((rc = observe(g, t0, y, NULL, NULL, NULL, err, errlen)) != 0)
            goto fail;
        TRY(CVodeReInit(cv, t0, w->cv_y));
        TRY(CVodeSStolerances(cv, o->rtol, o->atol));
        TRY(CVodeSetUserData(cv, ctx));
        TRY(CVodeSetStopTime(cv, tb));
        for (;;) {
            double tcur = t0;
            int flag = CVode(cv, tb, w->cv_y, &tcur, CV_ONE_STEP);
            if (++budget->used > budget->max) {
                snprintf(err, errlen, "more than %ld steps (stalled at t = %.6g s)", budget->max,
                         tcur);
                rc = ITG_FAIL;
                goto fail;
            }
            if (flag < 0) {
                char *name = CVodeGetReturnFlagName(flag); /* malloc'd in SUNDIALS 6 */
                snprintf(err, errlen, "CVode failed at t = %.6g s: %s", tcur, name ? name : "?");
                free(name);
                rc = ITG_FAIL;
                goto fail;
            }
            while (grid_due(g, tcur)) {
                double tk = fmin(grid_t(g, g->k), tcur);
                TRY(CVodeGetDky(cv, tk, 0, w->cv_tmp));
                if (g->sink(g->data, grid_t(g, g->k), tmp) != 0) {
                    snprintf(err, errlen, "output sink failed");
                    rc = ITG_ENOMEM;
                    goto fail;
                }
                g->k++;
            }
            /* no derivative at the step end: the model's rates from y */
            if ((rc = observe(g, tcur, y, NULL, interp, &ip, err, errlen)) != 0)
                goto fail;
            if (flag == CV_TSTOP_RETURN || tcur >= tb)
                break;
        }
        long nst = 0, nfe = 0, nje = 0, nfeLS = 0;
        CVodeGetNumSteps(cv, &nst);
        CVodeGetNumRhsEvals(cv, &nfe);
        CVodeGetNumJacEvals(cv, &nje);
        CVodeGetNumLinRhsEvals(cv, &nfeLS);
        st->steps += nst;
        st->rhs_calls += nfe + nfeLS;
        st->jac_evals += nje;
        st->pieces++;
        t0 = tb;
    }
fail:
    return rc;
}

/* Whether the algebraic unknowns of y (IDA's last accepted state) are
 * further than their Newton tolerance, rtol |y| + atol, from the values
 * that solve the constraints at y's differential states.
 *
 * They can be far: the reduced model's constraint has the slope
 * 3 a Fmax Fl u^2 in u, IDA keeps its Newton matrix over many steps, and a
 * matrix formed while |u| was larger has that slope too steep, so each
 * correction falls short by the ratio; IDA accepts a step after a single
 * such iteration when an earlier step converged fast (its convergence test
 * carries the rate over), and u is out of the error test.  Measured
 * (Fmax 75, Vmax 7111, ks 1.875, 10 deg, rtol 1e-5): five steps of
 * 37.5 us on one matrix formed at u2 = 0.31, one iteration each, left u2 at
 * 0.058 where the constraint gives 0.097.  Every retry then starts Newton
 * at u2 = 0.058 with the slope 3x too small there: the first correction
 * overshoots past the root, the second is larger still (rate 1.8 > 0.9),
 * and the step shrinks to 1.4e-10 s without converging: IDA_CONV_FAIL. */
static int drifted(const mdl_model *m, const mdl_ctx *ctx, double t, const double *y,
                   double rtol, const double *atol)
{
    double yc[MDL_MAXN], ypc[MDL_MAXN];
    memcpy(yc, y, (size_t)m->n * sizeof(double));
    if (m->consistent(ctx, t, yc, ypc) != 0)
        return 0;
    for (int i = m->ndiff; i < m->n; i++)
        if (fabs(y[i] - yc[i]) > rtol * fabs(yc[i]) + atol[i])
            return 1;
    return 0;
}

/* Below this an accepted IDA step that needed a failed try first is a stall
 * (run_ida): 1e-3 of the explicit substep. */
#define HSTALL 1e-10

/* Whether IDA's last step was accepted after a convergence or error-test
 * failure shrank it below HSTALL; *nfail carries the failure count from
 * the previous call (0 at a piece's start). */
static int stalled_step(void *ida, long *nfail)
{
    long ncf = 0, netf = 0;
    double h = 0.0;
    IDAGetNumNonlinSolvConvFails(ida, &ncf);
    IDAGetNumErrTestFails(ida, &netf);
    int failed = ncf + netf > *nfail;
    *nfail = ncf + netf;
    return failed && IDAGetLastStep(ida, &h) == IDA_SUCCESS && fabs(h) < HSTALL;
}

static int run_ida(itg_work *w, const mdl_model *m, mdl_ctx *ctx, const double *y0,
                   const itg_opts *o, grid *g, budget_t *budget, itg_stats *st, char *err,
                     size_t errlen)
{
    int rc = ITG_OK;
    int n = m->n;
    if (!w->ida || w->ida_n != n || w->ida_plain != o->plain_vec) {
        free_ida(w);
        N_Vector *v[] = {&w->ida_y, &w->ida_yp, &w->ida_tmp, &w->ida_id, &w->ida_atol, &w->ida_ip,
                     &w->ida_ipd};
        for (size_t i = 0; i < sizeof v / sizeof v[0]; i++) {
            if (!(*v[i] = N_VNew_Serial(n, w->sun)))
                return ITG_ENOMEM;
            N_VEnableFusedOps_Serial(*v[i], SUNTRUE); /* as for CVODE above */
            if (!o->plain_vec)
                vec_tune(*v[i]);
        }
        w->ida = IDACreate(w->sun);
        w->ida_A = SUNDenseMatrix(n, n, w->sun);
        w->ida_LS = custom_ls_new(w->sun, sizeof(dense_lu), dense_lu_setup, dense_lu_solve);
        w->ida_dLS = SUNLinSol_Dense(w->ida_y, w->ida_A, w->sun);
        w->ida_nLS = custom_ls_new(w->sun, sizeof(newton_ls), newton_setup, newton_solve);
        if (!w->ida || !w->ida_A || !w->ida_LS || !w->ida_dLS || !w->ida_nLS)
            return ITG_ENOMEM;
        ((newton_ls *)w->ida_nLS->content)->ida = w->ida;
        N_VConst(0.0, w->ida_y);
        N_VConst(0.0, w->ida_yp);
        TRY(IDAInit(w->ida, m->res, 0.0, w->ida_y, w->ida_yp));
        w->ida_dense = -1, w->ida_model = NULL;
        TRY(IDASetErrHandlerFn(w->ida, quiet_errors, NULL));
        TRY(IDARootInit(w->ida, m->nroots, m->roots));
        double *id = N_VGetArrayPointer(w->ida_id);
        for (int i = 0; i < n; i++)
            id[i] = i < m->ndiff ? 1.0 : 0.0;
        TRY(IDASetId(w->ida, w->ida_id));
        TRY(IDASetSuppressAlg(w->ida, SUNTRUE));
        /* Where u crosses zero, Newton on the cube converges only linearly
         * (rate 2/3 from a far predictor); with IDA's default 4 iterations
         * every try fails, the step shrinks, and a smaller step makes the
         * cube's root smaller still: a stall.  Measured over rtol 1e-8..1e-4
         * and atol 1e-9..1e-6: 4 iterations stall at about half the settings,
         * 10 at none, 30 at none (and fewer steps); see tests/unit_model.c. */
        TRY(IDASetMaxNonlinIters(w->ida, 30));
        w->ida_n = n;
        w->ida_plain = o->plain_vec;
    }
    void *ida = w->ida;
    /* as for CVODE: attaching allocates IDA's interface memory anew */
    /* Newton proper where the model has a Jacobian; with dense_lin, or
     * without one, IDA's modified Newton */
    int newton = m->res_jac && !o->dense_lin;
    newton_ls *nls = w->ida_nLS->content;
    if (w->ida_dense != o->dense_lin || w->ida_model != m) {
        w->ida_dense = -1;
        if (newton) {
            nls->m = m;
            TRY(IDASetLinearSolver(ida, w->ida_nLS, w->ida_A));
            TRY(IDASetJacFn(ida, jac_in_solve));
            TRY(IDASetLinearSolutionScaling(ida, SUNFALSE));
        } else {
            TRY(IDASetLinearSolver(ida, o->dense_lin ? w->ida_dLS : w->ida_LS, w->ida_A));
            TRY(IDASetJacFn(ida, m->res_jac)); /* NULL: difference quotients */
        }
        w->ida_dense = o->dense_lin;
        w->ida_model = m;
    }
    nls->ud = ctx;
    nls->njac = 0;
    double *y = N_VGetArrayPointer(w->ida_y), *yp = N_VGetArrayPointer(w->ida_yp);
    double *tmp = N_VGetArrayPointer(w->ida_tmp), *atol = N_VGetArrayPointer(w->ida_atol);
    memcpy(y, y0, (size_t)n * sizeof(double));
    for (int i = 0; i < n; i++)
        /* Algebraic unknowns are out of the error test, but Newton's
         * convergence test weighs them too: a cube root of a force
         * residual is only resolved to about the cube root of its
         * tolerance. */
        atol[i] = i < m->ndiff ? o->atol : fmax(o->atol, 1e-6);

    double edges[2], ends[3];
    int ne = inp_edges(ctx->u, 0.0, o->t_end, edges), np = 0;
    for (int i = 0; i < ne; i++)
        ends[np++] = edges[i];
    ends[np++] = o->t_end;
    if (m->init_branches)
        m->init_branches(ctx, 0.0, y);

    interp_data ip = {ida, 1, w->ida_ip, w->ida_ipd, n};
    double t0 = 0.0;
    /* bridge: this restart follows an IDA failure (below); streak: how many
     * bridges in a row IDA got less than 2 us past, which doubles the
     * explicit span each time (up to 64 us: a muscle held near isometric). */
    int piece = 0, bridges = 0, bridge = 0, streak = 0;
    while (piece < np) {
        double tb = ends[piece];
        ctx->tin = 0.5 * (t0 + tb);
        if (m->consistent(ctx, t0, y, yp) != 0) {
            snprintf(err, errlen, "no consistent state at t = %.6g s", t0);
            rc = ITG_FAIL;
            goto fail;
        }
        if ((rc = observe(g, t0, y, yp, NULL, NULL, err, errlen)) != 0)
            goto fail;
        /* Grid points at t0 itself (the first one) come from the state. */
        while (grid_due(g, t0)) {
            if (g->sink(g->data, grid_t(g, g->k), y) != 0) {
                snprintf(err, errlen, "output sink failed");
                rc = ITG_ENOMEM;
                goto fail;
            }
            g->k++;
        }
        /* An explicit start where the DAE cannot leave rest, or a bridge
         * (model.h); grid points inside are linear between substeps 0.1 us
         * apart.  Substeps count against the step budget. */
        double umin = bridge ? m->bridge_u : m->start_u;
        int maxsub = bridge ? 20 << streak : 20;
        for (int sub = 0; m->slowest && sub < maxsub && m->slowest(ctx, y) < umin && t0 < tb;
             sub++) {
            if (++budget->used > budget->max) {
                snprintf(err, errlen, "more than %ld steps (stalled at t = %.6g s)", budget->max,
                         t0);
                rc = ITG_FAIL;
                goto fail;
            }
            double h = fmin(1e-7, tb - t0), prev[MDL_MAXN];
            memcpy(prev, y, (size_t)n * sizeof(double));
            if (m->start_step(ctx, t0, y, h) != 0) {
                snprintf(err, errlen, "explicit start failed at t = %.6g s", t0);
                rc = ITG_FAIL;
                goto fail;
            }
            while (grid_due(g, t0 + h)) {
                double wgt = (grid_t(g, g->k) - t0) / h;
                for (int i = 0; i < n; i++)
                    tmp[i] = prev[i] + wgt * (y[i] - prev[i]);
                if (g->sink(g->data, grid_t(g, g->k), tmp) != 0) {
                    snprintf(err, errlen, "output sink failed");
                    rc = ITG_ENOMEM;
                    goto fail;
                }
                g->k++;
            }
            linear_data ld = {prev, y, t0, h, n};
            if ((rc = observe(g, t0 + h, y, NULL, linear_interp, &ld, err, errlen)) != 0)
                goto fail;
            t0 += h;
            st->rhs_calls += 5; /* four stages and the consistent end */
        }
        bridge = 0;
        if (t0 >= tb) { /* the substeps reached the piece's end */
            piece++;
            continue;
        }
        m->consistent(ctx, t0, y, yp);
        TRY(IDAReInit(ida, t0, w->ida_y, w->ida_yp));
        TRY(IDASVtolerances(ida, o->rtol, w->ida_atol));
        TRY(IDASetUserData(ida, ctx));
        TRY(IDASetStopTime(ida, tb));
        double tcur = t0;
        int flag, refix = 0, stalled = 0;
        long nfail = 0;
        for (;;) {
            flag = IDASolve(ida, tb, &tcur, w->ida_y, w->ida_yp, IDA_ONE_STEP);
            if (++budget->used > budget->max) {
                snprintf(err, errlen, "more than %ld steps (stalled at t = %.6g s)", budget->max,
                         tcur);
                rc = ITG_FAIL;
                goto fail;
            }
            /* A muscle velocity u crossing zero fast: u ~ cbrt(t - t0) has an
             * infinite slope there, and at tight tolerances IDA's corrector
             * cannot step across (measured: IDA_CONV_FAIL at rtol 1e-8, 1 deg,
             * a 0.2 ms pulse; at 5 deg and rtol 1e-8 with |u| = 0.012).  IDA
             * returns the last good state; when some active |u| is below the
             * model's bridge_u there, explicit substeps carry the states on
             * until it is above (at most 2 us, doubled while IDA keeps failing
             * within 2 us) and IDA restarts behind them.
             *
             * IDA also fails when its last state's algebraic unknowns have
             * drifted from the constraint (drifted() above): the piece
             * restarts there with them solved afresh (the same path; no
             * substeps unless |u| is then below bridge_u). */
            if ((flag == IDA_CONV_FAIL || flag == IDA_ERR_FAIL) && bridges < 1000 && tcur > t0 &&
                ((m->slowest && m->slowest(ctx, y) < m->bridge_u) ||
                 drifted(m, ctx, tcur, y, o->rtol, atol))) {
                bridges++;
                bridge = 1;
                break;
            }
            if (flag < 0) {
                char *name = IDAGetReturnFlagName(flag); /* malloc'd in SUNDIALS 6 */
                snprintf(err, errlen, "IDASolve failed at t = %.6g s: %s", tcur, name ? name : "?");
                free(name);
                rc = ITG_FAIL;
                goto fail;
            }
            while (grid_due(g, tcur)) {
                double tk = fmin(grid_t(g, g->k), tcur);
                TRY(IDAGetDky(ida, tk, 0, w->ida_tmp));
                if (g->sink(g->data, grid_t(g, g->k), tmp) != 0) {
                    snprintf(err, errlen, "output sink failed");
                    rc = ITG_ENOMEM;
                    goto fail;
                }
                g->k++;
            }
            /* y' from IDA: the polynomial's derivative at tcur */
            if ((rc = observe(g, tcur, y, yp, interp, &ip, err, errlen)) != 0)
                goto fail;
            if (flag == IDA_ROOT_RETURN || flag == IDA_TSTOP_RETURN || tcur >= tb)
                break;
            /* The same crossing can stall IDA without a failure: each try
             * fails, the step shrinks, and with it the tendon's part of the
             * Newton matrix's u column (Kt Vmax / cj) while the
             * constraint's own (3 a Fmax Fl u^2) vanishes; IDA accepts
             * steps ever shorter, down to 1e-19 s, where t no longer
             * moves, until the step budget is spent (measured: one run of
             * the Sobol study at rtol 1e-5, the agonist's u1 crossing zero
             * 7 us after the pulse's end).  An accepted step that a failure
             * shrank below HSTALL, with an active |u| below bridge_u, is
             * bridged like a failure. */
            if (m->slowest && bridges < 1000 && stalled_step(ida, &nfail) &&
                m->slowest(ctx, y) < m->bridge_u) {
                bridges++;
                bridge = stalled = 1;
                break;
            }
            if (m->fix_branches && m->fix_branches(ctx, y) > 0) {
                refix = 1; /* a crossing no root reported (model_reduced.c) */
                break;
            }
        }
        long nst = 0, nre = 0, nje = 0, nreLS = 0;
        IDAGetNumSteps(ida, &nst);
        IDAGetNumResEvals(ida, &nre);
        IDAGetNumJacEvals(ida, &nje);
        IDAGetNumLinResEvals(ida, &nreLS);
        st->steps += nst;
        st->rhs_calls += nre + nreLS;
        st->jac_evals += newton ? nls->njac : nje;
        nls->njac = 0;
        st->pieces++;
        if (flag == IDA_ROOT_RETURN) {
            int found[MDL_MAXROOTS] = {0};
            TRY(IDAGetRootInfo(ida, found));
            m->switch_branch(ctx, found);
            t0 = tcur; /* restart the same piece from the root */
            continue;
        }
        if (flag < 0 || refix || stalled) {
            if (flag < 0 || stalled) /* IDA got less than 2 us past the last bridge */
                streak = tcur - t0 < 2e-6 ? (streak < 5 ? streak + 1 : 5) : 0;
            t0 = tcur; /* bridge the crossing, or restart on the right branch */
            continue;
        }
        t0 = tb;
        piece++;
    }
fail:
    return rc;
}

int itg_run(itg_work *w, const mdl_model *model, mdl_ctx *ctx, const double *y0,
            const itg_opts *o, const itg_output *out, itg_stats *st, char *err, size_t errlen)
{
    grid g = {o->dt, 0, out->grid ? (long)floor(o->t_end / o->dt * (1.0 + 1e-12)) : -1,
              out->grid, out->step, out->data};
    memset(st, 0, sizeof *st);
    err[0] = '\0';
    if (model->n > MDL_MAXN) {
        snprintf(err, errlen, "model %s has more than %d unknowns", model->name, MDL_MAXN);
        return ITG_ESETUP;
    }
    budget_t budget = {0, o->max_steps > 0 ? o->max_steps : 50000};
    int rc = model->is_dae ? run_ida(w, model, ctx, y0, o, &g, &budget, st, err, errlen)
                           : run_cvode(w, model, ctx, y0, o, &g, &budget, st, err, errlen);
    if (rc == ITG_OK && g.k <= g.kmax) {
        snprintf(err, errlen, "integration ended before the last output time");
        rc = ITG_FAIL;
    }
    return rc;
}
