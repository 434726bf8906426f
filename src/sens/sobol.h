/* sobol.h - Sobol' indices by Saltelli's design: the sample, and the first,
 * total and second order indices with bootstrap intervals.
 *
 * ---- the design ---------------------------------------------------------------
 * D parameters (1..SENS_SOBOL_MAX_D), N base rows.  Base row i is point
 * number i of GSL's Sobol sequence (gsl_qrng_sobol) of dimension 2D after
 * the skip below; its first D coordinates are row i of matrix A, its last D
 * row i of matrix B.  For each base row the design has, in this order,
 *
 *     A                     A's row
 *     AB_1 .. AB_D          A's row with coordinate j taken from B
 *     BA_1 .. BA_D          B's row with coordinate j taken from A
 *                           (only with second_order)
 *     B                     B's row
 *
 * so block = D + 2 rows per base row (2D + 2 with second order), N block
 * rows in all, base row i occupying rows i*block .. i*block + block - 1.
 * This is the order of SALib's saltelli.sample / sobol.sample, so a design
 * row and a SALib row of the same number play the same part; and the first
 * n base rows of a design are a complete design of size n (the prefix the
 * convergence figure analyses).
 *
 * The skip.  GSL's sequence starts at (1/2, ..., 1/2): it leaves out the
 * origin, which SALib's (and scipy's) unscrambled sequence has as point 0.
 * SALib's saltelli.sample skips M = max(16, the power of two >= N) points of
 * its sequence (Campolongo et al. 2011: the first points repeat; Owen 2020:
 * skip a power of two, at least N, or the balance of the first 2^m points
 * is lost).  The design skips the same points: it discards the first M - 1
 * of GSL's, so base row i is point M + i in the origin-first numbering,
 * as in SALib.  A block of 2^m points starting at a multiple of 2^m is a
 * (t, m, 2D)-net, so for N a power of two both the whole design and every
 * power-of-two prefix are balanced.
 *
 * The numbers are not SALib's: GSL's direction numbers (Bratley and Fox
 * 1988) equal SALib's (Joe and Kuo 2008) in the first two of the 2D
 * coordinates only.  Compare row roles with SALib, not values.
 *
 * The seed.  With scramble = 0 (the default, SALib's unscrambled design)
 * the design does not depend on the seed at all: the seed drives the
 * bootstrap only (sens_opts.seed), and "same seed, same jobs" holds for
 * any seed.  With scramble = 1 every point gets a random digital shift
 * (each coordinate's 30 bits XORed with a 30-bit number from the stream
 * SENS_STREAM_SHIFT of the seed, one number per coordinate for the whole
 * design), which keeps the net structure and makes the design a randomised
 * QMC sample: same seed, same rows; another seed, other rows.
 *
 * Scaling: x = sens_param_value(&p[j], u) per coordinate (linear or
 * log-uniform; sens.h).
 *
 * ---- the estimators --------------------------------------------------------------
 * From y, the output of the n kept base rows in design order: the outputs
 * are centred by the mean c of all of them (SALib centres and scales by the
 * standard deviation first; the scale cancels in every ratio below), with
 * fA, fB, fAB_j, fBA_j the centred values of a base row and V the variance
 * of the 2n values [fA, fB] (divisor 2n, as numpy's var):
 *
 *     S1_j  = mean(fB (fAB_j - fA)) / V                    Saltelli 2010
 *     ST_j  = mean((fA - fAB_j)^2) / (2 V)                 Jansen 1999
 *     S2_jk = mean(fBA_j fAB_k - fA fB) / V - S1_j - S1_k  Saltelli 2002
 *             (j < k), as SALib computes them.
 *
 * Exact zeros.  A parameter whose rows never change the output (fAB_j ==
 * fA in every kept base row, the same double, and fBA_j == fB with second
 * order) is "inert": S1_j and ST_j are then exactly 0.0 by the arithmetic
 * above (each term is b * (+0) or (+0)^2), and so is every bootstrap
 * replicate; S2_jk would not be (two estimates of S1_k that differ in
 * rounding), so S2 of a pair with an inert parameter is set to exactly 0.
 * An output that is the same double in every kept row (V = 0) gives every
 * index 0 and constant = 1.
 *
 * Bootstrap (method in sens.h): resample b draws n base rows with
 * replacement (the stream SENS_STREAM_BOOT of opts.seed, n draws per
 * resample, resample after resample); the centring c stays that of the
 * whole sample, V is recomputed on each resample (as SALib does).  The
 * per-row products above are computed once and summed per resample. */
#ifndef SENS_SOBOL_H
#define SENS_SOBOL_H

#include <stddef.h>

#include "sens/sens.h"

#define SENS_SOBOL_MAX_D 20          /* 2D <= 40, GSL's Sobol dimensions */
#define SENS_SOBOL_MAX_N (1L << 24)  /* with the skip, far inside GSL's 2^30 points */

