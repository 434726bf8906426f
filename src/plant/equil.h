/* equil.h - static equilibrium and step levels (spec section 7).
 *
 * At rest every velocity is zero and Fv = 1, so for each muscle
 *   Ft = a Fmax Fl(lm) + Fpe(lm)   and   lm + lt(Ft) = ltm(theta),
 * with ltm1 = ltmp - theta/G, ltm2 = ltmp + theta/G, and for the globe
 *   Kg theta = Ft1 - Ft2.
 * All solves are bracketed root finds (GSL's Brent) to 1e-14 relative.
 * Return codes: 0 ok, > 0 no solution in the admissible range. */
#ifndef EQ_EQUIL_H
#define EQ_EQUIL_H

#include "plant/params.h"

enum { EQ_OK = 0, EQ_NOROOT = 1 };

/* Brent's method on [lo, hi] to within xtol (absolute) or 1e-14 relative;
 * EQ_NOROOT when f(lo) and f(hi) have the same sign or f is not finite. */
int eq_brent(double (*f)(double x, void *data), void *data, double lo, double hi, double xtol,
             double *root);

/* One muscle at rest with activation a on a path of length ltm: lm, Ft. */
int eq_muscle(const prm_values *p, double a, double ltm, double *lm, double *ft);

/* Net torque Ft1 - Ft2 - Kg theta at rest at theta with activations a1, a2. */
int eq_torque(const prm_values *p, double theta, double a1, double a2, double *torque);

/* Resting position of the globe with activations a1, a2. */
int eq_rest(const prm_values *p, double a1, double a2, double *theta);

/* Step levels by reciprocal innervation: step_ag = a0 + d,
 * step_ant = max(a0 - d, 0), d >= 0 solved so that the rest position is
 * theta (deg, >= 0). */
int eq_step_levels(const prm_values *p, double theta, double *step_ag, double *step_ant);

/* Reciprocal-innervation levels that hold theta of either sign: for
 * theta >= 0 those of eq_step_levels(); for theta < 0 its mirror image (the
 * plant is symmetric: the same levels, agonist and antagonist swapped). */
int eq_hold_levels(const prm_values *p, double theta, double *ag, double *ant);

/* A resting state of the plant: globe position (deg), and per muscle
 * (0 agonist, 1 antagonist) muscle length (cm), tendon force (gt) and
 * activation. */
typedef struct eq_state {
    double theta;
    double lm[2], ft[2], a[2];
} eq_state;

/* The muscles at rest at theta with activations a1, a2 (each by
 * eq_muscle() on its path ltmp -+ theta/G).  Whether the torque balances
 * is the caller's choice of levels (eq_hold_levels() for one that does). */
int eq_state_at(const prm_values *p, double theta, double a1, double a2, eq_state *s);

/* With one step level given (which = 0: agonist level a known, solve the
 * antagonist's; which = 1: the other way), the other level in [0, 1] that
 * holds theta. */
int eq_step_other(const prm_values *p, double theta, int which, double a, double *other);

#endif
