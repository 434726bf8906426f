/* integrate.h - integrate a model over [0, t_end] with SUNDIALS.
 *
 * The complete model (an ODE) goes to CVODE: BDF with Newton iteration and
 * the model's analytic Jacobian; the Newton matrix I - gamma J is solved by
 * the model's structured elimination (model.h lin_*) through a SUNDIALS
 * custom matrix and linear solver, or by SUNDIALS's dense LU for a model
 * without one.  The reduced model (a DAE) goes to IDA with a dense LU (the
 * library's elimination, compiled here) and the model's analytic Jacobian
 * (model.h res_jac; difference quotients for a model without one).  Both
 * solvers' vectors carry the kernels of vec.h.  The neural input is
 * discontinuous at t1 and t2: each piece between edges is a separate
 * initial-value problem (the solver stops at the edge and is re-initialized
 * there).  For the DAE, the model's branch roots
 * (a = c, Ft = Ftc, lm = lms, lm = lmc) end a piece too, and a piece that
 * starts at rest begins with the model's explicit start (model.h).
 *
 * Output is sampled on the fixed grid t_k = k dt, k = 0 .. floor(t_end/dt),
 * from the solver's interpolating polynomial (CVodeGetDky / IDAGetDky) while
 * the solver takes its own steps; the step size is never capped by dt.  Every
 * step end goes to an observer as well, with that polynomial (the metrics
 * read the solution there, metrics.h).
 *
 * An itg_work holds the SUNDIALS objects and is reused across runs of the
 * same process (creating them costs about as much as a run).  It is not
 * shared between threads.  Owner: the caller of itg_work_new(); itg_work_free()
 * accepts NULL.
 *
 * Return codes: 0 ok, > 0 the solver failed (the message says which call and
 * why; the run becomes a failed row), < 0 out of memory or bad setup. */
#ifndef ITG_INTEGRATE_H
#define ITG_INTEGRATE_H

#include <stddef.h>

#include "plant/model.h"
#include "plant/traj.h"

enum { ITG_OK = 0, ITG_FAIL = 1, ITG_ENOMEM = -1, ITG_ESETUP = -2 };

typedef struct itg_opts {
    double t_end, dt;
    double rtol, atol;
    long max_steps; /* for the whole run, all pieces; 0: default 50000 */
    int dense_lin;  /* 1: SUNDIALS's dense LU even where the model has a
                     * structured Newton solve, and for a DAE in place of
                     * integrate.c's own (bit-identical) dense LU (tests and
                     * bench compare them) */
    int plain_vec;  /* 1: the library's own serial vector kernels, not vec.h's
                     * (bit-identical results; tests and bench compare them) */
} itg_opts;

typedef struct itg_stats {
    long steps, rhs_calls, jac_evals, pieces;
} itg_stats;

typedef struct itg_work itg_work;

itg_work *itg_work_new(void);
void itg_work_free(itg_work *w);

/* What the run reports, through callbacks that return 0 to go on.
 *
 * grid: every row of the output grid, row being the model state there
 * (model->n values); NULL samples no grid at all.  Nonzero: out of memory.
 * step: every step end, in time order: y is the state at t (complete and
 * consistent) and yp, when not NULL, its derivative from the solver (else
 * the model's rates from y serve); interp(idata, t', y', yp') evaluates the
 * solver's interpolating polynomial of the step just taken and its
 * derivative at any t' in it (0 ok).  interp is NULL at the start of each
 * piece, where no step leads to t (the first call is at t = 0).  Nonzero:
 * the run fails with a message. */
typedef int (*itg_sink)(void *data, double t, const double *y);
typedef int (*itg_interp)(void *idata, double t, double *y, double *yp);
typedef int (*itg_step)(void *data, double t, const double *y, const double *yp,
                        itg_interp interp, void *idata);

typedef struct itg_output {
    itg_sink grid;
    itg_step step;
    void *data; /* passed to both */
} itg_output;

/* Integrate model from y0 (model->n values; for a DAE only the differential
 * part is read, the rest is made consistent). */
int itg_run(itg_work *w, const mdl_model *model, mdl_ctx *ctx, const double *y0,
            const itg_opts *o, const itg_output *out, itg_stats *st, char *err, size_t errlen);

#endif
