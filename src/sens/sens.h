/* sens.h - global sensitivity analysis: what the Sobol (sobol.h) and Morris
 * (morris.h) designs share: the return codes, a parameter's range and its
 * scale, the analysis options, and the seeded random streams.
 *
 * The module is self-contained: it includes nothing of src/ but this folder
 * (GSL for the Sobol sequence and the random numbers).  Prefix sens_.  It
 * knows parameters by their index 0..D-1 only; names are the caller's
 * (csv.h takes them for the output table).
 *
 * Return codes: 0 ok, < 0 an error (SENS_E*), sens_strerror() gives a
 * one-line message without a key or position, meant to follow the study
 * parser's "file:line:column: key: ".  No function here prints.
 *
 * Memory: every allocation is checked; a failure returns SENS_ENOMEM with
 * nothing allocated left behind (the caller decides whether that aborts). */
#ifndef SENS_SENS_H
#define SENS_SENS_H

#include <stddef.h>

enum {
    SENS_OK = 0,
    SENS_EARG = -1,      /* NULL pointer or a result made for another shape */
    SENS_ENOMEM = -2,    /* out of memory */
    SENS_EDIM = -3,      /* number of parameters outside the design's range */
    SENS_EN = -4,        /* Sobol N not in 1..SENS_SOBOL_MAX_N */
    SENS_ENONFINITE = -5, /* from or to is not a finite number */
    SENS_ERANGE = -6,    /* from >= to */
    SENS_ELOG = -7,      /* scale log with from <= 0 or to <= 0 */
    SENS_ESCALE = -8,    /* scale neither linear nor log */
    SENS_ELEVELS = -9,   /* Morris levels not even or < 2 */
    SENS_ETRAJ = -10,    /* Morris trajectories < 2 (sigma needs two) */
    SENS_EPOOL = -11,    /* Morris pool neither 0 nor > trajectories */
    SENS_ECONF = -12,    /* confidence not in (0, 1) */
    SENS_EFAILED = -13,  /* non-finite outputs and drop_failed not set */
    SENS_ETOOFEW = -14,  /* fewer than 2 usable base rows (trajectories) */
    SENS_ETOOBIG = -15   /* the design or the bootstrap would not fit in size_t */
};

const char *sens_strerror(int code);

/* ---- a parameter's range ---------------------------------------------------
 * A unit coordinate u in [0, 1] (a Sobol point, a Morris grid level) maps to
 *   linear: from + u (to - from)
 *   log:    from (to / from)^u       (log-uniform; from > 0 and to > 0)
 * with u = 0 giving from and u = 1 giving to exactly. */
enum { SENS_LINEAR = 0, SENS_LOG = 1 };

typedef struct sens_param {
    double from, to;
    int scale; /* SENS_LINEAR or SENS_LOG */
} sens_param;

/* Check one range: SENS_ENONFINITE, SENS_ESCALE, SENS_ERANGE (from >= to),
 * SENS_ELOG (log and from <= 0 or to <= 0; checked before from >= to is
 * reported for a log range, since "through zero" is the message a user
 * needs there), else SENS_OK.  The parser calls it per parameter to point
 * at the offending key; the design constructors call it again. */
int sens_param_check(const sens_param *p);

/* sens_param_check over p[0..D-1]: the first error, with *bad (when not
 * NULL) the index of the range that failed. */
int sens_params_check(const sens_param *p, size_t D, size_t *bad);

/* The value of unit coordinate u (see above).  p must have passed
 * sens_param_check(). */
double sens_param_value(const sens_param *p, double u);

/* ---- the analysis options ---------------------------------------------------
 * Confidence intervals are bootstrap percentile intervals: `bootstrap`
 * resamples with replacement of the base rows (Sobol) or trajectories
 * (Morris), the index recomputed on each, and the interval the
 * (1 - confidence)/2 and (1 + confidence)/2 quantiles of those replicates
 * (linear interpolation between order statistics, numpy's default "type
 * 7").  bootstrap = 0 computes no interval (lo = hi = NaN).
 *
 * Failed jobs: a base row (trajectory) with any non-finite output is
 * counted; when there are any and drop_failed is 0 the analysis refuses
 * (SENS_EFAILED, the count in the result), with drop_failed they are left
 * out and counted. */
typedef struct sens_opts {
    size_t bootstrap;    /* resamples, e.g. 1000; 0 for none */
    double confidence;   /* in (0, 1), e.g. 0.95 */
    unsigned long seed;  /* of the bootstrap's random stream */
    int drop_failed;
} sens_opts;

/* SENS_ECONF unless 0 < confidence < 1 (NaN refused), SENS_EARG for NULL. */
int sens_opts_check(const sens_opts *o);

/* ---- random streams ----------------------------------------------------------
 * Every random number here comes from GSL's MT19937 (gsl_rng_mt19937), which
 * gives the same sequence on every platform for the same seed.  One user
 * seed feeds several independent streams (the Morris design, the bootstrap,
 * the Sobol digital shift): stream `purpose` is seeded with
 *     splitmix64(seed + 0x9e3779b97f4a7c15 * (purpose + 1)) >> 32
 * (0 replaced by 1: GSL's MT19937 takes 32 bits and maps 0 to its default
 * seed 4357), so two purposes never share a sequence and seeds that differ
 * give different streams except with probability 2^-32. */
enum { SENS_STREAM_BOOT = 1, SENS_STREAM_MORRIS = 2, SENS_STREAM_SHIFT = 3 };

/* The 32-bit MT19937 seed of stream purpose for seed (as described). */
unsigned long sens_stream_seed(unsigned long seed, int purpose);

#endif
