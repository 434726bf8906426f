/* unit_sens.c - global sensitivity (src/sens): the Saltelli design against
 * rows written by hand from GSL's Sobol points, the skip rule and the
 * digital shift, the Sobol indices of the Ishigami and G functions against
 * their analytic values, exact zeros for an inert parameter, failed rows,
 * determinism and bad input; the Morris design's structure, its trajectory
 * selection against brute force, mu* against the exact expectation on the
 * grid; and sensitivity.csv byte for byte.  Everything is evaluated in
 * process: y = f(design row). */
#include "sens/csv.h"
#include "sens/morris.h"
#include "sens/sens.h"
#include "sens/sobol.h"

#include "check.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_qrng.h>

#define PI 3.14159265358979323846

/* ---- test functions ------------------------------------------------------------ */

static const double ISH_A = 7, ISH_B = 0.1;

/* Ishigami on [-pi, pi]^3; any coordinates past the third are ignored. */
static double ishigami(const double *x)
{
    return sin(x[0]) + ISH_A * sin(x[1]) * sin(x[1]) + ISH_B * pow(x[2], 4) * sin(x[0]);
}

static const double G_A[6] = {0, 1, 4.5, 9, 99, 99};

/* Sobol's G function on [0, 1]^6 */
static double gfun(const double *x)
{
    double g = 1;
    for (int i = 0; i < 6; i++)
        g *= (fabs(4 * x[i] - 2) + G_A[i]) / (1 + G_A[i]);
    return g;
}

/* Analytic indices.  Ishigami: V = a^2/8 + b pi^4/5 + b^2 pi^8/18 + 1/2,
 * V1 = (1 + b pi^4/5)^2 / 2, V2 = a^2/8, V3 = 0, V13 = b^2 pi^8 (1/18 -
 * 1/50), the only interaction.  G: V_i = 1/(3 (1 + a_i)^2), V = prod(1 +
 * V_i) - 1, ST_i = V_i prod_{j != i}(1 + V_j) / V. */
static void ishigami_analytic(double S1[3], double ST[3], double *S13)
{
    const double b = ISH_B, p4 = pow(PI, 4), p8 = pow(PI, 8);
    const double V1 = 0.5 * (1 + b * p4 / 5) * (1 + b * p4 / 5), V2 = ISH_A * ISH_A / 8;
    const double V13 = b * b * p8 * (1.0 / 18 - 1.0 / 50);
    const double V = V1 + V2 + V13;
    S1[0] = V1 / V, S1[1] = V2 / V, S1[2] = 0;
    ST[0] = (V1 + V13) / V, ST[1] = V2 / V, ST[2] = V13 / V;
    *S13 = V13 / V;
}

static void g_analytic(double S1[6], double ST[6])
{
    double Vi[6], P = 1;
    for (int i = 0; i < 6; i++) {
        Vi[i] = 1 / (3 * (1 + G_A[i]) * (1 + G_A[i]));
        P *= 1 + Vi[i];
    }
    for (int i = 0; i < 6; i++) {
        S1[i] = Vi[i] / (P - 1);
        ST[i] = Vi[i] * (P / (1 + Vi[i])) / (P - 1);
    }
}

/* y[row] = f(x row) over a design's rows */
static double *eval_rows(const double *x, size_t nrows, size_t D, double (*f)(const double *))
{
    double *y = malloc(nrows * sizeof *y);
    for (size_t r = 0; r < nrows; r++)
        y[r] = f(x + r * D);
    return y;
}

static const sens_param PI_RANGE = {-PI, PI, SENS_LINEAR};
static const sens_param UNIT_RANGE = {0, 1, SENS_LINEAR};

static sens_sobol_design *sobol_design(const sens_param *p, size_t D, size_t N, int so,
                                       int scramble, unsigned long seed)
{
    sens_sobol_cfg c = {N, so, scramble, seed};
    sens_sobol_design *d = NULL;
    int rc = sens_sobol_design_new(p, D, &c, &d, NULL);
    CHECK(rc == SENS_OK && d, "design D %zu N %zu: %s", D, N, sens_strerror(rc));
    return d;
}

/* ---- the Saltelli design, by hand ------------------------------------------- */

/* The first points GSL gives for dimension 6 after the 15 the design skips
 * at N = 4 (printed once with gsl_qrng_get and written down; they are
 * multiples of 1/32, so exact).  For N = 4, M = max(16, 4) = 16: base row i
 * is GSL point 15 + i (point 16 + i counting SALib's origin). */
static const double GSL6[4][6] = {
    {0.09375, 0.46875, 0.84375, 0.40625, 0.28125, 0.34375},
    {0.59375, 0.96875, 0.34375, 0.90625, 0.78125, 0.84375},
    {0.84375, 0.21875, 0.09375, 0.15625, 0.53125, 0.09375},
    {0.34375, 0.71875, 0.59375, 0.65625, 0.03125, 0.59375},
};

static void test_design_by_hand(void)
{
    const sens_param p[3] = {UNIT_RANGE, UNIT_RANGE, UNIT_RANGE};
    /* D = 3: A = the first 3 coordinates, B the last 3.  Base row 0, in
     * order A, AB_1 (A with x1 from B), AB_2, AB_3, B: */
    static const double rows0[5][3] = {
        {0.09375, 0.46875, 0.84375}, /* A    */
        {0.40625, 0.46875, 0.84375}, /* AB_1 */
        {0.09375, 0.28125, 0.84375}, /* AB_2 */
        {0.09375, 0.46875, 0.34375}, /* AB_3 */
        {0.40625, 0.28125, 0.34375}, /* B    */
    };
    /* with second order, BA_j (B with xj from A) between AB_3 and B */
    static const double ba0[3][3] = {
        {0.09375, 0.28125, 0.34375}, /* BA_1 */
        {0.40625, 0.46875, 0.34375}, /* BA_2 */
        {0.40625, 0.28125, 0.84375}, /* BA_3 */
    };
    sens_sobol_design *d = sobol_design(p, 3, 4, 0, 0, 1);
    if (!d)
        return;
    CHECK(d->block == 5 && d->nrows == 20 && d->skip == 15, "D 3 N 4: block %zu rows %zu skip %zu",
          d->block, d->nrows, d->skip);
    CHECK(memcmp(d->unit, rows0, sizeof rows0) == 0, "base row 0 differs from the hand-written rows");
    /* every base row from the literal points, built the obvious way */
    int bad = 0;
    for (int i = 0; i < 4; i++)
        for (int t = 0; t < 5; t++)
            for (int j = 0; j < 3; j++) {
                double want = t == 0   ? GSL6[i][j]
                              : t == 4 ? GSL6[i][3 + j]
                              : (j == t - 1 ? GSL6[i][3 + j] : GSL6[i][j]);
                bad += d->unit[(i * 5 + t) * 3 + j] != want;
            }
    CHECK(bad == 0, "%d coordinates of the D 3 N 4 design differ from the literal points", bad);
    sens_sobol_design_free(d);

    d = sobol_design(p, 3, 4, 1, 0, 1);
    if (!d)
        return;
    CHECK(d->block == 8 && d->nrows == 32, "second order: block %zu rows %zu", d->block, d->nrows);
    CHECK(memcmp(d->unit, rows0, 4 * 3 * sizeof(double)) == 0, "second order: A, AB rows");
    CHECK(memcmp(d->unit + 4 * 3, ba0, sizeof ba0) == 0, "second order: BA rows");
    CHECK(memcmp(d->unit + 7 * 3, rows0[4], 3 * sizeof(double)) == 0, "second order: B row");
    /* row roles */
    size_t base, par;
    int kind;
    sens_sobol_row_role(3, 1, 8 + 5, &base, &kind, &par);
    CHECK(base == 1 && kind == SENS_ROW_BA && par == 1, "row 13: base %zu kind %d param %zu", base,
          kind, par);
    sens_sobol_row_role(3, 0, 9, &base, &kind, &par);
    CHECK(base == 1 && kind == SENS_ROW_B, "row 9 of D 3: base %zu kind %d", base, kind);
    sens_sobol_row_role(3, 0, 7, &base, &kind, &par);
    CHECK(base == 1 && kind == SENS_ROW_AB && par == 1, "row 7: kind %d param %zu", kind, par);
    sens_sobol_design_free(d);

    /* scaling: linear [-pi, pi], log [1, 100], linear [2, 3] */
    const sens_param q[3] = {PI_RANGE, {1, 100, SENS_LOG}, {2, 3, SENS_LINEAR}};
    d = sobol_design(q, 3, 4, 0, 0, 1);
    if (!d)
        return;
    CHECK_NEAR(d->x[0], -PI + 0.09375 * 2 * PI, 1e-15, "linear scaling");
    CHECK_REL(d->x[1], pow(100, 0.46875), 1e-15, "log scaling");
    CHECK_NEAR(d->x[5 * 3 + 2], 2 + GSL6[1][2], 1e-15, "linear scaling, base row 1");
    CHECK(sens_param_value(&q[1], 0) == 1 && sens_param_value(&q[1], 1) == 100 &&
              sens_param_value(&q[0], 1) == PI,
          "the ends of a range are exact");
    sens_sobol_design_free(d);
}

