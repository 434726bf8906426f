/* morris.c - see morris.h. */
#include "sens/morris.h"
#include "sens/boot.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

int sens_morris_rows(size_t D, const sens_morris_cfg *cfg, size_t *nrows)
{
    if (!cfg)
        return SENS_EARG;
    if (D < 1 || D > SENS_MORRIS_MAX_D)
        return SENS_EDIM;
    if (cfg->r < 2 || cfg->r > (size_t)SENS_MORRIS_MAX_TRAJ)
        return SENS_ETRAJ;
    if (cfg->levels < 2 || cfg->levels % 2 != 0)
        return SENS_ELEVELS;
    if (cfg->pool != 0 && (cfg->pool <= cfg->r || cfg->pool > (size_t)SENS_MORRIS_MAX_TRAJ))
        return SENS_EPOOL;
    if (nrows)
        *nrows = cfg->r * (D + 1); /* <= 1e6 * 1001 */
    return SENS_OK;
}

void sens_morris_design_free(sens_morris_design *d)
{
    if (!d)
        return;
    free(d->unit);
    free(d->x);
    free(d->moved);
    free(d->up);
    free(d->picked);
    free(d);
}

/* One trajectory into unit (D+1 rows), moved and up (D each), by the draw
 * order of morris.h.  lev and ord are scratch of D entries. */
static void draw_trajectory(gsl_rng *rng, size_t D, unsigned p, unsigned *lev, size_t *ord,
                            double *unit, size_t *moved, unsigned char *up)
{
    const unsigned half = p / 2;
    const double inv = 1.0 / (double)(p - 1);
    for (size_t j = 0; j < D; j++)
        lev[j] = (unsigned)gsl_rng_uniform_int(rng, half);
    for (size_t j = 0; j < D; j++)
        up[j] = (unsigned char)gsl_rng_uniform_int(rng, 2);
    for (size_t j = 0; j < D; j++)
        ord[j] = j;
    for (size_t i = D - 1; i > 0; i--) {
        size_t k = (size_t)gsl_rng_uniform_int(rng, (unsigned long)(i + 1)), t = ord[i];
        ord[i] = ord[k];
        ord[k] = t;
    }
    /* levels as integers: a coordinate is exactly L / (p - 1), 1 exactly at the top */
    for (size_t j = 0; j < D; j++)
        unit[j] = (double)(lev[j] + (up[j] ? 0 : half)) * inv;
    for (size_t s = 0; s < D; s++) {
        double *row = unit + (s + 1) * D;
        size_t j = ord[s];
        memcpy(row, row - D, D * sizeof *row);
        row[j] = (double)(lev[j] + (up[j] ? half : 0)) * inv;
        moved[s] = j;
    }
    /* up[] was by parameter; the design stores it by step */
    unsigned char tmp[SENS_MORRIS_MAX_D];
    for (size_t s = 0; s < D; s++)
        tmp[s] = up[ord[s]];
    memcpy(up, tmp, D);
}

/* d(m, l): the sum of the Euclidean distances of all row pairs. */
static double traj_distance(const double *a, const double *b, size_t D)
{
    double s = 0;
    for (size_t i = 0; i <= D; i++)
        for (size_t k = 0; k <= D; k++) {
            double q = 0;
            for (size_t j = 0; j < D; j++) {
                double e = a[i * D + j] - b[k * D + j];
                q += e * e;
            }
            s += sqrt(q);
        }
    return s;
}

double sens_morris_spread(const double *unit, size_t D, size_t r)
{
    const size_t rows = (D + 1) * D;
    double s = 0;
    for (size_t m = 0; m < r; m++)
        for (size_t l = m + 1; l < r; l++) {
            double d = traj_distance(unit + m * rows, unit + l * rows, D);
            s += d * d;
        }
    return sqrt(s);
}

/* Greedy choice of r of the pool (morris.h): keep[] marks the chosen.
 * d2 is pool x pool of squared distances. */
static void greedy_pick(const double *d2, size_t pool, size_t r, unsigned char *keep,
                        double *score)
{
    size_t bm = 0, bl = 1;
    for (size_t m = 0; m < pool; m++)
        for (size_t l = m + 1; l < pool; l++)
            if (d2[m * pool + l] > d2[bm * pool + bl])
                bm = m, bl = l;
    memset(keep, 0, pool);
    keep[bm] = keep[bl] = 1;
    for (size_t t = 0; t < pool; t++)
        score[t] = d2[t * pool + bm] + d2[t * pool + bl];
    for (size_t n = 2; n < r; n++) {
        size_t best = pool;
        for (size_t t = 0; t < pool; t++)
            if (!keep[t] && (best == pool || score[t] > score[best]))
                best = t;
        keep[best] = 1;
        for (size_t t = 0; t < pool; t++)
            score[t] += d2[t * pool + best];
    }
}

