/* model.h - the two plant models behind one interface (spec sections 5, 6).
 *
 * The complete model is an ODE, integrated by CVODE: rhs() has CVODE's
 * callback shape and jac() gives its analytic Jacobian.  The reduced model
 * is written as a DAE (see model_reduced.c for why) and integrated by IDA:
 * res() is the residual, roots() the branch switches at a = c.
 *
 * Both models read their parameters and input from a mdl_ctx passed as
 * user_data; the context also holds the model's own state (the reduced
 * model's branches, model_reduced.h), so a context belongs to one
 * integration at a time.  mdl_ctx_init() makes one for a model.
 *
 * Callbacks return 0 on success, > 0 for a state they cannot evaluate (the
 * solver then retries with a smaller step), never < 0. */
#ifndef MDL_MODEL_H
#define MDL_MODEL_H

#include <nvector/nvector_serial.h>
#include <sundials/sundials_matrix.h>

#include "plant/equil.h"
#include "plant/input.h"
#include "plant/params.h"

#define MDL_MAXN 10
#define MDL_MAXROOTS 10
#define MDL_MAXLIN 32 /* doubles of a structured Newton solve's data (lin_* below) */

typedef struct mdl_ctx {
    const prm_values *p;
    const inp_pulse *u;
    /* A time strictly inside the piece being integrated.  The input is
     * piecewise constant, and the solvers evaluate the model at the piece's
     * own end (the stop time); read at t, the input would already take the
     * next piece's value there, a first-order error in the last step.  So
     * the models read the input at tin, and the integrator sets it. */
    double tin;
    /* The model's private state (state_new below), NULL for a model
     * without; owned by the context (mdl_ctx_release). */
    void *state;
} mdl_ctx;

typedef struct mdl_model {
    const char *name;
    int n;       /* unknowns: states (ODE) or states and algebraic variables (DAE) */
    int ndiff;   /* of which differential; the first ndiff entries */
    int is_dae;
    const char *const *names;
    /* Optional: the model's private state for one integration, allocated
     * and set to its starting value (NULL: out of memory), and freed
     * (accepts NULL).  Only the model reads it, through ctx->state. */
    void *(*state_new)(void);
    void (*state_free)(void *state);
    int ift[2]; /* indices of Ft1 and Ft2 in the state (theta, dtheta are 0, 1) */
    /* Initial state of spec 4.15 / 5.27, or the resting state rest
     * (equil.h: theta, and lm, Ft, a of each muscle) when rest != NULL;
     * velocities 0.  Reads ctx->p only: ctx->state may be NULL here. */
    void (*initial)(const mdl_ctx *ctx, const eq_state *rest, double *y);
    /* ODE form */
    int (*rhs)(double t, N_Vector y, N_Vector ydot, void *user_data);
    int (*jac)(double t, N_Vector y, N_Vector fy, SUNMatrix J, void *user_data, N_Vector t1,
               N_Vector t2, N_Vector t3);
    /* Optional (ODE): CVODE's Newton matrix I - gamma J solved along the
     * model's structure instead of by dense LU (integrate.c).  lin_jac()
     * stores the nonzeros of J at y in jz (MDL_MAXLIN doubles, the model's
     * own layout); lin_factor() prepares the elimination for gamma in f
     * (> 0: a pivot too small to trust, and CVODE retries with a smaller
     * step); lin_solve() overwrites b with the solution x.  jac() puts
     * lin_jac()'s entries in a dense matrix (the dense path, and the tests'
     * reference for the elimination). */
    int (*lin_jac)(const mdl_ctx *ctx, const double *y, double *jz);
    int (*lin_factor)(const double *jz, double gamma, double *f);
    void (*lin_solve)(const double *f, double *b);
    /* DAE form: residual, consistent y' (and algebraic part of y) for a
     * given differential state, and the branch roots. */
    int (*res)(double t, N_Vector y, N_Vector yp, N_Vector r, void *user_data);
    /* Optional (DAE): the Newton matrix dF/dy + cj dF/dy' of res() at
     * (y, yp), analytic, in IDA's IDALsJacFn shape (J dense n x n, every
     * entry set; r, t1-t3 unused); without it IDA forms it by difference
     * quotients, n extra residuals each time. */
    int (*res_jac)(double t, double cj, N_Vector y, N_Vector yp, N_Vector r, SUNMatrix J,
                   void *user_data, N_Vector t1, N_Vector t2, N_Vector t3);
    /* Optional (DAE, with res_jac): that matrix at y eliminated along the
     * model's structure.  dae_factor() stores what dae_solve() needs in f
     * (MDL_MAXLIN doubles; > 0: a pivot too small to trust, and the
     * integrator factors res_jac()'s matrix with pivoting instead);
     * dae_solve() overwrites b with the solution x of J x = b. */
    int (*dae_factor)(const mdl_ctx *ctx, double cj, const double *y, double *f);
    void (*dae_solve)(const double *f, double *b);
    int (*consistent)(const mdl_ctx *ctx, double t, double *y, double *yp);
    /* Optional (DAE): explicit substeps where IDA's Newton iteration cannot
     * work.  slowest() is the smallest |u| of an active muscle; a piece whose
     * state has it below start_u begins with explicit substeps of start_step
     * (length h from t; y complete and consistent on return) until it is
     * above (model_reduced.c: from rest the DAE cannot leave u = 0).  Where
     * IDA's corrector fails with it below bridge_u (a fast zero crossing of
     * u), the same substeps carry the state on and IDA restarts behind them
     * (integrate.c). */
    double (*slowest)(const mdl_ctx *ctx, const double *y);
    double start_u, bridge_u;
    int (*start_step)(const mdl_ctx *ctx, double t, double *y, double h);
    int nroots;
    int (*roots)(double t, N_Vector y, N_Vector yp, double *g, void *user_data);
    /* Set the branch state from y, and update it at a root from the root
     * directions (IDAGetRootInfo's rootsfound). */
    void (*init_branches)(mdl_ctx *ctx, double t, const double *y);
    void (*switch_branch)(mdl_ctx *ctx, const int *rootsfound);
    /* Optional: put right any branch the state has clearly left (a crossing
     * the root finder could not see); returns how many it changed. */
    int (*fix_branches)(mdl_ctx *ctx, const double *y);
    /* d(dtheta)/dt, dFt1/dt and dFt2/dt at the state y, from the model: the
     * metrics' rates where the solver gives none (sim.c). */
    void (*rates)(const mdl_ctx *ctx, const double *y, double r[3]);
    /* Trajectory row (traj.h columns) of the state y at time t. */
    void (*outputs)(const mdl_ctx *ctx, double t, const double *y, double *row);
} mdl_model;

extern const mdl_model mdl_complete;
extern const mdl_model mdl_reduced;

/* A context for integrating m with parameters p and input u (both
 * borrowed, they must outlive it), tin 0 and m's private state.  Returns 0,
 * or -1 when the state cannot be allocated.  Release with
 * mdl_ctx_release(), which accepts a context whose init failed. */
int mdl_ctx_init(mdl_ctx *ctx, const mdl_model *m, const prm_values *p, const inp_pulse *u);
void mdl_ctx_release(mdl_ctx *ctx, const mdl_model *m);

/* The trajectory columns every model fills the same way (traj.h): t, theta
 * and dtheta (y[0], y[1]), Ft1, Ft2, a1, a2 (y[idx[0..3]]) and the neural
 * inputs n1, n2 at t.  The models' outputs() add the muscle columns. */
void mdl_row_common(const mdl_ctx *ctx, double t, const double *y, const int *idx, double *row);

#endif