typedef struct sens_sobol_cfg {
    size_t N;          /* base rows, 1..SENS_SOBOL_MAX_N; a power of two recommended */
    int second_order;  /* 1: BA_j rows and S2 */
    int scramble;      /* 1: random digital shift from seed (above); 0: none */
    unsigned long seed;
} sens_sobol_cfg;

typedef struct sens_sobol_design {
    size_t D, N;
    int second_order, scramble;
    size_t block;      /* rows per base row: D + 2, or 2D + 2 with second order */
    size_t nrows;      /* N * block */
    size_t skip;       /* GSL points discarded before base row 0 (M - 1) */
    double *unit;      /* nrows x D, row-major: unit[row * D + j] in [0, 1) */
    double *x;         /* nrows x D, the same scaled to the parameter ranges */
} sens_sobol_design;

/* 1 when N is not a power of two (the caller should warn: the design's
 * balance and the skip rule assume one), else 0. */
int sens_sobol_warn_n(size_t N);

/* The job count of a design: *nrows = N * block.  SENS_EDIM (D outside
 * 1..20), SENS_EN (N outside 1..SENS_SOBOL_MAX_N), else SENS_OK.  No
 * allocation: the parser can check a study's size before making it. */
int sens_sobol_rows(size_t D, size_t N, int second_order, size_t *nrows);

/* Make the design for the D ranges p[0..D-1].  On success *out is the
 * caller's (sens_sobol_design_free).  Errors: those of sens_sobol_rows,
 * sens_param_check's for the first bad range (*bad_param its index when
 * bad_param is not NULL, else untouched), SENS_ENOMEM; *out is NULL then. */
int sens_sobol_design_new(const sens_param *p, size_t D, const sens_sobol_cfg *cfg,
                          sens_sobol_design **out, size_t *bad_param);
void sens_sobol_design_free(sens_sobol_design *d); /* NULL ok */

/* What design row `row` is: its base row, its kind, and for AB/BA the
 * parameter j whose coordinate was swapped (0 for A and B).  row < nrows. */
enum { SENS_ROW_A, SENS_ROW_AB, SENS_ROW_BA, SENS_ROW_B };
void sens_sobol_row_role(size_t D, int second_order, size_t row, size_t *base, int *kind,
                         size_t *param);

/* ---- the analysis ---------------------------------------------------------------- */
typedef struct sens_sobol_result {
    size_t D;
    int second_order;
    size_t n_base;     /* base rows analysed (the prefix asked for) */
    size_t n_failed;   /* of those, rows with a non-finite output */
    size_t n_used;     /* rows the indices are computed from */
    int constant;      /* 1: V = 0, every index 0 */
    double mean, var;  /* c and V above, of the raw outputs */
    /* D each, by parameter */
    double *S1, *S1_lo, *S1_hi, *ST, *ST_lo, *ST_hi;
    unsigned char *inert; /* 1: the parameter never changed the output */
    /* second order only (else NULL): D x D, S2[j * D + k] for j < k, NaN
     * elsewhere */
    double *S2, *S2_lo, *S2_hi;
} sens_sobol_result;

/* A result for D parameters (1..SENS_SOBOL_MAX_D), reusable across outputs;
 * NULL when out of memory or D is out of range.  Free with
 * sens_sobol_result_free (NULL ok). */
sens_sobol_result *sens_sobol_result_new(size_t D, int second_order);
void sens_sobol_result_free(sens_sobol_result *r);

/* Analyse one output: y[0 .. n_base * block - 1] the values of the first
 * n_base base rows in design order (a job's output at its row), for a
 * design of D parameters and second_order (the estimators need no more of
 * the design; S2 is computed when r was made with second order, which
 * requires second_order).  n_base may be any 1..N: the first n_base base
 * rows (the convergence prefix).
 *
 * Fills r and returns SENS_OK.  Errors: SENS_EARG (NULL, r of another D,
 * r with second order for a design without, n_base 0), SENS_ECONF,
 * SENS_EFAILED (non-finite outputs, drop_failed 0: r->n_failed says how
 * many base rows, the indices are NaN), SENS_ETOOFEW (fewer than 2 rows
 * left), SENS_ENOMEM.  Cost: one pass over y, then per resample n_used *
 * (2D + 4 [+ D(D-1)/2]) additions. */
int sens_sobol_analyze(size_t D, int second_order, const double *y, size_t n_base,
                       const sens_opts *opts, sens_sobol_result *r);

/* The base-row counts of the convergence figure: 64, 128, .. (powers of
 * two below N), then N itself; just N when N <= 64.  Writes up to max into
 * out and returns how many there are (at most 25 for N <= 2^24). */
size_t sens_sobol_prefixes(size_t N, size_t *out, size_t max);

#endif
