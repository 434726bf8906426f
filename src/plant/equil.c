/* equil.c - static equilibrium by bracketed root finding (GSL Brent). */
#include "plant/equil.h"

#include "plant/curves.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>
#include <math.h>

int eq_brent(double (*f)(double x, void *data), void *data, double lo, double hi, double xtol,
             double *root)
{
    double flo = f(lo, data), fhi = f(hi, data);
    if (flo == 0.0) {
        *root = lo;
        return EQ_OK;
    }
    if (fhi == 0.0) {
        *root = hi;
        return EQ_OK;
    }
    if (!isfinite(flo) || !isfinite(fhi) || !(flo * fhi < 0.0))
        return EQ_NOROOT;
    /* GSL's default error handler aborts; these solvers report instead. */
    gsl_error_handler_t *old = gsl_set_error_handler_off();
    gsl_function F = {f, data};
    gsl_root_fsolver *sv = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
    int rc = EQ_NOROOT;
    if (!sv)
        goto out;
    if (gsl_root_fsolver_set(sv, &F, lo, hi) != GSL_SUCCESS)
        goto out;
    for (int it = 0; it < 200; it++) {
        if (gsl_root_fsolver_iterate(sv) != GSL_SUCCESS)
            break;
        double a = gsl_root_fsolver_x_lower(sv), b = gsl_root_fsolver_x_upper(sv);
        if (gsl_root_test_interval(a, b, xtol, 1e-14) == GSL_SUCCESS) {
            *root = gsl_root_fsolver_root(sv);
            rc = EQ_OK;
            break;
        }
    }
out:
    gsl_root_fsolver_free(sv);
    gsl_set_error_handler(old);
    return rc;
}

typedef struct muscle_eq {
    const prm_values *p;
    double a, ltm;
} muscle_eq;

static double muscle_force(const prm_values *p, double a, double lm)
{
    return a * p->Fmax * crv_fl(p, lm) + crv_fpe(p, lm);
}

static double muscle_residual(double lm, void *data)
{
    const muscle_eq *e = data;
    return lm + crv_lt(e->p, muscle_force(e->p, e->a, lm)) - e->ltm;
}

int eq_muscle(const prm_values *p, double a, double ltm, double *lm, double *ft)
{
    /* At the lower end Fl = 0 and the muscle is slack, so the tendon is too
     * and the residual is lm + lts - ltm < 0; at the upper end the tendon is
     * slack and the residual is lt(F) - lts >= 0. */
    muscle_eq e = {p, a, ltm};
    double lo = p->lopt * (1.0 - p->w), hi = ltm - p->lts;
    if (!(hi > lo))
        return EQ_NOROOT;
    int rc = eq_brent(muscle_residual, &e, lo, hi, 1e-15, lm);
    if (rc == EQ_OK)
        *ft = muscle_force(p, a, *lm);
    return rc;
}

int eq_torque(const prm_values *p, double theta, double a1, double a2, double *torque)
{
    double lm1, lm2, ft1, ft2;
    if (eq_muscle(p, a1, p->ltmp - theta / p->G, &lm1, &ft1) ||
        eq_muscle(p, a2, p->ltmp + theta / p->G, &lm2, &ft2))
        return EQ_NOROOT;
    *torque = ft1 - ft2 - p->Kg * theta;
    return EQ_OK;
}

typedef struct torque_eq {
    const prm_values *p;
    double theta, a1, a2;
    int failed;
} torque_eq;

static double torque_of_theta(double theta, void *data)
{
    torque_eq *e = data;
    double t;
    if (eq_torque(e->p, theta, e->a1, e->a2, &t)) {
        e->failed = 1;
        return NAN;
    }
    return t;
}

int eq_rest(const prm_values *p, double a1, double a2, double *theta)
{
    torque_eq e = {p, 0, a1, a2, 0};
    if (a1 == a2) { /* symmetric: at rest in primary position */
        *theta = 0.0;
        return EQ_OK;
    }
    int rc = eq_brent(torque_of_theta, &e, -50.0, 50.0, 1e-13, theta);
    return e.failed ? EQ_NOROOT : rc;
}

static double torque_of_d(double d, void *data)
{
    torque_eq *e = data;
    double t, a0 = e->p->a0;
    if (eq_torque(e->p, e->theta, a0 + d, fmax(a0 - d, 0.0), &t)) {
        e->failed = 1;
        return NAN;
    }
    return t;
}

int eq_step_levels(const prm_values *p, double theta, double *step_ag, double *step_ant)
{
    torque_eq e = {p, theta, 0, 0, 0};
    double d;
    int rc = eq_brent(torque_of_d, &e, 0.0, 1.0 - p->a0, 1e-15, &d);
    if (rc || e.failed)
        return EQ_NOROOT;
    *step_ag = p->a0 + d;
    *step_ant = fmax(p->a0 - d, 0.0);
    return EQ_OK;
}

int eq_hold_levels(const prm_values *p, double theta, double *ag, double *ant)
{
    if (theta >= 0.0)
        return eq_step_levels(p, theta, ag, ant);
    return eq_step_levels(p, -theta, ant, ag);
}

int eq_state_at(const prm_values *p, double theta, double a1, double a2, eq_state *s)
{
    s->theta = theta;
    s->a[0] = a1;
    s->a[1] = a2;
    if (eq_muscle(p, a1, p->ltmp - theta / p->G, &s->lm[0], &s->ft[0]) ||
        eq_muscle(p, a2, p->ltmp + theta / p->G, &s->lm[1], &s->ft[1]))
        return EQ_NOROOT;
    return EQ_OK;
}

typedef struct other_eq {
    const prm_values *p;
    double theta, a;
    int which, failed;
} other_eq;

static double torque_of_other(double x, void *data)
{
    other_eq *e = data;
    double t;
    int bad = e->which == 0 ? eq_torque(e->p, e->theta, e->a, x, &t)
                            : eq_torque(e->p, e->theta, x, e->a, &t);
    if (bad) {
        e->failed = 1;
        return NAN;
    }
    return t;
}

int eq_step_other(const prm_values *p, double theta, int which, double a, double *other)
{
    other_eq e = {p, theta, a, which, 0};
    int rc = eq_brent(torque_of_other, &e, 0.0, 1.0, 1e-15, other);
    return rc || e.failed ? EQ_NOROOT : EQ_OK;
}
