/* csv.c - see csv.h. */
#include "sens/csv.h"
#include "util/util.h"

#include <math.h>
#include <string.h>

/* ",value" (csv.h: %.6g, -0 as 0, NaN empty) */
static void put_num(FILE *f, double v)
{
    fputc(',', f);
    if (isnan(v))
        return;
    if (v == 0)
        v = 0; /* -0 */
    if (isinf(v))
        fputs(v > 0 ? "inf" : "-inf", f);
    else
        fprintf(f, "%.6g", v);
}

static void put_lead(FILE *f, const char *model, const char *metric, const char *param)
{
    ut_csv_field(f, model);
    fputc(',', f);
    ut_csv_field(f, metric);
    fputc(',', f);
    ut_csv_field(f, param);
}

int sens_csv_sobol_header(FILE *f)
{
    fputs("model,metric,param,param2,S1,S1_lo,S1_hi,ST,ST_lo,ST_hi,S2,S2_lo,S2_hi\n", f);
    return ferror(f) ? -1 : 0;
}

int sens_csv_sobol_rows(FILE *f, const char *model, const char *metric,
                        const char *const *names, const sens_sobol_result *r)
{
    const size_t D = r->D;
    for (size_t j = 0; j < D; j++) {
        put_lead(f, model, metric, names[j]);
        fputc(',', f); /* param2 */
        put_num(f, r->S1[j]);
        put_num(f, r->S1_lo[j]);
        put_num(f, r->S1_hi[j]);
        put_num(f, r->ST[j]);
        put_num(f, r->ST_lo[j]);
        put_num(f, r->ST_hi[j]);
        fputs(",,,\n", f); /* S2, S2_lo, S2_hi */
    }
    for (size_t j = 0; j < D && r->S2; j++)
        for (size_t k = j + 1; k < D; k++) {
            put_lead(f, model, metric, names[j]);
            fputc(',', f);
            ut_csv_field(f, names[k]);
            fputs(",,,,,,", f); /* S1 .. ST_hi */
            put_num(f, r->S2[j * D + k]);
            put_num(f, r->S2_lo[j * D + k]);
            put_num(f, r->S2_hi[j * D + k]);
            fputc('\n', f);
        }
    return ferror(f) ? -1 : 0;
}

int sens_csv_morris_header(FILE *f)
{
    fputs("model,metric,param,mu,mu_star,mu_star_lo,mu_star_hi,sigma\n", f);
    return ferror(f) ? -1 : 0;
}

int sens_csv_morris_rows(FILE *f, const char *model, const char *metric,
                         const char *const *names, const sens_morris_result *r)
{
    for (size_t j = 0; j < r->D; j++) {
        put_lead(f, model, metric, names[j]);
        put_num(f, r->mu[j]);
        put_num(f, r->mu_star[j]);
        put_num(f, r->mu_star_lo[j]);
        put_num(f, r->mu_star_hi[j]);
        put_num(f, r->sigma[j]);
        fputc('\n', f);
    }
    return ferror(f) ? -1 : 0;
}
