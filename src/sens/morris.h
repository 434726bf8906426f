/* morris.h - Morris elementary effects: the trajectory design (Morris 1991,
 * with the optional trajectory selection of Campolongo et al. 2007) and
 * mu, mu* and sigma per parameter, mu* with a bootstrap interval.
 *
 * ---- the design ----------------------------------------------------------------
 * A p-level grid of the unit cube, levels 0, 1/(p-1), .., 1 (p even), and
 * the step delta = p / (2 (p - 1)), which is p/2 grid levels.  A trajectory
 * is D + 1 rows: a random base point x* with every coordinate on one of the
 * levels 0 .. (p/2 - 1)/(p-1) (so x* + delta is on the grid), a random
 * orientation per coordinate (up: x*_j to x*_j + delta, down: x*_j + delta
 * to x*_j) and a random order in which the coordinates move; row 0 has each
 * coordinate at its start, row s + 1 is row s with the s-th coordinate of
 * the order moved.  (This is Campolongo's B* = (J x* + delta/2 ((2B - J) D*
 * + J)) P*, written out.)  Rows are trajectory-major: trajectory t occupies
 * rows t (D+1) .. t (D+1) + D, as SALib's morris.sample.
 *
 * Random numbers: the stream SENS_STREAM_MORRIS of cfg.seed (sens.h), per
 * trajectory in this order: D base levels (gsl_rng_uniform_int(p/2), j =
 * 0..D-1), D orientations (uniform_int(2): 1 up), then the order by
 * Fisher-Yates from the identity (for i = D-1 .. 1: swap i with
 * uniform_int(i + 1)).  Same seed, same rows, on every platform.
 *
 * Selection (pool > r): `pool` trajectories are drawn as above and r of
 * them kept that spread out the most by Campolongo's measure: the distance
 * of two trajectories is d(m, l) = sum over their row pairs of the
 * Euclidean distance of the unit points, and a set's spread is
 * sqrt(sum over its pairs of d^2).  Choosing the best of C(pool, r) sets is
 * out of reach for useful sizes (C(100, 10) ~ 1.7e13), so the choice is
 * greedy: start from the farthest pair, then add, one at a time, the
 * trajectory with the largest sum of d^2 to those already kept (ties: the
 * lowest pool index).  The kept ones stay in pool order.  Greedy does not
 * promise the optimum (tests/unit_sens.c compares it with brute force on a
 * small pool); its cost is pool^2 / 2 * (D+1)^2 * D operations (pool 200,
 * D 20: 1.8e8, about 0.2 s), against SALib's brute force or its "local"
 * search (Ruano et al. 2012).  Spreading out favours trajectories near
 * the faces of the cube, so a selected design ranks parameters but its mu*
 * is not an unbiased estimate of the grid expectation (G function, a = 0:
 * 2.97 selected from 4r against 2.57 exact; unselected 2.54).
 *
 * ---- the analysis ----------------------------------------------------------------
 * Step s of trajectory t moves parameter j by delta; its elementary effect
 * is EE = (y(upper point) - y(lower point)) / delta, in output units per
 * unit coordinate (a fraction of the range, of its logarithm for a log
 * scale), as SALib's.  Over the n kept trajectories:
 *     mu_j = mean EE,  mu*_j = mean |EE|,  sigma_j = sd of EE (divisor n-1).
 * A parameter that never changes the output has EE = +0.0 exactly, so
 * mu = mu* = sigma = 0 (and its interval [0, 0]).
 * The mu* interval: the bootstrap of sens.h over trajectories (stream
 * SENS_STREAM_BOOT of opts.seed, n draws per resample). */
#ifndef SENS_MORRIS_H
#define SENS_MORRIS_H

#include <stddef.h>

#include "sens/sens.h"

#define SENS_MORRIS_MAX_D 1000
#define SENS_MORRIS_MAX_TRAJ 1000000L

typedef struct sens_morris_cfg {
    size_t r;          /* trajectories kept, >= 2 */
    unsigned levels;   /* p: even, >= 2 (4 is the usual choice) */
    size_t pool;       /* 0: the r trajectories as drawn; > r: draw pool, keep r (above) */
    unsigned long seed;
} sens_morris_cfg;

typedef struct sens_morris_design {
    size_t D, r, pool;
    unsigned levels;
    double delta;      /* p / (2 (p - 1)) */
    size_t nrows;      /* r (D + 1) */
    double *unit;      /* nrows x D, row-major, on the grid */
    double *x;         /* nrows x D, scaled to the parameter ranges */
    size_t *moved;     /* r x D: moved[t * D + s], the parameter step s moves
                          (from row t(D+1) + s to the next) */
    unsigned char *up; /* r x D: 1 when that step increases it */
    size_t *picked;    /* r: the pool index of each kept trajectory (0..r-1 without a pool) */
    double spread;     /* Campolongo's spread of the kept set (above) */
} sens_morris_design;

/* The job count r (D + 1), with the checks of the constructor that need
 * no ranges: SENS_EDIM (D outside 1..SENS_MORRIS_MAX_D), SENS_ETRAJ (r < 2
 * or > SENS_MORRIS_MAX_TRAJ), SENS_ELEVELS, SENS_EPOOL (pool neither 0 nor
 * in r+1..SENS_MORRIS_MAX_TRAJ). */
int sens_morris_rows(size_t D, const sens_morris_cfg *cfg, size_t *nrows);

/* Make the design for the D ranges p[0..D-1].  On success *out is the
 * caller's (sens_morris_design_free).  Errors: those of sens_morris_rows,
 * sens_param_check's for the first bad range (*bad_param its index, when
 * bad_param is not NULL), SENS_ENOMEM; *out is NULL then. */
int sens_morris_design_new(const sens_param *p, size_t D, const sens_morris_cfg *cfg,
                           sens_morris_design **out, size_t *bad_param);
void sens_morris_design_free(sens_morris_design *d); /* NULL ok */

/* Campolongo's spread of r trajectories of D + 1 rows each, stored as in
 * sens_morris_design.unit.  Returns NAN when out of memory. */
double sens_morris_spread(const double *unit, size_t D, size_t r);

typedef struct sens_morris_result {
    size_t D;
    size_t n_traj, n_failed, n_used; /* trajectories: all, with a non-finite output, kept */
    double *mu, *mu_star, *mu_star_lo, *mu_star_hi, *sigma; /* D each */
} sens_morris_result;

/* A result for D parameters; NULL when out of memory or D out of range.
 * Free with sens_morris_result_free (NULL ok). */
sens_morris_result *sens_morris_result_new(size_t D);
void sens_morris_result_free(sens_morris_result *r);

/* Analyse one output: y[0 .. nrows - 1], the value at each design row.
 * Fills res, SENS_OK.  Errors: SENS_EARG (NULL, res of another D),
 * SENS_ECONF, SENS_EFAILED (a trajectory with a non-finite output and
 * drop_failed 0: res->n_failed counts them, the indices are NaN),
 * SENS_ETOOFEW (fewer than 2 trajectories left), SENS_ENOMEM. */
int sens_morris_analyze(const sens_morris_design *d, const double *y, const sens_opts *opts,
                        sens_morris_result *res);

#endif