/* The skip rule (M - 1 GSL points for M = max(16, 2^ceil(log2 N))) and the
 * balance it buys: every power-of-two prefix of the A coordinates has one
 * point in each interval [k/n, (k+1)/n) of every coordinate. */
static void test_skip_and_balance(void)
{
    const size_t Ns[] = {1, 16, 17, 32, 1000, 1024};
    const size_t skips[] = {15, 15, 31, 31, 1023, 1023};
    const sens_param p[2] = {UNIT_RANGE, UNIT_RANGE};
    for (size_t c = 0; c < sizeof Ns / sizeof *Ns; c++) {
        sens_sobol_design *d = sobol_design(p, 2, Ns[c], 0, 0, 1);
        if (!d)
            continue;
        gsl_qrng *q = gsl_qrng_alloc(gsl_qrng_sobol, 4);
        double pt[4];
        for (size_t k = 0; k <= skips[c]; k++)
            gsl_qrng_get(q, pt);
        CHECK(d->skip == skips[c] && d->unit[0] == pt[0] && d->unit[1] == pt[1] &&
                  d->unit[3 * 2] == pt[2] && d->unit[3 * 2 + 1] == pt[3],
              "N %zu: skip %zu (want %zu), first base row not GSL point %zu", Ns[c], d->skip,
              skips[c], skips[c]);
        gsl_qrng_free(q);
        sens_sobol_design_free(d);
    }
    CHECK(sens_sobol_warn_n(1024) == 0 && sens_sobol_warn_n(1) == 0 && sens_sobol_warn_n(1000) == 1 &&
              sens_sobol_warn_n(0) == 1,
          "power-of-two warning");

    const size_t D = 5, N = 4096;
    sens_param p5[5] = {UNIT_RANGE, UNIT_RANGE, UNIT_RANGE, UNIT_RANGE, UNIT_RANGE};
    sens_sobol_design *d = sobol_design(p5, D, N, 0, 0, 1);
    if (!d)
        return;
    int unbalanced = 0;
    unsigned char *seen = malloc(N);
    for (size_t n = 64; n <= N; n *= 2)
        for (size_t col = 0; col < 2 * D; col++) { /* A's coordinates, then B's */
            memset(seen, 0, n);
            for (size_t i = 0; i < n; i++) {
                /* A is row 0 of a block, B the last row */
                size_t row = i * d->block + (col < D ? 0 : d->block - 1);
                seen[(size_t)(d->unit[row * D + col % D] * (double)n)]++;
            }
            for (size_t k = 0; k < n; k++)
                unbalanced += seen[k] != 1;
        }
    free(seen);
    CHECK(unbalanced == 0, "power-of-two prefixes not balanced: %d empty or double cells", unbalanced);
    sens_sobol_design_free(d);
}

/* Scrambling: a digital shift (each coordinate's 30 bits XOR one constant
 * per coordinate), seeded; off, the seed does not matter. */
static void test_scramble(void)
{
    const sens_param p[3] = {UNIT_RANGE, UNIT_RANGE, UNIT_RANGE};
    sens_sobol_design *plain = sobol_design(p, 3, 64, 1, 0, 1);
    sens_sobol_design *plain2 = sobol_design(p, 3, 64, 1, 0, 99);
    sens_sobol_design *s1 = sobol_design(p, 3, 64, 1, 1, 1);
    sens_sobol_design *s1b = sobol_design(p, 3, 64, 1, 1, 1);
    sens_sobol_design *s2 = sobol_design(p, 3, 64, 1, 1, 2);
    if (!plain || !plain2 || !s1 || !s1b || !s2)
        goto out;
    size_t bytes = plain->nrows * 3 * sizeof(double);
    CHECK(memcmp(plain->unit, plain2->unit, bytes) == 0, "unscrambled design depends on the seed");
    CHECK(memcmp(s1->unit, s1b->unit, bytes) == 0 && memcmp(s1->x, s1b->x, bytes) == 0,
          "same seed, different scrambled rows");
    CHECK(memcmp(s1->unit, s2->unit, bytes) != 0, "different seeds, same scrambled rows");
    CHECK(memcmp(s1->unit, plain->unit, bytes) != 0, "scrambling changed nothing");
    /* one XOR constant per coordinate of A, and the Saltelli structure kept */
    int bad = 0;
    for (size_t j = 0; j < 3; j++) {
        uint32_t k0 = (uint32_t)ldexp(s1->unit[j], 30) ^ (uint32_t)ldexp(plain->unit[j], 30);
        for (size_t row = 0; row < plain->nrows; row++) {
            uint32_t k = (uint32_t)ldexp(s1->unit[row * 3 + j], 30) ^
                         (uint32_t)ldexp(plain->unit[row * 3 + j], 30);
            size_t base, par;
            int kind;
            sens_sobol_row_role(3, 1, row, &base, &kind, &par);
            int fromA = kind == SENS_ROW_A || (kind == SENS_ROW_AB && par != j) ||
                        (kind == SENS_ROW_BA && par == j);
            if (fromA)
                bad += k != k0;
            bad += ldexp(s1->unit[row * 3 + j], 30) != floor(ldexp(s1->unit[row * 3 + j], 30));
        }
    }
    CHECK(bad == 0, "scrambled design is not one digital shift: %d coordinates", bad);
out:
    sens_sobol_design_free(plain);
    sens_sobol_design_free(plain2);
    sens_sobol_design_free(s1);
    sens_sobol_design_free(s1b);
    sens_sobol_design_free(s2);
}

