/* sobol.c - see sobol.h. */
#include "sens/sobol.h"
#include "sens/boot.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_qrng.h>

/* GSL's Sobol generator keeps 30-bit numerators: every coordinate is
 * k / 2^30 with an integer k, which the digital shift works on. */
#define SOBOL_BITS 30

int sens_sobol_warn_n(size_t N)
{
    return N == 0 || (N & (N - 1)) != 0;
}

int sens_sobol_rows(size_t D, size_t N, int second_order, size_t *nrows)
{
    if (D < 1 || D > SENS_SOBOL_MAX_D)
        return SENS_EDIM;
    if (N < 1 || N > (size_t)SENS_SOBOL_MAX_N)
        return SENS_EN;
    if (nrows)
        *nrows = N * (second_order ? 2 * D + 2 : D + 2); /* <= 2^24 * 42: no overflow */
    return SENS_OK;
}

void sens_sobol_design_free(sens_sobol_design *d)
{
    if (!d)
        return;
    free(d->unit);
    free(d->x);
    free(d);
}

/* The points SALib skips, less the origin GSL never emits (sobol.h). */
static size_t skip_of(size_t N)
{
    size_t M = 16;
    while (M < N)
        M <<= 1;
    return M - 1;
}

int sens_sobol_design_new(const sens_param *p, size_t D, const sens_sobol_cfg *cfg,
                          sens_sobol_design **out, size_t *bad_param)
{
    sens_sobol_design *d = NULL;
    gsl_qrng *q = NULL;
    gsl_rng *rng = NULL;
    double pt[2 * SENS_SOBOL_MAX_D];
    uint32_t shift[2 * SENS_SOBOL_MAX_D] = {0};
    size_t nrows;
    int rc;

    if (!out)
        return SENS_EARG;
    *out = NULL;
    if (!p || !cfg)
        return SENS_EARG;
    if ((rc = sens_sobol_rows(D, cfg->N, cfg->second_order, &nrows)) != SENS_OK)
        return rc;
    if ((rc = sens_params_check(p, D, bad_param)) != SENS_OK)
        return rc;

    rc = SENS_ENOMEM;
    if (!(d = calloc(1, sizeof *d)))
        goto fail;
    d->D = D;
    d->N = cfg->N;
    d->second_order = cfg->second_order ? 1 : 0;
    d->scramble = cfg->scramble ? 1 : 0;
    d->block = d->second_order ? 2 * D + 2 : D + 2;
    d->nrows = nrows;
    d->skip = skip_of(cfg->N);
    if (!(d->unit = malloc(nrows * D * sizeof *d->unit)) ||
        !(d->x = malloc(nrows * D * sizeof *d->x)))
        goto fail;
    /* 2D <= 40 is inside GSL's table (checked above): past it GSL's
     * generator is no generator at all */
    if (!(q = gsl_qrng_alloc(gsl_qrng_sobol, (unsigned)(2 * D))))
        goto fail;
    if (d->scramble) {
        if (!(rng = sens_rng_new(cfg->seed, SENS_STREAM_SHIFT)))
            goto fail;
        for (size_t c = 0; c < 2 * D; c++)
            shift[c] = (uint32_t)(gsl_rng_get(rng) >> (32 - SOBOL_BITS));
    }
    for (size_t k = 0; k < d->skip; k++)
        gsl_qrng_get(q, pt);

    for (size_t i = 0; i < d->N; i++) {
        gsl_qrng_get(q, pt);
        if (d->scramble)
            for (size_t c = 0; c < 2 * D; c++) {
                uint32_t k = (uint32_t)ldexp(pt[c], SOBOL_BITS) ^ shift[c];
                pt[c] = ldexp((double)k, -SOBOL_BITS);
            }
        const double *a = pt, *b = pt + D;
        double *row = d->unit + i * d->block * D;
        /* A */
        memcpy(row, a, D * sizeof *row);
        row += D;
        /* AB_j: A with coordinate j from B */
        for (size_t j = 0; j < D; j++, row += D) {
            memcpy(row, a, D * sizeof *row);
            row[j] = b[j];
        }
        /* BA_j: B with coordinate j from A */
        if (d->second_order)
            for (size_t j = 0; j < D; j++, row += D) {
                memcpy(row, b, D * sizeof *row);
                row[j] = a[j];
            }
        /* B */
        memcpy(row, b, D * sizeof *row);
    }
    for (size_t r = 0; r < nrows; r++)
        for (size_t j = 0; j < D; j++)
            d->x[r * D + j] = sens_param_value(&p[j], d->unit[r * D + j]);

    gsl_qrng_free(q);
    gsl_rng_free(rng);
    *out = d;
    return SENS_OK;
fail:
    gsl_qrng_free(q);
    gsl_rng_free(rng);
    sens_sobol_design_free(d);
    return rc;
}