int sens_morris_design_new(const sens_param *p, size_t D, const sens_morris_cfg *cfg,
                           sens_morris_design **out, size_t *bad_param)
{
    sens_morris_design *d = NULL;
    gsl_rng *rng = NULL;
    double *punit = NULL, *d2 = NULL, *score = NULL;
    size_t *pmoved = NULL, *ord = NULL;
    unsigned char *pup = NULL, *keep = NULL;
    unsigned *lev = NULL;
    size_t nrows;
    int rc;

    if (!out)
        return SENS_EARG;
    *out = NULL;
    if (!p || !cfg)
        return SENS_EARG;
    if ((rc = sens_morris_rows(D, cfg, &nrows)) != SENS_OK)
        return rc;
    if ((rc = sens_params_check(p, D, bad_param)) != SENS_OK)
        return rc;

    const size_t r = cfg->r, pool = cfg->pool ? cfg->pool : cfg->r;
    const size_t rows = (D + 1) * D; /* doubles per trajectory */
    rc = SENS_ETOOBIG;
    if (pool > SIZE_MAX / sizeof(double) / rows || (cfg->pool && pool > SIZE_MAX / 8 / pool))
        return rc;
    rc = SENS_ENOMEM;
    if (!(d = calloc(1, sizeof *d)) || !(d->unit = malloc(nrows * D * sizeof *d->unit)) ||
        !(d->x = malloc(nrows * D * sizeof *d->x)) ||
        !(d->moved = malloc(r * D * sizeof *d->moved)) || !(d->up = malloc(r * D)) ||
        !(d->picked = malloc(r * sizeof *d->picked)) || !(lev = malloc(D * sizeof *lev)) ||
        !(ord = malloc(D * sizeof *ord)) || !(rng = sens_rng_new(cfg->seed, SENS_STREAM_MORRIS)))
        goto fail;
    d->D = D;
    d->r = r;
    d->pool = cfg->pool;
    d->levels = cfg->levels;
    d->delta = (double)cfg->levels / (2.0 * (double)(cfg->levels - 1));
    d->nrows = nrows;

    if (!cfg->pool) {
        for (size_t t = 0; t < r; t++) {
            draw_trajectory(rng, D, cfg->levels, lev, ord, d->unit + t * rows, d->moved + t * D,
                            d->up + t * D);
            d->picked[t] = t;
        }
    } else {
        if (!(punit = malloc(pool * rows * sizeof *punit)) ||
            !(pmoved = malloc(pool * D * sizeof *pmoved)) || !(pup = malloc(pool * D)) ||
            !(d2 = malloc(pool * pool * sizeof *d2)) || !(score = malloc(pool * sizeof *score)) ||
            !(keep = malloc(pool)))
            goto fail;
        for (size_t t = 0; t < pool; t++)
            draw_trajectory(rng, D, cfg->levels, lev, ord, punit + t * rows, pmoved + t * D,
                            pup + t * D);
        for (size_t m = 0; m < pool; m++) {
            d2[m * pool + m] = 0;
            for (size_t l = m + 1; l < pool; l++) {
                double e = traj_distance(punit + m * rows, punit + l * rows, D);
                d2[m * pool + l] = d2[l * pool + m] = e * e;
            }
        }
        greedy_pick(d2, pool, r, keep, score);
        size_t t = 0;
        for (size_t m = 0; m < pool; m++) {
            if (!keep[m])
                continue;
            memcpy(d->unit + t * rows, punit + m * rows, rows * sizeof *punit);
            memcpy(d->moved + t * D, pmoved + m * D, D * sizeof *pmoved);
            memcpy(d->up + t * D, pup + m * D, D);
            d->picked[t++] = m;
        }
    }
    d->spread = sens_morris_spread(d->unit, D, r);
    for (size_t i = 0; i < nrows; i++)
        for (size_t j = 0; j < D; j++)
            d->x[i * D + j] = sens_param_value(&p[j], d->unit[i * D + j]);
    rc = SENS_OK;
    *out = d;
    d = NULL;
fail:
    sens_morris_design_free(d);
    gsl_rng_free(rng);
    free(punit);
    free(pmoved);
    free(pup);
    free(d2);
    free(score);
    free(keep);
    free(lev);
    free(ord);
    return rc;
}