/* ---- estimators ---------------------------------------------------------------- */

static const sens_opts OPTS = {1000, 0.95, 1, 0};

/* Analyse f at N: fills r, returns the status. */
static int sobol_run(const sens_param *p, size_t D, size_t N, int so, double (*f)(const double *),
                     const sens_opts *o, sens_sobol_result *r)
{
    sens_sobol_design *d = sobol_design(p, D, N, so, 0, 1);
    if (!d)
        return SENS_ENOMEM;
    double *y = eval_rows(d->x, d->nrows, D, f);
    int rc = sens_sobol_analyze(D, so, y, N, o, r);
    free(y);
    sens_sobol_design_free(d);
    return rc;
}

/* Every index within 0.02 of the analytic value and inside its interval. */
static void check_indices(const char *name, const sens_sobol_result *r, const double *S1,
                          const double *ST)
{
    for (size_t j = 0; j < r->D; j++) {
        printf("  %s x%zu: S1 %.4f [%.4f, %.4f] (%.4f)  ST %.4f [%.4f, %.4f] (%.4f)\n", name, j + 1,
               r->S1[j], r->S1_lo[j], r->S1_hi[j], S1[j], r->ST[j], r->ST_lo[j], r->ST_hi[j],
               ST[j]);
        CHECK_NEAR(r->S1[j], S1[j], 0.02, "S1 within 0.02");
        CHECK_NEAR(r->ST[j], ST[j], 0.02, "ST within 0.02");
        CHECK(r->S1_lo[j] <= S1[j] && S1[j] <= r->S1_hi[j], "%s S1_%zu %.4f outside [%.4f, %.4f]",
              name, j + 1, S1[j], r->S1_lo[j], r->S1_hi[j]);
        CHECK(r->ST_lo[j] <= ST[j] && ST[j] <= r->ST_hi[j], "%s ST_%zu %.4f outside [%.4f, %.4f]",
              name, j + 1, ST[j], r->ST_lo[j], r->ST_hi[j]);
    }
}

/* Interval width at N = 1024 over that at 4096.  The bootstrap treats the
 * base rows as independent, so its width is about 2 z sd(term) / sqrt(n):
 * a ratio of 2.  Neither width is exact: sd(term) is itself estimated from
 * n rows, and the percentile width from 1000 resamples has a relative
 * error of a few per cent; heavy-tailed terms (Ishigami's x3^4, G's
 * |4x - 2| products) move it more.  Accepted: 1.6 to 2.5. */
static void check_width_ratio(const char *name, const sens_sobol_result *a,
                              const sens_sobol_result *b)
{
    for (size_t j = 0; j < a->D; j++) {
        double r1 = (a->S1_hi[j] - a->S1_lo[j]) / (b->S1_hi[j] - b->S1_lo[j]);
        double rT = (a->ST_hi[j] - a->ST_lo[j]) / (b->ST_hi[j] - b->ST_lo[j]);
        printf("  %s x%zu: width ratio 1024/4096 S1 %.3f ST %.3f\n", name, j + 1, r1, rT);
        CHECK(r1 >= 1.6 && r1 <= 2.5, "%s S1_%zu width ratio %.3f outside 1.6-2.5", name, j + 1, r1);
        CHECK(rT >= 1.6 && rT <= 2.5, "%s ST_%zu width ratio %.3f outside 1.6-2.5", name, j + 1, rT);
    }
}

static void test_ishigami_g(void)
{
    const sens_param pi3[3] = {PI_RANGE, PI_RANGE, PI_RANGE};
    const sens_param u6[6] = {UNIT_RANGE, UNIT_RANGE, UNIT_RANGE, UNIT_RANGE, UNIT_RANGE, UNIT_RANGE};
    double iS1[3], iST[3], iS13, gS1[6], gST[6];
    ishigami_analytic(iS1, iST, &iS13);
    g_analytic(gS1, gST);
    /* the analytic formulas against the numbers */
    CHECK(fabs(iS1[0] - 0.3139) < 5e-5 && fabs(iS1[1] - 0.4424) < 5e-5 &&
              fabs(iST[0] - 0.5576) < 5e-5 && fabs(iST[2] - 0.2437) < 5e-5,
          "Ishigami analytic: %.5f %.5f %.5f %.5f", iS1[0], iS1[1], iST[0], iST[2]);

    sens_sobol_result *r1 = sens_sobol_result_new(3, 0), *r4 = sens_sobol_result_new(3, 0);
    sens_sobol_result *g1 = sens_sobol_result_new(6, 0), *g4 = sens_sobol_result_new(6, 0);
    CHECK(sobol_run(pi3, 3, 4096, 0, ishigami, &OPTS, r4) == SENS_OK, "Ishigami 4096");
    CHECK(sobol_run(pi3, 3, 1024, 0, ishigami, &OPTS, r1) == SENS_OK, "Ishigami 1024");
    CHECK(sobol_run(u6, 6, 4096, 0, gfun, &OPTS, g4) == SENS_OK, "G 4096");
    CHECK(sobol_run(u6, 6, 1024, 0, gfun, &OPTS, g1) == SENS_OK, "G 1024");
    check_indices("Ishigami N 4096", r4, iS1, iST);
    check_indices("G N 4096", g4, gS1, gST);
    check_width_ratio("Ishigami", r1, r4);
    check_width_ratio("G", g1, g4);
    CHECK(r4->n_used == 4096 && r4->n_failed == 0 && !r4->constant, "Ishigami counts");
    sens_sobol_result_free(r1);
    sens_sobol_result_free(r4);
    sens_sobol_result_free(g1);
    sens_sobol_result_free(g4);

    /* second order: S13 = V13 / V, S12 = S23 = 0 */
    sens_sobol_result *s = sens_sobol_result_new(3, 1);
    CHECK(sobol_run(pi3, 3, 4096, 1, ishigami, &OPTS, s) == SENS_OK, "Ishigami second order");
    const double want[3][3] = {{0, 0, iS13}, {0, 0, 0}, {0, 0, 0}};
    for (int j = 0; j < 3; j++)
        for (int k = j + 1; k < 3; k++) {
            double v = s->S2[j * 3 + k], lo = s->S2_lo[j * 3 + k], hi = s->S2_hi[j * 3 + k];
            printf("  Ishigami S2_%d%d %.4f [%.4f, %.4f] (%.4f)\n", j + 1, k + 1, v, lo, hi,
                   want[j][k]);
            CHECK_NEAR(v, want[j][k], 0.02, "S2 within 0.02");
            CHECK(lo <= want[j][k] && want[j][k] <= hi, "S2_%d%d: %.4f outside [%.4f, %.4f]", j + 1,
                  k + 1, want[j][k], lo, hi);
        }
    /* the first and total order of a second-order design agree with the analytic ones too */
    check_indices("Ishigami N 4096 second order", s, iS1, iST);
    CHECK(isnan(s->S2[1 * 3 + 0]) && isnan(s->S2[0]), "S2 below the diagonal is NaN");
    sens_sobol_result_free(s);
}