void sens_sobol_row_role(size_t D, int second_order, size_t row, size_t *base, int *kind,
                         size_t *param)
{
    size_t block = second_order ? 2 * D + 2 : D + 2, t = row % block;
    *base = row / block;
    *param = 0;
    if (t == 0) {
        *kind = SENS_ROW_A;
    } else if (t == block - 1) {
        *kind = SENS_ROW_B;
    } else if (t <= D) {
        *kind = SENS_ROW_AB;
        *param = t - 1;
    } else {
        *kind = SENS_ROW_BA;
        *param = t - 1 - D;
    }
}

/* ---- the analysis ------------------------------------------------------------- */

sens_sobol_result *sens_sobol_result_new(size_t D, int second_order)
{
    if (D < 1 || D > SENS_SOBOL_MAX_D)
        return NULL;
    sens_sobol_result *r = calloc(1, sizeof *r);
    if (!r)
        return NULL;
    r->D = D;
    r->second_order = second_order ? 1 : 0;
    /* one block: six D-vectors, then three D x D matrices */
    size_t n = 6 * D + (r->second_order ? 3 * D * D : 0);
    double *m = malloc(n * sizeof *m);
    r->inert = calloc(D, 1);
    if (!m || !r->inert) {
        free(m);
        free(r->inert);
        free(r);
        return NULL;
    }
    for (size_t i = 0; i < n; i++)
        m[i] = NAN;
    r->S1 = m;
    r->S1_lo = m + D;
    r->S1_hi = m + 2 * D;
    r->ST = m + 3 * D;
    r->ST_lo = m + 4 * D;
    r->ST_hi = m + 5 * D;
    if (r->second_order) {
        r->S2 = m + 6 * D;
        r->S2_lo = r->S2 + D * D;
        r->S2_hi = r->S2_lo + D * D;
    }
    return r;
}

void sens_sobol_result_free(sens_sobol_result *r)
{
    if (!r)
        return;
    free(r->S1); /* the block */
    free(r->inert);
    free(r);
}

static void result_reset(sens_sobol_result *r)
{
    size_t n = 6 * r->D + (r->second_order ? 3 * r->D * r->D : 0);
    for (size_t i = 0; i < n; i++)
        r->S1[i] = NAN;
    memset(r->inert, 0, r->D);
    r->n_base = r->n_failed = r->n_used = 0;
    r->constant = 0;
    r->mean = r->var = NAN;
}

/* The terms of one base row, summed over rows (with repetition in a
 * resample) to give every index:
 *   [0] a  [1] b  [2] a^2  [3] b^2       (a = fA - c, b = fB - c)
 *   [4 + j]       b (ab_j - a)           S1 numerator
 *   [4 + D + j]   (a - ab_j)^2           ST numerator
 *   [4 + 2D + p]  ba_j ab_k - a b        S2 numerator, pair p = (j < k)
 * in pair order (0,1), (0,2), .., (0,D-1), (1,2), .. */
enum { T_A, T_B, T_AA, T_BB, T_FIRST };