sens_morris_result *sens_morris_result_new(size_t D)
{
    if (D < 1 || D > SENS_MORRIS_MAX_D)
        return NULL;
    sens_morris_result *r = calloc(1, sizeof *r);
    double *m = malloc(5 * D * sizeof *m);
    if (!r || !m) {
        free(r);
        free(m);
        return NULL;
    }
    r->D = D;
    r->mu = m;
    r->mu_star = m + D;
    r->mu_star_lo = m + 2 * D;
    r->mu_star_hi = m + 3 * D;
    r->sigma = m + 4 * D;
    for (size_t i = 0; i < 5 * D; i++)
        m[i] = NAN;
    return r;
}

void sens_morris_result_free(sens_morris_result *r)
{
    if (!r)
        return;
    free(r->mu); /* the block */
    free(r);
}

int sens_morris_analyze(const sens_morris_design *d, const double *y, const sens_opts *opts,
                        sens_morris_result *res)
{
    double *ee = NULL, *rep = NULL, *sum = NULL;
    size_t *keep = NULL, *draw = NULL;
    gsl_rng *rng = NULL;
    int rc;

    if (!d || !y || !opts || !res || res->D != d->D)
        return SENS_EARG;
    if ((rc = sens_opts_check(opts)) != SENS_OK)
        return rc;
    const size_t D = d->D, B = opts->bootstrap;
    for (size_t i = 0; i < 5 * D; i++)
        res->mu[i] = NAN;
    res->n_traj = d->r;
    res->n_failed = res->n_used = 0;

    rc = SENS_ENOMEM;
    if (!(keep = malloc(d->r * sizeof *keep)))
        goto done;
    const size_t n = sens_finite_groups(y, d->r, D + 1, keep);
    res->n_failed = d->r - n;
    rc = SENS_EFAILED;
    if (res->n_failed && !opts->drop_failed)
        goto done;
    rc = SENS_ETOOFEW;
    if (n < 2)
        goto done;
    res->n_used = n;

    /* ee[i * D + j]: trajectory keep[i], parameter j */
    rc = SENS_ENOMEM;
    if (!(ee = malloc(2 * n * D * sizeof *ee)) || !(sum = malloc(D * sizeof *sum)))
        goto done;
    double *aee = ee + n * D; /* |ee|, the terms of mu* */
    for (size_t i = 0; i < n; i++) {
        const size_t t = keep[i];
        const double *yt = y + t * (D + 1);
        for (size_t s = 0; s < D; s++) {
            const double lo = d->up[t * D + s] ? yt[s] : yt[s + 1];
            const double hi = d->up[t * D + s] ? yt[s + 1] : yt[s];
            ee[i * D + d->moved[t * D + s]] = (hi - lo) / d->delta;
        }
    }
    for (size_t k = 0; k < n * D; k++)
        aee[k] = fabs(ee[k]);
    for (size_t j = 0; j < D; j++) {
        double s = 0, sa = 0, q = 0;
        for (size_t i = 0; i < n; i++) {
            s += ee[i * D + j];
            sa += aee[i * D + j];
        }
        const double mu = s / (double)n;
        for (size_t i = 0; i < n; i++)
            q += (ee[i * D + j] - mu) * (ee[i * D + j] - mu);
        res->mu[j] = mu;
        res->mu_star[j] = sa / (double)n;
        res->sigma[j] = sqrt(q / (double)(n - 1));
    }

    if (B > 0) {
        rc = SENS_ETOOBIG;
        if (B > SIZE_MAX / sizeof(double) / D)
            goto done;
        rc = SENS_ENOMEM;
        if (!(rep = malloc(B * D * sizeof *rep)) || !(draw = malloc(n * sizeof *draw)) ||
            !(rng = sens_rng_new(opts->seed, SENS_STREAM_BOOT)))
            goto done;
        for (size_t b = 0; b < B; b++) {
            sens_resample_sums(rng, aee, n, D, draw, sum);
            for (size_t j = 0; j < D; j++)
                rep[j * B + b] = sum[j] / (double)n;
        }
        for (size_t j = 0; j < D; j++)
            sens_interval(rep + j * B, B, opts->confidence, &res->mu_star_lo[j],
                          &res->mu_star_hi[j]);
    }
    rc = SENS_OK;
done:
    if (rc != SENS_OK)
        for (size_t i = 0; i < 5 * D; i++)
            res->mu[i] = NAN;
    free(ee);
    free(rep);
    free(sum);
    free(keep);
    free(draw);
    gsl_rng_free(rng);
    return rc;
}