/* x4 takes part in the design but not in the function: its indices must be
 * exactly 0.0 (not 1e-17), intervals included, and S2 of its pairs too. */
static void test_inert_exact_zero(void)
{
    const sens_param p[4] = {PI_RANGE, PI_RANGE, PI_RANGE, {1, 10, SENS_LOG}};
    for (int so = 0; so <= 1; so++) {
        sens_sobol_result *r = sens_sobol_result_new(4, so);
        CHECK(sobol_run(p, 4, 512, so, ishigami, &OPTS, r) == SENS_OK, "inert run");
        CHECK(r->inert[3] == 1 && r->inert[0] + r->inert[1] + r->inert[2] == 0, "inert flags");
        CHECK(r->S1[3] == 0.0 && r->ST[3] == 0.0 && !signbit(r->S1[3]) && !signbit(r->ST[3]),
              "inert x4: S1 %.17g ST %.17g", r->S1[3], r->ST[3]);
        CHECK(r->S1_lo[3] == 0 && r->S1_hi[3] == 0 && r->ST_lo[3] == 0 && r->ST_hi[3] == 0,
              "inert x4 intervals [%g, %g] [%g, %g]", r->S1_lo[3], r->S1_hi[3], r->ST_lo[3],
              r->ST_hi[3]);
        CHECK(r->ST[2] > 0.1, "x3 still interacts: ST %.4f", r->ST[2]);
        if (so)
            for (int j = 0; j < 3; j++)
                CHECK(r->S2[j * 4 + 3] == 0 && r->S2_lo[j * 4 + 3] == 0 && r->S2_hi[j * 4 + 3] == 0,
                      "S2 of x%d with inert x4: %.17g", j + 1, r->S2[j * 4 + 3]);
        sens_sobol_result_free(r);
    }
    /* an output that nothing moves */
    sens_sobol_result *r = sens_sobol_result_new(2, 0);
    double y[4 * 8];
    for (int i = 0; i < 32; i++)
        y[i] = 0.1;
    CHECK(sens_sobol_analyze(2, 0, y, 8, &OPTS, r) == SENS_OK && r->constant && r->S1[0] == 0 &&
              r->ST[1] == 0 && r->ST_hi[1] == 0,
          "constant output: constant %d S1 %g", r->constant, r->S1[0]);
    sens_sobol_result_free(r);
}

static void test_determinism(void)
{
    const sens_param pi3[3] = {PI_RANGE, PI_RANGE, PI_RANGE};
    sens_sobol_result *a = sens_sobol_result_new(3, 1), *b = sens_sobol_result_new(3, 1),
                      *c = sens_sobol_result_new(3, 1);
    sens_opts o2 = OPTS;
    o2.seed = 2;
    sobol_run(pi3, 3, 256, 1, ishigami, &OPTS, a);
    sobol_run(pi3, 3, 256, 1, ishigami, &OPTS, b);
    sobol_run(pi3, 3, 256, 1, ishigami, &o2, c);
    size_t n = 6 * 3 + 3 * 9; /* the one block of a result */
    CHECK(memcmp(a->S1, b->S1, n * sizeof(double)) == 0, "same seed, different numbers");
    CHECK(memcmp(a->S1, c->S1, 3 * sizeof(double)) == 0 && memcmp(a->ST, c->ST, 3 * sizeof(double)) == 0,
          "the seed changed the point estimates");
    CHECK(memcmp(a->S1_lo, c->S1_lo, 3 * sizeof(double)) != 0 &&
              memcmp(a->ST_hi, c->ST_hi, 3 * sizeof(double)) != 0,
          "different seeds, same bootstrap intervals");
    sens_sobol_result_free(a);
    sens_sobol_result_free(b);
    sens_sobol_result_free(c);
    CHECK(sens_stream_seed(1, SENS_STREAM_BOOT) != sens_stream_seed(1, SENS_STREAM_MORRIS) &&
              sens_stream_seed(0, SENS_STREAM_BOOT) != sens_stream_seed(4357, SENS_STREAM_BOOT),
          "streams of one seed coincide");
}

/* The first n base rows of one output, n = 64 .. N: the convergence prefix
 * equals the analysis of a copy cut to those rows, and ST approaches the
 * analytic values. */
static void test_prefix(void)
{
    const sens_param pi3[3] = {PI_RANGE, PI_RANGE, PI_RANGE};
    double iS1[3], iST[3], iS13;
    ishigami_analytic(iS1, iST, &iS13);
    sens_sobol_design *d = sobol_design(pi3, 3, 4096, 0, 0, 1);
    if (!d)
        return;
    double *y = eval_rows(d->x, d->nrows, 3, ishigami);
    sens_sobol_result *r = sens_sobol_result_new(3, 0), *cut = sens_sobol_result_new(3, 0);
    sens_opts nob = {0, 0.95, 1, 0};
    double err64 = 0, err4096 = 0;
    for (size_t n = 64; n <= 4096; n *= 2) {
        CHECK(sens_sobol_analyze(3, 0, y, n, &nob, r) == SENS_OK, "prefix %zu", n);
        double *yc = malloc(n * d->block * sizeof *yc);
        memcpy(yc, y, n * d->block * sizeof *yc);
        sens_sobol_analyze(3, 0, yc, n, &nob, cut);
        free(yc);
        CHECK(memcmp(r->ST, cut->ST, 3 * sizeof(double)) == 0 && r->n_used == n, "prefix %zu", n);
        CHECK(isnan(r->ST_lo[0]) && isnan(r->S1_hi[2]), "no bootstrap, no interval");
        double e = 0;
        for (int j = 0; j < 3; j++)
            e = fmax(e, fabs(r->ST[j] - iST[j]));
        printf("  prefix %4zu: ST %.4f %.4f %.4f  max error %.4f\n", n, r->ST[0], r->ST[1], r->ST[2], e);
        if (n == 64)
            err64 = e;
        if (n == 4096)
            err4096 = e;
    }
    size_t ns[32], k = sens_sobol_prefixes(4096, ns, 32);
    CHECK(k == 7 && ns[0] == 64 && ns[5] == 2048 && ns[6] == 4096, "prefixes of 4096: %zu", k);
    k = sens_sobol_prefixes(1000, ns, 32);
    CHECK(k == 5 && ns[3] == 512 && ns[4] == 1000, "prefixes of 1000: %zu", k);
    k = sens_sobol_prefixes(64, ns, 32);
    CHECK(k == 1 && ns[0] == 64 && sens_sobol_prefixes(10, ns, 32) == 1 && ns[0] == 10, "prefixes of 64, 10");
    CHECK(sens_sobol_prefixes(4096, ns, 2) == 7 && ns[1] == 128, "prefixes, short buffer");
    CHECK(err4096 < err64 / 4, "ST error at 4096 (%.4f) not well below that at 64 (%.4f)", err4096,
          err64);
    free(y);
    sens_sobol_result_free(r);
    sens_sobol_result_free(cut);
    sens_sobol_design_free(d);
}