/* Indices from the sums s of the terms over n rows: out[j] S1, out[D + j]
 * ST, out[2D + p] S2 of pair p.  V = 0 (a resample of rows that all have
 * fA = fB) gives NaN, which the interval leaves out.  An inert parameter's
 * S1 and ST numerators are sums of exact zeros, so nothing needs setting
 * here (tests/unit_sens.c checks the 0.0); its S2 does (sobol.h). */
static void indices_from_sums(const double *s, double n, size_t D, size_t npair,
                              const unsigned char *inert, double *out)
{
    double m = (s[T_A] + s[T_B]) / (2 * n);
    double V = (s[T_AA] + s[T_BB]) / (2 * n) - m * m;
    for (size_t j = 0; j < D; j++) {
        out[j] = s[T_FIRST + j] / n / V;
        out[D + j] = s[T_FIRST + D + j] / (2 * n) / V;
    }
    if (!npair)
        return;
    size_t p = 0;
    for (size_t j = 0; j < D; j++)
        for (size_t k = j + 1; k < D; k++, p++)
            out[2 * D + p] = (inert[j] || inert[k])
                                 ? 0.0
                                 : s[T_FIRST + 2 * D + p] / n / V - out[j] - out[k];
}

int sens_sobol_analyze(size_t D, int second_order, const double *y, size_t n_base,
                       const sens_opts *opts, sens_sobol_result *r)
{
    size_t *keep = NULL, *draw = NULL;
    double *terms = NULL, *rep = NULL, *acc = NULL;
    gsl_rng *rng = NULL;
    int rc;

    if (!y || !opts || !r || n_base == 0 || r->D != D || (r->second_order && !second_order))
        return SENS_EARG;
    if (D < 1 || D > SENS_SOBOL_MAX_D)
        return SENS_EDIM;
    if ((rc = sens_opts_check(opts)) != SENS_OK)
        return rc;
    result_reset(r);

    const size_t block = second_order ? 2 * D + 2 : D + 2;
    const size_t npair = r->second_order ? D * (D - 1) / 2 : 0;
    const size_t T = T_FIRST + 2 * D + npair, nidx = 2 * D + npair;
    const size_t B = opts->bootstrap;
    r->n_base = n_base;

    rc = SENS_ENOMEM;
    if (!(keep = malloc(n_base * sizeof *keep)))
        goto fail;
    const size_t n = sens_finite_groups(y, n_base, block, keep);
    r->n_failed = n_base - n;
    rc = SENS_EFAILED;
    if (r->n_failed && !opts->drop_failed)
        goto fail;
    rc = SENS_ETOOFEW;
    if (n < 2)
        goto fail;
    r->n_used = n;

    /* centring, and the exact tests on the raw doubles */
    double c = 0;
    int constant = 1;
    const double y0 = y[keep[0] * block];
    for (size_t i = 0; i < n; i++)
        for (size_t t = 0; t < block; t++) {
            double v = y[keep[i] * block + t];
            c += v;
            constant &= v == y0;
        }
    c /= (double)(n * block);
    for (size_t j = 0; j < D; j++) {
        unsigned char in = 1;
        for (size_t i = 0; i < n && in; i++) {
            const double *yi = y + keep[i] * block;
            in = yi[1 + j] == yi[0] && (!second_order || yi[1 + D + j] == yi[block - 1]);
        }
        r->inert[j] = in;
    }
    r->mean = c;
    if (constant) {
        /* nothing moves the output: every index (and interval) exactly 0 */
        r->constant = 1;
        r->var = 0;
        for (size_t j = 0; j < D; j++) {
            r->S1[j] = r->S1_lo[j] = r->S1_hi[j] = 0;
            r->ST[j] = r->ST_lo[j] = r->ST_hi[j] = 0;
            for (size_t k = j + 1; k < D && npair; k++)
                r->S2[j * D + k] = r->S2_lo[j * D + k] = r->S2_hi[j * D + k] = 0;
        }
        rc = SENS_OK;
        goto done;
    }

    rc = SENS_ENOMEM;
    if (!(terms = malloc(n * T * sizeof *terms)) || !(acc = malloc((T + nidx) * sizeof *acc)))
        goto fail;
    for (size_t i = 0; i < n; i++) {
        const double *yi = y + keep[i] * block;
        double *t = terms + i * T;
        const double a = yi[0] - c, b = yi[block - 1] - c;
        t[T_A] = a;
        t[T_B] = b;
        t[T_AA] = a * a;
        t[T_BB] = b * b;
        for (size_t j = 0; j < D; j++) {
            const double ab = yi[1 + j] - c;
            t[T_FIRST + j] = b * (ab - a);
            t[T_FIRST + D + j] = (a - ab) * (a - ab);
        }
        size_t p = 0;
        for (size_t j = 0; j < D && npair; j++)
            for (size_t k = j + 1; k < D; k++, p++)
                t[T_FIRST + 2 * D + p] = (yi[1 + D + j] - c) * (yi[1 + k] - c) - a * b;
    }

    /* the point estimates: every row once */
    double *sum = acc, *ix = acc + T;
    memset(sum, 0, T * sizeof *sum);
    for (size_t i = 0; i < n; i++)
        for (size_t t = 0; t < T; t++)
            sum[t] += terms[i * T + t];
    {
        double m = (sum[T_A] + sum[T_B]) / (double)(2 * n);
        r->var = (sum[T_AA] + sum[T_BB]) / (double)(2 * n) - m * m;
    }
    indices_from_sums(sum, (double)n, D, npair, r->inert, ix);
    for (size_t j = 0; j < D; j++) {
        r->S1[j] = ix[j];
        r->ST[j] = ix[D + j];
    }
    {
        size_t p = 0;
        for (size_t j = 0; j < D && npair; j++)
            for (size_t k = j + 1; k < D; k++, p++)
                r->S2[j * D + k] = ix[2 * D + p];
    }

    if (B > 0) {
        rc = SENS_ETOOBIG;
        if (B > SIZE_MAX / sizeof(double) / nidx)
            goto fail;
        rc = SENS_ENOMEM;
        if (!(rep = malloc(B * nidx * sizeof *rep)) || !(draw = malloc(n * sizeof *draw)) ||
            !(rng = sens_rng_new(opts->seed, SENS_STREAM_BOOT)))
            goto fail;
        for (size_t b = 0; b < B; b++) {
            sens_resample_sums(rng, terms, n, T, draw, sum);
            indices_from_sums(sum, (double)n, D, npair, r->inert, ix);
            /* index-major, so each index's replicates are contiguous */
            for (size_t k = 0; k < nidx; k++)
                rep[k * B + b] = ix[k];
        }
        for (size_t j = 0; j < D; j++) {
            sens_interval(rep + j * B, B, opts->confidence, &r->S1_lo[j], &r->S1_hi[j]);
            sens_interval(rep + (D + j) * B, B, opts->confidence, &r->ST_lo[j], &r->ST_hi[j]);
        }
        size_t p = 0;
        for (size_t j = 0; j < D && npair; j++)
            for (size_t k = j + 1; k < D; k++, p++)
                sens_interval(rep + (2 * D + p) * B, B, opts->confidence, &r->S2_lo[j * D + k],
                              &r->S2_hi[j * D + k]);
    }
    rc = SENS_OK;
    goto done;
fail:
    {
        /* keep the counts the caller reports, not half-computed indices */
        size_t nb = r->n_base, nf = r->n_failed;
        result_reset(r);
        r->n_base = nb;
        r->n_failed = nf;
    }
done:
    free(keep);
    free(draw);
    free(terms);
    free(rep);
    free(acc);
    gsl_rng_free(rng);
    return rc;
}

size_t sens_sobol_prefixes(size_t N, size_t *out, size_t max)
{
    size_t k = 0;
    for (size_t n = 64; n < N; n *= 2, k++)
        if (k < max)
            out[k] = n;
    if (k < max)
        out[k] = N;
    return k + 1;
}
