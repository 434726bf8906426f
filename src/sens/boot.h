/* boot.h - the pieces of the bootstrap that the Sobol and Morris analyses
 * share: the seeded stream and the percentile interval (the method is
 * stated in sens.h).  Internal to src/sens; callers use sobol.h/morris.h. */
#ifndef SENS_BOOT_H
#define SENS_BOOT_H

#include <stddef.h>

#include <gsl/gsl_rng.h>

/* A new MT19937 seeded with sens_stream_seed(seed, purpose); NULL when out
 * of memory.  The caller frees it with gsl_rng_free(). */
gsl_rng *sens_rng_new(unsigned long seed, int purpose);

/* The p-quantile (0 <= p <= 1) of sorted x[0..n-1], n >= 1, by linear
 * interpolation between order statistics: h = (n - 1) p, x[floor h] +
 * (h - floor h) (x[floor h + 1] - x[floor h]).  Equal neighbours give their
 * value exactly (so replicates that are all 0 give 0). */
double sens_quantile_sorted(const double *x, size_t n, double p);

/* The percentile interval of the n replicates rep (sorted in place, NaN
 * sorts last and is counted out) at confidence conf: *lo, *hi.  No finite
 * replicate gives NaN for both. */
void sens_interval(double *rep, size_t n, double conf, double *lo, double *hi);

/* Draw n indices uniformly from 0..m-1 into idx (m >= 1), in order. */
void sens_draw_indices(gsl_rng *r, size_t *idx, size_t n, size_t m);

/* The groups (base rows, trajectories) of width values each, among the
 * ngroups of y, whose values are all finite: their numbers into keep
 * (ngroups entries), ascending; returns how many. */
size_t sens_finite_groups(const double *y, size_t ngroups, size_t width, size_t *keep);

/* One resample: n rows of the n x T matrix terms drawn with replacement
 * (sens_draw_indices into draw, n entries) and summed into sum (T). */
void sens_resample_sums(gsl_rng *r, const double *terms, size_t n, size_t T, size_t *draw,
                        double *sum);

#endif