/* Failed jobs: NaN or inf in some rows of some base rows. */
static void test_failed_rows(void)
{
    const sens_param pi3[3] = {PI_RANGE, PI_RANGE, PI_RANGE};
    const size_t N = 256;
    sens_sobol_design *d = sobol_design(pi3, 3, N, 1, 0, 1);
    if (!d)
        return;
    double *y = eval_rows(d->x, d->nrows, 3, ishigami);
    const size_t bad[] = {0, 17, 18, 200};
    y[0 * d->block + 0] = NAN;              /* an A row */
    y[17 * d->block + 3] = NAN;             /* an AB row */
    y[18 * d->block + d->block - 1] = INFINITY; /* a B row */
    y[200 * d->block + 5] = NAN;            /* a BA row */
    y[200 * d->block + 6] = NAN;            /* the same base row twice */
    sens_sobol_result *r = sens_sobol_result_new(3, 1), *ref = sens_sobol_result_new(3, 1);
    int rc = sens_sobol_analyze(3, 1, y, N, &OPTS, r);
    CHECK(rc == SENS_EFAILED && r->n_failed == 4 && isnan(r->S1[0]),
          "failed rows refused: rc %d failed %zu", rc, r->n_failed);
    sens_opts drop = OPTS;
    drop.drop_failed = 1;
    rc = sens_sobol_analyze(3, 1, y, N, &drop, r);
    CHECK(rc == SENS_OK && r->n_failed == 4 && r->n_used == N - 4, "drop_failed: rc %d used %zu", rc,
          r->n_used);
    /* the same as the analysis of the design without those base rows */
    double *yc = malloc(d->nrows * sizeof *yc);
    size_t n = 0;
    for (size_t i = 0, b = 0; i < N; i++) {
        if (b < 4 && bad[b] == i) {
            b++;
            continue;
        }
        memcpy(yc + n++ * d->block, y + i * d->block, d->block * sizeof *yc);
    }
    CHECK(sens_sobol_analyze(3, 1, yc, n, &drop, ref) == SENS_OK && ref->n_failed == 0, "compacted");
    CHECK(memcmp(r->S1, ref->S1, 3 * sizeof(double)) == 0 && memcmp(r->S2, ref->S2, 9 * sizeof(double)) == 0 &&
              memcmp(r->ST_lo, ref->ST_lo, 3 * sizeof(double)) == 0,
          "dropping differs from leaving the rows out");
    /* all but one dropped */
    for (size_t i = 1; i < N; i++)
        y[i * d->block] = NAN;
    rc = sens_sobol_analyze(3, 1, y, N, &drop, r);
    CHECK(rc == SENS_ETOOFEW && r->n_failed == N, "too few: rc %d", rc);
    free(yc);
    free(y);
    sens_sobol_result_free(r);
    sens_sobol_result_free(ref);
    sens_sobol_design_free(d);
}

static void test_bad_input(void)
{
    sens_param p[21];
    for (int i = 0; i < 21; i++)
        p[i] = UNIT_RANGE;
    sens_sobol_cfg c = {64, 0, 0, 1};
    sens_sobol_design *d = (sens_sobol_design *)&c; /* must come back NULL */
    size_t nrows = 0, badp = 99;
    CHECK(sens_sobol_design_new(p, 21, &c, &d, NULL) == SENS_EDIM && d == NULL, "D 21 refused");
    CHECK(sens_sobol_rows(21, 64, 0, &nrows) == SENS_EDIM && sens_sobol_rows(0, 64, 0, &nrows) == SENS_EDIM,
          "D 21 / 0 rows");
    CHECK(sens_sobol_rows(20, 512, 0, &nrows) == SENS_OK && nrows == 512 * 22, "D 20 rows %zu", nrows);
    CHECK(sens_sobol_rows(20, 512, 1, &nrows) == SENS_OK && nrows == 512 * 42, "D 20 second order");
    c.N = 0;
    CHECK(sens_sobol_design_new(p, 3, &c, &d, NULL) == SENS_EN, "N 0 refused");
    c.N = (size_t)SENS_SOBOL_MAX_N + 1;
    CHECK(sens_sobol_rows(3, c.N, 0, &nrows) == SENS_EN, "N too large refused");
    c.N = 64;
    p[2] = (sens_param){1, 1, SENS_LINEAR};
    CHECK(sens_sobol_design_new(p, 3, &c, &d, &badp) == SENS_ERANGE && badp == 2, "from == to: %zu", badp);
    p[2] = (sens_param){2, 1, SENS_LINEAR};
    CHECK(sens_param_check(&p[2]) == SENS_ERANGE, "from > to");
    p[2] = (sens_param){-1, 1, SENS_LOG};
    CHECK(sens_param_check(&p[2]) == SENS_ELOG, "log through zero");
    p[2] = (sens_param){0, 1, SENS_LOG};
    CHECK(sens_param_check(&p[2]) == SENS_ELOG, "log from zero");
    p[2] = (sens_param){1, -1, SENS_LOG};
    CHECK(sens_param_check(&p[2]) == SENS_ELOG, "log to negative (and from > to): ELOG first");
    p[2] = (sens_param){NAN, 1, SENS_LINEAR};
    CHECK(sens_param_check(&p[2]) == SENS_ENONFINITE, "NaN from");
    p[2] = (sens_param){0, INFINITY, SENS_LINEAR};
    CHECK(sens_param_check(&p[2]) == SENS_ENONFINITE, "infinite to");
    p[2] = (sens_param){0, 1, 2};
    CHECK(sens_param_check(&p[2]) == SENS_ESCALE, "scale 2");
    p[2] = (sens_param){-0.004, 0.004, SENS_LINEAR};
    CHECK(sens_param_check(&p[2]) == SENS_OK, "a range through zero is fine when linear");

    sens_sobol_result *r = sens_sobol_result_new(2, 0);
    double y[8] = {1, 2, 3, 4, 5, 6, 7, 8};
    sens_opts o = OPTS;
    o.confidence = 1;
    CHECK(sens_sobol_analyze(2, 0, y, 2, &o, r) == SENS_ECONF, "confidence 1");
    o.confidence = NAN;
    CHECK(sens_sobol_analyze(2, 0, y, 2, &o, r) == SENS_ECONF, "confidence NaN");
    CHECK(sens_sobol_analyze(3, 0, y, 2, &OPTS, r) == SENS_EARG, "result of another D");
    CHECK(sens_sobol_analyze(2, 0, y, 0, &OPTS, r) == SENS_EARG, "n_base 0");
    sens_sobol_result_free(r);
    r = sens_sobol_result_new(2, 1);
    CHECK(sens_sobol_analyze(2, 0, y, 2, &OPTS, r) == SENS_EARG, "S2 result for a first-order design");
    sens_sobol_result_free(r);
    CHECK(sens_sobol_result_new(21, 0) == NULL, "result D 21");

    sens_morris_cfg m = {10, 4, 0, 1};
    CHECK(sens_morris_rows(3, &m, &nrows) == SENS_OK && nrows == 40, "Morris rows %zu", nrows);
    m.levels = 3;
    CHECK(sens_morris_rows(3, &m, &nrows) == SENS_ELEVELS, "levels 3");
    m.levels = 0;
    CHECK(sens_morris_rows(3, &m, &nrows) == SENS_ELEVELS, "levels 0");
    m.levels = 4;
    m.r = 1;
    CHECK(sens_morris_rows(3, &m, &nrows) == SENS_ETRAJ, "1 trajectory");
    m.r = 10;
    m.pool = 10;
    CHECK(sens_morris_rows(3, &m, &nrows) == SENS_EPOOL, "pool == r");
    m.pool = 0;
    CHECK(sens_morris_rows(0, &m, &nrows) == SENS_EDIM, "Morris D 0");
    sens_morris_design *md = (sens_morris_design *)&m;
    p[1] = (sens_param){0, 1, SENS_LOG};
    CHECK(sens_morris_design_new(p, 3, &m, &md, &badp) == SENS_ELOG && badp == 1 && md == NULL,
          "Morris log range from 0");
    for (int code = 0; code >= SENS_ETOOBIG; code--)
        CHECK(strcmp(sens_strerror(code), "unknown error") != 0, "message for %d", code);
}

/* ---- Morris ----------------------------------------------------------------------- */

static sens_morris_design *morris_design(const sens_param *p, size_t D, size_t r, unsigned lv,
                                         size_t pool, unsigned long seed)
{
    sens_morris_cfg c = {r, lv, pool, seed};
    sens_morris_design *d = NULL;
    int rc = sens_morris_design_new(p, D, &c, &d, NULL);
    CHECK(rc == SENS_OK && d, "Morris design: %s", sens_strerror(rc));
    return d;
}

static void test_morris_design(void)
{
    const sens_param p[4] = {UNIT_RANGE, UNIT_RANGE, PI_RANGE, {1, 1000, SENS_LOG}};
    sens_morris_design *d = morris_design(p, 4, 30, 6, 0, 7);
    sens_morris_design *e = morris_design(p, 4, 30, 6, 0, 7);
    sens_morris_design *f = morris_design(p, 4, 30, 6, 0, 8);
    if (!d || !e || !f)
        goto out;
    CHECK(d->nrows == 150 && fabs(d->delta - 0.6) < 1e-15, "rows %zu delta %g", d->nrows, d->delta);
    CHECK(memcmp(d->x, e->x, d->nrows * 4 * sizeof(double)) == 0, "same seed, different rows");
    CHECK(memcmp(d->x, f->x, d->nrows * 4 * sizeof(double)) != 0, "different seeds, same rows");
    int bad = 0;
    for (size_t t = 0; t < d->r; t++) {
        unsigned moved_mask = 0;
        for (size_t s = 0; s <= 4; s++)
            for (size_t j = 0; j < 4; j++) {
                double u = d->unit[(t * 5 + s) * 4 + j], L = u * 5;
                bad += fabs(L - round(L)) > 1e-12 || u < 0 || u > 1; /* on the 6-level grid */
            }
        for (size_t s = 0; s < 4; s++) {
            const double *a = d->unit + (t * 5 + s) * 4, *b = a + 4;
            size_t j = d->moved[t * 4 + s];
            moved_mask |= 1u << j;
            for (size_t k = 0; k < 4; k++)
                if (k != j)
                    bad += a[k] != b[k];
            double step = b[j] - a[j];
            bad += fabs(fabs(step) - d->delta) > 1e-12 || (step > 0) != (d->up[t * 4 + s] == 1);
        }
        bad += moved_mask != 15;
    }
    CHECK(bad == 0, "%d violations of the trajectory structure", bad);
    CHECK(d->x[3] >= 1 && d->x[3] <= 1000 && d->x[2] >= -PI && d->x[2] <= PI, "scaled");
    /* log scale at the grid: u = 0.2 -> 1000^0.2 */
    int found = 0;
    for (size_t i = 0; i < d->nrows; i++)
        if (fabs(d->unit[i * 4 + 3] - 0.2) < 1e-12)
            found += fabs(d->x[i * 4 + 3] / pow(1000, 0.2) - 1) < 1e-14;
    CHECK(found > 0, "log scaling on the grid");
out:
    sens_morris_design_free(d);
    sens_morris_design_free(e);
    sens_morris_design_free(f);
}

/* Greedy selection against brute force: the pool of 10 trajectories is the
 * first 10 the seed draws (a design without a pool draws the same), all
 * C(10, 4) = 210 sets are scored. */
static void test_morris_selection(void)
{
    const sens_param p[3] = {UNIT_RANGE, UNIT_RANGE, UNIT_RANGE};
    const size_t D = 3, rows = (D + 1) * D, M = 10, R = 4;
    sens_morris_design *all = morris_design(p, D, M, 4, 0, 3);
    sens_morris_design *sel = morris_design(p, D, R, 4, M, 3);
    sens_morris_design *first = morris_design(p, D, R, 4, 0, 3);
    if (!all || !sel || !first)
        goto out;
    double best = 0, sum = 0, buf[4 * 12];
    int count = 0, below = 0;
    for (size_t a = 0; a < M; a++)
        for (size_t b = a + 1; b < M; b++)
            for (size_t c = b + 1; c < M; c++)
                for (size_t e = c + 1; e < M; e++) {
                    size_t pick[4] = {a, b, c, e};
                    for (int i = 0; i < 4; i++)
                        memcpy(buf + i * rows, all->unit + pick[i] * rows, rows * sizeof *buf);
                    double s = sens_morris_spread(buf, D, R);
                    best = fmax(best, s);
                    sum += s;
                    count++;
                    below += s < sel->spread;
                }
    printf("  Morris selection: greedy %.4f, brute-force best %.4f, mean %.4f, first 4 %.4f; greedy "
           "beats %d of %d sets\n",
           sel->spread, best, sum / count, first->spread, below, count);
    /* the kept trajectories are pool members, in pool order */
    int same = 1;
    for (size_t i = 0; i < R; i++) {
        same &= memcmp(sel->unit + i * rows, all->unit + sel->picked[i] * rows, rows * sizeof(double)) == 0;
        same &= i == 0 || sel->picked[i] > sel->picked[i - 1];
    }
    CHECK(same, "selected trajectories are not the pool's");
    CHECK(sel->spread <= best * (1 + 1e-12), "greedy above the optimum?");
    CHECK(sel->spread >= 0.97 * best, "greedy spread %.4f below 97%% of the best %.4f", sel->spread, best);
    CHECK(sel->spread > first->spread && sel->spread > sum / count, "selection did not spread");
out:
    sens_morris_design_free(all);
    sens_morris_design_free(sel);
    sens_morris_design_free(first);
}

/* The exact expectation of |EE| on the p-level grid for Ishigami: the moved
 * coordinate's lower level uniform on 0 .. p/2 - 1, the other two uniform
 * on all p levels (every grid level is equally likely for a coordinate that
 * is not moving: it sits at x* or x* + delta with equal chance). */
static void ishigami_grid_mustar(unsigned p, double mu[3])
{
    const double dl = (double)p / (2.0 * (p - 1));
    for (int i = 0; i < 3; i++) {
        double s = 0;
        int c = 0;
        for (unsigned u = 0; u < p / 2; u++)
            for (unsigned v = 0; v < p; v++)
                for (unsigned w = 0; w < p; w++) {
                    double lo[3], hi[3], o[2] = {v / (p - 1.0), w / (p - 1.0)};
                    for (int j = 0, k = 0; j < 3; j++)
                        lo[j] = hi[j] = j == i ? 0 : -PI + 2 * PI * o[k++];
                    lo[i] = -PI + 2 * PI * (u / (p - 1.0));
                    hi[i] = -PI + 2 * PI * (u / (p - 1.0) + dl);
                    s += fabs(ishigami(hi) - ishigami(lo)) / dl;
                    c++;
                }
        mu[i] = s / c;
    }
}

static int morris_run(const sens_param *p, size_t D, size_t r, unsigned lv, size_t pool,
                      double (*f)(const double *), const sens_opts *o, sens_morris_result *res)
{
    sens_morris_design *d = morris_design(p, D, r, lv, pool, 11);
    if (!d)
        return SENS_ENOMEM;
    double *y = eval_rows(d->x, d->nrows, D, f);
    int rc = sens_morris_analyze(d, y, o, res);
    free(y);
    sens_morris_design_free(d);
    return rc;
}

static void test_morris_indices(void)
{
    /* G: mu* falls with a_i (|EE| = (4/3)/(1 + a_i) times the other
     * factors, whose grid mean is (4/3 + a_j)/(1 + a_j): mu*_i is
     * proportional to 1/(4/3 + a_i)); the two a = 99 tie and are not ordered */
    const sens_param u6[6] = {UNIT_RANGE, UNIT_RANGE, UNIT_RANGE, UNIT_RANGE, UNIT_RANGE, UNIT_RANGE};
    sens_morris_result *g = sens_morris_result_new(6);
    CHECK(morris_run(u6, 6, 100, 4, 400, gfun, &OPTS, g) == SENS_OK, "Morris G");
    for (int i = 0; i < 6; i++)
        printf("  Morris G x%d (a %g): mu* %.4f [%.4f, %.4f] mu %.4f sigma %.4f\n", i + 1, G_A[i],
               g->mu_star[i], g->mu_star_lo[i], g->mu_star_hi[i], g->mu[i], g->sigma[i]);
    for (int i = 0; i < 4; i++)
        CHECK(g->mu_star[i] > g->mu_star[i + 1], "G mu* x%d %.4f <= x%d %.4f", i + 1, g->mu_star[i],
              i + 2, g->mu_star[i + 1]);
    CHECK(g->mu_star[3] > g->mu_star[5], "G mu* x4 > x6");
    for (int i = 0; i < 6; i++)
        CHECK(g->mu_star_lo[i] <= g->mu_star[i] && g->mu_star[i] <= g->mu_star_hi[i] &&
                  fabs(g->mu[i]) <= g->mu_star[i] * (1 + 1e-12),
              "G x%d interval / |mu| <= mu*", i + 1);

    /* without selection the trajectories sample the grid uniformly and mu*
     * estimates its grid expectation (4/3) / (1 + a_i) / delta * prod_{j !=
     * i} (4/3 + a_j) / (1 + a_j); with selection it does not: spreading
     * the trajectories out favours the faces of the cube, where |4x - 2| is
     * largest (x1 above: 2.97 against 2.52), so a selected design ranks but
     * does not estimate */
    /* Unlike the Sobol estimates (quasi-random rows: errors far inside the
     * iid bootstrap's intervals), the Morris trajectories are random: each
     * 95 % interval misses 5 % of the time, and six at once miss somewhere
     * 26 % of the time.  So the joint claim is made at 95 %: each interval
     * at 1 - 0.05/6 (Bonferroni); at 95 % each, x5 falls just outside with
     * this seed (0.0342 against [0.0299, 0.0339]). */
    const sens_opts joint = {1000, 1 - 0.05 / 6, 1, 0};
    CHECK(morris_run(u6, 6, 400, 4, 0, gfun, &joint, g) == SENS_OK, "Morris G without a pool");
    for (int i = 0; i < 6; i++) {
        double want = (4.0 / 3) / (1 + G_A[i]) / (2.0 / 3);
        for (int j = 0; j < 6; j++)
            if (j != i)
                want *= (4.0 / 3 + G_A[j]) / (1 + G_A[j]);
        printf("  Morris G no pool x%d: mu* %.4f [%.4f, %.4f] (grid expectation %.4f)\n", i + 1,
               g->mu_star[i], g->mu_star_lo[i], g->mu_star_hi[i], want);
        CHECK(g->mu_star_lo[i] <= want && want <= g->mu_star_hi[i], "G no pool x%d: %.4f outside [%.4f, %.4f]",
              i + 1, want, g->mu_star_lo[i], g->mu_star_hi[i]);
    }
    for (int i = 0; i < 4; i++)
        CHECK(g->mu_star[i] > g->mu_star[i + 1], "G no pool: mu* x%d <= x%d", i + 1, i + 2);
    sens_morris_result_free(g);

    /* Ishigami.  By ST the order is x1 (0.558) > x2 (0.442) > x3 (0.244),
     * but mu* on a Morris grid measures finite differences over a step of
     * delta (2/3 of the range at p = 4), and x2's term 7 sin^2 has period
     * pi: at p = 4 every step of x2 changes sin^2 by exactly 3/4, |EE| =
     * 7.875 always, just above x1's mean 7.70; at p >= 6 the step is close
     * to a period of sin^2 and x2's mu* collapses below x3's.  No p gives
     * the ST order.  So the test holds mu* to its own analytic value, the
     * exact expectation on the grid, and its order.  x3 (S1 = 0) has a
     * large mu*: Morris sees its interaction with x1. */
    const sens_param pi3[3] = {PI_RANGE, PI_RANGE, PI_RANGE};
    const unsigned levels[2] = {4, 8};
    sens_morris_result *m = sens_morris_result_new(3);
    for (int c = 0; c < 2; c++) {
        double want[3];
        ishigami_grid_mustar(levels[c], want);
        /* six intervals (3 parameters, 2 level counts): jointly at 95 % as above */
        CHECK(morris_run(pi3, 3, 400, levels[c], 0, ishigami, &joint, m) == SENS_OK, "Morris Ishigami");
        for (int i = 0; i < 3; i++) {
            printf("  Morris Ishigami p %u x%d: mu* %.4f [%.4f, %.4f] (grid expectation %.4f) mu %.4f "
                   "sigma %.4f\n",
                   levels[c], i + 1, m->mu_star[i], m->mu_star_lo[i], m->mu_star_hi[i], want[i],
                   m->mu[i], m->sigma[i]);
            /* 1e-9: an interval of width 0 (x2 at p = 4) and rounding */
            CHECK(m->mu_star_lo[i] - 1e-9 <= want[i] && want[i] <= m->mu_star_hi[i] + 1e-9,
                  "Ishigami p %u mu*_%d: %.4f outside [%.4f, %.4f]", levels[c], i + 1, want[i],
                  m->mu_star_lo[i], m->mu_star_hi[i]);
        }
        int order_ok = 1;
        for (int i = 0; i < 3; i++)
            for (int k = 0; k < 3; k++)
                /* pairs apart by more than the noise (x1 and x2 at p = 4
                 * are 0.17 apart, under x1's standard error of 0.4: left to
                 * the intervals above) */
                if (want[i] > want[k] + 1.0)
                    order_ok &= m->mu_star[i] > m->mu_star[k];
        CHECK(order_ok, "Ishigami p %u: mu* not in the order of the grid expectation", levels[c]);
    }
    CHECK(fabs(m->mu_star[1] - 7.875) > 1, "p 8: x2 collapsed (%.3f)", m->mu_star[1]);
    sens_morris_result_free(m);

    /* an inert parameter: exactly 0 */
    const sens_param p4[4] = {PI_RANGE, PI_RANGE, PI_RANGE, {1, 10, SENS_LOG}};
    m = sens_morris_result_new(4);
    CHECK(morris_run(p4, 4, 20, 4, 0, ishigami, &OPTS, m) == SENS_OK, "Morris inert");
    CHECK(m->mu[3] == 0 && m->mu_star[3] == 0 && m->sigma[3] == 0 && m->mu_star_lo[3] == 0 &&
              m->mu_star_hi[3] == 0 && !signbit(m->mu[3]),
          "Morris inert x4: mu %.17g mu* %.17g sigma %.17g", m->mu[3], m->mu_star[3], m->sigma[3]);
    sens_morris_result_free(m);
}

static void test_morris_failed(void)
{
    const sens_param pi3[3] = {PI_RANGE, PI_RANGE, PI_RANGE};
    sens_morris_design *d = morris_design(pi3, 3, 20, 4, 0, 5);
    if (!d)
        return;
    double *y = eval_rows(d->x, d->nrows, 3, ishigami);
    y[4 * 4 + 2] = NAN;
    y[9 * 4 + 0] = -INFINITY;
    sens_morris_result *m = sens_morris_result_new(3), *a = sens_morris_result_new(3),
                       *b = sens_morris_result_new(3);
    CHECK(sens_morris_analyze(d, y, &OPTS, m) == SENS_EFAILED && m->n_failed == 2 && isnan(m->mu[0]),
          "Morris failed refused: %zu", m->n_failed);
    sens_opts drop = OPTS;
    drop.drop_failed = 1;
    CHECK(sens_morris_analyze(d, y, &drop, m) == SENS_OK && m->n_failed == 2 && m->n_used == 18,
          "Morris drop_failed");
    sens_opts o2 = drop;
    o2.seed = 2;
    sens_morris_analyze(d, y, &drop, a);
    sens_morris_analyze(d, y, &o2, b);
    CHECK(memcmp(m->mu, a->mu, 15 * sizeof(double)) == 0, "Morris: same seed, different numbers");
    CHECK(memcmp(a->mu_star, b->mu_star, 3 * sizeof(double)) == 0 &&
              memcmp(a->mu_star_lo, b->mu_star_lo, 3 * sizeof(double)) != 0,
          "Morris: the bootstrap seed must change the interval only");
    free(y);
    sens_morris_result_free(m);
    sens_morris_result_free(a);
    sens_morris_result_free(b);
    sens_morris_design_free(d);
}

/* ---- sensitivity.csv ------------------------------------------------------------- */

static void test_csv(void)
{
    sens_sobol_result *r = sens_sobol_result_new(2, 1);
    const double v[2][6] = {{0.31390123, 0.25, 0.375, 0.5576, 0.5, 0.6},
                            {-0.0, 1e-7, 12345678.9, 0, 0, 0}};
    for (int j = 0; j < 2; j++) {
        r->S1[j] = v[j][0], r->S1_lo[j] = v[j][1], r->S1_hi[j] = v[j][2];
        r->ST[j] = v[j][3], r->ST_lo[j] = v[j][4], r->ST_hi[j] = v[j][5];
    }
    r->S2[1] = 0.2437, r->S2_lo[1] = NAN, r->S2_hi[1] = INFINITY;
    const char *names[2] = {"params.M", "odd, \"name\""};
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    CHECK(sens_csv_sobol_header(f) == 0 && sens_csv_sobol_rows(f, "complete", "peak_velocity", names, r) == 0,
          "csv write");
    fclose(f);
    const char *want =
        "model,metric,param,param2,S1,S1_lo,S1_hi,ST,ST_lo,ST_hi,S2,S2_lo,S2_hi\n"
        "complete,peak_velocity,params.M,,0.313901,0.25,0.375,0.5576,0.5,0.6,,,\n"
        "complete,peak_velocity,\"odd, \"\"name\"\"\",,0,1e-07,1.23457e+07,0,0,0,,,\n"
        "complete,peak_velocity,params.M,\"odd, \"\"name\"\"\",,,,,,,0.2437,,inf\n";
    CHECK(buf && strcmp(buf, want) == 0, "Sobol csv:\n%s\nwant:\n%s", buf ? buf : "(null)", want);
    free(buf);
    sens_sobol_result_free(r);

    sens_morris_result *m = sens_morris_result_new(2);
    for (int j = 0; j < 2; j++)
        m->mu[j] = -1.5 * j, m->mu_star[j] = 2.0 + j, m->mu_star_lo[j] = 1.75, m->mu_star_hi[j] = 3,
        m->sigma[j] = 0.1;
    m->mu_star_lo[1] = NAN;
    const char *mn[2] = {"params.Bpm", "input.width_error"};
    buf = NULL;
    f = open_memstream(&buf, &len);
    CHECK(sens_csv_morris_header(f) == 0 && sens_csv_morris_rows(f, "reduced", "duration", mn, m) == 0,
          "morris csv write");
    fclose(f);
    want = "model,metric,param,mu,mu_star,mu_star_lo,mu_star_hi,sigma\n"
           "reduced,duration,params.Bpm,0,2,1.75,3,0.1\n"
           "reduced,duration,input.width_error,-1.5,3,,3,0.1\n";
    CHECK(buf && strcmp(buf, want) == 0, "Morris csv:\n%s\nwant:\n%s", buf ? buf : "(null)", want);
    free(buf);
    sens_morris_result_free(m);
}

int main(void)
{
    test_design_by_hand();
    test_skip_and_balance();
    test_scramble();
    test_ishigami_g();
    test_inert_exact_zero();
    test_determinism();
    test_prefix();
    test_failed_rows();
    test_bad_input();
    test_morris_design();
    test_morris_selection();
    test_morris_indices();
    test_morris_failed();
    test_csv();
    return check_done("unit_sens");
}
